//! The gripper driver against the gripper emulator on a real pseudo-terminal: grasp states, force
//! rate and sequence numbers, checksums, garbage and silence.

use std::time::{Duration, Instant};

use pamkit::robot::gripper::{frame_line, GripperMessage};
use pamkit::robot::pty::PtyPair;
use pamkit::robot::{GraspState, GripperDriver, GripperEmulator, GripperEmulatorConfig, GripperRequest};

const WAIT: Duration = Duration::from_secs(10);

fn open(cfg: GripperEmulatorConfig) -> (GripperEmulator, GripperDriver) {
    let emu = GripperEmulator::spawn(cfg).unwrap();
    let d = GripperDriver::open(emu.path(), 115_200, 1.0).unwrap();
    (emu, d)
}

fn collect(d: &mut GripperDriver, dur: Duration) -> Vec<GripperMessage> {
    let end = Instant::now() + dur;
    let mut out = Vec::new();
    while Instant::now() < end {
        out.extend(d.poll().unwrap());
        std::thread::sleep(Duration::from_millis(2));
    }
    out
}

#[test]
fn close_on_a_leg_holds_and_open_opens() {
    let (emu, mut d) = open(GripperEmulatorConfig::default());
    d.send(GripperRequest::Status).unwrap();
    d.wait_for_state(GraspState::Open, WAIT).unwrap();
    d.send(GripperRequest::Close).unwrap();
    d.wait_for_state(GraspState::Closing, WAIT).unwrap();
    d.wait_for_state(GraspState::Holding, WAIT).unwrap();
    assert!((d.aperture_mm.unwrap() - 31.5).abs() < 1e-9);
    d.send(GripperRequest::Open).unwrap();
    d.wait_for_state(GraspState::Open, WAIT).unwrap();
    emu.set_leg_present(false);
    d.send(GripperRequest::Close).unwrap();
    d.wait_for_state(GraspState::Empty, WAIT).unwrap();
    let rx: Vec<GripperRequest> = emu.state().received.into_iter().map(|(_, r)| r).collect();
    assert_eq!(
        rx,
        [
            GripperRequest::Status,
            GripperRequest::Close,
            GripperRequest::Open,
            GripperRequest::Close
        ]
    );
}

#[test]
fn force_readings_at_100_hz_with_sequence_numbers() {
    let (emu, mut d) = open(GripperEmulatorConfig::default());
    emu.set_load(12.5);
    collect(&mut d, Duration::from_millis(100));
    let t0 = Instant::now();
    let msgs = collect(&mut d, Duration::from_secs(1));
    let secs = t0.elapsed().as_secs_f64();
    let forces: Vec<(u16, f64)> = msgs
        .iter()
        .filter_map(|m| match m {
            GripperMessage::Force { seq, value } => Some((*seq, *value)),
            _ => None,
        })
        .collect();
    let rate = forces.len() as f64 / secs;
    println!("force rate {rate:.0} Hz");
    assert!(rate >= 50.0, "at least 50 Hz, got {rate:.0}");
    assert!(forces.iter().all(|(_, v)| *v == 12.5));
    // sequence numbers increase by one over all board lines
    let seqs: Vec<u16> = msgs.iter().map(|m| m.seq()).collect();
    assert!(seqs.windows(2).all(|w| w[1] == w[0].wrapping_add(1)), "{seqs:?}");
    assert_eq!(d.stats.lost, 0);
    assert_eq!(d.force.unwrap().0, 12.5);
    // tare and rate
    d.send(GripperRequest::Tare).unwrap();
    d.send(GripperRequest::Rate(200)).unwrap();
    collect(&mut d, Duration::from_millis(100));
    let t0 = Instant::now();
    let n = collect(&mut d, Duration::from_millis(500))
        .iter()
        .filter(|m| matches!(m, GripperMessage::Force { value, .. } if *value == 0.0))
        .count();
    let rate = n as f64 / t0.elapsed().as_secs_f64();
    println!("force rate after RATE,200: {rate:.0} Hz");
    assert!(rate > 120.0, "{rate}");
}

#[test]
fn bad_checksums_garbage_and_silence_are_counted_not_acted_on() {
    let (emu, mut d) = open(GripperEmulatorConfig::default());
    collect(&mut d, Duration::from_millis(100));
    let b0 = d.stats;
    emu.inject_bad_checksums(5);
    emu.inject_garbage(3);
    let end = Instant::now() + WAIT;
    while d.stats.bad_lines < b0.bad_lines + 8 || d.stats.lost < b0.lost + 5 {
        assert!(Instant::now() < end, "{:?}", d.stats);
        d.poll().unwrap();
        std::thread::sleep(Duration::from_millis(2));
    }
    // lines with bad checksums are dropped and show as sequence gaps
    assert_eq!(d.stats.bad_lines, b0.bad_lines + 8, "{:?}", d.stats);
    assert_eq!(d.stats.lost, b0.lost + 5, "{:?}", d.stats);
    let lost_before = d.stats.lost;
    emu.go_silent(Duration::from_millis(200));
    let end = Instant::now() + WAIT;
    while d.stats.lost < lost_before + 10 {
        assert!(Instant::now() < end, "silence shows as a gap: {:?}", d.stats);
        d.poll().unwrap();
        std::thread::sleep(Duration::from_millis(2));
    }
    collect(&mut d, Duration::from_millis(50));
    // a stale force reading is visible to the caller
    let (_, at) = d.force.unwrap();
    assert!(at.elapsed() < Duration::from_secs(1));
}

#[test]
fn board_answers_errors_to_bad_commands() {
    use std::io::Write;
    let emu = GripperEmulator::spawn(GripperEmulatorConfig::default()).unwrap();
    let mut raw = serialport::new(emu.path(), 115_200)
        .exclusive(false)
        .timeout(Duration::from_millis(20))
        .open()
        .unwrap();
    let mut d = GripperDriver::open(emu.path(), 115_200, 1.0).unwrap();
    raw.write_all(b"$CLOSE*00\n").unwrap();
    raw.write_all(frame_line("RATE,5").as_bytes()).unwrap();
    raw.write_all(frame_line("JUMP").as_bytes()).unwrap();
    let msgs = collect(&mut d, Duration::from_millis(300));
    let errors = msgs
        .iter()
        .filter(|m| matches!(m, GripperMessage::Error { .. }))
        .count();
    assert_eq!(errors, 3, "{msgs:?}");
    assert!(emu.state().received.is_empty());
    assert_eq!(emu.state().state, GraspState::Open, "a bad CLOSE is not acted on");
}

#[test]
fn driver_survives_random_bytes_from_the_board() {
    use rand::{Rng, SeedableRng};
    let mut pty = PtyPair::open(Duration::from_millis(2)).unwrap();
    let mut d = GripperDriver::open(pty.path(), 115_200, 1.0).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    for _ in 0..200 {
        let n = rng.random_range(0..80);
        let chunk: Vec<u8> = (0..n).map(|_| rng.random()).collect();
        pty.write_lossy(&chunk);
        d.poll().unwrap();
    }
    pty.write_lossy(b"\n");
    pty.write_lossy(frame_line("F,1,3.5").as_bytes());
    let end = Instant::now() + WAIT;
    while d.force.is_none_or(|(f, _)| f != 3.5) {
        assert!(Instant::now() < end, "{:?}", d.stats);
        d.poll().unwrap();
        std::thread::sleep(Duration::from_millis(2));
    }
}

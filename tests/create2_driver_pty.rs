//! The Create 2 driver's bytes, read at the far end of a real pseudo-terminal: the start sequence,
//! the byte examples of CREATE2.md, clamping, the stop on a lost link, the reconnect, and no motion
//! until re-armed.

use std::time::{Duration, Instant};

use pamkit::robot::create2::driver::{FLUSH_LEN, STREAM_IDS};
use pamkit::robot::create2::oi::Sensors;
use pamkit::robot::create2::stream::encode_frame;
use pamkit::robot::pty::PtyPair;
use pamkit::robot::{BaseDriver, Command, Create2Config, Create2Driver, LinkState, RobotError, StopReason};

const WAIT: Duration = Duration::from_secs(10);

/// Read exactly `n` bytes from the far end, waiting at most WAIT.
fn read_n(pty: &mut PtyPair, n: usize) -> Vec<u8> {
    let end = Instant::now() + WAIT;
    let mut out = Vec::new();
    let mut buf = [0u8; 256];
    while out.len() < n {
        assert!(
            Instant::now() < end,
            "timed out with {} of {n} bytes: {out:?}",
            out.len()
        );
        let k = pty.read_some(&mut buf[..(n - out.len()).min(256)]).unwrap();
        out.extend(&buf[..k]);
    }
    out
}

/// Nothing more arrives within `d`.
fn quiet(pty: &mut PtyPair, d: Duration) -> Vec<u8> {
    let end = Instant::now() + d;
    let mut out = Vec::new();
    let mut buf = [0u8; 256];
    while Instant::now() < end {
        let k = pty.read_some(&mut buf).unwrap();
        out.extend(&buf[..k]);
    }
    out
}

fn start_bytes(mode: u8) -> Vec<u8> {
    let mut v = vec![0u8; FLUSH_LEN];
    v.extend([145, 0, 0, 0, 0, 128, mode, 148, STREAM_IDS.len() as u8]);
    v.extend(STREAM_IDS);
    v
}

fn frame(mode_raw: u8, bumps: u8) -> Vec<u8> {
    let mut s = Sensors::new();
    s.set(35, mode_raw as u16);
    s.set(7, bumps as u16);
    s.set(43, 1000);
    s.set(44, 1000);
    encode_frame(&STREAM_IDS, &s).unwrap()
}

/// Feed frames until the driver is ready (or WAIT passes).
fn make_ready(pty: &mut PtyPair, d: &mut Create2Driver) {
    let end = Instant::now() + WAIT;
    while !d.ready() {
        assert!(Instant::now() < end, "driver never became ready: {:?}", d.state());
        pty.write_lossy(&frame(2, 0));
        std::thread::sleep(Duration::from_millis(10));
        d.poll().unwrap();
    }
}

fn config(pty: &PtyPair) -> Create2Config {
    let mut c = Create2Config::new(pty.path(), 115_200);
    c.settle = Duration::from_millis(1);
    // not a link test: a loaded machine must not pass for a lost link
    c.link_timeout = Duration::from_secs(1);
    c
}

#[test]
fn start_sequence_and_byte_examples_on_the_wire() {
    let mut pty = PtyPair::open(Duration::from_millis(5)).unwrap();
    let mut d = Create2Driver::open(config(&pty)).unwrap();
    assert_eq!(read_n(&mut pty, start_bytes(131).len()), start_bytes(131));

    // no motion before a frame in Safe mode
    assert!(matches!(d.drive(0.1, 0.1), Err(RobotError::Latched { .. })));
    assert!(quiet(&mut pty, Duration::from_millis(50)).is_empty());
    make_ready(&mut pty, &mut d);

    let cases: Vec<(Command, [u8; 5])> = vec![
        (Command::drive(-200, 500), [137, 255, 56, 1, 244]),
        (Command::drive(200, 32767), [137, 0, 200, 128, 0]),
        (Command::drive_direct(200, -200), [145, 0, 200, 255, 56]),
        (Command::stop_wheels(), [145, 0, 0, 0, 0]),
        (Command::drive_direct(600, -600), [145, 1, 244, 254, 12]),
    ];
    for (cmd, bytes) in cases {
        d.send(&cmd).unwrap();
        assert_eq!(read_n(&mut pty, 5), bytes, "{cmd:?}");
    }
    // the BaseDriver API: left, right in m/s; right wheel goes first on the wire
    d.drive(-0.2, 0.2).unwrap();
    assert_eq!(read_n(&mut pty, 5), [145, 0, 200, 255, 56]);
    d.drive(0.6, -0.6).unwrap();
    assert_eq!(
        read_n(&mut pty, 5),
        [145, 254, 12, 1, 244],
        "clamped to max_wheel_speed 0.5"
    );
    d.drive(f64::NAN, 0.3).unwrap();
    assert_eq!(read_n(&mut pty, 5), [145, 0, 0, 0, 0], "non-finite speeds stop");
    d.stop().unwrap();
    assert_eq!(read_n(&mut pty, 5), [145, 0, 0, 0, 0]);
    d.shutdown().unwrap();
    assert_eq!(read_n(&mut pty, 6), [145, 0, 0, 0, 0, 128], "stop, then Passive");
}

#[test]
fn full_mode_from_the_robot_file() {
    let mut pty = PtyPair::open(Duration::from_millis(5)).unwrap();
    let text = std::fs::read_to_string("robots/pam.yaml")
        .unwrap()
        .replace("/dev/ttyUSB0", pty.path())
        .replace("oi_mode: safe", "oi_mode: full");
    let robot = pamkit::describe::RobotDesc::from_yaml_str(&text, "pam.yaml").unwrap();
    let mut cfg = Create2Config::from_robot(&robot.file).unwrap();
    cfg.settle = Duration::from_millis(1);
    let _d = Create2Driver::open(cfg).unwrap();
    assert_eq!(read_n(&mut pty, start_bytes(132).len()), start_bytes(132));
}

#[test]
fn lost_link_stops_reconnects_and_stays_latched() {
    let mut pty = PtyPair::open(Duration::from_millis(5)).unwrap();
    let mut d = Create2Driver::open(Create2Config {
        link_timeout: Duration::from_millis(200),
        ..config(&pty)
    })
    .unwrap();
    read_n(&mut pty, start_bytes(131).len());
    make_ready(&mut pty, &mut d);
    d.drive(0.2, 0.2).unwrap();
    assert_eq!(read_n(&mut pty, 5), [145, 0, 200, 0, 200]);
    // frames stop: within link_timeout (200 ms) the driver must write a stop
    let silent_from = Instant::now();
    let end = silent_from + WAIT;
    while d.state().fault.is_none() {
        assert!(Instant::now() < end);
        std::thread::sleep(Duration::from_millis(2));
        d.poll().unwrap();
    }
    assert_eq!(read_n(&mut pty, 5), [145, 0, 0, 0, 0]);
    let waited = silent_from.elapsed();
    println!(
        "lost link detected and stop written {} ms after the last frame",
        waited.as_millis()
    );
    assert!(matches!(d.state().fault, Some(StopReason::LinkLost { .. })));
    assert!(matches!(d.state().link, LinkState::Lost(_)));
    // reconnect: flush, stop, Start, Safe, Stream again
    let end = Instant::now() + WAIT;
    while d.state().reconnects == 0 {
        assert!(Instant::now() < end);
        std::thread::sleep(Duration::from_millis(5));
        d.poll().unwrap();
    }
    assert_eq!(read_n(&mut pty, start_bytes(131).len()), start_bytes(131));
    // the link is back, yet motion stays refused until re-armed
    for _ in 0..5 {
        pty.write_lossy(&frame(2, 0));
        std::thread::sleep(Duration::from_millis(10));
        d.poll().unwrap();
    }
    assert_eq!(d.state().link, LinkState::Up);
    assert!(matches!(d.drive(0.1, 0.1), Err(RobotError::Latched { .. })));
    assert!(quiet(&mut pty, Duration::from_millis(30)).is_empty());
    d.rearm().unwrap();
    make_ready(&mut pty, &mut d);
    d.drive(0.1, 0.1).unwrap();
    assert_eq!(read_n(&mut pty, 5), [145, 0, 100, 0, 100]);
}

#[test]
fn bump_in_a_frame_stops_and_blocks_rearm_while_pressed() {
    let mut pty = PtyPair::open(Duration::from_millis(5)).unwrap();
    let mut d = Create2Driver::open(config(&pty)).unwrap();
    read_n(&mut pty, start_bytes(131).len());
    make_ready(&mut pty, &mut d);
    d.drive(0.1, 0.1).unwrap();
    read_n(&mut pty, 5);
    pty.write_lossy(&frame(2, 2));
    let end = Instant::now() + WAIT;
    while d.state().fault.is_none() {
        assert!(Instant::now() < end);
        std::thread::sleep(Duration::from_millis(2));
        d.poll().unwrap();
    }
    assert_eq!(
        d.state().fault,
        Some(StopReason::Bump {
            left: true,
            right: false
        })
    );
    assert_eq!(read_n(&mut pty, 5), [145, 0, 0, 0, 0]);
    assert!(d.rearm().is_err(), "bumper still pressed");
    pty.write_lossy(&frame(2, 0));
    std::thread::sleep(Duration::from_millis(20));
    d.poll().unwrap();
    d.rearm().unwrap();
    d.drive(0.1, 0.1).unwrap();
    assert_eq!(read_n(&mut pty, 5), [145, 0, 100, 0, 100]);
}

#[test]
fn partial_command_of_a_previous_client_is_flushed() {
    use pamkit::robot::CommandDecoder;
    use std::io::Write;
    let mut pty = PtyPair::open(Duration::from_millis(5)).unwrap();
    {
        // a previous client died after 3 bytes of a Drive Direct
        let mut p = serialport::new(pty.path(), 115_200).exclusive(false).open().unwrap();
        p.write_all(&[145, 0, 200]).unwrap();
    }
    // the robot has the three bytes and waits for two more
    let mut bytes = read_n(&mut pty, 3);
    let _d = Create2Driver::open(config(&pty)).unwrap();
    bytes.extend(read_n(&mut pty, start_bytes(131).len()));
    let cmds = CommandDecoder::new().feed(&bytes);
    // the partial is completed by the flush, then the wheels stop before Start and Safe arrive
    assert!(
        matches!(cmds[0], Command::DriveDirect { right: 200, left: 0 }),
        "{cmds:?}"
    );
    assert_eq!(
        cmds[1..],
        [
            Command::stop_wheels(),
            Command::Start,
            Command::Safe,
            Command::Stream(STREAM_IDS.to_vec())
        ]
    );
}

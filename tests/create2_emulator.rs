//! The Create 2 emulator on a real pseudo-terminal: what pycreate2 0.8.0 sends (as bytes, and by
//! pycreate2 itself when python has it), and the driver against it under every injected fault.

use std::io::{Read, Write};
use std::time::{Duration, Instant};

use pamkit::robot::create2::emulator::EmulatorState;
use pamkit::robot::{
    BaseDriver, Command, Create2Config, Create2Driver, Create2Emulator, EmulatorConfig, Fault, Mode, RobotError,
    StopReason,
};

const WAIT: Duration = Duration::from_secs(10);

fn client(path: &str) -> Box<dyn serialport::SerialPort> {
    serialport::new(path, 115_200)
        .timeout(Duration::from_millis(50))
        .exclusive(false)
        .open()
        .unwrap()
}

fn read_exact_within(p: &mut Box<dyn serialport::SerialPort>, n: usize, within: Duration) -> Vec<u8> {
    let end = Instant::now() + within;
    let mut out = vec![0u8; n];
    let mut got = 0;
    while got < n {
        assert!(Instant::now() < end, "only {got} of {n} bytes");
        match p.read(&mut out[got..]) {
            Ok(k) => got += k,
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
            Err(e) => panic!("{e}"),
        }
    }
    out
}

fn wait_state(emu: &Create2Emulator, what: &str, pred: impl Fn(&EmulatorState) -> bool) {
    assert!(
        emu.wait_until(WAIT, pred),
        "emulator never reached: {what}; state {:?}",
        emu.mode()
    );
}

fn songs() -> Vec<u8> {
    (0..4u8).flat_map(|k| [140, k, 1, 70, 0, 141, k]).collect()
}

#[test]
fn accepts_the_bytes_pycreate2_sends() {
    let emu = Create2Emulator::spawn(EmulatorConfig::default()).unwrap();
    let mut p = client(emu.path());
    p.write_all(&[128]).unwrap();
    wait_state(&emu, "Passive", |s| s.mode == Mode::Passive);
    let mut safe = vec![131];
    safe.extend(songs());
    assert_eq!(safe.len(), 29);
    p.write_all(&safe).unwrap();
    wait_state(&emu, "Safe with 4 songs and plays", |s| {
        s.mode == Mode::Safe && s.received.iter().filter(|(_, c)| matches!(c, Command::Play(_))).count() == 4
    });
    p.write_all(&[145, 0, 200, 255, 56]).unwrap();
    wait_state(&emu, "drive_direct(200, -200)", |s| s.wheels == [-0.2, 0.2]);
    p.write_all(&[145, 1, 244, 254, 12]).unwrap();
    wait_state(&emu, "drive_direct(600, -600) clamped", |s| s.wheels == [-0.5, 0.5]);
    p.write_all(&[145, 0, 0, 0, 0]).unwrap();
    wait_state(&emu, "drive_stop()", |s| s.wheels == [0.0, 0.0]);
    let mut full = vec![132];
    full.extend(songs());
    p.write_all(&full).unwrap();
    wait_state(&emu, "Full", |s| s.mode == Mode::Full);
    // get_sensors(): 142 100, read 80 bytes
    p.write_all(&[145, 0, 100, 0, 100]).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    let _ = p.clear(serialport::ClearBuffer::Input);
    p.write_all(&[142, 100]).unwrap();
    let data = read_exact_within(&mut p, 80, WAIT);
    assert_eq!(data[40], 3, "packet 35 (OI mode) = Full");
    assert_eq!(
        i16::from_be_bytes([data[48], data[49]]),
        100,
        "requested right velocity"
    );
    assert_eq!(i16::from_be_bytes([data[50], data[51]]), 100, "requested left velocity");
    let left = u16::from_be_bytes([data[52], data[53]]);
    assert!(left > 0 && left < 1000, "left encoder moved forward: {left}");
    assert_eq!(data[0] & 0x0C, 0, "no wheel drop");
    // Query List answers raw data in order; and nothing extra was sent
    p.write_all(&[149, 2, 35, 7]).unwrap();
    assert_eq!(read_exact_within(&mut p, 2, WAIT), [3, 0]);
    // what pycreate2's destructor sends: stop wheels, LEDs off, digit LEDs, Stop
    p.write_all(&[145, 0, 0, 0, 0, 139, 0, 0, 0, 164, 32, 32, 32, 32, 173])
        .unwrap();
    wait_state(&emu, "Off", |s| s.mode == Mode::Off && s.wheels == [0.0, 0.0]);
    // Reset prints the banner
    p.write_all(&[7]).unwrap();
    let banner = read_exact_within(&mut p, 8, WAIT);
    assert_eq!(&banner, b"bl-start");
}

#[test]
fn stream_148_2_29_13() {
    let emu = Create2Emulator::spawn(EmulatorConfig::default()).unwrap();
    let mut p = client(emu.path());
    p.write_all(&[128, 148, 2, 29, 13]).unwrap();
    // frames every 15 ms: 19 5 29 hi lo 13 v checksum; sum of all bytes is 0 mod 256
    let t0 = Instant::now();
    let mut frames = 0;
    let mut parser = pamkit::robot::StreamParser::expecting(&[29, 13]);
    while frames < 20 {
        assert!(t0.elapsed() < WAIT);
        let mut buf = [0u8; 64];
        if let Ok(n) = p.read(&mut buf) {
            frames += parser.feed(&buf[..n]).len();
        }
    }
    let per = t0.elapsed().as_secs_f64() / 20.0;
    println!("stream period {:.1} ms", per * 1e3);
    assert!(per > 0.010, "frames come about every 15 ms, got {per}");
    assert_eq!(parser.stats().bad_frames, 0);
    // pause and resume
    p.write_all(&[150, 0]).unwrap();
    assert!(emu.wait_until(WAIT, |s| s.paused));
}

/// pycreate2 0.8.0 itself, when python has it.
#[test]
fn pycreate2_drives_the_emulator() {
    let ok = std::process::Command::new("python3")
        .args(["-c", "import pycreate2"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !ok {
        println!("SKIPPED: python3 with pycreate2 is not available (pip install pycreate2==0.8.0 to run this test)");
        return;
    }
    let emu = Create2Emulator::spawn(EmulatorConfig::default()).unwrap();
    let script = format!(
        r#"
import time, pycreate2
bot = pycreate2.Create2("{path}")
bot.start()
bot.safe()
bot.drive_direct(200, -200)
time.sleep(0.2)
s = bot.get_sensors()
print("MODE", s.open_interface_mode, "VR", s.velocity_right, "VL", s.velocity_left)
bot.drive_direct(600, -600)
bot.drive_stop()
bot.full()
s = bot.get_sensors()
print("MODE", s.open_interface_mode)
"#,
        path = emu.path()
    );
    let mut child = std::process::Command::new("python3")
        .args(["-c", &script])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let end = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > end {
            let _ = child.kill();
            panic!("pycreate2 script did not finish within 60 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut out = String::new();
    child.stdout.take().unwrap().read_to_string(&mut out).unwrap();
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    assert!(status.success(), "pycreate2 failed: {out}\n{err}");
    println!("{out}");
    assert!(out.contains("MODE 2 VR 200 VL -200"), "{out}");
    assert!(out.contains("MODE 3"), "{out}");
    let cmds: Vec<Command> = emu.received().into_iter().map(|(_, c)| c).collect();
    assert!(
        cmds.contains(&Command::DriveDirect { right: 500, left: -500 }),
        "clamped by pycreate2"
    );
    assert!(cmds.contains(&Command::stop_wheels()));
    // safe() and full() each clear songs 0-3
    assert!(cmds.iter().filter(|c| matches!(c, Command::Song { .. })).count() >= 8);
}

/// A ready driver. Tests that are not about the link use a 1 s link timeout, so a loaded machine
/// that delays a thread never passes for a lost link; the link-loss test keeps the default 200 ms.
fn connect_with(emu: &Create2Emulator, link_timeout: Duration) -> Create2Driver {
    let mut cfg = Create2Config::new(emu.path(), 115_200);
    cfg.settle = Duration::from_millis(2);
    cfg.link_timeout = link_timeout;
    let mut d = Create2Driver::open(cfg).unwrap();
    wait_ready(&mut d);
    d
}

/// Polls the driver until it is ready to drive (after connecting or re-arming); fails after [`WAIT`].
fn wait_ready(d: &mut Create2Driver) {
    let end = Instant::now() + WAIT;
    while !d.ready() {
        assert!(Instant::now() < end, "driver not ready: {:?}", d.state());
        std::thread::sleep(Duration::from_millis(2));
        d.poll().unwrap();
    }
}

/// A driver on `emu`, ready, with a 1 s link timeout.
fn connect(emu: &Create2Emulator) -> Create2Driver {
    connect_with(emu, Duration::from_secs(1))
}

/// Polls the driver for `d`, returning the fault it latched, if any.
fn run_for(dr: &mut Create2Driver, d: Duration) -> Option<StopReason> {
    let end = Instant::now() + d;
    while Instant::now() < end {
        dr.poll().unwrap();
        if dr.state().fault.is_some() {
            return dr.state().fault.clone();
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    None
}

fn wait_fault(dr: &mut Create2Driver) -> StopReason {
    run_for(dr, WAIT).expect("a fault within the wait")
}

#[test]
fn driver_moves_the_emulated_robot_and_reads_encoders() {
    let emu = Create2Emulator::spawn(EmulatorConfig::default()).unwrap();
    let mut d = connect(&emu);
    assert_eq!(emu.mode(), Mode::Safe);
    d.drive(0.2, 0.2).unwrap();
    wait_state(&emu, "moving", |s| s.wheels == [0.2, 0.2]);
    assert!(run_for(&mut d, Duration::from_millis(500)).is_none());
    let x = d.state().odometry[0];
    assert!(x > 0.05 && x < 0.2, "odometry from encoders: {x}");
    let truth = emu.state().pose[0];
    assert!((truth - x).abs() < 0.03, "odometry {x} vs emulator {truth}");
    d.stop().unwrap();
    wait_state(&emu, "stopped", |s| s.wheels == [0.0, 0.0]);
    d.shutdown().unwrap();
    wait_state(&emu, "Passive after shutdown", |s| s.mode == Mode::Passive);
}

/// Faults the driver rides through: corrupted, shortened and interleaved frames, and firmware that
/// reports the mode one too high.
#[test]
fn recovers_from_bit_flips_dropped_bytes_ascii_noise_and_mode_one_high() {
    let emu = Create2Emulator::spawn(EmulatorConfig::default()).unwrap();
    let mut d = connect(&emu);
    d.drive(0.1, 0.1).unwrap();
    let before = d.state().stream;
    // bursts of 4 bad frames (60 ms), well inside the 200 ms link timeout even on a loaded machine
    for f in [
        Fault::BitFlips { frames: 4 },
        Fault::BitFlips { frames: 4 },
        Fault::BitFlips { frames: 4 },
        Fault::DropBytes { frames: 4 },
        Fault::DropBytes { frames: 4 },
        Fault::DropBytes { frames: 4 },
        Fault::AsciiNoise { lines: 5 },
        Fault::ModeOneHigh(true),
    ] {
        emu.inject(f.clone());
        let r = run_for(&mut d, Duration::from_millis(300));
        assert_eq!(r, None, "{f:?} must not stop the robot");
        assert!(d.ready(), "{f:?}");
        assert_eq!(d.state().mode, Some(Mode::Safe), "{f:?}");
    }
    let after = d.state().stream;
    println!("stream stats before {before:?} after {after:?}");
    assert!(after.bad_frames > before.bad_frames, "corrupted frames were rejected");
    assert!(after.bad_checksums > before.bad_checksums);
    assert!(after.ascii_lines >= before.ascii_lines + 4);
    assert!(after.frames > before.frames + 50);
    assert_eq!(d.mode_tracker().reports_one_high(), Some(true));
    assert_eq!(emu.wheels(), [0.1, 0.1], "still driving");
    // with one-high firmware, a fall back to Passive (reported as 2) is still caught
    emu.inject(Fault::FallToPassive);
    assert!(matches!(
        wait_fault(&mut d),
        StopReason::FellBack { mode: Mode::Passive }
    ));
}

#[test]
fn fall_back_to_passive_stops_until_rearmed() {
    let emu = Create2Emulator::spawn(EmulatorConfig::default()).unwrap();
    let mut d = connect(&emu);
    d.drive(0.1, 0.1).unwrap();
    let t = Instant::now();
    emu.inject(Fault::FallToPassive);
    assert_eq!(wait_fault(&mut d), StopReason::FellBack { mode: Mode::Passive });
    assert!(emu.wait_for(t, WAIT, |c| *c == Command::stop_wheels()).is_some());
    assert!(matches!(d.drive(0.1, 0.1), Err(RobotError::Latched { .. })));
    d.rearm().unwrap();
    wait_state(&emu, "Safe again", |s| s.mode == Mode::Safe);
    wait_ready(&mut d);
    d.drive(0.1, 0.1).unwrap();
    wait_state(&emu, "moving", |s| s.wheels == [0.1, 0.1]);
}

#[test]
fn link_loss_stops_reconnects_and_stays_latched() {
    let emu = Create2Emulator::spawn(EmulatorConfig::default()).unwrap();
    let mut d = connect_with(&emu, Create2Config::new("", 115_200).link_timeout);
    d.drive(0.1, 0.1).unwrap();
    emu.inject(Fault::LinkLoss {
        duration: Duration::from_millis(600),
    });
    assert!(matches!(wait_fault(&mut d), StopReason::LinkLost { .. }));
    assert!(matches!(d.drive(0.1, 0.1), Err(RobotError::Latched { .. })));
    // the link comes back: the driver reconnects, and the reconnect's stop reaches the robot
    let end = Instant::now() + WAIT;
    while d.state().reconnects == 0 || d.state().link != pamkit::robot::LinkState::Up {
        assert!(Instant::now() < end, "{:?}", d.state());
        d.poll().unwrap();
        std::thread::sleep(Duration::from_millis(5));
    }
    // the control loop keeps polling: the latched driver keeps the stop on the wire
    let end = Instant::now() + WAIT;
    while !emu.wait_until(Duration::from_millis(20), |s| {
        s.wheels == [0.0, 0.0] && s.mode == Mode::Safe
    }) {
        assert!(
            Instant::now() < end,
            "emulator never stopped in Safe after the reconnect: {:?}",
            emu.mode()
        );
        d.poll().unwrap();
    }
    assert!(
        matches!(d.drive(0.1, 0.1), Err(RobotError::Latched { .. })),
        "latched after reconnect"
    );
    d.rearm().unwrap();
    wait_ready(&mut d);
    d.drive(0.1, 0.1).unwrap();
    wait_state(&emu, "moving", |s| s.wheels == [0.1, 0.1]);
}

#[test]
fn bump_cliff_and_wheel_drop_stop_the_robot() {
    for (fault, want) in [
        (
            Fault::Bump {
                left: true,
                right: false,
                duration: Duration::from_millis(300),
            },
            "bump",
        ),
        (
            Fault::Cliff {
                duration: Duration::from_millis(300),
            },
            "cliff",
        ),
        (
            Fault::WheelDrop {
                duration: Duration::from_millis(300),
            },
            "wheel drop",
        ),
        (
            Fault::Charger {
                duration: Duration::from_millis(300),
            },
            "charger",
        ),
    ] {
        let emu = Create2Emulator::spawn(EmulatorConfig::default()).unwrap();
        let mut d = connect(&emu);
        d.drive(0.1, 0.1).unwrap();
        let t = Instant::now();
        emu.inject(fault);
        let r = wait_fault(&mut d);
        println!("{want}: {r}");
        match want {
            "bump" => assert_eq!(
                r,
                StopReason::Bump {
                    left: true,
                    right: false
                }
            ),
            // Safe mode falls back on a cliff while driving forward and on a wheel drop: either report
            "cliff" => assert!(
                matches!(r, StopReason::Cliff { .. } | StopReason::FellBack { .. }),
                "{r}"
            ),
            "charger" => assert_eq!(r, StopReason::FellBack { mode: Mode::Passive }),
            _ => assert!(
                matches!(r, StopReason::WheelDrop { .. } | StopReason::FellBack { .. }),
                "{r}"
            ),
        }
        assert!(emu.wait_for(t, WAIT, |c| *c == Command::stop_wheels()).is_some());
        wait_state(&emu, "stopped", |s| s.wheels == [0.0, 0.0]);
        assert!(d.drive(0.1, 0.1).is_err());
        // once the condition has passed, re-arming works and motion resumes
        std::thread::sleep(Duration::from_millis(350));
        run_for(&mut d, Duration::from_millis(50));
        d.rearm().unwrap();
        wait_ready(&mut d);
        d.drive(0.1, 0.1).unwrap();
        wait_state(&emu, "moving again", |s| s.wheels == [0.1, 0.1]);
    }
}

#[test]
fn bumps_into_a_scene_obstacle() {
    let scene = pamkit::describe::SceneDesc::from_path("scenes/bedside.yaml").unwrap();
    let mut cfg = EmulatorConfig::with_scene(scene);
    // 0.4 m in front of the bed's right edge (bed: centre [2, 1.5], 2 x 1), facing it
    cfg.start = [3.4, 1.5, std::f64::consts::PI];
    let emu = Create2Emulator::spawn(cfg).unwrap();
    let mut d = connect(&emu);
    d.drive(0.3, 0.3).unwrap();
    let r = run_for(&mut d, Duration::from_secs(5)).expect("the bumper hits the bed");
    assert!(
        matches!(
            r,
            StopReason::Bump {
                left: true,
                right: true
            }
        ),
        "{r}"
    );
    let x = emu.state().pose[0];
    assert!(x > 3.0 + 0.17 - 0.02 && x < 3.3, "stopped at the bed's edge: x = {x}");
    wait_state(&emu, "stopped", |s| s.wheels == [0.0, 0.0]);
}

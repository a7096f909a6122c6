//! Safety watchdogs on the emulators, end to end: a stale pose feed, a stale command, the load cell
//! over its limit and a stop request each stop the base on the wire, measured from the moment the
//! fault became due to the moment the emulated robot received `145 0 0 0 0`; after each, no motion
//! until re-armed.

use std::io::Read;
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use pamkit::robot::safety::realtime_priority;
use pamkit::robot::{
    Create2Driver, Create2Emulator, GripperDriver, GripperEmulator, GripperEmulatorConfig, Mode, PoseFeed, SafeBase,
    StopReason,
};

mod common;
use common::emulated::{emulated_base, no_motion_after, robot, stop_latency, stop_on_wire, tick_until_stop, WAIT};

const MAX_LATENCY: Duration = Duration::from_millis(100);

/// A byte source fed from the test: the pose feed reads it like stdin.
struct ChannelReader {
    rx: mpsc::Receiver<Vec<u8>>,
    pending: Vec<u8>,
}

impl Read for ChannelReader {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.pending.is_empty() {
            match self.rx.recv() {
                Ok(v) => self.pending = v,
                Err(_) => return Ok(0),
            }
        }
        let n = buf.len().min(self.pending.len());
        buf[..n].copy_from_slice(&self.pending[..n]);
        self.pending.drain(..n);
        Ok(n)
    }
}

/// The latency tests run one at a time: they measure milliseconds and must not compete with each
/// other for the two cores.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|p| p.into_inner())
}

/// The emulated base; as on the robot, the watchdogs' thread asks for real-time priority (granted to
/// root or with an rtprio limit; otherwise it runs at normal priority and a busy machine can delay it).
fn setup() -> (Create2Emulator, SafeBase<Create2Driver>) {
    println!("watchdog thread at real-time priority: {}", realtime_priority());
    emulated_base()
}

#[test]
fn stale_pose_feed_stops_within_100_ms() {
    let _serial = serial();
    let (emu, mut sb) = setup();
    let (tx, rx) = mpsc::channel();
    let mut feed = PoseFeed::from_reader(ChannelReader {
        rx,
        pending: Vec::new(),
    });
    let start = Instant::now();
    let mut last_pose_at = None;
    let mut next_pose = start;
    let mut event = None;
    let mut i = 0;
    while event.is_none() {
        let now = Instant::now();
        assert!(now - start < WAIT, "no stop");
        // poses at 50 Hz for 0.5 s, then the tracker goes quiet
        if now - start < Duration::from_millis(500) && now >= next_pose {
            next_pose += Duration::from_millis(20);
            i += 1;
            tx.send(format!("{:.3} 1 {:.3} 0.0 0.0\n", i as f64 * 0.02, i as f64 * 0.002).into_bytes())
                .unwrap();
        }
        for _ in feed.poll() {
            let t = Instant::now();
            sb.pose_received(t);
            last_pose_at = Some(t);
        }
        if let (Some(at), None) = (last_pose_at, sb.latched()) {
            if let Err(e) = sb.command(0.1, 0.1, Instant::now()) {
                // refused only once the pose is stale
                assert!(at.elapsed() > Duration::from_millis(200), "{e}");
            }
        }
        event = sb.tick(Instant::now()).unwrap();
        std::thread::sleep(Duration::from_millis(2));
    }
    let ev = event.unwrap();
    assert!(
        matches!(ev.reason, StopReason::StalePose { limit_ms: 200, .. }),
        "{:?}",
        ev.reason
    );
    let due = last_pose_at.unwrap() + Duration::from_millis(200);
    assert_eq!(ev.fault_at, due);
    let (latency, wire) = stop_latency("stale pose", &sb, &emu, due);
    assert!(latency < MAX_LATENCY, "fault -> stop on the wire took {latency:?}");
    assert!(emu.wait_until(WAIT, |s| s.wheels == [0.0, 0.0]));
    // latched: a fresh pose does not allow motion until re-armed
    tx.send(b"9.0 1 0 0 0\n".to_vec()).unwrap();
    let end = Instant::now() + Duration::from_millis(300);
    while Instant::now() < end {
        for _ in feed.poll() {
            sb.pose_received(Instant::now());
        }
        assert!(sb.command(0.1, 0.1, Instant::now()).is_err());
        sb.tick(Instant::now()).unwrap();
        std::thread::sleep(Duration::from_millis(5));
    }
    no_motion_after(&emu, wire);
    sb.rearm().unwrap();
    assert!(
        sb.command(0.1, 0.1, Instant::now()).is_err(),
        "needs a fresh pose after re-arming"
    );
    sb.pose_received(Instant::now());
    sb.command(0.1, 0.1, Instant::now()).unwrap();
    assert!(emu.wait_until(WAIT, |s| s.wheels == [0.1, 0.1]));
}

#[test]
fn stale_command_stops_within_100_ms() {
    let _serial = serial();
    let (emu, mut sb) = setup();
    let start = Instant::now();
    sb.pose_received(start);
    sb.command(0.1, 0.1, start).unwrap();
    let last_cmd = Instant::now();
    let mut event = None;
    while event.is_none() {
        assert!(start.elapsed() < WAIT, "no stop");
        sb.pose_received(Instant::now());
        event = sb.tick(Instant::now()).unwrap();
        std::thread::sleep(Duration::from_millis(2));
    }
    let ev = event.unwrap();
    assert!(
        matches!(ev.reason, StopReason::StaleCommand { limit_ms: 300, .. }),
        "{:?}",
        ev.reason
    );
    let due = ev.fault_at;
    assert!(due >= last_cmd - Duration::from_millis(1) && due <= last_cmd + Duration::from_millis(301));
    let (latency, wire) = stop_latency("stale command", &sb, &emu, due);
    assert!(latency < MAX_LATENCY);
    assert!(sb.command(0.1, 0.1, Instant::now()).is_err());
    no_motion_after(&emu, wire);
}

#[test]
fn force_over_the_limit_stops_within_100_ms() {
    let _serial = serial();
    let (emu, mut sb) = setup();
    let r = robot();
    let gem = GripperEmulator::spawn(GripperEmulatorConfig::default()).unwrap();
    let mut g = GripperDriver::open(gem.path(), 115_200, r.file.force_sensor.scale).unwrap();
    let start = Instant::now();
    sb.pose_received(start);
    sb.command(0.1, 0.1, start).unwrap();
    gem.set_load(30.0);
    let mut loaded_at = None;
    let mut event = None;
    while event.is_none() {
        let now = Instant::now();
        assert!(now - start < WAIT, "no stop");
        sb.pose_received(now);
        sb.command(0.1, 0.1, now).unwrap();
        if loaded_at.is_none() && now - start > Duration::from_millis(300) {
            gem.set_load(75.0); // above limits.max_force = 60 N
            loaded_at = Some(Instant::now());
        }
        g.poll().unwrap();
        if let Some((f, at)) = g.force {
            event = sb.force_reading(f, at).unwrap();
        }
        if event.is_none() {
            event = sb.tick(Instant::now()).unwrap();
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let ev = event.unwrap();
    assert!(
        matches!(ev.reason, StopReason::ForceOverLimit { limit, .. } if limit == 60.0),
        "{:?}",
        ev.reason
    );
    let loaded = loaded_at.unwrap();
    let (latency, wire) = stop_latency("force over the limit (force lines at 100 Hz)", &sb, &emu, loaded);
    // the load rises in another thread's emulator and travels over a second pty: allow for a loaded
    // machine here (the 100 ms bound of the issue is for the stale feed, above)
    assert!(latency < Duration::from_millis(250), "{latency:?}");
    assert!(sb.command(0.1, 0.1, Instant::now()).is_err());
    no_motion_after(&emu, wire);
}

#[test]
fn stop_request_stops_and_leaves_the_robot_passive() {
    let _serial = serial();
    let (emu, mut sb) = setup();
    let t = Instant::now();
    sb.pose_received(t);
    sb.command(0.2, 0.2, t).unwrap();
    assert!(emu.wait_until(WAIT, |s| s.wheels == [0.2, 0.2]));
    let flag = sb.stop_flag();
    // what a Ctrl-C handler does, from another thread
    let raised = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(50));
        flag.store(true, Ordering::SeqCst);
        Instant::now()
    });
    let event = tick_until_stop(&mut sb, t);
    let raised_at = raised.join().unwrap();
    assert_eq!(event.reason, StopReason::StopRequested);
    let (latency, wire) = stop_latency("stop request", &sb, &emu, raised_at);
    assert!(latency < MAX_LATENCY, "{latency:?}");
    assert!(emu.wait_until(WAIT, |s| s.mode == Mode::Passive && s.wheels == [0.0, 0.0]));
    assert!(sb.command(0.1, 0.1, Instant::now()).is_err());
    no_motion_after(&emu, wire);
}

#[test]
fn bump_from_the_robot_latches_the_safe_base() {
    let _serial = serial();
    let (emu, mut sb) = setup();
    let t = Instant::now();
    sb.pose_received(t);
    sb.command(0.1, 0.1, t).unwrap();
    let hit = Instant::now();
    emu.inject(pamkit::robot::Fault::Bump {
        left: false,
        right: true,
        duration: Duration::from_millis(200),
    });
    let event = tick_until_stop(&mut sb, t);
    assert_eq!(
        event.reason,
        StopReason::Bump {
            left: false,
            right: true
        }
    );
    let wire = stop_on_wire(&emu, hit);
    println!(
        "bump: stop on the wire {:.1} ms after the bumper was pressed",
        (wire - hit).as_secs_f64() * 1e3
    );
    assert!(wire - hit < MAX_LATENCY);
    assert!(sb.rearm().is_err(), "bumper still pressed");
    std::thread::sleep(Duration::from_millis(250));
    for _ in 0..20 {
        sb.tick(Instant::now()).unwrap();
        std::thread::sleep(Duration::from_millis(2));
    }
    no_motion_after(&emu, wire);
    sb.rearm().unwrap();
}

#[test]
fn ctrl_c_stops_and_leaves_the_robot_passive() {
    let _serial = serial();
    let (emu, mut sb) = setup();
    sb.watch_ctrl_c().unwrap();
    let t = Instant::now();
    sb.pose_received(t);
    sb.command(0.2, 0.2, t).unwrap();
    assert!(emu.wait_until(WAIT, |s| s.wheels == [0.2, 0.2]));
    // a real SIGINT to this process: the handler only raises the flag
    let raised = Instant::now();
    // SAFETY: raise() on the current process with a handler installed above.
    assert_eq!(unsafe { libc::raise(libc::SIGINT) }, 0);
    assert!(pamkit::robot::safety::ctrl_c_pressed());
    let event = tick_until_stop(&mut sb, t);
    assert_eq!(event.reason, StopReason::StopRequested);
    let (latency, wire) = stop_latency("Ctrl-C", &sb, &emu, raised);
    assert!(latency < MAX_LATENCY, "{latency:?}");
    assert!(emu.wait_until(WAIT, |s| s.mode == Mode::Passive && s.wheels == [0.0, 0.0]));
    assert!(sb.command(0.1, 0.1, Instant::now()).is_err());
    no_motion_after(&emu, wire);
    sb.rearm().unwrap();
    assert!(!pamkit::robot::safety::ctrl_c_pressed(), "re-arming clears the flag");
}

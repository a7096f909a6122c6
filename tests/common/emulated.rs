//! The emulated PAM base the safety and tracker tests drive: a Create 2 emulator on a pseudo-terminal,
//! the real driver on it behind the safety layer, and the ways those tests read the stop off the wire.

use std::time::{Duration, Instant};

use pamkit::describe::RobotDesc;
use pamkit::robot::safety::StopEvent;
use pamkit::robot::{
    BaseDriver, Command, Create2Config, Create2Driver, Create2Emulator, EmulatorConfig, SafeBase, SafetyConfig,
};

use super::root;

/// How long any wait in these tests may take before it fails.
pub const WAIT: Duration = Duration::from_secs(10);

/// The shipped PAM robot file.
pub fn robot() -> RobotDesc {
    RobotDesc::from_path(root().join("robots/pam.yaml")).unwrap()
}

/// A Create 2 emulator and, on its pseudo-terminal, the driver (ready: the emulator answered its
/// start-up) behind a [`SafeBase`] configured from the robot file.
pub fn emulated_base() -> (Create2Emulator, SafeBase<Create2Driver>) {
    let emu = Create2Emulator::spawn(EmulatorConfig::default()).unwrap();
    let r = robot();
    let mut cfg = Create2Config::from_robot(&r.file).unwrap();
    cfg.port = emu.path().to_string();
    cfg.settle = Duration::from_millis(2);
    // not a link test: a loaded machine must not pass for a lost link
    cfg.link_timeout = Duration::from_secs(1);
    let mut d = Create2Driver::open(cfg).unwrap();
    let end = Instant::now() + WAIT;
    while !d.ready() {
        assert!(Instant::now() < end, "driver not ready");
        std::thread::sleep(Duration::from_millis(2));
        d.poll().unwrap();
    }
    (emu, SafeBase::new(d, SafetyConfig::from_robot(&r.file)))
}

/// Ticks the safety layer every 2 ms on a fresh pose until it stops the base; fails after [`WAIT`]
/// from `start`.
pub fn tick_until_stop(sb: &mut SafeBase<Create2Driver>, start: Instant) -> StopEvent {
    loop {
        assert!(start.elapsed() < WAIT, "no stop");
        sb.pose_received(Instant::now());
        if let Some(ev) = sb.tick(Instant::now()).unwrap() {
            return ev;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// When the driver finished writing the first stop at or after `since`: the bytes are then in the
/// pseudo-terminal, readable at the far end, i.e. on the wire. (The emulator's own arrival stamp,
/// [`stop_on_wire`], adds its thread's scheduling delay, which on two busy cores reached 114 and
/// 414 ms in 2 of 20 runs; a Create 2's own microcontroller has no such delay. BENCHMARKS.md.)
pub fn stop_written(sb: &SafeBase<Create2Driver>, since: Instant) -> Instant {
    sb.base()
        .sent()
        .iter()
        .find(|(t, c)| *t >= since && *c == Command::stop_wheels())
        .expect("the driver wrote a stop")
        .0
}

/// Arrival time at the emulator of the first stop at or after `since`.
pub fn stop_on_wire(emu: &Create2Emulator, since: Instant) -> Instant {
    emu.wait_for(since, WAIT, |c| *c == Command::stop_wheels())
        .expect("a stop reached the emulator")
        .0
}

/// Prints `what`'s stop latency after `since` (written by the driver, and read by the emulator's
/// thread) and returns the written latency and the stop's arrival at the emulator.
pub fn stop_latency(
    what: &str,
    sb: &SafeBase<Create2Driver>,
    emu: &Create2Emulator,
    since: Instant,
) -> (Duration, Instant) {
    let latency = stop_written(sb, since).saturating_duration_since(since);
    let wire = stop_on_wire(emu, since);
    println!(
        "{what}: stop on the wire {:.1} ms later (read by the emulator's thread after {:.1} ms)",
        latency.as_secs_f64() * 1e3,
        wire.saturating_duration_since(since).as_secs_f64() * 1e3
    );
    (latency, wire)
}

/// Fails when a motion command reached the emulator after the first stop at or after `since`.
pub fn no_motion_after(emu: &Create2Emulator, since: Instant) {
    // commands that arrived in one read share a time stamp: go by order after the stop
    let rx = emu.received();
    let stop = rx
        .iter()
        .position(|(t, c)| *t >= since && *c == Command::stop_wheels())
        .expect("a stop");
    let moving: Vec<_> = rx[stop..].iter().filter(|(_, c)| c.is_motion()).collect();
    assert!(moving.is_empty(), "motion after the stop: {moving:?}");
}

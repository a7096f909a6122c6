//! Safety watchdogs: every fault stops the base and latches, and no motion goes out until
//! [`SafeBase::rearm`].
//!
//! | fault | trips when |
//! |---|---|
//! | stale pose | no pose within `safety.feed_timeout_ms` of the last one (and before the first, no motion) |
//! | stale command | the base is moving and no command came within `safety.command_timeout_ms` |
//! | bump, cliff, wheel drop, fall back to Passive, lost link | the base driver reports it |
//! | force | the load cell reads more than `limits.max_force` (either sign) |
//! | stop request | [`Supervisor::stop_flag`] is raised, or Ctrl-C pressed ([`SafeBase::watch_ctrl_c`]): stop and leave the base Passive |
//!
//! Wheel commands are also scaled down to `limits.max_speed` ([`limit_speed`]).
//!
//! [`SafeBase::tick`] must run often (every few ms): it polls the base, checks the watchdogs and on a
//! fault writes the stop at once, returning a [`StopEvent`] with the time the fault became due and the
//! time the stop was written, so the fault-to-wire latency can be measured. While latched it repeats
//! the stop every [`RESEND_STOP`].

use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::clock::Clock;
use super::create2::driver::BaseDriver;
use super::error::{Result, RobotError};
use crate::describe::RobotFile;

/// While latched, the stop is written again this often.
pub const RESEND_STOP: Duration = Duration::from_millis(250);

/// Why the base was stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// No fresh pose.
    StalePose {
        /// Age of the last pose (ms).
        age_ms: u64,
        /// The limit (ms).
        limit_ms: u64,
    },
    /// No fresh command while moving.
    StaleCommand {
        /// Age of the last command (ms).
        age_ms: u64,
        /// The limit (ms).
        limit_ms: u64,
    },
    /// A bumper.
    Bump {
        /// Left bumper.
        left: bool,
        /// Right bumper.
        right: bool,
    },
    /// A cliff sensor (left, front left, front right, right).
    Cliff {
        /// Which sensors.
        cliffs: [bool; 4],
    },
    /// A wheel drop.
    WheelDrop {
        /// Left wheel.
        left: bool,
        /// Right wheel.
        right: bool,
    },
    /// The robot left Safe/Full mode by itself.
    FellBack {
        /// The mode it is in.
        mode: super::create2::mode::Mode,
    },
    /// The link to the base was lost.
    LinkLost {
        /// How it showed.
        reason: String,
    },
    /// The load cell read above the limit.
    ForceOverLimit {
        /// Reading (N).
        force: f64,
        /// Limit (N).
        limit: f64,
    },
    /// An explicit stop (Ctrl-C).
    StopRequested,
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopReason::StalePose { age_ms, limit_ms } => {
                write!(f, "no fresh pose for {age_ms} ms (limit {limit_ms} ms)")
            }
            StopReason::StaleCommand { age_ms, limit_ms } => {
                write!(f, "no fresh command for {age_ms} ms (limit {limit_ms} ms)")
            }
            StopReason::Bump { left, right } => write!(f, "bump (left {left}, right {right})"),
            StopReason::Cliff { cliffs } => write!(f, "cliff (left, front left, front right, right: {cliffs:?})"),
            StopReason::WheelDrop { left, right } => write!(f, "wheel drop (left {left}, right {right})"),
            StopReason::FellBack { mode } => write!(f, "robot fell back to {mode:?} mode"),
            StopReason::LinkLost { reason } => write!(f, "link lost: {reason}"),
            StopReason::ForceOverLimit { force, limit } => {
                write!(f, "force {force:.1} N above the limit of {limit:.1} N")
            }
            StopReason::StopRequested => write!(f, "stop requested"),
        }
    }
}

/// Watchdog limits.
#[derive(Debug, Clone, PartialEq)]
pub struct SafetyConfig {
    /// Pose age limit.
    pub feed_timeout: Duration,
    /// Command age limit while moving.
    pub command_timeout: Duration,
    /// Force limit (N).
    pub max_force: f64,
    /// Fastest a wheel may be commanded (m/s, `limits.max_speed`); faster commands are scaled down,
    /// keeping their curvature.
    pub max_speed: f64,
}

impl SafetyConfig {
    /// From the robot file's `safety` and `limits` sections.
    pub fn from_robot(robot: &RobotFile) -> Self {
        Self {
            feed_timeout: Duration::from_millis(robot.safety.feed_timeout_ms),
            command_timeout: Duration::from_millis(robot.safety.command_timeout_ms),
            max_force: robot.limits.max_force,
            max_speed: robot.limits.max_speed,
        }
    }
}

/// The watchdogs without a base: feed it events, ask it what is due.
#[derive(Debug)]
pub struct Supervisor {
    cfg: SafetyConfig,
    last_pose: Option<Instant>,
    last_command: Option<Instant>,
    moving: bool,
    force_fault: Option<(StopReason, Instant)>,
    stop: Arc<AtomicBool>,
    latched: Option<StopReason>,
    ctrl_c: bool,
}

impl Supervisor {
    /// Watchdogs with these limits; nothing seen yet, so no motion until a pose arrives.
    pub fn new(cfg: SafetyConfig) -> Self {
        Self {
            cfg,
            last_pose: None,
            last_command: None,
            moving: false,
            force_fault: None,
            stop: Arc::new(AtomicBool::new(false)),
            latched: None,
            ctrl_c: false,
        }
    }

    /// Also stop when Ctrl-C is pressed (see [`install_ctrl_c_handler`]).
    pub fn watch_ctrl_c(&mut self) {
        self.ctrl_c = true;
    }

    /// The limits.
    pub fn config(&self) -> &SafetyConfig {
        &self.cfg
    }

    /// The flag a Ctrl-C handler (or any thread) raises to stop.
    pub fn stop_flag(&self) -> Arc<AtomicBool> {
        self.stop.clone()
    }

    /// A fresh pose arrived.
    pub fn pose(&mut self, now: Instant) {
        self.last_pose = Some(now);
    }

    /// A fresh command arrived; `moving` tells whether it asks for motion.
    pub fn command(&mut self, now: Instant, moving: bool) {
        self.last_command = Some(now);
        self.moving = moving;
    }

    /// A load-cell reading (N).
    pub fn force(&mut self, newtons: f64, now: Instant) {
        if (!newtons.is_finite() || newtons.abs() > self.cfg.max_force) && self.force_fault.is_none() {
            self.force_fault = Some((
                StopReason::ForceOverLimit {
                    force: newtons,
                    limit: self.cfg.max_force,
                },
                now,
            ));
        }
    }

    /// The latched fault, if any.
    pub fn latched(&self) -> Option<&StopReason> {
        self.latched.as_ref()
    }

    /// Whether a command may move the base now.
    pub fn permits_motion(&self, now: Instant) -> bool {
        self.latched.is_none()
            && self
                .last_pose
                .is_some_and(|t| now.saturating_duration_since(t) <= self.cfg.feed_timeout)
    }

    /// Check every watchdog at `now`; a newly tripped fault is latched and returned with the time
    /// it became due.
    pub fn check(&mut self, now: Instant) -> Option<(StopReason, Instant)> {
        if self.latched.is_some() {
            return None;
        }
        let due = if self.stop.load(Ordering::SeqCst) || (self.ctrl_c && ctrl_c_pressed()) {
            Some((StopReason::StopRequested, now))
        } else if let Some(f) = self.force_fault.take() {
            Some(f)
        } else if let Some(t) = self
            .last_pose
            .filter(|t| now.saturating_duration_since(*t) > self.cfg.feed_timeout)
        {
            Some((
                StopReason::StalePose {
                    age_ms: now.saturating_duration_since(t).as_millis() as u64,
                    limit_ms: self.cfg.feed_timeout.as_millis() as u64,
                },
                t + self.cfg.feed_timeout,
            ))
        } else if let Some(t) = self
            .last_command
            .filter(|t| self.moving && now.saturating_duration_since(*t) > self.cfg.command_timeout)
        {
            Some((
                StopReason::StaleCommand {
                    age_ms: now.saturating_duration_since(t).as_millis() as u64,
                    limit_ms: self.cfg.command_timeout.as_millis() as u64,
                },
                t + self.cfg.command_timeout,
            ))
        } else {
            None
        };
        if let Some((r, _)) = &due {
            self.latched = Some(r.clone());
            self.moving = false;
        }
        due
    }

    /// Latch a fault found elsewhere (the base).
    pub fn latch(&mut self, reason: StopReason) {
        if self.latched.is_none() {
            self.latched = Some(reason);
        }
        self.moving = false;
    }

    /// Clear the latch; the pose and command clocks restart, so motion needs a fresh pose first.
    pub fn rearm(&mut self) {
        self.latched = None;
        self.last_pose = None;
        self.last_command = None;
        self.moving = false;
        self.force_fault = None;
        self.stop.store(false, Ordering::SeqCst);
        if self.ctrl_c {
            CTRL_C.store(false, Ordering::SeqCst);
        }
    }
}

/// Scale wheel speeds down so neither exceeds `max` (same curvature); non-finite speeds stop.
pub fn limit_speed(left: f64, right: f64, max: f64) -> (f64, f64) {
    if !left.is_finite() || !right.is_finite() || !max.is_finite() || max <= 0.0 {
        return (0.0, 0.0);
    }
    let top = left.abs().max(right.abs());
    if top <= max {
        (left, right)
    } else {
        (left * max / top, right * max / top)
    }
}

static CTRL_C: AtomicBool = AtomicBool::new(false);

extern "C" fn on_sigint(_: libc::c_int) {
    CTRL_C.store(true, Ordering::SeqCst);
}

/// The real-time priority [`realtime_priority`] asks for (SCHED_FIFO, 1-99).
pub const REALTIME_PRIORITY: i32 = 10;

/// Run the calling thread at real-time priority ([`REALTIME_PRIORITY`] under SCHED_FIFO), as the
/// thread that runs the watchdogs on the robot should: on a busy machine a thread of normal priority
/// can wait hundreds of milliseconds for a core, and a stale feed's stop waits with it. Returns
/// whether the system granted it (it needs root or an `rtprio` limit); without it the thread runs
/// on at normal priority. The thread must sleep between ticks, as [`SafeBase::tick`]'s callers do.
pub fn realtime_priority() -> bool {
    let param = libc::sched_param {
        sched_priority: REALTIME_PRIORITY,
    };
    // SAFETY: sets the scheduling policy of the calling thread, with a parameter this call owns.
    unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) == 0 }
}

/// Install a SIGINT (Ctrl-C) handler that only raises a flag; every [`Supervisor`] that
/// [`Supervisor::watch_ctrl_c`] then stops its base and leaves it Passive on the next tick.
pub fn install_ctrl_c_handler() -> Result<()> {
    let handler = on_sigint as extern "C" fn(libc::c_int);
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    let prev = unsafe { libc::signal(libc::SIGINT, handler as libc::sighandler_t) };
    if prev == libc::SIG_ERR {
        return Err(RobotError::Config {
            key: "SIGINT".into(),
            reason: format!("cannot install the Ctrl-C handler: {}", std::io::Error::last_os_error()),
        });
    }
    Ok(())
}

/// Whether Ctrl-C was pressed since the handler was installed (or last re-armed).
pub fn ctrl_c_pressed() -> bool {
    CTRL_C.load(Ordering::SeqCst)
}

/// A stop the watchdogs or the base caused.
#[derive(Debug, Clone, PartialEq)]
pub struct StopEvent {
    /// Why.
    pub reason: StopReason,
    /// When the fault became due (deadline passed, or detected).
    pub fault_at: Instant,
    /// When the stop command was written.
    pub sent_at: Instant,
}

impl StopEvent {
    /// Time from fault to stop written.
    pub fn latency(&self) -> Duration {
        self.sent_at.saturating_duration_since(self.fault_at)
    }
}

/// A base behind the watchdogs: the only way the robot layer moves a base.
#[derive(Debug)]
pub struct SafeBase<D: BaseDriver> {
    base: D,
    sup: Supervisor,
    last_stop: Option<Instant>,
    events: Vec<StopEvent>,
    clock: Clock,
}

impl<D: BaseDriver> SafeBase<D> {
    /// Wrap a base (on the wall clock).
    pub fn new(base: D, cfg: SafetyConfig) -> Self {
        Self {
            base,
            sup: Supervisor::new(cfg),
            last_stop: None,
            events: Vec::new(),
            clock: Clock::Real,
        }
    }

    /// Time the watchdogs and the stops by `clock` (a simulated one for a rig of emulators, see
    /// [`crate::robot::clock`]).
    pub fn set_clock(&mut self, clock: Clock) {
        self.clock = clock;
    }

    /// The base.
    pub fn base(&self) -> &D {
        &self.base
    }

    /// The base, mutably (for its own non-motion calls).
    pub fn base_mut(&mut self) -> &mut D {
        &mut self.base
    }

    /// The watchdogs.
    pub fn supervisor(&self) -> &Supervisor {
        &self.sup
    }

    /// Stop and leave the base Passive when Ctrl-C is pressed (installs the handler).
    pub fn watch_ctrl_c(&mut self) -> Result<()> {
        install_ctrl_c_handler()?;
        self.sup.watch_ctrl_c();
        Ok(())
    }

    /// The flag that requests a stop (hand it to a Ctrl-C handler).
    pub fn stop_flag(&self) -> Arc<AtomicBool> {
        self.sup.stop_flag()
    }

    /// Every stop so far.
    pub fn events(&self) -> &[StopEvent] {
        &self.events
    }

    /// The latched fault, if any.
    pub fn latched(&self) -> Option<&StopReason> {
        self.sup.latched()
    }

    /// A fresh pose arrived.
    pub fn pose_received(&mut self, now: Instant) {
        self.sup.pose(now);
    }

    /// A load-cell reading (N); above the limit, the next tick stops the base.
    pub fn force_reading(&mut self, newtons: f64, now: Instant) -> Result<Option<StopEvent>> {
        self.sup.force(newtons, now);
        self.tick(now)
    }

    /// Command wheel speeds (m/s). Refused (and the base kept stopped) while latched or without a
    /// fresh pose.
    pub fn command(&mut self, left: f64, right: f64, now: Instant) -> Result<()> {
        if let Some(r) = self.sup.latched() {
            return Err(RobotError::Latched { fault: r.to_string() });
        }
        if !self.sup.permits_motion(now) {
            return Err(RobotError::Latched {
                fault: "no fresh pose yet".into(),
            });
        }
        let (left, right) = limit_speed(left, right, self.sup.cfg.max_speed);
        let moving = left != 0.0 || right != 0.0;
        self.base.drive(left, right)?;
        self.sup.command(now, moving);
        Ok(())
    }

    /// Poll the base and check every watchdog; on a new fault, stop at once.
    pub fn tick(&mut self, now: Instant) -> Result<Option<StopEvent>> {
        self.base.poll()?;
        let due = match self.sup.check(self.clock.now().max(now)) {
            Some(d) => Some(d),
            None if self.sup.latched().is_none() => self.base.state().fault.clone().map(|r| {
                self.sup.latch(r.clone());
                (r, now)
            }),
            None => None,
        };
        if let Some((reason, fault_at)) = due {
            let requested = reason == StopReason::StopRequested;
            // the stop goes out first, before anything else
            let _ = self.base.latch(reason.clone());
            let sent_at = self.clock.now();
            if requested {
                let _ = self.base.shutdown();
            }
            self.last_stop = Some(sent_at);
            let ev = StopEvent {
                reason,
                fault_at,
                sent_at,
            };
            self.events.push(ev.clone());
            return Ok(Some(ev));
        }
        if self.sup.latched().is_some()
            && self
                .last_stop
                .is_none_or(|t| now.saturating_duration_since(t) >= RESEND_STOP)
        {
            let _ = self.base.stop();
            self.last_stop = Some(now);
        }
        Ok(None)
    }

    /// Clear the latch once the base can re-arm (its fault gone); motion then needs a fresh pose.
    pub fn rearm(&mut self) -> Result<()> {
        self.base.rearm()?;
        self.sup.rearm();
        self.last_stop = None;
        Ok(())
    }

    /// Stop and leave the base passive.
    pub fn shutdown(&mut self) -> Result<()> {
        self.sup.latch(StopReason::StopRequested);
        self.base.shutdown()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::create2::driver::SimBase;

    fn cfg() -> SafetyConfig {
        SafetyConfig {
            feed_timeout: Duration::from_millis(200),
            command_timeout: Duration::from_millis(300),
            max_force: 60.0,
            max_speed: 0.3,
        }
    }

    #[test]
    fn speed_limit_keeps_curvature() {
        assert_eq!(limit_speed(0.1, 0.2, 0.3), (0.1, 0.2));
        let (l, r) = limit_speed(0.3, 0.6, 0.3);
        assert!((l - 0.15).abs() < 1e-12 && (r - 0.3).abs() < 1e-12);
        assert_eq!(limit_speed(-0.6, 0.6, 0.3), (-0.3, 0.3));
        assert_eq!(limit_speed(f64::NAN, 0.1, 0.3), (0.0, 0.0));
        let mut s = SafeBase::new(SimBase::new([0.0; 3], 0.235, 0.5), cfg());
        s.pose_received(Instant::now());
        s.command(0.5, 0.5, Instant::now()).unwrap();
        assert_eq!(s.base().state().commanded, [0.3, 0.3]);
    }

    #[test]
    fn no_motion_before_a_pose() {
        let mut s = SafeBase::new(SimBase::new([0.0; 3], 0.235, 0.5), cfg());
        let t = Instant::now();
        assert!(s.command(0.1, 0.1, t).is_err());
        s.pose_received(t);
        s.command(0.1, 0.1, t).unwrap();
    }

    #[test]
    fn stale_pose_trips_and_latches() {
        let mut s = SafeBase::new(SimBase::new([0.0; 3], 0.235, 0.5), cfg());
        let t0 = Instant::now();
        s.pose_received(t0);
        s.command(0.1, 0.1, t0).unwrap();
        let mut sup = Supervisor::new(cfg());
        sup.pose(t0);
        assert!(sup.check(t0 + Duration::from_millis(150)).is_none());
        let (r, due) = sup.check(t0 + Duration::from_millis(201)).unwrap();
        assert!(matches!(r, StopReason::StalePose { limit_ms: 200, .. }));
        assert_eq!(due, t0 + Duration::from_millis(200));
        // SafeBase: wait for real time to pass the limit
        std::thread::sleep(Duration::from_millis(210));
        let ev = s.tick(Instant::now()).unwrap().expect("a stop");
        assert!(matches!(ev.reason, StopReason::StalePose { .. }));
        assert_eq!(s.base().state().commanded, [0.0, 0.0]);
        let now = Instant::now();
        s.pose_received(now);
        assert!(s.command(0.1, 0.1, now).is_err(), "latched until re-armed");
        s.rearm().unwrap();
        assert!(s.command(0.1, 0.1, now).is_err(), "needs a fresh pose after re-arming");
        s.pose_received(Instant::now());
        s.command(0.1, 0.1, Instant::now()).unwrap();
    }

    #[test]
    fn stale_command_only_while_moving() {
        let mut sup = Supervisor::new(SafetyConfig {
            feed_timeout: Duration::from_secs(10),
            ..cfg()
        });
        let t0 = Instant::now();
        sup.pose(t0);
        sup.command(t0, false);
        assert!(sup.check(t0 + Duration::from_millis(500)).is_none());
        sup.command(t0, true);
        let (r, _) = sup.check(t0 + Duration::from_millis(301)).unwrap();
        assert!(matches!(r, StopReason::StaleCommand { limit_ms: 300, .. }));
    }

    #[test]
    fn force_and_stop_request() {
        let mut s = SafeBase::new(SimBase::new([0.0; 3], 0.235, 0.5), cfg());
        let t = Instant::now();
        s.pose_received(t);
        s.command(0.1, 0.1, t).unwrap();
        assert!(s.force_reading(59.0, t).unwrap().is_none());
        let ev = s.force_reading(-61.0, t).unwrap().expect("stop");
        assert!(matches!(ev.reason, StopReason::ForceOverLimit { .. }));
        assert!(s.command(0.1, 0.1, t).is_err());
        s.rearm().unwrap();
        s.pose_received(Instant::now());
        s.command(0.1, 0.1, Instant::now()).unwrap();
        assert!(s.force_reading(f64::NAN, Instant::now()).unwrap().is_some());
        s.rearm().unwrap();
        s.pose_received(Instant::now());
        s.command(0.1, 0.1, Instant::now()).unwrap();
        s.stop_flag().store(true, Ordering::SeqCst);
        let ev = s.tick(Instant::now()).unwrap().expect("stop");
        assert_eq!(ev.reason, StopReason::StopRequested);
        assert!(s.base().is_passive());
        assert!(s.command(0.1, 0.1, Instant::now()).is_err());
    }

    #[test]
    fn base_fault_latches_supervisor() {
        let mut s = SafeBase::new(SimBase::new([0.0; 3], 0.235, 0.5), cfg());
        let t = Instant::now();
        s.pose_received(t);
        s.command(0.1, 0.1, t).unwrap();
        s.base_mut().set_bump(false, true);
        let ev = s.tick(Instant::now()).unwrap().expect("stop");
        assert!(matches!(ev.reason, StopReason::Bump { right: true, .. }));
        assert!(s.rearm().is_err(), "bumper still pressed");
        s.base_mut().set_bump(false, false);
        s.rearm().unwrap();
    }
}

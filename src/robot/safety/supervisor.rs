//! The watchdogs without a base ([`Supervisor`]): fed the pose, command and load-cell events, it
//! checks which fault is due and latches it until re-armed. Beside it the process-wide Ctrl-C flag a
//! supervisor can watch ([`install_ctrl_c_handler`]) and the real-time priority of the thread that
//! runs the watchdogs ([`realtime_priority`]).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use super::faults::{SafetyConfig, StopReason};
use crate::robot::error::{Result, RobotError};

/// The watchdogs without a base: feed it events, ask it what is due.
#[derive(Debug)]
pub struct Supervisor {
    pub(super) cfg: SafetyConfig,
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
/// on at normal priority. The thread must sleep between ticks, as
/// [`SafeBase::tick`](super::SafeBase::tick)'s callers do.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::safety::tests::cfg;
    use std::time::Duration;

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
}

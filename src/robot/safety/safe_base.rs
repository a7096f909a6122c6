//! A base behind the watchdogs ([`SafeBase`]), the only way the robot layer moves a base: wheel
//! commands go out only while nothing is latched and a fresh pose came, scaled down to the speed limit
//! ([`limit_speed`]); [`SafeBase::tick`] polls the base, runs the [`Supervisor`]'s checks and on a
//! fault writes the stop at once, repeating it every [`RESEND_STOP`] while latched.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::faults::{SafetyConfig, StopEvent, StopReason};
use super::supervisor::{install_ctrl_c_handler, Supervisor};
use crate::robot::clock::Clock;
use crate::robot::create2::driver::BaseDriver;
use crate::robot::error::{Result, RobotError};

/// While latched, the stop is written again this often.
pub const RESEND_STOP: Duration = Duration::from_millis(250);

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
    use crate::robot::safety::tests::cfg;
    use std::sync::atomic::Ordering;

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

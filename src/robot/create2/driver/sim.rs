//! [`SimBase`]: a simulated differential-drive base behind [`BaseDriver`], with the Create 2
//! driver's latching behaviour and no serial port (the smallest implementation of the trait).

use std::time::Instant;

use super::{BaseDriver, BaseState, LinkState};
use crate::robot::create2::mode::Mode;
use crate::robot::create2::odometry::Odometry;
use crate::robot::error::{Result, RobotError};
use crate::robot::safety::StopReason;

/// A simulated differential-drive base with the same latching behaviour (no serial port).
#[derive(Debug, Clone)]
pub struct SimBase {
    state: BaseState,
    wheel_base: f64,
    max_wheel_speed: f64,
    pose: [f64; 3],
    last: Instant,
    passive: bool,
}

impl SimBase {
    /// A simulated base at `pose` with the given wheel base and top wheel speed.
    pub fn new(pose: [f64; 3], wheel_base: f64, max_wheel_speed: f64) -> Self {
        let state = BaseState {
            link: LinkState::Up,
            mode: Some(Mode::Safe),
            last_frame: Some(Instant::now()),
            odometry: pose,
            ..BaseState::default()
        };
        Self {
            state,
            wheel_base,
            max_wheel_speed,
            pose,
            last: Instant::now(),
            passive: false,
        }
    }

    /// The true pose.
    pub fn pose(&self) -> [f64; 3] {
        self.pose
    }

    /// Whether it was left passive by [`BaseDriver::shutdown`].
    pub fn is_passive(&self) -> bool {
        self.passive
    }

    /// Press or release the bumpers (a test hook).
    pub fn set_bump(&mut self, left: bool, right: bool) {
        let v = (self.state.sensors.get(7) & !3) | u16::from(right) | (u16::from(left) << 1);
        self.state.sensors.set(7, v);
    }
}

impl BaseDriver for SimBase {
    fn drive(&mut self, left: f64, right: f64) -> Result<()> {
        if let Some(f) = &self.state.fault {
            return Err(RobotError::Latched { fault: f.to_string() });
        }
        let lim = self.max_wheel_speed;
        let c = |v: f64| if v.is_finite() { v.clamp(-lim, lim) } else { 0.0 };
        self.state.commanded = [c(left), c(right)];
        self.passive = false;
        Ok(())
    }

    fn stop(&mut self) -> Result<()> {
        self.state.commanded = [0.0; 2];
        Ok(())
    }

    fn poll(&mut self) -> Result<()> {
        let now = Instant::now();
        let dt = now.duration_since(self.last).as_secs_f64();
        self.last = now;
        let [l, r] = self.state.commanded;
        let mut o = Odometry::new(1.0, 1.0, self.wheel_base);
        o.pose = self.pose;
        o.integrate(l * dt, r * dt);
        self.pose = o.pose;
        self.state.odometry = o.pose;
        self.state.last_frame = Some(now);
        if self.state.fault.is_none() && self.state.sensors.any_bump() {
            let s = &self.state.sensors;
            let reason = StopReason::Bump {
                left: s.bump_left(),
                right: s.bump_right(),
            };
            self.latch(reason)?;
        }
        Ok(())
    }

    fn state(&self) -> &BaseState {
        &self.state
    }

    fn latch(&mut self, reason: StopReason) -> Result<()> {
        if self.state.fault.is_none() {
            self.state.fault = Some(reason);
        }
        self.state.commanded = [0.0; 2];
        Ok(())
    }

    fn rearm(&mut self) -> Result<()> {
        if self.state.sensors.any_bump() {
            return Err(RobotError::Latched {
                fault: "cannot re-arm: a bumper is pressed".into(),
            });
        }
        self.state.fault = None;
        Ok(())
    }

    fn shutdown(&mut self) -> Result<()> {
        self.latch(StopReason::StopRequested)?;
        self.passive = true;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;

    #[test]
    fn sim_base_latches_on_bump_until_rearmed() {
        let mut b = SimBase::new([0.0; 3], 0.235, 0.5);
        b.drive(0.2, 0.2).unwrap();
        std::thread::sleep(Duration::from_millis(20));
        b.poll().unwrap();
        assert!(b.pose()[0] > 0.0);
        b.set_bump(true, false);
        b.poll().unwrap();
        assert!(matches!(
            b.state().fault,
            Some(StopReason::Bump {
                left: true,
                right: false
            })
        ));
        assert_eq!(b.state().commanded, [0.0, 0.0]);
        assert!(b.drive(0.1, 0.1).is_err());
        assert!(b.rearm().is_err());
        b.set_bump(false, false);
        b.rearm().unwrap();
        b.drive(0.1, 0.1).unwrap();
        b.shutdown().unwrap();
        assert!(b.is_passive() && b.state().commanded == [0.0, 0.0]);
    }
}

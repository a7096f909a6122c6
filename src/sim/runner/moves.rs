//! What the robot does within one MPC step, each move a run of fine steps ([`Loop::fine`]): travel
//! along the planned path ([`Loop::travel`]: turning in place toward each segment, then driving it),
//! the approach to a leg and its grasp ([`Loop::grasp`]), the push or pull ([`Loop::push`]), braking
//! a held leg before letting go ([`Loop::brake`]), backing off ([`Loop::back_off`]) and holding
//! still ([`Loop::hold`]).

use super::fine::Grip;
use super::{wrap, Loop};
use crate::geometry::Point;
use crate::robot::force_law::{at_rest, ForceLaw};
use crate::robot::run::{back_off_distance, BRAKE_RELEASE_CLEARANCE, CLEARANCE_GUARD};
use crate::sim::SimError;

/// The longest the base drives on from the end of its travel to a leg's grasp pose (s).
const APPROACH_LIMIT: f64 = 30.0;

impl Loop<'_> {
    /// From the end of its travel the base drives on to the grasp pose of `force` at `leg` (the object
    /// may have drifted during the travel), then closes the gripper for `grasp_time`; returns whether
    /// it grasped. The approach ends early at the run's time limit (the run ends after this step) or
    /// after [`APPROACH_LIMIT`] (a leg that outruns the wheels is grasped where the base got to). When
    /// the way to a grasp pose that moved with the object would bring the robot's disc closer than
    /// [`CLEARANCE_GUARD`] to the scene, the base stops there and does not grasp: the next MPC step
    /// plans again from where the robot is, holding nothing, so its way is planned around the scene.
    pub(super) fn grasp(&mut self, leg: usize, force: [f64; 2], clear: &mut (f64, f64)) -> Result<bool, SimError> {
        let st = &self.sim.settings;
        self.arrived = false;
        self.blocked = false;
        let until = (self.t + APPROACH_LIMIT).min(st.max_time);
        while !self.arrived && !self.blocked && self.t < until - 1e-9 {
            self.fine(Grip::Approach(leg, force), st.fine_dt, clear)?;
        }
        if self.blocked {
            return Ok(false);
        }
        let closing = st.grasp_time.max(st.fine_dt);
        Ok(!self.hold_until(Grip::Approach(leg, force), closing, clear, |lp, _| lp.blocked)?)
    }

    /// Pushes or pulls `leg` with `force` for `duration` in fine steps under the executor's force
    /// tracking; returns whether it ended early, crowded: the robot's disc closer than
    /// [`CLEARANCE_GUARD`] to the scene (`pamkit run` then holds still and re-grasps).
    pub(super) fn push(
        &mut self,
        leg: usize,
        force: [f64; 2],
        duration: f64,
        clear: &mut (f64, f64),
    ) -> Result<bool, SimError> {
        self.hold_until(Grip::Hold(leg, force), duration, clear, |_, robot_clearance| {
            robot_clearance < CLEARANCE_GUARD
        })
    }

    /// Having let go of a leg, the base backs straight off along its heading by
    /// [`back_off_distance`] ([`STANDOFF`](crate::robot::collect::STANDOFF), less where that would bring it near the scene) at its speed,
    /// as `pamkit run` does, while the object coasts.
    pub(super) fn back_off(&mut self, clear: &mut (f64, f64)) -> Result<(), SimError> {
        let sim = self.sim;
        let d = back_off_distance(&sim.scene, sim.robot.file.base.radius, self.robot);
        if d <= 0.0 {
            return Ok(());
        }
        let [x, y, heading] = self.robot;
        let to = [x - d * heading.cos(), y - d * heading.sin()];
        self.drive_line([x, y], to, heading, clear)
    }

    /// Drives the base in a straight line from `a` to `b` with its heading at `heading`, at its speed,
    /// while the object coasts.
    fn drive_line(&mut self, a: Point, b: Point, heading: f64, clear: &mut (f64, f64)) -> Result<(), SimError> {
        self.drive_line_until(a, b, heading, clear, f64::INFINITY).map(|_| ())
    }

    /// [`Self::drive_line`] that stops where it is once the clock reaches `until`; returns whether it
    /// reached `b`.
    fn drive_line_until(
        &mut self,
        a: Point,
        b: Point,
        heading: f64,
        clear: &mut (f64, f64),
        until: f64,
    ) -> Result<bool, SimError> {
        let sim = self.sim;
        let speed = sim.robot.file.limits.max_speed.min(sim.robot.file.base.max_wheel_speed);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        if len < 1e-9 || speed <= 0.0 {
            return Ok(true);
        }
        let n = (len / (speed * sim.settings.fine_dt)).ceil().max(1.0) as usize;
        for i in 1..=n {
            if self.t >= until - 1e-9 {
                return Ok(false);
            }
            let f = i as f64 / n as f64;
            self.robot = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), heading];
            self.fine(Grip::Free, len / n as f64 / speed, clear)?;
        }
        Ok(true)
    }

    /// Does `grip` for `duration` in fine steps.
    pub(super) fn hold(&mut self, grip: Grip, duration: f64, clear: &mut (f64, f64)) -> Result<(), SimError> {
        self.hold_until(grip, duration, clear, |_, _| false).map(|_| ())
    }

    /// Does `grip` for `duration` in fine steps, or until `stop(self, robot clearance)` holds after
    /// one; returns whether it stopped early.
    fn hold_until(
        &mut self,
        grip: Grip,
        duration: f64,
        clear: &mut (f64, f64),
        stop: impl Fn(&Self, f64) -> bool,
    ) -> Result<bool, SimError> {
        let n = (duration / self.sim.settings.fine_dt).round().max(1.0) as usize;
        for _ in 0..n {
            let c = self.fine(grip, duration / n as f64, clear)?;
            if stop(self, c) {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Still holding `leg`, damps the leg's velocity with up to the robot's force limit (its component
    /// along the heading, by `Pam::force_step`'s law, the base facing the leg) until the object is nearly
    /// at rest (or `brake_time` has passed, or the base, which follows the leg as far as its wheels allow,
    /// comes within
    /// [`BRAKE_RELEASE_CLEARANCE`] of an obstacle or a wall).
    pub(super) fn brake(&mut self, leg: usize, clear: &mut (f64, f64)) -> Result<(), SimError> {
        let sim = self.sim;
        let st = &sim.settings;
        let law = ForceLaw::of(&sim.robot.file);
        let mut t = 0.0;
        while t < st.brake_time - 1e-12 {
            if at_rest(&self.s) {
                break;
            }
            // the base moves with the leg while braking: release early rather than drive it into an
            // obstacle or a wall (it moves at most max_wheel_speed / 120 Hz ~ 4 mm per fine step)
            if sim.world.robot([self.robot[0], self.robot[1]]).distance < BRAKE_RELEASE_CLEARANCE {
                break;
            }
            let f = law.brake_force(&self.s, sim.object.legs[leg].at);
            self.fine(Grip::Brake(leg, f), st.fine_dt, clear)?;
            t += st.fine_dt;
        }
        Ok(())
    }

    /// Drives the robot along `path` at its speed while the object coasts, turning in place toward each
    /// segment first, until the clock reaches `until`; returns the distance driven and whether the
    /// robot reached the path's end.
    pub(super) fn travel(
        &mut self,
        path: &[Point],
        clear: &mut (f64, f64),
        until: f64,
    ) -> Result<(f64, bool), SimError> {
        let h = self.sim.settings.fine_dt;
        let mut dist = 0.0;
        let start = [self.robot[0], self.robot[1]];
        let pts: Vec<Point> = std::iter::once(start).chain(path.iter().copied()).collect();
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            if len < 1e-9 {
                continue;
            }
            let heading = (b[1] - a[1]).atan2(b[0] - a[0]);
            // the base turns in place toward the segment at its wheels' limit, then drives it
            let (h0, turn) = (self.robot[2], wrap(heading - self.robot[2]));
            let tt = self.wheels.swing_time(0.0, turn);
            if tt > 0.0 {
                let n = (tt / h).ceil().max(1.0) as usize;
                for i in 1..=n {
                    if self.t >= until - 1e-9 {
                        return Ok((dist, false));
                    }
                    self.robot[2] = wrap(h0 + turn * i as f64 / n as f64);
                    self.fine(Grip::Free, tt / n as f64, clear)?;
                }
            }
            let at = [self.robot[0], self.robot[1]];
            let done = self.drive_line_until(a, b, heading, clear, until)?;
            if !done {
                return Ok((dist + (self.robot[0] - at[0]).hypot(self.robot[1] - at[1]), false));
            }
            dist += len;
        }
        Ok((dist, true))
    }
}

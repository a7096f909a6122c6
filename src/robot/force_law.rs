//! The force-control laws of a base holding a leg, as pure functions of the tracked poses and the
//! load-cell reading: [`Pam::force_step`](super::Pam::force_step) and
//! [`Pam::force_track`](super::Pam::force_track) run them on the robot, and the closed-loop simulator
//! ([`crate::sim::base`]) runs the same functions, so the force that reaches the leg in simulation is
//! what the executor would apply.
//!
//! Along the heading (the one-axis load cell's axis) both laws drive at the leg's own speed plus an
//! admittance term [`ADMITTANCE`]` * (wanted - measured)` on the force along the heading (the wanted
//! force capped at [`FORCE_MARGIN`] of `limits.max_force`). Across the heading
//! [`ForceLaw::step_command`] turns the base to face the leg, and [`ForceLaw::track_command`] makes the
//! gripper point follow the plan's predicted leg motion (the cell cannot measure that component).

use super::create2::odometry::wrap_angle;
use crate::describe::RobotFile;
use crate::geometry::Point;
use crate::model::grasp_world;

/// Wheel speed per newton of force error (m/s per N).
pub const ADMITTANCE: f64 = 0.004;

/// Force control asks for at most this fraction of `limits.max_force` (the rest is margin for
/// overshoot before the load-cell watchdog stops the base).
pub const FORCE_MARGIN: f64 = 0.7;

/// Gain of [`ForceLaw::track_command`]'s tracking of the predicted leg position across the heading (1/s).
pub const TRACK_GAIN: f64 = 3.0;

/// The largest correction speed of that tracking (m/s).
pub const TRACK_MAX: f64 = 0.1;

/// The largest turn rate either law commands (rad/s).
pub const MAX_TURN: f64 = 1.5;

/// What the laws need to know of the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceLaw {
    /// `limits.max_force` (N); the wanted force is capped at [`FORCE_MARGIN`] of it.
    pub max_force: f64,
    /// `limits.max_speed` (m/s): the forward speed's bound.
    pub max_speed: f64,
    /// `gripper.offset` (m), the gripper point ahead of the axle (at least 5 cm in the law).
    pub offset: f64,
}

/// The held leg as the laws see it: the base's pose, the object's state and the leg's point on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldLeg {
    /// The base `(x, y, heading)`.
    pub pose: [f64; 3],
    /// The object `(x, y, heading, xdot, ydot, headingdot)`.
    pub object: [f64; 6],
    /// The leg's grasp point in the object's frame.
    pub at: Point,
}

impl HeldLeg {
    fn frame(&self) -> ([f64; 2], [f64; 2], Point, [f64; 2]) {
        let (p, o) = (self.pose, self.object);
        let g = grasp_world(&o, self.at);
        let h = [p[2].cos(), p[2].sin()];
        let vg = [o[3] - o[5] * (g[1] - o[1]), o[4] + o[5] * (g[0] - o[0])];
        (h, [-h[1], h[0]], g, vg)
    }
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

impl ForceLaw {
    /// The laws' data from a robot file (`limits.max_force`, `limits.max_speed`, `gripper.offset`).
    pub fn of(file: &RobotFile) -> Self {
        Self {
            max_force: file.limits.max_force,
            max_speed: file.limits.max_speed,
            offset: file.gripper.offset,
        }
    }

    /// The heading component of the gripper point's velocity: the leg's speed along the heading plus
    /// the admittance on the force error (`measured`: the force on the object along the heading, N).
    fn along(&self, leg: &HeldLeg, wanted: [f64; 2], measured: f64) -> f64 {
        let (h, _, _, vg) = leg.frame();
        let cap = FORCE_MARGIN * self.max_force;
        let f_want = dot(wanted, h).clamp(-cap, cap);
        dot(vg, h) + ADMITTANCE * (f_want - measured)
    }

    /// `Pam::force_step`'s command `(v, w)`: the admittance along the heading, the base turning to
    /// face the leg.
    pub fn step_command(&self, leg: &HeldLeg, wanted: [f64; 2], measured: f64) -> (f64, f64) {
        let (_, _, g, _) = leg.frame();
        let p = leg.pose;
        let v = self.along(leg, wanted, measured).clamp(-self.max_speed, self.max_speed);
        let bearing = (g[1] - p[1]).atan2(g[0] - p[0]);
        let w = (4.0 * wrap_angle(bearing - p[2])).clamp(-MAX_TURN, MAX_TURN);
        (v, w)
    }

    /// `Pam::force_track`'s command `(v, w)`: the admittance along the heading; across it the gripper
    /// point follows the predicted leg position and velocity `target` with gain [`TRACK_GAIN`]. The
    /// base drives its gripper point with `v = u . h`, `w = (u . h_perp) / offset`.
    pub fn track_command(
        &self,
        leg: &HeldLeg,
        wanted: [f64; 2],
        measured: f64,
        target: (Point, [f64; 2]),
    ) -> (f64, f64) {
        let (_, n, g, _) = leg.frame();
        let u_par = self.along(leg, wanted, measured);
        let (tp, tv) = target;
        let e_perp = dot([tp[0] - g[0], tp[1] - g[1]], n) * TRACK_GAIN;
        let u_perp = dot(tv, n) + e_perp.clamp(-TRACK_MAX, TRACK_MAX);
        let v = u_par.clamp(-self.max_speed, self.max_speed);
        let w = (u_perp / self.offset.max(0.05)).clamp(-MAX_TURN, MAX_TURN);
        (v, w)
    }

    /// The force a brake wants at the leg `at` (object frame) of an object in state `o` (world frame):
    /// against the leg's velocity with gain `max_force / max_speed`, at most `max_force`. The
    /// executor (`robot::run`), the simulator and the planner's prediction of a leg change all brake by
    /// it, until [`at_rest`].
    pub fn brake_force(&self, o: &[f64; 6], at: Point) -> [f64; 2] {
        let gain = self.max_force / self.max_speed.max(1e-3);
        let g = grasp_world(o, at);
        let v = [o[3] - o[5] * (g[1] - o[1]), o[4] + o[5] * (g[0] - o[0])];
        let f = [-gain * v[0], -gain * v[1]];
        let n = f[0].hypot(f[1]);
        if n > self.max_force {
            [f[0] * self.max_force / n, f[1] * self.max_force / n]
        } else {
            f
        }
    }
}

/// Whether an object in state `o` is nearly at rest, where a brake ends: under 0.02 m/s and 0.05 rad/s.
pub fn at_rest(o: &[f64; 6]) -> bool {
    o[3].hypot(o[4]) < 0.02 && o[5].abs() < 0.05
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAW: ForceLaw = ForceLaw {
        max_force: 60.0,
        max_speed: 0.3,
        offset: 0.26,
    };

    #[test]
    fn a_brake_opposes_the_legs_velocity_up_to_the_force_limit() {
        // the object turning at 0.1 rad/s about its origin: the leg 0.5 m ahead moves at 0.05 m/s +y
        let o = [0.0, 0.0, 0.0, 0.0, 0.0, 0.1];
        let f = LAW.brake_force(&o, [0.5, 0.0]);
        assert!(f[0].abs() < 1e-12 && (f[1] + 0.05 * 60.0 / 0.3).abs() < 1e-9, "{f:?}");
        assert!(!at_rest(&o));
        // fast: capped at max_force, still against the motion
        let f = LAW.brake_force(&[0.0, 0.0, 0.0, -1.0, 0.0, 0.0], [0.5, 0.0]);
        assert!((f[0] - 60.0).abs() < 1e-9 && f[1].abs() < 1e-12, "{f:?}");
        assert!(at_rest(&[0.0, 0.0, 0.0, 0.01, 0.0, 0.04]));
    }

    // the base at the origin facing +x, the object at rest with the leg 0.26 m ahead
    fn leg() -> HeldLeg {
        HeldLeg {
            pose: [0.0, 0.0, 0.0],
            object: [0.5, 0.0, 0.0, 0.0, 0.0, 0.0],
            at: [-0.24, 0.0],
        }
    }

    #[test]
    fn along_the_heading_the_admittance_drives_on_the_force_error_capped_at_the_margin() {
        // 10 N wanted ahead, 4 N measured: 0.004 * 6 forward, no turn (the leg is dead ahead)
        let (v, w) = LAW.step_command(&leg(), [10.0, 3.0], 4.0);
        assert!((v - 0.024).abs() < 1e-12 && w.abs() < 1e-12, "{v} {w}");
        // 100 N wanted: capped at 0.7 * 60 = 42 N
        let (v, _) = LAW.step_command(&leg(), [100.0, 0.0], 0.0);
        assert!((v - 0.004 * 42.0).abs() < 1e-12, "{v}");
        // the forward speed is bounded by max_speed
        let (v, _) = LAW.step_command(&leg(), [40.0, 0.0], -200.0);
        assert_eq!(v, 0.3);
    }

    #[test]
    fn across_the_heading_the_track_law_follows_the_predicted_leg_motion() {
        // the prediction moves the leg sideways (+y) at 0.05 m/s from 1 cm to its left
        let (v, w) = LAW.track_command(&leg(), [0.0; 2], 0.0, ([0.26, 0.01], [0.0, 0.05]));
        assert!(v.abs() < 1e-12);
        assert!((w - (0.05 + 3.0 * 0.01) / 0.26).abs() < 1e-12, "{w}");
        // a far target: the correction is capped at TRACK_MAX, the turn at MAX_TURN
        let (_, w) = LAW.track_command(&leg(), [0.0; 2], 0.0, ([0.26, 1.0], [0.0, 0.0]));
        assert!((w - 0.1 / 0.26).abs() < 1e-12, "{w}");
        let (_, w) = LAW.track_command(&leg(), [0.0; 2], 0.0, ([0.26, 0.0], [0.0, -5.0]));
        assert_eq!(w, -MAX_TURN);
    }

    #[test]
    fn the_step_law_turns_the_base_to_face_the_leg() {
        let mut l = leg();
        l.pose[2] = 0.1; // the leg is 0.1 rad to the right of the heading
        let (_, w) = LAW.step_command(&l, [0.0; 2], 0.0);
        assert!((w + 0.4).abs() < 1e-9, "{w}");
    }
}

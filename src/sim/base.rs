//! The simulated Create 2 base: it drives to a grasp pose no faster than its wheels allow ([`track`]),
//! and while it holds a leg it runs `pamkit run`'s force control ([`HeldBase`]), so the force that
//! reaches the leg in simulation is what PAM's executor would apply.
//!
//! **Wheels.** The two wheels, `wheel_base` apart, each turn at most at `max_wheel_speed`; a base that
//! translates at `v` and turns at `w` needs wheel speeds `v +- w * wheel_base / 2`.
//!
//! **Approach** ([`track`]). Each fine step the base moves along the way from its pose to the grasp
//! pose **in polar coordinates about the leg** (radius, bearing and heading interpolated together), as
//! far along that way as `d + |a| * wheel_base / 2 <= max_wheel_speed * h` allows (translation treated
//! as holonomic, an idealisation of `Pam::drive_to`'s turn-drive-turn).
//!
//! **Holding a leg** ([`HeldBase`]). The executor (`pamkit run`, [`crate::robot::run`]) does not swing
//! the base to the plan's force direction: it keeps the grasp it has and, every control period, runs
//! the force laws of [`crate::robot::force_law`] on the tracked poses and the load-cell reading. Along
//! the heading an admittance on the load cell's force, across it the gripper point following the plan's
//! predicted leg motion ([`Hold::Track`], `Pam::force_track`); while braking before a leg change the
//! admittance on the braking force with the base turning to face the leg ([`Hold::Face`],
//! `Pam::force_step`); staying put, the wheels stopped ([`Hold::Still`], `Pam::hold_still`). The sim
//! runs the same functions once per fine step (the executor's 10 ms period is close to the sim's
//! 1/120 s), scales the wheel speeds down to `limits.max_speed` as `SafeBase` does
//! ([`crate::robot::safety::limit_speed`]; a scaled step counts as a speed violation), and drives the
//! base kinematically (the Create 2 executes its wheel speeds). The leg is held through the gripper of
//! the `--emulate` rig ([`crate::robot::world`]): a stiff spring-damper ([`GRIPPER_STIFFNESS`],
//! [`GRIPPER_DAMPING`]) between the leg and the point of the gripper it was grasped at, its force
//! capped at the load cell's capacity, integrated at [`SUBSTEP`] like the rig's. So a stiff gripper
//! passes the sideways force the motion tracking needs to the leg (what a one-axis projection would
//! drop), and a force along a new direction reaches the leg only as far as the base's wheels let the
//! gripper point move. The base's lag is the spring's stretch, the distance of the leg from its held
//! point.

use crate::geometry::Point;
use crate::model::grasp_world;
use crate::robot::force_law::{ForceLaw, HeldLeg};
use crate::robot::safety::limit_speed;
pub use crate::robot::world::{GRIPPER_DAMPING, GRIPPER_STIFFNESS};

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

/// The wheel limits of a differential-drive base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelLimits {
    /// The largest wheel speed (m/s).
    pub max_wheel_speed: f64,
    /// The distance between the wheels (m).
    pub wheel_base: f64,
}

impl WheelLimits {
    /// The wheel speed (m/s) a move by `d` metres and a turn by `a` radians in `h` seconds needs.
    pub fn wheel_speed(&self, d: f64, a: f64, h: f64) -> f64 {
        (d + a.abs() * 0.5 * self.wheel_base) / h
    }

    /// The time (s) the base needs to swing by `angle` radians about a leg at distance `radius` while
    /// facing it (translation along the arc plus the same turn of the heading).
    pub fn swing_time(&self, radius: f64, angle: f64) -> f64 {
        angle.abs() * (radius + 0.5 * self.wheel_base) / self.max_wheel_speed
    }
}

/// What one fine step of [`track`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracked {
    /// The base's new pose `(x, y, heading)`.
    pub pose: [f64; 3],
    /// Whether the commanded pose needed more than the wheels give in this step.
    pub limited: bool,
    /// Distance from the new pose's centre to the commanded pose's centre (m).
    pub lag: f64,
}

/// The pose along the polar way about `leg` from `from` to `to` at fraction `f`.
fn along(leg: Point, from: [f64; 3], to: [f64; 3], f: f64) -> [f64; 3] {
    let (r0, b0) = polar(leg, from);
    let (r1, b1) = polar(leg, to);
    let r = r0 + f * (r1 - r0);
    let b = b0 + f * wrap(b1 - b0);
    [
        leg[0] + r * b.cos(),
        leg[1] + r * b.sin(),
        wrap(from[2] + f * wrap(to[2] - from[2])),
    ]
}

fn polar(leg: Point, p: [f64; 3]) -> (f64, f64) {
    let (dx, dy) = (p[0] - leg[0], p[1] - leg[1]);
    (dx.hypot(dy), dy.atan2(dx))
}

fn need(lim: &WheelLimits, from: [f64; 3], p: [f64; 3], h: f64) -> f64 {
    lim.wheel_speed((p[0] - from[0]).hypot(p[1] - from[1]), wrap(p[2] - from[2]), h)
}

/// One fine step of `h` seconds of the base at `pose` toward the commanded pose `target`, swinging
/// about `leg` (see the module docs).
pub fn track(lim: &WheelLimits, pose: [f64; 3], target: [f64; 3], leg: Point, h: f64) -> Tracked {
    let vmax = lim.max_wheel_speed;
    let done = |p: [f64; 3], limited: bool| Tracked {
        pose: p,
        limited,
        lag: (p[0] - target[0]).hypot(p[1] - target[1]),
    };
    if need(lim, pose, target, h) <= vmax * (1.0 + 1e-12) {
        return done(target, false);
    }
    // the largest fraction of the way within the wheel budget (the need grows with the fraction)
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if need(lim, pose, along(leg, pose, target, mid), h) <= vmax {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    done(along(leg, pose, target, lo), true)
}

/// The time step of the gripper's spring-damper and the object under it (s), the `--emulate` rig's.
pub const SUBSTEP: f64 = 1e-3;

/// What the executor does with the held leg during a fine step (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Hold {
    /// `Pam::force_track`: the force `wanted` along the heading, the gripper point following the
    /// predicted leg `(position, velocity)` across it; without a prediction as [`Hold::Face`].
    Track([f64; 2], Option<(Point, [f64; 2])>),
    /// `Pam::force_step`: the force `wanted` along the heading, the base turning to face the leg.
    Face([f64; 2]),
    /// `Pam::hold_still`: the wheels stopped, the gripper still closed (braking the object).
    Still,
}

/// What one fine step of a [`HeldBase`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldStep {
    /// The force on the object at the leg at the end of the step (N, world frame).
    pub force: [f64; 2],
    /// Whether the command needed more than the wheels give (it was scaled down).
    pub limited: bool,
    /// The largest distance of the leg from its held point on the gripper during the step (m).
    pub stretch: f64,
}

/// The base holding a leg under the executor's force control (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct HeldBase {
    /// The force laws' robot data.
    pub law: ForceLaw,
    /// The wheels.
    pub wheels: WheelLimits,
    /// `limits.max_speed`: the fastest a wheel is commanded (m/s).
    pub max_speed: f64,
    /// The load cell's capacity (N): the gripper's force is capped at it.
    pub capacity: f64,
    /// Where on the gripper the leg is held, in the base's frame (m).
    pub held_at: Point,
    /// The load cell's last reading: the force on the object along the heading (N).
    pub measured: f64,
}

fn rotate(a: f64, p: Point) -> Point {
    let (s, c) = a.sin_cos();
    [c * p[0] - s * p[1], s * p[0] + c * p[1]]
}

impl HeldBase {
    /// The gripper closing on the leg at world point `leg` with the base at `pose`: the leg is held
    /// where it is on the gripper.
    pub fn grasp(
        law: ForceLaw,
        wheels: WheelLimits,
        max_speed: f64,
        capacity: f64,
        pose: [f64; 3],
        leg: Point,
    ) -> Self {
        let held_at = rotate(-pose[2], [leg[0] - pose[0], leg[1] - pose[1]]);
        Self {
            law,
            wheels,
            max_speed,
            capacity,
            held_at,
            measured: 0.0,
        }
    }

    /// The wheel speeds `(v, w)` the executor commands for `hold` (after `SafeBase`'s scaling) and
    /// whether they were scaled down.
    pub fn command(&self, hold: Hold, leg: &HeldLeg) -> ((f64, f64), bool) {
        let (v, w) = match hold {
            Hold::Track(u, Some(t)) => self.law.track_command(leg, u, self.measured, t),
            Hold::Track(u, None) | Hold::Face(u) => self.law.step_command(leg, u, self.measured),
            Hold::Still => (0.0, 0.0),
        };
        let b = self.wheels.wheel_base;
        let (l, r) = (v - w * b / 2.0, v + w * b / 2.0);
        let top = self.max_speed.min(self.wheels.max_wheel_speed);
        let (l2, r2) = limit_speed(l, r, top);
        (((l2 + r2) / 2.0, (r2 - l2) / b), (l2, r2) != (l, r))
    }

    /// One fine step of `h` seconds: the executor's command from the base's `pose` and the object's
    /// state `s` (the leg's point `at` on it), then substeps of at most [`SUBSTEP`] of the gripper's
    /// spring-damper, the object moved by `step(state, force, point, dt)` and the base by its wheels.
    pub fn fine<E>(
        &mut self,
        hold: Hold,
        pose: &mut [f64; 3],
        s: &mut [f64; 6],
        at: Point,
        h: f64,
        mut step: impl FnMut(&[f64; 6], [f64; 2], Point, f64) -> Result<[f64; 6], E>,
    ) -> Result<HeldStep, E> {
        let leg = HeldLeg {
            pose: *pose,
            object: *s,
            at,
        };
        let ((v, w), limited) = self.command(hold, &leg);
        let n = (h / SUBSTEP).ceil().max(1.0) as usize;
        let dt = h / n as f64;
        let (mut force, mut stretch) = ([0.0; 2], 0.0f64);
        for _ in 0..n {
            let g = grasp_world(s, at);
            let r = rotate(pose[2], self.held_at);
            let held = [pose[0] + r[0], pose[1] + r[1]];
            let (c, sn) = (pose[2].cos(), pose[2].sin());
            let vh = [v * c - w * r[1], v * sn + w * r[0]];
            let vg = [s[3] - s[5] * (g[1] - s[1]), s[4] + s[5] * (g[0] - s[0])];
            for k in 0..2 {
                force[k] = GRIPPER_STIFFNESS * (held[k] - g[k]) + GRIPPER_DAMPING * (vh[k] - vg[k]);
            }
            let m = force[0].hypot(force[1]);
            if m > self.capacity {
                force = [force[0] * self.capacity / m, force[1] * self.capacity / m];
            }
            stretch = stretch.max((held[0] - g[0]).hypot(held[1] - g[1]));
            *s = step(s, force, g, dt)?;
            let mid = pose[2] + 0.5 * w * dt;
            *pose = [
                pose[0] + v * dt * mid.cos(),
                pose[1] + v * dt * mid.sin(),
                wrap(pose[2] + w * dt),
            ];
            // the load cell reads the force along the heading (on the object: positive pushes)
            self.measured = force[0] * pose[2].cos() + force[1] * pose[2].sin();
        }
        Ok(HeldStep {
            force,
            limited,
            stretch,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    const PAM: WheelLimits = WheelLimits {
        max_wheel_speed: 0.5,
        wheel_base: 0.235,
    };

    #[test]
    fn a_reachable_pose_is_reached_in_one_step() {
        let t = track(&PAM, [0.0, 0.0, 0.0], [0.003, 0.0, 0.0], [0.26, 0.0], 1.0 / 120.0);
        assert_eq!(t.pose, [0.003, 0.0, 0.0]);
        assert!(!t.limited && t.lag == 0.0);
    }

    #[test]
    fn a_ninety_degree_swing_about_a_still_leg_takes_the_wheels_time() {
        // the base 0.26 m west of the leg facing east; commanded: 0.26 m south facing north
        let (leg, r, h) = ([1.0, 2.0], 0.26, 1.0 / 120.0);
        let target = [leg[0], leg[1] - r, FRAC_PI_2];
        let mut pose = [leg[0] - r, leg[1], 0.0];
        let mut n = 0;
        let mut limited = 0;
        while pose != target {
            let t = track(&PAM, pose, target, leg, h);
            let step = (t.pose[0] - pose[0]).hypot(t.pose[1] - pose[1]);
            assert!(PAM.wheel_speed(step, wrap(t.pose[2] - pose[2]), h) <= 0.5 + 1e-9);
            // the base swings around the leg: it keeps its distance and faces it
            let (dist, bearing) = polar(leg, t.pose);
            assert!((dist - r).abs() < 1e-9, "{dist}");
            assert!(wrap(bearing + PI - t.pose[2]).abs() < 1e-9);
            limited += usize::from(t.limited);
            pose = t.pose;
            n += 1;
            assert!(n < 1000);
        }
        // arc 0.26 * pi/2 = 0.408 m plus a quarter turn (0.1175 * pi/2 = 0.185 m per wheel) at 0.5 m/s
        let want = PAM.swing_time(r, FRAC_PI_2);
        assert!((want - 1.186).abs() < 1e-3, "{want}");
        let took = n as f64 * h;
        // every step but the last one is limited; each limited step's chord is shorter than its arc by
        // a factor 1 - (dphi)^2 / 24 with dphi ~ 0.011 rad, so the time is the arc's to within one step
        assert_eq!(limited, n - 1);
        assert!(
            took >= want - 1e-6 && took <= want + h + 1e-6,
            "took {took} s, want {want} s"
        );
    }

    #[test]
    fn a_switch_to_the_other_side_swings_around_not_through_the_leg() {
        let leg = [0.0, 0.0];
        let target = [0.0, -0.26, FRAC_PI_2];
        let mut pose = [0.0, 0.26, -FRAC_PI_2];
        for _ in 0..300 {
            pose = track(&PAM, pose, target, leg, 1.0 / 120.0).pose;
            assert!(pose[0].hypot(pose[1]) > 0.26 - 1e-9);
        }
        assert_eq!(pose, target);
    }

    /// A 6 kg point mass with 5 N s/m of viscous friction, at the leg point (0, 0) of its frame.
    fn mass(s: &[f64; 6], f: [f64; 2], _: Point, dt: f64) -> Result<[f64; 6], ()> {
        let a = [(f[0] - 5.0 * s[3]) / 6.0, (f[1] - 5.0 * s[4]) / 6.0];
        let v = [s[3] + a[0] * dt, s[4] + a[1] * dt];
        Ok([s[0] + v[0] * dt, s[1] + v[1] * dt, s[2], v[0], v[1], 0.0])
    }

    fn held(pose: [f64; 3], leg: Point) -> HeldBase {
        let law = ForceLaw {
            max_force: 60.0,
            max_speed: 0.3,
            offset: 0.26,
        };
        HeldBase::grasp(law, PAM, 0.3, 220.0, pose, leg)
    }

    #[test]
    fn holding_still_brakes_the_leg_through_the_gripper() {
        // the base at the origin facing +x holds the leg 0.26 m ahead, which moves at 0.2 m/s along y
        let mut b = held([0.0, 0.0, 0.0], [0.26, 0.0]);
        let (mut pose, mut s) = ([0.0, 0.0, 0.0], [0.26, 0.0, 0.0, 0.0, 0.2, 0.0]);
        for _ in 0..120 {
            let r = b
                .fine(Hold::Still, &mut pose, &mut s, [0.0, 0.0], 1.0 / 120.0, mass)
                .unwrap();
            assert!(!r.limited);
        }
        assert_eq!(pose, [0.0, 0.0, 0.0]);
        // the spring-damper stopped it within a few centimetres of the held point
        assert!(s[4].abs() < 1e-3 && s[1].abs() < 0.03, "{s:?}");
    }

    #[test]
    fn pushing_settles_on_the_wanted_force_and_a_fast_command_is_scaled_to_the_wheels() {
        let mut b = held([0.0, 0.0, 0.0], [0.26, 0.0]);
        let (mut pose, mut s) = ([0.0, 0.0, 0.0], [0.26, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let h = 1.0 / 120.0;
        let mut last = HeldStep {
            force: [0.0; 2],
            limited: false,
            stretch: 0.0,
        };
        for _ in 0..720 {
            last = b
                .fine(Hold::Face([0.5, 0.0]), &mut pose, &mut s, [0.0, 0.0], h, mass)
                .unwrap();
        }
        // 0.5 N ahead: after 6 s (five time constants) the mass is near 0.1 m/s, the base following it
        // and pushing 0.5 N
        assert!(
            (last.force[0] - 0.5).abs() < 0.02 && last.force[1].abs() < 1e-9,
            "{last:?}"
        );
        assert!((s[3] - 0.1).abs() < 0.01, "{s:?}");
        assert!((b.measured - last.force[0]).abs() < 1e-12);
        // a leg running away at 1 m/s off to the left: the law asks for max_speed and a turn toward it,
        // more than a wheel may do; the wheels are scaled down keeping the curvature
        s[3] = 1.0;
        s[1] = pose[1] + 0.1;
        let leg = HeldLeg {
            pose,
            object: s,
            at: [0.0, 0.0],
        };
        let (v0, w0) = b.law.step_command(&leg, [0.5, 0.0], b.measured);
        let ((v, w), limited) = b.command(Hold::Face([0.5, 0.0]), &leg);
        assert!(limited && v0 == 0.3 && w0 > 1.0 && v < v0, "{v0} {w0} {v} {w}");
        assert!((w / v - w0 / v0).abs() < 1e-9);
        assert!((v + w * PAM.wheel_base / 2.0 - 0.3).abs() < 1e-12);
    }
}

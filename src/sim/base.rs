//! The simulated Create 2 base while it holds (or approaches) a leg: it moves toward a commanded pose
//! no faster than its wheels allow, and pushes or pulls only along the line from its centre to the leg.
//!
//! The two wheels, `wheel_base` apart, each turn at most at `max_wheel_speed`; a base that translates
//! at `v` and turns at `w` needs wheel speeds `v +- w * wheel_base / 2`, so one fine step of `h` seconds
//! moves it by `d` and turns it by `a` only if `d + |a| * wheel_base / 2 <= max_wheel_speed * h` (a turn
//! in place at most at `2 * max_wheel_speed / wheel_base`, 4.3 rad/s for PAM). Translation is treated as
//! holonomic, an idealisation: a differential drive holding the leg at its gripper point cannot swing
//! about a still leg without its wheels slipping sideways (its centre would move across its heading),
//! and `pamkit run` on the robot does not swing at all (it keeps the heading, tracks the leg across it
//! and re-grasps when the plan's grasp heading is more than `REGRASP_HEADING` off). So the swing time
//! here is a lower bound on what a change of the force line costs the real robot.
//!
//! Each fine step the base moves along the way from its pose to the commanded one **in polar
//! coordinates about the leg** (radius, bearing and heading interpolated together), so a change of the
//! force line swings the base around the leg instead of through it, as far along that way as the wheel
//! budget allows ([`track`]). A base that holds a leg is first carried along with the leg's motion
//! ([`track_held`]): the gripper does not let go, so when the leg alone moves faster than the wheels go
//! the base is dragged (its wheels slip) and cannot swing in that step. Either way, when the commanded
//! pose is out of reach in one step, the step counts as a speed violation ("asked for more than the
//! wheels give") and the base lags behind; the lag is the distance from the base to the commanded pose
//! after the step.
//!
//! The force the base applies is the commanded force projected on its actual line of action, the unit
//! vector from the base's centre to the leg (the load cell's axis is the heading, and the base faces the
//! leg): a commanded change of direction takes the wheels' time to reach the object, and in between the
//! object sees only the component the robot can give. That is `Pam::force_step`'s force control on
//! the one-axis load cell; `Pam::force_track` also pushes the leg across the heading along the plan's
//! predicted motion (through the gripper's stiffness), which is not modelled here.

use crate::geometry::Point;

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
    track_from(lim, pose, pose, target, leg, h)
}

/// As [`track`] for a base that holds the leg while it moves from `leg_before` to `leg_after`: the
/// base is carried along with the leg (dragged if that alone is more than its wheels give) and swings
/// toward `target` with what is left of its wheel budget.
pub fn track_held(
    lim: &WheelLimits,
    pose: [f64; 3],
    target: [f64; 3],
    leg_before: Point,
    leg_after: Point,
    h: f64,
) -> Tracked {
    let carried = [
        pose[0] + leg_after[0] - leg_before[0],
        pose[1] + leg_after[1] - leg_before[1],
        pose[2],
    ];
    track_from(lim, pose, carried, target, leg_after, h)
}

/// The step from `pose` along the polar way about `leg` from `start` to `target`, as far as the
/// wheels allow (measured from `pose`); `start` itself even where they do not.
fn track_from(lim: &WheelLimits, pose: [f64; 3], start: [f64; 3], target: [f64; 3], leg: Point, h: f64) -> Tracked {
    let vmax = lim.max_wheel_speed;
    let done = |p: [f64; 3], limited: bool| Tracked {
        pose: p,
        limited,
        lag: (p[0] - target[0]).hypot(p[1] - target[1]),
    };
    if need(lim, pose, target, h) <= vmax * (1.0 + 1e-12) {
        return done(target, false);
    }
    if need(lim, pose, start, h) > vmax {
        return done(start, true);
    }
    // the largest fraction of the way within the wheel budget (the need grows with the fraction)
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if need(lim, pose, along(leg, start, target, mid), h) <= vmax {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    done(along(leg, start, target, lo), true)
}

/// The force the base at `pose` gives for the commanded `force` on `leg`: its projection on the unit
/// line from the base's centre to the leg (along the heading when the two coincide).
pub fn applied_force(pose: [f64; 3], leg: Point, force: [f64; 2]) -> [f64; 2] {
    let (dx, dy) = (leg[0] - pose[0], leg[1] - pose[1]);
    let n = dx.hypot(dy);
    let d = if n < 1e-9 {
        [pose[2].cos(), pose[2].sin()]
    } else {
        [dx / n, dy / n]
    };
    let k = force[0] * d[0] + force[1] * d[1];
    [k * d[0], k * d[1]]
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

    #[test]
    fn a_held_base_is_carried_with_the_leg_and_dragged_when_the_leg_outruns_the_wheels() {
        let h = 1.0 / 120.0;
        let pose = [-0.26, 0.0, 0.0];
        // the leg moves 2 mm east (0.24 m/s), the command asks for a swing: carried, then swinging
        let t = track_held(&PAM, pose, [0.002, -0.26, FRAC_PI_2], [0.0, 0.0], [0.002, 0.0], h);
        assert!(t.limited);
        let (d, _) = polar([0.002, 0.0], t.pose);
        assert!((d - 0.26).abs() < 1e-9 && t.pose[1] < 0.0);
        let step = (t.pose[0] - pose[0]).hypot(t.pose[1] - pose[1]);
        assert!(PAM.wheel_speed(step, wrap(t.pose[2] - pose[2]), h) <= 0.5 + 1e-9);
        // the leg moves 1 cm (1.2 m/s, more than the wheels): dragged along, no swing
        let t = track_held(&PAM, pose, [0.01, -0.26, FRAC_PI_2], [0.0, 0.0], [0.01, 0.0], h);
        assert!(t.limited);
        assert_eq!(t.pose, [-0.25, 0.0, 0.0]);
        // the command follows the leg: the pose is right, but the base was dragged faster than its wheels
        let t = track_held(&PAM, pose, [-0.25, 0.0, 0.0], [0.0, 0.0], [0.01, 0.0], h);
        assert!(t.limited && t.lag == 0.0);
        // at 2 mm the same is within the wheels
        let t = track_held(&PAM, pose, [-0.258, 0.0, 0.0], [0.0, 0.0], [0.002, 0.0], h);
        assert!(!t.limited && t.lag == 0.0);
    }

    #[test]
    fn the_applied_force_is_the_commanded_one_on_the_base_leg_line() {
        let pose = [0.0, 0.0, 0.0];
        assert_eq!(applied_force(pose, [0.26, 0.0], [10.0, 5.0]), [10.0, 0.0]);
        // perpendicular to the line: nothing reaches the object
        let f = applied_force(pose, [0.26, 0.0], [0.0, 7.0]);
        assert!(f[0].abs() < 1e-12 && f[1].abs() < 1e-12);
        // at 45 degrees off the line: the component cos(45) * 10 along the line
        let f = applied_force(pose, [0.26, 0.0], [10.0 / 2f64.sqrt(), 10.0 / 2f64.sqrt()]);
        assert!((f[0] - 10.0 / 2f64.sqrt()).abs() < 1e-12 && f[1] == 0.0);
    }
}

//! Where a leg will be when the robot gets there ([`PlannerSettings::intercept`]).
//!
//! A grasp takes seconds: the robot drives to the leg, turning in place toward each segment of its
//! way, and closes the gripper. Meanwhile an object that nobody holds coasts. Under the walker's model
//! a turning object keeps turning (the friction acts at the wheel, which makes no torque about it), so
//! the pre-grasp pose of its state now can be half a turn from where the leg is by the time the robot
//! arrives; the robot then chases the leg around the object and may be stopped by the clearance guard
//! near a wall (`scenes/cluttered.yaml`, BENCHMARKS.md).
//!
//! `Planner::intercept` instead predicts the object's state at the robot's arrival under the model
//! and plans the way to the pre-grasp pose of that state, around the scene and the object's footprints
//! now and then. The arrival time depends on the way, so the time is found by the secant method on the
//! miss between the robot's arrival along the way and the time the way's pose was predicted for (to
//! [`TIME_TOL`]), kept inside a bracket by bisection once it has one (the way can jump round the
//! object as the pose moves, and the turn at the start of the way's straight approach changes with
//! it). An object whose pose moves less than [`SETTLED`] keeps its way.
//!
//! Only a grasp made holding nothing is aimed so. A change from a held leg first brakes the object
//! (`change.rs`), and the model's prediction of how a braked object pivots about the held leg is too
//! far off to aim at: aiming those too, posterior 1's cluttered seed 18 was predicted to turn by -1.1
//! rad and turned by +3.6, and its way to the predicted pose was a 4 m detour (BENCHMARKS.md).
//!
//! [`PlannerSettings::intercept`]: super::PlannerSettings::intercept

use super::change::MAX_COAST;
use super::force_cone::swing_rate;
use super::legs::{cost_of_action, pregrasp_pose, robot_workspace_swept, GraspApproach};
use super::planner::Planner;
use super::reference::wrap;
use crate::geometry::Point;

/// At most this many secant (or bisection) steps on the arrival time.
const ROUNDS: usize = 10;

/// An object whose pre-grasp pose at the robot's arrival is within this distance (m) of its pose now
/// keeps the way to its pose now.
pub const SETTLED: f64 = 0.01;

/// The secant steps end when the robot's arrival along the way misses the time the way's pose was
/// predicted for by less than this (s).
pub const TIME_TOL: f64 = 0.05;

/// The time (s) a base driving at `speed` and turning in place at `turn_rate` (rad/s) takes along
/// `path` (its first point is where it starts) from heading `heading`: it turns toward each segment,
/// then drives it, as the simulator and `pamkit run` do.
pub fn travel_time(path: &[Point], heading: f64, speed: f64, turn_rate: f64) -> f64 {
    let mut t = 0.0;
    let mut h = heading;
    for w in path.windows(2) {
        let d = [w[1][0] - w[0][0], w[1][1] - w[0][1]];
        let len = d[0].hypot(d[1]);
        if len < 1e-9 {
            continue;
        }
        let seg = d[1].atan2(d[0]);
        t += wrap(seg - h).abs() / turn_rate.max(1e-9) + len / speed.max(1e-9);
        h = seg;
    }
    t
}

/// The latest time the robot arrives after (miss > 0) and the earliest it arrives before (miss <= 0).
#[derive(Default)]
struct Bracket {
    after: Option<f64>,
    before: Option<f64>,
}

impl Bracket {
    fn note(&mut self, t: f64, miss: f64) {
        if miss > 0.0 {
            self.after = Some(self.after.map_or(t, |a| a.max(t)));
        } else {
            self.before = Some(self.before.map_or(t, |b| b.min(t)));
        }
    }

    /// `t`, or the bracket's midpoint when there is one and `t` is not strictly inside it.
    fn keep(&self, t: f64) -> f64 {
        match (self.after, self.before) {
            (Some(a), Some(b)) if !(t > a.min(b) && t < a.max(b)) => 0.5 * (a + b),
            _ => t,
        }
    }
}

impl Planner {
    /// The robot's speed between grasps and its turn rate in place (rad/s).
    pub(super) fn travel_rates(&self) -> (f64, f64) {
        let base = &self.robot.file.base;
        let speed = self.robot.file.limits.max_speed.min(base.max_wheel_speed);
        (speed, swing_rate(base.max_wheel_speed, base.wheel_base, 0.0))
    }

    /// `approach` (planned at the object's state `s0`, nothing held) aimed at where its leg will be
    /// when the robot, now at `robot_state`, gets there: the object coasts under the model for the
    /// robot's travel time along the way, and the way is planned again to the pre-grasp pose of the
    /// predicted state, around the object's footprints at `s0` and then, for the arrival time along
    /// that way (the secant method, module docs). `None` when a predicted pose is in the scene or out
    /// of the robot's reach; `approach` itself when the pose does not move by [`SETTLED`] or the model
    /// fails.
    pub(super) fn intercept(
        &self,
        s0: &[f64; 6],
        robot_state: &[f64; 3],
        approach: GraspApproach,
    ) -> Option<GraspApproach> {
        let st = &self.settings;
        let leg = &self.object.legs[approach.leg];
        let offset = self.robot.file.gripper.offset;
        let (speed, turn_rate) = self.travel_rates();
        let robot_pos = [robot_state[0], robot_state[1]];
        let arrive = |a: &GraspApproach| travel_time(&a.path, robot_state[2], speed, turn_rate);
        // the approach to the pre-grasp pose of `then`, the state predicted `t` from now, and the
        // robot's arrival along it minus `t`; `None` when that pose is out of the robot's reach
        let aim = |then: [f64; 6], t: f64| -> Option<(GraspApproach, f64)> {
            let ws = robot_workspace_swept(
                &self.scene,
                &self.object.footprint,
                &[*s0, then],
                &self.robot,
                st.robot_margin,
            );
            let a = cost_of_action(
                &ws,
                self.scene.obstacles.len(),
                &self.robot,
                &then,
                robot_pos,
                approach.leg,
                leg,
                None,
            )?;
            let miss = arrive(&a) - t;
            Some((a, miss))
        };
        let t0 = arrive(&approach);
        let Some(then) = self.coast(s0, t0) else {
            return Some(approach);
        };
        let p = pregrasp_pose(&then, leg, offset);
        if (p[0] - approach.pose[0]).hypot(p[1] - approach.pose[1]) < SETTLED {
            return Some(approach);
        }
        // the secant method on the arrival time's miss, from the time of the way to the pose now,
        // kept between a time the robot arrives after and one it arrives before once it has both (a
        // bisection where the secant step leaves them: the way jumps round the object as the pose
        // moves); the way that misses least is kept
        let (a0, mut g0) = aim(then, t0)?;
        let mut t_prev = t0;
        let mut t = (t0 + g0).clamp(0.0, MAX_COAST);
        let mut bracket = Bracket::default();
        bracket.note(t0, g0);
        let mut best = (g0.abs(), a0);
        for _ in 0..ROUNDS {
            if best.0 < TIME_TOL {
                break;
            }
            let Some(then) = self.coast(s0, t) else {
                break;
            };
            let (a1, g1) = aim(then, t)?;
            bracket.note(t, g1);
            let secant = if (g1 - g0).abs() > 1e-12 {
                t - g1 * (t - t_prev) / (g1 - g0)
            } else {
                t + g1
            };
            if g1.abs() < best.0 {
                best = (g1.abs(), a1);
            }
            (g0, t_prev) = (g1, t);
            t = bracket.keep(secant).clamp(0.0, MAX_COAST);
        }
        Some(best.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::legs::robot_workspace;
    use crate::plan::PlannerSettings;

    /// The walker with its true parameters in an empty 5 m x 6 m room.
    fn planner() -> Planner {
        planner_with(PlannerSettings::default())
    }

    fn planner_with(settings: PlannerSettings) -> Planner {
        crate::plan::test_room::open_room(settings, 3.0)
    }

    fn plain(p: &Planner, s: &[f64; 6], robot: &[f64; 3], leg: usize) -> GraspApproach {
        let ws = robot_workspace(&p.scene, &p.object.footprint, s, &p.robot, p.settings.robot_margin);
        let pos = [robot[0], robot[1]];
        cost_of_action(&ws, 0, &p.robot, s, pos, leg, &p.object.legs[leg], None).unwrap()
    }

    #[test]
    fn travel_time_turns_toward_each_segment_then_drives_it() {
        let path = [[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]];
        // facing backwards: half a turn, 1 m, a quarter turn, 2 m
        let t = travel_time(&path, std::f64::consts::PI, 0.5, 2.0);
        let want = std::f64::consts::PI / 2.0 + 2.0 + std::f64::consts::FRAC_PI_2 / 2.0 + 4.0;
        assert!((t - want).abs() < 1e-12, "{t} vs {want}");
        assert_eq!(travel_time(&path[..1], 0.0, 0.5, 2.0), 0.0);
    }

    #[test]
    fn a_still_object_keeps_its_way() {
        let p = planner();
        let s = [2.5, 3.0, 0.3, 0.0, 0.0, 0.0];
        let robot = [1.0, 1.0, 0.0];
        for leg in 0..4 {
            let a = plain(&p, &s, &robot, leg);
            assert_eq!(p.intercept(&s, &robot, a.clone()), Some(a), "leg {leg}");
        }
    }

    #[test]
    fn the_way_ends_with_a_straight_approach_along_the_grasp_heading() {
        use crate::plan::legs::APPROACH;
        let p = planner();
        let s = [2.5, 3.0, 0.3, 0.0, 0.0, 0.0];
        for (leg, robot) in [(0, [1.0, 1.0, 0.0]), (2, [4.5, 5.5, 2.0])] {
            let a = plain(&p, &s, &robot, leg);
            let n = a.path.len();
            assert!(n >= 3, "leg {leg}: {:?}", a.path);
            let (from, end) = (a.path[n - 2], a.path[n - 1]);
            assert!((end[0] - a.pose[0]).hypot(end[1] - a.pose[1]) < 1e-12);
            // APPROACH long in an open room, along the pose's heading
            let d = [end[0] - from[0], end[1] - from[1]];
            assert!((d[0].hypot(d[1]) - APPROACH).abs() < 1e-9, "leg {leg}: {d:?}");
            let h = d[1].atan2(d[0]);
            assert!(
                crate::plan::reference::wrap(h - a.pose[2]).abs() < 1e-9,
                "leg {leg}: {h} vs {}",
                a.pose[2]
            );
            assert!((a.travel - crate::plan::nominal::path_length(&a.path)).abs() < 1e-9);
            // a base within the approach (here 5 cm out, 3 cm off its line) drives straight in
            let (c, sn) = (a.pose[2].cos(), a.pose[2].sin());
            let near = [
                a.pose[0] - 0.05 * c - 0.03 * sn,
                a.pose[1] - 0.05 * sn + 0.03 * c,
                a.pose[2],
            ];
            let b = plain(&p, &s, &near, leg);
            assert_eq!(b.path, vec![[near[0], near[1]], end], "leg {leg}");
        }
    }

    #[test]
    fn the_bracket_keeps_the_secant_step_between_an_early_and_a_late_arrival() {
        let mut b = Bracket::default();
        b.note(2.0, 9.0); // arrives 9 s after the 2 s the way was aimed for
        assert_eq!(b.keep(12.0), 12.0); // no bracket yet: the secant step as it is
        b.note(8.5, -1.5);
        assert_eq!(b.keep(5.0), 5.0); // inside (2, 8.5)
        assert_eq!(b.keep(11.0), 5.25); // outside: the midpoint
        assert_eq!(b.keep(8.5), 5.25);
        b.note(4.0, 3.0);
        b.note(9.7, -1.9); // a later early arrival does not widen it
        assert_eq!(b.keep(1.0), 6.25);
    }

    #[test]
    fn a_turning_object_is_met_where_its_leg_will_be() {
        let p = planner();
        // unheld and turning at 0.4 rad/s: the robot needs seconds to get to any leg
        let s = [2.5, 3.0, 0.0, 0.0, 0.0, 0.4];
        let robot = [1.0, 1.0, 0.0];
        let (speed, rate) = p.travel_rates();
        for leg in 0..4 {
            let now = plain(&p, &s, &robot, leg);
            let a = p
                .intercept(&s, &robot, now.clone())
                .expect("reachable in an empty room");
            // the way ends at the pre-grasp pose of the state at the robot's arrival along it
            let t = travel_time(&a.path, robot[2], speed, rate);
            let arrival = p.coast(&s, t).unwrap();
            let want = pregrasp_pose(&arrival, &p.object.legs[leg], p.robot.file.gripper.offset);
            let miss = (a.pose[0] - want[0]).hypot(a.pose[1] - want[1]);
            assert!(miss < 2.0 * SETTLED, "leg {leg}: {:?} vs {want:?}", a.pose);
            let end = a.path.last().unwrap();
            assert!(
                (end[0] - a.pose[0]).hypot(end[1] - a.pose[1]) < 1e-12,
                "leg {leg}: the way ends at {end:?}"
            );
            // and far from the pose now: the object turned about 0.4 rad/s times several seconds
            let moved = (a.pose[0] - now.pose[0]).hypot(a.pose[1] - now.pose[1]);
            assert!(moved > 0.3, "leg {leg}: the pose moved only {moved} m in {t} s");
            assert!((a.travel - crate::plan::nominal::path_length(&a.path)).abs() < 1e-9);
        }
    }

    #[test]
    fn a_plan_holding_nothing_grasps_where_the_leg_will_be() {
        use crate::plan::PlannerSettingsBuilder;
        let s = [2.5, 3.0, 0.0, 0.0, 0.0, 0.4];
        let robot = [1.0, 1.0, 0.0];
        for intercept in [true, false] {
            let mut p = planner_with(PlannerSettingsBuilder::new().intercept(intercept).build().unwrap());
            let plan = p.plan(&s, &robot, None);
            assert!(plan.is_ok(), "{:?}", plan.status);
            let (leg, gp) = (plan.leg.unwrap(), plan.grasp_pose.unwrap());
            // a first grasp applies no force; the robot's way ends at the grasp pose
            assert_eq!(plan.force, [0.0; 2]);
            let end = plan.robot_path.last().unwrap();
            assert!(
                (end[0] - gp[0]).hypot(end[1] - gp[1]) < 1e-12,
                "intercept {intercept}: {end:?} vs {gp:?}"
            );
            let now = pregrasp_pose(&s, &p.object.legs[leg], p.robot.file.gripper.offset);
            let moved = (gp[0] - now[0]).hypot(gp[1] - now[1]);
            if intercept {
                assert!(moved > 0.3, "the grasp pose moved {moved} m");
            } else {
                assert_eq!(gp, now);
            }
        }
    }
}

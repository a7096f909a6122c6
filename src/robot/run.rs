//! The planner's loop on PAM: every MPC step, plan from the tracked object and robot
//! ([`Planner::plan`]); re-grasp when the plan holds another leg (release, back off, drive along the
//! plan's robot path to the new grasp pose, grasp); then apply the plan's force at the held leg for
//! one MPC step under force control; stop at the goal.
//!
//! The force is applied in both components (see [`Pam::force_track`]): along the base's heading (the
//! load cell's axis) by admittance on the measured force, across it by making the gripper point follow
//! the plan's predicted leg motion ([`predicted_leg`]), except on the step of a grasp, whose plan was
//! made before the travel: then by the measured force alone. The base re-grasps only when the plan
//! changes legs: the planner plans a held leg with its base kept on its line, whatever the force's
//! direction (as the simulator runs it), so a force far off the base's heading is no reason to let go.
//! (Re-grasping the same leg when the base's heading was more than 2 rad off the plan's grasp heading
//! braked the turning walker about the held leg into the bin on `scenes/cluttered.yaml`; BENCHMARKS.md,
//! issue 6.) On
//! `scenes/bedside.yaml` (`pamkit run --emulate`) it delivers the walker with no collision, with the
//! true parameters and with a learned posterior (BENCHMARKS.md, "Manipulation runs on the emulators").
//!
//! Before letting go of a held leg, the robot brakes the object with it ([`BRAKE_TIME`], as the
//! simulator does). Letting go, the robot backs off (less where that would bring it near the scene) and
//! plans again from there holding nothing, so its way to the next grasp is planned around the scene.
//! With `replan_travel` ([`deliver`]) it drives that way for one MPC step at a time, and each step plans
//! it again from where the base got to (the object may have moved meanwhile).
//! While it pushes or pulls, its disc keeps [`CLEARANCE_GUARD`] to the scene: closer, the step ends
//! and it re-grasps.
//!
//! Every wait and period is timed by [`Pam::clock`]: the wall clock on the robot, the simulated clock
//! of an emulated rig ([`crate::robot::clock`]).
//!
//! A plan not proven feasible means stay put: the base stops (still holding, which brakes the object)
//! for one MPC step and plans again; after [`MAX_STAY_PUT`] such steps in a row it lets go and the run
//! ends with [`RunEnd::StayedPut`]. Any fault stops the base and latches (the error of [`deliver`]).

use std::time::{Duration, Instant};

use super::collect::STANDOFF;
use super::create2::driver::BaseDriver;
use super::create2::odometry::wrap_angle;
use super::error::Result;
use super::force_law::{at_rest, ForceLaw};
use super::session::{Pam, PERIOD};
use crate::describe::{Leg, ObjectDesc, SceneDesc};
use crate::geometry::Point;
use crate::model::grasp_world;
use crate::plan::geometry::distance_to_polygon;
use crate::plan::Planner;

/// While it pushes or pulls, the robot's disc keeps at least this clearance to the scene's obstacles
/// and walls (m): closer, the MPC step ends at once (the base holds still) and the robot re-grasps at
/// the next plan's grasp pose. The planner places the grasp pose, but while a leg is held the base's
/// heading follows the gripper point's motion, so its disc can swing towards an obstacle the plan
/// did not foresee; the Create 2's bumper would stop the run 5 mm from contact.
pub const CLEARANCE_GUARD: f64 = 0.02;

/// Before letting go of a held leg, the robot brakes the object with it for at most this long (s), as
/// `pamkit sim` does (`SimSettings::brake_time`): a walker let go while it turns keeps turning.
pub const BRAKE_TIME: f64 = 3.0;

/// The brake ends early once the robot's disc is this close to the scene (m): the base follows the
/// leg while it brakes.
pub const BRAKE_RELEASE_CLEARANCE: f64 = 0.01;

/// The run ends with [`RunEnd::StayedPut`] after this many MPC steps in a row without a feasible plan
/// (as `pamkit sim` does by default).
pub const MAX_STAY_PUT: usize = 10;

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunEnd {
    /// The object is in the goal region.
    Delivered,
    /// The planner proved no plan: the robot stayed put.
    StayedPut {
        /// The planner's reason.
        reason: String,
    },
    /// The step budget ran out.
    OutOfSteps,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// How it ended.
    pub end: RunEnd,
    /// MPC steps executed.
    pub steps: usize,
    /// Grasps made (the first one included).
    pub grasps: usize,
    /// Distance of the object to the goal at the end (m).
    pub distance: f64,
    /// Heading error at the end (rad).
    pub heading_error: f64,
    /// Planning time per step (s).
    pub plan_times: Vec<f64>,
    /// MPC steps the planner proved no plan and the robot stayed put (holding still).
    pub stay_puts: usize,
    /// MPC steps ended early because the robot's disc came within [`CLEARANCE_GUARD`] of the scene.
    pub crowded_stops: usize,
    /// MPC steps that ended on the way to a grasp, for the next step to plan the way again (with
    /// `replan_travel`).
    pub replanned_travels: usize,
}

/// The held leg's predicted position and velocity a fraction `tau` into the first step of the plan's
/// predicted trajectory (linear between its first two states); `None` when it has fewer than two.
pub fn predicted_leg(trajectory: &[[f64; 6]], leg: &Leg, tau: f64) -> Option<([f64; 2], [f64; 2])> {
    let (a, b) = (trajectory.first()?, trajectory.get(1)?);
    let mut s = [0.0; 6];
    for k in 0..6 {
        s[k] = a[k] + tau * (b[k] - a[k]);
    }
    s[2] = a[2] + tau * wrap_angle(b[2] - a[2]);
    let g = grasp_world(&s, leg.at);
    let v = [s[3] - s[5] * (g[1] - s[1]), s[4] + s[5] * (g[0] - s[0])];
    Some((g, v))
}

/// Clearance (m) of the robot's disc of `radius` at `p` to the scene's obstacles and walls
/// (at most `-radius`: its centre inside an obstacle or outside the room).
pub fn disc_clearance(scene: &SceneDesc, radius: f64, p: [f64; 2]) -> f64 {
    let room = scene.room_polygon();
    let wall = if room.contains(p, 0.0) {
        room.distance_to_boundary(p)
    } else {
        0.0
    };
    scene
        .obstacles
        .iter()
        .map(|ob| distance_to_polygon(p, ob))
        .fold(wall, f64::min)
        - radius
}

/// The way and the pose `pamkit run` drives to before its straight drive into the grasp pose `gp`.
/// A plan's way to a new grasp ends with its straight approach into `gp`
/// ([`crate::plan::APPROACH`], [`crate::plan::cost_of_action`]): the base drives the way up to the
/// approach's start and turns there to `gp`'s heading, so its gripper comes to the leg head on. A `gp`
/// that is not the way's end (a grasp that pushes at once, without
/// [`PlannerSettings::hold_on_grasp`](crate::plan::PlannerSettings::hold_on_grasp)) is approached from
/// [`STANDOFF`] behind it, at the end of the whole way; a base at `here`, already nearer that point
/// than the way's end (it drove there in the last step), does not go back for the way's end.
pub fn approach(path: &[Point], gp: [f64; 3], here: Point) -> (Vec<Point>, [f64; 3]) {
    let ends_at_gp = path.last().is_some_and(|e| (e[0] - gp[0]).hypot(e[1] - gp[1]) < 1e-6);
    if let ([way @ .., from, _], true) = (path, ends_at_gp) {
        return (way.to_vec(), [from[0], from[1], gp[2]]);
    }
    let pre = [gp[0] - STANDOFF * gp[2].cos(), gp[1] - STANDOFF * gp[2].sin(), gp[2]];
    let to_pre = |p: Point| (p[0] - pre[0]).hypot(p[1] - pre[1]);
    let mut way = path.to_vec();
    if way.last().is_some_and(|&w| to_pre(here) < to_pre(w)) {
        way.pop();
    }
    (way, pre)
}

/// How far the robot backs off after letting go of a leg: [`STANDOFF`], or less where backing the
/// whole way would bring its disc closer than [`CLEARANCE_GUARD`] to the scene.
pub fn back_off_distance(scene: &SceneDesc, radius: f64, pose: [f64; 3]) -> f64 {
    let (c, s) = (pose[2].cos(), pose[2].sin());
    let mut d = 0.0;
    for k in 1..=6 {
        let e = STANDOFF * k as f64 / 6.0;
        if disc_clearance(scene, radius, [pose[0] - e * c, pose[1] - e * s]) < CLEARANCE_GUARD {
            break;
        }
        d = e;
    }
    d
}

/// Still holding `leg`, damps the object's motion: the force wanted at the leg opposes its velocity,
/// up to the force limit (by [`Pam::force_step`]'s admittance along the heading), until the object is
/// nearly at rest, [`BRAKE_TIME`] has passed or the base comes within [`BRAKE_RELEASE_CLEARANCE`] of
/// the scene. The simulator's brake is the same law.
fn brake<D: BaseDriver>(pam: &mut Pam<D>, leg: &Leg, scene: &SceneDesc, radius: f64) -> Result<()> {
    let law = ForceLaw::of(&pam.robot().file);
    let end = pam.clock().now() + Duration::from_secs_f64(BRAKE_TIME);
    while pam.clock().now() < end {
        pam.tick()?;
        let s = pam.object_state()?;
        if at_rest(&s) {
            break;
        }
        let p = pam.robot_pose()?;
        if disc_clearance(scene, radius, [p[0], p[1]]) < BRAKE_RELEASE_CLEARANCE {
            break;
        }
        pam.force_step(leg, law.brake_force(&s, leg.at))?;
        pam.clock().sleep(PERIOD);
    }
    pam.hold_still()
}

fn goal_error(s: &[f64; 6], scene: &SceneDesc) -> (f64, f64) {
    let g = scene.file.goal.pose;
    ((s[0] - g[0]).hypot(s[1] - g[1]), wrap_angle(s[2] - g[2]).abs())
}

/// Deliver the object to the scene's goal in at most `max_steps` MPC steps; `progress` hears of each
/// step (step, object state, leg). With `replan_travel`, holding nothing the base drives its way to a
/// grasp for at most one MPC step, and the next step plans it again from where the base got to (as
/// `pamkit sim` does by default, `SimSettings::replan_travel`); without, it drives the whole way first.
pub fn deliver<D: BaseDriver>(
    pam: &mut Pam<D>,
    planner: &mut Planner,
    object: &ObjectDesc,
    scene: &SceneDesc,
    max_steps: usize,
    replan_travel: bool,
    mut progress: impl FnMut(usize, &[f64; 6], Option<usize>),
) -> Result<RunReport> {
    pam.wait_for_poses(Duration::from_secs(10))?;
    let tol = scene.file.goal.tolerance.clone();
    let dt = planner.settings().dt;
    let mut held: Option<usize> = None;
    let mut stay_run = 0;
    let radius = pam.robot().file.base.radius;
    // the last MPC step ended early: the robot's disc came too close to the scene
    let mut crowded = false;
    let mut report = RunReport {
        end: RunEnd::OutOfSteps,
        steps: 0,
        grasps: 0,
        distance: f64::INFINITY,
        heading_error: f64::INFINITY,
        plan_times: Vec::new(),
        stay_puts: 0,
        crowded_stops: 0,
        replanned_travels: 0,
    };
    for step in 0..max_steps {
        pam.tick()?;
        pam.hold_still()?;
        let s = pam.object_state()?;
        let (d, h) = goal_error(&s, scene);
        (report.distance, report.heading_error) = (d, h);
        if d <= tol.position && h <= tol.heading {
            report.end = RunEnd::Delivered;
            break;
        }
        let r = pam.robot_pose()?;
        let t0 = Instant::now();
        let plan = planner.plan(&s, &r, held);
        report.plan_times.push(t0.elapsed().as_secs_f64());
        pam.tick()?;
        pam.hold_still()?;
        let (Some(leg), Some(gp), true) = (plan.leg, plan.grasp_pose, plan.is_ok()) else {
            let reason = match plan.status {
                crate::plan::PlanStatus::StayPut { reason } => reason,
                crate::plan::PlanStatus::Ok => "the plan names no leg".into(),
            };
            // stay put: stop (still holding, which brakes the object) for one MPC step and plan again;
            // give up after MAX_STAY_PUT in a row
            stay_run += 1;
            report.stay_puts += 1;
            if stay_run >= MAX_STAY_PUT {
                if held.is_some() {
                    pam.release()?;
                }
                report.end = RunEnd::StayedPut { reason };
                return Ok(report);
            }
            let end = pam.clock().now() + Duration::from_secs_f64(dt);
            while pam.clock().now() < end {
                pam.tick()?;
                pam.hold_still()?;
                pam.clock().sleep(PERIOD);
            }
            continue;
        };
        stay_run = 0;
        progress(step, &s, Some(leg));
        let r = pam.robot_pose()?;
        let (mut plan, mut leg, mut gp) = (plan, leg, gp);
        let regrasp = held != Some(leg) || (held.is_some() && crowded);
        if regrasp {
            if let Some(h) = held {
                brake(pam, &object.legs[h], scene, radius)?;
                pam.release()?;
                let back = back_off_distance(scene, radius, r);
                if back > 0.0 {
                    pam.straight(-back, Duration::from_secs(10))?;
                }
                held = None;
                // the plan's way to the grasp started where the robot held the leg: plan again from
                // here, holding nothing, for a way around the scene (the same leg again has none)
                pam.tick()?;
                pam.hold_still()?;
                let (s, r) = (pam.object_state()?, pam.robot_pose()?);
                let t0 = Instant::now();
                plan = planner.plan(&s, &r, None);
                report.plan_times.push(t0.elapsed().as_secs_f64());
                let (Some(l), Some(g), true) = (plan.leg, plan.grasp_pose, plan.is_ok()) else {
                    // the next step plans again (and stays put if it still finds nothing)
                    continue;
                };
                (leg, gp) = (l, g);
            }
            let here = pam.robot_pose()?;
            let (way, pre) = approach(&plan.robot_path, gp, [here[0], here[1]]);
            // holding nothing, with `replan_travel`, the base drives its way for one MPC step and the
            // next step plans the way again from where it got to
            let budget = replan_travel.then(|| Duration::from_secs_f64(dt));
            if !pam.drive_within(&way, pre, Duration::from_secs(90), budget)? {
                report.steps += 1;
                report.replanned_travels += 1;
                continue;
            }
            pam.drive_to(&[], gp, Duration::from_secs(20))?;
            pam.grasp()?;
            held = Some(leg);
            report.grasps += 1;
        }
        let start = pam.clock().now();
        let end = start + Duration::from_secs_f64(dt);
        crowded = false;
        while pam.clock().now() < end {
            pam.tick()?;
            let p = pam.robot_pose()?;
            if disc_clearance(scene, radius, [p[0], p[1]]) < CLEARANCE_GUARD {
                pam.hold_still()?;
                crowded = true;
                report.crowded_stops += 1;
                break;
            }
            let tau = (pam.clock().now().duration_since(start).as_secs_f64() / dt).min(1.0);
            // after a grasp the object has moved on from the state the plan predicted from (the
            // travel took seconds): push by the measured force alone until the next plan
            let target = if regrasp {
                None
            } else {
                predicted_leg(&plan.trajectory, &object.legs[leg], tau)
            };
            match target {
                Some(t) => pam.force_track(&object.legs[leg], plan.force, t)?,
                None => pam.force_step(&object.legs[leg], plan.force)?,
            }
            pam.clock().sleep(PERIOD);
        }
        report.steps += 1;
    }
    pam.hold_still()?;
    if held.is_some() {
        pam.release()?;
        let r = pam.robot_pose()?;
        let back = back_off_distance(scene, radius, r);
        if back > 0.0 {
            pam.straight(-back, Duration::from_secs(10))?;
        }
    }
    let s = pam.object_state()?;
    (report.distance, report.heading_error) = goal_error(&s, scene);
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> SceneDesc {
        let text = "name: t\nroom: {min: [0.0, 0.0], max: [5.0, 6.0]}\nobstacles:\n  - {name: bed, box: {center: [2.0, 1.5], size: [2.0, 1.0], yaw: 0.0}}\nobject: {start: [2.0, 4.0, 0.7]}\nrobot: {start: [4.5, 5.5, 3.2]}\ngoal: {pose: [3.5, 2.5, 0.2], tolerance: {position: 0.3, heading: 0.3}}\n";
        SceneDesc::from_yaml_str(text, "t.yaml").unwrap()
    }

    #[test]
    fn disc_clearance_to_obstacles_and_walls() {
        let s = scene();
        // 0.5 m above the bed's top edge (y = 2), far from the walls
        assert!((disc_clearance(&s, 0.17, [2.0, 2.5]) - 0.33).abs() < 1e-9);
        // 0.3 m from the left wall, nearer than the bed
        assert!((disc_clearance(&s, 0.17, [0.3, 3.0]) - 0.13).abs() < 1e-9);
        // touching the bed's corner (3, 2)
        assert!(disc_clearance(&s, 0.17, [3.1, 2.1]) < 0.0);
        // outside the room
        assert!(disc_clearance(&s, 0.17, [-1.0, 3.0]) <= -0.17);
    }

    #[test]
    fn the_drive_stops_where_the_plans_approach_starts() {
        let gp = [2.0, 3.0, std::f64::consts::FRAC_PI_2];
        // the plan's way: from the robot round a corner to the approach's start, then straight in
        let path = [[4.0, 1.0], [3.0, 2.0], [2.0, 2.88], [2.0, 3.0]];
        let far = [4.0, 1.0];
        let (way, pre) = approach(&path, gp, far);
        assert_eq!(way, vec![[4.0, 1.0], [3.0, 2.0]]);
        assert_eq!(pre, [2.0, 2.88, gp[2]]);
        // a base already within the approach: turn where it stands and drive in
        let (way, pre) = approach(&[[2.0, 2.95], [2.0, 3.0]], gp, [2.0, 2.95]);
        assert!(way.is_empty());
        assert_eq!(pre, [2.0, 2.95, gp[2]]);
        // a grasp pose that is not the way's end (a grasp that pushes at once): STANDOFF behind it
        let (way, pre) = approach(&path[..3], gp, far);
        assert_eq!(way, path[..3].to_vec());
        assert!((pre[0] - 2.0).abs() < 1e-12 && (pre[1] - (3.0 - STANDOFF)).abs() < 1e-12 && pre[2] == gp[2]);
        // ... and a base already past that way's end does not go back for it
        let (way, _) = approach(&path[..2], gp, [2.0, 2.9]);
        assert_eq!(way, path[..1].to_vec());
        // no way at all
        let (way, pre) = approach(&[], gp, far);
        assert!(way.is_empty());
        assert!((pre[1] - (3.0 - STANDOFF)).abs() < 1e-12);
    }

    #[test]
    fn back_off_stops_short_of_an_obstacle() {
        let s = scene();
        // in the open: the whole standoff
        assert_eq!(back_off_distance(&s, 0.17, [2.0, 3.5, 0.0]), STANDOFF);
        // facing away from the bed, 0.26 m above it: backing 0.08 m would leave 0.01 m, 0.06 m leaves 0.03 m
        let d = back_off_distance(&s, 0.17, [2.0, 2.26, std::f64::consts::FRAC_PI_2]);
        assert!((d - 0.06).abs() < 1e-9, "{d}");
        assert!(disc_clearance(&s, 0.17, [2.0, 2.26 - d]) >= CLEARANCE_GUARD, "{d}");
        // already too close: no back-off at all
        assert_eq!(
            back_off_distance(&s, 0.17, [2.0, 2.18, std::f64::consts::FRAC_PI_2]),
            0.0
        );
    }
}

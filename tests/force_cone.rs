//! The held leg's force cone in a closed loop on the walker with its true parameters: while the robot
//! holds a leg, each plan's force line is within the first step's half-angle of the base's line to the
//! leg (what its wheels can swing to in one MPC step); without the cone the same loop turns it further.

use pamkit::describe::SceneDesc;
use pamkit::model::grasp_world;
use pamkit::plan::force_cone::{half_angles, swing_rate};
use pamkit::plan::legs::leg_world;
use pamkit::plan::{LegStrategy, Plan, Planner, PlannerSettingsBuilder};

mod common;
use common::{fixture, Fixture};

const OPEN: &str = "name: open\nroom: {min: [0.0, 0.0], max: [5.0, 6.0]}\nobstacles: []\n\
object: {start: [1.5, 1.5, 0.0]}\nrobot: {start: [0.8, 1.5, 0.0]}\n\
goal: {pose: [3.2, 3.4, 1.2], tolerance: {position: 0.15, heading: 0.3}}\n";

/// The first step's share of the swing: half the default's bound, so the loop needs the cone.
const SHARE: f64 = 0.5;

/// Applies the plan's first force at its leg for `dt` in model sub-steps of 0.01 s.
fn apply(f: &Fixture, plan: &Plan, s: [f64; 6], dt: f64) -> [f64; 6] {
    let leg = &f.walker.legs[plan.leg.unwrap()];
    let n = (dt / 0.01).round() as usize;
    let mut s = s;
    for _ in 0..n {
        let g = grasp_world(&s, leg.at);
        s = f.model.step(&f.theta, &s, plan.force, g, dt / n as f64).unwrap();
    }
    s
}

/// The largest angle (rad) between a held leg's plan force line and the base's line to the leg over a
/// closed loop of `steps` MPC steps (the base stands at each plan's grasp pose), and how many were held.
fn largest_turn(f: &Fixture, strategy: LegStrategy, cone: bool, steps: usize) -> (f64, usize) {
    let sc = SceneDesc::from_yaml_str(OPEN, "inline.yaml").unwrap();
    let settings = PlannerSettingsBuilder::new()
        .strategy(strategy)
        .force_cone(cone)
        .force_cone_share(SHARE)
        .build()
        .unwrap();
    let mut p = Planner::new(f.model.clone(), f.theta.clone(), &f.robot, &f.walker, &sc, settings);
    let st = sc.file.object.start;
    let mut s = [st[0], st[1], st[2], 0.0, 0.0, 0.0];
    let mut robot = sc.file.robot.start;
    let mut grasped: Option<usize> = None;
    let (mut worst, mut held) = (0.0f64, 0);
    for _ in 0..steps {
        let plan = p.plan(&s, &robot, grasped);
        assert!(plan.is_ok(), "{:?} at {s:?}", plan.status);
        let leg = plan.leg.unwrap();
        let fmag = plan.force[0].hypot(plan.force[1]);
        if grasped == Some(leg) && fmag > 1e-3 {
            let g = leg_world(&s, &f.walker.legs[leg]);
            let d = [g[0] - robot[0], g[1] - robot[1]];
            let c = (d[0] * plan.force[0] + d[1] * plan.force[1]).abs() / (d[0].hypot(d[1]) * fmag);
            worst = worst.max(c.min(1.0).acos());
            held += 1;
        }
        grasped = Some(leg);
        robot = plan.grasp_pose.unwrap();
        s = apply(f, &plan, s, 0.5);
    }
    (worst, held)
}

#[test]
fn a_held_legs_force_line_turns_no_faster_than_the_base_swings() {
    let f = fixture();
    let b = &f.robot.file.base;
    let rate = swing_rate(b.max_wheel_speed, b.wheel_base, f.robot.file.gripper.offset);
    let defaults = PlannerSettingsBuilder::new().build().unwrap();
    let a0 = half_angles(rate, defaults.dt, SHARE, 1)[0];
    for strategy in [LegStrategy::Enumerate, LegStrategy::Binaries] {
        let (with, held) = largest_turn(&f, strategy, true, 16);
        assert!(held >= 8, "{strategy:?}: only {held} held steps");
        assert!(
            with <= a0 + 1e-4,
            "{strategy:?}: the force line turned by {:.1} deg > {:.1} deg",
            with.to_degrees(),
            a0.to_degrees()
        );
        // the loop asks for more than that: without the cone the force line turns further
        let (without, _) = largest_turn(&f, strategy, false, 16);
        assert!(
            without > a0 + 0.05,
            "{strategy:?}: without the cone the largest turn is only {:.1} deg",
            without.to_degrees()
        );
    }
}

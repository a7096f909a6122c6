//! The closed-loop simulator: it detects a collision it must detect (the walker pushed into a wall),
//! a planner run on the shipped simple scene reaches the goal without the walker touching anything, in
//! an open room neither the walker nor the robot touches anything, and the held leg gets the executor's
//! force (`pamkit run`'s force control through the stiff gripper) within the wheels' limits.

use std::f64::consts::{PI, TAU};

use pamkit::describe::SceneDesc;
use pamkit::plan::{LegStrategy, Planner, PlannerSettingsBuilder};
use pamkit::sim::base::WheelLimits;
use pamkit::sim::{Action, Controller, NoObserver, SimSettings, Simulator, StopReason};

mod common;
use common::{fixture, root, Fixture};

const OPEN: &str = "name: open\nroom: {min: [0.0, 0.0], max: [5.0, 6.0]}\nobstacles: []\n\
object: {start: [2.0, 2.0, 0.0]}\nrobot: {start: [1.3, 2.0, 0.0]}\n\
goal: {pose: [3.0, 3.0, 0.0], tolerance: {position: 0.2, heading: 0.3}}\n";

fn sim(f: &Fixture, sc: &SceneDesc, max_time: f64) -> Simulator {
    let settings = SimSettings {
        max_time,
        ..SimSettings::default()
    };
    Simulator::new(sc, &f.walker, &f.robot, f.model.clone(), f.theta.clone(), settings).unwrap()
}

/// Holds the rear-left leg with a constant world force from the start (a force along +x pushes it,
/// the base behind the walker, so the walker reaches an east wall before the base does).
struct Constant([f64; 2]);
impl Controller for Constant {
    fn act(&mut self, _: &[f64; 6], _: &[f64; 3], _: Option<usize>) -> Action {
        Action {
            leg: Some(2),
            force: self.0,
            robot_path: vec![[1.5, 2.3]],
            ..Action::default()
        }
    }
}

#[test]
fn pushing_the_walker_into_a_wall_is_a_collision_and_resting_is_not() {
    let f = fixture();
    let sc = SceneDesc::from_yaml_str(OPEN, "open.yaml").unwrap();
    let s = sim(&f, &sc, 20.0);
    // 40 N along +x: the walker (6 kg, 5 N s/m along its wheels) would tend to 8 m/s; the base pushing
    // it drives at most at limits.max_speed (0.3 m/s), so it crosses the 2.8 m to the east wall
    // (x = 5) within 20 s
    let run = s.run(&mut Constant([40.0, 0.0]), &mut NoObserver, 7).unwrap();
    assert!(
        run.object_collisions >= 1,
        "no collision detected: {:?}",
        run.trace.last()
    );
    assert!(run.collision_steps > 0);
    assert_eq!(run.min_clearance, 0.0);
    let first = run.trace.iter().find(|p| s.world().object(&p.state).collides).unwrap();
    // the footprint's corner reaches the wall while the centre is at most the half-diagonal away
    let half_diag = 0.2f64.hypot(0.3);
    assert!(
        first.state[0] >= 5.0 - half_diag - 0.05,
        "collision reported at {:?}",
        first.state
    );
    assert_eq!(run.stop, StopReason::TimeLimit);
    // the same run without force: process noise alone does not reach a wall 2 m away
    let rest = s.run(&mut Constant([0.0, 0.0]), &mut NoObserver, 7).unwrap();
    assert_eq!(rest.collisions(), 0);
    assert!(rest.min_clearance > 1.0, "{}", rest.min_clearance);
}

fn planner(f: &Fixture, sc: &SceneDesc, strategy: LegStrategy) -> Planner {
    // a generous MIQP time limit: every step solves to optimality however loaded the machine is, so
    // the outcome does not depend on timing
    let settings = PlannerSettingsBuilder::new()
        .strategy(strategy)
        .time_limit(std::time::Duration::from_secs(20))
        .build()
        .unwrap();
    Planner::new(f.model.clone(), f.theta.clone(), &f.robot, &f.walker, sc, settings)
}

#[test]
fn the_planner_delivers_the_walker_in_an_open_room_without_any_collision() {
    let f = fixture();
    let sc = SceneDesc::from_yaml_str(OPEN, "open.yaml").unwrap();
    let s = sim(&f, &sc, 60.0);
    let mut p = planner(&f, &sc, LegStrategy::Binaries);
    let run = s.run(&mut p, &mut NoObserver, 3).unwrap();
    assert!(run.reached(), "{:?} after {} steps", run.stop, run.steps.len());
    assert_eq!(run.collisions(), 0);
    assert!(s.in_goal(&run.trace.last().unwrap().state));
    // every step records its MIQPs
    assert!(run.steps.iter().all(|r| !r.solves.is_empty() && r.solve_ms > 0.0));
    // path length is the sum of the fine steps, at least the straight line
    let d = 2f64.sqrt() - 0.2 - 0.05;
    assert!(run.path_length >= d, "{}", run.path_length);
}

/// The walker never touches an obstacle or a wall on the shipped simple scene and reaches the goal.
/// (The robot's disc is not part of the planner's constraints; its collisions are reported by
/// `pamkit sim`, see BENCHMARKS.md.)
#[test]
fn simple_scene_reaches_the_goal_without_the_walker_touching_anything() {
    let f = fixture();
    let sc = SceneDesc::from_path(root().join("scenes/simple.yaml")).unwrap();
    let s = sim(&f, &sc, 120.0);
    let mut p = planner(&f, &sc, LegStrategy::Binaries);
    let run = s.run(&mut p, &mut NoObserver, 0).unwrap();
    assert!(run.reached(), "{:?} after {} steps", run.stop, run.steps.len());
    assert_eq!(run.object_collisions, 0);
    assert!(run.min_clearance > 0.0);
}

fn wheels(f: &Fixture) -> WheelLimits {
    WheelLimits {
        max_wheel_speed: f.robot.file.base.max_wheel_speed,
        wheel_base: f.robot.file.base.wheel_base,
    }
}

#[test]
fn a_leg_change_costs_the_robots_turns_travel_and_approach_at_its_speed_and_the_regrasp_time() {
    let f = fixture();
    let sc = SceneDesc::from_yaml_str(OPEN, "open.yaml").unwrap();
    // no noise and no start jitter: the walker stays at rest at (2.0, 2.0, 0.0) until it is pulled;
    // the robot drives its whole way in one step
    let settings = SimSettings {
        max_time: 6.0,
        noise_v: 0.0,
        noise_w: 0.0,
        start_jitter: (0.0, 0.0),
        replan_travel: false,
        ..SimSettings::default()
    };
    let s = Simulator::new(&sc, &f.walker, &f.robot, f.model.clone(), f.theta.clone(), settings).unwrap();
    // the path ends at the leg's grasp pose for the force: pulling +x at the front-left leg, the base
    // 0.26 m east of the leg (2.178, 2.273) facing west
    let end = [2.178 + 0.26, 2.273];
    let run = s.run(&mut ConstantTo([5.0, 0.0], end), &mut NoObserver, 1).unwrap();
    let first = &run.steps[0];
    // from the robot's start (1.3, 2.0, heading 0): a turn in place toward the path, the drive, then
    // the approach turns the base in place to face the leg (about 2.9 rad)
    let (dx, dy) = (end[0] - 1.3, end[1] - 2.0);
    let d = dx.hypot(dy);
    assert!((first.travel - d).abs() < 1e-9, "{}", first.travel);
    let speed = f.robot.file.limits.max_speed.min(f.robot.file.base.max_wheel_speed);
    let st = s.settings();
    let w = wheels(&f);
    let turns = w.swing_time(0.0, dy.atan2(dx)) + w.swing_time(0.0, std::f64::consts::PI - dy.atan2(dx));
    let want = turns + d / speed + st.grasp_time + st.dt;
    // the approach runs in whole fine steps
    let slack = st.fine_dt + 1e-9;
    assert!(
        first.duration >= want - 1e-6 && first.duration <= want + slack,
        "{} vs {want}",
        first.duration
    );
    // holding the same leg afterwards costs just the step
    assert!(run.steps[1..]
        .iter()
        .all(|r| r.travel == 0.0 && (r.duration - st.dt).abs() < 1e-9));
    assert_eq!(run.leg_changes, 0, "the first grasp is not a change");
}

#[test]
fn holding_nothing_the_robot_drives_its_way_one_mpc_step_at_a_time() {
    let f = fixture();
    let sc = SceneDesc::from_yaml_str(OPEN, "open.yaml").unwrap();
    let end = [2.178 + 0.26, 2.273];
    let st = quiet(8.0, 0.5);
    assert!(st.replan_travel, "the default");
    let s = Simulator::new(&sc, &f.walker, &f.robot, f.model.clone(), f.theta.clone(), st.clone()).unwrap();
    let run = s.run(&mut ConstantTo([5.0, 0.0], end), &mut NoObserver, 1).unwrap();
    // the way (about 1.2 m at 0.3 m/s, after a turn) takes several MPC steps: each drives at most one
    // step's time and holds nothing; the controller is asked again from where the robot got to
    let grasp = run.steps.iter().position(|r| r.leg == Some(0)).expect("a grasp");
    assert!(grasp >= 3, "the way was cut {grasp} times");
    assert_eq!(run.replanned_travels, grasp);
    for r in &run.steps[..grasp] {
        assert!(r.leg.is_none() && r.duration <= st.dt + st.fine_dt + 1e-9, "{r:?}");
    }
    // the pieces add up to the whole way, driven as fast as in one piece
    let whole = (end[0] - 1.3).hypot(end[1] - 2.0);
    let driven: f64 = run.steps[..=grasp].iter().map(|r| r.travel).sum();
    assert!((driven - whole).abs() < 1e-6, "{driven} vs {whole}");
    let once = SimSettings {
        replan_travel: false,
        ..st
    };
    let s1 = Simulator::new(&sc, &f.walker, &f.robot, f.model.clone(), f.theta.clone(), once).unwrap();
    let one = s1.run(&mut ConstantTo([5.0, 0.0], end), &mut NoObserver, 1).unwrap();
    assert_eq!(one.replanned_travels, 0);
    assert_eq!(one.steps[0].leg, Some(0));
    let grasped_at = |r: &pamkit::sim::SimRun, k: usize| r.steps[k].t + r.steps[k].duration;
    assert!(
        (grasped_at(&run, grasp) - grasped_at(&one, 0)).abs() <= 2.0 * st.fine_dt,
        "{} vs {}",
        grasped_at(&run, grasp),
        grasped_at(&one, 0)
    );
}

/// Holds the front-left leg with a constant world force; the robot's path ends at `to`.
struct ConstantTo([f64; 2], [f64; 2]);
impl Controller for ConstantTo {
    fn act(&mut self, _: &[f64; 6], _: &[f64; 3], _: Option<usize>) -> Action {
        Action {
            leg: Some(0),
            force: self.0,
            robot_path: vec![self.1],
            ..Action::default()
        }
    }
}

/// Holds the front-left leg with force `0` (world frame) from a grasp pose reached along `1`; with
/// `2`, the plan's prediction moves the walker by that velocity (m/s) over each step.
struct HoldWith([f64; 2], [f64; 2], Option<[f64; 2]>);
impl Controller for HoldWith {
    fn act(&mut self, o: &[f64; 6], _: &[f64; 3], _: Option<usize>) -> Action {
        let trajectory = self.2.map_or_else(Vec::new, |v| {
            let dt = PlannerSettingsBuilder::new().build().unwrap().dt;
            vec![
                [o[0], o[1], o[2], v[0], v[1], 0.0],
                [o[0] + v[0] * dt, o[1] + v[1] * dt, o[2], v[0], v[1], 0.0],
            ]
        });
        Action {
            leg: Some(0),
            force: self.0,
            robot_path: vec![self.1],
            trajectory,
            ..Action::default()
        }
    }
}

fn quiet(max_time: f64, dt: f64) -> SimSettings {
    SimSettings {
        max_time,
        dt,
        noise_v: 0.0,
        noise_w: 0.0,
        start_jitter: (0.0, 0.0),
        ..SimSettings::default()
    }
}

/// A simulator of the walker in `sc` without noise or start jitter ([`quiet`]).
fn quiet_sim(f: &Fixture, sc: &SceneDesc, max_time: f64, dt: f64) -> Simulator {
    Simulator::new(
        sc,
        &f.walker,
        &f.robot,
        f.model.clone(),
        f.theta.clone(),
        quiet(max_time, dt),
    )
    .unwrap()
}

/// The wheel speed the base's move between two trace points needed.
fn wheel_speed(w: &WheelLimits, a: &pamkit::sim::TracePoint, b: &pamkit::sim::TracePoint) -> f64 {
    let d = (b.robot[0] - a.robot[0]).hypot(b.robot[1] - a.robot[1]);
    let turn = (b.robot[2] - a.robot[2] + PI).rem_euclid(TAU) - PI;
    w.wheel_speed(d, turn, b.t - a.t)
}

#[test]
fn a_held_leg_gets_the_executors_force_along_the_heading_within_the_wheels_limits() {
    let f = fixture();
    let sc = SceneDesc::from_yaml_str(OPEN, "open.yaml").unwrap();
    // pulling +x at the front-left leg (2.178, 2.273): the base 0.26 m east of it, facing west
    let end = [2.178 + 0.26, 2.273];
    let s = quiet_sim(&f, &sc, 12.0, 4.0);
    let run = s.run(&mut HoldWith([1.0, 0.0], end, None), &mut NoObserver, 3).unwrap();
    let first = &run.steps[0];
    let held_from = first.t + first.duration - s.settings().dt;
    let held: Vec<_> = run.trace.iter().filter(|p| p.t > held_from + 1e-9).collect();
    assert!(held.len() > 500, "{}", held.len());
    // the load cell's force (along the heading) follows the wanted 1 N once the admittance has settled
    // (its time constant is 1 / (stiffness * ADMITTANCE) = 83 ms), and the walker moves with it
    let settled: Vec<f64> = held
        .iter()
        .filter(|p| p.t > held_from + 1.0)
        .map(|p| -(p.force[0] * p.robot[2].cos() + p.force[1] * p.robot[2].sin()))
        .collect();
    let mean = settled.iter().sum::<f64>() / settled.len() as f64;
    assert!((mean - 1.0).abs() < 0.05, "mean pull {mean} N");
    assert!(held.last().unwrap().state[0] > 2.3, "{:?}", held.last().unwrap().state);
    // every fine step within the wheels: `limits.max_speed`, the executor's scaling of its commands
    let w = WheelLimits {
        max_wheel_speed: f.robot.file.limits.max_speed,
        wheel_base: f.robot.file.base.wheel_base,
    };
    for q in held.windows(2) {
        assert!(wheel_speed(&w, q[0], q[1]) <= w.max_wheel_speed + 1e-9, "at {}", q[1].t);
    }
}

#[test]
fn across_the_heading_the_stiff_gripper_moves_the_leg_along_the_plans_prediction() {
    let f = fixture();
    let sc = SceneDesc::from_yaml_str(OPEN, "open.yaml").unwrap();
    let end = [2.178 + 0.26, 2.273];
    // no force wanted along the heading (west), the prediction moving the walker north at 5 cm/s: only
    // the gripper's sideways force (the executor tracking the prediction) can move it so
    let v = [0.0, 0.05];
    // the whole way to the grasp in one step
    let settings = SimSettings {
        replan_travel: false,
        ..quiet(12.0, 0.5)
    };
    let s = Simulator::new(&sc, &f.walker, &f.robot, f.model.clone(), f.theta.clone(), settings).unwrap();
    let run = s
        .run(&mut HoldWith([0.0, 0.0], end, Some(v)), &mut NoObserver, 3)
        .unwrap();
    let first = &run.steps[0];
    let (y0, t0) = (run.steps[1].state[1], run.steps[1].t);
    let last = run.trace.last().unwrap();
    let want = v[1] * (last.t - t0);
    let moved = last.state[1] - y0;
    assert!(first.duration > 1.0 && run.steps.len() > 6, "{}", run.steps.len());
    // without the prediction (Pam::force_step) the walker stays where it is
    let still = s.run(&mut HoldWith([0.0, 0.0], end, None), &mut NoObserver, 3).unwrap();
    let y1 = still.trace.last().unwrap().state[1] - still.steps[1].state[1];
    assert!(y1.abs() < 0.01, "{y1}");
    // the gripper point turns about the axle (w = u_perp / offset) while the heading's admittance lets
    // it give way along the heading, so the leg follows part of the prediction, never more than it.
    // The grasp step tracks nothing (its prediction is as old as the travel), so the walker starts
    // from rest at step 1, its wheels across the prediction: in the 5.5 s left it moves 0.049 m of
    // the 0.275 m predicted, the most of it in the last 1.5 s as it turns (a grasp step that tracked
    // the stale prediction had set it moving before step 1: 0.085 m). Moved clearly beyond the
    // untracked run's 0.01 m, and less than the prediction:
    assert!(
        moved > 3.0 * 0.01 && moved < want,
        "moved {moved} m north, want {want} m"
    );
    // sideways (north) force reached the walker, though none was wanted along the heading, and none
    // on the grasp step
    assert!(run.trace.iter().any(|p| p.force[1] > 1.0));
    let grasp_step = run.trace.iter().filter(|p| p.t < t0).map(|p| p.force[1].abs());
    let most = grasp_step.fold(0.0, f64::max);
    assert!(most < 0.1, "{most} N north on the grasp step");
}

#[test]
fn a_planner_that_cannot_finish_stays_put_until_the_run_ends_stuck() {
    let f = fixture();
    let sc = SceneDesc::from_path(root().join("scenes/simple.yaml")).unwrap();
    let s = sim(&f, &sc, 60.0);
    // no warm start and no seed: a warm start gives an incumbent before the clock is checked
    let settings = PlannerSettingsBuilder::new()
        .time_limit(std::time::Duration::from_nanos(1))
        .warm_start(false)
        .seed_binaries(false)
        .build()
        .unwrap();
    let mut p = Planner::new(f.model.clone(), f.theta.clone(), &f.robot, &f.walker, &sc, settings);
    let run = s.run(&mut p, &mut NoObserver, 0).unwrap();
    assert_eq!(run.stop, StopReason::Stuck);
    assert_eq!(run.stay_puts, s.settings().max_stay_put);
    assert!(run.steps.iter().all(|r| r.force == [0.0, 0.0] && r.leg.is_none()));
    assert!(run.steps[0].stay_put.as_deref().unwrap().contains("time_limit"));
    assert_eq!(run.collisions(), 0);
}

/// Pushes with leg 0 for four steps, then asks for leg 2 with no force.
struct SwitchAfter4(usize);
impl Controller for SwitchAfter4 {
    fn act(&mut self, _: &[f64; 6], _: &[f64; 3], _: Option<usize>) -> Action {
        self.0 += 1;
        let (leg, force, at) = if self.0 <= 4 {
            (0, [30.0, 0.0], [1.5, 2.5])
        } else {
            (2, [0.0, 0.0], [1.0, 1.0])
        };
        Action {
            leg: Some(leg),
            force,
            robot_path: vec![at],
            ..Action::default()
        }
    }
}

/// [`OPEN`] made long enough that the pushed walker and the robot ahead of it stay clear of the far
/// wall (braking stops when the robot's base reaches a wall).
const LONG: &str = "name: long\nroom: {min: [0.0, 0.0], max: [12.0, 6.0]}\nobstacles: []\n\
object: {start: [2.0, 2.0, 0.0]}\nrobot: {start: [1.3, 2.0, 0.0]}\n\
goal: {pose: [3.0, 3.0, 0.0], tolerance: {position: 0.2, heading: 0.3}}\n";

#[test]
fn the_robot_brakes_the_object_before_changing_legs_unless_told_not_to() {
    let f = fixture();
    let sc = SceneDesc::from_yaml_str(LONG, "long.yaml").unwrap();
    let mut moved = Vec::new();
    for brake_time in [3.0, 0.0] {
        let settings = SimSettings {
            max_time: 12.0,
            brake_time,
            noise_v: 0.0,
            noise_w: 0.0,
            replan_travel: false,
            ..SimSettings::default()
        };
        let s = Simulator::new(&sc, &f.walker, &f.robot, f.model.clone(), f.theta.clone(), settings).unwrap();
        let run = s.run(&mut SwitchAfter4(0), &mut NoObserver, 2).unwrap();
        let change = &run.steps[4];
        assert_eq!(run.leg_changes, 1);
        assert!(change.travel > 0.0);
        // where the object is when the robot has arrived at leg 2 and closed the gripper
        let arrived = run
            .trace
            .iter()
            .find(|p| p.t >= change.t + change.brake + change.travel / 0.3 + 1.0 - 1e-6)
            .unwrap();
        moved.push((arrived.state[0] - change.state[0]).hypot(arrived.state[1] - change.state[1]));
        if brake_time > 0.0 {
            assert!(
                change.brake > 0.0 && change.brake <= brake_time + 1e-9,
                "{}",
                change.brake
            );
        } else {
            assert_eq!(change.brake, 0.0);
        }
    }
    // released while rolling (about 1 m/s after 2 s at 30 N), the walker rolls on by about v m/mu
    assert!(
        moved[1] > 2.0 * moved[0],
        "braked {} vs released {}",
        moved[0],
        moved[1]
    );
}

/// The open room with a box just east of the front-left leg's pulling grasp pose.
const BOXED: &str = "name: boxed\nroom: {min: [0.0, 0.0], max: [5.0, 6.0]}\n\
obstacles:\n  - {name: box, polygon: [[2.45, 2.1], [2.65, 2.1], [2.65, 2.45], [2.45, 2.45]]}\n\
object: {start: [2.0, 2.0, 0.0]}\nrobot: {start: [1.3, 2.0, 0.0]}\n\
goal: {pose: [3.0, 3.0, 0.0], tolerance: {position: 0.2, heading: 0.3}}\n";

#[test]
fn the_robot_does_not_approach_a_grasp_pose_inside_the_clearance_guard_and_does_not_grasp() {
    let f = fixture();
    let sc = SceneDesc::from_yaml_str(BOXED, "boxed.yaml").unwrap();
    // pulling +x at the front-left leg (2.178, 2.273) wants the base 0.26 m east of it, where the box
    // is; the travel ends clear of it, north-east of the leg
    let s = quiet_sim(&f, &sc, 6.0, 0.5);
    let run = s
        .run(&mut ConstantTo([5.0, 0.0], [2.7, 2.9]), &mut NoObserver, 1)
        .unwrap();
    assert_eq!(run.robot_collisions, 0, "{:?}", run.trace.last());
    assert!(run.blocked_approaches >= 1);
    assert!(run.steps.iter().all(|r| r.leg.is_none()), "no step holds the leg");
    // each blocked step still lasts the MPC step: the runs ends at the time limit after ~12 steps
    assert!(run.steps.iter().all(|r| r.duration >= s.settings().dt - 1e-9));
    assert_eq!(run.stop, StopReason::TimeLimit);
    // where the base stopped it keeps the guard
    let min = run
        .trace
        .iter()
        .map(|p| s.world().robot([p.robot[0], p.robot[1]]).distance)
        .fold(f64::INFINITY, f64::min);
    assert!(min >= pamkit::robot::run::CLEARANCE_GUARD - 0.005, "closest {min}");
}

#[test]
fn a_pull_that_drives_the_base_toward_a_wall_ends_at_the_clearance_guard_brakes_and_lets_go() {
    let f = fixture();
    let sc = SceneDesc::from_yaml_str(OPEN, "open.yaml").unwrap();
    // pulling 20 N west at the front-left leg: the base, west of the leg, backs toward the wall at x = 0
    // at up to limits.max_speed, about 1.7 m away; without the guard it would hit it within 20 s
    let s = quiet_sim(&f, &sc, 20.0, 0.5);
    let run = s
        .run(&mut ConstantTo([-20.0, 0.0], [1.5, 2.5]), &mut NoObserver, 1)
        .unwrap();
    assert!(run.crowded_stops >= 1, "the guard never stopped a pull");
    assert_eq!(run.robot_collisions, 0, "{:?}", run.trace.last());
    // a crowded step ends early, and the next step holds nothing until it grasps again
    let k = run
        .steps
        .windows(2)
        .position(|w| w[0].leg == Some(0) && w[1].leg.is_none())
        .unwrap();
    // before letting go it brakes the walker with the leg, as before a leg change: let go while it
    // rolls (about 0.26 m/s here), the walker would roll on
    let crowded = &run.steps[k];
    assert!(
        crowded.brake > 0.0 && crowded.brake <= s.settings().brake_time + 1e-9,
        "{}",
        crowded.brake
    );
    let after = run.steps[k + 1].state;
    assert!(after[3].hypot(after[4]) < 0.05 && after[5].abs() < 0.1, "{after:?}");
    // with no brake time it lets go at once
    let st = SimSettings {
        brake_time: 0.0,
        ..s.settings().clone()
    };
    let s0 = Simulator::new(&sc, &f.walker, &f.robot, f.model.clone(), f.theta.clone(), st).unwrap();
    let run0 = s0
        .run(&mut ConstantTo([-20.0, 0.0], [1.5, 2.5]), &mut NoObserver, 1)
        .unwrap();
    assert!(run0.crowded_stops >= 1 && run0.steps.iter().all(|r| r.brake == 0.0));
}

/// Never acts: the walker coasts unheld.
struct StayPut;
impl Controller for StayPut {
    fn act(&mut self, _: &[f64; 6], _: &[f64; 3], _: Option<usize>) -> Action {
        Action {
            stay_put: Some("watching".into()),
            ..Action::default()
        }
    }
}

#[test]
fn the_noise_spreads_the_turn_rate_by_the_same_amount_per_second_at_any_fine_step() {
    // unheld and with the noise on it at rest too, nothing damps the walker's turn: its rate after T s
    // is a random walk of variance noise_w^2 noise_hz T, whatever the fine step
    let f = fixture();
    let sc = SceneDesc::from_yaml_str(OPEN, "open.yaml").unwrap();
    let (runs, t) = (200, 10.0);
    for fine_hz in [120.0, 480.0] {
        let st = SimSettings {
            dt: 1.0,
            fine_dt: 1.0 / fine_hz,
            noise_v: 0.0,
            noise_w: 0.01,
            noise_hz: 120.0,
            start_jitter: (0.0, 0.0),
            max_stay_put: t as usize,
            hold_at_rest: false,
            ..SimSettings::default()
        };
        let want = st.noise_w * st.noise_w * st.noise_hz * t;
        let s = Simulator::new(&sc, &f.walker, &f.robot, f.model.clone(), f.theta.clone(), st).unwrap();
        let rates: Vec<f64> = (0..runs)
            .map(|seed| {
                let run = s.run(&mut StayPut, &mut NoObserver, seed).unwrap();
                let last = run.trace.last().unwrap();
                assert!((last.t - t).abs() < 1e-6, "{}", last.t);
                last.state[5]
            })
            .collect();
        let var = rates.iter().map(|w| w * w).sum::<f64>() / runs as f64;
        // the sample variance of n normal draws has a relative sd of sqrt(2 / n) = 0.1: 4 sds (at the
        // unscaled 480 Hz, the variance would be 4 times the wanted one)
        let tol = 4.0 * (2.0 / runs as f64).sqrt();
        assert!(
            (var / want - 1.0).abs() < tol,
            "{fine_hz} Hz: variance {var} against {want}"
        );
    }
}

#[test]
fn static_friction_holds_the_untouched_walker_where_it_stands() {
    let f = fixture();
    let sc = SceneDesc::from_yaml_str(OPEN, "open.yaml").unwrap();
    let start = [2.0, 2.0, 0.0];
    for hold_at_rest in [true, false] {
        let st = SimSettings {
            dt: 1.0,
            start_jitter: (0.0, 0.0),
            max_stay_put: 10,
            hold_at_rest,
            ..SimSettings::default()
        };
        let s = Simulator::new(&sc, &f.walker, &f.robot, f.model.clone(), f.theta.clone(), st).unwrap();
        for seed in 0..5 {
            let run = s.run(&mut StayPut, &mut NoObserver, seed).unwrap();
            let last = run.trace.last().unwrap();
            assert!(last.t > 9.0, "{}", last.t);
            let moved = (0..3).map(|i| (last.state[i] - start[i]).abs()).fold(0.0, f64::max);
            if hold_at_rest {
                // not one noise draw: the pose is the start's, to the bit, and the walker is still
                assert_eq!(moved, 0.0, "seed {seed}: {:?}", last.state);
                assert!(run.trace.iter().all(|p| p.state[3..] == [0.0; 3]));
                assert_eq!(run.path_length, 0.0);
            } else {
                // the default noise (0.01 rad/s per fine step) turns it by an sd of
                // 0.01 sqrt(120 T^3 / 3) = 2 rad over T = 10 s; 1e-3 rad is far below that
                assert!(moved > 1e-3, "seed {seed}: the noise did not move the walker");
            }
        }
    }
}

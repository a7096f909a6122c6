//! The closed-loop simulator: it detects a collision it must detect (the walker pushed into a wall),
//! a planner run on the shipped simple scene reaches the goal without the walker touching anything, and
//! in an open room neither the walker nor the robot touches anything.

use pamkit::describe::SceneDesc;
use pamkit::plan::{LegStrategy, Planner, PlannerSettingsBuilder};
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

/// Holds the front-left leg with a constant world force from the start.
struct Constant([f64; 2]);
impl Controller for Constant {
    fn act(&mut self, _: &[f64; 6], _: &[f64; 3], _: Option<usize>) -> Action {
        Action {
            leg: Some(0),
            force: self.0,
            robot_path: vec![[1.5, 2.5]],
            ..Action::default()
        }
    }
}

#[test]
fn pushing_the_walker_into_a_wall_is_a_collision_and_resting_is_not() {
    let f = fixture();
    let sc = SceneDesc::from_yaml_str(OPEN, "open.yaml").unwrap();
    let s = sim(&f, &sc, 12.0);
    // 40 N along +x: the walker (6 kg, 5 N s/m along its wheels) tends to 8 m/s with a 1.2 s time
    // constant, so it crosses the 2.8 m to the east wall (x = 5) well within 12 s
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

#[test]
fn a_leg_change_costs_the_robots_travel_at_its_speed_and_the_regrasp_time() {
    let f = fixture();
    let sc = SceneDesc::from_yaml_str(OPEN, "open.yaml").unwrap();
    let s = sim(&f, &sc, 1.0);
    let run = s.run(&mut Constant([5.0, 0.0]), &mut NoObserver, 1).unwrap();
    let first = &run.steps[0];
    // from the robot's start (1.3, 2.0) to the path's one point (1.5, 2.5)
    let d = 0.2f64.hypot(0.5);
    assert!((first.travel - d).abs() < 1e-9, "{}", first.travel);
    let speed = f.robot.file.limits.max_speed.min(f.robot.file.base.max_wheel_speed);
    let st = s.settings();
    let want = d / speed + st.grasp_time + st.dt;
    assert!((first.duration - want).abs() < 1e-6, "{} vs {want}", first.duration);
    // holding the same leg afterwards costs just the step
    assert!(run.steps[1..]
        .iter()
        .all(|r| r.travel == 0.0 && (r.duration - st.dt).abs() < 1e-9));
    assert_eq!(run.leg_changes, 0, "the first grasp is not a change");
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

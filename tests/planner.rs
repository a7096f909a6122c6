//! The hybrid manipulation planner on the walker with its true parameters: free-space pushes, obstacle
//! clearance of the predicted trajectories, stay-put cases, the two leg strategies against each other,
//! and a short closed loop.

use std::time::Duration;

use pamkit::describe::SceneDesc;
use pamkit::miqp::{solve, Settings, Status};
use pamkit::model::grasp_world;
use pamkit::plan::{LegStrategy, OptTraj, Plan, PlanStatus, Planner, PlannerSettings, PlannerSettingsBuilder};

mod common;
use common::{fixture, root, Fixture};

fn scene(yaml: &str) -> SceneDesc {
    SceneDesc::from_yaml_str(yaml, "inline.yaml").unwrap()
}

const OPEN: &str = "name: open\nroom: {min: [0.0, 0.0], max: [5.0, 6.0]}\nobstacles: []\n\
object: {start: [1.5, 1.5, 0.0]}\nrobot: {start: [0.8, 1.5, 0.0]}\n\
goal: {pose: [3.0, 2.5, 0.0], tolerance: {position: 0.15, heading: 0.3}}\n";

fn planner(f: &Fixture, sc: &SceneDesc, settings: PlannerSettings) -> Planner {
    Planner::new(f.model.clone(), f.theta.clone(), &f.robot, &f.walker, sc, settings)
}

/// Applies the plan's first force at its leg for `dt` in model sub-steps of `sub`.
fn apply(f: &Fixture, plan: &Plan, s: [f64; 6], dt: f64, sub: f64) -> [f64; 6] {
    let leg = &f.walker.legs[plan.leg.unwrap()];
    let n = (dt / sub).round() as usize;
    let mut s = s;
    for _ in 0..n {
        let g = grasp_world(&s, leg.at);
        s = f.model.step(&f.theta, &s, plan.force, g, dt / n as f64).unwrap();
    }
    s
}

fn dist(s: &[f64; 6], g: [f64; 3]) -> f64 {
    (s[0] - g[0]).hypot(s[1] - g[1])
}

/// Every predicted position `xi(1..=h)` is outside every grown obstacle part, by the half-planes
/// (`xi(0)` is the measured state, which model error may put a little into the margin).
fn assert_clear(p: &Planner, plan: &Plan) {
    for s in plan.trajectory.iter().skip(1) {
        for (_, hp, i) in &p.workspace().parts {
            let d = hp.signed_distance([s[0], s[1]]);
            assert!(d >= -1e-5, "predicted {s:?} is {d} inside grown obstacle {i}");
        }
    }
}

#[test]
fn input_it_cannot_plan_from_stays_put_with_the_reason_and_keeps_its_memory() {
    let f = fixture();
    let sc = scene(OPEN);
    let mut p = planner(&f, &sc, PlannerSettings::default());
    let s = [1.5, 1.5, 0.0, 0.0, 0.0, 0.0];
    let robot = [0.8, 1.5, 0.0];
    // a plan from here sends the robot to a leg; the planner remembers it
    let first = p.plan(&s, &robot, None);
    assert!(first.is_ok(), "{:?}", first.status);
    let n = f64::NAN;
    // (object state, robot pose, grasped leg, part of the reason)
    type Case = ([f64; 6], [f64; 3], Option<usize>, &'static str);
    let cases: [Case; 5] = [
        ([1.5, n, 0.0, 0.0, 0.0, 0.0], robot, None, "object state"),
        ([1.5, 1.5, 0.0, f64::INFINITY, 0.0, 0.0], robot, None, "object state"),
        (s, [0.8, 1.5, n], None, "robot pose"),
        (
            s,
            robot,
            Some(4),
            "the grasped leg 4 is not a leg of `walker`, whose legs are numbered 0 to 3",
        ),
        ([-10.0, 1.5, 0.0, 0.0, 0.0, 0.0], robot, None, "outside the room"),
    ];
    for (obj, rob, leg, why) in cases {
        let plan = p.plan(&obj, &rob, leg);
        match &plan.status {
            PlanStatus::StayPut { reason } => assert!(reason.contains(why), "{reason}"),
            other => panic!("{obj:?} {rob:?} {leg:?}: {other:?}"),
        }
        assert!(plan.leg.is_none() && plan.force == [0.0, 0.0] && plan.stats.is_empty());
    }
    // the robot outside the room too
    let plan = p.plan(&s, &[6.0, 1.5, 0.0], None);
    assert!(matches!(&plan.status, PlanStatus::StayPut { reason } if reason.contains("robot at [6, 1.5]")));
    // none of it changed what the planner remembers: the same plan as before
    let again = p.plan(&s, &robot, None);
    assert_eq!((again.leg, again.force), (first.leg, first.force));
}

#[test]
fn free_space_push_reduces_the_distance_to_the_goal() {
    let f = fixture();
    let sc = scene(OPEN);
    for strategy in [LegStrategy::Binaries, LegStrategy::Enumerate] {
        let mut p = planner(
            &f,
            &sc,
            PlannerSettingsBuilder::new().strategy(strategy).build().unwrap(),
        );
        let s0 = [1.5, 1.5, 0.0, 0.0, 0.0, 0.0];
        // a first grasp holds still (hold_on_grasp): the plan as solved pushes, the executed force is zero
        let first = p.plan(&s0, &[0.8, 1.5, 0.0], None);
        assert_eq!(first.status, PlanStatus::Ok, "{strategy:?}");
        assert_eq!(first.force, [0.0; 2], "{strategy:?}");
        assert!(first.forces[0][0].hypot(first.forces[0][1]) > 0.1, "{strategy:?}");
        assert!(first.grasp_pose.is_some() && !first.robot_path.is_empty());
        // holding that leg, the robot at its grasp pose, the next step pushes
        let plan = p.plan(&s0, &first.grasp_pose.unwrap(), first.leg);
        assert_eq!(plan.status, PlanStatus::Ok, "{strategy:?}");
        assert_eq!(plan.leg, first.leg, "{strategy:?}");
        let goal = sc.file.goal.pose;
        let end = plan.trajectory.last().unwrap();
        assert!(
            dist(end, goal) < dist(&s0, goal) - 0.5,
            "{strategy:?}: predicted end {end:?}"
        );
        assert!(plan.force[0].hypot(plan.force[1]) > 0.1);
        assert!(plan.force[0].hypot(plan.force[1]) <= f.robot.file.limits.max_force + 1e-6);
        let s1 = apply(&f, &plan, s0, 0.5, 0.01);
        assert!(dist(&s1, goal) < dist(&s0, goal), "{strategy:?}: moved to {s1:?}");
        // the cost parts add up to the solver's objective
        let obj: f64 = plan
            .stats
            .iter()
            .filter_map(|s| s.objective)
            .fold(f64::INFINITY, f64::min);
        assert!(
            (plan.cost.total() - obj).abs() < 1e-5 * (1.0 + obj),
            "{:?} vs {obj}",
            plan.cost
        );
        assert!(plan.grasp_pose.is_some() && !plan.robot_path.is_empty());
    }
}

#[test]
fn unreachable_goals_stay_put_with_a_reason() {
    let f = fixture();
    let inside = r#"name: inside
room: {min: [0.0, 0.0], max: [5.0, 6.0]}
obstacles:
  - {name: bed, box: {center: [3.0, 3.0], size: [2.0, 1.0], yaw: 0.0}}
object: {start: [1.0, 1.0, 0.0]}
robot: {start: [0.5, 0.5, 0.0]}
goal: {pose: [3.0, 3.0, 0.0], tolerance: {position: 0.15, heading: 0.3}}
"#;
    // a closed square of walls around the goal
    let walled = r#"name: walled
room: {min: [0.0, 0.0], max: [5.0, 6.0]}
obstacles:
  - {name: south, box: {center: [3.5, 2.5], size: [2.2, 0.2], yaw: 0.0}}
  - {name: north, box: {center: [3.5, 4.5], size: [2.2, 0.2], yaw: 0.0}}
  - {name: west, box: {center: [2.5, 3.5], size: [0.2, 2.2], yaw: 0.0}}
  - {name: east, box: {center: [4.5, 3.5], size: [0.2, 2.2], yaw: 0.0}}
object: {start: [1.0, 1.0, 0.0]}
robot: {start: [0.5, 0.5, 0.0]}
goal: {pose: [3.5, 3.5, 0.0], tolerance: {position: 0.15, heading: 0.3}}
"#;
    for yaml in [inside, walled] {
        let sc = scene(yaml);
        let mut p = planner(&f, &sc, PlannerSettings::default());
        let plan = p.plan(&[1.0, 1.0, 0.0, 0.0, 0.0, 0.0], &[0.5, 0.5, 0.0], None);
        match &plan.status {
            PlanStatus::StayPut { reason } => {
                assert!(reason.contains("no collision-free path"), "{reason}");
                // the attempt with the fallback margin (default 0, below the margin) says why too
                assert!(
                    reason.contains("with the fallback margin: no collision-free path"),
                    "{reason}"
                );
            }
            s => panic!("{}: expected stay put, got {s:?}", sc.file.name),
        }
        assert_eq!(plan.force, [0.0, 0.0]);
        assert!(plan.leg.is_none());
    }
}

#[test]
fn a_time_limit_without_incumbent_stays_put() {
    let f = fixture();
    let sc = SceneDesc::from_path(root().join("scenes/simple.yaml")).unwrap();
    for strategy in [LegStrategy::Binaries, LegStrategy::Enumerate] {
        // with warm starts (the nominal path's faces) the solver has an incumbent before it looks at
        // the clock: that plan is proven feasible and may be executed
        let settings = PlannerSettingsBuilder::new()
            .strategy(strategy)
            .time_limit(Duration::from_nanos(1))
            .build()
            .unwrap();
        let mut p = planner(&f, &sc, settings);
        let s = sc.file.object.start;
        let plan = p.plan(&[s[0], s[1], s[2], 0.0, 0.0, 0.0], &sc.file.robot.start, None);
        if plan.is_ok() {
            assert_clear(&p, &plan);
            assert!(plan
                .stats
                .iter()
                .any(|s| matches!(s.status, Status::LimitWithIncumbent { .. }) && s.warm_start_accepted));
        }
        // without any warm start there is no incumbent at the limit: stay put
        let settings = PlannerSettingsBuilder::new()
            .strategy(strategy)
            .time_limit(Duration::from_nanos(1))
            .warm_start(false)
            .seed_binaries(false)
            .build()
            .unwrap();
        let mut p = planner(&f, &sc, settings);
        let plan = p.plan(&[s[0], s[1], s[2], 0.0, 0.0, 0.0], &sc.file.robot.start, None);
        match &plan.status {
            PlanStatus::StayPut { reason } => assert!(reason.contains("time_limit (no incumbent)"), "{reason}"),
            s => panic!("expected stay put, got {s:?}"),
        }
        assert!(plan
            .stats
            .iter()
            .all(|s| matches!(s.status, Status::LimitNoIncumbent { .. })));
    }
}

/// The comparable quantity is the **total** objective: trajectory cost + cost of action of the first
/// step's leg + switching costs. Both strategies minimise it over the same linearised dynamics, limits,
/// obstacle constraints and weights; `Enumerate` restricts the leg to be constant over the horizon, which
/// is a feasible choice of the `Binaries` problem with zero switching cost and the same value, so the
/// `Binaries` optimum can only be lower or equal (up to the gap tolerance). The trajectory cost alone is
/// not comparable: `Binaries` may trade a worse trajectory for a cheaper leg.
#[test]
fn binaries_are_never_worse_than_the_best_enumerated_leg_on_recorded_steps() {
    let f = fixture();
    let sc = SceneDesc::from_path(root().join("scenes/simple.yaml")).unwrap();
    // the plan is compared with the step's problem as built here, without the robot-clearance rows
    // (they depend on the planner's memory of its previous solutions; tested on their own below)
    let settings = PlannerSettingsBuilder::new()
        .strategy(LegStrategy::Enumerate)
        .time_limit(Duration::from_secs(20))
        .robot_clearance(false)
        .robot_check_steps(0)
        .build()
        .unwrap();
    let mut p = planner(&f, &sc, settings);
    let st = sc.file.object.start;
    let mut s = [st[0], st[1], st[2], 0.0, 0.0, 0.0];
    let mut grasped: Option<usize> = None;
    let mut compared = 0;
    let mut with_binaries = 0;
    for step in 0..8 {
        let robot = [s[0] - 0.5, s[1] - 0.3, 0.0];
        let sp = p.step_problem(&s, &robot, grasped).unwrap();
        let joint = OptTraj::build(&sp.spec).unwrap();
        let rj = solve(&joint.problem, Settings::default()).unwrap();
        assert_eq!(rj.status, Status::Optimal, "step {step}");
        // `best` over the legs on the cone's side as built (the joint problem's), `best_any` also over
        // the held leg's other push/pull side (the planner solves both)
        let mut best = f64::INFINITY;
        let mut best_any = f64::INFINITY;
        for slot in 0..sp.spec.legs.len() {
            let spec = sp.single_leg(slot);
            let mut other = spec.clone();
            other.cones.iter_mut().for_each(|c| *c = c.flipped());
            for (k, spec) in [spec, other].iter().enumerate() {
                let one = OptTraj::build(spec).unwrap();
                let r = solve(&one.problem, Settings::default()).unwrap();
                if r.status == Status::Optimal {
                    let v = r.objective.unwrap();
                    if k == 0 {
                        best = best.min(v);
                    }
                    best_any = best_any.min(v);
                }
            }
        }
        let bj = rj.objective.unwrap();
        assert!(best.is_finite());
        assert!(
            bj <= best + 1e-6 * best.abs() + 1e-6,
            "step {step}: binaries {bj} > enumerate {best}"
        );
        with_binaries += usize::from(!sp.spec.obstacles.is_empty());
        compared += 1;
        let plan = p.plan(&s, &robot, grasped);
        assert!(plan.is_ok(), "{:?}", plan.status);
        assert!((plan.cost.total() - best_any).abs() <= 1e-5 * (1.0 + best_any.abs()));
        grasped = plan.leg;
        s = apply(&f, &plan, s, 0.5, 0.01);
    }
    assert_eq!(compared, 8);
    assert!(with_binaries > 0, "no recorded step had an obstacle in reach");
}

/// Runs the loop; returns whether the goal was reached and the MIQP time of each step (ms, all of a
/// step's MIQPs together).
fn closed_loop(f: &Fixture, sc: &SceneDesc, strategy: LegStrategy, max_steps: usize) -> (bool, Vec<f64>) {
    closed_loop_with(f, sc, PlannerSettingsBuilder::new().strategy(strategy), max_steps)
}

/// [`closed_loop`] with the planner settings of `settings`.
fn closed_loop_with(
    f: &Fixture,
    sc: &SceneDesc,
    settings: PlannerSettingsBuilder,
    max_steps: usize,
) -> (bool, Vec<f64>) {
    let settings = settings.build().unwrap();
    let strategy = settings.strategy;
    let mut warm = (0usize, 0usize);
    let mut p = planner(f, sc, settings);
    let st = sc.file.object.start;
    let mut s = [st[0], st[1], st[2], 0.0, 0.0, 0.0];
    let mut robot = sc.file.robot.start;
    let mut grasped = None;
    let goal = sc.file.goal.pose;
    let tol = &sc.file.goal.tolerance;
    let radius = f.walker.footprint.radius_about_origin();
    let mut times = Vec::new();
    for _ in 0..max_steps {
        let plan = p.plan(&s, &robot, grasped);
        times.push(plan.stats.iter().map(|x| x.time_s * 1e3).sum());
        warm.0 += plan.stats.iter().filter(|x| x.warm_start_accepted).count();
        warm.1 += plan.stats.len();
        assert!(plan.is_ok(), "{:?} at {s:?}", plan.status);
        assert_clear(&p, &plan);
        grasped = plan.leg;
        robot = plan.grasp_pose.unwrap();
        s = apply(f, &plan, s, 0.5, 0.01);
        // the true footprint's disc never touches an obstacle (the scene's outlines, not grown)
        for o in &sc.obstacles {
            let d = pamkit::plan::geometry::distance_to_polygon([s[0], s[1]], o);
            assert!(d >= radius - 1e-3, "collision: {s:?} is {d} from an obstacle");
        }
        let room = &sc.file.room;
        for v in &pamkit::plan::legs::footprint_world(&f.walker.footprint, &s).vertices {
            let inside = v[0] >= room.min[0] && v[0] <= room.max[0] && v[1] >= room.min[1] && v[1] <= room.max[1];
            assert!(inside, "the footprint corner {v:?} is outside the room");
        }
        let dh = (s[2] - goal[2] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        if dist(&s, goal) <= tol.position && dh.abs() <= tol.heading {
            eprintln!("{strategy:?}: warm start accepted in {} of {} MIQPs", warm.0, warm.1);
            return (true, times);
        }
    }
    (false, times)
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

#[test]
fn receding_horizon_reaches_the_goal_in_an_open_room() {
    let f = fixture();
    let sc = scene(OPEN);
    for strategy in [LegStrategy::Binaries, LegStrategy::Enumerate] {
        let (reached, mut t) = closed_loop(&f, &sc, strategy, 20);
        assert!(reached, "{strategy:?} did not reach the goal in 20 steps");
        eprintln!(
            "open room {strategy:?}: {} steps, MIQP time per step median {:.2} ms, p99 {:.2} ms",
            t.len(),
            percentile(&mut t, 0.5),
            percentile(&mut t, 0.99)
        );
    }
}

/// On the shipped simple scene (a bed between the walker and its goal): at every step of the closed
/// loop the predicted trajectory stays outside every grown obstacle and the walker itself never
/// touches one; it reaches the goal region. Prints the MIQP times per step.
#[test]
fn simple_scene_closed_loop_keeps_clear_and_reaches_the_goal() {
    let f = fixture();
    let sc = SceneDesc::from_path(root().join("scenes/simple.yaml")).unwrap();
    for strategy in [LegStrategy::Enumerate, LegStrategy::Binaries] {
        // this loop's base jumps to each grasp pose (no swing limit), so the planner's cone of the
        // directions a base can swing to is off here; with it this loop needs 72 steps (the cone's own
        // closed loop is tests/force_cone.rs)
        let settings = PlannerSettingsBuilder::new().strategy(strategy).force_cone(false);
        let (reached, mut t) = closed_loop_with(&f, &sc, settings, 60);
        eprintln!(
            "simple scene {strategy:?}: {} steps, MIQP time per step median {:.2} ms, p99 {:.2} ms, max {:.2} ms",
            t.len(),
            percentile(&mut t, 0.5),
            percentile(&mut t, 0.99),
            percentile(&mut t, 1.0)
        );
        assert!(reached, "{strategy:?} did not reach the goal in 60 steps");
    }
}

/// One MPC step's MIQPs written as MPS, read back and solved, give the planner's own optimum.
#[test]
fn one_step_exports_to_mps_and_solves_the_same() {
    let f = fixture();
    let sc = SceneDesc::from_path(root().join("scenes/simple.yaml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let st = sc.file.object.start;
    // near the bed, so obstacle binaries are present
    let s = [1.0, 2.0, st[2], 0.0, 0.0, 0.0];
    for strategy in [LegStrategy::Binaries, LegStrategy::Enumerate] {
        // the exported problems carry no robot-clearance rows (they depend on the planner's memory); no
        // robot margin, so all four legs' pre-grasp poses beside the bed count as reachable
        let settings = PlannerSettingsBuilder::new()
            .strategy(strategy)
            .time_limit(Duration::from_secs(30))
            .robot_clearance(false)
            .robot_check_steps(0)
            .robot_margin(0.0)
            .build()
            .unwrap();
        let mut p = planner(&f, &sc, settings);
        let paths = pamkit::plan::write_step_mps(&p, &s, &sc.file.robot.start, None, dir.path()).unwrap();
        assert_eq!(paths.len(), if strategy == LegStrategy::Binaries { 1 } else { 4 });
        let mut best = f64::INFINITY;
        for path in &paths {
            let m = pamkit::miqp::mps::read_file(path).unwrap();
            assert!(!m.problem.binaries().is_empty(), "{}", path.display());
            let r = solve(&m.problem, Settings::default()).unwrap();
            assert_eq!(r.status, Status::Optimal, "{}", path.display());
            best = best.min(m.file_objective(r.objective.unwrap()));
        }
        let plan = p.plan(&s, &sc.file.robot.start, None);
        assert!(plan.is_ok());
        assert!(
            (plan.cost.total() - best).abs() <= 1e-5 * (1.0 + best.abs()),
            "{strategy:?}: plan {} vs MPS {best}",
            plan.cost.total()
        );
    }
}

const WALL: &str = "name: wall\nroom: {min: [0.0, 0.0], max: [5.0, 3.0]}\nobstacles: []\n\
object: {start: [1.0, 0.42, 0.0]}\nrobot: {start: [1.438, 0.147, 3.14159]}\n\
goal: {pose: [3.5, 0.45, 0.0], tolerance: {position: 0.15, heading: 0.3}}\n";

/// The smallest distance of the robot's base to the room's walls over the grasp poses of every horizon
/// step, at the step's start and end (the base follows the grasp pose as the object moves), minus the
/// robot's radius: negative means the disc is in a wall. `held`: a held leg and the base's direction
/// from it, which its base keeps (the executor's force tracking does not swing it).
fn robot_wall_clearance(f: &Fixture, plan: &Plan, sc: &SceneDesc, held: Option<(usize, [f64; 2])>) -> f64 {
    let (lo, hi) = (sc.file.room.min, sc.file.room.max);
    let offset = f.robot.file.gripper.offset;
    let mut worst = f64::INFINITY;
    for (t, (u, &l)) in plan.forces.iter().zip(&plan.legs).enumerate() {
        for s in &plan.trajectory[t..t + 2] {
            let leg = &f.walker.legs[l];
            let p = match held.filter(|h| h.0 == l) {
                Some((_, e)) => {
                    let g = pamkit::plan::legs::leg_world(s, leg);
                    [g[0] + offset * e[0], g[1] + offset * e[1]]
                }
                None => {
                    let p = pamkit::plan::grasp_pose(s, leg, offset, *u);
                    [p[0], p[1]]
                }
            };
            let d = (p[0] - lo[0]).min(hi[0] - p[0]).min(p[1] - lo[1]).min(hi[1] - p[1]);
            worst = worst.min(d - f.robot.file.base.radius);
        }
    }
    worst
}

/// Pulling the walker along a wall: with the robot-clearance rows (the default) every grasp pose of
/// the horizon keeps the robot's disc out of the walls and the walker still moves toward the goal.
/// Holding the leg next to the wall from a base 30 degrees off it, the plan keeps the base on that line
/// (the executor's force tracking does not swing it), clear of the wall; held from a base already in
/// the wall (the scene's robot start, on the wall's line), the plan takes it no deeper.
#[test]
fn pulling_along_a_wall_keeps_the_robot_out_of_it() {
    let f = fixture();
    let sc = scene(WALL);
    let s0 = [1.0, 0.42, 0.0, 0.0, 0.0, 0.0];
    // the scene's robot start holds front_right from inside the wall: a free start to grasp from
    let robot = [1.6, 1.2, 0.0];
    let goal = sc.file.goal.pose;
    for strategy in [LegStrategy::Enumerate, LegStrategy::Binaries] {
        let on = PlannerSettingsBuilder::new().strategy(strategy).build().unwrap();
        let plan = planner(&f, &sc, on.clone()).plan(&s0, &robot, None);
        assert_eq!(plan.status, PlanStatus::Ok, "{strategy:?}");
        let c = robot_wall_clearance(&f, &plan, &sc, None);
        assert!(c >= 0.0, "{strategy:?}: the base is {} m inside a wall", -c);
        let end = plan.trajectory.last().unwrap();
        assert!(
            dist(end, goal) < dist(&s0, goal) - 0.3,
            "{strategy:?}: predicted end {end:?}"
        );

        // front_right, 0.147 m from the wall, held from 30 degrees off the wall
        let g = pamkit::plan::legs::leg_world(&s0, &f.walker.legs[1]);
        let e = [30f64.to_radians().cos(), 30f64.to_radians().sin()];
        let offset = f.robot.file.gripper.offset;
        let base = [g[0] + offset * e[0], g[1] + offset * e[1], (-e[1]).atan2(-e[0])];
        let plan = planner(&f, &sc, on.clone()).plan(&s0, &base, Some(1));
        assert_eq!(plan.status, PlanStatus::Ok, "{strategy:?}");
        let c = robot_wall_clearance(&f, &plan, &sc, Some((1, e)));
        assert!(c >= 0.0, "{strategy:?}: the held base is {} m inside a wall", -c);
        let end = plan.trajectory.last().unwrap();
        assert!(
            dist(end, goal) < dist(&s0, goal) - 0.3,
            "{strategy:?}: held, predicted end {end:?}"
        );
        // held from the scene's robot start, already in the wall: the base may stay, no deeper (to the
        // rows' linearisation, 1 cm)
        let r = sc.file.robot.start;
        let e = [r[0] - g[0], r[1] - g[1]];
        let e = [e[0] / e[0].hypot(e[1]), e[1] / e[0].hypot(e[1])];
        let now = r[1].min(r[0]) - f.robot.file.base.radius;
        let plan = planner(&f, &sc, on).plan(&s0, &r, Some(1));
        if plan.status == PlanStatus::Ok && plan.leg == Some(1) {
            let c = robot_wall_clearance(&f, &plan, &sc, Some((1, e)));
            assert!(c >= now - 0.01, "{strategy:?}: the held base went from {now} to {c} m");
        }
    }
}

/// `PlannerSettings::rounding_frequency` reaches the B&B: with the rounding heuristic on every node
/// the same steps get the same plans (up to the gaps) from more convex solves; with the default (0)
/// no solve is spent on it.
#[test]
fn the_rounding_heuristic_setting_reaches_the_search() {
    let f = fixture();
    let sc = SceneDesc::from_path(root().join("scenes/simple.yaml")).unwrap();
    let make = |rf: u64| {
        let s = PlannerSettingsBuilder::new()
            .strategy(LegStrategy::Enumerate)
            .rounding_frequency(rf)
            .time_limit(Duration::from_secs(20))
            .build()
            .unwrap();
        assert_eq!(s.rounding_frequency, rf);
        planner(&f, &sc, s)
    };
    assert_eq!(PlannerSettings::default().rounding_frequency, 0);
    let (mut off, mut on) = (make(0), make(1));
    let st = sc.file.object.start;
    let mut s = [st[0], st[1], st[2], 0.0, 0.0, 0.0];
    let mut grasped: Option<usize> = None;
    let (mut solves_off, mut solves_on, mut branched) = (0, 0, 0);
    for step in 0..10 {
        let robot = [s[0] - 0.5, s[1] - 0.3, 0.0];
        let a = off.plan(&s, &robot, grasped);
        let b = on.plan(&s, &robot, grasped);
        assert!(a.is_ok() && b.is_ok(), "step {step}: {:?} {:?}", a.status, b.status);
        let (ca, cb) = (a.cost.total(), b.cost.total());
        assert!(
            (ca - cb).abs() <= 1e-5 * (1.0 + ca.abs()),
            "step {step}: {ca} against {cb}"
        );
        solves_off += a.stats.iter().map(|x| x.relaxations).sum::<u64>();
        solves_on += b.stats.iter().map(|x| x.relaxations).sum::<u64>();
        branched += usize::from(a.stats.iter().any(|x| x.nodes > 1));
        grasped = a.leg;
        s = apply(&f, &a, s, 0.5, 0.01);
    }
    println!(
        "steps with a branched MIQP {branched}, convex solves {solves_off} (off) against {solves_on} (every node)"
    );
    assert!(branched > 0, "no step branched: the comparison says nothing");
    assert!(
        solves_on > solves_off,
        "{solves_on} solves with the heuristic, {solves_off} without"
    );
}

//! The planner on states recorded from `pamkit sim` on `scenes/cluttered.yaml` with the walker
//! posterior, planned here with the true parameters (`objects/walker.truth_process.yaml`) by a fresh
//! planner: a held leg beside a doorway's wall; and the scene's start with cheap re-grasps, where the
//! joint `Binaries` MIQP is hard.

use std::time::Duration;

use pamkit::describe::SceneDesc;
use pamkit::miqp::Status;
use pamkit::model::Truth;
use pamkit::plan::{grasp_pose, LegStrategy, Plan, PlanStatus, Planner, PlannerSettings, PlannerSettingsBuilder};

mod common;
use common::{fixture, root, Fixture};

/// Plans one step from a fresh planner with the true parameters on the cluttered scene.
fn plan_once(object: &[f64; 6], robot: &[f64; 3], held: usize, settings: PlannerSettings) -> Plan {
    plan_with(&fixture(), object, robot, held, settings)
}

/// [`plan_once`] with the walker and robot of `f`.
fn plan_with(f: &Fixture, object: &[f64; 6], robot: &[f64; 3], held: usize, settings: PlannerSettings) -> Plan {
    let path = root().join("objects/walker.truth_process.yaml");
    let theta = Truth::from_path(&path).unwrap().theta(&f.model, &path).unwrap();
    let sc = SceneDesc::from_path(root().join("scenes/cluttered.yaml")).unwrap();
    let mut p = Planner::new(f.model.clone(), theta, &f.robot, &f.walker, &sc, settings);
    p.plan(object, robot, Some(held))
}

/// The object state, robot pose and held leg 40 MPC steps into seed 6 of `pamkit sim` on the cluttered
/// scene with the walker posterior: the base stands in the doorway next to the partition's wall.
const OBJECT: [f64; 6] = [2.631245, 3.486326, 0.215521, -0.023032, 0.018422, -0.044445];
const ROBOT: [f64; 3] = [2.737121, 3.044802, 2.588081];
const HELD: usize = 3;

/// 44 MPC steps into seed 6 with the walker posterior of `simulate-trials --seed 2`: the base in the
/// doorway, 9 cm from the right partition's end, the walker half a metre north of it (a state for
/// `a_second_miqp_thread_gives_the_same_plans`).
const OBJECT_44: [f64; 6] = [2.79099, 3.54528, 0.23609, -0.00055, -0.00955, 0.04147];
const ROBOT_44: [f64; 3] = [2.741, 2.985, 1.799];

/// The walker at rest where the cluttered scene starts, its leg 2 held, re-grasps made cheap (no
/// re-grasp cost, travel weight 1): a change to another leg is the best plan, and the joint MIQP of
/// `Binaries` does not prove it within a microsecond (nor within its default 50 ms here). Cut short at
/// the seed (the held leg), the other legs' single-leg problems are solved with the best total so far
/// as cutoff, so the plan is the change and costs no more than `Enumerate`'s.
#[test]
fn a_joint_search_cut_short_is_never_worse_than_enumerate() {
    let object = [1.21426, 1.21717, -0.12181, 0.0, 0.0, 0.0];
    let held = 2;
    let mut f = fixture();
    f.robot.file.planning.regrasp_cost = 0.0;
    f.robot.file.planning.travel_weight = 1.0;
    let robot = grasp_pose(&object, &f.walker.legs[held], f.robot.file.gripper.offset, [0.0, 0.0]);
    let limit = Duration::from_secs(20);
    let run = |s: PlannerSettingsBuilder| plan_with(&f, &object, &robot, held, s.time_limit(limit).build().unwrap());
    let pe = run(PlannerSettingsBuilder::new().strategy(LegStrategy::Enumerate));
    assert!(pe.is_ok(), "{:?}", pe.status);
    // the state this test stands for: a change beats the held leg
    assert_ne!(pe.leg, Some(held), "enumerate keeps the held leg: {:?}", pe.cost);
    for joint in [Duration::from_micros(1), Duration::from_millis(50)] {
        let pb = run(PlannerSettingsBuilder::new()
            .strategy(LegStrategy::Binaries)
            .joint_time_limit(joint));
        assert!(pb.is_ok(), "{joint:?}: {:?}", pb.status);
        let (te, tb) = (pe.cost.total(), pb.cost.total());
        assert!(
            tb <= te + 1e-6 * (1.0 + te),
            "{joint:?}: binaries {tb} (leg {:?}) > enumerate {te} (leg {:?})",
            pb.leg,
            pe.leg
        );
        let statuses: Vec<Status> = pb.stats.iter().filter(|s| s.leg.is_none()).map(|s| s.status).collect();
        assert!(!statuses.is_empty(), "{joint:?}: no joint MIQP was solved");
        if joint < Duration::from_millis(1) {
            assert!(
                statuses
                    .iter()
                    .all(|s| matches!(s, Status::LimitWithIncumbent { .. } | Status::LimitNoIncumbent { .. })),
                "{joint:?}: a joint MIQP ended {statuses:?}"
            );
        }
    }
}

/// The object state and robot pose at seed 2, MPC step 34 of `pamkit sim` on the cluttered scene with
/// the walker posterior, the rear leg 3 held beside the partition (a state for
/// `a_second_miqp_thread_gives_the_same_plans`).
const SEED2_OBJECT: [f64; 6] = [3.049502, 3.690220, 0.357276, 0.060189, -0.016280, 0.030501];
const SEED2_ROBOT: [f64; 3] = [2.816450, 3.168376, 0.898496];

/// A state recorded from `pamkit sim` on the cluttered scene (posterior 1, seed 2): the walker just
/// north of the doorway, its rear leg 3 held from the doorway.
const SEEDLESS_OBJECT: [f64; 6] = [
    2.6867154155837945,
    3.5540642098301607,
    0.3998668602354347,
    0.28168625532271746,
    0.15863660552171133,
    -0.17016854527516237,
];
const SEEDLESS_ROBOT: [f64; 3] = [2.6738889906471064, 2.977444401607666, 1.7397637974267433];

/// There the held leg's single-leg MIQP has no plan, so the `Binaries` seed has none. A joint search
/// from no incumbent ran into its time limit in such states; instead the other legs' single-leg
/// problems decide, and the plan is `Enumerate`'s: a change of leg, no joint MIQP solved.
#[test]
fn a_seed_leg_without_a_plan_decides_like_enumerate_without_a_joint_search() {
    let plan = |st: LegStrategy| {
        plan_once(
            &SEEDLESS_OBJECT,
            &SEEDLESS_ROBOT,
            3,
            PlannerSettingsBuilder::new().strategy(st).build().unwrap(),
        )
    };
    let (pe, pb) = (plan(LegStrategy::Enumerate), plan(LegStrategy::Binaries));
    assert!(pe.is_ok() && pb.is_ok(), "{:?} {:?}", pe.status, pb.status);
    // the state this test stands for: the held leg is not the plan
    assert_ne!(pe.leg, Some(3), "{:?}", pe.cost);
    assert_eq!(pb.leg, pe.leg);
    let (te, tb) = (pe.cost.total(), pb.cost.total());
    assert!((tb - te).abs() <= 1e-6 * (1.0 + te), "binaries {tb}, enumerate {te}");
    let joint: Vec<Status> = pb.stats.iter().filter(|s| s.leg.is_none()).map(|s| s.status).collect();
    assert!(joint.is_empty(), "joint MIQPs solved: {joint:?}");
}

/// The object state and robot pose at seed 9, MPC step 23 of `pamkit sim` on the cluttered scene with
/// the walker posterior (the executor tracking no stale prediction on a grasp step): the walker in the
/// doorway, its centre 0.026 m inside the obstacles grown by its footprint radius plus the margin (it
/// coasted there while the robot stayed put holding leg 3), 0.024 m outside those grown by the radius.
const SEED9_OBJECT: [f64; 6] = [2.615370, 3.202302, 1.055002, 0.050972, 0.023861, -0.170867];
const SEED9_ROBOT: [f64; 3] = [2.717959, 2.656596, 1.387302];

/// Seed 9, MPC step 23: inside the margin's band no leg has a feasible plan, and the robot stayed put
/// there until the run ended stuck. With the fallback margin ([`PlannerSettings::fallback_margin`]) the
/// step is planned once more in the free space of the footprint radius alone: a plan, every predicted
/// position of it outside the obstacles grown by the radius.
#[test]
fn inside_the_margin_band_the_fallback_margin_plans_clear_of_the_radius_grown_obstacles() {
    let f = fixture();
    let margin = PlannerSettings::default().margin;
    let sc = SceneDesc::from_path(root().join("scenes/cluttered.yaml")).unwrap();
    let radius = f.walker.footprint.radius_about_origin();
    let tight = pamkit::plan::nominal::Workspace::new(&sc, radius);
    let loose = pamkit::plan::nominal::Workspace::new(&sc, radius + margin);
    assert!(loose.depth([SEED9_OBJECT[0], SEED9_OBJECT[1]]) < 0.0);
    for st in [LegStrategy::Enumerate, LegStrategy::Binaries] {
        let off = PlannerSettingsBuilder::new()
            .strategy(st)
            .fallback_margin(margin)
            .build()
            .unwrap();
        let stuck = plan_with(&f, &SEED9_OBJECT, &SEED9_ROBOT, 3, off);
        // the state this test stands for: nothing feasible with the margin
        assert!(
            matches!(&stuck.status, PlanStatus::StayPut { reason } if reason.contains("infeasible")),
            "{st:?}: {:?}",
            stuck.status
        );
        let plan = plan_with(
            &f,
            &SEED9_OBJECT,
            &SEED9_ROBOT,
            3,
            PlannerSettingsBuilder::new().strategy(st).build().unwrap(),
        );
        assert!(plan.is_ok(), "{st:?}: {:?}", plan.status);
        for s in &plan.trajectory[1..] {
            let d = tight.depth([s[0], s[1]]);
            assert!(d >= -1e-4, "{st:?}: a predicted position {:?} is {d} m inside", &s[..2]);
        }
    }
}

/// The object state and robot pose at seed 12, MPC step 32 of `pamkit sim` on the cluttered scene with
/// the walker posterior: leg 3 held from the doorway, the walker set moving north-east by the step
/// before (a state for `a_second_miqp_thread_gives_the_same_plans`).
const SEED12_OBJECT: [f64; 6] = [2.583664, 3.493933, 0.292626, 0.293080, 0.211440, 0.091041];
const SEED12_ROBOT: [f64; 3] = [2.680903, 3.003392, 2.380837];

/// A state recorded from `pamkit sim` on the cluttered scene (posterior 1, seed 13): the walker
/// leaving the doorway northwards, set moving by the step before, its rear leg 3 held from the doorway.
const BRAKE_OBJECT: [f64; 6] = [
    2.5690158946856987,
    3.830137405594866,
    1.1041304835232113,
    0.040834069293992366,
    0.17579850919606202,
    -0.1019825960412001,
];
const BRAKE_ROBOT: [f64; 3] = [2.6942575505463404, 3.29146222775199, 1.4220384116776517];

/// A state recorded from `pamkit sim` on the cluttered scene (posterior 1, seed 3, MPC step 28): the
/// walker turning north out of the doorway at 0.28 m/s, its rear leg 3 held from the doorway, the base
/// beside the right partition's end.
const DOORWAY_BRAKE_OBJECT: [f64; 6] = [
    2.591979414640366,
    3.484161954476425,
    0.9048197710953733,
    0.044644910224721605,
    0.27438194264142024,
    -0.493722218802191,
];
const DOORWAY_BRAKE_ROBOT: [f64; 3] = [2.7380888700610018, 2.919904357952692, 1.7334027255379967];

/// The held leg's plans at `object`, `robot` with the default [`PlannerSettings::unstick_share`] and
/// with the rule off (0), both executing leg 3 by `strategy`; the plan with the rule off brakes the
/// walker (its first force within 60 degrees of against the motion) only to push along it from the
/// next step on: the push-and-brake cycle in which seed 12 once stalled for 50 s beside the partition.
fn braking(object: &[f64; 6], robot: &[f64; 3], st: LegStrategy) -> (Plan, Plan) {
    let speed = object[3].hypot(object[4]);
    assert!(speed >= PlannerSettings::default().unstick_speed, "{speed}");
    let plan = |share: f64| {
        let s = PlannerSettingsBuilder::new()
            .strategy(st)
            .unstick_share(share)
            .build()
            .unwrap();
        plan_once(object, robot, 3, s)
    };
    let (on, off) = (plan(PlannerSettings::default().unstick_share), plan(0.0));
    for p in [&on, &off] {
        assert_eq!(p.leg, Some(3), "{st:?}: {:?}", p.status);
    }
    let along = |f: &[f64; 2]| (f[0] * object[3] + f[1] * object[4]) / (f[0].hypot(f[1]) * speed);
    assert!(
        along(&off.forces[0]) < -0.5 && along(&off.forces[1]) > 0.5,
        "{st:?}: the plan no longer brakes here: {:?}",
        &off.forces[..2]
    );
    (on, off)
}

/// How many MIQPs of the plan's step solved the held leg 3.
fn held_solves(p: &Plan) -> usize {
    p.stats.iter().filter(|s| s.leg == Some(3)).count()
}

/// Beside the partition's end the held leg's braking plan leans on its robot-clearance rows: it is
/// solved once more without them ([`PlannerSettings::unstick_share`]), and that plan, which pushes on,
/// costs less and is kept. With the rule off the held leg is solved once and brakes.
#[test]
fn a_braking_plan_held_by_its_rows_is_solved_once_more_without_them() {
    for st in [LegStrategy::Enumerate, LegStrategy::Binaries] {
        let (on, off) = braking(&DOORWAY_BRAKE_OBJECT, &DOORWAY_BRAKE_ROBOT, st);
        assert_eq!(held_solves(&off), 1, "{st:?}");
        assert_eq!(held_solves(&on), 2, "{st:?}");
        assert!(
            on.cost.total() < off.cost.total() - 1e-3,
            "{st:?}: {:?} against {:?}",
            on.cost,
            off.cost
        );
    }
}

/// North of the doorway the held leg's plan brakes too, but none of its robot-clearance rows holds
/// with equality: without them the same plan would come back (65 of 65 such re-solves found the same
/// cost on the simple and cluttered scenes, BENCHMARKS.md, issue 6), so the held leg is solved once,
/// and the plan is the one the rule off gives.
#[test]
fn a_braking_plan_its_rows_do_not_hold_is_not_solved_again() {
    for st in [LegStrategy::Enumerate, LegStrategy::Binaries] {
        let (on, off) = braking(&BRAKE_OBJECT, &BRAKE_ROBOT, st);
        assert_eq!(held_solves(&on), 1, "{st:?}");
        assert_eq!(on.forces, off.forces, "{st:?}");
    }
}

/// `PlannerSettings::miqp_threads` 2 (a second thread solving node relaxations ahead) plans exactly
/// as 1 on the recorded doorway states, whose MIQPs branch: the same plan, bit for bit, from MIQPs
/// with the same nodes and interior-point iterations. The time limits are long, so that only the
/// search decides.
#[test]
fn a_second_miqp_thread_gives_the_same_plans() {
    let f = fixture();
    let limit = Duration::from_secs(20);
    let states = [
        (OBJECT, ROBOT),
        (OBJECT_44, ROBOT_44),
        (SEED2_OBJECT, SEED2_ROBOT),
        (SEED9_OBJECT, SEED9_ROBOT),
        (SEED12_OBJECT, SEED12_ROBOT),
    ];
    let mut branched = 0;
    for strategy in [LegStrategy::Enumerate, LegStrategy::Binaries] {
        for (object, robot) in &states {
            let run = |t: usize| {
                let s = PlannerSettingsBuilder::new()
                    .strategy(strategy)
                    .miqp_threads(t)
                    .time_limit(limit)
                    .joint_time_limit(limit)
                    .build()
                    .unwrap();
                plan_with(&f, object, robot, HELD, s)
            };
            let (one, two) = (run(1), run(2));
            let what = format!("{strategy:?} at {object:?}");
            let bits = |v: &[[f64; 2]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(one.status, two.status, "{what}");
            assert_eq!((one.leg, one.legs.clone()), (two.leg, two.legs.clone()), "{what}");
            assert_eq!(bits(&one.forces), bits(&two.forces), "{what}");
            assert_eq!(one.cost.total().to_bits(), two.cost.total().to_bits(), "{what}");
            let work = |p: &Plan| {
                p.stats
                    .iter()
                    .map(|s| (s.leg, s.status, s.nodes, s.iterations))
                    .collect::<Vec<_>>()
            };
            assert_eq!(work(&one), work(&two), "{what}");
            branched += one.stats.iter().filter(|s| s.nodes > 1).count();
        }
    }
    assert!(
        branched >= 5,
        "only {branched} MIQPs branched: the comparison says little"
    );
}

//! A held leg beside a doorway's wall (`scenes/cluttered.yaml`, the state where seed 6 stalled): with
//! the robot-clearance rows alone the plan defers its force to the next step at every MPC step; the
//! re-solve without the rows ([`PlannerSettings::unstick_share`]) pushes now, and costs less.

use pamkit::describe::SceneDesc;
use pamkit::model::Truth;
use pamkit::plan::{LegStrategy, Plan, PlanStatus, Planner, PlannerSettings, PlannerSettingsBuilder};

mod common;
use common::{fixture, root};

/// The object state, robot pose and held leg 40 MPC steps into seed 6 of `pamkit sim` on the cluttered
/// scene with the walker posterior: the base stands in the doorway next to the partition's wall.
const OBJECT: [f64; 6] = [2.631245, 3.486326, 0.215521, -0.023032, 0.018422, -0.044445];
const ROBOT: [f64; 3] = [2.737121, 3.044802, 2.588081];
const HELD: usize = 3;

fn first_share(plan: &Plan) -> f64 {
    let n = |f: &[f64; 2]| f[0].hypot(f[1]);
    let peak = plan.forces.iter().map(n).fold(0.0, f64::max);
    n(&plan.forces[0]) / peak
}

#[test]
fn a_held_leg_beside_a_doorway_pushes_now_instead_of_deferring() {
    let f = fixture();
    let path = root().join("objects/walker.truth_process.yaml");
    let theta = Truth::from_path(&path).unwrap().theta(&f.model, &path).unwrap();
    let sc = SceneDesc::from_path(root().join("scenes/cluttered.yaml")).unwrap();
    let plan = |s: PlannerSettings| {
        let mut p = Planner::new(f.model.clone(), theta.clone(), &f.robot, &f.walker, &sc, s);
        p.plan(&OBJECT, &ROBOT, Some(HELD))
    };
    for strategy in [LegStrategy::Enumerate, LegStrategy::Binaries] {
        let on = PlannerSettingsBuilder::new().strategy(strategy).build().unwrap();
        let share = on.unstick_share;
        let off = PlannerSettingsBuilder::new()
            .strategy(strategy)
            .unstick_share(0.0)
            .build()
            .unwrap();
        let (with, without) = (plan(on), plan(off));
        for p in [&with, &without] {
            assert_eq!(p.status, PlanStatus::Ok, "{strategy:?}");
            assert_eq!(p.leg, Some(HELD), "{strategy:?}");
        }
        // the state this test stands for: the rows hold the first step's force down
        assert!(
            first_share(&without) < share,
            "{strategy:?}: without the re-solve the plan no longer defers: {:?}",
            without.forces
        );
        assert!(
            first_share(&with) >= share,
            "{strategy:?}: the plan still defers: {:?}",
            with.forces
        );
        assert!(
            with.cost.total() < without.cost.total(),
            "{strategy:?}: {:?} against {:?}",
            with.cost,
            without.cost
        );
    }
}

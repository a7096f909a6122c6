//! The nominal headings of one MPC step on the shipped walker and rooms (`plan::reference`): the
//! rolling axis along the path's tangent on a straight stretch, the turn into the goal heading at the
//! end, forwards or backwards by where the held leg leaves the robot room, and nominal positions that
//! never cross a grown obstacle.

use std::f64::consts::{FRAC_PI_4, PI};

use pamkit::describe::SceneDesc;
use pamkit::plan::reference::{rolling_axis, wrap};
use pamkit::plan::{LegStrategy, Planner, PlannerSettings, PlannerSettingsBuilder};

mod common;
use common::{fixture, root, Fixture};

fn planner(f: &Fixture, scene: &str, settings: PlannerSettings) -> Planner {
    let sc = SceneDesc::from_path(root().join(format!("scenes/{scene}.yaml"))).unwrap();
    Planner::new(f.model.clone(), f.theta.clone(), &f.robot, &f.walker, &sc, settings)
}

fn settings() -> PlannerSettings {
    PlannerSettingsBuilder::new()
        .strategy(LegStrategy::Enumerate)
        .build()
        .unwrap()
}

/// Every nominal position and every straight step between two of them is in the object's free space.
fn assert_nominal_free(p: &Planner, nominal: &[[f64; 6]]) {
    let ws = p.workspace();
    for w in nominal[1..].windows(2) {
        let (a, b) = ([w[0][0], w[0][1]], [w[1][0], w[1][1]]);
        assert!(
            ws.is_free(a) && ws.segment_free(a, b),
            "{a:?} -> {b:?} crosses an obstacle"
        );
    }
}

#[test]
fn the_walkers_rolling_axis_is_its_body_x() {
    // wheels along x: mu_x 5 against mu_y 30 N s/m
    let f = fixture();
    let axis = rolling_axis(&f.model, &f.theta, 0.5, 0.05, 0.3).unwrap();
    assert!(axis.abs() < 1e-9, "{axis}");
}

#[test]
fn bedside_headings_follow_the_straight_path_then_turn_to_the_goal() {
    // the shortest path from (2, 4) to (3.5, 2.5) is the straight diagonal, tangent -pi/4
    let f = fixture();
    let p = planner(&f, "bedside", settings());
    let s0 = [2.0, 4.0, 0.7, 0.0, 0.0, 0.0];
    let step = p.step_problem(&s0, &[2.5, 4.5, 0.0], None).unwrap();
    let th: Vec<f64> = step.nominal.iter().map(|s| s[2]).collect();
    // forwards (the smaller total turn): from 0.7 down to -pi/4 at most 0.5 rad/s x 0.5 s per step
    for w in th.windows(2) {
        assert!(w[1] <= w[0] + 1e-12 && w[0] - w[1] <= 0.25 + 1e-12, "{th:?}");
    }
    for (k, t) in th.iter().enumerate().skip(6) {
        assert!((t + FRAC_PI_4).abs() < 1e-6, "step {k}: {t} (all {th:?})");
    }
    // the carrot asks for the tangent heading too
    assert!((step.spec.target[2] + FRAC_PI_4).abs() < 1e-6, "{:?}", step.spec.target);
    assert_nominal_free(&p, &step.nominal);

    // 0.45 m before the goal, rolling along the diagonal: the nominal turns into the goal's 0.2
    let near = [3.5 - 0.32, 2.5 + 0.32, -FRAC_PI_4, 0.2, -0.2, 0.0];
    let step = p.step_problem(&near, &[3.0, 3.0, 0.0], Some(0)).unwrap();
    let th: Vec<f64> = step.nominal.iter().map(|s| s[2]).collect();
    assert!(th[1] > -FRAC_PI_4 + 0.05, "the turn starts at once: {th:?}");
    assert!((th[10] - 0.2).abs() < 1e-6, "{th:?}");
    assert!((step.spec.target[2] - 0.2).abs() < 1e-6 && step.spec.target[3] == 0.0);
    assert_nominal_free(&p, &step.nominal);
}

#[test]
fn simple_rolls_backwards_when_forwards_would_put_the_robot_into_the_bed() {
    // simple: up the gap between the left wall and the bed (tangent about +y), heading 0. Holding the
    // rear-right leg forwards (heading +pi/2) puts the robot's base on the bed side, where it does not
    // fit; backwards (heading -pi/2) puts it on the wall side. Holding the rear-left leg, forwards fits.
    let f = fixture();
    let p = planner(&f, "simple", settings());
    let s0 = [1.0, 1.2, 0.0, 0.0, 0.0, 0.0];
    let tangent = |n: &[[f64; 6]]| (n[10][1] - n[9][1]).atan2(n[10][0] - n[9][0]);
    let rear_right = p.step_problem(&s0, &[0.6, 0.5, 0.0], Some(3)).unwrap();
    let t = tangent(&rear_right.nominal);
    assert!((t - PI / 2.0).abs() < 0.2, "tangent {t}");
    let last = rear_right.nominal[10][2];
    assert!(wrap(last - (t - PI)).abs() < 1e-6, "backwards: {last} vs tangent {t}");
    assert_nominal_free(&p, &rear_right.nominal);
    let rear_left = p.step_problem(&s0, &[0.6, 0.5, 0.0], Some(2)).unwrap();
    let last = rear_left.nominal[10][2];
    assert!(wrap(last - t).abs() < 1e-6, "forwards: {last} vs tangent {t}");
    assert_nominal_free(&p, &rear_left.nominal);
}

#[test]
fn without_alignment_headings_interpolate_to_the_goal() {
    let f = fixture();
    let s = PlannerSettingsBuilder::new().align_rolling_axis(false).build().unwrap();
    let p = planner(&f, "bedside", s);
    let s0 = [2.0, 4.0, 0.7, 0.0, 0.0, 0.0];
    let step = p.step_problem(&s0, &[2.5, 4.5, 0.0], None).unwrap();
    let len = (1.5f64).hypot(1.5);
    for (k, s) in step.nominal.iter().enumerate().skip(1) {
        let f = (k as f64 * 0.15 / len).min(1.0);
        assert!((s[2] - (0.7 + f * (0.2 - 0.7))).abs() < 1e-6, "step {k}: {}", s[2]);
    }
}

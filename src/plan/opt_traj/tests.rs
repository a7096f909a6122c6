//! Unit tests of OptTraj: the objective against the recomputed costs, the limits and the obstacle
//! segments at a solution, a single-leg solution embedded in the joint problem, the named problem and
//! the active extra rows; `spec` is the small double-integrator spec other modules' tests build on.

use nalgebra::{SMatrix, SVector};

use super::*;
use crate::geometry::Polygon;
use crate::miqp::{solve, Settings, Status};
use crate::plan::geometry::HalfPlanes;
use crate::plan::robot_clearance::StateRow;

/// A double integrator (unit mass, no friction) with force on x and y, exact at step `dt`.
pub(crate) fn spec(h: usize, start: [f64; 6], target: [f64; 6], obstacles: Vec<ObstaclePart>) -> OptTrajSpec {
    let dt = 0.5;
    let mut a = SMatrix::<f64, 6, 6>::identity();
    let mut b = SMatrix::<f64, 6, 2>::zeros();
    for k in 0..3 {
        a[(k, k + 3)] = dt;
    }
    b[(0, 0)] = 0.5 * dt * dt;
    b[(1, 1)] = 0.5 * dt * dt;
    b[(3, 0)] = dt;
    b[(4, 1)] = dt;
    OptTrajSpec {
        dt,
        start,
        target,
        a: vec![a; h],
        d: vec![SVector::zeros(); h],
        legs: vec![LegTerm {
            leg: 0,
            b: vec![b; h],
            action_cost: 0.0,
        }],
        one_hot: false,
        switch_cost: 0.0,
        obstacles,
        room_min: [-5.0, -5.0],
        room_max: [5.0, 5.0],
        v_max: 0.5,
        omega_max: 1.0,
        u_max: 2.0,
        force_limit: ForceLimit::Round,
        cones: Vec::new(),
        weights: Weights::default(),
    }
}

#[test]
fn objective_equals_recomputed_costs_and_limits_hold() {
    let s = spec(6, [0.0; 6], [1.0, 0.5, 0.0, 0.0, 0.0, 0.0], vec![]);
    let ot = OptTraj::build(&s).unwrap();
    let r = solve(&ot.problem, Settings::default()).unwrap();
    assert_eq!(r.status, Status::Optimal);
    let sol = ot.solution(r.x.as_ref().unwrap());
    assert!((sol.total() - r.objective.unwrap()).abs() < 1e-6 * (1.0 + sol.total()));
    // moved toward the target, within the speed and force limits
    let end = sol.states[6];
    assert!(end[0] > 0.5 && end[1] > 0.2, "{end:?}");
    for w in sol.states.windows(2) {
        assert!((w[1][0] - w[0][0]).abs() <= 0.25 + 1e-6);
    }
    for f in &sol.forces {
        assert!(f[0].hypot(f[1]) <= 2.0 + 1e-6);
    }
}

#[test]
fn segments_stay_outside_an_obstacle_in_the_way() {
    let wall = Polygon::oriented_box([1.0, 0.0], [0.4, 1.0], 0.0);
    let hp = HalfPlanes::from_convex(&wall);
    let s = spec(
        12,
        [0.0; 6],
        [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        vec![ObstaclePart { id: 0, hp: hp.clone() }],
    );
    let ot = OptTraj::build(&s).unwrap();
    let r = solve(&ot.problem, Settings::default()).unwrap();
    assert_eq!(r.status, Status::Optimal);
    let sol = ot.solution(r.x.as_ref().unwrap());
    for w in sol.states.windows(2) {
        let (p, q) = ([w[0][0], w[0][1]], [w[1][0], w[1][1]]);
        assert!(hp.signed_distance(q) >= -1e-6, "{q:?} inside");
        assert!(
            !super::super::geometry::segment_hits_convex(p, q, &hp, 1e-5),
            "{p:?} -> {q:?} crosses"
        );
    }
    // without the obstacle the straight line is cheaper: the obstacle really constrained it
    let free = OptTraj::build(&spec(12, [0.0; 6], [2.0, 0.0, 0.0, 0.0, 0.0, 0.0], vec![])).unwrap();
    let rf = solve(&free.problem, Settings::default()).unwrap();
    assert!(rf.objective.unwrap() < r.objective.unwrap() - 1e-3);
}

#[test]
fn a_single_leg_solution_embeds_as_a_joint_point_of_equal_cost() {
    let wall = Polygon::oriented_box([1.0, 0.0], [0.4, 1.0], 0.0);
    let hp = HalfPlanes::from_convex(&wall);
    let mut joint = spec(
        8,
        [0.0; 6],
        [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        vec![ObstaclePart { id: 0, hp }],
    );
    let mut other = joint.legs[0].clone();
    other.leg = 1;
    other.action_cost = 0.3;
    joint.legs[0].action_cost = 0.1;
    joint.legs.push(other);
    joint.one_hot = true;
    joint.switch_cost = 0.2;
    let j = OptTraj::build(&joint).unwrap();
    for slot in 0..2 {
        let mut one = joint.clone();
        one.legs = vec![joint.legs[slot].clone()];
        one.one_hot = false;
        let o = OptTraj::build(&one).unwrap();
        let r = solve(&o.problem, Settings::default()).unwrap();
        let x = r.x.unwrap();
        let e = j.embed_single_leg(&o, &x, slot);
        assert!(j.problem.max_violation(&e) <= 1e-7, "slot {slot}");
        let (fo, fj) = (o.problem.objective(&x), j.problem.objective(&e));
        assert!((fo - fj).abs() <= 1e-9 * (1.0 + fo.abs()), "slot {slot}: {fo} vs {fj}");
    }
}

#[test]
fn the_named_problem_names_every_variable_by_its_role_and_changes_nothing_else() {
    let wall = Polygon::oriented_box([1.0, 0.0], [0.4, 1.0], 0.0);
    let mut joint = spec(
        4,
        [0.0; 6],
        [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        vec![ObstaclePart {
            id: 7,
            hp: HalfPlanes::from_convex(&wall),
        }],
    );
    let mut other = joint.legs[0].clone();
    other.leg = 3;
    joint.legs.push(other);
    joint.one_hot = true;
    let ot = OptTraj::build(&joint).unwrap();
    assert!(
        ot.problem.var_names().iter().all(String::is_empty),
        "built without names"
    );
    let named = ot.named_problem();
    let names = named.var_names();
    let unique: std::collections::HashSet<&String> = names.iter().collect();
    assert_eq!(unique.len(), names.len(), "{names:?}");
    for n in [
        "x[1]", "w[4]", "ux0[0]", "uy3[3]", "z3[0]", "s0[1]", "s3[3]", "v7_0[4]", "v7_3[4]",
    ] {
        assert!(names.iter().any(|m| m == n), "{n} missing from {names:?}");
    }
    assert!(names.iter().all(|n| !n.is_empty()));
    assert_eq!(named.row_name(ot.dyn_rows), "dyn0[0]");
    assert_eq!(named.row_name(ot.dyn_rows + 6 * 3 + 5), "dyn5[3]");
    // the same problem otherwise
    let mut again = named.clone();
    again.var_names = ot.problem.var_names.clone();
    for r in &mut again.rows {
        r.name.clear();
    }
    assert_eq!(again, ot.problem);
}

#[test]
fn active_rows_count_the_extra_rows_a_solution_leans_on_and_repeats_are_dropped() {
    // toward x = 1 from rest; a row x(t) <= cap at every step
    let s = spec(6, [0.0; 6], [1.0, 0.0, 0.0, 0.0, 0.0, 0.0], vec![]);
    let with_cap = |cap: f64, copies: usize| {
        let rows = (1..=6)
            .flat_map(|t| {
                std::iter::repeat_n(
                    StateRow {
                        t,
                        coef: [-1.0, 0.0, 0.0],
                        lower: -cap,
                        leg: None,
                    },
                    copies,
                )
            })
            .collect();
        let ot = OptTraj::build_with_rows(
            &s,
            &Corridor {
                rows,
                lines: Vec::new(),
            },
        )
        .unwrap();
        let r = solve(&ot.problem, Settings::default()).unwrap();
        assert_eq!(r.status, Status::Optimal);
        (ot.problem.rows().len(), ot.solution(r.x.as_ref().unwrap()))
    };
    // a cap the free optimum stays well inside: no row active, the same plan as without rows
    let free = {
        let ot = OptTraj::build(&s).unwrap();
        ot.solution(solve(&ot.problem, Settings::default()).unwrap().x.as_ref().unwrap())
    };
    let (_, loose) = with_cap(2.0, 1);
    assert_eq!(loose.active_rows, 0);
    assert!(
        (loose.total() - free.total()).abs() < 1e-7,
        "{} vs {}",
        loose.total(),
        free.total()
    );
    // a cap the plan presses against: active (the last steps sit on it), and dearer
    let (n1, tight) = with_cap(0.3, 1);
    assert!(tight.active_rows >= 1, "{tight:?}");
    assert!(tight.total() > free.total() + 1e-3);
    // each row given twice (a held base's two lines at one state): the same problem
    let (n2, twice) = with_cap(0.3, 2);
    assert_eq!(n1, n2);
    assert_eq!(twice.active_rows, tight.active_rows);
    assert!((twice.total() - tight.total()).abs() < 1e-9);
}

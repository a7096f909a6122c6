//! The branch-and-bound engine against brute force: every binary assignment of small random MIQPs is
//! solved as a convex problem by clarabel directly (an independent formulation: the binaries are
//! substituted as constants, not bounded by rows updated with `update_b` as in the engine), and the engine must agree on
//! feasibility and on the optimum within its gap.
//!
//! Tolerances: the engine stops at `rel_gap = 1e-6`, `abs_gap = 1e-6`; both sides solve convex problems
//! to clarabel tolerances of 1e-9, and incumbents may violate rows by the engine's feasibility
//! tolerance scaled, so objective comparisons allow `EPS_REL * (1 + |f|)` on top of the gap, with
//! `EPS_REL = 1e-7` (100 times the convex solver tolerance).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use pamkit::miqp::mps::{self, MpsModel};
use pamkit::miqp::{solve, ConeHead, MiqpProblem, ProblemBuilder, Settings, SettingsBuilder, Status};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const EPS_REL: f64 = 1e-7;

/// Appends one row of `A` (sparse coefficients) and its `b` entry.
type RowFn<'a> = dyn FnMut(&[(usize, f64)], f64, &mut Vec<f64>) + 'a;

/// The brute-force verdict.
#[derive(Debug)]
enum Truth {
    Infeasible,
    Optimal(f64),
}

/// Solves the convex problem with the binaries fixed to `fix`, formulated independently.
fn convex_solve(p: &MiqpProblem, fix: &[(usize, f64)]) -> (SolverStatus, f64) {
    // an inconclusive tight solve is repeated at clarabel's default tolerances, then with more
    // iterations and without equilibration
    let mut last = (SolverStatus::Unsolved, f64::NAN);
    for (tol, max_iter, equilibrate) in [(1e-9, 200, true), (1e-8, 200, true), (1e-8, 2000, false)] {
        last = convex_solve_tol(p, fix, tol, max_iter, equilibrate);
        if matches!(last.0, SolverStatus::Solved | SolverStatus::PrimalInfeasible) {
            break;
        }
    }
    last
}

fn convex_solve_tol(
    p: &MiqpProblem,
    fix: &[(usize, f64)],
    tol: f64,
    max_iter: u32,
    equilibrate_enable: bool,
) -> (SolverStatus, f64) {
    // Substitute the fixed binaries: the convex problem is over the continuous variables only.
    let n = p.num_vars();
    let mut value = vec![None; n];
    for &(j, v) in fix {
        value[j] = Some(v);
    }
    let mut col = vec![usize::MAX; n];
    let mut nc = 0;
    for j in 0..n {
        if value[j].is_none() {
            col[j] = nc;
            nc += 1;
        }
    }
    let mut constant = p.constant();
    let mut q = vec![0.0; nc];
    for j in 0..n {
        match value[j] {
            Some(v) => constant += p.linear()[j] * v,
            None => q[col[j]] += p.linear()[j],
        }
    }
    let (mut pi, mut pj, mut pv) = (vec![], vec![], vec![]);
    for &(i, j, v) in p.quadratic() {
        match (value[i], value[j]) {
            (None, None) => {
                pi.push(col[i]);
                pj.push(col[j]);
                pv.push(v);
            }
            (Some(a), None) => q[col[j]] += v * a,
            (None, Some(b)) => q[col[i]] += v * b,
            (Some(a), Some(b)) => constant += if i == j { 0.5 * v * a * a } else { v * a * b },
        }
    }
    // rows over the continuous variables, with the binaries' contribution moved to the right
    let split = |coeffs: &[(usize, f64)]| {
        let mut c = vec![];
        let mut shift = 0.0;
        for &(j, a) in coeffs {
            match value[j] {
                Some(v) => shift += a * v,
                None => c.push((col[j], a)),
            }
        }
        (c, shift)
    };
    let (mut ai, mut aj, mut av, mut b) = (vec![], vec![], vec![], vec![]);
    let mut row = |coeffs: &[(usize, f64)], rhs: f64, b: &mut Vec<f64>| {
        let r = b.len();
        for &(j, v) in coeffs {
            ai.push(r);
            aj.push(j);
            av.push(v);
        }
        b.push(rhs);
    };
    let mut eq = vec![];
    let mut ineq = vec![];
    for r in p.rows() {
        let (c, shift) = split(&r.coeffs);
        let (lo, hi) = (r.lower - shift, r.upper - shift);
        if c.is_empty() {
            // a row of constants only: decide it here
            if lo > 1e-9 * (1.0 + lo.abs()) || hi < -1e-9 * (1.0 + hi.abs()) {
                return (SolverStatus::PrimalInfeasible, f64::INFINITY);
            }
            continue;
        }
        if r.lower == r.upper {
            eq.push((c, hi));
        } else {
            ineq.push((c, lo, hi));
        }
    }
    for (c, rhs) in &eq {
        row(c, *rhs, &mut b);
    }
    let nz = b.len();
    for (c, lo, hi) in &ineq {
        if hi.is_finite() {
            row(c, *hi, &mut b);
        }
        if lo.is_finite() {
            let neg: Vec<(usize, f64)> = c.iter().map(|&(j, v)| (j, -v)).collect();
            row(&neg, -lo, &mut b);
        }
    }
    for j in 0..n {
        if value[j].is_some() {
            continue;
        }
        if p.upper()[j].is_finite() {
            row(&[(col[j], 1.0)], p.upper()[j], &mut b);
        }
        if p.lower()[j].is_finite() {
            row(&[(col[j], -1.0)], -p.lower()[j], &mut b);
        }
    }
    let nn = b.len() - nz;
    let mut cones = vec![];
    if nz > 0 {
        cones.push(SupportedConeT::ZeroConeT(nz));
    }
    if nn > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(nn));
    }
    for c in p.cones() {
        let entry = |j: usize, s: f64, b: &mut Vec<f64>, row: &mut RowFn| match value[j] {
            Some(v) => row(&[], s * v, b),
            None => row(&[(col[j], -s)], 0.0, b),
        };
        match c.head {
            ConeHead::Var { var, coef } => entry(var, coef, &mut b, &mut row),
            ConeHead::Constant(r) => row(&[], r, &mut b),
        }
        for &(j, v) in &c.tail {
            entry(j, v, &mut b, &mut row);
        }
        cones.push(SupportedConeT::SecondOrderConeT(1 + c.tail.len()));
    }
    let a = CscMatrix::new_from_triplets(b.len(), nc, ai, aj, av);
    let pm = CscMatrix::new_from_triplets(nc, nc, pi, pj, pv);
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: tol,
        tol_gap_rel: tol,
        tol_feas: tol,
        max_iter,
        equilibrate_enable,
        ..DefaultSettings::default()
    };
    let mut s = DefaultSolver::new(&pm, &q, &a, &b, &cones, settings).unwrap();
    s.solve();
    (s.solution.status, s.solution.obj_val + constant)
}

fn brute_force(p: &MiqpProblem) -> Truth {
    let bins = p.binaries();
    let mut best: Option<f64> = None;
    for mask in 0u32..(1 << bins.len()) {
        let fix: Vec<(usize, f64)> = bins
            .iter()
            .enumerate()
            .map(|(k, &j)| (j, f64::from((mask >> k) & 1)))
            .collect();
        if fix.iter().any(|&(j, v)| v < p.lower()[j] || v > p.upper()[j]) {
            continue;
        }
        let (st, f) = convex_solve(p, &fix);
        match st {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                best = Some(best.map_or(f, |b: f64| b.min(f)));
            }
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {}
            other => panic!("brute force solve failed with {other:?} for {fix:?} on {p:?}"),
        }
    }
    best.map_or(Truth::Infeasible, Truth::Optimal)
}

/// Checks the engine's result against the truth; returns whether the instance was infeasible.
fn check(p: &MiqpProblem, settings: Settings, what: &str) -> bool {
    let truth = brute_force(p);
    let r = solve(p, settings.clone()).unwrap();
    match truth {
        Truth::Infeasible => {
            assert_eq!(
                r.status,
                Status::Infeasible,
                "{what}: brute force says infeasible, engine {r:?}"
            );
            assert_eq!(r.bound, f64::INFINITY, "{what}");
            assert!(r.x.is_none(), "{what}");
            true
        }
        Truth::Optimal(f) => {
            assert_eq!(
                r.status,
                Status::Optimal,
                "{what}: brute force optimum {f}, engine {r:?}"
            );
            let got = r.objective.unwrap();
            let eps = EPS_REL * (1.0 + f.abs());
            let gap = settings.abs_gap.max(settings.rel_gap * f.abs());
            assert!(got <= f + gap + eps, "{what}: engine {got} worse than brute force {f}");
            assert!(got >= f - eps, "{what}: engine {got} better than brute force {f}");
            assert!(r.bound <= f + eps, "{what}: bound {} above optimum {f}", r.bound);
            let x = r.x.as_ref().unwrap();
            assert!(p.max_violation(x) <= settings.feasibility_tol, "{what}");
            for j in p.binaries() {
                assert!(x[j] == 0.0 || x[j] == 1.0, "{what}: binary {j} = {}", x[j]);
            }
            false
        }
    }
}

/// A random small MIQP.
fn random_problem(seed: u64) -> MiqpProblem {
    random_problem_with(seed, false)
}

/// A random small MIQP; with `covers`, cover rows (`sum b_k >= 1` or `= 1`) over random binaries are
/// added after everything else is drawn, and in about half of the problems with two continuous
/// variables a square obstacle the point `(x0, x1)` must leave through one of its faces (big-M rows on
/// binaries with a cover row over them, the MPC's shape) while the objective pulls it inside.
fn random_problem_with(seed: u64, covers: bool) -> MiqpProblem {
    let mut rng = StdRng::seed_from_u64(seed);
    let nb = if seed % 25 == 24 {
        rng.random_range(9..=12)
    } else {
        rng.random_range(1..=8)
    };
    let nc = rng.random_range(1..=6);
    let mut pb = ProblemBuilder::new(0);
    let cont: Vec<usize> = (0..nc)
        .map(|i| {
            let free = rng.random_bool(0.2);
            let (l, u) = if free {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                (rng.random_range(-5.0..0.0), rng.random_range(0.0..5.0))
            };
            pb.add_var(format!("x[{i},c]"), l, u)
        })
        .collect();
    let bins: Vec<usize> = (0..nb).map(|k| pb.add_binary(format!("b[{k}]"))).collect();
    let all: Vec<usize> = cont.iter().chain(&bins).copied().collect();
    let n = all.len();
    // a reference point: a random binary assignment and a continuous point inside the bounds
    let x0: Vec<f64> = (0..n)
        .map(|j| {
            if j < nc {
                rng.random_range(-2.0..2.0)
            } else {
                f64::from(rng.random_bool(0.5))
            }
        })
        .collect();
    // objective: G'G + 0.1 I on the continuous part (bounded below), sometimes on binaries too
    let quad_bins = rng.random_bool(0.3);
    let m = if quad_bins { n } else { nc };
    let k = rng.random_range(1..=m);
    let g: Vec<Vec<f64>> = (0..k)
        .map(|_| (0..m).map(|_| rng.random_range(-1.0..1.0)).collect())
        .collect();
    for i in 0..m {
        for j in i..m {
            let mut v: f64 = (0..k).map(|r| g[r][i] * g[r][j]).sum();
            if i == j {
                v += 0.1;
            }
            pb.quadratic(all[i], all[j], v);
        }
    }
    for &j in &all {
        pb.linear(j, rng.random_range(-3.0..3.0));
    }
    pb.constant(rng.random_range(-1.0..1.0));
    // linking rows x_i <= U b_k / x_i >= -U b_k (big-M with U = 6 > the bounds)
    for &bk in &bins {
        if rng.random_bool(0.6) {
            let i = cont[rng.random_range(0..nc)];
            if rng.random_bool(0.5) {
                pb.le(&[(i, 1.0), (bk, -6.0)], 0.0);
            } else {
                pb.ge(&[(i, 1.0), (bk, 6.0)], 0.0);
            }
        }
    }
    // random rows through (or past) the reference point
    let rows = rng.random_range(1..=5);
    for _ in 0..rows {
        let mut coeffs: Vec<(usize, f64)> = Vec::new();
        for &j in &all {
            if rng.random_bool(0.5) {
                coeffs.push((j, rng.random_range(-2.0..2.0)));
            }
        }
        let act: f64 = coeffs.iter().map(|&(j, a)| a * x0[j]).sum();
        match rng.random_range(0..4) {
            0 => {
                pb.eq(&coeffs, act);
            }
            1 => {
                pb.le(&coeffs, act + rng.random_range(0.0..1.0));
            }
            2 => {
                pb.ge(&coeffs, act - rng.random_range(0.0..1.0));
            }
            _ => {
                pb.row(
                    &coeffs,
                    act - rng.random_range(0.0..1.0),
                    act + rng.random_range(0.0..1.0),
                );
            }
        }
    }
    // cardinality rows on the binaries
    if nb >= 2 && rng.random_bool(0.5) {
        let coeffs: Vec<(usize, f64)> = bins.iter().map(|&b| (b, 1.0)).collect();
        let c = rng.random_range(1..nb) as f64;
        pb.le(&coeffs, c);
    }
    // cones in about a third of the problems
    if rng.random_bool(0.35) && nc >= 2 {
        let tail = [
            (cont[0], rng.random_range(0.5..2.0)),
            (cont[1], rng.random_range(0.5..2.0)),
        ];
        if nc >= 3 && rng.random_bool(0.5) {
            let t = cont[2];
            pb.bounds(t, 0.0, 5.0);
            pb.soc(ConeHead::Var { var: t, coef: 1.0 }, &tail);
        } else {
            pb.soc(ConeHead::Constant(rng.random_range(0.5..3.0)), &tail);
        }
    }
    // integer-infeasible or plainly infeasible rows in some
    match seed % 10 {
        3 if nb >= 2 => {
            pb.eq(&[(bins[0], 1.0), (bins[1], 1.0)], 1.5);
        }
        7 => {
            let coeffs: Vec<(usize, f64)> = bins.iter().map(|&b| (b, 1.0)).collect();
            pb.ge(&coeffs, nb as f64 + 0.5);
        }
        _ => {}
    }
    if covers && nb >= 2 {
        for _ in 0..rng.random_range(1..=2) {
            let mut members: Vec<(usize, f64)> = bins
                .iter()
                .filter(|_| rng.random_bool(0.6))
                .map(|&b| (b, 1.0))
                .collect();
            if members.len() < 2 {
                members = vec![(bins[0], 1.0), (bins[1], 1.0)];
            }
            if rng.random_bool(0.3) {
                pb.eq(&members, 1.0);
            } else {
                pb.ge(&members, 1.0);
            }
        }
        if nc >= 2 && nb >= 3 && rng.random_bool(0.5) {
            // |x0|, |x1| >= 0.5 on one face: x0 >= 0.5 - M (1 - v0), -x0 >= 0.5 - M (1 - v1), ...
            let faces = nb.min(4);
            let m = 12.0;
            for (f, &v) in bins.iter().take(faces).enumerate() {
                let (i, sign) = (cont[f / 2 % 2], if f % 2 == 0 { 1.0 } else { -1.0 });
                pb.ge(&[(i, sign), (v, -m)], 0.5 - m);
            }
            let sum: Vec<(usize, f64)> = bins.iter().take(faces).map(|&b| (b, 1.0)).collect();
            pb.ge(&sum, 1.0);
            pb.quadratic(cont[0], cont[0], 4.0).quadratic(cont[1], cont[1], 4.0);
        }
    }
    pb.build().unwrap()
}

#[test]
fn random_small_miqps_match_brute_force() {
    let (mut infeasible, mut with_cones, mut max_bins) = (0, 0, 0);
    for seed in 0..500u64 {
        let p = random_problem(seed);
        with_cones += usize::from(!p.cones().is_empty());
        max_bins = max_bins.max(p.binaries().len());
        if check(&p, Settings::default(), &format!("seed {seed}")) {
            infeasible += 1;
        }
    }
    // the set is meaningful: both verdicts, cones and the largest size occur
    assert!(infeasible >= 50, "only {infeasible} infeasible instances");
    assert!(infeasible <= 300, "{infeasible} infeasible instances");
    assert!(with_cones >= 50, "only {with_cones} instances with cones");
    assert_eq!(max_bins, 12);
}

#[test]
fn other_search_rules_agree_too() {
    use pamkit::miqp::{Branching, NodeSelection};
    for seed in 1000..1060u64 {
        let p = random_problem(seed);
        let s = SettingsBuilder::new()
            .node_selection(if seed % 2 == 0 {
                NodeSelection::BestBound
            } else {
                NodeSelection::DepthFirst
            })
            .branching(if seed % 3 == 1 {
                Branching::MostFractional
            } else {
                Branching::FirstFractional
            })
            .tighten_big_m(seed % 3 != 0)
            .propagate_bounds(seed % 5 != 0)
            .rounding_frequency(seed % 4)
            .build()
            .unwrap();
        check(&p, s, &format!("seed {seed} (other rules)"));
    }
}

#[test]
fn relaxations_without_equilibration_match_brute_force() {
    // the planner's first attempts skip clarabel's equilibration: every verdict must still be the truth
    let (mut infeasible, mut optimal) = (0, 0);
    for seed in 2000..2120u64 {
        let p = random_problem(seed);
        let s = SettingsBuilder::new().equilibrate(false).build().unwrap();
        if check(&p, s, &format!("seed {seed} (not equilibrated)")) {
            infeasible += 1;
        } else {
            optimal += 1;
        }
    }
    assert!(
        infeasible >= 10 && optimal >= 10,
        "{infeasible} infeasible, {optimal} optimal"
    );
}

#[test]
fn cover_branching_on_and_off_match_brute_force() {
    use pamkit::miqp::NodeSelection;
    let (mut differ, mut feasible) = (0, 0);
    for seed in 2000..2160u64 {
        let p = random_problem_with(seed, true);
        let mut nodes = [0; 2];
        for (i, cover) in [false, true].into_iter().enumerate() {
            let s = SettingsBuilder::new()
                .cover_branching(cover)
                .node_selection(match seed % 3 {
                    0 => NodeSelection::DepthFirstThenBestBound,
                    1 => NodeSelection::BestBound,
                    _ => NodeSelection::DepthFirst,
                })
                .strong_branching(if seed % 2 == 0 { 8 } else { 0 })
                .build()
                .unwrap();
            feasible += usize::from(!check(&p, s.clone(), &format!("seed {seed} (cover {cover})")));
            nodes[i] = solve(&p, s).unwrap().nodes;
        }
        differ += usize::from(nodes[0] != nodes[1]);
    }
    // the set exercises multiway branching: it changes the search on some instances
    assert!(feasible >= 100, "only {feasible} feasible runs");
    assert!(
        differ >= 10,
        "cover branching changed the search on only {differ} instances"
    );
}

#[test]
fn node_limit_returns_incumbent_and_valid_bound() {
    let mut limited = 0;
    for seed in (0..400u64).filter(|s| s % 25 == 24) {
        let p = random_problem(seed);
        let Truth::Optimal(f) = brute_force(&p) else {
            continue;
        };
        let s = SettingsBuilder::new().node_limit(3).build().unwrap();
        let r = solve(&p, s).unwrap();
        let eps = EPS_REL * (1.0 + f.abs());
        assert!(r.nodes <= 3);
        assert!(r.bound <= f + eps, "seed {seed}: bound {} > optimum {f}", r.bound);
        match r.status {
            Status::LimitWithIncumbent { .. } => {
                limited += 1;
                let obj = r.objective.unwrap();
                assert!(obj >= f - eps, "seed {seed}: incumbent {obj} below optimum {f}");
                assert!(r.bound <= obj + eps);
                assert!(p.max_violation(r.x.as_ref().unwrap()) <= 1e-6);
            }
            Status::LimitNoIncumbent { .. } => {
                limited += 1;
                assert!(r.objective.is_none());
            }
            Status::Optimal => assert!((r.objective.unwrap() - f).abs() <= 1e-6 * (1.0 + f.abs())),
            st => panic!("seed {seed}: unexpected {st:?}"),
        }
    }
    assert!(limited >= 5, "only {limited} runs hit the node limit");
}

#[test]
fn mps_round_trips_give_the_same_result() {
    for seed in 0..80u64 {
        let p = random_problem(seed);
        let text = mps::write_str(&MpsModel::new(format!("rt{seed}"), p.clone())).unwrap();
        assert!(text.contains("x[0,c]"));
        let back = mps::read_str(&text).unwrap();
        assert_eq!(back.problem.var_names(), p.var_names());
        let r1 = solve(&p, Settings::default()).unwrap();
        let r2 = solve(&back.problem, Settings::default()).unwrap();
        assert_eq!(r1.status, r2.status, "seed {seed}");
        if let (Some(a), Some(b)) = (r1.objective, r2.objective) {
            assert!((a - b).abs() <= 1e-6 * (1.0 + a.abs()), "seed {seed}: {a} vs {b}");
        }
        // writing the read problem again gives the same text
        assert_eq!(
            mps::write_str(&MpsModel::new(format!("rt{seed}"), back.problem)).unwrap(),
            text
        );
    }
}

#[test]
fn degenerate_inputs_are_handled() {
    // duplicate rows, an all-zero row that holds, a free variable, a fixed binary
    let mut pb = ProblemBuilder::new(0);
    let x = pb.add_var("x", f64::NEG_INFINITY, f64::INFINITY);
    let y = pb.add_var("y", -1.0, 4.0);
    let b = pb.add_binary("b");
    let c = pb.add_binary("c");
    pb.bounds(c, 1.0, 1.0);
    pb.quadratic(x, x, 2.0)
        .quadratic(y, y, 1.0)
        .linear(x, -3.0)
        .linear(b, 0.5)
        .linear(c, -0.25);
    for _ in 0..3 {
        pb.le(&[(x, 1.0), (b, -2.0)], 0.5);
        pb.eq(&[(x, 1.0), (y, -1.0)], 0.25);
    }
    pb.le(&[(x, 0.0), (y, 0.0)], 1.0);
    pb.ge(&[], -2.0);
    let p = pb.build().unwrap();
    assert!(!check(&p, Settings::default(), "duplicates and zero rows"));

    // an all-zero row that cannot hold: infeasible, proven
    let mut pb2 = ProblemBuilder::new(0);
    let b2 = pb2.add_binary("b");
    pb2.linear(b2, 1.0);
    pb2.ge(&[(b2, 0.0)], 1.0);
    let r = solve(&pb2.build().unwrap(), Settings::default()).unwrap();
    assert_eq!(r.status, Status::Infeasible);

    // equality-only problem over binaries and a free variable
    let mut pb3 = ProblemBuilder::new(0);
    let z = pb3.add_var("z", f64::NEG_INFINITY, f64::INFINITY);
    let bs: Vec<usize> = (0..4).map(|k| pb3.add_binary(format!("b[{k}]"))).collect();
    pb3.quadratic(z, z, 1.0);
    for (k, &bk) in bs.iter().enumerate() {
        pb3.linear(bk, (k as f64) - 1.5);
    }
    pb3.eq(&[(bs[0], 1.0), (bs[1], 1.0), (bs[2], 1.0), (bs[3], 1.0)], 2.0);
    pb3.eq(&[(z, 1.0), (bs[3], -1.0)], 0.5);
    let p3 = pb3.build().unwrap();
    assert!(!check(&p3, Settings::default(), "equality only"));

    // all binaries fixed, no free choice left
    let mut pb4 = ProblemBuilder::new(0);
    let u = pb4.add_var("u", 0.0, 3.0);
    let f0 = pb4.add_binary("f0");
    let f1 = pb4.add_binary("f1");
    pb4.bounds(f0, 0.0, 0.0).bounds(f1, 1.0, 1.0);
    pb4.quadratic(u, u, 2.0).linear(u, -4.0);
    pb4.le(&[(u, 1.0), (f0, -3.0), (f1, -1.0)], 0.0);
    let p4 = pb4.build().unwrap();
    assert!(!check(&p4, Settings::default(), "fixed binaries"));
    let r = solve(&p4, Settings::default()).unwrap();
    assert_eq!(r.nodes, 1);

    // no binaries at all: a plain convex problem
    let mut pb5 = ProblemBuilder::new(2);
    pb5.quadratic(0, 0, 1.0).quadratic(1, 1, 1.0).linear(0, 1.0);
    pb5.soc(ConeHead::Constant(0.25), &[(0, 1.0), (1, 1.0)]);
    let p5 = pb5.build().unwrap();
    assert!(!check(&p5, Settings::default(), "no binaries"));
}

#[test]
fn infeasible_instances_are_proven_infeasible() {
    // two-colouring an odd cycle: b_i + b_{i+1} = 1 around a 5-cycle; the relaxation (all 1/2) is
    // feasible, every binary assignment is not
    let mut pb = ProblemBuilder::new(0);
    let b: Vec<usize> = (0..5).map(|i| pb.add_binary(format!("b[{i}]"))).collect();
    let y = pb.add_var("y", -1.0, 1.0);
    pb.quadratic(y, y, 1.0).linear(b[0], 1.0);
    for i in 0..5 {
        pb.eq(&[(b[i], 1.0), (b[(i + 1) % 5], 1.0)], 1.0);
    }
    let p = pb.build().unwrap();
    assert!(check(&p, Settings::default(), "odd cycle"));
    let r = solve(&p, Settings::default()).unwrap();
    assert!(r.nodes > 1, "the relaxation is feasible, so branching is needed");
    assert_eq!(r.status.name(), "infeasible");

    // pigeonhole: 4 pigeons, 3 holes (the relaxation is already infeasible)
    let mut pb = ProblemBuilder::new(0);
    let v: Vec<Vec<usize>> = (0..4)
        .map(|i| (0..3).map(|h| pb.add_binary(format!("p[{i},{h}]"))).collect())
        .collect();
    for vi in &v {
        let row: Vec<(usize, f64)> = vi.iter().map(|&j| (j, 1.0)).collect();
        pb.eq(&row, 1.0);
    }
    for h in 0..3 {
        let row: Vec<(usize, f64)> = v.iter().map(|vi| (vi[h], 1.0)).collect();
        pb.le(&row, 1.0);
    }
    let p = pb.build().unwrap();
    assert!(check(&p, Settings::default(), "pigeonhole"));
}

#[test]
fn time_limit_keeps_a_valid_bound_on_an_mpc_instance() {
    use pamkit::miqp::Limit;
    // horizon-7 instance, seed 14: about 700 nodes and 1.5 s to optimality; Gurobi (IntFeasTol and
    // FeasibilityTol 1e-9) and the engine both find 1.6916408538 (BENCHMARKS.md)
    let optimum = 1.691_640_853_8;
    let p = pamkit::miqp::generate::mpc_instance(7, 14);
    let s = SettingsBuilder::new()
        .time_limit(std::time::Duration::from_millis(50))
        .build()
        .unwrap();
    let r = solve(&p, s).unwrap();
    // the limit is honoured when the search stops with a time-limit status long before the ~700
    // nodes optimality needs (no wall-clock threshold: a loaded machine must not fail this test)
    match r.status {
        Status::LimitWithIncumbent { limit: Limit::Time } => {
            let f = r.objective.unwrap();
            assert!(f >= optimum - 1e-6, "incumbent {f} below the optimum");
            assert!(p.max_violation(r.x.as_ref().unwrap()) <= 1e-6);
        }
        Status::LimitNoIncumbent { limit: Limit::Time } => assert!(r.x.is_none()),
        st => panic!("expected a time limit, got {st:?} after {} nodes", r.nodes),
    }
    assert!(r.bound <= optimum + 1e-6, "bound {} above the optimum", r.bound);
}

#[test]
fn mpc_instances_match_gurobi_reference_optima() {
    // (horizon, seed, Gurobi's objective at IntFeasTol/FeasibilityTol 1e-9; BENCHMARKS.md)
    // with clarabel's equilibration (the engine's default) and without it (the planner's)
    for (h, seed, reference) in [(10, 1009, 0.317_194_725), (7, 2, 1.469_497_22), (7, 23, 24.504_789_9)] {
        let p = pamkit::miqp::generate::mpc_instance(h, seed);
        for eq in [true, false] {
            let r = solve(&p, SettingsBuilder::new().equilibrate(eq).build().unwrap()).unwrap();
            assert_eq!(r.status, Status::Optimal, "h{h} s{seed} equilibrate {eq}");
            let f = r.objective.unwrap();
            // the references are printed to 9 significant digits
            assert!(
                (f - reference).abs() <= 1e-6 * reference.abs().max(1.0),
                "h{h} s{seed} equilibrate {eq}: {f} vs {reference}"
            );
        }
    }
}

#[test]
fn refinement_and_warm_starts_do_not_change_mpc_optima() {
    use pamkit::miqp::{MiqpSolver, WarmStart};
    // the default first attempt skips clarabel's iterative refinement, and a binary warm start lets
    // the root relaxation end the search before it is solved: neither may change the optimum
    for seed in 0..6u64 {
        let p = pamkit::miqp::generate::mpc_instance(5, 300 + seed);
        let refined = solve(&p, SettingsBuilder::new().iterative_refinement(true).build().unwrap()).unwrap();
        let plain = solve(&p, Settings::default()).unwrap();
        assert_eq!(refined.status, plain.status, "seed {seed}");
        let bins = p.binaries();
        let n = bins.len();
        let mut warm_optimal = None;
        if let (Some(fr), Some(fp)) = (refined.objective, plain.objective) {
            assert!((fr - fp).abs() <= 1e-6 * fr.abs().max(1.0), "seed {seed}: {fr} vs {fp}");
            let x = plain.x.as_ref().unwrap();
            warm_optimal = Some(bins.iter().map(|&j| x[j]).collect::<Vec<f64>>());
        }
        for ws in [Some(vec![0.0; n]), Some(vec![1.0; n]), warm_optimal] {
            let Some(ws) = ws else { continue };
            let r = MiqpSolver::new(&p, Settings::default())
                .unwrap()
                .with_warm_start(WarmStart::Binaries(ws))
                .solve()
                .unwrap();
            assert_eq!(r.status, plain.status, "seed {seed} with a warm start");
            if let (Some(f), Some(fp)) = (r.objective, plain.objective) {
                assert!((f - fp).abs() <= 1e-6 * fp.abs().max(1.0), "seed {seed}: {f} vs {fp}");
            }
        }
    }
}

#[test]
fn early_termination_keeps_mpc_optima_with_fewer_iterations() {
    // nodes closed by a certified bound before their relaxation converges: the same verdicts and
    // optima, and the stops save interior-point iterations
    let (mut it_on, mut it_off, mut stops) = (0, 0, 0);
    for (h, seed) in [
        (10, 1009),
        (7, 2),
        (7, 23),
        (5, 300),
        (5, 301),
        (5, 302),
        (7, 5),
        (10, 6),
    ] {
        let p = pamkit::miqp::generate::mpc_instance(h, seed);
        let on = solve(&p, Settings::default()).unwrap();
        let off = solve(&p, SettingsBuilder::new().early_termination(false).build().unwrap()).unwrap();
        assert_eq!(on.status, off.status, "h{h} s{seed}");
        assert_eq!(off.early_stops, 0);
        if let (Some(a), Some(b)) = (on.objective, off.objective) {
            assert!((a - b).abs() <= 1e-6 * b.abs().max(1.0), "h{h} s{seed}: {a} vs {b}");
        }
        assert!(on.bound <= off.objective.unwrap_or(f64::INFINITY) + 1e-6);
        it_on += on.iterations;
        it_off += off.iterations;
        stops += on.early_stops;
        // a caller's cutoff below the optimum: nothing cheaper exists, with or without early stops
        // (with them, the root and the nodes stop once certified above the cutoff)
        if let Some(f) = off.objective.filter(|f| *f > 1e-3) {
            for early in [true, false] {
                let s = SettingsBuilder::new()
                    .early_termination(early)
                    .cutoff(0.5 * f)
                    .build()
                    .unwrap();
                let r = solve(&p, s).unwrap();
                assert_eq!(r.status, Status::Infeasible, "h{h} s{seed} early {early}");
                assert!(r.x.is_none());
                stops += r.early_stops;
            }
        }
    }
    println!("early stops {stops}, iterations {it_on} against {it_off} without");
    assert!(stops > 0, "no node stopped early");
    assert!(it_on < it_off, "{it_on} iterations with early stops, {it_off} without");
}

//! A second search thread (`Settings::threads` 2) solves node relaxations ahead; the search must visit
//! the same nodes and return the same result, bit for bit, as with one thread.

use pamkit::miqp::generate::mpc_instance;
use pamkit::miqp::{solve, MiqpResult, Settings, SettingsBuilder};

/// Everything of a result but the wall-clock time and the second thread's counters, exactly.
fn same(a: &MiqpResult, b: &MiqpResult, what: &str) {
    let bits = |x: &Option<Vec<f64>>| x.as_ref().map(|v| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>());
    assert_eq!(a.status, b.status, "{what}");
    assert_eq!(a.objective.map(f64::to_bits), b.objective.map(f64::to_bits), "{what}");
    assert_eq!(bits(&a.x), bits(&b.x), "{what}");
    assert_eq!(a.bound.to_bits(), b.bound.to_bits(), "{what}");
    assert_eq!(a.nodes, b.nodes, "{what}");
    assert_eq!(a.relaxations, b.relaxations, "{what}");
    assert_eq!(a.iterations, b.iterations, "{what}");
    assert_eq!(a.early_stops, b.early_stops, "{what}");
    assert_eq!(a.propagated, b.propagated, "{what}");
    assert_eq!(a.reused, b.reused, "{what}");
    assert_eq!(a.warm_start, b.warm_start, "{what}");
}

/// The engine's defaults, the planner's choices (no strong branching, cover branching, no rounding
/// heuristic, tolerance 1e-8) and a node limit.
fn variants() -> Vec<(&'static str, SettingsBuilder)> {
    let planner = || {
        SettingsBuilder::new()
            .strong_branching(0)
            .cover_branching(true)
            .rounding_frequency(0)
            .relaxation_tol(1e-8)
    };
    vec![
        ("defaults", SettingsBuilder::new()),
        ("planner", planner()),
        ("planner, 12 nodes", planner().node_limit(12)),
    ]
}

#[test]
fn two_threads_visit_the_same_nodes_and_return_the_same_result() {
    let (mut taken, mut nodes) = (0, 0);
    for seed in 0..6u64 {
        let p = mpc_instance(5, 300 + seed);
        for (name, b) in variants() {
            let one = solve(&p, b.clone().threads(1).build().unwrap()).unwrap();
            let two = solve(&p, b.threads(2).build().unwrap()).unwrap();
            same(&one, &two, &format!("seed {seed}, {name}"));
            assert_eq!(
                (one.ahead_taken, one.ahead_wasted),
                (0, 0),
                "one thread solves nothing ahead"
            );
            assert!(two.ahead_taken <= two.nodes);
            taken += two.ahead_taken;
            nodes += two.nodes;
        }
    }
    // the second thread did take part: a fair share of the nodes were solved ahead
    assert!(taken * 5 >= nodes, "{taken} of {nodes} nodes solved ahead");
}

#[test]
fn a_cutoff_and_an_infeasible_search_are_the_same_with_two_threads() {
    for seed in 0..4u64 {
        let p = mpc_instance(5, 310 + seed);
        let opt = solve(&p, Settings::default()).unwrap();
        let Some(f) = opt.objective else { continue };
        // just above the optimum (found again), and below it (nothing better: infeasible)
        for cut in [f + 1e-3 * f.abs().max(1.0), f - 1e-2 * f.abs().max(1.0)] {
            let s = |t| SettingsBuilder::new().cutoff(cut).threads(t).build().unwrap();
            let (one, two) = (solve(&p, s(1)).unwrap(), solve(&p, s(2)).unwrap());
            same(&one, &two, &format!("seed {seed}, cutoff {cut}"));
        }
    }
}

#[test]
fn warm_started_searches_are_the_same_with_two_threads() {
    use pamkit::miqp::{MiqpSolver, WarmStart};
    // the planner's case: the previous plan's binaries as a warm start, whose convex solve a node may
    // reuse (a node fixed, or completed by dual fixing, to that assignment)
    let mut reused = 0;
    for seed in 0..6u64 {
        let p = mpc_instance(3 + (seed % 3) as usize, 320 + seed);
        let opt = solve(&p, Settings::default()).unwrap();
        let Some(x) = opt.x else { continue };
        let bins = p.binaries();
        // the optimum's assignment, and one with the first binary flipped
        let best: Vec<f64> = bins.iter().map(|&j| x[j]).collect();
        let mut other = best.clone();
        other[0] = 1.0 - other[0];
        for (name, b) in variants() {
            let run = |t: usize| {
                MiqpSolver::new(&p, b.clone().threads(t).build().unwrap())
                    .unwrap()
                    .with_warm_start(WarmStart::Binaries(other.clone()))
                    .with_warm_start(WarmStart::Binaries(best.clone()))
                    .solve()
                    .unwrap()
            };
            let (one, two) = (run(1), run(2));
            same(&one, &two, &format!("seed {seed}, {name}, warm started"));
            reused += one.reused;
        }
    }
    // the set exercises the reuse: some node took a warm start's outcome
    assert!(reused > 0, "no node reused a warm start's convex solve");
}

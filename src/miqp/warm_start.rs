//! Caller-supplied warm starts: their validation, and trying them for the first incumbent before the
//! search.
//!
//! Full points come first (a feasibility check each), then binary assignments (a convex solve each) in
//! the order given, until one is accepted. Before the first assignment is solved, the root relaxation
//! is: an infeasible root, an integral one, or one whose repaired rounding is feasible and within the
//! gaps of its bound ends the search in that one solve (the MPC's usual case), and the assignments are
//! then not needed; otherwise the root's outcome is kept for the root node, so it is not solved twice.

use std::time::Instant;

use super::candidate::{fixed_binaries, fixed_point, Candidates};
use super::error::{MiqpError, Result};
use super::heuristic::Repair;
#[cfg(doc)]
use super::problem::MiqpProblem;
use super::relax::{RelaxOutcome, Relaxation};
use super::speculate::Speculator;
use super::status::WarmStartOutcome;

/// A caller-supplied starting incumbent.
#[derive(Clone, Debug, PartialEq)]
pub enum WarmStart {
    /// A full point (`num_vars` entries); accepted if its binaries are integral and it is feasible.
    Point(Vec<f64>),
    /// Values for the binaries in the order of [`MiqpProblem::binaries`]; the convex problem with the
    /// binaries fixed to them (rounded) is solved and its solution is accepted if feasible.
    Binaries(Vec<f64>),
}

/// Checks that every warm start has `num_vars` (a point) or `num_binaries` (an assignment) finite
/// entries.
pub(crate) fn validate(warm: &[WarmStart], num_vars: usize, num_binaries: usize) -> Result<()> {
    for ws in warm {
        let (len, want, vals) = match ws {
            WarmStart::Point(x) => (x.len(), num_vars, x),
            WarmStart::Binaries(v) => (v.len(), num_binaries, v),
        };
        if len != want {
            return Err(MiqpError::InvalidWarmStart {
                reason: format!("{len} values given, {want} expected"),
            });
        }
        if let Some(i) = vals.iter().position(|v| !v.is_finite()) {
            return Err(MiqpError::InvalidWarmStart {
                reason: format!("entry {i} is {}", vals[i]),
            });
        }
    }
    Ok(())
}

/// The outcome reported when the search ends before the warm starts are tried.
pub(crate) fn not_examined(warm: &[WarmStart]) -> WarmStartOutcome {
    if warm.is_empty() {
        WarmStartOutcome::None
    } else {
        WarmStartOutcome::Rejected("not examined".into())
    }
}

/// Tries the warm starts (validated) against the root's binary bounds `root_lo`/`root_hi`; an accepted
/// one becomes `cand.best`. Returns the root relaxation's outcome if it was solved (for the root node)
/// and what became of the warm starts. `ahead`, with two threads, solves the first binary warm
/// start's problem beside the root relaxation ([`super::speculate`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn try_warm_starts(
    warm: &[WarmStart],
    cand: &mut Candidates,
    relax: &mut Relaxation,
    repair: &Repair,
    root_lo: &[f64],
    root_hi: &[f64],
    start: Instant,
    mut ahead: Option<&mut Speculator>,
) -> (Option<RelaxOutcome>, WarmStartOutcome) {
    if warm.is_empty() {
        return (None, WarmStartOutcome::None);
    }
    let (prob, s, bins) = (cand.prob, cand.s, cand.bins);
    let itol = s.integrality_tol;
    let mut rejected = Vec::new();
    // full points first (a feasibility check each), then binary assignments (a convex solve
    // each) in the order given, until one is accepted
    let mut order: Vec<&WarmStart> = warm.iter().filter(|w| matches!(w, WarmStart::Point(_))).collect();
    order.extend(warm.iter().filter(|w| matches!(w, WarmStart::Binaries(_))));
    // The root relaxation, solved before the first binary assignment when no point was accepted and
    // time remains: an infeasible root, one certified above the caller's cutoff (stopped early, see
    // `Settings::early_termination`), an integral one, or one whose repaired rounding is feasible and
    // within the gaps of its bound ends the search in one convex solve, so the assignments' solves are
    // skipped; otherwise its outcome is kept for the root node.
    let mut root_outcome: Option<RelaxOutcome> = None;
    let mut root_closes = false;
    for ws in order {
        if cand.best.is_some() && matches!(ws, WarmStart::Binaries(_)) {
            break;
        }
        if matches!(ws, WarmStart::Binaries(_))
            && root_outcome.is_none()
            && s.time_limit.is_none_or(|t| start.elapsed() < t)
        {
            // the helper thread solves this assignment's convex problem meanwhile, needed unless the
            // root ends the search
            if let (Some(a), WarmStart::Binaries(v)) = (ahead.as_deref_mut(), ws) {
                a.fixed_ahead(&fixed_binaries(v));
            }
            let out = relax.solve_below(root_lo, root_hi, cand.early_stop_at());
            root_closes = match &out {
                RelaxOutcome::Infeasible | RelaxOutcome::AboveCutoff { .. } => true,
                RelaxOutcome::Solved { x, .. } if bins.iter().all(|&j| (x[j] - x[j].round()).abs() <= itol) => true,
                RelaxOutcome::Solved { x, bound } => {
                    // a fractional root whose repaired rounding (continuous part kept, no convex
                    // solve) is feasible and within the gaps of the root bound also ends the search
                    let r = cand.repair_rounding(repair, x, root_lo, root_hi);
                    let f = prob.objective(&r.x);
                    r.still_bad.is_empty()
                        && prob.max_violation(&r.x) <= s.feasibility_tol
                        && *bound >= cand.gap_cutoff(f)
                        && cand.consider(&r.x).is_some()
                }
                _ => false,
            };
            root_outcome = Some(out);
        }
        if root_closes && matches!(ws, WarmStart::Binaries(_)) {
            rejected.push("not needed: the root relaxation ended the search");
            continue;
        }
        let outcome = match ws {
            WarmStart::Point(x) => match cand.consider(x) {
                Some(f) => Ok(f),
                None => Err("binaries not integral or constraints violated"),
            },
            WarmStart::Binaries(v) => {
                let rounded: Vec<f64> = v.iter().map(|b| b.round()).collect();
                let in_domain = rounded
                    .iter()
                    .enumerate()
                    .all(|(k, &b)| b >= root_lo[k] && b <= root_hi[k]);
                if !in_domain {
                    Err("assignment outside the binaries' bounds")
                } else if cand.known(&rounded, &rounded).is_some() {
                    // solved for an earlier warm start (nothing else is recorded before the search):
                    // the planner's guesses often agree (the held leg's own solution and the last plan)
                    Err("the same assignment as an earlier warm start")
                } else {
                    let fix = fixed_binaries(v);
                    let solved = match ahead.as_deref_mut().and_then(|a| a.take_fixed(&fix)) {
                        Some(outcome) => {
                            cand.remember(fix, &outcome);
                            fixed_point(outcome)
                        }
                        None => cand.fixed_solve(v, relax),
                    };
                    match solved {
                        Some(x) => cand
                            .consider(&x)
                            .ok_or("the fixed convex solution violates the constraints"),
                        None => Err("the convex problem with these binaries has no solution"),
                    }
                }
            }
        };
        if let Err(why) = outcome {
            rejected.push(why);
        }
    }
    let outcome = match (&cand.best, rejected.len() < warm.len()) {
        (Some(i), true) => WarmStartOutcome::Accepted(i.f),
        _ => WarmStartOutcome::Rejected(rejected.join("; ")),
    };
    (root_outcome, outcome)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::miqp::bnb::tests::separable;
    use crate::miqp::problem::ProblemBuilder;
    use crate::miqp::settings::{Settings, SettingsBuilder};
    use crate::miqp::status::Status;
    use crate::miqp::MiqpSolver;

    #[test]
    fn warm_starts_are_checked() {
        let (p, best) = separable();
        let n = p.num_vars();
        // all binaries off, x = 0: feasible
        let r = MiqpSolver::new(&p, Settings::default())
            .unwrap()
            .with_warm_start(WarmStart::Point(vec![0.0; n]))
            .solve()
            .unwrap();
        assert!(matches!(r.warm_start, WarmStartOutcome::Accepted(_)));
        assert!((r.objective.unwrap() - best).abs() < 1e-6);
        // x = 1 with binaries off violates x <= 4 b
        let r = MiqpSolver::new(&p, Settings::default())
            .unwrap()
            .with_warm_start(WarmStart::Point(
                vec![1.0; n]
                    .iter()
                    .enumerate()
                    .map(|(j, &v)| if j % 2 == 1 { 0.0 } else { v })
                    .collect(),
            ))
            .solve()
            .unwrap();
        assert!(matches!(r.warm_start, WarmStartOutcome::Rejected(_)));
        assert!((r.objective.unwrap() - best).abs() < 1e-6);
        let r = MiqpSolver::new(&p, Settings::default())
            .unwrap()
            .with_warm_start(WarmStart::Binaries(vec![1.0; 6]))
            .solve()
            .unwrap();
        assert!(matches!(r.warm_start, WarmStartOutcome::Accepted(_)));
        // several candidates: an infeasible one and a feasible one; the feasible one is taken
        let r = MiqpSolver::new(&p, Settings::default())
            .unwrap()
            .with_warm_start(WarmStart::Point(
                (0..n).map(|j| if j % 2 == 1 { 0.0 } else { 1.0 }).collect(),
            ))
            .with_warm_start(WarmStart::Point(vec![0.0; n]))
            .solve()
            .unwrap();
        assert_eq!(r.warm_start, WarmStartOutcome::Accepted(p.objective(&vec![0.0; n])));
        assert!((r.objective.unwrap() - best).abs() < 1e-6);
        let bad = MiqpSolver::new(&p, Settings::default())
            .unwrap()
            .with_warm_start(WarmStart::Binaries(vec![1.0; 5]))
            .solve();
        assert!(matches!(bad, Err(MiqpError::InvalidWarmStart { .. })));
    }

    #[test]
    fn a_repeated_assignment_is_not_solved_again() {
        // min (x - 1)^2 + 0.1 b  s.t.  x + b >= 1.5, x in [0, 1]: b = 0 is infeasible
        let mut pb = ProblemBuilder::new(0);
        let x = pb.add_var("x", 0.0, 1.0);
        let b = pb.add_binary("b");
        pb.quadratic(x, x, 2.0).linear(x, -2.0).constant(1.0).linear(b, 0.1);
        pb.ge(&[(x, 1.0), (b, 1.0)], 1.5);
        let p = pb.build().unwrap();
        let s = SettingsBuilder::new().propagate_bounds(false).build().unwrap();
        let solve_with = |n: usize| {
            let mut solver = MiqpSolver::new(&p, s.clone()).unwrap();
            for _ in 0..n {
                solver = solver.with_warm_start(WarmStart::Binaries(vec![0.0]));
            }
            solver.solve().unwrap()
        };
        let (once, twice) = (solve_with(1), solve_with(2));
        assert_eq!(once.status, Status::Optimal);
        assert_eq!(twice.status, Status::Optimal);
        assert!((twice.objective.unwrap() - 0.1).abs() < 1e-6, "{:?}", twice.objective);
        assert_eq!(once.relaxations, twice.relaxations);
        match &twice.warm_start {
            WarmStartOutcome::Rejected(why) => assert!(why.contains("same assignment"), "{why}"),
            w => panic!("{w:?}"),
        }
    }

    #[test]
    fn a_closing_root_skips_the_binary_warm_starts() {
        // min (x - 0.3)^2 s.t. x <= 4 b: the root bound 0 is met by rounding b up, so one convex solve
        // ends the search and the assignment b = 0 (cost 0.09) is never solved
        let mut pb = ProblemBuilder::new(0);
        let x = pb.add_var("x", 0.0, 4.0);
        let b = pb.add_binary("b");
        pb.quadratic(x, x, 2.0).linear(x, -0.6).constant(0.09);
        pb.le(&[(x, 1.0), (b, -4.0)], 0.0);
        let p = pb.build().unwrap();
        let r = MiqpSolver::new(&p, Settings::default())
            .unwrap()
            .with_warm_start(WarmStart::Binaries(vec![0.0]))
            .solve()
            .unwrap();
        assert_eq!(r.status, Status::Optimal);
        assert!(r.objective.unwrap().abs() < 1e-7, "{:?}", r.objective);
        assert_eq!(r.x.as_ref().unwrap()[b], 1.0);
        assert_eq!((r.nodes, r.relaxations), (1, 1));
        match &r.warm_start {
            WarmStartOutcome::Rejected(why) => assert!(why.contains("not needed"), "{why}"),
            w => panic!("{w:?}"),
        }
        // with a cost on b the root is fractional and its rounding does not meet the bound: the
        // warm start is solved as before and the search proves b = 0 (0.09 < 0.5)
        let mut pb = ProblemBuilder::new(0);
        let x = pb.add_var("x", 0.0, 4.0);
        let b = pb.add_binary("b");
        pb.quadratic(x, x, 2.0).linear(x, -0.6).constant(0.09).linear(b, 0.5);
        pb.le(&[(x, 1.0), (b, -4.0)], 0.0);
        let p = pb.build().unwrap();
        let r = MiqpSolver::new(&p, Settings::default())
            .unwrap()
            .with_warm_start(WarmStart::Binaries(vec![0.0]))
            .solve()
            .unwrap();
        assert_eq!(r.status, Status::Optimal);
        assert!((r.objective.unwrap() - 0.09).abs() < 1e-7, "{:?}", r.objective);
        assert!(
            matches!(r.warm_start, WarmStartOutcome::Accepted(_)),
            "{:?}",
            r.warm_start
        );
        assert!(r.relaxations >= 2);
        // an infeasible root ends the search before any assignment is solved
        let mut pb = ProblemBuilder::new(0);
        let x = pb.add_var("x", 0.0, 1.0);
        let b = pb.add_binary("b");
        pb.ge(&[(x, 1.0), (b, 1.0)], 3.0);
        let p = pb.build().unwrap();
        let s = SettingsBuilder::new().propagate_bounds(false).build().unwrap();
        let r = MiqpSolver::new(&p, s)
            .unwrap()
            .with_warm_start(WarmStart::Binaries(vec![1.0]))
            .solve()
            .unwrap();
        assert_eq!(r.status, Status::Infeasible);
        assert_eq!(r.relaxations, 1);
    }
}

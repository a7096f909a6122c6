//! Branch-and-bound over the clarabel relaxations of [`relax`](super::relax).
//!
//! * **Nodes** are binary bound vectors; a node's relaxation is one `update_b` + `solve` on the tree's
//!   single solver.
//! * **Selection**: depth-first until the first incumbent, then best bound (configurable); in
//!   depth-first mode the child in the direction of the rounded relaxed value is explored first.
//! * **Branching**: pseudocosts (the bound gain per unit moved, learnt per binary and direction;
//!   product score; untried candidates are first initialised by strong branching, up to 8 per node
//!   and 100 in a search, and a candidate with an infeasible child is chosen at once), most
//!   fractional, or first fractional, always restricted to the binaries of the rows that the repair
//!   heuristic could not satisfy when there are any; with `Settings::cover_branching` (off by
//!   default) a binary chosen in a cover row (`sum x_k >= 1`) splits the node into one child per free
//!   binary of that row instead ([`cover`](super::cover)).
//! * **Heuristic**: at the root and every `rounding_frequency` nodes, all free binaries are fixed to
//!   their rounded relaxed values and the resulting convex problem is solved; a feasible result becomes
//!   an incumbent if better.
//! * **Warm start** ([`super::warm_start`]): a caller-supplied point, or a binary
//!   assignment, checked for feasibility before it is accepted as the first incumbent. Before the first
//!   assignment is solved, the root relaxation is: an infeasible root, an integral one, or one whose
//!   repaired rounding is feasible and within the gaps of its bound ends the search in that one solve
//!   (the MPC's usual case).
//! * **Polishing** ([`candidate`](super::candidate)): a candidate is re-solved with its binaries fixed
//!   only when that can improve it: not for a node's own integral relaxation, nor for a repaired point
//!   within the gaps of its node's bound.
//! * **Bound propagation** through the rows at the root (which may fix binaries), then **big-M
//!   tightening** of binaries in one-sided rows from the propagated bounds
//!   ([`tighten`](super::tighten)), before the relaxation is laid out; at every other node, propagation
//!   of the node's binary bounds ([`node_prop`](super::node_prop)) prunes it without a convex solve
//!   when it has no integer point and passes its further fixings on to the node and its children.
//! * **Pruning**: a node whose bound is `>= incumbent - max(abs_gap, rel_gap |incumbent|)` is
//!   discarded (with `Settings::cutoff`, the smaller of the incumbent and the cutoff; candidates not
//!   below the cutoff are not accepted), and its bound is remembered so the reported bound stays valid.
//!   With [`Settings::early_termination`] a node's interior-point solve stops as soon as an iterate
//!   certifies a bound at that threshold ([`dual_bound`](super::dual_bound)): the node is closed with
//!   the certified bound, before its relaxation has converged.
//! * **Threads** ([`Settings::threads`] 2, [`speculate`](super::speculate)): a helper thread solves
//!   ahead the relaxation the search will most likely need next (a binary warm start's problem beside
//!   the root relaxation, the next open node beside the current one); the search takes its outcome
//!   when it comes to that solve with the threshold unchanged, so the nodes and the result are those
//!   of one thread.
//! * **Failures**: a node whose relaxation cannot be solved (after the retries of `relax`) is branched on
//!   with its parent's bound if it still has free binaries; a leaf that fails is lost, and the search then
//!   ends with [`Status::NumericalFailure`] instead of claiming optimality or infeasibility.
//!
//! Every incumbent is a point whose binaries are exactly 0 or 1 and whose scaled violation of the
//! original (untightened) constraints is at most `feasibility_tol`; its objective is evaluated on the
//! original data.
//!
//! [`MiqpSolver::solve`] checks the warm starts, prepares the root ([`root`]: the binaries' domains,
//! bound propagation, big-M tightening, the binaries fixed there) and runs the search from it
//! ([`search`]: the relaxation and the helpers of the node loop, the warm starts, the node loop, the
//! result).

use std::time::Instant;

use super::error::Result;
use super::problem::MiqpProblem;
use super::settings::Settings;
use super::status::{MiqpResult, Status};
use super::warm_start::{self, WarmStart};

mod root;
mod search;

/// The branch-and-bound solver. The problem and settings are separate values, as in Clarabel.rs.
///
/// ```
/// use std::time::Duration;
/// use pamkit::miqp::{MiqpSolver, ProblemBuilder, SettingsBuilder, Status, WarmStart, WarmStartOutcome};
///
/// // min (x - 2.6)^2 + (y - 1.2)^2 + b1 + b2  s.t.  x <= 3 b1,  y <= 2 b2,  x, y >= 0, b1, b2 binary.
/// let mut pb = ProblemBuilder::new(0);
/// let (x, y) = (pb.add_var("x", 0.0, 10.0), pb.add_var("y", 0.0, 10.0));
/// let (b1, b2) = (pb.add_binary("b1"), pb.add_binary("b2"));
/// pb.quadratic(x, x, 2.0).linear(x, -5.2).constant(2.6 * 2.6).linear(b1, 1.0);
/// pb.quadratic(y, y, 2.0).linear(y, -2.4).constant(1.2 * 1.2).linear(b2, 1.0);
/// pb.le(&[(x, 1.0), (b1, -3.0)], 0.0);
/// pb.le(&[(y, 1.0), (b2, -2.0)], 0.0);
/// let problem = pb.build()?;
///
/// let settings = SettingsBuilder::new().time_limit(Duration::from_millis(500)).rel_gap(1e-6).build()?;
/// // a warm start gives the first incumbent: here the binaries (b1, b2) = (1, 0)
/// let result = MiqpSolver::new(&problem, settings)?
///     .with_warm_start(WarmStart::Binaries(vec![1.0, 0.0]))
///     .solve()?;
/// assert!(matches!(result.warm_start, WarmStartOutcome::Accepted(_)));
/// assert_eq!(result.status, Status::Optimal);
/// // b2 = 1 costs 1 and saves 1.44, so the optimum sets both binaries
/// assert!((result.objective.unwrap() - 2.0).abs() < 1e-6);
/// assert_eq!((result.x.as_ref().unwrap()[b1], result.x.as_ref().unwrap()[b2]), (1.0, 1.0));
/// # Ok::<(), pamkit::miqp::MiqpError>(())
/// ```
#[derive(Debug)]
pub struct MiqpSolver<'a> {
    problem: &'a MiqpProblem,
    settings: Settings,
    warm_start: Vec<WarmStart>,
}

impl<'a> MiqpSolver<'a> {
    /// A solver for `problem`; fails if the settings are invalid.
    pub fn new(problem: &'a MiqpProblem, settings: Settings) -> Result<Self> {
        settings.validate()?;
        Ok(MiqpSolver {
            problem,
            settings,
            warm_start: Vec::new(),
        })
    }

    /// Supplies a starting incumbent (checked for feasibility when solving). May be called more than
    /// once: every [`WarmStart::Point`] is checked and the best feasible one becomes the first
    /// incumbent; without a feasible point, the [`WarmStart::Binaries`] are tried in the order given
    /// until one is accepted (each costs a convex solve).
    pub fn with_warm_start(mut self, warm_start: WarmStart) -> Self {
        self.warm_start.push(warm_start);
        self
    }

    /// Runs branch and bound. `Err` only for a malformed warm start or a relaxation clarabel refuses.
    pub fn solve(&self) -> Result<MiqpResult> {
        let start = Instant::now();
        let prob = self.problem;
        let s = &self.settings;
        let bins = prob.binaries();
        let nb = bins.len();
        warm_start::validate(&self.warm_start, prob.num_vars(), nb)?;
        let mut result = MiqpResult {
            status: Status::Infeasible,
            x: None,
            objective: None,
            bound: f64::INFINITY,
            gap: f64::INFINITY,
            nodes: 0,
            relaxations: 0,
            iterations: 0,
            early_stops: 0,
            ahead_taken: 0,
            ahead_wasted: 0,
            propagated: 0,
            reused: 0,
            time_s: 0.0,
            warm_start: warm_start::not_examined(&self.warm_start),
        };
        let Some(root) = root::prepare(prob, s, &bins) else {
            result.time_s = start.elapsed().as_secs_f64();
            return Ok(result); // an empty binary domain, or rows that contradict the bounds: infeasible
        };
        self.search(bins, root, start, result)
    }
}

/// Solves `problem` with `settings` (a shorthand for [`MiqpSolver::new`] + [`MiqpSolver::solve`]).
pub fn solve(problem: &MiqpProblem, settings: Settings) -> Result<MiqpResult> {
    MiqpSolver::new(problem, settings)?.solve()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::miqp::problem::ProblemBuilder;
    use crate::miqp::settings::{NodeSelection, SettingsBuilder};
    use crate::miqp::status::Limit;

    /// min sum (x_i - t_i)^2 + c_i b_i with x_i <= 4 b_i, x in [0, 4]: the optimum picks b_i = 1 iff
    /// t_i^2 > c_i.
    pub(crate) fn separable() -> (MiqpProblem, f64) {
        let t = [1.0, 2.5, 0.3, 3.0, 0.9, 1.7];
        let c = [2.0, 1.0, 0.5, 4.0, 1.0, 3.0];
        let mut pb = ProblemBuilder::new(0);
        let mut best = 0.0;
        for i in 0..t.len() {
            let x = pb.add_var(format!("x[{i}]"), 0.0, 4.0);
            let b = pb.add_binary(format!("b[{i}]"));
            pb.quadratic(x, x, 2.0).linear(x, -2.0 * t[i]).constant(t[i] * t[i]);
            pb.linear(b, c[i]);
            pb.le(&[(x, 1.0), (b, -4.0)], 0.0);
            best += f64::min(t[i] * t[i], c[i]);
        }
        (pb.build().unwrap(), best)
    }

    #[test]
    fn solves_separable_problem_exactly() {
        let (p, best) = separable();
        for sel in [
            NodeSelection::DepthFirstThenBestBound,
            NodeSelection::BestBound,
            NodeSelection::DepthFirst,
        ] {
            let s = SettingsBuilder::new().node_selection(sel).build().unwrap();
            let r = solve(&p, s).unwrap();
            assert_eq!(r.status, Status::Optimal);
            let f = r.objective.unwrap();
            assert!((f - best).abs() < 1e-6, "{sel:?}: {f} vs {best}");
            assert!(r.bound <= f + 1e-12 && r.bound >= best - 1e-5, "{}", r.bound);
            assert!(r.gap <= 1e-6);
        }
    }

    #[test]
    fn node_limit_keeps_a_valid_bound() {
        let (p, best) = separable();
        let s = SettingsBuilder::new()
            .node_limit(2)
            .node_selection(NodeSelection::BestBound)
            .build()
            .unwrap();
        let r = solve(&p, s).unwrap();
        assert_eq!(r.nodes, 2);
        match r.status {
            Status::LimitWithIncumbent { limit: Limit::Nodes } => {
                assert!(r.objective.unwrap() >= best - 1e-7);
            }
            Status::LimitNoIncumbent { limit: Limit::Nodes } => {}
            st => panic!("unexpected {st:?}"),
        }
        assert!(r.bound <= best + 1e-7, "bound {} > optimum {best}", r.bound);
    }

    #[test]
    fn a_cutoff_prunes_what_is_not_better() {
        let (p, best) = separable();
        for sb in [0, 8] {
            let s = SettingsBuilder::new()
                .cutoff(best + 0.5)
                .strong_branching(sb)
                .build()
                .unwrap();
            let r = solve(&p, s).unwrap();
            assert_eq!(r.status, Status::Optimal);
            assert!((r.objective.unwrap() - best).abs() < 1e-6);
            // nothing is below a cutoff under the optimum
            let s = SettingsBuilder::new()
                .cutoff(best - 0.1)
                .strong_branching(sb)
                .build()
                .unwrap();
            let r = solve(&p, s).unwrap();
            assert_eq!(r.status, Status::Infeasible);
            assert!(r.x.is_none());
        }
    }

    #[test]
    fn refinement_on_and_off_agree() {
        let (p, best) = separable();
        for refine in [false, true] {
            let s = SettingsBuilder::new().iterative_refinement(refine).build().unwrap();
            let r = solve(&p, s).unwrap();
            assert_eq!(r.status, Status::Optimal);
            assert!((r.objective.unwrap() - best).abs() < 1e-6, "refine {refine}");
        }
    }

    #[test]
    fn infeasible_is_proven() {
        // b1 + b2 = 1.5 has no binary solution although the relaxation is feasible
        let mut pb = ProblemBuilder::new(0);
        let b1 = pb.add_binary("b1");
        let b2 = pb.add_binary("b2");
        pb.eq(&[(b1, 1.0), (b2, 1.0)], 1.5);
        pb.quadratic(b1, b1, 1.0);
        let p = pb.build().unwrap();
        // by branching
        let s = SettingsBuilder::new().propagate_bounds(false).build().unwrap();
        let r = solve(&p, s).unwrap();
        assert_eq!(r.status, Status::Infeasible);
        assert_eq!(r.bound, f64::INFINITY);
        assert!(r.x.is_none());
        assert!(r.nodes >= 3);
        // by bound propagation at the root (b1 >= 0.5 rounds to 1, then b2 = 0.5 is empty)
        let r = solve(&p, Settings::default()).unwrap();
        assert_eq!(r.status, Status::Infeasible);
        assert_eq!(r.nodes, 0);
    }

    #[test]
    fn a_node_dual_fixing_completes_to_a_solved_warm_start_is_not_solved_again() {
        // p in [0, 3]; "faces" f1 (p >= 2) and f2 (p >= 2.5), f1 + f2 >= 1; min (p - 1.6)^2: f1 at
        // p = 2 costs 0.16, f2 at p = 2.5 costs 0.81. The root is fractional; its child with f1 = 1
        // leaves f2 free (p >= 2 allows it), and dual fixing completes it (f2 may fall to 0 at no
        // cost) to the warm start's assignment [1, 0]
        let mut pb = ProblemBuilder::new(0);
        let p = pb.add_var("p", 0.0, 3.0);
        let f1 = pb.add_binary("f1");
        let f2 = pb.add_binary("f2");
        pb.ge(&[(p, 1.0), (f1, -2.0)], 0.0);
        pb.ge(&[(p, 1.0), (f2, -2.5)], 0.0);
        pb.ge(&[(f1, 1.0), (f2, 1.0)], 1.0);
        pb.quadratic(p, p, 2.0).linear(p, -3.2).constant(2.56);
        let prob = pb.build().unwrap();
        // no rounding heuristic (the planner's setting): its convex solve would be reused too
        let s = SettingsBuilder::new().rounding_frequency(0).build().unwrap();
        let cold = solve(&prob, s.clone()).unwrap();
        let warm = MiqpSolver::new(&prob, s)
            .unwrap()
            .with_warm_start(WarmStart::Binaries(vec![1.0, 0.0]))
            .solve()
            .unwrap();
        for r in [&cold, &warm] {
            assert_eq!(r.status, Status::Optimal);
            assert!((r.objective.unwrap() - 0.16).abs() < 1e-6, "{:?}", r.objective);
            assert!((r.x.as_ref().unwrap()[p] - 2.0).abs() < 1e-5);
        }
        assert_eq!(cold.reused, 0, "nothing solved before to reuse");
        assert_eq!(warm.reused, 1);
        assert!(warm.nodes >= 2, "the child was visited: {} nodes", warm.nodes);
    }

    #[test]
    fn a_problem_without_binaries_is_decided_by_its_one_convex_solve() {
        // x + y >= 3 with x, y in [0, 1]: propagation would see it, the relaxation proves it
        let mut pb = ProblemBuilder::new(0);
        let x = pb.add_var("x", 0.0, 1.0);
        let y = pb.add_var("y", 0.0, 1.0);
        pb.ge(&[(x, 1.0), (y, 1.0)], 3.0);
        pb.quadratic(x, x, 1.0);
        let p = pb.build().unwrap();
        let r = solve(&p, Settings::default()).unwrap();
        assert_eq!(r.status, Status::Infeasible);
        assert_eq!((r.nodes, r.propagated), (1, 0));
        assert!(r.relaxations >= 1 && r.x.is_none() && r.bound == f64::INFINITY);
        // feasible (x + y >= 1.5): the optimum x = y = 0.75, with or without the setting
        let mut pb = ProblemBuilder::new(0);
        let x = pb.add_var("x", 0.0, 1.0);
        let y = pb.add_var("y", 0.0, 1.0);
        pb.ge(&[(x, 1.0), (y, 1.0)], 1.5);
        pb.quadratic(x, x, 1.0).quadratic(y, y, 1.0);
        let p = pb.build().unwrap();
        for prop in [true, false] {
            let r = solve(&p, SettingsBuilder::new().propagate_bounds(prop).build().unwrap()).unwrap();
            assert_eq!(r.status, Status::Optimal);
            let v = r.x.unwrap();
            assert!((v[x] - 0.75).abs() < 1e-6 && (v[y] - 0.75).abs() < 1e-6, "{v:?}");
        }
    }
}

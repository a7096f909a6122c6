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

use std::borrow::Cow;
use std::collections::BinaryHeap;
use std::time::Instant;

use super::branching::PseudoCosts;
use super::candidate::{Candidates, Repaired};
use super::cover::Covers;
use super::error::Result;
use super::heuristic::Repair;
use super::node_prop::NodePropagator;
use super::problem::{LinearRow, MiqpProblem};
use super::relax::{FirstAttempt, RelaxOutcome, Relaxation};
use super::settings::{Branching, NodeSelection, Settings};
use super::speculate::{Setup, Speculator, Work};
use super::status::{Limit, MiqpResult, Status};
use super::tighten::{propagate_bounds, tighten_rows};
use super::tree::{branch, branch_cover, Node, Open};
use super::warm_start::{self, WarmStart};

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
        let itol = s.integrality_tol;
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

        // Root binary domains.
        let mut root_lo = vec![0.0; nb];
        let mut root_hi = vec![1.0; nb];
        for (k, &j) in bins.iter().enumerate() {
            root_lo[k] = (prob.lower()[j] - itol).ceil().max(0.0);
            root_hi[k] = (prob.upper()[j] + itol).floor().min(1.0);
            if root_lo[k] > root_hi[k] {
                result.time_s = start.elapsed().as_secs_f64();
                return Ok(result); // empty binary domain: infeasible
            }
        }
        let mut lower = prob.lower().to_vec();
        let mut upper = prob.upper().to_vec();
        for (k, &j) in bins.iter().enumerate() {
            lower[j] = root_lo[k];
            upper[j] = root_hi[k];
        }
        let is_bin: Vec<bool> = (0..prob.num_vars()).map(|j| prob.is_binary(j)).collect();
        // without binaries there is nothing to fix or tighten: the one convex solve decides
        let propagate = s.propagate_bounds && nb > 0;
        if propagate {
            match propagate_bounds(prob.rows(), &lower, &upper, &is_bin, 20) {
                None => {
                    result.time_s = start.elapsed().as_secs_f64();
                    return Ok(result); // the rows contradict the bounds: infeasible
                }
                Some((l, u)) => {
                    for (k, &j) in bins.iter().enumerate() {
                        root_lo[k] = l[j].max(root_lo[k]);
                        root_hi[k] = u[j].min(root_hi[k]);
                    }
                    lower = l;
                    upper = u;
                }
            }
        }
        // the problem's own rows unless big-M tightening has binaries to work on (no copy)
        let rows: Cow<[LinearRow]> = if s.tighten_big_m && nb > 0 {
            Cow::Owned(tighten_rows(prob.rows(), &lower, &upper, &is_bin).0)
        } else {
            Cow::Borrowed(prob.rows())
        };
        // binaries fixed at the root are eliminated from the relaxation
        let mut fixed = vec![None; prob.num_vars()];
        for (k, &j) in bins.iter().enumerate() {
            if root_lo[k] == root_hi[k] {
                fixed[j] = Some(root_lo[k]);
            }
        }
        // the helper thread builds its relaxation while this one builds its own; with every binary
        // fixed at the root the search is one convex solve, and there is nothing to solve ahead
        let free = (0..nb).any(|k| root_lo[k] < root_hi[k]);
        let points = self.warm_start.iter().any(|w| matches!(w, WarmStart::Point(_)));
        let eager = !points && !self.warm_start.is_empty();
        let mut ahead = (s.threads > 1 && free).then(|| {
            Speculator::start(
                Setup {
                    problem: prob,
                    rows: &rows,
                    bins: &bins,
                    fixed: &fixed,
                    tol: s.relaxation_tol,
                    feas_tol: s.feasibility_tol,
                    first: FirstAttempt::of(s),
                },
                eager,
            )
        });
        let mut relax = Relaxation::new(
            prob,
            &rows,
            &bins,
            &fixed,
            s.relaxation_tol,
            s.verbosity >= 3,
            s.feasibility_tol,
            FirstAttempt::of(s),
        )?;
        let node_prop = NodePropagator::new(&rows, &lower, &upper, &is_bin, &bins).with_dual_fixing(prob);
        let repair = Repair::new(prob.num_vars(), prob.rows(), &bins);
        let covers = s.cover_branching.then(|| {
            let mut slot = vec![None; prob.num_vars()];
            for (k, &j) in bins.iter().enumerate() {
                slot[j] = Some(k);
            }
            Covers::new(prob.rows(), &|j| slot[j], nb)
        });
        let mut cand = Candidates::new(prob, s, &bins);
        let (mut root_outcome, outcome) = warm_start::try_warm_starts(
            &self.warm_start,
            &mut cand,
            &mut relax,
            &repair,
            &root_lo,
            &root_hi,
            start,
            ahead.as_mut(),
        );
        result.warm_start = outcome;
        let mut open = Open {
            stack: Vec::new(),
            heap: BinaryHeap::new(),
            best_bound_mode: s.node_selection == NodeSelection::BestBound
                || (s.node_selection == NodeSelection::DepthFirstThenBestBound && cand.best.is_some()),
        };
        open.push(Node {
            lo: root_lo,
            hi: root_hi,
            bound: f64::NEG_INFINITY,
            depth: 0,
            branched: None,
        });
        let mut pseudo = PseudoCosts::new(nb, s.strong_branching);
        let mut closed_bound = f64::INFINITY; // min bound over nodes closed other than by infeasibility
        let mut lost = false;
        let mut limit: Option<Limit> = None;
        let mut unbounded = false;

        while let Some(node) = open.pop() {
            if let Some(c) = cand.prune_at() {
                if node.bound >= c {
                    closed_bound = closed_bound.min(node.bound);
                    continue;
                }
            }
            let hit = if result.nodes >= s.node_limit {
                Some(Limit::Nodes)
            } else if s.time_limit.is_some_and(|t| start.elapsed() >= t) {
                Some(Limit::Time)
            } else {
                None
            };
            if let Some(l) = hit {
                limit = Some(l);
                open.push(node);
                break;
            }
            result.nodes += 1;
            let mut node = node;
            let outcome = match root_outcome.take() {
                Some(o) if node.depth == 0 => o,
                _ => {
                    let cut = cand.early_stop_at();
                    // the node as popped: the second thread's solves ahead are keyed by it (the
                    // propagation below is the same function of the same bounds)
                    let popped = ahead.is_some().then(|| node.clone());
                    if propagate && !node_prop.apply(&mut node.lo, &mut node.hi) {
                        result.propagated += 1;
                        RelaxOutcome::Infeasible
                    } else if let Some((hi, o)) = cand
                        .any_known()
                        .then(|| node_prop.completion(&node.lo, &node.hi))
                        .flatten()
                        .and_then(|hi| cand.known(&node.lo, &hi).map(|o| (hi, o)))
                    {
                        // the node is (or dual fixing leaves) one assignment, solved already (a
                        // warm start's): the node's optimum is its outcome (looked up before any
                        // solve ahead is taken, so one and two threads agree, work counted too)
                        node.hi = hi;
                        result.reused += 1;
                        o
                    } else if let Some(o) = ahead
                        .as_mut()
                        .zip(popped.as_ref())
                        .and_then(|(a, p)| a.take_node(p, cut))
                    {
                        o
                    } else {
                        if let Some(a) = ahead.as_mut() {
                            let prop = propagate.then_some(&node_prop);
                            a.node_ahead(open.peek(), cut, cand.prune_at(), prop);
                        }
                        relax.solve_below(&node.lo, &node.hi, cut)
                    }
                }
            };
            if s.verbosity >= 2 {
                eprintln!(
                    "miqp node {:>6} depth {:>3} parent bound {:>14.8e}: {}",
                    result.nodes,
                    node.depth,
                    node.bound,
                    match &outcome {
                        RelaxOutcome::Solved { bound, .. } => format!("bound {bound:.8e}"),
                        RelaxOutcome::Infeasible => "infeasible".into(),
                        RelaxOutcome::Unbounded => "unbounded".into(),
                        RelaxOutcome::Failed(st) => format!("failed ({st:?})"),
                        RelaxOutcome::AboveCutoff { bound } => format!("stopped early, bound at least {bound:.8e}"),
                    }
                );
            }
            let had_incumbent = cand.best.is_some();
            let (x, nbound) = match outcome {
                RelaxOutcome::Infeasible => continue,
                RelaxOutcome::Unbounded => {
                    unbounded = true;
                    break;
                }
                RelaxOutcome::Failed(_) => {
                    match (0..nb).find(|&k| node.lo[k] < node.hi[k]) {
                        Some(k) => branch(&mut open, &node, k, node.bound, 0.5),
                        None => {
                            lost = true;
                            closed_bound = closed_bound.min(node.bound);
                        }
                    }
                    continue;
                }
                // stopped early with a certified bound at the (unchanged) pruning threshold: the
                // pseudocost sees at least that much gain, and the prune below closes the node
                RelaxOutcome::AboveCutoff { bound } => (None, bound.max(node.bound)),
                RelaxOutcome::Solved { x, bound, .. } => (Some(x), bound.max(node.bound)),
            };
            if let Some((k, up, dist)) = node.branched {
                if node.bound.is_finite() {
                    pseudo.record(k, up, dist, nbound - node.bound);
                }
            }
            if let Some(c) = cand.prune_at() {
                if nbound >= c {
                    closed_bound = closed_bound.min(nbound);
                    continue;
                }
            }
            let Some(x) = x else {
                closed_bound = closed_bound.min(nbound);
                continue;
            };
            let bx: Vec<f64> = bins.iter().map(|&j| x[j]).collect();
            let frac = |k: usize| (bx[k] - bx[k].round()).abs();
            let free_frac: Vec<usize> = (0..nb).filter(|&k| node.lo[k] < node.hi[k] && frac(k) > itol).collect();
            if free_frac.is_empty() {
                // integral relaxation: the subtree's optimum is this node's
                if cand.try_candidate(&x, &mut relax, false) {
                    closed_bound = closed_bound.min(nbound);
                } else {
                    // numerically doubtful: branch on the least integral free binary if any
                    let k = (0..nb)
                        .filter(|&k| node.lo[k] < node.hi[k])
                        .max_by(|&a, &b| frac(a).total_cmp(&frac(b)));
                    match k {
                        Some(k) => branch(&mut open, &node, k, nbound, bx[k]),
                        None => {
                            lost = true;
                            closed_bound = closed_bound.min(nbound);
                        }
                    }
                }
            } else {
                // repair rounding with the continuous part fixed (no convex solve)
                let Repaired { vals, still_bad, x: xr } = cand.repair_rounding(&repair, &x, &node.lo, &node.hi);
                let repaired = still_bad.is_empty();
                let mut closed = false;
                // a repaired point within the gaps of this node's bound closes the node as it is
                let fr = prob.objective(&xr);
                let polish = nbound < cand.gap_cutoff(fr);
                if repaired && cand.try_candidate(&xr, &mut relax, polish) {
                    closed = cand.prune_at().is_some_and(|c| nbound >= c);
                }
                if !closed
                    && s.rounding_frequency > 0
                    && (result.nodes == 1 || result.nodes.is_multiple_of(s.rounding_frequency))
                {
                    if let Some(xf) = cand.fixed_solve(&vals, &mut relax) {
                        cand.consider(&xf);
                        closed = cand.prune_at().is_some_and(|c| nbound >= c);
                    }
                }
                if closed {
                    closed_bound = closed_bound.min(nbound);
                } else {
                    // branch among the fractional binaries of the rows repair could not fix, if
                    // any: binaries whose rows any rounding satisfies only double the tree
                    let in_bad = repair.slots_in(prob.rows(), &still_bad);
                    let focus: Vec<usize> = free_frac
                        .iter()
                        .copied()
                        .filter(|k| in_bad.binary_search(k).is_ok())
                        .collect();
                    let free_frac = if focus.is_empty() { free_frac } else { focus };
                    let k = match s.branching {
                        Branching::MostFractional => *free_frac
                            .iter()
                            .max_by(|&&a, &&b| frac(a).total_cmp(&frac(b)).then(b.cmp(&a)))
                            .unwrap_or(&free_frac[0]),
                        Branching::FirstFractional => free_frac[0],
                        Branching::PseudoCost => {
                            let prop = propagate.then_some(&node_prop);
                            pseudo.select(&free_frac, &bx, &node.lo, &node.hi, nbound, &mut relax, prop)
                        }
                    };
                    match covers.as_ref().and_then(|c| c.group(k, &node.lo, &node.hi, &bx)) {
                        Some(group) => branch_cover(&mut open, &node, &group, nbound, &bx),
                        None => branch(&mut open, &node, k, nbound, bx[k]),
                    }
                }
            }
            if !had_incumbent && cand.best.is_some() && s.node_selection == NodeSelection::DepthFirstThenBestBound {
                open.switch_to_best_bound();
            }
        }

        let inc = cand.best;
        let (used, taken, wasted) = ahead.map_or((Work::default(), 0, 0), Speculator::finish);
        result.relaxations = relax.solves + used.solves;
        result.iterations = relax.iterations + used.iterations;
        result.early_stops = relax.early_stops + used.early_stops;
        result.ahead_taken = taken;
        result.ahead_wasted = wasted;
        result.time_s = start.elapsed().as_secs_f64();
        if unbounded {
            result.status = Status::Unbounded;
            result.bound = f64::NEG_INFINITY;
            if let Some(i) = inc {
                result.objective = Some(i.f);
                result.x = Some(i.x);
            }
            return Ok(result);
        }
        let mut bound = closed_bound.min(open.min_bound());
        if let Some(i) = &inc {
            bound = bound.min(i.f);
        }
        result.status = match (limit, inc.is_some(), lost) {
            (Some(l), true, _) => Status::LimitWithIncumbent { limit: l },
            (Some(l), false, _) => Status::LimitNoIncumbent { limit: l },
            (None, _, true) => Status::NumericalFailure,
            (None, true, false) => Status::Optimal,
            (None, false, false) => Status::Infeasible,
        };
        if result.status == Status::Infeasible {
            bound = f64::INFINITY;
        }
        result.bound = bound;
        if let Some(i) = inc {
            result.gap = MiqpResult::relative_gap(i.f, bound);
            result.objective = Some(i.f);
            result.x = Some(i.x);
        }
        if s.verbosity >= 1 {
            eprintln!(
                "miqp: {} objective {:?} bound {:.10e} gap {:.2e} nodes {} ({} pruned by propagation, {} reused) relaxations {} (ahead: {} taken, {} wasted) time {:.3} ms",
                result.status,
                result.objective,
                result.bound,
                result.gap,
                result.nodes,
                result.propagated,
                result.reused,
                result.relaxations,
                result.ahead_taken,
                result.ahead_wasted,
                result.time_s * 1e3
            );
        }
        Ok(result)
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
    use crate::miqp::settings::SettingsBuilder;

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

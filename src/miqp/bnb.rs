//! Branch-and-bound over the clarabel relaxations of [`relax`](super::relax).
//!
//! * **Nodes** are binary bound vectors; a node's relaxation is one `update_b` + `solve` on the tree's
//!   single solver.
//! * **Selection**: depth-first until the first incumbent, then best bound (configurable); in
//!   depth-first mode the child in the direction of the rounded relaxed value is explored first.
//! * **Branching**: pseudocosts (the bound gain per unit moved, learnt per binary and direction;
//!   product score; untried candidates are first initialised by strong branching, up to 8 per node
//!   and 100 in a search, and a candidate with an infeasible child is chosen at once), most fractional, or first fractional, always restricted to the binaries of the
//!   rows that the repair heuristic could not satisfy when there are any.
//! * **Heuristic**: at the root and every `rounding_frequency` nodes, all free binaries are fixed to
//!   their rounded relaxed values and the resulting convex problem is solved; a feasible result becomes
//!   an incumbent if better.
//! * **Warm start**: a caller-supplied point, or a binary assignment, checked for feasibility before it
//!   is accepted as the first incumbent. Before the first assignment is solved, the root relaxation
//!   is: an infeasible root, an integral one, or one whose repaired rounding is feasible and within the
//!   gaps of its bound ends the search in that one solve (the MPC's usual case).
//! * **Polishing**: a candidate is re-solved with its binaries fixed only when that can improve it: not
//!   for a node's own integral relaxation, nor for a repaired point within the gaps of its node's bound.
//! * **Bound propagation** through the rows at the root (which may fix binaries), then **big-M
//!   tightening** of binaries in one-sided rows from the propagated bounds
//!   ([`tighten`](super::tighten)), before the relaxation is laid out.
//! * **Pruning**: a node whose bound is `>= incumbent - max(abs_gap, rel_gap |incumbent|)` is
//!   discarded (with `Settings::cutoff`, the smaller of the incumbent and the cutoff; candidates not
//!   below the cutoff are not accepted), and its bound is remembered so the reported bound stays valid.
//! * **Failures**: a node whose relaxation cannot be solved (after the retries of `relax`) is branched on
//!   with its parent's bound if it still has free binaries; a leaf that fails is lost, and the search then
//!   ends with [`Status::NumericalFailure`] instead of claiming optimality or infeasibility.
//!
//! Every incumbent is a point whose binaries are exactly 0 or 1 and whose scaled violation of the
//! original (untightened) constraints is at most `feasibility_tol`; its objective is evaluated on the
//! original data.

use std::collections::BinaryHeap;
use std::time::Instant;

use super::branching::PseudoCosts;
use super::error::{MiqpError, Result};
use super::heuristic::Repair;
use super::problem::MiqpProblem;
use super::relax::{RelaxOutcome, Relaxation};
use super::settings::{Branching, NodeSelection, Settings};
use super::status::{Limit, MiqpResult, Status, WarmStartOutcome};
use super::tighten::{propagate_bounds, tighten_rows};
use super::tree::{branch, Node, Open};

/// A caller-supplied starting incumbent.
#[derive(Clone, Debug, PartialEq)]
pub enum WarmStart {
    /// A full point (`num_vars` entries); accepted if its binaries are integral and it is feasible.
    Point(Vec<f64>),
    /// Values for the binaries in the order of [`MiqpProblem::binaries`]; the convex problem with the
    /// binaries fixed to them (rounded) is solved and its solution is accepted if feasible.
    Binaries(Vec<f64>),
}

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

struct Incumbent {
    x: Vec<f64>,
    f: f64,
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
        for ws in &self.warm_start {
            let (len, want, vals) = match ws {
                WarmStart::Point(x) => (x.len(), prob.num_vars(), x),
                WarmStart::Binaries(v) => (v.len(), nb, v),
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
        let mut result = MiqpResult {
            status: Status::Infeasible,
            x: None,
            objective: None,
            bound: f64::INFINITY,
            gap: f64::INFINITY,
            nodes: 0,
            relaxations: 0,
            time_s: 0.0,
            warm_start: if self.warm_start.is_empty() {
                WarmStartOutcome::None
            } else {
                WarmStartOutcome::Rejected("not examined".into())
            },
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
        if s.propagate_bounds {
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
        let rows = if s.tighten_big_m {
            tighten_rows(prob.rows(), &lower, &upper, &is_bin).0
        } else {
            prob.rows().to_vec()
        };
        let mut relax = Relaxation::new(
            prob,
            &rows,
            &bins,
            s.relaxation_tol,
            s.verbosity >= 3,
            s.feasibility_tol,
            s.iterative_refinement,
        )?;

        let repair = Repair::new(prob.num_vars(), prob.rows(), &bins);
        let mut inc: Option<Incumbent> = None;
        // Accepts a candidate point (binaries snapped) if feasible and better.
        let consider = |x: &[f64], inc: &mut Option<Incumbent>| -> Option<f64> {
            let mut xs = x.to_vec();
            for &j in &bins {
                if (xs[j] - xs[j].round()).abs() > itol {
                    return None;
                }
                xs[j] = xs[j].round();
            }
            if prob.max_violation(&xs) > s.feasibility_tol {
                return None;
            }
            let f = prob.objective(&xs);
            if s.cutoff.is_some_and(|c| f >= c) {
                return None; // not better than the caller's known solution
            }
            if inc.as_ref().is_none_or(|i| f < i.f) {
                *inc = Some(Incumbent { x: xs, f });
            }
            Some(f)
        };
        // Fixes every binary to `vals` (rounded) and solves the convex problem.
        let fixed_solve = |vals: &[f64], relax: &mut Relaxation| -> Option<Vec<f64>> {
            let fix: Vec<f64> = vals.iter().map(|v| v.round().clamp(0.0, 1.0)).collect();
            match relax.solve(&fix, &fix) {
                RelaxOutcome::Solved { x, .. } => Some(x),
                _ => None,
            }
        };

        // A candidate with binaries within `itol` of integral: when it would improve the incumbent
        // (or fails the check only because snapping moved big-M rows), it is polished by solving
        // the convex problem with its binaries fixed, so incumbents carry the convex solver's
        // accuracy rather than the integrality tolerance's.
        //
        // `polish: false` is for a node's own integral relaxation (already the optimum of the convex
        // problem with those binaries) and for a repaired point within the gaps of the node's bound
        // (which closes the node): a feasible snapped point is then accepted as it is.
        let try_candidate = |x: &[f64], relax: &mut Relaxation, inc: &mut Option<Incumbent>, polish: bool| -> bool {
            let mut xs = x.to_vec();
            let mut bvals = Vec::with_capacity(nb);
            for &j in &bins {
                if (xs[j] - xs[j].round()).abs() > itol {
                    return false;
                }
                xs[j] = xs[j].round();
                bvals.push(xs[j]);
            }
            let f = prob.objective(&xs);
            let feasible = prob.max_violation(&xs) <= s.feasibility_tol;
            if feasible && (inc.as_ref().is_some_and(|i| f >= i.f) || s.cutoff.is_some_and(|c| f >= c)) {
                return true;
            }
            if feasible && !polish {
                return consider(&xs, inc).is_some();
            }
            if let Some(xf) = fixed_solve(&bvals, relax) {
                if consider(&xf, inc).is_some() {
                    return true;
                }
            }
            consider(&xs, inc).is_some()
        };

        let mut rejected = Vec::new();
        // full points first (a feasibility check each), then binary assignments (a convex solve
        // each) in the order given, until one is accepted
        let mut order: Vec<&WarmStart> = self
            .warm_start
            .iter()
            .filter(|w| matches!(w, WarmStart::Point(_)))
            .collect();
        order.extend(self.warm_start.iter().filter(|w| matches!(w, WarmStart::Binaries(_))));
        // The root relaxation, solved before the first binary assignment when no point was accepted and
        // time remains: an infeasible root, an integral one, or one whose repaired rounding is feasible
        // and within the gaps of its bound ends the search in one convex solve, so the assignments'
        // solves are skipped; otherwise its outcome is kept for the root node.
        let mut root_outcome: Option<RelaxOutcome> = None;
        let mut root_closes = false;
        for ws in order {
            if inc.is_some() && matches!(ws, WarmStart::Binaries(_)) {
                break;
            }
            if matches!(ws, WarmStart::Binaries(_))
                && root_outcome.is_none()
                && s.time_limit.is_none_or(|t| start.elapsed() < t)
            {
                let out = relax.solve(&root_lo, &root_hi);
                root_closes = match &out {
                    RelaxOutcome::Infeasible => true,
                    RelaxOutcome::Solved { x, .. } if bins.iter().all(|&j| (x[j] - x[j].round()).abs() <= itol) => true,
                    RelaxOutcome::Solved { x, bound } => {
                        // a fractional root whose repaired rounding (continuous part kept, no convex
                        // solve) is feasible and within the gaps of the root bound also ends the search
                        let (vals, still_bad) =
                            repair.run(prob.rows(), x, &bins, &root_lo, &root_hi, 0.1 * s.feasibility_tol);
                        let mut xr = x.clone();
                        for (k, &j) in bins.iter().enumerate() {
                            xr[j] = vals[k];
                        }
                        let f = prob.objective(&xr);
                        still_bad.is_empty()
                            && prob.max_violation(&xr) <= s.feasibility_tol
                            && *bound >= f - s.abs_gap.max(s.rel_gap * f.abs())
                            && consider(&xr, &mut inc).is_some()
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
                WarmStart::Point(x) => match consider(x, &mut inc) {
                    Some(f) => Ok(f),
                    None => Err("binaries not integral or constraints violated"),
                },
                WarmStart::Binaries(v) => {
                    let in_domain = v
                        .iter()
                        .enumerate()
                        .all(|(k, &b)| b.round() >= root_lo[k] && b.round() <= root_hi[k]);
                    if !in_domain {
                        Err("assignment outside the binaries' bounds")
                    } else {
                        match fixed_solve(v, &mut relax) {
                            Some(x) => {
                                consider(&x, &mut inc).ok_or("the fixed convex solution violates the constraints")
                            }
                            None => Err("the convex problem with these binaries has no solution"),
                        }
                    }
                }
            };
            if let Err(why) = outcome {
                rejected.push(why);
            }
        }
        if !self.warm_start.is_empty() {
            result.warm_start = match (&inc, rejected.len() < self.warm_start.len()) {
                (Some(i), true) => WarmStartOutcome::Accepted(i.f),
                _ => WarmStartOutcome::Rejected(rejected.join("; ")),
            };
        }

        let cutoff = |f: f64| f - s.abs_gap.max(s.rel_gap * f.abs());
        // the pruning threshold: the incumbent's objective or the caller's cutoff, less the gaps
        let prune_at = |inc: &Option<Incumbent>| -> Option<f64> {
            match (inc.as_ref().map(|i| i.f), s.cutoff) {
                (Some(f), Some(c)) => Some(cutoff(f.min(c))),
                (Some(f), None) | (None, Some(f)) => Some(cutoff(f)),
                (None, None) => None,
            }
        };
        let mut open = Open {
            stack: Vec::new(),
            heap: BinaryHeap::new(),
            best_bound_mode: s.node_selection == NodeSelection::BestBound
                || (s.node_selection == NodeSelection::DepthFirstThenBestBound && inc.is_some()),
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
            if let Some(c) = prune_at(&inc) {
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
            let outcome = match root_outcome.take() {
                Some(o) if node.depth == 0 => o,
                _ => relax.solve(&node.lo, &node.hi),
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
                    }
                );
            }
            let had_incumbent = inc.is_some();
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
                RelaxOutcome::Solved { x, bound, .. } => (x, bound.max(node.bound)),
            };
            if let Some((k, up, dist)) = node.branched {
                if node.bound.is_finite() {
                    pseudo.record(k, up, dist, nbound - node.bound);
                }
            }
            if let Some(c) = prune_at(&inc) {
                if nbound >= c {
                    closed_bound = closed_bound.min(nbound);
                    continue;
                }
            }
            let bx: Vec<f64> = bins.iter().map(|&j| x[j]).collect();
            let frac = |k: usize| (bx[k] - bx[k].round()).abs();
            let free_frac: Vec<usize> = (0..nb).filter(|&k| node.lo[k] < node.hi[k] && frac(k) > itol).collect();
            if free_frac.is_empty() {
                // integral relaxation: the subtree's optimum is this node's
                if try_candidate(&x, &mut relax, &mut inc, false) {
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
                let (vals, still_bad) = repair.run(prob.rows(), &x, &bins, &node.lo, &node.hi, 0.1 * s.feasibility_tol);
                let repaired = still_bad.is_empty();
                let mut xr = x.clone();
                for (k, &j) in bins.iter().enumerate() {
                    xr[j] = vals[k];
                }
                let mut closed = false;
                // a repaired point within the gaps of this node's bound closes the node as it is
                let fr = prob.objective(&xr);
                let polish = nbound < fr - s.abs_gap.max(s.rel_gap * fr.abs());
                if repaired && try_candidate(&xr, &mut relax, &mut inc, polish) {
                    closed = prune_at(&inc).is_some_and(|c| nbound >= c);
                }
                if !closed
                    && s.rounding_frequency > 0
                    && (result.nodes == 1 || result.nodes.is_multiple_of(s.rounding_frequency))
                {
                    if let Some(xf) = fixed_solve(&vals, &mut relax) {
                        consider(&xf, &mut inc);
                        closed = prune_at(&inc).is_some_and(|c| nbound >= c);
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
                        Branching::PseudoCost => pseudo.select(&free_frac, &bx, &node.lo, &node.hi, nbound, &mut relax),
                    };
                    branch(&mut open, &node, k, nbound, bx[k]);
                }
            }
            if !had_incumbent && inc.is_some() && s.node_selection == NodeSelection::DepthFirstThenBestBound {
                open.switch_to_best_bound();
            }
        }

        result.relaxations = relax.solves;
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
                "miqp: {} objective {:?} bound {:.10e} gap {:.2e} nodes {} relaxations {} time {:.3} ms",
                result.status,
                result.objective,
                result.bound,
                result.gap,
                result.nodes,
                result.relaxations,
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
mod tests {
    use super::*;
    use crate::miqp::problem::ProblemBuilder;
    use crate::miqp::settings::SettingsBuilder;

    /// min sum (x_i - t_i)^2 + c_i b_i with x_i <= 4 b_i, x in [0, 4]: the optimum picks b_i = 1 iff
    /// t_i^2 > c_i.
    fn separable() -> (MiqpProblem, f64) {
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
}

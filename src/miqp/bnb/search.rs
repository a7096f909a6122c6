//! The search from a prepared root ([`root`](super::root)): the relaxation and the helpers of the node
//! loop (the node propagator, the repair heuristic, the cover groups, the candidates and incumbent, the
//! helper thread that solves ahead), the warm starts, the node loop (pruning, limits, a node's
//! relaxation or the outcome known for it, the repaired rounding and the rounding heuristic,
//! branching), and the result: its status, bound, gap and counts.

use std::collections::BinaryHeap;
use std::time::Instant;

use super::root::Root;
use super::MiqpSolver;
use crate::miqp::branching::PseudoCosts;
use crate::miqp::candidate::{Candidates, Repaired};
use crate::miqp::cover::Covers;
use crate::miqp::error::Result;
use crate::miqp::heuristic::Repair;
use crate::miqp::node_prop::NodePropagator;
use crate::miqp::relax::{FirstAttempt, RelaxOutcome, Relaxation};
use crate::miqp::settings::{Branching, NodeSelection};
use crate::miqp::speculate::{Setup, Speculator, Work};
use crate::miqp::status::{Limit, MiqpResult, Status};
use crate::miqp::tree::{branch, branch_cover, Node, Open};
use crate::miqp::warm_start::{self, WarmStart};

impl MiqpSolver<'_> {
    /// Branch and bound from `root`, the prepared root of the problem with binaries `bins`, the search
    /// having started at `start`: `result` (as [`MiqpSolver::solve`] set it up) completed with the
    /// outcome.
    pub(super) fn search(
        &self,
        bins: Vec<usize>,
        root: Root<'_>,
        start: Instant,
        mut result: MiqpResult,
    ) -> Result<MiqpResult> {
        let prob = self.problem;
        let s = &self.settings;
        let itol = s.integrality_tol;
        let nb = bins.len();
        let Root {
            lo: root_lo,
            hi: root_hi,
            lower,
            upper,
            is_bin,
            propagate,
            rows,
            fixed,
        } = root;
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

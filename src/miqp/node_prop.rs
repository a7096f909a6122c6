//! Bound propagation at a node, before its relaxation is solved.
//!
//! A node fixes some binaries; [`propagate_bounds`] over the (tightened) rows with the root's
//! propagated variable bounds and the node's binary bounds may then prove the node infeasible (a chosen
//! obstacle face that the reachable box cannot satisfy, a one-hot row whose every binary is fixed to 0,
//! a segment whose two ends must lie on opposite faces further apart than one step) or fix further
//! binaries. Both are valid for every integer-feasible point of the node's subtree, so an infeasible
//! verdict prunes the node without a convex solve and the fixings are inherited by its children. On the
//! planner's problems an interior-point solve proves infeasibility only after many iterations, while a
//! few rounds of propagation cost a small fraction of one solve (BENCHMARKS.md, issue 6).
//!
//! [`NodePropagator::completion`] asks whether **dual fixing** settles a node's remaining binaries: a
//! free binary that costs nothing to lower (objective coefficient at least 0, in no quadratic term and
//! no cone) and whose every row either gains from lowering it (its coefficient moves the row's
//! activity away from its finite side) or holds over the whole of the node's box may be set to 0 in
//! some optimal point of the node (from any feasible point, lowering such binaries keeps every row and
//! does not raise the objective). On the planner's disjunctions that is a face binary once another
//! face of its part and step is chosen. When that fixes every binary left, the node's optimum is the
//! convex problem of one assignment, which the search may have solved already (a warm start's). Only
//! then is it used: fixing the slack faces in general changed which binaries the search branched on,
//! and on cold MPC instances it doubled the relaxations (BENCHMARKS.md, issue 6).

use super::problem::{ConeHead, LinearRow, MiqpProblem};
use super::tighten::propagate_bounds;

/// Rounds of propagation per node (each is one pass over the rows).
const NODE_ROUNDS: usize = 4;

/// The data a node's propagation needs: the rows and the root's propagated bounds.
pub(crate) struct NodePropagator<'a> {
    rows: &'a [LinearRow],
    lower: Vec<f64>,
    upper: Vec<f64>,
    is_bin: Vec<bool>,
    bins: Vec<usize>,
    /// Per binary slot, the rows it is in with its coefficient, when it may be lowered at no cost
    /// (`None`: it may not, or [`NodePropagator::with_dual_fixing`] was not called).
    dual: Vec<Option<Vec<(usize, f64)>>>,
}

impl<'a> NodePropagator<'a> {
    /// `lower`/`upper` are the variable bounds valid at the root, `bins[k]` the variable of binary slot
    /// `k`.
    pub(crate) fn new(rows: &'a [LinearRow], lower: &[f64], upper: &[f64], is_bin: &[bool], bins: &[usize]) -> Self {
        NodePropagator {
            rows,
            lower: lower.to_vec(),
            upper: upper.to_vec(),
            is_bin: is_bin.to_vec(),
            bins: bins.to_vec(),
            dual: vec![None; bins.len()],
        }
    }

    /// Enables [`NodePropagator::completion`] for the binaries of `problem` (whose objective and cones
    /// these are; the rows are the propagator's own) that may be lowered at no cost: objective
    /// coefficient at least 0, no quadratic term, in no cone.
    pub(crate) fn with_dual_fixing(mut self, problem: &MiqpProblem) -> Self {
        let n = problem.num_vars();
        let mut free_to_lower = vec![true; n];
        for &(i, j, _) in problem.quadratic() {
            free_to_lower[i] = false;
            free_to_lower[j] = false;
        }
        for cone in problem.cones() {
            if let ConeHead::Var { var, .. } = cone.head {
                free_to_lower[var] = false;
            }
            for &(j, _) in &cone.tail {
                free_to_lower[j] = false;
            }
        }
        let mut slot = vec![usize::MAX; n];
        for (k, &j) in self.bins.iter().enumerate() {
            if free_to_lower[j] && problem.linear()[j] >= 0.0 {
                slot[j] = k;
                self.dual[k] = Some(Vec::new());
            }
        }
        for (r, row) in self.rows.iter().enumerate() {
            for &(j, a) in &row.coeffs {
                if let Some(col) = self.dual.get_mut(slot[j]).and_then(|d| d.as_mut()) {
                    col.push((r, a));
                }
            }
        }
        self
    }

    /// The one assignment the node's binary bounds `lo`/`hi` come to when dual fixing (module docs)
    /// sets every free binary to 0 (a node with none free is its own); `None` when some free binary
    /// may not be lowered. The rows' activity ranges are taken over the root's bounds with the node's
    /// binary bounds (a box holding the point with any of them lowered), so the binaries fixed
    /// together are each justified.
    pub(crate) fn completion(&self, lo: &[f64], hi: &[f64]) -> Option<Vec<f64>> {
        let free: Vec<usize> = (0..self.bins.len()).filter(|&k| lo[k] < hi[k]).collect();
        if free.iter().any(|&k| self.dual[k].is_none() || lo[k] != 0.0) {
            return None;
        }
        if free.is_empty() {
            return Some(hi.to_vec());
        }
        let (mut l, mut u) = (self.lower.clone(), self.upper.clone());
        for (k, &j) in self.bins.iter().enumerate() {
            l[j] = l[j].max(lo[k]);
            u[j] = u[j].min(hi[k]);
        }
        let range = |row: &LinearRow| {
            row.coeffs.iter().fold((0.0, 0.0), |(mn, mx), &(j, a)| {
                if a > 0.0 {
                    (mn + a * l[j], mx + a * u[j])
                } else {
                    (mn + a * u[j], mx + a * l[j])
                }
            })
        };
        let lowerable = |k: usize| {
            self.dual[k].as_ref().is_some_and(|col| {
                col.iter().all(|&(r, a)| {
                    let row = &self.rows[r];
                    // lowering the binary moves the activity by -a: towards the upper side when
                    // a < 0, towards the lower side when a > 0
                    let needs_upper = a < 0.0 && row.upper.is_finite();
                    let needs_lower = a > 0.0 && row.lower.is_finite();
                    if !(needs_upper || needs_lower) {
                        return true;
                    }
                    let (mn, mx) = range(row);
                    (!needs_upper || mx <= row.upper) && (!needs_lower || mn >= row.lower)
                })
            })
        };
        if !free.iter().all(|&k| lowerable(k)) {
            return None;
        }
        let mut out = hi.to_vec();
        for k in free {
            out[k] = 0.0;
        }
        Some(out)
    }

    /// Propagates the node's binary bounds `lo`/`hi` (slot order) through the rows, tightening them in
    /// place; `false` when the node has no integer-feasible point.
    pub(crate) fn apply(&self, lo: &mut [f64], hi: &mut [f64]) -> bool {
        let (mut l, mut u) = (self.lower.clone(), self.upper.clone());
        for (k, &j) in self.bins.iter().enumerate() {
            l[j] = l[j].max(lo[k]);
            u[j] = u[j].min(hi[k]);
            if l[j] > u[j] {
                return false;
            }
        }
        match propagate_bounds(self.rows, &l, &u, &self.is_bin, NODE_ROUNDS) {
            None => false,
            Some((pl, pu)) => {
                for (k, &j) in self.bins.iter().enumerate() {
                    lo[k] = lo[k].max(pl[j]).min(1.0);
                    hi[k] = hi[k].min(pu[j]).max(0.0);
                    if lo[k] > hi[k] {
                        return false;
                    }
                }
                true
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::miqp::problem::test_row as row;
    use crate::miqp::problem::ProblemBuilder;

    #[test]
    fn fixings_propagate_and_contradictions_are_found() {
        // p in [0, 1] (variable 0) and binaries v0, v1, v2 (variables 1-3): p >= 2 v0 (so v0 = 1 would
        // need p >= 2), p + v1 <= 1, and the one-hot row v0 + v1 + v2 = 1
        let rows = vec![
            row(&[(0, 1.0), (1, -2.0)], 0.0, f64::INFINITY),
            row(&[(0, 1.0), (2, 1.0)], f64::NEG_INFINITY, 1.0),
            row(&[(1, 1.0), (2, 1.0), (3, 1.0)], 1.0, 1.0),
        ];
        let is_bin = [false, true, true, true];
        let bins = [1, 2, 3];
        let np = NodePropagator::new(&rows, &[0.0, 0.0, 0.0, 0.0], &[1.0, 1.0, 1.0, 1.0], &is_bin, &bins);
        // the root: v0 is fixed to 0 by its face row
        let (mut lo, mut hi) = (vec![0.0; 3], vec![1.0; 3]);
        assert!(np.apply(&mut lo, &mut hi));
        assert_eq!(hi[0], 0.0);
        // v1 fixed to 0 as well: the one-hot row forces v2 to 1
        let (mut lo, mut hi) = (vec![0.0; 3], vec![1.0, 0.0, 1.0]);
        assert!(np.apply(&mut lo, &mut hi));
        assert_eq!((lo[2], hi[2]), (1.0, 1.0));
        // v1 and v2 fixed to 0: nothing is left for the one-hot row
        let (mut lo, mut hi) = (vec![0.0; 3], vec![1.0, 0.0, 0.0]);
        assert!(!np.apply(&mut lo, &mut hi));
    }

    /// `p` in [0, 3], faces `f1` (p >= 2) and `f2` (p <= 1) of one disjunction, `f1 + f2 >= 1`, and
    /// the objective `(p - 1.6)^2 + cost f2`; `extra` adds rows.
    fn faces(cost: f64, extra: &dyn Fn(&mut ProblemBuilder, [usize; 3])) -> MiqpProblem {
        let mut pb = ProblemBuilder::new(0);
        let p = pb.add_var("p", 0.0, 3.0);
        let f1 = pb.add_binary("f1");
        let f2 = pb.add_binary("f2");
        pb.ge(&[(p, 1.0), (f1, -2.0)], 0.0);
        pb.ge(&[(p, -1.0), (f2, -2.0)], -3.0);
        pb.ge(&[(f1, 1.0), (f2, 1.0)], 1.0);
        pb.quadratic(p, p, 2.0).linear(p, -3.2).constant(2.56).linear(f2, cost);
        extra(&mut pb, [p, f1, f2]);
        pb.build().unwrap()
    }

    fn completion_of(problem: &MiqpProblem, lo: &[f64], hi: &[f64]) -> Option<Vec<f64>> {
        let bins = problem.binaries();
        let is_bin: Vec<bool> = (0..problem.num_vars()).map(|j| problem.is_binary(j)).collect();
        let np = NodePropagator::new(problem.rows(), problem.lower(), problem.upper(), &is_bin, &bins)
            .with_dual_fixing(problem);
        np.completion(lo, hi)
    }

    #[test]
    fn a_chosen_face_completes_its_disjunction_by_dual_fixing() {
        let none = |_: &mut ProblemBuilder, _: [usize; 3]| {};
        let p = faces(0.0, &none);
        // f1 chosen: the cover holds, and lowering f2 only relaxes its face
        assert_eq!(completion_of(&p, &[1.0, 0.0], &[1.0, 1.0]), Some(vec![1.0, 0.0]));
        // nothing chosen: lowering either could break the cover
        assert_eq!(completion_of(&p, &[0.0, 0.0], &[1.0, 1.0]), None);
        // nothing free: the node is its own assignment
        assert_eq!(completion_of(&p, &[1.0, 0.0], &[1.0, 0.0]), Some(vec![1.0, 0.0]));
        // a binary that pays to be lowered (negative cost) is never lowered for free
        assert_eq!(completion_of(&faces(-0.1, &none), &[1.0, 0.0], &[1.0, 1.0]), None);
        // a row that lowering f2 could break (p >= 1.5 - f2 over p in [0, 3]) keeps it free
        let needs = |pb: &mut ProblemBuilder, [p, _, f2]: [usize; 3]| {
            pb.ge(&[(p, 1.0), (f2, 1.0)], 1.5);
        };
        assert_eq!(completion_of(&faces(0.0, &needs), &[1.0, 0.0], &[1.0, 1.0]), None);
        // the same row, redundant over the box once p >= 2 is a bound: f2 may be lowered
        let redundant = |pb: &mut ProblemBuilder, [p, _, f2]: [usize; 3]| {
            pb.ge(&[(p, 1.0), (f2, 1.0)], 1.5);
            pb.bounds(p, 2.0, 3.0);
        };
        assert_eq!(
            completion_of(&faces(0.0, &redundant), &[1.0, 0.0], &[1.0, 1.0]),
            Some(vec![1.0, 0.0])
        );
        // a binary in a cone is not lowered either
        let cone = |pb: &mut ProblemBuilder, [p, _, f2]: [usize; 3]| {
            pb.soc(ConeHead::Constant(5.0), &[(p, 1.0), (f2, 1.0)]);
        };
        assert_eq!(completion_of(&faces(0.0, &cone), &[1.0, 0.0], &[1.0, 1.0]), None);
    }
}

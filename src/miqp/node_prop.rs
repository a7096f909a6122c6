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

use super::problem::LinearRow;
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
        }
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
}

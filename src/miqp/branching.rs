//! Pseudocost branching with strong-branching initialisation.
//!
//! A binary's pseudocost in a direction is the average bound gain per unit its relaxed value was
//! moved when branching that way. The candidate chosen maximises the product of the estimated gains
//! down and up (`max(pc_down f, 1e-6) * max(pc_up (1 - f), 1e-6)`). Candidates never branched on
//! in a direction are first initialised by solving both children (strong branching), at most
//! `Settings::strong_branching` per node and [`STRONG_BUDGET`] per search; a candidate with an infeasible
//! child is chosen at once, since branching on it prunes that child immediately. The averages of the
//! known pseudocosts stand in for the unknown ones.

use super::node_prop::NodePropagator;
use super::relax::{RelaxOutcome, Relaxation};

/// Candidates strong-branched in a whole search.
pub(crate) const STRONG_BUDGET: usize = 100;

/// Pseudocost statistics per binary slot and direction (0 down, 1 up).
pub(crate) struct PseudoCosts {
    sum: [Vec<f64>; 2],
    count: [Vec<u32>; 2],
    strong_left: usize,
    per_node: usize,
}

impl PseudoCosts {
    /// Empty statistics for `nb` binaries, strong-branching at most `per_node` candidates per node.
    pub(crate) fn new(nb: usize, per_node: usize) -> Self {
        PseudoCosts {
            sum: [vec![0.0; nb], vec![0.0; nb]],
            count: [vec![0; nb], vec![0; nb]],
            strong_left: STRONG_BUDGET,
            per_node,
        }
    }

    /// Records that moving slot `k` by `dist` (up or down) raised the bound by `gain`.
    pub(crate) fn record(&mut self, k: usize, up: bool, dist: f64, gain: f64) {
        if dist > 1e-9 && gain.is_finite() {
            let d = usize::from(up);
            self.sum[d][k] += gain.max(0.0) / dist;
            self.count[d][k] += 1;
        }
    }

    fn average(&self, d: usize) -> f64 {
        let (s, c) = self.sum[d]
            .iter()
            .zip(&self.count[d])
            .fold((0.0, 0u32), |(s, c), (&a, &b)| (s + a, c + b));
        if c > 0 {
            s / f64::from(c)
        } else {
            1.0
        }
    }

    fn get(&self, d: usize, k: usize, fallback: f64) -> f64 {
        if self.count[d][k] > 0 {
            self.sum[d][k] / f64::from(self.count[d][k])
        } else {
            fallback
        }
    }

    /// Chooses the branching slot among `cands` (non-empty) at a node with binary bounds `lo`/`hi`,
    /// relaxed binary values `bx` and bound `bound`, strong-branching untried candidates on `relax`
    /// (a child that `prop` proves infeasible needs no solve).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn select(
        &mut self,
        cands: &[usize],
        bx: &[f64],
        lo: &[f64],
        hi: &[f64],
        bound: f64,
        relax: &mut Relaxation,
        prop: Option<&NodePropagator>,
    ) -> usize {
        let frac = |k: usize| (bx[k] - bx[k].round()).abs();
        let mut order = cands.to_vec();
        order.sort_by(|&a, &b| frac(b).total_cmp(&frac(a)));
        let mut evaluated = 0;
        for &k in &order {
            if evaluated >= self.per_node || self.strong_left == 0 {
                break;
            }
            if self.count[0][k] > 0 && self.count[1][k] > 0 {
                continue;
            }
            evaluated += 1;
            self.strong_left -= 1;
            let f = bx[k].clamp(0.0, 1.0);
            for up in [false, true] {
                let (mut l, mut h) = (lo.to_vec(), hi.to_vec());
                if up {
                    l[k] = 1.0;
                } else {
                    h[k] = 0.0;
                }
                let dist = if up { 1.0 - f } else { f };
                if prop.is_some_and(|p| !p.apply(&mut l, &mut h)) {
                    return k; // an infeasible child, found without a solve
                }
                match relax.solve(&l, &h) {
                    RelaxOutcome::Solved { bound: b, .. } => self.record(k, up, dist, b - bound),
                    // an infeasible child: branching here prunes it at once
                    RelaxOutcome::Infeasible => return k,
                    _ => {}
                }
            }
        }
        let (avg_down, avg_up) = (self.average(0), self.average(1));
        let score = |k: usize| {
            let f = bx[k].clamp(0.0, 1.0);
            let down = (self.get(0, k, avg_down) * f).max(1e-6);
            let up = (self.get(1, k, avg_up) * (1.0 - f)).max(1e-6);
            down * up
        };
        *cands
            .iter()
            .max_by(|&&a, &&b| {
                score(a)
                    .total_cmp(&score(b))
                    .then(frac(a).total_cmp(&frac(b)))
                    .then(b.cmp(&a))
            })
            .unwrap_or(&cands[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_average_gains_per_unit() {
        let mut pc = PseudoCosts::new(2, 8);
        pc.record(0, true, 0.5, 1.0);
        pc.record(0, true, 0.25, 1.0);
        pc.record(1, false, 0.0, 5.0); // no distance: ignored
        pc.record(1, false, 0.5, -1.0); // negative gains count as 0
        assert_eq!(pc.get(1, 0, 9.0), 3.0); // (2 + 4) / 2
        assert_eq!(pc.get(0, 1, 9.0), 0.0);
        assert_eq!(pc.get(0, 0, 9.0), 9.0);
        assert_eq!(pc.average(1), 3.0);
    }
}

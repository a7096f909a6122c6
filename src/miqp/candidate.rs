//! Candidate points of branch and bound and the incumbent they may become: the feasibility check on
//! the original problem, polishing by a convex solve with the binaries fixed, the repaired rounding of
//! a relaxed point, and the pruning threshold.
//!
//! Every incumbent is a point whose binaries are exactly 0 or 1 and whose scaled violation of the
//! original (untightened) constraints is at most `feasibility_tol`; its objective is evaluated on the
//! original data. A candidate not below `Settings::cutoff` is not accepted.

use super::heuristic::Repair;
use super::problem::MiqpProblem;
use super::relax::{RelaxOutcome, Relaxation};
use super::settings::Settings;

/// The best feasible point found so far.
pub(crate) struct Incumbent {
    /// The point (binaries exactly 0 or 1).
    pub(crate) x: Vec<f64>,
    /// Its objective on the original data.
    pub(crate) f: f64,
}

/// A relaxed point's repaired rounding (continuous part kept, no convex solve).
pub(crate) struct Repaired {
    /// The repaired binary values, in slot order.
    pub(crate) vals: Vec<f64>,
    /// The rows repair could not satisfy (empty when every row holds).
    pub(crate) still_bad: Vec<usize>,
    /// The relaxed point with its binaries replaced by `vals`.
    pub(crate) x: Vec<f64>,
}

/// Judges the candidate points of one search and keeps the incumbent.
pub(crate) struct Candidates<'a> {
    /// The problem (original, untightened rows).
    pub(crate) prob: &'a MiqpProblem,
    /// The search's settings.
    pub(crate) s: &'a Settings,
    /// `bins[k]` is the variable of binary slot `k`.
    pub(crate) bins: &'a [usize],
    /// The incumbent, if any.
    pub(crate) best: Option<Incumbent>,
    /// The outcomes of the convex problems solved with every binary fixed, by assignment
    /// ([`fixed_binaries`]): a node whose bounds fix every binary to one of them has that outcome
    /// ([`Candidates::known`]), and a candidate with that assignment is not polished again.
    fixed: Vec<(Vec<f64>, RelaxOutcome)>,
}

/// The binaries' values [`Candidates::fixed_solve`] fixes for `vals`: each rounded into `{0, 1}`.
pub(crate) fn fixed_binaries(vals: &[f64]) -> Vec<f64> {
    vals.iter().map(|v| v.round().clamp(0.0, 1.0)).collect()
}

/// The point of a fixed-binary solve's outcome, if it was solved.
pub(crate) fn fixed_point(outcome: RelaxOutcome) -> Option<Vec<f64>> {
    match outcome {
        RelaxOutcome::Solved { x, .. } => Some(x),
        _ => None,
    }
}

impl<'a> Candidates<'a> {
    /// No incumbent yet.
    pub(crate) fn new(prob: &'a MiqpProblem, s: &'a Settings, bins: &'a [usize]) -> Self {
        Candidates {
            prob,
            s,
            bins,
            best: None,
            fixed: Vec::new(),
        }
    }

    /// Records the outcome of the convex problem with every binary fixed to `fix` (slot order, each 0
    /// or 1).
    pub(crate) fn remember(&mut self, fix: Vec<f64>, outcome: &RelaxOutcome) {
        if !self.fixed.iter().any(|(f, _)| *f == fix) {
            self.fixed.push((fix, outcome.clone()));
        }
    }

    /// Whether any convex problem with every binary fixed was recorded ([`Candidates::remember`]).
    pub(crate) fn any_known(&self) -> bool {
        !self.fixed.is_empty()
    }

    /// The recorded outcome of the convex problem of the node with binary bounds `lo`/`hi`, when
    /// those fix every binary to an assignment solved already ([`Candidates::remember`]).
    pub(crate) fn known(&self, lo: &[f64], hi: &[f64]) -> Option<RelaxOutcome> {
        if lo != hi {
            return None;
        }
        self.fixed
            .iter()
            .find(|(f, _)| f.as_slice() == lo)
            .map(|(_, o)| o.clone())
    }

    /// Fixes every binary to `vals` (rounded, [`fixed_binaries`]) and solves the convex problem, unless
    /// that assignment was solved already ([`Candidates::remember`]); the point, if it has one.
    pub(crate) fn fixed_solve(&mut self, vals: &[f64], relax: &mut Relaxation) -> Option<Vec<f64>> {
        let fix = fixed_binaries(vals);
        let outcome = match self.known(&fix, &fix) {
            Some(o) => o,
            None => {
                let o = relax.solve(&fix, &fix);
                self.remember(fix, &o);
                o
            }
        };
        fixed_point(outcome)
    }

    /// `f` less the gaps, `f - max(abs_gap, rel_gap |f|)`: a bound at least this closes a node whose
    /// best known point costs `f`.
    pub(crate) fn gap_cutoff(&self, f: f64) -> f64 {
        f - self.s.abs_gap.max(self.s.rel_gap * f.abs())
    }

    /// The pruning threshold: the incumbent's objective or the caller's cutoff, less the gaps.
    pub(crate) fn prune_at(&self) -> Option<f64> {
        match (self.best.as_ref().map(|i| i.f), self.s.cutoff) {
            (Some(f), Some(c)) => Some(self.gap_cutoff(f.min(c))),
            (Some(f), None) | (None, Some(f)) => Some(self.gap_cutoff(f)),
            (None, None) => None,
        }
    }

    /// The threshold a node's relaxation may stop early at ([`Relaxation::solve_below`]): the pruning
    /// threshold, when [`Settings::early_termination`] is on.
    pub(crate) fn early_stop_at(&self) -> Option<f64> {
        self.prune_at().filter(|_| self.s.early_termination)
    }

    /// Accepts a candidate point (binaries snapped) if feasible and better; returns its objective when
    /// it is feasible and below the cutoff.
    pub(crate) fn consider(&mut self, x: &[f64]) -> Option<f64> {
        let (prob, s) = (self.prob, self.s);
        let mut xs = x.to_vec();
        for &j in self.bins {
            if (xs[j] - xs[j].round()).abs() > s.integrality_tol {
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
        if self.best.as_ref().is_none_or(|i| f < i.f) {
            self.best = Some(Incumbent { x: xs, f });
        }
        Some(f)
    }

    /// A candidate with binaries within `integrality_tol` of integral: when it would improve the
    /// incumbent (or fails the check only because snapping moved big-M rows), it is polished by solving
    /// the convex problem with its binaries fixed, so incumbents carry the convex solver's accuracy
    /// rather than the integrality tolerance's. Returns whether the candidate is settled (accepted, or
    /// feasible but not better).
    ///
    /// `polish: false` is for a node's own integral relaxation (already the optimum of the convex
    /// problem with those binaries) and for a repaired point within the gaps of the node's bound
    /// (which closes the node): a feasible snapped point is then accepted as it is.
    pub(crate) fn try_candidate(&mut self, x: &[f64], relax: &mut Relaxation, polish: bool) -> bool {
        let (prob, s) = (self.prob, self.s);
        let mut xs = x.to_vec();
        let mut bvals = Vec::with_capacity(self.bins.len());
        for &j in self.bins {
            if (xs[j] - xs[j].round()).abs() > s.integrality_tol {
                return false;
            }
            xs[j] = xs[j].round();
            bvals.push(xs[j]);
        }
        let f = prob.objective(&xs);
        let feasible = prob.max_violation(&xs) <= s.feasibility_tol;
        if feasible && (self.best.as_ref().is_some_and(|i| f >= i.f) || s.cutoff.is_some_and(|c| f >= c)) {
            return true;
        }
        if feasible && !polish {
            return self.consider(&xs).is_some();
        }
        if let Some(xf) = self.fixed_solve(&bvals, relax) {
            if self.consider(&xf).is_some() {
                return true;
            }
        }
        self.consider(&xs).is_some()
    }

    /// Repair rounding of the relaxed point `x` within the binary bounds `lo`/`hi`, with the continuous
    /// part fixed (no convex solve).
    pub(crate) fn repair_rounding(&self, repair: &Repair, x: &[f64], lo: &[f64], hi: &[f64]) -> Repaired {
        let (vals, still_bad) = repair.run(self.prob.rows(), x, self.bins, lo, hi, 0.1 * self.s.feasibility_tol);
        let mut xr = x.to_vec();
        for (k, &j) in self.bins.iter().enumerate() {
            xr[j] = vals[k];
        }
        Repaired { vals, still_bad, x: xr }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::miqp::problem::ProblemBuilder;
    use crate::miqp::settings::SettingsBuilder;

    #[test]
    fn only_feasible_integral_points_below_the_cutoff_become_incumbents() {
        // min (x - 1)^2 + b  s.t.  x <= 2 b
        let mut pb = ProblemBuilder::new(0);
        let x = pb.add_var("x", 0.0, 2.0);
        let b = pb.add_binary("b");
        pb.quadratic(x, x, 2.0).linear(x, -2.0).constant(1.0).linear(b, 1.0);
        pb.le(&[(x, 1.0), (b, -2.0)], 0.0);
        let p = pb.build().unwrap();
        let bins = p.binaries();
        let s = SettingsBuilder::new().cutoff(1.5).build().unwrap();
        let mut c = Candidates::new(&p, &s, &bins);
        assert_eq!(c.prune_at(), Some(c.gap_cutoff(1.5)));
        let point = |xv: f64, bv: f64| {
            let mut v = vec![0.0; p.num_vars()];
            (v[x], v[b]) = (xv, bv);
            v
        };
        assert_eq!(c.consider(&point(0.5, 0.5)), None, "fractional binary");
        assert_eq!(c.consider(&point(1.0, 0.0)), None, "x <= 2 b violated");
        assert_eq!(c.consider(&point(2.0, 1.0)), None, "cost 2 is not below the cutoff 1.5");
        assert!(c.best.is_none());
        assert_eq!(c.consider(&point(0.0, 0.0)), Some(1.0));
        // as good but not better: feasible, yet the incumbent stays
        assert_eq!(c.consider(&point(1.0, 1.0)), Some(1.0));
        assert_eq!(c.best.as_ref().map(|i| i.x[b]), Some(0.0));
        assert_eq!(c.prune_at(), Some(c.gap_cutoff(1.0)));
    }
}

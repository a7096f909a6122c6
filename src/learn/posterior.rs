//! Posterior summaries: per-parameter moments, quantiles and convergence diagnostics, the
//! truncated-normal summary the planner consumes, and the warnings a user must see.

use serde::{Deserialize, Serialize};

use super::diagnostics::{ess_bulk, ess_tail, quantile_sorted, rhat};

/// Draws of named parameters in physical units: `chains[c][i][k]` is parameter `k` of draw `i` of chain `c`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Draws {
    /// Parameter names, in order.
    pub names: Vec<String>,
    /// Per chain, per draw, per parameter.
    pub chains: Vec<Vec<Vec<f64>>>,
}

impl Draws {
    /// Every draw of parameter `k`, per chain.
    pub fn param(&self, k: usize) -> Vec<Vec<f64>> {
        self.chains.iter().map(|c| c.iter().map(|d| d[k]).collect()).collect()
    }

    /// Total number of draws over all chains.
    pub fn len(&self) -> usize {
        self.chains.iter().map(|c| c.len()).sum()
    }

    /// Whether there are no draws.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A truncated normal `N(mean, sd)` on `[lower, upper]`, moment-matched to a marginal posterior.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TruncatedNormalSummary {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub sd: f64,
    /// `[lower, upper]`: the prior's support (`null` for an infinite bound).
    pub bounds: [Option<f64>; 2],
}

/// Summary of one parameter's marginal posterior.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParamSummary {
    /// Parameter name (as under `priors:` in the object file).
    pub name: String,
    /// Posterior mean.
    pub mean: f64,
    /// Posterior standard deviation.
    pub sd: f64,
    /// 5 % quantile.
    pub q05: f64,
    /// Median.
    pub q50: f64,
    /// 95 % quantile.
    pub q95: f64,
    /// Rank-normalised split R-hat (`NaN` for a single chain).
    pub rhat: f64,
    /// Bulk effective sample size.
    pub ess_bulk: f64,
    /// Tail effective sample size.
    pub ess_tail: f64,
    /// The truncated normal the planner uses.
    pub truncated_normal: TruncatedNormalSummary,
}

/// Summarise every parameter; `bounds[k]` is parameter `k`'s prior support.
pub fn summarize(draws: &Draws, bounds: &[(f64, f64)]) -> Vec<ParamSummary> {
    (0..draws.names.len())
        .map(|k| {
            let per_chain = draws.param(k);
            let refs: Vec<&[f64]> = per_chain.iter().map(|c| c.as_slice()).collect();
            let mut all: Vec<f64> = per_chain.concat();
            let n = all.len() as f64;
            let mean = all.iter().sum::<f64>() / n;
            let sd = (all.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
            all.sort_by(f64::total_cmp);
            let (lo, hi) = bounds.get(k).copied().unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
            let finite = |v: f64| v.is_finite().then_some(v);
            ParamSummary {
                name: draws.names[k].clone(),
                mean,
                sd,
                q05: quantile_sorted(&all, 0.05),
                q50: quantile_sorted(&all, 0.5),
                q95: quantile_sorted(&all, 0.95),
                rhat: rhat(&refs),
                ess_bulk: ess_bulk(&refs),
                ess_tail: ess_tail(&refs),
                truncated_normal: TruncatedNormalSummary {
                    mean,
                    sd: sd.max(1e-12),
                    bounds: [finite(lo), finite(hi)],
                },
            }
        })
        .collect()
}

/// Thresholds of the convergence warnings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WarningLimits {
    /// Warn when R-hat exceeds this; default 1.01.
    pub max_rhat: f64,
    /// Warn when bulk or tail ESS is below this; default 400.
    pub min_ess: f64,
    /// Warn when more than this fraction of draws lies within 0.1 % of the bound's range from a finite
    /// bound; default 0.05.
    pub max_at_bound: f64,
}

impl Default for WarningLimits {
    fn default() -> Self {
        Self {
            max_rhat: 1.01,
            min_ess: 400.0,
            max_at_bound: 0.05,
        }
    }
}

/// The warnings a run deserves: R-hat too high, ESS too low, divergences, draws piling up at a bound.
pub fn warnings(
    summary: &[ParamSummary],
    draws: &Draws,
    bounds: &[(f64, f64)],
    divergences: usize,
    limits: &WarningLimits,
) -> Vec<String> {
    let mut out = Vec::new();
    for (k, p) in summary.iter().enumerate() {
        if p.rhat.is_nan() && draws.chains.len() > 1 || p.rhat > limits.max_rhat {
            out.push(format!(
                "{}: R-hat {:.4} > {} (chains disagree: sample longer)",
                p.name, p.rhat, limits.max_rhat
            ));
        }
        let ess = p.ess_bulk.min(p.ess_tail);
        if ess.is_nan() || ess < limits.min_ess {
            out.push(format!(
                "{}: effective sample size {:.0} < {} (sample longer)",
                p.name, ess, limits.min_ess
            ));
        }
        let (lo, hi) = bounds.get(k).copied().unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        let all: Vec<f64> = draws.param(k).concat();
        let width = if lo.is_finite() && hi.is_finite() {
            hi - lo
        } else {
            p.sd.max(1e-12) * 100.0
        };
        let near = |b: f64| {
            b.is_finite()
                && all.iter().filter(|&&x| (x - b).abs() <= 1e-3 * width).count() as f64
                    > limits.max_at_bound * all.len() as f64
        };
        for (b, side) in [(lo, "lower"), (hi, "upper")] {
            if near(b) {
                out.push(format!(
                    "{}: draws pile up at the {side} bound {b} (the prior bound may be too tight)",
                    p.name
                ));
            }
        }
    }
    if divergences > 0 {
        out.push(format!(
            "{divergences} divergent transitions (the posterior may be biased; consider reparametrising)"
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn draws(f: impl Fn(usize, usize) -> f64) -> Draws {
        Draws {
            names: vec!["a".into()],
            chains: (0..4).map(|c| (0..500).map(|i| vec![f(c, i)]).collect()).collect(),
        }
    }

    #[test]
    fn summary_of_a_known_sample() {
        // a deterministic, well-mixed sample of the uniform distribution on [0, 1)
        let d = draws(|c, i| ((i * 4 + c) as f64 * 0.618_033_988_75).fract());
        let s = summarize(&d, &[(0.0, 1.0)]);
        assert!((s[0].mean - 0.5).abs() < 0.01 && (s[0].sd - (1.0f64 / 12.0).sqrt()).abs() < 0.01);
        assert!((s[0].q05 - 0.05).abs() < 0.01 && (s[0].q95 - 0.95).abs() < 0.01);
        assert!(s[0].rhat < 1.01);
        assert_eq!(s[0].truncated_normal.bounds, [Some(0.0), Some(1.0)]);
        assert!(warnings(&s, &d, &[(0.0, 1.0)], 0, &WarningLimits::default()).is_empty());
    }

    #[test]
    fn warns_about_disagreeing_chains_bounds_and_divergences() {
        let d = draws(|c, i| if c == 0 { 0.0 } else { 0.5 + 0.001 * (i % 7) as f64 });
        let s = summarize(&d, &[(0.0, 1.0)]);
        let w = warnings(&s, &d, &[(0.0, 1.0)], 3, &WarningLimits::default());
        assert!(w.iter().any(|m| m.contains("R-hat")), "{w:?}");
        assert!(w.iter().any(|m| m.contains("lower bound")), "{w:?}");
        assert!(w.iter().any(|m| m.contains("3 divergent")), "{w:?}");
    }
}

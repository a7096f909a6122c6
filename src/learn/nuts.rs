//! The No-U-Turn Sampler: Stan's multinomial NUTS with the generalised no-U-turn criterion
//! (including the checks across merged subtrees), a diagonal or dense mass matrix ([`MassMatrix`],
//! see [`super::metric`]) and a dual-averaging step size. Warm-up (see `super::adapt`): a diagonal
//! metric from draws and gradients on nuts-rs' schedule of overlapping windows, with a final window
//! that adapts only the step size; a dense metric on Stan's windows (covariance of each window's draws).
//!
//! The sampler sees only a [`LogDensity`]: an unnormalised log density over `R^n` that writes its
//! gradient into a caller's buffer. Adaptation state ([`Adaptation`]) can be handed to a later run so
//! that re-learning with new data starts from the previous step size and mass matrix.
//!
//! This file holds the settings, the results and the chain driver; one transition (leapfrog, tree
//! building, the U-turn checks) is in the child module `tree`, the warm-up loops in `warmup`.

mod tree;
mod warmup;

use std::sync::atomic::{AtomicUsize, Ordering};

use rand::{Rng, SeedableRng};

pub use super::metric::MassMatrix;
use super::metric::Metric;
use tree::{Sampler, State};
use warmup::{warm_up_diag, warm_up_stan};

/// An unnormalised log density over `R^dim` with its gradient.
pub trait LogDensity {
    /// Number of coordinates.
    fn dim(&self) -> usize;
    /// The log density at `x`; writes the gradient into `grad` (length `dim`). A non-finite value
    /// means "outside the support" and is treated as a divergence by the sampler.
    fn logp(&mut self, x: &[f64], grad: &mut [f64]) -> f64;
}

/// Settings of one NUTS run (per chain).
#[derive(Debug, Clone, PartialEq)]
pub struct NutsSettings {
    /// Warm-up (tuning) iterations; default 1000.
    pub tune: usize,
    /// Kept draws; default 1000.
    pub draws: usize,
    /// Maximum tree depth (at most `2^max_depth - 1` leapfrog steps); default 10.
    pub max_depth: u32,
    /// Target mean acceptance statistic of the step-size adaptation; default 0.8.
    pub target_accept: f64,
    /// An energy error above this is a divergence; default 1000.
    pub max_energy_error: f64,
    /// Initial points are drawn uniformly within `init_radius` of `init_center` in every coordinate;
    /// default 2 (as Stan).
    pub init_radius: f64,
    /// Centre of the initial points; default `None`, the origin (as Stan). PyMC's default starts at
    /// the prior's centre with a jitter of 1.
    pub init_center: Option<Vec<f64>>,
    /// Random seed; chain `c` uses a stream derived from `(seed, c)`.
    pub seed: u64,
    /// Kind of mass matrix adapted in warm-up; default diagonal.
    pub mass_matrix: MassMatrix,
}

impl Default for NutsSettings {
    fn default() -> Self {
        Self {
            tune: 1000,
            draws: 1000,
            max_depth: 10,
            target_accept: 0.8,
            max_energy_error: 1000.0,
            init_radius: 2.0,
            init_center: None,
            seed: 0,
            mass_matrix: MassMatrix::Diag,
        }
    }
}

/// Step size and inverse mass matrix, the state of adaptation.
#[derive(Debug, Clone, PartialEq)]
pub struct Adaptation {
    /// Leapfrog step size.
    pub step_size: f64,
    /// Diagonal of the inverse mass matrix (posterior variance estimates).
    pub inv_mass: Vec<f64>,
    /// The full inverse mass matrix (posterior covariance estimate), row-major `dim x dim`, when the
    /// mass matrix is dense; `None` for a diagonal one.
    pub dense_inv_mass: Option<Vec<f64>>,
}

/// What one chain produced.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainDraws {
    /// Number of coordinates.
    pub dim: usize,
    /// Kept draws, row-major: draw `i` is `positions[i * dim..(i + 1) * dim]` (unconstrained space).
    pub positions: Vec<f64>,
    /// Log density of each kept draw.
    pub lp: Vec<f64>,
    /// Whether each kept draw's trajectory diverged.
    pub diverging: Vec<bool>,
    /// Tree depth of each kept draw.
    pub depth: Vec<u32>,
    /// Mean acceptance statistic of each kept draw.
    pub accept: Vec<f64>,
    /// Divergences during warm-up.
    pub tune_divergences: usize,
    /// Gradient evaluations, warm-up included.
    pub gradient_evals: u64,
    /// Adaptation at the end of warm-up.
    pub adaptation: Adaptation,
}

/// Why a chain could not run.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum NutsError {
    /// No initial point with a finite log density and gradient was found.
    #[error("no initial point with a finite log density was found in {tries} tries")]
    NoInitialPoint {
        /// Points tried.
        tries: usize,
    },
    /// The settings are unusable.
    #[error("invalid NUTS setting `{name}`: {reason}")]
    Settings {
        /// The setting.
        name: &'static str,
        /// Why.
        reason: String,
    },
}

/// Run one chain: warm-up, then `settings.draws` kept draws. `warm` starts adaptation from an earlier
/// run's step size and mass matrix; `init` overrides the random initial point.
///
/// `progress`, when given, is incremented once per iteration (warm-up and draws), for progress bars.
pub fn sample_chain<D: LogDensity>(
    density: &mut D,
    settings: &NutsSettings,
    chain: usize,
    init: Option<&[f64]>,
    warm: Option<&Adaptation>,
    progress: Option<&AtomicUsize>,
) -> Result<ChainDraws, NutsError> {
    let tick = || {
        if let Some(p) = progress {
            p.fetch_add(1, Ordering::Relaxed);
        }
    };
    validate(settings)?;
    let dim = density.dim();
    let seed = settings
        .seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(chain as u64 * 0xD1B5_4A32_D192_ED03 + 1);
    let mut sampler = Sampler {
        density,
        metric: initial_metric(settings.mass_matrix, dim, warm),
        eps: warm.map(|w| w.step_size).unwrap_or(1.0),
        max_energy_error: settings.max_energy_error,
        n_grad: 0,
        rng: rand::rngs::StdRng::seed_from_u64(seed),
    };
    let mut cur = State {
        q: vec![0.0; dim],
        p: vec![0.0; dim],
        grad: vec![0.0; dim],
        lp: f64::NEG_INFINITY,
    };
    let tries = 100;
    let mut found = false;
    for t in 0..tries {
        match (init, t) {
            (Some(x), 0) if x.len() == dim => cur.q.copy_from_slice(x),
            _ => {
                for (k, q) in cur.q.iter_mut().enumerate() {
                    let c = settings
                        .init_center
                        .as_ref()
                        .and_then(|c| c.get(k))
                        .copied()
                        .unwrap_or(0.0);
                    *q = c + sampler.rng.random_range(-settings.init_radius..=settings.init_radius);
                }
            }
        }
        sampler.eval(&mut cur);
        if cur.lp.is_finite() {
            found = true;
            break;
        }
    }
    if !found {
        return Err(NutsError::NoInitialPoint { tries });
    }
    let tune_divergences = match settings.mass_matrix {
        MassMatrix::Diag => warm_up_diag(&mut sampler, &mut cur, settings, warm.is_some(), &tick),
        MassMatrix::Dense => warm_up_stan(&mut sampler, &mut cur, settings, warm.is_some(), &tick),
    };
    let mut out = ChainDraws {
        dim,
        positions: Vec::with_capacity(settings.draws * dim),
        lp: Vec::with_capacity(settings.draws),
        diverging: Vec::with_capacity(settings.draws),
        depth: Vec::with_capacity(settings.draws),
        accept: Vec::with_capacity(settings.draws),
        tune_divergences,
        gradient_evals: 0,
        adaptation: Adaptation {
            step_size: sampler.eps,
            inv_mass: sampler.metric.diagonal(),
            dense_inv_mass: match &sampler.metric {
                Metric::Dense { cov, .. } => Some(cov.clone()),
                Metric::Diag(_) => None,
            },
        },
    };
    for _ in 0..settings.draws {
        tick();
        let t = sampler.transition(&mut cur, settings.max_depth);
        out.positions.extend_from_slice(&cur.q);
        out.lp.push(cur.lp);
        out.diverging.push(t.diverged);
        out.depth.push(t.depth);
        out.accept.push(t.accept);
    }
    out.gradient_evals = sampler.n_grad;
    Ok(out)
}

/// Run `chains` chains in parallel threads, each on its own clone of `density`; `progress` counts
/// the iterations of all chains together.
pub fn sample_chains<D: LogDensity + Clone + Send>(
    density: &D,
    settings: &NutsSettings,
    chains: usize,
    warm: Option<&Adaptation>,
    progress: Option<&AtomicUsize>,
) -> Result<Vec<ChainDraws>, NutsError> {
    validate(settings)?;
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..chains)
            .map(|c| {
                let mut d = density.clone();
                scope.spawn(move || sample_chain(&mut d, settings, c, None, warm, progress))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join().unwrap_or(Err(NutsError::Settings {
                    name: "chains",
                    reason: "a chain thread panicked".into(),
                }))
            })
            .collect()
    })
}

/// The metric a chain starts from: the identity, or a warm start's matrix (a dense warm start
/// narrowed to its diagonal for a diagonal run, a diagonal one widened for a dense run).
fn initial_metric(kind: MassMatrix, dim: usize, warm: Option<&Adaptation>) -> Metric {
    let diag = warm
        .filter(|w| w.inv_mass.len() == dim)
        .map(|w| w.inv_mass.clone())
        .unwrap_or_else(|| vec![1.0; dim]);
    match kind {
        MassMatrix::Diag => Metric::Diag(diag),
        MassMatrix::Dense => {
            let full = warm
                .and_then(|w| w.dense_inv_mass.clone())
                .filter(|c| c.len() == dim * dim);
            let from_diag = || {
                let mut c = vec![0.0; dim * dim];
                for (i, d) in diag.iter().enumerate() {
                    c[i * dim + i] = *d;
                }
                c
            };
            full.and_then(Metric::dense)
                .or_else(|| Metric::dense(from_diag()))
                .unwrap_or_else(|| Metric::Diag(diag.clone()))
        }
    }
}

fn validate(s: &NutsSettings) -> Result<(), NutsError> {
    let bad = |name, reason: &str| {
        Err(NutsError::Settings {
            name,
            reason: reason.to_string(),
        })
    };
    if !(s.target_accept > 0.0 && s.target_accept < 1.0) {
        return bad("target_accept", "must lie strictly between 0 and 1");
    }
    if s.max_depth == 0 || s.max_depth > 20 {
        return bad("max_depth", "must be between 1 and 20");
    }
    if s.max_energy_error.is_nan() || s.max_energy_error <= 0.0 {
        return bad("max_energy_error", "must be positive");
    }
    if !(s.init_radius > 0.0 && s.init_radius.is_finite()) {
        return bad("init_radius", "must be positive and finite");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::diagnostics::{ess_bulk, rhat};

    /// An anisotropic Gaussian with means `mu` and sds `sd`.
    #[derive(Clone)]
    struct Gauss {
        mu: Vec<f64>,
        sd: Vec<f64>,
    }

    impl LogDensity for Gauss {
        fn dim(&self) -> usize {
            self.mu.len()
        }
        fn logp(&mut self, x: &[f64], grad: &mut [f64]) -> f64 {
            let mut lp = 0.0;
            for k in 0..x.len() {
                let z = (x[k] - self.mu[k]) / self.sd[k];
                lp -= 0.5 * z * z;
                grad[k] = -z / self.sd[k];
            }
            lp
        }
    }

    #[test]
    fn recovers_gaussian_moments_within_mcse() {
        let g = Gauss {
            mu: vec![1.0, -3.0, 10.0, 0.0],
            sd: vec![0.01, 1.0, 5.0, 100.0],
        };
        let settings = NutsSettings {
            tune: 1000,
            draws: 1000,
            seed: 7,
            ..Default::default()
        };
        let chains = sample_chains(&g, &settings, 4, None, None).unwrap();
        for k in 0..4 {
            let per_chain: Vec<Vec<f64>> = chains
                .iter()
                .map(|c| c.positions.iter().skip(k).step_by(4).copied().collect())
                .collect();
            let refs: Vec<&[f64]> = per_chain.iter().map(|c| c.as_slice()).collect();
            let all: Vec<f64> = per_chain.concat();
            let mean = all.iter().sum::<f64>() / all.len() as f64;
            let var = all.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (all.len() - 1) as f64;
            let ess = ess_bulk(&refs);
            assert!(rhat(&refs) < 1.01, "rhat {}", rhat(&refs));
            assert!(ess > 1000.0, "ess {ess}");
            // 4.5 Monte Carlo standard errors: a false alarm about once in 150,000 checks
            let mcse = g.sd[k] / ess.sqrt();
            assert!(
                (mean - g.mu[k]).abs() < 4.5 * mcse,
                "dim {k}: mean {mean} vs {} (mcse {mcse})",
                g.mu[k]
            );
            // the variance of a normal sample has sd ~ var * sqrt(2 / ess)
            let rel = (var / (g.sd[k] * g.sd[k]) - 1.0).abs();
            assert!(rel < 4.5 * (2.0 / ess).sqrt(), "dim {k}: var ratio off by {rel}");
        }
        let divergences: usize = chains.iter().map(|c| c.diverging.iter().filter(|&&d| d).count()).sum();
        assert_eq!(divergences, 0);
    }

    #[test]
    fn same_seed_same_draws_and_warm_start_skips_search() {
        let g = Gauss {
            mu: vec![0.0, 2.0],
            sd: vec![1.0, 3.0],
        };
        let s = NutsSettings {
            tune: 200,
            draws: 100,
            seed: 3,
            ..Default::default()
        };
        let a = sample_chains(&g, &s, 2, None, None).unwrap();
        let b = sample_chains(&g, &s, 2, None, None).unwrap();
        assert_eq!(a, b);
        let warm = a[0].adaptation.clone();
        assert!((warm.inv_mass[1] / 9.0 - 1.0).abs() < 0.5, "{warm:?}");
        let c = sample_chains(&g, &NutsSettings { tune: 50, ..s.clone() }, 2, Some(&warm), None).unwrap();
        assert_eq!(c[0].positions.len(), 200);
    }

    #[test]
    fn nowhere_finite_density_is_an_error() {
        #[derive(Clone)]
        struct Nothing;
        impl LogDensity for Nothing {
            fn dim(&self) -> usize {
                2
            }
            fn logp(&mut self, _: &[f64], _: &mut [f64]) -> f64 {
                f64::NEG_INFINITY
            }
        }
        let r = sample_chains(&Nothing, &NutsSettings::default(), 1, None, None);
        assert_eq!(r.unwrap_err(), NutsError::NoInitialPoint { tries: 100 });
        let bad = NutsSettings {
            target_accept: 1.5,
            ..Default::default()
        };
        assert!(matches!(
            sample_chains(&Nothing, &bad, 1, None, None),
            Err(NutsError::Settings {
                name: "target_accept",
                ..
            })
        ));
    }
}

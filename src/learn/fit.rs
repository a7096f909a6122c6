//! Fitting a compiled model to prepared trials: NUTS over the model's log-density in the
//! unconstrained space, chains in parallel, draws returned in physical units with their summary,
//! diagnostics and warnings. [`OnlineLearner`] keeps the sufficient statistics so new rows can be
//! added and the posterior re-sampled, warm-started from the previous adaptation.

use std::sync::atomic::AtomicUsize;
use std::time::Instant;

use super::nuts::{sample_chains, Adaptation, ChainDraws, LogDensity, MassMatrix, NutsError, NutsSettings};
use super::posterior::{summarize, warnings, Draws, ParamSummary, WarningLimits};
use crate::data::PreparedTrial;
use crate::model::{rows_from_trials, CompiledModel, Density, EvalPath, ModelError};

/// Errors of learning.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// The model or the data are unusable.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The sampler could not run.
    #[error(transparent)]
    Nuts(#[from] NutsError),
    /// A setting is out of range.
    #[error("learning setting `{name}` {reason}")]
    Settings {
        /// The setting (`chains`, `draws`).
        name: &'static str,
        /// What is wrong and what would do.
        reason: String,
    },
    /// Nothing to learn from.
    #[error(
        "no transitions to learn from: no prepared trial has two rows (rows left after the rest rows are \
         trimmed and every `decimate`-th row is kept); give longer trials"
    )]
    NoData,
}

/// Result of learning.
pub type Result<T> = std::result::Result<T, LearnError>;

/// Settings of a learning run. Defaults: 4 chains x (1000 warm-up + 5000 draws), seed 0, tree depth
/// 10, target acceptance 0.8, the evaluation path chosen automatically.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnSettings {
    /// Chains, run in parallel. At least 1 ([`LearnError::Settings`] otherwise).
    pub chains: usize,
    /// Warm-up iterations per chain.
    pub tune: usize,
    /// Kept draws per chain. At least 2.
    pub draws: usize,
    /// Seed: the same seed gives the same draws.
    pub seed: u64,
    /// Maximum NUTS tree depth.
    pub max_depth: u32,
    /// Target acceptance statistic.
    pub target_accept: f64,
    /// Log-likelihood evaluation path.
    pub path: EvalPath,
    /// Thresholds of the warnings.
    pub limits: WarningLimits,
    /// Where chains start: `Init::Wide` (Stan's default: uniform on (-2, 2) in the unconstrained
    /// space, which exposes multimodal posteriors) or `Init::Prior` (PyMC's default: the prior's
    /// centre with a jitter of 1).
    pub init: Init,
    /// Kind of mass matrix NUTS adapts: diagonal (Stan's default) or dense.
    pub mass_matrix: MassMatrix,
}

/// Where chains start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Init {
    /// Uniform on (-2, 2) in every unconstrained coordinate (Stan).
    #[default]
    Wide,
    /// The prior's centre plus a uniform jitter of 1 in every unconstrained coordinate (PyMC).
    Prior,
}

impl Default for LearnSettings {
    fn default() -> Self {
        Self {
            chains: 4,
            tune: 1000,
            draws: 5000,
            seed: 0,
            max_depth: 10,
            target_accept: 0.8,
            path: EvalPath::Auto,
            limits: WarningLimits::default(),
            init: Init::Wide,
            mass_matrix: MassMatrix::Diag,
        }
    }
}

impl LearnSettings {
    fn nuts(&self, density: &Density) -> NutsSettings {
        let init_center = match self.init {
            Init::Wide => None,
            Init::Prior => {
                let layout = density.layout();
                let centre: Vec<f64> = layout.slots().iter().map(|s| s.prior.center()).collect();
                let mut x = vec![0.0; layout.dim()];
                layout.unconstrain(&centre, &mut x).ok().map(|_| x)
            }
        };
        NutsSettings {
            init_radius: if self.init == Init::Prior { 1.0 } else { 2.0 },
            init_center,
            tune: self.tune,
            draws: self.draws,
            max_depth: self.max_depth,
            target_accept: self.target_accept,
            seed: self.seed,
            mass_matrix: self.mass_matrix,
            ..NutsSettings::default()
        }
    }
}

/// A fitted posterior.
#[derive(Debug, Clone)]
pub struct Fit {
    /// Every parameter of the model, in layout order.
    pub names: Vec<String>,
    /// Which of them are free (learned), as indices into `names`.
    pub free: Vec<usize>,
    /// Draws of every parameter in physical units (fixed ones constant).
    pub draws: Draws,
    /// Summaries of the free parameters.
    pub summary: Vec<ParamSummary>,
    /// Each free parameter's prior support.
    pub bounds: Vec<(f64, f64)>,
    /// Convergence and bound warnings.
    pub warnings: Vec<String>,
    /// The raw chains (unconstrained draws, lp, tree depth, divergences, adaptation).
    pub chains: Vec<ChainDraws>,
    /// Seconds spent building the density (the pass over the data).
    pub precompute_s: f64,
    /// Seconds spent sampling.
    pub sampling_s: f64,
    /// Number of transitions in the data.
    pub transitions: usize,
}

impl Fit {
    /// Divergent transitions among the kept draws.
    pub fn divergences(&self) -> usize {
        self.chains
            .iter()
            .map(|c| c.diverging.iter().filter(|&&d| d).count())
            .sum()
    }

    /// Gradient evaluations, warm-up included.
    pub fn gradient_evals(&self) -> u64 {
        self.chains.iter().map(|c| c.gradient_evals).sum()
    }

    /// The smallest bulk ESS over the free parameters.
    pub fn min_ess_bulk(&self) -> f64 {
        self.summary.iter().map(|p| p.ess_bulk).fold(f64::INFINITY, f64::min)
    }

    /// The largest R-hat over the free parameters.
    pub fn max_rhat(&self) -> f64 {
        self.summary.iter().map(|p| p.rhat).fold(f64::NEG_INFINITY, f64::max)
    }

    /// Posterior means of every parameter in physical units (fixed ones at their value).
    pub fn mean_theta(&self) -> Vec<f64> {
        let n = self.draws.len().max(1) as f64;
        (0..self.names.len())
            .map(|k| self.draws.param(k).concat().iter().sum::<f64>() / n)
            .collect()
    }

    /// The adaptation of the first chain, to warm-start a later run.
    pub fn adaptation(&self) -> Option<&Adaptation> {
        self.chains.first().map(|c| &c.adaptation)
    }
}

/// Adapter from a model density to the sampler's interface.
#[derive(Clone)]
struct Target<'a>(&'a Density);

impl LogDensity for Target<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn logp(&mut self, x: &[f64], grad: &mut [f64]) -> f64 {
        self.0.logp(x, grad).unwrap_or(f64::NEG_INFINITY)
    }
}

/// Learn the posterior of `model` from `trials`.
///
/// ```
/// use std::path::Path;
/// use pamkit::describe::{ObjectDesc, RobotDesc};
/// use pamkit::learn::{fit, LearnSettings};
/// use pamkit::model::{compile, simulate_trials, CompileOptions, SimOptions, Truth};
///
/// let root = Path::new(env!("CARGO_MANIFEST_DIR"));
/// let walker = ObjectDesc::from_path(root.join("objects/walker.yaml"))?;
/// let pam = RobotDesc::from_path(root.join("robots/pam.yaml"))?;
/// let model = compile(&walker, &CompileOptions::default())?;
/// let truth_file = root.join("objects/walker.truth_process.yaml");
/// let truth = Truth::from_path(&truth_file)?;
/// let options = SimOptions { trials: 8, seed: 3, ..SimOptions::default() };
/// let sim = simulate_trials(&model, &walker, &pam, &truth, &truth_file, &options)?;
///
/// // short settings; the default is 4 chains x (1000 warm-up + 5000 draws)
/// let settings = LearnSettings { chains: 2, tune: 200, draws: 200, seed: 3, ..LearnSettings::default() };
/// let posterior = fit(&model, &sim.prepared, &settings)?;
/// assert_eq!(posterior.draws.len(), 2 * 200);
/// for p in &posterior.summary {
///     println!("{:<12} {:9.4} +- {:.4}  R-hat {:.3}", p.name, p.mean, p.sd, p.rhat);
/// }
/// // the same seed gives the same draws
/// assert_eq!(fit(&model, &sim.prepared, &settings)?.mean_theta(), posterior.mean_theta());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fit(model: &CompiledModel, trials: &[PreparedTrial], settings: &LearnSettings) -> Result<Fit> {
    fit_with_progress(model, trials, settings, None)
}

/// [`fit`], counting the sampler's iterations (all chains together) in `progress` for a progress bar.
pub fn fit_with_progress(
    model: &CompiledModel,
    trials: &[PreparedTrial],
    settings: &LearnSettings,
    progress: Option<&AtomicUsize>,
) -> Result<Fit> {
    let t0 = Instant::now();
    let density = model.density_with(trials, settings.path)?;
    let precompute_s = t0.elapsed().as_secs_f64();
    let mut f = fit_density(&density, settings, None, progress)?;
    f.precompute_s = precompute_s;
    Ok(f)
}

/// Sample a ready density; `warm` starts from an earlier adaptation, `progress` counts iterations.
pub fn fit_density(
    density: &Density,
    settings: &LearnSettings,
    warm: Option<&Adaptation>,
    progress: Option<&AtomicUsize>,
) -> Result<Fit> {
    if settings.chains == 0 {
        return Err(LearnError::Settings {
            name: "chains",
            reason: "must be at least 1 (4 gives R-hat its between-chain check)".into(),
        });
    }
    if settings.draws < 2 {
        return Err(LearnError::Settings {
            name: "draws",
            reason: format!("must be at least 2 for a mean and a spread, got {}", settings.draws),
        });
    }
    if density.transitions() == 0 {
        return Err(LearnError::NoData);
    }
    let layout = density.layout();
    let t0 = Instant::now();
    let chains = sample_chains(
        &Target(density),
        &settings.nuts(density),
        settings.chains,
        warm,
        progress,
    )?;
    let sampling_s = t0.elapsed().as_secs_f64();
    let names: Vec<String> = layout.names().iter().map(|s| s.to_string()).collect();
    let free: Vec<usize> = layout.free().to_vec();
    let mut theta = vec![0.0; layout.len()];
    let mut draws = Draws {
        names: names.clone(),
        chains: Vec::with_capacity(chains.len()),
    };
    for c in &chains {
        let mut per = Vec::with_capacity(c.lp.len());
        for x in c.positions.chunks(c.dim) {
            layout.constrain(x, &mut theta)?;
            per.push(theta.clone());
        }
        draws.chains.push(per);
    }
    let free_draws = Draws {
        names: free.iter().map(|&k| names[k].clone()).collect(),
        chains: draws
            .chains
            .iter()
            .map(|c| c.iter().map(|d| free.iter().map(|&k| d[k]).collect()).collect())
            .collect(),
    };
    let bounds: Vec<(f64, f64)> = free.iter().map(|&k| layout.slots()[k].prior.bounds()).collect();
    let summary = summarize(&free_draws, &bounds);
    let divergences = chains.iter().map(|c| c.diverging.iter().filter(|&&d| d).count()).sum();
    let warnings = warnings(&summary, &free_draws, &bounds, divergences, &settings.limits);
    Ok(Fit {
        names,
        free,
        draws,
        summary,
        bounds,
        warnings,
        chains,
        precompute_s: 0.0,
        sampling_s,
        transitions: density.transitions(),
    })
}

/// A learned model that keeps its sufficient statistics: add rows while the robot works, then
/// re-sample starting from the previous step size and mass matrix.
#[derive(Debug, Clone)]
pub struct OnlineLearner {
    density: Density,
    settings: LearnSettings,
    adaptation: Option<Adaptation>,
}

impl OnlineLearner {
    /// Start from `trials` (on the sufficient-statistics path when the family allows it).
    pub fn new(model: &CompiledModel, trials: &[PreparedTrial], settings: LearnSettings) -> Result<Self> {
        Ok(Self {
            density: model.density_with(trials, settings.path)?,
            settings,
            adaptation: None,
        })
    }

    /// Add the transitions of newly recorded trials.
    pub fn add_trials(&mut self, trials: &[PreparedTrial]) -> Result<()> {
        let rows = rows_from_trials(trials)?;
        self.density.append_rows(&rows);
        Ok(())
    }

    /// Transitions learned from so far.
    pub fn transitions(&self) -> usize {
        self.density.transitions()
    }

    /// Sample the posterior of all data so far; after the first run, warm-started with `tune`
    /// warm-up iterations (a short re-adaptation).
    pub fn resample(&mut self, tune_after_first: usize) -> Result<Fit> {
        let mut s = self.settings.clone();
        if self.adaptation.is_some() {
            s.tune = tune_after_first;
            s.seed = s.seed.wrapping_add(1);
            self.settings.seed = s.seed;
        }
        let f = fit_density(&self.density, &s, self.adaptation.as_ref(), None)?;
        self.adaptation = f.adaptation().cloned();
        Ok(f)
    }
}

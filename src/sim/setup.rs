//! Setting up runs: which parameters the planner plans with (`prior`, `truth` or a learned
//! `posterior.yaml`), and running many seeds, in parallel when asked.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::control::NoObserver;
use super::records::SimRun;
use super::runner::Simulator;
use super::SimError;
use crate::learn::output::{OutputError, PosteriorFile};
use crate::model::CompiledModel;
use crate::plan::Planner;

/// The planner's parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelChoice {
    /// The object file's prior centres (means of truncated normals, mid-points of uniforms).
    Prior,
    /// The simulator's true parameters.
    Truth,
    /// The means of the truncated-normal summaries in a `posterior.yaml` written by `pamkit learn`.
    Posterior(PathBuf),
}

impl ModelChoice {
    /// `prior`, `truth`, or anything else as the path of a posterior file.
    pub fn parse(s: &str) -> Self {
        match s {
            "prior" => ModelChoice::Prior,
            "truth" => ModelChoice::Truth,
            p => ModelChoice::Posterior(PathBuf::from(p)),
        }
    }

    /// A short label for reports.
    pub fn label(&self) -> String {
        match self {
            ModelChoice::Prior => "prior".into(),
            ModelChoice::Truth => "truth".into(),
            ModelChoice::Posterior(p) => p.display().to_string(),
        }
    }

    /// The parameter vector of `model` this choice plans with; `truth` is the simulator's.
    pub fn theta(&self, model: &CompiledModel, truth: &[f64]) -> Result<Vec<f64>, SimError> {
        match self {
            ModelChoice::Prior => Ok(model.layout().slots().iter().map(|s| s.prior.center()).collect()),
            ModelChoice::Truth => Ok(truth.to_vec()),
            ModelChoice::Posterior(path) => posterior_theta(model, path),
        }
    }
}

/// The means of a posterior file's truncated-normal summaries (its `priors:` section; fixed
/// parameters at their value) as a parameter vector of `model`.
pub fn posterior_theta(model: &CompiledModel, path: &Path) -> Result<Vec<f64>, SimError> {
    let bad = |m: String| SimError::Posterior {
        file: path.to_path_buf(),
        message: m,
    };
    let post = PosteriorFile::from_path(path).map_err(|e| match e {
        OutputError::Io { source, .. } => bad(format!("cannot read it: {source}")),
        OutputError::Parse { message, .. } => bad(format!("not a posterior.yaml of `pamkit learn`: {message}")),
    })?;
    if post.object != model.name() {
        return Err(bad(format!(
            "it was learned for object `{}`, not `{}`",
            post.object,
            model.name()
        )));
    }
    let mut map = std::collections::BTreeMap::new();
    for (k, spec) in &post.priors {
        let v = spec
            .fixed
            .or(spec.mean)
            .ok_or_else(|| bad(format!("`priors.{k}` has neither `mean` nor `fixed`")))?;
        map.insert(k.clone(), v);
    }
    model.theta_from_map(&map).map_err(|e| bad(e.to_string()))
}

/// Runs `seeds` with a fresh planner from `planner` each, on `jobs` threads (1: in order on this one).
pub fn run_seeds(sim: &Simulator, planner: &Planner, seeds: &[u64], jobs: usize) -> Result<Vec<SimRun>, SimError> {
    let one = |seed: &u64| {
        let mut p = planner.clone();
        p.reset();
        sim.run(&mut p, &mut NoObserver, *seed)
    };
    if jobs <= 1 {
        return seeds.iter().map(one).collect();
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| SimError::Settings(format!("cannot start {jobs} threads: {e}")))?;
    pool.install(|| seeds.par_iter().map(one).collect())
}

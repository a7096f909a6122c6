//! What `pamkit learn` writes: `posterior.yaml` (summaries, the truncated normals the planner
//! consumes, settings, the data file and its checksum), `draws.csv` (one row per kept draw, readable
//! by pandas and ArviZ), `report.json` (timings, gradient evaluations, diagnostics, warnings), and
//! the figures `posterior.svg` and `trace.svg`. Every file is written atomically.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::fit::{Fit, LearnSettings};
use super::posterior::ParamSummary;
use crate::data::PrepareOptions;
use crate::describe::{Prior, PriorSpec};
use crate::model::{prior_logpdf, CompiledModel};
use crate::plot::{Figure, Panel, PALETTE};

/// The data a posterior was learned from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataInfo {
    /// The trial log.
    pub file: String,
    /// SHA-256 of its bytes.
    pub sha256: String,
    /// Trials used.
    pub trials: usize,
    /// Transitions (row pairs) used.
    pub transitions: usize,
}

/// The settings a posterior was learned with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettingsInfo {
    /// Chains.
    pub chains: usize,
    /// Warm-up iterations per chain.
    pub tune: usize,
    /// Kept draws per chain.
    pub draws: usize,
    /// Seed.
    pub seed: u64,
    /// Maximum tree depth.
    pub max_depth: u32,
    /// Target acceptance.
    pub target_accept: f64,
    /// Evaluation path used.
    pub path: String,
    /// Trial-log preparation.
    pub prepare: PrepareOptions,
}

/// `posterior.yaml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PosteriorFile {
    /// The object's name.
    pub object: String,
    /// Model family.
    pub family: String,
    /// Kinematics.
    pub kinematics: String,
    /// Summaries of the free parameters, in layout order.
    pub parameters: Vec<ParamSummary>,
    /// Fixed parameters and their values.
    pub fixed: BTreeMap<String, f64>,
    /// The posterior as priors (truncated normals), in the object file's `priors:` format, for
    /// planning and for the next round of learning.
    pub priors: BTreeMap<String, PriorSpec>,
    /// The data.
    pub data: DataInfo,
    /// The settings.
    pub settings: SettingsInfo,
    /// Warnings of the run (empty when it converged).
    pub warnings: Vec<String>,
}

impl PosteriorFile {
    /// Build from a fit.
    pub fn new(
        model: &CompiledModel,
        fit: &Fit,
        data: DataInfo,
        settings: &LearnSettings,
        prepare: &PrepareOptions,
    ) -> Self {
        let layout = model.layout();
        let mut fixed = BTreeMap::new();
        let mut priors = BTreeMap::new();
        for (k, slot) in layout.slots().iter().enumerate() {
            if let Prior::Fixed(v) = slot.prior {
                fixed.insert(fit.names[k].clone(), v);
                priors.insert(
                    fit.names[k].clone(),
                    PriorSpec {
                        fixed: Some(v),
                        ..Default::default()
                    },
                );
            }
        }
        for p in &fit.summary {
            let tn = p.truncated_normal;
            let (lo, hi) = (
                tn.bounds[0].unwrap_or(f64::NEG_INFINITY),
                tn.bounds[1].unwrap_or(f64::INFINITY),
            );
            let mean = tn.mean.clamp(lo, hi);
            let bounds = (lo.is_finite() || hi.is_finite()).then_some([lo, hi]);
            priors.insert(
                p.name.clone(),
                PriorSpec {
                    mean: Some(mean),
                    sd: Some(tn.sd),
                    bounds,
                    ..Default::default()
                },
            );
        }
        let spec = model.spec();
        Self {
            object: model.name().to_string(),
            family: format!("{:?}", spec.family),
            kinematics: format!("{:?}", spec.kinematics).to_lowercase(),
            parameters: fit.summary.clone(),
            fixed,
            priors,
            data,
            settings: SettingsInfo {
                chains: settings.chains,
                tune: settings.tune,
                draws: settings.draws,
                seed: settings.seed,
                max_depth: settings.max_depth,
                target_accept: settings.target_accept,
                path: format!("{:?}", settings.path),
                prepare: *prepare,
            },
            warnings: fit.warnings.clone(),
        }
    }

    /// Read a `posterior.yaml`.
    pub fn from_path(path: impl AsRef<Path>) -> std::result::Result<Self, OutputError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| OutputError::Io {
            file: path.into(),
            source,
        })?;
        serde_yaml::from_str(&text).map_err(|e| OutputError::Parse {
            file: path.into(),
            message: crate::describe::yaml::elide_long_quotes(&e.to_string()),
        })
    }

    /// Posterior means of every parameter by name (fixed ones at their value), as `--params` takes.
    pub fn means(&self) -> BTreeMap<String, f64> {
        let mut m = self.fixed.clone();
        for p in &self.parameters {
            m.insert(p.name.clone(), p.mean);
        }
        m
    }
}

/// Errors writing or reading learning outputs.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file could not be read or written.
    #[error("{}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A file could not be parsed.
    #[error("{}: {message}", file.display())]
    Parse {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// SHA-256 of a file, hex.
pub fn sha256_file(path: &Path) -> std::result::Result<String, OutputError> {
    let bytes = std::fs::read(path).map_err(|source| OutputError::Io {
        file: path.into(),
        source,
    })?;
    Ok(sha256_hex(&bytes))
}

/// SHA-256 of `bytes`, hex (as [`sha256_file`] gives for a file of these bytes).
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Write `bytes` to `path` atomically (see [`crate::atomic`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::result::Result<(), OutputError> {
    crate::atomic::write_bytes(path, bytes).map_err(|source| OutputError::Io {
        file: path.into(),
        source,
    })
}

/// `draws.csv`: `chain, draw, <every parameter>, lp, diverging, tree_depth`.
pub fn draws_csv(fit: &Fit) -> String {
    use std::fmt::Write as _;
    let mut s = format!("chain,draw,{},lp,diverging,tree_depth\n", fit.names.join(","));
    s.reserve(fit.draws.len() * (fit.names.len() + 5) * 20);
    // writing into a String cannot fail
    for (c, (draws, raw)) in fit.draws.chains.iter().zip(&fit.chains).enumerate() {
        for (i, d) in draws.iter().enumerate() {
            let _ = write!(s, "{c},{i}");
            for v in d {
                let _ = write!(s, ",{v}");
            }
            let _ = writeln!(s, ",{},{},{}", raw.lp[i], raw.diverging[i] as u8, raw.depth[i]);
        }
    }
    s
}

/// `report.json`.
pub fn report_json(fit: &Fit, wall_s: f64) -> serde_json::Value {
    let min_ess = fit.min_ess_bulk();
    serde_json::json!({
        "wall_s": wall_s,
        "precompute_s": fit.precompute_s,
        "sampling_s": fit.sampling_s,
        "gradient_evals": fit.gradient_evals(),
        "divergences": fit.divergences(),
        "draws": fit.draws.len(),
        "transitions": fit.transitions,
        "min_ess_bulk": min_ess,
        "min_ess_tail": fit.summary.iter().map(|p| p.ess_tail).fold(f64::INFINITY, f64::min),
        "max_rhat": fit.max_rhat(),
        "ess_per_s": min_ess / wall_s,
        "warnings": fit.warnings,
    })
}

/// `posterior.svg`: each free parameter's marginal posterior (histogram) with its prior density.
pub fn posterior_svg(model: &CompiledModel, fit: &Fit) -> String {
    let mut fig = Figure::new(3, 330.0, 240.0);
    for (j, &k) in fit.free.iter().enumerate() {
        let prior = model.layout().slots()[k].prior;
        let values = fit.draws.param(k).concat();
        let s = &fit.summary[j];
        let mut p = Panel::new(&fit.names[k], model.layout().slots()[k].info.unit, "density");
        p.histogram(&values, 40, PALETTE[0]).legend("posterior", PALETTE[0]);
        let (lo, hi) = (s.mean - 6.0 * s.sd, s.mean + 6.0 * s.sd);
        let curve: Vec<[f64; 2]> = (0..=120)
            .map(|i| lo + (hi - lo) * i as f64 / 120.0)
            .map(|x| [x, prior_logpdf(&prior, x).0.exp()])
            .filter(|p| p[1].is_finite())
            .collect();
        p.line(&curve, PALETTE[1], 1.5).legend("prior", PALETTE[1]);
        fig.push(p);
    }
    fig.to_svg()
}

/// `trace.svg`: each free parameter's draws against draw index, one line per chain.
pub fn trace_svg(fit: &Fit) -> String {
    let mut fig = Figure::new(2, 480.0, 200.0);
    for &k in &fit.free {
        let mut p = Panel::new(&fit.names[k], "draw", &fit.names[k]);
        for (c, chain) in fit.draws.param(k).iter().enumerate() {
            // at most 1000 points a chain: every n-th draw
            let step = chain.len().div_ceil(1000).max(1);
            let pts: Vec<[f64; 2]> = chain
                .iter()
                .enumerate()
                .step_by(step)
                .map(|(i, v)| [i as f64, *v])
                .collect();
            p.line(&pts, PALETTE[c % PALETTE.len()], 0.7);
        }
        fig.push(p);
    }
    fig.to_svg()
}

/// Write all outputs of a learning run into `dir`.
pub fn write_outputs(
    dir: &Path,
    model: &CompiledModel,
    fit: &Fit,
    posterior: &PosteriorFile,
    wall_s: f64,
) -> std::result::Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
        file: dir.into(),
        source,
    })?;
    let yaml = serde_yaml::to_string(posterior).map_err(|e| OutputError::Parse {
        file: dir.join("posterior.yaml"),
        message: e.to_string(),
    })?;
    write_atomic(&dir.join("posterior.yaml"), yaml.as_bytes())?;
    write_atomic(&dir.join("draws.csv"), draws_csv(fit).as_bytes())?;
    let report = serde_json::to_string_pretty(&report_json(fit, wall_s)).unwrap_or_default();
    write_atomic(&dir.join("report.json"), report.as_bytes())?;
    write_atomic(&dir.join("posterior.svg"), posterior_svg(model, fit).as_bytes())?;
    write_atomic(&dir.join("trace.svg"), trace_svg(fit).as_bytes())?;
    Ok(())
}

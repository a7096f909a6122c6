//! The contents of `report.json` written by `pamkit predict` ([`PredictReport`]): the object, model and
//! parameters, the settings, and the error summaries pooled and per trial, with an optional baseline
//! parameter set scored on the same trials ([`BaselineReport`]).

use std::collections::BTreeMap;

use serde::Serialize;

use super::{ErrorStats, Prediction, Rollout};
use crate::model::CompiledModel;

/// One trial's line of a [`PredictReport`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialReport {
    /// The trial's index in its log.
    pub trial: usize,
    /// Duration (s).
    pub duration_s: f64,
    /// Open-loop errors.
    pub open_loop: ErrorStats,
    /// Errors with feedback resets (absent without feedback).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feedback: Option<ErrorStats>,
    /// Number of feedback resets.
    pub resets: usize,
}

/// Errors pooled over all rows of all trials.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OverallReport {
    /// Trials.
    pub trials: usize,
    /// Open-loop errors.
    pub open_loop: ErrorStats,
    /// Errors with feedback resets (absent without feedback).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feedback: Option<ErrorStats>,
}

/// Where the parameters came from and how the data was read, for the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PredictSettings {
    /// Feedback interval (s); absent for open loop only.
    pub feedback_every_s: Option<f64>,
    /// The test data file.
    pub data: String,
    /// The parameter source (a posterior or a parameter file).
    pub params_source: String,
    /// The data preparation (grasp offset, force scale and sign, low-pass, ...).
    pub prepare: crate::data::PrepareOptions,
}

/// A second parameter set scored on the same trials with the same settings (`pamkit predict
/// --baseline-params`), so one report carries both numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BaselineReport {
    /// The baseline's parameter file.
    pub params_source: String,
    /// Its kinematics (`rigid` or `lumped`).
    pub kinematics: String,
    /// Its parameters, by name, physical units.
    pub params: BTreeMap<String, f64>,
    /// Its errors pooled over all rows of all trials.
    pub overall: OverallReport,
}

impl BaselineReport {
    /// The baseline `prediction` made by `model` with `theta` from `params_source`.
    pub fn new(model: &CompiledModel, theta: &[f64], prediction: &Prediction, params_source: String) -> Self {
        let r = PredictReport::new(
            model,
            theta,
            prediction,
            PredictSettings {
                feedback_every_s: None,
                data: String::new(),
                params_source: params_source.clone(),
                prepare: crate::data::PrepareOptions::default(),
            },
        );
        Self {
            params_source,
            kinematics: r.kinematics,
            params: r.params,
            overall: r.overall,
        }
    }
}

/// The contents of `report.json` written by `pamkit predict`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PredictReport {
    /// The object's name.
    pub object: String,
    /// The model family.
    pub family: String,
    /// The kinematics used (`rigid` or `lumped`, point_mass_on_wheel only).
    pub kinematics: String,
    /// Every parameter used, by name, physical units (the noise scales do not affect predictions).
    pub params: BTreeMap<String, f64>,
    /// Settings.
    pub settings: PredictSettings,
    /// Errors pooled over all rows of all trials.
    pub overall: OverallReport,
    /// Errors per trial.
    pub trials: Vec<TrialReport>,
    /// A baseline parameter set on the same trials (absent unless asked for).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baseline: Option<BaselineReport>,
}

impl PredictReport {
    /// The report of `prediction` made by `model` with `theta`.
    pub fn new(model: &CompiledModel, theta: &[f64], prediction: &Prediction, settings: PredictSettings) -> Self {
        let spec = model.spec();
        Self {
            object: model.name().to_string(),
            family: spec.family.name().to_string(),
            kinematics: format!("{:?}", spec.kinematics).to_lowercase(),
            params: model
                .layout()
                .names()
                .iter()
                .zip(theta)
                .map(|(k, v)| (k.to_string(), *v))
                .collect(),
            settings,
            overall: OverallReport {
                trials: prediction.trials.len(),
                open_loop: prediction.overall_open_loop(),
                feedback: prediction.overall_feedback(),
            },
            trials: prediction
                .trials
                .iter()
                .map(|t| TrialReport {
                    trial: t.trial,
                    duration_s: t.duration,
                    open_loop: t.open_loop.stats(),
                    feedback: t.feedback.as_ref().map(Rollout::stats),
                    resets: t.feedback.as_ref().map_or(0, |f| f.resets.len()),
                })
                .collect(),
            baseline: None,
        }
    }
}

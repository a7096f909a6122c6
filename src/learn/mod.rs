//! Learning: Bayesian regression of an object's dynamic parameters from trial logs, with convergence
//! diagnostics and posterior summaries, and prediction of held-out trials ([`predict::predict`]).

mod adapt;
pub mod diagnostics;
mod fit;
pub mod metric;
pub mod nuts;
pub mod output;
pub mod posterior;
pub mod predict;

pub use fit::{fit, fit_density, fit_with_progress, Fit, Init, LearnError, LearnSettings, OnlineLearner, Result};
pub use metric::MassMatrix;
pub use predict::{predict, rollout, PredictError, PredictOptions, PredictReport, Prediction};

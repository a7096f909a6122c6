//! Learning: Bayesian regression of an object's dynamic parameters from trial logs, with convergence
//! diagnostics and posterior summaries.

pub mod diagnostics;
mod fit;
pub mod nuts;
pub mod output;
pub mod posterior;

pub use fit::{fit, fit_density, Fit, Init, LearnError, LearnSettings, OnlineLearner, Result};

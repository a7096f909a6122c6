//! Learning: Bayesian regression of an object's dynamic parameters from trial logs, with convergence
//! diagnostics and posterior summaries.

pub mod diagnostics;

//! pamkit: learn how a legged object moves when a robot pushes or pulls one of its legs, then plan
//! collision-free pushes and pulls that deliver it where a patient needs it.
//!
//! The data flows one way: **files -> descriptions -> compiled model -> posterior -> plan -> robot**.
#![warn(missing_docs)]

pub mod atomic;
pub mod data;
pub mod describe;
pub mod geometry;
pub mod learn;
pub mod miqp;
pub mod model;
pub mod plan;
pub mod plot;
pub mod robot;
pub mod sim;

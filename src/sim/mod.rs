//! Closed-loop simulation of the planner (issue 6): the problem ([`Simulator`]: scene, object, robot and
//! the object's true dynamics, with the collision [`World`]), the runner loop with its limits
//! ([`Simulator::run`] driving a [`Controller`] such as the [`crate::plan::Planner`], seen by
//! [`Observer`]s; the robot's base within its wheels' limits, [`base`]), and what is made of runs:
//! per-seed and overall reports, the R-squared of paths ([`report`]) and Fig. 8-style figures
//! ([`figure`]).

pub mod base;
pub mod control;
pub mod figure;
pub mod records;
pub mod report;
pub mod runner;
pub mod scenario;
pub mod setup;
pub mod world;

pub use control::{Action, Controller, NoObserver, Observer, SolveStat};
pub use figure::run_svg;
pub use records::{SimRun, SimSettings, StepRecord, StopReason, TracePoint};
pub use report::{path_r2, percentile, shortest_path_length, Report, SeedReport, SolveSummary};
pub use runner::Simulator;
pub use scenario::{Scenario, ScenarioError};
pub use setup::{posterior_theta, run_seeds, ModelChoice};
pub use world::{check_starts, Clearance, World};

/// Errors of the simulator.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A setting is out of range.
    #[error("invalid simulator setting: {0}")]
    Settings(String),
    /// A scene or footprint shape cannot be used for collision checks.
    #[error("collision geometry: {0}")]
    Geometry(String),
    /// The true model failed.
    #[error("the true model: {0}")]
    Model(#[from] crate::model::ModelError),
    /// A posterior file cannot be used.
    #[error("{}: {message}", file.display())]
    Posterior {
        /// The file.
        file: std::path::PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The scene's start pose of the object or the robot is in collision for this object and robot
    /// (the scene's own checks see only the pose's point, not the object's footprint or the robot's
    /// disc).
    #[error("{location}: {message}")]
    StartInCollision {
        /// The scene file, line and key (`object.start` or `robot.start`).
        location: String,
        /// What overlaps what, and how to fix it.
        message: String,
    },
    /// The true state became non-finite.
    #[error("the simulated object state is not finite at t = {t:.3} s")]
    Diverged {
        /// Simulated time (s).
        t: f64,
    },
}

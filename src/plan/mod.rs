//! Planning: the hybrid manipulation planner. Geometry and the global reference path
//! ([`geometry`], [`nominal`]), the MIQP of one MPC step ([`opt_traj`], on [`crate::miqp`], solved with
//! lazy obstacle disjunctions by [`lazy`]), legs and the cost of action ([`legs`]), the held leg's force
//! cone ([`force_cone`]), the planner that ties them together ([`planner`], with its settings, step
//! problem, leg strategies, fallbacks, robot checks and result types in private modules beside it),
//! and MPS export of one step's problems ([`export`]).

mod binaries;
mod change;
mod enumerate;
pub mod export;
mod fallback;
pub mod force_cone;
pub mod geometry;
mod guess;
pub mod intercept;
pub mod lazy;
pub mod legs;
pub mod nominal;
pub mod opt_traj;
pub mod planner;
pub mod reference;
mod result;
mod robot_checks;
pub mod robot_clearance;
mod settings;
mod solve;
mod step_problem;
#[cfg(test)]
mod test_room;

pub use export::{step_models, write_step_mps};
pub use legs::{cost_of_action, grasp_pose, pregrasp_pose, push_or_pull, GraspApproach, PushPull, APPROACH};
pub use opt_traj::{
    trajectory_cost, BinaryRole, ForceLimit, LegTerm, ObstaclePart, OptTraj, OptTrajSolution, OptTrajSpec, Weights,
};
pub use planner::{
    CostParts, LegStrategy, MiqpStats, Plan, PlanStatus, Planner, PlannerSettings, PlannerSettingsBuilder, StepProblem,
};

//! Planning: the hybrid manipulation planner's geometry and global reference path (the MIQP per
//! MPC step lives on top of `crate::miqp`).

pub mod geometry;
pub mod nominal;
pub mod opt_traj;

pub use opt_traj::{
    trajectory_cost, BinaryRole, ForceLimit, LegTerm, ObstaclePart, OptTraj, OptTrajSolution, OptTrajSpec, Weights,
};

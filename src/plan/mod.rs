//! Planning: the hybrid manipulation planner's geometry and global reference path (the MIQP per
//! MPC step lives on top of `crate::miqp`).

pub mod geometry;
pub mod nominal;

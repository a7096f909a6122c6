//! Export of one MPC step's MIQPs as free MPS (for cross-checks with Gurobi or SCIP): the joint
//! `Binaries` problem, or one problem per reachable leg for `Enumerate`, exactly as
//! [`Planner::plan`](super::Planner::plan) would build them (without the warm start). A held leg's
//! force cone ([`super::force_cone`]) has two push/pull sides and the planner solves on both: each
//! such problem is exported once more with the cone on the other side (`NAME_flip`).

use std::path::{Path, PathBuf};

use super::opt_traj::OptTraj;
use super::planner::{LegStrategy, Planner};
use crate::miqp::mps::{write_file, MpsModel};

/// The MIQPs of one MPC step under the planner's strategy, named `step_binaries` or `step_leg{L}`,
/// each with a `_flip` twin on the other push/pull side where it has a held leg's cone.
pub fn step_models(
    planner: &Planner,
    object_state: &[f64; 6],
    robot_state: &[f64; 3],
    grasped_leg: Option<usize>,
) -> Result<Vec<MpsModel>, String> {
    let step = planner.step_problem(object_state, robot_state, grasped_leg)?;
    let specs: Vec<(String, _)> = match planner.settings().strategy {
        LegStrategy::Binaries => vec![("step_binaries".to_string(), step.spec.clone())],
        LegStrategy::Enumerate => (0..step.spec.legs.len())
            .map(|slot| (format!("step_leg{}", step.spec.legs[slot].leg), step.single_leg(slot)))
            .collect(),
    };
    let specs: Vec<(String, _)> = specs
        .into_iter()
        .flat_map(|(name, spec)| {
            let flip = spec.cones.iter().position(|c| !c.half_angles.is_empty()).map(|i| {
                let mut f = spec.clone();
                f.cones[i] = f.cones[i].flipped();
                (format!("{name}_flip"), f)
            });
            std::iter::once((name, spec)).chain(flip)
        })
        .collect();
    specs
        .into_iter()
        .map(|(name, spec)| {
            let ot = OptTraj::build(&spec).map_err(|e| format!("building {name}: {e}"))?;
            Ok(MpsModel::new(name, ot.named_problem()))
        })
        .collect()
}

/// Writes [`step_models`] into `dir` as `NAME.mps`; returns the paths.
pub fn write_step_mps(
    planner: &Planner,
    object_state: &[f64; 6],
    robot_state: &[f64; 3],
    grasped_leg: Option<usize>,
    dir: impl AsRef<Path>,
) -> Result<Vec<PathBuf>, String> {
    let dir = dir.as_ref();
    step_models(planner, object_state, robot_state, grasped_leg)?
        .into_iter()
        .map(|m| {
            let path = dir.join(format!("{}.mps", m.name));
            write_file(&m, &path).map_err(|e| format!("writing {}: {e}", path.display()))?;
            Ok(path)
        })
        .collect()
}

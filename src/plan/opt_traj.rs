//! OptTraj (PLANNER.md, paper eq. 5-11): the mixed-integer QP of one MPC step, built on
//! [`crate::miqp`].
//!
//! Variables, for a horizon `h`: the object states `xi(1..=h)` (6 each: `x, y, theta, xdot, ydot,
//! thetadot`, as the model's; `xi(0)` is the measured state and enters as data), one planar force
//! `u_l(t)` per candidate leg `l` and step `t = 0..h-1`, and binaries:
//!
//! * obstacle binaries `v_j(t)`, one per face `j` of every kept grown obstacle part and step `t = 1..=h`,
//!   with `sum_j v_j(t) >= 1`. A chosen face must hold at **both** ends of the step's segment,
//!   `a_j . p(t-1) >= b_j - M_j(t-1) (1 - v_j(t))` and the same at `p(t)`, so the whole straight segment
//!   `p(t-1) p(t)` stays outside the convex part (not only the samples). The big-M of face `j` at step
//!   `t` is the smallest valid one over the box that `p(t)` is confined to (the room shrunk by the object
//!   radius, intersected with `p(0) +- t dT v_max`): `M_j(t) = max over its corners of b_j - a_j . p`;
//!   a face with `M_j(t) <= 0` always holds, so the part needs no binaries at that step.
//! * with several legs ([`OptTrajSpec::one_hot`]), one-hot leg binaries `z_l(t)` with the
//!   disaggregated force limit `|u_l(t)| <= u_max z_l(t)`, switch indicators `s_l(t) >= z_l(t) - z_l(t-1)`
//!   paid `switch_cost` each, and the cost of action of the first step's leg as the linear cost
//!   `action_cost_l z_l(0)`.
//!
//! Dynamics: `xi(t+1) = A_t xi(t) + sum_l B_{l,t} u_l(t) + d_t`, one affine model per step (the caller
//! linearises about its nominal trajectory; `A_t` and `d_t` must not depend on the leg, which holds
//! when the nominal force is zero).
//!
//! Objective (the trajectory cost, with `U(t) = sum_l u_l(t)`):
//! `sum_i wT_i (xi_i(h) - target_i)^2 + sum_t sum_i wS_i (xi_i(t) - xi_i(t-1))^2
//!  + rho sum_{t>=1} |U(t) - U(t-1)|^2 + eps sum_t |U(t)|^2`, plus the action and switching costs.
//!
//! Limits: the pose change per step within the octagon `|dx|, |dy|, |dx +- dy|/sqrt 2 <= v_max dT`,
//! `|dtheta| <= omega_max dT`, velocity states within `+-v_max`, `+-omega_max`, forces within the
//! box `[-u_max, u_max]^2` or the disc `|u| <= u_max` ([`ForceLimit`]). Every bound is finite. The
//! bounds the other rows imply (a position side set by the reach, through the octagon rows; the
//! heading after step 1, through the heading-rate rows; a force inside its disc or held by its leg
//! binary) are declared so ([`ProblemBuilder::implied_bounds`]), and the relaxation has no row for
//! them.
//! An object that starts faster than a limit (a walker still rolling or spinning after a leg change)
//! gets that limit widened to its start speed at step 1, tapering linearly back to the limit over the
//! horizon ([`step_limit`]): the problem must be able to describe the braking, or the planner would
//! stay put and let the object roll on.

mod build;
mod limits;
mod readout;
mod spec;
#[cfg(test)]
pub(crate) mod tests;

pub use limits::step_limit;
pub use readout::{trajectory_cost, OptTrajSolution, ACTIVE_ROW_TOL};
pub use spec::{BinaryRole, ForceLimit, LegTerm, ObstaclePart, OptTrajSpec, Weights};

use super::robot_clearance::Corridor;
use crate::miqp::{MiqpProblem, ProblemBuilder, Result};

/// A built OptTraj problem with its variable layout.
#[derive(Debug, Clone)]
pub struct OptTraj {
    /// The MIQP.
    pub problem: MiqpProblem,
    horizon: usize,
    state: Vec<[usize; 6]>,
    force: Vec<Vec<[usize; 2]>>,
    leg_bin: Vec<Vec<usize>>,
    switch: Vec<Vec<usize>>,
    binaries: Vec<(usize, BinaryRole)>,
    /// The variables before the first face binary (states, forces, leg binaries, switches): the same
    /// in every problem built from specs that differ only in their obstacles.
    core: usize,
    /// The first of the `6 h` dynamics rows (step-major).
    dyn_rows: usize,
    /// The extra state rows in the problem: `(t, coef, lower, leg binary)` (the binary that must be
    /// set for the row to hold, in a one-hot problem).
    state_rows: Vec<(usize, [f64; 3], f64, Option<usize>)>,
    spec: OptTrajSpec,
}

impl OptTraj {
    /// Builds the MIQP; `Err` only when the engine rejects the data (for example a non-finite entry).
    pub fn build(spec: &OptTrajSpec) -> Result<Self> {
        Self::build_with_rows(spec, &Corridor::default())
    }

    /// As [`OptTraj::build`], with extra linear rows on the predicted states and locked force lines (the
    /// robot-disc clearance of [`super::robot_clearance`]); rows on `xi(0)` or beyond the horizon are
    /// ignored.
    pub fn build_with_rows(spec: &OptTrajSpec, extra: &Corridor) -> Result<Self> {
        Self::build_masked(spec, extra, None)
    }

    /// As [`OptTraj::build_with_rows`], with the obstacle disjunction of part `i` (in
    /// `spec.obstacles`) at step `t` left out when `keep[i][t]` is false (`keep[i]` has `h + 1`
    /// entries, the first unused): a relaxation of the full problem ([`super::lazy`]), with the same
    /// variables otherwise and the same binary roles for what it keeps.
    pub fn build_masked(spec: &OptTrajSpec, extra: &Corridor, keep: Option<&[Vec<bool>]>) -> Result<Self> {
        let h = spec.a.len();
        assert!(h >= 1 && spec.d.len() == h, "one A and d per step");
        assert!(!spec.legs.is_empty() && (spec.one_hot || spec.legs.len() == 1));
        assert!(spec.legs.iter().all(|l| l.b.len() == h), "one B per step and leg");
        let mut pb = ProblemBuilder::new(0);
        let state = build::add_states(&mut pb, spec);
        let mut binaries = Vec::new();
        let (force, leg_bin) = build::add_forces(&mut pb, spec, &mut binaries);
        let switch = build::add_leg_choice(&mut pb, spec, &leg_bin);
        let dyn_rows = pb.num_rows();
        build::add_dynamics(&mut pb, spec, &state, &force);
        build::add_rate_limits(&mut pb, spec, &state);
        let core = pb.num_vars();
        build::add_obstacles(&mut pb, spec, &state, keep, &mut binaries);
        let state_rows = build::add_state_rows(&mut pb, spec, &extra.rows, &state, &leg_bin);
        build::add_force_lines(&mut pb, spec, &extra.lines, &force);
        build::add_objective(&mut pb, spec, &state, &force);

        let problem = pb.build()?;
        Ok(Self {
            problem,
            horizon: h,
            state,
            force,
            leg_bin,
            switch,
            binaries,
            core,
            dyn_rows,
            state_rows,
            spec: spec.clone(),
        })
    }
}

//! The input of one OptTraj problem: [`OptTrajSpec`] with its candidate legs ([`LegTerm`]),
//! obstacle parts ([`ObstaclePart`]), force-limit shape ([`ForceLimit`]) and cost weights
//! ([`Weights`]), and what a binary variable of the built problem means ([`BinaryRole`]).

use nalgebra::{SMatrix, SVector};

use crate::plan::force_cone::ForceCone;
use crate::plan::geometry::HalfPlanes;

/// The shape of the force limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceLimit {
    /// `|u_x|, |u_y| <= u_max` (linear rows only).
    Box,
    /// `|u| <= u_max`, a second-order cone (the default: the robot's limit is on the magnitude).
    Round,
}

/// Weights of the trajectory cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// Terminal weights `w1` per state (`x, y, theta, xdot, ydot, thetadot`).
    pub terminal: [f64; 6],
    /// Smoothness weights `w2` per state on `xi(t) - xi(t-1)`.
    pub smooth: [f64; 6],
    /// Force-rate weight `rho` (per N^2).
    pub force_rate: f64,
    /// Force-magnitude weight `eps` (per N^2).
    pub force: f64,
}

impl Default for Weights {
    /// Terminal `[10, 10, 2, 1, 1, 0.5]`, smoothness `[1, 1, 0.5, 0.5, 0.5, 0.2]`, force rate `1e-4`,
    /// force `1e-5`.
    fn default() -> Self {
        Self {
            terminal: [10.0, 10.0, 2.0, 1.0, 1.0, 0.5],
            smooth: [1.0, 1.0, 0.5, 0.5, 0.5, 0.2],
            force_rate: 1e-4,
            force: 1e-5,
        }
    }
}

/// One candidate leg of an OptTraj problem.
#[derive(Debug, Clone, PartialEq)]
pub struct LegTerm {
    /// The leg's index in the object's leg list.
    pub leg: usize,
    /// `B_{l,t}`, one per step.
    pub b: Vec<SMatrix<f64, 6, 2>>,
    /// Its cost of action, paid when it is the first step's leg (with one leg: a constant).
    pub action_cost: f64,
}

/// An obstacle part the object must stay out of.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstaclePart {
    /// A stable identifier (the part's index in the planner's workspace), used by the warm start.
    pub id: usize,
    /// Its half-planes (unit outward normals).
    pub hp: HalfPlanes,
}

/// Everything one OptTraj problem needs.
#[derive(Debug, Clone, PartialEq)]
pub struct OptTrajSpec {
    /// Step `dT` (s).
    pub dt: f64,
    /// The measured state `xi(0)`.
    pub start: [f64; 6],
    /// The terminal target `xi_g`.
    pub target: [f64; 6],
    /// `A_t`, one per step (the horizon is its length).
    pub a: Vec<SMatrix<f64, 6, 6>>,
    /// `d_t`, one per step.
    pub d: Vec<SVector<f64, 6>>,
    /// Candidate legs (at least one).
    pub legs: Vec<LegTerm>,
    /// Leg choice by one-hot binaries (the `Binaries` strategy); with `false` there must be one leg.
    pub one_hot: bool,
    /// Cost of each leg switch inside the horizon.
    pub switch_cost: f64,
    /// Grown obstacle parts that may be reached (far ones already dropped by the caller).
    pub obstacles: Vec<ObstaclePart>,
    /// Box the object's reference point must stay in (the room shrunk by the object radius).
    pub room_min: [f64; 2],
    /// Upper corner of that box.
    pub room_max: [f64; 2],
    /// Speed limit `v_max` (m/s).
    pub v_max: f64,
    /// Turn-rate limit (rad/s).
    pub omega_max: f64,
    /// Force limit `u_max` (N).
    pub u_max: f64,
    /// Shape of the force limit.
    pub force_limit: ForceLimit,
    /// Cost weights.
    pub weights: Weights,
    /// Cones the forces of their legs are kept in ([`ForceCone`]; a cone whose leg is not among
    /// `legs` is ignored).
    pub cones: Vec<ForceCone>,
}

/// What a binary variable means (for warm starts and reporting).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinaryRole {
    /// Face `face` of obstacle part `part` separates the step `t-1 -> t` segment.
    Face {
        /// [`ObstaclePart::id`].
        part: usize,
        /// Face index.
        face: usize,
        /// Step `1..=h`.
        t: usize,
    },
    /// Candidate leg number `slot` (in [`OptTrajSpec::legs`]) is used at step `t`.
    Leg {
        /// Index into [`OptTrajSpec::legs`].
        slot: usize,
        /// Step `0..h`.
        t: usize,
    },
}

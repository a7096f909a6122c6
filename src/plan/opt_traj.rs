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

use nalgebra::{SMatrix, SVector};

use super::force_cone::ForceCone;
use super::geometry::HalfPlanes;
use super::robot_clearance::{Corridor, StateRow};
use crate::miqp::{ConeHead, MiqpProblem, ProblemBuilder, Result};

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

/// A solution read back from the MIQP's point.
#[derive(Debug, Clone, PartialEq)]
pub struct OptTrajSolution {
    /// Predicted states `xi(0..=h)` (`xi(0)` the measured state).
    pub states: Vec<[f64; 6]>,
    /// Total force `U(t)` per step `0..h`.
    pub forces: Vec<[f64; 2]>,
    /// The leg used at each step `0..h` (object leg index).
    pub legs: Vec<usize>,
    /// The trajectory cost (the objective without action and switching costs).
    pub trajectory_cost: f64,
    /// The cost of action of the first step's leg.
    pub action_cost: f64,
    /// The switching cost paid inside the horizon.
    pub switching_cost: f64,
    /// How many of the problem's extra state rows (the robot-clearance rows,
    /// [`OptTraj::build_with_rows`]) hold with equality, within [`ACTIVE_ROW_TOL`], at the solution
    /// (a row tied to a leg binary counts only while that leg is used). 0: none shapes this solution,
    /// and the same problem without them has this solution as its optimum for the same binaries.
    pub active_rows: usize,
}

/// How close to its bound (m) an extra state row must be at a solution to count as active
/// ([`OptTrajSolution::active_rows`]): a hundred times the relaxations' tolerance scale, far below the
/// centimetres that separate a row the solution leans on from one it does not.
pub const ACTIVE_ROW_TOL: f64 = 1e-6;

impl OptTrajSolution {
    /// Trajectory, action and switching costs together: the MIQP's objective.
    pub fn total(&self) -> f64 {
        self.trajectory_cost + self.action_cost + self.switching_cost
    }
}

/// Adds `w (sum c_k x_k + r)^2` to the objective; `terms` may repeat a variable.
fn add_square(pb: &mut ProblemBuilder, terms: &[(usize, f64)], r: f64, w: f64) {
    if w == 0.0 {
        return;
    }
    let mut t: Vec<(usize, f64)> = Vec::with_capacity(terms.len());
    for &(j, c) in terms {
        match t.iter_mut().find(|e| e.0 == j) {
            Some(e) => e.1 += c,
            None => t.push((j, c)),
        }
    }
    for (k, &(i, ci)) in t.iter().enumerate() {
        pb.quadratic(i, i, 2.0 * w * ci * ci);
        for &(j, cj) in &t[k + 1..] {
            pb.quadratic(i, j, 2.0 * w * ci * cj);
        }
        pb.linear(i, 2.0 * w * ci * r);
    }
    pb.constant(w * r * r);
}

/// The speed limit of horizon step `t` (`1..=h`, the motion from `xi(t-1)` to `xi(t)` and the velocity
/// state `xi(t)`): `limit`, or when the object starts faster, `start` tapered linearly to `limit`:
/// `max(limit, start (1 - (t - 1) / h))`.
pub fn step_limit(limit: f64, start: f64, t: usize, h: usize) -> f64 {
    let f = 1.0 - (t.saturating_sub(1)) as f64 / h.max(1) as f64;
    limit.max(start.abs() * f)
}

/// The translational and rotational speed limits of step `t` for `spec` (see [`step_limit`]).
fn limits(spec: &OptTrajSpec, t: usize) -> (f64, f64) {
    let h = spec.a.len();
    let v0 = spec.start[3].hypot(spec.start[4]);
    (
        step_limit(spec.v_max, v0, t, h),
        step_limit(spec.omega_max, spec.start[5], t, h),
    )
}

/// How far the object can get in `t` steps: `(dT sum_k v_k, dT sum_k omega_k)` over steps `1..=t`.
fn reach(spec: &OptTrajSpec, t: usize) -> (f64, f64) {
    (1..=t).fold((0.0, 0.0), |(r, a), k| {
        let (v, w) = limits(spec, k);
        (r + v * spec.dt, a + w * spec.dt)
    })
}

/// The box `p(t)` is confined to: the room box (widened to hold the start) and the reach of `t` steps.
fn step_box(spec: &OptTrajSpec, t: usize) -> ([f64; 2], [f64; 2]) {
    let (lo, hi, _) = step_box_sides(spec, t);
    (lo, hi)
}

/// [`step_box`], and per axis whether its lower and upper sides are the reach's rather than the
/// room's (the octagon rows, chained from the start, imply those).
fn step_box_sides(spec: &OptTrajSpec, t: usize) -> ([f64; 2], [f64; 2], [[bool; 2]; 2]) {
    let reach = reach(spec, t).0;
    let mut lo = [0.0; 2];
    let mut hi = [0.0; 2];
    let mut by_reach = [[false; 2]; 2];
    for k in 0..2 {
        let p0 = spec.start[k];
        let (room_lo, room_hi) = (spec.room_min[k].min(p0), spec.room_max[k].max(p0));
        by_reach[k] = [p0 - reach >= room_lo, p0 + reach <= room_hi];
        lo[k] = room_lo.max(p0 - reach);
        hi[k] = room_hi.min(p0 + reach);
    }
    (lo, hi, by_reach)
}

/// `max over the box corners of b - a . p`.
fn big_m(a: [f64; 2], b: f64, lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let mut m = f64::NEG_INFINITY;
    for x in [lo[0], hi[0]] {
        for y in [lo[1], hi[1]] {
            m = m.max(b - a[0] * x - a[1] * y);
        }
    }
    m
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
    #[allow(clippy::needless_range_loop)] // matrix indices read best as indices
    pub fn build_masked(spec: &OptTrajSpec, extra: &Corridor, keep: Option<&[Vec<bool>]>) -> Result<Self> {
        let rows: &[StateRow] = &extra.rows;
        let h = spec.a.len();
        assert!(h >= 1 && spec.d.len() == h, "one A and d per step");
        assert!(!spec.legs.is_empty() && (spec.one_hot || spec.legs.len() == 1));
        assert!(spec.legs.iter().all(|l| l.b.len() == h), "one B per step and leg");
        let nl = spec.legs.len();
        let w = &spec.weights;
        let mut pb = ProblemBuilder::new(0);
        let (umax, dt) = (spec.u_max, spec.dt);

        // states xi(1..=h)
        let mut state = vec![[usize::MAX; 6]];
        for t in 1..=h {
            let (lo, hi, by_reach) = step_box_sides(spec, t);
            let th = spec.start[2];
            let turn = reach(spec, t).1;
            let (vmax, wmax) = limits(spec, t);
            let lb = [lo[0], lo[1], th - turn, -vmax, -vmax, -wmax];
            let ub = [hi[0], hi[1], th + turn, vmax, vmax, wmax];
            let xi: [usize; 6] = std::array::from_fn(|i| pb.add_var("", lb[i], ub[i]));
            // the rate rows below chain these bounds from the start: a position side set by the
            // reach (not the room) is implied by the octagon rows, the heading after step 1 by the
            // heading-rate rows, so the relaxation needs no row for them
            for k in 0..2 {
                pb.implied_bounds(xi[k], by_reach[k][0], by_reach[k][1]);
            }
            if t > 1 {
                pb.implied_bounds(xi[2], true, true);
            }
            state.push(xi);
        }
        // forces and leg binaries
        let mut force = Vec::with_capacity(nl);
        let mut leg_bin = Vec::with_capacity(nl);
        let mut binaries = Vec::new();
        for (slot, leg) in spec.legs.iter().enumerate() {
            let mut fu = Vec::with_capacity(h);
            let mut zb = Vec::new();
            for t in 0..h {
                let ux = pb.add_var("", -umax, umax);
                let uy = pb.add_var("", -umax, umax);
                fu.push([ux, uy]);
                if spec.one_hot || spec.force_limit == ForceLimit::Round {
                    // the disc (or the leg binary's rows, with the binary at most 1) holds the box
                    pb.implied_bounds(ux, true, true).implied_bounds(uy, true, true);
                }
                if spec.one_hot {
                    let z = pb.add_binary("");
                    binaries.push((z, BinaryRole::Leg { slot, t }));
                    zb.push(z);
                    match spec.force_limit {
                        ForceLimit::Round => {
                            pb.soc(ConeHead::Var { var: z, coef: umax }, &[(ux, 1.0), (uy, 1.0)]);
                        }
                        ForceLimit::Box => {
                            for uj in [ux, uy] {
                                pb.le(&[(uj, 1.0), (z, -umax)], 0.0);
                                pb.le(&[(uj, -1.0), (z, -umax)], 0.0);
                            }
                        }
                    }
                } else if spec.force_limit == ForceLimit::Round {
                    pb.soc(ConeHead::Constant(umax), &[(ux, 1.0), (uy, 1.0)]);
                }
            }
            for cone in spec.cones.iter().filter(|c| c.leg == leg.leg) {
                for (t, u) in fu.iter().enumerate() {
                    for r in cone.rows(t) {
                        pb.le(&[(u[0], r[0]), (u[1], r[1])], 0.0);
                    }
                }
            }
            force.push(fu);
            leg_bin.push(zb);
        }
        let mut switch = vec![Vec::new(); nl];
        if spec.one_hot {
            for t in 0..h {
                let row: Vec<(usize, f64)> = leg_bin.iter().map(|z| (z[t], 1.0)).collect();
                pb.eq(&row, 1.0);
            }
            for (slot, leg) in spec.legs.iter().enumerate() {
                pb.linear(leg_bin[slot][0], leg.action_cost);
                for t in 1..h {
                    let s = pb.add_var("", 0.0, 1.0);
                    pb.ge(&[(s, 1.0), (leg_bin[slot][t], -1.0), (leg_bin[slot][t - 1], 1.0)], 0.0);
                    pb.linear(s, spec.switch_cost);
                    switch[slot].push(s);
                }
            }
        } else {
            pb.constant(spec.legs[0].action_cost);
        }

        // dynamics
        let dyn_rows = pb.num_rows();
        for t in 0..h {
            let (a, d) = (&spec.a[t], &spec.d[t]);
            for i in 0..6 {
                let mut row = vec![(state[t + 1][i], 1.0)];
                let mut rhs = d[i];
                for k in 0..6 {
                    if t == 0 {
                        rhs += a[(i, k)] * spec.start[k];
                    } else if a[(i, k)] != 0.0 {
                        row.push((state[t][k], -a[(i, k)]));
                    }
                }
                for (slot, leg) in spec.legs.iter().enumerate() {
                    for c in 0..2 {
                        if leg.b[t][(i, c)] != 0.0 {
                            row.push((force[slot][t][c], -leg.b[t][(i, c)]));
                        }
                    }
                }
                pb.row(&row, rhs, rhs);
            }
        }

        // pose-change limits (octagon) and heading rate; xi(0) is data
        let s2 = std::f64::consts::FRAC_1_SQRT_2;
        for t in 1..=h {
            let (cur, prev) = (state[t], state[t - 1]);
            let (vmax, wmax) = limits(spec, t);
            let dirs: [(f64, f64); 4] = [(1.0, 0.0), (0.0, 1.0), (s2, s2), (s2, -s2)];
            for (cx, cy) in dirs {
                let mut row = Vec::new();
                let mut off = 0.0;
                for (k, c) in [(0usize, cx), (1usize, cy)] {
                    if c == 0.0 {
                        continue;
                    }
                    row.push((cur[k], c));
                    if t == 1 {
                        off += c * spec.start[k];
                    } else {
                        row.push((prev[k], -c));
                    }
                }
                pb.row(&row, off - vmax * dt, off + vmax * dt);
            }
            if t > 1 {
                pb.row(&[(cur[2], 1.0), (prev[2], -1.0)], -wmax * dt, wmax * dt);
            }
        }

        // obstacles
        let core = pb.num_vars();
        for (pi, part) in spec.obstacles.iter().enumerate() {
            let hp = &part.hp;
            let inside_at_start = hp.signed_distance([spec.start[0], spec.start[1]]) < 0.0;
            for t in 1..=h {
                if keep.is_some_and(|k| !k[pi][t]) {
                    continue;
                }
                let (lo, hi) = step_box(spec, t);
                let m_now: Vec<f64> = (0..hp.a.len()).map(|j| big_m(hp.a[j], hp.b[j], lo, hi)).collect();
                if m_now.iter().any(|&m| m <= 0.0) {
                    continue; // some face holds everywhere p(t) (and p(t-1)) can be
                }
                let (plo, phi) = step_box(spec, t - 1);
                let mut sum = Vec::with_capacity(hp.a.len());
                for (j, (&aj, &bj)) in hp.a.iter().zip(&hp.b).enumerate() {
                    let v = pb.add_binary("");
                    binaries.push((
                        v,
                        BinaryRole::Face {
                            part: part.id,
                            face: j,
                            t,
                        },
                    ));
                    sum.push((v, 1.0));
                    let m = m_now[j];
                    pb.ge(&[(state[t][0], aj[0]), (state[t][1], aj[1]), (v, -m)], bj - m);
                    if t == 1 {
                        let sep = aj[0] * spec.start[0] + aj[1] * spec.start[1] >= bj;
                        if !sep && !inside_at_start {
                            pb.bounds(v, 0.0, 0.0);
                        }
                    } else {
                        let mp = big_m(aj, bj, plo, phi).max(0.0);
                        pb.ge(&[(state[t - 1][0], aj[0]), (state[t - 1][1], aj[1]), (v, -mp)], bj - mp);
                    }
                }
                pb.ge(&sum, 1.0);
            }
        }

        // extra state rows; in the joint problem tied to their leg binary by a big-M over the state's box.
        // A single-leg problem ignores the ties, so a row equal to an earlier one is dropped (a held
        // leg's base has one line: the rows of the lines of steps t - 1 and t at state t are the same)
        // (the rows come step by step: only the kept ones of the same step are compared; a repeat of a
        // row dropped below as always holding is dropped there too)
        let mut state_rows: Vec<(usize, [f64; 3], f64, Option<usize>)> = Vec::new();
        for r in rows.iter().filter(|r| (1..=h).contains(&r.t)) {
            let repeat = || {
                state_rows
                    .iter()
                    .rev()
                    .take_while(|q| q.0 == r.t)
                    .any(|q| q.1 == r.coef && q.2 == r.lower)
            };
            if !spec.one_hot && repeat() {
                continue;
            }
            let v = state[r.t];
            let mut row = vec![(v[0], r.coef[0]), (v[1], r.coef[1]), (v[2], r.coef[2])];
            let (lo, hi) = step_box(spec, r.t);
            let turn = reach(spec, r.t).1;
            let m = r.big_m(lo, hi, [spec.start[2] - turn, spec.start[2] + turn]);
            if m <= 0.0 {
                continue; // holds wherever xi(t) can be
            }
            match r.leg.filter(|_| spec.one_hot) {
                Some((slot, step)) if slot < nl && step < h => {
                    row.push((leg_bin[slot][step], -m));
                    pb.ge(&row, r.lower - m);
                    state_rows.push((r.t, r.coef, r.lower, Some(leg_bin[slot][step])));
                }
                _ => {
                    pb.ge(&row, r.lower);
                    state_rows.push((r.t, r.coef, r.lower, None));
                }
            }
        }

        for l in &extra.lines {
            let slot = if spec.one_hot { l.slot } else { 0 };
            if let Some(u) = force.get(slot).and_then(|f| f.get(l.step)) {
                pb.eq(&[(u[0], l.normal[0]), (u[1], l.normal[1])], 0.0);
            }
        }

        // objective
        let last = state[h];
        for i in 0..6 {
            add_square(&mut pb, &[(last[i], 1.0)], -spec.target[i], w.terminal[i]);
            for t in 1..=h {
                if t == 1 {
                    add_square(&mut pb, &[(state[1][i], 1.0)], -spec.start[i], w.smooth[i]);
                } else {
                    add_square(
                        &mut pb,
                        &[(state[t][i], 1.0), (state[t - 1][i], -1.0)],
                        0.0,
                        w.smooth[i],
                    );
                }
            }
        }
        for c in 0..2 {
            for t in 0..h {
                let now: Vec<(usize, f64)> = force.iter().map(|f| (f[t][c], 1.0)).collect();
                add_square(&mut pb, &now, 0.0, w.force);
                if t > 0 {
                    let mut rate = now.clone();
                    rate.extend(force.iter().map(|f| (f[t - 1][c], -1.0)));
                    add_square(&mut pb, &rate, 0.0, w.force_rate);
                }
            }
        }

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

    /// The spec the problem was built from.
    pub fn spec(&self) -> &OptTrajSpec {
        &self.spec
    }

    /// [`OptTraj::problem`] with its variables named by their roles (`x[t]`, `y[t]`, `th[t]`,
    /// `vx[t]`, `vy[t]`, `w[t]`, `ux{leg}[t]`, `uy{leg}[t]`, `z{leg}[t]`, `s{leg}[t]`,
    /// `v{part}_{face}[t]`) and its dynamics rows `dyn{i}[t]`, for an MPS file a person reads. The
    /// problem itself is built without names, which are only shown (as `x[j]`, `c[r]`): formatting
    /// them was a third of every build, and the planner builds several problems per MPC step.
    pub fn named_problem(&self) -> MiqpProblem {
        let mut p = self.problem.clone();
        let names = ["x", "y", "th", "vx", "vy", "w"];
        for (t, xi) in self.state.iter().enumerate().skip(1) {
            for (i, &j) in xi.iter().enumerate() {
                p.var_names[j] = format!("{}[{t}]", names[i]);
            }
        }
        for (slot, leg) in self.spec.legs.iter().enumerate() {
            for (t, u) in self.force[slot].iter().enumerate() {
                p.var_names[u[0]] = format!("ux{}[{t}]", leg.leg);
                p.var_names[u[1]] = format!("uy{}[{t}]", leg.leg);
            }
            for (k, &s) in self.switch[slot].iter().enumerate() {
                p.var_names[s] = format!("s{}[{}]", leg.leg, k + 1);
            }
        }
        for &(j, role) in &self.binaries {
            p.var_names[j] = match role {
                BinaryRole::Face { part, face, t } => format!("v{part}_{face}[{t}]"),
                BinaryRole::Leg { slot, t } => format!("z{}[{t}]", self.spec.legs[slot].leg),
            };
        }
        for t in 0..self.horizon {
            for i in 0..6 {
                p.rows[self.dyn_rows + 6 * t + i].name = format!("dyn{i}[{t}]");
            }
        }
        p
    }

    /// A point `x` of `from`, a problem built from a spec that differs from this one's only in its
    /// obstacles ([`OptTrajSpec::obstacles`]), carried over to this problem: states, forces, leg
    /// binaries and switches are copied, each face binary takes the value of the same part, face and
    /// step in `from`, and the face binaries of a part and step that `from` does not have are set as
    /// [`OptTraj::guess_binaries`] sets them from the point's states (the face that separates the
    /// step's segment best). Face binaries cost nothing, so the objective is `from`'s at `x`; the point
    /// is feasible here when `x` is feasible in `from` and every segment is separated from every part
    /// `from` lacks by one of its faces.
    pub fn transfer_point(&self, from: &OptTraj, x: &[f64]) -> Vec<f64> {
        debug_assert_eq!(self.core, from.core, "same spec up to the obstacles");
        let mut out = vec![0.0; self.problem.num_vars()];
        out[..self.core].copy_from_slice(&x[..self.core]);
        let theirs: std::collections::HashMap<BinaryRole, usize> = from.binaries.iter().map(|&(j, r)| (r, j)).collect();
        let states = from.solution(x).states;
        let legs: Vec<usize> = from.solution(x).legs;
        let guessed = self.guess_binaries(&states, &legs);
        let bins = self.problem.binaries();
        for &(j, role) in &self.binaries {
            if let BinaryRole::Face { .. } = role {
                out[j] = match theirs.get(&role) {
                    Some(&k) => x[k],
                    None => bins.iter().position(|&b| b == j).map_or(0.0, |slot| guessed[slot]),
                };
            }
        }
        out
    }

    /// The horizon `h`.
    pub fn horizon(&self) -> usize {
        self.horizon
    }

    /// What each binary means, in the order of [`MiqpProblem::binaries`].
    pub fn binary_roles(&self) -> Vec<BinaryRole> {
        let mut b = self.binaries.clone();
        b.sort_by_key(|e| e.0);
        b.into_iter().map(|e| e.1).collect()
    }

    /// Reads a solution from the MIQP's point `x`.
    pub fn solution(&self, x: &[f64]) -> OptTrajSolution {
        let h = self.horizon;
        let spec = &self.spec;
        let mut states = vec![spec.start];
        for t in 1..=h {
            states.push(std::array::from_fn(|i| x[self.state[t][i]]));
        }
        let mut forces = vec![[0.0; 2]; h];
        for f in &self.force {
            for t in 0..h {
                forces[t][0] += x[f[t][0]];
                forces[t][1] += x[f[t][1]];
            }
        }
        let legs: Vec<usize> = (0..h)
            .map(|t| {
                if spec.one_hot {
                    let slot = (0..spec.legs.len())
                        .max_by(|&a, &b| x[self.leg_bin[a][t]].total_cmp(&x[self.leg_bin[b][t]]))
                        .unwrap_or(0);
                    spec.legs[slot].leg
                } else {
                    spec.legs[0].leg
                }
            })
            .collect();
        let (action_cost, switching_cost) = if spec.one_hot {
            let a = (0..spec.legs.len())
                .map(|s| spec.legs[s].action_cost * x[self.leg_bin[s][0]])
                .sum();
            let sw = self.switch.iter().flatten().map(|&s| spec.switch_cost * x[s]).sum();
            (a, sw)
        } else {
            (spec.legs[0].action_cost, 0.0)
        };
        let active_rows = self
            .state_rows
            .iter()
            .filter(|(t, c, lower, bin)| {
                let v = states[*t];
                bin.is_none_or(|b| x[b] > 0.5) && c[0] * v[0] + c[1] * v[1] + c[2] * v[2] - lower <= ACTIVE_ROW_TOL
            })
            .count();
        OptTrajSolution {
            active_rows,
            trajectory_cost: trajectory_cost(spec, &states, &forces),
            states,
            forces,
            legs,
            action_cost,
            switching_cost,
        }
    }

    /// The point of this (joint, [`OptTrajSpec::one_hot`]) problem that holds `spec.legs[slot]` over the
    /// whole horizon and otherwise equals the point `x` of `single`, the single-leg problem of that leg
    /// built from the same spec ([`OptTraj::build`] of it with only that leg): the states and that leg's
    /// forces are copied, the other legs' forces are zero, no switch is paid, and every face binary takes
    /// the value of the same face and step in `single`. It is feasible whenever `x` is, with the same
    /// objective, so the `Enumerate` solution of a leg seeds the `Binaries` search.
    pub fn embed_single_leg(&self, single: &OptTraj, x: &[f64], slot: usize) -> Vec<f64> {
        let h = self.horizon;
        let mut out = vec![0.0; self.problem.num_vars()];
        for t in 1..=h {
            for i in 0..6 {
                out[self.state[t][i]] = x[single.state[t][i]];
            }
        }
        if self.spec.one_hot {
            for t in 0..h {
                for c in 0..2 {
                    out[self.force[slot][t][c]] = x[single.force[0][t][c]];
                }
                out[self.leg_bin[slot][t]] = 1.0;
            }
        }
        for &(j, role) in &self.binaries {
            if let BinaryRole::Face { .. } = role {
                if let Some(&(k, _)) = single.binaries.iter().find(|(_, r)| *r == role) {
                    out[j] = x[k];
                }
            }
        }
        out
    }

    /// Binary values for a warm start from a guessed trajectory (`states` with `h + 1` entries starting
    /// at the measured state, and one leg per step): for each obstacle part and step, the face that
    /// separates the guessed segment best is set, and the guessed leg's binary.
    pub fn guess_binaries(&self, states: &[[f64; 6]], legs: &[usize]) -> Vec<f64> {
        let roles = self.binary_roles();
        let mut out = vec![0.0; roles.len()];
        let point = |t: usize| {
            let s = states[t.min(states.len() - 1)];
            [s[0], s[1]]
        };
        for (k, role) in roles.iter().enumerate() {
            match *role {
                BinaryRole::Leg { slot, t } => {
                    let want = legs.get(t).or(legs.last()).copied();
                    let present = want.and_then(|l| self.spec.legs.iter().position(|x| x.leg == l));
                    out[k] = f64::from(u8::from(present.unwrap_or(0) == slot));
                }
                BinaryRole::Face { part, face, t } => {
                    let Some(p) = self.spec.obstacles.iter().find(|o| o.id == part) else {
                        continue;
                    };
                    let score = |j: usize| {
                        let (a, b) = (p.hp.a[j], p.hp.b[j]);
                        let (p0, p1) = (point(t - 1), point(t));
                        (a[0] * p0[0] + a[1] * p0[1] - b).min(a[0] * p1[0] + a[1] * p1[1] - b)
                    };
                    let best = (0..p.hp.a.len()).max_by(|&i, &j| score(i).total_cmp(&score(j)));
                    out[k] = f64::from(u8::from(best == Some(face)));
                }
            }
        }
        out
    }
}

/// The trajectory cost of a state sequence `xi(0..=h)` and total forces `U(0..h)` under `spec`'s
/// weights (the part of the objective both leg strategies share).
#[allow(clippy::needless_range_loop)]
pub fn trajectory_cost(spec: &OptTrajSpec, states: &[[f64; 6]], forces: &[[f64; 2]]) -> f64 {
    let w = &spec.weights;
    let h = states.len() - 1;
    let mut c = 0.0;
    for i in 0..6 {
        c += w.terminal[i] * (states[h][i] - spec.target[i]).powi(2);
        for t in 1..=h {
            c += w.smooth[i] * (states[t][i] - states[t - 1][i]).powi(2);
        }
    }
    for (t, f) in forces.iter().enumerate() {
        c += w.force * (f[0] * f[0] + f[1] * f[1]);
        if t > 0 {
            let p = forces[t - 1];
            c += w.force_rate * ((f[0] - p[0]).powi(2) + (f[1] - p[1]).powi(2));
        }
    }
    c
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::geometry::Polygon;
    use crate::miqp::{solve, Settings, Status};

    /// A double integrator (unit mass, no friction) with force on x and y, exact at step `dt`.
    pub(crate) fn spec(h: usize, start: [f64; 6], target: [f64; 6], obstacles: Vec<ObstaclePart>) -> OptTrajSpec {
        let dt = 0.5;
        let mut a = SMatrix::<f64, 6, 6>::identity();
        let mut b = SMatrix::<f64, 6, 2>::zeros();
        for k in 0..3 {
            a[(k, k + 3)] = dt;
        }
        b[(0, 0)] = 0.5 * dt * dt;
        b[(1, 1)] = 0.5 * dt * dt;
        b[(3, 0)] = dt;
        b[(4, 1)] = dt;
        OptTrajSpec {
            dt,
            start,
            target,
            a: vec![a; h],
            d: vec![SVector::zeros(); h],
            legs: vec![LegTerm {
                leg: 0,
                b: vec![b; h],
                action_cost: 0.0,
            }],
            one_hot: false,
            switch_cost: 0.0,
            obstacles,
            room_min: [-5.0, -5.0],
            room_max: [5.0, 5.0],
            v_max: 0.5,
            omega_max: 1.0,
            u_max: 2.0,
            force_limit: ForceLimit::Round,
            cones: Vec::new(),
            weights: Weights::default(),
        }
    }

    #[test]
    fn objective_equals_recomputed_costs_and_limits_hold() {
        let s = spec(6, [0.0; 6], [1.0, 0.5, 0.0, 0.0, 0.0, 0.0], vec![]);
        let ot = OptTraj::build(&s).unwrap();
        let r = solve(&ot.problem, Settings::default()).unwrap();
        assert_eq!(r.status, Status::Optimal);
        let sol = ot.solution(r.x.as_ref().unwrap());
        assert!((sol.total() - r.objective.unwrap()).abs() < 1e-6 * (1.0 + sol.total()));
        // moved toward the target, within the speed and force limits
        let end = sol.states[6];
        assert!(end[0] > 0.5 && end[1] > 0.2, "{end:?}");
        for w in sol.states.windows(2) {
            assert!((w[1][0] - w[0][0]).abs() <= 0.25 + 1e-6);
        }
        for f in &sol.forces {
            assert!(f[0].hypot(f[1]) <= 2.0 + 1e-6);
        }
    }

    #[test]
    fn segments_stay_outside_an_obstacle_in_the_way() {
        let wall = Polygon::oriented_box([1.0, 0.0], [0.4, 1.0], 0.0);
        let hp = HalfPlanes::from_convex(&wall);
        let s = spec(
            12,
            [0.0; 6],
            [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            vec![ObstaclePart { id: 0, hp: hp.clone() }],
        );
        let ot = OptTraj::build(&s).unwrap();
        let r = solve(&ot.problem, Settings::default()).unwrap();
        assert_eq!(r.status, Status::Optimal);
        let sol = ot.solution(r.x.as_ref().unwrap());
        for w in sol.states.windows(2) {
            let (p, q) = ([w[0][0], w[0][1]], [w[1][0], w[1][1]]);
            assert!(hp.signed_distance(q) >= -1e-6, "{q:?} inside");
            assert!(
                !super::super::geometry::segment_hits_convex(p, q, &hp, 1e-5),
                "{p:?} -> {q:?} crosses"
            );
        }
        // without the obstacle the straight line is cheaper: the obstacle really constrained it
        let free = OptTraj::build(&spec(12, [0.0; 6], [2.0, 0.0, 0.0, 0.0, 0.0, 0.0], vec![])).unwrap();
        let rf = solve(&free.problem, Settings::default()).unwrap();
        assert!(rf.objective.unwrap() < r.objective.unwrap() - 1e-3);
    }

    #[test]
    fn a_single_leg_solution_embeds_as_a_joint_point_of_equal_cost() {
        let wall = Polygon::oriented_box([1.0, 0.0], [0.4, 1.0], 0.0);
        let hp = HalfPlanes::from_convex(&wall);
        let mut joint = spec(
            8,
            [0.0; 6],
            [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            vec![ObstaclePart { id: 0, hp }],
        );
        let mut other = joint.legs[0].clone();
        other.leg = 1;
        other.action_cost = 0.3;
        joint.legs[0].action_cost = 0.1;
        joint.legs.push(other);
        joint.one_hot = true;
        joint.switch_cost = 0.2;
        let j = OptTraj::build(&joint).unwrap();
        for slot in 0..2 {
            let mut one = joint.clone();
            one.legs = vec![joint.legs[slot].clone()];
            one.one_hot = false;
            let o = OptTraj::build(&one).unwrap();
            let r = solve(&o.problem, Settings::default()).unwrap();
            let x = r.x.unwrap();
            let e = j.embed_single_leg(&o, &x, slot);
            assert!(j.problem.max_violation(&e) <= 1e-7, "slot {slot}");
            let (fo, fj) = (o.problem.objective(&x), j.problem.objective(&e));
            assert!((fo - fj).abs() <= 1e-9 * (1.0 + fo.abs()), "slot {slot}: {fo} vs {fj}");
        }
    }

    #[test]
    fn the_named_problem_names_every_variable_by_its_role_and_changes_nothing_else() {
        let wall = Polygon::oriented_box([1.0, 0.0], [0.4, 1.0], 0.0);
        let mut joint = spec(
            4,
            [0.0; 6],
            [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            vec![ObstaclePart {
                id: 7,
                hp: HalfPlanes::from_convex(&wall),
            }],
        );
        let mut other = joint.legs[0].clone();
        other.leg = 3;
        joint.legs.push(other);
        joint.one_hot = true;
        let ot = OptTraj::build(&joint).unwrap();
        assert!(
            ot.problem.var_names().iter().all(String::is_empty),
            "built without names"
        );
        let named = ot.named_problem();
        let names = named.var_names();
        let unique: std::collections::HashSet<&String> = names.iter().collect();
        assert_eq!(unique.len(), names.len(), "{names:?}");
        for n in [
            "x[1]", "w[4]", "ux0[0]", "uy3[3]", "z3[0]", "s0[1]", "s3[3]", "v7_0[4]", "v7_3[4]",
        ] {
            assert!(names.iter().any(|m| m == n), "{n} missing from {names:?}");
        }
        assert!(names.iter().all(|n| !n.is_empty()));
        assert_eq!(named.row_name(ot.dyn_rows), "dyn0[0]");
        assert_eq!(named.row_name(ot.dyn_rows + 6 * 3 + 5), "dyn5[3]");
        // the same problem otherwise
        let mut again = named.clone();
        again.var_names = ot.problem.var_names.clone();
        for r in &mut again.rows {
            r.name.clear();
        }
        assert_eq!(again, ot.problem);
    }

    #[test]
    fn active_rows_count_the_extra_rows_a_solution_leans_on_and_repeats_are_dropped() {
        // toward x = 1 from rest; a row x(t) <= cap at every step
        let s = spec(6, [0.0; 6], [1.0, 0.0, 0.0, 0.0, 0.0, 0.0], vec![]);
        let with_cap = |cap: f64, copies: usize| {
            let rows = (1..=6)
                .flat_map(|t| {
                    std::iter::repeat_n(
                        StateRow {
                            t,
                            coef: [-1.0, 0.0, 0.0],
                            lower: -cap,
                            leg: None,
                        },
                        copies,
                    )
                })
                .collect();
            let ot = OptTraj::build_with_rows(
                &s,
                &Corridor {
                    rows,
                    lines: Vec::new(),
                },
            )
            .unwrap();
            let r = solve(&ot.problem, Settings::default()).unwrap();
            assert_eq!(r.status, Status::Optimal);
            (ot.problem.rows().len(), ot.solution(r.x.as_ref().unwrap()))
        };
        // a cap the free optimum stays well inside: no row active, the same plan as without rows
        let free = {
            let ot = OptTraj::build(&s).unwrap();
            ot.solution(solve(&ot.problem, Settings::default()).unwrap().x.as_ref().unwrap())
        };
        let (_, loose) = with_cap(2.0, 1);
        assert_eq!(loose.active_rows, 0);
        assert!(
            (loose.total() - free.total()).abs() < 1e-7,
            "{} vs {}",
            loose.total(),
            free.total()
        );
        // a cap the plan presses against: active (the last steps sit on it), and dearer
        let (n1, tight) = with_cap(0.3, 1);
        assert!(tight.active_rows >= 1, "{tight:?}");
        assert!(tight.total() > free.total() + 1e-3);
        // each row given twice (a held base's two lines at one state): the same problem
        let (n2, twice) = with_cap(0.3, 2);
        assert_eq!(n1, n2);
        assert_eq!(twice.active_rows, tight.active_rows);
        assert!((twice.total() - tight.total()).abs() < 1e-9);
    }

    #[test]
    fn big_m_is_tight_over_the_box() {
        // the face a = (-1, 0), b = -1 (outside means x <= 1) over p in [0, 2]^2: max of x - 1 is 1
        let m = big_m([-1.0, 0.0], -1.0, [0.0, 0.0], [2.0, 2.0]);
        assert_eq!(m, 1.0);
    }
}

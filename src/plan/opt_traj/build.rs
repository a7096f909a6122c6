//! The stages of [`OptTraj::build_masked`](super::OptTraj::build_masked), each adding its variables, rows or cost terms to the
//! problem in the order the build calls them: the states, the forces and leg binaries, the leg choice,
//! the dynamics, the rate limits, the obstacle disjunctions, the extra state rows and force lines, and
//! the objective.

use super::limits::{big_m, limits, reach, step_box, step_box_sides};
use super::{BinaryRole, ForceLimit, OptTrajSpec};
use crate::miqp::{ConeHead, ProblemBuilder};
use crate::plan::robot_clearance::{ForceLine, StateRow};

/// The states `xi(1..=h)`, bounded by the box of their step, the heading's reach and the speed limits;
/// `xi(0)` is data (its entry, first, is unused).
pub(super) fn add_states(pb: &mut ProblemBuilder, spec: &OptTrajSpec) -> Vec<[usize; 6]> {
    let h = spec.a.len();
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
    state
}

/// The forces `u_l(t)` of every candidate leg with their limit, and with several legs the leg binaries
/// `z_l(t)` (pushed to `binaries`) that hold them; the force cones of the legs. Returns the forces and
/// the leg binaries, per leg slot.
pub(super) fn add_forces(
    pb: &mut ProblemBuilder,
    spec: &OptTrajSpec,
    binaries: &mut Vec<(usize, BinaryRole)>,
) -> (Vec<Vec<[usize; 2]>>, Vec<Vec<usize>>) {
    let h = spec.a.len();
    let nl = spec.legs.len();
    let umax = spec.u_max;
    let mut force = Vec::with_capacity(nl);
    let mut leg_bin = Vec::with_capacity(nl);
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
    (force, leg_bin)
}

/// The leg choice: one leg per step, the switch indicators `s_l(t)` paid `switch_cost` each and the
/// cost of action of the first step's leg (with one leg, a constant). Returns the switches per slot.
pub(super) fn add_leg_choice(pb: &mut ProblemBuilder, spec: &OptTrajSpec, leg_bin: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let h = spec.a.len();
    let nl = spec.legs.len();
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
    switch
}

/// The dynamics rows `xi(t+1) = A_t xi(t) + sum_l B_{l,t} u_l(t) + d_t`, `6 h` of them, step-major.
#[allow(clippy::needless_range_loop)] // matrix indices read best as indices
pub(super) fn add_dynamics(
    pb: &mut ProblemBuilder,
    spec: &OptTrajSpec,
    state: &[[usize; 6]],
    force: &[Vec<[usize; 2]>],
) {
    let h = spec.a.len();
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
}

/// The pose-change limits (the octagon) and the heading rate of every step; `xi(0)` is data.
pub(super) fn add_rate_limits(pb: &mut ProblemBuilder, spec: &OptTrajSpec, state: &[[usize; 6]]) {
    let h = spec.a.len();
    let dt = spec.dt;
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
}

/// The obstacle disjunctions: per kept part and step (see `keep` in [`OptTraj::build_masked`](super::OptTraj::build_masked)) one
/// face binary per face (pushed to `binaries`), each face holding at both ends of the step's segment
/// when chosen, and at least one face chosen.
pub(super) fn add_obstacles(
    pb: &mut ProblemBuilder,
    spec: &OptTrajSpec,
    state: &[[usize; 6]],
    keep: Option<&[Vec<bool>]>,
    binaries: &mut Vec<(usize, BinaryRole)>,
) {
    let h = spec.a.len();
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
}

/// The extra state rows (the robot clearance); returns those the problem has, as
/// `(t, coef, lower, leg binary)`.
///
/// In the joint problem a row is tied to its leg binary by a big-M over the state's box. A single-leg
/// problem ignores the ties, so a row equal to an earlier one is dropped (a held leg's base has one
/// line: the rows of the lines of steps t - 1 and t at state t are the same) (the rows come step by
/// step: only the kept ones of the same step are compared; a repeat of a row dropped below as always
/// holding is dropped there too).
pub(super) fn add_state_rows(
    pb: &mut ProblemBuilder,
    spec: &OptTrajSpec,
    rows: &[StateRow],
    state: &[[usize; 6]],
    leg_bin: &[Vec<usize>],
) -> Vec<(usize, [f64; 3], f64, Option<usize>)> {
    let h = spec.a.len();
    let nl = spec.legs.len();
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
    state_rows
}

/// The locked force lines: the force of a line's leg and step held on that line.
pub(super) fn add_force_lines(
    pb: &mut ProblemBuilder,
    spec: &OptTrajSpec,
    lines: &[ForceLine],
    force: &[Vec<[usize; 2]>],
) {
    for l in lines {
        let slot = if spec.one_hot { l.slot } else { 0 };
        if let Some(u) = force.get(slot).and_then(|f| f.get(l.step)) {
            pb.eq(&[(u[0], l.normal[0]), (u[1], l.normal[1])], 0.0);
        }
    }
}

/// The trajectory cost: terminal and smoothness terms on the states, force and force-rate terms on the
/// total force `U(t)`.
pub(super) fn add_objective(
    pb: &mut ProblemBuilder,
    spec: &OptTrajSpec,
    state: &[[usize; 6]],
    force: &[Vec<[usize; 2]>],
) {
    let h = spec.a.len();
    let w = &spec.weights;
    let last = state[h];
    for i in 0..6 {
        add_square(pb, &[(last[i], 1.0)], -spec.target[i], w.terminal[i]);
        for t in 1..=h {
            if t == 1 {
                add_square(pb, &[(state[1][i], 1.0)], -spec.start[i], w.smooth[i]);
            } else {
                add_square(pb, &[(state[t][i], 1.0), (state[t - 1][i], -1.0)], 0.0, w.smooth[i]);
            }
        }
    }
    for c in 0..2 {
        for t in 0..h {
            let now: Vec<(usize, f64)> = force.iter().map(|f| (f[t][c], 1.0)).collect();
            add_square(pb, &now, 0.0, w.force);
            if t > 0 {
                let mut rate = now.clone();
                rate.extend(force.iter().map(|f| (f[t - 1][c], -1.0)));
                add_square(pb, &rate, 0.0, w.force_rate);
            }
        }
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

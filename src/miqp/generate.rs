//! Generator of MPC-like MIQP instances shaped like the planner's `OptTraj` (see `PLANNER.md`).
//!
//! A planar object with state `xi = (p_x, p_y, theta)` is pushed over a horizon of `h` steps by one of
//! `L` legs: `xi(t+1) = xi(t) + sum_l B_{l,t} u_l(t) + d_t` with `B_{l,t}` the dynamics linearised about
//! a nominal heading, one force `u_l(t) in R^2` per leg, the leg choice `z_l(t)` one-hot (when `L > 1`)
//! with disaggregated limits `|u_l(t)| <= u_max z_l(t)` (a box, or a round limit as a second-order
//! cone), a switching cost `s_l(t) >= z_l(t) - z_l(t-1)`, velocity limits, and 1-2 rotated (furniture-sized, 0.3-0.7 m)
//! rectangular obstacles (each face `j`: `A_j p(t) >= b_j - M_j (1 - v_j(t))`, `sum_j v_j(t) >= 1`)
//! with the per-face big-M `M_j = max over the room box of b_j - A_j p`. The cost is
//! `w1 |xi(h) - xi_g|^2 + w2 sum_t |xi(t) - xi(t-1)|^2 + rho sum |u|^2 + c_switch sum s`. Instances
//! keep at most 200 variables (obstacles are dropped until they fit), and names use brackets and commas
//! (`xi[3,1]`, `v[0,2,5]`).

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use super::problem::{ConeHead, MiqpProblem, ProblemBuilder};

/// Room size (metres), as in the paper's 5 x 6 m room.
const ROOM: (f64, f64) = (5.0, 6.0);
/// Most variables an instance may have (gurobipy's size-limited license).
pub const MAX_VARS: usize = 200;

/// The shape of one generated instance.
#[derive(Clone, Debug, PartialEq)]
pub struct MpcSpec {
    /// Horizon `h` (steps).
    pub horizon: usize,
    /// Number of graspable legs `L` (1 = no leg binaries).
    pub legs: usize,
    /// Obstacles as (centre x, centre y, half width, half height, rotation).
    pub obstacles: Vec<[f64; 5]>,
    /// Round force limit (second-order cone) instead of a box.
    pub round_force: bool,
    /// Start state.
    pub start: [f64; 3],
    /// Goal state.
    pub goal: [f64; 3],
    /// Per leg, per step: the rotation of the force into the world frame and the torque arm.
    pub legs_b: Vec<Vec<(f64, f64)>>,
}

impl MpcSpec {
    /// A random instance of horizon `horizon` drawn from `seed`.
    pub fn random(horizon: usize, seed: u64) -> MpcSpec {
        let mut rng = StdRng::seed_from_u64(seed);
        let legs = rng.random_range(1..=3usize);
        let round_force = rng.random_bool(0.5);
        let start = [
            rng.random_range(0.5..ROOM.0 - 0.5),
            rng.random_range(0.5..ROOM.1 - 0.5),
            rng.random_range(-1.0..1.0),
        ];
        // the goal 1-2 m away, one or two furniture-sized obstacles around the straight path
        let ang: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let dist = rng.random_range(1.0..2.0);
        let goal = [
            (start[0] + dist * ang.cos()).clamp(0.3, ROOM.0 - 0.3),
            (start[1] + dist * ang.sin()).clamp(0.3, ROOM.1 - 0.3),
            rng.random_range(-1.0..1.0),
        ];
        let n_obs = rng.random_range(1..=2usize);
        let mut obstacles = Vec::new();
        for _ in 0..n_obs {
            let s: f64 = rng.random_range(0.25..0.75);
            let cx = start[0] + s * (goal[0] - start[0]) + rng.random_range(-0.4..0.4);
            let cy = start[1] + s * (goal[1] - start[1]) + rng.random_range(-0.4..0.4);
            obstacles.push([
                cx,
                cy,
                rng.random_range(0.15..0.35),
                rng.random_range(0.15..0.3),
                rng.random_range(0.0..std::f64::consts::PI),
            ]);
        }
        let legs_b = (0..legs)
            .map(|_| {
                let base: f64 = rng.random_range(-0.5..0.5);
                (0..horizon)
                    .map(|t| (base + 0.05 * t as f64, rng.random_range(-0.6..0.6)))
                    .collect()
            })
            .collect();
        let mut spec = MpcSpec {
            horizon,
            legs,
            obstacles,
            round_force,
            start,
            goal,
            legs_b,
        };
        while spec.num_vars() > MAX_VARS && spec.obstacles.len() > 1 {
            spec.obstacles.pop();
        }
        while spec.num_vars() > MAX_VARS && spec.legs > 1 {
            spec.legs -= 1;
            spec.legs_b.pop();
        }
        spec
    }

    /// The number of variables [`MpcSpec::build`] creates.
    pub fn num_vars(&self) -> usize {
        let (h, l) = (self.horizon, self.legs);
        let mut n = 3 * (h + 1) + 2 * l * h + 4 * self.obstacles.len() * h;
        if l > 1 {
            n += l * h + l * (h - 1);
            if self.round_force {
                n += l * h;
            }
        }
        n
    }

    /// Builds the MIQP.
    // the loops follow the math's indices (state k, step t, leg l)
    #[allow(clippy::needless_range_loop)]
    pub fn build(&self) -> MiqpProblem {
        let h = self.horizon;
        let dt = 0.5;
        let (vmax, wmax, umax) = (0.5, 0.8, 1.0);
        let (w1, w2, rho, c_switch) = (10.0, 1.0, 0.01, 0.1);
        let mut pb = ProblemBuilder::new(0);
        let lim = [(0.0, ROOM.0), (0.0, ROOM.1), (-4.0, 4.0)];
        let xi: Vec<[usize; 3]> = (0..=h)
            .map(|t| std::array::from_fn(|k| pb.add_var(format!("xi[{t},{k}]"), lim[k].0, lim[k].1)))
            .collect();
        let u: Vec<Vec<[usize; 2]>> = (0..self.legs)
            .map(|l| {
                (0..h)
                    .map(|t| std::array::from_fn(|k| pb.add_var(format!("u[{l},{t},{k}]"), -umax, umax)))
                    .collect()
            })
            .collect();
        for k in 0..3 {
            pb.named_row(format!("init[{k}]"), &[(xi[0][k], 1.0)], self.start[k], self.start[k]);
        }
        // dynamics
        for t in 0..h {
            for k in 0..3 {
                let mut row = vec![(xi[t + 1][k], 1.0), (xi[t][k], -1.0)];
                for (l, ul) in u.iter().enumerate() {
                    let (phi, arm) = self.legs_b[l][t];
                    let (c, s) = (phi.cos(), phi.sin());
                    let coef = match k {
                        0 => [c, -s],
                        1 => [s, c],
                        _ => [arm * 0.5, -arm * 0.3],
                    };
                    row.push((ul[t][0], -dt * coef[0]));
                    row.push((ul[t][1], -dt * coef[1]));
                }
                pb.named_row(format!("dyn[{t},{k}]"), &row, 0.0, 0.0);
            }
        }
        // velocity limits
        for t in 1..=h {
            for k in 0..3 {
                let v = if k < 2 { vmax } else { wmax } * dt;
                // two one-sided rows, not a range: Gurobi models a range row with an extra column,
                // which would count against its size-limited license
                let d = [(xi[t][k], 1.0), (xi[t - 1][k], -1.0)];
                pb.named_row(format!("velub[{t},{k}]"), &d, f64::NEG_INFINITY, v);
                pb.named_row(format!("vellb[{t},{k}]"), &d, -v, f64::INFINITY);
            }
        }
        // leg choice, force limits
        if self.legs > 1 {
            let z: Vec<Vec<usize>> = (0..self.legs)
                .map(|l| (0..h).map(|t| pb.add_binary(format!("z[{l},{t}]"))).collect())
                .collect();
            for t in 0..h {
                let row: Vec<(usize, f64)> = (0..self.legs).map(|l| (z[l][t], 1.0)).collect();
                pb.named_row(format!("onehot[{t}]"), &row, 1.0, 1.0);
            }
            for l in 0..self.legs {
                for t in 0..h {
                    if self.round_force {
                        let w = pb.add_var(format!("w[{l},{t}]"), 0.0, umax);
                        pb.named_row(format!("wdef[{l},{t}]"), &[(w, 1.0), (z[l][t], -umax)], 0.0, 0.0);
                        pb.named_soc(
                            format!("flim[{l},{t}]"),
                            ConeHead::Var { var: w, coef: 1.0 },
                            &[(u[l][t][0], 1.0), (u[l][t][1], 1.0)],
                        );
                    } else {
                        for k in 0..2 {
                            pb.named_row(
                                format!("fub[{l},{t},{k}]"),
                                &[(u[l][t][k], 1.0), (z[l][t], -umax)],
                                f64::NEG_INFINITY,
                                0.0,
                            );
                            pb.named_row(
                                format!("flb[{l},{t},{k}]"),
                                &[(u[l][t][k], -1.0), (z[l][t], -umax)],
                                f64::NEG_INFINITY,
                                0.0,
                            );
                        }
                    }
                }
                for t in 1..h {
                    let s = pb.add_var(format!("s[{l},{t}]"), 0.0, 1.0);
                    pb.linear(s, c_switch);
                    pb.named_row(
                        format!("sw[{l},{t}]"),
                        &[(s, 1.0), (z[l][t], -1.0), (z[l][t - 1], 1.0)],
                        0.0,
                        f64::INFINITY,
                    );
                }
            }
        } else if self.round_force {
            for t in 0..h {
                pb.named_soc(
                    format!("flim[0,{t}]"),
                    ConeHead::Constant(umax),
                    &[(u[0][t][0], 1.0), (u[0][t][1], 1.0)],
                );
            }
        }
        // obstacles
        for (o, ob) in self.obstacles.iter().enumerate() {
            let [cx, cy, hw, hh, rot] = *ob;
            let (c, s) = (rot.cos(), rot.sin());
            // outward normals n_j and offsets: n_j . p <= e_j inside; outside face j: n_j . p >= e_j
            let faces = [
                ([c, s], c * cx + s * cy + hw),
                ([-c, -s], -(c * cx + s * cy) + hw),
                ([-s, c], -s * cx + c * cy + hh),
                ([s, -c], s * cx - c * cy + hh),
            ];
            for t in 1..=h {
                let mut any = Vec::new();
                for (j, (nrm, e)) in faces.iter().enumerate() {
                    let v = pb.add_binary(format!("v[{o},{j},{t}]"));
                    // M_j = max over the room box of e - n . p
                    let min_np = [0.0, ROOM.0]
                        .iter()
                        .flat_map(|&x| [0.0, ROOM.1].map(|y| nrm[0] * x + nrm[1] * y))
                        .fold(f64::INFINITY, f64::min);
                    let m = e - min_np;
                    // n . p >= e - M (1 - v)  <=>  n . p - M v >= e - M
                    pb.named_row(
                        format!("obs[{o},{j},{t}]"),
                        &[(xi[t][0], nrm[0]), (xi[t][1], nrm[1]), (v, -m)],
                        e - m,
                        f64::INFINITY,
                    );
                    any.push((v, 1.0));
                }
                pb.named_row(format!("cover[{o},{t}]"), &any, 1.0, f64::INFINITY);
            }
        }
        // cost
        for k in 0..3 {
            let a = xi[h][k];
            pb.quadratic(a, a, 2.0 * w1)
                .linear(a, -2.0 * w1 * self.goal[k])
                .constant(w1 * self.goal[k] * self.goal[k]);
            for t in 1..=h {
                let (a, b) = (xi[t][k], xi[t - 1][k]);
                pb.quadratic(a, a, 2.0 * w2)
                    .quadratic(b, b, 2.0 * w2)
                    .quadratic(a, b, -2.0 * w2);
            }
        }
        for ul in &u {
            for ut in ul {
                for &j in ut {
                    pb.quadratic(j, j, 2.0 * rho);
                }
            }
        }
        debug_assert_eq!(pb.num_vars(), self.num_vars());
        // The data above is finite and consistent by construction; a failure here is a bug.
        pb.build().expect("generated MPC instance is valid")
    }
}

/// Shorthand: the problem of [`MpcSpec::random`].
pub fn mpc_instance(horizon: usize, seed: u64) -> MiqpProblem {
    MpcSpec::random(horizon, seed).build()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::miqp::{solve, Settings, Status};

    #[test]
    fn instances_fit_and_are_reproducible() {
        for seed in 0..20 {
            for h in [7, 10] {
                let spec = MpcSpec::random(h, seed);
                let p = spec.build();
                assert_eq!(p.num_vars(), spec.num_vars());
                assert!(p.num_vars() <= MAX_VARS, "{}", p.num_vars());
                assert!(!p.binaries().is_empty());
                assert_eq!(p, mpc_instance(h, seed));
            }
        }
    }

    #[test]
    fn a_small_instance_solves_and_avoids_obstacles() {
        // seed 2 at horizon 7 takes about 130 nodes
        let spec = MpcSpec::random(7, 2);
        let p = spec.build();
        let r = solve(&p, Settings::default()).unwrap();
        assert_eq!(r.status, Status::Optimal);
        let x = r.x.unwrap();
        assert!(p.max_violation(&x) <= 1e-6);
        // every step is outside every obstacle (some face separates it)
        for (o, ob) in spec.obstacles.iter().enumerate() {
            let [cx, cy, hw, hh, rot] = *ob;
            let (c, s) = (rot.cos(), rot.sin());
            for t in 1..=7 {
                let (px, py) = (x[3 * t], x[3 * t + 1]);
                let (dx, dy) = (px - cx, py - cy);
                let (a, b) = (c * dx + s * dy, -s * dx + c * dy);
                assert!(
                    a.abs() >= hw - 1e-5 || b.abs() >= hh - 1e-5,
                    "step {t} inside obstacle {o}"
                );
            }
        }
    }
}

//! What is read from, or put into, the variables of a built [`OptTraj`]: the solution read back from a
//! point ([`OptTrajSolution`], with its [`trajectory_cost`] and active extra rows), points carried
//! over from another problem ([`OptTraj::transfer_point`], [`OptTraj::embed_single_leg`]), binaries
//! guessed from a trajectory, the binaries' roles, and the problem with its variables named.

use super::{BinaryRole, OptTraj, OptTrajSpec};
use crate::miqp::MiqpProblem;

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

impl OptTraj {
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

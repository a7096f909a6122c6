//! The convex relaxation of a node, solved by one reusable clarabel solver per tree.
//!
//! The relaxation is laid out once, in clarabel's form `min 1/2 x'Px + q'x  s.t.  Ax + s = b, s in K`:
//!
//! 1. zero cone: equality rows, fixed continuous variables, and auxiliary variables that carry
//!    constant cone heads (so no cone row of `A` is all zero);
//! 2. nonnegative cone: each finite side of each inequality row, each finite continuous bound, and
//!    for **every binary two rows** `x_k <= u_k` and `-x_k <= -l_k`;
//! 3. one second-order cone per [`SocBlock`](super::problem::SocBlock).
//!
//! Branching only changes binary bounds, that is only entries of `b`, so every node is one
//! `update_b` and one `solve` on the same factorisation pattern (presolve is disabled, as data
//! updates require). Infinite bounds (or bounds of magnitude `>= 1e20`) get no row at all, so every
//! `b` entry is finite; all-zero linear rows are never emitted (an all-zero row that cannot hold makes
//! the relaxation trivially infeasible).
//!
//! The first attempt at every relaxation skips clarabel's iterative refinement unless
//! [`Settings::iterative_refinement`](super::Settings::iterative_refinement) asks for it (it is about half of
//! clarabel's time on the planner's problems); the retries always refine.
//!
//! Status mapping: `Solved` is trusted; `PrimalInfeasible` / `DualInfeasible` are trusted; the
//! reduced-accuracy `Almost*` statuses and the failures (`MaxIterations`, `NumericalError`,
//! `InsufficientProgress`, ...) trigger a retry with a freshly built solver (and then once more with
//! more iterations and stronger regularisation). Only a confirmed verdict prunes; a node that still
//! fails is reported as [`RelaxOutcome::Failed`] and is never treated as infeasible.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use super::error::{MiqpError, Result};
use super::problem::{ConeHead, LinearRow, MiqpProblem};

/// Bounds of at least this magnitude count as infinite in the relaxation.
pub(crate) const INFINITE_BOUND: f64 = 1e20;

/// The verdict on one relaxation.
#[derive(Clone, Debug)]
pub(crate) enum RelaxOutcome {
    /// Solved: the point (original variables only) and a lower bound on the objective (constant
    /// included).
    Solved { x: Vec<f64>, bound: f64 },
    /// Proven infeasible.
    Infeasible,
    /// Unbounded below.
    Unbounded,
    /// No verdict even after retries.
    Failed(SolverStatus),
}

/// One clarabel solver set up for a problem's relaxation, reused across nodes.
pub(crate) struct Relaxation {
    solver: DefaultSolver<f64>,
    p: CscMatrix<f64>,
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    settings: DefaultSettings<f64>,
    n: usize,
    constant: f64,
    ub_row: Vec<usize>,
    lb_row: Vec<usize>,
    trivially_infeasible: bool,
    /// Number of clarabel solves run so far (retries included).
    pub solves: u64,
}

fn finite_bound(v: f64) -> bool {
    v.is_finite() && v.abs() < INFINITE_BOUND
}

impl Relaxation {
    /// Lays out the relaxation of `problem` with the given (possibly tightened) rows; `binaries` lists
    /// the binary variables in slot order, with root bounds `bin_lo`/`bin_hi`.
    pub(crate) fn new(
        problem: &MiqpProblem,
        rows: &[LinearRow],
        binaries: &[usize],
        tol: f64,
        verbose: bool,
        feas_tol: f64,
        refine: bool,
    ) -> Result<Self> {
        let n = problem.num_vars();
        let mut trivially_infeasible = false;
        // triplets of A, row by row
        let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
        let mut b = Vec::new();
        let mut push_row = |coeffs: &[(usize, f64)], sign: f64, rhs: f64, b: &mut Vec<f64>| {
            let r = b.len();
            for &(j, v) in coeffs {
                ai.push(r);
                aj.push(j);
                av.push(sign * v);
            }
            b.push(rhs);
            r
        };
        let zero_ok = |l: f64, u: f64| l <= feas_tol * (1.0 + l.abs()) && u >= -feas_tol * (1.0 + u.abs());
        // auxiliary variables for constant cone heads
        let mut aux_const: Vec<f64> = Vec::new();
        let mut aux_of_cone: Vec<Option<usize>> = Vec::new();
        for cone in problem.cones() {
            if let ConeHead::Constant(r) = cone.head {
                aux_of_cone.push(Some(n + aux_const.len()));
                aux_const.push(r);
            } else {
                aux_of_cone.push(None);
            }
        }
        let mut ntot = n + aux_const.len();

        // 1. zero cone
        for row in rows.iter().filter(|r| r.is_equality()) {
            if row.coeffs.is_empty() {
                trivially_infeasible |= !zero_ok(row.lower, row.upper);
                continue;
            }
            push_row(&row.coeffs, 1.0, row.lower, &mut b);
        }
        for j in 0..n {
            let (l, u) = (problem.lower()[j], problem.upper()[j]);
            if !problem.is_binary(j) && l == u {
                push_row(&[(j, 1.0)], 1.0, l, &mut b);
            }
        }
        for (k, &r) in aux_const.iter().enumerate() {
            push_row(&[(n + k, 1.0)], 1.0, r, &mut b);
        }
        let n_zero = b.len();

        // 2. nonnegative cone
        for row in rows.iter().filter(|r| !r.is_equality()) {
            if row.coeffs.is_empty() {
                trivially_infeasible |= !zero_ok(row.lower, row.upper);
                continue;
            }
            if finite_bound(row.upper) {
                push_row(&row.coeffs, 1.0, row.upper, &mut b);
            }
            if finite_bound(row.lower) {
                push_row(&row.coeffs, -1.0, -row.lower, &mut b);
            }
        }
        for j in 0..n {
            let (l, u) = (problem.lower()[j], problem.upper()[j]);
            if problem.is_binary(j) || l == u {
                continue;
            }
            if finite_bound(u) {
                push_row(&[(j, 1.0)], 1.0, u, &mut b);
            }
            if finite_bound(l) {
                push_row(&[(j, -1.0)], 1.0, -l, &mut b);
            }
        }
        let mut ub_row = Vec::with_capacity(binaries.len());
        let mut lb_row = Vec::with_capacity(binaries.len());
        for &j in binaries {
            ub_row.push(push_row(&[(j, 1.0)], 1.0, 1.0, &mut b));
            lb_row.push(push_row(&[(j, -1.0)], 1.0, 0.0, &mut b));
        }
        let n_nonneg = b.len() - n_zero;

        // 3. second-order cones: s = (head, tail) = b - A x
        let mut cones = Vec::new();
        if n_zero > 0 {
            cones.push(SupportedConeT::ZeroConeT(n_zero));
        }
        if n_nonneg > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(n_nonneg));
        }
        for (cone, aux) in problem.cones().iter().zip(&aux_of_cone) {
            match (&cone.head, aux) {
                (ConeHead::Var { var, coef }, _) => push_row(&[(*var, *coef)], -1.0, 0.0, &mut b),
                (ConeHead::Constant(_), Some(a)) => push_row(&[(*a, 1.0)], -1.0, 0.0, &mut b),
                (ConeHead::Constant(_), None) => unreachable!("constant heads have an auxiliary"),
            };
            for &(j, c) in &cone.tail {
                push_row(&[(j, c)], -1.0, 0.0, &mut b);
            }
            cones.push(SupportedConeT::SecondOrderConeT(1 + cone.tail.len()));
        }

        if b.is_empty() {
            // clarabel needs at least one variable and one constraint: an auxiliary variable fixed
            // at 0 by one zero-cone row (not an all-zero row)
            push_row(&[(ntot, 1.0)], 1.0, 0.0, &mut b);
            ntot += 1;
            cones.push(SupportedConeT::ZeroConeT(1));
        }
        let m = b.len();
        let a = CscMatrix::new_from_triplets(m, ntot, ai, aj, av);
        let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
        for &(i, j, v) in problem.quadratic() {
            pi.push(i);
            pj.push(j);
            pv.push(v);
        }
        let p = CscMatrix::new_from_triplets(ntot, ntot, pi, pj, pv);
        let mut q = problem.linear().to_vec();
        q.resize(ntot, 0.0);

        let settings = DefaultSettings {
            verbose,
            presolve_enable: false,
            input_sparse_dropzeros: false,
            tol_gap_abs: tol,
            tol_gap_rel: tol,
            tol_feas: tol,
            ..DefaultSettings::default()
        };
        let first_settings = DefaultSettings {
            iterative_refinement_enable: refine,
            ..settings.clone()
        };
        let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, first_settings)
            .map_err(|e| MiqpError::Relaxation(e.to_string()))?;
        Ok(Relaxation {
            solver,
            p,
            q,
            a,
            b,
            cones,
            settings,
            n,
            constant: problem.constant(),
            ub_row,
            lb_row,
            trivially_infeasible,
            solves: 0,
        })
    }

    /// Solves the relaxation with binary slot `k` bounded to `[lo[k], hi[k]]`.
    pub(crate) fn solve(&mut self, lo: &[f64], hi: &[f64]) -> RelaxOutcome {
        if self.trivially_infeasible {
            return RelaxOutcome::Infeasible;
        }
        for k in 0..self.ub_row.len() {
            self.b[self.ub_row[k]] = hi[k];
            self.b[self.lb_row[k]] = -lo[k];
        }
        self.solves += 1;
        let first = match self.solver.update_b(&self.b) {
            Ok(()) => {
                self.solver.solve();
                self.solver.solution.status
            }
            // cannot happen with presolve disabled and zeros kept; fall through to a fresh solver
            Err(_) => SolverStatus::Unsolved,
        };
        match first {
            SolverStatus::Solved => return self.solved(false),
            SolverStatus::PrimalInfeasible => return RelaxOutcome::Infeasible,
            SolverStatus::DualInfeasible => return RelaxOutcome::Unbounded,
            _ => {}
        }
        // Retry: a fresh solver, then a fresh solver with more iterations and regularisation.
        let mut last = first;
        for attempt in 0..2 {
            let mut settings = self.settings.clone();
            if attempt == 1 {
                settings.max_iter = 1000;
                settings.static_regularization_constant = 1e-7;
                settings.iterative_refinement_max_iter = 50;
            }
            let Ok(mut fresh) = DefaultSolver::new(&self.p, &self.q, &self.a, &self.b, &self.cones, settings) else {
                continue;
            };
            self.solves += 1;
            fresh.solve();
            let st = fresh.solution.status;
            let confirmed_almost = matches!(
                (last, st),
                (SolverStatus::AlmostSolved, SolverStatus::AlmostSolved)
                    | (
                        SolverStatus::AlmostPrimalInfeasible | SolverStatus::PrimalInfeasible,
                        SolverStatus::AlmostPrimalInfeasible
                    )
                    | (SolverStatus::AlmostDualInfeasible, SolverStatus::AlmostDualInfeasible)
            );
            match st {
                SolverStatus::Solved => {
                    std::mem::swap(&mut self.solver, &mut fresh);
                    let out = self.solved(false);
                    std::mem::swap(&mut self.solver, &mut fresh);
                    return out;
                }
                SolverStatus::PrimalInfeasible => return RelaxOutcome::Infeasible,
                SolverStatus::DualInfeasible => return RelaxOutcome::Unbounded,
                _ if confirmed_almost || attempt == 1 => match st {
                    SolverStatus::AlmostSolved => {
                        std::mem::swap(&mut self.solver, &mut fresh);
                        let out = self.solved(true);
                        std::mem::swap(&mut self.solver, &mut fresh);
                        return out;
                    }
                    SolverStatus::AlmostPrimalInfeasible if confirmed_almost => return RelaxOutcome::Infeasible,
                    SolverStatus::AlmostDualInfeasible if confirmed_almost => return RelaxOutcome::Unbounded,
                    _ => {}
                },
                _ => {}
            }
            last = st;
        }
        RelaxOutcome::Failed(last)
    }

    fn solved(&self, reduced_accuracy: bool) -> RelaxOutcome {
        let sol = &self.solver.solution;
        let x = sol.x[..self.n].to_vec();
        let mut bound = sol.obj_val.min(sol.obj_val_dual) + self.constant;
        if reduced_accuracy {
            // a reduced-accuracy bound is widened by its own duality gap
            bound -= (sol.obj_val - sol.obj_val_dual).abs();
        }
        RelaxOutcome::Solved { x, bound }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::miqp::problem::ProblemBuilder;

    fn relax(p: &MiqpProblem) -> Relaxation {
        let bins = p.binaries();
        Relaxation::new(p, p.rows(), &bins, 1e-9, false, 1e-6, false).unwrap()
    }

    #[test]
    fn node_updates_move_the_optimum() {
        // min (x - 0.3)^2 + y with y binary and x <= y: relaxation y = 0.3... ; fixing y changes it
        let mut b = ProblemBuilder::new(2);
        b.quadratic(0, 0, 2.0).linear(0, -0.6).constant(0.09).linear(1, 0.1);
        b.le(&[(0, 1.0), (1, -1.0)], 0.0);
        b.binary(1);
        let p = b.build().unwrap();
        let mut r = relax(&p);
        let RelaxOutcome::Solved { bound, x } = r.solve(&[0.0], &[0.0]) else {
            panic!()
        };
        let objective = p.objective(&x);
        // y = 0 -> x <= 0 -> (0 - 0.3)^2 = 0.09
        assert!((objective - 0.09).abs() < 1e-7, "{objective} {x:?}");
        assert!(bound <= objective + 1e-9);
        let RelaxOutcome::Solved { x, .. } = r.solve(&[1.0], &[1.0]) else {
            panic!()
        };
        let objective = p.objective(&x);
        assert!((objective - 0.1).abs() < 1e-7);
        assert_eq!(r.solves, 2);
    }

    #[test]
    fn infeasible_and_zero_rows() {
        let mut b = ProblemBuilder::new(2);
        b.ge(&[(0, 1.0), (1, 1.0)], 3.0);
        b.bounds(0, 0.0, 1.0).binary(1);
        b.le(&[], 1.0); // an all-zero row that holds
        let p = b.build().unwrap();
        let mut r = relax(&p);
        assert!(matches!(r.solve(&[0.0], &[1.0]), RelaxOutcome::Infeasible));

        let mut b = ProblemBuilder::new(1);
        b.bounds(0, 0.0, 1.0);
        b.ge(&[(0, 0.0)], 1.0); // all-zero row 0 >= 1 cannot hold
        let p = b.build().unwrap();
        let mut r = relax(&p);
        assert!(matches!(r.solve(&[], &[]), RelaxOutcome::Infeasible));
        assert_eq!(r.solves, 0);
    }

    #[test]
    fn cones_with_constant_heads() {
        // min -x - y  s.t. ||(x, y)|| <= 1  -> -sqrt(2)
        let mut b = ProblemBuilder::new(2);
        b.linear(0, -1.0).linear(1, -1.0);
        b.soc(ConeHead::Constant(1.0), &[(0, 1.0), (1, 1.0)]);
        let p = b.build().unwrap();
        let mut r = relax(&p);
        let RelaxOutcome::Solved { x, bound } = r.solve(&[], &[]) else {
            panic!()
        };
        let objective = p.objective(&x);
        assert!((bound + 2f64.sqrt()).abs() < 1e-7, "{bound}");
        assert!((objective + 2f64.sqrt()).abs() < 1e-7, "{objective}");
    }

    #[test]
    fn unbounded_is_reported() {
        let mut b = ProblemBuilder::new(1);
        b.linear(0, -1.0);
        let p = b.build().unwrap();
        let mut r = relax(&p);
        assert!(matches!(r.solve(&[], &[]), RelaxOutcome::Unbounded));
    }
}

#[cfg(test)]
mod edge_tests {
    use crate::miqp::problem::ProblemBuilder;
    use crate::miqp::{solve, Settings, Status};

    #[test]
    fn unconstrained_and_empty_problems() {
        // no rows, no bounds: min x^2 - x
        let mut b = ProblemBuilder::new(1);
        b.quadratic(0, 0, 2.0).linear(0, -1.0);
        let r = solve(&b.build().unwrap(), Settings::default()).unwrap();
        assert_eq!(r.status, Status::Optimal);
        assert!((r.objective.unwrap() + 0.25).abs() < 1e-8);
        // no variables at all: the objective is the constant
        let mut b = ProblemBuilder::new(0);
        b.constant(2.5);
        let r = solve(&b.build().unwrap(), Settings::default()).unwrap();
        assert_eq!(r.status, Status::Optimal);
        assert_eq!(r.objective, Some(2.5));
    }
}

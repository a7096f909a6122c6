//! The layout of a [`Relaxation`]: the rows, cones and objective clarabel is given for a problem.
//!
//! The relaxation is laid out once, in clarabel's form `min 1/2 x'Px + q'x  s.t.  Ax + s = b, s in K`:
//!
//! 1. zero cone: equality rows and fixed continuous variables;
//! 2. nonnegative cone: each finite side of each inequality row that the variable bounds do not
//!    already imply, each finite continuous bound that the rows do not imply
//!    ([`ProblemBuilder::implied_bounds`](crate::miqp::ProblemBuilder::implied_bounds)), and for
//!    **every free binary two rows** `x_k <= u_k` and `-x_k <= -l_k`;
//! 3. one second-order cone per [`SocBlock`](crate::miqp::problem::SocBlock); a constant head is a
//!    row without entries (`s_0 = r`).
//!
//! Every row is a column of clarabel's KKT system, and the cost of an interior-point iteration
//! (the factorisation above all) grows with their number: on the planner's problems, leaving out the
//! bound rows the rate rows and force discs imply took about a fifth of the rows away
//! (BENCHMARKS.md, issue 6).
//!
//! Binaries fixed at the root (by their bounds or by propagation; on an MPC step about half of them,
//! the faces that cannot be reached) are **eliminated**: their columns are left out and their terms
//! move into the right-hand sides and the objective, which about halves the cost of one relaxation on
//! the cluttered scene's steps (BENCHMARKS.md, issue 6).
//!
//! Infinite bounds (or bounds of magnitude `>= 1e20`) get no row at all, so every `b` entry is
//! finite; all-zero linear rows are never emitted (an all-zero row that cannot hold makes the
//! relaxation trivially infeasible).
//!
//! Every continuous column is measured from a centre, the minimiser of its own diagonal cost term
//! clamped into its bounds ([`centre`]): the planner's costs track a reference in world coordinates,
//! and about that reference the objective clarabel sees is about the MIQP's own instead of hundreds of
//! times it, so clarabel's relative gap tolerance is relative to the MIQP's objective. The bound and
//! point reported are in the problem's own variables.

use std::sync::atomic::{AtomicBool, AtomicU64};
use std::sync::Arc;

use clarabel::solver::{DefaultSettings, DefaultSolver, SupportedConeT};

use super::{install_callback, FirstAttempt, Relaxation, INFINITE_BOUND};
use crate::miqp::csc;
use crate::miqp::error::{MiqpError, Result};
use crate::miqp::problem::{ConeHead, LinearRow, MiqpProblem};

fn finite_bound(v: f64) -> bool {
    v.is_finite() && v.abs() < INFINITE_BOUND
}

/// The value a continuous column is measured from: the minimiser of its own diagonal term
/// `1/2 p z^2 + q z` (0 without one), clamped into its bounds.
///
/// The planner's costs track a reference in world coordinates, so clarabel's objective without the
/// problem's constant is hundreds of times the MIQP objective, and its relative gap tolerance then
/// means hundreds of times less accuracy in the bound. Measured from the reference, the objective
/// clarabel sees is about the MIQP's own.
fn centre(q: f64, p: f64, lower: f64, upper: f64) -> f64 {
    let c = if p > 0.0 { -q / p } else { 0.0 };
    let c = if finite_bound(upper) { c.min(upper) } else { c };
    if finite_bound(lower) {
        c.max(lower)
    } else {
        c
    }
}

impl Relaxation {
    /// Lays out the relaxation of `problem` with the given (possibly tightened) rows; `binaries` lists
    /// the binary variables in slot order. `fixed[j] = Some(v)` eliminates variable `j` at the value
    /// `v` (binaries fixed at the root): its column is left out, its terms move into the right-hand
    /// sides and the objective, and rows left without a variable are checked once and dropped; so are
    /// inequality sides implied by the variable bounds. A fixed variable that appears in a cone is kept.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        problem: &MiqpProblem,
        rows: &[LinearRow],
        binaries: &[usize],
        fixed: &[Option<f64>],
        tol: f64,
        verbose: bool,
        feas_tol: f64,
        first: FirstAttempt,
    ) -> Result<Self> {
        let n = problem.num_vars();
        let mut in_cone = vec![false; n];
        for cone in problem.cones() {
            if let ConeHead::Var { var, .. } = cone.head {
                in_cone[var] = true;
            }
            for &(j, _) in &cone.tail {
                in_cone[j] = true;
            }
        }
        // the problem's columns, and one spare column for a problem without any row
        let value: Vec<Option<f64>> = (0..n + 1)
            .map(|j| fixed.get(j).copied().flatten().filter(|_| j < n && !in_cone[j]))
            .collect();
        let mut col_of = vec![usize::MAX; n + 1];
        let mut ncol = 0;
        for j in 0..n {
            if value[j].is_none() {
                col_of[j] = ncol;
                ncol += 1;
            }
        }
        col_of[n] = ncol; // the spare column, used only when there is no row at all
        let infeasible = std::cell::Cell::new(false);
        // triplets of A, row by row
        let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
        let mut b = Vec::new();
        // One row `sign * coeffs . x + s = rhs` (index `n` is the spare column); eliminated
        // variables move into `rhs`. A row left without a variable is not emitted: when it does not
        // hold, the relaxation is infeasible.
        let mut push_row = |coeffs: &[(usize, f64)], sign: f64, rhs: f64, zero: bool, b: &mut Vec<f64>| {
            let mut rhs = rhs;
            let mut any = false;
            for &(j, v) in coeffs {
                match value[j] {
                    Some(x) => rhs -= sign * v * x,
                    None => any = true,
                }
            }
            if !any {
                let t = feas_tol * (1.0 + rhs.abs());
                if !(if zero { rhs.abs() <= t } else { rhs >= -t }) {
                    infeasible.set(true);
                }
                return None;
            }
            let r = b.len();
            for &(j, v) in coeffs {
                if value[j].is_none() {
                    ai.push(r);
                    aj.push(col_of[j]);
                    av.push(sign * v);
                }
            }
            b.push(rhs);
            Some(r)
        };
        let (lower, upper) = (problem.lower(), problem.upper());
        // the bounds the relaxation has rows for: a side the rows imply gets none
        // ([`ProblemBuilder::implied_bounds`](crate::miqp::ProblemBuilder::implied_bounds))
        let row_bound = |j: usize| {
            let (il, iu) = problem.bound_implied(j);
            (
                if il { f64::NEG_INFINITY } else { lower[j] },
                if iu { f64::INFINITY } else { upper[j] },
            )
        };
        // the range of `coeffs . x` over the variable bounds (the relaxation's own bound rows; not
        // the implied ones, or a row and the bound it implies could each be left out for the other)
        let range = |coeffs: &[(usize, f64)]| {
            coeffs.iter().fold((0.0, 0.0), |(lo, hi), &(j, a)| {
                let (l, u) = match value[j] {
                    Some(x) => (x, x),
                    None if problem.is_binary(j) => (0.0, 1.0),
                    None => row_bound(j),
                };
                if a > 0.0 {
                    (lo + a * l, hi + a * u)
                } else {
                    (lo + a * u, hi + a * l)
                }
            })
        };
        let zero_ok = |l: f64, u: f64| l <= feas_tol * (1.0 + l.abs()) && u >= -feas_tol * (1.0 + u.abs());

        // 1. zero cone
        for row in rows.iter().filter(|r| r.is_equality()) {
            if row.coeffs.is_empty() {
                infeasible.set(infeasible.get() || !zero_ok(row.lower, row.upper));
                continue;
            }
            push_row(&row.coeffs, 1.0, row.lower, true, &mut b);
        }
        for j in 0..n {
            let (l, u) = (lower[j], upper[j]);
            if !problem.is_binary(j) && l == u {
                push_row(&[(j, 1.0)], 1.0, l, true, &mut b);
            }
        }
        let n_zero = b.len();

        // 2. nonnegative cone; sides implied by the variable bounds are left out
        for row in rows.iter().filter(|r| !r.is_equality()) {
            if row.coeffs.is_empty() {
                infeasible.set(infeasible.get() || !zero_ok(row.lower, row.upper));
                continue;
            }
            let (lo, hi) = range(&row.coeffs);
            if finite_bound(row.upper) && !(hi.is_finite() && hi <= row.upper) {
                push_row(&row.coeffs, 1.0, row.upper, false, &mut b);
            }
            if finite_bound(row.lower) && !(lo.is_finite() && lo >= row.lower) {
                push_row(&row.coeffs, -1.0, -row.lower, false, &mut b);
            }
        }
        for j in 0..n {
            if problem.is_binary(j) || lower[j] == upper[j] {
                continue;
            }
            let (l, u) = row_bound(j);
            if finite_bound(u) {
                push_row(&[(j, 1.0)], 1.0, u, false, &mut b);
            }
            if finite_bound(l) {
                push_row(&[(j, -1.0)], 1.0, -l, false, &mut b);
            }
        }
        let mut ub_row = Vec::with_capacity(binaries.len());
        let mut lb_row = Vec::with_capacity(binaries.len());
        for &j in binaries {
            if value[j].is_some() {
                ub_row.push(usize::MAX);
                lb_row.push(usize::MAX);
                continue;
            }
            ub_row.push(push_row(&[(j, 1.0)], 1.0, 1.0, false, &mut b).unwrap_or(usize::MAX));
            lb_row.push(push_row(&[(j, -1.0)], 1.0, 0.0, false, &mut b).unwrap_or(usize::MAX));
        }
        let n_nonneg = b.len() - n_zero;

        // 3. second-order cones: s = (head, tail) = b - A x (their variables are never eliminated)
        let mut cones = Vec::new();
        if n_zero > 0 {
            cones.push(SupportedConeT::ZeroConeT(n_zero));
        }
        if n_nonneg > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(n_nonneg));
        }
        for cone in problem.cones() {
            match cone.head {
                ConeHead::Var { var, coef } => {
                    push_row(&[(var, coef)], -1.0, 0.0, false, &mut b);
                }
                ConeHead::Constant(r) => b.push(r),
            }
            for &(j, c) in &cone.tail {
                push_row(&[(j, c)], -1.0, 0.0, false, &mut b);
            }
            cones.push(SupportedConeT::SecondOrderConeT(1 + cone.tail.len()));
        }

        let mut ntot = ncol;
        if b.is_empty() {
            // clarabel needs at least one variable and one constraint: the spare column fixed at 0
            // by one zero-cone row (not an all-zero row)
            push_row(&[(n, 1.0)], 1.0, 0.0, true, &mut b);
            ntot += 1;
            cones.push(SupportedConeT::ZeroConeT(1));
        }
        let trivially_infeasible = infeasible.get();
        let m = b.len();
        // the objective with the eliminated variables substituted
        let mut constant = problem.constant();
        let mut q = vec![0.0; ntot];
        for (j, &qj) in problem.linear().iter().enumerate() {
            match value[j] {
                Some(x) => constant += qj * x,
                None => q[col_of[j]] += qj,
            }
        }
        let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
        for &(i, j, v) in problem.quadratic() {
            match (value[i], value[j]) {
                (None, None) => {
                    pi.push(col_of[i]);
                    pj.push(col_of[j]);
                    pv.push(v);
                }
                (Some(xi), Some(xj)) => constant += if i == j { 0.5 * v * xi * xi } else { v * xi * xj },
                (None, Some(xj)) => q[col_of[i]] += v * xj,
                (Some(xi), None) => q[col_of[j]] += v * xi,
            }
        }
        // The relaxation is solved for `z = x - centre`: see [`centre`]. Binary columns (whose rows
        // each node rewrites) and the spare column stay at 0.
        let mut shift = vec![0.0; ntot];
        let mut diag = vec![0.0; ntot];
        for k in 0..pi.len() {
            if pi[k] == pj[k] {
                diag[pi[k]] += pv[k];
            }
        }
        for j in 0..n {
            let c = col_of[j];
            if c != usize::MAX && !problem.is_binary(j) {
                shift[c] = centre(q[c], diag[c], lower[j], upper[j]);
            }
        }
        if shift.iter().any(|&v| v != 0.0) {
            // f(centre + z) = f(centre) + (q + P centre)'z + 1/2 z'Pz;  A(centre + z) + s = b
            let mut pc = vec![0.0; ntot];
            for k in 0..pi.len() {
                let (i, j, v) = (pi[k], pj[k], pv[k]);
                pc[i] += v * shift[j];
                if i != j {
                    pc[j] += v * shift[i];
                }
            }
            for c in 0..ntot {
                constant += q[c] * shift[c] + 0.5 * pc[c] * shift[c];
                q[c] += pc[c];
            }
            for k in 0..ai.len() {
                b[ai[k]] -= av[k] * shift[aj[k]];
            }
        }
        let a = csc::from_triplets(m, ntot, &ai, &aj, &av);
        let p = csc::from_triplets(ntot, ntot, &pi, &pj, &pv);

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
            iterative_refinement_enable: first.refine,
            equilibrate_enable: first.equilibrate,
            ..settings.clone()
        };
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, first_settings)
            .map_err(|e| MiqpError::Relaxation(e.to_string()))?;
        let cut = Arc::new(AtomicU64::new(f64::INFINITY.to_bits()));
        let abort = Arc::new(AtomicBool::new(false));
        install_callback(&mut solver, &cut, &abort);
        // the box of every feasible point of the node, in clarabel's variables: continuous columns
        // within their bounds less the centre (implied bounds included: they hold at every feasible
        // point, with or without their rows), binaries within the node's bounds (set per solve), the
        // spare column at 0
        let mut col_lo = vec![0.0; ntot];
        let mut col_hi = vec![0.0; ntot];
        for j in 0..n {
            let c = col_of[j];
            if c == usize::MAX || c >= ntot || problem.is_binary(j) {
                continue;
            }
            let inf = |v: f64, s: f64| if finite_bound(v) { v - shift[c] } else { s };
            col_lo[c] = inf(lower[j], f64::NEG_INFINITY);
            col_hi[c] = inf(upper[j], f64::INFINITY);
        }
        let bin_col: Vec<usize> = binaries
            .iter()
            .map(|&j| if value[j].is_some() { usize::MAX } else { col_of[j] })
            .collect();
        Ok(Relaxation {
            solver,
            p,
            q,
            a,
            b,
            cones,
            settings,
            n,
            col_of,
            value,
            constant,
            shift,
            ub_row,
            lb_row,
            trivially_infeasible,
            cut,
            abort,
            col_lo,
            col_hi,
            bin_col,
            work: (Vec::new(), Vec::new()),
            solves: 0,
            iterations: 0,
            early_stops: 0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{relax, PLAIN};
    use super::super::RelaxOutcome;
    use super::*;
    use crate::miqp::problem::ProblemBuilder;

    #[test]
    fn eliminated_variables_give_the_same_relaxation() {
        // min (x - 0.3)^2 + 0.1 y + 0.5 x z + 0.5 z^2 + z  s.t. x <= y, x + z <= 1.5, x - 3 z >= -3,
        // z <= 2, y, z binary: fixing z = 1 by elimination must give the bound and point of fixing it
        // by its bound rows; the rows x - 3 z >= -3 (then x >= 0, implied by x's bound) and z <= 2 are
        // left out
        let mut b = ProblemBuilder::new(3);
        b.quadratic(0, 0, 2.0).linear(0, -0.6).constant(0.09).linear(1, 0.1);
        b.quadratic(0, 2, 0.5).quadratic(2, 2, 1.0).linear(2, 1.0);
        b.le(&[(0, 1.0), (1, -1.0)], 0.0);
        b.le(&[(2, 1.0)], 2.0);
        b.le(&[(0, 1.0), (2, 1.0)], 1.5);
        b.ge(&[(0, 1.0), (2, -3.0)], -3.0);
        b.bounds(0, 0.0, 2.0).binary(1).binary(2);
        let p = b.build().unwrap();
        let bins = p.binaries();
        let mut full = relax(&p);
        let mut fixed = vec![None; 3];
        fixed[2] = Some(1.0);
        let mut elim = Relaxation::new(&p, p.rows(), &bins, &fixed, 1e-9, false, 1e-6, PLAIN).unwrap();
        assert!(
            elim.a.m < full.a.m && elim.a.n < full.a.n,
            "{} x {}",
            elim.a.m,
            elim.a.n
        );
        for (lo, hi) in [
            ([0.0, 1.0], [1.0, 1.0]),
            ([1.0, 1.0], [1.0, 1.0]),
            ([0.0, 1.0], [0.0, 1.0]),
        ] {
            let (RelaxOutcome::Solved { x: xf, bound: bf }, RelaxOutcome::Solved { x: xe, bound: be }) =
                (full.solve(&lo, &hi), elim.solve(&lo, &hi))
            else {
                panic!()
            };
            assert!((bf - be).abs() < 1e-7, "{bf} vs {be}");
            assert_eq!(xe[2], 1.0);
            // The two solves start from different centres (z's terms move into x's linear one), so
            // their interior-point paths differ. In the first case the optimum x = y = 0 is degenerate:
            // the objective is flat along x = y there, so a gap of 1e-9 leaves the point known only to
            // about its square root.
            for j in 0..3 {
                assert!((xf[j] - xe[j]).abs() < 2.0 * 1e-9f64.sqrt(), "{xf:?} vs {xe:?}");
            }
        }
        // an eliminated value that breaks a row left without a variable (z <= 2 with z = 3) makes the
        // relaxation infeasible without a solve
        let mut bad = vec![None; 3];
        bad[2] = Some(3.0);
        let mut r = Relaxation::new(&p, p.rows(), &bins, &bad, 1e-9, false, 1e-6, PLAIN).unwrap();
        assert!(matches!(r.solve(&[0.0, 1.0], &[1.0, 1.0]), RelaxOutcome::Infeasible));
        assert_eq!(r.solves, 0);
    }

    #[test]
    fn a_far_reference_leaves_the_bound_accurate() {
        // min (x - 1000)^2 + (y - 2000)^2  s.t.  x + y <= 2999: optimum 0.5 at x = 999.5, y = 1999.5.
        // clarabel would see -5e6 without the centre, and its relative gap 1e-9 would then allow an
        // error of about 5e-3 in the bound.
        let mut b = ProblemBuilder::new(2);
        b.quadratic(0, 0, 2.0)
            .linear(0, -2000.0)
            .quadratic(1, 1, 2.0)
            .linear(1, -4000.0);
        b.constant(5e6).le(&[(0, 1.0), (1, 1.0)], 2999.0);
        let p = b.build().unwrap();
        let mut r = relax(&p);
        let RelaxOutcome::Solved { x, bound } = r.solve(&[], &[]) else {
            panic!()
        };
        assert!((bound - 0.5).abs() < 1e-8, "{bound}");
        assert!((x[0] - 999.5).abs() < 1e-6 && (x[1] - 1999.5).abs() < 1e-6, "{x:?}");
        assert!((p.objective(&x) - 0.5).abs() < 1e-8);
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
    fn implied_bounds_get_no_rows_and_keep_the_optimum() {
        // min (x - 3)^2 + (y - 3)^2 + z  s.t.  x + y <= 1 + z, ||(x, y)|| <= 5, x, y in [0, 2], z
        // binary: the row with y >= 0 and z <= 1 implies x <= 2; nothing implies y <= 2 (the disc
        // allows 5), so only x's upper bound is declared
        let build = |declare: bool| {
            let mut b = ProblemBuilder::new(3);
            b.quadratic(0, 0, 2.0)
                .linear(0, -6.0)
                .quadratic(1, 1, 2.0)
                .linear(1, -6.0)
                .constant(18.0);
            b.linear(2, 1.0).binary(2);
            b.bounds(0, 0.0, 2.0).bounds(1, 0.0, 2.0);
            b.le(&[(0, 1.0), (1, 1.0), (2, -1.0)], 1.0);
            b.soc(ConeHead::Constant(5.0), &[(0, 1.0), (1, 1.0)]);
            if declare {
                b.implied_bounds(0, false, true);
            }
            b.build().unwrap()
        };
        let (plain, declared) = (build(false), build(true));
        assert_eq!(declared.bound_implied(0), (false, true));
        assert_eq!(declared.bound_implied(1), (false, false));
        let (mut rp, mut rd) = (relax(&plain), relax(&declared));
        assert_eq!(rd.b.len() + 1, rp.b.len(), "one bound row fewer");
        for (lo, hi) in [(0.0, 1.0), (0.0, 0.0), (1.0, 1.0)] {
            let (RelaxOutcome::Solved { bound: bp, .. }, RelaxOutcome::Solved { bound: bd, x }) =
                (rp.solve(&[lo], &[hi]), rd.solve(&[lo], &[hi]))
            else {
                panic!()
            };
            assert!((bp - bd).abs() < 1e-7, "{bp} {bd}");
            assert!(x[0] <= 2.0 + 1e-9 && declared.max_violation(&x) < 1e-7, "{x:?}");
        }
    }

    #[test]
    fn a_wrong_implied_bound_only_loosens_the_relaxation() {
        // min (x - 3)^2  s.t. x in [0, 1]: the bound x <= 1 is declared implied, but nothing implies
        // it; the relaxation without its row is a looser one, so its bound stays valid (<= 4) and its
        // point is caught by the bound check
        let mut b = ProblemBuilder::new(1);
        b.quadratic(0, 0, 2.0).linear(0, -6.0).constant(9.0).bounds(0, 0.0, 1.0);
        b.le(&[(0, 1.0)], 10.0);
        b.implied_bounds(0, false, true);
        let p = b.build().unwrap();
        let RelaxOutcome::Solved { bound, x } = relax(&p).solve(&[], &[]) else {
            panic!()
        };
        assert!(bound <= 4.0 && bound.abs() < 1e-7, "{bound}");
        assert!(p.max_violation(&x) > 1.0, "{x:?}");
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

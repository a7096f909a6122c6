//! A certified lower bound on a relaxation's optimum from any primal-dual point, so that an
//! interior-point solve of a node can stop as soon as the node is proven not to beat the incumbent.
//!
//! For `min 1/2 x'Px + q'x  s.t.  Ax + s = b, s in K, l <= x <= u` (the box is implied by rows of `A`,
//! the variable bounds), any multiplier `y` in the dual cone `K*` and any point `x0` give, for every
//! feasible `x`,
//!
//! ```text
//! f(x) >= f(x) - y'(b - Ax)                         (y's >= 0)
//!      >= r'x - 1/2 x0'Px0 - b'y,   r = P x0 + q + A'y   (f convex: 1/2 x'Px >= (P x0)'x - 1/2 x0'Px0)
//!      >= sum_j min(r_j l_j, r_j u_j) - 1/2 x0'Px0 - b'y.
//! ```
//!
//! The bound is exact at an optimal primal-dual pair (`r = 0`, no duality gap) and valid at every
//! iterate; `y` is first projected onto `K*` (clamped to `>= 0` on the nonnegative cone, its head raised
//! to the tail's norm on a second-order cone), so the certificate does not rest on the solver's
//! iterates being interior. The idea, stopping a node's convex solve once a valid bound shows the node
//! cannot beat the incumbent, is the one studied in "Early termination of convex QP solvers in
//! mixed-integer programming for real-time decision making" (IEEE Control Systems Letters, 2021);
//! the bound here is the Lagrangian one above, valid at any iterate of any solver.

use clarabel::algebra::CscMatrix;
use clarabel::solver::SupportedConeT;

/// The data of a relaxation in clarabel's form.
pub(crate) struct ConicData<'a> {
    /// Upper triangle of `P`.
    pub p: &'a CscMatrix<f64>,
    pub q: &'a [f64],
    pub a: &'a CscMatrix<f64>,
    pub b: &'a [f64],
    pub cones: &'a [SupportedConeT<f64>],
}

/// `y` (the solver's `z`) projected onto the dual cone of `cones`, written into `y`.
fn project_dual(cones: &[SupportedConeT<f64>], z: &[f64], y: &mut [f64]) {
    y.copy_from_slice(z);
    let mut at = 0;
    for cone in cones {
        match *cone {
            SupportedConeT::ZeroConeT(n) => at += n,
            SupportedConeT::NonnegativeConeT(n) => {
                y[at..at + n].iter_mut().for_each(|v| *v = v.max(0.0));
                at += n;
            }
            SupportedConeT::SecondOrderConeT(n) => {
                let tail = y[at + 1..at + n].iter().map(|v| v * v).sum::<f64>().sqrt();
                y[at] = y[at].max(tail);
                at += n;
            }
            // no other cone is emitted by the relaxation; without a projection the bound is not
            // certified, so none is claimed
            _ => y.iter_mut().for_each(|v| *v = f64::NAN),
        }
    }
}

/// The certified lower bound (see the module docs) at the point `x` with the multiplier `z`, the box
/// `lo <= x <= hi` holding for every feasible point; `-inf` when a column with a nonzero reduced cost
/// has an infinite bound on the side it pulls to. `work` holds `y` and `r` (resized here).
pub(crate) fn lagrangian_bound(
    d: &ConicData,
    lo: &[f64],
    hi: &[f64],
    x: &[f64],
    z: &[f64],
    work: &mut (Vec<f64>, Vec<f64>),
) -> f64 {
    let (y, r) = work;
    y.resize(z.len(), 0.0);
    r.resize(x.len(), 0.0);
    project_dual(d.cones, z, y);
    r.copy_from_slice(d.q);
    // r += P x (P symmetric, upper triangle stored), and x'Px
    let mut xpx = 0.0;
    for col in 0..d.p.n {
        for k in d.p.colptr[col]..d.p.colptr[col + 1] {
            let (row, v) = (d.p.rowval[k], d.p.nzval[k]);
            r[row] += v * x[col];
            if row != col {
                r[col] += v * x[row];
                xpx += 2.0 * v * x[row] * x[col];
            } else {
                xpx += v * x[col] * x[col];
            }
        }
    }
    // r += A'y, and b'y
    for (col, rc) in r.iter_mut().enumerate().take(d.a.n) {
        for k in d.a.colptr[col]..d.a.colptr[col + 1] {
            *rc += d.a.nzval[k] * y[d.a.rowval[k]];
        }
    }
    let by: f64 = d.b.iter().zip(y.iter()).map(|(b, y)| b * y).sum();
    let mut bound = -0.5 * xpx - by;
    let mut size = (0.5 * xpx).abs() + d.b.iter().zip(y.iter()).map(|(b, y)| (b * y).abs()).sum::<f64>();
    for j in 0..r.len() {
        let side = if r[j] > 0.0 {
            lo[j]
        } else if r[j] < 0.0 {
            hi[j]
        } else {
            continue;
        };
        if !side.is_finite() {
            return f64::NEG_INFINITY;
        }
        bound += r[j] * side;
        size += (r[j] * side).abs();
    }
    if !bound.is_finite() {
        return f64::NEG_INFINITY;
    }
    // rounding in the sums: a few ulps of the terms' magnitudes
    bound - 1e-12 * size
}

#[cfg(test)]
mod tests {
    use super::*;
    use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus};
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    /// `P`, `q`, `A`, `b` and the cones of a problem in clarabel's form.
    type Conic = (
        CscMatrix<f64>,
        Vec<f64>,
        CscMatrix<f64>,
        Vec<f64>,
        Vec<SupportedConeT<f64>>,
    );

    /// min 1/2 |x - c|^2 + x0 x1 / 4 over the box [-1, 2]^3, with x0 + x1 + x2 >= 1 and |(x1, x2)| <= 1.5
    fn problem(c: [f64; 3]) -> Conic {
        let p = CscMatrix::new_from_triplets(3, 3, vec![0, 1, 2, 0], vec![0, 1, 2, 1], vec![1.0, 1.0, 1.0, 0.25]);
        let q = vec![-c[0], -c[1], -c[2]];
        // rows: -(x0 + x1 + x2) <= -1; x_j <= 2; -x_j <= 1; SOC (1.5, x1, x2): s = (1.5, -x1, -x2)
        let (mut ai, mut aj, mut av) = (vec![0, 0, 0], vec![0, 1, 2], vec![-1.0, -1.0, -1.0]);
        let mut b = vec![-1.0];
        for j in 0..3 {
            ai.extend([1 + 2 * j, 2 + 2 * j]);
            aj.extend([j, j]);
            av.extend([1.0, -1.0]);
            b.extend([2.0, 1.0]);
        }
        ai.extend([8, 9]);
        aj.extend([1, 2]);
        av.extend([1.0, 1.0]);
        b.extend([1.5, 0.0, 0.0]);
        let a = CscMatrix::new_from_triplets(10, 3, ai, aj, av);
        let cones = vec![SupportedConeT::NonnegativeConeT(7), SupportedConeT::SecondOrderConeT(3)];
        (p, q, a, b, cones)
    }

    #[test]
    fn the_bound_is_exact_at_the_optimum_and_below_it_everywhere_else() {
        let mut rng = StdRng::seed_from_u64(7);
        let (lo, hi) = (vec![-1.0; 3], vec![2.0; 3]);
        for case in 0..20 {
            let c = [
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
            ];
            let (p, q, a, b, cones) = problem(c);
            let settings = DefaultSettings {
                verbose: false,
                tol_gap_abs: 1e-10,
                tol_gap_rel: 1e-10,
                tol_feas: 1e-10,
                ..DefaultSettings::default()
            };
            let mut s = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).unwrap();
            s.solve();
            assert_eq!(s.solution.status, SolverStatus::Solved, "case {case}");
            let opt = s.solution.obj_val;
            let d = ConicData {
                p: &p,
                q: &q,
                a: &a,
                b: &b,
                cones: &cones,
            };
            let mut work = (Vec::new(), Vec::new());
            let at_opt = lagrangian_bound(&d, &lo, &hi, &s.solution.x, &s.solution.z, &mut work);
            assert!(
                at_opt <= opt + 1e-9 && at_opt >= opt - 1e-6,
                "case {case}: {at_opt} against {opt}"
            );
            // any point and any multiplier, also outside the dual cone (projected): never above
            for _ in 0..200 {
                let x: Vec<f64> = (0..3).map(|_| rng.random_range(-2.0..3.0)).collect();
                let z: Vec<f64> = (0..10).map(|_| rng.random_range(-1.0..2.0)).collect();
                let v = lagrangian_bound(&d, &lo, &hi, &x, &z, &mut work);
                assert!(v <= opt + 1e-9, "case {case}: {v} above the optimum {opt}");
            }
            // an infinite bound on the side a reduced cost pulls to gives no bound
            let z = vec![0.0; 10];
            let x = vec![0.0; 3];
            let v = lagrangian_bound(&d, &[f64::NEG_INFINITY; 3], &[f64::INFINITY; 3], &x, &z, &mut work);
            assert!(q.iter().all(|&v| v == 0.0) || v == f64::NEG_INFINITY);
        }
    }
}

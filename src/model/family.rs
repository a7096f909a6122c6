//! The model-family seam: what a dynamics family must provide for the compiler to build its
//! log-density, simulator and linearisation.
//!
//! A family is one file implementing [`Family`]:
//! - its parameter table (the names of `priors:` in object files), with the two noise scales
//!   (`noise_v`, `noise_w`) last;
//! - the explicit-Euler velocity update [`Family::next_velocity`], generic over [`Scalar`] so the
//!   same code yields values and exact Jacobians (dual numbers);
//! - optionally, the *linear structure* of its residual: a monomial vector `psi(theta)`
//!   ([`Family::monomials`]) and per-row data `z`, `Phi` ([`Family::design_row`]) with
//!   `residual = z - Phi psi` in the object frame. Families that give it get the sufficient-statistics
//!   path; the others are evaluated by a direct sum over rows.
//!
//! The pose update is common to every family: `p+ = p + dt v`, `theta+ = theta + dt thetadot`.

use std::sync::Arc;

use super::dual::{Dual8, Scalar};
use super::point_mass_wheel::PointMassWheel;
use super::quasi_static::QuasiStatic;
use super::stats::SuffStats;
use crate::describe::{ModelFamily, ModelSpec, ParamInfo};

/// Most dynamics parameters (noise scales excluded) a family may have.
pub const MAX_DYN: usize = 8;
/// Most monomials a linear family's `psi` may have.
pub const MAX_MONOMIALS: usize = 24;

/// One transition of a prepared trial: row `i` and the measured velocity at row `i + 1`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Row {
    /// Object state `(x, y, theta, xdot, ydot, thetadot)` at row `i`, world frame.
    pub state: [f64; 6],
    /// Force on the object at row `i`, world frame.
    pub force: [f64; 2],
    /// Grasp point at row `i`, world frame.
    pub grasp: [f64; 2],
    /// `t_{i+1} - t_i` (s).
    pub dt: f64,
    /// Measured `(xdot, ydot, thetadot)` at row `i + 1`, world frame.
    pub next: [f64; 3],
    /// `(cos, sin)` of the heading `state[2]`, computed once by [`Row::new`].
    pub heading: [f64; 2],
}

impl Row {
    /// A transition; computes the heading's cosine and sine.
    pub fn new(state: [f64; 6], force: [f64; 2], grasp: [f64; 2], dt: f64, next: [f64; 3]) -> Self {
        let (s, c) = state[2].sin_cos();
        Self {
            state,
            force,
            grasp,
            dt,
            next,
            heading: [c, s],
        }
    }
}

/// Per-block sums of a direct pass over rows: `ssr[b] = sum r^2` and `g[b] = sum r * d(pred)/d(.)`
/// (with respect to the monomials on the design path, the dynamics parameters on the dynamics path).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowSums {
    /// Sums of squared residuals: block 0 linear velocity, block 1 angular.
    pub ssr: [f64; 2],
    /// Sums of residual times the derivative of the prediction.
    pub g: [[f64; MAX_MONOMIALS]; 2],
}

impl RowSums {
    /// All zero.
    pub const ZERO: RowSums = RowSums {
        ssr: [0.0; 2],
        g: [[0.0; MAX_MONOMIALS]; 2],
    };

    /// Element-wise sum.
    pub fn plus(mut self, o: &RowSums) -> RowSums {
        for b in 0..2 {
            self.ssr[b] += o.ssr[b];
            for (a, x) in self.g[b].iter_mut().zip(&o.g[b]) {
                *a += x;
            }
        }
        self
    }
}

/// The data of one row of a linear family: `residual = z - Phi psi`, rows `(x', y', theta)` of the
/// object frame at row `i` (rotation keeps the norm of the linear pair).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignRow {
    /// The data-only part of the residual.
    pub z: [f64; 3],
    /// `Phi`: the coefficient of each monomial in each residual row.
    pub phi: [[f64; MAX_MONOMIALS]; 3],
}

impl Default for DesignRow {
    fn default() -> Self {
        Self {
            z: [0.0; 3],
            phi: [[0.0; MAX_MONOMIALS]; 3],
        }
    }
}

/// The monomial vector at a parameter point and its Jacobian `jac[k][j] = d psi_k / d theta_j`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Monomials {
    /// `psi(theta)`.
    pub psi: [f64; MAX_MONOMIALS],
    /// Jacobian with respect to the dynamics parameters.
    pub jac: [[f64; MAX_DYN]; MAX_MONOMIALS],
}

impl Default for Monomials {
    fn default() -> Self {
        Self {
            psi: [0.0; MAX_MONOMIALS],
            jac: [[0.0; MAX_DYN]; MAX_MONOMIALS],
        }
    }
}

/// A dynamics model family. Implement this (in one new file) to add a family.
pub trait Family: Send + Sync + std::fmt::Debug + 'static {
    /// The family's name as written in object files.
    fn name(&self) -> &'static str;

    /// Every parameter in order; the last two must be the noise scales `noise_v` and `noise_w`.
    fn parameters(&self) -> &'static [ParamInfo];

    /// The velocity `(xdot, ydot, thetadot)` one explicit-Euler step after state `s` under force `u`
    /// at grasp point `g` (world frame). `theta` holds the dynamics parameters (noise scales
    /// excluded), in the order of [`Family::parameters`].
    fn next_velocity<T: Scalar>(&self, theta: &[T], s: &[T; 6], u: &[T; 2], g: &[T; 2], dt: f64) -> [T; 3];

    /// The number of monomials when the residual is linear in a monomial vector; `None` otherwise
    /// (then only the direct path applies).
    fn n_monomials(&self) -> Option<usize> {
        None
    }

    /// Names of the monomials, for documentation and debugging.
    fn monomial_names(&self) -> &'static [&'static str] {
        &[]
    }

    /// `psi(theta)` and its Jacobian (only called when [`Family::n_monomials`] is `Some`).
    fn monomials(&self, _theta: &[f64], _out: &mut Monomials) {}

    /// The data of one row (only called when [`Family::n_monomials`] is `Some`). `out.phi` is
    /// zeroed once per pass over the rows, not per row: write the same entries (the family's
    /// sparsity pattern, within the first `n_monomials` columns) on every call.
    fn design_row(&self, _row: &Row, _out: &mut DesignRow) {}
}

/// The object-safe face of a [`Family`] that the compiled model stores. Implemented for every
/// `Family` by a blanket impl; never implement it by hand.
pub trait DynFamily: Send + Sync + std::fmt::Debug {
    /// See [`Family::name`].
    fn name(&self) -> &'static str;
    /// See [`Family::parameters`].
    fn parameters(&self) -> &'static [ParamInfo];
    /// Number of dynamics parameters (the parameters without the two noise scales).
    fn n_dyn(&self) -> usize {
        self.parameters().len() - 2
    }
    /// See [`Family::n_monomials`].
    fn n_monomials(&self) -> Option<usize>;
    /// See [`Family::monomial_names`].
    fn monomial_names(&self) -> &'static [&'static str];
    /// See [`Family::monomials`].
    fn monomials(&self, theta: &[f64], out: &mut Monomials);
    /// See [`Family::design_row`].
    fn design_row(&self, row: &Row, out: &mut DesignRow);
    /// [`Family::next_velocity`] in `f64`.
    fn next_velocity_f64(&self, theta: &[f64], s: &[f64; 6], u: &[f64; 2], g: &[f64; 2], dt: f64) -> [f64; 3];
    /// [`Family::next_velocity`] in dual numbers.
    fn next_velocity_dual(
        &self,
        theta: &[Dual8],
        s: &[Dual8; 6],
        u: &[Dual8; 2],
        g: &[Dual8; 2],
        dt: f64,
    ) -> [Dual8; 3];
    /// Direct sums over `rows` through the design rows at monomials `psi` (linear families).
    fn design_sums(&self, rows: &[Row], psi: &[f64; MAX_MONOMIALS]) -> RowSums;
    /// Direct sums over `rows` through the dynamics, `theta` seeded as dual variables.
    fn dynamics_sums(&self, rows: &[Row], theta: &[Dual8]) -> RowSums;
    /// Add `rows` to sufficient statistics (linear families).
    fn add_to_stats(&self, rows: &[Row], stats: &mut SuffStats);
}

impl<F: Family> DynFamily for F {
    fn name(&self) -> &'static str {
        Family::name(self)
    }
    fn parameters(&self) -> &'static [ParamInfo] {
        Family::parameters(self)
    }
    fn n_monomials(&self) -> Option<usize> {
        Family::n_monomials(self)
    }
    fn monomial_names(&self) -> &'static [&'static str] {
        Family::monomial_names(self)
    }
    fn monomials(&self, theta: &[f64], out: &mut Monomials) {
        Family::monomials(self, theta, out)
    }
    fn design_row(&self, row: &Row, out: &mut DesignRow) {
        Family::design_row(self, row, out)
    }
    fn next_velocity_f64(&self, theta: &[f64], s: &[f64; 6], u: &[f64; 2], g: &[f64; 2], dt: f64) -> [f64; 3] {
        self.next_velocity(theta, s, u, g, dt)
    }
    fn next_velocity_dual(
        &self,
        theta: &[Dual8],
        s: &[Dual8; 6],
        u: &[Dual8; 2],
        g: &[Dual8; 2],
        dt: f64,
    ) -> [Dual8; 3] {
        self.next_velocity(theta, s, u, g, dt)
    }
    fn design_sums(&self, rows: &[Row], psi: &[f64; MAX_MONOMIALS]) -> RowSums {
        design_sums(self, rows, psi)
    }
    fn dynamics_sums(&self, rows: &[Row], theta: &[Dual8]) -> RowSums {
        dynamics_sums(self, rows, theta)
    }
    fn add_to_stats(&self, rows: &[Row], stats: &mut SuffStats) {
        let mut d = DesignRow::default();
        for row in rows {
            Family::design_row(self, row, &mut d);
            stats.add_row(&d);
        }
    }
}

// The per-row loops are generic so each family's row code is inlined into them.
fn design_sums<F: Family>(fam: &F, rows: &[Row], psi: &[f64; MAX_MONOMIALS]) -> RowSums {
    let m = fam.n_monomials().unwrap_or(0);
    let mut acc = RowSums::ZERO;
    let mut d = DesignRow::default();
    for row in rows {
        fam.design_row(row, &mut d);
        for r in 0..3 {
            let b = usize::from(r == 2);
            let phi = &d.phi[r][..m];
            let pred: f64 = phi.iter().zip(&psi[..m]).map(|(a, p)| a * p).sum();
            let e = d.z[r] - pred;
            acc.ssr[b] += e * e;
            for (g, a) in acc.g[b][..m].iter_mut().zip(phi) {
                *g += e * a;
            }
        }
    }
    acc
}

fn dynamics_sums<F: Family>(fam: &F, rows: &[Row], th: &[Dual8]) -> RowSums {
    let nd = th.len();
    let mut acc = RowSums::ZERO;
    for row in rows {
        let s = row.state.map(Dual8::cst);
        let u = row.force.map(Dual8::cst);
        let g = row.grasp.map(Dual8::cst);
        let pred = fam.next_velocity(th, &s, &u, &g, row.dt);
        for r in 0..3 {
            let b = usize::from(r == 2);
            let e = row.next[r] - pred[r].re;
            acc.ssr[b] += e * e;
            for j in 0..nd {
                acc.g[b][j] += e * pred[r].eps[j];
            }
        }
    }
    acc
}

/// The family an object file's `model:` names. Adding a family: a variant in
/// `describe::ModelFamily` (its parameter table) and one arm here.
pub fn family_for(spec: ModelSpec) -> Arc<dyn DynFamily> {
    match spec.family {
        ModelFamily::PointMassOnWheel => Arc::new(PointMassWheel::new(spec.kinematics)),
        ModelFamily::QuasiStatic => Arc::new(QuasiStatic),
    }
}

/// Rotate a world vector into the frame of heading `theta` (`R(theta)^T v`).
#[inline]
pub(crate) fn to_body(c: f64, s: f64, v: [f64; 2]) -> [f64; 2] {
    [c * v[0] + s * v[1], -s * v[0] + c * v[1]]
}

//! The log-density of a compiled model over prepared trials, in the unconstrained space.
//!
//! Likelihood (MODEL.md, "Bayesian regression"): velocity rows only; the residual of transition
//! `i` is the measured `(xdot, ydot, thetadot)` of row `i + 1` minus the family's explicit-Euler
//! prediction from row `i`; independent Gaussians, `noise_v` on the linear pair, `noise_w` on the
//! angular row. The log-density adds the log-prior and the log-Jacobian of the transforms.
//!
//! [`Density::logp`] writes the gradient into the caller's buffer and allocates nothing (stack
//! arrays only; the parallel sum uses `rayon::join` in a fixed tree, so results are bit-identical
//! run to run). Its shape matches nuts-rs's `CpuLogpFunc::logp(&mut self, position, gradient)`.
//!
//! Paths ([`EvalPath`]):
//! - `Stats`: sufficient statistics ([`SuffStats`]), `O(m^2)` per evaluation;
//! - `Direct`: a parallel sum over rows; linear families use their design rows, the others their
//!   dynamics through dual numbers;
//! - `DirectDynamics`: a parallel sum over rows through [`super::Family::next_velocity`] with dual
//!   numbers, for any family (the independent check of the other two).

use std::sync::Arc;

use super::dual::Dual8;
use super::family::{DynFamily, Monomials, Row, RowSums, MAX_DYN, MAX_MONOMIALS};
use super::params::Layout;
use super::stats::{SuffStats, CHUNK};
use super::{ModelError, Result};
use crate::data::PreparedTrial;

/// Most parameters (dynamics and noise) of a family.
pub const MAX_PARAMS: usize = MAX_DYN + 2;
const LN_SQRT_2PI: f64 = 0.918_938_533_204_672_8;

/// How the log-likelihood is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EvalPath {
    /// `Stats` for a linear family, otherwise `Direct`.
    #[default]
    Auto,
    /// Sufficient statistics (linear families only).
    Stats,
    /// Direct sum over rows (design rows for linear families, dynamics otherwise).
    Direct,
    /// Direct sum over rows through the dynamics and dual numbers (any family).
    DirectDynamics,
}

/// The transitions of prepared trials, checked: equal lengths, finite values, increasing time.
pub fn rows_from_trials(trials: &[PreparedTrial]) -> Result<Vec<Row>> {
    let mut rows = Vec::with_capacity(trials.iter().map(|t| t.transitions()).sum());
    for t in trials {
        check_trial(t)?;
        for i in 0..t.transitions() {
            rows.push(trial_row(t, i)?);
        }
    }
    Ok(rows)
}

fn check_trial(t: &PreparedTrial) -> Result<()> {
    let n = t.len();
    if t.state.len() != n || t.force.len() != n || t.grasp.len() != n {
        return Err(ModelError::Data {
            trial: t.trial,
            row: 0,
            message: format!(
                "columns differ in length: time {n}, state {}, force {}, grasp {}",
                t.state.len(),
                t.force.len(),
                t.grasp.len()
            ),
        });
    }
    Ok(())
}

/// Transition `i` of a checked trial.
fn trial_row(t: &PreparedTrial, i: usize) -> Result<Row> {
    let dt = t.time[i + 1] - t.time[i];
    let bad = |message: String| ModelError::Data {
        trial: t.trial,
        row: i,
        message,
    };
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(bad(format!(
            "time must increase: t[{}] = {} then t[{}] = {}",
            i,
            t.time[i],
            i + 1,
            t.time[i + 1]
        )));
    }
    let s = t.state[i];
    let next = [t.state[i + 1][3], t.state[i + 1][4], t.state[i + 1][5]];
    let mut all = s.iter().chain(&t.force[i]).chain(&t.grasp[i]).chain(&next);
    if all.any(|v| !v.is_finite()) {
        return Err(bad("a state, force or grasp value is not finite".into()));
    }
    Ok(Row::new(s, t.force[i], t.grasp[i], dt, next))
}

/// Sufficient statistics straight from prepared trials, without materialising all rows: trials
/// in parallel (a fixed reduction tree), each in chunks through one reused buffer.
fn stats_from_trials(family: &dyn DynFamily, m: usize, trials: &[PreparedTrial]) -> Result<SuffStats> {
    if trials.len() > 1 {
        let mid = trials.len() / 2;
        let (a, b) = rayon::join(
            || stats_from_trials(family, m, &trials[..mid]),
            || stats_from_trials(family, m, &trials[mid..]),
        );
        let mut a = a?;
        a.merge(&b?);
        return Ok(a);
    }
    let mut st = SuffStats::zeros(m);
    let mut buf = Vec::with_capacity(CHUNK);
    for t in trials {
        check_trial(t)?;
        let n = t.transitions();
        let mut i = 0;
        while i < n {
            buf.clear();
            for k in i..(i + CHUNK).min(n) {
                buf.push(trial_row(t, k)?);
            }
            family.add_to_stats(&buf, &mut st);
            i += CHUNK;
        }
    }
    Ok(st)
}

/// The log-density of a model over a fixed data set.
#[derive(Debug, Clone)]
pub struct Density {
    family: Arc<dyn DynFamily>,
    layout: Layout,
    path: EvalPath,
    rows: Arc<Vec<Row>>,
    stats: Option<SuffStats>,
    n: usize,
}

fn par_sum<F: Fn(&[Row]) -> RowSums + Sync>(rows: &[Row], f: &F) -> RowSums {
    if rows.len() <= CHUNK {
        return f(rows);
    }
    let mid = rows.len().div_ceil(CHUNK) / 2 * CHUNK;
    let (a, b) = rayon::join(|| par_sum(&rows[..mid], f), || par_sum(&rows[mid..], f));
    a.plus(&b)
}

fn resolve_path(family: &dyn DynFamily, path: EvalPath) -> Result<EvalPath> {
    let linear = family.n_monomials().is_some();
    Ok(match path {
        EvalPath::Auto if linear => EvalPath::Stats,
        EvalPath::Auto => EvalPath::Direct,
        EvalPath::Stats if !linear => {
            return Err(ModelError::Path(format!(
                "family `{}` has no linear structure: the sufficient-statistics path does not apply",
                family.name()
            )))
        }
        p => p,
    })
}

impl Density {
    /// Build over these rows. `EvalPath::Stats` builds the statistics and keeps no rows.
    pub fn from_rows(family: Arc<dyn DynFamily>, layout: Layout, rows: Vec<Row>, path: EvalPath) -> Result<Self> {
        let path = resolve_path(family.as_ref(), path)?;
        let n = rows.len();
        let (stats, rows) = if path == EvalPath::Stats {
            (Some(SuffStats::build(family.as_ref(), &rows)), Vec::new())
        } else {
            (None, rows)
        };
        Ok(Self {
            family,
            layout,
            path,
            rows: Arc::new(rows),
            stats,
            n,
        })
    }

    /// Build over prepared trials. On the `Stats` path the rows are never materialised.
    pub fn new(family: Arc<dyn DynFamily>, layout: Layout, trials: &[PreparedTrial], path: EvalPath) -> Result<Self> {
        if resolve_path(family.as_ref(), path)? == EvalPath::Stats {
            let m = family.n_monomials().unwrap_or(0);
            let mut stats = stats_from_trials(family.as_ref(), m, trials)?;
            stats.symmetrize();
            return Ok(Self {
                n: stats.transitions(),
                family,
                layout,
                path: EvalPath::Stats,
                rows: Arc::new(Vec::new()),
                stats: Some(stats),
            });
        }
        Self::from_rows(family, layout, rows_from_trials(trials)?, path)
    }

    /// The path in use (never `Auto`).
    pub fn path(&self) -> EvalPath {
        self.path
    }

    /// Dimension of the unconstrained space.
    pub fn dim(&self) -> usize {
        self.layout.dim()
    }

    /// The parameter layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Number of transitions in the data.
    pub fn transitions(&self) -> usize {
        self.n
    }

    /// The sufficient statistics (`Stats` path only).
    pub fn stats(&self) -> Option<&SuffStats> {
        self.stats.as_ref()
    }

    /// Add transitions (the online update during manipulation): the `Stats` path folds them into
    /// its statistics, the direct paths keep them.
    pub fn append_rows(&mut self, rows: &[Row]) {
        match &mut self.stats {
            Some(st) => st.merge(&SuffStats::build(self.family.as_ref(), rows)),
            None => Arc::make_mut(&mut self.rows).extend_from_slice(rows),
        }
        self.n += rows.len();
    }

    /// Log-density at unconstrained `x`; writes its gradient into `grad`. Allocates nothing.
    pub fn logp(&self, x: &[f64], grad: &mut [f64]) -> Result<f64> {
        let d = self.layout.dim();
        let p = self.layout.len();
        for (what, got) in [("position", x.len()), ("gradient", grad.len())] {
            if got != d {
                return Err(ModelError::Dimension {
                    what: what.into(),
                    expected: d,
                    got,
                });
            }
        }
        grad.fill(0.0);
        let mut theta = [0.0; MAX_PARAMS];
        let mut dth = [0.0; MAX_PARAMS];
        let mut gt = [0.0; MAX_PARAMS];
        let lj = self.layout.constrain_jac(x, &mut theta[..p], &mut dth[..d], grad);
        let lp = self.layout.log_prior(&theta[..p], &mut gt[..p]);
        let ll = self.loglik(&theta[..p], &mut gt[..p]);
        for (k, &i) in self.layout.free().iter().enumerate() {
            grad[k] += gt[i] * dth[k];
        }
        Ok(ll + lp + lj)
    }

    /// Log-likelihood at physical parameters `theta` (all parameters, in the family's order); adds
    /// its gradient into `grad_theta`.
    pub fn log_likelihood(&self, theta: &[f64], grad_theta: &mut [f64]) -> Result<f64> {
        let p = self.layout.len();
        for (what, got) in [("parameter vector", theta.len()), ("gradient", grad_theta.len())] {
            if got != p {
                return Err(ModelError::Dimension {
                    what: what.into(),
                    expected: p,
                    got,
                });
            }
        }
        Ok(self.loglik(theta, grad_theta))
    }

    fn loglik(&self, theta: &[f64], grad: &mut [f64]) -> f64 {
        let nd = self.family.n_dyn();
        let dyn_theta = &theta[..nd];
        let (ssr, dssr) = match self.path {
            EvalPath::Stats | EvalPath::Direct if self.family.n_monomials().is_some() => {
                let m = self.family.n_monomials().unwrap_or(0);
                let mut mono = Monomials::default();
                self.family.monomials(dyn_theta, &mut mono);
                let mut dpsi = [[0.0; MAX_MONOMIALS]; 2];
                let ssr = match &self.stats {
                    Some(st) => st.ssr(&mono.psi, &mut dpsi),
                    None => {
                        let acc = self.direct_design(&mono.psi);
                        for b in 0..2 {
                            for j in 0..m {
                                dpsi[b][j] = -2.0 * acc.g[b][j];
                            }
                        }
                        acc.ssr
                    }
                };
                let mut dssr = [[0.0; MAX_DYN]; 2];
                for b in 0..2 {
                    for k in 0..m {
                        for j in 0..nd {
                            dssr[b][j] += dpsi[b][k] * mono.jac[k][j];
                        }
                    }
                }
                (ssr, dssr)
            }
            _ => {
                let acc = self.direct_dynamics(dyn_theta);
                let mut dssr = [[0.0; MAX_DYN]; 2];
                for b in 0..2 {
                    for j in 0..nd {
                        dssr[b][j] = -2.0 * acc.g[b][j];
                    }
                }
                (acc.ssr, dssr)
            }
        };
        let n = self.n as f64;
        let (sv, sw) = (theta[nd], theta[nd + 1]);
        let (iv, iw) = (1.0 / (sv * sv), 1.0 / (sw * sw));
        let ll = -0.5 * ssr[0] * iv - 0.5 * ssr[1] * iw - 2.0 * n * sv.ln() - n * sw.ln() - 3.0 * n * LN_SQRT_2PI;
        for j in 0..nd {
            grad[j] += -0.5 * iv * dssr[0][j] - 0.5 * iw * dssr[1][j];
        }
        grad[nd] += ssr[0] * iv / sv - 2.0 * n / sv;
        grad[nd + 1] += ssr[1] * iw / sw - n / sw;
        ll
    }

    /// `sum r^2` per block and `sum Phi^T r` per block (so `d SSR / d psi = -2 g`).
    fn direct_design(&self, psi: &[f64; MAX_MONOMIALS]) -> RowSums {
        let fam = self.family.as_ref();
        par_sum(&self.rows, &|rows: &[Row]| fam.design_sums(rows, psi))
    }

    /// `sum r^2` per block and `sum r d pred / d theta` per block (so `d SSR / d theta = -2 g`).
    fn direct_dynamics(&self, theta: &[f64]) -> RowSums {
        let fam = self.family.as_ref();
        let nd = theta.len();
        let mut th = [Dual8::constant(0.0); MAX_DYN];
        for (j, t) in th.iter_mut().enumerate().take(nd) {
            *t = Dual8::var(theta[j], j);
        }
        let th = &th[..nd];
        par_sum(&self.rows, &|rows: &[Row]| fam.dynamics_sums(rows, th))
    }
}

//! The No-U-Turn Sampler: Stan's multinomial NUTS with the generalised no-U-turn criterion
//! (including the checks across merged subtrees), a diagonal or dense mass matrix ([`MassMatrix`],
//! see [`super::metric`]) and a dual-averaging step size. Warm-up (see `super::adapt`): a diagonal
//! metric from draws and gradients on nuts-rs' schedule of overlapping windows, with a final window
//! that adapts only the step size; a dense metric on Stan's windows (covariance of each window's draws).
//!
//! The sampler sees only a [`LogDensity`]: an unnormalised log density over `R^n` that writes its
//! gradient into a caller's buffer. Adaptation state ([`Adaptation`]) can be handed to a later run so
//! that re-learning with new data starts from the previous step size and mass matrix.

use std::sync::atomic::{AtomicUsize, Ordering};

use rand::{Rng, SeedableRng};

use super::adapt::{initial_inv_mass_from_gradient, stan_windows, DiagSchedule, DualAverage, Phase};
pub use super::metric::MassMatrix;
use super::metric::{Metric, WindowEstimator};

/// An unnormalised log density over `R^dim` with its gradient.
pub trait LogDensity {
    /// Number of coordinates.
    fn dim(&self) -> usize;
    /// The log density at `x`; writes the gradient into `grad` (length `dim`). A non-finite value
    /// means "outside the support" and is treated as a divergence by the sampler.
    fn logp(&mut self, x: &[f64], grad: &mut [f64]) -> f64;
}

/// Settings of one NUTS run (per chain).
#[derive(Debug, Clone, PartialEq)]
pub struct NutsSettings {
    /// Warm-up (tuning) iterations; default 1000.
    pub tune: usize,
    /// Kept draws; default 1000.
    pub draws: usize,
    /// Maximum tree depth (at most `2^max_depth - 1` leapfrog steps); default 10.
    pub max_depth: u32,
    /// Target mean acceptance statistic of the step-size adaptation; default 0.8.
    pub target_accept: f64,
    /// An energy error above this is a divergence; default 1000.
    pub max_energy_error: f64,
    /// Initial points are drawn uniformly within `init_radius` of `init_center` in every coordinate;
    /// default 2 (as Stan).
    pub init_radius: f64,
    /// Centre of the initial points; default `None`, the origin (as Stan). PyMC's default starts at
    /// the prior's centre with a jitter of 1.
    pub init_center: Option<Vec<f64>>,
    /// Random seed; chain `c` uses a stream derived from `(seed, c)`.
    pub seed: u64,
    /// Kind of mass matrix adapted in warm-up; default diagonal.
    pub mass_matrix: MassMatrix,
}

impl Default for NutsSettings {
    fn default() -> Self {
        Self {
            tune: 1000,
            draws: 1000,
            max_depth: 10,
            target_accept: 0.8,
            max_energy_error: 1000.0,
            init_radius: 2.0,
            init_center: None,
            seed: 0,
            mass_matrix: MassMatrix::Diag,
        }
    }
}

/// Step size and inverse mass matrix, the state of adaptation.
#[derive(Debug, Clone, PartialEq)]
pub struct Adaptation {
    /// Leapfrog step size.
    pub step_size: f64,
    /// Diagonal of the inverse mass matrix (posterior variance estimates).
    pub inv_mass: Vec<f64>,
    /// The full inverse mass matrix (posterior covariance estimate), row-major `dim x dim`, when the
    /// mass matrix is dense; `None` for a diagonal one.
    pub dense_inv_mass: Option<Vec<f64>>,
}

/// What one chain produced.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainDraws {
    /// Number of coordinates.
    pub dim: usize,
    /// Kept draws, row-major: draw `i` is `positions[i * dim..(i + 1) * dim]` (unconstrained space).
    pub positions: Vec<f64>,
    /// Log density of each kept draw.
    pub lp: Vec<f64>,
    /// Whether each kept draw's trajectory diverged.
    pub diverging: Vec<bool>,
    /// Tree depth of each kept draw.
    pub depth: Vec<u32>,
    /// Mean acceptance statistic of each kept draw.
    pub accept: Vec<f64>,
    /// Divergences during warm-up.
    pub tune_divergences: usize,
    /// Gradient evaluations, warm-up included.
    pub gradient_evals: u64,
    /// Adaptation at the end of warm-up.
    pub adaptation: Adaptation,
}

/// Why a chain could not run.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum NutsError {
    /// No initial point with a finite log density and gradient was found.
    #[error("no initial point with a finite log density was found in {tries} tries")]
    NoInitialPoint {
        /// Points tried.
        tries: usize,
    },
    /// The settings are unusable.
    #[error("invalid NUTS setting `{name}`: {reason}")]
    Settings {
        /// The setting.
        name: &'static str,
        /// Why.
        reason: String,
    },
}

struct State {
    q: Vec<f64>,
    p: Vec<f64>,
    grad: Vec<f64>,
    lp: f64,
}

/// What one transition did.
struct Transition {
    depth: u32,
    accept: f64,
    diverged: bool,
    moved: bool,
}

struct Sampler<'a, D: LogDensity> {
    density: &'a mut D,
    metric: Metric,
    eps: f64,
    max_energy_error: f64,
    n_grad: u64,
    rng: rand::rngs::StdRng,
}

/// Summary of one subtree: its end points' sharp momenta and momenta, summed momentum, weight and proposal.
struct Tree {
    p_sharp_beg: Vec<f64>,
    p_sharp_end: Vec<f64>,
    p_beg: Vec<f64>,
    p_end: Vec<f64>,
    rho: Vec<f64>,
    log_weight: f64,
    proposal: (Vec<f64>, Vec<f64>, f64),
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn log_add(a: f64, b: f64) -> f64 {
    if a == f64::NEG_INFINITY {
        return b;
    }
    if b == f64::NEG_INFINITY {
        return a;
    }
    let m = a.max(b);
    m + ((a - m).exp() + (b - m).exp()).ln()
}

fn no_u_turn(p_sharp_minus: &[f64], p_sharp_plus: &[f64], rho: &[f64]) -> bool {
    dot(p_sharp_plus, rho) > 0.0 && dot(p_sharp_minus, rho) > 0.0
}

impl<D: LogDensity> Sampler<'_, D> {
    fn hamiltonian(&self, s: &State) -> f64 {
        let h = -s.lp + self.metric.kinetic(&s.p);
        if h.is_nan() {
            f64::INFINITY
        } else {
            h
        }
    }

    fn eval(&mut self, s: &mut State) {
        self.n_grad += 1;
        s.lp = self.density.logp(&s.q, &mut s.grad);
        if !s.grad.iter().all(|g| g.is_finite()) {
            s.lp = f64::NEG_INFINITY;
        }
    }

    fn leapfrog(&mut self, s: &mut State, eps: f64) {
        for (p, g) in s.p.iter_mut().zip(&s.grad) {
            *p += 0.5 * eps * g;
        }
        self.metric.drift(&mut s.q, &s.p, eps);
        self.eval(s);
        if s.lp.is_finite() {
            for (p, g) in s.p.iter_mut().zip(&s.grad) {
                *p += 0.5 * eps * g;
            }
        }
    }

    fn sharp(&self, p: &[f64]) -> Vec<f64> {
        let mut v = vec![0.0; p.len()];
        self.metric.velocity(p, &mut v);
        v
    }

    /// Build a subtree of `depth` from `s` in direction `dir`; `None` on divergence or U-turn.
    fn build(&mut self, s: &mut State, depth: u32, dir: f64, h0: f64, stats: &mut (f64, u64, bool)) -> Option<Tree> {
        if depth == 0 {
            self.leapfrog(s, dir * self.eps);
            stats.1 += 1;
            let h = self.hamiltonian(s);
            if !s.lp.is_finite() || h - h0 > self.max_energy_error {
                stats.2 = true;
                return None;
            }
            stats.0 += if h0 - h > 0.0 { 1.0 } else { (h0 - h).exp() };
            let ps = self.sharp(&s.p);
            return Some(Tree {
                p_sharp_beg: ps.clone(),
                p_sharp_end: ps,
                p_beg: s.p.clone(),
                p_end: s.p.clone(),
                rho: s.p.clone(),
                log_weight: h0 - h,
                proposal: (s.q.clone(), s.grad.clone(), s.lp),
            });
        }
        let left = self.build(s, depth - 1, dir, h0, stats)?;
        let right = self.build(s, depth - 1, dir, h0, stats)?;
        let log_weight = log_add(left.log_weight, right.log_weight);
        let accept_right = (right.log_weight - log_weight).exp();
        let proposal = if self.rng.random::<f64>() < accept_right {
            right.proposal
        } else {
            left.proposal
        };
        let rho: Vec<f64> = left.rho.iter().zip(&right.rho).map(|(a, b)| a + b).collect();
        let mut persist = no_u_turn(&left.p_sharp_beg, &right.p_sharp_end, &rho);
        let ext: Vec<f64> = left.rho.iter().zip(&right.p_beg).map(|(a, b)| a + b).collect();
        persist &= no_u_turn(&left.p_sharp_beg, &right.p_sharp_beg, &ext);
        let ext: Vec<f64> = right.rho.iter().zip(&left.p_end).map(|(a, b)| a + b).collect();
        persist &= no_u_turn(&left.p_sharp_end, &right.p_sharp_end, &ext);
        if !persist {
            return None;
        }
        Some(Tree {
            p_sharp_beg: left.p_sharp_beg,
            p_sharp_end: right.p_sharp_end,
            p_beg: left.p_beg,
            p_end: right.p_end,
            rho,
            log_weight,
            proposal,
        })
    }

    /// One NUTS transition from `(q, grad, lp)` (replaced by the new point); returns the tree depth,
    /// the mean acceptance statistic, whether it diverged and whether the point moved.
    fn transition(&mut self, cur: &mut State, max_depth: u32) -> Transition {
        self.metric.sample_momentum(&mut self.rng, &mut cur.p);
        let h0 = self.hamiltonian(cur);
        let mut fwd = State {
            q: cur.q.clone(),
            p: cur.p.clone(),
            grad: cur.grad.clone(),
            lp: cur.lp,
        };
        let mut bck = State {
            q: cur.q.clone(),
            p: cur.p.clone(),
            grad: cur.grad.clone(),
            lp: cur.lp,
        };
        let p_sharp0 = self.sharp(&cur.p);
        let (mut ps_bck, mut ps_fwd) = (p_sharp0.clone(), p_sharp0);
        let (mut p_bck, mut p_fwd) = (cur.p.clone(), cur.p.clone());
        let mut rho = cur.p.clone();
        let mut log_weight = 0.0;
        let mut proposal = (cur.q.clone(), cur.grad.clone(), cur.lp);
        let mut stats = (0.0, 0u64, false);
        let mut depth = 0;
        let mut moved = false;
        while depth < max_depth {
            let forward = self.rng.random::<bool>();
            let (tree, rho_old) = if forward {
                (self.build(&mut fwd, depth, 1.0, h0, &mut stats), rho.clone())
            } else {
                (self.build(&mut bck, depth, -1.0, h0, &mut stats), rho.clone())
            };
            let Some(tree) = tree else { break };
            depth += 1;
            if tree.log_weight > log_weight || self.rng.random::<f64>() < (tree.log_weight - log_weight).exp() {
                proposal = tree.proposal.clone();
                moved = true;
            }
            log_weight = log_add(log_weight, tree.log_weight);
            rho = rho_old.iter().zip(&tree.rho).map(|(a, b)| a + b).collect();
            // the merged tree's ends, and the extra checks across the join
            let persist = if forward {
                let ok = no_u_turn(&ps_bck, &tree.p_sharp_end, &rho)
                    && no_u_turn(&ps_bck, &tree.p_sharp_beg, &add(&rho_old, &tree.p_beg))
                    && no_u_turn(&ps_fwd, &tree.p_sharp_end, &add(&tree.rho, &p_fwd));
                ps_fwd = tree.p_sharp_end;
                p_fwd = tree.p_end;
                ok
            } else {
                // the new subtree lies before the old tree: its `beg` is the far (backward) end
                let ok = no_u_turn(&tree.p_sharp_end, &ps_fwd, &rho)
                    && no_u_turn(&tree.p_sharp_beg, &ps_fwd, &add(&rho_old, &tree.p_beg))
                    && no_u_turn(&tree.p_sharp_end, &ps_bck, &add(&tree.rho, &p_bck));
                ps_bck = tree.p_sharp_end;
                p_bck = tree.p_end;
                ok
            };
            if !persist {
                break;
            }
        }
        cur.q.copy_from_slice(&proposal.0);
        cur.grad.copy_from_slice(&proposal.1);
        cur.lp = proposal.2;
        let accept = if stats.1 > 0 { stats.0 / stats.1 as f64 } else { 0.0 };
        Transition {
            depth,
            accept,
            diverged: stats.2,
            moved,
        }
    }

    /// Stan's heuristic: double or halve the step size until one leapfrog step's acceptance crosses 0.8.
    fn init_step_size(&mut self, cur: &State) {
        let mut s = State {
            q: cur.q.clone(),
            p: vec![0.0; cur.q.len()],
            grad: cur.grad.clone(),
            lp: cur.lp,
        };
        let mut direction = 0.0;
        for _ in 0..100 {
            s.q.copy_from_slice(&cur.q);
            s.grad.copy_from_slice(&cur.grad);
            s.lp = cur.lp;
            self.metric.sample_momentum(&mut self.rng, &mut s.p);
            let h0 = self.hamiltonian(&s);
            self.leapfrog(&mut s, self.eps);
            let delta = h0 - self.hamiltonian(&s);
            let dir = if delta > 0.8f64.ln() { 1.0 } else { -1.0 };
            if direction == 0.0 {
                direction = dir;
            }
            if dir != direction {
                break;
            }
            self.eps = if direction > 0.0 {
                2.0 * self.eps
            } else {
                0.5 * self.eps
            };
            if !(1e-10..=1e7).contains(&self.eps) {
                self.eps = self.eps.clamp(1e-10, 1e7);
                break;
            }
        }
    }
}

fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + y).collect()
}

/// Run one chain: warm-up, then `settings.draws` kept draws. `warm` starts adaptation from an earlier
/// run's step size and mass matrix; `init` overrides the random initial point.
///
/// `progress`, when given, is incremented once per iteration (warm-up and draws), for progress bars.
pub fn sample_chain<D: LogDensity>(
    density: &mut D,
    settings: &NutsSettings,
    chain: usize,
    init: Option<&[f64]>,
    warm: Option<&Adaptation>,
    progress: Option<&AtomicUsize>,
) -> Result<ChainDraws, NutsError> {
    let tick = || {
        if let Some(p) = progress {
            p.fetch_add(1, Ordering::Relaxed);
        }
    };
    validate(settings)?;
    let dim = density.dim();
    let seed = settings
        .seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(chain as u64 * 0xD1B5_4A32_D192_ED03 + 1);
    let mut sampler = Sampler {
        density,
        metric: initial_metric(settings.mass_matrix, dim, warm),
        eps: warm.map(|w| w.step_size).unwrap_or(1.0),
        max_energy_error: settings.max_energy_error,
        n_grad: 0,
        rng: rand::rngs::StdRng::seed_from_u64(seed),
    };
    let mut cur = State {
        q: vec![0.0; dim],
        p: vec![0.0; dim],
        grad: vec![0.0; dim],
        lp: f64::NEG_INFINITY,
    };
    let tries = 100;
    let mut found = false;
    for t in 0..tries {
        match (init, t) {
            (Some(x), 0) if x.len() == dim => cur.q.copy_from_slice(x),
            _ => {
                for (k, q) in cur.q.iter_mut().enumerate() {
                    let c = settings
                        .init_center
                        .as_ref()
                        .and_then(|c| c.get(k))
                        .copied()
                        .unwrap_or(0.0);
                    *q = c + sampler.rng.random_range(-settings.init_radius..=settings.init_radius);
                }
            }
        }
        sampler.eval(&mut cur);
        if cur.lp.is_finite() {
            found = true;
            break;
        }
    }
    if !found {
        return Err(NutsError::NoInitialPoint { tries });
    }
    let tune_divergences = match settings.mass_matrix {
        MassMatrix::Diag => warm_up_diag(&mut sampler, &mut cur, settings, warm.is_some(), &tick),
        MassMatrix::Dense => warm_up_stan(&mut sampler, &mut cur, settings, warm.is_some(), &tick),
    };
    let mut out = ChainDraws {
        dim,
        positions: Vec::with_capacity(settings.draws * dim),
        lp: Vec::with_capacity(settings.draws),
        diverging: Vec::with_capacity(settings.draws),
        depth: Vec::with_capacity(settings.draws),
        accept: Vec::with_capacity(settings.draws),
        tune_divergences,
        gradient_evals: 0,
        adaptation: Adaptation {
            step_size: sampler.eps,
            inv_mass: sampler.metric.diagonal(),
            dense_inv_mass: match &sampler.metric {
                Metric::Dense { cov, .. } => Some(cov.clone()),
                Metric::Diag(_) => None,
            },
        },
    };
    for _ in 0..settings.draws {
        tick();
        let t = sampler.transition(&mut cur, settings.max_depth);
        out.positions.extend_from_slice(&cur.q);
        out.lp.push(cur.lp);
        out.diverging.push(t.diverged);
        out.depth.push(t.depth);
        out.accept.push(t.accept);
    }
    out.gradient_evals = sampler.n_grad;
    Ok(out)
}

/// Warm-up with a diagonal metric on [`DiagSchedule`] (see [`super::adapt`]); returns the divergences.
fn warm_up_diag<D: LogDensity>(
    sampler: &mut Sampler<'_, D>,
    cur: &mut State,
    settings: &NutsSettings,
    warm: bool,
    tick: &dyn Fn(),
) -> usize {
    let mut schedule = DiagSchedule::new(settings.tune, cur.q.len(), warm);
    let mut inv_mass = sampler.metric.diagonal();
    if !warm {
        inv_mass = initial_inv_mass_from_gradient(&cur.grad);
        sampler.metric = Metric::Diag(inv_mass.clone());
        schedule.add_initial(&cur.q, &cur.grad);
        sampler.init_step_size(cur);
    }
    let mut da = DualAverage::new(sampler.eps, settings.target_accept);
    // a cold chain searches the step size again after the first estimate from draws (nuts-rs)
    let mut first_estimate = !warm;
    let mut divergences = 0;
    for it in 0..settings.tune {
        tick();
        match schedule.phase(it) {
            Phase::FinalStart => {
                sampler.init_step_size(cur);
                da = DualAverage::new(sampler.eps, settings.target_accept);
            }
            Phase::Metric | Phase::Final => {}
        }
        let t = sampler.transition(cur, settings.max_depth);
        divergences += t.diverged as usize;
        sampler.eps = da.update(t.accept);
        if schedule.phase(it) == Phase::Metric && schedule.update(it, &cur.q, &cur.grad, t.moved, &mut inv_mass) {
            sampler.metric = Metric::Diag(inv_mass.clone());
            if first_estimate {
                first_estimate = false;
                sampler.init_step_size(cur);
                da = DualAverage::new(sampler.eps, settings.target_accept);
            }
        }
    }
    if settings.tune > 0 {
        sampler.eps = da.final_step();
    }
    divergences
}

/// Stan's windowed warm-up (used for the dense metric); returns the divergences.
fn warm_up_stan<D: LogDensity>(
    sampler: &mut Sampler<'_, D>,
    cur: &mut State,
    settings: &NutsSettings,
    warm: bool,
    tick: &dyn Fn(),
) -> usize {
    if !warm {
        sampler.init_step_size(cur);
    }
    let dim = cur.q.len();
    let (init_buf, first_window, term_buf) = stan_windows(settings.tune);
    let mut da = DualAverage::new(sampler.eps, settings.target_accept);
    let mut window_end = init_buf + first_window;
    let mut window_len = first_window;
    let mut window = WindowEstimator::new(settings.mass_matrix, dim);
    let mut tune_divergences = 0;
    for it in 0..settings.tune {
        tick();
        let t = sampler.transition(cur, settings.max_depth);
        tune_divergences += t.diverged as usize;
        sampler.eps = da.update(t.accept);
        let in_slow = it >= init_buf && it < settings.tune - term_buf && first_window > 0;
        if in_slow {
            window.add(&cur.q);
            if it + 1 == window_end {
                // a dense estimate that is not positive definite keeps the previous metric
                if let Some(m) = window.finish() {
                    sampler.metric = m;
                }
                sampler.init_step_size(cur);
                da = DualAverage::new(sampler.eps, settings.target_accept);
                window_len *= 2;
                let next_end = window_end + window_len;
                // the last slow window stretches to the final fast buffer
                window_end = if next_end + 2 * window_len > settings.tune - term_buf {
                    settings.tune - term_buf
                } else {
                    next_end
                };
            }
        }
    }
    if settings.tune > 0 {
        sampler.eps = da.final_step();
    }
    tune_divergences
}

/// Run `chains` chains in parallel threads, each on its own clone of `density`; `progress` counts
/// the iterations of all chains together.
pub fn sample_chains<D: LogDensity + Clone + Send>(
    density: &D,
    settings: &NutsSettings,
    chains: usize,
    warm: Option<&Adaptation>,
    progress: Option<&AtomicUsize>,
) -> Result<Vec<ChainDraws>, NutsError> {
    validate(settings)?;
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..chains)
            .map(|c| {
                let mut d = density.clone();
                scope.spawn(move || sample_chain(&mut d, settings, c, None, warm, progress))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join().unwrap_or(Err(NutsError::Settings {
                    name: "chains",
                    reason: "a chain thread panicked".into(),
                }))
            })
            .collect()
    })
}

/// The metric a chain starts from: the identity, or a warm start's matrix (a dense warm start
/// narrowed to its diagonal for a diagonal run, a diagonal one widened for a dense run).
fn initial_metric(kind: MassMatrix, dim: usize, warm: Option<&Adaptation>) -> Metric {
    let diag = warm
        .filter(|w| w.inv_mass.len() == dim)
        .map(|w| w.inv_mass.clone())
        .unwrap_or_else(|| vec![1.0; dim]);
    match kind {
        MassMatrix::Diag => Metric::Diag(diag),
        MassMatrix::Dense => {
            let full = warm
                .and_then(|w| w.dense_inv_mass.clone())
                .filter(|c| c.len() == dim * dim);
            let from_diag = || {
                let mut c = vec![0.0; dim * dim];
                for (i, d) in diag.iter().enumerate() {
                    c[i * dim + i] = *d;
                }
                c
            };
            full.and_then(Metric::dense)
                .or_else(|| Metric::dense(from_diag()))
                .unwrap_or_else(|| Metric::Diag(diag.clone()))
        }
    }
}

fn validate(s: &NutsSettings) -> Result<(), NutsError> {
    let bad = |name, reason: &str| {
        Err(NutsError::Settings {
            name,
            reason: reason.to_string(),
        })
    };
    if !(s.target_accept > 0.0 && s.target_accept < 1.0) {
        return bad("target_accept", "must lie strictly between 0 and 1");
    }
    if s.max_depth == 0 || s.max_depth > 20 {
        return bad("max_depth", "must be between 1 and 20");
    }
    if s.max_energy_error.is_nan() || s.max_energy_error <= 0.0 {
        return bad("max_energy_error", "must be positive");
    }
    if !(s.init_radius > 0.0 && s.init_radius.is_finite()) {
        return bad("init_radius", "must be positive and finite");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::diagnostics::{ess_bulk, rhat};

    /// An anisotropic Gaussian with means `mu` and sds `sd`.
    #[derive(Clone)]
    struct Gauss {
        mu: Vec<f64>,
        sd: Vec<f64>,
    }

    impl LogDensity for Gauss {
        fn dim(&self) -> usize {
            self.mu.len()
        }
        fn logp(&mut self, x: &[f64], grad: &mut [f64]) -> f64 {
            let mut lp = 0.0;
            for k in 0..x.len() {
                let z = (x[k] - self.mu[k]) / self.sd[k];
                lp -= 0.5 * z * z;
                grad[k] = -z / self.sd[k];
            }
            lp
        }
    }

    #[test]
    fn recovers_gaussian_moments_within_mcse() {
        let g = Gauss {
            mu: vec![1.0, -3.0, 10.0, 0.0],
            sd: vec![0.01, 1.0, 5.0, 100.0],
        };
        let settings = NutsSettings {
            tune: 1000,
            draws: 1000,
            seed: 7,
            ..Default::default()
        };
        let chains = sample_chains(&g, &settings, 4, None, None).unwrap();
        for k in 0..4 {
            let per_chain: Vec<Vec<f64>> = chains
                .iter()
                .map(|c| c.positions.iter().skip(k).step_by(4).copied().collect())
                .collect();
            let refs: Vec<&[f64]> = per_chain.iter().map(|c| c.as_slice()).collect();
            let all: Vec<f64> = per_chain.concat();
            let mean = all.iter().sum::<f64>() / all.len() as f64;
            let var = all.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (all.len() - 1) as f64;
            let ess = ess_bulk(&refs);
            assert!(rhat(&refs) < 1.01, "rhat {}", rhat(&refs));
            assert!(ess > 1000.0, "ess {ess}");
            // 4.5 Monte Carlo standard errors: a false alarm about once in 150,000 checks
            let mcse = g.sd[k] / ess.sqrt();
            assert!(
                (mean - g.mu[k]).abs() < 4.5 * mcse,
                "dim {k}: mean {mean} vs {} (mcse {mcse})",
                g.mu[k]
            );
            // the variance of a normal sample has sd ~ var * sqrt(2 / ess)
            let rel = (var / (g.sd[k] * g.sd[k]) - 1.0).abs();
            assert!(rel < 4.5 * (2.0 / ess).sqrt(), "dim {k}: var ratio off by {rel}");
        }
        let divergences: usize = chains.iter().map(|c| c.diverging.iter().filter(|&&d| d).count()).sum();
        assert_eq!(divergences, 0);
    }

    #[test]
    fn same_seed_same_draws_and_warm_start_skips_search() {
        let g = Gauss {
            mu: vec![0.0, 2.0],
            sd: vec![1.0, 3.0],
        };
        let s = NutsSettings {
            tune: 200,
            draws: 100,
            seed: 3,
            ..Default::default()
        };
        let a = sample_chains(&g, &s, 2, None, None).unwrap();
        let b = sample_chains(&g, &s, 2, None, None).unwrap();
        assert_eq!(a, b);
        let warm = a[0].adaptation.clone();
        assert!((warm.inv_mass[1] / 9.0 - 1.0).abs() < 0.5, "{warm:?}");
        let c = sample_chains(&g, &NutsSettings { tune: 50, ..s.clone() }, 2, Some(&warm), None).unwrap();
        assert_eq!(c[0].positions.len(), 200);
    }

    #[test]
    fn nowhere_finite_density_is_an_error() {
        #[derive(Clone)]
        struct Nothing;
        impl LogDensity for Nothing {
            fn dim(&self) -> usize {
                2
            }
            fn logp(&mut self, _: &[f64], _: &mut [f64]) -> f64 {
                f64::NEG_INFINITY
            }
        }
        let r = sample_chains(&Nothing, &NutsSettings::default(), 1, None, None);
        assert_eq!(r.unwrap_err(), NutsError::NoInitialPoint { tries: 100 });
        let bad = NutsSettings {
            target_accept: 1.5,
            ..Default::default()
        };
        assert!(matches!(
            sample_chains(&Nothing, &bad, 1, None, None),
            Err(NutsError::Settings {
                name: "target_accept",
                ..
            })
        ));
    }

    /// A Gaussian with a full covariance `cov` (row-major 2 x 2), through its precision.
    #[derive(Clone)]
    struct Corr2 {
        prec: [f64; 4],
    }

    impl LogDensity for Corr2 {
        fn dim(&self) -> usize {
            2
        }
        fn logp(&mut self, x: &[f64], grad: &mut [f64]) -> f64 {
            let p = &self.prec;
            grad[0] = -(p[0] * x[0] + p[1] * x[1]);
            grad[1] = -(p[2] * x[0] + p[3] * x[1]);
            0.5 * (x[0] * grad[0] + x[1] * grad[1])
        }
    }

    #[test]
    fn dense_adaptation_recovers_covariance_and_shortens_trees() {
        // sds 1 and 10, correlation 0.99
        let (s0, s1, r) = (1.0f64, 10.0f64, 0.99f64);
        let cov = [s0 * s0, r * s0 * s1, r * s0 * s1, s1 * s1];
        let det = cov[0] * cov[3] - cov[1] * cov[2];
        let g = Corr2 {
            prec: [cov[3] / det, -cov[1] / det, -cov[2] / det, cov[0] / det],
        };
        let base = NutsSettings {
            tune: 1000,
            draws: 500,
            seed: 11,
            ..Default::default()
        };
        let dense = NutsSettings {
            mass_matrix: MassMatrix::Dense,
            ..base.clone()
        };
        let a = sample_chains(&g, &dense, 2, None, None).unwrap();
        let d = sample_chains(&g, &base, 2, None, None).unwrap();
        // the estimate comes from the last slow window, iterations 450..950: n = 500 draws; with a
        // dense metric the draws are close to independent, and we allow them to be as correlated as an
        // effective sample size of n / 4. The sample covariance's element (i, j) has standard error
        // sqrt((S_ii S_jj + S_ij^2) / n_eff); 5 standard errors, after undoing Stan's shrinkage n / (n + 5).
        let (n, n_eff) = (500.0, 125.0);
        for c in &a {
            let m = c.adaptation.dense_inv_mass.as_ref().expect("dense adaptation");
            for i in 0..2 {
                for j in 0..2 {
                    let shrunk_back = m[i * 2 + j] * (n + 5.0) / n;
                    let se = ((cov[i * 2 + i] * cov[j * 2 + j] + cov[i * 2 + j].powi(2)) / n_eff).sqrt();
                    assert!(
                        (shrunk_back - cov[i * 2 + j]).abs() < 5.0 * se,
                        "element ({i}, {j}): {shrunk_back} vs {} (se {se})",
                        cov[i * 2 + j]
                    );
                }
            }
            assert!(c.adaptation.dense_inv_mass.is_some());
        }
        assert!(d.iter().all(|c| c.adaptation.dense_inv_mass.is_none()));
        let mean_depth = |cs: &[ChainDraws]| cs.iter().flat_map(|c| &c.depth).map(|&x| x as f64).sum::<f64>() / 1000.0;
        let (dd, dg) = (mean_depth(&a), mean_depth(&d));
        assert!(dd < dg - 0.5, "mean tree depth dense {dd} vs diag {dg}");
        let evals = |cs: &[ChainDraws]| cs.iter().map(|c| c.gradient_evals).sum::<u64>();
        assert!(
            evals(&a) < evals(&d),
            "gradient evals dense {} vs diag {}",
            evals(&a),
            evals(&d)
        );
        // a dense warm start keeps the matrix
        let warm = a[0].adaptation.clone();
        let c = sample_chains(&g, &NutsSettings { tune: 0, ..dense }, 1, Some(&warm), None).unwrap();
        assert_eq!(c[0].adaptation.dense_inv_mass, warm.dense_inv_mass);
    }
}

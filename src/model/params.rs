//! The parameter layout of a compiled model: every parameter of the family in order, free or fixed,
//! its bounds, the transform of each free parameter to the unconstrained space the sampler moves in,
//! and the log-prior.
//!
//! Transforms (`theta` physical, `x` unconstrained):
//! - finite `[lo, hi]`: `theta = lo + (hi - lo) sigmoid(x)`, `log J = log(hi - lo) + log s + log(1 - s)`;
//! - `[lo, inf)`: `theta = lo + exp(x)`, `log J = x`; `(-inf, hi]`: `theta = hi - exp(x)`, `log J = x`;
//! - unbounded: identity.
//!
//! Priors: truncated normal (normalised with `erfc` from statrs), uniform, half-normal; a fixed
//! parameter is a constant and has no coordinate in `x`.

use statrs::function::erf::erfc;

use super::{ModelError, Result};
use crate::describe::{ParamInfo, ParamPrior, Prior};

const LN_SQRT_2PI: f64 = 0.918_938_533_204_672_8;

/// How a free parameter maps to the unconstrained space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Transform {
    /// No bounds.
    Identity,
    /// Both bounds finite.
    Logit {
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// `[lower, inf)`.
    LowerLog {
        /// Lower bound.
        lower: f64,
    },
    /// `(-inf, upper]`.
    UpperLog {
        /// Upper bound.
        upper: f64,
    },
}

fn log_sigmoid(x: f64) -> f64 {
    if x >= 0.0 {
        -(-x).exp().ln_1p()
    } else {
        x - x.exp().ln_1p()
    }
}

fn sigmoid(x: f64) -> f64 {
    if x >= 0.0 {
        1.0 / (1.0 + (-x).exp())
    } else {
        let e = x.exp();
        e / (1.0 + e)
    }
}

impl Transform {
    /// The transform for a support `[lower, upper]`.
    pub fn for_bounds(lower: f64, upper: f64) -> Self {
        match (lower.is_finite(), upper.is_finite()) {
            (true, true) => Transform::Logit { lower, upper },
            (true, false) => Transform::LowerLog { lower },
            (false, true) => Transform::UpperLog { upper },
            (false, false) => Transform::Identity,
        }
    }

    /// `(theta, d theta / d x, log J, d log J / d x)` at `x`.
    pub fn forward(&self, x: f64) -> (f64, f64, f64, f64) {
        match *self {
            Transform::Identity => (x, 1.0, 0.0, 0.0),
            Transform::Logit { lower, upper } => {
                let w = upper - lower;
                let s = sigmoid(x);
                let theta = (lower + w * s).clamp(lower, upper);
                let lj = w.ln() + log_sigmoid(x) + log_sigmoid(-x);
                (theta, w * s * (1.0 - s), lj, 1.0 - 2.0 * s)
            }
            Transform::LowerLog { lower } => {
                let e = x.exp();
                (lower + e, e, x, 1.0)
            }
            Transform::UpperLog { upper } => {
                let e = x.exp();
                (upper - e, -e, x, 1.0)
            }
        }
    }

    /// The unconstrained value of `theta` (which must lie strictly inside the bounds).
    pub fn inverse(&self, theta: f64) -> f64 {
        match *self {
            Transform::Identity => theta,
            Transform::Logit { lower, upper } => {
                let p = (theta - lower) / (upper - lower);
                (p / (1.0 - p)).ln()
            }
            Transform::LowerLog { lower } => (theta - lower).ln(),
            Transform::UpperLog { upper } => (upper - theta).ln(),
        }
    }
}

/// Log-density of a prior at `v` and its derivative (the normalising constant included).
pub fn prior_logpdf(prior: &Prior, v: f64) -> (f64, f64) {
    match *prior {
        Prior::TruncatedNormal { mean, sd, lower, upper } => {
            if v < lower || v > upper {
                return (f64::NEG_INFINITY, 0.0);
            }
            let z = (v - mean) / sd;
            let (a, b) = ((lower - mean) / sd, (upper - mean) / sd);
            let r2 = std::f64::consts::SQRT_2;
            // mass of N(0,1) on [a, b], computed on the side that avoids cancellation
            let mass = if a > 0.0 {
                0.5 * (erfc(a / r2) - erfc(b / r2))
            } else if b < 0.0 {
                0.5 * (erfc(-b / r2) - erfc(-a / r2))
            } else {
                1.0 - 0.5 * erfc(-a / r2) - 0.5 * erfc(b / r2)
            };
            (-0.5 * z * z - sd.ln() - LN_SQRT_2PI - mass.ln(), -z / sd)
        }
        Prior::Uniform { lower, upper } => {
            if v < lower || v > upper {
                (f64::NEG_INFINITY, 0.0)
            } else {
                (-(upper - lower).ln(), 0.0)
            }
        }
        Prior::HalfNormal { scale } => {
            if v < 0.0 {
                return (f64::NEG_INFINITY, 0.0);
            }
            let z = v / scale;
            (
                std::f64::consts::LN_2 - LN_SQRT_2PI - scale.ln() - 0.5 * z * z,
                -z / scale,
            )
        }
        Prior::Fixed(_) => (0.0, 0.0),
    }
}

/// One parameter of the layout.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSlot {
    /// Name, role and unit.
    pub info: ParamInfo,
    /// Its prior.
    pub prior: Prior,
    /// The transform (free parameters) or `None` (fixed).
    pub transform: Option<Transform>,
    /// Position in the unconstrained vector, for free parameters.
    pub free_index: Option<usize>,
}

/// Names, free/fixed, bounds and transforms of every parameter of a model, in the family's order.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    slots: Vec<ParamSlot>,
    free: Vec<usize>,
}

impl Layout {
    /// The layout for a family's parameters with these priors (in the same order).
    pub fn new(infos: &[ParamInfo], priors: &[ParamPrior]) -> Result<Self> {
        if infos.len() != priors.len() {
            return Err(ModelError::Layout(format!(
                "the family has {} parameters but {} priors were given",
                infos.len(),
                priors.len()
            )));
        }
        let mut slots = Vec::with_capacity(infos.len());
        let mut free = Vec::new();
        for (i, (info, p)) in infos.iter().zip(priors).enumerate() {
            if info.name != p.info.name {
                return Err(ModelError::Layout(format!(
                    "parameter {i} is `{}` in the family but the prior is for `{}`",
                    info.name, p.info.name
                )));
            }
            let (transform, free_index) = match p.prior {
                Prior::Fixed(v) => {
                    if !v.is_finite() {
                        return Err(ModelError::Layout(format!(
                            "fixed value of `{}` is not finite",
                            info.name
                        )));
                    }
                    (None, None)
                }
                other => {
                    let (lo, hi) = other.bounds();
                    free.push(i);
                    (Some(Transform::for_bounds(lo, hi)), Some(free.len() - 1))
                }
            };
            slots.push(ParamSlot {
                info: *info,
                prior: p.prior,
                transform,
                free_index,
            });
        }
        Ok(Self { slots, free })
    }

    /// Every parameter.
    pub fn slots(&self) -> &[ParamSlot] {
        &self.slots
    }

    /// Number of parameters (free and fixed).
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Whether there are no parameters.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Number of free parameters: the dimension of the unconstrained space.
    pub fn dim(&self) -> usize {
        self.free.len()
    }

    /// Indices (into [`Layout::slots`]) of the free parameters.
    pub fn free(&self) -> &[usize] {
        &self.free
    }

    /// Names of all parameters.
    pub fn names(&self) -> Vec<&'static str> {
        self.slots.iter().map(|s| s.info.name).collect()
    }

    /// Names of the free parameters, in the order of the unconstrained vector.
    pub fn free_names(&self) -> Vec<&'static str> {
        self.free.iter().map(|&i| self.slots[i].info.name).collect()
    }

    /// Index of a parameter by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.slots.iter().position(|s| s.info.name == name)
    }

    fn check(&self, what: &str, got: usize, want: usize) -> Result<()> {
        if got == want {
            Ok(())
        } else {
            Err(ModelError::Dimension {
                what: what.to_string(),
                expected: want,
                got,
            })
        }
    }

    /// Physical parameters (all of them, fixed ones at their value) from an unconstrained vector.
    pub fn constrain(&self, x: &[f64], theta: &mut [f64]) -> Result<()> {
        self.check("unconstrained vector", x.len(), self.dim())?;
        self.check("parameter vector", theta.len(), self.len())?;
        for (i, s) in self.slots.iter().enumerate() {
            theta[i] = match (s.transform, s.free_index) {
                (Some(t), Some(k)) => t.forward(x[k]).0,
                _ => s.prior.center(),
            };
        }
        Ok(())
    }

    /// The unconstrained vector of physical parameters `theta` (all parameters; fixed ones are
    /// ignored). Values must lie strictly inside their bounds.
    pub fn unconstrain(&self, theta: &[f64], x: &mut [f64]) -> Result<()> {
        self.check("parameter vector", theta.len(), self.len())?;
        self.check("unconstrained vector", x.len(), self.dim())?;
        for (i, s) in self.slots.iter().enumerate() {
            if let (Some(t), Some(k)) = (s.transform, s.free_index) {
                let (lo, hi) = s.prior.bounds();
                let v = theta[i];
                if !(v > lo && v < hi) {
                    return Err(ModelError::OutOfBounds {
                        name: s.info.name.to_string(),
                        value: v,
                        lower: lo,
                        upper: hi,
                    });
                }
                x[k] = t.inverse(v);
            }
        }
        Ok(())
    }

    /// Constrain without checks or allocation: writes `theta` (all parameters) and `dtheta[k]`
    /// (`d theta / d x_k` of free parameter `k`), adds `d log J / d x` into `grad_x`, returns `log J`.
    pub(crate) fn constrain_jac(&self, x: &[f64], theta: &mut [f64], dtheta: &mut [f64], grad_x: &mut [f64]) -> f64 {
        let mut lj = 0.0;
        for (i, s) in self.slots.iter().enumerate() {
            match (s.transform, s.free_index) {
                (Some(t), Some(k)) => {
                    let (v, d, l, dl) = t.forward(x[k]);
                    theta[i] = v;
                    dtheta[k] = d;
                    lj += l;
                    grad_x[k] += dl;
                }
                _ => theta[i] = s.prior.center(),
            }
        }
        lj
    }

    /// The log-prior of the free parameters at physical `theta`; adds its gradient into `grad_theta`.
    pub fn log_prior(&self, theta: &[f64], grad_theta: &mut [f64]) -> f64 {
        let mut lp = 0.0;
        for &i in &self.free {
            let (l, d) = prior_logpdf(&self.slots[i].prior, theta[i]);
            lp += l;
            grad_theta[i] += d;
        }
        lp
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transforms_round_trip_and_have_correct_log_jacobians() {
        for t in [
            Transform::Identity,
            Transform::Logit {
                lower: 0.5,
                upper: 20.0,
            },
            Transform::LowerLog { lower: 0.0 },
            Transform::UpperLog { upper: 3.0 },
        ] {
            for &x in &[-3.0, -0.4, 0.0, 0.9, 2.5] {
                let (v, d, lj, dlj) = t.forward(x);
                assert!((t.inverse(v) - x).abs() < 1e-9, "{t:?} {x}");
                let h = 1e-6;
                let fd = (t.forward(x + h).0 - t.forward(x - h).0) / (2.0 * h);
                assert!((d - fd).abs() < 1e-6 * (1.0 + d.abs()), "{t:?}: {d} vs {fd}");
                assert!((lj - d.abs().ln()).abs() < 1e-12, "{t:?}: log J");
                let fdl = (t.forward(x + h).2 - t.forward(x - h).2) / (2.0 * h);
                assert!((dlj - fdl).abs() < 1e-6, "{t:?}: dlogJ {dlj} vs {fdl}");
            }
        }
    }

    /// A prior pushed through its transform must still integrate to one in the unconstrained space:
    /// this fails if the log-Jacobian or the prior's normalising constant is wrong.
    #[test]
    fn priors_integrate_to_one_in_the_unconstrained_space() {
        let priors = [
            Prior::TruncatedNormal {
                mean: 6.0,
                sd: 3.0,
                lower: 0.5,
                upper: 20.0,
            },
            Prior::TruncatedNormal {
                mean: 1.0,
                sd: 2.0,
                lower: 0.0,
                upper: f64::INFINITY,
            },
            Prior::TruncatedNormal {
                mean: 0.0,
                sd: 1.0,
                lower: 2.0,
                upper: 4.0,
            },
            Prior::Uniform {
                lower: -1.0,
                upper: 2.0,
            },
            Prior::HalfNormal { scale: 0.05 },
        ];
        for p in priors {
            let (lo, hi) = p.bounds();
            let t = Transform::for_bounds(lo, hi);
            // trapezoid over a wide x range
            let (a, b, n) = (-40.0, 40.0, 400_000);
            let h = (b - a) / n as f64;
            let mut total = 0.0;
            for k in 0..=n {
                let x = a + h * k as f64;
                let (v, _, lj, _) = t.forward(x);
                let (l, _) = prior_logpdf(&p, v);
                let f = (l + lj).exp();
                total += if k == 0 || k == n { 0.5 * f } else { f };
            }
            total *= h;
            assert!((total - 1.0).abs() < 1e-6, "{p}: integrates to {total}");
        }
    }

    #[test]
    fn prior_gradients_match_finite_differences() {
        let p = Prior::TruncatedNormal {
            mean: 2.0,
            sd: 0.7,
            lower: 0.0,
            upper: 5.0,
        };
        for v in [0.3, 1.9, 4.2] {
            let h = 1e-6;
            let fd = (prior_logpdf(&p, v + h).0 - prior_logpdf(&p, v - h).0) / (2.0 * h);
            assert!((prior_logpdf(&p, v).1 - fd).abs() < 1e-6);
        }
        let q = Prior::HalfNormal { scale: 0.2 };
        let h = 1e-7;
        let fd = (prior_logpdf(&q, 0.3 + h).0 - prior_logpdf(&q, 0.3 - h).0) / (2.0 * h);
        assert!((prior_logpdf(&q, 0.3).1 - fd).abs() < 1e-6);
    }
}

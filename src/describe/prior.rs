//! Prior specifications as written in object files, and the resolved priors the model compiler uses.
//!
//! A parameter's prior is one of: a truncated normal (`{mean, sd, bounds}`), a uniform
//! (`{uniform: [lo, hi]}`), a half-normal scale (`{half_normal: s}`, for noise scales), or a fixed value
//! (`{fixed: v}`). Missing bounds default to the parameter's physical limits.

use serde::{Deserialize, Serialize};

use super::yaml::Checker;

/// A prior as written in an object file's `priors:` map.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PriorSpec {
    /// Mean of a truncated normal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean: Option<f64>,
    /// Standard deviation of a truncated normal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sd: Option<f64>,
    /// `[lower, upper]` truncation bounds; default: the parameter's physical limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bounds: Option<[f64; 2]>,
    /// A uniform prior on `[lower, upper]` (an extension of the format).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uniform: Option<[f64; 2]>,
    /// The scale of a half-normal prior (noise scales).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_normal: Option<f64>,
    /// The parameter is not learned: it takes this value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fixed: Option<f64>,
}

/// A resolved prior: the form is known, bounds are filled in and checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Prior {
    /// Normal(mean, sd) truncated to `[lower, upper]` (either bound may be infinite).
    TruncatedNormal {
        /// Mean of the untruncated normal.
        mean: f64,
        /// Standard deviation of the untruncated normal.
        sd: f64,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// Uniform on `[lower, upper]` (both finite).
    Uniform {
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// Half-normal with this scale, on `[0, inf)`.
    HalfNormal {
        /// Scale.
        scale: f64,
    },
    /// Not learned.
    Fixed(f64),
}

impl Prior {
    /// The support `[lower, upper]` of the prior.
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            Prior::TruncatedNormal { lower, upper, .. } | Prior::Uniform { lower, upper } => (lower, upper),
            Prior::HalfNormal { .. } => (0.0, f64::INFINITY),
            Prior::Fixed(v) => (v, v),
        }
    }

    /// Whether the parameter is fixed (not learned).
    pub fn is_fixed(&self) -> bool {
        matches!(self, Prior::Fixed(_))
    }

    /// A representative value: the mean (truncated normal), mid-point (uniform), scale (half-normal)
    /// or the fixed value.
    pub fn center(&self) -> f64 {
        match *self {
            Prior::TruncatedNormal { mean, .. } => mean,
            Prior::Uniform { lower, upper } => 0.5 * (lower + upper),
            Prior::HalfNormal { scale } => scale,
            Prior::Fixed(v) => v,
        }
    }

    /// The spec that writes this prior back (used when writing posteriors and round trips).
    pub fn to_spec(&self) -> PriorSpec {
        match *self {
            Prior::TruncatedNormal { mean, sd, lower, upper } => PriorSpec {
                mean: Some(mean),
                sd: Some(sd),
                bounds: (lower.is_finite() || upper.is_finite()).then_some([lower, upper]),
                ..Default::default()
            },
            Prior::Uniform { lower, upper } => PriorSpec {
                uniform: Some([lower, upper]),
                ..Default::default()
            },
            Prior::HalfNormal { scale } => PriorSpec {
                half_normal: Some(scale),
                ..Default::default()
            },
            Prior::Fixed(v) => PriorSpec {
                fixed: Some(v),
                ..Default::default()
            },
        }
    }
}

impl std::fmt::Display for Prior {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Prior::TruncatedNormal { mean, sd, lower, upper } => {
                write!(f, "N({mean}, {sd}) on [{lower}, {upper}]")
            }
            Prior::Uniform { lower, upper } => write!(f, "U({lower}, {upper})"),
            Prior::HalfNormal { scale } => write!(f, "HalfNormal({scale})"),
            Prior::Fixed(v) => write!(f, "fixed {v}"),
        }
    }
}

impl PriorSpec {
    /// Resolve against the parameter's physical `limits`, recording every problem under `key`.
    /// Returns `None` when the spec is unusable.
    pub fn resolve(&self, key: &str, limits: (f64, f64), ck: &mut Checker<'_>) -> Option<Prior> {
        let forms = [
            self.mean.is_some() || self.sd.is_some() || self.bounds.is_some(),
            self.uniform.is_some(),
            self.half_normal.is_some(),
            self.fixed.is_some(),
        ];
        let n = forms.iter().filter(|&&b| b).count();
        if n != 1 {
            ck.fail(
                key,
                "give exactly one form: {mean, sd[, bounds]}, {uniform: [lo, hi]}, {half_normal: s} or {fixed: v}",
            );
            return None;
        }
        let (lo_lim, hi_lim) = limits;
        let within = |v: f64| v >= lo_lim && v <= hi_lim;
        let limit_text = format!("[{lo_lim}, {hi_lim}]");
        if let Some(v) = self.fixed {
            if !ck.finite(&format!("{key}.fixed"), v) {
                return None;
            }
            if !within(v) {
                ck.fail(
                    format!("{key}.fixed"),
                    format!("{v} is outside the physical range {limit_text}"),
                );
                return None;
            }
            return Some(Prior::Fixed(v));
        }
        if let Some(s) = self.half_normal {
            return ck
                .positive(&format!("{key}.half_normal"), s)
                .then_some(Prior::HalfNormal { scale: s });
        }
        if let Some([lo, hi]) = self.uniform {
            let k = format!("{key}.uniform");
            if !ck.all_finite(&k, &[lo, hi]) {
                return None;
            }
            if lo >= hi {
                ck.fail(k, format!("lower {lo} must be less than upper {hi}"));
                return None;
            }
            if !within(lo) || !within(hi) {
                ck.fail(
                    k,
                    format!("[{lo}, {hi}] must lie within the physical range {limit_text}"),
                );
                return None;
            }
            return Some(Prior::Uniform { lower: lo, upper: hi });
        }
        let (Some(mean), Some(sd)) = (self.mean, self.sd) else {
            let missing = if self.mean.is_none() { "mean" } else { "sd" };
            ck.fail(
                key,
                format!("a truncated normal needs `{missing}` (give mean and sd, bounds optional)"),
            );
            return None;
        };
        let ok_mean = ck.finite(&format!("{key}.mean"), mean);
        let ok_sd = ck.positive(&format!("{key}.sd"), sd);
        let (lower, upper) = match self.bounds {
            Some([lo, hi]) => {
                let k = format!("{key}.bounds");
                if lo.is_nan() || hi.is_nan() {
                    ck.fail(k, "bounds must be numbers, not NaN");
                    return None;
                }
                if lo >= hi {
                    ck.fail(k, format!("lower {lo} must be less than upper {hi}"));
                    return None;
                }
                if lo < lo_lim || hi > hi_lim {
                    ck.fail(
                        k,
                        format!("[{lo}, {hi}] must lie within the physical range {limit_text}"),
                    );
                    return None;
                }
                (lo, hi)
            }
            None => (lo_lim, hi_lim),
        };
        if !(ok_mean && ok_sd) {
            return None;
        }
        if mean < lower || mean > upper {
            ck.fail(
                format!("{key}.mean"),
                format!("mean {mean} is outside its bounds [{lower}, {upper}]"),
            );
            return None;
        }
        Some(Prior::TruncatedNormal { mean, sd, lower, upper })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn resolve(spec: PriorSpec, limits: (f64, f64)) -> (Option<Prior>, usize) {
        let mut ck = Checker::new("");
        let p = spec.resolve("priors.x", limits, &mut ck);
        let n = match ck.finish(std::path::Path::new("f")) {
            Ok(()) => 0,
            Err(crate::describe::DescribeError::Invalid { problems, .. }) => problems.len(),
            Err(e) => panic!("{e}"),
        };
        (p, n)
    }

    #[test]
    fn truncated_normal_defaults_to_physical_limits() {
        let spec = PriorSpec {
            mean: Some(1.0),
            sd: Some(2.0),
            ..Default::default()
        };
        let (p, n) = resolve(spec, (0.0, f64::INFINITY));
        assert_eq!(n, 0);
        assert_eq!(p.unwrap().bounds(), (0.0, f64::INFINITY));
    }

    #[test]
    fn rejects_bad_forms() {
        let bad = [
            PriorSpec {
                mean: Some(1.0),
                ..Default::default()
            },
            PriorSpec {
                mean: Some(1.0),
                sd: Some(0.0),
                ..Default::default()
            },
            PriorSpec {
                mean: Some(5.0),
                sd: Some(1.0),
                bounds: Some([0.0, 2.0]),
                ..Default::default()
            },
            PriorSpec {
                mean: Some(1.0),
                sd: Some(1.0),
                bounds: Some([2.0, 2.0]),
                ..Default::default()
            },
            PriorSpec {
                fixed: Some(1.0),
                half_normal: Some(1.0),
                ..Default::default()
            },
            PriorSpec {
                fixed: Some(f64::NAN),
                ..Default::default()
            },
            PriorSpec {
                uniform: Some([1.0, 0.0]),
                ..Default::default()
            },
            PriorSpec::default(),
        ];
        for spec in bad {
            let (p, n) = resolve(spec.clone(), (0.0, 10.0));
            assert!(p.is_none() && n >= 1, "{spec:?} accepted");
        }
    }

    #[test]
    fn spec_round_trip() {
        for p in [
            Prior::TruncatedNormal {
                mean: 1.0,
                sd: 0.5,
                lower: 0.0,
                upper: 3.0,
            },
            Prior::Uniform {
                lower: -1.0,
                upper: 1.0,
            },
            Prior::HalfNormal { scale: 0.1 },
            Prior::Fixed(0.25),
        ] {
            let (q, n) = resolve(p.to_spec(), (-10.0, 10.0));
            assert_eq!((q, n), (Some(p), 0));
        }
    }
}

//! Summaries of prediction errors: the mean, median and maximum of one error ([`Summary`]), of the
//! position error and the absolute heading error ([`ErrorStats`]), per rollout and pooled over the
//! rows of many.

use serde::Serialize;

use super::Rollout;

/// Mean, median and maximum of one error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// Maximum.
    pub max: f64,
}

impl Summary {
    /// The summary of `values` (all zero when empty).
    pub fn of(values: &[f64]) -> Self {
        if values.is_empty() {
            return Self {
                mean: 0.0,
                median: 0.0,
                max: 0.0,
            };
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        Self {
            mean: v.iter().sum::<f64>() / n as f64,
            median,
            max: v[n - 1],
        }
    }
}

/// Position error (m) and absolute heading error (rad) summaries.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorStats {
    /// Rows the summaries are over.
    pub rows: usize,
    /// Position error (m).
    pub position: Summary,
    /// Absolute heading error (rad).
    pub heading: Summary,
}

impl ErrorStats {
    /// Summaries of position errors and (signed) heading errors.
    pub fn of(position: &[f64], heading: &[f64]) -> Self {
        let abs: Vec<f64> = heading.iter().map(|h| h.abs()).collect();
        Self {
            rows: position.len(),
            position: Summary::of(position),
            heading: Summary::of(&abs),
        }
    }
}

/// The errors of `rollouts` pooled over all their rows.
pub(super) fn pooled<'a>(rollouts: impl Iterator<Item = &'a Rollout>) -> ErrorStats {
    let (mut p, mut h) = (Vec::new(), Vec::new());
    for r in rollouts {
        p.extend(&r.position_error);
        h.extend(&r.heading_error);
    }
    ErrorStats::of(&p, &h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_mean_median_max() {
        let s = Summary::of(&[3.0, 1.0, 2.0, 10.0]);
        assert_eq!((s.mean, s.median, s.max), (4.0, 2.5, 10.0));
        let s = Summary::of(&[5.0, 1.0, 2.0]);
        assert_eq!((s.median, s.max), (2.0, 5.0));
        let e = ErrorStats::of(&[1.0], &[-0.5]);
        assert_eq!(e.heading.max, 0.5);
    }
}

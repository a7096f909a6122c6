//! Coefficient ("big-M") tightening of binaries in one-sided linear rows, from the variable bounds.
//!
//! For a row `sum_i a_i x_i <= b` and a binary `x_k`, let `U` be the largest value that
//! `sum_{i != k} a_i x_i` can take within the variable bounds. If `a_k > 0` and `U < b < U + a_k`, the
//! row is slack whenever `x_k = 0`, and replacing `(a_k, b)` by `(a_k - (b - U), U)` keeps exactly the
//! same integer-feasible points (for `x_k = 1` the row reads `sum <= b - a_k` either way) while the
//! relaxation gets tighter. Symmetrically, for `a_k < 0` and `b < U < b - a_k` the coefficient becomes
//! `b - U`. This is what turns a too-large big-M (say `1e4` in a 5 m room) into the exact
//! `M_j = max over the box of b_j - A_j p`. Rows with `>=` are handled by negation; equality and range
//! rows are left alone. The tightened rows are used only in the relaxations: incumbents are always
//! checked against the original rows.
//!
//! The bounds used are the variable bounds after [`propagate_bounds`] (feasibility-based bound
//! tightening over all rows): in an MPC the reachable box of a state after `t` steps is much smaller
//! than the room, so the big-M of an obstacle face shrinks accordingly, and faces that cannot be
//! reached fix their binary to 0.

use super::problem::LinearRow;

/// A small relative safety margin so rounding never cuts off a feasible point.
const MARGIN: f64 = 1e-9;

/// Returns the rows with tightened binary coefficients, and the number of coefficients changed.
pub(crate) fn tighten_rows(
    rows: &[LinearRow],
    lower: &[f64],
    upper: &[f64],
    is_binary: &[bool],
) -> (Vec<LinearRow>, usize) {
    let mut changed = 0;
    let out = rows
        .iter()
        .map(|row| {
            let (neg, b) = match (row.lower.is_finite(), row.upper.is_finite()) {
                (false, true) => (false, row.upper),
                (true, false) => (true, -row.lower),
                _ => return row.clone(),
            };
            let mut a: Vec<(usize, f64)> = row.coeffs.iter().map(|&(j, v)| (j, if neg { -v } else { v })).collect();
            let mut b = b;
            for k in 0..a.len() {
                let (jk, ak) = a[k];
                if !is_binary[jk] || lower[jk] != 0.0 || upper[jk] != 1.0 {
                    continue;
                }
                let mut u = 0.0;
                for (i, &(j, v)) in a.iter().enumerate() {
                    if i != k {
                        u += if v > 0.0 { v * upper[j] } else { v * lower[j] };
                    }
                }
                if !u.is_finite() {
                    continue;
                }
                let u = u + MARGIN * (1.0 + u.abs());
                if ak > 0.0 && u < b && u + ak > b {
                    a[k].1 = ak - (b - u);
                    b = u;
                    changed += 1;
                } else if ak < 0.0 && b < u && u < b - ak {
                    a[k].1 = b - u;
                    changed += 1;
                }
            }
            let coeffs = a.into_iter().map(|(j, v)| (j, if neg { -v } else { v })).collect();
            let (lower, upper) = if neg {
                (-b, f64::INFINITY)
            } else {
                (f64::NEG_INFINITY, b)
            };
            LinearRow {
                coeffs,
                lower,
                upper,
                name: row.name.clone(),
            }
        })
        .collect();
    (out, changed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::miqp::problem::test_row as row;

    #[test]
    fn shrinks_a_big_m_to_the_box() {
        // p >= 1 - M (1 - v) with p in [-2, 3], M = 1000:  -p + M v <= M - 1
        let rows = [row(&[(0, -1.0), (1, 1000.0)], f64::NEG_INFINITY, 999.0)];
        let (out, n) = tighten_rows(&rows, &[-2.0, 0.0], &[3.0, 1.0], &[false, true]);
        assert_eq!(n, 1);
        // the exact M is max over p of 1 - p = 3:  -p + 3 v <= 2
        let r = &out[0];
        assert!((r.coeffs[1].1 - 3.0).abs() < 1e-6, "{r:?}");
        assert!((r.upper - 2.0).abs() < 1e-6, "{r:?}");
        // same integer points: v = 1 -> p >= 1; v = 0 -> p >= -2 (the box)
    }

    #[test]
    fn handles_ge_rows_and_negative_coefficients() {
        // p - M v >= -M + 1 (same constraint written as >=)
        let rows = [row(&[(0, 1.0), (1, -1000.0)], -999.0, f64::INFINITY)];
        let (out, n) = tighten_rows(&rows, &[-2.0, 0.0], &[3.0, 1.0], &[false, true]);
        assert_eq!(n, 1);
        assert!((out[0].coeffs[1].1 + 3.0).abs() < 1e-6);
        assert!((out[0].lower + 2.0).abs() < 1e-6);
        // x <= 10 - 1000 (1 - v) written as x - 1000 v <= -990, x in [0, 5]: a_k > 0 side
        // negative coefficient case: x - 100 y <= 1 with x in [0, 5]; y = 1 makes it slack
        let rows = [row(&[(0, 1.0), (1, -100.0)], f64::NEG_INFINITY, 1.0)];
        let (out, n) = tighten_rows(&rows, &[0.0, 0.0], &[5.0, 1.0], &[false, true]);
        assert_eq!(n, 1);
        assert!((out[0].coeffs[1].1 + 4.0).abs() < 1e-6);
    }

    #[test]
    fn leaves_unbounded_equality_and_tight_rows() {
        let rows = [
            row(&[(0, -1.0), (1, 1000.0)], f64::NEG_INFINITY, 999.0),
            row(&[(0, -1.0), (1, 3.0)], 2.0, 2.0),
        ];
        let (out, n) = tighten_rows(&rows, &[f64::NEG_INFINITY, 0.0], &[3.0, 1.0], &[false, true]);
        assert_eq!(n, 0);
        assert_eq!(out, rows.to_vec());
        let tight = [row(&[(0, -1.0), (1, 3.0)], f64::NEG_INFINITY, 2.0 + 1e-12)];
        let (_, n) = tighten_rows(&tight, &[-2.0, 0.0], &[3.0, 1.0], &[false, true]);
        assert_eq!(n, 0);
    }
}

/// Bounds implied by the rows (one pass of feasibility-based bound tightening per round): for every
/// row `lo <= sum a_i x_i <= hi` and variable `j`, `a_j x_j <= hi - min_{i != j} a_i x_i` and
/// `a_j x_j >= lo - max_{i != j} a_i x_i`. Binary bounds are rounded inward to integers. Each new
/// bound is relaxed outward by a relative margin so rounding never cuts off a feasible point; the
/// result is valid for every feasible point, so it may be used to tighten big-M coefficients.
/// Returns `None` when the bounds cross by more than the margin (the rows are infeasible).
pub(crate) fn propagate_bounds(
    rows: &[LinearRow],
    lower: &[f64],
    upper: &[f64],
    is_binary: &[bool],
    rounds: usize,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut lo = lower.to_vec();
    let mut hi = upper.to_vec();
    let widen = |v: f64| MARGIN * 10.0 * (1.0 + v.abs());
    // A row derives its bounds from its variables' bounds alone, so one whose variables have not
    // changed since it was last processed (by itself included) would change nothing: it is skipped,
    // with the same result. `stamp[j]` is the tick of variable `j`'s last change, `seen[r]` the tick
    // row `r` was last processed at (ticks start at 1, so every row is processed once).
    let mut tick: u64 = 0;
    let mut stamp = vec![0u64; lo.len()];
    let mut seen = vec![0u64; rows.len()];
    for _ in 0..rounds {
        let mut changed = false;
        for (r, row) in rows.iter().enumerate() {
            if row.coeffs.iter().all(|&(j, _)| stamp[j] < seen[r]) {
                continue;
            }
            tick += 1;
            seen[r] = tick;
            if row.coeffs.len() < 2 {
                // single-variable rows are plain bounds
                if let [(j, a)] = row.coeffs[..] {
                    let (l, u) = if a > 0.0 {
                        (row.lower / a, row.upper / a)
                    } else {
                        (row.upper / a, row.lower / a)
                    };
                    if l.is_finite() && l - widen(l) > lo[j] {
                        lo[j] = l - widen(l);
                        changed = true;
                        stamp[j] = tick;
                    }
                    if u.is_finite() && u + widen(u) < hi[j] {
                        hi[j] = u + widen(u);
                        changed = true;
                        stamp[j] = tick;
                    }
                }
                continue;
            }
            // activity bounds with counts of infinite contributions
            let (mut min_fin, mut min_inf, mut max_fin, mut max_inf) = (0.0, 0usize, 0.0, 0usize);
            let contrib = |j: usize, a: f64, lo: &[f64], hi: &[f64]| {
                let (mn, mx) = if a > 0.0 {
                    (a * lo[j], a * hi[j])
                } else {
                    (a * hi[j], a * lo[j])
                };
                (mn, mx)
            };
            for &(j, a) in &row.coeffs {
                let (mn, mx) = contrib(j, a, &lo, &hi);
                if mn.is_finite() {
                    min_fin += mn;
                } else {
                    min_inf += 1;
                }
                if mx.is_finite() {
                    max_fin += mx;
                } else {
                    max_inf += 1;
                }
            }
            for &(j, a) in &row.coeffs {
                let (mn, mx) = contrib(j, a, &lo, &hi);
                // min and max of the rest of the row
                let rest_min = match (mn.is_finite(), min_inf) {
                    (true, 0) => min_fin - mn,
                    (false, 1) => min_fin,
                    _ => f64::NEG_INFINITY,
                };
                let rest_max = match (mx.is_finite(), max_inf) {
                    (true, 0) => max_fin - mx,
                    (false, 1) => max_fin,
                    _ => f64::INFINITY,
                };
                // a_j x_j in [row.lower - rest_max, row.upper - rest_min]
                let (al, au) = (row.lower - rest_max, row.upper - rest_min);
                let (mut l, mut u) = if a > 0.0 { (al / a, au / a) } else { (au / a, al / a) };
                if l.is_finite() {
                    l -= widen(l) + MARGIN * 10.0 * (rest_max.abs().min(1e12) / a.abs());
                }
                if u.is_finite() {
                    u += widen(u) + MARGIN * 10.0 * (rest_min.abs().min(1e12) / a.abs());
                }
                if is_binary[j] {
                    l = (l - 1e-6).ceil();
                    u = (u + 1e-6).floor();
                }
                if l > lo[j] + 1e-9 * (1.0 + lo[j].abs()) {
                    lo[j] = l;
                    changed = true;
                    stamp[j] = tick;
                }
                if u < hi[j] - 1e-9 * (1.0 + hi[j].abs()) {
                    hi[j] = u;
                    changed = true;
                    stamp[j] = tick;
                }
            }
        }
        for j in 0..lo.len() {
            if lo[j] > hi[j] + 1e-6 * (1.0 + lo[j].abs().max(hi[j].abs())) {
                return None;
            }
            if lo[j] > hi[j] {
                if is_binary[j] {
                    return None;
                }
                // crossed within the margin: keep the interval spanned by both
                std::mem::swap(&mut lo[j], &mut hi[j]);
                tick += 1;
                stamp[j] = tick;
            }
        }
        if !changed {
            break;
        }
    }
    Some((lo, hi))
}

#[cfg(test)]
mod propagation_tests {
    use super::*;

    #[test]
    fn reach_bounds_follow_velocity_rows() {
        // p0 = 1 (equality), |p1 - p0| <= 0.25, |p2 - p1| <= 0.25, all in the room [0, 5]
        let rows = vec![
            LinearRow {
                coeffs: vec![(0, 1.0)],
                lower: 1.0,
                upper: 1.0,
                name: "init".into(),
            },
            LinearRow {
                coeffs: vec![(1, 1.0), (0, -1.0)],
                lower: -0.25,
                upper: 0.25,
                name: "v1".into(),
            },
            LinearRow {
                coeffs: vec![(2, 1.0), (1, -1.0)],
                lower: -0.25,
                upper: 0.25,
                name: "v2".into(),
            },
            // b may be 1 only if p2 >= 3: p2 - 5 b >= -2  (unreachable: b must be 0)
            LinearRow {
                coeffs: vec![(2, 1.0), (3, -5.0)],
                lower: -2.0,
                upper: f64::INFINITY,
                name: "face".into(),
            },
        ];
        let (lo, hi) = propagate_bounds(
            &rows,
            &[0.0, 0.0, 0.0, 0.0],
            &[5.0, 5.0, 5.0, 1.0],
            &[false, false, false, true],
            10,
        )
        .unwrap();
        assert!(
            (lo[2] - 0.5).abs() < 1e-6 && (hi[2] - 1.5).abs() < 1e-6,
            "{lo:?} {hi:?}"
        );
        assert_eq!((lo[3], hi[3]), (0.0, 0.0));
        // crossing bounds are reported
        let bad = vec![LinearRow {
            coeffs: vec![(0, 1.0), (1, 1.0)],
            lower: 3.0,
            upper: f64::INFINITY,
            name: "r".into(),
        }];
        assert!(propagate_bounds(&bad, &[0.0, 0.0], &[1.0, 1.0], &[false, false], 5).is_none());
    }

    #[test]
    fn skipping_unchanged_rows_gives_the_rounds_of_full_passes() {
        // one call of one round processes every row once (a full pass); `rounds` full passes,
        // stopping at the first that changes nothing, must give what one call of `rounds` gives
        use rand::rngs::StdRng;
        use rand::{Rng, SeedableRng};
        let mut rng = StdRng::seed_from_u64(7);
        for case in 0..200 {
            let n = rng.random_range(2..9);
            let is_bin: Vec<bool> = (0..n).map(|_| rng.random_bool(0.3)).collect();
            let lower: Vec<f64> = (0..n)
                .map(|j| if is_bin[j] { 0.0 } else { rng.random_range(-5.0..0.0) })
                .collect();
            let upper: Vec<f64> = (0..n)
                .map(|j| if is_bin[j] { 1.0 } else { rng.random_range(0.0..5.0) })
                .collect();
            let rows: Vec<LinearRow> = (0..rng.random_range(1..10))
                .map(|_| {
                    let k = rng.random_range(1..4);
                    let coeffs: Vec<(usize, f64)> = (0..k)
                        .map(|_| (rng.random_range(0..n), rng.random_range(-3.0..3.0)))
                        .collect();
                    let c = rng.random_range(-2.0..2.0);
                    let (l, u) = match rng.random_range(0..3) {
                        0 => (c, c),
                        1 => (f64::NEG_INFINITY, c),
                        _ => (c - 1.0, f64::INFINITY),
                    };
                    LinearRow {
                        coeffs,
                        lower: l,
                        upper: u,
                        name: "r".into(),
                    }
                })
                .collect();
            for rounds in [1, 3, 20] {
                let mut passes = Some((lower.clone(), upper.clone()));
                for _ in 0..rounds {
                    let Some((l, u)) = passes.clone() else { break };
                    let next = propagate_bounds(&rows, &l, &u, &is_bin, 1);
                    let same = next.as_ref() == Some(&(l, u));
                    passes = next;
                    if same {
                        break;
                    }
                }
                assert_eq!(
                    propagate_bounds(&rows, &lower, &upper, &is_bin, rounds),
                    passes,
                    "case {case}, {rounds} rounds"
                );
            }
        }
    }
}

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
            let mut a: Vec<(usize, f64)> = row
                .coeffs
                .iter()
                .map(|&(j, v)| (j, if neg { -v } else { v }))
                .collect();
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
            let coeffs = a
                .into_iter()
                .map(|(j, v)| (j, if neg { -v } else { v }))
                .collect();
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

    fn row(coeffs: &[(usize, f64)], lower: f64, upper: f64) -> LinearRow {
        LinearRow {
            coeffs: coeffs.to_vec(),
            lower,
            upper,
            name: "r".into(),
        }
    }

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
        let (out, n) = tighten_rows(
            &rows,
            &[f64::NEG_INFINITY, 0.0],
            &[3.0, 1.0],
            &[false, true],
        );
        assert_eq!(n, 0);
        assert_eq!(out, rows.to_vec());
        let tight = [row(&[(0, -1.0), (1, 3.0)], f64::NEG_INFINITY, 2.0 + 1e-12)];
        let (_, n) = tighten_rows(&tight, &[-2.0, 0.0], &[3.0, 1.0], &[false, true]);
        assert_eq!(n, 0);
    }
}

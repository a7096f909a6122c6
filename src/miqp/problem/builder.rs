//! The builder of a [`MiqpProblem`]: [`ProblemBuilder`] collects the variables, objective terms, rows
//! and cone blocks as they are given, and [`ProblemBuilder::build`] validates them (non-finite data,
//! indices out of range, crossed bounds, malformed cone blocks, a non-convex objective) and makes the
//! problem, with repeated entries summed and the bounds of binaries intersected with `[0, 1]`.

use super::{shown, ConeHead, LinearRow, MiqpProblem, SocBlock};
use crate::miqp::convex::check_convex;
use crate::miqp::error::{MiqpError, Result};

/// Builds a [`MiqpProblem`]; all checks happen in [`ProblemBuilder::build`].
///
/// Variables created by [`ProblemBuilder::new`] and [`ProblemBuilder::add_var`] default to free
/// (`-inf..inf`) unless bounds are given.
#[derive(Clone, Debug, Default)]
pub struct ProblemBuilder {
    quad: Vec<(usize, usize, f64)>,
    q: Vec<(usize, f64)>,
    constant: f64,
    rows: Vec<LinearRow>,
    cones: Vec<SocBlock>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    is_binary: Vec<bool>,
    names: Vec<String>,
    implied: Vec<(usize, bool, bool)>,
}

impl ProblemBuilder {
    /// A builder with `num_vars` free continuous variables.
    pub fn new(num_vars: usize) -> Self {
        ProblemBuilder {
            lower: vec![f64::NEG_INFINITY; num_vars],
            upper: vec![f64::INFINITY; num_vars],
            is_binary: vec![false; num_vars],
            names: vec![String::new(); num_vars],
            ..Default::default()
        }
    }

    /// Number of variables so far.
    pub fn num_vars(&self) -> usize {
        self.lower.len()
    }

    /// Number of linear rows so far.
    pub fn num_rows(&self) -> usize {
        self.rows.len()
    }

    /// Adds a continuous variable with bounds and a name (`""` for none); returns its index.
    pub fn add_var(&mut self, name: impl Into<String>, lower: f64, upper: f64) -> usize {
        self.lower.push(lower);
        self.upper.push(upper);
        self.is_binary.push(false);
        self.names.push(name.into());
        self.lower.len() - 1
    }

    /// Adds a binary variable with a name; returns its index.
    pub fn add_binary(&mut self, name: impl Into<String>) -> usize {
        let j = self.add_var(name, 0.0, 1.0);
        self.is_binary[j] = true;
        j
    }

    /// Adds `value` to the symmetric entries `P[i][j]` and `P[j][i]` (one entry when `i == j`); the
    /// objective term is `1/2 x'Px`, so `quadratic(i, i, 2.0)` contributes `x_i^2`.
    pub fn quadratic(&mut self, i: usize, j: usize, value: f64) -> &mut Self {
        self.quad.push((i.min(j), i.max(j), value));
        self
    }

    /// Adds `value` to the linear objective coefficient of variable `j`.
    pub fn linear(&mut self, j: usize, value: f64) -> &mut Self {
        self.q.push((j, value));
        self
    }

    /// Adds `value` to the objective constant.
    pub fn constant(&mut self, value: f64) -> &mut Self {
        self.constant += value;
        self
    }

    /// Sets the bounds of variable `j` (an out-of-range `j` is reported by [`ProblemBuilder::build`]).
    pub fn bounds(&mut self, j: usize, lower: f64, upper: f64) -> &mut Self {
        self.ensure(j);
        self.lower[j] = lower;
        self.upper[j] = upper;
        self
    }

    /// Marks variable `j` as binary; its bounds are intersected with `[0, 1]`.
    pub fn binary(&mut self, j: usize) -> &mut Self {
        self.ensure(j);
        self.is_binary[j] = true;
        self
    }

    /// Declares that the rows and cones imply variable `j`'s lower bound (`lower`) and upper bound
    /// (`upper`): every point that satisfies them, with the binaries within `[0, 1]` and the other
    /// bounds, satisfies that bound too (a heading limited by rate rows from a known start, a force
    /// inside a disc). The convex relaxation then has no row for those sides, which makes every
    /// interior-point iteration cheaper. The bound stays part of the problem: propagation, big-M
    /// tightening and the certified bound of an early-stopped node use it, and every candidate is
    /// checked against it. A relaxation with a row left out is only looser, so a declaration that
    /// does not hold never makes a reported bound invalid; it can cost the search its candidates (a
    /// relaxed point outside the bound is none). Binaries are unaffected (their rows carry the
    /// branching). An out-of-range `j` is reported by [`ProblemBuilder::build`].
    ///
    /// ```
    /// use pamkit::miqp::{MiqpSolver, ProblemBuilder, Settings, Status};
    ///
    /// // a position chained from a known start: x1 in [-1, 1], |x2 - x1| <= 1, so x2 in [-2, 2]
    /// // holds at every feasible point and needs no row of its own
    /// let mut pb = ProblemBuilder::new(0);
    /// let x1 = pb.add_var("x1", -1.0, 1.0);
    /// let x2 = pb.add_var("x2", -2.0, 2.0);
    /// pb.row(&[(x2, 1.0), (x1, -1.0)], -1.0, 1.0);
    /// pb.implied_bounds(x2, true, true);
    /// // min (x2 - 5)^2: the chain stops x2 at 2
    /// pb.quadratic(x2, x2, 2.0).linear(x2, -10.0).constant(25.0);
    /// let problem = pb.build()?;
    /// assert_eq!(problem.bound_implied(x2), (true, true));
    /// let result = MiqpSolver::new(&problem, Settings::default())?.solve()?;
    /// assert_eq!(result.status, Status::Optimal);
    /// assert!((result.x.unwrap()[x2] - 2.0).abs() < 1e-6);
    /// # Ok::<(), pamkit::miqp::MiqpError>(())
    /// ```
    pub fn implied_bounds(&mut self, j: usize, lower: bool, upper: bool) -> &mut Self {
        self.implied.push((j, lower, upper));
        self
    }

    /// Names variable `j`.
    pub fn name(&mut self, j: usize, name: impl Into<String>) -> &mut Self {
        self.ensure(j);
        self.names[j] = name.into();
        self
    }

    fn ensure(&mut self, j: usize) {
        // Indices far beyond the current size are an input error found by `build`; growing the
        // vectors to a huge size would be a resource bug, so cap the growth.
        if j >= self.lower.len() && j < self.lower.len() + 1_000_000 {
            let n = j + 1;
            self.lower.resize(n, f64::NEG_INFINITY);
            self.upper.resize(n, f64::INFINITY);
            self.is_binary.resize(n, false);
            self.names.resize(n, String::new());
        }
    }

    /// Adds the row `lower <= sum coef * x[var] <= upper` without a name (shown as `c[r]`); returns
    /// its index `r`. Repeated variables in `coeffs` are summed.
    pub fn row(&mut self, coeffs: &[(usize, f64)], lower: f64, upper: f64) -> usize {
        self.named_row(String::new(), coeffs, lower, upper)
    }

    /// Like [`ProblemBuilder::row`] with an explicit name.
    pub fn named_row(&mut self, name: impl Into<String>, coeffs: &[(usize, f64)], lower: f64, upper: f64) -> usize {
        self.rows.push(LinearRow {
            coeffs: coeffs.to_vec(),
            lower,
            upper,
            name: name.into(),
        });
        self.rows.len() - 1
    }

    /// Adds `a'x == rhs`.
    pub fn eq(&mut self, coeffs: &[(usize, f64)], rhs: f64) -> usize {
        self.row(coeffs, rhs, rhs)
    }

    /// Adds `a'x <= rhs`.
    pub fn le(&mut self, coeffs: &[(usize, f64)], rhs: f64) -> usize {
        self.row(coeffs, f64::NEG_INFINITY, rhs)
    }

    /// Adds `a'x >= rhs`.
    pub fn ge(&mut self, coeffs: &[(usize, f64)], rhs: f64) -> usize {
        self.row(coeffs, rhs, f64::INFINITY)
    }

    /// Adds the cone block `|| (c_i x_i) || <= head` without a name (shown as `soc[k]`); returns its
    /// index `k`.
    pub fn soc(&mut self, head: ConeHead, tail: &[(usize, f64)]) -> usize {
        self.named_soc(String::new(), head, tail)
    }

    /// Like [`ProblemBuilder::soc`] with an explicit name.
    pub fn named_soc(&mut self, name: impl Into<String>, head: ConeHead, tail: &[(usize, f64)]) -> usize {
        self.cones.push(SocBlock {
            head,
            tail: tail.to_vec(),
            name: name.into(),
        });
        self.cones.len() - 1
    }

    /// Validates the data and produces the problem.
    pub fn build(&self) -> Result<MiqpProblem> {
        let n = self.num_vars();
        let check_index = |location: &dyn Fn() -> String, j: usize| -> Result<()> {
            if j >= n {
                return Err(MiqpError::IndexOutOfRange {
                    location: location(),
                    index: j,
                    num_vars: n,
                });
            }
            Ok(())
        };
        let finite = |location: &dyn Fn() -> String, v: f64| -> Result<()> {
            if !v.is_finite() {
                return Err(MiqpError::NonFinite {
                    location: location(),
                    value: v,
                });
            }
            Ok(())
        };
        let names = &self.names[..n];
        let vname = |j: usize| shown(&names[j], "x", j);

        finite(&|| "objective constant".into(), self.constant)?;
        let mut q = vec![0.0; n];
        for &(j, v) in &self.q {
            check_index(&|| "linear objective".into(), j)?;
            finite(&|| format!("q[{}]", vname(j)), v)?;
            q[j] += v;
        }
        for &(i, j, v) in &self.quad {
            check_index(&|| "quadratic objective".into(), j)?;
            finite(&|| format!("P[{}][{}]", vname(i), vname(j)), v)?;
        }
        // keyed by (column, row), so column-major
        let p_upper = merged(&self.quad, |&(i, j, _)| (j, i), |&(_, _, v)| v, |(j, i), v| (i, j, v));
        check_convex(n, &p_upper, names)?;

        let mut lower = self.lower.clone();
        let mut upper = self.upper.clone();
        for j in 0..n {
            let (l, u) = (lower[j], upper[j]);
            if l.is_nan() || u.is_nan() || l == f64::INFINITY || u == f64::NEG_INFINITY {
                return Err(MiqpError::NonFinite {
                    location: format!("bounds of variable {}", vname(j)),
                    value: if l.is_nan() || l == f64::INFINITY { l } else { u },
                });
            }
            if l > u {
                return Err(MiqpError::BoundsCrossed {
                    location: format!("variable {}", vname(j)),
                    lower: l,
                    upper: u,
                });
            }
            if self.is_binary[j] {
                lower[j] = l.max(0.0);
                upper[j] = u.min(1.0);
            }
        }

        let mut implied = vec![(false, false); n];
        for &(j, l, u) in &self.implied {
            check_index(&|| "implied_bounds".into(), j)?;
            implied[j].0 |= l;
            implied[j].1 |= u;
        }

        let mut rows = Vec::with_capacity(self.rows.len());
        for (r, row) in self.rows.iter().enumerate() {
            let loc = || format!("row {r} ({})", shown(&row.name, "c", r));
            for &(j, v) in &row.coeffs {
                check_index(&loc, j)?;
                finite(&|| format!("{}, variable {}", loc(), vname(j)), v)?;
            }
            let (l, u) = (row.lower, row.upper);
            if l.is_nan() || u.is_nan() || l == f64::INFINITY || u == f64::NEG_INFINITY {
                return Err(MiqpError::NonFinite {
                    location: format!("bounds of {}", loc()),
                    value: if l.is_nan() || l == f64::INFINITY { l } else { u },
                });
            }
            if l > u {
                return Err(MiqpError::BoundsCrossed {
                    location: loc(),
                    lower: l,
                    upper: u,
                });
            }
            rows.push(LinearRow {
                coeffs: merged(&row.coeffs, |&(j, _)| j, |&(_, v)| v, |j, v| (j, v)),
                lower: l,
                upper: u,
                name: row.name.clone(),
            });
        }

        for (k, cone) in self.cones.iter().enumerate() {
            let bad = |reason: String| MiqpError::InvalidCone { block: k, reason };
            if cone.tail.is_empty() {
                return Err(bad("the tail has no entries".into()));
            }
            let mut seen = Vec::new();
            for &(j, c) in &cone.tail {
                check_index(&|| format!("cone {k} ({})", shown(&cone.name, "soc", k)), j)?;
                if !c.is_finite() || c == 0.0 {
                    return Err(bad(format!(
                        "tail scale {c} of {} must be finite and nonzero",
                        vname(j)
                    )));
                }
                if seen.contains(&j) {
                    return Err(bad(format!("variable {} repeats in the tail", vname(j))));
                }
                seen.push(j);
            }
            match cone.head {
                ConeHead::Var { var, coef } => {
                    check_index(&|| format!("cone {k} ({}) head", shown(&cone.name, "soc", k)), var)?;
                    if !(coef.is_finite() && coef > 0.0) {
                        return Err(bad(format!("head scale {coef} must be finite and > 0")));
                    }
                    if seen.contains(&var) {
                        return Err(bad(format!("head variable {} is also in the tail", vname(var))));
                    }
                }
                ConeHead::Constant(r) => {
                    if !(r.is_finite() && r >= 0.0) {
                        return Err(bad(format!("constant head {r} must be finite and >= 0")));
                    }
                }
            }
        }

        Ok(MiqpProblem {
            p_upper,
            q,
            constant: self.constant,
            rows,
            cones: self.cones.clone(),
            lower,
            upper,
            is_binary: self.is_binary.clone(),
            implied,
            var_names: names.to_vec(),
        })
    }
}

/// The entries of `items` merged by `key`, in ascending key order, the values of one key summed in
/// the order given, zero sums dropped (a stable sort, so the sums are those of accumulating in order).
fn merged<T, K: Ord + Copy, U>(
    items: &[T],
    key: impl Fn(&T) -> K,
    value: impl Fn(&T) -> f64,
    make: impl Fn(K, f64) -> U,
) -> Vec<U> {
    let mut keyed: Vec<(K, f64)> = items.iter().map(|t| (key(t), value(t))).collect();
    keyed.sort_by_key(|&(k, _)| k);
    let mut out = Vec::with_capacity(keyed.len());
    let mut i = 0;
    while i < keyed.len() {
        let k = keyed[i].0;
        let mut sum = 0.0;
        while i < keyed.len() && keyed[i].0 == k {
            sum += keyed[i].1;
            i += 1;
        }
        if sum != 0.0 {
            out.push(make(k, sum));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_input() {
        let mut b = ProblemBuilder::new(2);
        b.linear(0, f64::NAN);
        assert!(matches!(b.build(), Err(MiqpError::NonFinite { .. })));

        let mut b = ProblemBuilder::new(2);
        b.le(&[(5, 1.0)], 1.0);
        assert!(matches!(b.build(), Err(MiqpError::IndexOutOfRange { index: 5, .. })));

        let mut b = ProblemBuilder::new(2);
        b.implied_bounds(7, true, false);
        let e = b.build().unwrap_err();
        assert!(matches!(e, MiqpError::IndexOutOfRange { index: 7, .. }), "{e}");
        assert!(e.to_string().contains("implied_bounds"), "{e}");

        let mut b = ProblemBuilder::new(2);
        b.bounds(0, 2.0, 1.0);
        let e = b.build().unwrap_err();
        assert!(e.to_string().contains("x[0]"), "{e}");

        let mut b = ProblemBuilder::new(2);
        b.row(&[(0, 1.0)], 1.0, 0.0);
        assert!(matches!(b.build(), Err(MiqpError::BoundsCrossed { .. })));

        let mut b = ProblemBuilder::new(2);
        b.quadratic(0, 0, -1.0);
        assert!(matches!(b.build(), Err(MiqpError::NonConvex { .. })));

        // [[1, 2], [2, 1]] is indefinite
        let mut b = ProblemBuilder::new(2);
        b.quadratic(0, 0, 1.0).quadratic(1, 1, 1.0).quadratic(0, 1, 2.0);
        assert!(matches!(b.build(), Err(MiqpError::NonConvex { .. })));

        // [[0, 1], [1, 0]]: zero pivot with coupling
        let mut b = ProblemBuilder::new(2);
        b.quadratic(0, 1, 1.0);
        assert!(matches!(b.build(), Err(MiqpError::NonConvex { .. })));

        let mut b = ProblemBuilder::new(2);
        b.soc(ConeHead::Var { var: 0, coef: -1.0 }, &[(1, 1.0)]);
        assert!(matches!(b.build(), Err(MiqpError::InvalidCone { block: 0, .. })));
        let mut b = ProblemBuilder::new(2);
        b.soc(ConeHead::Constant(1.0), &[]);
        assert!(matches!(b.build(), Err(MiqpError::InvalidCone { .. })));
    }

    #[test]
    fn accepts_semidefinite_objective() {
        // [[1, 1], [1, 1]] is PSD but singular
        let mut b = ProblemBuilder::new(3);
        b.quadratic(0, 0, 1.0).quadratic(1, 1, 1.0).quadratic(0, 1, 1.0);
        assert!(b.build().is_ok());
        // a 3x3 PSD matrix: [[2,-1,0],[-1,2,-1],[0,-1,2]]
        let mut b = ProblemBuilder::new(3);
        for i in 0..3 {
            b.quadratic(i, i, 2.0);
        }
        b.quadratic(0, 1, -1.0).quadratic(1, 2, -1.0);
        assert!(b.build().is_ok());
    }
}

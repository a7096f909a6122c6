//! The mixed-integer problem type: its data, its names and the checks of a point against it.
//!
//! A [`MiqpProblem`] is
//!
//! ```text
//! minimise   1/2 x'Px + q'x + constant
//! subject to lower_r <= a_r'x <= upper_r        for every linear row r (equality when lower_r == upper_r)
//!            || (c_1 x_{i_1}, ..., c_k x_{i_k}) ||_2 <= head    for every second-order-cone block
//!            lower_j <= x_j <= upper_j           (infinite bounds allowed)
//!            x_j in {0, 1}                       for every binary variable j
//! ```
//!
//! where a cone's head is either `c_t x_t` (a variable, implicitly `>= 0`) or a non-negative constant. Cone
//! entries are single scaled variables, so every block maps one to one onto an MPS quadratic constraint
//! `sum c_i^2 x_i^2 - c_t^2 x_t^2 <= 0`; an affine cone entry is modelled with an auxiliary variable and an
//! equality row. Problems are only made through [`ProblemBuilder::build`], which validates everything it
//! can: non-finite data, indices out of range, crossed bounds, and a non-convex objective.
//!
//! Names are optional: a variable, row or cone block without one (an empty name) is called by its
//! index wherever a name is shown (`x[j]`, `c[r]`, `soc[k]`: [`MiqpProblem::var_name`],
//! [`MiqpProblem::row_name`], [`MiqpProblem::cone_name`], error messages, MPS files). A problem rebuilt
//! at every MPC step is cheaper to build without them.
//!
//! The builder, with the validation, is in [`builder`].

use std::borrow::Cow;

mod builder;

pub use builder::ProblemBuilder;

/// `name`, or `{kind}[{index}]` when it is empty.
pub(super) fn shown<'a>(name: &'a str, kind: &str, index: usize) -> Cow<'a, str> {
    if name.is_empty() {
        Cow::Owned(format!("{kind}[{index}]"))
    } else {
        Cow::Borrowed(name)
    }
}

/// The head (right-hand side) of a second-order-cone block.
#[derive(Clone, Debug, PartialEq)]
pub enum ConeHead {
    /// `coef * x[var]`, with `coef > 0`; the block implies `x[var] >= 0`.
    Var {
        /// The head variable.
        var: usize,
        /// Its positive scale.
        coef: f64,
    },
    /// A constant radius `>= 0`.
    Constant(f64),
}

/// A second-order-cone block `|| (c_i x_{i}) || <= head`.
#[derive(Clone, Debug, PartialEq)]
pub struct SocBlock {
    /// The head of the cone.
    pub head: ConeHead,
    /// The tail entries `(variable, scale)`; at least one.
    pub tail: Vec<(usize, f64)>,
    /// The block's name (used in MPS files); empty for none ([`MiqpProblem::cone_name`]).
    pub name: String,
}

/// A linear row `lower <= sum coef * x[var] <= upper` (an equality when `lower == upper`).
#[derive(Clone, Debug, PartialEq)]
pub struct LinearRow {
    /// Sparse coefficients `(variable, coefficient)`, one entry per variable.
    pub coeffs: Vec<(usize, f64)>,
    /// Lower side, possibly `-inf`.
    pub lower: f64,
    /// Upper side, possibly `+inf`.
    pub upper: f64,
    /// The row's name (used in MPS files); empty for none ([`MiqpProblem::row_name`]).
    pub name: String,
}

impl LinearRow {
    /// `a'x` for this row.
    pub fn activity(&self, x: &[f64]) -> f64 {
        self.coeffs.iter().map(|&(j, a)| a * x[j]).sum()
    }

    /// Whether the row is an equality.
    pub fn is_equality(&self) -> bool {
        self.lower == self.upper
    }
}

/// A row named `r` for unit tests: `lower <= sum coef * x[var] <= upper`.
#[cfg(test)]
pub(crate) fn test_row(coeffs: &[(usize, f64)], lower: f64, upper: f64) -> LinearRow {
    LinearRow {
        coeffs: coeffs.to_vec(),
        lower,
        upper,
        name: "r".into(),
    }
}

/// A validated mixed-integer quadratic / second-order-cone program (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct MiqpProblem {
    pub(crate) p_upper: Vec<(usize, usize, f64)>,
    pub(crate) q: Vec<f64>,
    pub(crate) constant: f64,
    pub(crate) rows: Vec<LinearRow>,
    pub(crate) cones: Vec<SocBlock>,
    pub(crate) lower: Vec<f64>,
    pub(crate) upper: Vec<f64>,
    pub(crate) is_binary: Vec<bool>,
    /// Per variable, whether the rows and cones imply its `[lower, upper]` bound
    /// ([`ProblemBuilder::implied_bounds`]).
    pub(crate) implied: Vec<(bool, bool)>,
    pub(crate) var_names: Vec<String>,
}

impl MiqpProblem {
    /// A copy without the rows and the variable names: what a relaxation built from rows of its own
    /// (the search's tightened ones) reads, for a helper thread ([`super::speculate`]).
    pub(crate) fn copy_without_rows(&self) -> Self {
        MiqpProblem {
            p_upper: self.p_upper.clone(),
            q: self.q.clone(),
            constant: self.constant,
            rows: Vec::new(),
            cones: self.cones.clone(),
            lower: self.lower.clone(),
            upper: self.upper.clone(),
            is_binary: self.is_binary.clone(),
            implied: self.implied.clone(),
            var_names: Vec::new(),
        }
    }

    /// Number of variables.
    pub fn num_vars(&self) -> usize {
        self.q.len()
    }
    /// Indices of the binary variables, ascending.
    pub fn binaries(&self) -> Vec<usize> {
        (0..self.num_vars()).filter(|&j| self.is_binary[j]).collect()
    }
    /// Whether variable `j` is binary.
    pub fn is_binary(&self, j: usize) -> bool {
        self.is_binary[j]
    }
    /// The upper triangle of `P` as `(row, col, value)` with `row <= col`, sorted by column then row.
    pub fn quadratic(&self) -> &[(usize, usize, f64)] {
        &self.p_upper
    }
    /// The linear objective `q`.
    pub fn linear(&self) -> &[f64] {
        &self.q
    }
    /// The objective constant.
    pub fn constant(&self) -> f64 {
        self.constant
    }
    /// The linear rows.
    pub fn rows(&self) -> &[LinearRow] {
        &self.rows
    }
    /// The second-order-cone blocks.
    pub fn cones(&self) -> &[SocBlock] {
        &self.cones
    }
    /// Variable lower bounds (possibly `-inf`).
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }
    /// Variable upper bounds (possibly `+inf`).
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }
    /// Whether the rows and cones imply variable `j`'s `(lower, upper)` bound, as declared by
    /// [`ProblemBuilder::implied_bounds`] (then the relaxation has no row for that side).
    pub fn bound_implied(&self, j: usize) -> (bool, bool) {
        self.implied[j]
    }
    /// Variable names as given, empty for a variable without one ([`MiqpProblem::var_name`]).
    pub fn var_names(&self) -> &[String] {
        &self.var_names
    }
    /// The name of variable `j`: its own, or `x[j]`.
    ///
    /// ```
    /// use pamkit::miqp::ProblemBuilder;
    ///
    /// let mut pb = ProblemBuilder::new(0);
    /// pb.add_var("speed", 0.0, 1.0);
    /// pb.add_var("", 0.0, 1.0);
    /// pb.le(&[(0, 1.0), (1, 1.0)], 1.0);
    /// let p = pb.build()?;
    /// assert_eq!(p.var_name(0), "speed");
    /// assert_eq!(p.var_name(1), "x[1]");
    /// assert_eq!(p.row_name(0), "c[0]");
    /// # Ok::<(), pamkit::miqp::MiqpError>(())
    /// ```
    pub fn var_name(&self, j: usize) -> Cow<'_, str> {
        shown(&self.var_names[j], "x", j)
    }
    /// The name of row `r`: its own, or `c[r]`.
    pub fn row_name(&self, r: usize) -> Cow<'_, str> {
        shown(&self.rows[r].name, "c", r)
    }
    /// The name of cone block `k`: its own, or `soc[k]`.
    pub fn cone_name(&self, k: usize) -> Cow<'_, str> {
        shown(&self.cones[k].name, "soc", k)
    }

    /// The objective `1/2 x'Px + q'x + constant` at `x` (which must have `num_vars` entries).
    pub fn objective(&self, x: &[f64]) -> f64 {
        let mut f = self.constant;
        for (j, &qj) in self.q.iter().enumerate() {
            f += qj * x[j];
        }
        for &(i, j, v) in &self.p_upper {
            if i == j {
                f += 0.5 * v * x[i] * x[i];
            } else {
                f += v * x[i] * x[j];
            }
        }
        f
    }

    /// The largest constraint violation of `x` over rows, bounds and cones, each scaled by
    /// `1 + |right-hand side|`; integrality is not included (see [`MiqpProblem::max_integrality_violation`]).
    pub fn max_violation(&self, x: &[f64]) -> f64 {
        let mut worst: f64 = 0.0;
        let scaled = |v: f64, rhs: f64| v / (1.0 + rhs.abs());
        for row in &self.rows {
            let a = row.activity(x);
            if row.lower.is_finite() {
                worst = worst.max(scaled(row.lower - a, row.lower));
            }
            if row.upper.is_finite() {
                worst = worst.max(scaled(a - row.upper, row.upper));
            }
        }
        for ((&xj, &l), &u) in x.iter().zip(&self.lower).zip(&self.upper) {
            if l.is_finite() {
                worst = worst.max(scaled(l - xj, l));
            }
            if u.is_finite() {
                worst = worst.max(scaled(xj - u, u));
            }
        }
        for cone in &self.cones {
            let norm = cone.tail.iter().map(|&(j, c)| (c * x[j]).powi(2)).sum::<f64>().sqrt();
            let head = match cone.head {
                ConeHead::Var { var, coef } => coef * x[var],
                ConeHead::Constant(r) => r,
            };
            worst = worst.max(scaled(norm - head, head));
        }
        worst.max(0.0)
    }

    /// The largest distance of a binary variable from `{0, 1}`.
    pub fn max_integrality_violation(&self, x: &[f64]) -> f64 {
        (0..self.num_vars())
            .filter(|&j| self.is_binary[j])
            .map(|j| (x[j] - x[j].round()).abs().max(-x[j]).max(x[j] - 1.0))
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builds_and_evaluates() {
        let mut b = ProblemBuilder::new(2);
        b.quadratic(0, 0, 2.0)
            .quadratic(1, 0, 1.0)
            .quadratic(1, 1, 1.0)
            .linear(1, -1.0)
            .constant(3.0);
        b.le(&[(0, 1.0), (1, 1.0), (0, 1.0)], 4.0);
        b.binary(1);
        let p = b.build().unwrap();
        assert_eq!(p.quadratic(), &[(0, 0, 2.0), (0, 1, 1.0), (1, 1, 1.0)]);
        assert_eq!(p.rows()[0].coeffs, vec![(0, 2.0), (1, 1.0)]);
        assert_eq!(p.lower()[1], 0.0);
        assert_eq!(p.upper()[1], 1.0);
        // x0^2 + x0 x1 + x1^2 / 2 - x1 + 3 at (1, 1) = 1 + 1 + 0.5 - 1 + 3
        assert_eq!(p.objective(&[1.0, 1.0]), 4.5);
        assert!(p.max_violation(&[1.0, 1.0]) == 0.0);
        assert!(p.max_violation(&[2.0, 1.0]) > 0.0);
        assert_eq!(p.max_integrality_violation(&[0.0, 0.25]), 0.25);
    }
}

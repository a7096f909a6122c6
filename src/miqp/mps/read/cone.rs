//! The second-order cone a quadratic row of an MPS file stands for, when it has cone shape (see the
//! [`mps`](crate::miqp::mps) module's docs); any other quadratic row is an error naming it.

use std::collections::HashMap;

use super::{Col, Row, RowKind};
use crate::miqp::error::Result;
use crate::miqp::mps::mps_err;
use crate::miqp::problem::ConeHead;

/// Recognises a cone-shaped quadratic row (see the [`mps`](crate::miqp::mps) module's docs).
pub(super) fn cone_of_row(row: &Row, cols: &[Col], names: &[String]) -> Result<(ConeHead, Vec<(usize, f64)>)> {
    let bad = |why: String| {
        mps_err(
            row.line,
            format!("quadratic row `{}` is not a supported cone: {why}", row.name),
        )
    };
    if row.coeffs.iter().any(|&(_, v)| v != 0.0) {
        return Err(bad("it has linear terms".into()));
    }
    let (s, rhs) = match row.kind {
        RowKind::L => (1.0, row.rhs),
        RowKind::G => (-1.0, -row.rhs),
        _ => return Err(bad("only <= or >= quadratic rows are supported".into())),
    };
    if row.range.is_some() {
        return Err(bad("it has a range".into()));
    }
    let mut diag: Vec<(usize, f64)> = Vec::new();
    let mut off: HashMap<(usize, usize), f64> = HashMap::new();
    for &(i, j, v) in &row.quad {
        if i == j {
            match diag.iter_mut().find(|(k, _)| *k == i) {
                Some(d) => d.1 += s * v,
                None => diag.push((i, s * v)),
            }
        } else {
            *off.entry((i.min(j), i.max(j))).or_insert(0.0) += v;
        }
    }
    if let Some(((i, j), _)) = off.iter().find(|(_, &v)| v != 0.0) {
        return Err(bad(format!("off-diagonal term {} * {}", names[*i], names[*j])));
    }
    diag.retain(|&(_, v)| v != 0.0);
    let neg: Vec<(usize, f64)> = diag.iter().copied().filter(|&(_, v)| v < 0.0).collect();
    let tail: Vec<(usize, f64)> = diag
        .iter()
        .filter(|&&(_, v)| v > 0.0)
        .map(|&(j, v)| (j, v.sqrt()))
        .collect();
    if tail.is_empty() {
        return Err(bad("no positive square terms".into()));
    }
    match neg.as_slice() {
        [] => {
            if rhs < 0.0 {
                return Err(bad(format!("negative right-hand side {rhs}")));
            }
            Ok((ConeHead::Constant(rhs.sqrt()), tail))
        }
        [(t, c)] => {
            if rhs != 0.0 {
                return Err(bad(format!(
                    "a negative square term needs right-hand side 0, not {rhs}"
                )));
            }
            if cols[*t].lower < 0.0 {
                return Err(bad(format!(
                    "head variable `{}` must have a lower bound >= 0",
                    names[*t]
                )));
            }
            Ok((
                ConeHead::Var {
                    var: *t,
                    coef: (-c).sqrt(),
                },
                tail,
            ))
        }
        _ => Err(bad("more than one negative square term (not convex)".into())),
    }
}

//! The root of a search: the binaries' domains from their bounds, bound propagation through the rows
//! (which may fix binaries, or prove the problem infeasible before any convex solve), big-M tightening
//! of the rows from the propagated bounds ([`tighten`](crate::miqp::tighten)), and the binaries fixed
//! at the root, which the relaxation leaves out.

use std::borrow::Cow;

use crate::miqp::problem::{LinearRow, MiqpProblem};
use crate::miqp::settings::Settings;
use crate::miqp::tighten::{propagate_bounds, tighten_rows};

/// The prepared root of a search ([`prepare`]).
pub(super) struct Root<'p> {
    /// Per binary slot `k` (the `k`-th of [`MiqpProblem::binaries`]), the lower end of its root domain.
    pub(super) lo: Vec<f64>,
    /// Per binary slot, the upper end of its root domain.
    pub(super) hi: Vec<f64>,
    /// Per variable, the lower bound: the problem's, the binaries' set to their root domains, then
    /// propagated through the rows (with `propagate`).
    pub(super) lower: Vec<f64>,
    /// Per variable, the upper bound, as `lower`.
    pub(super) upper: Vec<f64>,
    /// Per variable, whether it is binary.
    pub(super) is_bin: Vec<bool>,
    /// Whether bounds are propagated, at the root and at every node: [`Settings::propagate_bounds`],
    /// when there are binaries.
    pub(super) propagate: bool,
    /// The rows the search works with: the problem's own, or their big-M tightening.
    pub(super) rows: Cow<'p, [LinearRow]>,
    /// Per variable, the value of a binary fixed at the root (eliminated from the relaxation).
    pub(super) fixed: Vec<Option<f64>>,
}

/// The root of a search of `prob` with settings `s`, `bins` being its binaries
/// ([`MiqpProblem::binaries`]); `None` when the root alone shows that the problem is infeasible (a
/// binary with an empty domain, or rows that contradict the bounds).
pub(super) fn prepare<'p>(prob: &'p MiqpProblem, s: &Settings, bins: &[usize]) -> Option<Root<'p>> {
    let itol = s.integrality_tol;
    let nb = bins.len();
    // Root binary domains.
    let mut root_lo = vec![0.0; nb];
    let mut root_hi = vec![1.0; nb];
    for (k, &j) in bins.iter().enumerate() {
        root_lo[k] = (prob.lower()[j] - itol).ceil().max(0.0);
        root_hi[k] = (prob.upper()[j] + itol).floor().min(1.0);
        if root_lo[k] > root_hi[k] {
            return None; // empty binary domain: infeasible
        }
    }
    let mut lower = prob.lower().to_vec();
    let mut upper = prob.upper().to_vec();
    for (k, &j) in bins.iter().enumerate() {
        lower[j] = root_lo[k];
        upper[j] = root_hi[k];
    }
    let is_bin: Vec<bool> = (0..prob.num_vars()).map(|j| prob.is_binary(j)).collect();
    // without binaries there is nothing to fix or tighten: the one convex solve decides
    let propagate = s.propagate_bounds && nb > 0;
    if propagate {
        match propagate_bounds(prob.rows(), &lower, &upper, &is_bin, 20) {
            None => {
                return None; // the rows contradict the bounds: infeasible
            }
            Some((l, u)) => {
                for (k, &j) in bins.iter().enumerate() {
                    root_lo[k] = l[j].max(root_lo[k]);
                    root_hi[k] = u[j].min(root_hi[k]);
                }
                lower = l;
                upper = u;
            }
        }
    }
    // the problem's own rows unless big-M tightening has binaries to work on (no copy)
    let rows: Cow<[LinearRow]> = if s.tighten_big_m && nb > 0 {
        Cow::Owned(tighten_rows(prob.rows(), &lower, &upper, &is_bin).0)
    } else {
        Cow::Borrowed(prob.rows())
    };
    // binaries fixed at the root are eliminated from the relaxation
    let mut fixed = vec![None; prob.num_vars()];
    for (k, &j) in bins.iter().enumerate() {
        if root_lo[k] == root_hi[k] {
            fixed[j] = Some(root_lo[k]);
        }
    }
    Some(Root {
        lo: root_lo,
        hi: root_hi,
        lower,
        upper,
        is_bin,
        propagate,
        rows,
        fixed,
    })
}

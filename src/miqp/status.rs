//! Solve outcomes: the [`Status`] enum and the [`MiqpResult`] record.

use std::fmt;

/// Which limit stopped a search.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// [`crate::miqp::Settings::node_limit`] was reached.
    Nodes,
    /// [`crate::miqp::Settings::time_limit`] was reached.
    Time,
}

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// The incumbent is optimal within the gap tolerances.
    Optimal,
    /// No binary assignment admits a feasible point (proven: every node was pruned as infeasible or
    /// by bound, none was lost to a numerical failure).
    Infeasible,
    /// The continuous relaxation is unbounded below: if the problem has a feasible point, it has no
    /// finite optimum.
    Unbounded,
    /// A limit stopped the search; the result carries the incumbent and a valid bound.
    LimitWithIncumbent {
        /// The limit reached.
        limit: Limit,
    },
    /// A limit stopped the search before any feasible point was found.
    LimitNoIncumbent {
        /// The limit reached.
        limit: Limit,
    },
    /// Some node's relaxation could not be solved even by a fresh solver, so neither optimality nor
    /// infeasibility is proven; an incumbent, if found, is still returned.
    NumericalFailure,
}

impl Status {
    /// The short name used by the command line's JSON output.
    pub fn name(&self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::Infeasible => "infeasible",
            Status::Unbounded => "unbounded",
            Status::LimitWithIncumbent { limit: Limit::Nodes } | Status::LimitNoIncumbent { limit: Limit::Nodes } => {
                "node_limit"
            }
            Status::LimitWithIncumbent { limit: Limit::Time } | Status::LimitNoIncumbent { limit: Limit::Time } => {
                "time_limit"
            }
            Status::NumericalFailure => "numerical_failure",
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::LimitWithIncumbent { .. } => write!(f, "{} (with incumbent)", self.name()),
            Status::LimitNoIncumbent { .. } => write!(f, "{} (no incumbent)", self.name()),
            _ => f.write_str(self.name()),
        }
    }
}

/// What happened to a caller-supplied warm start.
#[derive(Clone, Debug, PartialEq)]
pub enum WarmStartOutcome {
    /// No warm start was given.
    None,
    /// It was feasible and became the first incumbent, with this objective.
    Accepted(f64),
    /// It was not used, for this reason.
    Rejected(String),
}

/// The result of a solve.
#[derive(Clone, Debug, PartialEq)]
pub struct MiqpResult {
    /// How the solve ended.
    pub status: Status,
    /// The best feasible point found (binaries exactly 0 or 1), if any.
    pub x: Option<Vec<f64>>,
    /// Its objective (constant included), if any.
    pub objective: Option<f64>,
    /// A lower bound on the optimum (`+inf` when proven infeasible, `-inf` when nothing is known).
    pub bound: f64,
    /// `(objective - bound) / max(|objective|, 1e-10)`, or `inf` without an incumbent.
    pub gap: f64,
    /// Nodes processed (their relaxation solved, or pruned by propagation).
    pub nodes: u64,
    /// Convex solves, heuristics and retries included.
    pub relaxations: u64,
    /// Interior-point iterations of those convex solves.
    pub iterations: u64,
    /// Nodes (counted in `nodes`) pruned as infeasible by bound propagation, without a convex solve.
    pub propagated: u64,
    /// Nodes (counted in `nodes`) whose bounds fixed every binary, or came to one assignment once
    /// dual fixing lowered the free ones, to an assignment whose convex problem was solved already in
    /// this search (a warm start's, a polished candidate's), given its outcome without a convex solve.
    pub reused: u64,
    /// Node solves stopped early, their node closed by a certified bound
    /// ([`Settings::early_termination`](super::Settings::early_termination)).
    pub early_stops: u64,
    /// Node relaxations solved ahead by the second thread and taken by the search
    /// ([`Settings::threads`](super::Settings::threads) 2; counted in `relaxations` and `iterations`
    /// as if the search had solved them).
    pub ahead_taken: u64,
    /// Node relaxations solved (or started) ahead and not taken: the second thread's wasted work, not
    /// counted in `relaxations`.
    pub ahead_wasted: u64,
    /// Wall-clock time of the solve in seconds.
    pub time_s: f64,
    /// What happened to the warm start.
    pub warm_start: WarmStartOutcome,
}

impl MiqpResult {
    /// The relative gap of an objective and a bound as reported in [`MiqpResult::gap`].
    pub fn relative_gap(objective: f64, bound: f64) -> f64 {
        if objective == bound {
            return 0.0;
        }
        ((objective - bound) / objective.abs().max(1e-10)).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_gaps() {
        assert_eq!(Status::Optimal.name(), "optimal");
        assert_eq!(Status::LimitWithIncumbent { limit: Limit::Time }.name(), "time_limit");
        assert_eq!(
            Status::LimitNoIncumbent { limit: Limit::Nodes }.to_string(),
            "node_limit (no incumbent)"
        );
        assert_eq!(MiqpResult::relative_gap(2.0, 1.0), 0.5);
        assert_eq!(MiqpResult::relative_gap(1.0, 1.0), 0.0);
        assert_eq!(MiqpResult::relative_gap(1.0, f64::NEG_INFINITY), f64::INFINITY);
    }
}

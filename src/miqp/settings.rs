//! Solver settings with documented defaults, built and validated by [`SettingsBuilder`].

use std::time::Duration;

use super::error::{MiqpError, Result};

/// How the next open node is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeSelection {
    /// Depth-first until the first incumbent is found, then best bound (the default).
    DepthFirstThenBestBound,
    /// Always the open node with the smallest bound.
    BestBound,
    /// Always the most recently created node.
    DepthFirst,
}

/// Which fractional binary a node branches on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Branching {
    /// The binary whose relaxed value is closest to 1/2.
    MostFractional,
    /// The fractional binary with the smallest index.
    FirstFractional,
    /// The product of the estimated bound gains down and up, from pseudocosts learnt during the
    /// search (averages stand in for binaries not branched on yet). The default.
    PseudoCost,
}

/// Branch-and-bound settings. Make them with [`Settings::default`] or [`SettingsBuilder`].
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Relative gap `(incumbent - bound) / max(|incumbent|, 1e-10)` at which the search stops. Default 1e-6.
    pub rel_gap: f64,
    /// Absolute gap `incumbent - bound` at which the search stops. Default 1e-6: the relaxations'
    /// bounds are good to about `relaxation_tol` times clarabel's objective (the relaxation is measured
    /// from its costs' minimiser, so that objective is about the MIQP's own), and a gap below their
    /// accuracy makes the search branch on solver noise (before the centring, 1,500 nodes instead of 1
    /// on near-goal MPC steps, BENCHMARKS.md, issue 6).
    pub abs_gap: f64,
    /// Maximum number of nodes whose relaxation is solved. Default `u64::MAX` (no limit).
    pub node_limit: u64,
    /// Wall-clock limit for the whole solve. Default `None` (no limit).
    pub time_limit: Option<Duration>,
    /// Distance from 0 or 1 within which a relaxed binary counts as integral. Default 1e-6.
    pub integrality_tol: f64,
    /// Scaled constraint violation accepted for an incumbent (see `MiqpProblem::max_violation`). Default 1e-6.
    pub feasibility_tol: f64,
    /// Clarabel's `tol_gap_abs`, `tol_gap_rel` and `tol_feas` for every relaxation. Default 1e-9.
    pub relaxation_tol: f64,
    /// Clarabel's iterative refinement of each KKT solve in the first attempt at a relaxation. Default
    /// false: on the planner's problems refinement is about half of clarabel's time and changes no verdict
    /// (BENCHMARKS.md, issue 6); a relaxation that does not end `Solved` or infeasible is retried with a
    /// fresh solver that always refines.
    pub iterative_refinement: bool,
    /// Clarabel's Ruiz equilibration of each relaxation's data in the first attempt. Default true
    /// (clarabel's default). The planner turns it off: its problems are centred and scaled by
    /// construction, and without it their relaxations take about 6% fewer interior-point iterations
    /// besides the setup saved (BENCHMARKS.md, issue 6). A relaxation whose first attempt does not end
    /// `Solved` or infeasible is retried equilibrated.
    pub equilibrate: bool,
    /// Stop a node's interior-point solve as soon as an iterate certifies that the node's bound reaches
    /// the incumbent less the gaps (a Lagrangian bound from the iterate, module `dual_bound`); the node
    /// is closed by that bound. Default true.
    pub early_termination: bool,
    /// Run the rounding heuristic at the root and then every this many nodes (0 disables it). Default 10.
    pub rounding_frequency: u64,
    /// Tighten big-M coefficients of binaries in inequality rows from the variable bounds. Default true.
    pub tighten_big_m: bool,
    /// Propagate bounds through the rows at the root (fixing binaries and shrinking big-M). Default true.
    /// A problem without binaries is not propagated: it is one convex solve, and all propagation could
    /// tell it (the rows contradict the bounds) that solve proves too. On the planner's MPC steps
    /// (most have no binary left once the far obstacles are dropped) it was about a tenth of such a
    /// step's time (BENCHMARKS.md, issue 6).
    pub propagate_bounds: bool,
    /// Node selection rule. Default [`NodeSelection::DepthFirstThenBestBound`].
    pub node_selection: NodeSelection,
    /// Branching rule. Default [`Branching::PseudoCost`].
    pub branching: Branching,
    /// 0 silent (default), 1 a summary line, 2 one line per node, 3 also clarabel's own output.
    pub verbosity: u8,
    /// Candidates strong-branched at one node by [`Branching::PseudoCost`] (each costs two relaxations;
    /// 0 disables strong branching, averages then stand in for untried candidates). Default 8.
    pub strong_branching: usize,
    /// Branch on a cover row (`sum x_k >= 1` or `= 1` over binaries) with one child per free binary of
    /// the row (child `i` sets the `i`-th, in descending relaxed value, to 1 and the ones before it to
    /// 0) instead of on a single binary of it. Default false: with the planner's settings it needed
    /// more nodes than binary branching on the `gen-mpc` instances and on the simple scene, fewer only
    /// on the cluttered scene.
    pub cover_branching: bool,
    /// A known upper bound on the optimum (for example the objective of a solution found elsewhere):
    /// nodes whose bound is not below it (less the gaps) are pruned. When no point below it exists the
    /// search ends with [`Status::Infeasible`](super::Status::Infeasible), which then means "nothing
    /// better than the cutoff". Default `None`.
    pub cutoff: Option<f64>,
    /// Threads of the search: 1, or 2 to have a second thread solve the relaxation of the open set's
    /// next node while the search solves the current one (module `speculate`). The nodes, their
    /// order and the result are the same with either (only the wall-clock time differs, and with it
    /// what a time limit cuts off). Default 1.
    pub threads: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            rel_gap: 1e-6,
            abs_gap: 1e-6,
            node_limit: u64::MAX,
            time_limit: None,
            integrality_tol: 1e-6,
            feasibility_tol: 1e-6,
            relaxation_tol: 1e-9,
            iterative_refinement: false,
            equilibrate: true,
            early_termination: true,
            rounding_frequency: 10,
            tighten_big_m: true,
            propagate_bounds: true,
            node_selection: NodeSelection::DepthFirstThenBestBound,
            branching: Branching::PseudoCost,
            verbosity: 0,
            strong_branching: 8,
            cover_branching: false,
            cutoff: None,
            threads: 1,
        }
    }
}

impl Settings {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &'static str, value: f64, reason: &str| MiqpError::InvalidSetting {
            name,
            value: value.to_string(),
            reason: reason.into(),
        };
        if !(self.rel_gap.is_finite() && self.rel_gap >= 0.0) {
            return Err(bad("rel_gap", self.rel_gap, "must be finite and >= 0"));
        }
        if !(self.abs_gap.is_finite() && self.abs_gap >= 0.0) {
            return Err(bad("abs_gap", self.abs_gap, "must be finite and >= 0"));
        }
        if !(self.integrality_tol > 0.0 && self.integrality_tol < 0.5) {
            return Err(bad("integrality_tol", self.integrality_tol, "must be in (0, 0.5)"));
        }
        if !(self.feasibility_tol > 0.0 && self.feasibility_tol < 1.0) {
            return Err(bad("feasibility_tol", self.feasibility_tol, "must be in (0, 1)"));
        }
        if !(self.relaxation_tol > 0.0 && self.relaxation_tol <= 1e-4) {
            return Err(bad("relaxation_tol", self.relaxation_tol, "must be in (0, 1e-4]"));
        }
        if let Some(c) = self.cutoff {
            if c.is_nan() {
                return Err(bad("cutoff", c, "must not be NaN"));
            }
        }
        if self.node_limit == 0 {
            return Err(MiqpError::InvalidSetting {
                name: "node_limit",
                value: "0".into(),
                reason: "must be >= 1".into(),
            });
        }
        if !(1..=2).contains(&self.threads) {
            return Err(MiqpError::InvalidSetting {
                name: "threads",
                value: self.threads.to_string(),
                reason: "must be 1 or 2 (the search and at most one thread solving ahead)".into(),
            });
        }
        if self.verbosity > 3 {
            return Err(MiqpError::InvalidSetting {
                name: "verbosity",
                value: self.verbosity.to_string(),
                reason: "must be 0..=3".into(),
            });
        }
        Ok(())
    }
}

/// Builds validated [`Settings`]; every method documents nothing beyond the field it sets.
#[derive(Clone, Debug, Default)]
pub struct SettingsBuilder {
    s: Settings,
}

impl SettingsBuilder {
    /// Starts from the defaults.
    pub fn new() -> Self {
        Self::default()
    }
    /// Sets [`Settings::rel_gap`].
    pub fn rel_gap(mut self, v: f64) -> Self {
        self.s.rel_gap = v;
        self
    }
    /// Sets [`Settings::abs_gap`].
    pub fn abs_gap(mut self, v: f64) -> Self {
        self.s.abs_gap = v;
        self
    }
    /// Sets [`Settings::node_limit`].
    pub fn node_limit(mut self, v: u64) -> Self {
        self.s.node_limit = v;
        self
    }
    /// Sets [`Settings::time_limit`].
    pub fn time_limit(mut self, v: Duration) -> Self {
        self.s.time_limit = Some(v);
        self
    }
    /// Sets [`Settings::integrality_tol`].
    pub fn integrality_tol(mut self, v: f64) -> Self {
        self.s.integrality_tol = v;
        self
    }
    /// Sets [`Settings::feasibility_tol`].
    pub fn feasibility_tol(mut self, v: f64) -> Self {
        self.s.feasibility_tol = v;
        self
    }
    /// Sets [`Settings::relaxation_tol`].
    pub fn relaxation_tol(mut self, v: f64) -> Self {
        self.s.relaxation_tol = v;
        self
    }
    /// Sets [`Settings::iterative_refinement`].
    pub fn iterative_refinement(mut self, v: bool) -> Self {
        self.s.iterative_refinement = v;
        self
    }
    /// Sets [`Settings::equilibrate`].
    pub fn equilibrate(mut self, v: bool) -> Self {
        self.s.equilibrate = v;
        self
    }
    /// Sets [`Settings::early_termination`].
    pub fn early_termination(mut self, v: bool) -> Self {
        self.s.early_termination = v;
        self
    }
    /// Sets [`Settings::rounding_frequency`].
    pub fn rounding_frequency(mut self, v: u64) -> Self {
        self.s.rounding_frequency = v;
        self
    }
    /// Sets [`Settings::tighten_big_m`].
    pub fn tighten_big_m(mut self, v: bool) -> Self {
        self.s.tighten_big_m = v;
        self
    }
    /// Sets [`Settings::propagate_bounds`].
    pub fn propagate_bounds(mut self, v: bool) -> Self {
        self.s.propagate_bounds = v;
        self
    }
    /// Sets [`Settings::node_selection`].
    pub fn node_selection(mut self, v: NodeSelection) -> Self {
        self.s.node_selection = v;
        self
    }
    /// Sets [`Settings::branching`].
    pub fn branching(mut self, v: Branching) -> Self {
        self.s.branching = v;
        self
    }
    /// Sets [`Settings::verbosity`].
    pub fn verbosity(mut self, v: u8) -> Self {
        self.s.verbosity = v;
        self
    }
    /// Sets [`Settings::strong_branching`].
    pub fn strong_branching(mut self, v: usize) -> Self {
        self.s.strong_branching = v;
        self
    }
    /// Sets [`Settings::cover_branching`].
    pub fn cover_branching(mut self, v: bool) -> Self {
        self.s.cover_branching = v;
        self
    }
    /// Sets [`Settings::threads`].
    pub fn threads(mut self, v: usize) -> Self {
        self.s.threads = v;
        self
    }

    /// Sets [`Settings::cutoff`].
    pub fn cutoff(mut self, v: f64) -> Self {
        self.s.cutoff = Some(v);
        self
    }

    /// Validates and returns the settings.
    pub fn build(self) -> Result<Settings> {
        self.s.validate()?;
        Ok(self.s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_as_documented() {
        let s = SettingsBuilder::new().build().unwrap();
        assert_eq!(s.rel_gap, 1e-6);
        assert!(s.early_termination);
        assert_eq!(s.abs_gap, 1e-6);
        assert_eq!(s.node_limit, u64::MAX);
        assert_eq!(s.time_limit, None);
        assert_eq!(s.node_selection, NodeSelection::DepthFirstThenBestBound);
        assert_eq!(s.branching, Branching::PseudoCost);
        assert_eq!(s.strong_branching, 8);
        assert_eq!(s.threads, 1);
        assert_eq!(s.cutoff, None);
        assert!(!s.iterative_refinement);
        assert!(s.equilibrate);
    }

    #[test]
    fn rejects_out_of_range() {
        assert!(SettingsBuilder::new().rel_gap(-1.0).build().is_err());
        assert!(SettingsBuilder::new().abs_gap(f64::NAN).build().is_err());
        assert!(SettingsBuilder::new().integrality_tol(0.5).build().is_err());
        assert!(SettingsBuilder::new().node_limit(0).build().is_err());
        assert!(SettingsBuilder::new().verbosity(9).build().is_err());
        assert!(SettingsBuilder::new().cutoff(f64::NAN).build().is_err());
        for bad in [0, 3] {
            let err = SettingsBuilder::new().threads(bad).build().unwrap_err();
            assert!(err.to_string().contains("threads"), "{err}");
        }
        let e = SettingsBuilder::new().relaxation_tol(1.0).build().unwrap_err();
        assert!(e.to_string().contains("relaxation_tol"));
    }
}

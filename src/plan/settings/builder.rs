//! [`PlannerSettingsBuilder`]: validated [`PlannerSettings`] built one field at a time, as Clarabel.rs's
//! settings builder; each method sets the field of the same name and [`PlannerSettingsBuilder::build`]
//! checks every range ([`PlannerSettings::validate`]).

use std::time::Duration;

use super::{LegStrategy, PlannerSettings};
use crate::plan::opt_traj::{ForceLimit, Weights};

/// Builds validated [`PlannerSettings`]; each method sets the field of the same name.
#[derive(Debug, Clone, Default)]
pub struct PlannerSettingsBuilder {
    s: PlannerSettings,
}

impl PlannerSettingsBuilder {
    /// Starts from the defaults.
    pub fn new() -> Self {
        Self::default()
    }
    /// Sets [`PlannerSettings::horizon`].
    pub fn horizon(mut self, v: usize) -> Self {
        self.s.horizon = v;
        self
    }
    /// Sets [`PlannerSettings::dt`].
    pub fn dt(mut self, v: f64) -> Self {
        self.s.dt = v;
        self
    }
    /// Sets [`PlannerSettings::substep`].
    pub fn substep(mut self, v: f64) -> Self {
        self.s.substep = v;
        self
    }
    /// Sets [`PlannerSettings::weights`].
    pub fn weights(mut self, v: Weights) -> Self {
        self.s.weights = v;
        self
    }
    /// Sets [`PlannerSettings::strategy`].
    pub fn strategy(mut self, v: LegStrategy) -> Self {
        self.s.strategy = v;
        self
    }
    /// Sets [`PlannerSettings::time_limit`].
    pub fn time_limit(mut self, v: Duration) -> Self {
        self.s.time_limit = v;
        self
    }
    /// Sets [`PlannerSettings::joint_time_limit`].
    pub fn joint_time_limit(mut self, v: Duration) -> Self {
        self.s.joint_time_limit = v;
        self
    }
    /// Sets [`PlannerSettings::margin`].
    pub fn margin(mut self, v: f64) -> Self {
        self.s.margin = v;
        self
    }
    /// Sets [`PlannerSettings::fallback_margin`].
    pub fn fallback_margin(mut self, v: f64) -> Self {
        self.s.fallback_margin = v;
        self
    }
    /// Sets [`PlannerSettings::omega_max`].
    pub fn omega_max(mut self, v: f64) -> Self {
        self.s.omega_max = v;
        self
    }
    /// Sets [`PlannerSettings::force_limit`].
    pub fn force_limit(mut self, v: ForceLimit) -> Self {
        self.s.force_limit = v;
        self
    }
    /// Sets [`PlannerSettings::warm_start`].
    pub fn warm_start(mut self, v: bool) -> Self {
        self.s.warm_start = v;
        self
    }
    /// Sets [`PlannerSettings::strong_branching`].
    pub fn strong_branching(mut self, v: usize) -> Self {
        self.s.strong_branching = v;
        self
    }
    /// Sets [`PlannerSettings::seed_binaries`].
    pub fn seed_binaries(mut self, v: bool) -> Self {
        self.s.seed_binaries = v;
        self
    }
    /// Sets [`PlannerSettings::robot_check_steps`].
    pub fn robot_check_steps(mut self, v: usize) -> Self {
        self.s.robot_check_steps = v;
        self
    }
    /// Sets [`PlannerSettings::robot_margin`].
    pub fn robot_margin(mut self, v: f64) -> Self {
        self.s.robot_margin = v;
        self
    }
    /// Sets [`PlannerSettings::check_change_drift`].
    pub fn check_change_drift(mut self, v: bool) -> Self {
        self.s.check_change_drift = v;
        self
    }
    /// Sets [`PlannerSettings::regrasp_time`].
    pub fn regrasp_time(mut self, v: f64) -> Self {
        self.s.regrasp_time = v;
        self
    }
    /// Sets [`PlannerSettings::hold_on_grasp`].
    pub fn hold_on_grasp(mut self, v: bool) -> Self {
        self.s.hold_on_grasp = v;
        self
    }
    /// Sets [`PlannerSettings::prefer_held_leg`].
    pub fn prefer_held_leg(mut self, v: bool) -> Self {
        self.s.prefer_held_leg = v;
        self
    }
    /// Sets [`PlannerSettings::unstick_share`].
    pub fn unstick_share(mut self, v: f64) -> Self {
        self.s.unstick_share = v;
        self
    }
    /// Sets [`PlannerSettings::unstick_speed`].
    pub fn unstick_speed(mut self, v: f64) -> Self {
        self.s.unstick_speed = v;
        self
    }
    /// Sets [`PlannerSettings::change_margin`].
    pub fn change_margin(mut self, v: f64) -> Self {
        self.s.change_margin = v;
        self
    }
    /// Sets [`PlannerSettings::intercept`].
    pub fn intercept(mut self, v: bool) -> Self {
        self.s.intercept = v;
        self
    }
    /// Sets [`PlannerSettings::brake_time`].
    pub fn brake_time(mut self, v: f64) -> Self {
        self.s.brake_time = v;
        self
    }
    /// Sets [`PlannerSettings::align_rolling_axis`].
    pub fn align_rolling_axis(mut self, v: bool) -> Self {
        self.s.align_rolling_axis = v;
        self
    }
    /// Sets [`PlannerSettings::nominal_turn_rate`].
    pub fn nominal_turn_rate(mut self, v: f64) -> Self {
        self.s.nominal_turn_rate = v;
        self
    }
    /// Sets [`PlannerSettings::lazy_reach`].
    pub fn lazy_reach(mut self, v: f64) -> Self {
        self.s.lazy_reach = v;
        self
    }
    /// Sets [`PlannerSettings::rounding_frequency`].
    pub fn rounding_frequency(mut self, v: u64) -> Self {
        self.s.rounding_frequency = v;
        self
    }
    /// Sets [`PlannerSettings::miqp_threads`].
    pub fn miqp_threads(mut self, v: usize) -> Self {
        self.s.miqp_threads = v;
        self
    }
    /// Sets [`PlannerSettings::relaxation_tol`].
    pub fn relaxation_tol(mut self, v: f64) -> Self {
        self.s.relaxation_tol = v;
        self
    }
    /// Sets [`PlannerSettings::equilibrate`].
    pub fn equilibrate(mut self, v: bool) -> Self {
        self.s.equilibrate = v;
        self
    }
    /// Sets [`PlannerSettings::cover_branching`].
    pub fn cover_branching(mut self, v: bool) -> Self {
        self.s.cover_branching = v;
        self
    }
    /// Sets [`PlannerSettings::robot_clearance`].
    pub fn robot_clearance(mut self, v: bool) -> Self {
        self.s.robot_clearance = v;
        self
    }
    /// Sets [`PlannerSettings::force_cone`].
    pub fn force_cone(mut self, v: bool) -> Self {
        self.s.force_cone = v;
        self
    }
    /// Sets [`PlannerSettings::force_cone_share`].
    pub fn force_cone_share(mut self, v: f64) -> Self {
        self.s.force_cone_share = v;
        self
    }
    /// Sets [`PlannerSettings::force_cone_steps`].
    pub fn force_cone_steps(mut self, v: usize) -> Self {
        self.s.force_cone_steps = v;
        self
    }
    /// Validates and returns the settings.
    pub fn build(self) -> Result<PlannerSettings, String> {
        self.s.validate()?;
        Ok(self.s)
    }
}

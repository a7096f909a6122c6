//! Safety watchdogs: every fault stops the base and latches, and no motion goes out until
//! [`SafeBase::rearm`].
//!
//! | fault | trips when |
//! |---|---|
//! | stale pose | no pose within `safety.feed_timeout_ms` of the last one (and before the first, no motion) |
//! | stale command | the base is moving and no command came within `safety.command_timeout_ms` |
//! | bump, cliff, wheel drop, fall back to Passive, lost link | the base driver reports it |
//! | force | the load cell reads more than `limits.max_force` (either sign) |
//! | stop request | [`Supervisor::stop_flag`] is raised, or Ctrl-C pressed ([`SafeBase::watch_ctrl_c`]): stop and leave the base Passive |
//!
//! Wheel commands are also scaled down to `limits.max_speed` ([`limit_speed`]).
//!
//! [`SafeBase::tick`] must run often (every few ms): it polls the base, checks the watchdogs and on a
//! fault writes the stop at once, returning a [`StopEvent`] with the time the fault became due and the
//! time the stop was written, so the fault-to-wire latency can be measured. While latched it repeats
//! the stop every [`RESEND_STOP`].
//!
//! The faults, their limits and the record of a stop are in the child module `faults`, the
//! watchdogs without a base ([`Supervisor`], with the Ctrl-C flag and the real-time priority) in
//! `supervisor`, and the base behind them ([`SafeBase`], [`limit_speed`]) in `safe_base`.

mod faults;
mod safe_base;
mod supervisor;

pub use faults::{SafetyConfig, StopEvent, StopReason};
pub use safe_base::{limit_speed, SafeBase, RESEND_STOP};
pub use supervisor::{ctrl_c_pressed, install_ctrl_c_handler, realtime_priority, Supervisor, REALTIME_PRIORITY};

#[cfg(test)]
mod tests {
    use super::SafetyConfig;
    use std::time::Duration;

    /// The limits the unit tests of the child modules run under.
    pub(super) fn cfg() -> SafetyConfig {
        SafetyConfig {
            feed_timeout: Duration::from_millis(200),
            command_timeout: Duration::from_millis(300),
            max_force: 60.0,
            max_speed: 0.3,
        }
    }
}

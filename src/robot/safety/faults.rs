//! What the watchdogs stop for and report: the faults ([`StopReason`]), their limits
//! ([`SafetyConfig`], from the robot file) and one stop with its fault-to-wire latency
//! ([`StopEvent`]).

use std::fmt;
use std::time::{Duration, Instant};

use crate::describe::RobotFile;

/// Why the base was stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// No fresh pose.
    StalePose {
        /// Age of the last pose (ms).
        age_ms: u64,
        /// The limit (ms).
        limit_ms: u64,
    },
    /// No fresh command while moving.
    StaleCommand {
        /// Age of the last command (ms).
        age_ms: u64,
        /// The limit (ms).
        limit_ms: u64,
    },
    /// A bumper.
    Bump {
        /// Left bumper.
        left: bool,
        /// Right bumper.
        right: bool,
    },
    /// A cliff sensor (left, front left, front right, right).
    Cliff {
        /// Which sensors.
        cliffs: [bool; 4],
    },
    /// A wheel drop.
    WheelDrop {
        /// Left wheel.
        left: bool,
        /// Right wheel.
        right: bool,
    },
    /// The robot left Safe/Full mode by itself.
    FellBack {
        /// The mode it is in.
        mode: crate::robot::create2::mode::Mode,
    },
    /// The link to the base was lost.
    LinkLost {
        /// How it showed.
        reason: String,
    },
    /// The load cell read above the limit.
    ForceOverLimit {
        /// Reading (N).
        force: f64,
        /// Limit (N).
        limit: f64,
    },
    /// An explicit stop (Ctrl-C).
    StopRequested,
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopReason::StalePose { age_ms, limit_ms } => {
                write!(f, "no fresh pose for {age_ms} ms (limit {limit_ms} ms)")
            }
            StopReason::StaleCommand { age_ms, limit_ms } => {
                write!(f, "no fresh command for {age_ms} ms (limit {limit_ms} ms)")
            }
            StopReason::Bump { left, right } => write!(f, "bump (left {left}, right {right})"),
            StopReason::Cliff { cliffs } => write!(f, "cliff (left, front left, front right, right: {cliffs:?})"),
            StopReason::WheelDrop { left, right } => write!(f, "wheel drop (left {left}, right {right})"),
            StopReason::FellBack { mode } => write!(f, "robot fell back to {mode:?} mode"),
            StopReason::LinkLost { reason } => write!(f, "link lost: {reason}"),
            StopReason::ForceOverLimit { force, limit } => {
                write!(f, "force {force:.1} N above the limit of {limit:.1} N")
            }
            StopReason::StopRequested => write!(f, "stop requested"),
        }
    }
}

/// Watchdog limits.
#[derive(Debug, Clone, PartialEq)]
pub struct SafetyConfig {
    /// Pose age limit.
    pub feed_timeout: Duration,
    /// Command age limit while moving.
    pub command_timeout: Duration,
    /// Force limit (N).
    pub max_force: f64,
    /// Fastest a wheel may be commanded (m/s, `limits.max_speed`); faster commands are scaled down,
    /// keeping their curvature.
    pub max_speed: f64,
}

impl SafetyConfig {
    /// From the robot file's `safety` and `limits` sections.
    pub fn from_robot(robot: &RobotFile) -> Self {
        Self {
            feed_timeout: Duration::from_millis(robot.safety.feed_timeout_ms),
            command_timeout: Duration::from_millis(robot.safety.command_timeout_ms),
            max_force: robot.limits.max_force,
            max_speed: robot.limits.max_speed,
        }
    }
}

/// A stop the watchdogs or the base caused.
#[derive(Debug, Clone, PartialEq)]
pub struct StopEvent {
    /// Why.
    pub reason: StopReason,
    /// When the fault became due (deadline passed, or detected).
    pub fault_at: Instant,
    /// When the stop command was written.
    pub sent_at: Instant,
}

impl StopEvent {
    /// Time from fault to stop written.
    pub fn latency(&self) -> Duration {
        self.sent_at.saturating_duration_since(self.fault_at)
    }
}

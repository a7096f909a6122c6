//! The one error type of the robot layer, with structured fields, and its `Result` alias.

use std::time::Duration;

/// An error of the robot layer: serial links, protocols, emulators and watchdogs.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// A serial port could not be opened or configured.
    #[error("cannot open serial port `{port}` at {baud} baud: {source}")]
    Open {
        /// The port path.
        port: String,
        /// The baud rate asked for.
        baud: u32,
        /// Why.
        source: serialport::Error,
    },
    /// Reading or writing a link failed.
    #[error("{what} on `{port}`: {source}")]
    Io {
        /// What was being done ("write Drive Direct", "read").
        what: String,
        /// The port path (or a description of the link).
        port: String,
        /// Why.
        source: std::io::Error,
    },
    /// The link is down (EOF, I/O error or no data for too long).
    #[error("link `{port}` lost: {reason}")]
    LinkLost {
        /// The port path.
        port: String,
        /// What gave it away.
        reason: String,
    },
    /// No data arrived within a wait's bound.
    #[error("timed out after {waited:?} waiting for {what}")]
    Timeout {
        /// What was awaited.
        what: String,
        /// How long.
        waited: Duration,
    },
    /// An option or input file of a run (not the robot file) cannot be used.
    #[error("{what}: {reason}")]
    Invalid {
        /// The option or file (`--duration`, the trial log to append to).
        what: String,
        /// What is wrong and what would do.
        reason: String,
    },
    /// The robot file lacks something this device needs.
    #[error("robot file: `{key}` {reason}")]
    Config {
        /// Key path in the robot file.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// Bytes or a line that do not follow the protocol.
    #[error("{protocol}: {reason}")]
    Protocol {
        /// Which protocol ("Create 2 OI", "gripper", "pose feed").
        protocol: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// Motion was refused because a watchdog tripped and has not been re-armed.
    #[error("motion refused: safety stop latched ({fault}); re-arm first")]
    Latched {
        /// The fault that tripped the stop.
        fault: String,
    },
    /// A pseudo-terminal could not be set up.
    #[error("pseudo-terminal: {reason}")]
    Pty {
        /// Why.
        reason: String,
    },
}

/// Result of the robot layer.
pub type Result<T> = std::result::Result<T, RobotError>;

impl RobotError {
    /// An I/O error while doing `what` on `port`.
    pub fn io(what: impl Into<String>, port: impl Into<String>, source: std::io::Error) -> Self {
        RobotError::Io {
            what: what.into(),
            port: port.into(),
            source,
        }
    }

    /// A protocol error.
    pub fn protocol(protocol: &'static str, reason: impl Into<String>) -> Self {
        RobotError::Protocol {
            protocol,
            reason: reason.into(),
        }
    }
}

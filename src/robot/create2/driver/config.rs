//! The Create 2 driver's settings: [`Create2Config`] (port, baud, mode, timings, geometry), what is
//! sent on every (re)connect ([`FLUSH_LEN`] zero bytes) and the packets streamed ([`STREAM_IDS`],
//! [`STREAM_IDS_COMPACT`]), checked against the byte budget of one 15 ms period ([`byte_budget`]).

use std::time::Duration;

use crate::describe::{Base, OiMode, RobotFile};
use crate::robot::create2::oi::Command;
use crate::robot::create2::stream::frame_size;
use crate::robot::error::{Result, RobotError};

/// Zero bytes sent before `Start` on every (re)connect: more than the longest command's data (a Song
/// of 16 notes has 34).
pub const FLUSH_LEN: usize = 40;

/// Packets streamed at 115200 baud: bumps and wheel drops, the four cliffs, charging sources, mode,
/// requested velocities, both encoders, light bumper (31 bytes a frame).
pub const STREAM_IDS: [u8; 12] = [7, 9, 10, 11, 12, 34, 35, 41, 42, 43, 44, 45];
/// Packets streamed when the baud rate leaves less room (19200 baud: 28 bytes per 15 ms): bumps, cliffs,
/// mode and encoders (21 bytes).
pub const STREAM_IDS_COMPACT: [u8; 8] = [7, 9, 10, 11, 12, 35, 43, 44];

/// Bytes that fit in one 15 ms stream period at `baud` (10 bits a byte).
pub fn byte_budget(baud: u32) -> usize {
    (baud as usize * 15) / 10_000
}

/// Settings of the Create 2 driver.
#[derive(Debug, Clone, PartialEq)]
pub struct Create2Config {
    /// Serial port path.
    pub port: String,
    /// Baud rate.
    pub baud: u32,
    /// Mode to drive in.
    pub mode: OiMode,
    /// Packets to stream (must fit the byte budget).
    pub stream_ids: Vec<u8>,
    /// No frame for this long: the link is lost.
    pub link_timeout: Duration,
    /// Least time between reconnect attempts.
    pub reconnect_every: Duration,
    /// Pause after Start and after the mode command (the robot needs a moment).
    pub settle: Duration,
    /// Pulse RTS/DTR on open (wakes a sleeping robot on some cables; fails on a pty, ignored).
    pub wake_pulse: bool,
    /// Wheel diameter (m).
    pub wheel_diameter: f64,
    /// Encoder counts per wheel turn.
    pub counts_per_rev: f64,
    /// Wheel base (m).
    pub wheel_base: f64,
    /// Fastest wheel speed allowed (m/s, at most 0.5).
    pub max_wheel_speed: f64,
}

impl Create2Config {
    /// Settings for a port, with the Create 2's geometry and default timings.
    pub fn new(port: impl Into<String>, baud: u32) -> Self {
        let stream_ids = if frame_size(&STREAM_IDS).unwrap_or(usize::MAX) <= byte_budget(baud) {
            STREAM_IDS.to_vec()
        } else {
            STREAM_IDS_COMPACT.to_vec()
        };
        Self {
            port: port.into(),
            baud,
            mode: OiMode::Safe,
            stream_ids,
            link_timeout: Duration::from_millis(200),
            reconnect_every: Duration::from_millis(200),
            settle: Duration::from_millis(20),
            wake_pulse: false,
            wheel_diameter: 0.072,
            counts_per_rev: 508.8,
            wheel_base: 0.235,
            max_wheel_speed: 0.5,
        }
    }

    /// Settings from the robot file's `base` section (port, baud, oi_mode, geometry, speed).
    pub fn from_base(base: &Base) -> Result<Self> {
        let port = base.port.clone().ok_or_else(|| RobotError::Config {
            key: "base.port".into(),
            reason: "is needed to drive a Create 2".into(),
        })?;
        let mut c = Self::new(port, base.baud.unwrap_or(115_200));
        c.mode = base.oi_mode;
        c.wheel_diameter = base.wheel_diameter;
        c.counts_per_rev = base.counts_per_rev;
        c.wheel_base = base.wheel_base;
        c.max_wheel_speed = base.max_wheel_speed.min(0.5);
        Ok(c)
    }

    /// Settings from a robot file.
    pub fn from_robot(robot: &RobotFile) -> Result<Self> {
        Self::from_base(&robot.base)
    }

    pub(super) fn mode_command(&self) -> Command {
        match self.mode {
            OiMode::Safe => Command::Safe,
            OiMode::Full => Command::Full,
        }
    }

    pub(super) fn check(&self) -> Result<()> {
        let size = frame_size(&self.stream_ids).ok_or_else(|| RobotError::Config {
            key: "stream_ids".into(),
            reason: format!("{:?} holds an unknown packet id", self.stream_ids),
        })?;
        let budget = byte_budget(self.baud);
        if size > budget || self.stream_ids.is_empty() {
            return Err(RobotError::Config {
                key: "stream_ids".into(),
                reason: format!(
                    "a frame of {size} bytes does not fit the {budget} bytes of 15 ms at {} baud",
                    self.baud
                ),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budget_and_ids() {
        assert_eq!(byte_budget(115_200), 172);
        assert_eq!(byte_budget(19_200), 28);
        assert_eq!(frame_size(&STREAM_IDS), Some(31));
        assert_eq!(frame_size(&STREAM_IDS_COMPACT), Some(21));
        assert_eq!(Create2Config::new("/dev/x", 19_200).stream_ids, STREAM_IDS_COMPACT);
        assert_eq!(Create2Config::new("/dev/x", 115_200).stream_ids, STREAM_IDS);
        let mut c = Create2Config::new("/dev/x", 115_200);
        c.stream_ids = vec![100, 100, 100];
        assert!(c.check().is_err());
        c.stream_ids = vec![100, 101];
        assert!(c.check().is_ok());
    }
}

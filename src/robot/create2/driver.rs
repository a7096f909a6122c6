//! The Create 2 serial driver, and the [`BaseDriver`] trait that is the seam for other bases (with a
//! simulated implementation, [`SimBase`]).
//!
//! [`Create2Driver::open`] opens the port and baud the robot file names, then sends:
//! [`FLUSH_LEN`] zero bytes (they complete any partial command a previous client left behind, and are
//! otherwise ignored as an unknown opcode), a wheel stop `145 0 0 0 0` (a completed partial Drive may
//! carry the half that was sent: it lasts only until this stop, under a millisecond at 115200 baud),
//! `Start`, `Safe` (default) or `Full`, and `Stream` of the packets it needs, checked against the
//! byte budget of one 15 ms period at the baud rate. [`Create2Driver::poll`] reads what arrived,
//! parses stream frames, tracks the mode and the encoders, and detects:
//! - a lost link: EOF, an I/O error, or no frame for [`Create2Config::link_timeout`]; it then
//!   reconnects (reopen, flush, Start, mode, Stream) at most every [`Create2Config::reconnect_every`];
//! - bump, cliff and wheel drop, and the robot falling back from Safe to Passive.
//!
//! Each of these sends a stop (`145 0 0 0 0`) at once and latches: motion commands are refused until
//! [`BaseDriver::rearm`] succeeds, which it does only on a live link, with no bump, cliff or wheel
//! drop present (and puts the robot back in its mode if it fell back). Before the first frame in the
//! commanded mode motion is refused as well. A robot that stays pressed against an obstacle cannot be
//! re-armed: it has to be moved clear by hand (in Passive the wheels turn freely) first.
//!
//! During a lost link nothing reaches the robot: a real Create 2 keeps executing its last drive
//! command. The driver writes a stop the moment it notices, and the reconnect sequence starts with
//! one.
//!
//! Wake-up pulses on RTS/DTR are optional ([`Create2Config::wake_pulse`]): they fail on a
//! pseudo-terminal, and their failure is ignored.
//!
//! This file holds the [`BaseDriver`] trait and what a driver reports ([`BaseState`], [`LinkState`]);
//! the settings ([`Create2Config`], the packets streamed) are in the child module `config`, the
//! serial driver ([`Create2Driver`]) in `serial` and [`SimBase`] in `sim`.

mod config;
mod serial;
mod sim;

use std::time::Instant;

use super::mode::Mode;
use super::oi::Sensors;
use super::stream::StreamStats;
use crate::robot::error::Result;
use crate::robot::safety::StopReason;

pub use config::{byte_budget, Create2Config, FLUSH_LEN, STREAM_IDS, STREAM_IDS_COMPACT};
pub use serial::Create2Driver;
pub use sim::SimBase;

/// State of the link to the base.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum LinkState {
    /// Open, no frame yet.
    #[default]
    Connecting,
    /// Frames arriving.
    Up,
    /// Lost; reconnecting.
    Lost(String),
}

/// What a base driver knows about its base.
#[derive(Debug, Clone, Default)]
pub struct BaseState {
    /// Latest sensor values.
    pub sensors: Sensors,
    /// Latest mode decoded from packet 35.
    pub mode: Option<Mode>,
    /// Link state.
    pub link: LinkState,
    /// When the last good frame arrived.
    pub last_frame: Option<Instant>,
    /// Pose from the encoders `[x, y, heading]`.
    pub odometry: [f64; 3],
    /// The fault that latched the base, if any.
    pub fault: Option<StopReason>,
    /// Stream parser counters.
    pub stream: StreamStats,
    /// Reconnects so far.
    pub reconnects: u32,
    /// Last wheel speeds commanded `[left, right]` (m/s).
    pub commanded: [f64; 2],
}

/// A mobile base the safety layer can drive: the seam between Create 2, a simulator and other bases.
pub trait BaseDriver {
    /// Command wheel speeds (m/s, left and right); refused while a fault is latched.
    fn drive(&mut self, left: f64, right: f64) -> Result<()>;
    /// Stop the wheels now (always allowed).
    fn stop(&mut self) -> Result<()>;
    /// Take in what the base reported; detect and latch faults (sending a stop).
    fn poll(&mut self) -> Result<()>;
    /// What the driver knows.
    fn state(&self) -> &BaseState;
    /// Latch a fault found elsewhere (a watchdog): stop and refuse motion until re-armed.
    fn latch(&mut self, reason: StopReason) -> Result<()>;
    /// Clear a latched fault if its cause is gone.
    fn rearm(&mut self) -> Result<()>;
    /// Stop and leave the base passive (Ctrl-C, end of a run).
    fn shutdown(&mut self) -> Result<()>;
}

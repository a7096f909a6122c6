//! Create 2 Open Interface codec: command encoding (with the OI's clamping), an incremental decoder
//! of command bytes (what the emulator and the pty tests read), and sensor packets (sizes, groups,
//! big-endian values, a store of every packet 7-58 with typed accessors).
//!
//! Signed 16-bit values go high byte first. Byte examples from `CREATE2.md`:
//!
//! ```
//! use pamkit::robot::create2::oi::{Command, Radius};
//! assert_eq!(Command::drive(-200, 500).encode(), [137, 255, 56, 1, 244]);
//! assert_eq!(Command::drive(200, 32767).encode(), [137, 0, 200, 128, 0]);
//! assert_eq!(Command::drive_direct(200, -200).encode(), [145, 0, 200, 255, 56]);
//! assert_eq!(Command::drive_direct(600, -600).encode(), [145, 1, 244, 254, 12]);
//! assert_eq!(Command::Drive { velocity: 100, radius: Radius::SpinClockwise }.encode(), [137, 0, 100, 255, 255]);
//! ```
//!
//! This file holds the opcodes ([`opcode`]); command encoding ([`Command`], [`Radius`], the limits
//! and baud codes) is in the child module `command`, the decoder of command bytes
//! ([`CommandDecoder`]) in `decoder`, and sensor packets ([`packet`], [`packet_len`],
//! [`group_members`], [`Sensors`]) in `sensors`.

mod command;
mod decoder;
mod sensors;

pub use command::{Command, Radius, BAUD_115200, BAUD_19200, MAX_PWM, MAX_RADIUS_MM, MAX_SPEED_MM_S};
pub use decoder::CommandDecoder;
pub use sensors::{group_members, packet, packet_len, Sensors};

/// Opcodes.
pub mod opcode {
    /// Reset: Off, prints a banner.
    pub const RESET: u8 = 7;
    /// Start: Passive.
    pub const START: u8 = 128;
    /// Baud `[code]`.
    pub const BAUD: u8 = 129;
    /// Safe mode.
    pub const SAFE: u8 = 131;
    /// Full mode.
    pub const FULL: u8 = 132;
    /// Drive `[vH vL rH rL]`.
    pub const DRIVE: u8 = 137;
    /// LEDs `[bits color intensity]`.
    pub const LEDS: u8 = 139;
    /// Song `[number length notes...]`.
    pub const SONG: u8 = 140;
    /// Play `[number]`.
    pub const PLAY: u8 = 141;
    /// Sensors `[id]`.
    pub const SENSORS: u8 = 142;
    /// Drive Direct `[rightH rightL leftH leftL]`.
    pub const DRIVE_DIRECT: u8 = 145;
    /// Drive PWM `[rightH rightL leftH leftL]`.
    pub const DRIVE_PWM: u8 = 146;
    /// Stream `[n ids...]`.
    pub const STREAM: u8 = 148;
    /// Query List `[n ids...]`.
    pub const QUERY_LIST: u8 = 149;
    /// Pause/Resume stream `[0|1]`.
    pub const PAUSE_RESUME: u8 = 150;
    /// Stop: Off.
    pub const STOP: u8 = 173;
}

//! The gripper and load-cell board: a small line protocol on its own serial port, and the host-side
//! driver.
//!
//! This file holds the longest line ([`MAX_LINE`]); the messages both ways ([`GraspState`],
//! [`GripperRequest`], [`GripperMessage`]) and their parsing ([`parse_message`], [`parse_request`]) are
//! in the child module `message`, the line framing ([`checksum`], [`frame_line`], [`unframe`]) and the
//! splitting of a byte stream into lines ([`LineSplitter`]) in `framing`, and the host-side driver
//! ([`GripperDriver`], [`GripperStats`]) in `driver`.
//!
//! # Protocol (also in `docs/GRIPPER_PROTOCOL.md`)
//!
//! 115200 baud 8N1 by default (the robot file's `gripper.port` and `gripper.baud`). Every message is
//! one ASCII line `$BODY*HH` ended by `\n` (a `\r` before it is allowed): `BODY` is comma-separated
//! fields, `HH` the XOR of all bytes of `BODY` as two hex digits (NMEA style). Lines are at most
//! [`MAX_LINE`] bytes; longer ones, lines with a bad checksum and malformed ones are dropped and
//! counted, never acted on.
//!
//! Host to board:
//!
//! | body | meaning |
//! |---|---|
//! | `OPEN` | open the fingers |
//! | `CLOSE` | close the fingers (grasp) |
//! | `STATUS` | report the grasp state now |
//! | `RATE,<hz>` | force readings per second, 50..=500 (default 100) |
//! | `TARE` | take the current load as zero |
//!
//! Board to host; `<seq>` is one counter over every board line, 0..=65535, wrapping, so the host
//! sees any lost line as a gap:
//!
//! | body | meaning |
//! |---|---|
//! | `F,<seq>,<value>` | a load-cell reading in sensor units (decimal), at the set rate |
//! | `S,<seq>,<state>,<aperture_mm>` | grasp state: `OPEN`, `OPENING`, `CLOSING`, `HOLDING` (closed on a leg), `EMPTY` (closed on nothing), `FAULT`; sent on `STATUS`, on every change and once a second |
//! | `A,<seq>,<command>` | a command was accepted |
//! | `E,<seq>,<reason>` | a command was refused (unknown, bad checksum, out of range) |
//!
//! Example: `$CLOSE*56` -> `$A,17,CLOSE*..`, `$S,18,CLOSING,40.0*..`, ... `$S,33,HOLDING,31.5*..`, with
//! `$F,19,12.250*..` lines in between.
//!
//! ```
//! use pamkit::robot::gripper::{frame_line, parse_message, GripperMessage};
//! let line = frame_line("F,7,12.5");
//! assert_eq!(parse_message(line.as_bytes()).unwrap(), GripperMessage::Force { seq: 7, value: 12.5 });
//! assert!(parse_message(b"$F,7,12.5*00\n").is_err());
//! ```

mod driver;
mod framing;
mod message;

pub use driver::{GripperDriver, GripperStats};
pub use framing::{checksum, frame_line, unframe, LineSplitter};
pub use message::{parse_message, parse_request, GraspState, GripperMessage, GripperRequest};

/// Longest line accepted, terminator included.
pub const MAX_LINE: usize = 96;

const PROTO: &str = "gripper";

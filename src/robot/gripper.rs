//! The gripper and load-cell board: a small line protocol on its own serial port, and the host-side
//! driver.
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

use std::io::{Read, Write};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serialport::{ClearBuffer, SerialPort};

use super::error::{Result, RobotError};
use crate::describe::RobotFile;

/// Longest line accepted, terminator included.
pub const MAX_LINE: usize = 96;

const PROTO: &str = "gripper";

/// Grasp state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GraspState {
    /// Open.
    Open,
    /// Opening.
    Opening,
    /// Closing.
    Closing,
    /// Closed on a leg.
    Holding,
    /// Closed on nothing.
    Empty,
    /// The board reports a fault.
    Fault,
}

impl GraspState {
    /// The protocol word.
    pub fn word(self) -> &'static str {
        match self {
            GraspState::Open => "OPEN",
            GraspState::Opening => "OPENING",
            GraspState::Closing => "CLOSING",
            GraspState::Holding => "HOLDING",
            GraspState::Empty => "EMPTY",
            GraspState::Fault => "FAULT",
        }
    }

    /// From the protocol word.
    pub fn from_word(w: &str) -> Option<Self> {
        Some(match w {
            "OPEN" => GraspState::Open,
            "OPENING" => GraspState::Opening,
            "CLOSING" => GraspState::Closing,
            "HOLDING" => GraspState::Holding,
            "EMPTY" => GraspState::Empty,
            "FAULT" => GraspState::Fault,
            _ => return None,
        })
    }
}

/// A host-to-board command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GripperRequest {
    /// Open the fingers.
    Open,
    /// Close the fingers.
    Close,
    /// Report the state.
    Status,
    /// Set the force rate (Hz).
    Rate(u32),
    /// Zero the load cell.
    Tare,
}

impl GripperRequest {
    /// The line body.
    pub fn body(&self) -> String {
        match self {
            GripperRequest::Open => "OPEN".into(),
            GripperRequest::Close => "CLOSE".into(),
            GripperRequest::Status => "STATUS".into(),
            GripperRequest::Rate(hz) => format!("RATE,{hz}"),
            GripperRequest::Tare => "TARE".into(),
        }
    }

    /// The framed line.
    pub fn line(&self) -> String {
        frame_line(&self.body())
    }
}

/// A board-to-host message.
#[derive(Debug, Clone, PartialEq)]
pub enum GripperMessage {
    /// A load-cell reading (sensor units).
    Force {
        /// Sequence number.
        seq: u16,
        /// Reading.
        value: f64,
    },
    /// Grasp state.
    Status {
        /// Sequence number.
        seq: u16,
        /// State.
        state: GraspState,
        /// Finger aperture (mm).
        aperture_mm: f64,
    },
    /// Accepted command.
    Ack {
        /// Sequence number.
        seq: u16,
        /// The command word.
        command: String,
    },
    /// Refused command.
    Error {
        /// Sequence number.
        seq: u16,
        /// Why.
        reason: String,
    },
}

impl GripperMessage {
    /// Its sequence number.
    pub fn seq(&self) -> u16 {
        match self {
            GripperMessage::Force { seq, .. }
            | GripperMessage::Status { seq, .. }
            | GripperMessage::Ack { seq, .. }
            | GripperMessage::Error { seq, .. } => *seq,
        }
    }

    /// The line body.
    pub fn body(&self) -> String {
        match self {
            GripperMessage::Force { seq, value } => format!("F,{seq},{value:.3}"),
            GripperMessage::Status {
                seq,
                state,
                aperture_mm,
            } => format!("S,{seq},{},{aperture_mm:.1}", state.word()),
            GripperMessage::Ack { seq, command } => format!("A,{seq},{command}"),
            GripperMessage::Error { seq, reason } => format!("E,{seq},{reason}"),
        }
    }
}

/// XOR of the bytes.
pub fn checksum(body: &[u8]) -> u8 {
    body.iter().fold(0, |a, &b| a ^ b)
}

/// `$BODY*HH\n`.
pub fn frame_line(body: &str) -> String {
    format!("${body}*{:02X}\n", checksum(body.as_bytes()))
}

/// Check a line's framing and checksum and return its body.
pub fn unframe(line: &[u8]) -> Result<&str> {
    let err = |r: &str| RobotError::protocol(PROTO, r.to_string());
    if line.len() > MAX_LINE {
        return Err(err("line too long"));
    }
    let mut l = line;
    while let Some((&last, rest)) = l.split_last() {
        if last == b'\n' || last == b'\r' {
            l = rest;
        } else {
            break;
        }
    }
    let l = l
        .strip_prefix(b"$")
        .ok_or_else(|| err("line does not start with `$`"))?;
    let star = l
        .iter()
        .rposition(|&b| b == b'*')
        .ok_or_else(|| err("no `*` before the checksum"))?;
    let (body, hex) = (&l[..star], &l[star + 1..]);
    let hex = std::str::from_utf8(hex).map_err(|_| err("checksum is not ASCII"))?;
    if hex.len() != 2 {
        return Err(err("checksum needs two hex digits"));
    }
    let want = u8::from_str_radix(hex, 16).map_err(|_| err("checksum is not hex"))?;
    if checksum(body) != want {
        return Err(err("bad checksum"));
    }
    let body = std::str::from_utf8(body).map_err(|_| err("body is not ASCII"))?;
    if !body.is_ascii() || body.is_empty() {
        return Err(err("body is empty or not ASCII"));
    }
    Ok(body)
}

/// Parse a board line.
pub fn parse_message(line: &[u8]) -> Result<GripperMessage> {
    let body = unframe(line)?;
    let f: Vec<&str> = body.split(',').collect();
    let err = |r: String| RobotError::protocol(PROTO, r);
    let seq = || -> Result<u16> {
        f.get(1)
            .and_then(|s| s.parse::<u16>().ok())
            .ok_or_else(|| err(format!("`{body}`: bad sequence number")))
    };
    let num = |i: usize| -> Result<f64> {
        f.get(i)
            .and_then(|s| s.parse::<f64>().ok())
            .filter(|v| v.is_finite())
            .ok_or_else(|| err(format!("`{body}`: field {i} is not a finite number")))
    };
    let m = match (f[0], f.len()) {
        ("F", 3) => GripperMessage::Force {
            seq: seq()?,
            value: num(2)?,
        },
        ("S", 4) => GripperMessage::Status {
            seq: seq()?,
            state: GraspState::from_word(f[2]).ok_or_else(|| err(format!("`{body}`: unknown state")))?,
            aperture_mm: num(3)?,
        },
        ("A", 3) => GripperMessage::Ack {
            seq: seq()?,
            command: f[2].to_string(),
        },
        ("E", 3) => GripperMessage::Error {
            seq: seq()?,
            reason: f[2].to_string(),
        },
        _ => return Err(err(format!("`{body}`: unknown message"))),
    };
    Ok(m)
}

/// Parse a host line (the board's side).
pub fn parse_request(line: &[u8]) -> Result<GripperRequest> {
    let body = unframe(line)?;
    let f: Vec<&str> = body.split(',').collect();
    Ok(match f.as_slice() {
        ["OPEN"] => GripperRequest::Open,
        ["CLOSE"] => GripperRequest::Close,
        ["STATUS"] => GripperRequest::Status,
        ["TARE"] => GripperRequest::Tare,
        ["RATE", hz] => match hz.parse::<u32>() {
            Ok(h) if (50..=500).contains(&h) => GripperRequest::Rate(h),
            _ => {
                return Err(RobotError::protocol(
                    PROTO,
                    format!("`{body}`: rate must be 50..=500 Hz"),
                ))
            }
        },
        _ => return Err(RobotError::protocol(PROTO, format!("`{body}`: unknown command"))),
    })
}

/// Splits a byte stream into lines of at most [`MAX_LINE`] bytes; longer lines are dropped whole.
#[derive(Debug, Default, Clone)]
pub struct LineSplitter {
    buf: Vec<u8>,
    overlong: bool,
    /// Lines dropped for their length.
    pub dropped_overlong: u64,
}

impl LineSplitter {
    /// An empty splitter.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feed bytes; complete lines come out (with their `\n`).
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<Vec<u8>> {
        let mut out = Vec::new();
        for &b in bytes {
            if self.overlong {
                if b == b'\n' {
                    self.overlong = false;
                }
                continue;
            }
            self.buf.push(b);
            if b == b'\n' {
                out.push(std::mem::take(&mut self.buf));
            } else if self.buf.len() >= MAX_LINE {
                self.buf.clear();
                self.overlong = true;
                self.dropped_overlong += 1;
            }
        }
        out
    }
}

/// Counters of the gripper driver.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GripperStats {
    /// Good lines.
    pub lines: u64,
    /// Lines dropped (bad checksum, malformed, too long).
    pub bad_lines: u64,
    /// Board lines missing, from sequence gaps.
    pub lost: u64,
}

/// The host side: commands out, force and state in.
pub struct GripperDriver {
    port: Box<dyn SerialPort>,
    name: String,
    scale: f64,
    splitter: LineSplitter,
    last_seq: Option<u16>,
    /// Latest force (N, after the robot file's scale) and when it arrived.
    pub force: Option<(f64, Instant)>,
    /// Latest grasp state.
    pub state: Option<GraspState>,
    /// Latest aperture (mm).
    pub aperture_mm: Option<f64>,
    /// Counters.
    pub stats: GripperStats,
    written: Option<Arc<AtomicU64>>,
}

impl std::fmt::Debug for GripperDriver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GripperDriver")
            .field("port", &self.name)
            .field("state", &self.state)
            .finish()
    }
}

impl GripperDriver {
    /// Open the board's port; `scale` turns sensor units into newtons.
    pub fn open(port: &str, baud: u32, scale: f64) -> Result<Self> {
        let p = serialport::new(port, baud)
            .timeout(Duration::from_millis(20))
            .exclusive(false)
            .open()
            .map_err(|source| RobotError::Open {
                port: port.to_string(),
                baud,
                source,
            })?;
        let _ = p.clear(ClearBuffer::All);
        Ok(Self {
            port: p,
            name: port.to_string(),
            scale,
            splitter: LineSplitter::new(),
            last_seq: None,
            force: None,
            state: None,
            aperture_mm: None,
            stats: GripperStats::default(),
            written: None,
        })
    }

    /// Open the port the robot file names (`gripper.port`, `gripper.baud`, `force_sensor.scale`).
    pub fn from_robot(robot: &RobotFile) -> Result<Self> {
        let port = robot.gripper.port.as_deref().ok_or_else(|| RobotError::Config {
            key: "gripper.port".into(),
            reason: "is needed to talk to the gripper board".into(),
        })?;
        Self::open(port, robot.gripper.baud.unwrap_or(115_200), robot.force_sensor.scale)
    }

    /// Send a command.
    pub fn send(&mut self, req: GripperRequest) -> Result<()> {
        let line = req.line();
        self.port
            .write_all(line.as_bytes())
            .and_then(|_| self.port.flush())
            .map_err(|e| RobotError::io(format!("write {}", req.body()), self.name.clone(), e))?;
        if let Some(w) = &self.written {
            w.fetch_add(line.len() as u64, Ordering::SeqCst);
        }
        Ok(())
    }

    /// Count every byte written from now on in `counter` (an emulator on a simulated clock reads
    /// until it has them all: [`crate::robot::pty::PtyPair::read_sent`]).
    pub fn count_writes(&mut self, counter: Arc<AtomicU64>) {
        self.written = Some(counter);
    }

    /// Read what arrived; every good message comes out in order.
    pub fn poll(&mut self) -> Result<Vec<GripperMessage>> {
        let mut out = Vec::new();
        let mut buf = [0u8; 512];
        loop {
            let avail = self
                .port
                .bytes_to_read()
                .map_err(|e| RobotError::io("query", self.name.clone(), std::io::Error::other(e)))?;
            if avail == 0 {
                break;
            }
            let n = match self.port.read(&mut buf[..(avail as usize).min(512)]) {
                Ok(0) => {
                    return Err(RobotError::LinkLost {
                        port: self.name.clone(),
                        reason: "end of file".into(),
                    })
                }
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => break,
                Err(e) => return Err(RobotError::io("read", self.name.clone(), e)),
            };
            let before = self.splitter.dropped_overlong;
            let lines = self.splitter.feed(&buf[..n]);
            self.stats.bad_lines += self.splitter.dropped_overlong - before;
            for line in lines {
                match parse_message(&line) {
                    Ok(m) => {
                        self.take(&m);
                        out.push(m);
                    }
                    Err(_) => self.stats.bad_lines += 1,
                }
            }
        }
        Ok(out)
    }

    fn take(&mut self, m: &GripperMessage) {
        self.stats.lines += 1;
        let seq = m.seq();
        if let Some(prev) = self.last_seq {
            let gap = seq.wrapping_sub(prev).wrapping_sub(1);
            if gap < 1000 {
                self.stats.lost += gap as u64;
            }
        }
        self.last_seq = Some(seq);
        match m {
            GripperMessage::Force { value, .. } => self.force = Some((value * self.scale, Instant::now())),
            GripperMessage::Status { state, aperture_mm, .. } => {
                self.state = Some(*state);
                self.aperture_mm = Some(*aperture_mm);
            }
            _ => {}
        }
    }

    /// Poll until the grasp state is `want`, at most `timeout`.
    pub fn wait_for_state(&mut self, want: GraspState, timeout: Duration) -> Result<()> {
        let end = Instant::now() + timeout;
        loop {
            self.poll()?;
            if self.state == Some(want) {
                return Ok(());
            }
            if Instant::now() >= end {
                return Err(RobotError::Timeout {
                    what: format!("gripper state {}", want.word()),
                    waited: timeout,
                });
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips() {
        for m in [
            GripperMessage::Force { seq: 0, value: -12.25 },
            GripperMessage::Status {
                seq: 65535,
                state: GraspState::Holding,
                aperture_mm: 31.5,
            },
            GripperMessage::Ack {
                seq: 3,
                command: "CLOSE".into(),
            },
            GripperMessage::Error {
                seq: 4,
                reason: "unknown".into(),
            },
        ] {
            assert_eq!(parse_message(frame_line(&m.body()).as_bytes()).unwrap(), m);
        }
        for r in [
            GripperRequest::Open,
            GripperRequest::Close,
            GripperRequest::Status,
            GripperRequest::Rate(100),
            GripperRequest::Tare,
        ] {
            assert_eq!(parse_request(r.line().as_bytes()).unwrap(), r);
        }
        assert_eq!(GripperRequest::Close.line(), "$CLOSE*56\n");
    }

    #[test]
    fn rejects_bad_lines() {
        for bad in [
            &b"$F,1,2*00\n"[..],
            b"F,1,2*11\n",
            b"$F,1,2\n",
            b"$F,1,2*1\n",
            b"$F,1,2*ZZ\n",
            b"",
            b"\n",
            b"$*00\n",
        ] {
            assert!(parse_message(bad).is_err(), "{:?}", String::from_utf8_lossy(bad));
        }
        assert!(parse_message(frame_line("F,70000,1").as_bytes()).is_err());
        assert!(parse_message(frame_line("F,1,nan").as_bytes()).is_err());
        assert!(parse_message(frame_line("F,1,inf").as_bytes()).is_err());
        assert!(parse_message(frame_line("S,1,WAVING,3").as_bytes()).is_err());
        assert!(parse_message(frame_line("X,1").as_bytes()).is_err());
        assert!(parse_request(frame_line("RATE,10").as_bytes()).is_err());
        assert!(parse_request(frame_line("JUMP").as_bytes()).is_err());
        // lower-case hex is fine, CR LF is fine
        let l = format!("$F,1,2.0*{:02x}\r\n", checksum(b"F,1,2.0"));
        assert!(parse_message(l.as_bytes()).is_ok());
    }

    #[test]
    fn splitter_drops_overlong_lines() {
        let mut s = LineSplitter::new();
        let mut bytes = vec![b'x'; 300];
        bytes.push(b'\n');
        bytes.extend(frame_line("F,1,2").as_bytes());
        let lines = s.feed(&bytes);
        assert_eq!(lines.len(), 1);
        assert_eq!(s.dropped_overlong, 1);
        // split feeding
        let line = frame_line("F,2,3");
        let mut got = Vec::new();
        for b in line.as_bytes() {
            got.extend(s.feed(&[*b]));
        }
        assert_eq!(got, vec![line.into_bytes()]);
    }

    #[test]
    fn never_panics_on_random_bytes() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let alphabet = b"$*,.-0123456789ABCDEFSAFEOPNCLT\r\n\xff";
        let mut s = LineSplitter::new();
        for _ in 0..5000 {
            let n = rng.random_range(0..40);
            let chunk: Vec<u8> = (0..n).map(|_| alphabet[rng.random_range(0..alphabet.len())]).collect();
            for l in s.feed(&chunk) {
                let _ = parse_message(&l);
                let _ = parse_request(&l);
            }
        }
    }
}

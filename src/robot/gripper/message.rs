//! The gripper protocol's messages: the grasp states ([`GraspState`]), the host's commands
//! ([`GripperRequest`]) and the board's lines ([`GripperMessage`]) with their bodies, and the parsing
//! of a framed line into either ([`parse_message`], [`parse_request`]).

use super::framing::{frame_line, unframe};
use super::PROTO;
use crate::robot::error::{Result, RobotError};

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

#[cfg(test)]
mod tests {
    use super::super::{checksum, LineSplitter};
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

//! The gripper protocol's lines: `$BODY*HH\n` with the XOR checksum ([`checksum`], [`frame_line`],
//! [`unframe`]), and the splitting of a byte stream into lines of at most [`MAX_LINE`] bytes
//! ([`LineSplitter`]).

use super::{MAX_LINE, PROTO};
use crate::robot::error::{Result, RobotError};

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

#[cfg(test)]
mod tests {
    use super::*;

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
}

//! A line-based pose feed for trackers other than OptiTrack: read from stdin or a file (or a FIFO).
//!
//! # Format
//!
//! One pose per line, fields separated by spaces or tabs:
//!
//! ```text
//! # t        body  x      y      theta
//! 12.500     1     4.50   5.50   3.20
//! 12.500     2     2.00   4.00   0.70
//! ```
//!
//! `t` is the tracker's time (s), `body` the rigid-body id (the robot file maps ids to robot and
//! object: `tracker.natnet.robot_body` / `object_body`), `x y` metres and `theta` radians in the
//! world frame. Blank lines and lines starting with `#` are skipped. Every number must be finite,
//! the id an integer; a bad line is counted and reported, never a panic, and lines longer than
//! [`MAX_LINE`] bytes are dropped.
//!
//! ```
//! use pamkit::robot::pose_feed::parse_line;
//! let p = parse_line("12.5 1 4.5 5.5 3.2").unwrap().unwrap();
//! assert_eq!((p.body, p.x), (1, 4.5));
//! assert!(parse_line("# comment").unwrap().is_none());
//! assert!(parse_line("12.5 1 4.5 nan 3.2").is_err());
//! ```

use std::collections::HashMap;
use std::io::{BufRead, BufReader, Read};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::time::Instant;

use super::error::{Result, RobotError};

/// Longest line accepted (bytes).
pub const MAX_LINE: usize = 256;

/// One pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSample {
    /// Tracker time (s).
    pub t: f64,
    /// Rigid-body id.
    pub body: i32,
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// Heading (rad).
    pub theta: f64,
}

/// Parse one line: `Ok(None)` for a blank or comment line.
pub fn parse_line(line: &str) -> std::result::Result<Option<PoseSample>, String> {
    let l = line.trim();
    if l.is_empty() || l.starts_with('#') {
        return Ok(None);
    }
    let f: Vec<&str> = l.split_whitespace().collect();
    if f.len() != 5 {
        return Err(format!("expected 5 fields `t body x y theta`, got {}", f.len()));
    }
    let num = |i: usize, name: &str| -> std::result::Result<f64, String> {
        match f[i].parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("`{name}` = `{}` is not a finite number", f[i])),
        }
    };
    let body = f[1]
        .parse::<i32>()
        .map_err(|_| format!("`body` = `{}` is not an integer id", f[1]))?;
    Ok(Some(PoseSample {
        t: num(0, "t")?,
        body,
        x: num(2, "x")?,
        y: num(3, "y")?,
        theta: num(4, "theta")?,
    }))
}

enum Msg {
    Pose(PoseSample, Instant),
    Bad(usize, String),
    End(Option<String>),
}

/// A pose feed read on its own thread; [`PoseFeed::poll`] takes in what arrived.
pub struct PoseFeed {
    rx: Receiver<Msg>,
    latest: HashMap<i32, (PoseSample, Instant)>,
    /// Lines rejected so far.
    pub bad_lines: u64,
    /// The last rejection: line number and reason.
    pub last_error: Option<(usize, String)>,
    /// Set once the source ends (EOF or a read error, with its message).
    pub ended: Option<Option<String>>,
}

impl std::fmt::Debug for PoseFeed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PoseFeed").field("bodies", &self.latest.len()).finish()
    }
}

impl PoseFeed {
    /// Read poses from any byte source (stdin, a file, a pipe, a socket).
    pub fn from_reader(reader: impl Read + Send + 'static) -> Self {
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(reader);
            let mut buf = Vec::new();
            let mut lineno = 0usize;
            loop {
                buf.clear();
                let mut limited = (&mut r).take(MAX_LINE as u64 + 1);
                match limited.read_until(b'\n', &mut buf) {
                    Ok(0) => {
                        let _ = tx.send(Msg::End(None));
                        return;
                    }
                    Ok(_) => {}
                    Err(e) => {
                        let _ = tx.send(Msg::End(Some(e.to_string())));
                        return;
                    }
                }
                lineno += 1;
                if buf.len() > MAX_LINE && buf.last() != Some(&b'\n') {
                    // drop the rest of the overlong line
                    let mut sink = Vec::new();
                    let _ = (&mut r).take(1 << 20).read_until(b'\n', &mut sink);
                    let _ = tx.send(Msg::Bad(lineno, format!("line longer than {MAX_LINE} bytes")));
                    continue;
                }
                let msg = match std::str::from_utf8(&buf) {
                    Err(_) => Msg::Bad(lineno, "not UTF-8".into()),
                    Ok(s) => match parse_line(s) {
                        Ok(Some(p)) => Msg::Pose(p, Instant::now()),
                        Ok(None) => continue,
                        Err(e) => Msg::Bad(lineno, e),
                    },
                };
                if tx.send(msg).is_err() {
                    return;
                }
            }
        });
        Self {
            rx,
            latest: HashMap::new(),
            bad_lines: 0,
            last_error: None,
            ended: None,
        }
    }

    /// Read poses from a file path, or from stdin for `-`.
    pub fn open(path: &str) -> Result<Self> {
        if path == "-" {
            return Ok(Self::from_reader(std::io::stdin()));
        }
        let f = std::fs::File::open(path).map_err(|e| RobotError::io("open pose feed", path, e))?;
        Ok(Self::from_reader(f))
    }

    /// Take in everything that arrived; returns the new poses in order.
    pub fn poll(&mut self) -> Vec<PoseSample> {
        let mut out = Vec::new();
        loop {
            match self.rx.try_recv() {
                Ok(Msg::Pose(p, at)) => {
                    self.latest.insert(p.body, (p, at));
                    out.push(p);
                }
                Ok(Msg::Bad(line, why)) => {
                    self.bad_lines += 1;
                    self.last_error = Some((line, why));
                }
                Ok(Msg::End(e)) => self.ended = Some(e),
                Err(TryRecvError::Empty) | Err(TryRecvError::Disconnected) => break,
            }
        }
        out
    }

    /// The latest pose of a body and when it arrived.
    pub fn latest(&self, body: i32) -> Option<(PoseSample, Instant)> {
        self.latest.get(&body).copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn parses_and_rejects() {
        let p = parse_line("  12.5\t2  -1e-3 4 0.7 \r\n").unwrap().unwrap();
        assert_eq!(
            p,
            PoseSample {
                t: 12.5,
                body: 2,
                x: -1e-3,
                y: 4.0,
                theta: 0.7
            }
        );
        assert!(parse_line("").unwrap().is_none());
        assert!(parse_line("   # x").unwrap().is_none());
        for bad in [
            "1 2 3 4",
            "1 2 3 4 5 6",
            "1 b 3 4 5",
            "1 2.5 3 4 5",
            "1 2 3 4 inf",
            "x 1 2 3 4",
            "1 99999999999 0 0 0",
        ] {
            assert!(parse_line(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn feed_from_a_reader() {
        let mut text = String::from("# header\n1.0 1 0 0 0\n1.0 2 1 1 0\ngarbage here\n");
        text.push_str(&"9".repeat(1000));
        text.push_str("\n\u{0}\u{ff}\n2.0 1 0.5 0 0.1\n");
        let mut bytes = text.into_bytes();
        bytes.extend([0xFF, 0xFE, b'\n']);
        let mut feed = PoseFeed::from_reader(std::io::Cursor::new(bytes));
        let end = Instant::now() + Duration::from_secs(5);
        let mut got = Vec::new();
        while feed.ended.is_none() && Instant::now() < end {
            got.extend(feed.poll());
            std::thread::sleep(Duration::from_millis(1));
        }
        got.extend(feed.poll());
        assert_eq!(got.len(), 3);
        assert_eq!(feed.latest(1).unwrap().0.x, 0.5);
        assert_eq!(feed.latest(2).unwrap().0.x, 1.0);
        assert!(feed.latest(3).is_none());
        assert_eq!(feed.bad_lines, 4, "{:?}", feed.last_error);
        assert_eq!(feed.ended, Some(None));
    }

    #[test]
    fn never_panics_on_random_lines() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let alphabet: Vec<char> = "0123456789 .-+eE#\tnaifINF\u{e9}x".chars().collect();
        for _ in 0..20000 {
            let n = rng.random_range(0..40);
            let s: String = (0..n).map(|_| alphabet[rng.random_range(0..alphabet.len())]).collect();
            if let Ok(Some(p)) = parse_line(&s) {
                assert!(p.x.is_finite() && p.y.is_finite() && p.theta.is_finite() && p.t.is_finite());
            }
        }
    }
}

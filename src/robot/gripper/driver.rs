//! The host side of the gripper board, [`GripperDriver`]: opening its port (from the robot file or by
//! name), sending commands, reading and parsing the board's lines, keeping the latest force, grasp
//! state and aperture, and counting good, bad and lost lines ([`GripperStats`]).

use std::io::{Read, Write};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serialport::{ClearBuffer, SerialPort};

use super::framing::LineSplitter;
use super::message::{parse_message, GraspState, GripperMessage, GripperRequest};
use crate::describe::RobotFile;
use crate::robot::error::{Result, RobotError};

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

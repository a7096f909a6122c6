//! The Create 2 driver over a serial port, [`Create2Driver`]: the connect sequence, writing commands,
//! reading and parsing stream frames, the link watchdog and reconnects, and the faults it latches
//! (see the module doc of [`super`]).

use std::io::{Read, Write};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serialport::{ClearBuffer, SerialPort};

use super::config::{Create2Config, FLUSH_LEN};
use super::{BaseDriver, BaseState, LinkState};
use crate::robot::clock::Clock;
use crate::robot::create2::mode::{Mode, ModeReport, ModeTracker};
use crate::robot::create2::odometry::Odometry;
use crate::robot::create2::oi::{packet, Command};
use crate::robot::create2::stream::StreamParser;
use crate::robot::error::{Result, RobotError};
use crate::robot::safety::StopReason;

/// The Create 2 driver over a serial port.
pub struct Create2Driver {
    cfg: Create2Config,
    port: Option<Box<dyn SerialPort>>,
    parser: StreamParser,
    tracker: ModeTracker,
    odometry: Odometry,
    state: BaseState,
    opened_at: Instant,
    last_attempt: Instant,
    buf: Vec<u8>,
    sent: Vec<(Instant, Command)>,
    clock: Clock,
    written: Option<Arc<AtomicU64>>,
}

impl std::fmt::Debug for Create2Driver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Create2Driver")
            .field("port", &self.cfg.port)
            .field("state", &self.state)
            .finish()
    }
}

impl Create2Driver {
    /// Open the port and start the robot (flush, Start, Safe or Full, Stream).
    pub fn open(cfg: Create2Config) -> Result<Self> {
        cfg.check()?;
        let now = Instant::now();
        let mut d = Self {
            parser: StreamParser::expecting(&cfg.stream_ids),
            odometry: Odometry::new(cfg.wheel_diameter, cfg.counts_per_rev, cfg.wheel_base),
            cfg,
            port: None,
            tracker: ModeTracker::new(),
            state: BaseState::default(),
            opened_at: now,
            last_attempt: now,
            buf: vec![0; 1024],
            sent: Vec::new(),
            clock: Clock::Real,
            written: None,
        };
        d.connect()?;
        Ok(d)
    }

    /// Time the link watchdog and the stamps by `clock` from now on (a simulated one for an emulated
    /// rig, see [`crate::robot::clock`]); the silence before the first frame counts from here.
    pub fn set_clock(&mut self, clock: Clock) {
        self.opened_at = clock.now();
        self.last_attempt = self.opened_at;
        self.state.last_frame = None;
        self.clock = clock;
    }

    /// Count every byte written from now on in `counter` (an emulator on a simulated clock reads
    /// until it has them all: [`crate::robot::pty::PtyPair::read_sent`]).
    pub fn count_writes(&mut self, counter: Arc<AtomicU64>) {
        self.written = Some(counter);
    }

    /// The settings.
    pub fn config(&self) -> &Create2Config {
        &self.cfg
    }

    /// Commands written so far, with the time each write finished (bounded to the last 4096).
    pub fn sent(&self) -> &[(Instant, Command)] {
        &self.sent
    }

    /// The mode tracker (expected mode, one-high firmware).
    pub fn mode_tracker(&self) -> &ModeTracker {
        &self.tracker
    }

    fn connect(&mut self) -> Result<()> {
        self.last_attempt = self.clock.now();
        let mut port = serialport::new(self.cfg.port.clone(), self.cfg.baud)
            .timeout(Duration::from_millis(50))
            .exclusive(false)
            .open()
            .map_err(|source| RobotError::Open {
                port: self.cfg.port.clone(),
                baud: self.cfg.baud,
                source,
            })?;
        if self.cfg.wake_pulse {
            // fails on a pseudo-terminal ("Not a typewriter"): optional by design
            let _ = port.write_request_to_send(false);
            std::thread::sleep(Duration::from_millis(100));
            let _ = port.write_request_to_send(true);
        }
        let _ = port.clear(ClearBuffer::All);
        self.port = Some(port);
        self.parser.reset();
        self.odometry.reset_reference();
        self.tracker = ModeTracker::new();
        self.state.link = LinkState::Connecting;
        self.state.last_frame = None;
        self.opened_at = self.clock.now();
        self.write_bytes(&[0u8; FLUSH_LEN], "flush")?;
        self.send_now(&Command::stop_wheels())?;
        self.send_now(&Command::Start)?;
        std::thread::sleep(self.cfg.settle);
        self.send_now(&self.cfg.mode_command())?;
        std::thread::sleep(self.cfg.settle);
        self.send_now(&Command::Stream(self.cfg.stream_ids.clone()))?;
        Ok(())
    }

    fn write_bytes(&mut self, bytes: &[u8], what: &str) -> Result<()> {
        let Some(port) = self.port.as_mut() else {
            return Err(RobotError::LinkLost {
                port: self.cfg.port.clone(),
                reason: "not connected".into(),
            });
        };
        match port.write_all(bytes).and_then(|_| port.flush()) {
            Ok(()) => {
                if let Some(w) = &self.written {
                    w.fetch_add(bytes.len() as u64, Ordering::SeqCst);
                }
                Ok(())
            }
            Err(e) => {
                let reason = format!("write {what}: {e}");
                self.lose_link(reason.clone());
                Err(RobotError::io(what, self.cfg.port.clone(), e))
            }
        }
    }

    fn send_now(&mut self, cmd: &Command) -> Result<()> {
        self.write_bytes(&cmd.encode(), &format!("{cmd:?}"))?;
        self.tracker.commanded(cmd);
        if self.sent.len() >= 4096 {
            self.sent.drain(..1024);
        }
        self.sent.push((self.clock.now(), cmd.clone()));
        Ok(())
    }

    fn lose_link(&mut self, reason: String) {
        self.port = None;
        if !matches!(self.state.link, LinkState::Lost(_)) {
            self.state.link = LinkState::Lost(reason.clone());
            if self.state.fault.is_none() {
                self.state.fault = Some(StopReason::LinkLost { reason });
            }
        }
    }

    /// Whether motion would be sent now: link up, mode as commanded, nothing latched.
    pub fn ready(&self) -> bool {
        self.state.fault.is_none()
            && self.state.link == LinkState::Up
            && self.tracker.settled()
            && self.state.mode.is_some_and(Mode::drives)
    }

    /// Send one command. Motion commands are refused unless [`Create2Driver::ready`]; stops always go.
    pub fn send(&mut self, cmd: &Command) -> Result<()> {
        if cmd.is_motion() && !self.ready() {
            return Err(RobotError::Latched {
                fault: match &self.state.fault {
                    Some(f) => f.to_string(),
                    None => format!(
                        "base not ready (link {:?}, mode {:?})",
                        self.state.link, self.state.mode
                    ),
                },
            });
        }
        self.send_now(cmd)
    }

    fn trip(&mut self, reason: StopReason) {
        if self.state.fault.is_none() {
            self.state.fault = Some(reason);
        }
        self.state.commanded = [0.0; 2];
        if self.port.is_some() {
            let _ = self.send_now(&Command::stop_wheels());
        }
    }

    fn read_available(&mut self) -> Result<()> {
        loop {
            let Some(port) = self.port.as_mut() else { return Ok(()) };
            let avail = match port.bytes_to_read() {
                Ok(n) => n as usize,
                Err(e) => {
                    self.lose_link(format!("I/O error: {e}"));
                    return Ok(());
                }
            };
            if avail == 0 {
                return Ok(());
            }
            let want = avail.min(self.buf.len());
            match port.read(&mut self.buf[..want]) {
                Ok(0) => {
                    self.lose_link("end of file".into());
                    return Ok(());
                }
                Ok(n) => {
                    let bytes = self.buf[..n].to_vec();
                    self.ingest(&bytes);
                }
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => return Ok(()),
                Err(e) => {
                    self.lose_link(format!("I/O error: {e}"));
                    return Ok(());
                }
            }
        }
    }

    fn ingest(&mut self, bytes: &[u8]) {
        for frame in self.parser.feed(bytes) {
            frame.apply(&mut self.state.sensors);
            self.state.last_frame = Some(self.clock.now());
            if self.state.link != LinkState::Up {
                self.state.link = LinkState::Up;
            }
            let s = &self.state.sensors;
            if frame.packets.iter().any(|(id, _)| *id == packet::LEFT_ENCODER) {
                let (l, r) = (s.left_encoder(), s.right_encoder());
                self.odometry.update(l, r);
                self.state.odometry = self.odometry.pose;
            }
            if frame.packets.iter().any(|(id, _)| *id == packet::OI_MODE) {
                match self.tracker.report(s.oi_mode_raw()) {
                    ModeReport::AsExpected(m) => self.state.mode = Some(m),
                    ModeReport::FellBack { actual, .. } => {
                        self.state.mode = Some(actual);
                        self.trip(StopReason::FellBack { mode: actual });
                    }
                    ModeReport::Unexpected { .. } => self.state.mode = self.tracker.last,
                }
            }
            let s = &self.state.sensors;
            let hazard = if s.any_wheel_drop() {
                Some(StopReason::WheelDrop {
                    left: s.wheel_drop_left(),
                    right: s.wheel_drop_right(),
                })
            } else if s.any_cliff() {
                Some(StopReason::Cliff { cliffs: s.cliffs() })
            } else if s.any_bump() {
                Some(StopReason::Bump {
                    left: s.bump_left(),
                    right: s.bump_right(),
                })
            } else {
                None
            };
            if let Some(h) = hazard {
                if self.state.fault.is_none() {
                    self.trip(h);
                }
            }
        }
        self.state.stream = self.parser.stats();
    }

    fn hazard_present(&self) -> Option<String> {
        let s = &self.state.sensors;
        if s.any_wheel_drop() {
            Some("a wheel is dropped".into())
        } else if s.any_cliff() {
            Some("a cliff sensor is on".into())
        } else if s.any_bump() {
            Some("a bumper is pressed".into())
        } else {
            None
        }
    }
}

impl BaseDriver for Create2Driver {
    fn drive(&mut self, left: f64, right: f64) -> Result<()> {
        let lim = self.cfg.max_wheel_speed;
        let mm = |v: f64| (v.clamp(-lim, lim) * 1000.0).round() as i32;
        let (l, r) = if left.is_finite() && right.is_finite() {
            (mm(left), mm(right))
        } else {
            (0, 0)
        };
        let cmd = Command::drive_direct(r, l);
        self.send(&cmd)?;
        self.state.commanded = [l as f64 / 1000.0, r as f64 / 1000.0];
        Ok(())
    }

    fn stop(&mut self) -> Result<()> {
        self.state.commanded = [0.0; 2];
        self.send_now(&Command::stop_wheels())
    }

    fn poll(&mut self) -> Result<()> {
        let now = self.clock.now();
        if self.port.is_none() {
            if now.duration_since(self.last_attempt) >= self.cfg.reconnect_every && self.connect().is_ok() {
                self.state.reconnects += 1;
            }
            return Ok(());
        }
        self.read_available()?;
        let since = self.state.last_frame.unwrap_or(self.opened_at);
        let silent = now.duration_since(since);
        if self.port.is_some() && silent > self.cfg.link_timeout {
            self.trip(StopReason::LinkLost {
                reason: format!("no stream frame for {} ms", silent.as_millis()),
            });
            self.lose_link(format!("no stream frame for {} ms", silent.as_millis()));
        }
        // while latched the stop is written again every RESEND_STOP, so a stop lost on a flaky
        // link (or eaten by a half-received command) cannot leave the wheels turning
        if self.state.fault.is_some() && self.port.is_some() {
            let stop = Command::stop_wheels();
            let last = self.sent.iter().rev().find(|(_, c)| *c == stop).map(|(t, _)| *t);
            if last.is_none_or(|t| now.duration_since(t) >= crate::robot::safety::RESEND_STOP) {
                self.send_now(&stop)?;
            }
        }
        Ok(())
    }

    fn state(&self) -> &BaseState {
        &self.state
    }

    fn latch(&mut self, reason: StopReason) -> Result<()> {
        self.trip(reason);
        if self.port.is_some() {
            Ok(())
        } else {
            Err(RobotError::LinkLost {
                port: self.cfg.port.clone(),
                reason: "stop could not be sent".into(),
            })
        }
    }

    fn rearm(&mut self) -> Result<()> {
        let Some(fault) = self.state.fault.clone() else {
            return Ok(());
        };
        let refuse = |why: String| RobotError::Latched {
            fault: format!("{fault}; cannot re-arm: {why}"),
        };
        if self.port.is_none() || self.state.link != LinkState::Up {
            return Err(refuse(format!("link is {:?}", self.state.link)));
        }
        if let Some(h) = self.hazard_present() {
            return Err(refuse(h));
        }
        self.state.fault = None;
        if !self.state.mode.is_some_and(Mode::drives)
            || self.tracker.expected() != self.tracker.last.unwrap_or(Mode::Off)
        {
            let m = self.cfg.mode_command();
            self.send_now(&m)?;
        }
        Ok(())
    }

    fn shutdown(&mut self) -> Result<()> {
        if self.state.fault.is_none() {
            self.state.fault = Some(StopReason::StopRequested);
        }
        self.state.commanded = [0.0; 2];
        self.send_now(&Command::stop_wheels())?;
        self.send_now(&Command::Start)
    }
}

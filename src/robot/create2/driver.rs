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

use std::io::{Read, Write};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serialport::{ClearBuffer, SerialPort};

use super::mode::{Mode, ModeReport, ModeTracker};
use super::odometry::Odometry;
use super::oi::{packet, Command, Sensors};
use super::stream::{frame_size, StreamParser, StreamStats};
use crate::describe::{Base, OiMode, RobotFile};
use crate::robot::clock::Clock;
use crate::robot::error::{Result, RobotError};
use crate::robot::safety::StopReason;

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

    fn mode_command(&self) -> Command {
        match self.mode {
            OiMode::Safe => Command::Safe,
            OiMode::Full => Command::Full,
        }
    }

    fn check(&self) -> Result<()> {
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

/// A simulated differential-drive base with the same latching behaviour (no serial port).
#[derive(Debug, Clone)]
pub struct SimBase {
    state: BaseState,
    wheel_base: f64,
    max_wheel_speed: f64,
    pose: [f64; 3],
    last: Instant,
    passive: bool,
}

impl SimBase {
    /// A simulated base at `pose` with the given wheel base and top wheel speed.
    pub fn new(pose: [f64; 3], wheel_base: f64, max_wheel_speed: f64) -> Self {
        let state = BaseState {
            link: LinkState::Up,
            mode: Some(Mode::Safe),
            last_frame: Some(Instant::now()),
            odometry: pose,
            ..BaseState::default()
        };
        Self {
            state,
            wheel_base,
            max_wheel_speed,
            pose,
            last: Instant::now(),
            passive: false,
        }
    }

    /// The true pose.
    pub fn pose(&self) -> [f64; 3] {
        self.pose
    }

    /// Whether it was left passive by [`BaseDriver::shutdown`].
    pub fn is_passive(&self) -> bool {
        self.passive
    }

    /// Press or release the bumpers (a test hook).
    pub fn set_bump(&mut self, left: bool, right: bool) {
        let v = (self.state.sensors.get(7) & !3) | u16::from(right) | (u16::from(left) << 1);
        self.state.sensors.set(7, v);
    }
}

impl BaseDriver for SimBase {
    fn drive(&mut self, left: f64, right: f64) -> Result<()> {
        if let Some(f) = &self.state.fault {
            return Err(RobotError::Latched { fault: f.to_string() });
        }
        let lim = self.max_wheel_speed;
        let c = |v: f64| if v.is_finite() { v.clamp(-lim, lim) } else { 0.0 };
        self.state.commanded = [c(left), c(right)];
        self.passive = false;
        Ok(())
    }

    fn stop(&mut self) -> Result<()> {
        self.state.commanded = [0.0; 2];
        Ok(())
    }

    fn poll(&mut self) -> Result<()> {
        let now = Instant::now();
        let dt = now.duration_since(self.last).as_secs_f64();
        self.last = now;
        let [l, r] = self.state.commanded;
        let mut o = Odometry::new(1.0, 1.0, self.wheel_base);
        o.pose = self.pose;
        o.integrate(l * dt, r * dt);
        self.pose = o.pose;
        self.state.odometry = o.pose;
        self.state.last_frame = Some(now);
        if self.state.fault.is_none() && self.state.sensors.any_bump() {
            let s = &self.state.sensors;
            let reason = StopReason::Bump {
                left: s.bump_left(),
                right: s.bump_right(),
            };
            self.latch(reason)?;
        }
        Ok(())
    }

    fn state(&self) -> &BaseState {
        &self.state
    }

    fn latch(&mut self, reason: StopReason) -> Result<()> {
        if self.state.fault.is_none() {
            self.state.fault = Some(reason);
        }
        self.state.commanded = [0.0; 2];
        Ok(())
    }

    fn rearm(&mut self) -> Result<()> {
        if self.state.sensors.any_bump() {
            return Err(RobotError::Latched {
                fault: "cannot re-arm: a bumper is pressed".into(),
            });
        }
        self.state.fault = None;
        Ok(())
    }

    fn shutdown(&mut self) -> Result<()> {
        self.latch(StopReason::StopRequested)?;
        self.passive = true;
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

    #[test]
    fn sim_base_latches_on_bump_until_rearmed() {
        let mut b = SimBase::new([0.0; 3], 0.235, 0.5);
        b.drive(0.2, 0.2).unwrap();
        std::thread::sleep(Duration::from_millis(20));
        b.poll().unwrap();
        assert!(b.pose()[0] > 0.0);
        b.set_bump(true, false);
        b.poll().unwrap();
        assert!(matches!(
            b.state().fault,
            Some(StopReason::Bump {
                left: true,
                right: false
            })
        ));
        assert_eq!(b.state().commanded, [0.0, 0.0]);
        assert!(b.drive(0.1, 0.1).is_err());
        assert!(b.rearm().is_err());
        b.set_bump(false, false);
        b.rearm().unwrap();
        b.drive(0.1, 0.1).unwrap();
        b.shutdown().unwrap();
        assert!(b.is_passive() && b.state().commanded == [0.0, 0.0]);
    }
}

//! A Create 2 emulator on a real pseudo-terminal: a client (this crate's driver, pycreate2, anything)
//! opens [`Create2Emulator::path`] and talks the Open Interface to it.
//!
//! It keeps the OI mode machine ([`Mode`]), executes Drive, Drive Direct and Drive PWM (in Safe and
//! Full) on a differential-drive model with wrapping encoders, presses its bumpers against scene
//! obstacles and walls (and stops moving into them, while the encoders go on counting in the commanded
//! direction, as on the real robot), answers Sensors (any packet or group, group 100 = 80 bytes) and
//! Query List, sends stream frames every 15 ms, and injects [`Fault`]s on request. A stream asking for
//! more than the byte budget of 15 ms is sent corrupted, as on the real robot.
//!
//! Every command received is logged with its arrival time ([`Create2Emulator::received`]), which is
//! how tests measure when a stop reached the wire.
//!
//! This file holds the settings ([`EmulatorConfig`]), what the emulated robot is doing
//! ([`EmulatorState`]) and the handle ([`Create2Emulator`]: spawn, inject, wait); the faults
//! ([`Fault`]) are in the child module `fault`, the handling of each command received in `command`,
//! the robot's motion, bumpers and sensor readings in `model`, and the emulator thread's loop (reading,
//! stepping, the stream frames and their corruption) in `thread`.

mod command;
mod fault;
mod model;
mod thread;

use std::sync::Arc;
use std::time::{Duration, Instant};

use super::mode::Mode;
use super::oi::Command;
use crate::describe::SceneDesc;
use crate::robot::clock::{rank, SimClock};
use crate::robot::emulator_handle::EmulatorHandle;
use crate::robot::error::Result;
use crate::robot::pty::{ClientBytes, PtyPair};

pub use fault::Fault;

/// Stream period.
pub const STREAM_PERIOD: Duration = Duration::from_millis(15);

/// Emulator settings.
#[derive(Debug, Clone)]
pub struct EmulatorConfig {
    /// Obstacles and walls to bump into.
    pub scene: Option<SceneDesc>,
    /// Start pose `[x, y, heading]`.
    pub start: [f64; 3],
    /// Footprint radius (m).
    pub radius: f64,
    /// Wheel base (m).
    pub wheel_base: f64,
    /// Wheel diameter (m).
    pub wheel_diameter: f64,
    /// Encoder counts per wheel turn.
    pub counts_per_rev: f64,
    /// Baud rate the byte budget is reckoned at.
    pub baud: u32,
    /// Report the mode one too high from the start.
    pub mode_one_high: bool,
    /// Random seed of the fault injector.
    pub seed: u64,
    /// Run on this simulated clock instead of the wall clock (see [`crate::robot::clock`]).
    pub sim_clock: Option<Arc<SimClock>>,
}

impl Default for EmulatorConfig {
    fn default() -> Self {
        Self {
            scene: None,
            start: [0.0; 3],
            radius: 0.17,
            wheel_base: 0.235,
            wheel_diameter: 0.072,
            counts_per_rev: 508.8,
            baud: 115_200,
            mode_one_high: false,
            seed: 1,
            sim_clock: None,
        }
    }
}

impl EmulatorConfig {
    /// Start at the scene's robot start, bumping into its obstacles.
    pub fn with_scene(scene: SceneDesc) -> Self {
        Self {
            start: scene.file.robot.start,
            scene: Some(scene),
            ..Self::default()
        }
    }
}

/// What the emulated robot is doing (shared with the handle).
#[derive(Debug, Clone)]
pub struct EmulatorState {
    /// OI mode.
    pub mode: Mode,
    /// True pose `[x, y, heading]`.
    pub pose: [f64; 3],
    /// Wheel speeds being executed `[left, right]` (m/s).
    pub wheels: [f64; 2],
    /// Encoder counts (unwrapped) `[left, right]`.
    pub encoders: [f64; 2],
    /// Packets being streamed (empty: none).
    pub stream: Vec<u8>,
    /// Stream paused.
    pub paused: bool,
    /// Frames sent.
    pub frames_sent: u64,
    /// Bumpers pressed by obstacles `[left, right]`.
    pub contact: [bool; 2],
    /// Commands received with their arrival time.
    pub received: Vec<(Instant, Command)>,
    /// The counts of the client's bytes (a driver on a simulated clock counts its writes here).
    pub client_bytes: ClientBytes,
    mode_one_high: bool,
    bit_flips: u32,
    drop_bytes: u32,
    ascii_lines: u32,
    silent_until: Option<Instant>,
    bump_until: Option<(Instant, bool, bool)>,
    cliff_until: Option<Instant>,
    drop_until: Option<Instant>,
    charger_until: Option<Instant>,
    requested: [i16; 2],
}

/// A running emulator; dropping it stops the thread and closes the pseudo-terminal.
pub type Create2Emulator = EmulatorHandle<EmulatorState>;

impl EmulatorHandle<EmulatorState> {
    /// Open a pseudo-terminal pair and start emulating in Off mode.
    pub fn spawn(cfg: EmulatorConfig) -> Result<Self> {
        // on a simulated clock the emulator reads what is there and waits for the clock instead
        let part = cfg.sim_clock.as_ref().map(|c| c.participant(rank::BASE));
        let pty = PtyPair::open(if part.is_some() {
            Duration::ZERO
        } else {
            Duration::from_millis(2)
        })?;
        let path = pty.path().to_string();
        let state = EmulatorState {
            mode: Mode::Off,
            pose: cfg.start,
            wheels: [0.0; 2],
            encoders: [0.0; 2],
            stream: Vec::new(),
            paused: false,
            frames_sent: 0,
            contact: [false; 2],
            received: Vec::new(),
            client_bytes: pty.client_bytes(),
            mode_one_high: cfg.mode_one_high,
            bit_flips: 0,
            drop_bytes: 0,
            ascii_lines: 0,
            silent_until: None,
            bump_until: None,
            cliff_until: None,
            drop_until: None,
            charger_until: None,
            requested: [0; 2],
        };
        EmulatorHandle::start("create2-emulator", path, state, move |s2, st2| {
            thread::run(pty, cfg, part, s2, st2)
        })
    }

    /// The OI mode.
    pub fn mode(&self) -> Mode {
        self.lock().mode
    }

    /// Wheel speeds being executed `[left, right]` (m/s).
    pub fn wheels(&self) -> [f64; 2] {
        self.lock().wheels
    }

    /// Commands received so far, with arrival times.
    pub fn received(&self) -> Vec<(Instant, Command)> {
        self.lock().received.clone()
    }

    /// Inject a fault now.
    pub fn inject(&self, fault: Fault) {
        let mut s = self.lock();
        let now = Instant::now();
        match fault {
            Fault::BitFlips { frames } => s.bit_flips += frames,
            Fault::DropBytes { frames } => s.drop_bytes += frames,
            Fault::AsciiNoise { lines } => s.ascii_lines += lines,
            Fault::LinkLoss { duration } => s.silent_until = Some(now + duration),
            Fault::FallToPassive => fall_back(&mut s),
            Fault::ModeOneHigh(on) => s.mode_one_high = on,
            Fault::Bump { left, right, duration } => s.bump_until = Some((now + duration, left, right)),
            Fault::Cliff { duration } => s.cliff_until = Some(now + duration),
            Fault::WheelDrop { duration } => s.drop_until = Some(now + duration),
            Fault::Charger { duration } => {
                s.charger_until = Some(now + duration);
                s.ascii_lines += 3;
            }
        }
    }

    /// Wait (at most `timeout`) for a received command matching `pred` that arrived at or after `since`.
    pub fn wait_for(
        &self,
        since: Instant,
        timeout: Duration,
        pred: impl Fn(&Command) -> bool,
    ) -> Option<(Instant, Command)> {
        let end = Instant::now() + timeout;
        loop {
            if let Some(hit) = self
                .lock()
                .received
                .iter()
                .find(|(t, c)| *t >= since && pred(c))
                .cloned()
            {
                return Some(hit);
            }
            if Instant::now() >= end {
                return None;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

fn fall_back(s: &mut EmulatorState) {
    if s.mode.drives() {
        s.mode = Mode::Passive;
    }
    s.wheels = [0.0; 2];
    s.requested = [0; 2];
}

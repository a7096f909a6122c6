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

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use super::mode::Mode;
use super::odometry::Odometry;
use super::oi::{packet_len, Command, CommandDecoder, Radius, Sensors};
use super::stream::{encode_frame, frame_size};
use crate::describe::SceneDesc;
use crate::robot::clock::{rank, Participant, SimClock};
use crate::robot::emulator_handle::EmulatorHandle;
use crate::robot::error::Result;
use crate::robot::pty::{ClientBytes, PtyPair};

/// Stream period.
pub const STREAM_PERIOD: Duration = Duration::from_millis(15);

/// A fault to inject.
#[derive(Debug, Clone, PartialEq)]
pub enum Fault {
    /// Flip one random bit in each of the next `frames` stream frames.
    BitFlips {
        /// How many frames.
        frames: u32,
    },
    /// Drop one random byte from each of the next `frames` stream frames.
    DropBytes {
        /// How many frames.
        frames: u32,
    },
    /// Print `lines` ASCII status lines between frames, as a charging robot does.
    AsciiNoise {
        /// How many lines.
        lines: u32,
    },
    /// Go silent for `duration`: nothing sent, everything received discarded (a pulled cable).
    LinkLoss {
        /// How long.
        duration: Duration,
    },
    /// Fall back to Passive (motors stop) as Safe mode does on a cliff, wheel drop or charger.
    FallToPassive,
    /// Report the mode one too high (on) or correctly (off), like some firmware.
    ModeOneHigh(bool),
    /// Press the bumpers (left, right) for `duration`.
    Bump {
        /// Left.
        left: bool,
        /// Right.
        right: bool,
        /// How long.
        duration: Duration,
    },
    /// A cliff under the front left sensor for `duration` (Safe mode falls back if driving forward).
    Cliff {
        /// How long.
        duration: Duration,
    },
    /// Both wheels dropped for `duration` (Safe mode falls back).
    WheelDrop {
        /// How long.
        duration: Duration,
    },
    /// The charger connected (home base) for `duration` (Safe mode falls back; ASCII status lines).
    Charger {
        /// How long.
        duration: Duration,
    },
}

impl Fault {
    /// Parse a CLI name: `bit-flips`, `drop-bytes`, `ascii-noise`, `link-loss`, `passive`, `one-high`,
    /// `bump`, `cliff`, `wheel-drop`.
    pub fn from_name(name: &str) -> Option<Fault> {
        let short = Duration::from_millis(500);
        Some(match name {
            "bit-flips" => Fault::BitFlips { frames: 5 },
            "drop-bytes" => Fault::DropBytes { frames: 5 },
            "ascii-noise" => Fault::AsciiNoise { lines: 5 },
            "link-loss" => Fault::LinkLoss {
                duration: Duration::from_secs(1),
            },
            "passive" => Fault::FallToPassive,
            "one-high" => Fault::ModeOneHigh(true),
            "bump" => Fault::Bump {
                left: true,
                right: true,
                duration: short,
            },
            "cliff" => Fault::Cliff { duration: short },
            "wheel-drop" => Fault::WheelDrop { duration: short },
            "charger" => Fault::Charger { duration: short },
            _ => return None,
        })
    }

    /// The CLI names [`Fault::from_name`] knows.
    pub const NAMES: [&'static str; 10] = [
        "bit-flips",
        "drop-bytes",
        "ascii-noise",
        "link-loss",
        "passive",
        "one-high",
        "bump",
        "cliff",
        "wheel-drop",
        "charger",
    ];
}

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
            run(pty, cfg, part, s2, st2)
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

const BANNER: &[u8] = b"bl-start\r\nSTR730\r\nbootloader id: #x47186549 82ECCFFF\r\nbootloader info rev: #xF000\r\nbootloader rev: #x0001\r\n2007-05-14-1715-L   \r\nRoomba by iRobot!\r\nstr730\r\n2012-03-22-1549-L   \r\nbattery-current-zero 252\r\n";

struct Model {
    cfg: EmulatorConfig,
    rng: StdRng,
    metres_per_count: f64,
}

impl Model {
    fn free(&self, p: [f64; 2]) -> bool {
        match &self.cfg.scene {
            Some(sc) => sc.is_free(p),
            None => true,
        }
    }

    /// Bumper contact at a pose: probes at the footprint's rim, 30 degrees left and right of ahead.
    fn contact(&self, pose: [f64; 3]) -> [bool; 2] {
        let r = self.cfg.radius + 0.005;
        let probe = |a: f64| [pose[0] + r * (pose[2] + a).cos(), pose[1] + r * (pose[2] + a).sin()];
        let ahead = !self.free(probe(0.0));
        [!self.free(probe(0.5)) || ahead, !self.free(probe(-0.5)) || ahead]
    }
}

fn apply(cmd: &Command, s: &mut EmulatorState, m: &Model, out: &mut Vec<u8>, now: Instant) {
    let before = s.mode;
    s.mode = s.mode.after(cmd);
    if !s.mode.drives() && before.drives() {
        s.wheels = [0.0; 2];
        s.requested = [0; 2];
    }
    let b = m.cfg.wheel_base * 1000.0;
    match cmd {
        Command::Stop | Command::Reset => {
            s.stream.clear();
            s.wheels = [0.0; 2];
            s.requested = [0; 2];
            if matches!(cmd, Command::Reset) {
                out.extend(BANNER);
            }
        }
        Command::Drive { velocity, radius } if s.mode.drives() => {
            let v = *velocity as f64;
            let (l, r) = match radius {
                Radius::Straight => (v, v),
                Radius::SpinClockwise => (v, -v),
                Radius::SpinCounterClockwise => (-v, v),
                Radius::Turn(rad) => {
                    let rad = *rad as f64;
                    (v * (rad - b / 2.0) / rad, v * (rad + b / 2.0) / rad)
                }
            };
            let clamp = |x: f64| x.clamp(-500.0, 500.0);
            s.requested = [clamp(l) as i16, clamp(r) as i16];
            s.wheels = [clamp(l) / 1000.0, clamp(r) / 1000.0];
        }
        Command::DriveDirect { right, left } if s.mode.drives() => {
            let (l, r) = ((*left).clamp(-500, 500), (*right).clamp(-500, 500));
            s.requested = [l, r];
            s.wheels = [l as f64 / 1000.0, r as f64 / 1000.0];
        }
        Command::DrivePwm { right, left } if s.mode.drives() => {
            let f = |p: i16| p.clamp(-255, 255) as f64 / 255.0 * 0.5;
            s.requested = [0, 0];
            s.wheels = [f(*left), f(*right)];
        }
        Command::Sensors(id) => {
            let sensors = sensors_of(s, m, now);
            sensors.encode_packet(*id, out);
        }
        Command::QueryList(ids) => {
            let sensors = sensors_of(s, m, now);
            for id in ids {
                sensors.encode_packet(*id, out);
            }
        }
        Command::Stream(ids) => {
            s.stream = ids.iter().copied().filter(|&i| packet_len(i).is_some()).collect();
            s.paused = false;
        }
        Command::PauseResume(resume) => s.paused = !resume,
        _ => {}
    }
}

fn sensors_of(s: &EmulatorState, m: &Model, now: Instant) -> Sensors {
    let mut x = Sensors::new();
    let (mut bl, mut br) = (s.contact[0], s.contact[1]);
    if let Some((until, l, r)) = s.bump_until {
        if now < until {
            bl |= l;
            br |= r;
        }
    }
    let dropped = s.drop_until.is_some_and(|t| now < t);
    let bits = u16::from(br) | u16::from(bl) << 1 | if dropped { 12 } else { 0 };
    x.set(7, bits);
    if s.cliff_until.is_some_and(|t| now < t) {
        x.set(10, 1);
    }
    if s.charger_until.is_some_and(|t| now < t) {
        x.set(34, 2);
        x.set(21, 2);
    }
    x.set(35, (s.mode.code() + u8::from(s.mode_one_high)) as u16);
    x.set(41, s.requested[1] as u16);
    x.set(42, s.requested[0] as u16);
    x.set(43, (s.encoders[0].round() as i64).rem_euclid(65536) as u16);
    x.set(44, (s.encoders[1].round() as i64).rem_euclid(65536) as u16);
    x.set(22, 16_000);
    x.set(25, 2_500);
    x.set(26, 2_700);
    x.set(24, 25);
    let _ = m;
    x
}

fn step(s: &mut EmulatorState, m: &Model, dt: f64, now: Instant) {
    // Safe mode falls back on a wheel drop, or a cliff while driving forward
    let dropped = s.drop_until.is_some_and(|t| now < t);
    let cliff = s.cliff_until.is_some_and(|t| now < t);
    let forward = s.wheels[0] + s.wheels[1] > 0.0;
    let charger = s.charger_until.is_some_and(|t| now < t);
    let next = s.mode.after_event(cliff && forward, dropped, charger);
    if next != s.mode {
        fall_back(s);
    }
    if dropped {
        s.wheels = [0.0; 2];
    }
    let [l, r] = s.wheels;
    s.encoders[0] += l * dt / m.metres_per_count;
    s.encoders[1] += r * dt / m.metres_per_count;
    let mut o = Odometry::new(1.0, 1.0, m.cfg.wheel_base);
    o.pose = s.pose;
    o.integrate(l * dt, r * dt);
    let blocked = |p: [f64; 3]| {
        let c = m.contact(p);
        c[0] || c[1]
    };
    // moving into an obstacle is blocked (the encoders still count)
    let toward = (o.pose[0] - s.pose[0]) * s.pose[2].cos() + (o.pose[1] - s.pose[1]) * s.pose[2].sin() > 0.0;
    if blocked(o.pose) && toward {
        // the bumper is pressed by the attempt; the robot stays where it was
        s.pose[2] = o.pose[2];
        s.contact = m.contact(o.pose);
    } else {
        s.pose = o.pose;
        s.contact = m.contact(s.pose);
    }
}

fn corrupt(frame: &mut Vec<u8>, s: &mut EmulatorState, rng: &mut StdRng) {
    if s.bit_flips > 0 && !frame.is_empty() {
        s.bit_flips -= 1;
        let i = rng.random_range(0..frame.len());
        frame[i] ^= 1 << rng.random_range(0..8);
    }
    if s.drop_bytes > 0 && !frame.is_empty() {
        s.drop_bytes -= 1;
        let i = rng.random_range(0..frame.len());
        frame.remove(i);
    }
}

fn run(
    mut pty: PtyPair,
    cfg: EmulatorConfig,
    part: Option<Participant>,
    shared: Arc<Mutex<EmulatorState>>,
    stop: Arc<AtomicBool>,
) {
    let clock = part.as_ref().map(|p| p.clock()).unwrap_or_default();
    let m = Model {
        metres_per_count: std::f64::consts::PI * cfg.wheel_diameter / cfg.counts_per_rev,
        rng: StdRng::seed_from_u64(cfg.seed),
        cfg,
    };
    let mut m = m;
    let budget = (m.cfg.baud as usize * 15) / 10_000;
    let mut decoder = CommandDecoder::new();
    let mut buf = [0u8; 512];
    let mut last = clock.now();
    let mut next_frame = clock.now() + STREAM_PERIOD;
    while !stop.load(Ordering::SeqCst) {
        // on a simulated clock: wait for the turn, then run up to the time it gives
        let tick = match &part {
            Some(p) => match p.next(&stop) {
                Some(t) => Some(t),
                None => break,
            },
            None => None,
        };
        let read = if part.is_some() {
            pty.read_sent(&mut buf)
        } else {
            pty.read_some(&mut buf)
        };
        let n = match read {
            Ok(n) => n,
            Err(_) => {
                std::thread::sleep(Duration::from_millis(2));
                0
            }
        };
        let arrived = tick.unwrap_or_else(Instant::now);
        let mut out = Vec::new();
        {
            let mut s = shared.lock().unwrap_or_else(|p| p.into_inner());
            let silent = s.silent_until.is_some_and(|t| arrived < t);
            if !silent {
                for &b in &buf[..n] {
                    if let Some(cmd) = decoder.push(b) {
                        apply(&cmd, &mut s, &m, &mut out, arrived);
                        if s.received.len() >= 100_000 {
                            s.received.drain(..10_000);
                        }
                        s.received.push((arrived, cmd));
                    }
                }
            }
            let now = tick.unwrap_or_else(Instant::now);
            let dt = now.duration_since(last).as_secs_f64().min(0.1);
            last = now;
            step(&mut s, &m, dt, now);
            if now >= next_frame {
                next_frame += STREAM_PERIOD;
                if next_frame < now {
                    next_frame = now + STREAM_PERIOD;
                }
                if !silent && !s.stream.is_empty() && !s.paused && s.mode != Mode::Off {
                    if s.ascii_lines > 0 {
                        s.ascii_lines -= 1;
                        out.extend(b"bat:   min 0  sec 12  mV 15996  mA -204  tenths-deg-C 272  mAH 2512  state 5\r\n");
                    }
                    let sensors = sensors_of(&s, &m, now);
                    if let Some(mut frame) = encode_frame(&s.stream, &sensors) {
                        if frame_size(&s.stream).unwrap_or(0) > budget {
                            // over the byte budget the real stream corrupts
                            let i = m.rng.random_range(0..frame.len());
                            frame[i] = frame[i].wrapping_add(1);
                        }
                        corrupt(&mut frame, &mut s, &mut m.rng);
                        out.extend(frame);
                        s.frames_sent += 1;
                    }
                }
            }
            if silent {
                out.clear();
            }
        }
        if let Some(p) = &part {
            if !out.is_empty() {
                pty.write_delivered(&out);
            }
            p.done();
            continue;
        }
        if !out.is_empty() {
            pty.write_lossy(&out);
        }
        if n == 0 {
            // read_some waited up to 2 ms already
            continue;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fault_names_parse() {
        for n in Fault::NAMES {
            assert!(Fault::from_name(n).is_some(), "{n}");
        }
        assert!(Fault::from_name("nope").is_none());
    }

    #[test]
    fn drive_radius_model() {
        let m = Model {
            cfg: EmulatorConfig::default(),
            rng: StdRng::seed_from_u64(0),
            metres_per_count: 1.0,
        };
        let mut s = Create2Emulator::spawn(EmulatorConfig::default()).unwrap().state();
        s.mode = Mode::Safe;
        let mut out = Vec::new();
        apply(&Command::drive(200, 500), &mut s, &m, &mut out, Instant::now());
        // left slower than right on a left turn
        assert!(s.wheels[0] < s.wheels[1] && s.wheels[0] > 0.0);
        apply(&Command::drive(-200, 32767), &mut s, &m, &mut out, Instant::now());
        assert_eq!(s.wheels, [-0.2, -0.2]);
        apply(&Command::drive_pwm(255, -255), &mut s, &m, &mut out, Instant::now());
        assert_eq!(s.wheels, [-0.5, 0.5]);
        apply(&Command::Start, &mut s, &m, &mut out, Instant::now());
        assert_eq!(s.wheels, [0.0, 0.0]);
        apply(&Command::drive_direct(100, 100), &mut s, &m, &mut out, Instant::now());
        assert_eq!(s.wheels, [0.0, 0.0], "Passive ignores motion");
        apply(&Command::Sensors(100), &mut s, &m, &mut out, Instant::now());
        assert_eq!(out.len(), 80);
    }
}

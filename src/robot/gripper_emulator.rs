//! An emulator of the gripper and load-cell board on a pseudo-terminal, speaking the protocol of
//! [`crate::robot::gripper`]: force lines at the set rate (100 Hz by default) with sequence numbers
//! and checksums, OPEN/CLOSE taking [`GripperEmulatorConfig::travel`] to finish, HOLDING when a leg
//! is between the fingers and EMPTY otherwise, and fault injection (bad checksums, garbage, silence).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use super::clock::{rank, Participant, SimClock};
use super::emulator_handle::EmulatorHandle;
use super::error::Result;
use super::gripper::{frame_line, parse_request, GraspState, GripperMessage, GripperRequest, LineSplitter};
use super::pty::{ClientBytes, PtyPair};

/// Emulator settings.
#[derive(Debug, Clone)]
pub struct GripperEmulatorConfig {
    /// Force lines per second.
    pub rate_hz: u32,
    /// Time to open or close fully.
    pub travel: Duration,
    /// Whether a leg is between the fingers.
    pub leg_present: bool,
    /// Leg diameter when present (mm).
    pub leg_diameter_mm: f64,
    /// Open aperture (mm).
    pub open_mm: f64,
    /// Run on this simulated clock instead of the wall clock (see [`crate::robot::clock`]).
    pub sim_clock: Option<Arc<SimClock>>,
}

impl Default for GripperEmulatorConfig {
    fn default() -> Self {
        Self {
            rate_hz: 100,
            travel: Duration::from_millis(300),
            leg_present: true,
            leg_diameter_mm: 31.5,
            open_mm: 60.0,
            sim_clock: None,
        }
    }
}

/// What the emulated board is doing.
#[derive(Debug, Clone)]
pub struct GripperEmulatorState {
    /// Grasp state.
    pub state: GraspState,
    /// Load the cell measures (sensor units, before tare).
    pub load: f64,
    /// Tare offset.
    pub tare: f64,
    /// Force rate (Hz).
    pub rate_hz: u32,
    /// Whether a leg is between the fingers.
    pub leg_present: bool,
    /// Requests received.
    pub received: Vec<(Instant, GripperRequest)>,
    /// Lines sent.
    pub sent: u64,
    /// The counts of the client's bytes (a driver on a simulated clock counts its writes here).
    pub client_bytes: ClientBytes,
    bad_checksums: u32,
    garbage: u32,
    silent_until: Option<Instant>,
    moving_since: Option<Instant>,
}

/// A running gripper emulator; dropping it stops the board and closes the pseudo-terminal.
pub type GripperEmulator = EmulatorHandle<GripperEmulatorState>;

impl EmulatorHandle<GripperEmulatorState> {
    /// Open a pseudo-terminal pair and start the board (fingers open).
    pub fn spawn(cfg: GripperEmulatorConfig) -> Result<Self> {
        let part = cfg.sim_clock.as_ref().map(|c| c.participant(rank::GRIPPER));
        let pty = PtyPair::open(if part.is_some() {
            Duration::ZERO
        } else {
            Duration::from_millis(1)
        })?;
        let path = pty.path().to_string();
        let state = GripperEmulatorState {
            state: GraspState::Open,
            load: 0.0,
            tare: 0.0,
            rate_hz: cfg.rate_hz.clamp(50, 500),
            leg_present: cfg.leg_present,
            received: Vec::new(),
            sent: 0,
            client_bytes: pty.client_bytes(),
            bad_checksums: 0,
            garbage: 0,
            silent_until: None,
            moving_since: None,
        };
        EmulatorHandle::start("gripper-emulator", path, state, move |s2, st2| {
            run(pty, cfg, part, s2, st2)
        })
    }

    /// Set the load on the cell (sensor units).
    pub fn set_load(&self, load: f64) {
        self.lock().load = load;
    }

    /// Put a leg between the fingers or take it away.
    pub fn set_leg_present(&self, present: bool) {
        self.lock().leg_present = present;
    }

    /// Send the next `n` lines with a wrong checksum.
    pub fn inject_bad_checksums(&self, n: u32) {
        self.lock().bad_checksums += n;
    }

    /// Send `n` garbage lines.
    pub fn inject_garbage(&self, n: u32) {
        self.lock().garbage += n;
    }

    /// Send nothing for `d` (the sequence numbers go on, so the host sees the gap).
    pub fn go_silent(&self, d: Duration) {
        self.lock().silent_until = Some(Instant::now() + d);
    }
}

fn aperture(s: &GripperEmulatorState, cfg: &GripperEmulatorConfig, now: Instant) -> f64 {
    let closed = if s.leg_present { cfg.leg_diameter_mm } else { 0.0 };
    let frac = s
        .moving_since
        .map(|t| (now.duration_since(t).as_secs_f64() / cfg.travel.as_secs_f64().max(1e-3)).min(1.0))
        .unwrap_or(1.0);
    match s.state {
        GraspState::Open | GraspState::Fault => cfg.open_mm,
        GraspState::Holding | GraspState::Empty => closed,
        GraspState::Closing => cfg.open_mm + (closed - cfg.open_mm) * frac,
        GraspState::Opening => closed + (cfg.open_mm - closed) * frac,
    }
}

fn run(
    mut pty: PtyPair,
    cfg: GripperEmulatorConfig,
    part: Option<Participant>,
    shared: Arc<Mutex<GripperEmulatorState>>,
    stop: Arc<AtomicBool>,
) {
    let mut splitter = LineSplitter::new();
    let mut seq: u16 = 0;
    let mut buf = [0u8; 256];
    let start = part.as_ref().map(|p| p.clock()).unwrap_or_default().now();
    let mut next_force = start;
    let mut next_status = start;
    while !stop.load(Ordering::SeqCst) {
        // on a simulated clock: wait for the turn, then run up to the time it gives
        let Some((tick, read)) = pty.turn(part.as_ref(), &stop, &mut buf) else {
            break;
        };
        let n = read.unwrap_or(0);
        let now = tick.unwrap_or_else(Instant::now);
        let mut msgs: Vec<GripperMessage> = Vec::new();
        let mut next_seq = || {
            let s = seq;
            seq = seq.wrapping_add(1);
            s
        };
        let mut out = String::new();
        {
            let mut s = shared.lock().unwrap_or_else(|p| p.into_inner());
            let silent = s.silent_until.is_some_and(|t| now < t);
            let mut changed = false;
            for line in splitter.feed(&buf[..n]) {
                match parse_request(&line) {
                    Ok(req) => {
                        s.received.push((now, req));
                        msgs.push(GripperMessage::Ack {
                            seq: next_seq(),
                            command: req.body().split(',').next().unwrap_or("").to_string(),
                        });
                        match req {
                            GripperRequest::Close if !matches!(s.state, GraspState::Holding | GraspState::Empty) => {
                                s.state = GraspState::Closing;
                                s.moving_since = Some(now);
                                changed = true;
                            }
                            GripperRequest::Open if s.state != GraspState::Open => {
                                s.state = GraspState::Opening;
                                s.moving_since = Some(now);
                                changed = true;
                            }
                            GripperRequest::Status => changed = true,
                            GripperRequest::Rate(hz) => s.rate_hz = hz,
                            GripperRequest::Tare => s.tare = s.load,
                            _ => {}
                        }
                    }
                    Err(e) => msgs.push(GripperMessage::Error {
                        seq: next_seq(),
                        reason: e
                            .to_string()
                            .replace(',', ";")
                            .chars()
                            .filter(|c| c.is_ascii())
                            .take(60)
                            .collect(),
                    }),
                }
            }
            if let Some(t) = s.moving_since {
                if now.duration_since(t) >= cfg.travel {
                    s.moving_since = None;
                    s.state = match s.state {
                        GraspState::Closing if s.leg_present => GraspState::Holding,
                        GraspState::Closing => GraspState::Empty,
                        GraspState::Opening => GraspState::Open,
                        other => other,
                    };
                    changed = true;
                }
            }
            if changed || now >= next_status {
                next_status = now + Duration::from_secs(1);
                msgs.push(GripperMessage::Status {
                    seq: next_seq(),
                    state: s.state,
                    aperture_mm: aperture(&s, &cfg, now),
                });
            }
            if now >= next_force {
                next_force += Duration::from_secs_f64(1.0 / s.rate_hz as f64);
                if next_force < now {
                    next_force = now;
                }
                msgs.push(GripperMessage::Force {
                    seq: next_seq(),
                    value: s.load - s.tare,
                });
            }
            for m in &msgs {
                let mut line = frame_line(&m.body());
                if s.bad_checksums > 0 {
                    s.bad_checksums -= 1;
                    let len = line.len();
                    line.replace_range(len - 3..len - 1, "ZZ");
                }
                if !silent {
                    out.push_str(&line);
                    s.sent += 1;
                }
            }
            if s.garbage > 0 && !silent {
                s.garbage -= 1;
                out.push_str("\u{1}garbage $$ ** line\n");
            }
        }
        if let Some(p) = &part {
            if !out.is_empty() {
                pty.write_delivered(out.as_bytes());
            }
            p.done();
        } else if !out.is_empty() {
            pty.write_lossy(out.as_bytes());
        }
    }
}

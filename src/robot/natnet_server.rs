//! A synthetic NatNet server for tests and `--emulate`: a thread that sends real NatNet
//! frame-of-data datagrams (encoded by the `natnet` crate's [`natnet::SyntheticServer`]) over UDP to
//! one address, at a fixed rate, with the floor poses set by the caller; it can fall silent or mark
//! a body untracked, so stale-feed handling is tested on the real wire.

use std::collections::BTreeMap;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::clock::{rank, SimClock};
use super::emulator_handle::EmulatorHandle;
use super::error::{Result, RobotError};
use super::tracker::tracker_pose;
use crate::describe::UpAxis;

/// What the server sends.
#[derive(Debug, Clone, Default)]
pub struct NatNetServerState {
    /// Floor poses `(x, y, heading)` by rigid-body id; `None` is an untracked body (a dropout).
    pub bodies: BTreeMap<i32, Option<[f64; 3]>>,
    /// Frames sent.
    pub frames_sent: u64,
    /// Send nothing until then.
    pub silent_until: Option<Instant>,
}

/// A running synthetic NatNet server (its path is the address it sends to).
pub type NatNetServer = EmulatorHandle<NatNetServerState>;

impl EmulatorHandle<NatNetServerState> {
    /// Send frames of `version` to `target` at `rate_hz` (a loopback address in tests).
    pub fn spawn(target: SocketAddr, version: natnet::Version, up: UpAxis, rate_hz: f64) -> Result<Self> {
        Self::spawn_on(target, version, up, rate_hz, None)
    }

    /// [`Self::spawn`], on a simulated clock when `sim` is given (see [`crate::robot::clock`]): then
    /// at most one frame goes out per turn of the clock.
    pub fn spawn_on(
        target: SocketAddr,
        version: natnet::Version,
        up: UpAxis,
        rate_hz: f64,
        sim: Option<Arc<SimClock>>,
    ) -> Result<Self> {
        let part = sim.map(|c| c.participant(rank::TRACKER));
        let bind: SocketAddr = if target.is_ipv4() {
            "127.0.0.1:0".parse().expect("literal address")
        } else {
            "[::1]:0".parse().expect("literal address")
        };
        let socket =
            UdpSocket::bind(bind).map_err(|e| RobotError::io("bind NatNet server socket", bind.to_string(), e))?;
        let period = Duration::from_secs_f64(1.0 / rate_hz.clamp(1.0, 1000.0));
        let server = natnet::SyntheticServer::new(version, 1_000_000);
        EmulatorHandle::start(
            "natnet-server",
            target.to_string(),
            NatNetServerState::default(),
            move |sh, st| {
                let start = part.as_ref().map(|p| p.clock()).unwrap_or_default().now();
                let mut next = start;
                let mut frame = 0i32;
                while !st.load(Ordering::SeqCst) {
                    if let Some(p) = &part {
                        // the turn before this one is done: what it sent has gone out
                        p.done();
                    }
                    let now = match &part {
                        Some(p) => match p.next(&st) {
                            Some(t) => t,
                            None => break,
                        },
                        None => Instant::now(),
                    };
                    if now < next {
                        if part.is_none() {
                            std::thread::sleep((next - now).min(Duration::from_millis(5)));
                        }
                        continue;
                    }
                    next += period;
                    if part.is_some() && next <= now {
                        next = now + period;
                    }
                    let bodies: Vec<natnet::PlannedBody> = {
                        let s = sh.lock().unwrap_or_else(|p| p.into_inner());
                        if s.silent_until.is_some_and(|t| now < t) {
                            continue;
                        }
                        s.bodies
                            .iter()
                            .map(|(&id, pose)| match pose {
                                Some(p) => {
                                    let (pos, q) = tracker_pose(*p, up);
                                    natnet::PlannedBody::tracked(id, pos, q)
                                }
                                None => natnet::PlannedBody::dropout(id),
                            })
                            .collect()
                    };
                    frame = frame.wrapping_add(1);
                    let t = now.duration_since(start).as_secs_f64();
                    if let Ok(dg) = server.datagram(frame, t, &bodies) {
                        if socket.send_to(&dg, target).is_ok() {
                            sh.lock().unwrap_or_else(|p| p.into_inner()).frames_sent += 1;
                        }
                    }
                }
            },
        )
    }

    /// Set a body's floor pose (`None`: present but untracked).
    pub fn set_pose(&self, body: i32, pose: Option<[f64; 3]>) {
        self.lock().bodies.insert(body, pose);
    }

    /// Send nothing for `d`.
    pub fn go_silent(&self, d: Duration) {
        self.lock().silent_until = Some(Instant::now() + d);
    }
}

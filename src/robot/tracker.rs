//! Poses from a tracker: one [`PoseSource`] trait over the line feed ([`PoseFeed`]) and OptiTrack
//! NatNet over UDP ([`NatNetSource`], decoded by the `natnet` crate), the mapping of rigid-body ids
//! to robot and object from the robot file ([`BodyMap`]), and a [`Tracker`] that feeds the safety
//! watchdog and tells a stale feed.
//!
//! A pose counts for the watchdog only when both the robot and the object have one: the feed is as
//! fresh as the older of the two ([`Tracker::fresh_since`]).
//!
//! NatNet poses are in the server's frame; with `up_axis: y` (Motive's default) the floor is
//! `(x, -z)` and the heading the rotation about `y`, with `z` up the floor is `(x, y)`
//! ([`floor_pose`]). Untracked bodies (tracking-valid bit clear) are skipped.

use std::collections::HashMap;
use std::net::{Ipv4Addr, SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::clock::Clock;
use super::create2::driver::BaseDriver;
use super::error::{Result, RobotError};
use super::pose_feed::{PoseFeed, PoseSample};
use super::safety::SafeBase;
use crate::describe::{NatNet, RobotFile, UpAxis};

/// A source of rigid-body poses.
pub trait PoseSource: Send {
    /// Take in everything that arrived; the new poses in arrival order.
    fn poll(&mut self) -> Vec<PoseSample>;
    /// The latest pose of a body and when it arrived.
    fn latest(&self, body: i32) -> Option<(PoseSample, Instant)>;
    /// Set once the source has ended for good (with why).
    fn ended(&self) -> Option<String>;
}

impl PoseSource for PoseFeed {
    fn poll(&mut self) -> Vec<PoseSample> {
        PoseFeed::poll(self)
    }
    fn latest(&self, body: i32) -> Option<(PoseSample, Instant)> {
        PoseFeed::latest(self, body)
    }
    fn ended(&self) -> Option<String> {
        self.ended
            .as_ref()
            .map(|e| e.clone().unwrap_or_else(|| "end of the pose feed".into()))
    }
}

/// The floor pose `(x, y, heading)` of a tracker pose (position, quaternion `[x, y, z, w]`).
pub fn floor_pose(position: [f32; 3], q: [f32; 4], up: UpAxis) -> [f64; 3] {
    let p = position.map(f64::from);
    let [qx, qy, qz, qw] = q.map(f64::from);
    // to a z-up frame: (x, y, z)_yup -> (x, -z, y); a proper rotation, so the quaternion's vector part
    // maps the same way
    let (x, y, vx, vy, vz) = match up {
        UpAxis::Y => (p[0], -p[2], qx, -qz, qy),
        UpAxis::Z => (p[0], p[1], qx, qy, qz),
    };
    let yaw = (2.0 * (qw * vz + vx * vy)).atan2(1.0 - 2.0 * (vy * vy + vz * vz));
    [x, y, yaw]
}

/// The quaternion `[x, y, z, w]` and position a tracker with this up axis reports for a floor pose
/// (the inverse of [`floor_pose`]; used by the synthetic server).
pub fn tracker_pose(pose: [f64; 3], up: UpAxis) -> ([f32; 3], [f32; 4]) {
    let (s, c) = (pose[2] / 2.0).sin_cos();
    match up {
        UpAxis::Y => ([pose[0] as f32, 0.0, -pose[1] as f32], [0.0, s as f32, 0.0, c as f32]),
        UpAxis::Z => ([pose[0] as f32, pose[1] as f32, 0.0], [0.0, 0.0, s as f32, c as f32]),
    }
}

/// Parse a NatNet version as written in the robot file (`"4.1"`).
pub fn natnet_version(text: Option<&str>) -> Result<natnet::Version> {
    let v = match text.unwrap_or("4.1") {
        "3.0" => natnet::Version::new(3, 0, 0, 0),
        "3.1" => natnet::Version::new(3, 1, 0, 0),
        "4.0" => natnet::Version::new(4, 0, 0, 0),
        "4.1" => natnet::Version::V4_1,
        other => {
            return Err(RobotError::Config {
                key: "tracker.natnet.version".into(),
                reason: format!("`{other}` is not 3.0, 3.1, 4.0 or 4.1"),
            })
        }
    };
    Ok(v)
}

enum Msg {
    Pose(PoseSample, Instant),
    Bad(String),
    End(String),
}

/// NatNet frames of data received on a UDP socket by a thread of its own.
pub struct NatNetSource {
    rx: Receiver<Msg>,
    latest: HashMap<i32, (PoseSample, Instant)>,
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    /// Datagrams that did not decode as a frame of data.
    pub bad_datagrams: u64,
    /// The last decoding error.
    pub last_error: Option<String>,
    ended: Option<String>,
    datagrams: Arc<AtomicU64>,
}

impl std::fmt::Debug for NatNetSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NatNetSource").field("addr", &self.addr).finish()
    }
}

impl NatNetSource {
    /// Receive unicast datagrams on `addr` (port 0 picks a free port: see [`Self::local_addr`]).
    pub fn bind(addr: SocketAddr, version: natnet::Version, up: UpAxis) -> Result<Self> {
        Self::bind_on(addr, version, up, Clock::Real)
    }

    /// [`Self::bind`], stamping arrivals with `clock` (a simulated one: see [`crate::robot::clock`]).
    pub fn bind_on(addr: SocketAddr, version: natnet::Version, up: UpAxis, clock: Clock) -> Result<Self> {
        let socket =
            UdpSocket::bind(addr).map_err(|e| RobotError::io("bind NatNet data socket", addr.to_string(), e))?;
        Self::from_socket(socket, version, up, clock)
    }

    /// How many datagrams the receiving thread has taken in so far (decoded or not).
    pub fn datagrams(&self) -> Arc<AtomicU64> {
        self.datagrams.clone()
    }

    /// Join the multicast group of the robot file's `tracker.natnet` section.
    pub fn from_robot(n: &NatNet) -> Result<Self> {
        let key = |k: &str, reason: String| RobotError::Config {
            key: format!("tracker.natnet.{k}"),
            reason,
        };
        let group: Ipv4Addr = n
            .multicast
            .parse()
            .map_err(|_| key("multicast", format!("`{}` is not an IPv4 address", n.multicast)))?;
        let interface: Ipv4Addr = match &n.interface {
            None => Ipv4Addr::UNSPECIFIED,
            Some(i) => i
                .parse()
                .map_err(|_| key("interface", format!("`{i}` is not an IPv4 address")))?,
        };
        let version = natnet_version(n.version.as_deref())?;
        let where_ = format!("{group}:{}", n.port);
        let socket = UdpSocket::bind((Ipv4Addr::UNSPECIFIED, n.port))
            .map_err(|e| RobotError::io("bind NatNet data socket", where_.clone(), e))?;
        socket
            .join_multicast_v4(&group, &interface)
            .map_err(|e| RobotError::io("join NatNet multicast group", where_, e))?;
        Self::from_socket(socket, version, n.up_axis.unwrap_or(UpAxis::Y), Clock::Real)
    }

    fn from_socket(socket: UdpSocket, version: natnet::Version, up: UpAxis, clock: Clock) -> Result<Self> {
        let addr = socket
            .local_addr()
            .map_err(|e| RobotError::io("query NatNet socket", "udp", e))?;
        let decoder = natnet::Decoder::new(version).map_err(|e| RobotError::Config {
            key: "tracker.natnet.version".into(),
            reason: e.to_string(),
        })?;
        socket
            .set_read_timeout(Some(Duration::from_millis(20)))
            .map_err(|e| RobotError::io("configure NatNet socket", addr.to_string(), e))?;
        let (tx, rx) = mpsc::channel();
        let stop = Arc::new(AtomicBool::new(false));
        let st = stop.clone();
        let datagrams = Arc::new(AtomicU64::new(0));
        let count = datagrams.clone();
        let thread = std::thread::Builder::new()
            .name("natnet-receiver".into())
            .spawn(move || receive(socket, decoder, up, tx, st, clock, count))
            .map_err(|e| RobotError::io("start the NatNet receiver", addr.to_string(), e))?;
        Ok(Self {
            rx,
            latest: HashMap::new(),
            addr,
            stop,
            thread: Some(thread),
            bad_datagrams: 0,
            last_error: None,
            ended: None,
            datagrams,
        })
    }

    /// The local address datagrams are received on.
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }
}

fn receive(
    socket: UdpSocket,
    decoder: natnet::Decoder,
    up: UpAxis,
    tx: mpsc::Sender<Msg>,
    stop: Arc<AtomicBool>,
    clock: Clock,
    count: Arc<AtomicU64>,
) {
    let mut buf = vec![0u8; 65_536];
    while !stop.load(Ordering::SeqCst) {
        let n = match socket.recv_from(&mut buf) {
            Ok((n, _)) => n,
            Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => continue,
            Err(e) => {
                let _ = tx.send(Msg::End(format!("NatNet receive failed: {e}")));
                return;
            }
        };
        let at = clock.now();
        let go_on = take_datagram(&decoder, &buf[..n], up, at, &tx);
        // counted once its poses are in the channel (a simulated clock waits for this)
        count.fetch_add(1, Ordering::SeqCst);
        if !go_on {
            return;
        }
    }
}

/// Decode one datagram and send what it holds; false once the receiving end is gone.
fn take_datagram(decoder: &natnet::Decoder, bytes: &[u8], up: UpAxis, at: Instant, tx: &mpsc::Sender<Msg>) -> bool {
    let n = bytes.len();
    let msg = match decoder.parse(bytes) {
        Err(e) => Msg::Bad(format!("undecodable datagram of {n} bytes: {e}")),
        Ok(d) => match d.into_message() {
            natnet::Message::FrameOfData(frame) => {
                let t = frame.timing.timestamp;
                let mut ok = true;
                for rb in frame.rigid_bodies.iter().filter(|rb| rb.tracking_valid()) {
                    let [x, y, theta] = floor_pose(rb.position, rb.orientation, up);
                    if !(x.is_finite() && y.is_finite() && theta.is_finite() && t.is_finite()) {
                        continue;
                    }
                    let p = PoseSample {
                        t,
                        body: rb.id,
                        x,
                        y,
                        theta,
                    };
                    ok &= tx.send(Msg::Pose(p, at)).is_ok();
                }
                return ok;
            }
            _ => return true, // model definitions, server info: not poses
        },
    };
    tx.send(msg).is_ok()
}

impl PoseSource for NatNetSource {
    fn poll(&mut self) -> Vec<PoseSample> {
        let mut out = Vec::new();
        loop {
            match self.rx.try_recv() {
                Ok(Msg::Pose(p, at)) => {
                    self.latest.insert(p.body, (p, at));
                    out.push(p);
                }
                Ok(Msg::Bad(e)) => {
                    self.bad_datagrams += 1;
                    self.last_error = Some(e);
                }
                Ok(Msg::End(e)) => self.ended = Some(e),
                Err(TryRecvError::Empty) | Err(TryRecvError::Disconnected) => break,
            }
        }
        out
    }
    fn latest(&self, body: i32) -> Option<(PoseSample, Instant)> {
        self.latest.get(&body).copied()
    }
    fn ended(&self) -> Option<String> {
        self.ended.clone()
    }
}

impl Drop for NatNetSource {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Which rigid body is the robot and which the object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BodyMap {
    /// The robot's id.
    pub robot: i32,
    /// The object's id.
    pub object: i32,
}

impl BodyMap {
    /// From the robot file's `tracker` section for the object named `object` (`tracker.bodies`, else
    /// `tracker.natnet`'s ids).
    pub fn from_robot(robot: &RobotFile, object: &str) -> Result<Self> {
        let t = robot.tracker.as_ref().ok_or_else(|| RobotError::Config {
            key: "tracker".into(),
            reason: "is missing: the robot file must say where poses come from and which body is which".into(),
        })?;
        let r = t.robot_body().ok_or_else(|| RobotError::Config {
            key: "tracker.bodies.robot".into(),
            reason: "no rigid-body id for the robot".into(),
        })?;
        let o = t.object_body(object).ok_or_else(|| RobotError::Config {
            key: format!("tracker.bodies.objects.{object}"),
            reason: format!("no rigid-body id for the object `{object}`"),
        })?;
        if r == o {
            return Err(RobotError::Config {
                key: format!("tracker.bodies.objects.{object}"),
                reason: format!("rigid body {o} is the robot's too"),
            });
        }
        Ok(Self { robot: r, object: o })
    }
}

/// A pose source with its body map: the robot's and the object's latest poses and velocities.
pub struct Tracker {
    source: Box<dyn PoseSource>,
    map: BodyMap,
    hist: HashMap<i32, (PoseSample, PoseSample)>,
    fed: Option<Instant>,
}

impl std::fmt::Debug for Tracker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Tracker").field("map", &self.map).finish()
    }
}

impl Tracker {
    /// Track the robot and object of `map` from `source`.
    pub fn new(source: Box<dyn PoseSource>, map: BodyMap) -> Self {
        Self {
            source,
            map,
            hist: HashMap::new(),
            fed: None,
        }
    }

    /// The body map.
    pub fn map(&self) -> BodyMap {
        self.map
    }

    /// Take in what arrived; returns how many poses of the robot or object came.
    pub fn poll(&mut self) -> usize {
        let mut n = 0;
        for p in self.source.poll() {
            if p.body == self.map.robot || p.body == self.map.object {
                n += 1;
                let e = self.hist.entry(p.body).or_insert((p, p));
                if p.t > e.1.t {
                    *e = (e.1, p);
                } else {
                    e.1 = p;
                }
            }
        }
        n
    }

    /// A body's state `(x, y, heading, xdot, ydot, headingdot)`: the latest pose, velocities by the
    /// difference of the last two poses over tracker time (zero after the first).
    pub fn state(&self, body: i32) -> Option<[f64; 6]> {
        let (a, b) = self.hist.get(&body)?;
        let dt = b.t - a.t;
        let v = if dt > 1e-6 {
            let dth =
                (b.theta - a.theta + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
            [(b.x - a.x) / dt, (b.y - a.y) / dt, dth / dt]
        } else {
            [0.0; 3]
        };
        Some([b.x, b.y, b.theta, v[0], v[1], v[2]])
    }

    /// The robot's latest pose and its arrival time.
    pub fn robot(&self) -> Option<(PoseSample, Instant)> {
        self.source.latest(self.map.robot)
    }

    /// The object's latest pose and its arrival time.
    pub fn object(&self) -> Option<(PoseSample, Instant)> {
        self.source.latest(self.map.object)
    }

    /// When the older of the robot's and the object's latest poses arrived (`None` until both have one).
    pub fn fresh_since(&self) -> Option<Instant> {
        Some(self.robot()?.1.min(self.object()?.1))
    }

    /// Whether robot and object both have a pose younger than `timeout` at `now`.
    pub fn is_fresh(&self, now: Instant, timeout: Duration) -> bool {
        self.fresh_since()
            .is_some_and(|t| now.saturating_duration_since(t) <= timeout)
    }

    /// Why the source ended, if it did.
    pub fn ended(&self) -> Option<String> {
        self.source.ended()
    }

    /// Poll, and tell the watchdog of every fresh pair of poses (with the time it arrived, so the
    /// watchdog measures the feed's age, not the loop's).
    pub fn feed<D: BaseDriver>(&mut self, base: &mut SafeBase<D>) {
        self.poll();
        if let Some(t) = self.fresh_since() {
            if self.fed.is_none_or(|f| t > f) {
                base.pose_received(t);
                self.fed = Some(t);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_pose_inverts_tracker_pose() {
        for up in [UpAxis::Y, UpAxis::Z] {
            for &th in &[0.0, 0.7, -2.5, 3.1] {
                let (p, q) = tracker_pose([1.5, -2.25, th], up);
                let f = floor_pose(p, q, up);
                assert!((f[0] - 1.5).abs() < 1e-6 && (f[1] + 2.25).abs() < 1e-6, "{f:?}");
                assert!((f[2] - th).abs() < 1e-6, "{up:?} {th} -> {}", f[2]);
            }
        }
    }

    #[test]
    fn y_up_heading_is_about_y() {
        // Motive y-up: a body turned 90 degrees about +y faces from +x to -z, i.e. +y on the floor
        let s = std::f32::consts::FRAC_1_SQRT_2;
        let f = floor_pose([0.0; 3], [0.0, s, 0.0, s], UpAxis::Y);
        assert!((f[2] - std::f64::consts::FRAC_PI_2).abs() < 1e-6, "{f:?}");
    }

    #[test]
    fn versions() {
        assert_eq!(natnet_version(None).unwrap(), natnet::Version::V4_1);
        assert_eq!(natnet_version(Some("3.0")).unwrap().major, 3);
        let e = natnet_version(Some("2.9")).unwrap_err().to_string();
        assert!(e.contains("tracker.natnet.version"), "{e}");
    }
}

//! Robot descriptions (`robots/<name>.yaml`): base, gripper, load cell, limits, planning weights,
//! tracker and safety timeouts.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::error::Result;
use super::object::Leg;
use super::yaml::{self, Checker};

/// Which base driver runs the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Driver {
    /// iRobot Create 2 over its Open Interface.
    Create2,
    /// The simulated base.
    Sim,
}

/// Create 2 OI mode to drive in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum OiMode {
    /// Safe mode: the robot stops itself on cliffs and wheel drops (use among patients).
    #[default]
    Safe,
    /// Full mode: no built-in safety stops.
    Full,
}

/// The mobile base.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Base {
    /// Driver.
    pub driver: Driver,
    /// Serial port of a real base.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub port: Option<String>,
    /// Baud rate (115200 or 19200 for Create 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub baud: Option<u32>,
    /// Distance between the wheels (m).
    pub wheel_base: f64,
    /// Wheel diameter (m).
    pub wheel_diameter: f64,
    /// Encoder counts per wheel turn.
    pub counts_per_rev: f64,
    /// Maximum wheel speed (m/s).
    pub max_wheel_speed: f64,
    /// Footprint radius for collision checks (m).
    pub radius: f64,
    /// OI mode.
    #[serde(default)]
    pub oi_mode: OiMode,
}

/// The gripper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gripper {
    /// Serial port of the gripper board.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub port: Option<String>,
    /// Baud rate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub baud: Option<u32>,
    /// Base centre to grasp point, along the heading (m).
    pub offset: f64,
    /// `[min, max]` leg diameter the fingers can hold (m).
    pub leg_diameter: [f64; 2],
    /// Number of fingers.
    pub fingers: u32,
}

/// Direction the load cell measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ForceAxis {
    /// Along the robot heading.
    Heading,
}

/// The force sensor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceSensor {
    /// Measuring axis.
    pub axis: ForceAxis,
    /// Capacity (N).
    pub capacity: f64,
    /// Sensor units to newtons.
    pub scale: f64,
}

/// Motion limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Maximum force applied to an object (N).
    pub max_force: f64,
    /// Maximum speed of the base and object (m/s).
    pub max_speed: f64,
}

/// Planning weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Planning {
    /// Cost of letting go and grasping another leg.
    pub regrasp_cost: f64,
    /// Cost per metre of robot travel between grasps.
    pub travel_weight: f64,
}

/// OptiTrack NatNet stream.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NatNet {
    /// Multicast group.
    pub multicast: String,
    /// Data port.
    pub port: u16,
    /// Rigid-body id of the robot.
    pub robot_body: i32,
    /// Rigid-body id of the object.
    pub object_body: i32,
    /// NatNet protocol version the server streams (`"3.0"`, `"3.1"`, `"4.0"` or `"4.1"`; default 4.1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub version: Option<String>,
    /// Local interface to join the multicast group on (default `0.0.0.0`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interface: Option<String>,
    /// The tracker's up axis: `y` (Motive's default) or `z`; the floor plane is the other two.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub up_axis: Option<UpAxis>,
}

/// The up axis of a motion-capture frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpAxis {
    /// Y up (Motive's default): the floor is x and -z.
    Y,
    /// Z up: the floor is x and y.
    Z,
}

/// Which rigid body is which, for every pose source (`tracker.bodies`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bodies {
    /// Rigid-body id of the robot (overrides `tracker.natnet.robot_body`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<i32>,
    /// Rigid-body id of each object, by the object file's `name` (overrides
    /// `tracker.natnet.object_body` for that object).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub objects: BTreeMap<String, i32>,
}

/// A line-based pose feed (`tracker.line`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineFeed {
    /// A file or FIFO to read poses from, `-` for stdin.
    pub path: String,
}

/// Where poses come from on the real robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tracker {
    /// A NatNet stream.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub natnet: Option<NatNet>,
    /// A line pose feed instead of NatNet.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub line: Option<LineFeed>,
    /// Rigid-body ids of the robot and of each object.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bodies: Option<Bodies>,
}

impl Tracker {
    /// The robot's rigid-body id: `bodies.robot`, else `natnet.robot_body`.
    pub fn robot_body(&self) -> Option<i32> {
        self.bodies
            .as_ref()
            .and_then(|b| b.robot)
            .or(self.natnet.as_ref().map(|n| n.robot_body))
    }

    /// The rigid-body id of the object named `name`: `bodies.objects.<name>`, else
    /// `natnet.object_body`.
    pub fn object_body(&self, name: &str) -> Option<i32> {
        self.bodies
            .as_ref()
            .and_then(|b| b.objects.get(name).copied())
            .or(self.natnet.as_ref().map(|n| n.object_body))
    }
}

/// Watchdog timeouts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Safety {
    /// No fresh pose for this long: stop the base (ms).
    pub feed_timeout_ms: u64,
    /// No fresh command for this long: stop the base (ms).
    pub command_timeout_ms: u64,
}

/// A robot file exactly as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    /// Name.
    pub name: String,
    /// Base.
    pub base: Base,
    /// Gripper.
    pub gripper: Gripper,
    /// Load cell.
    pub force_sensor: ForceSensor,
    /// Limits.
    pub limits: Limits,
    /// Planning weights.
    pub planning: Planning,
    /// Pose source.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracker: Option<Tracker>,
    /// Watchdogs.
    pub safety: Safety,
}

/// A validated robot.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDesc {
    /// The file as written.
    pub file: RobotFile,
    /// Where it was read from.
    pub source: Option<PathBuf>,
}

impl RobotDesc {
    /// Read and validate a robot file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = yaml::read_text(path)?;
        Self::from_yaml_str(&text, path)
    }

    /// Validate a robot file's text; `path` names it in errors.
    pub fn from_yaml_str(text: &str, path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let file: RobotFile = yaml::parse(path, text)?;
        let mut ck = Checker::new(text);
        check(&file, &mut ck);
        ck.finish(path)?;
        Ok(Self {
            file,
            source: Some(path.to_path_buf()),
        })
    }

    /// Whether the gripper can hold this leg.
    pub fn can_grasp(&self, leg: &Leg) -> bool {
        let [lo, hi] = self.file.gripper.leg_diameter;
        leg.diameter >= lo - 1e-9 && leg.diameter <= hi + 1e-9
    }
}

fn check(f: &RobotFile, ck: &mut Checker<'_>) {
    ck.require(!f.name.trim().is_empty(), "name", "must not be empty");
    let b = &f.base;
    for (k, v) in [
        ("base.wheel_base", b.wheel_base),
        ("base.wheel_diameter", b.wheel_diameter),
        ("base.counts_per_rev", b.counts_per_rev),
        ("base.max_wheel_speed", b.max_wheel_speed),
        ("base.radius", b.radius),
        ("gripper.offset", f.gripper.offset),
        ("force_sensor.capacity", f.force_sensor.capacity),
        ("force_sensor.scale", f.force_sensor.scale),
        ("limits.max_force", f.limits.max_force),
        ("limits.max_speed", f.limits.max_speed),
    ] {
        ck.positive(k, v);
    }
    for (k, v) in [
        ("planning.regrasp_cost", f.planning.regrasp_cost),
        ("planning.travel_weight", f.planning.travel_weight),
    ] {
        if ck.finite(k, v) {
            ck.require(v >= 0.0, k, format!("must be 0 or more, got {v}"));
        }
    }
    if b.driver == Driver::Create2 {
        ck.require(
            b.port.is_some(),
            "base.port",
            "a create2 base needs `port` (e.g. /dev/ttyUSB0)",
        );
        if b.max_wheel_speed.is_finite() {
            ck.require(
                b.max_wheel_speed <= 0.5,
                "base.max_wheel_speed",
                format!("Create 2 wheels go at most 0.5 m/s, got {}", b.max_wheel_speed),
            );
        }
    }
    if let Some(baud) = b.baud {
        ck.require(
            matches!(baud, 19200 | 115200),
            "base.baud",
            format!("Create 2 talks at 115200 or 19200 baud, got {baud}"),
        );
    }
    let [lo, hi] = f.gripper.leg_diameter;
    if ck.all_finite("gripper.leg_diameter", &[lo, hi]) {
        ck.require(
            lo > 0.0 && lo < hi,
            "gripper.leg_diameter",
            format!("needs 0 < min < max, got [{lo}, {hi}]"),
        );
    }
    ck.require(
        f.gripper.fingers >= 2,
        "gripper.fingers",
        "a gripper needs at least 2 fingers",
    );
    if f.limits.max_force.is_finite() && f.force_sensor.capacity.is_finite() {
        ck.require(
            f.limits.max_force <= f.force_sensor.capacity,
            "limits.max_force",
            format!(
                "{} N is above the load cell's capacity of {} N",
                f.limits.max_force, f.force_sensor.capacity
            ),
        );
    }
    if f.limits.max_speed.is_finite() && b.max_wheel_speed.is_finite() {
        ck.require(
            f.limits.max_speed <= b.max_wheel_speed,
            "limits.max_speed",
            format!(
                "{} m/s is above the base's max_wheel_speed {} m/s",
                f.limits.max_speed, b.max_wheel_speed
            ),
        );
    }
    ck.require(
        f.safety.feed_timeout_ms > 0,
        "safety.feed_timeout_ms",
        "must be more than 0 ms",
    );
    ck.require(
        f.safety.command_timeout_ms > 0,
        "safety.command_timeout_ms",
        "must be more than 0 ms",
    );
    if let Some(n) = f.tracker.as_ref().and_then(|t| t.natnet.as_ref()) {
        ck.require(
            n.multicast.parse::<std::net::Ipv4Addr>().is_ok(),
            "tracker.natnet.multicast",
            format!("`{}` is not an IPv4 address", n.multicast),
        );
        ck.require(
            n.robot_body != n.object_body,
            "tracker.natnet.object_body",
            "robot and object need different rigid-body ids",
        );
        if let Some(v) = &n.version {
            ck.require(
                matches!(v.as_str(), "3.0" | "3.1" | "4.0" | "4.1"),
                "tracker.natnet.version",
                format!("`{v}` is not a NatNet version this reader decodes (3.0, 3.1, 4.0 or 4.1)"),
            );
        }
        if let Some(i) = &n.interface {
            ck.require(
                i.parse::<std::net::Ipv4Addr>().is_ok(),
                "tracker.natnet.interface",
                format!("`{i}` is not an IPv4 address"),
            );
        }
    }
    if let Some(t) = &f.tracker {
        if let Some(l) = &t.line {
            ck.require(
                !l.path.trim().is_empty(),
                "tracker.line.path",
                "must name a file, a FIFO or `-` for stdin",
            );
        }
        if let Some(b) = &t.bodies {
            if let Some(robot) = t.robot_body() {
                for (name, id) in &b.objects {
                    ck.require(
                        *id != robot,
                        format!("tracker.bodies.objects.{name}"),
                        format!("rigid body {id} is already the robot's"),
                    );
                }
            }
        }
        ck.require(
            t.natnet.is_some() || t.line.is_some(),
            "tracker",
            "needs `natnet` or `line` (where poses come from)",
        );
        ck.require(
            t.robot_body().is_some(),
            "tracker.bodies.robot",
            "no rigid-body id for the robot: set `tracker.bodies.robot` or `tracker.natnet.robot_body`",
        );
    }
}

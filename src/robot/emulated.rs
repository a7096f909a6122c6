//! PAM with every device emulated, on one machine: the Create 2 on a pseudo-terminal, the gripper
//! board on another, a synthetic NatNet server on loopback UDP, and the [`World`] that moves the
//! object by its model. The [`Pam`] returned talks to them through the same drivers as to hardware.
//! With [`RigSetup::simulated_clock`] they all run on one simulated clock that the control loop
//! advances ([`crate::robot::clock`]), so a run repeats exactly whatever the machine's load.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use super::clock::{Clock, Delivery, SimClock};

use super::create2::driver::{BaseDriver, Create2Config, Create2Driver};
use super::create2::emulator::{Create2Emulator, EmulatorConfig};
use super::error::{Result, RobotError};
use super::gripper::GripperDriver;
use super::gripper_emulator::{GripperEmulator, GripperEmulatorConfig};
use super::natnet_server::{NatNetServer, NatNetServerState};
use super::safety::{SafeBase, SafetyConfig};
use super::session::Pam;
use super::tracker::{BodyMap, NatNetSource, Tracker};
use super::world::{World, WorldConfig};
use crate::describe::{ObjectDesc, RobotDesc, SceneDesc, UpAxis};
use crate::model::CompiledModel;

/// What the emulated rig starts from.
#[derive(Debug, Clone)]
pub struct RigSetup {
    /// The robot file (its ports are replaced by the emulators').
    pub robot: RobotDesc,
    /// The object.
    pub object: ObjectDesc,
    /// The object's model.
    pub model: CompiledModel,
    /// The object's true parameters.
    pub theta: Vec<f64>,
    /// The room (bumps, collision checks); `None` for an open floor.
    pub scene: Option<SceneDesc>,
    /// Object start `(x, y, heading)`.
    pub object_start: [f64; 3],
    /// Robot start `(x, y, heading)`.
    pub robot_start: [f64; 3],
    /// Run the rig on a simulated clock that the control loop advances ([`crate::robot::clock`]):
    /// repeatable on a busy machine, and faster than real time. The [`Pam`] returned then runs on it
    /// (its behaviours must be timed by [`Pam::clock`]).
    pub simulated_clock: bool,
}

/// The tracker's datagrams have all reached the receiving thread.
struct DatagramsIn {
    got: Arc<AtomicU64>,
    server: Arc<Mutex<NatNetServerState>>,
    lost: AtomicU64,
}

impl Delivery for DatagramsIn {
    fn delivered(&self) -> bool {
        let sent = self.server.lock().unwrap_or_else(|p| p.into_inner()).frames_sent;
        self.got.load(Ordering::SeqCst) + self.lost.load(Ordering::SeqCst) >= sent
    }
    fn give_up(&self) {
        let sent = self.server.lock().unwrap_or_else(|p| p.into_inner()).frames_sent;
        self.lost
            .store(sent.saturating_sub(self.got.load(Ordering::SeqCst)), Ordering::SeqCst);
    }
}

/// The running emulators (dropping it stops them).
#[derive(Debug)]
pub struct EmulatedRig {
    /// The emulated world (true object state, collisions).
    pub world: World,
    /// The Create 2.
    pub base: Create2Emulator,
    /// The gripper board.
    pub gripper: GripperEmulator,
    /// The NatNet server.
    pub tracker: NatNetServer,
}

/// The robot's body map for `object`, or robot 1 and object 2 when the robot file has no tracker.
pub fn body_map(robot: &RobotDesc, object: &ObjectDesc) -> Result<BodyMap> {
    match robot.file.tracker {
        None => Ok(BodyMap { robot: 1, object: 2 }),
        Some(_) => BodyMap::from_robot(&robot.file, object.name()),
    }
}

/// Start every emulator and connect PAM to them.
pub fn start(setup: RigSetup) -> Result<(EmulatedRig, Pam)> {
    let map = body_map(&setup.robot, &setup.object)?;
    let sim = setup.simulated_clock.then(SimClock::new);
    let clock = sim.clone().map(Clock::Simulated).unwrap_or_default();
    let b = &setup.robot.file.base;
    let base = Create2Emulator::spawn(EmulatorConfig {
        scene: setup.scene.clone(),
        start: setup.robot_start,
        radius: b.radius,
        wheel_base: b.wheel_base,
        wheel_diameter: b.wheel_diameter,
        counts_per_rev: b.counts_per_rev,
        baud: b.baud.unwrap_or(115_200),
        sim_clock: sim.clone(),
        ..EmulatorConfig::default()
    })?;
    let gripper = GripperEmulator::spawn(GripperEmulatorConfig {
        leg_present: false,
        sim_clock: sim.clone(),
        ..GripperEmulatorConfig::default()
    })?;
    let version = natnet::Version::V4_1;
    let addr = "127.0.0.1:0".parse().expect("literal address");
    let source = NatNetSource::bind_on(addr, version, UpAxis::Y, clock.clone())?;
    let tracker = NatNetServer::spawn_on(source.local_addr(), version, UpAxis::Y, 120.0, sim.clone())?;
    if let Some(c) = &sim {
        c.on_delivery(Arc::new(DatagramsIn {
            got: source.datagrams(),
            server: tracker.shared(),
            lost: AtomicU64::new(0),
        }));
    }
    let mut wc = WorldConfig::new(
        setup.model,
        setup.theta,
        setup.object,
        setup.robot.clone(),
        setup.object_start,
        (map.robot, map.object),
    );
    wc.scene = setup.scene;
    wc.sim_clock = sim.clone();
    let world = World::spawn(wc, base.shared(), gripper.shared(), tracker.shared())?;

    let mut cfg = Create2Config::from_robot(&setup.robot.file).unwrap_or_else(|_| Create2Config::new("", 115_200));
    cfg.port = base.path().to_string();
    cfg.settle = Duration::from_millis(2);
    // the emulators share the machine with everything else: a busy machine is not a lost link
    cfg.link_timeout = Duration::from_secs(1);
    let mut driver = Create2Driver::open(cfg)?;
    driver.set_clock(clock.clone());
    let end = Instant::now() + Duration::from_secs(10);
    while !driver.ready() {
        if Instant::now() >= end {
            return Err(RobotError::Timeout {
                what: "the emulated Create 2 to stream".into(),
                waited: Duration::from_secs(10),
            });
        }
        driver.poll()?;
        clock.sleep(Duration::from_millis(2));
    }
    let mut grip = GripperDriver::open(gripper.path(), 115_200, setup.robot.file.force_sensor.scale)?;
    if sim.is_some() {
        // each emulator's turn reads everything its driver wrote before the clock moved on
        driver.count_writes(base.lock().client_bytes.start_counting());
        grip.count_writes(gripper.lock().client_bytes.start_counting());
    }
    let safe = SafeBase::new(driver, SafetyConfig::from_robot(&setup.robot.file));
    let pam = Pam::new(safe, grip, Tracker::new(Box::new(source), map), setup.robot).with_clock(clock);
    Ok((
        EmulatedRig {
            world,
            base,
            gripper,
            tracker,
        },
        pam,
    ))
}

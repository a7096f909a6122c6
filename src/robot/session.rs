//! PAM as one thing: the base behind its watchdogs, the gripper board and the tracker, and the
//! behaviours data collection and manipulation runs are made of: drive to a pose, grasp and release a
//! leg, apply a force at the held leg.
//!
//! Every behaviour runs [`Pam::tick`] every [`PERIOD`]: it reads the load cell into the force
//! watchdog, feeds the tracker's fresh poses to the pose watchdog and ticks the base, which stops and
//! latches on any fault. A latched fault ends the behaviour with [`RobotError::Latched`]; nothing moves
//! again until re-armed.
//!
//! Force control: the base faces the held leg (turning to keep the bearing) and drives along its
//! heading at the leg's own speed plus an admittance term `ADMITTANCE * (wanted - measured)` of the
//! force along the heading, so the load cell follows the wanted force (capped at [`FORCE_MARGIN`] of
//! `limits.max_force`). [`Pam::force_track`] (manipulation runs) controls both components of the
//! gripper point's velocity instead: the same admittance along the heading, and across it the plan's
//! predicted leg motion, which the one-axis load cell cannot measure.

use std::time::{Duration, Instant};

use super::clock::Clock;
use super::create2::driver::{BaseDriver, Create2Driver};
use super::create2::odometry::wrap_angle;
use super::error::{Result, RobotError};
use super::force_law::{ForceLaw, HeldLeg};
use super::gripper::{GraspState, GripperDriver, GripperRequest};
use super::safety::SafeBase;
use super::tracker::Tracker;
use crate::describe::{Leg, RobotDesc};
use crate::geometry::Point;

/// The control period.
pub const PERIOD: Duration = Duration::from_millis(10);

pub use super::force_law::{ADMITTANCE, FORCE_MARGIN, TRACK_GAIN, TRACK_MAX};

/// How close [`Pam::drive_to`] gets: position (m) and heading (rad).
pub const POSE_TOLERANCE: (f64, f64) = (0.012, 0.04);

/// The robot: base, gripper, tracker.
pub struct Pam<D: BaseDriver = Create2Driver> {
    /// The base behind its watchdogs.
    pub base: SafeBase<D>,
    /// The gripper and load-cell board.
    pub gripper: GripperDriver,
    /// The tracker.
    pub tracker: Tracker,
    robot: RobotDesc,
    clock: Clock,
}

impl<D: BaseDriver> std::fmt::Debug for Pam<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pam").field("robot", &self.robot.file.name).finish()
    }
}

fn lost(what: &str) -> RobotError {
    RobotError::Timeout {
        what: what.into(),
        waited: Duration::ZERO,
    }
}

impl<D: BaseDriver> Pam<D> {
    /// Put the parts together.
    pub fn new(base: SafeBase<D>, gripper: GripperDriver, tracker: Tracker, robot: RobotDesc) -> Self {
        Self {
            base,
            gripper,
            tracker,
            robot,
            clock: Clock::Real,
        }
    }

    /// Run on `clock` (the base's watchdogs too): a simulated clock for a rig of emulators
    /// ([`crate::robot::emulated`]); the wall clock is the default.
    pub fn with_clock(mut self, clock: Clock) -> Self {
        self.base.set_clock(clock.clone());
        self.clock = clock;
        self
    }

    /// The clock the behaviours run on.
    pub fn clock(&self) -> &Clock {
        &self.clock
    }

    /// The robot file.
    pub fn robot(&self) -> &RobotDesc {
        &self.robot
    }

    /// One control tick: load cell, tracker and base watchdogs. Err once a fault has latched.
    pub fn tick(&mut self) -> Result<()> {
        // what arrived first (poses and forces are stamped on arrival), then the watchdogs
        self.tracker.feed(&mut self.base);
        self.gripper.poll()?;
        if let Some((f, _)) = self.gripper.force {
            self.base.force_reading(f, self.clock.now())?;
        }
        self.base.tick(self.clock.now())?;
        match self.base.latched() {
            Some(r) => Err(RobotError::Latched { fault: r.to_string() }),
            None => Ok(()),
        }
    }

    /// Tick until robot and object have fresh poses (at most `timeout`).
    pub fn wait_for_poses(&mut self, timeout: Duration) -> Result<()> {
        let end = self.clock.now() + timeout;
        let limit = self.base.supervisor().config().feed_timeout;
        loop {
            // before the first pose the pose watchdog only forbids motion: nothing is moving yet
            let _ = self.gripper.poll()?;
            self.tracker.feed(&mut self.base);
            if self.tracker.is_fresh(self.clock.now(), limit) {
                return Ok(());
            }
            if self.clock.now() >= end {
                return Err(RobotError::Timeout {
                    what: "poses of the robot and the object from the tracker".into(),
                    waited: timeout,
                });
            }
            self.clock.sleep(PERIOD);
        }
    }

    /// The robot's tracked pose.
    pub fn robot_pose(&self) -> Result<[f64; 3]> {
        let s = self
            .tracker
            .state(self.tracker.map().robot)
            .ok_or_else(|| lost("the robot's pose"))?;
        Ok([s[0], s[1], s[2]])
    }

    /// The object's tracked state.
    pub fn object_state(&self) -> Result<[f64; 6]> {
        self.tracker
            .state(self.tracker.map().object)
            .ok_or_else(|| lost("the object's pose"))
    }

    /// The latest load-cell reading (N along the heading, positive pulls).
    pub fn force(&self) -> f64 {
        self.gripper.force.map(|f| f.0).unwrap_or(0.0)
    }

    fn wheels(&mut self, v: f64, w: f64) -> Result<()> {
        let b = self.robot.file.base.wheel_base;
        self.base.command(v - w * b / 2.0, v + w * b / 2.0, self.clock.now())
    }

    /// Stop the wheels (a command, so the command watchdog stays quiet).
    pub fn hold_still(&mut self) -> Result<()> {
        self.wheels(0.0, 0.0)
    }

    /// Drive to `goal` `(x, y, heading)` through `waypoints` (turn, drive, turn), within `timeout`.
    pub fn drive_to(&mut self, waypoints: &[Point], goal: [f64; 3], timeout: Duration) -> Result<()> {
        self.drive_within(waypoints, goal, timeout, None).map(|_| ())
    }

    /// [`Pam::drive_to`] that, given a `budget`, stops the base wherever it is once that much time has
    /// passed; returns whether it reached `goal` (a timeout is still an error).
    pub fn drive_within(
        &mut self,
        waypoints: &[Point],
        goal: [f64; 3],
        timeout: Duration,
        budget: Option<Duration>,
    ) -> Result<bool> {
        let end = self.clock.now() + timeout;
        let stop = budget.map(|b| self.clock.now() + b);
        let vmax = self.robot.file.limits.max_speed;
        let mut targets: Vec<Point> = waypoints.to_vec();
        targets.push([goal[0], goal[1]]);
        let mut k = 0;
        loop {
            self.tick()?;
            if self.clock.now() >= end {
                self.hold_still()?;
                return Err(RobotError::Timeout {
                    what: format!("the robot to reach {goal:?}"),
                    waited: timeout,
                });
            }
            if stop.is_some_and(|t| self.clock.now() >= t) {
                self.hold_still()?;
                return Ok(false);
            }
            let p = self.robot_pose()?;
            let t = targets[k];
            let (dx, dy) = (t[0] - p[0], t[1] - p[1]);
            let d = dx.hypot(dy);
            let last = k + 1 == targets.len();
            let tol = if last { POSE_TOLERANCE.0 } else { 0.05 };
            if d > tol {
                let err = wrap_angle(dy.atan2(dx) - p[2]);
                // close to the goal, back up rather than turn round
                let (err, dir) = if last && d < 0.1 && err.abs() > std::f64::consts::FRAC_PI_2 {
                    (wrap_angle(err + std::f64::consts::PI), -1.0)
                } else {
                    (err, 1.0)
                };
                let w = (3.0 * err).clamp(-1.5, 1.5);
                let v = if err.abs() > 0.35 {
                    0.0
                } else {
                    dir * (1.5 * d).min(vmax) * err.cos()
                };
                self.wheels(v, w)?;
            } else if !last {
                k += 1;
            } else {
                let eh = wrap_angle(goal[2] - p[2]);
                if eh.abs() <= POSE_TOLERANCE.1 {
                    self.hold_still()?;
                    return Ok(true);
                }
                let w = (3.0 * eh).clamp(-1.5, 1.5);
                let w = if w.abs() < 0.15 { 0.15 * w.signum() } else { w };
                self.wheels(0.0, w)?;
            }
            self.clock.sleep(PERIOD);
        }
    }

    fn wait_grasp(&mut self, want: &[GraspState], timeout: Duration) -> Result<GraspState> {
        let end = self.clock.now() + timeout;
        loop {
            self.tick()?;
            self.hold_still()?;
            if let Some(s) = self.gripper.state {
                if want.contains(&s) {
                    return Ok(s);
                }
            }
            if self.clock.now() >= end {
                return Err(RobotError::Timeout {
                    what: format!("the gripper to be {want:?} (it is {:?})", self.gripper.state),
                    waited: timeout,
                });
            }
            self.clock.sleep(PERIOD);
        }
    }

    /// Close the fingers; Ok once holding a leg, an error if they closed on nothing (then reopened).
    pub fn grasp(&mut self) -> Result<()> {
        self.gripper.send(GripperRequest::Close)?;
        match self.wait_grasp(&[GraspState::Holding, GraspState::Empty], Duration::from_secs(5))? {
            GraspState::Holding => Ok(()),
            _ => {
                self.release()?;
                Err(RobotError::protocol(
                    "gripper",
                    "closed on nothing: no leg between the fingers",
                ))
            }
        }
    }

    /// Open the fingers and wait until open.
    pub fn release(&mut self) -> Result<()> {
        self.gripper.send(GripperRequest::Open)?;
        self.wait_grasp(&[GraspState::Open], Duration::from_secs(5))?;
        Ok(())
    }

    /// Drive straight along the heading by `distance` (negative: backward).
    pub fn straight(&mut self, distance: f64, timeout: Duration) -> Result<()> {
        let start = self.robot_pose()?;
        let end = self.clock.now() + timeout;
        let v = 0.1 * distance.signum();
        loop {
            self.tick()?;
            let p = self.robot_pose()?;
            if (p[0] - start[0]).hypot(p[1] - start[1]) >= distance.abs() || self.clock.now() >= end {
                return self.hold_still();
            }
            self.wheels(v, 0.0)?;
            self.clock.sleep(PERIOD);
        }
    }

    /// What the force laws see of the held `leg` now.
    fn held(&self, leg: &Leg) -> Result<HeldLeg> {
        Ok(HeldLeg {
            pose: self.robot_pose()?,
            object: self.object_state()?,
            at: leg.at,
        })
    }

    fn law(&self) -> ForceLaw {
        ForceLaw::of(&self.robot.file)
    }

    /// One control step of force control at the held `leg`: `wanted` is the force on the object
    /// (N, world frame); only its component along the heading can be applied
    /// ([`ForceLaw::step_command`]).
    pub fn force_step(&mut self, leg: &Leg, wanted: [f64; 2]) -> Result<()> {
        let (v, w) = self.law().step_command(&self.held(leg)?, wanted, -self.force());
        self.wheels(v, w)
    }

    /// One control step of hybrid force/motion control at the held `leg` following a plan
    /// ([`ForceLaw::track_command`]): along the heading (the load cell's axis) the same admittance as
    /// [`Pam::force_step`] on the heading component of `wanted`; across it (which the one-axis cell
    /// cannot measure) the gripper point follows the plan's predicted leg motion `target` =
    /// (position, velocity), world frame, with gain [`TRACK_GAIN`]. The base drives its gripper point
    /// (`gripper.offset` ahead of the axle) with `v = u . h` and `w = (u . h_perp) / offset`, so both
    /// components of the gripper's velocity `u` are commanded (a differential-drive base controls any
    /// point ahead of its axle).
    pub fn force_track(&mut self, leg: &Leg, wanted: [f64; 2], target: ([f64; 2], [f64; 2])) -> Result<()> {
        let (v, w) = self
            .law()
            .track_command(&self.held(leg)?, wanted, -self.force(), target);
        self.wheels(v, w)
    }

    /// Stop, and leave the base passive.
    pub fn shutdown(&mut self) -> Result<()> {
        self.base.shutdown()
    }
}

/// Connect to the real PAM the robot file names: the Create 2 (`base.port`), the gripper board
/// (`gripper.port`) and the tracker (`tracker.line`, else `tracker.natnet`), for the object `object`.
pub fn connect(robot: &RobotDesc, object: &str) -> Result<Pam> {
    use super::pose_feed::PoseFeed;
    use super::tracker::{BodyMap, NatNetSource, PoseSource};
    let map = BodyMap::from_robot(&robot.file, object)?;
    let t = robot
        .file
        .tracker
        .as_ref()
        .expect("BodyMap::from_robot checked the tracker section");
    let source: Box<dyn PoseSource> = match (&t.line, &t.natnet) {
        (Some(l), _) => Box::new(PoseFeed::open(&l.path)?),
        (None, Some(n)) => Box::new(NatNetSource::from_robot(n)?),
        (None, None) => {
            return Err(RobotError::Config {
                key: "tracker".into(),
                reason: "needs `natnet` or `line`".into(),
            })
        }
    };
    let mut driver = Create2Driver::open(super::create2::driver::Create2Config::from_robot(&robot.file)?)?;
    let end = Instant::now() + Duration::from_secs(10);
    while !driver.ready() {
        if Instant::now() >= end {
            return Err(RobotError::Timeout {
                what: "the Create 2 to stream its sensors".into(),
                waited: Duration::from_secs(10),
            });
        }
        driver.poll()?;
        std::thread::sleep(Duration::from_millis(2));
    }
    let gripper = GripperDriver::from_robot(&robot.file)?;
    let safe = SafeBase::new(driver, super::safety::SafetyConfig::from_robot(&robot.file));
    Ok(Pam::new(safe, gripper, Tracker::new(source, map), robot.clone()))
}

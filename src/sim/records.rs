//! The simulator's settings and what a run records: each MPC step, each fine step, why it ended.

use super::control::SolveStat;
use super::SimError;
use crate::geometry::Point;

/// Simulator settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSettings {
    /// MPC step (s): how long each action is held. Use the planner's `dt`.
    pub dt: f64,
    /// Fine integration step of the true object (s). Default 1/120.
    pub fine_dt: f64,
    /// Simulated-time limit (s). Default 300.
    pub max_time: f64,
    /// Process noise sd added to the linear velocities per `1 / noise_hz` seconds (m/s). Default 0.003.
    pub noise_v: f64,
    /// Process noise sd added to the angular velocity per `1 / noise_hz` seconds (rad/s). Default 0.01.
    pub noise_w: f64,
    /// The rate the noise sds are stated for (Hz): a step of `h` seconds adds the sds times
    /// `sqrt(h noise_hz)`, so the noise's spread per second does not depend on the fine step (a random
    /// walk in the velocities). Default 120, the default fine step: each fine step adds the sds. The
    /// trial generator (`simulate-trials`) adds its noise at every 1.2 kHz row; `noise_hz: 1200` gives
    /// the simulated walker that spread (ten times the variance per second; BENCHMARKS.md has what it
    /// does to the closed loop).
    pub noise_hz: f64,
    /// Motion-capture noise sd on the observed position (m). Default 1e-4.
    pub obs_pose: f64,
    /// Motion-capture noise sd on the observed heading (rad). Default 5e-4.
    pub obs_heading: f64,
    /// Start-pose jitter sd per seed: position (m) and heading (rad). Default (0.02, 0.05).
    pub start_jitter: (f64, f64),
    /// Time to release and close the gripper on a new leg (s). Default 1.0.
    pub grasp_time: f64,
    /// Before releasing a leg to grasp another, or after a push or pull that the clearance guard
    /// stopped, the robot damps the object's motion with the leg it holds for at most this long (s);
    /// 0 releases at once and lets the object roll on. Default 3, as `pamkit run`'s
    /// [`BRAKE_TIME`](crate::robot::run::BRAKE_TIME).
    pub brake_time: f64,
    /// Consecutive stay-put steps after which the run ends as stuck. Default 10.
    pub max_stay_put: usize,
    /// Holding nothing, the robot drives its way to a grasp for at most one MPC step, and the next
    /// step plans the way again from where it is (a receding horizon on the travel too); false drives
    /// the whole way first. Default true.
    pub replan_travel: bool,
    /// Static friction: an object that no force acts on (the robot holds no leg) and that is at rest
    /// ([`at_rest`](crate::robot::force_law::at_rest): slower than 0.02 m/s and 0.05 rad/s, the brake's
    /// own end) stays at rest, its velocities set to zero, and no process noise is drawn for it. The
    /// model's friction is viscous and it has none against turning, so without this an untouched object
    /// drifts, and spins without end, under the noise alone (on `scenes/bedside.yaml` seed 18 the
    /// untouched walker turned 2.7 rad while the robot drove to it; BENCHMARKS.md). The noise stays on
    /// every pushed, pulled, braked or coasting motion. Default true; false puts the noise on the
    /// untouched object too.
    pub hold_at_rest: bool,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            dt: 0.5,
            fine_dt: 1.0 / 120.0,
            max_time: 300.0,
            noise_v: 0.003,
            noise_w: 0.01,
            noise_hz: 120.0,
            obs_pose: 1e-4,
            obs_heading: 5e-4,
            start_jitter: (0.02, 0.05),
            grasp_time: 1.0,
            brake_time: crate::robot::run::BRAKE_TIME,
            max_stay_put: 10,
            replan_travel: true,
            hold_at_rest: true,
        }
    }
}

impl SimSettings {
    /// Checks the ranges of every field.
    pub fn validate(&self) -> Result<(), SimError> {
        let pos = [
            ("dt", self.dt),
            ("fine_dt", self.fine_dt),
            ("max_time", self.max_time),
            ("noise_hz", self.noise_hz),
        ];
        for (k, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(SimError::Settings(format!("{k} = {v} must be finite and > 0")));
            }
        }
        let nonneg = [
            ("noise_v", self.noise_v),
            ("noise_w", self.noise_w),
            ("obs_pose", self.obs_pose),
            ("obs_heading", self.obs_heading),
            ("start_jitter.0", self.start_jitter.0),
            ("start_jitter.1", self.start_jitter.1),
            ("grasp_time", self.grasp_time),
            ("brake_time", self.brake_time),
        ];
        for (k, v) in nonneg {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::Settings(format!("{k} = {v} must be finite and >= 0")));
            }
        }
        if self.fine_dt > self.dt {
            return Err(SimError::Settings(format!(
                "fine_dt = {} must not exceed dt = {}",
                self.fine_dt, self.dt
            )));
        }
        Ok(())
    }
}

/// One MPC step as it ran.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    /// Step index.
    pub k: usize,
    /// Simulated time at the step's start (s).
    pub t: f64,
    /// The true object state at the start.
    pub state: [f64; 6],
    /// The held leg after the step (`None` while staying put without a grasp).
    pub leg: Option<usize>,
    /// The commanded world-frame force (N); what reached the object at each fine step (its component
    /// along the base's line to the leg) is [`TracePoint::force`].
    pub force: [f64; 2],
    /// The stay-put reason, if the controller stayed put.
    pub stay_put: Option<String>,
    /// All MIQP time of the step (ms).
    pub solve_ms: f64,
    /// All B&B nodes of the step.
    pub nodes: u64,
    /// Each MIQP of the step.
    pub solves: Vec<SolveStat>,
    /// The robot's travel to a new grasp during the step (m).
    pub travel: f64,
    /// Time spent braking the object with the old leg before releasing it (s).
    pub brake: f64,
    /// The step's duration including braking, travel and re-grasp (s).
    pub duration: f64,
    /// The smallest object clearance during the step (m).
    pub clearance: f64,
    /// The smallest robot clearance during the step (m).
    pub robot_clearance: f64,
    /// The largest distance of the robot's base behind its commanded pose while it held a leg during
    /// the step (m): the wheels could not follow.
    pub robot_lag: f64,
}

/// One fine step of the trace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracePoint {
    /// Time (s).
    pub t: f64,
    /// True object state.
    pub state: [f64; 6],
    /// Robot pose.
    pub robot: [f64; 3],
    /// The world-frame force the robot applied to the object at the end of the step that ended here (N):
    /// the gripper's spring-damper under the executor's force control (zero when nothing is held).
    pub force: [f64; 2],
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The object is inside the goal region.
    Reached,
    /// The simulated-time limit.
    TimeLimit,
    /// Too many consecutive stay-put steps.
    Stuck,
    /// An observer ended the run.
    Observer,
}

impl StopReason {
    /// A short name.
    pub fn name(&self) -> &'static str {
        match self {
            StopReason::Reached => "reached",
            StopReason::TimeLimit => "time_limit",
            StopReason::Stuck => "stuck",
            StopReason::Observer => "observer",
        }
    }
}

/// A finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimRun {
    /// Seed.
    pub seed: u64,
    /// Why it ended.
    pub stop: StopReason,
    /// Every MPC step.
    pub steps: Vec<StepRecord>,
    /// Every fine step (the first point is the start).
    pub trace: Vec<TracePoint>,
    /// Collision events of the object: fine steps where its footprint starts to overlap an obstacle or wall.
    pub object_collisions: usize,
    /// Collision events of the robot: fine steps where its disc starts to overlap an obstacle or wall.
    pub robot_collisions: usize,
    /// Fine steps spent in collision.
    pub collision_steps: usize,
    /// Smallest object clearance over the run (m).
    pub min_clearance: f64,
    /// Smallest robot clearance over the run (m).
    pub robot_min_clearance: f64,
    /// Simulated time (s).
    pub time: f64,
    /// Length of the object's path (m).
    pub path_length: f64,
    /// Changes from one held leg to another.
    pub leg_changes: usize,
    /// Steps the controller stayed put.
    pub stay_puts: usize,
    /// Fine steps in which holding the leg asked the robot's base for more than its wheels give
    /// (translation plus turn, see [`super::base`]): there the base lagged behind its commanded pose.
    pub robot_speed_violations: usize,
    /// The largest distance of the base behind its commanded pose while holding a leg (m).
    pub robot_max_lag: f64,
    /// Approaches to a grasp that stopped without grasping because the way to a grasp pose that moved
    /// with the object would have brought the robot's disc within the clearance guard of the scene.
    pub blocked_approaches: usize,
    /// Ways to a grasp cut at the end of their MPC step for the next step to plan again
    /// ([`SimSettings::replan_travel`]).
    pub replanned_travels: usize,
    /// Pushes or pulls ended early because the robot's disc came within the clearance guard of the
    /// scene; the robot then braked, let go and backed off, as `pamkit run` does.
    pub crowded_stops: usize,
}

impl SimRun {
    /// Whether the goal region was reached.
    pub fn reached(&self) -> bool {
        self.stop == StopReason::Reached
    }

    /// All collision events (object and robot).
    pub fn collisions(&self) -> usize {
        self.object_collisions + self.robot_collisions
    }

    /// The object's path (x, y) at every fine step.
    pub fn path(&self) -> Vec<Point> {
        self.trace.iter().map(|p| [p.state[0], p.state[1]]).collect()
    }
}

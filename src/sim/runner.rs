//! The closed loop: a [`Controller`] (the planner, or a scripted one in tests) decides every MPC step;
//! the true object moves by the compiled model's rigid-body `step` at a fine time step with process
//! noise; the robot drives to a new grasp at its speed limit when the leg changes; every fine step is
//! checked for collisions in the [`World`]. [`Observer`]s see each step before and after it runs.

use std::ops::ControlFlow;

use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

use super::world::World;
use super::SimError;
use crate::describe::{ObjectDesc, RobotDesc, SceneDesc};
use crate::geometry::Point;
use crate::model::{grasp_world, CompiledModel};
use crate::plan::legs::grasp_pose;
use crate::plan::{PlanStatus, Planner};

/// One MIQP solve of a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveStat {
    /// Wall-clock time (ms).
    pub ms: f64,
    /// Branch-and-bound nodes.
    pub nodes: u64,
}

/// What the controller decided for one MPC step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Action {
    /// The leg to hold (`None`: stay put).
    pub leg: Option<usize>,
    /// The world-frame force held over the step (N).
    pub force: [f64; 2],
    /// The robot's path to the leg's pre-grasp pose (used when the leg changes).
    pub robot_path: Vec<Point>,
    /// Why the controller stays put, if it does.
    pub stay_put: Option<String>,
    /// Each MIQP solved for this step.
    pub solves: Vec<SolveStat>,
}

/// Decides each MPC step from the observed object state, the robot's pose and the held leg.
pub trait Controller {
    /// The action for the next step.
    fn act(&mut self, object: &[f64; 6], robot: &[f64; 3], grasped: Option<usize>) -> Action;
}

impl Controller for Planner {
    fn act(&mut self, object: &[f64; 6], robot: &[f64; 3], grasped: Option<usize>) -> Action {
        let plan = self.plan(object, robot, grasped);
        let solves = plan
            .stats
            .iter()
            .map(|s| SolveStat {
                ms: s.time_s * 1e3,
                nodes: s.nodes,
            })
            .collect();
        match plan.status {
            PlanStatus::Ok => Action {
                leg: plan.leg,
                force: plan.force,
                robot_path: plan.robot_path,
                stay_put: None,
                solves,
            },
            PlanStatus::StayPut { reason } => Action {
                stay_put: Some(reason),
                solves,
                ..Action::default()
            },
        }
    }
}

/// Sees the loop's steps; both methods default to doing nothing.
pub trait Observer {
    /// Called before step `k` is planned; `Break` ends the run there (not reached).
    fn before_step(
        &mut self,
        _k: usize,
        _observed: &[f64; 6],
        _robot: &[f64; 3],
        _grasped: Option<usize>,
    ) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
    /// Called after step `k` ran.
    fn after_step(&mut self, _record: &StepRecord) {}
}

/// An observer that does nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoObserver;
impl Observer for NoObserver {}

/// Simulator settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSettings {
    /// MPC step (s): how long each action is held. Use the planner's `dt`.
    pub dt: f64,
    /// Fine integration step of the true object (s). Default 1/120.
    pub fine_dt: f64,
    /// Simulated-time limit (s). Default 300.
    pub max_time: f64,
    /// Process noise sd added to each linear velocity update of a fine step (m/s). Default 0.003.
    pub noise_v: f64,
    /// Process noise sd added to each angular velocity update of a fine step (rad/s). Default 0.01.
    pub noise_w: f64,
    /// Motion-capture noise sd on the observed position (m). Default 1e-4.
    pub obs_pose: f64,
    /// Motion-capture noise sd on the observed heading (rad). Default 5e-4.
    pub obs_heading: f64,
    /// Start-pose jitter sd per seed: position (m) and heading (rad). Default (0.02, 0.05).
    pub start_jitter: (f64, f64),
    /// Time to release and close the gripper on a new leg (s). Default 1.0.
    pub grasp_time: f64,
    /// Before releasing a leg to grasp another, the robot damps the object's motion with the old leg
    /// for at most this long (s); 0 releases at once and lets the object roll on. Default 3.
    pub brake_time: f64,
    /// Consecutive stay-put steps after which the run ends as stuck. Default 10.
    pub max_stay_put: usize,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            dt: 0.5,
            fine_dt: 1.0 / 120.0,
            max_time: 300.0,
            noise_v: 0.003,
            noise_w: 0.01,
            obs_pose: 1e-4,
            obs_heading: 5e-4,
            start_jitter: (0.02, 0.05),
            grasp_time: 1.0,
            brake_time: 3.0,
            max_stay_put: 10,
        }
    }
}

impl SimSettings {
    /// Checks the ranges of every field.
    pub fn validate(&self) -> Result<(), SimError> {
        let pos = [("dt", self.dt), ("fine_dt", self.fine_dt), ("max_time", self.max_time)];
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
    /// The applied world-frame force (N).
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
    /// Fine steps in which holding the leg moved the robot's base faster than `base.max_wheel_speed`
    /// (a switch between pushing and pulling moves the base to the leg's other side at once).
    pub robot_speed_violations: usize,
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

/// The simulated world: scene, object, robot and the object's true dynamics.
#[derive(Debug)]
pub struct Simulator {
    scene: SceneDesc,
    object: ObjectDesc,
    robot: RobotDesc,
    model: CompiledModel,
    theta: Vec<f64>,
    world: World,
    settings: SimSettings,
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

struct Loop<'a> {
    sim: &'a Simulator,
    rng: StdRng,
    s: [f64; 6],
    robot: [f64; 3],
    t: f64,
    run: SimRun,
    in_collision: (bool, bool),
    rigid: Option<[f64; 3]>,
    noise: (Normal<f64>, Normal<f64>),
}

impl Loop<'_> {
    /// One fine step of the object under `force` at `leg` (none: no force); the robot is at `robot`.
    fn fine(&mut self, leg: Option<usize>, force: [f64; 2], h: f64, clear: &mut (f64, f64)) -> Result<(), SimError> {
        let sim = self.sim;
        let (f, g) = match leg {
            Some(l) => (force, grasp_world(&self.s, sim.object.legs[l].at)),
            None => ([0.0; 2], [self.s[0], self.s[1]]),
        };
        let mut n = sim.model.step(&sim.theta, &self.s, f, g, h)?;
        n[3] += self.noise.0.sample(&mut self.rng);
        n[4] += self.noise.0.sample(&mut self.rng);
        n[5] += self.noise.1.sample(&mut self.rng);
        if n.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Diverged { t: self.t });
        }
        self.run.path_length += (n[0] - self.s[0]).hypot(n[1] - self.s[1]);
        self.s = n;
        self.t += h;
        if let Some(l) = leg {
            let before = self.robot;
            self.robot = match self.rigid {
                // braking: the base keeps its place and heading relative to the object
                Some(rel) => {
                    let (sn, cs) = (self.s[2].sin(), self.s[2].cos());
                    [
                        self.s[0] + cs * rel[0] - sn * rel[1],
                        self.s[1] + sn * rel[0] + cs * rel[1],
                        self.s[2] + rel[2],
                    ]
                }
                None => grasp_pose(&self.s, &sim.object.legs[l], sim.robot.file.gripper.offset, force),
            };
            // the base follows the grasp pose rigidly: flag where that asks for more than its wheels give
            let v = (self.robot[0] - before[0]).hypot(self.robot[1] - before[1]) / h;
            if v > sim.robot.file.base.max_wheel_speed + 1e-9 {
                self.run.robot_speed_violations += 1;
            }
        }
        let oc = sim.world.object(&self.s);
        let rc = sim.world.robot([self.robot[0], self.robot[1]]);
        if oc.collides || rc.collides {
            self.run.collision_steps += 1;
        }
        if oc.collides && !self.in_collision.0 {
            self.run.object_collisions += 1;
        }
        if rc.collides && !self.in_collision.1 {
            self.run.robot_collisions += 1;
        }
        self.in_collision = (oc.collides, rc.collides);
        clear.0 = clear.0.min(oc.distance);
        clear.1 = clear.1.min(rc.distance);
        self.run.trace.push(TracePoint {
            t: self.t,
            state: self.s,
            robot: self.robot,
        });
        Ok(())
    }

    /// Holds (`leg`, `force`) or coasts for `duration` in fine steps.
    fn hold(
        &mut self,
        leg: Option<usize>,
        force: [f64; 2],
        duration: f64,
        clear: &mut (f64, f64),
    ) -> Result<(), SimError> {
        let n = (duration / self.sim.settings.fine_dt).round().max(1.0) as usize;
        for _ in 0..n {
            self.fine(leg, force, duration / n as f64, clear)?;
        }
        Ok(())
    }

    /// Still holding `leg`, damps the leg's velocity with up to the robot's force limit until the object
    /// is nearly at rest (or `brake_time` has passed); the base moves rigidly with the object.
    fn brake(&mut self, leg: usize, clear: &mut (f64, f64)) -> Result<(), SimError> {
        let sim = self.sim;
        let st = &sim.settings;
        let (sn, cs) = (self.s[2].sin(), self.s[2].cos());
        let d = [self.robot[0] - self.s[0], self.robot[1] - self.s[1]];
        self.rigid = Some([cs * d[0] + sn * d[1], -sn * d[0] + cs * d[1], self.robot[2] - self.s[2]]);
        let umax = sim.robot.file.limits.max_force;
        let gain = umax / sim.robot.file.limits.max_speed.max(1e-3);
        let mut t = 0.0;
        while t < st.brake_time - 1e-12 {
            let s = self.s;
            if s[3].hypot(s[4]) < 0.02 && s[5].abs() < 0.05 {
                break;
            }
            let g = grasp_world(&s, sim.object.legs[leg].at);
            let v = [s[3] - s[5] * (g[1] - s[1]), s[4] + s[5] * (g[0] - s[0])];
            let mut f = [-gain * v[0], -gain * v[1]];
            let n = f[0].hypot(f[1]);
            if n > umax {
                f = [f[0] * umax / n, f[1] * umax / n];
            }
            let r = self.fine(Some(leg), f, st.fine_dt, clear);
            t += st.fine_dt;
            if r.is_err() {
                self.rigid = None;
                return r;
            }
        }
        self.rigid = None;
        Ok(())
    }

    /// Drives the robot along `path` at its speed while the object coasts; returns the distance.
    fn travel(&mut self, path: &[Point], clear: &mut (f64, f64)) -> Result<f64, SimError> {
        let sim = self.sim;
        let speed = sim.robot.file.limits.max_speed.min(sim.robot.file.base.max_wheel_speed);
        let h = sim.settings.fine_dt;
        let mut dist = 0.0;
        let start = [self.robot[0], self.robot[1]];
        let pts: Vec<Point> = std::iter::once(start).chain(path.iter().copied()).collect();
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            if len < 1e-9 {
                continue;
            }
            let heading = (b[1] - a[1]).atan2(b[0] - a[0]);
            let n = (len / (speed * h)).ceil().max(1.0) as usize;
            for i in 1..=n {
                let f = i as f64 / n as f64;
                self.robot = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), heading];
                self.fine(None, [0.0; 2], len / n as f64 / speed, clear)?;
            }
            dist += len;
        }
        Ok(dist)
    }
}

impl Simulator {
    /// A simulator of `object` in `scene` moved by `robot`, whose true dynamics are `model` with
    /// parameters `theta` (all of the model's parameters, physical units).
    pub fn new(
        scene: &SceneDesc,
        object: &ObjectDesc,
        robot: &RobotDesc,
        model: CompiledModel,
        theta: Vec<f64>,
        settings: SimSettings,
    ) -> Result<Self, SimError> {
        settings.validate()?;
        if theta.len() != model.layout().len() {
            return Err(SimError::Settings(format!(
                "the true parameter vector has {} entries, the model {}",
                theta.len(),
                model.layout().len()
            )));
        }
        let world = World::new(scene, &object.footprint, robot.file.base.radius)?;
        Ok(Self {
            scene: scene.clone(),
            object: object.clone(),
            robot: robot.clone(),
            model,
            theta,
            world,
            settings,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &SimSettings {
        &self.settings
    }

    /// The collision world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Whether state `s` is inside the scene's goal region (position and heading tolerance).
    pub fn in_goal(&self, s: &[f64; 6]) -> bool {
        let g = &self.scene.file.goal;
        (s[0] - g.pose[0]).hypot(s[1] - g.pose[1]) <= g.tolerance.position
            && wrap(s[2] - g.pose[2]).abs() <= g.tolerance.heading
    }

    /// Runs the closed loop from the scene's start poses with noise seeded by `seed`.
    pub fn run(&self, ctrl: &mut dyn Controller, obs: &mut dyn Observer, seed: u64) -> Result<SimRun, SimError> {
        let st = &self.settings;
        let mut rng = StdRng::seed_from_u64(seed);
        let normal = |sd: f64| Normal::new(0.0, sd).map_err(|e| SimError::Settings(format!("noise sd {sd}: {e}")));
        let (jp, jh) = (normal(st.start_jitter.0)?, normal(st.start_jitter.1)?);
        let s0 = self.scene.file.object.start;
        let s = [
            s0[0] + jp.sample(&mut rng),
            s0[1] + jp.sample(&mut rng),
            s0[2] + jh.sample(&mut rng),
            0.0,
            0.0,
            0.0,
        ];
        let mut lp = Loop {
            sim: self,
            noise: (normal(st.noise_v)?, normal(st.noise_w)?),
            rng,
            s,
            robot: self.scene.file.robot.start,
            t: 0.0,
            in_collision: (false, false),
            rigid: None,
            run: SimRun {
                seed,
                stop: StopReason::TimeLimit,
                steps: Vec::new(),
                trace: Vec::new(),
                object_collisions: 0,
                robot_collisions: 0,
                collision_steps: 0,
                min_clearance: f64::INFINITY,
                robot_min_clearance: f64::INFINITY,
                time: 0.0,
                path_length: 0.0,
                leg_changes: 0,
                stay_puts: 0,
                robot_speed_violations: 0,
            },
        };
        lp.run.trace.push(TracePoint {
            t: 0.0,
            state: s,
            robot: lp.robot,
        });
        let (op, oh) = (normal(st.obs_pose)?, normal(st.obs_heading)?);
        let mut grasped: Option<usize> = None;
        let mut stay_run = 0;
        let mut k = 0;
        let stop = loop {
            if self.in_goal(&lp.s) {
                break StopReason::Reached;
            }
            if lp.t >= st.max_time - 1e-9 {
                break StopReason::TimeLimit;
            }
            let mut seen = lp.s;
            seen[0] += op.sample(&mut lp.rng);
            seen[1] += op.sample(&mut lp.rng);
            seen[2] += oh.sample(&mut lp.rng);
            if obs.before_step(k, &seen, &lp.robot, grasped).is_break() {
                break StopReason::Observer;
            }
            let act = ctrl.act(&seen, &lp.robot, grasped);
            let (t0, state0) = (lp.t, lp.s);
            let mut clear = (f64::INFINITY, f64::INFINITY);
            let mut travel = 0.0;
            let mut brake = 0.0;
            match act.leg {
                Some(l) if act.stay_put.is_none() && l < self.object.legs.len() => {
                    stay_run = 0;
                    if grasped != Some(l) {
                        if let Some(old) = grasped {
                            lp.run.leg_changes += 1;
                            if st.brake_time > 0.0 {
                                let t = lp.t;
                                lp.brake(old, &mut clear)?;
                                brake = lp.t - t;
                            }
                        }
                        travel = lp.travel(&act.robot_path, &mut clear)?;
                        lp.hold(None, [0.0; 2], st.grasp_time.max(st.fine_dt), &mut clear)?;
                        grasped = Some(l);
                    }
                    lp.hold(Some(l), act.force, st.dt, &mut clear)?;
                }
                _ => {
                    stay_run += 1;
                    lp.run.stay_puts += 1;
                    lp.hold(None, [0.0; 2], st.dt, &mut clear)?;
                }
            }
            lp.run.min_clearance = lp.run.min_clearance.min(clear.0);
            lp.run.robot_min_clearance = lp.run.robot_min_clearance.min(clear.1);
            let rec = StepRecord {
                k,
                t: t0,
                state: state0,
                leg: grasped,
                force: if act.stay_put.is_none() { act.force } else { [0.0; 2] },
                stay_put: act.stay_put.clone(),
                solve_ms: act.solves.iter().map(|s| s.ms).sum(),
                nodes: act.solves.iter().map(|s| s.nodes).sum(),
                solves: act.solves,
                travel,
                brake,
                duration: lp.t - t0,
                clearance: clear.0,
                robot_clearance: clear.1,
            };
            obs.after_step(&rec);
            lp.run.steps.push(rec);
            k += 1;
            if stay_run >= st.max_stay_put {
                break StopReason::Stuck;
            }
        };
        lp.run.stop = stop;
        lp.run.time = lp.t;
        Ok(lp.run)
    }
}

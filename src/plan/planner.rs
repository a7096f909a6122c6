//! The hybrid manipulation planner: one MPC step of the paper's Algorithm 1 with either leg strategy.
//!
//! Per call of [`Planner::plan`]:
//! 1. **Nominal trajectory**: the shortest collision-free path of the object's disc (footprint radius
//!    plus margin) to the goal ([`Workspace::shortest_path`]), resampled every `v_max dT`; headings go
//!    linearly (by arc length) from the current heading to the goal's, velocities are differences. No
//!    path means "stay put".
//! 2. **Linearisation** about the nominal with zero nominal force (so `A_t`, `d_t` do not depend on the
//!    leg): each MPC step is `ceil(dT / substep)` explicit-Euler model steps composed (the chain rule
//!    along the unforced sub-step rollout), because one Euler step of `dT = 0.5 s` is unstable for
//!    light, high-friction objects.
//! 3. **Target**: the goal when the nominal path is no longer than the horizon's reach `h dT v_max`,
//!    otherwise the nominal point at the horizon (its "carrot"), which keeps the horizon-limited MIQP
//!    from being trapped behind obstacles.
//! 4. **Obstacles**: the grown convex parts farther from the start than `sqrt 2 h dT v_max` (the reach
//!    under the per-axis speed limit) get no binaries.
//! 5. **Legs**: the graspable legs whose pre-grasp pose the robot can reach ([`cost_of_action`]).
//!    `Enumerate` solves one [`OptTraj`] per leg (leg fixed over the horizon, its cost of action a
//!    constant) and keeps the cheapest total, cheapest cost of action first: a leg whose cost of action
//!    alone reaches the best total so far is skipped (the trajectory cost is a sum of squares) and the
//!    others get that total as the MIQP's cutoff. `Binaries` solves one with one-hot leg binaries, the
//!    costs of action on the first step's binaries and a switching cost `regrasp_cost + travel_weight *
//!    d_min` (`d_min` the shortest distance between two pre-grasp poses) per later change. It is first
//!    seeded by the single-leg problem of the held leg (holding none, the leg cheapest to reach), whose
//!    solution, embedded in the joint problem, is its first incumbent; when one switch costs at least that
//!    seed's total no switching point can beat it, so the joint optimum holds one leg and is found
//!    exactly as the other legs' single-leg problems with cutoff (the same objective), without the
//!    joint MIQP.
//!    A leg change is not instantaneous: the object coasts unheld while the robot travels and
//!    re-grasps, so a change whose predicted coast leaves the free space is dropped
//!    ([`PlannerSettings::check_change_drift`]) unless nothing else is feasible.
//!    **Robot clearance**: each leg's problem carries linear rows that keep the robot's disc at its
//!    grasp pose in the free space ([`super::robot_clearance`], [`PlannerSettings::robot_clearance`]),
//!    about the leg's previous solution or the nominal path; a solution whose true grasp poses leave the
//!    free space is solved once more about itself with the offending steps' force lines locked to clear
//!    ones. Should no leg be feasible with the rows, the step is planned without them.
//! 6. **Warm start**: the previous call's chosen solution (per leg for `Enumerate`) shifted by one step
//!    gives the binaries of the first incumbent; should it not be feasible (or a leg have none of its
//!    own), the previous plan's path and then the nominal path are tried.
//! 7. **Safety**: only `Optimal` or a limit with an incumbent is executed, and only when every predicted
//!    position is outside every grown obstacle part and the robot's disc at the executed step's grasp
//!    poses is clear ([`PlannerSettings::robot_check_steps`]); anything else is [`PlanStatus::StayPut`].

use std::time::Duration;

use nalgebra::{SMatrix, SVector};

use super::geometry::distance_to_polygon;
use super::legs::{cost_of_action, grasp_pose, push_or_pull, robot_workspace, GraspApproach, PushPull};
use super::nominal::{path_length, resample, Workspace};
use super::opt_traj::{step_limit, ForceLimit, LegTerm, ObstaclePart, OptTraj, OptTrajSolution, OptTrajSpec, Weights};
use super::robot_clearance::{clear_line, clearance_rows, Corridor, ForceLine, RobotRef};
use crate::describe::{ObjectDesc, RobotDesc, SceneDesc};
use crate::geometry::Point;
use crate::miqp::{MiqpSolver, Settings, Status, WarmStart};
use crate::model::{grasp_world, CompiledModel};

/// How the leg is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegStrategy {
    /// One MIQP per graspable leg plus its cost of action (the paper's Algorithm 1).
    Enumerate,
    /// One MIQP with one-hot leg binaries per step (the default).
    Binaries,
}

/// Planner settings; make them with [`PlannerSettings::default`] or [`PlannerSettingsBuilder`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSettings {
    /// MPC horizon `h` in steps. Default 10.
    pub horizon: usize,
    /// MPC step `dT` (s). Default 0.5.
    pub dt: f64,
    /// Model sub-step used to build each step's dynamics (s). Default 0.05.
    pub substep: f64,
    /// Cost weights. Default [`Weights::default`].
    pub weights: Weights,
    /// Leg strategy. Default [`LegStrategy::Binaries`].
    pub strategy: LegStrategy,
    /// Wall-clock limit of each MIQP. Default 0.5 s (the paper's).
    pub time_limit: Duration,
    /// Extra growth of the obstacles beyond the object's footprint radius (m). Default 0.05.
    pub margin: f64,
    /// Turn-rate limit of the object (rad/s). Default 1.0.
    pub omega_max: f64,
    /// Force-limit shape. Default [`ForceLimit::Round`].
    pub force_limit: ForceLimit,
    /// Use the previous call's solution as warm start. Default true.
    pub warm_start: bool,
    /// Candidates strong-branched per B&B node ([`crate::miqp::Settings::strong_branching`]). Default 0:
    /// on the shipped scenes each strong-branching relaxation costs as much as a node and the
    /// pseudocost averages branch about as well (BENCHMARKS.md, planner section).
    pub strong_branching: usize,
    /// `Binaries` only: first solve the single-leg problem of the held leg (or, holding none, of the
    /// leg cheapest to reach) and give its solution to the joint search as a starting incumbent, so the
    /// joint problem always has one when that leg's problem is feasible. Default true.
    pub seed_binaries: bool,
    /// How many horizon steps of a solution must keep the robot's disc at its grasp pose clear of the
    /// scene ([`Planner::robot_collision`]); a solution that fails is rejected like one entering a
    /// grown obstacle (with [`PlannerSettings::robot_clearance`] after one re-solve about it). Default 1:
    /// the executed step, at its start and end. 0 turns the check off.
    pub robot_check_steps: usize,
    /// Constrain the robot's disc at its grasp pose to the free space in the MIQP itself, by linear
    /// rows about a reference ([`super::robot_clearance`]). Default true.
    pub robot_clearance: bool,
    /// Growth of the obstacles beyond the robot's radius (m) for its grasp poses and its travel between
    /// grasps. Default 0.02.
    pub robot_margin: f64,
    /// Drop a leg change when the object, coasting unheld while the robot travels to the new leg and
    /// re-grasps (travel at `min(limits.max_speed, base.max_wheel_speed)` plus
    /// [`PlannerSettings::regrasp_time`]), would leave its free space under the planner's model.
    /// Default true.
    pub check_change_drift: bool,
    /// Time to release a leg and grasp another (s), for [`PlannerSettings::check_change_drift`].
    /// Default 1.0 (the simulator's `grasp_time`).
    pub regrasp_time: f64,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            horizon: 10,
            dt: 0.5,
            substep: 0.05,
            weights: Weights::default(),
            strategy: LegStrategy::Binaries,
            time_limit: Duration::from_millis(500),
            margin: 0.05,
            omega_max: 1.0,
            force_limit: ForceLimit::Round,
            warm_start: true,
            strong_branching: 0,
            seed_binaries: true,
            robot_check_steps: 1,
            robot_clearance: true,
            robot_margin: 0.02,
            check_change_drift: true,
            regrasp_time: 1.0,
        }
    }
}

/// Builds validated [`PlannerSettings`]; each method sets the field of the same name.
#[derive(Debug, Clone, Default)]
pub struct PlannerSettingsBuilder {
    s: PlannerSettings,
}

impl PlannerSettingsBuilder {
    /// Starts from the defaults.
    pub fn new() -> Self {
        Self::default()
    }
    /// Sets [`PlannerSettings::horizon`].
    pub fn horizon(mut self, v: usize) -> Self {
        self.s.horizon = v;
        self
    }
    /// Sets [`PlannerSettings::dt`].
    pub fn dt(mut self, v: f64) -> Self {
        self.s.dt = v;
        self
    }
    /// Sets [`PlannerSettings::substep`].
    pub fn substep(mut self, v: f64) -> Self {
        self.s.substep = v;
        self
    }
    /// Sets [`PlannerSettings::weights`].
    pub fn weights(mut self, v: Weights) -> Self {
        self.s.weights = v;
        self
    }
    /// Sets [`PlannerSettings::strategy`].
    pub fn strategy(mut self, v: LegStrategy) -> Self {
        self.s.strategy = v;
        self
    }
    /// Sets [`PlannerSettings::time_limit`].
    pub fn time_limit(mut self, v: Duration) -> Self {
        self.s.time_limit = v;
        self
    }
    /// Sets [`PlannerSettings::margin`].
    pub fn margin(mut self, v: f64) -> Self {
        self.s.margin = v;
        self
    }
    /// Sets [`PlannerSettings::omega_max`].
    pub fn omega_max(mut self, v: f64) -> Self {
        self.s.omega_max = v;
        self
    }
    /// Sets [`PlannerSettings::force_limit`].
    pub fn force_limit(mut self, v: ForceLimit) -> Self {
        self.s.force_limit = v;
        self
    }
    /// Sets [`PlannerSettings::warm_start`].
    pub fn warm_start(mut self, v: bool) -> Self {
        self.s.warm_start = v;
        self
    }
    /// Sets [`PlannerSettings::strong_branching`].
    pub fn strong_branching(mut self, v: usize) -> Self {
        self.s.strong_branching = v;
        self
    }
    /// Sets [`PlannerSettings::seed_binaries`].
    pub fn seed_binaries(mut self, v: bool) -> Self {
        self.s.seed_binaries = v;
        self
    }
    /// Sets [`PlannerSettings::robot_check_steps`].
    pub fn robot_check_steps(mut self, v: usize) -> Self {
        self.s.robot_check_steps = v;
        self
    }
    /// Sets [`PlannerSettings::robot_margin`].
    pub fn robot_margin(mut self, v: f64) -> Self {
        self.s.robot_margin = v;
        self
    }
    /// Sets [`PlannerSettings::check_change_drift`].
    pub fn check_change_drift(mut self, v: bool) -> Self {
        self.s.check_change_drift = v;
        self
    }
    /// Sets [`PlannerSettings::regrasp_time`].
    pub fn regrasp_time(mut self, v: f64) -> Self {
        self.s.regrasp_time = v;
        self
    }
    /// Sets [`PlannerSettings::robot_clearance`].
    pub fn robot_clearance(mut self, v: bool) -> Self {
        self.s.robot_clearance = v;
        self
    }
    /// Validates and returns the settings.
    pub fn build(self) -> Result<PlannerSettings, String> {
        self.s.validate()?;
        Ok(self.s)
    }
}

impl PlannerSettings {
    /// Checks every field's range (the planner stays put with this reason when a field is out of range).
    pub fn validate(&self) -> Result<(), String> {
        let s = self;
        if s.horizon == 0 || s.horizon > 200 {
            return Err(format!("horizon {} must be in 1..=200", s.horizon));
        }
        for (name, v) in [("dt", s.dt), ("substep", s.substep), ("omega_max", s.omega_max)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} = {v} must be finite and > 0"));
            }
        }
        for (name, v) in [
            ("margin", s.margin),
            ("robot_margin", s.robot_margin),
            ("regrasp_time", s.regrasp_time),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} = {v} must be finite and >= 0"));
            }
        }
        let w = &s.weights;
        if w.terminal
            .iter()
            .chain(&w.smooth)
            .chain([&w.force_rate, &w.force])
            .any(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err("weights must be finite and >= 0".into());
        }
        Ok(())
    }
}

/// Whether the plan may be executed.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanStatus {
    /// A proven-feasible plan (optimal, or the best incumbent at the time limit).
    Ok,
    /// No plan is proven feasible: apply no force.
    StayPut {
        /// Why.
        reason: String,
    },
}

/// One MIQP solve's statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct MiqpStats {
    /// The leg (for `Enumerate`), `None` for the joint `Binaries` problem.
    pub leg: Option<usize>,
    /// How it ended.
    pub status: Status,
    /// Its objective, if it has an incumbent.
    pub objective: Option<f64>,
    /// Nodes solved.
    pub nodes: u64,
    /// Convex solves (relaxations, warm-start and heuristic solves, retries included).
    pub relaxations: u64,
    /// Wall-clock time (s).
    pub time_s: f64,
    /// Variables and binaries.
    pub size: (usize, usize),
    /// Whether the warm start became the first incumbent.
    pub warm_start_accepted: bool,
}

/// The cost parts of a plan.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CostParts {
    /// The trajectory cost (terminal, smoothness and force terms).
    pub trajectory: f64,
    /// The cost of action of the first step's leg.
    pub action: f64,
    /// Leg switches later in the horizon (`Binaries` only).
    pub switching: f64,
}

impl CostParts {
    /// The sum: the minimised objective.
    pub fn total(&self) -> f64 {
        self.trajectory + self.action + self.switching
    }
}

/// The result of one planning step.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Execute or stay put.
    pub status: PlanStatus,
    /// The leg to hold for the next step.
    pub leg: Option<usize>,
    /// Push or pull at that leg.
    pub push_or_pull: Option<PushPull>,
    /// The world-frame force for the next step (zero when staying put).
    pub force: [f64; 2],
    /// Forces over the horizon.
    pub forces: Vec<[f64; 2]>,
    /// The leg of each horizon step.
    pub legs: Vec<usize>,
    /// The predicted object states `xi(0..=h)`.
    pub trajectory: Vec<[f64; 6]>,
    /// The robot's path to the leg's pre-grasp pose.
    pub robot_path: Vec<Point>,
    /// The robot's base pose while applying `force`.
    pub grasp_pose: Option<[f64; 3]>,
    /// Cost parts of the chosen solution.
    pub cost: CostParts,
    /// Every MIQP solved for this step.
    pub stats: Vec<MiqpStats>,
}

impl Plan {
    fn stay(reason: impl Into<String>, stats: Vec<MiqpStats>) -> Self {
        Plan {
            status: PlanStatus::StayPut { reason: reason.into() },
            leg: None,
            push_or_pull: None,
            force: [0.0; 2],
            forces: Vec::new(),
            legs: Vec::new(),
            trajectory: Vec::new(),
            robot_path: Vec::new(),
            grasp_pose: None,
            cost: CostParts::default(),
            stats,
        }
    }

    /// Whether the plan may be executed.
    pub fn is_ok(&self) -> bool {
        self.status == PlanStatus::Ok
    }
}

/// A usable solution with its problem and point.
struct Solved {
    sol: OptTrajSolution,
    ot: OptTraj,
    x: Vec<f64>,
}

#[derive(Debug, Clone)]
struct Guess {
    states: Vec<[f64; 6]>,
    legs: Vec<usize>,
    forces: Vec<[f64; 2]>,
}

impl Guess {
    fn of(sol: &OptTrajSolution) -> Guess {
        Guess {
            states: sol.states.clone(),
            legs: sol.legs.clone(),
            forces: sol.forces.clone(),
        }
    }

    fn shifted(&self, start: [f64; 6], h: usize) -> Guess {
        let n = self.states.len();
        let mut states = vec![start];
        for t in 1..=h {
            states.push(self.states[(t + 1).min(n - 1)]);
        }
        let m = self.legs.len();
        let legs = (0..h).map(|t| self.legs[(t + 1).min(m - 1)]).collect();
        let f = self.forces.len();
        let forces = (0..h)
            .map(|t| {
                if f == 0 {
                    [0.0; 2]
                } else {
                    self.forces[(t + 1).min(f - 1)]
                }
            })
            .collect();
        Guess { states, legs, forces }
    }
}

/// One MPC step's problem data, shared by both strategies (exposed for tests and export).
#[derive(Debug, Clone)]
pub struct StepProblem {
    /// The spec with every reachable graspable leg and their costs of action (`one_hot` set).
    pub spec: OptTrajSpec,
    /// The approach of each leg in `spec.legs`, same order.
    pub approaches: Vec<GraspApproach>,
    /// The nominal trajectory `xi(0..=h)` the dynamics are linearised about (collision-free positions).
    pub nominal: Vec<[f64; 6]>,
}

impl StepProblem {
    /// The spec of the single-leg problem for `spec.legs[slot]` (the `Enumerate` strategy).
    pub fn single_leg(&self, slot: usize) -> OptTrajSpec {
        let mut s = self.spec.clone();
        s.legs = vec![self.spec.legs[slot].clone()];
        s.one_hot = false;
        s.switch_cost = 0.0;
        s
    }
}

/// The planner (see the module docs).
///
/// ```
/// use std::path::Path;
/// use pamkit::describe::{ObjectDesc, RobotDesc, SceneDesc};
/// use pamkit::model::{compile, CompileOptions, Truth};
/// use pamkit::plan::{LegStrategy, PlanStatus, Planner, PlannerSettingsBuilder};
///
/// let root = Path::new(env!("CARGO_MANIFEST_DIR"));
/// let walker = ObjectDesc::from_path(root.join("objects/walker.yaml"))?;
/// let pam = RobotDesc::from_path(root.join("robots/pam.yaml"))?;
/// let room = SceneDesc::from_path(root.join("scenes/simple.yaml"))?;
/// let model = compile(&walker, &CompileOptions::default())?;
/// // any parameter vector in the layout's order: the truth, a posterior mean, the prior's centre
/// let theta = model.theta_from_map(&Truth::from_path(root.join("objects/walker.truth.yaml"))?.params)?;
///
/// let settings = PlannerSettingsBuilder::new().horizon(10).strategy(LegStrategy::Enumerate).build()?;
/// let mut planner = Planner::new(model, theta, &pam, &walker, &room, settings);
/// let [x, y, heading] = room.file.object.start;
/// let plan = planner.plan(&[x, y, heading, 0.0, 0.0, 0.0], &room.file.robot.start, None);
/// match &plan.status {
///     PlanStatus::Ok => {
///         let leg = &walker.legs[plan.leg.unwrap()];
///         println!("{:?} `{}` with {:?} N", plan.push_or_pull, leg.name, plan.force);
///         println!("the robot drives {} waypoints to {:?}", plan.robot_path.len(), plan.grasp_pose);
///         assert_eq!(plan.trajectory.len(), 10 + 1);
///     }
///     PlanStatus::StayPut { reason } => panic!("stay put: {reason}"),
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Planner {
    model: CompiledModel,
    theta: Vec<f64>,
    robot: RobotDesc,
    object: ObjectDesc,
    scene: SceneDesc,
    settings: PlannerSettings,
    workspace: Workspace,
    robot_space: Workspace,
    prev_joint: Option<Guess>,
    prev_leg: Vec<Option<Guess>>,
    /// Set while a step is re-planned without the robot-clearance rows.
    rows_off: bool,
    /// Set while a step's legs are gathered without the drift check of leg changes.
    drift_off: bool,
}

/// All legs' corridors together (the joint problem's).
fn joint(parts: &[Corridor]) -> Corridor {
    Corridor {
        rows: parts.iter().flat_map(|c| c.rows.iter().copied()).collect(),
        lines: parts.iter().flat_map(|c| c.lines.iter().copied()).collect(),
    }
}

/// Added to every robot-clearance row's bound (m): room for the heading's linearisation error.
const ROBOT_ROW_SLACK: f64 = 0.01;

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    (a + std::f64::consts::PI).rem_euclid(t) - std::f64::consts::PI
}

impl Planner {
    /// A planner for `object` moved by `robot` in `scene` under `model` with parameters `theta`.
    pub fn new(
        model: CompiledModel,
        theta: Vec<f64>,
        robot: &RobotDesc,
        object: &ObjectDesc,
        scene: &SceneDesc,
        settings: PlannerSettings,
    ) -> Self {
        let radius = object.footprint.radius_about_origin() + settings.margin;
        Self {
            workspace: Workspace::new(scene, radius),
            robot_space: Workspace::new(scene, robot.file.base.radius + settings.robot_margin),
            prev_leg: vec![None; object.legs.len()],
            model,
            theta,
            robot: robot.clone(),
            object: object.clone(),
            scene: scene.clone(),
            settings,
            prev_joint: None,
            rows_off: false,
            drift_off: false,
        }
    }

    /// The settings.
    pub fn settings(&self) -> &PlannerSettings {
        &self.settings
    }

    /// The object's free space (obstacles grown by the footprint radius plus the margin).
    pub fn workspace(&self) -> &Workspace {
        &self.workspace
    }

    /// The robot's free space (obstacles grown and the room shrunk by the robot's radius plus [`PlannerSettings::robot_margin`]):
    /// every grasp pose of an executable plan has its base centre in it.
    pub fn robot_space(&self) -> &Workspace {
        &self.robot_space
    }

    /// The first horizon step at which the robot's disc, standing at the grasp pose of that step's leg
    /// and force, leaves its free space ([`Planner::robot_space`]), with the pose. The pose is checked
    /// at the start and the end of each of the first [`PlannerSettings::robot_check_steps`] steps (the base follows the
    /// grasp pose as the object moves with the force held); `None` when the robot stays clear there.
    pub fn robot_collision(&self, sol: &OptTrajSolution) -> Option<(usize, [f64; 2])> {
        self.robot_collision_within(sol, self.settings.robot_check_steps)
    }

    /// As [`Planner::robot_collision`] over the first `steps` steps.
    fn robot_collision_within(&self, sol: &OptTrajSolution, steps: usize) -> Option<(usize, [f64; 2])> {
        let offset = self.robot.file.gripper.offset;
        for (t, (f, &l)) in sol.forces.iter().zip(&sol.legs).enumerate().take(steps) {
            let Some(leg) = self.object.legs.get(l) else {
                return Some((t, [f64::NAN; 2]));
            };
            for s in sol.states.iter().skip(t).take(2) {
                let p = grasp_pose(s, leg, offset, *f);
                if !self.robot_space.is_free([p[0], p[1]]) {
                    return Some((t, [p[0], p[1]]));
                }
            }
        }
        None
    }

    /// Whether the object, coasting without force from `s0` for `duration` seconds under the planner's
    /// model, stays in its free space (no deeper into a grown part or beyond the shrunk room than at the
    /// start, for a start already a little inside the margin).
    fn coast_is_free(&self, s0: &[f64; 6], duration: f64) -> bool {
        let ws = &self.workspace;
        let depth = |p: [f64; 2]| {
            let room = (p[0] - ws.min[0])
                .min(ws.max[0] - p[0])
                .min(p[1] - ws.min[1])
                .min(ws.max[1] - p[1]);
            ws.parts
                .iter()
                .map(|(_, hp, _)| hp.signed_distance(p))
                .fold(room, f64::min)
        };
        let allowed = depth([s0[0], s0[1]]).min(0.0) - 1e-9;
        let sub = self.settings.substep;
        let n = (duration.min(20.0) / sub).ceil() as usize;
        let mut s = *s0;
        for _ in 0..n {
            let g = grasp_world(&s, [0.0, 0.0]);
            match self.model.step(&self.theta, &s, [0.0, 0.0], g, sub) {
                Ok(next) if next.iter().all(|v| v.is_finite()) => s = next,
                _ => return false,
            }
            if depth([s[0], s[1]]) < allowed {
                return false;
            }
        }
        true
    }

    /// Forgets the warm-start memory.
    pub fn reset(&mut self) {
        self.prev_joint = None;
        self.prev_leg.iter_mut().for_each(|p| *p = None);
    }

    /// Builds one MPC step's problem data, or the reason to stay put.
    pub fn step_problem(
        &self,
        object_state: &[f64; 6],
        robot_state: &[f64; 3],
        grasped_leg: Option<usize>,
    ) -> Result<StepProblem, String> {
        let s0 = *object_state;
        if s0.iter().chain(robot_state).any(|v| !v.is_finite()) {
            return Err("the object or robot state is not finite".into());
        }
        let st = &self.settings;
        st.validate().map_err(|e| format!("invalid planner settings: {e}"))?;
        let (h, dt) = (st.horizon, st.dt);
        let vmax = self.robot.file.limits.max_speed;
        let goal = self.scene.file.goal.pose;
        let p0 = [s0[0], s0[1]];
        // model error can carry the object a little beyond the room shrunk by its radius: the reference
        // path starts from the nearest point inside it (the MIQP's box is widened to hold the start)
        let ws = &self.workspace;
        let inside = [p0[0].max(ws.min[0]).min(ws.max[0]), p0[1].max(ws.min[1]).min(ws.max[1])];
        let path = self
            .workspace
            .shortest_path(inside, [goal[0], goal[1]])
            .ok_or_else(|| {
                "no collision-free path for the object to the goal (the goal is inside a grown obstacle, outside \
             the room, or walled off)"
                    .to_string()
            })?;
        let length = path_length(&path);
        let spacing = vmax * dt;
        let pts = resample(&path, spacing, h + 1);
        let th_goal = s0[2] + wrap(goal[2] - s0[2]);
        let heading = |k: usize| {
            let f = if length <= 1e-12 {
                1.0
            } else {
                (k as f64 * spacing / length).min(1.0)
            };
            s0[2] + f * (th_goal - s0[2])
        };
        let mut nominal = vec![s0];
        for k in 1..=h {
            let n = (k + 1).min(h);
            let (v, w) = if n > k {
                (
                    [(pts[n][0] - pts[k][0]) / dt, (pts[n][1] - pts[k][1]) / dt],
                    (heading(n) - heading(k)) / dt,
                )
            } else {
                ([0.0, 0.0], 0.0)
            };
            nominal.push([pts[k][0], pts[k][1], heading(k), v[0], v[1], w]);
        }
        let target = if length <= h as f64 * dt * vmax {
            [goal[0], goal[1], th_goal, 0.0, 0.0, 0.0]
        } else {
            let e = nominal[h];
            let d = [(pts[h][0] - pts[h - 1][0]) / dt, (pts[h][1] - pts[h - 1][1]) / dt];
            [e[0], e[1], e[2], d[0], d[1], 0.0]
        };

        // legs and their costs of action
        let obj_idx = self.scene.obstacles.len();
        let rws = robot_workspace(&self.scene, &self.object.footprint, &s0, &self.robot, st.robot_margin);
        let mut approaches = Vec::new();
        for (i, leg) in self.object.legs.iter().enumerate() {
            if !self.robot.can_grasp(leg) {
                continue;
            }
            if let Some(a) = cost_of_action(
                &rws,
                obj_idx,
                &self.robot,
                &s0,
                [robot_state[0], robot_state[1]],
                i,
                leg,
                grasped_leg,
            ) {
                approaches.push(a);
            }
        }
        if approaches.is_empty() {
            return Err("the robot can reach no graspable leg".into());
        }
        // a leg change takes the robot's travel and the re-grasp, while the object rolls on unheld: keep
        // only the changes whose predicted coast stays in the free space (the held leg always stays)
        if st.check_change_drift && !self.drift_off && grasped_leg.is_some() {
            let speed = self
                .robot
                .file
                .limits
                .max_speed
                .min(self.robot.file.base.max_wheel_speed);
            approaches.retain(|a| {
                Some(a.leg) == grasped_leg || self.coast_is_free(&s0, a.travel / speed.max(1e-3) + st.regrasp_time)
            });
        }

        // dynamics: composed unforced sub-steps about each nominal state
        let n_sub = (dt / st.substep).ceil().max(1.0) as usize;
        let sub = dt / n_sub as f64;
        let mut a_t = Vec::with_capacity(h);
        let mut d_t = Vec::with_capacity(h);
        let mut b_t: Vec<Vec<SMatrix<f64, 6, 2>>> = vec![Vec::with_capacity(h); approaches.len()];
        let err = |e: crate::model::ModelError| format!("linearisation failed: {e}");
        for nom in nominal.iter().take(h) {
            let mut states = vec![*nom];
            for _ in 1..n_sub {
                let s = *states.last().unwrap_or(nom);
                let g = grasp_world(&s, [0.0, 0.0]);
                states.push(self.model.step(&self.theta, &s, [0.0, 0.0], g, sub).map_err(err)?);
            }
            let zeros = vec![[0.0; 2]; n_sub];
            for (slot, ap) in approaches.iter().enumerate() {
                let leg = &self.object.legs[ap.leg];
                let lin = self
                    .model
                    .linearize(&self.theta, &states, &zeros, leg.at, sub)
                    .map_err(err)?;
                let mut a = SMatrix::<f64, 6, 6>::identity();
                let mut b = SMatrix::<f64, 6, 2>::zeros();
                let mut d = SVector::<f64, 6>::zeros();
                for l in &lin {
                    a = l.a * a;
                    b = l.a * b + l.b;
                    d = l.a * d + l.d;
                }
                if slot == 0 {
                    a_t.push(a);
                    d_t.push(d);
                }
                b_t[slot].push(b);
            }
        }

        // obstacles within reach
        // (as far as the MIQP's position bounds let the object get, start speed included)
        let v0 = s0[3].hypot(s0[4]);
        let reach = std::f64::consts::SQRT_2 * (1..=h).map(|t| step_limit(vmax, v0, t, h) * dt).sum::<f64>() + 1e-6;
        let obstacles = self
            .workspace
            .parts
            .iter()
            .enumerate()
            .filter(|(_, (poly, _, _))| distance_to_polygon(p0, poly) <= reach)
            .map(|(id, (_, hp, _))| ObstaclePart { id, hp: hp.clone() })
            .collect();

        let mut dmin = f64::INFINITY;
        for (i, a) in approaches.iter().enumerate() {
            for b in &approaches[i + 1..] {
                dmin = dmin.min((a.pose[0] - b.pose[0]).hypot(a.pose[1] - b.pose[1]));
            }
        }
        let planning = &self.robot.file.planning;
        let switch_cost = planning.regrasp_cost + planning.travel_weight * if dmin.is_finite() { dmin } else { 0.0 };
        let legs = approaches
            .iter()
            .zip(b_t)
            .map(|(ap, b)| LegTerm {
                leg: ap.leg,
                b,
                action_cost: ap.cost,
            })
            .collect();
        let room = &self.workspace;
        Ok(StepProblem {
            spec: OptTrajSpec {
                dt,
                start: s0,
                target,
                a: a_t,
                d: d_t,
                legs,
                one_hot: true,
                switch_cost,
                obstacles,
                room_min: room.min,
                room_max: room.max,
                v_max: vmax,
                omega_max: st.omega_max,
                u_max: self.robot.file.limits.max_force,
                force_limit: st.force_limit,
                weights: st.weights,
            },
            approaches,
            nominal,
        })
    }
    /// Builds and solves one OptTraj with the extra state `rows`; `seeds` are extra starting incumbents
    /// and `cutoff` a known better total (then `Infeasible` means "nothing cheaper"). Returns the
    /// solution with the problem and its point (for seeding), the statistics, without a solution why,
    /// and the solution itself when only the robot's grasp-pose check rejected it.
    fn solve_one(
        &self,
        spec: &OptTrajSpec,
        leg: Option<usize>,
        guesses: &[Guess],
        seeds: Vec<WarmStart>,
        cutoff: Option<f64>,
        rows: &Corridor,
    ) -> (Option<Solved>, MiqpStats, String, Option<OptTrajSolution>) {
        let mut stats = MiqpStats {
            leg,
            status: Status::NumericalFailure,
            objective: None,
            nodes: 0,
            relaxations: 0,
            time_s: 0.0,
            size: (0, 0),
            warm_start_accepted: false,
        };
        let ot = match OptTraj::build_with_rows(spec, rows) {
            Ok(o) => o,
            Err(e) => return (None, stats, format!("building the MIQP failed: {e}"), None),
        };
        stats.size = (ot.problem.num_vars(), ot.problem.binaries().len());
        let settings = Settings {
            time_limit: Some(self.settings.time_limit),
            strong_branching: self.settings.strong_branching,
            cutoff,
            ..Settings::default()
        };
        let mut solver = match MiqpSolver::new(&ot.problem, settings) {
            Ok(s) => s,
            Err(e) => return (None, stats, format!("solver setup failed: {e}"), None),
        };
        for g in guesses {
            if g.states.len() == spec.a.len() + 1 && !ot.problem.binaries().is_empty() {
                solver = solver.with_warm_start(WarmStart::Binaries(ot.guess_binaries(&g.states, &g.legs)));
            }
        }
        for seed in seeds {
            solver = solver.with_warm_start(seed);
        }
        let r = match solver.solve() {
            Ok(r) => r,
            Err(e) => return (None, stats, format!("the MIQP solve failed: {e}"), None),
        };
        stats.status = r.status;
        stats.objective = r.objective;
        stats.nodes = r.nodes;
        stats.relaxations = r.relaxations;
        stats.time_s = r.time_s;
        stats.warm_start_accepted = matches!(r.warm_start, crate::miqp::WarmStartOutcome::Accepted(_));
        let usable = matches!(r.status, Status::Optimal | Status::LimitWithIncumbent { .. });
        match (usable, r.x) {
            (true, Some(x)) => {
                let sol = ot.solution(&x);
                // safety: every predicted position outside every grown part (all of them, kept or not)
                let worst = sol
                    .states
                    .iter()
                    .skip(1)
                    .flat_map(|s| {
                        self.workspace
                            .parts
                            .iter()
                            .map(move |(_, hp, _)| hp.signed_distance([s[0], s[1]]))
                    })
                    .fold(f64::INFINITY, f64::min);
                if worst < -1e-4 {
                    let why = format!("the solution enters a grown obstacle by {:.2e} m", -worst);
                    return (None, stats, why, None);
                }
                // safety: the robot's disc at the grasp poses of the checked steps clear of the scene
                if let Some((t, p)) = self.robot_collision(&sol) {
                    let why = format!(
                        "the robot's disc at its grasp pose ({:.2}, {:.2}) of horizon step {t} would hit an \
                         obstacle or a wall",
                        p[0], p[1]
                    );
                    return (None, stats, why, Some(sol));
                }
                (Some(Solved { sol, ot, x }), stats, String::new(), None)
            }
            _ if cutoff.is_some() && r.status == Status::Infeasible => {
                (None, stats, "nothing cheaper than a leg solved before".into(), None)
            }
            _ => {
                let why = format!("MIQP status {}", r.status);
                (None, stats, why, None)
            }
        }
    }

    /// The reference of the robot-clearance rows of `leg`: its own previous solution shifted by one step
    /// when it has one, else the nominal path with the force line along the nominal motion.
    fn robot_ref(&self, step: &StepProblem, own: Option<&Guess>, object_state: &[f64; 6]) -> RobotRef {
        let h = self.settings.horizon;
        if let Some(g) = own.filter(|g| g.states.len() == h + 1 && g.forces.len() == h) {
            let s = g.shifted(*object_state, h);
            return RobotRef {
                states: s.states,
                forces: s.forces,
            };
        }
        let n = &step.nominal;
        RobotRef {
            states: n.clone(),
            forces: (0..h).map(|t| [n[t + 1][0] - n[t][0], n[t + 1][1] - n[t][1]]).collect(),
        }
    }

    /// The robot-clearance rows of `step.spec.legs[slot]` about `reference` (none when
    /// [`PlannerSettings::robot_clearance`] is off), tied to the leg's binaries in the joint problem.
    fn clearance(&self, step: &StepProblem, slot: usize, reference: &RobotRef) -> Corridor {
        if !self.settings.robot_clearance || self.rows_off {
            return Corridor::default();
        }
        let spec = &step.spec;
        let leg = &self.object.legs[spec.legs[slot].leg];
        let offset = self.robot.file.gripper.offset;
        let v0 = spec.start[3].hypot(spec.start[4]);
        let h = spec.a.len();
        let reach = |t: usize| {
            let r: f64 = (1..=t).map(|k| step_limit(spec.v_max, v0, k, h) * spec.dt).sum();
            2.0 * std::f64::consts::SQRT_2 * r + 2.0 * offset + 0.1
        };
        Corridor {
            rows: clearance_rows(&self.robot_space, leg, offset, reference, reach, ROBOT_ROW_SLACK, slot),
            lines: Vec::new(),
        }
    }

    /// The reference and locked lines for a re-solve about `sol`: each step whose grasp pose leaves the
    /// robot's free space gets the nearest clear force line, locked.
    fn relock(&self, sol: &OptTrajSolution, slot: usize, leg: usize) -> (RobotRef, Vec<ForceLine>) {
        let l = &self.object.legs[leg];
        let offset = self.robot.file.gripper.offset;
        let mut forces = sol.forces.clone();
        let mut lines = Vec::new();
        for (t, u) in forces.iter_mut().enumerate() {
            let (a, b) = (&sol.states[t], &sol.states[t + 1]);
            let clear = |s: &[f64; 6]| {
                let p = grasp_pose(s, l, offset, *u);
                self.robot_space.is_free([p[0], p[1]])
            };
            if clear(a) && clear(b) {
                continue;
            }
            if let Some(e) = clear_line(&self.robot_space, a, b, l, offset, *u) {
                *u = e;
                lines.push(ForceLine {
                    slot,
                    step: t,
                    normal: [-e[1], e[0]],
                });
            }
        }
        let reference = RobotRef {
            states: sol.states.clone(),
            forces,
        };
        (reference, lines)
    }

    /// Solves the single-leg problem of `step.spec.legs[slot]` with its robot-clearance rows about
    /// `reference`; when the solution's grasp poses leave the robot's free space somewhere in the horizon
    /// (its force lines differ from the reference's), solves once more about that solution and keeps
    /// the second solution if there is one, else the first if the grasp-pose check accepted it. Returns the
    /// solution, the statistics (both solves together), why not, and the rows of the kept solution.
    #[allow(clippy::too_many_arguments)]
    fn solve_leg(
        &self,
        step: &StepProblem,
        slot: usize,
        guesses: &[Guess],
        cutoff: Option<f64>,
        reference: RobotRef,
    ) -> (Option<Solved>, MiqpStats, String, Corridor) {
        let spec = step.single_leg(slot);
        let leg = step.spec.legs[slot].leg;
        let rows = self.clearance(step, slot, &reference);
        let (sol, mut stats, why, rejected) = self.solve_one(&spec, Some(leg), guesses, Vec::new(), cutoff, &rows);
        let h = self.settings.horizon;
        let off_reference = match (&sol, rejected) {
            (Some(s), _) if self.robot_collision_within(&s.sol, h).is_some() => Some(s.sol.clone()),
            (_, r) => r,
        };
        match off_reference {
            Some(r) if self.settings.robot_clearance && !self.rows_off => {
                let (again, lines) = self.relock(&r, slot, leg);
                let mut rows2 = self.clearance(step, slot, &again);
                rows2.lines = lines;
                let mut g = vec![Guess::of(&r)];
                g.extend_from_slice(guesses);
                let (sol2, st, why2, _) = self.solve_one(&spec, Some(leg), &g, Vec::new(), cutoff, &rows2);
                stats.time_s += st.time_s;
                stats.nodes += st.nodes;
                if sol2.is_some() || sol.is_none() {
                    stats.status = st.status;
                    stats.objective = st.objective;
                    (sol2, stats, why2, rows2)
                } else {
                    (sol, stats, why, rows)
                }
            }
            _ => (sol, stats, why, rows),
        }
    }

    /// Warm-start guesses for a single-leg problem of `leg`, tried in this order until one is accepted:
    /// its own previous solution shifted by one step, the previous plan's shifted path and the
    /// collision-free nominal path, both held at this leg.
    fn guesses(&self, step: &StepProblem, own: Option<&Guess>, leg: usize, object_state: &[f64; 6]) -> Vec<Guess> {
        let h = self.settings.horizon;
        if !self.settings.warm_start {
            return Vec::new();
        }
        let mut out: Vec<Guess> = own.iter().map(|g| g.shifted(*object_state, h)).collect();
        out.extend(self.prev_joint.iter().map(|g| Guess {
            legs: vec![leg; h],
            ..g.shifted(*object_state, h)
        }));
        out.push(Guess {
            states: step.nominal.clone(),
            legs: vec![leg; h],
            forces: Vec::new(),
        });
        out
    }

    /// Solves the single-leg problems of `slots`, cheapest cost of action first, keeping the cheapest
    /// total in `best`: a leg whose cost of action alone reaches the best total so far cannot win (the
    /// trajectory cost is a sum of squares) and is skipped, the others are searched with that total as
    /// cutoff.
    fn enumerate_legs(
        &mut self,
        step: &StepProblem,
        slots: &[usize],
        object_state: &[f64; 6],
        best: &mut Option<(OptTrajSolution, usize)>,
        stats: &mut Vec<MiqpStats>,
        reasons: &mut Vec<String>,
    ) {
        let mut order = slots.to_vec();
        order.sort_by(|&a, &b| step.spec.legs[a].action_cost.total_cmp(&step.spec.legs[b].action_cost));
        for slot in order {
            let leg = step.spec.legs[slot].leg;
            let cutoff = best.as_ref().map(|(b, _)| b.total());
            if cutoff.is_some_and(|c| step.spec.legs[slot].action_cost >= c) {
                self.prev_leg[leg] = None;
                continue;
            }
            let own = self.prev_leg[leg].as_ref();
            let guesses = self.guesses(step, own, leg, object_state);
            let reference = self.robot_ref(step, own, object_state);
            let (sol, st, why, _) = self.solve_leg(step, slot, &guesses, cutoff, reference);
            stats.push(st);
            match sol {
                Some(Solved { sol, .. }) => {
                    self.prev_leg[leg] = Some(Guess::of(&sol));
                    if best.as_ref().is_none_or(|(b, _)| sol.total() < b.total()) {
                        *best = Some((sol, slot));
                    }
                }
                None => {
                    self.prev_leg[leg] = None;
                    reasons.push(format!("leg {leg}: {why}"));
                }
            }
        }
    }

    /// Plans one MPC step from the object's state `(x, y, theta, xdot, ydot, thetadot)`, the robot's pose
    /// `(x, y, heading)` and the leg it holds, if any.
    pub fn plan(&mut self, object_state: &[f64; 6], robot_state: &[f64; 3], grasped_leg: Option<usize>) -> Plan {
        let step = match self.step_problem(object_state, robot_state, grasped_leg) {
            Ok(s) => s,
            Err(reason) => return Plan::stay(reason, Vec::new()),
        };
        let mut stats = Vec::new();
        let mut reasons = Vec::new();
        let best = self.solve_with_fallback(&step, object_state, grasped_leg, &mut stats, &mut reasons);
        if best.is_none() && self.settings.check_change_drift && grasped_leg.is_some() {
            // nothing feasible with the legs whose change is predicted to be safe: try the others too,
            // a drift is no worse than staying put (the object coasts then as well)
            self.drift_off = true;
            let all = self.step_problem(object_state, robot_state, grasped_leg);
            self.drift_off = false;
            if let Some(all) = all.ok().filter(|a| a.spec.legs.len() > step.spec.legs.len()) {
                let best = self.solve_with_fallback(&all, object_state, grasped_leg, &mut stats, &mut reasons);
                return self.finish(&all, object_state, best, stats, reasons);
            }
        }
        self.finish(&step, object_state, best, stats, reasons)
    }

    /// [`Planner::solve_strategy`] with the robot-clearance rows, and should nothing be feasible, without.
    fn solve_with_fallback(
        &mut self,
        step: &StepProblem,
        object_state: &[f64; 6],
        grasped_leg: Option<usize>,
        stats: &mut Vec<MiqpStats>,
        reasons: &mut Vec<String>,
    ) -> Option<(OptTrajSolution, usize)> {
        let mut best = self.solve_strategy(step, object_state, grasped_leg, stats, reasons);
        if best.is_none() && self.settings.robot_clearance {
            // the corridor of the robot-clearance rows can be empty where the free space is tight (a
            // doorway): plan without the rows; the executed step's grasp poses are still checked exactly
            self.rows_off = true;
            best = self.solve_strategy(step, object_state, grasped_leg, stats, reasons);
            self.rows_off = false;
        }
        best
    }

    /// Solves the step's problem with the configured leg strategy: the best solution and its slot.
    fn solve_strategy(
        &mut self,
        step: &StepProblem,
        object_state: &[f64; 6],
        grasped_leg: Option<usize>,
        stats: &mut Vec<MiqpStats>,
        reasons: &mut Vec<String>,
    ) -> Option<(OptTrajSolution, usize)> {
        let h = self.settings.horizon;
        let warm = self.settings.warm_start;
        let mut best: Option<(OptTrajSolution, usize)> = None;
        match self.settings.strategy {
            LegStrategy::Enumerate => {
                let all: Vec<usize> = (0..step.spec.legs.len()).collect();
                self.enumerate_legs(step, &all, object_state, &mut best, stats, reasons);
            }
            LegStrategy::Binaries => {
                let mut seeds = Vec::new();
                let mut seed_why = None;
                let legs = &step.spec.legs;
                let held = grasped_leg.and_then(|g| legs.iter().position(|l| l.leg == g));
                let seed_slot = held.unwrap_or_else(|| {
                    (0..legs.len())
                        .min_by(|&a, &b| legs[a].action_cost.total_cmp(&legs[b].action_cost))
                        .unwrap_or(0)
                });
                // the joint problem's robot rows: every leg's about its reference, the seed leg's as
                // its seed was solved (so the embedded seed stays feasible)
                let mut joint_rows: Vec<Corridor> = (0..legs.len())
                    .map(|slot| {
                        let r = self.robot_ref(step, self.prev_leg[legs[slot].leg].as_ref(), object_state);
                        self.clearance(step, slot, &r)
                    })
                    .collect();
                let mut seed_total = None;
                if self.settings.seed_binaries {
                    let leg = legs[seed_slot].leg;
                    let own = self.prev_leg[leg].as_ref();
                    let guesses = self.guesses(step, own, leg, object_state);
                    let reference = self.robot_ref(step, own, object_state);
                    let (sol, st, why, rows) = self.solve_leg(step, seed_slot, &guesses, None, reference);
                    joint_rows[seed_slot] = rows;
                    stats.push(st);
                    match sol {
                        Some(Solved { sol, ot, x }) => {
                            self.prev_leg[leg] = Some(Guess::of(&sol));
                            seed_total = Some(sol.total());
                            let rows = joint(&joint_rows);
                            match OptTraj::build_with_rows(&step.spec, &rows) {
                                Ok(joint) => {
                                    seeds.push(WarmStart::Point(joint.embed_single_leg(&ot, &x, seed_slot)));
                                }
                                Err(e) => {
                                    seed_why = Some(format!("seed leg {leg}: building the joint MIQP failed: {e}"));
                                }
                            }
                            best = Some((sol, seed_slot));
                        }
                        None => {
                            self.prev_leg[leg] = None;
                            seed_why = Some(format!("seed leg {leg}: {why}"));
                        }
                    }
                }
                if seed_total.is_some_and(|t| step.spec.switch_cost >= t) {
                    // Every joint point with a leg switch costs at least `switch_cost` (the other
                    // terms are >= 0), so none beats the seed: the joint optimum holds one leg over the
                    // horizon, and the joint problem restricted to one leg is that leg's single-leg
                    // problem with the same objective. It is solved exactly as the other legs'
                    // single-leg problems with the best total so far as cutoff.
                    let others: Vec<usize> = (0..step.spec.legs.len()).filter(|&k| k != seed_slot).collect();
                    self.enumerate_legs(step, &others, object_state, &mut best, stats, reasons);
                } else {
                    // the joint search starts from the seed; should it end without a solution the
                    // seed, already proven feasible, stays the plan
                    let guesses: Vec<Guess> = if warm {
                        self.prev_joint.iter().map(|g| g.shifted(*object_state, h)).collect()
                    } else {
                        Vec::new()
                    };
                    let rows = joint(&joint_rows);
                    let (sol, st, why, _) = self.solve_one(&step.spec, None, &guesses, seeds, None, &rows);
                    stats.push(st);
                    match sol {
                        Some(Solved { sol, .. }) => {
                            let slot = step.spec.legs.iter().position(|l| l.leg == sol.legs[0]).unwrap_or(0);
                            best = Some((sol, slot));
                        }
                        None => {
                            reasons.extend(seed_why);
                            reasons.push(why);
                        }
                    }
                }
            }
        }
        best
    }

    /// The plan of `best` (or stay put, with the collected reasons).
    fn finish(
        &mut self,
        step: &StepProblem,
        object_state: &[f64; 6],
        best: Option<(OptTrajSolution, usize)>,
        stats: Vec<MiqpStats>,
        reasons: Vec<String>,
    ) -> Plan {
        let Some((sol, slot)) = best else {
            self.prev_joint = None;
            return Plan::stay(format!("no feasible plan: {}", reasons.join("; ")), stats);
        };
        self.prev_joint = Some(Guess::of(&sol));
        let leg_idx = sol.legs[0];
        let leg = &self.object.legs[leg_idx];
        let force = sol.forces[0];
        Plan {
            status: PlanStatus::Ok,
            leg: Some(leg_idx),
            push_or_pull: Some(push_or_pull(object_state, leg, force)),
            force,
            grasp_pose: Some(grasp_pose(object_state, leg, self.robot.file.gripper.offset, force)),
            robot_path: step.approaches[slot].path.clone(),
            cost: CostParts {
                trajectory: sol.trajectory_cost,
                action: sol.action_cost,
                switching: sol.switching_cost,
            },
            forces: sol.forces,
            legs: sol.legs,
            trajectory: sol.states,
            stats,
        }
    }
}

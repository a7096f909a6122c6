//! The controller and observer interfaces of the closed loop: what a controller (the planner, or a
//! scripted one in tests) decides each MPC step, and the hooks that see each step.

use std::ops::ControlFlow;

use crate::geometry::Point;
use crate::plan::{PlanStatus, Planner};

use super::records::StepRecord;

/// One MIQP solve of a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveStat {
    /// Wall-clock time (ms).
    pub ms: f64,
    /// Branch-and-bound nodes.
    pub nodes: u64,
    /// Interior-point iterations of its convex solves: the MIQP's work, independent of the machine.
    pub iterations: u64,
    /// Whether it was the `Binaries` strategy's joint MIQP (the leg chosen inside it) rather than one
    /// leg's problem.
    pub joint: bool,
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
    /// The plan's predicted object states from the step's start (the first two are the step's start
    /// and end: the executor's gripper follows the held leg's motion between them); empty for none.
    pub trajectory: Vec<[f64; 6]>,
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
                iterations: s.iterations,
                joint: s.leg.is_none(),
            })
            .collect();
        match plan.status {
            PlanStatus::Ok => Action {
                leg: plan.leg,
                force: plan.force,
                robot_path: plan.robot_path,
                trajectory: plan.trajectory,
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

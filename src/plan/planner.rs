//! The hybrid manipulation planner: one MPC step of the paper's Algorithm 1 with either leg strategy.
//!
//! Per call of [`Planner::plan`]:
//! 1. **Nominal trajectory**: the shortest collision-free path of the object's disc (footprint radius
//!    plus margin) to the goal ([`Workspace::shortest_path`]), resampled every `v_max dT`; headings put
//!    the object's rolling axis along the path and turn into the goal's near the goal
//!    ([`super::reference`]), velocities are differences. No path means "stay put".
//! 2. **Linearisation** about the nominal with zero nominal force (so `A_t`, `d_t` do not depend on the
//!    leg): each MPC step is `ceil(dT / substep)` explicit-Euler model steps composed (the chain rule
//!    along the unforced sub-step rollout), because one Euler step of `dT = 0.5 s` is unstable for
//!    light, high-friction objects.
//! 3. **Target**: the goal when the nominal path is no longer than the horizon's reach `h dT v_max`,
//!    otherwise the nominal point at the horizon (its "carrot"), which keeps the horizon-limited MIQP
//!    from being trapped behind obstacles.
//! 4. **Obstacles**: the grown convex parts farther from the start than `sqrt 2 h dT v_max` (the reach
//!    under the per-axis speed limit) get no binaries.
//! 5. **Legs**: the graspable legs whose pre-grasp pose the robot can reach
//!    ([`cost_of_action`](super::legs::cost_of_action)). `Enumerate` solves one
//!    [`OptTraj`](super::opt_traj::OptTraj) per leg (leg fixed over the horizon, its cost of action a
//!    constant) and keeps the cheapest total, cheapest cost of action first: a leg whose cost of action
//!    alone reaches the best total so far is skipped (the trajectory cost is a sum of squares) and the
//!    others get that total as the MIQP's cutoff. `Binaries` solves one with one-hot leg binaries, the
//!    costs of action on the first step's binaries and a switching cost `regrasp_cost + travel_weight *
//!    d_min` (`d_min` the shortest distance between two pre-grasp poses) per later change. It is first
//!    seeded by the single-leg problem of the held leg (holding none, the leg cheapest to reach), whose
//!    solution, embedded in the joint problem, is its first incumbent; when one switch costs at least that
//!    seed's total no switching point can beat it, so the joint optimum holds one leg and is found
//!    exactly as the other legs' single-leg problems with cutoff (the same objective), without the
//!    joint MIQP; should the seed have no plan, the other legs' single-leg problems decide, as for
//!    `Enumerate` (on 20 cluttered seeds none of 31 joint searches without an incumbent found a
//!    plan). The joint MIQP has its own time limit ([`PlannerSettings::joint_time_limit`]); ended
//!    there (or without any plan), the other legs' single-leg problems are solved as well, with the
//!    best total so far as cutoff, so `Binaries` is never worse than `Enumerate`.
//!    A leg change is not instantaneous: the robot brakes the object, releases it, and the object
//!    coasts unheld while the robot travels and re-grasps, so a change whose predicted brake and coast
//!    leave the free space, or whose new pre-grasp pose comes within
//!    [`PlannerSettings::change_margin`] of the scene, is dropped
//!    ([`PlannerSettings::check_change_drift`], `change.rs`) unless nothing else is feasible (then only
//!    the pre-grasp pose is checked). A first grasp or a change applies no force on its first step
//!    ([`PlannerSettings::hold_on_grasp`]): the next step plans from the state after the grasp.
//!    **Robot clearance**: each leg's problem carries linear rows that keep the robot's disc at its
//!    grasp pose in the free space ([`super::robot_clearance`], [`PlannerSettings::robot_clearance`]),
//!    about the leg's previous solution or the nominal path; a solution whose true grasp poses leave the
//!    free space is solved once more about itself with the offending steps' force lines locked to clear
//!    ones. Should the held leg fail with the rows (its problem infeasible with them, not a solution
//!    the safety checks rejected), it is solved once more without them and kept when no dearer than
//!    the change ([`PlannerSettings::prefer_held_leg`]); should the held leg's plan defer its force to
//!    later steps while the object is slow, it is solved once more without them and kept when cheaper
//!    ([`PlannerSettings::unstick_share`]), and so is a plan that brakes the object it set moving only
//!    to push again; should no leg be feasible with the rows, the step is planned without them; should
//!    none be feasible at all, the step is planned once more with the obstacles grown by the footprint
//!    radius plus [`PlannerSettings::fallback_margin`] instead of the margin.
//! 6. **Warm start**: the previous call's chosen solution (per leg for `Enumerate`) shifted by one step
//!    gives the binaries of the first incumbent; should it not be feasible (or a leg have none of its
//!    own), the previous plan's path and then the nominal path are tried.
//! 7. **Safety**: only `Optimal` or a limit with an incumbent is executed, and only when every predicted
//!    position is outside every grown obstacle part and the robot's disc at the executed step's grasp
//!    poses is clear ([`PlannerSettings::robot_check_steps`]); anything else is [`PlanStatus::StayPut`].
//!
//! The pieces live beside this file in `src/plan/`: `settings.rs` ([`PlannerSettings`] and its
//! builder), `step_problem.rs` (steps 1 to 5: [`StepProblem`]), `change.rs` (whether a leg change is
//! safe to start), `enumerate.rs` and `binaries.rs` (the two leg strategies), `solve.rs` (one MIQP
//! solve and its safety checks, one leg's solve with its robot-clearance re-solve), `fallback.rs` (the
//! strategy dispatch and the fallbacks of step 5: without the rows, with the drift check relaxed, in
//! the fallback margin's free space), `lazy.rs` (each MIQP solved with lazy obstacle disjunctions,
//! [`super::lazy`]), `robot_checks.rs` (the robot's grasp-pose check and clearance rows),
//! `guess.rs` (step 6's warm-start guesses) and `result.rs` ([`Plan`] and its parts); this file holds
//! [`Planner`] itself, [`Planner::plan`] and the assembly of the plan.

use super::guess::Guess;
use super::legs::{grasp_pose_held, push_or_pull_held};
use super::nominal::Workspace;
use super::opt_traj::OptTrajSolution;
use super::solve::InfeasibleMemo;
use crate::describe::{ObjectDesc, RobotDesc, SceneDesc};
use crate::model::CompiledModel;

pub use super::result::{CostParts, MiqpStats, Plan, PlanStatus};
pub use super::settings::{LegStrategy, PlannerSettings, PlannerSettingsBuilder};
pub use super::step_problem::StepProblem;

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
    pub(super) model: CompiledModel,
    pub(super) theta: Vec<f64>,
    pub(super) robot: RobotDesc,
    pub(super) object: ObjectDesc,
    pub(super) scene: SceneDesc,
    pub(super) settings: PlannerSettings,
    pub(super) workspace: Workspace,
    /// The object's free space of the last resort (obstacles grown by the footprint radius plus
    /// [`PlannerSettings::fallback_margin`]).
    pub(super) fallback_space: Workspace,
    pub(super) robot_space: Workspace,
    /// The robot's free space shrunk by [`PlannerSettings::change_margin`] more: pre-grasp poses of
    /// leg changes.
    pub(super) change_space: Workspace,
    pub(super) prev_joint: Option<Guess>,
    pub(super) prev_leg: Vec<Option<Guess>>,
    /// Set while a step is re-planned without the robot-clearance rows.
    pub(super) rows_off: bool,
    /// Set while a step's legs are gathered with the drift check of leg changes relaxed to the robot's
    /// part (the object may leave its free space, the robot's pre-grasp pose may not leave the robot's,
    /// though without [`PlannerSettings::change_margin`]).
    pub(super) drift_off: bool,
    /// Set while a step is planned in [`Planner::fallback_space`].
    pub(super) margin_off: bool,
    /// The MIQPs proven infeasible in the current step.
    pub(super) infeasible: InfeasibleMemo,
    /// The leg the last plan sent the robot to while holding nothing else (a new grasp), until a
    /// plan is made holding a leg: on the way there it costs no re-grasp ([`Planner::plan`]).
    pub(super) approaching: Option<usize>,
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
        let radius = object.footprint.radius_about_origin();
        Self {
            workspace: Workspace::new(scene, radius + settings.margin),
            fallback_space: Workspace::new(scene, radius + settings.fallback_margin.min(settings.margin)),
            robot_space: Workspace::new(scene, robot.file.base.radius + settings.robot_margin),
            change_space: Workspace::new(
                scene,
                robot.file.base.radius + settings.robot_margin + settings.change_margin.max(0.0),
            ),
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
            margin_off: false,
            infeasible: InfeasibleMemo::default(),
            approaching: None,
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

    /// The object's free space the current solve plans in: [`Planner::workspace`], or the fallback
    /// margin's while the step is planned once more with it.
    pub(super) fn object_space(&self) -> &Workspace {
        if self.margin_off {
            &self.fallback_space
        } else {
            &self.workspace
        }
    }

    /// The robot's free space (obstacles grown and the room shrunk by the robot's radius plus
    /// [`PlannerSettings::robot_margin`]): every grasp pose of an executable plan has its base centre in it.
    pub fn robot_space(&self) -> &Workspace {
        &self.robot_space
    }

    /// Forgets the warm-start memory and the leg on the way to.
    pub fn reset(&mut self) {
        self.prev_joint = None;
        self.prev_leg.iter_mut().for_each(|p| *p = None);
        self.approaching = None;
    }

    /// Plans one MPC step from the object's state `(x, y, theta, xdot, ydot, thetadot)`, the robot's pose
    /// `(x, y, heading)` and the leg it holds, if any.
    ///
    /// The planner remembers the leg a plan sends the robot to for a new grasp. Asked again before
    /// that grasp, holding nothing (the robot drove only part of its way, or was stopped on it), it
    /// does not charge that leg the re-grasp cost: the robot is on its way there already. Without
    /// this, two legs of nearly equal cost can swap places from one step to the next, and the robot
    /// turns back and forth between their ways.
    ///
    /// Input it cannot plan from (a state that is not finite, a leg index the object does not have, a
    /// position outside the room) is answered with "stay put" and the reason, and changes none of the
    /// planner's memory.
    pub fn plan(&mut self, object_state: &[f64; 6], robot_state: &[f64; 3], grasped_leg: Option<usize>) -> Plan {
        if let Some(why) = self.bad_input(object_state, robot_state, grasped_leg) {
            return Plan::stay(why, Vec::new());
        }
        if grasped_leg.is_some() {
            self.approaching = None;
        }
        let plan = self.plan_step(object_state, robot_state, grasped_leg);
        self.approaching = match plan.leg {
            Some(l) if plan.is_ok() && grasped_leg != Some(l) => Some(l),
            _ => None,
        };
        plan
    }

    /// The plan of `best` (or stay put, with the collected reasons); a grasp step holds still
    /// ([`PlannerSettings::hold_on_grasp`]).
    pub(super) fn finish(
        &mut self,
        step: &StepProblem,
        object_state: &[f64; 6],
        grasped_leg: Option<usize>,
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
        let force = if self.settings.hold_on_grasp && grasped_leg != Some(leg_idx) {
            [0.0; 2]
        } else {
            sol.forces[0]
        };
        let line = step.spec.cones.iter().find(|c| c.leg == leg_idx).map(|c| c.line);
        let offset = self.robot.file.gripper.offset;
        // a new grasp without force is made at the end of the robot's way (where the leg will be,
        // [`PlannerSettings::intercept`])
        let new_grasp = grasped_leg != Some(leg_idx) && force == [0.0; 2];
        let grasp_pose = if new_grasp {
            step.approaches[slot].pose
        } else {
            grasp_pose_held(object_state, leg, offset, force, line)
        };
        Plan {
            status: PlanStatus::Ok,
            leg: Some(leg_idx),
            push_or_pull: Some(push_or_pull_held(object_state, leg, sol.forces[0], line)),
            force,
            grasp_pose: Some(grasp_pose),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_the_way_to_a_new_grasp_its_leg_costs_no_regrasp() {
        let mut p = crate::plan::test_room::open_room(PlannerSettings::default(), 4.0);
        let s = [2.5, 3.0, 0.0, 0.0, 0.0, 0.0];
        let robot = [1.0, 1.0, 0.0];
        let first = p.plan(&s, &robot, None);
        assert!(first.is_ok(), "{:?}", first.status);
        let leg = first.leg.unwrap();
        assert_eq!(p.approaching, Some(leg));
        // asked again before the grasp (the robot drove only part of the way): the same leg, less its
        // re-grasp cost
        let regrasp = p.robot.file.planning.regrasp_cost;
        let again = p.plan(&s, &robot, None);
        assert_eq!(again.leg, Some(leg));
        assert!(
            (first.cost.action - again.cost.action - regrasp).abs() < 1e-6,
            "{} then {}",
            first.cost.action,
            again.cost.action
        );
        // once it holds the leg, the memory is gone; and reset forgets it
        let grasp = again.grasp_pose.unwrap();
        p.plan(&s, &grasp, Some(leg));
        assert_eq!(p.approaching, None);
        p.plan(&s, &robot, None);
        assert!(p.approaching.is_some());
        p.reset();
        assert_eq!(p.approaching, None);
    }
}

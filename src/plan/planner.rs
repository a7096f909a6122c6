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
//! solve and its safety checks, one leg's solve with its robot-clearance re-solve), `lazy.rs` (each
//! MIQP solved with lazy obstacle disjunctions, [`super::lazy`]), `robot_checks.rs`
//! (the robot's grasp-pose check and clearance rows),
//! `guess.rs` (step 6's warm-start guesses) and `result.rs` ([`Plan`] and its parts); this file holds
//! [`Planner`] itself, [`Planner::plan`] and the assembly of the plan.

use super::guess::Guess;
use super::legs::{grasp_pose_held, push_or_pull_held};
use super::nominal::Workspace;
use super::opt_traj::OptTrajSolution;
use super::solve::InfeasibleMemo;
use crate::describe::{ObjectDesc, RobotDesc, SceneDesc};
use crate::miqp::Status;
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

    fn plan_step(&mut self, object_state: &[f64; 6], robot_state: &[f64; 3], grasped_leg: Option<usize>) -> Plan {
        self.infeasible.clear();
        let mut stats = Vec::new();
        let mut reasons = Vec::new();
        let first = self.plan_in_space(object_state, robot_state, grasped_leg, &mut stats, &mut reasons);
        let first = match first {
            Ok((step, Some(best))) => {
                return self.finish(&step, object_state, grasped_leg, Some(best), stats, reasons);
            }
            other => other,
        };
        if self.settings.fallback_margin < self.settings.margin {
            // nothing feasible with the margin: the object's momentum may carry it into the margin's band
            // within a step whatever the force, or it is in the band already; plan once more with the
            // obstacles grown by the footprint radius plus the fallback margin
            self.margin_off = true;
            let mut why = Vec::new();
            let last = self.plan_in_space(object_state, robot_state, grasped_leg, &mut stats, &mut why);
            self.margin_off = false;
            match last {
                Ok((step, Some(best))) => {
                    return self.finish(&step, object_state, grasped_leg, Some(best), stats, reasons);
                }
                Ok(_) => {}
                Err(e) => why.push(e),
            }
            if !why.is_empty() {
                reasons.push(format!("with the fallback margin: {}", why.join("; ")));
            }
        }
        match first {
            Ok((step, _)) => self.finish(&step, object_state, grasped_leg, None, stats, reasons),
            Err(reason) if reasons.is_empty() => Plan::stay(reason, stats),
            Err(reason) => Plan::stay(format!("{reason}; {}", reasons.join("; ")), stats),
        }
    }

    /// One planning attempt in [`Planner::object_space`]: the step problem, solved with the
    /// robot-clearance fallbacks, and should nothing be feasible while a leg is held, once more with
    /// the legs whose change drift is not predicted safe.
    fn plan_in_space(
        &mut self,
        object_state: &[f64; 6],
        robot_state: &[f64; 3],
        grasped_leg: Option<usize>,
        stats: &mut Vec<MiqpStats>,
        reasons: &mut Vec<String>,
    ) -> Result<(StepProblem, Option<(OptTrajSolution, usize)>), String> {
        let step = self.step_problem(object_state, robot_state, grasped_leg)?;
        let best = self.solve_with_fallback(&step, object_state, grasped_leg, stats, reasons);
        if best.is_none() && self.settings.check_change_drift && grasped_leg.is_some() {
            // nothing feasible with the legs whose change is predicted to be safe: try those whose object
            // drift is not, a drift is no worse than staying put (the object coasts then as well); a
            // change whose robot would grasp inside the scene stays excluded
            self.drift_off = true;
            let all = self.step_problem(object_state, robot_state, grasped_leg);
            self.drift_off = false;
            if let Some(all) = all.ok().filter(|a| a.spec.legs.len() > step.spec.legs.len()) {
                let best = self.solve_with_fallback(&all, object_state, grasped_leg, stats, reasons);
                return Ok((all, best));
            }
        }
        Ok((step, best))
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
        let first = stats.len();
        let mut best = self.solve_strategy(step, object_state, grasped_leg, stats, reasons);
        // the held leg failed with the rows (its memory is cleared then; it was solved first, its cost of
        // action being zero): a change costs the robot's travel, the re-grasp and the object's unheld
        // coast, so try the held leg without the rows (the executed step's grasp poses are still checked
        // exactly) and keep it when it is no dearer than the change. Not when its problem with the rows
        // had a solution that a safety check rejected (a usable status without a plan): the rows did
        // not fail it, and without them the same solution comes back (on 20 cluttered seeds all 7 such
        // re-solves were rejected by the same check of the executed step's grasp pose)
        let held = grasped_leg.and_then(|g| step.spec.legs.iter().position(|l| l.leg == g));
        if let (Some(slot), true) = (held, self.settings.robot_clearance && self.settings.prefer_held_leg) {
            let g = step.spec.legs[slot].leg;
            let best_leg = best.as_ref().map(|(b, _)| b.legs[0]);
            if held_failed_with_rows(&stats[first..], g, best_leg, self.prev_leg[g].is_some()) {
                let kept = self.held_without_rows(step, slot, object_state, stats, reasons);
                if let Some(k) = kept.filter(|(k, _)| best.as_ref().is_none_or(|(b, _)| k.total() <= b.total())) {
                    best = Some(k);
                }
            }
        }
        // the held leg's plan defers its force while the object is slow: the rows, linear about a
        // reference, may be what holds the first step's force down (beside a doorway's wall), step after
        // step; solve it once more without them and keep the cheaper ([`PlannerSettings::unstick_share`]).
        // So too when it brakes the object it set moving only to push along again: the re-solve, kept or
        // not, is the held leg's solution the next step's rows are laid about
        if let (Some(slot), Some((b, _))) = (held, best.as_ref()) {
            let g = step.spec.legs[slot].leg;
            let share = self.settings.unstick_share;
            let norm = |f: &[f64; 2]| f[0].hypot(f[1]);
            let defers = b.legs[0] == g && super::solve::defers(b, share);
            let v = [object_state[3], object_state[4]];
            let speed = v[0].hypot(v[1]);
            let slow = speed < self.settings.unstick_speed;
            let along = |f: &[f64; 2]| f[0] * v[0] + f[1] * v[1];
            let brakes = b.legs[0] == g
                && share > 0.0
                && !slow
                && b.forces.first().is_some_and(|f| along(f) < -0.5 * norm(f) * speed)
                && b.forces.get(1).is_some_and(|f| along(f) > 0.5 * norm(f) * speed);
            // only when some row holds with equality: with none active, the rows do not shape the plan,
            // and the re-solve without them found the same cost every time (59 of 59 on the simple
            // scene's 20 seeds, BENCHMARKS.md, issue 6)
            if self.settings.robot_clearance && ((defers && slow) || brakes) && b.active_rows > 0 {
                let total = b.total();
                let kept = self.held_without_rows(step, slot, object_state, stats, reasons);
                if let Some(k) = kept.filter(|(k, _)| k.total() < total) {
                    best = Some(k);
                }
            }
        }
        if best.is_none() && self.settings.robot_clearance {
            // the corridor of the robot-clearance rows can be empty where the free space is tight (a
            // doorway): plan without the rows; the executed step's grasp poses are still checked exactly
            self.rows_off = true;
            best = self.solve_strategy(step, object_state, grasped_leg, stats, reasons);
            self.rows_off = false;
        }
        best
    }

    /// The held leg's single-leg problem (`slot`) solved once more without the robot-clearance rows.
    fn held_without_rows(
        &mut self,
        step: &StepProblem,
        slot: usize,
        object_state: &[f64; 6],
        stats: &mut Vec<MiqpStats>,
        reasons: &mut Vec<String>,
    ) -> Option<(OptTrajSolution, usize)> {
        self.rows_off = true;
        let mut kept = None;
        self.enumerate_legs(step, &[slot], object_state, &mut kept, stats, reasons);
        self.rows_off = false;
        kept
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
        match self.settings.strategy {
            LegStrategy::Enumerate => {
                let mut best: Option<(OptTrajSolution, usize)> = None;
                let all: Vec<usize> = (0..step.spec.legs.len()).collect();
                self.enumerate_legs(step, &all, object_state, &mut best, stats, reasons);
                best
            }
            LegStrategy::Binaries => self.solve_binaries(step, object_state, grasped_leg, stats, reasons),
        }
    }

    /// The plan of `best` (or stay put, with the collected reasons); a grasp step holds still
    /// ([`PlannerSettings::hold_on_grasp`]).
    fn finish(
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

/// Whether the held leg `g` failed with the robot-clearance rows, so that
/// [`Planner::solve_with_fallback`] solves it once more without them: the best plan (its first leg
/// `best_leg`, `None` without one) does not use it, the leg has no plan of its own this step
/// (`has_plan`: its memory is cleared when it fails), and none of this step's solves of it (`stats`)
/// ended with a usable status. A usable status without a plan means a safety check rejected the
/// solution (the executed step's grasp pose): the rows did not fail it, and without them the same
/// solution comes back.
fn held_failed_with_rows(stats: &[MiqpStats], g: usize, best_leg: Option<usize>, has_plan: bool) -> bool {
    let solved = stats
        .iter()
        .any(|s| s.leg == Some(g) && matches!(s.status, Status::Optimal | Status::LimitWithIncumbent { .. }));
    best_leg != Some(g) && !has_plan && !solved
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::miqp::Limit;

    fn solve_of(leg: usize, status: Status) -> MiqpStats {
        MiqpStats {
            leg: Some(leg),
            status,
            objective: None,
            nodes: 1,
            relaxations: 1,
            iterations: 10,
            time_s: 1e-3,
            size: (100, 10),
            warm_start_accepted: false,
        }
    }

    #[test]
    fn the_held_leg_is_solved_without_rows_only_when_the_rows_failed_it() {
        let g = 3;
        let infeasible = [solve_of(0, Status::Optimal), solve_of(g, Status::Infeasible)];
        // no plan at all, or another leg's: solved once more without the rows
        assert!(held_failed_with_rows(&infeasible, g, None, false));
        assert!(held_failed_with_rows(&infeasible, g, Some(0), false));
        let timed_out = [solve_of(g, Status::LimitNoIncumbent { limit: Limit::Time })];
        assert!(held_failed_with_rows(&timed_out, g, Some(1), false));
        // the best plan holds it already, or the leg kept a plan of its own
        assert!(!held_failed_with_rows(&infeasible, g, Some(g), false));
        assert!(!held_failed_with_rows(&infeasible, g, Some(0), true));
        // a solve of it with a usable status but no plan: a safety check rejected the solution, and
        // without the rows the same solution would come back
        for status in [Status::Optimal, Status::LimitWithIncumbent { limit: Limit::Time }] {
            let rejected = [solve_of(g, Status::Infeasible), solve_of(g, status)];
            assert!(!held_failed_with_rows(&rejected, g, Some(0), false), "{status:?}");
            assert!(!held_failed_with_rows(&rejected, g, None, false), "{status:?}");
        }
    }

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

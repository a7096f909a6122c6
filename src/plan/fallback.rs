//! The fallbacks of one planning step ([`Planner::plan_step`]): the step problem solved with the
//! configured leg strategy ([`Planner::solve_strategy`]) and the robot-clearance rows; should the held
//! leg fail with the rows, or defer its force, or brake the object only to push again, it is solved once
//! more without them and kept when no dearer ([`Planner::solve_with_fallback`]); should no leg be
//! feasible with the rows, the step is solved without them; should nothing be feasible while a leg is
//! held, once more with the legs whose change drift is not predicted safe ([`Planner::plan_in_space`]);
//! and should nothing be feasible at all, the step is planned once more in the fallback margin's free
//! space (step 5 of [`super::planner`]'s docs).

use super::opt_traj::OptTrajSolution;
use super::planner::Planner;
use super::result::{MiqpStats, Plan};
use super::settings::LegStrategy;
use super::step_problem::StepProblem;
use crate::miqp::Status;

impl Planner {
    /// Plans one step of valid input ([`Planner::plan`]): in the object's free space, and should nothing
    /// be feasible there, once more in the fallback margin's.
    pub(super) fn plan_step(
        &mut self,
        object_state: &[f64; 6],
        robot_state: &[f64; 3],
        grasped_leg: Option<usize>,
    ) -> Plan {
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
}

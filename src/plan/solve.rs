//! Solving one MIQP of a step ([`Planner::solve_one`]: build, warm-start, solve, and the safety
//! checks of its solution) and one leg's single-leg problem with its robot-clearance rows, re-solved
//! once about its own solution when its grasp poses leave the robot's free space.

use super::guess::Guess;
use super::lazy::{self, near_steps};
use super::opt_traj::{OptTraj, OptTrajSolution, OptTrajSpec};
use super::planner::Planner;
use super::result::MiqpStats;
use super::robot_checks::held_line;
use super::robot_clearance::{Corridor, RobotRef};
use super::step_problem::StepProblem;
use crate::miqp::{MiqpProblem, MiqpResult, Settings, Status, WarmStart};
use std::sync::Mutex;

/// The MIQPs proven infeasible (without a cutoff) in the current [`Planner::plan`] call. A step's
/// fallbacks can meet the same problem again: the held leg without the robot-clearance rows, then
/// every leg without them, then all legs with the drift check relaxed (`planner.rs`); an infeasible
/// problem stays infeasible whatever the warm start or cutoff, so it is not solved again (measured on
/// `scenes/cluttered.yaml`: one doorway step solved the same 22-node infeasible problem four times).
/// A clone of the planner starts with an empty memo.
#[derive(Debug, Default)]
pub(super) struct InfeasibleMemo(Mutex<Vec<MiqpProblem>>);

impl Clone for InfeasibleMemo {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl InfeasibleMemo {
    fn with<T>(&self, f: impl FnOnce(&mut Vec<MiqpProblem>) -> T) -> T {
        // a poisoned lock only means another thread panicked while it held the list: the list is intact
        let mut g = self.0.lock().unwrap_or_else(|e| e.into_inner());
        f(&mut g)
    }

    /// Forgets every problem (a new MPC step).
    pub(super) fn clear(&self) {
        self.with(|v| v.clear());
    }

    /// Whether `p` is a problem proven infeasible since the last [`InfeasibleMemo::clear`].
    pub(super) fn contains(&self, p: &MiqpProblem) -> bool {
        self.with(|v| v.iter().any(|q| q == p))
    }

    /// Records `p` as proven infeasible.
    pub(super) fn insert(&self, p: MiqpProblem) {
        self.with(|v| v.push(p));
    }
}

/// A usable solution with its problem and point.
pub(super) struct Solved {
    pub(super) sol: OptTrajSolution,
    pub(super) ot: OptTraj,
    pub(super) x: Vec<f64>,
}

impl Planner {
    /// Builds and solves one OptTraj with the extra state `rows` for `leg` (`None`: the joint problem of
    /// the `Binaries` strategy, within
    /// [`PlannerSettings::joint_time_limit`](super::PlannerSettings::joint_time_limit)); `seeds` are
    /// extra starting incumbents and `cutoff` a known better total (then `Infeasible` means "nothing
    /// cheaper"). Returns the solution with the problem and its point (for seeding), the statistics,
    /// without a solution why, and the solution itself when only the robot's grasp-pose check rejected
    /// it.
    pub(super) fn solve_one(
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
            iterations: 0,
            time_s: 0.0,
            size: (0, 0),
            warm_start_accepted: false,
        };
        let full = match OptTraj::build_with_rows(spec, rows) {
            Ok(o) => o,
            Err(e) => return (None, stats, format!("building the MIQP failed: {e}"), None),
        };
        stats.size = (full.problem.num_vars(), full.problem.binaries().len());
        // the joint problem (no single leg) has its own, shorter, time limit
        let limit = match leg {
            None => self.settings.joint_time_limit.min(self.settings.time_limit),
            Some(_) => self.settings.time_limit,
        };
        if self.infeasible.contains(&full.problem) {
            stats.status = Status::Infeasible;
            let why = "MIQP status infeasible (the same problem was proven infeasible earlier in this step)";
            return (None, stats, why.into(), None);
        }
        let (ot, r) = match self.solve_lazy(&full, rows, guesses, &seeds, cutoff, limit) {
            Ok((ot, r)) => {
                if r.status == Status::Infeasible && cutoff.is_none() {
                    self.infeasible.insert(full.problem.clone());
                }
                (ot.unwrap_or(full), r)
            }
            Err(e) => return (None, stats, e, None),
        };
        stats.status = r.status;
        stats.objective = r.objective;
        stats.nodes = r.nodes;
        stats.relaxations = r.relaxations;
        stats.iterations = r.iterations;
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
                        self.object_space()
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
                if let Some((t, p)) = self.robot_collision_within(&sol, self.settings.robot_check_steps, &spec.cones) {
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

    /// Solves `full` with lazy obstacle disjunctions ([`super::lazy`]): it starts with those whose part
    /// a warm-start path (guesses and seed points) comes near at that step
    /// ([`PlannerSettings::lazy_reach`](super::PlannerSettings::lazy_reach)). Returns the problem the
    /// result's point belongs to (`None` for `full`) and the result (nodes, solves and time of all
    /// the solves together, at most `limit`).
    fn solve_lazy(
        &self,
        full: &OptTraj,
        rows: &Corridor,
        guesses: &[Guess],
        seeds: &[WarmStart],
        cutoff: Option<f64>,
        limit: std::time::Duration,
    ) -> Result<(Option<OptTraj>, MiqpResult), String> {
        let spec = full.spec();
        let h = spec.a.len();
        let mut paths: Vec<Vec<[f64; 6]>> = guesses
            .iter()
            .filter(|g| g.states.len() == h + 1)
            .map(|g| g.states.clone())
            .collect();
        for seed in seeds {
            if let WarmStart::Point(p) = seed {
                paths.push(full.solution(p).states);
            }
        }
        let kept = near_steps(spec, &paths, self.settings.lazy_reach);
        let settings = Settings {
            time_limit: Some(limit),
            strong_branching: self.settings.strong_branching,
            cutoff,
            cover_branching: self.settings.cover_branching,
            relaxation_tol: self.settings.relaxation_tol,
            equilibrate: self.settings.equilibrate,
            rounding_frequency: self.settings.rounding_frequency,
            threads: self.settings.miqp_threads,
            ..Settings::default()
        };
        let warm = |ot: &OptTraj| {
            let mut w = Vec::new();
            for g in guesses {
                if g.states.len() == h + 1 && !ot.problem.binaries().is_empty() {
                    w.push(WarmStart::Binaries(ot.guess_binaries(&g.states, &g.legs)));
                }
            }
            for seed in seeds {
                if let WarmStart::Point(p) = seed {
                    w.push(WarmStart::Point(ot.transfer_point(full, p)));
                }
            }
            w
        };
        lazy::solve(full, rows, kept, &settings, &warm).map_err(|e| format!("the MIQP solve failed: {e}"))
    }

    /// [`Self::solve_leg`] with the robot rows about the leg's last plan `own`
    /// ([`Self::robot_ref`]). For the leg the robot is on its way to grasp, should that be proven
    /// infeasible without a cutoff, the leg is solved once more about the step's nominal path, as it
    /// is when it has no last plan: the rows are a linearisation about a reference, and the last
    /// plan's can rule out what the nominal's allows. Without this, a base at the leg it was about to
    /// grasp saw that leg infeasible and feasible on alternate steps (its last plan kept and dropped in
    /// turn) and turned back and forth between two legs' ways (posterior 2, cluttered seed 32).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn solve_leg_about(
        &self,
        step: &StepProblem,
        slot: usize,
        guesses: &[Guess],
        cutoff: Option<f64>,
        own: Option<&Guess>,
        object_state: &[f64; 6],
    ) -> (Option<Solved>, MiqpStats, String, Corridor) {
        let leg = step.spec.legs[slot].leg;
        let reference = self.robot_ref(step, leg, own, object_state);
        let first = self.solve_leg(step, slot, guesses, cutoff, reference);
        let retry = first.0.is_none()
            && cutoff.is_none()
            && own.is_some()
            && self.approaching == Some(leg)
            && first.1.status == Status::Infeasible;
        if !retry {
            return first;
        }
        let reference = self.robot_ref(step, leg, None, object_state);
        let mut again = self.solve_leg(step, slot, guesses, cutoff, reference);
        again.1.add_work(&first.1);
        again
    }

    /// Solves the single-leg problem of `step.spec.legs[slot]` with its robot-clearance rows about
    /// `reference`; when the solution's grasp poses leave the robot's free space somewhere in the horizon
    /// (its force lines differ from the reference's), solves once more about that solution and keeps
    /// the second solution if there is one, else the first if the grasp-pose check accepted it. Returns the
    /// solution, the statistics (both solves together), why not, and the rows of the kept solution.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn solve_leg(
        &self,
        step: &StepProblem,
        slot: usize,
        guesses: &[Guess],
        cutoff: Option<f64>,
        reference: RobotRef,
    ) -> (Option<Solved>, MiqpStats, String, Corridor) {
        let spec = step.single_leg(slot);
        let flipped = spec.cones.iter().position(|c| !c.half_angles.is_empty()).map(|i| {
            let mut f = spec.clone();
            f.cones[i] = f.cones[i].flipped();
            f
        });
        let a = self.solve_leg_spec(step, slot, &spec, guesses, cutoff, reference.clone());
        // the side is a binary choice (the two cones meet only at zero force): try the other side too
        let Some(f) = flipped else {
            return a;
        };
        let cut = match (&a.0, cutoff) {
            (Some(s), c) => Some(c.map_or(s.sol.total(), |c| c.min(s.sol.total()))),
            (None, c) => c,
        };
        let b = self.solve_leg_spec(step, slot, &f, guesses, cut, reference);
        let b_better = match (&a.0, &b.0) {
            (_, Some(y)) => a.0.as_ref().is_none_or(|x| y.sol.total() < x.sol.total()),
            _ => false,
        };
        let (mut kept, other) = if b_better { (b, a) } else { (a, b) };
        kept.1.add_work(&other.1);
        kept
    }

    #[allow(clippy::too_many_arguments)]
    fn solve_leg_spec(
        &self,
        step: &StepProblem,
        slot: usize,
        spec: &OptTrajSpec,
        guesses: &[Guess],
        cutoff: Option<f64>,
        reference: RobotRef,
    ) -> (Option<Solved>, MiqpStats, String, Corridor) {
        let spec = spec.clone();
        let leg = step.spec.legs[slot].leg;
        let rows = self.clearance(step, slot, &reference);
        let (sol, mut stats, why, rejected) = self.solve_one(&spec, Some(leg), guesses, Vec::new(), cutoff, &rows);
        let h = self.settings.horizon;
        let off_reference = match (&sol, rejected) {
            (Some(s), _) if self.robot_collision_within(&s.sol, h, &spec.cones).is_some() => Some(s.sol.clone()),
            (_, r) => r,
        };
        match off_reference {
            Some(r) if self.settings.robot_clearance && !self.rows_off => {
                let (again, lines) = self.relock(&r, slot, leg, &spec.cones);
                let mut rows2 = self.clearance(step, slot, &again);
                rows2.lines = lines;
                let mut g = vec![Guess::of(&r)];
                g.extend_from_slice(guesses);
                let (sol2, st, why2, _) = self.solve_one(&spec, Some(leg), &g, Vec::new(), cutoff, &rows2);
                stats.add_work(&st);
                let held = held_line(&spec.cones, leg).is_some();
                let share = self.settings.unstick_share;
                if takes_resolve(held, sol.as_ref().map(|s| &s.sol), sol2.as_ref().map(|s| &s.sol), share) {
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
}

/// Whether [`Planner::solve_leg_spec`] keeps its re-solve about the first solution's grasp poses
/// (`second`) rather than the first solution (`first`, present only when the grasp-pose check of its
/// executed step accepted it): the re-solve when it has a solution or the first has none. Except
/// that for the held leg (`held`: its base keeps its line over the whole horizon in the re-solve's
/// rows, and beside a wall's end that can hold its first force down) a first solution that pushes
/// now is kept over a re-solve that defers
/// ([`PlannerSettings::unstick_share`](crate::plan::PlannerSettings::unstick_share)).
pub(super) fn takes_resolve(
    held: bool,
    first: Option<&OptTrajSolution>,
    second: Option<&OptTrajSolution>,
    share: f64,
) -> bool {
    let keep_first = held && matches!((first, second), (Some(a), Some(b)) if defers(b, share) && !defers(a, share));
    !keep_first && (second.is_some() || first.is_none())
}

/// Whether `sol` defers its force: its first step's force below `share` of its largest (never with
/// `share` 0).
pub(super) fn defers(sol: &OptTrajSolution, share: f64) -> bool {
    let n = |f: &[f64; 2]| f[0].hypot(f[1]);
    let peak = sol.forces.iter().map(n).fold(0.0, f64::max);
    sol.forces.first().is_some_and(|f| n(f) < share * peak)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Polygon;
    use crate::plan::geometry::HalfPlanes;
    use crate::plan::opt_traj::ObstaclePart;
    use crate::plan::PlannerSettings;

    /// The walker with its true parameters in an empty 5 m x 6 m room, and the held rear-right leg's
    /// single-leg problem of a step from rest.
    fn fixture() -> (Planner, OptTrajSpec) {
        let p = crate::plan::test_room::open_room(PlannerSettings::default(), 4.0);
        let s = [2.5, 3.0, 0.0, 0.0, 0.0, 0.0];
        let robot = crate::plan::pregrasp_pose(&s, &p.object.legs[3], p.robot.file.gripper.offset);
        let step = p.step_problem(&s, &robot, Some(3)).unwrap();
        let slot = step.spec.legs.iter().position(|l| l.leg == 3).unwrap();
        (p, step.single_leg(slot))
    }

    /// A solution whose forces are `forces` (one per step), all else empty.
    fn with_forces(forces: &[[f64; 2]]) -> OptTrajSolution {
        OptTrajSolution {
            states: vec![[0.0; 6]; forces.len() + 1],
            forces: forces.to_vec(),
            legs: vec![3; forces.len()],
            trajectory_cost: 1.0,
            action_cost: 0.0,
            switching_cost: 0.0,
            active_rows: 0,
        }
    }

    #[test]
    fn a_held_leg_that_pushes_now_is_kept_over_a_resolve_that_defers() {
        let share = PlannerSettings::default().unstick_share;
        let pushes = with_forces(&[[4.0, 0.0], [4.0, 0.0], [4.0, 0.0]]);
        // the first step's force a tenth of the largest: below any share above 0.1
        let defers = with_forces(&[[0.4, 0.0], [4.0, 0.0], [4.0, 0.0]]);
        assert!(share > 0.1 && !super::defers(&pushes, share) && super::defers(&defers, share));
        // the held leg: the first solution that pushes now stays
        assert!(!takes_resolve(true, Some(&pushes), Some(&defers), share));
        // a leg the robot does not hold, or a first solution that defers too: the re-solve
        assert!(takes_resolve(false, Some(&pushes), Some(&defers), share));
        assert!(takes_resolve(true, Some(&defers), Some(&defers), share));
        // a re-solve that pushes now is taken
        assert!(takes_resolve(true, Some(&pushes), Some(&pushes), share));
        // share 0 turns the rule off: nothing defers
        assert!(takes_resolve(true, Some(&pushes), Some(&defers), 0.0));
    }

    #[test]
    fn the_resolve_is_taken_when_it_has_a_solution_or_the_first_has_none() {
        let share = PlannerSettings::default().unstick_share;
        let pushes = with_forces(&[[4.0, 0.0], [4.0, 0.0]]);
        // no re-solve solution: the first stays when it passed the grasp-pose check
        assert!(!takes_resolve(true, Some(&pushes), None, share));
        assert!(!takes_resolve(false, Some(&pushes), None, share));
        // neither has one: the re-solve's outcome (its status and why) is reported
        assert!(takes_resolve(true, None, None, share));
        assert!(takes_resolve(false, None, Some(&pushes), share));
        assert!(takes_resolve(true, None, Some(&pushes), share));
    }

    #[test]
    fn a_problem_proven_infeasible_is_not_solved_again_in_the_step() {
        let (p, mut spec) = fixture();
        // two overlapping obstacles over the whole room, the left one up to x = 2.6 and the right one
        // from x = 2.4: no position is outside both (bound propagation proves it)
        for (id, (x0, x1)) in [(-1.0, 2.6), (2.4, 6.0)].into_iter().enumerate() {
            let part = Polygon::new(vec![[x0, -1.0], [x1, -1.0], [x1, 7.0], [x0, 7.0]]);
            spec.obstacles.push(ObstaclePart {
                id: 90 + id,
                hp: HalfPlanes::from_convex(&part),
            });
        }
        let rows = Corridor::default();
        let (sol, first, why, _) = p.solve_one(&spec, Some(3), &[], Vec::new(), None, &rows);
        assert!(sol.is_none());
        assert_eq!(first.status, Status::Infeasible);
        assert!(first.time_s > 0.0 && !why.contains("earlier"), "{why}");
        // the same problem again: no solve at all (a memo hit spends no solver time)
        let (sol, again, why, _) = p.solve_one(&spec, Some(3), &[], Vec::new(), None, &rows);
        assert!(sol.is_none());
        assert_eq!(again.status, Status::Infeasible);
        assert_eq!(again.time_s, 0.0, "solved again: {why}");
        assert!(why.contains("earlier in this step"), "{why}");
        // a clone and the next MPC step start without the memo
        let (_, cloned, _, _) = p.clone().solve_one(&spec, Some(3), &[], Vec::new(), None, &rows);
        assert!(cloned.time_s > 0.0);
        p.infeasible.clear();
        let (_, next, _, _) = p.solve_one(&spec, Some(3), &[], Vec::new(), None, &rows);
        assert!(next.time_s > 0.0);
    }

    #[test]
    fn the_approached_leg_is_solved_again_about_the_nominal_when_its_last_plan_rules_it_out() {
        // a wall north of the object (y 3.9 to 4.0, x 1 to 4); the goal east of the object
        let wall = "[{name: wall, box: {center: [2.5, 3.95], size: [3.0, 0.1]}}]";
        let mut p = crate::plan::test_room::room_with(PlannerSettings::default(), 4.0, wall);
        let s = [2.5, 3.0, 0.0, 0.0, 0.0, 0.0];
        // the front-left leg; the robot away from the object: it is on its way to a leg, it holds none
        let leg = 0;
        let step = p.step_problem(&s, &[1.0, 1.0, 0.0], None).unwrap();
        let slot = step.spec.legs.iter().position(|l| l.leg == leg).unwrap();
        // the leg's last plan lies north of the wall, pulling north: the rows laid about its grasp poses
        // ask the base to be north of the wall from the first step on, which the object cannot follow
        let h = p.settings.horizon;
        let own = Guess {
            states: vec![[2.5, 4.5, 0.0, 0.0, 0.0, 0.0]; h + 1],
            legs: vec![leg; h],
            forces: vec![[0.0, 1.0]; h],
        };
        // a leg the robot is not on its way to is not solved again: infeasible
        let (sol, first, _, _) = p.solve_leg_about(&step, slot, &[], None, Some(&own), &s);
        assert!(sol.is_none());
        assert_eq!(first.status, Status::Infeasible);
        assert!(first.time_s > 0.0);
        // a cutoff means "nothing cheaper", no retry either
        p.infeasible.clear();
        p.approaching = Some(leg);
        let (sol, _, _, _) = p.solve_leg_about(&step, slot, &[], Some(1e9), Some(&own), &s);
        assert!(sol.is_none());
        // the leg it is on its way to is solved once more about the nominal path, which has a plan,
        // with the rows laid about the nominal path
        p.infeasible.clear();
        let (sol, again, why, rows) = p.solve_leg_about(&step, slot, &[], None, Some(&own), &s);
        assert!(sol.is_some(), "{why}");
        assert_eq!(again.status, Status::Optimal);
        let nominal = p.robot_ref(&step, leg, None, &s);
        assert_eq!(rows, p.clearance(&step, slot, &nominal));
        // the work of both solves is counted
        assert!(again.nodes > first.nodes && again.time_s > first.time_s);
    }

    #[test]
    fn only_the_same_problem_and_no_cutoff_count() {
        let (p, spec) = fixture();
        let rows = Corridor::default();
        // feasible: nothing is recorded, and it solves each time
        let (sol, st, _, _) = p.solve_one(&spec, Some(3), &[], Vec::new(), None, &rows);
        let total = sol.expect("a step from rest in an empty room is feasible").sol.total();
        assert!(st.nodes > 0);
        // below a cutoff under its optimum it is "infeasible" (nothing cheaper), which proves nothing
        // about the problem itself: it is not recorded
        let (sol, cut, _, _) = p.solve_one(&spec, Some(3), &[], Vec::new(), Some(total - 1.0), &rows);
        assert!(sol.is_none());
        assert_eq!(cut.status, Status::Infeasible);
        let (sol, st, _, _) = p.solve_one(&spec, Some(3), &[], Vec::new(), None, &rows);
        assert!(sol.is_some() && st.nodes > 0);
    }
}

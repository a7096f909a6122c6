//! The robot's checks: whether its disc at the grasp poses of a solution stays in its free space, and
//! the robot-clearance rows of a leg's problem (their reference, the rows, and the force lines locked
//! for a re-solve), on [`super::robot_clearance`].

use super::force_cone::ForceCone;
use super::guess::Guess;
use super::legs::{grasp_pose, leg_world};
use super::opt_traj::{step_limit, OptTrajSolution};
use super::planner::Planner;
use super::robot_clearance::{clear_line, clearance_rows, Corridor, ForceLine, RobotRef};
use super::step_problem::StepProblem;

/// Added to every robot-clearance row's bound (m): room for the heading's linearisation error.
const ROBOT_ROW_SLACK: f64 = 0.01;

impl Planner {
    /// The first horizon step at which the robot's disc, standing at the grasp pose of that step's leg
    /// and force, leaves its free space ([`Planner::robot_space`]), with the pose. The pose is checked
    /// at the start and the end of each of the first
    /// [`PlannerSettings::robot_check_steps`](super::PlannerSettings::robot_check_steps) steps (the base
    /// follows the grasp pose as the object moves with the force held); `None` when the robot stays
    /// clear there.
    pub fn robot_collision(&self, sol: &OptTrajSolution) -> Option<(usize, [f64; 2])> {
        self.robot_collision_within(sol, self.settings.robot_check_steps, &[])
    }

    /// As [`Planner::robot_collision`] over the first `steps` steps; a leg with a cone in `cones` (the
    /// held leg) has its base on its current line at every step ([`held_line`]: the executor's force
    /// tracking carries the base with the leg and does not swing it to the force's line).
    pub(super) fn robot_collision_within(
        &self,
        sol: &OptTrajSolution,
        steps: usize,
        cones: &[ForceCone],
    ) -> Option<(usize, [f64; 2])> {
        let offset = self.robot.file.gripper.offset;
        let on_line = |s: &[f64; 6], leg, e: [f64; 2]| {
            let g = leg_world(s, leg);
            [g[0] + offset * e[0], g[1] + offset * e[1]]
        };
        for (t, (f, &l)) in sol.forces.iter().zip(&sol.legs).enumerate().take(steps) {
            let Some(leg) = self.object.legs.get(l) else {
                return Some((t, [f64::NAN; 2]));
            };
            let line = held_line(cones, l);
            // a held base already in the margin where it is now may stay there, no deeper
            let floor = match (line, sol.states.first()) {
                (Some(e), Some(s0)) => self.robot_space.depth(on_line(s0, leg, e)).min(0.0) - 1e-9,
                _ => 0.0,
            };
            for s in sol.states.iter().skip(t).take(2) {
                let p = match line {
                    Some(e) => on_line(s, leg, e),
                    None => {
                        let p = grasp_pose(s, leg, offset, *f);
                        [p[0], p[1]]
                    }
                };
                let free = match line {
                    Some(_) if floor < 0.0 => self.robot_space.depth(p) >= floor,
                    _ => self.robot_space.is_free(p),
                };
                if !free {
                    return Some((t, [p[0], p[1]]));
                }
            }
        }
        None
    }

    /// The reference of the robot-clearance rows of `leg`: its own previous solution shifted by one step
    /// when it has one, else the nominal path with the force line along the nominal motion; the held
    /// leg's base on its current line ([`held_line`]).
    pub(super) fn robot_ref(
        &self,
        step: &StepProblem,
        leg: usize,
        own: Option<&Guess>,
        object_state: &[f64; 6],
    ) -> RobotRef {
        let h = self.settings.horizon;
        let line = held_line(&step.spec.cones, leg);
        if let Some(g) = own.filter(|g| g.states.len() == h + 1 && g.forces.len() == h) {
            let s = g.shifted(*object_state, h);
            return RobotRef {
                states: s.states,
                forces: s.forces,
                line,
            };
        }
        let n = &step.nominal;
        RobotRef {
            states: n.clone(),
            forces: (0..h).map(|t| [n[t + 1][0] - n[t][0], n[t + 1][1] - n[t][1]]).collect(),
            line,
        }
    }

    /// The robot-clearance rows of `step.spec.legs[slot]` about `reference` (none when
    /// [`PlannerSettings::robot_clearance`](super::PlannerSettings::robot_clearance) is off), tied to the leg's binaries in the joint problem.
    pub(super) fn clearance(&self, step: &StepProblem, slot: usize, reference: &RobotRef) -> Corridor {
        if !self.settings.robot_clearance || self.rows_off {
            return Corridor::default();
        }
        let spec = &step.spec;
        let leg = &self.object.legs[spec.legs[slot].leg];
        let offset = self.robot.file.gripper.offset;
        let v0 = spec.start[3].hypot(spec.start[4]);
        let h = spec.a.len();
        // how far the object can move by step t (per axis), and how far the base can then be from the
        // reference's
        let travel = |t: usize| (1..=t).map(|k| step_limit(spec.v_max, v0, k, h) * spec.dt).sum::<f64>();
        let reach = |t: usize| 2.0 * std::f64::consts::SQRT_2 * travel(t) + 2.0 * offset + 0.1;
        Corridor {
            rows: clearance_rows(
                &self.robot_space,
                leg,
                offset,
                reference,
                reach,
                travel,
                ROBOT_ROW_SLACK,
                slot,
            ),
            lines: Vec::new(),
        }
    }

    /// The reference and locked lines for a re-solve about `sol`: each step whose grasp pose leaves the
    /// robot's free space gets the nearest clear force line, locked; the held leg's base keeps its line
    /// in `cones` whatever the force, so it locks nothing (the re-solve is about `sol`'s states).
    pub(super) fn relock(
        &self,
        sol: &OptTrajSolution,
        slot: usize,
        leg: usize,
        cones: &[ForceCone],
    ) -> (RobotRef, Vec<ForceLine>) {
        let l = &self.object.legs[leg];
        let offset = self.robot.file.gripper.offset;
        let mut forces = sol.forces.clone();
        let mut lines = Vec::new();
        let line = held_line(cones, leg);
        for (t, u) in forces.iter_mut().enumerate().filter(|_| line.is_none()) {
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
            line,
        };
        (reference, lines)
    }
}

/// The held leg's base direction from the leg (unit): the reverse of its cone's line from the base to
/// the leg, for `leg` when `cones` has its cone (the leg is held), else `None`.
pub(super) fn held_line(cones: &[ForceCone], leg: usize) -> Option<[f64; 2]> {
    cones.iter().find(|c| c.leg == leg).map(|c| [-c.line[0], -c.line[1]])
}

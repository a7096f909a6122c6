//! The `Binaries` leg strategy: one MIQP with one-hot leg binaries per step, seeded by the single-leg
//! problem of the held leg (holding none, the leg cheapest to reach), with every leg's robot-clearance
//! rows tied to its binaries; without a seed plan the other legs' single-leg problems decide.

use super::force_cone::on_side_of;
use super::guess::Guess;
use super::opt_traj::{OptTraj, OptTrajSolution};
use super::planner::Planner;
use super::result::MiqpStats;
use super::robot_clearance::Corridor;
use super::solve::Solved;
use super::step_problem::StepProblem;
use crate::miqp::{Status, WarmStart};

/// All legs' corridors together (the joint problem's).
fn joint(parts: &[Corridor]) -> Corridor {
    Corridor {
        rows: parts.iter().flat_map(|c| c.rows.iter().copied()).collect(),
        lines: parts.iter().flat_map(|c| c.lines.iter().copied()).collect(),
    }
}

impl Planner {
    /// The `Binaries` leg strategy: the seed leg's single-leg problem, then the joint problem with one-hot
    /// leg binaries seeded by it, or the other legs' single-leg problems when one switch costs at least
    /// the seed's total. The best solution and its slot.
    pub(super) fn solve_binaries(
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
                let r = self.robot_ref(
                    step,
                    legs[slot].leg,
                    self.prev_leg[legs[slot].leg].as_ref(),
                    object_state,
                );
                self.clearance(step, slot, &r)
            })
            .collect();
        let mut seed_total = None;
        let mut joint_spec = step.spec.clone();
        if self.settings.seed_binaries {
            let leg = legs[seed_slot].leg;
            let own = self.prev_leg[leg].as_ref();
            let guesses = self.guesses(step, own, leg, object_state);
            let (sol, st, why, rows) = self.solve_leg_about(step, seed_slot, &guesses, None, own, object_state);
            joint_rows[seed_slot] = rows;
            if let Some(Solved { sol, .. }) = &sol {
                // the joint problem takes the push/pull side of the seed (so the embedded seed is feasible)
                joint_spec = on_side_of(&step.spec, sol);
            }
            stats.push(st);
            match sol {
                Some(Solved { sol, ot, x }) => {
                    self.prev_leg[leg] = Some(Guess::of(&sol));
                    seed_total = Some(sol.total());
                    let rows = joint(&joint_rows);
                    match OptTraj::build_with_rows(&joint_spec, &rows) {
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
        // the legs other than the seed's, for their single-leg problems
        let others: Vec<usize> = (0..legs.len()).filter(|&k| k != seed_slot).collect();
        if self.settings.seed_binaries && seed_total.is_none() {
            // the seed leg has no plan: a joint search would start without an incumbent, and none of
            // 31 such searches on 20 cluttered seeds found a plan (23 infeasible, 8 at the time limit;
            // BENCHMARKS.md, issue 6); the other legs' single-leg problems decide, as for `Enumerate`,
            // and the next step's joint search is seeded by the leg chosen here
            reasons.extend(seed_why);
            self.enumerate_legs(step, &others, object_state, &mut best, stats, reasons);
            return best;
        }
        // the cost of action every joint point pays for its first step's leg
        let min_action = legs.iter().map(|l| l.action_cost).fold(f64::INFINITY, f64::min);
        if seed_total.is_some_and(|t| step.spec.switch_cost + min_action >= t) {
            // Every joint point with a leg switch costs at least `switch_cost` plus the cost of
            // action of its first leg (the other terms are >= 0), so none beats the seed: the joint
            // optimum holds one leg over the horizon, and the joint problem restricted to one leg is
            // that leg's single-leg problem with the same objective. It is solved exactly as the
            // other legs' single-leg problems with the best total so far as cutoff.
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
            let (sol, st, why, _) = self.solve_one(&joint_spec, None, &guesses, seeds, None, &rows);
            let cut_short = matches!(
                st.status,
                Status::LimitWithIncumbent { .. } | Status::LimitNoIncumbent { .. }
            );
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
            // the joint search ended at its limit without proving its incumbent (or the seed) best, or
            // neither the seed nor the joint problem has a plan (the held leg's base, kept on its line,
            // may have none near an obstacle): the other legs' single-leg problems, cut off by the best
            // total so far, so the plan is never worse than `Enumerate`'s
            if cut_short || best.is_none() {
                self.enumerate_legs(step, &others, object_state, &mut best, stats, reasons);
            }
        }
        best
    }
}

//! The `Enumerate` leg strategy: one single-leg problem per leg, cheapest cost of action first, with
//! the best total so far as cutoff (also the `Binaries` strategy's path when a switch cannot pay).

use super::guess::Guess;
use super::opt_traj::OptTrajSolution;
use super::planner::Planner;
use super::result::MiqpStats;
use super::solve::Solved;
use super::step_problem::StepProblem;

impl Planner {
    /// Solves the single-leg problems of `slots`, cheapest cost of action first, keeping the cheapest
    /// total in `best`: a leg whose cost of action alone reaches the best total so far cannot win (the
    /// trajectory cost is a sum of squares) and is skipped, the others are searched with that total as
    /// cutoff.
    pub(super) fn enumerate_legs(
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
            let (sol, st, why, _) = self.solve_leg_about(step, slot, &guesses, cutoff, own, object_state);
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
}

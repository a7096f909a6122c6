//! Warm-start guesses: a solution's states, legs and forces ([`Guess`]), shifted by one MPC step for
//! the next call, and the guesses a single-leg problem is warm-started from, in order.

use super::opt_traj::OptTrajSolution;
use super::planner::Planner;
use super::step_problem::StepProblem;

/// A solution's path, legs and forces, kept to warm-start the next call.
#[derive(Debug, Clone)]
pub(super) struct Guess {
    pub(super) states: Vec<[f64; 6]>,
    pub(super) legs: Vec<usize>,
    pub(super) forces: Vec<[f64; 2]>,
}

impl Guess {
    pub(super) fn of(sol: &OptTrajSolution) -> Guess {
        Guess {
            states: sol.states.clone(),
            legs: sol.legs.clone(),
            forces: sol.forces.clone(),
        }
    }

    pub(super) fn shifted(&self, start: [f64; 6], h: usize) -> Guess {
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

impl Planner {
    /// Warm-start guesses for a single-leg problem of `leg`, tried in this order until one is accepted:
    /// its own previous solution shifted by one step, the previous plan's shifted path and the
    /// collision-free nominal path, both held at this leg.
    pub(super) fn guesses(
        &self,
        step: &StepProblem,
        own: Option<&Guess>,
        leg: usize,
        object_state: &[f64; 6],
    ) -> Vec<Guess> {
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
}

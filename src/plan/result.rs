//! What one planning step returns: the [`Plan`] with its [`PlanStatus`], its [`CostParts`] and the
//! [`MiqpStats`] of every MIQP solved for it.

use super::legs::PushPull;
use crate::geometry::Point;
use crate::miqp::Status;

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
    /// Interior-point iterations of those solves.
    pub iterations: u64,
    /// Wall-clock time (s).
    pub time_s: f64,
    /// Variables and binaries.
    pub size: (usize, usize),
    /// Whether the warm start became the first incumbent.
    pub warm_start_accepted: bool,
}

impl MiqpStats {
    /// Adds the work of `other`, a solve done for the same decision (the other push/pull side, or the
    /// re-solve about a solution), to this one's: nodes, convex solves, interior-point iterations and
    /// wall-clock time.
    pub(super) fn add_work(&mut self, other: &MiqpStats) {
        self.time_s += other.time_s;
        self.nodes += other.nodes;
        self.relaxations += other.relaxations;
        self.iterations += other.iterations;
    }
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
    /// The world-frame force for the next step (zero when staying put, and on a grasp step with
    /// [`PlannerSettings::hold_on_grasp`](super::PlannerSettings::hold_on_grasp): then `forces` and
    /// `trajectory` are the plan as solved, which the next step re-plans from the state after the grasp).
    pub force: [f64; 2],
    /// Forces over the horizon, as solved.
    pub forces: Vec<[f64; 2]>,
    /// The leg of each horizon step.
    pub legs: Vec<usize>,
    /// The predicted object states `xi(0..=h)`.
    pub trajectory: Vec<[f64; 6]>,
    /// The robot's path to the leg's pre-grasp pose, ending with the straight approach into it
    /// ([`APPROACH`](super::APPROACH)) for a new grasp.
    pub robot_path: Vec<Point>,
    /// The robot's base pose while applying `force`; for a new grasp without force, the pre-grasp
    /// pose at the end of `robot_path` (where the leg will be when the robot gets there,
    /// [`PlannerSettings::intercept`](super::PlannerSettings::intercept)).
    pub grasp_pose: Option<[f64; 3]>,
    /// Cost parts of the chosen solution.
    pub cost: CostParts,
    /// Every MIQP solved for this step.
    pub stats: Vec<MiqpStats>,
}

impl Plan {
    pub(super) fn stay(reason: impl Into<String>, stats: Vec<MiqpStats>) -> Self {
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

//! The planner's settings: the leg strategy and [`PlannerSettings`] with its defaults and range check;
//! the builder, [`PlannerSettingsBuilder`], is in `settings/builder.rs`.

use std::time::Duration;

use super::opt_traj::{ForceLimit, Weights};

mod builder;
pub use builder::PlannerSettingsBuilder;

/// How the leg is chosen.
///
/// In closed loop the two often solve the same problems. While a leg is held and a change of leg is
/// not predicted safe ([`PlannerSettings::check_change_drift`]: the object would coast unheld), the
/// step's problem has the held leg only, and both solve its single-leg MIQP. `Binaries` (with
/// [`PlannerSettings::seed_binaries`], the default) first solves one leg's problem as its seed (the
/// held leg, or the cheapest to reach) and runs the joint search
/// only when a leg switch inside the horizon could beat that seed (`switch_cost` plus the smallest
/// cost of action below the seed's total); otherwise it solves the other legs' single-leg problems
/// as `Enumerate` does. On the shipped scenes, with posteriors learned from simulated trials, the
/// joint search ran in none of the MPC steps of 20 seeds per scene (`joint_searches` in
/// `pamkit sim`'s report.json): there both strategies make the same plans from the same solves
/// (BENCHMARKS.md, issue 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegStrategy {
    /// One MIQP per graspable leg plus its cost of action (the paper's Algorithm 1).
    Enumerate,
    /// One MIQP with one-hot leg binaries per step (the default).
    Binaries,
}

/// Planner settings; make them with [`PlannerSettings::default`] or [`PlannerSettingsBuilder`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSettings {
    /// MPC horizon `h` in steps. Default 10.
    pub horizon: usize,
    /// MPC step `dT` (s). Default 0.5.
    pub dt: f64,
    /// Model sub-step used to build each step's dynamics (s). Default 0.05.
    pub substep: f64,
    /// Cost weights. Default [`Weights::default`].
    pub weights: Weights,
    /// Leg strategy. Default [`LegStrategy::Binaries`].
    pub strategy: LegStrategy,
    /// Wall-clock limit of each MIQP. Default 0.5 s (the paper's).
    pub time_limit: Duration,
    /// `Binaries` only: wall-clock limit of the joint MIQP (at most [`PlannerSettings::time_limit`]).
    /// When it ends at the limit, the other legs' single-leg problems are solved too, with the best
    /// total so far as cutoff, so the plan is never worse than `Enumerate`'s. Default 50 ms: on the
    /// cluttered scene about one joint problem in a hundred otherwise runs into the 0.5 s limit
    /// (BENCHMARKS.md, issue 6).
    pub joint_time_limit: Duration,
    /// Extra growth of the obstacles beyond the object's footprint radius (m). Default 0.05.
    pub margin: f64,
    /// The margin of the last resort (m, at most [`PlannerSettings::margin`]): should no leg have a
    /// feasible plan with `margin` (the object's momentum carries it into the margin's band, or it is
    /// already there), the step is planned once more with the obstacles grown by the footprint radius
    /// plus this; every predicted position is still checked against that free space, so the disc about
    /// the footprint keeps out of the scene. Equal to `margin` turns it off. Default 0.0.
    pub fallback_margin: f64,
    /// Turn-rate limit of the object (rad/s). Default 1.0.
    pub omega_max: f64,
    /// Force-limit shape. Default [`ForceLimit::Round`].
    pub force_limit: ForceLimit,
    /// Use the previous call's solution as warm start. Default true.
    pub warm_start: bool,
    /// Candidates strong-branched per B&B node ([`crate::miqp::Settings::strong_branching`]). Default 0:
    /// on the shipped scenes each strong-branching relaxation costs as much as a node and the
    /// pseudocost averages branch about as well (BENCHMARKS.md, planner section).
    pub strong_branching: usize,
    /// Lazy obstacle disjunctions ([`super::lazy`]): each MIQP starts with the disjunction of a grown
    /// obstacle part at a horizon step only when the part's outer distance from that step's segment
    /// of some warm-start path is below this (m), and adds the others when its solution fails them; the
    /// optimum is the full problem's either way. Infinity keeps every disjunction from the start.
    /// Default 0.06: the parts a warm-start path touches (against keeping them all, the cluttered
    /// scene's p99 MIQP time per step fell from about 110 to 29 ms, with
    /// [`PlannerSettings::cover_branching`] to 20 ms), and also those a feasible one runs along: its
    /// states lie outside every grown part, so with 0 the disjunctions it is held by were left out and
    /// came back one lazy round later. 0.06 m against 0: clarabel iterations over 20 closed-loop seeds
    /// 9% fewer on the cluttered scene (p99 per step 434 -> 385), 8% on the simple one, 5% on the
    /// bedside one, the same paths (BENCHMARKS.md, issue 6).
    pub lazy_reach: f64,
    /// Branch on the obstacle disjunctions' cover rows, one child per face
    /// ([`crate::miqp::Settings::cover_branching`]). Default true: with lazy disjunctions the few left
    /// are the ones that bind, and one child per face closes them in fewer nodes than single binaries
    /// (cluttered scene: at most 17 nodes per step against 28).
    pub cover_branching: bool,
    /// Clarabel's tolerances for every relaxation ([`crate::miqp::Settings::relaxation_tol`]), in
    /// `(0, 1e-6]`. Default 1e-8: the relaxations are measured from their costs' reference, so this is
    /// relative to the MIQP objective, and the bounds stay ten times inside the 1e-6 gaps. Against the
    /// engine's 1e-9 (both centred): 5.0% fewer interior-point iterations over 20 closed-loop seeds of
    /// the simple scene and 3.7% of the cluttered one, the same nodes and paths (BENCHMARKS.md, issue 6).
    pub relaxation_tol: f64,
    /// Clarabel's equilibration of each relaxation's data ([`crate::miqp::Settings::equilibrate`]).
    /// Default false: OptTraj's rows and costs are already in metres, radians, newtons and seconds,
    /// measured from their reference, and without the rescaling the relaxations take fewer
    /// interior-point iterations (over 20 closed-loop seeds of posterior 1, `binaries`: -5.7% on the
    /// simple scene, -6.4% on the cluttered one, -5.0% on the bedside one) and each setup is cheaper;
    /// a relaxation that does not end solved or infeasible is retried equilibrated (BENCHMARKS.md,
    /// issue 6).
    pub equilibrate: bool,
    /// Every how many B&B nodes the rounding heuristic solves the relaxation's rounded binaries
    /// ([`crate::miqp::Settings::rounding_frequency`], 0 never). Default 0: the warm starts (the
    /// previous plan's binaries and the nominal path's) give the first incumbent, and over 20
    /// closed-loop seeds per scene the heuristic's convex solves (12-14% of the interior-point
    /// iterations) closed no node: the node counts were the same without them (BENCHMARKS.md, issue 6).
    pub rounding_frequency: u64,
    /// Threads of each MIQP search ([`crate::miqp::Settings::threads`]), 1 or 2: with 2 a helper
    /// thread solves ahead the relaxation the search will most likely need next (a warm start's
    /// convex problem beside the root, the next open node beside the current one). The plans are the
    /// same with 1 or 2, bit for bit; only the time per MIQP differs. Default 2: one planner on a
    /// machine with two cores or more (the robot's case); use 1 when other work keeps the cores busy,
    /// as `pamkit sim --jobs 2` does (BENCHMARKS.md, issue 6).
    pub miqp_threads: usize,
    /// `Binaries` only: first solve the single-leg problem of the held leg (or, holding none, of the
    /// leg cheapest to reach) and give its solution to the joint search as a starting incumbent, so the
    /// joint problem always has one when that leg's problem is feasible. Default true.
    pub seed_binaries: bool,
    /// How many horizon steps of a solution must keep the robot's disc at its grasp pose clear of the
    /// scene ([`Planner::robot_collision`](super::Planner::robot_collision)); a solution that fails is
    /// rejected like one entering a grown obstacle (with [`PlannerSettings::robot_clearance`] after one
    /// re-solve about it). Default 1: the executed step, at its start and end. 0 turns the check off.
    pub robot_check_steps: usize,
    /// Constrain the robot's disc at its grasp pose to the free space in the MIQP itself, by linear
    /// rows about a reference ([`super::robot_clearance`]). Default true.
    pub robot_clearance: bool,
    /// Growth of the obstacles beyond the robot's radius (m) for its grasp poses and its travel between
    /// grasps. Default 0.02.
    pub robot_margin: f64,
    /// Drop a leg change when the object, coasting unheld while the robot travels to the new leg and
    /// re-grasps (travel at `min(limits.max_speed, base.max_wheel_speed)` plus
    /// [`PlannerSettings::regrasp_time`]), would leave its free space under the planner's model.
    /// Default true.
    pub check_change_drift: bool,
    /// Time to release a leg and grasp another (s), for [`PlannerSettings::check_change_drift`].
    /// Default 1.0 (the simulator's `grasp_time`).
    pub regrasp_time: f64,
    /// A plan whose leg is not the held one (a first grasp or a leg change) applies no force on its
    /// first step: the robot travels and grasps first, and the force planned now would meet an object
    /// that coasted (and, with process noise, turned) meanwhile; the next step plans from the state then.
    /// The drift check ([`PlannerSettings::check_change_drift`]) covers that step too. Default true.
    pub hold_on_grasp: bool,
    /// When the held leg's problem fails with the robot-clearance rows while another leg's does not,
    /// solve the held leg once more without the rows (the executed step's grasp poses are still checked
    /// exactly, [`PlannerSettings::robot_check_steps`]) and keep it if it costs no more than the change:
    /// a change costs the robot's travel and the re-grasp while the object coasts unheld. Default true.
    pub prefer_held_leg: bool,
    /// When the held leg's plan with the robot-clearance rows defers its force (the first step's force
    /// below this share of the plan's largest) while the object is slower than
    /// [`PlannerSettings::unstick_speed`], solve the held leg once more without the rows (the executed
    /// step's grasp poses are still checked exactly) and keep that plan when it costs less. The rows are
    /// linear about a reference: beside a doorway's wall they can leave the first step almost no force,
    /// so each MPC step plans to push on the next one and the object stalls (`scenes/cluttered.yaml`,
    /// seed 6: about 25 s, path 1.51 times the shortest; BENCHMARKS.md). The same re-solve follows a
    /// plan that brakes the object it set moving (at least `unstick_speed`; the first force within 60
    /// degrees of against the motion) only to push along it from the next step: kept when cheaper, and
    /// either way the held leg's solution the next step's rows are laid about, so the rows of the
    /// braking plan do not come back (seed 12: a 50 s push-and-brake cycle beside the partition, path
    /// 1.67 times the shortest, then 1.27). Either re-solve runs only when some row holds with
    /// equality at the plan ([`OptTrajSolution::active_rows`](super::OptTrajSolution::active_rows)): with
    /// none active the rows do not shape it, and the re-solve found the same cost every time (65 of 65
    /// on the simple and cluttered scenes). And when the held leg's solution, its executed steps
    /// clear, is solved once more about itself because its base leaves the free space later in the
    /// horizon, and that re-solve defers while the first did not, the first is kept: the base keeps its
    /// line over the whole horizon in the re-solve's rows, which beside a wall's end held the force down
    /// for 30 s (posterior 2 seed 6, path 1.37 times the shortest, then 1.16; BENCHMARKS.md). In
    /// `[0, 1]`, 0 turns all three off. Default 0.25.
    pub unstick_share: f64,
    /// The object's speed (m/s) below which a deferring plan is solved again
    /// ([`PlannerSettings::unstick_share`]). At least 0. Default 0.05.
    pub unstick_speed: f64,
    /// Extra clearance (m, beyond the robot's radius and [`PlannerSettings::robot_margin`]) the
    /// pre-grasp pose of a leg change must keep from the scene along the object's predicted coast
    /// ([`PlannerSettings::check_change_drift`]): the object also drifts and turns while the robot brakes,
    /// travels and re-grasps in ways the model does not predict (process noise, braking), and the robot
    /// grasps the leg where it is then. Default 0.12.
    pub change_margin: f64,
    /// How long the robot brakes the object at the held leg before it releases it for a change (s), for
    /// the change's prediction ([`PlannerSettings::check_change_drift`]); 0: it releases at once.
    /// Default [`BRAKE_TIME`](crate::robot::run::BRAKE_TIME), 3 s, the time `pamkit run` and the
    /// simulator brake for.
    pub brake_time: f64,
    /// Holding nothing, aim the way to a leg at where the leg will be when the robot gets there
    /// ([`super::intercept`]): the object coasts under the model while the robot travels and turns, so
    /// the way ends at the pre-grasp pose of the object's predicted state at the robot's arrival (a leg
    /// whose pose is then in the scene is not offered, unless no leg is left). `false`: the pose of the
    /// object's state now. An object released while turning keeps turning under the walker's model (it
    /// has no rotational friction), and the pose of its state now turns away while the robot travels
    /// (BENCHMARKS.md). A change from a held leg is not aimed so (the object is braked first). Default
    /// true.
    pub intercept: bool,
    /// Nominal headings put the object's rolling axis ([`super::reference::rolling_axis`], from the
    /// model) along the path, turning into the goal heading near the goal ([`super::reference`]); an
    /// object without one, or `false`, gets headings interpolated linearly to the goal's. Default true.
    pub align_rolling_axis: bool,
    /// The nominal headings' turn rate (rad/s, [`super::reference::HeadingRule::turn_rate`]). Default 0.5.
    pub nominal_turn_rate: f64,
    /// Keep the held leg's force at each horizon step in the cone of directions the base can swing to
    /// by then at its wheels' speed, on its push/pull side ([`super::force_cone`]). Default false: the
    /// executor's force tracking (`Pam::force_track`) does not swing the base to the force's line but
    /// passes the sideways force through its stiff gripper, and so does the simulator
    /// ([`crate::sim::base`]); there the cone only holds the force near the grasp line, which measured
    /// much worse (BENCHMARKS.md).
    pub force_cone: bool,
    /// The part of the first MPC step the base may spend swinging before its force is on the new line:
    /// the first step's half-angle is `share * dT` times the swing rate (38 degrees for PAM at `dT` 0.5
    /// and share 1). In `(0, 1]`. Default 1.0: the simulated base delivers the force projected on its
    /// line, so a force the base reaches only late in the step still mostly gets through, and 0.5
    /// measured worse (BENCHMARKS.md, force cone section).
    pub force_cone_share: f64,
    /// How many horizon steps carry the cone (widening by the swing rate each step). Default 1: with
    /// the widening cones on the later steps the MPC measured worse (it defers the force to the steps
    /// where the cone is wide). At least 1.
    pub force_cone_steps: usize,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            horizon: 10,
            dt: 0.5,
            substep: 0.05,
            weights: Weights::default(),
            strategy: LegStrategy::Binaries,
            time_limit: Duration::from_millis(500),
            joint_time_limit: Duration::from_millis(50),
            margin: 0.05,
            fallback_margin: 0.0,
            omega_max: 1.0,
            force_limit: ForceLimit::Round,
            warm_start: true,
            strong_branching: 0,
            lazy_reach: 0.06,
            cover_branching: true,
            relaxation_tol: 1e-8,
            equilibrate: false,
            rounding_frequency: 0,
            miqp_threads: 2,
            seed_binaries: true,
            robot_check_steps: 1,
            robot_clearance: true,
            robot_margin: 0.02,
            check_change_drift: true,
            regrasp_time: 1.0,
            hold_on_grasp: true,
            prefer_held_leg: true,
            unstick_share: 0.25,
            unstick_speed: 0.05,
            change_margin: 0.12,
            brake_time: crate::robot::run::BRAKE_TIME,
            intercept: true,
            align_rolling_axis: true,
            nominal_turn_rate: 0.5,
            force_cone: false,
            force_cone_share: 1.0,
            force_cone_steps: 1,
        }
    }
}

impl PlannerSettings {
    /// Checks every field's range (the planner stays put with this reason when a field is out of range).
    pub fn validate(&self) -> Result<(), String> {
        let s = self;
        if s.horizon == 0 || s.horizon > 200 {
            return Err(format!("horizon {} must be in 1..=200", s.horizon));
        }
        for (name, v) in [
            ("dt", s.dt),
            ("substep", s.substep),
            ("omega_max", s.omega_max),
            ("nominal_turn_rate", s.nominal_turn_rate),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} = {v} must be finite and > 0"));
            }
        }
        for (name, v) in [
            ("margin", s.margin),
            ("fallback_margin", s.fallback_margin),
            ("robot_margin", s.robot_margin),
            ("regrasp_time", s.regrasp_time),
            ("change_margin", s.change_margin),
            ("brake_time", s.brake_time),
            ("unstick_speed", s.unstick_speed),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} = {v} must be finite and >= 0"));
            }
        }
        if s.fallback_margin > s.margin {
            return Err(format!(
                "fallback_margin = {} must be at most margin = {} (equal turns the fallback off)",
                s.fallback_margin, s.margin
            ));
        }
        if s.lazy_reach.is_nan() || s.lazy_reach < 0.0 {
            return Err(format!(
                "lazy_reach = {} must be >= 0 (infinity keeps every part)",
                s.lazy_reach
            ));
        }
        if !(s.relaxation_tol > 0.0 && s.relaxation_tol <= 1e-6) {
            return Err(format!(
                "relaxation_tol = {} must be in (0, 1e-6]: the MIQP gaps are 1e-6",
                s.relaxation_tol
            ));
        }
        if !(1..=2).contains(&s.miqp_threads) {
            return Err(format!(
                "miqp_threads = {} must be 1 or 2 (the search and at most one thread solving ahead)",
                s.miqp_threads
            ));
        }
        if !(s.force_cone_share > 0.0 && s.force_cone_share <= 1.0) {
            return Err(format!("force_cone_share = {} must be in (0, 1]", s.force_cone_share));
        }
        if s.joint_time_limit.is_zero() {
            return Err("joint_time_limit must be > 0 (it is capped at time_limit)".into());
        }
        if !(0.0..=1.0).contains(&s.unstick_share) {
            return Err(format!(
                "unstick_share = {} must be in [0, 1] (0 turns it off)",
                s.unstick_share
            ));
        }
        if s.force_cone_steps == 0 {
            return Err("force_cone_steps must be >= 1 (turn the cone off with force_cone)".into());
        }
        let w = &s.weights;
        if w.terminal
            .iter()
            .chain(&w.smooth)
            .chain([&w.force_rate, &w.force])
            .any(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err("weights must be finite and >= 0".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_bad_value_is_rejected_naming_its_key() {
        type Set = fn(PlannerSettingsBuilder, f64) -> PlannerSettingsBuilder;
        let non_negative: [(&str, Set); 7] = [
            ("margin", PlannerSettingsBuilder::margin),
            ("fallback_margin", PlannerSettingsBuilder::fallback_margin),
            ("robot_margin", PlannerSettingsBuilder::robot_margin),
            ("regrasp_time", PlannerSettingsBuilder::regrasp_time),
            ("change_margin", PlannerSettingsBuilder::change_margin),
            ("brake_time", PlannerSettingsBuilder::brake_time),
            ("unstick_speed", PlannerSettingsBuilder::unstick_speed),
        ];
        for (key, set) in non_negative {
            assert!(set(PlannerSettingsBuilder::new(), 0.0).build().is_ok(), "{key} = 0");
            for bad in [-1.0, f64::NAN, f64::INFINITY] {
                let err = set(PlannerSettingsBuilder::new(), bad).build().unwrap_err();
                assert!(err.contains(key) && err.contains(">= 0"), "{key} = {bad}: {err}");
            }
        }
        for bad in [-1.0, f64::NAN] {
            let err = PlannerSettingsBuilder::new().lazy_reach(bad).build().unwrap_err();
            assert!(
                err.contains("lazy_reach") && err.contains(">= 0"),
                "lazy_reach = {bad}: {err}"
            );
        }
        assert!(PlannerSettingsBuilder::new().lazy_reach(f64::INFINITY).build().is_ok());
        for bad in [0.0, -1e-8, 1e-5, f64::NAN, f64::INFINITY] {
            let err = PlannerSettingsBuilder::new().relaxation_tol(bad).build().unwrap_err();
            assert!(
                err.contains("relaxation_tol") && err.contains("(0, 1e-6]"),
                "{bad}: {err}"
            );
        }
        assert!(PlannerSettingsBuilder::new().relaxation_tol(1e-9).build().is_ok());
        for bad in [0, 3] {
            let err = PlannerSettingsBuilder::new().miqp_threads(bad).build().unwrap_err();
            assert!(err.contains("miqp_threads") && err.contains("1 or 2"), "{bad}: {err}");
        }
        assert!(PlannerSettingsBuilder::new().miqp_threads(2).build().is_ok());
        for bad in [0.0, -0.5, 1.5, f64::NAN] {
            let err = PlannerSettingsBuilder::new().force_cone_share(bad).build().unwrap_err();
            assert!(
                err.contains("force_cone_share") && err.contains("(0, 1]"),
                "{bad}: {err}"
            );
        }
        assert!(PlannerSettingsBuilder::new().force_cone_share(1.0).build().is_ok());
        for bad in [-0.1, 1.5, f64::NAN] {
            let err = PlannerSettingsBuilder::new().unstick_share(bad).build().unwrap_err();
            assert!(err.contains("unstick_share") && err.contains("[0, 1]"), "{bad}: {err}");
        }
        for ok in [0.0, 1.0] {
            assert!(PlannerSettingsBuilder::new().unstick_share(ok).build().is_ok(), "{ok}");
        }
        let err = PlannerSettingsBuilder::new().force_cone_steps(0).build().unwrap_err();
        assert!(err.contains("force_cone_steps") && err.contains(">= 1"), "{err}");
        let err = PlannerSettingsBuilder::new()
            .joint_time_limit(Duration::ZERO)
            .build()
            .unwrap_err();
        assert!(err.contains("joint_time_limit") && err.contains("> 0"), "{err}");
        let err = PlannerSettingsBuilder::new()
            .margin(0.03)
            .fallback_margin(0.04)
            .build()
            .unwrap_err();
        assert!(
            err.contains("fallback_margin") && err.contains("at most margin"),
            "{err}"
        );
        assert!(PlannerSettingsBuilder::new()
            .margin(0.03)
            .fallback_margin(0.03)
            .build()
            .is_ok());
        let err = PlannerSettingsBuilder::new().dt(0.0).build().unwrap_err();
        assert!(err.contains("dt") && err.contains("> 0"), "{err}");
        assert!(PlannerSettingsBuilder::new().horizon(0).build().is_err());
    }
}

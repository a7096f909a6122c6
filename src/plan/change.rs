//! Whether a leg change is safe to start ([`Planner::change_is_safe`]): the robot brakes the object at
//! the held leg, releases it, travels to the new leg and re-grasps while the object coasts unheld, and
//! grasps the new leg wherever the object has got to. The planner predicts that sequence under its
//! model and drops a change whose object leaves its free space or whose robot (rigid with the object
//! while braking, at the new pre-grasp pose afterwards) leaves its own.

use super::legs::{pregrasp_pose, GraspApproach};
use super::planner::Planner;
use crate::model::grasp_world;
use crate::robot::force_law::{at_rest, ForceLaw};

/// The longest coast the planner predicts (s).
pub(super) const MAX_COAST: f64 = 20.0;

/// The brake's fine step (s): the damping gain `max_force / max_speed` is too stiff for the model's
/// sub-step.
const BRAKE_DT: f64 = 1.0 / 120.0;

impl Planner {
    /// The brake before a release under the planner's model, as the simulator does it: while the robot
    /// holds `held`, a force `-K v` at the leg (`K = max_force / max_speed`, at most `max_force`) until
    /// the object is nearly at rest or [`PlannerSettings::brake_time`](super::PlannerSettings::brake_time)
    /// has passed; the base moves rigidly with the object. `None` when the object leaves its free space
    /// (deeper than `allowed`) or the base its own on the way; else the state at the release.
    fn predict_brake(&self, s0: &[f64; 6], robot: &[f64; 3], held: usize, allowed: f64) -> Option<[f64; 6]> {
        let law = ForceLaw::of(&self.robot.file);
        let at = self.object.legs.get(held)?.at;
        let (sn, cs) = (s0[2].sin(), s0[2].cos());
        let d = [robot[0] - s0[0], robot[1] - s0[1]];
        let rel = [cs * d[0] + sn * d[1], -sn * d[0] + cs * d[1]];
        let mut s = *s0;
        let n = (self.settings.brake_time / BRAKE_DT).round() as usize;
        for _ in 0..n {
            if at_rest(&s) {
                break;
            }
            let (sn, cs) = (s[2].sin(), s[2].cos());
            let base = [s[0] + cs * rel[0] - sn * rel[1], s[1] + sn * rel[0] + cs * rel[1]];
            if !self.robot_space.is_free(base) {
                // the simulator releases here rather than drive the base into the scene
                break;
            }
            let g = grasp_world(&s, at);
            let f = law.brake_force(&s, at);
            s = self.model.step(&self.theta, &s, f, g, BRAKE_DT).ok()?;
            if s.iter().any(|v| !v.is_finite()) || self.object_space().depth([s[0], s[1]]) < allowed {
                return None;
            }
        }
        Some(s)
    }

    /// Steps the object without force from `s0`, `n` sub-steps of `h` seconds under the planner's model,
    /// while `keep_going` holds for each new state; the last state, or `None` when the model fails (or
    /// gives a state that is not finite) or `keep_going` stops it.
    fn coast_steps(
        &self,
        s0: &[f64; 6],
        n: usize,
        h: f64,
        mut keep_going: impl FnMut(&[f64; 6]) -> bool,
    ) -> Option<[f64; 6]> {
        let mut s = *s0;
        for _ in 0..n {
            let g = grasp_world(&s, [0.0, 0.0]);
            s = self.model.step(&self.theta, &s, [0.0, 0.0], g, h).ok()?;
            if s.iter().any(|v| !v.is_finite()) || !keep_going(&s) {
                return None;
            }
        }
        Some(s)
    }

    /// Whether the object, coasting without force from `s0` for `duration` seconds (at most
    /// [`MAX_COAST`]) under the planner's model, stays in its free space (no deeper than `allowed`)
    /// with `ok` true at every sub-step's state.
    fn coast_is_free(&self, s0: &[f64; 6], duration: f64, allowed: f64, ok: impl Fn(&[f64; 6]) -> bool) -> bool {
        let sub = self.settings.substep;
        let n = (duration.min(MAX_COAST) / sub).ceil() as usize;
        self.coast_steps(s0, n, sub, |s| {
            self.object_space().depth([s[0], s[1]]) >= allowed && ok(s)
        })
        .is_some()
    }

    /// The object's state after coasting without force from `s0` for `duration` seconds (at most
    /// [`MAX_COAST`]) under the planner's model, in equal steps of at most its sub-step; `None` if the
    /// model fails.
    pub(super) fn coast(&self, s0: &[f64; 6], duration: f64) -> Option<[f64; 6]> {
        let duration = duration.clamp(0.0, MAX_COAST);
        let n = (duration / self.settings.substep).ceil() as usize;
        self.coast_steps(s0, n, duration / n.max(1) as f64, |_| true)
    }

    /// Whether a change from `held` (the robot at `robot`) to the leg of `approach` is safe to start:
    /// under the model, the brake ([`PlannerSettings::brake_time`](super::PlannerSettings::brake_time))
    /// and then the object's coast for the robot's travel at `speed`, the re-grasp and (with
    /// [`PlannerSettings::hold_on_grasp`](super::PlannerSettings::hold_on_grasp)) the grasp step keep the
    /// object in its free space (for a start already a little inside the margin: no deeper than at the
    /// start), and the new leg's pre-grasp pose, with
    /// [`PlannerSettings::change_margin`](super::PlannerSettings::change_margin) to spare, in the robot's.
    /// While the planner's `drift_off` is set (nothing else was feasible) only the pre-grasp pose is
    /// checked, without the extra margin.
    pub(super) fn change_is_safe(
        &self,
        s0: &[f64; 6],
        robot: &[f64; 3],
        held: Option<usize>,
        approach: &GraspApproach,
        speed: f64,
    ) -> bool {
        let st = &self.settings;
        let allowed = if self.drift_off {
            f64::NEG_INFINITY
        } else {
            self.object_space().depth([s0[0], s0[1]]).min(0.0) - 1e-9
        };
        let released = match held {
            Some(h) if st.brake_time > 0.0 => match self.predict_brake(s0, robot, h, allowed) {
                Some(s) => s,
                None => return false,
            },
            _ => *s0,
        };
        let hold = if st.hold_on_grasp { st.dt } else { 0.0 };
        let duration = approach.travel / speed.max(1e-3) + st.regrasp_time + hold;
        let (leg, offset) = (&self.object.legs[approach.leg], self.robot.file.gripper.offset);
        let space = if self.drift_off {
            &self.robot_space
        } else {
            &self.change_space
        };
        self.coast_is_free(&released, duration, allowed, |s| {
            let p = pregrasp_pose(s, leg, offset);
            space.is_free([p[0], p[1]])
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::{PlannerSettings, PlannerSettingsBuilder};

    /// The walker with its true parameters in an empty 5 m x 6 m room.
    fn planner(settings: PlannerSettings) -> Planner {
        crate::plan::test_room::open_room(settings, 3.0)
    }

    /// A change to `leg` after `travel` metres of the robot's travel.
    fn approach(p: &Planner, s: &[f64; 6], leg: usize, travel: f64) -> GraspApproach {
        GraspApproach {
            leg,
            pose: pregrasp_pose(s, &p.object.legs[leg], p.robot.file.gripper.offset),
            path: Vec::new(),
            travel,
            cost: 0.0,
        }
    }

    #[test]
    fn a_new_pregrasp_pose_near_a_wall_needs_the_change_margin() {
        // at rest, the rear-left leg's pre-grasp pose is 0.57 - 0.320 = 0.25 m from the wall x = 0: clear
        // of the robot's radius and margin (0.19 m), not of the change margin (0.12 m more)
        let s = [0.57, 3.0, 0.0, 0.0, 0.0, 0.0];
        for (margin, safe) in [(0.0, true), (0.12, false)] {
            let p = planner(PlannerSettingsBuilder::new().change_margin(margin).build().unwrap());
            // the robot holds the rear-right leg
            let robot = pregrasp_pose(&s, &p.object.legs[3], p.robot.file.gripper.offset);
            let a = approach(&p, &s, 2, 0.5);
            assert_eq!(
                p.change_is_safe(&s, &robot, Some(3), &a, 0.3),
                safe,
                "change_margin {margin}"
            );
            // the front-right leg on the open side is safe either way
            let b = approach(&p, &s, 1, 0.5);
            assert!(p.change_is_safe(&s, &robot, Some(3), &b, 0.3), "change_margin {margin}");
        }
    }

    #[test]
    fn the_brake_slows_the_object_before_the_release() {
        let p = planner(PlannerSettings::default());
        let s = [2.5, 3.0, 0.0, 0.3, 0.0, 0.0];
        let leg = &p.object.legs[3];
        let robot = pregrasp_pose(&s, leg, p.robot.file.gripper.offset);
        let released = p
            .predict_brake(&s, &robot, 3, f64::NEG_INFINITY)
            .expect("the brake stays in the room");
        let v = released[3].hypot(released[4]);
        assert!(v < 0.05, "released at {v} m/s");
        assert!(
            released[0] > s[0] && released[0] < s[0] + 0.3,
            "braked over {} m",
            released[0] - s[0]
        );
    }
}

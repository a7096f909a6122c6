//! One MPC step's problem data ([`StepProblem`]): the nominal trajectory, the target, the legs the
//! robot can reach with their costs of action (leg changes whose predicted coast leaves the free space
//! dropped), the linearised dynamics and the obstacles within reach (steps 1 to 5 of
//! [`super::planner`]'s docs); and the check of the input a step is planned from (a leg index out of
//! range, a state that is not finite or outside the room: [`super::Planner::plan`] stays put).

use nalgebra::{SMatrix, SVector};

use super::geometry::distance_to_polygon;
use super::legs::{cost_of_action, robot_workspace, GraspApproach};
use super::opt_traj::{step_limit, LegTerm, ObstaclePart, OptTrajSpec};
use super::planner::Planner;
use super::reference::{reference, rolling_axis, HeadingRule, Horizon, Reference, RobotSide};
use crate::model::grasp_world;

/// One MPC step's problem data, shared by both strategies (exposed for tests and export).
#[derive(Debug, Clone)]
pub struct StepProblem {
    /// The spec with every reachable graspable leg and their costs of action (`one_hot` set).
    pub spec: OptTrajSpec,
    /// The approach of each leg in `spec.legs`, same order.
    pub approaches: Vec<GraspApproach>,
    /// The nominal trajectory `xi(0..=h)` the dynamics are linearised about (collision-free positions).
    pub nominal: Vec<[f64; 6]>,
}

impl StepProblem {
    /// The spec of the single-leg problem for `spec.legs[slot]` (the `Enumerate` strategy).
    pub fn single_leg(&self, slot: usize) -> OptTrajSpec {
        let mut s = self.spec.clone();
        s.legs = vec![self.spec.legs[slot].clone()];
        s.one_hot = false;
        s.switch_cost = 0.0;
        s
    }
}

impl Planner {
    /// Why [`Planner::plan`] (and [`Planner::step_problem`]) cannot plan from this input, if it cannot.
    pub(super) fn bad_input(
        &self,
        object_state: &[f64; 6],
        robot_state: &[f64; 3],
        grasped_leg: Option<usize>,
    ) -> Option<String> {
        let n = self.object.legs.len();
        if let Some(g) = grasped_leg.filter(|&g| g >= n) {
            return Some(format!(
                "the grasped leg {g} is not a leg of `{}`, whose legs are numbered 0 to {}",
                self.object.file.name,
                n - 1
            ));
        }
        // (what it is, who it is, its values): both are checked for finite values before either is
        // checked against the room
        let inputs = [
            ("object state", "object", &object_state[..]),
            ("robot pose", "robot", &robot_state[..]),
        ];
        if let Some((what, _, v)) = inputs.iter().find(|(_, _, v)| v.iter().any(|x| !x.is_finite())) {
            return Some(format!("the {what} {v:?} is not finite"));
        }
        let room = &self.scene.file.room;
        let outside = |p: &[f64]| (0..2).any(|k| p[k] < room.min[k] || p[k] > room.max[k]);
        inputs.iter().find(|(_, _, p)| outside(p)).map(|(_, who, p)| {
            format!(
                "the {who} at [{}, {}] is outside the room {:?}..{:?} (a tracking fault or the wrong scene?)",
                p[0], p[1], room.min, room.max
            )
        })
    }

    /// Builds one MPC step's problem data, or the reason to stay put.
    pub fn step_problem(
        &self,
        object_state: &[f64; 6],
        robot_state: &[f64; 3],
        grasped_leg: Option<usize>,
    ) -> Result<StepProblem, String> {
        if let Some(why) = self.bad_input(object_state, robot_state, grasped_leg) {
            return Err(why);
        }
        let s0 = *object_state;
        let st = &self.settings;
        st.validate().map_err(|e| format!("invalid planner settings: {e}"))?;
        let (h, dt) = (st.horizon, st.dt);
        let vmax = self.robot.file.limits.max_speed;
        let goal = self.scene.file.goal.pose;
        let p0 = [s0[0], s0[1]];
        // model error can carry the object a little beyond the room shrunk by its radius: the reference
        // path starts from the nearest point inside it (the MIQP's box is widened to hold the start)
        let ws = self.object_space();
        let inside = [p0[0].max(ws.min[0]).min(ws.max[0]), p0[1].max(ws.min[1]).min(ws.max[1])];
        let path = self
            .object_space()
            .shortest_path(inside, [goal[0], goal[1]])
            .ok_or_else(|| {
                "no collision-free path for the object to the goal (the goal is inside a grown obstacle, outside \
             the room, or walled off)"
                    .to_string()
            })?;
        let rule = HeadingRule {
            axis: if st.align_rolling_axis {
                rolling_axis(&self.model, &self.theta, dt, st.substep, vmax)
            } else {
                None
            },
            turn_rate: st.nominal_turn_rate,
        };
        let side = grasped_leg.and_then(|i| self.object.legs.get(i)).map(|leg| RobotSide {
            leg: leg.at,
            offset: self.robot.file.gripper.offset,
            space: &self.robot_space,
        });
        let Reference {
            states: nominal,
            target,
        } = reference(
            &path,
            &s0,
            goal[2],
            &rule,
            side.as_ref(),
            Horizon {
                steps: h,
                dt,
                v_max: vmax,
            },
        );

        // legs and their costs of action
        let obj_idx = self.scene.obstacles.len();
        let rws = robot_workspace(&self.scene, &self.object.footprint, &s0, &self.robot, st.robot_margin);
        let mut approaches = Vec::new();
        for (i, leg) in self.object.legs.iter().enumerate() {
            if !self.robot.can_grasp(leg) {
                continue;
            }
            if let Some(a) = cost_of_action(
                &rws,
                obj_idx,
                &self.robot,
                &s0,
                [robot_state[0], robot_state[1]],
                i,
                leg,
                grasped_leg,
            ) {
                approaches.push(a);
            }
        }
        if approaches.is_empty() {
            return Err("the robot can reach no graspable leg".into());
        }
        // holding nothing, the robot grasps a leg where it will be when the robot gets there; if no leg
        // is reachable then, the ways to the legs now are kept (the robot grasps where the object has
        // got to)
        if st.intercept && grasped_leg.is_none() {
            let aimed: Vec<GraspApproach> = approaches
                .iter()
                .filter_map(|a| self.intercept(&s0, robot_state, a.clone()))
                .collect();
            if !aimed.is_empty() {
                approaches = aimed;
            }
        }
        // on the way to the leg of the last plan's new grasp, that leg costs no re-grasp
        if let (None, Some(l)) = (grasped_leg, self.approaching) {
            let regrasp = self.robot.file.planning.regrasp_cost;
            for a in approaches.iter_mut().filter(|a| a.leg == l) {
                a.cost -= regrasp;
            }
        }
        // a leg change takes the robot's travel and the re-grasp, while the object rolls on unheld: keep
        // only the changes whose predicted brake and coast stay in the free space with the new leg's
        // pre-grasp pose clear (the held leg always stays)
        if st.check_change_drift && grasped_leg.is_some() {
            let (speed, _) = self.travel_rates();
            approaches
                .retain(|a| Some(a.leg) == grasped_leg || self.change_is_safe(&s0, robot_state, grasped_leg, a, speed));
        }

        // dynamics: composed unforced sub-steps about each nominal state
        let n_sub = (dt / st.substep).ceil().max(1.0) as usize;
        let sub = dt / n_sub as f64;
        let mut a_t = Vec::with_capacity(h);
        let mut d_t = Vec::with_capacity(h);
        let mut b_t: Vec<Vec<SMatrix<f64, 6, 2>>> = vec![Vec::with_capacity(h); approaches.len()];
        let err = |e: crate::model::ModelError| format!("linearisation failed: {e}");
        for nom in nominal.iter().take(h) {
            let mut states = vec![*nom];
            for _ in 1..n_sub {
                let s = *states.last().unwrap_or(nom);
                let g = grasp_world(&s, [0.0, 0.0]);
                states.push(self.model.step(&self.theta, &s, [0.0, 0.0], g, sub).map_err(err)?);
            }
            let zeros = vec![[0.0; 2]; n_sub];
            for (slot, ap) in approaches.iter().enumerate() {
                let leg = &self.object.legs[ap.leg];
                let lin = self
                    .model
                    .linearize(&self.theta, &states, &zeros, leg.at, sub)
                    .map_err(err)?;
                let mut a = SMatrix::<f64, 6, 6>::identity();
                let mut b = SMatrix::<f64, 6, 2>::zeros();
                let mut d = SVector::<f64, 6>::zeros();
                for l in &lin {
                    a = l.a * a;
                    b = l.a * b + l.b;
                    d = l.a * d + l.d;
                }
                if slot == 0 {
                    a_t.push(a);
                    d_t.push(d);
                }
                b_t[slot].push(b);
            }
        }

        // obstacles within reach
        // (as far as the MIQP's position bounds let the object get, start speed included)
        let v0 = s0[3].hypot(s0[4]);
        let reach = std::f64::consts::SQRT_2 * (1..=h).map(|t| step_limit(vmax, v0, t, h) * dt).sum::<f64>() + 1e-6;
        let obstacles = self
            .object_space()
            .parts
            .iter()
            .enumerate()
            .filter(|(_, (poly, _, _))| distance_to_polygon(p0, poly) <= reach)
            .map(|(id, (_, hp, _))| ObstaclePart { id, hp: hp.clone() })
            .collect();

        let mut dmin = f64::INFINITY;
        for (i, a) in approaches.iter().enumerate() {
            for b in &approaches[i + 1..] {
                dmin = dmin.min((a.pose[0] - b.pose[0]).hypot(a.pose[1] - b.pose[1]));
            }
        }
        let planning = &self.robot.file.planning;
        let switch_cost = planning.regrasp_cost + planning.travel_weight * if dmin.is_finite() { dmin } else { 0.0 };
        let legs = approaches
            .iter()
            .zip(b_t)
            .map(|(ap, b)| LegTerm {
                leg: ap.leg,
                b,
                action_cost: ap.cost,
            })
            .collect();
        let room = self.object_space();
        let cones = self
            .force_cone(&s0, robot_state, grasped_leg, &nominal)
            .into_iter()
            .collect();
        Ok(StepProblem {
            spec: OptTrajSpec {
                dt,
                start: s0,
                target,
                a: a_t,
                d: d_t,
                legs,
                one_hot: true,
                switch_cost,
                obstacles,
                room_min: room.min,
                room_max: room.max,
                v_max: vmax,
                omega_max: st.omega_max,
                u_max: self.robot.file.limits.max_force,
                force_limit: st.force_limit,
                weights: st.weights,
                cones,
            },
            approaches,
            nominal,
        })
    }
}

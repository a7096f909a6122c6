//! One fine step of the closed loop ([`Loop::fine`]): the true object moves by the compiled model's
//! rigid-body `step` (or static friction holds it at rest) while the robot does what [`Grip`] says with
//! a leg: nothing, reaching for it within its wheels' limits and the clearance guard, or holding it
//! under the executor's force control through the gripper's spring ([`Loop::held_step`]); then the
//! process noise, the collision checks in the [`World`](crate::sim::World) and the step's trace point.

use rand_distr::Distribution;

use super::Loop;
use crate::model::grasp_world;
use crate::plan::legs::grasp_pose;
use crate::robot::force_law::{at_rest, ForceLaw};
use crate::robot::run::{predicted_leg, CLEARANCE_GUARD};
use crate::sim::base::{track, HeldBase, Hold};
use crate::sim::records::TracePoint;
use crate::sim::SimError;

/// What the robot does with a leg during a fine step.
#[derive(Debug, Clone, Copy)]
pub(super) enum Grip {
    /// Nothing (coasting, or driving between grasps: the caller moves the base).
    Free,
    /// Reaching the leg and closing the gripper on it: no force yet, the base moves toward the grasp pose
    /// of the force.
    Approach(usize, [f64; 2]),
    /// Holding the leg and applying the force by the executor's force tracking (`Pam::force_track`).
    Hold(usize, [f64; 2]),
    /// Holding the leg and braking it with the force along the heading, facing it (`Pam::force_step`).
    Brake(usize, [f64; 2]),
    /// Holding the leg without force (staying put): the wheels stopped, the gripper closed.
    Idle(usize),
}

impl Loop<'_> {
    /// One fine step of the object with the robot doing `grip`; returns the robot disc's clearance to
    /// the scene after it (m).
    pub(super) fn fine(&mut self, grip: Grip, h: f64, clear: &mut (f64, f64)) -> Result<f64, SimError> {
        let sim = self.sim;
        let before = self.s;
        // static friction holds an untouched object at rest (`SimSettings::hold_at_rest`)
        let mut resting = false;
        let f = match grip {
            Grip::Hold(l, _) | Grip::Brake(l, _) | Grip::Idle(l) => self.held_step(grip, l, h)?,
            Grip::Free | Grip::Approach(..) => {
                resting = sim.settings.hold_at_rest && at_rest(&self.s);
                if resting {
                    self.s[3..].fill(0.0);
                } else {
                    self.s = sim
                        .model
                        .step(&sim.theta, &self.s, [0.0; 2], [self.s[0], self.s[1]], h)?;
                }
                if let Grip::Approach(l, u) = grip {
                    let leg = &sim.object.legs[l];
                    let target = grasp_pose(&self.s, leg, sim.robot.file.gripper.offset, u);
                    let moved = track(&self.wheels, self.robot, target, grasp_world(&self.s, leg.at), h);
                    // the executor's clearance guard: the base stops rather than drive its disc
                    // closer than CLEARANCE_GUARD to the scene (it may still move away from it)
                    let next = sim.world.robot([moved.pose[0], moved.pose[1]]).distance;
                    let now = sim.world.robot([self.robot[0], self.robot[1]]).distance;
                    if next < CLEARANCE_GUARD && next < now {
                        self.blocked = true;
                    } else {
                        self.robot = moved.pose;
                        self.arrived = !moved.limited;
                    }
                }
                [0.0; 2]
            }
        };
        // the sds are per 1 / noise_hz seconds: a random walk's spread grows with sqrt(time)
        if !resting {
            let k = (h * sim.settings.noise_hz).sqrt();
            self.s[3] += k * self.noise.0.sample(&mut self.rng);
            self.s[4] += k * self.noise.0.sample(&mut self.rng);
            self.s[5] += k * self.noise.1.sample(&mut self.rng);
        }
        if self.s.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Diverged { t: self.t });
        }
        self.run.path_length += (self.s[0] - before[0]).hypot(self.s[1] - before[1]);
        self.t += h;
        let oc = sim.world.object(&self.s);
        let rc = sim.world.robot([self.robot[0], self.robot[1]]);
        if oc.collides || rc.collides {
            self.run.collision_steps += 1;
        }
        if oc.collides && !self.in_collision.0 {
            self.run.object_collisions += 1;
        }
        if rc.collides && !self.in_collision.1 {
            self.run.robot_collisions += 1;
        }
        self.in_collision = (oc.collides, rc.collides);
        clear.0 = clear.0.min(oc.distance);
        clear.1 = clear.1.min(rc.distance);
        self.run.trace.push(TracePoint {
            t: self.t,
            state: self.s,
            robot: self.robot,
            force: f,
        });
        Ok(rc.distance)
    }

    /// One fine step of `h` of the base holding leg `l` under the executor's force control for `grip`
    /// (the gripper closes at the first); returns the force on the object at the end of the step.
    fn held_step(&mut self, grip: Grip, l: usize, h: f64) -> Result<[f64; 2], SimError> {
        let sim = self.sim;
        let leg = &sim.object.legs[l];
        let file = &sim.robot.file;
        let mut base = match self.held.take() {
            Some(b) => b,
            None => {
                let law = ForceLaw::of(file);
                let g = grasp_world(&self.s, leg.at);
                let cap = file.force_sensor.capacity;
                HeldBase::grasp(law, self.wheels, file.limits.max_speed, cap, self.robot, g)
            }
        };
        let hold = match grip {
            Grip::Hold(_, u) => {
                let (t0, traj) = &self.predicted;
                let tau = ((self.t - t0) / sim.settings.dt).clamp(0.0, 1.0);
                Hold::Track(u, predicted_leg(traj, leg, tau))
            }
            Grip::Brake(_, u) => Hold::Face(u),
            _ => Hold::Still,
        };
        let (model, theta) = (&sim.model, &sim.theta);
        let r = base.fine(hold, &mut self.robot, &mut self.s, leg.at, h, |s, f, g, dt| {
            model.step(theta, s, f, g, dt)
        });
        self.held = Some(base);
        let r = r?;
        // holding the leg asked for more than the wheels give: the base lags behind the leg
        self.run.robot_speed_violations += usize::from(r.limited);
        self.step_lag = self.step_lag.max(r.stretch);
        self.run.robot_max_lag = self.run.robot_max_lag.max(r.stretch);
        Ok(r.force)
    }
}

//! The closed loop: a [`Controller`] (the planner, or a scripted one in tests) decides every MPC step;
//! the true object moves by the compiled model's rigid-body `step` at a fine time step with process
//! noise; the robot drives to a new grasp at its speed limit when the leg changes (for one MPC step at
//! a time with [`SimSettings::replan_travel`], the next step planning the way again) and, while it holds
//! a leg, runs the executor's force control within its wheels' limits, the leg held through the
//! gripper's spring ([`super::base`]); every fine step is checked for collisions in the [`World`].
//! [`Observer`]s see each step before and after it runs.
//!
//! The robot keeps `pamkit run`'s clearance guard ([`CLEARANCE_GUARD`]): an approach to a grasp pose
//! that moved with the object stops short of bringing the robot's disc that close to the scene and
//! does not grasp; a push or pull that brings it that close ends the MPC step, and the robot brakes
//! the object with the leg (as before a leg change, [`SimSettings::brake_time`]), lets go and backs
//! off. Either way the next MPC step plans from there, holding nothing, so the way to the
//! next grasp is planned around the scene (`SimRun::blocked_approaches`, `SimRun::crowded_stops`).
//!
//! This file holds the [`Simulator`] and its per-seed run loop, which decides each MPC step's moves;
//! one fine step (the object's integration, the robot's grip, the noise and the collision checks) is
//! in the child module `fine`, the robot's moves made of fine steps (travel, grasp, push, brake, back
//! off, hold) in `moves`.
//!
//! [`CLEARANCE_GUARD`]: crate::robot::run::CLEARANCE_GUARD

mod fine;
mod moves;

use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

use super::base::{HeldBase, WheelLimits};
use super::control::{Controller, Observer};
use super::records::{SimRun, SimSettings, StepRecord, StopReason, TracePoint};
use super::world::World;
use super::SimError;
use crate::describe::{ObjectDesc, RobotDesc, SceneDesc};
use crate::model::CompiledModel;
use fine::Grip;

/// The simulated world: scene, object, robot and the object's true dynamics.
#[derive(Debug)]
pub struct Simulator {
    scene: SceneDesc,
    object: ObjectDesc,
    robot: RobotDesc,
    model: CompiledModel,
    theta: Vec<f64>,
    world: World,
    settings: SimSettings,
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

struct Loop<'a> {
    sim: &'a Simulator,
    rng: StdRng,
    s: [f64; 6],
    robot: [f64; 3],
    t: f64,
    run: SimRun,
    in_collision: (bool, bool),
    /// The base holding a leg (from the end of its grasp until it lets go).
    held: Option<HeldBase>,
    /// When the current step's force phase began and the plan's predicted object states.
    predicted: (f64, Vec<[f64; 6]>),
    noise: (Normal<f64>, Normal<f64>),
    wheels: WheelLimits,
    /// The largest lag of the base behind its commanded pose in the current MPC step (m).
    step_lag: f64,
    /// Whether the last fine step that moved the base toward a leg reached its commanded pose.
    arrived: bool,
    /// Whether the approach to a leg stopped because its next pose would have brought the robot's disc
    /// closer than [`CLEARANCE_GUARD`](crate::robot::run::CLEARANCE_GUARD) to the scene.
    blocked: bool,
}

impl Simulator {
    /// A simulator of `object` in `scene` moved by `robot`, whose true dynamics are `model` with
    /// parameters `theta` (all of the model's parameters, physical units).
    pub fn new(
        scene: &SceneDesc,
        object: &ObjectDesc,
        robot: &RobotDesc,
        model: CompiledModel,
        theta: Vec<f64>,
        settings: SimSettings,
    ) -> Result<Self, SimError> {
        settings.validate()?;
        if theta.len() != model.layout().len() {
            return Err(SimError::Settings(format!(
                "the true parameter vector has {} entries, the model {}",
                theta.len(),
                model.layout().len()
            )));
        }
        let world = World::new(scene, &object.footprint, robot.file.base.radius)?;
        super::world::check_starts(scene, &object.file.name, &world)?;
        Ok(Self {
            scene: scene.clone(),
            object: object.clone(),
            robot: robot.clone(),
            model,
            theta,
            world,
            settings,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &SimSettings {
        &self.settings
    }

    /// The collision world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Whether state `s` is inside the scene's goal region (position and heading tolerance).
    pub fn in_goal(&self, s: &[f64; 6]) -> bool {
        let g = &self.scene.file.goal;
        (s[0] - g.pose[0]).hypot(s[1] - g.pose[1]) <= g.tolerance.position
            && wrap(s[2] - g.pose[2]).abs() <= g.tolerance.heading
    }

    /// Runs the closed loop from the scene's start poses with noise seeded by `seed`.
    pub fn run(&self, ctrl: &mut dyn Controller, obs: &mut dyn Observer, seed: u64) -> Result<SimRun, SimError> {
        let st = &self.settings;
        let mut rng = StdRng::seed_from_u64(seed);
        let normal = |sd: f64| Normal::new(0.0, sd).map_err(|e| SimError::Settings(format!("noise sd {sd}: {e}")));
        let (jp, jh) = (normal(st.start_jitter.0)?, normal(st.start_jitter.1)?);
        let s0 = self.scene.file.object.start;
        let s = [
            s0[0] + jp.sample(&mut rng),
            s0[1] + jp.sample(&mut rng),
            s0[2] + jh.sample(&mut rng),
            0.0,
            0.0,
            0.0,
        ];
        let mut lp = Loop {
            sim: self,
            noise: (normal(st.noise_v)?, normal(st.noise_w)?),
            rng,
            s,
            robot: self.scene.file.robot.start,
            t: 0.0,
            in_collision: (false, false),
            held: None,
            predicted: (0.0, Vec::new()),
            wheels: WheelLimits {
                max_wheel_speed: self.robot.file.base.max_wheel_speed,
                wheel_base: self.robot.file.base.wheel_base,
            },
            step_lag: 0.0,
            arrived: false,
            blocked: false,
            run: SimRun {
                seed,
                stop: StopReason::TimeLimit,
                steps: Vec::new(),
                trace: Vec::new(),
                object_collisions: 0,
                robot_collisions: 0,
                collision_steps: 0,
                min_clearance: f64::INFINITY,
                robot_min_clearance: f64::INFINITY,
                time: 0.0,
                path_length: 0.0,
                leg_changes: 0,
                stay_puts: 0,
                robot_speed_violations: 0,
                robot_max_lag: 0.0,
                blocked_approaches: 0,
                replanned_travels: 0,
                crowded_stops: 0,
            },
        };
        lp.run.trace.push(TracePoint {
            t: 0.0,
            state: s,
            robot: lp.robot,
            force: [0.0; 2],
        });
        let (op, oh) = (normal(st.obs_pose)?, normal(st.obs_heading)?);
        let mut grasped: Option<usize> = None;
        let mut stay_run = 0;
        let mut k = 0;
        let stop = loop {
            if self.in_goal(&lp.s) {
                break StopReason::Reached;
            }
            if lp.t >= st.max_time - 1e-9 {
                break StopReason::TimeLimit;
            }
            let mut seen = lp.s;
            seen[0] += op.sample(&mut lp.rng);
            seen[1] += op.sample(&mut lp.rng);
            seen[2] += oh.sample(&mut lp.rng);
            if obs.before_step(k, &seen, &lp.robot, grasped).is_break() {
                break StopReason::Observer;
            }
            let act = ctrl.act(&seen, &lp.robot, grasped);
            let (t0, state0) = (lp.t, lp.s);
            let mut clear = (f64::INFINITY, f64::INFINITY);
            let mut travel = 0.0;
            let mut brake = 0.0;
            lp.step_lag = 0.0;
            // the leg held during the step's push or pull (a crowded stop lets go at its end)
            let mut step_leg = grasped;
            match act.leg {
                Some(l) if act.stay_put.is_none() && l < self.object.legs.len() => {
                    stay_run = 0;
                    // a grasp made this step: the plan's predicted leg motion is as old as the travel
                    let regrasp = grasped != Some(l);
                    if regrasp {
                        if let Some(old) = grasped {
                            lp.run.leg_changes += 1;
                            if st.brake_time > 0.0 {
                                let t = lp.t;
                                lp.brake(old, &mut clear)?;
                                brake = lp.t - t;
                            }
                        }
                        // the gripper lets go
                        lp.held = None;
                        // with `replan_travel`, the robot drives until the MPC step's end and the
                        // next step plans the way again from there
                        let until = if st.replan_travel { t0 + st.dt } else { f64::INFINITY };
                        let (d, done) = lp.travel(&act.robot_path, &mut clear, until)?;
                        travel = d;
                        grasped = None;
                        if !done {
                            lp.run.replanned_travels += 1;
                        } else if lp.grasp(l, act.force, &mut clear)? {
                            grasped = Some(l);
                        } else {
                            // the base waits out the rest of the MPC step where it stopped
                            lp.run.blocked_approaches += 1;
                            let rest = t0 + st.dt - lp.t;
                            if rest > 1e-9 {
                                lp.hold(Grip::Free, rest, &mut clear)?;
                            }
                        }
                    }
                    step_leg = grasped;
                    if grasped == Some(l) {
                        // after a grasp the object has moved on from the state the plan predicted
                        // from, so the push tracks no prediction (as `pamkit run`)
                        let traj = if regrasp { Vec::new() } else { act.trajectory.clone() };
                        lp.predicted = (lp.t, traj);
                        if lp.push(l, act.force, st.dt, &mut clear)? {
                            // damp the object with the leg first, as before a leg change (a walker let
                            // go while it turns keeps turning: nothing damps its turn), then as
                            // `pamkit run`: let go, back off, and plan the next step holding nothing
                            lp.run.crowded_stops += 1;
                            if st.brake_time > 0.0 {
                                let t = lp.t;
                                lp.brake(l, &mut clear)?;
                                brake += lp.t - t;
                            }
                            lp.held = None;
                            grasped = None;
                            lp.back_off(&mut clear)?;
                        }
                    }
                }
                _ => {
                    stay_run += 1;
                    lp.run.stay_puts += 1;
                    // a held leg stays held: the base is carried along with it
                    let grip = grasped.map_or(Grip::Free, Grip::Idle);
                    lp.hold(grip, st.dt, &mut clear)?;
                }
            }
            lp.run.min_clearance = lp.run.min_clearance.min(clear.0);
            lp.run.robot_min_clearance = lp.run.robot_min_clearance.min(clear.1);
            let rec = StepRecord {
                k,
                t: t0,
                state: state0,
                leg: step_leg,
                force: if act.stay_put.is_none() { act.force } else { [0.0; 2] },
                stay_put: act.stay_put.clone(),
                // a fold from +0: an empty f64 sum is -0, which the steps CSV would show as "-0.0000"
                solve_ms: act.solves.iter().fold(0.0, |a, s| a + s.ms),
                nodes: act.solves.iter().map(|s| s.nodes).sum(),
                solves: act.solves,
                travel,
                brake,
                duration: lp.t - t0,
                clearance: clear.0,
                robot_clearance: clear.1,
                robot_lag: lp.step_lag,
            };
            obs.after_step(&rec);
            lp.run.steps.push(rec);
            k += 1;
            if stay_run >= st.max_stay_put {
                break StopReason::Stuck;
            }
        };
        lp.run.stop = stop;
        lp.run.time = lp.t;
        Ok(lp.run)
    }
}

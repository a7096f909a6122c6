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

use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

use super::base::{track, HeldBase, Hold, WheelLimits};
use super::control::{Controller, Observer};
use super::records::{SimRun, SimSettings, StepRecord, StopReason, TracePoint};
use super::world::World;
use super::SimError;
use crate::describe::{ObjectDesc, RobotDesc, SceneDesc};
use crate::geometry::Point;
use crate::model::{grasp_world, CompiledModel};
use crate::plan::legs::grasp_pose;
use crate::robot::force_law::{at_rest, ForceLaw};
use crate::robot::run::{back_off_distance, predicted_leg, BRAKE_RELEASE_CLEARANCE, CLEARANCE_GUARD};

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

/// The longest the base drives on from the end of its travel to a leg's grasp pose (s).
const APPROACH_LIMIT: f64 = 30.0;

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
    /// closer than [`CLEARANCE_GUARD`] to the scene.
    blocked: bool,
}

/// What the robot does with a leg during a fine step.
#[derive(Debug, Clone, Copy)]
enum Grip {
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
    fn fine(&mut self, grip: Grip, h: f64, clear: &mut (f64, f64)) -> Result<f64, SimError> {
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

    /// From the end of its travel the base drives on to the grasp pose of `force` at `leg` (the object
    /// may have drifted during the travel), then closes the gripper for `grasp_time`; returns whether
    /// it grasped. The approach ends early at the run's time limit (the run ends after this step) or
    /// after [`APPROACH_LIMIT`] (a leg that outruns the wheels is grasped where the base got to). When
    /// the way to a grasp pose that moved with the object would bring the robot's disc closer than
    /// [`CLEARANCE_GUARD`] to the scene, the base stops there and does not grasp: the next MPC step
    /// plans again from where the robot is, holding nothing, so its way is planned around the scene.
    fn grasp(&mut self, leg: usize, force: [f64; 2], clear: &mut (f64, f64)) -> Result<bool, SimError> {
        let st = &self.sim.settings;
        self.arrived = false;
        self.blocked = false;
        let until = (self.t + APPROACH_LIMIT).min(st.max_time);
        while !self.arrived && !self.blocked && self.t < until - 1e-9 {
            self.fine(Grip::Approach(leg, force), st.fine_dt, clear)?;
        }
        if self.blocked {
            return Ok(false);
        }
        let closing = st.grasp_time.max(st.fine_dt);
        Ok(!self.hold_until(Grip::Approach(leg, force), closing, clear, |lp, _| lp.blocked)?)
    }

    /// Pushes or pulls `leg` with `force` for `duration` in fine steps under the executor's force
    /// tracking; returns whether it ended early, crowded: the robot's disc closer than
    /// [`CLEARANCE_GUARD`] to the scene (`pamkit run` then holds still and re-grasps).
    fn push(&mut self, leg: usize, force: [f64; 2], duration: f64, clear: &mut (f64, f64)) -> Result<bool, SimError> {
        self.hold_until(Grip::Hold(leg, force), duration, clear, |_, robot_clearance| {
            robot_clearance < CLEARANCE_GUARD
        })
    }

    /// Having let go of a leg, the base backs straight off along its heading by
    /// [`back_off_distance`] ([`STANDOFF`](crate::robot::collect::STANDOFF), less where that would bring it near the scene) at its speed,
    /// as `pamkit run` does, while the object coasts.
    fn back_off(&mut self, clear: &mut (f64, f64)) -> Result<(), SimError> {
        let sim = self.sim;
        let d = back_off_distance(&sim.scene, sim.robot.file.base.radius, self.robot);
        if d <= 0.0 {
            return Ok(());
        }
        let [x, y, heading] = self.robot;
        let to = [x - d * heading.cos(), y - d * heading.sin()];
        self.drive_line([x, y], to, heading, clear)
    }

    /// Drives the base in a straight line from `a` to `b` with its heading at `heading`, at its speed,
    /// while the object coasts.
    fn drive_line(&mut self, a: Point, b: Point, heading: f64, clear: &mut (f64, f64)) -> Result<(), SimError> {
        self.drive_line_until(a, b, heading, clear, f64::INFINITY).map(|_| ())
    }

    /// [`Self::drive_line`] that stops where it is once the clock reaches `until`; returns whether it
    /// reached `b`.
    fn drive_line_until(
        &mut self,
        a: Point,
        b: Point,
        heading: f64,
        clear: &mut (f64, f64),
        until: f64,
    ) -> Result<bool, SimError> {
        let sim = self.sim;
        let speed = sim.robot.file.limits.max_speed.min(sim.robot.file.base.max_wheel_speed);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        if len < 1e-9 || speed <= 0.0 {
            return Ok(true);
        }
        let n = (len / (speed * sim.settings.fine_dt)).ceil().max(1.0) as usize;
        for i in 1..=n {
            if self.t >= until - 1e-9 {
                return Ok(false);
            }
            let f = i as f64 / n as f64;
            self.robot = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), heading];
            self.fine(Grip::Free, len / n as f64 / speed, clear)?;
        }
        Ok(true)
    }

    /// Does `grip` for `duration` in fine steps.
    fn hold(&mut self, grip: Grip, duration: f64, clear: &mut (f64, f64)) -> Result<(), SimError> {
        self.hold_until(grip, duration, clear, |_, _| false).map(|_| ())
    }

    /// Does `grip` for `duration` in fine steps, or until `stop(self, robot clearance)` holds after
    /// one; returns whether it stopped early.
    fn hold_until(
        &mut self,
        grip: Grip,
        duration: f64,
        clear: &mut (f64, f64),
        stop: impl Fn(&Self, f64) -> bool,
    ) -> Result<bool, SimError> {
        let n = (duration / self.sim.settings.fine_dt).round().max(1.0) as usize;
        for _ in 0..n {
            let c = self.fine(grip, duration / n as f64, clear)?;
            if stop(self, c) {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Still holding `leg`, damps the leg's velocity with up to the robot's force limit (its component
    /// along the heading, by `Pam::force_step`'s law, the base facing the leg) until the object is nearly
    /// at rest (or `brake_time` has passed, or the base, which follows the leg as far as its wheels allow,
    /// comes within
    /// [`BRAKE_RELEASE_CLEARANCE`] of an obstacle or a wall).
    fn brake(&mut self, leg: usize, clear: &mut (f64, f64)) -> Result<(), SimError> {
        let sim = self.sim;
        let st = &sim.settings;
        let law = ForceLaw::of(&sim.robot.file);
        let mut t = 0.0;
        while t < st.brake_time - 1e-12 {
            if at_rest(&self.s) {
                break;
            }
            // the base moves with the leg while braking: release early rather than drive it into an
            // obstacle or a wall (it moves at most max_wheel_speed / 120 Hz ~ 4 mm per fine step)
            if sim.world.robot([self.robot[0], self.robot[1]]).distance < BRAKE_RELEASE_CLEARANCE {
                break;
            }
            let f = law.brake_force(&self.s, sim.object.legs[leg].at);
            self.fine(Grip::Brake(leg, f), st.fine_dt, clear)?;
            t += st.fine_dt;
        }
        Ok(())
    }

    /// Drives the robot along `path` at its speed while the object coasts, turning in place toward each
    /// segment first, until the clock reaches `until`; returns the distance driven and whether the
    /// robot reached the path's end.
    fn travel(&mut self, path: &[Point], clear: &mut (f64, f64), until: f64) -> Result<(f64, bool), SimError> {
        let h = self.sim.settings.fine_dt;
        let mut dist = 0.0;
        let start = [self.robot[0], self.robot[1]];
        let pts: Vec<Point> = std::iter::once(start).chain(path.iter().copied()).collect();
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            if len < 1e-9 {
                continue;
            }
            let heading = (b[1] - a[1]).atan2(b[0] - a[0]);
            // the base turns in place toward the segment at its wheels' limit, then drives it
            let (h0, turn) = (self.robot[2], wrap(heading - self.robot[2]));
            let tt = self.wheels.swing_time(0.0, turn);
            if tt > 0.0 {
                let n = (tt / h).ceil().max(1.0) as usize;
                for i in 1..=n {
                    if self.t >= until - 1e-9 {
                        return Ok((dist, false));
                    }
                    self.robot[2] = wrap(h0 + turn * i as f64 / n as f64);
                    self.fine(Grip::Free, tt / n as f64, clear)?;
                }
            }
            let at = [self.robot[0], self.robot[1]];
            let done = self.drive_line_until(a, b, heading, clear, until)?;
            if !done {
                return Ok((dist + (self.robot[0] - at[0]).hypot(self.robot[1] - at[1]), false));
            }
            dist += len;
        }
        Ok((dist, true))
    }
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

//! The emulated world of `--emulate`: the true object advances by the compiled model's
//! [`CompiledModel::step`] at a fine time step under the force the robot applies at the grasped leg;
//! the emulated load cell reports that force and the emulated tracker (the synthetic NatNet server)
//! reports the robot's and the object's poses. Each fine step checks the object's footprint and the
//! robot's disc against the scene's obstacles and walls.
//!
//! The gripper holds the leg through a stiff spring-damper (`stiffness`, `damping`): when the board
//! closes with a graspable leg within `grasp_tolerance` of the gripper point (`gripper.offset` ahead of
//! the base) the leg is held at the point of the gripper it was grasped at; the spring's force acts on
//! the object at the leg, and the load cell reads its component along the robot's heading
//! (positive pulls, in sensor units: newtons / `force_sensor.scale`). The base itself is kinematic
//! (the Create 2 emulator executes its wheel speeds).
//!
//! An object no one holds stays where it is, at rest: the model's viscous friction does not stop a
//! free spin (its angular velocity has no damping of its own), where a real object's static friction
//! does, so the model moves the object only while a leg is held.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use super::clock::{rank, SimClock};
use super::create2::emulator::EmulatorState;
use super::create2::odometry::wrap_angle;
use super::emulator_handle::EmulatorHandle;
use super::error::Result;
use super::gripper::GraspState;
use super::gripper_emulator::GripperEmulatorState;
use super::natnet_server::NatNetServerState;
use crate::describe::{ObjectDesc, RobotDesc, SceneDesc};
use crate::geometry::{segment_distance, Point, Polygon};
use crate::model::{grasp_world, CompiledModel};
use crate::plan::geometry::distance_to_polygon;
use crate::plan::legs::footprint_world;

/// The emulated gripper's spring stiffness (N/m), [`WorldConfig::new`]'s default and the closed-loop
/// simulator's gripper ([`crate::sim::base`]).
pub const GRIPPER_STIFFNESS: f64 = 3000.0;

/// The emulated gripper's damping (N s/m), as [`GRIPPER_STIFFNESS`].
pub const GRIPPER_DAMPING: f64 = 150.0;

/// The world's settings.
#[derive(Debug, Clone)]
pub struct WorldConfig {
    /// The object's model.
    pub model: CompiledModel,
    /// Its true parameters.
    pub theta: Vec<f64>,
    /// The object (legs, footprint).
    pub object: ObjectDesc,
    /// The robot (gripper offset, radius, load-cell scale, which legs it can hold).
    pub robot: RobotDesc,
    /// Obstacles and walls to check against.
    pub scene: Option<SceneDesc>,
    /// The object's start `(x, y, heading)`.
    pub object_start: [f64; 3],
    /// Fine time step (s).
    pub dt: f64,
    /// Gripper spring stiffness (N/m).
    pub stiffness: f64,
    /// Gripper damping (N s/m).
    pub damping: f64,
    /// How near the gripper point a leg must be to be grasped (m).
    pub grasp_tolerance: f64,
    /// Rigid-body ids the tracker reports `(robot, object)`.
    pub bodies: (i32, i32),
    /// Run on this simulated clock instead of the wall clock (see [`crate::robot::clock`]).
    pub sim_clock: Option<Arc<SimClock>>,
}

impl WorldConfig {
    /// Defaults: 1 ms steps, a 3000 N/m, 150 N s/m gripper, 4 cm grasp tolerance.
    pub fn new(
        model: CompiledModel,
        theta: Vec<f64>,
        object: ObjectDesc,
        robot: RobotDesc,
        object_start: [f64; 3],
        bodies: (i32, i32),
    ) -> Self {
        Self {
            model,
            theta,
            object,
            robot,
            scene: None,
            object_start,
            dt: 1e-3,
            stiffness: GRIPPER_STIFFNESS,
            damping: GRIPPER_DAMPING,
            grasp_tolerance: 0.04,
            bodies,
            sim_clock: None,
        }
    }
}

/// What the world is doing.
#[derive(Debug, Clone, Default)]
pub struct WorldState {
    /// The true object state `(x, y, heading, xdot, ydot, headingdot)`.
    pub object: [f64; 6],
    /// The true robot pose.
    pub robot: [f64; 3],
    /// The leg held (index into the object's legs).
    pub grasped: Option<usize>,
    /// The force on the object (N, world frame).
    pub force: [f64; 2],
    /// Simulated time (s).
    pub time: f64,
    /// Fine steps taken.
    pub steps: u64,
    /// The smallest clearance seen so far: object footprint and robot disc to obstacles and walls (m).
    pub min_clearance: f64,
    /// The first collision, if any.
    pub collision: Option<String>,
    /// A model step that failed.
    pub error: Option<String>,
    /// The largest load-cell reading so far, in magnitude (N along the robot's heading).
    pub peak_load: f64,
}

/// A running emulated world.
pub type World = EmulatorHandle<WorldState>;

impl EmulatorHandle<WorldState> {
    /// Start the world on the emulators' shared states: the Create 2 (the robot's pose and wheels), the
    /// gripper board (grasp and load) and the NatNet server (poses out).
    pub fn spawn(
        cfg: WorldConfig,
        base: Arc<Mutex<EmulatorState>>,
        gripper: Arc<Mutex<GripperEmulatorState>>,
        tracker: Arc<Mutex<NatNetServerState>>,
    ) -> Result<Self> {
        let s0 = cfg.object_start;
        let state = WorldState {
            object: [s0[0], s0[1], s0[2], 0.0, 0.0, 0.0],
            min_clearance: f64::INFINITY,
            ..Default::default()
        };
        let part = cfg.sim_clock.as_ref().map(|c| c.participant(rank::WORLD));
        EmulatorHandle::start("world", "world".into(), state, move |shared, stop| {
            let mut w = Sim::new(cfg);
            let mut last = part.as_ref().map(|p| p.clock()).unwrap_or_default().now();
            while !stop.load(std::sync::atomic::Ordering::SeqCst) {
                let now = match &part {
                    Some(p) => match p.next(&stop) {
                        Some(t) => t,
                        None => break,
                    },
                    None => {
                        std::thread::sleep(Duration::from_millis(1));
                        Instant::now()
                    }
                };
                let elapsed = now.duration_since(last).as_secs_f64().min(0.05);
                last = now;
                let (pose, wheels) = {
                    let b = base.lock().unwrap_or_else(|p| p.into_inner());
                    (b.pose, b.wheels)
                };
                let grasp = gripper.lock().unwrap_or_else(|p| p.into_inner()).state;
                let mut ws = shared.lock().unwrap_or_else(|p| p.into_inner()).clone();
                let (leg_near, reading) = w.advance(&mut ws, pose, wheels, grasp, elapsed);
                {
                    let mut g = gripper.lock().unwrap_or_else(|p| p.into_inner());
                    g.leg_present = leg_near;
                    g.load = reading;
                }
                {
                    let mut t = tracker.lock().unwrap_or_else(|p| p.into_inner());
                    t.bodies.insert(w.cfg.bodies.0, Some(pose));
                    t.bodies
                        .insert(w.cfg.bodies.1, Some([ws.object[0], ws.object[1], ws.object[2]]));
                }
                *shared.lock().unwrap_or_else(|p| p.into_inner()) = ws;
                if let Some(p) = &part {
                    p.done();
                }
            }
        })
    }
}

struct Sim {
    cfg: WorldConfig,
    /// graspable legs: index and object-frame point
    legs: Vec<(usize, Point)>,
    /// where on the gripper (robot frame) the held leg sits
    held_at: Option<Point>,
    carry: f64,
    /// the base's pose at the end of the last advance (the fine steps move it on from there)
    last_pose: Option<[f64; 3]>,
}

impl Sim {
    fn new(cfg: WorldConfig) -> Self {
        let legs = cfg
            .object
            .legs
            .iter()
            .enumerate()
            .filter(|(_, l)| cfg.robot.can_grasp(l))
            .map(|(i, l)| (i, l.at))
            .collect();
        Self {
            cfg,
            legs,
            held_at: None,
            carry: 0.0,
            last_pose: None,
        }
    }

    fn gripper_point(&self, pose: [f64; 3]) -> Point {
        let o = self.cfg.robot.file.gripper.offset;
        [pose[0] + o * pose[2].cos(), pose[1] + o * pose[2].sin()]
    }

    fn nearest_leg(&self, s: &[f64; 6], p: Point) -> Option<(usize, f64)> {
        self.legs
            .iter()
            .map(|&(i, at)| {
                let g = grasp_world(s, at);
                (i, (g[0] - p[0]).hypot(g[1] - p[1]))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// Advance by `elapsed` seconds of fine steps; returns whether a leg is between the fingers and the
    /// load-cell reading (sensor units).
    fn advance(
        &mut self,
        ws: &mut WorldState,
        pose: [f64; 3],
        wheels: [f64; 2],
        grasp: GraspState,
        elapsed: f64,
    ) -> (bool, f64) {
        ws.robot = pose;
        let gp = self.gripper_point(pose);
        let near = self
            .nearest_leg(&ws.object, gp)
            .filter(|(_, d)| *d <= self.cfg.grasp_tolerance);
        match (grasp, ws.grasped, near) {
            (GraspState::Holding, None, Some((i, _))) => {
                let g = grasp_world(&ws.object, self.legs.iter().find(|l| l.0 == i).expect("leg").1);
                let (c, s) = (pose[2].cos(), pose[2].sin());
                let d = [g[0] - pose[0], g[1] - pose[1]];
                self.held_at = Some([c * d[0] + s * d[1], -s * d[0] + c * d[1]]);
                ws.grasped = Some(i);
            }
            (GraspState::Holding, Some(_), _) => {}
            _ => {
                ws.grasped = None;
                self.held_at = None;
            }
        }
        let v = 0.5 * (wheels[0] + wheels[1]);
        let w = (wheels[1] - wheels[0]) / self.cfg.robot.file.base.wheel_base;
        let dt = self.cfg.dt;
        self.carry += elapsed;
        let n = (self.carry / dt).floor() as usize;
        self.carry -= n as f64 * dt;
        let leg_at = ws
            .grasped
            .and_then(|i| self.legs.iter().find(|l| l.0 == i).map(|l| l.1));
        let capacity = self.cfg.robot.file.force_sensor.capacity;
        let mut force = [0.0; 2];
        // the base moved from where it was to `pose` over these steps: each step sees it part-way
        let from = self.last_pose.unwrap_or(pose);
        self.last_pose = Some(pose);
        let turn = wrap_angle(pose[2] - from[2]);
        for j in 0..n {
            let f = (j + 1) as f64 / n as f64;
            let p = [
                from[0] + f * (pose[0] - from[0]),
                from[1] + f * (pose[1] - from[1]),
                from[2] + f * turn,
            ];
            let (c, s) = (p[2].cos(), p[2].sin());
            force = [0.0; 2];
            let mut g = [0.0; 2];
            if let (Some(at), Some(h)) = (leg_at, self.held_at) {
                g = grasp_world(&ws.object, at);
                let held = [p[0] + c * h[0] - s * h[1], p[1] + s * h[0] + c * h[1]];
                // velocities of the held point (kinematic base) and of the leg (rigid object)
                let vh = [v * c - w * (s * h[0] + c * h[1]), v * s + w * (c * h[0] - s * h[1])];
                let o = &ws.object;
                let vg = [o[3] - o[5] * (g[1] - o[1]), o[4] + o[5] * (g[0] - o[0])];
                for k in 0..2 {
                    force[k] = self.cfg.stiffness * (held[k] - g[k]) + self.cfg.damping * (vh[k] - vg[k]);
                }
                let m = force[0].hypot(force[1]);
                if m > capacity {
                    force = [force[0] * capacity / m, force[1] * capacity / m];
                }
            }
            if leg_at.is_none() {
                // nobody holds it: it stays put (see the module docs)
                ws.object[3..].fill(0.0);
            } else {
                match self.cfg.model.step(&self.cfg.theta, &ws.object, force, g, dt) {
                    Ok(next) => ws.object = next,
                    Err(e) => {
                        ws.error.get_or_insert(e.to_string());
                    }
                }
            }
            ws.time += dt;
            ws.steps += 1;
            ws.robot = p;
            self.check(ws);
        }
        if n == 0 {
            force = ws.force;
        }
        ws.force = force;
        let (c, s) = (pose[2].cos(), pose[2].sin());
        // the cell measures the force on the robot along its heading: minus the force on the object
        let along = -(force[0] * c + force[1] * s);
        ws.peak_load = ws.peak_load.max(along.abs());
        let reading = along / self.cfg.robot.file.force_sensor.scale;
        (near.is_some() || ws.grasped.is_some(), reading)
    }

    fn check(&self, ws: &mut WorldState) {
        let Some(sc) = &self.cfg.scene else { return };
        let fp = footprint_world(&self.cfg.object.footprint, &ws.object);
        let r = self.cfg.robot.file.base.radius;
        let room = sc.room_polygon();
        let mut clear = f64::INFINITY;
        let mut what = None;
        for (i, ob) in sc.obstacles.iter().enumerate() {
            let d_obj = polygon_clearance(&fp, ob);
            let d_rob = distance_to_polygon([ws.robot[0], ws.robot[1]], ob) - r;
            if d_obj < clear {
                clear = d_obj;
                what = Some(format!("the object's footprint touches obstacle {i}"));
            }
            if d_rob < clear {
                clear = d_rob;
                what = Some(format!("the robot touches obstacle {i}"));
            }
        }
        // walls: every footprint corner and the robot's disc inside the room
        for v in &fp.vertices {
            let d = if room.contains(*v, 0.0) {
                room.distance_to_boundary(*v)
            } else {
                -1.0
            };
            if d < clear {
                clear = d;
                what = Some(format!("the object's footprint corner {v:?} reaches a wall"));
            }
        }
        let p = [ws.robot[0], ws.robot[1]];
        let d = if room.contains(p, 0.0) {
            room.distance_to_boundary(p) - r
        } else {
            -1.0
        };
        if d < clear {
            clear = d;
            what = Some("the robot reaches a wall".to_string());
        }
        ws.min_clearance = ws.min_clearance.min(clear);
        if clear <= 0.0 && ws.collision.is_none() {
            ws.collision = Some(format!(
                "{} at t = {:.3} s (object {:?}, robot {:?})",
                what.unwrap_or_default(),
                ws.time,
                &ws.object[..3],
                ws.robot
            ));
        }
    }
}

/// The clearance between two polygons: their distance apart, 0 when they touch or overlap.
pub fn polygon_clearance(a: &Polygon, b: &Polygon) -> f64 {
    let edges = |p: &Polygon| -> Vec<(Point, Point)> {
        let v = &p.vertices;
        (0..v.len()).map(|i| (v[i], v[(i + 1) % v.len()])).collect()
    };
    let (ea, eb) = (edges(a), edges(b));
    if a.vertices.iter().any(|v| b.contains(*v, 0.0)) || b.vertices.iter().any(|v| a.contains(*v, 0.0)) {
        return 0.0;
    }
    let mut d = f64::INFINITY;
    for &(p, q) in &ea {
        for &(r, s) in &eb {
            if segments_cross(p, q, r, s) {
                return 0.0;
            }
            d = d
                .min(segment_distance(p, r, s))
                .min(segment_distance(q, r, s))
                .min(segment_distance(r, p, q))
                .min(segment_distance(s, p, q));
        }
    }
    d
}

fn segments_cross(p: Point, q: Point, r: Point, s: Point) -> bool {
    let o = |a: Point, b: Point, c: Point| (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    let (d1, d2, d3, d4) = (o(r, s, p), o(r, s, q), o(p, q, r), o(p, q, s));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clearance_of_polygons() {
        let a = Polygon::centered_box([1.0, 1.0]);
        let far = Polygon::oriented_box([3.0, 0.0], [1.0, 1.0], 0.0);
        assert!((polygon_clearance(&a, &far) - 2.0).abs() < 1e-12);
        let over = Polygon::oriented_box([0.8, 0.0], [1.0, 1.0], 0.0);
        assert_eq!(polygon_clearance(&a, &over), 0.0);
        // a plus: thin boxes crossing with no vertex inside the other
        let h = Polygon::centered_box([3.0, 0.1]);
        let v = Polygon::centered_box([0.1, 3.0]);
        assert_eq!(polygon_clearance(&h, &v), 0.0);
    }
}

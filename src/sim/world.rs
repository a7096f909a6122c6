//! The simulator's collision world: the scene's obstacles (split into convex parts) and the room's four
//! walls as parry2d shapes, queried with the object's exact footprint polygon and the robot's disc.

use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::{Ball, ConvexPolygon, Cuboid, Shape};

use super::SimError;
use crate::describe::SceneDesc;
use crate::geometry::Polygon;
use crate::plan::geometry::convex_parts;
use crate::plan::legs::footprint_world;

/// How far a shape is from the nearest obstacle or wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearance {
    /// The distance (m) to the nearest obstacle or wall; 0 when touching or overlapping.
    pub distance: f64,
    /// Whether the shape overlaps an obstacle or a wall.
    pub collides: bool,
}

/// Obstacles and walls of a scene for exact collision checks.
pub struct World {
    shapes: Vec<(Pose, Box<dyn Shape>)>,
    footprint: Vec<Polygon>,
    robot: Ball,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("shapes", &self.shapes.len())
            .field("footprint_parts", &self.footprint.len())
            .finish()
    }
}

fn convex(poly: &Polygon, what: &str) -> Result<ConvexPolygon, SimError> {
    let pts: Vec<Vector> = poly.vertices.iter().map(|v| Vector::new(v[0], v[1])).collect();
    ConvexPolygon::from_convex_hull(&pts).ok_or_else(|| SimError::Geometry(format!("{what} is degenerate")))
}

impl World {
    /// The world of `scene` for an object with `footprint` (object frame) and a robot disc of `robot_radius`.
    pub fn new(scene: &SceneDesc, footprint: &Polygon, robot_radius: f64) -> Result<Self, SimError> {
        let mut shapes: Vec<(Pose, Box<dyn Shape>)> = Vec::new();
        for (i, o) in scene.obstacles.iter().enumerate() {
            for part in convex_parts(o) {
                let name = format!("obstacle `{}`", scene.file.obstacles[i].name);
                shapes.push((Pose::IDENTITY, Box::new(convex(&part, &name)?)));
            }
        }
        // the walls: 1 m thick slabs just outside the room, overlapping at the corners
        let (lo, hi) = (scene.file.room.min, scene.file.room.max);
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        let t = 1.0;
        let (cx, cy) = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]));
        for (x, y, hx, hy) in [
            (lo[0] - t / 2.0, cy, t / 2.0, h / 2.0 + t),
            (hi[0] + t / 2.0, cy, t / 2.0, h / 2.0 + t),
            (cx, lo[1] - t / 2.0, w / 2.0 + t, t / 2.0),
            (cx, hi[1] + t / 2.0, w / 2.0 + t, t / 2.0),
        ] {
            shapes.push((Pose::translation(x, y), Box::new(Cuboid::new(Vector::new(hx, hy)))));
        }
        if !(robot_radius.is_finite() && robot_radius > 0.0) {
            return Err(SimError::Geometry(format!("robot radius {robot_radius} must be > 0")));
        }
        Ok(Self {
            shapes,
            footprint: convex_parts(footprint),
            robot: Ball::new(robot_radius),
        })
    }

    fn query(&self, pose: &Pose, shape: &dyn Shape) -> Clearance {
        let mut c = Clearance {
            distance: f64::INFINITY,
            collides: false,
        };
        for (p, s) in &self.shapes {
            if query::intersection_test(pose, shape, p, s.as_ref()).is_ok_and(|i| i.intersecting) {
                c.collides = true;
                c.distance = 0.0;
            } else if let Ok(d) = query::distance(pose, shape, p, s.as_ref()) {
                c.distance = c.distance.min(d.distance);
            }
        }
        c
    }

    /// The clearance of the object's exact footprint at state `s` (position and heading).
    pub fn object(&self, s: &[f64; 6]) -> Clearance {
        let mut c = Clearance {
            distance: f64::INFINITY,
            collides: false,
        };
        for part in &self.footprint {
            let world = footprint_world(part, s);
            let Ok(shape) = convex(&world, "footprint") else {
                continue;
            };
            let q = self.query(&Pose::IDENTITY, &shape);
            c.distance = c.distance.min(q.distance);
            c.collides |= q.collides;
        }
        c
    }

    /// The clearance of the robot's disc centred at `(x, y)`.
    pub fn robot(&self, at: [f64; 2]) -> Clearance {
        self.query(&Pose::translation(at[0], at[1]), &self.robot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> SceneDesc {
        let y = "name: t\nroom: {min: [0.0, 0.0], max: [4.0, 4.0]}\nobstacles:\n  - {name: b, box: {center: [2.0, 2.0], size: [1.0, 1.0]}}\nobject: {start: [0.5, 0.5, 0.0]}\nrobot: {start: [0.3, 3.5, 0.0]}\ngoal: {pose: [3.5, 3.5, 0.0], tolerance: {position: 0.2, heading: 0.3}}\n";
        SceneDesc::from_yaml_str(y, "t.yaml").unwrap()
    }

    #[test]
    fn distances_to_box_and_walls_are_exact() {
        let fp = Polygon::centered_box([0.4, 0.6]);
        let w = World::new(&scene(), &fp, 0.17).unwrap();
        // centred at (0.8, 2.0): right edge at x = 1.0, the box starts at 1.5; the left wall is 0.6 away
        let c = w.object(&[0.8, 2.0, 0.0, 0.0, 0.0, 0.0]);
        assert!(!c.collides);
        assert!((c.distance - 0.5).abs() < 1e-9, "{c:?}");
        // overlapping the box
        assert!(w.object(&[1.4, 2.0, 0.0, 0.0, 0.0, 0.0]).collides);
        // through the wall at x = 0: the half-width 0.2 crosses it
        let c = w.object(&[0.1, 1.0, 0.0, 0.0, 0.0, 0.0]);
        assert!(c.collides && c.distance == 0.0);
        // rotated by 90 degrees the half-width along x is 0.3
        let c = w.object(&[0.8, 2.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0]);
        assert!((c.distance - 0.4).abs() < 1e-9, "{c:?}");
        let r = w.robot([3.5, 2.0]);
        assert!((r.distance - (0.5 - 0.17)).abs() < 1e-9, "{r:?}");
        assert!(w.robot([3.9, 2.0]).collides);
    }
}

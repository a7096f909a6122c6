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
    /// What each shape is, for messages: obstacle `bed`, the room's left wall.
    names: Vec<String>,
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
        let mut names = Vec::new();
        for (i, o) in scene.obstacles.iter().enumerate() {
            for part in convex_parts(o) {
                let name = format!("obstacle `{}`", scene.file.obstacles[i].name);
                shapes.push((Pose::IDENTITY, Box::new(convex(&part, &name)?)));
                names.push(name);
            }
        }
        // the walls: 1 m thick slabs just outside the room, overlapping at the corners
        let (lo, hi) = (scene.file.room.min, scene.file.room.max);
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        let t = 1.0;
        let (cx, cy) = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]));
        for (x, y, hx, hy, wall) in [
            (lo[0] - t / 2.0, cy, t / 2.0, h / 2.0 + t, "left"),
            (hi[0] + t / 2.0, cy, t / 2.0, h / 2.0 + t, "right"),
            (cx, lo[1] - t / 2.0, w / 2.0 + t, t / 2.0, "bottom"),
            (cx, hi[1] + t / 2.0, w / 2.0 + t, t / 2.0, "top"),
        ] {
            shapes.push((Pose::translation(x, y), Box::new(Cuboid::new(Vector::new(hx, hy)))));
            names.push(format!(
                "the room's {wall} wall (x = {}..{}, y = {}..{})",
                lo[0], hi[0], lo[1], hi[1]
            ));
        }
        if !(robot_radius.is_finite() && robot_radius > 0.0) {
            return Err(SimError::Geometry(format!("robot radius {robot_radius} must be > 0")));
        }
        Ok(Self {
            shapes,
            names,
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

    /// The convex parts of the object's footprint at state `s`, in the world frame.
    fn footprint_at<'a>(&'a self, s: &'a [f64; 6]) -> impl Iterator<Item = ConvexPolygon> + 'a {
        self.footprint
            .iter()
            .filter_map(|part| convex(&footprint_world(part, s), "footprint").ok())
    }

    /// The clearance of the object's exact footprint at state `s` (position and heading).
    pub fn object(&self, s: &[f64; 6]) -> Clearance {
        let mut c = Clearance {
            distance: f64::INFINITY,
            collides: false,
        };
        for shape in self.footprint_at(s) {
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

    /// The first obstacle or wall `shape` at `pose` overlaps, by name.
    fn hit(&self, pose: &Pose, shape: &dyn Shape) -> Option<&str> {
        self.shapes
            .iter()
            .zip(&self.names)
            .find(|((p, s), _)| query::intersection_test(pose, shape, p, s.as_ref()).is_ok_and(|i| i.intersecting))
            .map(|(_, n)| n.as_str())
    }

    /// What the object's footprint at state `s` overlaps first (an obstacle or a wall, by name), if
    /// anything.
    pub fn object_hit(&self, s: &[f64; 6]) -> Option<&str> {
        self.footprint_at(s).find_map(|shape| self.hit(&Pose::IDENTITY, &shape))
    }

    /// What the robot's disc centred at `(x, y)` overlaps first, if anything.
    pub fn robot_hit(&self, at: [f64; 2]) -> Option<&str> {
        self.hit(&Pose::translation(at[0], at[1]), &self.robot)
    }
}

/// Checks the scene's start poses for the object named `object` and the robot of `world` (the world
/// built from this scene): the object's footprint at `object.start` and the robot's disc at
/// `robot.start` must overlap no obstacle and no wall (the scene's own checks see only the poses'
/// points). The error names the file, line and key. [`super::Simulator::new`] runs it, and
/// `pamkit run --emulate` before it places the emulated object and robot there.
pub fn check_starts(scene: &SceneDesc, object: &str, world: &World) -> Result<(), SimError> {
    let robot_radius = world.robot.radius;
    let o = scene.file.object.start;
    if let Some(hit) = world.object_hit(&[o[0], o[1], o[2], 0.0, 0.0, 0.0]) {
        return Err(SimError::StartInCollision {
            location: scene.location("object.start"),
            message: format!(
                "the {object}'s footprint at [{}, {}, {}] overlaps {hit}: move the start until the whole \
                 footprint is inside the room and clear of the obstacles",
                o[0], o[1], o[2]
            ),
        });
    }
    let r = scene.file.robot.start;
    if let Some(hit) = world.robot_hit([r[0], r[1]]) {
        return Err(SimError::StartInCollision {
            location: scene.location("robot.start"),
            message: format!(
                "the robot's disc (radius {robot_radius} m) at [{}, {}] overlaps {hit}: move the start at least \
                 {robot_radius} m from every obstacle and wall",
                r[0], r[1]
            ),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> SceneDesc {
        let y = "name: t\nroom: {min: [0.0, 0.0], max: [4.0, 4.0]}\nobstacles:\n  - {name: b, box: {center: [2.0, 2.0], size: [1.0, 1.0]}}\nobject: {start: [0.5, 0.5, 0.0]}\nrobot: {start: [0.3, 3.5, 0.0]}\ngoal: {pose: [3.5, 3.5, 0.0], tolerance: {position: 0.2, heading: 0.3}}\n";
        SceneDesc::from_yaml_str(y, "t.yaml").unwrap()
    }

    #[test]
    fn overlaps_are_named_by_what_is_hit() {
        let fp = Polygon::centered_box([0.4, 0.6]);
        let w = World::new(&scene(), &fp, 0.17).unwrap();
        assert_eq!(w.object_hit(&[0.8, 2.0, 0.0, 0.0, 0.0, 0.0]), None);
        assert_eq!(w.object_hit(&[1.4, 2.0, 0.0, 0.0, 0.0, 0.0]), Some("obstacle `b`"));
        let right = w.object_hit(&[3.9, 0.5, 0.0, 0.0, 0.0, 0.0]).unwrap();
        assert!(right.starts_with("the room's right wall"), "{right}");
        assert_eq!(w.robot_hit([0.5, 0.5]), None);
        let bottom = w.robot_hit([0.5, 0.1]).unwrap();
        assert!(bottom.starts_with("the room's bottom wall"), "{bottom}");
        // the scene's start poses are clear of everything
        assert!(check_starts(&scene(), "walker", &w).is_ok());
    }

    #[test]
    fn a_start_in_collision_is_an_error_naming_the_key_and_line() {
        let fp = Polygon::centered_box([0.4, 0.6]);
        // the object's start point is inside the room, its footprint crosses the left wall
        let y = "name: t\nroom: {min: [0.0, 0.0], max: [4.0, 4.0]}\nobstacles: []\nobject: {start: [0.1, 2.0, 0.0]}\nrobot: {start: [2.0, 2.0, 0.0]}\ngoal: {pose: [3.5, 3.5, 0.0], tolerance: {position: 0.2, heading: 0.3}}\n";
        let sc = SceneDesc::from_yaml_str(y, "t.yaml").unwrap();
        let w = World::new(&sc, &fp, 0.17).unwrap();
        let e = check_starts(&sc, "walker", &w).unwrap_err().to_string();
        assert!(
            e.starts_with("t.yaml: line 4, key `object.start`: the walker's footprint"),
            "{e}"
        );
        assert!(e.contains("the room's left wall"), "{e}");
        // the robot's disc over the box
        let sc = SceneDesc::from_yaml_str(&y.replace("[0.1, 2.0, 0.0]", "[3.0, 1.0, 0.0]"), "t.yaml").unwrap();
        let w = World::new(&sc, &fp, 0.17).unwrap();
        assert!(check_starts(&sc, "walker", &w).is_ok());
        let sc = SceneDesc::from_yaml_str(
            &y.replace("[0.1, 2.0, 0.0]", "[3.0, 1.0, 0.0]")
                .replace("[2.0, 2.0, 0.0]", "[3.9, 1.0, 0.0]"),
            "t.yaml",
        )
        .unwrap();
        let w = World::new(&sc, &fp, 0.17).unwrap();
        let e = check_starts(&sc, "walker", &w).unwrap_err().to_string();
        assert!(
            e.starts_with("t.yaml: line 5, key `robot.start`: the robot's disc (radius 0.17 m)"),
            "{e}"
        );
        assert!(e.contains("the room's right wall"), "{e}");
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

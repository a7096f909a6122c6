//! Scene descriptions (`scenes/<name>.yaml`): the room's walls, obstacles, start poses and the goal.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::error::Result;
use super::yaml::{self, Checker};
use crate::geometry::Polygon;

/// The room: an axis-aligned box of walls.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Room {
    /// Lower-left corner `[x, y]`.
    pub min: [f64; 2],
    /// Upper-right corner `[x, y]`.
    pub max: [f64; 2],
}

/// A rotated box obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxShape {
    /// Centre `[x, y]`.
    pub center: [f64; 2],
    /// Extent `[x, y]` before rotation.
    pub size: [f64; 2],
    /// Rotation (rad).
    #[serde(default)]
    pub yaw: f64,
}

/// An obstacle: exactly one of `box` or `polygon`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Name.
    pub name: String,
    /// A rotated box.
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    pub box_: Option<BoxShape>,
    /// A simple polygon (convex or not) in world coordinates.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Vec<[f64; 2]>>,
}

/// A start pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Start {
    /// `[x, y, heading]`.
    pub start: [f64; 3],
}

/// Goal tolerance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    /// Position tolerance (m).
    pub position: f64,
    /// Heading tolerance (rad).
    pub heading: f64,
}

/// The goal region.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Goal {
    /// `[x, y, heading]`.
    pub pose: [f64; 3],
    /// Tolerance.
    pub tolerance: Tolerance,
}

/// A scene file exactly as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Name.
    pub name: String,
    /// Walls.
    pub room: Room,
    /// Obstacles.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// The object's start.
    pub object: Start,
    /// The robot's start.
    pub robot: Start,
    /// The goal.
    pub goal: Goal,
}

/// A validated scene with obstacles as counter-clockwise polygons.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneDesc {
    /// The file as written.
    pub file: SceneFile,
    /// Where it was read from.
    pub source: Option<PathBuf>,
    /// Each obstacle's outline (same order as `file.obstacles`).
    pub obstacles: Vec<Polygon>,
    /// The lines of `object.start` and `robot.start` in the text, when found ([`SceneDesc::location`]).
    start_lines: [Option<usize>; 2],
}

impl SceneDesc {
    /// Read and validate a scene file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = yaml::read_text(path)?;
        Self::from_yaml_str(&text, path)
    }

    /// Validate a scene file's text; `path` names it in errors.
    pub fn from_yaml_str(text: &str, path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let file: SceneFile = yaml::parse(path, text)?;
        let mut ck = Checker::new(text);
        let obstacles = check(&file, &mut ck);
        ck.finish(path)?;
        let start_lines = [yaml::locate(text, "object.start"), yaml::locate(text, "robot.start")];
        Ok(Self {
            file,
            source: Some(path.to_path_buf()),
            obstacles,
            start_lines,
        })
    }

    /// Where `key` is written, for messages about the scene's start poses that need more than the
    /// scene to check (the object's footprint, the robot's disc): `FILE: line N, key `KEY``, the line
    /// only for `object.start` and `robot.start`.
    ///
    /// ```
    /// let text = "name: t\nroom: {min: [0, 0], max: [4, 4]}\nobstacles: []\nobject: {start: [1, 1, 0]}\n\
    ///             robot: {start: [3, 3, 0]}\ngoal: {pose: [2, 2, 0], tolerance: {position: 0.2, heading: 0.3}}\n";
    /// let scene = pamkit::describe::SceneDesc::from_yaml_str(text, "room.yaml").unwrap();
    /// assert_eq!(scene.location("robot.start"), "room.yaml: line 5, key `robot.start`");
    /// ```
    pub fn location(&self, key: &str) -> String {
        let line = match key {
            "object.start" => self.start_lines[0],
            "robot.start" => self.start_lines[1],
            _ => None,
        };
        let at = super::Location {
            key: key.to_string(),
            line,
            column: None,
        };
        match &self.source {
            Some(p) => format!("{}: {at}", p.display()),
            None => at.to_string(),
        }
    }

    /// The room as a polygon.
    pub fn room_polygon(&self) -> Polygon {
        let Room { min, max } = self.file.room;
        Polygon::new(vec![min, [max[0], min[1]], max, [min[0], max[1]]])
    }

    /// Whether a point is inside the room and outside every obstacle.
    pub fn is_free(&self, p: [f64; 2]) -> bool {
        let Room { min, max } = self.file.room;
        p[0] >= min[0]
            && p[0] <= max[0]
            && p[1] >= min[1]
            && p[1] <= max[1]
            && !self.obstacles.iter().any(|o| o.contains(p, 0.0))
    }

    /// Fraction of the room's area not covered by obstacles (overlaps counted once), estimated on a
    /// 1 cm grid.
    pub fn free_fraction(&self) -> f64 {
        let Room { min, max } = self.file.room;
        let step = 0.01;
        let nx = (((max[0] - min[0]) / step).ceil() as usize).clamp(1, 4000);
        let ny = (((max[1] - min[1]) / step).ceil() as usize).clamp(1, 4000);
        let (dx, dy) = ((max[0] - min[0]) / nx as f64, (max[1] - min[1]) / ny as f64);
        let mut free = 0usize;
        for i in 0..nx {
            for j in 0..ny {
                let p = [min[0] + (i as f64 + 0.5) * dx, min[1] + (j as f64 + 0.5) * dy];
                if !self.obstacles.iter().any(|o| o.contains(p, 0.0)) {
                    free += 1;
                }
            }
        }
        free as f64 / (nx * ny) as f64
    }
}

fn check(f: &SceneFile, ck: &mut Checker<'_>) -> Vec<Polygon> {
    ck.require(!f.name.trim().is_empty(), "name", "must not be empty");
    let Room { min, max } = f.room;
    let room_ok = ck.all_finite("room.min", &min) & ck.all_finite("room.max", &max);
    let room_ok = room_ok && {
        let ok = min[0] < max[0] && min[1] < max[1];
        ck.require(ok, "room", format!("min {min:?} must be below and left of max {max:?}"));
        ok
    };
    let inside = |p: [f64; 2]| p[0] >= min[0] && p[0] <= max[0] && p[1] >= min[1] && p[1] <= max[1];
    let mut polys = Vec::new();
    for (i, o) in f.obstacles.iter().enumerate() {
        let k = format!("obstacles[{i}]");
        ck.require(!o.name.trim().is_empty(), format!("{k}.name"), "must not be empty");
        if f.obstacles[..i].iter().any(|p| p.name == o.name) {
            ck.fail(format!("{k}.name"), format!("obstacle name `{}` is used twice", o.name));
        }
        let poly = match (&o.box_, &o.polygon) {
            (Some(b), None) => {
                let kb = format!("{k}.box");
                let ok = ck.all_finite(&format!("{kb}.center"), &b.center)
                    & ck.positive(&format!("{kb}.size"), b.size[0])
                    & ck.positive(&format!("{kb}.size"), b.size[1])
                    & ck.finite(&format!("{kb}.yaw"), b.yaw);
                ok.then(|| Polygon::oriented_box(b.center, b.size, b.yaw))
            }
            (None, Some(v)) => {
                let kp = format!("{k}.polygon");
                if !v.iter().all(|p| ck.all_finite(&kp, p)) {
                    None
                } else if v.len() < 3 {
                    ck.fail(kp, format!("needs at least 3 vertices, got {}", v.len()));
                    None
                } else {
                    let poly = Polygon::new(v.clone());
                    if poly.self_intersects() {
                        ck.fail(kp, "edges cross: list the vertices in order around the outline");
                        None
                    } else if poly.area() <= 1e-9 {
                        ck.fail(kp, "has zero area");
                        None
                    } else {
                        Some(poly.ccw())
                    }
                }
            }
            _ => {
                ck.fail(
                    k.clone(),
                    "give exactly one of `box: {center, size, yaw}` or `polygon: [[x, y], ...]`",
                );
                None
            }
        };
        if let Some(p) = poly {
            if room_ok && !p.vertices.iter().any(|&v| inside(v)) {
                ck.fail(
                    k.clone(),
                    format!("obstacle `{}` lies entirely outside the room", o.name),
                );
            }
            polys.push(p);
        }
    }
    let poses = [
        ("object.start", f.object.start),
        ("robot.start", f.robot.start),
        ("goal.pose", f.goal.pose),
    ];
    for (k, pose) in poses {
        if ck.all_finite(k, &pose) && room_ok {
            let p = [pose[0], pose[1]];
            if !inside(p) {
                ck.fail(k, format!("[{}, {}] is outside the room {min:?}..{max:?}", p[0], p[1]));
            } else if polys.len() == f.obstacles.len() {
                if let Some(j) = polys.iter().position(|o| o.contains(p, 0.0)) {
                    if k != "goal.pose" {
                        ck.fail(
                            k,
                            format!("[{}, {}] is inside obstacle `{}`", p[0], p[1], f.obstacles[j].name),
                        );
                    }
                }
            }
        }
    }
    ck.positive("goal.tolerance.position", f.goal.tolerance.position);
    ck.positive("goal.tolerance.heading", f.goal.tolerance.heading);
    polys
}

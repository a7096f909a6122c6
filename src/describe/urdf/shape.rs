//! Pose math and primitive shapes in the world frame: the URDF rpy rotation, each primitive's lowest
//! and highest point after its full 3-D rotation, and its planar slice just above its lowest point.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use crate::geometry::{convex_hull, Point};

/// The pose of a URDF `<origin xyz rpy>`: rotation `Rz(yaw) * Ry(pitch) * Rx(roll)`, then the translation.
pub(crate) fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// A primitive shape in its own frame (URDF conventions: cylinder and capsule along local z, the
/// capsule's length without its caps).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Shape {
    /// Full extents.
    Box([f64; 3]),
    /// Radius and length.
    Cylinder { radius: f64, length: f64 },
    /// Radius.
    Sphere { radius: f64 },
    /// Radius and length of the straight part.
    Capsule { radius: f64, length: f64 },
}

impl Shape {
    /// Whether every dimension is finite and positive.
    pub fn is_valid(&self) -> bool {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        match *self {
            Shape::Box(s) => s.iter().all(|&v| ok(v)),
            Shape::Cylinder { radius, length } => ok(radius) && ok(length),
            Shape::Sphere { radius } => ok(radius),
            Shape::Capsule { radius, length } => ok(radius) && length.is_finite() && length >= 0.0,
        }
    }
}

/// Segments per circle when a round shape is approximated by a polygon.
const ROUND: usize = 48;

/// A primitive placed in the world.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Placed {
    /// The shape.
    pub shape: Shape,
    /// Its pose in the world.
    pub pose: Isometry3<f64>,
}

impl Placed {
    /// The world z axis seen in the shape's frame.
    fn up_local(&self) -> Vector3<f64> {
        self.pose.rotation.inverse() * Vector3::z()
    }

    /// Half of the vertical extent, about the shape's centre.
    pub fn half_height(&self) -> f64 {
        let a = self.up_local();
        let radial = |az: f64| (1.0 - az * az).max(0.0).sqrt();
        match self.shape {
            Shape::Box(s) => 0.5 * (s[0] * a.x.abs() + s[1] * a.y.abs() + s[2] * a.z.abs()),
            Shape::Cylinder { radius, length } => 0.5 * length * a.z.abs() + radius * radial(a.z),
            Shape::Sphere { radius } => radius,
            Shape::Capsule { radius, length } => 0.5 * length * a.z.abs() + radius,
        }
    }

    /// Height of the lowest point.
    pub fn lowest(&self) -> f64 {
        self.pose.translation.z - self.half_height()
    }

    /// Height of the highest point.
    pub fn highest(&self) -> f64 {
        self.pose.translation.z + self.half_height()
    }

    /// The shape's local z axis (cylinder and capsule axis) in the world.
    pub fn axis(&self) -> Vector3<f64> {
        self.pose.rotation * Vector3::z()
    }

    /// The planar outline (convex, counter-clockwise) of the part of the shape within `band` above
    /// its lowest point, projected on the floor.
    pub fn slice(&self, band: f64) -> Vec<Point> {
        let zc = self.lowest() + band;
        let c = self.pose.translation.vector;
        let mut pts: Vec<Point> = Vec::new();
        match self.shape {
            Shape::Box(_) | Shape::Cylinder { .. } => {
                let (verts, edges) = self.polytope();
                for v in &verts {
                    if v.z <= zc {
                        pts.push([v.x, v.y]);
                    }
                }
                for &(i, j) in &edges {
                    let (a, b) = (verts[i], verts[j]);
                    if (a.z - zc) * (b.z - zc) < 0.0 {
                        let t = (zc - a.z) / (b.z - a.z);
                        let p = a + (b - a) * t;
                        pts.push([p.x, p.y]);
                    }
                }
            }
            Shape::Sphere { radius } => disc_slice(&mut pts, [c.x, c.y, c.z], radius, zc),
            Shape::Capsule { radius, length } => {
                let half = self.axis() * (0.5 * length);
                for k in 0..=16 {
                    let p = c - half + half * (2.0 * k as f64 / 16.0);
                    disc_slice(&mut pts, [p.x, p.y, p.z], radius, zc);
                }
            }
        }
        convex_hull(&pts).vertices
    }

    /// Vertices and edges of the shape (round shapes as prisms of `ROUND` sides), in the world.
    fn polytope(&self) -> (Vec<Point3<f64>>, Vec<(usize, usize)>) {
        let mut v = Vec::new();
        let mut e = Vec::new();
        match self.shape {
            Shape::Box(s) => {
                for k in 0..8usize {
                    let sign = |bit: usize| if k & bit != 0 { 0.5 } else { -0.5 };
                    v.push(Point3::new(sign(1) * s[0], sign(2) * s[1], sign(4) * s[2]));
                }
                for a in 0..8usize {
                    for bit in [1usize, 2, 4] {
                        if a & bit == 0 {
                            e.push((a, a | bit));
                        }
                    }
                }
            }
            Shape::Cylinder { radius, length } => {
                for end in [-0.5, 0.5] {
                    for k in 0..ROUND {
                        let t = std::f64::consts::TAU * k as f64 / ROUND as f64;
                        v.push(Point3::new(radius * t.cos(), radius * t.sin(), end * length));
                    }
                }
                for k in 0..ROUND {
                    let next = (k + 1) % ROUND;
                    e.push((k, next));
                    e.push((ROUND + k, ROUND + next));
                    e.push((k, ROUND + k));
                }
            }
            Shape::Sphere { .. } | Shape::Capsule { .. } => {}
        }
        (v.into_iter().map(|p| self.pose * p).collect(), e)
    }
}

/// Points on the outline of the floor projection of a ball's part below `zc`.
fn disc_slice(pts: &mut Vec<Point>, c: [f64; 3], r: f64, zc: f64) {
    let depth = zc - (c[2] - r);
    if depth < 0.0 {
        return;
    }
    let rho = if zc >= c[2] {
        r
    } else {
        (r * r - (c[2] - zc).powi(2)).max(0.0).sqrt()
    };
    for k in 0..ROUND {
        let t = std::f64::consts::TAU * k as f64 / ROUND as f64;
        pts.push([c[0] + rho * t.cos(), c[1] + rho * t.sin()]);
    }
}

/// Centre, smallest width and largest width of a convex planar outline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Outline {
    /// Area centroid (the mean of the points when the outline has no area).
    pub centre: Point,
    /// Smallest width (distance between two parallel supporting lines).
    pub min_width: f64,
    /// Largest distance between two points.
    pub max_width: f64,
}

/// Measure a convex outline given counter-clockwise.
pub(crate) fn measure(hull: &[Point]) -> Option<Outline> {
    if hull.is_empty() {
        return None;
    }
    let n = hull.len();
    let mean = [
        hull.iter().map(|p| p[0]).sum::<f64>() / n as f64,
        hull.iter().map(|p| p[1]).sum::<f64>() / n as f64,
    ];
    let mut max_width = 0.0f64;
    for a in hull {
        for b in hull {
            max_width = max_width.max((a[0] - b[0]).hypot(a[1] - b[1]));
        }
    }
    if n < 3 {
        return Some(Outline {
            centre: mean,
            min_width: 0.0,
            max_width,
        });
    }
    let (mut area2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    let mut min_width = f64::INFINITY;
    for i in 0..n {
        let (a, b) = (hull[i], hull[(i + 1) % n]);
        let cr = a[0] * b[1] - b[0] * a[1];
        area2 += cr;
        cx += (a[0] + b[0]) * cr;
        cy += (a[1] + b[1]) * cr;
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        if len > 1e-12 {
            let far = hull
                .iter()
                .map(|p| ((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])).abs() / len)
                .fold(0.0, f64::max);
            min_width = min_width.min(far);
        }
    }
    let centre = if area2.abs() > 1e-14 {
        [cx / (3.0 * area2), cy / (3.0 * area2)]
    } else {
        mean
    };
    Some(Outline {
        centre,
        min_width: if min_width.is_finite() { min_width } else { 0.0 },
        max_width,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn rpy_is_fixed_axis_roll_then_pitch_then_yaw() {
        let yaw = origin([0.0; 3], [0.0, 0.0, FRAC_PI_2]);
        let x = yaw * Vector3::x();
        assert!(close(x.y, 1.0) && close(x.x, 0.0));
        let roll = origin([0.0; 3], [FRAC_PI_2, 0.0, 0.0]);
        let y = roll * Vector3::y();
        assert!(close(y.z, 1.0));
        // roll then yaw about the fixed axes: x -> x -> y, y -> z -> z
        let both = origin([1.0, 2.0, 3.0], [FRAC_PI_2, 0.0, FRAC_PI_2]);
        let (x, y) = (both * Vector3::x(), both * Vector3::y());
        assert!(close(x.y, 1.0) && close(y.z, 1.0), "{x:?} {y:?}");
        let p = both * Point3::new(1.0, 0.0, 0.0);
        assert!(close(p.x, 1.0) && close(p.y, 3.0) && close(p.z, 3.0), "{p:?}");
        // pitch a half turn about y: z points down
        let pitch = origin([0.0; 3], [0.0, FRAC_PI_2, 0.0]);
        assert!(close((pitch * Vector3::z()).x, 1.0));
    }

    #[test]
    fn lowest_point_of_rotated_cylinder_and_box() {
        // a wheel: cylinder r = 0.05, length 0.02, axis turned horizontal by a roll of 90 degrees
        let wheel = Placed {
            shape: Shape::Cylinder {
                radius: 0.05,
                length: 0.02,
            },
            pose: origin([0.0, 0.0, 0.05], [FRAC_PI_2, 0.0, 0.0]),
        };
        assert!(close(wheel.lowest(), 0.0) && close(wheel.highest(), 0.1));
        assert!(close(wheel.axis().y.abs(), 1.0));
        // tilted 45 degrees about x: half height = 0.01 * cos45 + 0.05 * sin45
        let tilted = Placed {
            pose: origin([0.0, 0.0, 1.0], [FRAC_PI_2 / 2.0, 0.0, 0.0]),
            ..wheel.clone()
        };
        let h = (0.01 + 0.05) * std::f64::consts::FRAC_1_SQRT_2;
        assert!(close(tilted.lowest(), 1.0 - h), "{}", tilted.lowest());
        // a 0.1 x 0.2 x 0.4 box pitched 90 degrees: its x extent becomes vertical
        let b = Placed {
            shape: Shape::Box([0.1, 0.2, 0.4]),
            pose: origin([0.0, 0.0, 0.5], [0.0, FRAC_PI_2, 0.0]),
        };
        assert!(close(b.lowest(), 0.45) && close(b.highest(), 0.55));
        // the same box rolled 30 degrees: 0.5 * (0.2 sin30 + 0.4 cos30)
        let r = Placed {
            shape: Shape::Box([0.1, 0.2, 0.4]),
            pose: origin([0.0, 0.0, 0.5], [FRAC_PI_2 / 3.0, 0.0, 0.0]),
        };
        let h = 0.5 * (0.2 * 0.5 + 0.4 * 3f64.sqrt() / 2.0);
        assert!(close(r.lowest(), 0.5 - h));
    }

    #[test]
    fn slices_measure_the_bottom() {
        let leg = Placed {
            shape: Shape::Box([0.05, 0.08, 0.5]),
            pose: origin([0.3, -0.2, 0.25], [0.0, 0.0, 0.0]),
        };
        let o = measure(&leg.slice(0.02)).unwrap();
        assert!(close(o.centre[0], 0.3) && close(o.centre[1], -0.2));
        assert!(close(o.min_width, 0.05), "{o:?}");
        let ball = Placed {
            shape: Shape::Sphere { radius: 0.025 },
            pose: origin([1.0, 0.0, 0.025], [0.0; 3]),
        };
        let o = measure(&ball.slice(0.02)).unwrap();
        let rho = (0.025f64.powi(2) - 0.005f64.powi(2)).sqrt();
        assert!((o.max_width - 2.0 * rho).abs() < 1e-6, "{o:?}");
        assert!(close(o.centre[0], 1.0));
        let cap = Placed {
            shape: Shape::Capsule {
                radius: 0.02,
                length: 0.1,
            },
            pose: origin([0.0, 0.0, 0.02], [0.0, FRAC_PI_2, 0.0]),
        };
        assert!(close(cap.lowest(), 0.0));
        let o = measure(&cap.slice(0.02)).unwrap();
        assert!(
            (o.max_width - 0.14).abs() < 1e-6 && (o.min_width - 0.04).abs() < 1e-3,
            "{o:?}"
        );
        assert_eq!(measure(&[]), None);
    }
}

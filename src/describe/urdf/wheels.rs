//! Wheels and casters: which joints carry one, its diameter and rolling direction, and the width
//! of the leg tube above it.

use std::path::Path;

use nalgebra::Vector3;
use urdf_rs::{JointType, Robot};

use super::contacts::{Mesh, Prim, LEG_MAX_WIDTH, LEG_MIN_DIAMETER, SLICE_BAND};
use super::error::UrdfError;
use super::shape::{measure, Shape};
use super::tree::Tree;
use crate::geometry::Polygon;

/// Largest axle height (m) of a mesh wheel (a continuous joint higher up is not a wheel).
const MESH_WHEEL_MAX_AXLE: f64 = 0.25;

/// Largest gap (m) between a wheel's axle and the bottom of the leg tube above it.
const TUBE_MAX_GAP: f64 = 0.3;

/// cos(45 degrees): axes closer than this to vertical are swivels, the others roll.
pub(crate) const COS45: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// A wheel found on a joint.
pub(crate) struct WheelInfo {
    /// The wheel's own link.
    pub link: usize,
    /// Wheel diameter (m).
    pub diameter: f64,
    /// Leg diameter when no leg tube is found above the wheel (m).
    pub leg_diameter: f64,
    /// Rolling direction, degrees from +x.
    pub axis_deg: f64,
    /// A ball, or named a caster.
    pub caster: bool,
}

/// What the wheel rules look at.
pub(crate) struct Ctx<'a> {
    /// The parsed file.
    pub robot: &'a Robot,
    /// Its tree with world poses.
    pub tree: &'a Tree,
    /// Every primitive, placed.
    pub prims: &'a [Prim],
    /// Every mesh, placed.
    pub meshes: &'a [Mesh],
    /// Floor height (the lowest primitive, or 0 without primitives).
    pub floor_z: f64,
    /// Floor tolerance (m).
    pub tol: f64,
}

impl Ctx<'_> {
    /// The wheel a joint carries, if it is a wheel joint: continuous with a horizontal axis, or
    /// fixed with a round child at the floor.
    pub fn wheel_of(&self, j: usize, file: &Path) -> Result<Option<WheelInfo>, UrdfError> {
        let joint = &self.robot.joints[j];
        let child = self.tree.joint_child[j];
        let continuous = joint.joint_type == JointType::Continuous;
        if !continuous && joint.joint_type != JointType::Fixed {
            return Ok(None);
        }
        let axis = if continuous {
            let a = continuous_axis(self.robot, self.tree, j, file)?;
            if a.z.abs() >= COS45 {
                return Ok(None);
            }
            Some(a)
        } else {
            None
        };
        let named_caster = [joint.name.as_str(), self.robot.links[child].name.as_str()]
            .iter()
            .any(|n| n.to_lowercase().contains("caster") || n.to_lowercase().contains("castor"));
        let own: Vec<&Prim> = self.prims.iter().filter(|p| p.link == child).collect();
        let round = own
            .iter()
            .filter(|p| matches!(p.placed.shape, Shape::Cylinder { .. } | Shape::Sphere { .. }))
            .min_by(|a, b| a.low.total_cmp(&b.low));
        if let Some(p) = round {
            if p.low > self.floor_z + self.tol {
                return Ok(None);
            }
            let (diameter, roll_axis, ball) = match p.placed.shape {
                Shape::Cylinder { radius, .. } => {
                    let a = p.placed.axis();
                    if !continuous && a.z.abs() >= COS45 {
                        return Ok(None); // an upright puck: a glide, not a wheel
                    }
                    (2.0 * radius, axis.unwrap_or(a), false)
                }
                Shape::Sphere { radius } => (2.0 * radius, axis.unwrap_or_else(Vector3::y), !continuous),
                _ => return Ok(None),
            };
            let band = SLICE_BAND.min(p.high - p.low);
            let width = measure(&p.placed.slice(band)).map(|o| o.min_width).unwrap_or(0.0);
            return Ok(Some(WheelInfo {
                link: child,
                diameter,
                leg_diameter: width.max(LEG_MIN_DIAMETER),
                axis_deg: rolling_deg(roll_axis),
                caster: ball || named_caster,
            }));
        }
        let has_mesh = self.meshes.iter().any(|m| m.link == child);
        if let (Some(a), true, true) = (axis, own.is_empty(), has_mesh) {
            let axle = self.tree.joint_pose[j].translation.z - self.floor_z;
            if axle > 0.5 * LEG_MIN_DIAMETER && axle <= MESH_WHEEL_MAX_AXLE {
                return Ok(Some(WheelInfo {
                    link: child,
                    diameter: 2.0 * axle,
                    leg_diameter: 2.0 * axle,
                    axis_deg: rolling_deg(a),
                    caster: named_caster,
                }));
            }
        }
        Ok(None)
    }
}

impl Ctx<'_> {
    /// Width of the leg tube above a wheel: the lowest primitive (not of the wheel's own link, at
    /// most [`LEG_MAX_WIDTH`] across) whose bottom slice holds the origin of joint `j` (the wheel's,
    /// or a caster's swivel) in the plane, no lower than the axle and at most [`TUBE_MAX_GAP`] above it.
    pub fn tube_width(&self, j: usize, wheel_link: usize) -> Option<f64> {
        let t = self.tree.joint_pose[j].translation;
        let axle = self.tree.link_pose[wheel_link].translation.z;
        self.prims
            .iter()
            .filter(|p| p.link != wheel_link && p.low >= axle - 1e-9 && p.low <= axle + TUBE_MAX_GAP)
            .filter_map(|p| {
                let hull = p.placed.slice(SLICE_BAND.min(p.high - p.low));
                let o = measure(&hull)?;
                let holds = Polygon::new(hull).contains([t.x, t.y], 1e-6);
                (holds && o.max_width <= LEG_MAX_WIDTH).then_some((p.low, o.min_width))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, w)| w.max(LEG_MIN_DIAMETER))
    }
}

pub(crate) fn continuous_axis(robot: &Robot, tree: &Tree, j: usize, file: &Path) -> Result<Vector3<f64>, UrdfError> {
    tree.joint_axis(robot, j).ok_or_else(|| UrdfError::Invalid {
        file: file.to_path_buf(),
        element: format!("joint `{}` > <axis>", robot.joints[j].name),
        message: format!(
            "a continuous joint needs a nonzero, finite axis, got xyz=\"{} {} {}\"",
            robot.joints[j].axis.xyz[0], robot.joints[j].axis.xyz[1], robot.joints[j].axis.xyz[2]
        ),
    })
}

/// Rolling direction of a wheel with this axis, degrees from +x in (-90, 90].
pub(crate) fn rolling_deg(axis: Vector3<f64>) -> f64 {
    let (rx, ry) = (-axis.y, axis.x);
    if rx.hypot(ry) < 1e-9 {
        return 0.0;
    }
    let mut d = ry.atan2(rx).to_degrees();
    if d <= -90.0 {
        d += 180.0;
    } else if d > 90.0 {
        d -= 180.0;
    }
    if d.abs() < 1e-9 {
        0.0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rolling_direction_is_perpendicular_to_the_axis() {
        assert_eq!(rolling_deg(Vector3::y()), 0.0);
        assert_eq!(rolling_deg(-Vector3::y()), 0.0);
        assert!((rolling_deg(Vector3::x()) - 90.0).abs() < 1e-12);
        assert!((rolling_deg(Vector3::new(1.0, 1.0, 0.0)) + 45.0).abs() < 1e-12);
        assert_eq!(rolling_deg(Vector3::z()), 0.0);
    }
}

//! Mass and yaw inertia from the links' `<inertial>` elements.

use nalgebra::Matrix3;
use urdf_rs::Robot;

use super::shape::origin;
use super::tree::Tree;
use crate::geometry::Point;

/// Total positive mass and the yaw inertia about `reference` (planar, URDF root frame).
pub(crate) fn inertial(robot: &Robot, tree: &Tree, reference: Point) -> (Option<f64>, Option<f64>) {
    let (mut mass, mut yaw, mut tensors) = (0.0, 0.0, false);
    for (i, link) in robot.links.iter().enumerate() {
        let inl = &link.inertial;
        let m = inl.mass.value;
        if !(m.is_finite() && m > 0.0) {
            continue;
        }
        let pose = tree.link_pose[i] * origin(inl.origin.xyz.0, inl.origin.rpy.0);
        let c = pose.translation.vector;
        if !c.iter().all(|v| v.is_finite()) {
            continue;
        }
        mass += m;
        yaw += m * ((c.x - reference[0]).powi(2) + (c.y - reference[1]).powi(2));
        let t = &inl.inertia;
        let local = Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
        if local.iter().all(|v| v.is_finite()) && local.iter().any(|v| *v != 0.0) {
            let r = pose.rotation.to_rotation_matrix();
            let world = r.matrix() * local * r.matrix().transpose();
            let zz = world[(2, 2)];
            if zz > 0.0 {
                yaw += zz;
                tensors = true;
            }
        }
    }
    let mass = (mass > 0.0).then_some(mass);
    let inertia = (tensors && yaw > 0.0 && yaw.is_finite()).then_some(yaw);
    (mass, inertia)
}

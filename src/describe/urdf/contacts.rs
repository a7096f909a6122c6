//! From the placed geometry to an object: floor contacts, wheels and casters, the reference point,
//! the footprint, height, mass and yaw inertia.

use std::collections::BTreeSet;
use std::path::Path;

use urdf_rs::{Geometry, JointType, Robot};

use super::error::UrdfError;
use super::inertial::inertial;
use super::shape::{measure, origin, Placed, Shape};
use super::tree::Tree;
use super::wheels::{continuous_axis, Ctx, WheelInfo, COS45};
use super::{ImportOptions, UrdfObject};
use crate::describe::object::{Contact, Leg, Wheel};
use crate::geometry::{Point, Polygon};

/// A floor contact is measured on its slice this high above its lowest point (m), or on the whole
/// primitive when it is lower.
pub const SLICE_BAND: f64 = 0.02;

/// A floor contact whose slice is wider than this across (m) is a base or a mattress, not a leg.
pub const LEG_MAX_WIDTH: f64 = 0.25;

/// Legs are at least this wide (m): the slice of a thin shape may have almost no width.
pub const LEG_MIN_DIAMETER: f64 = 0.005;

/// Sides of the polygon standing for each contact disc in the footprint.
const DISC_SIDES: usize = 32;

/// A primitive `<visual>` or `<collision>`, placed in the world.
pub(crate) struct Prim {
    /// Its link.
    pub link: usize,
    /// The `name` of the `<visual>` or `<collision>`, if it has one.
    pub name: Option<String>,
    /// Shape and world pose.
    pub placed: Placed,
    /// Height of its lowest point.
    pub low: f64,
    /// Height of its highest point.
    pub high: f64,
}

/// A mesh `<visual>` or `<collision>` (its extent is unknown).
pub(crate) struct Mesh {
    /// Its link.
    pub link: usize,
    /// Height of its origin.
    pub z: f64,
}

/// A leg found so far, with the number of contacts merged into it.
struct Found {
    leg: Leg,
    count: usize,
}

/// Derive the object from a robot whose tree is built.
pub(crate) fn derive(robot: &Robot, tree: &Tree, file: &Path, opts: &ImportOptions) -> Result<UrdfObject, UrdfError> {
    let tol = if opts.floor_tolerance.is_finite() && opts.floor_tolerance >= 0.0 {
        opts.floor_tolerance
    } else {
        ImportOptions::default().floor_tolerance
    };
    let (prims, meshes) = collect(robot, tree, file)?;
    let floor = prims.iter().map(|p| p.low).fold(f64::INFINITY, f64::min);
    let floor = floor.is_finite().then_some(floor);
    let floor_z = floor.unwrap_or(0.0);
    let ctx = Ctx {
        robot,
        tree,
        prims: &prims,
        meshes: &meshes,
        floor_z,
        tol,
    };

    // wheels and casters
    let mut consumed: BTreeSet<usize> = BTreeSet::new();
    let mut legs: Vec<Found> = Vec::new();
    for (j, joint) in robot.joints.iter().enumerate() {
        if joint.joint_type != JointType::Continuous {
            continue;
        }
        let axis = continuous_axis(robot, tree, j, file)?;
        if axis.z.abs() < COS45 {
            continue;
        }
        let below = tree.subtree(tree.joint_child[j]);
        let wheel = robot
            .joints
            .iter()
            .enumerate()
            .filter(|(k, _)| below.contains(&tree.joint_parent[*k]))
            .find_map(|(k, _)| ctx.wheel_of(k, file).transpose());
        if let Some(w) = wheel {
            let w = w?;
            consumed.extend(below);
            let tube = ctx.tube_width(j, w.link);
            legs.push(wheel_leg(
                &robot.links[tree.joint_child[j]].name,
                tree,
                j,
                w,
                true,
                tube,
            ));
        }
    }
    for j in 0..robot.joints.len() {
        if consumed.contains(&tree.joint_child[j]) {
            continue;
        }
        if let Some(w) = ctx.wheel_of(j, file)? {
            consumed.extend(tree.subtree(tree.joint_child[j]));
            let (caster, tube) = (w.caster, ctx.tube_width(j, w.link));
            legs.push(wheel_leg(
                &robot.links[tree.joint_child[j]].name,
                tree,
                j,
                w,
                caster,
                tube,
            ));
        }
    }

    // primitive contacts
    let mut large = Vec::new();
    for p in prims
        .iter()
        .filter(|p| !consumed.contains(&p.link) && p.low <= floor_z + tol)
    {
        let band = SLICE_BAND.min(p.high - p.low);
        let Some(o) = measure(&p.placed.slice(band)) else {
            continue;
        };
        let name = p.name.as_ref().unwrap_or(&robot.links[p.link].name);
        if o.max_width > LEG_MAX_WIDTH {
            large.push(format!(
                "link `{}` ({:.2} m across)",
                robot.links[p.link].name, o.max_width
            ));
            continue;
        }
        let leg = Leg {
            name: name.clone(),
            at: o.centre,
            diameter: o.min_width.max(LEG_MIN_DIAMETER),
            contact: Contact::Foot,
            wheel: None,
        };
        merge(&mut legs, leg);
    }

    // meshes that may hold legs: all of them when fewer than three legs were found (nothing stands
    // on fewer), else those reaching below every primitive (the primitives then miss the floor)
    let mut mesh_links: Vec<String> = Vec::new();
    let mut floor_is_wrong = false;
    for m in meshes.iter().filter(|m| !consumed.contains(&m.link)) {
        let below = floor.is_some_and(|f| m.z < f - tol);
        floor_is_wrong |= below;
        let n = &robot.links[m.link].name;
        if (below || legs.len() < 3) && !mesh_links.contains(n) {
            mesh_links.push(n.clone());
        }
    }
    if floor_is_wrong {
        // the "floor" of the primitives is above the meshes: its large contacts mean nothing
        large.clear();
    }
    let name = if robot.name.trim().is_empty() {
        file.file_stem().and_then(|s| s.to_str()).unwrap_or("urdf").to_string()
    } else {
        robot.name.clone()
    };
    let height = floor.map(|f| prims.iter().map(|p| p.high).fold(f, f64::max) - f);
    if legs.is_empty() || !mesh_links.is_empty() {
        let (mass, inertia) = inertial(robot, tree, [0.0, 0.0]);
        let partial = UrdfObject {
            name: name.clone(),
            source: file.to_path_buf(),
            legs: Vec::new(),
            footprint: Polygon::new(Vec::new()),
            height,
            mass,
            inertia,
            reference: [0.0, 0.0],
        };
        return Err(UrdfError::NoContact {
            file: file.to_path_buf(),
            object: name,
            mesh_links,
            large,
            partial: Box::new(partial),
        });
    }

    let mut legs: Vec<Leg> = legs.into_iter().map(|f| f.leg).collect();
    unique_names(&mut legs);
    let n = legs.len() as f64;
    let reference = [
        legs.iter().map(|l| l.at[0]).sum::<f64>() / n,
        legs.iter().map(|l| l.at[1]).sum::<f64>() / n,
    ];
    for l in &mut legs {
        l.at = [l.at[0] - reference[0], l.at[1] - reference[1]];
    }
    let footprint = footprint(&legs);
    let (mass, inertia) = inertial(robot, tree, reference);
    Ok(UrdfObject {
        name,
        source: file.to_path_buf(),
        legs,
        footprint,
        height,
        mass,
        inertia,
        reference,
    })
}

fn wheel_leg(name: &str, tree: &Tree, j: usize, w: WheelInfo, caster: bool, tube: Option<f64>) -> Found {
    let t = tree.joint_pose[j].translation;
    Found {
        leg: Leg {
            name: name.to_string(),
            at: [t.x, t.y],
            diameter: tube.unwrap_or(w.leg_diameter),
            contact: if caster { Contact::Caster } else { Contact::Wheel },
            wheel: Some(Wheel {
                diameter: w.diameter,
                axis_deg: w.axis_deg,
            }),
        },
        count: 1,
    }
}

/// Add a primitive contact, merging it into a leg whose disc holds its centre (or whose centre its
/// disc holds); a wheel absorbs primitive contacts.
fn merge(legs: &mut Vec<Found>, leg: Leg) {
    let near = legs.iter_mut().find(|f| {
        let d = (f.leg.at[0] - leg.at[0]).hypot(f.leg.at[1] - leg.at[1]);
        d <= 0.5 * f.leg.diameter.max(leg.diameter)
    });
    match near {
        Some(f) if f.leg.wheel.is_some() => {}
        Some(f) => {
            let k = f.count as f64;
            f.leg.at = [
                (f.leg.at[0] * k + leg.at[0]) / (k + 1.0),
                (f.leg.at[1] * k + leg.at[1]) / (k + 1.0),
            ];
            f.leg.diameter = f.leg.diameter.max(leg.diameter);
            f.count += 1;
        }
        None => legs.push(Found { leg, count: 1 }),
    }
}

/// Legs sharing a name get `_1`, `_2`, ... in order.
fn unique_names(legs: &mut [Leg]) {
    let names: Vec<String> = legs.iter().map(|l| l.name.clone()).collect();
    let mut used: BTreeSet<String> = BTreeSet::new();
    for i in 0..legs.len() {
        if names.iter().filter(|n| **n == names[i]).count() > 1 {
            let mut k = names[..i].iter().filter(|n| **n == names[i]).count() + 1;
            while used.contains(&format!("{}_{k}", names[i])) || names.contains(&format!("{}_{k}", names[i])) {
                k += 1;
            }
            legs[i].name = format!("{}_{k}", names[i]);
        }
        used.insert(legs[i].name.clone());
    }
}

/// Convex hull (parry2d) of the legs' discs, each a circumscribed polygon, counter-clockwise.
fn footprint(legs: &[Leg]) -> Polygon {
    use parry2d_f64::math::Vector2;
    let grow = 1.0 / (std::f64::consts::PI / DISC_SIDES as f64).cos();
    let mut pts: Vec<Vector2> = Vec::new();
    for l in legs {
        let r = 0.5 * l.diameter * grow;
        for k in 0..DISC_SIDES {
            let t = std::f64::consts::TAU * (k as f64 + 0.5) / DISC_SIDES as f64;
            pts.push(Vector2::new(l.at[0] + r * t.cos(), l.at[1] + r * t.sin()));
        }
    }
    pts.retain(|p| p.x.is_finite() && p.y.is_finite());
    if pts.len() < 3 {
        return Polygon::new(pts.iter().map(|p| [p.x, p.y]).collect());
    }
    // parry asserts on degenerate clouds (all points equal in floating point, far from the origin):
    // fall back to the crate's own hull rather than panic
    let hull = std::panic::catch_unwind(|| parry2d_f64::transformation::convex_hull(&pts)).unwrap_or_else(|_| {
        let own = crate::geometry::convex_hull(&pts.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>());
        own.vertices.iter().map(|p| Vector2::new(p[0], p[1])).collect()
    });
    // snap to a nanometre so that symmetric objects give symmetric numbers
    let snap = |v: f64| (v * 1e9).round() / 1e9;
    Polygon::new(hull.iter().map(|p| [snap(p.x), snap(p.y)]).collect::<Vec<Point>>()).ccw()
}

/// Every primitive and mesh of the links, placed in the world; unusable values are errors.
fn collect(robot: &Robot, tree: &Tree, file: &Path) -> Result<(Vec<Prim>, Vec<Mesh>), UrdfError> {
    let mut prims = Vec::new();
    let mut meshes = Vec::new();
    for (i, link) in robot.links.iter().enumerate() {
        let elems = link
            .visual
            .iter()
            .map(|v| ("visual", &v.name, &v.origin, &v.geometry))
            .chain(
                link.collision
                    .iter()
                    .map(|c| ("collision", &c.name, &c.origin, &c.geometry)),
            );
        for (kind, name, o, g) in elems {
            let pose = tree.link_pose[i] * origin(o.xyz.0, o.rpy.0);
            let bad = |what: &str| UrdfError::Invalid {
                file: file.to_path_buf(),
                element: format!("link `{}` > <{kind}>", link.name),
                message: what.to_string(),
            };
            let finite = pose.translation.vector.iter().all(|v| v.is_finite())
                && pose.rotation.coords.iter().all(|v| v.is_finite());
            if !finite {
                return Err(bad("its pose (origin, or a joint origin above it) is not finite"));
            }
            let shape = match *g {
                Geometry::Box { size } => Shape::Box(size.0),
                Geometry::Cylinder { radius, length } => Shape::Cylinder { radius, length },
                Geometry::Sphere { radius } => Shape::Sphere { radius },
                Geometry::Capsule { radius, length } => Shape::Capsule { radius, length },
                Geometry::Mesh { .. } => {
                    meshes.push(Mesh {
                        link: i,
                        z: pose.translation.z,
                    });
                    continue;
                }
            };
            if !shape.is_valid() {
                return Err(bad(&format!(
                    "{shape:?}: sizes must be positive finite numbers (a capsule's length may be 0)"
                )));
            }
            let placed = Placed { shape, pose };
            prims.push(Prim {
                link: i,
                name: name.clone().filter(|n| !n.trim().is_empty()),
                low: placed.lowest(),
                high: placed.highest(),
                placed,
            });
        }
    }
    Ok((prims, meshes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicate_names_get_numbers() {
        let leg = |n: &str| Leg {
            name: n.into(),
            at: [0.0, 0.0],
            diameter: 0.03,
            contact: Contact::Foot,
            wheel: None,
        };
        let mut legs = vec![leg("a"), leg("b"), leg("a"), leg("a_2")];
        unique_names(&mut legs);
        let names: Vec<_> = legs.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(names, ["a_1", "b", "a_3", "a_2"]);
    }

    #[test]
    fn footprint_holds_every_disc() {
        let legs = [[0.3, 0.2], [-0.3, 0.2], [0.0, -0.25]].map(|at| Leg {
            name: "l".into(),
            at,
            diameter: 0.04,
            contact: Contact::Foot,
            wheel: None,
        });
        let f = footprint(&legs);
        assert!(f.is_convex() && f.signed_area() > 0.0);
        for l in &legs {
            assert!(f.contains(l.at, 0.0) && f.distance_to_boundary(l.at) >= 0.02 - 1e-8);
        }
        let far = footprint(&[Leg {
            at: [1e300, 1e300],
            ..legs[0].clone()
        }]);
        assert!(!far.vertices.is_empty());
    }
}

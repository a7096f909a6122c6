//! URDF import: legs, wheels, footprint and inertial priors derived from a URDF's geometry.
//!
//! The rules (see [`import_file`] for the whole list):
//! - the floor is the lowest point of any primitive (box, cylinder, sphere, capsule, visual or
//!   collision), after walking the joint tree from the root (joint origins, joints at zero);
//! - a primitive whose lowest point is within [`ImportOptions::floor_tolerance`] of the floor touches it;
//! - wheels and casters come from continuous joints and from fixed joints whose child is a cylinder
//!   or sphere at the bottom, and sit at the joint origin, even when the wheel is a mesh;
//! - the object frame has its origin at the centre (mean) of the legs, axes as the URDF root link.
//!
//! ```
//! use pamkit::describe::urdf::{import_str, ImportOptions};
//! let urdf = r#"<robot name="stool"><link name="base">
//!   <visual><origin xyz="0.2 0 0.2"/><geometry><cylinder radius="0.015" length="0.4"/></geometry></visual>
//!   <visual><origin xyz="-0.1 0.17 0.2"/><geometry><cylinder radius="0.015" length="0.4"/></geometry></visual>
//!   <visual><origin xyz="-0.1 -0.17 0.2"/><geometry><cylinder radius="0.015" length="0.4"/></geometry></visual>
//!   <visual><origin xyz="0 0 0.41"/><geometry><cylinder radius="0.2" length="0.02"/></geometry></visual>
//! </link></robot>"#;
//! let stool = import_str(urdf, "stool.urdf", &ImportOptions::default()).unwrap();
//! assert_eq!(stool.legs.len(), 3);
//! assert!((stool.height.unwrap() - 0.42).abs() < 1e-9);
//! ```

mod contacts;
mod error;
mod inertial;
mod shape;
mod tree;
mod wheels;
mod xml;

use std::path::{Path, PathBuf};

use super::object::Leg;
use crate::geometry::Polygon;

pub use contacts::{LEG_MAX_WIDTH, LEG_MIN_DIAMETER, SLICE_BAND};
pub use error::UrdfError;

/// Options of the URDF importer.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// A primitive whose lowest point is within this distance of the lowest primitive touches the
    /// floor (m). Default 0.03; a negative or non-finite value means the default.
    pub floor_tolerance: f64,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self { floor_tolerance: 0.03 }
    }
}

/// What a URDF gives an object description.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfObject {
    /// The robot name in the URDF (the file stem when the URDF gives none).
    pub name: String,
    /// The file.
    pub source: PathBuf,
    /// Contacts with the floor.
    pub legs: Vec<Leg>,
    /// Convex hull of the contacts grown by their radii, object frame, counter-clockwise.
    pub footprint: Polygon,
    /// Height of the highest primitive above the floor.
    pub height: Option<f64>,
    /// Total positive mass of the links, when any link gives one.
    pub mass: Option<f64>,
    /// Yaw inertia about the reference point, when the links give positive inertia.
    pub inertia: Option<f64>,
    /// Where the object frame's origin (the centre of the legs) lies in the URDF root link's frame
    /// (m): URDF coordinates minus this are object coordinates.
    pub reference: [f64; 2],
}

/// Import a URDF file.
///
/// Legs: see the module documentation. Each floor-touching primitive is measured on its slice
/// [`SLICE_BAND`] above its lowest point: the leg sits at the slice's centroid and its diameter is
/// the slice's smallest width (at least [`LEG_MIN_DIAMETER`]); a slice wider than
/// [`LEG_MAX_WIDTH`] across is a base or mattress, not a leg. Primitive legs are `contact: foot`
/// (a URDF says nothing of glides). Wheels: a continuous joint whose axis is within 45 degrees of
/// horizontal is a wheel rolling perpendicular to its axis; one within 45 degrees of vertical
/// with a wheel below it is a caster; a fixed joint whose child has a sphere at the floor is a
/// caster, one with a horizontal cylinder at the floor a wheel (a caster when the joint or link
/// name says `caster`/`castor`). A mesh wheel's diameter is twice its axle height. A wheel leg's
/// diameter is the width of the leg tube above it (the lowest primitive, at most [`LEG_MAX_WIDTH`]
/// across, whose bottom slice holds the joint origin, within 0.3 m above the axle), else the
/// width of the wheel's own slice (the tyre), or for a mesh wheel its diameter. Meshes have no
/// size the importer can read: when fewer than three legs are found, or a mesh lies below every
/// primitive, the import fails naming the mesh links (declare the legs in a YAML overlay).
/// Contacts closer than their radius merge (a visual and a collision of one leg). Mass is the sum of the positive
/// `<inertial>` masses (0 means unknown); the yaw inertia about the reference sums each tensor's
/// world zz term and the parallel-axis term, and is `None` when no positive-mass link has a tensor.
pub fn import_file(path: &Path, opts: &ImportOptions) -> Result<UrdfObject, UrdfError> {
    let text = std::fs::read_to_string(path).map_err(|source| UrdfError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    import_str(&text, path, opts)
}

/// Import a URDF from its text; `path` names it in errors (and marks `.xacro` sources).
pub fn import_str(text: &str, path: impl AsRef<Path>, opts: &ImportOptions) -> Result<UrdfObject, UrdfError> {
    let path = path.as_ref();
    let file = path.to_path_buf();
    let doc = xml::Doc::scan(text);
    let is_xacro_ext = path.extension().and_then(|e| e.to_str()) == Some("xacro");
    if let Some((line, evidence)) = xml::xacro_evidence(&doc, is_xacro_ext) {
        return Err(UrdfError::Xacro { file, line, evidence });
    }
    if let Some((line, message)) = doc.error.clone() {
        return Err(UrdfError::Xml {
            file,
            line: Some(line),
            message,
        });
    }
    if let Some(root) = doc.elems.first().filter(|e| e.name != "robot") {
        return Err(UrdfError::NotRobot {
            file,
            found: root.name.clone(),
        });
    }
    let parsed = std::panic::catch_unwind(|| urdf_rs::read_from_string(text));
    let robot = match parsed {
        Ok(Ok(r)) => r,
        Ok(Err(e)) => {
            let l = xml::locate(&doc, &e.to_string());
            return Err(UrdfError::Parse {
                file,
                element: l.element,
                attribute: l.attribute,
                line: l.line,
                message: l.message,
            });
        }
        Err(_) => {
            return Err(UrdfError::Parse {
                file,
                element: None,
                attribute: None,
                line: None,
                message: "urdf-rs failed on this file".into(),
            })
        }
    };
    let tree = tree::Tree::build(&robot, path, &doc)?;
    contacts::derive(&robot, &tree, path, opts)
}

//! URDF import: legs, wheels, footprint and inertial priors derived from a URDF's geometry.

use std::path::{Path, PathBuf};

use super::object::Leg;
use crate::geometry::Polygon;

/// Options of the URDF importer.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// A primitive whose lowest point is within this distance of the lowest primitive touches the
    /// floor (m). Default 0.03.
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
    /// The robot name in the URDF.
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
}

/// An error importing a URDF.
#[derive(Debug, thiserror::Error)]
pub enum UrdfError {
    /// The file could not be read.
    #[error("{}: cannot read the URDF: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The importer is not available in this build.
    #[error("{}: URDF import is not available yet", file.display())]
    Unsupported {
        /// The file.
        file: PathBuf,
    },
}

impl UrdfError {
    /// The file the error is about.
    pub fn file(&self) -> PathBuf {
        match self {
            UrdfError::Io { file, .. } | UrdfError::Unsupported { file } => file.clone(),
        }
    }
}

/// Import a URDF file.
pub fn import_file(path: &Path, _opts: &ImportOptions) -> Result<UrdfObject, UrdfError> {
    Err(UrdfError::Unsupported {
        file: path.to_path_buf(),
    })
}

//! What users write: object, robot and scene descriptions (YAML, and URDF for object geometry),
//! with validation that names the file, the key path and the line of every problem.
//!
//! The formats are a contract (`FORMATS.md`): unknown keys are errors, keys are never renamed.
//!
//! ```
//! use pamkit::describe::ObjectDesc;
//! let yaml = "name: stool\nfootprint: {box: [0.4, 0.4]}\nmodel: {family: quasi_static}\nlegs:\n  - {name: a, at: [0.15, 0.0], diameter: 0.03, contact: foot}\n  - {name: b, at: [-0.1, 0.12], diameter: 0.03, contact: foot}\n  - {name: c, at: [-0.1, -0.12], diameter: 0.03, contact: foot}\n";
//! let stool = ObjectDesc::from_yaml_str(yaml, "stool.yaml").unwrap();
//! assert_eq!(stool.legs.len(), 3);
//! let err = ObjectDesc::from_yaml_str(&yaml.replace("name: stool", "nmae: stool"), "stool.yaml").unwrap_err();
//! assert!(err.to_string().contains("unknown field `nmae`"));
//! ```

mod error;
mod family;
mod object;
mod params;
mod prior;
mod robot;
mod scene;
mod summary;
pub mod urdf;
pub(crate) mod yaml;

use std::path::Path;

pub use error::{DescribeError, Location, Problem, Result};
pub use family::{Kinematics, ModelFamily, ParamInfo, ParamRole};
pub use object::{Contact, Footprint, LearningSpec, Leg, ModelSpec, ObjectDesc, ObjectFile, ParamPrior, Wheel};
pub use params::ParamsDesc;
pub use prior::{Prior, PriorSpec};
pub use robot::{
    Base, Bodies, Driver, ForceAxis, ForceSensor, Gripper, Limits, LineFeed, NatNet, OiMode, Planning, RobotDesc,
    RobotFile, Safety, Tracker, UpAxis,
};
pub use scene::{BoxShape, Goal, Obstacle, Room, SceneDesc, SceneFile, Start, Tolerance};
pub use summary::{summarize, summarize_object, summarize_robot, summarize_scene};
pub use urdf::{ImportOptions, UrdfError, UrdfObject};

/// Any description file, recognised from its content.
#[derive(Debug, Clone, PartialEq)]
pub enum Description {
    /// An object file.
    Object(Box<ObjectDesc>),
    /// A robot file.
    Robot(Box<RobotDesc>),
    /// A scene file.
    Scene(Box<SceneDesc>),
    /// A URDF read on its own, as an object with default priors.
    Urdf(Box<ObjectDesc>),
    /// A parameter file (true parameters for simulation, or a fixed set for prediction).
    Params(Box<ParamsDesc>),
}

/// The kind of a description file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// An object file.
    Object,
    /// A robot file.
    Robot,
    /// A scene file.
    Scene,
    /// A URDF (or xacro) file.
    Urdf,
    /// A parameter file.
    Params,
}

/// Tell the kind of a file from its content (and, for XML, its extension).
pub fn detect_kind(path: &Path, text: &str) -> Result<Kind> {
    let trimmed = text.trim_start_matches('\u{feff}').trim_start();
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if trimmed.starts_with('<') || matches!(ext, "urdf" | "xacro") {
        return Ok(Kind::Urdf);
    }
    let top: Vec<String> = match serde_yaml::from_str::<serde_yaml::Value>(text) {
        Ok(serde_yaml::Value::Mapping(m)) => m.keys().filter_map(|k| k.as_str().map(str::to_string)).collect(),
        // a YAML syntax error: report it as an object's, whose parser names the line
        Err(_) => return Ok(Kind::Object),
        Ok(_) => Vec::new(),
    };
    let has = |k: &str| top.iter().any(|t| t == k);
    if has("base") || has("gripper") || has("force_sensor") {
        Ok(Kind::Robot)
    } else if has("room") || has("obstacles") || has("goal") {
        Ok(Kind::Scene)
    } else if params::looks_like_params(&top) {
        Ok(Kind::Params)
    } else if has("legs") || has("footprint") || has("urdf") || has("priors") || has("model") {
        Ok(Kind::Object)
    } else {
        Err(DescribeError::UnknownKind {
            file: path.to_path_buf(),
            hint: "an object file has `legs` or `footprint`, a robot file `base`, a scene file `room`, a parameter file `params` or parameter names; a URDF starts with `<`".into(),
        })
    }
}

/// Read any description file, recognising its kind from the content.
///
/// ```
/// use std::path::Path;
/// use pamkit::describe::{load, Description};
///
/// let root = Path::new(env!("CARGO_MANIFEST_DIR"));
/// let Description::Object(walker) = load(root.join("objects/walker.yaml"))? else {
///     panic!("an object file")
/// };
/// assert_eq!(walker.legs.len(), 4);
/// assert!(matches!(load(root.join("robots/pam.yaml"))?, Description::Robot(_)));
/// assert!(matches!(load(root.join("scenes/bedside.yaml"))?, Description::Scene(_)));
/// // a missing file is an error that names it
/// let err = load(root.join("objects/no_such_object.yaml")).unwrap_err();
/// assert!(err.to_string().contains("no_such_object.yaml"), "{err}");
/// # Ok::<(), pamkit::describe::DescribeError>(())
/// ```
pub fn load(path: impl AsRef<Path>) -> Result<Description> {
    let path = path.as_ref();
    let text = yaml::read_text(path)?;
    Ok(match detect_kind(path, &text)? {
        Kind::Object => Description::Object(Box::new(ObjectDesc::from_yaml_str(&text, path)?)),
        Kind::Robot => Description::Robot(Box::new(RobotDesc::from_yaml_str(&text, path)?)),
        Kind::Scene => Description::Scene(Box::new(SceneDesc::from_yaml_str(&text, path)?)),
        Kind::Urdf => Description::Urdf(Box::new(ObjectDesc::from_urdf_path(path)?)),
        Kind::Params => Description::Params(Box::new(ParamsDesc::from_yaml_str(&text, path)?)),
    })
}

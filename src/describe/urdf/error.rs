//! Errors of the URDF importer: each names the file and the element (link, joint, attribute) at fault.

use std::fmt::Write as _;
use std::path::PathBuf;

use super::UrdfObject;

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
    /// The file is a xacro source (macros and `${...}` expressions), not plain URDF.
    #[error("{}{}: xacro source: expand it with xacro first (`xacro {} > out.urdf`); found {evidence}", file.display(), line_suffix(*line), file.display())]
    Xacro {
        /// The file.
        file: PathBuf,
        /// Line of the first xacro construct, when known.
        line: Option<usize>,
        /// What gave it away (`xmlns:xacro`, `<xacro:property>`, a `.xacro` extension, ...).
        evidence: String,
    },
    /// The XML itself is malformed.
    #[error("{}{}: malformed XML: {message}", file.display(), line_suffix(*line))]
    Xml {
        /// The file.
        file: PathBuf,
        /// Line of the problem, when known.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// The document element is not `<robot>`.
    #[error("{}: not a URDF: the document element is `<{found}>`, expected `<robot>`", file.display())]
    NotRobot {
        /// The file.
        file: PathBuf,
        /// The element found.
        found: String,
    },
    /// urdf-rs rejected an element or attribute.
    #[error("{}{}: {}{message}", file.display(), line_suffix(*line), element.as_deref().map(|e| format!("{e}: ")).unwrap_or_default())]
    Parse {
        /// The file.
        file: PathBuf,
        /// The element at fault, e.g. ``joint `j_weld2` > <limit>``, when it could be found.
        element: Option<String>,
        /// The attribute at fault, when there is one.
        attribute: Option<String>,
        /// Line of the element, when known.
        line: Option<usize>,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// The robot has no `<link>`.
    #[error("{}: robot `{robot}` has no <link>: an object needs at least one link with geometry", file.display())]
    NoLinks {
        /// The file.
        file: PathBuf,
        /// The robot name.
        robot: String,
    },
    /// Two links share a name.
    #[error("{}: link `{link}` is defined twice: link names must be unique", file.display())]
    DuplicateLink {
        /// The file.
        file: PathBuf,
        /// The name.
        link: String,
    },
    /// A joint names a parent or child link that is not defined.
    #[error("{}{}: joint `{joint}`: {role} link `{link}` does not exist", file.display(), line_suffix(*line))]
    MissingLink {
        /// The file.
        file: PathBuf,
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: String,
        /// The missing link.
        link: String,
        /// Line of the joint, when known.
        line: Option<usize>,
    },
    /// More than one link is not the child of any joint.
    #[error("{}: several root links ({}): every link but one must be the child of a joint", file.display(), quoted(roots))]
    SeveralRoots {
        /// The file.
        file: PathBuf,
        /// The links that have no parent joint.
        roots: Vec<String>,
    },
    /// A link is the child of more than one joint.
    #[error("{}: link `{link}` is the child of several joints ({}): the joints must form a tree", file.display(), quoted(joints))]
    SeveralParents {
        /// The file.
        file: PathBuf,
        /// The link.
        link: String,
        /// The joints naming it as child.
        joints: Vec<String>,
    },
    /// Joints form a loop, so some links cannot be reached from a root.
    #[error("{}: the joints form a loop through links {}: the joints must form a tree", file.display(), quoted(links))]
    Loop {
        /// The file.
        file: PathBuf,
        /// Links on or below the loop.
        links: Vec<String>,
    },
    /// A value is unusable (not finite, or a continuous joint with a zero axis).
    #[error("{}: {element}: {message}", file.display())]
    Invalid {
        /// The file.
        file: PathBuf,
        /// The element, e.g. ``joint `wheel_l` > <axis>``.
        element: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// No floor contact can be derived from the geometry.
    #[error("{}", no_contact_message(file, object, mesh_links, large))]
    NoContact {
        /// The file.
        file: PathBuf,
        /// The robot (object) name.
        object: String,
        /// Links whose mesh geometry may hold the legs (meshes have no extent the importer can read).
        mesh_links: Vec<String>,
        /// Floor contacts rejected as too large to be legs (bases, mattresses), with their size.
        large: Vec<String>,
        /// What the file does give (name, mass, inertia, height; no legs, empty footprint), for a
        /// YAML overlay that declares `legs:` and `footprint:` itself.
        partial: Box<UrdfObject>,
    },
}

impl UrdfError {
    /// The file the error is about.
    pub fn file(&self) -> PathBuf {
        match self {
            Self::Io { file, .. }
            | Self::Xacro { file, .. }
            | Self::Xml { file, .. }
            | Self::NotRobot { file, .. }
            | Self::Parse { file, .. }
            | Self::NoLinks { file, .. }
            | Self::DuplicateLink { file, .. }
            | Self::MissingLink { file, .. }
            | Self::SeveralRoots { file, .. }
            | Self::SeveralParents { file, .. }
            | Self::Loop { file, .. }
            | Self::Invalid { file, .. }
            | Self::NoContact { file, .. } => file.clone(),
        }
    }
}

fn line_suffix(line: Option<usize>) -> String {
    line.map(|l| format!(": line {l}")).unwrap_or_default()
}

fn quoted(names: &[String]) -> String {
    names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
}

fn no_contact_message(file: &std::path::Path, object: &str, mesh_links: &[String], large: &[String]) -> String {
    let mut s = format!("{}: object `{object}`: no floor contact can be derived", file.display());
    if !mesh_links.is_empty() {
        let _ = write!(
            s,
            "; the legs would be in the mesh geometry of link(s) {}, and meshes have no size the importer can read",
            quoted(mesh_links)
        );
    }
    if !large.is_empty() {
        let _ = write!(
            s,
            "; floor contacts too large to be legs (over 0.25 m across: a base or mattress): {}",
            large.join(", ")
        );
    }
    s.push_str(
        ": legs must be primitives (box, cylinder, sphere, capsule) or be declared in a YAML overlay \
         (an object file with `urdf:` plus `legs:` and `footprint:`)",
    );
    s
}

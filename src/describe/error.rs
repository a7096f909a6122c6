//! Errors of the description layer: every one names the file and, where it can, the key path and line.

use std::fmt;
use std::path::PathBuf;

/// Where in a file a problem sits: the key path (`priors.mass.bounds`, `legs[2].at`) and the line.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Location {
    /// Dotted key path from the document root; empty for the whole document.
    pub key: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.line, self.column) {
            (Some(l), Some(c)) => write!(f, "line {l}, column {c}")?,
            (Some(l), None) => write!(f, "line {l}")?,
            _ => {}
        }
        if !self.key.is_empty() {
            if self.line.is_some() {
                write!(f, ", ")?;
            }
            write!(f, "key `{}`", self.key)?;
        }
        Ok(())
    }
}

/// An error loading or validating an object, robot or scene description.
#[derive(Debug, thiserror::Error)]
pub enum DescribeError {
    /// The file could not be read.
    #[error("{}: cannot read the file: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The YAML is malformed, has an unknown or missing key, or a value of the wrong type.
    #[error("{}: {at}: {message}", file.display())]
    Syntax {
        /// The file.
        file: PathBuf,
        /// Where.
        at: Location,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// The file parses but values break physical or logical checks: every problem found, in file order.
    #[error("{}", problems.iter().map(|p| format!("{}: {p}", file.display())).collect::<Vec<_>>().join("\n"))]
    Invalid {
        /// The file.
        file: PathBuf,
        /// Each problem found (never empty).
        problems: Vec<Problem>,
    },
    /// The content is not recognisably an object, robot, scene or URDF file.
    #[error("{}: cannot tell what kind of file this is: {hint}", file.display())]
    UnknownKind {
        /// The file.
        file: PathBuf,
        /// What was expected.
        hint: String,
    },
    /// A URDF file (given directly or through an object's `urdf:` key) could not be imported.
    #[error(transparent)]
    Urdf(#[from] crate::describe::urdf::UrdfError),
}

impl DescribeError {
    /// The file the error is about.
    pub fn file(&self) -> PathBuf {
        match self {
            Self::Io { file, .. }
            | Self::Syntax { file, .. }
            | Self::Invalid { file, .. }
            | Self::UnknownKind { file, .. } => file.clone(),
            Self::Urdf(e) => e.file(),
        }
    }
}

/// Result of the description layer.
pub type Result<T> = std::result::Result<T, DescribeError>;

/// One failed check: where, and what is wrong and what would be valid.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Where.
    pub at: Location,
    /// What is wrong and what would be valid.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // a problem with the whole document has no location to show
        if self.at == Location::default() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.at, self.message)
        }
    }
}

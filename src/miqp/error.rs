//! The one error type of the MIQP engine.
//!
//! Errors are reserved for bad input (malformed problems, invalid settings, unreadable or malformed MPS
//! files, I/O failures). Solver *outcomes* — optimal, infeasible, a limit reached, a numerical failure —
//! are never errors: they are [`crate::miqp::Status`] values on the [`crate::miqp::MiqpResult`].

use thiserror::Error;

/// Everything that can go wrong before or around a solve: bad input, bad settings, bad files.
#[derive(Debug, Error)]
pub enum MiqpError {
    /// A number in the problem data is NaN or infinite where a finite value is required.
    #[error("non-finite value {value} in {location}")]
    NonFinite {
        /// Which element holds the value (for example `q[3]` or `row 2 (c[2]), column 5`).
        location: String,
        /// The offending value.
        value: f64,
    },
    /// A variable index is outside `0..num_vars`.
    #[error("variable index {index} out of range in {location} (problem has {num_vars} variables)")]
    IndexOutOfRange {
        /// Which element refers to the index.
        location: String,
        /// The offending index.
        index: usize,
        /// The number of variables of the problem.
        num_vars: usize,
    },
    /// Two sizes that must agree do not.
    #[error("dimension mismatch in {location}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// What was being sized.
        location: String,
        /// The expected length.
        expected: usize,
        /// The length supplied.
        got: usize,
    },
    /// A lower bound exceeds its upper bound.
    #[error("lower bound {lower} exceeds upper bound {upper} in {location}")]
    BoundsCrossed {
        /// Which variable or row.
        location: String,
        /// The lower bound.
        lower: f64,
        /// The upper bound.
        upper: f64,
    },
    /// The quadratic objective is not convex (P is not positive semidefinite).
    #[error("objective is not convex: {reason}")]
    NonConvex {
        /// What was detected.
        reason: String,
    },
    /// A second-order-cone block is malformed.
    #[error("invalid second-order cone block {block}: {reason}")]
    InvalidCone {
        /// The block's index.
        block: usize,
        /// What is wrong.
        reason: String,
    },
    /// A setting is out of its valid range.
    #[error("invalid setting {name} = {value}: {reason}")]
    InvalidSetting {
        /// The setting's name.
        name: &'static str,
        /// The value supplied, printed.
        value: String,
        /// The valid range.
        reason: String,
    },
    /// A warm start has the wrong length or contains non-finite values.
    #[error("invalid warm start: {reason}")]
    InvalidWarmStart {
        /// What is wrong.
        reason: String,
    },
    /// A malformed MPS file.
    #[error("MPS line {line}: {message}")]
    Mps {
        /// 1-based line number (0 when the problem is not tied to one line).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The underlying convex solver refused the problem data.
    #[error("convex solver setup failed: {0}")]
    Relaxation(String),
    /// Reading or writing a file failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file involved.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// The result type of the MIQP engine.
pub type Result<T> = std::result::Result<T, MiqpError>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_element() {
        let e = MiqpError::Mps {
            line: 12,
            message: "unknown row `c[3]`".into(),
        };
        assert_eq!(e.to_string(), "MPS line 12: unknown row `c[3]`");
        let e = MiqpError::BoundsCrossed {
            location: "variable x[2]".into(),
            lower: 2.0,
            upper: 1.0,
        };
        assert!(e.to_string().contains("x[2]"));
    }
}

//! Errors of the trial-log layer. Every error about a file's content names the file, the 1-based line
//! and, where one column is at fault, the column's name.

use std::path::PathBuf;

/// An error reading, writing or preparing a trial log.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The file could not be read, written or renamed.
    #[error("{}: {action}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// What was being done (`cannot read the file`, `cannot write a temporary file`, ...).
        action: &'static str,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file has no header line.
    #[error("{}: line 1: the file is empty; expected a header line with the columns {}", file.display(), crate::data::COLUMNS.join(","))]
    EmptyFile {
        /// The file.
        file: PathBuf,
    },
    /// The file has a header but no data rows.
    #[error("{}: line {line}: the file has a header but no data rows; expected at least one trial", file.display())]
    NoRows {
        /// The file.
        file: PathBuf,
        /// The last line of the file (the header's line when nothing follows it).
        line: usize,
    },
    /// A line is not valid UTF-8.
    #[error("{}: line {line}: not valid UTF-8 text", file.display())]
    NotUtf8 {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
    },
    /// Required columns are absent from the header.
    #[error("{}: line {line}: missing column{} {}; a trial log needs the columns {}{}", file.display(),
        if missing.len() == 1 { "" } else { "s" },
        missing.iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(", "),
        crate::data::COLUMNS.join(","), hint)]
    MissingColumns {
        /// The file.
        file: PathBuf,
        /// The header's line (1).
        line: usize,
        /// Every missing column, in `COLUMNS` order.
        missing: Vec<String>,
        /// A hint on the likely cause (another separator), or empty.
        hint: String,
    },
    /// A column name appears twice in the header.
    #[error("{}: line {line}: column `{column}` appears twice in the header (fields {first} and {second})", file.display())]
    DuplicateColumn {
        /// The file.
        file: PathBuf,
        /// The header's line.
        line: usize,
        /// The repeated name.
        column: String,
        /// 1-based field number of its first appearance.
        first: usize,
        /// 1-based field number of its second appearance.
        second: usize,
    },
    /// A row has a different number of fields from the header.
    #[error("{}: line {line}: {found} field{} but the header has {expected}{}", file.display(),
        if *found == 1 { "" } else { "s" },
        column.as_ref().map(|c| format!(" (column `{c}` is missing from this row)"))
            .unwrap_or_else(|| format!(" (field {} has no column: a decimal comma or a stray comma?)", expected + 1)))]
    FieldCount {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// Number of header columns.
        expected: usize,
        /// Number of fields on the line.
        found: usize,
        /// For a short row, the first header column the row lacks.
        column: Option<String>,
    },
    /// A value is not a number (or, in `trial`, not a non-negative integer).
    #[error("{}: line {line}: column `{column}`: `{value}` is not {expected}", file.display())]
    NotNumeric {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// The column's name.
        column: String,
        /// The offending text (truncated to 40 characters).
        value: String,
        /// What would be valid (`a number`, `a non-negative integer`).
        expected: &'static str,
    },
    /// A value is NaN or infinite.
    #[error("{}: line {line}: column `{column}`: `{value}` is not finite; every value must be a finite number", file.display())]
    NonFinite {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// The column's name.
        column: String,
        /// The offending text.
        value: String,
    },
    /// `time` does not increase strictly within a trial.
    #[error("{}: line {line}: column `time`: {time} is not after the previous row's {previous} in trial {trial}; time must increase within a trial", file.display())]
    TimeNotIncreasing {
        /// The file.
        file: PathBuf,
        /// 1-based line (for a log being written: the line it would have had).
        line: usize,
        /// The trial index.
        trial: usize,
        /// The previous row's time.
        previous: f64,
        /// This row's time.
        time: f64,
    },
    /// A trial index reappears after rows of another trial (each trial's rows must be contiguous), or a
    /// log being written holds the same index twice.
    #[error("{}: line {line}: column `trial`: trial {trial} reappears (its rows started at line {first_line}, then another trial began); each trial's rows must be contiguous", file.display())]
    TrialReappears {
        /// The file.
        file: PathBuf,
        /// 1-based line where the index reappears.
        line: usize,
        /// The trial index.
        trial: usize,
        /// The line where that trial first started.
        first_line: usize,
    },
    /// A trial of a log being written (or appended) has no rows.
    #[error("{}: line {line}: trial {trial} has no rows; every trial needs at least one", file.display())]
    EmptyTrial {
        /// The file.
        file: PathBuf,
        /// The line the trial would have started on.
        line: usize,
        /// The trial index.
        trial: usize,
    },
    /// A value of a log being written is NaN or infinite (it would not read back).
    #[error("{}: line {line}: column `{column}`: {value} is not finite (trial {trial}); refusing to write it", file.display())]
    NonFiniteWrite {
        /// The file.
        file: PathBuf,
        /// The line it would have had.
        line: usize,
        /// The trial index.
        trial: usize,
        /// The column's name.
        column: &'static str,
        /// The value.
        value: f64,
    },
    /// Preparation options are unusable (non-finite offset or scale, bad filter settings).
    #[error("trial {trial}: {message}")]
    Prepare {
        /// The trial index the problem showed up in.
        trial: usize,
        /// What is wrong and what would be valid.
        message: String,
    },
}

impl LogError {
    /// The file the error is about, if any (preparation errors are about a trial, not a file).
    pub fn file(&self) -> Option<&std::path::Path> {
        match self {
            Self::Io { file, .. }
            | Self::EmptyFile { file }
            | Self::NoRows { file, .. }
            | Self::NotUtf8 { file, .. }
            | Self::MissingColumns { file, .. }
            | Self::DuplicateColumn { file, .. }
            | Self::FieldCount { file, .. }
            | Self::NotNumeric { file, .. }
            | Self::NonFinite { file, .. }
            | Self::TimeNotIncreasing { file, .. }
            | Self::TrialReappears { file, .. }
            | Self::EmptyTrial { file, .. }
            | Self::NonFiniteWrite { file, .. } => Some(file),
            Self::Prepare { .. } => None,
        }
    }

    /// The 1-based line the error is about, if any.
    pub fn line(&self) -> Option<usize> {
        match self {
            Self::EmptyFile { .. } => Some(1),
            Self::NoRows { line, .. }
            | Self::NotUtf8 { line, .. }
            | Self::MissingColumns { line, .. }
            | Self::DuplicateColumn { line, .. }
            | Self::FieldCount { line, .. }
            | Self::NotNumeric { line, .. }
            | Self::NonFinite { line, .. }
            | Self::TimeNotIncreasing { line, .. }
            | Self::TrialReappears { line, .. }
            | Self::EmptyTrial { line, .. }
            | Self::NonFiniteWrite { line, .. } => Some(*line),
            Self::Io { .. } | Self::Prepare { .. } => None,
        }
    }

    /// The name of the column at fault, if one is (for missing columns: the first missing one).
    pub fn column(&self) -> Option<&str> {
        match self {
            Self::NotNumeric { column, .. } | Self::NonFinite { column, .. } | Self::DuplicateColumn { column, .. } => {
                Some(column)
            }
            Self::FieldCount { column, .. } => column.as_deref(),
            Self::MissingColumns { missing, .. } => missing.first().map(String::as_str),
            Self::NonFiniteWrite { column, .. } => Some(column),
            Self::TimeNotIncreasing { .. } => Some("time"),
            Self::TrialReappears { .. } => Some("trial"),
            _ => None,
        }
    }
}

/// Result of the trial-log layer.
pub type Result<T> = std::result::Result<T, LogError>;

//! Trial logs: the force/motion recordings the learner fits, read and written as CSV
//! (`FORMATS.md`), and their preparation into model inputs (grasp point, force vector, unwrapped
//! headings, optional zero-phase low-pass of the force).
//!
//! - [`TrialLog`] reads and writes the CSV ([`TrialLog::read`], [`TrialLog::write`],
//!   [`TrialLog::append_trial`]); every content error ([`LogError`]) names the file, line and column.
//! - [`prepare()`] turns a log into [`PreparedTrial`]s for the model compiler, following the conventions of
//!   the real PAM walker data (see [`PrepareOptions`]); [`clean_trial`] gives the cleaned rows themselves.
//! - [`filter`] holds the Butterworth design and zero-phase filtering (scipy's `butter` and `filtfilt`).

mod error;
pub mod filter;
mod log;
mod prepare;
mod prepared;

pub use error::{LogError, Result};
pub use log::{LogRow, Trial, TrialLog, COLUMNS};
pub use prepare::{clean_trial, prepare, prepare_trial, unwrap, LowPass, PrepareOptions};
pub use prepared::PreparedTrial;

//! Trial logs: the force/motion recordings the learner fits, read and written as CSV
//! (`FORMATS.md`), and their preparation into model inputs (grasp point, force vector, unwrapped
//! headings, optional zero-phase low-pass of the force).
//!
//! - [`TrialLog`] reads and writes the CSV ([`TrialLog::read`], [`TrialLog::write`],
//!   [`TrialLog::append_trial`]); every content error ([`LogError`]) names the file, line and column.
//! - [`prepare`] turns a log into [`PreparedTrial`]s for the model compiler, following the conventions of
//!   the real PAM walker data (see [`PrepareOptions`]).

mod error;
mod log;
mod prepared;

pub use error::{LogError, Result};
pub use log::{LogRow, Trial, TrialLog, COLUMNS};
pub use prepared::PreparedTrial;

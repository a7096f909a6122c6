//! Trial logs: the force/motion recordings the learner fits, read and written as CSV
//! (`FORMATS.md`), and their preparation into model inputs (grasp point, force vector, unwrapped
//! headings).

mod log;
mod prepared;
pub mod shim_write;

pub use log::{LogRow, Trial, TrialLog, COLUMNS};
pub use prepared::PreparedTrial;

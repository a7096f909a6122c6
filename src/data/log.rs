//! The trial-log CSV: one row per sample with the columns of `FORMATS.md`, grouped by `trial`.

/// The columns of a trial log, in order.
pub const COLUMNS: [&str; 15] = [
    "trial",
    "time",
    "robot_x",
    "robot_y",
    "robot_phi",
    "robot_xdot",
    "robot_ydot",
    "robot_phidot",
    "object_x",
    "object_y",
    "object_phi",
    "object_xdot",
    "object_ydot",
    "object_phidot",
    "force",
];

/// One sample of a trial (the columns after `trial`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LogRow {
    /// Time (s).
    pub time: f64,
    /// Robot pose and velocity `(x, y, phi, xdot, ydot, phidot)`, world frame.
    pub robot: [f64; 6],
    /// Object pose and velocity `(x, y, phi, xdot, ydot, phidot)`, world frame.
    pub object: [f64; 6],
    /// Load-cell reading along the robot heading (sensor units; positive pulls).
    pub force: f64,
}

/// One trial: consecutive rows with the same `trial` index.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trial {
    /// The `trial` column's value.
    pub index: usize,
    /// Rows in time order.
    pub rows: Vec<LogRow>,
}

/// A whole log.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrialLog {
    /// Trials in file order.
    pub trials: Vec<Trial>,
}

impl TrialLog {
    /// Total number of rows.
    pub fn rows(&self) -> usize {
        self.trials.iter().map(|t| t.rows.len()).sum()
    }
}

//! A trial ready for the model: per row the object state, the planar force on the object and the
//! grasp point, all in the world frame.

/// One trial prepared for the model compiler. All vectors have the same length (one entry per row).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PreparedTrial {
    /// The trial's index in its log.
    pub trial: usize,
    /// Time of each row (s).
    pub time: Vec<f64>,
    /// Object state `(x, y, theta, xdot, ydot, thetadot)`, world frame, heading unwrapped.
    pub state: Vec<[f64; 6]>,
    /// Force on the object, world frame (N or sensor units).
    pub force: Vec<[f64; 2]>,
    /// Grasp point, world frame (m).
    pub grasp: Vec<[f64; 2]>,
}

impl PreparedTrial {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether the trial has no rows.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Number of transitions `(row i -> row i+1)`.
    pub fn transitions(&self) -> usize {
        self.len().saturating_sub(1)
    }
}

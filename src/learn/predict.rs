//! Prediction of held-out trials with a fixed parameter vector (the paper's Fig. 5-7 check).
//!
//! For each prepared trial, [`predict`] rolls the compiled model forward from the trial's first
//! measured state, driven by the recorded forces, with explicit Euler at the log's own time steps
//! ([`crate::model::CompiledModel::step`]):
//!
//! - **open loop**: never corrected;
//! - **with feedback**: the predicted state is reset to the measured state whenever `feedback_every`
//!   seconds have passed since the last reset (the paper resets every 2 s).
//!
//! The recorded grasp point is a world point that moves with the *real* object. A rollout must apply the
//! force where the gripper holds the *predicted* object, so each row's grasp point is taken into the
//! object frame with the recorded pose, `g_obj = R(theta_rec)^T (g_rec - p_rec)`, and mapped back with the
//! predicted pose, `g = p_pred + R(theta_pred) g_obj`. The force direction stays as recorded (world frame):
//! the robot pushes along its own heading, which the log gives.
//!
//! Errors are per row `i >= 1`, comparing the state predicted for row `i` (from row `i - 1`, before any
//! reset at row `i`) with the measured state: the position error `|p_pred - p_rec|` (m) and the heading
//! error `wrap(theta_pred - theta_rec)` (rad, in `[-pi, pi]`). A reset row therefore reports the error
//! at the end of the window it closes, never a trivial zero. Summaries ([`ErrorStats`]) give the mean,
//! median and maximum of the position error and of the absolute heading error, per trial and pooled over
//! all rows of all trials ([`PredictReport`]).
//!
//! ```
//! use pamkit::data::PreparedTrial;
//! use pamkit::describe::ObjectDesc;
//! use pamkit::learn::predict::{predict, PredictOptions};
//! use pamkit::model::{compile, CompileOptions};
//! let yaml = "name: stool\nfootprint: {box: [0.4, 0.4]}\nmodel: {family: quasi_static}\nlegs:\n  - {name: a, at: [0.15, 0.0], diameter: 0.03, contact: foot}\n";
//! let stool = ObjectDesc::from_yaml_str(yaml, "stool.yaml").unwrap();
//! let model = compile(&stool, &CompileOptions::default()).unwrap();
//! let trial = PreparedTrial {
//!     trial: 0,
//!     time: vec![0.0, 0.1, 0.2],
//!     state: vec![[0.0; 6], [0.0, 0.0, 0.0, 0.01, 0.0, 0.0], [0.001, 0.0, 0.0, 0.02, 0.0, 0.0]],
//!     force: vec![[1.0, 0.0]; 3],
//!     grasp: vec![[0.15, 0.0]; 3],
//! };
//! // c_x, c_y, mu_x, mu_y, mu_theta, noise_v, noise_w
//! let theta = [0.0, 0.0, 50.0, 50.0, 5.0, 0.0, 0.0];
//! let p = predict(&model, &theta, &[trial], &PredictOptions::default()).unwrap();
//! assert_eq!(p.trials[0].open_loop.position_error.len(), 2);
//! assert!(p.overall_open_loop().position.max >= 0.0);
//! ```
//!
//! This file holds the rollouts ([`rollout`], [`predict`]) and their results; the error summaries
//! ([`Summary`], [`ErrorStats`]) are in the child module `stats`, the contents of `report.json`
//! ([`PredictReport`]) in `report`, and the figures ([`paths_svg`], [`errors_svg`]) in `figures`.

mod figures;
mod report;
mod stats;

use std::f64::consts::PI;

use serde::Serialize;

pub use figures::{errors_svg, paths_svg};
pub use report::{BaselineReport, OverallReport, PredictReport, PredictSettings, TrialReport};
use stats::pooled;
pub use stats::{ErrorStats, Summary};

use crate::data::PreparedTrial;
use crate::model::{CompiledModel, ModelError};

/// Errors of [`predict`].
#[derive(Debug, thiserror::Error)]
pub enum PredictError {
    /// The model rejected the parameters or a step.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A trial cannot be predicted.
    #[error("trial {trial}, row {row}: {message}")]
    Data {
        /// The trial's index in its log.
        trial: usize,
        /// Row within the prepared trial.
        row: usize,
        /// What is wrong.
        message: String,
    },
    /// Unusable settings or inputs.
    #[error("{0}")]
    Settings(String),
}

/// Result with [`PredictError`].
pub type Result<T> = std::result::Result<T, PredictError>;

/// Settings of [`predict`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PredictOptions {
    /// Reset the feedback rollout to the measured state every this many seconds; `None` (or 0) runs the
    /// open-loop rollout only. Default 2 s, as in the paper.
    pub feedback_every: Option<f64>,
}

impl Default for PredictOptions {
    fn default() -> Self {
        Self {
            feedback_every: Some(2.0),
        }
    }
}

/// One rollout of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct Rollout {
    /// Predicted pose `(x, y, theta)` per row; row 0 is the measured start, a reset row holds the
    /// prediction made before the reset.
    pub poses: Vec<[f64; 3]>,
    /// Rows at which the state was reset to the measurement (empty for open loop).
    pub resets: Vec<usize>,
    /// Position error (m) of rows `1..n`.
    pub position_error: Vec<f64>,
    /// Heading error (rad, wrapped to `[-pi, pi]`) of rows `1..n`.
    pub heading_error: Vec<f64>,
}

impl Rollout {
    /// Mean, median and max of the position error and the absolute heading error.
    pub fn stats(&self) -> ErrorStats {
        ErrorStats::of(&self.position_error, &self.heading_error)
    }

    /// The predicted path as segments (one per reset window with at least one step), each starting at
    /// the measured pose the window starts from; `measured` is the trial's measured states.
    pub fn segments(&self, measured: &[[f64; 6]]) -> Vec<Vec<[f64; 2]>> {
        let mut starts = vec![0];
        starts.extend(&self.resets);
        let mut ends: Vec<usize> = self.resets.clone();
        ends.push(self.poses.len().saturating_sub(1));
        starts
            .iter()
            .zip(&ends)
            .filter(|(&a, &b)| b > a)
            .map(|(&a, &b)| {
                let mut seg = vec![[measured[a][0], measured[a][1]]];
                seg.extend(self.poses[a + 1..=b].iter().map(|p| [p[0], p[1]]));
                seg
            })
            .collect()
    }
}

/// The rollouts of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialPrediction {
    /// The trial's index in its log.
    pub trial: usize,
    /// Duration of the trial (s).
    pub duration: f64,
    /// Open-loop rollout.
    pub open_loop: Rollout,
    /// Rollout with feedback resets, when asked for.
    pub feedback: Option<Rollout>,
}

/// The rollouts of every trial.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Per trial, in input order.
    pub trials: Vec<TrialPrediction>,
    /// The settings used.
    pub options: PredictOptions,
}

impl Prediction {
    /// Open-loop errors pooled over all rows of all trials.
    pub fn overall_open_loop(&self) -> ErrorStats {
        pooled(self.trials.iter().map(|t| &t.open_loop))
    }

    /// Feedback errors pooled over all rows of all trials (`None` without feedback).
    pub fn overall_feedback(&self) -> Option<ErrorStats> {
        self.options
            .feedback_every
            .is_some()
            .then(|| pooled(self.trials.iter().filter_map(|t| t.feedback.as_ref())))
    }
}

/// An angle wrapped to `[-pi, pi]` (unchanged when already in range).
pub fn wrap_angle(a: f64) -> f64 {
    if (-PI..=PI).contains(&a) {
        // exact for angles already in range (the usual heading error)
        return a;
    }
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w < -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

fn check_trial(t: &PreparedTrial) -> Result<()> {
    let bad = |row: usize, message: String| PredictError::Data {
        trial: t.trial,
        row,
        message,
    };
    let n = t.len();
    if n < 2 {
        return Err(bad(0, format!("{n} rows; a prediction needs at least 2")));
    }
    if t.state.len() != n || t.force.len() != n || t.grasp.len() != n {
        return Err(bad(
            0,
            format!(
                "time, state, force and grasp have {}, {}, {} and {} rows; they must agree",
                n,
                t.state.len(),
                t.force.len(),
                t.grasp.len()
            ),
        ));
    }
    for i in 0..n {
        let finite = t.time[i].is_finite()
            && t.state[i].iter().all(|v| v.is_finite())
            && t.force[i].iter().all(|v| v.is_finite())
            && t.grasp[i].iter().all(|v| v.is_finite());
        if !finite {
            return Err(bad(i, "a value is not finite".into()));
        }
        if i + 1 < n && t.time[i + 1] <= t.time[i] {
            return Err(bad(i + 1, "time does not increase".into()));
        }
    }
    Ok(())
}

/// Roll `model` with parameters `theta` (all parameters, physical units, the layout's order) through
/// one prepared trial; `feedback_every` as in [`PredictOptions`] (`None` or 0: open loop).
pub fn rollout(
    model: &CompiledModel,
    theta: &[f64],
    trial: &PreparedTrial,
    feedback_every: Option<f64>,
) -> Result<Rollout> {
    check_trial(trial)?;
    let every = feedback_every.filter(|&e| e > 0.0);
    let n = trial.len();
    let mut s = trial.state[0];
    let mut out = Rollout {
        poses: Vec::with_capacity(n),
        resets: Vec::new(),
        position_error: Vec::with_capacity(n - 1),
        heading_error: Vec::with_capacity(n - 1),
    };
    out.poses.push([s[0], s[1], s[2]]);
    let mut last_reset = trial.time[0];
    for i in 0..n - 1 {
        let rec = &trial.state[i];
        let g = trial.grasp[i];
        // the grasp point in the recorded object frame, then on the predicted object
        let (d0, d1) = (g[0] - rec[0], g[1] - rec[1]);
        let (sr, cr) = rec[2].sin_cos();
        let g_obj = [cr * d0 + sr * d1, -sr * d0 + cr * d1];
        let (sp, cp) = s[2].sin_cos();
        let g_pred = [
            s[0] + cp * g_obj[0] - sp * g_obj[1],
            s[1] + sp * g_obj[0] + cp * g_obj[1],
        ];
        let dt = trial.time[i + 1] - trial.time[i];
        s = model.step(theta, &s, trial.force[i], g_pred, dt)?;
        if !s.iter().all(|v| v.is_finite()) {
            return Err(PredictError::Data {
                trial: trial.trial,
                row: i + 1,
                message: format!("the prediction is not finite (the parameters make the step of {dt} s unstable)"),
            });
        }
        let m = &trial.state[i + 1];
        out.poses.push([s[0], s[1], s[2]]);
        out.position_error.push((s[0] - m[0]).hypot(s[1] - m[1]));
        out.heading_error.push(wrap_angle(s[2] - m[2]));
        if let Some(e) = every {
            // a relative tolerance keeps a log at exactly 1/e rows per window on schedule
            if trial.time[i + 1] - last_reset >= e * (1.0 - 1e-9) {
                s = *m;
                last_reset = trial.time[i + 1];
                out.resets.push(i + 1);
            }
        }
    }
    Ok(out)
}

/// Predict every trial: an open-loop rollout and, if `options.feedback_every` is set and positive, a
/// rollout with feedback resets. `theta` holds all parameters in the layout's order (physical units;
/// the noise scales are not used).
pub fn predict(
    model: &CompiledModel,
    theta: &[f64],
    trials: &[PreparedTrial],
    options: &PredictOptions,
) -> Result<Prediction> {
    if let Some(e) = options.feedback_every {
        if !(e.is_finite() && e >= 0.0) {
            return Err(PredictError::Settings(format!(
                "feedback interval must be a finite number of seconds >= 0, got {e}"
            )));
        }
    }
    if trials.is_empty() {
        return Err(PredictError::Settings("no trials to predict".into()));
    }
    if theta.len() != model.layout().len() {
        return Err(ModelError::Dimension {
            what: "parameter vector".into(),
            expected: model.layout().len(),
            got: theta.len(),
        }
        .into());
    }
    if let Some(k) = theta.iter().position(|v| !v.is_finite()) {
        return Err(PredictError::Settings(format!(
            "parameter `{}` = {} is not finite",
            model.layout().names()[k],
            theta[k]
        )));
    }
    let options = PredictOptions {
        feedback_every: options.feedback_every.filter(|&e| e > 0.0),
    };
    let trials = trials
        .iter()
        .map(|t| {
            let open_loop = rollout(model, theta, t, None)?;
            let feedback = match options.feedback_every {
                Some(e) => Some(rollout(model, theta, t, Some(e))?),
                None => None,
            };
            Ok(TrialPrediction {
                trial: t.trial,
                duration: t.time[t.len() - 1] - t.time[0],
                open_loop,
                feedback,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Prediction { trials, options })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::describe::ObjectDesc;
    use crate::model::{compile, CompileOptions};

    fn stool() -> CompiledModel {
        let yaml = "name: stool\nfootprint: {box: [0.4, 0.4]}\nmodel: {family: quasi_static}\nlegs:\n  - {name: a, at: [0.15, 0.0], diameter: 0.03, contact: foot}\n";
        compile(
            &ObjectDesc::from_yaml_str(yaml, "stool.yaml").unwrap(),
            &CompileOptions::default(),
        )
        .unwrap()
    }

    fn trial(n: usize) -> PreparedTrial {
        PreparedTrial {
            trial: 3,
            time: (0..n).map(|i| [0.0, 0.1, 0.2, 0.3, 0.4, 0.5][i]).collect(),
            state: (0..n)
                .map(|i| [0.01 * i as f64, 0.0, 0.02 * i as f64, 0.1, 0.0, 0.2])
                .collect(),
            force: vec![[1.0, 0.5]; n],
            grasp: (0..n).map(|i| [0.01 * i as f64 + 0.15, 0.0]).collect(),
        }
    }

    const THETA: [f64; 7] = [0.01, 0.0, 20.0, 40.0, 3.0, 0.0, 0.0];

    #[test]
    fn resets_follow_the_schedule_and_split_the_path() {
        let model = stool();
        let t = trial(5);
        let r = rollout(&model, &THETA, &t, Some(0.2)).unwrap();
        assert_eq!(r.resets, vec![2, 4]);
        assert_eq!((r.poses.len(), r.position_error.len()), (5, 4));
        let open = rollout(&model, &THETA, &t, None).unwrap();
        assert!(open.resets.is_empty());
        assert_eq!(r.position_error[..2], open.position_error[..2]);
        assert_ne!(r.position_error[2], open.position_error[2]);
        let segs = r.segments(&t.state);
        assert_eq!(segs.len(), 2, "the window that starts at the last row has no step");
        assert_eq!(segs[1][0], [t.state[2][0], t.state[2][1]]);
        assert_eq!(segs.iter().map(Vec::len).collect::<Vec<_>>(), vec![3, 3]);
        assert_eq!(open.segments(&t.state).len(), 1);
    }

    #[test]
    fn bad_trials_and_settings_are_errors() {
        let model = stool();
        let opts = PredictOptions::default();
        let e = predict(&model, &THETA, &[trial(1)], &opts).unwrap_err().to_string();
        assert!(e.contains("trial 3") && e.contains("at least 2"), "{e}");
        let mut t = trial(4);
        t.force[2][1] = f64::NAN;
        let e = predict(&model, &THETA, &[t], &opts).unwrap_err().to_string();
        assert!(e.contains("row 2") && e.contains("not finite"), "{e}");
        let mut t = trial(4);
        t.time[2] = t.time[1];
        assert!(predict(&model, &THETA, &[t], &opts).is_err());
        let nan = PredictOptions {
            feedback_every: Some(f64::NAN),
        };
        assert!(predict(&model, &THETA, &[trial(4)], &nan).is_err());
        assert!(predict(&model, &THETA[..5], &[trial(4)], &opts).is_err());
        let mut theta = THETA;
        theta[2] = f64::INFINITY;
        let e = predict(&model, &theta, &[trial(4)], &opts).unwrap_err().to_string();
        assert!(e.contains("mu_x"), "{e}");
        assert!(predict(&model, &THETA, &[], &opts).is_err());
    }

    #[test]
    fn wrap_angle_is_in_range_and_keeps_small_angles() {
        for a in [-10.0, -PI, -3.0, -0.1, 0.0, 0.2, PI, 3.5, 7.0, 100.0] {
            let w = wrap_angle(a);
            assert!((-PI..=PI).contains(&w), "{a} -> {w}");
            let turns = (a - w) / (2.0 * PI);
            assert!((turns - turns.round()).abs() < 1e-9, "{a} -> {w}");
        }
        assert_eq!(wrap_angle(0.3), 0.3);
        assert!((wrap_angle(2.0 * PI - 0.1) + 0.1).abs() < 1e-12);
    }
}

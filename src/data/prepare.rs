//! Trial-log preparation: from logged rows to the model's inputs ([`PreparedTrial`]), following the
//! conventions of the real PAM walker data (`data/SOURCE.md`):
//!
//! - grasp point `g = (robot_x, robot_y) + grasp_offset * (cos robot_phi, sin robot_phi)`;
//! - force on the object `u = force_sign * force_scale * f * (cos robot_phi, sin robot_phi)`, where `f` is
//!   the load-cell reading, optionally low-pass filtered per trial with a zero-phase Butterworth filter;
//! - object heading unwrapped (`numpy.unwrap` semantics), and the logged heading rates that are artefacts
//!   of differencing across a wrap replaced by the difference of the unwrapped heading.

use super::error::{LogError, Result};
use super::filter;
use super::log::{LogRow, Trial, TrialLog};
use super::prepared::PreparedTrial;
use crate::describe::{ObjectDesc, RobotDesc};

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

/// A zero-phase Butterworth low-pass filter of the force reading. In YAML (learning settings):
/// `{order: 6, cutoff_hz: 1.0}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LowPass {
    /// Filter order (the authors: 6).
    pub order: usize,
    /// Cut-off frequency (Hz; the authors: 1.0).
    pub cutoff_hz: f64,
}

impl LowPass {
    /// The authors' filter: 6th order, 1 Hz cut-off.
    pub fn authors() -> Self {
        Self {
            order: 6,
            cutoff_hz: 1.0,
        }
    }
}

impl Default for LowPass {
    /// [`LowPass::authors`].
    fn default() -> Self {
        Self::authors()
    }
}

/// How to prepare trials. Build with [`PrepareOptions::default`], [`PrepareOptions::authors`] or
/// [`PrepareOptions::from_robot`], then adjust with the chainable setters of the same names as the fields.
///
/// ```
/// use pamkit::data::{LowPass, PrepareOptions};
/// let opts = PrepareOptions::default().grasp_offset(0.30).lowpass(Some(LowPass { order: 4, cutoff_hz: 2.0 }));
/// assert_eq!(opts.grasp_offset, 0.30);
/// assert_eq!(opts.force_sign, -1.0);
/// ```
///
/// The options (de)serialise with serde, so learning settings can hold them; missing keys take the
/// defaults, unknown keys are an error:
///
/// ```
/// use pamkit::data::PrepareOptions;
/// let opts: PrepareOptions = serde_yaml::from_str("lowpass: {order: 6, cutoff_hz: 1.0}\ngrasp_offset: 0.3").unwrap();
/// assert_eq!(opts, PrepareOptions::authors().grasp_offset(0.3));
/// assert!(serde_yaml::from_str::<PrepareOptions>("grasp_ofset: 0.3").is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PrepareOptions {
    /// Base centre to grasp point along the robot heading (m). Default 0.26 (the PAM robot; normally the
    /// robot file's `gripper.offset`).
    pub grasp_offset: f64,
    /// Load-cell units to force units. Default 1.0 (normally the robot file's `force_sensor.scale`).
    pub force_scale: f64,
    /// Sign of the force on the object relative to the reading along the robot heading:
    /// `u = force_sign * force_scale * force * (cos robot_phi, sin robot_phi)`. Default -1.0, the real
    /// data's convention (a positive reading pulls the object toward the robot, against its heading).
    /// Must be -1 or 1.
    pub force_sign: f64,
    /// Zero-phase low-pass of the force reading, per trial, designed for the trial's median sampling rate.
    /// Default `None` (unfiltered); [`PrepareOptions::authors`] turns on the authors' filter.
    pub lowpass: Option<LowPass>,
    /// Unwrap the object heading across +-pi (`numpy.unwrap`). Default true. When false the heading is
    /// kept as logged (the heading rate is still repaired if `recompute_phidot_at_wraps`).
    pub unwrap_heading: bool,
    /// Replace the logged heading rate of a row whose step from the previous row wraps at +-pi by the
    /// difference of the unwrapped heading over that step (the logged rates are backward differences, so
    /// the row after the wrap holds an artefact of about `2 pi / dt`). Applied to `object_phidot` and, in
    /// [`clean_trial`], to `robot_phidot`. Default true.
    pub recompute_phidot_at_wraps: bool,
    /// Drop the rows at rest at the start of each trial, keeping the last one before the object moves.
    /// A trial in which the object never moves is kept whole. Trimming happens after the low-pass, so the
    /// filter sees the whole trial. Default false.
    pub drop_rest_rows: bool,
    /// Object speed (m/s) up to which a row counts as at rest. Default 1e-3.
    pub rest_speed: f64,
    /// Object heading rate (rad/s) up to which a row counts as at rest. Default 1e-3.
    pub rest_rate: f64,
    /// Keep every `decimate`-th row of each trial (after the low-pass and the rest trimming) and
    /// recompute the object velocities of the kept rows as backward differences of the poses over the
    /// new step (the logged velocities' own convention, at the lower rate; the first kept row keeps its
    /// logged velocity). Finite differences of motion-capture poses over one ~0.1 s step are noisy, and
    /// that noise appears with opposite signs in a row's velocity and in its velocity change, which
    /// biases the learned friction up and the mass down (errors in variables); a longer step shrinks the
    /// velocity noise and grows the signal. Default 1 (every row, velocities as logged). Must be >= 1.
    pub decimate: usize,
}

impl Default for PrepareOptions {
    fn default() -> Self {
        Self {
            grasp_offset: 0.26,
            force_scale: 1.0,
            force_sign: -1.0,
            lowpass: None,
            unwrap_heading: true,
            recompute_phidot_at_wraps: true,
            drop_rest_rows: false,
            rest_speed: 1e-3,
            rest_rate: 1e-3,
            decimate: 1,
        }
    }
}

impl PrepareOptions {
    /// The authors' pipeline: the defaults plus their 6th-order 1 Hz zero-phase Butterworth filter.
    pub fn authors() -> Self {
        Self::default().lowpass(Some(LowPass::authors()))
    }

    /// The defaults with the grasp offset and force scale of a robot file (`gripper.offset`,
    /// `force_sensor.scale`; its load cell measures along the heading).
    pub fn from_robot(robot: &RobotDesc) -> Self {
        Self::default()
            .grasp_offset(robot.file.gripper.offset)
            .force_scale(robot.file.force_sensor.scale)
    }

    /// Set [`PrepareOptions::grasp_offset`].
    pub fn grasp_offset(mut self, metres: f64) -> Self {
        self.grasp_offset = metres;
        self
    }

    /// Set [`PrepareOptions::force_scale`].
    pub fn force_scale(mut self, scale: f64) -> Self {
        self.force_scale = scale;
        self
    }

    /// Set [`PrepareOptions::force_sign`].
    pub fn force_sign(mut self, sign: f64) -> Self {
        self.force_sign = sign;
        self
    }

    /// Set [`PrepareOptions::lowpass`].
    pub fn lowpass(mut self, lowpass: Option<LowPass>) -> Self {
        self.lowpass = lowpass;
        self
    }

    /// Set [`PrepareOptions::unwrap_heading`].
    pub fn unwrap_heading(mut self, on: bool) -> Self {
        self.unwrap_heading = on;
        self
    }

    /// Set [`PrepareOptions::recompute_phidot_at_wraps`].
    pub fn recompute_phidot_at_wraps(mut self, on: bool) -> Self {
        self.recompute_phidot_at_wraps = on;
        self
    }

    /// Set [`PrepareOptions::drop_rest_rows`].
    pub fn drop_rest_rows(mut self, on: bool) -> Self {
        self.drop_rest_rows = on;
        self
    }

    /// Set [`PrepareOptions::rest_speed`] and [`PrepareOptions::rest_rate`].
    pub fn rest_thresholds(mut self, speed: f64, rate: f64) -> Self {
        self.rest_speed = speed;
        self.rest_rate = rate;
        self
    }

    /// Apply an object file's `learning:` block (today: `decimate`); keys it leaves out keep their value.
    pub fn for_learning(self, object: &ObjectDesc) -> Self {
        match object.file.learning.and_then(|l| l.decimate) {
            Some(k) => self.decimate(k),
            None => self,
        }
    }

    /// Set [`PrepareOptions::decimate`].
    pub fn decimate(mut self, every: usize) -> Self {
        self.decimate = every;
        self
    }

    /// Check the options; `trial` names the trial in the error.
    fn check(&self, trial: usize) -> Result<()> {
        let bad = |message: String| Err(LogError::Prepare { trial, message });
        if !self.grasp_offset.is_finite() {
            return bad(format!(
                "grasp offset {} is not a finite number of metres",
                self.grasp_offset
            ));
        }
        if !self.force_scale.is_finite() {
            return bad(format!("force scale {} is not finite", self.force_scale));
        }
        if self.decimate == 0 {
            return bad("decimate 0: keep every row with 1, every k-th with k >= 2".into());
        }
        if self.force_sign != 1.0 && self.force_sign != -1.0 {
            return bad(format!("force sign {} must be -1 or 1", self.force_sign));
        }
        if !(self.rest_speed.is_finite()
            && self.rest_speed >= 0.0
            && self.rest_rate.is_finite()
            && self.rest_rate >= 0.0)
        {
            return bad(format!(
                "rest thresholds {} m/s and {} rad/s must be finite and non-negative",
                self.rest_speed, self.rest_rate
            ));
        }
        Ok(())
    }
}

/// Unwrap angles as `numpy.unwrap(p)` (period 2 pi, discontinuity pi): each step is replaced by its
/// representative in `[-pi, pi)` (`pi` for a step of exactly `+pi` or more mapping to `-pi`) when its
/// magnitude is at least pi.
pub fn unwrap(p: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(p.len());
    let Some(&first) = p.first() else {
        return out;
    };
    out.push(first);
    let mut correction = 0.0;
    for w in p.windows(2) {
        let dd = w[1] - w[0];
        let mut ddmod = (dd + PI).rem_euclid(2.0 * PI) - PI;
        if ddmod == -PI && dd > 0.0 {
            ddmod = PI;
        }
        if dd.abs() >= PI {
            correction += ddmod - dd;
        }
        out.push(w[1] + correction);
    }
    out
}

/// Rows `i >= 1` whose step from row `i - 1` wraps (`|phi[i] - phi[i-1]| >= pi`).
fn wraps(p: &[f64]) -> impl Iterator<Item = usize> + '_ {
    p.windows(2)
        .enumerate()
        .filter(|(_, w)| (w[1] - w[0]).abs() >= PI)
        .map(|(i, _)| i + 1)
}

/// Heading rates with the entries after each wrap replaced by the unwrapped backward difference.
fn repaired_rates(trial: &Trial, phi: &[f64], unwrapped: &[f64], rate: impl Fn(usize) -> f64) -> Vec<f64> {
    let mut out: Vec<f64> = (0..phi.len()).map(rate).collect();
    for i in wraps(phi) {
        out[i] = (unwrapped[i] - unwrapped[i - 1]) / (trial.rows[i].time - trial.rows[i - 1].time);
    }
    out
}

/// The trial with headings unwrapped and heading rates repaired at wraps (both the robot's and the
/// object's), as the options ask; everything else as logged. This is the cleaned log a user may want to
/// inspect or save; [`prepare_trial`] applies the same rules to the object.
pub fn clean_trial(trial: &Trial, opts: &PrepareOptions) -> Trial {
    let mut out = trial.clone();
    for robot in [true, false] {
        let pose = |r: &LogRow| if robot { r.robot } else { r.object };
        let phi: Vec<f64> = trial.rows.iter().map(|r| pose(r)[2]).collect();
        let unwrapped = unwrap(&phi);
        let rates = if opts.recompute_phidot_at_wraps {
            repaired_rates(trial, &phi, &unwrapped, |i| pose(&trial.rows[i])[5])
        } else {
            trial.rows.iter().map(|r| pose(r)[5]).collect()
        };
        for (i, row) in out.rows.iter_mut().enumerate() {
            let s = if robot { &mut row.robot } else { &mut row.object };
            if opts.unwrap_heading {
                s[2] = unwrapped[i];
            }
            s[5] = rates[i];
        }
    }
    out
}

/// Prepare one trial for the model: object state (heading unwrapped, rates repaired), force on the object
/// and grasp point per row, world frame; see [`PrepareOptions`] for the conventions and the defaults.
///
/// Errors: unusable options, or a low-pass cut-off not below the trial's Nyquist frequency (half its
/// median sampling rate). A trial with fewer than two rows is not filtered.
pub fn prepare_trial(trial: &Trial, opts: &PrepareOptions) -> Result<PreparedTrial> {
    opts.check(trial.index)?;
    let clean = clean_trial(trial, opts);
    let mut force: Vec<f64> = trial.rows.iter().map(|r| r.force).collect();
    if let (Some(lp), Some(dt)) = (opts.lowpass, trial.median_dt()) {
        let (b, a) = filter::butter_lowpass(lp.order, lp.cutoff_hz, 1.0 / dt).map_err(|m| LogError::Prepare {
            trial: trial.index,
            message: format!("cannot design the low-pass filter for this trial's median time step {dt} s: {m}"),
        })?;
        force = filter::filtfilt(&b, &a, &force);
    }
    let start = if opts.drop_rest_rows {
        let moving = clean.rows.iter().position(|r| {
            let o = r.object;
            o[3].hypot(o[4]) > opts.rest_speed || o[5].abs() > opts.rest_rate
        });
        moving.map_or(0, |k| k.saturating_sub(1))
    } else {
        0
    };
    let n = clean.rows.len() - start;
    let mut out = PreparedTrial {
        trial: trial.index,
        time: Vec::with_capacity(n),
        state: Vec::with_capacity(n),
        force: Vec::with_capacity(n),
        grasp: Vec::with_capacity(n),
    };
    let k = opts.force_sign * opts.force_scale;
    let mut prev: Option<&LogRow> = None;
    for (row, f) in clean.rows.iter().zip(&force).skip(start).step_by(opts.decimate) {
        let (s, c) = row.robot[2].sin_cos();
        let mut state = row.object;
        if let (Some(p), true) = (prev, opts.decimate > 1) {
            let dt = row.time - p.time;
            let d = |j: usize| row.object[j] - p.object[j];
            // The heading step as the nearest turn, whether or not the heading was unwrapped.
            let dphi = (d(2) + PI).rem_euclid(2.0 * PI) - PI;
            state[3] = d(0) / dt;
            state[4] = d(1) / dt;
            state[5] = dphi / dt;
        }
        prev = Some(row);
        out.time.push(row.time);
        out.state.push(state);
        out.force.push([k * f * c, k * f * s]);
        out.grasp.push([
            row.robot[0] + opts.grasp_offset * c,
            row.robot[1] + opts.grasp_offset * s,
        ]);
    }
    Ok(out)
}

/// Prepare every trial of a log ([`prepare_trial`]), in log order.
pub fn prepare(log: &TrialLog, opts: &PrepareOptions) -> Result<Vec<PreparedTrial>> {
    log.trials.iter().map(|t| prepare_trial(t, opts)).collect()
}

impl TrialLog {
    /// Prepare every trial ([`prepare`]).
    pub fn prepare(&self, opts: &PrepareOptions) -> Result<Vec<PreparedTrial>> {
        prepare(self, opts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrap_matches_numpy_on_hand_cases() {
        // numpy.unwrap([3.0, -3.0, -2.9, 3.1, 0.0]) = [3, 3.2831853, 3.3831853, 3.1, 0]
        let u = unwrap(&[3.0, -3.0, -2.9, 3.1, 0.0]);
        let want = [3.0, -3.0 + 2.0 * PI, -2.9 + 2.0 * PI, 3.1, 0.0];
        for (a, b) in u.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{u:?}");
        }
        // A step of exactly pi is not a wrap in numpy's sense only when below pi: |dd| >= pi corrects,
        // and +pi maps to +pi (unchanged).
        assert_eq!(unwrap(&[0.0, PI]), vec![0.0, PI]);
        assert_eq!(unwrap(&[]), Vec::<f64>::new());
        // Several turns in one step.
        let u = unwrap(&[0.0, 0.1 + 6.0 * PI]);
        assert!((u[1] - 0.1).abs() < 1e-12);
    }

    fn row(t: f64, robot_phi: f64, object_phi: f64, object_phidot: f64, force: f64) -> LogRow {
        LogRow {
            time: t,
            robot: [1.0, 2.0, robot_phi, 0.0, 0.0, 0.0],
            object: [3.0, 4.0, object_phi, 0.5, 0.0, object_phidot],
            force,
        }
    }

    #[test]
    fn wrap_rates_are_repaired_and_heading_unwrapped() {
        let trial = Trial {
            index: 7,
            rows: vec![
                row(0.0, 0.0, 3.10, 0.2, 1.0),
                row(0.1, 0.0, -3.12, -62.2, 1.0),
                row(0.3, 0.0, -3.10, 0.1, 1.0),
            ],
        };
        let p = prepare_trial(&trial, &PrepareOptions::default()).unwrap();
        let th: Vec<f64> = p.state.iter().map(|s| s[2]).collect();
        assert!((th[1] - (-3.12 + 2.0 * PI)).abs() < 1e-12);
        let want = (-3.12 + 2.0 * PI - 3.10) / 0.1;
        assert!((p.state[1][5] - want).abs() < 1e-9, "{}", p.state[1][5]);
        assert_eq!(p.state[0][5], 0.2);
        assert_eq!(p.state[2][5], 0.1);
        let raw = prepare_trial(&trial, &PrepareOptions::default().recompute_phidot_at_wraps(false)).unwrap();
        assert_eq!(raw.state[1][5], -62.2);
        let wrapped = prepare_trial(&trial, &PrepareOptions::default().unwrap_heading(false)).unwrap();
        assert_eq!(wrapped.state[1][2], -3.12);
        assert!((wrapped.state[1][5] - want).abs() < 1e-9);
    }

    #[test]
    fn force_and_grasp_follow_the_heading() {
        let trial = Trial {
            index: 0,
            rows: vec![row(0.0, PI / 2.0, 0.0, 0.0, 2.0)],
        };
        let p = prepare_trial(&trial, &PrepareOptions::default().force_scale(3.0).grasp_offset(0.5)).unwrap();
        assert!(p.force[0][0].abs() < 1e-12 && (p.force[0][1] + 6.0).abs() < 1e-12);
        assert!((p.grasp[0][0] - 1.0).abs() < 1e-12 && (p.grasp[0][1] - 2.5).abs() < 1e-12);
        let p = prepare_trial(&trial, &PrepareOptions::default().force_sign(1.0)).unwrap();
        assert!((p.force[0][1] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn rest_rows_are_trimmed_only_when_asked() {
        let mut rows: Vec<LogRow> = (0..5).map(|i| row(i as f64 * 0.1, 0.0, 0.0, 0.0, 0.0)).collect();
        for r in &mut rows[..3] {
            r.object[3] = 1e-9;
        }
        let trial = Trial { index: 1, rows };
        assert_eq!(prepare_trial(&trial, &PrepareOptions::default()).unwrap().len(), 5);
        let p = prepare_trial(&trial, &PrepareOptions::default().drop_rest_rows(true)).unwrap();
        assert_eq!(p.time, vec![0.2, 0.30000000000000004, 0.4]);
        let still = Trial {
            index: 2,
            rows: trial.rows[..3].to_vec(),
        };
        assert_eq!(
            prepare_trial(&still, &PrepareOptions::default().drop_rest_rows(true))
                .unwrap()
                .len(),
            3
        );
    }

    #[test]
    fn decimation_keeps_every_kth_row_and_differences_the_poses_over_the_new_step() {
        // Poses on a known path with a wrap of the heading between rows 1 and 2; logged rates are junk.
        let rows: Vec<LogRow> = (0..9)
            .map(|i| {
                let t = 0.1 * i as f64 + if i % 2 == 1 { 0.01 } else { 0.0 };
                let mut r = row(t, 0.3, 0.0, 99.0, i as f64);
                r.object[0] = 2.0 * t * t;
                r.object[1] = -t;
                r.object[2] = (3.0 + 0.1 * i as f64 + PI).rem_euclid(2.0 * PI) - PI;
                r.object[3] = 99.0;
                r
            })
            .collect();
        let trial = Trial { index: 3, rows };
        let every = prepare_trial(&trial, &PrepareOptions::default()).unwrap();
        let p = prepare_trial(&trial, &PrepareOptions::default().decimate(3)).unwrap();
        assert_eq!(p.len(), 3);
        for (j, i) in [0usize, 3, 6].into_iter().enumerate() {
            assert_eq!(p.time[j], every.time[i]);
            assert_eq!(p.force[j], every.force[i]);
            assert_eq!(p.grasp[j], every.grasp[i]);
            assert_eq!(p.state[j][..3], every.state[i][..3]);
        }
        // The first kept row keeps its logged velocity; the others difference the poses over 3 rows.
        assert_eq!(p.state[0][3..], every.state[0][3..]);
        for j in 1..3 {
            let (a, b) = (&trial.rows[3 * (j - 1)], &trial.rows[3 * j]);
            let dt = b.time - a.time;
            assert!((p.state[j][3] - (b.object[0] - a.object[0]) / dt).abs() < 1e-12);
            assert!((p.state[j][4] + 1.0).abs() < 1e-12);
            assert!(
                (p.state[j][5] - 0.3 / dt).abs() < 1e-9,
                "{} across the wrap",
                p.state[j][5]
            );
        }
        // The same across the wrap when the heading is kept as logged.
        let raw = prepare_trial(&trial, &PrepareOptions::default().decimate(3).unwrap_heading(false)).unwrap();
        for j in 1..3 {
            assert!((raw.state[j][5] - p.state[j][5]).abs() < 1e-9);
        }
        // decimate 1 is the identity, 0 an error naming the trial.
        assert_eq!(
            prepare_trial(&trial, &PrepareOptions::default().decimate(1)).unwrap(),
            every
        );
        let e = prepare_trial(&trial, &PrepareOptions::default().decimate(0)).unwrap_err();
        assert!(e.to_string().starts_with("trial 3: decimate 0"), "{e}");
    }

    #[test]
    fn bad_options_are_refused_naming_the_trial() {
        let trial = Trial {
            index: 4,
            rows: vec![row(0.0, 0.0, 0.0, 0.0, 1.0), row(0.1, 0.0, 0.0, 0.0, 1.0)],
        };
        for opts in [
            PrepareOptions::default().grasp_offset(f64::NAN),
            PrepareOptions::default().force_scale(f64::INFINITY),
            PrepareOptions::default().force_sign(0.5),
            PrepareOptions::default().rest_thresholds(-1.0, 0.0),
            // 10 Hz sampling: a 6 Hz cut-off is above Nyquist.
            PrepareOptions::default().lowpass(Some(LowPass {
                order: 6,
                cutoff_hz: 6.0,
            })),
        ] {
            let e = prepare_trial(&trial, &opts).unwrap_err();
            assert!(matches!(e, LogError::Prepare { trial: 4, .. }), "{e}");
            assert!(e.to_string().starts_with("trial 4: "), "{e}");
        }
    }
}

//! The exact one-step simulator (explicit Euler, MODEL.md) and the trial simulator that reproduces
//! the paper's data collection, with its truth-file format.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::Path;

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use super::family::DynFamily;
use super::linearize::grasp_world;
use super::{CompiledModel, ModelError, Result};
use crate::data::{LogRow, PreparedTrial, Trial, TrialLog};
use crate::describe::{ObjectDesc, ParamRole, RobotDesc};

/// One explicit-Euler step of `family`: `p+ = p + dt v`, `theta+ = theta + dt thetadot`, velocity
/// from [`super::Family::next_velocity`]. `theta` holds at least the dynamics parameters (extra
/// entries, such as the noise scales, are ignored).
pub fn step_with(
    family: &dyn DynFamily,
    theta: &[f64],
    s: &[f64; 6],
    force: [f64; 2],
    grasp: [f64; 2],
    dt: f64,
) -> Result<[f64; 6]> {
    let nd = family.n_dyn();
    if theta.len() < nd {
        return Err(ModelError::Dimension {
            what: format!("parameter vector of `{}`", family.name()),
            expected: nd,
            got: theta.len(),
        });
    }
    Ok(step_unchecked(family, &theta[..nd], s, force, grasp, dt))
}

pub(crate) fn step_unchecked(
    family: &dyn DynFamily,
    theta: &[f64],
    s: &[f64; 6],
    force: [f64; 2],
    grasp: [f64; 2],
    dt: f64,
) -> [f64; 6] {
    let v = family.next_velocity_f64(theta, s, &force, &grasp, dt);
    [s[0] + dt * s[3], s[1] + dt * s[4], s[2] + dt * s[5], v[0], v[1], v[2]]
}

/// Measurement noise of simulated trials (standard deviations).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TruthNoise {
    /// Motion-capture position noise (m), per axis, on object and robot positions.
    #[serde(default = "default_pose_sd")]
    pub pose: f64,
    /// Motion-capture heading noise (rad), on object and robot headings.
    #[serde(default = "default_heading_sd")]
    pub heading: f64,
    /// Load-cell noise (sensor units).
    #[serde(default = "default_force_sd")]
    pub force: f64,
}

fn default_pose_sd() -> f64 {
    1e-4
}
fn default_heading_sd() -> f64 {
    5e-4
}
fn default_force_sd() -> f64 {
    0.2
}

impl Default for TruthNoise {
    fn default() -> Self {
        Self {
            pose: default_pose_sd(),
            heading: default_heading_sd(),
            force: default_force_sd(),
        }
    }
}

impl TruthNoise {
    /// No measurement noise at all.
    pub const ZERO: TruthNoise = TruthNoise {
        pose: 0.0,
        heading: 0.0,
        force: 0.0,
    };
}

/// A truth file (`objects/<name>.truth.yaml`): the true parameters of a simulated object.
///
/// ```yaml
/// params:            # the object's parameter names (as under `priors:`), physical units
///   mass: 6.0
///   inertia: 0.8
///   ...              # every parameter that is not fixed in the object file
///   noise_v: 0.0     # optional: process noise sd added to each linear velocity update (m/s)
///   noise_w: 0.0     # optional: process noise sd added to each angular velocity update (rad/s)
/// noise:             # optional measurement noise, each key optional
///   pose: 0.0001     # motion-capture position sd (m); default 1e-4
///   heading: 0.0005  # motion-capture heading sd (rad); default 5e-4
///   force: 0.2       # load-cell sd (sensor units); default 0.2
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Truth {
    /// Parameter values by name.
    pub params: BTreeMap<String, f64>,
    /// Measurement noise.
    #[serde(default)]
    pub noise: TruthNoise,
}

impl Truth {
    /// Parse a truth file's text; `path` names it in errors.
    pub fn from_yaml_str(text: &str, path: impl AsRef<Path>) -> Result<Self> {
        // the description files' parser: errors name the line and key, and quote no long value
        let t: Truth = crate::describe::yaml::parse(path.as_ref(), text).map_err(|e| ModelError::Truth {
            file: path.as_ref().to_path_buf(),
            message: match e {
                crate::describe::DescribeError::Syntax { at, message, .. } => format!("{at}: {message}"),
                other => other.to_string(),
            },
        })?;
        for (k, v) in [
            ("noise.pose", t.noise.pose),
            ("noise.heading", t.noise.heading),
            ("noise.force", t.noise.force),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(ModelError::Truth {
                    file: path.as_ref().to_path_buf(),
                    message: format!("`{k}` must be a finite number >= 0, got {v}"),
                });
            }
        }
        Ok(t)
    }

    /// Read a truth file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Truth {
            file: path.to_path_buf(),
            message: format!("cannot read: {e}"),
        })?;
        Self::from_yaml_str(&text, path)
    }

    /// The true parameter vector for `model` (noise scales default to 0: no process noise).
    pub fn theta(&self, model: &CompiledModel, file: &Path) -> Result<Vec<f64>> {
        let mut map = self.params.clone();
        for k in ["noise_v", "noise_w"] {
            map.entry(k.to_string()).or_insert(0.0);
        }
        let theta = model.theta_from_map(&map).map_err(|e| ModelError::Truth {
            file: file.to_path_buf(),
            message: e.to_string(),
        })?;
        for (s, v) in model.layout().slots().iter().zip(&theta) {
            let noise = matches!(s.info.role, ParamRole::NoiseV | ParamRole::NoiseW);
            let (lo, hi) = s.info.limits(([f64::NEG_INFINITY; 2], [f64::INFINITY; 2]));
            let ok = if noise { *v >= 0.0 } else { *v >= lo && *v <= hi };
            if !ok {
                return Err(ModelError::Truth {
                    file: file.to_path_buf(),
                    message: format!(
                        "`params.{}` = {v} is outside its physical range [{lo}, {hi}]",
                        s.info.name
                    ),
                });
            }
        }
        Ok(theta)
    }
}

/// Settings of [`simulate_trials`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Number of trials.
    pub trials: usize,
    /// Log rate (Hz); the truth is integrated at this rate.
    pub rate_hz: f64,
    /// Random seed.
    pub seed: u64,
    /// Trial duration range (s).
    pub duration: (f64, f64),
    /// Peak force range, as fractions of the robot's `limits.max_force`.
    pub peak_fraction: (f64, f64),
    /// Time at rest at the start of each trial (s).
    pub rest: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            trials: 39,
            rate_hz: 1200.0,
            seed: 0,
            duration: (5.0, 7.0),
            peak_fraction: (0.1, 0.3),
            rest: 0.25,
        }
    }
}

/// What one simulated trial did.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialPlan {
    /// The grasped leg.
    pub leg: String,
    /// Direction index `0..8`: the force points `k * 45` degrees from the object's initial heading.
    pub direction: usize,
    /// Whether the robot pushed (`false`: pulled).
    pub push: bool,
    /// Duration (s).
    pub duration: f64,
}

/// The output of [`simulate_trials`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedTrials {
    /// The log, in the trial-log format.
    pub log: TrialLog,
    /// The same rows prepared for the model (grasp `robot + offset * heading`, force
    /// `-force * heading`, heading unwrapped, no filtering).
    pub prepared: Vec<PreparedTrial>,
    /// What each trial did.
    pub plans: Vec<TrialPlan>,
}

fn wrap(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w <= -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

/// The most rows [`simulate_trials`] writes (the trials' longest durations times the rate): ten
/// million (about 1.1 GB in memory at 14 numbers a row), thirty times the paper-sized log of 39 trials at
/// 1.2 kHz.
pub const MAX_SIMULATED_ROWS: usize = 10_000_000;

/// Simulate the paper's data collection: each trial grasps a graspable leg and pushes or pulls
/// along one of 8 equally spaced directions (fixed in the world, `k * 45` degrees from the object's
/// initial heading) with a smooth force `F sin^2` profile within `limits.max_force`, integrated with
/// `model`'s `step` at the log rate. Legs cycle fastest, then directions, so `legs * 8` trials cover
/// every pair. The robot faces the leg (grasp = robot + offset * heading); push or pull is chosen to
/// keep the robot outside the object. Poses get motion-capture noise, velocities are forward
/// differences of the noisy poses (so row `i`'s pose plus `dt` times its velocity is row `i + 1`'s
/// pose), the load cell gets noise.
pub fn simulate_trials(
    model: &CompiledModel,
    object: &ObjectDesc,
    robot: &RobotDesc,
    truth: &Truth,
    truth_file: &Path,
    opts: &SimOptions,
) -> Result<SimulatedTrials> {
    let theta = truth.theta(model, truth_file)?;
    if !(opts.rate_hz > 0.0 && opts.rate_hz.is_finite()) {
        return Err(ModelError::Sim(format!(
            "rate must be positive, got {} Hz",
            opts.rate_hz
        )));
    }
    if opts.trials == 0 {
        return Err(ModelError::Sim("at least one trial is needed".into()));
    }
    if !(opts.rest >= 0.0 && opts.duration.0 > opts.rest && opts.duration.0 <= opts.duration.1) {
        return Err(ModelError::Sim(format!(
            "duration range {:?} s must be ordered and longer than the rest time {} s",
            opts.duration, opts.rest
        )));
    }
    // every row is held in memory: refuse a log that would not fit long before the allocator does
    let rows = opts.trials as f64 * opts.duration.1 * opts.rate_hz;
    if rows > MAX_SIMULATED_ROWS as f64 {
        return Err(ModelError::Sim(format!(
            "{} trials of up to {} s at {} Hz would be about {rows:.3e} rows, more than the {MAX_SIMULATED_ROWS} \
             a simulated log may have: lower the rate or the number of trials",
            opts.trials, opts.duration.1, opts.rate_hz
        )));
    }
    let (lo, hi) = opts.peak_fraction;
    if !(lo >= 0.0 && lo <= hi && hi <= 1.0) {
        return Err(ModelError::Sim(format!(
            "peak force fractions ({lo}, {hi}) must satisfy 0 <= low <= high <= 1 (of limits.max_force)"
        )));
    }
    let legs: Vec<_> = object.legs.iter().filter(|l| robot.can_grasp(l)).collect();
    if legs.is_empty() {
        let [lo, hi] = robot.file.gripper.leg_diameter;
        return Err(ModelError::Sim(format!(
            "no leg of `{}` can be grasped: the gripper holds diameters [{lo}, {hi}] m",
            object.name()
        )));
    }
    let offset = robot.file.gripper.offset;
    let max_force = robot.file.limits.max_force;
    let nd = model.family().n_dyn();
    let (nv, nw) = (theta[nd], theta[nd + 1]);
    let noise = truth.noise;
    let dt = 1.0 / opts.rate_hz;
    let mut rng = StdRng::seed_from_u64(opts.seed);
    let gauss = |rng: &mut StdRng, sd: f64| -> f64 {
        if sd == 0.0 {
            0.0
        } else {
            let z: f64 = StandardNormal.sample(rng);
            sd * z
        }
    };
    let mut log = TrialLog::default();
    let mut prepared = Vec::with_capacity(opts.trials);
    let mut plans = Vec::with_capacity(opts.trials);
    for j in 0..opts.trials {
        let leg = legs[j % legs.len()];
        let k = (j / legs.len()) % 8;
        let duration = rng.random_range(opts.duration.0..=opts.duration.1);
        let n = (duration * opts.rate_hz).round() as usize;
        let peak = max_force * rng.random_range(opts.peak_fraction.0..=opts.peak_fraction.1);
        let th0: f64 = rng.random_range(-PI..PI);
        let mut s = [
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            th0,
            0.0,
            0.0,
            0.0,
        ];
        let phi_f = th0 + k as f64 * PI / 4.0;
        let dir = [phi_f.cos(), phi_f.sin()];
        let g0 = grasp_world(&s, leg.at);
        let behind = [g0[0] - offset * dir[0] - s[0], g0[1] - offset * dir[1] - s[1]];
        let ahead = [g0[0] + offset * dir[0] - s[0], g0[1] + offset * dir[1] - s[1]];
        let push = behind[0].hypot(behind[1]) >= ahead[0].hypot(ahead[1]);
        let phi = if push { phi_f } else { phi_f + PI };
        let (cp, sp) = (phi.cos(), phi.sin());
        // truth: n + 1 poses (the last one only closes the forward differences)
        let mut states = Vec::with_capacity(n + 1);
        let mut mags = Vec::with_capacity(n + 1);
        for i in 0..=n {
            let t = i as f64 * dt;
            let f = if t < opts.rest {
                0.0
            } else {
                peak * (PI * (t - opts.rest) / (duration - opts.rest)).sin().powi(2)
            };
            states.push(s);
            mags.push(f);
            let g = grasp_world(&s, leg.at);
            s = step_unchecked(
                model.family().as_ref(),
                &theta[..nd],
                &s,
                [f * dir[0], f * dir[1]],
                g,
                dt,
            );
            s[3] += gauss(&mut rng, nv);
            s[4] += gauss(&mut rng, nv);
            s[5] += gauss(&mut rng, nw);
        }
        // measurements: noisy poses (object, robot), forward-difference velocities
        let obj: Vec<[f64; 3]> = states
            .iter()
            .map(|s| {
                [
                    s[0] + gauss(&mut rng, noise.pose),
                    s[1] + gauss(&mut rng, noise.pose),
                    s[2] + gauss(&mut rng, noise.heading),
                ]
            })
            .collect();
        let rob: Vec<[f64; 3]> = states
            .iter()
            .map(|s| {
                let g = grasp_world(s, leg.at);
                [
                    g[0] - offset * cp + gauss(&mut rng, noise.pose),
                    g[1] - offset * sp + gauss(&mut rng, noise.pose),
                    phi + gauss(&mut rng, noise.heading),
                ]
            })
            .collect();
        let mut rows = Vec::with_capacity(n);
        let mut pt = PreparedTrial {
            trial: j,
            ..Default::default()
        };
        for i in 0..n {
            let fd = |a: &[f64; 3], b: &[f64; 3]| [(b[0] - a[0]) / dt, (b[1] - a[1]) / dt, (b[2] - a[2]) / dt];
            let (vo, vr) = (fd(&obj[i], &obj[i + 1]), fd(&rob[i], &rob[i + 1]));
            let reading = if push { -mags[i] } else { mags[i] } + gauss(&mut rng, noise.force);
            let time = i as f64 * dt;
            rows.push(LogRow {
                time,
                robot: [rob[i][0], rob[i][1], wrap(rob[i][2]), vr[0], vr[1], vr[2]],
                object: [obj[i][0], obj[i][1], wrap(obj[i][2]), vo[0], vo[1], vo[2]],
                force: reading,
            });
            let (c, s) = (rob[i][2].cos(), rob[i][2].sin());
            pt.time.push(time);
            pt.state.push([obj[i][0], obj[i][1], obj[i][2], vo[0], vo[1], vo[2]]);
            pt.force.push([-reading * c, -reading * s]);
            pt.grasp.push([rob[i][0] + offset * c, rob[i][1] + offset * s]);
        }
        log.trials.push(Trial { index: j, rows });
        prepared.push(pt);
        plans.push(TrialPlan {
            leg: leg.name.clone(),
            direction: k,
            push,
            duration,
        });
    }
    Ok(SimulatedTrials { log, prepared, plans })
}

//! The paper's data collection on PAM: each graspable leg, 8 equally spaced directions (fixed in the
//! world, `k * 45` degrees from the object's heading when the trial starts), 5-7 s per trial with a
//! smooth `F sin^2` force profile within `limits.max_force`, legs cycling fastest then directions, as
//! [`crate::model::simulate_trials`] simulates it.
//!
//! A trial: drive to a pose `STANDOFF` behind the grasp pose ([`crate::plan::legs::grasp_pose`]:
//! facing the leg, behind it to push, ahead of it to pull), creep in, grasp, apply the force profile
//! logging every fresh tracker sample (robot and object states, the load cell in sensor units,
//! positive pulls), release and back off. Each finished trial is appended to the log atomically
//! ([`TrialLog::append_trial`]) before the next starts, so an interrupted session keeps every
//! finished trial; a log that already holds trials is resumed at the next trial of the plan.
//! The watchdogs run throughout: any fault stops the base and ends the session.

use std::f64::consts::PI;
use std::path::Path;
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use super::create2::driver::BaseDriver;
use super::error::{Result, RobotError};
use super::session::{Pam, PERIOD};
use crate::data::{LogRow, Trial, TrialLog};
use crate::describe::{Leg, ObjectDesc, RobotDesc};
use crate::plan::legs::grasp_pose;

/// How far behind the grasp pose the approach starts (m): the planner's straight approach into a
/// pre-grasp pose ([`crate::plan::APPROACH`]).
pub const STANDOFF: f64 = crate::plan::APPROACH;

/// Collection settings.
#[derive(Debug, Clone)]
pub struct CollectOptions {
    /// Trial duration range (s).
    pub duration: (f64, f64),
    /// Peak force as fractions of `limits.max_force`.
    pub peak_fraction: (f64, f64),
    /// Rest at the start of each trial (s).
    pub rest: f64,
    /// Trials in all (default: legs x 8).
    pub trials: Option<usize>,
    /// Seed of durations and peaks.
    pub seed: u64,
}

impl Default for CollectOptions {
    fn default() -> Self {
        Self {
            duration: (5.0, 7.0),
            peak_fraction: (0.2, 0.4),
            rest: 0.25,
            trials: None,
            seed: 1,
        }
    }
}

/// One trial of the plan.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSpec {
    /// Index in the log.
    pub index: usize,
    /// The leg's index in the object file.
    pub leg: usize,
    /// Direction `k` (times 45 degrees).
    pub direction: usize,
    /// Duration (s).
    pub duration: f64,
    /// Peak force (N).
    pub peak: f64,
}

/// The whole plan: every trial's leg, direction, duration and peak force.
pub fn plan(
    object: &ObjectDesc,
    pam_can_grasp: impl Fn(&Leg) -> bool,
    max_force: f64,
    opts: &CollectOptions,
) -> Result<Vec<TrialSpec>> {
    let legs: Vec<usize> = (0..object.legs.len())
        .filter(|&i| pam_can_grasp(&object.legs[i]))
        .collect();
    if legs.is_empty() {
        return Err(RobotError::Config {
            key: "gripper.leg_diameter".into(),
            reason: format!("no leg of `{}` can be grasped", object.name()),
        });
    }
    let (lo, hi) = opts.duration;
    if !(lo > opts.rest && lo <= hi && hi.is_finite()) {
        return Err(RobotError::Invalid {
            what: "the trial duration (`CollectOptions::duration`, `--duration`)".into(),
            reason: format!(
                "range {lo}..{hi} s must be ordered and longer than the rest {} s",
                opts.rest
            ),
        });
    }
    let n = opts.trials.unwrap_or(legs.len() * 8);
    let mut rng = StdRng::seed_from_u64(opts.seed);
    Ok((0..n)
        .map(|j| TrialSpec {
            index: j,
            leg: legs[j % legs.len()],
            direction: (j / legs.len()) % 8,
            duration: rng.random_range(lo..=hi),
            peak: max_force * rng.random_range(opts.peak_fraction.0..=opts.peak_fraction.1),
        })
        .collect())
}

fn log_err(e: crate::data::LogError) -> RobotError {
    RobotError::Invalid {
        what: "the trial log to append to".into(),
        reason: e.to_string(),
    }
}

/// What [`prepare`] checked before a device was touched: the trials to run and where the log stands.
#[derive(Debug, Clone, PartialEq)]
pub struct Prepared {
    /// The trials' [`plan`].
    pub plan: Vec<TrialSpec>,
    /// How many of them the log to append to holds already (0 for a new log).
    pub done: usize,
}

/// What can be checked before a device is touched: the trials' [`plan`] for `robot` and the log at
/// `out` to append to (absent, or a trial log). [`collect`] starts with it; call it before connecting
/// to refuse bad options early, then run the collection with [`collect_prepared`].
pub fn prepare(object: &ObjectDesc, robot: &RobotDesc, out: &Path, opts: &CollectOptions) -> Result<Prepared> {
    let plan = plan(object, |l| robot.can_grasp(l), robot.file.limits.max_force, opts)?;
    let done = if out.exists() {
        TrialLog::read(out).map_err(log_err)?.trials.len()
    } else {
        0
    };
    Ok(Prepared { plan, done })
}

/// Run the collection, appending to `out`; `progress` hears of each finished trial. Returns the
/// number of trials in the log at the end.
pub fn collect<D: BaseDriver>(
    pam: &mut Pam<D>,
    object: &ObjectDesc,
    out: &Path,
    opts: &CollectOptions,
    progress: impl FnMut(&TrialSpec, &Trial),
) -> Result<usize> {
    let prepared = prepare(object, pam.robot(), out, opts)?;
    collect_prepared(pam, object, out, opts, prepared, progress)
}

/// [`collect`] from what [`prepare`] found for this object, robot, log and options: runs the trials
/// the log does not hold yet.
pub fn collect_prepared<D: BaseDriver>(
    pam: &mut Pam<D>,
    object: &ObjectDesc,
    out: &Path,
    opts: &CollectOptions,
    prepared: Prepared,
    mut progress: impl FnMut(&TrialSpec, &Trial),
) -> Result<usize> {
    let Prepared { plan, done } = prepared;
    pam.wait_for_poses(Duration::from_secs(10))?;
    let mut count = done;
    for spec in plan.iter().skip(done) {
        let trial = run_trial(pam, &object.legs[spec.leg], spec, opts)?;
        TrialLog::append_trial(out, &trial).map_err(log_err)?;
        count += 1;
        progress(spec, &trial);
    }
    Ok(count)
}

/// Wait (ticking, the base still) until the object is at rest: below 5 mm/s and 0.02 rad/s for
/// `REST_WINDOW` on end.
fn settle<D: BaseDriver>(pam: &mut Pam<D>, timeout: Duration) -> Result<()> {
    const REST_WINDOW: Duration = Duration::from_millis(500);
    let end = Instant::now() + timeout;
    let mut since: Option<Instant> = None;
    loop {
        pam.tick()?;
        pam.hold_still()?;
        let s = pam.object_state()?;
        if s[3].hypot(s[4]) < 0.005 && s[5].abs() < 0.02 {
            let t = *since.get_or_insert_with(Instant::now);
            if t.elapsed() >= REST_WINDOW {
                return Ok(());
            }
        } else {
            since = None;
        }
        if Instant::now() >= end {
            return Err(RobotError::Timeout {
                what: "the object to come to rest".into(),
                waited: timeout,
            });
        }
        std::thread::sleep(PERIOD);
    }
}

fn run_trial<D: BaseDriver>(pam: &mut Pam<D>, leg: &Leg, spec: &TrialSpec, opts: &CollectOptions) -> Result<Trial> {
    let offset = pam.robot().file.gripper.offset;
    settle(pam, Duration::from_secs(20))?;
    // the direction is fixed in the world when the trial starts
    let phi = pam.object_state()?[2] + spec.direction as f64 * PI / 4.0;
    let dir = [phi.cos(), phi.sin()];
    let mut tries = 0;
    loop {
        let s = pam.object_state()?;
        let gp = grasp_pose(&s, leg, offset, dir);
        let pre = [gp[0] - STANDOFF * gp[2].cos(), gp[1] - STANDOFF * gp[2].sin(), gp[2]];
        pam.drive_to(&[], pre, Duration::from_secs(60))?;
        pam.drive_to(&[], gp, Duration::from_secs(20))?;
        match pam.grasp() {
            Ok(()) => break,
            // the leg was not between the fingers (the object moved): back off and approach again
            Err(RobotError::Protocol { .. }) if tries < 3 => {
                tries += 1;
                pam.straight(-STANDOFF, Duration::from_secs(10))?;
            }
            Err(RobotError::Protocol { reason, .. }) => {
                let (p, o) = (pam.robot_pose()?, pam.object_state()?);
                let g = crate::model::grasp_world(&o, leg.at);
                let d = (p[0] + offset * p[2].cos() - g[0]).hypot(p[1] + offset * p[2].sin() - g[1]);
                return Err(RobotError::protocol(
                    "gripper",
                    format!("{reason} after {tries} tries: the gripper is {d:.3} m from leg `{}` (robot {p:?}, object {o:?})", leg.name),
                ));
            }
            Err(e) => return Err(e),
        }
    }
    let t0 = pam.tracker.object().map(|o| o.0.t).unwrap_or(0.0);
    let start = Instant::now();
    let mut rows: Vec<LogRow> = Vec::new();
    let scale = pam.robot().file.force_sensor.scale;
    let robot_body = pam.tracker.map().robot;
    loop {
        pam.tick()?;
        let t = start.elapsed().as_secs_f64();
        if t >= spec.duration {
            break;
        }
        let f = if t < opts.rest {
            0.0
        } else {
            spec.peak * (PI * (t - opts.rest) / (spec.duration - opts.rest)).sin().powi(2)
        };
        pam.force_step(leg, [f * dir[0], f * dir[1]])?;
        if let (Some((o, _)), Some(r)) = (pam.tracker.object(), pam.tracker.state(robot_body)) {
            let time = o.t - t0;
            if rows.last().is_none_or(|l| time > l.time) {
                rows.push(LogRow {
                    time,
                    robot: r,
                    object: pam.object_state()?,
                    force: pam.force() / scale,
                });
            }
        }
        std::thread::sleep(PERIOD);
    }
    pam.hold_still()?;
    pam.release()?;
    pam.straight(-STANDOFF, Duration::from_secs(10))?;
    Ok(Trial {
        index: spec.index,
        rows,
    })
}

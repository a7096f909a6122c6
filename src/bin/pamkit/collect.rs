//! `pamkit collect`: the paper's data collection on PAM (or, with `--emulate`, on emulators with
//! the object moved by its true model), appending each finished trial to the log.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args as ClapArgs;
use pamkit::describe::{ObjectDesc, RobotDesc};
use pamkit::model::{compile, CompileOptions, Truth};
use pamkit::robot::collect::{collect_prepared, prepare, CollectOptions};
use pamkit::robot::emulated::{self, RigSetup};
use pamkit::robot::session::connect;

/// Arguments of `collect`.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The robot file.
    #[arg(long, default_value = "robots/pam.yaml")]
    robot: PathBuf,
    /// The object file.
    #[arg(long)]
    object: PathBuf,
    /// The trial log to append to (created if missing; a log with trials is resumed).
    #[arg(long)]
    out: PathBuf,
    /// Run on emulators: the object moves by its model with the parameters of `--truth`.
    #[arg(long)]
    emulate: bool,
    /// The truth file of the emulated object (with `--emulate`).
    #[arg(long)]
    truth: Option<PathBuf>,
    /// Trials in all (default: graspable legs x 8 directions).
    #[arg(long)]
    trials: Option<usize>,
    /// Trial duration range in seconds, `LOW,HIGH`.
    #[arg(long, default_value = "5,7", value_parser = parse_range)]
    duration: (f64, f64),
    /// Seed of the durations and peak forces.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s.split_once(',').ok_or("expected LOW,HIGH (seconds), e.g. 5,7")?;
    let p = |x: &str| {
        x.trim()
            .parse::<f64>()
            .map_err(|_| format!("`{x}` is not a number of seconds"))
    };
    Ok((p(a)?, p(b)?))
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let robot = RobotDesc::from_path(&args.robot)?;
    let object = ObjectDesc::from_path(&args.object)?;
    let opts = CollectOptions {
        duration: args.duration,
        trials: args.trials,
        seed: args.seed,
        ..CollectOptions::default()
    };
    // what can be checked before a device is touched: the trials' plan and the log to append to
    let prepared = prepare(&object, &robot, &args.out, &opts)?;
    let (_rig, mut pam) = if args.emulate {
        let truth_path = args
            .truth
            .clone()
            .context("--emulate needs --truth FILE (the object's true parameters)")?;
        let truth = Truth::from_path(&truth_path)?;
        let model = compile(&object, &CompileOptions::default())?;
        let theta = truth.theta(&model, &truth_path)?;
        let (rig, pam) = emulated::start(RigSetup {
            robot: robot.clone(),
            object: object.clone(),
            model,
            theta,
            scene: None,
            object_start: [0.0, 0.0, 0.0],
            robot_start: [-1.0, 0.0, 0.0],
            simulated_clock: false,
        })?;
        (Some(rig), pam)
    } else {
        (None, connect(&robot, object.name())?)
    };
    pam.base.watch_ctrl_c()?;
    let out = args.out.clone();
    let result = collect_prepared(&mut pam, &object, &out, &opts, prepared, |spec, trial| {
        crate::out::println(&format!(
            "trial {}: leg {} direction {} x 45 deg, {} rows, {:.1} s -> {}",
            spec.index,
            object.legs[spec.leg].name,
            spec.direction,
            trial.rows.len(),
            trial.rows.last().map(|r| r.time).unwrap_or(0.0),
            out.display()
        ))
    });
    let _ = pam.shutdown();
    let n = result.with_context(|| {
        format!(
            "collection stopped; {} keeps every trial finished before the stop",
            args.out.display()
        )
    })?;
    crate::out::println(&format!("{n} trials in {}", args.out.display()));
    Ok(ExitCode::SUCCESS)
}

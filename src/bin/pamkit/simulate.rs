//! `pamkit simulate-trials`: simulate the paper's data collection and write a trial log.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args as ClapArgs;
use pamkit::describe::{ObjectDesc, RobotDesc};
use pamkit::model::{compile, simulate_trials, CompileOptions, SimOptions, Truth};

/// Arguments of `simulate-trials`.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The object file.
    #[arg(long)]
    object: PathBuf,
    /// The robot file (default: robots/pam.yaml).
    #[arg(long, default_value = "robots/pam.yaml")]
    robot: PathBuf,
    /// The truth file (true parameters and measurement noise).
    #[arg(long)]
    truth: PathBuf,
    /// Number of trials.
    #[arg(long, default_value_t = 39)]
    trials: usize,
    /// Log rate (Hz).
    #[arg(long, default_value_t = 1200.0)]
    rate_hz: f64,
    /// Random seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output CSV.
    #[arg(long)]
    out: PathBuf,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let object = ObjectDesc::from_path(&args.object)?;
    let robot = RobotDesc::from_path(&args.robot)?;
    let truth = Truth::from_path(&args.truth)?;
    let model = compile(&object, &CompileOptions::default())?;
    let opts = SimOptions {
        trials: args.trials,
        rate_hz: args.rate_hz,
        seed: args.seed,
        ..SimOptions::default()
    };
    let sim = simulate_trials(&model, &object, &robot, &truth, &args.truth, &opts)?;
    // SHIM: switch to `sim.log.write(&args.out)` when the data branch's writer is merged.
    pamkit::data::shim_write::write_log(&sim.log, &args.out)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    println!(
        "wrote {} trials, {} rows to {}",
        sim.log.trials.len(),
        sim.log.rows(),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

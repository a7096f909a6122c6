//! The `pamkit` command line: parse, call the library, print. All logic lives in the library.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod bench;
mod bench_planner;
mod check;
mod collect;
mod emulate;
mod learn;
mod miqp;
mod out;
mod predict;
mod run;
mod sim;
mod simulate;

/// pamkit: learn how legged objects move when pushed, and plan pushes and pulls that deliver them.
#[derive(Parser)]
#[command(name = "pamkit", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate object, robot, scene and URDF files and summarise them.
    Check(check::CheckArgs),
    /// Simulate the paper's data collection (pushes and pulls at each graspable leg) into a trial log.
    SimulateTrials(simulate::Args),
    /// Learn an object's dynamic parameters from a trial log (NUTS) and write the posterior.
    Learn(learn::Args),
    /// Predict held-out trials with fixed parameters, open loop and with feedback resets.
    Predict(predict::Args),
    /// Closed-loop simulation of the planner: report.json and one SVG per seed, or a horizon sweep.
    Sim(sim::Args),
    /// Benchmarks (`pamkit bench model`, `pamkit bench planner`).
    Bench(bench::Args),
    /// Collect trials on PAM (or on emulators): each graspable leg, 8 directions, 5-7 s per trial.
    Collect(collect::Args),
    /// Deliver an object to a scene's goal with the planner on PAM (or on emulators).
    Run(run::Args),
    /// Run a device emulator on a pseudo-terminal and print the path to connect to.
    #[command(subcommand)]
    Emulate(emulate::EmulateCommand),
    /// The mixed-integer QP engine: solve MPS files, generate instances.
    Miqp {
        #[command(subcommand)]
        cmd: miqp::MiqpCommand,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check(args) => check::run(args),
        Command::SimulateTrials(a) => simulate::run(a),
        Command::Learn(a) => learn::run(a),
        Command::Predict(a) => predict::run(a),
        Command::Sim(a) => sim::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Collect(a) => collect::run(a),
        Command::Run(a) => run::run(a),
        Command::Emulate(cmd) => emulate::run(cmd),
        Command::Miqp { cmd } => miqp::run(cmd),
    };
    result.unwrap_or_else(|e| {
        // the error and its causes, skipping a cause its parent's message already spells out
        let mut msg = e.to_string();
        for cause in e.chain().skip(1) {
            let c = cause.to_string();
            if !msg.contains(&c) {
                msg = format!("{msg}: {c}");
            }
        }
        eprintln!("error: {msg}");
        ExitCode::FAILURE
    })
}

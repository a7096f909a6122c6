//! The `pamkit` command line: parse, call the library, print. All logic lives in the library.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod miqp;

/// pamkit: learn how legged objects move when pushed, and plan pushes and pulls that deliver them.
#[derive(Parser)]
#[command(name = "pamkit", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The mixed-integer QP engine: solve MPS files, generate instances.
    Miqp {
        #[command(subcommand)]
        cmd: miqp::MiqpCommand,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Miqp { cmd } => miqp::run(cmd),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

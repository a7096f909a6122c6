//! The `pamkit` command line: parse, call the library, print. All logic lives in the library.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod check;
mod emulate;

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
    /// Run a device emulator on a pseudo-terminal and print the path to connect to.
    #[command(subcommand)]
    Emulate(emulate::EmulateCommand),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check(args) => check::run(args),
        Command::Emulate(cmd) => emulate::run(cmd),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

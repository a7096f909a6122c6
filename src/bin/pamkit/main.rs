//! The `pamkit` command line: parse, call the library, print. All logic lives in the library.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// pamkit: learn how legged objects move when pushed, and plan pushes and pulls that deliver them.
#[derive(Parser)]
#[command(name = "pamkit", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {}
}

//! `pamkit miqp`: solve MPS files and generate MPC-like instances.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use clap::Subcommand;
use pamkit::miqp::generate::MpcSpec;
use pamkit::miqp::mps::{self, MpsModel};
use pamkit::miqp::{MiqpSolver, Settings};

/// The `miqp` subcommands.
#[derive(Subcommand, Debug)]
pub enum MiqpCommand {
    /// Solve a free MPS file with the branch-and-bound engine.
    Solve {
        /// The MPS file.
        file: PathBuf,
        /// Wall-clock limit in seconds.
        #[arg(long)]
        time_limit: Option<f64>,
        /// Print exactly one JSON line instead of text.
        #[arg(long)]
        json: bool,
        /// Progress output on stderr: 0 none, 1 summary, 2 every node, 3 also clarabel's.
        #[arg(long, default_value_t = 0)]
        verbosity: u8,
    },
    /// Write MPC-like instances (the planner's OptTraj shape) as MPS files.
    GenMpc {
        /// How many instances.
        #[arg(long, default_value_t = 10)]
        count: u64,
        /// The output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// The first seed; instance `i` uses `seed + i`.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The horizon (steps).
        #[arg(long, default_value_t = 10)]
        horizon: usize,
    },
}

fn json_num(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => serde_json::to_string(&x).unwrap_or_else(|_| "null".into()),
        _ => "null".into(),
    }
}

/// Runs one `miqp` subcommand.
pub fn run(cmd: MiqpCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        MiqpCommand::Solve {
            file,
            time_limit,
            json,
            verbosity,
        } => {
            let model = mps::read_file(&file).with_context(|| format!("reading {}", file.display()))?;
            let mut settings = Settings {
                verbosity,
                ..Settings::default()
            };
            if let Some(t) = time_limit {
                anyhow::ensure!(
                    t.is_finite() && t > 0.0,
                    "--time-limit must be a positive number of seconds, not {t}"
                );
                settings.time_limit = Some(Duration::from_secs_f64(t));
            }
            let r = MiqpSolver::new(&model.problem, settings)?.solve()?;
            let obj = r.objective.map(|f| model.file_objective(f));
            let bound = if model.maximize { -r.bound } else { r.bound };
            if json {
                println!(
                    "{{\"status\": \"{}\", \"objective\": {}, \"bound\": {}, \"gap\": {}, \"nodes\": {}, \"time_s\": {}}}",
                    r.status.name(),
                    json_num(obj),
                    json_num(Some(bound)),
                    json_num(Some(r.gap)),
                    r.nodes,
                    json_num(Some(r.time_s))
                );
            } else {
                println!("status     {}", r.status);
                match obj {
                    Some(f) => println!("objective  {f:.12e}"),
                    None => println!("objective  none"),
                }
                println!("bound      {bound:.12e}");
                println!("gap        {:.3e}", r.gap);
                println!("nodes      {} ({} convex solves)", r.nodes, r.relaxations);
                println!("time       {:.3} ms", r.time_s * 1e3);
            }
            Ok(ExitCode::SUCCESS)
        }
        MiqpCommand::GenMpc {
            count,
            out,
            seed,
            horizon,
        } => {
            anyhow::ensure!(
                (2..=30).contains(&horizon),
                "--horizon must be in 2..=30, not {horizon}"
            );
            std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
            for i in 0..count {
                let s = seed + i;
                let spec = MpcSpec::random(horizon, s);
                let name = format!("mpc_h{horizon}_s{s}");
                let model = MpsModel::new(name.clone(), spec.build());
                let path = out.join(format!("{name}.mps"));
                mps::write_file(&model, &path)?;
            }
            eprintln!("wrote {count} instances to {}", out.display());
            Ok(ExitCode::SUCCESS)
        }
    }
}

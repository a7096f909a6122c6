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
        /// Relative gap (the engine's default otherwise).
        #[arg(long)]
        rel_gap: Option<f64>,
        /// Absolute gap (the engine's default otherwise).
        #[arg(long)]
        abs_gap: Option<f64>,
        /// Candidates strong-branched per node (the engine's default otherwise).
        #[arg(long)]
        strong_branching: Option<usize>,
        /// Multiway branching on cover rows (the engine's default otherwise).
        #[arg(long)]
        cover_branching: Option<bool>,
        /// Threads of the search, 1 or 2 (a helper thread solving relaxations ahead; the same
        /// nodes and result).
        #[arg(long, default_value_t = 1)]
        threads: usize,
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
    /// Run the closed loop (as `pamkit sim`, one seed) to MPC step K and write that step's MIQP as MPS
    /// (`Enumerate`: one file per reachable leg, `FILE_leg{L}.mps`).
    Export {
        #[command(flatten)]
        common: crate::sim::Common,
        /// The MPC step (0 is the first).
        #[arg(long)]
        step: usize,
        /// The seed of the run.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The MPS file to write.
        #[arg(long)]
        out: PathBuf,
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
            rel_gap,
            abs_gap,
            strong_branching,
            cover_branching,
            threads,
        } => {
            let model = mps::read_file(&file).with_context(|| format!("reading {}", file.display()))?;
            let d = Settings::default();
            let settings = Settings {
                verbosity,
                rel_gap: rel_gap.unwrap_or(d.rel_gap),
                abs_gap: abs_gap.unwrap_or(d.abs_gap),
                strong_branching: strong_branching.unwrap_or(d.strong_branching),
                cover_branching: cover_branching.unwrap_or(d.cover_branching),
                threads,
                ..d
            };
            settings.validate()?;
            let mut settings = settings;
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
                if threads > 1 {
                    println!("ahead      {} solves taken, {} not", r.ahead_taken, r.ahead_wasted);
                }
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
        MiqpCommand::Export {
            common,
            step,
            seed,
            out,
        } => export(&common, step, seed, &out),
    }
}

/// Stops the loop before step `k` and keeps what the planner saw there.
struct StopAt {
    k: usize,
    seen: Option<([f64; 6], [f64; 3], Option<usize>)>,
}

impl pamkit::sim::Observer for StopAt {
    fn before_step(
        &mut self,
        k: usize,
        observed: &[f64; 6],
        robot: &[f64; 3],
        grasped: Option<usize>,
    ) -> std::ops::ControlFlow<()> {
        if k == self.k {
            self.seen = Some((*observed, *robot, grasped));
            return std::ops::ControlFlow::Break(());
        }
        std::ops::ControlFlow::Continue(())
    }
}

fn export(common: &crate::sim::Common, step: usize, seed: u64, out: &std::path::Path) -> anyhow::Result<ExitCode> {
    let choice = pamkit::sim::ModelChoice::parse(&common.model);
    let mut setup = common.setup(common.horizon, &choice)?;
    let mut stop = StopAt { k: step, seen: None };
    let run = setup.sim.run(&mut setup.planner, &mut stop, seed)?;
    let Some((s, robot, grasped)) = stop.seen else {
        anyhow::bail!(
            "--step {step}: the run ended after {} steps ({}) before reaching it",
            run.steps.len(),
            run.stop.name()
        );
    };
    let models = pamkit::plan::step_models(&setup.planner, &s, &robot, grasped)
        .map_err(|e| anyhow::anyhow!("step {step} has no MIQP to export: {e}"))?;
    let mut paths = Vec::new();
    for m in &models {
        let path = if models.len() == 1 {
            out.to_path_buf()
        } else {
            let stem = out
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let leg = m.name.trim_start_matches("step_");
            out.with_file_name(format!("{stem}_{leg}.mps"))
        };
        mps::write_file(m, &path).with_context(|| format!("writing {}", path.display()))?;
        paths.push(path);
    }
    let plan = setup.planner.plan(&s, &robot, grasped);
    let objective = plan.is_ok().then(|| plan.cost.total());
    crate::out::println(&format!(
        "{{\"step\": {step}, \"files\": {}, \"planner_objective\": {}, \"state\": {}, \"grasped\": {}}}",
        serde_json::to_string(&paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>())?,
        json_num(objective),
        serde_json::to_string(&s)?,
        grasped.map_or("null".into(), |g| g.to_string())
    ));
    Ok(ExitCode::SUCCESS)
}

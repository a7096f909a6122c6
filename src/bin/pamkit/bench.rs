//! `pamkit bench model`: time the log-density paths on simulated data and print a Markdown table;
//! `pamkit bench planner`: the planner's MIQP time per MPC step in closed loop ([`crate::bench_planner`]).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args as ClapArgs, ValueEnum};
use pamkit::describe::{ObjectDesc, RobotDesc};
use pamkit::model::bench::bench_model;
use pamkit::model::{compile, simulate_trials, CompileOptions, EvalPath, SimOptions, Truth};
use pamkit::plan::LegStrategy;

/// What to benchmark.
#[derive(ValueEnum, Clone, Copy, Debug)]
enum What {
    /// The model compiler's log-density paths.
    Model,
    /// The planner's MIQP time per MPC step in closed loop on a scene.
    Planner,
}

/// The leg strategies `bench planner` runs.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Strategy {
    /// `binaries`.
    Binaries,
    /// `enumerate`.
    Enumerate,
    /// Both, `enumerate` first.
    Both,
}

/// Arguments of `bench`.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// What to benchmark.
    what: What,
    /// The object file.
    #[arg(long, default_value = "objects/walker.yaml")]
    object: PathBuf,
    /// The robot file.
    #[arg(long, default_value = "robots/pam.yaml")]
    robot: PathBuf,
    /// The truth file the data are simulated from (and where the density is evaluated).
    #[arg(long, default_value = "objects/walker.truth.yaml")]
    truth: PathBuf,
    /// Sizes in transitions.
    #[arg(long, value_delimiter = ',', default_value = "2800,28000,280000,2800000")]
    sizes: Vec<usize>,
    /// Runs per measurement (the median is reported).
    #[arg(long, default_value_t = 7)]
    runs: usize,
    /// Seed of the simulated data.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// `planner`: the scene file.
    #[arg(long, default_value = "scenes/simple.yaml")]
    scene: PathBuf,
    /// `planner`: the leg strategy.
    #[arg(long, value_enum, default_value = "both")]
    strategy: Strategy,
    /// `planner`: the MPC horizon.
    #[arg(long, default_value_t = 10)]
    horizon: usize,
    /// `planner`: the most MPC steps per closed loop.
    #[arg(long, default_value_t = 120)]
    max_steps: usize,
    /// `planner`: override the candidates strong-branched per node.
    #[arg(long)]
    strong_branching: Option<usize>,
    /// `planner`: override whether `binaries` is seeded by the held leg's solution.
    #[arg(long)]
    seed_binaries: Option<bool>,

    /// `planner`: override the reach (m) of the lazy obstacle disjunctions (`inf` keeps all from the start)
    #[arg(long)]
    lazy_reach: Option<f64>,

    /// `planner`: override whether the MIQPs branch on cover rows
    #[arg(long)]
    cover_branching: Option<bool>,

    /// `planner`: override every how many nodes the rounding heuristic runs (0 never)
    #[arg(long)]
    rounding_frequency: Option<u64>,

    /// `planner`: override the threads of each MIQP search, 1 or 2
    #[arg(long)]
    miqp_threads: Option<usize>,

    /// `planner`: override whether clarabel equilibrates each relaxation's data
    #[arg(long)]
    equilibrate: Option<bool>,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let What::Planner = args.what {
        return run_planner(&args);
    }
    let object = ObjectDesc::from_path(&args.object)?;
    let robot = RobotDesc::from_path(&args.robot)?;
    let truth = Truth::from_path(&args.truth)?;
    let model = compile(&object, &CompileOptions::default())?;
    let most = args.sizes.iter().copied().max().unwrap_or(0);
    // trials of 5-7 s at 1.2 kHz have at least 6000 transitions
    let opts = SimOptions {
        trials: most.div_ceil(6000).max(1),
        seed: args.seed,
        ..SimOptions::default()
    };
    let sim = simulate_trials(&model, &object, &robot, &truth, &args.truth, &opts)?;
    let theta = truth.theta(&model, &args.truth)?;
    // evaluate at the truth, noise scales at plausible values (the truth has none)
    let mut at = theta.clone();
    let nd = model.family().n_dyn();
    at[nd] = 0.05;
    at[nd + 1] = 0.2;
    let mut x = vec![0.0; model.layout().dim()];
    model.layout().unconstrain(&at, &mut x)?;
    let paths = [EvalPath::Stats, EvalPath::Direct, EvalPath::DirectDynamics];
    let rows = bench_model(&model, &sim.prepared, &args.sizes, &paths, args.runs, &x)?;
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "threads: {}, runs: {}, object: {}, load average at start: {}",
        rayon::current_num_threads(),
        args.runs,
        args.object.display(),
        load.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    );
    println!("| rows | path | precompute (ms) | logp+grad wall (us) | logp+grad CPU (us) | wall ratio to stats |");
    println!("|---:|---|---:|---:|---:|---:|");
    for r in &rows {
        let stats = rows
            .iter()
            .find(|s| s.rows == r.rows && s.path == EvalPath::Stats)
            .map(|s| s.eval_us);
        let ratio = match (r.path, stats) {
            (EvalPath::Stats, _) | (_, None) => String::from("1"),
            (_, Some(s)) => format!("{:.0}", r.eval_us / s),
        };
        let cpu = r.eval_cpu_us.map_or("n/a".to_string(), |c| format!("{c:.2}"));
        println!(
            "| {} | {:?} | {:.2} | {:.2} | {} | {} |",
            r.rows, r.path, r.precompute_ms, r.eval_us, cpu, ratio
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn run_planner(args: &Args) -> anyhow::Result<ExitCode> {
    let object = ObjectDesc::from_path(&args.object)?;
    let robot = RobotDesc::from_path(&args.robot)?;
    let truth = Truth::from_path(&args.truth)?;
    let model = compile(&object, &CompileOptions::default())?;
    let theta = truth.theta(&model, &args.truth)?;
    let strategies = match args.strategy {
        Strategy::Binaries => vec![LegStrategy::Binaries],
        Strategy::Enumerate => vec![LegStrategy::Enumerate],
        Strategy::Both => vec![LegStrategy::Enumerate, LegStrategy::Binaries],
    };
    crate::bench_planner::report(
        &model,
        &theta,
        &robot,
        &object,
        &args.scene,
        &strategies,
        args.horizon,
        args.max_steps,
        args.runs.max(1),
        &crate::bench_planner::Tune {
            strong_branching: args.strong_branching,
            seed_binaries: args.seed_binaries,
            lazy_reach: args.lazy_reach,
            cover_branching: args.cover_branching,
            rounding_frequency: args.rounding_frequency,
            miqp_threads: args.miqp_threads,
            equilibrate: args.equilibrate,
        },
    )?;
    Ok(ExitCode::SUCCESS)
}

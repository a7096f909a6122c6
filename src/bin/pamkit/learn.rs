//! `pamkit learn`: fit an object's model to a trial log with NUTS and write the posterior.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use anyhow::{ensure, Context};
use clap::{Args as ClapArgs, ValueEnum};
use pamkit::data::{LowPass, PrepareOptions, TrialLog};
use pamkit::describe::{ObjectDesc, RobotDesc};
use pamkit::learn::output::{sha256_hex, write_outputs, DataInfo, PosteriorFile};
use pamkit::learn::{fit_with_progress, Init, LearnSettings, MassMatrix};
use pamkit::model::{compile, CompileOptions, EvalPath};

/// Which log-likelihood evaluation path to use.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum PathArg {
    /// Sufficient statistics when the family allows, else a direct sum.
    Auto,
    /// Sufficient statistics.
    Stats,
    /// Direct sum over rows.
    Direct,
}

/// Where chains start.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum InitArg {
    /// Uniform on (-2, 2) in the unconstrained space.
    Wide,
    /// The prior's centre with a jitter of 1.
    Prior,
}

/// Which mass matrix NUTS adapts.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum MassArg {
    /// Diagonal (the variance of each coordinate).
    Diag,
    /// Dense (the covariance of the warm-up draws).
    Dense,
}

/// Arguments of `learn`.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The object file.
    #[arg(long)]
    object: PathBuf,
    /// The trial log (CSV).
    #[arg(long)]
    data: PathBuf,
    /// The robot file (grasp offset and load-cell scale).
    #[arg(long, default_value = "robots/pam.yaml")]
    robot: PathBuf,
    /// Chains, run in parallel.
    #[arg(long, default_value_t = 4)]
    chains: usize,
    /// Warm-up iterations per chain.
    #[arg(long, default_value_t = 1000)]
    tune: usize,
    /// Kept draws per chain.
    #[arg(long, default_value_t = 5000)]
    draws: usize,
    /// Random seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Zero-phase low-pass cut-off for the force (Hz); 0 turns it off. The authors used 1 Hz.
    #[arg(long, default_value_t = 1.0)]
    lowpass_hz: f64,
    /// Order of the Butterworth low-pass.
    #[arg(long, default_value_t = 6)]
    lowpass_order: usize,
    /// Use headings and heading rates as logged: no unwrapping, no repair of the rates next to a wrap
    /// (the PyMC baseline's preparation).
    #[arg(long)]
    raw_headings: bool,
    /// Keep every K-th row of each trial and recompute the velocities over the new step (see
    /// `PrepareOptions::decimate`); 1 keeps every row. Default: the object file's `learning.decimate`,
    /// else 1.
    #[arg(long)]
    decimate: Option<usize>,
    /// Where chains start: `wide` (Stan: uniform on (-2, 2) unconstrained, exposes several modes)
    /// or `prior` (PyMC: the prior's centre with a jitter of 1).
    #[arg(long, value_enum, default_value_t = InitArg::Wide)]
    init: InitArg,
    /// Log-likelihood evaluation path.
    #[arg(long, value_enum, default_value_t = PathArg::Auto)]
    path: PathArg,
    /// Mass matrix adapted in warm-up: `diag` or `dense` (full covariance, for correlated posteriors).
    #[arg(long, value_enum, default_value_t = MassArg::Diag)]
    mass_matrix: MassArg,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let start = Instant::now();
    let object = ObjectDesc::from_path(&args.object)?;
    let robot = RobotDesc::from_path(&args.robot)?;
    // the checksum is of the very bytes parsed, computed while they are parsed
    let (log, data_sha256) = TrialLog::read_with(&args.data, sha256_hex)?;
    let lowpass = (args.lowpass_hz > 0.0).then_some(LowPass {
        order: args.lowpass_order,
        cutoff_hz: args.lowpass_hz,
    });
    let prepare = PrepareOptions::from_robot(&robot)
        .lowpass(lowpass)
        .unwrap_heading(!args.raw_headings)
        .recompute_phidot_at_wraps(!args.raw_headings)
        .for_learning(&object);
    let prepare = match args.decimate {
        Some(k) => prepare.decimate(k),
        None => prepare,
    };
    let trials = log.prepare(&prepare)?;
    let longest = trials.iter().map(|t| t.time.len()).max().unwrap_or(0);
    ensure!(
        longest >= 2,
        "{}: no transitions to learn from: {} trial(s), the longest with {longest} row(s) once one row in every {} is \
         kept{} (a transition needs two); give longer trials{}",
        args.data.display(),
        trials.len(),
        prepare.decimate,
        if prepare.drop_rest_rows {
            " and the rest rows trimmed"
        } else {
            ""
        },
        if prepare.decimate > 1 {
            " or pass --decimate 1"
        } else {
            ""
        }
    );
    let model = compile(&object, &CompileOptions::default())?;
    let settings = LearnSettings {
        chains: args.chains,
        tune: args.tune,
        draws: args.draws,
        seed: args.seed,
        path: match args.path {
            PathArg::Auto => EvalPath::Auto,
            PathArg::Stats => EvalPath::Stats,
            PathArg::Direct => EvalPath::Direct,
        },
        init: match args.init {
            InitArg::Wide => Init::Wide,
            InitArg::Prior => Init::Prior,
        },
        mass_matrix: match args.mass_matrix {
            MassArg::Diag => MassMatrix::Diag,
            MassArg::Dense => MassMatrix::Dense,
        },
        ..LearnSettings::default()
    };
    let counter = AtomicUsize::new(0);
    let done = AtomicBool::new(false);
    let total = settings.chains.max(1) * (settings.tune + settings.draws);
    let fit = std::thread::scope(|s| {
        if std::io::stderr().is_terminal() {
            s.spawn(|| progress_bar(&counter, &done, total));
        }
        let r = fit_with_progress(&model, &trials, &settings, Some(&counter));
        done.store(true, Ordering::Relaxed);
        r
    })?;
    let wall_s = start.elapsed().as_secs_f64();
    let data = DataInfo {
        file: args.data.display().to_string(),
        sha256: data_sha256,
        trials: trials.len(),
        transitions: fit.transitions,
    };
    let posterior = PosteriorFile::new(&model, &fit, data, &settings, &prepare);
    write_outputs(&args.out, &model, &fit, &posterior, wall_s)
        .with_context(|| format!("writing {}", args.out.display()))?;
    let mut table = format!(
        "{} from {} ({} transitions): {} chains x ({} + {}) in {:.2} s ({:.3} s precompute, {:.2} s sampling), {} divergences\n",
        model.name(),
        args.data.display(),
        fit.transitions,
        settings.chains,
        settings.tune,
        settings.draws,
        wall_s,
        fit.precompute_s,
        fit.sampling_s,
        fit.divergences()
    );
    table.push_str(&format!(
        "{:<12} {:>11} {:>10} {:>11} {:>11} {:>7} {:>8}\n",
        "parameter", "mean", "sd", "5%", "95%", "R-hat", "ESS"
    ));
    for p in &fit.summary {
        table.push_str(&format!(
            "{:<12} {:>11.4} {:>10.4} {:>11.4} {:>11.4} {:>7.4} {:>8.0}\n",
            p.name, p.mean, p.sd, p.q05, p.q95, p.rhat, p.ess_bulk
        ));
    }
    table.push_str(&format!(
        "min bulk ESS {:.0}, {:.0} ESS/s; wrote {}\n",
        fit.min_ess_bulk(),
        fit.min_ess_bulk() / wall_s,
        args.out.display()
    ));
    crate::out::print(&table);
    for w in &fit.warnings {
        eprintln!("warning: {w}");
    }
    Ok(ExitCode::SUCCESS)
}

fn progress_bar(counter: &AtomicUsize, done: &AtomicBool, total: usize) {
    while !done.load(Ordering::Relaxed) {
        let n = counter.load(Ordering::Relaxed).min(total);
        let filled = 30 * n / total.max(1);
        eprint!(
            "\rsampling [{}{}] {n}/{total}",
            "#".repeat(filled),
            " ".repeat(30 - filled)
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    eprintln!("\rsampling [{}] {total}/{total}", "#".repeat(30));
}

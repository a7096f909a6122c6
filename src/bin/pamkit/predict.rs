//! `pamkit predict`: roll a model with fixed parameters through held-out trials, open loop and with
//! feedback resets, and write the errors and plots.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context};
use clap::{Args as ClapArgs, ValueEnum};
use pamkit::data::{LowPass, PrepareOptions, TrialLog};
use pamkit::describe::{Kinematics, ModelFamily, ObjectDesc, ParamRole, ParamsDesc, RobotDesc};
use pamkit::learn::output::PosteriorFile;
use pamkit::learn::predict::{errors_svg, paths_svg, BaselineReport, ErrorStats, PredictSettings};
use pamkit::learn::{predict, PredictOptions, PredictReport};
use pamkit::model::{compile, CompileOptions, CompiledModel};

/// Kinematics of `point_mass_on_wheel`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum KinematicsArg {
    /// Rigid-body acceleration of the frame origin (MODEL.md).
    Rigid,
    /// The authors' lumped variant (their published parameters are for this one).
    Lumped,
}

/// Arguments of `predict`.
#[derive(ClapArgs, Debug)]
#[command(group(clap::ArgGroup::new("source").required(true).args(["posterior", "params"])))]
pub struct Args {
    /// The object file.
    #[arg(long)]
    object: PathBuf,
    /// A `posterior.yaml` written by `pamkit learn`: its posterior means are used.
    #[arg(long)]
    posterior: Option<PathBuf>,
    /// A YAML map from the object's parameter names (as under its `priors:`) to values in physical
    /// units. Every free parameter must be given (the noise scales may be left out: they do not affect
    /// predictions); a parameter fixed in the object file takes its fixed value unless the map gives
    /// one, which then overrides it (e.g. `wheel_angle`).
    #[arg(long)]
    params: Option<PathBuf>,
    /// The test log (CSV).
    #[arg(long)]
    data: PathBuf,
    /// The robot file (grasp offset and load-cell scale).
    #[arg(long, default_value = "robots/pam.yaml")]
    robot: PathBuf,
    /// Reset the state to the measurement every this many seconds; 0 turns feedback off.
    #[arg(long, default_value_t = 2.0)]
    feedback_every: f64,
    /// Zero-phase low-pass cut-off for the force (Hz); 0 turns it off. The authors used 1 Hz.
    #[arg(long, default_value_t = 1.0)]
    lowpass_hz: f64,
    /// Order of the Butterworth low-pass.
    #[arg(long, default_value_t = 6)]
    lowpass_order: usize,
    /// Kinematics of point_mass_on_wheel, overriding the object file's.
    #[arg(long, value_enum)]
    kinematics: Option<KinematicsArg>,
    /// Also score this parameter file (same format as `--params`) on the same trials and settings, and
    /// report both (e.g. the authors' published walker parameters).
    #[arg(long)]
    baseline_params: Option<PathBuf>,
    /// Kinematics for `--baseline-params`, overriding the object file's.
    #[arg(long, value_enum, requires = "baseline_params")]
    baseline_kinematics: Option<KinematicsArg>,
    /// Trials drawn in the plots (spread over the log).
    #[arg(long, default_value_t = 6)]
    plot_trials: usize,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

/// Read a `--params` file: a flat YAML map of names to numbers (or a truth file's `params:` map),
/// validated by [`ParamsDesc`] (errors name the file, line and key).
fn read_params(path: &Path) -> anyhow::Result<BTreeMap<String, f64>> {
    Ok(ParamsDesc::from_path(path)?.params)
}

/// All parameters from a map; noise scales default to 0 (unused by predictions); values outside their
/// physical range are errors. `source` names the map's file in errors.
fn theta_for(model: &CompiledModel, mut map: BTreeMap<String, f64>, source: &Path) -> anyhow::Result<Vec<f64>> {
    for s in model.layout().slots() {
        if matches!(s.info.role, ParamRole::NoiseV | ParamRole::NoiseW) {
            map.entry(s.info.name.to_string()).or_insert(0.0);
        }
    }
    let theta = model
        .theta_from_map(&map)
        .with_context(|| format!("{}", source.display()))?;
    for (s, v) in model.layout().slots().iter().zip(&theta) {
        let (lo, hi) = s.info.limits(([f64::NEG_INFINITY; 2], [f64::INFINITY; 2]));
        let positive = matches!(s.info.role, ParamRole::Mass | ParamRole::Inertia);
        if !(*v >= lo && *v <= hi) || (positive && *v <= 0.0) {
            bail!(
                "{}: `{}` = {v} is outside its physical range {}{lo}, {hi}]",
                source.display(),
                s.info.name,
                if positive { "(" } else { "[" }
            );
        }
    }
    Ok(theta)
}

/// Compile `object` (read from `path`), with its kinematics overridden if `kinematics` is given
/// (`flag` names the option in the error for a family without kinematics).
fn compile_with(
    object: &ObjectDesc,
    path: &Path,
    kinematics: Option<KinematicsArg>,
    flag: &str,
) -> anyhow::Result<CompiledModel> {
    let mut object = object.clone();
    if let Some(k) = kinematics {
        if object.file.model.family != ModelFamily::PointMassOnWheel {
            bail!(
                "{flag} applies to point_mass_on_wheel only; {} is {}",
                path.display(),
                object.file.model.family.name()
            );
        }
        object.file.model.kinematics = match k {
            KinematicsArg::Rigid => Kinematics::Rigid,
            KinematicsArg::Lumped => Kinematics::Lumped,
        };
    }
    Ok(compile(&object, &CompileOptions::default())?)
}

fn stats_line(label: &str, s: &ErrorStats) -> String {
    format!(
        "{label:<22} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4}\n",
        s.position.mean, s.position.median, s.position.max, s.heading.mean, s.heading.median, s.heading.max
    )
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !(args.feedback_every.is_finite() && args.feedback_every >= 0.0) {
        bail!(
            "--feedback-every must be a finite number of seconds >= 0, got {}",
            args.feedback_every
        );
    }
    if !(args.lowpass_hz.is_finite() && args.lowpass_hz >= 0.0) {
        bail!("--lowpass-hz must be a finite number >= 0, got {}", args.lowpass_hz);
    }
    let object = ObjectDesc::from_path(&args.object)?;
    let robot = RobotDesc::from_path(&args.robot)?;
    let model = compile_with(&object, &args.object, args.kinematics, "--kinematics")?;
    let kinematics = format!("{:?}", model.spec().kinematics).to_lowercase();
    let (map, source) = match (&args.posterior, &args.params) {
        (Some(p), None) => {
            let post = PosteriorFile::from_path(p)?;
            if post.object != model.name() {
                eprintln!(
                    "warning: {} was learned for `{}`, predicting `{}`",
                    p.display(),
                    post.object,
                    model.name()
                );
            }
            if model.spec().family == ModelFamily::PointMassOnWheel && post.kinematics != kinematics {
                eprintln!(
                    "warning: {} was learned with {} kinematics, predicting with {kinematics}",
                    p.display(),
                    post.kinematics
                );
            }
            (post.means(), p.clone())
        }
        (None, Some(p)) => (read_params(p)?, p.clone()),
        _ => bail!("give exactly one of --posterior and --params"),
    };
    let theta = theta_for(&model, map, &source)?;
    let log = TrialLog::read(&args.data)?;
    let lowpass = (args.lowpass_hz > 0.0).then_some(LowPass {
        order: args.lowpass_order,
        cutoff_hz: args.lowpass_hz,
    });
    let prepare = PrepareOptions::from_robot(&robot).lowpass(lowpass);
    let trials = log.prepare(&prepare)?;
    let feedback_every = (args.feedback_every > 0.0).then_some(args.feedback_every);
    let prediction = predict(&model, &theta, &trials, &PredictOptions { feedback_every })
        .with_context(|| format!("predicting {}", args.data.display()))?;
    let settings = PredictSettings {
        feedback_every_s: feedback_every,
        data: args.data.display().to_string(),
        params_source: source.display().to_string(),
        prepare,
    };
    let mut report = PredictReport::new(&model, &theta, &prediction, settings);
    if let Some(p) = &args.baseline_params {
        let base = compile_with(&object, &args.object, args.baseline_kinematics, "--baseline-kinematics")?;
        let theta = theta_for(&base, read_params(p)?, p)?;
        let prediction = predict(&base, &theta, &trials, &PredictOptions { feedback_every })
            .with_context(|| format!("predicting {} with {}", args.data.display(), p.display()))?;
        report.baseline = Some(BaselineReport::new(&base, &theta, &prediction, p.display().to_string()));
    }
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let json = serde_json::to_string_pretty(&report).context("serialising the report")?;
    for (name, bytes) in [
        ("report.json", json.into_bytes()),
        (
            "paths.svg",
            paths_svg(&prediction, &trials, args.plot_trials).into_bytes(),
        ),
        (
            "errors.svg",
            errors_svg(&prediction, &trials, args.plot_trials).into_bytes(),
        ),
    ] {
        let path = args.out.join(name);
        pamkit::atomic::write_bytes(&path, &bytes).with_context(|| format!("cannot write {}", path.display()))?;
    }
    let mut table = format!(
        "{} ({kinematics}) on {} ({} trials), parameters from {}\n",
        model.name(),
        args.data.display(),
        trials.len(),
        source.display()
    );
    table.push_str(&format!(
        "{:<22} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}\n",
        "", "pos mean", "median", "max (m)", "head mean", "median", "max (rad)"
    ));
    table.push_str(&stats_line("open loop", &report.overall.open_loop));
    if let (Some(f), Some(e)) = (&report.overall.feedback, feedback_every) {
        table.push_str(&stats_line(&format!("feedback every {e} s"), f));
    }
    if let Some(b) = &report.baseline {
        table.push_str(&format!("baseline {} ({}):\n", b.params_source, b.kinematics));
        table.push_str(&stats_line("open loop", &b.overall.open_loop));
        if let (Some(f), Some(e)) = (&b.overall.feedback, feedback_every) {
            table.push_str(&stats_line(&format!("feedback every {e} s"), f));
        }
    }
    table.push_str(&format!("wrote {}\n", args.out.display()));
    crate::out::print(&table);
    Ok(ExitCode::SUCCESS)
}

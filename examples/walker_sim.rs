//! The main job, end to end: a hospital walker learned on the simulated PAM and delivered to the bedside.
//!
//! 1. Loads `objects/walker.yaml`, `robots/pam.yaml` and `scenes/bedside.yaml`.
//! 2. Simulates the paper's data collection (every graspable leg, 8 directions, 1.2 kHz) on the simulated
//!    PAM from `objects/walker.truth_process.yaml`, plus held-out trials with another seed.
//! 3. Learns the walker's posterior with NUTS (no force low-pass: the simulated load cell is exact; the
//!    authors' 1 Hz filter is for the real one and biases learning from these trials).
//! 4. Checks it on the held-out trials (feedback every 2 s), next to the true parameters.
//! 5. Plans and executes the delivery to the bedside in closed loop: the MIQP-MPC planner with the
//!    posterior mean against the simulated true walker, with collision checks at every fine step.
//! 6. Learns from the real walker log `data/walker_train.csv` and predicts `data/walker_test.csv`
//!    (feedback every 2 s) next to the authors' published parameters (their lumped kinematics).
//!
//! Prints a summary table; writes every figure, the posteriors and `index.html` (which shows them
//! together) to `out/walker_sim/` (or `--out DIR`). Exits with status 1 if the walker is not delivered
//! or anything collides.
//!
//! Run: `cargo run --release --example walker_sim [-- --out DIR --strategy enumerate|binaries]`

use std::collections::BTreeMap;
use std::error::Error;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use pamkit::data::{LowPass, PrepareOptions, PreparedTrial, TrialLog};
use pamkit::describe::{Kinematics, ObjectDesc, ParamRole};
use pamkit::learn::output::{sha256_hex, write_outputs, DataInfo, PosteriorFile};
use pamkit::learn::predict::{errors_svg, paths_svg, ErrorStats};
use pamkit::learn::{fit_with_progress, predict, Fit, LearnSettings, PredictOptions};
use pamkit::model::{compile, simulate_trials, CompileOptions, CompiledModel, SimOptions};
use pamkit::plan::{LegStrategy, PlannerSettingsBuilder};
use pamkit::sim::{run_svg, shortest_path_length, Observer, Scenario, SeedReport, StepRecord};

type Res<T> = Result<T, Box<dyn Error>>;

/// NUTS settings on the simulated trials: 4 chains x (1000 warm-up + 2000 draws) gives a bulk ESS in
/// the thousands on every parameter; the real log takes the CLI's default 4 x (1000 + 5000).
const SIM_LEARN: (usize, usize, usize) = (4, 1000, 2000);
/// Seconds the closed loop may take (simulated time).
const MAX_TIME: f64 = 300.0;

/// Command-line options of the example.
struct Opts {
    out: PathBuf,
    strategy: LegStrategy,
}

fn parse_args(root: &Path) -> Res<Opts> {
    let mut o = Opts {
        out: root.join("out/walker_sim"),
        strategy: LegStrategy::Enumerate,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => o.out = PathBuf::from(args.next().ok_or("--out needs a folder")?),
            "--strategy" => {
                o.strategy = match args.next().as_deref() {
                    Some("enumerate") => LegStrategy::Enumerate,
                    Some("binaries") => LegStrategy::Binaries,
                    other => return Err(format!("--strategy must be enumerate or binaries, not {other:?}").into()),
                }
            }
            other => return Err(format!("unknown argument `{other}` (known: --out DIR, --strategy S)").into()),
        }
    }
    Ok(o)
}

/// A progress bar on stderr (only when it is a terminal) for `total` units counted in `counter`,
/// drawn while `work` runs.
fn with_progress<T>(label: &str, total: usize, counter: &AtomicUsize, work: impl FnOnce() -> T) -> T {
    let done = AtomicBool::new(false);
    let draw = |n: usize| {
        let n = n.min(total);
        let filled = 30 * n / total.max(1);
        eprint!(
            "\r{label:<28} [{}{}] {:>3}%",
            "#".repeat(filled),
            " ".repeat(30 - filled),
            100 * n / total.max(1)
        );
    };
    std::thread::scope(|s| {
        if std::io::stderr().is_terminal() {
            s.spawn(|| {
                while !done.load(Ordering::Relaxed) {
                    draw(counter.load(Ordering::Relaxed));
                    std::thread::sleep(Duration::from_millis(100));
                }
                draw(total);
                eprintln!();
            });
        }
        let r = work();
        done.store(true, Ordering::Relaxed);
        r
    })
}

/// Counts the closed loop's progress as the percentage of the start-to-goal distance covered.
struct Towards<'a> {
    goal: [f64; 2],
    start: f64,
    percent: &'a AtomicUsize,
}

impl Observer for Towards<'_> {
    fn after_step(&mut self, r: &StepRecord) {
        let d = (r.state[0] - self.goal[0]).hypot(r.state[1] - self.goal[1]);
        let p = (100.0 * (1.0 - d / self.start.max(1e-9))).clamp(0.0, 99.0) as usize;
        self.percent.fetch_max(p, Ordering::Relaxed);
    }
}

/// Learns with a progress bar; returns the fit and its wall time (s).
fn learn(model: &CompiledModel, trials: &[PreparedTrial], s: &LearnSettings, label: &str) -> Res<(Fit, f64)> {
    let t0 = Instant::now();
    let counter = AtomicUsize::new(0);
    let total = s.chains * (s.tune + s.draws);
    let fit = with_progress(label, total, &counter, || {
        fit_with_progress(model, trials, s, Some(&counter))
    })?;
    Ok((fit, t0.elapsed().as_secs_f64()))
}

/// Writes `posterior.yaml`, `draws.csv`, `report.json`, `posterior.svg` and `trace.svg` to `dir`.
fn write_learned(
    dir: &Path,
    model: &CompiledModel,
    fit: &Fit,
    data: DataInfo,
    s: &LearnSettings,
    p: &PrepareOptions,
    wall: f64,
) -> Res<()> {
    let posterior = PosteriorFile::new(model, fit, data, s, p);
    write_outputs(dir, model, fit, &posterior, wall)?;
    Ok(())
}

/// Predicts `trials` with `theta` (feedback every 2 s), writes `<prefix>paths.svg` and `<prefix>errors.svg`
/// to `dir`, and returns the pooled feedback errors.
fn predict_and_plot(
    model: &CompiledModel,
    theta: &[f64],
    trials: &[PreparedTrial],
    dir: &Path,
    prefix: &str,
) -> Res<ErrorStats> {
    let p = predict(
        model,
        theta,
        trials,
        &PredictOptions {
            feedback_every: Some(2.0),
        },
    )?;
    write(&dir.join(format!("{prefix}paths.svg")), &paths_svg(&p, trials, 6))?;
    write(&dir.join(format!("{prefix}errors.svg")), &errors_svg(&p, trials, 6))?;
    Ok(p.overall_feedback().ok_or("feedback rollouts were asked for")?)
}

fn write(path: &Path, text: &str) -> Res<()> {
    pamkit::atomic::write_bytes(path, text.as_bytes()).map_err(|e| format!("writing {}: {e}", path.display()))?;
    Ok(())
}

/// The authors' published walker parameters (a flat YAML map) as a parameter vector of `model`.
fn authors_theta(model: &CompiledModel, path: &Path) -> Res<Vec<f64>> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut map: BTreeMap<String, f64> = serde_yaml::from_str(&text)
        .map_err(|e| format!("{}: expected a map of names to numbers: {e}", path.display()))?;
    for s in model.layout().slots() {
        if matches!(s.info.role, ParamRole::NoiseV | ParamRole::NoiseW) {
            map.entry(s.info.name.to_string()).or_insert(0.0);
        }
    }
    Ok(model
        .theta_from_map(&map)
        .map_err(|e| format!("{}: {e}", path.display()))?)
}

/// One line of the summary: (what, value, reference).
type Row = (String, String, String);

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("walker_sim: {e}");
            ExitCode::from(2)
        }
    }
}

/// The whole job; `Ok(false)` if the walker was not delivered or something collided.
fn run() -> Res<bool> {
    let t_all = Instant::now();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let opts = parse_args(root)?;
    let (sim_dir, real_dir) = (opts.out.join("sim"), opts.out.join("real"));
    for d in [&opts.out, &sim_dir, &real_dir] {
        std::fs::create_dir_all(d).map_err(|e| format!("creating {}: {e}", d.display()))?;
    }
    let mut rows: Vec<Row> = Vec::new();
    let row = |rows: &mut Vec<Row>, a: &str, b: String, c: &str| rows.push((a.into(), b, c.into()));

    // 1. The files.
    let sc = Scenario::load(
        root.join("objects/walker.yaml"),
        root.join("robots/pam.yaml"),
        root.join("scenes/bedside.yaml"),
        root.join("objects/walker.truth_process.yaml"),
    )?;
    let model = &sc.model;
    println!(
        "walker_sim: {} ({} legs) by {} in {}",
        sc.object.name(),
        sc.object.legs.len(),
        sc.robot.file.name,
        sc.scene.file.name
    );

    // 2. The data collection on the simulated PAM, and held-out trials.
    let t0 = Instant::now();
    let sim_opts = |trials, seed| SimOptions {
        trials,
        seed,
        ..SimOptions::default()
    };
    let train = simulate_trials(
        model,
        &sc.object,
        &sc.robot,
        &sc.truth,
        &sc.truth_file,
        &sim_opts(39, 1),
    )?;
    let held_out = simulate_trials(model, &sc.object, &sc.robot, &sc.truth, &sc.truth_file, &sim_opts(8, 2))?;
    println!(
        "simulated {} training trials ({} rows at 1.2 kHz) and {} held-out trials in {:.2} s",
        train.prepared.len(),
        train.log.rows(),
        held_out.prepared.len(),
        t0.elapsed().as_secs_f64()
    );

    // 3. Learn from the simulated trials (prepared with no low-pass).
    let (chains, tune, draws) = SIM_LEARN;
    let s = LearnSettings {
        chains,
        tune,
        draws,
        seed: 1,
        ..LearnSettings::default()
    };
    let (fit, wall) = learn(model, &train.prepared, &s, "learning (simulated trials)")?;
    let data = DataInfo {
        file: "(simulated: objects/walker.truth_process.yaml, 39 trials, seed 1)".into(),
        sha256: String::new(),
        trials: train.prepared.len(),
        transitions: fit.transitions,
    };
    write_learned(
        &sim_dir,
        model,
        &fit,
        data,
        &s,
        &PrepareOptions::from_robot(&sc.robot),
        wall,
    )?;
    println!(
        "learned in {wall:.2} s ({chains} chains x ({tune} + {draws})): max R-hat {:.4}, min bulk ESS {:.0}, {} divergences",
        fit.max_rhat(), fit.min_ess_bulk(), fit.divergences()
    );
    println!("{:<12} {:>9} {:>9} {:>9}", "parameter", "truth", "mean", "sd");
    for p in &fit.summary {
        let t = sc.truth.params.get(&p.name).copied().unwrap_or(f64::NAN);
        println!("{:<12} {t:>9.4} {:>9.4} {:>9.4}", p.name, p.mean, p.sd);
    }
    for w in &fit.warnings {
        println!("warning: {w}");
    }
    row(
        &mut rows,
        "simulated trials: learning time",
        format!("{wall:.2} s ({chains} x ({tune} + {draws}))"),
        "",
    );
    row(
        &mut rows,
        "simulated trials: max R-hat / min bulk ESS",
        format!("{:.4} / {:.0}", fit.max_rhat(), fit.min_ess_bulk()),
        "",
    );

    // 4. The held-out simulated trials, with the learned mean and with the truth.
    let theta = fit.mean_theta();
    let e_learned = predict_and_plot(model, &theta, &held_out.prepared, &sim_dir, "")?;
    let e_truth = predict_and_plot(model, &sc.truth_theta, &held_out.prepared, &sim_dir, "truth_")?;
    row(
        &mut rows,
        "held-out simulated trials: position / heading error (mean, feedback 2 s)",
        format!("{:.4} m / {:.4} rad", e_learned.position.mean, e_learned.heading.mean),
        &format!(
            "true parameters: {:.4} m / {:.4} rad",
            e_truth.position.mean, e_truth.heading.mean
        ),
    );

    // 5. The delivery to the bedside, in closed loop.
    let strategy_name = match opts.strategy {
        LegStrategy::Enumerate => "enumerate",
        LegStrategy::Binaries => "binaries",
    };
    let settings = PlannerSettingsBuilder::new()
        .horizon(10)
        .strategy(opts.strategy)
        .build()?;
    let (simulator, mut planner) = sc.build(theta.clone(), settings, MAX_TIME)?;
    let goal = sc.scene.file.goal.pose;
    let st = sc.scene.file.object.start;
    let percent = AtomicUsize::new(0);
    let mut towards = Towards {
        goal: [goal[0], goal[1]],
        start: (st[0] - goal[0]).hypot(st[1] - goal[1]),
        percent: &percent,
    };
    let t0 = Instant::now();
    let run = with_progress("delivering to the bedside", 100, &percent, || {
        simulator.run(&mut planner, &mut towards, 0)
    })?;
    let sim_wall = t0.elapsed().as_secs_f64();
    let rep = SeedReport::new(&run, shortest_path_length(&sc.scene, &sc.object));
    let verdict = if rep.reached {
        "delivered".to_string()
    } else {
        format!("NOT delivered ({})", rep.stop)
    };
    let title = format!(
        "{}: {verdict} in {:.0} s, {} collisions, {} leg changes ({strategy_name}, h = 10)",
        sc.scene.file.name, rep.time_s, rep.collisions, rep.leg_changes
    );
    write(
        &opts.out.join("delivery.svg"),
        &run_svg(&sc.scene, &sc.object, &run, &title),
    )?;
    println!(
        "closed loop ({strategy_name}, horizon 10, planner with the posterior mean) in {sim_wall:.2} s: {verdict}, {} MPC steps, {:.1} s simulated, {} collisions, min clearance {:.3} m",
        rep.steps, rep.time_s, rep.collisions, rep.min_clearance
    );
    row(
        &mut rows,
        "delivery: strategy",
        format!("{strategy_name} (horizon 10, dT {} s)", planner.settings().dt),
        "",
    );
    row(&mut rows, "delivery: reached", verdict.clone(), "");
    row(
        &mut rows,
        "delivery: MPC steps / simulated time",
        format!("{} / {:.1} s", rep.steps, rep.time_s),
        "",
    );
    row(
        &mut rows,
        "delivery: collisions (object + robot)",
        format!(
            "{} ({} + {})",
            rep.collisions, rep.object_collisions, rep.robot_collisions
        ),
        "",
    );
    row(
        &mut rows,
        "delivery: min clearance",
        format!("{:.3} m", rep.min_clearance),
        "",
    );
    row(
        &mut rows,
        "delivery: MIQP time per step p50 / p99",
        format!("{:.1} ms / {:.1} ms", rep.solve_ms.p50, rep.solve_ms.p99),
        "",
    );

    // 6. The real walker: learn from the training log, predict the test log, next to the authors'.
    let real = real_walker(root, &sc.object, &sc.robot, &real_dir)?;
    rows.extend(real);

    // The summary, on the terminal and as index.html.
    let total = t_all.elapsed().as_secs_f64();
    row(&mut rows, "total wall time", format!("{total:.1} s"), "");
    let w = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
    let mut text = String::from("\nsummary\n");
    for (a, b, c) in &rows {
        text += &format!(
            "  {a:<w$}  {b}{}\n",
            if c.is_empty() {
                String::new()
            } else {
                format!("   [{c}]")
            }
        );
    }
    text += &format!("wrote {}\n", opts.out.join("index.html").display());
    print!("{text}");
    write(&opts.out.join("summary.txt"), &text)?;
    write(&opts.out.join("index.html"), &index_html(&rows))?;
    Ok(rep.reached && rep.collisions == 0)
}

/// Step 6: the real walker log; returns its summary rows.
fn real_walker(root: &Path, object: &ObjectDesc, robot: &pamkit::describe::RobotDesc, dir: &Path) -> Res<Vec<Row>> {
    let (train_path, test_path) = (root.join("data/walker_train.csv"), root.join("data/walker_test.csv"));
    // Learning prepares the rows as `pamkit learn` does for this object file (its `learning.decimate`);
    // prediction scores every logged row, as `pamkit predict` does.
    let scoring = PrepareOptions::from_robot(robot).lowpass(Some(LowPass::authors()));
    let prepare = scoring.for_learning(object);
    let (train, train_sha256) = TrialLog::read_with(&train_path, sha256_hex)?;
    let train = train.prepare(&prepare)?;
    let test = TrialLog::read(&test_path)?.prepare(&scoring)?;
    let model = compile(object, &CompileOptions::default())?;
    let s = LearnSettings::default();
    let (fit, wall) = learn(&model, &train, &s, "learning (real walker log)")?;
    let data = DataInfo {
        file: "data/walker_train.csv".into(),
        sha256: train_sha256,
        trials: train.len(),
        transitions: fit.transitions,
    };
    write_learned(dir, &model, &fit, data, &s, &prepare, wall)?;
    println!(
        "real walker: learned from {} trials in {wall:.2} s ({} chains x ({} + {})): max R-hat {:.4}, min bulk ESS {:.0}",
        train.len(), s.chains, s.tune, s.draws, fit.max_rhat(), fit.min_ess_bulk()
    );
    for w in &fit.warnings {
        println!("warning: {w}");
    }
    let ours = predict_and_plot(&model, &fit.mean_theta(), &test, dir, "")?;
    let mut lumped = object.clone();
    lumped.file.model.kinematics = Kinematics::Lumped;
    let lumped_model = compile(&lumped, &CompileOptions::default())?;
    let authors = authors_theta(&lumped_model, &root.join("objects/walker.authors.params.yaml"))?;
    let theirs = predict_and_plot(&lumped_model, &authors, &test, dir, "authors_")?;
    println!(
        "real walker test log ({} trials, feedback every 2 s): position error mean {:.4} m (authors' parameters {:.4} m), heading {:.4} rad ({:.4})",
        test.len(), ours.position.mean, theirs.position.mean, ours.heading.mean, theirs.heading.mean
    );
    let r = |a: &str, b: String, c: String| (a.to_string(), b, c);
    Ok(vec![
        r(
            "real walker: learning time",
            format!("{wall:.2} s ({} x ({} + {}))", s.chains, s.tune, s.draws),
            String::new(),
        ),
        r(
            "real walker: max R-hat / min bulk ESS",
            format!("{:.4} / {:.0}", fit.max_rhat(), fit.min_ess_bulk()),
            String::new(),
        ),
        r(
            "real walker test log: position / heading error (mean, feedback 2 s)",
            format!("{:.4} m / {:.4} rad", ours.position.mean, ours.heading.mean),
            format!(
                "authors' parameters: {:.4} m / {:.4} rad",
                theirs.position.mean, theirs.heading.mean
            ),
        ),
    ])
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The page that shows the summary table and every figure.
fn index_html(rows: &[Row]) -> String {
    let mut h = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>pamkit: the walker delivered to the bedside</title>\n\
         <style>body{font-family:sans-serif;max-width:1200px;margin:2em auto}table{border-collapse:collapse}\
         td,th{border:1px solid #ccc;padding:4px 8px;text-align:left}img{max-width:100%;border:1px solid #eee}\
         .g{display:grid;grid-template-columns:1fr 1fr;gap:1em}</style></head><body>\n\
         <h1>The walker delivered to the bedside</h1>\n<p>Written by <code>cargo run --release --example walker_sim</code>.</p>\n\
         <table><tr><th>what</th><th>value</th><th>reference</th></tr>\n",
    );
    for (a, b, c) in rows {
        h += &format!("<tr><td>{}</td><td>{}</td><td>{}</td></tr>\n", esc(a), esc(b), esc(c));
    }
    h += "</table>\n";
    let sections: [(&str, &[(&str, &str)]); 4] = [
        (
            "Delivery to the bedside (closed loop, Fig. 8 style)",
            &[("delivery.svg", "the delivery")],
        ),
        (
            "Learning from the simulated trials",
            &[("sim/posterior.svg", "posterior"), ("sim/trace.svg", "trace")],
        ),
        (
            "Held-out simulated trials (feedback every 2 s): learned mean, true parameters",
            &[
                ("sim/paths.svg", "paths, learned"),
                ("sim/errors.svg", "errors, learned"),
                ("sim/truth_paths.svg", "paths, truth"),
                ("sim/truth_errors.svg", "errors, truth"),
            ],
        ),
        (
            "The real walker: posterior, and the test log with the learned mean and the authors' parameters",
            &[
                ("real/posterior.svg", "posterior"),
                ("real/trace.svg", "trace"),
                ("real/paths.svg", "paths, learned"),
                ("real/errors.svg", "errors, learned"),
                ("real/authors_paths.svg", "paths, authors"),
                ("real/authors_errors.svg", "errors, authors"),
            ],
        ),
    ];
    for (title, figs) in sections {
        h += &format!("<h2>{}</h2>\n<div class=\"g\">\n", esc(title));
        for (src, alt) in figs {
            h += &format!("<a href=\"{src}\"><img src=\"{src}\" alt=\"{alt}\"></a>\n");
        }
        h += "</div>\n";
    }
    h + "</body></html>\n"
}

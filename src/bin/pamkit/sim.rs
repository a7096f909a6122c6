//! `pamkit sim`: closed-loop runs of the planner on a scene, `report.json` and one SVG per seed, or the
//! Fig. 9 horizon sweep (`--sweep-horizon`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{bail, ensure, Context};
use clap::{Args as ClapArgs, ValueEnum};
use pamkit::describe::{ObjectDesc, RobotDesc, SceneDesc};
use pamkit::model::{compile, CompileOptions, Truth};
use pamkit::plan::{LegStrategy, Planner, PlannerSettings, PlannerSettingsBuilder};
use pamkit::sim::{
    path_r2, run_seeds, run_svg, shortest_path_length, ModelChoice, Report, SeedReport, SimRun, SimSettings, Simulator,
};

/// The leg strategy flag.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq)]
pub enum StrategyArg {
    /// One MIQP with leg binaries.
    Binaries,
    /// One MIQP per leg (Algorithm 1).
    Enumerate,
}

impl StrategyArg {
    fn strategy(self) -> LegStrategy {
        match self {
            StrategyArg::Binaries => LegStrategy::Binaries,
            StrategyArg::Enumerate => LegStrategy::Enumerate,
        }
    }
    fn name(self) -> &'static str {
        match self {
            StrategyArg::Binaries => "binaries",
            StrategyArg::Enumerate => "enumerate",
        }
    }
}

/// The flags shared by `sim` and `miqp export`: what is simulated and how the planner plans.
#[derive(ClapArgs, Debug, Clone)]
pub struct Common {
    /// The object file.
    #[arg(long)]
    pub object: PathBuf,
    /// The scene file.
    #[arg(long)]
    pub scene: PathBuf,
    /// The robot file.
    #[arg(long, default_value = "robots/pam.yaml")]
    pub robot: PathBuf,
    /// The planner's parameters: `prior`, `truth`, or a posterior.yaml written by `pamkit learn`.
    #[arg(long, default_value = "truth")]
    pub model: String,
    /// The true parameters the simulated object moves by (a truth file).
    #[arg(long)]
    pub truth: PathBuf,
    /// MPC horizon (steps).
    #[arg(long, default_value_t = 10)]
    pub horizon: usize,
    /// Leg strategy.
    #[arg(long, value_enum, default_value_t = StrategyArg::Binaries)]
    pub strategy: StrategyArg,
    /// Wall-clock limit of each MIQP (ms).
    #[arg(long, default_value_t = 500.0)]
    pub time_limit_ms: f64,
    /// Simulated-time limit of a run (s).
    #[arg(long, default_value_t = 300.0)]
    pub max_time: f64,
    /// Process noise sd per `1 / noise-hz` seconds on the linear velocities (m/s); default: the truth
    /// file's `noise_v` when positive, else 0.003.
    #[arg(long)]
    pub noise_v: Option<f64>,
    /// Process noise sd per `1 / noise-hz` seconds on the angular velocity (rad/s); default: the truth
    /// file's `noise_w` when positive, else 0.01.
    #[arg(long)]
    pub noise_w: Option<f64>,
    /// The rate the noise sds are stated for (Hz): the spread per second stays the same at any
    /// `--fine-hz`. 1200 is the trial generator's rate (`SimSettings::noise_hz`).
    #[arg(long, default_value_t = 120.0)]
    pub noise_hz: f64,
    /// Before changing legs, or letting go after the clearance guard stopped a push or pull, the robot
    /// brakes the object with the leg it holds for at most this long (s); 0 releases at once and lets
    /// the object roll on.
    #[arg(long, default_value_t = 3.0)]
    pub brake_time: f64,
    /// Fine integration rate of the true object (Hz).
    #[arg(long, default_value_t = 120.0)]
    pub fine_hz: f64,
    /// Keep the robot's disc at its grasp poses clear: linear rows in the MIQP and the exact check of
    /// the executed step's grasp poses. `false` turns both off (`miqp export` writes the problems
    /// without the rows, so compare an export with `--robot-clearance false`).
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub robot_clearance: bool,
    /// Keep the held leg's force in the directions the base can swing to in time
    /// (`PlannerSettings::force_cone`). `false` (the default) lets the force turn freely between MPC
    /// steps: the executor's stiff gripper passes a sideways force to the leg.
    #[arg(long, default_value_t = false, action = clap::ArgAction::Set)]
    pub force_cone: bool,
    /// Holding nothing, aim the robot's way to a leg at where the leg will be when it gets there
    /// (`PlannerSettings::intercept`). `false`: at where the leg is now.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub intercept: bool,
    /// Threads of each MIQP search, 1 or 2 (`PlannerSettings::miqp_threads`): with 2 a helper thread
    /// solves relaxations ahead. The plans are the same; only the MIQP times differ. Default 2 with
    /// `--jobs 1`, else 1 (the jobs keep the cores busy).
    #[arg(long)]
    pub miqp_threads: Option<usize>,
    /// Holding nothing, drive the way to a grasp for at most one MPC step and plan it again from there
    /// (`SimSettings::replan_travel`). `false`: drive the whole way first.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub replan_travel: bool,
    /// Static friction holds an untouched object at rest: no process noise while the robot holds no
    /// leg and the object is at rest (`SimSettings::hold_at_rest`). `false`: the noise moves the
    /// untouched object too.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub hold_at_rest: bool,
}

/// Everything a run needs, loaded and checked.
pub struct Setup {
    pub object: ObjectDesc,
    pub scene: SceneDesc,
    pub sim: Simulator,
    pub planner: Planner,
}

fn positive(flag: &str, v: f64) -> anyhow::Result<()> {
    ensure!(v.is_finite() && v > 0.0, "{flag} must be a positive number, not {v}");
    Ok(())
}

impl Common {
    /// Loads the files and builds the simulator and the planner for `horizon` with `choice`.
    pub fn setup(&self, horizon: usize, choice: &ModelChoice) -> anyhow::Result<Setup> {
        ensure!(
            (1..=200).contains(&horizon),
            "--horizon must be in 1..=200, not {horizon}"
        );
        positive("--time-limit-ms", self.time_limit_ms)?;
        let threads = self.miqp_threads.unwrap_or(PlannerSettings::default().miqp_threads);
        ensure!(
            (1..=2).contains(&threads),
            "--miqp-threads must be 1 or 2 (the search and at most one helper thread), not {threads}"
        );
        positive("--max-time", self.max_time)?;
        positive("--fine-hz", self.fine_hz)?;
        positive("--noise-hz", self.noise_hz)?;
        ensure!(
            self.brake_time.is_finite() && self.brake_time >= 0.0,
            "--brake-time must be a number of seconds >= 0, not {}",
            self.brake_time
        );
        let object =
            ObjectDesc::from_path(&self.object).with_context(|| format!("--object {}", self.object.display()))?;
        let scene = SceneDesc::from_path(&self.scene).with_context(|| format!("--scene {}", self.scene.display()))?;
        let robot = RobotDesc::from_path(&self.robot).with_context(|| format!("--robot {}", self.robot.display()))?;
        let truth = Truth::from_path(&self.truth).with_context(|| format!("--truth {}", self.truth.display()))?;
        let model = compile(&object, &CompileOptions::default())?;
        let truth_theta = truth
            .theta(&model, &self.truth)
            .with_context(|| format!("--truth {}", self.truth.display()))?;
        let theta = choice
            .theta(&model, &truth_theta)
            .with_context(|| format!("--model {}", choice.label()))?;
        let tp = |k: &str| truth.params.get(k).copied().filter(|v| *v > 0.0);
        let mut ss = SimSettings {
            fine_dt: 1.0 / self.fine_hz,
            max_time: self.max_time,
            brake_time: self.brake_time,
            replan_travel: self.replan_travel,
            hold_at_rest: self.hold_at_rest,
            noise_hz: self.noise_hz,
            ..SimSettings::default()
        };
        ss.noise_v = self.noise_v.or(tp("noise_v")).unwrap_or(ss.noise_v);
        ss.noise_w = self.noise_w.or(tp("noise_w")).unwrap_or(ss.noise_w);
        for (flag, v) in [("--noise-v", ss.noise_v), ("--noise-w", ss.noise_w)] {
            ensure!(v.is_finite() && v >= 0.0, "{flag} must be a number >= 0, not {v}");
        }
        let settings = PlannerSettingsBuilder::new()
            .horizon(horizon)
            .strategy(self.strategy.strategy())
            .time_limit(Duration::from_secs_f64(self.time_limit_ms / 1e3))
            .robot_clearance(self.robot_clearance)
            .force_cone(self.force_cone)
            .intercept(self.intercept)
            .miqp_threads(threads)
            .robot_check_steps(usize::from(self.robot_clearance))
            .build()
            .map_err(|e| anyhow::anyhow!("planner settings: {e}"))?;
        ss.dt = settings.dt;
        let planner = Planner::new(model.clone(), theta, &robot, &object, &scene, settings);
        let sim = Simulator::new(&scene, &object, &robot, model, truth_theta, ss)?;
        Ok(Setup {
            object,
            scene,
            sim,
            planner,
        })
    }
}

/// Arguments of `sim`.
#[derive(ClapArgs, Debug)]
pub struct Args {
    #[command(flatten)]
    common: Common,
    /// Number of seeds (runs), seeds `first_seed ..`.
    #[arg(long, default_value_t = 20)]
    seeds: u64,
    /// The first seed.
    #[arg(long, default_value_t = 0)]
    first_seed: u64,
    /// Seeds run in parallel (MIQP times are measured per run; use 1 for timing).
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Instead of one report: run horizons (comma-separated, e.g. `5,7,10,15`) with the prior, the
    /// `--model` posterior (if a file) and the truth, and write the R-squared table of Fig. 9.
    #[arg(long)]
    sweep_horizon: Option<String>,
    /// Output folder (created if missing).
    #[arg(long)]
    out: PathBuf,
}

fn write(path: &Path, text: &str) -> anyhow::Result<()> {
    pamkit::atomic::write_bytes(path, text.as_bytes()).with_context(|| format!("writing {}", path.display()))
}

fn steps_csv(run: &SimRun) -> String {
    let mut s = String::from(
        "k,t,x,y,theta,vx,vy,omega,leg,fx,fy,solve_ms,nodes,travel,brake,duration,clearance,robot_clearance,robot_lag,stay_put\n",
    );
    for r in &run.steps {
        let st = r.state;
        s += &format!(
            "{},{:.4},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{},{:.4},{:.4},{:.4},{},{:.4},{:.4},{:.4},{:.5},{:.5},{:.4},\"{}\"\n",
            r.k,
            r.t,
            st[0],
            st[1],
            st[2],
            st[3],
            st[4],
            st[5],
            r.leg.map_or(String::new(), |l| l.to_string()),
            r.force[0],
            r.force[1],
            r.solve_ms,
            r.nodes,
            r.travel,
            r.brake,
            r.duration,
            r.clearance,
            r.robot_clearance,
            r.robot_lag,
            r.stay_put.as_deref().unwrap_or("").replace('"', "'")
        );
    }
    s
}

fn parse_horizons(s: &str) -> anyhow::Result<Vec<usize>> {
    let v: Result<Vec<usize>, _> = s.split(',').map(|x| x.trim().parse::<usize>()).collect();
    match v {
        Ok(v) if !v.is_empty() && v.iter().all(|h| (1..=200).contains(h)) => Ok(v),
        _ => bail!("--sweep-horizon must be a comma-separated list of horizons in 1..=200 (e.g. 5,7,10,15), not `{s}`"),
    }
}

/// Run the command.
pub fn run(mut args: Args) -> anyhow::Result<ExitCode> {
    ensure!(args.seeds >= 1, "--seeds must be at least 1");
    ensure!(
        (1..=64).contains(&args.jobs),
        "--jobs must be in 1..=64, not {}",
        args.jobs
    );
    let choice = ModelChoice::parse(&args.common.model);
    if args.jobs > 1 {
        // the jobs keep the cores busy: a helper thread per search would only take turns with them
        args.common.miqp_threads.get_or_insert(1);
    }
    let seeds: Vec<u64> = (args.first_seed..args.first_seed + args.seeds).collect();
    if let Some(list) = &args.sweep_horizon {
        let hs = parse_horizons(list)?;
        std::fs::create_dir_all(&args.out).with_context(|| format!("creating --out {}", args.out.display()))?;
        return sweep(&args, &hs, &choice, &seeds);
    }
    let setup = args.common.setup(args.common.horizon, &choice)?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating --out {}", args.out.display()))?;
    let runs = run_seeds(&setup.sim, &setup.planner, &seeds, args.jobs)?;
    let shortest = shortest_path_length(&setup.scene, &setup.object);
    let per_seed: Vec<SeedReport> = runs.iter().map(|r| SeedReport::new(r, shortest)).collect();
    for (r, s) in runs.iter().zip(&per_seed) {
        let title = format!(
            "{} seed {}: {} in {:.0} s, {} collisions, {} leg changes",
            setup.scene.file.name,
            r.seed,
            if s.reached { "reached" } else { &s.stop },
            s.time_s,
            s.collisions,
            s.leg_changes
        );
        write(
            &args.out.join(format!("seed_{}.svg", r.seed)),
            &run_svg(&setup.scene, &setup.object, r, &title),
        )?;
        write(&args.out.join(format!("seed_{}_steps.csv", r.seed)), &steps_csv(r))?;
    }
    let report = Report::new(
        (
            &setup.object.file.name,
            &setup.scene.file.name,
            &choice.label(),
            args.common.strategy.name(),
        ),
        args.common.horizon,
        setup.planner.settings().dt,
        &runs,
        per_seed,
    );
    write(
        &args.out.join("report.json"),
        &(serde_json::to_string_pretty(&report)? + "\n"),
    )?;
    crate::out::println(&format!(
        "{} / {} / {} / h={}: success {:.0}% ({} of {}), {} collisions ({} object, {} robot), steps (1 s) median {:.1} max {:.1}, path ratio max {}, min clearance {:.3} m, base beyond its wheels {} fine steps (max lag {:.3} m), {} approaches and {} pushes stopped by the clearance guard, MIQP per step {}; wrote {}",
        report.scene,
        report.model,
        report.strategy,
        report.horizon,
        report.success_rate * 100.0,
        report.per_seed.iter().filter(|s| s.reached).count(),
        report.seeds,
        report.collisions,
        report.object_collisions,
        report.robot_collisions,
        report.steps_1s_median,
        report.steps_1s_max,
        report.path_ratio_max.map_or("n/a".into(), |r| format!("{r:.3}")),
        report.min_clearance,
        report.robot_speed_violations,
        report.robot_max_lag,
        report.blocked_approaches,
        report.crowded_stops,
        solve_summary(&report.solve_ms),
        args.out.display()
    ));
    Ok(ExitCode::SUCCESS)
}

/// The MIQP time per step for the summary line: `p50 .. ms p99 .. ms max .. ms`, or `n/a (no MIQP
/// solved)` when the planner never solved one (it stayed put from the start).
fn solve_summary(s: &pamkit::sim::SolveSummary) -> String {
    if s.p50.is_finite() {
        format!("p50 {:.2} ms p99 {:.2} ms max {:.2} ms", s.p50, s.p99, s.max)
    } else {
        "n/a (no MIQP solved)".into()
    }
}

fn sweep(args: &Args, hs: &[usize], choice: &ModelChoice, seeds: &[u64]) -> anyhow::Result<ExitCode> {
    let mut models = vec![ModelChoice::Prior];
    if let ModelChoice::Posterior(_) = choice {
        models.push(choice.clone());
    }
    models.push(ModelChoice::Truth);
    let mut rows = Vec::new();
    let mut csv = String::from("horizon,model,r2_mean,r2_min,success_rate\n");
    for &h in hs {
        let truth_setup = args.common.setup(h, &ModelChoice::Truth)?;
        let truth_runs = run_seeds(&truth_setup.sim, &truth_setup.planner, seeds, args.jobs)?;
        for m in &models {
            let runs = if *m == ModelChoice::Truth {
                truth_runs.clone()
            } else {
                let s = args.common.setup(h, m)?;
                run_seeds(&s.sim, &s.planner, seeds, args.jobs)?
            };
            let r2: Vec<f64> = runs
                .iter()
                .zip(&truth_runs)
                .map(|(a, b)| path_r2(&a.path(), &b.path()))
                .collect();
            let mean = r2.iter().sum::<f64>() / r2.len() as f64;
            let min = r2.iter().copied().fold(f64::INFINITY, f64::min);
            let success = runs.iter().filter(|r| r.reached()).count() as f64 / runs.len() as f64;
            csv += &format!("{h},{},{mean:.4},{min:.4},{success:.3}\n", m.label());
            rows.push(
                serde_json::json!({"horizon": h, "model": m.label(), "r2_mean": mean, "r2_min": min,
                "r2_per_seed": r2, "success_rate": success}),
            );
        }
    }
    let json = serde_json::json!({"scene": args.common.scene.display().to_string(), "strategy": args.common.strategy.name(),
        "seeds": seeds.len(), "reference": "truth", "rows": rows});
    write(
        &args.out.join("sweep.json"),
        &(serde_json::to_string_pretty(&json)? + "\n"),
    )?;
    write(&args.out.join("sweep.csv"), &csv)?;
    let mut table = format!(
        "R-squared of each model's path against the true model's ({} seeds)\n{:>8}",
        seeds.len(),
        "horizon"
    );
    for m in &models {
        table += &format!("  {:>24}", m.label());
    }
    for &h in hs {
        table += &format!("\n{h:>8}");
        for m in &models {
            let r = rows
                .iter()
                .find(|r| r["horizon"] == h && r["model"] == m.label().as_str());
            table += &format!("  {:>24.4}", r.and_then(|r| r["r2_mean"].as_f64()).unwrap_or(f64::NAN));
        }
    }
    crate::out::println(&table);
    Ok(ExitCode::SUCCESS)
}

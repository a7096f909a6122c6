//! `pamkit bench planner`: runs the planner's closed loop on a scene (the true model moves the object
//! by its rigid-body `step` at 10 ms with the plan's first force, no noise) and prints the MIQP time per
//! MPC step (all of a step's MIQPs together): median, p99 and max per run, and the median over runs.

use std::path::Path;
use std::time::Instant;

use pamkit::describe::{ObjectDesc, RobotDesc, SceneDesc};
use pamkit::model::{grasp_world, CompiledModel};
use pamkit::plan::{LegStrategy, Planner, PlannerSettingsBuilder};

/// Planner settings to override (the defaults otherwise).
#[derive(Debug, Clone, Default)]
pub struct Tune {
    /// [`pamkit::plan::PlannerSettings::strong_branching`].
    pub strong_branching: Option<usize>,
    /// [`pamkit::plan::PlannerSettings::seed_binaries`].
    pub seed_binaries: Option<bool>,
    /// [`pamkit::plan::PlannerSettings::lazy_reach`].
    pub lazy_reach: Option<f64>,
    /// [`pamkit::plan::PlannerSettings::cover_branching`].
    pub cover_branching: Option<bool>,
    /// [`pamkit::plan::PlannerSettings::rounding_frequency`].
    pub rounding_frequency: Option<u64>,
    /// [`pamkit::plan::PlannerSettings::miqp_threads`].
    pub miqp_threads: Option<usize>,
    /// [`pamkit::plan::PlannerSettings::equilibrate`].
    pub equilibrate: Option<bool>,
}

/// One closed-loop run's record.
pub struct LoopRun {
    /// Whether the goal region was reached.
    pub reached: bool,
    /// Steps at which the planner stayed put.
    pub stay_puts: usize,
    /// MIQP time per step (ms).
    pub miqp_ms: Vec<f64>,
    /// Whole `plan` call per step (ms): problem build, linearisation and the MIQPs.
    pub plan_ms: Vec<f64>,
    /// B&B nodes per step (all MIQPs).
    pub nodes: Vec<u64>,
    /// Convex solves per step (all MIQPs).
    pub relaxations: Vec<u64>,
    /// Steps whose MIQP hit a limit.
    pub limits: usize,
    /// Why the planner stayed put, per such step (step index, reason).
    pub stay_reasons: Vec<(usize, String)>,
}

/// `q`-quantile of `v` by the nearest rank.
pub fn quantile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * q).round() as usize]
}

/// Runs one closed loop of at most `max_steps` steps.
#[allow(clippy::too_many_arguments)]
pub fn closed_loop(
    model: &CompiledModel,
    theta: &[f64],
    robot: &RobotDesc,
    object: &ObjectDesc,
    scene: &SceneDesc,
    strategy: LegStrategy,
    horizon: usize,
    max_steps: usize,
    tune: &Tune,
) -> anyhow::Result<LoopRun> {
    let mut b = PlannerSettingsBuilder::new().strategy(strategy).horizon(horizon);
    if let Some(v) = tune.strong_branching {
        b = b.strong_branching(v);
    }
    if let Some(v) = tune.seed_binaries {
        b = b.seed_binaries(v);
    }
    if let Some(v) = tune.lazy_reach {
        b = b.lazy_reach(v);
    }
    if let Some(v) = tune.cover_branching {
        b = b.cover_branching(v);
    }
    if let Some(v) = tune.rounding_frequency {
        b = b.rounding_frequency(v);
    }
    if let Some(v) = tune.miqp_threads {
        b = b.miqp_threads(v);
    }
    if let Some(v) = tune.equilibrate {
        b = b.equilibrate(v);
    }
    let settings = b.build().map_err(anyhow::Error::msg)?;
    let dt = settings.dt;
    let mut p = Planner::new(model.clone(), theta.to_vec(), robot, object, scene, settings);
    let st = scene.file.object.start;
    let mut s = [st[0], st[1], st[2], 0.0, 0.0, 0.0];
    let mut rpose = scene.file.robot.start;
    let mut grasped = None;
    let goal = scene.file.goal.pose;
    let tol = &scene.file.goal.tolerance;
    let mut run = LoopRun {
        reached: false,
        stay_puts: 0,
        miqp_ms: Vec::new(),
        plan_ms: Vec::new(),
        nodes: Vec::new(),
        relaxations: Vec::new(),
        limits: 0,
        stay_reasons: Vec::new(),
    };
    for k in 0..max_steps {
        let t0 = Instant::now();
        let plan = p.plan(&s, &rpose, grasped);
        run.plan_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        run.miqp_ms.push(plan.stats.iter().map(|x| x.time_s * 1e3).sum());
        run.nodes.push(plan.stats.iter().map(|x| x.nodes).sum());
        run.relaxations.push(plan.stats.iter().map(|x| x.relaxations).sum());
        run.limits += usize::from(plan.stats.iter().any(|x| {
            matches!(
                x.status,
                pamkit::miqp::Status::LimitWithIncumbent { .. } | pamkit::miqp::Status::LimitNoIncumbent { .. }
            )
        }));
        let Some(leg_idx) = plan.leg.filter(|_| plan.is_ok()) else {
            run.stay_puts += 1;
            if let pamkit::plan::PlanStatus::StayPut { reason } = &plan.status {
                run.stay_reasons.push((k, reason.clone()));
            }
            // staying put: the object coasts with zero force
            let n = 50;
            for _ in 0..n {
                let g = grasp_world(&s, [0.0, 0.0]);
                s = model.step(theta, &s, [0.0, 0.0], g, dt / n as f64)?;
            }
            continue;
        };
        // a new grasp stands at the plan's grasp pose; a held leg's base is carried with the leg on its
        // line (the executor's force tracking does not swing it, as the planner models it)
        let held = grasped == Some(leg_idx);
        grasped = Some(leg_idx);
        if !held {
            rpose = plan.grasp_pose.unwrap_or(rpose);
        }
        let leg = &object.legs[leg_idx];
        let before = grasp_world(&s, leg.at);
        let n = 50;
        for _ in 0..n {
            let g = grasp_world(&s, leg.at);
            s = model.step(theta, &s, plan.force, g, dt / n as f64)?;
        }
        if held {
            let after = grasp_world(&s, leg.at);
            rpose = [
                rpose[0] + after[0] - before[0],
                rpose[1] + after[1] - before[1],
                rpose[2],
            ];
        }
        let dh = (s[2] - goal[2] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        if (s[0] - goal[0]).hypot(s[1] - goal[1]) <= tol.position && dh.abs() <= tol.heading {
            run.reached = true;
            break;
        }
    }
    Ok(run)
}

/// Prints the Markdown report of `runs` closed loops per strategy on `scene_path`.
#[allow(clippy::too_many_arguments)]
pub fn report(
    model: &CompiledModel,
    theta: &[f64],
    robot: &RobotDesc,
    object: &ObjectDesc,
    scene_path: &Path,
    strategies: &[LegStrategy],
    horizon: usize,
    max_steps: usize,
    runs: usize,
    tune: &Tune,
) -> anyhow::Result<()> {
    let scene = SceneDesc::from_path(scene_path)?;
    println!(
        "scene {}, horizon {horizon}, {runs} runs, {tune:?}, load average at start: {}",
        scene_path.display(),
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    println!(
        "| strategy | run | reached | steps | stay put | limit hit | MIQP median (ms) | p99 (ms) | max (ms) | plan() median (ms) | nodes median / max | convex solves median / max | ms per solve |"
    );
    println!("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for &strategy in strategies {
        let mut med = Vec::new();
        let mut p99 = Vec::new();
        let mut max = Vec::new();
        for r in 0..runs {
            let run = closed_loop(model, theta, robot, object, &scene, strategy, horizon, max_steps, tune)?;
            let nodes: Vec<f64> = run.nodes.iter().map(|&n| n as f64).collect();
            let solves: Vec<f64> = run.relaxations.iter().map(|&n| n as f64).collect();
            // MIQP time over convex solves, all steps together
            let per_solve = run.miqp_ms.iter().sum::<f64>() / solves.iter().sum::<f64>().max(1.0);
            let (a, b, c) = (
                quantile(&run.miqp_ms, 0.5),
                quantile(&run.miqp_ms, 0.99),
                quantile(&run.miqp_ms, 1.0),
            );
            println!(
                "| {strategy:?} | {} | {} | {} | {} | {} | {a:.2} | {b:.2} | {c:.2} | {:.2} | {:.0} / {:.0} | {:.0} / {:.0} | {per_solve:.3} |",
                r + 1,
                run.reached,
                run.miqp_ms.len(),
                run.stay_puts,
                run.limits,
                quantile(&run.plan_ms, 0.5),
                quantile(&nodes, 0.5),
                quantile(&nodes, 1.0),
                quantile(&solves, 0.5),
                quantile(&solves, 1.0),
            );
            for (k, why) in &run.stay_reasons {
                eprintln!("{strategy:?} run {}: stayed put at step {k}: {why}", r + 1);
            }
            med.push(a);
            p99.push(b);
            max.push(c);
        }
        println!(
            "| {strategy:?} | median of runs | | | | | {:.2} | {:.2} | {:.2} | | | | |",
            quantile(&med, 0.5),
            quantile(&p99, 0.5),
            quantile(&max, 0.5)
        );
    }
    Ok(())
}

//! `pamkit run`: the planner's loop on PAM (or, with `--emulate`, on emulators with the object moved
//! by its true model): grasp, push or pull, re-grasp, stop at the goal.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use clap::Args as ClapArgs;
use pamkit::describe::{ObjectDesc, RobotDesc, SceneDesc};
use pamkit::learn::output::PosteriorFile;
use pamkit::model::{compile, CompileOptions, Truth};
use pamkit::plan::{LegStrategy, Planner, PlannerSettingsBuilder};
use pamkit::robot::emulated::{self, RigSetup};
use pamkit::robot::run::{deliver, RunEnd};
use pamkit::robot::session::connect;

/// Arguments of `run`.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The robot file.
    #[arg(long, default_value = "robots/pam.yaml")]
    robot: PathBuf,
    /// The object file.
    #[arg(long)]
    object: PathBuf,
    /// The scene (obstacles, starts, goal).
    #[arg(long)]
    scene: PathBuf,
    /// A `posterior.yaml` from `pamkit learn`: the planner uses its posterior means.
    #[arg(long)]
    posterior: Option<PathBuf>,
    /// `truth`: plan with the parameters of `--truth` instead of a posterior.
    #[arg(long)]
    model: Option<String>,
    /// The truth file: the emulated object's parameters (with `--emulate`), or the planner's with
    /// `--model truth`.
    #[arg(long)]
    truth: Option<PathBuf>,
    /// Run on emulators (the object moves by its model with the parameters of `--truth`).
    #[arg(long)]
    emulate: bool,
    /// With `--emulate`: run the emulators on the wall clock, as hardware runs, instead of the
    /// simulated clock the control loop advances (slower, and a busy machine changes the run).
    #[arg(long, requires = "emulate")]
    real_time: bool,
    /// Leg strategy: enumerate or binaries.
    #[arg(long, default_value = "enumerate")]
    strategy: String,
    /// MPC steps at most (each piece of a way to a grasp driven in one step counts as one).
    #[arg(long, default_value_t = 400)]
    max_steps: usize,
    /// Holding nothing, drive the way to a grasp for at most one MPC step and plan it again from
    /// there. `false`: drive the whole way first.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    replan_travel: bool,
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let robot = RobotDesc::from_path(&args.robot)?;
    let object = ObjectDesc::from_path(&args.object)?;
    let scene = SceneDesc::from_path(&args.scene)?;
    let model = compile(&object, &CompileOptions::default())?;
    let truth = match &args.truth {
        Some(p) => Some((Truth::from_path(p)?, p.clone())),
        None => None,
    };
    let theta_plan = match (&args.posterior, args.model.as_deref()) {
        (Some(p), None) => {
            let post = PosteriorFile::from_path(p).with_context(|| format!("reading {}", p.display()))?;
            model.theta_from_map(&post.means())?
        }
        (None, Some("truth")) => {
            let (t, p) = truth.as_ref().context("--model truth needs --truth FILE")?;
            t.theta(&model, p)?
        }
        (None, Some(m)) => bail!("--model takes `truth`, got `{m}` (or give --posterior FILE)"),
        (Some(_), Some(_)) => bail!("give one of --posterior and --model"),
        (None, None) => bail!("the planner needs --posterior FILE (from pamkit learn) or --model truth"),
    };
    let strategy = match args.strategy.as_str() {
        "enumerate" => LegStrategy::Enumerate,
        "binaries" => LegStrategy::Binaries,
        s => bail!("--strategy takes enumerate or binaries, got `{s}`"),
    };
    let settings = PlannerSettingsBuilder::new()
        .strategy(strategy)
        .build()
        .map_err(anyhow::Error::msg)?;
    let mut planner = Planner::new(model.clone(), theta_plan, &robot, &object, &scene, settings);
    let (rig, mut pam) = if args.emulate {
        let (t, p) = truth
            .as_ref()
            .context("--emulate needs --truth FILE (the object's true parameters)")?;
        // the emulators start the object and the robot at the scene's start poses
        let world = pamkit::sim::World::new(&scene, &object.footprint, robot.file.base.radius)?;
        pamkit::sim::check_starts(&scene, object.name(), &world)?;
        let (rig, pam) = emulated::start(RigSetup {
            robot: robot.clone(),
            object: object.clone(),
            theta: t.theta(&model, p)?,
            model,
            scene: Some(scene.clone()),
            object_start: scene.file.object.start,
            robot_start: scene.file.robot.start,
            simulated_clock: !args.real_time,
        })?;
        (Some(rig), pam)
    } else {
        (None, connect(&robot, object.name())?)
    };
    pam.base.watch_ctrl_c()?;
    if !args.emulate || args.real_time {
        // the control loop runs the watchdogs: on the wall clock it must get a core when it needs one
        if !pamkit::robot::safety::realtime_priority() {
            crate::out::println(
                "note: no real-time priority for the control loop (needs root or an rtprio limit); \
                 a busy machine can delay its stops",
            );
        }
    }
    let result = deliver(
        &mut pam,
        &mut planner,
        &object,
        &scene,
        args.max_steps,
        args.replan_travel,
        |k, s, leg| {
            crate::out::println(&format!(
                "step {k}: object ({:.3}, {:.3}, {:.3}), leg {}",
                s[0],
                s[1],
                s[2],
                leg.map(|l| object.legs[l].name.as_str()).unwrap_or("-")
            ))
        },
    );
    let _ = pam.shutdown();
    let (end, steps, fault) = match &result {
        Ok(r) => (format!("{:?}", r.end), r.steps.to_string(), "none".to_string()),
        Err(e) => ("Fault".to_string(), "-".to_string(), e.to_string()),
    };
    if let Ok(report) = &result {
        let mut times = report.plan_times.clone();
        times.sort_by(f64::total_cmp);
        let median = times.get(times.len() / 2).copied().unwrap_or(0.0);
        crate::out::println(&format!(
            "{:?} after {} steps and {} grasps ({} stopped early near an obstacle, {} stayed put, {} ended on the way to a grasp): {:.3} m and {:.3} rad from the goal; planning median {:.0} ms per step",
            report.end,
            report.steps,
            report.grasps,
            report.crowded_stops,
            report.stay_puts,
            report.replanned_travels,
            report.distance,
            report.heading_error,
            median * 1e3
        ));
    }
    let reached = matches!(&result, Ok(r) if r.end == RunEnd::Delivered);
    let mut collision = None;
    let world = match &rig {
        Some(rig) => {
            let w = rig.world.state();
            collision = w.collision.clone();
            format!(
                ", collisions: {}, min clearance {:.3} m, peak load {:.1} N ({:.1} s emulated)",
                if w.collision.is_some() { 1 } else { 0 },
                w.min_clearance,
                w.peak_load,
                w.time
            )
        }
        None => String::new(),
    };
    crate::out::println(&format!(
        "summary: reached {reached} ({end}), steps {steps}{world}, faults: {fault}"
    ));
    if let Some(c) = collision {
        crate::out::println(&format!("collision: {c}"));
    }
    result.context("run stopped (the base is stopped and latched)")?;
    Ok(if reached && collision_free(&rig) {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn collision_free(rig: &Option<pamkit::robot::emulated::EmulatedRig>) -> bool {
    rig.as_ref()
        .map(|r| r.world.state().collision.is_none())
        .unwrap_or(true)
}

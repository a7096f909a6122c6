//! A new object for pamkit, without touching the library: a shower chair on four swivel casters.
//!
//! The example
//! 1. declares the chair in a YAML string (exactly what `objects/shower_chair.yaml` would hold) and
//!    builds the same object in code from the `pamkit::describe` types, and checks both against the
//!    PAM robot file (which legs the gripper can hold);
//! 2. compiles the model and simulates trials of the paper's data collection from true parameters
//!    chosen here (`pamkit::model::simulate_trials`);
//! 3. learns the posterior with NUTS on short settings (`pamkit::learn::fit`) and prints it next to
//!    the truth;
//! 4. builds a planner with the posterior mean in a small room (a scene in a YAML string), takes one
//!    MPC step and applies its force to the *true* chair for one step.
//!
//! It takes one step, not the closed loop to the goal: `pamkit::sim::Scenario` (or `pamkit sim`) runs
//! the whole delivery, as `examples/walker_sim.rs` and `tests/e2e_new_object.rs` show.
//!
//! Run: `cargo run --release --example custom_object`

use std::collections::BTreeMap;
use std::error::Error;
use std::path::Path;
use std::time::Instant;

use pamkit::describe::{
    summarize_object, Contact, Footprint, Leg, ModelFamily, ModelSpec, ObjectDesc, ObjectFile, PriorSpec, RobotDesc,
    SceneDesc, Wheel,
};
use pamkit::learn::{fit, LearnSettings};
use pamkit::model::{compile, grasp_world, simulate_trials, CompileOptions, SimOptions, Truth, TruthNoise};
use pamkit::plan::{LegStrategy, PlanStatus, Planner, PlannerSettingsBuilder};

/// The chair as an object file. Every key is in `docs/FORMATS.md`; unknown keys are errors.
const CHAIR_YAML: &str = "\
name: shower_chair
category: chair
description: Shower chair on four swivel casters.
footprint: {box: [0.50, 0.50]}
height: 0.9
legs:
  - {name: front_left,  at: [0.21, 0.21],   diameter: 0.032, contact: caster, wheel: {diameter: 0.06}}
  - {name: front_right, at: [0.21, -0.21],  diameter: 0.032, contact: caster, wheel: {diameter: 0.06}}
  - {name: rear_left,   at: [-0.21, 0.21],  diameter: 0.032, contact: caster, wheel: {diameter: 0.06}}
  - {name: rear_right,  at: [-0.21, -0.21], diameter: 0.032, contact: caster, wheel: {diameter: 0.06}}
model: {family: point_mass_on_wheel}
priors:
  mass:        {mean: 10.0, sd: 5.0, bounds: [1.0, 50.0]}
  inertia:     {mean: 0.8, sd: 0.8, bounds: [0.02, 10.0]}
  com_x:       {mean: 0.0, sd: 0.05}
  com_y:       {mean: 0.0, sd: 0.05}
  mu_x:        {mean: 10.0, sd: 10.0, bounds: [0.0, 100.0]}
  mu_y:        {mean: 10.0, sd: 10.0, bounds: [0.0, 100.0]}
  wheel_angle: {fixed: 0.0}
  noise_v:     {half_normal: 0.05}
  noise_w:     {half_normal: 0.2}
";

/// A small bathroom: the chair must get around a washbasin cabinet.
const ROOM_YAML: &str = "\
name: bathroom
room: {min: [0.0, 0.0], max: [4.0, 3.0]}
obstacles:
  - {name: cabinet, box: {center: [2.0, 1.4], size: [0.6, 0.8], yaw: 0.0}}
object: {start: [0.8, 1.4, 0.0]}
robot:  {start: [0.3, 0.6, 0.0]}
goal:   {pose: [3.2, 1.4, 0.0], tolerance: {position: 0.2, heading: 0.3}}
";

/// The same chair built in code.
fn chair_in_code() -> ObjectFile {
    let caster = |name: &str, x: f64, y: f64| Leg {
        name: name.to_string(),
        at: [x, y],
        diameter: 0.032,
        contact: Contact::Caster,
        wheel: Some(Wheel {
            diameter: 0.06,
            axis_deg: 0.0,
        }),
    };
    let normal = |mean: f64, sd: f64, bounds: Option<[f64; 2]>| PriorSpec {
        mean: Some(mean),
        sd: Some(sd),
        bounds,
        ..PriorSpec::default()
    };
    let mut priors = BTreeMap::new();
    priors.insert("mass".to_string(), normal(10.0, 5.0, Some([1.0, 50.0])));
    priors.insert("inertia".to_string(), normal(0.8, 0.8, Some([0.02, 10.0])));
    priors.insert("com_x".to_string(), normal(0.0, 0.05, None));
    priors.insert("com_y".to_string(), normal(0.0, 0.05, None));
    priors.insert("mu_x".to_string(), normal(10.0, 10.0, Some([0.0, 100.0])));
    priors.insert("mu_y".to_string(), normal(10.0, 10.0, Some([0.0, 100.0])));
    priors.insert(
        "wheel_angle".to_string(),
        PriorSpec {
            fixed: Some(0.0),
            ..PriorSpec::default()
        },
    );
    for (name, scale) in [("noise_v", 0.05), ("noise_w", 0.2)] {
        let spec = PriorSpec {
            half_normal: Some(scale),
            ..PriorSpec::default()
        };
        priors.insert(name.to_string(), spec);
    }
    ObjectFile {
        name: "shower_chair".into(),
        category: Some("chair".into()),
        description: Some("Shower chair on four swivel casters.".into()),
        urdf: None,
        footprint: Some(Footprint {
            box_: Some([0.5, 0.5]),
            polygon: None,
        }),
        height: Some(0.9),
        legs: Some(vec![
            caster("front_left", 0.21, 0.21),
            caster("front_right", 0.21, -0.21),
            caster("rear_left", -0.21, 0.21),
            caster("rear_right", -0.21, -0.21),
        ]),
        model: ModelSpec {
            family: ModelFamily::PointMassOnWheel,
            ..ModelSpec::default()
        },
        priors,
        learning: None,
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let robot = RobotDesc::from_path(root.join("robots/pam.yaml"))?;

    // 1. Declare and check: the YAML and the code give the same validated object.
    let from_yaml = ObjectDesc::from_yaml_str(CHAIR_YAML, "shower_chair.yaml")?;
    let from_code = ObjectDesc::from_file(chair_in_code(), "", Path::new("shower_chair (in code)"))?;
    assert_eq!(
        from_yaml.file, from_code.file,
        "the YAML and the code declare the same chair"
    );
    assert_eq!(from_yaml.legs, from_code.legs);
    assert_eq!(from_yaml.params, from_code.params);
    println!("{}", summarize_object(&from_code, Some(&robot), "object"));
    // A typo is an error that names the key and the line, not a silent default.
    let typo = ObjectDesc::from_yaml_str(&CHAIR_YAML.replace("height:", "hieght:"), "shower_chair.yaml");
    println!("a typo is caught: {}\n", typo.unwrap_err());
    let chair = from_code;

    // 2. Compile and simulate the data collection from chosen true parameters. The truth has process
    //    noise and exact measurements, so the data follow the learner's generative model.
    let model = compile(&chair, &CompileOptions::default())?;
    let truth_values = [
        ("mass", 7.0),
        ("inertia", 0.6),
        ("com_x", 0.03),
        ("com_y", -0.02),
        ("mu_x", 12.0),
        ("mu_y", 18.0),
        ("noise_v", 0.002),
        ("noise_w", 0.005),
    ];
    let truth = Truth {
        params: truth_values.iter().map(|&(k, v)| (k.to_string(), v)).collect(),
        noise: TruthNoise::ZERO,
    };
    let options = SimOptions {
        trials: 16,
        seed: 7,
        ..SimOptions::default()
    };
    let t0 = Instant::now();
    let sim = simulate_trials(&model, &chair, &robot, &truth, Path::new("(truth in code)"), &options)?;
    println!(
        "simulated {} trials, {} rows at {} Hz in {:.2} s",
        sim.prepared.len(),
        sim.log.rows(),
        options.rate_hz,
        t0.elapsed().as_secs_f64()
    );

    // 3. Learn (short settings: 2 chains x (400 warm-up + 400 draws); the CLI's default is 4 x (1000 + 5000)).
    let settings = LearnSettings {
        chains: 2,
        tune: 400,
        draws: 400,
        seed: 7,
        ..LearnSettings::default()
    };
    let posterior = fit(&model, &sim.prepared, &settings)?;
    println!(
        "learned in {:.2} s (precompute {:.3} s): max R-hat {:.3}, min bulk ESS {:.0}, {} divergences",
        posterior.precompute_s + posterior.sampling_s,
        posterior.precompute_s,
        posterior.max_rhat(),
        posterior.min_ess_bulk(),
        posterior.divergences()
    );
    println!(
        "{:<12} {:>9} {:>9} {:>9} {:>9}",
        "parameter", "truth", "mean", "sd", "z"
    );
    for p in &posterior.summary {
        let t = truth.params[&p.name];
        println!(
            "{:<12} {t:>9.4} {:>9.4} {:>9.4} {:>9.2}",
            p.name,
            p.mean,
            p.sd,
            (p.mean - t) / p.sd
        );
    }
    // With data from the learner's own generative model the truth lies within a few posterior sd.
    let worst = posterior
        .summary
        .iter()
        .map(|p| ((p.mean - truth.params[&p.name]) / p.sd).abs())
        .fold(0.0, f64::max);
    assert!(worst < 5.0, "a posterior mean is {worst:.1} sd from the truth");
    for w in &posterior.warnings {
        println!("warning: {w}");
    }

    // 4. Plan one MPC step with the posterior mean, then apply its force to the true chair.
    let room = SceneDesc::from_yaml_str(ROOM_YAML, "bathroom.yaml")?;
    let planner_settings = PlannerSettingsBuilder::new()
        .horizon(10)
        .strategy(LegStrategy::Enumerate)
        .build()?;
    let dt = planner_settings.dt;
    let mut planner = Planner::new(
        model.clone(),
        posterior.mean_theta(),
        &robot,
        &chair,
        &room,
        planner_settings,
    );
    let [x, y, heading] = room.file.object.start;
    let start = [x, y, heading, 0.0, 0.0, 0.0];
    let t0 = Instant::now();
    let plan = planner.plan(&start, &room.file.robot.start, None);
    let plan_ms = t0.elapsed().as_secs_f64() * 1e3;
    match &plan.status {
        PlanStatus::StayPut { reason } => println!("\nthe planner stays put: {reason}"),
        PlanStatus::Ok => {
            let leg = &chair.legs[plan.leg.expect("an executable plan holds a leg")];
            println!(
                "\none MPC step in {plan_ms:.1} ms ({} MIQP(s), {} nodes): {:?} leg `{}` with force [{:.1}, {:.1}] N",
                plan.stats.len(),
                plan.stats.iter().map(|s| s.nodes).sum::<u64>(),
                plan.push_or_pull.expect("an executable plan pushes or pulls"),
                leg.name,
                plan.force[0],
                plan.force[1]
            );
            // The true chair under that force for one MPC step (fine Euler steps, no noise).
            let theta = truth.theta(&model, Path::new("(truth in code)"))?;
            let mut s = start;
            let n = 50;
            for _ in 0..n {
                s = model.step(&theta, &s, plan.force, grasp_world(&s, leg.at), dt / n as f64)?;
            }
            let predicted = plan.trajectory[1];
            let goal = room.file.goal.pose;
            println!(
                "after {dt} s: predicted ({:.3}, {:.3}), true ({:.3}, {:.3}); distance to goal {:.3} -> {:.3} m",
                predicted[0],
                predicted[1],
                s[0],
                s[1],
                (start[0] - goal[0]).hypot(start[1] - goal[1]),
                (s[0] - goal[0]).hypot(s[1] - goal[1])
            );
        }
    }
    Ok(())
}

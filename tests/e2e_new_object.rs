//! A new object category is a file, not code: a rolling over-bed tray table on four casters, written
//! into a temporary `objects/` folder with its own priors and a truth file, goes through the CLI's
//! `check` -> `simulate-trials` -> `learn` -> `sim` with no code change, and is delivered without a
//! collision in a simple room (also a file of its own). Small settings: a few seconds in all.

use std::path::Path;
use std::process::Command;

/// The new category: its geometry, model family and priors. Nothing in pamkit knows `tray_table`.
const TRAY: &str = "\
# An over-bed tray table on four swivel casters.
name: rolling_tray
category: tray_table
description: Over-bed tray table on four swivel casters.
footprint: {box: [0.80, 0.40]}
height: 0.85
legs:
  - {name: front_left,  at: [0.35, 0.16],   diameter: 0.03, contact: caster, wheel: {diameter: 0.05}}
  - {name: front_right, at: [0.35, -0.16],  diameter: 0.03, contact: caster, wheel: {diameter: 0.05}}
  - {name: rear_left,   at: [-0.35, 0.16],  diameter: 0.03, contact: caster, wheel: {diameter: 0.05}}
  - {name: rear_right,  at: [-0.35, -0.16], diameter: 0.03, contact: caster, wheel: {diameter: 0.05}}
model: {family: point_mass_on_wheel}
priors:
  mass:        {mean: 12.0, sd: 6.0, bounds: [1.0, 60.0]}
  inertia:     {mean: 1.0, sd: 1.0, bounds: [0.02, 20.0]}
  com_x:       {mean: 0.0, sd: 0.1}
  com_y:       {mean: 0.0, sd: 0.1}
  mu_x:        {mean: 15.0, sd: 15.0, bounds: [0.0, 150.0]}
  mu_y:        {mean: 15.0, sd: 15.0, bounds: [0.0, 150.0]}
  wheel_angle: {fixed: 0.0}
  noise_v:     {half_normal: 0.05}
  noise_w:     {half_normal: 0.2}
";

/// Its true parameters: process noise and exact measurements (the learner's own generative model).
const TRUTH: &str = "\
params: {mass: 9.0, inertia: 0.9, com_x: -0.05, com_y: 0.02, mu_x: 8.0, mu_y: 20.0, noise_v: 0.002, noise_w: 0.005}
noise: {pose: 0.0, heading: 0.0, force: 0.0}
";

/// A simple room: from the door to the bed, past a cabinet.
const WARD: &str = "\
name: ward
room: {min: [0.0, 0.0], max: [5.0, 3.0]}
obstacles:
  - {name: cabinet, box: {center: [2.5, 2.5], size: [0.6, 0.5], yaw: 0.0}}
object: {start: [1.0, 1.3, 0.0]}
robot:  {start: [0.3, 0.5, 0.0]}
goal:   {pose: [3.8, 1.3, 0.0], tolerance: {position: 0.25, heading: 0.4}}
";

/// Runs `pamkit args...` in `dir`; fails the test with its output unless it exits 0.
fn pamkit(dir: &Path, args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("pamkit starts");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "pamkit {} failed ({}):\n{stdout}\n{}",
        args.join(" "),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn a_new_object_file_goes_from_trials_to_a_delivery_with_the_cli() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    for sub in ["objects", "scenes"] {
        std::fs::create_dir(dir.join(sub)).unwrap();
    }
    std::fs::write(dir.join("objects/rolling_tray.yaml"), TRAY).unwrap();
    std::fs::write(dir.join("objects/rolling_tray.truth.yaml"), TRUTH).unwrap();
    std::fs::write(dir.join("scenes/ward.yaml"), WARD).unwrap();
    let robot = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/pam.yaml");
    let robot = robot.to_str().unwrap();

    let out = pamkit(dir, &["check", "objects/rolling_tray.yaml", robot, "scenes/ward.yaml"]);
    assert!(out.contains("graspable legs: 4 of 4"), "{out}");

    let out = pamkit(
        dir,
        &[
            "simulate-trials",
            "--object",
            "objects/rolling_tray.yaml",
            "--truth",
            "objects/rolling_tray.truth.yaml",
            "--robot",
            robot,
            "--trials",
            "16",
            "--seed",
            "3",
            "--out",
            "trials.csv",
        ],
    );
    assert!(out.contains("wrote 16 trials"), "{out}");

    pamkit(
        dir,
        &[
            "learn",
            "--object",
            "objects/rolling_tray.yaml",
            "--robot",
            robot,
            "--data",
            "trials.csv",
            "--lowpass-hz",
            "0",
            "--chains",
            "2",
            "--tune",
            "300",
            "--draws",
            "300",
            "--seed",
            "0",
            "--out",
            "learned",
        ],
    );
    // The posterior was learned for the new object, and from data of the learner's own model it lies
    // around the truth (within 5 posterior sd for every parameter; fixed seeds).
    let post: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(dir.join("learned/posterior.yaml")).unwrap()).unwrap();
    assert_eq!(post["object"].as_str(), Some("rolling_tray"));
    let truth: serde_yaml::Value = serde_yaml::from_str(TRUTH).unwrap();
    for p in post["parameters"].as_sequence().unwrap() {
        let name = p["name"].as_str().unwrap();
        let (mean, sd) = (p["mean"].as_f64().unwrap(), p["sd"].as_f64().unwrap());
        let t = truth["params"][name].as_f64().unwrap();
        assert!(
            (mean - t).abs() < 5.0 * sd,
            "{name}: posterior {mean} +- {sd}, truth {t}"
        );
    }

    let out = pamkit(
        dir,
        &[
            "sim",
            "--object",
            "objects/rolling_tray.yaml",
            "--scene",
            "scenes/ward.yaml",
            "--robot",
            robot,
            "--model",
            "learned/posterior.yaml",
            "--truth",
            "objects/rolling_tray.truth.yaml",
            "--seeds",
            "1",
            "--strategy",
            "enumerate",
            "--out",
            "sim",
        ],
    );
    assert!(out.contains("success 100%"), "{out}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sim/report.json")).unwrap()).unwrap();
    assert_eq!(report["object"], "rolling_tray");
    assert_eq!(report["per_seed"][0]["reached"], true, "{report:#}");
    assert_eq!(report["collisions"], 0, "{report:#}");
    assert!(dir.join("sim/seed_0.svg").is_file());
}

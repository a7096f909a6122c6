//! `pamkit sim` and `pamkit miqp export` end to end on tiny runs: the report's schema, the horizon
//! sweep's table, clear errors for bad flags and files, and an exported MPC step that the in-crate
//! MIQP engine reads back and solves to the planner's optimum.

use std::path::Path;
use std::process::Output;

mod common;
use common::{pamkit, root};

use pamkit::miqp::{mps, solve, Settings, Status};
use serde_json::Value;

const TINY: &str = "name: tiny\nroom: {min: [0.0, 0.0], max: [4.0, 4.0]}\nobstacles:\n\
  - {name: box, box: {center: [3.3, 0.8], size: [0.5, 0.5]}}\n\
object: {start: [2.0, 2.0, 0.0]}\nrobot: {start: [1.3, 2.0, 0.0]}\n\
goal: {pose: [2.6, 2.5, 0.0], tolerance: {position: 0.2, heading: 0.3}}\n";

fn tiny_scene(dir: &Path) -> String {
    let p = dir.join("tiny.yaml");
    std::fs::write(&p, TINY).unwrap();
    p.display().to_string()
}

const BASE: [&str; 6] = [
    "--object",
    "objects/walker.yaml",
    "--truth",
    "objects/walker.truth.yaml",
    "--max-time",
    "30",
];

fn sim(scene: &str, out: &str, extra: &[&str]) -> Output {
    let mut a = vec!["sim", "--scene", scene, "--out", out];
    a.extend(BASE);
    a.extend(extra);
    pamkit(&a)
}

#[test]
fn report_json_has_every_field_and_consistent_totals() {
    let dir = tempfile::tempdir().unwrap();
    let scene = tiny_scene(dir.path());
    let out = dir.path().join("out");
    let o = sim(
        &scene,
        out.to_str().unwrap(),
        &["--seeds", "2", "--jobs", "2", "--horizon", "6"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: Value = serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    for k in [
        "success_rate",
        "collisions",
        "seeds",
        "horizon",
        "strategy",
        "model",
        "solve_ms",
        "ipm_iterations",
        "joint_searches",
        "per_seed",
    ] {
        assert!(r.get(k).is_some(), "report.json lacks `{k}`");
    }
    assert_eq!(r["strategy"], "binaries");
    assert_eq!(r["horizon"], 6);
    let per = r["per_seed"].as_array().unwrap();
    assert_eq!(per.len(), 2);
    let total: u64 = per.iter().map(|s| s["ipm_iterations"].as_u64().unwrap()).sum();
    assert_eq!(r["ipm_iterations"].as_u64(), Some(total));
    let joint: u64 = per.iter().map(|s| s["joint_searches"].as_u64().unwrap()).sum();
    assert_eq!(r["joint_searches"].as_u64(), Some(joint));
    assert!(per.iter().all(|s| s["joint_searches"].as_u64() <= s["solves"].as_u64()));
    let mut reached = 0;
    let mut collisions = 0;
    let (mut violations, mut lag) = (0, 0.0f64);
    for s in per {
        for k in [
            "reached",
            "collisions",
            "steps",
            "time_s",
            "steps_1s",
            "path_length",
            "path_ratio",
            "shortest_path",
            "min_clearance",
            "leg_changes",
            "nodes_per_solve",
            "robot_speed_violations",
            "robot_max_lag",
        ] {
            assert!(s.get(k).is_some(), "per_seed entry lacks `{k}`: {s}");
        }
        for q in ["p50", "p99", "max"] {
            assert!(s["solve_ms"][q].as_f64().unwrap() > 0.0, "{s}");
        }
        assert!(s["solve_ms"]["p50"].as_f64() <= s["solve_ms"]["max"].as_f64());
        // the MIQPs of a run ran interior-point iterations
        assert!(
            s["ipm_iterations"].as_u64().unwrap() > 0 && s["solves"].as_u64().unwrap() > 0,
            "{s}"
        );
        assert!(s["path_ratio"].as_f64().unwrap() >= 1.0 - 1e-9 || !s["reached"].as_bool().unwrap());
        reached += usize::from(s["reached"].as_bool().unwrap());
        collisions += s["collisions"].as_u64().unwrap();
        violations += s["robot_speed_violations"].as_u64().unwrap();
        lag = lag.max(s["robot_max_lag"].as_f64().unwrap());
        let seed = s["seed"].as_u64().unwrap();
        let svg = std::fs::read_to_string(out.join(format!("seed_{seed}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("box"), "seed {seed}");
        assert!(out.join(format!("seed_{seed}_steps.csv")).exists());
    }
    assert_eq!(r["success_rate"].as_f64().unwrap(), reached as f64 / 2.0);
    assert_eq!(r["collisions"].as_u64().unwrap(), collisions);
    assert_eq!(r["robot_speed_violations"].as_u64().unwrap(), violations);
    assert_eq!(r["robot_max_lag"].as_f64().unwrap(), lag);
    // the goal is 0.78 m away in an open part of the room: the true model gets there
    assert_eq!(reached, 2);
}

#[test]
fn the_horizon_sweep_writes_the_r2_table_with_truth_as_reference() {
    let dir = tempfile::tempdir().unwrap();
    let scene = tiny_scene(dir.path());
    let out = dir.path().join("sweep");
    let o = sim(
        &scene,
        out.to_str().unwrap(),
        &["--seeds", "1", "--model", "prior", "--sweep-horizon", "4,6"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("R-squared") && table.contains("prior") && table.contains("truth"),
        "{table}"
    );
    let j: Value = serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    let rows = j["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4, "2 horizons x (prior, truth)");
    for r in rows {
        let v = r["r2_mean"].as_f64().unwrap();
        if r["model"] == "truth" {
            assert_eq!(v, 1.0, "the reference against itself");
        } else {
            assert!(v.is_finite() && v <= 1.0, "{r}");
        }
    }
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5);
}

#[test]
fn bad_flags_and_files_are_named_in_the_error() {
    let dir = tempfile::tempdir().unwrap();
    let scene = tiny_scene(dir.path());
    let out = dir.path().join("x");
    let garbage = dir.path().join("post.yaml");
    std::fs::write(&garbage, "object: walker\nnot: a posterior\n").unwrap();
    let g = garbage.display().to_string();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--seeds", "0"], "--seeds"),
        (vec!["--horizon", "0"], "--horizon"),
        (vec!["--strategy", "sometimes"], "--strategy"),
        (vec!["--sweep-horizon", "5,x"], "--sweep-horizon"),
        (vec!["--model", "/no/such/posterior.yaml"], "/no/such/posterior.yaml"),
        (vec!["--model", &g], "post.yaml"),
        (vec!["--time-limit-ms=-1"], "--time-limit-ms"),
        (vec!["--noise-v=-0.1"], "--noise-v"),
        (vec!["--noise-hz", "0"], "--noise-hz"),
        (vec!["--replan-travel", "sometimes"], "--replan-travel"),
        (vec!["--hold-at-rest", "maybe"], "--hold-at-rest"),
        (vec!["--miqp-threads", "3"], "--miqp-threads"),
        (vec!["--miqp-threads", "0"], "--miqp-threads"),
    ];
    for (extra, want) in cases {
        let o = sim(&scene, out.to_str().unwrap(), &extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra:?} succeeded");
        assert!(err.contains(want), "{extra:?}: `{want}` not in: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let o = sim("/no/such/scene.yaml", out.to_str().unwrap(), &[]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("--scene /no/such/scene.yaml"));
}

#[test]
fn start_poses_in_collision_for_this_object_and_robot_are_named_with_file_line_and_key() {
    // the scene's own checks pass (each start point inside the room and outside the box), but the
    // walker's footprint or the robot's disc overlaps a wall or the box
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let cases = [
        (
            "[2.0, 2.0, 0.0]",
            "[0.1, 2.0, 0.0]",
            "line 6, key `robot.start`",
            "the room's left wall",
        ),
        (
            "[2.0, 3.9, 0.0]",
            "[1.3, 2.0, 0.0]",
            "line 5, key `object.start`",
            "the room's top wall",
        ),
        (
            "[3.0, 0.8, 0.0]",
            "[1.3, 2.0, 0.0]",
            "line 5, key `object.start`",
            "obstacle `box`",
        ),
    ];
    for (object, robot, key, hit) in cases {
        let text = TINY
            .replace(
                "object: {start: [2.0, 2.0, 0.0]}",
                &format!("object: {{start: {object}}}"),
            )
            .replace("robot: {start: [1.3, 2.0, 0.0]}", &format!("robot: {{start: {robot}}}"));
        let p = dir.path().join("start.yaml");
        std::fs::write(&p, text).unwrap();
        let o = sim(p.to_str().unwrap(), out.to_str().unwrap(), &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{object} / {robot} succeeded");
        assert!(
            err.contains("start.yaml") && err.contains(key) && err.contains(hit),
            "{key}: {err}"
        );
        assert!(err.contains("move the start"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(
            !out.join("report.json").exists(),
            "a report was written for {object} / {robot}"
        );
    }
}

#[test]
fn a_trial_log_given_where_a_yaml_file_belongs_is_named_not_echoed() {
    // a CSV log reads as YAML as one long plain text: the error quotes its start, not all 375 kB
    let log = "data/walker_test.csv";
    let dir = tempfile::tempdir().unwrap();
    let scene = tiny_scene(dir.path());
    let out = dir.path().join("x");
    let out = out.to_str().unwrap();
    // `pamkit sim` with each of its file flags given the log in turn
    let mut runs: Vec<Vec<&str>> = ["--scene", "--object", "--truth", "--model", "--robot"]
        .into_iter()
        .map(|flag| {
            let mut files = vec![
                ("--scene", scene.as_str()),
                ("--object", "objects/walker.yaml"),
                ("--truth", "objects/walker.truth.yaml"),
            ];
            match files.iter_mut().find(|(f, _)| *f == flag) {
                Some(f) => f.1 = log,
                None => files.push((flag, log)),
            }
            let mut a = vec!["sim", "--out", out];
            a.extend(files.into_iter().flat_map(|(f, v)| [f, v]));
            a
        })
        .collect();
    let walker = ["--object", "objects/walker.yaml"];
    runs.push(
        [
            &["predict"][..],
            &walker,
            &["--params", log, "--data", log, "--out", out],
        ]
        .concat(),
    );
    runs.push(
        [
            &["predict"][..],
            &walker,
            &["--posterior", log, "--data", log, "--out", out],
        ]
        .concat(),
    );
    runs.push(
        [
            &["simulate-trials"][..],
            &walker,
            &["--truth", log, "--trials", "1", "--out", out],
        ]
        .concat(),
    );
    for a in runs {
        let o = pamkit(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{a:?} succeeded");
        assert!(
            err.contains("walker_test.csv") && !err.contains("panicked"),
            "{a:?}: {err}"
        );
        assert!(
            err.len() < 600,
            "{a:?}: {} bytes of error: {}",
            err.len(),
            &err[..600.min(err.len())]
        );
    }
}

#[test]
fn joint_searches_are_counted_for_binaries_and_never_for_enumerate() {
    // a robot whose leg changes cost nothing: a switch can always pay, so `binaries` runs its joint
    // search (with PAM's costs it rarely does, BENCHMARKS.md)
    let dir = tempfile::tempdir().unwrap();
    let scene = tiny_scene(dir.path());
    let robot = std::fs::read_to_string(root().join("robots/pam.yaml")).unwrap();
    let free: String = robot
        .lines()
        .map(|l| match l.trim_start() {
            t if t.starts_with("regrasp_cost:") => "  regrasp_cost: 0.0".to_string(),
            t if t.starts_with("travel_weight:") => "  travel_weight: 0.0".to_string(),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert_ne!(free, robot.trim_end());
    let robot_file = dir.path().join("free_changes.yaml");
    std::fs::write(&robot_file, free + "\n").unwrap();
    let count = |strategy: &str| {
        let out = dir.path().join(strategy);
        let o = pamkit(&[
            "sim",
            "--scene",
            &scene,
            "--out",
            out.to_str().unwrap(),
            "--object",
            "objects/walker.yaml",
            "--truth",
            "objects/walker.truth.yaml",
            "--robot",
            robot_file.to_str().unwrap(),
            "--seeds",
            "1",
            "--max-time",
            "3",
            "--strategy",
            strategy,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let r: Value = serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
        r["joint_searches"].as_u64().unwrap()
    };
    assert!(count("binaries") > 0);
    assert_eq!(count("enumerate"), 0);
}

#[test]
fn a_run_without_any_miqp_says_so() {
    // the goal inside the box: no collision-free path, every step stays put before any MIQP
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("walled.yaml");
    std::fs::write(&p, TINY.replace("pose: [2.6, 2.5, 0.0]", "pose: [3.3, 0.8, 0.0]")).unwrap();
    let out = dir.path().join("x");
    let o = sim(p.to_str().unwrap(), out.to_str().unwrap(), &["--seeds", "1"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        text.contains("MIQP per step n/a (no MIQP solved)") && !text.contains("NaN"),
        "{text}"
    );
    let steps = std::fs::read_to_string(out.join("seed_0_steps.csv")).unwrap();
    assert!(
        steps.lines().count() > 1 && steps.contains("no collision-free path"),
        "{steps}"
    );
    // a step without solves took 0 ms, not -0
    assert!(!steps.contains("-0.0000"), "{steps}");
}

#[test]
fn an_exported_mpc_step_solves_to_the_planners_optimum() {
    let dir = tempfile::tempdir().unwrap();
    for strategy in ["binaries", "enumerate"] {
        let file = dir.path().join(format!("{strategy}.mps"));
        let mut a = vec![
            "miqp",
            "export",
            "--scene",
            "scenes/simple.yaml",
            "--step",
            "2",
            "--strategy",
            strategy,
            "--out",
            file.to_str().unwrap(),
            // the export holds no robot-clearance rows: compare with a planner without them
            "--robot-clearance",
            "false",
        ];
        a.extend(BASE);
        let o = pamkit(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j: Value = serde_json::from_str(String::from_utf8_lossy(&o.stdout).trim()).unwrap();
        assert_eq!(j["step"], 2);
        let want = j["planner_objective"].as_f64().unwrap();
        let mut best = f64::INFINITY;
        for f in j["files"].as_array().unwrap() {
            let m = mps::read_file(f.as_str().unwrap()).unwrap();
            let r = solve(&m.problem, Settings::default()).unwrap();
            assert_eq!(r.status, Status::Optimal, "{f}");
            best = best.min(m.file_objective(r.objective.unwrap()));
        }
        assert!(
            (best - want).abs() <= 1e-5 * (1.0 + want.abs()),
            "{strategy}: MPS {best} vs planner {want}"
        );
    }
    // a step after the run has ended is an error naming the flag
    let mut a = vec![
        "miqp",
        "export",
        "--scene",
        "scenes/simple.yaml",
        "--step",
        "100000",
        "--out",
        "/tmp/never.mps",
    ];
    a.extend(BASE);
    let o = pamkit(&a);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--step 100000"));
}

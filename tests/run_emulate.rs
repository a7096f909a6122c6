//! `pamkit run --emulate` delivers the walker in `scenes/bedside.yaml` (the planner with the walker's
//! true parameters, the emulated world moving it by the same model): the end-of-run summary says it was
//! reached, with no collision of the object's footprint or the robot's disc and no fault. A scene
//! whose start puts the walker's footprint through an obstacle is refused before the emulators start.
//!
//! The rig runs on a simulated clock (`pamkit::robot::clock`): the emulated physics advances only
//! with the control loop, so a busy machine does not change the run, and the run takes seconds of
//! CPU time rather than the minute and a half it emulates (BENCHMARKS.md has the tally).

use std::path::PathBuf;
use std::process::Command;

mod common;

#[test]
fn run_emulate_delivers_the_walker_to_the_bedside_without_collision() {
    // the way to a grasp driven one MPC step at a time (the default), and in one piece
    let stdout = delivers(&[]);
    let pieces = stdout
        .lines()
        .find(|l| l.contains("ended on the way to a grasp"))
        .unwrap();
    assert!(!pieces.contains(" 0 ended on the way"), "{pieces}");
    let stdout = delivers(&["--replan-travel", "false"]);
    let whole = stdout
        .lines()
        .find(|l| l.contains("ended on the way to a grasp"))
        .unwrap();
    assert!(whole.contains(" 0 ended on the way"), "{whole}");
}

#[test]
fn a_scene_whose_start_puts_the_walker_through_an_obstacle_is_refused_before_the_emulators_start() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("through.yaml");
    // the start point is clear of the box, the walker's footprint (0.6 m deep) is not
    let text = "name: through\nroom: {min: [0.0, 0.0], max: [5.0, 6.0]}\nobstacles:\n\
                - {name: bed, box: {center: [1.7, 1.2], size: [1.0, 1.0]}}\n\
                object: {start: [1.0, 1.2, 0.0]}\nrobot: {start: [0.4, 0.5, 0.0]}\n\
                goal: {pose: [3.8, 4.8, 1.57], tolerance: {position: 0.3, heading: 0.3}}\n";
    std::fs::write(&scene, text).unwrap();
    let scene_s = scene.to_str().unwrap();
    let out = common::pamkit(&[
        "run",
        "--object",
        "objects/walker.yaml",
        "--scene",
        scene_s,
        "--model",
        "truth",
        "--truth",
        "objects/walker.truth.yaml",
        "--emulate",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(
        stderr.contains("through.yaml: line 5, key `object.start`") && stderr.contains("obstacle `bed`"),
        "{stderr}"
    );
    assert!(!String::from_utf8_lossy(&out.stdout).contains("summary:"));
}

/// Runs `pamkit run --emulate` on the bedside scene with `extra` flags, checks the summary line and
/// returns the standard output.
fn delivers(extra: &[&str]) -> String {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .current_dir(&root)
        .args([
            "run",
            "--object",
            "objects/walker.yaml",
            "--scene",
            "scenes/bedside.yaml",
            "--model",
            "truth",
            "--truth",
            "objects/walker.truth.yaml",
            "--emulate",
        ])
        .args(extra)
        .output()
        .expect("pamkit starts");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let summary = stdout
        .lines()
        .find(|l| l.starts_with("summary:"))
        .unwrap_or_else(|| panic!("no summary line\nstdout:\n{stdout}\nstderr:\n{stderr}"));
    assert!(
        summary.contains("reached true (Delivered)"),
        "{summary}\nstdout:\n{stdout}"
    );
    assert!(summary.contains("collisions: 0,"), "{summary}");
    assert!(summary.ends_with("faults: none"), "{summary}");
    assert!(out.status.success(), "exit {:?}\n{stdout}\n{stderr}", out.status);
    stdout.into_owned()
}

//! The library examples run to completion and print what they promise. `cargo test` builds every
//! example next to the test binaries (`target/<profile>/examples/`); this test runs those binaries.

use std::path::PathBuf;
use std::process::Command;

/// Runs a built example and returns its standard output; fails if it is missing or fails.
fn run_example(name: &str) -> String {
    let exe = std::env::current_exe().expect("the test binary's path");
    // target/<profile>/deps/examples_run-<hash> -> target/<profile>/examples/<name>
    let dir: PathBuf = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("the test binary lies in target/<profile>/deps")
        .join("examples");
    let bin = dir.join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    assert!(
        bin.is_file(),
        "{} is not built: run the whole `cargo test --release` (which builds the examples), or \
         `cargo build --release --examples` before `cargo test --release --test examples_run`",
        bin.display()
    );
    let out = Command::new(&bin).output().expect("the example starts");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{name} failed ({}):\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn planner_only_reaches_the_goal_around_the_box() {
    let out = run_example("planner_only");
    assert!(out.contains("reached the goal after"), "{out}");
    assert!(out.contains("(no collision)"), "{out}");
}

#[test]
fn custom_object_is_checked_learned_and_planned_for() {
    let out = run_example("custom_object");
    assert!(out.contains("graspable legs: 4 of 4"), "{out}");
    assert!(out.contains("unknown field `hieght`"), "{out}");
    assert!(out.contains("one MPC step in"), "{out}");
}

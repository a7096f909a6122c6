//! The library examples run to completion and print what they promise. `cargo test` builds every
//! example next to the test binaries (`target/<profile>/examples/`); this test runs those binaries.

use std::path::PathBuf;
use std::process::Command;

/// Runs a built example with `args` and returns its standard output; fails if it is missing or fails.
fn run_example(name: &str, args: &[&str]) -> String {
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
    let out = Command::new(&bin).args(args).output().expect("the example starts");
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
    let out = run_example("planner_only", &[]);
    assert!(out.contains("reached the goal after"), "{out}");
    assert!(out.contains("(no collision)"), "{out}");
}

#[test]
fn custom_object_is_checked_learned_and_planned_for() {
    let out = run_example("custom_object", &[]);
    assert!(out.contains("graspable legs: 4 of 4"), "{out}");
    assert!(out.contains("unknown field `hieght`"), "{out}");
    assert!(out.contains("one MPC step in"), "{out}");
}

#[test]
fn walker_sim_delivers_the_walker_and_writes_the_page() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("walker_sim");
    let out = run_example("walker_sim", &["--out", out_dir.to_str().unwrap()]);
    // the summary table: delivered, and no collision of the object or the robot
    let line = |key: &str| {
        out.lines()
            .find(|l| l.trim_start().starts_with(key))
            .unwrap_or_else(|| panic!("no `{key}` line in the summary:\n{out}"))
            .to_string()
    };
    assert!(line("delivery: reached").trim_end().ends_with(" delivered"), "{out}");
    assert!(line("delivery: collisions").contains(" 0 (0 + 0)"), "{out}");
    assert!(line("real walker test log").contains("authors' parameters"), "{out}");
    let page = std::fs::read_to_string(out_dir.join("index.html")).expect("index.html is written");
    for svg in [
        "delivery.svg",
        "sim/posterior.svg",
        "sim/trace.svg",
        "sim/paths.svg",
        "sim/errors.svg",
        "real/posterior.svg",
        "real/paths.svg",
        "real/authors_paths.svg",
    ] {
        let text = std::fs::read_to_string(out_dir.join(svg)).unwrap_or_else(|e| panic!("{svg}: {e}"));
        assert!(
            text.starts_with("<svg") || text.starts_with("<?xml"),
            "{svg} is not an SVG"
        );
        assert!(
            page.contains(&format!("src=\"{svg}\"")),
            "index.html does not show {svg}"
        );
    }
    assert!(page.contains("delivered"), "index.html lacks the summary table");
}

#[test]
fn walker_pam_delivers_the_walker_on_the_emulators() {
    let out = run_example("walker_pam", &[]);
    let line = out
        .lines()
        .find(|l| l.starts_with("reached "))
        .unwrap_or_else(|| panic!("no `reached` line:\n{out}"));
    assert!(line.starts_with("reached true, collision none,"), "{out}");
    assert!(line.ends_with("faults: none"), "{out}");
    assert!(out.contains("Delivered after"), "{out}");
}

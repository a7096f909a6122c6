//! `pamkit simulate-trials` end to end: writes a log that reads back, with the trials asked for, and
//! refuses a bad truth file and a log too large to hold.

use std::process::Command;

mod common;

#[test]
fn simulate_trials_writes_a_log_that_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("data.csv");
    let root = env!("CARGO_MANIFEST_DIR");
    let status = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .current_dir(root)
        .args([
            "simulate-trials",
            "--object",
            "objects/walker.yaml",
            "--truth",
            "objects/walker.truth.yaml",
        ])
        .args(["--trials", "5", "--rate-hz", "120", "--seed", "4", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let log = pamkit::data::TrialLog::read(&out).unwrap();
    assert_eq!(log.trials.len(), 5);
    assert!(log.rows() >= 5 * 600 && log.rows() <= 5 * 840, "{} rows", log.rows());
    // a bad truth file is a clear error, not a panic
    let bad = dir.path().join("bad.truth.yaml");
    std::fs::write(&bad, "params: {mass: 6.0, mu_z: 1.0}\n").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .current_dir(root)
        .args(["simulate-trials", "--object", "objects/walker.yaml", "--truth"])
        .arg(&bad)
        .args(["--out"])
        .arg(dir.path().join("x.csv"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.truth.yaml") && err.contains("mu_z"), "{err}");
}

#[test]
fn a_log_too_large_to_hold_is_refused_before_it_is_simulated() {
    // 39 trials of up to 7 s at 1 GHz: 2.7e11 rows; the allocator used to abort the process
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("huge.csv");
    let o = common::pamkit(&[
        "simulate-trials",
        "--object",
        "objects/walker.yaml",
        "--truth",
        "objects/walker.truth.yaml",
        "--rate-hz",
        "1e9",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("rows") && err.contains("lower the rate"), "{err}");
    assert!(!err.contains("memory allocation") && !out.exists(), "{err}");
}

//! `pamkit miqp` end to end: the JSON line, file-terms objectives, errors with line numbers, and the
//! instance generator.

use std::process::Command;

use pamkit::miqp::mps::{self, MpsModel};
use pamkit::miqp::{solve, ProblemBuilder, Settings};

fn pamkit() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pamkit"))
}

#[test]
fn solve_prints_one_json_line_in_file_terms() {
    let dir = tempfile::tempdir().unwrap();
    // max -(x - 1.3)^2 - 0.2 b + 4  s.t. x <= 2 b, x in [0, 3]  (optimum 4 - 0.2 = 3.8 at b = 1)
    let mut pb = ProblemBuilder::new(0);
    let x = pb.add_var("x[0]", 0.0, 3.0);
    let b = pb.add_binary("b[0,1]");
    // the problem minimises the negated objective
    pb.quadratic(x, x, 2.0)
        .linear(x, -2.6)
        .constant(1.69 - 4.0)
        .linear(b, 0.2);
    pb.le(&[(x, 1.0), (b, -2.0)], 0.0);
    let p = pb.build().unwrap();
    let model = MpsModel {
        name: "max".into(),
        maximize: true,
        problem: p.clone(),
    };
    let path = dir.path().join("max.mps");
    mps::write_file(&model, &path).unwrap();
    let out = pamkit()
        .args(["miqp", "solve"])
        .arg(&path)
        .arg("--json")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 1, "{text}");
    let v: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
    assert_eq!(v["status"], "optimal");
    let obj = v["objective"].as_f64().unwrap();
    let lib = solve(&p, Settings::default()).unwrap().objective.unwrap();
    assert!((obj - 3.8).abs() < 1e-6, "{obj}");
    assert!((obj + lib).abs() < 1e-9);
    assert!(v["bound"].as_f64().unwrap() >= obj - 1e-6);
    assert!(v["nodes"].as_u64().unwrap() >= 1);
    assert!(v["time_s"].as_f64().unwrap() >= 0.0);
    assert!(v["gap"].as_f64().unwrap() <= 1e-6);
}

#[test]
fn infeasible_files_and_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    let mut pb = ProblemBuilder::new(0);
    let b: Vec<usize> = (0..3).map(|i| pb.add_binary(format!("b[{i}]"))).collect();
    for i in 0..3 {
        pb.eq(&[(b[i], 1.0), (b[(i + 1) % 3], 1.0)], 1.0);
    }
    let path = dir.path().join("odd.mps");
    mps::write_file(&MpsModel::new("odd", pb.build().unwrap()), &path).unwrap();
    let out = pamkit()
        .args(["miqp", "solve"])
        .arg(&path)
        .arg("--json")
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "infeasible");
    assert!(v["objective"].is_null());

    let bad = dir.path().join("bad.mps");
    std::fs::write(&bad, "NAME b\nROWS\n N obj\nCOLUMNS\n    x nosuchrow 1\nENDATA\n").unwrap();
    let out = pamkit().args(["miqp", "solve"]).arg(&bad).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("line 5") && err.contains("nosuchrow"), "{err}");

    // two threads give the same verdict; a thread count out of range is a clear error
    let out = pamkit()
        .args(["miqp", "solve"])
        .arg(&path)
        .args(["--json", "--threads", "2"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "infeasible");
    for bad in ["0", "3"] {
        let out = pamkit()
            .args(["miqp", "solve"])
            .arg(&path)
            .args(["--threads", bad])
            .output()
            .unwrap();
        assert!(!out.status.success(), "--threads {bad} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("threads") && err.contains("1 or 2"),
            "--threads {bad}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn gen_mpc_writes_readable_instances() {
    let dir = tempfile::tempdir().unwrap();
    let out = pamkit()
        .args([
            "miqp",
            "gen-mpc",
            "--count",
            "3",
            "--horizon",
            "7",
            "--seed",
            "5",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for s in 5..8 {
        let m = mps::read_file(dir.path().join(format!("mpc_h7_s{s}.mps"))).unwrap();
        assert!(m.problem.num_vars() <= 200);
        assert_eq!(m.problem, pamkit::miqp::generate::mpc_instance(7, s));
    }
}

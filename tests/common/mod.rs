//! What the scenario tests share: the repository root, running the `pamkit` binary from it, and the
//! walker fixture (the walker, its compiled model, its true parameters and the PAM robot file). Each
//! test binary uses only some of it.
#![allow(dead_code)]

pub mod emulated;

use std::path::PathBuf;
use std::process::{Command, Output};

use pamkit::describe::{ObjectDesc, RobotDesc};
use pamkit::model::{compile, CompileOptions, CompiledModel, Truth};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the `pamkit` binary with `args` from the repository root.
pub fn pamkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .current_dir(root())
        .args(args)
        .output()
        .unwrap()
}

/// Runs the `pamkit` binary like [`pamkit`] and returns its standard output; fails the test with the
/// command's standard error when it does not succeed.
pub fn pamkit_ok(args: &[&str]) -> String {
    let o = pamkit(args);
    assert!(
        o.status.success(),
        "pamkit {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `pamkit learn` of the walker from the real training trials `data/walker_train.csv`, shortened to
/// 4 chains x (300 warm-up + 500 draws), into `out`; returns its standard output (see [`pamkit_ok`]).
pub fn learn_walker_train_short(out: &str) -> String {
    pamkit_ok(&[
        "learn",
        "--object",
        "objects/walker.yaml",
        "--data",
        "data/walker_train.csv",
        "--draws",
        "500",
        "--tune",
        "300",
        "--out",
        out,
    ])
}

/// The walker with its compiled model, the parameters of `objects/walker.truth.yaml` and PAM.
pub struct Fixture {
    pub model: CompiledModel,
    pub theta: Vec<f64>,
    pub robot: RobotDesc,
    pub walker: ObjectDesc,
}

/// Loads the shipped walker, its truth file and the PAM robot file.
pub fn fixture() -> Fixture {
    let walker = ObjectDesc::from_path(root().join("objects/walker.yaml")).unwrap();
    let model = compile(&walker, &CompileOptions::default()).unwrap();
    let path = root().join("objects/walker.truth.yaml");
    let theta = Truth::from_path(&path).unwrap().theta(&model, &path).unwrap();
    let robot = RobotDesc::from_path(root().join("robots/pam.yaml")).unwrap();
    Fixture {
        model,
        theta,
        robot,
        walker,
    }
}

//! What the planner and simulator scenario tests share: the repository root and the walker fixture
//! (the walker, its compiled model, its true parameters and the PAM robot file).

use std::path::PathBuf;

use pamkit::describe::{ObjectDesc, RobotDesc};
use pamkit::model::{compile, CompileOptions, CompiledModel, Truth};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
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

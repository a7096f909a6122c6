//! Test fixture shared by the planner's unit tests: the walker with its true parameters
//! (`objects/walker.truth.yaml`) in a 5 m x 6 m room (empty, or with given obstacles), the object
//! starting at `(2.5, 3.0, 0)`.

use std::path::Path;

use super::{Planner, PlannerSettings};
use crate::describe::{ObjectDesc, RobotDesc, SceneDesc};
use crate::model::{compile, CompileOptions, Truth};

/// The planner for the walker and PAM in the empty room, with its goal at `(goal_x, 3.0, 0)`.
pub(crate) fn open_room(settings: PlannerSettings, goal_x: f64) -> Planner {
    room_with(settings, goal_x, "[]")
}

/// [`open_room`] with the scene's `obstacles` (a YAML flow sequence).
pub(crate) fn room_with(settings: PlannerSettings, goal_x: f64, obstacles: &str) -> Planner {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let walker = ObjectDesc::from_path(root.join("objects/walker.yaml")).unwrap();
    let pam = RobotDesc::from_path(root.join("robots/pam.yaml")).unwrap();
    let room = SceneDesc::from_yaml_str(
        &format!(
            "name: open\nroom: {{min: [0.0, 0.0], max: [5.0, 6.0]}}\nobstacles: {obstacles}\n\
             object: {{start: [2.5, 3.0, 0.0]}}\nrobot: {{start: [1.0, 1.0, 0.0]}}\n\
             goal: {{pose: [{goal_x:?}, 3.0, 0.0], tolerance: {{position: 0.15, heading: 0.3}}}}\n"
        ),
        "open.yaml",
    )
    .unwrap();
    let model = compile(&walker, &CompileOptions::default()).unwrap();
    let truth = Truth::from_path(root.join("objects/walker.truth.yaml")).unwrap();
    let theta = model.theta_from_map(&truth.params).unwrap();
    Planner::new(model, theta, &pam, &walker, &room, settings)
}

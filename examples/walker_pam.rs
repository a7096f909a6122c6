//! The walker delivered to the bedside by PAM on its emulators, from library calls: the Create 2 on a
//! pseudo-terminal, the gripper board on another, a synthetic NatNet server on loopback UDP and the
//! emulated world that moves the walker by its true model. The planner uses the walker's true
//! parameters (`objects/walker.truth.yaml`); the same loop runs on the real PAM through
//! [`pamkit::robot::session::connect`]. Prints the run's summary; exits with status 1 if the walker is
//! not delivered, anything collides or a fault stopped the robot.
//!
//! The rig runs on a simulated clock that the control loop advances (`simulated_clock: true`, see
//! [`pamkit::robot::clock`]): the run repeats exactly and takes seconds, not the minute and a half it
//! emulates. Run: `cargo run --release --example walker_pam`.

use std::error::Error;
use std::path::Path;
use std::process::ExitCode;

use pamkit::describe::{ObjectDesc, RobotDesc, SceneDesc};
use pamkit::model::{compile, CompileOptions, Truth};
use pamkit::plan::{LegStrategy, Planner, PlannerSettingsBuilder};
use pamkit::robot::emulated::{self, RigSetup};
use pamkit::robot::run::{deliver, RunEnd};

fn main() -> Result<ExitCode, Box<dyn Error>> {
    let robot = RobotDesc::from_path("robots/pam.yaml")?;
    let object = ObjectDesc::from_path("objects/walker.yaml")?;
    let scene = SceneDesc::from_path("scenes/bedside.yaml")?;
    let model = compile(&object, &CompileOptions::default())?;
    let theta = Truth::from_path("objects/walker.truth.yaml")?.theta(&model, Path::new("objects/walker.truth.yaml"))?;
    let settings = PlannerSettingsBuilder::new().strategy(LegStrategy::Enumerate).build()?;
    let mut planner = Planner::new(model.clone(), theta.clone(), &robot, &object, &scene, settings);
    let (rig, mut pam) = emulated::start(RigSetup {
        robot: robot.clone(),
        object: object.clone(),
        model,
        theta,
        scene: Some(scene.clone()),
        object_start: scene.file.object.start,
        robot_start: scene.file.robot.start,
        simulated_clock: true,
    })?;
    let result = deliver(&mut pam, &mut planner, &object, &scene, 400, true, |_, _, _| {});
    let _ = pam.shutdown();
    let w = rig.world.state();
    let (reached, fault) = match &result {
        Ok(r) => {
            println!(
                "{:?} after {} MPC steps and {} grasps: {:.3} m and {:.3} rad from the goal",
                r.end, r.steps, r.grasps, r.distance, r.heading_error
            );
            (r.end == RunEnd::Delivered, "none".to_string())
        }
        Err(e) => (false, e.to_string()),
    };
    println!(
        "reached {reached}, collision {}, min clearance {:.3} m, {:.1} s emulated, faults: {fault}",
        w.collision.as_deref().unwrap_or("none"),
        w.min_clearance,
        w.time
    );
    Ok(if reached && w.collision.is_none() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

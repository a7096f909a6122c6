//! A closed-loop scenario from files: the object, robot, scene and truth files loaded and checked, the
//! model compiled, and from them a [`Simulator`] of the true object and a [`Planner`] with any parameter
//! vector. This is the setup `pamkit sim` does, as a library call for programs of their own
//! (`examples/walker_sim.rs`).
//!
//! ```no_run
//! use pamkit::plan::PlannerSettingsBuilder;
//! use pamkit::sim::{NoObserver, Scenario};
//!
//! let sc = Scenario::load(
//!     "objects/walker.yaml",
//!     "robots/pam.yaml",
//!     "scenes/bedside.yaml",
//!     "objects/walker.truth_process.yaml",
//! )?;
//! let settings = PlannerSettingsBuilder::new().horizon(10).build().expect("valid settings");
//! let (sim, mut planner) = sc.build(sc.truth_theta.clone(), settings, 300.0)?;
//! let run = sim.run(&mut planner, &mut NoObserver, 0)?;
//! println!("reached: {}, collisions: {}", run.reached(), run.collisions());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::path::{Path, PathBuf};

use super::records::SimSettings;
use super::runner::Simulator;
use super::SimError;
use crate::describe::{DescribeError, ObjectDesc, RobotDesc, SceneDesc};
use crate::model::{compile, CompileOptions, CompiledModel, ModelError, Truth};
use crate::plan::{Planner, PlannerSettings};

/// What can go wrong while loading a scenario.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// A description file (object, robot or scene) is missing or invalid.
    #[error(transparent)]
    Describe(#[from] DescribeError),
    /// The truth file is invalid, or the model does not compile.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The simulator rejects a setting or the geometry.
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// The object, robot, scene and true parameters of one closed-loop problem, loaded and checked.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The object.
    pub object: ObjectDesc,
    /// The robot.
    pub robot: RobotDesc,
    /// The scene.
    pub scene: SceneDesc,
    /// The truth file's content.
    pub truth: Truth,
    /// The truth file's path (named in errors).
    pub truth_file: PathBuf,
    /// The object's compiled model (the object file's kinematics).
    pub model: CompiledModel,
    /// The true parameter vector of `model` (noise scales default to 0).
    pub truth_theta: Vec<f64>,
}

impl Scenario {
    /// Loads and checks the four files and compiles the object's model.
    pub fn load(
        object: impl AsRef<Path>,
        robot: impl AsRef<Path>,
        scene: impl AsRef<Path>,
        truth: impl AsRef<Path>,
    ) -> Result<Self, ScenarioError> {
        let object = ObjectDesc::from_path(object)?;
        let robot = RobotDesc::from_path(robot)?;
        let scene = SceneDesc::from_path(scene)?;
        Self::from_parts(object, robot, scene, truth)
    }

    /// Builds a scenario from descriptions already loaded and a truth file.
    pub fn from_parts(
        object: ObjectDesc,
        robot: RobotDesc,
        scene: SceneDesc,
        truth: impl AsRef<Path>,
    ) -> Result<Self, ScenarioError> {
        let truth_file = truth.as_ref().to_path_buf();
        let truth = Truth::from_path(&truth_file)?;
        let model = compile(&object, &CompileOptions::default())?;
        let truth_theta = truth.theta(&model, &truth_file)?;
        Ok(Self {
            object,
            robot,
            scene,
            truth,
            truth_file,
            model,
            truth_theta,
        })
    }

    /// Simulator settings for a planner stepping every `dt` seconds, runs of at most `max_time`
    /// seconds: the process noise is the truth file's `noise_v` / `noise_w` where positive, else the
    /// simulator's default (as `pamkit sim` does).
    pub fn sim_settings(&self, dt: f64, max_time: f64) -> SimSettings {
        let tp = |k: &str| self.truth.params.get(k).copied().filter(|v| *v > 0.0);
        let d = SimSettings::default();
        SimSettings {
            dt,
            max_time,
            noise_v: tp("noise_v").unwrap_or(d.noise_v),
            noise_w: tp("noise_w").unwrap_or(d.noise_w),
            ..d
        }
    }

    /// The simulator of the true object (runs of at most `max_time` s) and a planner that plans with
    /// `theta` (all of the model's parameters, physical units) and `settings`.
    pub fn build(
        &self,
        theta: Vec<f64>,
        settings: PlannerSettings,
        max_time: f64,
    ) -> Result<(Simulator, Planner), SimError> {
        let ss = self.sim_settings(settings.dt, max_time);
        self.build_with(theta, settings, ss)
    }

    /// As [`Scenario::build`], with simulator settings of your own (their `dt` is set to the planner's).
    pub fn build_with(
        &self,
        theta: Vec<f64>,
        settings: PlannerSettings,
        mut sim: SimSettings,
    ) -> Result<(Simulator, Planner), SimError> {
        if theta.len() != self.model.layout().len() {
            return Err(SimError::Settings(format!(
                "the planner's parameter vector has {} entries, the model {}",
                theta.len(),
                self.model.layout().len()
            )));
        }
        sim.dt = settings.dt;
        let planner = Planner::new(
            self.model.clone(),
            theta,
            &self.robot,
            &self.object,
            &self.scene,
            settings,
        );
        let simulator = Simulator::new(
            &self.scene,
            &self.object,
            &self.robot,
            self.model.clone(),
            self.truth_theta.clone(),
            sim,
        )?;
        Ok((simulator, planner))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::PlannerSettingsBuilder;

    fn root(p: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
    }

    fn walker() -> Scenario {
        Scenario::load(
            root("objects/walker.yaml"),
            root("robots/pam.yaml"),
            root("scenes/simple.yaml"),
            root("objects/walker.truth_process.yaml"),
        )
        .expect("the shipped files load")
    }

    #[test]
    fn loads_the_shipped_walker_and_takes_the_truth_noise() {
        let sc = walker();
        assert_eq!(sc.truth_theta.len(), sc.model.layout().len());
        let ss = sc.sim_settings(0.5, 60.0);
        assert_eq!(ss.noise_v, 0.002);
        assert_eq!(ss.noise_w, 0.005);
        assert_eq!((ss.dt, ss.max_time), (0.5, 60.0));
    }

    #[test]
    fn a_missing_file_is_an_error_naming_it() {
        let err = Scenario::load(
            root("objects/walker.yaml"),
            root("robots/pam.yaml"),
            root("scenes/simple.yaml"),
            root("objects/no_such.truth.yaml"),
        )
        .unwrap_err();
        assert!(err.to_string().contains("no_such.truth.yaml"), "{err}");
        let err = Scenario::load(
            root("objects/nope.yaml"),
            root("robots/pam.yaml"),
            root("scenes/simple.yaml"),
            root("objects/walker.truth_process.yaml"),
        )
        .unwrap_err();
        assert!(err.to_string().contains("nope.yaml"), "{err}");
    }

    #[test]
    fn a_wrong_length_theta_is_refused_and_the_planner_takes_the_dt() {
        let sc = walker();
        let settings = PlannerSettingsBuilder::new().horizon(5).build().unwrap();
        let err = sc.build(vec![1.0; 2], settings.clone(), 10.0).unwrap_err();
        assert!(err.to_string().contains("2 entries"), "{err}");
        let (sim, planner) = sc.build(sc.truth_theta.clone(), settings.clone(), 10.0).unwrap();
        assert_eq!(sim.settings().dt, settings.dt);
        assert_eq!(planner.settings().horizon, 5);
    }
}

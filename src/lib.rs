//! pamkit: learn how a legged object moves when a robot pushes or pulls one of its legs, then plan
//! collision-free pushes and pulls that deliver it where a patient needs it.
//!
//! pamkit is the library behind the `pamkit` command line. A mobile robot (PAM: an iRobot Create 2
//! with a gripper and a one-axis load cell) grasps one leg of an unknown legged object (a hospital
//! walker, a bedside table, a chair, an IV stand, a cart), pushes or pulls it while recording force
//! and motion, learns the object's dynamic parameters by Bayesian regression with NUTS, and then plans
//! pushes and pulls around obstacles with a mixed-integer MPC whose relaxations clarabel solves.
//!
//! # Data flow
//!
//! The data flows one way: **files -> descriptions -> compiled model -> posterior -> plan -> robot**.
//! Each stage uses only the stages before it ([`plot`], [`geometry`] and [`atomic`] are helpers any
//! stage may use):
//!
//! - [`describe`]: the object, robot and scene files (YAML, URDF for object geometry), validated with
//!   errors that name file, key and line: [`describe::load`], [`describe::ObjectDesc`],
//!   [`describe::RobotDesc`], [`describe::SceneDesc`].
//! - [`data`]: trial logs (CSV) and their preparation into model inputs: [`data::TrialLog`],
//!   [`data::prepare`].
//! - [`model`]: the model compiler (family, parameter layout, log-density with gradient, the one-step
//!   simulator, linearisation) and the trial simulator: [`model::compile`], [`model::CompiledModel`],
//!   [`model::simulate_trials`].
//! - [`learn`]: the posterior by NUTS, diagnostics, prediction of held-out trials: [`learn::fit`],
//!   [`learn::Fit`], [`learn::predict()`].
//! - [`miqp`]: the mixed-integer QP/SOCP engine (branch and bound over clarabel, MPS in and out):
//!   [`miqp::ProblemBuilder`], [`miqp::MiqpSolver`], [`miqp::solve`].
//! - [`plan`]: the hybrid planner, one MPC step at a time: [`plan::Planner`], and the MIQP of one step,
//!   [`plan::OptTraj`], for callers with a model of their own.
//! - [`robot`]: the real PAM: Create 2 driver and emulator, gripper and load cell, pose feed, safety
//!   watchdogs ([`robot::SafeBase`]).
//! - [`plot`]: dependency-free SVG figures.
//!
//! [`geometry`] holds planar polygons and [`atomic`] the atomic file writes every recorded file goes
//! through. Outcomes (optimal, infeasible, stay put) are values; `Err` is for bad input and I/O, with
//! one error enum per module.
//!
//! # End to end in a few lines
//!
//! Load the shipped walker, the PAM robot and a room; simulate a few trials from the walker's true
//! parameters; learn a short posterior; plan one MPC step with the posterior mean.
//!
//! ```
//! use std::path::Path;
//! use pamkit::describe::{load, Description};
//! use pamkit::learn::{fit, LearnSettings};
//! use pamkit::model::{compile, simulate_trials, CompileOptions, SimOptions, Truth};
//! use pamkit::plan::{LegStrategy, PlanStatus, Planner, PlannerSettingsBuilder};
//!
//! let root = Path::new(env!("CARGO_MANIFEST_DIR"));
//! // 1. descriptions: every file is checked (errors name file, key and line)
//! let Description::Object(walker) = load(root.join("objects/walker.yaml"))? else { panic!("an object file") };
//! let Description::Robot(pam) = load(root.join("robots/pam.yaml"))? else { panic!("a robot file") };
//! let Description::Scene(room) = load(root.join("scenes/simple.yaml"))? else { panic!("a scene file") };
//!
//! // 2. the compiled model: family, parameter layout, priors
//! let model = compile(&walker, &CompileOptions::default())?;
//!
//! // 3. data: 8 trials (5-7 s at 1.2 kHz) simulated from true parameters (this truth file has
//! //    process noise only, so the data follow the learner's generative model exactly)
//! let truth_file = root.join("objects/walker.truth_process.yaml");
//! let truth = Truth::from_path(&truth_file)?;
//! let options = SimOptions { trials: 8, seed: 1, ..SimOptions::default() };
//! let sim = simulate_trials(&model, &walker, &pam, &truth, &truth_file, &options)?;
//! assert_eq!(sim.prepared.len(), 8);
//!
//! // 4. a short posterior (2 chains x (300 warm-up + 300 draws))
//! let settings = LearnSettings { chains: 2, tune: 300, draws: 300, seed: 1, ..LearnSettings::default() };
//! let posterior = fit(&model, &sim.prepared, &settings)?;
//! let mass = posterior.summary.iter().find(|p| p.name == "mass").unwrap();
//! // the truth lies well inside the posterior (5 posterior sd is far beyond any sampling error)
//! println!("mass {:.3} +- {:.3} kg (truth {})", mass.mean, mass.sd, truth.params["mass"]);
//! assert!((mass.mean - truth.params["mass"]).abs() < 5.0 * mass.sd, "mass {} +- {}", mass.mean, mass.sd);
//!
//! // 5. one MPC step of the planner with the posterior mean
//! let settings = PlannerSettingsBuilder::new().strategy(LegStrategy::Enumerate).build()?;
//! let mut planner = Planner::new(model, posterior.mean_theta(), &pam, &walker, &room, settings);
//! let [x, y, heading] = room.file.object.start;
//! let plan = planner.plan(&[x, y, heading, 0.0, 0.0, 0.0], &room.file.robot.start, None);
//! assert_eq!(plan.status, PlanStatus::Ok);
//! println!("hold leg {:?}, {:?} with force {:?} N", plan.leg, plan.push_or_pull, plan.force);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The crate's `examples/` show more: `custom_object.rs` (a new object declared in YAML and in code,
//! learned and planned for) and `planner_only.rs` (the MIQP-MPC engine with a model of your own).
//! `ARCHITECTURE.md` at the top of the repository maps the modules and names the traits to implement
//! for a new model family, leg strategy or driver.
#![warn(missing_docs)]

pub mod atomic;
pub mod data;
pub mod describe;
pub mod geometry;
pub mod learn;
pub mod miqp;
pub mod model;
pub mod plan;
pub mod plot;
pub mod robot;
pub mod sim;

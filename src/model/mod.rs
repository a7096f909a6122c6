//! The model compiler: from an object description to a parameter layout, a log-density over trial
//! data with its gradient, the exact one-step simulator and linearised dynamics.
//!
//! - [`Family`] (`family.rs`): the seam a new dynamics family implements, in one new file;
//!   [`PointMassWheel`] (rigid and lumped kinematics) and [`QuasiStatic`] are the two shipped.
//! - [`Layout`] (`params.rs`): names, free/fixed, bounds, transforms with log-Jacobians, log-prior.
//! - [`SuffStats`] (`stats.rs`) and [`Density`] (`density.rs`): the log-density on the
//!   sufficient-statistics path or a direct parallel sum over rows, gradient into a caller's buffer.
//! - [`step_with`], [`CompiledModel::step`], [`simulate_trials`] (`simulate.rs`) and
//!   [`CompiledModel::linearize`] (`linearize.rs`) for simulation and planning.

// Index loops over small fixed-size matrices read like the equations they implement.
#![allow(clippy::needless_range_loop)]

pub mod bench;
mod density;
mod dual;
mod family;
mod linearize;
mod params;
mod point_mass_wheel;
mod quasi_static;
mod simulate;
mod stats;

use std::path::PathBuf;
use std::sync::Arc;

pub use density::{rows_from_trials, Density, EvalPath, MAX_PARAMS};
pub use dual::{Dual, Dual8, Scalar};
pub use family::{family_for, DesignRow, DynFamily, Family, Monomials, Row, RowSums, MAX_DYN, MAX_MONOMIALS};
pub use linearize::{grasp_world, Linearization};
pub use params::{prior_logpdf, Layout, ParamSlot, Transform};
pub use point_mass_wheel::{friction_matrix, PointMassWheel};
pub use quasi_static::QuasiStatic;
pub use simulate::{
    simulate_trials, step_with, SimOptions, SimulatedTrials, TrialPlan, Truth, TruthNoise, MAX_SIMULATED_ROWS,
};
pub use stats::SuffStats;

use crate::data::PreparedTrial;
use crate::describe::{ModelSpec, ObjectDesc, ParamRole};

/// Errors of the model compiler.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The family and the priors do not fit together.
    #[error("parameter layout: {0}")]
    Layout(String),
    /// A family breaks the rules of the `Family` trait.
    #[error("family `{family}`: {message}")]
    Family {
        /// The family.
        family: String,
        /// What is wrong.
        message: String,
    },
    /// A vector has the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    Dimension {
        /// Which vector.
        what: String,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A physical value lies outside its parameter's support.
    #[error("parameter `{name}` = {value} lies outside its support ({lower}, {upper})")]
    OutOfBounds {
        /// Parameter.
        name: String,
        /// Value.
        value: f64,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// Bad trial data.
    #[error("trial {trial}, row {row}: {message}")]
    Data {
        /// Trial index.
        trial: usize,
        /// Row within the trial.
        row: usize,
        /// What is wrong.
        message: String,
    },
    /// The requested evaluation path does not apply.
    #[error("{0}")]
    Path(String),
    /// A truth file is unusable.
    #[error("{file}: {message}")]
    Truth {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Simulation settings are unusable.
    #[error("simulation: {0}")]
    Sim(String),
}

/// Result with [`ModelError`].
pub type Result<T> = std::result::Result<T, ModelError>;

/// Options of [`compile`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CompileOptions {
    /// The log-likelihood path used by [`CompiledModel::density`].
    pub path: EvalPath,
}

/// A compiled model: family, parameter layout, and the object it was compiled from.
#[derive(Debug, Clone)]
pub struct CompiledModel {
    family: Arc<dyn DynFamily>,
    layout: Layout,
    spec: ModelSpec,
    name: String,
    options: CompileOptions,
}

/// Compile an object description into a model: its family, parameter layout and priors.
///
/// ```
/// use pamkit::describe::ObjectDesc;
/// use pamkit::data::PreparedTrial;
/// use pamkit::model::{compile, CompileOptions};
/// let yaml = "name: stool\nfootprint: {box: [0.4, 0.4]}\nmodel: {family: quasi_static}\nlegs:\n  - {name: a, at: [0.15, 0.0], diameter: 0.03, contact: foot}\n";
/// let stool = ObjectDesc::from_yaml_str(yaml, "stool.yaml").unwrap();
/// let model = compile(&stool, &CompileOptions::default()).unwrap();
/// assert_eq!(model.layout().dim(), 7);
/// let trial = PreparedTrial {
///     trial: 0,
///     time: vec![0.0, 0.1, 0.2],
///     state: vec![[0.0; 6], [0.0, 0.0, 0.0, 0.01, 0.0, 0.0], [0.001, 0.0, 0.0, 0.02, 0.0, 0.0]],
///     force: vec![[1.0, 0.0]; 3],
///     grasp: vec![[0.15, 0.0]; 3],
/// };
/// let density = model.density(&[trial]).unwrap();
/// let x = vec![0.0; density.dim()];
/// let mut grad = vec![0.0; density.dim()];
/// let lp = density.logp(&x, &mut grad).unwrap();
/// assert!(lp.is_finite() && grad.iter().all(|g| g.is_finite()));
/// ```
pub fn compile(object: &ObjectDesc, options: &CompileOptions) -> Result<CompiledModel> {
    let spec = object.model();
    if spec.family != crate::describe::ModelFamily::PointMassOnWheel && spec.kinematics != Default::default() {
        return Err(ModelError::Family {
            family: spec.family.name().to_string(),
            message: format!(
                "`model.kinematics` applies to point_mass_on_wheel only; remove it from {}",
                object
                    .source
                    .as_ref()
                    .map_or("the object file".to_string(), |p| p.display().to_string())
            ),
        });
    }
    let family = family_for(spec);
    check_family(family.as_ref())?;
    let layout = Layout::new(family.parameters(), &object.params)?;
    Ok(CompiledModel {
        family,
        layout,
        spec,
        name: object.name().to_string(),
        options: *options,
    })
}

/// Check that a family keeps the rules of the trait (sizes, noise scales last).
pub fn check_family(family: &dyn DynFamily) -> Result<()> {
    let fail = |message: String| ModelError::Family {
        family: family.name().to_string(),
        message,
    };
    let ps = family.parameters();
    if ps.len() < 2 || ps[ps.len() - 2].role != ParamRole::NoiseV || ps[ps.len() - 1].role != ParamRole::NoiseW {
        return Err(fail("the last two parameters must be noise_v and noise_w".into()));
    }
    if family.n_dyn() > MAX_DYN {
        return Err(fail(format!(
            "{} dynamics parameters, at most {MAX_DYN}",
            family.n_dyn()
        )));
    }
    if let Some(m) = family.n_monomials() {
        if m > MAX_MONOMIALS {
            return Err(fail(format!("{m} monomials, at most {MAX_MONOMIALS}")));
        }
    }
    Ok(())
}

impl CompiledModel {
    /// The family.
    pub fn family(&self) -> &Arc<dyn DynFamily> {
        &self.family
    }

    /// The parameter layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Family and kinematics.
    pub fn spec(&self) -> ModelSpec {
        self.spec
    }

    /// The object's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The log-density over prepared trials, by the compile options' path.
    pub fn density(&self, trials: &[PreparedTrial]) -> Result<Density> {
        self.density_with(trials, self.options.path)
    }

    /// The log-density over prepared trials by a chosen path.
    pub fn density_with(&self, trials: &[PreparedTrial], path: EvalPath) -> Result<Density> {
        Density::new(self.family.clone(), self.layout.clone(), trials, path)
    }

    /// The log-density over transitions already extracted ([`rows_from_trials`]).
    pub fn density_from_rows(&self, rows: Vec<Row>, path: EvalPath) -> Result<Density> {
        Density::from_rows(self.family.clone(), self.layout.clone(), rows, path)
    }

    /// Physical parameters (all, in the family's order) from a map of names to values; fixed
    /// parameters take their fixed value when missing, any other missing name is an error.
    pub fn theta_from_map(&self, values: &std::collections::BTreeMap<String, f64>) -> Result<Vec<f64>> {
        for k in values.keys() {
            if self.layout.index(k).is_none() {
                return Err(ModelError::Layout(format!(
                    "unknown parameter `{k}`: expected one of {}",
                    self.layout.names().join(", ")
                )));
            }
        }
        self.layout
            .slots()
            .iter()
            .map(|s| match (values.get(s.info.name), s.prior) {
                (Some(&v), _) if v.is_finite() => Ok(v),
                (Some(&v), _) => Err(ModelError::Layout(format!("`{}` = {v} is not finite", s.info.name))),
                (None, crate::describe::Prior::Fixed(v)) => Ok(v),
                (None, _) => Err(ModelError::Layout(format!("missing a value for `{}`", s.info.name))),
            })
            .collect()
    }

    fn check_theta(&self, theta: &[f64]) -> Result<()> {
        if theta.len() != self.layout.len() {
            return Err(ModelError::Dimension {
                what: "parameter vector".into(),
                expected: self.layout.len(),
                got: theta.len(),
            });
        }
        Ok(())
    }

    /// One explicit-Euler step (MODEL.md) from `state` under `force` at world `grasp`, with physical
    /// parameters `theta` (all parameters; the noise scales are not used).
    pub fn step(&self, theta: &[f64], state: &[f64; 6], force: [f64; 2], grasp: [f64; 2], dt: f64) -> Result<[f64; 6]> {
        self.check_theta(theta)?;
        step_with(self.family.as_ref(), theta, state, force, grasp, dt)
    }

    /// Linearised dynamics `s_{k+1} ~ A_k s_k + B_k u_k + d_k` along a nominal sequence, for a grasp
    /// point fixed at `grasp_obj` in the object frame. `inputs` has one force per step; `states` one
    /// state per step (the state the step starts from).
    pub fn linearize(
        &self,
        theta: &[f64],
        states: &[[f64; 6]],
        inputs: &[[f64; 2]],
        grasp_obj: [f64; 2],
        dt: f64,
    ) -> Result<Vec<Linearization>> {
        self.check_theta(theta)?;
        if states.len() != inputs.len() {
            return Err(ModelError::Dimension {
                what: "nominal inputs".into(),
                expected: states.len(),
                got: inputs.len(),
            });
        }
        Ok(states
            .iter()
            .zip(inputs)
            .map(|(s, u)| linearize::linearize_step(self.family.as_ref(), theta, s, *u, grasp_obj, dt))
            .collect())
    }
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_sim;

//! The model families an object file may name under `model.family`, and each family's parameters:
//! their names as written under `priors:`, physical limits and default priors.
//!
//! The equations live in `crate::model`; this table is what the description layer needs to validate
//! an object file. Adding a family is a new variant here plus one file in `crate::model`.

use serde::{Deserialize, Serialize};

use super::prior::Prior;

/// A dynamics model family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ModelFamily {
    /// The paper's model: a point mass on one virtual wheel with anisotropic viscous friction.
    #[default]
    PointMassOnWheel,
    /// Friction only: velocity follows force with no inertia (objects without wheels).
    QuasiStatic,
}

/// Rigid-body kinematics (the default) or the authors' lumped variant of `point_mass_on_wheel`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Kinematics {
    /// Rigid-body acceleration of the frame origin (MODEL.md).
    #[default]
    Rigid,
    /// The authors' variant: drops the rotational terms and does not rotate the centre of mass.
    Lumped,
}

/// What a parameter is, for limits and defaults.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamRole {
    /// Mass (or inverse-force-scale in sensor units).
    Mass,
    /// Yaw inertia.
    Inertia,
    /// Centre-of-mass coordinate along x (0) or y (1) in the object frame.
    Com(usize),
    /// A viscous friction coefficient.
    Friction,
    /// The wheel's rolling direction in the object frame.
    Angle,
    /// Noise scale of the linear velocity rows.
    NoiseV,
    /// Noise scale of the angular velocity row.
    NoiseW,
}

/// One parameter of a family.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParamInfo {
    /// The key under `priors:`.
    pub name: &'static str,
    /// What it is.
    pub role: ParamRole,
    /// Unit, for summaries.
    pub unit: &'static str,
}

const fn p(name: &'static str, role: ParamRole, unit: &'static str) -> ParamInfo {
    ParamInfo { name, role, unit }
}

const POINT_MASS_ON_WHEEL: &[ParamInfo] = &[
    p("mass", ParamRole::Mass, "kg"),
    p("inertia", ParamRole::Inertia, "kg m^2"),
    p("com_x", ParamRole::Com(0), "m"),
    p("com_y", ParamRole::Com(1), "m"),
    p("mu_x", ParamRole::Friction, "N s/m"),
    p("mu_y", ParamRole::Friction, "N s/m"),
    p("wheel_angle", ParamRole::Angle, "rad"),
    p("noise_v", ParamRole::NoiseV, "m/s"),
    p("noise_w", ParamRole::NoiseW, "rad/s"),
];

const QUASI_STATIC: &[ParamInfo] = &[
    p("com_x", ParamRole::Com(0), "m"),
    p("com_y", ParamRole::Com(1), "m"),
    p("mu_x", ParamRole::Friction, "N s/m"),
    p("mu_y", ParamRole::Friction, "N s/m"),
    p("mu_theta", ParamRole::Friction, "N m s"),
    p("noise_v", ParamRole::NoiseV, "m/s"),
    p("noise_w", ParamRole::NoiseW, "rad/s"),
];

impl ModelFamily {
    /// Every family, for listings in error messages.
    pub const ALL: [ModelFamily; 2] = [ModelFamily::PointMassOnWheel, ModelFamily::QuasiStatic];

    /// The name as written in files.
    pub fn name(self) -> &'static str {
        match self {
            ModelFamily::PointMassOnWheel => "point_mass_on_wheel",
            ModelFamily::QuasiStatic => "quasi_static",
        }
    }

    /// The family's parameters, in the model's order.
    pub fn parameters(self) -> &'static [ParamInfo] {
        match self {
            ModelFamily::PointMassOnWheel => POINT_MASS_ON_WHEEL,
            ModelFamily::QuasiStatic => QUASI_STATIC,
        }
    }
}

impl ParamInfo {
    /// Physical limits, given the footprint's bounds (for the centre of mass).
    pub fn limits(&self, footprint: ([f64; 2], [f64; 2])) -> (f64, f64) {
        match self.role {
            ParamRole::Mass | ParamRole::Inertia | ParamRole::Friction => (0.0, f64::INFINITY),
            ParamRole::Com(k) => (footprint.0[k], footprint.1[k]),
            ParamRole::Angle => (-std::f64::consts::PI, std::f64::consts::PI),
            ParamRole::NoiseV | ParamRole::NoiseW => (0.0, f64::INFINITY),
        }
    }

    /// The prior used when the object file gives none. `mass` and `inertia` are prior means from a
    /// URDF's `<inertial>` when present.
    pub fn default_prior(&self, footprint: ([f64; 2], [f64; 2]), mass: Option<f64>, inertia: Option<f64>) -> Prior {
        let (lower, upper) = self.limits(footprint);
        match self.role {
            ParamRole::Mass => {
                let m = mass.unwrap_or(10.0);
                Prior::TruncatedNormal {
                    mean: m,
                    sd: m,
                    lower,
                    upper,
                }
            }
            ParamRole::Inertia => {
                let i = inertia.unwrap_or(1.0);
                Prior::TruncatedNormal {
                    mean: i,
                    sd: i,
                    lower,
                    upper,
                }
            }
            ParamRole::Com(_) => Prior::TruncatedNormal {
                mean: 0.5 * (lower + upper),
                sd: 0.25 * (upper - lower),
                lower,
                upper,
            },
            ParamRole::Friction => Prior::TruncatedNormal {
                mean: 10.0,
                sd: 10.0,
                lower,
                upper,
            },
            ParamRole::Angle => Prior::Fixed(0.0),
            ParamRole::NoiseV => Prior::HalfNormal { scale: 0.05 },
            ParamRole::NoiseW => Prior::HalfNormal { scale: 0.2 },
        }
    }
}

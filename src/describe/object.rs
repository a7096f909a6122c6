//! Object descriptions (`objects/<name>.yaml`): legs, wheels, footprint, model family and priors.
//!
//! An object file may point to a URDF (`urdf:`) for its geometry; keys in the YAML override or
//! complete what the URDF gives.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::error::Result;
use super::family::{Kinematics, ModelFamily, ParamInfo};
use super::prior::{Prior, PriorSpec};
use super::urdf::{self, ImportOptions, UrdfError, UrdfObject};
use super::yaml::{self, Checker};
use crate::geometry::Polygon;

/// How a leg touches the floor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Contact {
    /// A fixed wheel (rolls along one direction).
    Wheel,
    /// A swivelling caster.
    Caster,
    /// A sliding glide.
    Glide,
    /// A foot that rests (high friction).
    Foot,
}

/// A wheel on a leg.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wheel {
    /// Wheel diameter (m).
    pub diameter: f64,
    /// Rolling direction in the object frame, degrees from +x.
    #[serde(default)]
    pub axis_deg: f64,
}

/// One leg: a contact point with the floor, in the object frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Leg {
    /// Unique name.
    pub name: String,
    /// Position `[x, y]` in the object frame (m).
    pub at: [f64; 2],
    /// Diameter of the leg where a gripper holds it (m).
    pub diameter: f64,
    /// How it touches the floor.
    pub contact: Contact,
    /// The wheel, for `contact: wheel` or `caster`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel: Option<Wheel>,
}

/// The footprint: exactly one of `box` or `polygon`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Footprint {
    /// `[x extent, y extent]`, centred on the frame origin.
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    pub box_: Option<[f64; 2]>,
    /// Vertices `[[x, y], ...]` in the object frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Vec<[f64; 2]>>,
}

/// Which dynamics model to compile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// The family.
    #[serde(default)]
    pub family: ModelFamily,
    /// Kinematics of `point_mass_on_wheel`.
    #[serde(default)]
    pub kinematics: Kinematics,
}

/// How `pamkit learn` prepares this object's trial logs (FORMATS.md, `learning:`). Every key is optional.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningSpec {
    /// Keep every k-th logged row and recompute the velocities over the longer step
    /// (`data::PrepareOptions::decimate`); absent or 1: every row, velocities as logged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decimate: Option<usize>,
}

/// An object file exactly as written (the contract of FORMATS.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectFile {
    /// Name.
    pub name: String,
    /// Free-text category.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub category: Option<String>,
    /// Free-text description.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// A URDF file for the geometry, relative to this file's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// The footprint (required unless a URDF gives it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub footprint: Option<Footprint>,
    /// Height (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    /// The legs (required unless a URDF gives them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub legs: Option<Vec<Leg>>,
    /// The model family.
    #[serde(default)]
    pub model: ModelSpec,
    /// Priors by parameter name; parameters not listed take their family's default.
    #[serde(default)]
    pub priors: BTreeMap<String, PriorSpec>,
    /// How learning prepares the trial logs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learning: Option<LearningSpec>,
}

/// A parameter with its resolved prior.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamPrior {
    /// Which parameter.
    pub info: ParamInfo,
    /// Its prior.
    pub prior: Prior,
    /// Whether the prior came from the file (`false`: the family's default).
    pub from_file: bool,
}

/// A validated object: geometry resolved (YAML over URDF), priors resolved in the family's order.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectDesc {
    /// The file as written.
    pub file: ObjectFile,
    /// Where it was read from, if from disk.
    pub source: Option<PathBuf>,
    /// The footprint polygon, counter-clockwise, object frame.
    pub footprint: Polygon,
    /// The legs.
    pub legs: Vec<Leg>,
    /// Every parameter of the family with its prior.
    pub params: Vec<ParamPrior>,
    /// The URDF the geometry came from, if any.
    pub urdf: Option<UrdfObject>,
}

impl ObjectFile {
    /// The YAML text of this file.
    pub fn to_yaml(&self) -> String {
        serde_yaml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }
}

impl ObjectDesc {
    /// Read and validate an object file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = yaml::read_text(path)?;
        Self::from_yaml_str(&text, path)
    }

    /// Validate an object file's text; `path` names it in errors and anchors a relative `urdf:`.
    pub fn from_yaml_str(text: &str, path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let file: ObjectFile = yaml::parse(path, text)?;
        Self::from_file(file, text, path)
    }

    /// Validate a parsed object file. `text` (may be empty) is used to find lines for errors.
    pub fn from_file(file: ObjectFile, text: &str, path: &Path) -> Result<Self> {
        Self::from_parts(file, text, path, None)
    }

    /// [`from_file`](Self::from_file) with an already imported URDF (which then gives the
    /// inertial prior means) instead of the file's `urdf:` key.
    fn from_parts(file: ObjectFile, text: &str, path: &Path, imported: Option<UrdfObject>) -> Result<Self> {
        let mut ck = Checker::new(text);
        let urdf = match (imported, &file.urdf) {
            (Some(u), _) => Some(u),
            (None, None) => None,
            (None, Some(rel)) => {
                let p = path.parent().unwrap_or(Path::new(".")).join(rel);
                if !p.is_file() {
                    ck.fail(
                        "urdf",
                        format!(
                            "no file at {} (the path is relative to this file's folder)",
                            p.display()
                        ),
                    );
                    None
                } else {
                    match urdf::import_file(&p, &ImportOptions::default()) {
                        Ok(u) => Some(u),
                        // a mesh-only URDF: the YAML overlay declares the legs and footprint itself
                        Err(UrdfError::NoContact { partial, .. })
                            if file.legs.is_some() && file.footprint.is_some() =>
                        {
                            Some(*partial)
                        }
                        // reported at the `urdf` key, so the message names this file and the URDF
                        Err(e) => {
                            ck.fail("urdf", e.to_string());
                            None
                        }
                    }
                }
            }
        };
        // a `urdf:` that failed is reported once, not again as missing legs and footprint
        let urdf_failed = file.urdf.is_some() && urdf.is_none();
        ck.require(!file.name.trim().is_empty(), "name", "must not be empty");
        if let Some(LearningSpec { decimate: Some(0) }) = file.learning {
            ck.fail(
                "learning.decimate",
                "must be at least 1 (1 keeps every row, k keeps every k-th)",
            );
        }
        if let Some(h) = file.height {
            ck.positive("height", h);
        }

        let footprint = match (&file.footprint, &urdf) {
            (Some(fp), _) => check_footprint(fp, &mut ck),
            (None, Some(u)) => Some(u.footprint.clone()),
            (None, None) if urdf_failed => None,
            (None, None) => {
                ck.fail(
                    "footprint",
                    "missing: give {box: [x, y]} or {polygon: [[x, y], ...]} (or a `urdf:`)",
                );
                None
            }
        };
        let legs = match (&file.legs, &urdf) {
            (Some(legs), _) => legs.clone(),
            (None, Some(u)) => u.legs.clone(),
            (None, None) if urdf_failed => Vec::new(),
            (None, None) => {
                ck.fail(
                    "legs",
                    "missing: list at least one leg, e.g. - {name: a, at: [0.2, 0.2], diameter: 0.03, contact: glide}",
                );
                Vec::new()
            }
        };
        if !(urdf_failed && file.legs.is_none()) {
            check_legs(&legs, file.legs.is_some(), footprint.as_ref(), &mut ck);
        }

        let fp_bounds = footprint
            .as_ref()
            .map(|f| f.bounds())
            .unwrap_or(([-1.0, -1.0], [1.0, 1.0]));
        let params = resolve_priors(&file, fp_bounds, urdf.as_ref(), &mut ck);
        ck.finish(path)?;
        Ok(ObjectDesc {
            footprint: footprint.unwrap_or_else(|| Polygon::new(Vec::new())),
            legs,
            params,
            urdf,
            source: Some(path.to_path_buf()),
            file,
        })
    }

    /// An object from a URDF alone: geometry from the file, default priors (inertial values as means).
    pub fn from_urdf_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let u = urdf::import_file(path, &ImportOptions::default())?;
        let file = ObjectFile {
            name: u.name.clone(),
            category: None,
            description: Some(format!("imported from {}", path.display())),
            urdf: None,
            footprint: Some(Footprint {
                box_: None,
                polygon: Some(u.footprint.vertices.clone()),
            }),
            height: u.height,
            legs: Some(u.legs.clone()),
            model: ModelSpec::default(),
            priors: BTreeMap::new(),
            learning: None,
        };
        Self::from_parts(file, "", path, Some(u))
    }

    /// The object's name.
    pub fn name(&self) -> &str {
        &self.file.name
    }

    /// The model family and kinematics.
    pub fn model(&self) -> ModelSpec {
        self.file.model
    }

    /// The resolved prior of a parameter by name.
    pub fn prior(&self, name: &str) -> Option<Prior> {
        self.params.iter().find(|p| p.info.name == name).map(|p| p.prior)
    }
}

fn check_footprint(fp: &Footprint, ck: &mut Checker<'_>) -> Option<Polygon> {
    match (fp.box_, &fp.polygon) {
        (Some([x, y]), None) => {
            let ok = ck.positive("footprint.box", x) & ck.positive("footprint.box", y);
            ok.then(|| Polygon::centered_box([x, y]))
        }
        (None, Some(v)) => {
            if !v.iter().all(|p| ck.all_finite("footprint.polygon", p)) {
                return None;
            }
            let poly = Polygon::new(v.clone());
            if v.len() < 3 {
                ck.fail(
                    "footprint.polygon",
                    format!("needs at least 3 vertices, got {}", v.len()),
                );
                None
            } else if poly.self_intersects() {
                ck.fail(
                    "footprint.polygon",
                    "edges cross: list the vertices in order around the outline",
                );
                None
            } else if poly.area() <= 1e-9 {
                ck.fail("footprint.polygon", "has zero area");
                None
            } else {
                Some(poly.ccw())
            }
        }
        _ => {
            ck.fail(
                "footprint",
                "give exactly one of {box: [x, y]} or {polygon: [[x, y], ...]}",
            );
            None
        }
    }
}

fn check_legs(legs: &[Leg], from_yaml: bool, footprint: Option<&Polygon>, ck: &mut Checker<'_>) {
    if legs.is_empty() {
        ck.fail("legs", "at least one leg is needed");
    }
    let prefix = if from_yaml { "legs" } else { "urdf" };
    for (i, leg) in legs.iter().enumerate() {
        let k = |s: &str| format!("{prefix}[{i}]{s}");
        ck.require(!leg.name.trim().is_empty(), k(".name"), "must not be empty");
        if legs[..i].iter().any(|l| l.name == leg.name) {
            ck.fail(
                k(".name"),
                format!("leg name `{}` is used twice: names must be unique", leg.name),
            );
        }
        let at_ok = ck.all_finite(&k(".at"), &leg.at);
        ck.positive(&k(".diameter"), leg.diameter);
        match (&leg.wheel, leg.contact) {
            (Some(w), Contact::Wheel | Contact::Caster) => {
                ck.positive(&k(".wheel.diameter"), w.diameter);
                ck.finite(&k(".wheel.axis_deg"), w.axis_deg);
            }
            (Some(_), c) => ck.fail(
                k(".wheel"),
                format!("a `{c:?}` contact has no wheel: use contact: wheel or caster, or drop `wheel`").to_lowercase(),
            ),
            (None, _) => {}
        }
        if let (true, Some(fp)) = (at_ok, footprint) {
            if !fp.contains(leg.at, 1e-6) {
                ck.fail(
                    k(".at"),
                    format!(
                        "leg `{}` at [{}, {}] lies outside the footprint: move it or grow the footprint",
                        leg.name, leg.at[0], leg.at[1]
                    ),
                );
            }
        }
    }
}

fn resolve_priors(
    file: &ObjectFile,
    fp: ([f64; 2], [f64; 2]),
    urdf: Option<&UrdfObject>,
    ck: &mut Checker<'_>,
) -> Vec<ParamPrior> {
    let family = file.model.family;
    let infos = family.parameters();
    for key in file.priors.keys() {
        if !infos.iter().any(|p| p.name == key) {
            let names: Vec<_> = infos.iter().map(|p| p.name).collect();
            ck.fail(
                format!("priors.{key}"),
                format!(
                    "unknown parameter `{key}` for family {}: expected one of {}",
                    family.name(),
                    names.join(", ")
                ),
            );
        }
    }
    let mut out = Vec::with_capacity(infos.len());
    for info in infos {
        let limits = info.limits(fp);
        let (prior, from_file) = match file.priors.get(info.name) {
            Some(spec) => match spec.resolve(&format!("priors.{}", info.name), limits, ck) {
                Some(p) => (p, true),
                None => continue,
            },
            None => (
                info.default_prior(fp, urdf.and_then(|u| u.mass), urdf.and_then(|u| u.inertia)),
                false,
            ),
        };
        out.push(ParamPrior {
            info: *info,
            prior,
            from_file,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const WALKER: &str = "name: w\nfootprint: {box: [0.4, 0.6]}\nlegs:\n  - {name: a, at: [0.178, 0.273], diameter: 0.025, contact: wheel, wheel: {diameter: 0.075}}\n  - {name: b, at: [-0.178, 0.273], diameter: 0.025, contact: glide}\npriors:\n  mass: {mean: 6.0, sd: 3.0, bounds: [0.5, 20.0]}\n";

    #[test]
    fn loads_and_fills_default_priors() {
        let o = ObjectDesc::from_yaml_str(WALKER, "w.yaml").unwrap();
        assert_eq!(o.legs.len(), 2);
        assert_eq!(o.params.len(), 9);
        assert!(o.params[0].from_file && !o.params[1].from_file);
        assert_eq!(o.prior("com_x").unwrap().bounds(), (-0.2, 0.2));
    }

    #[test]
    fn reports_every_problem_with_lines() {
        let bad = WALKER
            .replace("0.178, 0.273", "0.5, 0.273")
            .replace("sd: 3.0", "sd: -1.0");
        let e = ObjectDesc::from_yaml_str(&bad, "w.yaml").unwrap_err().to_string();
        assert!(e.contains("line 4, key `legs[0].at`"), "{e}");
        assert!(e.contains("key `priors.mass.sd`"), "{e}");
    }
}

//! Parameter files: true parameters for simulation (`objects/<name>.truth.yaml`: a `params:` map and
//! an optional `noise:` block, read in full by `crate::model::Truth`) and fixed parameter sets for
//! prediction (`*.params.yaml`: a flat map from parameter names to numbers). `pamkit check` validates
//! their shape here: known parameter names, finite numbers, non-negative noise.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::error::Result;
use super::family::ModelFamily;
use super::yaml::Checker;

/// A parameter file, validated for shape.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamsDesc {
    /// Where it was read from.
    pub source: PathBuf,
    /// Parameter values by name.
    pub params: BTreeMap<String, f64>,
    /// Measurement-noise entries of a truth file.
    pub noise: BTreeMap<String, f64>,
}

/// Every parameter name of every family.
fn known(name: &str) -> bool {
    ModelFamily::ALL
        .iter()
        .any(|f| f.parameters().iter().any(|p| p.name == name))
}

/// Whether a YAML mapping's top-level keys make it a parameter file: a `params` key, or mostly
/// parameter names (so a typo in one name is reported as such, not as an unknown kind of file).
pub fn looks_like_params(keys: &[String]) -> bool {
    keys.iter().any(|k| k == "params") || 2 * keys.iter().filter(|k| known(k)).count() > keys.len()
}

impl ParamsDesc {
    /// Validate the text of a parameter file.
    pub fn from_yaml_str(text: &str, path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let value: serde_yaml::Value = super::yaml::parse(path, text)?;
        let mut ck = Checker::new(text);
        let Some(map) = value.as_mapping().cloned() else {
            return Err(super::DescribeError::Invalid {
                file: path.to_path_buf(),
                problems: vec![super::Problem {
                    at: super::Location::default(),
                    message: "not a parameter file: write `name: value` lines (or a `params:` map)".into(),
                }],
            });
        };
        let (params_val, noise_val, prefix) = if map.contains_key("params") {
            for k in map.keys() {
                let k = k.as_str().unwrap_or("?");
                if k != "params" && k != "noise" {
                    ck.fail(
                        k,
                        format!("unknown key `{k}`: a truth file has `params` and optionally `noise`"),
                    );
                }
            }
            (
                map.get("params").cloned().unwrap_or_default(),
                map.get("noise").cloned(),
                "params.",
            )
        } else {
            (value.clone(), None, "")
        };
        let mut params = BTreeMap::new();
        for (k, v) in params_val.as_mapping().cloned().unwrap_or_default() {
            let name = k.as_str().unwrap_or("?").to_string();
            let key = format!("{prefix}{name}");
            if !known(&name) {
                ck.fail(&key, format!("`{name}` is not a parameter of any model family"));
                continue;
            }
            match v.as_f64() {
                Some(x) if x.is_finite() => {
                    params.insert(name, x);
                }
                _ => ck.fail(&key, "must be a finite number"),
            }
        }
        if params.is_empty() {
            ck.fail(
                prefix.trim_end_matches('.'),
                "no parameter values: write `name: value` lines",
            );
        }
        let mut noise = BTreeMap::new();
        if let Some(n) = noise_val {
            for (k, v) in n.as_mapping().cloned().unwrap_or_default() {
                let name = k.as_str().unwrap_or("?").to_string();
                let key = format!("noise.{name}");
                match v.as_f64() {
                    Some(x) if x.is_finite() && x >= 0.0 => {
                        noise.insert(name, x);
                    }
                    _ => ck.fail(&key, "must be a finite number of at least 0"),
                }
            }
        }
        ck.finish(path)?;
        Ok(Self {
            source: path.to_path_buf(),
            params,
            noise,
        })
    }

    /// Read and validate a parameter file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = super::yaml::read_text(path)?;
        Self::from_yaml_str(&text, path)
    }
}

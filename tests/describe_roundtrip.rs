//! Property test: randomly generated valid object files survive write -> read unchanged.

use std::collections::BTreeMap;

use pamkit::describe::{Contact, Footprint, ModelFamily, ModelSpec, ObjectDesc, ObjectFile, PriorSpec, Wheel};
use proptest::prelude::*;

fn leg_strategy(hx: f64, hy: f64) -> impl Strategy<Value = (f64, f64, f64, u8, f64)> {
    (-hx..hx, -hy..hy, 0.005f64..0.08, 0u8..4, 0.02f64..0.2)
}

fn object_strategy() -> impl Strategy<Value = ObjectFile> {
    (0.2f64..2.0, 0.2f64..2.0, any::<bool>(), 1usize..7, any::<bool>())
        .prop_flat_map(|(sx, sy, quasi, n, polygon)| {
            let legs = proptest::collection::vec(leg_strategy(sx / 2.0, sy / 2.0), n);
            let priors = (0.1f64..50.0, 0.01f64..30.0, 0.01f64..2.0, -0.05f64..0.05, 0.001f64..1.0);
            (Just((sx, sy, quasi, polygon)), legs, priors, "[a-z][a-z_]{0,12}")
        })
        .prop_map(
            |((sx, sy, quasi, polygon), legs, (mass, sd, upper_mul, com, noise), name)| {
                let legs = legs
                    .into_iter()
                    .enumerate()
                    .map(|(i, (x, y, d, c, wd))| {
                        let contact = [Contact::Wheel, Contact::Caster, Contact::Glide, Contact::Foot][c as usize];
                        let wheel = matches!(contact, Contact::Wheel | Contact::Caster).then_some(Wheel {
                            diameter: wd,
                            axis_deg: 10.0 * x,
                        });
                        pamkit::describe::Leg {
                            name: format!("leg{i}"),
                            at: [x, y],
                            diameter: d,
                            contact,
                            wheel,
                        }
                    })
                    .collect();
                let footprint = if polygon {
                    Footprint {
                        box_: None,
                        polygon: Some(vec![
                            [-sx / 2.0, -sy / 2.0],
                            [sx / 2.0, -sy / 2.0],
                            [sx / 2.0, sy / 2.0],
                            [-sx / 2.0, sy / 2.0],
                        ]),
                    }
                } else {
                    Footprint {
                        box_: Some([sx, sy]),
                        polygon: None,
                    }
                };
                let mut priors = BTreeMap::new();
                priors.insert(
                    "com_x".to_string(),
                    PriorSpec {
                        mean: Some(com),
                        sd: Some(0.1),
                        ..Default::default()
                    },
                );
                priors.insert(
                    "noise_v".to_string(),
                    PriorSpec {
                        half_normal: Some(noise),
                        ..Default::default()
                    },
                );
                priors.insert(
                    "mu_y".to_string(),
                    PriorSpec {
                        uniform: Some([0.0, 10.0 + mass]),
                        ..Default::default()
                    },
                );
                let family = if quasi {
                    ModelFamily::QuasiStatic
                } else {
                    priors.insert(
                        "mass".to_string(),
                        PriorSpec {
                            mean: Some(mass),
                            sd: Some(sd),
                            bounds: Some([0.0, mass * (1.0 + upper_mul)]),
                            ..Default::default()
                        },
                    );
                    priors.insert(
                        "wheel_angle".to_string(),
                        PriorSpec {
                            fixed: Some(com),
                            ..Default::default()
                        },
                    );
                    ModelFamily::PointMassOnWheel
                };
                ObjectFile {
                    name,
                    category: Some("random".into()),
                    description: None,
                    urdf: None,
                    footprint: Some(footprint),
                    height: Some(sx),
                    legs: Some(legs),
                    model: ModelSpec {
                        family,
                        ..Default::default()
                    },
                    priors,
                    learning: None,
                }
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn valid_objects_round_trip(file in object_strategy()) {
        let yaml = file.to_yaml();
        let desc = ObjectDesc::from_yaml_str(&yaml, "random.yaml").map_err(|e| TestCaseError::fail(format!("{e}\n{yaml}")))?;
        prop_assert_eq!(&desc.file, &file);
        // and once more through the loaded description
        let again = ObjectDesc::from_yaml_str(&desc.file.to_yaml(), "random.yaml").unwrap();
        prop_assert_eq!(again, desc);
    }
}

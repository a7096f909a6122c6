//! Tests of the model compiler: paths agree, gradients match finite differences, the linear design
//! matches the dynamics, the linearisation matches finite differences of `step`.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};

use super::*;
use crate::describe::ObjectDesc;

const PMW_FREE_ANGLE: &str = "name: w\nfootprint: {box: [0.4, 0.6]}\nmodel: {family: point_mass_on_wheel, kinematics: KIN}\nlegs:\n  - {name: a, at: [0.178, 0.273], diameter: 0.03, contact: wheel, wheel: {diameter: 0.075}}\n  - {name: b, at: [-0.178, -0.273], diameter: 0.03, contact: glide}\npriors:\n  mass: {mean: 6.0, sd: 3.0, bounds: [0.5, 20.0]}\n  inertia: {mean: 0.8, sd: 0.8, bounds: [0.01, 10.0]}\n  com_x: {mean: 0.0, sd: 0.1}\n  com_y: {mean: 0.0, sd: 0.1}\n  mu_x: {mean: 5.0, sd: 5.0, bounds: [0.0, 100.0]}\n  mu_y: {uniform: [0.0, 100.0]}\n  wheel_angle: {mean: 0.1, sd: 0.5}\n  noise_v: {half_normal: 0.05}\n  noise_w: {half_normal: 0.2}\n";
const QS: &str = "name: stool\nfootprint: {box: [0.4, 0.4]}\nmodel: {family: quasi_static}\nlegs:\n  - {name: a, at: [0.15, 0.0], diameter: 0.03, contact: foot}\n  - {name: b, at: [-0.1, 0.12], diameter: 0.03, contact: foot}\npriors:\n  mu_theta: {mean: 2.0, sd: 2.0}\n";

/// Every family and kinematics, with free and fixed `wheel_angle`.
pub(crate) fn models() -> Vec<(String, CompiledModel)> {
    let mut out = Vec::new();
    for kin in ["rigid", "lumped"] {
        let free = ObjectDesc::from_yaml_str(&PMW_FREE_ANGLE.replace("KIN", kin), "w.yaml").unwrap();
        out.push((
            format!("pmw {kin} free angle"),
            compile(&free, &CompileOptions::default()).unwrap(),
        ));
        let fixed_txt = PMW_FREE_ANGLE
            .replace("KIN", kin)
            .replace("wheel_angle: {mean: 0.1, sd: 0.5}", "wheel_angle: {fixed: 0.3}");
        let fixed = ObjectDesc::from_yaml_str(&fixed_txt, "w.yaml").unwrap();
        out.push((
            format!("pmw {kin} fixed angle"),
            compile(&fixed, &CompileOptions::default()).unwrap(),
        ));
    }
    let qs = ObjectDesc::from_yaml_str(QS, "stool.yaml").unwrap();
    out.push(("quasi_static".into(), compile(&qs, &CompileOptions::default()).unwrap()));
    out
}

fn normal(rng: &mut StdRng) -> f64 {
    StandardNormal.sample(rng)
}

pub(crate) fn random_rows(rng: &mut StdRng, n: usize) -> Vec<Row> {
    (0..n)
        .map(|_| {
            let th: f64 = rng.random_range(-3.0..3.0);
            let p = [rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)];
            let leg = [rng.random_range(-0.2..0.2), rng.random_range(-0.3..0.3)];
            let (st, ct) = th.sin_cos();
            Row::new(
                [p[0], p[1], th, 0.3 * normal(rng), 0.3 * normal(rng), 0.5 * normal(rng)],
                [20.0 * normal(rng), 20.0 * normal(rng)],
                [p[0] + ct * leg[0] - st * leg[1], p[1] + st * leg[0] + ct * leg[1]],
                rng.random_range(0.05..0.15),
                [0.3 * normal(rng), 0.3 * normal(rng), 0.5 * normal(rng)],
            )
        })
        .collect()
}

fn close(a: f64, b: f64, rel: f64, scale: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(scale)
}

#[test]
fn design_rows_reproduce_the_dynamics_residual() {
    let mut rng = StdRng::seed_from_u64(11);
    for (label, model) in models() {
        let fam = model.family().as_ref();
        let m = fam.n_monomials().unwrap();
        let lay = model.layout();
        for _ in 0..50 {
            let x: Vec<f64> = (0..lay.dim()).map(|_| normal(&mut rng)).collect();
            let mut theta = vec![0.0; lay.len()];
            lay.constrain(&x, &mut theta).unwrap();
            let mut mono = Monomials::default();
            fam.monomials(&theta[..fam.n_dyn()], &mut mono);
            for row in random_rows(&mut rng, 5) {
                let mut d = DesignRow::default();
                fam.design_row(&row, &mut d);
                let e: Vec<f64> = (0..3)
                    .map(|r| d.z[r] - (0..m).map(|k| d.phi[r][k] * mono.psi[k]).sum::<f64>())
                    .collect();
                let pred = fam.next_velocity_f64(&theta[..fam.n_dyn()], &row.state, &row.force, &row.grasp, row.dt);
                let (st, ct) = row.state[2].sin_cos();
                let w = [row.next[0] - pred[0], row.next[1] - pred[1]];
                let body = [ct * w[0] + st * w[1], -st * w[0] + ct * w[1], row.next[2] - pred[2]];
                for r in 0..3 {
                    assert!(
                        (e[r] - body[r]).abs() < 1e-11,
                        "{label}: row {r}: {} vs {}",
                        e[r],
                        body[r]
                    );
                }
            }
        }
    }
}

#[test]
fn monomial_jacobians_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(12);
    for (label, model) in models() {
        let fam = model.family().as_ref();
        let (m, nd) = (fam.n_monomials().unwrap(), fam.n_dyn());
        assert_eq!(fam.monomial_names().len(), m);
        let lay = model.layout();
        let x: Vec<f64> = (0..lay.dim()).map(|_| normal(&mut rng)).collect();
        let mut theta = vec![0.0; lay.len()];
        lay.constrain(&x, &mut theta).unwrap();
        let mut mono = Monomials::default();
        fam.monomials(&theta[..nd], &mut mono);
        for j in 0..nd {
            let h = 1e-6 * (1.0 + theta[j].abs());
            let (mut tp, mut tm) = (theta.clone(), theta.clone());
            tp[j] += h;
            tm[j] -= h;
            let (mut a, mut b) = (Monomials::default(), Monomials::default());
            fam.monomials(&tp[..nd], &mut a);
            fam.monomials(&tm[..nd], &mut b);
            for k in 0..m {
                let fd = (a.psi[k] - b.psi[k]) / (2.0 * h);
                assert!(
                    close(mono.jac[k][j], fd, 1e-5, 1e-6),
                    "{label}: d {} / d theta_{j}: {} vs {fd}",
                    fam.monomial_names()[k],
                    mono.jac[k][j]
                );
            }
        }
    }
}

#[test]
fn all_paths_agree_on_log_density_and_gradient() {
    let mut rng = StdRng::seed_from_u64(13);
    let mut worst: f64 = 0.0;
    for (label, model) in models() {
        let rows = random_rows(&mut rng, 10_000);
        let paths = [EvalPath::Stats, EvalPath::Direct, EvalPath::DirectDynamics];
        let ds: Vec<Density> = paths
            .iter()
            .map(|&p| model.density_from_rows(rows.clone(), p).unwrap())
            .collect();
        assert_eq!(ds[0].path(), EvalPath::Stats);
        let dim = ds[0].dim();
        for _ in 0..20 {
            let x: Vec<f64> = (0..dim).map(|_| normal(&mut rng)).collect();
            let mut g0 = vec![0.0; dim];
            let l0 = ds[0].logp(&x, &mut g0).unwrap();
            assert!(l0.is_finite());
            let gmax = g0.iter().fold(0.0f64, |a, g| a.max(g.abs()));
            for (d, p) in ds[1..].iter().zip(&paths[1..]) {
                let mut g = vec![0.0; dim];
                let l = d.logp(&x, &mut g).unwrap();
                worst = worst.max((l - l0).abs() / l0.abs());
                assert!(close(l, l0, 1e-9, 0.0), "{label} {p:?}: logp {l} vs {l0}");
                for k in 0..dim {
                    worst = worst.max((g[k] - g0[k]).abs() / g0[k].abs().max(1e-6 * gmax));
                    assert!(
                        close(g[k], g0[k], 1e-9, 1e-6 * gmax),
                        "{label} {p:?}: grad[{k}] {} vs {}",
                        g[k],
                        g0[k]
                    );
                }
            }
        }
    }
    eprintln!("worst relative disagreement between paths: {worst:.2e}");
}

#[test]
fn gradients_match_central_finite_differences() {
    let mut rng = StdRng::seed_from_u64(14);
    for (label, model) in models() {
        let rows = random_rows(&mut rng, 2_000);
        for path in [EvalPath::Stats, EvalPath::DirectDynamics] {
            let d = model.density_from_rows(rows.clone(), path).unwrap();
            let dim = d.dim();
            for _ in 0..5 {
                let x: Vec<f64> = (0..dim).map(|_| normal(&mut rng)).collect();
                let mut g = vec![0.0; dim];
                d.logp(&x, &mut g).unwrap();
                let mut scratch = vec![0.0; dim];
                for k in 0..dim {
                    let h = 1e-5;
                    let (mut xp, mut xm) = (x.clone(), x.clone());
                    xp[k] += h;
                    xm[k] -= h;
                    let fd = (d.logp(&xp, &mut scratch).unwrap() - d.logp(&xm, &mut scratch).unwrap()) / (2.0 * h);
                    assert!(
                        close(g[k], fd, 1e-5, 1e-3),
                        "{label} {path:?}: grad[{k}] {} vs fd {fd}",
                        g[k]
                    );
                }
            }
        }
    }
}

#[test]
fn log_density_is_likelihood_plus_prior_plus_jacobian() {
    let mut rng = StdRng::seed_from_u64(15);
    let (_, model) = models().remove(0);
    let d = model
        .density_from_rows(random_rows(&mut rng, 500), EvalPath::Stats)
        .unwrap();
    let lay = model.layout();
    let x: Vec<f64> = (0..lay.dim()).map(|_| normal(&mut rng)).collect();
    let mut theta = vec![0.0; lay.len()];
    lay.constrain(&x, &mut theta).unwrap();
    let mut gt = vec![0.0; lay.len()];
    let ll = d.log_likelihood(&theta, &mut gt).unwrap();
    let lp = lay.log_prior(&theta, &mut gt);
    let lj: f64 = lay
        .free()
        .iter()
        .enumerate()
        .map(|(k, &i)| lay.slots()[i].transform.unwrap().forward(x[k]).2)
        .sum();
    let mut g = vec![0.0; lay.dim()];
    let total = d.logp(&x, &mut g).unwrap();
    assert!((total - (ll + lp + lj)).abs() < 1e-9 * total.abs());
    // the likelihood by hand from the residuals
    let nd = model.family().n_dyn();
    let (sv, sw) = (theta[nd], theta[nd + 1]);
    let mut by_hand = 0.0;
    // the same rows as above: same seed, drawn first
    let rows = random_rows(&mut StdRng::seed_from_u64(15), 500);
    for row in &rows {
        let p = model.step(&theta, &row.state, row.force, row.grasp, row.dt).unwrap();
        for k in 0..3 {
            let s = if k < 2 { sv } else { sw };
            let e = row.next[k] - p[3 + k];
            by_hand += -0.5 * (e / s).powi(2) - s.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln();
        }
    }
    assert!((by_hand - ll).abs() < 1e-9 * ll.abs(), "{by_hand} vs {ll}");
}

#[test]
fn linearization_matches_finite_differences_of_step() {
    let mut rng = StdRng::seed_from_u64(16);
    for (label, model) in models() {
        let lay = model.layout();
        let x: Vec<f64> = (0..lay.dim()).map(|_| normal(&mut rng)).collect();
        let mut theta = vec![0.0; lay.len()];
        lay.constrain(&x, &mut theta).unwrap();
        let leg = [0.178, -0.273];
        let states: Vec<[f64; 6]> = (0..4)
            .map(|_| {
                [
                    normal(&mut rng),
                    normal(&mut rng),
                    2.0 * normal(&mut rng),
                    0.3 * normal(&mut rng),
                    0.3 * normal(&mut rng),
                    0.5 * normal(&mut rng),
                ]
            })
            .collect();
        let inputs: Vec<[f64; 2]> = (0..4)
            .map(|_| [10.0 * normal(&mut rng), 10.0 * normal(&mut rng)])
            .collect();
        let dt = 0.1;
        let lins = model.linearize(&theta, &states, &inputs, leg, dt).unwrap();
        let f = |s: &[f64; 6], u: [f64; 2]| {
            let g = grasp_world(s, leg);
            model.step(&theta, s, u, g, dt).unwrap()
        };
        for ((s, u), lin) in states.iter().zip(&inputs).zip(&lins) {
            let f0 = f(s, *u);
            let h = 1e-6;
            for j in 0..8 {
                let (mut sp, mut sm, mut up, mut um) = (*s, *s, *u, *u);
                if j < 6 {
                    sp[j] += h;
                    sm[j] -= h;
                } else {
                    up[j - 6] += h;
                    um[j - 6] -= h;
                }
                let (fp, fm) = (f(&sp, up), f(&sm, um));
                for i in 0..6 {
                    let fd = (fp[i] - fm[i]) / (2.0 * h);
                    let an = if j < 6 { lin.a[(i, j)] } else { lin.b[(i, j - 6)] };
                    assert!(
                        (an - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                        "{label}: d s+_{i} / d z_{j}: {an} vs {fd}"
                    );
                }
            }
            let sv = nalgebra::SVector::<f64, 6>::from_column_slice(s);
            let affine = lin.a * sv + lin.b * nalgebra::SVector::<f64, 2>::new(u[0], u[1]) + lin.d;
            for i in 0..6 {
                assert!((affine[i] - f0[i]).abs() < 1e-9 * (1.0 + f0[i].abs()));
            }
        }
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let (_, model) = models().remove(0);
    let rows = random_rows(&mut StdRng::seed_from_u64(1), 10);
    let d = model.density_from_rows(rows, EvalPath::Auto).unwrap();
    let mut g = vec![0.0; d.dim()];
    let e = d.logp(&[0.0; 3], &mut g).unwrap_err().to_string();
    assert!(e.contains("position has length 3"), "{e}");
    assert!(model.step(&[1.0; 3], &[0.0; 6], [0.0; 2], [0.0; 2], 0.1).is_err());
    let t = crate::data::PreparedTrial {
        trial: 7,
        time: vec![0.0, 0.1, 0.1],
        state: vec![[0.0; 6]; 3],
        force: vec![[0.0; 2]; 3],
        grasp: vec![[0.0; 2]; 3],
    };
    let e = model.density(&[t]).unwrap_err().to_string();
    assert!(e.contains("trial 7, row 1") && e.contains("time must increase"), "{e}");
    let qs_lumped = QS.replace("{family: quasi_static}", "{family: quasi_static, kinematics: lumped}");
    let e = compile(
        &ObjectDesc::from_yaml_str(&qs_lumped, "stool.yaml").unwrap(),
        &CompileOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("kinematics") && e.contains("stool.yaml"), "{e}");
    let mut theta = vec![1.0; model.layout().len()];
    theta[0] = 50.0; // mass above its bound of 20
    let mut x = vec![0.0; model.layout().dim()];
    let e = model.layout().unconstrain(&theta, &mut x).unwrap_err().to_string();
    assert!(e.contains("`mass` = 50"), "{e}");
}

/// A new object file in a fresh `objects/` folder compiles and evaluates with no code change.
#[test]
fn a_new_object_file_compiles_and_evaluates() {
    let dir = tempfile::tempdir().unwrap();
    let objects = dir.path().join("objects");
    std::fs::create_dir(&objects).unwrap();
    let path = objects.join("stool.yaml");
    std::fs::write(
        &path,
        "name: stool\ncategory: stool\nfootprint: {polygon: [[0.2, 0.0], [-0.1, 0.18], [-0.1, -0.18]]}\nmodel: {family: quasi_static}\nlegs:\n  - {name: a, at: [0.18, 0.0], diameter: 0.035, contact: foot}\n  - {name: b, at: [-0.09, 0.15], diameter: 0.035, contact: foot}\n  - {name: c, at: [-0.09, -0.15], diameter: 0.035, contact: foot}\npriors:\n  mu_x: {mean: 20.0, sd: 10.0}\n  mu_y: {mean: 20.0, sd: 10.0}\n  mu_theta: {mean: 3.0, sd: 2.0}\n",
    )
    .unwrap();
    let stool = ObjectDesc::from_path(&path).unwrap();
    let model = compile(&stool, &CompileOptions::default()).unwrap();
    assert_eq!(model.family().name(), "quasi_static");
    let rows = random_rows(&mut StdRng::seed_from_u64(3), 300);
    let d = model.density_from_rows(rows.clone(), EvalPath::Auto).unwrap();
    assert_eq!(d.path(), EvalPath::Stats);
    let x = vec![0.1; d.dim()];
    let mut g = vec![0.0; d.dim()];
    let l = d.logp(&x, &mut g).unwrap();
    let mut g2 = vec![0.0; d.dim()];
    let l2 = model
        .density_from_rows(rows, EvalPath::DirectDynamics)
        .unwrap()
        .logp(&x, &mut g2)
        .unwrap();
    assert!(l.is_finite() && (l - l2).abs() < 1e-9 * l.abs());
}

#[test]
fn appending_rows_equals_building_on_all_rows() {
    let mut rng = StdRng::seed_from_u64(17);
    for (label, model) in models() {
        let (a, b) = (random_rows(&mut rng, 5_000), random_rows(&mut rng, 3_000));
        let all: Vec<Row> = a.iter().chain(&b).copied().collect();
        for path in [EvalPath::Stats, EvalPath::Direct] {
            let mut d = model.density_from_rows(a.clone(), path).unwrap();
            d.append_rows(&b);
            let whole = model.density_from_rows(all.clone(), path).unwrap();
            assert_eq!(d.transitions(), whole.transitions());
            let x: Vec<f64> = (0..d.dim()).map(|_| normal(&mut rng)).collect();
            let (mut g1, mut g2) = (vec![0.0; d.dim()], vec![0.0; d.dim()]);
            let (l1, l2) = (d.logp(&x, &mut g1).unwrap(), whole.logp(&x, &mut g2).unwrap());
            assert!(close(l1, l2, 1e-10, 0.0), "{label} {path:?}: {l1} vs {l2}");
            for k in 0..d.dim() {
                assert!(close(g1[k], g2[k], 1e-9, 1e-9), "{label} {path:?}: grad[{k}]");
            }
        }
    }
}

/// Physics, independent of the design rows: a free body spinning about its centre of mass (no
/// force, no friction) keeps the centre of mass in place under the rigid kinematics (to the Euler
/// error), and the lumped variant, which drops the rotational terms, does not.
#[test]
fn a_free_spin_keeps_the_centre_of_mass_in_place_with_rigid_kinematics() {
    let (c, om, dt) = ([0.1, -0.05], 2.0, 1e-5);
    for (kin, expect_still) in [
        (crate::describe::Kinematics::Rigid, true),
        (crate::describe::Kinematics::Lumped, false),
    ] {
        let fam = PointMassWheel::new(kin);
        let theta = [6.0, 0.8, c[0], c[1], 0.0, 0.0, 0.0];
        // v = -omega J R c so that the centre of mass is at rest
        let th0: f64 = 0.4;
        let rc = [th0.cos() * c[0] - th0.sin() * c[1], th0.sin() * c[0] + th0.cos() * c[1]];
        let mut s = [0.0, 0.0, th0, om * rc[1], -om * rc[0], om];
        let com = |s: &[f64; 6]| {
            let (st, ct) = s[2].sin_cos();
            [s[0] + ct * c[0] - st * c[1], s[1] + st * c[0] + ct * c[1]]
        };
        let c0 = com(&s);
        let mut drift: f64 = 0.0;
        for _ in 0..100_000 {
            s = step_with(&fam, &theta, &s, [0.0, 0.0], [s[0], s[1]], dt);
            let ck = com(&s);
            drift = drift.max((ck[0] - c0[0]).hypot(ck[1] - c0[1]));
        }
        assert!((s[5] - om).abs() < 1e-12, "{kin:?}: spin rate changed");
        if expect_still {
            assert!(drift < 1e-3, "{kin:?}: centre of mass drifted {drift} m");
        } else {
            assert!(
                drift > 0.05,
                "{kin:?}: expected the lumped body to drift, got {drift} m"
            );
        }
    }
}

/// A family written outside the crate's list, non-linear in a parameter (a friction that saturates
/// at speed `v0`): the seam takes it with no other change, `Auto` picks the direct path, the
/// statistics path refuses it, and the gradient (dual numbers) matches finite differences.
#[test]
fn a_nonlinear_family_plugs_into_the_seam_and_gets_the_direct_path() {
    use crate::describe::{ParamInfo, ParamPrior, ParamRole, Prior};
    use std::sync::Arc;

    #[derive(Debug)]
    struct SaturatingSlider;
    static PARAMS: [ParamInfo; 5] = [
        ParamInfo {
            name: "mass",
            role: ParamRole::Mass,
            unit: "kg",
        },
        ParamInfo {
            name: "mu",
            role: ParamRole::Friction,
            unit: "N s/m",
        },
        ParamInfo {
            name: "v0",
            role: ParamRole::Friction,
            unit: "m/s",
        },
        ParamInfo {
            name: "noise_v",
            role: ParamRole::NoiseV,
            unit: "m/s",
        },
        ParamInfo {
            name: "noise_w",
            role: ParamRole::NoiseW,
            unit: "rad/s",
        },
    ];
    impl Family for SaturatingSlider {
        fn name(&self) -> &'static str {
            "saturating_slider"
        }
        fn parameters(&self) -> &'static [ParamInfo] {
            &PARAMS
        }
        fn next_velocity<T: Scalar>(&self, th: &[T], s: &[T; 6], u: &[T; 2], _g: &[T; 2], dt: f64) -> [T; 3] {
            let (m, mu, v0) = (th[0], th[1], th[2]);
            let k = mu * v0 * v0 / (v0 * v0 + s[3] * s[3] + s[4] * s[4]);
            [
                s[3] + (u[0] - k * s[3]) / m * dt,
                s[4] + (u[1] - k * s[4]) / m * dt,
                s[5],
            ]
        }
    }

    let fam: Arc<dyn DynFamily> = Arc::new(SaturatingSlider);
    check_family(fam.as_ref()).unwrap();
    let priors: Vec<ParamPrior> = [
        Prior::TruncatedNormal {
            mean: 5.0,
            sd: 2.0,
            lower: 0.1,
            upper: 50.0,
        },
        Prior::Uniform {
            lower: 0.0,
            upper: 100.0,
        },
        Prior::HalfNormal { scale: 1.0 },
        Prior::HalfNormal { scale: 0.1 },
        Prior::HalfNormal { scale: 0.1 },
    ]
    .into_iter()
    .zip(&PARAMS)
    .map(|(prior, info)| ParamPrior {
        info: *info,
        prior,
        from_file: true,
    })
    .collect();
    let layout = Layout::new(&PARAMS, &priors).unwrap();
    let rows = random_rows(&mut StdRng::seed_from_u64(18), 3_000);
    assert!(Density::from_rows(fam.clone(), layout.clone(), rows.clone(), EvalPath::Stats).is_err());
    let d = Density::from_rows(fam, layout, rows, EvalPath::Auto).unwrap();
    assert_eq!(d.path(), EvalPath::Direct);
    let mut rng = StdRng::seed_from_u64(19);
    for _ in 0..5 {
        let x: Vec<f64> = (0..d.dim()).map(|_| normal(&mut rng)).collect();
        let mut g = vec![0.0; d.dim()];
        d.logp(&x, &mut g).unwrap();
        let mut scratch = vec![0.0; d.dim()];
        for k in 0..d.dim() {
            let h = 1e-5;
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += h;
            xm[k] -= h;
            let fd = (d.logp(&xp, &mut scratch).unwrap() - d.logp(&xm, &mut scratch).unwrap()) / (2.0 * h);
            assert!(close(g[k], fd, 1e-5, 1e-3), "grad[{k}] {} vs fd {fd}", g[k]);
        }
    }
}

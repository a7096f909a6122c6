//! Tests of the trial simulator: zero-noise rows satisfy `step`, coverage of legs and directions,
//! the written log reads back, truth-file errors.

use std::collections::BTreeSet;
use std::f64::consts::PI;
use std::path::Path;

use super::*;
use crate::data::shim_write::{read_log, write_log};
use crate::data::TrialLog;
use crate::describe::{ObjectDesc, RobotDesc};

fn walker() -> (ObjectDesc, RobotDesc, CompiledModel, Truth) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let object = ObjectDesc::from_path(root.join("objects/walker.yaml")).unwrap();
    let robot = RobotDesc::from_path(root.join("robots/pam.yaml")).unwrap();
    let truth = Truth::from_path(root.join("objects/walker.truth.yaml")).unwrap();
    let model = compile(&object, &CompileOptions::default()).unwrap();
    (object, robot, model, truth)
}

/// The real data's conventions, applied to a log read back from disk.
fn prepare_like_the_authors(log: &TrialLog, offset: f64) -> Vec<PreparedTrial> {
    log.trials
        .iter()
        .map(|t| {
            let mut p = PreparedTrial {
                trial: t.index,
                ..Default::default()
            };
            let mut prev: Option<f64> = None;
            let mut unwrapped = 0.0;
            for r in &t.rows {
                let phi = r.object[2];
                unwrapped = match prev {
                    None => phi,
                    Some(q) => unwrapped + (phi - q + PI).rem_euclid(2.0 * PI) - PI,
                };
                prev = Some(phi);
                let (c, s) = (r.robot[2].cos(), r.robot[2].sin());
                p.time.push(r.time);
                p.state.push([
                    r.object[0],
                    r.object[1],
                    unwrapped,
                    r.object[3],
                    r.object[4],
                    r.object[5],
                ]);
                p.force.push([-r.force * c, -r.force * s]);
                p.grasp.push([r.robot[0] + offset * c, r.robot[1] + offset * s]);
            }
            p
        })
        .collect()
}

#[test]
fn zero_noise_rows_satisfy_step_row_to_row() {
    let (object, robot, model, mut truth) = walker();
    truth.noise = TruthNoise::ZERO;
    truth.params.insert("noise_v".into(), 0.0);
    truth.params.insert("noise_w".into(), 0.0);
    let opts = SimOptions {
        trials: 6,
        seed: 5,
        ..SimOptions::default()
    };
    let sim = simulate_trials(&model, &object, &robot, &truth, Path::new("truth"), &opts).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sim.csv");
    write_log(&sim.log, &path).unwrap();
    let back = read_log(&path).unwrap();
    let theta = truth.theta(&model, Path::new("truth")).unwrap();
    let mut worst: f64 = 0.0;
    let mut moved: f64 = 0.0;
    for t in prepare_like_the_authors(&back, robot.file.gripper.offset) {
        for i in 0..t.len() - 1 {
            let dt = t.time[i + 1] - t.time[i];
            let s = model.step(&theta, &t.state[i], t.force[i], t.grasp[i], dt).unwrap();
            for k in 0..6 {
                worst = worst.max((s[k] - t.state[i + 1][k]).abs());
            }
            moved = moved.max(t.state[i][3].hypot(t.state[i][4]));
        }
    }
    eprintln!("zero noise: worst |step(row i) - row i+1| = {worst:.2e}, top speed {moved:.3} m/s");
    assert!(moved > 0.05, "the object hardly moved: {moved} m/s");
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn trials_cover_all_eight_directions_for_every_graspable_leg() {
    let (object, robot, model, truth) = walker();
    let graspable: Vec<_> = object
        .legs
        .iter()
        .filter(|l| robot.can_grasp(l))
        .map(|l| l.name.clone())
        .collect();
    assert_eq!(graspable.len(), 4);
    // 39 trials >= 4 legs x 8 directions
    let opts = SimOptions {
        trials: 39,
        rate_hz: 100.0,
        seed: 9,
        ..SimOptions::default()
    };
    let sim = simulate_trials(&model, &object, &robot, &truth, Path::new("truth"), &opts).unwrap();
    let pairs: BTreeSet<(String, usize)> = sim.plans.iter().map(|p| (p.leg.clone(), p.direction)).collect();
    for leg in &graspable {
        for k in 0..8 {
            assert!(
                pairs.contains(&(leg.clone(), k)),
                "no trial at leg {leg}, direction {k}"
            );
        }
    }
    // and the data say the same: the force direction relative to the initial heading
    let max_force = robot.file.limits.max_force;
    for (p, t) in sim.plans.iter().zip(&sim.prepared) {
        assert!((5.0..=7.0 + 1e-9).contains(&(t.time.last().unwrap() + 1.0 / opts.rate_hz)));
        let i = t
            .force
            .iter()
            .enumerate()
            .max_by(|a, b| a.1[0].hypot(a.1[1]).total_cmp(&b.1[0].hypot(b.1[1])))
            .unwrap()
            .0;
        let f = t.force[i];
        let mag = f[0].hypot(f[1]);
        assert!(mag <= max_force && mag > 1.0, "peak force {mag}");
        let rel = (f[1].atan2(f[0]) - t.state[0][2]).rem_euclid(2.0 * PI);
        let k = ((rel / (PI / 4.0)).round() as usize) % 8;
        assert_eq!(k, p.direction, "trial {}: force at {rel} rad", t.trial);
        // at the start the robot stands outside the object's footprint (the force is fixed in the
        // world during a trial; the object may turn under the robot later: no contact model)
        let g = t.grasp[0];
        let (st, ct) = t.state[0][2].sin_cos();
        let rob = [
            g[0] - f[0] / mag * if p.push { 0.26 } else { -0.26 },
            g[1] - f[1] / mag * if p.push { 0.26 } else { -0.26 },
        ];
        let d = [rob[0] - t.state[0][0], rob[1] - t.state[0][1]];
        let body = [ct * d[0] + st * d[1], -st * d[0] + ct * d[1]];
        assert!(
            !object.footprint.contains(body, 0.0),
            "trial {}: robot inside the walker at {body:?}",
            t.trial
        );
    }
    assert!(sim.plans.iter().any(|p| p.push) && sim.plans.iter().any(|p| !p.push));
}

#[test]
fn a_full_size_log_has_about_280000_rows_and_reads_back_exactly() {
    let (object, robot, model, truth) = walker();
    let sim = simulate_trials(
        &model,
        &object,
        &robot,
        &truth,
        Path::new("truth"),
        &SimOptions::default(),
    )
    .unwrap();
    let n = sim.log.rows();
    assert!((39 * 6000..=39 * 8400).contains(&n), "{n} rows");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sim.csv");
    write_log(&sim.log, &path).unwrap();
    assert_eq!(read_log(&path).unwrap(), sim.log);
    // the prepared rows feed the model
    let d = model.density(&sim.prepared).unwrap();
    assert_eq!(d.transitions(), n - 39);
}

#[test]
fn truth_files_with_mistakes_are_errors_naming_the_key() {
    let (object, robot, model, _) = walker();
    let e = Truth::from_yaml_str("params: {mass: 6.0}\nnoise: {pose: 0.1, heding: 0.1}\n", "t.yaml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("t.yaml") && e.contains("heding"), "{e}");
    let t = Truth::from_yaml_str("params: {mass: 6.0}\n", "t.yaml").unwrap();
    let e = simulate_trials(&model, &object, &robot, &t, Path::new("t.yaml"), &SimOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("t.yaml") && e.contains("missing a value for `inertia`"),
        "{e}"
    );
    let t = Truth::from_yaml_str(
        "params: {mass: -6.0, inertia: 1, com_x: 0, com_y: 0, mu_x: 1, mu_y: 1}\n",
        "t.yaml",
    )
    .unwrap();
    let e = t.theta(&model, Path::new("t.yaml")).unwrap_err().to_string();
    assert!(e.contains("`params.mass` = -6"), "{e}");
}

/// The paths agree on simulated data too, where residuals are small next to the velocity changes
/// (the statistics' `S0 - 2 h psi + psi G psi` cancels most), at the truth and around it.
#[test]
fn paths_agree_on_simulated_trials() {
    let (object, robot, model, truth) = walker();
    let opts = SimOptions {
        trials: 12,
        rate_hz: 300.0,
        seed: 21,
        ..SimOptions::default()
    };
    let sim = simulate_trials(&model, &object, &robot, &truth, Path::new("truth"), &opts).unwrap();
    let ds: Vec<Density> = [EvalPath::Stats, EvalPath::Direct, EvalPath::DirectDynamics]
        .iter()
        .map(|&p| model.density_with(&sim.prepared, p).unwrap())
        .collect();
    let mut theta = truth.theta(&model, Path::new("truth")).unwrap();
    let nd = model.family().n_dyn();
    theta[nd] = 0.02;
    theta[nd + 1] = 0.1;
    let mut x0 = vec![0.0; model.layout().dim()];
    model.layout().unconstrain(&theta, &mut x0).unwrap();
    let mut worst: f64 = 0.0;
    for k in 0..10 {
        let x: Vec<f64> = x0
            .iter()
            .enumerate()
            .map(|(j, v)| v + 0.05 * ((k * 7 + j) as f64).sin())
            .collect();
        let mut g0 = vec![0.0; x.len()];
        let l0 = ds[0].logp(&x, &mut g0).unwrap();
        let gmax = g0.iter().fold(0.0f64, |a, g| a.max(g.abs()));
        for d in &ds[1..] {
            let mut g = vec![0.0; x.len()];
            let l = d.logp(&x, &mut g).unwrap();
            worst = worst.max((l - l0).abs() / l0.abs());
            assert!((l - l0).abs() <= 1e-9 * l0.abs(), "{:?}: {l} vs {l0}", d.path());
            for j in 0..x.len() {
                let tol = 1e-9 * g0[j].abs().max(1e-6 * gmax);
                worst = worst.max((g[j] - g0[j]).abs() / g0[j].abs().max(1e-6 * gmax));
                assert!(
                    (g[j] - g0[j]).abs() <= tol,
                    "{:?}: grad[{j}] {} vs {}",
                    d.path(),
                    g[j],
                    g0[j]
                );
            }
        }
    }
    eprintln!("simulated data: worst relative disagreement {worst:.2e}");
}

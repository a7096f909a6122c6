//! `predict`: rollouts reproduce zero-noise simulated data with the true parameters, carry the grasp
//! with the predicted object, feedback resets bound the error growth; `pamkit predict` end to end on
//! the held-out walker trials (the authors' parameters and a learned posterior) and on bad inputs.

use std::path::Path;

mod common;
use common::{learn_walker_train_short, pamkit, pamkit_ok, root};

use pamkit::data::PreparedTrial;
use pamkit::describe::{Kinematics, ObjectDesc, RobotDesc};
use pamkit::learn::predict::{predict, rollout, wrap_angle, PredictOptions};
use pamkit::model::{
    compile, grasp_world, simulate_trials, CompileOptions, CompiledModel, SimOptions, Truth, TruthNoise,
};

/// Walker model (with `kinematics`), zero-noise truth and its parameters, simulated trials.
fn simulated(
    kinematics: Kinematics,
    noise: TruthNoise,
) -> (ObjectDesc, CompiledModel, Vec<f64>, pamkit::model::SimulatedTrials) {
    let mut object = ObjectDesc::from_path(root().join("objects/walker.yaml")).unwrap();
    object.file.model.kinematics = kinematics;
    let robot = RobotDesc::from_path(root().join("robots/pam.yaml")).unwrap();
    let model = compile(&object, &CompileOptions::default()).unwrap();
    let mut truth = Truth::from_path(root().join("objects/walker.truth.yaml")).unwrap();
    truth.noise = noise;
    truth.params.insert("noise_v".into(), 0.0);
    truth.params.insert("noise_w".into(), 0.0);
    let opts = SimOptions {
        trials: 8,
        rate_hz: 100.0,
        seed: 11,
        ..SimOptions::default()
    };
    let sim = simulate_trials(&model, &object, &robot, &truth, Path::new("truth"), &opts).unwrap();
    let theta = truth.theta(&model, Path::new("truth")).unwrap();
    (object, model, theta, sim)
}

#[test]
fn true_parameters_reproduce_zero_noise_data() {
    for kin in [Kinematics::Rigid, Kinematics::Lumped] {
        let (_, model, theta, sim) = simulated(kin, TruthNoise::ZERO);
        let p = predict(&model, &theta, &sim.prepared, &PredictOptions { feedback_every: None }).unwrap();
        let all = p.overall_open_loop();
        assert_eq!(all.rows, sim.prepared.iter().map(|t| t.transitions()).sum::<usize>());
        assert!(all.position.max < 1e-9, "{kin:?}: {:?}", all.position);
        assert!(all.heading.max < 1e-9, "{kin:?}: {:?}", all.heading);
        // the walker really moved, so the check is not trivial
        let moved = sim
            .prepared
            .iter()
            .map(|t| {
                let (a, b) = (t.state[0], t.state[t.len() - 1]);
                (a[0] - b[0]).hypot(a[1] - b[1])
            })
            .fold(0.0, f64::max);
        assert!(moved > 0.05, "moved {moved} m");
        // and wrong parameters do not reproduce it
        let mut wrong = theta.clone();
        wrong[0] *= 1.5;
        let q = predict(&model, &wrong, &sim.prepared, &PredictOptions { feedback_every: None }).unwrap();
        assert!(q.overall_open_loop().position.max > 1e-3, "{:?}", q.overall_open_loop());
    }
}

#[test]
fn the_grasp_moves_with_the_predicted_object() {
    // Replace the recorded motion by an object that never moves (grasp at the same leg of it): a rollout
    // that applies the force where the gripper holds the *predicted* object still reproduces the
    // simulated motion; one that used the recorded world grasp point would not.
    let (object, model, theta, sim) = simulated(Kinematics::Rigid, TruthNoise::ZERO);
    for (t, plan) in sim.prepared.iter().zip(&sim.plans) {
        let leg = object.legs.iter().find(|l| l.name == plan.leg).unwrap().at;
        let still = t.state[0];
        let fake = PreparedTrial {
            trial: t.trial,
            time: t.time.clone(),
            state: vec![still; t.len()],
            force: t.force.clone(),
            grasp: vec![grasp_world(&still, leg); t.len()],
        };
        let r = rollout(&model, &theta, &fake, None).unwrap();
        for (pose, s) in r.poses.iter().zip(&t.state) {
            assert!((pose[0] - s[0]).hypot(pose[1] - s[1]) < 1e-9, "trial {}", t.trial);
            assert!(wrap_angle(pose[2] - s[2]).abs() < 1e-9, "trial {}", t.trial);
        }
    }
}

#[test]
fn feedback_resets_bound_the_error_growth() {
    let (_, model, theta, sim) = simulated(Kinematics::Rigid, TruthNoise::default());
    // deliberately wrong parameters: heavier, less friction, centre of mass elsewhere
    let mut wrong = theta.clone();
    wrong[0] *= 1.6;
    wrong[2] += 0.05;
    wrong[4] *= 0.6;
    let p = predict(&model, &wrong, &sim.prepared, &PredictOptions::default()).unwrap();
    for t in &p.trials {
        let (o, f) = (t.open_loop.stats(), t.feedback.as_ref().unwrap().stats());
        let fb = t.feedback.as_ref().unwrap();
        // a reset every 2 s of a 5-7 s trial
        assert!((2..=3).contains(&fb.resets.len()), "trial {}: {:?}", t.trial, fb.resets);
        // identical to the open loop until the first reset (which reports the error it corrects), better
        // on average over the trial (not row by row: an open-loop drift may cross back over the path)
        let k = fb.resets[0];
        assert_eq!(fb.position_error[..k], t.open_loop.position_error[..k]);
        assert!(f.position.mean <= o.position.mean, "trial {}: {f:?} vs {o:?}", t.trial);
    }
    let (o, f) = (p.overall_open_loop(), p.overall_feedback().unwrap());
    assert!(o.position.mean > 0.01, "the wrong parameters must drift: {o:?}");
    assert!(f.position.mean < 0.7 * o.position.mean, "{f:?} vs {o:?}");
}

fn report(dir: &Path) -> serde_json::Value {
    for svg in ["paths.svg", "errors.svg"] {
        let text = std::fs::read_to_string(dir.join(svg)).unwrap();
        assert!(text.starts_with("<svg") && text.contains("<polyline"), "{svg}");
    }
    serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap()
}

fn mean_error(r: &serde_json::Value, which: &str) -> f64 {
    r["overall"][which]["position"]["mean"].as_f64().unwrap()
}

#[test]
fn cli_predicts_the_held_out_walker_trials() {
    let dir = tempfile::tempdir().unwrap();
    let d = |s: &str| dir.path().join(s).display().to_string();
    // the authors' published parameters, lumped kinematics
    let out = pamkit_ok(&[
        "predict",
        "--object",
        "objects/walker.yaml",
        "--params",
        "objects/walker.authors.params.yaml",
        "--kinematics",
        "lumped",
        "--data",
        "data/walker_test.csv",
        "--out",
        &d("authors"),
    ]);
    assert!(out.contains("feedback every 2 s"));
    let a = report(&dir.path().join("authors"));
    assert_eq!(a["kinematics"], "lumped");
    assert_eq!(
        a["params"]["wheel_angle"], 0.021,
        "the file overrides the fixed wheel angle"
    );
    assert_eq!(a["overall"]["trials"], 16);
    assert_eq!(a["trials"].as_array().unwrap().len(), 16);
    let (open, fb) = (mean_error(&a, "open_loop"), mean_error(&a, "feedback"));
    assert!(fb.is_finite() && fb > 0.0 && fb < open && fb < 0.1, "{fb} vs {open}");

    // a posterior learned from the training trials
    learn_walker_train_short(&d("post"));
    let out = pamkit_ok(&[
        "predict",
        "--object",
        "objects/walker.yaml",
        "--posterior",
        &d("post/posterior.yaml"),
        "--data",
        "data/walker_test.csv",
        "--baseline-params",
        "objects/walker.authors.params.yaml",
        "--baseline-kinematics",
        "lumped",
        "--out",
        &d("learned"),
    ]);
    assert!(out.contains("baseline objects/walker.authors.params.yaml (lumped)"));
    let l = report(&dir.path().join("learned"));
    assert_eq!(l["kinematics"], "rigid");
    let (open, fb) = (mean_error(&l, "open_loop"), mean_error(&l, "feedback"));
    assert!(fb.is_finite() && fb > 0.0 && fb < open && fb < 0.1, "{fb} vs {open}");
    // the baseline in the same report is the authors' run above, number for number
    let b = &l["baseline"];
    assert_eq!(b["kinematics"], "lumped");
    assert_eq!(b["overall"], a["overall"]);
    // Issue 4's acceptance line: with feedback every 2 s the posterior learned with the object file's
    // preparation (`learning: {decimate: 2}`, chosen by cross-validation on the training trials only)
    // predicts the held-out trials no worse than the authors' published parameters.
    let authors_fb = b["overall"]["feedback"]["position"]["mean"].as_f64().unwrap();
    assert!(fb <= authors_fb, "learned {fb} m vs the authors' {authors_fb} m");

    // open loop only
    pamkit_ok(&[
        "predict",
        "--object",
        "objects/walker.yaml",
        "--posterior",
        &d("post/posterior.yaml"),
        "--data",
        "data/walker_test.csv",
        "--feedback-every",
        "0",
        "--out",
        &d("open"),
    ]);
    let r = report(&dir.path().join("open"));
    assert!(r["overall"].get("feedback").is_none());
    assert_eq!(mean_error(&r, "open_loop"), open);
}

#[test]
fn cli_bad_inputs_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out").display().to_string();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let good = "mass: 118.1\ninertia: 72.4\ncom_x: 0.091\ncom_y: 0.072\nmu_x: 77.1\n";
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            write("unknown.yaml", &format!("{good}mu_y: 76.7\nmu_z: 1.0\n")),
            vec!["unknown.yaml", "mu_z"],
        ),
        (
            write("nan.yaml", &format!("{good}mu_y: .nan\n")),
            vec!["nan.yaml", "mu_y", "finite"],
        ),
        (
            write("text.yaml", &format!("{good}mu_y: fast\n")),
            vec!["text.yaml", "mu_y"],
        ),
        (write("missing.yaml", good), vec!["missing.yaml", "mu_y"]),
        (
            write("negative.yaml", &format!("{good}mu_y: -3.0\n")),
            vec!["negative.yaml", "mu_y", "range"],
        ),
        (write("list.yaml", "- 1.0\n- 2.0\n"), vec!["list.yaml"]),
        (
            dir.path().join("absent.yaml").display().to_string(),
            vec!["absent.yaml"],
        ),
    ];
    for (params, expect) in &cases {
        let o = pamkit(&[
            "predict",
            "--object",
            "objects/walker.yaml",
            "--params",
            params,
            "--data",
            "data/walker_test.csv",
            "--out",
            &out,
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{params}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        for e in expect {
            assert!(err.contains(e), "{params}: expected `{e}` in: {err}");
        }
    }
    let params = write("ok.yaml", &format!("{good}mu_y: 76.7\n"));
    let other: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--data", "data/nope.csv"], "nope.csv"),
        (
            vec!["--data", "data/walker_test.csv", "--feedback-every", "nan"],
            "--feedback-every",
        ),
        (
            vec!["--data", "data/walker_test.csv", "--posterior", "x.yaml"],
            "--posterior",
        ),
    ];
    for (args, expect) in other {
        let mut a = vec![
            "predict",
            "--object",
            "objects/walker.yaml",
            "--params",
            &params,
            "--out",
            &out,
        ];
        a.extend(args);
        let o = pamkit(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && !err.contains("panicked"), "{a:?}: {err}");
        assert!(err.contains(expect), "{a:?}: expected `{expect}` in: {err}");
    }
    let post = write("post.yaml", "object: walker\n");
    let o = pamkit(&[
        "predict",
        "--object",
        "objects/walker.yaml",
        "--posterior",
        &post,
        "--data",
        "data/walker_test.csv",
        "--out",
        &out,
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("post.yaml"), "{err}");
    assert!(
        !Path::new(&out).join("report.json").exists(),
        "nothing written on bad input"
    );
}

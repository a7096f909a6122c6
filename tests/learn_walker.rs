//! Learning from the real PAM walker trials (`data/walker_train.csv`) with the settings:
//! 4 chains x (1000 warm-up + 5000 draws), fixed seed. Convergence thresholds are the issue's:
//! max R-hat <= 1.01, min bulk ESS >= 1000, divergences <= 0.1 % of draws. The trials are prepared as
//! `pamkit learn` prepares them for objects/walker.yaml (its `learning.decimate`).

use pamkit::data::{PrepareOptions, TrialLog};
use pamkit::describe::{ObjectDesc, RobotDesc};
use pamkit::learn::{fit, LearnSettings};
use pamkit::model::{compile, CompileOptions};

mod common;
use common::{learn_walker_train_short, pamkit, root};

#[test]
fn real_walker_log_converges() {
    let object = ObjectDesc::from_path(root().join("objects/walker.yaml")).unwrap();
    let robot = RobotDesc::from_path(root().join("robots/pam.yaml")).unwrap();
    let log = TrialLog::read(root().join("data/walker_train.csv")).unwrap();
    let trials = log
        .prepare(
            &PrepareOptions::from_robot(&robot)
                .lowpass(PrepareOptions::authors().lowpass)
                .for_learning(&object),
        )
        .unwrap();
    let model = compile(&object, &CompileOptions::default()).unwrap();
    let f = fit(
        &model,
        &trials,
        &LearnSettings {
            seed: 1,
            ..LearnSettings::default()
        },
    )
    .unwrap();
    assert_eq!(f.draws.len(), 20_000);
    assert!(f.max_rhat() <= 1.01, "max R-hat {}", f.max_rhat());
    assert!(f.min_ess_bulk() >= 1000.0, "min bulk ESS {}", f.min_ess_bulk());
    assert!(f.divergences() <= 20, "{} divergences", f.divergences());
    assert!(f.warnings.is_empty(), "{:?}", f.warnings);
    // same seed, same posterior
    let short = LearnSettings {
        seed: 1,
        draws: 200,
        tune: 200,
        ..LearnSettings::default()
    };
    let (g, h) = (
        fit(&model, &trials, &short).unwrap(),
        fit(&model, &trials, &short).unwrap(),
    );
    assert_eq!(g.draws, h.draws);
}

#[test]
fn learn_command_writes_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().to_str().unwrap();
    let stdout = learn_walker_train_short(out_dir);
    assert!(stdout.contains("mu_y") && stdout.contains("ESS/s"), "{stdout}");
    for f in [
        "posterior.yaml",
        "draws.csv",
        "report.json",
        "posterior.svg",
        "trace.svg",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    let post = pamkit::learn::output::PosteriorFile::from_path(dir.path().join("posterior.yaml")).unwrap();
    assert_eq!(post.data.trials, 33);
    assert_eq!(post.data.sha256.len(), 64);
    assert_eq!(post.parameters.len(), 8);
    assert_eq!(post.fixed.get("wheel_angle"), Some(&0.0));
    assert_eq!(post.settings.prepare.decimate, 2, "the object file's learning.decimate");
    // the posterior, written as priors, is a valid object file's `priors:` section
    let mut object = ObjectDesc::from_path(root().join("objects/walker.yaml")).unwrap();
    object.file.priors = post.priors.clone();
    ObjectDesc::from_file(object.file.clone(), "", &root().join("objects/walker.yaml")).unwrap();
    let draws = std::fs::read_to_string(dir.path().join("draws.csv")).unwrap();
    assert_eq!(draws.lines().count(), 1 + 4 * 500);
    assert!(draws.starts_with(
        "chain,draw,mass,inertia,com_x,com_y,mu_x,mu_y,wheel_angle,noise_v,noise_w,lp,diverging,tree_depth"
    ));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap()).unwrap();
    assert!(report["gradient_evals"].as_u64().unwrap() > 0 && report["sampling_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn learn_command_reports_bad_input() {
    let out = pamkit(&[
        "learn",
        "--object",
        "objects/walker.yaml",
        "--data",
        "tests/data/bad_logs/nan.csv",
        "--out",
        "/tmp/never",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("nan.csv") && !stderr.contains("panicked"), "{stderr}");
}

#[test]
fn chains_and_draws_out_of_range_are_refused_before_sampling() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out");
    let out_s = out_dir.to_str().unwrap();
    for (flag, value, want) in [
        ("--chains", "0", "`chains` must be at least 1"),
        ("--draws", "1", "`draws` must be at least 2"),
    ] {
        let o = pamkit(&[
            "learn",
            "--object",
            "objects/walker.yaml",
            "--data",
            "data/walker_test.csv",
            flag,
            value,
            "--out",
            out_s,
        ]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{flag} {value}: {stderr}");
        assert!(stderr.contains(want) && !stderr.contains("panicked"), "{stderr}");
        assert!(!out_dir.exists(), "{flag} {value} wrote {out_s}");
    }
}

#[test]
fn a_log_too_short_to_learn_from_says_why_and_how_to_fix_it() {
    // two rows: the walker's `learning.decimate: 2` keeps one, and one row makes no transition
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("short.csv");
    let header = "trial,time,robot_x,robot_y,robot_phi,robot_xdot,robot_ydot,robot_phidot,object_x,object_y,\
                  object_phi,object_xdot,object_ydot,object_phidot,force\n";
    let rows = "0,0.0,0,0,0,0,0,0,0.3,0,0,0,0,0,1\n0,0.1,0,0,0,0,0,0,0.3,0,0,0,0,0,1\n";
    std::fs::write(&log, format!("{header}{rows}")).unwrap();
    let out_dir = dir.path().join("out");
    let (log_s, out_s) = (log.to_str().unwrap(), out_dir.to_str().unwrap());
    let out = pamkit(&[
        "learn",
        "--object",
        "objects/walker.yaml",
        "--data",
        log_s,
        "--out",
        out_s,
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("short.csv") && stderr.contains("no transitions to learn from"),
        "{stderr}"
    );
    assert!(
        stderr.contains("one row in every 2") && stderr.contains("--decimate 1"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked") && !out_dir.exists(), "{stderr}");
}

#[test]
fn online_learner_adds_trials_and_resamples_warm() {
    use pamkit::learn::OnlineLearner;
    let object = ObjectDesc::from_path(root().join("objects/walker.yaml")).unwrap();
    let robot = RobotDesc::from_path(root().join("robots/pam.yaml")).unwrap();
    let log = TrialLog::read(root().join("data/walker_train.csv")).unwrap();
    let trials = log.prepare(&PrepareOptions::from_robot(&robot)).unwrap();
    let model = compile(&object, &CompileOptions::default()).unwrap();
    let settings = LearnSettings {
        draws: 1000,
        ..LearnSettings::default()
    };
    let mut online = OnlineLearner::new(&model, &trials[..16], settings.clone()).unwrap();
    let first = online.resample(200).unwrap();
    online.add_trials(&trials[16..]).unwrap();
    let all_rows: usize = trials.iter().map(|t| t.transitions()).sum();
    assert_eq!(online.transitions(), all_rows);
    let second = online.resample(200).unwrap();
    assert_eq!(second.chains[0].lp.len(), 1000);
    assert!(
        second.max_rhat() <= 1.01 && second.divergences() == 0,
        "{:?}",
        second.warnings
    );
    // the warm-started posterior of all data agrees with a fresh fit of all data
    let full = fit(&model, &trials, &settings).unwrap();
    for (a, b) in second.summary.iter().zip(&full.summary) {
        assert!(
            (a.mean - b.mean).abs() < 5.0 * b.sd / 10.0f64.sqrt() + 1e-12 || (a.mean - b.mean).abs() < 0.5 * b.sd,
            "{}: {} vs {}",
            a.name,
            a.mean,
            b.mean
        );
    }
    // more data narrows the posterior of the mass
    assert!(second.summary[0].sd < first.summary[0].sd);
}

/// With the wheel angle free, `K = R(a) diag(mu_x, mu_y) R(a)^T` is unchanged by swapping mu_x and
/// mu_y and turning `a` by 90 degrees: the posterior has a second, small mode near `a = pi/2`.
/// Stan-style wide initial points find it, and R-hat and the warnings say so.
#[test]
fn a_free_wheel_angle_is_bimodal_and_wide_inits_say_so() {
    let mut object = ObjectDesc::from_path(root().join("objects/walker.yaml")).unwrap();
    object.file.priors.insert(
        "wheel_angle".into(),
        pamkit::describe::PriorSpec {
            mean: Some(0.0),
            sd: Some(0.5),
            bounds: Some([-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2]),
            ..Default::default()
        },
    );
    let object = ObjectDesc::from_file(object.file, "", &root().join("objects/walker.yaml")).unwrap();
    let robot = RobotDesc::from_path(root().join("robots/pam.yaml")).unwrap();
    let log = TrialLog::read(root().join("data/walker_train.csv")).unwrap();
    let trials = log.prepare(&PrepareOptions::from_robot(&robot)).unwrap();
    let model = compile(&object, &CompileOptions::default()).unwrap();
    let wide = fit(
        &model,
        &trials,
        &LearnSettings {
            draws: 2000,
            ..LearnSettings::default()
        },
    )
    .unwrap();
    assert!(wide.max_rhat() > 1.01, "max R-hat {}", wide.max_rhat());
    assert!(
        wide.warnings
            .iter()
            .any(|w| w.contains("wheel_angle") && w.contains("R-hat")),
        "{:?}",
        wide.warnings
    );
}

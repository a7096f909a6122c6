//! Learning from paper-sized simulated logs (39 trials at 1.2 kHz, about 280,000 rows) whose data
//! follow the learner's generative model (`objects/walker.truth_process.yaml`), with the issue's
//! settings (4 chains x (1000 + 5000)): over 10 seeds every run converges (R-hat at most 1.01, bulk
//! ESS at least 1000, divergences at most 0.1 %) and the 90 % interval of each parameter covers the
//! truth at least 8 times in 10 (the criterion of the issue).

use std::path::Path;

use pamkit::describe::{ObjectDesc, RobotDesc};
use pamkit::learn::{fit, LearnSettings};
use pamkit::model::{compile, simulate_trials, CompileOptions, SimOptions, Truth};

#[test]
fn ninety_percent_intervals_cover_the_truth() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let object = ObjectDesc::from_path(root.join("objects/walker.yaml")).unwrap();
    let robot = RobotDesc::from_path(root.join("robots/pam.yaml")).unwrap();
    let truth_file = root.join("objects/walker.truth_process.yaml");
    let truth = Truth::from_path(&truth_file).unwrap();
    let model = compile(&object, &CompileOptions::default()).unwrap();
    let names = model.layout().names();
    let mut covered = vec![0usize; names.len()];
    let mut free = Vec::new();
    for seed in 0..10u64 {
        let opts = SimOptions {
            seed,
            ..SimOptions::default()
        };
        let sim = simulate_trials(&model, &object, &robot, &truth, &truth_file, &opts).unwrap();
        assert!(sim.log.rows() > 250_000, "{} rows", sim.log.rows());
        let f = fit(
            &model,
            &sim.prepared,
            &LearnSettings {
                seed,
                ..LearnSettings::default()
            },
        )
        .unwrap();
        assert!(
            f.max_rhat() <= 1.01 && f.min_ess_bulk() >= 1000.0 && f.divergences() <= 20,
            "seed {seed}: {:?}",
            f.warnings
        );
        free = f.free.clone();
        for (p, &k) in f.summary.iter().zip(&f.free) {
            let t = truth.params[names[k]];
            covered[k] += (p.q05 <= t && t <= p.q95) as usize;
            println!(
                "seed {seed} {:<12} truth {t:9.4} 90% [{:9.4}, {:9.4}]",
                p.name, p.q05, p.q95
            );
        }
    }
    for &k in &free {
        println!("{:<12} covered {} of 10", names[k], covered[k]);
    }
    for &k in &free {
        assert!(
            covered[k] >= 8,
            "{}: the 90 % interval covered the truth {} times in 10",
            names[k],
            covered[k]
        );
    }
}

//! Simulation-based calibration (Talts et al. 2018) of the whole learning stack: prior draw ->
//! data simulated from the model's own generative process -> NUTS posterior -> rank of the truth
//! among thinned posterior draws, for every free parameter and for the log-likelihood. With a
//! correct density the ranks are uniform; a chi-square test over 20 bins per quantity, Bonferroni
//! over the quantities at family-wise alpha 0.001, must pass. The same check must FAIL for a
//! deliberately wrong density (the log-Jacobian of the transforms dropped).

use pamkit::data::PreparedTrial;
use pamkit::describe::{ObjectDesc, Prior};
use pamkit::learn::nuts::{sample_chains, LogDensity, NutsSettings};
use pamkit::model::{compile, CompileOptions, CompiledModel, Density, EvalPath};
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use statrs::distribution::{ChiSquared, ContinuousCDF};

const OBJECT: &str = "name: sbc_walker
footprint: {box: [0.40, 0.60]}
legs:
  - {name: fl, at: [0.178, 0.273], diameter: 0.03, contact: wheel, wheel: {diameter: 0.075}}
  - {name: fr, at: [0.178, -0.273], diameter: 0.03, contact: wheel, wheel: {diameter: 0.075}}
  - {name: rl, at: [-0.178, 0.273], diameter: 0.03, contact: glide}
  - {name: rr, at: [-0.178, -0.273], diameter: 0.03, contact: glide}
priors:
  mass:        {mean: 6.0, sd: 2.0, bounds: [1.0, 15.0]}
  inertia:     {mean: 0.8, sd: 0.3, bounds: [0.1, 3.0]}
  com_x:       {mean: 0.0, sd: 0.05}
  com_y:       {mean: 0.0, sd: 0.05}
  mu_x:        {mean: 5.0, sd: 2.0, bounds: [0.5, 20.0]}
  mu_y:        {mean: 30.0, sd: 8.0, bounds: [5.0, 80.0]}
  wheel_angle: {fixed: 0.0}
  noise_v:     {half_normal: 0.02}
  noise_w:     {half_normal: 0.05}
";

const REPLICATES: usize = 200;
const L: usize = 99; // posterior draws per replicate: ranks take values 0..=99
const THIN: usize = 5;
const BINS: usize = 20;

fn draw_prior(prior: &Prior, rng: &mut impl Rng) -> f64 {
    match *prior {
        Prior::Fixed(v) => v,
        Prior::HalfNormal { scale } => (scale * rng.sample::<f64, _>(StandardNormal)).abs(),
        Prior::Uniform { lower, upper } => rng.random_range(lower..upper),
        Prior::TruncatedNormal { mean, sd, lower, upper } => loop {
            let v = mean + sd * rng.sample::<f64, _>(StandardNormal);
            if v > lower && v < upper {
                break v;
            }
        },
    }
}

/// Two short trials of pushes at random legs, generated exactly as the likelihood assumes: Euler
/// steps of the model with Gaussian noise on the velocity updates.
fn simulate(model: &CompiledModel, object: &ObjectDesc, theta: &[f64], rng: &mut impl Rng) -> Vec<PreparedTrial> {
    let names = model.layout().names();
    let noise_v = theta[names.iter().position(|n| *n == "noise_v").unwrap()];
    let noise_w = theta[names.iter().position(|n| *n == "noise_w").unwrap()];
    let (rows, dt) = (6, 0.1);
    (0..2)
        .map(|trial| {
            let leg = object.legs[rng.random_range(0..object.legs.len())].at;
            let dir: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let peak: f64 = rng.random_range(10.0..30.0);
            let mut s: [f64; 6] = [0.0, 0.0, rng.random_range(-3.0..3.0), 0.0, 0.0, 0.0];
            let mut t = PreparedTrial {
                trial,
                ..Default::default()
            };
            for i in 0..rows {
                let (sn, cs) = s[2].sin_cos();
                let g = [s[0] + cs * leg[0] - sn * leg[1], s[1] + sn * leg[0] + cs * leg[1]];
                let f = peak * (std::f64::consts::PI * i as f64 / rows as f64).sin().powi(2);
                let u = [f * dir.cos(), f * dir.sin()];
                t.time.push(i as f64 * dt);
                t.state.push(s);
                t.force.push(u);
                t.grasp.push(g);
                let mut next = model.step(theta, &s, u, g, dt).unwrap();
                next[3] += noise_v * rng.sample::<f64, _>(StandardNormal);
                next[4] += noise_v * rng.sample::<f64, _>(StandardNormal);
                next[5] += noise_w * rng.sample::<f64, _>(StandardNormal);
                s = next;
            }
            t
        })
        .collect()
}

/// The model's density, or the same with the log-Jacobian of every transform dropped.
#[derive(Clone)]
struct Target<'a> {
    density: &'a Density,
    drop_jacobian: bool,
}

impl LogDensity for Target<'_> {
    fn dim(&self) -> usize {
        self.density.dim()
    }
    fn logp(&mut self, x: &[f64], grad: &mut [f64]) -> f64 {
        let mut lp = self.density.logp(x, grad).unwrap_or(f64::NEG_INFINITY);
        if self.drop_jacobian {
            for slot in self.density.layout().slots() {
                if let (Some(t), Some(j)) = (slot.transform, slot.free_index) {
                    let (_, _, lj, dlj) = t.forward(x[j]);
                    lp -= lj;
                    grad[j] -= dlj;
                }
            }
        }
        lp
    }
}

/// Chi-square statistics of the rank histograms of every free parameter and of the log-likelihood.
fn sbc(drop_jacobian: bool, seed: u64) -> (Vec<String>, Vec<f64>) {
    let object = ObjectDesc::from_yaml_str(OBJECT, "sbc_walker.yaml").unwrap();
    let model = compile(&object, &CompileOptions::default()).unwrap();
    let layout = model.layout().clone();
    let free = layout.free().to_vec();
    let mut names: Vec<String> = free.iter().map(|&k| layout.names()[k].to_string()).collect();
    names.push("log-likelihood".into());
    let mut hist = vec![vec![0usize; BINS]; names.len()];
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut theta = vec![0.0; layout.len()];
    let mut grad = vec![0.0; layout.len()];
    for rep in 0..REPLICATES {
        let truth: Vec<f64> = layout.slots().iter().map(|s| draw_prior(&s.prior, &mut rng)).collect();
        let trials = simulate(&model, &object, &truth, &mut rng);
        let density = model.density_with(&trials, EvalPath::Auto).unwrap();
        let settings = NutsSettings {
            tune: 400,
            draws: L * THIN,
            seed: seed * 1000 + rep as u64,
            ..NutsSettings::default()
        };
        let chain = sample_chains(
            &Target {
                density: &density,
                drop_jacobian,
            },
            &settings,
            1,
            None,
            None,
        )
        .unwrap()
        .remove(0);
        let ll_truth = density.log_likelihood(&truth, &mut grad).unwrap();
        let mut ranks = vec![0usize; names.len()];
        for x in chain.positions.chunks(chain.dim).step_by(THIN).take(L) {
            layout.constrain(x, &mut theta).unwrap();
            for (q, &k) in free.iter().enumerate() {
                ranks[q] += (theta[k] < truth[k]) as usize;
            }
            ranks[free.len()] += (density.log_likelihood(&theta, &mut grad).unwrap() < ll_truth) as usize;
        }
        for (q, r) in ranks.iter().enumerate() {
            hist[q][r * BINS / (L + 1)] += 1;
        }
    }
    let expected = REPLICATES as f64 / BINS as f64;
    let chi2 = hist
        .iter()
        .map(|h| h.iter().map(|&o| (o as f64 - expected).powi(2) / expected).sum())
        .collect();
    (names, chi2)
}

fn critical(quantities: usize) -> f64 {
    // family-wise alpha 0.001, Bonferroni over the quantities; BINS - 1 degrees of freedom
    ChiSquared::new((BINS - 1) as f64)
        .unwrap()
        .inverse_cdf(1.0 - 0.001 / quantities as f64)
}

#[test]
fn ranks_are_uniform_for_the_correct_density() {
    let (names, chi2) = sbc(false, 1);
    let crit = critical(names.len());
    for (n, c) in names.iter().zip(&chi2) {
        println!("{n:<16} chi2 {c:7.2} (critical {crit:.2})");
    }
    for (n, c) in names.iter().zip(&chi2) {
        assert!(*c < crit, "{n}: chi-square {c:.2} >= {crit:.2}: ranks are not uniform");
    }
}

#[test]
fn a_dropped_jacobian_is_caught() {
    let (names, chi2) = sbc(true, 2);
    let crit = critical(names.len());
    let failing: Vec<_> = names
        .iter()
        .zip(&chi2)
        .filter(|(_, c)| **c >= crit)
        .map(|(n, c)| format!("{n} ({c:.1})"))
        .collect();
    println!("failing quantities: {failing:?} (critical {crit:.2})");
    assert!(!failing.is_empty(), "the broken density passed SBC: chi2 {chi2:?}");
}

//! Warm-up of one chain: the step size by dual averaging and the mass matrix, either diagonal on
//! nuts-rs' schedule of overlapping windows ([`DiagSchedule`]) or on Stan's windows (used for the dense
//! metric).

use super::tree::{Sampler, State};
use super::{LogDensity, NutsSettings};
use crate::learn::adapt::{initial_inv_mass_from_gradient, stan_windows, DiagSchedule, DualAverage, Phase};
use crate::learn::metric::{Metric, WindowEstimator};

/// Warm-up with a diagonal metric on [`DiagSchedule`] (see [`crate::learn::adapt`]); returns the divergences.
pub(super) fn warm_up_diag<D: LogDensity>(
    sampler: &mut Sampler<'_, D>,
    cur: &mut State,
    settings: &NutsSettings,
    warm: bool,
    tick: &dyn Fn(),
) -> usize {
    let mut schedule = DiagSchedule::new(settings.tune, cur.q.len(), warm);
    let mut inv_mass = sampler.metric.diagonal();
    if !warm {
        inv_mass = initial_inv_mass_from_gradient(&cur.grad);
        sampler.metric = Metric::Diag(inv_mass.clone());
        schedule.add_initial(&cur.q, &cur.grad);
        sampler.init_step_size(cur);
    }
    let mut da = DualAverage::new(sampler.eps, settings.target_accept);
    // a cold chain searches the step size again after the first estimate from draws (nuts-rs)
    let mut first_estimate = !warm;
    let mut divergences = 0;
    for it in 0..settings.tune {
        tick();
        match schedule.phase(it) {
            Phase::FinalStart => {
                sampler.init_step_size(cur);
                da = DualAverage::new(sampler.eps, settings.target_accept);
            }
            Phase::Metric | Phase::Final => {}
        }
        let t = sampler.transition(cur, settings.max_depth);
        divergences += t.diverged as usize;
        sampler.eps = da.update(t.accept);
        if schedule.phase(it) == Phase::Metric && schedule.update(it, &cur.q, &cur.grad, t.moved, &mut inv_mass) {
            sampler.metric = Metric::Diag(inv_mass.clone());
            if first_estimate {
                first_estimate = false;
                sampler.init_step_size(cur);
                da = DualAverage::new(sampler.eps, settings.target_accept);
            }
        }
    }
    if settings.tune > 0 {
        sampler.eps = da.final_step();
    }
    divergences
}

/// Stan's windowed warm-up (used for the dense metric); returns the divergences.
pub(super) fn warm_up_stan<D: LogDensity>(
    sampler: &mut Sampler<'_, D>,
    cur: &mut State,
    settings: &NutsSettings,
    warm: bool,
    tick: &dyn Fn(),
) -> usize {
    if !warm {
        sampler.init_step_size(cur);
    }
    let dim = cur.q.len();
    let (init_buf, first_window, term_buf) = stan_windows(settings.tune);
    let mut da = DualAverage::new(sampler.eps, settings.target_accept);
    let mut window_end = init_buf + first_window;
    let mut window_len = first_window;
    let mut window = WindowEstimator::new(settings.mass_matrix, dim);
    let mut tune_divergences = 0;
    for it in 0..settings.tune {
        tick();
        let t = sampler.transition(cur, settings.max_depth);
        tune_divergences += t.diverged as usize;
        sampler.eps = da.update(t.accept);
        let in_slow = it >= init_buf && it < settings.tune - term_buf && first_window > 0;
        if in_slow {
            window.add(&cur.q);
            if it + 1 == window_end {
                // a dense estimate that is not positive definite keeps the previous metric
                if let Some(m) = window.finish() {
                    sampler.metric = m;
                }
                sampler.init_step_size(cur);
                da = DualAverage::new(sampler.eps, settings.target_accept);
                window_len *= 2;
                let next_end = window_end + window_len;
                // the last slow window stretches to the final fast buffer
                window_end = if next_end + 2 * window_len > settings.tune - term_buf {
                    settings.tune - term_buf
                } else {
                    next_end
                };
            }
        }
    }
    if settings.tune > 0 {
        sampler.eps = da.final_step();
    }
    tune_divergences
}

#[cfg(test)]
mod tests {
    use crate::learn::nuts::{sample_chains, ChainDraws, LogDensity, MassMatrix, NutsSettings};

    /// A Gaussian with a full covariance `cov` (row-major 2 x 2), through its precision.
    #[derive(Clone)]
    struct Corr2 {
        prec: [f64; 4],
    }

    impl LogDensity for Corr2 {
        fn dim(&self) -> usize {
            2
        }
        fn logp(&mut self, x: &[f64], grad: &mut [f64]) -> f64 {
            let p = &self.prec;
            grad[0] = -(p[0] * x[0] + p[1] * x[1]);
            grad[1] = -(p[2] * x[0] + p[3] * x[1]);
            0.5 * (x[0] * grad[0] + x[1] * grad[1])
        }
    }

    #[test]
    fn dense_adaptation_recovers_covariance_and_shortens_trees() {
        // sds 1 and 10, correlation 0.99
        let (s0, s1, r) = (1.0f64, 10.0f64, 0.99f64);
        let cov = [s0 * s0, r * s0 * s1, r * s0 * s1, s1 * s1];
        let det = cov[0] * cov[3] - cov[1] * cov[2];
        let g = Corr2 {
            prec: [cov[3] / det, -cov[1] / det, -cov[2] / det, cov[0] / det],
        };
        let base = NutsSettings {
            tune: 1000,
            draws: 500,
            seed: 11,
            ..Default::default()
        };
        let dense = NutsSettings {
            mass_matrix: MassMatrix::Dense,
            ..base.clone()
        };
        let a = sample_chains(&g, &dense, 2, None, None).unwrap();
        let d = sample_chains(&g, &base, 2, None, None).unwrap();
        // the estimate comes from the last slow window, iterations 450..950: n = 500 draws; with a
        // dense metric the draws are close to independent, and we allow them to be as correlated as an
        // effective sample size of n / 4. The sample covariance's element (i, j) has standard error
        // sqrt((S_ii S_jj + S_ij^2) / n_eff); 5 standard errors, after undoing Stan's shrinkage n / (n + 5).
        let (n, n_eff) = (500.0, 125.0);
        for c in &a {
            let m = c.adaptation.dense_inv_mass.as_ref().expect("dense adaptation");
            for i in 0..2 {
                for j in 0..2 {
                    let shrunk_back = m[i * 2 + j] * (n + 5.0) / n;
                    let se = ((cov[i * 2 + i] * cov[j * 2 + j] + cov[i * 2 + j].powi(2)) / n_eff).sqrt();
                    assert!(
                        (shrunk_back - cov[i * 2 + j]).abs() < 5.0 * se,
                        "element ({i}, {j}): {shrunk_back} vs {} (se {se})",
                        cov[i * 2 + j]
                    );
                }
            }
            assert!(c.adaptation.dense_inv_mass.is_some());
        }
        assert!(d.iter().all(|c| c.adaptation.dense_inv_mass.is_none()));
        let mean_depth = |cs: &[ChainDraws]| cs.iter().flat_map(|c| &c.depth).map(|&x| x as f64).sum::<f64>() / 1000.0;
        let (dd, dg) = (mean_depth(&a), mean_depth(&d));
        assert!(dd < dg - 0.5, "mean tree depth dense {dd} vs diag {dg}");
        let evals = |cs: &[ChainDraws]| cs.iter().map(|c| c.gradient_evals).sum::<u64>();
        assert!(
            evals(&a) < evals(&d),
            "gradient evals dense {} vs diag {}",
            evals(&a),
            evals(&d)
        );
        // a dense warm start keeps the matrix
        let warm = a[0].adaptation.clone();
        let c = sample_chains(&g, &NutsSettings { tune: 0, ..dense }, 1, Some(&warm), None).unwrap();
        assert_eq!(c[0].adaptation.dense_inv_mass, warm.dense_inv_mass);
    }
}

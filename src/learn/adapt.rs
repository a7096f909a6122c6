//! Warm-up of NUTS: the step size by dual averaging (Hoffman & Gelman 2014, Stan's constants) and the
//! schedule on which the mass matrix is re-estimated.
//!
//! Two schedules:
//! - [`stan_windows`], Stan's windowed adaptation (an initial fast buffer, slow windows doubling in
//!   length, a final fast buffer), used for the dense metric (`M^-1` from the covariance of a window's
//!   draws).
//! - [`DiagSchedule`], used for the diagonal metric, after nuts-rs / nutpie (Seyboldt et al.): every
//!   coordinate's inverse mass is `sqrt(Var(x) / Var(grad log p))` over a window of draws, which for a
//!   Gaussian is its variance and which, unlike `Var(x)` alone, is not inflated by a chain still
//!   drifting towards the typical set (the gradients' variance grows with the drift). The metric is
//!   refreshed after every iteration from a foreground window while a background window fills; when
//!   the background holds enough draws it becomes the foreground (every 10 draws in the first 30 % of
//!   warm-up, then windows of 80 draws growing 1.5-fold), so a chain that found the typical set late
//!   forgets its transient within a window. The last 15 % of warm-up keeps the metric fixed and
//!   re-runs dual averaging from a fresh step-size search (Stan's final fast buffer, longer).
//!
//! Under Stan's schedule one chain of the 280,000-row walker log (seed 0) reached the typical set only
//! during the last slow window (iterations 450-949), whose draw variance of two coordinates was 300x
//! the posterior's; its step size then came out 50x too small (tree depth 8 instead of 3-4).

/// Stan's warm-up windows for `tune` iterations: (initial fast buffer, first slow window, final fast buffer).
pub(crate) fn stan_windows(tune: usize) -> (usize, usize, usize) {
    let (init, base, term) = (75, 25, 50);
    if tune < 20 {
        (tune, 0, 0)
    } else if init + base + term > tune {
        let i = (0.15 * tune as f64) as usize;
        let t = (0.1 * tune as f64) as usize;
        (i, tune - i - t, t)
    } else {
        (init, base, term)
    }
}

/// Nesterov dual averaging of `log(step size)` towards a target mean acceptance statistic.
pub(crate) struct DualAverage {
    mu: f64,
    s_bar: f64,
    x_bar: f64,
    counter: f64,
    target: f64,
}

impl DualAverage {
    /// Starts from step size `eps` (shrinking towards `10 eps`, as Stan).
    pub(crate) fn new(eps: f64, target: f64) -> Self {
        Self {
            mu: (10.0 * eps).ln(),
            s_bar: 0.0,
            x_bar: 0.0,
            counter: 0.0,
            target,
        }
    }

    /// Feeds one transition's mean acceptance statistic; returns the next step size to use.
    pub(crate) fn update(&mut self, accept: f64) -> f64 {
        let (gamma, t0, kappa) = (0.05, 10.0, 0.75);
        self.counter += 1.0;
        let accept = accept.clamp(0.0, 1.0);
        let eta = 1.0 / (self.counter + t0);
        self.s_bar = (1.0 - eta) * self.s_bar + eta * (self.target - accept);
        let x = self.mu - self.s_bar * self.counter.sqrt() / gamma;
        let x_eta = self.counter.powf(-kappa);
        self.x_bar = (1.0 - x_eta) * self.x_bar + x_eta * x;
        x.exp()
    }

    /// The averaged step size, used after warm-up.
    pub(crate) fn final_step(&self) -> f64 {
        self.x_bar.exp()
    }
}

/// Welford's running means and variances of draws and of their gradients.
#[derive(Debug, Clone)]
pub(crate) struct DrawGradWindow {
    n: usize,
    mean_x: Vec<f64>,
    m2_x: Vec<f64>,
    mean_g: Vec<f64>,
    m2_g: Vec<f64>,
}

impl DrawGradWindow {
    /// An empty window over `dim` coordinates.
    pub(crate) fn new(dim: usize) -> Self {
        Self {
            n: 0,
            mean_x: vec![0.0; dim],
            m2_x: vec![0.0; dim],
            mean_g: vec![0.0; dim],
            m2_g: vec![0.0; dim],
        }
    }

    /// Draws in the window.
    pub(crate) fn count(&self) -> usize {
        self.n
    }

    /// Adds a draw `x` and its gradient `g`.
    pub(crate) fn add(&mut self, x: &[f64], g: &[f64]) {
        self.n += 1;
        let n = self.n as f64;
        welford(&mut self.mean_x, &mut self.m2_x, x, n);
        welford(&mut self.mean_g, &mut self.m2_g, g, n);
    }

    /// Writes `sqrt(Var(x_k) / Var(g_k))` into `inv_mass[k]` for every coordinate where it is finite
    /// and positive (the others keep their value); nothing with fewer than 3 draws. Returns whether
    /// anything was written.
    pub(crate) fn estimate(&self, inv_mass: &mut [f64]) -> bool {
        if self.n < 3 {
            return false;
        }
        for (k, m) in inv_mass.iter_mut().enumerate() {
            let v = (self.m2_x[k] / self.m2_g[k]).sqrt();
            if v.is_finite() && v > 0.0 {
                *m = v.clamp(1e-20, 1e20);
            }
        }
        true
    }
}

fn welford(mean: &mut [f64], m2: &mut [f64], x: &[f64], n: f64) {
    for ((m, s), x) in mean.iter_mut().zip(m2.iter_mut()).zip(x) {
        let d = x - *m;
        *m += d / n;
        *s += d * (x - *m);
    }
}

/// The inverse mass a cold chain starts from: `1 / |grad log p|` at the initial point (nuts-rs),
/// 1 where that is not finite and positive.
pub(crate) fn initial_inv_mass_from_gradient(grad: &[f64]) -> Vec<f64> {
    grad.iter()
        .map(|g| {
            let v = 1.0 / g.abs();
            if v.is_finite() && v > 0.0 {
                v.clamp(1e-10, 1e10)
            } else {
                1.0
            }
        })
        .collect()
}

/// Where an iteration of warm-up lies in the diagonal schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Phase {
    /// The metric is re-estimated; dual averaging runs on.
    Metric,
    /// First iteration of the final step-size window: the metric is now fixed, the step size must
    /// be searched again and dual averaging restarted.
    FinalStart,
    /// In the final step-size window.
    Final,
}

/// The diagonal metric's warm-up schedule (see the module documentation).
#[derive(Debug, Clone)]
pub(crate) struct DiagSchedule {
    early_end: usize,
    final_start: usize,
    window: usize,
    min_count: usize,
    foreground: DrawGradWindow,
    background: DrawGradWindow,
}

/// Background draws before a switch in the early phase.
const EARLY_SWITCH: usize = 10;
/// First window length after the early phase.
const MAIN_SWITCH: usize = 80;
/// Growth of the window length after each switch in the main phase.
const WINDOW_GROWTH: f64 = 1.5;

impl DiagSchedule {
    /// A schedule for `tune` warm-up iterations over `dim` coordinates. A warm-started chain (`warm`)
    /// keeps its metric until a window holds [`EARLY_SWITCH`] draws, a cold one re-estimates from 3.
    pub(crate) fn new(tune: usize, dim: usize, warm: bool) -> Self {
        Self {
            early_end: (0.3 * tune as f64) as usize,
            final_start: tune - (0.15 * tune as f64) as usize,
            window: MAIN_SWITCH,
            min_count: if warm { EARLY_SWITCH } else { 3 },
            foreground: DrawGradWindow::new(dim),
            background: DrawGradWindow::new(dim),
        }
    }

    /// Counts a starting point (cold chains: it seeds both windows, as nuts-rs).
    pub(crate) fn add_initial(&mut self, x: &[f64], g: &[f64]) {
        self.foreground.add(x, g);
        self.background.add(x, g);
    }

    /// The phase of iteration `it`.
    pub(crate) fn phase(&self, it: usize) -> Phase {
        match it.cmp(&self.final_start) {
            std::cmp::Ordering::Less => Phase::Metric,
            std::cmp::Ordering::Equal => Phase::FinalStart,
            std::cmp::Ordering::Greater => Phase::Final,
        }
    }

    /// After iteration `it` (in [`Phase::Metric`]) ended at draw `x` with gradient `g`; `moved` says
    /// whether the transition left its starting point (draws that did not are not counted). Writes
    /// the new metric into `inv_mass` and returns whether it changed.
    pub(crate) fn update(&mut self, it: usize, x: &[f64], g: &[f64], moved: bool, inv_mass: &mut [f64]) -> bool {
        if moved {
            self.foreground.add(x, g);
            self.background.add(x, g);
        }
        let early = it < self.early_end;
        if !early && it == self.early_end {
            // never shrink the window at the change of phase
            self.window = self.window.max(self.background.count());
        }
        let (switch_at, next) = if early {
            (EARLY_SWITCH, EARLY_SWITCH)
        } else {
            let grown = ((self.window as f64 * WINDOW_GROWTH).round() as usize).max(self.window + 1);
            (self.window, grown)
        };
        // switch only if another full window still fits before the final step-size window
        let late = it + next > self.final_start;
        if self.background.count() >= switch_at && !late {
            self.foreground = std::mem::replace(&mut self.background, DrawGradWindow::new(x.len()));
            if !early {
                self.window = next;
            }
        }
        self.foreground.count() >= self.min_count && self.foreground.estimate(inv_mass)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draw_grad_estimate_is_the_variance_for_a_gaussian() {
        // x ~ N(0, s^2) has grad log p = -x / s^2: Var(x) / Var(g) = s^4
        let s2 = [4.0, 1e-4];
        let mut w = DrawGradWindow::new(2);
        for i in 0..50 {
            let z = (i as f64 * 0.37).sin();
            let x = [2.0 * z, 1e-2 * z];
            let g = [-x[0] / s2[0], -x[1] / s2[1]];
            w.add(&x, &g);
        }
        let mut m = [1.0, 1.0];
        assert!(w.estimate(&mut m));
        for k in 0..2 {
            assert!((m[k] / s2[k] - 1.0).abs() < 1e-9, "{m:?}");
        }
        // a coordinate with no gradient variance keeps its value
        let mut w = DrawGradWindow::new(1);
        for x in [1.0, 2.0, 3.0] {
            w.add(&[x], &[0.5]);
        }
        let mut m = [7.0];
        assert!(w.estimate(&mut m));
        assert_eq!(m, [7.0]);
    }

    #[test]
    fn diag_schedule_switches_then_fixes_the_metric() {
        let tune = 1000;
        let mut s = DiagSchedule::new(tune, 1, false);
        let mut m = [1.0];
        let mut switches = vec![];
        for it in 0..tune {
            if s.phase(it) != Phase::Metric {
                assert!(it >= 850);
                continue;
            }
            let before = s.background.count();
            s.update(it, &[it as f64], &[(it % 7) as f64], true, &mut m);
            if s.background.count() < before + 1 {
                switches.push(it);
            }
        }
        assert_eq!(s.phase(850), Phase::FinalStart);
        // every 10 draws early, then windows of 80 and 120; a switch at 679 would leave less than
        // the next window (270) before iteration 850, so the last foreground holds the background
        // begun after the switch at 379 and everything since: draws 380..849
        assert_eq!(switches[0], 9);
        assert!(switches.iter().filter(|&&i| i < 300).all(|i| (i + 1) % 10 == 0));
        let main: Vec<usize> = switches.iter().copied().filter(|&i| i >= 300).collect();
        assert_eq!(main, vec![379, 499]);
        assert_eq!(s.foreground.count(), 470);
    }
}

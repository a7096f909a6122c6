//! One NUTS transition: the leapfrog integrator, the recursive building of a subtree with multinomial
//! sampling of its proposal, the generalised no-U-turn criterion (with the checks across merged
//! subtrees), the doubling of the trajectory in random directions, and Stan's initial step-size search.

use rand::Rng;

use super::LogDensity;
use crate::learn::metric::Metric;

pub(super) struct State {
    pub(super) q: Vec<f64>,
    pub(super) p: Vec<f64>,
    pub(super) grad: Vec<f64>,
    pub(super) lp: f64,
}

/// What one transition did.
pub(super) struct Transition {
    pub(super) depth: u32,
    pub(super) accept: f64,
    pub(super) diverged: bool,
    pub(super) moved: bool,
}

pub(super) struct Sampler<'a, D: LogDensity> {
    pub(super) density: &'a mut D,
    pub(super) metric: Metric,
    pub(super) eps: f64,
    pub(super) max_energy_error: f64,
    pub(super) n_grad: u64,
    pub(super) rng: rand::rngs::StdRng,
}

/// Summary of one subtree: its end points' sharp momenta and momenta, summed momentum, weight and proposal.
struct Tree {
    p_sharp_beg: Vec<f64>,
    p_sharp_end: Vec<f64>,
    p_beg: Vec<f64>,
    p_end: Vec<f64>,
    rho: Vec<f64>,
    log_weight: f64,
    proposal: (Vec<f64>, Vec<f64>, f64),
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn log_add(a: f64, b: f64) -> f64 {
    if a == f64::NEG_INFINITY {
        return b;
    }
    if b == f64::NEG_INFINITY {
        return a;
    }
    let m = a.max(b);
    m + ((a - m).exp() + (b - m).exp()).ln()
}

fn no_u_turn(p_sharp_minus: &[f64], p_sharp_plus: &[f64], rho: &[f64]) -> bool {
    dot(p_sharp_plus, rho) > 0.0 && dot(p_sharp_minus, rho) > 0.0
}

impl<D: LogDensity> Sampler<'_, D> {
    fn hamiltonian(&self, s: &State) -> f64 {
        let h = -s.lp + self.metric.kinetic(&s.p);
        if h.is_nan() {
            f64::INFINITY
        } else {
            h
        }
    }

    pub(super) fn eval(&mut self, s: &mut State) {
        self.n_grad += 1;
        s.lp = self.density.logp(&s.q, &mut s.grad);
        if !s.grad.iter().all(|g| g.is_finite()) {
            s.lp = f64::NEG_INFINITY;
        }
    }

    fn leapfrog(&mut self, s: &mut State, eps: f64) {
        for (p, g) in s.p.iter_mut().zip(&s.grad) {
            *p += 0.5 * eps * g;
        }
        self.metric.drift(&mut s.q, &s.p, eps);
        self.eval(s);
        if s.lp.is_finite() {
            for (p, g) in s.p.iter_mut().zip(&s.grad) {
                *p += 0.5 * eps * g;
            }
        }
    }

    fn sharp(&self, p: &[f64]) -> Vec<f64> {
        let mut v = vec![0.0; p.len()];
        self.metric.velocity(p, &mut v);
        v
    }

    /// Build a subtree of `depth` from `s` in direction `dir`; `None` on divergence or U-turn.
    fn build(&mut self, s: &mut State, depth: u32, dir: f64, h0: f64, stats: &mut (f64, u64, bool)) -> Option<Tree> {
        if depth == 0 {
            self.leapfrog(s, dir * self.eps);
            stats.1 += 1;
            let h = self.hamiltonian(s);
            if !s.lp.is_finite() || h - h0 > self.max_energy_error {
                stats.2 = true;
                return None;
            }
            stats.0 += if h0 - h > 0.0 { 1.0 } else { (h0 - h).exp() };
            let ps = self.sharp(&s.p);
            return Some(Tree {
                p_sharp_beg: ps.clone(),
                p_sharp_end: ps,
                p_beg: s.p.clone(),
                p_end: s.p.clone(),
                rho: s.p.clone(),
                log_weight: h0 - h,
                proposal: (s.q.clone(), s.grad.clone(), s.lp),
            });
        }
        let left = self.build(s, depth - 1, dir, h0, stats)?;
        let right = self.build(s, depth - 1, dir, h0, stats)?;
        let log_weight = log_add(left.log_weight, right.log_weight);
        let accept_right = (right.log_weight - log_weight).exp();
        let proposal = if self.rng.random::<f64>() < accept_right {
            right.proposal
        } else {
            left.proposal
        };
        let rho: Vec<f64> = left.rho.iter().zip(&right.rho).map(|(a, b)| a + b).collect();
        let mut persist = no_u_turn(&left.p_sharp_beg, &right.p_sharp_end, &rho);
        let ext: Vec<f64> = left.rho.iter().zip(&right.p_beg).map(|(a, b)| a + b).collect();
        persist &= no_u_turn(&left.p_sharp_beg, &right.p_sharp_beg, &ext);
        let ext: Vec<f64> = right.rho.iter().zip(&left.p_end).map(|(a, b)| a + b).collect();
        persist &= no_u_turn(&left.p_sharp_end, &right.p_sharp_end, &ext);
        if !persist {
            return None;
        }
        Some(Tree {
            p_sharp_beg: left.p_sharp_beg,
            p_sharp_end: right.p_sharp_end,
            p_beg: left.p_beg,
            p_end: right.p_end,
            rho,
            log_weight,
            proposal,
        })
    }

    /// One NUTS transition from `(q, grad, lp)` (replaced by the new point); returns the tree depth,
    /// the mean acceptance statistic, whether it diverged and whether the point moved.
    pub(super) fn transition(&mut self, cur: &mut State, max_depth: u32) -> Transition {
        self.metric.sample_momentum(&mut self.rng, &mut cur.p);
        let h0 = self.hamiltonian(cur);
        let mut fwd = State {
            q: cur.q.clone(),
            p: cur.p.clone(),
            grad: cur.grad.clone(),
            lp: cur.lp,
        };
        let mut bck = State {
            q: cur.q.clone(),
            p: cur.p.clone(),
            grad: cur.grad.clone(),
            lp: cur.lp,
        };
        let p_sharp0 = self.sharp(&cur.p);
        let (mut ps_bck, mut ps_fwd) = (p_sharp0.clone(), p_sharp0);
        let (mut p_bck, mut p_fwd) = (cur.p.clone(), cur.p.clone());
        let mut rho = cur.p.clone();
        let mut log_weight = 0.0;
        let mut proposal = (cur.q.clone(), cur.grad.clone(), cur.lp);
        let mut stats = (0.0, 0u64, false);
        let mut depth = 0;
        let mut moved = false;
        while depth < max_depth {
            let forward = self.rng.random::<bool>();
            let (tree, rho_old) = if forward {
                (self.build(&mut fwd, depth, 1.0, h0, &mut stats), rho.clone())
            } else {
                (self.build(&mut bck, depth, -1.0, h0, &mut stats), rho.clone())
            };
            let Some(tree) = tree else { break };
            depth += 1;
            if tree.log_weight > log_weight || self.rng.random::<f64>() < (tree.log_weight - log_weight).exp() {
                proposal = tree.proposal.clone();
                moved = true;
            }
            log_weight = log_add(log_weight, tree.log_weight);
            rho = rho_old.iter().zip(&tree.rho).map(|(a, b)| a + b).collect();
            // the merged tree's ends, and the extra checks across the join
            let persist = if forward {
                let ok = no_u_turn(&ps_bck, &tree.p_sharp_end, &rho)
                    && no_u_turn(&ps_bck, &tree.p_sharp_beg, &add(&rho_old, &tree.p_beg))
                    && no_u_turn(&ps_fwd, &tree.p_sharp_end, &add(&tree.rho, &p_fwd));
                ps_fwd = tree.p_sharp_end;
                p_fwd = tree.p_end;
                ok
            } else {
                // the new subtree lies before the old tree: its `beg` is the far (backward) end
                let ok = no_u_turn(&tree.p_sharp_end, &ps_fwd, &rho)
                    && no_u_turn(&tree.p_sharp_beg, &ps_fwd, &add(&rho_old, &tree.p_beg))
                    && no_u_turn(&tree.p_sharp_end, &ps_bck, &add(&tree.rho, &p_bck));
                ps_bck = tree.p_sharp_end;
                p_bck = tree.p_end;
                ok
            };
            if !persist {
                break;
            }
        }
        cur.q.copy_from_slice(&proposal.0);
        cur.grad.copy_from_slice(&proposal.1);
        cur.lp = proposal.2;
        let accept = if stats.1 > 0 { stats.0 / stats.1 as f64 } else { 0.0 };
        Transition {
            depth,
            accept,
            diverged: stats.2,
            moved,
        }
    }

    /// Stan's heuristic: double or halve the step size until one leapfrog step's acceptance crosses 0.8.
    pub(super) fn init_step_size(&mut self, cur: &State) {
        let mut s = State {
            q: cur.q.clone(),
            p: vec![0.0; cur.q.len()],
            grad: cur.grad.clone(),
            lp: cur.lp,
        };
        let mut direction = 0.0;
        for _ in 0..100 {
            s.q.copy_from_slice(&cur.q);
            s.grad.copy_from_slice(&cur.grad);
            s.lp = cur.lp;
            self.metric.sample_momentum(&mut self.rng, &mut s.p);
            let h0 = self.hamiltonian(&s);
            self.leapfrog(&mut s, self.eps);
            let delta = h0 - self.hamiltonian(&s);
            let dir = if delta > 0.8f64.ln() { 1.0 } else { -1.0 };
            if direction == 0.0 {
                direction = dir;
            }
            if dir != direction {
                break;
            }
            self.eps = if direction > 0.0 {
                2.0 * self.eps
            } else {
                0.5 * self.eps
            };
            if !(1e-10..=1e7).contains(&self.eps) {
                self.eps = self.eps.clamp(1e-10, 1e7);
                break;
            }
        }
    }
}

fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + y).collect()
}

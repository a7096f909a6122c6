//! The convex relaxation of a node, solved by one reusable clarabel solver per tree.
//!
//! The relaxation is laid out once ([`layout`]: its rows and cones in clarabel's form, the binaries
//! fixed at the root eliminated, every continuous column measured from a centre).
//!
//! Branching only changes binary bounds, that is only entries of `b`, so every node is one
//! `update_b` and one `solve` on the same factorisation pattern (presolve is disabled, as data
//! updates require).
//!
//! The first attempt at every relaxation skips clarabel's iterative refinement unless
//! [`Settings::iterative_refinement`](super::Settings::iterative_refinement) asks for it (it is about half of
//! clarabel's time on the planner's problems), and equilibrates the data only when
//! [`Settings::equilibrate`](super::Settings::equilibrate) says so ([`FirstAttempt`]); the retries
//! always refine and equilibrate.
//!
//! A node solve may be given the search's pruning threshold ([`Relaxation::solve_below`]): clarabel's
//! termination callback then stops it once an iterate is above the threshold, and the node is closed
//! only if the Lagrangian bound of that iterate ([`super::dual_bound`]) certifies it; otherwise the
//! relaxation is solved to the end.
//!
//! Status mapping: `Solved` is trusted; `PrimalInfeasible` / `DualInfeasible` are trusted; the
//! reduced-accuracy `Almost*` statuses and the failures (`MaxIterations`, `NumericalError`,
//! `InsufficientProgress`, ...) trigger a retry with a freshly built solver (and then once more with
//! more iterations and stronger regularisation). Only a confirmed verdict prunes; a node that still
//! fails is reported as [`RelaxOutcome::Failed`] and is never treated as infeasible.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultInfo, DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use super::dual_bound::{lagrangian_bound, ConicData};

mod layout;

/// Bounds of at least this magnitude count as infinite in the relaxation.
pub(crate) const INFINITE_BOUND: f64 = 1e20;

/// The verdict on one relaxation.
#[derive(Clone, Debug)]
pub(crate) enum RelaxOutcome {
    /// Solved: the point (original variables only) and a lower bound on the objective (constant
    /// included).
    Solved { x: Vec<f64>, bound: f64 },
    /// Proven infeasible.
    Infeasible,
    /// Unbounded below.
    Unbounded,
    /// Stopped early ([`Relaxation::solve_below`]): the relaxation's optimum is certified at least
    /// `bound`, which is at least the cutoff asked for.
    AboveCutoff { bound: f64 },
    /// No verdict even after retries.
    Failed(SolverStatus),
}

/// One clarabel solver set up for a problem's relaxation, reused across nodes.
pub(crate) struct Relaxation {
    solver: DefaultSolver<f64>,
    p: CscMatrix<f64>,
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    settings: DefaultSettings<f64>,
    n: usize,
    /// The relaxation's column of each problem variable (`usize::MAX` when eliminated).
    col_of: Vec<usize>,
    /// The value of each eliminated variable.
    value: Vec<Option<f64>>,
    constant: f64,
    /// The point the relaxation's columns are measured from (their centres: see [`layout`]).
    shift: Vec<f64>,
    ub_row: Vec<usize>,
    lb_row: Vec<usize>,
    trivially_infeasible: bool,
    /// The cutoff of the solve under way in clarabel's objective (bits of an `f64`, `inf` for none),
    /// read by the solver's termination callback ([`stop_for_cutoff`]).
    cut: Arc<AtomicU64>,
    /// Set from another thread to stop the solve under way at its next iteration
    /// ([`Relaxation::set_abort`]).
    abort: Arc<AtomicBool>,
    /// The box every feasible point of the node lies in, per column in clarabel's variables
    /// (binary columns take the node's bounds), for the certified bound of an early stop.
    col_lo: Vec<f64>,
    col_hi: Vec<f64>,
    /// The column of each binary slot (`usize::MAX` when eliminated).
    bin_col: Vec<usize>,
    work: (Vec<f64>, Vec<f64>),
    /// Number of clarabel solves run so far (retries included).
    pub solves: u64,
    /// Interior-point iterations of those solves.
    pub iterations: u64,
    /// Solves stopped early with the node proven above its cutoff.
    pub early_stops: u64,
}

/// Whether the solve of a node with cutoff `cut` (clarabel's objective) should stop at this iterate to
/// have its certified bound checked: both costs above the cutoff by the solver's own gap and the
/// residuals small, so the Lagrangian bound ([`lagrangian_bound`]) is close to the dual cost; or the
/// dual cost above the cutoff on the way to an infeasibility verdict ([`EARLY_KTRATIO`]).
fn stop_for_cutoff(info: &DefaultInfo<f64>, cut: f64) -> bool {
    let margin = info.gap_abs.abs() + 1e-9 * (1.0 + cut.abs());
    info.iterations > 0
        && ((info.cost_dual >= cut + margin
            && info.cost_primal >= cut + margin
            && info.res_dual <= EARLY_RESIDUAL
            && info.res_primal <= EARLY_RESIDUAL)
            || (info.ktratio >= EARLY_KTRATIO && info.cost_dual >= cut + margin))
}

/// Installs the termination callback of `solver`: stop when `abort` is set, or for the cutoff in `cut`
/// ([`stop_for_cutoff`]; `inf` for none).
fn install_callback(solver: &mut DefaultSolver<f64>, cut: &Arc<AtomicU64>, abort: &Arc<AtomicBool>) {
    let (seen, stop) = (Arc::clone(cut), Arc::clone(abort));
    solver.set_termination_callback(move |info: &DefaultInfo<f64>| {
        let c = f64::from_bits(seen.load(Ordering::Relaxed));
        stop.load(Ordering::Relaxed) || (c.is_finite() && stop_for_cutoff(info, c))
    });
}

/// The homogeneous embedding's `kappa / tau` from which an iterate whose dual cost is above the
/// cutoff is checked too: the relaxation is heading for infeasibility, and the multipliers grow along
/// its certificate, which raises the Lagrangian bound without limit. 1e3: on 20 cluttered seeds
/// (`enumerate`) 292 of the 410 infeasible nodes were closed this way with 6 more uncertified stops,
/// -1.4% iterations; at 1e2 and 10 the uncertified stops cost more than that.
const EARLY_KTRATIO: f64 = 1e3;

/// Relative residuals below which an iterate above the cutoff is checked ([`stop_for_cutoff`]).
/// 1e-6: on 20 closed-loop steps of the simple scene and 20 of the cluttered one every early stop at
/// 1e-6 was certified on the simple scene and 95% on the cluttered one; at 1e-4 and 1e-3 the misses
/// (each solved again from the start) cost more than the stops saved (BENCHMARKS.md, issue 6).
const EARLY_RESIDUAL: f64 = 1e-6;

/// How the first attempt at a relaxation runs clarabel (the retries use clarabel's defaults for both).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct FirstAttempt {
    /// Iterative refinement of each KKT solve ([`super::Settings::iterative_refinement`]).
    pub(crate) refine: bool,
    /// Ruiz equilibration of the data ([`super::Settings::equilibrate`]).
    pub(crate) equilibrate: bool,
}

impl FirstAttempt {
    /// The first attempt of a search with settings `s`.
    pub(crate) fn of(s: &super::Settings) -> Self {
        FirstAttempt {
            refine: s.iterative_refinement,
            equilibrate: s.equilibrate,
        }
    }
}

impl Relaxation {
    /// Makes `flag` this relaxation's abort flag: once it is set (from any thread), the solve under
    /// way stops at its next interior-point iteration, and it and every later one end with
    /// [`RelaxOutcome::Failed`]. For solves made ahead whose results are no longer wanted
    /// ([`super::speculate`]).
    pub(crate) fn set_abort(&mut self, flag: Arc<AtomicBool>) {
        self.abort = flag;
        install_callback(&mut self.solver, &self.cut, &self.abort);
    }

    /// Solves the relaxation with binary slot `k` bounded to `[lo[k], hi[k]]`.
    pub(crate) fn solve(&mut self, lo: &[f64], hi: &[f64]) -> RelaxOutcome {
        self.solve_below(lo, hi, None)
    }

    /// As [`Relaxation::solve`], for a node that is closed when its bound reaches `cutoff`: the
    /// interior-point solve stops as soon as an iterate certifies that (module [`super::dual_bound`]),
    /// with [`RelaxOutcome::AboveCutoff`]. An iterate whose certificate falls short is not trusted: the
    /// relaxation is then solved to the end.
    pub(crate) fn solve_below(&mut self, lo: &[f64], hi: &[f64], cutoff: Option<f64>) -> RelaxOutcome {
        if self.trivially_infeasible {
            return RelaxOutcome::Infeasible;
        }
        for k in 0..self.ub_row.len() {
            if self.ub_row[k] != usize::MAX {
                self.b[self.ub_row[k]] = hi[k];
            }
            if self.lb_row[k] != usize::MAX {
                self.b[self.lb_row[k]] = -lo[k];
            }
        }
        self.solves += 1;
        let cut = cutoff.map_or(f64::INFINITY, |c| c - self.constant);
        self.cut.store(cut.to_bits(), Ordering::Relaxed);
        let mut first = match self.solver.update_b(&self.b) {
            Ok(()) => {
                self.solver.solve();
                self.iterations += u64::from(self.solver.info.iterations);
                self.solver.solution.status
            }
            // cannot happen with presolve disabled and zeros kept; fall through to a fresh solver
            Err(_) => SolverStatus::Unsolved,
        };
        self.cut.store(f64::INFINITY.to_bits(), Ordering::Relaxed);
        if self.abort.load(Ordering::Relaxed) {
            return RelaxOutcome::Failed(first);
        }
        if first == SolverStatus::CallbackTerminated {
            if let Some(bound) = self.certified(lo, hi).filter(|&v| v >= cut) {
                self.early_stops += 1;
                return RelaxOutcome::AboveCutoff {
                    bound: bound + self.constant,
                };
            }
            self.solves += 1;
            self.solver.solve();
            self.iterations += u64::from(self.solver.info.iterations);
            first = self.solver.solution.status;
        }
        match first {
            SolverStatus::Solved => return self.solved(false),
            SolverStatus::PrimalInfeasible => return RelaxOutcome::Infeasible,
            SolverStatus::DualInfeasible => return RelaxOutcome::Unbounded,
            _ => {}
        }
        // Retry: a fresh solver, then a fresh solver with more iterations and regularisation.
        let mut last = first;
        for attempt in 0..2 {
            let mut settings = self.settings.clone();
            if attempt == 1 {
                settings.max_iter = 1000;
                settings.static_regularization_constant = 1e-7;
                settings.iterative_refinement_max_iter = 50;
            }
            let Ok(mut fresh) = DefaultSolver::new(&self.p, &self.q, &self.a, &self.b, &self.cones, settings) else {
                continue;
            };
            self.solves += 1;
            fresh.solve();
            self.iterations += u64::from(fresh.info.iterations);
            let st = fresh.solution.status;
            let confirmed_almost = matches!(
                (last, st),
                (SolverStatus::AlmostSolved, SolverStatus::AlmostSolved)
                    | (
                        SolverStatus::AlmostPrimalInfeasible | SolverStatus::PrimalInfeasible,
                        SolverStatus::AlmostPrimalInfeasible
                    )
                    | (SolverStatus::AlmostDualInfeasible, SolverStatus::AlmostDualInfeasible)
            );
            match st {
                SolverStatus::Solved => {
                    std::mem::swap(&mut self.solver, &mut fresh);
                    let out = self.solved(false);
                    std::mem::swap(&mut self.solver, &mut fresh);
                    return out;
                }
                SolverStatus::PrimalInfeasible => return RelaxOutcome::Infeasible,
                SolverStatus::DualInfeasible => return RelaxOutcome::Unbounded,
                _ if confirmed_almost || attempt == 1 => match st {
                    SolverStatus::AlmostSolved => {
                        std::mem::swap(&mut self.solver, &mut fresh);
                        let out = self.solved(true);
                        std::mem::swap(&mut self.solver, &mut fresh);
                        return out;
                    }
                    SolverStatus::AlmostPrimalInfeasible if confirmed_almost => return RelaxOutcome::Infeasible,
                    SolverStatus::AlmostDualInfeasible if confirmed_almost => return RelaxOutcome::Unbounded,
                    _ => {}
                },
                _ => {}
            }
            last = st;
        }
        RelaxOutcome::Failed(last)
    }

    /// The certified lower bound (clarabel's objective) at the solver's last iterate, the binary
    /// columns within `lo`/`hi`.
    fn certified(&mut self, lo: &[f64], hi: &[f64]) -> Option<f64> {
        for (k, &c) in self.bin_col.iter().enumerate() {
            if c != usize::MAX {
                (self.col_lo[c], self.col_hi[c]) = (lo[k], hi[k]);
            }
        }
        let d = ConicData {
            p: &self.p,
            q: &self.q,
            a: &self.a,
            b: &self.b,
            cones: &self.cones,
        };
        let sol = &self.solver.solution;
        // the bound holds at any point: the iterate, clamped into the box (it grows without bound
        // on an infeasible relaxation)
        let x: Vec<f64> = sol
            .x
            .iter()
            .zip(self.col_lo.iter().zip(&self.col_hi))
            .map(|(&v, (&l, &u))| if l <= u { v.clamp(l, u) } else { v })
            .collect();
        let v = lagrangian_bound(&d, &self.col_lo, &self.col_hi, &x, &sol.z, &mut self.work);
        v.is_finite().then_some(v)
    }

    fn solved(&self, reduced_accuracy: bool) -> RelaxOutcome {
        let sol = &self.solver.solution;
        let x: Vec<f64> = (0..self.n)
            .map(|j| {
                self.value[j].unwrap_or_else(|| {
                    let c = self.col_of[j];
                    self.shift[c] + sol.x[c]
                })
            })
            .collect();
        let mut bound = sol.obj_val.min(sol.obj_val_dual) + self.constant;
        if reduced_accuracy {
            // a reduced-accuracy bound is widened by its own duality gap
            bound -= (sol.obj_val - sol.obj_val_dual).abs();
        }
        RelaxOutcome::Solved { x, bound }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::miqp::problem::{MiqpProblem, ProblemBuilder};

    /// No refinement, equilibrated: the engine's default first attempt.
    pub(super) const PLAIN: FirstAttempt = FirstAttempt {
        refine: false,
        equilibrate: true,
    };

    pub(super) fn relax(p: &MiqpProblem) -> Relaxation {
        let bins = p.binaries();
        Relaxation::new(p, p.rows(), &bins, &[], 1e-9, false, 1e-6, PLAIN).unwrap()
    }

    #[test]
    fn node_updates_move_the_optimum() {
        // min (x - 0.3)^2 + y with y binary and x <= y: relaxation y = 0.3... ; fixing y changes it
        let mut b = ProblemBuilder::new(2);
        b.quadratic(0, 0, 2.0).linear(0, -0.6).constant(0.09).linear(1, 0.1);
        b.le(&[(0, 1.0), (1, -1.0)], 0.0);
        b.binary(1);
        let p = b.build().unwrap();
        let mut r = relax(&p);
        let RelaxOutcome::Solved { bound, x } = r.solve(&[0.0], &[0.0]) else {
            panic!()
        };
        let objective = p.objective(&x);
        // y = 0 -> x <= 0 -> (0 - 0.3)^2 = 0.09
        assert!((objective - 0.09).abs() < 1e-7, "{objective} {x:?}");
        assert!(bound <= objective + 1e-9);
        let RelaxOutcome::Solved { x, .. } = r.solve(&[1.0], &[1.0]) else {
            panic!()
        };
        let objective = p.objective(&x);
        assert!((objective - 0.1).abs() < 1e-7);
        assert_eq!(r.solves, 2);
    }

    #[test]
    fn early_stops_close_only_nodes_certified_above_the_cutoff() {
        // min (x - 2)^2 + (y - 1)^2  s.t.  x + y >= 1 + b, x, y in [0, 3], b binary: optimum 0 at b = 1
        let mut pb = ProblemBuilder::new(0);
        let x = pb.add_var("x", 0.0, 3.0);
        let y = pb.add_var("y", 0.0, 3.0);
        let b = pb.add_binary("b");
        pb.quadratic(x, x, 2.0)
            .linear(x, -4.0)
            .quadratic(y, y, 2.0)
            .linear(y, -2.0)
            .constant(5.0);
        pb.ge(&[(x, 1.0), (y, 1.0), (b, -1.0)], 1.0);
        let p = pb.build().unwrap();
        let mut r = relax(&p);
        // a cutoff above the optimum: solved to the end
        assert!(matches!(
            r.solve_below(&[0.0], &[1.0], Some(0.5)),
            RelaxOutcome::Solved { .. }
        ));
        // a cutoff below it: closed early, with a bound at least the cutoff and at most the optimum
        match r.solve_below(&[0.0], &[1.0], Some(-0.5)) {
            RelaxOutcome::AboveCutoff { bound } => assert!((-0.5..=1e-9).contains(&bound), "{bound}"),
            o => panic!("{o:?}"),
        }
        assert_eq!(r.early_stops, 1);
        // an infeasible node (x + y + b >= 8 over [0, 3]^2 x [0, 1]) with a cutoff: never reported solved
        let mut pb = ProblemBuilder::new(0);
        let x = pb.add_var("x", 0.0, 3.0);
        let y = pb.add_var("y", 0.0, 3.0);
        let b = pb.add_binary("b");
        pb.quadratic(x, x, 2.0)
            .linear(x, -4.0)
            .quadratic(y, y, 2.0)
            .constant(4.0);
        pb.ge(&[(x, 1.0), (y, 1.0), (b, 1.0)], 8.0);
        let p = pb.build().unwrap();
        let mut r = relax(&p);
        match r.solve_below(&[0.0], &[1.0], Some(10.0)) {
            RelaxOutcome::Infeasible => {}
            RelaxOutcome::AboveCutoff { bound } => assert!(bound >= 10.0, "{bound}"),
            o => panic!("{o:?}"),
        }
    }

    #[test]
    fn unbounded_is_reported() {
        let mut b = ProblemBuilder::new(1);
        b.linear(0, -1.0);
        let p = b.build().unwrap();
        let mut r = relax(&p);
        assert!(matches!(r.solve(&[], &[]), RelaxOutcome::Unbounded));
    }
}

//! Relaxations solved ahead on a second thread ([`Settings::threads`](super::Settings::threads) 2).
//!
//! While the search solves one relaxation, a helper thread solves the one it will most likely need
//! next, on its own clarabel solver built from the same data: at the root, the first binary warm
//! start's convex problem while the search solves the root relaxation; in the tree, the relaxation
//! of the open set's next node with the same pruning threshold while the search solves the node it
//! popped. When the search comes to that solve (with the threshold unchanged), it takes the helper's
//! outcome instead of solving it again; otherwise the outcome is thrown away (the node was pruned
//! first, a better incumbent changed the threshold, the node's children came before it, or the root
//! ended the search).
//!
//! Nothing else changes: the search pops, prunes, branches and counts in the same order, and a
//! relaxation's outcome depends only on its data, the bounds and the threshold (every clarabel solve
//! starts afresh, and the retries build fresh solvers), so the nodes, the incumbents and the result
//! are those of one thread; only the wall-clock time differs, and with it what a time limit cuts
//! off. `tests/miqp_threads.rs` checks this bit for bit.
//!
//! Each thread that runs searches has one helper thread, started by its first search with two threads
//! and kept for the next ones (none on a machine with one core: every solve is then the search's
//! own). A search that will solve its root relaxation beside a warm start's problem (binary warm
//! starts, no point) sends the helper its relaxation's data when it starts, so the helper builds its
//! solver while the search builds its own; any other search sends them with its first solve ahead
//! (most searches that start from a warm-start point end at the root, and then send nothing). A
//! search whose binaries are all fixed at the root is one convex solve and uses no helper. At most
//! one solve is ahead at a time. When the search ends, the helper's solve under way is aborted at
//! its next interior-point iteration ([`Relaxation::set_abort`]); the search does not wait for it.

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, OnceLock};

use super::node_prop::NodePropagator;
use super::problem::{LinearRow, MiqpProblem};
use super::relax::{FirstAttempt, RelaxOutcome, Relaxation};
use super::tree::Node;

/// The convex work of relaxation solves: solves (retries included), interior-point iterations and
/// early stops, as [`Relaxation`] counts them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Work {
    pub(crate) solves: u64,
    pub(crate) iterations: u64,
    pub(crate) early_stops: u64,
}

impl Work {
    fn of(r: &Relaxation) -> Self {
        Work {
            solves: r.solves,
            iterations: r.iterations,
            early_stops: r.early_stops,
        }
    }

    fn since(self, before: Work) -> Self {
        Work {
            solves: self.solves - before.solves,
            iterations: self.iterations - before.iterations,
            early_stops: self.early_stops - before.early_stops,
        }
    }

    fn add(&mut self, o: Work) {
        self.solves += o.solves;
        self.iterations += o.iterations;
        self.early_stops += o.early_stops;
    }
}

/// What a solve is for: a node as it was pushed (before propagation), or a warm start's binaries
/// (`bound` and `depth` at their maximum), with the threshold of the solve (bits, `None` for none).
#[derive(Clone, Debug, PartialEq)]
struct Key {
    lo: Vec<f64>,
    hi: Vec<f64>,
    bound: u64,
    depth: u32,
    cutoff: Option<u64>,
}

impl Key {
    fn node(node: &Node, cutoff: Option<f64>) -> Self {
        Key {
            lo: node.lo.clone(),
            hi: node.hi.clone(),
            bound: node.bound.to_bits(),
            depth: node.depth,
            cutoff: cutoff.map(f64::to_bits),
        }
    }

    fn fixed(fix: &[f64]) -> Self {
        Key {
            lo: fix.to_vec(),
            hi: fix.to_vec(),
            bound: u64::MAX,
            depth: u32::MAX,
            cutoff: None,
        }
    }
}

/// What the helper builds its relaxation from: the search's own data.
pub(crate) struct Setup<'a> {
    pub(crate) problem: &'a MiqpProblem,
    pub(crate) rows: &'a [LinearRow],
    pub(crate) bins: &'a [usize],
    pub(crate) fixed: &'a [Option<f64>],
    pub(crate) tol: f64,
    pub(crate) feas_tol: f64,
    pub(crate) first: FirstAttempt,
}

/// A new search's data (copied) with its abort flag.
struct Build {
    problem: MiqpProblem,
    rows: Vec<LinearRow>,
    bins: Vec<usize>,
    fixed: Vec<Option<f64>>,
    tol: f64,
    feas_tol: f64,
    first: FirstAttempt,
    abort: Arc<AtomicBool>,
}

/// A message to the helper: a new search, or a solve for the current one.
enum Msg {
    Build(Box<Build>),
    Solve {
        id: u64,
        lo: Vec<f64>,
        hi: Vec<f64>,
        cutoff: Option<f64>,
    },
}

struct Reply {
    id: u64,
    outcome: RelaxOutcome,
    work: Work,
}

/// The channels to a thread's helper.
struct Helper {
    tx: Sender<Msg>,
    rx: Receiver<Reply>,
}

/// Request ids, unique over all searches: a reply to an earlier search can never be taken for one of
/// the current search's.
static NEXT_ID: AtomicU64 = AtomicU64::new(0);

thread_local! {
    /// This thread's helper, between searches.
    static HELPER: RefCell<Option<Helper>> = const { RefCell::new(None) };
}

/// The search's side of the helper (see the module docs).
pub(crate) struct Speculator<'a> {
    /// The search's data until they are sent to the helper.
    setup: Option<Setup<'a>>,
    helper: Option<Helper>,
    abort: Arc<AtomicBool>,
    /// The solve ahead under way: its request id and key.
    pending: Option<(u64, Key)>,
    /// Outcomes solved ahead and not taken yet.
    done: Vec<(Key, RelaxOutcome, Work)>,
    /// The work of the outcomes taken.
    used: Work,
    hits: u64,
    misses: u64,
}

impl<'a> Speculator<'a> {
    /// A speculator for a search with `setup`'s data. With `eager` the data go to this thread's helper
    /// (started on first use) at once, so that it builds its relaxation while the search builds its
    /// own (for a search that will solve its root relaxation beside a warm start's problem);
    /// otherwise with the first solve ahead. Without a helper (none can be started, or the machine
    /// has one core) every solve is the search's own.
    pub(crate) fn start(setup: Setup<'a>, eager: bool) -> Self {
        let mut s = Speculator {
            setup: Some(setup),
            helper: None,
            abort: Arc::new(AtomicBool::new(false)),
            pending: None,
            done: Vec::new(),
            used: Work::default(),
            hits: 0,
            misses: 0,
        };
        if eager {
            s.connect();
        }
        s
    }

    /// Sends the search's data to this thread's helper (started on first use) unless they were sent.
    fn connect(&mut self) {
        let Some(setup) = self.setup.take() else { return };
        // on a machine with one core the helper would only take turns with the search
        let helper = if cores() >= 2 {
            HELPER.with(|h| h.borrow_mut().take()).or_else(spawn)
        } else {
            None
        };
        let msg = Msg::Build(Box::new(Build {
            problem: setup.problem.copy_without_rows(),
            rows: setup.rows.to_vec(),
            bins: setup.bins.to_vec(),
            fixed: setup.fixed.to_vec(),
            tol: setup.tol,
            feas_tol: setup.feas_tol,
            first: setup.first,
            abort: Arc::clone(&self.abort),
        }));
        self.helper = helper.filter(|h| h.tx.send(msg).is_ok());
    }

    /// The outcome of `node` (as popped, before propagation) solved ahead with threshold `cutoff`, if
    /// there is one; waits for it when it is the solve under way. Outcomes solved with another
    /// threshold are thrown away (the threshold only falls, so they can never be taken).
    pub(crate) fn take_node(&mut self, node: &Node, cutoff: Option<f64>) -> Option<RelaxOutcome> {
        self.take(Key::node(node, cutoff))
    }

    /// The outcome of the convex problem with the binaries fixed to `fix` (no threshold), if it was
    /// solved ahead ([`Speculator::fixed_ahead`]).
    pub(crate) fn take_fixed(&mut self, fix: &[f64]) -> Option<RelaxOutcome> {
        self.take(Key::fixed(fix))
    }

    fn take(&mut self, key: Key) -> Option<RelaxOutcome> {
        self.drain(false);
        if key.depth != u32::MAX {
            let before = self.done.len();
            self.done
                .retain(|(k, _, _)| k.cutoff == key.cutoff || k.depth == u32::MAX);
            self.misses += (before - self.done.len()) as u64;
        }
        if self.pending.as_ref().is_some_and(|(_, k)| *k == key) {
            self.drain(true);
        }
        let i = self.done.iter().position(|(k, _, _)| *k == key)?;
        let (_, outcome, work) = self.done.swap_remove(i);
        self.used.add(work);
        self.hits += 1;
        Some(outcome)
    }

    /// Starts solving `next` (the open set's next node, if any) ahead with threshold `cutoff`, unless
    /// a solve is under way, it was solved ahead already, it will be pruned by `prune_at` when popped,
    /// or `prop` proves it infeasible (the search then needs no solve either).
    pub(crate) fn node_ahead(
        &mut self,
        next: Option<&Node>,
        cutoff: Option<f64>,
        prune_at: Option<f64>,
        prop: Option<&NodePropagator>,
    ) {
        let Some(next) = next else { return };
        if prune_at.is_some_and(|c| next.bound >= c) {
            return;
        }
        let (mut lo, mut hi) = (next.lo.clone(), next.hi.clone());
        if prop.is_some_and(|p| !p.apply(&mut lo, &mut hi)) {
            return;
        }
        self.ahead(Key::node(next, cutoff), lo, hi, cutoff);
    }

    /// Starts solving the convex problem with the binaries fixed to `fix` ahead (a warm start's,
    /// while the search solves the root relaxation), unless a solve is under way.
    pub(crate) fn fixed_ahead(&mut self, fix: &[f64]) {
        self.ahead(Key::fixed(fix), fix.to_vec(), fix.to_vec(), None);
    }

    fn ahead(&mut self, key: Key, lo: Vec<f64>, hi: Vec<f64>, cutoff: Option<f64>) {
        self.drain(false);
        if self.pending.is_some() || self.done.iter().any(|(k, _, _)| *k == key) {
            return;
        }
        self.connect();
        let Some(h) = &self.helper else { return };
        let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
        if h.tx.send(Msg::Solve { id, lo, hi, cutoff }).is_ok() {
            self.pending = Some((id, key));
        } else {
            self.helper = None; // the helper is gone
        }
    }

    /// Ends the speculation: the work of the outcomes taken, how many were taken, and how many solves
    /// ahead were not.
    pub(crate) fn finish(mut self) -> (Work, u64, u64) {
        self.misses += self.done.len() as u64 + u64::from(self.pending.is_some());
        self.done.clear();
        self.pending = None;
        (self.used, self.hits, self.misses)
    }

    /// Moves the finished solves of this search into `done`; with `wait`, first waits for the one
    /// under way. Replies to earlier searches (aborted) are dropped.
    fn drain(&mut self, wait: bool) {
        let Some(h) = &self.helper else { return };
        let mut wait = wait && self.pending.is_some();
        loop {
            let reply = if wait { h.rx.recv().ok() } else { h.rx.try_recv().ok() };
            let Some(r) = reply else {
                if wait {
                    // the helper ended without answering: nothing is under way any more
                    self.pending = None;
                    self.helper = None;
                }
                return;
            };
            if let Some((id, key)) = self.pending.take() {
                if id == r.id {
                    self.done.push((key, r.outcome, r.work));
                    wait = false;
                    continue;
                }
                self.pending = Some((id, key));
            }
        }
    }
}

impl Drop for Speculator<'_> {
    fn drop(&mut self) {
        // the helper's solve under way stops at its next iteration; the search does not wait for it,
        // and the next search's replies are told from this one's by the abort flag (see `spawn`)
        self.abort.store(true, Ordering::Relaxed);
        if let Some(h) = self.helper.take() {
            HELPER.with(|slot| *slot.borrow_mut() = Some(h));
        }
    }
}

/// The machine's cores (as the operating system lets this process use them), read once.
fn cores() -> usize {
    static CORES: OnceLock<usize> = OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Starts a helper thread: for each `Build` it builds the relaxation, then solves each `Solve` on it
/// until the next `Build`; while the current search's abort flag is set it answers nothing (the
/// search has ended, its requests are dropped). `None` when the thread cannot be started.
fn spawn() -> Option<Helper> {
    let (tx, requests) = channel::<Msg>();
    let (replies, rx) = channel::<Reply>();
    let run = move || {
        let mut current: Option<(Relaxation, Arc<AtomicBool>)> = None;
        while let Ok(msg) = requests.recv() {
            match msg {
                Msg::Build(b) => {
                    let Build {
                        problem,
                        rows,
                        bins,
                        fixed,
                        tol,
                        feas_tol,
                        first,
                        abort,
                    } = *b;
                    current = Relaxation::new(&problem, &rows, &bins, &fixed, tol, false, feas_tol, first)
                        .ok()
                        .map(|mut r| {
                            r.set_abort(Arc::clone(&abort));
                            (r, abort)
                        });
                }
                Msg::Solve { id, lo, hi, cutoff } => {
                    let Some((relax, abort)) = current.as_mut() else {
                        continue;
                    };
                    if abort.load(Ordering::Relaxed) {
                        continue;
                    }
                    let before = Work::of(relax);
                    let outcome = relax.solve_below(&lo, &hi, cutoff);
                    if abort.load(Ordering::Relaxed) {
                        continue;
                    }
                    let work = Work::of(relax).since(before);
                    if replies.send(Reply { id, outcome, work }).is_err() {
                        return;
                    }
                }
            }
        }
    };
    std::thread::Builder::new()
        .name("miqp-helper".into())
        .spawn(run)
        .ok()
        .map(|_| Helper { tx, rx })
}

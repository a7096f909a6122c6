//! `Density::logp` allocates nothing per call (a counting global allocator). The sufficient-statistics
//! path and the per-chunk row kernels of the direct paths allocate exactly nothing; a full direct
//! evaluation goes through rayon's `join`, whose scheduler allocates now and then internally
//! (measured: about 3 times in 200 calls), which is checked as an amortised bound.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use pamkit::describe::ObjectDesc;
use pamkit::model::{compile, CompileOptions, Dual8, EvalPath, Monomials, Row, MAX_MONOMIALS};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn logp_allocates_nothing_per_call() {
    let object = ObjectDesc::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/objects/walker.yaml")).unwrap();
    let model = compile(&object, &CompileOptions::default()).unwrap();
    let rows: Vec<Row> = (0..50_000)
        .map(|i| {
            let t = i as f64 * 1e-3;
            Row::new(
                [t.sin(), t.cos(), 0.3 * t, 0.1, -0.2, 0.05],
                [3.0 * t.cos(), 1.0],
                [t.sin() + 0.2, t.cos() + 0.3],
                0.01,
                [0.11, -0.19, 0.06],
            )
        })
        .collect();
    for path in [EvalPath::Stats, EvalPath::Direct, EvalPath::DirectDynamics] {
        let d = model.density_from_rows(rows.clone(), path).unwrap();
        let x = vec![0.1; d.dim()];
        let mut g = vec![0.0; d.dim()];
        // warm up (the thread pool starts on first use)
        for _ in 0..30 {
            d.logp(&x, &mut g).unwrap();
        }
        let before = ALLOCS.load(Ordering::SeqCst);
        for _ in 0..200 {
            d.logp(&x, &mut g).unwrap();
        }
        let n = ALLOCS.load(Ordering::SeqCst) - before;
        match path {
            EvalPath::Stats => assert_eq!(n, 0, "{path:?}: {n} allocations in 200 calls"),
            _ => assert!(n <= 10, "{path:?}: {n} allocations in 200 calls"),
        }
    }
    // the row kernels themselves, outside rayon: exactly nothing
    let fam = model.family();
    let mut mono = Monomials::default();
    let theta = [6.0, 0.8, 0.0, 0.0, 5.0, 30.0, 0.0];
    fam.monomials(&theta, &mut mono);
    let psi: [f64; MAX_MONOMIALS] = mono.psi;
    let th: Vec<Dual8> = theta.iter().enumerate().map(|(j, &t)| Dual8::var(t, j)).collect();
    let before = ALLOCS.load(Ordering::SeqCst);
    let mut sink = 0.0;
    for _ in 0..20 {
        sink += fam.design_sums(&rows, &psi).ssr[0];
        sink += fam.dynamics_sums(&rows, &th).ssr[1];
        fam.monomials(&theta, &mut mono);
    }
    let n = ALLOCS.load(Ordering::SeqCst) - before;
    assert!(sink.is_finite());
    assert_eq!(n, 0, "row kernels: {n} allocations");
}

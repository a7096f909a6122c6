//! Benchmark of the log-density paths (`pamkit bench model`): precompute time (prepared trials to a
//! ready density: row extraction, plus the statistics for the `Stats` path) and log-density plus
//! gradient time, medians of several runs, on prefixes of one simulated data set.

use std::time::Instant;

use super::{CompiledModel, EvalPath, Result};
use crate::data::PreparedTrial;

/// One measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchRow {
    /// Transitions in the data.
    pub rows: usize,
    /// Path measured.
    pub path: EvalPath,
    /// Median precompute time (ms).
    pub precompute_ms: f64,
    /// Median wall time of one log-density + gradient evaluation (microseconds).
    pub eval_us: f64,
    /// Process CPU time (all threads) per evaluation over all runs (microseconds), from
    /// `/proc/self/stat` (10 ms ticks); `None` where unavailable. On a loaded machine this shows
    /// the work done, which wall time hides behind waiting for a core.
    pub eval_cpu_us: Option<f64>,
}

/// CPU time (user + system, all threads) of this process so far, in seconds (Linux only).
pub fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // fields after the command name in parentheses; utime and stime are fields 14 and 15
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The first `n` transitions of `trials` (whole trials, the last one cut).
pub fn prefix(trials: &[PreparedTrial], n: usize) -> Vec<PreparedTrial> {
    let mut out = Vec::new();
    let mut left = n;
    for t in trials {
        if left == 0 {
            break;
        }
        let take = t.transitions().min(left);
        let k = take + 1;
        out.push(PreparedTrial {
            trial: t.trial,
            time: t.time[..k].to_vec(),
            state: t.state[..k].to_vec(),
            force: t.force[..k].to_vec(),
            grasp: t.grasp[..k].to_vec(),
        });
        left -= take;
    }
    out
}

/// Measure `paths` at each size in `sizes` (transitions), `runs` runs each, at unconstrained `x`.
pub fn bench_model(
    model: &CompiledModel,
    trials: &[PreparedTrial],
    sizes: &[usize],
    paths: &[EvalPath],
    runs: usize,
    x: &[f64],
) -> Result<Vec<BenchRow>> {
    let runs = runs.max(1);
    let mut out = Vec::new();
    for &n in sizes {
        let data = prefix(trials, n);
        let rows: usize = data.iter().map(|t| t.transitions()).sum();
        for &path in paths {
            let mut pre = Vec::with_capacity(runs);
            let mut density = None;
            for _ in 0..runs {
                let t0 = Instant::now();
                let d = model.density_with(&data, path)?;
                pre.push(t0.elapsed().as_secs_f64() * 1e3);
                density = Some(d);
            }
            let Some(d) = density else { continue };
            let mut grad = vec![0.0; d.dim()];
            // batch enough evaluations for the timer: ~100 ms per run
            let t0 = Instant::now();
            d.logp(x, &mut grad)?;
            let one = t0.elapsed().as_secs_f64();
            let reps = ((0.1 / one.max(1e-9)) as usize).clamp(1, 1_000_000);
            let mut ev = Vec::with_capacity(runs);
            let mut sink = 0.0;
            let cpu0 = process_cpu_seconds();
            for _ in 0..runs {
                let t0 = Instant::now();
                for _ in 0..reps {
                    sink += d.logp(x, &mut grad)?;
                }
                ev.push(t0.elapsed().as_secs_f64() * 1e6 / reps as f64);
            }
            let cpu = match (cpu0, process_cpu_seconds()) {
                (Some(a), Some(b)) => Some((b - a) * 1e6 / (runs * reps) as f64),
                _ => None,
            };
            std::hint::black_box(sink);
            out.push(BenchRow {
                rows,
                path: d.path(),
                precompute_ms: median(pre),
                eval_us: median(ev),
                eval_cpu_us: cpu,
            });
        }
    }
    Ok(out)
}

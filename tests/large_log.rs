//! A paper-sized trial log (280,000 rows) survives write -> read -> prepare. The times are printed
//! for information only: speed is claimed in BENCHMARKS.md from benchmarks, never asserted in a test.

use std::path::Path;

use pamkit::data::{Trial, TrialLog};

#[test]
fn a_280000_row_log_round_trips_and_prepares() {
    let real = TrialLog::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("data/walker_train.csv")).unwrap();
    let mut trials = Vec::new();
    while trials.iter().map(Trial::len).sum::<usize>() < 280_000 {
        for t in &real.trials {
            let mut t = t.clone();
            t.index = trials.len();
            trials.push(t);
        }
    }
    let log = TrialLog { trials };
    let start = std::time::Instant::now();
    let text = log.to_csv_string().unwrap();
    let write_secs = start.elapsed().as_secs_f64();
    // Best of three, so a busy machine does not decide the result.
    let mut best = f64::INFINITY;
    let mut cpu = f64::INFINITY;
    for _ in 0..3 {
        let cpu0 = process_cpu_seconds();
        let start = std::time::Instant::now();
        let back = TrialLog::from_str(&text, "big.csv").unwrap();
        best = best.min(start.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (cpu0, process_cpu_seconds()) {
            cpu = cpu.min(b - a);
        }
        assert_eq!(back, log);
    }
    let rows = log.rows();
    println!(
        "read {rows} rows ({:.1} MB) in {best:.3} s wall ({cpu:.2} s CPU, all threads): {:.0} rows/s",
        text.len() as f64 / 1e6,
        rows as f64 / best
    );
    println!(
        "wrote them in {write_secs:.3} s: {:.0} rows/s",
        rows as f64 / write_secs
    );
    let start = std::time::Instant::now();
    let prepared = log.prepare(&pamkit::data::PrepareOptions::authors()).unwrap();
    println!(
        "prepared them (authors' low-pass) in {:.3} s",
        start.elapsed().as_secs_f64()
    );
    assert_eq!(prepared.iter().map(|p| p.len()).sum::<usize>(), rows);
}

/// User plus system CPU time of this process (Linux `/proc/self/stat`, 100 ticks per second), to tell a
/// slow reader from a busy machine.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

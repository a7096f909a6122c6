//! R-hat and ESS against ArviZ on fixed draws (`tests/data/diagnostics/`, made by
//! `make_reference.py` beside them).

use pamkit::learn::diagnostics::{ess_bulk, ess_tail, rhat};

fn read(path: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap()
}

#[test]
fn matches_arviz() {
    let draws = read("tests/data/diagnostics/draws.csv");
    let mut lines = draws.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let nvar = header.len() - 2;
    // values[var][chain] = draws
    let mut values: Vec<Vec<Vec<f64>>> = vec![Vec::new(); nvar];
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let chain: usize = f[0].parse().unwrap();
        for v in 0..nvar {
            if values[v].len() <= chain {
                values[v].resize(chain + 1, Vec::new());
            }
            values[v][chain].push(f[v + 2].parse().unwrap());
        }
    }
    let reference = read("tests/data/diagnostics/reference.csv");
    let mut checked = 0;
    for line in reference
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("variable"))
    {
        let f: Vec<&str> = line.split(',').collect();
        let v = header.iter().position(|h| *h == f[0]).unwrap() - 2;
        let chains: Vec<&[f64]> = values[v].iter().map(|c| c.as_slice()).collect();
        let (want_r, want_b, want_t): (f64, f64, f64) =
            (f[1].parse().unwrap(), f[2].parse().unwrap(), f[3].parse().unwrap());
        let (r, b, t) = (rhat(&chains), ess_bulk(&chains), ess_tail(&chains));
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
        assert!(close(r, want_r), "{}: rhat {r} vs arviz {want_r}", f[0]);
        assert!(close(b, want_b), "{}: ess_bulk {b} vs arviz {want_b}", f[0]);
        assert!(close(t, want_t), "{}: ess_tail {t} vs arviz {want_t}", f[0]);
        checked += 1;
    }
    assert_eq!(checked, nvar);
}

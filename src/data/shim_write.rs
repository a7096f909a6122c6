//! SHIM (model branch only): a minimal trial-log CSV writer and reader so `simulate-trials` can
//! write logs and its tests can read them back before the real `TrialLog::write` / `TrialLog::read`
//! (data branch) is merged. Drop this file at merge and call the real methods instead.

use std::io::{BufRead, BufWriter, Write};
use std::path::Path;

use super::{LogRow, Trial, TrialLog, COLUMNS};

/// Write `log` as CSV with the columns of [`COLUMNS`] (values in shortest round-trip form).
pub fn write_log(log: &TrialLog, path: impl AsRef<Path>) -> std::io::Result<()> {
    let mut w = BufWriter::new(std::fs::File::create(path)?);
    writeln!(w, "{}", COLUMNS.join(","))?;
    for t in &log.trials {
        for r in &t.rows {
            write!(w, "{},{}", t.index, r.time)?;
            for v in r.robot.iter().chain(&r.object) {
                write!(w, ",{v}")?;
            }
            writeln!(w, ",{}", r.force)?;
        }
    }
    w.flush()
}

/// Read a CSV written by [`write_log`] (strict: the exact columns, numbers only).
pub fn read_log(path: impl AsRef<Path>) -> std::io::Result<TrialLog> {
    let path = path.as_ref();
    let bad = |line: usize, msg: String| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("{}:{line}: {msg}", path.display()),
        )
    };
    let file = std::io::BufReader::new(std::fs::File::open(path)?);
    let mut log = TrialLog::default();
    for (i, line) in file.lines().enumerate() {
        let line = line?;
        if i == 0 {
            if line.trim() != COLUMNS.join(",") {
                return Err(bad(1, format!("header is not {}", COLUMNS.join(","))));
            }
            continue;
        }
        let vals: Vec<f64> = line
            .split(',')
            .map(|f| f.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| bad(i + 1, e.to_string()))?;
        if vals.len() != COLUMNS.len() || vals.iter().any(|v| !v.is_finite()) {
            return Err(bad(i + 1, format!("expected {} finite numbers", COLUMNS.len())));
        }
        let index = vals[0] as usize;
        let row = LogRow {
            time: vals[1],
            robot: vals[2..8].try_into().expect("6 values"),
            object: vals[8..14].try_into().expect("6 values"),
            force: vals[14],
        };
        match log.trials.last_mut() {
            Some(t) if t.index == index => t.rows.push(row),
            _ => log.trials.push(Trial { index, rows: vec![row] }),
        }
    }
    Ok(log)
}

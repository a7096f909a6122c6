//! The trial-log CSV: one row per sample with the columns of `FORMATS.md`, grouped by `trial`.
//!
//! Reading accepts `\n` or `\r\n` line ends, a UTF-8 byte-order mark, blank lines, spaces around fields
//! and columns beyond [`COLUMNS`] (ignored, in any position). It rejects, naming the file, line and
//! column: an empty file, a header without rows, missing or repeated columns, rows with the wrong number
//! of fields, values that are not numbers or not finite, a `trial` that is not a non-negative integer,
//! time not strictly increasing within a trial and a trial whose rows are not contiguous.
//!
//! Writing is atomic (temporary file, fsync, rename) and exact (shortest round-trip floats).
//!
//! This file holds the types, the read and write entry points of [`TrialLog`] and the writer; the
//! parser is in the child module `parse`.

use std::io::{BufWriter, Read, Write};
use std::path::Path;

use super::error::{LogError, Result};

mod parse;

use parse::parse;

/// The columns of a trial log, in order.
pub const COLUMNS: [&str; 15] = [
    "trial",
    "time",
    "robot_x",
    "robot_y",
    "robot_phi",
    "robot_xdot",
    "robot_ydot",
    "robot_phidot",
    "object_x",
    "object_y",
    "object_phi",
    "object_xdot",
    "object_ydot",
    "object_phidot",
    "force",
];

/// One sample of a trial (the columns after `trial`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LogRow {
    /// Time (s).
    pub time: f64,
    /// Robot pose and velocity `(x, y, phi, xdot, ydot, phidot)`, world frame.
    pub robot: [f64; 6],
    /// Object pose and velocity `(x, y, phi, xdot, ydot, phidot)`, world frame.
    pub object: [f64; 6],
    /// Load-cell reading along the robot heading (sensor units; positive pulls).
    pub force: f64,
}

/// One trial: consecutive rows with the same `trial` index.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trial {
    /// The `trial` column's value.
    pub index: usize,
    /// Rows in time order.
    pub rows: Vec<LogRow>,
}

/// A whole log.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrialLog {
    /// Trials in file order.
    pub trials: Vec<Trial>,
}

/// The whole file's bytes; an I/O error names the file.
fn read_file(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| LogError::Io {
        file: path.to_path_buf(),
        action: "cannot read the file",
        source,
    })
}

impl TrialLog {
    /// Total number of rows.
    pub fn rows(&self) -> usize {
        self.trials.iter().map(|t| t.rows.len()).sum()
    }
}

impl Trial {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether the trial has no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Time from the first row to the last (s); 0 for fewer than two rows.
    pub fn duration(&self) -> f64 {
        match (self.rows.first(), self.rows.last()) {
            (Some(a), Some(b)) => b.time - a.time,
            _ => 0.0,
        }
    }

    /// The time steps `t[i+1] - t[i]` (one fewer than the rows).
    pub fn dts(&self) -> Vec<f64> {
        self.rows.windows(2).map(|w| w[1].time - w[0].time).collect()
    }

    /// The median time step (s), `None` for fewer than two rows. For an even number of steps, the mean
    /// of the two middle ones (as `numpy.median`).
    pub fn median_dt(&self) -> Option<f64> {
        let mut d = self.dts();
        if d.is_empty() {
            return None;
        }
        d.sort_by(f64::total_cmp);
        let n = d.len();
        Some(if n % 2 == 1 {
            d[n / 2]
        } else {
            0.5 * (d[n / 2 - 1] + d[n / 2])
        })
    }
}

impl TrialLog {
    /// Read a trial log from a CSV file. Errors name the file, the line and the column.
    pub fn read(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        parse(&read_file(path)?, path)
    }

    /// [`TrialLog::read`], also running `with` on the file's bytes while they are parsed (in parallel),
    /// so that for example a checksum of exactly the bytes learned from costs no second read.
    ///
    /// ```
    /// use pamkit::data::{TrialLog, COLUMNS};
    ///
    /// let dir = tempfile::tempdir().unwrap();
    /// let path = dir.path().join("log.csv");
    /// std::fs::write(&path, format!("{}\n0,0.5,0,0,0,0,0,0,1,2,0.5,0,0,0,-3.5\n", COLUMNS.join(","))).unwrap();
    /// let (log, bytes) = TrialLog::read_with(&path, |b| b.len()).unwrap();
    /// assert_eq!(log.rows(), 1);
    /// assert_eq!(bytes, std::fs::metadata(&path).unwrap().len() as usize);
    /// ```
    pub fn read_with<T: Send>(path: impl AsRef<Path>, with: impl FnOnce(&[u8]) -> T + Send) -> Result<(Self, T)> {
        let path = path.as_ref();
        let bytes = read_file(path)?;
        let (log, extra) = rayon::join(|| parse(&bytes, path), || with(&bytes));
        Ok((log?, extra))
    }

    /// Read a trial log from any reader; `source` names it in errors.
    pub fn from_reader<R: Read>(mut reader: R, source: impl AsRef<Path>) -> Result<Self> {
        let source = source.as_ref();
        let mut bytes = Vec::new();
        reader.read_to_end(&mut bytes).map_err(|e| LogError::Io {
            file: source.to_path_buf(),
            action: "cannot read",
            source: e,
        })?;
        parse(&bytes, source)
    }

    /// Parse a trial log from CSV text; `source` names it in errors (a path, or something like `<stdin>`).
    ///
    /// The header must hold every name of [`COLUMNS`] (in any order; further columns are ignored).
    /// Rows with the same `trial` index must be contiguous and their `time` strictly increasing.
    ///
    /// ```
    /// use pamkit::data::{TrialLog, COLUMNS};
    ///
    /// let text = format!(
    ///     "{}\n0,0.0,0,0,0,0,0,0,1,2,0.5,0,0,0,-3.5\n0,0.1,0,0,0,0,0,0,1,2,0.5,0,0,0,-4\n1,7.0,0,0,0,0,0,0,1,2,0.5,0,0,0,2\n",
    ///     COLUMNS.join(",")
    /// );
    /// let log = TrialLog::from_str(&text, "example.csv").unwrap();
    /// assert_eq!(log.trials.len(), 2);
    /// assert_eq!(log.trials[0].rows[1].force, -4.0);
    /// assert_eq!(log.trials[1].index, 1);
    ///
    /// let bad = text.replace("0,0.1,", "0,-0.1,");
    /// let err = TrialLog::from_str(&bad, "example.csv").unwrap_err();
    /// assert_eq!(err.line(), Some(3));
    /// assert_eq!(err.column(), Some("time"));
    /// ```
    pub fn from_str(text: &str, source: impl AsRef<Path>) -> Result<Self> {
        parse(text.as_bytes(), source.as_ref())
    }

    /// Write the log as CSV, atomically: the text goes to a temporary file in the same directory, which is
    /// flushed to disk and then renamed over `path`. On any error (including a value that cannot be
    /// written, found midway) `path` keeps its previous content and no temporary file is left behind.
    ///
    /// The header is exactly [`COLUMNS`]; floats are written in Rust's shortest round-trip form, so
    /// [`TrialLog::read`] gives back bit-identical values.
    pub fn write(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        atomic_write(path, |mut w| self.serialize(&mut w, path))
    }

    /// Write the log as CSV to any writer (not atomic); `name` names the destination in errors.
    /// Validates while writing: no empty trial, no repeated trial index, finite values, increasing time.
    pub fn write_to<W: Write>(&self, writer: W, name: impl AsRef<Path>) -> Result<()> {
        let name = name.as_ref();
        let mut w = BufWriter::new(writer);
        self.serialize(&mut w, name)?;
        w.flush().map_err(|source| LogError::Io {
            file: name.to_path_buf(),
            action: "cannot write",
            source,
        })
    }

    /// The CSV text of the log (as [`TrialLog::write`] would write it).
    pub fn to_csv_string(&self) -> Result<String> {
        let mut out = Vec::with_capacity(self.rows() * 200 + 200);
        self.serialize(&mut out, Path::new("<string>"))?;
        // Only ASCII is written, so this never needs the lossy path.
        Ok(String::from_utf8(out).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned()))
    }

    /// Add one finished trial to the log file at `path`, creating the file when it does not exist. The
    /// whole file is rewritten atomically, so an interrupted session keeps every trial finished before the
    /// interruption and a crash during the append leaves the previous file intact. Fails (file unchanged)
    /// when the file holds a trial with the same index or cannot be read.
    ///
    /// There is no file lock: one writer per log file (two processes appending at once may lose a trial).
    pub fn append_trial(path: impl AsRef<Path>, trial: &Trial) -> Result<()> {
        let path = path.as_ref();
        let mut log = if path.exists() {
            Self::read(path)?
        } else {
            Self::default()
        };
        log.trials.push(trial.clone());
        log.write(path)
    }

    /// The trial with this index.
    pub fn trial(&self, index: usize) -> Option<&Trial> {
        self.trials.iter().find(|t| t.index == index)
    }

    /// The trial indices in file order.
    pub fn indices(&self) -> Vec<usize> {
        self.trials.iter().map(|t| t.index).collect()
    }

    /// A log of the trials whose index is in `indices` (in this log's order; unknown indices are ignored).
    pub fn select(&self, indices: &[usize]) -> TrialLog {
        TrialLog {
            trials: self
                .trials
                .iter()
                .filter(|t| indices.contains(&t.index))
                .cloned()
                .collect(),
        }
    }

    /// Split into `(kept, held_out)`: the trials whose index is not in `held_out`, and those that are.
    pub fn split(&self, held_out: &[usize]) -> (TrialLog, TrialLog) {
        let (out, keep): (Vec<_>, Vec<_>) = self.trials.iter().cloned().partition(|t| held_out.contains(&t.index));
        (TrialLog { trials: keep }, TrialLog { trials: out })
    }

    fn serialize<W: Write>(&self, w: &mut W, file: &Path) -> Result<()> {
        let io = |source| LogError::Io {
            file: file.to_path_buf(),
            action: "cannot write",
            source,
        };
        writeln!(w, "{}", COLUMNS.join(",")).map_err(io)?;
        // Each trial is formatted (and its rows checked) on its own, in parallel for large logs; the
        // texts are then written in order, so the first fault in file order is reported, after the
        // trials before it have been written.
        let mut first_lines = Vec::with_capacity(self.trials.len());
        let mut line = 2usize;
        for t in &self.trials {
            first_lines.push(line);
            line += t.rows.len();
        }
        let format = |(t, &first): (&Trial, &usize)| format_trial(t, first, file);
        let texts: Vec<Result<String>> = if self.rows() >= PARALLEL_WRITE_FROM {
            use rayon::prelude::*;
            self.trials.par_iter().zip(first_lines.par_iter()).map(format).collect()
        } else {
            self.trials.iter().zip(first_lines.iter()).map(format).collect()
        };
        for (k, (trial, text)) in self.trials.iter().zip(texts).enumerate() {
            if let Some(j) = self.trials[..k].iter().position(|t| t.index == trial.index) {
                return Err(LogError::TrialReappears {
                    file: file.to_path_buf(),
                    line: first_lines[k],
                    trial: trial.index,
                    first_line: first_lines[j],
                });
            }
            w.write_all(text?.as_bytes()).map_err(io)?;
        }
        Ok(())
    }
}

/// Logs with at least this many rows are formatted in parallel.
const PARALLEL_WRITE_FROM: usize = 20_000;

/// The CSV lines of one trial whose first row goes on line `first_line`; fails on an empty trial, a
/// non-finite value or time not increasing.
fn format_trial(trial: &Trial, first_line: usize, file: &Path) -> Result<String> {
    use std::fmt::Write as _;
    if trial.rows.is_empty() {
        return Err(LogError::EmptyTrial {
            file: file.to_path_buf(),
            line: first_line,
            trial: trial.index,
        });
    }
    let mut out = String::with_capacity(trial.rows.len() * 280);
    let mut previous: Option<f64> = None;
    for (k, row) in trial.rows.iter().enumerate() {
        let line = first_line + k;
        let values = row_values(row);
        if let Some(c) = values.iter().position(|v| !v.is_finite()) {
            return Err(LogError::NonFiniteWrite {
                file: file.to_path_buf(),
                line,
                trial: trial.index,
                column: COLUMNS[c + 1],
                value: values[c],
            });
        }
        if let Some(p) = previous {
            if row.time <= p {
                return Err(LogError::TimeNotIncreasing {
                    file: file.to_path_buf(),
                    line,
                    trial: trial.index,
                    previous: p,
                    time: row.time,
                });
            }
        }
        previous = Some(row.time);
        // Writing to a String cannot fail.
        let _ = write!(out, "{}", trial.index);
        for v in values {
            let _ = write!(out, ",{v:?}");
        }
        out.push('\n');
    }
    Ok(out)
}

impl std::str::FromStr for TrialLog {
    type Err = LogError;

    /// Parse CSV text; errors name the source `<string>`.
    fn from_str(text: &str) -> Result<Self> {
        parse(text.as_bytes(), Path::new("<string>"))
    }
}

/// The 14 values of a row after `trial`, in [`COLUMNS`] order.
fn row_values(row: &LogRow) -> [f64; 14] {
    let mut v = [0.0; 14];
    v[0] = row.time;
    v[1..7].copy_from_slice(&row.robot);
    v[7..13].copy_from_slice(&row.object);
    v[13] = row.force;
    v
}

/// Write through `fill` atomically (see [`crate::atomic`]).
fn atomic_write(path: &Path, fill: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    crate::atomic::write_with(path, fill, |action, source| LogError::Io {
        file: path.to_path_buf(),
        action,
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_dt_and_duration_follow_numpy() {
        let rows = |ts: &[f64]| Trial {
            index: 0,
            rows: ts
                .iter()
                .map(|&time| LogRow {
                    time,
                    ..LogRow::default()
                })
                .collect(),
        };
        assert_eq!(rows(&[0.0, 0.1, 0.5, 0.6]).median_dt(), Some(0.1));
        // Even number of steps: mean of the middle two (0.2 and 0.4).
        let m = rows(&[0.0, 0.2, 0.6, 1.6, 1.7]).median_dt().unwrap();
        assert!((m - 0.3).abs() < 1e-15, "{m}");
        assert_eq!(rows(&[1.0]).median_dt(), None);
        assert_eq!(rows(&[1.0]).duration(), 0.0);
        assert_eq!(rows(&[1.0, 3.5]).duration(), 2.5);
    }

    #[test]
    fn parallel_and_sequential_writing_report_the_first_fault_in_file_order() {
        let trial = |index: usize, n: usize| Trial {
            index,
            rows: (0..n)
                .map(|i| LogRow {
                    time: i as f64,
                    force: index as f64,
                    ..LogRow::default()
                })
                .collect(),
        };
        for n in [10, 3_000] {
            // 10 trials of n rows: 100 rows (sequential) or 30,000 (parallel).
            let good = TrialLog {
                trials: (0..10).map(|k| trial(k, n)).collect(),
            };
            let text = good.to_csv_string().unwrap();
            assert_eq!(TrialLog::from_str(&text, "x").unwrap(), good);
            let mut bad = good.clone();
            bad.trials[4].rows[2].robot[3] = f64::INFINITY;
            bad.trials[7].index = 1;
            bad.trials[8].rows.clear();
            let e = bad.to_csv_string().unwrap_err();
            assert!(
                matches!(
                    e,
                    LogError::NonFiniteWrite {
                        trial: 4,
                        column: "robot_xdot",
                        ..
                    }
                ),
                "{e}"
            );
            assert_eq!(e.line(), Some(2 + 4 * n + 2));
            bad.trials[4] = trial(4, n);
            let e = bad.to_csv_string().unwrap_err();
            assert!(
                matches!(e, LogError::TrialReappears { trial: 1, first_line, .. } if first_line == 2 + n),
                "{e}"
            );
            assert_eq!(e.line(), Some(2 + 7 * n));
            bad.trials[7].index = 7;
            let e = bad.to_csv_string().unwrap_err();
            assert!(matches!(e, LogError::EmptyTrial { trial: 8, .. }), "{e}");
            assert_eq!(e.line(), Some(2 + 8 * n));
        }
    }
}

//! The trial-log CSV: one row per sample with the columns of `FORMATS.md`, grouped by `trial`.
//!
//! Reading accepts `\n` or `\r\n` line ends, a UTF-8 byte-order mark, blank lines, spaces around fields
//! and columns beyond [`COLUMNS`] (ignored, in any position). It rejects, naming the file, line and
//! column: an empty file, a header without rows, missing or repeated columns, rows with the wrong number
//! of fields, values that are not numbers or not finite, a `trial` that is not a non-negative integer,
//! time not strictly increasing within a trial and a trial whose rows are not contiguous.
//!
//! Writing is atomic (temporary file, fsync, rename) and exact (shortest round-trip floats).

use std::io::{BufWriter, Read, Write};
use std::path::Path;

use super::error::{LogError, Result};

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

/// Text of a bad value for an error message: at most 40 characters.
fn excerpt(s: &str) -> String {
    let s = s.trim();
    match s.char_indices().nth(40) {
        Some((i, _)) => format!("{}...", &s[..i]),
        None => s.to_string(),
    }
}

/// Bodies at least this long (bytes) are parsed in parallel chunks.
const PARALLEL_FROM: usize = 1 << 20;

fn parse(bytes: &[u8], file: &Path) -> Result<TrialLog> {
    let chunks = if bytes.len() >= PARALLEL_FROM {
        4 * rayon::current_num_threads()
    } else {
        1
    };
    parse_chunked(bytes, file, chunks)
}

/// The header's layout: where each of [`COLUMNS`] sits, and how many fields a row must have.
struct Layout<'a> {
    names: Vec<&'a str>,
    pos: [usize; 15],
}

/// A run of contiguous rows of one trial inside a chunk.
struct Segment {
    first_line: usize,
    index: usize,
    rows: Vec<LogRow>,
}

/// What one chunk of the body parses to: its segments up to the first error, and that error.
struct ChunkResult {
    segments: Vec<Segment>,
    error: Option<LogError>,
}

/// Parse with the body split into about `chunks` pieces at line ends (parsed in parallel), then joined
/// in order; the result, and the first error in file order, do not depend on `chunks`.
fn parse_chunked(bytes: &[u8], file: &Path, chunks: usize) -> Result<TrialLog> {
    let file_buf = || file.to_path_buf();
    let text = match std::str::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
            return Err(LogError::NotUtf8 { file: file_buf(), line });
        }
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);

    // Header: the first non-blank line.
    let mut line_no = 0usize;
    let mut rest = text;
    let header = loop {
        if rest.is_empty() && line_no > 0 {
            return Err(LogError::EmptyFile { file: file_buf() });
        }
        line_no += 1;
        let (l, tail) = match rest.find('\n') {
            Some(i) => (&rest[..i], &rest[i + 1..]),
            None => (rest, ""),
        };
        let l = l.strip_suffix('\r').unwrap_or(l);
        let at_end = tail.is_empty() && !rest.contains('\n');
        rest = tail;
        if !l.trim().is_empty() {
            break l;
        }
        if at_end {
            return Err(LogError::EmptyFile { file: file_buf() });
        }
    };
    let header_line = line_no;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut pos = [0usize; 15];
    let mut missing = Vec::new();
    for (k, col) in COLUMNS.iter().enumerate() {
        let mut found = names.iter().enumerate().filter(|(_, n)| *n == col).map(|(i, _)| i);
        match (found.next(), found.next()) {
            (Some(first), None) => pos[k] = first,
            (Some(first), Some(second)) => {
                return Err(LogError::DuplicateColumn {
                    file: file_buf(),
                    line: header_line,
                    column: col.to_string(),
                    first: first + 1,
                    second: second + 1,
                })
            }
            (None, _) => missing.push(col.to_string()),
        }
    }
    if !missing.is_empty() {
        let hint = [';', '\t', '|']
            .iter()
            .find(|&&c| names.len() == 1 && header.contains(c))
            .map(|c| format!(" (the header looks separated by {c:?}; fields must be separated by commas)"))
            .unwrap_or_default();
        return Err(LogError::MissingColumns {
            file: file_buf(),
            line: header_line,
            missing,
            hint,
        });
    }
    let layout = Layout { names, pos };

    // Split the body at line ends into pieces, each with the number of its first line.
    let body = rest;
    let target = (body.len() / chunks.max(1)).max(1);
    let mut ranges: Vec<(usize, usize)> = Vec::with_capacity(chunks.max(1));
    let mut from = 0;
    while from < body.len() {
        let mut to = (from + target).min(body.len());
        if to < body.len() {
            to = body.as_bytes()[to..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(body.len(), |i| to + i + 1);
        }
        ranges.push((from, to));
        from = to;
    }
    // Line ends of each piece give each piece its first line number (a vectorised count: a few ms for
    // 70 MB, so not worth a parallel phase of its own, which costs more on a busy machine).
    let mut pieces: Vec<(usize, &str)> = Vec::with_capacity(ranges.len());
    let mut first_line = header_line + 1;
    for &(a, b) in &ranges {
        pieces.push((first_line, &body[a..b]));
        first_line += count_newlines(&body.as_bytes()[a..b]);
    }
    let last_line = if body.is_empty() {
        header_line
    } else {
        first_line - usize::from(body.ends_with('\n'))
    };

    let results: Vec<ChunkResult> = if pieces.len() > 1 {
        use rayon::prelude::*;
        pieces
            .par_iter()
            .map(|&(n, piece)| parse_piece(piece, n, &layout, file))
            .collect()
    } else {
        pieces
            .iter()
            .map(|&(n, piece)| parse_piece(piece, n, &layout, file))
            .collect()
    };

    // Join in order: segments continuing the previous trial are appended (after the time check across
    // the boundary); a segment starting a trial seen before is an error.
    let mut trials: Vec<Trial> = Vec::new();
    let mut first_lines: Vec<usize> = Vec::new();
    for result in results {
        for seg in result.segments {
            match trials.last_mut() {
                Some(t) if t.index == seg.index => {
                    let previous = t.rows.last().map_or(f64::NEG_INFINITY, |r| r.time);
                    let time = seg.rows[0].time;
                    if time <= previous {
                        return Err(LogError::TimeNotIncreasing {
                            file: file_buf(),
                            line: seg.first_line,
                            trial: seg.index,
                            previous,
                            time,
                        });
                    }
                    t.rows.extend(seg.rows);
                }
                _ => {
                    if let Some(k) = trials.iter().position(|t| t.index == seg.index) {
                        return Err(LogError::TrialReappears {
                            file: file_buf(),
                            line: seg.first_line,
                            trial: seg.index,
                            first_line: first_lines[k],
                        });
                    }
                    first_lines.push(seg.first_line);
                    trials.push(Trial {
                        index: seg.index,
                        rows: seg.rows,
                    });
                }
            }
        }
        if let Some(e) = result.error {
            return Err(e);
        }
    }
    if trials.is_empty() {
        return Err(LogError::NoRows {
            file: file_buf(),
            line: last_line.max(header_line),
        });
    }
    Ok(TrialLog { trials })
}

/// The number of `\n` bytes in `bytes`, in blocks of 255 whose byte-wide sums the compiler vectorises.
fn count_newlines(bytes: &[u8]) -> usize {
    let mut blocks = bytes.chunks_exact(255);
    let mut n = 0usize;
    for block in &mut blocks {
        n += block.iter().fold(0u8, |a, &b| a + u8::from(b == b'\n')) as usize;
    }
    n + blocks.remainder().iter().filter(|&&b| b == b'\n').count()
}

/// `s` without surrounding whitespace; the common case, no space at either end, costs two byte tests.
fn trim_field(s: &str) -> &str {
    match (s.as_bytes().first(), s.as_bytes().last()) {
        (Some(a), Some(b)) if a.is_ascii_alphanumeric() || *a == b'-' || *a == b'.' => {
            if b.is_ascii_alphanumeric() || *b == b'.' {
                s
            } else {
                s.trim()
            }
        }
        _ => s.trim(),
    }
}

/// Parse the lines of one piece of the body (its first line is `first_line`) into segments, stopping at
/// the first error (a value, a field count or time not increasing within a segment).
fn parse_piece(piece: &str, first_line: usize, layout: &Layout<'_>, file: &Path) -> ChunkResult {
    let mut segments: Vec<Segment> = Vec::new();
    let mut fields: Vec<&str> = Vec::with_capacity(layout.names.len());
    let error = (|| {
        for (k, l) in piece.split('\n').enumerate() {
            let n = first_line + k;
            let l = l.strip_suffix('\r').unwrap_or(l);
            if l.trim().is_empty() {
                continue;
            }
            let (index, row) = parse_row(l, n, layout, &mut fields, file)?;
            match segments.last_mut() {
                Some(seg) if seg.index == index => {
                    let previous = seg.rows.last().map_or(f64::NEG_INFINITY, |r| r.time);
                    if row.time <= previous {
                        return Err(LogError::TimeNotIncreasing {
                            file: file.to_path_buf(),
                            line: n,
                            trial: index,
                            previous,
                            time: row.time,
                        });
                    }
                    seg.rows.push(row);
                }
                _ => {
                    let mut rows = Vec::with_capacity(segments.last().map_or(64, |s| s.rows.len() + 16));
                    rows.push(row);
                    segments.push(Segment {
                        first_line: n,
                        index,
                        rows,
                    });
                }
            }
        }
        Ok(())
    })()
    .err();
    ChunkResult { segments, error }
}

/// Parse one non-blank data line.
fn parse_row<'a>(
    l: &'a str,
    n: usize,
    layout: &Layout<'_>,
    fields: &mut Vec<&'a str>,
    file: &Path,
) -> Result<(usize, LogRow)> {
    let expected = layout.names.len();
    fields.clear();
    // Byte scan: faster than `str::split` for short fields; commas are ASCII, so slices stay on
    // character boundaries.
    let mut from = 0;
    for (i, &b) in l.as_bytes().iter().enumerate() {
        if b == b',' {
            fields.push(&l[from..i]);
            from = i + 1;
        }
    }
    fields.push(&l[from..]);
    if fields.len() != expected {
        return Err(LogError::FieldCount {
            file: file.to_path_buf(),
            line: n,
            expected,
            found: fields.len(),
            column: (fields.len() < expected).then(|| layout.names[fields.len()].to_string()),
        });
    }
    let index_text = trim_field(fields[layout.pos[0]]);
    let index: usize = index_text.parse().map_err(|_| LogError::NotNumeric {
        file: file.to_path_buf(),
        line: n,
        column: COLUMNS[0].to_string(),
        value: excerpt(index_text),
        expected: "a non-negative integer",
    })?;
    let mut v = [0.0f64; 14];
    for (k, slot) in v.iter_mut().enumerate() {
        let s = trim_field(fields[layout.pos[k + 1]]);
        let x: f64 = s.parse().map_err(|_| LogError::NotNumeric {
            file: file.to_path_buf(),
            line: n,
            column: COLUMNS[k + 1].to_string(),
            value: excerpt(s),
            expected: "a number",
        })?;
        if !x.is_finite() {
            return Err(LogError::NonFinite {
                file: file.to_path_buf(),
                line: n,
                column: COLUMNS[k + 1].to_string(),
                value: excerpt(s),
            });
        }
        *slot = x;
    }
    let row = LogRow {
        time: v[0],
        robot: [v[1], v[2], v[3], v[4], v[5], v[6]],
        object: [v[7], v[8], v[9], v[10], v[11], v[12]],
        force: v[13],
    };
    Ok((index, row))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> String {
        let mut s = COLUMNS.join(",");
        s.push('\n');
        for (trial, n) in [(3usize, 40usize), (1, 25), (8, 3), (2, 60)] {
            for i in 0..n {
                let t = 100.0 * trial as f64 + 0.1 * i as f64;
                s.push_str(&format!("{trial},{t},1,2,3,4,5,6,7,8,9,10,11,12,{i}\r\n"));
                if i % 17 == 5 {
                    s.push('\n');
                }
            }
        }
        s
    }

    #[test]
    fn newline_count_and_field_trim_agree_with_the_plain_versions() {
        let text: String = (0..2000)
            .map(|i| {
                if i % 7 == 0 {
                    '\n'
                } else {
                    (b'a' + (i % 26) as u8) as char
                }
            })
            .collect();
        for end in [0, 1, 254, 255, 256, 511, 1000, 2000] {
            let b = &text.as_bytes()[..end];
            assert_eq!(count_newlines(b), b.iter().filter(|&&c| c == b'\n').count(), "{end}");
        }
        for f in [
            "1.5",
            " 1.5",
            "1.5 ",
            "\t-2\t",
            "-3",
            ".5",
            "5.",
            "1e-3",
            "",
            " ",
            "x",
            "\u{a0}7\u{a0}",
        ] {
            assert_eq!(trim_field(f), f.trim(), "{f:?}");
        }
    }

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
    fn long_bad_values_are_shortened_in_messages_and_from_str_trait_works() {
        let long = "x".repeat(100);
        let text = format!("{}\n0,{long},0,0,0,0,0,0,0,0,0,0,0,0,0\n", COLUMNS.join(","));
        let err = text.parse::<TrialLog>().unwrap_err();
        assert_eq!(err.file(), Some(Path::new("<string>")));
        let msg = err.to_string();
        assert!(msg.contains(&format!("`{}...`", "x".repeat(40))), "{msg}");
        assert!(!msg.contains(&"x".repeat(41)));
        let ok = text.replace(&long, "1.5").parse::<TrialLog>().unwrap();
        assert_eq!(ok.trials[0].rows[0].time, 1.5);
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

    fn same(a: &Result<TrialLog>, b: &Result<TrialLog>) -> bool {
        match (a, b) {
            (Ok(x), Ok(y)) => x == y,
            (Err(x), Err(y)) => x.to_string() == y.to_string(),
            _ => false,
        }
    }

    #[test]
    fn chunked_parsing_gives_the_same_log_and_first_error_for_any_chunk_count() {
        let good = sample();
        let one = parse_chunked(good.as_bytes(), Path::new("s.csv"), 1);
        assert_eq!(one.as_ref().unwrap().rows(), 128);
        // Faults at various places, some pairs of faults to check that the first one wins.
        let mut variants = vec![good.clone()];
        let lines: Vec<&str> = good.split('\n').collect();
        for (at, from, to) in [
            (10, ",1,2,", ",x,2,"),
            (51, "100.", "-100."),
            (70, ",12,", ",inf,"),
            (90, ",1,2,", ",1,"),
            (120, "2,", "3,"),
            (45, "1,", "3,"),
        ] {
            let mut l = lines.clone();
            let changed = l[at].replacen(from, to, 1);
            l[at] = &changed;
            variants.push(l.join("\n"));
            let mut l2: Vec<String> = variants.last().unwrap().split('\n').map(str::to_string).collect();
            l2[130] = l2[130].replacen(",5,", ",nan,", 1);
            variants.push(l2.join("\n"));
        }
        for v in &variants {
            let reference = parse_chunked(v.as_bytes(), Path::new("s.csv"), 1);
            for chunks in [2, 3, 5, 8, 13, 64, 1000] {
                let got = parse_chunked(v.as_bytes(), Path::new("s.csv"), chunks);
                assert!(
                    same(&reference, &got),
                    "{chunks} chunks: {:?} vs {:?}",
                    reference.as_ref().err(),
                    got.err()
                );
            }
        }
        // The faults were all found (the good text aside).
        let errors = variants
            .iter()
            .filter(|v| parse_chunked(v.as_bytes(), Path::new("s.csv"), 1).is_err())
            .count();
        assert_eq!(errors, variants.len() - 1);
    }
}

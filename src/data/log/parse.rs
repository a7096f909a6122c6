//! Reading the trial-log CSV: the header's layout, the rows, and the parallel parse of a large body in
//! chunks split at line ends, joined in order so that the result and the first error in file order do
//! not depend on the chunking. The accepted format and the errors are described in the parent module.

use std::path::Path;

use super::{LogRow, Trial, TrialLog, COLUMNS};
use crate::data::error::{LogError, Result};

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

pub(super) fn parse(bytes: &[u8], file: &Path) -> Result<TrialLog> {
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

//! Reading YAML descriptions with errors that name the key path and the line, and a collector for
//! the physical checks that run after parsing.

use std::path::Path;

use serde::de::DeserializeOwned;

use super::error::{DescribeError, Location, Problem, Result};

/// Read a description file's text; an unreadable file is an error naming it.
pub fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| DescribeError::Io {
        file: path.to_path_buf(),
        source,
    })
}

/// Parse `text` (the content of `file`) into `T`, naming the key path and line of any error.
pub fn parse<T: DeserializeOwned>(file: &Path, text: &str) -> Result<T> {
    let de = serde_yaml::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let key = clean_path(&e.path().to_string());
        let inner = e.into_inner();
        let (line, column) = match inner.location() {
            Some(l) => (Some(l.line()), Some(l.column())),
            None => (locate(text, &key), None),
        };
        let mut message = elide_long_quotes(&strip_location(&inner.to_string()));
        // serde_yaml repeats the path at the front of its message; the location already names it
        if let Some(rest) = message.strip_prefix(&format!("{key}: ")) {
            message = rest.to_string();
        }
        if message.contains("invalid type: unit value") || message.contains("found unit") {
            message.push_str(" (the key has no value: write one after the colon)");
        }
        DescribeError::Syntax {
            file: file.to_path_buf(),
            at: Location { key, line, column },
            message,
        }
    })
}

fn clean_path(p: &str) -> String {
    if p == "." {
        String::new()
    } else {
        p.to_string()
    }
}

/// The longest quoted value an error message shows in full (characters).
const QUOTE_MAX: usize = 60;

/// `msg` with every double-quoted value longer than [`QUOTE_MAX`] characters cut to its start and its
/// length: serde quotes the value it could not use, and a file that is not YAML at all (a CSV log
/// given where a scene belongs) is one plain scalar, the whole file.
pub(crate) fn elide_long_quotes(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len().min(512));
    let mut rest = msg;
    while let Some(open) = rest.find('"') {
        out.push_str(&rest[..=open]);
        let body = &rest[open + 1..];
        // the closing quote: the next one not escaped by a backslash
        let mut close = None;
        let mut escaped = false;
        for (i, c) in body.char_indices() {
            match c {
                '\\' if !escaped => escaped = true,
                '"' if !escaped => {
                    close = Some(i);
                    break;
                }
                _ => escaped = false,
            }
        }
        let Some(close) = close else {
            rest = body;
            continue;
        };
        let inner = &body[..close];
        let n = inner.chars().count();
        if n > QUOTE_MAX {
            let head: String = inner.chars().take(QUOTE_MAX).collect();
            out.push_str(&format!("{head}...\" ({n} characters)"));
        } else {
            out.push_str(inner);
            out.push('"');
        }
        rest = &body[close + 1..];
    }
    out.push_str(rest);
    out
}

/// serde_yaml appends " at line L column C"; the location is reported separately.
fn strip_location(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

/// Best-effort line of a key path (`priors.mass.bounds`, `legs[2].at`) in block or flow YAML.
pub fn locate(text: &str, path: &str) -> Option<usize> {
    let lines: Vec<&str> = text.lines().collect();
    let mut lo = 0usize;
    let mut hi = lines.len();
    let mut parent_indent: isize = -1;
    let mut found = None;
    for seg in segments(path) {
        let hit = match seg {
            Segment::Key(k) => find_key(&lines, lo, hi, parent_indent, k),
            Segment::Index(n) => find_item(&lines, lo, hi, parent_indent, n),
        };
        let Some((line, indent)) = hit else { break };
        found = Some(line + 1);
        lo = line;
        hi = block_end(&lines, line, indent, matches!(seg, Segment::Index(_)));
        parent_indent = indent as isize;
    }
    found
}

enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

fn segments(path: &str) -> Vec<Segment<'_>> {
    let mut out = Vec::new();
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let mut rest = part;
        if let Some(i) = rest.find('[') {
            if i > 0 {
                out.push(Segment::Key(&rest[..i]));
            }
            rest = &rest[i..];
            while let Some(stripped) = rest.strip_prefix('[') {
                let end = stripped.find(']').unwrap_or(stripped.len());
                if let Ok(n) = stripped[..end].parse() {
                    out.push(Segment::Index(n));
                }
                rest = stripped.get(end + 1..).unwrap_or("");
            }
        } else {
            out.push(Segment::Key(rest));
        }
    }
    out
}

fn indent_of(line: &str) -> usize {
    line.len() - line.trim_start().len()
}

fn is_content(line: &str) -> bool {
    let t = line.trim_start();
    !t.is_empty() && !t.starts_with('#')
}

fn find_key(lines: &[&str], lo: usize, hi: usize, parent: isize, key: &str) -> Option<(usize, usize)> {
    let block = format!("{key}:");
    for (i, line) in lines.iter().enumerate().take(hi).skip(lo) {
        if !is_content(line) {
            continue;
        }
        let ind = indent_of(line);
        let mut t = line.trim_start();
        let mut item_ind = ind;
        while let Some(s) = t.strip_prefix("- ") {
            item_ind += 2 + (s.len() - s.trim_start().len());
            t = s.trim_start();
        }
        if (item_ind as isize) > parent && t.starts_with(&block) {
            return Some((i, item_ind));
        }
        // flow mappings: `{name: a, key: value}` on the line
        for pat in [
            format!("{{{key}:"),
            format!("{{ {key}:"),
            format!(", {key}:"),
            format!(",{key}:"),
        ] {
            if (item_ind as isize) > parent && t.contains(&pat) {
                return Some((i, item_ind));
            }
        }
    }
    None
}

fn find_item(lines: &[&str], lo: usize, hi: usize, parent: isize, n: usize) -> Option<(usize, usize)> {
    let mut count = 0;
    let mut item_indent = None;
    for (i, line) in lines.iter().enumerate().take(hi).skip(lo) {
        if !is_content(line) {
            continue;
        }
        let ind = indent_of(line);
        let t = line.trim_start();
        if t.starts_with("- ") || t == "-" {
            if (ind as isize) < parent {
                break;
            }
            let want = *item_indent.get_or_insert(ind);
            if ind == want {
                if count == n {
                    return Some((i, ind));
                }
                count += 1;
            }
        }
    }
    // a flow sequence on one line: the item is on that line
    if lo < lines.len() && lines[lo].contains('[') {
        return Some((lo, indent_of(lines[lo])));
    }
    None
}

fn block_end(lines: &[&str], start: usize, indent: usize, is_item: bool) -> usize {
    for (i, line) in lines.iter().enumerate().skip(start + 1) {
        if !is_content(line) {
            continue;
        }
        let ind = indent_of(line);
        // a key's block may hold list items at its own indent (`legs:\n- a`); an item's may not
        let same_level_item = !is_item && ind == indent && line.trim_start().starts_with('-');
        if ind <= indent && !same_level_item {
            return i;
        }
    }
    lines.len()
}

/// Collects the problems found by the checks of one file, each with its key path and line.
pub struct Checker<'a> {
    text: &'a str,
    problems: Vec<Problem>,
}

impl<'a> Checker<'a> {
    /// A checker for a file with this text.
    pub fn new(text: &'a str) -> Self {
        Self {
            text,
            problems: Vec::new(),
        }
    }

    /// Record a problem at `key`.
    pub fn fail(&mut self, key: impl Into<String>, message: impl Into<String>) {
        let key = key.into();
        let line = locate(self.text, &key);
        self.problems.push(Problem {
            at: Location {
                key,
                line,
                column: None,
            },
            message: message.into(),
        });
    }

    /// Record a problem at `key` unless `ok`.
    pub fn require(&mut self, ok: bool, key: impl Into<String>, message: impl Into<String>) {
        if !ok {
            self.fail(key, message);
        }
    }

    /// Check that `v` is finite.
    pub fn finite(&mut self, key: &str, v: f64) -> bool {
        let ok = v.is_finite();
        self.require(
            ok,
            key,
            format!("{v} is not a finite number: write a plain decimal number"),
        );
        ok
    }

    /// Check that `v` is finite and strictly positive.
    pub fn positive(&mut self, key: &str, v: f64) -> bool {
        if !self.finite(key, v) {
            return false;
        }
        let ok = v > 0.0;
        self.require(ok, key, format!("must be greater than 0, got {v}"));
        ok
    }

    /// Check that all of `vs` are finite.
    pub fn all_finite(&mut self, key: &str, vs: &[f64]) -> bool {
        vs.iter().all(|&v| self.finite(key, v))
    }

    /// Finish: `Ok` when no problem was recorded, else every problem at once.
    pub fn finish(self, file: &Path) -> Result<()> {
        if self.problems.is_empty() {
            Ok(())
        } else {
            Err(DescribeError::Invalid {
                file: file.to_path_buf(),
                problems: self.problems,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "name: w\nlegs:\n  - {name: a, at: [0, 0]}\n  - name: b\n    at: [1, 2]\npriors:\n  mass: {mean: 1}\n  inertia:\n    mean: 2\n    bounds: [0, 1]\n";

    #[test]
    fn long_quoted_values_are_cut_to_their_start_and_length() {
        let long = "a,b,c ".repeat(50);
        let msg = format!("invalid type: string \"{long}\", expected struct SceneFile");
        let short = elide_long_quotes(&msg);
        assert!(short.len() < 150, "{short}");
        assert!(short.starts_with("invalid type: string \"a,b,c a,b,c"), "{short}");
        assert!(
            short.ends_with("...\" (300 characters), expected struct SceneFile"),
            "{short}"
        );
        // short values, escaped quotes and an unclosed quote stay as they are
        for m in [
            "unknown field `legz`, expected one of `legs`",
            "invalid type: string \"x\", expected f64",
            "string \"say \\\"hi\\\"\" here",
            "a lone \" quote",
        ] {
            assert_eq!(elide_long_quotes(m), m);
        }
        // a file that is not YAML at all names its kind of content, not all of it
        let csv = "trial,time,x\n".to_string() + &"0,0.1,2.5\n".repeat(1000);
        let e = parse::<super::super::SceneFile>(Path::new("log.csv"), &csv)
            .unwrap_err()
            .to_string();
        assert!(
            e.len() < 300 && e.contains("log.csv") && e.contains("characters)"),
            "{e}"
        );
    }

    #[test]
    fn locates_block_and_flow_keys() {
        assert_eq!(locate(DOC, "name"), Some(1));
        assert_eq!(locate(DOC, "legs[0]"), Some(3));
        assert_eq!(locate(DOC, "legs[0].at"), Some(3));
        assert_eq!(locate(DOC, "legs[1].at"), Some(5));
        assert_eq!(locate(DOC, "priors.mass"), Some(7));
        assert_eq!(locate(DOC, "priors.inertia.bounds"), Some(10));
    }

    #[test]
    fn parse_error_names_key_and_line() {
        #[derive(serde::Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct T {
            a: f64,
            b: Vec<f64>,
        }
        let err = parse::<T>(Path::new("f.yaml"), "a: 1\nb: [1, x]\n").unwrap_err();
        let s = err.to_string();
        assert!(
            s.contains("f.yaml") && s.contains("line 2") && s.contains("b[1]"),
            "{s}"
        );
        let err = parse::<T>(Path::new("f.yaml"), "a: 1\nb: []\nc: 2\n").unwrap_err();
        assert!(err.to_string().contains("unknown field `c`"), "{err}");
    }
}

//! Reading free MPS text into an [`MpsModel`]: one pass over the lines, section by section, then the
//! problem built from the rows and columns read. The sections and conventions read are those of the
//! [`mps`](super) module's docs.

use std::collections::HashMap;
use std::path::Path;

use super::{mps_err, MpsModel};
use crate::miqp::error::{MiqpError, Result};
use crate::miqp::problem::ProblemBuilder;

mod cone;

use cone::cone_of_row;

/// Magnitudes at least this large are read as infinite bounds (the common MPS convention is 1e30).
const MPS_INFINITY: f64 = 1e30;

fn num(line: usize, tok: &str) -> Result<f64> {
    let v: f64 = tok
        .parse()
        .map_err(|_| mps_err(line, format!("invalid number `{tok}`")))?;
    if v.is_nan() {
        return Err(mps_err(line, format!("invalid number `{tok}`")));
    }
    Ok(if v >= MPS_INFINITY {
        f64::INFINITY
    } else if v <= -MPS_INFINITY {
        f64::NEG_INFINITY
    } else {
        v
    })
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum RowKind {
    E,
    L,
    G,
    N,
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Section {
    None,
    Rows,
    Columns,
    Rhs,
    Ranges,
    Bounds,
    QuadObj,
    QMatrix,
    QcMatrix(usize),
    ObjSense,
    End,
}

struct Row {
    name: String,
    kind: RowKind,
    coeffs: Vec<(usize, f64)>,
    rhs: f64,
    range: Option<f64>,
    quad: Vec<(usize, usize, f64)>,
    line: usize,
}

struct Col {
    lower: f64,
    upper: f64,
    lower_set: bool,
    integer: bool,
    binary_bound: bool,
}

/// Reads a free MPS file.
pub fn read_file(path: impl AsRef<Path>) -> Result<MpsModel> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| MiqpError::Io {
        path: path.display().to_string(),
        source,
    })?;
    read_str(&text)
}

/// Parses free MPS text.
pub fn read_str(text: &str) -> Result<MpsModel> {
    let mut name = String::new();
    let mut maximize = false;
    let mut rows: Vec<Row> = Vec::new();
    let mut row_index: HashMap<String, usize> = HashMap::new();
    let mut obj_row: Option<String> = None;
    let mut other_n: Vec<String> = Vec::new();
    let mut cols: Vec<Col> = Vec::new();
    let mut col_names: Vec<String> = Vec::new();
    let mut col_index: HashMap<String, usize> = HashMap::new();
    let mut q = Vec::<(usize, f64)>::new();
    let mut constant = 0.0;
    let mut quadobj = Vec::<(usize, usize, f64)>::new();
    let mut in_integer = false;
    let mut section = Section::None;
    let mut saw_end = false;

    for (ln0, raw) in text.lines().enumerate() {
        let ln = ln0 + 1;
        let line = raw.trim_end();
        if line.trim().is_empty() || line.starts_with('*') {
            continue;
        }
        let toks: Vec<&str> = line.split_whitespace().collect();
        let header = !line.starts_with(' ') && !line.starts_with('\t');
        if header {
            let kw = toks[0].to_ascii_uppercase();
            section = match kw.as_str() {
                "NAME" => {
                    name = toks.get(1).map(|s| s.to_string()).unwrap_or_default();
                    Section::None
                }
                "OBJSENSE" => {
                    if let Some(s) = toks.get(1) {
                        maximize = parse_sense(ln, s)?;
                        Section::None
                    } else {
                        Section::ObjSense
                    }
                }
                "ROWS" => Section::Rows,
                "COLUMNS" => Section::Columns,
                "RHS" => Section::Rhs,
                "RANGES" => Section::Ranges,
                "BOUNDS" => Section::Bounds,
                "QUADOBJ" => Section::QuadObj,
                "QMATRIX" => Section::QMatrix,
                "QCMATRIX" | "QSECTION" => {
                    let rn = toks
                        .get(1)
                        .ok_or_else(|| mps_err(ln, format!("{kw} needs a row name")))?;
                    let &r = row_index
                        .get(*rn)
                        .ok_or_else(|| mps_err(ln, format!("unknown row `{rn}` in {kw}")))?;
                    Section::QcMatrix(r)
                }
                "ENDATA" => {
                    saw_end = true;
                    Section::End
                }
                _ => return Err(mps_err(ln, format!("unsupported or unknown section `{}`", toks[0]))),
            };
            continue;
        }
        match section {
            Section::None => {
                return Err(mps_err(ln, "data line outside of any section"));
            }
            Section::End => return Err(mps_err(ln, "data after ENDATA")),
            Section::ObjSense => {
                maximize = parse_sense(ln, toks[0])?;
                section = Section::None;
            }
            Section::Rows => {
                if toks.len() != 2 {
                    return Err(mps_err(ln, "a ROWS line needs a type and a name"));
                }
                let kind = match toks[0].to_ascii_uppercase().as_str() {
                    "E" => RowKind::E,
                    "L" => RowKind::L,
                    "G" => RowKind::G,
                    "N" => RowKind::N,
                    t => return Err(mps_err(ln, format!("unknown row type `{t}`"))),
                };
                let rn = toks[1].to_string();
                if row_index.contains_key(&rn) || obj_row.as_deref() == Some(&rn) || other_n.contains(&rn) {
                    return Err(mps_err(ln, format!("duplicate row `{rn}`")));
                }
                if kind == RowKind::N {
                    if obj_row.is_none() {
                        obj_row = Some(rn);
                    } else {
                        other_n.push(rn);
                    }
                    continue;
                }
                row_index.insert(rn.clone(), rows.len());
                rows.push(Row {
                    name: rn,
                    kind,
                    coeffs: Vec::new(),
                    rhs: 0.0,
                    range: None,
                    quad: Vec::new(),
                    line: ln,
                });
            }
            Section::Columns => {
                if toks.len() >= 3 && toks[1].trim_matches('\'').eq_ignore_ascii_case("MARKER") {
                    match toks[2].trim_matches('\'').to_ascii_uppercase().as_str() {
                        "INTORG" => in_integer = true,
                        "INTEND" => in_integer = false,
                        m => return Err(mps_err(ln, format!("unknown marker `{m}`"))),
                    }
                    continue;
                }
                if toks.len() != 3 && toks.len() != 5 {
                    return Err(mps_err(
                        ln,
                        "a COLUMNS line needs a column and one or two (row, value) pairs",
                    ));
                }
                let cn = toks[0];
                let j = match col_index.get(cn) {
                    Some(&j) => j,
                    None => {
                        col_index.insert(cn.to_string(), cols.len());
                        col_names.push(cn.to_string());
                        cols.push(Col {
                            lower: 0.0,
                            upper: f64::INFINITY,
                            lower_set: false,
                            integer: in_integer,
                            binary_bound: false,
                        });
                        cols.len() - 1
                    }
                };
                for pair in toks[1..].chunks(2) {
                    let v = num(ln, pair[1])?;
                    if !v.is_finite() {
                        return Err(mps_err(ln, format!("infinite coefficient for column `{cn}`")));
                    }
                    if obj_row.as_deref() == Some(pair[0]) {
                        q.push((j, v));
                    } else if let Some(&r) = row_index.get(pair[0]) {
                        rows[r].coeffs.push((j, v));
                    } else if !other_n.iter().any(|n| n == pair[0]) {
                        return Err(mps_err(ln, format!("unknown row `{}`", pair[0])));
                    }
                }
            }
            Section::Rhs | Section::Ranges => {
                let pairs = if toks.len() % 2 == 1 { &toks[1..] } else { &toks[..] };
                if pairs.is_empty() {
                    return Err(mps_err(ln, "expected (row, value) pairs"));
                }
                for pair in pairs.chunks(2) {
                    let v = num(ln, pair[1])?;
                    if !v.is_finite() {
                        return Err(mps_err(ln, format!("infinite value for row `{}`", pair[0])));
                    }
                    if obj_row.as_deref() == Some(pair[0]) {
                        if section == Section::Rhs {
                            constant = -v;
                        }
                    } else if let Some(&r) = row_index.get(pair[0]) {
                        if section == Section::Rhs {
                            rows[r].rhs = v;
                        } else {
                            rows[r].range = Some(v);
                        }
                    } else if !other_n.iter().any(|n| n == pair[0]) {
                        return Err(mps_err(ln, format!("unknown row `{}`", pair[0])));
                    }
                }
            }
            Section::Bounds => {
                let kind = toks[0].to_ascii_uppercase();
                let needs_value = matches!(kind.as_str(), "UP" | "LO" | "FX" | "LI" | "UI");
                let no_value = matches!(kind.as_str(), "FR" | "MI" | "PL" | "BV");
                if !needs_value && !no_value {
                    return Err(mps_err(ln, format!("unsupported bound type `{}`", toks[0])));
                }
                let (cn, val) = match (needs_value, toks.len()) {
                    (true, 4) => (toks[2], Some(num(ln, toks[3])?)),
                    (true, 3) => (toks[1], Some(num(ln, toks[2])?)),
                    (false, 3) => (toks[2], None),
                    (false, 2) => (toks[1], None),
                    // BV may carry a value in some writers
                    (false, 4) if kind == "BV" => (toks[2], None),
                    _ => return Err(mps_err(ln, format!("malformed {kind} bound line"))),
                };
                let &j = col_index
                    .get(cn)
                    .ok_or_else(|| mps_err(ln, format!("unknown column `{cn}`")))?;
                let c = &mut cols[j];
                match (kind.as_str(), val) {
                    ("UP" | "UI", Some(v)) => {
                        c.upper = v;
                        if v < 0.0 && !c.lower_set && c.lower == 0.0 {
                            c.lower = f64::NEG_INFINITY;
                        }
                        c.integer |= kind == "UI";
                    }
                    ("LO" | "LI", Some(v)) => {
                        c.lower = v;
                        c.lower_set = true;
                        c.integer |= kind == "LI";
                    }
                    ("FX", Some(v)) => {
                        c.lower = v;
                        c.upper = v;
                        c.lower_set = true;
                    }
                    ("FR", _) => {
                        c.lower = f64::NEG_INFINITY;
                        c.upper = f64::INFINITY;
                        c.lower_set = true;
                    }
                    ("MI", _) => {
                        c.lower = f64::NEG_INFINITY;
                        c.lower_set = true;
                    }
                    ("PL", _) => c.upper = f64::INFINITY,
                    ("BV", _) => {
                        c.lower = 0.0;
                        c.upper = 1.0;
                        c.integer = true;
                        c.binary_bound = true;
                        c.lower_set = true;
                    }
                    _ => return Err(mps_err(ln, format!("malformed {kind} bound line"))),
                }
            }
            Section::QuadObj | Section::QMatrix | Section::QcMatrix(_) => {
                if toks.len() != 3 {
                    return Err(mps_err(ln, "a quadratic entry needs two columns and a value"));
                }
                let get = |cn: &str| {
                    col_index
                        .get(cn)
                        .copied()
                        .ok_or_else(|| mps_err(ln, format!("unknown column `{cn}`")))
                };
                let (i, j) = (get(toks[0])?, get(toks[1])?);
                let v = num(ln, toks[2])?;
                if !v.is_finite() {
                    return Err(mps_err(ln, "infinite quadratic coefficient"));
                }
                match section {
                    Section::QuadObj => quadobj.push((i, j, v)),
                    // full symmetric: each off-diagonal pair appears twice
                    Section::QMatrix => quadobj.push((i, j, if i == j { v } else { v / 2.0 })),
                    Section::QcMatrix(r) => rows[r].quad.push((i, j, v)),
                    _ => {}
                }
            }
        }
    }
    if !saw_end {
        return Err(mps_err(text.lines().count(), "missing ENDATA"));
    }

    let sign = if maximize { -1.0 } else { 1.0 };
    let mut pb = ProblemBuilder::new(0);
    for (j, c) in cols.iter().enumerate() {
        if c.integer {
            let (l, u) = if c.binary_bound || c.upper.is_finite() {
                (c.lower, c.upper)
            } else {
                (c.lower, f64::INFINITY)
            };
            if l < 0.0 || u > 1.0 {
                return Err(mps_err(
                    0,
                    format!(
                        "integer column `{}` has bounds [{l}, {u}]: only binary integers are supported",
                        col_names[j]
                    ),
                ));
            }
            let k = pb.add_binary(col_names[j].clone());
            pb.bounds(k, l, u);
        } else {
            pb.add_var(col_names[j].clone(), c.lower, c.upper);
        }
    }
    for &(j, v) in &q {
        pb.linear(j, sign * v);
    }
    pb.constant(sign * constant);
    for &(i, j, v) in &quadobj {
        pb.quadratic(i, j, sign * v);
    }
    for row in &rows {
        if !row.quad.is_empty() {
            let (head, tail) = cone_of_row(row, &cols, &col_names)?;
            pb.named_soc(row.name.clone(), head, &tail);
            continue;
        }
        let r = row.rhs;
        let (lo, hi) = match (row.kind, row.range) {
            (RowKind::E, None) => (r, r),
            (RowKind::L, None) => (f64::NEG_INFINITY, r),
            (RowKind::G, None) => (r, f64::INFINITY),
            (RowKind::E, Some(g)) if g >= 0.0 => (r, r + g),
            (RowKind::E, Some(g)) => (r + g, r),
            (RowKind::L, Some(g)) => (r - g.abs(), r),
            (RowKind::G, Some(g)) => (r, r + g.abs()),
            (RowKind::N, _) => continue,
        };
        pb.named_row(row.name.clone(), &row.coeffs, lo, hi);
    }
    let problem = pb.build()?;
    Ok(MpsModel {
        name,
        maximize,
        problem,
    })
}

fn parse_sense(ln: usize, tok: &str) -> Result<bool> {
    match tok.to_ascii_uppercase().as_str() {
        "MAX" | "MAXIMIZE" => Ok(true),
        "MIN" | "MINIMIZE" => Ok(false),
        t => Err(mps_err(ln, format!("unknown objective sense `{t}`"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_line() {
        let e = read_str("NAME x\nROWS\n N obj\n L c1\nCOLUMNS\n    x c2 1\nENDATA\n").unwrap_err();
        assert!(matches!(e, MiqpError::Mps { line: 6, .. }), "{e}");
        assert!(e.to_string().contains("c2"));
        let e = read_str("NAME x\nROWS\n N obj\nCOLUMNS\n    x obj abc\nENDATA\n").unwrap_err();
        assert!(matches!(e, MiqpError::Mps { line: 5, .. }), "{e}");
        let e = read_str("NAME x\nROWS\n N obj\nCOLUMNS\n    x obj 1\n").unwrap_err();
        assert!(e.to_string().contains("ENDATA"), "{e}");
        let e = read_str("NAME x\nSOS\nENDATA\n").unwrap_err();
        assert!(matches!(e, MiqpError::Mps { line: 2, .. }), "{e}");
        // a hyperboloid is not a cone
        let hyper = "NAME h\nROWS\n N obj\n L q\nCOLUMNS\n    x obj 1\n    t obj 1\nRHS\n    RHS q 1\nQCMATRIX q\n    x x 1\n    t t -1\nENDATA\n";
        let e = read_str(hyper).unwrap_err();
        assert!(matches!(e, MiqpError::Mps { line: 4, .. }), "{e}");
        // head variable may be negative
        let neg = "NAME h\nROWS\n N obj\n L q\nCOLUMNS\n    x obj 1\n    t obj 1\nBOUNDS\n FR B t\nQCMATRIX q\n    x x 1\n    t t -1\nENDATA\n";
        assert!(read_str(neg).unwrap_err().to_string().contains("lower bound"));
        // a general integer
        let gi = "NAME g\nROWS\n N obj\nCOLUMNS\n    MARKER 'MARKER' 'INTORG'\n    k obj 1\n    MARKER 'MARKER' 'INTEND'\nBOUNDS\n UP B k 5\nENDATA\n";
        assert!(read_str(gi).unwrap_err().to_string().contains("binary"));
    }

    proptest::proptest! {
        /// Arbitrary token soup never panics the reader: it parses or names a line.
        #[test]
        fn reader_never_panics(lines in proptest::collection::vec(
            proptest::collection::vec(proptest::sample::select(vec![
                "NAME", "ROWS", "COLUMNS", "RHS", "RANGES", "BOUNDS", "QUADOBJ", "QCMATRIX",
                "ENDATA", " N", " L", " E", " G", "obj", "c1", "x", "y", "1", "-2.5", "1e30",
                "nan", "UP", "LO", "FX", "BV", "FR", "MI", "'MARKER'", "'INTORG'", "'INTEND'",
                "    ", "*",
            ]), 0..6), 0..25)) {
            let text: String = lines.iter().map(|l| l.join(" ") + "\n").collect();
            let _ = read_str(&text);
        }
    }
}

//! Free MPS input and output.
//!
//! Supported sections: `NAME`, `OBJSENSE` (`MIN`/`MAX`, on the same or the next line), `ROWS`
//! (`N`/`E`/`L`/`G`; the first `N` row is the objective, further `N` rows are ignored), `COLUMNS` with
//! `MARKER 'INTORG'`/`'INTEND'` blocks, `RHS` (an entry on the objective row is **minus** the objective
//! constant, the convention Gurobi writes and reads), `RANGES`, `BOUNDS` (`UP`, `LO`, `FX`, `FR`, `MI`,
//! `PL`, `BV`, and `LI`/`UI` for integers), `QUADOBJ` (upper triangle, objective `1/2 x'Qx`), `QMATRIX`
//! (full symmetric) and `QCMATRIX` (one per quadratic row, full symmetric, the constraint being
//! `x'Qx + a'x (<=|>=) rhs` with no 1/2). Names are whitespace-free tokens, so brackets and commas are
//! fine.
//!
//! Quadratic constraints are read as second-order cones when they have cone shape: a diagonal `Q`, no
//! linear part, and either all diagonal entries positive with `rhs = r >= 0` (`|| sqrt(d) x || <= sqrt(r)`)
//! or exactly one negative entry `-c` on a variable `t` with lower bound `>= 0` and `rhs = 0`
//! (`|| sqrt(d) x || <= sqrt(c) t`). Anything else is rejected with an error naming the row. Integer
//! variables must be binary (bounds within `[0, 1]`). The writer emits every cone block that way
//! (clamping the head variable's lower bound to 0, which the cone implies), binaries inside `MARKER`
//! blocks with `BV` bounds, and `FR`/`MI`/`PL` instead of infinite numbers.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

use super::error::{MiqpError, Result};
use super::problem::{ConeHead, MiqpProblem, ProblemBuilder};

/// Magnitudes at least this large are read as infinite bounds (the common MPS convention is 1e30).
const MPS_INFINITY: f64 = 1e30;

/// A problem read from or written to an MPS file.
#[derive(Clone, Debug, PartialEq)]
pub struct MpsModel {
    /// The `NAME` of the model.
    pub name: String,
    /// Whether the file maximises. The [`MpsModel::problem`] always minimises: for a maximisation
    /// it holds the negated objective, and [`MpsModel::file_objective`] converts back.
    pub maximize: bool,
    /// The problem, in minimisation form.
    pub problem: MiqpProblem,
}

impl MpsModel {
    /// A minimisation model named `name`.
    pub fn new(name: impl Into<String>, problem: MiqpProblem) -> Self {
        MpsModel {
            name: name.into(),
            maximize: false,
            problem,
        }
    }

    /// Converts an objective (or bound) of [`MpsModel::problem`] to the file's own terms.
    pub fn file_objective(&self, value: f64) -> f64 {
        if self.maximize {
            -value
        } else {
            value
        }
    }
}

fn mps_err(line: usize, message: impl Into<String>) -> MiqpError {
    MiqpError::Mps {
        line,
        message: message.into(),
    }
}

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

/// Recognises a cone-shaped quadratic row (see the module docs).
fn cone_of_row(row: &Row, cols: &[Col], names: &[String]) -> Result<(ConeHead, Vec<(usize, f64)>)> {
    let bad = |why: String| {
        mps_err(
            row.line,
            format!("quadratic row `{}` is not a supported cone: {why}", row.name),
        )
    };
    if row.coeffs.iter().any(|&(_, v)| v != 0.0) {
        return Err(bad("it has linear terms".into()));
    }
    let (s, rhs) = match row.kind {
        RowKind::L => (1.0, row.rhs),
        RowKind::G => (-1.0, -row.rhs),
        _ => return Err(bad("only <= or >= quadratic rows are supported".into())),
    };
    if row.range.is_some() {
        return Err(bad("it has a range".into()));
    }
    let mut diag: Vec<(usize, f64)> = Vec::new();
    let mut off: HashMap<(usize, usize), f64> = HashMap::new();
    for &(i, j, v) in &row.quad {
        if i == j {
            match diag.iter_mut().find(|(k, _)| *k == i) {
                Some(d) => d.1 += s * v,
                None => diag.push((i, s * v)),
            }
        } else {
            *off.entry((i.min(j), i.max(j))).or_insert(0.0) += v;
        }
    }
    if let Some(((i, j), _)) = off.iter().find(|(_, &v)| v != 0.0) {
        return Err(bad(format!("off-diagonal term {} * {}", names[*i], names[*j])));
    }
    diag.retain(|&(_, v)| v != 0.0);
    let neg: Vec<(usize, f64)> = diag.iter().copied().filter(|&(_, v)| v < 0.0).collect();
    let tail: Vec<(usize, f64)> = diag
        .iter()
        .filter(|&&(_, v)| v > 0.0)
        .map(|&(j, v)| (j, v.sqrt()))
        .collect();
    if tail.is_empty() {
        return Err(bad("no positive square terms".into()));
    }
    match neg.as_slice() {
        [] => {
            if rhs < 0.0 {
                return Err(bad(format!("negative right-hand side {rhs}")));
            }
            Ok((ConeHead::Constant(rhs.sqrt()), tail))
        }
        [(t, c)] => {
            if rhs != 0.0 {
                return Err(bad(format!(
                    "a negative square term needs right-hand side 0, not {rhs}"
                )));
            }
            if cols[*t].lower < 0.0 {
                return Err(bad(format!(
                    "head variable `{}` must have a lower bound >= 0",
                    names[*t]
                )));
            }
            Ok((
                ConeHead::Var {
                    var: *t,
                    coef: (-c).sqrt(),
                },
                tail,
            ))
        }
        _ => Err(bad("more than one negative square term (not convex)".into())),
    }
}

fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn check_name(kind: &str, name: &str) -> Result<()> {
    if name.is_empty() || name.chars().any(char::is_whitespace) || name.starts_with('*') {
        return Err(mps_err(
            0,
            format!("{kind} name `{name}` cannot be written to free MPS (empty, whitespace or leading `*`)"),
        ));
    }
    Ok(())
}

/// Writes a model as free MPS text; a variable, row or cone block without a name is written with
/// the name it is shown by ([`MiqpProblem::var_name`](super::MiqpProblem::var_name) and friends).
pub fn write_str(model: &MpsModel) -> Result<String> {
    let p = &model.problem;
    let s = if model.maximize { -1.0 } else { 1.0 };
    let names: Vec<_> = (0..p.num_vars()).map(|j| p.var_name(j)).collect();
    let row_names: Vec<_> = (0..p.rows().len()).map(|r| p.row_name(r)).collect();
    let cone_names: Vec<_> = (0..p.cones().len()).map(|k| p.cone_name(k)).collect();
    let mut seen = std::collections::HashSet::new();
    for nm in &names {
        check_name("variable", nm)?;
        if !seen.insert(nm.as_ref()) {
            return Err(mps_err(0, format!("duplicate variable name `{nm}`")));
        }
    }
    let mut rseen = std::collections::HashSet::new();
    for nm in row_names.iter().chain(&cone_names) {
        check_name("row", nm)?;
        if !rseen.insert(nm.as_ref()) {
            return Err(mps_err(0, format!("duplicate row name `{nm}`")));
        }
    }
    let mut obj = "OBJ".to_string();
    while rseen.contains(obj.as_str()) {
        obj.push('_');
    }
    let mut out = String::new();
    let name = if model.name.is_empty() { "pamkit" } else { &model.name };
    let _ = writeln!(out, "NAME {name}");
    if model.maximize {
        let _ = writeln!(out, "OBJSENSE\n    MAX");
    }
    out.push_str("ROWS\n");
    let _ = writeln!(out, " N  {obj}");
    for (r, rn) in p.rows().iter().zip(&row_names) {
        let kind = if r.is_equality() {
            "E"
        } else if r.upper.is_finite() {
            "L"
        } else if r.lower.is_finite() {
            "G"
        } else {
            "N"
        };
        let _ = writeln!(out, " {kind}  {rn}");
    }
    for cn in &cone_names {
        let _ = writeln!(out, " L  {cn}");
    }
    // column-wise entries
    let mut col_entries: Vec<Vec<(&str, f64)>> = vec![Vec::new(); p.num_vars()];
    for (r, rn) in p.rows().iter().zip(&row_names) {
        for &(j, v) in &r.coeffs {
            col_entries[j].push((rn, v));
        }
    }
    out.push_str("COLUMNS\n");
    let mut in_int = false;
    for j in 0..p.num_vars() {
        if p.is_binary(j) != in_int {
            in_int = p.is_binary(j);
            let m = if in_int { "INTORG" } else { "INTEND" };
            let _ = writeln!(out, "    MARKER    'MARKER'    '{m}'");
        }
        let qj = s * p.linear()[j];
        if qj != 0.0 || col_entries[j].is_empty() {
            let _ = writeln!(out, "    {}  {obj}  {}", names[j], fmt_num(qj));
        }
        for (rn, v) in &col_entries[j] {
            let _ = writeln!(out, "    {}  {rn}  {}", names[j], fmt_num(*v));
        }
    }
    if in_int {
        let _ = writeln!(out, "    MARKER    'MARKER'    'INTEND'");
    }
    out.push_str("RHS\n");
    if p.constant() != 0.0 {
        let _ = writeln!(out, "    RHS  {obj}  {}", fmt_num(-s * p.constant()));
    }
    let mut ranges = Vec::new();
    for (r, rn) in p.rows().iter().zip(&row_names) {
        let rhs = if r.upper.is_finite() { r.upper } else { r.lower };
        if rhs.is_finite() && rhs != 0.0 {
            let _ = writeln!(out, "    RHS  {rn}  {}", fmt_num(rhs));
        }
        if !r.is_equality() && r.upper.is_finite() && r.lower.is_finite() {
            ranges.push((rn.as_ref(), r.upper - r.lower));
        }
    }
    for (c, cn) in p.cones().iter().zip(&cone_names) {
        if let ConeHead::Constant(rad) = c.head {
            if rad != 0.0 {
                let _ = writeln!(out, "    RHS  {cn}  {}", fmt_num(rad * rad));
            }
        }
    }
    if !ranges.is_empty() {
        out.push_str("RANGES\n");
        for (rn, g) in ranges {
            let _ = writeln!(out, "    RNG  {rn}  {}", fmt_num(g));
        }
    }
    out.push_str("BOUNDS\n");
    let mut lower = p.lower().to_vec();
    for c in p.cones() {
        if let ConeHead::Var { var, .. } = c.head {
            lower[var] = lower[var].max(0.0);
        }
    }
    for j in 0..p.num_vars() {
        let (l, u, nm) = (lower[j], p.upper()[j], &names[j]);
        if p.is_binary(j) {
            if l == 0.0 && u == 1.0 {
                let _ = writeln!(out, " BV BND  {nm}");
            } else {
                let _ = writeln!(out, " LO BND  {nm}  {}", fmt_num(l));
                let _ = writeln!(out, " UP BND  {nm}  {}", fmt_num(u));
            }
            continue;
        }
        match (l.is_finite(), u.is_finite()) {
            (false, false) => {
                let _ = writeln!(out, " FR BND  {nm}");
            }
            (false, true) => {
                let _ = writeln!(out, " MI BND  {nm}");
                let _ = writeln!(out, " UP BND  {nm}  {}", fmt_num(u));
            }
            (true, _) if l == u => {
                let _ = writeln!(out, " FX BND  {nm}  {}", fmt_num(l));
            }
            (true, fin_u) => {
                if l != 0.0 {
                    let _ = writeln!(out, " LO BND  {nm}  {}", fmt_num(l));
                }
                if fin_u {
                    let _ = writeln!(out, " UP BND  {nm}  {}", fmt_num(u));
                }
            }
        }
    }
    if !p.quadratic().is_empty() {
        out.push_str("QUADOBJ\n");
        for &(i, j, v) in p.quadratic() {
            let _ = writeln!(out, "    {}  {}  {}", names[i], names[j], fmt_num(s * v));
        }
    }
    for (c, cn) in p.cones().iter().zip(&cone_names) {
        let _ = writeln!(out, "QCMATRIX   {cn}");
        if let ConeHead::Var { var, coef } = c.head {
            let _ = writeln!(out, "    {}  {}  {}", names[var], names[var], fmt_num(-coef * coef));
        }
        for &(j, v) in &c.tail {
            let _ = writeln!(out, "    {}  {}  {}", names[j], names[j], fmt_num(v * v));
        }
    }
    out.push_str("ENDATA\n");
    Ok(out)
}

/// Writes a model to a free MPS file.
pub fn write_file(model: &MpsModel, path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    let text = write_str(model)?;
    std::fs::write(path, text).map_err(|source| MiqpError::Io {
        path: path.display().to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::miqp::{solve, Settings, Status};

    /// Written by gurobipy 14 (`model.write("g.mps")`) for
    /// min x^2 + xy + y^2 + 3x + 2t + 7.5 + z^2  s.t.  x^2 + 4y^2 <= t^2, x + y + b >= 1, x - y = 0.5,
    /// -1 <= x + 2b <= 3 (a range Gurobi writes with its own variable `Rgr`), y in [-3, 4], z <= 5.
    /// Gurobi's optimum is 9.430533988749895.
    const GUROBI: &str = "NAME t
ROWS
 N  OBJ
 G  c0      
 E  e       
 E  r       
 L  soc[0]  
COLUMNS
    x[0,1]    OBJ       3
    x[0,1]    c0        1
    x[0,1]    e         1
    x[0,1]    r         1
    y         c0        1
    y         e         -1
    t         OBJ       2
    MARKER    'MARKER'                 'INTORG'
    b[2]      c0        1
    b[2]      r         2
    MARKER    'MARKER'                 'INTEND'
    z         OBJ       0
    Rgr       r         1
RHS
    RHS1      OBJ       -7.5
    RHS1      c0        1
    RHS1      e         0.5
    RHS1      r         3
BOUNDS
* Note: variable lower bounds are 0 unless specified otherwise
 FR BND1      x[0,1]  
 LO BND1      y         -3
 UP BND1      y         4
 BV BND1      b[2]    
 MI BND1      z       
 UP BND1      z         5
 UP BND1      Rgr       4
QUADOBJ
    x[0,1]    x[0,1]    2
    x[0,1]    y         1
    y         y         2
    z         z         2
QCMATRIX   soc[0]  
    x[0,1]    x[0,1]    1
    y         y         4
    t         t         -1
ENDATA
";

    #[test]
    fn reads_a_gurobi_file_and_matches_its_optimum() {
        let m = read_str(GUROBI).unwrap();
        let p = &m.problem;
        assert_eq!(p.num_vars(), 6);
        assert_eq!(p.var_names()[0], "x[0,1]");
        assert_eq!(p.binaries(), vec![3]);
        assert_eq!(p.constant(), 7.5);
        assert_eq!(p.cones().len(), 1);
        assert_eq!(p.cones()[0].head, ConeHead::Var { var: 2, coef: 1.0 });
        assert_eq!(p.cones()[0].tail, vec![(0, 1.0), (1, 2.0)]);
        assert_eq!(p.lower()[0], f64::NEG_INFINITY);
        assert_eq!((p.lower()[4], p.upper()[4]), (f64::NEG_INFINITY, 5.0));
        let r = solve(p, Settings::default()).unwrap();
        assert_eq!(r.status, Status::Optimal);
        let f = m.file_objective(r.objective.unwrap());
        assert!((f - 9.430533988749895).abs() < 1e-6, "{f}");
    }

    #[test]
    fn round_trips_exactly() {
        let m = read_str(GUROBI).unwrap();
        let text = write_str(&m).unwrap();
        let back = read_str(&text).unwrap();
        assert_eq!(back.problem, m.problem, "{text}");
        // a maximisation with a range, a constant cone head and fixed / negative-bounded columns
        let mut pb = ProblemBuilder::new(0);
        let a = pb.add_var("a[1,2]", -2.0, -1.0);
        let b = pb.add_var("b", 3.0, 3.0);
        let c = pb.add_binary("c(3)");
        let d = pb.add_var("d", 0.0, f64::INFINITY);
        pb.named_row("range[0]", &[(a, 1.0), (c, 2.5)], -1.5, 4.0);
        pb.named_row("free", &[(a, 1.0)], f64::NEG_INFINITY, f64::INFINITY);
        pb.named_soc("ball", ConeHead::Constant(2.0), &[(a, 0.5), (d, 1.0)]);
        pb.linear(b, -1.0)
            .linear(c, 1e-7)
            .constant(-3.25)
            .quadratic(a, a, -2.0)
            .quadratic(a, d, -0.5)
            .quadratic(d, d, -1.0);
        let minimised = {
            // the file maximises -(...) i.e. the problem holds the negated objective; build it convex
            let mut q = pb.clone();
            q.quadratic(a, a, 4.0).quadratic(a, d, 1.0).quadratic(d, d, 2.0);
            q.build().unwrap()
        };
        let model = MpsModel {
            name: "m".into(),
            maximize: true,
            problem: minimised,
        };
        let text = write_str(&model).unwrap();
        let back = read_str(&text).unwrap();
        // the free row is dropped, everything else is identical
        let mut expected = model.problem.clone();
        expected.rows.retain(|r| r.name != "free");
        assert!(back.maximize);
        assert_eq!(back.problem, expected, "{text}");
    }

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

    #[test]
    fn unnamed_entries_are_written_by_the_names_they_are_shown_by() {
        let mut pb = ProblemBuilder::new(0);
        let a = pb.add_var("", -1.0, 2.0);
        let b = pb.add_var("b", 0.0, 1.0);
        pb.le(&[(a, 1.0), (b, 1.0)], 1.5);
        pb.named_row("named", &[(a, 1.0)], -0.5, f64::INFINITY);
        pb.soc(ConeHead::Constant(2.0), &[(a, 1.0), (b, 1.0)]);
        pb.quadratic(a, a, 2.0);
        let p = pb.build().unwrap();
        assert_eq!((p.var_names()[a].as_str(), p.rows()[0].name.as_str()), ("", ""));
        let text = write_str(&MpsModel::new("u", p.clone())).unwrap();
        let back = read_str(&text).unwrap().problem;
        let shown = |q: &MiqpProblem| -> Vec<String> {
            let vars = (0..q.num_vars()).map(|j| q.var_name(j).into_owned());
            let rows = (0..q.rows().len()).map(|r| q.row_name(r).into_owned());
            vars.chain(rows)
                .chain((0..q.cones().len()).map(|k| q.cone_name(k).into_owned()))
                .collect()
        };
        assert_eq!(shown(&p), ["x[0]", "b", "c[0]", "named", "soc[0]"]);
        assert_eq!(shown(&back), shown(&p), "{text}");
        assert_eq!(back.var_names()[a], "x[0]", "the file names every entry");
        // a given name that clashes with a shown one is a duplicate
        let mut pb = ProblemBuilder::new(0);
        pb.add_var("", 0.0, 1.0);
        pb.add_var("x[0]", 0.0, 1.0);
        let e = write_str(&MpsModel::new("d", pb.build().unwrap())).unwrap_err();
        assert!(e.to_string().contains("duplicate variable name `x[0]`"), "{e}");
    }

    #[test]
    fn writer_rejects_unwritable_names() {
        let mut pb = ProblemBuilder::new(0);
        pb.add_var("has space", 0.0, 1.0);
        let m = MpsModel::new("x", pb.build().unwrap());
        assert!(write_str(&m).is_err());
        let mut pb = ProblemBuilder::new(0);
        pb.add_var("a", 0.0, 1.0);
        pb.add_var("a", 0.0, 1.0);
        let m = MpsModel::new("x", pb.build().unwrap());
        assert!(write_str(&m).unwrap_err().to_string().contains("duplicate"));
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

//! Writing an [`MpsModel`] as free MPS text: every cone block as a quadratic row, binaries inside
//! `MARKER` blocks with `BV` bounds, and `FR`/`MI`/`PL` instead of infinite numbers.

use std::fmt::Write as _;
use std::path::Path;

use super::{mps_err, MpsModel};
use crate::miqp::error::{MiqpError, Result};
use crate::miqp::problem::ConeHead;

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
/// the name it is shown by ([`MiqpProblem::var_name`](crate::miqp::MiqpProblem::var_name) and friends).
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
    use crate::miqp::mps::read_str;
    use crate::miqp::problem::{ConeHead, MiqpProblem, ProblemBuilder};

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
}

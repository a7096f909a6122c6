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

use super::error::MiqpError;
use super::problem::MiqpProblem;

mod read;
mod write;

pub use read::{read_file, read_str};
pub use write::{write_file, write_str};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::miqp::problem::{ConeHead, ProblemBuilder};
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
}

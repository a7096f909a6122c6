//! The convexity check of [`ProblemBuilder::build`](super::ProblemBuilder::build): `P` must be
//! positive semidefinite.
//!
//! `P` is checked one connected component at a time (variables linked by an off-diagonal entry, the
//! blocks of `P` after a permutation), each with an unpivoted semidefinite Cholesky. A block-diagonal
//! matrix is semidefinite when each block is, and the factorisation of each block in ascending
//! variable order does exactly the arithmetic the factorisation of the whole matrix in ascending order
//! does on it (the entries outside a block are zero and stay zero), so the verdict is that of one
//! factorisation of all of `P`, at a fraction of its cost: an MPC problem's `P` is a set of short chains
//! (a state's smoothness terms, a force's rate terms), and one dense factorisation of all its
//! variables (80 with one leg) was about 38% of [`ProblemBuilder::build`](super::ProblemBuilder::build)
//! on the planner's problems (BENCHMARKS.md, issue 6).

use super::error::{MiqpError, Result};
use super::problem::shown;

/// Checks that `P` (upper triangle, merged: one entry per position) is positive semidefinite on the
/// variables that appear in it, with relative tolerance `1e-10 * max |P_ij| * k` (`k` the number of
/// those variables) on the pivots.
pub(super) fn check_convex(n: usize, p_upper: &[(usize, usize, f64)], names: &[String]) -> Result<()> {
    let mut idx: Vec<usize> = Vec::new();
    let mut diag_only = true;
    for &(i, j, v) in p_upper {
        if i == j && v < 0.0 {
            return Err(MiqpError::NonConvex {
                reason: format!("negative diagonal P[{0}][{0}] = {v}", shown(&names[i], "x", i)),
            });
        }
        diag_only &= i == j;
        idx.push(i);
        idx.push(j);
    }
    if diag_only {
        return Ok(());
    }
    idx.sort_unstable();
    idx.dedup();
    let k = idx.len();
    let mut pos = vec![usize::MAX; n];
    for (a, &j) in idx.iter().enumerate() {
        pos[j] = a;
    }
    let scale = p_upper.iter().fold(0.0f64, |s, e| s.max(e.2.abs()));
    let tol = 1e-10 * scale * (k as f64);

    // components by union-find over the positions
    let mut parent: Vec<usize> = (0..k).collect();
    fn root(parent: &mut [usize], mut a: usize) -> usize {
        while parent[a] != a {
            parent[a] = parent[parent[a]];
            a = parent[a];
        }
        a
    }
    for &(i, j, _) in p_upper {
        let (a, b) = (root(&mut parent, pos[i]), root(&mut parent, pos[j]));
        if a != b {
            parent[a.max(b)] = a.min(b);
        }
    }
    // each component's members in ascending order, the components by their first member
    let mut comp = vec![usize::MAX; k];
    let mut members: Vec<Vec<usize>> = Vec::new();
    for a in 0..k {
        let r = root(&mut parent, a);
        if comp[r] == usize::MAX {
            comp[r] = members.len();
            members.push(Vec::new());
        }
        comp[a] = comp[r];
        members[comp[a]].push(a);
    }
    // position of each variable within its component
    let mut local = vec![0; k];
    for m in &members {
        for (l, &a) in m.iter().enumerate() {
            local[a] = l;
        }
    }
    let mut entries: Vec<Vec<(usize, usize, f64)>> = vec![Vec::new(); members.len()];
    for &(i, j, v) in p_upper {
        let (a, b) = (pos[i], pos[j]);
        entries[comp[a]].push((local[a], local[b], v));
    }
    let mut m = Vec::new();
    for (c, block) in members.iter().enumerate() {
        if block.len() == 1 {
            continue; // a lone diagonal entry, already checked to be >= 0
        }
        let vars: Vec<usize> = block.iter().map(|&a| idx[a]).collect();
        semidefinite_cholesky(&vars, &entries[c], tol, scale, &mut m, names)?;
    }
    Ok(())
}

/// The semidefinite Cholesky `L L'` of the symmetric block on `vars` (its upper-triangle `entries` in
/// local indices), with zero pivots allowed when their column is (numerically) zero; `m` is scratch.
fn semidefinite_cholesky(
    vars: &[usize],
    entries: &[(usize, usize, f64)],
    tol: f64,
    scale: f64,
    m: &mut Vec<f64>,
    names: &[String],
) -> Result<()> {
    let k = vars.len();
    m.clear();
    m.resize(k * k, 0.0);
    for &(a, b, v) in entries {
        m[a * k + b] = v;
        m[b * k + a] = v;
    }
    for c in 0..k {
        let d = m[c * k + c];
        if d < -tol {
            return Err(MiqpError::NonConvex {
                reason: format!(
                    "P is not positive semidefinite (pivot at {} is {d:.3e})",
                    shown(&names[vars[c]], "x", vars[c])
                ),
            });
        }
        if d <= tol {
            for r in (c + 1)..k {
                if m[r * k + c].abs() > tol.max(1e-7 * scale) {
                    return Err(MiqpError::NonConvex {
                        reason: format!(
                            "P is not positive semidefinite (zero pivot at {} with coupling to {})",
                            shown(&names[vars[c]], "x", vars[c]),
                            shown(&names[vars[r]], "x", vars[r])
                        ),
                    });
                }
            }
            continue;
        }
        let s = d.sqrt();
        for r in c..k {
            m[r * k + c] /= s;
        }
        for r in (c + 1)..k {
            let lrc = m[r * k + c];
            if lrc == 0.0 {
                continue;
            }
            for cc in (c + 1)..=r {
                m[r * k + cc] -= lrc * m[cc * k + c];
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|j| format!("x[{j}]")).collect()
    }

    /// The upper triangle of `sum_k w_k (g_k' x)^2` (merged), for random sparse `g_k`.
    fn sum_of_squares(rng: &mut rand::rngs::StdRng, n: usize, terms: usize, per: usize) -> Vec<(usize, usize, f64)> {
        let mut dense = vec![0.0; n * n];
        for _ in 0..terms {
            let g: Vec<(usize, f64)> = (0..per)
                .map(|_| (rng.random_range(0..n), rng.random_range(-2.0..2.0)))
                .collect();
            for &(i, a) in &g {
                for &(j, b) in &g {
                    dense[i * n + j] += a * b;
                }
            }
        }
        let mut out = Vec::new();
        for j in 0..n {
            for i in 0..=j {
                if dense[i * n + j] != 0.0 {
                    out.push((i, j, dense[i * n + j]));
                }
            }
        }
        out
    }

    /// The old check: one factorisation of all the variables that appear in `P`.
    fn whole(n: usize, p: &[(usize, usize, f64)]) -> bool {
        let mut idx: Vec<usize> = p.iter().flat_map(|e| [e.0, e.1]).collect();
        idx.sort_unstable();
        idx.dedup();
        let mut pos = vec![0; n];
        for (a, &j) in idx.iter().enumerate() {
            pos[j] = a;
        }
        let entries: Vec<_> = p.iter().map(|&(i, j, v)| (pos[i], pos[j], v)).collect();
        let scale = p.iter().fold(0.0f64, |s, e| s.max(e.2.abs()));
        let tol = 1e-10 * scale * idx.len() as f64;
        semidefinite_cholesky(&idx, &entries, tol, scale, &mut Vec::new(), &names(n)).is_ok()
    }

    #[test]
    fn components_give_the_verdict_of_one_factorisation() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let (mut psd, mut not) = (0, 0);
        for case in 0..400 {
            let n = rng.random_range(2..30);
            let (terms, per) = (rng.random_range(1..8), rng.random_range(1..4));
            let mut p = sum_of_squares(&mut rng, n, terms, per);
            if case % 2 == 1 && !p.is_empty() {
                // subtract a little along one entry: often indefinite, sometimes still semidefinite
                let e = rng.random_range(0..p.len());
                p[e].2 -= rng.random_range(0.0..3.0);
                p.retain(|e| e.2 != 0.0);
            }
            if p.iter().any(|e| e.0 == e.1 && e.2 < 0.0) {
                continue; // the diagonal sign test, before either factorisation
            }
            let ok = check_convex(n, &p, &names(n)).is_ok();
            assert_eq!(ok, whole(n, &p), "case {case}: {p:?}");
            if ok {
                psd += 1;
            } else {
                not += 1;
            }
        }
        assert!(
            psd > 50 && not > 50,
            "both verdicts exercised: {psd} semidefinite, {not} not"
        );
    }

    #[test]
    fn an_indefinite_block_is_found_beside_semidefinite_ones() {
        // x0..x2 a semidefinite chain, x3 x4 indefinite [[1, 2], [2, 1]], x5 alone
        let p = vec![
            (0, 0, 2.0),
            (0, 1, -1.0),
            (1, 1, 2.0),
            (1, 2, -1.0),
            (2, 2, 2.0),
            (3, 3, 1.0),
            (3, 4, 2.0),
            (4, 4, 1.0),
            (5, 5, 1.0),
        ];
        let e = check_convex(6, &p, &names(6)).unwrap_err();
        assert!(e.to_string().contains("x[4]"), "{e}");
        let fine: Vec<_> = p.iter().copied().filter(|e| e.0 != 3 && e.0 != 4).collect();
        assert!(check_convex(6, &fine, &names(6)).is_ok());
    }
}

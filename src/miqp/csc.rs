//! Compressed-column assembly of a relaxation's matrices from triplets, in linear time.
//!
//! Clarabel's own [`CscMatrix::new_from_triplets`] sorts the triplets by column and row with a
//! comparison sort; on the planner's MPC steps (about 850 entries) that was about a fifth of laying
//! out a relaxation, for each search (BENCHMARKS.md, issue 6). [`from_triplets`] buckets the entries
//! by column (a counting sort, stable), orders each column's few entries by row (stable), and sums
//! repeated entries in input order: the same permutation and the same sums as clarabel's, so the
//! matrix is the same bit for bit (a test checks it against clarabel's on random triplets).

use clarabel::algebra::CscMatrix;

/// The `m x n` matrix with entries `v[k]` at `(i[k], j[k])`, repeated positions summed in input
/// order: equal, entry for entry, to `CscMatrix::new_from_triplets(m, n, i, j, v)`.
///
/// Linear in the number of entries when each column's entries come in row order (a relaxation's
/// rows are emitted one after another); otherwise each column is sorted on its own.
pub(crate) fn from_triplets(m: usize, n: usize, i: &[usize], j: &[usize], v: &[f64]) -> CscMatrix<f64> {
    assert!(
        i.len() == j.len() && j.len() == v.len(),
        "triplet arrays of different lengths"
    );
    let nnz = v.len();
    // counting sort by column, stable
    let mut colptr = vec![0usize; n + 1];
    for &c in j {
        colptr[c + 1] += 1;
    }
    for c in 0..n {
        colptr[c + 1] += colptr[c];
    }
    let mut next = colptr.clone();
    let mut order = vec![0usize; nnz];
    for (k, &c) in j.iter().enumerate() {
        order[next[c]] = k;
        next[c] += 1;
    }
    // each column by row, stable (already in order for row-by-row input)
    for c in 0..n {
        let col = &mut order[colptr[c]..colptr[c + 1]];
        if col.windows(2).any(|w| i[w[0]] > i[w[1]]) {
            col.sort_by_key(|&k| i[k]);
        }
    }
    // consolidate repeated rows within each column, summing in input order
    let mut rowval = Vec::with_capacity(nnz);
    let mut nzval = Vec::with_capacity(nnz);
    let mut out_ptr = vec![0usize; n + 1];
    for c in 0..n {
        let first = rowval.len();
        for &k in &order[colptr[c]..colptr[c + 1]] {
            if rowval.len() > first && rowval[rowval.len() - 1] == i[k] {
                let last = nzval.len() - 1;
                nzval[last] += v[k];
            } else {
                rowval.push(i[k]);
                nzval.push(v[k]);
            }
        }
        out_ptr[c + 1] = rowval.len();
    }
    CscMatrix::new(m, n, out_ptr, rowval, nzval)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    fn same(a: &CscMatrix<f64>, b: &CscMatrix<f64>) -> bool {
        a.m == b.m
            && a.n == b.n
            && a.colptr == b.colptr
            && a.rowval == b.rowval
            && a.nzval.iter().zip(&b.nzval).all(|(x, y)| x.to_bits() == y.to_bits())
            && a.nzval.len() == b.nzval.len()
    }

    #[test]
    fn equals_clarabels_assembly_bit_for_bit() {
        let mut rng = StdRng::seed_from_u64(7);
        for case in 0..300 {
            let (m, n) = (rng.random_range(1..40), rng.random_range(1..30));
            let nnz = rng.random_range(0..200);
            let row_by_row = case % 2 == 0;
            let mut t: Vec<(usize, usize, f64)> = (0..nnz)
                .map(|_| {
                    (
                        rng.random_range(0..m),
                        rng.random_range(0..n),
                        rng.random_range(-1e3..1e3),
                    )
                })
                .collect();
            if row_by_row {
                t.sort_by_key(|e| e.0);
            }
            let (i, j, v): (Vec<_>, Vec<_>, Vec<_>) = (
                t.iter().map(|e| e.0).collect(),
                t.iter().map(|e| e.1).collect(),
                t.iter().map(|e| e.2).collect(),
            );
            let ours = from_triplets(m, n, &i, &j, &v);
            let theirs = CscMatrix::new_from_triplets(m, n, i, j, v);
            assert!(same(&ours, &theirs), "case {case}: {ours:?} != {theirs:?}");
        }
    }

    #[test]
    fn repeated_entries_are_summed_and_empty_columns_kept() {
        // column 1 empty; (2, 0) given three times, out of row order
        let a = from_triplets(3, 3, &[2, 0, 2, 2, 1], &[0, 0, 0, 2, 0], &[1.0, 5.0, 2.0, 7.0, 0.5]);
        assert_eq!(a.colptr, vec![0, 3, 3, 4]);
        assert_eq!(a.rowval, vec![0, 1, 2, 2]);
        assert_eq!(a.nzval, vec![5.0, 0.5, 3.0, 7.0]);
        let empty = from_triplets(2, 2, &[], &[], &[]);
        assert_eq!(empty.colptr, vec![0, 0, 0]);
        assert!(empty.rowval.is_empty());
    }
}

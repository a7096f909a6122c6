//! The repair-rounding heuristic: round a node's relaxed binaries with the continuous part held fixed,
//! then flip binaries in violated rows while that lowers the total violation.
//!
//! Interior-point relaxations put binaries whose rows are slack near the middle of `[0, 1]` (the
//! analytic centre), so plain rounding often breaks rows that any choice of those binaries would have
//! satisfied. Repairing them with the continuous part fixed costs no convex solve; when it succeeds the
//! point is feasible and, if the binaries carry no cost, its objective equals the relaxation's, which
//! closes the node at once. The result is only a candidate: branch and bound accepts it after its own
//! feasibility check on the original problem.

use super::problem::LinearRow;

/// Precomputed row incidence of the binaries.
pub(crate) struct Repair {
    rows_of_bin: Vec<Vec<usize>>,
    slot_of_var: Vec<Option<usize>>,
}

impl Repair {
    /// `bins[k]` is the variable of binary slot `k`.
    pub(crate) fn new(num_vars: usize, rows: &[LinearRow], bins: &[usize]) -> Self {
        let mut slot_of_var = vec![None; num_vars];
        for (k, &j) in bins.iter().enumerate() {
            slot_of_var[j] = Some(k);
        }
        let mut rows_of_bin = vec![Vec::new(); bins.len()];
        for (r, row) in rows.iter().enumerate() {
            for &(j, _) in &row.coeffs {
                if let Some(k) = slot_of_var[j] {
                    rows_of_bin[k].push(r);
                }
            }
        }
        Repair {
            rows_of_bin,
            slot_of_var,
        }
    }

    /// Returns the repaired binary values (slot order) and the rows still violated by more than `tol`
    /// (scaled like `MiqpProblem::max_violation`); an empty list means every row holds. When a violated
    /// row has no binary at all, that row alone is returned.
    pub(crate) fn run(
        &self,
        rows: &[LinearRow],
        x: &[f64],
        bins: &[usize],
        lo: &[f64],
        hi: &[f64],
        tol: f64,
    ) -> (Vec<f64>, Vec<usize>) {
        let nb = bins.len();
        let mut val: Vec<f64> = (0..nb)
            .map(|k| {
                if lo[k] == hi[k] {
                    lo[k]
                } else {
                    x[bins[k]].round().clamp(0.0, 1.0)
                }
            })
            .collect();
        let value = |j: usize, val: &[f64]| match self.slot_of_var[j] {
            Some(k) => val[k],
            None => x[j],
        };
        let viol = |row: &LinearRow, act: f64| {
            let mut v: f64 = 0.0;
            if row.lower.is_finite() {
                v = v.max((row.lower - act) / (1.0 + row.lower.abs()) - tol);
            }
            if row.upper.is_finite() {
                v = v.max((act - row.upper) / (1.0 + row.upper.abs()) - tol);
            }
            v.max(0.0)
        };
        let mut act: Vec<f64> = rows
            .iter()
            .map(|r| r.coeffs.iter().map(|&(j, a)| a * value(j, &val)).sum())
            .collect();
        // only rows with a binary can change; rows without one are the relaxation's business
        let mut bad: Vec<usize> = (0..rows.len()).filter(|&r| viol(&rows[r], act[r]) > 0.0).collect();
        if let Some(&r) = bad
            .iter()
            .find(|&&r| rows[r].coeffs.iter().all(|&(j, _)| self.slot_of_var[j].is_none()))
        {
            return (val, vec![r]);
        }
        let mut iterations = 0;
        while let Some(&r) = bad.first() {
            iterations += 1;
            if iterations > 2 * nb + 10 {
                return (val, bad);
            }
            let mut best: Option<(usize, f64)> = None;
            for &(j, _) in &rows[r].coeffs {
                let Some(k) = self.slot_of_var[j] else {
                    continue;
                };
                if lo[k] == hi[k] {
                    continue;
                }
                let new = 1.0 - val[k];
                let delta: f64 = self.rows_of_bin[k]
                    .iter()
                    .map(|&rr| {
                        let a = rows[rr]
                            .coeffs
                            .iter()
                            .find(|&&(jj, _)| jj == j)
                            .map_or(0.0, |&(_, a)| a);
                        let na = act[rr] + a * (new - val[k]);
                        viol(&rows[rr], na) - viol(&rows[rr], act[rr])
                    })
                    .sum();
                if delta < 0.0 && best.is_none_or(|(_, d)| delta < d) {
                    best = Some((k, delta));
                }
            }
            let Some((k, _)) = best else {
                return (val, bad);
            };
            let j = bins[k];
            let new = 1.0 - val[k];
            for &rr in &self.rows_of_bin[k] {
                let a = rows[rr]
                    .coeffs
                    .iter()
                    .find(|&&(jj, _)| jj == j)
                    .map_or(0.0, |&(_, a)| a);
                act[rr] += a * (new - val[k]);
            }
            val[k] = new;
            bad.retain(|&rr| viol(&rows[rr], act[rr]) > 0.0);
            for &rr in &self.rows_of_bin[k] {
                if viol(&rows[rr], act[rr]) > 0.0 && !bad.contains(&rr) {
                    bad.push(rr);
                }
            }
        }
        (val, bad)
    }

    /// The binary slots that appear in `rows`.
    pub(crate) fn slots_in(&self, rows: &[LinearRow], which: &[usize]) -> Vec<usize> {
        let mut out: Vec<usize> = which
            .iter()
            .flat_map(|&r| rows[r].coeffs.iter().filter_map(|&(j, _)| self.slot_of_var[j]))
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repairs_a_cover_row() {
        // v0 + v1 >= 1, and p >= 2 v1 - ... : v1 may be 1 only if p >= 1 (p - v1 >= 0)
        let rows = vec![
            LinearRow {
                coeffs: vec![(1, 1.0), (2, 1.0)],
                lower: 1.0,
                upper: f64::INFINITY,
                name: "cover".into(),
            },
            LinearRow {
                coeffs: vec![(0, 1.0), (2, -1.0)],
                lower: 0.0,
                upper: f64::INFINITY,
                name: "face".into(),
            },
        ];
        let bins = [1, 2];
        let rep = Repair::new(3, &rows, &bins);
        // relaxation: p = 1, v = (0.4, 0.4): rounding gives (0, 0) which breaks the cover
        let (val, bad) = rep.run(&rows, &[1.0, 0.4, 0.4], &bins, &[0.0, 0.0], &[1.0, 1.0], 1e-9);
        assert!(bad.is_empty());
        // either binary may cover; the face row must hold for v1
        assert!(val[0] + val[1] >= 1.0 && 1.0 - val[1] >= 0.0, "{val:?}");
        // p = 0.5: only v0 can be 1
        let (val, bad) = rep.run(&rows, &[0.5, 0.4, 0.4], &bins, &[0.0, 0.0], &[1.0, 1.0], 1e-9);
        assert!(bad.is_empty());
        assert_eq!(val, vec![1.0, 0.0]);
        // v0 fixed to 0 and p = 0.5: impossible
        let (_, bad) = rep.run(&rows, &[0.5, 0.0, 0.4], &bins, &[0.0, 0.0], &[0.0, 1.0], 1e-9);
        assert!(!bad.is_empty());
        assert_eq!(rep.slots_in(&rows, &bad), vec![0, 1]);
    }
}

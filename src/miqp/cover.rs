//! Multiway branching on cover rows.
//!
//! A cover row `sum_{k in S} x_k >= 1` (or the one-hot `= 1`) over binaries says that at least one of
//! them is 1: on an MPC step, "some face of this obstacle separates the segment of step `t`", or "some
//! leg is used at step `t`". Branching on one of its binaries at a time wastes nodes: the down child
//! (`x_k = 0`) usually has its parent's bound, since the relaxation moves the weight to another face of
//! the same obstacle, and a chain of such children follows. Instead a node is split into one child per
//! free binary `k_i` of the row, in the order of their relaxed values: child `i` sets `x_{k_i} = 1` and
//! `x_{k_1} = ... = x_{k_{i-1}} = 0`. The children are disjoint and together hold every integer point
//! of the node (each has some `x_k = 1` in `S`), and each of them imposes a face, so every child's bound
//! can rise.
//!
//! It is off by default (`Settings::cover_branching`): measured with the planner's settings (no strong
//! branching), it needed more nodes on the `gen-mpc` instances (20 at horizon 10: 52374 nodes against
//! 35500, three more runs into a 20 s limit) and in the closed loop on the simple scene (`enumerate`:
//! 3242 against 2791, p99 29 against 21), and fewer only on the cluttered scene (`enumerate` 9934
//! against 12979, `binaries` 8748 against 14904) without a consistent gain in the p99 time per step.

use super::problem::LinearRow;

/// The cover rows of a problem, by binary slot.
pub(crate) struct Covers {
    /// Each cover row as its binary slots.
    rows: Vec<Vec<usize>>,
    /// The cover rows each slot belongs to.
    of_slot: Vec<Vec<usize>>,
}

impl Covers {
    /// Finds the rows whose every coefficient is 1 on a binary (`slot_of_var`) with lower side 1 (and
    /// upper side 1 or none).
    pub(crate) fn new(rows: &[LinearRow], slot_of_var: &dyn Fn(usize) -> Option<usize>, nb: usize) -> Self {
        let mut out = Covers {
            rows: Vec::new(),
            of_slot: vec![Vec::new(); nb],
        };
        for row in rows {
            if row.lower != 1.0 || !(row.upper == 1.0 || row.upper == f64::INFINITY) || row.coeffs.len() < 2 {
                continue;
            }
            let slots: Option<Vec<usize>> = row
                .coeffs
                .iter()
                .map(|&(j, a)| if a == 1.0 { slot_of_var(j) } else { None })
                .collect();
            if let Some(slots) = slots {
                let r = out.rows.len();
                for &k in &slots {
                    out.of_slot[k].push(r);
                }
                out.rows.push(slots);
            }
        }
        out
    }

    /// The free slots of a cover row holding slot `k` that no binary fixed to 1 satisfies yet, in
    /// descending order of their relaxed values `bx`, when there are at least two (else `None`).
    pub(crate) fn group(&self, k: usize, lo: &[f64], hi: &[f64], bx: &[f64]) -> Option<Vec<usize>> {
        for &r in &self.of_slot[k] {
            let row = &self.rows[r];
            if row.iter().any(|&s| lo[s] >= 1.0) {
                continue;
            }
            let mut free: Vec<usize> = row.iter().copied().filter(|&s| hi[s] > lo[s]).collect();
            if free.len() >= 2 {
                free.sort_by(|&a, &b| bx[b].total_cmp(&bx[a]).then(a.cmp(&b)));
                return Some(free);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_cover_rows_and_their_free_slots() {
        let rows = vec![
            LinearRow {
                coeffs: vec![(0, 1.0), (1, 1.0), (2, 1.0)],
                lower: 1.0,
                upper: f64::INFINITY,
                name: "cover".into(),
            },
            LinearRow {
                coeffs: vec![(0, 1.0), (3, -1.0)],
                lower: 1.0,
                upper: f64::INFINITY,
                name: "not a cover".into(),
            },
        ];
        let slot = |j: usize| (j < 3).then_some(j);
        let c = Covers::new(&rows, &slot, 3);
        assert_eq!(c.rows.len(), 1);
        let bx = [0.2, 0.5, 0.3];
        assert_eq!(c.group(0, &[0.0; 3], &[1.0; 3], &bx), Some(vec![1, 2, 0]));
        // slot 2 fixed to 0: two free slots left
        assert_eq!(c.group(0, &[0.0; 3], &[1.0, 1.0, 0.0], &bx), Some(vec![1, 0]));
        // slot 1 fixed to 1: the row already holds
        assert_eq!(c.group(0, &[0.0, 1.0, 0.0], &[1.0; 3], &bx), None);
    }
}

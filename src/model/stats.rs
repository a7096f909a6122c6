//! Sufficient statistics of a linear family's residuals.
//!
//! With `r_i = z_i - Phi_i psi` per residual block (block 0: the two linear-velocity rows with
//! `noise_v`; block 1: the angular row with `noise_w`), the sum of squares is
//! `SSR(psi) = S0 - 2 h^T psi + psi^T G psi` with `G = sum Phi^T Phi`, `h = sum Phi^T z`,
//! `S0 = sum |z|^2`. One pass over the rows builds them (in parallel, in a fixed reduction order so
//! the result does not depend on thread scheduling); every evaluation afterwards costs
//! `O(m^2)` for `m` monomials, whatever the number of rows.

use super::family::{DesignRow, DynFamily, Row, MAX_MONOMIALS};

/// Rows per leaf of the parallel reductions.
pub(crate) const CHUNK: usize = 4096;

/// `G`, `h`, `S0` for both residual blocks, and the number of transitions they summarise.
#[derive(Debug, Clone, PartialEq)]
pub struct SuffStats {
    m: usize,
    n: usize,
    g: [Vec<f64>; 2],
    h: [Vec<f64>; 2],
    s0: [f64; 2],
}

impl SuffStats {
    /// Empty statistics for `m` monomials.
    pub fn zeros(m: usize) -> Self {
        Self {
            m,
            n: 0,
            g: [vec![0.0; m * m], vec![0.0; m * m]],
            h: [vec![0.0; m], vec![0.0; m]],
            s0: [0.0; 2],
        }
    }

    /// Build from rows in one pass. `family` must be linear (`n_monomials` is `Some`).
    pub fn build(family: &dyn DynFamily, rows: &[Row]) -> Self {
        let m = family.n_monomials().unwrap_or(0);
        let mut s = build_rec(family, m, rows);
        s.symmetrize();
        s
    }

    /// Add another set of statistics (more rows of the same family): the online update.
    pub fn merge(&mut self, other: &SuffStats) {
        debug_assert_eq!(self.m, other.m);
        for b in 0..2 {
            for (a, o) in self.g[b].iter_mut().zip(&other.g[b]) {
                *a += o;
            }
            for (a, o) in self.h[b].iter_mut().zip(&other.h[b]) {
                *a += o;
            }
            self.s0[b] += other.s0[b];
        }
        self.n += other.n;
    }

    /// Number of monomials.
    pub fn monomials(&self) -> usize {
        self.m
    }

    /// Number of transitions summarised.
    pub fn transitions(&self) -> usize {
        self.n
    }

    /// `G` of block `b` (row-major `m x m`).
    pub fn g(&self, b: usize) -> &[f64] {
        &self.g[b]
    }

    /// `h` of block `b`.
    pub fn h(&self, b: usize) -> &[f64] {
        &self.h[b]
    }

    /// `S0` of block `b`.
    pub fn s0(&self, b: usize) -> f64 {
        self.s0[b]
    }

    /// The sums of squares of both blocks at `psi`, and their gradients with respect to `psi`.
    pub fn ssr(&self, psi: &[f64], dssr: &mut [[f64; MAX_MONOMIALS]; 2]) -> [f64; 2] {
        let m = self.m;
        let mut out = [0.0; 2];
        for b in 0..2 {
            let g = &self.g[b];
            let h = &self.h[b];
            let mut quad = 0.0;
            let mut lin = 0.0;
            for j in 0..m {
                let row = &g[j * m..(j + 1) * m];
                let gp: f64 = row.iter().zip(&psi[..m]).map(|(a, p)| a * p).sum();
                quad += psi[j] * gp;
                lin += h[j] * psi[j];
                dssr[b][j] = 2.0 * (gp - h[j]);
            }
            out[b] = self.s0[b] - 2.0 * lin + quad;
        }
        out
    }

    /// Add one design row.
    pub fn add_row(&mut self, d: &DesignRow) {
        let m = self.m;
        for (r, phi) in d.phi.iter().enumerate() {
            let b = usize::from(r == 2);
            let z = d.z[r];
            self.s0[b] += z * z;
            let g = &mut self.g[b];
            for j in 0..m {
                let pj = phi[j];
                if pj == 0.0 {
                    continue;
                }
                self.h[b][j] += pj * z;
                for k in j..m {
                    g[j * m + k] += pj * phi[k];
                }
            }
        }
        self.n += 1;
    }

    /// Fill the lower triangles of `G` from the upper ones (accumulation writes the upper only).
    pub(crate) fn symmetrize(&mut self) {
        let m = self.m;
        for g in &mut self.g {
            for j in 0..m {
                for k in 0..j {
                    g[j * m + k] = g[k * m + j];
                }
            }
        }
    }
}

fn build_rec(family: &dyn DynFamily, m: usize, rows: &[Row]) -> SuffStats {
    if rows.len() <= CHUNK {
        let mut s = SuffStats::zeros(m);
        family.add_to_stats(rows, &mut s);
        return s;
    }
    let mid = rows.len().div_ceil(CHUNK) / 2 * CHUNK;
    let (mut a, b) = rayon::join(
        || build_rec(family, m, &rows[..mid]),
        || build_rec(family, m, &rows[mid..]),
    );
    a.merge(&b);
    a
}

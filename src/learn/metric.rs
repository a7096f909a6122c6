//! The Euclidean metric of NUTS: a diagonal or a dense (full) inverse mass matrix `M^-1`, with the
//! kinetic energy `p^T M^-1 p / 2`, its gradient (the velocity `M^-1 p`), momentum draws `p ~ N(0, M)`
//! and Stan's windowed estimate of `M^-1` from warm-up draws (a covariance shrunk towards `1e-3 I`).
//!
//! For a dense metric `M^-1 = L L^T` (Cholesky) and a momentum is drawn as `p = L^-T z`, `z ~ N(0, I)`,
//! so that `Cov(p) = L^-T L^-1 = M`. Nothing here allocates after construction: the leapfrog step
//! and the momentum draw work in the caller's buffers.

use rand::Rng;
use rand_distr::StandardNormal;

/// Which kind of mass matrix NUTS adapts during warm-up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MassMatrix {
    /// A diagonal matrix from the variance of each coordinate (Stan's default).
    #[default]
    Diag,
    /// A full matrix from the covariance of the warm-up draws (Stan's `dense_e`).
    Dense,
}

/// An inverse mass matrix in use by the sampler.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Metric {
    /// Diagonal of `M^-1`.
    Diag(Vec<f64>),
    /// `M^-1` row-major (`cov`) and its lower Cholesky factor row-major (`chol`).
    Dense {
        /// `M^-1`, row-major.
        cov: Vec<f64>,
        /// Lower triangular `L` with `L L^T = M^-1`, row-major.
        chol: Vec<f64>,
    },
}

impl Metric {
    /// A dense metric from a row-major symmetric positive definite `M^-1`; `None` if not positive definite.
    pub(crate) fn dense(cov: Vec<f64>) -> Option<Self> {
        let chol = cholesky(&cov)?;
        Some(Metric::Dense { cov, chol })
    }

    /// The diagonal of `M^-1`.
    pub(crate) fn diagonal(&self) -> Vec<f64> {
        match self {
            Metric::Diag(m) => m.clone(),
            Metric::Dense { cov, .. } => {
                let n = dim_of(cov);
                (0..n).map(|i| cov[i * n + i]).collect()
            }
        }
    }

    /// Kinetic energy `p^T M^-1 p / 2`.
    pub(crate) fn kinetic(&self, p: &[f64]) -> f64 {
        match self {
            Metric::Diag(m) => p.iter().zip(m).map(|(p, m)| 0.5 * m * p * p).sum(),
            Metric::Dense { cov, .. } => {
                let n = p.len();
                let mut k = 0.0;
                for i in 0..n {
                    k += p[i] * row_dot(&cov[i * n..(i + 1) * n], p);
                }
                0.5 * k
            }
        }
    }

    /// Writes the velocity `M^-1 p` (the gradient of the kinetic energy) into `out`.
    pub(crate) fn velocity(&self, p: &[f64], out: &mut [f64]) {
        match self {
            Metric::Diag(m) => {
                for ((o, p), m) in out.iter_mut().zip(p).zip(m) {
                    *o = m * p;
                }
            }
            Metric::Dense { cov, .. } => {
                let n = p.len();
                for (i, o) in out.iter_mut().enumerate() {
                    *o = row_dot(&cov[i * n..(i + 1) * n], p);
                }
            }
        }
    }

    /// `q += eps * M^-1 p`, without a buffer.
    pub(crate) fn drift(&self, q: &mut [f64], p: &[f64], eps: f64) {
        match self {
            Metric::Diag(m) => {
                for ((q, p), m) in q.iter_mut().zip(p).zip(m) {
                    *q += eps * m * p;
                }
            }
            Metric::Dense { cov, .. } => {
                let n = p.len();
                for (i, q) in q.iter_mut().enumerate() {
                    *q += eps * row_dot(&cov[i * n..(i + 1) * n], p);
                }
            }
        }
    }

    /// Draws a momentum `p ~ N(0, M)` into `p`.
    pub(crate) fn sample_momentum<R: Rng>(&self, rng: &mut R, p: &mut [f64]) {
        match self {
            Metric::Diag(m) => {
                for (p, m) in p.iter_mut().zip(m) {
                    let z: f64 = rng.sample(StandardNormal);
                    *p = z / m.sqrt();
                }
            }
            Metric::Dense { chol, .. } => {
                for p in p.iter_mut() {
                    *p = rng.sample(StandardNormal);
                }
                // back substitution: L^T p = z, in place (p[j > i] are final, p[i] still holds z[i])
                let n = p.len();
                for i in (0..n).rev() {
                    let mut s = p[i];
                    for j in i + 1..n {
                        s -= chol[j * n + i] * p[j];
                    }
                    p[i] = s / chol[i * n + i];
                }
            }
        }
    }
}

fn dim_of(cov: &[f64]) -> usize {
    (cov.len() as f64).sqrt().round() as usize
}

fn row_dot(row: &[f64], p: &[f64]) -> f64 {
    row.iter().zip(p).map(|(a, b)| a * b).sum()
}

/// Lower Cholesky factor of a row-major symmetric matrix; `None` unless positive definite.
pub(crate) fn cholesky(a: &[f64]) -> Option<Vec<f64>> {
    let n = dim_of(a);
    if n * n != a.len() {
        return None;
    }
    let mut l = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            if i == j {
                if !(s > 0.0 && s.is_finite()) {
                    return None;
                }
                l[i * n + i] = s.sqrt();
            } else {
                l[i * n + j] = s / l[j * n + j];
            }
        }
    }
    Some(l)
}

/// Welford's running mean and (co)variance of a warm-up window, with Stan's regularised estimate.
pub(crate) struct WindowEstimator {
    kind: MassMatrix,
    n: usize,
    mean: Vec<f64>,
    /// Sums of squared deviations: `dim` for a diagonal, `dim * dim` row-major for a dense metric.
    m2: Vec<f64>,
    delta: Vec<f64>,
}

impl WindowEstimator {
    /// An empty window over `dim` coordinates.
    pub(crate) fn new(kind: MassMatrix, dim: usize) -> Self {
        let m2 = match kind {
            MassMatrix::Diag => dim,
            MassMatrix::Dense => dim * dim,
        };
        Self {
            kind,
            n: 0,
            mean: vec![0.0; dim],
            m2: vec![0.0; m2],
            delta: vec![0.0; dim],
        }
    }

    /// Adds a draw.
    #[allow(clippy::needless_range_loop)] // index arithmetic over three arrays
    pub(crate) fn add(&mut self, x: &[f64]) {
        self.n += 1;
        let n = self.n as f64;
        let dim = x.len();
        for k in 0..dim {
            self.delta[k] = x[k] - self.mean[k];
            self.mean[k] += self.delta[k] / n;
        }
        match self.kind {
            MassMatrix::Diag => {
                for k in 0..dim {
                    self.m2[k] += self.delta[k] * (x[k] - self.mean[k]);
                }
            }
            MassMatrix::Dense => {
                for i in 0..dim {
                    for j in 0..dim {
                        self.m2[i * dim + j] += self.delta[i] * (x[j] - self.mean[j]);
                    }
                }
            }
        }
    }

    /// Stan's estimate `n / (n + 5) * S + 1e-3 * 5 / (n + 5) * I` of `M^-1` from the window's sample
    /// (co)variance `S`, and the window emptied. `None` (window still emptied) if a dense estimate is
    /// not positive definite.
    pub(crate) fn finish(&mut self) -> Option<Metric> {
        let n = self.n as f64;
        let dim = self.mean.len();
        let (a, b) = (n / (n + 5.0), 1e-3 * (5.0 / (n + 5.0)));
        let scale = 1.0 / (n - 1.0).max(1.0);
        let out = match self.kind {
            MassMatrix::Diag => Some(Metric::Diag(self.m2.iter().map(|m2| a * m2 * scale + b).collect())),
            MassMatrix::Dense => {
                let mut cov: Vec<f64> = self.m2.iter().map(|m2| a * m2 * scale).collect();
                for i in 0..dim {
                    for j in 0..i {
                        // symmetrise exactly
                        let s = 0.5 * (cov[i * dim + j] + cov[j * dim + i]);
                        cov[i * dim + j] = s;
                        cov[j * dim + i] = s;
                    }
                    cov[i * dim + i] += b;
                }
                Metric::dense(cov)
            }
        };
        self.n = 0;
        self.mean.iter_mut().for_each(|m| *m = 0.0);
        self.m2.iter_mut().for_each(|m| *m = 0.0);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn example() -> Metric {
        // a correlated 3-D covariance
        let cov = vec![4.0, 1.8, -0.2, 1.8, 1.0, 0.05, -0.2, 0.05, 0.25];
        Metric::dense(cov).unwrap()
    }

    #[test]
    fn dense_kinetic_gradient_matches_finite_differences() {
        let m = example();
        let p = [0.3, -1.2, 2.0];
        let mut v = [0.0; 3];
        m.velocity(&p, &mut v);
        let h = 1e-6;
        for i in 0..3 {
            let (mut a, mut b) = (p, p);
            a[i] += h;
            b[i] -= h;
            let fd = (m.kinetic(&a) - m.kinetic(&b)) / (2.0 * h);
            assert!((fd - v[i]).abs() < 1e-7, "coordinate {i}: fd {fd} vs {}", v[i]);
        }
        let mut q = [1.0, 2.0, 3.0];
        m.drift(&mut q, &p, 0.5);
        for i in 0..3 {
            assert!((q[i] - (1.0 + i as f64) - 0.5 * v[i]).abs() < 1e-12);
        }
        // the diagonal metric agrees with the dense one on a diagonal matrix
        let d = Metric::Diag(vec![4.0, 1.0, 0.25]);
        let dd = Metric::dense(vec![4.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.25]).unwrap();
        assert!((d.kinetic(&p) - dd.kinetic(&p)).abs() < 1e-12);
    }

    #[test]
    fn dense_momentum_is_l_inverse_transpose_z() {
        // p = L^-T z  <=>  L^T p = z, so p^T M^-1 p = p^T L L^T p = z^T z
        let m = example();
        let Metric::Dense { chol, .. } = &m else { unreachable!() };
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let mut p = [0.0; 3];
        m.sample_momentum(&mut rng, &mut p);
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let z: Vec<f64> = (0..3).map(|_| rng.sample(StandardNormal)).collect();
        for i in 0..3 {
            let lt_p: f64 = (i..3).map(|j| chol[j * 3 + i] * p[j]).sum();
            assert!((lt_p - z[i]).abs() < 1e-12, "row {i}: {lt_p} vs {}", z[i]);
        }
        let zz: f64 = z.iter().map(|z| z * z).sum();
        assert!((2.0 * m.kinetic(&p) - zz).abs() < 1e-10);
    }

    #[test]
    fn cholesky_rejects_indefinite_and_estimator_regularises() {
        assert!(cholesky(&[1.0, 2.0, 2.0, 1.0]).is_none());
        let mut w = WindowEstimator::new(MassMatrix::Dense, 2);
        for x in [[0.0, 0.0], [1.0, 2.0], [2.0, 4.0], [3.0, 6.0]] {
            w.add(&x);
        }
        // the sample covariance is singular ([[5/3, 10/3], [10/3, 20/3]]); the shrinkage makes it definite
        let Some(Metric::Dense { cov, .. }) = w.finish() else {
            panic!("not definite")
        };
        let (a, b) = (4.0 / 9.0, 1e-3 * 5.0 / 9.0);
        let want = [a * 5.0 / 3.0 + b, a * 10.0 / 3.0, a * 10.0 / 3.0, a * 20.0 / 3.0 + b];
        for (c, w) in cov.iter().zip(want) {
            assert!((c - w).abs() < 1e-12, "{cov:?}");
        }
    }
}

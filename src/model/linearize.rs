//! Linearised dynamics for the planner: `s_{k+1} ~ A_k s_k + B_k u_k + d_k` around a nominal
//! `(s_k, u_k)`, with the grasp point fixed in the object frame (so it turns with the heading:
//! `g = p + R(theta) g_obj`). Exact Jacobians by forward-mode dual numbers through the family's
//! `next_velocity` (8 directions: the 6 states and the 2 force components).

use super::dual::{Dual8, Scalar};
use super::family::DynFamily;
use nalgebra::{SMatrix, SVector};

/// One step's affine model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearization {
    /// `d s_{k+1} / d s_k`.
    pub a: SMatrix<f64, 6, 6>,
    /// `d s_{k+1} / d u_k`.
    pub b: SMatrix<f64, 6, 2>,
    /// `f(s_k, u_k) - A_k s_k - B_k u_k`.
    pub d: SVector<f64, 6>,
}

/// The world grasp point of an object-frame point at state `s`.
pub fn grasp_world<T: Scalar>(s: &[T; 6], grasp_obj: [f64; 2]) -> [T; 2] {
    let (st, ct) = (s[2].sin(), s[2].cos());
    [
        s[0] + ct * grasp_obj[0] - st * grasp_obj[1],
        s[1] + st * grasp_obj[0] + ct * grasp_obj[1],
    ]
}

pub(crate) fn linearize_step(
    family: &dyn DynFamily,
    theta: &[f64],
    s: &[f64; 6],
    u: [f64; 2],
    grasp_obj: [f64; 2],
    dt: f64,
) -> Linearization {
    let nd = family.n_dyn();
    let th: Vec<Dual8> = theta[..nd].iter().map(|&t| Dual8::constant(t)).collect();
    let sd: [Dual8; 6] = std::array::from_fn(|k| Dual8::var(s[k], k));
    let ud: [Dual8; 2] = [Dual8::var(u[0], 6), Dual8::var(u[1], 7)];
    let g = grasp_world(&sd, grasp_obj);
    let v = family.next_velocity_dual(&th, &sd, &ud, &g, dt);
    let next = [
        sd[0] + sd[3] * dt,
        sd[1] + sd[4] * dt,
        sd[2] + sd[5] * dt,
        v[0],
        v[1],
        v[2],
    ];
    let mut a = SMatrix::<f64, 6, 6>::zeros();
    let mut b = SMatrix::<f64, 6, 2>::zeros();
    let mut f = SVector::<f64, 6>::zeros();
    for (i, n) in next.iter().enumerate() {
        f[i] = n.re;
        for j in 0..6 {
            a[(i, j)] = n.eps[j];
        }
        b[(i, 0)] = n.eps[6];
        b[(i, 1)] = n.eps[7];
    }
    let d = f - a * SVector::<f64, 6>::from_column_slice(s) - b * SVector::<f64, 2>::new(u[0], u[1]);
    Linearization { a, b, d }
}

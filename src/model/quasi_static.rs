//! Family `quasi_static` (the authors' "friction only" model, for objects without wheels): velocity
//! follows force with no inertia,
//! `thetadot = ((g - p - r_c) x u) / mu_theta`,
//! `v = -thetadot J r_c - R(theta) diag(1/mu_x, 1/mu_y) R(theta)^T u`, `r_c = R(theta) c`.
//!
//! Dynamics parameters `(c_x, c_y, mu_x, mu_y, mu_theta)`. In the simulator and the likelihood the
//! velocity of row `i + 1` is this function of row `i`'s pose, force and grasp point (explicit Euler:
//! the pose of row `i + 1` integrates row `i`'s velocity).
//!
//! ## Linear structure (in `1/mu`)
//! With `e = 1/mu_theta`, `a_x = 1/mu_x`, `a_y = 1/mu_y`, and in the object frame of row `i`
//! (`u' = R^T u`, `tau0 = (g - p) x u`):
//! `omega+ = e tau0 - e c_x u'_y + e c_y u'_x`,
//! `v'+ = (omega+ c_y - a_x u'_x, -omega+ c_x - a_y u'_y)`,
//! so the residual `z - Phi psi` with `z = (R^T v_{i+1}, thetadot_{i+1})` is linear in the
//! 8 monomials `e, e c_x, e c_y, e c_x^2, e c_x c_y, e c_y^2, a_x, a_y`.

use super::dual::Scalar;
use super::family::{to_body, DesignRow, Family, Monomials, Row, MAX_DYN};
use crate::describe::{ModelFamily, ParamInfo};

/// The `quasi_static` family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct QuasiStatic;

const NAMES: [&str; 8] = ["e", "e c_x", "e c_y", "e c_x^2", "e c_x c_y", "e c_y^2", "a_x", "a_y"];

impl Family for QuasiStatic {
    fn name(&self) -> &'static str {
        ModelFamily::QuasiStatic.name()
    }

    fn parameters(&self) -> &'static [ParamInfo] {
        ModelFamily::QuasiStatic.parameters()
    }

    fn next_velocity<T: Scalar>(&self, th: &[T], s: &[T; 6], u: &[T; 2], g: &[T; 2], _dt: f64) -> [T; 3] {
        let (cx, cy, mx, my, mth) = (th[0], th[1], th[2], th[3], th[4]);
        let (st, ct) = (s[2].sin(), s[2].cos());
        let rc = [ct * cx - st * cy, st * cx + ct * cy];
        let arm = [g[0] - s[0] - rc[0], g[1] - s[1] - rc[1]];
        let om = (arm[0] * u[1] - arm[1] * u[0]) / mth;
        let uo = [ct * u[0] + st * u[1], ct * u[1] - st * u[0]];
        let fo = [uo[0] / mx, uo[1] / my];
        let fw = [ct * fo[0] - st * fo[1], st * fo[0] + ct * fo[1]];
        // -omega J r_c = -omega (-r_c.y, r_c.x)
        [om * rc[1] - fw[0], -(om * rc[0]) - fw[1], om]
    }

    fn n_monomials(&self) -> Option<usize> {
        Some(NAMES.len())
    }

    fn monomial_names(&self) -> &'static [&'static str] {
        &NAMES
    }

    fn monomials(&self, th: &[f64], out: &mut Monomials) {
        let (cx, cy, mx, my, mth) = (th[0], th[1], th[2], th[3], th[4]);
        let (e, ax, ay) = (1.0 / mth, 1.0 / mx, 1.0 / my);
        let (de, dax, day) = (-e * e, -ax * ax, -ay * ay);
        // parameter indices: 0 cx, 1 cy, 2 mu_x, 3 mu_y, 4 mu_theta
        let rows: [(f64, [f64; 5]); 8] = [
            (e, [0.0, 0.0, 0.0, 0.0, de]),
            (e * cx, [e, 0.0, 0.0, 0.0, de * cx]),
            (e * cy, [0.0, e, 0.0, 0.0, de * cy]),
            (e * cx * cx, [2.0 * e * cx, 0.0, 0.0, 0.0, de * cx * cx]),
            (e * cx * cy, [e * cy, e * cx, 0.0, 0.0, de * cx * cy]),
            (e * cy * cy, [0.0, 2.0 * e * cy, 0.0, 0.0, de * cy * cy]),
            (ax, [0.0, 0.0, dax, 0.0, 0.0]),
            (ay, [0.0, 0.0, 0.0, day, 0.0]),
        ];
        for (k, (v, d)) in rows.into_iter().enumerate() {
            out.psi[k] = v;
            out.jac[k] = [0.0; MAX_DYN];
            out.jac[k][..5].copy_from_slice(&d);
        }
    }

    fn design_row(&self, row: &Row, out: &mut DesignRow) {
        let s = &row.state;
        let [ct, st] = row.heading;
        let u = to_body(ct, st, row.force);
        let d = [row.grasp[0] - s[0], row.grasp[1] - s[1]];
        let tau0 = d[0] * row.force[1] - d[1] * row.force[0];
        let vn = to_body(ct, st, [row.next[0], row.next[1]]);
        out.z = [vn[0], vn[1], row.next[2]];
        let [px, py, pw] = &mut out.phi;
        // x': omega+ c_y - a_x u'_x
        px[2] = tau0;
        px[4] = -u[1];
        px[5] = u[0];
        px[6] = -u[0];
        // y': -omega+ c_x - a_y u'_y
        py[1] = -tau0;
        py[3] = u[1];
        py[4] = -u[0];
        py[7] = -u[1];
        // theta
        pw[0] = tau0;
        pw[1] = -u[1];
        pw[2] = u[0];
    }
}

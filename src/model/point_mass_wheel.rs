//! Family `point_mass_on_wheel`: a point mass on one virtual wheel at the centre of mass, with
//! anisotropic viscous friction `K = R(alpha) diag(mu_x, mu_y) R(alpha)^T` (MODEL.md).
//!
//! Dynamics parameters `(m, I, c_x, c_y, mu_x, mu_y, alpha)`; intermediate quantities
//! `q = (w, b, c_x, c_y, k11, k12, k22)` with `w = 1/m`, `b = 1/I`.
//!
//! Kinematics:
//! - `rigid` (default): `a = a_c - thetaddot J r_c + thetadot^2 r_c`, torque arm `g - p - R(theta) c`;
//! - `lumped` (the authors' code, `Scripts/Models.py`): `a = a_c`, torque arm `g - p - c` with `c`
//!   *not* rotated; the friction still acts on `v_c = v + thetadot J R(theta) c`, as in their code.
//!
//! ## Linear structure
//! In the object frame of row `i` (`v' = R^T v`, `u' = R^T u`, `tau0 = (g - p) x u`, `omega =
//! thetadot`) the velocity change is `dt * Phi psi`.
//!
//! Rigid, 16 monomials (MODEL.md's list, with `b c_x`, `b c_y` shared by both blocks):
//! `w, w k11, w k12, w k22, w k11 c_y, w k12 c_x, w k12 c_y, w k22 c_x, c_x, c_y, b c_x, b c_y,
//! b c_x^2, b c_x c_y, b c_y^2, b`.
//!
//! Lumped, 11 monomials: `w, w k11, w k12, w k22, w k11 c_y, w k12 c_x, w k12 c_y, w k22 c_x, b,
//! b c_x, b c_y` (the angular row uses the *world* force for the `c x u` term, since `c` is not
//! rotated).

use super::dual::Scalar;
use super::family::{to_body, DesignRow, Family, Monomials, Row, MAX_DYN};
use crate::describe::{Kinematics, ModelFamily, ParamInfo};

/// The `point_mass_on_wheel` family with its kinematics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PointMassWheel {
    /// Rigid (default) or lumped.
    pub kinematics: Kinematics,
}

const RIGID_NAMES: [&str; 16] = [
    "w",
    "w k11",
    "w k12",
    "w k22",
    "w k11 c_y",
    "w k12 c_x",
    "w k12 c_y",
    "w k22 c_x",
    "c_x",
    "c_y",
    "b c_x",
    "b c_y",
    "b c_x^2",
    "b c_x c_y",
    "b c_y^2",
    "b",
];
const LUMPED_NAMES: [&str; 11] = [
    "w",
    "w k11",
    "w k12",
    "w k22",
    "w k11 c_y",
    "w k12 c_x",
    "w k12 c_y",
    "w k22 c_x",
    "b",
    "b c_x",
    "b c_y",
];

impl PointMassWheel {
    /// The family with the given kinematics.
    pub fn new(kinematics: Kinematics) -> Self {
        Self { kinematics }
    }
}

/// `(k11, k12, k22)` of `R(alpha) diag(mu_x, mu_y) R(alpha)^T`.
pub fn friction_matrix<T: Scalar>(mu_x: T, mu_y: T, alpha: T) -> (T, T, T) {
    let (ca, sa) = (alpha.cos(), alpha.sin());
    (
        mu_x * ca * ca + mu_y * sa * sa,
        (mu_x - mu_y) * ca * sa,
        mu_x * sa * sa + mu_y * ca * ca,
    )
}

impl Family for PointMassWheel {
    fn name(&self) -> &'static str {
        ModelFamily::PointMassOnWheel.name()
    }

    fn parameters(&self) -> &'static [ParamInfo] {
        ModelFamily::PointMassOnWheel.parameters()
    }

    fn next_velocity<T: Scalar>(&self, th: &[T], s: &[T; 6], u: &[T; 2], g: &[T; 2], dt: f64) -> [T; 3] {
        let (m, inertia, cx, cy) = (th[0], th[1], th[2], th[3]);
        let (k11, k12, k22) = friction_matrix(th[4], th[5], th[6]);
        let (st, ct) = (s[2].sin(), s[2].cos());
        let rc = [ct * cx - st * cy, st * cx + ct * cy];
        let om = s[5];
        let vc = [s[3] - om * rc[1], s[4] + om * rc[0]];
        // friction in the object frame, rotated back to the world
        let vo = [ct * vc[0] + st * vc[1], ct * vc[1] - st * vc[0]];
        let fo = [-(k11 * vo[0] + k12 * vo[1]), -(k12 * vo[0] + k22 * vo[1])];
        let ff = [ct * fo[0] - st * fo[1], st * fo[0] + ct * fo[1]];
        let arm = match self.kinematics {
            Kinematics::Rigid => [g[0] - s[0] - rc[0], g[1] - s[1] - rc[1]],
            Kinematics::Lumped => [g[0] - s[0] - cx, g[1] - s[1] - cy],
        };
        let thdd = (arm[0] * u[1] - arm[1] * u[0]) / inertia;
        let ac = [(u[0] + ff[0]) / m, (u[1] + ff[1]) / m];
        let a = match self.kinematics {
            Kinematics::Rigid => [
                ac[0] + thdd * rc[1] + om * om * rc[0],
                ac[1] - thdd * rc[0] + om * om * rc[1],
            ],
            Kinematics::Lumped => ac,
        };
        [s[3] + a[0] * dt, s[4] + a[1] * dt, om + thdd * dt]
    }

    fn n_monomials(&self) -> Option<usize> {
        Some(self.monomial_names().len())
    }

    fn monomial_names(&self) -> &'static [&'static str] {
        match self.kinematics {
            Kinematics::Rigid => &RIGID_NAMES,
            Kinematics::Lumped => &LUMPED_NAMES,
        }
    }

    fn monomials(&self, th: &[f64], out: &mut Monomials) {
        let (m, inertia, cx, cy, mx, my, al) = (th[0], th[1], th[2], th[3], th[4], th[5], th[6]);
        let (w, b) = (1.0 / m, 1.0 / inertia);
        let (k11, k12, k22) = friction_matrix(mx, my, al);
        // dq/dtheta for q = (w, b, cx, cy, k11, k12, k22)
        let (ca, sa) = (al.cos(), al.sin());
        let (c2, s2) = ((2.0 * al).cos(), (2.0 * al).sin());
        let mut dq = [[0.0; 7]; 7];
        dq[0][0] = -w * w;
        dq[1][1] = -b * b;
        dq[2][2] = 1.0;
        dq[3][3] = 1.0;
        dq[4] = [0.0, 0.0, 0.0, 0.0, ca * ca, sa * sa, (my - mx) * s2];
        dq[5] = [0.0, 0.0, 0.0, 0.0, ca * sa, -ca * sa, (mx - my) * c2];
        dq[6] = [0.0, 0.0, 0.0, 0.0, sa * sa, ca * ca, (mx - my) * s2];
        // psi and d psi / dq, monomial by monomial: value and its partials (q index, partial)
        const W: usize = 0;
        const B: usize = 1;
        const CX: usize = 2;
        const CY: usize = 3;
        const K11: usize = 4;
        const K12: usize = 5;
        const K22: usize = 6;
        let mut k = 0;
        let mut put = |v: f64, parts: &[(usize, f64)]| {
            out.psi[k] = v;
            out.jac[k] = [0.0; MAX_DYN];
            for &(qi, d) in parts {
                for j in 0..7 {
                    out.jac[k][j] += d * dq[qi][j];
                }
            }
            k += 1;
        };
        put(w, &[(W, 1.0)]);
        put(w * k11, &[(W, k11), (K11, w)]);
        put(w * k12, &[(W, k12), (K12, w)]);
        put(w * k22, &[(W, k22), (K22, w)]);
        put(w * k11 * cy, &[(W, k11 * cy), (K11, w * cy), (CY, w * k11)]);
        put(w * k12 * cx, &[(W, k12 * cx), (K12, w * cx), (CX, w * k12)]);
        put(w * k12 * cy, &[(W, k12 * cy), (K12, w * cy), (CY, w * k12)]);
        put(w * k22 * cx, &[(W, k22 * cx), (K22, w * cx), (CX, w * k22)]);
        match self.kinematics {
            Kinematics::Rigid => {
                put(cx, &[(CX, 1.0)]);
                put(cy, &[(CY, 1.0)]);
                put(b * cx, &[(B, cx), (CX, b)]);
                put(b * cy, &[(B, cy), (CY, b)]);
                put(b * cx * cx, &[(B, cx * cx), (CX, 2.0 * b * cx)]);
                put(b * cx * cy, &[(B, cx * cy), (CX, b * cy), (CY, b * cx)]);
                put(b * cy * cy, &[(B, cy * cy), (CY, 2.0 * b * cy)]);
                put(b, &[(B, 1.0)]);
            }
            Kinematics::Lumped => {
                put(b, &[(B, 1.0)]);
                put(b * cx, &[(B, cx), (CX, b)]);
                put(b * cy, &[(B, cy), (CY, b)]);
            }
        }
    }

    fn design_row(&self, row: &Row, out: &mut DesignRow) {
        let s = &row.state;
        let [ct, st] = row.heading;
        let v = to_body(ct, st, [s[3], s[4]]);
        let u = to_body(ct, st, row.force);
        let d = [row.grasp[0] - s[0], row.grasp[1] - s[1]];
        let tau0 = d[0] * row.force[1] - d[1] * row.force[0];
        let om = s[5];
        let dv = to_body(ct, st, [row.next[0] - s[3], row.next[1] - s[4]]);
        out.z = [dv[0], dv[1], row.next[2] - om];
        // every entry scaled by dt; the same entries are written on every row
        let dt = row.dt;
        let (ux, uy, vx, vy, w, w2, t0) = (
            u[0] * dt,
            u[1] * dt,
            v[0] * dt,
            v[1] * dt,
            om * dt,
            om * om * dt,
            tau0 * dt,
        );
        let [px, py, pw] = &mut out.phi;
        px[0] = ux;
        px[1] = -vx;
        px[2] = -vy;
        px[4] = w;
        px[5] = -w;
        py[0] = uy;
        py[2] = -vx;
        py[3] = -vy;
        py[6] = w;
        py[7] = -w;
        match self.kinematics {
            Kinematics::Rigid => {
                px[8] = w2;
                px[11] = t0;
                px[13] = -uy;
                px[14] = ux;
                py[9] = w2;
                py[10] = -t0;
                py[12] = uy;
                py[13] = -ux;
                pw[15] = t0;
                pw[10] = -uy;
                pw[11] = ux;
            }
            Kinematics::Lumped => {
                pw[8] = t0;
                pw[9] = -row.force[1] * dt;
                pw[10] = row.force[0] * dt;
            }
        }
    }
}

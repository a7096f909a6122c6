//! The exact one-step simulator (explicit Euler, MODEL.md).

use super::family::DynFamily;

/// One explicit-Euler step of `family`: `p+ = p + dt v`, `theta+ = theta + dt thetadot`, velocity
/// from [`super::Family::next_velocity`]. `theta` holds at least the dynamics parameters.
pub fn step_with(
    family: &dyn DynFamily,
    theta: &[f64],
    s: &[f64; 6],
    force: [f64; 2],
    grasp: [f64; 2],
    dt: f64,
) -> [f64; 6] {
    let v = family.next_velocity_f64(&theta[..family.n_dyn()], s, &force, &grasp, dt);
    [s[0] + dt * s[3], s[1] + dt * s[4], s[2] + dt * s[5], v[0], v[1], v[2]]
}

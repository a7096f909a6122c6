//! The speed limits of each horizon step and the boxes they confine the states to: the per-step
//! limits ([`step_limit`], widened for an object that starts faster), the reach of `t` steps, the box
//! `p(t)` is confined to, and the big-M of an obstacle face over such a box.

use super::OptTrajSpec;

/// The speed limit of horizon step `t` (`1..=h`, the motion from `xi(t-1)` to `xi(t)` and the velocity
/// state `xi(t)`): `limit`, or when the object starts faster, `start` tapered linearly to `limit`:
/// `max(limit, start (1 - (t - 1) / h))`.
pub fn step_limit(limit: f64, start: f64, t: usize, h: usize) -> f64 {
    let f = 1.0 - (t.saturating_sub(1)) as f64 / h.max(1) as f64;
    limit.max(start.abs() * f)
}

/// The translational and rotational speed limits of step `t` for `spec` (see [`step_limit`]).
pub(super) fn limits(spec: &OptTrajSpec, t: usize) -> (f64, f64) {
    let h = spec.a.len();
    let v0 = spec.start[3].hypot(spec.start[4]);
    (
        step_limit(spec.v_max, v0, t, h),
        step_limit(spec.omega_max, spec.start[5], t, h),
    )
}

/// How far the object can get in `t` steps: `(dT sum_k v_k, dT sum_k omega_k)` over steps `1..=t`.
pub(super) fn reach(spec: &OptTrajSpec, t: usize) -> (f64, f64) {
    (1..=t).fold((0.0, 0.0), |(r, a), k| {
        let (v, w) = limits(spec, k);
        (r + v * spec.dt, a + w * spec.dt)
    })
}

/// The box `p(t)` is confined to: the room box (widened to hold the start) and the reach of `t` steps.
pub(super) fn step_box(spec: &OptTrajSpec, t: usize) -> ([f64; 2], [f64; 2]) {
    let (lo, hi, _) = step_box_sides(spec, t);
    (lo, hi)
}

/// [`step_box`], and per axis whether its lower and upper sides are the reach's rather than the
/// room's (the octagon rows, chained from the start, imply those).
pub(super) fn step_box_sides(spec: &OptTrajSpec, t: usize) -> ([f64; 2], [f64; 2], [[bool; 2]; 2]) {
    let reach = reach(spec, t).0;
    let mut lo = [0.0; 2];
    let mut hi = [0.0; 2];
    let mut by_reach = [[false; 2]; 2];
    for k in 0..2 {
        let p0 = spec.start[k];
        let (room_lo, room_hi) = (spec.room_min[k].min(p0), spec.room_max[k].max(p0));
        by_reach[k] = [p0 - reach >= room_lo, p0 + reach <= room_hi];
        lo[k] = room_lo.max(p0 - reach);
        hi[k] = room_hi.min(p0 + reach);
    }
    (lo, hi, by_reach)
}

/// `max over the box corners of b - a . p`.
pub(super) fn big_m(a: [f64; 2], b: f64, lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let mut m = f64::NEG_INFINITY;
    for x in [lo[0], hi[0]] {
        for y in [lo[1], hi[1]] {
            m = m.max(b - a[0] * x - a[1] * y);
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn big_m_is_tight_over_the_box() {
        // the face a = (-1, 0), b = -1 (outside means x <= 1) over p in [0, 2]^2: max of x - 1 is 1
        let m = big_m([-1.0, 0.0], -1.0, [0.0, 0.0], [2.0, 2.0]);
        assert_eq!(m, 1.0);
    }
}

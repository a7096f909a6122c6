//! The force cone of the held leg: the force directions the robot's base can reach in time.
//!
//! Off by default ([`super::PlannerSettings::force_cone`]): `pamkit run`'s force tracking does not
//! swing the base to the force's line but passes the sideways force through its stiff gripper
//! ([`crate::robot::force_law`]), and so does the simulator ([`crate::sim::base`]). The cone models a
//! base that delivers only the force along its line, which neither does.
//!
//! The base pushes or pulls only along its line to the leg (a one-axis load cell, the base facing the
//! leg at the gripper offset), so a new force direction needs a swing of the base about the leg, and
//! the wheels limit the swing rate: `max_wheel_speed / (offset + wheel_base / 2)` rad/s (the base
//! translates along the arc and turns by the same angle, [`crate::sim::base::WheelLimits::swing_time`]),
//! 1.32 rad/s for PAM. At each horizon step `t` (`0..h`) the held leg's force is kept in the convex cone
//! about the current base-to-leg line `d`, on the current push/pull side `s`,
//!
//! `|n . f| <= tan(a_t) s (d . f)`, `a_t = rate dT (share + t)`,
//!
//! (`n` the line's normal; `share` the part of the first step the base may swing before the force is
//! on its line, [`super::PlannerSettings::force_cone_share`]) for the first
//! [`super::PlannerSettings::force_cone_steps`] steps (default one); from the step where `a_t` reaches 90
//! degrees on the cone is dropped (the set the base can reach on one side is no longer convex). Near
//! the leg's tangent the push/pull choice of the grasp pose keeps the base's side of its line
//! ([`super::legs::push_or_pull_held`], a band of [`TANGENT_BAND`]), and at the first step the force
//! also stays short of the far edge of that band, so the executed grasp pose never jumps around the
//! leg. A leg change frees the new leg's force (the base drives there anyway).
//!
//! Pushing and pulling along the same line need no swing, but the two cones meet only at zero force
//! (their union is not convex), so the side is a choice: a single-leg problem is solved on the side `s`
//! and again on the other ([`ForceCone::flipped`]) with the first's total as cutoff, the cheaper kept;
//! the `Binaries` joint problem takes its seed's side ([`on_side_of`]). `s` is the previous plan's (the
//! sign of its first force on the current line), kept with a hysteresis: it flips only when the
//! previous plan's force for this step is more than [`SIDE_HYSTERESIS`] (as a sine) on the other side
//! of the line's normal. Without a previous plan at this leg the side follows the nominal motion of the
//! first step (push when it is along `d`).
//!
//! With [`super::PlannerSettings::force_cone`] off the cone has no rows, and only its line serves the
//! push/pull choice near the tangent.

use super::legs::{leg_world, outward, TANGENT_BAND};
use super::opt_traj::{OptTrajSolution, OptTrajSpec};
use super::planner::Planner;

/// How far (the sine of the angle past the normal of the base's line) the previous plan's force must be
/// on the other side before the push/pull side flips: 0.26, 15 degrees.
pub const SIDE_HYSTERESIS: f64 = 0.26;

/// The cone the held leg's force is kept in (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ForceCone {
    /// The object leg index the cone is for (the slot of that leg; other legs' forces are free).
    pub leg: usize,
    /// The cone's axis, a unit vector: `s d`, along the base's line to the leg when pushing, against it
    /// when pulling.
    pub axis: [f64; 2],
    /// The half-angle `a_t` (rad) of steps `0..`; steps beyond, and steps with `a_t >= pi / 2`, are free.
    pub half_angles: Vec<f64>,
    /// The base's line to the leg `d` (unit; the push/pull choice near the tangent,
    /// [`super::legs::push_or_pull_held`]).
    pub line: [f64; 2],
    /// At step 0 only: one more row `first_row . f <= 0` (the force stays off the far side of the leg's
    /// tangent band, so the grasp pose does not jump around the leg).
    pub first_row: Option<[f64; 2]>,
}

impl ForceCone {
    /// The linear rows `(coefficients on (f_x, f_y), upper bound 0)` of step `t`: `c . f <= 0` each.
    pub fn rows(&self, t: usize) -> Vec<[f64; 2]> {
        let mut rows = Vec::new();
        let e = self.axis;
        let n = [-e[1], e[0]];
        if let Some(&a) = self.half_angles.get(t) {
            if a < std::f64::consts::FRAC_PI_2 {
                let (s, c) = a.sin_cos();
                // c |n.f| - s e.f <= 0, both signs of n
                rows.push([c * n[0] - s * e[0], c * n[1] - s * e[1]]);
                rows.push([-c * n[0] - s * e[0], -c * n[1] - s * e[1]]);
            }
        }
        if let (0, Some(r)) = (t, self.first_row) {
            rows.push(r);
        }
        rows
    }

    /// The cone of the other push/pull side on the same line (the first row mirrored with it).
    pub fn flipped(&self) -> ForceCone {
        ForceCone {
            axis: [-self.axis[0], -self.axis[1]],
            first_row: self.first_row.map(|r| [-r[0], -r[1]]),
            ..self.clone()
        }
    }

    /// Whether `f` satisfies step `t`'s rows within `tol` (N).
    pub fn holds(&self, t: usize, f: [f64; 2], tol: f64) -> bool {
        self.rows(t).iter().all(|r| r[0] * f[0] + r[1] * f[1] <= tol)
    }
}

/// The base's swing rate about the leg (rad/s) for wheels at most `max_wheel_speed` (m/s) apart by
/// `wheel_base` (m) and the gripper `offset` (m) from the base's centre.
pub fn swing_rate(max_wheel_speed: f64, wheel_base: f64, offset: f64) -> f64 {
    max_wheel_speed / (offset + 0.5 * wheel_base)
}

/// The half-angles `rate dt (share + t)` of steps `0..h`.
pub fn half_angles(rate: f64, dt: f64, share: f64, h: usize) -> Vec<f64> {
    (0..h).map(|t| rate * dt * (share + t as f64)).collect()
}

/// `spec` with each cone turned to the push/pull side `sol`'s forces of its leg take on the cone's
/// steps (the side of a single-leg solution solved with [`ForceCone::flipped`], for the joint problem
/// it seeds); unchanged where they take none.
pub fn on_side_of(spec: &OptTrajSpec, sol: &OptTrajSolution) -> OptTrajSpec {
    let mut out = spec.clone();
    for c in out.cones.iter_mut() {
        let along: f64 = (0..c.half_angles.len())
            .filter(|&t| sol.legs.get(t) == Some(&c.leg))
            .filter_map(|t| sol.forces.get(t))
            .map(|f| dot(c.axis, *f))
            .sum();
        if along < 0.0 {
            *c = c.flipped();
        }
    }
    out
}

fn unit(v: [f64; 2]) -> Option<[f64; 2]> {
    let n = v[0].hypot(v[1]);
    (n > 1e-9 && n.is_finite()).then(|| [v[0] / n, v[1] / n])
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// The push/pull side on the line `d` (+1 along it): the previous side `prev` kept unless `guide` is
/// more than [`SIDE_HYSTERESIS`] across the normal; without `prev`, `guide`'s side (+1 for none).
pub fn side(d: [f64; 2], prev: Option<f64>, guide: Option<[f64; 2]>) -> f64 {
    let g = guide.and_then(unit).map(|g| dot(d, g));
    match (prev, g) {
        (Some(p), Some(g)) if p * g < -SIDE_HYSTERESIS => -p,
        (Some(p), _) => p,
        (None, Some(g)) if g < 0.0 => -1.0,
        (None, _) => 1.0,
    }
}

impl Planner {
    /// The cone of the held leg for the step from `s0` with the robot at `robot` (`None` when the setting
    /// is off, no leg is held or the base is on the leg); `nominal` gives the side without a previous plan.
    pub(super) fn force_cone(
        &self,
        s0: &[f64; 6],
        robot: &[f64; 3],
        held: Option<usize>,
        nominal: &[[f64; 6]],
    ) -> Option<ForceCone> {
        let st = &self.settings;
        let leg_idx = held?;
        let leg = self.object.legs.get(leg_idx)?;
        let g = leg_world(s0, leg);
        let d = unit([g[0] - robot[0], g[1] - robot[1]])?;
        if !st.force_cone {
            // no rows, only the base's line for the push/pull choice near the tangent
            return Some(ForceCone {
                leg: leg_idx,
                axis: d,
                line: d,
                half_angles: Vec::new(),
                first_row: None,
            });
        }
        let prev = self
            .prev_joint
            .as_ref()
            .filter(|p| p.legs.first() == Some(&leg_idx))
            .and_then(|p| p.forces.first())
            .and_then(|&f| unit(f))
            .map(|f| if dot(d, f) < 0.0 { -1.0 } else { 1.0 });
        let guide = match prev {
            Some(_) => self.prev_joint.as_ref().and_then(|p| {
                let i = usize::from(p.legs.get(1) == Some(&leg_idx));
                p.forces.get(i).copied()
            }),
            None => nominal.get(1).map(|n| [n[0] - s0[0], n[1] - s0[1]]),
        };
        let s = side(d, prev, guide);
        let b = &self.robot.file.base;
        let rate = swing_rate(b.max_wheel_speed, b.wheel_base, self.robot.file.gripper.offset);
        let o = outward(s0, leg);
        let axis = [s * d[0], s * d[1]];
        // pushing (s = +1) the base jumps to the pulling side where o . f >= TANGENT_BAND |f|
        // (legs::push_or_pull_held), pulling where -o . f >= TANGENT_BAND |f|; with axis . f <= |f|,
        // s o . f <= TANGENT_BAND axis . f keeps the force short of that
        let b = TANGENT_BAND;
        Some(ForceCone {
            leg: leg_idx,
            axis,
            line: d,
            half_angles: half_angles(rate, st.dt, st.force_cone_share, st.horizon.min(st.force_cone_steps)),
            first_row: Some([s * o[0] - b * axis[0], s * o[1] - b * axis[1]]),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pam_swings_90_degrees_in_the_sims_swing_time() {
        let r = swing_rate(0.5, 0.235, 0.26);
        let lim = crate::sim::base::WheelLimits {
            max_wheel_speed: 0.5,
            wheel_base: 0.235,
        };
        let t = lim.swing_time(0.26, std::f64::consts::FRAC_PI_2);
        assert!((r * t - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((t - 1.19).abs() < 0.01, "{t}");
        let a = half_angles(r, 0.5, 0.5, 4);
        assert!((a[0] - r * 0.25).abs() < 1e-12 && (a[3] - r * 1.75).abs() < 1e-12);
    }

    #[test]
    fn rows_keep_the_force_in_the_cone_on_its_side() {
        let c = ForceCone {
            leg: 0,
            axis: [1.0, 0.0],
            line: [1.0, 0.0],
            half_angles: vec![0.3, 1.0, 2.0],
            first_row: Some([0.0, -1.0]),
        };
        let at = |a: f64| [10.0 * a.cos(), 10.0 * a.sin()];
        // step 0: within 0.3 rad and y >= 0
        assert!(c.holds(0, at(0.29), 1e-9) && c.holds(0, at(0.0), 1e-9));
        assert!(!c.holds(0, at(0.31), 1e-9) && !c.holds(0, at(-0.1), 1e-9));
        assert!(
            !c.holds(0, at(std::f64::consts::PI), 1e-9),
            "the other side of the line"
        );
        // step 1: within 1 rad, either side of the axis
        assert!(c.holds(1, at(-0.99), 1e-9) && !c.holds(1, at(1.01), 1e-9));
        // step 2 is past 90 degrees: free; beyond the list: free
        assert!(c.holds(2, at(3.0), 1e-9) && c.holds(5, at(3.0), 1e-9));
        assert!(c.rows(2).is_empty());
        // zero force always fits
        assert!((0..3).all(|t| c.holds(t, [0.0, 0.0], 0.0)));
        // the other side: the mirror image
        let m = c.flipped();
        assert!(m.holds(0, [-at(0.29)[0], -at(0.29)[1]], 1e-9) && !m.holds(0, at(0.0), 1e-9));
    }

    #[test]
    fn the_share_is_validated() {
        use crate::plan::PlannerSettingsBuilder;
        for bad in [0.0, -0.1, 1.5, f64::NAN] {
            let e = PlannerSettingsBuilder::new().force_cone_share(bad).build().unwrap_err();
            assert!(e.contains("force_cone_share"), "{e}");
        }
        assert!(PlannerSettingsBuilder::new().force_cone_share(1.0).build().is_ok());
    }

    #[test]
    fn the_side_flips_only_past_the_hysteresis() {
        let d = [1.0, 0.0];
        let across = |a: f64| Some([a.sin(), a.cos()]); // `a` rad past the normal toward +d
        assert_eq!(side(d, Some(1.0), across(-0.2)), 1.0, "inside the band: kept");
        assert_eq!(side(d, Some(1.0), across(-0.3)), -1.0, "past the band: flipped");
        assert_eq!(side(d, Some(-1.0), across(0.2)), -1.0);
        assert_eq!(side(d, Some(-1.0), across(0.3)), 1.0);
        assert_eq!(side(d, Some(-1.0), None), -1.0);
        assert_eq!(side(d, None, across(-0.05)), -1.0, "no previous side: the guide's");
        assert_eq!(side(d, None, across(0.05)), 1.0);
        assert_eq!(side(d, None, None), 1.0);
    }
}

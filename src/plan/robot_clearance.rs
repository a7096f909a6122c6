//! Robot-disc clearance in OptTraj: linear rows on the object's predicted states that keep the robot's
//! base, standing at its grasp pose, out of the obstacles and walls, with no new binaries.
//!
//! While the robot holds leg `l` and applies a force `u`, its base centre is `offset` from the leg along
//! the force line, on the leg's outer side ([`super::legs::grasp_pose`]): `r = p + R(theta) a_l + offset
//! e`, where `e = +-u / |u|`, whichever points away from the object's reference point. Pushing and
//! pulling along the same line (accelerating and braking) put the base at the same place, so `e`
//! depends only on the force line. For a fixed line and linearised about a reference heading
//! `theta_r`, `r` is affine in the state: `r ~ (x, y) + k0 + k1 theta` with `k1 = R'(theta_r) a_l` and
//! `k0 = R(theta_r) a_l - k1 theta_r + offset e`.
//!
//! The reference ([`RobotRef`]: states and force lines per horizon step) is the leg's previous solution
//! shifted by one step, or the nominal path with the force line along the nominal motion. It gives the
//! robot's reference position at each step; for every obstacle part grown by the robot's radius plus
//! margin ([`Workspace`]) near it, the face that separates that position best becomes the row
//! `n . r(xi(t)) >= b + slack` (a convex corridor: the base is kept on the free side of a face, a
//! conservative approximation of "outside the part"), and the shrunk room gives four rows more. The
//! state `xi(t)` carries the rows of the force line of step `t - 1` (the base at the end of that step)
//! and of step `t` (at the start of the next).
//!
//! A held leg's base ([`RobotRef::line`]) is where it is now and moves with the leg, so its faces
//! form a chain over the horizon: the face that separates the base now best, turning
//! to a neighbouring face at the step where the reference's base is clear of the part by it (and the
//! base now near enough to its line): the base keeps to the side of a part it is on and goes round
//! the part's corner where the reference does. Faces chosen by the reference alone let the base pass
//! through a partition's end whenever the reference (the previous plan, itself planned with such
//! rows) cut the corner, and each plan then braked and pushed by turns beside it (posterior 1,
//! cluttered seed 2: 14 steps of little progress); one face for the whole horizon (the one that
//! separated both the base now and the reference's base best) held the base beside the simple
//! scene's bed while the reference rounded its corner (BENCHMARKS.md, issue 6).
//!
//! The rows are exact only for the reference lines and to first order in the heading; the planner
//! therefore checks the solution's true grasp poses ([`super::planner::Planner::robot_collision`]) and,
//! when a step's base leaves the free space, re-solves once about the solution with that step's force
//! locked to a line whose base is clear ([`ForceLine`], `n . u = 0`: push or pull along it, the nearest
//! clear line to the solution's, [`clear_line`]), so that step's rows are exact.

use super::geometry::distance_to_polygon;
use super::legs::{leg_world, outward};
use super::nominal::Workspace;
use crate::describe::Leg;
use crate::geometry::Point;

/// One linear row on a predicted state, `coef . (x(t), y(t), theta(t)) >= lower`, optionally applied
/// only while a leg binary is set (the joint problem of the `Binaries` strategy; big-M from the state's
/// box).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateRow {
    /// The horizon step `1..=h` of the state.
    pub t: usize,
    /// Coefficients on `x`, `y` and `theta`.
    pub coef: [f64; 3],
    /// Lower bound.
    pub lower: f64,
    /// `(slot, step)`: in a one-hot problem the row holds only when leg `slot` (index into
    /// [`super::OptTrajSpec::legs`]) is used at step `step`; ignored in a single-leg problem.
    pub leg: Option<(usize, usize)>,
}

impl StateRow {
    /// The smallest `M` with `coef . s >= lower - M` over the box `x in [lo0, hi0]`, `y in [lo1, hi1]`,
    /// `theta in th`: `lower - min over the box of coef . s`. `M <= 0` means the row always holds there.
    pub fn big_m(&self, lo: [f64; 2], hi: [f64; 2], th: [f64; 2]) -> f64 {
        let c = self.coef;
        let min = |c: f64, a: f64, b: f64| (c * a).min(c * b);
        self.lower - (min(c[0], lo[0], hi[0]) + min(c[1], lo[1], hi[1]) + min(c[2], th[0], th[1]))
    }
}

/// `normal . u(step) = 0` for the force of leg `slot` (index into [`super::OptTrajSpec::legs`]; a
/// single-leg problem has its one leg): the force is locked to the line across `normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceLine {
    /// The leg's slot.
    pub slot: usize,
    /// The step `0..h`.
    pub step: usize,
    /// Unit normal of the line.
    pub normal: [f64; 2],
}

/// The extra rows of one leg's problem: state rows and locked force lines.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Corridor {
    /// Rows on the predicted states.
    pub rows: Vec<StateRow>,
    /// Locked force lines.
    pub lines: Vec<ForceLine>,
}

/// The base direction (see [`base_direction`]) nearest in angle to that of `u` among those whose base
/// is free in `space` at both states `a` and `b` (a step's start and end), searched every 7.5 degrees
/// over the leg's outer half-circle; `None` when none is.
pub fn clear_line(space: &Workspace, a: &[f64; 6], b: &[f64; 6], leg: &Leg, offset: f64, u: [f64; 2]) -> Option<Point> {
    let e0 = base_direction(a, leg, u);
    let o = base_direction(a, leg, [0.0; 2]);
    let mut best: Option<(f64, Point)> = None;
    for k in -12..=12 {
        let phi = f64::from(k) * std::f64::consts::PI / 24.0;
        let (sn, cs) = phi.sin_cos();
        let e = [cs * o[0] - sn * o[1], sn * o[0] + cs * o[1]];
        let free = [a, b].iter().all(|s| space.is_free(base_position(s, leg, offset, e)));
        let gap = 1.0 - (e[0] * e0[0] + e[1] * e0[1]);
        if free && best.is_none_or(|(g, _)| gap < g) {
            best = Some((gap, e));
        }
    }
    best.map(|b| b.1)
}

/// The reference the rows are built about: states `xi(0..=h)` and the unit force line of each step
/// `0..h` (`None`: no force, the pre-grasp pose's line, outward through the leg, is used).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotRef {
    /// Reference states `xi(0..=h)`.
    pub states: Vec<[f64; 6]>,
    /// Reference forces per step `0..h` (only their lines matter).
    pub forces: Vec<[f64; 2]>,
    /// The base's fixed unit direction from the leg, in place of the force lines: the held leg's base
    /// keeps its line (`pamkit run`'s force tracking does not swing it, [`crate::sim::base`]). A held
    /// base already inside a part's margin at `states[0]` (behind every face of the part, or beyond a
    /// wall) is kept from going deeper rather than out.
    pub line: Option<Point>,
}

/// The unit vector from the leg to the robot's base for a force `u` at `leg` in state `s`: along `u`'s
/// line, on the side away from the object's reference point; outward through the leg when `u` is zero.
pub fn base_direction(s: &[f64; 6], leg: &Leg, u: [f64; 2]) -> Point {
    let o = outward(s, leg);
    let n = u[0].hypot(u[1]);
    if n < 1e-6 {
        return o;
    }
    let d = [u[0] / n, u[1] / n];
    if d[0] * o[0] + d[1] * o[1] < 0.0 {
        [-d[0], -d[1]]
    } else {
        d
    }
}

/// The robot's base centre for force `u` at `leg` in state `s` (the position of
/// [`super::legs::grasp_pose`]).
pub fn base_position(s: &[f64; 6], leg: &Leg, offset: f64, u: [f64; 2]) -> Point {
    let g = leg_world(s, leg);
    let e = base_direction(s, leg, u);
    [g[0] + offset * e[0], g[1] + offset * e[1]]
}

/// The face of each grown part that a held base's rows use at each horizon step `1..=h` (entry 0: the
/// face now), from the base's positions `bases` (`bases[0]` now, then the reference's at each step): a
/// chain that starts at the face separating the base now best and turns to a neighbouring face at
/// step `t` when the reference's base there is clear of the part by it, better than by the current
/// face, and the base now is at most half of `travel(t)` (how far the object can move by step `t`)
/// behind it. The base keeps to the side of a part it is on and turns round the part's corner where
/// the reference does, one face at a time: a face the base is not behind now cannot be reached through
/// the part, and a corridor that kept the face of now for the whole horizon held the base off the way
/// round the corner (the simple scene's bed, BENCHMARKS.md, issue 6). Where the reference's base is
/// inside the part (it cut the corner), the chain stays on its face.
fn held_faces(space: &Workspace, bases: &[Point], travel: &impl Fn(usize) -> f64) -> Vec<Vec<usize>> {
    let now = bases[0];
    space
        .parts
        .iter()
        .map(|(_, hp, _)| {
            let n = hp.a.len();
            let d = |i: usize, r: Point| hp.face_distance(i, r);
            let Some(mut face) = (0..n).max_by(|&i, &j| d(i, now).total_cmp(&d(j, now))) else {
                return Vec::new();
            };
            let mut out = vec![face];
            for (t, &r) in bases.iter().enumerate().skip(1) {
                // turn on while a neighbour separates the reference's base better (a bevelled corner
                // takes two turns); each turn raises d(face, r), so this ends
                while let Some(k) = [(face + 1) % n, (face + n - 1) % n]
                    .into_iter()
                    .filter(|&k| d(k, r) >= 0.0 && d(k, r) > d(face, r) && d(k, now) >= -0.5 * travel(t))
                    .max_by(|&i, &j| d(i, r).total_cmp(&d(j, r)))
                {
                    face = k;
                }
                out.push(face);
            }
            out
        })
        .collect()
}

/// The rows that keep the robot's base out of `space` (obstacles grown and room shrunk by the robot's
/// radius plus margin) while it holds `leg` along the reference's force lines. `reach(t)` bounds how far
/// the solution's base can be from the reference's at step `t`: parts farther than that get no row.
/// `travel(t)` bounds how far the object can move by step `t`: a held base turns to a part's next face
/// only where the base now is within half of it of that face's line (module docs). `slack` is added to every row's bound (allowance for the heading's linearisation). `slot`: the leg's
/// index in the spec's legs, to tie the rows to its binaries in a one-hot problem (a single-leg problem
/// ignores it).
#[allow(clippy::too_many_arguments)]
pub fn clearance_rows(
    space: &Workspace,
    leg: &Leg,
    offset: f64,
    reference: &RobotRef,
    reach: impl Fn(usize) -> f64,
    travel: impl Fn(usize) -> f64,
    slack: f64,
    slot: usize,
) -> Vec<StateRow> {
    let h = reference.forces.len();
    let mut rows = Vec::new();
    if reference.states.len() != h + 1 {
        return rows;
    }
    // a held base stays where it is now: where that is already inside a part's margin, its rows ask
    // only that it go no deeper
    // (the held base's positions, now and at the reference's states, for its chain of faces)
    let bases: Option<Vec<Point>> = reference.line.map(|e| {
        reference
            .states
            .iter()
            .map(|s| {
                let g = leg_world(s, leg);
                [g[0] + offset * e[0], g[1] + offset * e[1]]
            })
            .collect()
    });
    let now = bases.as_ref().map(|b| b[0]);
    let chain = bases.as_ref().map(|b| held_faces(space, b, &travel));
    for t in 1..=h {
        let s = reference.states[t];
        let (sn, cs) = (s[2].sin(), s[2].cos());
        let a = leg.at;
        let k1 = [-sn * a[0] - cs * a[1], cs * a[0] - sn * a[1]];
        let ra = [cs * a[0] - sn * a[1], sn * a[0] + cs * a[1]];
        // the lines of step t - 1 (the base at the end of it) and, before the horizon's end, of step t
        for step in [t - 1, t].into_iter().filter(|&k| k < h) {
            let e = reference
                .line
                .unwrap_or_else(|| base_direction(&s, leg, reference.forces[step]));
            let k0 = [
                ra[0] - k1[0] * s[2] + offset * e[0],
                ra[1] - k1[1] * s[2] + offset * e[1],
            ];
            let r_ref = [s[0] + k0[0] + k1[0] * s[2], s[1] + k0[1] + k1[1] * s[2]];
            let leg_ref = Some((slot, step));
            // `inside`: the held base is now inside the part (or beyond the wall) whose face this is
            let mut push = |n: [f64; 2], b: f64, inside: bool| {
                let bound = match now {
                    Some(r) if inside => (b + slack).min(n[0] * r[0] + n[1] * r[1]),
                    _ => b + slack,
                };
                rows.push(StateRow {
                    t,
                    coef: [n[0], n[1], n[0] * k1[0] + n[1] * k1[1]],
                    lower: bound - n[0] * k0[0] - n[1] * k0[1],
                    leg: leg_ref,
                });
            };
            // the room, shrunk: x >= min, -x >= -max, ...
            let beyond = |n: [f64; 2], b: f64| now.is_some_and(|r| n[0] * r[0] + n[1] * r[1] < b + slack);
            for (n, b) in [
                ([1.0, 0.0], space.min[0]),
                ([0.0, 1.0], space.min[1]),
                ([-1.0, 0.0], -space.max[0]),
                ([0.0, -1.0], -space.max[1]),
            ] {
                push(n, b, beyond(n, b));
            }
            for (pi, (poly, hp, _)) in space.parts.iter().enumerate() {
                if distance_to_polygon(r_ref, poly) > reach(t) {
                    continue;
                }
                // the face separating the reference position best (outward normal a: free when
                // a . r >= b); for a held base, its face of the chain ([`held_faces`])
                let best = match &chain {
                    Some(c) => c[pi].get(t).copied(),
                    None => (0..hp.a.len())
                        .max_by(|&i, &j| hp.face_distance(i, r_ref).total_cmp(&hp.face_distance(j, r_ref))),
                };
                if let Some(j) = best {
                    // inside only when behind every face: a base now clear of the part by another face
                    // may not take this face's line through where it is now as its bound (that let the
                    // base slide along a partition into its end, posterior 1 seed 2)
                    let inside = now.is_some_and(|r| hp.signed_distance(r) < slack);
                    push(hp.a[j], hp.b[j], inside);
                }
            }
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::describe::SceneDesc;
    use crate::plan::legs::grasp_pose;
    use crate::plan::legs::tests::leg;

    #[test]
    fn base_position_is_the_grasp_pose_for_push_and_pull_alike() {
        let s = [1.0, 2.0, 0.4, 0.0, 0.0, 0.0];
        let l = leg([0.178, -0.273]);
        for u in [[3.0, 1.0], [-3.0, -1.0], [0.0, 5.0], [0.0, -5.0], [0.0, 0.0]] {
            let p = grasp_pose(&s, &l, 0.26, u);
            let q = base_position(&s, &l, 0.26, u);
            assert!((p[0] - q[0]).hypot(p[1] - q[1]) < 1e-9, "{u:?}: {p:?} vs {q:?}");
        }
    }

    #[test]
    fn rows_are_exact_at_the_reference_and_first_order_around_it() {
        let y = "name: t\nroom: {min: [0.0, 0.0], max: [4.0, 4.0]}\nobstacles:\n  - {name: b, box: {center: [2.0, 2.0], size: [1.0, 1.0]}}\nobject: {start: [0.5, 0.5, 0.0]}\nrobot: {start: [0.3, 3.5, 0.0]}\ngoal: {pose: [3.5, 3.5, 0.0], tolerance: {position: 0.2, heading: 0.3}}\n";
        let scene = SceneDesc::from_yaml_str(y, "t.yaml").unwrap();
        let space = Workspace::new(&scene, 0.2);
        let l = leg([0.178, 0.273]);
        let states: Vec<[f64; 6]> = (0..=3)
            .map(|k| [1.0 + 0.1 * k as f64, 0.5, 0.3, 0.0, 0.0, 0.0])
            .collect();
        let forces = vec![[10.0, 2.0]; 3];
        let reference = RobotRef {
            line: None,
            states: states.clone(),
            forces: forces.clone(),
        };
        let rows = clearance_rows(&space, &l, 0.26, &reference, |_| 10.0, |t| 0.15 * t as f64, 0.0, 0);
        // steps 1, 2 carry two lines each, step 3 one; each line: 4 walls + the box
        assert_eq!(rows.len(), 5 * 5);
        let a_len = l.at[0].hypot(l.at[1]);
        for (i, r) in rows.iter().enumerate() {
            let s = states[r.t];
            let p = base_position(&s, &l, 0.26, forces[0]);
            let lhs = r.coef[0] * s[0] + r.coef[1] * s[1] + r.coef[2] * s[2];
            let n = [r.coef[0], r.coef[1]];
            assert!((n[0].hypot(n[1]) - 1.0).abs() < 1e-12);
            // a wall row's value at the reference is the base's distance to the shrunk wall (each line
            // gives the four walls' rows first, then the box's)
            let wall = match (i % 5, n[0], n[1]) {
                (0, 1.0, 0.0) => Some(p[0] - space.min[0]),
                (1, 0.0, 1.0) => Some(p[1] - space.min[1]),
                (2, -1.0, 0.0) => Some(space.max[0] - p[0]),
                (3, 0.0, -1.0) => Some(space.max[1] - p[1]),
                (4, ..) => None,
                _ => panic!("row {i} is not in the order walls, box: {r:?}"),
            };
            if let Some(d) = wall {
                assert!((lhs - r.lower - d).abs() < 1e-12, "{r:?}: {} vs {d}", lhs - r.lower);
            }
            // a small turn moves the row's value as the true base moves, to first order (Taylor bound)
            let mut s2 = s;
            s2[2] += 0.05;
            let p2 = base_position(&s2, &l, 0.26, forces[0]);
            let lin = r.coef[0] * s2[0] + r.coef[1] * s2[1] + r.coef[2] * s2[2] - lhs;
            let exact = n[0] * (p2[0] - p[0]) + n[1] * (p2[1] - p[1]);
            assert!(
                (lin - exact).abs() <= 0.5 * a_len * 0.05 * 0.05 + 1e-12,
                "{lin} vs {exact}"
            );
        }
        // every row holds at the reference: it is in the free space
        assert!(rows
            .iter()
            .all(|r| r.coef[0] * states[r.t][0] + r.coef[1] * states[r.t][1] + r.coef[2] * states[r.t][2] >= r.lower));
    }

    #[test]
    fn a_held_line_puts_the_base_on_it_whatever_the_forces() {
        let y = "name: t\nroom: {min: [0.0, 0.0], max: [4.0, 4.0]}\nobstacles: []\nobject: {start: [0.5, 0.5, 0.0]}\nrobot: {start: [0.3, 3.5, 0.0]}\ngoal: {pose: [3.5, 3.5, 0.0], tolerance: {position: 0.2, heading: 0.3}}\n";
        let space = Workspace::new(&SceneDesc::from_yaml_str(y, "t.yaml").unwrap(), 0.2);
        let l = leg([0.178, 0.273]);
        let states: Vec<[f64; 6]> = (0..=2)
            .map(|k| [1.0 + 0.1 * k as f64, 1.0, 0.3, 0.0, 0.0, 0.0])
            .collect();
        // the base west of the leg (on its inner side for these forces), forces along +-y
        let e = [-1.0, 0.0];
        let with = |forces: Vec<[f64; 2]>| {
            let reference = RobotRef {
                states: states.clone(),
                forces,
                line: Some(e),
            };
            clearance_rows(&space, &l, 0.26, &reference, |_| 10.0, |t| 0.15 * t as f64, 0.0, 0)
        };
        let rows = with(vec![[0.0, 5.0], [0.0, -5.0]]);
        assert_eq!(rows, with(vec![[7.0, 1.0], [-2.0, 3.0]]));
        // the west wall's row at the reference is the distance of the leg less the offset from it
        for r in rows.iter().filter(|r| r.coef[0] == 1.0 && r.coef[1] == 0.0) {
            let s = states[r.t];
            let g = leg_world(&s, &l);
            let lhs = r.coef[0] * s[0] + r.coef[1] * s[1] + r.coef[2] * s[2];
            assert!((lhs - r.lower - (g[0] - 0.26 - space.min[0])).abs() < 1e-12);
        }
    }

    #[test]
    fn a_held_base_inside_a_margin_is_kept_from_going_deeper() {
        let y = "name: t\nroom: {min: [0.0, 0.0], max: [4.0, 4.0]}\nobstacles: []\nobject: {start: [0.5, 0.5, 0.0]}\nrobot: {start: [0.3, 3.5, 0.0]}\ngoal: {pose: [3.5, 3.5, 0.0], tolerance: {position: 0.2, heading: 0.3}}\n";
        let space = Workspace::new(&SceneDesc::from_yaml_str(y, "t.yaml").unwrap(), 0.2);
        let l = leg([0.178, 0.273]);
        // the leg at x = 0.578 + ..., the base 0.26 m west of it: 0.1 m inside the west wall's margin
        let x = 0.2 - 0.1 + 0.26 - 0.178;
        let states = vec![[x, 1.0, 0.0, 0.0, 0.0, 0.0]; 2];
        let reference = RobotRef {
            states: states.clone(),
            forces: vec![[1.0, 0.0]],
            line: Some([-1.0, 0.0]),
        };
        let rows = clearance_rows(&space, &l, 0.26, &reference, |_| 10.0, |t| 0.15 * t as f64, 0.0, 0);
        let west = rows.iter().find(|r| r.coef[0] == 1.0 && r.coef[1] == 0.0).unwrap();
        let s = states[1];
        let lhs = west.coef[0] * s[0] + west.coef[1] * s[1] + west.coef[2] * s[2];
        // the row holds where the base is now, with equality: it may stay, not go further west
        assert!((lhs - west.lower).abs() < 1e-12, "{lhs} vs {}", west.lower);
        // 1 cm further west breaks it, 1 cm east (out of the margin) keeps it
        let at = |dx: f64| west.coef[0] * (s[0] + dx) + west.coef[1] * s[1] + west.coef[2] * s[2];
        assert!(at(-0.01) < west.lower && at(0.01) > west.lower);
        assert!(
            space.min[0] - (s[0] + 0.178 - 0.26) > 0.09,
            "the base is inside the margin"
        );
    }

    /// A 4 m room with a bar from x = 1.5 to 2.5 at y = 2; grown by 0.2 it spans x 1.3..2.7, y 1.7..2.3.
    fn bar_room() -> Workspace {
        let y = "name: t\nroom: {min: [0.0, 0.0], max: [4.0, 4.0]}\nobstacles:\n  - {name: bar, box: {center: [2.0, 2.0], size: [1.0, 0.2]}}\nobject: {start: [0.5, 0.5, 0.0]}\nrobot: {start: [0.3, 3.5, 0.0]}\ngoal: {pose: [3.5, 3.5, 0.0], tolerance: {position: 0.2, heading: 0.3}}\n";
        Workspace::new(&SceneDesc::from_yaml_str(y, "t.yaml").unwrap(), 0.2)
    }

    /// The object state that puts the held base of leg `(0.178, 0.273)`, 0.26 m west of the leg, at `b`.
    fn at(b: [f64; 2]) -> [f64; 6] {
        [b[0] + 0.26 - 0.178, b[1] - 0.273, 0.0, 0.0, 0.0, 0.0]
    }

    #[test]
    fn a_held_base_goes_around_a_part_not_through_it() {
        let (space, l) = (bar_room(), leg([0.178, 0.273]));
        // the rows of steps 1 and 2 with the base now at `now` and the reference's above the bar, east
        // of its west end (a reference that cut the bar's corner)
        let rows = |now: [f64; 2]| {
            let reference = RobotRef {
                states: vec![at(now), at([1.5, 2.4]), at([1.5, 2.5])],
                forces: vec![[1.0, 0.0]; 2],
                line: Some([-1.0, 0.0]),
            };
            clearance_rows(&space, &l, 0.26, &reference, |_| 10.0, |t| 0.15 * t as f64, 0.0, 0)
        };
        let holds = |rows: &[StateRow], base: [f64; 2]| {
            let s = at(base);
            rows.iter()
                .all(|r| r.coef[0] * s[0] + r.coef[1] * s[1] + r.coef[2] * s[2] >= r.lower - 1e-9)
        };
        // now west of the bar: it may stay or go north along the bar's west side, not east into it (the
        // rows once let it slide east along y = 2 into the bar's end)
        let west = rows([1.2, 2.0]);
        assert!(holds(&west, [1.2, 2.0]) && holds(&west, [1.25, 2.5]));
        for inside in [[1.5, 2.0], [2.0, 2.0], [1.4, 2.2]] {
            assert!(!holds(&west, inside), "{inside:?}");
        }
        // now inside the bar's margin, 0.1 m into it from the west: it may stay, and go no deeper
        let margin = rows([1.4, 2.0]);
        assert!(holds(&margin, [1.4, 2.0]) && holds(&margin, [1.35, 2.0]));
        assert!(!holds(&margin, [1.45, 2.0]));
    }

    #[test]
    fn a_held_base_turns_round_a_corner_where_the_reference_does() {
        let (space, l) = (bar_room(), leg([0.178, 0.273]));
        // the reference's base rounds the bar's north-west corner: west of it, then above it
        let path = [[1.25, 2.4], [1.5, 2.45], [1.8, 2.5]];
        let rows = |now: [f64; 2], path: &[[f64; 2]]| {
            let mut states = vec![at(now)];
            states.extend(path.iter().map(|&b| at(b)));
            let reference = RobotRef {
                forces: vec![[1.0, 0.0]; path.len()],
                states,
                line: Some([-1.0, 0.0]),
            };
            // the object moves at most 0.15 m a step
            clearance_rows(&space, &l, 0.26, &reference, |_| 10.0, |t| 0.15 * t as f64, 0.0, 0)
        };
        let holds = |rows: &[StateRow], t: usize, base: [f64; 2]| {
            let s = at(base);
            rows.iter()
                .filter(|r| r.t == t)
                .all(|r| r.coef[0] * s[0] + r.coef[1] * s[1] + r.coef[2] * s[2] >= r.lower - 1e-9)
        };
        // the base now 3 cm below the bar's north line, west of it: it may follow the reference round
        // the corner (over the bar at step 3), and still not into the bar
        let near = rows([1.2, 2.27], &path);
        for (t, &b) in path.iter().enumerate() {
            assert!(holds(&near, t + 1, b), "step {}: {b:?}", t + 1);
        }
        assert!(!holds(&near, 3, [1.8, 2.2]) && !holds(&near, 2, [1.5, 2.0]));
        // the base now 0.4 m below that line: too far to be above it soon, so it keeps to the bar's
        // west side (a face it is not behind is not reached through the bar)
        let low = rows([1.2, 1.9], &path);
        assert!(holds(&low, 1, [1.2, 2.0]) && holds(&low, 3, [1.25, 2.3]));
        assert!(!holds(&low, 3, [1.8, 2.5]) && !holds(&low, 2, [1.5, 2.0]));
        // a reference that cut the corner (its base inside the bar at step 2) does not turn the chain
        // there
        let cut = rows([1.2, 2.27], &[[1.25, 2.25], [1.4, 2.25], [1.8, 2.5]]);
        assert!(holds(&cut, 2, [1.25, 2.0]) && !holds(&cut, 2, [1.4, 2.35]));
    }

    #[test]
    fn big_m_covers_the_box() {
        let r = StateRow {
            t: 1,
            coef: [1.0, -2.0, 0.5],
            lower: 1.0,
            leg: None,
        };
        let m = r.big_m([0.0, 0.0], [1.0, 1.0], [-1.0, 1.0]);
        // min of x - 2y + theta/2 over the box is 0 - 2 - 0.5
        assert!((m - 3.5).abs() < 1e-12);
    }
}

//! The MPC step's reference: the nominal states `xi(0..=h)` along the collision-free path (positions
//! resampled every `v_max dT`, headings, velocities as differences) and the terminal target.
//!
//! Headings. An object that rolls easily along one body axis (the walker's fixed wheels: `mu_x` 5
//! against `mu_y` 30) moves cheaply only along that axis, so the nominal heading puts that axis
//! ([`rolling_axis`], found from the model itself) along the path's tangent, forwards or backwards:
//! whichever has the smaller score of total turn (from where the object's spin would stop, braked at
//! the nominal turn rate per second, `theta + omega |omega| / (2 rate)`, to the first segment; the
//! corners; the last segment to the goal heading) plus, while the robot holds a leg ([`RobotSide`]), 2 rad per metre
//! of path along which its base, beyond the leg on the ray from the object's centre, would be outside
//! its free space (the walker's rear-right leg rolled forwards up the gap beside the bed on
//! `scenes/simple.yaml`). Over the last stretch of the path, as long as the remaining turn needs at the
//! nominal turn rate, the heading blends into the goal's; from the current heading the nominal turns at
//! most that rate per step. The linearisation is about these headings, so the linear model holds along
//! the motion the object will really make, and the carrot target asks for the heading it will have
//! there. An object with no preferred axis (or with the alignment off) gets the former nominal: the
//! heading interpolated linearly by arc length from the current heading to the goal's; so does a step
//! where the aligned headings put the robot's base outside its free space at more horizon states than
//! the linear ones (a doorway the robot and the object do not fit through side by side).

use std::f64::consts::PI;

use super::nominal::Workspace;
use crate::geometry::{norm, sub, Point};
use crate::model::{grasp_world, CompiledModel};

/// Wraps an angle into `[-pi, pi)`.
pub fn wrap(a: f64) -> f64 {
    (a + PI).rem_euclid(2.0 * PI) - PI
}

/// The body-frame direction (rad, in `[0, pi)`) along which the unforced object keeps its velocity best
/// over `dt` (sub-steps of at most `substep`), starting at `speed`: the rolling axis. `None` when the
/// retained fraction varies by less than 0.1 over the directions (no preferred axis) or the model fails.
pub fn rolling_axis(model: &CompiledModel, theta: &[f64], dt: f64, substep: f64, speed: f64) -> Option<f64> {
    let n_sub = (dt / substep.max(1e-6)).ceil().clamp(1.0, 1000.0) as usize;
    let sub_dt = dt / n_sub as f64;
    let v = speed.max(1e-3);
    let mut best = (f64::NEG_INFINITY, 0.0);
    let mut worst = f64::INFINITY;
    const N: usize = 36;
    for i in 0..N {
        let phi = i as f64 * PI / N as f64;
        let (c, s) = (phi.cos(), phi.sin());
        let mut st = [0.0, 0.0, 0.0, v * c, v * s, 0.0];
        for _ in 0..n_sub {
            let g = grasp_world(&st, [0.0, 0.0]);
            st = model.step(theta, &st, [0.0, 0.0], g, sub_dt).ok()?;
        }
        let kept = (st[3] * c + st[4] * s) / v;
        if !kept.is_finite() {
            return None;
        }
        if kept > best.0 {
            best = (kept, phi);
        }
        worst = worst.min(kept);
    }
    (best.0 - worst >= 0.1).then_some(best.1)
}

/// How the nominal headings are made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingRule {
    /// The rolling axis in the body frame ([`rolling_axis`]); `None`: linear interpolation to the goal.
    pub axis: Option<f64>,
    /// The nominal turn rate (rad/s): the most the nominal heading turns per second, and the rate the
    /// turn into the goal heading is spread over.
    pub turn_rate: f64,
}

/// The robot holding a leg, for the choice between rolling forwards and backwards: its base stands
/// `offset` beyond the leg on the force line.
#[derive(Debug, Clone, Copy)]
pub struct RobotSide<'a> {
    /// The held leg's position in the object's body frame.
    pub leg: [f64; 2],
    /// The gripper's offset from the base centre (m).
    pub offset: f64,
    /// The robot's free space (obstacles grown by its radius and margin).
    pub space: &'a Workspace,
}

/// Radians of turning one metre of path without room for the robot is worth, in the choice between
/// rolling forwards and backwards (a flip on the way, a half turn, takes the robot blocked over more
/// than pi / 2 = 1.6 m of the path more than the current way).
const BLOCKED_WEIGHT: f64 = 2.0;

/// Whether the robot's base, `offset` beyond the held leg on the ray from the object's centre (the force
/// line through the centre, which moves the object without turning it), is outside its free space with
/// the object at `p` and `heading`.
fn base_blocked(p: Point, heading: f64, r: &RobotSide) -> bool {
    let n = norm(r.leg);
    let out = if n < 1e-9 {
        [1.0, 0.0]
    } else {
        [r.leg[0] / n, r.leg[1] / n]
    };
    let base = [r.leg[0] + r.offset * out[0], r.leg[1] + r.offset * out[1]];
    let (c, sn) = (heading.cos(), heading.sin());
    !r.space
        .is_free([p[0] + c * base[0] - sn * base[1], p[1] + sn * base[0] + c * base[1]])
}

/// The length of `path` (with its segments' tangents and arc-length ends `segs` and body headings `hs`)
/// along which the robot's base is outside its free space ([`base_blocked`]), sampled every 5 cm.
fn blocked_length(path: &[Point], segs: &[(f64, f64)], hs: &[f64], r: &RobotSide) -> f64 {
    const DS: f64 = 0.05;
    let length = segs.last().map_or(0.0, |s| s.1);
    let pts = super::nominal::resample(path, DS, (length / DS).floor() as usize + 1);
    let mut i = 0;
    let mut blocked = 0.0;
    for (k, p) in pts.iter().enumerate() {
        while i + 1 < segs.len() && k as f64 * DS >= segs[i].1 {
            i += 1;
        }
        if base_blocked(*p, hs[i], r) {
            blocked += DS;
        }
    }
    blocked
}

/// The reference of one MPC step.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// `xi(0..=h)`: `xi(0)` the measured state, then the nominal states.
    pub states: Vec<[f64; 6]>,
    /// The terminal target: the goal (at rest) when the path is within the horizon's reach, else the
    /// nominal state at the horizon with the path's velocity.
    pub target: [f64; 6],
}

/// The MPC horizon the reference is made for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Horizon {
    /// Steps `h`.
    pub steps: usize,
    /// Step `dT` (s).
    pub dt: f64,
    /// Speed limit `v_max` (m/s): the nominal positions are `v_max dT` apart along the path.
    pub v_max: f64,
}

/// The reference from the measured state `s0` along `path` (from near `s0` to the goal position) to
/// the goal heading `goal_heading`, over `horizon`; `side`: the robot holding a leg, if it holds one.
pub fn reference(
    path: &[Point],
    s0: &[f64; 6],
    goal_heading: f64,
    rule: &HeadingRule,
    side: Option<&RobotSide>,
    horizon: Horizon,
) -> Reference {
    let Horizon { steps: h, dt, v_max } = horizon;
    let length = super::nominal::path_length(path);
    let spacing = v_max * dt;
    let pts = super::nominal::resample(path, spacing, h + 1);
    let th_goal = s0[2] + wrap(goal_heading - s0[2]);
    let linear = |th0: f64| -> Vec<f64> {
        (0..=h)
            .map(|k| {
                let f = if length <= 1e-12 {
                    1.0
                } else {
                    (k as f64 * spacing / length).min(1.0)
                };
                th0 + f * (th_goal - th0)
            })
            .collect()
    };
    let headings = match rule.axis {
        Some(axis) if length > 1e-9 => {
            let aligned = aligned_headings(path, length, s0, goal_heading, axis, rule, side, spacing, dt, h);
            let lin = linear(s0[2]);
            // where the robot's base has less room along the aligned nominal than along the linear one
            // within the horizon (a doorway), the linear headings
            let blocked = |hs: &[f64]| match side {
                Some(r) => (1..=h).filter(|&k| base_blocked(pts[k], hs[k], r)).count(),
                None => 0,
            };
            if blocked(&aligned) > blocked(&lin) {
                lin
            } else {
                aligned
            }
        }
        _ => linear(s0[2]),
    };
    let mut states = vec![*s0];
    for k in 1..=h {
        let n = (k + 1).min(h);
        let (v, w) = if n > k {
            (
                [(pts[n][0] - pts[k][0]) / dt, (pts[n][1] - pts[k][1]) / dt],
                (headings[n] - headings[k]) / dt,
            )
        } else {
            ([0.0, 0.0], 0.0)
        };
        states.push([pts[k][0], pts[k][1], headings[k], v[0], v[1], w]);
    }
    let target = if length <= h as f64 * spacing {
        let end = headings[h] + wrap(goal_heading - headings[h]);
        let pg = path.last().copied().unwrap_or([s0[0], s0[1]]);
        [pg[0], pg[1], end, 0.0, 0.0, 0.0]
    } else {
        let e = states[h];
        let d = [(pts[h][0] - pts[h - 1][0]) / dt, (pts[h][1] - pts[h - 1][1]) / dt];
        [e[0], e[1], e[2], d[0], d[1], 0.0]
    };
    Reference { states, target }
}

/// Headings `0..=h` with the rolling axis along the path (see the module docs).
#[allow(clippy::too_many_arguments)]
fn aligned_headings(
    path: &[Point],
    length: f64,
    s0: &[f64; 6],
    goal_heading: f64,
    axis: f64,
    rule: &HeadingRule,
    side: Option<&RobotSide>,
    spacing: f64,
    dt: f64,
    h: usize,
) -> Vec<f64> {
    let th0 = s0[2];
    // where the spin would stop, braked at the nominal turn rate per second
    let stop = th0 + s0[5] * s0[5].abs() / (2.0 * rule.turn_rate.max(1e-3));
    // tangent angle and arc-length end of each segment that has a length
    let mut segs: Vec<(f64, f64)> = Vec::new();
    let mut s = 0.0;
    for w in path.windows(2) {
        let d = sub(w[1], w[0]);
        let l = norm(d);
        if l > 1e-9 {
            s += l;
            segs.push((d[1].atan2(d[0]), s));
        }
    }
    // the body heading on each segment, continuous along the path, forwards or backwards
    let along = |flip: f64| -> Vec<f64> {
        let first = segs[0].0 - axis + flip;
        let mut out = vec![th0 + wrap(first - th0)];
        for i in 1..segs.len() {
            let prev = out[i - 1];
            out.push(prev + wrap(segs[i].0 - segs[i - 1].0));
        }
        out
    };
    // forwards or backwards: the smaller total turn, plus a penalty for each metre of the path along
    // which the robot, holding its leg, would not fit beside the object
    let score = |hs: &[f64]| {
        let turn = (hs[0] - stop).abs() + wrap(goal_heading - hs[hs.len() - 1]).abs();
        turn + side.map_or(0.0, |r| BLOCKED_WEIGHT * blocked_length(path, &segs, hs, r))
    };
    let (fwd, bwd) = (along(0.0), along(PI));
    let use_bwd = score(&bwd) + 1e-9 < score(&fwd);
    let seg_heading = if use_bwd { bwd } else { fwd };
    let last = seg_heading[seg_heading.len() - 1];
    let end = last + wrap(goal_heading - last);
    let rate = rule.turn_rate.max(1e-3);
    // the stretch before the goal over which the last segment's heading turns into the goal's
    let blend = ((end - last).abs() / rate * (spacing / dt)).max(spacing);
    let desired = |s: f64| {
        let i = segs.iter().position(|&(_, e)| s < e).unwrap_or(segs.len() - 1);
        let w = (1.0 - (length - s) / blend).clamp(0.0, 1.0);
        seg_heading[i] + w * (end - seg_heading[i])
    };
    let step = rate * dt;
    let mut out = vec![th0];
    for k in 1..=h {
        let prev = out[k - 1];
        let want = desired((k as f64 * spacing).min(length));
        out.push(prev + (want - prev).clamp(-step, step));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hz(steps: usize) -> Horizon {
        Horizon {
            steps,
            dt: 0.5,
            v_max: 0.3,
        }
    }

    const RULE: HeadingRule = HeadingRule {
        axis: Some(0.0),
        turn_rate: 0.5,
    };

    #[test]
    fn headings_follow_a_straight_path_and_turn_to_the_goal_at_its_end() {
        // 3 m along +x, starting a little off the tangent, goal heading a quarter turn away
        let path = [[0.0, 0.0], [3.0, 0.0]];
        let s0 = [0.0, 0.0, 0.3, 0.0, 0.0, 0.0];
        let r = reference(&path, &s0, PI / 2.0, &RULE, None, hz(20));
        let th: Vec<f64> = r.states.iter().map(|s| s[2]).collect();
        // turns towards the tangent at most 0.25 rad per step, then holds it on the straight part
        assert!((th[1] - 0.05).abs() < 1e-9, "{th:?}");
        for (k, t) in th.iter().enumerate().take(11).skip(2) {
            assert!(t.abs() < 1e-9, "step {k}: {t}");
        }
        // the quarter turn needs pi/2 / 0.5 rad/s = 3.1 s, i.e. 0.94 m at 0.3 m/s, before the goal
        assert!(th[13].abs() < 1e-9 && th[17] > 0.1 && th[17] < PI / 2.0, "{th:?}");
        assert!((th[20] - PI / 2.0).abs() < 1e-9, "{th:?}");
        for w in th.windows(2) {
            assert!((w[1] - w[0]).abs() <= 0.25 + 1e-9);
        }
        // the path is within reach of 20 steps: the target is the goal at rest
        let want = [3.0, 0.0, PI / 2.0, 0.0, 0.0, 0.0];
        assert!(
            r.target.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-9),
            "{:?}",
            r.target
        );
    }

    #[test]
    fn rolls_backwards_when_that_turns_less() {
        // heading pi: the rolling axis already lies along -x, so the object backs along +x
        let path = [[0.0, 0.0], [5.0, 0.0]];
        let s0 = [0.0, 0.0, PI - 0.1, 0.0, 0.0, 0.0];
        let r = reference(&path, &s0, PI, &RULE, None, hz(10));
        for s in &r.states[1..] {
            assert!((s[2] - PI).abs() < 1e-9, "{:?}", s);
        }
        // beyond reach: the target is the horizon's state moving along the path at v_max
        assert!((r.target[0] - 1.5).abs() < 1e-9 && (r.target[3] - 0.3).abs() < 1e-9);
        assert!((r.target[2] - PI).abs() < 1e-9);
    }

    #[test]
    fn a_spin_towards_the_backward_axis_rolls_backwards() {
        // along +x with the goal heading a quarter turn up: from just under pi/2 the forward axis is
        // nearer; spinning at 0.5 rad/s towards pi, the object stops (braked at 0.5 rad/s^2) a quarter
        // radian on, past pi/2, and the backward axis is nearer
        let path = [[0.0, 0.0], [5.0, 0.0]];
        let th0 = PI / 2.0 - 0.1;
        let first = |omega: f64| {
            let s0 = [0.0, 0.0, th0, 0.0, 0.0, omega];
            reference(&path, &s0, PI / 2.0, &RULE, None, hz(10)).states[1][2]
        };
        assert!(first(0.0) < th0, "at rest: forwards");
        assert!(first(-0.5) < th0, "spinning towards 0: forwards");
        assert!(first(0.5) > th0, "spinning towards pi: backwards");
    }

    #[test]
    fn corners_turn_the_heading_with_the_tangent() {
        // an L: 1.5 m along +x, then 3 m along +y; the rolling axis at 0 follows it round
        let path = [[0.0, 0.0], [1.5, 0.0], [1.5, 3.0]];
        let s0 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let r = reference(&path, &s0, PI / 2.0, &RULE, None, hz(20));
        assert!(r.states[1..=9].iter().all(|s| s[2].abs() < 1e-9));
        assert!(r.states[17..].iter().all(|s| (s[2] - PI / 2.0).abs() < 1e-9));
        // positions stay on the path
        for s in &r.states[1..] {
            let on = (s[1].abs() < 1e-9 && s[0] <= 1.5 + 1e-9) || (s[0] - 1.5).abs() < 1e-9;
            assert!(on, "{s:?}");
        }
    }

    #[test]
    fn no_axis_interpolates_linearly() {
        let path = [[0.0, 0.0], [3.0, 0.0]];
        let s0 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let rule = HeadingRule {
            axis: None,
            turn_rate: 0.5,
        };
        let r = reference(&path, &s0, 1.0, &rule, None, hz(10));
        for (k, s) in r.states.iter().enumerate().skip(1) {
            assert!((s[2] - k as f64 * 0.15 / 3.0).abs() < 1e-9);
        }
    }
}

//! Legs and CostOfAction: where the robot stands to hold a leg, whether it pushes or pulls, and what it
//! costs the robot to get there (paper, Algorithm 1).
//!
//! The robot holds a leg with its gripper `offset` ahead of its base centre and applies force along
//! its heading. For the cost of action the robot's **pre-grasp pose** for a leg does not depend on the
//! force: the base stands `offset` from the leg along the outward direction from the object's reference
//! point through the leg, facing the leg. The cost of action of a leg is zero when the robot already
//! holds it; otherwise it is `travel_weight` times the length of the robot's shortest path to the
//! pre-grasp pose (around the scene's obstacles and the object's current footprint, grown by the robot's
//! radius) plus `regrasp_cost`. The path ends with a straight approach along the outward ray into the
//! pose ([`APPROACH`] long where the scene leaves room), so the robot faces the leg before its
//! gripper comes near it, as `pamkit run` drives it and the simulator models it. Because it does not
//! depend on the force, both leg strategies of the planner see the same number (one a constant, the
//! other a linear cost on the leg's first binary).

use super::nominal::{path_length, Workspace};
use crate::describe::{Leg, RobotDesc, SceneDesc};
use crate::geometry::{norm, sub, Point, Polygon};
use crate::model::grasp_world;

/// The straight stretch (m) along which the base drives into a pre-grasp pose, facing the leg: its path
/// ([`cost_of_action`]) reaches the pose from this far out on the outward ray where the workspace
/// leaves room (from as far out as it does where it leaves less), so it turns toward the leg with the
/// gripper clear of it. `pamkit run` drives to the start of this stretch, turns, and drives in
/// ([`crate::robot::collect::STANDOFF`] is the same distance).
pub const APPROACH: f64 = 0.12;

/// How much farther out (m) than the approach's start a base still counts as within its approach (the
/// tracker's noise and the wheels' tracking error), so that a re-plan on the way in does not send it
/// back out.
const ON_APPROACH: f64 = 0.02;

/// Whether the robot pushes (force toward the object's reference point) or pulls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PushPull {
    /// The force points into the object: the robot stands behind the leg and pushes.
    Push,
    /// The force points out of the object: the robot stands ahead of the leg and pulls.
    Pull,
}

/// The robot's way to a leg and its cost.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspApproach {
    /// The leg's index in the object's leg list.
    pub leg: usize,
    /// The pre-grasp pose `(x, y, heading)` of the robot's base.
    pub pose: [f64; 3],
    /// The robot's path from its position to the pre-grasp pose (one point when it already holds the leg);
    /// its last segment is the straight approach ([`APPROACH`]) along the pose's heading.
    pub path: Vec<Point>,
    /// Length of that path (m).
    pub travel: f64,
    /// The cost of action: `travel_weight * travel + regrasp_cost`, zero for the held leg.
    pub cost: f64,
}

/// The world position of a leg at object state `s`.
pub fn leg_world(s: &[f64; 6], leg: &Leg) -> Point {
    grasp_world(s, leg.at)
}

/// The object's footprint placed at state `s`.
pub fn footprint_world(footprint: &Polygon, s: &[f64; 6]) -> Polygon {
    let (st, ct) = (s[2].sin(), s[2].cos());
    Polygon::new(
        footprint
            .vertices
            .iter()
            .map(|v| [s[0] + ct * v[0] - st * v[1], s[1] + st * v[0] + ct * v[1]])
            .collect(),
    )
}

/// The unit direction from the object's centre to `leg` at `s` (the heading when they coincide): the
/// leg's outer side, where the robot's base stays.
pub(crate) fn outward(s: &[f64; 6], leg: &Leg) -> Point {
    let d = sub(leg_world(s, leg), [s[0], s[1]]);
    let n = norm(d);
    if n < 1e-9 {
        [s[2].cos(), s[2].sin()]
    } else {
        [d[0] / n, d[1] / n]
    }
}

/// The band about the leg's tangent in which a held leg's push/pull choice keeps the base's side of
/// its line ([`push_or_pull_held`]): the sine of the force's angle off the tangent, 0.5 (30 degrees).
pub const TANGENT_BAND: f64 = 0.5;

/// [`push_or_pull`] with a hysteresis for a base holding the leg along the unit line `line` (from the
/// base to the leg): while `u` is within [`TANGENT_BAND`] of the leg's tangent the base keeps its side
/// (push when `u` is along `line`), so a force turning across the tangent does not send the base around
/// the leg; outside the band, and without a line, the rule of [`push_or_pull`].
pub fn push_or_pull_held(s: &[f64; 6], leg: &Leg, u: [f64; 2], line: Option<Point>) -> PushPull {
    let o = outward(s, leg);
    let n = u[0].hypot(u[1]);
    match line {
        Some(d) if n > 1e-9 && (o[0] * u[0] + o[1] * u[1]).abs() < TANGENT_BAND * n => {
            if d[0] * u[0] + d[1] * u[1] > 0.0 {
                PushPull::Push
            } else {
                PushPull::Pull
            }
        }
        _ => push_or_pull(s, leg, u),
    }
}

/// Push or pull for a force `u` applied at `leg`.
pub fn push_or_pull(s: &[f64; 6], leg: &Leg, u: [f64; 2]) -> PushPull {
    let o = outward(s, leg);
    if o[0] * u[0] + o[1] * u[1] < 0.0 {
        PushPull::Push
    } else {
        PushPull::Pull
    }
}

/// The robot's base pose while it applies `u` at `leg`, always facing the leg with the gripper on it:
/// when pushing the base is `offset` behind the leg and heads along `u` (driving forward); when pulling
/// it is `offset` ahead of the leg and heads against `u` (driving backward), so the base stays on the
/// outer side. A zero force gives the pre-grasp pose.
pub fn grasp_pose(s: &[f64; 6], leg: &Leg, offset: f64, u: [f64; 2]) -> [f64; 3] {
    grasp_pose_held(s, leg, offset, u, None)
}

/// [`grasp_pose`] with the push/pull choice of [`push_or_pull_held`] (the base, holding the leg along
/// `line`, keeps its side near the tangent, and may then stand a little on the leg's inner side).
pub fn grasp_pose_held(s: &[f64; 6], leg: &Leg, offset: f64, u: [f64; 2], line: Option<Point>) -> [f64; 3] {
    let g = leg_world(s, leg);
    let n = u[0].hypot(u[1]);
    if n < 1e-9 {
        return pregrasp_pose(s, leg, offset);
    }
    let d = [u[0] / n, u[1] / n];
    match push_or_pull_held(s, leg, u, line) {
        PushPull::Push => [g[0] - offset * d[0], g[1] - offset * d[1], d[1].atan2(d[0])],
        PushPull::Pull => [g[0] + offset * d[0], g[1] + offset * d[1], (-d[1]).atan2(-d[0])],
    }
}

/// The force-independent pre-grasp pose (see the module docs).
pub fn pregrasp_pose(s: &[f64; 6], leg: &Leg, offset: f64) -> [f64; 3] {
    let g = leg_world(s, leg);
    let o = outward(s, leg);
    [g[0] + offset * o[0], g[1] + offset * o[1], (-o[1]).atan2(-o[0])]
}

/// The robot's workspace (obstacles grown by its radius plus `margin`) with the object's footprint at
/// `s` added as an obstacle (it is the last obstacle, index `scene.obstacles.len()`).
pub fn robot_workspace(
    scene: &SceneDesc,
    footprint: &Polygon,
    s: &[f64; 6],
    robot: &RobotDesc,
    margin: f64,
) -> Workspace {
    robot_workspace_swept(scene, footprint, std::slice::from_ref(s), robot, margin)
}

/// [`robot_workspace`] with the object's footprint at each of `states` added (a moving object: where
/// it is now and where it will be), the last obstacles (from index `scene.obstacles.len()` on).
pub fn robot_workspace_swept(
    scene: &SceneDesc,
    footprint: &Polygon,
    states: &[[f64; 6]],
    robot: &RobotDesc,
    margin: f64,
) -> Workspace {
    let mut sc = scene.clone();
    sc.obstacles
        .extend(states.iter().map(|s| footprint_world(footprint, s)));
    Workspace::new(&sc, robot.file.base.radius + margin.max(0.0))
}

/// CostOfAction for `leg` (index `index`): `None` when the pre-grasp pose collides with the scene or
/// the robot cannot reach it. `ws` is [`robot_workspace`] of the same state (or
/// [`robot_workspace_swept`]); its obstacles from index `object_obstacle` on are the object's.
#[allow(clippy::too_many_arguments)]
pub fn cost_of_action(
    ws: &Workspace,
    object_obstacle: usize,
    robot: &RobotDesc,
    s: &[f64; 6],
    robot_pos: Point,
    index: usize,
    leg: &Leg,
    grasped: Option<usize>,
) -> Option<GraspApproach> {
    let pose = pregrasp_pose(s, leg, robot.file.gripper.offset);
    let p = [pose[0], pose[1]];
    if grasped == Some(index) {
        return Some(GraspApproach {
            leg: index,
            pose,
            path: vec![robot_pos],
            travel: 0.0,
            cost: 0.0,
        });
    }
    let in_room =
        p[0] >= ws.min[0] - 1e-9 && p[0] <= ws.max[0] + 1e-9 && p[1] >= ws.min[1] - 1e-9 && p[1] <= ws.max[1] + 1e-9;
    let clear_of_scene = ws
        .parts
        .iter()
        .filter(|(_, _, i)| *i < object_obstacle)
        .all(|(_, hp, _)| hp.signed_distance(p) >= -1e-9);
    if !in_room || !clear_of_scene {
        return None;
    }
    // the base may touch the grown object at the grasp: approach along the outward ray
    let o = [p[0] - leg_world(s, leg)[0], p[1] - leg_world(s, leg)[1]];
    let on = norm(o).max(1e-12);
    let mut entry = None;
    for k in 0..=100 {
        let q = [p[0] + o[0] / on * 0.01 * k as f64, p[1] + o[1] / on * 0.01 * k as f64];
        if ws.is_free(q) {
            entry = Some(q);
            break;
        }
    }
    let entry = entry?;
    let ray = [o[0] / on, o[1] / on];
    let at = |d: f64| [p[0] + ray[0] * d, p[1] + ray[1] * d];
    // the straight approach: from APPROACH out along the ray, or as far out as the workspace leaves
    // room for, but never nearer than the first free point
    let de = norm(sub(entry, p));
    let steps = (APPROACH / 0.01).round() as usize;
    let from = (0..=steps)
        .rev()
        .map(|k| 0.01 * k as f64)
        .take_while(|&d| d > de + 1e-9)
        .map(at)
        .find(|&q| ws.is_free(q) && ws.segment_free(q, entry))
        .unwrap_or(entry);
    // a base already as near the pose as the approach's start, on its outer side, drives straight on
    // into it (sending it back out would undo the last step's drive in)
    let r = sub(robot_pos, p);
    let along = r[0] * ray[0] + r[1] * ray[1];
    let on_approach = along >= -ON_APPROACH && norm(r) <= norm(sub(from, p)) + ON_APPROACH;
    let mut path = if on_approach {
        vec![robot_pos]
    } else {
        ws.shortest_path(robot_pos, from)?
    };
    if path.last().is_some_and(|&q| norm(sub(q, p)) > 1e-12) {
        path.push(p);
    }
    let travel = path_length(&path);
    Some(GraspApproach {
        leg: index,
        pose,
        path,
        travel,
        cost: robot.file.planning.travel_weight * travel + robot.file.planning.regrasp_cost,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::describe::Contact;

    /// A gliding leg at `at` (object frame), for the plan module's unit tests.
    pub(crate) fn leg(at: [f64; 2]) -> Leg {
        Leg {
            name: "l".into(),
            at,
            diameter: 0.03,
            contact: Contact::Glide,
            wheel: None,
        }
    }

    #[test]
    fn a_held_base_keeps_its_side_near_the_tangent_only() {
        let s = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let l = leg([0.3, 0.0]); // outward along +x, tangent along y
        let at = |a: f64| [a.cos(), a.sin()]; // force direction at angle a
                                              // a base on the leg's outer side at (0.56, 0.0) holds along d = -x
        let d = Some([-1.0, 0.0]);
        // a force just past the tangent toward the outside: the o-rule pulls, the held base keeps pushing
        let u = at(std::f64::consts::FRAC_PI_2 - 0.3);
        assert_eq!(push_or_pull(&s, &l, u), PushPull::Pull);
        assert_eq!(push_or_pull_held(&s, &l, u, Some([0.0, 1.0])), PushPull::Push);
        assert_eq!(push_or_pull_held(&s, &l, u, None), PushPull::Pull);
        // beyond the band (30 degrees off the tangent) the o-rule again
        let far = at(std::f64::consts::FRAC_PI_2 - 0.6);
        assert_eq!(push_or_pull_held(&s, &l, far, Some([0.0, 1.0])), PushPull::Pull);
        // along the line, the line's sign: pull for a force along +x (away from the base)
        assert_eq!(push_or_pull_held(&s, &l, [1.0, 0.0], d), PushPull::Pull);
        // the held pose of the kept side stands behind the force
        let p = grasp_pose_held(&s, &l, 0.26, u, Some([0.0, 1.0]));
        assert!((p[0] - (0.3 - 0.26 * u[0])).abs() < 1e-12 && (p[1] + 0.26 * u[1]).abs() < 1e-12);
    }

    #[test]
    fn push_stands_behind_and_pull_ahead_outside_the_object() {
        let s = [1.0, 2.0, 0.5, 0.0, 0.0, 0.0];
        let l = leg([0.178, 0.273]);
        let g = leg_world(&s, &l);
        let fp = footprint_world(&Polygon::centered_box([0.4, 0.6]), &s);
        let c = [s[0], s[1]];
        // a force toward the centre is a push, away from it a pull
        let into = [c[0] - g[0], c[1] - g[1]];
        assert_eq!(push_or_pull(&s, &l, into), PushPull::Push);
        assert_eq!(push_or_pull(&s, &l, [-into[0], -into[1]]), PushPull::Pull);
        for u in [into, [-into[0], -into[1]], [3.0, 0.0], [0.0, -2.0]] {
            let pose = grasp_pose(&s, &l, 0.26, u);
            let p = [pose[0], pose[1]];
            assert!(!fp.contains(p, 0.0), "{u:?}: base {p:?} inside the footprint");
            // the gripper (offset ahead of the base along the heading) is at the leg
            let tip = [p[0] + 0.26 * pose[2].cos(), p[1] + 0.26 * pose[2].sin()];
            assert!(norm(sub(tip, g)) < 1e-9, "{u:?}: gripper at {tip:?}, leg at {g:?}");
            // and the heading is along the force when pushing, against it when pulling
            let n = u[0].hypot(u[1]);
            let sign = if push_or_pull(&s, &l, u) == PushPull::Push {
                1.0
            } else {
                -1.0
            };
            assert!((pose[2].cos() - sign * u[0] / n).abs() < 1e-9);
            assert!((pose[2].sin() - sign * u[1] / n).abs() < 1e-9);
        }
        let pre = pregrasp_pose(&s, &l, 0.26);
        let tip = [pre[0] + 0.26 * pre[2].cos(), pre[1] + 0.26 * pre[2].sin()];
        assert!(norm(sub(tip, g)) < 1e-9);
        assert!(!fp.contains([pre[0], pre[1]], 0.0));
    }
}

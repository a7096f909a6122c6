//! Lazy obstacle disjunctions: an MPC step's MIQP is first solved with only the disjunctions (one per
//! grown obstacle part and horizon step) whose part comes near that step of some warm-start path, and
//! the ones left out are added only when its solution needs them.
//!
//! The problem without some disjunctions is a relaxation of the full one (fewer rows and binaries, the
//! same objective), so its optimum is a lower bound; when that optimum's segments are each separated
//! from their left-out parts by one of the part's faces (both ends on the outer side, exactly the full
//! problem's disjunction, [`missing`]), the point carried over to the full problem
//! ([`OptTraj::transfer_point`](super::opt_traj::OptTraj::transfer_point)) is feasible there with the
//! same objective, hence optimal: the full problem's optimum is found without the binaries of the far
//! parts and steps. Otherwise the disjunctions it fails are added and the smaller problem is solved
//! again (each disjunction is added at most once; with all of them it is the full problem). A cutoff
//! keeps its meaning: nothing below it in the smaller problem means nothing below it in the full one.
//!
//! The far disjunctions are what make the cluttered scene's searches long: no row of theirs binds in
//! an interior-point relaxation, so their face binaries sit near 1/2 and are branched on without
//! raising the bound.

use std::time::Instant;

use super::opt_traj::{BinaryRole, OptTraj, OptTrajSpec};
use super::robot_clearance::Corridor;
use crate::miqp::{MiqpResult, MiqpSolver, Result, Settings, WarmStart};

/// Which disjunctions the lazy problem starts with: `keep[i][t]` (part `i` of `spec.obstacles`, step
/// `t = 1..=h`; entry 0 unused) when the part's outer distance
/// ([`HalfPlanes::signed_distance`](super::geometry::HalfPlanes::signed_distance), a lower bound on the
/// Euclidean distance) from either end of step `t`'s segment of some of `paths` (states `0..=h`) is
/// below `reach`. With no path, or an infinite `reach`, everything is kept.
pub fn near_steps(spec: &OptTrajSpec, paths: &[Vec<[f64; 6]>], reach: f64) -> Vec<Vec<bool>> {
    let h = spec.a.len();
    let all = paths.is_empty() || reach.is_infinite();
    spec.obstacles
        .iter()
        .map(|part| {
            let near = |s: &[f64; 6]| part.hp.signed_distance([s[0], s[1]]) < reach;
            (0..=h)
                .map(|t| all || (t >= 1 && paths.iter().any(|p| near(&p[t - 1]) || near(&p[t]))))
                .collect()
        })
        .collect()
}

/// The disjunctions `(i, t)` left out of `kept` that the point `x` of `full` (a carried-over point)
/// does not satisfy: no face of part `i` among those step `t` may use (a face binary fixed to 0 by its
/// bounds cannot be chosen) has both ends of the step's segment on its outer side within `tol`. A
/// part and step without binaries in `full` always hold.
pub fn missing(full: &OptTraj, x: &[f64], kept: &[Vec<bool>], tol: f64) -> Vec<(usize, usize)> {
    let spec = full.spec();
    let states = full.solution(x).states;
    let ub = full.problem.upper();
    let faces: Vec<(usize, BinaryRole)> = full.problem.binaries().into_iter().zip(full.binary_roles()).collect();
    let mut out = Vec::new();
    for (i, part) in spec.obstacles.iter().enumerate() {
        for t in 1..kept[i].len() {
            if kept[i][t] {
                continue;
            }
            let (p, q) = (states[t - 1], states[t]);
            let mut any = false;
            let mut clear = false;
            for &(j, role) in &faces {
                if let BinaryRole::Face { part: id, face, t: s } = role {
                    if id != part.id || s != t {
                        continue;
                    }
                    any = true;
                    let (a, b) = (part.hp.a[face], part.hp.b[face]);
                    clear |=
                        ub[j] > 0.5 && a[0] * p[0] + a[1] * p[1] - b >= -tol && a[0] * q[0] + a[1] * q[1] - b >= -tol;
                }
            }
            if any && !clear {
                out.push((i, t));
            }
        }
    }
    out
}

/// Solves `full` lazily: first the problem with only the disjunctions of `kept`
/// ([`OptTraj::build_masked`]), then, while its solution fails some left out ([`missing`]), with
/// those added. `warm` gives each problem's warm starts; `settings.time_limit` bounds all the solves
/// together. Returns the problem the result's point belongs to (`None` for `full` itself: every
/// disjunction kept, or a point carried over) and the last result, with the nodes, convex solves
/// and time (builds and checks included) of all the solves.
pub fn solve(
    full: &OptTraj,
    rows: &Corridor,
    mut kept: Vec<Vec<bool>>,
    settings: &Settings,
    warm: &dyn Fn(&OptTraj) -> Vec<WarmStart>,
) -> Result<(Option<OptTraj>, MiqpResult)> {
    let started = Instant::now();
    let (mut nodes, mut relaxations, mut iterations) = (0, 0, 0);
    loop {
        let all = kept.iter().all(|k| k.iter().skip(1).all(|&b| b));
        let masked = if all {
            None
        } else {
            Some(OptTraj::build_masked(full.spec(), rows, Some(&kept))?)
        };
        let ot = masked.as_ref().unwrap_or(full);
        let mut s = settings.clone();
        s.time_limit = settings.time_limit.map(|t| t.saturating_sub(started.elapsed()));
        let mut solver = MiqpSolver::new(&ot.problem, s)?;
        for w in warm(ot) {
            solver = solver.with_warm_start(w);
        }
        let mut r = solver.solve()?;
        nodes += r.nodes;
        relaxations += r.relaxations;
        iterations += r.iterations;
        let done = |mut r: MiqpResult| {
            r.nodes = nodes;
            r.relaxations = relaxations;
            r.iterations = iterations;
            r.time_s = started.elapsed().as_secs_f64();
            r
        };
        let Some(x) = r.x.as_ref().filter(|_| !all) else {
            return Ok((masked, done(r)));
        };
        let x = full.transfer_point(ot, x);
        let add = missing(full, &x, &kept, 0.0);
        if add.is_empty() {
            r.x = Some(x);
            return Ok((None, done(r)));
        }
        for (i, t) in add {
            kept[i][t] = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    use super::*;
    use crate::geometry::Polygon;
    use crate::miqp::{solve as solve_full, Status};
    use crate::plan::geometry::HalfPlanes;
    use crate::plan::opt_traj::tests::spec;
    use crate::plan::opt_traj::ObstaclePart;
    use crate::plan::PlannerSettings;

    fn part(id: usize, center: [f64; 2], size: [f64; 2], yaw: f64) -> ObstaclePart {
        ObstaclePart {
            id,
            hp: HalfPlanes::from_convex(&Polygon::oriented_box(center, size, yaw)),
        }
    }

    /// The straight line from the start to the target, `h + 1` states (a typical guess).
    fn line(s: &OptTrajSpec) -> Vec<[f64; 6]> {
        let h = s.a.len();
        (0..=h)
            .map(|t| {
                let f = t as f64 / h as f64;
                let mut p = [0.0; 6];
                p[0] = s.start[0] + f * (s.target[0] - s.start[0]);
                p[1] = s.start[1] + f * (s.target[1] - s.start[1]);
                p
            })
            .collect()
    }

    #[test]
    fn near_steps_keeps_the_parts_a_path_touches_at_those_steps() {
        let s = spec(
            4,
            [0.0; 6],
            [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            vec![
                part(0, [1.0, 0.0], [0.2, 0.4], 0.0),
                part(1, [1.0, 3.0], [0.4, 0.4], 0.0),
            ],
        );
        // the line passes x = 0, 0.5, 1, 1.5, 2: the wall at x in [0.9, 1.1] holds the point of step 2
        let k = near_steps(&s, &[line(&s)], 0.0);
        assert_eq!(k[0], vec![false, false, true, true, false]);
        assert!(k[1].iter().all(|&b| !b));
        // a reach of 0.45 also takes the neighbouring points (0.5 and 1.5, 0.4 from the wall)
        assert_eq!(
            near_steps(&s, &[line(&s)], 0.45)[0],
            vec![false, true, true, true, true]
        );
        // without a path, or with an infinite reach, everything is kept
        assert!(near_steps(&s, &[], 0.0).iter().flatten().all(|&b| b));
        assert!(near_steps(&s, &[line(&s)], f64::INFINITY).iter().flatten().all(|&b| b));
    }

    #[test]
    fn missing_reports_the_segments_no_face_separates() {
        let s = spec(
            8,
            [0.0; 6],
            [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            vec![part(0, [1.0, 0.0], [0.2, 0.4], 0.0)],
        );
        let full = OptTraj::build(&s).unwrap();
        let none = vec![vec![false; 9]];
        let empty = OptTraj::build_masked(&s, &Corridor::default(), Some(&none)).unwrap();
        assert!(empty.problem.binaries().is_empty());
        // the straight line through the wall: the obstacle-free optimum
        let r = solve_full(&empty.problem, Settings::default()).unwrap();
        let x = full.transfer_point(&empty, r.x.as_ref().unwrap());
        let add = missing(&full, &x, &none, 0.0);
        assert!(
            !add.is_empty() && add.iter().all(|&(i, t)| i == 0 && (1..=8).contains(&t)),
            "{add:?}"
        );
        assert!(full.problem.max_violation(&x) > 1e-3);
        // disjunctions that are kept are never reported
        assert!(missing(&full, &x, &[vec![true; 9]], 0.0).is_empty());
    }

    #[test]
    fn the_lazy_optimum_is_the_full_one_on_random_scenes() {
        let mut rng = StdRng::seed_from_u64(6);
        let (mut compared, mut added, mut infeasible) = (0, 0, 0);
        while compared < 24 {
            let h = rng.random_range(4..=8);
            let start = [
                rng.random_range(-1.0..0.0),
                rng.random_range(-1.0..1.0),
                0.0,
                0.0,
                0.0,
                0.0,
            ];
            let target = [
                rng.random_range(1.0..2.5),
                rng.random_range(-1.0..1.0),
                0.0,
                0.0,
                0.0,
                0.0,
            ];
            let parts: Vec<ObstaclePart> = (0..rng.random_range(2..=5))
                .map(|id| {
                    let c = [rng.random_range(-0.5..2.5), rng.random_range(-1.2..1.2)];
                    let size = [rng.random_range(0.1..0.8), rng.random_range(0.1..1.2)];
                    part(id, c, size, rng.random_range(-0.8..0.8))
                })
                .collect();
            let p0 = [start[0], start[1]];
            if parts.iter().any(|p| p.hp.signed_distance(p0) < 0.05) {
                continue;
            }
            let s = spec(h, start, target, parts);
            let full = OptTraj::build(&s).unwrap();
            let want = solve_full(&full.problem, Settings::default()).unwrap();
            for kept in [
                near_steps(&s, &[line(&s)], 0.0),
                near_steps(&s, &[line(&s)], PlannerSettings::default().lazy_reach),
                vec![vec![false; h + 1]; s.obstacles.len()],
            ] {
                let sub = OptTraj::build_masked(&s, &Corridor::default(), Some(&kept)).unwrap();
                let first = solve_full(&sub.problem, Settings::default()).unwrap();
                if let Some(x) = &first.x {
                    added += usize::from(!missing(&full, &full.transfer_point(&sub, x), &kept, 0.0).is_empty());
                }
                let (ot, got) =
                    solve(&full, &Corridor::default(), kept, &Settings::default(), &|_| Vec::new()).unwrap();
                let ot = ot.as_ref().unwrap_or(&full);
                assert_eq!(got.status, want.status, "problem {compared}");
                if want.status == Status::Infeasible {
                    infeasible += 1;
                    continue;
                }
                assert_eq!(want.status, Status::Optimal);
                let (fw, fg) = (want.objective.unwrap(), got.objective.unwrap());
                assert!(
                    (fw - fg).abs() <= 1e-5 * (1.0 + fw.abs()),
                    "problem {compared}: lazy {fg} vs full {fw}"
                );
                // the point is the full problem's, feasible there, with the reported objective
                assert_eq!(ot.problem.num_vars(), full.problem.num_vars());
                let x = got.x.as_ref().unwrap();
                assert!(full.problem.max_violation(x) <= 1e-6, "problem {compared}");
                assert!((full.problem.objective(x) - fg).abs() <= 1e-7 * (1.0 + fg.abs()));
            }
            compared += 1;
        }
        // the search was exercised: disjunctions had to be added, and most problems were feasible
        assert!(added >= 10, "only {added} lazy problems needed more disjunctions");
        assert!(infeasible < 12, "{infeasible} infeasible");
    }
}

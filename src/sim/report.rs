//! What is made of runs: the per-seed report and the overall report written as `report.json`, the
//! shortest collision-free path the path lengths are compared to, and the R-squared of one path
//! against another (Fig. 9).

use serde::Serialize;

use super::records::SimRun;
use crate::describe::{ObjectDesc, SceneDesc};
use crate::geometry::Point;
use crate::plan::nominal::{path_length, Workspace};

/// The `q`-quantile (0..=1) of `v` by the nearest rank on the sorted values; `NaN` when empty.
pub fn percentile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize]
}

/// The length of the shortest path of the object's centre from the scene's start to its goal that keeps
/// the footprint's circumscribed disc (radius about the object origin) off every obstacle and wall;
/// `None` when there is none.
pub fn shortest_path_length(scene: &SceneDesc, object: &ObjectDesc) -> Option<f64> {
    let ws = Workspace::new(scene, object.footprint.radius_about_origin());
    let (s, g) = (scene.file.object.start, scene.file.goal.pose);
    ws.shortest_path([s[0], s[1]], [g[0], g[1]]).map(|p| path_length(&p))
}

/// `n >= 2` points at equal arc-length fractions of `path`.
fn by_arc_length(path: &[Point], n: usize) -> Vec<Point> {
    let total = path_length(path);
    if path.len() < 2 || total <= 1e-12 {
        return vec![path.first().copied().unwrap_or([0.0; 2]); n];
    }
    let mut out = Vec::with_capacity(n);
    let (mut i, mut done) = (0, 0.0);
    for k in 0..n {
        let target = total * k as f64 / (n - 1) as f64;
        loop {
            let (a, b) = (path[i], path[i + 1]);
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            if done + len >= target - 1e-12 || i + 2 == path.len() {
                let f = if len > 0.0 {
                    ((target - done) / len).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                out.push([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]);
                break;
            }
            done += len;
            i += 1;
        }
    }
    out
}

/// R-squared of `path` against the reference `truth`: both resampled at 200 equal arc-length fractions,
/// `1 - sum |p_i - t_i|^2 / sum |t_i - mean(t)|^2`.
pub fn path_r2(path: &[Point], truth: &[Point]) -> f64 {
    let n = 200;
    let (p, t) = (by_arc_length(path, n), by_arc_length(truth, n));
    let m = t
        .iter()
        .fold([0.0; 2], |a, q| [a[0] + q[0] / n as f64, a[1] + q[1] / n as f64]);
    let res: f64 = p
        .iter()
        .zip(&t)
        .map(|(a, b)| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2))
        .sum();
    let tot: f64 = t.iter().map(|b| (b[0] - m[0]).powi(2) + (b[1] - m[1]).powi(2)).sum();
    if tot <= 1e-12 {
        return f64::NAN;
    }
    1.0 - res / tot
}

/// Quantiles of the MIQP time per MPC step (ms).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolveSummary {
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Maximum.
    pub max: f64,
}

impl SolveSummary {
    /// Of the values `v`.
    pub fn of(v: &[f64]) -> Self {
        Self {
            p50: percentile(v, 0.5),
            p99: percentile(v, 0.99),
            max: percentile(v, 1.0),
        }
    }
}

/// B&B nodes per MIQP solve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NodeSummary {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub p50: f64,
    /// Maximum.
    pub max: f64,
}

impl NodeSummary {
    fn of(v: &[f64]) -> Self {
        Self {
            mean: if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            },
            p50: percentile(v, 0.5),
            max: percentile(v, 1.0),
        }
    }
}

/// One seed's numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeedReport {
    /// Seed.
    pub seed: u64,
    /// Whether the goal region was reached.
    pub reached: bool,
    /// Why the run ended (`reached`, `time_limit`, `stuck`).
    pub stop: String,
    /// Collision events (object or robot against an obstacle or wall).
    pub collisions: usize,
    /// Of those, the object's footprint.
    pub object_collisions: usize,
    /// Of those, the robot's disc.
    pub robot_collisions: usize,
    /// Fine steps spent in collision.
    pub collision_steps: usize,
    /// MPC steps.
    pub steps: usize,
    /// Simulated time (s), including the robot's travel between grasps.
    pub time_s: f64,
    /// The time in the steps of 1 s.
    pub steps_1s: f64,
    /// Length of the object's path (m).
    pub path_length: f64,
    /// The shortest collision-free path (m), see [`shortest_path_length`].
    pub shortest_path: Option<f64>,
    /// `path_length / shortest_path`.
    pub path_ratio: Option<f64>,
    /// Smallest distance of the object's footprint to an obstacle or wall (m).
    pub min_clearance: f64,
    /// Smallest distance of the robot's disc to an obstacle or wall (m).
    pub robot_min_clearance: f64,
    /// Changes from one held leg to another.
    pub leg_changes: usize,
    /// Steps the planner stayed put.
    pub stay_puts: usize,
    /// Fine steps where holding the leg asked the robot's base for more than its wheels give.
    pub robot_speed_violations: usize,
    /// The largest distance of the base behind its commanded pose while holding a leg (m).
    pub robot_max_lag: f64,
    /// Approaches stopped by the clearance guard without grasping (the next step plans again).
    pub blocked_approaches: usize,
    /// Ways to a grasp cut at the end of their MPC step for the next step to plan again.
    pub replanned_travels: usize,
    /// Pushes or pulls ended early by the clearance guard (the robot let go and backed off).
    pub crowded_stops: usize,
    /// MIQP time per MPC step (ms).
    pub solve_ms: SolveSummary,
    /// B&B nodes per MIQP solve.
    pub nodes_per_solve: NodeSummary,
    /// MIQPs solved.
    pub solves: usize,
    /// How many of them were the `Binaries` strategy's joint MIQP (the others are single-leg problems,
    /// which both strategies solve).
    pub joint_searches: usize,
    /// Interior-point iterations of all of them (the MIQP work, independent of the machine).
    pub ipm_iterations: u64,
}

impl SeedReport {
    /// The report of `run`, against the shortest path `shortest`.
    pub fn new(run: &SimRun, shortest: Option<f64>) -> Self {
        let ms: Vec<f64> = run
            .steps
            .iter()
            .filter(|s| !s.solves.is_empty())
            .map(|s| s.solve_ms)
            .collect();
        let nodes: Vec<f64> = run
            .steps
            .iter()
            .flat_map(|s| s.solves.iter().map(|x| x.nodes as f64))
            .collect();
        Self {
            seed: run.seed,
            reached: run.reached(),
            stop: run.stop.name().into(),
            collisions: run.collisions(),
            object_collisions: run.object_collisions,
            robot_collisions: run.robot_collisions,
            collision_steps: run.collision_steps,
            steps: run.steps.len(),
            time_s: run.time,
            steps_1s: run.time / 1.0,
            path_length: run.path_length,
            shortest_path: shortest,
            path_ratio: shortest.filter(|s| *s > 1e-9).map(|s| run.path_length / s),
            min_clearance: run.min_clearance,
            robot_min_clearance: run.robot_min_clearance,
            leg_changes: run.leg_changes,
            stay_puts: run.stay_puts,
            robot_speed_violations: run.robot_speed_violations,
            robot_max_lag: run.robot_max_lag,
            blocked_approaches: run.blocked_approaches,
            replanned_travels: run.replanned_travels,
            crowded_stops: run.crowded_stops,
            solve_ms: SolveSummary::of(&ms),
            nodes_per_solve: NodeSummary::of(&nodes),
            solves: nodes.len(),
            joint_searches: run.steps.iter().flat_map(|s| &s.solves).filter(|x| x.joint).count(),
            ipm_iterations: run
                .steps
                .iter()
                .flat_map(|s| s.solves.iter().map(|x| x.iterations))
                .sum(),
        }
    }
}

/// `report.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// Object name.
    pub object: String,
    /// Scene name.
    pub scene: String,
    /// The planner's model (`prior`, `truth` or the posterior file).
    pub model: String,
    /// Leg strategy.
    pub strategy: String,
    /// MPC horizon (steps).
    pub horizon: usize,
    /// MPC step (s).
    pub dt: f64,
    /// Seeds run.
    pub seeds: usize,
    /// Fraction of seeds that reached the goal.
    pub success_rate: f64,
    /// Collision events over all seeds.
    pub collisions: usize,
    /// Of those, the object's footprint.
    pub object_collisions: usize,
    /// Of those, the robot's disc.
    pub robot_collisions: usize,
    /// Seeds with at least one collision.
    pub seeds_with_collisions: usize,
    /// Median of the seeds' `steps_1s`.
    pub steps_1s_median: f64,
    /// Largest `steps_1s` of a seed.
    pub steps_1s_max: f64,
    /// Largest `path_ratio` of a seed.
    pub path_ratio_max: Option<f64>,
    /// Smallest object clearance over all seeds (m).
    pub min_clearance: f64,
    /// Fine steps over all seeds where holding a leg asked the base for more than its wheels give.
    pub robot_speed_violations: usize,
    /// The largest lag of the base behind its commanded pose of a seed (m).
    pub robot_max_lag: f64,
    /// Approaches stopped by the clearance guard without grasping, over all seeds.
    pub blocked_approaches: usize,
    /// Ways to a grasp cut at the end of their MPC step for the next step to plan again, over all seeds.
    pub replanned_travels: usize,
    /// Pushes or pulls ended early by the clearance guard, over all seeds.
    pub crowded_stops: usize,
    /// MIQP time per MPC step over all seeds (ms).
    pub solve_ms: SolveSummary,
    /// Joint MIQPs of the `Binaries` strategy over all seeds ([`SeedReport::joint_searches`]).
    pub joint_searches: usize,
    /// Interior-point iterations of every MIQP over all seeds.
    pub ipm_iterations: u64,
    /// Each seed.
    pub per_seed: Vec<SeedReport>,
}

impl Report {
    /// The overall report of `per_seed`; the other fields name the run.
    pub fn new(
        names: (&str, &str, &str, &str),
        horizon: usize,
        dt: f64,
        runs: &[SimRun],
        per_seed: Vec<SeedReport>,
    ) -> Self {
        let n = per_seed.len();
        let steps: Vec<f64> = per_seed.iter().map(|s| s.steps_1s).collect();
        let ms: Vec<f64> = runs
            .iter()
            .flat_map(|r| r.steps.iter().filter(|s| !s.solves.is_empty()).map(|s| s.solve_ms))
            .collect();
        let ratio = per_seed
            .iter()
            .filter_map(|s| s.path_ratio)
            .fold(None, |m: Option<f64>, r| Some(m.map_or(r, |m| m.max(r))));
        Self {
            object: names.0.into(),
            scene: names.1.into(),
            model: names.2.into(),
            strategy: names.3.into(),
            horizon,
            dt,
            seeds: n,
            success_rate: if n == 0 {
                0.0
            } else {
                per_seed.iter().filter(|s| s.reached).count() as f64 / n as f64
            },
            collisions: per_seed.iter().map(|s| s.collisions).sum(),
            object_collisions: per_seed.iter().map(|s| s.object_collisions).sum(),
            robot_collisions: per_seed.iter().map(|s| s.robot_collisions).sum(),
            seeds_with_collisions: per_seed.iter().filter(|s| s.collisions > 0).count(),
            steps_1s_median: percentile(&steps, 0.5),
            steps_1s_max: percentile(&steps, 1.0),
            path_ratio_max: ratio,
            min_clearance: per_seed.iter().map(|s| s.min_clearance).fold(f64::INFINITY, f64::min),
            robot_speed_violations: per_seed.iter().map(|s| s.robot_speed_violations).sum(),
            robot_max_lag: per_seed.iter().map(|s| s.robot_max_lag).fold(0.0, f64::max),
            blocked_approaches: per_seed.iter().map(|s| s.blocked_approaches).sum(),
            replanned_travels: per_seed.iter().map(|s| s.replanned_travels).sum(),
            crowded_stops: per_seed.iter().map(|s| s.crowded_stops).sum(),
            solve_ms: SolveSummary::of(&ms),
            joint_searches: per_seed.iter().map(|s| s.joint_searches).sum(),
            ipm_iterations: per_seed.iter().map(|s| s.ipm_iterations).sum(),
            per_seed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r2_is_one_for_the_same_path_and_drops_with_offset() {
        let t = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        // the same path sampled differently
        let p = vec![[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 0.5], [1.0, 1.0]];
        assert!((path_r2(&p, &t) - 1.0).abs() < 1e-9);
        let q: Vec<Point> = t.iter().map(|v| [v[0] + 0.1, v[1]]).collect();
        let r = path_r2(&q, &t);
        // every sample is off by exactly 0.1: SS_res = n 0.01
        let tr = by_arc_length(&t, 200);
        let m = tr
            .iter()
            .fold([0.0; 2], |a, v| [a[0] + v[0] / 200.0, a[1] + v[1] / 200.0]);
        let tot: f64 = tr.iter().map(|v| (v[0] - m[0]).powi(2) + (v[1] - m[1]).powi(2)).sum();
        assert!((r - (1.0 - 200.0 * 0.01 / tot)).abs() < 1e-9, "{r}");
    }

    #[test]
    fn percentiles_by_nearest_rank() {
        let v: Vec<f64> = (1..=101).map(f64::from).collect();
        assert_eq!(percentile(&v, 0.5), 51.0);
        assert_eq!(percentile(&v, 0.99), 100.0);
        assert_eq!(percentile(&v, 1.0), 101.0);
        assert!(percentile(&[], 0.5).is_nan());
    }
}

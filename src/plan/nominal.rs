//! The nominal trajectory: a globally shortest collision-free path for a disc (the object's or the
//! robot's footprint radius) among the scene's obstacles, found in the visibility graph of the grown
//! obstacles, then resampled along the MPC horizon. A horizon-limited optimiser alone gets trapped
//! behind obstacles; this path tells it which way round to go.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::geometry::{convex_parts, grow_convex, segment_hits_convex, HalfPlanes};
use crate::describe::SceneDesc;
use crate::geometry::{norm, sub, Point, Polygon};

/// Free space for a disc of a given radius: the room shrunk and the obstacles grown by it.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Lower-left corner of the shrunk room.
    pub min: Point,
    /// Upper-right corner of the shrunk room.
    pub max: Point,
    /// Grown convex obstacle parts (counter-clockwise) and their half-planes, with the index of the
    /// scene obstacle each came from.
    pub parts: Vec<(Polygon, HalfPlanes, usize)>,
}

#[derive(PartialEq)]
struct Node(f64, usize);
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Node {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0)
    }
}

impl Workspace {
    /// The free space of `scene` for a disc of `radius`.
    pub fn new(scene: &SceneDesc, radius: f64) -> Self {
        let r = radius.max(0.0);
        let room = &scene.file.room;
        let mut parts = Vec::new();
        for (i, o) in scene.obstacles.iter().enumerate() {
            for part in convex_parts(o) {
                let grown = grow_convex(&part, r);
                let hp = HalfPlanes::from_convex(&grown);
                parts.push((grown, hp, i));
            }
        }
        Self {
            min: [room.min[0] + r, room.min[1] + r],
            max: [room.max[0] - r, room.max[1] - r],
            parts,
        }
    }

    fn in_room(&self, p: Point) -> bool {
        p[0] >= self.min[0] - 1e-9
            && p[0] <= self.max[0] + 1e-9
            && p[1] >= self.min[1] - 1e-9
            && p[1] <= self.max[1] + 1e-9
    }

    /// How deep `p` is in the free space (m): the smallest of its signed distances to the shrunk room's
    /// walls and to the grown parts ([`HalfPlanes::signed_distance`]); negative inside a part or beyond
    /// the room.
    pub fn depth(&self, p: Point) -> f64 {
        let room = (p[0] - self.min[0])
            .min(self.max[0] - p[0])
            .min(p[1] - self.min[1])
            .min(self.max[1] - p[1]);
        self.parts
            .iter()
            .map(|(_, hp, _)| hp.signed_distance(p))
            .fold(room, f64::min)
    }

    /// Whether the disc centred at `p` touches no obstacle and no wall.
    pub fn is_free(&self, p: Point) -> bool {
        self.in_room(p) && self.parts.iter().all(|(_, hp, _)| hp.signed_distance(p) >= -1e-9)
    }

    /// Whether the disc can slide from `p` to `q` in a straight line. From a start already inside a
    /// grown part (too close to its obstacle) the segment may go along or away from it, never deeper
    /// ([`never_deeper`]), so such a start can still move away without cutting through the obstacle.
    pub fn segment_free(&self, p: Point, q: Point) -> bool {
        self.in_room(p)
            && self.in_room(q)
            && self.parts.iter().all(|(_, hp, _)| {
                if hp.signed_distance(p) < -1e-9 {
                    never_deeper(p, q, hp)
                } else {
                    !segment_hits_convex(p, q, hp, 1e-7)
                }
            })
    }

    /// The shortest collision-free path from `start` to `goal`, `None` when the goal is not free or
    /// cannot be reached.
    pub fn shortest_path(&self, start: Point, goal: Point) -> Option<Vec<Point>> {
        if !self.is_free(goal) || !self.in_room(start) {
            return None;
        }
        if self.segment_free(start, goal) {
            return Some(vec![start, goal]);
        }
        let mut nodes = vec![start, goal];
        for (poly, _, _) in &self.parts {
            let c = centroid(poly);
            for &v in &poly.vertices {
                // a hair outside the corner, so segments along the grown faces count as free
                let d = sub(v, c);
                let l = norm(d).max(1e-12);
                let p = [v[0] + 1e-6 * d[0] / l, v[1] + 1e-6 * d[1] / l];
                if self.is_free(p) {
                    nodes.push(p);
                }
            }
        }
        let n = nodes.len();
        let mut dist = vec![f64::INFINITY; n];
        let mut prev = vec![usize::MAX; n];
        let mut heap = BinaryHeap::new();
        dist[0] = 0.0;
        heap.push(Node(0.0, 0));
        while let Some(Node(d, u)) = heap.pop() {
            if d > dist[u] {
                continue;
            }
            if u == 1 {
                break;
            }
            for v in 1..n {
                if v == u {
                    continue;
                }
                let nd = d + norm(sub(nodes[v], nodes[u]));
                if nd < dist[v] && self.segment_free(nodes[u], nodes[v]) {
                    dist[v] = nd;
                    prev[v] = u;
                    heap.push(Node(nd, v));
                }
            }
        }
        if !dist[1].is_finite() {
            return None;
        }
        let mut path = vec![goal];
        let mut u = 1;
        while prev[u] != usize::MAX {
            u = prev[u];
            path.push(nodes[u]);
        }
        path.reverse();
        Some(path)
    }
}

/// Whether the segment from `p`, inside the convex part `hp`, never gets deeper into it than `p` is.
/// The part's largest violation `max_j (a_j . x - b_j)` is convex along the segment, so it never falls
/// below its value at `p` exactly when its slope there, the largest `a_j . (q - p)` over the faces that
/// attain it at `p`, is not negative. The disc's clearance from the obstacle then stays at least its
/// clearance at `p`.
pub fn never_deeper(p: Point, q: Point, hp: &HalfPlanes) -> bool {
    let f0 = hp.signed_distance(p);
    let d = sub(q, p);
    let tol = 1e-12 * norm(d);
    hp.a.iter()
        .zip(&hp.b)
        .filter(|(a, b)| a[0] * p[0] + a[1] * p[1] - *b >= f0 - 1e-9)
        .any(|(a, _)| a[0] * d[0] + a[1] * d[1] >= -tol)
}

fn centroid(p: &Polygon) -> Point {
    let n = p.vertices.len().max(1) as f64;
    let s = p.vertices.iter().fold([0.0, 0.0], |a, v| [a[0] + v[0], a[1] + v[1]]);
    [s[0] / n, s[1] / n]
}

/// Length of a polyline.
pub fn path_length(path: &[Point]) -> f64 {
    path.windows(2).map(|w| norm(sub(w[1], w[0]))).sum()
}

/// `count` points along `path` starting at its first point, `spacing` apart (arc length), stopping
/// at the end (the last points repeat the end).
pub fn resample(path: &[Point], spacing: f64, count: usize) -> Vec<Point> {
    let mut out = Vec::with_capacity(count);
    if path.is_empty() {
        return out;
    }
    let mut seg = 0;
    let mut seg_start = 0.0;
    for k in 0..count {
        let s = k as f64 * spacing;
        while seg + 1 < path.len() && seg_start + norm(sub(path[seg + 1], path[seg])) < s {
            seg_start += norm(sub(path[seg + 1], path[seg]));
            seg += 1;
        }
        if seg + 1 >= path.len() {
            out.push(*path.last().unwrap_or(&path[0]));
            continue;
        }
        let (a, b) = (path[seg], path[seg + 1]);
        let l = norm(sub(b, a)).max(1e-12);
        let t = ((s - seg_start) / l).clamp(0.0, 1.0);
        out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(obstacles: &str, start: [f64; 2], goal: [f64; 2]) -> SceneDesc {
        let y = format!(
            "name: t\nroom: {{min: [0, 0], max: [6, 6]}}\nobstacles:\n{obstacles}object: {{start: [{}, {}, 0]}}\nrobot: {{start: [0.5, 0.5, 0]}}\ngoal: {{pose: [{}, {}, 0], tolerance: {{position: 0.2, heading: 0.3}}}}\n",
            start[0], start[1], goal[0], goal[1]
        );
        SceneDesc::from_yaml_str(&y, "t.yaml").unwrap()
    }

    /// Points along `path`, `n + 1` per segment, ends included.
    fn along(path: &[Point], n: usize) -> impl Iterator<Item = Point> + '_ {
        path.windows(2).flat_map(move |w| {
            (0..=n).map(move |k| {
                let t = k as f64 / n as f64;
                [w[0][0] + t * (w[1][0] - w[0][0]), w[0][1] + t * (w[1][1] - w[0][1])]
            })
        })
    }

    #[test]
    fn goes_around_a_wall_the_short_way() {
        let s = scene(
            "  - {name: wall, box: {center: [3, 3], size: [0.2, 4]}}\n",
            [1.0, 3.0],
            [5.0, 3.0],
        );
        let ws = Workspace::new(&s, 0.3);
        let path = ws.shortest_path([1.0, 3.0], [5.0, 3.0]).unwrap();
        assert!(path.len() >= 3);
        // round either end of the wall grown to x in [2.6, 3.4], y in [0.7, 5.3]: corner to corner
        let best = 2.0 * 1.6f64.hypot(2.3) + 0.8;
        let len = path_length(&path);
        assert!(len >= best - 1e-6 && len < best + 0.05, "{len} vs {best}");
        for p in along(&path, 50) {
            assert!(
                ws.parts.iter().all(|(_, hp, _)| hp.signed_distance(p) >= -1e-6),
                "{p:?} collides"
            );
        }
    }

    #[test]
    fn a_start_too_close_to_an_obstacle_moves_along_or_away_from_it_never_through_it() {
        // a box x in [2, 4], y in [2, 3] grown by 0.3; the start is 0.25 below its bottom face (0.05
        // inside the grown part), the goal straight across above the box
        let s = scene(
            "  - {name: box, box: {center: [3, 2.5], size: [2, 1]}}\n",
            [3.0, 1.75],
            [3.0, 3.5],
        );
        let ws = Workspace::new(&s, 0.3);
        let (start, goal) = ([3.0, 1.75], [3.0, 3.5]);
        let hp = &ws.parts[0].1;
        assert!(hp.signed_distance(start) < 0.0);
        assert!(!never_deeper(start, goal, hp) && !ws.segment_free(start, goal));
        // away from the face, and along it, are allowed
        assert!(ws.segment_free(start, [3.0, 1.0]) && ws.segment_free(start, [4.0, 1.75]));
        let path = ws.shortest_path(start, goal).unwrap();
        // round a corner of the box: the box's own depth of the start is never exceeded
        let d0 = hp.signed_distance(start);
        for p in along(&path, 100) {
            assert!(hp.signed_distance(p) >= d0 - 1e-9, "{p:?} deeper than the start");
        }
        assert!(path_length(&path) > 2.0 + 1.0, "{path:?}");
    }

    #[test]
    fn escapes_a_dead_end() {
        // a U-shaped pocket opening away from the goal: the straight line leads into its back wall
        let obs = "  - {name: back, box: {center: [3.5, 3], size: [0.2, 3]}}\n  - {name: top, box: {center: [2.5, 4.4], size: [2.2, 0.2]}}\n  - {name: bottom, box: {center: [2.5, 1.6], size: [2.2, 0.2]}}\n";
        let s = scene(obs, [2.5, 3.0], [5.0, 3.0]);
        let path = Workspace::new(&s, 0.3).shortest_path([2.5, 3.0], [5.0, 3.0]).unwrap();
        assert!(
            path.iter().any(|p| p[0] < 1.5),
            "must leave the pocket through its open side: {path:?}"
        );
    }

    #[test]
    fn unreachable_goals_have_no_path() {
        let s = scene(
            "  - {name: bed, box: {center: [3, 3], size: [2, 1]}}\n",
            [1.0, 1.0],
            [3.0, 3.0],
        );
        assert!(Workspace::new(&s, 0.3).shortest_path([1.0, 1.0], [3.0, 3.0]).is_none());
        // walled off: a ring of four walls around the goal
        let ring = "  - {name: n, box: {center: [4.5, 5.5], size: [2.2, 0.2]}}\n  - {name: s, box: {center: [4.5, 3.5], size: [2.2, 0.2]}}\n  - {name: e, box: {center: [5.5, 4.5], size: [0.2, 2.2]}}\n  - {name: w, box: {center: [3.5, 4.5], size: [0.2, 2.2]}}\n";
        let s = scene(ring, [1.0, 1.0], [4.5, 4.5]);
        assert!(Workspace::new(&s, 0.3).shortest_path([1.0, 1.0], [4.5, 4.5]).is_none());
    }

    #[test]
    fn resampling_walks_the_path() {
        let p = resample(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], 0.5, 6);
        assert_eq!(
            p,
            vec![[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 0.5], [1.0, 1.0], [1.0, 1.0]]
        );
    }
}

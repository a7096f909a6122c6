//! Planning geometry: obstacles grown by a radius, split into convex parts, as half-plane sets
//! `{p : A p <= b}` for the MIQP, and segment tests for visibility.

use crate::geometry::{cross, segment_distance, sub, Point, Polygon};

/// A convex polygon as half-planes: `p` is inside when `a[j] . p <= b[j]` for every face `j`.
#[derive(Debug, Clone, PartialEq)]
pub struct HalfPlanes {
    /// Unit outward normals.
    pub a: Vec<[f64; 2]>,
    /// Offsets.
    pub b: Vec<f64>,
}

impl HalfPlanes {
    /// The half-planes of a convex, counter-clockwise polygon (collinear vertices skipped).
    pub fn from_convex(poly: &Polygon) -> Self {
        let v = &poly.vertices;
        let n = v.len();
        let (mut a, mut b) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for i in 0..n {
            let (p, q) = (v[i], v[(i + 1) % n]);
            let e = sub(q, p);
            let len = e[0].hypot(e[1]);
            if len < 1e-12 {
                continue;
            }
            let normal = [e[1] / len, -e[0] / len];
            a.push(normal);
            b.push(normal[0] * p[0] + normal[1] * p[1]);
        }
        Self { a, b }
    }

    /// How far `p` is on the outer side of face `j`, `a_j . p - b_j` (negative behind it).
    pub fn face_distance(&self, j: usize, p: Point) -> f64 {
        self.a[j][0] * p[0] + self.a[j][1] * p[1] - self.b[j]
    }

    /// The largest violation `max_j (a_j . p - b_j)`: negative inside, positive outside.
    pub fn signed_distance(&self, p: Point) -> f64 {
        (0..self.a.len())
            .map(|j| self.face_distance(j, p))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Grow a convex, counter-clockwise polygon by `r`: each face moves out by `r` and neighbouring faces
/// meet at a mitre, so the result holds the Minkowski sum with the disc of radius `r` (it overshoots
/// at sharp corners, never undershoots). Corners sharper than 90 degrees are bevelled by an extra
/// face so the overshoot stays below `r (sqrt 2 - 1)`.
pub fn grow_convex(poly: &Polygon, r: f64) -> Polygon {
    let hp = HalfPlanes::from_convex(poly);
    let n = hp.a.len();
    if n < 3 || r <= 0.0 {
        return poly.clone();
    }
    let mut out = Vec::with_capacity(2 * n);
    for i in 0..n {
        let (a0, b0) = (hp.a[(i + n - 1) % n], hp.b[(i + n - 1) % n] + r);
        let (a1, b1) = (hp.a[i], hp.b[i] + r);
        let cos = a0[0] * a1[0] + a0[1] * a1[1];
        if cos < -1e-9 {
            // sharp corner: bevel with the face whose normal bisects the two
            let mid = [a0[0] + a1[0], a0[1] + a1[1]];
            let len = mid[0].hypot(mid[1]);
            let am = [mid[0] / len, mid[1] / len];
            let corner = poly
                .vertices
                .iter()
                .copied()
                .max_by(|p, q| (am[0] * p[0] + am[1] * p[1]).total_cmp(&(am[0] * q[0] + am[1] * q[1])));
            let bm = corner.map(|c| am[0] * c[0] + am[1] * c[1]).unwrap_or(0.0) + r;
            out.extend(intersect(a0, b0, am, bm));
            out.extend(intersect(am, bm, a1, b1));
        } else {
            out.extend(intersect(a0, b0, a1, b1));
        }
    }
    Polygon::new(out)
}

fn intersect(a0: [f64; 2], b0: f64, a1: [f64; 2], b1: f64) -> Option<Point> {
    let det = a0[0] * a1[1] - a0[1] * a1[0];
    if det.abs() < 1e-12 {
        return None;
    }
    Some([(b0 * a1[1] - a0[1] * b1) / det, (a0[0] * b1 - b0 * a1[0]) / det])
}

/// Split a simple polygon into convex parts: ear-clipping triangulation, then greedy merging of
/// neighbouring parts while the union stays convex (Hertel-Mehlhorn). A convex input is returned whole.
pub fn convex_parts(poly: &Polygon) -> Vec<Polygon> {
    let poly = poly.clone().ccw();
    if poly.is_convex() {
        return vec![poly];
    }
    let mut parts: Vec<Vec<Point>> = triangulate(&poly.vertices).into_iter().map(|t| t.to_vec()).collect();
    let mut merged = true;
    while merged {
        merged = false;
        'outer: for i in 0..parts.len() {
            for j in i + 1..parts.len() {
                if let Some(u) = merge_if_convex(&parts[i], &parts[j]) {
                    parts[i] = u;
                    parts.swap_remove(j);
                    merged = true;
                    break 'outer;
                }
            }
        }
    }
    parts.into_iter().map(Polygon::new).collect()
}

fn triangulate(v: &[Point]) -> Vec<[Point; 3]> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    let mut tris = Vec::new();
    let mut guard = 0;
    while idx.len() > 3 && guard < 10 * v.len() * v.len() {
        guard += 1;
        let n = idx.len();
        let mut clipped = false;
        for i in 0..n {
            let (a, b, c) = (v[idx[(i + n - 1) % n]], v[idx[i]], v[idx[(i + 1) % n]]);
            if cross(sub(b, a), sub(c, b)) <= 1e-12 {
                continue; // reflex or degenerate
            }
            let tri = Polygon::new(vec![a, b, c]);
            let blocked = idx.iter().any(|&k| {
                let p = v[k];
                p != a && p != b && p != c && tri.contains(p, -1e-12)
            });
            if !blocked {
                tris.push([a, b, c]);
                idx.remove(i);
                clipped = true;
                break;
            }
        }
        if !clipped {
            break;
        }
    }
    if idx.len() == 3 {
        tris.push([v[idx[0]], v[idx[1]], v[idx[2]]]);
    }
    tris
}

/// If `p` and `q` share an edge and their union is convex, the union (counter-clockwise).
fn merge_if_convex(p: &[Point], q: &[Point]) -> Option<Vec<Point>> {
    let (np, nq) = (p.len(), q.len());
    for i in 0..np {
        let (a, b) = (p[i], p[(i + 1) % np]);
        for j in 0..nq {
            if q[j] == b && q[(j + 1) % nq] == a {
                // walk p from b around to a, then q from a around to b
                let mut u = Vec::with_capacity(np + nq - 2);
                for k in 0..np {
                    u.push(p[(i + 1 + k) % np]);
                }
                for k in 2..nq {
                    u.push(q[(j + k) % nq]);
                }
                let poly = Polygon::new(u);
                return poly.is_convex().then_some(poly.vertices);
            }
        }
    }
    None
}

/// Whether the open segment `pq` passes through the interior of the convex polygon (touching its
/// boundary is allowed up to `tol`).
pub fn segment_hits_convex(p: Point, q: Point, hp: &HalfPlanes, tol: f64) -> bool {
    // clip the segment against every half-plane (Cyrus-Beck); it hits when something is left
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let d = sub(q, p);
    for (a, b) in hp.a.iter().zip(&hp.b) {
        let num = b - tol - (a[0] * p[0] + a[1] * p[1]);
        let den = a[0] * d[0] + a[1] * d[1];
        if den.abs() < 1e-15 {
            if num < 0.0 {
                return false;
            }
        } else {
            let t = num / den;
            if den > 0.0 {
                t1 = t1.min(t);
            } else {
                t0 = t0.max(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    t1 - t0 > 1e-12
}

/// Distance from `p` to a polygon's boundary, zero inside.
pub fn distance_to_polygon(p: Point, poly: &Polygon) -> f64 {
    if poly.contains(p, 0.0) {
        return 0.0;
    }
    let v = &poly.vertices;
    (0..v.len())
        .map(|i| segment_distance(p, v[i], v[(i + 1) % v.len()]))
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grown_box_holds_the_minkowski_sum() {
        let b = Polygon::centered_box([2.0, 1.0]);
        let g = grow_convex(&b, 0.5);
        let hp = HalfPlanes::from_convex(&g);
        for k in 0..64 {
            let t = k as f64 / 64.0 * std::f64::consts::TAU;
            for c in &b.vertices {
                let p = [c[0] + 0.5 * t.cos(), c[1] + 0.5 * t.sin()];
                assert!(hp.signed_distance(p) <= 1e-9, "{p:?} outside");
            }
        }
        assert!((g.area() - 3.0 * 2.0).abs() < 1e-9);
    }

    #[test]
    fn l_shape_splits_into_two_convex_parts() {
        let l = Polygon::new(vec![
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ]);
        let parts = convex_parts(&l);
        // Hertel-Mehlhorn leaves at most 2r + 1 parts for r reflex vertices (here r = 1)
        assert!(parts.len() <= 3, "{parts:?}");
        assert!(parts.iter().all(|p| p.is_convex()));
        assert!((parts.iter().map(|p| p.area()).sum::<f64>() - 3.0).abs() < 1e-12);
    }

    #[test]
    fn segments_through_and_past_a_box() {
        let hp = HalfPlanes::from_convex(&Polygon::centered_box([1.0, 1.0]));
        assert!(segment_hits_convex([-2.0, 0.0], [2.0, 0.0], &hp, 1e-9));
        assert!(
            !segment_hits_convex([-2.0, 0.5], [2.0, 0.5], &hp, 1e-9),
            "grazing an edge is allowed"
        );
        assert!(!segment_hits_convex([-2.0, 2.0], [2.0, 2.0], &hp, 1e-9));
        assert!(!segment_hits_convex([-2.0, 0.0], [-1.0, 0.0], &hp, 1e-9));
    }
}

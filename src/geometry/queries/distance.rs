//! The pocket's axis in the search ([`Axis`]: a line for a cylindrical pocket, a point for a
//! spherical one) and exact distances between points, lines, segments and triangles (m), on
//! which the broad phase, the bounds and the tests rest.

use nalgebra::Vector3;

/// The pocket's axis, pocket frame: a line `origin + t direction` (`direction` unit) or a
/// point.
#[derive(Debug, Clone, Copy)]
pub(super) enum Axis {
    Line {
        origin: Vector3<f64>,
        direction: Vector3<f64>,
    },
    Point(Vector3<f64>),
}

impl Axis {
    /// `(s, dir, t)`: distance of `p` from the axis, unit direction from the axis towards it
    /// (across a line; zero on the axis), position along a line axis (0 for a point).
    pub(super) fn decompose(&self, p: &Vector3<f64>) -> (f64, Vector3<f64>, f64) {
        let (across, t) = match self {
            Axis::Line { origin, direction } => {
                let x = p - origin;
                let t = direction.dot(&x);
                (x - direction * t, t)
            }
            Axis::Point(c) => (p - c, 0.0),
        };
        let s = across.norm();
        let dir = if s > 0.0 {
            across / s
        } else {
            Vector3::zeros()
        };
        (s, dir, t)
    }

    /// Distance of `p` from the axis, m.
    pub(super) fn distance(&self, p: &Vector3<f64>) -> f64 {
        self.decompose(p).0
    }

    /// Exact distance from the axis to the triangle `corners`, m.
    pub(super) fn triangle_distance(&self, corners: &[Vector3<f64>; 3]) -> f64 {
        match self {
            Axis::Line { origin, direction } => line_triangle_distance(origin, direction, corners),
            Axis::Point(c) => point_triangle_distance(c, corners),
        }
    }
}

/// The component of `x` perpendicular to the unit vector `d`.
fn perpendicular(x: &Vector3<f64>, d: &Vector3<f64>) -> Vector3<f64> {
    x - d * d.dot(x)
}

/// Exact distance from the line `o + t d` (`d` unit) to the segment `[p, q]`: the squared
/// distance of `p + s (q - p)` from the line is a quadratic in `s`, minimised on `[0, 1]`.
fn line_segment_distance(
    o: &Vector3<f64>,
    d: &Vector3<f64>,
    p: &Vector3<f64>,
    q: &Vector3<f64>,
) -> f64 {
    let a = perpendicular(&(p - o), d);
    let e = perpendicular(&(q - p), d);
    let ee = e.norm_squared();
    let s = if ee > 0.0 {
        (-a.dot(&e) / ee).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + e * s).norm()
}

/// Exact distance from a point to the segment `[p, q]`.
fn point_segment_distance(x: &Vector3<f64>, p: &Vector3<f64>, q: &Vector3<f64>) -> f64 {
    let e = q - p;
    let ee = e.norm_squared();
    let s = if ee > 0.0 {
        ((x - p).dot(&e) / ee).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p + e * s - x).norm()
}

/// Whether `x`, a point in the plane of the triangle `[a, b, c]` with normal `n`, lies in it.
fn in_triangle(x: &Vector3<f64>, [a, b, c]: &[Vector3<f64>; 3], n: &Vector3<f64>) -> bool {
    (b - a).cross(&(x - a)).dot(n) >= 0.0
        && (c - b).cross(&(x - b)).dot(n) >= 0.0
        && (a - c).cross(&(x - c)).dot(n) >= 0.0
}

/// Exact distance from the line `o + t d` (`d` unit) to a triangle. The distance from a line is
/// convex and, restricted to the triangle's plane, least where the line pierces it: so the
/// minimum over the triangle is 0 if the line pierces it, else it lies on an edge.
fn line_triangle_distance(o: &Vector3<f64>, d: &Vector3<f64>, tri: &[Vector3<f64>; 3]) -> f64 {
    let [a, b, c] = tri;
    let n = (b - a).cross(&(c - a));
    let along = n.dot(d);
    if along != 0.0 {
        let x = o + d * (n.dot(&(a - o)) / along);
        if in_triangle(&x, tri, &n) {
            return 0.0;
        }
    }
    line_segment_distance(o, d, a, b)
        .min(line_segment_distance(o, d, b, c))
        .min(line_segment_distance(o, d, c, a))
}

/// Exact distance from a point to a triangle: to its plane if the point projects inside it,
/// else to the nearest edge.
pub(super) fn point_triangle_distance(x: &Vector3<f64>, tri: &[Vector3<f64>; 3]) -> f64 {
    let [a, b, c] = tri;
    let n = (b - a).cross(&(c - a));
    let nn = n.norm_squared();
    if nn > 0.0 {
        let foot = x - n * (n.dot(&(x - a)) / nn);
        if in_triangle(&foot, tri, &n) {
            return (x - foot).norm();
        }
    }
    point_segment_distance(x, a, b)
        .min(point_segment_distance(x, b, c))
        .min(point_segment_distance(x, c, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact line-triangle distance against a dense sampling of the triangle (the sampled
    /// minimum can only be larger, by at most the sampling step). Triangles pierced, missed,
    /// parallel to the line.
    #[test]
    fn line_triangle_distance_is_exact() {
        let o = Vector3::new(0.1, -0.2, 0.3);
        let d = Vector3::new(0.3, 0.5, 0.8).normalize();
        let tris = [
            [
                Vector3::new(1.0, 0.0, 0.0),
                Vector3::new(0.0, 1.0, 0.0),
                Vector3::new(0.0, 0.0, 1.0),
            ],
            [
                Vector3::new(2.0, 0.0, 0.0),
                Vector3::new(2.5, 1.0, 0.2),
                Vector3::new(3.0, -0.5, 1.0),
            ],
            [
                o + Vector3::new(1.0, 0.0, 0.0),
                o + Vector3::new(1.0, 0.0, 0.0) + d,
                o + Vector3::new(1.5, 1.0, -0.5),
            ],
        ];
        for tri in &tris {
            let exact = line_triangle_distance(&o, &d, tri);
            let [a, b, c] = tri;
            let k = 400;
            let mut sampled = f64::INFINITY;
            for i in 0..=k {
                for j in 0..=k - i {
                    let p = a + (b - a) * (i as f64 / k as f64) + (c - a) * (j as f64 / k as f64);
                    sampled = sampled.min(perpendicular(&(p - o), &d).norm());
                }
            }
            assert!(exact <= sampled + 1e-14, "{exact} > {sampled}");
            assert!(sampled - exact < 1e-2, "{exact} vs {sampled}");
            // And the point distance likewise.
            let x = Vector3::new(0.7, 0.7, 0.7);
            let exact = point_triangle_distance(&x, tri);
            let mut sampled = f64::INFINITY;
            for i in 0..=k {
                for j in 0..=k - i {
                    let p = a + (b - a) * (i as f64 / k as f64) + (c - a) * (j as f64 / k as f64);
                    sampled = sampled.min((p - x).norm());
                }
            }
            assert!(
                exact <= sampled + 1e-14 && sampled - exact < 1e-2,
                "{exact} vs {sampled}"
            );
        }
        // The first triangle is pierced by the line through (0.2, 0.2, 0.2) along (1, 1, 1).
        let d1 = Vector3::new(1.0, 1.0, 1.0).normalize();
        assert_eq!(
            line_triangle_distance(&Vector3::new(0.2, 0.2, 0.2), &d1, &tris[0]),
            0.0
        );
    }
}

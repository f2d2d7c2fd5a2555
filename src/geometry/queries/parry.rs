//! The one file of the crate that names parry3d: a leaf's triangle ([`Tri`]), whose nearest
//! point to a ball centre is parry's projection onto the triangle (Voronoi regions of its
//! vertices, edges and face; degenerate triangles included), with what the plane test before
//! it needs, and the face region's test that spares the projection where the centre's foot on
//! the plane falls inside the triangle (then the foot is the nearest point). Its types stay
//! here: the rest of the module sees nalgebra vectors.

use crate::geometry::mesh::Mesh;
use nalgebra::Vector3;
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
#[cfg(test)]
use parry3d_f64::shape::TriMesh;
use parry3d_f64::shape::Triangle;

/// A triangle of a half: parry's triangle (which finds the nearest point, degenerate triangles
/// included) and what the plane test before it needs.
#[derive(Debug, Clone, Copy)]
pub(super) struct Tri {
    pub(super) a: Vector3<f64>,
    shape: Triangle,
    /// Unit normal (zero for a degenerate triangle).
    pub(super) normal: Vector3<f64>,
    /// The dual basis of the edges `ab`, `ac` in the plane: a point `q` of the plane is
    /// `a + u ab + v ac` with `u = dual_u . (q - a)`, `v = dual_v . (q - a)` (both in the
    /// plane, so a point off it gives its foot's coordinates). Zero for a degenerate triangle,
    /// whose face region is never taken.
    dual_u: Vector3<f64>,
    dual_v: Vector3<f64>,
    /// `1/|dual_u|`, `1/|dual_v|`, `1/|dual_u + dual_v|`: the foot's distances, in the plane,
    /// to the lines `u = 0` (through `a`, `c`), `v = 0` (through `a`, `b`) and `u + v = 1`
    /// (through `b`, `c`) are `|u|`, `|v|` and `|u + v - 1|` times them. Zero for a
    /// degenerate triangle.
    line_scales: [f64; 3],
    /// m^2 (zero for a degenerate triangle), and the centroid.
    pub(super) area: f64,
    pub(super) centroid: Vector3<f64>,
    /// Index in the original mesh.
    pub(super) original: u32,
}

impl Tri {
    /// Triangle `t` of `mesh`, and its plane test's data.
    pub(super) fn new(mesh: &Mesh, t: usize) -> (Self, Plane) {
        let [a, b, c] = mesh.corners(t);
        let (ab, ac) = (b - a, c - a);
        let normal = mesh.normal(t);
        // Gram matrix [[ab.ab, ab.ac], [ab.ac, ac.ac]] inverted: dual_u = (ac.ac ab - ab.ac ac)
        // / det, dual_v = (ab.ab ac - ab.ac ab) / det. A triangle whose determinant is not
        // clearly positive (thin to 1e-10 of its edges' squared lengths) has no face region:
        // parry projects it.
        let (uu, uv, vv) = (ab.dot(&ab), ab.dot(&ac), ac.dot(&ac));
        let det = uu * vv - uv * uv;
        let (dual_u, dual_v) = if normal != Vector3::zeros() && det > 1e-10 * uu * vv {
            ((vv * ab - uv * ac) / det, (uu * ac - uv * ab) / det)
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        let inverse_norm = |d: Vector3<f64>| {
            if d == Vector3::zeros() {
                0.0
            } else {
                1.0 / d.norm()
            }
        };
        let tri = Self {
            a,
            shape: Triangle::new(to_parry(&a), to_parry(&b), to_parry(&c)),
            normal,
            dual_u,
            dual_v,
            line_scales: [
                inverse_norm(dual_u),
                inverse_norm(dual_v),
                inverse_norm(dual_u + dual_v),
            ],
            area: mesh.area_of(t),
            centroid: mesh.centroid(t),
            original: t as u32,
        };
        let plane = Plane {
            a,
            normal,
            flat: normal.dot(&ab).abs().max(normal.dot(&ac).abs())
                + 1e-12 * (ab.norm() + ac.norm()),
        };
        (tri, plane)
    }

    /// The point of the triangle nearest `p`: the foot of `p` on the plane when it falls
    /// inside the triangle (its coordinates `u, v >= 0`, `u + v <= 1`: the face's Voronoi
    /// region, Ericson, *Real-Time Collision Detection*, 2005, §5.1.5), else parry's
    /// projection onto the triangle as a surface (Voronoi regions of its vertices and edges;
    /// degenerate triangles). The two agree on the region's border, where the foot lies on an
    /// edge. (The searches call [`Tri::nearest_within`].)
    #[cfg(test)]
    pub(super) fn nearest(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.nearest_within(p, 0.0, f64::INFINITY)
            .expect("every triangle is within an infinite limit")
    }

    /// [`Tri::nearest`], or `None` when the triangle is surely farther from `p` than
    /// `sqrt(limit2)`, which spares parry's projection of a triangle the search would
    /// discard: outside the face region, the triangle lies beyond each edge line its foot is
    /// outside of (`u < 0`, `v < 0` or `u + v > 1`), so the foot's distance to that line,
    /// with `height` (a lower bound on `p`'s distance to the plane, [`Plane::height`]),
    /// bounds the distance from below (Pythagoras across the plane), here less 1e-9 of it
    /// for rounding. A triangle within the limit gives the same point as [`Tri::nearest`].
    #[inline]
    pub(super) fn nearest_within(
        &self,
        p: &Vector3<f64>,
        height: f64,
        limit2: f64,
    ) -> Option<Vector3<f64>> {
        let ap = p - self.a;
        let (u, v) = (self.dual_u.dot(&ap), self.dual_v.dot(&ap));
        if u >= 0.0 && v >= 0.0 && u + v <= 1.0 && self.dual_u != Vector3::zeros() {
            return Some(p - self.normal.dot(&ap) * self.normal);
        }
        let [su, sv, sw] = self.line_scales;
        let beyond = (-u * su).max(-v * sv).max((u + v - 1.0) * sw).max(0.0);
        if (height * height + beyond * beyond) * (1.0 - 1e-9) > limit2 {
            return None;
        }
        let q = self.shape.project_local_point(to_parry(p), false).point;
        Some(Vector3::new(q.x, q.y, q.z))
    }
}

/// What the plane test of a triangle reads, kept apart from its [`Tri`] (56 bytes against
/// 208) so that a leaf's tests read little memory:
/// a vertex `a`, the unit normal (zero for a degenerate triangle), and how far the triangle's
/// points can be from the plane through `a` normal to it (the height of `b` and `c` above it,
/// and a margin for rounding).
#[derive(Debug, Clone, Copy)]
pub(super) struct Plane {
    a: Vector3<f64>,
    normal: Vector3<f64>,
    flat: f64,
}

impl Plane {
    /// A lower bound on the distance from `p` to the triangle: its height above the plane
    /// less `flat`, whatever the normal's accuracy, m.
    #[inline]
    pub(super) fn height(&self, p: &Vector3<f64>) -> f64 {
        (self.normal.dot(&(p - self.a)).abs() - self.flat).max(0.0)
    }
}

fn to_parry(p: &Vector3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

/// The search the patch trees replaced, for the cost test's baseline: one parry `TriMesh` per
/// half of a pocket mesh (leading: centroid v > 0; trailing), searched by parry's own tree.
#[cfg(test)]
pub(super) struct TriMeshHalves(Vec<TriMesh>);

#[cfg(test)]
impl TriMeshHalves {
    pub(super) fn new(mesh: &Mesh) -> Self {
        let vertices: Vec<Vector> = mesh.vertices.iter().map(|&p| to_parry(&p.into())).collect();
        Self(
            [true, false]
                .iter()
                .map(|&leading| {
                    let idx = (0..mesh.triangles.len())
                        .filter(|&t| (mesh.centroid(t).y > 0.0) == leading)
                        .map(|t| mesh.triangles[t])
                        .collect();
                    TriMesh::new(vertices.clone(), idx).unwrap()
                })
                .collect(),
        )
    }

    /// The distances from `c` (pocket frame, m) to the nearest point of each half, summed, m.
    pub(super) fn distance_sum(&self, c: [f64; 3]) -> f64 {
        let c = to_parry(&c.into());
        self.0
            .iter()
            .map(|h| (h.project_local_point(c, false).point - c).length())
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::super::distance::point_triangle_distance;
    use super::super::test_pockets::Lcg;
    use super::*;

    /// The nearest point of a triangle ([`Tri::nearest`]: the face region's foot, or parry's
    /// projection) against the plane-or-edges distance ([`point_triangle_distance`]) and
    /// against parry's projection alone: random triangles (acute, obtuse, thin) and points all
    /// around them, in every region; the plane test's lower bound ([`Plane::height`]); and
    /// [`Tri::nearest_within`]: at limits from 0.5 to 1.5 times the distance, `None` only for
    /// a triangle beyond the limit (the bound a true lower bound), else the same point (the
    /// same bits); and `None` often (the test not vacuous: more than a tenth of the cases).
    #[test]
    fn nearest_point_of_a_triangle_is_exact() {
        let mut rng = Lcg(31);
        let mut spared = 0;
        let mut r3 = |k: f64| Vector3::new(rng.uniform(), rng.uniform(), rng.uniform()) * k;
        for i in 0..20_000 {
            let (a, b) = (r3(1.0), r3(1.0));
            // Every tenth one thin: c near the line ab.
            let c = if i % 10 == 0 {
                a + (b - a) * 1.7 + r3(1e-3)
            } else {
                r3(1.0)
            };
            let mesh = Mesh::new(vec![a.into(), b.into(), c.into()], vec![[0, 1, 2]]);
            let (tri, plane) = Tri::new(&mesh, 0);
            let p = r3(3.0) - Vector3::repeat(1.0);
            let nearest = tri.nearest(&p);
            let d = (nearest - p).norm();
            let exact = point_triangle_distance(&p, &[a, b, c]);
            assert!((d - exact).abs() < 1e-13, "{i}: {d} vs {exact}");
            // The face region's foot is parry's point (to rounding, 1e-13 of the unit
            // triangle).
            let q = tri.shape.project_local_point(to_parry(&p), false).point;
            let by_parry = Vector3::new(q.x, q.y, q.z);
            assert!(
                (nearest - by_parry).norm() < 1e-13,
                "{i}: {nearest} vs {by_parry}"
            );
            assert!(plane.height(&p) <= exact + 1e-15);
            let limit = exact * (0.5 + (i % 11) as f64 / 10.0);
            match tri.nearest_within(&p, plane.height(&p), limit * limit) {
                None => {
                    assert!(exact > limit, "{i}: spared at {exact} within {limit}");
                    spared += 1;
                }
                Some(point) => assert_eq!(point, nearest, "{i}"),
            }
        }
        assert!(spared > 2_000, "{spared} spared of 20000");
    }
}

//! The exact lower bounds a node of a half's tree ([`super::patch_tree`]) carries on the
//! distance from a ball centre to any point of its triangles: about the pocket axis
//! ([`AxisBound`]) and about a focal point ([`ShellBound`]), each over a cone of directions
//! ([`Cone`]) holding the triangles, and, for a leaf, its box about its own normal
//! ([`PatchBox`]). Each bound is the exact distance from the centre to a
//! region known to hold the triangles, so the search may pass over a node whose bound is at or
//! beyond the best distance found (the [module docs](super), "The bounds of a node").

use super::distance::Axis;
use crate::geometry::mesh::Mesh;
use nalgebra::Vector3;

/// A node whose directions spread wider than this about their mean gets no cone (its bound
/// uses `theta = 0`); the cone argument needs a convex cone, below 90 degrees.
const MAX_CONE_HALF_ANGLE_COS: f64 = 0.17364817766693041; // cos 80 deg

/// A cone of directions holding unit vectors (convex: a half-angle below 80 degrees), or none
/// (all directions). A cone about a line axis is planar (its directions are perpendicular to
/// the line): its two edges give the gap to a direction without a square root.
#[derive(Debug, Clone, Copy)]
pub(super) enum Cone {
    None,
    /// Unit axis, and the half-angle's cosine and sine.
    Solid {
        axis: Vector3<f64>,
        cos: f64,
        sin: f64,
    },
    /// In the plane perpendicular to a line: unit axis, the half-angle's cosine, and the unit
    /// edges (the axis turned by the half-angle either way).
    Planar {
        axis: Vector3<f64>,
        cos: f64,
        edges: [Vector3<f64>; 2],
    },
}

impl Cone {
    /// The cone about the mean of the unit vectors `dirs` (`None` for a zero one: no cone);
    /// planar, perpendicular to the unit `normal`, if given (the directions must be).
    pub(super) fn of(
        dirs: impl Iterator<Item = Option<Vector3<f64>>> + Clone,
        normal: Option<Vector3<f64>>,
    ) -> Self {
        let mut sum = Vector3::zeros();
        for d in dirs.clone() {
            match d {
                Some(d) => sum += d,
                None => return Cone::None,
            }
        }
        if sum.norm() == 0.0 {
            return Cone::None;
        }
        let axis = sum.normalize();
        // Rounding margin: the cone is widened by about 1e-12 rad.
        let cos = dirs.flatten().map(|d| axis.dot(&d)).fold(1.0, f64::min) - 1e-12;
        if cos < MAX_CONE_HALF_ANGLE_COS {
            return Cone::None;
        }
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        match normal {
            None => Cone::Solid { axis, cos, sin },
            Some(n) => {
                let side = n.cross(&axis);
                Cone::Planar {
                    axis,
                    cos,
                    edges: [axis * cos + side * sin, axis * cos - side * sin],
                }
            }
        }
    }

    /// Cosine of the angle from the unit vector `dir` (perpendicular to the line, for a planar
    /// cone) to the nearest direction of the cone: 1 inside it, and for no cone. A zero `dir`
    /// gives at most the cosine for any direction.
    #[inline]
    fn cos_gap(&self, dir: &Vector3<f64>) -> f64 {
        match self {
            Cone::None => 1.0,
            Cone::Solid { axis, cos, sin } => {
                let cos_a = axis.dot(dir);
                if cos_a >= *cos {
                    1.0
                } else {
                    let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
                    cos_a * cos + sin_a * sin
                }
            }
            Cone::Planar { axis, cos, edges } => {
                if axis.dot(dir) >= *cos {
                    1.0
                } else {
                    // The edge on the direction's side is the nearer.
                    edges[0].dot(dir).max(edges[1].dot(dir))
                }
            }
        }
    }
}

/// A node's bound about the axis: its triangles lie at least `rho_min` from the axis, in
/// directions (from the axis) inside `cone`, and (line axis) in an interval along it.
#[derive(Debug, Clone, Copy)]
pub(super) struct AxisBound {
    /// Smallest distance of the triangles from the axis, m (exact).
    pub(super) rho_min: f64,
    pub(super) cone: Cone,
    /// Positions along a line axis, m (infinite for a point).
    along: [f64; 2],
}

impl AxisBound {
    /// The bound of `triangles` of `mesh`, `rho[t]` the distance of triangle `t` from the axis,
    /// `at_axis[v]` vertex `v` decomposed about it ([`Axis::decompose`]).
    pub(super) fn of(
        mesh: &Mesh,
        axis: &Axis,
        at_axis: &[(f64, Vector3<f64>, f64)],
        triangles: &[u32],
        rho: &[f64],
    ) -> Self {
        let mut rho_min = f64::INFINITY;
        let mut along = [f64::INFINITY, f64::NEG_INFINITY];
        let corners = |t: u32| mesh.triangles[t as usize].map(|v| &at_axis[v as usize]);
        for &t in triangles {
            rho_min = rho_min.min(rho[t as usize]);
            for (_, _, t) in corners(t) {
                along = [along[0].min(*t), along[1].max(*t)];
            }
        }
        if matches!(axis, Axis::Point(_)) {
            along = [f64::NEG_INFINITY, f64::INFINITY];
        }
        let cone = Cone::of(
            triangles
                .iter()
                .flat_map(|&t| corners(t).map(|(s, dir, _)| (*s > 0.0).then_some(*dir))),
            match axis {
                Axis::Line { direction, .. } => Some(*direction),
                Axis::Point(_) => None,
            },
        );
        Self {
            rho_min,
            cone,
            along,
        }
    }

    /// Lower bound on the squared distance from a centre at `s` from the axis in the unit
    /// direction `dir` (zero when `s = 0`), at `t` along a line axis, to any point of the
    /// triangles: the exact squared distance to the region they are known to lie in.
    #[inline]
    pub(super) fn lower_bound_squared(&self, s: f64, dir: &Vector3<f64>, t: f64) -> f64 {
        // With `theta` the angle to the cone: the nearest point of the region is at `rho_min`
        // in the direction `theta` from the centre's, or at `s cos theta` if farther.
        let cos_theta = self.cone.cos_gap(dir);
        let across = (self.rho_min - s * cos_theta).max(0.0);
        let gap = (self.along[0] - t).max(t - self.along[1]).max(0.0);
        across * across + s * s * (1.0 - cos_theta * cos_theta).max(0.0) + gap * gap
    }
}

/// A node's bound about a focal point `f`: its triangles lie in the shell
/// `r_in <= |x - f| <= r_out`, in directions from `f` inside `cone`.
#[derive(Debug, Clone, Copy)]
pub(super) struct ShellBound {
    pub(super) r_in: f64,
    pub(super) r_out: f64,
    pub(super) cone: Cone,
}

impl ShellBound {
    /// The bound of `triangles` about a focal point, `r[t]` the distance of triangle `t` from
    /// it and `at_focal[v]` vertex `v` seen from it (its distance, and its unit direction,
    /// none at the point itself: [`ShellBound::vertices_about`]).
    pub(super) fn of(
        mesh: &Mesh,
        triangles: &[u32],
        r: &[f64],
        at_focal: &[(f64, Option<Vector3<f64>>)],
    ) -> Self {
        let corners = |t: u32| mesh.triangles[t as usize].map(|v| &at_focal[v as usize]);
        let mut r_in = f64::INFINITY;
        let mut r_out: f64 = 0.0;
        for &t in triangles {
            r_in = r_in.min(r[t as usize]);
            for (distance, _) in corners(t) {
                r_out = r_out.max(*distance);
            }
        }
        let cone = Cone::of(
            triangles
                .iter()
                .flat_map(|&t| corners(t).map(|(_, direction)| *direction)),
            None,
        );
        // (r_in is at most every vertex's distance but for rounding.)
        Self {
            r_in,
            r_out: r_out.max(r_in),
            cone,
        }
    }

    /// Every vertex of `mesh` seen from `f`: its distance, and its unit direction (none at `f`
    /// itself), computed once for the bounds of every node about `f`.
    pub(super) fn vertices_about(
        mesh: &Mesh,
        f: &Vector3<f64>,
    ) -> Vec<(f64, Option<Vector3<f64>>)> {
        (0..mesh.vertices.len())
            .map(|v| {
                let x = mesh.vertex(v) - f;
                let n = x.norm();
                (n, (n > 0.0).then(|| x / n))
            })
            .collect()
    }

    /// Lower bound on the squared distance from the point `f + e dir` (`dir` unit, or zero
    /// when `e = 0`) to any point of the triangles: the exact squared distance to the region
    /// they are known to lie in. Its nearest point is in the direction of the cone nearest
    /// `dir`, at the angle `psi` from it, and at the radius nearest `e cos psi` in
    /// `[r_in, r_out]`.
    #[inline]
    pub(super) fn lower_bound_squared(&self, dir: &Vector3<f64>, e: f64) -> f64 {
        let cos_psi = self.cone.cos_gap(dir);
        let foot = e * cos_psi;
        let radial = foot.max(self.r_in).min(self.r_out) - foot;
        radial * radial + e * e * (1.0 - cos_psi * cos_psi).max(0.0)
    }
}

/// A box holding a node's triangles in a frame of its own: one axis along their mean normal,
/// two across it. A leaf is a patch of a few triangles, flat to within its sagitta, so its box
/// is thin, and the distance to it is within micrometres of the distance to the patch, where
/// the bounds about the axis and about a focal point are loose by the depth of a wear scar
/// the patch lies in or beside (a groove's floor, a scar's rim): in the worn reference
/// pocket a touching ball's search passes over most of the leaves it searched without it.
#[derive(Debug, Clone, Copy)]
pub(super) struct PatchBox {
    origin: Vector3<f64>,
    /// Orthonormal: the mean normal last.
    axes: [Vector3<f64>; 3],
    /// The vertices' coordinates along each axis from `origin` lie in `[low[k], high[k]]`
    /// (widened for rounding).
    low: [f64; 3],
    high: [f64; 3],
}

impl PatchBox {
    /// The box of the triangles (mesh indices) about their area-weighted mean normal (the z
    /// axis if that is zero): it holds every vertex, so every triangle (their convex hulls).
    pub(super) fn of(mesh: &Mesh, triangles: &[u32]) -> Self {
        let corners = || triangles.iter().flat_map(|&t| mesh.corners(t as usize));
        let sum: Vector3<f64> = triangles
            .iter()
            .map(|&t| mesh.scaled_normal(t as usize))
            .sum();
        let n = sum.try_normalize(0.0).unwrap_or_else(Vector3::z);
        // Across it: n crossed with the coordinate axis it is least along.
        let k = n.iamin();
        let u = n.cross(&Vector3::ith(k, 1.0)).normalize();
        let axes = [u, n.cross(&u), n];
        let origin = corners().next().unwrap_or_default();
        let (mut low, mut high) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in corners() {
            for k in 0..3 {
                let x = axes[k].dot(&(p - origin));
                low[k] = low[k].min(x);
                high[k] = high[k].max(x);
            }
        }
        // Rounding: the coordinates of a point and the axes' orthogonality err by about 1e-16
        // of the distances involved; 1e-12 of the box's size and 1e-15 m covers it.
        let size = (0..3).map(|k| high[k] - low[k]).fold(0.0, f64::max);
        let margin = 1e-12 * size + 1e-15;
        for k in 0..3 {
            low[k] -= margin;
            high[k] += margin;
        }
        Self {
            origin,
            axes,
            low,
            high,
        }
    }

    /// The squared distance from `c` to the box: a lower bound on the squared distance from
    /// `c` to any of the triangles.
    #[inline]
    pub(super) fn lower_bound_squared(&self, c: &Vector3<f64>) -> f64 {
        let q = c - self.origin;
        let mut d2 = 0.0;
        for k in 0..3 {
            let x = self.axes[k].dot(&q);
            let gap = (self.low[k] - x).max(x - self.high[k]).max(0.0);
            d2 += gap * gap;
        }
        d2
    }
}

#[cfg(test)]
mod tests {
    use super::super::distance::point_triangle_distance;
    use super::super::test_pockets::*;
    use super::super::{PocketAxis, PocketQuery};
    use crate::scenario::PocketShape;

    /// Every node's bounds (about the axis, and about each focal point) are below the exact
    /// distance from the centre to each of its triangles, for ball centres in and around the
    /// scars and anywhere in the pocket: the search's exactness rests on it.
    #[test]
    fn node_bounds_are_lower_bounds() {
        let mut rng = Lcg(2024);
        let meshes = [
            scarred_pocket(),
            imperfect_scar(0.0, 1e-6, &mut rng),
            imperfect_scar(20e-6, 0.0, &mut rng),
        ];
        for mesh in &meshes {
            let q =
                PocketQuery::new(mesh, PocketAxis::for_shape(PocketShape::Cylindrical)).unwrap();
            for i in 0..60 {
                let c = random_centre(&mut rng, PocketShape::Cylindrical, i % 2 == 0);
                let (s, dir, t) = q.axis.decompose(&c);
                for half in &q.halves {
                    // The exact distance from c to each triangle, in the half's order.
                    let exact: Vec<f64> = half
                        .tris
                        .iter()
                        .map(|tri| {
                            point_triangle_distance(&c, &mesh.corners(tri.original as usize))
                        })
                        .collect();
                    for (n, node) in half.nodes.iter().enumerate() {
                        let nearest = exact[node.range[0] as usize..node.range[1] as usize]
                            .iter()
                            .fold(f64::INFINITY, |a, &b| a.min(b));
                        let lb = node.bound.lower_bound_squared(s, &dir, t).sqrt();
                        assert!(
                            lb <= nearest + 1e-18,
                            "axis bound {lb} > {nearest}, node {n}"
                        );
                        if let Some(leaf_box) = &half.boxes[n] {
                            let lb = leaf_box.lower_bound_squared(&c).sqrt();
                            assert!(
                                lb <= nearest + 1e-18,
                                "box bound {lb} > {nearest}, node {n}"
                            );
                        }
                        for (k, f) in half.focal.iter().enumerate() {
                            let delta = c - f.point;
                            let e = delta.norm();
                            let lb = half.shells[n * half.focal.len() + k]
                                .lower_bound_squared(&(delta / e), e)
                                .sqrt();
                            assert!(
                                lb <= nearest + 1e-18,
                                "shell bound {lb} > {nearest}, node {n}"
                            );
                        }
                    }
                }
            }
        }
    }
}

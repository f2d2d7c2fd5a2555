//! Ball/wall contact queries on a pocket mesh. This is the only file of the crate that names
//! parry3d: its math types stay here, the API takes and returns `[f64; 3]`. The search of the
//! mesh (which triangles can hold the nearest point) is this module's; the nearest point of
//! each triangle it searches is parry's triangle projection.
//!
//! A [`PocketQuery`] holds a pocket mesh (pocket frame, m) split into its leading half
//! (triangles whose centroid has v > 0) and its trailing half (v <= 0), so that a ball jammed in
//! a worn pocket can touch both walls at once. For one ball it returns the deepest point of each
//! half, which is exact for a sphere: the deepest point of a sphere against a surface is the
//! surface point nearest its centre.
//!
//! **Broad phase.** At construction the query computes, exactly, the smallest distance
//! `reach_bound` from the pocket axis (a line for a cylindrical pocket, the centre point for a
//! spherical one) to any triangle. A ball whose farthest point from the axis,
//! `distance(centre, axis) + radius`, is below it cannot reach any wall: [`PocketQuery::contacts`]
//! then returns nothing without searching a triangle.
//!
//! **Trees of patches.** A ball nearly filling its pocket is at almost the same distance from
//! every triangle of the wall, and a tree of bounding boxes cannot prune a nearest-point search
//! from inside a tube (one parry `TriMesh` per half visits nearly all its triangles, 19 us per
//! call on the 96 x 16 reference pocket). So each half is a binary tree of nested patches
//! (median splits of the triangle centroids along their longest extent, down to leaves of at
//! most [`PATCH_TRIANGLES`] triangles), every node carrying exact lower bounds on the distance
//! from a ball centre to any of its points. The search descends nearer bound first, passing
//! over every node whose bound is at or beyond the best distance found (at first the ball
//! radius), and searches a leaf triangle by triangle (the distance to the triangle's plane
//! first, then the exact nearest point by Voronoi regions): the same nearest point as a search
//! of the whole half (tested against an exhaustive search, and every node's bounds against
//! its triangles).
//!
//! The bounds of a node:
//!
//! - **About the axis.** Its triangles lie at least `rho_min` from the axis (exact line- or
//!   point-triangle distances), in directions (from the axis) inside a cone of half-angle
//!   `beta` (the cone of the vertex directions holds every point's, being convex), and, for a
//!   line axis, in an interval along it. The bound is the exact distance from the centre to that
//!   region: with the centre at `s` from the axis, its direction at `theta` from the cone, and
//!   the axial gap `g`, `sqrt(max(rho_min - s cos theta, 0)^2 + (s sin theta)^2 + g^2)`. Tight
//!   on a cylindrical or spherical wall about the axis: the new pocket.
//! - **About a focal point.** A wear scar that conforms to the ball is a dimple of the ball's
//!   radius about where the ball's centre stood, not about the axis: the bound above is loose
//!   there by micrometres, while a ball pressed into the scar is within a micrometre of
//!   hundreds of its triangles. So each half finds its scars' centres, its *focal points*
//!   ([`MAX_FOCAL_POINTS`] at most): leaves whose normals through the triangles' circumcentres
//!   meet in one point (within [`FOCAL_SEED_TOLERANCE`]), of a sphere smaller than the pocket
//!   and centred inside it (a ball wore it), seed a sphere fitted to the scar's vertices
//!   (refitted to the vertices within three RMS residuals until these stay the same; kept
//!   within [`FOCAL_FIT_TOLERANCE`]). About each focal point `f` every node stores the shell
//!   `r_in <= |x - f| <= r_out` (exact point-triangle distances, vertex distances) and the cone
//!   of the directions from `f` holding its triangles, and the bound is the exact distance from
//!   the ball centre to that region. A query uses the focal point nearest the ball centre if
//!   within [`FOCAL_REACH`] of its shell's radius (a ball in or near the scar), and the larger
//!   of the two bounds. A ball pressed into a conforming scar then searches 2 to 4 leaves, as
//!   one against the new pocket does. A scar that is not one sphere (the ball's centre swept
//!   along a path while it wore: a groove) gets a focal point at its middle only, and a ball
//!   in it searches tens of leaves (exact still, a few microseconds).
//!
//! **One contact or two.** The halves meet on the seams v = 0 (the pocket's axial sides, where
//! a ball pushed along the cage axis touches). There both halves report a nearest point: the
//! same point on an ideal surface, two mirror points on a faceted one (a ball pushed towards a
//! vertex line touches the two facets beside it), or, when the ball is pushed diagonally, the
//! true contact in one half and a point on the seam edge of the other. Two contacts are kept
//! only when they face apart (their normals at more than 90 degrees, [`SAME_CONTACT_COSINE`]),
//! as the leading and trailing walls of a pocket do; otherwise they are one contact region and
//! the deeper is kept (which includes the two halves returning the same point within
//! [`SAME_POINT_DISTANCE`]).
//!
//! Only wall points within a ball radius of the centre are searched: a centre that has passed
//! behind the wall (the nearest triangle faces away from it) is reported with the penetration
//! `radius + distance` while that distance is below the radius, and not seen beyond.

use super::GeometryError;
use super::mesh::Mesh;
use crate::scenario::PocketShape;
use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Triangle;

/// Two contacts whose points are closer than this are one contact, m.
pub const SAME_POINT_DISTANCE: f64 = 1e-12;

/// Two contacts whose normals have a cosine above this (an angle below 90 degrees) are one
/// contact region; the deeper is kept.
pub const SAME_CONTACT_COSINE: f64 = 0.0;

/// Most triangles in a leaf (a patch) of a half's tree.
pub const PATCH_TRIANGLES: usize = 8;

/// Most focal points (scar centres) per half.
pub const MAX_FOCAL_POINTS: usize = 4;

/// A leaf is a seed of a focal point when its circumcentre normals pass within this fraction
/// of their mean length (RMS) of one point.
pub const FOCAL_SEED_TOLERANCE: f64 = 1e-2;

/// Seeds closer than this fraction of their radius are fitted together.
pub const FOCAL_SEED_MERGE: f64 = 5e-2;

/// A sphere fitted to a scar is kept when its RMS residual is at most this fraction of its
/// radius; two focal points closer than that are one.
pub const FOCAL_FIT_TOLERANCE: f64 = 1e-3;

/// A sphere fitted to a scar is kept when it fits this many vertices at least.
pub const FOCAL_MIN_VERTICES: usize = 12;

/// A focal point's bounds are used for ball centres within this fraction of its shell's inner
/// radius from it.
pub const FOCAL_REACH: f64 = 0.05;

/// A node whose directions spread wider than this about their mean gets no cone (its bound
/// uses `theta = 0`); the cone argument needs a convex cone, below 90 degrees.
const MAX_CONE_HALF_ANGLE_COS: f64 = 0.17364817766693041; // cos 80 deg

/// Entries of the search stack: one deferred sibling per tree level, and the median splits of
/// at most 2^32 triangles make trees at most 31 levels deep.
const STACK: usize = 40;

/// The pocket's axis, pocket frame: the broad phase measures distances from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PocketAxis {
    /// A cylindrical pocket's axis, the line `origin + t direction` (w for a generated pocket).
    Line {
        origin: [f64; 3],
        direction: [f64; 3],
    },
    /// A spherical pocket's centre.
    Point([f64; 3]),
}

impl PocketAxis {
    /// The axis of a generated pocket of this shape: the w axis or the origin.
    pub fn for_shape(shape: PocketShape) -> Self {
        match shape {
            PocketShape::Cylindrical => PocketAxis::Line {
                origin: [0.0; 3],
                direction: [0.0, 0.0, 1.0],
            },
            PocketShape::Spherical => PocketAxis::Point([0.0; 3]),
        }
    }
}

/// A ball touching a pocket wall. Pocket frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SurfaceContact {
    /// The wall point nearest the ball centre (the deepest point of the overlap), m.
    pub point: [f64; 3],
    /// Unit vector from the ball centre towards the wall: the wall pushes the ball along
    /// `-normal`.
    pub normal: [f64; 3],
    /// `ball_radius - distance(centre, point)`, m; positive = overlap (only those are returned).
    /// When the centre has passed behind the wall (the nearest triangle faces away from it),
    /// `ball_radius + distance`.
    pub penetration: f64,
    /// Index of the triangle in the original mesh.
    pub triangle: u32,
}

/// At most two contacts (leading and trailing wall), without heap allocation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Contacts {
    items: [SurfaceContact; 2],
    len: u8,
    projections: u16,
}

impl Contacts {
    pub fn as_slice(&self) -> &[SurfaceContact] {
        &self.items[..self.len as usize]
    }

    /// How many patches (leaves of a half's tree) the query searched triangle by triangle: 0
    /// when the broad phase rejected the ball.
    pub fn projections(&self) -> u16 {
        self.projections
    }

    fn push(&mut self, c: SurfaceContact) {
        if (self.len as usize) < self.items.len() {
            self.items[self.len as usize] = c;
            self.len += 1;
        }
    }
}

impl std::ops::Deref for Contacts {
    type Target = [SurfaceContact];
    fn deref(&self) -> &[SurfaceContact] {
        self.as_slice()
    }
}

impl<'a> IntoIterator for &'a Contacts {
    type Item = &'a SurfaceContact;
    type IntoIter = std::slice::Iter<'a, SurfaceContact>;
    fn into_iter(self) -> Self::IntoIter {
        self.as_slice().iter()
    }
}

/// A cone of directions holding unit vectors (convex: a half-angle below 80 degrees), or none
/// (all directions). A cone about a line axis is planar (its directions are perpendicular to
/// the line): its two edges give the gap to a direction without a square root.
#[derive(Debug, Clone, Copy)]
enum Cone {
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
    fn of(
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
struct AxisBound {
    /// Smallest distance of the triangles from the axis, m (exact).
    rho_min: f64,
    cone: Cone,
    /// Positions along a line axis, m (infinite for a point).
    along: [f64; 2],
}

impl AxisBound {
    /// The bound of `triangles` of `mesh`, `rho[t]` the distance of triangle `t` from the axis.
    fn of(mesh: &Mesh, axis: &Axis, triangles: &[u32], rho: &[f64]) -> Self {
        let mut rho_min = f64::INFINITY;
        let mut along = [f64::INFINITY, f64::NEG_INFINITY];
        for &t in triangles {
            rho_min = rho_min.min(rho[t as usize]);
            for p in &mesh.corners(t as usize) {
                let (_, _, t) = axis.decompose(p);
                along = [along[0].min(t), along[1].max(t)];
            }
        }
        if matches!(axis, Axis::Point(_)) {
            along = [f64::NEG_INFINITY, f64::INFINITY];
        }
        let cone = Cone::of(
            triangles.iter().flat_map(|&t| {
                mesh.corners(t as usize).map(|p| {
                    let (s, dir, _) = axis.decompose(&p);
                    (s > 0.0).then_some(dir)
                })
            }),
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
    fn lower_bound_squared(&self, s: f64, dir: &Vector3<f64>, t: f64) -> f64 {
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
struct ShellBound {
    r_in: f64,
    r_out: f64,
    cone: Cone,
}

impl ShellBound {
    /// The bound of `triangles` about `f`, `r[t]` the distance of triangle `t` from `f`.
    fn of(mesh: &Mesh, f: &Vector3<f64>, triangles: &[u32], r: &[f64]) -> Self {
        let mut r_in = f64::INFINITY;
        let mut r_out: f64 = 0.0;
        for &t in triangles {
            r_in = r_in.min(r[t as usize]);
            for p in &mesh.corners(t as usize) {
                r_out = r_out.max((p - f).norm());
            }
        }
        let cone = Cone::of(
            triangles.iter().flat_map(|&t| {
                mesh.corners(t as usize).map(|p| {
                    let x = p - f;
                    let n = x.norm();
                    (n > 0.0).then(|| x / n)
                })
            }),
            None,
        );
        // (r_in is at most every vertex's distance but for rounding.)
        Self {
            r_in,
            r_out: r_out.max(r_in),
            cone,
        }
    }

    /// Lower bound on the squared distance from the point `f + e dir` (`dir` unit, or zero
    /// when `e = 0`) to any point of the triangles: the exact squared distance to the region
    /// they are known to lie in. Its nearest point is in the direction of the cone nearest
    /// `dir`, at the angle `psi` from it, and at the radius nearest `e cos psi` in
    /// `[r_in, r_out]`.
    #[inline]
    fn lower_bound_squared(&self, dir: &Vector3<f64>, e: f64) -> f64 {
        let cos_psi = self.cone.cos_gap(dir);
        let foot = e * cos_psi;
        let radial = foot.max(self.r_in).min(self.r_out) - foot;
        radial * radial + e * e * (1.0 - cos_psi * cos_psi).max(0.0)
    }
}

/// A triangle of a half: parry's triangle (which finds the nearest point, degenerate triangles
/// included) and what the plane test before it needs.
#[derive(Debug, Clone, Copy)]
struct Tri {
    a: Vector3<f64>,
    shape: Triangle,
    /// Unit normal (zero for a degenerate triangle), and how far the triangle's points can be
    /// from the plane through `a` normal to it: the height of `b` and `c` above it, and a
    /// margin for rounding. The distance from a point to the triangle is at least its height
    /// above that plane less `flat`, whatever the normal's accuracy.
    normal: Vector3<f64>,
    flat: f64,
    /// Index in the original mesh.
    original: u32,
}

impl Tri {
    fn new(mesh: &Mesh, t: usize) -> Self {
        let [a, b, c] = mesh.corners(t);
        let (ab, ac) = (b - a, c - a);
        let normal = mesh.normal(t);
        Self {
            a,
            shape: Triangle::new(to_parry(&a), to_parry(&b), to_parry(&c)),
            normal,
            flat: normal.dot(&ab).abs().max(normal.dot(&ac).abs())
                + 1e-12 * (ab.norm() + ac.norm()),
            original: t as u32,
        }
    }

    /// The point of the triangle nearest `p` (parry's projection onto the triangle as a
    /// surface, Voronoi regions of its vertices, edges and face).
    #[inline]
    fn nearest(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let q = self.shape.project_local_point(to_parry(p), false).point;
        Vector3::new(q.x, q.y, q.z)
    }
}

fn to_parry(p: &Vector3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

/// A node of a half's tree: its triangles are `tris[range]`; an inner node has two children.
#[derive(Debug, Clone, Copy)]
struct Node {
    bound: AxisBound,
    range: [u32; 2],
    children: Option<[u32; 2]>,
}

/// A focal point of a half: where a ball centre stood while wearing a scar.
#[derive(Debug, Clone, Copy)]
struct Focal {
    point: Vector3<f64>,
    /// Ball centres nearer than this use its bounds, m.
    reach: f64,
}

/// One half of the pocket: its triangles (in the order of the tree's leaves), the tree (root
/// first), its focal points, and the bound of every node about every focal point
/// (`shells[node * focal.len() + k]`).
#[derive(Debug, Clone, Default)]
struct Half {
    tris: Vec<Tri>,
    nodes: Vec<Node>,
    focal: Vec<Focal>,
    shells: Vec<ShellBound>,
}

impl Half {
    fn new(mesh: &Mesh, axis: &Axis, mut members: Vec<u32>, rho: &[f64]) -> Self {
        if members.is_empty() {
            return Self::default();
        }
        let centroids: Vec<Vector3<f64>> = (0..mesh.triangles.len())
            .map(|t| mesh.centroid(t))
            .collect();
        let mut ranges = Vec::new();
        split(&mut members, 0, &centroids, &mut ranges);
        let nodes: Vec<Node> = ranges
            .iter()
            .map(|&(range, children)| Node {
                bound: AxisBound::of(
                    mesh,
                    axis,
                    &members[range[0] as usize..range[1] as usize],
                    rho,
                ),
                range,
                children,
            })
            .collect();
        let tris = members
            .iter()
            .map(|&t| Tri::new(mesh, t as usize))
            .collect();
        let mut half = Self {
            tris,
            nodes,
            focal: Vec::new(),
            shells: Vec::new(),
        };
        half.find_focal_points(mesh, axis, &members);
        half
    }

    /// The focal points of the half (see [`find_focal_points`]), and the shells about them.
    fn find_focal_points(&mut self, mesh: &Mesh, axis: &Axis, members: &[u32]) {
        let leaves: Vec<&[u32]> = self
            .nodes
            .iter()
            .filter(|n| n.children.is_none())
            .map(|n| &members[n.range[0] as usize..n.range[1] as usize])
            .collect();
        let points = find_focal_points(mesh, axis, &leaves, self.nodes[0].bound.rho_min);
        let k = points.len();
        if k == 0 {
            return;
        }
        let mut shells = vec![
            ShellBound {
                r_in: 0.0,
                r_out: 0.0,
                cone: Cone::None
            };
            self.nodes.len() * k
        ];
        let mut r = vec![f64::INFINITY; mesh.triangles.len()];
        for (j, f) in points.iter().enumerate() {
            for &t in members {
                r[t as usize] = point_triangle_distance(f, &mesh.corners(t as usize));
            }
            for (i, node) in self.nodes.iter().enumerate() {
                let tris = &members[node.range[0] as usize..node.range[1] as usize];
                shells[i * k + j] = ShellBound::of(mesh, f, tris, &r);
            }
        }
        self.focal = points
            .iter()
            .enumerate()
            .map(|(j, &point)| Focal {
                point,
                reach: FOCAL_REACH * shells[j].r_in,
            })
            .collect();
        self.shells = shells;
    }

    /// The point of the half nearest `centre` if closer than `max_dist`: (point, original
    /// triangle, distance), and the number of leaves searched. The tree is descended nearer
    /// child first, passing over every node whose bound is at or beyond the best distance so
    /// far: exact, as every triangle passed over is at least that far.
    fn nearest(
        &self,
        axis: &Axis,
        centre: &Vector3<f64>,
        max_dist: f64,
    ) -> (Option<(Vector3<f64>, u32, f64)>, u16) {
        if self.nodes.is_empty() {
            return (None, 0);
        }
        let (s, dir, t) = axis.decompose(centre);
        // The focal point nearest the centre, if within its reach: (index, unit direction
        // from it, distance).
        let mut focal: Option<(usize, Vector3<f64>, f64)> = None;
        for (k, f) in self.focal.iter().enumerate() {
            let delta = centre - f.point;
            let e = delta.norm();
            if e < f.reach && focal.is_none_or(|(_, _, best)| e < best) {
                let dir = if e > 0.0 { delta / e } else { Vector3::zeros() };
                focal = Some((k, dir, e));
            }
        }
        let k_count = self.focal.len();
        // Squared lower bound of a node's distance: the larger of the shell's (first, the
        // tighter near a scar) and the axis bound's (only if the shell's is below `best2`).
        let bound = |node: u32, best2: f64| -> f64 {
            let axis_bound = || {
                self.nodes[node as usize]
                    .bound
                    .lower_bound_squared(s, &dir, t)
            };
            match focal {
                Some((k, f_dir, e)) => {
                    let lb =
                        self.shells[node as usize * k_count + k].lower_bound_squared(&f_dir, e);
                    if lb < best2 { lb.max(axis_bound()) } else { lb }
                }
                None => axis_bound(),
            }
        };
        // Squared distances from here on.
        let mut best2 = max_dist * max_dist;
        let mut found = None;
        let mut projections = 0u16;
        // Nodes to search, with their bounds: at most one deferred sibling per level.
        let mut stack = [(0u32, 0.0f64); STACK];
        let mut top = 0;
        let lb = bound(0, best2);
        if lb < best2 {
            stack[0] = (0, lb);
            top = 1;
        }
        while top > 0 {
            top -= 1;
            let (i, lb) = stack[top];
            if lb >= best2 {
                continue;
            }
            let node = &self.nodes[i as usize];
            match node.children {
                Some([l, r]) => {
                    let (bl, br) = (bound(l, best2), bound(r, best2));
                    // The nearer child on top.
                    let (near, far) = if bl <= br {
                        ((l, bl), (r, br))
                    } else {
                        ((r, br), (l, bl))
                    };
                    for c in [far, near] {
                        if c.1 < best2 {
                            stack[top] = c;
                            top += 1;
                        }
                    }
                }
                None => {
                    projections = projections.saturating_add(1);
                    for tri in &self.tris[node.range[0] as usize..node.range[1] as usize] {
                        let ap = centre - tri.a;
                        let height = (tri.normal.dot(&ap).abs() - tri.flat).max(0.0);
                        if height * height >= best2 {
                            continue;
                        }
                        let point = tri.nearest(centre);
                        let d2 = (centre - point).norm_squared();
                        if d2 < best2 {
                            best2 = d2;
                            found = Some((point, tri.original));
                        }
                    }
                }
            }
        }
        (
            found.map(|(point, t)| (point, t, (point - centre).norm())),
            projections,
        )
    }
}

/// Order `members[..]` (starting at `offset` in the half's order) for a tree: push this node's
/// range and children to `nodes` (root first, depth first); leaves at most
/// [`PATCH_TRIANGLES`]. Median split along the longest extent of the centroids. Returns the
/// node's index.
fn split(
    members: &mut [u32],
    offset: u32,
    centroids: &[Vector3<f64>],
    nodes: &mut Vec<([u32; 2], Option<[u32; 2]>)>,
) -> u32 {
    let index = nodes.len() as u32;
    let range = [offset, offset + members.len() as u32];
    nodes.push((range, None));
    if members.len() <= PATCH_TRIANGLES {
        return index;
    }
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for &t in members.iter() {
        lo = lo.inf(&centroids[t as usize]);
        hi = hi.sup(&centroids[t as usize]);
    }
    let k = (hi - lo).imax();
    let mid = members.len() / 2;
    members.select_nth_unstable_by(mid, |&a, &b| {
        centroids[a as usize][k]
            .total_cmp(&centroids[b as usize][k])
            .then(a.cmp(&b))
    });
    let (left, right) = members.split_at_mut(mid);
    let l = split(left, offset, centroids, nodes);
    let r = split(right, offset + mid as u32, centroids, nodes);
    nodes[index as usize].1 = Some([l, r]);
    index
}

/// The focal points of a half (its leaves `leaves`, its least distance from the axis
/// `rho_min`): the centres of the wear scars that conform to a ball, the most extensive first,
/// at most [`MAX_FOCAL_POINTS`].
///
/// A leaf whose circumcentre normals meet ([`focal_point`], to [`FOCAL_SEED_TOLERANCE`]) in a
/// sphere smaller than the pocket, centred inside it (a ball wore it), is a seed; the seeds
/// within [`FOCAL_SEED_MERGE`] of one are taken together, and a sphere is fitted to their
/// leaves' vertices, then again to the vertices of the half within three RMS residuals of
/// it, until these stay the same: a leaf's fit locates the centre poorly along the normal
/// (its cap is shallow), the fit to the whole scar well. A fit kept has at least
/// [`FOCAL_MIN_VERTICES`] vertices, an RMS residual within [`FOCAL_FIT_TOLERANCE`] of its
/// radius, and is farther than that from the focal points kept before it.
fn find_focal_points(
    mesh: &Mesh,
    axis: &Axis,
    leaves: &[&[u32]],
    rho_min: f64,
) -> Vec<Vector3<f64>> {
    let plausible = |f: &Vector3<f64>, radius: f64| radius < rho_min && axis.distance(f) < rho_min;
    let seeds: Vec<(Vector3<f64>, f64, usize)> = leaves
        .iter()
        .enumerate()
        .filter_map(|(i, leaf)| {
            let (f, length) = focal_point(mesh, leaf, FOCAL_SEED_TOLERANCE)?;
            plausible(&f, length).then_some((f, length, i))
        })
        .collect();
    let mut half_vertices: Vec<u32> = leaves
        .iter()
        .flat_map(|leaf| leaf.iter().flat_map(|&t| mesh.triangles[t as usize]))
        .collect();
    half_vertices.sort_unstable();
    half_vertices.dedup();
    // (centre, radius, vertices fitted)
    let mut kept: Vec<(Vector3<f64>, f64, usize)> = Vec::new();
    let mut used = vec![false; seeds.len()];
    for i in 0..seeds.len() {
        if used[i] {
            continue;
        }
        let (seed, length, _) = seeds[i];
        let mut vertices: Vec<u32> = Vec::new();
        for (j, &(f, _, leaf)) in seeds.iter().enumerate() {
            if !used[j] && (f - seed).norm() <= FOCAL_SEED_MERGE * length {
                used[j] = true;
                vertices.extend(
                    leaves[leaf]
                        .iter()
                        .flat_map(|&t| mesh.triangles[t as usize]),
                );
            }
        }
        vertices.sort_unstable();
        vertices.dedup();
        let Some(mut fit) = fit_sphere(mesh, &vertices) else {
            continue;
        };
        for _ in 0..8 {
            let (centre, radius, rms) = fit;
            let within = (3.0 * rms).max(1e-9 * radius);
            let inliers: Vec<u32> = half_vertices
                .iter()
                .copied()
                .filter(|&v| ((mesh.vertex(v as usize) - centre).norm() - radius).abs() <= within)
                .collect();
            if inliers == vertices {
                break;
            }
            vertices = inliers;
            match fit_sphere(mesh, &vertices) {
                Some(f) => fit = f,
                None => break,
            }
        }
        let (centre, radius, rms) = fit;
        if vertices.len() >= FOCAL_MIN_VERTICES
            && rms <= FOCAL_FIT_TOLERANCE * radius
            && plausible(&centre, radius)
            && kept
                .iter()
                .all(|(c, _, _)| (c - centre).norm() > FOCAL_FIT_TOLERANCE * radius)
        {
            kept.push((centre, radius, vertices.len()));
        }
    }
    // The most extensive first (stable: ties in mesh order).
    kept.sort_by_key(|k| std::cmp::Reverse(k.2));
    kept.truncate(MAX_FOCAL_POINTS);
    kept.into_iter().map(|(c, _, _)| c).collect()
}

/// The sphere fitted to the vertices `vertices` of `mesh` (algebraic least squares,
/// `|x|^2 = 2 x . c + k`, about their mean): centre, radius and RMS residual of the
/// distances; `None` if fewer than 4 or degenerate.
fn fit_sphere(mesh: &Mesh, vertices: &[u32]) -> Option<(Vector3<f64>, f64, f64)> {
    if vertices.len() < 4 {
        return None;
    }
    let mean = vertices
        .iter()
        .map(|&v| mesh.vertex(v as usize))
        .sum::<Vector3<f64>>()
        / vertices.len() as f64;
    let mut a = Matrix4::zeros();
    let mut b = Vector4::zeros();
    for &v in vertices {
        let y = mesh.vertex(v as usize) - mean;
        let row = Vector4::new(2.0 * y.x, 2.0 * y.y, 2.0 * y.z, 1.0);
        a += row * row.transpose();
        b += row * y.norm_squared();
    }
    let x = a.cholesky()?.solve(&b);
    let offset = Vector3::new(x[0], x[1], x[2]);
    let radius = (x[3] + offset.norm_squared()).sqrt();
    let centre = mean + offset;
    if !(radius.is_finite() && centre.iter().all(|c| c.is_finite())) {
        return None;
    }
    let ss: f64 = vertices
        .iter()
        .map(|&v| ((mesh.vertex(v as usize) - centre).norm() - radius).powi(2))
        .sum();
    Some((centre, radius, (ss / vertices.len() as f64).sqrt()))
}

/// Where the normals through the circumcentres of `triangles` meet (least squares), and their
/// mean length from the circumcentres to it, if they meet in front of every triangle to
/// `tolerance` of their length: the centre of a sphere through the vertices of each (exactly,
/// for triangles inscribed in one sphere).
fn focal_point(mesh: &Mesh, triangles: &[u32], tolerance: f64) -> Option<(Vector3<f64>, f64)> {
    let mut m = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    let mut lines = Vec::with_capacity(triangles.len());
    for &t in triangles {
        let [a, b, c] = mesh.corners(t as usize);
        let (ab, ac) = (b - a, c - a);
        let n = ab.cross(&ac);
        let nn = n.norm_squared();
        if nn <= 0.0 {
            continue;
        }
        let centre =
            a + (n.cross(&ab) * ac.norm_squared() + ac.cross(&n) * ab.norm_squared()) / (2.0 * nn);
        let u = n / nn.sqrt();
        let across = Matrix3::identity() - u * u.transpose();
        m += across;
        rhs += across * centre;
        lines.push((centre, u));
    }
    if lines.len() < 2 {
        return None;
    }
    let f = m.try_inverse()? * rhs;
    if !f.iter().all(|x| x.is_finite()) {
        return None;
    }
    let (mut along_sum, mut off_sum) = (0.0, 0.0);
    for (centre, u) in &lines {
        let x = f - centre;
        let along = u.dot(&x);
        if along <= 0.0 {
            return None;
        }
        along_sum += along;
        off_sum += (x - u * along).norm_squared();
    }
    let n = lines.len() as f64;
    let length = along_sum / n;
    ((off_sum / n).sqrt() <= tolerance * length).then_some((f, length))
}

#[derive(Debug, Clone, Copy)]
enum Axis {
    Line {
        origin: Vector3<f64>,
        direction: Vector3<f64>,
    },
    Point(Vector3<f64>),
}

impl Axis {
    /// `(s, dir, t)`: distance of `p` from the axis, unit direction from the axis towards it
    /// (across a line; zero on the axis), position along a line axis (0 for a point).
    fn decompose(&self, p: &Vector3<f64>) -> (f64, Vector3<f64>, f64) {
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

    fn distance(&self, p: &Vector3<f64>) -> f64 {
        self.decompose(p).0
    }

    fn triangle_distance(&self, corners: &[Vector3<f64>; 3]) -> f64 {
        match self {
            Axis::Line { origin, direction } => line_triangle_distance(origin, direction, corners),
            Axis::Point(c) => point_triangle_distance(c, corners),
        }
    }
}

/// Contact queries of balls against one pocket mesh. Build once per mesh (again after wear
/// moves its vertices); query from any number of threads (`&self`).
#[derive(Clone)]
pub struct PocketQuery {
    /// Leading (v > 0) and trailing (v <= 0) halves (empty when the half has no triangles).
    halves: [Half; 2],
    /// Unit normal of each original triangle (zero for a degenerate one).
    normals: Vec<Vector3<f64>>,
    axis: Axis,
    reach_bound: f64,
    triangles: usize,
}

impl std::fmt::Debug for PocketQuery {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PocketQuery")
            .field("triangles", &self.triangles)
            .field("half_sizes", &self.half_sizes())
            .field("nodes", &self.halves.each_ref().map(|h| h.nodes.len()))
            .field(
                "focal_points",
                &self.halves.each_ref().map(|h| {
                    h.focal
                        .iter()
                        .map(|f| f.point.into())
                        .collect::<Vec<[f64; 3]>>()
                }),
            )
            .field("axis", &self.axis)
            .field("reach_bound", &self.reach_bound)
            .finish()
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
fn point_triangle_distance(x: &Vector3<f64>, tri: &[Vector3<f64>; 3]) -> f64 {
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

impl PocketQuery {
    /// Split `mesh` (pocket frame, m) into its leading and trailing halves, build their trees,
    /// focal points and bounds. The mesh must have triangles, finite vertices and indices in
    /// range (errors otherwise); check its orientation with [`super::mesh::validate`] first: the
    /// sign of a penetration past the wall relies on it.
    pub fn new(mesh: &Mesh, axis: PocketAxis) -> Result<Self, GeometryError> {
        super::mesh::check_basic(mesh)?;
        let axis = match axis {
            PocketAxis::Line { origin, direction } => {
                let d = Vector3::from(direction);
                let len = d.norm();
                if len.is_nan()
                    || len <= 0.0
                    || len.is_infinite()
                    || !origin.iter().all(|x| x.is_finite())
                {
                    return Err(GeometryError::invalid(
                        "pocket axis",
                        format!("origin {origin:?}, direction {direction:?}"),
                        "the origin must be finite and the direction finite and non-zero",
                    ));
                }
                Axis::Line {
                    origin: Vector3::from(origin),
                    direction: d / len,
                }
            }
            PocketAxis::Point(c) => {
                if !c.iter().all(|x| x.is_finite()) {
                    return Err(GeometryError::invalid(
                        "pocket centre",
                        format!("{c:?}"),
                        "must be finite",
                    ));
                }
                Axis::Point(Vector3::from(c))
            }
        };
        let rho: Vec<f64> = (0..mesh.triangles.len())
            .map(|t| axis.triangle_distance(&mesh.corners(t)))
            .collect();
        let reach_bound = rho.iter().copied().fold(f64::INFINITY, f64::min);
        let (leading, trailing): (Vec<u32>, Vec<u32>) =
            (0..mesh.triangles.len() as u32).partition(|&t| mesh.centroid(t as usize).y > 0.0);
        let halves = [leading, trailing].map(|members| Half::new(mesh, &axis, members, &rho));
        let normals = (0..mesh.triangles.len()).map(|t| mesh.normal(t)).collect();
        Ok(Self {
            halves,
            normals,
            axis,
            reach_bound,
            triangles: mesh.triangles.len(),
        })
    }

    /// The broad-phase bound: the smallest distance from the axis to any triangle, m.
    pub fn reach_bound(&self) -> f64 {
        self.reach_bound
    }

    /// Triangles in the leading (v > 0) and trailing (v <= 0) halves.
    pub fn half_sizes(&self) -> [usize; 2] {
        self.halves.each_ref().map(|h| h.tris.len())
    }

    /// The point of half `h` nearest `centre` if closer than `max_dist`: (point, original
    /// triangle, distance), and the number of leaves searched.
    fn nearest_in_half(
        &self,
        h: usize,
        centre: &Vector3<f64>,
        max_dist: f64,
    ) -> (Option<(Vector3<f64>, u32, f64)>, u16) {
        self.halves[h].nearest(&self.axis, centre, max_dist)
    }

    /// The contacts of a ball (centre in the pocket frame, m) with the walls: at most one per
    /// half, those with positive penetration, merged as the [module docs](self) say. Empty,
    /// without searching a triangle, when the broad phase shows the ball cannot reach a wall;
    /// empty also for a non-finite centre or radius. No heap allocation.
    pub fn contacts(&self, ball_centre: [f64; 3], ball_radius: f64) -> Contacts {
        self.search(ball_centre, ball_radius, ball_radius).0
    }

    /// As [`PocketQuery::contacts`], for the same ball again: `memory` holds what the last call
    /// learnt, and the search is skipped while the ball cannot have reached a wall since
    /// ([`WallMemory`]). The result is the same as [`PocketQuery::contacts`]'.
    pub fn contacts_remembering(
        &self,
        memory: &mut WallMemory,
        ball_centre: [f64; 3],
        ball_radius: f64,
    ) -> Contacts {
        let centre = Vector3::from(ball_centre);
        let moved = (centre - Vector3::from(memory.centre)).norm();
        // NaN (a non-finite centre) fails the test and goes to the search, which rejects it.
        if memory.clear - moved > ball_radius {
            return Contacts::default();
        }
        let (out, clear) = self.search(
            ball_centre,
            ball_radius,
            ball_radius * (1.0 + MEMORY_MARGIN),
        );
        *memory = WallMemory {
            centre: ball_centre,
            clear,
        };
        out
    }

    /// The contacts, searching each half for its nearest point out to `look` (at least the
    /// radius), and a lower bound on the distance from the centre to every wall point (the
    /// nearest found, `look` if none, or the broad phase's bound; 0 when not known).
    fn search(&self, ball_centre: [f64; 3], ball_radius: f64, look: f64) -> (Contacts, f64) {
        let mut out = Contacts::default();
        if !(ball_centre.iter().all(|x| x.is_finite()) && ball_radius.is_finite()) {
            return (out, 0.0);
        }
        let centre = Vector3::from(ball_centre);
        let s = self.axis.distance(&centre);
        // Every triangle is at least `reach_bound` from the axis, so at least
        // `reach_bound - s` from the centre. A NaN reach is not rejected.
        let reach = s + ball_radius;
        if !(reach.is_nan() || reach >= self.reach_bound) {
            return (out, self.reach_bound - s);
        }
        let mut clear = look;
        for h in 0..2 {
            let (nearest, projections) = self.nearest_in_half(h, &centre, look);
            out.projections = out.projections.saturating_add(projections);
            let Some((point, triangle, distance)) = nearest else {
                continue;
            };
            clear = clear.min(distance);
            // Only points within the radius touch (a centre behind a wall is seen from there).
            if distance >= ball_radius {
                continue;
            }
            let face = self.normals[triangle as usize];
            let (normal, penetration) = if distance > 0.0 {
                let towards = (point - centre) / distance;
                if towards.dot(&face) > 0.0 {
                    // The wall faces away from the centre: the centre is behind it.
                    (-towards, ball_radius + distance)
                } else {
                    (towards, ball_radius - distance)
                }
            } else {
                (-face, ball_radius)
            };
            if penetration > 0.0 {
                out.push(SurfaceContact {
                    point: point.into(),
                    normal: normal.into(),
                    penetration,
                    triangle,
                });
            }
        }
        if out.len == 2 {
            let [a, b] = out.items;
            let same_point =
                (Vector3::from(a.point) - Vector3::from(b.point)).norm() <= SAME_POINT_DISTANCE;
            let facing_apart =
                Vector3::from(a.normal).dot(&Vector3::from(b.normal)) <= SAME_CONTACT_COSINE;
            if same_point || !facing_apart {
                out.items[0] = if b.penetration > a.penetration { b } else { a };
                out.len = 1;
            }
        }
        (out, clear)
    }
}

/// What a query learnt of the walls around a ball centre, for the next query of the same ball:
/// every wall point is at least `clear` from `centre` (pocket frame, m). The distance to a set
/// changes no faster than the point moves (it is 1-Lipschitz), so from a centre moved by `d`
/// every wall point is at least `clear - d` away; while that exceeds the ball radius the ball
/// touches nothing, and [`PocketQuery::contacts_remembering`] skips the search (exactly: the
/// result would be empty). The default knows nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct WallMemory {
    centre: [f64; 3],
    clear: f64,
}

/// How far beyond the ball radius a remembering search looks, as a fraction of the radius (20
/// um for the reference ball): a ball that clear of the walls is not searched again until it
/// has moved that far.
pub const MEMORY_MARGIN: f64 = 0.005;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::generate::{
        cylinder_faceting_error, cylindrical_pocket, spherical_pocket,
    };
    use std::hint::black_box;
    use std::time::Instant;

    const MM: f64 = 1e-3;
    const RB: f64 = 3.90625 * MM;
    const RC: f64 = 4.03125 * MM;
    const W_MIN: f64 = -1.4 * MM;
    const W_MAX: f64 = 1.6 * MM;

    fn v(p: [f64; 3]) -> Vector3<f64> {
        Vector3::from(p)
    }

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

    /// The broad-phase bound of the faceted tube is `R cos(pi/N)` (facet mid-lines), of the
    /// faceted sphere below R. 1e-15 m.
    #[test]
    fn reach_bound_of_generated_pockets() {
        let mesh = cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap();
        let q = PocketQuery::new(&mesh, PocketAxis::for_shape(PocketShape::Cylindrical)).unwrap();
        assert!((q.reach_bound() - (RC - cylinder_faceting_error(RC, 96))).abs() < 1e-15);
        assert_eq!(q.half_sizes(), [96 * 16, 96 * 16]);
        let mesh = spherical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap();
        let q = PocketQuery::new(&mesh, PocketAxis::for_shape(PocketShape::Spherical)).unwrap();
        assert!(q.reach_bound() < RC && q.reach_bound() > RC - 1e-5);
    }

    /// A ball pushed along the cage axis (u) touches the seam v = 0, where both halves answer:
    /// one contact. A ball jammed between the leading and trailing walls of a pocket narrower
    /// than itself circumferentially: two contacts, normals opposite.
    #[test]
    fn seam_gives_one_contact_and_jammed_ball_two() {
        let mesh = cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap();
        let q = PocketQuery::new(&mesh, PocketAxis::for_shape(PocketShape::Cylindrical)).unwrap();
        for dir in [
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.8, 0.6, 0.0],
            [0.8, -0.6, 0.0],
        ] {
            let c = v(dir) * 0.2 * MM;
            let contacts = q.contacts(c.into(), RB);
            assert_eq!(contacts.len(), 1, "{dir:?}: {contacts:?}");
            assert!(contacts.projections() >= 1);
        }
        // Squeeze the pocket circumferentially: v scaled to 0.95, so a centred ball of the
        // pocket's radius overlaps both walls.
        let mut squeezed = mesh.clone();
        for p in &mut squeezed.vertices {
            p[1] *= 0.95;
        }
        let q =
            PocketQuery::new(&squeezed, PocketAxis::for_shape(PocketShape::Cylindrical)).unwrap();
        let contacts = q.contacts([0.0; 3], RC);
        assert_eq!(contacts.len(), 2, "{contacts:?}");
        let (a, b) = (contacts[0], contacts[1]);
        // Each nearest point is a tie (to rounding) between the two facets beside the vertex
        // line at +v, or -v: the normals are opposite or, paired the other way, one facet
        // angle (3.75 degrees) from it.
        assert!(v(a.normal).dot(&v(b.normal)) < -0.997, "{contacts:?}");
        assert!(a.point[1] > 0.0 && b.point[1] < 0.0);
        assert!(mesh.centroid(a.triangle as usize).y > 0.0);
    }

    /// A small deterministic generator (64-bit LCG, top bits) for the randomised tests.
    struct Lcg(u64);
    impl Lcg {
        fn uniform(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Where the ball of the scarred pocket stood when it wore its scar: pressed 150 um into
    /// the leading wall (v > 0) of the 96 x 16 reference pocket (0.125 mm clearance).
    const SCAR_CENTRE: [f64; 3] = [0.0, 0.125 * MM + 150e-6, 0.2 * MM];

    /// A late-epoch worn pocket: the 96 x 16 reference cylinder with a wear scar that conforms
    /// to the ball. Every vertex inside the ball at [`SCAR_CENTRE`] is pushed radially outward
    /// from the axis onto the ball's sphere: a spherical dimple of the ball's radius, 150 um
    /// deep, over about +-63 degrees about +v and 2.1 mm along w; the pocket is then wider
    /// circumferentially than axially.
    fn scarred_pocket() -> Mesh {
        let mut mesh = cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap();
        let c = v(SCAR_CENTRE);
        for p in &mut mesh.vertices {
            if (v(*p) - c).norm() < RB {
                let r = radius_onto_ball(p, &c);
                let rho = p[0].hypot(p[1]);
                (p[0], p[1]) = (p[0] * r / rho, p[1] * r / rho);
            }
        }
        mesh
    }

    /// The distance from the w axis at which the radial through `p` (at its w) leaves the ball
    /// of radius R_b about `c`: `|r e - c_uv|^2 + (w - c_w)^2 = R_b^2`, the outer root (NaN
    /// if the radial misses the ball).
    fn radius_onto_ball(p: &[f64; 3], c: &Vector3<f64>) -> f64 {
        let rho = p[0].hypot(p[1]);
        let e = Vector3::new(p[0] / rho, p[1] / rho, 0.0);
        let across = Vector3::new(c.x, c.y, 0.0);
        let (b, dw) = (e.dot(&across), p[2] - c.z);
        b + (b * b - across.norm_squared() + RB * RB - dw * dw).sqrt()
    }

    /// Less ideal scars, to see the search on: the ball's centre swept along w over
    /// `+-sweep` while it wore (a groove, the envelope of its spheres: sampled every
    /// `sweep / 100`), and each scarred vertex then moved radially by up to `+-noise` at random.
    fn imperfect_scar(sweep: f64, noise: f64, rng: &mut Lcg) -> Mesh {
        let mut mesh = cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap();
        let c = v(SCAR_CENTRE);
        for p in &mut mesh.vertices {
            let rho = p[0].hypot(p[1]);
            let r = (0..=200)
                .map(|k| {
                    let tau = sweep * (k as f64 / 100.0 - 1.0);
                    radius_onto_ball(p, &(c + Vector3::z() * tau))
                })
                .filter(|r| r.is_finite())
                .fold(rho, f64::max);
            if r > rho {
                let r = r + noise * 2.0 * (rng.uniform() - 0.5);
                (p[0], p[1]) = (p[0] * r / rho, p[1] * r / rho);
            }
        }
        mesh
    }

    /// The scarred pockets are valid pocket meshes (orientation kept); the conforming scar is
    /// 150 um deep, and its centre is found as the leading half's focal point, to 1e-15 m, the
    /// noisy scar's to its noise (1 um).
    #[test]
    fn scarred_pockets_are_valid_and_their_focal_points_found() {
        let mesh = scarred_pocket();
        let deepest = mesh
            .vertices
            .iter()
            .map(|p| p[0].hypot(p[1]))
            .fold(0.0, f64::max);
        assert!((deepest - (SCAR_CENTRE[1] + RB)).abs() < 1e-6, "{deepest}");
        let scarred = mesh
            .vertices
            .iter()
            .filter(|p| p[0].hypot(p[1]) > RC + 1e-9)
            .count();
        assert!(scarred > 200, "{scarred}");
        let mut rng = Lcg(99);
        let noisy = imperfect_scar(0.0, 1e-6, &mut rng);
        let groove = imperfect_scar(20e-6, 0.0, &mut rng);
        for (mesh, tolerance) in [(&mesh, 1e-15), (&noisy, 1e-6), (&groove, f64::INFINITY)] {
            crate::geometry::mesh::validate(
                mesh,
                crate::geometry::generate::pocket_orientation(PocketShape::Cylindrical),
            )
            .unwrap();
            let q =
                PocketQuery::new(mesh, PocketAxis::for_shape(PocketShape::Cylindrical)).unwrap();
            let focal = &q.halves[0].focal;
            assert!(!focal.is_empty() && q.halves[1].focal.is_empty(), "{q:?}");
            let error = (focal[0].point - v(SCAR_CENTRE)).norm();
            assert!(error < tolerance, "{error} m: {q:?}");
        }
        // None on the new and the randomly worn pockets.
        let mut worn = cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap();
        let new = worn.clone();
        for p in &mut worn.vertices {
            let k = 1.0 + (rng.uniform() - 0.5) * 2.0 * 0.02 * MM / RC;
            (p[0], p[1]) = (p[0] * k, p[1] * k);
        }
        for mesh in [&new, &worn] {
            let q =
                PocketQuery::new(mesh, PocketAxis::for_shape(PocketShape::Cylindrical)).unwrap();
            assert!(q.halves.iter().all(|h| h.focal.is_empty()), "{q:?}");
        }
    }

    /// A random ball centre for the exhaustive comparisons: up to 0.3 mm off the axis anywhere
    /// (`in_scar = false`), or (scarred pockets) pressed into the scar: 20 um short of to 20 um
    /// past its surface, in a direction within 70 degrees of +v and 1 mm along w of the scar
    /// centre.
    fn random_centre(rng: &mut Lcg, shape: PocketShape, in_scar: bool) -> Vector3<f64> {
        if in_scar {
            let (a, w) = (
                (rng.uniform() - 0.5) * 140f64.to_radians(),
                (rng.uniform() - 0.5) * 2.0 * MM,
            );
            let d = Vector3::new(a.sin(), a.cos(), w / RB).normalize();
            let depth = (rng.uniform() - 0.5) * 40e-6;
            return v(SCAR_CENTRE) + d * depth;
        }
        let (a, r) = (
            rng.uniform() * std::f64::consts::TAU,
            0.3 * MM * rng.uniform().sqrt(),
        );
        let w = W_MIN + (W_MAX - W_MIN) * rng.uniform();
        let w = if shape == PocketShape::Spherical {
            0.3 * w
        } else {
            w
        };
        Vector3::new(r * a.cos(), r * a.sin(), w)
    }

    /// A remembering query gives exactly what a plain one does, call by call, along random
    /// walks of ball centres (steps of about a micrometre, as between right-hand sides) in the
    /// new and the scarred pockets, into and out of contact; and it skips searches on the way.
    #[test]
    fn remembering_query_equals_plain_query() {
        let mut rng = Lcg(99);
        let mut rngm = Lcg(3);
        let meshes = [
            cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap(),
            scarred_pocket(),
            imperfect_scar(20e-6, 0.0, &mut rngm),
        ];
        for mesh in &meshes {
            let q =
                PocketQuery::new(mesh, PocketAxis::for_shape(PocketShape::Cylindrical)).unwrap();
            let mut memory = WallMemory::default();
            let (mut skipped, mut touching) = (0, 0);
            let mut c = Vector3::zeros();
            for step in 0..20_000 {
                // From the axis towards the leading wall (+v, where the scars are) until the
                // ball presses into it, and back; restarted at another axial place.
                if step % 1000 == 0 {
                    c = Vector3::new(0.0, 0.0, W_MIN + (W_MAX - W_MIN) * rng.uniform());
                }
                let drift = if step % 1000 < 500 { 0.3e-6 } else { -0.3e-6 };
                let d = Vector3::new(rng.uniform(), rng.uniform(), rng.uniform())
                    - Vector3::repeat(0.5);
                c += d * 1e-6 + Vector3::new(0.0, drift, 0.0);
                let plain = q.contacts(c.into(), RB);
                let before = memory;
                let remembered = q.contacts_remembering(&mut memory, c.into(), RB);
                if before.clear > 0.0 && memory.centre == before.centre {
                    skipped += 1;
                }
                touching += usize::from(!plain.is_empty());
                assert_eq!(plain.len(), remembered.len(), "step {step}");
                for (a, b) in plain.iter().zip(remembered.iter()) {
                    assert_eq!(a.point, b.point);
                    assert_eq!(a.penetration, b.penetration);
                    assert_eq!(a.triangle, b.triangle);
                }
            }
            eprintln!("{skipped} of 20000 searches skipped, {touching} calls touching");
            assert!(skipped > 2000, "{skipped} searches skipped");
            assert!(touching > 100, "{touching} calls touching");
        }
    }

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

    /// The patched search returns the same nearest point as an exhaustive search of each half
    /// (exact point-triangle distances over every triangle), on worn-like meshes: the vertices
    /// of the reference pockets moved radially by up to +-20 um at random; the scarred pocket
    /// ([`scarred_pocket`]), whose conforming scar puts a ball in it at nearly the same
    /// distance from hundreds of triangles; and the less ideal scars ([`imperfect_scar`]: noisy
    /// by +-1 um, a groove swept +-20 um). 4000 ball centres per mesh, up to 0.3 mm off the
    /// axis (the scarred pockets: half of them pressed into the scar, +-20 um about its
    /// surface); distances agree to 1e-15 m, and both find nothing when nothing is within the
    /// ball radius.
    #[test]
    fn patched_search_equals_exhaustive_search() {
        let mut rng = Lcg(12345);
        for (shape, scar) in [
            (PocketShape::Cylindrical, None),
            (PocketShape::Spherical, None),
            (PocketShape::Cylindrical, Some((0.0, 0.0))),
            (PocketShape::Cylindrical, Some((0.0, 1e-6))),
            (PocketShape::Cylindrical, Some((20e-6, 0.0))),
        ] {
            let scarred = scar.is_some();
            let mut mesh = match (shape, scar) {
                (_, Some((0.0, 0.0))) => scarred_pocket(),
                (_, Some((sweep, noise))) => imperfect_scar(sweep, noise, &mut rng),
                (PocketShape::Cylindrical, _) => {
                    cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap()
                }
                (PocketShape::Spherical, _) => {
                    spherical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap()
                }
            };
            for p in mesh.vertices.iter_mut().filter(|_| !scarred) {
                let k = 1.0 + (rng.uniform() - 0.5) * 2.0 * 0.02 * MM / RC;
                match shape {
                    PocketShape::Cylindrical => (p[0], p[1]) = (p[0] * k, p[1] * k),
                    PocketShape::Spherical => *p = p.map(|x| x * k),
                }
            }
            let q = PocketQuery::new(&mesh, PocketAxis::for_shape(shape)).unwrap();
            let mut found = 0;
            let mut searched = 0u64;
            for i in 0..4000 {
                let c = random_centre(&mut rng, shape, scarred && i % 2 == 0);
                for h in 0..2 {
                    let exhaustive = (0..mesh.triangles.len())
                        .filter(|&t| (mesh.centroid(t).y > 0.0) == (h == 0))
                        .map(|t| point_triangle_distance(&c, &mesh.corners(t)))
                        .fold(f64::INFINITY, f64::min);
                    let (nearest, projections) = q.nearest_in_half(h, &c, RB);
                    searched += projections as u64;
                    match nearest {
                        Some((p, t, d)) => {
                            assert!(
                                (d - exhaustive).abs() < 1e-15,
                                "{shape:?} {c:?} half {h}: {d} vs {exhaustive}"
                            );
                            assert!(
                                (point_triangle_distance(&c, &mesh.corners(t as usize)) - d).abs()
                                    < 1e-15
                            );
                            assert!(((p - c).norm() - d).abs() < 1e-15);
                            found += 1;
                        }
                        None => assert!(
                            exhaustive >= RB,
                            "{shape:?} {c:?} half {h}: missed {exhaustive}"
                        ),
                    }
                }
            }
            println!(
                "{shape:?}, scar {scar:?}: {found} half-contacts in 4000 balls, {:.2} patches \
                 searched per ball",
                searched as f64 / 4000.0
            );
            assert!(found > 1000);
        }
    }

    /// A centre behind the wall (outside the pocket) is a deep penetration, `R_b + distance`,
    /// with the normal pointing out of the cavity (the wall pushes the ball back in).
    #[test]
    fn centre_behind_the_wall() {
        let mesh = cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap();
        let q = PocketQuery::new(&mesh, PocketAxis::for_shape(PocketShape::Cylindrical)).unwrap();
        let c = [0.0, RC + 0.5 * MM, 0.0];
        let contacts = q.contacts(c, RB);
        assert_eq!(contacts.len(), 1);
        let k = contacts[0];
        assert!((k.penetration - (RB + 0.5 * MM)).abs() < 1e-9, "{k:?}");
        assert!(k.normal[1] > 0.999, "{k:?}");
    }

    #[test]
    fn non_finite_queries_and_meshes() {
        let mesh = cylindrical_pocket(RC, W_MIN, W_MAX, [24, 4]).unwrap();
        let q = PocketQuery::new(&mesh, PocketAxis::for_shape(PocketShape::Cylindrical)).unwrap();
        assert!(q.contacts([f64::NAN, 0.0, 0.0], RB).is_empty());
        assert!(q.contacts([0.0; 3], f64::INFINITY).is_empty());
        let mut bad = mesh.clone();
        bad.triangles[3][1] = 10_000;
        assert!(matches!(
            PocketQuery::new(&bad, PocketAxis::for_shape(PocketShape::Cylindrical)),
            Err(GeometryError::IndexOutOfRange { triangle: 3, .. })
        ));
        assert!(
            PocketQuery::new(
                &mesh,
                PocketAxis::Line {
                    origin: [0.0; 3],
                    direction: [0.0; 3]
                }
            )
            .is_err()
        );
        assert!(matches!(
            PocketQuery::new(&Mesh::default(), PocketAxis::Point([0.0; 3])),
            Err(GeometryError::EmptyMesh)
        ));
    }

    /// parry's nearest point of a triangle ([`Tri::nearest`]) against the plane-or-edges
    /// distance ([`point_triangle_distance`]): random triangles (acute, obtuse, thin) and
    /// points all around them, in every region; and the plane test's slack `flat` holds.
    #[test]
    fn nearest_point_of_a_triangle_is_exact() {
        let mut rng = Lcg(31);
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
            let tri = Tri::new(&mesh, 0);
            let p = r3(3.0) - Vector3::repeat(1.0);
            let d = (tri.nearest(&p) - p).norm();
            let exact = point_triangle_distance(&p, &[a, b, c]);
            assert!((d - exact).abs() < 1e-13, "{i}: {d} vs {exact}");
            let ap = p - tri.a;
            assert!((tri.normal.dot(&ap).abs() - tri.flat).max(0.0) <= exact + 1e-15);
        }
    }

    /// Degenerate triangles (a repeated vertex, three collinear vertices) are searched by their
    /// edges: the same distances as the exhaustive search.
    #[test]
    fn degenerate_triangles_are_searched_by_their_edges() {
        let mut mesh = cylindrical_pocket(RC, W_MIN, W_MAX, [24, 4]).unwrap();
        let q_before = PocketQuery::new(&mesh, PocketAxis::for_shape(PocketShape::Cylindrical));
        assert!(q_before.is_ok());
        // Triangle 0 collapsed onto its first edge's midpoint line, triangle 1 onto a vertex.
        let [a, b, _] = mesh.triangles[0];
        let mid = (mesh.vertex(a as usize) + mesh.vertex(b as usize)) / 2.0;
        let c = mesh.vertices.len() as u32;
        mesh.vertices.push(mid.into());
        mesh.triangles[0][2] = c;
        let [a, _, _] = mesh.triangles[1];
        mesh.triangles[1] = [a, a, a];
        let q = PocketQuery::new(&mesh, PocketAxis::for_shape(PocketShape::Cylindrical)).unwrap();
        let mut rng = Lcg(5);
        for _ in 0..500 {
            let target = mesh.centroid(rng.uniform() as usize % 2);
            let c = target * (1.0 - 0.05 * rng.uniform())
                + Vector3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 0.2 * MM;
            for h in 0..2 {
                let exhaustive = (0..mesh.triangles.len())
                    .filter(|&t| (mesh.centroid(t).y > 0.0) == (h == 0))
                    .map(|t| point_triangle_distance(&c, &mesh.corners(t)))
                    .fold(f64::INFINITY, f64::min);
                let (nearest, _) = q.nearest_in_half(h, &c, RB);
                match nearest {
                    Some((_, _, d)) => assert!((d - exhaustive).abs() < 1e-15, "{d} {exhaustive}"),
                    None => assert!(exhaustive >= RB),
                }
            }
        }
    }

    /// Cost per `contacts()` call on the new 96 x 16 reference pocket and on the scarred one
    /// ([`scarred_pocket`]): the ball in the scar (1 um deeper than it, along directions up to
    /// 30 degrees about +v and 0.3 mm along w), on the other (unworn) wall, and clear (centred
    /// or 0.1 mm off; 25 um short of the scar's floor, up to 5 degrees about +v: farther
    /// tilted, the ball reaches the unworn wall beyond the scar's rim); and in the less ideal
    /// scars ([`imperfect_scar`]). And the cost of building the queries. For the benchmark note:
    /// `cargo test --release --lib geometry::queries::tests::cost_per_query_worn -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn cost_per_query_worn() {
        let mut rng = Lcg(7);
        let meshes = [
            cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap(),
            scarred_pocket(),
            imperfect_scar(0.0, 1e-6, &mut rng),
            imperfect_scar(20e-6, 0.0, &mut rng),
        ];
        let axis = PocketAxis::for_shape(PocketShape::Cylindrical);
        for (name, mesh) in ["new", "scarred", "noisy scar", "groove"]
            .iter()
            .zip(&meshes)
        {
            let start = Instant::now();
            for _ in 0..10 {
                black_box(PocketQuery::new(black_box(mesh), axis).unwrap());
            }
            let ms = start.elapsed().as_secs_f64() * 1e3 / 10.0;
            println!("PocketQuery::new, {name} pocket: {ms:.2} ms");
        }
        let [new, scarred, noisy, groove] = meshes
            .each_ref()
            .map(|m| PocketQuery::new(m, axis).unwrap());
        // 1024 centres at `offset` from the axis, azimuths spread over `span` about `about`
        // (rad from +u), w over the pocket.
        let around = |offset: f64, about: f64, span: f64| -> Vec<[f64; 3]> {
            (0..1024)
                .map(|i| {
                    let a = about + span * (i as f64 / 1024.0 - 0.5);
                    let w = W_MIN + (W_MAX - W_MIN) * ((i * 37) % 1024) as f64 / 1024.0;
                    [offset * a.cos(), offset * a.sin(), w]
                })
                .collect()
        };
        // 1024 centres `depth` past the scar's surface (negative: short of it), in directions
        // up to `degrees` about +v and `dw` along w of the scar centre.
        let in_scar = |depth: f64, degrees: f64, dw: f64| -> Vec<[f64; 3]> {
            (0..1024)
                .map(|i| {
                    let a = degrees.to_radians() * (i as f64 / 512.0 - 1.0);
                    let w = dw * (((i * 37) % 1024) as f64 / 512.0 - 1.0);
                    let d = Vector3::new(a.sin(), a.cos(), w / RB).normalize();
                    (v(SCAR_CENTRE) + d * depth).into()
                })
                .collect()
        };
        // The same, moved along w over +-20 um: in the groove.
        let in_groove = |depth: f64| -> Vec<[f64; 3]> {
            in_scar(depth, 30.0, 0.3 * MM)
                .into_iter()
                .enumerate()
                .map(|(i, c)| {
                    let tau = 20e-6 * (((i * 53) % 1024) as f64 / 512.0 - 1.0);
                    [c[0], c[1], c[2] + tau]
                })
                .collect()
        };
        let half_pi = std::f64::consts::FRAC_PI_2;
        let tau = std::f64::consts::TAU;
        let cases: [(&str, &PocketQuery, Vec<[f64; 3]>, bool); 10] = [
            (
                "new pocket, in contact (offset 0.2 mm)",
                &new,
                around(0.2 * MM, 0.0, tau),
                true,
            ),
            (
                "new pocket, clear (offset 0.1 mm)",
                &new,
                around(0.1 * MM, 0.0, tau),
                false,
            ),
            (
                "scarred, ball in the scar (1 um deeper, along +v)",
                &scarred,
                vec![(v(SCAR_CENTRE) + Vector3::y() * 1e-6).into()],
                true,
            ),
            (
                "scarred, ball in the scar (1 um deeper, +-30 deg)",
                &scarred,
                in_scar(1e-6, 30.0, 0.3 * MM),
                true,
            ),
            (
                "scarred, ball on the other wall (offset 0.2 mm, +-60 deg about -v)",
                &scarred,
                around(0.2 * MM, -half_pi, 120f64.to_radians()),
                true,
            ),
            (
                "scarred, clear (centred)",
                &scarred,
                around(0.0, 0.0, tau),
                false,
            ),
            (
                "scarred, clear (offset 0.1 mm)",
                &scarred,
                around(0.1 * MM, 0.0, tau),
                false,
            ),
            (
                "scarred, clear (in the scar, 25 um short of it, +-5 deg)",
                &scarred,
                in_scar(-25e-6, 5.0, 0.05 * MM),
                false,
            ),
            (
                "noisy scar (+-1 um), ball in it (1 um deeper, +-30 deg)",
                &noisy,
                in_scar(1e-6, 30.0, 0.3 * MM),
                true,
            ),
            (
                "groove (swept +-20 um), ball in it (1 um deeper, +-30 deg)",
                &groove,
                in_groove(1e-6),
                true,
            ),
        ];
        for (name, q, cs, expect_contact) in &cases {
            let mut projections = 0u64;
            for &c in cs.iter() {
                let k = q.contacts(c, RB);
                assert_eq!(!k.is_empty(), *expect_contact, "{name} {c:?}");
                projections += k.projections() as u64;
            }
            let run = |calls: usize| {
                let mut sum = 0.0;
                let start = Instant::now();
                for i in 0..calls {
                    let c = black_box(cs[i % cs.len()]);
                    sum += q
                        .contacts(c, black_box(RB))
                        .iter()
                        .map(|k| k.penetration)
                        .sum::<f64>();
                }
                black_box(sum);
                start.elapsed().as_secs_f64()
            };
            // About half a second per case.
            let calls = ((0.5 / (run(2000) / 2000.0)) as usize).clamp(2000, 4_000_000);
            let ns = run(calls) * 1e9 / calls as f64;
            println!(
                "PocketQuery::contacts, {name}: {ns:.0} ns per call ({:.2} patch projections per \
                 call)",
                projections as f64 / cs.len() as f64
            );
        }
    }

    /// Cost per `contacts()` call for a ball nearly filling the 96 x 16 reference pocket, in
    /// contact and clear of the walls (broad phase only), and, for comparison, the same
    /// nearest-point search with one parry `TriMesh` per half (no patches). For the benchmark
    /// note: `cargo test --release --lib geometry::queries -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn cost_per_query() {
        use parry3d_f64::math::Vector;
        use parry3d_f64::query::PointQuery;
        use parry3d_f64::shape::TriMesh;
        let to_parry = |p: &[f64; 3]| Vector::new(p[0], p[1], p[2]);
        let mesh = cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap();
        let q = PocketQuery::new(&mesh, PocketAxis::for_shape(PocketShape::Cylindrical)).unwrap();
        let centres = |offset: f64| -> Vec<[f64; 3]> {
            (0..1024)
                .map(|i| {
                    let a = 2.0 * std::f64::consts::PI * i as f64 / 1024.0;
                    let w = W_MIN + (W_MAX - W_MIN) * ((i * 37) % 1024) as f64 / 1024.0;
                    [offset * a.cos(), offset * a.sin(), w]
                })
                .collect()
        };
        let time = |f: &dyn Fn([f64; 3]) -> f64, cs: &[[f64; 3]], calls: usize| {
            let mut sum = 0.0;
            let start = Instant::now();
            for i in 0..calls {
                sum += f(black_box(cs[i % cs.len()]));
            }
            black_box(sum);
            start.elapsed().as_secs_f64() * 1e9 / calls as f64
        };
        let cases = [
            ("in contact (offset 0.2 mm)", centres(0.2 * MM), true),
            (
                "in contact (offset 0.13 mm, just past the clearance)",
                centres(0.13 * MM),
                true,
            ),
            ("clear, centred", centres(0.0), false),
            ("clear, offset 0.1 mm", centres(0.1 * MM), false),
        ];
        for (name, cs, expect_contact) in &cases {
            let mut projections = 0u64;
            for &c in cs.iter() {
                let k = q.contacts(c, RB);
                assert_eq!(!k.is_empty(), *expect_contact, "{name}");
                projections += k.projections() as u64;
            }
            let ns = time(
                &|c| {
                    q.contacts(c, black_box(RB))
                        .iter()
                        .map(|k| k.penetration)
                        .sum()
                },
                cs,
                2_000_000,
            );
            println!(
                "PocketQuery::contacts, 96x16 cylindrical pocket, {name}: {ns:.0} ns per call \
                 ({:.2} patch projections per call)",
                projections as f64 / cs.len() as f64
            );
        }
        // Baseline: one TriMesh per half, as parry's own tree prunes it.
        let vertices: Vec<Vector> = mesh.vertices.iter().map(to_parry).collect();
        let halves: Vec<TriMesh> = [true, false]
            .iter()
            .map(|&leading| {
                let idx = (0..mesh.triangles.len())
                    .filter(|&t| (mesh.centroid(t).y > 0.0) == leading)
                    .map(|t| mesh.triangles[t])
                    .collect();
                TriMesh::new(vertices.clone(), idx).unwrap()
            })
            .collect();
        let baseline = |c: [f64; 3]| {
            halves
                .iter()
                .map(|h| (h.project_local_point(to_parry(&c), false).point - to_parry(&c)).length())
                .sum()
        };
        let ns = time(&baseline, &cases[0].1, 100_000);
        println!(
            "baseline, one parry TriMesh per half, in contact (offset 0.2 mm): {ns:.0} ns per call"
        );
    }
}

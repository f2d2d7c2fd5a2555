//! Ball/wall contact queries on a pocket mesh. Its file `parry.rs` is the only one of the crate
//! that names parry3d: its math types stay there, the API takes and returns `[f64; 3]`. The
//! search of the mesh (which triangles can hold the nearest point) is this module's; the
//! nearest point of each triangle it searches is the centre's foot on its plane where that falls
//! inside it, else parry's triangle projection.
//!
//! | file | what it holds |
//! |---|---|
//! | `mod.rs` | the API: [`PocketQuery`] (construction, broad phase, the halves' merge), [`Contacts`], [`WallMemory`], [`PocketAxis`] |
//! | `patch_tree.rs` | a half's tree of patches and its nearest-point search |
//! | `bounds.rs` | the nodes' exact lower bounds on the distance, about the axis and about a focal point, and a leaf's box about its own normal |
//! | `focal.rs` | finding a half's focal points (the centres of conforming wear scars) |
//! | `distance.rs` | the pocket axis and exact point/line-to-segment/triangle distances |
//! | `parry.rs` | a leaf's triangle and its nearest point (the face region's foot, else parry3d's projection), and its plane test |
//! | `test_pockets.rs` | the reference and scarred pockets the tests share |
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
//! [`SAME_POINT_DISTANCE`]), its normal the overlap's over both halves (below).
//!
//! **Contact normal.** A query as built ([`PocketContactNormal::NearestPoint`]; the scenario's
//! default is the soft-min, below) takes the contact's depth as the nearest point's
//! (`radius - distance`), and its normal as the direction from the centre to that point: the
//! nearest facet's normal. With [`PocketContactNormal::Overlap`]
//! ([`PocketQuery::with_normal`], the scenario's `ball_pocket.contact_normal = "overlap"`) it
//! is not the nearest facet's, for this reason: a ball nearly conforming to its wall has its
//! centre near the wall's centre of curvature (0.125 mm from it in the new reference pocket,
//! micrometres in a conforming scar), so the facet nearest it changes at small moves of the
//! centre, and with it the nearest facet's normal, by a whole facet angle (3.75 degrees in
//! the 96-facet pocket; more on a worn mesh's irregular facets): a jump of the force's
//! direction that the integrator must resolve at every crossing, and an error of up to half
//! a facet angle against the ideal surface. The overlap normal is the resultant direction of an
//! elastic-foundation pressure over the wall the ball overlaps (`sum A_i (r^2 - d_i^2) (-n_i)`
//! over the half's triangles whose centroids are within the radius, `d_i` the centroid's
//! distance, [`patch_tree::Half::overlap`], by the centroids of the leaves the nodes' bounds put
//! within the radius): continuous in the centre, and on a faceted cylinder or sphere the ideal
//! surface's normal to a small fraction of a facet angle (tested).
//! The contact point is where that direction meets the nearest wall's distance. A centre
//! behind the wall keeps the nearest point's direction. Not the default: it takes the worn
//! pockets' rejected steps away, but its direction is not the gradient of the depth it is
//! paired with (the nearest point's), so the force is not conservative: a ball going round in
//! contact gains or loses work (test `the_nearest_point_and_soft_min_forces_are_conservative`:
//! 4.6e-4 of `sum |F| |dl|` around a 5 um loop, against 5e-8 for the nearest point's). On the
//! resolved path the reference's life then scatters five times as much (sd 4.4 % over eight
//! runs, against 0.9 %; issue 15's note).
//!
//! **The soft-min normal** ([`PocketContactNormal::SoftNearest`]) is continuous and
//! conservative: depth and direction come from one function of the centre `c`, the soft-min
//! distance `d_s = m - e ln sum_i (exp(-(d_i - m) / e) - exp(-W))` over the half's triangles
//! (`d_i` the distance to triangle `i`, `m` the smallest, `e` = [`SOFT_LENGTH`], summed over
//! the triangles within `W` = [`SOFT_WINDOW_LENGTHS`] lengths of `m`, each entering at the
//! weight 0, [`patch_tree::Half::nearest_soft`]).
//! The penetration is `radius - d_s`, the normal minus its gradient's direction (the
//! weighted mean of the triangles' unit directions from their nearest points), and the load
//! the contact law's times the gradient's length ([`SurfaceContact::depth_gradient`]), so the
//! force is minus the gradient of the law's energy of `d_s`: its work round a loop is zero to
//! rounding (1e-12 of `sum |F| |dl|`, tested). Where one triangle is nearest by more than a
//! few `e` it is the nearest point's contact; where several are about as near the direction
//! turns smoothly from one to the next, and the depth is deeper by at most `e ln(n)` for `n`
//! of them. A ball reaches a wall when `d_s` is below its radius (the search looks that far
//! beyond the radius), so the force grows from zero. One contact region over both halves
//! sums both halves' triangles.
//! It is the scenario's default: on worn pockets, at the integrator's default tolerances, the
//! nearest point's and the overlap's answers are not converged (the cage rides off its land
//! on the balls, its pockets wearing 2.3 times as fast, a state ten times tighter tolerances
//! take away), where the soft-min's are (README, "Which pocket normal").
//!
//! Only wall points within a ball radius of the centre are searched: a centre that has passed
//! behind the wall (the nearest triangle faces away from it) is reported with the penetration
//! `radius + distance` while that distance is below the radius, and not seen beyond.
//!
//! **Memory.** The fast loop queries the same ball again and again from centres micrometres
//! apart (a step's stages, the Jacobian's differences; from one step to the next a ball
//! rattling in a worn pocket moves 4 to 30 um). [`WallMemory`] keeps what the last searches
//! learnt: how clear of every wall the ball was (while it cannot have reached one, no search)
//! and, for each half on its own ([`HalfMemory`]), how clear of it the ball was (a half it
//! cannot reach is passed over) and its triangles within twice [`NEAR_MARGIN`] of its nearest
//! distance, with the distance `reach` every other triangle of the half is at least. The
//! distance to a set is 1-Lipschitz, so from a centre moved by `d` every other triangle is at
//! least `reach - d` away, and where that exceeds the nearest distance among the kept
//! triangles they hold the nearest point (two triangles as near share the point, an edge or
//! a vertex, and both searches report the one of lower index): always while the ball stays
//! within the margin, and beyond it where the test after searching them shows it, mostly when
//! the ball moves towards the wall (tried up to [`MEMORY_MOVE`]). For the soft-min it keeps
//! the leaves holding every triangle within its window and twice the margin of the nearest
//! distance, and the test asks for the window too: then those leaves hold every triangle the
//! soft-min sums; they are searched triangle by triangle, no bound computed, and the sums
//! taken in the same (index) order. Both give the plain query's result bit for bit.
//! Measured on the fast path (callgrind, 12 revolutions, one thread): the test beyond the
//! margin and the halves remembered apart take the loop's instructions with every pocket worn
//! from 2.77 to 2.64 billion (new pockets 2.08 and 2.09), the pocket queries' by 10 %; the
//! soft-min's sums sorting only their window's triangles, by a key of 8 bytes, to 2.59 (new
//! 2.09).

use super::GeometryError;
use super::mesh::Mesh;
use crate::scenario::{PocketContactNormal, PocketShape};
use distance::Axis;
use nalgebra::Vector3;
use patch_tree::{Half, HalfSearch, LeafSet, NearSet, SoftSums};

mod bounds;
mod distance;
mod focal;
mod parry;
mod patch_tree;
#[cfg(test)]
mod test_pockets;

pub use focal::{
    FOCAL_FIT_TOLERANCE, FOCAL_MIN_VERTICES, FOCAL_REACH, FOCAL_SEED_MERGE, FOCAL_SEED_TOLERANCE,
    MAX_FOCAL_POINTS,
};
pub use patch_tree::{LEAF_CAPACITY, NEAR_CAPACITY, PATCH_TRIANGLES};

/// Two contacts whose points are closer than this are one contact, m.
pub const SAME_POINT_DISTANCE: f64 = 1e-12;

/// Two contacts whose normals have a cosine above this (an angle below 90 degrees) are one
/// contact region; the deeper is kept.
pub const SAME_CONTACT_COSINE: f64 = 0.0;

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
    /// The length of the penetration's gradient in the ball centre: 1, but for the soft-min
    /// normal ([`PocketContactNormal::SoftNearest`]), where it is the length of a weighted
    /// mean of unit directions (0.97 to 1): its conservative force is the contact law's load
    /// of the penetration times this, along `-normal`.
    pub depth_gradient: f64,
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
    /// How a contact's normal is found (the module docs, "Contact normal").
    normal: PocketContactNormal,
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
            .field("normal", &self.normal)
            .finish()
    }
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
        let at_axis: Vec<_> = mesh
            .vertices
            .iter()
            .map(|v| axis.decompose(&Vector3::from(*v)))
            .collect();
        let halves =
            [leading, trailing].map(|members| Half::new(mesh, &axis, &at_axis, members, &rho));
        let normals = (0..mesh.triangles.len()).map(|t| mesh.normal(t)).collect();
        Ok(Self {
            halves,
            normals,
            axis,
            reach_bound,
            triangles: mesh.triangles.len(),
            // The plain geometric query; the dynamics take the scenario's normal (by default
            // the soft-min) through `with_normal`.
            normal: PocketContactNormal::NearestPoint,
        })
    }

    /// The same queries with contact normals found as `normal` says.
    pub fn with_normal(self, normal: PocketContactNormal) -> Self {
        Self { normal, ..self }
    }

    /// How far beyond the ball radius a wall point can still touch, m: the soft-min's window
    /// for [`PocketContactNormal::SoftNearest`] (its distance is at most that below the
    /// nearest point's), 0 otherwise.
    fn soft_reach(&self) -> f64 {
        match self.normal {
            PocketContactNormal::SoftNearest => SOFT_WINDOW_LENGTHS * SOFT_LENGTH,
            _ => 0.0,
        }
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
    #[cfg(test)]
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
    /// empty also for a non-finite centre or radius. No heap allocation (the soft-min's
    /// measured triangles go to a buffer each thread reuses).
    pub fn contacts(&self, ball_centre: [f64; 3], ball_radius: f64) -> Contacts {
        self.search(ball_centre, ball_radius, ball_radius + self.soft_reach())
            .0
    }

    /// As [`PocketQuery::contacts`], for the same ball again: `memory` holds what the last
    /// searches learnt ([`WallMemory`]). The search is skipped while the ball cannot have
    /// reached a wall since, and each half's nearest point is sought among the few triangles
    /// (or, for the soft-min, the few leaves) its last search kept while they answer for the
    /// ball's new centre ([`NEAR_MARGIN`], [`MEMORY_MOVE`]).
    /// The result is the same as [`PocketQuery::contacts`]'.
    pub fn contacts_remembering(
        &self,
        memory: &mut WallMemory,
        ball_centre: [f64; 3],
        ball_radius: f64,
    ) -> Contacts {
        let centre = Vector3::from(ball_centre);
        let moved = (centre - Vector3::from(memory.centre)).norm();
        // NaN (a non-finite centre) fails the tests and goes to the search, which rejects it.
        if memory.clear - moved > ball_radius + self.soft_reach() {
            return Contacts::default();
        }
        // At least the soft-min's reach, which a ball under 2.4 mm would exceed.
        let look = (ball_radius * (1.0 + MEMORY_MARGIN)).max(ball_radius + self.soft_reach());
        let same_look = memory.look == look;
        let window = self.soft_reach();
        let soft = self.normal == PocketContactNormal::SoftNearest;
        let halves = &mut memory.halves;
        // A half's nearest distance found, or how far it was searched.
        let nearest = |search: &HalfSearch| search.0.map_or(look, |(_, _, d)| d.min(look));
        // The smallest of the bounds on the distance to the halves passed over (below).
        let mut passed_clear = f64::INFINITY;
        let (out, clear) = self.search_with(ball_centre, ball_radius, look, |h, c| {
            let kept = &mut halves[h];
            let half = &self.halves[h];
            let moved = (c - Vector3::from(kept.centre)).norm();
            // A half the ball cannot reach is passed over as its search would find no contact
            // in it (nothing, or nothing within the radius and the soft-min's reach).
            if same_look && kept.clear - moved > ball_radius + window {
                passed_clear = passed_clear.min(kept.clear - moved);
                return (None, 0, None);
            }
            if same_look && moved < MEMORY_MOVE {
                // The kept triangles' answer, if they pass their test (`Kept::answers`).
                if soft && kept.leaves.is_known() {
                    let search =
                        half.nearest_soft_among(&kept.leaves, c, look, SOFT_LENGTH, window);
                    if kept.leaves.answers(moved, nearest(&search), window) {
                        return search;
                    }
                } else if !soft && kept.near.is_known() {
                    let search = (half.nearest_among(&kept.near, c, look), 1, None);
                    if kept.near.answers(moved, nearest(&search), 0.0) {
                        return search;
                    }
                }
            }
            let (search, near, leaves) = if soft {
                // The kept search found the nearest distance `kept.clear` (its leaves known),
                // so from `c` the nearest is at most that plus the move (the triangle
                // inequality): the descent starts from that limit and passes over the nodes
                // beyond it, with the same result (every triangle within the nearest distance
                // plus the window is measured from any starting limit above it).
                let seeded = same_look && kept.leaves.is_known();
                let reach = if seeded {
                    ((kept.clear + moved) * (1.0 + 1e-12)).min(look)
                } else {
                    look
                };
                let search_to = |limit| {
                    half.nearest_soft_keeping(
                        &self.axis,
                        c,
                        limit,
                        SOFT_LENGTH,
                        window,
                        NEAR_MARGIN,
                    )
                };
                let (mut search, mut leaves) = search_to(reach);
                if search.0.is_none() && reach < look {
                    (search, leaves) = search_to(look);
                }
                (search, NearSet::default(), leaves)
            } else {
                let (found, searched, near) =
                    half.nearest_keeping(&self.axis, c, look, NEAR_MARGIN);
                ((found, searched, None), near, LeafSet::default())
            };
            *kept = HalfMemory {
                centre: (*c).into(),
                clear: nearest(&search),
                near,
                leaves,
            };
            search
        });
        memory.centre = ball_centre;
        memory.clear = clear.min(passed_clear);
        memory.look = look;
        out
    }

    /// The contacts, searching each half's tree for its nearest point out to `look` (at least
    /// the radius), and a lower bound on the distance from the centre to every wall point (the
    /// nearest found, `look` if none, or the broad phase's bound; 0 when not known).
    fn search(&self, ball_centre: [f64; 3], ball_radius: f64, look: f64) -> (Contacts, f64) {
        self.search_with(ball_centre, ball_radius, look, |h, c| {
            let half = &self.halves[h];
            if self.normal == PocketContactNormal::SoftNearest {
                half.nearest_soft(&self.axis, c, look, SOFT_LENGTH, self.soft_reach())
            } else {
                let (found, leaves) = half.nearest(&self.axis, c, look);
                (found, leaves, None)
            }
        })
    }

    /// As [`PocketQuery::search`], each half's nearest point within `look` found by
    /// `nearest(half, centre)`: (point, original triangle, distance), the leaves searched and,
    /// for the soft-min normal, its sums about that distance.
    fn search_with(
        &self,
        ball_centre: [f64; 3],
        ball_radius: f64,
        look: f64,
        mut nearest: impl FnMut(usize, &Vector3<f64>) -> HalfSearch,
    ) -> (Contacts, f64) {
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
        // Each half's contact by its nearest point (its direction, as the regions are told
        // apart by), and the half's overlap direction (zero behind the wall) or its soft-min
        // sums (in front of the wall).
        type HalfContact = (SurfaceContact, Vector3<f64>, Option<SoftSums>);
        let mut found: [Option<HalfContact>; 2] = [None; 2];
        for (h, slot) in found.iter_mut().enumerate() {
            let (nearest, projections, soft_sums) = nearest(h, &centre);
            out.projections = out.projections.saturating_add(projections);
            let Some((point, triangle, distance)) = nearest else {
                continue;
            };
            clear = clear.min(distance);
            // Only points within the reach touch (a centre behind a wall is seen from there).
            if distance >= ball_radius + self.soft_reach() {
                continue;
            }
            let face = self.normals[triangle as usize];
            let (normal, penetration, in_front) = if distance > 0.0 {
                let towards = (point - centre) / distance;
                if towards.dot(&face) > 0.0 {
                    // The wall faces away from the centre: the centre is behind it.
                    (-towards, ball_radius + distance, false)
                } else {
                    (towards, ball_radius - distance, true)
                }
            } else {
                (-face, ball_radius, false)
            };
            let mut contact = SurfaceContact {
                point: point.into(),
                normal: normal.into(),
                penetration,
                depth_gradient: 1.0,
                triangle,
            };
            let (overlap, sums) = match self.normal {
                PocketContactNormal::NearestPoint => (Vector3::zeros(), None),
                PocketContactNormal::Overlap if in_front => {
                    let (overlap, more) = self.halves[h].overlap(&self.axis, &centre, ball_radius);
                    out.projections = out.projections.saturating_add(more);
                    (overlap, None)
                }
                PocketContactNormal::SoftNearest if in_front => {
                    // The search sums whenever it finds a nearest point.
                    if let Some(sums) = soft_sums {
                        soften(&mut contact, &centre, ball_radius, &sums);
                    }
                    (Vector3::zeros(), soft_sums)
                }
                _ => (Vector3::zeros(), None),
            };
            // A soft-min half is kept while its window reaches the ball, touching or not: one
            // region over both halves sums both, so that the other half's triangles count from
            // a weight near zero, not from when that half alone would touch. Each half's terms
            // are cut at its own window's edge, so a half joining a touching region adds
            // `exp(-(m_b - m) / e)` times its own sum, at most `exp(-W)` of it: the depth steps
            // by about `e exp(-W)` (2e-12 m) there (`SOFT_WINDOW_LENGTHS`).
            if (contact.penetration > 0.0 && (in_front || distance < ball_radius)) || sums.is_some()
            {
                *slot = Some((contact, overlap, sums));
            }
        }
        // One region (the deeper contact kept, its direction the overlap over both halves,
        // which a contact on the seam v = 0 spans, or the soft-min over both) or two, each its
        // half's.
        let regions: [Option<HalfContact>; 2] = match found {
            [Some((a, oa, sa)), Some((b, ob, sb))] => {
                let same_point =
                    (Vector3::from(a.point) - Vector3::from(b.point)).norm() <= SAME_POINT_DISTANCE;
                let facing_apart =
                    Vector3::from(a.normal).dot(&Vector3::from(b.normal)) <= SAME_CONTACT_COSINE;
                if same_point || !facing_apart {
                    let mut deeper = if b.penetration > a.penetration { b } else { a };
                    if let (Some(sa), Some(sb)) = (sa, sb) {
                        soften(
                            &mut deeper,
                            &centre,
                            ball_radius,
                            &sa.merged(&sb, SOFT_LENGTH),
                        );
                    }
                    [Some((deeper, oa + ob, None)), None]
                } else {
                    found
                }
            }
            _ => found,
        };
        for (mut contact, overlap, _) in regions.into_iter().flatten() {
            if contact.penetration <= 0.0 {
                // A soft-min half whose window reaches the ball but not its distance.
                continue;
            }
            // The overlap's resultant direction, and the contact point where it meets the
            // nearest wall's distance; with no centroid inside the ball (a grazing touch,
            // lighter than a facet's sagitta) or the centre behind the wall, the nearest
            // point's.
            let behind = contact.penetration >= ball_radius;
            if let Some(normal) = overlap.try_normalize(f64::MIN_POSITIVE).filter(|_| !behind) {
                let distance = ball_radius - contact.penetration;
                contact.normal = normal.into();
                contact.point = (centre + distance * normal).into();
            }
            out.push(contact);
        }
        (out, clear)
    }
}

/// The contact of a ball of `radius` at `centre` by the soft-min distance `d_s` of the sums
/// (the [module docs](self), "Contact normal"): penetration `radius - d_s` (not positive when
/// the soft-min does not reach the ball), normal minus the gradient's direction, the
/// gradient's length, the point `d_s` along the normal; the triangle stays the nearest
/// point's. Where the gradient vanishes (the centre on the wall), the nearest point's normal.
fn soften(contact: &mut SurfaceContact, centre: &Vector3<f64>, radius: f64, sums: &SoftSums) {
    let d = sums.distance(SOFT_LENGTH);
    contact.penetration = radius - d;
    let gradient = sums.gradient / sums.sum;
    if let Some(g) = gradient.try_normalize(f64::MIN_POSITIVE) {
        contact.normal = (-g).into();
        contact.depth_gradient = gradient.norm();
    }
    contact.point = (centre + d * Vector3::from(contact.normal)).into();
}

/// What a query learnt of the walls around a ball centre, for the next query of the same ball:
/// every wall point is at least `clear` from `centre` (pocket frame, m; both from the last
/// query that did not skip its search). The distance to a set changes no faster than the
/// point moves (it is 1-Lipschitz), so from a centre moved by `d` every wall point is at least
/// `clear - d` away; while that exceeds the ball radius the ball touches nothing, and
/// [`PocketQuery::contacts_remembering`] skips the search (exactly: the result would be
/// empty). And what each half's last search of its tree kept ([`HalfMemory`]). The default
/// knows nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct WallMemory {
    centre: [f64; 3],
    clear: f64,
    /// How far the searches looked (the radius and [`MEMORY_MARGIN`], at least the soft-min's
    /// reach), m.
    look: f64,
    halves: [HalfMemory; 2],
}

/// What a half's last search of its tree kept, from the ball centre `centre` (pocket frame,
/// m): the triangles that hold its nearest point from a centre within [`NEAR_MARGIN`] of it
/// (`near`, [`patch_tree::Half::nearest_keeping`]) or, for the soft-min normal, the leaves
/// that hold every triangle its sums take from there (`leaves`,
/// [`patch_tree::Half::nearest_soft_keeping`]), each with the distance every other triangle is
/// at least. Only those are searched while they answer for the new centre (exactly, by the
/// triangle inequality: `patch_tree::Kept::answers`): always within the margin, and beyond it
/// (up to [`MEMORY_MOVE`]) where the test shows it, mostly towards the wall.
#[derive(Debug, Clone, Copy, Default)]
struct HalfMemory {
    centre: [f64; 3],
    /// Every triangle of the half is at least this far from `centre`, m.
    clear: f64,
    near: NearSet,
    leaves: LeafSet,
}

/// The width of what a search keeps for the next query of the same ball ([`HalfMemory`]): the
/// triangles within twice this of the nearest distance (and, for the soft-min, of the window's
/// edge), which answer for any centre moved less than it and, where their test shows it,
/// farther ([`MEMORY_MOVE`]), m. Measured when it was also the limit of the moves answered
/// (the tenth session), on the fast path with every pocket and the bore worn (10 revolutions):
/// 0.3, 0.5, 1, 1.5 and 2 um answered 50, 66, 75, 78 and 72 % of the searched calls from the
/// kept triangles (2.3, 3.3, 6.4, 10 and 13 of them a half); from 2 um on more than
/// [`NEAR_CAPACITY`] triangles lie within the margin of a worn scar's nearest point ever more
/// often, and the saving falls. The soft-min's kept leaves, the same pockets without the bore
/// (12 revolutions, callgrind): 0.5, 1, 2 and 4 um took 4.64, 4.50, 4.63 and 5.30 billion
/// instructions. With the test beyond the margin (12 revolutions, the loop's instructions):
/// 0.75, 1 and 1.5 um (the moves tried to 2, 2 and 3 um) take 2.64, 2.64 and 2.74 billion with
/// every pocket worn, 2.08, 2.09 and 2.12 new.
pub const NEAR_MARGIN: f64 = 1e-6;

/// How far a ball may move from where a half was last searched and still be tried among the
/// triangles that search kept, m ([`HalfMemory`]): beyond [`NEAR_MARGIN`] the kept triangles
/// answer only if they pass their test, and a failed try costs a search of them on top of the
/// tree's. Measured (12 revolutions, callgrind, the loop's instructions): 2 um takes every
/// pocket worn from 2.77 to 2.64 billion and new pockets from 2.08 to 2.09; 4 um to 2.64 and
/// 2.15, as beyond about 2.5 um more tries fail than pass (the 0.5 um bins of a worn run:
/// 1 to 1.5 um, 1818 pass and 92 fail; 2 to 2.5 um, 120 and 116; 3.5 to 4 um, 55 and 214).
pub const MEMORY_MOVE: f64 = 2e-6;

/// The soft-min's length `e` for [`PocketContactNormal::SoftNearest`], m (the
/// [module docs](self), "Contact normal"). The depth is at most `e ln(n)` deeper than the
/// nearest point's where `n` triangles are about as near: 0.21 um on a quad's diagonal, 0.54
/// um at a vertex its six triangles share (measured at most 0.49 um in the new reference
/// pocket), a quarter of the 2.2 um by which its 96 facets stand inside the ideal cylinder
/// (the mesh's own error of depth). The direction turns from one facet's normal to the next
/// over a band of the centre's positions about `3 e / (s a)` wide in angle (`s` the centre's
/// distance from the facets' centre of curvature, `a` the facet angle). Measured on the fast path, every pocket and the bore
/// worn, 10 revolutions: 0.1, 0.3 and 1 um take 3332, 2678 and 2324 steps (308, 124 and 60
/// rejected; the nearest point 5768 and 1704, the overlap 2446 and 120), and 3.8, 3.4 and
/// 4.4 s (more triangles in the window); 0.3 um keeps the depth's error within the budget
/// above.
pub const SOFT_LENGTH: f64 = 0.3e-6;

/// The soft-min sums over the triangles within this many [`SOFT_LENGTH`]s of the nearest
/// distance, each weight less the window edge's, `exp(-12)` (6.1e-6 of the nearest's), so that
/// a triangle enters at the weight 0 and the depth is continuous ([`patch_tree::SoftSums`]);
/// the direction turns by at most `n exp(-12)` of the angle between the triangles' directions
/// (about 4e-4 of it for the 60 within the window) where the nearest triangle changes. A
/// triangle's distance rises about a contact as the square of its offset, so the window's
/// triangles grow with its width. What the cut leaves, all at the rounding scale of a
/// micrometre contact: an entering triangle turns the gradient by `exp(-W) |u_i - u_0| / S`,
/// about 6e-6 (a corner, not a step); where a second half joins a contact region its sum
/// enters at up to `exp(-W)` of its weight, a step of about `e exp(-W)` (2e-12 m) in the depth
/// (each half is cut at its own window); and the depth can exceed the nearest distance by up to
/// `-e ln(1 - exp(-W))` (1.8e-12 m) where the nearest triangle is alone in its window.
/// Callgrind, 12 revolutions of the fast loop, one thread
/// (the same steps to 0.1 %; instructions a step, the loop's): 20 lengths, weights not cut
/// (the eighth to thirteenth sessions: a triangle entered at `exp(-20)`, 2e-9 of the
/// nearest's, the depth continuous to that), 1.51 million with new pockets and 1.97 with every
/// pocket worn, the pocket queries 37 % and 53 % of them; 16 lengths, not cut, 1.43 and 1.77;
/// 12 lengths, cut as now, 1.36 and 1.62 (-10 and -18 %; the pocket queries -27 and -33 %).
/// Not cut, 12 lengths failed the test of the depth's gradient: a triangle entering put a
/// step of `e exp(-12)`, 2e-12 m, into the depth, 1e-3 of a central difference's 2 nm.
pub const SOFT_WINDOW_LENGTHS: f64 = 12.0;

/// How far beyond the ball radius a remembering search looks, as a fraction of the radius (20
/// um for the reference ball): a ball that clear of the walls is not searched again until it
/// has moved that far.
pub const MEMORY_MARGIN: f64 = 0.005;

#[cfg(test)]
mod tests {
    use super::parry::TriMeshHalves;
    use super::test_pockets::*;
    use super::*;
    use crate::geometry::generate::{
        cylinder_faceting_error, cylindrical_pocket, spherical_pocket,
    };
    use std::hint::black_box;
    use std::time::Instant;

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
    /// one contact, its normal the offset's direction within a facet angle (the nearest
    /// point's), or a tenth of one (the overlap's, summed over both halves). A ball jammed
    /// between the leading and trailing walls of a pocket narrower than itself
    /// circumferentially: two contacts, normals opposite.
    #[test]
    fn seam_gives_one_contact_and_jammed_ball_two() {
        let mesh = cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap();
        let q = PocketQuery::new(&mesh, PocketAxis::for_shape(PocketShape::Cylindrical)).unwrap();
        let facet = 2.0 * std::f64::consts::PI / 96.0;
        for (normal, tolerance) in [
            (PocketContactNormal::NearestPoint, facet),
            (PocketContactNormal::Overlap, 0.1 * facet),
            (PocketContactNormal::SoftNearest, 0.5 * facet),
        ] {
            let q = q.clone().with_normal(normal);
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
                let angle = v(contacts[0].normal).angle(&v(dir));
                assert!(angle < tolerance, "{normal:?}: {contacts:?}");
            }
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

    /// A remembering query gives exactly what a plain one does, call by call, along random
    /// walks of ball centres in the new and the scarred pockets, into and out of contact, with
    /// each contact normal: the same points, normals, penetrations, depth gradients and
    /// triangles, bit for bit. The walks' steps are about a micrometre (as between a step's
    /// right-hand sides) and about three (as between steps, which [`NEAR_MARGIN`] does not
    /// cover and the kept triangles' test must judge). On the way it skips searches (the ball
    /// clear of the walls; at least 2000 of the 20000 calls) and answers touching calls from
    /// the triangles (or, for the soft-min, the leaves) the last searches kept without
    /// searching a tree: more than 70 % of them at the short steps (measured 78 to 80 %), more
    /// than 45 % at the long ones (53 to 54 %; within the margin alone about 15 % would be).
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
            for normal in [
                PocketContactNormal::NearestPoint,
                PocketContactNormal::Overlap,
                PocketContactNormal::SoftNearest,
            ] {
                let q = PocketQuery::new(mesh, PocketAxis::for_shape(PocketShape::Cylindrical))
                    .unwrap()
                    .with_normal(normal);
                for (walk_step, share) in [(1e-6, 0.7), (3e-6, 0.45)] {
                    let mut memory = WallMemory::default();
                    let (mut skipped, mut kept, mut touching) = (0, 0, 0);
                    let mut c = Vector3::zeros();
                    for step in 0..20_000 {
                        // From the axis towards the leading wall (+v, where the scars are)
                        // until the ball presses into it, and back; restarted at another
                        // axial place.
                        if step % 1000 == 0 {
                            c = Vector3::new(0.0, 0.0, W_MIN + (W_MAX - W_MIN) * rng.uniform());
                        }
                        let drift = if step % 1000 < 500 { 0.3e-6 } else { -0.3e-6 };
                        let d = Vector3::new(rng.uniform(), rng.uniform(), rng.uniform())
                            - Vector3::repeat(0.5);
                        c += d * walk_step + Vector3::new(0.0, drift, 0.0);
                        let plain = q.contacts(c.into(), RB);
                        let before = memory;
                        let remembered = q.contacts_remembering(&mut memory, c.into(), RB);
                        let searched_a_tree =
                            (0..2).any(|h| memory.halves[h].centre != before.halves[h].centre);
                        if memory.centre == before.centre {
                            skipped += 1;
                        } else if !searched_a_tree && !remembered.is_empty() {
                            kept += 1;
                        }
                        touching += usize::from(!plain.is_empty());
                        assert_eq!(plain.len(), remembered.len(), "step {step}");
                        for (a, b) in plain.iter().zip(remembered.iter()) {
                            assert_eq!(a.point, b.point);
                            assert_eq!(a.normal, b.normal);
                            assert_eq!(a.penetration, b.penetration);
                            assert_eq!(a.depth_gradient, b.depth_gradient);
                            assert_eq!(a.triangle, b.triangle);
                        }
                    }
                    eprintln!(
                        "{normal:?}, steps {walk_step:e} m: {skipped} of 20000 searches \
                         skipped, {kept} answered from kept triangles, {touching} calls touching"
                    );
                    assert!(skipped > 2000, "{skipped} searches skipped");
                    assert!(
                        kept as f64 > share * touching as f64,
                        "{kept} of {touching} touching calls answered from kept triangles"
                    );
                    assert!(touching > 100, "{touching} calls touching");
                }
            }
        }
    }

    /// Energy (a conservation law): a contact force `delta^1.5 (-normal)` (Hertz-like in the
    /// depth) of the nearest-point normal is minus the gradient of `delta^2.5 / 2.5`, the depth
    /// being `radius - distance to the wall`, so its work around a closed loop vanishes. Loops
    /// of the ball centre pressed 10 um into the 96 x 16 reference pocket's wall, off the
    /// symmetry of a facet (0.9 degrees from a facet's middle), radii 5 and 50 um, 80 000
    /// midpoint segments: the loop work over `sum |F| |dl|` is below 1e-6 (measured 5.4e-8 and
    /// 1.4e-7, falling as the loop is refined: 1.1e-6 and 1.2e-5 at 5000 segments). The
    /// overlap normal, printed for the record, gives 4.6e-4 and 4.9e-5 at any refinement: its
    /// direction is not the depth's gradient, so the force it makes with the nearest point's
    /// depth is not conservative, and a ball going round in contact gains or loses energy
    /// (issue 15's note). The soft-min's force, `depth_gradient delta^1.5 (-normal)` with its
    /// own depth, is minus the gradient of the same energy of that depth: below 1e-6 too
    /// (measured 2.9e-12 and -8.7e-14; without the `depth_gradient` factor -3.0e-5).
    #[test]
    fn the_nearest_point_and_soft_min_forces_are_conservative() {
        let mesh = cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap();
        for normal in [
            PocketContactNormal::NearestPoint,
            PocketContactNormal::Overlap,
            PocketContactNormal::SoftNearest,
        ] {
            let q = PocketQuery::new(&mesh, PocketAxis::for_shape(PocketShape::Cylindrical))
                .unwrap()
                .with_normal(normal);
            let force = |c: Vector3<f64>| -> Vector3<f64> {
                q.contacts(c.into(), RB)
                    .iter()
                    .map(|k| -k.depth_gradient * k.penetration.powf(1.5) * v(k.normal))
                    .sum()
            };
            for loop_radius in [5e-6, 50e-6] {
                let a = f64::to_radians(90.0 + 0.9);
                let radial = Vector3::new(a.cos(), a.sin(), 0.0);
                let tangent = Vector3::new(-a.sin(), a.cos(), 0.0);
                // Pressed 10 um in beyond the loop's radius: in contact all round.
                let c0 = radial * (RC - RB + 10e-6 + loop_radius) + Vector3::z() * 0.1 * MM;
                let n = 80_000;
                let at = |t: f64| {
                    let theta = std::f64::consts::TAU * t / n as f64;
                    c0 + loop_radius * (theta.cos() * radial + theta.sin() * tangent)
                };
                let (mut work, mut scale) = (0.0, 0.0);
                for i in 0..n {
                    let (p0, p1) = (at(i as f64), at(i as f64 + 1.0));
                    let f = force(at(i as f64 + 0.5));
                    work += f.dot(&(p1 - p0));
                    scale += f.norm() * (p1 - p0).norm();
                }
                let ratio = work / scale;
                println!(
                    "{normal:?}, loop radius {:.0} um: loop work / sum |F| |dl| = {ratio:.3e}",
                    loop_radius * 1e6
                );
                if normal != PocketContactNormal::Overlap {
                    assert!(ratio.abs() < 1e-6, "{ratio}");
                }
            }
        }
    }

    /// The soft-min contact's normal is its depth's gradient direction (what makes its force
    /// conservative) and its depth the nearest point's within the soft-min's bound: at 3000
    /// centres pressed 0 to 10 um into the new and the scarred pocket (random directions within
    /// 40 degrees of +v and along w), the central difference of the penetration (step 1 nm) is
    /// parallel to the normal within 1e-4 rad (the differences' error, `h^2` times the
    /// curvature of the soft-min's weights, `1 / SOFT_LENGTH`: about 1e-5 ... 1e-4) and not
    /// longer than 1 (a mean of unit gradients), as long as the contact's `depth_gradient`
    /// (1e-4, as the angle), and not shorter than 0.95 (measured 0.9988 in the new pocket,
    /// 0.966 in the scarred one, whose triangles' nearest points lie in directions further
    /// apart); and the
    /// penetration exceeds the nearest point's by at least `e ln(1 - exp(-W))` (-1.8e-12 m: the
    /// window's cut, `SOFT_WINDOW_LENGTHS`) and at most `SOFT_LENGTH ln(NEAR_CAPACITY)` (48
    /// equally near triangles; measured at most 0.49 um in the new pocket, 0.62 um in the
    /// scarred one).
    #[test]
    fn the_soft_min_normal_is_its_depths_gradient() {
        let mut rng = Lcg(17);
        for mesh in [
            cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap(),
            scarred_pocket(),
        ] {
            let axis = PocketAxis::for_shape(PocketShape::Cylindrical);
            let soft = PocketQuery::new(&mesh, axis)
                .unwrap()
                .with_normal(PocketContactNormal::SoftNearest);
            let nearest = PocketQuery::new(&mesh, axis).unwrap();
            let (mut worst_angle, mut shortest, mut deepest) = (0.0f64, 1.0f64, 0.0f64);
            let mut checked = 0;
            for _ in 0..3000 {
                let phi = f64::to_radians(90.0 + 80.0 * (rng.uniform() - 0.5));
                let dir = Vector3::new(phi.cos(), phi.sin(), 0.0);
                let w = W_MIN + 0.2 * MM + (W_MAX - W_MIN - 0.4 * MM) * rng.uniform();
                // Pressed in from the new wall's distance: the scar's floor is farther.
                let c = dir * (RC - RB + 10e-6 * rng.uniform()) + Vector3::z() * w;
                let depth = |c: Vector3<f64>| -> Option<SurfaceContact> {
                    let k = soft.contacts(c.into(), RB);
                    (k.len() == 1).then(|| k[0])
                };
                let Some(k) = depth(c) else { continue };
                let (p, n, length) = (k.penetration, v(k.normal), k.depth_gradient);
                let h = 1e-9;
                let mut grad = Vector3::zeros();
                let mut complete = true;
                for i in 0..3 {
                    let e = Vector3::ith(i, h);
                    match (depth(c + e), depth(c - e)) {
                        (Some(a), Some(b)) => grad[i] = (a.penetration - b.penetration) / (2.0 * h),
                        _ => complete = false,
                    }
                }
                if !complete {
                    continue;
                }
                checked += 1;
                worst_angle = worst_angle.max(grad.angle(&n));
                assert!((grad.norm() - length).abs() < 1e-4, "{grad:?}, {length}");
                shortest = shortest.min(grad.norm());
                assert!(grad.norm() < 1.0 + 1e-6, "{grad:?} at {c:?}");
                let plain = nearest.contacts(c.into(), RB);
                let plain_depth = plain.first().map_or(0.0, |k| k.penetration);
                let excess = p - plain_depth;
                deepest = deepest.max(excess);
                let floor = SOFT_LENGTH * (-(-SOFT_WINDOW_LENGTHS).exp()).ln_1p() - 1e-15;
                assert!(
                    excess >= floor && excess <= SOFT_LENGTH * (NEAR_CAPACITY as f64).ln(),
                    "{p} against {plain_depth} at {c:?}"
                );
            }
            eprintln!(
                "{checked} centres: gradient within {worst_angle:.2e} rad of the normal, \
                 |gradient| at least {shortest:.6}, depth at most {deepest:.3e} m deeper"
            );
            assert!(checked > 1000, "{checked}");
            assert!(worst_angle < 1e-4, "{worst_angle}");
            assert!(shortest > 0.95, "{shortest}");
        }
    }

    /// Continuity across the seam v = 0, where the leading and trailing halves meet (a ball
    /// pushed along the cage axis): the soft-min's contact is one region summing both halves,
    /// so its depth (0 without contact) and normal change smoothly as the centre's direction
    /// is swept over 20 degrees through the seam in 4000 steps (the centre moving 11 nm a
    /// step), 5 um, 0.1 um and -1.5 um from the ideal cylinder (the facets' middles stand 2.2
    /// um inside it, so at -1.5 um the ball touches only about them, and the other half's
    /// window enters while the ball barely touches: a half counted only from its own touch
    /// jumps the depth there). Tolerances: the depth changes by less than twice the centre's
    /// move a step (its gradient's length is at most 1), the normal turns by less than ten
    /// sweep steps while in contact.
    #[test]
    fn the_soft_min_contact_is_continuous_across_the_seam() {
        let mesh = cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap();
        let q = PocketQuery::new(&mesh, PocketAxis::for_shape(PocketShape::Cylindrical))
            .unwrap()
            .with_normal(PocketContactNormal::SoftNearest);
        let sweep_step = 20f64.to_radians() / 4000.0;
        for delta in [5e-6, 0.1e-6, -1.5e-6] {
            let offset = RC - RB + delta;
            let mut last: Option<Option<SurfaceContact>> = None;
            let (mut worst_depth, mut worst_turn) = (0.0f64, 0.0f64);
            for i in 0..=4000 {
                let phi = -10f64.to_radians() + i as f64 * sweep_step;
                let c = Vector3::new(phi.cos(), phi.sin(), 0.0) * offset + Vector3::z() * 0.13 * MM;
                let contacts = q.contacts(c.into(), RB);
                assert!(contacts.len() <= 1, "{phi}: {contacts:?}");
                let k = contacts.first().copied();
                if let Some(m) = last {
                    let depth = |k: Option<SurfaceContact>| k.map_or(0.0, |k| k.penetration);
                    worst_depth = worst_depth.max((depth(k) - depth(m)).abs());
                    if let (Some(k), Some(m)) = (k, m) {
                        worst_turn = worst_turn.max(v(k.normal).angle(&v(m.normal)));
                    }
                }
                last = Some(k);
            }
            let moved = offset * sweep_step;
            eprintln!(
                "delta {delta:e} m: depth changes at most {worst_depth:.3e} m a step (the \
                 centre moves {moved:.3e} m), the normal turns at most {:.4} degrees",
                worst_turn.to_degrees()
            );
            assert!(worst_depth < 2.0 * moved, "{delta}: {worst_depth}");
            assert!(worst_turn < 10.0 * sweep_step, "{delta}: {worst_turn}");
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

    /// The overlap's and the soft-min's contact normals follow the ideal surface the mesh facets,
    /// continuously. A ball in the 96 x 16 cylindrical pocket and in the 96 x 16 spherical one, its
    /// centre offset from the axis by `R_c - R_b + delta` (the ideal surface's penetration `delta`,
    /// 5 um as at a few newtons, and 1 um) along directions swept over 20 degrees about +v (the
    /// leading wall) in 4000 steps of 0.005 degrees, the spherical pocket's tilted 5 degrees out of
    /// the u-v plane: the ideal normal is the offset direction (the nearest facet's normal is up to
    /// half a facet angle, 1.875 degrees, from it, and jumps by 3.75 degrees). Measured: within
    /// 0.067 degrees (cylinder, 5 um), 0.14 (cylinder, 1 um), 0.077 and 0.095 (sphere), no step's
    /// normal turning more than 0.0075 degrees; the soft-min's within 0.060 and 0.060 degrees
    /// (cylinder), 0.078 and 0.080 (sphere), turning at most 0.0050 degrees a step. Tolerances: a
    /// tenth of a facet angle (0.375 degrees) from the ideal normal at 5 um, for the overlap a
    /// quarter at 1 um, and every step's turn below ten sweep steps (0.05 degrees). On the
    /// cylinder, whose facets all lie along its axis, the overlap's normal has no axial component
    /// (1e-12), the soft-min's the slope of its bump along the triangles' edges (below).
    #[test]
    fn contact_normal_follows_the_ideal_surface() {
        let facet = 2.0 * std::f64::consts::PI / 96.0;
        let sweep_step = 20f64.to_radians() / 4000.0;
        for shape in [PocketShape::Cylindrical, PocketShape::Spherical] {
            let mesh = match shape {
                PocketShape::Cylindrical => cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]),
                PocketShape::Spherical => spherical_pocket(RC, W_MIN, W_MAX, [96, 16]),
            }
            .unwrap();
            for (normal, delta, tolerance) in [
                (PocketContactNormal::Overlap, 5e-6, 0.1 * facet),
                (PocketContactNormal::Overlap, 1e-6, 0.25 * facet),
                (PocketContactNormal::SoftNearest, 5e-6, 0.1 * facet),
                (PocketContactNormal::SoftNearest, 1e-6, 0.1 * facet),
            ] {
                let q = PocketQuery::new(&mesh, PocketAxis::for_shape(shape))
                    .unwrap()
                    .with_normal(normal);
                // The soft-min's bump along a triangle's edge with its coplanar neighbour,
                // `e ln(1 + exp(-z^2 / (2 R e)))` at `z` from the edge (`R` the centre's distance
                // from the plane, the ball radius), slopes at most `0.28 sqrt(2 e / R)`, 3.5e-3.
                let axial_tolerance = match normal {
                    PocketContactNormal::SoftNearest => 0.3 * (2.0 * SOFT_LENGTH / RB).sqrt(),
                    _ => 1e-12,
                };
                let (mut worst, mut worst_turn) = (0.0f64, 0.0f64);
                let mut last: Option<Vector3<f64>> = None;
                for i in 0..=4000 {
                    let phi = 80f64.to_radians() + i as f64 * sweep_step;
                    let (tilt, w) = match shape {
                        PocketShape::Cylindrical => (0.0, 0.13 * MM),
                        PocketShape::Spherical => (5f64.to_radians(), 0.0),
                    };
                    let ideal =
                        Vector3::new(phi.cos() * tilt.cos(), phi.sin() * tilt.cos(), tilt.sin());
                    let c = ideal * (RC - RB + delta) + Vector3::new(0.0, 0.0, w);
                    let contacts = q.contacts(c.into(), RB);
                    assert_eq!(contacts.len(), 1, "{shape:?} {phi}: {contacts:?}");
                    let n = v(contacts[0].normal);
                    worst = worst.max(n.angle(&ideal));
                    if let Some(m) = last {
                        worst_turn = worst_turn.max(n.angle(&m));
                    }
                    last = Some(n);
                    if shape == PocketShape::Cylindrical {
                        assert!(n.z.abs() < axial_tolerance, "{normal:?} {n:?}");
                    }
                }
                eprintln!(
                    "{normal:?}, {shape:?}, delta {delta:e} m: normal within {:.4} degrees of the ideal, \
                     largest turn per step {:.4} degrees (step {:.4})",
                    worst.to_degrees(),
                    worst_turn.to_degrees(),
                    sweep_step.to_degrees()
                );
                assert!(worst < tolerance, "{shape:?} {delta}: {worst}");
                assert!(
                    worst_turn < 10.0 * sweep_step,
                    "{shape:?} {delta}: {worst_turn}"
                );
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
        let halves = TriMeshHalves::new(&mesh);
        let baseline = |c: [f64; 3]| halves.distance_sum(c);
        let ns = time(&baseline, &cases[0].1, 100_000);
        println!(
            "baseline, one parry TriMesh per half, in contact (offset 0.2 mm): {ns:.0} ns per call"
        );
    }
}

//! A half of the pocket as a binary tree of nested patches ([`Half`]): median splits of the
//! triangle centroids along their longest extent, down to leaves of at most
//! [`PATCH_TRIANGLES`] triangles, each node with its exact lower bounds on the distance
//! ([`super::bounds`]) about the axis and about every focal point of the half
//! ([`super::focal`]); and the nearest-point search that descends it, nearer bound first,
//! passing over every node whose bound is at or beyond the best distance found (the
//! [module docs](super), "Trees of patches"); and, by the same descent with the ball radius as
//! its limit, the overlap's direction ("Contact normal").

use super::bounds::{AxisBound, Cone, PatchBox, ShellBound};
use super::distance::{Axis, point_triangle_distance};
use super::focal::{FOCAL_REACH, Focal, find_focal_points};
use super::parry::{Plane, Tri};
use crate::geometry::mesh::Mesh;
use nalgebra::Vector3;

/// Most triangles in a leaf (a patch) of a half's tree.
pub const PATCH_TRIANGLES: usize = 8;

/// Entries of the search stack: one deferred sibling per tree level, and the median splits of
/// at most 2^32 triangles make trees at most 31 levels deep.
const STACK: usize = 40;

/// Most triangles a [`NearSet`] holds.
pub const NEAR_CAPACITY: usize = 48;

/// Most leaves a [`LeafSet`] holds.
pub const LEAF_CAPACITY: usize = 32;

/// Room the test of [`Kept::answers`] leaves for rounding, m: the distances it compares (a
/// few millimetres) are computed to about 1e-18 m.
const ANSWER_SLACK: f64 = 1e-12;

/// At most `N` indices of a half (triangles, or leaves of its tree) kept by a search for the
/// next query of the same ball, and `reach`: every triangle of the half not among them (not in
/// the kept leaves) is at least that far from the centre searched, to rounding (which
/// [`ANSWER_SLACK`] covers). Not `known` when more were needed. The default knows nothing.
#[derive(Debug, Clone, Copy)]
pub(super) struct Kept<const N: usize> {
    known: bool,
    len: u8,
    items: [u32; N],
    reach: f64,
}

impl<const N: usize> Default for Kept<N> {
    fn default() -> Self {
        Self {
            known: false,
            len: 0,
            items: [0; N],
            reach: 0.0,
        }
    }
}

impl<const N: usize> Kept<N> {
    pub(super) fn is_known(&self) -> bool {
        self.known
    }

    /// Whether the search among the kept triangles from a centre `moved` from the one
    /// searched, which found the nearest distance `nearest` there (or the search's limit if
    /// it found none), is the whole half's: every other triangle is at least `reach - moved`
    /// from it (the distance to a set is 1-Lipschitz), so, if that exceeds `nearest +
    /// window`, none is as near (the nearest point's) or within the soft-min's window of it.
    /// Kept within twice the margin of the searched centre's nearest distance, the triangles
    /// answer so for any move below the margin; towards the wall, for longer moves.
    pub(super) fn answers(&self, moved: f64, nearest: f64, window: f64) -> bool {
        self.known && self.reach - moved > nearest + window + ANSWER_SLACK
    }

    fn items(&self) -> &[u32] {
        &self.items[..self.len as usize]
    }

    /// Adds index `i`; false when full.
    fn push(&mut self, i: u32) -> bool {
        if (self.len as usize) < N {
            self.items[self.len as usize] = i;
            self.len += 1;
            true
        } else {
            false
        }
    }
}

/// Triangles of a half (indices into its `tris`) among which its nearest point from a centre
/// near where they were found lies ([`Half::nearest_keeping`]).
pub(super) type NearSet = Kept<NEAR_CAPACITY>;

/// Leaves of a half (indices into its `nodes`) that hold every triangle its soft-min search
/// from a centre near where they were found sums ([`Half::nearest_soft_keeping`]).
pub(super) type LeafSet = Kept<LEAF_CAPACITY>;

/// A triangle a search measured: its index in the half's `tris`, its squared distance from
/// the centre and its nearest point.
type Measured = (u32, f64, Vector3<f64>);

/// The triangles a soft-min search measured, in the order measured (a leaf's one after
/// another), and the order of those its sums take, by their indices ([`soft_sums`]).
#[derive(Debug, Default)]
struct MeasuredSet {
    items: Vec<Measured>,
    /// `index << 32 | position in items`: sorted, the window's in the order of their indices.
    order: Vec<u64>,
}

thread_local! {
    /// Each thread's [`MeasuredSet`], reused call after call (no allocation once it has grown
    /// to the largest window).
    static MEASURED: std::cell::RefCell<MeasuredSet> = const {
        std::cell::RefCell::new(MeasuredSet {
            items: Vec::new(),
            order: Vec::new(),
        })
    };
}

/// The soft-min distance of a ball centre `c` to a set of triangles, by its sums about the
/// smallest distance `min` (the [module docs](super), "Contact normal"): with the length
/// `e` and the weight `cut` at the window's edge (`exp(-W)`, the window `W e` wide),
/// `d_s = min - e ln(sum)`, `sum = sum_i (w_i - cut)`, `w_i = exp(-(d_i - min) / e)`, over the
/// triangles within the window, and its gradient in `c`, `gradient / sum`,
/// `gradient = sum_i w_i u_i - n cut u_0` (`u_i = (c - p_i) / d_i` the gradient of `d_i`,
/// `u_0` the nearest triangle's, `n` the triangles summed). A triangle enters the sum at the
/// window's edge with the weight 0, so `d_s` is continuous; the second term is the
/// derivative of `cut`'s share, which moves with `min` (`d(min) = u_0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SoftSums {
    pub(super) min: f64,
    pub(super) sum: f64,
    pub(super) gradient: Vector3<f64>,
}

impl SoftSums {
    /// No triangle yet, about the smallest distance `min`.
    fn about(min: f64) -> Self {
        SoftSums {
            min,
            sum: 0.0,
            gradient: Vector3::zeros(),
        }
    }

    /// Adds a triangle at the distance `d` from `centre`, its nearest point `point`, inside
    /// the window whose edge has the weight `cut`.
    fn add(&mut self, centre: &Vector3<f64>, d: f64, point: &Vector3<f64>, length: f64, cut: f64) {
        let w = (-(d - self.min) / length).exp();
        self.sum += w - cut;
        if d > 0.0 {
            self.gradient += (w / d) * (centre - point);
        }
    }

    /// The soft-min distance, m.
    pub(super) fn distance(&self, length: f64) -> f64 {
        self.min - length * self.sum.ln()
    }

    /// The sums over both sets of triangles, about the smaller minimum.
    pub(super) fn merged(&self, other: &SoftSums, length: f64) -> SoftSums {
        let min = self.min.min(other.min);
        let (a, b) = (
            (-(self.min - min) / length).exp(),
            (-(other.min - min) / length).exp(),
        );
        SoftSums {
            min,
            sum: a * self.sum + b * other.sum,
            gradient: a * self.gradient + b * other.gradient,
        }
    }
}

/// A half's search: its nearest point within the distance searched (point, original triangle,
/// distance), the number of leaves searched, and, for the soft-min, its sums about that
/// nearest distance.
pub(super) type HalfSearch = (Option<(Vector3<f64>, u32, f64)>, u16, Option<SoftSums>);

/// A node of a half's tree: its triangles are `tris[range]`; an inner node has two children.
#[derive(Debug, Clone, Copy)]
pub(super) struct Node {
    pub(super) bound: AxisBound,
    pub(super) range: [u32; 2],
    pub(super) children: Option<[u32; 2]>,
}

/// One half of the pocket: its triangles (in the order of the tree's leaves) and their planes
/// (the same order), the tree (root first) and every leaf's box (the nodes' order, none for an
/// inner node: the search uses the leaves' alone), its focal points, and the bound of every
/// node about every focal point (`shells[node * focal.len() + k]`).
#[derive(Debug, Clone, Default)]
pub(super) struct Half {
    pub(super) tris: Vec<Tri>,
    planes: Vec<Plane>,
    pub(super) nodes: Vec<Node>,
    pub(super) boxes: Vec<Option<PatchBox>>,
    pub(super) focal: Vec<Focal>,
    pub(super) shells: Vec<ShellBound>,
    /// The leaf (index into `nodes`) of each triangle (index into `tris`).
    leaf_of: Vec<u32>,
}

impl Half {
    /// The half of `mesh` made of the triangles `members` (mesh indices; `rho[t]` the exact
    /// distance of triangle `t` from `axis`, m; `at_axis[v]` vertex `v` decomposed about it,
    /// [`Axis::decompose`]): its tree, its focal points and every node's bounds; empty for no
    /// members.
    pub(super) fn new(
        mesh: &Mesh,
        axis: &Axis,
        at_axis: &[(f64, Vector3<f64>, f64)],
        mut members: Vec<u32>,
        rho: &[f64],
    ) -> Self {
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
                    at_axis,
                    &members[range[0] as usize..range[1] as usize],
                    rho,
                ),
                range,
                children,
            })
            .collect();
        let boxes = ranges
            .iter()
            .map(|&(range, children)| {
                let leaf = &members[range[0] as usize..range[1] as usize];
                children.is_none().then(|| PatchBox::of(mesh, leaf))
            })
            .collect();
        let (tris, planes) = members.iter().map(|&t| Tri::new(mesh, t as usize)).unzip();
        let mut leaf_of = vec![0; members.len()];
        for (i, node) in nodes.iter().enumerate() {
            if node.children.is_none() {
                leaf_of[node.range[0] as usize..node.range[1] as usize].fill(i as u32);
            }
        }
        let mut half = Self {
            tris,
            planes,
            nodes,
            boxes,
            focal: Vec::new(),
            shells: Vec::new(),
            leaf_of,
        };
        half.find_focal_points(mesh, axis, &members);
        half
    }

    /// The focal points of the half ([`find_focal_points`]), and the shells about them.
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
            let at_focal = ShellBound::vertices_about(mesh, f);
            for (i, node) in self.nodes.iter().enumerate() {
                let tris = &members[node.range[0] as usize..node.range[1] as usize];
                shells[i * k + j] = ShellBound::of(mesh, tris, &r, &at_focal);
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
    pub(super) fn nearest(
        &self,
        axis: &Axis,
        centre: &Vector3<f64>,
        max_dist: f64,
    ) -> (Option<(Vector3<f64>, u32, f64)>, u16) {
        self.nearest_widened(axis, centre, max_dist, 0.0, |_, _, _| {})
    }

    /// As [`Half::nearest`], and the half's triangles that can hold the nearest point from any
    /// centre less than `margin` from `centre` ([`NearSet`]): every triangle closer to
    /// `centre` than `min(distance, max_dist) + 2 margin`. By the triangle inequality the
    /// nearest triangle from a centre `c` with `|c - centre| < margin` is at most
    /// `distance + margin` from `c`, so less than `distance + 2 margin` from `centre`; and
    /// one within `max_dist` of `c` is less than `max_dist + margin` from `centre`. Unknown
    /// when more than [`NEAR_CAPACITY`] triangles are that close.
    pub(super) fn nearest_keeping(
        &self,
        axis: &Axis,
        centre: &Vector3<f64>,
        max_dist: f64,
        margin: f64,
    ) -> (Option<(Vector3<f64>, u32, f64)>, u16, NearSet) {
        let mut kept = [(0u32, 0.0f64); 4 * NEAR_CAPACITY];
        let mut count = 0usize;
        let mut overflow = false;
        let (found, leaves) =
            self.nearest_widened(axis, centre, max_dist, 2.0 * margin, |i, d2, _| {
                if count < kept.len() {
                    kept[count] = (i, d2);
                    count += 1;
                } else {
                    overflow = true;
                }
            });
        let reach = found.map_or(max_dist, |(_, _, d)| d.min(max_dist)) + 2.0 * margin;
        let mut set = NearSet::default();
        if !overflow {
            for &(i, d2) in &kept[..count] {
                if d2 < reach * reach && !set.push(i) {
                    return (found, leaves, NearSet::default());
                }
            }
            set.known = true;
            set.reach = reach;
        }
        (found, leaves, set)
    }

    /// The nearest-point search, passing over every triangle and node at or beyond the best
    /// distance so far plus `widen`, and handing `keep(index in tris, squared distance, nearest
    /// point)` every triangle it measures within that.
    fn nearest_widened(
        &self,
        axis: &Axis,
        centre: &Vector3<f64>,
        max_dist: f64,
        widen: f64,
        mut keep: impl FnMut(u32, f64, &Vector3<f64>),
    ) -> (Option<(Vector3<f64>, u32, f64)>, u16) {
        let mut best = Best::within(max_dist, widen);
        let leaves = self.search_leaves(axis, centre, best.limit2(), |first, tris| {
            for i in first..first + tris.len() as u32 {
                best.measure(self, i, centre, &mut keep);
            }
            best.limit2()
        });
        (best.nearest(centre), leaves)
    }

    /// The point nearest `centre` among the triangles of `set` if closer than `max_dist`, as
    /// [`Half::nearest`] returns it (the same point and triangle when `set` holds the nearest
    /// triangle: ties go to the lower index in both, [`closer`]).
    pub(super) fn nearest_among(
        &self,
        set: &NearSet,
        centre: &Vector3<f64>,
        max_dist: f64,
    ) -> Option<(Vector3<f64>, u32, f64)> {
        let mut best = Best::within(max_dist, 0.0);
        for &i in set.items() {
            best.measure(self, i, centre, &mut |_, _, _| {});
        }
        best.nearest(centre)
    }

    /// The direction of the overlap of a ball of `radius` `r` at `centre` `c` with the half
    /// (not normalised; zero when no triangle's centroid is inside the ball), and the number of
    /// leaves searched: `sum A_i max(r^2 - |c - g_i|^2, 0) (-n_i)` over the half's triangles
    /// `i` (area `A_i`, centroid `g_i`, unit normal `n_i` into the pocket). This is the
    /// resultant direction of an elastic-foundation pressure (proportional to the local
    /// penetration, [`crate::contact::winkler`]) over the wall the ball overlaps, each
    /// triangle's penetration taken at its centroid (`r^2 - d^2 = (r - d)(r + d)`, `2 r` times
    /// the penetration to 0.1 %): continuous in the centre, as each triangle enters at zero
    /// weight (the [module docs](super), "Contact normal"). Every leaf whose bound is within
    /// the radius is searched, by the centroids alone: a ball in a scar it conforms to
    /// overlaps hundreds of triangles, whose nearest points the search does not need.
    pub(super) fn overlap(
        &self,
        axis: &Axis,
        centre: &Vector3<f64>,
        radius: f64,
    ) -> (Vector3<f64>, u16) {
        let mut sum = Vector3::zeros();
        let r2 = radius * radius;
        let leaves = self.search_leaves(axis, centre, r2, |_, tris| {
            for tri in tris {
                let weight = r2 - (centre - tri.centroid).norm_squared();
                if weight > 0.0 {
                    sum -= weight * tri.area * tri.normal;
                }
            }
            r2
        });
        (sum, leaves)
    }

    /// As [`Half::nearest`] (out to `max_dist`), and the half's soft-min sums about the
    /// nearest distance found, in one descent: the search widened by `window` measures every
    /// triangle within the nearest distance plus `window` (and some beyond), and those within
    /// it are summed in the order of their indices ([`soft_sums`]): a canonical order, so that
    /// [`Half::nearest_soft_among`], answering from kept leaves, gives the same bits.
    pub(super) fn nearest_soft(
        &self,
        axis: &Axis,
        centre: &Vector3<f64>,
        max_dist: f64,
        length: f64,
        window: f64,
    ) -> HalfSearch {
        self.nearest_soft_keeping(axis, centre, max_dist, length, window, 0.0)
            .0
    }

    /// As [`Half::nearest_soft`], the same result, and the leaves that hold every triangle
    /// the soft-min search sums from any centre less than `margin` from `centre`
    /// ([`LeafSet`]): those with a triangle closer to `centre` than `min(distance, max_dist)
    /// + window + 2 margin`. By the triangle inequality, from a centre `c` with `|c - centre|
    /// < margin` the nearest distance is at most `distance + margin`, so a triangle within it
    /// plus `window` of `c` is less than `distance + window + 2 margin` from `centre` (and one
    /// within `max_dist` of `c` less than `max_dist + margin`). The descent is widened by
    /// `window + 2 margin` to measure them. Unknown when more than [`LEAF_CAPACITY`] leaves
    /// hold them.
    pub(super) fn nearest_soft_keeping(
        &self,
        axis: &Axis,
        centre: &Vector3<f64>,
        max_dist: f64,
        length: f64,
        window: f64,
        margin: f64,
    ) -> (HalfSearch, LeafSet) {
        MEASURED.with_borrow_mut(|measured| {
            measured.items.clear();
            let widen = window + 2.0 * margin;
            let (found, leaves) =
                self.nearest_widened(axis, centre, max_dist, widen, |i, d2, p| {
                    measured.items.push((i, d2, *p))
                });
            let sums =
                found.map(|(_, _, nearest)| soft_sums(measured, centre, nearest, length, window));
            // Leaf by leaf, in the descent's order: each leaf's triangles one after another.
            let hold = found.map_or(max_dist, |(_, _, d)| d.min(max_dist)) + widen;
            let mut set = LeafSet::default();
            set.known = true;
            set.reach = hold;
            for &(i, _, _) in measured.items.iter().filter(|m| m.1 < hold * hold) {
                let leaf = self.leaf_of[i as usize];
                if set.items().last() != Some(&leaf) && !set.push(leaf) {
                    set = LeafSet::default();
                    break;
                }
            }
            ((found, leaves, sums), set)
        })
    }

    /// As [`Half::nearest_soft`] from the triangles of the leaves `set` alone: the same
    /// result when `set` holds every triangle that search sums ([`Half::nearest_soft_keeping`]
    /// for a centre less than its margin away), as the same triangles are measured the same
    /// way, the nearest by the same rule ([`closer`]) and the window's summed in the same
    /// order.
    pub(super) fn nearest_soft_among(
        &self,
        set: &LeafSet,
        centre: &Vector3<f64>,
        max_dist: f64,
        length: f64,
        window: f64,
    ) -> HalfSearch {
        MEASURED.with_borrow_mut(|measured| {
            measured.items.clear();
            let mut best = Best::within(max_dist, window);
            let mut keep = |i, d2, p: &Vector3<f64>| measured.items.push((i, d2, *p));
            for &leaf in set.items() {
                let [first, end] = self.nodes[leaf as usize].range;
                for i in first..end {
                    best.measure(self, i, centre, &mut keep);
                }
            }
            let found = best.nearest(centre);
            let sums =
                found.map(|(_, _, nearest)| soft_sums(measured, centre, nearest, length, window));
            (found, set.items().len() as u16, sums)
        })
    }

    /// Descend the tree from `centre`, nearer child first, and search every leaf whose lower
    /// bound (squared distance) is below the limit, at first `limit2`: `search(index of its
    /// first triangle in tris, its triangles)` returns the limit from then on (no larger).
    /// Returns the number of leaves searched.
    fn search_leaves(
        &self,
        axis: &Axis,
        centre: &Vector3<f64>,
        limit2: f64,
        mut search: impl FnMut(u32, &[Tri]) -> f64,
    ) -> u16 {
        if self.nodes.is_empty() {
            return 0;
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
        // tighter near a scar) and the axis bound's (only if the shell's is below the limit),
        // and for a leaf its box's (only if those are below the limit).
        let bound = |node: u32, limit2: f64| -> f64 {
            let axis_bound = || {
                self.nodes[node as usize]
                    .bound
                    .lower_bound_squared(s, &dir, t)
            };
            let lb = match focal {
                Some((k, f_dir, e)) => {
                    let lb =
                        self.shells[node as usize * k_count + k].lower_bound_squared(&f_dir, e);
                    if lb < limit2 {
                        lb.max(axis_bound())
                    } else {
                        lb
                    }
                }
                None => axis_bound(),
            };
            match &self.boxes[node as usize] {
                Some(leaf_box) if lb < limit2 => lb.max(leaf_box.lower_bound_squared(centre)),
                _ => lb,
            }
        };
        let mut limit2 = limit2;
        let mut leaves = 0u16;
        // Nodes to search, with their bounds: at most one deferred sibling per level.
        let mut stack = [(0u32, 0.0f64); STACK];
        let mut top = 0;
        let lb = bound(0, limit2);
        if lb < limit2 {
            stack[0] = (0, lb);
            top = 1;
        }
        while top > 0 {
            top -= 1;
            let (i, lb) = stack[top];
            if lb >= limit2 {
                continue;
            }
            let node = &self.nodes[i as usize];
            match node.children {
                Some([l, r]) => {
                    let (bl, br) = (bound(l, limit2), bound(r, limit2));
                    // The nearer child on top.
                    let (near, far) = if bl <= br {
                        ((l, bl), (r, br))
                    } else {
                        ((r, br), (l, bl))
                    };
                    for c in [far, near] {
                        if c.1 < limit2 {
                            stack[top] = c;
                            top += 1;
                        }
                    }
                }
                None => {
                    leaves = leaves.saturating_add(1);
                    let tris = &self.tris[node.range[0] as usize..node.range[1] as usize];
                    limit2 = search(node.range[0], tris).min(limit2);
                }
            }
        }
        leaves
    }
}

/// Whether a point at squared distance `d2` on triangle `t` beats the best so far (`best2`,
/// `found`): nearer, or as near on a triangle of lower index. Two triangles that share the
/// nearest point (an edge or a vertex of a worn mesh, often) are so told apart the same way in
/// whatever order they are searched: the tree and the kept triangles
/// ([`Half::nearest_among`]) report the same one.
fn closer(d2: f64, t: u32, best2: f64, found: &Option<(Vector3<f64>, u32)>) -> bool {
    d2 < best2 || (d2 == best2 && found.is_some_and(|(_, best)| t < best))
}

/// A nearest-point search's state: the best squared distance so far (at first `max_dist`
/// squared) and its point and original triangle; triangles are measured out to the best
/// distance plus `widen`.
struct Best {
    best2: f64,
    found: Option<(Vector3<f64>, u32)>,
    widen: f64,
}

impl Best {
    fn within(max_dist: f64, widen: f64) -> Self {
        Best {
            best2: max_dist * max_dist,
            found: None,
            widen,
        }
    }

    /// The squared distance out to which triangles are measured.
    fn limit2(&self) -> f64 {
        if self.widen > 0.0 {
            let d = self.best2.sqrt() + self.widen;
            d * d
        } else {
            self.best2
        }
    }

    /// Measures triangle `i` of `half` (its plane's height first, then its nearest point),
    /// hands it to `keep(i, squared distance, point)` if within the limit, and keeps it if
    /// [`closer`] than the best.
    fn measure(
        &mut self,
        half: &Half,
        i: u32,
        centre: &Vector3<f64>,
        keep: &mut impl FnMut(u32, f64, &Vector3<f64>),
    ) {
        let height = half.planes[i as usize].height(centre);
        let limit2 = self.limit2();
        // Strictly: a triangle as near as the best may share its point ([`closer`]).
        if height * height > limit2 {
            return;
        }
        let tri = &half.tris[i as usize];
        // (A triangle surely beyond the limit is neither kept nor closer than the best.)
        let Some(point) = tri.nearest_within(centre, height, limit2) else {
            return;
        };
        let d2 = (centre - point).norm_squared();
        if d2 < limit2 {
            keep(i, d2, &point);
        }
        if closer(d2, tri.original, self.best2, &self.found) {
            self.best2 = d2;
            self.found = Some((point, tri.original));
        }
    }

    /// The nearest point found: (point, original triangle, distance).
    fn nearest(&self, centre: &Vector3<f64>) -> Option<(Vector3<f64>, u32, f64)> {
        self.found
            .map(|(point, t)| (point, t, (point - centre).norm()))
    }
}

/// The soft-min sums ([`SoftSums`], the [module docs](super), "Contact normal") about the
/// nearest distance `nearest` from `centre`: over every triangle `i` of `measured` closer than
/// `nearest + window`, in the order of their indices, its distance `d_i`, nearest point `p_i`,
/// the weight `w_i = exp(-(d_i - nearest) / length)` less the window edge's,
/// `cut = exp(-window / length)`, summed, and `w_i (centre - p_i) / d_i` (the gradient of
/// `d_i`), summed, less `n cut` times the nearest triangle's (the first in index order of the
/// nearest).
fn soft_sums(
    measured: &mut MeasuredSet,
    centre: &Vector3<f64>,
    nearest: f64,
    length: f64,
    window: f64,
) -> SoftSums {
    let reach = nearest + window;
    let MeasuredSet { items, order } = measured;
    order.clear();
    for (k, m) in items.iter().enumerate() {
        if m.1 < reach * reach {
            order.push(u64::from(m.0) << 32 | k as u64);
        }
    }
    order.sort_unstable();
    let cut = (-window / length).exp();
    let mut sums = SoftSums::about(nearest);
    let mut first: Option<(f64, &Vector3<f64>)> = None;
    for &key in order.iter() {
        let (_, d2, point) = &items[key as u32 as usize];
        let d = d2.sqrt();
        sums.add(centre, d, point, length, cut);
        if first.is_none_or(|(d0, _)| d < d0) {
            first = Some((d, point));
        }
    }
    if let Some((d0, p0)) = first.filter(|&(d0, _)| d0 > 0.0) {
        sums.gradient -= (order.len() as f64 * cut / d0) * (centre - p0);
    }
    sums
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

#[cfg(test)]
mod tests {
    use super::super::distance::point_triangle_distance;
    use super::super::test_pockets::*;
    use super::super::{PocketAxis, PocketQuery};
    use crate::geometry::generate::{cylindrical_pocket, spherical_pocket};
    use crate::geometry::mesh::Mesh;
    use crate::scenario::PocketShape;
    use nalgebra::Vector3;

    /// The distance from `c` to half `h` (0 leading, 1 trailing) of `mesh`, by the exact
    /// point-triangle distance to every triangle of the half, m.
    fn exhaustive_distance(mesh: &Mesh, h: usize, c: &Vector3<f64>) -> f64 {
        (0..mesh.triangles.len())
            .filter(|&t| (mesh.centroid(t).y > 0.0) == (h == 0))
            .map(|t| point_triangle_distance(c, &mesh.corners(t)))
            .fold(f64::INFINITY, f64::min)
    }

    /// The overlap direction of a ball of radius `r` at `c` with half `h` of `mesh` by every
    /// triangle of the half: `sum A_i max(r^2 - |c - g_i|^2, 0) (-n_i)`.
    fn exhaustive_overlap(mesh: &Mesh, h: usize, c: &Vector3<f64>, r: f64) -> Vector3<f64> {
        (0..mesh.triangles.len())
            .filter(|&t| (mesh.centroid(t).y > 0.0) == (h == 0))
            .map(|t| {
                let w = (r * r - (c - mesh.centroid(t)).norm_squared()).max(0.0);
                -w * mesh.area_of(t) * mesh.normal(t)
            })
            .sum()
    }

    /// The patched search returns the same nearest point as an exhaustive search of each half
    /// (exact point-triangle distances over every triangle), on worn-like meshes: the vertices
    /// of the reference pockets moved radially by up to +-20 um at random; the scarred pocket
    /// ([`scarred_pocket`]), whose conforming scar puts a ball in it at nearly the same
    /// distance from hundreds of triangles; and the less ideal scars ([`imperfect_scar`]: noisy
    /// by +-1 um, a groove swept +-20 um). 4000 ball centres per mesh, up to 0.3 mm off the
    /// axis (the scarred pockets: half of them pressed into the scar, +-20 um about its
    /// surface); distances agree to 1e-15 m, and both find nothing when nothing is within the
    /// ball radius. The overlap direction equals the sum over every triangle of the half to
    /// 1e-9 of its size (the sums' order differs).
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
                    let exhaustive = exhaustive_distance(&mesh, h, &c);
                    let (nearest, projections) = q.nearest_in_half(h, &c, RB);
                    searched += projections as u64;
                    let (overlap, _) = q.halves[h].overlap(&q.axis, &c, RB);
                    let expected = exhaustive_overlap(&mesh, h, &c, RB);
                    assert!(
                        (overlap - expected).norm() <= 1e-9 * expected.norm(),
                        "{shape:?} {c:?} half {h}: overlap {overlap:?} vs {expected:?}"
                    );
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

    /// The kept triangles hold what the tree would find from any centre within the margin: on
    /// the new, scarred, noisy and grooved pockets, from 500 centres each (half of them
    /// pressed into the scar), both halves, margin 1 um, each compared at 20 centres less than
    /// the margin away: the nearest among the kept triangles equals the tree's bit for bit
    /// (point, triangle, distance; a tie, two triangles sharing the point, to the lower index
    /// in both). They must be known (within [`NEAR_CAPACITY`]) for every half in contact in
    /// the new pocket and two in three in the scars, where a ball pressed in is within the
    /// margin of more triangles for some centres (measured 71 to 74 %; the tree's focal
    /// bounds serve those).
    #[test]
    fn kept_triangles_answer_as_the_tree_does() {
        let mut rng = Lcg(777);
        let margin = 1e-6;
        for scar in [
            None,
            Some((0.0, 0.0)),
            Some((0.0, 1e-6)),
            Some((20e-6, 0.0)),
        ] {
            let mesh = match scar {
                None => cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap(),
                Some((0.0, 0.0)) => scarred_pocket(),
                Some((sweep, noise)) => imperfect_scar(sweep, noise, &mut rng),
            };
            let q =
                PocketQuery::new(&mesh, PocketAxis::for_shape(PocketShape::Cylindrical)).unwrap();
            let (mut touching, mut known) = (0, 0);
            for i in 0..500 {
                let c0 = random_centre(&mut rng, PocketShape::Cylindrical, i % 2 == 0);
                for h in 0..2 {
                    let half = &q.halves[h];
                    let (found, _, near) = half.nearest_keeping(&q.axis, &c0, RB, margin);
                    if found.is_some_and(|(_, _, d)| d < RB) {
                        touching += 1;
                        known += usize::from(near.is_known());
                    }
                    if !near.is_known() {
                        continue;
                    }
                    for _ in 0..20 {
                        let d = Vector3::new(rng.uniform(), rng.uniform(), rng.uniform())
                            - Vector3::repeat(0.5);
                        let c = c0 + d.normalize() * 0.99 * margin * rng.uniform();
                        let tree = half.nearest(&q.axis, &c, RB).0;
                        let among = half.nearest_among(&near, &c, RB);
                        assert_eq!(tree, among, "{scar:?} {c0:?} half {h}");
                    }
                }
            }
            println!(
                "scar {scar:?}: kept triangles known for {known} of {touching} touching halves"
            );
            let share = if scar.is_none() { 1.0 } else { 2.0 / 3.0 };
            assert!(
                touching > 100 && known as f64 >= share * touching as f64,
                "{known} of {touching}"
            );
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
                let exhaustive = exhaustive_distance(&mesh, h, &c);
                let (nearest, _) = q.nearest_in_half(h, &c, RB);
                match nearest {
                    Some((_, _, d)) => assert!((d - exhaustive).abs() < 1e-15, "{d} {exhaustive}"),
                    None => assert!(exhaustive >= RB),
                }
            }
        }
    }
}

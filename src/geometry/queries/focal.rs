//! A half's focal points: the centres of its wear scars that conform to a ball, where the
//! ball's centre stood while it wore them. About each, every node of the half's tree keeps a
//! shell bound ([`super::bounds::ShellBound`]), tight for a ball pressed into the scar (the
//! [module docs](super), "About a focal point").

use super::distance::Axis;
use crate::geometry::mesh::Mesh;
use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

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

/// A focal point of a half: where a ball centre stood while wearing a scar.
#[derive(Debug, Clone, Copy)]
pub(super) struct Focal {
    /// The centre of the sphere fitted to the scar, pocket frame, m.
    pub(super) point: Vector3<f64>,
    /// Ball centres nearer than this use its bounds, m.
    pub(super) reach: f64,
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
pub(super) fn find_focal_points(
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

#[cfg(test)]
mod tests {
    use super::super::test_pockets::*;
    use super::super::{PocketAxis, PocketQuery};
    use crate::geometry::generate::cylindrical_pocket;
    use crate::scenario::PocketShape;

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
}

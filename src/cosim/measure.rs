//! What the worn geometry measures: pocket clearances, the land clearance, the thinnest wall.
//!
//! **Pocket clearance** (diametral, circumferential, the one the ball drives and brakes the
//! cage through): the pocket's width along its circumferential axis `v`, measured by rays from
//! the pocket axis along `+v` and `-v` at several heights `w` across the ball's band, less the
//! ball diameter; the largest over the heights (where the ball has worn its way furthest).
//! **Land clearance** (diametral, at rest): twice the mean distance of the guide faces inside
//! the land's axial stretches from the cage axis, less the land diameter
//! ([`crate::geometry::land_faces::land_clearance`]).

use crate::geometry::mesh::Mesh;
use nalgebra::Vector3;

/// Distance along the ray `origin + t direction` (unit) to the nearest of the triangles
/// `candidates` of `mesh`, by the Moller-Trumbore intersection; `None` when the ray misses.
pub fn ray_distance(
    mesh: &Mesh,
    candidates: impl IntoIterator<Item = usize>,
    origin: Vector3<f64>,
    direction: Vector3<f64>,
) -> Option<f64> {
    let mut best: Option<f64> = None;
    for t in candidates {
        let [a, b, c] = mesh.triangles[t].map(|i| Vector3::from(mesh.vertices[i as usize]));
        let (e1, e2) = (b - a, c - a);
        let p = direction.cross(&e2);
        let det = e1.dot(&p);
        if det.abs() < 1e-30 {
            continue;
        }
        let s = origin - a;
        let u = s.dot(&p) / det;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let q = s.cross(&e1);
        let v = direction.dot(&q) / det;
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        let distance = e2.dot(&q) / det;
        if distance > 0.0 && best.is_none_or(|b| distance < b) {
            best = Some(distance);
        }
    }
    best
}

/// A triangle farther than this from a ray's plane on one side is not tried, m: far beyond the
/// rounding of the intersection test (1e-19 m at a pocket's size), so the result is the test of
/// every triangle.
const RAY_PLANE_MARGIN: f64 = 1e-9;

/// Circumferential diametral clearance of a pocket mesh (pocket frame) for a ball of
/// `ball_diameter`, the largest over `heights` (values of `w`, m). The rays along `+-v` at a
/// height `w` lie in the plane `w = const`, so only the triangles whose `w` extent reaches it
/// (within [`RAY_PLANE_MARGIN`]) are tried: a sixteenth of a 16-row pocket's.
pub fn pocket_clearance(mesh: &Mesh, ball_diameter: f64, heights: &[f64]) -> Option<f64> {
    let extents: Vec<[f64; 2]> = mesh
        .triangles
        .iter()
        .map(|t| {
            let w = t.map(|i| mesh.vertices[i as usize][2]);
            [w[0].min(w[1]).min(w[2]), w[0].max(w[1]).max(w[2])]
        })
        .collect();
    let mut widest: Option<f64> = None;
    for &w in heights {
        let crossing: Vec<usize> = (0..extents.len())
            .filter(|&t| {
                let [lo, hi] = extents[t];
                lo <= w + RAY_PLANE_MARGIN && hi >= w - RAY_PLANE_MARGIN
            })
            .collect();
        let origin = Vector3::new(0.0, 0.0, w);
        let (Some(ahead), Some(behind)) = (
            ray_distance(mesh, crossing.iter().copied(), origin, Vector3::y()),
            ray_distance(mesh, crossing.iter().copied(), origin, -Vector3::y()),
        ) else {
            continue;
        };
        let width = ahead + behind;
        widest = Some(widest.map_or(width, |b: f64| b.max(width)));
    }
    widest.map(|w| w - ball_diameter)
}

/// The thinnest cage wall left, m: each web between neighbouring pockets at the cage bore (its
/// width as made, `2 r_bore sin(pi/Z)` less the pocket diameter, less the deepest wear on the
/// leading wall of one pocket and on the trailing wall of the next) and the radial wall under
/// the guiding surface (the wall thickness less the deepest land wear).
pub fn thinnest_wall(
    model: &crate::model::Model,
    pockets: &[Mesh],
    pocket_depths: &[Vec<f64>],
    land_depths: &[f64],
) -> f64 {
    let c = &model.cage;
    let z = pockets.len().max(1);
    let web = c.inside_diameter * (std::f64::consts::PI / z as f64).sin()
        - c.pocket_diameter(model.balls.diameter);
    let deepest = |j: usize, leading: bool| {
        pockets[j]
            .vertices
            .iter()
            .zip(&pocket_depths[j])
            .filter(|(v, _)| (v[1] > 0.0) == leading)
            .map(|(_, h)| *h)
            .fold(0.0, f64::max)
    };
    let webs = (0..z)
        .map(|j| web - deepest(j, true) - deepest((j + 1) % z, false))
        .fold(f64::INFINITY, f64::min);
    let radial = 0.5 * (c.outside_diameter - c.inside_diameter)
        - land_depths.iter().cloned().fold(0.0, f64::max);
    webs.min(radial)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::generate;

    /// A cylindrical pocket of radius R gives the clearance `2 R cos(pi/N)`-ish less the ball:
    /// the rays along +-v hit the facets (the vertices lie on the circle, a ray along v at
    /// azimuth 90 deg meets a vertex column when N is a multiple of 4). 1e-12 m.
    #[test]
    fn new_pocket_clearance_is_the_design_clearance() {
        let (r, d) = (4.03125e-3, 7.8125e-3);
        let mesh = generate::cylindrical_pocket(r, -1.4e-3, 1.6e-3, [96, 16]).unwrap();
        let c = pocket_clearance(&mesh, d, &[-1e-3, 0.0, 1e-3]).unwrap();
        assert!((c - (2.0 * r - d)).abs() < 1e-12, "{c}");
    }

    /// The reference cage as made: the webs at the bore are `40 sin(15 deg) - 8.0625` mm
    /// = 2.2903 mm, thinner than the 3 mm radial wall; wear on facing walls of neighbouring
    /// pockets thins the web by their sum. 1e-12 m.
    #[test]
    fn thinnest_wall_of_the_reference_cage() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/reference.toml");
        let model = crate::model::Model::from_loaded(&crate::scenario::load(&path, &[]).unwrap());
        let surfaces = crate::geometry::at_speed::CageSurfaces::as_made(&model).unwrap();
        let mut depths: Vec<Vec<f64>> = surfaces
            .pockets
            .iter()
            .map(|m| vec![0.0; m.vertices.len()])
            .collect();
        let land = vec![0.0; surfaces.guide.vertices.len()];
        let web = 40e-3 * (std::f64::consts::PI / 12.0).sin() - 8.0625e-3;
        let wall = thinnest_wall(&model, &surfaces.pockets, &depths, &land);
        assert!((wall - web).abs() < 1e-12, "{wall} vs {web}");
        // 0.1 mm on pocket 3's leading wall, 0.05 mm on pocket 4's trailing wall.
        for (h, v) in depths[3].iter_mut().zip(&surfaces.pockets[3].vertices) {
            if v[1] > 0.0 {
                *h = 0.1e-3;
            }
        }
        for (h, v) in depths[4].iter_mut().zip(&surfaces.pockets[4].vertices) {
            if v[1] <= 0.0 {
                *h = 0.05e-3;
            }
        }
        let wall = thinnest_wall(&model, &surfaces.pockets, &depths, &land);
        assert!((wall - (web - 0.15e-3)).abs() < 1e-12, "{wall}");
    }
}

//! The guiding surface's faces as the land contact searches them
//! ([`crate::interfaces::cage_land`]): each face's centroid and area in the cage frame, the
//! faces grouped by the azimuth of their centroid about the cage axis, and how far from the
//! axis and along it the centroids reach, for the contact's broad phase.

use super::azimuth::Sectors;
use super::mesh::Mesh;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// The cage's guiding surface, face by face, cage frame.
#[derive(Debug, Clone)]
pub struct GuideFaces {
    /// Face centroids, m.
    pub centroids: Vec<Vector3<f64>>,
    /// Face areas, m^2.
    pub areas: Vec<f64>,
    /// The faces that may touch, by the azimuth of their centroid from +y about +x.
    sectors: Sectors,
    /// Smallest and largest distance of any face centroid from the cage axis, m.
    pub radius_range: [f64; 2],
    /// Largest distance of any face centroid from the cage's mid-plane x = 0, m.
    pub half_width: f64,
}

impl GuideFaces {
    /// The faces of the mesh `triangles` on `vertices` (cage frame, m), searched in
    /// `sector_count` azimuth sectors (at least 1); only those whose centroid `may_touch`
    /// accepts (cage frame) enter the sectors, so faces that never meet the land (beyond its
    /// axial stretches however the cage moves) cost nothing.
    pub fn new(
        vertices: &[[f64; 3]],
        triangles: &[[u32; 3]],
        sector_count: usize,
        may_touch: impl Fn(&Vector3<f64>) -> bool,
    ) -> Self {
        let mut centroids = Vec::with_capacity(triangles.len());
        let mut areas = Vec::with_capacity(triangles.len());
        let mut sectors = Sectors::new(sector_count);
        let mut radius_range = [f64::INFINITY, 0.0f64];
        for (i, t) in triangles.iter().enumerate() {
            let [a, b, c] = t.map(|k| Vector3::from(vertices[k as usize]));
            let centroid = (a + b + c) / 3.0;
            areas.push(0.5 * (b - a).cross(&(c - a)).norm());
            let radius = centroid.y.hypot(centroid.z);
            radius_range = [radius_range[0].min(radius), radius_range[1].max(radius)];
            if may_touch(&centroid) {
                sectors.insert(i as u32, centroid.y, centroid.z);
            }
            centroids.push(centroid);
        }
        let half_width = centroids.iter().map(|c| c.x.abs()).fold(0.0, f64::max);
        Self {
            centroids,
            areas,
            sectors,
            radius_range,
            half_width,
        }
    }

    pub fn len(&self) -> usize {
        self.centroids.len()
    }

    pub fn is_empty(&self) -> bool {
        self.centroids.is_empty()
    }

    /// The faces (indices) that can touch on an arc of `half_angle` (rad) either side of the
    /// azimuth of `direction` (cage frame; its azimuth from +y about +x), or of the azimuth
    /// opposite it if `opposite`: those of the sectors within `half_angle`, widened by
    /// `4 pi / n` (`n` sectors: two either side, for the cage's tilt and the faceting), at most
    /// half a turn and a sector either side (so an arc capped there visits up to three
    /// sectors twice). Sector by sector from one end of the arc to the other, each sector's
    /// faces in a slice (a plain loop over each is cheaper than one iterator over all).
    pub fn near(
        &self,
        direction: &Vector3<f64>,
        opposite: bool,
        half_angle: f64,
    ) -> impl Iterator<Item = &[u32]> + Clone + '_ {
        let sectors = &self.sectors;
        let count = sectors.count() as i64;
        let centre = sectors.of(direction.y, direction.z) as i64;
        let middle = centre + if opposite { count / 2 } else { 0 };
        let span = sectors
            .spanned(half_angle + 4.0 * PI / count as f64)
            .min(count / 2 + 1);
        sectors.runs_around(middle, span, span)
    }
}

/// Diametral clearance between the guide faces inside `stretches` (axial ranges, cage frame)
/// and a land of `land_diameter`, at rest: twice their area-weighted mean distance from the
/// axis less the land diameter (inner land); the land diameter less twice the mean distance
/// (outer land). The wear co-simulation measures its worn guide so every epoch, and the fast
/// loop's setup the guide it is given, against the designed guide measured alike (the
/// faceting's bias cancels at equal segments).
pub fn land_clearance(
    guide: &Mesh,
    stretches: &[[f64; 2]; 2],
    land_diameter: f64,
    inner: bool,
) -> f64 {
    let (mut sum, mut area) = (0.0, 0.0);
    for i in 0..guide.triangles.len() {
        let c = guide.centroid(i);
        if stretches.iter().any(|[x0, x1]| c.x >= *x0 && c.x <= *x1) {
            let a = guide.area_of(i);
            sum += a * c.y.hypot(c.z);
            area += a;
        }
    }
    let mean_radius = if area > 0.0 { sum / area } else { f64::NAN };
    if inner {
        2.0 * mean_radius - land_diameter
    } else {
        land_diameter - 2.0 * mean_radius
    }
}

//! Where the wear goes: a worn-depth map per face of every pocket mesh and of the guiding
//! surface, the local form `dh/dt = K p v / H` of the interface's law.
//!
//! After every accepted integration step the worn volume the step added at each pocket and at
//! the land (the exact integrals the integrator accumulates, [`crate::dynamics::state::Wear`])
//! is laid onto the faces the contact touches at the end of the step, in proportion to the
//! local severity there:
//! - a pocket contact spreads its volume over the faces whose centroids lie inside its Hertz
//!   ellipse (semi-axes from its load; the major axis across the pocket's axis, where the
//!   ball and wall conform), weighted by the Hertz pressure at the centroid times the face
//!   area; when the ellipse is smaller than a face, onto the face it touches;
//! - the land spreads its volume over its touching faces, weighted by pressure times sliding
//!   speed times area (the local Archard severity).
//! So the map's integral, `sum depth_i A_i`, equals the worn volume of its interface exactly, for
//! any wear law. A step whose volume arrives when the contact has just ended is laid where the
//! last contact of that interface was; one before the interface's first contact a step end
//! saw, with that first contact's step (a volume no later step places stays off the map).

use crate::dynamics::observe::{Sink, StepEvent};
use crate::dynamics::state::Wear;
use crate::geometry::azimuth::Sectors;
use crate::geometry::mesh::Mesh;
use crate::interfaces::ball_pocket::{PocketOutput, Spot};
use nalgebra::Vector3;
use serde::Serialize;

/// Worn depth per face, m, accumulated over `time` seconds.
#[derive(Debug, Clone, Serialize)]
pub struct WearMap {
    /// Averaging time, s.
    pub time: f64,
    /// `pockets[j][i]`: face `i` of pocket `j`'s mesh.
    pub pockets: Vec<Vec<f64>>,
    /// Per face of the guiding surface.
    pub land: Vec<f64>,
}

impl WearMap {
    /// `sum depth_i A_i`, m^3, of pocket `j` (its areas `areas`).
    pub fn volume(depths: &[f64], areas: &[f64]) -> f64 {
        depths.iter().zip(areas).map(|(h, a)| h * a).sum()
    }
}

/// Accumulates the maps after `transient_end` (s).
#[derive(Debug, Clone)]
pub struct WearMapSink {
    transient_end: f64,
    /// Per pocket: face centroids and areas (pocket frame, at speed), and the faces by the
    /// angle of their centroid about the pocket axis (`POCKET_SECTORS` sectors from +u about
    /// w), so a contact's ellipse is laid over its neighbourhood only.
    pocket_centroids: Vec<Vec<Vector3<f64>>>,
    pub pocket_areas: Vec<Vec<f64>>,
    pocket_sectors: Vec<Sectors>,
    pub land_areas: Vec<f64>,
    /// Pocket contact ellipse semi-axes at 1 N, m (across, along the pocket axis).
    semi_axes_at_1n: [f64; 2],
    /// Pocket axis direction, pocket frame (w for a generated pocket).
    axis: Vector3<f64>,
    last_wear: Option<Wear>,
    last_spots: Vec<[Spot; 2]>,
    last_spot_count: Vec<u8>,
    last_land_faces: Vec<(u32, f64, f64)>,
    /// Worn volume of the steps that ended before the pocket's first contact spot (or the
    /// land's first touching face) was seen, m^3: laid with the next step that has one
    /// ([`WearMapSink::spread_pocket`]).
    unplaced_pockets: Vec<f64>,
    unplaced_land: f64,
    /// Scratch: the faces a spot's ellipse covers, with their weights.
    covered: Vec<(u32, f64)>,
    map: WearMap,
}

impl WearMapSink {
    /// `pocket_meshes` in their pocket frames, `guide_mesh` in the cage frame, both at speed, as
    /// the contacts see them.
    pub fn new(
        pocket_meshes: &[Mesh],
        guide_mesh: &Mesh,
        semi_axes_at_1n: [f64; 2],
        transient_end: f64,
    ) -> Self {
        let pockets = pocket_meshes.len();
        let pocket_centroids: Vec<Vec<Vector3<f64>>> = pocket_meshes
            .iter()
            .map(|m| (0..m.triangles.len()).map(|i| m.centroid(i)).collect())
            .collect();
        let pocket_sectors = pocket_centroids
            .iter()
            .map(|centroids| {
                let mut sectors = Sectors::new(POCKET_SECTORS);
                for (i, c) in centroids.iter().enumerate() {
                    sectors.insert(i as u32, c.x, c.y);
                }
                sectors
            })
            .collect();
        Self {
            transient_end,
            pocket_sectors,
            pocket_areas: pocket_meshes
                .iter()
                .map(|m| (0..m.triangles.len()).map(|i| m.area_of(i)).collect())
                .collect(),
            pocket_centroids,
            land_areas: (0..guide_mesh.triangles.len())
                .map(|i| guide_mesh.area_of(i))
                .collect(),
            semi_axes_at_1n,
            axis: Vector3::z(),
            last_wear: None,
            last_spots: vec![[Spot::default(); 2]; pockets],
            last_spot_count: vec![0; pockets],
            last_land_faces: Vec::new(),
            unplaced_pockets: vec![0.0; pockets],
            unplaced_land: 0.0,
            covered: Vec::new(),
            map: WearMap {
                time: 0.0,
                pockets: pocket_meshes
                    .iter()
                    .map(|m| vec![0.0; m.triangles.len()])
                    .collect(),
                land: vec![0.0; guide_mesh.triangles.len()],
            },
        }
    }

    pub fn map(&self) -> &WearMap {
        &self.map
    }

    /// Lay `volume` onto pocket `j` around its contact spots. A step's volume may be negative:
    /// the methods weigh some stages negatively (ROS34PW2's `b2 = -1.22`, DOPRI5's
    /// `b5 = -2187/6784`), so a contact those stages see more of than the others wears less
    /// than nothing over the step, which the steps beside it make up for. Laid with its sign,
    /// the map sums to the integral the rates are (`tests/wear_reference.rs`); dropped, it
    /// summed to more (0.2 % of a lightly worn pocket over 10 fast-path revolutions). A face
    /// reached only by such steps can end slightly negative (removal then moves its vertices
    /// out by that much; the depth criteria read the largest depth).
    ///
    /// A step's volume is laid at the spots of the last step that ended in contact. Before the
    /// pocket's first such step there are none: a ball that touched and left its wall between
    /// two step ends (a graze shorter than a step) wore it where no step end saw. That volume
    /// is held and laid with the first step that has spots (measured: 0.19 % of a pocket's
    /// volume over 10 revolutions, dropped before). Only a volume no later step of the run
    /// places (a pocket grazed between step ends alone) stays off the map.
    fn spread_pocket(&mut self, j: usize, volume: f64) {
        let spots = self.last_spots[j];
        let spots = &spots[..self.last_spot_count[j] as usize];
        let total_load: f64 = spots.iter().map(|s| s.load).sum();
        let Some(volume) = place_or_hold(
            &mut self.unplaced_pockets[j],
            !spots.is_empty() && total_load > 0.0,
            volume,
        ) else {
            return;
        };
        for spot in spots {
            let share = volume * spot.load / total_load;
            let centre = Vector3::from(spot.point);
            let normal = Vector3::from(spot.normal);
            // Major axis across the pocket axis, minor along it (in the wall's tangent plane).
            let along = (self.axis - self.axis.dot(&normal) * normal)
                .try_normalize(1e-12)
                .unwrap_or_else(Vector3::x);
            let across = normal.cross(&along);
            let cube_root = spot.load.cbrt();
            let (a, b) = (
                self.semi_axes_at_1n[0] * cube_root,
                self.semi_axes_at_1n[1] * cube_root,
            );
            let weight = |c: &Vector3<f64>| {
                let d = c - centre;
                let (x, y) = (d.dot(&across) / a, d.dot(&along) / b);
                let r2 = x * x + y * y;
                if r2 < 1.0 && d.dot(&normal).abs() < a.max(b) {
                    (1.0 - r2).sqrt()
                } else {
                    0.0
                }
            };
            // The sectors the ellipse can reach: its larger semi-axis over its distance from
            // the axis, and one sector more for the faces' size.
            let radius = centre.x.hypot(centre.y).max(1e-9);
            let sectors = &self.pocket_sectors[j];
            let reach = sectors.spanned(a.max(b) / radius) + 1;
            let middle = sectors.of(centre.x, centre.y) as i64;
            let (centroids, areas) = (&self.pocket_centroids[j], &self.pocket_areas[j]);
            // The faces the ellipse covers (weight > 0), once; the faces it misses add
            // nothing to the sum.
            self.covered.clear();
            let mut weight_sum = 0.0;
            for i in sectors.members_around(middle, reach, reach.min(sectors.count() as i64 / 2)) {
                let w = weight(&centroids[i as usize]);
                if w > 0.0 {
                    weight_sum += w * areas[i as usize];
                    self.covered.push((i, w));
                }
            }
            let depths = &mut self.map.pockets[j];
            if weight_sum > 0.0 {
                for &(i, w) in &self.covered {
                    depths[i as usize] += share * w / weight_sum;
                }
            } else {
                let i = spot.triangle as usize;
                depths[i] += share / areas[i];
            }
        }
    }

    fn spread_land(&mut self, volume: f64) {
        let total: f64 = self
            .last_land_faces
            .iter()
            .map(|&(i, p, v)| p * v * self.land_areas[i as usize])
            .sum();
        // A negative step's volume too, and one before the first touching face, as for the
        // pockets.
        let Some(volume) = place_or_hold(&mut self.unplaced_land, total > 0.0, volume) else {
            return;
        };
        for &(i, p, v) in &self.last_land_faces {
            self.map.land[i as usize] += volume * p * v / total;
        }
    }
}

impl Sink for WearMapSink {
    fn record(&mut self, _sample: &crate::dynamics::observe::Sample) {}

    fn wants_steps(&self) -> bool {
        true
    }

    fn accepted_step(&mut self, event: &StepEvent<'_>) {
        // Where the contacts are now.
        for (j, pocket) in event.pockets.iter().enumerate() {
            remember(
                pocket,
                &mut self.last_spots[j],
                &mut self.last_spot_count[j],
            );
        }
        if !event.land_faces.is_empty() {
            self.last_land_faces.clear();
            self.last_land_faces.extend_from_slice(event.land_faces);
        }
        let Some(before) = self.last_wear.replace(event.state.wear.clone()) else {
            return;
        };
        if event.time <= self.transient_end {
            return;
        }
        for j in 0..event.pockets.len() {
            self.spread_pocket(j, event.state.wear.pockets[j] - before.pockets[j]);
        }
        self.spread_land(event.state.wear.cage_land - before.cage_land);
        self.map.time += event.step;
    }
}

/// A step's `volume` to lay where the interface's contact is known (`placeable`), with the
/// volume `held` from the steps before it, or `None`: nothing to lay (a total of zero), or no
/// place yet, the volume then added to `held` ([`WearMapSink::spread_pocket`]).
fn place_or_hold(held: &mut f64, placeable: bool, volume: f64) -> Option<f64> {
    if !placeable {
        *held += volume;
        return None;
    }
    let volume = volume + std::mem::take(held);
    (volume != 0.0).then_some(volume)
}

/// Sectors about the pocket axis (w) for the face search.
const POCKET_SECTORS: usize = 96;

fn remember(pocket: &PocketOutput, spots: &mut [Spot; 2], count: &mut u8) {
    if pocket.points > 0 {
        *spots = pocket.spots;
        *count = pocket.points;
    }
}

//! `run.rrd`, for the Rerun viewer: the bearing in 3D on the `sim_time` timeline (races and
//! cage land as circles, balls moving and spinning, the cage with its pose), the worn pocket and
//! land meshes of every epoch on the `wear_time` timeline coloured by accumulated wear depth
//! (with a legend of the scale), and the key time series as scalar plots. A default blueprint
//! lays these out. Lengths in metres, the bearing frame of [`crate`] (x the bearing axis).
//!
//! The fast loop's frames are sent in columns (one chunk per entity per batch), which costs a
//! fraction of logging them one by one.

use super::frames::{Frame, WearRateSet};
use crate::geometry::at_speed::RestSurfaces;
use crate::geometry::generate::pocket_to_cage;
use crate::geometry::mesh::Mesh;
use crate::model::Model;
use rerun::blueprint::{Blueprint, Horizontal, Spatial3DView, Tabs, TimeSeriesView, Vertical};
use rerun::{RecordingStream, TimeColumn};
use std::f64::consts::PI;
use std::path::Path;

pub const SIM_TIME: &str = "sim_time";
pub const WEAR_TIME: &str = "wear_time";
pub const EPOCH: &str = "epoch";

#[derive(Debug, thiserror::Error)]
#[error("{path}: {reason}")]
pub struct RerunError {
    pub path: String,
    pub reason: String,
}

pub struct RerunFile {
    path: String,
    rec: RecordingStream,
    balls: usize,
}

/// One figure of an epoch for the wear-time plots: `(plot, series, value)`.
pub type EpochScalar<'a> = (&'a str, &'a str, f64);

impl RerunFile {
    /// A new recording saved to `path` with the static scene, the cage as made and the
    /// blueprint. `recording_id` ties the files of one run together (the viewer merges files
    /// of the same recording: a resumed run continues in a second file).
    pub fn create(
        path: &Path,
        model: &Model,
        surfaces: &RestSurfaces,
        recording_id: &str,
    ) -> Result<Self, RerunError> {
        let p = path.display().to_string();
        let err = |e: &dyn std::fmt::Display| RerunError {
            path: p.clone(),
            reason: e.to_string(),
        };
        let rec = rerun::RecordingStreamBuilder::new("cagewear")
            .recording_id(recording_id)
            .with_default_blueprint(blueprint())
            .save(path)
            .map_err(|e| err(&e))?;
        let me = Self {
            path: p,
            rec,
            balls: model.balls.count,
        };
        me.static_scene(model, surfaces)?;
        Ok(me)
    }

    fn error(&self, e: &dyn std::fmt::Display) -> RerunError {
        RerunError {
            path: self.path.clone(),
            reason: e.to_string(),
        }
    }

    /// Races and land as circles, each ball as a sphere with a meridian (so its spin shows),
    /// the cage's surfaces in its own frame, the series names.
    fn static_scene(&self, model: &Model, surfaces: &RestSurfaces) -> Result<(), RerunError> {
        let g = &model.grooves;
        let log = |path: &str, a: &dyn rerun::AsComponents| {
            self.rec.log_static(path, a).map_err(|e| self.error(&e))
        };
        log("/", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        let circles = [
            (
                "inner groove bottom",
                0.5 * g.inner_groove_bottom_diameter(),
            ),
            (
                "outer groove bottom",
                0.5 * g.outer_groove_bottom_diameter(),
            ),
            ("guide land", 0.5 * model.guide_land().diameter),
        ];
        log(
            "/bearing/races",
            &rerun::LineStrips3D::new(circles.iter().map(|(_, r)| circle(*r, 0.0)))
                .with_labels(circles.iter().map(|(n, _)| *n))
                .with_colors([0x808080ff_u32, 0x808080ff, 0x4060a0ff]),
        )?;
        let radius = 0.5 * model.balls.diameter;
        for j in 0..self.balls {
            let ball = format!("/bearing/balls/ball_{j:02}");
            log(
                &format!("{ball}/sphere"),
                &rerun::Ellipsoids3D::from_radii([radius as f32])
                    .with_colors([0xc8c8d2ff_u32])
                    .with_fill_mode(rerun::FillMode::Solid),
            )?;
            log(
                &format!("{ball}/meridian"),
                &rerun::LineStrips3D::new([meridian(1.01 * radius)]).with_colors([0xd04020ff_u32]),
            )?;
        }
        let (vertices, triangles) = cage_mesh(model, surfaces);
        log(
            "/bearing/cage/surface",
            &rerun::Mesh3D::new(vertices)
                .with_triangle_indices(triangles)
                .with_albedo_factor(0xb08040ff_u32),
        )?;
        // The worn meshes keep their triangles; only positions and colours change per epoch.
        for (j, m) in surfaces.pockets.iter().enumerate() {
            log(
                &format!("/wear/pockets/pocket_{j:02}"),
                &rerun::Mesh3D::update_fields().with_triangle_indices(m.triangles.iter().copied()),
            )?;
        }
        log(
            "/wear/guide",
            &rerun::Mesh3D::update_fields()
                .with_triangle_indices(surfaces.guide.triangles.iter().copied()),
        )?;
        let series = |names: &[&str]| rerun::SeriesLines::new().with_names(names.to_vec());
        let per_ball = |what: &str| -> Vec<String> {
            (0..self.balls)
                .flat_map(|j| {
                    [
                        format!("ball {j} inner {what}"),
                        format!("ball {j} outer {what}"),
                    ]
                })
                .collect()
        };
        let named = |names: Vec<String>| rerun::SeriesLines::new().with_names(names);
        log("/plots/loads", &named(per_ball("N")))?;
        log("/plots/contact_angles", &named(per_ball("deg")))?;
        log("/plots/slip", &named(per_ball("m/s")))?;
        log(
            "/plots/pockets",
            &named((0..self.balls).map(|j| format!("pocket {j} N")).collect()),
        )?;
        log("/plots/cage/speed", &series(&["cage rad/s", "whirl rad/s"]))?;
        log("/plots/cage/orbit_radius", &series(&["orbit radius m"]))?;
        log("/plots/land/force", &series(&["land N"]))?;
        log(
            "/plots/power",
            &series(&["ball/race W", "ball/pocket W", "cage/land W", "total W"]),
        )?;
        log(
            "/plots/wear_rates",
            &series(&[
                "balls m^3/s",
                "inner race m^3/s",
                "outer race m^3/s",
                "pockets m^3/s",
                "cage land m^3/s",
            ]),
        )?;
        Ok(())
    }

    /// The frames of the fast loop, as columns on `sim_time`.
    pub fn frames(&self, frames: &[Frame]) -> Result<(), RerunError> {
        if frames.is_empty() {
            return Ok(());
        }
        let n = frames.len();
        let times = || {
            [TimeColumn::new_duration_secs(
                SIM_TIME,
                frames.iter().map(|f| f.time_s),
            )]
        };
        let send = |path: &str,
                    columns: rerun::SerializationResult<
            Vec<rerun::SerializedComponentColumn>,
        >| {
            let columns = columns.map_err(|e| self.error(&e))?;
            self.rec
                .send_columns(path, times(), columns)
                .map_err(|e| self.error(&e))
        };
        let transforms = |pose: &dyn Fn(&Frame) -> ([f64; 3], [f64; 4])| {
            let poses: Vec<_> = frames.iter().map(pose).collect();
            rerun::Transform3D::update_fields()
                .with_many_translation(poses.iter().map(|(p, _)| p.map(|v| v as f32)))
                .with_many_quaternion(
                    poses
                        .iter()
                        .map(|(_, q)| rerun::datatypes::Quaternion::from_wxyz(q.map(|v| v as f32))),
                )
                .columns_of_unit_batches()
                .map(|c| c.collect())
        };
        // `k` values a frame, as one entity with `k` series.
        let scalars = |k: usize, values: &dyn Fn(&Frame) -> Vec<f64>| {
            rerun::Scalars::new(frames.iter().flat_map(values))
                .columns(std::iter::repeat_n(k, n))
                .map(|c| c.collect())
        };
        for j in 0..self.balls {
            send(
                &format!("/bearing/balls/ball_{j:02}"),
                transforms(&|f| (f.balls[j].position_m, f.balls[j].orientation_wxyz)),
            )?;
        }
        // One entity a quantity, its series the balls (one time column for all of them).
        let both = |inner: fn(&super::frames::BallMessage) -> f64,
                    outer: fn(&super::frames::BallMessage) -> f64| {
            move |f: &Frame| -> Vec<f64> {
                f.balls.iter().flat_map(|b| [inner(b), outer(b)]).collect()
            }
        };
        let k = 2 * self.balls;
        send(
            "/plots/loads",
            scalars(k, &both(|b| b.inner_load_n, |b| b.outer_load_n)),
        )?;
        send(
            "/plots/contact_angles",
            scalars(
                k,
                &both(|b| b.inner_contact_angle_deg, |b| b.outer_contact_angle_deg),
            ),
        )?;
        send(
            "/plots/slip",
            scalars(
                k,
                &both(|b| b.inner_slip_speed_m_s, |b| b.outer_slip_speed_m_s),
            ),
        )?;
        send(
            "/plots/pockets",
            scalars(self.balls, &|f| f.pockets.force_n.clone()),
        )?;
        send(
            "/bearing/cage",
            transforms(&|f| (f.cage.position_m, f.cage.orientation_wxyz)),
        )?;
        send(
            "/plots/cage/speed",
            scalars(2, &|f| vec![f.cage.speed_rad_s, f.cage.whirl_speed_rad_s]),
        )?;
        send(
            "/plots/cage/orbit_radius",
            scalars(1, &|f| vec![f.cage.orbit_radius_m]),
        )?;
        send("/plots/land/force", scalars(1, &|f| vec![f.land.force_n]))?;
        send(
            "/plots/power",
            scalars(4, &|f| {
                let p = &f.power;
                vec![p.ball_race_w, p.ball_pocket_w, p.cage_land_w, p.total_w]
            }),
        )?;
        // Time-averaged rates exist only after the transient.
        let averaged: Vec<(f64, &WearRateSet)> = frames
            .iter()
            .filter_map(|f| f.wear_rates.time_averaged.as_ref().map(|w| (f.time_s, w)))
            .collect();
        if averaged.is_empty() {
            return Ok(());
        }
        self.wear_rates(&averaged)
    }

    /// The time-averaged wear rates at their times, s.
    fn wear_rates(&self, rates: &[(f64, &WearRateSet)]) -> Result<(), RerunError> {
        let values = rates.iter().flat_map(|(_, w)| {
            [
                w.balls_m3_s.iter().sum::<f64>(),
                w.inner_race_m3_s,
                w.outer_race_m3_s,
                w.pockets_m3_s.iter().sum::<f64>(),
                w.cage_land_m3_s,
            ]
        });
        let columns = rerun::Scalars::new(values)
            .columns(std::iter::repeat_n(5, rates.len()))
            .map_err(|e| self.error(&e))?;
        self.rec
            .send_columns(
                "/plots/wear_rates",
                [TimeColumn::new_duration_secs(
                    SIM_TIME,
                    rates.iter().map(|(t, _)| *t),
                )],
                columns,
            )
            .map_err(|e| self.error(&e))
    }

    /// The worn surfaces after an epoch on `wear_time` (hours of wear, logged as a duration),
    /// coloured by accumulated depth per vertex, with the colour scale's legend, and the
    /// epoch's figures as scalars under `/epochs/<plot>/<series>`.
    pub fn epoch(
        &self,
        model: &Model,
        epoch: u32,
        wear_hours: f64,
        surfaces: &RestSurfaces,
        pocket_depths: &[Vec<f64>],
        land_depths: &[f64],
        scalars: &[EpochScalar<'_>],
    ) -> Result<(), RerunError> {
        self.rec.set_duration_secs(WEAR_TIME, wear_hours * 3600.0);
        self.rec.set_time_sequence(EPOCH, epoch as i64);
        let deepest = pocket_depths
            .iter()
            .flatten()
            .chain(land_depths)
            .cloned()
            .fold(0.0, f64::max);
        let scale = deepest.max(1e-9);
        let log = |path: &str, a: &dyn rerun::AsComponents| {
            self.rec.log(path, a).map_err(|e| self.error(&e))
        };
        let rp = 0.5 * model.grooves.pitch_diameter;
        for (j, (m, depths)) in surfaces.pockets.iter().zip(pocket_depths).enumerate() {
            let frame = pocket_to_cage(j, self.balls, rp).map_err(|e| self.error(&e))?;
            log(
                &format!("/wear/pockets/pocket_{j:02}"),
                &worn_mesh(m, depths, scale, |v| frame.to_cage(v)),
            )?;
        }
        log(
            "/wear/guide",
            &worn_mesh(&surfaces.guide, land_depths, scale, |v| v),
        )?;
        log("/wear/legend", &legend(model, scale))?;
        for (plot, series, value) in scalars {
            log(
                &format!("/epochs/{plot}/{series}"),
                &rerun::Scalars::single(*value),
            )?;
        }
        self.rec.reset_time();
        Ok(())
    }

    /// Write everything out (the file's footer comes with the flush).
    pub fn finish(self) -> Result<(), RerunError> {
        self.rec.flush_blocking().map_err(|e| self.error(&e))
    }
}

/// The viewer layout: the moving bearing and the worn cage side by side, the fast-loop plots
/// and the wear-time plots as tabs.
fn blueprint() -> Blueprint {
    let series = |name: &str, origin: &str| TimeSeriesView::new(name).with_origin(origin).into();
    Blueprint::new(Horizontal::new([
        Vertical::new([
            Spatial3DView::new("Bearing (sim_time)")
                .with_origin("/bearing")
                .into(),
            Spatial3DView::new("Worn cage, wear depth (wear_time)")
                .with_origin("/wear")
                .into(),
        ])
        .into(),
        Tabs::new([
            series("Ball/race loads", "/plots/loads"),
            series("Contact angles", "/plots/contact_angles"),
            series("Slip speeds", "/plots/slip"),
            series("Pocket forces", "/plots/pockets"),
            series("Cage speed and whirl", "/plots/cage"),
            series("Land force", "/plots/land"),
            series("Power loss", "/plots/power"),
            series("Wear rates (time-averaged)", "/plots/wear_rates"),
        ])
        .into(),
        Tabs::new([
            series("Clearances vs wear time", "/epochs/clearance_mm"),
            series("Wear rates vs wear time", "/epochs/wear_rate_mm3_h"),
            series("Stability vs wear time", "/epochs/stability"),
        ])
        .into(),
    ]))
}

/// A circle of radius `r` about the bearing axis at axial position `x`.
fn circle(r: f64, x: f64) -> Vec<[f32; 3]> {
    (0..=96)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / 96.0;
            [x as f32, (r * t.cos()) as f32, (r * t.sin()) as f32]
        })
        .collect()
}

/// A great circle of the ball through its x and y axes (ball frame).
fn meridian(r: f64) -> Vec<[f32; 3]> {
    (0..=48)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / 48.0;
            [(r * t.cos()) as f32, (r * t.sin()) as f32, 0.0]
        })
        .collect()
}

/// The pockets and guide surface in the cage frame, as one mesh.
fn cage_mesh(model: &Model, surfaces: &RestSurfaces) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let rp = 0.5 * model.grooves.pitch_diameter;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let mut add = |m: &Mesh, place: &dyn Fn([f64; 3]) -> [f64; 3]| {
        let base = vertices.len() as u32;
        vertices.extend(m.vertices.iter().map(|v| place(*v).map(|c| c as f32)));
        triangles.extend(m.triangles.iter().map(|t| t.map(|i| i + base)));
    };
    for (j, m) in surfaces.pockets.iter().enumerate() {
        if let Ok(frame) = pocket_to_cage(j, surfaces.pockets.len(), rp) {
            add(m, &|v| frame.to_cage(v));
        }
    }
    add(&surfaces.guide, &|v| v);
    (vertices, triangles)
}

/// A mesh's vertices (its triangles are logged once, static), each coloured by its worn depth
/// over `scale`.
fn worn_mesh(
    m: &Mesh,
    depths: &[f64],
    scale: f64,
    place: impl Fn([f64; 3]) -> [f64; 3],
) -> rerun::Mesh3D {
    rerun::Mesh3D::update_fields()
        .with_vertex_positions(m.vertices.iter().map(|v| place(*v).map(|c| c as f32)))
        .with_vertex_colors(depths.iter().map(|d| depth_colour(d / scale)))
}

/// The colour scale: blue (unworn) through green and yellow to red (the deepest), linear in
/// depth over `[0, 1]`.
pub fn depth_colour(x: f64) -> rerun::Color {
    const STOPS: [[f64; 3]; 5] = [
        [40.0, 60.0, 200.0],
        [30.0, 170.0, 220.0],
        [60.0, 190.0, 80.0],
        [240.0, 210.0, 40.0],
        [220.0, 40.0, 30.0],
    ];
    let x = if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = x * (STOPS.len() - 1) as f64;
    let k = (s.floor() as usize).min(STOPS.len() - 2);
    let t = s - k as f64;
    let c = |i: usize| (STOPS[k][i] + t * (STOPS[k + 1][i] - STOPS[k][i])).round() as u8;
    rerun::Color::from_rgb(c(0), c(1), c(2))
}

/// The legend: a row of coloured boxes beside the cage, labelled with their depths in µm.
fn legend(model: &Model, scale: f64) -> rerun::Boxes3D {
    let steps = 6;
    let size = 0.04 * model.grooves.pitch_diameter;
    let y0 = 0.65 * model.grooves.pitch_diameter;
    let x = model.cage.width;
    let centres = (0..steps).map(|k| [x as f32, (y0 + 1.2 * size * k as f64) as f32, 0.0]);
    let fractions: Vec<f64> = (0..steps).map(|k| k as f64 / (steps - 1) as f64).collect();
    rerun::Boxes3D::from_centers_and_half_sizes(
        centres,
        std::iter::repeat_n([0.5 * size as f32; 3], steps),
    )
    .with_colors(fractions.iter().map(|f| depth_colour(*f)))
    .with_labels(
        fractions
            .iter()
            .map(|f| format!("{:.2} µm worn", f * scale * 1e6)),
    )
    .with_fill_mode(rerun::FillMode::Solid)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scale's ends are its first and last stops; out-of-range and NaN clamp.
    #[test]
    fn colour_scale_ends_and_clamps() {
        assert_eq!(depth_colour(0.0), rerun::Color::from_rgb(40, 60, 200));
        assert_eq!(depth_colour(1.0), rerun::Color::from_rgb(220, 40, 30));
        assert_eq!(depth_colour(2.0), depth_colour(1.0));
        assert_eq!(depth_colour(f64::NAN), depth_colour(0.0));
        assert_eq!(depth_colour(0.125), rerun::Color::from_rgb(35, 115, 210));
    }
}

//! `run.rrd`, for the Rerun viewer, named after the scenario (`model.name`). Lengths in metres,
//! the bearing frame of [`crate`] (x the bearing axis).
//!
//! Timelines: `sim_time` (the fast loops one after the other, s), `wear_time` (the wear
//! co-simulation's hours of wear, as a duration) and `epoch` (a sequence). Entities:
//!
//! - `/bearing/races` (circles), `/bearing/balls` (a ball's mesh, with a band round it so its
//!   spin shows, drawn at each ball's pose: one row a frame for all of them), `/bearing/cage` (the cage's pose) with, in its frame,
//!   `pockets/pocket_NN` and `guide` (the worn surfaces as meshes coloured by worn depth),
//!   `depth/pocket_NN` and `depth/guide` (their vertices as points carrying `wear_depth_um`,
//!   the depth in µm a vertex, shown on hover) and `legend` (the colour scale);
//! - `/plots/...`: the fast loop's series, one entity a ball (or pocket) and quantity, and the
//!   largest over the balls (`largest`);
//! - `/epochs/...`: one figure an epoch (clearances, deepest wear, wear rates, stability,
//!   collision forces) and `/epochs/log`, a line at each epoch's start.
//!
//! Every view has data on both timelines: the fast loop's frames are on `sim_time`, and the
//! last [`Layout::window_s`] of each epoch's fast loop are written again on `wear_time` (and
//! `epoch`), ending at the wear time that epoch's slow step reached, beside the surfaces that
//! step wore. The worn surfaces and the epoch figures carry all three timelines: a surface
//! after epoch k at the end of fast loop k on `sim_time`; a figure of the fast loop's geometry
//! (clearances, rates, stability) at the epoch's start, the depths at its end.
//!
//! The colour scale is fixed for the whole run: 0 to the life criterion's depth
//! (`cosim.life.max_wear_depth_mm`) when the scenario sets one; otherwise 0 to the run's
//! deepest wear, and then the colours are written when the run finishes (a run stopped before
//! its end has uncoloured surfaces until `--resume` finishes it). The legend says which.
//!
//! The fast loop's frames are sent in columns (one chunk per entity per batch), which costs a
//! fraction of logging them one by one. The file's size is mostly the fast loop's series and
//! poses (one row per entity and frame: the row id and time weigh as much as the values), then
//! the worn surfaces (positions and colours of every vertex, twice: mesh and points, each
//! epoch).

use super::frames::{BallMessage, Frame, WearRateSet};
use super::rerun_blueprint::{self as blueprint, Eye, Layout};
use crate::cosim::{EpochRecord, Onset};
use crate::geometry::at_speed::RestSurfaces;
use crate::geometry::generate::pocket_to_cage;
use crate::geometry::mesh::Mesh;
use crate::model::Model;
use rerun::{RecordingStream, TimeColumn};
use std::f64::consts::PI;
use std::path::Path;

pub const SIM_TIME: &str = "sim_time";
pub const WEAR_TIME: &str = "wear_time";
pub const EPOCH: &str = "epoch";

/// Shaft revolutions the fast-loop plots show before the cursor.
const WINDOW_REVOLUTIONS: f64 = 5.0;

#[derive(Debug, thiserror::Error)]
#[error("{path}: {reason}")]
pub struct RerunError {
    pub path: String,
    pub reason: String,
}

/// Where the colour scale ends.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Scale {
    /// The life criterion's depth, m.
    Limit(f64),
    /// The run's deepest wear, known when it finishes.
    Deepest,
}

/// The worn depths of an epoch's surfaces, kept to colour them at the end (scale
/// [`Scale::Deepest`]): its times and depths in µm (each pocket, then the guide).
struct Uncoloured {
    sim_time: f64,
    wear_hours: f64,
    epoch: u32,
    depths_um: Vec<Vec<f32>>,
}

pub struct RerunFile {
    path: String,
    rec: RecordingStream,
    balls: usize,
    /// The pockets' centres' radius, m (the pocket meshes are in their own frames).
    pitch_radius: f64,
    layout: Layout,
    scale: Scale,
    /// The surfaces as made are written with the first frames (a new recording only).
    as_made: Option<RestSurfaces>,
    started: bool,
    /// The last frames of the current fast loop, within the plots' window.
    tail: Vec<Frame>,
    uncoloured: Vec<Uncoloured>,
    legend: LegendPlace,
}

/// The timelines fast-loop frames are sent on.
#[derive(Debug, Clone, Copy)]
enum Clock {
    /// `sim_time`: each frame at its simulated time.
    Sim,
    /// `sim_time` and also `wear_time` and `epoch`: the frames end at `end_s` (s of wear),
    /// the last at `t_last` (its simulated time).
    AlsoWear { end_s: f64, t_last: f64, epoch: u32 },
}

impl Clock {
    fn columns(self, frames: &[&Frame]) -> Vec<TimeColumn> {
        let sim = TimeColumn::new_duration_secs(SIM_TIME, frames.iter().map(|f| f.time_s));
        match self {
            Clock::Sim => vec![sim],
            Clock::AlsoWear {
                end_s,
                t_last,
                epoch,
            } => vec![
                sim,
                TimeColumn::new_duration_secs(
                    WEAR_TIME,
                    frames.iter().map(|f| end_s - (t_last - f.time_s)),
                ),
                TimeColumn::new_sequence(EPOCH, vec![i64::from(epoch); frames.len()]),
            ],
        }
    }
}

/// One figure of an epoch for the wear-time plots: `(plot, series, value)`.
pub type EpochScalar<'a> = (&'a str, &'a str, f64);

/// The epoch that just ended, for [`RerunFile::epoch`].
pub struct EpochDone<'a> {
    pub record: &'a EpochRecord,
    /// Its fast loop on `sim_time`, s.
    pub sim_start: f64,
    pub sim_end: f64,
    pub surfaces: &'a RestSurfaces,
    pub pocket_depths: &'a [Vec<f64>],
    pub land_depths: &'a [f64],
    /// The instability onset, when this epoch is where it fired.
    pub onset: Option<&'a Onset>,
}

impl RerunFile {
    /// A new recording saved to `path` with the static scene. `recording_id` ties the files of
    /// one run together (the viewer merges files of the same recording: a resumed run
    /// continues in a second file); `fresh`: the recording starts here (not a resumed run), so
    /// it shows the cage as made at time zero.
    pub fn create(
        path: &Path,
        model: &Model,
        surfaces: &RestSurfaces,
        recording_id: &str,
        fresh: bool,
    ) -> Result<Self, RerunError> {
        let p = path.display().to_string();
        let err = |e: &dyn std::fmt::Display| RerunError {
            path: p.clone(),
            reason: e.to_string(),
        };
        let rec = rerun::RecordingStreamBuilder::new("cagewear")
            .recording_id(recording_id)
            .save(path)
            .map_err(|e| err(&e))?;
        // The wall clock of the writing is no timeline to browse.
        rec.set_log_time_enabled(false);
        let scale = match model.cosim.life.max_wear_depth_mm {
            Some(mm) if mm > 0.0 => Scale::Limit(mm * 1e-3),
            _ => Scale::Deepest,
        };
        let (layout, legend) = layout(model);
        let me = Self {
            path: p,
            rec,
            balls: model.balls.count,
            pitch_radius: 0.5 * model.grooves.pitch_diameter,
            layout,
            scale,
            as_made: fresh.then(|| surfaces.clone()),
            started: false,
            tail: Vec::new(),
            uncoloured: Vec::new(),
            legend,
        };
        // The layout first: the viewer makes one up for a recording whose data come before.
        blueprint::send(&me.rec, &me.layout).map_err(|e| me.error(&e))?;
        // The name (a recording id given turns the builder's properties off).
        me.rec
            .send_recording_name(model.name.as_str())
            .map_err(|e| me.error(&e))?;
        me.static_scene(model, surfaces)?;
        Ok(me)
    }

    fn error(&self, e: &dyn std::fmt::Display) -> RerunError {
        RerunError {
            path: self.path.clone(),
            reason: e.to_string(),
        }
    }

    fn log(&self, path: &str, a: &dyn rerun::AsComponents) -> Result<(), RerunError> {
        self.rec.log(path, a).map_err(|e| self.error(&e))
    }

    fn log_static(&self, path: &str, a: &dyn rerun::AsComponents) -> Result<(), RerunError> {
        self.rec.log_static(path, a).map_err(|e| self.error(&e))
    }

    /// Races and land as circles, each ball as a sphere with a meridian (so its spin shows),
    /// the surfaces' triangles, the series' names and colours.
    fn static_scene(&self, model: &Model, surfaces: &RestSurfaces) -> Result<(), RerunError> {
        let g = &model.grooves;
        self.log_static("/", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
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
        self.log_static(
            "/bearing/races",
            &rerun::LineStrips3D::new(circles.iter().map(|(_, r)| circle(*r, 0.0))).with_colors([
                0x808080ff_u32,
                0x808080ff,
                0x4060a0ff,
            ]),
        )?;
        // One mesh drawn at every ball's pose (one row a frame for all the balls).
        self.log_static("/bearing/balls", &ball_mesh(0.5 * model.balls.diameter))?;
        // The worn meshes keep their triangles; only positions and colours change per epoch.
        for (path, m) in surface_paths(surfaces) {
            self.log_static(
                &format!("/bearing/cage/{path}"),
                &rerun::Mesh3D::update_fields().with_triangle_indices(m.triangles.iter().copied()),
            )?;
            self.log_static(
                &format!("/bearing/cage/depth/{}", leaf(&path)),
                &rerun::Points3D::update_fields().with_radii([self.legend.point_radius]),
            )?;
        }
        if let Scale::Limit(limit) = self.scale {
            self.legend(limit, "to the life limit")?;
        }
        self.series_styles()
    }

    /// Names and colours of the series (static): inner contacts in the darker shade.
    fn series_styles(&self) -> Result<(), RerunError> {
        let lines = |names: Vec<String>, colours: &[u32]| {
            rerun::SeriesLines::new()
                .with_names(names)
                .with_colors(colours.to_vec())
        };
        let opposite = blueprint::opposite(self.balls);
        let shade = |j: usize| -> [u32; 2] {
            match j {
                0 => [0x1f5fbfff, 0x7fb2ffff],
                _ if j == opposite => [0xc0601aff, 0xffb070ff],
                _ => {
                    let c = depth_colour(j as f64 / self.balls as f64).0.0;
                    [c, lighter(c)]
                }
            }
        };
        let every = |what: &dyn Fn(usize) -> Vec<String>| -> (Vec<String>, Vec<u32>) {
            let names = (0..self.balls).flat_map(what).collect();
            let colours = (0..self.balls)
                .flat_map(|j| {
                    let c = shade(j);
                    if what(j).len() == 2 {
                        c.to_vec()
                    } else {
                        vec![c[0]]
                    }
                })
                .collect();
            (names, colours)
        };
        for (quantity, unit) in [("loads", "N"), ("contact_angles", "deg"), ("slip", "m/s")] {
            let (names, colours) = every(&|j| {
                vec![
                    format!("ball {j} inner, {unit}"),
                    format!("ball {j} outer, {unit}"),
                ]
            });
            self.log_static(&format!("/plots/{quantity}/all"), &lines(names, &colours))?;
            for j in [0, opposite] {
                self.log_static(
                    &format!("/plots/{quantity}/ball_{j:02}"),
                    &lines(
                        vec![
                            format!("ball {j} inner, {unit}"),
                            format!("ball {j} outer, {unit}"),
                        ],
                        &shade(j),
                    ),
                )?;
            }
            self.log_static(
                &format!("/plots/{quantity}/largest"),
                &lines(
                    vec![
                        format!("largest inner, {unit}"),
                        format!("largest outer, {unit}"),
                    ],
                    &[0xb01010ff, 0xff6060ff],
                ),
            )?;
        }
        let (names, colours) = every(&|j| vec![format!("pocket {j}, N")]);
        self.log_static("/plots/pockets/all", &lines(names, &colours))?;
        for j in [0, opposite] {
            self.log_static(
                &format!("/plots/pockets/pocket_{j:02}"),
                &lines(vec![format!("pocket {j}, N")], &shade(j)[..1]),
            )?;
        }
        self.log_static(
            "/plots/pockets/largest",
            &lines(vec!["largest, N".into()], &[0xb01010ff]),
        )?;
        let named = |names: &[&str]| {
            rerun::SeriesLines::new().with_names(names.iter().map(|n| n.to_string()))
        };
        self.log_static(
            "/plots/cage/speed",
            &named(&["cage, rad/s", "whirl, rad/s"]),
        )?;
        self.log_static("/plots/cage/orbit_radius", &named(&["orbit radius, µm"]))?;
        self.log_static("/plots/land", &named(&["land force, N"]))?;
        self.log_static(
            "/plots/power",
            &named(&["ball/race, W", "ball/pocket, W", "cage/land, W", "total, W"]),
        )?;
        self.log_static(
            "/plots/wear_rates",
            &named(&[
                "balls, m^3/s",
                "inner race, m^3/s",
                "outer race, m^3/s",
                "pockets, m^3/s",
                "cage land, m^3/s",
            ]),
        )?;
        for (plot, series, name) in EPOCH_SERIES {
            self.log_static(&format!("/epochs/{plot}/{series}"), &named(&[name]))?;
        }
        Ok(())
    }

    /// The colour legend beside the worn cage, in its frame: a column of boxes along the
    /// worn-cage camera's up direction, their depths in µm to the right of them, under a
    /// title that says where the scale ends (`scale`, m) and why.
    fn legend(&self, scale: f64, why: &str) -> Result<(), RerunError> {
        let l = &self.legend;
        let steps = 6;
        let at = |k: f64, aside: f64| -> [f32; 3] {
            std::array::from_fn(|i| {
                l.origin[i] + (k * l.spacing) as f32 * l.up[i] + aside as f32 * l.right[i]
            })
        };
        let fractions: Vec<f64> = (0..steps).map(|k| k as f64 / (steps - 1) as f64).collect();
        let rungs = || fractions.iter().map(|f| *f * (steps - 1) as f64);
        self.log_static(
            "/bearing/cage/legend/scale",
            &rerun::Boxes3D::from_centers_and_half_sizes(
                rungs().map(|k| at(k, 0.0)),
                std::iter::repeat_n([l.half_size; 3], steps),
            )
            .with_colors(fractions.iter().map(|f| depth_colour(*f)))
            .with_fill_mode(rerun::FillMode::Solid),
        )?;
        self.log_static(
            "/bearing/cage/legend/depths",
            &rerun::Points3D::new(rungs().map(|k| at(k + 0.35, l.label_offset)))
                .with_radii([0.0_f32])
                .with_labels(
                    fractions
                        .iter()
                        .map(|f| format!("{:.0} µm", f * scale * 1e6)),
                )
                .with_colors([0xe0e0e0ff_u32]),
        )?;
        self.log_static(
            "/bearing/cage/legend/title",
            &rerun::Points3D::new([at(steps as f64 + 0.5, 0.5 * l.label_offset)])
                .with_radii([0.0_f32])
                .with_labels([format!("worn depth ({why})")])
                .with_colors([0xe0e0e0ff_u32]),
        )
    }

    /// The first frames: a lone fast loop (`dynamics`) gets its own layout; in a new
    /// recording, the cage as made at time zero.
    fn start(&mut self, wear: bool) -> Result<(), RerunError> {
        self.started = true;
        if !wear {
            self.layout.wear = false;
            blueprint::send(&self.rec, &self.layout).map_err(|e| self.error(&e))?;
        }
        let Some(surfaces) = self.as_made.take() else {
            return Ok(());
        };
        self.rec.set_duration_secs(SIM_TIME, 0.0);
        if wear {
            self.rec.set_duration_secs(WEAR_TIME, 0.0);
            self.rec.set_time_sequence(EPOCH, 0);
            let zero: Vec<Vec<f64>> = surfaces
                .pockets
                .iter()
                .map(|m| vec![0.0; m.vertices.len()])
                .collect();
            let land = vec![0.0; surfaces.guide.vertices.len()];
            let depths = depths_um(&zero, &land);
            self.surfaces(&surfaces, &depths, Some(1.0))?;
        } else {
            for (path, m) in surface_paths(&surfaces) {
                self.log(
                    &format!("/bearing/cage/{path}"),
                    &rerun::Mesh3D::update_fields()
                        .with_vertex_positions(in_cage(self.pitch_radius, &path, m, self.balls))
                        .with_albedo_factor(0xb08040ff_u32),
                )?;
            }
        }
        self.rec.reset_time();
        Ok(())
    }

    /// The frames of the fast loop, as columns on `sim_time`. The last window's are held
    /// back: if they end an epoch, they go on `wear_time` too ([`Self::epoch`]).
    pub fn frames(&mut self, frames: &[Frame]) -> Result<(), RerunError> {
        let Some(last) = frames.last() else {
            return Ok(());
        };
        if !self.started {
            self.start(frames[0].epoch > 0)?;
        }
        let from = last.time_s - self.layout.window_s;
        let held = std::mem::take(&mut self.tail);
        let (keep, send): (Vec<Frame>, Vec<Frame>) = held
            .into_iter()
            .partition(|f| f.time_s >= from && f.epoch == last.epoch);
        let split = frames.partition_point(|f| f.time_s < from);
        let now: Vec<&Frame> = send.iter().chain(&frames[..split]).collect();
        self.send_frames(&now, Clock::Sim)?;
        self.tail = keep;
        self.tail.extend(frames[split..].iter().cloned());
        Ok(())
    }

    /// The frames held back, on `sim_time` only (a lone fast loop, or a run that stopped).
    fn flush_tail(&mut self) -> Result<(), RerunError> {
        let tail = std::mem::take(&mut self.tail);
        let refs: Vec<&Frame> = tail.iter().collect();
        self.send_frames(&refs, Clock::Sim)
    }

    /// `frames` on the timelines of `clock`.
    fn send_frames(&self, frames: &[&Frame], clock: Clock) -> Result<(), RerunError> {
        if frames.is_empty() {
            return Ok(());
        }
        let n = frames.len();
        let times = clock.columns(frames);
        let send = |path: &str,
                    columns: rerun::SerializationResult<
            Vec<rerun::SerializedComponentColumn>,
        >| {
            let columns = columns.map_err(|e| self.error(&e))?;
            self.rec
                .send_columns(path, times.clone(), columns)
                .map_err(|e| self.error(&e))
        };
        let transforms = |pose: &dyn Fn(&Frame) -> ([f64; 3], [f64; 4])| {
            let poses: Vec<_> = frames.iter().map(|f| pose(f)).collect();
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
            rerun::Scalars::new(frames.iter().flat_map(|f| values(f)))
                .columns(std::iter::repeat_n(k, n))
                .map(|c| c.collect())
        };
        let balls = self.balls;
        send(
            "/bearing/balls",
            rerun::InstancePoses3D::update_fields()
                .with_translations(
                    frames
                        .iter()
                        .flat_map(|f| f.balls.iter().map(|b| b.position_m.map(|v| v as f32))),
                )
                .with_quaternions(frames.iter().flat_map(|f| {
                    f.balls.iter().map(|b| {
                        rerun::datatypes::Quaternion::from_wxyz(
                            b.orientation_wxyz.map(|v| v as f32),
                        )
                    })
                }))
                .columns(std::iter::repeat_n(balls, n))
                .map(|c| c.collect()),
        )?;
        send(
            "/bearing/cage",
            transforms(&|f| (f.cage.position_m, f.cage.orientation_wxyz)),
        )?;
        // One entity a ball and quantity (inner, outer), and the largest over the balls.
        type Pick = fn(&BallMessage) -> f64;
        let quantities: [(&str, Pick, Pick, bool); 3] = [
            ("loads", |b| b.inner_load_n, |b| b.outer_load_n, true),
            (
                "contact_angles",
                |b| b.inner_contact_angle_deg,
                |b| b.outer_contact_angle_deg,
                false,
            ),
            (
                "slip",
                |b| b.inner_slip_speed_m_s,
                |b| b.outer_slip_speed_m_s,
                true,
            ),
        ];
        let opposite = blueprint::opposite(self.balls);
        for (quantity, inner, outer, largest) in quantities {
            send(
                &format!("/plots/{quantity}/all"),
                scalars(2 * self.balls, &|f| {
                    f.balls.iter().flat_map(|b| [inner(b), outer(b)]).collect()
                }),
            )?;
            for j in [0, opposite] {
                send(
                    &format!("/plots/{quantity}/ball_{j:02}"),
                    scalars(2, &|f| vec![inner(&f.balls[j]), outer(&f.balls[j])]),
                )?;
            }
            if largest {
                let max = |pick: Pick, f: &Frame| f.balls.iter().map(pick).fold(f64::MIN, f64::max);
                send(
                    &format!("/plots/{quantity}/largest"),
                    scalars(2, &|f| vec![max(inner, f), max(outer, f)]),
                )?;
            }
        }
        send(
            "/plots/pockets/all",
            scalars(self.balls, &|f| f.pockets.peak_force_n.clone()),
        )?;
        for j in [0, opposite] {
            send(
                &format!("/plots/pockets/pocket_{j:02}"),
                scalars(1, &|f| vec![f.pockets.peak_force_n[j]]),
            )?;
        }
        send(
            "/plots/pockets/largest",
            scalars(1, &|f| {
                vec![
                    f.pockets
                        .peak_force_n
                        .iter()
                        .cloned()
                        .fold(f64::MIN, f64::max),
                ]
            }),
        )?;
        send(
            "/plots/cage/speed",
            scalars(2, &|f| vec![f.cage.speed_rad_s, f.cage.whirl_speed_rad_s]),
        )?;
        send(
            "/plots/cage/orbit_radius",
            scalars(1, &|f| vec![f.cage.orbit_radius_m * 1e6]),
        )?;
        send("/plots/land", scalars(1, &|f| vec![f.land.force_n]))?;
        send(
            "/plots/power",
            scalars(4, &|f| {
                let p = &f.power;
                vec![p.ball_race_w, p.ball_pocket_w, p.cage_land_w, p.total_w]
            }),
        )?;
        // Time-averaged rates exist only after the transient.
        let averaged: Vec<(&Frame, &WearRateSet)> = frames
            .iter()
            .filter_map(|f| f.wear_rates.time_averaged.as_ref().map(|w| (*f, w)))
            .collect();
        if averaged.is_empty() {
            return Ok(());
        }
        let values = averaged.iter().flat_map(|(_, w)| {
            [
                w.balls_m3_s.iter().sum::<f64>(),
                w.inner_race_m3_s,
                w.outer_race_m3_s,
                w.pockets_m3_s.iter().sum::<f64>(),
                w.cage_land_m3_s,
            ]
        });
        let columns = rerun::Scalars::new(values)
            .columns(std::iter::repeat_n(5, averaged.len()))
            .map_err(|e| self.error(&e))?;
        let kept: Vec<&Frame> = averaged.iter().map(|(f, _)| *f).collect();
        self.rec
            .send_columns("/plots/wear_rates", clock.columns(&kept), columns)
            .map_err(|e| self.error(&e))
    }

    /// An epoch is done: its last revolutions (held back by [`Self::frames`]) on `sim_time`
    /// and on `wear_time` and `epoch` (ending at the wear time its step reached), the worn
    /// surfaces, the epoch's figures and its line in the epoch log.
    pub fn epoch(&mut self, e: &EpochDone<'_>) -> Result<(), RerunError> {
        let r = e.record;
        let tail = std::mem::take(&mut self.tail);
        if let Some(last) = tail.last() {
            let clock = Clock::AlsoWear {
                end_s: r.end_hours * 3600.0,
                t_last: last.time_s,
                epoch: r.epoch,
            };
            let refs: Vec<&Frame> = tail.iter().collect();
            self.send_frames(&refs, clock)?;
        }
        let at = |sim: f64, hours: f64| {
            self.rec.set_duration_secs(SIM_TIME, sim);
            self.rec.set_duration_secs(WEAR_TIME, hours * 3600.0);
            self.rec.set_time_sequence(EPOCH, i64::from(r.epoch));
        };
        // What the fast loop found on the geometry the epoch started with.
        at(e.sim_start, r.start_hours);
        self.log(
            "/epochs/log",
            &rerun::TextLog::new(format!(
                "epoch {} starts at {:.4} h of wear ({}): pocket clearance {:.4} mm (largest), land clearance {:.4} mm; its fast loop: {:.0} shaft revolutions, {}{}",
                r.epoch,
                r.start_hours,
                r.segment,
                r.pocket_clearance_max_m * 1e3,
                r.land_clearance_m * 1e3,
                r.shaft_revolutions,
                if r.stability.stable { "stable" } else { "unstable" },
                r.stability
                    .regime
                    .map_or(String::new(), |g| format!(", regime {g}")),
            )),
        )?;
        if let Some(o) = e.onset {
            self.log(
                "/epochs/log",
                &rerun::TextLog::new(format!(
                    "instability onset at epoch {} ({:.4} h, pocket clearance {:.4} mm): {}",
                    o.epoch,
                    o.hours,
                    o.pocket_clearance_m * 1e3,
                    o.reason
                ))
                .with_level(rerun::TextLogLevel::WARN),
            )?;
        }
        // The epoch's number at its start and its end: on `sim_time` a staircase whose steps
        // are the epochs' boundaries.
        self.log(
            "/epochs/epoch/number",
            &rerun::Scalars::single(f64::from(r.epoch)),
        )?;
        for (plot, series, value) in epoch_scalars(r).into_iter().filter(|s| !at_end(s.0)) {
            self.log(
                &format!("/epochs/{plot}/{series}"),
                &rerun::Scalars::single(value),
            )?;
        }
        // What its slow step left.
        at(e.sim_end, r.end_hours);
        self.log(
            "/epochs/epoch/number",
            &rerun::Scalars::single(f64::from(r.epoch)),
        )?;
        for (plot, series, value) in epoch_scalars(r).into_iter().filter(|s| at_end(s.0)) {
            self.log(
                &format!("/epochs/{plot}/{series}"),
                &rerun::Scalars::single(value),
            )?;
        }
        let depths = depths_um(e.pocket_depths, e.land_depths);
        let scale_um = match self.scale {
            Scale::Limit(m) => Some(m * 1e6),
            Scale::Deepest => {
                self.uncoloured.push(Uncoloured {
                    sim_time: e.sim_end,
                    wear_hours: r.end_hours,
                    epoch: r.epoch,
                    depths_um: depths.clone(),
                });
                None
            }
        };
        let result = self.surfaces(e.surfaces, &depths, scale_um);
        self.rec.reset_time();
        result
    }

    /// The worn surfaces at the current time: mesh vertices and, as points, the same vertices
    /// with their depth; coloured when the scale (µm) is known.
    fn surfaces(
        &self,
        surfaces: &RestSurfaces,
        depths_um: &[Vec<f32>],
        scale_um: Option<f64>,
    ) -> Result<(), RerunError> {
        for ((path, m), depths) in surface_paths(surfaces).into_iter().zip(depths_um) {
            let positions = in_cage(self.pitch_radius, &path, m, self.balls);
            let colours = scale_um.map(|s| colours(depths, s));
            let mut mesh = rerun::Mesh3D::update_fields().with_vertex_positions(positions.clone());
            let mut points = rerun::Points3D::update_fields().with_positions(positions);
            if let Some(c) = colours {
                mesh = mesh.with_vertex_colors(c.clone());
                points = points.with_colors(c);
            }
            self.log(&format!("/bearing/cage/{path}"), &mesh)?;
            let depth = rerun::AnyValues::default()
                .with_component_override::<rerun::datatypes::Float32>(
                    "wear_depth_um",
                    "cagewear.WearDepthMicrometres",
                    depths.iter().copied(),
                );
            self.rec
                .log(
                    format!("/bearing/cage/depth/{}", leaf(&path)),
                    &[&points as &dyn rerun::AsComponents, &depth],
                )
                .map_err(|e| self.error(&e))?;
        }
        Ok(())
    }

    /// Write everything out (the file's footer comes with the flush). With the scale at the
    /// run's deepest wear, the surfaces are coloured now, and the legend written.
    pub fn finish(mut self) -> Result<(), RerunError> {
        self.flush_tail()?;
        if self.scale == Scale::Deepest && !self.uncoloured.is_empty() {
            let deepest = self
                .uncoloured
                .iter()
                .flat_map(|u| u.depths_um.iter().flatten())
                .fold(0.0_f32, |a, b| a.max(*b));
            let scale = f64::from(deepest).max(1e-3);
            for u in &self.uncoloured {
                self.rec.set_duration_secs(SIM_TIME, u.sim_time);
                self.rec.set_duration_secs(WEAR_TIME, u.wear_hours * 3600.0);
                self.rec.set_time_sequence(EPOCH, i64::from(u.epoch));
                for (path, depths) in surface_names(self.balls).into_iter().zip(&u.depths_um) {
                    let c = colours(depths, scale);
                    self.log(
                        &format!("/bearing/cage/{path}"),
                        &rerun::Mesh3D::update_fields().with_vertex_colors(c.clone()),
                    )?;
                    self.log(
                        &format!("/bearing/cage/depth/{}", leaf(&path)),
                        &rerun::Points3D::update_fields().with_colors(c),
                    )?;
                }
            }
            self.rec.reset_time();
            self.legend(scale * 1e-6, "to the run's deepest")?;
        }
        self.rec.flush_blocking().map_err(|e| self.error(&e))
    }
}

/// The per-epoch series: `(plot, series, name)`.
const EPOCH_SERIES: [(&str, &str, &str); 12] = [
    (
        "epoch",
        "number",
        "epoch (its steps: the epochs' boundaries)",
    ),
    ("clearance", "pocket_largest", "pocket, largest, mm"),
    ("clearance", "pocket_mean", "pocket, mean, mm"),
    ("clearance", "land", "guide land, mm"),
    ("depth", "pocket", "pocket, µm"),
    ("depth", "land", "land, µm"),
    ("wear_rate", "pockets", "pockets, mm^3/h"),
    ("wear_rate", "land", "cage land, mm^3/h"),
    ("stability", "whirl_ratio", "whirl ratio"),
    ("stability", "orbit_spread", "orbit radius sd / mean"),
    ("pocket_force", "mean", "mean, N"),
    ("pocket_force", "peak", "peak, N"),
];

/// Figures at the end of an epoch's step (the others describe its start).
fn at_end(plot: &str) -> bool {
    plot == "depth"
}

/// An epoch's figures for the wear-time plots.
fn epoch_scalars(r: &EpochRecord) -> Vec<EpochScalar<'static>> {
    let mm3_h = 1e9 * 3600.0;
    let s = &r.stability;
    vec![
        (
            "clearance",
            "pocket_largest",
            r.pocket_clearance_max_m * 1e3,
        ),
        ("clearance", "pocket_mean", r.pocket_clearance_mean_m * 1e3),
        ("clearance", "land", r.land_clearance_m * 1e3),
        ("depth", "pocket", r.max_pocket_depth_m * 1e6),
        ("depth", "land", r.max_land_depth_m * 1e6),
        (
            "wear_rate",
            "pockets",
            r.wear_rates_m3_s.cage_pockets.iter().sum::<f64>() * mm3_h,
        ),
        ("wear_rate", "land", r.wear_rates_m3_s.cage_land * mm3_h),
        ("stability", "whirl_ratio", s.whirl_ratio),
        (
            "stability",
            "orbit_spread",
            s.orbit_radius_std_m / s.orbit_radius_mean_m,
        ),
        ("pocket_force", "mean", s.pocket_force_mean_n),
        ("pocket_force", "peak", s.pocket_force_peak_n),
    ]
}

/// Where the surfaces go under `/bearing/cage`: each pocket, then the guide surface.
fn surface_paths(surfaces: &RestSurfaces) -> Vec<(String, &Mesh)> {
    surfaces
        .pockets
        .iter()
        .enumerate()
        .map(|(j, m)| (format!("pockets/pocket_{j:02}"), m))
        .chain([("guide".to_string(), &surfaces.guide)])
        .collect()
}

/// The same names from the ball count.
fn surface_names(balls: usize) -> Vec<String> {
    (0..balls)
        .map(|j| format!("pockets/pocket_{j:02}"))
        .chain(["guide".to_string()])
        .collect()
}

fn leaf(path: &str) -> &str {
    path.rsplit('/').next().unwrap_or(path)
}

/// A surface's vertices in the cage frame (pockets are meshed in their own frame).
fn in_cage(pitch_radius: f64, path: &str, m: &Mesh, balls: usize) -> Vec<[f32; 3]> {
    let pocket = path
        .strip_prefix("pockets/pocket_")
        .and_then(|j| j.parse::<usize>().ok());
    let to_f32 = |v: [f64; 3]| v.map(|c| c as f32);
    match pocket.and_then(|j| pocket_to_cage(j, balls, pitch_radius).ok()) {
        Some(frame) => m
            .vertices
            .iter()
            .map(|v| to_f32(frame.to_cage(*v)))
            .collect(),
        None => m.vertices.iter().map(|v| to_f32(*v)).collect(),
    }
}

/// Depths in µm, each pocket then the guide surface.
fn depths_um(pockets: &[Vec<f64>], land: &[f64]) -> Vec<Vec<f32>> {
    pockets
        .iter()
        .map(|d| d.as_slice())
        .chain([land])
        .map(|d| d.iter().map(|v| (v * 1e6) as f32).collect())
        .collect()
}

fn colours(depths_um: &[f32], scale_um: f64) -> Vec<rerun::Color> {
    depths_um
        .iter()
        .map(|d| depth_colour(f64::from(*d) / scale_um))
        .collect()
}

/// The worn-cage camera and where the legend stands in its view.
#[derive(Debug, Clone, Copy)]
struct LegendPlace {
    origin: [f32; 3],
    up: [f32; 3],
    right: [f32; 3],
    /// From a box's centre to its label's.
    label_offset: f64,
    spacing: f64,
    half_size: f32,
    point_radius: f32,
}

/// The layout's cameras and window, and the legend's place: the worn cage seen from outside
/// its rim and above, 30 degrees off its axis, so the pockets' walls show; the bearing seen
/// along +x onto its face.
fn layout(model: &Model) -> (Layout, LegendPlace) {
    let g = &model.grooves;
    let r_out = 0.5 * g.outer_groove_bottom_diameter();
    let r_cage = 0.5 * model.cage.outside_diameter;
    // Worn cage: look at its centre from a direction 30 degrees off the axis, tilted up.
    let (a, e) = (35f64.to_radians(), 25f64.to_radians());
    let dir = [a.cos(), a.sin() * e.sin(), a.sin() * e.cos()];
    let dir = normalise(dir);
    let distance = 2.5 * r_cage;
    let cage_eye = Eye {
        position: dir.map(|c| (c * distance) as f32),
        target: [0.0; 3],
        up: [0.0, 0.0, 1.0],
    };
    // Screen axes of that camera: right = forward x up, up' = right x forward.
    let forward = dir.map(|c| -c);
    let right = normalise(cross(forward, [0.0, 0.0, 1.0]));
    let up = cross(right, forward);
    let spacing = 0.13 * r_cage;
    let origin: [f64; 3] = std::array::from_fn(|i| right[i] * 1.3 * r_cage - up[i] * 2.5 * spacing);
    let bearing_eye = Eye {
        position: [(2.1 * r_out) as f32, 0.0, 0.0],
        target: [0.0; 3],
        up: [0.0, 0.0, 1.0],
    };
    let speeds = crate::cosim::cycle(model)
        .iter()
        .map(|s| s.operating.shaft_speed.abs())
        .chain([model.operating.shaft_speed.abs()])
        .filter(|w| *w > 0.0)
        .fold(f64::INFINITY, f64::min);
    let window_s = if speeds.is_finite() {
        WINDOW_REVOLUTIONS * 2.0 * PI / speeds
    } else {
        0.01
    };
    (
        Layout {
            balls: model.balls.count,
            wear: true,
            scale: match model.cosim.life.max_wear_depth_mm {
                Some(mm) if mm > 0.0 => format!(
                    "0 to {:.0} µm, the life limit cosim.life.max_wear_depth_mm",
                    mm * 1e3
                ),
                _ => "0 to the run's deepest wear".to_string(),
            },
            window_s,
            cage_eye,
            bearing_eye,
        },
        LegendPlace {
            origin: origin.map(|c| c as f32),
            up: up.map(|c| c as f32),
            right: right.map(|c| c as f32),
            label_offset: 0.22 * r_cage,
            spacing,
            half_size: (0.3 * spacing) as f32,
            point_radius: (0.028 * model.balls.diameter) as f32,
        },
    )
}

/// An RGBA colour half-way to white.
fn lighter(rgba: u32) -> u32 {
    let [r, g, b, a] = rgba.to_be_bytes();
    let half = |c: u8| c / 2 + 128;
    u32::from_be_bytes([half(r), half(g), half(b), a])
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalise(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c / n)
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

/// A ball of radius `r` (ball frame), grey with a red band round its great circle through
/// the x and y axes, so its spin shows.
fn ball_mesh(r: f64) -> rerun::Mesh3D {
    let (stacks, slices) = (18, 36);
    let mut vertices = Vec::new();
    let mut normals = Vec::new();
    let mut colours = Vec::new();
    for i in 0..=stacks {
        let polar = PI * i as f64 / stacks as f64;
        for k in 0..=slices {
            let azimuth = 2.0 * PI * k as f64 / slices as f64;
            let n = [
                polar.sin() * azimuth.cos(),
                polar.sin() * azimuth.sin(),
                polar.cos(),
            ];
            normals.push(n.map(|c| c as f32));
            vertices.push(n.map(|c| (c * r) as f32));
            colours.push(if n[2].abs() < 0.12 {
                0xd04020ff_u32
            } else {
                0xc8c8d2ff
            });
        }
    }
    let row = slices + 1;
    let triangles = (0..stacks).flat_map(|i| {
        (0..slices).flat_map(move |k| {
            let a = (i * row + k) as u32;
            let b = a + row as u32;
            [[a, b, a + 1], [a + 1, b, b + 1]]
        })
    });
    rerun::Mesh3D::new(vertices)
        .with_vertex_normals(normals)
        .with_vertex_colors(colours)
        .with_triangle_indices(triangles.collect::<Vec<_>>())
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
    let [r, g, b] = super::plots::colour_scale(&STOPS, x);
    rerun::Color::from_rgb(r, g, b)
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

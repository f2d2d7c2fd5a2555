//! The outer, slow-time loop: wear epochs over the duty cycle, with the worn geometry fed back.
//!
//! An epoch: the fast loop on the current (worn) cage surfaces ([`runs`]), until the wear
//! rates settle (or the scenario's revolution limit), at the operating point of the duty
//! segment the clock is in (`cosim.segments = "in_order"`) or at each segment of the cycle in
//! turn, in parallel, their wear averaged over the cycle weighted by duration
//! (`"cycle_averaged"`: the geometry changes over many cycles, not within one). Then a slow
//! step `dt` chosen so that no vertex wears deeper than `max_depth_fraction_of_clearance` of
//! the current clearance (pocket clearance for pocket vertices, land clearance for land
//! vertices), no life criterion's quantity advances by more than
//! `max_criterion_fraction_per_step` of its way to its limit, and no step crosses a
//! segment's end (in order) or the last cycle's (cycle-averaged); the map's depths times `dt`
//! are removed from the meshes ([`removal`]), the clearances measured again ([`measure`]), and
//! each segment's next epoch starts from its last one's end state (or from the quasi-static
//! start when the operating point changes). Ball and race wear are tracked as volumes.
//!
//! **Life**: the first criterion of `[cosim.life]` reached (its time interpolated linearly
//! within the epoch that crossed it); when the duty cycle (or `max_epochs`) ends first, each
//! criterion is extrapolated from its trend over the recent epochs ([`life`]), with a 95 %
//! interval, and the summary says so. Every criterion's own crossing (reached or
//! extrapolated) is in the summary too, and the life in hours and in duty cycles.
//! **Instability onset**: the first epoch whose cage verdict is unstable after a stable one,
//! or whose mean pocket collision force exceeds `collision_force_growth_factor` times the
//! first epoch's ([`crate::stability`] documents the verdict), each segment of the cycle
//! against its own earlier epochs.
//! **Checkpoints**: after every epoch, `DIR/checkpoint.json` (the whole loop state, written to a
//! temporary file and renamed, so a reader never sees half of it), the worn meshes of that
//! epoch as OBJ, and `DIR/summary.json`. `--resume DIR` goes on from the last complete epoch;
//! a run killed at any moment loses at most the epoch in progress.

pub mod life;
pub mod measure;
pub mod removal;
mod runs;

use crate::dynamics::observe::Sink;
use crate::dynamics::{DynamicsError, Setup, State};
use crate::geometry::at_speed::{CageSurfaces, RestSurfaces, SurfacesError};
use crate::geometry::mesh::{self, Mesh};
use crate::model::{Model, OperatingPoint};
use crate::scenario::schema::SegmentEvaluation;
use crate::stability::Stability;
use crate::wear::map::WearMap;
use crate::wear::rates::WearRates;
use rayon::prelude::*;
use runs::FastLoop;
use serde::{Deserialize, Serialize};
use std::path::Path;

const HOUR: f64 = 3600.0;

#[derive(Debug, thiserror::Error)]
pub enum CosimError {
    #[error("epoch {epoch}, segment \"{segment}\": fast loop: {source}")]
    Dynamics {
        epoch: u32,
        segment: String,
        source: DynamicsError,
    },
    #[error("epoch {epoch}: worn geometry is no longer a valid surface: {source}")]
    Worn { epoch: u32, source: SurfacesError },
    #[error("cage surfaces: {0}")]
    Surfaces(#[from] SurfacesError),
    #[error("{path}: {reason}")]
    Io { path: String, reason: String },
}

/// One duty segment as the loop runs it.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub name: String,
    pub duration_h: f64,
    /// `[operating]` with the segment's speeds and loads ([`OperatingPoint::for_segment`]).
    pub operating: OperatingPoint,
}

/// What one epoch found, for `summary.json`.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct EpochRecord {
    pub epoch: u32,
    /// The segment whose fast loop the record's rates and stability are: the one run (in
    /// order), or, cycle-averaged, the one that wore the cage most this epoch (the rates are
    /// then the cycle's average; `segments` has each).
    pub segment: String,
    /// Wear time at the start and end of the epoch's slow step, h.
    pub start_hours: f64,
    pub end_hours: f64,
    /// Duty cycles completed at the end of the step (wear time over the cycle's duration).
    #[serde(default)]
    pub end_cycles: f64,
    /// Over all of the epoch's fast loops.
    pub shaft_revolutions: f64,
    /// Simulated time of the epoch's fast loops, s (0 in checkpoints older than recordings).
    #[serde(default)]
    pub simulated_time_s: f64,
    pub wall_time_s: f64,
    /// Diametral clearances at the start of the epoch, at rest, m: pocket (circumferential;
    /// mean and largest over pockets) and land.
    pub pocket_clearance_mean_m: f64,
    pub pocket_clearance_max_m: f64,
    pub land_clearance_m: f64,
    /// The diametral land clearance at speed, m: the designed cage's, grown at its running
    /// speed, plus what the guide measures at rest beyond the designed guide (its wear, and a
    /// worn or measured guide file's own opening: `dynamics::Setup::with_surfaces`); the first
    /// epoch's is the one `check` reports. The fast loop's contacts
    /// see the worn meshes themselves; its stability metrics (the orbit's eccentricity and
    /// spread) are scaled by this clearance.
    #[serde(default)]
    pub operating_land_clearance_m: f64,
    /// The wear rates the step removed (cycle-averaged: weighted by the segments' durations).
    pub wear_rates_m3_s: WearRates,
    pub wear_converged: bool,
    /// Deepest wear on any pocket and on the land so far (end of the step), m.
    pub max_pocket_depth_m: f64,
    pub max_land_depth_m: f64,
    /// Thinnest cage wall left (end of the step), m ([`measure::thinnest_wall`]).
    pub min_wall_thickness_m: f64,
    /// Volume worn so far (end of the step), m^3.
    pub cage_worn_volume_m3: f64,
    pub balls_worn_volume_m3: f64,
    pub inner_race_worn_volume_m3: f64,
    pub outer_race_worn_volume_m3: f64,
    pub stability: StabilityRecord,
    /// Each fast loop of the epoch, in the cycle's order (one when segments run in order).
    #[serde(default)]
    pub segments: Vec<SegmentRunRecord>,
}

impl EpochRecord {
    /// The deepest wear anywhere on the cage (pockets and land) after the epoch, m.
    pub fn deepest_wear_m(&self) -> f64 {
        self.max_pocket_depth_m.max(self.max_land_depth_m)
    }
}

/// One segment's fast loop in an epoch.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SegmentRunRecord {
    pub segment: String,
    /// Its place in the cycle, from 0.
    #[serde(default)]
    pub cycle_index: usize,
    /// Its share of the cycle's time: the weight of its rates in the removal (1 in order).
    pub weight: f64,
    pub shaft_revolutions: f64,
    pub simulated_time_s: f64,
    pub operating_land_clearance_m: f64,
    pub wear_rates_m3_s: WearRates,
    pub wear_converged: bool,
    pub stability: StabilityRecord,
}

/// The epoch's cage stability figures (a subset of [`Stability`], plain data).
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct StabilityRecord {
    pub stable: bool,
    /// The cage's regime ([`crate::stability::regime`]); absent in records from before it.
    #[serde(default)]
    pub regime: Option<crate::stability::regime::Regime>,
    /// Why: the deciding numbers and thresholds.
    #[serde(default)]
    pub criterion: String,
    pub whirl_ratio: f64,
    pub orbit_radius_mean_m: f64,
    pub orbit_radius_std_m: f64,
    pub pocket_force_peak_n: f64,
    pub pocket_force_mean_n: f64,
    pub pocket_collisions_per_revolution: f64,
    pub land_force_mean_n: f64,
}

impl From<&Stability> for StabilityRecord {
    fn from(s: &Stability) -> Self {
        Self {
            stable: s.stable,
            regime: Some(s.regime),
            criterion: s.criterion.clone(),
            whirl_ratio: s.whirl_ratio,
            orbit_radius_mean_m: s.orbit_radius_mean_m,
            orbit_radius_std_m: s.orbit_radius_std_m,
            pocket_force_peak_n: s.pocket_force_peak_n,
            pocket_force_mean_n: s.pocket_force_mean_n,
            pocket_collisions_per_revolution: s.pocket_collisions_per_revolution,
            land_force_mean_n: s.land_force_mean_n,
        }
    }
}

/// Where a life criterion is (or would be) reached.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Life {
    pub criterion: String,
    pub hours: f64,
    /// The same in duty cycles.
    #[serde(default)]
    pub cycles: f64,
    /// The epoch whose step crossed it (none when extrapolated).
    #[serde(default)]
    pub epoch: Option<u32>,
    pub extrapolated: bool,
    /// When extrapolated: the epochs the trend was fitted over, and the 95 % interval of the
    /// crossing from the trend's slope (`hours_high` null when the slope's band reaches zero).
    #[serde(default)]
    pub trend_epochs: Option<usize>,
    #[serde(default)]
    pub hours_low: Option<f64>,
    #[serde(default)]
    pub hours_high: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Onset {
    pub epoch: u32,
    pub hours: f64,
    pub pocket_clearance_m: f64,
    pub reason: String,
}

/// The cage volume one segment of the cycle has worn away so far, m^3.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct SegmentWear {
    pub segment: String,
    pub pockets_m3: f64,
    pub land_m3: f64,
}

/// The end of a segment's last fast loop: the next epoch at that segment continues from it
/// and grows the cage at its mean speed (rad/s).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunEnd {
    /// Which fast loop it ends: the segment's index in the flattened duty cycle (in order)
    /// or in the cycle (cycle-averaged).
    pub key: usize,
    pub state: State,
    pub cage_speed_rad_s: f64,
}

/// The whole state of the loop: what a checkpoint holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Progress {
    pub epoch: u32,
    pub hours: f64,
    /// In order: index into the flattened duty cycle (segments times repeats) and hours done
    /// in it (unused cycle-averaged).
    pub segment: usize,
    pub segment_hours: f64,
    pub surfaces: RestSurfaces,
    /// Accumulated worn depth per vertex: each pocket, the guide surface, m.
    pub pocket_depths: Vec<Vec<f64>>,
    pub land_depths: Vec<f64>,
    pub cage_worn_volume_m3: f64,
    pub balls_worn_volume_m3: f64,
    pub inner_race_worn_volume_m3: f64,
    pub outer_race_worn_volume_m3: f64,
    /// Each distinct segment's share of the cage's worn volume, in the cycle's order.
    #[serde(default)]
    pub segment_wear: Vec<SegmentWear>,
    /// The last epoch's fast-loop ends.
    #[serde(default)]
    pub ends: Vec<RunEnd>,
    pub records: Vec<EpochRecord>,
    /// The life: the earliest of `criteria` (reached ones before extrapolated ones).
    pub life: Option<Life>,
    /// Each life criterion's crossing, once known.
    #[serde(default)]
    pub criteria: Vec<Life>,
    pub instability_onset: Option<Onset>,
    pub finished: bool,
    /// Ties the run's Rerun files together (a resumed run writes a second file). A checkpoint
    /// written before recordings existed gets a new one.
    #[serde(default = "new_recording_id")]
    pub recording_id: String,
}

/// `summary.json` of a `run`.
#[derive(Debug, Clone, Serialize)]
pub struct CosimSummary<'a> {
    pub scenario: &'a str,
    /// The duty cycle's duration, h, and how the segments were worn through.
    pub cycle_hours: f64,
    pub segment_evaluation: SegmentEvaluation,
    pub epochs: &'a [EpochRecord],
    pub life: &'a Option<Life>,
    /// Every life criterion's crossing, reached or extrapolated.
    pub criteria: &'a [Life],
    /// Each segment's share of the cage's worn volume.
    pub segments: Vec<SegmentShare>,
    pub instability_onset: &'a Option<Onset>,
    pub finished: bool,
    /// What the reader should know about how far to trust the figures.
    pub notes: Vec<String>,
}

/// Below this many cycles of life, the cycle-averaged removal is flagged: one cycle then
/// wears more than a tenth of the cage's life away.
const FEW_CYCLES: f64 = 10.0;

/// A segment's part in the cage's wear.
#[derive(Debug, Clone, Serialize)]
pub struct SegmentShare {
    pub segment: String,
    /// Its duration in one cycle, h, and its share of the cycle's time.
    pub duration_h: f64,
    pub time_share: f64,
    /// Cage volume it wore, m^3, and its share of the pockets', the land's and all the
    /// cage's worn volume.
    pub pockets_worn_m3: f64,
    pub land_worn_m3: f64,
    pub pocket_share: f64,
    pub land_share: f64,
    pub cage_share: f64,
}

/// The duty cycle once: its segments in order; one segment at `[operating]` for
/// `default_duration_h` when the scenario gives none.
pub fn cycle(model: &Model) -> Vec<Segment> {
    let c = &model.cosim;
    if c.duty_cycle.is_empty() {
        return vec![Segment {
            name: "operating point".into(),
            duration_h: c.default_duration_h,
            operating: model.operating,
        }];
    }
    c.duty_cycle
        .iter()
        .map(|s| Segment {
            name: s.name.clone(),
            duration_h: s.duration_h,
            operating: model.operating.for_segment(s),
        })
        .collect()
}

/// The duty cycle's duration, h.
pub fn cycle_hours(model: &Model) -> f64 {
    cycle(model).iter().map(|s| s.duration_h).sum()
}

impl Progress {
    /// The start: the cage as made, nothing worn.
    pub fn start(model: &Model) -> Result<Self, CosimError> {
        let surfaces = CageSurfaces::as_made(model)?;
        let nothing = DepthRates::zero(&surfaces);
        Ok(Self {
            epoch: 0,
            hours: 0.0,
            segment: 0,
            segment_hours: 0.0,
            pocket_depths: nothing.pockets,
            land_depths: nothing.land,
            surfaces,
            cage_worn_volume_m3: 0.0,
            balls_worn_volume_m3: 0.0,
            inner_race_worn_volume_m3: 0.0,
            outer_race_worn_volume_m3: 0.0,
            segment_wear: cycle(model)
                .into_iter()
                .map(|s| SegmentWear {
                    segment: s.name,
                    ..SegmentWear::default()
                })
                .collect(),
            ends: Vec::new(),
            records: Vec::new(),
            life: None,
            criteria: Vec::new(),
            instability_onset: None,
            finished: false,
            recording_id: new_recording_id(),
        })
    }

    /// The summary of the loop as it stands.
    pub fn summary<'a>(&'a self, model: &'a Model) -> CosimSummary<'a> {
        let segments = cycle(model);
        let hours = cycle_hours(model);
        let total = |f: &dyn Fn(&SegmentWear) -> f64| self.segment_wear.iter().map(f).sum::<f64>();
        let (pockets, land) = (total(&|w| w.pockets_m3), total(&|w| w.land_m3));
        let share = |part: f64, whole: f64| if whole > 0.0 { part / whole } else { 0.0 };
        CosimSummary {
            scenario: &model.name,
            cycle_hours: hours,
            segment_evaluation: model.cosim.segments,
            epochs: &self.records,
            life: &self.life,
            criteria: &self.criteria,
            segments: segments
                .iter()
                .zip(&self.segment_wear)
                .map(|(s, w)| SegmentShare {
                    segment: s.name.clone(),
                    duration_h: s.duration_h,
                    time_share: share(s.duration_h, hours),
                    pockets_worn_m3: w.pockets_m3,
                    land_worn_m3: w.land_m3,
                    pocket_share: share(w.pockets_m3, pockets),
                    land_share: share(w.land_m3, land),
                    cage_share: share(w.pockets_m3 + w.land_m3, pockets + land),
                })
                .collect(),
            instability_onset: &self.instability_onset,
            finished: self.finished,
            notes: self.notes(model),
        }
    }

    /// The cycle-averaged removal's premise checked: the geometry must change little within
    /// one cycle, so a life of only a few cycles is flagged.
    fn notes(&self, model: &Model) -> Vec<String> {
        match &self.life {
            Some(l)
                if model.cosim.segments == SegmentEvaluation::CycleAveraged
                    && cycle(model).len() > 1
                    && l.cycles < FEW_CYCLES =>
            {
                vec![format!(
                    "the cage lives {:.2} duty cycles, so one cycle wears about {:.0} % of its life away: the cycle-averaged removal assumes the geometry changes little within a cycle, and the order of the segments within the last cycles matters; cosim.segments = \"in_order\" runs them in order",
                    l.cycles,
                    100.0 / l.cycles
                )]
            }
            _ => Vec::new(),
        }
    }
}

/// What the loop tells its caller (output files, progress, the terminal).
pub trait Observer {
    /// The sink for the fast loop of `epoch`, about to run `revolutions` on `setup` on this
    /// thread.
    fn fast_loop(&mut self, epoch: u32, setup: &Setup, revolutions: f64) -> &mut dyn Sink;
    /// That fast loop ended after `simulated_time_s`.
    fn fast_loop_done(&mut self, simulated_time_s: f64) -> Result<(), String>;
    /// A sink for a fast loop of `epoch` at `segment` that runs on another thread beside
    /// others: it keeps what it sees until the loop hands it back to [`Observer::replay`], in
    /// the cycle's order. By default it keeps nothing.
    fn detached(
        &mut self,
        _epoch: u32,
        _segment: &str,
        _setup: &Setup,
        _revolutions: f64,
    ) -> Box<dyn Detached> {
        Box::new(Discard)
    }
    /// A detached fast loop's sink, back after it ended after `simulated_time_s` (in the
    /// cycle's order, also when a later one failed).
    fn replay(&mut self, _sink: Box<dyn Detached>, _simulated_time_s: f64) -> Result<(), String> {
        Ok(())
    }
    /// The epoch whose record is last in `progress` is done and checkpointed.
    fn epoch_done(&mut self, model: &Model, progress: &Progress) -> Result<(), String>;
}

/// A sink that can run on another thread and be handed back whole ([`Observer::detached`]);
/// the observer that made it gets it back as `Box<dyn Any>` to take its own type out.
pub trait Detached: Sink + Send + std::any::Any {}

/// A detached sink that keeps nothing.
pub struct Discard;

impl Sink for Discard {
    fn record(&mut self, _sample: &crate::dynamics::observe::Sample) {}
}

impl Detached for Discard {}

/// Run (or go on with) the loop, writing checkpoints, meshes and the summary into `out`;
/// `observer` sees every epoch's samples and every finished epoch. An epoch's stages, in order:
/// the fast loops, the clearances, the slow step, the removal, the record, the verdicts
/// (onset, life), the files.
pub fn run(
    model: &Model,
    out: &Path,
    mut progress: Progress,
    observer: &mut dyn Observer,
) -> Result<Progress, CosimError> {
    let cycle = cycle(model);
    let cosim = &model.cosim;
    // In order, `progress.segment` counts segments over the repeated cycle.
    let in_order_count = cycle.len() * cosim.repeat_duty_cycle as usize;
    let averaged = cosim.segments == SegmentEvaluation::CycleAveraged;
    let cycle_h = cycle_hours(model);
    let total_h = cycle_h * f64::from(cosim.repeat_duty_cycle);
    // A checkpoint from before the segments' shares were kept counts them from here on.
    if progress.segment_wear.len() != cycle.len() {
        progress.segment_wear = cycle
            .iter()
            .map(|s| SegmentWear {
                segment: s.name.clone(),
                ..SegmentWear::default()
            })
            .collect();
    }
    while !progress.finished {
        let cycles_done = if averaged {
            progress.hours >= total_h * (1.0 - 1e-9)
        } else {
            progress.segment >= in_order_count
        };
        if cycles_done || progress.epoch >= cosim.max_epochs {
            life::finish_extrapolated(model, &mut progress);
            break;
        }
        let epoch = progress.epoch + 1;
        // This epoch's fast loops and the time left before a step must stop, s.
        let (epoch_runs, left) = if averaged {
            let runs = cycle
                .iter()
                .enumerate()
                .map(|(key, segment)| runs::Run {
                    key,
                    cycle_index: key,
                    segment,
                    weight: segment.duration_h / cycle_h,
                })
                .collect::<Vec<_>>();
            (runs, (total_h - progress.hours) * HOUR)
        } else {
            let segment = &cycle[progress.segment % cycle.len()];
            let run = runs::Run {
                key: progress.segment,
                cycle_index: progress.segment % cycle.len(),
                segment,
                weight: 1.0,
            };
            (
                vec![run],
                (segment.duration_h - progress.segment_hours) * HOUR,
            )
        };
        let wall = std::time::Instant::now();
        let clearances = Clearances::measure(model, &progress.surfaces);
        let fast = runs::fast_loops(model, &progress, &epoch_runs, epoch, observer)?;
        let depth_rates = DepthRates::weighted(&progress.surfaces, &fast);
        let rates = weighted_rates(&fast);
        let dt = slow_step(
            model,
            &progress,
            &depth_rates,
            &clearances,
            rates.cage_total,
            left,
        );
        let start_hours = progress.hours;
        remove(model, &mut progress, &fast, &rates, &depth_rates, dt, epoch)?;
        if !averaged
            && progress.segment_hours
                >= cycle[progress.segment % cycle.len()].duration_h * (1.0 - 1e-9)
        {
            progress.segment += 1;
            progress.segment_hours = 0.0;
        }
        let record = EpochRecord {
            epoch,
            start_hours,
            end_cycles: progress.hours / cycle_h,
            wall_time_s: wall.elapsed().as_secs_f64(),
            ..epoch_record(model, &progress, &fast, rates, &clearances)
        };
        detect_onset(model, &mut progress, &record);
        progress.records.push(record);
        life::check_life(model, &mut progress);
        // The observer's files first: a run killed between the two repeats this epoch on
        // resume, and the observer's record of it is dropped then ([`crate::output::mcap`]).
        observer
            .epoch_done(model, &progress)
            .map_err(|reason| CosimError::Io {
                path: out.display().to_string(),
                reason,
            })?;
        checkpoint(model, out, &progress)?;
    }
    checkpoint(model, out, &progress)?;
    Ok(progress)
}

/// The wear volume rates of an epoch's fast loops, weighted by their shares of the cycle.
fn weighted_rates(fast: &[FastLoop]) -> WearRates {
    let mut sum = WearRates::default();
    for f in fast {
        let add = |into: &mut Vec<f64>, from: &[f64]| {
            into.resize(from.len(), 0.0);
            into.iter_mut()
                .zip(from)
                .for_each(|(a, b)| *a += f.weight * b);
        };
        add(&mut sum.balls, &f.rates.balls);
        add(&mut sum.cage_pockets, &f.rates.cage_pockets);
        sum.inner_race += f.weight * f.rates.inner_race;
        sum.outer_race += f.weight * f.rates.outer_race;
        sum.cage_land += f.weight * f.rates.cage_land;
        sum.cage_total += f.weight * f.rates.cage_total;
    }
    sum
}

/// The heights (m, along the pocket axis from the pitch circle) at which a pocket's clearance
/// is measured: the middle 2 mm of the wall, every 0.25 mm.
fn clearance_heights() -> Vec<f64> {
    (-4..=4).map(|k| 0.25e-3 * k as f64).collect()
}

/// One pocket's diametral clearance at the heights of [`clearance_heights`], m (NaN where
/// it cannot be measured).
fn pocket_clearance(model: &Model, pocket: &Mesh) -> f64 {
    measure::pocket_clearance(pocket, model.balls.diameter, &clearance_heights())
        .unwrap_or(f64::NAN)
}

/// `mesh` worn for `dt` (s) at its vertices' depth rates `rates` (m/s) ([`removal::remove`]).
fn worn_mesh(mesh: &Mesh, rates: &[f64], dt: f64) -> Mesh {
    removal::remove(mesh, &rates.iter().map(|v| v * dt).collect::<Vec<_>>())
}

/// The clearances of the cage as it is (at rest, before an epoch's removal), m.
struct Clearances {
    pocket_mean: f64,
    pocket_max: f64,
    land: f64,
}

impl Clearances {
    fn measure(model: &Model, surfaces: &RestSurfaces) -> Self {
        let pockets: Vec<f64> = surfaces
            .pockets
            .par_iter()
            .map(|m| pocket_clearance(model, m))
            .collect();
        // The land's stretches in the cage frame: the cage centred on the ring.
        let land = model.guide_land();
        Self {
            pocket_mean: pockets.iter().sum::<f64>() / pockets.len() as f64,
            pocket_max: pockets.iter().cloned().fold(f64::NAN, f64::max),
            land: crate::geometry::land_faces::land_clearance(
                &surfaces.guide,
                &land.stretches,
                land.diameter,
                land.inner,
            ),
        }
    }
}

/// Worn-depth rates per vertex (m/s) of every pocket and of the guiding surface, from the fast
/// loops' per-face maps, weighted by their shares of the cycle.
struct DepthRates {
    pockets: Vec<Vec<f64>>,
    land: Vec<f64>,
}

impl DepthRates {
    fn new(surfaces: &RestSurfaces, map: &WearMap) -> Self {
        let t = map.time.max(f64::MIN_POSITIVE);
        Self {
            pockets: surfaces
                .pockets
                .iter()
                .zip(&map.pockets)
                .map(|(m, depths)| {
                    removal::vertex_values(m, &depths.iter().map(|h| h / t).collect::<Vec<_>>())
                })
                .collect(),
            land: removal::vertex_values(
                &surfaces.guide,
                &map.land.iter().map(|h| h / t).collect::<Vec<_>>(),
            ),
        }
    }

    /// Zero at every vertex of `surfaces` (also the loop's depths before any wear).
    fn zero(surfaces: &RestSurfaces) -> Self {
        Self {
            pockets: surfaces
                .pockets
                .iter()
                .map(|m| vec![0.0; m.vertices.len()])
                .collect(),
            land: vec![0.0; surfaces.guide.vertices.len()],
        }
    }

    fn weighted(surfaces: &RestSurfaces, fast: &[FastLoop]) -> Self {
        let mut sum = Self::zero(surfaces);
        for f in fast {
            let one = Self::new(surfaces, f.maps.map());
            let add = |into: &mut [f64], from: &[f64]| {
                into.iter_mut()
                    .zip(from)
                    .for_each(|(a, b)| *a += f.weight * b);
            };
            for (into, from) in sum.pockets.iter_mut().zip(&one.pockets) {
                add(into, from);
            }
            add(&mut sum.land, &one.land);
        }
        sum
    }
}

/// The largest value, 0 for none.
fn fastest(values: &[f64]) -> f64 {
    values.iter().cloned().fold(0.0, f64::max)
}

/// The slow step, s: the rest of the segment, shortened so that no vertex wears deeper than
/// `max_depth_fraction_of_clearance` of its clearance (pocket vertices of the mean pocket
/// clearance, land vertices of the land clearance: the hot-spot bound), and then so that no
/// life criterion's quantity advances by more than `max_criterion_fraction_per_step` of the
/// way from its value as made to its limit ([`criteria_advance`], found by bisection: each
/// quantity grows with the step).
fn slow_step(
    model: &Model,
    progress: &Progress,
    rates: &DepthRates,
    clearances: &Clearances,
    volume_rate: f64,
    segment_left: f64,
) -> f64 {
    let fraction = model.cosim.max_depth_fraction_of_clearance;
    let pocket_limit = rates.pockets.iter().map(|r| fastest(r)).fold(0.0, f64::max);
    let land_limit = fastest(&rates.land);
    let mut dt = segment_left;
    if pocket_limit > 0.0 {
        dt = dt.min(fraction * clearances.pocket_mean.max(1e-6) / pocket_limit);
    }
    if land_limit > 0.0 {
        dt = dt.min(fraction * clearances.land.max(1e-6) / land_limit);
    }
    let allowed = model.cosim.max_criterion_fraction_per_step;
    let within = |step: f64| {
        criteria_advance(model, progress, rates, clearances, volume_rate, step) <= allowed
    };
    if !dt.is_finite() || within(dt) {
        return dt;
    }
    // The largest step within the rule: bisection on [0, dt] to a millionth of dt.
    let (mut lo, mut hi) = (0.0, dt);
    while hi - lo > 1e-6 * dt {
        let mid = 0.5 * (lo + hi);
        if within(mid) { lo = mid } else { hi = mid }
    }
    lo.max(1e-6 * dt)
}

/// The largest advance of a life criterion's quantity over a slow step `dt` (s), as a fraction
/// of the way from its value as made (the first epoch's) to its limit: the pocket clearance
/// measured on the pockets worn by the step, the deepest vertex, the cage's worn volume (at
/// `volume_rate`, m^3/s) and the thinnest wall.
fn criteria_advance(
    model: &Model,
    progress: &Progress,
    rates: &DepthRates,
    clearances: &Clearances,
    volume_rate: f64,
    dt: f64,
) -> f64 {
    let life = &model.cosim.life;
    let first = progress.records.first();
    let mut advance: f64 = 0.0;
    let mut count = |now: f64, after: f64, made: f64, limit: f64| {
        let span = (limit - made).abs();
        if span > 0.0 {
            advance = advance.max((after - now).abs() / span);
        }
    };
    let worn_depths = |depths: &[f64], rates: &[f64]| -> Vec<f64> {
        depths.iter().zip(rates).map(|(h, r)| h + r * dt).collect()
    };
    let pocket_depths: Vec<Vec<f64>> = progress
        .pocket_depths
        .iter()
        .zip(&rates.pockets)
        .map(|(d, r)| worn_depths(d, r))
        .collect();
    let land_depths = worn_depths(&progress.land_depths, &rates.land);
    if let Some(limit) = life.pocket_clearance_limit_mm {
        let after = progress
            .surfaces
            .pockets
            .par_iter()
            .zip(&rates.pockets)
            .map(|(m, r)| pocket_clearance(model, &worn_mesh(m, r, dt)))
            .collect::<Vec<_>>()
            .into_iter()
            .fold(f64::NAN, f64::max);
        let made = first.map_or(clearances.pocket_max, |r| r.pocket_clearance_max_m);
        count(clearances.pocket_max, after, made, limit * 1e-3);
    }
    if let Some(limit) = life.max_wear_depth_mm {
        let deepest = |pockets: &[Vec<f64>], land: &[f64]| {
            pockets
                .iter()
                .map(|d| fastest(d))
                .fold(fastest(land), f64::max)
        };
        let now = deepest(&progress.pocket_depths, &progress.land_depths);
        count(
            now,
            deepest(&pocket_depths, &land_depths),
            0.0,
            limit * 1e-3,
        );
    }
    if let Some(limit) = life.lubricant_volume_budget_mm3 {
        let now = progress.cage_worn_volume_m3;
        count(now, now + volume_rate * dt, 0.0, limit * 1e-9);
    }
    if let Some(limit) = life.min_wall_thickness_mm {
        let wall = |p: &[Vec<f64>], l: &[f64]| {
            measure::thinnest_wall(model, &progress.surfaces.pockets, p, l)
        };
        let now = wall(&progress.pocket_depths, &progress.land_depths);
        let made = first.map_or(now, |r| r.min_wall_thickness_m);
        count(now, wall(&pocket_depths, &land_depths), made, limit * 1e-3);
    }
    advance
}

/// Remove `dt` of wear from the surfaces (checking they stay valid), and advance the loop
/// state: depths, worn volumes (all, and each segment's share of the cage's), the clock, the
/// fast loops' ends, the epoch count. `volumes`: the epoch's weighted volume rates.
fn remove(
    model: &Model,
    progress: &mut Progress,
    fast: &[FastLoop],
    volumes: &WearRates,
    rates: &DepthRates,
    dt: f64,
    epoch: u32,
) -> Result<(), CosimError> {
    let worn = RestSurfaces {
        pockets: progress
            .surfaces
            .pockets
            .par_iter()
            .zip(&rates.pockets)
            .map(|(m, r)| worn_mesh(m, r, dt))
            .collect(),
        guide: worn_mesh(&progress.surfaces.guide, &rates.land, dt),
    };
    worn.validate(model, "worn", "worn")
        .map_err(|source| CosimError::Worn { epoch, source })?;
    for (depths, r) in progress.pocket_depths.iter_mut().zip(&rates.pockets) {
        depths.iter_mut().zip(r).for_each(|(h, v)| *h += v * dt);
    }
    progress
        .land_depths
        .iter_mut()
        .zip(&rates.land)
        .for_each(|(h, v)| *h += v * dt);
    progress.cage_worn_volume_m3 += volumes.cage_total * dt;
    progress.balls_worn_volume_m3 += volumes.balls.iter().sum::<f64>() * dt;
    progress.inner_race_worn_volume_m3 += volumes.inner_race * dt;
    progress.outer_race_worn_volume_m3 += volumes.outer_race * dt;
    for f in fast {
        if let Some(w) = progress.segment_wear.get_mut(f.cycle_index) {
            w.pockets_m3 += f.weight * f.rates.cage_pockets.iter().sum::<f64>() * dt;
            w.land_m3 += f.weight * f.rates.cage_land * dt;
        }
    }
    progress.hours += dt / HOUR;
    progress.segment_hours += dt / HOUR;
    progress.surfaces = worn;
    progress.ends = fast
        .iter()
        .map(|f| RunEnd {
            key: f.key,
            state: f.end.clone(),
            cage_speed_rad_s: f.stability.speed_mean_rad_s,
        })
        .collect();
    progress.epoch = epoch;
    Ok(())
}

/// The epoch's record from the loop state after its removal (the epoch number, start, cycles
/// and wall time left for the caller). Its stability and land clearance are those of the fast
/// loop that wore the cage most (the only one in order).
fn epoch_record(
    model: &Model,
    progress: &Progress,
    fast: &[FastLoop],
    rates: WearRates,
    clearances: &Clearances,
) -> EpochRecord {
    let main = fast
        .iter()
        .max_by(|a, b| (a.weight * a.rates.cage_total).total_cmp(&(b.weight * b.rates.cage_total)))
        .expect("an epoch runs at least one fast loop");
    let sum = |f: &dyn Fn(&FastLoop) -> f64| fast.iter().map(f).sum::<f64>();
    EpochRecord {
        epoch: 0,
        segment: main.name.clone(),
        start_hours: 0.0,
        end_hours: progress.hours,
        end_cycles: 0.0,
        shaft_revolutions: sum(&|f| f.report.shaft_revolutions),
        simulated_time_s: sum(&|f| f.report.simulated_time_s),
        wall_time_s: 0.0,
        pocket_clearance_mean_m: clearances.pocket_mean,
        pocket_clearance_max_m: clearances.pocket_max,
        land_clearance_m: clearances.land,
        operating_land_clearance_m: main.land_clearance,
        wear_rates_m3_s: rates,
        wear_converged: fast.iter().all(|f| f.converged),
        max_pocket_depth_m: progress
            .pocket_depths
            .iter()
            .map(|d| fastest(d))
            .fold(0.0, f64::max),
        max_land_depth_m: fastest(&progress.land_depths),
        min_wall_thickness_m: measure::thinnest_wall(
            model,
            &progress.surfaces.pockets,
            &progress.pocket_depths,
            &progress.land_depths,
        ),
        cage_worn_volume_m3: progress.cage_worn_volume_m3,
        balls_worn_volume_m3: progress.balls_worn_volume_m3,
        inner_race_worn_volume_m3: progress.inner_race_worn_volume_m3,
        outer_race_worn_volume_m3: progress.outer_race_worn_volume_m3,
        stability: StabilityRecord::from(&main.stability),
        segments: fast
            .iter()
            .map(|f| SegmentRunRecord {
                segment: f.name.clone(),
                cycle_index: f.cycle_index,
                weight: f.weight,
                shaft_revolutions: f.report.shaft_revolutions,
                simulated_time_s: f.report.simulated_time_s,
                operating_land_clearance_m: f.land_clearance,
                wear_rates_m3_s: f.rates.clone(),
                wear_converged: f.converged,
                stability: StabilityRecord::from(&f.stability),
            })
            .collect(),
    }
}

/// A recording id unique to this run: the start time and the process.
fn new_recording_id() -> String {
    let since = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    format!("cagewear-{since:x}-{:x}", std::process::id())
}

/// The first stable-to-unstable change, or the first epoch whose mean collision force has grown
/// past the scenario's factor of the first epoch's: each segment's fast loop against that
/// segment's earlier ones (a cage at ground idle and at take-off are not compared).
fn detect_onset(model: &Model, progress: &mut Progress, record: &EpochRecord) {
    if progress.instability_onset.is_some() {
        return;
    }
    let factor = model.cosim.instability.collision_force_growth_factor;
    let named = cycle(model).len() > 1;
    let found = record.segments.iter().find_map(|now| {
        let earlier: Vec<&StabilityRecord> = progress
            .records
            .iter()
            .flat_map(|r| &r.segments)
            .filter(|s| s.cycle_index == now.cycle_index)
            .map(|s| &s.stability)
            .collect();
        let reason = onset_reason(factor, &earlier, &now.stability)?;
        Some(if named {
            format!("{}: {reason}", now.segment)
        } else {
            reason
        })
    });
    if let Some(reason) = found {
        progress.instability_onset = Some(Onset {
            epoch: record.epoch,
            hours: record.start_hours,
            pocket_clearance_m: record.pocket_clearance_max_m,
            reason,
        });
    }
}

/// Why `now` is the onset after the `earlier` epochs' verdicts (none for the first epoch).
fn onset_reason(
    factor: f64,
    earlier: &[&StabilityRecord],
    now: &StabilityRecord,
) -> Option<String> {
    let first = earlier.first()?;
    let was_stable = earlier.iter().any(|r| r.stable);
    if was_stable && !now.stable {
        let from = earlier
            .last()
            .and_then(|r| r.regime)
            .map_or("stable".to_string(), |r| r.to_string());
        Some(format!(
            "the cage's regime turned from {from} to erratic ({})",
            now.criterion
        ))
    } else if first.pocket_force_mean_n > 0.0
        && now.pocket_force_mean_n > factor * first.pocket_force_mean_n
    {
        Some(format!(
            "mean pocket collision force {:.2} N above {factor} times the first epoch's {:.2} N",
            now.pocket_force_mean_n, first.pocket_force_mean_n
        ))
    } else {
        None
    }
}

/// Write the checkpoint (atomically), this epoch's worn meshes and the summary.
fn checkpoint(model: &Model, out: &Path, progress: &Progress) -> Result<(), CosimError> {
    let io = |path: &Path, e: &dyn std::fmt::Display| CosimError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
    let dir = out
        .join("meshes")
        .join(format!("epoch-{:03}", progress.epoch));
    std::fs::create_dir_all(&dir).map_err(|e| io(&dir, &e))?;
    for (j, m) in progress.surfaces.pockets.iter().enumerate() {
        let path = dir.join(format!("pocket-{j:02}.obj"));
        mesh::write_obj(
            &path,
            m,
            &format!(
                "worn pocket {j} after epoch {} ({:.4} h), pocket frame, at rest",
                progress.epoch, progress.hours
            ),
        )
        .map_err(|e| io(&path, &e))?;
    }
    let path = dir.join("guide.obj");
    mesh::write_obj(
        &path,
        &progress.surfaces.guide,
        &format!(
            "worn guide surface after epoch {} ({:.4} h), cage frame, at rest",
            progress.epoch, progress.hours
        ),
    )
    .map_err(|e| io(&path, &e))?;
    write_atomic(
        &out.join("checkpoint.json"),
        &serde_json::to_string(progress).map_err(|e| io(out, &e))?,
    )?;
    write_atomic(
        &out.join("summary.json"),
        &serde_json::to_string_pretty(&progress.summary(model)).map_err(|e| io(out, &e))?,
    )
}

/// Write a file whole ([`crate::files::write_whole`]).
fn write_atomic(path: &Path, text: &str) -> Result<(), CosimError> {
    crate::files::write_whole(path, text).map_err(|e| CosimError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}

/// The loop state of an earlier run in `out`.
pub fn resume(out: &Path) -> Result<Progress, CosimError> {
    let path = out.join("checkpoint.json");
    let text = std::fs::read_to_string(&path).map_err(|e| CosimError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    serde_json::from_str(&text).map_err(|e| CosimError::Io {
        path: path.display().to_string(),
        reason: format!("not a cagewear checkpoint: {e}"),
    })
}

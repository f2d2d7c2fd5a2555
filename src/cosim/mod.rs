//! The outer, slow-time loop: wear epochs over the duty cycle, with the worn geometry fed back.
//!
//! An epoch: the fast loop at the current duty segment's operating point on the current (worn)
//! cage surfaces, until the wear rates settle (or the scenario's revolution limit); then a slow
//! step `dt` chosen so that no vertex wears deeper than `max_depth_fraction_of_clearance` of
//! the current clearance (pocket clearance for pocket vertices, land clearance for land
//! vertices), and so that no step crosses a duty-segment boundary; the map's depths times `dt`
//! are removed from the meshes ([`removal`]), the clearances measured again ([`measure`]), and
//! the next epoch starts from the last one's end state (or from the quasi-static start when the
//! operating point changes). Ball and race wear are tracked as volumes.
//!
//! **Life**: the first criterion of `[cosim.life]` reached (its time interpolated linearly
//! within the epoch that crossed it); when the duty cycle (or `max_epochs`) ends first, each
//! criterion is extrapolated from its trend over the recent epochs ([`life`]), with a 95 %
//! interval, and the summary says so.
//! **Instability onset**: the first epoch whose cage verdict is unstable after a stable one,
//! or whose mean pocket collision force exceeds `collision_force_growth_factor` times the
//! first epoch's ([`crate::stability`] documents the verdict).
//! **Checkpoints**: after every epoch, `DIR/checkpoint.json` (the whole loop state, written to a
//! temporary file and renamed, so a reader never sees half of it), the worn meshes of that
//! epoch as OBJ, and `DIR/summary.json`. `--resume DIR` goes on from the last complete epoch;
//! a run killed at any moment loses at most the epoch in progress.

pub mod life;
pub mod measure;
pub mod removal;

use crate::dynamics::observe::Sink;
use crate::dynamics::{DynamicsError, Setup, State};
use crate::geometry::at_speed::{CageSurfaces, RestSurfaces, SurfacesError};
use crate::geometry::mesh::{self, Mesh};
use crate::model::{Model, OperatingPoint};
use crate::observed::run_observed;
use crate::stability::Stability;
use crate::wear::map::{WearMap, WearMapSink};
use crate::wear::rates::WearRates;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

const HOUR: f64 = 3600.0;

#[derive(Debug, thiserror::Error)]
pub enum CosimError {
    #[error("epoch {epoch}: fast loop: {source}")]
    Dynamics { epoch: u32, source: DynamicsError },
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
    pub segment: String,
    /// Wear time at the start and end of the epoch's slow step, h.
    pub start_hours: f64,
    pub end_hours: f64,
    pub shaft_revolutions: f64,
    /// Simulated time of the epoch's fast loop, s (0 in checkpoints older than recordings).
    #[serde(default)]
    pub simulated_time_s: f64,
    pub wall_time_s: f64,
    /// Diametral clearances at the start of the epoch, at rest, m: pocket (circumferential;
    /// mean and largest over pockets) and land.
    pub pocket_clearance_mean_m: f64,
    pub pocket_clearance_max_m: f64,
    pub land_clearance_m: f64,
    /// The diametral land clearance at speed, m: the cage as made, grown at its running speed,
    /// plus what wear has opened at rest since the first epoch; the first epoch's is the one
    /// `check` and `dynamics` report. The fast loop's contacts see the worn meshes
    /// themselves; its stability metrics (the orbit's eccentricity and spread) are scaled by
    /// this clearance.
    #[serde(default)]
    pub operating_land_clearance_m: f64,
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
}

impl EpochRecord {
    /// The deepest wear anywhere on the cage (pockets and land) after the epoch, m.
    pub fn deepest_wear_m(&self) -> f64 {
        self.max_pocket_depth_m.max(self.max_land_depth_m)
    }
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

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Life {
    pub criterion: String,
    pub hours: f64,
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

/// The whole state of the loop: what a checkpoint holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Progress {
    pub epoch: u32,
    pub hours: f64,
    /// Index into the flattened duty cycle (segments times repeats) and hours done in it.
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
    /// The last epoch's end state and the segment it ran at.
    pub last_state: Option<(usize, State)>,
    /// The cage's mean speed in the last epoch, rad/s: the next epoch at the same operating
    /// point grows the cage at it.
    #[serde(default)]
    pub cage_speed_rad_s: Option<f64>,
    pub records: Vec<EpochRecord>,
    pub life: Option<Life>,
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
    pub epochs: &'a [EpochRecord],
    pub life: &'a Option<Life>,
    pub instability_onset: &'a Option<Onset>,
    pub finished: bool,
}

/// The duty cycle flattened: segments in order, repeated; one segment at `[operating]` for
/// `default_duration_h` when the scenario gives none.
pub fn duty_cycle(model: &Model) -> Vec<Segment> {
    let c = &model.cosim;
    let o = &model.operating;
    let base: Vec<Segment> = if c.duty_cycle.is_empty() {
        vec![Segment {
            name: "operating point".into(),
            duration_h: c.default_duration_h,
            operating: *o,
        }]
    } else {
        c.duty_cycle
            .iter()
            .map(|s| Segment {
                name: s.name.clone(),
                duration_h: s.duration_h,
                operating: o.for_segment(s),
            })
            .collect()
    };
    (0..c.repeat_duty_cycle)
        .flat_map(|_| base.clone())
        .collect()
}

impl Progress {
    /// The start: the cage as made, nothing worn.
    pub fn start(model: &Model) -> Result<Self, CosimError> {
        let surfaces = CageSurfaces::as_made(model)?;
        Ok(Self {
            epoch: 0,
            hours: 0.0,
            segment: 0,
            segment_hours: 0.0,
            pocket_depths: surfaces
                .pockets
                .iter()
                .map(|m| vec![0.0; m.vertices.len()])
                .collect(),
            land_depths: vec![0.0; surfaces.guide.vertices.len()],
            surfaces,
            cage_worn_volume_m3: 0.0,
            balls_worn_volume_m3: 0.0,
            inner_race_worn_volume_m3: 0.0,
            outer_race_worn_volume_m3: 0.0,
            last_state: None,
            cage_speed_rad_s: None,
            records: Vec::new(),
            life: None,
            instability_onset: None,
            finished: false,
            recording_id: new_recording_id(),
        })
    }
}

/// What the loop tells its caller (output files, progress, the terminal).
pub trait Observer {
    /// The sink for the fast loop of `epoch`, about to run `revolutions` on `setup`.
    fn fast_loop(&mut self, epoch: u32, setup: &Setup, revolutions: f64) -> &mut dyn Sink;
    /// The epoch whose record is last in `progress` is done and checkpointed.
    fn epoch_done(&mut self, model: &Model, progress: &Progress) -> Result<(), String>;
}

/// Run (or go on with) the loop, writing checkpoints, meshes and the summary into `out`;
/// `observer` sees every epoch's samples and every finished epoch. An epoch's stages, in order:
/// the fast loop, the clearances, the slow step, the removal, the record, the verdicts
/// (onset, life), the files.
pub fn run(
    model: &Model,
    out: &Path,
    mut progress: Progress,
    observer: &mut dyn Observer,
) -> Result<Progress, CosimError> {
    let segments = duty_cycle(model);
    let cosim = &model.cosim;
    while !progress.finished {
        if progress.segment >= segments.len() || progress.epoch >= cosim.max_epochs {
            finish_extrapolated(model, &mut progress);
            break;
        }
        let epoch = progress.epoch + 1;
        let segment = &segments[progress.segment];
        let wall = std::time::Instant::now();
        let clearances = Clearances::measure(model, &progress.surfaces);
        let fast = fast_loop(model, &progress, &clearances, segment, epoch, observer)?;
        let depth_rates = DepthRates::new(&progress.surfaces, fast.maps.map());
        let segment_left = (segment.duration_h - progress.segment_hours) * HOUR;
        let dt = slow_step(
            model,
            &progress,
            &depth_rates,
            &clearances,
            fast.rates.cage_total,
            segment_left,
        );
        let start_hours = progress.hours;
        remove(
            model,
            &mut progress,
            segment,
            &fast,
            &depth_rates,
            dt,
            epoch,
        )?;
        let record = EpochRecord {
            epoch,
            segment: segment.name.clone(),
            start_hours,
            wall_time_s: wall.elapsed().as_secs_f64(),
            ..epoch_record(model, &progress, &fast, &clearances)
        };
        detect_onset(model, &mut progress, &record);
        progress.records.push(record);
        check_life(model, &mut progress);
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

/// What an epoch's fast loop leaves for the slow step.
struct FastLoop {
    /// The operating (at speed) diametral land clearance it ran with, opened by the land's
    /// wear, m.
    land_clearance: f64,
    report: crate::dynamics::RunReport,
    end: State,
    rates: WearRates,
    converged: bool,
    stability: Stability,
    maps: WearMapSink,
}

/// The fast loop of `epoch` at `segment`'s operating point on the current (worn) surfaces:
/// it continues the last epoch's motion when the operating point has not changed, and
/// restarts from the quasi-static equilibrium when it has. The run's clock and worn volumes
/// start at 0.
fn fast_loop(
    model: &Model,
    progress: &Progress,
    clearances: &Clearances,
    segment: &Segment,
    epoch: u32,
    observer: &mut dyn Observer,
) -> Result<FastLoop, CosimError> {
    let op = segment.operating;
    // The cage grows at the speed it ran at in the last epoch when the motion continues.
    let continues = matches!(&progress.last_state, Some((s, _)) if *s == progress.segment);
    let cage_speed = progress.cage_speed_rad_s.filter(|_| continues);
    let mut setup = Setup::with_surfaces(model, &op, &progress.surfaces, cage_speed)
        .map_err(|source| CosimError::Dynamics { epoch, source })?;
    // The operating land clearance the cage's orbit is measured against: as made at speed,
    // opened by what wear has removed from the land since the first epoch (measured at rest).
    // The contacts themselves run on the worn surfaces.
    let as_made_land = progress
        .records
        .first()
        .map_or(clearances.land, |r| r.land_clearance_m);
    setup.land_clearance += clearances.land - as_made_land;
    let mut start = match &progress.last_state {
        Some((_, state)) if continues => state.clone(),
        _ => setup.start.clone(),
    };
    start.time = 0.0;
    start.wear = crate::dynamics::state::Wear::zero(model.balls.count);
    let revolutions = model.run.revolutions;
    let sink = observer.fast_loop(epoch, &setup, revolutions);
    let observed = run_observed(model, &setup, &start, revolutions, sink);
    let (report, end) = observed
        .outcome
        .map_err(|source| CosimError::Dynamics { epoch, source })?;
    Ok(FastLoop {
        land_clearance: setup.land_clearance,
        report,
        end,
        rates: observed.wear.rates(),
        converged: observed.wear.convergence().converged,
        stability: observed.stability.stability(),
        maps: observed.maps,
    })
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
            .iter()
            .map(|m| pocket_clearance(model, m))
            .collect();
        // The land's stretches in the cage frame: the cage centred on the ring.
        let land = model.guide_land();
        Self {
            pocket_mean: pockets.iter().sum::<f64>() / pockets.len() as f64,
            pocket_max: pockets.iter().cloned().fold(f64::NAN, f64::max),
            land: measure::land_clearance(
                &surfaces.guide,
                &land.stretches,
                land.diameter,
                land.inner,
            ),
        }
    }
}

/// Worn-depth rates per vertex (m/s) of every pocket and of the guiding surface, from the fast
/// loop's per-face map.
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
            .iter()
            .zip(&rates.pockets)
            .map(|(m, r)| pocket_clearance(model, &worn_mesh(m, r, dt)))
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
/// state: depths, worn volumes, the clock, the segment, the end state, the epoch count.
fn remove(
    model: &Model,
    progress: &mut Progress,
    segment: &Segment,
    fast: &FastLoop,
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
    let volumes = &fast.rates;
    progress.cage_worn_volume_m3 += volumes.cage_total * dt;
    progress.balls_worn_volume_m3 += volumes.balls.iter().sum::<f64>() * dt;
    progress.inner_race_worn_volume_m3 += volumes.inner_race * dt;
    progress.outer_race_worn_volume_m3 += volumes.outer_race * dt;
    progress.hours += dt / HOUR;
    progress.segment_hours += dt / HOUR;
    progress.surfaces = worn;
    progress.last_state = Some((progress.segment, fast.end.clone()));
    progress.cage_speed_rad_s = Some(fast.stability.speed_mean_rad_s);
    if progress.segment_hours >= segment.duration_h * (1.0 - 1e-9) {
        progress.segment += 1;
        progress.segment_hours = 0.0;
    }
    progress.epoch = epoch;
    Ok(())
}

/// The epoch's record from the loop state after its removal (the epoch number, segment, start
/// and wall time left for the caller).
fn epoch_record(
    model: &Model,
    progress: &Progress,
    fast: &FastLoop,
    clearances: &Clearances,
) -> EpochRecord {
    EpochRecord {
        epoch: 0,
        segment: String::new(),
        start_hours: 0.0,
        end_hours: progress.hours,
        shaft_revolutions: fast.report.shaft_revolutions,
        simulated_time_s: fast.report.simulated_time_s,
        wall_time_s: 0.0,
        pocket_clearance_mean_m: clearances.pocket_mean,
        pocket_clearance_max_m: clearances.pocket_max,
        land_clearance_m: clearances.land,
        operating_land_clearance_m: fast.land_clearance,
        wear_rates_m3_s: fast.rates.clone(),
        wear_converged: fast.converged,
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
        stability: StabilityRecord::from(&fast.stability),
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
/// past the scenario's factor of the first epoch's.
fn detect_onset(model: &Model, progress: &mut Progress, record: &EpochRecord) {
    if progress.instability_onset.is_some() {
        return;
    }
    let Some(first) = progress.records.first() else {
        return;
    };
    let factor = model.cosim.instability.collision_force_growth_factor;
    let was_stable = progress.records.iter().any(|r| r.stability.stable);
    let reason = if was_stable && !record.stability.stable {
        let from = progress
            .records
            .last()
            .and_then(|r| r.stability.regime)
            .map_or("stable".to_string(), |r| r.to_string());
        Some(format!(
            "the cage's regime turned from {from} to erratic ({})",
            record.stability.criterion
        ))
    } else if first.stability.pocket_force_mean_n > 0.0
        && record.stability.pocket_force_mean_n > factor * first.stability.pocket_force_mean_n
    {
        Some(format!(
            "mean pocket collision force {:.2} N above {factor} times the first epoch's {:.2} N",
            record.stability.pocket_force_mean_n, first.stability.pocket_force_mean_n
        ))
    } else {
        None
    };
    if let Some(reason) = reason {
        progress.instability_onset = Some(Onset {
            epoch: record.epoch,
            hours: record.start_hours,
            pocket_clearance_m: record.pocket_clearance_max_m,
            reason,
        });
    }
}

/// Stop at the first life criterion reached; its time interpolated within the epoch.
fn check_life(model: &Model, progress: &mut Progress) {
    let life = &model.cosim.life;
    let Some(last) = progress.records.last() else {
        return;
    };
    let clearance_now = progress
        .surfaces
        .pockets
        .iter()
        .map(|m| pocket_clearance(model, m))
        .fold(f64::NAN, f64::max);
    let depth_now = last.deepest_wear_m();
    let previous_depth = progress
        .records
        .iter()
        .rev()
        .nth(1)
        .map_or(0.0, EpochRecord::deepest_wear_m);
    let previous_volume = progress
        .records
        .iter()
        .rev()
        .nth(1)
        .map_or(0.0, |r| r.cage_worn_volume_m3);
    let (h0, h1) = (last.start_hours, last.end_hours);
    let cross = |before: f64, after: f64, limit: f64| -> Option<f64> {
        (after >= limit && after > before)
            .then(|| h0 + (h1 - h0) * ((limit - before) / (after - before)).clamp(0.0, 1.0))
    };
    let mut reached: Vec<(String, f64)> = Vec::new();
    if let Some(limit) = life.pocket_clearance_limit_mm {
        if let Some(h) = cross(last.pocket_clearance_max_m, clearance_now, limit * 1e-3) {
            reached.push(("pocket clearance limit".into(), h));
        }
    }
    if let Some(limit) = life.max_wear_depth_mm {
        if let Some(h) = cross(previous_depth, depth_now, limit * 1e-3) {
            reached.push(("maximum wear depth".into(), h));
        }
    }
    if let Some(limit) = life.lubricant_volume_budget_mm3 {
        if let Some(h) = cross(previous_volume, progress.cage_worn_volume_m3, limit * 1e-9) {
            reached.push(("lubricant volume budget".into(), h));
        }
    }
    if let Some(limit) = life.min_wall_thickness_mm {
        // A thinning wall crosses its limit downwards: the same rule on the negated values.
        let previous_wall = progress
            .records
            .iter()
            .rev()
            .nth(1)
            .map_or(last.min_wall_thickness_m + f64::MIN_POSITIVE, |r| {
                r.min_wall_thickness_m
            });
        if let Some(h) = cross(-previous_wall, -last.min_wall_thickness_m, -limit * 1e-3) {
            reached.push(("minimum wall thickness".into(), h));
        }
    }
    if let Some((criterion, hours)) = reached.into_iter().min_by(|a, b| a.1.total_cmp(&b.1)) {
        progress.life = Some(Life {
            criterion,
            hours,
            extrapolated: false,
            trend_epochs: None,
            hours_low: None,
            hours_high: None,
        });
        progress.finished = true;
    }
}

/// The duty cycle (or the epoch limit) ended before any criterion: extrapolate each from its
/// trend over the recent epochs ([`life`]), the earliest crossing the life, with its 95 %
/// interval.
fn finish_extrapolated(model: &Model, progress: &mut Progress) {
    progress.finished = true;
    let limits = &model.cosim.life;
    let recent = &progress.records[life::recent(progress.records.len())];
    // Each criterion: its quantity per epoch (rising towards the limit) and the limit.
    let mut criteria: Vec<(&str, Vec<(f64, f64)>, f64)> = Vec::new();
    if let Some(limit) = limits.pocket_clearance_limit_mm {
        // Measured at each epoch's start, before its removal.
        let points = recent
            .iter()
            .map(|r| (r.start_hours, r.pocket_clearance_max_m));
        criteria.push(("pocket clearance limit", points.collect(), limit * 1e-3));
    }
    if let Some(limit) = limits.max_wear_depth_mm {
        let points = recent.iter().map(|r| (r.end_hours, r.deepest_wear_m()));
        criteria.push(("maximum wear depth", points.collect(), limit * 1e-3));
    }
    if let Some(limit) = limits.lubricant_volume_budget_mm3 {
        let points = recent.iter().map(|r| (r.end_hours, r.cage_worn_volume_m3));
        criteria.push(("lubricant volume budget", points.collect(), limit * 1e-9));
    }
    if let Some(limit) = limits.min_wall_thickness_mm {
        // A thinning wall: the negated thickness rises towards the negated limit.
        let points = recent
            .iter()
            .map(|r| (r.end_hours, -r.min_wall_thickness_m));
        criteria.push(("minimum wall thickness", points.collect(), -limit * 1e-3));
    }
    progress.life = criteria
        .into_iter()
        .filter_map(|(name, points, limit)| {
            let trend = life::trend(&points)?;
            let (hours, low, high) = life::crossing(&trend, limit)?;
            Some(Life {
                criterion: name.to_string(),
                hours,
                extrapolated: true,
                trend_epochs: Some(trend.points),
                hours_low: Some(low),
                hours_high: high,
            })
        })
        .min_by(|a, b| a.hours.total_cmp(&b.hours));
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
    let summary = CosimSummary {
        scenario: &model.name,
        epochs: &progress.records,
        life: &progress.life,
        instability_onset: &progress.instability_onset,
        finished: progress.finished,
    };
    write_atomic(
        &out.join("summary.json"),
        &serde_json::to_string_pretty(&summary).map_err(|e| io(out, &e))?,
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

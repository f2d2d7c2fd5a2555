//! `summary.json` of the `dynamics` command: the statistics, cage stability, wear rates and
//! wear maps of one observed fast-loop run ([`run_observed`]), in typed sections. Keys carry
//! their unit as a suffix, as every output's do.
//!
//! [`run_observed`]: crate::observed::run_observed

use crate::dynamics::integrator::Method;
use crate::dynamics::observe::Fanout;
use crate::dynamics::{DynamicsError, RunReport, Setup};
use crate::model::Model;
use crate::observed::Observed;
use crate::observed::summary::{BallSummary, PowerSummary};
use crate::stability::Stability;
use crate::stability::force_balance::ForceBalance;
use crate::wear::map::{WearMap, WearMapSink};
use crate::wear::rates::{Convergence, WearRates};
use serde::Serialize;

/// The whole summary. A run that failed still has one, of what it saw before the failure:
/// the fields that need the run's end (its length, the integrator's counts) are then `null`.
#[derive(Debug, Clone, Serialize)]
pub struct DynamicsSummary {
    /// The scenario's name.
    pub scenario: String,
    /// Simulated time, s; `null` when the run failed.
    pub simulated_time_s: Option<f64>,
    /// Shaft revolutions simulated; `null` when the run failed.
    pub shaft_revolutions: Option<f64>,
    /// Wall-clock time of the setup, the run and closing the recordings, s.
    pub wall_time_s: f64,
    /// The start-up transient the statistics leave out, shaft revolutions.
    pub transient_revolutions: f64,
    /// Samples after the transient (the statistics' count), dimensionless.
    pub samples_after_transient: u64,
    /// The integrator's work; `null` when the run failed.
    pub integrator: Option<IntegratorSummary>,
    /// Per ball, means and standard deviations after the transient (units in the keys).
    pub balls: Vec<BallSummary>,
    /// Mean friction power after the transient by interface, and their total, W.
    pub power_loss_w: PowerSummary,
    /// Time-averaged volumetric wear rates after the transient, per element, m^3/s.
    pub wear_rates_m3_s: WearRates,
    /// Whether those rates settled over the last convergence window (times in s).
    pub wear_converged: Convergence,
    /// The wear maps' figures.
    pub wear_maps: WearMapsSummary,
    /// The inner race's motion.
    pub inner_race: InnerRaceSummary,
    /// The cage's motion, contacts and stability.
    pub cage: CageSummary,
}

/// The integrator's step statistics over the run.
#[derive(Debug, Clone, Serialize)]
pub struct IntegratorSummary {
    /// The integration method.
    pub method: Method,
    /// Accepted steps, count.
    pub steps: u64,
    /// Rejected trial steps, count.
    pub rejected_steps: u64,
    /// Right-hand-side evaluations of the integration, count.
    pub rhs_evaluations: u64,
    /// Jacobian evaluations of the linearly implicit method (0 for the explicit pairs), count.
    pub jacobian_evaluations: u64,
    /// Smallest accepted step, s.
    pub min_step_s: f64,
    /// Largest accepted step, s.
    pub max_step_s: f64,
    /// Samples recorded, count (each from the derivative the next step starts from: no
    /// evaluation of its own but the run's last, counted in `rhs_evaluations`).
    pub samples: u64,
}

/// The wear maps reduced to figures: the deepest wear on each pocket and on the cage's guiding
/// surface (against the land), and the maps' integrals, which equal the interfaces' volumetric
/// rates over the same time.
#[derive(Debug, Clone, Serialize)]
pub struct WearMapsSummary {
    /// Time the maps average over, s.
    pub averaged_over_s: f64,
    /// Per pocket, the largest worn-depth rate of a face, m/s.
    pub pocket_max_depth_rate_m_s: Vec<f64>,
    /// The largest worn-depth rate of a face of the guiding surface, m/s.
    pub land_max_depth_rate_m_s: f64,
    /// Per pocket, the worn-depth rate integrated over its faces, m^3/s.
    pub pocket_volume_rate_from_map_m3_s: Vec<f64>,
    /// The guiding surface's worn-depth rate integrated over its faces, m^3/s.
    pub land_volume_rate_from_map_m3_s: f64,
}

/// The inner race after the transient.
#[derive(Debug, Clone, Serialize)]
pub struct InnerRaceSummary {
    /// Mean position of its centre (x axial; y, z radial: along +y is along a radial load at
    /// angle 0), bearing frame, m.
    pub position_mean_m: [f64; 3],
}

/// The cage after the transient: its mass and operating clearance, then its motion, its
/// contacts and the stability verdict ([`Stability`], flattened into the same section).
#[derive(Debug, Clone, Serialize)]
pub struct CageSummary {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Diametral clearance between its guiding surface and the land at the start, at speed, m:
    /// the designed cage's, opened by what a worn or measured guide mesh measures beyond the
    /// designed one at rest (`dynamics::Setup::with_surfaces`).
    pub operating_land_clearance_diametral_m: f64,
    /// Centrifugal radial growth of its bore at the starting speed, m.
    pub bore_growth_m: f64,
    #[serde(flatten)]
    pub motion: Stability,
    /// The time-mean force balance in the whirl's frame, and the pocket forces' and orbital
    /// speeds' patterns around the load ([`ForceBalance`]).
    pub force_balance: ForceBalance,
}

impl DynamicsSummary {
    /// The fast loop of `model` at `setup`'s operating point from its quasi-static start for
    /// `revolutions`, every standard observer on and nothing recorded: its summary (its wall
    /// time measured), or the failure.
    pub fn of_run(model: &Model, setup: &Setup, revolutions: f64) -> Result<Self, DynamicsError> {
        let wall = std::time::Instant::now();
        let observed = super::run_observed(
            model,
            setup,
            &setup.start,
            revolutions,
            &mut Fanout { sinks: vec![] },
        );
        let summary = Self::new(model, setup, &observed, wall.elapsed().as_secs_f64());
        observed.outcome.map(|_| summary)
    }

    /// The summary of `observed`, a run of `model` from `setup` that took `wall_time_s`.
    pub fn new(model: &Model, setup: &Setup, observed: &Observed, wall_time_s: f64) -> Self {
        let report: Option<&RunReport> = observed.outcome.as_ref().ok().map(|(r, _)| r);
        let statistics = observed.stats.statistics();
        Self {
            scenario: model.name.clone(),
            simulated_time_s: report.map(|r| r.simulated_time_s),
            shaft_revolutions: report.map(|r| r.shaft_revolutions),
            wall_time_s,
            transient_revolutions: model.run.transient_revolutions,
            samples_after_transient: statistics.samples,
            integrator: report.map(IntegratorSummary::new),
            balls: statistics.balls,
            power_loss_w: statistics.power_loss_w,
            wear_rates_m3_s: observed.wear.rates(),
            wear_converged: observed.wear.convergence(),
            wear_maps: WearMapsSummary::new(&observed.maps),
            inner_race: InnerRaceSummary {
                position_mean_m: statistics.inner_race_position_mean_m,
            },
            cage: CageSummary::new(
                model,
                setup,
                &observed.stability.stability(),
                observed.force_balance.balance(),
            ),
        }
    }
}

impl IntegratorSummary {
    fn new(r: &RunReport) -> Self {
        let i = &r.integrator;
        Self {
            method: r.method,
            steps: i.steps,
            rejected_steps: i.rejected_steps,
            rhs_evaluations: i.rhs_evaluations,
            jacobian_evaluations: i.jacobian_evaluations,
            min_step_s: i.min_step_s,
            max_step_s: i.max_step_s,
            samples: r.samples,
        }
    }
}

impl WearMapsSummary {
    fn new(maps: &WearMapSink) -> Self {
        let m = maps.map();
        // Maps that averaged over no time (a run that failed within the transient) give rates
        // of 0, not NaN.
        let t = m.time.max(f64::MIN_POSITIVE);
        let deepest = |d: &[f64]| d.iter().cloned().fold(0.0, f64::max) / t;
        Self {
            averaged_over_s: m.time,
            pocket_max_depth_rate_m_s: m.pockets.iter().map(|d| deepest(d)).collect(),
            land_max_depth_rate_m_s: deepest(&m.land),
            pocket_volume_rate_from_map_m3_s: m
                .pockets
                .iter()
                .zip(&maps.pocket_areas)
                .map(|(d, a)| WearMap::volume(d, a) / t)
                .collect(),
            land_volume_rate_from_map_m3_s: WearMap::volume(&m.land, &maps.land_areas) / t,
        }
    }
}

impl CageSummary {
    fn new(model: &Model, setup: &Setup, s: &Stability, force_balance: ForceBalance) -> Self {
        Self {
            mass_kg: model.cage_body.mass,
            operating_land_clearance_diametral_m: setup.land_clearance,
            bore_growth_m: setup.cage_growth.bore_shift_m,
            motion: s.clone(),
            force_balance,
        }
    }
}

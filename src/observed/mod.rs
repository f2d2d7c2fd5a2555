//! A fast-loop run with every standard observer: the summary statistics ([`summary`]), the
//! cage stability ([`crate::stability`]), the time-averaged wear rates and the wear maps
//! ([`crate::wear`]); optionally continued window by window until the wear rates settle. The
//! `dynamics` command and each wear epoch of the outer loop run this.

pub mod accuracy_guard;
pub mod dynamics_summary;
pub mod summary;

use crate::dynamics::observe::{Fanout, Sink};
use crate::dynamics::{DynamicsError, RunLength, RunReport, Setup, State, run};
use crate::model::Model;
use crate::stability::StabilitySink;
use crate::stability::force_balance::ForceBalanceSink;
use crate::stability::regime::Thresholds;
use crate::wear::map::WearMapSink;
use crate::wear::rates::WearRatesSink;
use summary::SummarySink;

/// The observers of a run and how it ended.
pub struct Observed {
    /// The report and end state, or the failure (the observers keep what came before it).
    pub outcome: Result<(RunReport, State), DynamicsError>,
    pub stats: SummarySink,
    pub stability: StabilitySink,
    pub force_balance: ForceBalanceSink,
    pub wear: WearRatesSink,
    pub maps: WearMapSink,
}

/// The shaft period of the run's operating point, s.
pub fn shaft_period(setup: &Setup) -> f64 {
    2.0 * std::f64::consts::PI / setup.params.operating.shaft_speed.abs()
}

/// The quasi-static (kinematic) balls' orbital speeds relative to their mean, and the
/// excursion against the cage of a ball following that speed for its place in the load zone
/// ([`crate::stability::force_balance::excursion`]), m.
fn kinematic_pattern(solution: &crate::quasi_static::Solution, load_speed: f64) -> (f64, Vec<f64>) {
    use crate::stability::force_balance::{excursion, first_harmonic};
    let balls = &solution.ball_states;
    let mean = solution.mean_orbital_speed();
    if balls.is_empty() || mean == 0.0 {
        return (0.0, Vec::new());
    }
    let relative: Vec<f64> = balls
        .iter()
        .map(|b| b.speeds.orbital / mean - 1.0)
        .collect();
    let radius = balls.iter().map(|b| b.centre[1]).sum::<f64>() / balls.len() as f64;
    (
        excursion(first_harmonic(&relative), mean, radius, load_speed),
        relative,
    )
}

/// The longest a run of `revolutions` can go on (to `run.max_revolutions` when it runs until
/// the wear rates settle), in shaft revolutions.
pub fn longest_run(model: &Model, revolutions: f64) -> f64 {
    let r = &model.run;
    if r.until_wear_converged {
        revolutions.max(r.max_revolutions)
    } else {
        revolutions
    }
}

/// Run from `start` (its time taken as the run's zero) for `revolutions`, then, when the
/// scenario's `run.until_wear_converged` says so, one convergence window at a time until every
/// wear rate has settled or `run.max_revolutions` is reached. `extra` sees every sample too
/// (the output files, a progress bar).
pub fn run_observed(
    model: &Model,
    setup: &Setup,
    start: &State,
    revolutions: f64,
    extra: &mut dyn Sink,
) -> Observed {
    let run_settings = &model.run;
    let period = shaft_period(setup);
    let length = RunLength {
        revolutions,
        transient_revolutions: run_settings.transient_revolutions,
        samples_per_revolution: model.output.samples_per_revolution,
    };
    let t0 = start.time;
    let transient_end = t0 + run_settings.transient_revolutions * period;
    let z = model.balls.count;
    let instability = &model.cosim.instability;
    let op = &setup.params.operating;
    // The patterns round the load are measured from its actual direction.
    let load = op.load_direction();
    let mut stats = SummarySink::new(z, transient_end);
    let mut stability = StabilitySink::new(
        z,
        transient_end,
        period,
        Thresholds {
            spread_limit: instability.orbit_radius_spread_limit,
            collision_growth_limit: instability.collision_force_growth_factor,
        },
        0.5 * setup.land_clearance,
        load.speed,
    );
    let (kinematic_excursion, kinematic_speeds) =
        kinematic_pattern(&setup.quasi_static, load.speed);
    let mut force_balance = ForceBalanceSink::new(
        transient_end,
        model.cage_body.mass,
        load,
        op.shaft_speed,
        model.cage.pocket_clearance,
        kinematic_excursion,
        kinematic_speeds,
    );
    let mut wear = WearRatesSink::new(
        z,
        transient_end,
        run_settings.wear_convergence_window_revolutions * period,
        run_settings.wear_convergence_tolerance,
    );
    let mut maps = WearMapSink::new(
        &setup.surfaces.pocket_meshes,
        &setup.surfaces.guide_mesh,
        setup.params.pocket.semi_axes_at_1n,
        transient_end,
    );
    // One run window (the first, then each convergence window), seen by every sink.
    let mut run_window = |stats: &mut SummarySink,
                          stability: &mut StabilitySink,
                          force_balance: &mut ForceBalanceSink,
                          wear: &mut WearRatesSink,
                          maps: &mut WearMapSink,
                          from: &State,
                          length: &RunLength| {
        let mut all = Fanout {
            sinks: vec![stats, stability, force_balance, wear, maps, &mut *extra],
        };
        run(model, setup, from, length, &mut all)
    };
    let mut outcome = run_window(
        &mut stats,
        &mut stability,
        &mut force_balance,
        &mut wear,
        &mut maps,
        start,
        &length,
    );
    while let Ok((report, end)) = &outcome {
        let done = (end.time - t0) / period;
        if !run_settings.until_wear_converged
            || wear.convergence().converged
            || done >= run_settings.max_revolutions * (1.0 - 1e-9)
        {
            break;
        }
        let more = RunLength {
            revolutions: run_settings
                .wear_convergence_window_revolutions
                .min(run_settings.max_revolutions - done),
            ..length
        };
        let previous = report.clone();
        outcome = run_window(
            &mut stats,
            &mut stability,
            &mut force_balance,
            &mut wear,
            &mut maps,
            end,
            &more,
        )
        .map(|(r, e)| (previous.followed_by(&r), e));
    }
    Observed {
        outcome,
        stats,
        stability,
        force_balance,
        wear,
        maps,
    }
}

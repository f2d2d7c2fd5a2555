//! `dynamics`: one fast-loop run at the scenario's operating point.

use super::{Failure, say_written, write, write_resolved_scenario};
use cagewear::dynamics;
use cagewear::dynamics::observe::Fanout;
use cagewear::model::Model;
use cagewear::observed::dynamics_summary::DynamicsSummary;
use cagewear::output::plots;
use cagewear::output::progress::Bars;
use cagewear::output::recorder::{self, Recorder};
use cagewear::scenario::LoadedScenario;
use cagewear::wear::map::WearMapSink;
use cagewear::wear::rates::WearRatesSink;
use std::fmt::Write as _;
use std::path::Path;

/// The revolutions a run of `loaded` simulates: `revolutions` when given (it must exceed the
/// transient), else the scenario's `run.revolutions`.
pub fn revolutions(loaded: &LoadedScenario, revolutions: Option<f64>) -> Result<f64, Failure> {
    let run = &loaded.scenario.run;
    match revolutions {
        Some(n) if n.is_finite() && n > run.transient_revolutions => Ok(n),
        Some(n) => Err(Failure::input(format!(
            "--revolutions {n}: must be a finite number above run.transient_revolutions = {}",
            run.transient_revolutions
        ))),
        None => Ok(run.revolutions),
    }
}

/// `dynamics`: the fast loop at the scenario's operating point; writes `summary.json` and the
/// resolved scenario into `out`. On a numerical failure it still writes the summary of what ran
/// and `failure.json` with the diagnostic and the last good state. `print`: the closing report
/// on stdout (a sweep's cases run without it).
pub fn dynamics(
    loaded: &LoadedScenario,
    out: &Path,
    revolutions: Option<f64>,
    quiet: bool,
    print: bool,
) -> Result<(), Failure> {
    let model = Model::from_loaded(loaded);
    let run = &loaded.scenario.run;
    let revolutions = self::revolutions(loaded, revolutions)?;
    let scenario_text = write_resolved_scenario(loaded, out)?;

    let wall = std::time::Instant::now();
    let setup = dynamics::Setup::new(&model, &model.operating).map_err(|e| match e {
        // A mesh file the scenario names that is not a valid surface is bad input.
        dynamics::DynamicsError::Surfaces(_) => Failure::input(e),
        _ => Failure::run(e),
    })?;
    let period = cagewear::observed::shaft_period(&setup);
    let mut recorder = Recorder::create(
        out,
        &model,
        &setup.surfaces.at_rest,
        &scenario_text,
        &format!("cagewear-dynamics-{}", std::process::id()),
        recorder::Start::New,
    )
    .map_err(Failure::run)?;
    recorder.begin_run(recorder::RunInfo {
        epoch: 0,
        segment: None,
        transient_end: run.transient_revolutions * period,
        period,
        land_clearance_radial: 0.5 * setup.land_clearance,
        load_angle_at_zero: setup.params.operating.radial_load_angle,
    });
    let mut bars = Bars::new(quiet, None);
    bars.begin_run(cagewear::observed::longest_run(&model, revolutions), period);
    let observed = cagewear::observed::run_observed(
        &model,
        &setup,
        &setup.start,
        revolutions,
        &mut Fanout {
            sinks: vec![&mut recorder, &mut bars],
        },
    );
    bars.finish();
    // The files are closed whether the run ended or failed: what was recorded stays readable.
    let recorded = recorder
        .end_run(0.0)
        .and_then(|()| recorder.finish(None))
        .map_err(Failure::run);
    let wall_time = wall.elapsed().as_secs_f64();
    // The summary of what ran, whether the run ended or failed.
    let summary = DynamicsSummary::new(&model, &setup, &observed, wall_time);
    let text = serde_json::to_string_pretty(&summary).map_err(|e| Failure::run(e.to_string()))?;
    write(&out.join("summary.json"), &text)?;
    match observed.outcome {
        Ok((report, _end)) => {
            write_wear_maps(&observed.maps, &out.join("wear_maps.json"))?;
            let mut written = vec![out.join("summary.json"), out.join("wear_maps.json")];
            written.extend(recorded?);
            if model.output.plots {
                written.extend(
                    plots::force_pattern_plots(
                        &out.join("plots"),
                        &summary.cage.force_balance,
                        &setup.params.operating,
                    )
                    .map_err(Failure::run)?,
                );
            }
            if !print {
                return Ok(());
            }
            say!(
                "{:.1} shaft revolutions in {:.2} s wall ({:.1} rev/s); {} steps, {} rejected, {} right-hand sides",
                report.shaft_revolutions,
                wall_time,
                report.shaft_revolutions / wall_time,
                report.integrator.steps,
                report.integrator.rejected_steps,
                report.integrator.rhs_evaluations
            );
            say_raw!("{}", wear_table(&observed.wear));
            say_written(&written);
            Ok(())
        }
        Err(error) => {
            let state = match &error {
                dynamics::DynamicsError::Integration { state, .. } => {
                    serde_json::to_value(state).ok()
                }
                _ => None,
            };
            let failure =
                serde_json::json!({ "error": error.to_string(), "last_good_state": state });
            let text =
                serde_json::to_string_pretty(&failure).map_err(|e| Failure::run(e.to_string()))?;
            write(&out.join("failure.json"), &text)?;
            let files = match recorded {
                Ok(files) => files
                    .iter()
                    .map(|f| format!(", {}", f.display()))
                    .collect::<String>(),
                Err(e) => format!("; the recording failed too: {}", e.message),
            };
            Err(Failure::run(format!(
                "{error}\n(wrote {} and {}{files})",
                out.join("summary.json").display(),
                out.join("failure.json").display()
            )))
        }
    }
}

/// Per-face depth rates (m/s) of every pocket and of the land, for the outer loop and viewers.
fn write_wear_maps(maps: &WearMapSink, path: &Path) -> Result<(), Failure> {
    let m = maps.map();
    let t = m.time.max(f64::MIN_POSITIVE);
    let rates = serde_json::json!({
        "unit": "m/s, worn depth rate per face; faces as in the pocket mesh (pocket frame) and the guide mesh (cage frame) at speed",
        "averaged_over_s": m.time,
        "pockets": m.pockets.iter().map(|d| d.iter().map(|h| h / t).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "land": m.land.iter().map(|h| h / t).collect::<Vec<_>>(),
    });
    let text = serde_json::to_string(&rates).map_err(|e| Failure::run(e.to_string()))?;
    write(path, &text)
}

/// The steady wear rates as a table (mm^3 per hour, the unit an engineer budgets in).
fn wear_table(wear: &WearRatesSink) -> String {
    let r = wear.rates();
    let c = wear.convergence();
    let per_hour = |v: f64| v * 1e9 * 3600.0;
    let mut out = format!(
        "time-averaged wear rates over {:.4} s ({}):\n",
        c.averaged_over_s,
        if c.converged {
            "settled".to_string()
        } else {
            format!("not settled: {}", c.unsettled.join(", "))
        }
    );
    let _ = writeln!(out, "  {:<12} {:>14} {:>14}", "element", "m^3/s", "mm^3/h");
    let mut row = |name: String, v: f64| {
        let _ = writeln!(out, "  {name:<12} {v:>14.4e} {:>14.6}", per_hour(v));
    };
    for (j, v) in r.balls.iter().enumerate() {
        row(format!("ball {j}"), *v);
    }
    row("inner race".into(), r.inner_race);
    row("outer race".into(), r.outer_race);
    for (j, v) in r.cage_pockets.iter().enumerate() {
        row(format!("pocket {j}"), *v);
    }
    row("cage land".into(), r.cage_land);
    row("cage total".into(), r.cage_total);
    out
}

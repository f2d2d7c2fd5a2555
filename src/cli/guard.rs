//! `guard`: the fast path (`integrator.method = "ros34pw2"`) against the fully resolved model
//! (`dopri5`) at the scenario's operating point, side by side on two threads, checked by
//! [`cagewear::observed::accuracy_guard`]. Exit status 0 when every check holds, 3 when one
//! fails or the fast path's run does (the scenario should then set the resolved path,
//! `integrator.method = "dopri5"`).

use super::{Failure, create_dir, write};
use cagewear::dynamics::Setup;
use cagewear::model::Model;
use cagewear::observed::accuracy_guard::{self, Check};
use cagewear::observed::dynamics_summary::DynamicsSummary;
use std::path::Path;

/// What `guard.json` holds.
#[derive(serde::Serialize)]
struct GuardReport<'a> {
    revolutions: f64,
    /// The overrides of the fast path alone (`--fast-set`).
    fast_set: &'a [String],
    passes: bool,
    checks: &'a [Check],
    fast: &'a DynamicsSummary,
    resolved: &'a DynamicsSummary,
}

/// Runs both paths for `revolutions` (default: the scenario's `run.revolutions`), prints the
/// checks, writes `out/guard.json`. `set` applies to both paths, `fast_set` to the fast one
/// only.
pub fn guard(
    scenario: &Path,
    set: &[String],
    fast_set: &[String],
    revolutions: Option<f64>,
    out: &Path,
) -> Result<(), Failure> {
    let load = |method: &str, extra: &[String]| {
        let mut set = set.to_vec();
        set.push(format!("integrator.method=\"{method}\""));
        set.extend_from_slice(extra);
        cagewear::sweep::load_scenario(scenario, &set).map_err(Failure::input)
    };
    let (fast, resolved) = (load("ros34pw2", fast_set)?, load("dopri5", &[])?);
    let revolutions = super::dynamics::revolutions(&fast, revolutions)?;
    create_dir(out)?;
    let summary =
        |loaded: &cagewear::scenario::LoadedScenario| -> Result<DynamicsSummary, Failure> {
            let model = Model::from_loaded(loaded);
            let setup = Setup::new(&model, &model.operating).map_err(Failure::run)?;
            DynamicsSummary::of_run(&model, &setup, revolutions).map_err(|e| {
                Failure::run(format!("the {:?} run failed: {e}", model.integrator.method))
            })
        };
    let (fast, resolved) = rayon::join(|| summary(&fast), || summary(&resolved));
    let resolved = resolved?;
    // A fast path that cannot run the scenario fails its guard as one that runs it wrong does:
    // the scenario should set the resolved path, which ran.
    let fast = fast.map_err(|e| Failure {
        message: format!(
            "{}; the fast path fails for this scenario: set integrator.method = \"dopri5\"",
            e.message
        ),
        status: 3,
    })?;
    let checks = accuracy_guard::compare(&fast, &resolved);
    let passes = checks.iter().all(Check::passes);
    let steps = |s: &DynamicsSummary| s.integrator.as_ref().map_or(0, |i| i.steps);
    say!(
        "accuracy guard over {revolutions} shaft revolutions: fast path (ros34pw2) {:.1} s, {} steps; resolved (dopri5) {:.1} s, {} steps",
        fast.wall_time_s,
        steps(&fast),
        resolved.wall_time_s,
        steps(&resolved)
    );
    say_raw!("{}", accuracy_guard::report(&checks));
    let report = GuardReport {
        revolutions,
        fast_set,
        passes,
        checks: &checks,
        fast: &fast,
        resolved: &resolved,
    };
    let text = serde_json::to_string_pretty(&report).map_err(|e| Failure::run(e.to_string()))?;
    write(&out.join("guard.json"), &text)?;
    if passes {
        say!("the fast path keeps the resolved answers for this scenario");
        Ok(())
    } else {
        let failed: Vec<&str> = checks
            .iter()
            .filter(|c| !c.passes())
            .map(|c| c.quantity)
            .collect();
        Err(Failure {
            message: format!(
                "the fast path's guard fails for this scenario ({}): set integrator.method = \"dopri5\"",
                failed.join(", ")
            ),
            status: 3,
        })
    }
}

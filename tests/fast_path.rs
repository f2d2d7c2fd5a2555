//! The fast path (`integrator.method = "ros34pw2"`: linearly implicit in each ball's race
//! contacts, the balls in cylindrical coordinates) against the fully resolved explicit model
//! (`dopri5`, the default) on the reference: the accuracy guard of
//! `cagewear::observed::accuracy_guard` on a short run. The benchmark (`cargo bench --bench
//! fast_loop`) runs the same guard over 200 revolutions.

mod common;

use cagewear::observed::accuracy_guard;
use cagewear::observed::dynamics_summary::DynamicsSummary;

fn summary(overrides: &[&str], revolutions: f64) -> DynamicsSummary {
    let m = common::model(overrides);
    let setup = cagewear::dynamics::Setup::new(&m, &m.operating).unwrap();
    let observed = common::observe(overrides, revolutions);
    assert!(observed.outcome.is_ok(), "{overrides:?}: the run failed");
    DynamicsSummary::new(&m, &setup, &observed, 0.0)
}

/// Reference: the resolved model, DOPRI5 at the default tolerances, over the same 40
/// revolutions (10 of transient) from the same quasi-static start. Tolerances are the guard's
/// (per-ball means 1 %, ball/race power and ball and race wear 2 %, cage speed 0.5 %, whirl
/// ratio 2 %, land force 5 %); over 200 revolutions the fast path at these tolerances stays
/// within 0.18 %, 0.003 %, 0.3 %, 0.01 %, 0.03 % and 0.7 % of them.
#[test]
fn the_fast_path_keeps_the_resolved_answers() {
    let resolved = summary(&[], 40.0);
    let fast = summary(&["integrator.method=ros34pw2"], 40.0);
    let checks = accuracy_guard::compare(&fast, &resolved);
    let table = accuracy_guard::report(&checks);
    println!("{table}");
    assert!(checks.iter().all(|c| c.passes()), "{table}");
    let (f, r) = (fast.integrator.unwrap(), resolved.integrator.unwrap());
    println!(
        "steps: fast {} ({} right-hand sides, {} Jacobians), resolved {} ({} right-hand sides)",
        f.steps, f.rhs_evaluations, f.jacobian_evaluations, r.steps, r.rhs_evaluations
    );
    // The point of the fast path: fewer steps and far fewer right-hand sides.
    assert!(f.steps * 2 < r.steps && f.rhs_evaluations * 3 < r.rhs_evaluations);
}

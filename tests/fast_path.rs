//! The fast path (`integrator.method = "ros34pw2"`, the default: linearly implicit in each
//! ball's race contacts, the balls in cylindrical coordinates) against the fully resolved
//! explicit model (`dopri5`) on the reference: the accuracy guard of
//! `cagewear::observed::accuracy_guard` on a short run. The benchmark (`cargo bench --bench
//! fast_loop`) runs the same guard over 200 revolutions.

mod common;

use cagewear::observed::accuracy_guard;
use cagewear::observed::dynamics_summary::DynamicsSummary;

fn summary(overrides: &[&str], revolutions: f64) -> DynamicsSummary {
    let m = common::model(overrides);
    let setup = cagewear::dynamics::Setup::new(&m, &m.operating).unwrap();
    DynamicsSummary::of_run(&m, &setup, revolutions)
        .unwrap_or_else(|e| panic!("{overrides:?}: the run failed: {e}"))
}

/// Reference: the resolved model, DOPRI5 at the default tolerances, over the same 40
/// revolutions (10 of transient) from the same quasi-static start. Tolerances are the guard's
/// (per-ball means 1 %, ball/race power and the races' and the ball set's wear 2 %, cage
/// speed 0.5 %, whirl ratio 2 %, land force 5 %); measured here 0.40 %, 0.02 %, 0.71 %,
/// 0.005 %, 0.16 %, 1.4 % (0.58 %, 0.04 %, 0.49 %, 0.008 %, 0.14 %, 0.31 % before the 14 us
/// cap on the step, `integrator.max_step_s`; 0.26 %, 0.05 %, 0.43 %, 0.002 %, 0.013 %, 1.0 %
/// before the fast path's tolerance split).
#[test]
fn the_fast_path_keeps_the_resolved_answers() {
    let resolved = summary(&["integrator.method=dopri5"], 40.0);
    let fast = summary(&[], 40.0);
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

/// The fast path's error norm holds each ball's speeds of rotation (its orbital speed `psi'`
/// and its angular velocity) to the scenario's tolerances and every other component to
/// `integrator.fast_path_tolerance_factor` (5) times them; the resolved path holds every
/// component to them. Exact: the tolerances are the keys' values times 1 or 5.
#[test]
fn the_fast_path_holds_the_balls_speeds_to_the_tolerances() {
    use cagewear::dynamics::state::{self, Layout, body};
    let i = cagewear::scenario::Integrator::default();
    assert_eq!(i.fast_path_tolerance_factor, 5.0);
    let fast = cagewear::dynamics::integrator_settings(&common::model(&[]), 12);
    let resolved =
        cagewear::dynamics::integrator_settings(&common::model(&["integrator.method=dopri5"]), 12);
    let layout = Layout::new(12);
    let ball = layout.ball(5).start;
    let psi_rate = ball + body::VELOCITY.start + 2;
    let spins = body::ANGULAR_VELOCITY.map(|k| ball + k);
    let axial_velocity = ball + body::VELOCITY.start;
    let radial_position = ball + body::POSITION.start + 1;
    let orientation = ball + body::ORIENTATION.start;
    let cage_velocity = layout.cage().start + body::VELOCITY.start + 1;
    let cage_spin = layout.cage().start + body::ANGULAR_VELOCITY.start;
    let held = std::iter::once((psi_rate, 1.0)).chain(spins.clone().map(|c| (c, 1.0)));
    let loosened = [
        axial_velocity,
        radial_position,
        orientation,
        cage_velocity,
        cage_spin,
    ]
    .map(|c| (c, 5.0));
    for (c, factor) in held.chain(loosened) {
        assert_eq!(
            fast.relative_tolerance[c],
            factor * i.relative_tolerance,
            "{c}"
        );
        assert_eq!(resolved.relative_tolerance[c], i.relative_tolerance, "{c}");
    }
    assert_eq!(
        fast.absolute_tolerance[psi_rate],
        i.absolute_tolerance_angular_velocity_rad_s
    );
    for c in spins {
        assert_eq!(
            fast.absolute_tolerance[c],
            i.absolute_tolerance_angular_velocity_rad_s
        );
    }
    assert_eq!(
        fast.absolute_tolerance[axial_velocity],
        5.0 * i.absolute_tolerance_velocity_m_s
    );
    let held: Vec<usize> = state::ball_speed_components(12).collect();
    assert_eq!(held.len(), 48);
    let tight = fast
        .relative_tolerance
        .iter()
        .filter(|&&r| r == i.relative_tolerance)
        .count();
    assert_eq!(tight, 48, "only the balls' speeds at the keys' tolerance");
}

/// `cagewear guard` on the reference: both paths side by side over 20 revolutions, exit 0 and
/// `guard.json` saying it passes at the default tolerances; at tolerances a hundred times
/// looser (both paths) the fast path's per-ball means move by far more than 1 % (23 %
/// measured) and the command says which checks fail and that the scenario should set
/// `dopri5`, exit status 3.
/// A fast path whose run fails fails its guard too (exit 3, saying so and naming `dopri5`): a
/// minimum step of 10 us on the fast path alone stops its run within a revolution (the cage's
/// velocity's error).
/// An override for the fast path alone (`--fast-set integrator.max_step_s=1e-6`) reaches it
/// alone: its longest step is 1 us, the resolved path's longer (about 2.5 us), and
/// `guard.json` lists it.
#[test]
fn the_guard_command_says_whether_the_fast_path_holds() {
    let dir = std::env::temp_dir().join(format!("cagewear-guard-{}", std::process::id()));
    let guard_with = |extra: &[String], fast_only: &[String]| {
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_cagewear"));
        cmd.arg("guard")
            .arg(common::reference())
            .args(["--revolutions", "20", "--out"])
            .arg(&dir);
        for s in extra {
            cmd.args(["--set", s]);
        }
        for s in fast_only {
            cmd.args(["--fast-set", s]);
        }
        cmd.output().unwrap()
    };
    let guard = |extra: &[String]| guard_with(extra, &[]);
    let ok = guard(&[]);
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("guard.json")).unwrap()).unwrap();
    assert_eq!(json["passes"], true);
    assert!(json["checks"].as_array().unwrap().len() >= 6);
    let i = cagewear::scenario::Integrator::default();
    let loose = [
        format!(
            "integrator.relative_tolerance={}",
            100.0 * i.relative_tolerance
        ),
        format!(
            "integrator.absolute_tolerance_position_m={}",
            100.0 * i.absolute_tolerance_position_m
        ),
        format!(
            "integrator.absolute_tolerance_velocity_m_s={}",
            100.0 * i.absolute_tolerance_velocity_m_s
        ),
        format!(
            "integrator.absolute_tolerance_angle_rad={}",
            100.0 * i.absolute_tolerance_angle_rad
        ),
        format!(
            "integrator.absolute_tolerance_angular_velocity_rad_s={}",
            100.0 * i.absolute_tolerance_angular_velocity_rad_s
        ),
    ];
    let failing = guard(&loose);
    let stderr = String::from_utf8_lossy(&failing.stderr);
    assert_eq!(failing.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("per-ball mean") && stderr.contains("dopri5"),
        "{stderr}"
    );
    let failed_run = guard_with(&[], &["integrator.min_step_s=1e-5".to_string()]);
    let stderr = String::from_utf8_lossy(&failed_run.stderr);
    assert_eq!(failed_run.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("the fast path fails") && stderr.contains("dopri5"),
        "{stderr}"
    );
    let shorter = ["integrator.max_step_s=1e-6".to_string()];
    let fast_only = guard_with(&[], &shorter);
    assert!(
        matches!(fast_only.status.code(), Some(0 | 3)),
        "{}",
        String::from_utf8_lossy(&fast_only.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("guard.json")).unwrap()).unwrap();
    assert_eq!(json["fast_set"], serde_json::json!(shorter));
    let longest = |path: &str| json[path]["integrator"]["max_step_s"].as_f64().unwrap();
    assert!(longest("fast") <= 1e-6, "{}", longest("fast"));
    assert!(longest("resolved") > 1e-6, "{}", longest("resolved"));
    let _ = std::fs::remove_dir_all(&dir);
}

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
/// speed 0.5 %, whirl ratio 2 %, land force 5 %); measured here 0.46 %, 0.08 %, 0.81 %,
/// 0.010 %, 0.11 %, 0.39 % (0.58 %, 0.04 %, 0.49 %, 0.008 %, 0.14 %, 0.31 % when the fast path
/// stepped onto every sample).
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
/// `integrator.fast_path_tolerance_factor` (10) times them; the resolved path holds every
/// component to them. Exact: the tolerances are the keys' values times 1 or 10.
#[test]
fn the_fast_path_holds_the_balls_speeds_to_the_tolerances() {
    use cagewear::dynamics::state::{self, Layout, body};
    let i = cagewear::scenario::Integrator::default();
    assert_eq!(i.fast_path_tolerance_factor, 10.0);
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
    .map(|c| (c, 10.0));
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
        10.0 * i.absolute_tolerance_velocity_m_s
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
/// `guard.json` saying it passes at the default tolerances; at tolerances ten times looser
/// (both paths) the fast path's per-ball means move by far more than 1 % (57 % measured) and
/// the command says which checks fail and that the scenario should set `dopri5`, exit status
/// 3; a hundred times looser the fast path's run fails (a ball leaves its groove) and the
/// command says that the fast path fails and the scenario should set `dopri5`, exit status 3.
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
    let loose = |factor: f64| {
        [
            format!(
                "integrator.relative_tolerance={}",
                factor * i.relative_tolerance
            ),
            format!(
                "integrator.absolute_tolerance_position_m={}",
                factor * i.absolute_tolerance_position_m
            ),
            format!(
                "integrator.absolute_tolerance_velocity_m_s={}",
                factor * i.absolute_tolerance_velocity_m_s
            ),
            format!(
                "integrator.absolute_tolerance_angle_rad={}",
                factor * i.absolute_tolerance_angle_rad
            ),
            format!(
                "integrator.absolute_tolerance_angular_velocity_rad_s={}",
                factor * i.absolute_tolerance_angular_velocity_rad_s
            ),
        ]
    };
    let failing = guard(&loose(10.0));
    let stderr = String::from_utf8_lossy(&failing.stderr);
    assert_eq!(failing.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("per-ball mean") && stderr.contains("dopri5"),
        "{stderr}"
    );
    let failed_run = guard(&loose(100.0));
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

/// The fast path's steps go free of the samples' grid, each sample taken at the state
/// interpolated between two steps (`dynamics::samples_between_steps`): its trajectory must
/// not depend on how often it is sampled, and its samples must lie on their grid. Every pocket
/// worn (their queries remember the last search, which a sample's evaluation moves), 6
/// revolutions at 36 and at 12 samples a revolution. Tolerance: none, bit for bit, for the
/// steps and the end state; every sample of the coarser grid equals the finer one's at its
/// time to 1e-9 relative (their times, `k P / 12` and `3k P / 36`, may differ by a rounding);
/// sample times on their grid to 1e-12 of the interval.
#[test]
fn the_fast_path_trajectory_does_not_depend_on_its_sampling() {
    use cagewear::dynamics::observe::MemorySink;
    let pocket = common::repo("meshes/reference/worn-pocket.obj");
    let pocket = format!("cage.pocket.mesh={:?}", pocket.display().to_string());
    let m = common::model(&[pocket.as_str()]);
    let setup = cagewear::dynamics::Setup::new(&m, &m.operating).unwrap();
    let run = |per_revolution: u32| {
        let mut sink = MemorySink::default();
        let length = cagewear::dynamics::RunLength {
            revolutions: 6.0,
            transient_revolutions: 1.0,
            samples_per_revolution: per_revolution,
        };
        let (report, end) =
            cagewear::dynamics::run(&m, &setup, &setup.start, &length, &mut sink).unwrap();
        (report, end, sink.samples)
    };
    let (fine_report, fine_end, fine) = run(36);
    let (coarse_report, coarse_end, coarse) = run(12);
    assert_eq!(fine_report.integrator.steps, coarse_report.integrator.steps);
    assert!(fine_end == coarse_end, "the end states differ");
    assert_eq!(fine.len(), 6 * 36 + 1);
    assert_eq!(coarse.len(), 6 * 12 + 1);
    let period = 2.0 * std::f64::consts::PI / m.operating.shaft_speed;
    for (k, s) in fine.iter().enumerate() {
        let on_grid = k as f64 * period / 36.0;
        assert!(
            (s.time - on_grid).abs() < 1e-12 * period / 36.0,
            "sample {k}"
        );
    }
    for (k, s) in coarse.iter().enumerate() {
        let (a, b) = (
            serde_json::to_value(s).unwrap(),
            serde_json::to_value(&fine[3 * k]).unwrap(),
        );
        assert!(
            close(&a, &b),
            "sample {k} of the coarse grid differs from the fine grid's at t = {}",
            s.time
        );
    }
    // Most samples fall between steps, each with an evaluation of its own.
    assert!(fine_report.sample_evaluations > 6 * 36 / 2);
}

/// Every number of `a` within 1e-9 relative of `b`'s, the same shape otherwise.
fn close(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 1e-9 * x.abs().max(y.abs())
        }
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(x, y)| close(x, y))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| close(v, w)))
        }
        _ => a == b,
    }
}

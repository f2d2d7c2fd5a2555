//! The fast loop against references: the quasi-static solution under pure thrust, energy
//! conservation without friction or damping, and the reference run of 200 revolutions.

mod common;

use cagewear::dynamics::observe::MemorySink;
use cagewear::dynamics::{self, Equations, RunLength, Setup, State, integrator};
use cagewear::observed::summary::SummarySink;
use common::model;

/// Under pure thrust every ball runs alike, and the dynamic steady state matches the
/// quasi-static equilibrium (Jones-Harris, outer race control) it started from.
///
/// Tolerances: the quasi-static model imposes outer race control (no slip at the outer contact
/// centre), while the dynamics find the ball speeds from the traction curve, so the ball's
/// orbit lags by the gross slip the traction needs (measured 0.8 %). Centrifugal force goes
/// with the orbital speed squared (1.6 %), and the outer load follows it: loads within 2.5 %,
/// orbital and spin speeds within 1.5 %, contact angles within 0.2 deg. The free cage only
/// rides along: its pockets carry the balls' share of its friction drag, below a thousandth of
/// the race loads, and that share, which differs from pocket to pocket as the cage floats,
/// is all that sets the balls apart: loads alike to 3e-3. Measured: 1.2e-3 on the fast path
/// (the default), whose cage has moved onto its land by now and whirls with the ball set
/// (pocket loads 0.04 to 0.14 N, uneven round the cage); 1e-4 on the resolved path, whose
/// cage is still near its centre in this window (`src/stability/cage-regimes.md`: under pure
/// thrust the cage spirals out from its centred start, at a time that depends on the start).
#[test]
fn pure_thrust_steady_state_matches_quasi_static() {
    let model = model(&["operating.radial_load_n=0"]);
    let setup = Setup::new(&model, &model.operating).unwrap();
    let period = 2.0 * std::f64::consts::PI / model.operating.shaft_speed;
    let length = RunLength {
        revolutions: 40.0,
        transient_revolutions: 20.0,
        samples_per_revolution: 36,
    };
    let mut stats = SummarySink::new(12, 20.0 * period);
    dynamics::run(&model, &setup, &setup.start, &length, &mut stats).unwrap();
    let s = stats.statistics();
    let qs = &setup.quasi_static.balls[0];
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    for (j, b) in s.balls.iter().enumerate() {
        assert!(
            rel(b.inner_load_mean_n, qs.inner_load_n) < 0.025,
            "ball {j} inner load {} vs {}",
            b.inner_load_mean_n,
            qs.inner_load_n
        );
        assert!(
            rel(b.outer_load_mean_n, qs.outer_load_n) < 0.025,
            "ball {j} outer load {} vs {}",
            b.outer_load_mean_n,
            qs.outer_load_n
        );
        assert!(
            (b.inner_contact_angle_mean_deg - qs.inner_contact_angle_deg).abs() < 0.2,
            "ball {j} inner angle"
        );
        assert!(
            (b.outer_contact_angle_mean_deg - qs.outer_contact_angle_deg).abs() < 0.2,
            "ball {j} outer angle"
        );
        assert!(
            rel(b.orbital_speed_mean_rad_s, qs.orbital_speed_rad_s) < 0.015,
            "ball {j} orbit {} vs {}",
            b.orbital_speed_mean_rad_s,
            qs.orbital_speed_rad_s
        );
        assert!(
            rel(b.spin_speed_mean_rad_s, qs.spin_speed_rad_s) < 0.015,
            "ball {j} spin {} vs {}",
            b.spin_speed_mean_rad_s,
            qs.spin_speed_rad_s
        );
        assert!(
            rel(b.inner_load_mean_n, s.balls[0].inner_load_mean_n) < 3e-3,
            "ball {j} differs from ball 0"
        );
        assert!(
            b.pocket_load_mean_n < 1e-3 * b.outer_load_mean_n,
            "ball {j}: identical balls barely touch their pockets (the cage's drag only): {} N",
            b.pocket_load_mean_n
        );
    }
}

/// Total energy `kinetic + elastic - F.x` over `revolutions` of a frictionless, undamped
/// bearing under a constant thrust, less the work of the angle dependence of the Hertz
/// constant, at relative tolerance `rtol`: the largest drift from the
/// start, relative to the elastic energy stored in the contacts. (The start, the quasi-static
/// equilibrium with friction carrying the gyroscopic moments, is not an equilibrium without
/// friction, so the balls oscillate and energy moves between kinetic and elastic.)
fn energy_drift(rtol: f64, revolutions: f64) -> f64 {
    let model = model(&[
        "ball_race.traction={model=\"linear_to_limit\",limit=0.0,slip_at_limit_m_s=0.1}",
        "ball_race.damping_ratio=0",
        "ball_pocket.damping_ratio=0",
        "operating.radial_load_n=0",
    ]);
    let setup = Setup::new(&model, &model.operating).unwrap();
    let params = &setup.params;
    let n = dynamics::state::dimension(params.ball_count);
    let atol: Vec<f64> = dynamics::state::kinds(params.ball_count)
        .iter()
        .map(|k| {
            rtol * match k {
                dynamics::state::Kind::Position => 1e-4,
                dynamics::state::Kind::Velocity => 1.0,
                dynamics::state::Kind::Angle => 1e-2,
                dynamics::state::Kind::AngularVelocity => 1e3,
                dynamics::state::Kind::WornVolume => f64::INFINITY,
            }
        })
        .collect();
    let settings = integrator::Settings {
        method: integrator::Method::Dopri5,
        relative_tolerance: vec![rtol; atol.len()],
        absolute_tolerance: atol,
        initial_step: 1e-8,
        min_step: 1e-14,
        max_step: 1e-5,
        vectors: Vec::new(),
    };
    let mut solver = integrator::Integrator::new(settings, n);
    let mut equations = Equations::new(params, &setup.start);
    let mut y = vec![0.0; n];
    setup.start.pack(&mut y);
    let mut state: State = setup.start.clone();
    let total = |t: f64, s: &State| {
        let e = params.energy(t, s);
        (e.kinetic + e.elastic - e.load_work, e.elastic)
    };
    let (e0, elastic0) = total(0.0, &state);
    let t_end = revolutions * 2.0 * std::f64::consts::PI / params.operating.shaft_speed;
    let mut t = 0.0;
    let mut drift: f64 = 0.0;
    // Work of the angle dependence of the Hertz constant, (2/5) delta^2.5 dK, by the midpoint
    // rule over each step (see `Params::race_contacts`).
    let mut angle_work = 0.0;
    let mut contacts = params.race_contacts(&state);
    while t < t_end {
        solver.step(&mut equations, &mut t, &mut y, t_end).unwrap();
        state.unpack(t, &y);
        let next = params.race_contacts(&state);
        for ((d0, k0), (d1, k1)) in contacts.iter().zip(&next) {
            angle_work += 0.4 * (0.5 * (d0 + d1)).powf(2.5) * (k1 - k0);
        }
        contacts = next;
        drift = drift.max((total(t, &state).0 - angle_work - e0).abs());
    }
    drift / elastic0
}

/// Energy conservation without friction or damping (the Hertz, centrifugal and gyroscopic
/// physics are conservative): the drift is set by the integrator's tolerance, falling as it
/// tightens (at least tenfold for a hundredfold tightening, the 5th-order method's local
/// error being ~tol), and is below 1e-8 of the stored elastic energy at rtol = 1e-9
/// (measured: 1.3e-7, 1.8e-8, 4.2e-9, 1.4e-9 at rtol 1e-6 to 1e-9).
/// The balance counts the work of the Hertz constant's dependence on the contact angle:
/// `Q = K(a) delta^1.5` is the gradient of `(2/5) K(a) delta^2.5` only at a fixed angle
/// (without that term the balance is off by 6e-4 of the elastic energy whatever the tolerance;
/// the midpoint rule for it limits the balance near 1e-9).
#[test]
fn energy_is_conserved_without_friction_or_damping() {
    let loose = energy_drift(1e-7, 2.0);
    let tight = energy_drift(1e-9, 2.0);
    assert!(
        tight < 1e-8,
        "drift {tight:.3e} of the elastic energy at rtol 1e-9"
    );
    assert!(
        tight < 0.1 * loose,
        "drift does not follow the tolerance: {loose:.3e} at 1e-7, {tight:.3e} at 1e-9"
    );
}

/// The reference scenario runs 200 shaft revolutions without numerical failure and reports
/// the summary the issue asks for; samples reach the sink in time order.
#[test]
fn reference_runs_200_revolutions() {
    let model = model(&[]);
    let setup = Setup::new(&model, &model.operating).unwrap();
    let length = RunLength {
        revolutions: 200.0,
        transient_revolutions: 20.0,
        samples_per_revolution: 4,
    };
    let mut sink = MemorySink::default();
    let (report, end) = dynamics::run(&model, &setup, &setup.start, &length, &mut sink).unwrap();
    assert!(
        (report.shaft_revolutions - 200.0).abs() < 1e-9,
        "{}",
        report.shaft_revolutions
    );
    assert!(
        report.integrator.steps > 0 && report.integrator.rhs_evaluations > report.integrator.steps
    );
    assert_eq!(
        sink.samples.len(),
        801,
        "4 samples a revolution and the start"
    );
    assert!(sink.samples.windows(2).all(|w| w[1].time > w[0].time));
    for b in &end.balls {
        let r = b.position.y.hypot(b.position.z);
        assert!(
            (r - 0.0214).abs() < 1e-4,
            "ball centre at radius {r} left the pitch circle"
        );
    }
    let last = sink.samples.last().unwrap();
    assert!(
        last.balls
            .iter()
            .all(|b| b.inner_load > 0.0 && b.outer_load > 0.0),
        "every ball loaded at the end"
    );
}

/// A numerical failure stops the run with a diagnostic naming the element and the time, and
/// leaves a readable summary and `failure.json` with the last good state (exit status 1).
#[test]
fn numerical_failure_is_reported_and_leaves_readable_files() {
    let out = std::env::temp_dir().join(format!("cagewear-failure-{}", std::process::id()));
    let path = common::reference();
    let result = std::process::Command::new(env!("CARGO_BIN_EXE_cagewear"))
        .args([
            "dynamics",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--revolutions",
            "30",
        ])
        // The resolved path held to steps of 5 to 6 us, twice what its explicit stability
        // allows (2.4 us): it fails within the first revolution. (The fast path held so ran
        // the 30 revolutions through once the pocket queries' soft-min cut its window.)
        .args([
            "--set",
            "integrator.method=dopri5",
            "--set",
            "integrator.min_step_s=5e-6",
            "--set",
            "integrator.max_step_s=6e-6",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("integration stopped at t ="), "{stderr}");
    assert!(
        stderr.contains("ball ") || stderr.contains("inner ring") || stderr.contains("cage"),
        "no element named: {stderr}"
    );
    let failure: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("failure.json")).unwrap()).unwrap();
    assert!(
        failure["last_good_state"]["balls"]
            .as_array()
            .is_some_and(|b| b.len() == 12),
        "{failure}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["balls"].is_array());
    std::fs::remove_dir_all(&out).ok();
}
#[test]
#[ignore]
fn print_energy_drift() {
    for rtol in [1e-6, 1e-7, 1e-8, 1e-9, 1e-10] {
        eprintln!("rtol {rtol:.0e}: drift {:.3e}", energy_drift(rtol, 2.0));
    }
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The fast loop of the reference with `overrides`, `revolutions` long (the first half a
/// transient), with every standard observer.
fn observed(overrides: &[String], revolutions: f64) -> cagewear::observed::Observed {
    let mut settings = vec![format!("run.transient_revolutions={}", 0.5 * revolutions)];
    settings.extend(overrides.iter().cloned());
    let settings: Vec<&str> = settings.iter().map(String::as_str).collect();
    common::observe(&settings, revolutions)
}

/// A fixed radial load at 40 deg from +y (the reference's 500 N, not rotating, so the cage
/// parks where the load puts it) against the same load along +y, 40 revolutions each: the
/// inner ring's mean position turns with the load, and the force balance and the patterns
/// round the load, measured from its actual direction, read as they do at 0 deg.
///
/// The ring's mean position lags the load by 3.5 deg at either angle (measured -3.52 and
/// -3.55 deg; the quasi-static start has none, so it comes from the dynamics' tangential
/// contact forces, traction and the parked cage's land friction, which the quasi-static model
/// leaves out; not examined further here). Tolerances: the position at 40 deg turned from the
/// one at 0 deg by 40 deg within 0.1 deg, its length within 1e-3 (measured: 0.04 deg and
/// 1.3e-4; the balls sit at other places in the load zone at 40 deg, and the cage's impacts
/// differ), the lag itself below 5 deg. The patterns (measured: whirl direction 0.002 deg,
/// orbital speeds 1.4e-4, pocket forces 6e-4 of the resultant): the whirl direction ahead of
/// the load within 0.5 deg, the orbital speed pattern within 5e-4 bin by bin (of the ball set's
/// mean speed: the fast path holds the orbital speeds to 1e-4 a step, and at its 13 us steps
/// the two angles' patterns differ by about that, the resolved path's by 2e-5; a pattern a bin
/// off differs by 3e-3 to 6e-3), the pockets' resultant in the load's frame and each bin's
/// pocket drive within 1 % of the resultant's size. Measuring from +y instead would put the
/// whirl direction 40 deg off and the patterns one or two bins away.
#[test]
fn a_fixed_radial_load_at_an_angle_moves_the_ring_and_the_load_frame_with_it() {
    let revolutions = 40.0;
    let fixed = "operating.radial_load_rotates_with_shaft=false".to_string();
    let along_y = observed(std::slice::from_ref(&fixed), revolutions);
    let turned = observed(
        &[fixed, "operating.radial_load_angle_deg=40".to_string()],
        revolutions,
    );
    let position = |o: &cagewear::observed::Observed| {
        let p = o.stats.statistics().inner_race_position_mean_m;
        (p[2].atan2(p[1]).to_degrees(), p[1].hypot(p[2]))
    };
    let (angle_0, length_0) = position(&along_y);
    let (angle_40, length_40) = position(&turned);
    println!("ring: {angle_0:.6} deg, {length_0:.6e} m; {angle_40:.6} deg, {length_40:.6e} m");
    assert!(
        angle_0.abs() < 5.0,
        "at 0 deg the ring points {angle_0} deg"
    );
    assert!(
        (angle_40 - angle_0 - 40.0).abs() < 0.1,
        "at 40 deg the ring points {angle_40} deg, at 0 deg {angle_0} deg"
    );
    assert!(rel(length_40, length_0) < 1e-3, "{length_40} vs {length_0}");
    let (a, b) = (
        along_y.force_balance.balance(),
        turned.force_balance.balance(),
    );
    println!("0 deg: {a:?}\n40 deg: {b:?}");
    let whirl = a.whirl_angle_ahead_of_load_deg - b.whirl_angle_ahead_of_load_deg;
    assert!(
        whirl.abs() < 0.5,
        "whirl {} vs {} deg",
        a.whirl_angle_ahead_of_load_deg,
        b.whirl_angle_ahead_of_load_deg
    );
    for (i, (x, y)) in a
        .orbital_speed_by_load_angle
        .iter()
        .zip(&b.orbital_speed_by_load_angle)
        .enumerate()
    {
        assert!((x - y).abs() < 5e-4, "orbital speed bin {i}: {x} vs {y}");
    }
    let size = a.pockets_along_load_n.hypot(a.pockets_ahead_of_load_n);
    for (what, x, y) in [
        ("along", a.pockets_along_load_n, b.pockets_along_load_n),
        (
            "ahead",
            a.pockets_ahead_of_load_n,
            b.pockets_ahead_of_load_n,
        ),
    ] {
        assert!(
            (x - y).abs() < 0.01 * size,
            "pockets {what} the load: {x} vs {y} N"
        );
    }
    for (i, (x, y)) in a
        .pocket_drive_by_load_angle_n
        .iter()
        .zip(&b.pocket_drive_by_load_angle_n)
        .enumerate()
    {
        assert!(
            (x - y).abs() < 0.01 * size,
            "pocket drive bin {i}: {x} vs {y} N"
        );
    }
}

/// Both rings turning: the shaft at the reference's 63 500 rpm, the outer ring against it at
/// 20 000 rpm, 1000 N of thrust alone, 20 revolutions (10 a transient). The cage and the balls
/// orbit at the kinematic speed of a bearing with both rings turning (Harris & Kotzalas,
/// Essential Concepts, ch. 8), `w_m = [w_i (1 - g) + w_o (1 + g)] / 2`, `g = D cos(a) / d_m`,
/// `a` the quasi-static mean contact angle, and at the quasi-static solution's mean orbital
/// speed. Tolerance: 1 % of the rings' relative speed `|w_i - w_o|` (8.8e3 rad/s), which sets
/// the rolling speeds, from each. At this speed the centrifugal force parts the inner and outer
/// contact angles, so the closed form (the low-speed limit, tested against the quasi-static
/// solver at 5000 rpm) and the quasi-static solution differ by 6.6e-3 of it; the dynamics'
/// balls slip against the quasi-static model's outer race control (0.8 % under the fixed outer
/// ring, `pure_thrust_steady_state_matches_quasi_static`). Measured: the cage 3.6e-3 above
/// the closed form and 3.0e-3 below the quasi-static speed. With the outer ring taken as fixed
/// the orbit would be 14 % of the relative speed away.
#[test]
fn the_outer_ring_turning_sets_the_orbital_speed() {
    let o = observed(
        &[
            "operating.radial_load_n=0".to_string(),
            "operating.outer_race_speed_rpm=-20000".to_string(),
        ],
        20.0,
    );
    let m = model(&[
        "operating.outer_race_speed_rpm=-20000",
        "operating.radial_load_n=0",
    ]);
    let qs = cagewear::quasi_static::solve(&m, &m.operating).unwrap();
    let b0 = &qs.balls[0];
    let a = 0.5 * (b0.inner_contact_angle_deg + b0.outer_contact_angle_deg).to_radians();
    let g = m.balls.diameter * a.cos() / m.grooves.pitch_diameter;
    let (w_i, w_o) = (m.operating.shaft_speed, m.operating.outer_race_speed);
    let expected = 0.5 * (w_i * (1.0 - g) + w_o * (1.0 + g));
    let relative = (w_i - w_o).abs();
    let s = o.stats.statistics();
    let cage = o.stability.stability().speed_mean_rad_s;
    let fixed_outer = 0.5 * w_i * (1.0 - g);
    println!(
        "kinematic {expected:.3} rad/s, quasi-static {:.3} rad/s, with the outer ring fixed {fixed_outer:.3} rad/s; cage {cage:.3} rad/s ({:.2e} of the relative speed from the kinematic, {:.2e} from the quasi-static)",
        qs.mean_orbital_speed(),
        (cage - expected) / relative,
        (cage - qs.mean_orbital_speed()) / relative
    );
    assert!(
        (cage - qs.mean_orbital_speed()).abs() < 0.01 * relative,
        "cage {cage} vs {} rad/s",
        qs.mean_orbital_speed()
    );
    assert!(
        (cage - expected).abs() < 0.01 * relative,
        "cage {cage} vs {expected} rad/s"
    );
    for (j, b) in s.balls.iter().enumerate() {
        assert!(
            (b.orbital_speed_mean_rad_s - expected).abs() < 0.01 * relative,
            "ball {j}: {} vs {expected} rad/s",
            b.orbital_speed_mean_rad_s
        );
    }
}

/// A worn guide opens the land clearance the fast loop measures the cage's orbit against
/// (`Setup::land_clearance`: the orbit plot's circle, the summary's
/// `operating_land_clearance_diametral_m`). The reference cage's bore with every vertex moved
/// out from the axis by `delta` = 50 um opens the diametral clearance by `2 delta` (closed
/// form: the faces' centroids scale with the vertices, so their mean distance from the axis
/// grows by `delta` times its ratio to the bore's radius, a facet's centroid lying at
/// `sqrt(5 + 4 cos(2 pi/N)) / 3` of it, within 1e-4 of 1 for the bore's facets; tolerance
/// 0.1 % of `2 delta`); the designed bore opens nothing (exact: the
/// same mesh measured alike), so the clearance is then the cage's at speed as designed.
#[test]
fn a_worn_guide_opens_the_setups_land_clearance() {
    use cagewear::geometry::at_speed::CageSurfaces;
    let model = model(&[]);
    let made = CageSurfaces::as_made(&model).expect("surfaces");
    let designed = Setup::with_surfaces(&model, &model.operating, &made, None).expect("setup");
    let speed = designed.quasi_static.mean_orbital_speed();
    let at_speed = cagewear::operating::cage_at_speed(
        &model,
        &designed.quasi_static.operating_geometry,
        speed,
    )
    .expect("cage at speed");
    assert_eq!(designed.land_clearance, at_speed.land_clearance_m);

    let delta = 50e-6;
    let scale = 1.0 + delta / (0.5 * model.cage.inside_diameter);
    let mut worn = made.clone();
    for v in &mut worn.guide.vertices {
        v[1] *= scale;
        v[2] *= scale;
    }
    let opened = Setup::with_surfaces(&model, &model.operating, &worn, None).expect("setup");
    let growth = opened.land_clearance - designed.land_clearance;
    println!(
        "opened by {growth:.6e} m against 2 delta = {:.6e} m",
        2.0 * delta
    );
    assert!(
        (growth - 2.0 * delta).abs() < 1e-3 * 2.0 * delta,
        "{growth} against {}",
        2.0 * delta
    );
}

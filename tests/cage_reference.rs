//! The cage against references: its centrifugal growth against the rotating-annulus closed
//! form, the pocket contact against the analytic ball-in-cylinder case, and the reference run
//! with the free 6-DOF cage.

mod common;

use cagewear::dynamics::observe::Fanout;
use cagewear::dynamics::{self, RunLength, Setup};
use cagewear::interfaces::ball_pocket::{self, PocketSettings};
use cagewear::interfaces::motion::{BallMotion, Pose};
use cagewear::observed::summary::SummarySink;
use cagewear::stability::StabilitySink;
use cagewear::stability::regime::Thresholds;
use common::model;
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

/// Timoshenko & Goodier (Theory of Elasticity, 3rd ed., §32): a free rotating annulus,
/// `u(r) = rho w^2 / (8E) [(3+nu)(1-nu)(a^2+b^2) r + (3+nu)(1+nu) a^2 b^2 / r - (1-nu^2) r^3]`,
/// written out here independently, for both growth models: `annulus` with the cage
/// material's density, `side_rails` with the density raised by the ratio of the cage's volume
/// to its side rails' (the pockets cut the wall through, so only the rails carry the hoop
/// load). 1e-12 relative. And the figures: at its speed the reference cage's bore grows by
/// about 60 um as an annulus, about twice that on its side rails.
#[test]
fn cage_growth_matches_the_rotating_annulus() {
    for (choice, bore_range) in [("annulus", 50e-6..75e-6), ("side_rails", 100e-6..150e-6)] {
        let m = model(&[&format!("operating_geometry.cage_growth_model={choice}")]);
        let omega = 2800.0;
        let options = m.operating_geometry.clone();
        let c = &m.cage;
        let (a, b) = (0.5 * c.inside_diameter, 0.5 * c.outside_diameter);
        let ratio = if choice == "annulus" {
            1.0
        } else {
            let pocket = c.pocket_diameter(m.balls.diameter);
            let rails = std::f64::consts::PI * (b * b - a * a) * (c.width - pocket);
            m.cage_body.mass / c.material.density_kg_m3 / rails
        };
        let (rho, e, nu) = (
            c.material.density_kg_m3 * ratio,
            c.material.elastic_modulus_pa,
            c.material.poisson_ratio,
        );
        for r in [a, 0.5 * (a + b), b] {
            let expected = rho * omega * omega / (8.0 * e)
                * ((3.0 + nu) * (1.0 - nu) * (a * a + b * b) * r
                    + (3.0 + nu) * (1.0 + nu) * a * a * b * b / r
                    - (1.0 - nu * nu) * r.powi(3));
            let got =
                cagewear::operating::cage_radial_displacement(&m, omega, &options, r).unwrap();
            assert!(
                (got - expected).abs() < 1e-12 * expected,
                "{choice}, r = {r}: {got} vs {expected}"
            );
        }
        let bore = cagewear::operating::cage_radial_displacement(&m, omega, &options, a).unwrap();
        assert!(bore_range.contains(&bore), "{choice}: bore growth {bore} m");
    }
}

/// The reference's operating guide-land clearance, as the fast loop starts, is the study's
/// 0.375 mm (Gupta et al. 1986: "0.375 mm after centrifugal expansion") within 5 %.
#[test]
fn reference_operating_land_clearance_is_the_studys() {
    let m = model(&[]);
    let setup = Setup::new(&m, &m.operating).unwrap();
    let c = setup.land_clearance;
    assert!((c - 0.375e-3).abs() < 0.05 * 0.375e-3, "{c} m");
}

/// `check` prints the operating land clearance the dynamics run with (the cage grown at the
/// quasi-static balls' mean orbital speed, as the fast loop starts), to the 0.1 um it prints,
/// at the reference speed, at another, and with the worn bore (its own clearance, 0.849 mm).
#[test]
fn check_prints_the_land_clearance_the_dynamics_use() {
    let scenario = common::reference();
    let worn_bore = format!(
        "cage.land_mesh=\"{}\"",
        common::repo("meshes/reference/worn-bore.obj").display()
    );
    for overrides in [
        &[][..],
        &["operating.shaft_speed_rpm=40000"],
        &[worn_bore.as_str()],
    ] {
        let m = model(overrides);
        let setup = Setup::new(&m, &m.operating).unwrap();
        let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_cagewear"));
        command.arg("check").arg(&scenario);
        for o in overrides {
            command.args(["--set", o]);
        }
        let out = command.output().unwrap();
        assert!(out.status.success(), "{overrides:?}: {out:?}");
        let stdout = String::from_utf8(out.stdout).unwrap();
        // The last of the two land-clearance lines is the one at speed.
        let printed = stdout
            .lines()
            .filter(|l| l.contains("guide land clearance"))
            .last()
            .and_then(|l| l.split_whitespace().nth(4))
            .unwrap_or_else(|| panic!("{overrides:?}: no land clearance in\n{stdout}"));
        assert_eq!(
            printed,
            format!("{:.4}", setup.land_clearance * 1e3),
            "{overrides:?}"
        );
    }
}

/// The pocket contact on the generated mesh against the analytic ball in a cylinder: a ball of
/// radius `R_b` whose centre is offset `s` from the axis of a pocket of radius `R_c` presses
/// `delta = s + R_b - R_c` into the wall along the offset, with the Hertz load `K delta^1.5`.
/// The mesh is faceted: its walls lie inside the ideal cylinder by up to
/// `R_c (1 - cos(pi/N))`, which bounds the error of `delta`. Checked in the cage's frame at the
/// pocket of ball 3, offsets circumferential and axial, with the cage's growth off (at speed the
/// hoop strain opens the pocket circumferentially by some 20 um, which is the point of growing
/// it, but not a cylinder any more). The normal within a facet angle of the ideal cylinder's
/// with the nearest point's direction (the default), within a tenth of one with the overlap's
/// resultant direction ([`cagewear::geometry::queries`], "Contact normal"; measured 0.0005,
/// 0.0005 and 0.019 degrees: the axial offset's contact lies on the seam between the pocket's
/// halves, and the overlap is summed over both).
#[test]
fn pocket_contact_matches_ball_in_cylinder() {
    for (normal, facets) in [("nearest_point", 1.0), ("overlap", 0.1)] {
        pocket_contact_with_normal(normal, facets);
    }
}

/// [`pocket_contact_matches_ball_in_cylinder`] with `ball_pocket.contact_normal = normal`, the
/// normal within `facets` facet angles of the ideal.
fn pocket_contact_with_normal(normal: &str, facets: f64) {
    let contact_normal = format!("ball_pocket.contact_normal={normal}");
    let m = model(&["operating_geometry.cage_growth=false", &contact_normal]);
    let setup = Setup::new(&m, &m.operating).unwrap();
    let p = &setup.params;
    let n = m.cage_meshes.pocket_segments[0] as f64;
    let pocket_radius = 0.5 * m.cage.pocket_diameter(m.balls.diameter);
    let faceting = pocket_radius * (1.0 - (std::f64::consts::PI / n).cos());
    let cage = Pose {
        centre: Vector3::zeros(),
        rotation: Matrix3::identity(),
        velocity: Vector3::zeros(),
        angular_velocity: Vector3::zeros(),
    };
    let frame = &p.pocket_frames[3];
    let settings = PocketSettings {
        damping_ratio: 0.0,
        friction_coefficient: 0.0,
        ..p.pocket
    };
    for (direction, name) in [
        ([0.0, 1.0, 0.0], "circumferential"),
        ([1.0, 0.0, 0.0], "axial"),
        ([0.6, -0.8, 0.0], "diagonal"),
    ] {
        let s = 0.5 * (m.cage.pocket_clearance) + 10e-6;
        let centre_pocket = [s * direction[0], s * direction[1], 0.2e-3];
        let centre = Vector3::from(frame.to_cage(centre_pocket));
        let ball = BallMotion {
            position: centre,
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        };
        let out = ball_pocket::contact(&ball, &cage, frame, &p.pocket_queries[3], &settings);
        assert_eq!(out.points, 1, "{name}: one wall touched");
        let delta = (out.load / settings.stiffness).powf(2.0 / 3.0);
        let ideal = 10e-6;
        assert!(
            delta >= ideal - 1e-9 && delta <= ideal + faceting + 1e-9,
            "{name}: penetration {delta:.4e} vs {ideal:.4e} (faceting {faceting:.2e})"
        );
        let normal = out.force_on_ball.normalize();
        let expected = -Vector3::from(frame.vector_to_cage(direction));
        assert!(
            normal.angle(&expected) < facets * 2.0 * std::f64::consts::PI / n,
            "{contact_normal}, {name}: normal {normal:?} vs {expected:?}"
        );
    }
}

/// The reference scenario runs 500 shaft revolutions with the free cage, and the summary's
/// cage section is filled and physical: the cage turns near the balls' orbital speed, its
/// centre orbits within the land clearance, and the land and pockets carry load.
#[test]
fn reference_runs_500_revolutions_with_the_free_cage() {
    let m = model(&[]);
    let setup = Setup::new(&m, &m.operating).unwrap();
    let period = 2.0 * std::f64::consts::PI / m.operating.shaft_speed;
    let length = RunLength {
        revolutions: 500.0,
        transient_revolutions: 50.0,
        samples_per_revolution: 12,
    };
    let mut stats = SummarySink::new(12, 50.0 * period);
    let thresholds = Thresholds {
        spread_limit: 0.25,
        collision_growth_limit: 3.0,
    };
    let mut stability = StabilitySink::new(
        12,
        50.0 * period,
        period,
        thresholds,
        0.5 * setup.land_clearance,
        m.operating.shaft_speed,
    );
    let mut sinks = Fanout {
        sinks: vec![&mut stats, &mut stability],
    };
    dynamics::run(&m, &setup, &setup.start, &length, &mut sinks).unwrap();
    drop(sinks);
    let s = stability.stability();
    let orbital = stats
        .statistics()
        .balls
        .iter()
        .map(|b| b.orbital_speed_mean_rad_s)
        .sum::<f64>()
        / 12.0;
    assert!(
        (s.speed_mean_rad_s - orbital).abs() < 0.02 * orbital,
        "cage speed {} vs ball orbit {orbital}",
        s.speed_mean_rad_s
    );
    let radial_clearance = 0.5 * setup.land_clearance;
    assert!(
        s.orbit_radius_mean_m > 0.0 && s.orbit_radius_mean_m < radial_clearance + 20e-6,
        "orbit {} vs clearance {radial_clearance}",
        s.orbit_radius_mean_m
    );
    assert!(s.pocket_force_peak_n > 0.0 && s.pocket_collisions > 0);
    assert!(s.land_force_mean_n >= 0.0);
}

/// The committed reference meshes (written by `cagewear mesh`) give the same run as the
/// generated ones, to the rounding of the OBJ text and its millimetres (an ulp of each vertex,
/// which the cage's pocket and land impacts amplify within the 3 revolutions: 3e-6 relative
/// on the loads measured at the reference's 0.381 mm land clearance; 1e-4 allowed, where a
/// mesh of other dimensions or units moves them by per cents); a mesh file with a flipped triangle is rejected with status 2, the file and the
/// triangle named.
#[test]
fn mesh_files_load_and_bad_ones_are_rejected() {
    let scenario = common::reference();
    let run = |extra: &[&str], out: &Path| {
        let mut args = vec![
            "dynamics",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--revolutions",
            "3",
            "--set",
            "run.transient_revolutions=1",
        ];
        args.extend_from_slice(extra);
        std::process::Command::new(env!("CARGO_BIN_EXE_cagewear"))
            .args(&args)
            .output()
            .unwrap()
    };
    let tmp = std::env::temp_dir().join(format!("cagewear-meshes-{}", std::process::id()));
    let generated = run(&[], &tmp.join("generated"));
    assert!(
        generated.status.success(),
        "{}",
        String::from_utf8_lossy(&generated.stderr)
    );
    let from_files = run(
        &[
            "--set",
            "cage.pocket.mesh=\"../meshes/reference/pocket.obj\"",
            "--set",
            "cage.land_mesh=\"../meshes/reference/cage_bore.obj\"",
        ],
        &tmp.join("files"),
    );
    assert!(
        from_files.status.success(),
        "{}",
        String::from_utf8_lossy(&from_files.stderr)
    );
    let load = |dir: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(tmp.join(dir).join("summary.json")).unwrap())
            .unwrap()
    };
    let (a, b) = (load("generated"), load("files"));
    for (x, y) in a["balls"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["balls"].as_array().unwrap())
    {
        let (p, q) = (
            x["outer_load_mean_n"].as_f64().unwrap(),
            y["outer_load_mean_n"].as_f64().unwrap(),
        );
        assert!((p - q).abs() < 1e-4 * p, "{p} vs {q}");
    }
    // Flip the first triangle of the pocket mesh.
    let text = std::fs::read_to_string(common::repo("meshes/reference/pocket.obj")).unwrap();
    let mut flipped = false;
    let bad: String = text
        .lines()
        .map(|l| {
            if !flipped && l.starts_with("f ") {
                flipped = true;
                let v: Vec<&str> = l.split_whitespace().collect();
                format!("f {} {} {}\n", v[1], v[3], v[2])
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::create_dir_all(&tmp).unwrap();
    let bad_path = tmp.join("flipped.obj");
    std::fs::write(&bad_path, bad).unwrap();
    let set = format!("cage.pocket.mesh=\"{}\"", bad_path.display());
    let rejected = run(&["--set", &set], &tmp.join("bad"));
    let stderr = String::from_utf8_lossy(&rejected.stderr);
    assert_eq!(rejected.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("flipped.obj") && stderr.contains("triangle 0"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&tmp).ok();
}

/// The regime classifier and the force balance on real runs of the reference bearing, 150
/// shaft revolutions each (the first 20 a transient): the study's 500 N rotating radial load
/// (load-locked whirl), 100 N (ball-set whirl, the study's regime), 500 N not rotating
/// (parked) and 100 N with 0.6 mm pockets (erratic; pure thrust, which read erratic here
/// before, was the cage's start spiralling out to its land: `src/stability/cage-regimes.md`).
/// The erratic case is read from three replicates, each ball's start moved by 5 nm (the
/// sweeps' default) with seeds 1 to 3, by their majority: its cage's motion is chaotic, and a
/// single run can sit near the classifier's boundary (the unperturbed start once read a
/// ball-set whirl at a whirl spread of 0.248 against the 0.25 limit, where six perturbed
/// replicates read 0.30 to 0.41). The other three cases are far from a boundary and run once.
/// In each run, the time-mean force balance in the whirl's frame closes to 2 % of the
/// larger of the centripetal force `m e W^2` and the land's force (Newton's law for a steady
/// orbit: the contacts' radial sum is `-m e W^2`, their tangential sum 0; the runs close to
/// 0.2 %); the rotating-load cases'
/// whirl direction stays put in the load's frame only when locked (coherence above 0.9
/// against below 0.2); and the quasi-static prediction of the ball's excursion over its pocket
/// play lies on the side of 1 that the regime says (`src/stability/cage-regimes.md`).
#[test]
fn real_runs_get_their_regimes_and_balance_their_forces() {
    use cagewear::stability::regime::Regime;
    let once = |overrides: &[&str]| vec![overrides.iter().map(|o| o.to_string()).collect()];
    let replicates = |overrides: &[&str]| -> Vec<Vec<String>> {
        (1..=3)
            .map(|seed| {
                let mut v: Vec<String> = overrides.iter().map(|o| o.to_string()).collect();
                v.push("run.ball_start_perturbation_nm=5".to_string());
                v.push(format!("run.ball_start_perturbation_seed={seed}"));
                v
            })
            .collect()
    };
    let cases = [
        (once(&[]), Regime::LoadLockedWhirl),
        (once(&["operating.radial_load_n=100"]), Regime::BallSetWhirl),
        (
            once(&["operating.radial_load_rotates_with_shaft=false"]),
            Regime::Parked,
        ),
        // Pockets looser than the land clearance at a light load: the whirl loses its steady
        // drive and reverses (`src/stability/cage-regimes.md`).
        (
            replicates(&[
                "operating.radial_load_n=100",
                "cage.pocket.clearance_mm=0.6",
            ]),
            Regime::Erratic,
        ),
    ];
    for (runs, expected) in cases {
        let mut agreeing = 0;
        let mut criteria = Vec::new();
        for overrides in &runs {
            let mut settings = vec!["run.transient_revolutions=20"];
            settings.extend(overrides.iter().map(String::as_str));
            let observed = common::observe(&settings, 150.0);
            let s = observed.stability.stability();
            if s.regime == expected {
                agreeing += 1;
            }
            criteria.push(format!("{overrides:?}: {:?}, {}", s.regime, s.criterion));
            check_balance(&observed, overrides, expected);
        }
        assert!(
            2 * agreeing > runs.len(),
            "{expected:?} in {agreeing} of {} runs: {criteria:#?}",
            runs.len()
        );
    }
}

/// The force balance and the whirl's coherence of one run of
/// [`real_runs_get_their_regimes_and_balance_their_forces`], which the regime `expected` of
/// its case says.
fn check_balance(
    observed: &cagewear::observed::Observed,
    overrides: &[String],
    expected: cagewear::stability::regime::Regime,
) {
    use cagewear::stability::regime::Regime;
    let b = observed.force_balance.balance();
    let name = format!("{overrides:?}");
    let c = b.centripetal_n;
    let scale = c.max(b.land_radial_n.abs());
    // A balance of real forces, not of rounding: the erratic cage's are the smallest
    // (0.9 N centripetal, its land force 0.7 N).
    assert!(scale > 0.5, "{name}: {b:?}");
    let radial = b.land_radial_n + b.pockets_radial_n + c;
    let tangential = b.land_tangential_n + b.pockets_tangential_n;
    assert!(
        radial.abs() < 0.02 * scale && tangential.abs() < 0.02 * scale,
        "{name}: radial {radial:.3} N, tangential {tangential:.3} N of {scale:.3} N"
    );
    let predicted = b.kinematic_ball_excursion_over_pocket_play;
    match expected {
        Regime::LoadLockedWhirl => {
            assert!(b.whirl_load_coherence > 0.9, "{name}: {b:?}");
            assert!(predicted > 1.0, "{name}: {predicted}");
        }
        Regime::BallSetWhirl => {
            assert!(b.whirl_load_coherence < 0.2, "{name}: {b:?}");
            assert!(predicted < 1.0, "{name}: {predicted}");
        }
        _ => {}
    }
}

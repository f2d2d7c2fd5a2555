//! The quasi-static solver against closed forms and independent reconstructions.
//!
//! Every expected number here is computed in the test from the scenario's inputs (closed forms
//! of Harris & Kotzalas, *Rolling Bearing Analysis*, 5th ed.), or reconstructed from the
//! reported per-ball results with equations written out here (equilibrium, kinematics), never
//! read back from the solver's own answer for the same quantity. Hertz stiffnesses come from
//! `cagewear::contact::hertz`, which has its own tests against Johnson and a 40-digit reference.
//!
//! Frame (as the solver documents it): bearing axis x; ball `j` at azimuth
//! `psi_j = 2 pi j / Z` from +y, `e_r = (0, cos psi, sin psi)`, `e_theta = e_x x e_r`; in a
//! ball's meridian plane `(x, r)`, the inner contact normal from the ball centre is
//! `n_i = (-sin a_i, -cos a_i)`, the outer `n_o = (sin a_o, cos a_o)`.
//!
//! No published high-speed worked example with its full input data and printed results could
//! be found (searched: Harris' 218 angular-contact example at speed, Jones 1960, NASA TN D-7870
//! and the 120-mm bore reports, OpenJones' example cases), so there is no such test here.

mod common;

use cagewear::contact::hertz::{Curvatures, HertzContact, effective_modulus, series_stiffness};
use cagewear::model::Model;
use cagewear::quasi_static::{self, Solution};
use common::reference;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

const RIGID: [&str; 3] = [
    "operating_geometry.ring_growth=false",
    "operating_geometry.fits=false",
    "operating_geometry.cage_growth=false",
];

/// Load `path` with `overrides`, build the model and solve at its operating point.
fn solve(path: &Path, overrides: &[&str]) -> (Model, Solution) {
    let model = common::model_of(path, overrides);
    let solution = quasi_static::solve(&model, &model.operating)
        .unwrap_or_else(|e| panic!("{overrides:?}: {e}"));
    (model, solution)
}

/// The reference scenario with the free contact angle replaced by a diametral clearance, written
/// to a file in the test's temporary directory (the two keys are exclusive, so an override
/// cannot switch from one to the other).
fn reference_with_clearance(clearance_mm: f64, name: &str) -> PathBuf {
    let text = std::fs::read_to_string(reference()).unwrap();
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("free_contact_angle_deg"))
        .expect("free angle line");
    let text = text.replace(line, &format!("diametral_clearance_mm = {clearance_mm:?}"));
    let path =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}-{}.toml", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

fn rel(actual: f64, expected: f64) -> f64 {
    ((actual - expected) / expected).abs()
}

/// Hertz load-deflection constants (inner, outer) of one ball at contact angle `alpha`, from the
/// scenario's materials and the model's groove geometry (Harris & Kotzalas, Essential Concepts,
/// ch. 6 curvatures; `HertzContact::stiffness`).
fn hertz_constants(model: &Model, alpha: f64) -> (f64, f64) {
    let (ball, inner, outer) = (
        &model.ball_material,
        &model.inner_ring.material,
        &model.outer_ring.material,
    );
    let g = &model.grooves;
    let e_i = effective_modulus(
        ball.elastic_modulus_pa,
        ball.poisson_ratio,
        inner.elastic_modulus_pa,
        inner.poisson_ratio,
    );
    let e_o = effective_modulus(
        ball.elastic_modulus_pa,
        ball.poisson_ratio,
        outer.elastic_modulus_pa,
        outer.poisson_ratio,
    );
    let (d, dm) = (g.ball_diameter, g.pitch_diameter);
    let k_i = HertzContact::new(
        &Curvatures::ball_inner_race(d, dm, alpha, g.inner_curvature_factor),
        e_i,
    )
    .unwrap()
    .stiffness();
    let k_o = HertzContact::new(
        &Curvatures::ball_outer_race(d, dm, alpha, g.outer_curvature_factor),
        e_o,
    )
    .unwrap()
    .stiffness();
    (k_i, k_o)
}

/// The contact angle of a bearing under pure thrust `fa` at rest, from Harris' equation
/// (Harris & Kotzalas, Essential Concepts, ch. 7, "Thrust-loaded ball bearings"):
/// `F_a = Z K (A0)^1.5 sin a (cos a0 / cos a - 1)^1.5`, `K` the series Hertz constant of the
/// two contacts at `a`, `A0` the groove centres' distance and `a0` the free contact angle;
/// solved by bisection on `(a0, 80 deg)` to 1e-16 rad.
fn thrust_contact_angle(model: &Model, big_a0: f64, a0: f64, fa: f64) -> f64 {
    let z = model.balls.count as f64;
    let thrust = |a: f64| {
        let (k_i, k_o) = hertz_constants(model, a);
        z * series_stiffness(k_i, k_o)
            * big_a0.powf(1.5)
            * a.sin()
            * (a0.cos() / a.cos() - 1.0).powf(1.5)
    };
    let (mut lo, mut hi) = (a0.max(1e-6), 80f64.to_radians());
    assert!(thrust(hi) > fa);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if thrust(mid) > fa {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo < 1e-16 {
            break;
        }
    }
    0.5 * (lo + hi)
}

type V3 = [f64; 3];

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(k: f64, a: V3) -> V3 {
    [k * a[0], k * a[1], k * a[2]]
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// A meridian-plane vector `(x, r)` of the ball at azimuth `psi`, in 3-D.
fn meridian_to_3d(psi: f64, v: [f64; 2]) -> V3 {
    [v[0], v[1] * psi.cos(), v[1] * psi.sin()]
}

fn psi(j: usize, z: usize) -> f64 {
    2.0 * PI * j as f64 / z as f64
}

// ---------------------------------------------------------------------------------------------
// 1. Stribeck: zero clearance, pure radial load, at rest.
//
// Source: Harris & Kotzalas, Rolling Bearing Analysis, 5th ed., Essential Concepts, ch. 7
// ("Radially loaded ball and roller bearings", zero clearance): the radial deflection of the
// ball at azimuth psi_j is delta_r cos(psi_j), so Q_j = Q_max cos(psi_j)^1.5 for |psi_j| < 90 deg
// and 0 otherwise, F_r = sum_j Q_j cos(psi_j) gives Q_max = F_r / sum_j cos(psi_j)^2.5 (the
// discrete sum over the loaded balls), and Q_max = K_n delta_r^1.5 with K_n the series
// combination of the inner and outer Hertz constants (ch. 7, K_n = [(1/K_i)^(2/3) +
// (1/K_o)^(2/3)]^(-3/2)), both at contact angle 0. Stribeck's approximation Q_max = 4.37 F_r / Z
// is printed, not asserted (it assumes a different sum).
//
// Both ways of giving zero clearance are tested: free contact angle 0 and diametral clearance 0.
//
// Tolerance: loads 1e-7 of Q_max, delta_r 1e-7 relative, contact angles 1e-6 deg. The ring's
// force residual stops below 1e-9 of the load (`relative_force_tolerance`), and with contact
// angle 0 the closed form is exact for this geometry (the solver keeps the component of the ring
// displacement in each ball's meridian plane, delta_r cos psi, as the closed form does), so
// these margins are ~100 times the convergence error while a 1e-5 change in any load fails.
// ---------------------------------------------------------------------------------------------
#[test]
fn stribeck_zero_clearance_pure_radial_load_at_rest() {
    let clearance_file = reference_with_clearance(0.0, "zero-clearance");
    let cases: [(&str, PathBuf, Vec<&str>); 2] = [
        (
            "free contact angle 0",
            reference(),
            vec!["bearing.free_contact_angle_deg=0"],
        ),
        ("diametral clearance 0", clearance_file, vec![]),
    ];
    for (label, path, extra) in cases {
        let fr = 1000.0;
        let mut overrides = vec![
            "operating.shaft_speed_rpm=0",
            "operating.thrust_load_n=0",
            "operating.radial_load_n=1000",
            "operating.inner_race_tilt=fixed",
        ];
        overrides.extend(RIGID);
        overrides.extend(extra);
        let (model, s) = solve(&path, &overrides);
        assert_eq!(model.grooves.free_contact_angle, 0.0, "{label}");
        let z = model.balls.count;
        let (k_i, k_o) = hertz_constants(&model, 0.0);
        let k_n = series_stiffness(k_i, k_o);
        let cosines: Vec<f64> = (0..z).map(|j| psi(j, z).cos()).collect();
        // Loaded: |psi| < 90 deg (cos psi of the balls at exactly 90 deg rounds to ~6e-17).
        let sum: f64 = cosines
            .iter()
            .filter(|c| **c > 1e-12)
            .map(|c| c.powf(2.5))
            .sum();
        let q_max = fr / sum;
        let delta_r = (q_max / k_n).powf(2.0 / 3.0);
        println!(
            "{label}: Z = {z}, K_n = {k_n:.6e} N/m^1.5, Q_max = {q_max:.6} N (Stribeck 4.37 Fr/Z = {:.6} N), delta_r = {:.6} um (solver {:.6} um)",
            4.37 * fr / z as f64,
            delta_r * 1e6,
            s.inner_race.radial_displacement_m * 1e6
        );
        for (j, b) in s.balls.iter().enumerate() {
            let expected = if cosines[j] > 1e-12 {
                q_max * cosines[j].powf(1.5)
            } else {
                0.0
            };
            println!(
                "  psi {:6.1}: Qi {:.9} Qo {:.9} expected {:.9}",
                b.azimuth_deg, b.inner_load_n, b.outer_load_n, expected
            );
            for (what, q) in [("inner", b.inner_load_n), ("outer", b.outer_load_n)] {
                assert!(
                    (q - expected).abs() <= 1e-7 * q_max,
                    "{label}: ball {j} {what} load {q} vs closed form {expected} (error {:.3e} of Q_max)",
                    (q - expected).abs() / q_max
                );
            }
            if expected > 0.0 {
                for a in [b.inner_contact_angle_deg, b.outer_contact_angle_deg] {
                    assert!(
                        a.abs() < 1e-6,
                        "{label}: ball {j} contact angle {a} deg, expected 0"
                    );
                }
            }
        }
        let r = &s.inner_race;
        assert!(
            rel(r.radial_displacement_m, delta_r) < 1e-7,
            "{label}: delta_r {} vs {delta_r}",
            r.radial_displacement_m
        );
        assert!(
            r.radial_displacement_perpendicular_m.abs() < 1e-7 * delta_r,
            "{label}: perpendicular {}",
            r.radial_displacement_perpendicular_m
        );
        assert!(
            r.axial_displacement_m.abs() < 1e-3 * delta_r,
            "{label}: axial {}",
            r.axial_displacement_m
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 2. Pure thrust, at rest, angular contact (reference geometry, rigid rings).
//
// Source: Harris & Kotzalas, Essential Concepts, ch. 7 ("Thrust-loaded ball bearings"):
// F_a = Z K_n A0^1.5 sin(a) (cos a0 / cos a - 1)^1.5, A0 = (f_i + f_o - 1) D, K_n the series
// combination of the inner and outer Hertz constants at contact angle a. The equation is solved
// here for a by bisection. Then Q = F_a / (Z sin a), and the axial displacement of the inner
// ring: the groove centres stay A0 cos a0 apart radially (rigid rings, no radial load) and the
// line between them turns to angle a, so their axial distance becomes A0 cos a0 tan a and
// delta_a = A0 cos a0 tan a - A0 sin a0 (= (A0 + delta_n) sin a - A0 sin a0 with
// delta_n = A0 (cos a0 / cos a - 1), Harris' form).
//
// Tolerances: the ring stops at a force residual below 1e-9 F_a. d ln F_a / d a is about 28 per
// rad here (the (cos a0/cos a - 1)^1.5 factor dominates), so the angle carries ~4e-11 rad
// (2e-9 deg) of convergence error: asserted to 1e-7 deg; Q to 1e-8 relative; delta_a to 1e-7
// relative (d delta_a / d a = A0 cos a0 / cos^2 a). All balls identical to 1e-9 relative (the
// problem is axisymmetric; only rounding and the radial residual can split them).
// ---------------------------------------------------------------------------------------------
#[test]
fn pure_thrust_at_rest_matches_harris_closed_form() {
    let fa = 1000.0;
    let mut overrides = vec![
        "operating.shaft_speed_rpm=0",
        "operating.thrust_load_n=1000",
        "operating.radial_load_n=0",
        "operating.inner_race_tilt=fixed",
    ];
    overrides.extend(RIGID);
    let (model, s) = solve(&reference(), &overrides);
    let g = &model.grooves;
    let z = model.balls.count as f64;
    let a0 = g.free_contact_angle;
    let big_a0 = (g.inner_curvature_factor + g.outer_curvature_factor - 1.0) * g.ball_diameter;
    let a = thrust_contact_angle(&model, big_a0, a0, fa);
    let q = fa / (z * a.sin());
    let delta_a = big_a0 * a0.cos() * a.tan() - big_a0 * a0.sin();
    let b0 = &s.balls[0];
    println!(
        "closed form: a = {:.9} deg, Q = {q:.9} N, delta_a = {:.9} um; solver: a_i = {:.9} deg, a_o = {:.9} deg, Qi = {:.9} N, Qo = {:.9} N, delta_a = {:.9} um",
        a.to_degrees(),
        delta_a * 1e6,
        b0.inner_contact_angle_deg,
        b0.outer_contact_angle_deg,
        b0.inner_load_n,
        b0.outer_load_n,
        s.inner_race.axial_displacement_m * 1e6
    );
    for (j, b) in s.balls.iter().enumerate() {
        for (what, angle) in [
            ("inner", b.inner_contact_angle_deg),
            ("outer", b.outer_contact_angle_deg),
        ] {
            assert!(
                (angle - a.to_degrees()).abs() < 1e-7,
                "ball {j} {what} angle {angle} vs {}",
                a.to_degrees()
            );
        }
        for (what, load) in [("inner", b.inner_load_n), ("outer", b.outer_load_n)] {
            assert!(rel(load, q) < 1e-8, "ball {j} {what} load {load} vs {q}");
        }
        for (what, x, x0) in [
            ("inner load", b.inner_load_n, b0.inner_load_n),
            ("outer load", b.outer_load_n, b0.outer_load_n),
            (
                "inner angle",
                b.inner_contact_angle_deg,
                b0.inner_contact_angle_deg,
            ),
            (
                "outer angle",
                b.outer_contact_angle_deg,
                b0.outer_contact_angle_deg,
            ),
        ] {
            assert!(
                rel(x, x0) < 1e-9,
                "ball {j} {what} {x} differs from ball 0 {x0}"
            );
        }
    }
    let r = &s.inner_race;
    assert!(
        rel(r.axial_displacement_m, delta_a) < 1e-7,
        "delta_a {} vs {delta_a}",
        r.axial_displacement_m
    );
    assert!(
        r.radial_displacement_m.abs() < 1e-9 * delta_a
            && r.radial_displacement_perpendicular_m.abs() < 1e-9 * delta_a,
        "{r:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// 3. The static limit: at 1e-3 rpm the solution equals the one at rest.
//
// Source: Harris & Kotzalas, Advanced Concepts, ch. 3: the speed enters the ball equilibrium
// only through the centrifugal force m omega_m^2 r and the gyroscopic moment
// J omega_m omega_R sin(beta), both O(omega^2); at 1e-3 rpm (1.05e-4 rad/s) they are ~1e-13 N and
// ~1e-17 N m, far below the solver's tolerance, so the high-speed equations must reduce to the
// static ones (Essential Concepts, ch. 7) continuously.
//
// Two cases, each with the reference operating geometry (fits included in both solves; ring
// growth is O(omega^2) too): the reference loads (1000 N thrust + 500 N radial, ring held
// aligned), as asked, and pure thrust (1000 N).
//
// Tolerance: loads 1e-7 of the largest load, angles 1e-6 deg, ring displacements 1e-7 of the
// largest. Each solve stops at a relative force residual below 1e-9, so two solves of the same
// problem may differ by ~1e-9 times the condition of the ring's stiffness matrix (a few tens);
// the physical difference is ~1e-16.
// ---------------------------------------------------------------------------------------------
/// Solve at rest and at 1e-3 rpm with `overrides` and compare, with the tolerances above.
fn assert_static_limit(label: &str, overrides: &[&str]) {
    let with_speed = |rpm: &'static str| {
        let mut all: Vec<&str> = overrides.to_vec();
        all.push(rpm);
        solve(&reference(), &all).1
    };
    let rest = with_speed("operating.shaft_speed_rpm=0");
    let slow = with_speed("operating.shaft_speed_rpm=1e-3");
    let q_scale = rest
        .balls
        .iter()
        .map(|b| b.inner_load_n.max(b.outer_load_n))
        .fold(0.0, f64::max);
    let (mut dq, mut da) = (0.0f64, 0.0f64);
    for (j, (r, s)) in rest.balls.iter().zip(&slow.balls).enumerate() {
        for (what, x, y) in [
            ("inner load", r.inner_load_n, s.inner_load_n),
            ("outer load", r.outer_load_n, s.outer_load_n),
        ] {
            dq = dq.max((x - y).abs());
            assert!(
                (x - y).abs() <= 1e-7 * q_scale,
                "{label}: ball {j} {what}: rest {x} vs 1e-3 rpm {y}"
            );
        }
        for (what, x, y) in [
            (
                "inner angle",
                r.inner_contact_angle_deg,
                s.inner_contact_angle_deg,
            ),
            (
                "outer angle",
                r.outer_contact_angle_deg,
                s.outer_contact_angle_deg,
            ),
        ] {
            da = da.max((x - y).abs());
            assert!(
                (x - y).abs() <= 1e-6,
                "{label}: ball {j} {what}: rest {x} deg vs 1e-3 rpm {y} deg"
            );
        }
        assert!(
            s.centrifugal_force_n < 1e-10 && s.gyroscopic_moment_n_m.abs() < 1e-12,
            "{label}: ball {j}: {s:?}"
        );
    }
    let (a, b) = (&rest.inner_race, &slow.inner_race);
    let d_scale = a
        .axial_displacement_m
        .abs()
        .max(a.radial_displacement_m.abs());
    let mut dd = 0.0f64;
    for (what, x, y) in [
        ("axial", a.axial_displacement_m, b.axial_displacement_m),
        ("radial", a.radial_displacement_m, b.radial_displacement_m),
        (
            "perpendicular",
            a.radial_displacement_perpendicular_m,
            b.radial_displacement_perpendicular_m,
        ),
    ] {
        dd = dd.max((x - y).abs());
        assert!(
            (x - y).abs() <= 1e-7 * d_scale,
            "{label}: ring {what}: rest {x} m vs 1e-3 rpm {y} m"
        );
    }
    println!(
        "{label}, rest vs 1e-3 rpm: max load difference {dq:.3e} N (of {q_scale:.3} N), max angle difference {da:.3e} deg, max displacement difference {dd:.3e} m (of {d_scale:.3e} m)"
    );
}

/// The reference loads, 1000 N thrust + 500 N radial, ring held aligned.
///
/// At the time of writing this fails: the solver returns "ball 4 (azimuth 120.0 deg): no
/// equilibrium found" at 1e-3 rpm (and at every speed tried from 1e-6 to 700 rpm), while it
/// solves at 0 and from 1000 rpm up. See the report that came with this file: the ring's starting
/// guess unloads balls, an unloaded ball has no equilibrium at a non-zero speed, and that error
/// aborts the ring's Newton solve; and the ball tolerance sits at the rounding floor.
#[test]
fn zero_speed_is_the_limit_of_low_speed() {
    assert_static_limit("reference loads", &[]);
}

/// The same limit under pure thrust (1000 N), where the solver does converge at 1e-3 rpm.
#[test]
fn zero_speed_is_the_limit_of_low_speed_pure_thrust() {
    assert_static_limit("pure thrust", &["operating.radial_load_n=0"]);
}

// ---------------------------------------------------------------------------------------------
// 4. High speed, pure thrust: physical checks at 63 500 rpm (reference geometry).
//
// Source: Harris & Kotzalas, Advanced Concepts, ch. 3 (Jones' high-speed model, outer race
// control). Reconstructed here from the reported fields:
// - centrifugal force F_c = m omega_m^2 r_c, m = rho pi D^3 / 6 (from the scenario's density);
// - gyroscopic moment M_g = J omega_m omega_R sin(beta), J = m D^2 / 10;
// - ball equilibrium in its meridian plane: the races push the ball with -Q n plus the friction
//   f t that carries M_g, t = e_theta x n = (-n_r, n_x), friction f_o = 2 M_g / D at the outer
//   contact and none at the inner under outer race control (lambda_o = 2, lambda_i = 0); so
//   axial:  Q_i sin a_i - Q_o sin a_o - f_o cos a_o = 0,
//   radial: Q_o cos a_o - Q_i cos a_i - f_o sin a_o = F_c;
//   (the moment of f t about the ball centre is (D/2) f e_theta, hence f_o = 2 M_g / D);
// - orbital speed with a fixed outer race (Harris' eq. for omega_m with race control):
//   omega_m / omega_i = (1 - g cos a_i)(cos a_o + tan b sin a_o) /
//       [(1 + g cos a_o)(cos a_i + tan b sin a_i) + (1 - g cos a_i)(cos a_o + tan b sin a_o)],
//   tan b = sin a_o / (cos a_o + g), g = D / (2 r_c) with r_c the ball centre's orbit radius;
// - ring axial balance: Z (Q_i sin a_i + f_i cos a_i) = F_a, f_i = 0.
//
// Tolerances: each ball's own solve stops at a force residual of 1e-12 of the load scale
// (1000 N), so the ball balances are asserted to 1e-9 of F_a; the ring to 1e-8 of F_a (its
// solve stops at 1e-9); F_c, M_g and omega_m are closed forms of the reported values, asserted
// to 1e-12 relative (rounding). Balls identical to 1e-9 relative.
// ---------------------------------------------------------------------------------------------
#[test]
fn high_speed_pure_thrust_balances_and_kinematics() {
    let fa = 1000.0;
    let (model, s) = solve(&reference(), &["operating.radial_load_n=0"]);
    let omega_i = 63500.0 * 2.0 * PI / 60.0;
    assert_eq!(model.operating.shaft_speed, omega_i);
    let d = model.balls.diameter;
    let mass = model.ball_material.density_kg_m3 * PI * d.powi(3) / 6.0;
    let inertia = mass * d * d / 10.0;
    let b0 = s.balls[0].clone();
    let mut axial_ring = 0.0;
    for (j, b) in s.balls.iter().enumerate() {
        let (ai, ao) = (
            b.inner_contact_angle_deg.to_radians(),
            b.outer_contact_angle_deg.to_radians(),
        );
        let (qi, qo) = (b.inner_load_n, b.outer_load_n);
        let rc = b.centre_radial_m;
        let wm = b.orbital_speed_rad_s;
        let beta = b.attitude_angle_deg.to_radians();
        let fc = mass * wm * wm * rc;
        let mg = inertia * wm * b.spin_speed_rad_s * beta.sin();
        assert!(
            rel(b.centrifugal_force_n, fc) < 1e-12,
            "ball {j}: F_c {} vs {fc}",
            b.centrifugal_force_n
        );
        assert!(
            rel(b.gyroscopic_moment_n_m, mg) < 1e-12,
            "ball {j}: M_g {} vs {mg}",
            b.gyroscopic_moment_n_m
        );
        let fo = 2.0 * mg / d;
        let axial = qi * ai.sin() - qo * ao.sin() - fo * ao.cos();
        let radial = qo * ao.cos() - qi * ai.cos() - fo * ao.sin() - fc;
        assert!(
            axial.abs() < 1e-9 * fa && radial.abs() < 1e-9 * fa,
            "ball {j}: unbalanced axial {axial:.3e} N, radial {radial:.3e} N"
        );
        let g = d / (2.0 * rc);
        let tan_b = ao.sin() / (ao.cos() + g);
        assert!(
            (beta - tan_b.atan()).abs() < 1e-12,
            "ball {j}: attitude {beta} vs Harris {}",
            tan_b.atan()
        );
        let outer_term = (1.0 - g * ai.cos()) * (ao.cos() + tan_b * ao.sin());
        let inner_term = (1.0 + g * ao.cos()) * (ai.cos() + tan_b * ai.sin());
        let wm_harris = omega_i * outer_term / (inner_term + outer_term);
        assert!(
            rel(wm, wm_harris) < 1e-12,
            "ball {j}: orbital speed {wm} vs Harris {wm_harris}"
        );
        assert!(qo > qi, "ball {j}: outer load {qo} not above inner {qi}");
        assert!(ao < ai, "ball {j}: outer angle {ao} not below inner {ai}");
        for (what, x, x0) in [
            ("inner load", b.inner_load_n, b0.inner_load_n),
            ("outer load", b.outer_load_n, b0.outer_load_n),
            (
                "inner angle",
                b.inner_contact_angle_deg,
                b0.inner_contact_angle_deg,
            ),
            (
                "outer angle",
                b.outer_contact_angle_deg,
                b0.outer_contact_angle_deg,
            ),
            (
                "orbital speed",
                b.orbital_speed_rad_s,
                b0.orbital_speed_rad_s,
            ),
        ] {
            assert!(
                rel(x, x0) < 1e-9,
                "ball {j} {what} {x} differs from ball 0 {x0}"
            );
        }
        axial_ring += qi * ai.sin();
        if j == 0 {
            let nominal = {
                let g = d / model.grooves.pitch_diameter;
                let tan_b = ao.sin() / (ao.cos() + g);
                let o = (1.0 - g * ai.cos()) * (ao.cos() + tan_b * ao.sin());
                omega_i * o / ((1.0 + g * ao.cos()) * (ai.cos() + tan_b * ai.sin()) + o)
            };
            println!(
                "63500 rpm, pure thrust: Qi {qi:.6} N, Qo {qo:.6} N, ai {:.6} deg, ao {:.6} deg, Fc {fc:.6} N, Mg {mg:.6e} N m, omega_m {wm:.6} rad/s (Harris with nominal d_m: {nominal:.6}), attitude {:.6} deg",
                ai.to_degrees(),
                ao.to_degrees(),
                beta.to_degrees()
            );
        }
    }
    assert!(
        (axial_ring - fa).abs() < 1e-8 * fa,
        "ring axial balance: Z Qi sin ai = {axial_ring} vs {fa}"
    );
}

// ---------------------------------------------------------------------------------------------
// 6. Race-control hypotheses (reference scenario, 63 500 rpm, combined load).
//
// Source: Harris & Kotzalas, Advanced Concepts, ch. 3 ("Ball speeds", Jones' race control):
// outer race control means no spin at the outer contact, tan b = sin a_o / (cos a_o + g);
// inner race control no spin at the inner contact, tan b = sin a_i / (cos a_i - g); with
// g = D / (2 r_c). `none` (the solver's own option): the axis normal to the line through the two
// contact points, whose direction in the meridian plane is at (a_i + a_o) / 2.
//
// Spins are reconstructed here from the reported speeds, not taken from the solver: the ball's
// rotation relative to its orbiting frame, omega_R (cos b, -sin b), is negative for a positive
// shaft speed; its magnitude is checked against rolling at the outer contact,
// (D/2) omega_R cos(a_o - b) = -omega_m r_o, r_o = r_c + (D/2) cos a_o, and at the inner,
// -(D/2) omega_R cos(a_i - b) = (omega_i - omega_m) r_i, r_i = r_c - (D/2) cos a_i; then the
// spin relative to each race along its contact normal:
// outer: omega_m sin a_o + omega_R sin(a_o - b); inner: (omega_i - omega_m) sin a_i +
// omega_R sin(b - a_i).
//
// Tolerances: spins 1e-9 of the shaft speed, attitudes 1e-12 rad, rolling conditions 1e-12
// relative: all are closed forms of the reported values, so only rounding remains; a spin that is
// not suppressed is ~1e3 rad/s here.
// ---------------------------------------------------------------------------------------------
#[test]
fn race_control_hypotheses() {
    let omega_i = 63500.0 * 2.0 * PI / 60.0;
    for control in ["outer", "inner", "none"] {
        let set = format!("quasi_static.race_control={control}");
        let (model, s) = solve(&reference(), &[set.as_str()]);
        let d = model.balls.diameter;
        let half_d = 0.5 * d;
        let mut largest_free_spin = 0.0f64;
        for (j, b) in s.balls.iter().enumerate() {
            let (ai, ao) = (
                b.inner_contact_angle_deg.to_radians(),
                b.outer_contact_angle_deg.to_radians(),
            );
            let beta = b.attitude_angle_deg.to_radians();
            let (rc, wm) = (b.centre_radial_m, b.orbital_speed_rad_s);
            let wr = -b.spin_speed_rad_s;
            let (ri, ro) = (rc - half_d * ai.cos(), rc + half_d * ao.cos());
            assert!(
                rel(half_d * wr * (ao - beta).cos(), -wm * ro) < 1e-12,
                "{control} ball {j}: outer rolling"
            );
            assert!(
                rel(-half_d * wr * (ai - beta).cos(), (omega_i - wm) * ri) < 1e-12,
                "{control} ball {j}: inner rolling"
            );
            let outer_spin = wm * ao.sin() + wr * (ao - beta).sin();
            let inner_spin = (omega_i - wm) * ai.sin() + wr * (beta - ai).sin();
            assert!(
                (outer_spin - b.outer_spin_rad_s).abs() < 1e-9 * omega_i,
                "{control} ball {j}: outer spin {} vs {outer_spin}",
                b.outer_spin_rad_s
            );
            assert!(
                (inner_spin - b.inner_spin_rad_s).abs() < 1e-9 * omega_i,
                "{control} ball {j}: inner spin {} vs {inner_spin}",
                b.inner_spin_rad_s
            );
            let g = d / (2.0 * rc);
            match control {
                "outer" => {
                    assert!(
                        outer_spin.abs() < 1e-9 * omega_i,
                        "outer control ball {j}: outer spin {outer_spin}"
                    );
                    assert!(
                        (beta - ao.sin().atan2(ao.cos() + g)).abs() < 1e-12,
                        "outer control ball {j}: attitude"
                    );
                    largest_free_spin = largest_free_spin.max(inner_spin.abs());
                }
                "inner" => {
                    assert!(
                        inner_spin.abs() < 1e-9 * omega_i,
                        "inner control ball {j}: inner spin {inner_spin}"
                    );
                    assert!(
                        (beta - ai.sin().atan2(ai.cos() - g)).abs() < 1e-12,
                        "inner control ball {j}: attitude"
                    );
                    largest_free_spin = largest_free_spin.max(outer_spin.abs());
                }
                _ => {
                    assert!(
                        (beta - 0.5 * (ai + ao)).abs() < 1e-12,
                        "no control ball {j}: attitude {beta} vs {}",
                        0.5 * (ai + ao)
                    );
                    largest_free_spin =
                        largest_free_spin.max(outer_spin.abs().min(inner_spin.abs()));
                }
            }
        }
        let b = &s.balls[0];
        println!(
            "{control} control, ball 0: ai {:.4} deg, ao {:.4} deg, attitude {:.4} deg, inner spin {:.3} rad/s, outer spin {:.3} rad/s, orbit {:.3} rad/s",
            b.inner_contact_angle_deg,
            b.outer_contact_angle_deg,
            b.attitude_angle_deg,
            b.inner_spin_rad_s,
            b.outer_spin_rad_s,
            b.orbital_speed_rad_s
        );
        // The other contact does spin: the hypotheses are not all the same state.
        assert!(
            largest_free_spin > 1e-3 * omega_i,
            "{control}: no spin left anywhere ({largest_free_spin})"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 7. Moment (and force) equilibrium of a ring free to tilt under an applied tilting moment.
//
// Source: Newton's laws for the inner ring (rigid body): the sum of forces and of moments on it
// vanishes (Harris & Kotzalas, Advanced Concepts, ch. 3, the inner-ring equilibrium equations,
// written here in vector form instead). Reconstructed in 3-D from the reported per-ball results
// only: ball centre C = x e_x + r e_r at the ball's azimuth, inner normal n_i =
// (-sin a_i, -cos a_i) in (x, r), contact point P = C + (D/2) n_i; the ring pushes the ball
// with -Q_i n_i + f_i t_i, so the ball pushes the ring with Q_i n_i - f_i t_i (f_i = 0 under outer
// race control, every outer contact being loaded). The applied loads act at the ring's
// (displaced) centre c = (dx, dy, dz), so moments are taken about c; the applied moment is
// M e_z (with the forces balanced, the moment about c equals that about the origin).
//
// Case: the reference scenario at 63 500 rpm, 1000 N thrust, 500 N radial, M = 5 N m, ring free.
//
// Tolerance: forces 1e-8 of the load scale (1000 N), moments 1e-8 of the load scale times the
// pitch radius: the ring's solve stops at 1e-9 of those scales, and the reconstruction is
// rounding-exact. Forgetting a ball's contribution, or any moment arm error of 1 um, fails.
// ---------------------------------------------------------------------------------------------
#[test]
fn free_tilt_balances_applied_moment() {
    let moment = 5.0;
    let (model, s) = solve(
        &reference(),
        &[
            "operating.inner_race_tilt=free",
            "operating.tilting_moment_z_n_m=5",
        ],
    );
    let op = &model.operating;
    let z = s.balls.len();
    let d = model.balls.diameter;
    let lever = 0.5 * model.grooves.pitch_diameter;
    let force_scale = op.thrust_load.max(op.radial_load);
    let r = &s.inner_race;
    let centre = [
        r.axial_displacement_m,
        r.radial_displacement_m,
        r.radial_displacement_perpendicular_m,
    ];
    let mut force = [op.thrust_load, op.radial_load, 0.0];
    let mut torque = [0.0, 0.0, moment];
    for (j, b) in s.balls.iter().enumerate() {
        let p = psi(j, z);
        assert!(
            (b.azimuth_deg - p.to_degrees()).abs() < 1e-9,
            "ball {j} azimuth {}",
            b.azimuth_deg
        );
        assert!(
            b.outer_load_n > 0.0,
            "ball {j}: outer contact unloaded; friction shares would move"
        );
        let ai = b.inner_contact_angle_deg.to_radians();
        let n = [-ai.sin(), -ai.cos()];
        let c = meridian_to_3d(p, [b.centre_axial_m, b.centre_radial_m]);
        let point = add(c, scale(0.5 * d, meridian_to_3d(p, n)));
        let on_ring = meridian_to_3d(p, [b.inner_load_n * n[0], b.inner_load_n * n[1]]);
        force = add(force, on_ring);
        torque = add(torque, cross(sub(point, centre), on_ring));
    }
    println!(
        "free tilt, M = {moment} N m: tilt {:.6e} rad (perpendicular {:.6e} rad), residual force {:?} N, moment {:?} N m, holding {} / {} N m",
        r.tilt_rad,
        r.tilt_perpendicular_rad,
        force,
        torque,
        r.holding_moment_n_m,
        r.holding_moment_perpendicular_n_m
    );
    for k in 0..3 {
        assert!(
            force[k].abs() < 1e-8 * force_scale,
            "force component {k} unbalanced: {:.3e} N",
            force[k]
        );
        assert!(
            torque[k].abs() < 1e-8 * force_scale * lever,
            "moment component {k} unbalanced: {:.3e} N m",
            torque[k]
        );
    }
    assert!(r.tilt_rad.abs() > 0.0, "the ring did not tilt");
    assert_eq!(
        (r.holding_moment_n_m, r.holding_moment_perpendicular_n_m),
        (0.0, 0.0)
    );
}

// ---------------------------------------------------------------------------------------------
// 8. The `quasi-static --json` command: shape of its output (the keys are the interface the
// dynamics and post-processing read), and the low-friction reference scenario runs too.
// ---------------------------------------------------------------------------------------------
#[test]
fn quasi_static_json_command() {
    for scenario in [
        "scenarios/reference.toml",
        "scenarios/reference-low-friction.toml",
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_cagewear"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["quasi-static", scenario, "--json"])
            .output()
            .expect("run cagewear");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success(),
            "{scenario}: status {:?}, stderr:\n{stderr}",
            out.status
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout)
            .unwrap_or_else(|e| panic!("{scenario}: not JSON: {e}"));
        let balls = v["balls"]
            .as_array()
            .unwrap_or_else(|| panic!("{scenario}: no balls array"));
        assert_eq!(balls.len(), 12, "{scenario}");
        for (j, b) in balls.iter().enumerate() {
            for key in [
                "azimuth_deg",
                "inner_load_n",
                "outer_load_n",
                "inner_contact_angle_deg",
                "outer_contact_angle_deg",
                "orbital_speed_rad_s",
                "spin_speed_rad_s",
            ] {
                assert!(
                    b[key].as_f64().is_some_and(f64::is_finite),
                    "{scenario}: ball {j} lacks a number `{key}`: {b}"
                );
            }
            let azimuth = b["azimuth_deg"].as_f64().unwrap();
            assert!(
                (azimuth - 30.0 * j as f64).abs() < 1e-9,
                "{scenario}: ball {j} at azimuth {azimuth}"
            );
        }
        for key in ["axial_displacement_m", "radial_displacement_m", "tilt_rad"] {
            assert!(
                v["inner_race"][key].as_f64().is_some_and(f64::is_finite),
                "{scenario}: inner_race lacks `{key}`"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 9. Loads in any direction: turning the radial load and its moment turns the solution.
//
// Source: symmetry. The ball set is invariant under a turn by one ball spacing (30 deg for the
// 12 balls), so loads turned by 30 deg about +x must give the same solution turned: ball j's
// loads are ball j-1's, the ring's displacement and tilt turn by 30 deg, and in the load's
// frame (as `RingResult` reports them) they are unchanged. Case: the reference at speed, 1000
// N thrust, 500 N radial, a moment (0.5, 1.0) N m about (+y, +z), the ring free to tilt, so
// that the moment moves the ring out of the radial load's plane.
//
// Tolerance: loads 1e-6 of the largest, displacements and tilts 1e-6 of their largest. Each
// solve stops at a force residual of 1e-9 of the load scale; the two solves start from
// different guesses (the turned one along 30 deg), so they may differ by ~1e-9 times the
// condition of the ring's stiffness (measured: 5e-13 of the largest load, the Newton steps
// converging past the tolerance); a ball out of place by one is a 10 % error.
// ---------------------------------------------------------------------------------------------

/// The reference with a free ring, 500 N radial at `angle_deg` and the moment `(m_y, m_z)`.
fn turned_load(angle_deg: f64, moment: [f64; 2]) -> (Model, Solution) {
    let overrides = [
        "operating.inner_race_tilt=free".to_string(),
        format!("operating.radial_load_angle_deg={angle_deg}"),
        format!("operating.tilting_moment_y_n_m={}", moment[0]),
        format!("operating.tilting_moment_z_n_m={}", moment[1]),
    ];
    let overrides: Vec<&str> = overrides.iter().map(String::as_str).collect();
    solve(&reference(), &overrides)
}

/// `(y, z)` turned by `angle` about +x.
fn turn(v: [f64; 2], angle: f64) -> [f64; 2] {
    let (s, c) = angle.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

const MOMENT: [f64; 2] = [0.5, 1.0];

#[test]
fn turning_the_load_by_one_ball_spacing_shifts_the_balls_by_one() {
    let (_, a) = turned_load(0.0, MOMENT);
    let spacing = 30f64.to_radians();
    let (_, b) = turned_load(30.0, turn(MOMENT, spacing));
    let z = a.balls.len();
    let q_max = a.balls.iter().map(|x| x.inner_load_n).fold(0.0, f64::max);
    let largest_difference = (0..z)
        .map(|j| (a.balls[(j + z - 1) % z].inner_load_n - b.balls[j].inner_load_n).abs())
        .fold(0.0, f64::max);
    println!(
        "one ball spacing: largest load difference {:.2e} of the largest load",
        largest_difference / q_max
    );
    for j in 0..z {
        let (ba, bb) = (&a.balls[(j + z - 1) % z], &b.balls[j]);
        for (what, x, y) in [
            ("inner load", ba.inner_load_n, bb.inner_load_n),
            ("outer load", ba.outer_load_n, bb.outer_load_n),
        ] {
            assert!(
                (x - y).abs() < 1e-6 * q_max,
                "ball {j} {what}: {y} turned, {x} ball {} unturned",
                (j + z - 1) % z
            );
        }
        assert!(
            (ba.inner_contact_angle_deg - bb.inner_contact_angle_deg).abs() < 1e-6,
            "ball {j} inner contact angle"
        );
    }
    let (qa, qb) = (a.ring_displacement, b.ring_displacement);
    let shift = qa[1].hypot(qa[2]);
    let tilt = qa[3].hypot(qa[4]);
    assert!(
        tilt > 0.0 && qa[2].abs() > 1e-3 * shift,
        "the moment moved nothing: {qa:?}"
    );
    for (what, x, y, scale) in [
        (
            "displacement",
            turn([qa[1], qa[2]], spacing),
            [qb[1], qb[2]],
            shift,
        ),
        ("tilt", turn([qa[3], qa[4]], spacing), [qb[3], qb[4]], tilt),
    ] {
        for k in 0..2 {
            assert!(
                (x[k] - y[k]).abs() < 1e-6 * scale,
                "{what} {k}: turned {:?}, expected {:?}",
                y,
                x
            );
        }
    }
    assert!((qa[0] - qb[0]).abs() < 1e-6 * qa[0].abs(), "axial");
    // In the load's frame nothing moved.
    let (ra, rb) = (&a.inner_race, &b.inner_race);
    for (what, x, y, scale) in [
        (
            "along",
            ra.radial_displacement_m,
            rb.radial_displacement_m,
            shift,
        ),
        (
            "ahead",
            ra.radial_displacement_perpendicular_m,
            rb.radial_displacement_perpendicular_m,
            shift,
        ),
        ("tilt", ra.tilt_rad, rb.tilt_rad, tilt),
        (
            "tilt perpendicular",
            ra.tilt_perpendicular_rad,
            rb.tilt_perpendicular_rad,
            tilt,
        ),
    ] {
        assert!(
            (x - y).abs() < 1e-6 * scale,
            "{what} in the load's frame: {x} vs {y}"
        );
    }
}

// Turning by an angle that is no multiple of the ball spacing (17 deg) puts the balls at other
// places in the load zone, so the solution is not the turned one exactly: the ring's
// displacement turns with the load, and the total of the ball loads stays, to within the
// change that the balls' places make (the bearing's compliance varies with the balls' phase
// in the load zone, at the ball-pass harmonic). Measured at 17 deg against 0 deg: the
// displacement and the tilt turn by 17.003 and 17.002 deg, their lengths change by 5e-5 and
// 4e-5, the total of the ball loads by 8e-6. Tolerance: each turned by 17 deg within 0.02 deg,
// lengths and the total within 3e-4 relative, 6 to 40 times those; a displacement left
// along +y, or a moment not turned with the load, is off by degrees.
#[test]
fn turning_the_load_by_any_angle_turns_the_ring() {
    let (_, a) = turned_load(0.0, MOMENT);
    let total = |s: &Solution| s.balls.iter().map(|b| b.inner_load_n).sum::<f64>();
    let angle = 17f64.to_radians();
    let (_, b) = turned_load(17.0, turn(MOMENT, angle));
    let (qa, qb) = (a.ring_displacement, b.ring_displacement);
    for (what, x, y) in [
        ("displacement", [qa[1], qa[2]], [qb[1], qb[2]]),
        ("tilt", [qa[3], qa[4]], [qb[3], qb[4]]),
    ] {
        let turned_by = (y[1].atan2(y[0]) - x[1].atan2(x[0])).to_degrees();
        let (lx, ly) = (x[0].hypot(x[1]), y[0].hypot(y[1]));
        println!("{what}: turned by {turned_by:.6} deg, length {ly:.6e} vs {lx:.6e}");
        assert!(
            (turned_by - 17.0).abs() < 0.02,
            "{what} turned by {turned_by} deg"
        );
        assert!(rel(ly, lx) < 3e-4, "{what}: length {ly} vs {lx}");
    }
    println!(
        "total of the ball loads: {:.9} N vs {:.9} N",
        total(&b),
        total(&a)
    );
    assert!(rel(total(&b), total(&a)) < 3e-4);
}

// ---------------------------------------------------------------------------------------------
// 10. A moment alone on a zero-clearance bearing under thrust: the tilt stiffness.
//
// Source: our own linearisation, written out here from the ball contact stiffness. At rest
// (no centrifugal or gyroscopic load) each ball is a two-force member: its two contact loads
// lie on the line through the groove curvature centres, and the pair's load follows the
// series Hertz law Q = K_n(a) (A - A0)^1.5 (Harris & Kotzalas, Essential Concepts, ch. 7) of the
// distance A between the centres and the contact angle a of that line. The ball stays at its
// azimuth (in its meridian plane, as in Jones' model), so only the inner groove centre's
// displacement in that plane, dp = (dp.e_x, dp.e_r), counts: dA = e.dp, da = t.dp / A with
// e = (sin a, cos a) and t = (cos a, -sin a) in (x, r). The force on the ring is F = -Q e (3-D:
// e = sin a e_x + cos a e_r) through the inner groove centre P, so
//   dQ = 1.5 K_n delta^0.5 dA + K_n'(a) delta^1.5 da,  dF = -dQ e - Q t da,
//   dM = dP x F + P x dF   (moments about the origin, as the solver takes them),
// and the applied thrust F_a e_x at the ring's centre d adds dd x F_a e_x. A rigid-ring
// displacement q = (d, theta_y, theta_z) moves the inner groove centre by theta x P0 + d (P0
// at rest). Summing over the balls gives the 5 x 5 stiffness J; a small applied moment m gives
// dq = -J^-1 (0, 0, 0, m). K_n' is a central difference of the Hertz constants (step 1e-6
// rad). The thrust-only equilibrium about which it is linearised is the closed form of test 2.
//
// Case: zero clearance (free contact angle 0), rigid rings, at rest, 1000 N of thrust, ring
// free to tilt; a moment of 0.1 N m about +y, then the same about +z.
//
// Tolerances: the tilt from the solver, and the radial shift of the ring's centre that comes
// with it (the moment is taken about the origin, off the pressure centre), within 1e-3 of the
// linearisation's. The response is odd in m (a mirror turns m into -m), so the
// linearisation's error is of second order in the load change, about (dQ/Q)^2 with dQ/Q ~ 1e-2
// here (measured: 4e-5 on the tilt, 6e-5 on the shift); the solver's residual (1e-9 of 1000 N
// over the pitch radius, ~2e-8 N m) is 2e-7 of m. Leaving out the contact angle's change (the
// Q t da term, the preload's geometric stiffness) gives a tilt stiffness of the wrong sign. The
// two moments' solutions turned by 90 deg about +x agree to 1e-6 of the tilt and of the load
// change at the most loaded ball (ball j about +z has ball j-3's loads about +y): each solve's
// convergence, not physics, parts them.
// ---------------------------------------------------------------------------------------------

/// The linearised stiffness `J = d(residual)/dq` of the at-rest ring under the thrust `fa`
/// whose equilibrium has contact angle `a` and axial shift `delta_a`, for `q = (d, theta_y,
/// theta_z)` and the residual `(F, M_y, M_z)`.
fn thrust_preloaded_stiffness(model: &Model, fa: f64, a: f64, delta_a: f64) -> [[f64; 5]; 5] {
    let g = &model.grooves;
    let big_a0 = g.groove_centre_distance();
    let [xi, ri] = g.inner_groove_centre();
    let [xo, ro] = g.outer_groove_centre();
    let k_n = |alpha: f64| {
        let (k_i, k_o) = hertz_constants(model, alpha);
        series_stiffness(k_i, k_o)
    };
    let v = [xi + delta_a - xo, ri - ro];
    let big_a = v[0].hypot(v[1]);
    assert!(
        (v[0].atan2(v[1]) - a).abs() < 1e-9,
        "the equilibrium's angle"
    );
    let delta = big_a - big_a0;
    let q = k_n(a) * delta.powf(1.5);
    let h = 1e-6;
    let k_prime = (k_n(a + h) - k_n(a - h)) / (2.0 * h);
    let (k_dist, k_angle) = (1.5 * k_n(a) * delta.sqrt(), k_prime * delta.powf(1.5));
    let z = model.balls.count;
    let mut j_matrix = [[0.0; 5]; 5];
    for col in 0..5 {
        let mut dq = [0.0; 5];
        dq[col] = 1.0;
        let dd = [dq[0], dq[1], dq[2]];
        let theta = [0.0, dq[3], dq[4]];
        let mut df_sum = [0.0; 3];
        let mut dm_sum = cross(dd, [fa, 0.0, 0.0]);
        for j in 0..z {
            let p = psi(j, z);
            let to3 = |m: [f64; 2]| meridian_to_3d(p, m);
            let e_r = to3([0.0, 1.0]);
            let dot = |u: V3, w: V3| u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
            let dp3 = add(cross(theta, to3([xi, ri])), dd);
            let dp = [dp3[0], dot(dp3, e_r)];
            let (e, t) = ([a.sin(), a.cos()], [a.cos(), -a.sin()]);
            let d_dist = e[0] * dp[0] + e[1] * dp[1];
            let d_angle = (t[0] * dp[0] + t[1] * dp[1]) / big_a;
            let d_load = k_dist * d_dist + k_angle * d_angle;
            let force = scale(-q, to3(e));
            let d_force = add(scale(-d_load, to3(e)), scale(-q * d_angle, to3(t)));
            let point = to3([xi + delta_a, ri]);
            df_sum = add(df_sum, d_force);
            dm_sum = add(dm_sum, add(cross(to3(dp), force), cross(point, d_force)));
        }
        let column = [df_sum[0], df_sum[1], df_sum[2], dm_sum[1], dm_sum[2]];
        for row in 0..5 {
            j_matrix[row][col] = column[row];
        }
    }
    j_matrix
}

#[test]
fn a_moment_alone_tilts_the_ring_as_the_linearised_contacts_say() {
    let fa = 1000.0;
    let m = 0.1;
    let solve_with = |moment: [f64; 2]| {
        let overrides = [
            "operating.shaft_speed_rpm=0".to_string(),
            format!("operating.thrust_load_n={fa}"),
            "operating.radial_load_n=0".to_string(),
            "operating.inner_race_tilt=free".to_string(),
            "bearing.free_contact_angle_deg=0".to_string(),
            format!("operating.tilting_moment_y_n_m={}", moment[0]),
            format!("operating.tilting_moment_z_n_m={}", moment[1]),
        ];
        let mut overrides: Vec<&str> = overrides.iter().map(String::as_str).collect();
        overrides.extend(RIGID);
        solve(&reference(), &overrides)
    };
    let (model, thrust_only) = solve_with([0.0, 0.0]);
    let (_, about_y) = solve_with([m, 0.0]);
    let (_, about_z) = solve_with([0.0, m]);
    // The thrust-only equilibrium's closed form (test 2, at a0 = 0).
    let g = &model.grooves;
    let z = model.balls.count;
    let big_a0 = g.groove_centre_distance();
    let a = thrust_contact_angle(&model, big_a0, 0.0, fa);
    let delta_a = big_a0 * a.tan();
    assert!(rel(thrust_only.ring_displacement[0], delta_a) < 1e-7);
    let stiffness = nalgebra::SMatrix::<f64, 5, 5>::from_fn(|r, c| {
        thrust_preloaded_stiffness(&model, fa, a, delta_a)[r][c]
    });
    let lu = stiffness.lu();
    for (label, s, moment, k) in [
        ("about +y", &about_y, [m, 0.0], 3),
        ("about +z", &about_z, [0.0, m], 4),
    ] {
        let rhs = nalgebra::SVector::<f64, 5>::from([0.0, 0.0, 0.0, -moment[0], -moment[1]]);
        let dq = lu.solve(&rhs).expect("a stiff ring");
        let tilt = s.ring_displacement[k];
        println!(
            "{label}: tilt {tilt:.9e} rad, linearised {:.9e} rad (tilt stiffness {:.6e} vs {:.6e} N m/rad); dq {:?}, solver {:?}",
            dq[k],
            m / tilt,
            m / dq[k],
            dq.as_slice(),
            s.ring_displacement
        );
        assert!(rel(tilt, dq[k]) < 1e-3, "{label}: tilt {tilt} vs {}", dq[k]);
        // The shift perpendicular to the moment's axis: along z for a moment about +y, along
        // y for one about +z.
        let shift = 5 - k;
        let moved = s.ring_displacement[shift];
        assert!(
            rel(moved, dq[shift]) < 1e-3,
            "{label}: shift {moved} vs {}",
            dq[shift]
        );
    }
    // The two answers turned by 90 deg about +x: (theta_y, theta_z) about +y is (theta, 0),
    // about +z (0, theta); ball j about +z carries what ball j-3 carries about +y.
    let (ty, tz) = (about_y.ring_displacement, about_z.ring_displacement);
    let theta = ty[3];
    assert!(
        (tz[4] - theta).abs() < 1e-6 * theta.abs(),
        "{tz:?} vs {ty:?}"
    );
    assert!(ty[4].abs() < 1e-6 * theta.abs() && tz[3].abs() < 1e-6 * theta.abs());
    let change = about_y
        .balls
        .iter()
        .zip(&thrust_only.balls)
        .map(|(b, b0)| (b.inner_load_n - b0.inner_load_n).abs())
        .fold(0.0, f64::max);
    assert!(change > 0.0);
    let quarter = z / 4;
    for j in 0..z {
        let (bz, by) = (&about_z.balls[j], &about_y.balls[(j + z - quarter) % z]);
        assert!(
            (bz.inner_load_n - by.inner_load_n).abs() < 1e-6 * change,
            "ball {j}: {} about +z vs {} about +y (the load change is {change} N)",
            bz.inner_load_n,
            by.inner_load_n
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 11. Both rings turning: the balls' orbital speed.
//
// Source: Harris & Kotzalas, Essential Concepts, ch. 8 (ball and cage speeds with both races
// rotating): w_m = [w_i (1 - g) + w_o (1 + g)] / 2, g = D cos(a) / d_m, for rolling without
// slip at both contact centres with one contact angle a at both contacts.
//
// Case: the reference bearing under 1000 N of thrust alone (every ball alike), ring held
// aligned, at shaft and outer-ring speeds from co- to counter-rotating and with the shaft at
// rest under a turning outer ring. The closed form takes the ball's own contact angle, the
// mean of its inner and outer angles, and the pitch diameter.
//
// Tolerance: 5e-4 of the larger ring speed. The closed form holds exactly when the two
// contact angles are equal and the ball centre is on the pitch circle (the solver's
// kinematics then reduce to it, see `quasi_static::kinematics`, whatever the race control);
// the speeds here are low enough (5000 rpm) that the centrifugal force parts the angles by
// at most 0.4 deg, which with the ball centre off the pitch circle by micrometres moves w_m by
// at most 8e-5 of the ring speed (measured). At 20 000 rpm the angles part by 3 to 6 deg and
// the closed form is off by up to 1.8e-3 (measured): it is the low-speed limit. Taking the
// outer ring as fixed would be wrong by about half the outer ring's speed.
// ---------------------------------------------------------------------------------------------
#[test]
fn both_rings_turning_give_the_kinematic_orbital_speed() {
    for (shaft_rpm, outer_rpm) in [
        (5_000.0, 0.0),
        (5_000.0, 2_500.0),
        (5_000.0, -2_500.0),
        (5_000.0, -5_000.0),
        (0.0, 5_000.0),
    ] {
        let overrides = [
            format!("operating.shaft_speed_rpm={shaft_rpm}"),
            format!("operating.outer_race_speed_rpm={outer_rpm}"),
            "operating.radial_load_n=0".to_string(),
            "operating.inner_race_tilt=fixed".to_string(),
        ];
        let overrides: Vec<&str> = overrides.iter().map(String::as_str).collect();
        let (model, s) = solve(&reference(), &overrides);
        let rpm = 2.0 * PI / 60.0;
        let (w_i, w_o) = (shaft_rpm * rpm, outer_rpm * rpm);
        let scale = w_i.abs().max(w_o.abs());
        for (j, b) in s.balls.iter().enumerate() {
            let a = 0.5 * (b.inner_contact_angle_deg + b.outer_contact_angle_deg).to_radians();
            let g = model.balls.diameter * a.cos() / model.grooves.pitch_diameter;
            let expected = 0.5 * (w_i * (1.0 - g) + w_o * (1.0 + g));
            if j == 0 {
                println!(
                    "w_i {shaft_rpm} rpm, w_o {outer_rpm} rpm: w_m {:.6} rad/s, closed form {expected:.6} rad/s ({:.2e} of the ring speed); angles {:.4} / {:.4} deg",
                    b.orbital_speed_rad_s,
                    (b.orbital_speed_rad_s - expected) / scale,
                    b.inner_contact_angle_deg,
                    b.outer_contact_angle_deg
                );
            }
            assert!(
                (b.orbital_speed_rad_s - expected).abs() < 5e-4 * scale,
                "w_i {shaft_rpm} rpm, w_o {outer_rpm} rpm, ball {j}: {} rad/s vs {expected} rad/s",
                b.orbital_speed_rad_s
            );
        }
    }
}

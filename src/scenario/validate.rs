//! Physical validity of a parsed scenario. Every problem found is reported at once, each with
//! its key, its value and what would be valid; a scenario that passes can be compiled into a
//! [`crate::model::Model`] without further checks.

use super::error::{Problem, ScenarioError};
use super::load::Locator;
use super::schema::*;
use crate::model::geometry;
use std::f64::consts::PI;
use std::fmt::Display;
use std::path::Path;

pub fn validate(s: &Scenario, locator: &Locator<'_>, base_dir: &Path) -> Result<(), ScenarioError> {
    let mut c = Checker {
        locator,
        problems: Vec::new(),
    };
    check_bearing(&mut c, s);
    check_rings(&mut c, s);
    check_cage(&mut c, s, base_dir);
    check_materials(&mut c, &s.materials);
    check_operating(&mut c, &s.operating);
    check_interfaces(&mut c, s);
    check_numerics(&mut c, s);
    check_cosim(&mut c, s);
    if c.problems.is_empty() {
        Ok(())
    } else {
        Err(ScenarioError::Invalid(c.problems))
    }
}

struct Checker<'a> {
    locator: &'a Locator<'a>,
    problems: Vec<Problem>,
}

impl Checker<'_> {
    fn fail(&mut self, key: &str, value: impl Display, valid: impl Into<String>) {
        self.problems.push(Problem {
            origin: self.locator.origin(key),
            key: key.to_string(),
            value: value.to_string(),
            valid: valid.into(),
        });
    }

    /// Fails unless `ok`; returns `ok` so dependent checks can be skipped.
    fn require(
        &mut self,
        ok: bool,
        key: &str,
        value: impl Display,
        valid: impl Into<String>,
    ) -> bool {
        if !ok {
            self.fail(key, value, valid);
        }
        ok
    }

    fn finite(&mut self, key: &str, v: f64) -> bool {
        self.require(v.is_finite(), key, v, "a finite number")
    }

    fn positive(&mut self, key: &str, v: f64) -> bool {
        self.require(
            v.is_finite() && v > 0.0,
            key,
            v,
            "a positive, finite number",
        )
    }

    fn non_negative(&mut self, key: &str, v: f64) -> bool {
        self.require(
            v.is_finite() && v >= 0.0,
            key,
            v,
            "a finite number, zero or more",
        )
    }

    /// `lo < v < hi`.
    fn open_range(&mut self, key: &str, v: f64, lo: f64, hi: f64) -> bool {
        self.require(
            v.is_finite() && v > lo && v < hi,
            key,
            v,
            format!("a number above {lo} and below {hi}"),
        )
    }

    /// `lo <= v <= hi`.
    fn closed_range(&mut self, key: &str, v: f64, lo: f64, hi: f64) -> bool {
        self.require(
            v.is_finite() && v >= lo && v <= hi,
            key,
            v,
            format!("a number from {lo} to {hi}"),
        )
    }

    fn count_range(&mut self, key: &str, v: u32, lo: u32, hi: u32) -> bool {
        self.require(
            v >= lo && v <= hi,
            key,
            v,
            format!("a whole number from {lo} to {hi}"),
        )
    }
}

fn check_bearing(c: &mut Checker<'_>, s: &Scenario) {
    let b = &s.bearing;
    c.count_range("bearing.ball_count", b.ball_count, 3, 1000);
    let d_ok = c.positive("bearing.ball_diameter_mm", b.ball_diameter_mm);
    let dm_ok = c.positive("bearing.pitch_diameter_mm", b.pitch_diameter_mm);
    if d_ok && dm_ok {
        c.require(
            b.pitch_diameter_mm > b.ball_diameter_mm,
            "bearing.pitch_diameter_mm",
            b.pitch_diameter_mm,
            format!("larger than the ball diameter {} mm", b.ball_diameter_mm),
        );
        // Neighbouring balls must not overlap: chord between ball centres above D.
        let chord = b.pitch_diameter_mm * (PI / b.ball_count.max(1) as f64).sin();
        c.require(
            chord > b.ball_diameter_mm,
            "bearing.ball_count",
            b.ball_count,
            format!(
                "few enough that balls do not overlap: {} balls of {} mm on a {} mm pitch circle are {:.4} mm apart centre to centre",
                b.ball_count, b.ball_diameter_mm, b.pitch_diameter_mm, chord
            ),
        );
    }
    let fi_ok = c.open_range(
        "inner_race.curvature_factor",
        s.inner_race.curvature_factor,
        0.5,
        1.0,
    );
    let fo_ok = c.open_range(
        "outer_race.curvature_factor",
        s.outer_race.curvature_factor,
        0.5,
        1.0,
    );
    match (b.free_contact_angle_deg, b.diametral_clearance_mm) {
        (Some(_), Some(_)) | (None, None) => c.fail(
            "bearing.free_contact_angle_deg",
            format!(
                "{:?} with diametral_clearance_mm = {:?}",
                b.free_contact_angle_deg, b.diametral_clearance_mm
            ),
            "exactly one of bearing.free_contact_angle_deg and bearing.diametral_clearance_mm",
        ),
        (Some(angle), None) => {
            c.closed_range("bearing.free_contact_angle_deg", angle, 0.0, 60.0);
        }
        (None, Some(pd)) => {
            if c.non_negative("bearing.diametral_clearance_mm", pd) && d_ok && fi_ok && fo_ok {
                let a0 = geometry::groove_centre_distance(
                    s.inner_race.curvature_factor,
                    s.outer_race.curvature_factor,
                    b.ball_diameter_mm,
                );
                let max_pd = 2.0 * a0 * (1.0 - (60f64).to_radians().cos());
                c.require(
                    pd <= max_pd,
                    "bearing.diametral_clearance_mm",
                    pd,
                    format!("at most {max_pd:.6} mm (a free contact angle of 60 deg with these groove curvatures)"),
                );
            }
        }
    }
}

fn check_rings(c: &mut Checker<'_>, s: &Scenario) {
    let (ir, or) = (&s.inner_race, &s.outer_race);
    let mut ok = true;
    for (key, v) in [
        ("inner_race.bore_mm", ir.bore_mm),
        ("inner_race.width_mm", ir.width_mm),
        ("inner_race.land_diameter_mm", ir.land_diameter_mm),
        ("outer_race.outside_diameter_mm", or.outside_diameter_mm),
        ("outer_race.width_mm", or.width_mm),
        ("outer_race.land_diameter_mm", or.land_diameter_mm),
        (
            "outer_race.housing_outside_diameter_mm",
            or.housing_outside_diameter_mm,
        ),
    ] {
        ok &= c.positive(key, v);
    }
    ok &= c.finite("inner_race.fit_mm", ir.fit_mm);
    ok &= c.finite("outer_race.fit_mm", or.fit_mm);
    ok &= c.non_negative("inner_race.shaft_bore_mm", ir.shaft_bore_mm);
    let Some(g) = groove_bottoms_mm(s) else {
        return;
    };
    if !ok {
        return;
    }
    c.require(
        ir.shaft_bore_mm < ir.bore_mm,
        "inner_race.shaft_bore_mm",
        ir.shaft_bore_mm,
        format!(
            "below the inner ring bore {} mm (0 for a solid shaft)",
            ir.bore_mm
        ),
    );
    c.require(
        ir.bore_mm < g.inner,
        "inner_race.bore_mm",
        ir.bore_mm,
        format!("below the inner groove-bottom diameter {:.4} mm", g.inner),
    );
    c.require(
        ir.land_diameter_mm > g.inner && ir.land_diameter_mm < s.bearing.pitch_diameter_mm,
        "inner_race.land_diameter_mm",
        ir.land_diameter_mm,
        format!(
            "between the inner groove-bottom diameter {:.4} mm and the pitch diameter {} mm",
            g.inner, s.bearing.pitch_diameter_mm
        ),
    );
    c.require(
        or.land_diameter_mm > s.bearing.pitch_diameter_mm && or.land_diameter_mm < g.outer,
        "outer_race.land_diameter_mm",
        or.land_diameter_mm,
        format!(
            "between the pitch diameter {} mm and the outer groove-bottom diameter {:.4} mm",
            s.bearing.pitch_diameter_mm, g.outer
        ),
    );
    c.require(
        or.outside_diameter_mm > g.outer,
        "outer_race.outside_diameter_mm",
        or.outside_diameter_mm,
        format!("above the outer groove-bottom diameter {:.4} mm", g.outer),
    );
    c.require(
        or.housing_outside_diameter_mm > or.outside_diameter_mm,
        "outer_race.housing_outside_diameter_mm",
        or.housing_outside_diameter_mm,
        format!(
            "above the outer ring's outside diameter {} mm",
            or.outside_diameter_mm
        ),
    );
    // The groove must lie within the ring's width.
    for (key, width, f, land) in [
        (
            "inner_race.width_mm",
            ir.width_mm,
            ir.curvature_factor,
            ir.land_diameter_mm - g.inner,
        ),
        (
            "outer_race.width_mm",
            or.width_mm,
            or.curvature_factor,
            g.outer - or.land_diameter_mm,
        ),
    ] {
        let groove_width = geometry::groove_chord(f * s.bearing.ball_diameter_mm, 0.5 * land);
        c.require(
            width > groove_width,
            key,
            width,
            format!("wider than the groove at the land, {groove_width:.4} mm"),
        );
    }
}

/// Groove-bottom diameters (mm), when the values they come from are valid.
struct GrooveBottoms {
    inner: f64,
    outer: f64,
}

fn groove_bottoms_mm(s: &Scenario) -> Option<GrooveBottoms> {
    let b = &s.bearing;
    let (fi, fo, d) = (
        s.inner_race.curvature_factor,
        s.outer_race.curvature_factor,
        b.ball_diameter_mm,
    );
    let valid = |v: f64| v.is_finite() && v > 0.0;
    if !(valid(d) && valid(b.pitch_diameter_mm) && fi > 0.5 && fi < 1.0 && fo > 0.5 && fo < 1.0) {
        return None;
    }
    let alpha0 = match (b.free_contact_angle_deg, b.diametral_clearance_mm) {
        (Some(a), None) if (0.0..=60.0).contains(&a) => a.to_radians(),
        (None, Some(pd)) if pd.is_finite() && pd >= 0.0 => {
            geometry::free_contact_angle(pd, fi, fo, d).ok()?
        }
        _ => return None,
    };
    let g = geometry::GrooveGeometry::new(d, b.pitch_diameter_mm, fi, fo, alpha0);
    Some(GrooveBottoms {
        inner: g.inner_groove_bottom_diameter(),
        outer: g.outer_groove_bottom_diameter(),
    })
}

fn check_cage(c: &mut Checker<'_>, s: &Scenario, base_dir: &Path) {
    let cage = &s.cage;
    let mut ok = true;
    for (key, v) in [
        ("cage.outside_diameter_mm", cage.outside_diameter_mm),
        ("cage.inside_diameter_mm", cage.inside_diameter_mm),
        ("cage.width_mm", cage.width_mm),
    ] {
        ok &= c.positive(key, v);
    }
    ok &= c.require(
        cage.pocket.clearance_mm.is_finite() && cage.pocket.clearance_mm > 0.0,
        "cage.pocket.clearance_mm",
        cage.pocket.clearance_mm,
        "a positive, finite diametral clearance (pocket diameter minus ball diameter)",
    );
    c.count_range(
        "cage.pocket.mesh_segments.0",
        cage.pocket.mesh_segments[0],
        8,
        4096,
    );
    c.count_range(
        "cage.pocket.mesh_segments.1",
        cage.pocket.mesh_segments[1],
        1,
        4096,
    );
    c.count_range(
        "cage.land_mesh_segments.0",
        cage.land_mesh_segments[0],
        8,
        8192,
    );
    c.count_range(
        "cage.land_mesh_segments.1",
        cage.land_mesh_segments[1],
        1,
        4096,
    );
    for (key, mesh) in [
        ("cage.pocket.mesh", &cage.pocket.mesh),
        ("cage.land_mesh", &cage.land_mesh),
    ] {
        if let Some(path) = mesh {
            let full = base_dir.join(path);
            c.require(
                full.is_file(),
                key,
                format!("\"{}\"", path.display()),
                format!("an existing mesh file (looked for {})", full.display()),
            );
        }
    }
    if !ok {
        return;
    }
    let (b, ir, or) = (&s.bearing, &s.inner_race, &s.outer_race);
    c.require(
        cage.inside_diameter_mm < b.pitch_diameter_mm,
        "cage.inside_diameter_mm",
        cage.inside_diameter_mm,
        format!(
            "below the pitch diameter {} mm, so the pockets hold the balls",
            b.pitch_diameter_mm
        ),
    );
    c.require(
        cage.outside_diameter_mm > b.pitch_diameter_mm,
        "cage.outside_diameter_mm",
        cage.outside_diameter_mm,
        format!(
            "above the pitch diameter {} mm, so the pockets hold the balls",
            b.pitch_diameter_mm
        ),
    );
    if ir.land_diameter_mm.is_finite() {
        c.require(
            cage.inside_diameter_mm > ir.land_diameter_mm,
            "cage.inside_diameter_mm",
            cage.inside_diameter_mm,
            format!(
                "above the inner race land diameter {} mm: the cage must fit between the races",
                ir.land_diameter_mm
            ),
        );
    }
    if or.land_diameter_mm.is_finite() {
        c.require(
            cage.outside_diameter_mm < or.land_diameter_mm,
            "cage.outside_diameter_mm",
            cage.outside_diameter_mm,
            format!(
                "below the outer race land diameter {} mm: the cage must fit between the races",
                or.land_diameter_mm
            ),
        );
    }
    let pocket_diameter = b.ball_diameter_mm + cage.pocket.clearance_mm;
    c.require(
        pocket_diameter < cage.width_mm,
        "cage.width_mm",
        cage.width_mm,
        format!(
            "above the pocket diameter {pocket_diameter} mm, or the pockets cut the cage in two"
        ),
    );
    // Neighbouring pockets must leave a web. A radial cylindrical pocket is narrowest apart at
    // the cage bore; spherical pockets are centred on the pitch circle.
    let z = b.ball_count.max(1) as f64;
    let web_radius = match cage.pocket.shape {
        PocketShape::Cylindrical => 0.5 * cage.inside_diameter_mm,
        PocketShape::Spherical => 0.5 * b.pitch_diameter_mm,
    };
    let web = 2.0 * web_radius * (PI / z).sin() - pocket_diameter;
    c.require(
        web > 0.0,
        "cage.pocket.clearance_mm",
        cage.pocket.clearance_mm,
        format!(
            "small enough that pockets do not overlap: pockets of {pocket_diameter} mm leave {web:.4} mm between neighbours"
        ),
    );
}

fn check_materials(c: &mut Checker<'_>, m: &Materials) {
    for (name, mat) in [
        ("ball", &m.ball),
        ("inner_race", &m.inner_race),
        ("outer_race", &m.outer_race),
        ("cage", &m.cage),
    ] {
        check_elastic(
            c,
            &format!("materials.{name}"),
            mat.density_kg_m3,
            mat.elastic_modulus_pa,
            mat.poisson_ratio,
        );
        c.positive(&format!("materials.{name}.hardness_pa"), mat.hardness_pa);
        c.non_negative(
            &format!("materials.{name}.wear_coefficient"),
            mat.wear_coefficient,
        );
    }
    for (name, mat) in [("shaft", &m.shaft), ("housing", &m.housing)] {
        if let Some(mat) = mat {
            check_elastic(
                c,
                &format!("materials.{name}"),
                mat.density_kg_m3,
                mat.elastic_modulus_pa,
                mat.poisson_ratio,
            );
        }
    }
}

fn check_elastic(c: &mut Checker<'_>, prefix: &str, density: f64, modulus: f64, poisson: f64) {
    c.positive(&format!("{prefix}.density_kg_m3"), density);
    c.positive(&format!("{prefix}.elastic_modulus_pa"), modulus);
    c.open_range(&format!("{prefix}.poisson_ratio"), poisson, -1.0, 0.5);
}

fn check_operating(c: &mut Checker<'_>, o: &Operating) {
    check_speed(c, "operating.shaft_speed_rpm", o.shaft_speed_rpm);
    check_speed(c, "operating.outer_race_speed_rpm", o.outer_race_speed_rpm);
    c.non_negative("operating.thrust_load_n", o.thrust_load_n);
    c.non_negative("operating.radial_load_n", o.radial_load_n);
    check_angle(
        c,
        "operating.radial_load_angle_deg",
        o.radial_load_angle_deg,
    );
    c.finite("operating.tilting_moment_y_n_m", o.tilting_moment_y_n_m);
    c.finite("operating.tilting_moment_z_n_m", o.tilting_moment_z_n_m);
}

/// A direction in the radial plane: any finite angle (it is taken modulo a turn).
fn check_angle(c: &mut Checker<'_>, key: &str, deg: f64) {
    c.require(
        deg.is_finite(),
        key,
        deg,
        "a finite angle in degrees from +y towards +z (any value; 360 is a full turn)",
    );
}

/// Speeds beyond 10^6 rpm are no bearing's; the bound keeps later arithmetic finite.
fn check_speed(c: &mut Checker<'_>, key: &str, rpm: f64) {
    c.closed_range(key, rpm, -1e6, 1e6);
}

fn check_interfaces(c: &mut Checker<'_>, s: &Scenario) {
    match &s.ball_race.traction {
        TractionCurve::LinearToLimit {
            limit,
            slip_at_limit_m_s,
        } => {
            c.closed_range("ball_race.traction.limit", *limit, 0.0, 2.0);
            c.positive("ball_race.traction.slip_at_limit_m_s", *slip_at_limit_m_s);
        }
        TractionCurve::Exponential {
            a,
            b_s_per_m,
            c_s_per_m,
            d,
        } => {
            c.finite("ball_race.traction.a", *a);
            c.finite("ball_race.traction.b_s_per_m", *b_s_per_m);
            c.non_negative("ball_race.traction.c_s_per_m", *c_s_per_m);
            c.finite("ball_race.traction.d", *d);
            c.require(
                (a + d).abs() < 1e-12 || (a + d) >= 0.0,
                "ball_race.traction.d",
                d,
                format!(
                    "such that the coefficient at zero slip, a + d = {}, is not negative",
                    a + d
                ),
            );
        }
    }
    c.count_range(
        "ball_race.quadrature_points",
        s.ball_race.quadrature_points,
        1,
        64,
    );
    c.count_range(
        "ball_race.quadrature_points_minor",
        s.ball_race.quadrature_points_minor,
        1,
        16,
    );
    c.closed_range(
        "ball_race.damping_ratio",
        s.ball_race.damping_ratio,
        0.0,
        1.0,
    );
    c.closed_range(
        "ball_pocket.friction_coefficient",
        s.ball_pocket.friction_coefficient,
        0.0,
        2.0,
    );
    c.closed_range(
        "ball_pocket.damping_ratio",
        s.ball_pocket.damping_ratio,
        0.0,
        1.0,
    );
    c.closed_range(
        "cage_land.friction_coefficient",
        s.cage_land.friction_coefficient,
        0.0,
        2.0,
    );
    c.closed_range(
        "cage_land.damping_ratio",
        s.cage_land.damping_ratio,
        0.0,
        1.0,
    );
    for (prefix, law) in [
        ("ball_race.wear", &s.ball_race.wear),
        ("ball_pocket.wear", &s.ball_pocket.wear),
        ("cage_land.wear", &s.cage_land.wear),
    ] {
        if let WearLaw::Power {
            load_exponent,
            speed_exponent,
            reference_load_n,
            reference_speed_m_s,
        } = law
        {
            c.open_range(&format!("{prefix}.load_exponent"), *load_exponent, 0.0, 5.0);
            c.open_range(
                &format!("{prefix}.speed_exponent"),
                *speed_exponent,
                0.0,
                5.0,
            );
            c.positive(&format!("{prefix}.reference_load_n"), *reference_load_n);
            c.positive(
                &format!("{prefix}.reference_speed_m_s"),
                *reference_speed_m_s,
            );
        }
    }
}

fn check_numerics(c: &mut Checker<'_>, s: &Scenario) {
    let q = &s.quasi_static;
    c.open_range(
        "quasi_static.relative_force_tolerance",
        q.relative_force_tolerance,
        0.0,
        1e-2,
    );
    c.count_range("quasi_static.max_iterations", q.max_iterations, 1, 100_000);

    let i = &s.integrator;
    c.open_range(
        "integrator.relative_tolerance",
        i.relative_tolerance,
        0.0,
        1.0,
    );
    c.positive(
        "integrator.absolute_tolerance_position_m",
        i.absolute_tolerance_position_m,
    );
    c.positive(
        "integrator.absolute_tolerance_velocity_m_s",
        i.absolute_tolerance_velocity_m_s,
    );
    c.positive(
        "integrator.absolute_tolerance_angle_rad",
        i.absolute_tolerance_angle_rad,
    );
    c.positive(
        "integrator.absolute_tolerance_angular_velocity_rad_s",
        i.absolute_tolerance_angular_velocity_rad_s,
    );
    c.closed_range(
        "integrator.fast_path_tolerance_factor",
        i.fast_path_tolerance_factor,
        1.0,
        1000.0,
    );
    if c.positive("integrator.min_step_s", i.min_step_s)
        && c.positive("integrator.max_step_s", i.max_step_s)
    {
        c.require(
            i.max_step_s > i.min_step_s,
            "integrator.max_step_s",
            i.max_step_s,
            format!("above integrator.min_step_s = {}", i.min_step_s),
        );
    }

    let r = &s.run;
    if c.positive("run.revolutions", r.revolutions)
        && c.non_negative("run.transient_revolutions", r.transient_revolutions)
    {
        c.require(
            r.transient_revolutions < r.revolutions,
            "run.transient_revolutions",
            r.transient_revolutions,
            format!("below run.revolutions = {}", r.revolutions),
        );
        c.require(
            r.max_revolutions.is_finite() && r.max_revolutions >= r.revolutions,
            "run.max_revolutions",
            r.max_revolutions,
            format!(
                "a finite number, at least run.revolutions = {}",
                r.revolutions
            ),
        );
    }
    c.open_range(
        "run.wear_convergence_tolerance",
        r.wear_convergence_tolerance,
        0.0,
        1.0,
    );
    c.positive(
        "run.wear_convergence_window_revolutions",
        r.wear_convergence_window_revolutions,
    );
    c.require(
        (0.0..=1000.0).contains(&r.ball_start_perturbation_nm),
        "run.ball_start_perturbation_nm",
        r.ball_start_perturbation_nm,
        "a distance from 0 to 1000 nm (a perturbation of the start, far below the contacts' micrometre deflections)",
    );
    c.count_range(
        "output.samples_per_revolution",
        s.output.samples_per_revolution,
        1,
        10_000,
    );
    c.count_range(
        "output.record_every_nth_sample",
        s.output.record_every_nth_sample,
        1,
        10_000,
    );
    c.positive(
        "output.plot_window_revolutions",
        s.output.plot_window_revolutions,
    );
}

fn check_cosim(c: &mut Checker<'_>, s: &Scenario) {
    let co = &s.cosim;
    for (n, seg) in co.duty_cycle.iter().enumerate() {
        let p = format!("cosim.duty_cycle.{n}");
        c.positive(&format!("{p}.duration_h"), seg.duration_h);
        check_speed(c, &format!("{p}.shaft_speed_rpm"), seg.shaft_speed_rpm);
        c.non_negative(&format!("{p}.thrust_load_n"), seg.thrust_load_n);
        c.non_negative(&format!("{p}.radial_load_n"), seg.radial_load_n);
        if let Some(rpm) = seg.outer_race_speed_rpm {
            check_speed(c, &format!("{p}.outer_race_speed_rpm"), rpm);
        }
        if let Some(deg) = seg.radial_load_angle_deg {
            check_angle(c, &format!("{p}.radial_load_angle_deg"), deg);
        }
        for (key, moment) in [
            ("tilting_moment_y_n_m", seg.tilting_moment_y_n_m),
            ("tilting_moment_z_n_m", seg.tilting_moment_z_n_m),
        ] {
            if let Some(m) = moment {
                c.finite(&format!("{p}.{key}"), m);
            }
        }
    }
    c.count_range("cosim.repeat_duty_cycle", co.repeat_duty_cycle, 1, 100_000);
    c.positive("cosim.default_duration_h", co.default_duration_h);
    c.require(
        co.max_depth_fraction_of_clearance.is_finite()
            && co.max_depth_fraction_of_clearance > 0.0
            && co.max_depth_fraction_of_clearance <= 1.0,
        "cosim.max_depth_fraction_of_clearance",
        co.max_depth_fraction_of_clearance,
        "a fraction above 0 and at most 1",
    );
    c.require(
        co.max_criterion_fraction_per_step.is_finite()
            && co.max_criterion_fraction_per_step > 0.0
            && co.max_criterion_fraction_per_step <= 1.0,
        "cosim.max_criterion_fraction_per_step",
        co.max_criterion_fraction_per_step,
        "a fraction above 0 and at most 1",
    );
    c.count_range("cosim.max_epochs", co.max_epochs, 1, 100_000);
    let life = &co.life;
    if let Some(v) = life.pocket_clearance_limit_mm {
        c.require(
            v.is_finite() && v > s.cage.pocket.clearance_mm,
            "cosim.life.pocket_clearance_limit_mm",
            v,
            format!(
                "above the new pocket clearance cage.pocket.clearance_mm = {}",
                s.cage.pocket.clearance_mm
            ),
        );
    }
    for (key, v) in [
        ("cosim.life.max_wear_depth_mm", life.max_wear_depth_mm),
        (
            "cosim.life.min_wall_thickness_mm",
            life.min_wall_thickness_mm,
        ),
        (
            "cosim.life.lubricant_volume_budget_mm3",
            life.lubricant_volume_budget_mm3,
        ),
    ] {
        if let Some(v) = v {
            c.positive(key, v);
        }
    }
    c.require(
        co.instability.collision_force_growth_factor.is_finite()
            && co.instability.collision_force_growth_factor > 1.0,
        "cosim.instability.collision_force_growth_factor",
        co.instability.collision_force_growth_factor,
        "a finite number above 1",
    );
    c.positive(
        "cosim.instability.orbit_radius_spread_limit",
        co.instability.orbit_radius_spread_limit,
    );
}

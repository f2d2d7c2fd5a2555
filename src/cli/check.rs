//! `check`: the resolved scenario and the geometry derived from it.

use super::Failure;
use cagewear::geometry::at_speed::CageSurfaces;
use cagewear::model::Model;
use cagewear::operating::{self, OperatingGeometry};
use cagewear::quasi_static;
use cagewear::scenario::LoadedScenario;
use std::fmt::Write as _;

/// `check`: the resolved scenario as TOML, then the derived geometry as comments.
pub fn check(loaded: &LoadedScenario) -> Result<(), Failure> {
    let text = toml::to_string_pretty(&loaded.scenario)
        .map_err(|e| Failure::run(format!("cannot print the resolved scenario: {e}")))?;
    say!(
        "# {} (resolved: defaults, then the file, then --set)",
        loaded.path.display()
    );
    say_raw!("{text}");
    let model = Model::from_loaded(loaded);
    say!("\n{}", derived_report(&model)?);
    Ok(())
}

/// The derived geometry a reader checks a scenario against, as TOML comments.
fn derived_report(model: &Model) -> Result<String, Failure> {
    let g = &model.grooves;
    let mm = |m: f64| m * 1e3;
    let um = |m: f64| m * 1e6;
    let mut out = String::from("# derived, at rest:\n");
    let op = model.operating;
    // The cage's speed, and so its growth, come from the balls: solve for them as the dynamics
    // start, so the land clearance here is the one they run with (the designed guide's,
    // opened by what the scenario's guide mesh measures beyond it, as theirs is).
    let opened = CageSurfaces::as_made(model)
        .and_then(|rest| CageSurfaces::guide_opening(model, &rest.guide))
        .map_err(|e| Failure::run(format!("cage surfaces: {e}")))?;
    let solution = quasi_static::solve(model, &op)
        .map_err(|e| Failure::run(format!("quasi-static start: {e}")))?;
    let at_speed = &solution.operating_geometry;
    let cage = operating::cage_at_speed(
        model,
        &solution.operating_geometry,
        solution.mean_orbital_speed(),
    )
    .map_err(Failure::run)?;
    let rest = OperatingGeometry::new(
        model,
        &cagewear::model::OperatingPoint {
            shaft_speed: 0.0,
            outer_race_speed: 0.0,
            ..op
        },
        &cagewear::scenario::OperatingGeometryOptions {
            ring_growth: false,
            cage_growth: false,
            fits: false,
            ..model.operating_geometry.clone()
        },
    )
    .map_err(Failure::run)?;
    let no_growth = operating::CageGrowth {
        bore_shift_m: 0.0,
        rim_shift_m: 0.0,
        pitch_shift_m: 0.0,
    };
    let lines = [
        format!(
            "diametral clearance           {:.4} mm",
            mm(g.diametral_clearance())
        ),
        format!(
            "free contact angle            {:.3} deg",
            g.free_contact_angle.to_degrees()
        ),
        format!(
            "groove centre distance A0     {:.5} mm",
            mm(g.groove_centre_distance())
        ),
        format!(
            "inner / outer groove bottom   {:.4} / {:.4} mm",
            mm(g.inner_groove_bottom_diameter()),
            mm(g.outer_groove_bottom_diameter())
        ),
        format!(
            "guide land clearance          {:.4} mm diametral",
            mm(operating::land_clearance(model, &rest, &no_growth) + opened)
        ),
        format!(
            "pocket diameter               {:.4} mm",
            mm(model.cage.pocket_diameter(g.ball_diameter))
        ),
        format!(
            "ball mass                     {:.4} g",
            model.balls.mass * 1e3
        ),
        format!(
            "cage mass                     {:.4} g",
            model.cage_body.mass * 1e3
        ),
    ];
    for l in lines {
        let _ = writeln!(out, "#   {l}");
    }
    let _ = writeln!(
        out,
        "# derived, at the operating speed (fits and growth as [operating_geometry] says):"
    );
    let lines = [
        format!(
            "inner / outer groove shift    {:+.3} / {:+.3} um",
            um(at_speed.inner_groove_shift_m),
            um(at_speed.outer_groove_shift_m)
        ),
        format!(
            "shaft / housing fit pressure  {:.3} / {:.3} MPa",
            at_speed.shaft_fit_pressure_pa * 1e-6,
            at_speed.housing_fit_pressure_pa * 1e-6
        ),
        format!(
            "diametral clearance           {:.4} mm",
            mm(at_speed.diametral_clearance_m)
        ),
        format!(
            "free contact angle            {:.3} deg",
            at_speed.free_contact_angle_rad.to_degrees()
        ),
        format!(
            "cage speed (mean ball orbit)  {:.1} rad/s",
            cage.speed_rad_s
        ),
        format!(
            "cage bore / rim growth        {:+.3} / {:+.3} um",
            um(cage.growth.bore_shift_m),
            um(cage.growth.rim_shift_m)
        ),
        format!(
            "guide land clearance          {:.4} mm diametral",
            mm(cage.land_clearance_m + opened)
        ),
    ];
    for l in lines {
        let _ = writeln!(out, "#   {l}");
    }
    Ok(out)
}

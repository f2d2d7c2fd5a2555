//! `quasi-static`: the equilibrium of balls and inner ring at the operating point.

use super::Failure;
use cagewear::model::Model;
use cagewear::quasi_static::{self, Solution};
use cagewear::scenario::LoadedScenario;
use std::fmt::Write as _;

/// `quasi-static`: solve and print (a table, or one JSON object).
pub fn quasi_static(loaded: &LoadedScenario, json: bool) -> Result<(), Failure> {
    let model = Model::from_loaded(loaded);
    let solution = quasi_static::solve(&model, &model.operating).map_err(Failure::run)?;
    if json {
        let text = serde_json::to_string_pretty(&solution)
            .map_err(|e| Failure::run(format!("cannot write JSON: {e}")))?;
        say!("{text}");
    } else {
        say_raw!("{}", solution_table(&solution));
    }
    Ok(())
}

fn solution_table(s: &Solution) -> String {
    let mut out = String::new();
    let r = &s.inner_race;
    let _ = writeln!(
        out,
        "quasi-static equilibrium ({:?} race control), {} iterations, relative residual {:.1e}",
        s.race_control, s.iterations, s.relative_residual
    );
    let _ = writeln!(
        out,
        "inner race (in the radial load's frame): axial {:.3} um, radial {:.3} um (perpendicular {:.3} um), tilt {:.3e} rad (perpendicular {:.3e} rad), holding moment {:.3} N m (perpendicular {:.3} N m)",
        r.axial_displacement_m * 1e6,
        r.radial_displacement_m * 1e6,
        r.radial_displacement_perpendicular_m * 1e6,
        r.tilt_rad,
        r.tilt_perpendicular_rad,
        r.holding_moment_n_m,
        r.holding_moment_perpendicular_n_m
    );
    let g = &s.operating_geometry;
    let _ = writeln!(
        out,
        "operating geometry: diametral clearance {:.4} mm, free contact angle {:.3} deg",
        g.diametral_clearance_m * 1e3,
        g.free_contact_angle_rad.to_degrees()
    );
    let _ = writeln!(
        out,
        "{:>7} {:>9} {:>9} {:>8} {:>8} {:>9} {:>9} {:>8} {:>8} {:>9}",
        "psi deg",
        "Qi N",
        "Qo N",
        "ai deg",
        "ao deg",
        "orbit r/s",
        "spin r/s",
        "pi GPa",
        "po GPa",
        "Fc N"
    );
    for b in &s.balls {
        let _ = writeln!(
            out,
            "{:>7.1} {:>9.2} {:>9.2} {:>8.3} {:>8.3} {:>9.1} {:>9.1} {:>8.3} {:>8.3} {:>9.2}",
            b.azimuth_deg,
            b.inner_load_n,
            b.outer_load_n,
            b.inner_contact_angle_deg,
            b.outer_contact_angle_deg,
            b.orbital_speed_rad_s,
            b.spin_speed_rad_s,
            b.inner_max_pressure_pa * 1e-9,
            b.outer_max_pressure_pa * 1e-9,
            b.centrifugal_force_n
        );
    }
    out
}

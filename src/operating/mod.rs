//! Operating geometry at speed: how far the grooves, lands and cage move radially under
//! centrifugal stress and interference fits. The quasi-static solver and the dynamics both take
//! the bearing's geometry from here, so they always describe the same bearing.
//!
//! **Ring cross-section assumed.** A race ring is treated as a plane-stress annulus of its own
//! width whose free edge (the outer edge of an inner ring, the bore of an outer ring) sits where
//! the annulus has the ring's real cross-section area: the land radius moved inward (outward)
//! by the groove's segment area over the ring width. The groove moves with that annulus's radial
//! displacement at the groove-bottom radius, the land with its free edge. Thin lands and deep
//! grooves make this the largest modelling choice here: with the reference bearing's inner ring
//! the equivalent outer radius is about 1 mm below the land.
//!
//! **Cage**, two models (`operating_geometry.cage_growth_model`), both the rotating plane-stress
//! annulus of the cage's radii `a..b` (Timoshenko & Goodier §32) with an effective density:
//! - `annulus`: the cage material's density, pockets ignored: a uniform ring, the cage model of
//!   ADORE and of the reference study (whose operating land clearance, 0.375 mm, it reproduces);
//! - `side_rails`: radial pockets cut the wall through, so the hoop load is carried by the two
//!   side rails (the cage width less the pocket diameter), while the whole cage mass loads
//!   them: the density raised by the ratio of cage volume to rail volume. It neglects the webs
//!   between the pockets, which carry hoop load over their share of the circumference (about
//!   30 % at the pitch circle for the reference cage), so it bounds the growth from above, as
//!   the annulus bounds it from below.
//!
//! Linear elasticity throughout, so the centrifugal and fit solutions superpose
//! (Timoshenko & Goodier, Theory of Elasticity, 3rd ed., §32; Shigley, Mechanical Engineering
//! Design, 9th ed., §3-16). Temperature is not modelled (thermal growth is a later addition).

pub mod elastic;

use crate::model::{Model, OperatingPoint, geometry};
use crate::scenario::{CageGrowthModel, OperatingGeometryOptions};
use elastic::{ElasticError, ThickCylinder};

/// Radial displacements at speed (m, positive outward) and what they do to the clearances.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OperatingGeometry {
    /// Of the inner groove (its curvature centre moves with it).
    pub inner_groove_shift_m: f64,
    /// Of the outer groove.
    pub outer_groove_shift_m: f64,
    pub inner_land_shift_m: f64,
    pub outer_land_shift_m: f64,
    /// Contact pressure of the fits at speed, Pa (0: the fit is lost).
    pub shaft_fit_pressure_pa: f64,
    pub housing_fit_pressure_pa: f64,
    /// Diametral clearance at speed and mounted, `Pd - 2 u_i + 2 u_o`, m (negative: preload).
    pub diametral_clearance_m: f64,
    /// Free contact angle at speed and mounted, rad (0 when the clearance is not positive).
    pub free_contact_angle_rad: f64,
}

impl OperatingGeometry {
    /// Ring growth and fits at the operating point's ring speeds.
    pub fn new(
        model: &Model,
        op: &OperatingPoint,
        options: &OperatingGeometryOptions,
    ) -> Result<Self, ElasticError> {
        let g = &model.grooves;
        let inner = inner_ring_shifts(model, op.shaft_speed, options)?;
        let outer = outer_ring_shifts(model, op.outer_race_speed, options)?;
        let clearance = g.diametral_clearance() - 2.0 * inner.groove + 2.0 * outer.groove;
        let a0 = g.groove_centre_distance();
        let cos = 1.0 - clearance / (2.0 * a0);
        let free_angle = if clearance > 0.0 && cos >= 0.0 {
            cos.acos()
        } else {
            0.0
        };
        Ok(Self {
            inner_groove_shift_m: inner.groove,
            outer_groove_shift_m: outer.groove,
            inner_land_shift_m: inner.land,
            outer_land_shift_m: outer.land,
            shaft_fit_pressure_pa: inner.fit_pressure,
            housing_fit_pressure_pa: outer.fit_pressure,
            diametral_clearance_m: clearance,
            free_contact_angle_rad: free_angle,
        })
    }

    /// Inner groove curvature centre `(x, r)` at speed, mounted.
    pub fn inner_groove_centre(&self, model: &Model) -> [f64; 2] {
        let [x, r] = model.grooves.inner_groove_centre();
        [x, r + self.inner_groove_shift_m]
    }

    /// Outer groove curvature centre `(x, r)` at speed, mounted.
    pub fn outer_groove_centre(&self, model: &Model) -> [f64; 2] {
        let [x, r] = model.grooves.outer_groove_centre();
        [x, r + self.outer_groove_shift_m]
    }
}

struct RingShifts {
    groove: f64,
    land: f64,
    fit_pressure: f64,
}

/// The inner ring as an annulus from its bore to the equivalent outer radius, pressed on the
/// shaft, turning at `omega`.
fn inner_ring_shifts(
    model: &Model,
    omega: f64,
    options: &OperatingGeometryOptions,
) -> Result<RingShifts, ElasticError> {
    let ring = &model.inner_ring;
    let m = &ring.material;
    let groove_radius = 0.5 * model.grooves.inner_groove_bottom_diameter();
    let [a, b] = model.inner_ring_section();
    let spin = |r: f64| -> Result<f64, ElasticError> {
        if options.ring_growth {
            elastic::rotating_annulus_radial_displacement(
                m.density_kg_m3,
                m.elastic_modulus_pa,
                m.poisson_ratio,
                omega,
                a,
                b,
                r,
            )
        } else {
            Ok(0.0)
        }
    };
    let (groove_spin, land_spin, bore_spin) = (spin(groove_radius)?, spin(b)?, spin(a)?);
    let annulus = ThickCylinder::new(a, b, m.elastic_modulus_pa, m.poisson_ratio)?;
    let mut fit_pressure = 0.0;
    let (mut groove_fit, mut land_fit) = (0.0, 0.0);
    if options.fits {
        let s = &model.shaft;
        let sm = &s.material;
        let shaft = ThickCylinder::new(
            0.5 * s.inner_diameter,
            a,
            sm.elastic_modulus_pa,
            sm.poisson_ratio,
        )?;
        let shaft_surface_spin = if !options.ring_growth {
            0.0
        } else if s.inner_diameter > 0.0 {
            elastic::rotating_annulus_radial_displacement(
                sm.density_kg_m3,
                sm.elastic_modulus_pa,
                sm.poisson_ratio,
                omega,
                0.5 * s.inner_diameter,
                a,
                a,
            )?
        } else {
            elastic::rotating_solid_disc_radial_displacement(
                sm.density_kg_m3,
                sm.elastic_modulus_pa,
                sm.poisson_ratio,
                omega,
                a,
                a,
            )?
        };
        let interference =
            elastic::fit_interference_at_speed(0.5 * ring.fit, bore_spin, shaft_surface_spin)?;
        fit_pressure = elastic::fit_pressure(interference, &shaft, &annulus)?;
        groove_fit =
            annulus.radial_displacement_under_internal_pressure(fit_pressure, groove_radius)?;
        land_fit = annulus.radial_displacement_under_internal_pressure(fit_pressure, b)?;
    }
    Ok(RingShifts {
        groove: groove_spin + groove_fit,
        land: land_spin + land_fit,
        fit_pressure,
    })
}

/// The outer ring as an annulus from the equivalent bore radius to its outside, pressed into
/// the housing (which does not turn), turning at `omega`.
fn outer_ring_shifts(
    model: &Model,
    omega: f64,
    options: &OperatingGeometryOptions,
) -> Result<RingShifts, ElasticError> {
    let ring = &model.outer_ring;
    let m = &ring.material;
    let groove_radius = 0.5 * model.grooves.outer_groove_bottom_diameter();
    let depth = groove_radius - 0.5 * ring.land_diameter;
    let a = 0.5 * ring.land_diameter
        + geometry::groove_segment_area(model.grooves.outer_groove_radius(), depth) / ring.width;
    let b = 0.5 * ring.outside_diameter;
    let spin = |r: f64| -> Result<f64, ElasticError> {
        if options.ring_growth && omega != 0.0 {
            elastic::rotating_annulus_radial_displacement(
                m.density_kg_m3,
                m.elastic_modulus_pa,
                m.poisson_ratio,
                omega,
                a,
                b,
                r,
            )
        } else {
            Ok(0.0)
        }
    };
    let (groove_spin, land_spin, outside_spin) = (spin(groove_radius)?, spin(a)?, spin(b)?);
    let annulus = ThickCylinder::new(a, b, m.elastic_modulus_pa, m.poisson_ratio)?;
    let mut fit_pressure = 0.0;
    let (mut groove_fit, mut land_fit) = (0.0, 0.0);
    if options.fits {
        let h = &model.housing;
        let housing = ThickCylinder::new(
            b,
            0.5 * h.outer_diameter,
            h.material.elastic_modulus_pa,
            h.material.poisson_ratio,
        )?;
        let interference = elastic::fit_interference_at_speed(0.5 * ring.fit, 0.0, outside_spin)?;
        fit_pressure = elastic::fit_pressure(interference, &annulus, &housing)?;
        groove_fit =
            annulus.radial_displacement_under_external_pressure(fit_pressure, groove_radius)?;
        land_fit = annulus.radial_displacement_under_external_pressure(fit_pressure, a)?;
    }
    Ok(RingShifts {
        groove: groove_spin + groove_fit,
        land: land_spin + land_fit,
        fit_pressure,
    })
}

/// The cage at its speed: radial growth of its bore and rim, m.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CageGrowth {
    pub bore_shift_m: f64,
    pub rim_shift_m: f64,
    /// At the pitch radius, where the pockets hold the balls.
    pub pitch_shift_m: f64,
}

/// Centrifugal growth of the cage turning at `omega` (rad/s); see the module docs for the
/// growth models.
pub fn cage_growth(
    model: &Model,
    omega: f64,
    options: &OperatingGeometryOptions,
) -> Result<CageGrowth, ElasticError> {
    let c = &model.cage;
    let (a, b) = (0.5 * c.inside_diameter, 0.5 * c.outside_diameter);
    let u = |r: f64| cage_radial_displacement(model, omega, options, r);
    Ok(CageGrowth {
        bore_shift_m: u(a)?,
        rim_shift_m: u(b)?,
        pitch_shift_m: u((0.5 * model.grooves.pitch_diameter).clamp(a, b))?,
    })
}

/// Radial displacement of the cage at radius `r` (between its bore and rim), turning at
/// `omega`: the rotating annulus with the growth model's effective density (module docs), m.
pub fn cage_radial_displacement(
    model: &Model,
    omega: f64,
    options: &OperatingGeometryOptions,
    r: f64,
) -> Result<f64, ElasticError> {
    if !options.cage_growth || omega == 0.0 {
        return Ok(0.0);
    }
    let c = &model.cage;
    let (a, b) = (0.5 * c.inside_diameter, 0.5 * c.outside_diameter);
    let load_ratio = match options.cage_growth_model {
        CageGrowthModel::Annulus => 1.0,
        CageGrowthModel::SideRails => {
            let rail_volume = std::f64::consts::PI
                * (b * b - a * a)
                * (c.width - c.pocket_diameter(model.balls.diameter));
            model.cage.volume(
                model.balls.count,
                model.balls.diameter,
                model.grooves.pitch_diameter,
            ) / rail_volume
        }
    };
    let m = &c.material;
    elastic::rotating_annulus_radial_displacement(
        m.density_kg_m3 * load_ratio,
        m.elastic_modulus_pa,
        m.poisson_ratio,
        omega,
        a,
        b,
        r.clamp(a, b),
    )
}

/// Diametral clearance between the cage's guiding surface and its land at speed, m.
pub fn land_clearance(model: &Model, geometry: &OperatingGeometry, cage: &CageGrowth) -> f64 {
    match model.cage.guidance {
        crate::scenario::Guidance::InnerLand => {
            (model.cage.inside_diameter + 2.0 * cage.bore_shift_m)
                - (model.inner_ring.land_diameter + 2.0 * geometry.inner_land_shift_m)
        }
        crate::scenario::Guidance::OuterLand => {
            (model.outer_ring.land_diameter + 2.0 * geometry.outer_land_shift_m)
                - (model.cage.outside_diameter + 2.0 * cage.rim_shift_m)
        }
    }
}

/// The cage turning at a speed, grown to it, and its land clearance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CageAtSpeed {
    /// rad/s
    pub speed_rad_s: f64,
    /// Its centrifugal growth at that speed, m.
    pub growth: CageGrowth,
    /// Diametral clearance between its guiding surface and the land at speed, m.
    pub land_clearance_m: f64,
}

/// The cage turning at `speed` (rad/s) with the rings at `geometry`: its growth and its land
/// clearance. The fast loop starts the cage at the quasi-static balls' mean orbital speed
/// ([`crate::quasi_static::Solution::mean_orbital_speed`]), and `check` prints the clearance
/// at that same speed, so the two agree (each opened alike by what a guide mesh file
/// measures beyond the designed guide, `CageSurfaces::guide_opening`).
pub fn cage_at_speed(
    model: &Model,
    geometry: &OperatingGeometry,
    speed: f64,
) -> Result<CageAtSpeed, ElasticError> {
    let growth = cage_growth(model, speed, &model.operating_geometry)?;
    Ok(CageAtSpeed {
        speed_rad_s: speed,
        growth,
        land_clearance_m: land_clearance(model, geometry, &growth),
    })
}

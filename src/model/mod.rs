//! The compiled, immutable model of one bearing: geometry in metres, masses and inertias,
//! materials and the contact laws compiled for the hot path, the operating point, and the
//! run options, built from a validated [`Scenario`]. It is the one compiled form the physics
//! reads (as MuJoCo's `mjModel`): nothing below the command line reads the scenario itself. A
//! run never changes its Model; wear changes the cage's surfaces, which each run is given.

pub mod geometry;

use crate::contact::hertz::effective_modulus;
use crate::contact::traction::TractionLaw;
use crate::contact::wear_law::{Law, Wearing};
use crate::scenario::{
    Cosim, DutySegment, ElasticMaterial, Guidance, Integrator, Material, OperatingGeometryOptions,
    Output, PocketContactNormal, PocketShape, QuasiStaticOptions, Run, Scenario,
};
use geometry::GrooveGeometry;
use std::f64::consts::PI;

const MM: f64 = 1e-3;
const RPM: f64 = 2.0 * PI / 60.0;

/// The balls: all alike.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Balls {
    pub count: usize,
    /// m
    pub diameter: f64,
    /// kg, `rho pi D^3 / 6`
    pub mass: f64,
    /// Moment of inertia about any diameter, kg m^2, `m D^2 / 10`.
    pub inertia: f64,
}

/// A race ring and what it is mounted on or in. Lengths in m.
#[derive(Debug, Clone, PartialEq)]
pub struct Ring {
    pub bore: f64,
    pub outside_diameter: f64,
    pub width: f64,
    pub land_diameter: f64,
    /// Diametral interference of the fit, m (negative: loose).
    pub fit: f64,
    pub material: Material,
}

/// The part the fit presses against: the shaft under the inner ring (`inner_diameter` its bore,
/// 0 when solid) or the housing around the outer ring (`outer_diameter` its outside).
#[derive(Debug, Clone, PartialEq)]
pub struct Mount {
    pub inner_diameter: f64,
    pub outer_diameter: f64,
    pub material: ElasticMaterial,
}

#[derive(Debug, Clone, PartialEq)]
pub struct CageGeometry {
    pub guidance: Guidance,
    /// m
    pub outside_diameter: f64,
    pub inside_diameter: f64,
    pub width: f64,
    pub pocket_shape: PocketShape,
    /// Pocket diameter minus ball diameter, m.
    pub pocket_clearance: f64,
    pub material: Material,
}

impl CageGeometry {
    pub fn pocket_diameter(&self, ball_diameter: f64) -> f64 {
        ball_diameter + self.pocket_clearance
    }

    /// Volume of the cage ring with its pockets cut out, m^3. A cylindrical pocket is a hole of
    /// the pocket diameter through the ring's radial wall (its length the wall thickness, the
    /// curvature of the bore and rim neglected); a spherical pocket removes a sphere's slice
    /// between the bore and the rim radii, centred on the pitch circle.
    pub fn volume(&self, ball_count: usize, ball_diameter: f64, pitch_diameter: f64) -> f64 {
        let (ro, ri) = (0.5 * self.outside_diameter, 0.5 * self.inside_diameter);
        let ring = PI * (ro * ro - ri * ri) * self.width;
        let rp = 0.5 * self.pocket_diameter(ball_diameter);
        let pocket = match self.pocket_shape {
            PocketShape::Cylindrical => PI * rp * rp * (ro - ri),
            PocketShape::Spherical => {
                // Slice of the sphere between the planes r = ri and r = ro (measured from its
                // centre on the pitch circle), each clipped to the sphere.
                let rc = 0.5 * pitch_diameter;
                let (z1, z2) = ((ri - rc).clamp(-rp, rp), (ro - rc).clamp(-rp, rp));
                let cap = |z: f64| PI * (rp * rp * z - z * z * z / 3.0);
                cap(z2) - cap(z1)
            }
        };
        ring - ball_count as f64 * pocket
    }
}

/// Speeds and loads of one operating point, SI. Frames as in [`crate::scenario::Operating`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// Inner ring speed about +x, rad/s.
    pub shaft_speed: f64,
    /// Outer ring speed about +x, rad/s.
    pub outer_race_speed: f64,
    /// N, on the inner ring along +x.
    pub thrust_load: f64,
    /// N, on the inner ring, along `radial_load_angle` at time 0.
    pub radial_load: f64,
    /// The radial load's direction at time 0, rad from +y towards +z (about +x).
    pub radial_load_angle: f64,
    /// The radial load and the tilting moment turn with the shaft (one rotating unbalance).
    pub radial_load_rotates_with_shaft: bool,
    /// N m, on the inner ring about +y and about +z at time 0.
    pub tilting_moment: [f64; 2],
    pub inner_race_tilt: crate::scenario::Tilt,
}

/// The direction of the applied radial load (and of the moment that turns with it) in the
/// radial plane: `angle(t) = angle_at_zero + speed t`, from +y towards +z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadDirection {
    /// rad
    pub angle_at_zero: f64,
    /// rad/s about +x: the shaft's for a rotating load, 0 for a fixed one.
    pub speed: f64,
}

impl LoadDirection {
    /// The direction's angle from +y at time `t` (s), rad.
    pub fn angle(&self, t: f64) -> f64 {
        self.angle_at_zero + self.speed * t
    }
}

impl OperatingPoint {
    /// The loads' direction. A rotating load with neither a radial force nor a moment has no
    /// direction to turn: it is fixed at its angle.
    pub fn load_direction(&self) -> LoadDirection {
        let loaded = self.radial_load != 0.0 || self.tilting_moment != [0.0, 0.0];
        LoadDirection {
            angle_at_zero: self.radial_load_angle,
            speed: if self.radial_load_rotates_with_shaft && loaded {
                self.shaft_speed
            } else {
                0.0
            },
        }
    }

    /// The applied force and moment on the inner ring at time `t` (s), bearing frame: the
    /// thrust along +x; the radial load at `radial_load_angle + phase` from +y and the
    /// moment `(0, M_y, M_z)` turned by `phase` about +x, `phase = Omega t` when they turn with
    /// the shaft (at speed `Omega`), 0 otherwise. `R_x(phase) (0, M_y, M_z) =
    /// (0, M_y cos - M_z sin, M_y sin + M_z cos)`.
    pub fn applied_loads(&self, t: f64) -> (nalgebra::Vector3<f64>, nalgebra::Vector3<f64>) {
        let phase = if self.radial_load_rotates_with_shaft {
            self.shaft_speed * t
        } else {
            0.0
        };
        let (s, c) = (self.radial_load_angle + phase).sin_cos();
        let (sp, cp) = phase.sin_cos();
        let [my, mz] = self.tilting_moment;
        (
            nalgebra::Vector3::new(self.thrust_load, self.radial_load * c, self.radial_load * s),
            nalgebra::Vector3::new(0.0, my * cp - mz * sp, my * sp + mz * cp),
        )
    }

    /// This operating point with a duty-cycle segment's speed and loads: the shaft speed,
    /// thrust and radial load always the segment's; the outer ring's speed, the radial load's
    /// direction and each moment component the segment's when it gives them.
    pub fn for_segment(&self, segment: &DutySegment) -> Self {
        Self {
            shaft_speed: segment.shaft_speed_rpm * RPM,
            outer_race_speed: segment
                .outer_race_speed_rpm
                .map_or(self.outer_race_speed, |rpm| rpm * RPM),
            thrust_load: segment.thrust_load_n,
            radial_load: segment.radial_load_n,
            radial_load_angle: segment
                .radial_load_angle_deg
                .map_or(self.radial_load_angle, f64::to_radians),
            tilting_moment: [
                segment
                    .tilting_moment_y_n_m
                    .unwrap_or(self.tilting_moment[0]),
                segment
                    .tilting_moment_z_n_m
                    .unwrap_or(self.tilting_moment[1]),
            ],
            ..*self
        }
    }
}

/// The guide land at rest ([`Model::guide_land`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuideLand {
    /// Axial stretches `[x0, x1]`, m.
    pub stretches: [[f64; 2]; 2],
    /// m
    pub diameter: f64,
    pub inner: bool,
}

/// The inner ring as a rigid body (the annulus of its grooved section, [`Model::inner_ring_section`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingBody {
    /// kg
    pub mass: f64,
    /// Moments of inertia about a diameter and about the axis, kg m^2.
    pub diametral_inertia: f64,
    pub polar_inertia: f64,
}

/// The cage as a rigid body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CageBody {
    /// kg, with the pockets cut out ([`CageGeometry::volume`]).
    pub mass: f64,
    /// Principal moments of inertia about its axis and about a diameter, kg m^2: the
    /// annulus's with the cage's mass (the pockets, spread evenly around the ring, change the
    /// distribution little).
    pub axial_inertia: f64,
    pub diametral_inertia: f64,
}

/// Effective contact modulus `E*` of the ball against each body it touches, Pa
/// ([`crate::contact::hertz::effective_modulus`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModuli {
    pub inner_race: f64,
    pub outer_race: f64,
    pub cage: f64,
}

/// The ball/race contact laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallRaceLaws {
    pub traction: TractionLaw,
    /// Gauss points along the ellipse's major axis, and across its minor axis per strip.
    pub quadrature_points: [usize; 2],
    /// Fraction of critical damping of the contact linearised at its deflection.
    pub damping_ratio: f64,
    pub wear: Law,
}

/// A point contact's laws (ball/pocket, cage/land): Coulomb friction, damping, wear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointContactLaws {
    pub friction_coefficient: f64,
    /// Fraction of critical damping of the contact linearised at its deflection.
    pub damping_ratio: f64,
    pub wear: Law,
}

/// `K/H` of each body (its wear coefficient over its hardness, 1/Pa).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyWear {
    pub ball: Wearing,
    pub inner_race: Wearing,
    pub outer_race: Wearing,
    pub cage: Wearing,
}

/// Where the cage's surfaces come from: a mesh file (its path resolved against the scenario's
/// folder) or, without one, generated with these segment counts.
#[derive(Debug, Clone, PartialEq)]
pub struct CageMeshSources {
    pub pocket_file: Option<std::path::PathBuf>,
    pub pocket_segments: [u32; 2],
    pub guide_file: Option<std::path::PathBuf>,
    pub guide_segments: [u32; 2],
}

/// One bearing, compiled.
#[derive(Debug, Clone)]
pub struct Model {
    /// The scenario's short name (output metadata).
    pub name: String,
    pub grooves: GrooveGeometry,
    pub balls: Balls,
    pub ball_material: Material,
    pub inner_ring: Ring,
    pub outer_ring: Ring,
    pub shaft: Mount,
    pub housing: Mount,
    pub cage: CageGeometry,
    pub cage_meshes: CageMeshSources,
    pub inner_ring_body: RingBody,
    pub cage_body: CageBody,
    pub contact_moduli: ContactModuli,
    pub ball_race: BallRaceLaws,
    pub ball_pocket: PointContactLaws,
    /// How a pocket contact's normal is found on the faceted wall.
    pub pocket_contact_normal: PocketContactNormal,
    pub cage_land: PointContactLaws,
    pub wearing: BodyWear,
    pub operating: OperatingPoint,
    pub operating_geometry: OperatingGeometryOptions,
    pub quasi_static: QuasiStaticOptions,
    pub integrator: Integrator,
    pub run: Run,
    pub output: Output,
    pub cosim: Cosim,
}

impl Model {
    /// Compile a scenario that has passed [`crate::scenario::validate`].
    pub fn new(s: &Scenario) -> Self {
        let d = s.bearing.ball_diameter_mm * MM;
        let (fi, fo) = (s.inner_race.curvature_factor, s.outer_race.curvature_factor);
        let free_angle = match (
            s.bearing.free_contact_angle_deg,
            s.bearing.diametral_clearance_mm,
        ) {
            (Some(angle), _) => angle.to_radians(),
            // Validation guarantees the clearance has a free angle.
            (None, Some(pd)) => geometry::free_contact_angle(pd * MM, fi, fo, d).unwrap_or(0.0),
            (None, None) => 0.0,
        };
        let grooves = GrooveGeometry::new(d, s.bearing.pitch_diameter_mm * MM, fi, fo, free_angle);
        let ball_mass = s.materials.ball.density_kg_m3 * PI * d.powi(3) / 6.0;
        let balls = Balls {
            count: s.bearing.ball_count as usize,
            diameter: d,
            mass: ball_mass,
            inertia: ball_mass * d * d / 10.0,
        };
        let inner_ring = Ring {
            bore: s.inner_race.bore_mm * MM,
            outside_diameter: s.inner_race.land_diameter_mm * MM,
            width: s.inner_race.width_mm * MM,
            land_diameter: s.inner_race.land_diameter_mm * MM,
            fit: s.inner_race.fit_mm * MM,
            material: s.materials.inner_race.clone(),
        };
        let outer_ring = Ring {
            bore: s.outer_race.land_diameter_mm * MM,
            outside_diameter: s.outer_race.outside_diameter_mm * MM,
            width: s.outer_race.width_mm * MM,
            land_diameter: s.outer_race.land_diameter_mm * MM,
            fit: s.outer_race.fit_mm * MM,
            material: s.materials.outer_race.clone(),
        };
        let elastic = |m: &Material| ElasticMaterial {
            name: m.name.clone(),
            density_kg_m3: m.density_kg_m3,
            elastic_modulus_pa: m.elastic_modulus_pa,
            poisson_ratio: m.poisson_ratio,
        };
        let shaft = Mount {
            inner_diameter: s.inner_race.shaft_bore_mm * MM,
            outer_diameter: inner_ring.bore,
            material: s
                .materials
                .shaft
                .clone()
                .unwrap_or_else(|| elastic(&s.materials.inner_race)),
        };
        let housing = Mount {
            inner_diameter: outer_ring.outside_diameter,
            outer_diameter: s.outer_race.housing_outside_diameter_mm * MM,
            material: s
                .materials
                .housing
                .clone()
                .unwrap_or_else(|| elastic(&s.materials.outer_race)),
        };
        let cage = CageGeometry {
            guidance: s.cage.guidance,
            outside_diameter: s.cage.outside_diameter_mm * MM,
            inside_diameter: s.cage.inside_diameter_mm * MM,
            width: s.cage.width_mm * MM,
            pocket_shape: s.cage.pocket.shape,
            pocket_clearance: s.cage.pocket.clearance_mm * MM,
            material: s.materials.cage.clone(),
        };
        let o = &s.operating;
        let operating = OperatingPoint {
            shaft_speed: o.shaft_speed_rpm * RPM,
            outer_race_speed: o.outer_race_speed_rpm * RPM,
            thrust_load: o.thrust_load_n,
            radial_load: o.radial_load_n,
            radial_load_angle: o.radial_load_angle_deg.to_radians(),
            radial_load_rotates_with_shaft: o.radial_load_rotates_with_shaft,
            tilting_moment: [o.tilting_moment_y_n_m, o.tilting_moment_z_n_m],
            inner_race_tilt: o.inner_race_tilt,
        };
        let [a, b] = inner_ring_section(&inner_ring, &grooves);
        let w = inner_ring.width;
        let ring_mass = inner_ring.material.density_kg_m3 * PI * (b * b - a * a) * w;
        let inner_ring_body = RingBody {
            mass: ring_mass,
            diametral_inertia: ring_mass * (3.0 * (a * a + b * b) + w * w) / 12.0,
            polar_inertia: 0.5 * ring_mass * (a * a + b * b),
        };
        let cage_mass = cage.material.density_kg_m3
            * cage.volume(balls.count, balls.diameter, grooves.pitch_diameter);
        let (ro, ri) = (0.5 * cage.outside_diameter, 0.5 * cage.inside_diameter);
        let cage_body = CageBody {
            mass: cage_mass,
            axial_inertia: 0.5 * cage_mass * (ro * ro + ri * ri),
            diametral_inertia: cage_mass * (3.0 * (ro * ro + ri * ri) + cage.width * cage.width)
                / 12.0,
        };
        let m = &s.materials;
        let e_star = |other: &Material| {
            effective_modulus(
                m.ball.elastic_modulus_pa,
                m.ball.poisson_ratio,
                other.elastic_modulus_pa,
                other.poisson_ratio,
            )
        };
        let wearing = |mat: &Material| Wearing::new(mat.wear_coefficient, mat.hardness_pa);
        let point_contact = |friction_coefficient, damping_ratio, wear| PointContactLaws {
            friction_coefficient,
            damping_ratio,
            wear: Law::new(wear),
        };
        Self {
            name: s.name.clone(),
            grooves,
            balls,
            ball_material: m.ball.clone(),
            contact_moduli: ContactModuli {
                inner_race: e_star(&m.inner_race),
                outer_race: e_star(&m.outer_race),
                cage: e_star(&m.cage),
            },
            inner_ring,
            outer_ring,
            shaft,
            housing,
            cage,
            cage_meshes: CageMeshSources {
                pocket_file: s.cage.pocket.mesh.clone(),
                pocket_segments: s.cage.pocket.mesh_segments,
                guide_file: s.cage.land_mesh.clone(),
                guide_segments: s.cage.land_mesh_segments,
            },
            inner_ring_body,
            cage_body,
            ball_race: BallRaceLaws {
                traction: TractionLaw::new(&s.ball_race.traction),
                quadrature_points: [
                    s.ball_race.quadrature_points as usize,
                    s.ball_race.quadrature_points_minor as usize,
                ],
                damping_ratio: s.ball_race.damping_ratio,
                wear: Law::new(&s.ball_race.wear),
            },
            ball_pocket: point_contact(
                s.ball_pocket.friction_coefficient,
                s.ball_pocket.damping_ratio,
                &s.ball_pocket.wear,
            ),
            pocket_contact_normal: s.ball_pocket.contact_normal,
            cage_land: point_contact(
                s.cage_land.friction_coefficient,
                s.cage_land.damping_ratio,
                &s.cage_land.wear,
            ),
            wearing: BodyWear {
                ball: wearing(&m.ball),
                inner_race: wearing(&m.inner_race),
                outer_race: wearing(&m.outer_race),
                cage: wearing(&m.cage),
            },
            operating,
            operating_geometry: s.operating_geometry.clone(),
            quasi_static: s.quasi_static.clone(),
            integrator: s.integrator.clone(),
            run: s.run.clone(),
            output: s.output.clone(),
            cosim: s.cosim.clone(),
        }
    }

    /// Compile a loaded scenario, its relative paths (mesh files) resolved against its file's
    /// directory.
    pub fn from_loaded(loaded: &crate::scenario::LoadedScenario) -> Self {
        let mut model = Self::new(&loaded.scenario);
        let base = loaded.base_dir();
        let meshes = &mut model.cage_meshes;
        for file in [&mut meshes.pocket_file, &mut meshes.guide_file] {
            if let Some(path) = file {
                *path = base.join(&*path);
            }
        }
        model
    }

    /// Inner and outer radius of the annulus equivalent to the inner ring's grooved section:
    /// the land radius less the groove's segment area over the ring width, m.
    pub fn inner_ring_section(&self) -> [f64; 2] {
        inner_ring_section(&self.inner_ring, &self.grooves)
    }

    /// The land the cage rides on, at rest: its axial stretches beside the groove (ring frame,
    /// the ring centred on x = 0), its diameter, and whether it is the inner race's.
    pub fn guide_land(&self) -> GuideLand {
        let g = &self.grooves;
        let (ring, bottom, radius, centre, inner) = match self.cage.guidance {
            Guidance::InnerLand => (
                &self.inner_ring,
                g.inner_groove_bottom_diameter(),
                g.inner_groove_radius(),
                g.inner_groove_centre()[0],
                true,
            ),
            Guidance::OuterLand => (
                &self.outer_ring,
                g.outer_groove_bottom_diameter(),
                g.outer_groove_radius(),
                g.outer_groove_centre()[0],
                false,
            ),
        };
        let half_groove =
            0.5 * geometry::groove_chord(radius, 0.5 * (ring.land_diameter - bottom).abs());
        GuideLand {
            stretches: [
                [-0.5 * ring.width, centre - half_groove],
                [centre + half_groove, 0.5 * ring.width],
            ],
            diameter: ring.land_diameter,
            inner,
        }
    }
}

/// [`Model::inner_ring_section`] of `ring` with `grooves`.
fn inner_ring_section(ring: &Ring, grooves: &GrooveGeometry) -> [f64; 2] {
    let depth = 0.5 * ring.land_diameter - 0.5 * grooves.inner_groove_bottom_diameter();
    let area = geometry::groove_segment_area(grooves.inner_groove_radius(), depth);
    [
        0.5 * ring.bore,
        0.5 * ring.land_diameter - area / ring.width,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A spherical pocket that lies wholly inside the ring wall removes a whole sphere. 1e-12.
    #[test]
    fn spherical_pocket_inside_the_wall_removes_a_whole_sphere() {
        let cage = CageGeometry {
            guidance: Guidance::InnerLand,
            outside_diameter: 0.060,
            inside_diameter: 0.020,
            width: 0.02,
            pocket_shape: PocketShape::Spherical,
            pocket_clearance: 0.0,
            material: Material {
                name: String::new(),
                density_kg_m3: 1.0,
                elastic_modulus_pa: 1.0,
                poisson_ratio: 0.3,
                hardness_pa: 1.0,
                wear_coefficient: 0.0,
            },
        };
        let ring = PI * (0.03f64.powi(2) - 0.01f64.powi(2)) * 0.02;
        let v = cage.volume(1, 0.01, 0.04);
        let sphere = 4.0 / 3.0 * PI * 0.005f64.powi(3);
        assert!(
            ((ring - v) - sphere).abs() < 1e-12 * ring,
            "{} vs {sphere}",
            ring - v
        );
    }

    fn operating_point() -> OperatingPoint {
        OperatingPoint {
            shaft_speed: 6000.0,
            outer_race_speed: -100.0,
            thrust_load: 1000.0,
            radial_load: 500.0,
            radial_load_angle: 0.3,
            radial_load_rotates_with_shaft: true,
            tilting_moment: [2.0, -3.0],
            inner_race_tilt: crate::scenario::Tilt::Free,
        }
    }

    /// The applied loads: at time 0 the radial load along its angle and the moment as given;
    /// turning with the shaft, after a quarter turn both are turned by 90 deg about +x (the
    /// force `(Fa, -Fr sin phi0, Fr cos phi0)`, the moment `(0, -M_z, M_y)`); fixed, they stay.
    /// Tolerance 1e-12 relative (the quarter turn's phase rounds).
    #[test]
    fn applied_loads_turn_with_the_shaft_or_stay() {
        let op = operating_point();
        let close = |a: nalgebra::Vector3<f64>, b: [f64; 3]| {
            (a - nalgebra::Vector3::from(b)).norm() < 1e-12 * a.norm()
        };
        let (f, m) = op.applied_loads(0.0);
        let (s, c) = 0.3f64.sin_cos();
        assert!(close(f, [1000.0, 500.0 * c, 500.0 * s]), "{f}");
        assert!(close(m, [0.0, 2.0, -3.0]), "{m}");
        let quarter = 0.25 * 2.0 * PI / op.shaft_speed;
        let (f, m) = op.applied_loads(quarter);
        assert!(close(f, [1000.0, -500.0 * s, 500.0 * c]), "{f}");
        assert!(close(m, [0.0, 3.0, 2.0]), "{m}");
        let fixed = OperatingPoint {
            radial_load_rotates_with_shaft: false,
            ..op
        };
        assert_eq!(fixed.applied_loads(quarter), fixed.applied_loads(0.0));
        assert_eq!(fixed.load_direction().speed, 0.0);
        assert_eq!(op.load_direction().speed, op.shaft_speed);
        assert_eq!(op.load_direction().angle_at_zero, 0.3);
    }

    /// A duty segment takes its own speed and loads, and `[operating]`'s outer ring speed,
    /// load direction and moment where it gives none. Exact.
    #[test]
    fn a_segment_overrides_what_it_gives() {
        let op = operating_point();
        let mut segment = DutySegment {
            name: "climb".into(),
            duration_h: 1.0,
            shaft_speed_rpm: 30_000.0,
            thrust_load_n: 800.0,
            radial_load_n: 200.0,
            outer_race_speed_rpm: None,
            radial_load_angle_deg: None,
            tilting_moment_y_n_m: None,
            tilting_moment_z_n_m: None,
        };
        let inherited = op.for_segment(&segment);
        assert_eq!(inherited.shaft_speed, 30_000.0 * RPM);
        assert_eq!(
            (inherited.thrust_load, inherited.radial_load),
            (800.0, 200.0)
        );
        assert_eq!(inherited.outer_race_speed, op.outer_race_speed);
        assert_eq!(inherited.radial_load_angle, op.radial_load_angle);
        assert_eq!(inherited.tilting_moment, op.tilting_moment);
        segment.outer_race_speed_rpm = Some(600.0);
        segment.radial_load_angle_deg = Some(90.0);
        segment.tilting_moment_z_n_m = Some(7.0);
        let own = op.for_segment(&segment);
        assert_eq!(own.outer_race_speed, 600.0 * RPM);
        assert_eq!(own.radial_load_angle, 90f64.to_radians());
        assert_eq!(own.tilting_moment, [2.0, 7.0]);
        assert_eq!(
            own.radial_load_rotates_with_shaft,
            op.radial_load_rotates_with_shaft
        );
    }
}

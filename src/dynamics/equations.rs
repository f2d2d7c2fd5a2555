//! Equations of motion: the right-hand side the integrator calls. Its stages, in order:
//!
//! 1. **kinematics** `(t, y) => ring, cage and ball motions`: the inner ring's pose and
//!    velocity (its spin prescribed at the shaft speed), the outer ring's (fixed or turning),
//!    the cage's pose;
//! 2. **contacts** `motions => forces`: every ball against both grooves
//!    ([`crate::interfaces::ball_race`]) and against its pocket
//!    ([`crate::interfaces::ball_pocket`]), the cage against its guide land
//!    ([`crate::interfaces::cage_land`]), plus the applied loads on the ring;
//! 3. **accelerations** `forces => dy/dt`: Newton's law for ball, ring and cage translations;
//!    Euler's equations for the rotations. A ball's inertia is isotropic, so its Euler equation
//!    is `J dw/dt = M` in the bearing frame: the gyroscopic moment of the orbiting, spinning
//!    ball is not added; it is the part of the contact moments that turns `w` with the orbit.
//!    The cage is axisymmetric, `I = diag(I_a, I_d, I_d)` in its frame:
//!    `I dw_c/dt + w_c x (I w_c) = M_c` in cage axes.
//!    The inner ring spins at the prescribed `Omega` and tilts by small angles `(t_y, t_z)`:
//!    `I_d t_y'' = M_y - I_p Omega t_z'`, `I_d t_z'' = M_z + I_p Omega t_y'` (the linearised
//!    Euler equations of a spinning axisymmetric rotor).
//!
//! The last evaluation's contact outputs stay in [`Equations::contacts`] for the sinks.

use super::state::{BALL_LEN, RING_LEN, State, wear_offset};
use crate::contact::winkler;
use crate::geometry::at_speed::CageSurfaces;
use crate::geometry::generate::PocketFrame;
use crate::geometry::land_faces::GuideFaces;
use crate::geometry::queries::{PocketQuery, WallMemory};
use crate::interfaces::ball_pocket::{self, PocketOutput, PocketSettings};
use crate::interfaces::ball_race::{self, ContactOutput, ContactSettings, Groove};
use crate::interfaces::cage_land::{self, Land, LandOutput, LandSettings};
use crate::interfaces::motion::{BallMotion, Pose, RaceMotion};
use crate::model::{Model, OperatingPoint};
use crate::operating::{self, OperatingGeometry};
use crate::wear::{Law, Wearing};
use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Why the right-hand side could not be evaluated: the model left its range of validity.
#[derive(Debug, Clone, thiserror::Error)]
pub enum RhsError {
    #[error(
        "ball {ball} at t = {time:.6e} s left its groove: {race} race approach {approach_m:.3e} m (more than {limit_m:.3e} m is not a Hertz contact); ball centre ({x:.6e}, {y:.6e}, {z:.6e}) m"
    )]
    BallLeftGroove {
        ball: usize,
        time: f64,
        race: &'static str,
        approach_m: f64,
        limit_m: f64,
        x: f64,
        y: f64,
        z: f64,
    },
    #[error("ball {ball} at t = {time:.6e} s is not finite: centre ({x}, {y}, {z}) m")]
    NotFinite {
        ball: usize,
        time: f64,
        x: f64,
        y: f64,
        z: f64,
    },
}

/// Constants of the right-hand side, compiled once per run.
#[derive(Debug, Clone)]
pub struct Params {
    pub ball_count: usize,
    pub ball_mass: f64,
    pub ball_inertia: f64,
    pub inner_groove: Groove,
    pub outer_groove: Groove,
    pub contact: ContactSettings,
    pub pocket: PocketSettings,
    /// Each pocket's frame in the cage and its surface (pocket frame), at speed.
    pub pocket_frames: Vec<PocketFrame>,
    pub pocket_queries: Vec<PocketQuery>,
    pub guide_faces: GuideFaces,
    pub land: Land,
    pub land_settings: LandSettings,
    pub ring_mass: f64,
    /// Inner ring moments of inertia about a diameter and about its axis, kg m^2.
    pub ring_diametral_inertia: f64,
    pub ring_polar_inertia: f64,
    pub tilt_free: bool,
    pub cage_mass: f64,
    /// Cage principal moments of inertia, about its axis and about a diameter, kg m^2.
    pub cage_axial_inertia: f64,
    pub cage_diametral_inertia: f64,
    pub operating: OperatingPoint,
    pub wear: WearParams,
    /// An approach beyond this is no Hertz contact any more: the ball has left its groove.
    pub approach_limit: f64,
}

/// The wear laws of the three interfaces and `K/H` of the four bodies.
#[derive(Debug, Clone, Copy)]
pub struct WearParams {
    pub ball_race: Law,
    pub ball_pocket: Law,
    pub cage_land: Law,
    pub ball: Wearing,
    pub inner_race: Wearing,
    pub outer_race: Wearing,
    pub cage: Wearing,
}

impl WearParams {
    pub fn new(model: &Model) -> Self {
        let s = &model.scenario;
        let m = &s.materials;
        let wearing =
            |mat: &crate::scenario::Material| Wearing::new(mat.wear_coefficient, mat.hardness_pa);
        Self {
            ball_race: Law::new(&s.ball_race.wear),
            ball_pocket: Law::new(&s.ball_pocket.wear),
            cage_land: Law::new(&s.cage_land.wear),
            ball: wearing(&m.ball),
            inner_race: wearing(&m.inner_race),
            outer_race: wearing(&m.outer_race),
            cage: wearing(&m.cage),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    #[error("Hertz contact: {0}")]
    Hertz(#[from] crate::contact::hertz::HertzError),
    #[error("cage geometry: {0}")]
    Geometry(#[from] crate::geometry::GeometryError),
}

impl Params {
    pub fn new(
        model: &Model,
        op: &OperatingPoint,
        geometry: &OperatingGeometry,
        surfaces: &CageSurfaces,
    ) -> Result<Self, SetupError> {
        let s = &model.scenario;
        let m = &s.materials;
        let d = model.balls.diameter;
        let dm = model.grooves.pitch_diameter;
        let e_star = |other: &crate::scenario::Material| {
            crate::contact::hertz::effective_modulus(
                m.ball.elastic_modulus_pa,
                m.ball.poisson_ratio,
                other.elastic_modulus_pa,
                other.poisson_ratio,
            )
        };
        let inner_groove = Groove::new(
            true,
            geometry.inner_groove_centre(model),
            model.grooves.inner_curvature_factor,
            d,
            dm,
            e_star(&m.inner_race),
        )?;
        let outer_groove = Groove::new(
            false,
            geometry.outer_groove_centre(model),
            model.grooves.outer_curvature_factor,
            d,
            dm,
            e_star(&m.outer_race),
        )?;
        let contact = ContactSettings {
            ball_diameter: d,
            ball_mass: model.balls.mass,
            damping_ratio: s.ball_race.damping_ratio,
            traction: crate::contact::traction::TractionLaw::new(&s.ball_race.traction),
            quadrature: crate::contact::quadrature::EllipseQuadrature::new(
                s.ball_race.quadrature_points as usize,
                s.ball_race.quadrature_points_minor as usize,
            ),
        };
        let c = &model.cage;
        let pocket = PocketSettings::new(
            c.pocket_shape,
            d,
            c.pocket_clearance,
            e_star(&m.cage),
            s.ball_pocket.damping_ratio,
            s.ball_pocket.friction_coefficient,
            model.balls.mass,
        )?;
        let pocket_queries = surfaces
            .pocket_meshes
            .par_iter()
            .map(|mesh| PocketQuery::new(mesh, surfaces.pocket_axis))
            .collect::<Result<Vec<_>, _>>()?;
        let land = guide_land(model, geometry);
        // Faces further than a millimetre (four times the land clearance) outside the land's
        // axial stretches never reach it.
        let margin = 1e-3;
        let guide_faces = GuideFaces::new(
            &surfaces.guide_mesh.vertices,
            &surfaces.guide_mesh.triangles,
            720,
            |c| {
                land.stretches
                    .iter()
                    .any(|[x0, x1]| c.x >= x0 - margin && c.x <= x1 + margin)
            },
        );
        let cage_mass = model.cage_mass();
        let land_settings = LandSettings {
            foundation_modulus: winkler::foundation_modulus(
                m.cage.elastic_modulus_pa,
                m.cage.poisson_ratio,
                0.5 * (c.outside_diameter - c.inside_diameter),
            ),
            friction_coefficient: s.cage_land.friction_coefficient,
            damping_ratio: s.cage_land.damping_ratio,
            cage_mass,
        };
        let [a, b] = operating::inner_ring_section(model);
        let w = model.inner_ring.width;
        let ring_mass = model.inner_ring.material.density_kg_m3 * PI * (b * b - a * a) * w;
        let (ro, ri) = (0.5 * c.outside_diameter, 0.5 * c.inside_diameter);
        Ok(Self {
            ball_count: model.balls.count,
            ball_mass: model.balls.mass,
            ball_inertia: model.balls.inertia,
            inner_groove,
            outer_groove,
            contact,
            pocket,
            pocket_frames: surfaces.pocket_frames.clone(),
            pocket_queries,
            guide_faces,
            land,
            land_settings,
            ring_mass,
            ring_diametral_inertia: ring_mass * (3.0 * (a * a + b * b) + w * w) / 12.0,
            ring_polar_inertia: 0.5 * ring_mass * (a * a + b * b),
            tilt_free: op.inner_race_tilt == crate::scenario::Tilt::Free,
            cage_mass,
            // The annulus's moments with the cage's mass (the pockets, spread evenly around the
            // ring, change the distribution little).
            cage_axial_inertia: 0.5 * cage_mass * (ro * ro + ri * ri),
            cage_diametral_inertia: cage_mass * (3.0 * (ro * ro + ri * ri) + c.width * c.width)
                / 12.0,
            operating: *op,
            wear: WearParams::new(model),
            approach_limit: 0.02 * d,
        })
    }

    /// The cage's pose and motion.
    pub fn cage_pose(&self, state: &State) -> Pose {
        let c = &state.cage;
        Pose {
            centre: c.position,
            rotation: *UnitQuaternion::from_quaternion(c.orientation)
                .to_rotation_matrix()
                .matrix(),
            velocity: c.velocity,
            angular_velocity: c.angular_velocity,
        }
    }

    /// The cage's contacts at `state`, for the step observers: every pocket's contact (into
    /// `pockets`) and the land's, with its touching faces `(face, pressure Pa, sliding m/s)`
    /// (into `land_faces`, cleared first).
    pub fn cage_contacts(
        &self,
        state: &State,
        pockets: &mut [PocketOutput],
        land_faces: &mut Vec<(u32, f64, f64)>,
    ) -> LandOutput {
        let cage = self.cage_pose(state);
        for (j, ball) in state.balls.iter().enumerate() {
            let motion = BallMotion {
                position: ball.position,
                velocity: ball.velocity,
                angular_velocity: ball.angular_velocity,
            };
            pockets[j] = ball_pocket::contact(
                &motion,
                &cage,
                &self.pocket_frames[j],
                &self.pocket_queries[j],
                &self.pocket,
            );
        }
        land_faces.clear();
        cage_land::contact_by_face(
            &cage,
            &self.guide_race_pose(state),
            &self.guide_faces,
            &self.land,
            &self.land_settings,
            |i, p, v| land_faces.push((i as u32, p, v)),
        )
    }

    /// The race the cage is guided on, as a [`Pose`].
    pub fn guide_race_pose(&self, state: &State) -> Pose {
        let race = if self.land.inner {
            self.inner_race_motion(state)
        } else {
            self.outer_race_motion()
        };
        Pose {
            centre: race.centre,
            rotation: race.tilt,
            velocity: race.velocity,
            angular_velocity: race.angular_velocity,
        }
    }

    /// The inner ring's motion from its state at time `t`.
    pub fn inner_race_motion(&self, state: &State) -> RaceMotion {
        let r = &state.inner_ring;
        let tilt = Rotation3::from_scaled_axis(Vector3::new(0.0, r.tilt[0], r.tilt[1]));
        let axis = tilt * Vector3::x();
        RaceMotion {
            centre: r.position,
            tilt: *tilt.matrix(),
            velocity: r.velocity,
            angular_velocity: self.operating.shaft_speed * axis
                + Vector3::new(0.0, r.tilt_rate[0], r.tilt_rate[1]),
        }
    }

    pub fn outer_race_motion(&self) -> RaceMotion {
        RaceMotion {
            centre: Vector3::zeros(),
            tilt: Matrix3::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::new(self.operating.outer_race_speed, 0.0, 0.0),
        }
    }

    /// Applied force and moment on the inner ring at time `t`: the thrust along +x, the radial
    /// load along +y at t = 0, turning with the shaft when the scenario says so, and the
    /// tilting moment in the plane of the radial load.
    pub fn applied_loads(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let op = &self.operating;
        let phase = if op.radial_load_rotates_with_shaft {
            op.shaft_speed * t
        } else {
            0.0
        };
        let (s, c) = phase.sin_cos();
        (
            Vector3::new(op.thrust_load, op.radial_load * c, op.radial_load * s),
            op.tilting_moment * Vector3::new(0.0, -s, c),
        )
    }
}

/// Mechanical energy of the system, J. With no friction, no damping and constant applied loads,
/// `kinetic + elastic - load_work` is conserved (the prescribed spin of the inner ring does no
/// work through frictionless contacts, whose forces lie in the meridian planes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    pub kinetic: f64,
    pub elastic: f64,
    /// Work of the applied loads on the inner ring's displacement, `F . x`.
    pub load_work: f64,
}

impl Params {
    /// Energies of `state` at time `t` (the inner ring's spin energy, constant, is left out;
    /// the elastic energy is that of the ball/race contacts: the energy test keeps the balls
    /// off their pocket walls and the cage off its land).
    pub fn energy(&self, t: f64, state: &State) -> Energy {
        let mut kinetic = 0.0;
        let elastic: f64 = self
            .race_contacts(state)
            .iter()
            .map(|(delta, k)| 0.4 * k * delta.powf(2.5))
            .sum();
        for b in &state.balls {
            kinetic += 0.5 * self.ball_mass * b.velocity.norm_squared()
                + 0.5 * self.ball_inertia * b.angular_velocity.norm_squared();
        }
        let r = &state.inner_ring;
        let cage = self.cage_pose(state);
        let w = cage.rotation.transpose() * cage.angular_velocity;
        kinetic += 0.5 * self.ring_mass * r.velocity.norm_squared()
            + 0.5 * self.ring_diametral_inertia * (r.tilt_rate[0].powi(2) + r.tilt_rate[1].powi(2))
            + 0.5 * self.cage_mass * cage.velocity.norm_squared()
            + 0.5
                * (self.cage_axial_inertia * w.x * w.x
                    + self.cage_diametral_inertia * (w.y * w.y + w.z * w.z));
        let (force, _) = self.applied_loads(t);
        Energy {
            kinetic,
            elastic,
            load_work: force.dot(&r.position),
        }
    }

    /// `(approach, K)` of every ball/race contact, inner then outer for each ball in turn.
    /// `K` depends on the contact angle, so `Q = K delta^1.5` is the gradient of
    /// `(2/5) K delta^2.5` only at a fixed angle: when the angle moves, the contacts do the
    /// work `(2/5) delta^2.5 dK` that an energy balance must count.
    pub fn race_contacts(&self, state: &State) -> Vec<(f64, f64)> {
        let inner = self.inner_race_motion(state);
        let outer = self.outer_race_motion();
        let d = self.contact.ball_diameter;
        state
            .balls
            .iter()
            .flat_map(|b| {
                [
                    ball_race::approach_and_stiffness(&b.position, &inner, &self.inner_groove, d),
                    ball_race::approach_and_stiffness(&b.position, &outer, &self.outer_groove, d),
                ]
            })
            .collect()
    }
}

/// Contact outputs of one ball at the last evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct BallContacts {
    pub inner: ContactOutput,
    pub outer: ContactOutput,
    pub pocket: PocketOutput,
}

/// The guide land at speed: its radius and the two axial stretches beside the groove, in the
/// race frame (the ring centred on x = 0).
fn guide_land(model: &Model, geometry: &OperatingGeometry) -> Land {
    let land = model.guide_land();
    let shift = if land.inner {
        geometry.inner_land_shift_m
    } else {
        geometry.outer_land_shift_m
    };
    Land {
        radius: 0.5 * land.diameter + shift,
        stretches: land.stretches,
        inner: land.inner,
    }
}

/// The system the integrator advances; holds the scratch state and the last contact outputs.
pub struct Equations<'a> {
    pub params: &'a Params,
    scratch: State,
    pub contacts: Vec<BallContacts>,
    pub land: LandOutput,
    /// What each ball's last pocket query learnt, to skip searches that cannot find a wall.
    pocket_memory: Vec<WallMemory>,
}

impl<'a> Equations<'a> {
    pub fn new(params: &'a Params, template: &State) -> Self {
        Self {
            params,
            scratch: template.clone(),
            contacts: vec![BallContacts::default(); params.ball_count],
            land: LandOutput::default(),
            pocket_memory: vec![WallMemory::default(); params.ball_count],
        }
    }

    /// The state of the last evaluation.
    pub fn state(&self) -> &State {
        &self.scratch
    }
}

impl super::integrator::OdeSystem for Equations<'_> {
    type Error = RhsError;

    fn dimension(&self) -> usize {
        super::state::dimension(self.params.ball_count)
    }

    fn derivative(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let p = self.params;
        self.scratch.unpack(t, y);
        let state = &self.scratch;

        // 1. kinematics
        let inner = p.inner_race_motion(state);
        let outer = p.outer_race_motion();
        let cage = p.cage_pose(state);
        let (mut ring_force, mut ring_moment) = p.applied_loads(t);
        let (mut cage_force, mut cage_moment) = (Vector3::zeros(), Vector3::zeros());

        for (j, ball) in state.balls.iter().enumerate() {
            let pos = &ball.position;
            if !(pos.x.is_finite() && pos.y.is_finite() && pos.z.is_finite()) {
                return Err(RhsError::NotFinite {
                    ball: j,
                    time: t,
                    x: pos.x,
                    y: pos.y,
                    z: pos.z,
                });
            }
            let motion = BallMotion {
                position: ball.position,
                velocity: ball.velocity,
                angular_velocity: ball.angular_velocity,
            };
            // 2. contacts
            let ci = ball_race::contact(&motion, &inner, &p.inner_groove, &p.contact)
                .unwrap_or_default();
            let co = ball_race::contact(&motion, &outer, &p.outer_groove, &p.contact)
                .unwrap_or_default();
            for (c, race) in [(&ci, "inner"), (&co, "outer")] {
                if c.approach > p.approach_limit {
                    return Err(RhsError::BallLeftGroove {
                        ball: j,
                        time: t,
                        race,
                        approach_m: c.approach,
                        limit_m: p.approach_limit,
                        x: pos.x,
                        y: pos.y,
                        z: pos.z,
                    });
                }
            }
            let pocket = ball_pocket::contact_remembering(
                &motion,
                &cage,
                &p.pocket_frames[j],
                &p.pocket_queries[j],
                &mut self.pocket_memory[j],
                &p.pocket,
            );
            let (f_ring, m_ring) = ci.reaction_on_race(&ball.position, &inner.centre);
            ring_force += f_ring;
            ring_moment += m_ring;
            cage_force += pocket.force_on_cage;
            cage_moment += pocket.moment_on_cage;

            // 3. accelerations
            let force = ci.force_on_ball + co.force_on_ball + pocket.force_on_ball;
            let moment = ci.moment_on_ball + co.moment_on_ball + pocket.moment_on_ball;
            let d = &mut dy[j * BALL_LEN..(j + 1) * BALL_LEN];
            d[0..3].copy_from_slice(ball.velocity.as_slice());
            d[3..6].copy_from_slice((force / p.ball_mass).as_slice());
            d[6..10].copy_from_slice(&quaternion_rate(&ball.orientation, &ball.angular_velocity));
            d[10..13].copy_from_slice((moment / p.ball_inertia).as_slice());
            self.contacts[j] = BallContacts {
                inner: ci,
                outer: co,
                pocket,
            };
        }

        // 2. the cage on its land
        let race = p.guide_race_pose(state);
        let land = cage_land::contact(&cage, &race, &p.guide_faces, &p.land, &p.land_settings);
        cage_force += land.force_on_cage;
        cage_moment += land.moment_on_cage;
        if p.land.inner {
            ring_force += land.force_on_race;
            ring_moment += land.moment_on_race;
        }
        self.land = land;

        // 3. wear rates: each body of each contact with its own K/H.
        let w = &p.wear;
        let z = p.ball_count;
        let d = &mut dy[wear_offset(z)..];
        let (mut inner_race, mut outer_race) = (0.0, 0.0);
        for (j, c) in self.contacts.iter().enumerate() {
            let (si, so) = (
                w.ball_race
                    .severity(c.inner.load, c.inner.pressure_slip_integral),
                w.ball_race
                    .severity(c.outer.load, c.outer.pressure_slip_integral),
            );
            let sp = w
                .ball_pocket
                .severity(c.pocket.load, c.pocket.pressure_slip_integral);
            d[j] = w.ball.coefficient_over_hardness * (si + so + sp);
            inner_race += w.inner_race.coefficient_over_hardness * si;
            outer_race += w.outer_race.coefficient_over_hardness * so;
            d[z + 2 + j] = w.cage.coefficient_over_hardness * sp;
        }
        let land_severity = w.cage_land.severity(land.load, land.pressure_slip_integral);
        if p.land.inner {
            inner_race += w.inner_race.coefficient_over_hardness * land_severity;
        } else {
            outer_race += w.outer_race.coefficient_over_hardness * land_severity;
        }
        d[z] = inner_race;
        d[z + 1] = outer_race;
        d[2 * z + 2] = w.cage.coefficient_over_hardness * land_severity;

        let r = &state.inner_ring;
        let d = &mut dy[p.ball_count * BALL_LEN..];
        d[0..3].copy_from_slice(r.velocity.as_slice());
        d[3..6].copy_from_slice((ring_force / p.ring_mass).as_slice());
        if p.tilt_free {
            let spin = p.operating.shaft_speed * p.ring_polar_inertia;
            d[6] = r.tilt_rate[0];
            d[7] = r.tilt_rate[1];
            d[8] = (ring_moment.y - spin * r.tilt_rate[1]) / p.ring_diametral_inertia;
            d[9] = (ring_moment.z + spin * r.tilt_rate[0]) / p.ring_diametral_inertia;
        } else {
            d[6..10].fill(0.0);
        }

        // 3. the cage: Newton, and Euler in cage axes.
        let c = &state.cage;
        let d = &mut dy[p.ball_count * BALL_LEN + RING_LEN..];
        d[0..3].copy_from_slice(c.velocity.as_slice());
        d[3..6].copy_from_slice((cage_force / p.cage_mass).as_slice());
        d[6..10].copy_from_slice(&quaternion_rate(&c.orientation, &c.angular_velocity));
        let to_cage = cage.rotation.transpose();
        let w_cage = to_cage * c.angular_velocity;
        let inertia = Vector3::new(
            p.cage_axial_inertia,
            p.cage_diametral_inertia,
            p.cage_diametral_inertia,
        );
        let h = inertia.component_mul(&w_cage);
        let w_dot = (to_cage * cage_moment - w_cage.cross(&h)).component_div(&inertia);
        d[10..13].copy_from_slice((cage.rotation * w_dot).as_slice());
        Ok(())
    }
}

/// `q' = (1/2) (0, w) q` for a unit quaternion `q` (body to bearing) and the angular velocity
/// `w` in the bearing frame; `(w, i, j, k)`.
fn quaternion_rate(q: &Quaternion<f64>, w: &Vector3<f64>) -> [f64; 4] {
    let q_dot = Quaternion::from_imag(*w) * q * 0.5;
    [q_dot.w, q_dot.i, q_dot.j, q_dot.k]
}

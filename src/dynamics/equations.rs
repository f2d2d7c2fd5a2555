//! Equations of motion: the right-hand side the integrator calls. [`Equations::derivative`]
//! lists its stages in order, each a function below that says what it reads and writes:
//!
//! 1. **kinematics** `state => ring, cage motions`: the inner ring's pose and velocity (its
//!    spin prescribed at the shaft speed), the outer ring's (fixed or turning), the cage's pose;
//! 2. **ball/race contacts** `balls, races => contacts[j].inner, .outer`
//!    ([`crate::interfaces::ball_race`]);
//! 3. **pocket contacts** `balls, cage => contacts[j].pocket`
//!    ([`crate::interfaces::ball_pocket`]);
//! 4. **land contact** `cage, guiding race => land` ([`crate::interfaces::cage_land`]);
//! 5. **wear rates** `contacts, land => d(worn volumes)/dt` ([`crate::contact::wear_law`]);
//! 6. **accelerations** `forces => dy/dt`: Newton's law for ball, ring and cage translations;
//!    Euler's equations for the rotations. A ball's inertia is isotropic, so its Euler equation
//!    is `J dw/dt = M` in the bearing frame: the gyroscopic moment of the orbiting, spinning
//!    ball is not added; it is the part of the contact moments that turns `w` with the orbit.
//!    The cage is axisymmetric, `I = diag(I_a, I_d, I_d)` in its frame:
//!    `I dw_c/dt + w_c x (I w_c) = M_c` in cage axes.
//!    The inner ring spins at the prescribed `Omega` and tilts by small angles `(t_y, t_z)`:
//!    `I_d t_y'' = M_y - I_p Omega t_z'`, `I_d t_z'' = M_z + I_p Omega t_y'` (the linearised
//!    Euler equations of a spinning axisymmetric rotor).
//!
//! For the fast path's linearly implicit integrator, [`Equations`] also gives the Jacobian of
//! the stiff part (`jacobian_structure`, `jacobian`): each ball's race contacts over its
//! centre, velocity and angular velocity, bordered by the inner ring, and the cage's land
//! contact over the cage's, by forward differences, the cage's block carried along its whirl
//! while it is kept (`carry_jacobian`); and it can hold the balls' centres in cylindrical
//! coordinates and their spins in their orbits' frames ([`Equations::in_coordinates`],
//! [`BallCoordinates`]).
//!
//! The derivative is written through [`super::state::Layout`] and the body/ring packers, never
//! by raw offsets. The last evaluation's contact outputs stay in [`Equations::contacts`],
//! [`Equations::land`] and [`Equations::land_faces`] for the sinks (after a failed evaluation,
//! which ends the run, they hold the balls before the failing one and the evaluation before's
//! land).

use super::contact_tasks::{ContactTasks, Helper};
use super::integrator::{Jacobian, JacobianStructure};
use super::state::{
    self, Ball, BallCoordinates, Cage, InnerRing, Layout, State, Wear, put_body, put_ring,
};
use crate::contact::wear_law::{Law, Wearing};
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
use crate::operating::OperatingGeometry;
use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use rayon::prelude::*;
use std::sync::Arc;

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
    /// Each pocket's contact query; pockets of equal meshes share one (at the start of a run
    /// every pocket is the same mesh).
    pub pocket_queries: Vec<Arc<PocketQuery>>,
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
        let w = &model.wearing;
        Self {
            ball_race: model.ball_race.wear,
            ball_pocket: model.ball_pocket.wear,
            cage_land: model.cage_land.wear,
            ball: w.ball,
            inner_race: w.inner_race,
            outer_race: w.outer_race,
            cage: w.cage,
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
        let d = model.balls.diameter;
        let dm = model.grooves.pitch_diameter;
        let e_star = &model.contact_moduli;
        let inner_groove = Groove::new(
            true,
            geometry.inner_groove_centre(model),
            model.grooves.inner_curvature_factor,
            d,
            dm,
            e_star.inner_race,
        )?;
        let outer_groove = Groove::new(
            false,
            geometry.outer_groove_centre(model),
            model.grooves.outer_curvature_factor,
            d,
            dm,
            e_star.outer_race,
        )?;
        let contact = ContactSettings {
            ball_diameter: d,
            ball_mass: model.balls.mass,
            damping_ratio: model.ball_race.damping_ratio,
            traction: model.ball_race.traction,
            quadrature: crate::contact::quadrature::EllipseQuadrature::new(
                model.ball_race.quadrature_points[0],
                model.ball_race.quadrature_points[1],
            ),
        };
        let c = &model.cage;
        let pocket = PocketSettings::new(
            c.pocket_shape,
            d,
            c.pocket_clearance,
            e_star.cage,
            model.ball_pocket.damping_ratio,
            model.ball_pocket.friction_coefficient,
            model.balls.mass,
        )?;
        let meshes = &surfaces.pocket_meshes;
        let first = crate::geometry::mesh::first_equal(meshes);
        let distinct: Vec<usize> = (0..meshes.len()).filter(|&j| first[j] == j).collect();
        let built = distinct
            .par_iter()
            .map(|&j| {
                PocketQuery::new(&meshes[j], surfaces.pocket_axis)
                    .map(|q| Arc::new(q.with_normal(model.pocket_contact_normal)))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let pocket_queries = first
            .iter()
            .map(|k| Arc::clone(&built[distinct.binary_search(k).expect("a first is distinct")]))
            .collect();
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
        let cage_mass = model.cage_body.mass;
        let land_settings = LandSettings {
            foundation_modulus: winkler::foundation_modulus(
                c.material.elastic_modulus_pa,
                c.material.poisson_ratio,
                0.5 * (c.outside_diameter - c.inside_diameter),
            ),
            friction_coefficient: model.cage_land.friction_coefficient,
            damping_ratio: model.cage_land.damping_ratio,
            cage_mass,
        };
        let ring = &model.inner_ring_body;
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
            ring_mass: ring.mass,
            ring_diametral_inertia: ring.diametral_inertia,
            ring_polar_inertia: ring.polar_inertia,
            tilt_free: op.inner_race_tilt == crate::scenario::Tilt::Free,
            cage_mass,
            cage_axial_inertia: model.cage_body.axial_inertia,
            cage_diametral_inertia: model.cage_body.diametral_inertia,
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

    /// The cage's contacts at `state`: every pocket's contact (into `pockets`) and the land's,
    /// with its touching faces `(face, pressure Pa, sliding m/s)` (into `land_faces`, cleared
    /// first), as the right-hand side's stages 3 and 4 find them ([`pocket_contact`],
    /// [`land_contact`]). `memory`, one per ball, is what the last call's pocket queries
    /// learnt (the results do not depend on it, [`WallMemory`]).
    pub fn cage_contacts(
        &self,
        state: &State,
        memory: &mut [WallMemory],
        pockets: &mut [PocketOutput],
        land_faces: &mut Vec<(u32, f64, f64)>,
    ) -> LandOutput {
        let cage = self.cage_pose(state);
        for (j, ball) in state.balls.iter().enumerate() {
            pockets[j] = pocket_contact(self, j, ball, &cage, &mut memory[j]);
        }
        land_faces.clear();
        land_contact(self, &cage, &self.guide_race_pose(state), |i, p, v| {
            land_faces.push((i as u32, p, v))
        })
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
        self.inner_ring_motion(&state.inner_ring)
    }

    /// The inner ring's motion from its own state.
    fn inner_ring_motion(&self, r: &InnerRing) -> RaceMotion {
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

    /// Applied force and moment on the inner ring at time `t`
    /// ([`OperatingPoint::applied_loads`]).
    pub fn applied_loads(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        self.operating.applied_loads(t)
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
    /// The land's touching faces `(face, pressure Pa, sliding speed m/s)` (for wear maps).
    pub land_faces: Vec<(u32, f64, f64)>,
    /// The contacts' tasks (each ball's pocket query's memory with them), and their helper
    /// thread when the loop runs alone ([`Equations::with_helper`]).
    tasks: Arc<ContactTasks>,
    helper: Option<Helper>,
    /// The worn-volume rates of the last evaluation, m^3/s.
    wear_rates: Wear,
    /// How the flat vector holds the balls' centres.
    coordinates: BallCoordinates,
    /// The azimuth of the cage's centre about the guiding race's at which `W`'s cage block
    /// was formed or last carried ([`OdeSystem::carry_jacobian`]).
    cage_block_azimuth: f64,
}

impl<'a> Equations<'a> {
    /// The system with the balls in Cartesian coordinates.
    pub fn new(params: &'a Params, template: &State) -> Self {
        Self::in_coordinates(params, template, BallCoordinates::Cartesian)
    }

    /// The system with the balls' centres in `coordinates` in the flat vector.
    pub fn in_coordinates(
        params: &'a Params,
        template: &State,
        coordinates: BallCoordinates,
    ) -> Self {
        Self {
            coordinates,
            params,
            scratch: template.clone(),
            contacts: vec![BallContacts::default(); params.ball_count],
            land: LandOutput::default(),
            land_faces: Vec::new(),
            tasks: Arc::new(ContactTasks::new(params.ball_count)),
            helper: None,
            wear_rates: Wear::zero(params.ball_count),
            cage_block_azimuth: 0.0,
        }
    }

    /// The contacts' tasks, for a helper thread to serve ([`Helper::spawn`]).
    pub(super) fn tasks(&self) -> Arc<ContactTasks> {
        Arc::clone(&self.tasks)
    }

    /// The system sharing its contacts with `helper` (serving [`Equations::tasks`]); each
    /// result the same bits as on one thread.
    pub(super) fn with_helper(mut self, helper: Helper) -> Self {
        self.helper = Some(helper);
        self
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
        self.derivative_alongside(t, y, dy, &mut || {})
    }

    /// The stages in order; each reads only what the ones before it wrote. `alongside` runs
    /// while the helper thread takes its share of the contacts.
    fn derivative_alongside(
        &mut self,
        t: f64,
        y: &[f64],
        dy: &mut [f64],
        alongside: &mut dyn FnMut(),
    ) -> Result<(), RhsError> {
        let p = self.params;
        self.scratch.unpack_in(self.coordinates, t, y);
        let state = &self.scratch;
        let layout = Layout::new(p.ball_count);

        let motions = kinematics(p, state);
        self.land = self.tasks.evaluate(
            p,
            state,
            &motions,
            self.helper.as_ref(),
            &mut self.contacts,
            &mut self.land_faces,
            alongside,
        )?;
        wear_rates(p, &self.contacts, &self.land, &mut self.wear_rates);

        for (j, (ball, contacts)) in state.balls.iter().zip(&self.contacts).enumerate() {
            let chunk = layout.ball(j);
            ball_acceleration(p, ball, contacts, &mut dy[chunk.clone()]);
            if self.coordinates == BallCoordinates::Cylindrical {
                to_cylindrical_rates(&y[chunk.clone()], &mut dy[chunk]);
            }
        }
        ring_acceleration(
            p,
            state,
            &motions.inner,
            &self.contacts,
            &self.land,
            &mut dy[layout.ring()],
        );
        cage_acceleration(
            p,
            &state.cage,
            &motions.cage,
            &self.contacts,
            &self.land,
            &mut dy[layout.cage()],
        );
        self.wear_rates.pack(&mut dy[layout.wear()]);
        Ok(())
    }

    /// Each ball's own block (its centre, velocity and angular velocity,
    /// [`BALL_STIFF_COMPONENTS`]: the stiffness of its race contacts), bordered by the inner
    /// ring's translation (and tilt when free), which every ball's inner contact couples to;
    /// and, last, the cage's block over the same components of its chunk: the stiffness of its
    /// land contact, on which the cage rings at about 7.5 kHz (`tests/jacobian.rs`; its
    /// coupling to the ring through the land is left out of `W`, which a W-method allows).
    fn jacobian_structure(&self) -> JacobianStructure {
        let layout = Layout::new(self.params.ball_count);
        let ring = layout.ring().start;
        let stiff_of = |start: usize| BALL_STIFF_COMPONENTS.iter().map(|c| start + c).collect();
        JacobianStructure {
            blocks: (0..self.params.ball_count)
                .map(|j| stiff_of(layout.ball(j).start))
                .chain(std::iter::once(stiff_of(layout.cage().start)))
                .collect(),
            border: (0..ring_border_len(self.params))
                .map(|c| ring + c)
                .collect(),
        }
    }

    /// The race contacts' part of `df/dy` by forward differences, ball by ball
    /// ([`ball_jacobian`]), and the land contact's part of the cage's rows
    /// ([`cage_land_jacobian`]): the tasks of [`super::contact_tasks`] again, shared with the
    /// helper when there is one. The pocket contacts, far softer, stay explicit.
    fn jacobian(&mut self, t: f64, y: &[f64], w: &mut Jacobian) -> Result<(), RhsError> {
        let p = self.params;
        self.scratch.unpack_in(self.coordinates, t, y);
        let motions = kinematics(p, &self.scratch);
        let layout = Layout::new(p.ball_count);
        let stiff: Vec<[f64; 9]> = (0..p.ball_count)
            .map(|j| {
                let chunk = &y[layout.ball(j)];
                std::array::from_fn(|c| chunk[BALL_STIFF_COMPONENTS[c]])
            })
            .collect();
        self.tasks.jacobian(
            p,
            self.coordinates,
            &self.scratch,
            &motions,
            &stiff,
            self.helper.as_ref(),
            w,
        );
        self.cage_block_azimuth = cage_azimuth(p, y);
        Ok(())
    }

    /// The cage's block turned with the cage's centre about the guiding race's: its land
    /// contact, all `W` holds of the cage, acts at the azimuth of that centre's offset (the
    /// cage presses on its land where its whirl has carried it), on a land symmetric about the
    /// bearing axis, so `df/dy` there is the one at the earlier azimuth turned by the angle
    /// between (`T B T^T`, `T` the turn about `e_x` of each of the block's three vectors).
    /// The cage whirls at about 2.3 times its speed (6.7e3 rad/s at the reference operating
    /// point): 1.05 rad over the 12 steps `W` is kept. The balls' own blocks need no carrying:
    /// their components are in their orbits' frames ([`BallCoordinates::Cylindrical`]). Their
    /// couplings to the inner ring, in the ring's bearing-frame components, do turn with each
    /// ball's orbit (0.4 rad over the 12 steps) and are not carried: the ring's own block, the
    /// sum over every ball, does not turn, and what carrying the couplings would gain is not
    /// measured.
    fn carry_jacobian(&mut self, y: &[f64], w: &mut Jacobian) {
        let azimuth = cage_azimuth(self.params, y);
        let turn = azimuth - self.cage_block_azimuth;
        if turn != 0.0 {
            turn_block_about_axis(w.block(self.params.ball_count), turn);
            self.cage_block_azimuth = azimuth;
        }
    }
}

/// The azimuth about `e_x` of the cage's centre's offset from the guiding race's centre (the
/// inner ring's, when the cage rides on the inner land; the bearing axis otherwise).
fn cage_azimuth(p: &Params, y: &[f64]) -> f64 {
    let layout = Layout::new(p.ball_count);
    let cage = &y[layout.cage()][state::body::POSITION];
    let (dy, dz) = if p.land.inner {
        let ring = &y[layout.ring()][state::ring::POSITION];
        (cage[1] - ring[1], cage[2] - ring[2])
    } else {
        (cage[1], cage[2])
    };
    dz.atan2(dy)
}

/// `T B T^T` in place for a row-major 9 x 9 block `B` over three 3-vectors (a body's
/// position, velocity and angular velocity, [`BALL_STIFF_COMPONENTS`]), `T` the turn by
/// `angle` about `e_x` of each.
fn turn_block_about_axis(block: &mut [f64], angle: f64) {
    const M: usize = 9;
    let (s, c) = angle.sin_cos();
    let mut turn = |p: usize, q: usize| {
        let (a, b) = (block[p], block[q]);
        block[p] = c * a - s * b;
        block[q] = s * a + c * b;
    };
    // Each vector's (y, z) pair in every column (`T B`), then in every row (`(T B) T^T`).
    let pairs = || (0..3).flat_map(|v| (0..M).map(move |other| (3 * v + 1, 3 * v + 2, other)));
    for (y, z, column) in pairs() {
        turn(y * M + column, z * M + column);
    }
    for (y, z, row) in pairs() {
        turn(row * M + y, row * M + z);
    }
}

/// A ball's components in its chunk whose Jacobian block the linearly implicit integrator
/// uses: centre, velocity, angular velocity (its orientation does not enter any force).
const BALL_STIFF_COMPONENTS: [usize; 9] = [0, 1, 2, 3, 4, 5, 10, 11, 12];
const _: () = assert!(BALL_STIFF_COMPONENTS[6] == super::state::body::ANGULAR_VELOCITY.start);

/// The ring's components in the border: position and velocity, and tilt and tilt rate when
/// the tilt is free (its first `ring_border_len` numbers, in `ring::` order).
fn ring_border_len(p: &Params) -> usize {
    if p.tilt_free { 10 } else { 6 }
}

/// Forward-difference steps: 0.1 nm (of a centre, or its azimuth times the radius), 10 um/s
/// (of a velocity, or an angular velocity times the ball's radius or the orbit's), 1e-8 rad
/// of tilt; far below the contacts' scales (a micrometre approach, the traction's 0.1 m/s
/// slip), far above round-off.
const POSITION_STEP: f64 = 1e-10;
const VELOCITY_STEP: f64 = 1e-5;
const TILT_STEP: f64 = 1e-8;

/// The difference step of each of a ball's stiff components `g` in `coordinates`.
fn stiff_steps(p: &Params, coordinates: BallCoordinates, g: &[f64; 9]) -> [f64; 9] {
    let spin = VELOCITY_STEP / (0.5 * p.contact.ball_diameter);
    let (v, w) = (VELOCITY_STEP, POSITION_STEP);
    match coordinates {
        BallCoordinates::Cartesian => [w, w, w, v, v, v, spin, spin, spin],
        BallCoordinates::Cylindrical => [w, w, w / g[1], v, v, v / g[1], spin, spin, spin],
    }
}

/// A ball's motion from its stiff components `g` in `coordinates`.
fn stiff_motion(coordinates: BallCoordinates, g: &[f64; 9]) -> BallMotion {
    let (position, velocity, angular_velocity) = match coordinates {
        BallCoordinates::Cartesian => (
            Vector3::new(g[0], g[1], g[2]),
            Vector3::new(g[3], g[4], g[5]),
            Vector3::new(g[6], g[7], g[8]),
        ),
        BallCoordinates::Cylindrical => {
            state::from_cylindrical([g[0], g[1], g[2]], [g[3], g[4], g[5]], [g[6], g[7], g[8]])
        }
    };
    BallMotion {
        position,
        velocity,
        angular_velocity,
    }
}

/// `dg/dt` of a ball's stiff components under `force` and `moment` on it.
fn stiff_rates(
    p: &Params,
    coordinates: BallCoordinates,
    g: &[f64; 9],
    force: &Vector3<f64>,
    moment: &Vector3<f64>,
) -> [f64; 9] {
    let a = force / p.ball_mass;
    let alpha = moment / p.ball_inertia;
    let (acc, spin) = match coordinates {
        BallCoordinates::Cartesian => ([a.x, a.y, a.z], [alpha.x, alpha.y, alpha.z]),
        BallCoordinates::Cylindrical => state::cylindrical_rates(
            [g[0], g[1], g[2]],
            [g[3], g[4], g[5]],
            [g[6], g[7], g[8]],
            &a,
            &alpha,
        ),
    };
    [
        g[3], g[4], g[5], acc[0], acc[1], acc[2], spin[0], spin[1], spin[2],
    ]
}

/// The ball's race contacts at `motion`: on it from the inner race and the outer.
fn race_contacts_of(
    p: &Params,
    motion: &BallMotion,
    inner: &RaceMotion,
    outer: &RaceMotion,
) -> (ContactOutput, ContactOutput) {
    (
        ball_race::contact(motion, inner, &p.inner_groove, &p.contact).unwrap_or_default(),
        ball_race::contact(motion, outer, &p.outer_groove, &p.contact).unwrap_or_default(),
    )
}

/// What a ball's inner contact does to the ring's accelerations, in the border's rows:
/// `(0, F / m, [0, 0, M_y / I_d, M_z / I_d])` (the tilt rows when the tilt is free).
fn ring_rates(p: &Params, c: &ContactOutput, ball: &Vector3<f64>, ring: &RaceMotion) -> [f64; 10] {
    let (f, m) = c.reaction_on_race(ball, &ring.centre);
    let mut rates = [0.0; 10];
    for r in 0..3 {
        rates[3 + r] = f[r] / p.ring_mass;
    }
    if p.tilt_free {
        rates[8] = m.y / p.ring_diametral_inertia;
        rates[9] = m.z / p.ring_diametral_inertia;
    }
    rates
}

/// One ball's part of `W` (the race contacts' forward differences), a task of
/// [`super::contact_tasks`]: its block `B_j` (its rows and columns, [`BALL_STIFF_COMPONENTS`]),
/// `D_j` (the ring's rows over its columns), `C_j` (its rows over the ring's columns) and its
/// terms of the ring's own `R` (summed over the balls in their order by [`assemble`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct BallJacobian {
    block: [f64; 81],
    /// Row-major, `ring_border_len` rows of 9.
    border_block: [f64; 90],
    /// Row-major, 9 rows of `ring_border_len`.
    block_border: [f64; 90],
    ring: [[f64; 10]; 10],
}

impl Default for BallJacobian {
    fn default() -> Self {
        Self {
            block: [0.0; 81],
            border_block: [0.0; 90],
            block_border: [0.0; 90],
            ring: [[0.0; 10]; 10],
        }
    }
}

/// The inner ring's motion moved by a forward-difference step in each of the border's
/// components, with the step: position, velocity, then tilt and tilt rate when free.
pub(super) fn ring_moves(p: &Params, ring: &InnerRing) -> Vec<(RaceMotion, f64)> {
    (0..ring_border_len(p))
        .map(|k| {
            let mut ring = ring.clone();
            let step = match k {
                0..3 => {
                    ring.position[k] += POSITION_STEP;
                    POSITION_STEP
                }
                3..6 => {
                    ring.velocity[k - 3] += VELOCITY_STEP;
                    VELOCITY_STEP
                }
                6..8 => {
                    ring.tilt[k - 6] += TILT_STEP;
                    TILT_STEP
                }
                _ => {
                    ring.tilt_rate[k - 8] += TILT_STEP;
                    TILT_STEP
                }
            };
            (p.inner_ring_motion(&ring), step)
        })
        .collect()
}

/// Ball `j`'s part of `W` ([`BallJacobian`]): `g` its stiff components, `ring_moves` the
/// ring's moved motions ([`ring_moves`]). Its block and `D_j` by forward differences of its
/// race contacts in its own components; `C_j` and its `R` terms by those of its inner contact
/// in the ring's.
pub(super) fn ball_jacobian(
    p: &Params,
    coordinates: BallCoordinates,
    g: &[f64; 9],
    ball: &Ball,
    motions: &Motions,
    ring_moves: &[(RaceMotion, f64)],
    out: &mut BallJacobian,
) {
    let m = BALL_STIFF_COMPONENTS.len();
    let rb = ring_border_len(p);
    let (inner, outer) = (&motions.inner, &motions.outer);
    let rates_and_ring = |g: &[f64; 9]| {
        let motion = stiff_motion(coordinates, g);
        let (ci, co) = race_contacts_of(p, &motion, inner, outer);
        let force = ci.force_on_ball + co.force_on_ball;
        let moment = ci.moment_on_ball + co.moment_on_ball;
        (
            stiff_rates(p, coordinates, g, &force, &moment),
            ring_rates(p, &ci, &motion.position, inner),
            (ci, co),
        )
    };
    let (rates0, ring0, (ci0, co)) = rates_and_ring(g);
    let steps = stiff_steps(p, coordinates, g);
    let mut ring_rows = [[0.0; 9]; 10];
    for c in 0..m {
        let mut moved = *g;
        moved[c] += steps[c];
        let (rates, ring, _) = rates_and_ring(&moved);
        for r in 0..m {
            out.block[r * m + c] = (rates[r] - rates0[r]) / steps[c];
        }
        for (row, (a, b)) in ring_rows.iter_mut().zip(ring.iter().zip(ring0)) {
            row[c] = (a - b) / steps[c];
        }
    }
    for (row, values) in ring_rows.iter().take(rb).enumerate() {
        out.border_block[row * m..(row + 1) * m].copy_from_slice(values);
    }
    // The ring's columns, against the ball's undisturbed contacts.
    let motion = ball_motion(ball);
    let rates = |c: &ContactOutput| {
        let force = c.force_on_ball + co.force_on_ball;
        let moment = c.moment_on_ball + co.moment_on_ball;
        stiff_rates(p, coordinates, g, &force, &moment)
    };
    let (before, ring_before) = (rates(&ci0), ring_rates(p, &ci0, &motion.position, inner));
    for (k, (moved, step)) in ring_moves.iter().enumerate() {
        let ci =
            ball_race::contact(&motion, moved, &p.inner_groove, &p.contact).unwrap_or_default();
        let now = rates(&ci);
        for r in 0..m {
            out.block_border[r * rb + k] = (now[r] - before[r]) / step;
        }
        let ring_now = ring_rates(p, &ci, &motion.position, moved);
        for (row, (a, b)) in out.ring.iter_mut().zip(ring_now.iter().zip(ring_before)) {
            row[k] = (a - b) / step;
        }
    }
}

/// `W` from the balls' parts and the cage's block (in the order of the balls): each ball's
/// `B_j`, `D_j`, `C_j`; the ring's `R`, its balls' terms summed in ball order plus the exact
/// `d(position)/dt = velocity`, `d(tilt)/dt = tilt rate` and the gyroscopic terms
/// `-/+ I_p Omega / I_d` of the tilt rates; the cage's block last.
pub(super) fn assemble(
    p: &Params,
    balls: impl Iterator<Item = BallJacobian>,
    cage_block: &[f64; 81],
    w: &mut Jacobian,
) {
    let rb = ring_border_len(p);
    let m = BALL_STIFF_COMPONENTS.len();
    let mut r_matrix = [[0.0; 10]; 10];
    for (j, ball) in balls.enumerate() {
        w.block(j).copy_from_slice(&ball.block);
        w.border_block(j)
            .copy_from_slice(&ball.border_block[..rb * m]);
        w.block_border(j)
            .copy_from_slice(&ball.block_border[..m * rb]);
        for (row, terms) in r_matrix.iter_mut().zip(&ball.ring) {
            for (r, t) in row.iter_mut().zip(terms).take(rb) {
                *r += t;
            }
        }
    }
    for r in 0..3 {
        r_matrix[r][3 + r] = 1.0;
    }
    if p.tilt_free {
        let spin = p.operating.shaft_speed * p.ring_polar_inertia / p.ring_diametral_inertia;
        r_matrix[6][8] = 1.0;
        r_matrix[7][9] = 1.0;
        r_matrix[8][9] -= spin;
        r_matrix[9][8] += spin;
    }
    let r_out = w.border();
    for (row, values) in r_matrix.iter().take(rb).enumerate() {
        r_out[row * rb..(row + 1) * rb].copy_from_slice(&values[..rb]);
    }
    w.block(p.ball_count).copy_from_slice(cage_block);
}

/// The cage's block `B` (9 x 9, over its centre, velocity and angular velocity, the chunk's
/// [`BALL_STIFF_COMPONENTS`]): the rates of those components under the land contact alone,
/// by forward differences ([`cage_rates`]; the exact `d(centre)/dt = velocity` rows come out
/// of the differences), over the faces touching at the cage's pose with their damping
/// ([`cage_land::contact_held`]): a face starting to touch within a difference step would
/// put the jump of its damping pressure into `B` as a stiffness (measured 2e11 1/s^2 at a 2.9
/// N contact, against the law's 4e9 at 144 N), under which the W-method holds the cage's
/// speed while the land's force grows
/// (measured: to 144 N over the 12 steps `W` is kept, the cage's momentum changing by a
/// seventh of the land's impulse, the step's error estimate blind to it). Its orientation,
/// in no block, is held.
pub(super) fn cage_land_jacobian(p: &Params, cage: &Cage, motions: &Motions, block: &mut [f64]) {
    let m = BALL_STIFF_COMPONENTS.len();
    let held = cage_land::held_contact(
        &motions.cage,
        &motions.guide_race,
        &p.guide_faces,
        &p.land,
        &p.land_settings,
    );
    let rates = |g: &[f64; 9]| {
        let pose = Pose {
            centre: Vector3::new(g[0], g[1], g[2]),
            velocity: Vector3::new(g[3], g[4], g[5]),
            angular_velocity: Vector3::new(g[6], g[7], g[8]),
            rotation: motions.cage.rotation,
        };
        let land = cage_land::contact_held(
            &pose,
            &motions.guide_race,
            &p.guide_faces,
            &p.land,
            &p.land_settings,
            &held,
        );
        let (acceleration, angular) =
            cage_rates(p, &pose, &land.force_on_cage, &land.moment_on_cage);
        [
            g[3],
            g[4],
            g[5],
            acceleration.x,
            acceleration.y,
            acceleration.z,
            angular.x,
            angular.y,
            angular.z,
        ]
    };
    let (x, v, w) = (cage.position, cage.velocity, cage.angular_velocity);
    let g: [f64; 9] = [x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z];
    let rates0 = rates(&g);
    let spin = VELOCITY_STEP / p.land.radius;
    let (dx, dv) = (POSITION_STEP, VELOCITY_STEP);
    let steps = [dx, dx, dx, dv, dv, dv, spin, spin, spin];
    for c in 0..m {
        let mut moved = g;
        moved[c] += steps[c];
        let now = rates(&moved);
        for r in 0..m {
            block[r * m + c] = (now[r] - rates0[r]) / steps[c];
        }
    }
}

/// A ball's chunk of the derivative from Cartesian rates to those of the cylindrical
/// coordinates its state `y` is in: the centre's rates are `y`'s velocities, the velocities'
/// the polar accelerations of the Cartesian acceleration and the angular velocity's its
/// orbit's-frame rates ([`state::cylindrical_rates`]).
fn to_cylindrical_rates(y: &[f64], d: &mut [f64]) {
    use super::state::body::{ANGULAR_VELOCITY, POSITION, VELOCITY};
    let a = Vector3::new(d[VELOCITY][0], d[VELOCITY][1], d[VELOCITY][2]);
    let alpha = Vector3::new(
        d[ANGULAR_VELOCITY][0],
        d[ANGULAR_VELOCITY][1],
        d[ANGULAR_VELOCITY][2],
    );
    let (p, v, w): ([f64; 3], [f64; 3], [f64; 3]) = (
        y[POSITION].try_into().unwrap(),
        y[VELOCITY].try_into().unwrap(),
        y[ANGULAR_VELOCITY].try_into().unwrap(),
    );
    let (acceleration, spin) = state::cylindrical_rates(p, v, w, &a, &alpha);
    d[POSITION].copy_from_slice(&v);
    d[VELOCITY].copy_from_slice(&acceleration);
    d[ANGULAR_VELOCITY].copy_from_slice(&spin);
}

/// The motions of the rings and the cage at one instant (stage 1's output).
#[derive(Debug, Clone, Copy)]
pub(super) struct Motions {
    pub(super) inner: RaceMotion,
    pub(super) outer: RaceMotion,
    pub(super) cage: Pose,
    /// The race the cage rides on.
    pub(super) guide_race: Pose,
}

/// Stage 1, kinematics: `state => ring and cage motions`. The inner ring's pose and velocity
/// (its spin prescribed at the shaft speed), the outer ring's (fixed or turning), the cage's
/// pose, and the guiding race's.
fn kinematics(p: &Params, state: &State) -> Motions {
    Motions {
        inner: p.inner_race_motion(state),
        outer: p.outer_race_motion(),
        cage: p.cage_pose(state),
        guide_race: p.guide_race_pose(state),
    }
}

/// Stages 2 and 3 for ball `j` (at time `t`): its race contacts ([`ball_race_contacts`])
/// and its pocket's ([`pocket_contact`], with the ball's query `memory`) into `out`. The
/// balls' contacts and the land's (stage 4) are independent of each other: they are the tasks
/// of [`super::contact_tasks`], shared with a helper thread when the loop runs alone.
pub(super) fn ball_contacts(
    p: &Params,
    t: f64,
    j: usize,
    ball: &Ball,
    motions: &Motions,
    memory: &mut WallMemory,
    out: &mut BallContacts,
) -> Result<(), RhsError> {
    (out.inner, out.outer) = ball_race_contacts(p, t, j, ball, motions)?;
    out.pocket = pocket_contact(p, j, ball, &motions.cage, memory);
    Ok(())
}

/// Stage 2, a ball's race contacts: `ball state, race motions => (inner, outer)`
/// ([`crate::interfaces::ball_race`]). Fails when the ball is not finite or has left its
/// groove (an approach past [`Params::approach_limit`] is no Hertz contact).
fn ball_race_contacts(
    p: &Params,
    t: f64,
    j: usize,
    ball: &Ball,
    motions: &Motions,
) -> Result<(ContactOutput, ContactOutput), RhsError> {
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
    let (ci, co) = race_contacts_of(p, &ball_motion(ball), &motions.inner, &motions.outer);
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
    Ok((ci, co))
}

/// Stage 3, a ball's pocket contact: `ball state, cage pose => its pocket's contact`
/// ([`crate::interfaces::ball_pocket`]); the ball's `memory` lets its query skip a search
/// that cannot find a wall.
fn pocket_contact(
    p: &Params,
    j: usize,
    ball: &Ball,
    cage: &Pose,
    memory: &mut WallMemory,
) -> PocketOutput {
    ball_pocket::contact_remembering(
        &ball_motion(ball),
        cage,
        &p.pocket_frames[j],
        &p.pocket_queries[j],
        memory,
        &p.pocket,
    )
}

/// Stage 4, land contact: `cage pose, guiding race => land forces`
/// ([`crate::interfaces::cage_land`]), handing every touching face to `on_face(face, pressure
/// (Pa), sliding speed (m/s))`; the fast path's Jacobian calls it with moved poses.
pub(super) fn land_contact(
    p: &Params,
    cage: &Pose,
    guide_race: &Pose,
    on_face: impl FnMut(usize, f64, f64),
) -> LandOutput {
    cage_land::contact_by_face(
        cage,
        guide_race,
        &p.guide_faces,
        &p.land,
        &p.land_settings,
        on_face,
    )
}

/// Stage 5, wear rates: `contacts, land => worn-volume rates` (m^3/s), each body of each
/// contact with its own `K/H` ([`crate::contact::wear_law`]). The races wear at their grooves and,
/// the guiding one, at its land; the cage at its pockets and its guiding surface.
fn wear_rates(p: &Params, contacts: &[BallContacts], land: &LandOutput, rates: &mut Wear) {
    let w = &p.wear;
    let (mut inner_race, mut outer_race) = (0.0, 0.0);
    for (j, c) in contacts.iter().enumerate() {
        let (si, so) = (
            w.ball_race
                .severity(c.inner.load, c.inner.pressure_slip_integral),
            w.ball_race
                .severity(c.outer.load, c.outer.pressure_slip_integral),
        );
        let sp = w
            .ball_pocket
            .severity(c.pocket.load, c.pocket.pressure_slip_integral);
        rates.balls[j] = w.ball.coefficient_over_hardness * (si + so + sp);
        inner_race += w.inner_race.coefficient_over_hardness * si;
        outer_race += w.outer_race.coefficient_over_hardness * so;
        rates.pockets[j] = w.cage.coefficient_over_hardness * sp;
    }
    let land_severity = w.cage_land.severity(land.load, land.pressure_slip_integral);
    if p.land.inner {
        inner_race += w.inner_race.coefficient_over_hardness * land_severity;
    } else {
        outer_race += w.outer_race.coefficient_over_hardness * land_severity;
    }
    rates.inner_race = inner_race;
    rates.outer_race = outer_race;
    rates.cage_land = w.cage.coefficient_over_hardness * land_severity;
}

/// Stage 6a, a ball's accelerations: `its contacts => d(ball)/dt` (its chunk of the
/// derivative). Newton for the centre; `J dw/dt = M` for the rotation, the inertia being
/// isotropic (the gyroscopic moment is part of the contact moments, see the module doc).
fn ball_acceleration(p: &Params, ball: &Ball, c: &BallContacts, d: &mut [f64]) {
    let force = c.inner.force_on_ball + c.outer.force_on_ball + c.pocket.force_on_ball;
    let moment = c.inner.moment_on_ball + c.outer.moment_on_ball + c.pocket.moment_on_ball;
    put_body(
        d,
        &ball.velocity,
        &(force / p.ball_mass),
        &quaternion_rate(&ball.orientation, &ball.angular_velocity),
        &(moment / p.ball_inertia),
    );
}

/// Stage 6b, the inner ring's accelerations: `applied loads, inner contacts, land => d(ring)/dt`
/// (its chunk). Newton for the translation; for a free tilt, the linearised Euler equations of
/// the spinning rotor, `I_d t_y'' = M_y - I_p Omega t_z'`, `I_d t_z'' = M_z + I_p Omega t_y'`.
fn ring_acceleration(
    p: &Params,
    state: &State,
    inner: &RaceMotion,
    contacts: &[BallContacts],
    land: &LandOutput,
    d: &mut [f64],
) {
    let (mut force, mut moment) = p.applied_loads(state.time);
    for (ball, c) in state.balls.iter().zip(contacts) {
        let (f, m) = c.inner.reaction_on_race(&ball.position, &inner.centre);
        force += f;
        moment += m;
    }
    if p.land.inner {
        force += land.force_on_race;
        moment += land.moment_on_race;
    }
    let r = &state.inner_ring;
    let (tilt_rate, tilt_acceleration) = if p.tilt_free {
        let spin = p.operating.shaft_speed * p.ring_polar_inertia;
        (
            r.tilt_rate,
            [
                (moment.y - spin * r.tilt_rate[1]) / p.ring_diametral_inertia,
                (moment.z + spin * r.tilt_rate[0]) / p.ring_diametral_inertia,
            ],
        )
    } else {
        ([0.0; 2], [0.0; 2])
    };
    put_ring(
        d,
        &r.velocity,
        &(force / p.ring_mass),
        &tilt_rate,
        &tilt_acceleration,
    );
}

/// Stage 6c, the cage's accelerations: `pocket and land forces => d(cage)/dt` (its chunk).
/// Newton for the centre; Euler in cage axes for the axisymmetric cage,
/// `I dw_c/dt + w_c x (I w_c) = M_c`, `I = diag(I_a, I_d, I_d)`.
fn cage_acceleration(
    p: &Params,
    c: &Cage,
    pose: &Pose,
    contacts: &[BallContacts],
    land: &LandOutput,
    d: &mut [f64],
) {
    let (mut force, mut moment) = (Vector3::zeros(), Vector3::zeros());
    for contact in contacts {
        force += contact.pocket.force_on_cage;
        moment += contact.pocket.moment_on_cage;
    }
    force += land.force_on_cage;
    moment += land.moment_on_cage;
    let (acceleration, angular) = cage_rates(p, pose, &force, &moment);
    put_body(
        d,
        &c.velocity,
        &acceleration,
        &quaternion_rate(&c.orientation, &c.angular_velocity),
        &angular,
    );
}

/// The cage's acceleration and angular acceleration (bearing frame) under `force` and `moment`
/// (about its centre) at `pose`: Newton, and Euler in cage axes.
fn cage_rates(
    p: &Params,
    pose: &Pose,
    force: &Vector3<f64>,
    moment: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let to_cage = pose.rotation.transpose();
    let w_cage = to_cage * pose.angular_velocity;
    let inertia = Vector3::new(
        p.cage_axial_inertia,
        p.cage_diametral_inertia,
        p.cage_diametral_inertia,
    );
    let h = inertia.component_mul(&w_cage);
    let w_dot = (to_cage * moment - w_cage.cross(&h)).component_div(&inertia);
    (force / p.cage_mass, pose.rotation * w_dot)
}

fn ball_motion(ball: &Ball) -> BallMotion {
    BallMotion {
        position: ball.position,
        velocity: ball.velocity,
        angular_velocity: ball.angular_velocity,
    }
}

/// `q' = (1/2) (0, w) q` for a unit quaternion `q` (body to bearing) and the angular velocity
/// `w` in the bearing frame.
fn quaternion_rate(q: &Quaternion<f64>, w: &Vector3<f64>) -> Quaternion<f64> {
    Quaternion::from_imag(*w) * q * 0.5
}

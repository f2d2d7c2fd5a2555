//! Quasi-static equilibrium of a ball bearing at speed (Jones-Harris model; Harris & Kotzalas,
//! Rolling Bearing Analysis, 5th ed., Advanced Concepts, ch. 3): every ball in equilibrium in
//! its meridian plane under its two Hertz contact loads, centrifugal force and the friction that
//! carries its gyroscopic moment (shared as the race-control hypothesis says), and the inner
//! ring in equilibrium under the applied thrust, radial load and tilting moment (5 degrees of
//! freedom: axial, two radial, two tilts). The radial load may point anywhere in the radial
//! plane and the moment have components about both radial axes: they are the fast loop's
//! loads at time 0 ([`OperatingPoint::applied_loads`]). Both rings may turn: the balls'
//! kinematics take both ring speeds, and each ring grows at its own speed. Geometry is the
//! operating geometry at speed ([`crate::operating`]). The solution is also the start of the
//! dynamics.
//!
//! Frame: bearing axis x; ball `j` at azimuth `psi_j = 2 pi j / Z` from +y,
//! `e_r = (0, cos psi, sin psi)`, `e_theta = e_x x e_r`; the radial load at `phi_0` from +y.
//! The ring's displacement is reported in the load's frame ([`RingResult`]).

pub mod ball;
pub mod kinematics;
pub mod newton;

use crate::contact::hertz::HertzError;
use crate::model::Model;
use crate::model::OperatingPoint;
use crate::operating::{OperatingGeometry, elastic::ElasticError};
use crate::scenario::{RaceControl, Tilt};
use ball::{BallContext, BallState};
use nalgebra::{Rotation3, Vector3};
use serde::Serialize;

#[derive(Debug, thiserror::Error)]
pub enum QuasiStaticError {
    #[error(
        "ball {ball} (azimuth {azimuth_deg:.1} deg): no equilibrium found; force residual {residual_n:.3e} N after {iterations} iterations"
    )]
    Ball {
        ball: usize,
        azimuth_deg: f64,
        residual_n: f64,
        iterations: u32,
    },
    #[error(
        "inner ring: no equilibrium found; relative residual {residual:.3e} after {iterations} iterations (axial {axial_m:.4e} m, radial {radial_m:.4e} m, tilt {tilt_rad:.4e} rad)"
    )]
    Ring {
        residual: f64,
        iterations: u32,
        axial_m: f64,
        radial_m: f64,
        tilt_rad: f64,
    },
    #[error("Hertz contact: {0}")]
    Hertz(#[from] HertzError),
    #[error("operating geometry: {0}")]
    Geometry(#[from] ElasticError),
}

/// One ball of the solution, SI, key suffixes naming the units.
#[derive(Debug, Clone, Serialize)]
pub struct BallResult {
    pub azimuth_deg: f64,
    pub inner_load_n: f64,
    pub outer_load_n: f64,
    pub inner_contact_angle_deg: f64,
    pub outer_contact_angle_deg: f64,
    /// Orbital speed of the ball centre about the bearing axis.
    pub orbital_speed_rad_s: f64,
    /// The ball's rotation speed about its own axis, relative to its orbit.
    pub spin_speed_rad_s: f64,
    /// Angle of the ball's rotation axis from the bearing axis.
    pub attitude_angle_deg: f64,
    /// Spin (along the contact normal) of the ball relative to each race.
    pub inner_spin_rad_s: f64,
    pub outer_spin_rad_s: f64,
    pub inner_max_pressure_pa: f64,
    pub outer_max_pressure_pa: f64,
    pub inner_semi_major_axis_m: f64,
    pub inner_semi_minor_axis_m: f64,
    pub outer_semi_major_axis_m: f64,
    pub outer_semi_minor_axis_m: f64,
    pub centrifugal_force_n: f64,
    pub gyroscopic_moment_n_m: f64,
    /// Ball centre in its meridian plane.
    pub centre_axial_m: f64,
    pub centre_radial_m: f64,
}

/// Inner ring displacement from its position at rest, in the frame of the radial load at time
/// 0: `l = (0, cos phi_0, sin phi_0)` along the load and `k = e_x x l` ahead of it (at
/// `phi_0 = 0`, `l = +y` and `k = +z`).
#[derive(Debug, Clone, Serialize)]
pub struct RingResult {
    pub axial_displacement_m: f64,
    /// Along the radial load, `l`.
    pub radial_displacement_m: f64,
    /// Along `k`.
    pub radial_displacement_perpendicular_m: f64,
    /// About `k`: the tilt in the plane of the radial load.
    pub tilt_rad: f64,
    /// About `l`.
    pub tilt_perpendicular_rad: f64,
    /// Moment the shaft applies to hold the ring aligned (`inner_race_tilt = "fixed"`), about
    /// `k` and `l`, N m; zero when the ring is free to tilt.
    pub holding_moment_n_m: f64,
    pub holding_moment_perpendicular_n_m: f64,
}

impl RingResult {
    /// The ring's generalised displacement `q` and the holding moment `(M_y, M_z)`, both in
    /// the bearing frame, expressed in the frame of a load at `angle` (rad) from +y.
    fn in_load_frame(q: &[f64; RING_DOF], holding: [f64; 2], angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        // Components along l = (c, s) and k = (-s, c) of a (y, z) vector.
        let along = |y: f64, z: f64| y * c + z * s;
        let ahead = |y: f64, z: f64| -y * s + z * c;
        Self {
            axial_displacement_m: q[0],
            radial_displacement_m: along(q[1], q[2]),
            radial_displacement_perpendicular_m: ahead(q[1], q[2]),
            tilt_rad: ahead(q[3], q[4]),
            tilt_perpendicular_rad: along(q[3], q[4]),
            holding_moment_n_m: ahead(holding[0], holding[1]),
            holding_moment_perpendicular_n_m: along(holding[0], holding[1]),
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Solution {
    pub race_control: RaceControl,
    pub balls: Vec<BallResult>,
    pub inner_race: RingResult,
    pub operating_geometry: OperatingGeometry,
    pub iterations: u32,
    /// Largest force (or moment over the pitch radius) residual relative to the load scale.
    pub relative_residual: f64,
    /// Full ball states, for the start of the dynamics.
    #[serde(skip)]
    pub ball_states: Vec<BallState>,
    /// The inner ring's displacement `(dx, dy, dz, theta_y, theta_z)` in the bearing frame
    /// (m, rad; the tilts a rotation vector), for the start of the dynamics.
    #[serde(skip)]
    pub ring_displacement: [f64; RING_DOF],
}

impl Solution {
    /// The balls' mean orbital speed, rad/s: the speed the cage starts the dynamics with.
    pub fn mean_orbital_speed(&self) -> f64 {
        self.ball_states
            .iter()
            .map(|s| s.speeds.orbital)
            .sum::<f64>()
            / self.ball_states.len().max(1) as f64
    }
}

/// Smallest force residual a ball's equilibrium is solved to, N (see `Problem::balls`).
const BALL_FORCE_FLOOR_N: f64 = 1e-8;

/// The inner ring's generalised displacement `q = (dx, dy, dz, theta_y, theta_z)`.
const RING_DOF: usize = 5;

struct Problem<'a> {
    model: &'a Model,
    op: OperatingPoint,
    geometry: OperatingGeometry,
    ctx: BallContext,
    azimuths: Vec<f64>,
    force_scale: f64,
    tolerance: f64,
}

/// Solve the quasi-static equilibrium at operating point `op`.
pub fn solve(model: &Model, op: &OperatingPoint) -> Result<Solution, QuasiStaticError> {
    let geometry = OperatingGeometry::new(model, op, &model.operating_geometry)?;
    let ctx = BallContext {
        ball_diameter: model.balls.diameter,
        ball_mass: model.balls.mass,
        ball_inertia: model.balls.inertia,
        pitch_diameter: model.grooves.pitch_diameter,
        inner_curvature_factor: model.grooves.inner_curvature_factor,
        outer_curvature_factor: model.grooves.outer_curvature_factor,
        inner_e_star: model.contact_moduli.inner_race,
        outer_e_star: model.contact_moduli.outer_race,
        race_control: model.quasi_static.race_control,
        inner_speed: op.shaft_speed,
        outer_speed: op.outer_race_speed,
    };
    let z = model.balls.count;
    let azimuths = (0..z)
        .map(|j| 2.0 * std::f64::consts::PI * j as f64 / z as f64)
        .collect();
    let half_pitch = 0.5 * model.grooves.pitch_diameter;
    // The balls orbit at about the mean of the ring speeds.
    let orbit = 0.5 * (op.shaft_speed + op.outer_race_speed);
    let centrifugal = model.balls.mass * orbit.powi(2) * half_pitch;
    let [my, mz] = op.tilting_moment;
    let force_scale = op
        .thrust_load
        .max(op.radial_load)
        .max(my.hypot(mz) / half_pitch)
        .max(centrifugal)
        .max(1.0);
    let problem = Problem {
        model,
        op: *op,
        geometry,
        ctx,
        azimuths,
        force_scale,
        tolerance: model.quasi_static.relative_force_tolerance,
    };
    problem.solve(model.quasi_static.max_iterations)
}

impl Problem<'_> {
    /// Groove centres of ball `j` in its meridian plane with the inner ring displaced by `q`.
    fn groove_centres(&self, j: usize, q: &[f64]) -> ([f64; 2], [f64; 2]) {
        let psi = self.azimuths[j];
        let (e_r, _) = radial_frame(psi);
        let [xi, ri] = self.geometry.inner_groove_centre(self.model);
        let at_rest = Vector3::new(xi, 0.0, 0.0) + ri * e_r;
        let tilt = Rotation3::from_scaled_axis(Vector3::new(0.0, q[3], q[4]));
        let moved = tilt * at_rest + Vector3::new(q[0], q[1], q[2]);
        (
            [moved.x, moved.dot(&e_r)],
            self.geometry.outer_groove_centre(self.model),
        )
    }

    /// Every ball in equilibrium for ring displacement `q`; `guesses` are warm starts, updated.
    fn balls(
        &self,
        q: &[f64],
        guesses: &mut [[f64; 2]],
    ) -> Result<Vec<BallState>, QuasiStaticError> {
        let mut states = Vec::with_capacity(guesses.len());
        for (j, guess) in guesses.iter_mut().enumerate() {
            let (oi, oo) = self.groove_centres(j, q);
            // The balls converge a thousand times tighter than the ring, so the ring's
            // finite-difference Jacobian sees smooth ball reactions; but not below the floor
            // that rounding of a ball position (~1e-18 m on a 20 mm radius) times the contact
            // stiffness sets, ~1e-9 N.
            let tolerance = (1e-3 * self.tolerance).max(BALL_FORCE_FLOOR_N / self.force_scale);
            let solved = ball::solve(&self.ctx, oi, oo, *guess, self.force_scale, tolerance)?;
            if !solved.converged {
                return Err(QuasiStaticError::Ball {
                    ball: j,
                    azimuth_deg: self.azimuths[j].to_degrees(),
                    residual_n: solved.state.residual[0].hypot(solved.state.residual[1]),
                    iterations: solved.iterations,
                });
            }
            *guess = solved.state.centre;
            states.push(solved.state);
        }
        Ok(states)
    }

    /// Net force and moment (about the origin) on the inner ring: applied loads plus the
    /// reactions of the ball contacts at the contact points. Returns `(F_x, F_y, F_z, M_y, M_z)`.
    fn ring_residual(&self, q: &[f64], states: &[BallState]) -> [f64; RING_DOF] {
        let (applied_force, applied_moment) = self.op.applied_loads(0.0);
        let centre = Vector3::new(q[0], q[1], q[2]);
        let mut force = applied_force;
        let mut moment = applied_moment + centre.cross(&applied_force);
        let half_d = 0.5 * self.ctx.ball_diameter;
        for (j, s) in states.iter().enumerate() {
            let (e_r, _) = radial_frame(self.azimuths[j]);
            let to3 = |v: [f64; 2]| Vector3::new(v[0], 0.0, 0.0) + v[1] * e_r;
            let on_ball = s.inner.force_on_ball();
            let on_ring = -to3(on_ball);
            let point = to3([
                s.centre[0] + half_d * s.inner.normal[0],
                s.centre[1] + half_d * s.inner.normal[1],
            ]);
            force += on_ring;
            moment += point.cross(&on_ring);
        }
        [force.x, force.y, force.z, moment.y, moment.z]
    }

    fn initial_guess(&self) -> [f64; RING_DOF] {
        // Rough static estimates: each ball carries Fa / (Z sin a0) axially; the most loaded
        // carries about 5 Fr / Z radially (Stribeck); deflection from a 1e9 N/m^1.5-class
        // stiffness scaled to this ball size (only the order of magnitude matters).
        let z = self.azimuths.len() as f64;
        let a0 = self.geometry.free_contact_angle_rad.max(0.05);
        let k = 1.0e10 * (self.ctx.ball_diameter / 0.01).sqrt();
        let deflection = |q: f64| 2.0 * (q.max(0.0) / k).powf(2.0 / 3.0);
        let axial = deflection(self.op.thrust_load / (z * a0.sin())) / a0.sin();
        // Without thrust a radial load first takes up half the clearance; with thrust the
        // axial shift has already closed it.
        let take_up = if self.op.thrust_load > 0.0 || self.op.radial_load <= 0.0 {
            0.0
        } else {
            0.5 * self.geometry.diametral_clearance_m.max(0.0)
        };
        let radial = take_up + deflection(5.0 * self.op.radial_load / z);
        let (s, c) = self.op.radial_load_angle.sin_cos();
        [axial.max(1e-9), radial * c, radial * s, 0.0, 0.0]
    }

    fn solve(&self, max_iterations: u32) -> Result<Solution, QuasiStaticError> {
        let mut guesses: Vec<[f64; 2]> = (0..self.azimuths.len())
            .map(|j| {
                let (oi, oo) = self.groove_centres(j, &[0.0; RING_DOF]);
                ball::neutral_position(&self.ctx, oi, oo)
            })
            .collect();
        let lever = 0.5 * self.model.grooves.pitch_diameter;
        let r_scale = [
            self.force_scale,
            self.force_scale,
            self.force_scale,
            self.force_scale * lever,
            self.force_scale * lever,
        ];
        // A fixed ring keeps zero tilt and solves the three force equations only.
        let unknowns = match self.op.inner_race_tilt {
            Tilt::Free => RING_DOF,
            Tilt::Fixed => 3,
        };
        let settings = newton::Settings {
            x_scale: &[1e-6, 1e-6, 1e-6, 1e-5, 1e-5][..unknowns],
            r_scale: &r_scale[..unknowns],
            tolerance: self
                .tolerance
                .max(10.0 * BALL_FORCE_FLOOR_N / self.force_scale),
            max_iterations,
            max_step: 20.0,
            fd_step: 1e-3,
        };
        let full = |x: &[f64]| {
            let mut q = [0.0; RING_DOF];
            q[..x.len()].copy_from_slice(x);
            q
        };
        let outcome = newton::solve(&self.initial_guess()[..unknowns], &settings, |x, r| {
            let q = full(x);
            let states = self.balls(&q, &mut guesses)?;
            r.copy_from_slice(&self.ring_residual(&q, &states)[..unknowns]);
            Ok::<(), QuasiStaticError>(())
        })?;
        let q = full(&outcome.x);
        if !outcome.converged {
            return Err(QuasiStaticError::Ring {
                residual: outcome.residual,
                iterations: outcome.iterations,
                axial_m: q[0],
                radial_m: q[1].hypot(q[2]),
                tilt_rad: q[3].hypot(q[4]),
            });
        }
        let states = self.balls(&q, &mut guesses)?;
        let unbalanced = self.ring_residual(&q, &states);
        let holding = |k: usize| if unknowns > k { 0.0 } else { -unbalanced[k] };
        let balls = states
            .iter()
            .zip(&self.azimuths)
            .map(|(s, psi)| ball_result(s, *psi))
            .collect();
        Ok(Solution {
            race_control: self.ctx.race_control,
            balls,
            inner_race: RingResult::in_load_frame(
                &q,
                [holding(3), holding(4)],
                self.op.radial_load_angle,
            ),
            operating_geometry: self.geometry,
            iterations: outcome.iterations,
            relative_residual: outcome.residual,
            ball_states: states,
            ring_displacement: q,
        })
    }
}

/// `(e_r, e_theta)` at azimuth `psi` from +y about +x.
pub fn radial_frame(psi: f64) -> (Vector3<f64>, Vector3<f64>) {
    let (s, c) = psi.sin_cos();
    (Vector3::new(0.0, c, s), Vector3::new(0.0, -s, c))
}

fn ball_result(s: &BallState, psi: f64) -> BallResult {
    let (qi, qo) = (s.inner.load, s.outer.load);
    BallResult {
        azimuth_deg: psi.to_degrees(),
        inner_load_n: qi,
        outer_load_n: qo,
        inner_contact_angle_deg: s.inner.angle.to_degrees(),
        outer_contact_angle_deg: s.outer.angle.to_degrees(),
        orbital_speed_rad_s: s.speeds.orbital,
        spin_speed_rad_s: s.speeds.rotation.abs(),
        attitude_angle_deg: s.speeds.attitude.to_degrees(),
        inner_spin_rad_s: s.speeds.inner_spin,
        outer_spin_rad_s: s.speeds.outer_spin,
        inner_max_pressure_pa: s.inner.hertz.max_pressure(qi),
        outer_max_pressure_pa: s.outer.hertz.max_pressure(qo),
        inner_semi_major_axis_m: s.inner.hertz.semi_major_axis(qi),
        inner_semi_minor_axis_m: s.inner.hertz.semi_minor_axis(qi),
        outer_semi_major_axis_m: s.outer.hertz.semi_major_axis(qo),
        outer_semi_minor_axis_m: s.outer.hertz.semi_minor_axis(qo),
        centrifugal_force_n: s.centrifugal_force,
        gyroscopic_moment_n_m: s.gyroscopic_moment,
        centre_axial_m: s.centre[0],
        centre_radial_m: s.centre[1],
    }
}

//! The fast loop: the equations of motion of every ball (6 DOF), the inner ring (translation
//! and tilt, spin prescribed) and the cage, integrated in time by an adaptive embedded
//! Runge-Kutta method from the quasi-static equilibrium.
//!
//! A run: [`Params`] (constants) and [`State`] (plain data) -> integrate to each sample time
//! -> sample the contact outputs at that time -> hand the sample to the sinks.

mod contact_tasks;
pub mod equations;
pub mod integrator;
pub mod observe;
pub mod perturbation;
pub mod state;

use crate::geometry::at_speed::{CageSurfaces, RestSurfaces};
use crate::model::{Model, OperatingPoint};
use crate::operating::OperatingGeometry;
use crate::quasi_static::{self, QuasiStaticError};
use contact_tasks::Helper;
pub use equations::{Equations, Params, RhsError};
use integrator::{Integrator, IntegratorError, OdeSystem};
use observe::{BallSample, Sample, Sink, StepEvent};
use serde::Serialize;
pub use state::State;
use state::{BALL_LEN, BallCoordinates, Kind, Layout};

#[derive(Debug, thiserror::Error)]
pub enum DynamicsError {
    #[error("the dynamics need a turning shaft: shaft speed {speed_rpm} rpm")]
    NoShaftSpeed { speed_rpm: f64 },
    #[error("quasi-static start: {0}")]
    Start(#[from] QuasiStaticError),
    #[error("setup: {0}")]
    Setup(#[from] equations::SetupError),
    #[error("operating geometry: {0}")]
    Geometry(#[from] crate::operating::elastic::ElasticError),
    #[error("cage surfaces: {0}")]
    Surfaces(#[from] crate::geometry::at_speed::SurfacesError),
    #[error("integration stopped at t = {time:.6e} s (shaft revolution {revolution:.2}): {reason}")]
    Integration {
        time: f64,
        revolution: f64,
        reason: String,
        state: Box<State>,
    },
}

/// How long to run and how often to sample.
#[derive(Debug, Clone, Copy)]
pub struct RunLength {
    pub revolutions: f64,
    pub transient_revolutions: f64,
    pub samples_per_revolution: u32,
}

/// What a run reports besides its samples.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    pub simulated_time_s: f64,
    pub shaft_revolutions: f64,
    pub transient_revolutions: f64,
    pub integrator: integrator::Stats,
    pub method: integrator::Method,
    /// Samples recorded, each from the derivative the next step starts from (no evaluation of
    /// its own but the run's last, at its end, counted in the integrator's right-hand sides).
    pub samples: u64,
}

impl RunReport {
    /// The report of this run continued by `next`.
    pub fn followed_by(&self, next: &RunReport) -> RunReport {
        let (a, b) = (&self.integrator, &next.integrator);
        RunReport {
            simulated_time_s: self.simulated_time_s + next.simulated_time_s,
            shaft_revolutions: self.shaft_revolutions + next.shaft_revolutions,
            transient_revolutions: self.transient_revolutions,
            integrator: integrator::Stats {
                steps: a.steps + b.steps,
                rejected_steps: a.rejected_steps + b.rejected_steps,
                rhs_evaluations: a.rhs_evaluations + b.rhs_evaluations,
                jacobian_evaluations: a.jacobian_evaluations + b.jacobian_evaluations,
                min_step_s: a.min_step_s.min(b.min_step_s),
                max_step_s: a.max_step_s.max(b.max_step_s),
            },
            method: self.method,
            samples: self.samples + next.samples,
        }
    }
}

/// Everything needed to run the fast loop at one operating point.
pub struct Setup {
    pub params: Params,
    pub operating_geometry: OperatingGeometry,
    pub cage_growth: crate::operating::CageGrowth,
    /// Diametral clearance between the cage's guiding surface and its land at speed, m.
    pub land_clearance: f64,
    /// The cage's pocket and guide surfaces at speed.
    pub surfaces: CageSurfaces,
    pub start: State,
    pub quasi_static: quasi_static::Solution,
}

impl Setup {
    /// The fast loop of `model` at `op`, with the cage as made.
    pub fn new(model: &Model, op: &OperatingPoint) -> Result<Self, DynamicsError> {
        Self::with_surfaces(model, op, &CageSurfaces::as_made(model)?, None)
    }

    /// The fast loop with the cage's pocket and guide surfaces `rest` (as made or worn), the
    /// cage grown to `cage_speed` (rad/s): the speed it ran at in the epoch before, or, for
    /// `None`, the speed it starts with, the quasi-static balls' mean orbital speed.
    pub fn with_surfaces(
        model: &Model,
        op: &OperatingPoint,
        rest: &RestSurfaces,
        cage_speed: Option<f64>,
    ) -> Result<Self, DynamicsError> {
        if op.shaft_speed == 0.0 {
            return Err(DynamicsError::NoShaftSpeed { speed_rpm: 0.0 });
        }
        let options = &model.operating_geometry;
        let geometry = OperatingGeometry::new(model, op, options)?;
        let solution = quasi_static::solve(model, op)?;
        let mut start = State::from_quasi_static(&solution);
        // A replicate's seeded perturbation of the balls' start (none by default).
        perturbation::displace_balls(
            &mut start,
            model.run.ball_start_perturbation_nm * 1e-9,
            model.run.ball_start_perturbation_seed,
        );
        // One cage speed for the surfaces, the growth and the land clearance (`check` prints
        // them at the starting speed).
        let cage_speed = cage_speed.unwrap_or(solution.mean_orbital_speed());
        let surfaces = CageSurfaces::from_rest(model, rest, cage_speed, options)?;
        let params = Params::new(model, op, &geometry, &surfaces)?;
        let cage =
            crate::operating::cage_at_speed(model, &solution.operating_geometry, cage_speed)?;
        // The clearance at speed is the designed cage's; a guide worn (or measured) at rest
        // opens it by what its faces over the land measure beyond the designed guide's.
        let opened = CageSurfaces::guide_opening(model, &rest.guide)?;
        Ok(Self {
            params,
            operating_geometry: geometry,
            cage_growth: cage.growth,
            land_clearance: cage.land_clearance_m + opened,
            start,
            quasi_static: solution,
            surfaces,
        })
    }
}

/// Integrate from `start` (the setup's quasi-static start, or the end of an earlier run) for
/// `length`, sampling into `sink`. Returns the report and the end state. On a numerical
/// failure, the error names the element, the time and carries the last good state; every
/// sample recorded before it has reached the sink.
///
/// With [`set_threads`] at 2 and called from outside any rayon pool (a `run` command's
/// single segment, the `dynamics` command) or from a pool of one thread (a sweep's cases with
/// `--jobs 1`, one after the other), the run is the process's only loop and shares its
/// contacts with a helper thread ([`contact_tasks`]); called from a thread of a larger pool
/// (segments side by side, a sweep's cases with more jobs, the guard's two paths) it has the
/// cores busy already and runs on its one thread. The results are the same bits either way.
pub fn run(
    model: &Model,
    setup: &Setup,
    start: &State,
    length: &RunLength,
    sink: &mut dyn Sink,
) -> Result<(RunReport, State), DynamicsError> {
    let alone = THREADS.load(std::sync::atomic::Ordering::Relaxed) >= 2
        && (rayon::current_thread_index().is_none() || rayon::current_num_threads() == 1);
    let settings = integrator_settings(model, setup.params.ball_count);
    std::thread::scope(|scope| {
        let coordinates = ball_coordinates(settings.method);
        let mut equations = Equations::in_coordinates(&setup.params, start, coordinates);
        if alone && let Some(helper) = Helper::spawn(scope, equations.tasks(), &setup.params) {
            equations = equations.with_helper(helper);
        }
        integrate(setup, start, length, sink, settings, equations)
    })
}

/// Threads a fast loop that runs alone uses (1 or 2, [`run`]); 1 unless the program sets it.
static THREADS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(1);

/// Sets the threads a fast loop that runs alone uses: 2 shares its contacts with a helper
/// thread, which spins between evaluations (a core kept busy for a 1.5 to 1.7 times faster
/// loop); 1 (the default, and for any other value) keeps it on its thread. The program sets 2
/// when the system gives it two cores or more; a library caller running several loops at
/// once on its own threads should leave it at 1.
pub fn set_threads(threads: usize) {
    THREADS.store(threads.clamp(1, 2), std::sync::atomic::Ordering::Relaxed);
}

/// [`run`] with the integrator's `settings` and `equations` (the helper's, if any).
fn integrate(
    setup: &Setup,
    start: &State,
    length: &RunLength,
    sink: &mut dyn Sink,
    settings: integrator::Settings,
    mut equations: Equations<'_>,
) -> Result<(RunReport, State), DynamicsError> {
    let params = &setup.params;
    let period = 2.0 * std::f64::consts::PI / params.operating.shaft_speed.abs();
    let t_end = start.time + length.revolutions * period;
    let dt_sample = period / length.samples_per_revolution.max(1) as f64;
    let method = settings.method;
    let coordinates = ball_coordinates(method);
    let mut integrator = Integrator::new(settings, state::dimension(params.ball_count));
    let mut y = vec![0.0; equations.dimension()];
    start.pack_in(coordinates, &mut y);
    let mut before = y.clone();
    let wants_steps = sink.wants_steps();
    let mut pockets =
        vec![crate::interfaces::ball_pocket::PocketOutput::default(); params.ball_count];
    let mut t = start.time;
    let mut samples = 0;
    let t_start = t;
    // A run that continues an earlier one (its start later than 0) does not repeat the sample
    // the earlier one ended with.
    let mut sample_index: u64 = if t_start > 0.0 { 1 } else { 0 };
    // The time of sample `index` (a step goes to the next one, or to the run's end).
    let sample_time = |index: u64| t_start + index as f64 * dt_sample;
    let mut next_sample = sample_time(sample_index);
    let fail = |t: f64, reason: String, y: &[f64], template: &State| {
        let mut state = template.clone();
        state.unpack_in(coordinates, t, y);
        DynamicsError::Integration {
            time: t,
            revolution: t / period,
            reason,
            state: Box::new(state),
        }
    };
    let reason = |e: IntegratorError<RhsError>| match e {
        IntegratorError::StepTooSmall {
            t,
            step,
            error_norm,
            worst_component,
        } => format!(
            "step size collapsed to {step:.3e} s at t = {t:.6e} s (error norm {error_norm:.3e}, worst: {})",
            describe_component_in(coordinates, worst_component, params.ball_count)
        ),
        IntegratorError::NonFinite { t, component } => format!(
            "non-finite value at t = {t:.6e} s in {}",
            describe_component_in(coordinates, component, params.ball_count)
        ),
        IntegratorError::System(e) => e.to_string(),
    };
    loop {
        if t >= next_sample - 1e-12 * period {
            // The derivative the next step starts from: the equations' contacts are then those
            // of (t, y), so sampling costs no evaluation of its own. The next step goes to the
            // next sample (or the end).
            let next_target = sample_time(sample_index + 1).min(t_end);
            integrator
                .derivative_at(&mut equations, t, &y, Some(next_target))
                .map_err(|e| fail(t, reason(e), &y, start))?;
            samples += 1;
            sink.record(&sample(&equations));
            sample_index += 1;
            next_sample = sample_time(sample_index);
        }
        if t >= t_end * (1.0 - 1e-12) {
            break;
        }
        let target = next_sample.min(t_end);
        while t < target * (1.0 - 1e-15) {
            before.copy_from_slice(&y);
            let t_before = t;
            integrator
                .step(&mut equations, &mut t, &mut y, target)
                .map_err(|e| fail(t_before, reason(e), &before, start))?;
            let wrapped = coordinates == BallCoordinates::Cylindrical
                && wrap_azimuths(&mut y, params.ball_count);
            if renormalise_quaternions(&mut y, params.ball_count) || wrapped {
                integrator.state_modified();
            }
            if wants_steps {
                // As for a sample: the step's end is evaluated once, for the next step and
                // for the sink.
                // Where the next step goes: on to this target, or (a sample taken here) the
                // next one.
                let next_target = if t < target * (1.0 - 1e-15) {
                    target
                } else {
                    sample_time(sample_index + 1).min(t_end)
                };
                integrator
                    .derivative_at(&mut equations, t, &y, Some(next_target))
                    .map_err(|e| fail(t, reason(e), &y, start))?;
                for (out, c) in pockets.iter_mut().zip(&equations.contacts) {
                    *out = c.pocket;
                }
                sink.accepted_step(&StepEvent {
                    time: t,
                    step: t - t_before,
                    pockets: &pockets,
                    land: &equations.land,
                    land_faces: &equations.land_faces,
                    state: equations.state(),
                });
            }
        }
    }
    let mut end = start.clone();
    end.unpack_in(coordinates, t, &y);
    let report = RunReport {
        simulated_time_s: t - start.time,
        shaft_revolutions: (t - start.time) / period,
        transient_revolutions: length.transient_revolutions,
        integrator: integrator.stats().clone(),
        method,
        samples,
    };
    Ok((report, end))
}

/// How the integrator's flat vector holds the balls' centres for `method`: cylindrical for
/// the linearly implicit method (its Jacobian stays valid over a step only when the orbit is
/// not mixed into the contacts' approach, [`BallCoordinates`]), Cartesian for the explicit
/// pairs (today's resolved model, unchanged).
pub fn ball_coordinates(method: integrator::Method) -> BallCoordinates {
    match method {
        integrator::Method::Ros34pw2 => BallCoordinates::Cylindrical,
        integrator::Method::Rkf45 | integrator::Method::Dopri5 => BallCoordinates::Cartesian,
    }
}

/// Keep each ball's azimuth within (-pi, pi] (cylindrical coordinates): the quadrant the
/// contacts' trigonometry works in, and an angle that does not grow by 2 pi a revolution
/// (its error held to the absolute tolerance alone, [`state::frame_dependent_angles`]). Says
/// whether one was moved (the integrator must then drop what it kept of the old vector).
fn wrap_azimuths(y: &mut [f64], balls: usize) -> bool {
    let layout = Layout::new(balls);
    let mut changed = false;
    for j in 0..balls {
        // The azimuth is the third of the centre's cylindrical coordinates (x, r, psi).
        let psi = &mut y[layout.ball(j).start + state::body::POSITION.start + 2];
        if psi.abs() > std::f64::consts::PI {
            *psi -= std::f64::consts::TAU * (*psi / std::f64::consts::TAU).round();
            changed = true;
        }
    }
    changed
}

/// The first trial step: far below the step either path settles on (the controller lengthens
/// it up to fivefold a step). A thousandth of `max_step_s` when that defaulted to 1e-5; it no
/// longer follows the cap, so a change of the cap's default (1e-4, now 1.4e-5) leaves the
/// first steps, and the resolved path's every step, the same bits.
const INITIAL_STEP_S: f64 = 1e-8;

/// The fast loop's integrator settings from the scenario, for a system of `balls` balls.
pub fn integrator_settings(model: &Model, balls: usize) -> integrator::Settings {
    let i = &model.integrator;
    let method = match i.method {
        crate::scenario::IntegratorMethod::Rkf45 => integrator::Method::Rkf45,
        crate::scenario::IntegratorMethod::Dopri5 => integrator::Method::Dopri5,
        crate::scenario::IntegratorMethod::Ros34pw2 => integrator::Method::Ros34pw2,
    };
    // The fast path holds the balls' speeds of rotation to the tolerances and the rest to
    // `fast_path_tolerance_factor` times them (the key's documentation says why).
    let looser = match method {
        integrator::Method::Ros34pw2 => i.fast_path_tolerance_factor,
        integrator::Method::Rkf45 | integrator::Method::Dopri5 => 1.0,
    };
    let mut factor = vec![looser; state::dimension(balls)];
    for c in state::ball_speed_components(balls) {
        factor[c] = 1.0;
    }
    let absolute_tolerance = state::kinds_in(ball_coordinates(method), balls)
        .into_iter()
        .zip(&factor)
        .map(|(k, f)| match k {
            Kind::Position => f * i.absolute_tolerance_position_m,
            Kind::Velocity => f * i.absolute_tolerance_velocity_m_s,
            Kind::Angle => f * i.absolute_tolerance_angle_rad,
            Kind::AngularVelocity => f * i.absolute_tolerance_angular_velocity_rad_s,
            Kind::WornVolume => f64::INFINITY,
        })
        .collect();
    let mut relative_tolerance: Vec<f64> =
        factor.iter().map(|f| f * i.relative_tolerance).collect();
    if method == integrator::Method::Ros34pw2 {
        for c in state::frame_dependent_angles(balls) {
            relative_tolerance[c] = 0.0;
        }
    }
    integrator::Settings {
        method,
        relative_tolerance,
        absolute_tolerance,
        initial_step: INITIAL_STEP_S.min(i.max_step_s).max(i.min_step_s),
        min_step: i.min_step_s,
        max_step: i.max_step_s,
        vectors: match method {
            integrator::Method::Ros34pw2 => state::ball_spin_vectors(balls).collect(),
            integrator::Method::Rkf45 | integrator::Method::Dopri5 => Vec::new(),
        },
    }
}

/// Keep each ball's and the cage's orientation a unit quaternion (the integrator preserves the norm only to
/// its tolerance). Renormalises when a norm has drifted by more than 1e-9, and says whether it
/// did (the integrator must then drop its first-same-as-last derivative).
fn renormalise_quaternions(y: &mut [f64], balls: usize) -> bool {
    let layout = Layout::new(balls);
    let mut changed = false;
    for body in (0..balls).map(|j| layout.ball(j)).chain([layout.cage()]) {
        let q = &mut y[body][state::body::ORIENTATION];
        let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm > 0.0 && (norm - 1.0).abs() > 1e-9 {
            q.iter_mut().for_each(|v| *v /= norm);
            changed = true;
        }
    }
    changed
}

/// The element and quantity a component of the flat state belongs to (balls in Cartesian
/// coordinates).
pub fn describe_component(index: usize, balls: usize) -> String {
    describe_component_in(BallCoordinates::Cartesian, index, balls)
}

/// The element and quantity a component of the flat state belongs to, the balls' centres (and,
/// cylindrical, their spins) in `coordinates`.
pub fn describe_component_in(coordinates: BallCoordinates, index: usize, balls: usize) -> String {
    const CYLINDRICAL: [&str; BALL_LEN] = [
        "position x",
        "radius",
        "azimuth",
        "velocity x",
        "radial velocity",
        "azimuth rate",
        "orientation w",
        "orientation i",
        "orientation j",
        "orientation k",
        "angular velocity x",
        "angular velocity radial",
        "angular velocity tangential",
    ];
    if coordinates == BallCoordinates::Cylindrical && index < balls * BALL_LEN {
        return format!(
            "ball {} {}",
            index / BALL_LEN,
            CYLINDRICAL[index % BALL_LEN]
        );
    }
    const BALL: [&str; BALL_LEN] = [
        "position x",
        "position y",
        "position z",
        "velocity x",
        "velocity y",
        "velocity z",
        "orientation w",
        "orientation i",
        "orientation j",
        "orientation k",
        "angular velocity x",
        "angular velocity y",
        "angular velocity z",
    ];
    const RING: [&str; 10] = [
        "position x",
        "position y",
        "position z",
        "velocity x",
        "velocity y",
        "velocity z",
        "tilt y",
        "tilt z",
        "tilt rate y",
        "tilt rate z",
    ];
    let ring_start = balls * BALL_LEN;
    if index < ring_start {
        format!("ball {} {}", index / BALL_LEN, BALL[index % BALL_LEN])
    } else if index < ring_start + RING.len() {
        format!("inner ring {}", RING[index - ring_start])
    } else {
        format!(
            "cage {}",
            BALL[(index - ring_start - RING.len()).min(BALL_LEN - 1)]
        )
    }
}

/// The sample at the equations' last evaluation.
fn sample(equations: &Equations<'_>) -> Sample {
    let state = equations.state();
    let balls = state
        .balls
        .iter()
        .zip(&equations.contacts)
        .map(|(b, c)| {
            let r2 = b.position.y * b.position.y + b.position.z * b.position.z;
            let orbital = b.position.cross(&b.velocity).x / r2;
            let spin = (b.angular_velocity - nalgebra::Vector3::new(orbital, 0.0, 0.0)).norm();
            let q = b.orientation;
            BallSample {
                position: [b.position.x, b.position.y, b.position.z],
                orientation: [q.w, q.i, q.j, q.k],
                inner_load: c.inner.load,
                outer_load: c.outer.load,
                inner_contact_angle: c.inner.angle(),
                outer_contact_angle: c.outer.angle(),
                orbital_speed: orbital,
                spin_speed: spin,
                inner_slip_speed: c.inner.mean_slip_speed,
                outer_slip_speed: c.outer.mean_slip_speed,
                inner_power: c.inner.friction_power,
                outer_power: c.outer.friction_power,
                inner_pressure_slip: c.inner.pressure_slip_integral,
                outer_pressure_slip: c.outer.pressure_slip_integral,
                pocket_load: c.pocket.load,
                pocket_power: c.pocket.friction_power,
                pocket_pressure_slip: c.pocket.pressure_slip_integral,
            }
        })
        .collect();
    let p = state.inner_ring.position;
    let c = &state.cage;
    let land = &equations.land;
    Sample {
        time: state.time,
        balls,
        inner_ring_position: [p.x, p.y, p.z],
        cage_position: [c.position.x, c.position.y, c.position.z],
        cage_orientation: [
            c.orientation.w,
            c.orientation.i,
            c.orientation.j,
            c.orientation.k,
        ],
        cage_velocity: [c.velocity.x, c.velocity.y, c.velocity.z],
        cage_angular_velocity: [
            c.angular_velocity.x,
            c.angular_velocity.y,
            c.angular_velocity.z,
        ],
        land_load: land.load,
        land_power: land.friction_power,
        land_pressure_slip: land.pressure_slip_integral,
        wear: state.wear.clone(),
    }
}

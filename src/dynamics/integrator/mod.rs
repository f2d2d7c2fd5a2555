//! Adaptive embedded Runge-Kutta integrators for the fast loop: Fehlberg 4(5) and
//! Dormand-Prince 5(4), explicit, and the linearly implicit Rosenbrock-W method ROS34PW2 of
//! the fast path ([`rosenbrock`]: its tableau, the Jacobian's bordered block structure and
//! solve, its trial step), behind our own small interface. The step-size control, the error
//! norm and the landing on `t_end` below are common to all three; ROS34PW2's controller uses
//! the exponents of its order-3 estimate ([`Method::Ros34pw2`]).
//!
//! Written here rather than taken from a crate because the fast loop needs per-component
//! absolute tolerances (positions in m, velocities in m/s, angles in rad, rates in rad/s live in
//! one state vector), exact step statistics for the run summary, bit-for-bit determinism (no
//! threads, no randomness, a fixed order of every floating-point operation) and no heap
//! allocation per step: every buffer is allocated once in [`Integrator::new`].
//!
//! # Methods
//!
//! The two explicit methods are embedded pairs of orders 5 and 4 and both propagate the
//! **5th-order** solution (local extrapolation); the 4th-order companion serves only for the
//! error estimate, so the estimate `e = y5 - y4` is that of the 4th-order solution, `O(h^5)`,
//! and is pessimistic for the solution actually kept.
//!
//! - [`Method::Rkf45`]: Fehlberg's RK4(5), 6 stages. Coefficients from E. Fehlberg, *Low-order
//!   classical Runge-Kutta formulas with stepsize control and their application to some heat
//!   transfer problems*, NASA TR R-315 (1969), the RK4(5) formula (also tabulated in Hairer,
//!   Nørsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed., §II.5).
//!   Fehlberg's own codes propagate the 4th-order solution; we use local extrapolation with the
//!   5th-order one instead (as many later codes do), which makes it a 5th-order method. There is
//!   no FSAL property: every accepted step costs 6 right-hand-side evaluations, and a retried
//!   (rejected) trial costs 5, because the first stage `f(t, y)` does not depend on `h` and is
//!   reused.
//! - [`Method::Dopri5`]: Dormand & Prince 5(4), 7 stages with FSAL ("first same as last": the
//!   7th stage is evaluated at the new solution and becomes the first stage of the next step).
//!   Coefficients from Hairer, Nørsett & Wanner, *Solving ODEs I*, 2nd ed., §II.5, Table 5.2
//!   (J. R. Dormand & P. J. Prince, J. Comput. Appl. Math. 6 (1980) 19–26). Cost: 7 evaluations
//!   for the first step, 6 for every further trial step, accepted or rejected, as long as the
//!   caller does not modify `y` between steps (see [`Integrator::state_modified`]).
//!
//! The tables are checked in the tests against every Butcher order condition up to order 5
//! (17 rooted trees) for the propagated weights and up to order 4 for the embedded ones.
//!
//! # Error norm and acceptance
//!
//! Hairer's scaled RMS norm (HNW I, §II.4, "Automatic step size control"):
//! `err = sqrt( (1/n) Σ_i (e_i / sc_i)^2 )`, `sc_i = atol_i + rtol_i · max(|y_i|, |y_new_i|)`,
//! where `e_i = h Σ_j (b_j - b̂_j) k_j,i` is the embedded error estimate (in the unit of
//! component `i`). A trial step is accepted when `err ≤ 1`. Components the settings hold as a
//! vector ([`Settings::vectors`]) scale by the vector's magnitude instead of their own,
//! `sc_i = atol_i + rtol_i · max(|v|, |v_new|)`, so that their tolerance does not depend on
//! the frame they are written in (a component near zero is not held tighter than the others).
//!
//! # Step-size control
//!
//! The PI controller of Hairer's `DOPRI5` code (HNW I, §II.4, "Automatic step size control",
//! and the Fortran `dopri5.f`, `beta = 0.04`), for the explicit pairs (both estimates are
//! `O(h^5)`; ROS34PW2's exponents for its `O(h^3)` estimate, [`Method::Ros34pw2`]):
//!
//! - after an **accepted** step: `h_new = h · min(5, max(0.2, 0.9 · err^(-α) · err_old^β))`
//!   with `α = 1/5 - 0.75 β = 0.17`, `β = 0.04`, and `err_old` the norm of the previous
//!   accepted step (ROS34PW2: the previous one not shortened to land on `t_end`, below)
//!   floored at `1e-4` (initially `1e-4`). With `β = 0` this is the classical
//!   `0.9 · err^(-1/5)` controller. If a trial of the same call was rejected, `h_new ≤ h`.
//! - after a **rejected** step: `h_new = h · max(0.2, 0.9 · err^(-α))` (always `< h`).
//! - after a trial with a **non-finite** stage derivative or new state, or a stage the system
//!   could not evaluate (its derivative returned an error at the trial state): `h_new = h / 2`.
//!
//! `h_new` is clamped to `[min_step, max_step]`. A trial rejected at `min_step` (or with the
//! controller's step already there, when landing on `t_end` makes the trial a little longer)
//! ends the step with [`IntegratorError::StepTooSmall`] (or [`IntegratorError::NonFinite`], or
//! the system's own error, [`IntegratorError::System`]).
//!
//! # Landing on `t_end`
//!
//! A step never goes past `t_end`. When the remaining interval is at most `1.01 h` (and at most
//! `max_step`), the step is set to exactly `t_end - t` and `t` becomes exactly `t_end` on
//! acceptance (the 1 % stretch is that of `dopri5.f`). When between `1.01 h` and `2 h` remain,
//! the step is half the remaining interval, so the last two steps are equal instead of a full
//! step and a sliver. The landing step may be shorter than `min_step`. When such a shortened
//! step (landing or half) is accepted, the proposal for the next step is kept (`max(h_new,
//! h)`), so frequent output times do not ratchet the step size down.
//!
//! For ROS34PW2 such a step also leaves the PI term's `err_old` as it was: the term reads
//! the change of the error from one step of the controller's choosing to the next, and a
//! step cut short by the output grid has a smaller error for its shorter length alone. Taken
//! as history, it made a steady cycle on the fast path's 26 us sample intervals wherever the
//! error at the longest step was a few hundredths: a step just under half the interval, then
//! two halves of the rest (three steps an interval where two at the cap are within
//! tolerance), the error rising from the halves to the long step each time, so the PI term
//! held the proposal there: the cycle settles where the long step's factor is 1 (errors
//! 0.02, 0.02, 0.06: `0.9 · 0.06^(-0.23) · 0.02^0.13` = 1.03, against `0.9 · 0.06^(-0.1)` =
//! 1.19 with the long step's own error as history). Measured, 24 revolutions at the reference: every pocket worn 2274 steps before,
//! 1855 after (-18 %); new pockets 1818 and 1769 (test
//! `sample_grid_keeps_two_steps_an_interval_at_the_cap`).
//!
//! # Limitation: contact onsets
//!
//! At the onset or release of a Hertz contact the force `~ δ^1.5` has a singular second
//! derivative, and any embedded estimate is then unreliable: for a step straddling the onset
//! the estimate under-reports the true local error by a factor depending on where in the step
//! the onset falls (median ≈ 10, up to ~1e4 for both tables). Within a contact and in free
//! flight the estimate is pessimistic, as it should be. The test `hertz_impacts_conserve_energy`
//! quantifies this; locating the onsets (event detection) would be the cure. Note also that
//! `sc_i ≥ rtol_i |y_i|`: a position measured from the bearing centre gets a tolerance of
//! `rtol_i × radius`, which can be coarse against a micrometre contact approach whatever its
//! `atol_i`.
//!
//! Units: `t` and step sizes in seconds (the fast loop's time); `y` and the tolerances in
//! whatever units the state components have (SI in this crate).

use std::fmt;

mod rosenbrock;
pub use rosenbrock::{Jacobian, JacobianStructure};

/// A first-order system `dy/dt = f(t, y)`.
pub trait OdeSystem {
    /// What the right-hand side returns when the state is outside the model's validity.
    type Error;
    /// Number of state components `n`.
    fn dimension(&self) -> usize;
    /// dy/dt at (t, y), written into dy.
    ///
    /// `t` in s, `y` and `dy` of length [`OdeSystem::dimension`]; `dy` in the units of `y` per
    /// second. Called only with finite `t` and `y`; every element of `dy` must be written.
    fn derivative(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Error>;

    /// As [`OdeSystem::derivative`], and `alongside` run on the calling thread while other
    /// threads take their share of the evaluation (a system that has none runs it first). The
    /// integrator factors the next step's `W` so, which the evaluation does not read.
    fn derivative_alongside(
        &mut self,
        t: f64,
        y: &[f64],
        dy: &mut [f64],
        alongside: &mut dyn FnMut(),
    ) -> Result<(), Self::Error> {
        alongside();
        self.derivative(t, y, dy)
    }

    /// For the linearly implicit method ([`Method::Ros34pw2`]): which components the
    /// approximation `W` of `df/dy` couples ([`JacobianStructure`]: dense diagonal blocks and a
    /// border coupled to all of them). A component in none is integrated explicitly (its row of
    /// `W` is zero). Called once, on the first step. Default: none (the method is then an
    /// explicit Runge-Kutta method of order 3).
    fn jacobian_structure(&self) -> JacobianStructure {
        JacobianStructure::default()
    }

    /// `W` at `(t, y)`: the entries of `df_i/dy_j` the structure holds, written through
    /// [`Jacobian`]'s parts. Any approximation keeps the method's order (it is a W-method); a
    /// better one keeps it stable at longer steps. Default: nothing (no structure).
    fn jacobian(&mut self, t: f64, y: &[f64], w: &mut Jacobian) -> Result<(), Self::Error> {
        let _ = (t, y, w);
        Ok(())
    }

    /// `W`, formed at an earlier state and kept, carried to the state `y` a step starts from
    /// along a symmetry of the system (a turn of its parts about an axis they are symmetric
    /// about, say), so that it stays close to `df/dy` over the steps it is kept; a W-method
    /// allows any `W`. Called at every evaluation of a step's start while `W` is kept (and so
    /// before every step that keeps it; a retried trial starts where its `W` was carried);
    /// carrying it to the state it was formed or last carried at leaves it as it is. Default:
    /// nothing.
    fn carry_jacobian(&mut self, y: &[f64], w: &mut Jacobian) {
        let _ = (y, w);
    }
}

/// The embedded Runge-Kutta pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Method {
    /// Fehlberg 4(5) (NASA TR R-315, 1969), 6 stages, propagating the 5th-order solution.
    Rkf45,
    /// Dormand-Prince 5(4) (HNW I, Table 5.2), 7 stages with FSAL.
    Dopri5,
    /// Rang & Angermann's Rosenbrock-W method ROS34PW2 (BIT 45, 2005): linearly implicit in
    /// the system's Jacobian blocks, order 3 with an embedded order 2, 4 stages, L-stable
    /// ([`rosenbrock`]).
    Ros34pw2,
}

/// Exact step statistics since [`Integrator::new`].
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected trial steps (error norm above 1, a non-finite stage or new state, or a stage
    /// the system could not evaluate).
    pub rejected_steps: u64,
    /// Calls of [`OdeSystem::derivative`], including any that returned an error.
    pub rhs_evaluations: u64,
    /// Calls of [`OdeSystem::jacobian`] ([`Method::Ros34pw2`] only).
    pub jacobian_evaluations: u64,
    /// Smallest accepted step, s (the shortened step landing on `t_end` counts); 0 before the
    /// first accepted step.
    pub min_step_s: f64,
    /// Largest accepted step, s; 0 before the first accepted step.
    pub max_step_s: f64,
}

/// Integrator settings. Validated upstream (scenario validation); [`Integrator::new`] checks
/// nothing. Expected: tolerances positive (`atol_i > 0` so that `sc_i > 0`), `0 < min_step ≤
/// initial_step ≤ max_step`, and `min_step` well above the resolution of `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The Runge-Kutta pair.
    pub method: Method,
    /// Relative tolerance `rtol_i` (dimensionless) of every component; length = the system's
    /// dimension.
    pub relative_tolerance: Vec<f64>,
    /// Absolute tolerance `atol_i` of every component, in the unit of that component; length
    /// = the system's dimension. `f64::INFINITY` integrates a component without controlling
    /// its error (it then does not count in the error norm's mean).
    pub absolute_tolerance: Vec<f64>,
    /// Size of the first trial step, s.
    pub initial_step: f64,
    /// Smallest step the controller may choose, s; a rejection at this size is an error.
    pub min_step: f64,
    /// Largest step, s.
    pub max_step: f64,
    /// The first components of triples held as vectors in the error norm: each of a triple's
    /// relative tolerances scales with the triple's Euclidean norm (module documentation).
    pub vectors: Vec<usize>,
}

/// Why [`Integrator::step`] could not take a step. `t` and `y` are left at the start of the
/// failed step.
#[derive(Clone, Debug, PartialEq)]
pub enum IntegratorError<E> {
    /// A trial step at the minimum step size was still rejected by the error test.
    StepTooSmall {
        /// Start of the failed step, s.
        t: f64,
        /// Size of the rejected trial step, s (`min_step`, or the shorter distance to `t_end`).
        step: f64,
        /// Its error norm (accept ≤ 1); NaN when the step was below the resolution of `t`
        /// (`t + step == t`) and no trial was made.
        error_norm: f64,
        /// Component with the largest scaled error `|e_i| / sc_i` (0 when no trial was made).
        worst_component: usize,
    },
    /// A stage derivative or the new state was NaN or infinite, even at the minimum step (or
    /// the derivative at the start point itself was).
    NonFinite {
        /// Start of the failed step, s.
        t: f64,
        /// First non-finite component of the offending stage derivative or new state.
        component: usize,
    },
    /// The right-hand side returned an error.
    System(E),
}

impl<E: fmt::Display> fmt::Display for IntegratorError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::StepTooSmall {
                t,
                step,
                error_norm,
                worst_component,
            } => write!(
                f,
                "step size too small at t = {t:.9e} s: a step of {step:.3e} s (the minimum) is \
                 still rejected with error norm {error_norm:.3e} (accept <= 1); worst component \
                 {worst_component}"
            ),
            Self::NonFinite { t, component } => write!(
                f,
                "non-finite derivative or state in component {component} in the step from \
                 t = {t:.9e} s, down to the minimum step size"
            ),
            Self::System(e) => write!(f, "right-hand side failed: {e}"),
        }
    }
}

impl<E: fmt::Display + fmt::Debug> std::error::Error for IntegratorError<E> {}

/// A Butcher tableau of an embedded explicit pair. `a[s]` is the row of stage `s` (length `s`).
struct Tableau {
    stages: usize,
    c: &'static [f64],
    a: &'static [&'static [f64]],
    /// Weights of the propagated (5th-order) solution.
    b: &'static [f64],
    /// Weights of the embedded (4th-order) solution; used only by the tests, the step uses `e`.
    #[cfg_attr(not(test), allow(dead_code))]
    b_hat: &'static [f64],
    /// Error weights `b - b_hat`, as published (checked against `b - b_hat` in the tests).
    e: &'static [f64],
    /// The last stage is evaluated at the new solution (`a[stages-1] == b`, `c = 1`), so it is
    /// the first stage of the next step.
    fsal: bool,
}

/// Fehlberg RK4(5), NASA TR R-315 (1969); also in HNW I, §II.5.
#[rustfmt::skip]
const RKF45_C: [f64; 6] = [0.0, 1.0 / 4.0, 3.0 / 8.0, 12.0 / 13.0, 1.0, 1.0 / 2.0];
#[rustfmt::skip]
const RKF45_A: [&[f64]; 6] = [
    &[],
    &[1.0 / 4.0],
    &[3.0 / 32.0, 9.0 / 32.0],
    &[1932.0 / 2197.0, -7200.0 / 2197.0, 7296.0 / 2197.0],
    &[439.0 / 216.0, -8.0, 3680.0 / 513.0, -845.0 / 4104.0],
    &[-8.0 / 27.0, 2.0, -3544.0 / 2565.0, 1859.0 / 4104.0, -11.0 / 40.0],
];
/// 5th-order weights (propagated: local extrapolation).
#[rustfmt::skip]
const RKF45_B: [f64; 6] =
    [16.0 / 135.0, 0.0, 6656.0 / 12825.0, 28561.0 / 56430.0, -9.0 / 50.0, 2.0 / 55.0];
/// 4th-order weights (Fehlberg's propagated solution; here only the error estimate).
#[rustfmt::skip]
const RKF45_B_HAT: [f64; 6] =
    [25.0 / 216.0, 0.0, 1408.0 / 2565.0, 2197.0 / 4104.0, -1.0 / 5.0, 0.0];
#[rustfmt::skip]
const RKF45_E: [f64; 6] =
    [1.0 / 360.0, 0.0, -128.0 / 4275.0, -2197.0 / 75240.0, 1.0 / 50.0, 2.0 / 55.0];

/// Dormand-Prince 5(4), HNW I, Table 5.2 (DOPRI5).
#[rustfmt::skip]
const DOPRI5_C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
#[rustfmt::skip]
const DOPRI5_A: [&[f64]; 7] = [
    &[],
    &[1.0 / 5.0],
    &[3.0 / 40.0, 9.0 / 40.0],
    &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
    &[19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0],
    &[9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0],
    &[35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// 5th-order weights (propagated), equal to the last row of `A` (FSAL).
#[rustfmt::skip]
const DOPRI5_B: [f64; 7] =
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0];
/// 4th-order embedded weights.
#[rustfmt::skip]
const DOPRI5_B_HAT: [f64; 7] = [
    5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0, 187.0 / 2100.0,
    1.0 / 40.0,
];
#[rustfmt::skip]
const DOPRI5_E: [f64; 7] = [
    71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0,
    -1.0 / 40.0,
];

const RKF45: Tableau = Tableau {
    stages: 6,
    c: &RKF45_C,
    a: &RKF45_A,
    b: &RKF45_B,
    b_hat: &RKF45_B_HAT,
    e: &RKF45_E,
    fsal: false,
};

const DOPRI5: Tableau = Tableau {
    stages: 7,
    c: &DOPRI5_C,
    a: &DOPRI5_A,
    b: &DOPRI5_B,
    b_hat: &DOPRI5_B_HAT,
    e: &DOPRI5_E,
    fsal: true,
};

impl Method {
    /// The explicit pair's tableau (`None` for the linearly implicit method).
    fn tableau(self) -> Option<&'static Tableau> {
        match self {
            Method::Rkf45 => Some(&RKF45),
            Method::Dopri5 => Some(&DOPRI5),
            Method::Ros34pw2 => None,
        }
    }

    /// Stage slots the integrator keeps: the explicit pairs' stage derivatives; for ROS34PW2
    /// `f(t, y)` and the four increments.
    fn slots(self) -> usize {
        self.tableau().map_or(5, |t| t.stages)
    }

    fn fsal(self) -> bool {
        self.tableau().is_some_and(|t| t.fsal)
    }

    /// Whether the PI controller's memory (`err_old`) passes over an accepted step that was
    /// shortened to land on `t_end` (module documentation, "Landing on `t_end`"): ROS34PW2's
    /// does. The explicit pairs keep `dopri5.f`'s rule (every accepted step), so that the
    /// resolved path, the reference the fast path's accuracy guard is measured against, takes
    /// the steps it always took.
    fn pi_memory_skips_shortened_steps(self) -> bool {
        self == Method::Ros34pw2
    }

    /// The controller's exponents `(alpha, beta)` for an error estimate `O(h^q)`: `dopri5.f`'s
    /// for the 5(4) pairs (`q = 5`); for ROS34PW2 (`q = 3`) the PI values `alpha = 0.7 / q`,
    /// `beta = 0.4 / q` (HNW II, §IV.2, "PI controller", after Gustafsson).
    fn controller(self) -> (f64, f64) {
        match self {
            Method::Rkf45 | Method::Dopri5 => (ALPHA, BETA),
            Method::Ros34pw2 => (0.7 / 3.0, 0.4 / 3.0),
        }
    }
}

/// ROS34PW2 evaluates `W` afresh after this many accepted steps (and after a rejection of a
/// step with an older one): a W-method keeps its order with any `W`, and a ball's contact
/// stiffness changes over its passage through the load zone (a millisecond), not over a few
/// steps of 10 to 20 us (what turns faster, the system carries: [`OdeSystem::carry_jacobian`]).
/// The bearing's Jacobian costs about six right-hand sides (callgrind: 1.4 million instructions
/// against 0.24). Measured at the reference, 60 revolutions, the fast loop's instructions a
/// revolution at 8, 12 and 16 steps: new pockets 96.9, 88.5 and 87.3 million (4397, 4410 and
/// 4489 steps), every pocket worn 134.0, 132.7 and 136.7 million (5063, 5274 and 5702 steps:
/// the worn cage's impacts find a staler `W` sooner).
const JACOBIAN_REUSE_STEPS: u32 = 12;

/// Safety factor of the controller.
const SAFETY: f64 = 0.9;
/// PI controller: `beta` of `dopri5.f`.
const BETA: f64 = 0.04;
/// PI controller: exponent of the current error, `1/5 - 0.75 beta`.
const ALPHA: f64 = 0.2 - 0.75 * BETA;
/// Bounds of `h_new / h`.
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 5.0;
/// Floor of the previous error norm in the PI term (`facold` of `dopri5.f`).
const ERR_OLD_FLOOR: f64 = 1e-4;
/// A remaining interval up to this multiple of `h` is covered by one (stretched) last step.
const LANDING_STRETCH: f64 = 1.01;

/// Outcome of one trial step (stages, new state, error norm).
enum Trial {
    /// All stages and the new state are finite; `err` is the scaled RMS norm.
    Done { err: f64, worst: usize },
    /// A stage derivative or the new state has a non-finite `component`.
    NonFinite { component: usize },
    /// The system could not evaluate a stage at its trial state (say, a step too long for
    /// a ball drove it out of its groove); the step is rejected and halved as for a
    /// non-finite stage, and at the minimum step the system's error ends the run.
    Unevaluable,
}

/// Adaptive embedded Runge-Kutta integrator (see the module documentation).
#[derive(Clone, Debug)]
pub struct Integrator {
    settings: Settings,
    dimension: usize,
    /// Stage derivatives `k_0 .. k_{s-1}`, stage `j` at `k[j n .. (j+1) n]`.
    k: Vec<f64>,
    /// Stage argument `y + h Σ a k` (also the accumulator of `Σ a k`).
    y_stage: Vec<f64>,
    /// The trial's new state.
    y_new: Vec<f64>,
    /// Each component's magnitude for its error scale (the error norm's scratch).
    magnitude: Vec<f64>,
    /// `Σ_j e_j k_j` of the trial (times `h` = the error estimate).
    err_acc: Vec<f64>,
    /// `k_0` holds `f(k0_t, y)` for the current state.
    k0_valid: bool,
    k0_t: f64,
    /// Proposed size of the next trial step, s.
    h: f64,
    /// ROS34PW2: the Jacobian blocks (set up on the first step) and whether `W` holds the
    /// Jacobian at the current `(t, y)`.
    jacobian: Jacobian,
    jacobian_ready: bool,
    w_valid: bool,
    /// Accepted steps since `W` was evaluated.
    w_age: u32,
    /// Error norm of the previous accepted step (PI term; ROS34PW2: the previous one not
    /// shortened to land on `t_end`), floored.
    err_old: f64,
    stats: Stats,
}

impl Integrator {
    /// Allocates every buffer for a system of `dimension` components. Validates nothing (the
    /// scenario is validated upstream); the first trial step is `initial_step` clamped to
    /// `[min_step, max_step]`.
    pub fn new(settings: Settings, dimension: usize) -> Self {
        let stages = settings.method.slots();
        let h = settings
            .initial_step
            .min(settings.max_step)
            .max(settings.min_step);
        Self {
            settings,
            dimension,
            k: vec![0.0; stages * dimension],
            y_stage: vec![0.0; dimension],
            y_new: vec![0.0; dimension],
            magnitude: vec![0.0; dimension],
            err_acc: vec![0.0; dimension],
            k0_valid: false,
            k0_t: f64::NAN,
            h,
            jacobian: Jacobian::default(),
            jacobian_ready: false,
            w_valid: false,
            w_age: 0,
            err_old: ERR_OLD_FLOOR,
            stats: Stats::default(),
        }
    }

    /// Advance one ACCEPTED step from (t, y) (retrying rejected trial steps internally), never
    /// past t_end (shorten the last step to land exactly on t_end). Updates t and y in place;
    /// returns the size of the accepted step.
    ///
    /// `t`, `t_end` and the returned step in s; forward integration only (`t_end > t`); when
    /// `t >= t_end` nothing happens and 0 is returned. On an error `t` and `y` are unchanged
    /// (at the start of the failed step). No heap allocation.
    ///
    /// For [`Method::Dopri5`] the derivative at `(t, y)` is reused from the previous step
    /// (FSAL); if `y` was modified in between, call [`Integrator::state_modified`] first. (A
    /// changed `t` is detected and re-evaluates it anyway.)
    ///
    /// # Panics
    /// If `y.len()` or the number of absolute or relative tolerances differs from the dimension
    /// given to [`Integrator::new`], or a [`Settings::vectors`] triple reaches past it.
    pub fn step<S: OdeSystem>(
        &mut self,
        system: &mut S,
        t: &mut f64,
        y: &mut [f64],
        t_end: f64,
    ) -> Result<f64, IntegratorError<S::Error>> {
        let n = self.dimension;
        assert_eq!(
            y.len(),
            n,
            "state length differs from the integrator's dimension"
        );
        assert_eq!(
            self.settings.absolute_tolerance.len(),
            n,
            "number of absolute tolerances differs from the integrator's dimension"
        );
        assert_eq!(
            self.settings.relative_tolerance.len(),
            n,
            "number of relative tolerances differs from the integrator's dimension"
        );
        assert!(
            self.settings.vectors.iter().all(|&v| v + 3 <= n),
            "a vector of the error norm reaches past the integrator's dimension"
        );
        let t0 = *t;
        if t_end <= t0 || t_end.is_nan() {
            return Ok(0.0);
        }
        self.ensure_k0(system, t0, y, Some(t_end))?;
        self.ensure_jacobian(system, t0, y)?;
        let (alpha, beta) = self.settings.method.controller();

        let min_step = self.settings.min_step;
        let max_step = self.settings.max_step;
        let mut h = self.h;
        let mut rejected = false;
        let mut refresh_w;
        loop {
            refresh_w = true;
            let (h_try, landing, split) = self.trial_length(h, t0, t_end);
            let t_new = if landing { t_end } else { t0 + h_try };
            if t_new <= t0 {
                // Below the resolution of t: no trial can make progress.
                self.h = h;
                return Err(IntegratorError::StepTooSmall {
                    t: t0,
                    step: h_try,
                    error_norm: f64::NAN,
                    worst_component: 0,
                });
            }
            // A rejection here ends the step: the trial is at the minimum, or the controller's
            // step is and landing on `t_end` made the trial a little longer (halving would give
            // the same trial again).
            let at_minimum = h_try <= min_step || h <= min_step;
            let outcome = match self.trial(system, t0, y, h_try, t_new) {
                Ok(outcome) => outcome,
                Err(e) if at_minimum => {
                    self.h = h_try.max(min_step);
                    return Err(IntegratorError::System(e));
                }
                Err(_) => Trial::Unevaluable,
            };
            match outcome {
                Trial::Done { err, worst: _ } if err <= 1.0 => {
                    y.copy_from_slice(&self.y_new);
                    *t = t_new;
                    self.w_age += 1;
                    if self.w_age >= JACOBIAN_REUSE_STEPS {
                        self.w_valid = false;
                    }
                    if self.settings.method.fsal() {
                        let s = self.settings.method.slots();
                        self.k.copy_within((s - 1) * n..s * n, 0);
                        self.k0_valid = true;
                        self.k0_t = t_new;
                    } else {
                        self.k0_valid = false;
                    }
                    let factor = (SAFETY * err.powf(-alpha) * self.err_old.powf(beta))
                        .clamp(MIN_FACTOR, MAX_FACTOR);
                    let shortened = (landing || split) && h_try < h;
                    if !(shortened && self.settings.method.pi_memory_skips_shortened_steps()) {
                        self.err_old = err.max(ERR_OLD_FLOOR);
                    }
                    let mut h_next = h_try * factor;
                    if rejected {
                        h_next = h_next.min(h_try);
                    }
                    if shortened {
                        h_next = h_next.max(h);
                    }
                    self.h = h_next.min(max_step).max(min_step);
                    let st = &mut self.stats;
                    if st.steps == 0 {
                        st.min_step_s = h_try;
                        st.max_step_s = h_try;
                    } else {
                        st.min_step_s = st.min_step_s.min(h_try);
                        st.max_step_s = st.max_step_s.max(h_try);
                    }
                    st.steps += 1;
                    return Ok(h_try);
                }
                Trial::Done { err, worst } => {
                    self.stats.rejected_steps += 1;
                    refresh_w = self.jacobian.holds(worst);
                    if at_minimum {
                        self.h = h_try.max(min_step);
                        return Err(IntegratorError::StepTooSmall {
                            t: t0,
                            step: h_try,
                            error_norm: err,
                            worst_component: worst,
                        });
                    }
                    let factor = (SAFETY * err.powf(-alpha)).max(MIN_FACTOR);
                    h = (h_try * factor).min(max_step).max(min_step);
                }
                Trial::NonFinite { component } => {
                    self.stats.rejected_steps += 1;
                    if at_minimum {
                        self.h = h_try.max(min_step);
                        return Err(IntegratorError::NonFinite { t: t0, component });
                    }
                    h = (0.5 * h_try).max(min_step);
                }
                Trial::Unevaluable => {
                    self.stats.rejected_steps += 1;
                    h = (0.5 * h_try).max(min_step);
                }
            }
            rejected = true;
            self.h = h;
            // A W-method stays of its order with a stale W, but a rejection set by a component
            // W holds may mean its stiffness has moved since: retry with W at the step's
            // start. (One set by an explicit component, such as an orientation, would not
            // change with W.)
            if refresh_w && self.w_age > 0 {
                self.w_valid = false;
                self.ensure_jacobian(system, t0, y)?;
            }
        }
    }

    /// The length of a trial from `t0` towards `t_end` when the controller proposes `h`:
    /// `h`, or what is left when that is within [`LANDING_STRETCH`] of it (`landing`), or
    /// half of it when between that and two steps are left (`split`: two equal steps instead
    /// of `h` and a sliver).
    fn trial_length(&self, h: f64, t0: f64, t_end: f64) -> (f64, bool, bool) {
        let remaining = t_end - t0;
        let landing = remaining <= (LANDING_STRETCH * h).min(self.settings.max_step);
        let split = !landing && remaining < 2.0 * h && 0.5 * remaining >= self.settings.min_step;
        let h_try = if landing {
            remaining
        } else if split {
            0.5 * remaining
        } else {
            h
        };
        (h_try, landing, split)
    }

    /// The derivative `f(t, y)` the next step starts from, evaluated now unless it is held
    /// already (DOPRI5's FSAL stage of the step that ended at `(t, y)`, unless `y` was modified
    /// since, [`Integrator::state_modified`]). Either way the system's last evaluation is then
    /// at `(t, y)` when `(t, y)` is where the last accepted step ended (and nothing else
    /// evaluated the system since): its outputs (contacts, loads) are those of that state,
    /// so a caller that samples them at a step's end needs no evaluation of its own, and the
    /// next step makes none at its start. `next_target`: where the next step will be asked
    /// to go ([`Integrator::step`]'s `t_end`), if known, for the linearly implicit method to
    /// factor that step's `I - h gamma W` during the evaluation.
    pub fn derivative_at<S: OdeSystem>(
        &mut self,
        system: &mut S,
        t: f64,
        y: &[f64],
        next_target: Option<f64>,
    ) -> Result<&[f64], IntegratorError<S::Error>> {
        self.ensure_k0(system, t, y, next_target)?;
        Ok(&self.k[..self.dimension])
    }

    /// Call after the caller modified y between steps (e.g. renormalised quaternions): drops
    /// the FSAL derivative so the next step re-evaluates it (one extra RHS evaluation for
    /// [`Method::Dopri5`]; no effect on the cost of [`Method::Rkf45`]).
    pub fn state_modified(&mut self) {
        self.k0_valid = false;
    }

    /// Step statistics since [`Integrator::new`].
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// Size of the next trial step the controller proposes, s.
    pub fn current_step(&self) -> f64 {
        self.h
    }

    /// The settings this integrator was built with.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Makes `k_0 = f(t, y)` valid; a non-finite `k_0` is an error at once (no step size helps).
    /// Before a step towards `next_target` if known: the linearly
    /// implicit method's first trial of it is then factored (`I - h gamma W`) while the
    /// evaluation's other threads take their share (with `W` kept, the factors depend on the
    /// trial's length and the factors before it alone: the same factors the trial would make,
    /// earlier; the trial finds them made). Not known, nothing is factored ahead: a guess at
    /// the trial's length could be kept in its place ([`rosenbrock::Jacobian::factor`] keeps
    /// factors within a rounding of the length), and the trajectory would then depend on
    /// whether the caller knew the next target.
    fn ensure_k0<S: OdeSystem>(
        &mut self,
        system: &mut S,
        t: f64,
        y: &[f64],
        next_target: Option<f64>,
    ) -> Result<(), IntegratorError<S::Error>> {
        if self.k0_valid && self.k0_t == t {
            return Ok(());
        }
        self.k0_valid = false;
        let n = self.dimension;
        self.stats.rhs_evaluations += 1;
        // (No step follows from the run's end.)
        let w_kept = self.settings.method == Method::Ros34pw2 && self.w_valid;
        let prefactor = next_target
            .filter(|&end| w_kept && end > t)
            .map(|end| self.trial_length(self.h, t, end).0 * rosenbrock::ROS34PW2.gamma);
        if w_kept {
            system.carry_jacobian(y, &mut self.jacobian);
        }
        let jacobian = &mut self.jacobian;
        system
            .derivative_alongside(t, y, &mut self.k[..n], &mut || {
                if let Some(s) = prefactor {
                    jacobian.factor(s);
                }
            })
            .map_err(IntegratorError::System)?;
        if let Some(component) = self.k[..n].iter().position(|v| !v.is_finite()) {
            return Err(IntegratorError::NonFinite { t, component });
        }
        self.k0_valid = true;
        self.k0_t = t;
        Ok(())
    }

    /// ROS34PW2: makes `W` the system's Jacobian at `(t, y)` (its structure asked
    /// for on the first call). Nothing for the explicit pairs.
    fn ensure_jacobian<S: OdeSystem>(
        &mut self,
        system: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegratorError<S::Error>> {
        if self.settings.method != Method::Ros34pw2 || self.w_valid {
            return Ok(());
        }
        if !self.jacobian_ready {
            self.jacobian = Jacobian::new(system.jacobian_structure());
            self.jacobian_ready = true;
        }
        self.stats.jacobian_evaluations += 1;
        system
            .jacobian(t, y, &mut self.jacobian)
            .map_err(IntegratorError::System)?;
        if let Some(component) = self.jacobian.first_non_finite() {
            return Err(IntegratorError::NonFinite { t, component });
        }
        self.w_valid = true;
        self.w_age = 0;
        Ok(())
    }

    /// One trial step of size `h` from `(t, y)` with `k_0` valid: stages `1..s`, the new state
    /// into `y_new`, `Σ e_j k_j` into `err_acc`, and the scaled RMS error norm.
    fn trial<S: OdeSystem>(
        &mut self,
        system: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
        t_new: f64,
    ) -> Result<Trial, S::Error> {
        let n = self.dimension;
        let Some(tab) = self.settings.method.tableau() else {
            return self.rosenbrock_trial(system, t, y, h, t_new);
        };
        let s = tab.stages;
        for stage in 1..s {
            let last_fsal = tab.fsal && stage == s - 1;
            let (done, rest) = self.k.split_at_mut(stage * n);
            let arg: &mut [f64] = if last_fsal {
                &mut self.y_new
            } else {
                &mut self.y_stage
            };
            combine(arg, done, n, tab.a[stage]);
            for (a, &yv) in arg.iter_mut().zip(y) {
                *a = yv + h * *a;
            }
            if last_fsal && let Some(component) = arg.iter().position(|v| !v.is_finite()) {
                return Ok(Trial::NonFinite { component });
            }
            let c = tab.c[stage];
            let t_stage = if c == 1.0 { t_new } else { t + c * h };
            let k_stage = &mut rest[..n];
            self.stats.rhs_evaluations += 1;
            system.derivative(t_stage, arg, k_stage)?;
            if let Some(component) = k_stage.iter().position(|v| !v.is_finite()) {
                return Ok(Trial::NonFinite { component });
            }
        }
        if !tab.fsal {
            combine(&mut self.y_new, &self.k, n, tab.b);
            for (a, &yv) in self.y_new.iter_mut().zip(y) {
                *a = yv + h * *a;
            }
        }
        combine(&mut self.err_acc, &self.k, n, tab.e);
        Ok(self.error_norm(y, h))
    }

    /// The scaled RMS norm of the error estimate `h err_acc` of the trial `y -> y_new`
    /// (module documentation), or the first non-finite component.
    fn error_norm(&mut self, y: &[f64], h: f64) -> Trial {
        let n = self.dimension;
        let magnitude = &mut self.magnitude;
        for ((m, a), b) in magnitude.iter_mut().zip(y).zip(&self.y_new) {
            *m = a.abs().max(b.abs());
        }
        for &v in &self.settings.vectors {
            let norm = |x: &[f64]| x[v..v + 3].iter().map(|c| c * c).sum::<f64>().sqrt();
            magnitude[v..v + 3].fill(norm(y).max(norm(&self.y_new)));
        }
        let rtol = &self.settings.relative_tolerance;
        let atol = &self.settings.absolute_tolerance;
        let mut sum = 0.0;
        let mut worst = 0;
        let mut worst_ratio = -1.0;
        // Components with an infinite absolute tolerance are integrated but not controlled,
        // and do not count in the mean.
        let mut controlled = 0usize;
        for i in 0..n {
            let yn = self.y_new[i];
            if !yn.is_finite() {
                return Trial::NonFinite { component: i };
            }
            if atol[i] == f64::INFINITY {
                continue;
            }
            controlled += 1;
            let sc = atol[i] + rtol[i] * magnitude[i];
            let ratio = (h * self.err_acc[i]).abs() / sc;
            if ratio > worst_ratio {
                worst_ratio = ratio;
                worst = i;
            }
            sum += ratio * ratio;
        }
        let err = (sum / controlled.max(1) as f64).sqrt();
        if !err.is_finite() {
            // Overflow of the estimate (finite stages, enormous step): a non-finite error.
            let component = (0..n)
                .find(|&i| {
                    let sc = atol[i] + rtol[i] * magnitude[i];
                    let r = (h * self.err_acc[i]).abs() / sc;
                    !(r * r).is_finite()
                })
                .unwrap_or(worst);
            return Trial::NonFinite { component };
        }
        Trial::Done { err, worst }
    }

    /// One fixed step of size `h` with the propagated solution and no error control; returns
    /// the embedded error estimate `max_i |e_i|` (unscaled). Test helper.
    #[cfg(test)]
    fn fixed_step<S: OdeSystem>(
        &mut self,
        system: &mut S,
        t: &mut f64,
        y: &mut [f64],
        h: f64,
    ) -> Result<f64, IntegratorError<S::Error>> {
        self.k0_valid = false;
        self.w_valid = false;
        self.ensure_k0(system, *t, y, None)?;
        self.ensure_jacobian(system, *t, y)?;
        let t_new = *t + h;
        match self
            .trial(system, *t, y, h, t_new)
            .map_err(IntegratorError::System)?
        {
            Trial::Done { .. } => {}
            Trial::NonFinite { component } => {
                return Err(IntegratorError::NonFinite { t: *t, component });
            }
            Trial::Unevaluable => unreachable!("a system error is returned above"),
        }
        y.copy_from_slice(&self.y_new);
        *t = t_new;
        self.k0_valid = false;
        Ok(self
            .err_acc
            .iter()
            .fold(0.0_f64, |m, &e| m.max((h * e).abs())))
    }
}

/// `acc = Σ_j coeffs[j] k_j` over the stages `k_j = k[j n .. (j+1) n]` (zero weights skipped).
#[inline]
fn combine(acc: &mut [f64], k: &[f64], n: usize, coeffs: &[f64]) {
    let mut first = true;
    for (j, &cj) in coeffs.iter().enumerate() {
        if cj == 0.0 {
            continue;
        }
        let kj = &k[j * n..(j + 1) * n];
        if first {
            for (a, &kv) in acc.iter_mut().zip(kj) {
                *a = cj * kv;
            }
            first = false;
        } else {
            for (a, &kv) in acc.iter_mut().zip(kj) {
                *a += cj * kv;
            }
        }
    }
    if first {
        acc.fill(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    // ---------------------------------------------------------------- test systems

    /// Harmonic oscillator x' = v, v' = -x; x = cos t, v = -sin t from (1, 0).
    struct Oscillator;
    impl OdeSystem for Oscillator {
        type Error = String;
        fn dimension(&self) -> usize {
            2
        }
        fn derivative(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
            dy[0] = y[1];
            dy[1] = -y[0];
            Ok(())
        }
    }

    /// y' = -2 t y, y = exp(-t^2) from y(0) = 1 (non-autonomous: exercises the nodes c).
    struct Gaussian;
    impl OdeSystem for Gaussian {
        type Error = String;
        fn dimension(&self) -> usize {
            1
        }
        fn derivative(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
            dy[0] = -2.0 * t * y[0];
            Ok(())
        }
    }

    /// Counts its own calls, to check the integrator's counter.
    struct Counting<S> {
        inner: S,
        calls: u64,
        jacobians: u64,
    }
    impl<S: OdeSystem> OdeSystem for Counting<S> {
        type Error = S::Error;
        fn dimension(&self) -> usize {
            self.inner.dimension()
        }
        fn derivative(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), S::Error> {
            self.calls += 1;
            self.inner.derivative(t, y, dy)
        }
        fn jacobian_structure(&self) -> JacobianStructure {
            self.inner.jacobian_structure()
        }
        fn jacobian(&mut self, t: f64, y: &[f64], w: &mut Jacobian) -> Result<(), S::Error> {
            self.jacobians += 1;
            self.inner.jacobian(t, y, w)
        }
    }

    fn settings(method: Method, rtol: f64, atol: &[f64]) -> Settings {
        Settings {
            method,
            relative_tolerance: vec![rtol; atol.len()],
            absolute_tolerance: atol.to_vec(),
            initial_step: 1e-3,
            min_step: 1e-12,
            max_step: 1e3,
            vectors: Vec::new(),
        }
    }

    /// Steps to `t_end`; panics after `max_calls` calls (no infinite loop in a test).
    fn run<S: OdeSystem>(
        integ: &mut Integrator,
        sys: &mut S,
        t: &mut f64,
        y: &mut [f64],
        t_end: f64,
        max_calls: usize,
    ) -> Result<(), IntegratorError<S::Error>> {
        for _ in 0..max_calls {
            if *t == t_end {
                return Ok(());
            }
            integ.step(sys, t, y, t_end)?;
            assert!(*t <= t_end, "stepped past t_end: {} > {}", *t, t_end);
        }
        panic!(
            "no arrival at t_end = {t_end} after {max_calls} steps (t = {})",
            *t
        );
    }

    const METHODS: [Method; 2] = [Method::Rkf45, Method::Dopri5];

    /// `y' = omega x y`: a vector turning at `omega`.
    struct Turning {
        omega: [f64; 3],
    }
    impl OdeSystem for Turning {
        type Error = std::convert::Infallible;
        fn dimension(&self) -> usize {
            3
        }
        fn derivative(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Error> {
            let w = self.omega;
            dy[0] = w[1] * y[2] - w[2] * y[1];
            dy[1] = w[2] * y[0] - w[0] * y[2];
            dy[2] = w[0] * y[1] - w[1] * y[0];
            Ok(())
        }
    }

    /// A vector held as one (`Settings::vectors`) is held alike in any frame: the same turning
    /// vector written in a frame turned by 0.6 rad about `(1, 2, 2)/3` takes the same steps,
    /// every one within 1e-9 relative of the first frame's (rounding only). Held component by
    /// component, the steps depend on the frame (the test fails if they do not differ by more
    /// than 1e-3 somewhere: what the grouping is for). Both methods' norms, and ROS34PW2's.
    #[test]
    fn a_vector_held_as_one_takes_the_same_steps_in_any_frame() {
        let turn = nalgebra::Rotation3::from_axis_angle(
            &nalgebra::Unit::new_normalize(nalgebra::Vector3::new(1.0, 2.0, 2.0)),
            0.6,
        );
        let (omega, start) = (
            nalgebra::Vector3::new(0.0, 0.3, 2.0),
            nalgebra::Vector3::new(1.0, 0.0, 0.05),
        );
        let steps_in = |method: Method, frame: &nalgebra::Rotation3<f64>, vectors: Vec<usize>| {
            let (w, y0) = (frame * omega, frame * start);
            let mut settings = settings(method, 1e-6, &[1e-9; 3]);
            settings.vectors = vectors;
            let mut integ = Integrator::new(settings, 3);
            let mut sys = Turning {
                omega: [w.x, w.y, w.z],
            };
            let (mut t, mut y) = (0.0, [y0.x, y0.y, y0.z]);
            let mut steps = Vec::new();
            while t < 10.0 {
                steps.push(integ.step(&mut sys, &mut t, &mut y, 10.0).unwrap());
            }
            steps
        };
        let identity = nalgebra::Rotation3::identity();
        for method in [Method::Rkf45, Method::Dopri5, Method::Ros34pw2] {
            let (a, b) = (
                steps_in(method, &identity, vec![0]),
                steps_in(method, &turn, vec![0]),
            );
            assert_eq!(a.len(), b.len(), "{method:?}: step counts");
            for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                assert!((x - y).abs() < 1e-9 * x, "{method:?} step {i}: {x} vs {y}");
            }
            let (c, d) = (
                steps_in(method, &identity, Vec::new()),
                steps_in(method, &turn, Vec::new()),
            );
            let differs =
                c.len() != d.len() || c.iter().zip(&d).any(|(x, y)| (x - y).abs() > 1e-3 * x);
            assert!(
                differs,
                "{method:?}: component by component, the frame did not matter"
            );
        }
    }

    /// y' = -lambda y, which the system refuses to evaluate below zero (as the bearing refuses
    /// a ball out of its groove): an explicit step with `h lambda` beyond its stability limit
    /// drives a stage negative.
    struct Refusing {
        lambda: f64,
    }
    impl OdeSystem for Refusing {
        type Error = String;
        fn dimension(&self) -> usize {
            1
        }
        fn derivative(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
            if y[0] < 0.0 {
                return Err(format!("y = {} below zero", y[0]));
            }
            dy[0] = -self.lambda * y[0];
            Ok(())
        }
    }

    /// A stage the system cannot evaluate rejects the step, which is halved, as a non-finite
    /// one is: from a first step of 1 ms on `lambda = 1e4` (`h lambda = 10`, the second stage
    /// negative) every method reaches `exp(-10)` at 1 ms within 1e-5 relative (rtol 1e-7),
    /// after rejections. Refused at the minimum step (here the first, 1 ms), the system's
    /// error ends the run.
    #[test]
    fn a_stage_the_system_cannot_evaluate_rejects_the_step() {
        for method in [Method::Rkf45, Method::Dopri5, Method::Ros34pw2] {
            let mut integ = Integrator::new(settings(method, 1e-7, &[1e-12]), 1);
            let mut sys = Refusing { lambda: 1e4 };
            let (mut t, mut y) = (0.0, [1.0]);
            run(&mut integ, &mut sys, &mut t, &mut y, 1e-3, 100_000).unwrap();
            let exact = (-10.0f64).exp();
            assert!(
                ((y[0] - exact) / exact).abs() < 1e-5,
                "{method:?}: {} against {exact}",
                y[0]
            );
            assert!(integ.stats().rejected_steps >= 1, "{method:?}");
            // Refused at every step down to the minimum: the system's error.
            let mut integ = Integrator::new(
                Settings {
                    min_step: 1e-3,
                    initial_step: 1e-3,
                    ..settings(method, 1e-7, &[1e-12])
                },
                1,
            );
            let (mut t, mut y) = (0.0, [1.0]);
            let e = run(&mut integ, &mut sys, &mut t, &mut y, 1e-3, 100_000).unwrap_err();
            assert!(
                matches!(&e, IntegratorError::System(m) if m.contains("below zero")),
                "{method:?}: {e:?}"
            );
        }
    }

    fn sci(v: &[f64]) -> String {
        v.iter()
            .map(|x| format!("{x:.3e}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    // ---------------------------------------------------------------- tableaus

    /// A rooted tree as the list of its children.
    #[derive(Clone, Debug)]
    struct Tree(Vec<Tree>);
    impl Tree {
        fn order(&self) -> usize {
            1 + self.0.iter().map(Tree::order).sum::<usize>()
        }
        /// Butcher's density gamma(t) = |t| prod gamma(children).
        fn gamma(&self) -> f64 {
            self.order() as f64 * self.0.iter().map(Tree::gamma).product::<f64>()
        }
        /// Phi_i(t) = prod over children of (sum_j a_ij Phi_j(child)).
        fn phi(&self, tab: &Tableau) -> Vec<f64> {
            let mut out = vec![1.0; tab.stages];
            for child in &self.0 {
                let pc = child.phi(tab);
                for (i, o) in out.iter_mut().enumerate() {
                    *o *= tab.a[i].iter().zip(&pc).map(|(a, p)| a * p).sum::<f64>();
                }
            }
            out
        }
    }

    /// All rooted trees with 1..=max_order nodes, each once: a tree of order n is a root with a
    /// multiset of smaller trees (chosen as non-increasing indices) whose orders sum to n - 1.
    fn trees(max_order: usize) -> Vec<Tree> {
        fn multisets(
            all: &[Tree],
            left: usize,
            max_idx: usize,
            cur: &mut Vec<Tree>,
            out: &mut Vec<Tree>,
        ) {
            if left == 0 {
                out.push(Tree(cur.clone()));
                return;
            }
            for idx in (0..=max_idx.min(all.len() - 1)).rev() {
                let o = all[idx].order();
                if o <= left {
                    cur.push(all[idx].clone());
                    multisets(all, left - o, idx, cur, out);
                    cur.pop();
                }
            }
        }
        let mut all = vec![Tree(vec![])];
        for n in 2..=max_order {
            let mut new = Vec::new();
            multisets(&all, n - 1, all.len() - 1, &mut Vec::new(), &mut new);
            all.extend(new);
        }
        all
    }

    /// Reference: Butcher's order conditions sum_i b_i Phi_i(t) = 1/gamma(t) for all rooted
    /// trees (HNW I, §II.2, Theorem 2.13); 1, 1, 2, 4, 9 trees of orders 1..5 (17 in all).
    /// Tolerance 1e-14: the coefficients are rationals rounded to f64 (relative 1e-16), the sums
    /// have at most 7^4 terms of magnitude ≤ ~20.
    #[test]
    fn tableaus_satisfy_order_conditions() {
        let ts = trees(5);
        assert_eq!(ts.len(), 17);
        for (name, tab) in [("RKF45", &RKF45), ("DOPRI5", &DOPRI5)] {
            assert_eq!(tab.c.len(), tab.stages);
            assert_eq!(tab.a.len(), tab.stages);
            for (i, row) in tab.a.iter().enumerate() {
                assert_eq!(row.len(), i, "{name} row {i}");
                let sum: f64 = row.iter().sum();
                assert!(
                    (sum - tab.c[i]).abs() < 1e-14,
                    "{name}: c_{i} = {} but row sum {sum}",
                    tab.c[i]
                );
            }
            for j in 0..tab.stages {
                assert!(
                    (tab.e[j] - (tab.b[j] - tab.b_hat[j])).abs() < 1e-16,
                    "{name}: e_{j}"
                );
            }
            for tree in &ts {
                let phi = tree.phi(tab);
                let target = 1.0 / tree.gamma();
                let order = tree.order();
                let got: f64 = tab.b.iter().zip(&phi).map(|(b, p)| b * p).sum();
                assert!(
                    (got - target).abs() < 1e-14,
                    "{name} b: tree {tree:?} order {order}: {got} vs {target}"
                );
                let got_hat: f64 = tab.b_hat.iter().zip(&phi).map(|(b, p)| b * p).sum();
                if order <= 4 {
                    assert!(
                        (got_hat - target).abs() < 1e-14,
                        "{name} b_hat: tree {tree:?}: {got_hat} vs {target}"
                    );
                }
            }
            // The embedded solution is of order exactly 4: some order-5 condition fails.
            assert!(ts.iter().filter(|t| t.order() == 5).any(|t| {
                let phi = t.phi(tab);
                let got: f64 = tab.b_hat.iter().zip(&phi).map(|(b, p)| b * p).sum();
                (got - 1.0 / t.gamma()).abs() > 1e-6
            }));
            if tab.fsal {
                // FSAL: the last row is the propagated weights, at c = 1, with b_s = 0.
                assert_eq!(tab.a[tab.stages - 1], &tab.b[..tab.stages - 1]);
                assert_eq!(tab.c[tab.stages - 1], 1.0);
                assert_eq!(tab.b[tab.stages - 1], 0.0);
            }
        }
    }

    // ---------------------------------------------------------------- 1. convergence order

    /// Error norm (Euclidean) at T of `n` fixed steps from (0, y0), against `exact`.
    fn fixed_global_error<S: OdeSystem<Error = String>>(
        method: Method,
        sys: &mut S,
        y0: &[f64],
        t_final: f64,
        exact: &[f64],
        n: usize,
    ) -> f64 {
        let dim = y0.len();
        let mut integ = Integrator::new(settings(method, 1e-6, &vec![1e-6; dim]), dim);
        let (mut t, mut y) = (0.0, y0.to_vec());
        let h = t_final / n as f64;
        for _ in 0..n {
            integ.fixed_step(sys, &mut t, &mut y, h).unwrap();
        }
        y.iter()
            .zip(exact)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt()
    }

    /// Reference: exact solutions (cos t, -sin t) of the oscillator to T = 4 (h = T/8 .. T/64)
    /// and exp(-t^2) of y' = -2ty to T = 2 (h = T/20 .. T/160; non-autonomous, so the nodes c
    /// matter). Both methods propagate the 5th-order solution, so the global error is O(h^5):
    /// expected observed order log2(e(h)/e(h/2)) = 5, accepted band [4.8, 5.5] (pre-asymptotic
    /// values up to ≈ 5.4 at the coarsest pair). Fehlberg's own 4th-order propagation would give
    /// ≈ 4 and fail. (The full set of nonlinear order conditions is checked exactly by
    /// `tableaus_satisfy_order_conditions`; for scalar nonlinear problems such as tan t, DOPRI5's
    /// small principal error constants make the observed order erratic at these step sizes.)
    #[test]
    fn fixed_step_global_convergence_order_is_five() {
        for method in METHODS {
            let t_osc: f64 = 4.0;
            let cases: [(&str, Vec<f64>); 2] = [
                (
                    "oscillator",
                    [8, 16, 32, 64]
                        .iter()
                        .map(|&n| {
                            fixed_global_error(
                                method,
                                &mut Oscillator,
                                &[1.0, 0.0],
                                t_osc,
                                &[t_osc.cos(), -t_osc.sin()],
                                n,
                            )
                        })
                        .collect(),
                ),
                (
                    "gauss",
                    [20, 40, 80, 160]
                        .iter()
                        .map(|&n| {
                            fixed_global_error(
                                method,
                                &mut Gaussian,
                                &[1.0],
                                2.0,
                                &[(-4.0_f64).exp()],
                                n,
                            )
                        })
                        .collect(),
                ),
            ];
            for (label, errs) in &cases {
                let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
                println!(
                    "{method:?} {label}: errors {}, observed orders {orders:.3?}",
                    sci(errs)
                );
                for p in &orders {
                    assert!(
                        (4.8..=5.5).contains(p),
                        "{method:?} {label}: observed order {p} ({errs:?})"
                    );
                }
            }
        }
    }

    /// y' = y^2, y = 1 / (1 - t) from y(0) = 1 (nonlinear).
    struct Square;
    impl OdeSystem for Square {
        type Error = String;
        fn dimension(&self) -> usize {
            1
        }
        fn derivative(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
            dy[0] = y[0] * y[0];
            Ok(())
        }
    }

    /// Reference: the embedded estimate e = y5 - y4 of one step is the local error of the
    /// 4th-order solution, O(h^5): one step from (0, 1) on y' = y^2 with h = 0.1 .. 0.0125
    /// should show log2(e(h)/e(h/2)) ≈ 5; accepted band [4.8, 5.3] (observed ≈ 5.02–5.16).
    /// Also: the estimate is pessimistic for the propagated solution (|e| > true error).
    #[test]
    fn embedded_error_estimate_scales_as_h_to_the_fifth() {
        for method in METHODS {
            let mut integ = Integrator::new(settings(method, 1e-6, &[1e-6]), 1);
            let mut ests = Vec::new();
            for h in [0.1, 0.05, 0.025, 0.0125] {
                let (mut t, mut y) = (0.0, [1.0]);
                let est = integ.fixed_step(&mut Square, &mut t, &mut y, h).unwrap();
                let true_error = (y[0] - 1.0 / (1.0 - h)).abs();
                assert!(
                    est > true_error,
                    "{method:?} h {h}: estimate {est:e} vs true {true_error:e}"
                );
                ests.push(est);
            }
            let orders: Vec<f64> = ests.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
            println!(
                "{method:?}: estimates {}, observed orders {orders:.3?}",
                sci(&ests)
            );
            for p in &orders {
                assert!(
                    (4.8..=5.3).contains(p),
                    "{method:?}: estimate order {p} ({ests:?})"
                );
            }
        }
    }

    // ---------------------------------------------------------------- 2. adaptive accuracy

    /// Reference: the oscillator's exact solution (cos T, -sin T) at T = 10 periods = 20 pi from
    /// (1, 0). With rtol = atol = tol the final error (max norm) must (a) drop by at least 3x
    /// for each tenfold tightening of tol over 1e-6 .. 1e-10 (expected ≈ tol^0.8, i.e. ≈ 6x per
    /// decade, as the step count grows like tol^(-1/5)) and (b) stay below 100 tol.
    #[test]
    fn adaptive_error_follows_tolerance() {
        let t_end = 20.0 * PI;
        for method in METHODS {
            let mut errors = Vec::new();
            for k in 6..=10 {
                let tol = 10f64.powi(-k);
                let mut integ = Integrator::new(settings(method, tol, &[tol, tol]), 2);
                let (mut t, mut y) = (0.0, [1.0, 0.0]);
                run(
                    &mut integ,
                    &mut Oscillator,
                    &mut t,
                    &mut y,
                    t_end,
                    1_000_000,
                )
                .unwrap();
                let err = (y[0] - t_end.cos()).abs().max((y[1] + t_end.sin()).abs());
                let st = integ.stats();
                println!(
                    "{method:?} tol {tol:.0e}: error {err:.3e} ({:.2} tol), {} steps, {} rejected",
                    err / tol,
                    st.steps,
                    st.rejected_steps
                );
                assert!(
                    err < 100.0 * tol,
                    "{method:?} tol {tol:e}: error {err:e} above 100 tol"
                );
                errors.push(err);
            }
            for w in errors.windows(2) {
                assert!(
                    w[0] / w[1] >= 3.0,
                    "{method:?}: error ratio {} per decade ({errors:?})",
                    w[0] / w[1]
                );
            }
        }
    }

    // ---------------------------------------------------------------- 3. Hertz impacts

    /// A mass between two Hertz walls at x = ±gap: F = -K max(0, x - gap)^1.5 + K max(0,
    /// -x - gap)^1.5, no damping. Bearing-like numbers: a 10 g ball, K = 1e10 N/m^1.5, 1 m/s.
    struct HertzBox {
        mass: f64,
        stiffness: f64,
        gap: f64,
    }
    impl HertzBox {
        fn penetrations(&self, x: f64) -> (f64, f64) {
            ((x - self.gap).max(0.0), (-x - self.gap).max(0.0))
        }
        /// 1/2 m v^2 + (2/5) K (d+^2.5 + d-^2.5), J.
        fn energy(&self, y: &[f64]) -> f64 {
            let (dp, dm) = self.penetrations(y[0]);
            0.5 * self.mass * y[1] * y[1] + 0.4 * self.stiffness * (dp.powf(2.5) + dm.powf(2.5))
        }
    }
    impl OdeSystem for HertzBox {
        type Error = String;
        fn dimension(&self) -> usize {
            2
        }
        fn derivative(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
            let (dp, dm) = self.penetrations(y[0]);
            dy[0] = y[1];
            dy[1] = self.stiffness * (dm.powf(1.5) - dp.powf(1.5)) / self.mass;
            Ok(())
        }
    }

    /// Contact state of the box: 0 free, 1 on the +gap wall, -1 on the -gap wall.
    fn contact_state(sys: &HertzBox, x: f64) -> i8 {
        match sys.penetrations(x) {
            (dp, _) if dp > 0.0 => 1,
            (_, dm) if dm > 0.0 => -1,
            _ => 0,
        }
    }

    /// Reference: the exact energy E = 1/2 m v^2 + (2/5) K d^2.5 is conserved. Contact time
    /// ≈ 3.2 (m/K)^0.4 v0^-0.2 ≈ 51 us, peak approach (5 m v0^2 / 4K)^0.4 ≈ 17 um, flights of
    /// 2 ms between the walls: 10.5 ms give 5 contacts (10 onsets/exits). Tolerances rtol = tol,
    /// atol = (1e-3 tol m, tol m/s), the scales of x (the 1 mm gap) and v (1 m/s).
    ///
    /// Bound per step, from the tolerance: an accepted step has RMS(e_i / sc_i) ≤ 1, so
    /// |e_i| ≤ √2 sc_i, and errors of that size in x and v change the energy by at most
    /// `allowed = √2 (|F| sc_x + m |v| sc_v)` (|F|, |v|, sc the larger of the step's two ends).
    /// Note that sc_x ≈ rtol |x| ≈ 1e-3 tol m is coarse against the 17 um approach, so during a
    /// contact `allowed` is ≈ 100 tol E per step.
    /// - **smooth steps** (free flight, which every RK method integrates exactly, or within one
    ///   contact, and not next to an onset/exit step): |ΔE| ≤ 2 allowed (observed ≤ 0.6: the
    ///   estimate is pessimistic for the propagated 5th-order solution);
    /// - **onset/exit steps** (straddling d = 0, where the force ~ d^1.5 has a singular second
    ///   derivative) **and their two neighbours** (d tiny at one end, derivatives of order ≥ 4
    ///   ~ d^-0.5): the embedded estimate under-reports the true error there, by a factor that
    ///   depends on where in the step the onset falls (for a force ~ (t - τ)+^1.5: median
    ///   ≈ 10–14, up to ~1e4 for unlucky τ/h, computed from the tables), so |ΔE| ≤ 1e4
    ///   allowed (observed ≤ 270; neighbours up to ≈ 5).
    ///
    /// Overall: max |E - E0| / E0 over the run < 2e4 tol (observed ≈ 100–3000 tol), and it falls
    /// by at least 100x from tol = 1e-6 to 1e-10.
    #[test]
    fn hertz_impacts_conserve_energy() {
        for method in METHODS {
            let mut drifts = Vec::new();
            for tol in [1e-6, 1e-8, 1e-10] {
                let mut sys = HertzBox {
                    mass: 0.01,
                    stiffness: 1e10,
                    gap: 1e-3,
                };
                let atol = [1e-3 * tol, tol];
                let mut integ = Integrator::new(
                    Settings {
                        method,
                        relative_tolerance: vec![tol; atol.len()],
                        absolute_tolerance: atol.to_vec(),
                        initial_step: 1e-6,
                        min_step: 1e-14,
                        max_step: 1e-3,
                        vectors: Vec::new(),
                    },
                    2,
                );
                let (mut t, mut y) = (0.0, [0.0, 1.0]);
                let e0 = sys.energy(&y);
                let t_end = 10.5e-3;
                let mut drift: f64 = 0.0;
                // Per accepted step: (straddles an onset or exit, |dE| / allowed).
                let mut log: Vec<(bool, f64)> = Vec::new();
                let mut contacts = 0;
                let mut max_depth: f64 = 0.0;
                while t < t_end {
                    let before = y;
                    integ.step(&mut sys, &mut t, &mut y, t_end).unwrap();
                    if before[1].signum() != y[1].signum() {
                        contacts += 1;
                    }
                    let (dp, dm) = sys.penetrations(y[0]);
                    max_depth = max_depth.max(dp).max(dm);
                    let force = |x: f64| {
                        let (dp, dm) = sys.penetrations(x);
                        sys.stiffness * (dp.powf(1.5) + dm.powf(1.5))
                    };
                    let (x_max, v_max) = (
                        before[0].abs().max(y[0].abs()),
                        before[1].abs().max(y[1].abs()),
                    );
                    let allowed = std::f64::consts::SQRT_2
                        * (force(before[0]).max(force(y[0])) * (atol[0] + tol * x_max)
                            + sys.mass * v_max * (atol[1] + tol * v_max));
                    let ratio = (sys.energy(&y) - sys.energy(&before)).abs() / allowed;
                    log.push((
                        contact_state(&sys, y[0]) != contact_state(&sys, before[0]),
                        ratio,
                    ));
                    drift = drift.max((sys.energy(&y) - e0).abs() / e0);
                }
                let crossings = log.iter().filter(|l| l.0).count();
                let near_onset = |i: usize| {
                    log[i.saturating_sub(1)..(i + 2).min(log.len())]
                        .iter()
                        .any(|l| l.0)
                };
                let (mut smooth_ratio, mut onset_ratio) = (0.0_f64, 0.0_f64);
                for (i, &(_, ratio)) in log.iter().enumerate() {
                    if near_onset(i) {
                        onset_ratio = onset_ratio.max(ratio);
                    } else {
                        smooth_ratio = smooth_ratio.max(ratio);
                    }
                }
                let st = integ.stats();
                println!(
                    "{method:?} tol {tol:.0e}: max |E - E0|/E0 {drift:.3e} ({:.0} tol); \
                     largest |dE|/allowed: smooth steps {smooth_ratio:.2}, onset/exit steps and \
                     neighbours {onset_ratio:.1}; {contacts} contacts, max approach \
                     {max_depth:.3e} m, {} steps, {} rejected, min step {:.3e} s",
                    drift / tol,
                    st.steps,
                    st.rejected_steps,
                    st.min_step_s
                );
                assert_eq!(contacts, 5, "{method:?}: expected 5 contacts");
                assert_eq!(crossings, 10, "{method:?}: expected 10 onsets and exits");
                assert!(max_depth > 1.5e-5, "the steps did not sample the contacts");
                assert!(
                    smooth_ratio <= 2.0,
                    "{method:?} tol {tol:e}: smooth step |dE| = {smooth_ratio} allowed"
                );
                assert!(
                    onset_ratio <= 1e4,
                    "{method:?} tol {tol:e}: onset step |dE| = {onset_ratio} allowed"
                );
                assert!(
                    drift < 2e4 * tol,
                    "{method:?} tol {tol:e}: energy error {drift:e}"
                );
                drifts.push(drift);
            }
            assert!(drifts[2] < drifts[0] / 100.0, "{method:?}: {drifts:?}");
        }
    }

    // ---------------------------------------------------------------- 4. statistics

    /// Reference: counting by hand. RKF45: 6 evaluations per accepted step plus 5 per rejected
    /// trial (k_0 reused); DOPRI5 with FSAL: 1 for the first k_0 plus 6 per trial, plus 1 after
    /// each state_modified; ROS34PW2: 4 per accepted step (`f(t, y)` and three stages) plus 3
    /// per rejected trial; its Jacobians (as many as the system was asked for) one per
    /// `JACOBIAN_REUSE_STEPS` accepted steps at least and one per trial at most (none for the
    /// explicit pairs).
    /// Exact equality; min/max against the returned step sizes (exact), arrival exactly at
    /// t_end (bitwise).
    #[test]
    fn stats_count_exactly_and_last_step_lands_on_t_end() {
        for method in [Method::Rkf45, Method::Dopri5, Method::Ros34pw2] {
            // A large first step at a tight tolerance forces rejections.
            let mut s = settings(method, 1e-10, &[1e-10, 1e-10]);
            s.initial_step = 2.0;
            let mut integ = Integrator::new(s, 2);
            let mut sys = Counting {
                inner: Oscillator,
                calls: 0,
                jacobians: 0,
            };
            let (mut t, mut y) = (0.0, [1.0, 0.0]);
            let t_end = 7.123_456_789;
            let (mut min_h, mut max_h, mut calls) = (f64::INFINITY, 0.0_f64, 0u64);
            let mut modified = 0u64;
            while t < t_end {
                let before = t;
                let h = integ.step(&mut sys, &mut t, &mut y, t_end).unwrap();
                assert!(h > 0.0 && t <= t_end);
                if t < t_end {
                    assert_eq!(t, before + h);
                }
                min_h = min_h.min(h);
                max_h = max_h.max(h);
                calls += 1;
                if calls % 50 == 0 && t < t_end {
                    integ.state_modified();
                    modified += 1;
                }
            }
            assert_eq!(
                t.to_bits(),
                t_end.to_bits(),
                "did not land exactly on t_end"
            );
            let st = integ.stats().clone();
            println!("{method:?}: {st:?}, {modified} state_modified calls");
            assert!(
                st.rejected_steps > 0,
                "{method:?}: the test should force rejections"
            );
            assert_eq!(st.steps, calls);
            assert_eq!(st.rhs_evaluations, sys.calls);
            let expected = match method {
                Method::Rkf45 => 6 * st.steps + 5 * st.rejected_steps,
                Method::Dopri5 => 1 + 6 * (st.steps + st.rejected_steps) + modified,
                Method::Ros34pw2 => 4 * st.steps + 3 * st.rejected_steps,
            };
            assert_eq!(st.jacobian_evaluations, sys.jacobians, "{method:?}");
            if method == Method::Ros34pw2 {
                let fewest = st.steps.div_ceil(JACOBIAN_REUSE_STEPS as u64);
                assert!(
                    (fewest..=st.steps + st.rejected_steps).contains(&st.jacobian_evaluations),
                    "{st:?}"
                );
            } else {
                assert_eq!(st.jacobian_evaluations, 0);
            }
            assert_eq!(st.rhs_evaluations, expected, "{method:?}");
            assert_eq!(st.min_step_s, min_h);
            assert_eq!(st.max_step_s, max_h);
            // t >= t_end: nothing happens.
            assert_eq!(integ.step(&mut sys, &mut t, &mut y, t_end).unwrap(), 0.0);
            assert_eq!(integ.stats().steps, calls);
        }
    }

    /// Reference: a short landing step does not ratchet the proposed step size down — with
    /// output times every 0.3 s on the oscillator (natural step ≈ 0.1 s at tol 1e-6 would give
    /// several steps per interval anyway), the total step count with outputs stays within 1.5x
    /// of the count without, plus one landing step per output interval.
    #[test]
    fn frequent_output_times_do_not_shrink_steps() {
        for method in METHODS {
            let tol = 1e-6;
            let mut free = Integrator::new(settings(method, tol, &[tol, tol]), 2);
            let (mut t, mut y) = (0.0, [1.0, 0.0]);
            run(&mut free, &mut Oscillator, &mut t, &mut y, 30.0, 100_000).unwrap();
            let mut out = Integrator::new(settings(method, tol, &[tol, tol]), 2);
            let (mut t, mut y) = (0.0, [1.0, 0.0]);
            for k in 1..=100 {
                run(
                    &mut out,
                    &mut Oscillator,
                    &mut t,
                    &mut y,
                    0.3 * k as f64,
                    100_000,
                )
                .unwrap();
            }
            let (a, b) = (free.stats().steps, out.stats().steps);
            println!("{method:?}: {a} steps free, {b} with 100 output times");
            assert!(
                (b as f64) < 1.5 * a as f64 + 100.0,
                "{method:?}: {b} vs {a}"
            );
        }
    }

    /// ROS34PW2 on output intervals `L` with `max_step = 0.505 L`, where the error at the cap
    /// is a few hundredths to a few tenths of the tolerance: once the steps have grown, each
    /// interval is two halves (`L/2` each, within the cap). Tolerance: at most 2.05 steps an
    /// interval over the last 150 of 200 (a rejection or two allowed). The test fails if the
    /// PI memory takes the halves' errors (`pi_memory_skips_shortened_steps` false): at these
    /// tolerances the steps then cycle at three an interval (measured 3.0 at 5e-5).
    #[test]
    fn sample_grid_keeps_two_steps_an_interval_at_the_cap() {
        let l = 0.1;
        for tol in [1e-4, 5e-5, 2e-5, 1e-5] {
            let mut s = settings(Method::Ros34pw2, tol, &[tol, tol]);
            s.max_step = 0.505 * l;
            let mut integ = Integrator::new(s, 2);
            let (mut t, mut y) = (0.0, [1.0, 0.0]);
            let mut before = 0;
            for k in 1..=200 {
                run(
                    &mut integ,
                    &mut Oscillator,
                    &mut t,
                    &mut y,
                    l * k as f64,
                    1000,
                )
                .unwrap();
                if k == 50 {
                    before = integ.stats().steps;
                }
            }
            let per_interval = (integ.stats().steps - before) as f64 / 150.0;
            println!("tol {tol:e}: {per_interval:.3} steps an interval");
            assert!(
                per_interval <= 2.05,
                "tol {tol:e}: {per_interval} steps an interval"
            );
        }
    }

    /// Reference: identical inputs give bit-identical outputs and statistics.
    #[test]
    fn deterministic() {
        let go = || {
            let mut integ = Integrator::new(settings(Method::Dopri5, 1e-8, &[1e-8, 1e-8]), 2);
            let mut sys = HertzBox {
                mass: 0.01,
                stiffness: 1e10,
                gap: 1e-3,
            };
            let (mut t, mut y) = (0.0, [0.0, 1.0]);
            run(&mut integ, &mut sys, &mut t, &mut y, 5e-3, 1_000_000).unwrap();
            (
                y[0].to_bits(),
                y[1].to_bits(),
                integ.stats().steps,
                integ.stats().rejected_steps,
            )
        };
        assert_eq!(go(), go());
    }

    // ---------------------------------------------------------------- 5. errors

    /// x' = v, v' = -x, but NaN in dv/dt for t > 0.5.
    struct NanAfter(f64);
    impl OdeSystem for NanAfter {
        type Error = String;
        fn dimension(&self) -> usize {
            2
        }
        fn derivative(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
            dy[0] = y[1];
            dy[1] = if t > self.0 { f64::NAN } else { -y[0] };
            Ok(())
        }
    }

    /// Reference: every step's last stages sit at c = 1, so steps are accepted only up to
    /// t ≤ 0.5; the error must come at a step start within min_step of 0.5, name component 1,
    /// and come after finitely many calls (bound 10_000).
    #[test]
    fn nan_derivative_gives_non_finite() {
        for method in METHODS {
            let mut s = settings(method, 1e-8, &[1e-8, 1e-8]);
            s.min_step = 1e-9;
            let mut integ = Integrator::new(s, 2);
            let (mut t, mut y) = (0.0, [1.0, 0.0]);
            let err = run(&mut integ, &mut NanAfter(0.5), &mut t, &mut y, 1.0, 10_000).unwrap_err();
            println!("{method:?}: {err} after {:?}", integ.stats());
            match err {
                IntegratorError::NonFinite { t: te, component } => {
                    assert_eq!(component, 1);
                    assert_eq!(te, t, "t is left at the start of the failed step");
                    assert!(te <= 0.5 && te > 0.5 - 1e-9, "{method:?}: t = {te}");
                }
                other => panic!("{method:?}: expected NonFinite, got {other}"),
            }
            assert!(err.to_string().contains("component 1"));
            // Non-finite at the start point itself: immediate, no step taken.
            let mut integ = Integrator::new(settings(method, 1e-8, &[1e-8, 1e-8]), 2);
            let (mut t, mut y) = (0.0, [1.0, f64::INFINITY]);
            let e = integ
                .step(&mut Oscillator, &mut t, &mut y, 1.0)
                .unwrap_err();
            assert!(
                matches!(
                    e,
                    IntegratorError::NonFinite {
                        t: 0.0,
                        component: 0
                    }
                ),
                "{e}"
            );
        }
    }

    /// z' = 1 (integrated exactly: no error), plus the oscillator. atol = (1, 1e-30, 1),
    /// rtol = 1e-30 and min_step = initial_step = 0.1: the first trial at min_step is rejected
    /// and the worst component is the oscillator's x (index 1), whose tolerance is impossible.
    struct Ramped;
    impl OdeSystem for Ramped {
        type Error = String;
        fn dimension(&self) -> usize {
            3
        }
        fn derivative(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
            dy[0] = 1.0;
            dy[1] = y[2];
            dy[2] = -y[1];
            Ok(())
        }
    }

    /// Reference: StepTooSmall at t = 0 with step = min_step = 0.1, error norm > 1, worst
    /// component 1; t and y unchanged; one rejected trial counted.
    #[test]
    fn impossible_tolerance_gives_step_too_small() {
        for method in METHODS {
            let mut s = settings(method, 1e-30, &[1.0, 1e-30, 1.0]);
            s.min_step = 0.1;
            s.initial_step = 0.1;
            let mut integ = Integrator::new(s, 3);
            let (mut t, mut y) = (0.0, [0.0, 1.0, 0.0]);
            let err = integ.step(&mut Ramped, &mut t, &mut y, 1.0).unwrap_err();
            println!("{method:?}: {err}");
            match err {
                IntegratorError::StepTooSmall {
                    t: te,
                    step,
                    error_norm,
                    worst_component,
                } => {
                    assert_eq!(te, 0.0);
                    assert_eq!(step, 0.1);
                    assert!(error_norm > 1.0);
                    assert_eq!(worst_component, 1);
                }
                ref other => panic!("{method:?}: expected StepTooSmall, got {other}"),
            }
            let msg = err.to_string();
            assert!(
                msg.contains("t = 0") && msg.contains("1.000e-1 s") && msg.contains("component 1"),
                "{msg}"
            );
            assert_eq!((t, y), (0.0, [0.0, 1.0, 0.0]));
            assert_eq!(integ.stats().rejected_steps, 1);
            assert_eq!(integ.stats().steps, 0);
        }
    }

    /// Reference: a min_step below the resolution of t gives StepTooSmall, not a step that
    /// leaves t unchanged (an endless loop for the caller).
    #[test]
    fn step_below_time_resolution_is_an_error() {
        let mut s = settings(Method::Dopri5, 1e-30, &[1e-30, 1e-30]);
        s.min_step = 1e-20;
        s.initial_step = 1e-20;
        let mut integ = Integrator::new(s, 2);
        let (mut t, mut y) = (1.0, [1.0, 0.0]);
        let err = run(&mut integ, &mut Oscillator, &mut t, &mut y, 2.0, 10_000).unwrap_err();
        assert!(matches!(err, IntegratorError::StepTooSmall { .. }), "{err}");
    }

    /// Fails with a System error once t > 0.3.
    struct FailsAfter;
    impl OdeSystem for FailsAfter {
        type Error = String;
        fn dimension(&self) -> usize {
            1
        }
        fn derivative(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
            if t > 0.3 {
                return Err(format!("ball left its groove at t = {t}"));
            }
            dy[0] = -y[0];
            Ok(())
        }
    }

    /// Reference: the system's own error comes back unchanged inside System, with its message
    /// in the Display text; t stays at or before 0.3.
    #[test]
    fn system_error_is_propagated() {
        for method in METHODS {
            let mut integ = Integrator::new(settings(method, 1e-8, &[1e-8]), 1);
            let (mut t, mut y) = (0.0, [1.0]);
            let err = run(&mut integ, &mut FailsAfter, &mut t, &mut y, 1.0, 10_000).unwrap_err();
            match &err {
                IntegratorError::System(msg) => assert!(msg.starts_with("ball left its groove")),
                other => panic!("{method:?}: expected System, got {other}"),
            }
            assert!(err.to_string().contains("ball left its groove"));
            assert!(t <= 0.3);
            let _: &dyn std::error::Error = &err;
        }
    }

    // ---------------------------------------------------------------- cost

    /// dy = -1e-3 y, dimension 200: as cheap as a right-hand side gets.
    struct Decay(usize);
    impl OdeSystem for Decay {
        type Error = String;
        fn dimension(&self) -> usize {
            self.0
        }
        fn derivative(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
            for (d, &v) in dy.iter_mut().zip(y) {
                *d = -1e-3 * v;
            }
            Ok(())
        }
    }

    /// Rough overhead per accepted step, excluding the RHS, for dimension 200 (no assertion).
    /// `cargo test --release --lib dynamics::integrator::tests::cost -- --ignored --nocapture`
    #[test]
    #[ignore]
    fn cost_per_step_dimension_200() {
        use std::hint::black_box;
        use std::time::Instant;
        let n = 200;
        let steps = 200_000u64;
        let mut sys = Decay(n);
        // RHS alone.
        let y = vec![1.0; n];
        let mut dy = vec![0.0; n];
        let start = Instant::now();
        for i in 0..steps {
            sys.derivative(i as f64, black_box(&y), &mut dy).unwrap();
            black_box(&mut dy);
        }
        let rhs_ns = start.elapsed().as_nanos() as f64 / steps as f64;
        for method in METHODS {
            let mut integ = Integrator::new(
                Settings {
                    method,
                    relative_tolerance: vec![1e-6; n],
                    absolute_tolerance: vec![1e-6; n],
                    initial_step: 1e-3,
                    min_step: 1e-3,
                    max_step: 1e-3,
                    vectors: Vec::new(),
                },
                n,
            );
            let (mut t, mut y) = (0.0, vec![1.0; n]);
            let start = Instant::now();
            for _ in 0..steps {
                integ.step(&mut sys, &mut t, &mut y, f64::INFINITY).unwrap();
            }
            let total = start.elapsed().as_nanos() as f64 / steps as f64;
            let st = integ.stats();
            let evals = st.rhs_evaluations as f64 / st.steps as f64;
            assert_eq!(st.rejected_steps, 0);
            println!(
                "{method:?}, n = {n}: {total:.0} ns per step, {evals:.2} RHS per step at \
                 {rhs_ns:.0} ns -> overhead {:.0} ns per step",
                total - evals * rhs_ns
            );
        }
    }
}

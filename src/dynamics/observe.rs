//! What the fast loop hands its observers: a [`Sample`] at each sample time and, when a sink
//! asks, a [`StepEvent`] after every accepted integration step. Sinks only read: the dynamics
//! never calls a logger, and a sink cannot change the run. The observers themselves live with
//! the layer that uses them (statistics in [`crate::observed`], wear in [`crate::wear`],
//! stability in [`crate::stability`], files in [`crate::output`]).

use serde::Serialize;

/// One ball at a sample time. Loads in N, angles in rad, speeds in rad/s and m/s, powers in W.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct BallSample {
    /// Centre (m) and orientation (unit quaternion `[w, x, y, z]`), bearing frame.
    pub position: [f64; 3],
    pub orientation: [f64; 4],
    pub inner_load: f64,
    pub outer_load: f64,
    pub inner_contact_angle: f64,
    pub outer_contact_angle: f64,
    /// Orbital speed of the ball centre about the bearing axis.
    pub orbital_speed: f64,
    /// The ball's rotation speed relative to its orbiting frame.
    pub spin_speed: f64,
    /// Load-weighted mean sliding speed over each contact ellipse.
    pub inner_slip_speed: f64,
    pub outer_slip_speed: f64,
    /// Friction power at each contact.
    pub inner_power: f64,
    pub outer_power: f64,
    /// `int p |v| dA` at each contact, N m/s.
    pub inner_pressure_slip: f64,
    pub outer_pressure_slip: f64,
    /// Pocket contact: load (sum over its contact points), friction power, `sum Q |v|`.
    pub pocket_load: f64,
    pub pocket_power: f64,
    pub pocket_pressure_slip: f64,
}

/// The bearing at one sample time.
#[derive(Debug, Clone, Serialize)]
pub struct Sample {
    /// s
    pub time: f64,
    pub balls: Vec<BallSample>,
    /// Inner ring centre displacement, m.
    pub inner_ring_position: [f64; 3],
    /// Cage centre (m), orientation (unit quaternion `[w, x, y, z]`), velocity (m/s) and
    /// angular velocity (rad/s), bearing frame.
    pub cage_position: [f64; 3],
    pub cage_orientation: [f64; 4],
    pub cage_velocity: [f64; 3],
    pub cage_angular_velocity: [f64; 3],
    /// Guide land contact: normal load (N), friction power (W), `int p |v| dA` (N m/s).
    pub land_load: f64,
    pub land_power: f64,
    pub land_pressure_slip: f64,
    /// Worn volumes accumulated since the start of the run.
    pub wear: super::state::Wear,
}

/// The cage contacts at the end of an accepted integration step (for events shorter than the
/// sample interval, such as pocket collisions, and for wear maps).
#[derive(Debug, Clone, Copy)]
pub struct StepEvent<'a> {
    /// End of the step, s.
    pub time: f64,
    /// Its length, s.
    pub step: f64,
    /// Each pocket's contact with its ball.
    pub pockets: &'a [crate::interfaces::ball_pocket::PocketOutput],
    /// The guide land's contact, and its touching faces `(face, pressure Pa, sliding speed
    /// m/s)`.
    pub land: &'a crate::interfaces::cage_land::LandOutput,
    pub land_faces: &'a [(u32, f64, f64)],
    /// The state at the end of the step (with the worn volumes accumulated since the start of
    /// the run).
    pub state: &'a super::state::State,
}

/// Receives samples (and, if it asks, every accepted step); must not change the run.
pub trait Sink {
    fn record(&mut self, sample: &Sample);

    /// Whether [`Sink::accepted_step`] should be called (it costs a contact evaluation).
    fn wants_steps(&self) -> bool {
        false
    }

    fn accepted_step(&mut self, _event: &StepEvent<'_>) {}
}

/// Keeps every sample in memory (for tests and small runs).
#[derive(Debug, Default)]
pub struct MemorySink {
    pub samples: Vec<Sample>,
}

impl Sink for MemorySink {
    fn record(&mut self, sample: &Sample) {
        self.samples.push(sample.clone());
    }
}

/// Hands every sample to several sinks in turn.
pub struct Fanout<'a> {
    pub sinks: Vec<&'a mut dyn Sink>,
}

impl Sink for Fanout<'_> {
    fn record(&mut self, sample: &Sample) {
        for sink in self.sinks.iter_mut() {
            sink.record(sample);
        }
    }

    fn wants_steps(&self) -> bool {
        self.sinks.iter().any(|s| s.wants_steps())
    }

    fn accepted_step(&mut self, event: &StepEvent<'_>) {
        for sink in self.sinks.iter_mut() {
            if sink.wants_steps() {
                sink.accepted_step(event);
            }
        }
    }
}

//! The seeded start perturbation of a sweep's replicates (`run.ball_start_perturbation_nm`,
//! `run.ball_start_perturbation_seed`): each ball's centre is moved from its quasi-static
//! position by the given distance in a direction drawn uniformly on the unit sphere. The
//! draws come from ChaCha8 (`rand_chacha`, value-stable across platforms and releases) seeded
//! with the seed: ball `j` takes the stream's draws `2j` and `2j + 1` (each the top 53 bits of
//! a `u64`, a uniform number in [0, 1)), `z = 2 u - 1` and `phi = 2 pi v` (Archimedes: `z` is
//! uniform on a sphere). Velocities, orientations, the ring and the cage are left as solved.
//!
//! A few nanometres against Hertz deflections of micrometres change no mean load measurably,
//! but the cage's pocket impacts are chaotic: such a change decorrelates their sequence, so
//! replicates sample the spread of the statistics that depend on it.

use super::state::State;
use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// A uniform number in [0, 1) from the top 53 bits of the next `u64`.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Move each ball's centre in `state` by `distance_m` in its seeded random direction. A
/// distance of 0 leaves the state untouched (bit for bit).
pub fn displace_balls(state: &mut State, distance_m: f64, seed: u64) {
    if distance_m == 0.0 {
        return;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for ball in &mut state.balls {
        let z = 2.0 * unit(&mut rng) - 1.0;
        let phi = 2.0 * std::f64::consts::PI * unit(&mut rng);
        let s = (1.0 - z * z).max(0.0).sqrt();
        ball.position += distance_m * Vector3::new(s * phi.cos(), s * phi.sin(), z);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A state at rest but for the balls on a 21.4 mm circle, moving and turning, and the
    /// cage turning.
    fn state(balls: usize) -> State {
        let mut state = State::at_rest(balls);
        for (j, ball) in state.balls.iter_mut().enumerate() {
            ball.position = Vector3::new(0.0, 0.0214 * (j as f64).cos(), 0.0214 * (j as f64).sin());
            ball.velocity = Vector3::new(0.0, 1.0, 2.0);
            ball.angular_velocity = Vector3::new(1e4, 0.0, 0.0);
        }
        state.cage.angular_velocity = Vector3::new(2800.0, 0.0, 0.0);
        state
    }

    /// Every ball moves by the distance (to 1e-6 of it, the rounding of metre-sized sums),
    /// the same seed gives the same state bit for bit, another seed another one, and 0 moves
    /// nothing.
    #[test]
    fn displacement_has_the_distance_and_follows_the_seed() {
        let before = state(12);
        let mut a = before.clone();
        displace_balls(&mut a, 5e-9, 7);
        for (p, q) in a.balls.iter().zip(&before.balls) {
            let moved = (p.position - q.position).norm();
            assert!((moved - 5e-9).abs() < 5e-15, "moved {moved:e} m");
            assert_eq!(p.velocity, q.velocity);
        }
        let mut again = before.clone();
        displace_balls(&mut again, 5e-9, 7);
        assert_eq!(again, a);
        let mut other = before.clone();
        displace_balls(&mut other, 5e-9, 8);
        assert_ne!(other, a);
        let mut none = before.clone();
        displace_balls(&mut none, 0.0, 7);
        assert_eq!(none, before);
    }

    /// The directions are uniform on the sphere: over 4000 draws the mean of each component
    /// is 0 and of its square 1/3, within 0.03 (more than three standard errors of each).
    #[test]
    fn directions_are_uniform_on_the_sphere() {
        let before = state(4000);
        let mut after = before.clone();
        displace_balls(&mut after, 1.0, 42);
        let n = before.balls.len() as f64;
        let d: Vec<Vector3<f64>> = after
            .balls
            .iter()
            .zip(&before.balls)
            .map(|(p, q)| p.position - q.position)
            .collect();
        for k in 0..3 {
            let mean = d.iter().map(|v| v[k]).sum::<f64>() / n;
            let square = d.iter().map(|v| v[k] * v[k]).sum::<f64>() / n;
            assert!(mean.abs() < 0.03, "component {k}: mean {mean}");
            assert!((square - 1.0 / 3.0).abs() < 0.03, "component {k}: {square}");
        }
    }
}

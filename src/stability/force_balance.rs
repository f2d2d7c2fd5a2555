//! The cage's force balance over its whirl, and the pattern of the pocket forces and the balls'
//! orbital speeds around the rotating load: the evidence for why a cage whirls as it does.
//!
//! **Whirl frame.** `n` the unit vector from the bearing axis to the cage centre in the radial
//! plane (y, z), `t = s x × n` the direction ahead of it (`s` the sign of the shaft speed, so
//! "ahead" is the shaft's sense of rotation). For a cage centre on a circle of radius `e`
//! whirling at `Ω`, Newton's law in that frame reads (Meriam and Kraige, *Engineering
//! Mechanics: Dynamics*, polar coordinates, eq. 2/14)
//!
//! ```text
//!   F_n(land) + F_n(pockets) = m (ë - e Ω²)      time mean: -m e Ω² when e is steady
//!   F_t(land) + F_t(pockets) = m (e dΩ/dt + 2 ė Ω) time mean: 0 for a steady whirl
//! ```
//!
//! so the land (an inner-race land pushes the cage bore towards the axis) supplies the
//! centripetal force `m e Ω²`, and a steady whirl needs a tangential force from the pockets
//! that balances the land's friction, which for a land turning faster than the cage acts
//! against the whirl.
//!
//! **Load frame.** `l` the direction of the radial load, at its angle at time 0 from +y plus
//! its rotation (with the shaft when the scenario says so; fixed otherwise, or when there is
//! no radial load nor moment to turn), `k = s x × l`. The pockets' resultant
//! and the whirl direction expressed in it: a whirl locked to the load has a whirl direction
//! that stays put in this frame (coherence near 1); a whirl with the ball set turns through
//! it (coherence near 0).
//!
//! **Patterns.** Each ball's pocket force on the cage along the ball's own direction of
//! travel (`> 0`: the ball drives the cage forward; `< 0`: the cage drives the ball), and its
//! orbital speed relative to the ball set's mean, binned by the ball's angle ahead of the load
//! direction and by its angle ahead of the whirl direction.
//!
//! **Excursion.** A ball whose orbital speed runs `a` (the first harmonic of that pattern,
//! relative) ahead of and behind the mean as it passes round the load's frame at the
//! relative speed `|ω_load - ω_m|` moves against a cage turning at the mean `ω_m` by
//! `x = a ω_m r / |ω_load - ω_m|` either way (`r` its orbit radius): the integral of a
//! sinusoidal speed difference. While `x` stays inside the pocket's play (half the diametral
//! pocket clearance) a ball can follow its own speed without touching its pocket walls; when
//! it exceeds it, the pockets must drive the slow balls and hold back the fast ones, at
//! places fixed in the load's frame.
//!
//! Every mean is over time (each accepted integration step weighted by its length, so short
//! pocket impacts count), after the start-up transient.

use crate::dynamics::observe::{Sample, Sink, StepEvent};
use crate::model::LoadDirection;
use nalgebra::Vector2;
use serde::Serialize;
use std::f64::consts::TAU;

/// Bins of the patterns around the bearing (30 degrees each: the reference's ball spacing).
pub const BINS: usize = 12;

/// Accumulates the balance and the patterns over a run.
#[derive(Debug, Clone)]
pub struct ForceBalanceSink {
    transient_end: f64,
    cage_mass: f64,
    /// The radial load's direction.
    load: LoadDirection,
    /// +1 or -1: the shaft's sense of rotation about +x.
    sense: f64,
    /// Diametral pocket clearance, m (the scenario's validation keeps it above 0).
    pocket_clearance: f64,
    /// The quasi-static solution's excursion, m, and its balls' orbital speeds relative to
    /// their mean (ball `j` at azimuth `j 360 / z` deg from +y).
    kinematic_excursion: f64,
    kinematic_speeds: Vec<f64>,
    time: f64,
    /// Sums of (value x step), divided by `time` at the end.
    land: Vector2<f64>,
    pockets: Vector2<f64>,
    centripetal: f64,
    pockets_in_load_frame: Vector2<f64>,
    whirl_in_load_frame: Vector2<f64>,
    by_load_angle: Pattern,
    by_whirl_angle: Pattern,
    orbital_speed: f64,
    orbit_radius: f64,
    ball_time: f64,
}

/// Time sums per angular bin.
#[derive(Debug, Clone, Default)]
struct Pattern {
    time: [f64; BINS],
    drive: [f64; BINS],
    orbital_speed: [f64; BINS],
}

/// The cage's time-mean force balance and the patterns (the `cage.force_balance` section of
/// `summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct ForceBalance {
    /// Time the means are over, s.
    pub averaged_over_s: f64,
    /// The land's force on the cage, along `n` (outward from the axis through the cage
    /// centre) and along `t` (ahead of it in the shaft's sense), N.
    pub land_radial_n: f64,
    pub land_tangential_n: f64,
    /// The pockets' resultant force on the cage, along `n` and `t`, N.
    pub pockets_radial_n: f64,
    pub pockets_tangential_n: f64,
    /// `m e Ω²` from the cage centre's instantaneous whirl: the inward force the contacts must
    /// supply on average (their radial sum is about minus this when the orbit radius is
    /// steady), N.
    pub centripetal_n: f64,
    /// The pockets' resultant along the radial load's direction and ahead of it, N: a
    /// resultant that turns with the load stays in this frame; one that does not averages out.
    pub pockets_along_load_n: f64,
    pub pockets_ahead_of_load_n: f64,
    /// The mean direction of the cage centre seen from the load's frame: its angle ahead of
    /// the load, deg, and its length, dimensionless (1: the whirl turns with the load, 0: it
    /// turns through it).
    pub whirl_angle_ahead_of_load_deg: f64,
    pub whirl_load_coherence: f64,
    /// Width of the patterns' bins, deg; bin `i` spans `[i w, (i + 1) w)` ahead of the
    /// reference direction.
    pub bin_width_deg: f64,
    /// Mean pocket force on the cage along the ball's direction of travel, by the ball's angle
    /// ahead of the load direction, N (`> 0`: the ball drives the cage).
    pub pocket_drive_by_load_angle_n: Vec<f64>,
    /// The balls' mean orbital speed by their angle ahead of the load direction, relative to
    /// the ball set's mean, dimensionless (`0.01`: 1 % faster).
    pub orbital_speed_by_load_angle: Vec<f64>,
    /// As `pocket_drive_by_load_angle_n`, by the ball's angle ahead of the whirl direction
    /// `n`, N.
    pub pocket_drive_by_whirl_angle_n: Vec<f64>,
    /// Largest less smallest of `orbital_speed_by_load_angle`, dimensionless.
    pub orbital_speed_variation: f64,
    /// The first harmonic's amplitude `a` of `orbital_speed_by_load_angle`, dimensionless.
    pub orbital_speed_harmonic: f64,
    /// The excursion `x = a ω_m r / |ω_load - ω_m|` a ball following its own speed would make
    /// against the cage, m ([module docs](self)).
    pub ball_excursion_m: f64,
    /// That over the pocket's play (half the diametral pocket clearance as made),
    /// dimensionless: above 1 the pockets must drive the balls at places fixed in the load's
    /// frame.
    pub ball_excursion_over_pocket_play: f64,
    /// The same from the quasi-static solution's orbital speeds (each ball at its kinematic
    /// speed for its place in the load zone, no cage): the prediction before the run,
    /// dimensionless.
    pub kinematic_ball_excursion_over_pocket_play: f64,
    /// The quasi-static solution's orbital speeds relative to their mean, ball `j` at azimuth
    /// `j 360 / z` deg from +y, which is `j 360 / z` less the load's angle at time 0 ahead of
    /// the load (`operating.radial_load_angle_deg`), dimensionless: the pattern the balls
    /// would follow without a cage.
    pub kinematic_orbital_speed_by_ball: Vec<f64>,
}

impl ForceBalanceSink {
    /// `transient_end` (s) starts the means; `cage_mass` (kg); `load` the radial load's
    /// direction ([`crate::model::OperatingPoint::load_direction`]); `shaft_speed` (rad/s) for the
    /// sense of rotation; `pocket_clearance` (m) diametral; `kinematic_excursion` (m) the
    /// quasi-static solution's ([`excursion`]) and `kinematic_speeds` its balls' relative
    /// orbital speeds.
    pub fn new(
        transient_end: f64,
        cage_mass: f64,
        load: LoadDirection,
        shaft_speed: f64,
        pocket_clearance: f64,
        kinematic_excursion: f64,
        kinematic_speeds: Vec<f64>,
    ) -> Self {
        Self {
            transient_end,
            cage_mass,
            load,
            sense: if shaft_speed < 0.0 { -1.0 } else { 1.0 },
            pocket_clearance,
            kinematic_excursion,
            kinematic_speeds,
            time: 0.0,
            land: Vector2::zeros(),
            pockets: Vector2::zeros(),
            centripetal: 0.0,
            pockets_in_load_frame: Vector2::zeros(),
            whirl_in_load_frame: Vector2::zeros(),
            by_load_angle: Pattern::default(),
            by_whirl_angle: Pattern::default(),
            orbital_speed: 0.0,
            orbit_radius: 0.0,
            ball_time: 0.0,
        }
    }

    pub fn balance(&self) -> ForceBalance {
        let t = self.time.max(f64::MIN_POSITIVE);
        let mean_speed = self.orbital_speed / self.ball_time.max(f64::MIN_POSITIVE);
        let speed_pattern: Vec<f64> = (0..BINS)
            .map(|i| {
                let p = &self.by_load_angle;
                if p.time[i] > 0.0 && mean_speed != 0.0 {
                    p.orbital_speed[i] / p.time[i] / mean_speed - 1.0
                } else {
                    0.0
                }
            })
            .collect();
        let (lo, hi) = speed_pattern
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let whirl = self.whirl_in_load_frame / t;
        let harmonic = first_harmonic(&speed_pattern);
        let radius = self.orbit_radius / self.ball_time.max(f64::MIN_POSITIVE);
        let excursion = excursion(harmonic, mean_speed, radius, self.load.speed);
        let play = 0.5 * self.pocket_clearance;
        ForceBalance {
            averaged_over_s: self.time,
            land_radial_n: self.land.x / t,
            land_tangential_n: self.land.y / t,
            pockets_radial_n: self.pockets.x / t,
            pockets_tangential_n: self.pockets.y / t,
            centripetal_n: self.centripetal / t,
            pockets_along_load_n: self.pockets_in_load_frame.x / t,
            pockets_ahead_of_load_n: self.pockets_in_load_frame.y / t,
            whirl_angle_ahead_of_load_deg: whirl.y.atan2(whirl.x).to_degrees(),
            whirl_load_coherence: whirl.norm(),
            bin_width_deg: 360.0 / BINS as f64,
            pocket_drive_by_load_angle_n: self.by_load_angle.mean_drive(),
            orbital_speed_by_load_angle: speed_pattern,
            pocket_drive_by_whirl_angle_n: self.by_whirl_angle.mean_drive(),
            orbital_speed_variation: if hi >= lo { hi - lo } else { 0.0 },
            orbital_speed_harmonic: harmonic,
            ball_excursion_m: excursion,
            ball_excursion_over_pocket_play: excursion / play,
            kinematic_ball_excursion_over_pocket_play: self.kinematic_excursion / play,
            kinematic_orbital_speed_by_ball: self.kinematic_speeds.clone(),
        }
    }
}

impl Pattern {
    fn add(&mut self, angle: f64, drive: f64, orbital_speed: f64, dt: f64) {
        let i = ((angle.rem_euclid(TAU) / TAU * BINS as f64) as usize).min(BINS - 1);
        self.time[i] += dt;
        self.drive[i] += drive * dt;
        self.orbital_speed[i] += orbital_speed * dt;
    }

    fn mean_drive(&self) -> Vec<f64> {
        (0..BINS)
            .map(|i| {
                if self.time[i] > 0.0 {
                    self.drive[i] / self.time[i]
                } else {
                    0.0
                }
            })
            .collect()
    }
}

/// The excursion `x = a ω_m r / |ω_load - ω_m|`, m, of a ball whose orbital speed varies by
/// the relative first harmonic `a` about the mean `ω_m` (rad/s) on an orbit of radius `r`
/// (m) as it passes round a load turning at `ω_load` (rad/s); 0 when the ball set turns with
/// the load (no passing).
pub fn excursion(harmonic: f64, mean_speed: f64, radius: f64, load_speed: f64) -> f64 {
    let passing = (load_speed - mean_speed).abs();
    if passing > 0.0 {
        harmonic * mean_speed.abs() * radius / passing
    } else {
        0.0
    }
}

/// The amplitude of the first harmonic of `values`, sampled at equal steps round a circle:
/// `|(2 / N) sum v_k e^(-i theta_k)|`.
pub fn first_harmonic(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let (c, s) = values
        .iter()
        .enumerate()
        .fold((0.0, 0.0), |(c, s), (k, v)| {
            let theta = TAU * (k as f64 + 0.5) / n;
            (c + v * theta.cos(), s + v * theta.sin())
        });
    2.0 / n * c.hypot(s)
}

/// The radial-plane (y, z) part of a bearing-frame vector.
fn radial(v: &nalgebra::Vector3<f64>) -> Vector2<f64> {
    Vector2::new(v.y, v.z)
}

/// `v` in the frame of the unit vector `u` and `s x × u`: `(v . u, v . (s x × u))`.
fn in_frame(v: Vector2<f64>, u: Vector2<f64>, sense: f64) -> Vector2<f64> {
    let ahead = sense * Vector2::new(-u.y, u.x);
    Vector2::new(v.dot(&u), v.dot(&ahead))
}

impl Sink for ForceBalanceSink {
    fn record(&mut self, _sample: &Sample) {}

    fn wants_steps(&self) -> bool {
        true
    }

    fn accepted_step(&mut self, event: &StepEvent<'_>) {
        if event.time <= self.transient_end {
            return;
        }
        let dt = event.step;
        let s = self.sense;
        let state = event.state;
        let load_angle = self.load.angle(event.time);
        let load = Vector2::new(load_angle.cos(), load_angle.sin());
        let centre = radial(&state.cage.position);
        let e = centre.norm();
        let pockets: Vector2<f64> = event.pockets.iter().map(|p| radial(&p.force_on_cage)).sum();
        self.time += dt;
        // A cage exactly on the axis has no whirl direction; it counts towards the time only.
        let whirl_direction = (e > 0.0).then(|| centre / e);
        if let Some(n) = whirl_direction {
            let velocity = radial(&state.cage.velocity);
            let whirl_speed = (centre.x * velocity.y - centre.y * velocity.x) / (e * e);
            self.land += in_frame(radial(&event.land.force_on_cage), n, s) * dt;
            self.pockets += in_frame(pockets, n, s) * dt;
            self.centripetal += self.cage_mass * e * whirl_speed * whirl_speed * dt;
            self.whirl_in_load_frame += in_frame(n, load, s) * dt;
        }
        self.pockets_in_load_frame += in_frame(pockets, load, s) * dt;
        for (ball, pocket) in state.balls.iter().zip(event.pockets) {
            let r = radial(&ball.position);
            let r2 = r.norm_squared();
            if r2 == 0.0 {
                continue;
            }
            let v = radial(&ball.velocity);
            let orbital_speed = (r.x * v.y - r.y * v.x) / r2;
            let travel = s * Vector2::new(-r.y, r.x) / r2.sqrt();
            let drive = radial(&pocket.force_on_cage).dot(&travel);
            let azimuth = r.y.atan2(r.x);
            self.by_load_angle
                .add(s * (azimuth - load_angle), drive, orbital_speed, dt);
            if let Some(n) = whirl_direction {
                self.by_whirl_angle
                    .add(s * (azimuth - n.y.atan2(n.x)), drive, orbital_speed, dt);
            }
            self.orbital_speed += orbital_speed * dt;
            self.orbit_radius += r2.sqrt() * dt;
            self.ball_time += dt;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::state::State;
    use crate::interfaces::ball_pocket::PocketOutput;
    use crate::interfaces::cage_land::LandOutput;
    use nalgebra::Vector3;

    const MASS: f64 = 5e-3;
    const RADIUS: f64 = 190e-6;
    const PITCH_RADIUS: f64 = 21.4e-3;

    /// A cage whirling at `whirl` rad/s on a circle, pressed on the land by exactly
    /// `m e Ω²` and dragged back by the land's friction `mu m e Ω²`; a ball at the load
    /// direction 1 % faster than the mean drives its pocket forward with half that friction,
    /// a ball opposite 1 % slower is driven by its pocket with the other half (so the couple
    /// leaves the cage's spin alone while their resultant holds the whirl). The balance must
    /// read each of these numbers back. The whole construction, load and whirl, is turned by
    /// the load's angle at time 0; the balls sit `ball_offset` (rad) ahead of the load.
    fn run(whirl: f64, load: LoadDirection, ball_offset: f64) -> ForceBalance {
        let mu = 0.15;
        let centripetal = MASS * RADIUS * whirl * whirl;
        let mut sink = ForceBalanceSink::new(0.0, MASS, load, 6650.0, 0.25e-3, 0.0, Vec::new());
        let mut state = State::at_rest(2);
        let dt = 1e-6;
        for i in 1..=20_000 {
            let time = i as f64 * dt;
            let (s, c) = (load.angle_at_zero + whirl * time).sin_cos();
            let n = Vector3::new(0.0, c, s);
            let t = Vector3::new(0.0, -s, c);
            state.time = time;
            state.cage.position = RADIUS * n;
            state.cage.velocity = RADIUS * whirl * t;
            let (sl, cl) = (load.angle(time) + ball_offset).sin_cos();
            let mut pockets = [PocketOutput::default(); 2];
            for (j, sign) in [1.0, -1.0].into_iter().enumerate() {
                let r = sign * Vector3::new(0.0, cl, sl);
                let travel = sign * Vector3::new(0.0, -sl, cl);
                state.balls[j].position = PITCH_RADIUS * r;
                state.balls[j].velocity = 2900.0 * (1.0 + 0.01 * sign) * PITCH_RADIUS * travel;
                // The fast ball pushes along its travel, the slow one is pushed along its own.
                pockets[j].force_on_cage = sign * 0.5 * mu * centripetal * travel;
            }
            let land = LandOutput {
                force_on_cage: -centripetal * n - mu * centripetal * t,
                ..LandOutput::default()
            };
            sink.accepted_step(&StepEvent {
                time,
                step: dt,
                pockets: &pockets,
                land: &land,
                land_faces: &[],
                state: &state,
            });
        }
        sink.balance()
    }

    fn rotating(speed: f64) -> LoadDirection {
        LoadDirection {
            angle_at_zero: 0.0,
            speed,
        }
    }

    /// Tolerance 1e-9 relative: the construction is exact, the sums round.
    #[test]
    fn a_constructed_whirl_reads_its_balance() {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-12);
        let whirl = 6650.0;
        let c = MASS * RADIUS * whirl * whirl;
        let b = run(whirl, rotating(whirl), 0.0);
        assert!(close(b.centripetal_n, c), "{} vs {c}", b.centripetal_n);
        assert!(close(b.land_radial_n, -c));
        assert!(close(b.land_tangential_n, -0.15 * c));
        // Their resultant holds the whirl against the land's friction, ahead of the load.
        assert!(close(b.pockets_tangential_n, 0.15 * c));
        assert!(b.pockets_radial_n.abs() < 1e-9 * c);
        assert!(close(b.pockets_ahead_of_load_n, 0.15 * c));
        // Drive by load angle: the fast ball in the first bin, the slow one at 180 deg.
        let drive = &b.pocket_drive_by_load_angle_n;
        assert!(close(drive[0], 0.5 * 0.15 * c), "{drive:?}");
        assert!(close(drive[BINS / 2], -0.5 * 0.15 * c), "{drive:?}");
        let speed = &b.orbital_speed_by_load_angle;
        assert!(
            close(speed[0], 0.01) && close(speed[BINS / 2], -0.01),
            "{speed:?}"
        );
        assert!(close(b.orbital_speed_variation, 0.02));
        // A sinusoid sampled at its bin centres has its amplitude as its first harmonic.
        let sine: Vec<f64> = (0..BINS)
            .map(|k| 0.02 * (TAU * (k as f64 + 0.5) / BINS as f64 + 0.3).cos())
            .collect();
        assert!((first_harmonic(&sine) - 0.02).abs() < 1e-15);
        // Its excursion: 0.02 of 2900 rad/s on 21.4 mm, passed at 3750 rad/s.
        let x = excursion(0.02, 2900.0, PITCH_RADIUS, 6650.0);
        assert!((x - 0.02 * 2900.0 * PITCH_RADIUS / 3750.0).abs() < 1e-18);
        // Whirl locked to the load: coherence 1, whirl direction on the load.
        assert!(close(b.whirl_load_coherence, 1.0));
        assert!(b.whirl_angle_ahead_of_load_deg.abs() < 1e-6);
    }

    #[test]
    fn a_whirl_with_the_ball_set_turns_through_the_load_frame() {
        // Whirl at the cage speed, load at the shaft speed: over 20 ms the whirl direction
        // turns through 75 rad of the load's frame, so the length of its mean there is at
        // most 2 / 75 = 0.027 (the mean of a unit vector turning uniformly through an angle
        // A is at most 2 / A long).
        let b = run(2900.0, rotating(6650.0), 0.0);
        assert!(b.whirl_load_coherence < 0.027, "{}", b.whirl_load_coherence);
    }

    /// The same construction turned by 1 rad (the load's angle at time 0, and the whirl with
    /// it) reads the same balance and the same patterns, measured from the load's actual
    /// direction. The balls sit mid-bin (15 deg ahead of the load), so rounding cannot move
    /// one across a bin's edge. Tolerance 1e-9 of each quantity's scale: the sums round
    /// differently; patterns measured from +y instead of the load would put each ball's drive
    /// two bins away and fail by far.
    #[test]
    fn a_turned_load_gives_the_same_balance_and_patterns() {
        let whirl = 6650.0;
        let scale = MASS * RADIUS * whirl * whirl;
        let mid_bin = 0.5 * TAU / BINS as f64;
        let a = run(whirl, rotating(whirl), mid_bin);
        let b = run(
            whirl,
            LoadDirection {
                angle_at_zero: 1.0,
                speed: whirl,
            },
            mid_bin,
        );
        let close = |x: f64, y: f64, s: f64| (x - y).abs() <= 1e-9 * s;
        for (what, x, y) in [
            ("land radial", a.land_radial_n, b.land_radial_n),
            ("land tangential", a.land_tangential_n, b.land_tangential_n),
            (
                "pockets along load",
                a.pockets_along_load_n,
                b.pockets_along_load_n,
            ),
            (
                "pockets ahead of load",
                a.pockets_ahead_of_load_n,
                b.pockets_ahead_of_load_n,
            ),
        ] {
            assert!(close(x, y, scale), "{what}: {x} vs {y}");
        }
        assert!(
            (a.whirl_angle_ahead_of_load_deg - b.whirl_angle_ahead_of_load_deg).abs() < 1e-6,
            "whirl angle {} vs {}",
            a.whirl_angle_ahead_of_load_deg,
            b.whirl_angle_ahead_of_load_deg
        );
        for i in 0..BINS {
            let (x, y) = (
                a.pocket_drive_by_load_angle_n[i],
                b.pocket_drive_by_load_angle_n[i],
            );
            assert!(close(x, y, scale), "drive bin {i}: {x} vs {y}");
            let (x, y) = (
                a.orbital_speed_by_load_angle[i],
                b.orbital_speed_by_load_angle[i],
            );
            assert!(close(x, y, 1.0), "speed bin {i}: {x} vs {y}");
            let (x, y) = (
                a.pocket_drive_by_whirl_angle_n[i],
                b.pocket_drive_by_whirl_angle_n[i],
            );
            assert!(close(x, y, scale), "whirl drive bin {i}: {x} vs {y}");
        }
    }
}

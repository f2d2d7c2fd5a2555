//! Cage stability metrics over a run (after the start-up transient), its regime and the verdict.
//!
//! - **Whirl**: the cage centre's path in the bearing's radial plane (y, z). Its angular speed
//!   about the bearing axis, averaged as `sum (y v_z - z v_y) / sum r^2` (the r^2-weighted mean,
//!   which stays defined when the centre passes near the axis); the whirl ratio is that over
//!   the cage's own speed.
//! - **Orbit**: radius mean and standard deviation; its shape as the ratio of the principal
//!   axes of the orbit's scatter (1 a circle or a steady point, 0 a line).
//! - **Pocket collisions**: a collision starts when a pocket that carried no load carries one
//!   at the end of an accepted integration step (every step, not only samples, so short impacts
//!   count); count per revolution, peak force and mean force while in contact. The mean is
//!   over the time in contact (each step's end-of-step force weighted by the step), not over
//!   steps: an adaptive integrator takes its shortest steps in the impacts, so a mean over
//!   steps reads the integrator's step pattern (DOPRI5's and ROS34PW2's differed by 2x on the
//!   same dynamics) as much as the cage's.
//! - **Land contact fraction**: the share of time the land carries load.
//!
//! - **Collision growth**: the largest pocket force of each shaft revolution, the mean of the
//!   run's last third over its first third.
//!
//! **Regime and verdict**: the metrics name the cage's regime ([`regime`]: centred, parked,
//! ball-set whirl, load-locked whirl, erratic) with the numbers that decided it; every regime
//! but `erratic` is stable (a parked cage is not unstable). The thresholds are the scenario's
//! `[cosim.instability]`.
//!
//! **Why**: [`force_balance`] gives the cage's time-mean force balance in its whirl's frame
//! and the pocket forces' and orbital speeds' patterns round the load, the evidence for what
//! holds the whirl. `cage-regimes.md` beside this file explains the regimes and their
//! mechanism to a bearing engineer, maps them over radial load and pocket clearance, and
//! compares the reference with the study.

use crate::dynamics::observe::{Sample, Sink, StepEvent};
pub mod force_balance;
pub mod regime;

use crate::statistics::Running;
use regime::{Evidence, Regime, Thresholds};
use serde::Serialize;

#[derive(Debug, Clone)]
pub struct StabilitySink {
    transient_end: f64,
    revolution_time: f64,
    thresholds: Thresholds,
    /// Half the operating diametral land clearance, m.
    radial_clearance: f64,
    /// The rotating load's speed, rad/s (0 for a fixed load).
    load_speed: f64,
    cage_speed: Running,
    orbit_radius: Running,
    whirl_numerator: f64,
    whirl_denominator: f64,
    whirl_sample: Running,
    scatter: [Running; 2],
    cross: Running,
    // Per accepted step:
    in_contact: Vec<bool>,
    collisions: u64,
    peak_pocket_force: f64,
    /// Sum over pockets in contact of force x step, N s, and of the steps, s.
    pocket_impulse: f64,
    pocket_contact_time: f64,
    land_time: f64,
    observed_time: f64,
    land_force: Running,
    /// The largest pocket force of each shaft revolution after the transient, N.
    revolution_peaks: Vec<f64>,
}

/// The cage's motion and contacts after the transient, and the verdict (flattened into the
/// `cage` section of `summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct Stability {
    /// Mean speed about the bearing axis, rad/s.
    pub speed_mean_rad_s: f64,
    /// Mean angular speed of its centre's whirl about the bearing axis, rad/s.
    pub whirl_speed_mean_rad_s: f64,
    /// Whirl speed over cage speed, dimensionless.
    pub whirl_ratio: f64,
    /// Mean distance of its centre from the bearing axis, m.
    pub orbit_radius_mean_m: f64,
    /// Standard deviation of that distance, m.
    pub orbit_radius_std_m: f64,
    /// Ratio of the orbit scatter's principal axes (1 a circle or a point, 0 a line).
    pub orbit_shape: f64,
    /// Pocket collisions (a pocket that carried no load carrying one), count.
    pub pocket_collisions: u64,
    pub pocket_collisions_per_revolution: f64,
    /// Largest pocket force, N.
    pub pocket_force_peak_n: f64,
    /// Mean pocket force over the time in contact, N.
    pub pocket_force_mean_n: f64,
    /// Share of the time the land carries load.
    pub land_contact_fraction: f64,
    /// Mean and standard deviation of the land force, N.
    pub land_force_mean_n: f64,
    pub land_force_std_n: f64,
    /// Every regime but `erratic` is stable.
    pub stable: bool,
    /// The regime ([`regime`]) and the numbers that decided it.
    pub regime: Regime,
    pub regime_evidence: Evidence,
    /// Why the regime is what it is, with the deciding numbers and thresholds.
    #[serde(rename = "stability_criterion")]
    pub criterion: String,
}

impl StabilitySink {
    /// `transient_end` (s) starts the statistics; `revolution_time` (s) is one shaft turn;
    /// `thresholds` the regime's; `radial_clearance` (m) half the operating diametral land
    /// clearance; `load_speed` (rad/s) the rotating load's speed (0 for a fixed load).
    pub fn new(
        pockets: usize,
        transient_end: f64,
        revolution_time: f64,
        thresholds: Thresholds,
        radial_clearance: f64,
        load_speed: f64,
    ) -> Self {
        Self {
            transient_end,
            revolution_time,
            thresholds,
            radial_clearance,
            load_speed,
            cage_speed: Running::default(),
            orbit_radius: Running::default(),
            whirl_numerator: 0.0,
            whirl_denominator: 0.0,
            whirl_sample: Running::default(),
            scatter: [Running::default(); 2],
            cross: Running::default(),
            in_contact: vec![false; pockets],
            collisions: 0,
            peak_pocket_force: 0.0,
            pocket_impulse: 0.0,
            pocket_contact_time: 0.0,
            land_time: 0.0,
            observed_time: 0.0,
            land_force: Running::default(),
            revolution_peaks: Vec::new(),
        }
    }

    pub fn stability(&self) -> Stability {
        let speed = self.cage_speed.mean();
        let whirl = if self.whirl_denominator > 0.0 {
            self.whirl_numerator / self.whirl_denominator
        } else {
            0.0
        };
        let (sy, sz) = (self.scatter[0].std().powi(2), self.scatter[1].std().powi(2));
        let cyz = self.cross.mean() - self.scatter[0].mean() * self.scatter[1].mean();
        let half_trace = 0.5 * (sy + sz);
        let root = (0.25 * (sy - sz).powi(2) + cyz * cyz).sqrt();
        let (major, minor) = (half_trace + root, (half_trace - root).max(0.0));
        let shape = if major > 0.0 {
            (minor / major).sqrt()
        } else {
            1.0
        };
        let radius = self.orbit_radius.mean();
        let whirl_mean = self.whirl_sample.mean();
        let land_contact_fraction = if self.observed_time > 0.0 {
            self.land_time / self.observed_time
        } else {
            0.0
        };
        let evidence = Evidence {
            eccentricity: radius / self.radial_clearance,
            orbit_spread: self.orbit_radius.std() / self.radial_clearance,
            land_contact_fraction,
            whirl_ratio: if speed != 0.0 { whirl / speed } else { 0.0 },
            whirl_spread: if whirl_mean != 0.0 {
                self.whirl_sample.std() / whirl_mean.abs()
            } else {
                f64::INFINITY
            },
            load_whirl_ratio: if speed != 0.0 {
                self.load_speed / speed
            } else {
                0.0
            },
            collision_growth: regime::growth(&self.revolution_peaks),
        };
        let (regime, criterion) = regime::classify(&evidence, &self.thresholds);
        let revolutions = self.observed_time / self.revolution_time;
        Stability {
            speed_mean_rad_s: speed,
            whirl_speed_mean_rad_s: whirl,
            whirl_ratio: evidence.whirl_ratio,
            orbit_radius_mean_m: radius,
            orbit_radius_std_m: self.orbit_radius.std(),
            orbit_shape: shape,
            pocket_collisions: self.collisions,
            pocket_collisions_per_revolution: if revolutions > 0.0 {
                self.collisions as f64 / revolutions
            } else {
                0.0
            },
            pocket_force_peak_n: self.peak_pocket_force,
            pocket_force_mean_n: if self.pocket_contact_time > 0.0 {
                self.pocket_impulse / self.pocket_contact_time
            } else {
                0.0
            },
            land_contact_fraction,
            land_force_mean_n: self.land_force.mean(),
            land_force_std_n: self.land_force.std(),
            stable: regime.is_stable(),
            regime,
            regime_evidence: evidence,
            criterion,
        }
    }
}

impl Sink for StabilitySink {
    fn record(&mut self, sample: &Sample) {
        if sample.time < self.transient_end {
            return;
        }
        let [_, y, z] = sample.cage_position;
        let [_, vy, vz] = sample.cage_velocity;
        let r2 = y * y + z * z;
        self.cage_speed.push(sample.cage_angular_velocity[0]);
        self.orbit_radius.push(r2.sqrt());
        self.whirl_numerator += y * vz - z * vy;
        self.whirl_denominator += r2;
        if r2 > 0.0 {
            self.whirl_sample.push((y * vz - z * vy) / r2);
        }
        self.scatter[0].push(y);
        self.scatter[1].push(z);
        self.cross.push(y * z);
        self.land_force.push(sample.land_load);
    }

    fn wants_steps(&self) -> bool {
        true
    }

    fn accepted_step(&mut self, event: &StepEvent<'_>) {
        if event.time < self.transient_end {
            for (flag, pocket) in self.in_contact.iter_mut().zip(event.pockets) {
                *flag = pocket.load > 0.0;
            }
            return;
        }
        for (flag, pocket) in self.in_contact.iter_mut().zip(event.pockets) {
            let load = pocket.load;
            let touching = load > 0.0;
            if touching && !*flag {
                self.collisions += 1;
            }
            if touching {
                self.peak_pocket_force = self.peak_pocket_force.max(load);
                self.pocket_impulse += load * event.step;
                self.pocket_contact_time += event.step;
                let revolution =
                    ((event.time - self.transient_end) / self.revolution_time) as usize;
                if self.revolution_peaks.len() <= revolution {
                    self.revolution_peaks.resize(revolution + 1, 0.0);
                }
                self.revolution_peaks[revolution] = self.revolution_peaks[revolution].max(load);
            }
            *flag = touching;
        }
        self.observed_time += event.step;
        if event.land.load > 0.0 {
            self.land_time += event.step;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::state::State;
    use crate::dynamics::state::Wear;
    use crate::interfaces::ball_pocket::PocketOutput;
    use crate::interfaces::cage_land::LandOutput;

    const CAGE_SPEED: f64 = 2900.0;
    const SHAFT_SPEED: f64 = 6650.0;
    const CLEARANCE: f64 = 190e-6;

    /// The sink's regime for a cage centre on `path(t) -> (y, z)` (velocity by central
    /// differences), 200 shaft revolutions sampled 36 times each, the land loaded when the
    /// centre is within 2 % of the clearance, and pocket impacts of `impact(revolution)` N.
    fn regime_of(path: impl Fn(f64) -> [f64; 2], impact: impl Fn(usize) -> f64) -> Stability {
        let period = 2.0 * std::f64::consts::PI / SHAFT_SPEED;
        let thresholds = Thresholds {
            spread_limit: 0.25,
            collision_growth_limit: 3.0,
        };
        let mut sink = StabilitySink::new(12, 0.0, period, thresholds, CLEARANCE, SHAFT_SPEED);
        let dt = period / 36.0;
        let wear = Wear::zero(12);
        let state = State::at_rest(12);
        let mut pockets = vec![PocketOutput::default(); 12];
        for i in 0..36 * 200 {
            let t = i as f64 * dt;
            let [y, z] = path(t);
            let ([y0, z0], [y1, z1]) = (path(t - 1e-3 * dt), path(t + 1e-3 * dt));
            let v = [(y1 - y0) / (2e-3 * dt), (z1 - z0) / (2e-3 * dt)];
            let on_land = y.hypot(z) > 0.98 * CLEARANCE;
            let sample = Sample {
                time: t,
                balls: Vec::new(),
                inner_ring_position: [0.0; 3],
                cage_position: [0.0, y, z],
                cage_orientation: [1.0, 0.0, 0.0, 0.0],
                cage_velocity: [0.0, v[0], v[1]],
                cage_angular_velocity: [CAGE_SPEED, 0.0, 0.0],
                land_load: if on_land { 40.0 } else { 0.0 },
                land_power: 0.0,
                land_pressure_slip: 0.0,
                wear: wear.clone(),
            };
            sink.record(&sample);
            // One pocket struck every other sample.
            pockets[0].load = if i % 2 == 0 { impact(i / 36) } else { 0.0 };
            sink.accepted_step(&StepEvent {
                time: t + dt,
                step: dt,
                pockets: &pockets,
                land: &LandOutput {
                    load: sample.land_load,
                    ..LandOutput::default()
                },
                land_faces: &[],
                state: &state,
            });
        }
        sink.stability()
    }

    /// Reference: the time mean by hand. A pocket in contact for a step of 1 us at 10 N and
    /// one of 3 us at 30 N, then released: one collision, peak 30 N, mean force in contact
    /// (10 x 1 + 30 x 3) / 4 = 25 N (a mean over the two steps would say 20 N). Exact to
    /// 1e-12.
    #[test]
    fn the_mean_pocket_force_is_over_the_time_in_contact() {
        let thresholds = Thresholds {
            spread_limit: 0.25,
            collision_growth_limit: 3.0,
        };
        let mut sink = StabilitySink::new(1, 0.0, 1e-3, thresholds, CLEARANCE, SHAFT_SPEED);
        let state = State::at_rest(1);
        let mut t = 0.0;
        for (load, step) in [(10.0, 1e-6), (30.0, 3e-6), (0.0, 1e-6)] {
            t += step;
            let pockets = [PocketOutput {
                load,
                ..PocketOutput::default()
            }];
            sink.accepted_step(&StepEvent {
                time: t,
                step,
                pockets: &pockets,
                land: &LandOutput::default(),
                land_faces: &[],
                state: &state,
            });
        }
        let s = sink.stability();
        assert_eq!(s.pocket_collisions, 1);
        assert_eq!(s.pocket_force_peak_n, 30.0);
        assert!(
            (s.pocket_force_mean_n - 25.0).abs() < 1e-12,
            "{}",
            s.pocket_force_mean_n
        );
    }

    fn circle(radius: f64, speed: f64) -> impl Fn(f64) -> [f64; 2] {
        move |t| [radius * (speed * t).cos(), radius * (speed * t).sin()]
    }

    /// Constructed trajectories with known regimes: a whirl at the cage speed and at the
    /// shaft's (the rotating load's) on the land, a parked centre, a centred wander, an orbit
    /// jumping across the clearance, a steady whirl whose impacts grow fourfold.
    #[test]
    fn constructed_trajectories_get_their_regimes() {
        let steady = |_| 20.0;
        let on_land = 0.99 * CLEARANCE;
        let cases: Vec<(
            &str,
            Box<dyn Fn(f64) -> [f64; 2]>,
            Box<dyn Fn(usize) -> f64>,
            Regime,
        )> = vec![
            (
                "ball-set whirl",
                Box::new(circle(on_land, CAGE_SPEED)),
                Box::new(steady),
                Regime::BallSetWhirl,
            ),
            (
                "load-locked whirl",
                Box::new(circle(on_land, SHAFT_SPEED)),
                Box::new(steady),
                Regime::LoadLockedWhirl,
            ),
            (
                "parked",
                Box::new(move |t: f64| [on_land + 1e-7 * (3e4 * t).sin(), 1e-7 * (2e4 * t).cos()]),
                Box::new(steady),
                Regime::Parked,
            ),
            (
                "centred",
                Box::new(|t: f64| [10e-6 * (5e3 * t).sin(), 8e-6 * (7e3 * t).cos()]),
                Box::new(steady),
                Regime::Centred,
            ),
            (
                "jumping orbit",
                Box::new(move |t: f64| {
                    let r = CLEARANCE * (0.55 + 0.44 * (1.3e4 * t).sin().signum());
                    [r * (CAGE_SPEED * t).cos(), r * (CAGE_SPEED * t).sin()]
                }),
                Box::new(steady),
                Regime::Erratic,
            ),
            (
                "growing impacts",
                Box::new(circle(on_land, CAGE_SPEED)),
                Box::new(|rev: usize| 5.0 + 0.5 * rev as f64),
                Regime::Erratic,
            ),
        ];
        for (name, path, impact, expected) in cases {
            let s = regime_of(path, impact);
            assert_eq!(s.regime, expected, "{name}: {}", s.criterion);
            assert_eq!(s.stable, expected != Regime::Erratic, "{name}");
        }
    }
}

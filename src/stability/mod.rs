//! Cage stability metrics over a run (after the start-up transient), and the verdict.
//!
//! - **Whirl**: the cage centre's path in the bearing's radial plane (y, z). Its angular speed
//!   about the bearing axis, averaged as `sum (y v_z - z v_y) / sum r^2` (the r^2-weighted mean,
//!   which stays defined when the centre passes near the axis); the whirl ratio is that over
//!   the cage's own speed.
//! - **Orbit**: radius mean and standard deviation; its shape as the ratio of the principal
//!   axes of the orbit's scatter (1 a circle or a steady point, 0 a line).
//! - **Pocket collisions**: a collision starts when a pocket that carried no load carries one
//!   at the end of an accepted integration step (every step, not only samples, so short impacts
//!   count); count per revolution, peak force and mean force while in contact.
//! - **Land contact fraction**: the share of time the land carries load.
//!
//! **Verdict** (the criterion the scenario's `[cosim.instability]` thresholds feed): the cage is
//! stable when its orbit is steady, the orbit radius wandering by `std(r)` less than
//! `orbit_radius_spread_limit` times the radial land clearance, and, when it orbits at all
//! (mean radius above a tenth of that clearance), its whirl keeps step: the sample spread of
//! the whirl speed about its mean, `std(w)/|mean w|`, below the same limit (a whirl that
//! reverses has a spread as large as its mean). An erratic cage fails one or
//! both: its orbit radius jumps across the clearance between collisions and its whirl reverses
//! (Gupta, Advanced Dynamics of Rolling Elements, 1984, ch. 6; Kannel & Bupara, "A simplified
//! model of cage motion", 1978, for the steady-whirl picture). A cage floating centred, off its
//! land, is stable by this test however its tiny orbit wanders.

use crate::dynamics::observe::{Sample, Sink, StepEvent};
use crate::statistics::Running;
use serde::Serialize;

#[derive(Debug, Clone)]
pub struct StabilitySink {
    transient_end: f64,
    revolution_time: f64,
    spread_limit: f64,
    /// Half the operating diametral land clearance, m.
    radial_clearance: f64,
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
    pocket_force_in_contact: Running,
    land_time: f64,
    observed_time: f64,
    land_force: Running,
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
    /// Mean pocket force while in contact, N.
    pub pocket_force_mean_n: f64,
    /// Share of the time the land carries load.
    pub land_contact_fraction: f64,
    /// Mean and standard deviation of the land force, N.
    pub land_force_mean_n: f64,
    pub land_force_std_n: f64,
    pub stable: bool,
    /// Why the verdict is what it is.
    #[serde(rename = "stability_criterion")]
    pub criterion: String,
}

impl StabilitySink {
    /// `transient_end` (s) starts the statistics; `revolution_time` (s) is one shaft turn;
    /// `spread_limit` the verdict's threshold; `radial_clearance` (m) half the operating
    /// diametral land clearance.
    pub fn new(
        pockets: usize,
        transient_end: f64,
        revolution_time: f64,
        spread_limit: f64,
        radial_clearance: f64,
    ) -> Self {
        Self {
            transient_end,
            revolution_time,
            spread_limit,
            radial_clearance,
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
            pocket_force_in_contact: Running::default(),
            land_time: 0.0,
            observed_time: 0.0,
            land_force: Running::default(),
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
        let spread = self.orbit_radius.std() / self.radial_clearance;
        let orbiting = radius > 0.1 * self.radial_clearance;
        let whirl_mean = self.whirl_sample.mean();
        let whirl_spread = if whirl_mean != 0.0 {
            self.whirl_sample.std() / whirl_mean.abs()
        } else {
            f64::INFINITY
        };
        let stable = spread < self.spread_limit && (!orbiting || whirl_spread < self.spread_limit);
        let criterion = format!(
            "orbit radius std / radial land clearance = {spread:.3}{}; limit {}: {}",
            if orbiting {
                format!(", whirl spread std(w)/|mean w| = {whirl_spread:.3}")
            } else {
                " (centred: whirl not judged)".to_string()
            },
            self.spread_limit,
            if stable { "stable" } else { "unstable" }
        );
        let revolutions = self.observed_time / self.revolution_time;
        Stability {
            speed_mean_rad_s: speed,
            whirl_speed_mean_rad_s: whirl,
            whirl_ratio: if speed != 0.0 { whirl / speed } else { 0.0 },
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
            pocket_force_mean_n: self.pocket_force_in_contact.mean(),
            land_contact_fraction: if self.observed_time > 0.0 {
                self.land_time / self.observed_time
            } else {
                0.0
            },
            land_force_mean_n: self.land_force.mean(),
            land_force_std_n: self.land_force.std(),
            stable,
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
                self.pocket_force_in_contact.push(load);
            }
            *flag = touching;
        }
        self.observed_time += event.step;
        if event.land_load > 0.0 {
            self.land_time += event.step;
        }
    }
}

//! Statistics of a run for `summary.json`: means and standard deviations over the samples after
//! the start-up transient. Samples are evenly spaced in time, so their means are time averages.

use crate::dynamics::observe::{Sample, Sink};
use crate::statistics::Running;
use serde::Serialize;

#[derive(Debug, Clone, Default)]
struct BallStats {
    inner_load: Running,
    outer_load: Running,
    inner_angle: Running,
    outer_angle: Running,
    orbital: Running,
    spin: Running,
    inner_slip: Running,
    outer_slip: Running,
    pocket_load: Running,
}

/// A sink that accumulates the summary statistics after `transient_end` (s).
#[derive(Debug, Clone)]
pub struct SummarySink {
    transient_end: f64,
    balls: Vec<BallStats>,
    ball_race_power: Running,
    ball_pocket_power: Running,
    cage_land_power: Running,
    cage_speed: Running,
    ring_position: [Running; 3],
}

/// Per-ball means, the keys of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct BallSummary {
    pub inner_load_mean_n: f64,
    pub inner_load_std_n: f64,
    pub outer_load_mean_n: f64,
    pub outer_load_std_n: f64,
    pub inner_contact_angle_mean_deg: f64,
    pub outer_contact_angle_mean_deg: f64,
    pub orbital_speed_mean_rad_s: f64,
    pub spin_speed_mean_rad_s: f64,
    pub inner_slip_speed_mean_m_s: f64,
    pub outer_slip_speed_mean_m_s: f64,
    pub pocket_load_mean_n: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct PowerSummary {
    pub ball_race: f64,
    pub ball_pocket: f64,
    pub cage_land: f64,
    pub total: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct SampleStatistics {
    pub samples: u64,
    pub balls: Vec<BallSummary>,
    pub power_loss_w: PowerSummary,
    pub cage_speed_mean_rad_s: f64,
    pub inner_race_position_mean_m: [f64; 3],
}

impl SummarySink {
    pub fn new(ball_count: usize, transient_end: f64) -> Self {
        Self {
            transient_end,
            balls: vec![BallStats::default(); ball_count],
            ball_race_power: Running::default(),
            ball_pocket_power: Running::default(),
            cage_land_power: Running::default(),
            cage_speed: Running::default(),
            ring_position: [Running::default(); 3],
        }
    }

    pub fn statistics(&self) -> SampleStatistics {
        let balls = self
            .balls
            .iter()
            .map(|b| BallSummary {
                inner_load_mean_n: b.inner_load.mean(),
                inner_load_std_n: b.inner_load.std(),
                outer_load_mean_n: b.outer_load.mean(),
                outer_load_std_n: b.outer_load.std(),
                inner_contact_angle_mean_deg: b.inner_angle.mean().to_degrees(),
                outer_contact_angle_mean_deg: b.outer_angle.mean().to_degrees(),
                orbital_speed_mean_rad_s: b.orbital.mean(),
                spin_speed_mean_rad_s: b.spin.mean(),
                inner_slip_speed_mean_m_s: b.inner_slip.mean(),
                outer_slip_speed_mean_m_s: b.outer_slip.mean(),
                pocket_load_mean_n: b.pocket_load.mean(),
            })
            .collect();
        let (ball_race, ball_pocket, cage_land) = (
            self.ball_race_power.mean(),
            self.ball_pocket_power.mean(),
            self.cage_land_power.mean(),
        );
        SampleStatistics {
            samples: self.cage_speed.count(),
            balls,
            power_loss_w: PowerSummary {
                ball_race,
                ball_pocket,
                cage_land,
                total: ball_race + ball_pocket + cage_land,
            },
            cage_speed_mean_rad_s: self.cage_speed.mean(),
            inner_race_position_mean_m: [
                self.ring_position[0].mean(),
                self.ring_position[1].mean(),
                self.ring_position[2].mean(),
            ],
        }
    }
}

impl Sink for SummarySink {
    fn record(&mut self, sample: &Sample) {
        if sample.time < self.transient_end {
            return;
        }
        let (mut power, mut pocket_power) = (0.0, 0.0);
        for (stats, b) in self.balls.iter_mut().zip(&sample.balls) {
            stats.inner_load.push(b.inner_load);
            stats.outer_load.push(b.outer_load);
            stats.inner_angle.push(b.inner_contact_angle);
            stats.outer_angle.push(b.outer_contact_angle);
            stats.orbital.push(b.orbital_speed);
            stats.spin.push(b.spin_speed);
            stats.inner_slip.push(b.inner_slip_speed);
            stats.outer_slip.push(b.outer_slip_speed);
            stats.pocket_load.push(b.pocket_load);
            power += b.inner_power + b.outer_power;
            pocket_power += b.pocket_power;
        }
        self.ball_race_power.push(power);
        self.ball_pocket_power.push(pocket_power);
        self.cage_land_power.push(sample.land_power);
        self.cage_speed.push(sample.cage_angular_velocity[0]);
        for (k, r) in self.ring_position.iter_mut().enumerate() {
            r.push(sample.inner_ring_position[k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Welford's running statistics equal the two-pass formulas. 1e-12 relative.
    #[test]
    fn running_statistics_match_two_pass() {
        let xs = [1.0e3 + 0.1, 1.0e3 + 0.4, 1.0e3 - 0.3, 1.0e3 + 0.2];
        let mut r = Running::default();
        xs.iter().for_each(|&x| r.push(x));
        let mean = xs.iter().sum::<f64>() / 4.0;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 4.0;
        assert!((r.mean() - mean).abs() < 1e-12 * mean);
        assert!((r.std() - var.sqrt()).abs() < 1e-9 * var.sqrt());
    }
}

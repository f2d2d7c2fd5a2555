//! Time-averaged wear rates and whether they have settled.
//!
//! `W(T) = (1/T) int_0^T w dt` over the run after the start-up transient, from the worn volumes
//! the integrator accumulates with the motion (exact integrals of the instantaneous rates, not
//! sample sums). A rate has settled when it changed by less than the scenario's tolerance,
//! relative to its value, over the trailing window of shaft revolutions:
//! `|W(T) - W(T - window)| <= tolerance |W(T)|`. A rate that is exactly zero (a contact that
//! never touched) has settled.

use crate::dynamics::observe::{Sample, Sink};
use crate::dynamics::state::Wear;
use serde::Serialize;
use std::collections::VecDeque;

#[derive(Debug, Clone)]
pub struct WearRatesSink {
    transient_end: f64,
    window: f64,
    tolerance: f64,
    start: Option<(f64, Vec<f64>)>,
    /// `(time, W)` at the samples of the trailing window (and the last one before it).
    history: VecDeque<(f64, Vec<f64>)>,
    balls: usize,
}

/// `wear_rates_m3_s` in `summary.json`: time-averaged volume rates, m^3/s.
#[derive(Debug, Clone, Serialize, serde::Deserialize, Default, PartialEq, schemars::JsonSchema)]
pub struct WearRates {
    pub balls: Vec<f64>,
    pub inner_race: f64,
    pub outer_race: f64,
    pub cage_pockets: Vec<f64>,
    pub cage_land: f64,
    /// Pockets and land.
    pub cage_total: f64,
}

/// Whether the rates have settled, naming those that have not.
#[derive(Debug, Clone, Serialize)]
pub struct Convergence {
    pub converged: bool,
    pub unsettled: Vec<String>,
    /// Averaging time so far and the window, s.
    pub averaged_over_s: f64,
    pub window_s: f64,
    /// Largest relative change over the window among the rates.
    pub largest_relative_change: f64,
}

impl WearRatesSink {
    /// Averages from `transient_end` (s); settled over `window` (s) to `tolerance`.
    pub fn new(balls: usize, transient_end: f64, window: f64, tolerance: f64) -> Self {
        Self {
            transient_end,
            window,
            tolerance,
            start: None,
            history: VecDeque::new(),
            balls,
        }
    }

    fn latest(&self) -> Option<&(f64, Vec<f64>)> {
        self.history.back()
    }

    /// The time-averaged rates so far (zeros before any averaging time has passed).
    pub fn rates(&self) -> WearRates {
        let Some((_, w)) = self.latest() else {
            return WearRates {
                balls: vec![0.0; self.balls],
                cage_pockets: vec![0.0; self.balls],
                ..Default::default()
            };
        };
        let w = Wear::from_values(self.balls, w);
        WearRates {
            cage_total: w.pockets.iter().sum::<f64>() + w.cage_land,
            balls: w.balls,
            inner_race: w.inner_race,
            outer_race: w.outer_race,
            cage_pockets: w.pockets,
            cage_land: w.cage_land,
        }
    }

    pub fn convergence(&self) -> Convergence {
        let averaged = match (&self.start, self.latest()) {
            (Some((t0, _)), Some((t, _))) => t - t0,
            _ => 0.0,
        };
        let (Some((t, w)), Some((t_front, w_front))) = (self.latest(), self.history.front()) else {
            return Convergence {
                converged: false,
                unsettled: vec!["all (no averaging time yet)".to_string()],
                averaged_over_s: averaged,
                window_s: self.window,
                largest_relative_change: f64::INFINITY,
            };
        };
        let full_window = t - t_front >= self.window * (1.0 - 1e-9);
        let names = Wear::names(self.balls);
        let mut unsettled = Vec::new();
        let mut largest: f64 = 0.0;
        for (i, (now, then)) in w.iter().zip(w_front).enumerate() {
            let change = if *now == 0.0 && *then == 0.0 {
                0.0
            } else {
                (now - then).abs() / now.abs().max(f64::MIN_POSITIVE)
            };
            largest = largest.max(change);
            if !full_window || change > self.tolerance {
                unsettled.push(names[i].clone());
            }
        }
        Convergence {
            converged: unsettled.is_empty(),
            unsettled,
            averaged_over_s: averaged,
            window_s: self.window,
            largest_relative_change: largest,
        }
    }

    fn push(&mut self, time: f64, wear: &Wear) {
        let values = wear.values();
        let Some((t0, v0)) = &self.start else {
            self.start = Some((time, values));
            return;
        };
        let span = time - t0;
        if span <= 0.0 {
            return;
        }
        let rates = values
            .iter()
            .zip(v0)
            .map(|(v, v0)| (v - v0) / span)
            .collect();
        self.history.push_back((time, rates));
        // Keep the window, and the last entry at or before its start.
        while self.history.len() > 2 && self.history[1].0 <= time - self.window {
            self.history.pop_front();
        }
    }
}

impl Sink for WearRatesSink {
    fn record(&mut self, sample: &Sample) {
        if sample.time >= self.transient_end {
            self.push(sample.time, &sample.wear);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::observe::Sample;

    fn sample(time: f64, pocket: f64) -> Sample {
        let mut wear = Wear::zero(1);
        wear.pockets[0] = pocket;
        Sample {
            time,
            balls: Vec::new(),
            inner_ring_position: [0.0; 3],
            cage_position: [0.0; 3],
            cage_orientation: [1.0, 0.0, 0.0, 0.0],
            cage_velocity: [0.0; 3],
            cage_angular_velocity: [0.0; 3],
            land_load: 0.0,
            land_power: 0.0,
            land_pressure_slip: 0.0,
            wear,
        }
    }

    /// An impulse train: a pocket collision every period `P` wears a volume `v` at once. The
    /// average over `T` after the first sample is `n(T) v / T`, `n(T)` the impulses so far: it
    /// jumps at each collision and decays as `1/T` between them (the hyperbolic decay the
    /// reference study shows for pocket rates), and settles to `v / P` with an error below
    /// `v / T` (`|n - T/P| <= 1`). The change over a trailing window `w` is then at most
    /// `2 P / (T - w)` relative, so the rate must count as settled from
    /// `T = w + 2 P / tolerance` on, and it cannot while `P / T` still exceeds several
    /// tolerances. Checked: the average is exactly `n v / T` at every sample (1e-12), within
    /// `v/T` of `v/P`, settled at every sample past the guaranteed time, unsettled early on.
    /// The window is not a whole number of periods, so the two ends of the window see
    /// different phases of the train.
    #[test]
    fn impulse_train_average_converges_as_the_theory_says() {
        let (period, v) = (1.0, 2e-12);
        let window = 5.37 * period;
        let tolerance = 0.01;
        let guaranteed = window + 2.0 * period / tolerance;
        let mut sink = WearRatesSink::new(1, 0.0, window, tolerance);
        let dt = 0.05;
        let mut first_settled = None;
        for k in 0..=8_000 {
            let t = k as f64 * dt;
            // Impulses at t = 0.5, 1.5, 2.5, ... (mid-period, off the sample times).
            let n = (((t - 0.5) / period).floor() + 1.0).max(0.0);
            sink.record(&sample(t, n * v));
            if t > 0.0 {
                let w = sink.rates().cage_pockets[0];
                assert!(
                    (w - n * v / t).abs() < 1e-12 * (v / period),
                    "t = {t}: {w} vs {}",
                    n * v / t
                );
                assert!(
                    (w - v / period).abs() <= v / t + 1e-24,
                    "t = {t}: off the limit by more than v/T"
                );
            }
            let settled = sink.convergence().converged;
            if settled && first_settled.is_none() {
                first_settled = Some(t);
            }
            if t >= guaranteed {
                assert!(
                    settled,
                    "t = {t}: not settled past the guaranteed {guaranteed}"
                );
            }
        }
        let first = first_settled.expect("the average settles");
        assert!(
            first > 0.1 * period / tolerance,
            "settled too early, at {first}"
        );
    }
}

//! What a time sample of the fast loop becomes in the output files: plain messages, with
//! units in their field names, that the MCAP file stores as JSON, the Rerun file draws and the
//! plots read. One place derives every recorded quantity from a [`Sample`].

use crate::dynamics::observe::Sample;
use crate::dynamics::state::Wear;
use schemars::JsonSchema;
use serde::Serialize;

/// One ball: its pose, its race contacts and its pocket contact.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct BallMessage {
    pub ball: u32,
    /// Centre, bearing frame, m; orientation as a unit quaternion `[w, x, y, z]`.
    pub position_m: [f64; 3],
    pub orientation_wxyz: [f64; 4],
    pub inner_load_n: f64,
    pub outer_load_n: f64,
    pub inner_contact_angle_deg: f64,
    pub outer_contact_angle_deg: f64,
    /// Load-weighted mean sliding speed over each contact ellipse.
    pub inner_slip_speed_m_s: f64,
    pub outer_slip_speed_m_s: f64,
    pub orbital_speed_rad_s: f64,
    /// Rotation speed relative to the ball's orbiting frame.
    pub spin_speed_rad_s: f64,
    pub pocket_load_n: f64,
}

/// The cage: pose, motion and whirl.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct CageMessage {
    /// Centre, bearing frame (x the bearing axis), m; orientation `[w, x, y, z]`.
    pub position_m: [f64; 3],
    pub orientation_wxyz: [f64; 4],
    pub velocity_m_s: [f64; 3],
    pub angular_velocity_rad_s: [f64; 3],
    /// Rotation speed about the bearing axis.
    pub speed_rad_s: f64,
    /// Distance of the centre from the bearing axis, and its angle about it.
    pub orbit_radius_m: f64,
    pub orbit_angle_rad: f64,
    /// Angular speed of the centre about the bearing axis, `(r x v)_x / r^2` (zero on the axis).
    pub whirl_speed_rad_s: f64,
}

/// Every pocket's contact with its ball, pocket `j` at index `j`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct PocketsMessage {
    /// At the sample time.
    pub force_n: Vec<f64>,
    /// The largest since the previous recorded frame, over every accepted integration step:
    /// pocket impacts last a few microseconds, far less than a sample interval, so most of
    /// them fall between samples and show only here.
    pub peak_force_n: Vec<f64>,
    pub friction_power_w: Vec<f64>,
}

/// The cage's guide-land contact.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct LandMessage {
    pub force_n: f64,
    pub friction_power_w: f64,
}

/// Wear volume rates at every interface, m^3/s.
#[derive(Debug, Clone, Serialize, JsonSchema, Default)]
pub struct WearRateSet {
    pub balls_m3_s: Vec<f64>,
    pub inner_race_m3_s: f64,
    pub outer_race_m3_s: f64,
    pub pockets_m3_s: Vec<f64>,
    pub cage_land_m3_s: f64,
}

/// The wear rates over the last sample interval ("instantaneous": exact integrals of the
/// rates over that interval divided by it) and averaged since the start-up transient ended
/// (null during the transient).
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct WearRatesMessage {
    pub instantaneous: WearRateSet,
    pub time_averaged: Option<WearRateSet>,
}

/// Friction power by interface, W.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
pub struct PowerMessage {
    pub ball_race_w: f64,
    pub ball_pocket_w: f64,
    pub cage_land_w: f64,
    pub total_w: f64,
}

/// Everything recorded at one sample time.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Simulated time, s, counted over the whole recording (epochs follow one another).
    pub time_s: f64,
    /// Wear epoch (0 for a lone fast-loop run).
    pub epoch: u32,
    pub balls: Vec<BallMessage>,
    pub cage: CageMessage,
    pub pockets: PocketsMessage,
    pub land: LandMessage,
    pub wear_rates: WearRatesMessage,
    pub power: PowerMessage,
}

/// Turns the samples of one fast-loop run into frames (it keeps the previous sample's worn
/// volumes for the rates).
#[derive(Debug, Clone)]
pub struct FrameMaker {
    epoch: u32,
    time_offset: f64,
    transient_end: f64,
    previous: Option<(f64, Wear)>,
    after_transient: Option<(f64, Wear)>,
}

impl FrameMaker {
    /// For a run whose own clock starts at zero, recorded from `time_offset` (s) on; rates are
    /// averaged from the run's `transient_end` (s, its own clock).
    pub fn new(epoch: u32, time_offset: f64, transient_end: f64) -> Self {
        Self {
            epoch,
            time_offset,
            transient_end,
            previous: None,
            after_transient: None,
        }
    }

    /// The frame of sample `s`; `peaks` each pocket's largest force over the integration
    /// steps since the previous frame (pockets it does not cover count the sample's force).
    pub fn frame(&mut self, s: &Sample, peaks: &[f64]) -> Frame {
        let balls = s
            .balls
            .iter()
            .enumerate()
            .map(|(j, b)| BallMessage {
                ball: j as u32,
                position_m: b.position,
                orientation_wxyz: b.orientation,
                inner_load_n: b.inner_load,
                outer_load_n: b.outer_load,
                inner_contact_angle_deg: b.inner_contact_angle.to_degrees(),
                outer_contact_angle_deg: b.outer_contact_angle.to_degrees(),
                inner_slip_speed_m_s: b.inner_slip_speed,
                outer_slip_speed_m_s: b.outer_slip_speed,
                orbital_speed_rad_s: b.orbital_speed,
                spin_speed_rad_s: b.spin_speed,
                pocket_load_n: b.pocket_load,
            })
            .collect();
        let [_, y, z] = s.cage_position;
        let [_, vy, vz] = s.cage_velocity;
        let r2 = y * y + z * z;
        let cage = CageMessage {
            position_m: s.cage_position,
            orientation_wxyz: s.cage_orientation,
            velocity_m_s: s.cage_velocity,
            angular_velocity_rad_s: s.cage_angular_velocity,
            speed_rad_s: s.cage_angular_velocity[0],
            orbit_radius_m: r2.sqrt(),
            orbit_angle_rad: z.atan2(y),
            whirl_speed_rad_s: if r2 > 0.0 {
                (y * vz - z * vy) / r2
            } else {
                0.0
            },
        };
        let pockets = PocketsMessage {
            force_n: s.balls.iter().map(|b| b.pocket_load).collect(),
            peak_force_n: s
                .balls
                .iter()
                .enumerate()
                .map(|(j, b)| b.pocket_load.max(peaks.get(j).copied().unwrap_or(0.0)))
                .collect(),
            friction_power_w: s.balls.iter().map(|b| b.pocket_power).collect(),
        };
        let land = LandMessage {
            force_n: s.land_load,
            friction_power_w: s.land_power,
        };
        let ball_race: f64 = s.balls.iter().map(|b| b.inner_power + b.outer_power).sum();
        let ball_pocket: f64 = pockets.friction_power_w.iter().sum();
        let power = PowerMessage {
            ball_race_w: ball_race,
            ball_pocket_w: ball_pocket,
            cage_land_w: s.land_power,
            total_w: ball_race + ball_pocket + s.land_power,
        };
        let instantaneous = match &self.previous {
            Some((t, w)) if s.time > *t => rates(w, &s.wear, s.time - t),
            _ => WearRateSet::default(),
        };
        if s.time >= self.transient_end && self.after_transient.is_none() {
            self.after_transient = Some((s.time, s.wear.clone()));
        }
        let time_averaged = match &self.after_transient {
            Some((t, w)) if s.time > *t => Some(rates(w, &s.wear, s.time - t)),
            _ => None,
        };
        self.previous = Some((s.time, s.wear.clone()));
        Frame {
            time_s: self.time_offset + s.time,
            epoch: self.epoch,
            balls,
            cage,
            pockets,
            land,
            wear_rates: WearRatesMessage {
                instantaneous,
                time_averaged,
            },
            power,
        }
    }
}

/// `(after - before) / dt` at every interface.
fn rates(before: &Wear, after: &Wear, dt: f64) -> WearRateSet {
    let per = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| (b - a) / dt).collect();
    WearRateSet {
        balls_m3_s: per(&before.balls, &after.balls),
        inner_race_m3_s: (after.inner_race - before.inner_race) / dt,
        outer_race_m3_s: (after.outer_race - before.outer_race) / dt,
        pockets_m3_s: per(&before.pockets, &after.pockets),
        cage_land_m3_s: (after.cage_land - before.cage_land) / dt,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::observe::BallSample;

    fn sample(time: f64, position: [f64; 3], velocity: [f64; 3], pocket_wear: f64) -> Sample {
        let mut wear = Wear::zero(1);
        wear.pockets[0] = pocket_wear;
        Sample {
            time,
            balls: vec![BallSample {
                inner_power: 2.0,
                outer_power: 3.0,
                pocket_power: 0.5,
                ..Default::default()
            }],
            inner_ring_position: [0.0; 3],
            cage_position: position,
            cage_orientation: [1.0, 0.0, 0.0, 0.0],
            cage_velocity: velocity,
            cage_angular_velocity: [100.0, 0.0, 0.0],
            land_load: 0.0,
            land_power: 1.5,
            land_pressure_slip: 0.0,
            wear,
        }
    }

    /// A centre on a circle of radius `r` moving at `v` tangentially whirls at `v / r`
    /// (exact, 1e-12); the power sums; a volume growing linearly at rate `k` gives `k` both
    /// over the last interval and as the average after the transient (1e-12), and no average
    /// during the transient.
    #[test]
    fn whirl_power_and_wear_rates_from_samples() {
        let (r, v, k) = (2e-4, 0.05, 3e-12);
        let mut maker = FrameMaker::new(2, 10.0, 0.5);
        let angle: f64 = 0.7;
        let at = |t: f64| {
            sample(
                t,
                [0.0, r * angle.cos(), r * angle.sin()],
                [0.0, -v * angle.sin(), v * angle.cos()],
                k * t,
            )
        };
        let first = maker.frame(&at(0.0), &[]);
        assert!(first.wear_rates.time_averaged.is_none());
        assert_eq!(first.time_s, 10.0);
        assert!((first.cage.whirl_speed_rad_s - v / r).abs() < 1e-12 * v / r);
        assert!((first.cage.orbit_radius_m - r).abs() < 1e-12 * r);
        assert!((first.cage.orbit_angle_rad - angle).abs() < 1e-12);
        assert_eq!(first.power.total_w, 7.0);
        // A pocket's peak between frames (from the steps) shows beside its sampled force.
        let peaked = maker.frame(&at(0.5), &[12.0]);
        assert_eq!(peaked.pockets.force_n, vec![0.0]);
        assert_eq!(peaked.pockets.peak_force_n, vec![12.0]);
        let later = maker.frame(&at(1.25), &[]);
        assert_eq!(later.epoch, 2);
        assert!((later.wear_rates.instantaneous.pockets_m3_s[0] - k).abs() < 1e-12 * k);
        let averaged = later.wear_rates.time_averaged.expect("after the transient");
        assert!((averaged.pockets_m3_s[0] - k).abs() < 1e-12 * k);
    }
}

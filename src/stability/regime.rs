//! The cage's regime, named from the run's stability metrics. Each criterion is one
//! dimensionless number with its threshold, and the numbers that decided travel with the name.
//!
//! The regimes, and how each is recognised (in this order):
//! 1. `centred`: off its land, floating on the balls: the mean orbit radius below half the
//!    radial land clearance and the land touched less than 5 % of the time. Its small orbit
//!    is not judged (it wanders by the pocket clearance's play).
//! 2. `erratic` (orbit): the orbit radius jumping across the clearance between collisions, its
//!    standard deviation above `orbit_radius_spread_limit` of the radial clearance.
//! 3. `parked`: a static eccentric cage on its land, the centre turning at less than a tenth of
//!    the cage's speed (the land holds it against a fixed load; it is not unstable).
//! 4. `erratic` (whirl, collisions): the whirl reversing, the sample spread of the whirl
//!    speed about its mean, `std(w)/|mean w|`, above the same limit (the measure of Ghaisas,
//!    Wassgren and Sadeghi, "Cage instabilities in cylindrical roller bearings", J. Tribol.
//!    126, 2004, there of the cage centre's velocity); or the collision forces growing within
//!    the run, the mean per-revolution peak pocket force of the run's last third above
//!    `collision_force_growth_factor` times its first third's.
//! 5. a steady whirl, named by the speed it is nearest to, as a ratio to the cage's speed:
//!    `ball_set_whirl` near 1 (the cage centre turning with the ball set, the whirl the
//!    reference study reports; Kannel and Bupara 1978, Gupta 1984 ch. 6), or
//!    `load_locked_whirl` near the rotating load's speed over the cage's (the shaft's, for a
//!    load that turns with it).

use serde::Serialize;

/// A cage regime (`cage.regime` in the summaries).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Regime {
    Centred,
    Parked,
    BallSetWhirl,
    LoadLockedWhirl,
    Erratic,
}

impl std::fmt::Display for Regime {
    /// The name the summaries use.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Regime::Centred => "centred",
            Regime::Parked => "parked",
            Regime::BallSetWhirl => "ball_set_whirl",
            Regime::LoadLockedWhirl => "load_locked_whirl",
            Regime::Erratic => "erratic",
        })
    }
}

impl Regime {
    /// Every regime but `erratic` is a stable motion.
    pub fn is_stable(self) -> bool {
        self != Regime::Erratic
    }
}

/// The numbers a regime is decided on, all dimensionless.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Evidence {
    /// Mean orbit radius over the radial land clearance.
    pub eccentricity: f64,
    /// Standard deviation of the orbit radius over the radial land clearance.
    pub orbit_spread: f64,
    /// Share of the time the land carries load.
    pub land_contact_fraction: f64,
    /// Mean whirl speed over the cage's speed.
    pub whirl_ratio: f64,
    /// `std(w)/|mean w|` of the sampled whirl speed (infinite for a whirl that averages 0).
    pub whirl_spread: f64,
    /// The rotating load's speed over the cage's (0 for a fixed load).
    pub load_whirl_ratio: f64,
    /// Mean per-revolution peak pocket force, last third of the run over first third (1 when
    /// either is 0 or the run is shorter than three revolutions).
    pub collision_growth: f64,
}

/// The thresholds (from the scenario's `[cosim.instability]`) and the fixed ones of the module
/// docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    pub spread_limit: f64,
    pub collision_growth_limit: f64,
}

/// Below this eccentricity, with the land hardly touched, the cage floats centred.
pub const CENTRED_ECCENTRICITY: f64 = 0.5;
/// ... and the land touched less than this share of the time.
pub const CENTRED_LAND_FRACTION: f64 = 0.05;
/// Below this |whirl ratio| a cage on its land is parked.
pub const PARKED_WHIRL_RATIO: f64 = 0.1;

/// The regime of `e`, and why, in words that print the deciding numbers.
pub fn classify(e: &Evidence, t: &Thresholds) -> (Regime, String) {
    let spread = format!(
        "orbit spread {:.3} (limit {})",
        e.orbit_spread, t.spread_limit
    );
    if e.eccentricity < CENTRED_ECCENTRICITY && e.land_contact_fraction < CENTRED_LAND_FRACTION {
        return (
            Regime::Centred,
            format!(
                "eccentricity {:.3} < {CENTRED_ECCENTRICITY} and land contact {:.3} < {CENTRED_LAND_FRACTION}: centred",
                e.eccentricity, e.land_contact_fraction
            ),
        );
    }
    if e.orbit_spread > t.spread_limit {
        return (
            Regime::Erratic,
            format!("{spread}: the orbit radius jumps across the clearance: erratic"),
        );
    }
    if e.whirl_ratio.abs() < PARKED_WHIRL_RATIO {
        return (
            Regime::Parked,
            format!(
                "eccentricity {:.3}, {spread}, |whirl ratio| {:.3} < {PARKED_WHIRL_RATIO}: parked",
                e.eccentricity,
                e.whirl_ratio.abs()
            ),
        );
    }
    if e.whirl_spread > t.spread_limit {
        return (
            Regime::Erratic,
            format!(
                "whirl spread std(w)/|mean w| {:.3} > {}: the whirl reverses: erratic",
                e.whirl_spread, t.spread_limit
            ),
        );
    }
    if e.collision_growth > t.collision_growth_limit {
        return (
            Regime::Erratic,
            format!(
                "collision forces grow {:.2} times within the run (limit {}): erratic",
                e.collision_growth, t.collision_growth_limit
            ),
        );
    }
    let to_ball_set = (e.whirl_ratio - 1.0).abs();
    let to_load = (e.whirl_ratio - e.load_whirl_ratio).abs();
    let steady = format!(
        "{spread}, whirl spread {:.3}: a steady whirl at {:.3} of the cage speed, {to_ball_set:.3} from the ball set's 1 and {to_load:.3} from the load's {:.3}",
        e.whirl_spread, e.whirl_ratio, e.load_whirl_ratio
    );
    if to_ball_set <= to_load {
        (Regime::BallSetWhirl, format!("{steady}: ball-set whirl"))
    } else {
        (
            Regime::LoadLockedWhirl,
            format!("{steady}: load-locked whirl"),
        )
    }
}

/// Mean of the last third of `peaks` over the mean of its first third (1 for fewer than three
/// values or a zero mean).
pub fn growth(peaks: &[f64]) -> f64 {
    let third = peaks.len() / 3;
    if third == 0 {
        return 1.0;
    }
    let mean = |p: &[f64]| p.iter().sum::<f64>() / p.len() as f64;
    let (first, last) = (mean(&peaks[..third]), mean(&peaks[peaks.len() - third..]));
    if first > 0.0 && last > 0.0 {
        last / first
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: Thresholds = Thresholds {
        spread_limit: 0.25,
        collision_growth_limit: 3.0,
    };

    fn steady(whirl_ratio: f64, load_whirl_ratio: f64) -> Evidence {
        Evidence {
            eccentricity: 0.98,
            orbit_spread: 0.01,
            land_contact_fraction: 1.0,
            whirl_ratio,
            whirl_spread: 0.02,
            load_whirl_ratio,
            collision_growth: 1.1,
        }
    }

    /// Each regime from numbers placed on either side of its thresholds (exact decisions).
    #[test]
    fn each_regime_from_its_numbers() {
        let centred = Evidence {
            eccentricity: 0.2,
            orbit_spread: 0.4,
            land_contact_fraction: 0.0,
            whirl_spread: 5.0,
            ..steady(0.9, 2.3)
        };
        assert_eq!(classify(&centred, &T).0, Regime::Centred);
        // Touching the land 10 % of the time is no longer floating.
        let touching = Evidence {
            land_contact_fraction: 0.1,
            ..centred
        };
        assert_eq!(classify(&touching, &T).0, Regime::Erratic);
        let parked = Evidence {
            whirl_spread: f64::INFINITY,
            ..steady(0.02, 0.0)
        };
        assert_eq!(classify(&parked, &T).0, Regime::Parked);
        assert_eq!(classify(&steady(0.96, 2.33), &T).0, Regime::BallSetWhirl);
        assert_eq!(classify(&steady(2.25, 2.33), &T).0, Regime::LoadLockedWhirl);
        // Sub-synchronous whirl, nearer the ball set's speed than the load's.
        assert_eq!(classify(&steady(0.56, 2.33), &T).0, Regime::BallSetWhirl);
        let reversing = Evidence {
            whirl_spread: 0.3,
            ..steady(0.9, 2.3)
        };
        assert_eq!(classify(&reversing, &T).0, Regime::Erratic);
        let jumping = Evidence {
            orbit_spread: 0.37,
            ..steady(0.89, 0.0)
        };
        assert_eq!(classify(&jumping, &T).0, Regime::Erratic);
        let growing = Evidence {
            collision_growth: 3.5,
            ..steady(1.0, 2.3)
        };
        let (regime, why) = classify(&growing, &T);
        assert_eq!(regime, Regime::Erratic);
        assert!(why.contains("3.50"), "{why}");
        assert!(Regime::Parked.is_stable() && !Regime::Erratic.is_stable());
    }

    /// The growth of per-revolution peaks: last third over first third.
    #[test]
    fn growth_of_peaks() {
        assert_eq!(growth(&[1.0, 1.0, 2.0, 2.0, 4.0, 4.0]), 4.0);
        assert_eq!(growth(&[1.0, 2.0]), 1.0);
        assert_eq!(growth(&[0.0, 0.0, 5.0]), 1.0);
    }
}

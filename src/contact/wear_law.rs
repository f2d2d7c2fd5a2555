//! Wear: the laws that turn a contact's load and sliding into a worn volume per unit time, for
//! each body of the pair with its own coefficient and hardness.
//!
//! Archard's law (the reference study's): `w = K Q V / H`, volume per time, `K` the
//! dimensionless wear coefficient of the worn body's material in its pair, `H` its hardness.
//! At a ball/race contact `Q V` is the integral of pressure times local sliding speed over the
//! contact ellipse, `int p |v| dA` ([`crate::interfaces::ball_race`]); at the pocket's point
//! contacts and over the land's faces, the sum of load times sliding speed.
//!
//! The power law `w = K (Q/Q_r)^a (V/V_r)^b Q_r V_r / H` is applied to a contact's totals: its
//! normal load `Q` and its load-weighted mean sliding speed `V = int p |v| dA / Q`. With
//! `a = b = 1` it is Archard's law exactly, whatever the references; otherwise the rate is not
//! linear in `Q V` (so a contact's rate cannot be prorated from another load), while it stays
//! linear in `K` (so rates for another coefficient can).

use crate::scenario::WearLaw;

/// A wear law compiled for the hot path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    Archard,
    Power {
        load_exponent: f64,
        speed_exponent: f64,
        reference_load: f64,
        reference_speed: f64,
    },
}

impl Law {
    pub fn new(law: &WearLaw) -> Self {
        match *law {
            WearLaw::Archard => Law::Archard,
            WearLaw::Power {
                load_exponent,
                speed_exponent,
                reference_load_n,
                reference_speed_m_s,
            } => Law::Power {
                load_exponent,
                speed_exponent,
                reference_load: reference_load_n,
                reference_speed: reference_speed_m_s,
            },
        }
    }

    /// `Q V` for Archard, `(Q/Q_r)^a (V/V_r)^b Q_r V_r` for the power law, N m/s: the factor that
    /// `K / H` turns into a volume rate. `load` in N, `load_times_speed` the contact's
    /// `int p |v| dA` (or `Q V`), N m/s.
    #[inline]
    pub fn severity(&self, load: f64, load_times_speed: f64) -> f64 {
        match *self {
            Law::Archard => load_times_speed,
            Law::Power {
                load_exponent,
                speed_exponent,
                reference_load,
                reference_speed,
            } => {
                if load <= 0.0 || load_times_speed <= 0.0 {
                    return 0.0;
                }
                let speed = load_times_speed / load;
                (load / reference_load).powf(load_exponent)
                    * (speed / reference_speed).powf(speed_exponent)
                    * reference_load
                    * reference_speed
            }
        }
    }
}

/// The worn body's material constants: `K / H`, m^2/N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wearing {
    pub coefficient_over_hardness: f64,
}

impl Wearing {
    pub fn new(coefficient: f64, hardness: f64) -> Self {
        Self {
            coefficient_over_hardness: coefficient / hardness,
        }
    }

    /// Volume rate, m^3/s.
    #[inline]
    pub fn rate(&self, law: &Law, load: f64, load_times_speed: f64) -> f64 {
        self.coefficient_over_hardness * law.severity(load, load_times_speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Archard: `K Q V / H` exactly, linear in K. 1e-15.
    #[test]
    fn archard_is_k_q_v_over_h_and_linear_in_k() {
        let law = Law::Archard;
        let (q, v) = (200.0, 1.5);
        let w = Wearing::new(5e-6, 1e10).rate(&law, q, q * v);
        assert!((w - 5e-6 * q * v / 1e10).abs() < 1e-15 * w);
        let w3 = Wearing::new(15e-6, 1e10).rate(&law, q, q * v);
        assert!((w3 - 3.0 * w).abs() < 1e-15 * w3);
        // Doubling the load at the same sliding doubles the rate.
        let w2 = Wearing::new(5e-6, 1e10).rate(&law, 2.0 * q, 2.0 * q * v);
        assert!((w2 - 2.0 * w).abs() < 1e-15 * w2);
    }

    /// The power law equals Archard at exponents 1 for any references, stays linear in K, and
    /// is not linear in Q at another exponent: doubling Q at `a = 1.5` multiplies the rate by
    /// `2^1.5`. 1e-12.
    #[test]
    fn power_law_reduces_to_archard_and_is_nonlinear_otherwise() {
        let (q, qv) = (200.0, 300.0);
        let unit = Law::Power {
            load_exponent: 1.0,
            speed_exponent: 1.0,
            reference_load: 37.0,
            reference_speed: 0.3,
        };
        let archard = Wearing::new(1e-5, 1e9).rate(&Law::Archard, q, qv);
        assert!((Wearing::new(1e-5, 1e9).rate(&unit, q, qv) - archard).abs() < 1e-12 * archard);
        let law = Law::Power {
            load_exponent: 1.5,
            speed_exponent: 0.8,
            reference_load: 100.0,
            reference_speed: 1.0,
        };
        let base = Wearing::new(1e-5, 1e9).rate(&law, q, qv);
        // Same mean speed (qv/q), twice the load.
        let doubled = Wearing::new(1e-5, 1e9).rate(&law, 2.0 * q, 2.0 * qv);
        assert!(
            (doubled / base - 2f64.powf(1.5)).abs() < 1e-12,
            "{}",
            doubled / base
        );
        assert!((Wearing::new(2e-5, 1e9).rate(&law, q, qv) - 2.0 * base).abs() < 1e-12 * base);
        assert_eq!(law.severity(0.0, 0.0), 0.0);
    }
}

//! The damped Hertz normal law of a ball contact: the elastic Hertz load plus a viscous term,
//! not allowed to pull.
//!
//! `Q = max(K delta^1.5 + c d(delta)/dt, 0)`, `c = 2 zeta sqrt(k_lin m)`,
//! `k_lin = dQ/d(delta) = 1.5 K delta^0.5`.
//!
//! Sources:
//! - Hertz's load-approach law of a point contact, `Q = K delta^1.5` (Johnson, *Contact
//!   Mechanics*, 1985, §4.2, eq. 4.23; Harris & Kotzalas, *Rolling Bearing Analysis*, 5th ed.,
//!   vol. 1, ch. 6); `K` comes from [`super::hertz::HertzContact::stiffness`].
//! - The damping is a fraction `zeta` of the critical damping `2 sqrt(k m)` of the contact
//!   linearised at its deflection, with the ball's mass: a viscous term that, like Hunt &
//!   Crossley's (J. Appl. Mech. 42:440, 1975), grows with the deflection (as `delta^0.25`) and
//!   so vanishes as the contact opens. The load is clamped at zero: a separating contact does
//!   not pull the bodies together.
//!
//! The ball/race ([`crate::interfaces::ball_race`]) and ball/pocket
//! ([`crate::interfaces::ball_pocket`]) contacts both use it.

/// The normal load of a damped Hertz contact, N (not negative).
///
/// Reads the Hertz constant `stiffness` `K` (N/m^1.5) of `Q = K delta^1.5`, the elastic
/// `approach` `delta` (m, positive: the bodies overlap), the `approach_rate` `d(delta)/dt`
/// (m/s, positive: closing), the `damping_ratio` `zeta` (fraction of critical) and the `mass`
/// (kg) of the body the contact stops. Returns `max(K delta^1.5 + 2 zeta sqrt(1.5 K delta^0.5 m)
/// d(delta)/dt, 0)`.
#[inline]
pub fn normal_load(
    stiffness: f64,
    approach: f64,
    approach_rate: f64,
    damping_ratio: f64,
    mass: f64,
) -> f64 {
    let sqrt_approach = approach.sqrt();
    // Q = K delta^1.5, as K delta sqrt(delta).
    let elastic = stiffness * approach * sqrt_approach;
    // c = 2 zeta sqrt(k_lin m), k_lin = dQ/d(delta) = 1.5 K delta^0.5.
    let damping = 2.0 * damping_ratio * (1.5 * stiffness * sqrt_approach * mass).sqrt();
    (elastic + damping * approach_rate).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without damping or at rest the law is Hertz's `K delta^1.5`; the damping adds
    /// `2 zeta sqrt(1.5 K delta^0.5 m)` per m/s of approach rate; an opening contact fast
    /// enough to cancel the elastic load carries none. 1e-14 relative.
    #[test]
    fn hertz_plus_damping_clamped_at_zero() {
        let (k, delta, m): (f64, f64, f64) = (8.0e9, 4.0e-6, 2.0e-3);
        let hertz = k * delta.powf(1.5);
        assert!((normal_load(k, delta, 0.3, 0.0, m) - hertz).abs() < 1e-14 * hertz);
        assert!((normal_load(k, delta, 0.0, 0.1, m) - hertz).abs() < 1e-14 * hertz);
        let c = 2.0 * 0.1 * (1.5 * k * delta.sqrt() * m).sqrt();
        let closing = normal_load(k, delta, 0.3, 0.1, m);
        assert!((closing - (hertz + 0.3 * c)).abs() < 1e-14 * closing);
        assert_eq!(normal_load(k, delta, -2.0 * hertz / c, 0.1, m), 0.0);
    }
}

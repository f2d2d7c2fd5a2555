//! The elastic-foundation (Winkler) law of a conformal contact: a thin elastic layer pressed
//! against a rigid body, each point of its surface carrying a pressure proportional to its own
//! penetration, independently of its neighbours.
//!
//! `p = max(k delta - c_A v_n, 0)`, `k = E (1 - nu) / ((1 + nu)(1 - 2 nu) h)`,
//! `c_A = 2 zeta sqrt(k A m) / A`.
//!
//! Source: Johnson, *Contact Mechanics*, 1985, §5.9, the elastic foundation model of conformal
//! contact with a thin layer: the layer of thickness `h`, laterally constrained by the body it
//! is bonded to, deforms in uniaxial strain, so its stiffness per unit area is the
//! constrained-layer (P-wave) modulus `E (1 - nu) / ((1 + nu)(1 - 2 nu))` over `h`. Where
//! the surfaces conform (radii within 0.1 %, as a cage bore on its land), Hertz's assumption of
//! a small contact on large bodies fails and this model holds.
//!
//! Damping: a fraction `zeta` of the critical damping `2 sqrt(K m)` of the whole contact, its
//! stiffness `K = k A` over the touching area `A`, with the mass `m` of the body it stops,
//! spread evenly as a pressure per unit normal speed. The pressure is clamped at zero: a
//! separating layer does not pull.
//!
//! The cage/land contact ([`crate::interfaces::cage_land`]) uses it face by face.

/// The foundation modulus `k = E (1 - nu) / ((1 + nu)(1 - 2 nu) h)`, Pa/m: the pressure per
/// metre of penetration of a layer of Young's `modulus` `E` (Pa), Poisson's ratio `poisson`
/// `nu` and `thickness` `h` (m).
pub fn foundation_modulus(modulus: f64, poisson: f64, thickness: f64) -> f64 {
    modulus * (1.0 - poisson) / ((1.0 + poisson) * (1.0 - 2.0 * poisson) * thickness)
}

/// The damping pressure per unit normal speed, `c_A = 2 zeta sqrt(k A m) / A`, Pa s/m: the
/// fraction `damping_ratio` `zeta` of the critical damping of the contact of foundation
/// modulus `foundation_modulus` `k` (Pa/m) over the touching `area` `A` (m^2, positive) with
/// the `mass` `m` (kg), spread over that area.
#[inline]
pub fn damping_per_area(foundation_modulus: f64, area: f64, damping_ratio: f64, mass: f64) -> f64 {
    2.0 * damping_ratio * (foundation_modulus * area * mass).sqrt() / area
}

/// The pressure at a point of the foundation, Pa (not negative): `max(k delta - c_A v_n, 0)`
/// from the `foundation_modulus` `k` (Pa/m), the point's `penetration` `delta` (m, positive:
/// into the rigid body), the `damping_per_area` `c_A` (Pa s/m, [`damping_per_area`]) and the
/// `normal_speed` `v_n` of the foundation's surface relative to the rigid body along the
/// normal pointing out of the rigid body (m/s, positive: separating).
#[inline]
pub fn pressure(
    foundation_modulus: f64,
    penetration: f64,
    damping_per_area: f64,
    normal_speed: f64,
) -> f64 {
    (foundation_modulus * penetration - damping_per_area * normal_speed).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The foundation modulus is `E / h` at `nu = 0` and the P-wave modulus `lambda + 2 mu`
    /// (Lamé constants) over `h` at the composite's `nu = 0.35`. The damping pressure over the area adds up to `2 zeta sqrt(k A m)` per m/s, and a
    /// separating surface fast enough carries no pressure. 1e-14 relative.
    #[test]
    fn modulus_damping_and_pressure() {
        let (e, h) = (1.7e9, 2.5e-3);
        assert!((foundation_modulus(e, 0.0, h) - e / h).abs() < 1e-14 * e / h);
        let nu = 0.35;
        let (lambda, mu) = (
            e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)),
            e / (2.0 * (1.0 + nu)),
        );
        let k = foundation_modulus(e, nu, h);
        assert!((k - (lambda + 2.0 * mu) / h).abs() < 1e-14 * k);
        let (area, zeta, m) = (3e-5, 0.05, 1.2e-2);
        let c = damping_per_area(k, area, zeta, m);
        let critical = 2.0 * (k * area * m).sqrt();
        assert!((c * area - zeta * critical).abs() < 1e-14 * zeta * critical);
        let delta = 2e-6;
        assert_eq!(pressure(k, delta, c, 0.0), k * delta);
        assert!((pressure(k, delta, c, -0.1) - (k * delta + 0.1 * c)).abs() < 1e-14 * k * delta);
        assert_eq!(pressure(k, delta, c, 2.0 * k * delta / c), 0.0);
    }
}

//! Traction coefficient of a lubricated ball/race contact against the local sliding speed.
//!
//! The coefficient μ(s) relates the tangential traction at a point of the contact ellipse
//! to the pressure there, τ = μ(s)·p, opposite to the sliding velocity of speed s (m/s). Two
//! forms, as the scenario's [`TractionCurve`] names them:
//!
//! - `LinearToLimit { limit, slip_at_limit_m_s }`: μ = limit·s/s_lim for s < s_lim, then
//!   μ = limit. The simplest model with a finite slope at zero slip (so a Coulomb step is
//!   avoided) and a saturated, boundary-friction-like plateau.
//! - `Exponential { a, b_s_per_m, c_s_per_m, d }`: μ = (a + b·s)·exp(−c·s) + d, the analytic
//!   traction–slip form of ADORE's traction models (Gupta, P. K., *Advanced Dynamics of
//!   Rolling Elements*, Springer, 1984): with a + d = 0 it rises from zero at slope b − c·a,
//!   peaks, and falls towards the asymptote d at high slip.
//!
//! [`traction_coefficient`] evaluates a scenario curve directly; the hot path (one evaluation
//! per quadrature node per contact per right-hand side) uses the compiled [`TractionLaw`].
//!
//! Both expect the curve to have passed scenario validation: `limit` in [0, 2] and
//! `slip_at_limit_m_s` > 0; a, b, d finite and c ≥ 0. Other values are evaluated as the formula
//! says, without checks.

use crate::scenario::TractionCurve;

/// Traction coefficient μ (dimensionless) of `curve` at sliding speed `slip_speed` (m/s, ≥ 0).
///
/// The same arithmetic as [`TractionLaw::coefficient`]; build the law once when evaluating
/// many times.
pub fn traction_coefficient(curve: &TractionCurve, slip_speed: f64) -> f64 {
    TractionLaw::new(curve).coefficient(slip_speed)
}

/// A [`TractionCurve`] compiled for evaluation: `Copy`, no allocation, constants folded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractionLaw(Form);

#[derive(Debug, Clone, Copy, PartialEq)]
enum Form {
    /// μ = slope·s below `slip_at_limit` (m/s), `limit` from there; slope = limit/slip_at_limit
    /// (s/m).
    LinearToLimit {
        slope: f64,
        limit: f64,
        slip_at_limit: f64,
    },
    /// μ = (a + b s) exp(−c s) + d; b and c in s/m.
    Exponential { a: f64, b: f64, c: f64, d: f64 },
}

impl TractionLaw {
    /// Compiles `curve` (see the module docs for the forms and the values they expect).
    pub fn new(curve: &TractionCurve) -> Self {
        match *curve {
            TractionCurve::LinearToLimit {
                limit,
                slip_at_limit_m_s,
            } => Self(Form::LinearToLimit {
                slope: limit / slip_at_limit_m_s,
                limit,
                slip_at_limit: slip_at_limit_m_s,
            }),
            TractionCurve::Exponential {
                a,
                b_s_per_m,
                c_s_per_m,
                d,
            } => Self(Form::Exponential {
                a,
                b: b_s_per_m,
                c: c_s_per_m,
                d,
            }),
        }
    }

    /// Traction coefficient μ (dimensionless) at sliding speed `s` (m/s, ≥ 0). A NaN speed gives
    /// NaN.
    ///
    /// For `LinearToLimit`, μ(s_lim) = limit exactly and the linear branch comes within 2 ulp of
    /// it just below s_lim (continuous to rounding).
    #[inline]
    pub fn coefficient(&self, s: f64) -> f64 {
        let [mu] = self.coefficients(&[s]);
        mu
    }

    /// [`TractionLaw::coefficient`] at each of the speeds `s` (its one implementation), lane
    /// by lane: the form is matched once, so that the lanes' loop vectorises.
    #[inline(always)]
    pub fn coefficients<const L: usize>(&self, s: &[f64; L]) -> [f64; L] {
        match self.0 {
            Form::LinearToLimit {
                slope,
                limit,
                slip_at_limit,
            } => s.map(|s| if s >= slip_at_limit { limit } else { slope * s }),
            Form::Exponential { a, b, c, d } => s.map(|s| (a + b * s) * (-c * s).exp() + d),
        }
    }

    /// The largest slope dμ/ds over s ≥ 0, s/m (the supremum, which for a falling curve is
    /// its asymptote 0).
    ///
    /// Over a node's share Q·w of the load, a positive slope acts on the sliding speed like a
    /// viscous damper of coefficient Q·w·dμ/ds (N·s/m), which sets how stiff the traction makes
    /// the equations of motion; a negative slope (the falling branch) destabilises instead.
    ///
    /// - `LinearToLimit`: limit/s_lim on the rising branch (0 on the plateau).
    /// - `Exponential`: μ'(s) = e^(−cs)·(b − c·a − c·b·s). With c > 0 and b ≠ 0, μ'' vanishes only
    ///   at s* = 2/c − a/b, where μ'(s*) = −b·e^(−c s*); it is the maximum of μ' when b < 0 (a
    ///   minimum when b > 0), and μ' → 0 as s → ∞. So the supremum is the largest of μ'(0) =
    ///   b − c·a, μ'(s*) when s* > 0, and 0. With c = 0, μ' = b everywhere.
    pub fn max_slope(&self) -> f64 {
        match self.0 {
            Form::LinearToLimit { slope, .. } => slope.max(0.0),
            Form::Exponential { a, b, c, d: _ } => {
                if c == 0.0 {
                    return b;
                }
                let slope = |s: f64| (-c * s).exp() * (b - c * (a + b * s));
                let mut largest = slope(0.0).max(0.0);
                if b != 0.0 {
                    let s_star = 2.0 / c - a / b;
                    if s_star > 0.0 {
                        largest = largest.max(slope(s_star));
                    }
                }
                largest
            }
        }
    }
}

impl From<&TractionCurve> for TractionLaw {
    fn from(curve: &TractionCurve) -> Self {
        Self::new(curve)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(actual: f64, expected: f64) -> f64 {
        ((actual - expected) / expected).abs()
    }

    fn linear(limit: f64, slip_at_limit_m_s: f64) -> TractionCurve {
        TractionCurve::LinearToLimit {
            limit,
            slip_at_limit_m_s,
        }
    }

    fn exponential(a: f64, b: f64, c: f64, d: f64) -> TractionCurve {
        TractionCurve::Exponential {
            a,
            b_s_per_m: b,
            c_s_per_m: c,
            d,
        }
    }

    // Both entry points agree bit for bit (one implementation).
    fn both(curve: &TractionCurve, s: f64) -> f64 {
        let direct = traction_coefficient(curve, s);
        let compiled = TractionLaw::from(curve).coefficient(s);
        assert_eq!(direct.to_bits(), compiled.to_bits(), "{curve:?} at {s}");
        direct
    }

    // Linear to limit, limit 0.08 at 0.5 m/s, hand-computed: μ = 0.16·s below 0.5 m/s
    // (0.1 → 0.016, 0.25 → 0.04, 0.4 → 0.064, to 1e-15 relative), exactly 0.08 from 0.5 m/s on;
    // μ(0) = 0 exactly for every limit.
    #[test]
    fn linear_to_limit_values() {
        let curve = linear(0.08, 0.5);
        for (s, mu) in [(0.1, 0.016), (0.25, 0.04), (0.4, 0.064)] {
            assert!(rel(both(&curve, s), mu) < 1e-15, "s = {s}");
        }
        for s in [0.5, 0.75, 3.0, 1e3] {
            assert_eq!(both(&curve, s), 0.08, "s = {s}");
        }
        for limit in [0.0, 0.01, 0.08, 2.0] {
            assert_eq!(both(&linear(limit, 0.37), 0.0), 0.0);
        }
        assert!(both(&curve, f64::NAN).is_nan());
    }

    // Continuity at s_lim: the largest speed below s_lim gives limit to within 2 ulp (4.5e-16
    // relative), for several curves including ones where limit/s_lim is inexact in binary.
    #[test]
    fn linear_to_limit_is_continuous_at_the_limit() {
        for (limit, s_lim) in [(0.08, 0.5), (0.1, 0.3), (0.07, 1.0 / 3.0), (1.3, 7e-3)] {
            let curve = linear(limit, s_lim);
            let below = both(&curve, s_lim.next_down());
            assert!(rel(below, limit) < 4.5e-16, "{limit} at {s_lim}: {below}");
            assert_eq!(both(&curve, s_lim), limit);
        }
    }

    // Exponential form against mpmath 1.3 at 40 digits for a = −0.02, b = 0.2 s/m, c = 0.6 s/m,
    // d = 0.02 (μ(0) = a + d = 0, peak ≈ 0.128 near 2.3 m/s): μ(0.5) = 0.079265457654537429285,
    // μ(1) = 0.11878609449692475787, μ(2.5) = 0.12710247687124631789,
    // μ(10) = 0.024907929309799389678, to 1e-14 relative (the a + d cancellation at small s costs
    // a few ulp).
    #[test]
    fn exponential_values() {
        let curve = exponential(-0.02, 0.2, 0.6, 0.02);
        assert_eq!(both(&curve, 0.0), 0.0);
        for (s, mu) in [
            (0.5, 0.079_265_457_654_537_43),
            (1.0, 0.118_786_094_496_924_76),
            (2.5, 0.127_102_476_871_246_32),
            (10.0, 0.024_907_929_309_799_39),
        ] {
            assert!(rel(both(&curve, s), mu) < 1e-14, "s = {s}");
        }
    }

    // With b = c = 0 the exponential form is the constant a + d, exactly, at any finite slip.
    #[test]
    fn exponential_without_slip_terms_is_constant() {
        for (a, d) in [(0.05, 0.0), (0.03, 0.02), (-0.01, 0.04)] {
            let curve = exponential(a, 0.0, 0.0, d);
            for s in [0.0, 1e-6, 0.1, 1.0, 42.0, 1e6] {
                assert_eq!(both(&curve, s), a + d, "a = {a}, d = {d}, s = {s}");
            }
            assert_eq!(TractionLaw::new(&curve).max_slope(), 0.0);
        }
    }

    // max_slope against the closed forms (1e-15 absolute) and against central differences of μ
    // on the grid s = i·h, h = 1e-4 m/s, 0 < s < 40 m/s: the grid maximum may lie below the
    // supremum by h·max|μ''| ≤ 3e-5 when the supremum is at s = 0, and the difference quotient
    // errs by O(h²·μ''') ≈ 1e-9, so it must lie within [sup − 1e-4, sup + 1e-8].
    // Cases: linear (0.08/0.5 = 0.16 s/m); exponential rising from zero (maximum at s = 0,
    // b − c·a = 0.212 s/m); b < 0 (interior maximum at s* = 2/c − a/b = 4 m/s,
    // −b e^(−4) = 0.05 e^(−4)); falling everywhere (supremum the asymptote 0); c = 0 (slope b).
    #[test]
    fn max_slope_is_the_largest_slope() {
        let cases = [
            (linear(0.08, 0.5), 0.16),
            (exponential(-0.02, 0.2, 0.6, 0.02), 0.212),
            (exponential(0.1, -0.05, 1.0, 0.0), 0.05 * (-4f64).exp()),
            (exponential(0.1, 0.01, 1.0, 0.0), 0.0),
            (exponential(0.02, 0.003, 0.0, 0.0), 0.003),
        ];
        for (curve, expected) in cases {
            let law = TractionLaw::new(&curve);
            let max_slope = law.max_slope();
            assert!(
                (max_slope - expected).abs() < 1e-15,
                "{curve:?}: {max_slope}"
            );
            let h = 1e-4;
            let grid_max = (1..400_000)
                .map(|i| {
                    let s = i as f64 * h;
                    (law.coefficient(s + h) - law.coefficient(s - h)) / (2.0 * h)
                })
                .filter(|slope| slope.is_finite())
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                grid_max <= max_slope + 1e-8 && grid_max >= max_slope - 1e-4,
                "{curve:?}: grid {grid_max} vs {max_slope}"
            );
        }
    }
}

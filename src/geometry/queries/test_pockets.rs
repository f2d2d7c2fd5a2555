//! The pockets, ball and random ball centres the query tests share: the 96 x 16 reference
//! pocket's dimensions, a deterministic generator, and worn pockets with a wear scar (one that
//! conforms to the ball, a noisy one, a groove).

use crate::geometry::generate::cylindrical_pocket;
use crate::geometry::mesh::Mesh;
use crate::scenario::PocketShape;
use nalgebra::Vector3;

/// A millimetre, m.
pub(super) const MM: f64 = 1e-3;
/// The reference ball's radius, m.
pub(super) const RB: f64 = 3.90625 * MM;
/// The reference cylindrical pocket's radius, m (0.125 mm of clearance on the ball).
pub(super) const RC: f64 = 4.03125 * MM;
/// The reference pocket's extent along its axis w, m.
pub(super) const W_MIN: f64 = -1.4 * MM;
pub(super) const W_MAX: f64 = 1.6 * MM;

/// The point `p` as a vector.
pub(super) fn v(p: [f64; 3]) -> Vector3<f64> {
    Vector3::from(p)
}

/// A small deterministic generator (64-bit LCG, top bits) for the randomised tests.
pub(super) struct Lcg(pub(super) u64);
impl Lcg {
    pub(super) fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Where the ball of the scarred pocket stood when it wore its scar: pressed 150 um into
/// the leading wall (v > 0) of the 96 x 16 reference pocket (0.125 mm clearance).
pub(super) const SCAR_CENTRE: [f64; 3] = [0.0, 0.125 * MM + 150e-6, 0.2 * MM];

/// A late-epoch worn pocket: the 96 x 16 reference cylinder with a wear scar that conforms
/// to the ball. Every vertex inside the ball at [`SCAR_CENTRE`] is pushed radially outward
/// from the axis onto the ball's sphere: a spherical dimple of the ball's radius, 150 um
/// deep, over about +-63 degrees about +v and 2.1 mm along w; the pocket is then wider
/// circumferentially than axially.
pub(super) fn scarred_pocket() -> Mesh {
    let mut mesh = cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap();
    let c = v(SCAR_CENTRE);
    for p in &mut mesh.vertices {
        if (v(*p) - c).norm() < RB {
            let r = radius_onto_ball(p, &c);
            let rho = p[0].hypot(p[1]);
            (p[0], p[1]) = (p[0] * r / rho, p[1] * r / rho);
        }
    }
    mesh
}

/// The distance from the w axis at which the radial through `p` (at its w) leaves the ball
/// of radius R_b about `c`: `|r e - c_uv|^2 + (w - c_w)^2 = R_b^2`, the outer root (NaN
/// if the radial misses the ball).
pub(super) fn radius_onto_ball(p: &[f64; 3], c: &Vector3<f64>) -> f64 {
    let rho = p[0].hypot(p[1]);
    let e = Vector3::new(p[0] / rho, p[1] / rho, 0.0);
    let across = Vector3::new(c.x, c.y, 0.0);
    let (b, dw) = (e.dot(&across), p[2] - c.z);
    b + (b * b - across.norm_squared() + RB * RB - dw * dw).sqrt()
}

/// Less ideal scars, to see the search on: the ball's centre swept along w over
/// `+-sweep` while it wore (a groove, the envelope of its spheres: sampled every
/// `sweep / 100`), and each scarred vertex then moved radially by up to `+-noise` at random.
pub(super) fn imperfect_scar(sweep: f64, noise: f64, rng: &mut Lcg) -> Mesh {
    let mut mesh = cylindrical_pocket(RC, W_MIN, W_MAX, [96, 16]).unwrap();
    let c = v(SCAR_CENTRE);
    for p in &mut mesh.vertices {
        let rho = p[0].hypot(p[1]);
        let r = (0..=200)
            .map(|k| {
                let tau = sweep * (k as f64 / 100.0 - 1.0);
                radius_onto_ball(p, &(c + Vector3::z() * tau))
            })
            .filter(|r| r.is_finite())
            .fold(rho, f64::max);
        if r > rho {
            let r = r + noise * 2.0 * (rng.uniform() - 0.5);
            (p[0], p[1]) = (p[0] * r / rho, p[1] * r / rho);
        }
    }
    mesh
}

/// A random ball centre for the exhaustive comparisons: up to 0.3 mm off the axis anywhere
/// (`in_scar = false`), or (scarred pockets) pressed into the scar: 20 um short of to 20 um
/// past its surface, in a direction within 70 degrees of +v and 1 mm along w of the scar
/// centre.
pub(super) fn random_centre(rng: &mut Lcg, shape: PocketShape, in_scar: bool) -> Vector3<f64> {
    if in_scar {
        let (a, w) = (
            (rng.uniform() - 0.5) * 140f64.to_radians(),
            (rng.uniform() - 0.5) * 2.0 * MM,
        );
        let d = Vector3::new(a.sin(), a.cos(), w / RB).normalize();
        let depth = (rng.uniform() - 0.5) * 40e-6;
        return v(SCAR_CENTRE) + d * depth;
    }
    let (a, r) = (
        rng.uniform() * std::f64::consts::TAU,
        0.3 * MM * rng.uniform().sqrt(),
    );
    let w = W_MIN + (W_MAX - W_MIN) * rng.uniform();
    let w = if shape == PocketShape::Spherical {
        0.3 * w
    } else {
        w
    };
    Vector3::new(r * a.cos(), r * a.sin(), w)
}

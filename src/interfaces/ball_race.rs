//! Ball/race contact: from where the ball and the race are and how they move, the Hertz normal
//! load (with damping), the contact ellipse, and the traction, friction power and the wear
//! integral `int p |v| dA`, all integrated over the ellipse.
//!
//! Geometry (Harris & Kotzalas, Rolling Bearing Analysis, 5th ed., Advanced Concepts, ch. 3):
//! the groove's curvature centres lie on a circle in the ring (axial position `x_g`, radius
//! `r_g` in the ring frame). The ball touches the groove along the line from the curvature
//! centre `O` nearest the ball centre `p` (the one in the ball's meridian plane) through `p`:
//! the approach is `delta = |p - O| - (f - 1/2) D`, the contact normal `n = (p - O)/|p - O|`
//! points from the ball centre to the contact.
//!
//! Sliding (Harris, ch. 3, "sliding in the contact"; Gupta, Advanced Dynamics of Rolling
//! Elements, 1984): the contact surface is deformed to the radius
//! `R_d = 2 R_1 R_2 / (R_1 + R_2)` (ball radius `R_1 = D/2`, groove radius `R_2 = f D`) across
//! the ellipse's major axis, so a point at `xi` along the major axis `e_a` and `eta` along the
//! minor axis `e_b` (the rolling direction) sits at
//! `P = P0 + xi e_a + eta e_b - z(xi) n`, `z = R_d - sqrt(R_d^2 - xi^2)`, and its distance from
//! each body's axis of rotation, hence its rolling speed, varies with `xi`. With the relative
//! angular velocity `dw = w_ball - w_race`, the slip at that point in the contact plane is
//! `s_a = s0_a - eta dw.n - z dw.e_b`, `s_b = s0_b + xi dw.n + z dw.e_a`:
//! rolling, spin about the normal and the curvature of the deformed surface.

use super::motion::{BallMotion, RaceMotion};
use crate::contact::damped_hertz;
use crate::contact::hertz::{Curvatures, HertzContact, HertzError};
use crate::contact::quadrature::{EllipseQuadrature, Node};
use crate::contact::traction::TractionLaw;
use nalgebra::Vector3;

/// One groove and what its contacts need, constant over a run.
#[derive(Debug, Clone)]
pub struct Groove {
    /// Curvature-centre circle in the ring frame: axial position and radius, m.
    pub centre_axial: f64,
    pub centre_radius: f64,
    /// `f = r_groove / D`
    pub curvature_factor: f64,
    pub inner: bool,
    /// Hertz constants against the contact angle, tabulated.
    pub table: HertzTable,
    /// Radius of the deformed contact surface across the major axis, m.
    pub deformed_radius: f64,
}

/// Contact-independent constants.
#[derive(Debug, Clone)]
pub struct ContactSettings {
    pub ball_diameter: f64,
    pub ball_mass: f64,
    pub damping_ratio: f64,
    pub traction: TractionLaw,
    pub quadrature: EllipseQuadrature,
}

/// What one ball/race contact does, bearing frame.
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactOutput {
    /// Normal load (elastic plus damping, not negative), N.
    pub load: f64,
    /// Elastic approach, m (negative: a gap, and every other field is zero).
    pub approach: f64,
    /// Sine and cosine of the contact angle (`n = (-sin a, -cos a)` inner, `(sin a, cos a)`
    /// outer, in the meridian plane); see [`ContactOutput::angle`].
    pub sin_angle: f64,
    pub cos_angle: f64,
    /// Centre of the contact ellipse.
    pub point: Vector3<f64>,
    pub force_on_ball: Vector3<f64>,
    /// About the ball centre.
    pub moment_on_ball: Vector3<f64>,
    /// Semi-axes of the ellipse, m.
    pub semi_major: f64,
    pub semi_minor: f64,
    /// Friction power `int tau . v dA`, W (not negative).
    pub friction_power: f64,
    /// `int p |v| dA`, the Archard integral, N m/s.
    pub pressure_slip_integral: f64,
    /// Load-weighted mean sliding speed, `int p |v| dA / Q`, m/s.
    pub mean_slip_speed: f64,
    /// Spin of the ball relative to the race about the contact normal, rad/s.
    pub spin: f64,
}

impl ContactOutput {
    /// Contact angle, rad (0 when there is no contact).
    pub fn angle(&self) -> f64 {
        self.sin_angle.atan2(self.cos_angle)
    }

    /// Force and moment (about `centre`) the contact applies to the race.
    pub fn reaction_on_race(
        &self,
        ball_centre: &Vector3<f64>,
        race_centre: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let force = -self.force_on_ball;
        let moment =
            -(self.moment_on_ball + (ball_centre - race_centre).cross(&self.force_on_ball));
        (force, moment)
    }
}

/// Hertz constants of a groove tabulated against the sine of the contact angle: the stiffness
/// `K` of `Q = K delta^1.5` and the semi-axis coefficients `a = c_a sqrt(delta)`,
/// `b = c_b sqrt(delta)` (from `a = a(Q)` at the elastic load `Q = K delta^1.5`: the ellipse
/// follows the deformation). The exact solution (elliptic integrals,
/// [`crate::contact::hertz`]) is evaluated at `TABLE_ROWS` evenly spaced values of `sin a` and
/// interpolated linearly; the interpolation error is below 1e-7 relative up to 60 deg and
/// 1e-6 up to 80 deg (tested), far under
/// the uncertainty of any curvature factor, and it keeps the elliptic integrals and the
/// arctangent off the right-hand side.
#[derive(Debug, Clone)]
pub struct HertzTable {
    rows: Vec<[f64; 3]>,
}

const TABLE_ROWS: usize = 4001;

impl HertzTable {
    pub fn new(
        inner: bool,
        ball_diameter: f64,
        pitch_diameter: f64,
        curvature_factor: f64,
        e_star: f64,
    ) -> Result<Self, HertzError> {
        let mut rows = Vec::with_capacity(TABLE_ROWS);
        for i in 0..TABLE_ROWS {
            let alpha = (i as f64 / (TABLE_ROWS - 1) as f64).asin();
            rows.push(exact_row(
                inner,
                ball_diameter,
                pitch_diameter,
                curvature_factor,
                e_star,
                alpha,
            )?);
        }
        Ok(Self { rows })
    }

    /// `(K, c_a, c_b)` at `sin a`; `|sin a|` beyond 1 is clamped (the curvature depends on the
    /// angle only through `cos a` in the rolling radius, so the sign does not matter).
    #[inline]
    pub fn at(&self, sin_alpha: f64) -> [f64; 3] {
        let last = (self.rows.len() - 1) as f64;
        let u = (sin_alpha.abs() * last).min(last);
        let i = (u as usize).min(self.rows.len() - 2);
        let t = u - i as f64;
        let (lo, hi) = (self.rows[i], self.rows[i + 1]);
        [
            lo[0] + t * (hi[0] - lo[0]),
            lo[1] + t * (hi[1] - lo[1]),
            lo[2] + t * (hi[2] - lo[2]),
        ]
    }
}

/// The exact `(K, c_a, c_b)` at contact angle `alpha`.
pub fn exact_row(
    inner: bool,
    d: f64,
    dm: f64,
    f: f64,
    e_star: f64,
    alpha: f64,
) -> Result<[f64; 3], HertzError> {
    let curvatures = if inner {
        Curvatures::ball_inner_race(d, dm, alpha, f)
    } else {
        Curvatures::ball_outer_race(d, dm, alpha, f)
    };
    let contact = HertzContact::new(&curvatures, e_star)?;
    let k = contact.stiffness();
    // a(Q) = a(1) Q^(1/3) with Q = K delta^1.5: a = a(1) K^(1/3) sqrt(delta).
    Ok([
        k,
        contact.semi_major_axis(1.0) * k.cbrt(),
        contact.semi_minor_axis(1.0) * k.cbrt(),
    ])
}

impl Groove {
    pub fn new(
        inner: bool,
        centre: [f64; 2],
        curvature_factor: f64,
        ball_diameter: f64,
        pitch_diameter: f64,
        e_star: f64,
    ) -> Result<Self, HertzError> {
        let (r1, r2) = (0.5 * ball_diameter, curvature_factor * ball_diameter);
        Ok(Self {
            centre_axial: centre[0],
            centre_radius: centre[1],
            curvature_factor,
            inner,
            table: HertzTable::new(
                inner,
                ball_diameter,
                pitch_diameter,
                curvature_factor,
                e_star,
            )?,
            deformed_radius: 2.0 * r1 * r2 / (r1 + r2),
        })
    }
}

/// Where a ball centred at `position` meets a groove: the geometry the contact law starts from.
#[derive(Debug, Clone, Copy)]
pub struct Touch {
    /// The groove curvature centre in the ball's meridian plane, bearing frame.
    pub groove_centre: Vector3<f64>,
    /// Unit normal from the ball centre towards the contact.
    pub normal: Vector3<f64>,
    /// Elastic approach, m (negative: a gap).
    pub approach: f64,
    pub sin_angle: f64,
    pub cos_angle: f64,
    /// Outward radial unit vector at the ball.
    pub e_r: Vector3<f64>,
}

/// The nearest curvature centre is on the groove circle at the ball's azimuth (in the ring
/// frame); `None` for a ball on the bearing axis, where the azimuth is undefined.
pub fn touch(
    position: &Vector3<f64>,
    race: &RaceMotion,
    groove: &Groove,
    ball_diameter: f64,
) -> Option<Touch> {
    let local = race.tilt.transpose() * (position - race.centre);
    let radial = (local.y * local.y + local.z * local.z).sqrt();
    let ball_radial = (position.y * position.y + position.z * position.z).sqrt();
    if radial <= 0.0 || ball_radial <= 0.0 {
        return None;
    }
    let local_centre = Vector3::new(
        groove.centre_axial,
        groove.centre_radius * local.y / radial,
        groove.centre_radius * local.z / radial,
    );
    let groove_centre = race.centre + race.tilt * local_centre;
    let to_ball = position - groove_centre;
    let distance = to_ball.norm();
    let normal = to_ball / distance;
    let e_r = Vector3::new(0.0, position.y / ball_radial, position.z / ball_radial);
    // n = (-sin a, -cos a) at the inner race, (sin a, cos a) at the outer, in (x, r).
    let (n_x, n_r) = (normal.x, normal.dot(&e_r));
    let (sin_angle, cos_angle) = if groove.inner {
        (-n_x, -n_r)
    } else {
        (n_x, n_r)
    };
    Some(Touch {
        groove_centre,
        normal,
        approach: distance - (groove.curvature_factor - 0.5) * ball_diameter,
        sin_angle,
        cos_angle,
        e_r,
    })
}

/// The approach (m, 0 without contact) and the Hertz constant `K` (N/m^1.5) of the contact;
/// the elastic energy stored is `(2/5) K delta^2.5`.
pub fn approach_and_stiffness(
    position: &Vector3<f64>,
    race: &RaceMotion,
    groove: &Groove,
    ball_diameter: f64,
) -> (f64, f64) {
    match touch(position, race, groove, ball_diameter) {
        Some(t) if t.approach > 0.0 => (t.approach, groove.table.at(t.sin_angle)[0]),
        Some(t) => (0.0, groove.table.at(t.sin_angle)[0]),
        None => (0.0, 0.0),
    }
}

/// The contact of `ball` with `groove` on a race moving as `race`; `None` when the ball's
/// azimuth is undefined (on the axis). Compiled wide where the processor allows
/// ([`crate::wide_vectors`]: the traction's lanes four at a time).
pub fn contact(
    ball: &BallMotion,
    race: &RaceMotion,
    groove: &Groove,
    settings: &ContactSettings,
) -> Option<ContactOutput> {
    crate::wide_vectors::wide_vectors!(contact_kernel(
        ball: &BallMotion,
        race: &RaceMotion,
        groove: &Groove,
        settings: &ContactSettings,
    ) -> Option<ContactOutput>)
}

/// [`contact`]'s computation.
#[inline(always)]
fn contact_kernel(
    ball: &BallMotion,
    race: &RaceMotion,
    groove: &Groove,
    settings: &ContactSettings,
) -> Option<ContactOutput> {
    let d = settings.ball_diameter;
    let t = touch(&ball.position, race, groove, d)?;
    let (approach, n, centre, e_r_ball) = (t.approach, t.normal, t.groove_centre, t.e_r);
    let (sin_alpha, cos_alpha) = (t.sin_angle, t.cos_angle);
    if approach <= 0.0 {
        return Some(ContactOutput {
            approach,
            ..Default::default()
        });
    }
    let [stiffness, c_a, c_b] = groove.table.at(sin_alpha);

    // Normal load: Hertz plus viscous damping with the ball mass (contact::damped_hertz). The
    // approach grows as the ball centre moves along n relative to the groove's curvature
    // centre, which moves with the race.
    let groove_velocity = race.velocity + race.angular_velocity.cross(&(centre - race.centre));
    let approach_rate = n.dot(&(ball.velocity - groove_velocity));
    let load = damped_hertz::normal_load(
        stiffness,
        approach,
        approach_rate,
        settings.damping_ratio,
        settings.ball_mass,
    );
    if load <= 0.0 {
        return Some(ContactOutput {
            approach,
            sin_angle: sin_alpha,
            cos_angle: cos_alpha,
            ..Default::default()
        });
    }

    // Contact frame: e_a the major axis (in the meridian plane, across the groove), e_b the
    // minor axis (rolling direction), n the normal; e_a x e_b = n.
    let e_theta = Vector3::x().cross(&e_r_ball);
    let e_a = e_theta.cross(&n).normalize();
    let e_b = n.cross(&e_a);
    // The ellipse follows the deformation: a = c_a sqrt(delta), b = c_b sqrt(delta) (HertzTable).
    let sqrt_delta = approach.sqrt();
    let (a, b) = (c_a * sqrt_delta, c_b * sqrt_delta);
    let to_centre = 0.5 * (d - approach);
    let point = ball.position + to_centre * n;

    // Slip at the ellipse centre and its variation (module docs).
    let s0 = ball.velocity + ball.angular_velocity.cross(&(point - ball.position))
        - race.velocity
        - race.angular_velocity.cross(&(point - race.centre));
    let dw = ball.angular_velocity - race.angular_velocity;
    let (s0_a, s0_b) = (s0.dot(&e_a), s0.dot(&e_b));
    let (w_n, w_a, w_b) = (dw.dot(&n), dw.dot(&e_a), dw.dot(&e_b));

    // Traction over the ellipse: tau = -mu(|s|) p s/|s| (module docs), per unit load; the
    // load multiplies the sums at the end.
    let slips = SlipField {
        a,
        b,
        deformed_radius: groove.deformed_radius,
        to_centre,
        s0_a,
        s0_b,
        w_n,
        w_a,
        w_b,
    };
    let quadrature = &settings.quadrature;
    let nodes = quadrature.nodes();
    let law = &settings.traction;
    // The default rule's strips of 3 four at a time, lane by lane (the same arithmetic in the
    // same order as any other width).
    let sums = match quadrature.minor_points() {
        3 => traction_sums_of_threes(nodes.as_chunks::<3>().0, &slips, law),
        m => traction_sums(nodes.chunks_exact(m), &slips, law, TractionSums::default()),
    };
    let (f_a, f_b) = (load * sums.f_a, load * sums.f_b);
    let (m_n, m_a, m_b) = (load * sums.m_n, load * sums.m_a, load * sums.m_b);
    let (power, pv) = (load * sums.power, load * sums.pv);
    let force_on_ball = -load * n + f_a * e_a + f_b * e_b;
    let moment_on_ball = m_n * n + m_a * e_b - m_b * e_a;
    Some(ContactOutput {
        load,
        approach,
        sin_angle: sin_alpha,
        cos_angle: cos_alpha,
        point,
        force_on_ball,
        moment_on_ball,
        semi_major: a,
        semi_minor: b,
        friction_power: power,
        pressure_slip_integral: pv,
        mean_slip_speed: pv / load,
        spin: w_n,
    })
}

/// The slip over a contact ellipse of semi-axes `a`, `b` (module docs): at a node `(xi, eta)`
/// `s_a = s0_a - z w_b - eta w_n`, `s_b = s0_b + xi w_n + z w_a`, `z` the depth of the deformed
/// groove section (radius `deformed_radius`) below the ellipse's plane at `xi`; `to_centre`
/// from the ball's centre to the ellipse's (the lever of the traction, less `z`).
struct SlipField {
    a: f64,
    b: f64,
    deformed_radius: f64,
    to_centre: f64,
    s0_a: f64,
    s0_b: f64,
    w_n: f64,
    w_a: f64,
    w_b: f64,
}

/// The traction's force, moments (`n`, `e_a`, `e_b` components), friction power and the
/// Archard integral `sum w |s|`, per unit load.
#[derive(Default)]
struct TractionSums {
    f_a: f64,
    f_b: f64,
    m_n: f64,
    m_a: f64,
    m_b: f64,
    power: f64,
    pv: f64,
}

/// A strip's slip (each strip's nodes share `x`; within a strip `xi`, `z` and `s_b` are
/// constant and `s_a` is linear in `eta`): `xi`, `z`, `s_a` at `eta = 0`, `s_b`.
#[inline(always)]
fn strip_slip(f: &SlipField, x: f64) -> [f64; 4] {
    let r_d = f.deformed_radius;
    let xi = f.a * x;
    let z = r_d - (r_d * r_d - xi * xi).max(0.0).sqrt();
    [xi, z, f.s0_a - z * f.w_b, f.s0_b + xi * f.w_n + z * f.w_a]
}

/// A node's traction terms: `eta`, `s_a`, `|s|^2`, `|s|`, `k = w mu(|s|) / |s|` and its
/// weight `w`.
struct NodeTerms {
    eta: f64,
    s_a: f64,
    speed_squared: f64,
    speed: f64,
    k: f64,
    weight: f64,
}

/// Below this slip speed (m/s) its direction is meaningless and `mu / s` is held at its value
/// there, which for a curve rising linearly from zero is exact.
const SLIP_FLOOR: f64 = 1e-9;

impl TractionSums {
    /// Adds a strip at `xi`, `z` (its slip `s_b`) of the nodes `nodes`, in their order.
    #[inline(always)]
    fn add_strip(
        &mut self,
        f: &SlipField,
        [xi, z, s_b]: [f64; 3],
        nodes: impl Iterator<Item = NodeTerms>,
    ) {
        let (mut sum_a, mut sum_b, mut sum_eta_a) = (0.0, 0.0, 0.0);
        for t in nodes {
            sum_a -= t.k * t.s_a;
            sum_b -= t.k * s_b;
            sum_eta_a -= t.k * t.s_a * t.eta;
            self.power += t.k * t.speed_squared;
            self.pv += t.weight * t.speed;
        }
        let lever = f.to_centre - z;
        self.f_a += sum_a;
        self.f_b += sum_b;
        self.m_n += xi * sum_b - sum_eta_a;
        self.m_a += lever * sum_a;
        self.m_b += lever * sum_b;
    }
}

/// The traction sums over the rule's `strips`, in the rule's order, strip by strip.
#[inline(always)]
fn traction_sums<'n, S: AsRef<[Node]> + ?Sized + 'n>(
    strips: impl Iterator<Item = &'n S>,
    f: &SlipField,
    law: &TractionLaw,
    mut sums: TractionSums,
) -> TractionSums {
    for strip in strips {
        let strip = strip.as_ref();
        let [xi, z, s_a_strip, s_b] = strip_slip(f, strip[0].x);
        let terms = strip.iter().map(|node| {
            let eta = f.b * node.y;
            let s_a = s_a_strip - eta * f.w_n;
            let speed_squared = s_a * s_a + s_b * s_b;
            let speed = speed_squared.sqrt();
            let s = speed.max(SLIP_FLOOR);
            let [mu] = law.coefficients(&[s]);
            NodeTerms {
                eta,
                s_a,
                speed_squared,
                speed,
                k: node.weight * (mu / s),
                weight: node.weight,
            }
        });
        sums.add_strip(f, [xi, z, s_b], terms);
    }
    sums
}

/// Strips taken together in [`traction_sums_of_threes`].
const LANES: usize = 4;

/// [`traction_sums`] over the default rule's strips of three, the same bits: the slips, their
/// square roots and the law's factors of [`LANES`] strips at a time, lane by lane (so that
/// they vectorise), then summed strip by strip in the rule's order as there; the strips left
/// over by [`traction_sums`] itself. Always inlined: into [`contact`]'s wide version too,
/// whose four lanes are what the lanes are for.
#[inline(always)]
fn traction_sums_of_threes(strips: &[[Node; 3]], f: &SlipField, law: &TractionLaw) -> TractionSums {
    let (blocks, rest) = strips.as_chunks::<LANES>();
    let mut sums = TractionSums::default();
    for block in blocks {
        // Lane `l` is strip `l` of the block; `[j][l]` its node `j`.
        let slip: [[f64; 4]; LANES] = std::array::from_fn(|l| strip_slip(f, block[l][0].x));
        let s_a_strip: [f64; LANES] = std::array::from_fn(|l| slip[l][2]);
        let s_b: [f64; LANES] = std::array::from_fn(|l| slip[l][3]);
        let mut eta = [[0.0; LANES]; 3];
        let mut s_a = [[0.0; LANES]; 3];
        let mut speed_squared = [[0.0; LANES]; 3];
        let mut speed = [[0.0; LANES]; 3];
        let mut k = [[0.0; LANES]; 3];
        for j in 0..3 {
            let y: [f64; LANES] = std::array::from_fn(|l| block[l][j].y);
            let weight: [f64; LANES] = std::array::from_fn(|l| block[l][j].weight);
            for l in 0..LANES {
                eta[j][l] = f.b * y[l];
                s_a[j][l] = s_a_strip[l] - eta[j][l] * f.w_n;
                speed_squared[j][l] = s_a[j][l] * s_a[j][l] + s_b[l] * s_b[l];
                speed[j][l] = speed_squared[j][l].sqrt();
            }
            let s = speed[j].map(|v| v.max(SLIP_FLOOR));
            let mu = law.coefficients(&s);
            for l in 0..LANES {
                k[j][l] = weight[l] * (mu[l] / s[l]);
            }
        }
        for l in 0..LANES {
            let [xi, z, _, s_b] = slip[l];
            let terms = (0..3).map(|j| NodeTerms {
                eta: eta[j][l],
                s_a: s_a[j][l],
                speed_squared: speed_squared[j][l],
                speed: speed[j][l],
                k: k[j][l],
                weight: block[l][j].weight,
            });
            sums.add_strip(f, [xi, z, s_b], terms);
        }
    }
    traction_sums(rest.iter(), f, law, sums)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::TractionCurve;
    use crate::statistics::uniform_values;
    use nalgebra::Matrix3;

    const D: f64 = 7.8125e-3;
    const DM: f64 = 42.8e-3;

    /// A fixed outer groove (reference geometry), a ball pressed into it by `approach` at
    /// contact angle 0, and the contact settings with a saturated traction `mu`.
    fn setup(n: usize, m: usize, mu: f64) -> (Groove, RaceMotion, ContactSettings, Vector3<f64>) {
        let groove = Groove::new(false, [0.0, 0.5 * DM - 0.017 * D], 0.517, D, DM, 2.0e11).unwrap();
        let race = RaceMotion {
            centre: Vector3::zeros(),
            tilt: Matrix3::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        };
        let settings = ContactSettings {
            ball_diameter: D,
            ball_mass: 1e-3,
            damping_ratio: 0.0,
            traction: TractionLaw::new(&TractionCurve::LinearToLimit {
                limit: mu,
                slip_at_limit_m_s: 1e-9,
            }),
            quadrature: EllipseQuadrature::new(n, m),
        };
        // Ball centre on +y, 10 um deeper than touching.
        let position = Vector3::new(0.0, 0.5 * DM + 10e-6, 0.0);
        (groove, race, settings, position)
    }

    /// Uniform slip (a ball sliding without rotation): every point slips at v, so the traction
    /// is `mu Q` against the slip and `int p |v| dA = Q v` exactly, for any rule. 1e-12.
    #[test]
    fn uniform_slip_gives_q_times_v() {
        let (groove, race, settings, position) = setup(16, 3, 0.15);
        let v = 2.5;
        let ball = BallMotion {
            position,
            velocity: Vector3::new(0.0, 0.0, v),
            angular_velocity: Vector3::zeros(),
        };
        let c = contact(&ball, &race, &groove, &settings).unwrap();
        assert!((c.pressure_slip_integral - c.load * v).abs() < 1e-12 * c.load * v);
        let tangential = c.force_on_ball.z;
        assert!(
            (tangential + 0.15 * c.load).abs() < 1e-12 * c.load,
            "{tangential} vs {}",
            -0.15 * c.load
        );
        assert!((c.friction_power - 0.15 * c.load * v).abs() < 1e-12 * c.load * v);
    }

    /// Pure spin about the contact normal at rate w with saturated traction:
    /// `int p |v| dA = (3/8) Q w a E(k)`, `k^2 = 1 - (b/a)^2` (the closed form of the wear
    /// issue; polar substitution, `int_0^1 rho^2 sqrt(1 - rho^2) d rho = pi/16`), the spin
    /// moment is `-mu` times it over `w`, the power `mu` times it. Converges with the rule:
    /// below 5e-3 at 16 x 3 (the default), below 5e-4 at 64 x 16.
    #[test]
    fn pure_spin_matches_closed_form_and_converges() {
        let mut previous = f64::INFINITY;
        for (n, m, bound) in [(8, 2, 3e-2), (16, 3, 5e-3), (32, 8, 1.5e-3), (64, 16, 5e-4)] {
            let (groove, race, settings, position) = setup(n, m, 0.15);
            let w = 1000.0;
            // The contact normal at angle 0 on the outer race is +y (the radial direction).
            let ball = BallMotion {
                position,
                velocity: Vector3::zeros(),
                angular_velocity: Vector3::new(0.0, w, 0.0),
            };
            let c = contact(&ball, &race, &groove, &settings).unwrap();
            let k2 = 1.0 - (c.semi_minor / c.semi_major).powi(2);
            let e = ellip::ellipe(k2).unwrap();
            let exact = 3.0 / 8.0 * c.load * w * c.semi_major * e;
            let error = (c.pressure_slip_integral - exact).abs() / exact;
            assert!(
                error < bound,
                "{n} x {m}: relative error {error:.3e} above {bound:.1e}"
            );
            assert!(
                error < previous,
                "{n} x {m}: error {error:.3e} did not fall below {previous:.3e}"
            );
            previous = error;
            let moment = c.moment_on_ball.y;
            assert!(
                (moment + 0.15 * c.pressure_slip_integral / w).abs() < 1e-9 * exact / w,
                "spin moment {moment}"
            );
            assert!((c.friction_power - 0.15 * c.pressure_slip_integral).abs() < 1e-9 * exact);
            assert!(
                c.force_on_ball.x.abs() < 1e-9 * c.load && c.force_on_ball.z.abs() < 1e-9 * c.load,
                "net traction of pure spin is zero by symmetry"
            );
        }
    }

    /// The race contact compiled for AVX2 (where this processor has it) and for the baseline
    /// gives the same bits (`crate::wide_vectors`): 500 random states of a ball in the outer
    /// groove (approach 0 to 20 um, contact angle to about 25 degrees, sliding and spinning),
    /// the exponential traction law, the default 16 x 3 rule; every output's bits compared.
    #[test]
    fn wide_and_baseline_contacts_are_the_same_bits() {
        let (groove, race, mut settings, _) = setup(16, 3, 0.15);
        settings.traction = TractionLaw::new(&TractionCurve::Exponential {
            a: -0.02,
            b_s_per_m: 0.8,
            c_s_per_m: 2.0,
            d: 0.02,
        });
        let mut uniform = uniform_values(11);
        let mut touching = 0;
        for _ in 0..500 {
            let depth = 20e-6 * uniform();
            let axial = 1.5e-3 * (uniform() - 0.5);
            let ball = BallMotion {
                position: Vector3::new(axial, 0.5 * DM + depth, 0.0),
                velocity: Vector3::new(0.1, 0.01, 20.0) * (uniform() - 0.5),
                angular_velocity: Vector3::new(
                    3e3 * (uniform() - 0.5),
                    2e4 * (uniform() - 0.5),
                    1e4 * (uniform() - 0.5),
                ),
            };
            let (wide, baseline) = crate::wide_vectors::wide_and_baseline(|| {
                contact(&ball, &race, &groove, &settings)
            });
            // Debug prints each f64 in its shortest round-trip form: equal strings, equal bits
            // (a NaN's payload aside).
            assert_eq!(format!("{wide:?}"), format!("{baseline:?}"));
            touching += usize::from(wide.is_some_and(|c| c.load > 0.0));
        }
        assert!(touching > 300, "only {touching} of 500 states touch");
    }

    /// The tabulated Hertz constants against the exact solution between the table rows:
    /// 1e-7 relative up to 60 deg, 1e-6 up to 80 deg (rows are even in sin a, so they thin
    /// out towards 90 deg, where no ball bearing runs).
    #[test]
    fn hertz_table_interpolation_error_is_small() {
        let table = HertzTable::new(true, D, DM, 0.522, 1.2e11).unwrap();
        for i in 0..800 {
            let alpha = (0.1 * i as f64 + 0.0377).to_radians();
            let exact = exact_row(true, D, DM, 0.522, 1.2e11, alpha).unwrap();
            let got = table.at(alpha.sin());
            let bound = if alpha.to_degrees() <= 60.0 {
                1e-7
            } else {
                1e-6
            };
            for k in 0..3 {
                assert!(
                    (got[k] - exact[k]).abs() < bound * exact[k],
                    "{} deg, column {k}: {} vs {}",
                    alpha.to_degrees(),
                    got[k],
                    exact[k]
                );
            }
        }
    }

    /// The default rule's strips of three taken four at a time give the strip-by-strip sums
    /// bit for bit (the same arithmetic, summed in the same order), for both traction forms,
    /// with strips left over (5 x 3 nodes: one block and one strip) and without (16 x 3), over
    /// random slip fields, a quarter of them below the slip floor.
    #[test]
    fn strips_of_three_by_lanes_are_the_strip_by_strip_sums() {
        let laws = [
            TractionLaw::new(&TractionCurve::LinearToLimit {
                limit: 0.15,
                slip_at_limit_m_s: 0.1,
            }),
            TractionLaw::new(&TractionCurve::Exponential {
                a: -0.02,
                b_s_per_m: 0.8,
                c_s_per_m: 2.0,
                d: 0.02,
            }),
        ];
        let mut uniform = {
            let mut values = uniform_values(7);
            move || values() - 0.5
        };
        for major in [5, 16] {
            let quadrature = EllipseQuadrature::new(major, 3);
            assert_eq!(quadrature.minor_points(), 3);
            let nodes = quadrature.nodes();
            for law in &laws {
                for case in 0..200 {
                    // Every fourth field slips at about 1e-10 m/s, below the floor.
                    let slip = if case % 4 == 0 { 1e-9 } else { 0.2 };
                    let spin = if case % 4 == 0 { 1e-6 } else { 1.0 };
                    let f = SlipField {
                        a: 1e-3 * (1.0 + uniform()),
                        b: 1e-4 * (1.0 + uniform()),
                        deformed_radius: 4e-3 * (1.5 + uniform()),
                        to_centre: 3.9e-3,
                        s0_a: slip * uniform(),
                        s0_b: slip * uniform(),
                        w_n: spin * 200.0 * uniform(),
                        w_a: spin * 100.0 * uniform(),
                        w_b: spin * 100.0 * uniform(),
                    };
                    let lanes = traction_sums_of_threes(nodes.as_chunks::<3>().0, &f, law);
                    let strips =
                        traction_sums(nodes.chunks_exact(3), &f, law, TractionSums::default());
                    let bits = |t: &TractionSums| {
                        [t.f_a, t.f_b, t.m_n, t.m_a, t.m_b, t.power, t.pv].map(f64::to_bits)
                    };
                    assert_eq!(bits(&lanes), bits(&strips));
                }
            }
        }
    }
}

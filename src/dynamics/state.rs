//! The dynamic state: plain data, clonable and serialisable (checkpoints), packed into one flat
//! vector for the integrator. All vectors are in the bearing frame (x the bearing axis).

use crate::quasi_static::{self, Solution};
use nalgebra::{Quaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// One ball: 6 degrees of freedom.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ball {
    /// Centre, m.
    pub position: Vector3<f64>,
    /// m/s
    pub velocity: Vector3<f64>,
    /// Unit quaternion (w, i, j, k) turning ball-fixed axes into the bearing frame.
    pub orientation: Quaternion<f64>,
    /// rad/s, bearing frame.
    pub angular_velocity: Vector3<f64>,
}

/// The inner ring: its spin about its axis is prescribed (the shaft speed); it is free in
/// translation and, when the scenario allows, in tilt (small rotations about +y and +z).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InnerRing {
    /// Displacement of the ring centre from the bearing origin, m.
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    /// Tilt about +y and +z, rad.
    pub tilt: [f64; 2],
    pub tilt_rate: [f64; 2],
}

/// The cage: 6 degrees of freedom.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cage {
    /// Centre, m.
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    /// Unit quaternion turning cage axes (x its axis, pocket 0 on +y) into the bearing frame.
    pub orientation: Quaternion<f64>,
    /// rad/s, bearing frame.
    pub angular_velocity: Vector3<f64>,
}

/// Worn volume accumulated since the start of the run, m^3: the time integrals of the wear
/// rates, integrated with the motion (so their averages are exact integrals, not sample sums).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Wear {
    /// Each ball: at both races and its pocket.
    pub balls: Vec<f64>,
    /// Each race: its groove, and its land when the cage rides on it.
    pub inner_race: f64,
    pub outer_race: f64,
    /// Each pocket wall (cage material).
    pub pockets: Vec<f64>,
    /// The cage's guiding surface.
    pub cage_land: f64,
}

impl Wear {
    pub fn zero(balls: usize) -> Self {
        Self {
            balls: vec![0.0; balls],
            pockets: vec![0.0; balls],
            ..Default::default()
        }
    }

    /// Numbers in the flat vector: balls, the two races, pockets, the land.
    pub fn len(balls: usize) -> usize {
        2 * balls + 3
    }

    /// Write into `y` in packing order: balls, the two races, pockets, the land. The only
    /// place that knows this order (with [`Wear::unpack`] and [`Wear::names`]).
    pub fn pack(&self, y: &mut [f64]) {
        let z = self.balls.len();
        y[..z].copy_from_slice(&self.balls);
        y[z] = self.inner_race;
        y[z + 1] = self.outer_race;
        y[z + 2..2 * z + 2].copy_from_slice(&self.pockets);
        y[2 * z + 2] = self.cage_land;
    }

    fn unpack(&mut self, y: &[f64]) {
        let z = self.balls.len();
        self.balls.copy_from_slice(&y[..z]);
        self.inner_race = y[z];
        self.outer_race = y[z + 1];
        self.pockets.copy_from_slice(&y[z + 2..2 * z + 2]);
        self.cage_land = y[2 * z + 2];
    }

    /// Every volume in packing order (for differences and averages).
    pub fn values(&self) -> Vec<f64> {
        let mut y = vec![0.0; Self::len(self.balls.len())];
        self.pack(&mut y);
        y
    }

    /// The volumes (or rates) `values` of [`Wear::values`], for `balls` balls.
    pub fn from_values(balls: usize, values: &[f64]) -> Self {
        let mut wear = Self::zero(balls);
        wear.unpack(values);
        wear
    }

    /// What each number of [`Wear::values`] is, in packing order.
    pub fn names(balls: usize) -> Vec<String> {
        let mut names: Vec<String> = (0..balls).map(|j| format!("ball {j}")).collect();
        names.push("inner race".to_string());
        names.push("outer race".to_string());
        names.extend((0..balls).map(|j| format!("pocket {j}")));
        names.push("cage land".to_string());
        names
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// s
    pub time: f64,
    pub balls: Vec<Ball>,
    pub inner_ring: InnerRing,
    pub cage: Cage,
    pub wear: Wear,
}

/// Numbers per ball in the flat vector: position 3, velocity 3, quaternion 4, angular velocity 3.
pub const BALL_LEN: usize = 13;
/// The ring: position 3, velocity 3, tilt 2, tilt rate 2.
pub const RING_LEN: usize = 10;
/// The cage: as a ball.
pub const CAGE_LEN: usize = 13;

/// Where a rigid body's (ball's or cage's) numbers lie in its `BALL_LEN` chunk.
pub mod body {
    use std::ops::Range;
    pub const POSITION: Range<usize> = 0..3;
    pub const VELOCITY: Range<usize> = 3..6;
    /// Unit quaternion `(w, i, j, k)`.
    pub const ORIENTATION: Range<usize> = 6..10;
    pub const ANGULAR_VELOCITY: Range<usize> = 10..13;
}

/// Where the inner ring's numbers lie in its `RING_LEN` chunk.
pub mod ring {
    use std::ops::Range;
    pub const POSITION: Range<usize> = 0..3;
    pub const VELOCITY: Range<usize> = 3..6;
    /// Tilt about +y and +z.
    pub const TILT: Range<usize> = 6..8;
    pub const TILT_RATE: Range<usize> = 8..10;
}

/// Where each element's numbers lie in the flat vector of a bearing with `balls` balls, and so
/// in its time derivative: the balls in turn, the inner ring, the cage, the worn volumes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    pub balls: usize,
}

impl Layout {
    pub fn new(balls: usize) -> Self {
        Self { balls }
    }

    pub fn ball(self, j: usize) -> Range<usize> {
        j * BALL_LEN..(j + 1) * BALL_LEN
    }

    pub fn ring(self) -> Range<usize> {
        let start = self.balls * BALL_LEN;
        start..start + RING_LEN
    }

    pub fn cage(self) -> Range<usize> {
        let start = self.ring().end;
        start..start + CAGE_LEN
    }

    /// The worn volumes, packed as [`Wear::pack`] does.
    pub fn wear(self) -> Range<usize> {
        let start = self.cage().end;
        start..start + Wear::len(self.balls)
    }

    pub fn dimension(self) -> usize {
        self.wear().end
    }
}

/// How a ball's centre, its velocity and its angular velocity are written in the flat
/// vector: Cartesian `(x, y, z)`, `(x', y', z')`, `omega` in the bearing frame; or
/// cylindrical about the bearing axis, `(x, r, psi)`, `(x', r', psi')`, with `psi` the
/// azimuth from +y about +x (so `y = r cos psi`, `z = r sin psi`), and `omega` in the
/// orbit's frame `(e_x, e_r, e_theta)` at `psi`. Cylindrical is the ball's natural frame
/// (ADORE's): its orbit is `psi` at a nearly constant `r`, so the stiff approach of its
/// contacts, along `x` and `r`, is not mixed with the orbit's curvature, as it is in
/// Cartesian coordinates, where a straight step of length `v h` leaves the circle by
/// `(v h)^2 / 2r`; and its spin, nearly constant in the orbit's frame, is not turned with the
/// orbit, as its bearing-frame components are (the stiff traction's Jacobian in them turns
/// by the azimuth the ball has moved since it was formed: 0.27 rad over 8 steps, 0.4 over the
/// 12 the fast path keeps it now, which made the balls' spins set the step). The linearly
/// implicit integrator needs both (see `dynamics/integrator/rosenbrock.rs`); the explicit ones
/// keep Cartesian. The orientation is the same in both.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BallCoordinates {
    Cartesian,
    Cylindrical,
}

/// The turn by an azimuth `psi` about `e_x`, which takes the bearing frame's `e_y`, `e_z` to
/// the orbit's `e_r = (0, cos psi, sin psi)`, `e_theta = (0, -sin psi, cos psi)`: one sine
/// and cosine for every vector of a ball at `psi`.
#[derive(Debug, Clone, Copy)]
struct OrbitFrame {
    sin: f64,
    cos: f64,
}

impl OrbitFrame {
    fn at(psi: f64) -> Self {
        let (sin, cos) = psi.sin_cos();
        Self { sin, cos }
    }

    /// The components `(along e_x, e_r, e_theta)` of a bearing-frame vector.
    fn components(self, v: &Vector3<f64>) -> [f64; 3] {
        let (s, c) = (self.sin, self.cos);
        [v.x, v.y * c + v.z * s, -v.y * s + v.z * c]
    }

    /// The bearing-frame vector of components `w` along `(e_x, e_r, e_theta)`.
    fn vector(self, w: [f64; 3]) -> Vector3<f64> {
        let (s, c) = (self.sin, self.cos);
        Vector3::new(w[0], w[1] * c - w[2] * s, w[1] * s + w[2] * c)
    }
}

/// `(x, r, psi)`, `(x', r', psi')` of a centre at `p` moving at `v`, and the orbit's-frame
/// components of its angular velocity `omega` ([`BallCoordinates`]).
pub fn to_cylindrical(
    p: &Vector3<f64>,
    v: &Vector3<f64>,
    omega: &Vector3<f64>,
) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let r = p.y.hypot(p.z);
    let psi = p.z.atan2(p.y);
    let frame = OrbitFrame::at(psi);
    let [_, radial, tangential] = frame.components(v);
    (
        [p.x, r, psi],
        [v.x, radial, tangential / r],
        frame.components(omega),
    )
}

/// The centre, velocity and angular velocity of cylindrical `(x, r, psi)`, `(x', r', psi')`
/// and orbit's-frame spin `w`.
pub fn from_cylindrical(
    p: [f64; 3],
    v: [f64; 3],
    w: [f64; 3],
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let [x, r, psi] = p;
    let frame = OrbitFrame::at(psi);
    (
        frame.vector([x, r, 0.0]),
        frame.vector([v[0], v[1], r * v[2]]),
        frame.vector(w),
    )
}

/// The rates of a ball's cylindrical coordinates at `p`, moving at `v`, spinning at
/// orbit's-frame `w`, under the bearing-frame acceleration `a` and angular acceleration
/// `alpha`: `(x'', r'', psi'')` by the polar-coordinate kinematics, `x'' = a_x`, `r'' = a . e_r
/// + r psi'^2`, `psi'' = (a . e_theta - 2 r' psi') / r` (e.g. Meriam & Kraige, *Dynamics*,
/// §2/6), and `w' = R^T alpha - psi' e_x x w` by the transport theorem, `R` the turn by `psi`
/// about `e_x` (`omega = R w`, so `omega' = R w' + psi' e_x x omega`; Meriam & Kraige, §5/7).
pub fn cylindrical_rates(
    p: [f64; 3],
    v: [f64; 3],
    w: [f64; 3],
    a: &Vector3<f64>,
    alpha: &Vector3<f64>,
) -> ([f64; 3], [f64; 3]) {
    let [_, r, psi] = p;
    let frame = OrbitFrame::at(psi);
    let [ax, radial, tangential] = frame.components(a);
    let [spin_x, spin_r, spin_theta] = frame.components(alpha);
    (
        [
            ax,
            radial + r * v[2] * v[2],
            (tangential - 2.0 * v[1] * v[2]) / r,
        ],
        [spin_x, spin_r + v[2] * w[2], spin_theta - v[2] * w[1]],
    )
}

/// The components of the flat vector, balls in cylindrical coordinates, that are the balls'
/// speeds of rotation: each ball's orbital speed `psi'` and its angular velocity (3). Their
/// small differences are the slip speeds at the races, which the fast path's error norm must
/// hold them to ([`crate::dynamics::integrator_settings`]).
pub fn ball_speed_components(balls: usize) -> impl Iterator<Item = usize> {
    let layout = Layout::new(balls);
    (0..balls).flat_map(move |j| {
        let start = layout.ball(j).start;
        std::iter::once(start + body::VELOCITY.start + 2)
            .chain(body::ANGULAR_VELOCITY.map(move |k| start + k))
    })
}

/// Where each ball's angular velocity starts in the flat vector: the fast path's error norm
/// holds it as a vector (`atol + rtol |omega|` for each of its components), since a slip speed
/// takes the spin's error whole in whatever direction it lies (`(r x delta omega)`, `r` the
/// ball's radius to the contact): written component by component in the orbit's frame, the
/// small tangential component would be held to the absolute tolerance alone, 0.1 rad/s,
/// where the axial one is held to 1.9 rad/s, for no answer's sake.
pub fn ball_spin_vectors(balls: usize) -> impl Iterator<Item = usize> {
    let layout = Layout::new(balls);
    (0..balls).map(move |j| layout.ball(j).start + body::ANGULAR_VELOCITY.start)
}

/// The fast path's components whose size is an accident of the frame they are written in, held
/// to their absolute tolerance alone (`rtol = 0`): each ball's azimuth (cylindrical
/// coordinates, wrapped to (-pi, pi]: `rtol |psi|` would hold a ball at 3 rad three hundred
/// times looser than one at 0.01 rad, a thousandth of 3 rad being 63 um of its orbit against a
/// 125 um pocket play) and the cage's orientation quaternion (its components' sizes depend on
/// the axis the cage happens to have turned about, not on what the motion needs).
pub fn frame_dependent_angles(balls: usize) -> impl Iterator<Item = usize> {
    let layout = Layout::new(balls);
    (0..balls)
        .map(move |j| layout.ball(j).start + body::POSITION.start + 2)
        .chain(body::ORIENTATION.map(move |k| layout.cage().start + k))
}

/// What kind of quantity a component of the flat vector is (for its absolute tolerance).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Position,
    Velocity,
    Angle,
    AngularVelocity,
    /// Worn volume: left out of the integrator's error control (a wear rate jumps at every
    /// collision, and how well its integral is resolved must not set the step).
    WornVolume,
}

pub fn dimension(balls: usize) -> usize {
    Layout::new(balls).dimension()
}

/// The kind of every component, in packing order, the balls in Cartesian coordinates.
pub fn kinds(balls: usize) -> Vec<Kind> {
    kinds_in(BallCoordinates::Cartesian, balls)
}

/// The kind of every component, in packing order, the balls in `coordinates` (the
/// azimuth is an angle, its rate an angular velocity).
pub fn kinds_in(coordinates: BallCoordinates, balls: usize) -> Vec<Kind> {
    use Kind::*;
    let mut k = Vec::with_capacity(dimension(balls));
    for _ in 0..balls {
        match coordinates {
            BallCoordinates::Cartesian => {
                k.extend([Position; 3]);
                k.extend([Velocity; 3]);
            }
            BallCoordinates::Cylindrical => {
                k.extend([Position, Position, Angle]);
                k.extend([Velocity, Velocity, AngularVelocity]);
            }
        }
        k.extend([Angle; 4]);
        k.extend([AngularVelocity; 3]);
    }
    k.extend([Position; 3]);
    k.extend([Velocity; 3]);
    k.extend([Angle; 2]);
    k.extend([AngularVelocity; 2]);
    k.extend([Position; 3]);
    k.extend([Velocity; 3]);
    k.extend([Angle; 4]);
    k.extend([AngularVelocity; 3]);
    k.extend(std::iter::repeat_n(WornVolume, Wear::len(balls)));
    k
}

fn put3(y: &mut [f64], v: &Vector3<f64>) {
    y[..3].copy_from_slice(v.as_slice());
}

fn get3(y: &[f64]) -> Vector3<f64> {
    Vector3::new(y[0], y[1], y[2])
}

/// A rigid body's 13 numbers ([`body`]): position, velocity, quaternion (w, i, j, k), angular
/// velocity; or, in the derivative, their rates.
pub fn put_body(
    y: &mut [f64],
    position: &Vector3<f64>,
    velocity: &Vector3<f64>,
    q: &Quaternion<f64>,
    w: &Vector3<f64>,
) {
    put3(&mut y[body::POSITION], position);
    put3(&mut y[body::VELOCITY], velocity);
    y[body::ORIENTATION].copy_from_slice(&[q.w, q.i, q.j, q.k]);
    put3(&mut y[body::ANGULAR_VELOCITY], w);
}

fn get_body(y: &[f64]) -> (Vector3<f64>, Vector3<f64>, Quaternion<f64>, Vector3<f64>) {
    let q = &y[body::ORIENTATION];
    (
        get3(&y[body::POSITION]),
        get3(&y[body::VELOCITY]),
        Quaternion::new(q[0], q[1], q[2], q[3]),
        get3(&y[body::ANGULAR_VELOCITY]),
    )
}

/// The inner ring's 10 numbers ([`ring`]), or their rates in the derivative.
pub fn put_ring(
    y: &mut [f64],
    position: &Vector3<f64>,
    velocity: &Vector3<f64>,
    tilt: &[f64; 2],
    tilt_rate: &[f64; 2],
) {
    put3(&mut y[ring::POSITION], position);
    put3(&mut y[ring::VELOCITY], velocity);
    y[ring::TILT].copy_from_slice(tilt);
    y[ring::TILT_RATE].copy_from_slice(tilt_rate);
}

impl State {
    /// `balls` balls, the ring and the cage at the origin, at rest, unrotated, unworn (for
    /// observers' tests, which set what they read).
    #[cfg(test)]
    pub fn at_rest(balls: usize) -> Self {
        let body = Ball {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            orientation: Quaternion::identity(),
            angular_velocity: Vector3::zeros(),
        };
        Self {
            time: 0.0,
            balls: vec![body.clone(); balls],
            inner_ring: InnerRing {
                position: Vector3::zeros(),
                velocity: Vector3::zeros(),
                tilt: [0.0; 2],
                tilt_rate: [0.0; 2],
            },
            cage: Cage {
                position: body.position,
                velocity: body.velocity,
                orientation: body.orientation,
                angular_velocity: body.angular_velocity,
            },
            wear: Wear::zero(balls),
        }
    }

    /// Write into the flat vector `y` (of [`dimension`]), the balls in Cartesian coordinates.
    pub fn pack(&self, y: &mut [f64]) {
        self.pack_in(BallCoordinates::Cartesian, y);
    }

    /// Write into the flat vector `y`, the balls' centres (and, cylindrical, their spins) in
    /// `coordinates`.
    pub fn pack_in(&self, coordinates: BallCoordinates, y: &mut [f64]) {
        let layout = Layout::new(self.balls.len());
        for (j, b) in self.balls.iter().enumerate() {
            put_body(
                &mut y[layout.ball(j)],
                &b.position,
                &b.velocity,
                &b.orientation,
                &b.angular_velocity,
            );
            if coordinates == BallCoordinates::Cylindrical {
                let (p, v, w) = to_cylindrical(&b.position, &b.velocity, &b.angular_velocity);
                y[layout.ball(j)][body::POSITION].copy_from_slice(&p);
                y[layout.ball(j)][body::VELOCITY].copy_from_slice(&v);
                y[layout.ball(j)][body::ANGULAR_VELOCITY].copy_from_slice(&w);
            }
        }
        let r = &self.inner_ring;
        put_ring(
            &mut y[layout.ring()],
            &r.position,
            &r.velocity,
            &r.tilt,
            &r.tilt_rate,
        );
        let c = &self.cage;
        put_body(
            &mut y[layout.cage()],
            &c.position,
            &c.velocity,
            &c.orientation,
            &c.angular_velocity,
        );
        self.wear.pack(&mut y[layout.wear()]);
    }

    /// Read from the flat vector `y` into `self` (whose ball count sets the layout), the
    /// balls in Cartesian coordinates.
    pub fn unpack(&mut self, time: f64, y: &[f64]) {
        self.unpack_in(BallCoordinates::Cartesian, time, y);
    }

    /// Read from the flat vector `y`, the balls' centres (and, cylindrical, their spins) in
    /// `coordinates`.
    pub fn unpack_in(&mut self, coordinates: BallCoordinates, time: f64, y: &[f64]) {
        self.time = time;
        let layout = Layout::new(self.balls.len());
        for (j, b) in self.balls.iter_mut().enumerate() {
            let chunk = &y[layout.ball(j)];
            (b.position, b.velocity, b.orientation, b.angular_velocity) = get_body(chunk);
            if coordinates == BallCoordinates::Cylindrical {
                (b.position, b.velocity, b.angular_velocity) = from_cylindrical(
                    chunk[body::POSITION].try_into().unwrap(),
                    chunk[body::VELOCITY].try_into().unwrap(),
                    chunk[body::ANGULAR_VELOCITY].try_into().unwrap(),
                );
            }
        }
        let r = &y[layout.ring()];
        let t = &r[ring::TILT];
        let rate = &r[ring::TILT_RATE];
        self.inner_ring.position = get3(&r[ring::POSITION]);
        self.inner_ring.velocity = get3(&r[ring::VELOCITY]);
        self.inner_ring.tilt = [t[0], t[1]];
        self.inner_ring.tilt_rate = [rate[0], rate[1]];
        let c = &mut self.cage;
        (c.position, c.velocity, c.orientation, c.angular_velocity) = get_body(&y[layout.cage()]);
        self.wear.unpack(&y[layout.wear()]);
    }

    /// The start of a run: the quasi-static equilibrium at the same operating point. Each ball
    /// sits where the quasi-static solution puts it, orbiting at its orbital speed and turning
    /// at its rolling speed about its attitude axis; the ring sits at its equilibrium
    /// displacement at rest in translation; the cage sits centred and turns at the balls' mean
    /// orbital speed.
    pub fn from_quasi_static(solution: &Solution) -> Self {
        let z = solution.ball_states.len();
        let balls = solution
            .ball_states
            .iter()
            .enumerate()
            .map(|(j, s)| {
                let psi = 2.0 * std::f64::consts::PI * j as f64 / z as f64;
                let (e_r, _) = quasi_static::radial_frame(psi);
                let position = Vector3::new(s.centre[0], 0.0, 0.0) + s.centre[1] * e_r;
                let orbit = Vector3::new(s.speeds.orbital, 0.0, 0.0);
                let (sin_b, cos_b) = s.speeds.attitude.sin_cos();
                let spin = s.speeds.rotation * (cos_b * Vector3::x() - sin_b * e_r);
                Ball {
                    position,
                    velocity: orbit.cross(&position),
                    orientation: Quaternion::identity(),
                    angular_velocity: orbit + spin,
                }
            })
            .collect::<Vec<_>>();
        // The solver's bearing-frame displacement: it balanced the loads of time 0.
        let [dx, dy, dz, theta_y, theta_z] = solution.ring_displacement;
        Self {
            time: 0.0,
            balls,
            inner_ring: InnerRing {
                position: Vector3::new(dx, dy, dz),
                velocity: Vector3::zeros(),
                tilt: [theta_y, theta_z],
                tilt_rate: [0.0, 0.0],
            },
            cage: Cage {
                position: Vector3::zeros(),
                velocity: Vector3::zeros(),
                orientation: Quaternion::identity(),
                angular_velocity: Vector3::new(solution.mean_orbital_speed(), 0.0, 0.0),
            },
            wear: Wear::zero(z),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The components held to their absolute tolerance alone are angles in the fast path's
    /// coordinates: each ball's azimuth (the third of its centre's) and the cage's four
    /// quaternion components, 12 + 4 of them for 12 balls, none twice.
    #[test]
    fn frame_dependent_angles_are_the_azimuths_and_the_cage_quaternion() {
        let balls = 12;
        let kinds = kinds_in(BallCoordinates::Cylindrical, balls);
        let held: Vec<usize> = frame_dependent_angles(balls).collect();
        assert_eq!(held.len(), balls + 4);
        let mut unique = held.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), held.len());
        assert!(held.iter().all(|&c| kinds[c] == Kind::Angle));
        let layout = Layout::new(balls);
        assert!(held[balls..].iter().all(|c| layout.cage().contains(c)));
        assert!((0..balls).all(|j| layout.ball(j).contains(&held[j])));
    }

    /// Packing then unpacking returns the same state, bit for bit.
    #[test]
    fn pack_unpack_round_trips() {
        let ball = |k: f64| Ball {
            position: Vector3::new(k, 2.0 * k, 3.0 * k),
            velocity: Vector3::new(-k, 0.5, 7.0),
            orientation: Quaternion::new(0.5, 0.5, 0.5, 0.5),
            angular_velocity: Vector3::new(1e4, -2.0, k),
        };
        let state = State {
            time: 0.25,
            balls: vec![ball(1.0), ball(2.0)],
            inner_ring: InnerRing {
                position: Vector3::new(1e-6, 2e-6, 3e-6),
                velocity: Vector3::new(0.1, 0.2, 0.3),
                tilt: [1e-4, 2e-4],
                tilt_rate: [3.0, 4.0],
            },
            cage: Cage {
                position: Vector3::new(1e-5, -2e-5, 3e-6),
                velocity: Vector3::new(0.01, 0.02, -0.03),
                orientation: Quaternion::new(0.9, 0.1, 0.3, 0.2),
                angular_velocity: Vector3::new(2700.0, 1.0, -2.0),
            },
            wear: Wear {
                balls: vec![1e-15, 2e-15],
                inner_race: 3e-15,
                outer_race: 4e-15,
                pockets: vec![5e-15, 6e-15],
                cage_land: 7e-15,
            },
        };
        let mut y = vec![0.0; dimension(2)];
        state.pack(&mut y);
        let mut back = state.clone();
        back.balls
            .iter_mut()
            .for_each(|b| b.position = Vector3::zeros());
        back.unpack(0.25, &y);
        assert_eq!(back, state);
        assert_eq!(kinds(2).len(), y.len());
    }
}

#[cfg(test)]
mod cylindrical {
    use super::*;

    /// Reference: uniform circular motion, `r`, `psi'` constant: the Cartesian acceleration
    /// `-r psi'^2 e_r` gives `r'' = 0`, `psi'' = 0` (Meriam & Kraige §2/6), and the conversions
    /// round-trip a moving centre to 1e-15 relative.
    #[test]
    fn polar_kinematics_of_a_circular_orbit_and_round_trips() {
        let (r, psi, rate) = (0.0214, 2.3, 2800.0);
        let (p, v, _) = from_cylindrical([1e-4, r, psi], [0.01, 0.0, rate], [0.0; 3]);
        let e_r = Vector3::new(0.0, psi.cos(), psi.sin());
        let a = -r * rate * rate * e_r;
        let ([x2, r2, psi2], _) = cylindrical_rates(
            [1e-4, r, psi],
            [0.01, 0.0, rate],
            [0.0; 3],
            &a,
            &Vector3::zeros(),
        );
        assert_eq!(x2, 0.0);
        assert!(r2.abs() < 1e-9 * r * rate * rate, "r'' = {r2}");
        assert!(psi2.abs() < 1e-9 * rate * rate, "psi'' = {psi2}");
        let (c, w, spin) = to_cylindrical(&p, &Vector3::new(0.3, -2.0, 7.5), &Vector3::zeros());
        let (p2, v2, _) = from_cylindrical(c, w, spin);
        assert!((p2 - p).norm() < 1e-15 * p.norm());
        assert!((v2 - Vector3::new(0.3, -2.0, 7.5)).norm() < 1e-14 * 8.0);
        assert!((v.norm() - (0.01_f64.hypot(r * rate))).abs() < 1e-12);
        // A state packed and unpacked in cylindrical coordinates is the same state.
        let mut state = State::at_rest(2);
        state.balls[1].position = p;
        state.balls[1].velocity = v;
        state.balls[0].position = Vector3::new(0.0, 0.02, -0.003);
        let mut y = vec![0.0; dimension(2)];
        state.pack_in(BallCoordinates::Cylindrical, &mut y);
        let mut back = state.clone();
        back.unpack_in(BallCoordinates::Cylindrical, 0.0, &y);
        for (a, b) in back.balls.iter().zip(&state.balls) {
            assert!((a.position - b.position).norm() < 1e-17);
            assert!((a.velocity - b.velocity).norm() < 1e-12);
        }
    }

    /// Reference: the transport theorem (Meriam & Kraige, *Dynamics*, §5/7). A vector fixed in
    /// the bearing frame, seen from an orbit turning at `psi'`, has orbit's-frame rates
    /// `-psi' e_x x w`; with a bearing-frame rate added, `R^T` of it more. Checked against
    /// central differences of the orbit's-frame components (`to_cylindrical`) along `psi(t) =
    /// psi_0 + psi' t` (step 1e-7 s: truncation about 1e-8 of the rates), to 1e-6 relative; the
    /// frames round-trip to 1e-15.
    #[test]
    fn orbit_frame_rates_are_the_transport_theorem() {
        let (psi0, rate) = (2.3, 2856.0);
        let omega = |t: f64| Vector3::new(18492.0, 4100.0 - 3.0e5 * t, -2500.0 + 7.0e5 * t);
        let omega_rate = Vector3::new(0.0, -3.0e5, 7.0e5);
        let dt = 1e-7;
        let radius = 0.02;
        let centre = |t: f64| {
            let psi: f64 = psi0 + rate * t;
            Vector3::new(0.0, radius * psi.cos(), radius * psi.sin())
        };
        let seen = |t: f64| to_cylindrical(&centre(t), &Vector3::zeros(), &omega(t)).2;
        let (plus, minus) = (seen(dt), seen(-dt));
        let (_, ours) = cylindrical_rates(
            [0.0, radius, psi0],
            [0.0, 0.0, rate],
            seen(0.0),
            &Vector3::zeros(),
            &omega_rate,
        );
        for k in 0..3 {
            let theirs = (plus[k] - minus[k]) / (2.0 * dt);
            let scale = ours.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            assert!(
                (ours[k] - theirs).abs() < 1e-6 * scale,
                "component {k}: {} against {theirs}",
                ours[k]
            );
        }
        let (_, _, back) = from_cylindrical([0.0, radius, psi0], [0.0; 3], seen(0.0));
        assert!((back - omega(0.0)).norm() < 1e-15 * omega(0.0).norm());
        // A state packed in cylindrical coordinates holds a ball's spin in its orbit's frame
        // and unpacks it as it was.
        let mut state = State::at_rest(1);
        state.balls[0].position = centre(0.0);
        state.balls[0].angular_velocity = omega(0.0);
        let mut y = vec![0.0; dimension(1)];
        state.pack_in(BallCoordinates::Cylindrical, &mut y);
        let spin = &y[Layout::new(1).ball(0)][body::ANGULAR_VELOCITY];
        assert_eq!(spin, seen(0.0).as_slice());
        let mut back = state.clone();
        back.unpack_in(BallCoordinates::Cylindrical, 0.0, &y);
        assert!((back.balls[0].angular_velocity - omega(0.0)).norm() < 1e-15 * 2e4);
    }
}

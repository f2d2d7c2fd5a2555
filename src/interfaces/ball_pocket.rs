//! Ball/cage-pocket contact: the ball, a sphere, against its pocket's triangle mesh through the
//! geometry queries ([`crate::geometry::queries`]): every wall point it presses into (a worn
//! pocket can hold it on both walls), with the penetration and normal of each.
//!
//! Normal law: Hertz point contact of the ceramic ball with the composite wall, with the ideal
//! pocket's curvature (ball `2/D, 2/D`; cylindrical pocket `-2/(D + c)` across its axis and 0
//! along it; spherical pocket `-2/(D + c)` both ways). The composite's modulus (1.7 GPa against
//! the ball's 310 GPa) makes the contact soft and wide, but its penetrations stay micrometres,
//! well inside Hertz's small-strain range for a glass-fibre/polyimide matrix. Damping: a fraction
//! of the critical damping of the contact linearised at its deflection, with the ball's mass
//! ([`crate::contact::damped_hertz`], the law the ball/race contact uses too).
//! Friction: Coulomb at the scenario's coefficient against the sliding velocity at the contact
//! point, regularised ([`crate::contact::friction`]).

use super::motion::{BallMotion, Pose};
use crate::contact::damped_hertz;
use crate::contact::friction::coulomb;
use crate::contact::hertz::{Curvatures, HertzContact, HertzError};
use crate::geometry::generate::PocketFrame;
use crate::geometry::queries::{Contacts, PocketQuery, WallMemory};
use crate::scenario::PocketShape;
use nalgebra::Vector3;

#[derive(Debug, Clone, Copy)]
pub struct PocketSettings {
    /// `Q = K delta^1.5`
    pub stiffness: f64,
    /// Semi-axes of the contact ellipse at 1 N, m (`a = a_1 Q^(1/3)`): `a` across the pocket's
    /// axis (the conformal direction), `b` along it.
    pub semi_axes_at_1n: [f64; 2],
    pub damping_ratio: f64,
    pub friction_coefficient: f64,
    pub ball_mass: f64,
    pub ball_radius: f64,
}

impl PocketSettings {
    pub fn new(
        shape: PocketShape,
        ball_diameter: f64,
        clearance: f64,
        e_star: f64,
        damping_ratio: f64,
        friction_coefficient: f64,
        ball_mass: f64,
    ) -> Result<Self, HertzError> {
        let ball = 2.0 / ball_diameter;
        let pocket = -2.0 / (ball_diameter + clearance);
        let curvatures = match shape {
            PocketShape::Cylindrical => Curvatures::new(ball, ball, pocket, 0.0),
            PocketShape::Spherical => Curvatures::new(ball, ball, pocket, pocket),
        };
        // A spherical pocket is a conformal sphere-in-sphere contact: circular, Hertz's circle.
        let contact = HertzContact::new(&curvatures, e_star)?;
        Ok(Self {
            stiffness: contact.stiffness(),
            semi_axes_at_1n: [contact.semi_major_axis(1.0), contact.semi_minor_axis(1.0)],
            damping_ratio,
            friction_coefficient,
            ball_mass,
            ball_radius: 0.5 * ball_diameter,
        })
    }
}

/// What one pocket does to its ball at one instant, bearing frame.
#[derive(Debug, Clone, Copy, Default)]
pub struct PocketOutput {
    /// Sum of the normal loads of the contact points, N.
    pub load: f64,
    pub force_on_ball: Vector3<f64>,
    /// About the ball centre.
    pub moment_on_ball: Vector3<f64>,
    pub force_on_cage: Vector3<f64>,
    /// About the cage centre.
    pub moment_on_cage: Vector3<f64>,
    pub friction_power: f64,
    /// `sum Q |v|`, N m/s: the Archard product.
    pub pressure_slip_integral: f64,
    /// Contact points (0, 1 or 2).
    pub points: u8,
    /// Each point, pocket frame: where on the wall, the wall triangle, its load (N).
    pub spots: [Spot; 2],
}

/// One contact point on a pocket wall, pocket frame.
#[derive(Debug, Clone, Copy, Default)]
pub struct Spot {
    pub point: [f64; 3],
    /// Unit, from the ball centre towards the wall.
    pub normal: [f64; 3],
    pub triangle: u32,
    pub load: f64,
}

/// The contact of `ball` with the pocket whose frame in the cage is `frame`, its surface
/// `query`, the cage at `cage`.
pub fn contact(
    ball: &BallMotion,
    cage: &Pose,
    frame: &PocketFrame,
    query: &PocketQuery,
    settings: &PocketSettings,
) -> PocketOutput {
    contact_with(ball, cage, frame, settings, |centre, radius| {
        query.contacts(centre, radius)
    })
}

/// As [`contact`], for the same ball again: `memory` lets the query skip the search while the
/// ball cannot have reached a wall since the last call ([`WallMemory`]); the same result.
pub fn contact_remembering(
    ball: &BallMotion,
    cage: &Pose,
    frame: &PocketFrame,
    query: &PocketQuery,
    memory: &mut WallMemory,
    settings: &PocketSettings,
) -> PocketOutput {
    contact_with(ball, cage, frame, settings, |centre, radius| {
        query.contacts_remembering(memory, centre, radius)
    })
}

/// The contact, its wall points found by `find(centre in the pocket frame, ball radius)`.
fn contact_with(
    ball: &BallMotion,
    cage: &Pose,
    frame: &PocketFrame,
    settings: &PocketSettings,
    find: impl FnOnce([f64; 3], f64) -> Contacts,
) -> PocketOutput {
    let in_cage = cage.rotation.transpose() * (ball.position - cage.centre);
    let in_pocket = frame.to_pocket([in_cage.x, in_cage.y, in_cage.z]);
    let mut out = PocketOutput::default();
    for c in find(in_pocket, settings.ball_radius).as_slice() {
        let n = cage.rotation * Vector3::from(frame.vector_to_cage(c.normal));
        let wall = cage.rotation * Vector3::from(frame.to_cage(c.point));
        let point = cage.centre + wall;
        let arm_ball = point - ball.position;
        let v_ball = ball.velocity + ball.angular_velocity.cross(&arm_ball);
        let v_cage = cage.velocity + cage.angular_velocity.cross(&wall);
        let v_rel = v_ball - v_cage;
        // The approach grows at the ball's speed along n relative to the wall point.
        // The depth's gradient scales the law's load so that the force is the gradient of the
        // contact's energy (`SurfaceContact::depth_gradient`).
        let load = c.depth_gradient
            * damped_hertz::normal_load(
                settings.stiffness,
                c.penetration,
                v_rel.dot(&n),
                settings.damping_ratio,
                settings.ball_mass,
            );
        if load <= 0.0 {
            continue;
        }
        let slip = v_rel - v_rel.dot(&n) * n;
        let slip_speed = slip.norm();
        let friction = coulomb(settings.friction_coefficient, load, &slip);
        let force = -load * n + friction;
        out.load += load;
        out.force_on_ball += force;
        out.moment_on_ball += arm_ball.cross(&friction);
        out.force_on_cage -= force;
        out.moment_on_cage -= wall.cross(&force);
        out.friction_power += -friction.dot(&slip);
        out.pressure_slip_integral += load * slip_speed;
        out.spots[out.points as usize] = Spot {
            point: c.point,
            normal: c.normal,
            triangle: c.triangle,
            load,
        };
        out.points += 1;
    }
    out
}

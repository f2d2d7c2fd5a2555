//! How the bodies in contact sit and move, bearing frame (m, m/s, rad/s): what the contact
//! interfaces read of the state. The dynamics and the tests build them; the interfaces only
//! read them.

use nalgebra::{Matrix3, Vector3};

/// A ball's centre and motion, bearing frame.
#[derive(Debug, Clone, Copy)]
pub struct BallMotion {
    /// Centre, m.
    pub position: Vector3<f64>,
    /// Velocity of the centre, m/s.
    pub velocity: Vector3<f64>,
    /// rad/s.
    pub angular_velocity: Vector3<f64>,
}

/// A race's pose and motion, bearing frame.
#[derive(Debug, Clone, Copy)]
pub struct RaceMotion {
    /// Ring centre, m.
    pub centre: Vector3<f64>,
    /// Rotation from the ring frame to the bearing frame, without the spin about the ring's
    /// axis (the groove is axisymmetric, so its geometry does not depend on the spin angle).
    pub tilt: Matrix3<f64>,
    /// Velocity of the ring centre, m/s.
    pub velocity: Vector3<f64>,
    /// rad/s, the spin included.
    pub angular_velocity: Vector3<f64>,
}

/// A body's pose and motion with its whole rotation (the cage, whose pockets and guiding
/// surface are not axisymmetric, and the race the cage is guided on), bearing frame.
#[derive(Debug, Clone, Copy)]
pub struct Pose {
    /// Body centre, m.
    pub centre: Vector3<f64>,
    /// Body frame to bearing frame.
    pub rotation: Matrix3<f64>,
    /// Velocity of the centre, m/s.
    pub velocity: Vector3<f64>,
    /// rad/s.
    pub angular_velocity: Vector3<f64>,
}

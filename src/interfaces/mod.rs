//! One module per contact interface: contact geometry -> contact law -> forces, moments,
//! heat and wear.
//!
//! | module | what it holds |
//! |---|---|
//! | [`motion`] | the kinematics the interfaces read: [`motion::BallMotion`], [`motion::RaceMotion`], [`motion::Pose`] |
//! | [`ball_race`] | ball/groove contact: the groove, its Hertz table, the traction integral over the ellipse |
//! | [`ball_pocket`] | ball/pocket contact on the pocket mesh: damped Hertz and Coulomb friction at each wall point |
//! | [`cage_land`] | cage/land contact on the guiding-surface mesh: the Winkler pressure and Coulomb friction face by face |
//!
//! The laws are in [`crate::contact`], the mesh searches in [`crate::geometry`].

pub mod ball_pocket;
pub mod ball_race;
pub mod cage_land;
pub mod motion;

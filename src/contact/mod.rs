//! Contact laws: pure functions of contact geometry and material, tested against references:
//! Hertz point contact and its damped normal law, the elastic-foundation (Winkler) law of the
//! conformal land contact, ball/race traction curves, the quadrature over the contact ellipse,
//! Coulomb friction, and the wear laws.
//!
//! | module | what it holds |
//! |---|---|
//! | [`hertz`] | Hertz point contact: ellipse, semi-axes, approach, pressure, stiffness `K` |
//! | [`damped_hertz`] | the normal load `K delta^1.5` plus viscous damping, clamped at zero |
//! | [`winkler`] | the elastic-foundation pressure `k delta` plus damping, and its modulus `k` |
//! | [`traction`] | ball/race traction coefficient against sliding speed |
//! | [`quadrature`] | the integration rule over the contact ellipse |
//! | [`friction`] | regularised Coulomb friction |
//! | [`wear_law`] | Archard's and the power wear law, and each body's `K/H` |

pub mod damped_hertz;
pub mod friction;
pub mod hertz;
pub mod quadrature;
pub mod traction;
pub mod wear_law;
pub mod winkler;

//! Contact laws: pure functions of contact geometry and material, tested against references:
//! Hertz point contact, ball/race traction curves, the quadrature over the contact ellipse,
//! Coulomb friction (wear laws join them).

pub mod friction;
pub mod hertz;
pub mod quadrature;
pub mod traction;
pub mod wear_law;

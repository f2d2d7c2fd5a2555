//! # cagewear
//!
//! A wear-evolution co-simulator for high-speed rolling bearings with solid-lubricated,
//! sacrificial cages. A fast loop integrates the dynamics of balls, cage and races and
//! time-averages the wear rate at every interface; a slow loop removes the worn material from
//! the cage-pocket and guide-land meshes and runs the dynamics again on the worn geometry.
//!
//! ## Architecture
//!
//! ```text
//! scenario (TOML) --load, --set, validate--> Model (immutable) --+--> quasi_static (start, checks)
//!                                                                 +--> dynamics (fast loop) --> output sinks
//!                                                                 +--> cosim (slow loop): epochs, worn meshes fed back
//! ```
//!
//! | module | what it holds |
//! |---|---|
//! | [`scenario`] | the file format (the serde structs are the schema), `--set` overrides, validation, input errors |
//! | [`model`] | the compiled bearing: groove geometry in metres, masses, materials, the operating point |
//! | [`operating`] | operating geometry at speed: centrifugal ring and cage growth, interference fits |
//! | [`contact`] | contact laws as pure functions: Hertz, traction curves, ellipse quadrature, Coulomb friction |
//! | [`quasi_static`] | Jones-Harris equilibrium of balls and inner ring, the dynamics' starting state |
//! | [`dynamics`] | the fast loop: state, equations of motion stage by stage, integrator, run loop |
//! | [`interfaces`] | one module per contact interface: ball/race, ball/pocket, cage/land |
//! | [`geometry`] | triangle meshes of pockets and guide surfaces: generation, OBJ, validation, parry3d queries |
//! | [`wear`] | wear laws and the wear maps on the meshes |
//! | [`output`] | the sink trait the run hands samples to; summary, stability and wear-rate statistics |
//! | [`observed`] | what an observed fast-loop run found, as typed summaries (`dynamics`' `summary.json`) |
//! | [`cosim`] | the outer loop: wear epochs over the duty cycle, material removal, life, instability onset, checkpoints |
//!
//! The layout follows `DESIGN.md` with one addition: `operating/` is a module of its own, not a
//! part of `model/`, because the operating geometry depends on the speed of each duty-cycle
//! segment (and on the cage speed the dynamics find), while the Model is fixed for a run. The
//! quasi-static solver and the dynamics both take their geometry from it.
//!
//! ## Units
//!
//! SI inside the code, always: m, kg, s, N, Pa, rad. Input files may use engineering units, and
//! then the key says so (`ball_diameter_mm`, `shaft_speed_rpm`); [`model::Model::new`] is the one
//! place they are converted. Output keys carry their SI unit as a suffix (`inner_load_n`).
//!
//! ## Frames
//!
//! - **Bearing frame** (inertial): x along the bearing axis, the thrust on the inner ring acting
//!   along +x; the radial load on the inner ring along +y at time 0; z completes a right-handed
//!   set. Ring speeds are signed about +x.
//! - **Azimuth** `psi` of a ball is measured from +y about +x; ball `j` of `Z` starts at
//!   `psi_j = 2 pi j / Z`. Its radial and circumferential unit vectors are
//!   `e_r = (0, cos psi, sin psi)` and `e_theta = e_x x e_r`.
//! - **Meridian plane** of a ball: the plane through the bearing axis and the ball centre;
//!   2-vectors `(x, r)` in it are axial and radial components ([`model::geometry`]).
//! - Contact angles are positive with the inner contact on the -x side of the ball.

pub mod contact;
pub mod cosim;
pub mod dynamics;
pub mod files;
pub mod geometry;
pub mod interfaces;
pub mod model;
pub mod observed;
pub mod operating;
pub mod output;
pub mod quasi_static;
pub mod scenario;
pub mod stability;
pub mod statistics;
pub mod wear;

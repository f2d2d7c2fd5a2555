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
//! scenario (TOML) --load, --set, validate--> Model (compiled, immutable)
//!     |                                         |
//!     |        quasi_static: the starting equilibrium (and `cagewear quasi-static`)
//!     |                                         v
//!     |   dynamics: State --step--> State ...  (the fast loop; hands Samples to Sinks)
//!     |        observers: observed::summary, stability, wear::rates, wear::map, output::recorder
//!     |                                         v
//!     |   cosim: epochs over the duty cycle: fast loops -> slow step -> removal -> verdicts
//!     v                                         v
//!   cli (one file a command)  <------  output: run.mcap, run.rrd, plots (writers only)
//!     ^
//!   sweep: cases x replicates of a sweep file, each a scenario with overrides, run by the
//!          commands' code in parallel or by shard -> results tables, intervals, heat maps
//! ```
//!
//! ### Layers
//!
//! Each module names only modules of lower layers (checked by `tests/layers.rs`, which reads
//! the sources; the one exception: the scenario's validation uses the model's groove
//! geometry). Lowest first:
//!
//! | layer | module | what it holds |
//! |---|---|---|
//! | input | [`scenario`] | the file format (the serde structs are the schema), `--set` overrides, validation, input errors |
//! | laws | [`contact`] | contact laws as pure functions: Hertz (`hertz`, `damped_hertz`), the land's elastic foundation (`winkler`), traction curves, ellipse quadrature, Coulomb friction, wear laws (`wear_law`) |
//! | | [`files`], [`statistics`], [`wide_vectors`] | whole-file writes; running mean and variance; the hot kernels compiled also for AVX2, chosen at run time (the same bits) |
//! | model | [`model`] | the one compiled model: groove geometry in metres, masses and inertias, contact moduli and laws compiled for the hot path, the operating point, run options |
//! | at speed | [`operating`] | operating geometry at speed: centrifugal ring and cage growth, fits, the land clearance |
//! | geometry | [`geometry`] | cage meshes: generation, OBJ, validation, growth to speed (`at_speed`), the pocket query (`queries/`, the only code that names parry3d), the land's face search and the clearance a guide mesh measures (`land_faces`), azimuth sectors |
//! | interfaces | [`interfaces`] | one module per contact interface (`ball_race`, `ball_pocket`, `cage_land`): contact geometry -> law -> forces, moments, power, wear severity; the shared kinematics (`motion`) |
//! | start | [`quasi_static`] | Jones-Harris equilibrium of balls and inner ring, the fast loop's starting state |
//! | fast loop | [`dynamics`] | the state (`state`, with the balls' Cartesian or cylindrical coordinates, their spins then in their orbits' frames), the right-hand side stage by stage and its Jacobian blocks (`equations`), its contacts as tasks shared with a helper thread (`contact_tasks`), the integrators (`integrator/`: the explicit pairs, the linearly implicit fast path in `integrator/rosenbrock.rs`), the run loop, and what it hands its observers (`observe`) |
//! | observers | [`wear`], [`stability`] | time-averaged wear rates and their convergence (`wear::rates`), wear maps on the meshes (`wear::map`); the cage's stability metrics, regime and verdict (`stability::regime`), and its force balance in the whirl's frame with the pocket forces' and orbital speeds' patterns round the load (`stability::force_balance`) |
//! | a run | [`observed`] | a fast-loop run with every standard observer (`run_observed`), the summary statistics, the typed `summary.json` of `dynamics`, the fast path's accuracy guard against the resolved model (`accuracy_guard`) |
//! | slow loop | [`cosim`] | wear epochs over the duty cycle (segments in order, or each evaluated every epoch and their wear averaged over the cycle: `cosim/runs.rs` runs an epoch's fast loops, side by side on rayon's threads), material removal, clearances, life and each criterion's crossing (`cosim/life.rs`), instability onset, checkpoints |
//! | writers | [`output`] | `run.mcap`, `run.rrd`, PNG plots, progress bars: they only read the records |
//! | sweeps | [`sweep`] | the sweep file, cases and replicate seeds, the records of a sweep's folder, the results tables and intervals, the sweep's plots (through `output`'s writers) |
//!
//! ### The order of a step
//!
//! [`dynamics::Equations`]'s `derivative` (in `dynamics/equations.rs`) lists the stages:
//! kinematics -> ball/race contacts -> pocket contacts -> land contact -> wear rates ->
//! accelerations of balls, ring and cage, each a function that says what it reads and
//! writes; the contact stages are tasks, one a ball and the land's (`dynamics/contact_tasks.rs`),
//! which a loop that runs alone shares with a helper thread (so are the Jacobian's forward
//! differences). The integrator ([`dynamics::integrator`]) calls it; [`dynamics::run`] steps to
//! each sample time and hands the sample to the sinks, which read the contacts of the
//! derivative the next step starts from (the fast path factors the next step's `W` on the
//! evaluating thread while the helper takes its share of those contacts:
//! `OdeSystem::derivative_alongside`). An epoch of the slow loop
//! ([`cosim::run`]) reads as: fast loops (one, or one a segment of the cycle) -> clearances ->
//! slow step on their duration-weighted rates -> removal -> record -> verdicts (onset, life) ->
//! files. Fast loops run side by side record into detached sinks that the output's observer
//! takes back in the cycle's order ([`cosim::Observer::detached`]), so the files read as if
//! the segments had run one after the other.
//!
//! ### Where to change
//!
//! - **a contact law**: `contact/` (the pure function and its test against a reference); the
//!   interface that calls it is in `interfaces/`; its compiled constants in `model/mod.rs`.
//! - **a wear law**: `contact/wear_law.rs` (`Law::severity`); the scenario key in
//!   `scenario/schema.rs` (`WearLaw`).
//! - **an output channel**: `output/frames.rs` (the message types, one per channel), then the
//!   writer (`output/mcap.rs`, `output/rerun.rs`, `output/plots.rs`).
//! - **an integrator**: `dynamics/integrator/mod.rs` (`Method`, its Butcher table; the
//!   Rosenbrock-W method and its bordered block solve in `integrator/rosenbrock.rs`), selected
//!   by `integrator.method` in the scenario (`dynamics::integrator_settings`; the coordinates of
//!   the balls each method integrates in, `dynamics::ball_coordinates`). The Jacobian blocks the
//!   linearly implicit method uses are `Equations::jacobian` in `dynamics/equations.rs`, and
//!   how a kept one follows the cage's whirl `Equations::carry_jacobian` there.
//! - **a stage of the right-hand side**: `dynamics/equations.rs`; the state's packing in
//!   `dynamics/state.rs` (`Layout`, the only place that knows the offsets).
//!
//! The layout follows `DESIGN.md` with these differences: `operating/` is a module of its
//! own, not a part of `model/`, because the operating geometry depends on the speed of each
//! duty-cycle segment (and on the cage speed the dynamics find), while the Model is fixed; the
//! wear laws are contact laws (`contact/wear_law.rs`), so `wear/` holds only the fast loop's
//! wear observers and `dynamics` does not depend on it; the stability verdict has its own
//! module, `stability/`; `observed/` composes a run from the fast loop and its observers.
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
//!   along +x; y and z span the radial plane, a right-handed set. The radial load on the inner
//!   ring points at `operating.radial_load_angle_deg` from +y towards +z at time 0 (0: along
//!   +y), the tilting moment has components about +y and +z at time 0, and both turn with the
//!   shaft when the load rotates ([`model::OperatingPoint::applied_loads`]; the observers
//!   measure "ahead of the load" from its actual direction, [`model::LoadDirection`]). Ring
//!   speeds are signed about +x; either ring may turn.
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
pub mod sweep;
pub mod wear;
pub mod wide_vectors;

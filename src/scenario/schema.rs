//! The scenario file format. These structs *are* the schema: serde reads a TOML file into them
//! and rejects unknown keys. Keys that are not SI carry their unit in their name
//! (`ball_diameter_mm`, `shaft_speed_rpm`); dimensionless keys carry none.
//!
//! Sections follow the bearing's parts and interfaces, so a reader finds a value where the
//! physics uses it:
//! `[bearing]` (balls and pitch circle), `[inner_race]`, `[outer_race]`, `[cage]` (with
//! `[cage.pocket]`), `[materials.*]`, `[operating]` (speeds and loads), one section per contact
//! interface (`[ball_race]`, `[ball_pocket]`, `[cage_land]`, each with its friction or traction,
//! damping and wear law), then the numerical and run settings (`[operating_geometry]`,
//! `[quasi_static]`, `[integrator]`, `[run]`, `[output]`) and the slow loop (`[cosim]`).
//!
//! Physical validity (positive sizes, curvature factors above 0.5, parts that fit) is checked in
//! [`super::validate`], after the file has been read and the `--set` overrides applied.

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A whole scenario: one bearing, its operating point, the contact models and the run settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name, used in output file metadata.
    pub name: String,
    /// Free text: where the scenario comes from.
    #[serde(default)]
    pub description: String,
    pub bearing: Bearing,
    pub inner_race: InnerRace,
    pub outer_race: OuterRace,
    pub cage: Cage,
    pub materials: Materials,
    pub operating: Operating,
    pub ball_race: BallRace,
    pub ball_pocket: BallPocket,
    pub cage_land: CageLand,
    #[serde(default)]
    pub operating_geometry: OperatingGeometryOptions,
    #[serde(default)]
    pub quasi_static: QuasiStaticOptions,
    #[serde(default)]
    pub integrator: Integrator,
    #[serde(default)]
    pub run: Run,
    #[serde(default)]
    pub output: Output,
    #[serde(default)]
    pub cosim: Cosim,
}

/// The rolling elements and the pitch circle. The clearance is given either as the free
/// (unloaded, mounted-at-rest) contact angle, as for an angular-contact bearing, or as the
/// diametral clearance, as for a deep-groove bearing; exactly one of the two.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bearing {
    pub ball_count: u32,
    pub ball_diameter_mm: f64,
    /// Pitch diameter: the diameter of the circle of ball centres with the balls touching
    /// both grooves unloaded (the free position).
    pub pitch_diameter_mm: f64,
    /// Free contact angle, deg; sets the diametral clearance `Pd = 2 A0 (1 - cos a0)`,
    /// `A0 = (f_i + f_o - 1) D` (Harris & Kotzalas, Rolling Bearing Analysis, 5th ed.,
    /// Essential Concepts, ch. 2: free contact angle `cos a0 = 1 - Pd / (2 A0)`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_contact_angle_deg: Option<f64>,
    /// Diametral clearance `Pd = d_o - d_i - 2 D` (groove-bottom diameters), mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diametral_clearance_mm: Option<f64>,
}

/// The inner ring, mounted on the shaft. Both of its lands (shoulders) have one diameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InnerRace {
    /// Groove radius over ball diameter, `f_i = r_i / D`; above 0.5.
    pub curvature_factor: f64,
    pub bore_mm: f64,
    pub width_mm: f64,
    /// Diameter of the lands (shoulders) beside the groove; an inner-land-guided cage rides here.
    pub land_diameter_mm: f64,
    /// Diametral interference of the ring on the shaft, mm; negative is a loose fit.
    pub fit_mm: f64,
    /// Bore of a hollow shaft, mm; 0 for a solid shaft. Sets the stiffness of the fit.
    #[serde(default)]
    pub shaft_bore_mm: f64,
}

/// The outer ring, mounted in the housing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OuterRace {
    /// Groove radius over ball diameter, `f_o = r_o / D`; above 0.5.
    pub curvature_factor: f64,
    pub outside_diameter_mm: f64,
    pub width_mm: f64,
    /// Diameter of the lands beside the groove; an outer-land-guided cage rides here.
    pub land_diameter_mm: f64,
    /// Diametral interference of the ring in the housing, mm; negative is a loose fit.
    pub fit_mm: f64,
    /// Outside diameter of the housing around the ring, mm; sets the stiffness of the fit.
    pub housing_outside_diameter_mm: f64,
}

/// Which race land the cage rides on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Guidance {
    InnerLand,
    OuterLand,
}

/// The cage: a ring with one pocket per ball, centred on the pitch circle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cage {
    pub guidance: Guidance,
    pub outside_diameter_mm: f64,
    pub inside_diameter_mm: f64,
    pub width_mm: f64,
    pub pocket: Pocket,
    /// Mesh of the guiding surface (the bore for inner-land guidance), cage frame, mm;
    /// generated from the dimensions above when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub land_mesh: Option<PathBuf>,
    /// Circumferential and axial segments of the generated guiding-surface mesh.
    #[serde(default = "default_land_mesh_segments")]
    pub land_mesh_segments: [u32; 2],
}

fn default_land_mesh_segments() -> [u32; 2] {
    [360, 8]
}

/// Pocket shape: a cylinder drilled radially through the cage ring, or a sphere.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PocketShape {
    Cylindrical,
    Spherical,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pocket {
    pub shape: PocketShape,
    /// Diametral pocket clearance: pocket diameter minus ball diameter, mm.
    pub clearance_mm: f64,
    /// Mesh file (OBJ or PLY, cage pocket frame, mm) used instead of the generated shape,
    /// for a measured or worn pocket. Relative paths are relative to the scenario file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<PathBuf>,
    /// Circumferential and axial (radial, for a cylinder) segments of the generated mesh.
    #[serde(default = "default_pocket_mesh_segments")]
    pub mesh_segments: [u32; 2],
}

fn default_pocket_mesh_segments() -> [u32; 2] {
    [96, 16]
}

/// Material of one element.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    #[serde(default)]
    pub name: String,
    pub density_kg_m3: f64,
    pub elastic_modulus_pa: f64,
    pub poisson_ratio: f64,
    /// Hardness of the material where it wears, Pa (Archard's H).
    pub hardness_pa: f64,
    /// Dimensionless Archard wear coefficient K of this material in its pair.
    pub wear_coefficient: f64,
}

/// Material of a part that only deforms (shaft, housing): no wear data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticMaterial {
    #[serde(default)]
    pub name: String,
    pub density_kg_m3: f64,
    pub elastic_modulus_pa: f64,
    pub poisson_ratio: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Materials {
    pub ball: Material,
    pub inner_race: Material,
    pub outer_race: Material,
    pub cage: Material,
    /// The shaft under the inner ring; the inner race material when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shaft: Option<ElasticMaterial>,
    /// The housing around the outer ring; the outer race material when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub housing: Option<ElasticMaterial>,
}

/// The operating point of a single run. A duty cycle (`[cosim]`) varies speed and loads.
/// Frames: the bearing axis is x, the thrust acts on the inner ring along +x; the radial load
/// acts on the inner ring in the radial plane (y, z), at `radial_load_angle_deg` from +y
/// towards +z at time 0; the tilting moment's components are about +y and +z at time 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Operating {
    /// Inner ring (shaft) speed about +x, rpm.
    pub shaft_speed_rpm: f64,
    /// Outer ring speed about +x, rpm (0: fixed in the housing; either sign).
    #[serde(default)]
    pub outer_race_speed_rpm: f64,
    /// Axial load on the inner ring along +x, N.
    pub thrust_load_n: f64,
    /// Radial load on the inner ring, N, along `radial_load_angle_deg` at time 0.
    pub radial_load_n: f64,
    /// The radial load's direction at time 0: its angle from +y towards +z (about +x), deg;
    /// any finite value.
    #[serde(default)]
    pub radial_load_angle_deg: f64,
    /// True: the radial load and the tilting moment turn with the shaft (one rotating
    /// unbalance); false: both are fixed in space.
    #[serde(default)]
    pub radial_load_rotates_with_shaft: bool,
    /// Tilting moment on the inner ring about +y at time 0, N m (it turns the ring in the
    /// x-z plane).
    #[serde(default)]
    pub tilting_moment_y_n_m: f64,
    /// Tilting moment on the inner ring about +z at time 0, N m (it turns the ring in the
    /// x-y plane, the plane of a radial load at angle 0).
    #[serde(default)]
    pub tilting_moment_z_n_m: f64,
    /// Whether the inner ring may tilt. A single angular-contact bearing gives almost no
    /// resistance to tilt about its pressure centre (its contact lines meet there), so a ring
    /// left free tilts under a radial load; on a shaft held by a second bearing it is fixed.
    #[serde(default)]
    pub inner_race_tilt: Tilt,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Tilt {
    /// Tilts until the moments balance (with the applied tilting moment).
    #[default]
    Free,
    /// Held aligned; the moment the shaft must supply is reported.
    Fixed,
}

/// Ball/race traction coefficient against the sliding speed `s` at a point of the contact
/// ellipse (m/s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum TractionCurve {
    /// `mu = limit * s / slip_at_limit` up to `slip_at_limit`, then `limit`.
    LinearToLimit { limit: f64, slip_at_limit_m_s: f64 },
    /// `mu = (a + b s) exp(-c s) + d` (the analytic form of ADORE's traction models).
    Exponential {
        a: f64,
        b_s_per_m: f64,
        c_s_per_m: f64,
        d: f64,
    },
}

/// How wear volume follows load and sliding speed at an interface. Each body of the pair
/// wears with its own material's coefficient K and hardness H.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum WearLaw {
    /// Archard: `w = K Q V / H`, volume per time.
    Archard,
    /// `w = K (Q/Q_ref)^load_exponent (V/V_ref)^speed_exponent Q_ref V_ref / H`: a power law
    /// made dimensionally consistent by reference values; equals Archard at exponents 1.
    Power {
        load_exponent: f64,
        speed_exponent: f64,
        reference_load_n: f64,
        reference_speed_m_s: f64,
    },
}

/// Ball/race contacts: Hertz normal load, traction integrated over the contact ellipse.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallRace {
    pub traction: TractionCurve,
    /// Gauss points along the ellipse's major axis (per strip) for forces, moments, heat, wear.
    #[serde(default = "default_quadrature_points")]
    pub quadrature_points: u32,
    /// Points across the minor axis within each strip (Gauss-Chebyshev of the second kind).
    #[serde(default = "default_quadrature_points_minor")]
    pub quadrature_points_minor: u32,
    /// Viscous contact damping as a fraction of the critical damping of the contact
    /// linearised at its current deflection, with the ball's mass.
    pub damping_ratio: f64,
    pub wear: WearLaw,
}

fn default_quadrature_points() -> u32 {
    16
}

fn default_quadrature_points_minor() -> u32 {
    3
}

/// Ball/cage-pocket contacts: point contacts with constant (Coulomb) friction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallPocket {
    pub friction_coefficient: f64,
    /// Fraction of critical damping of the contact linearised at its deflection (ball mass).
    pub damping_ratio: f64,
    pub wear: WearLaw,
    /// The direction of a pocket contact's force on the triangulated wall.
    #[serde(default)]
    pub contact_normal: PocketContactNormal,
}

/// The direction of a ball/pocket contact's normal force on the faceted wall
/// ([`crate::geometry::queries`], "Contact normal").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PocketContactNormal {
    /// From the ball centre to the nearest wall point (the nearest facet's normal): jumps by a
    /// facet angle where the nearest facet changes. On worn pockets its answers at the default
    /// tolerances are not converged (README, "Which pocket normal").
    NearestPoint,
    /// The resultant direction of an elastic-foundation pressure over the wall the ball
    /// overlaps: continuous, the ideal surface's normal to a small fraction of a facet angle,
    /// but not conservative; on worn pockets not converged at the default tolerances either.
    Overlap,
    /// The default. The nearest point softened: depth and direction from one soft-min distance
    /// to the triangles near the nearest point (the force the gradient of one energy, so
    /// conservative), continuous across facets; on worn pockets it gives at the default
    /// tolerances what the other two give only at tolerances ten times tighter.
    #[default]
    SoftNearest,
}

/// Cage/guide-land contact: constant (Coulomb) friction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CageLand {
    pub friction_coefficient: f64,
    /// Fraction of critical damping of the contact linearised at its deflection (cage mass).
    pub damping_ratio: f64,
    pub wear: WearLaw,
}

/// Which effects set the operating geometry at speed (each switchable, all on by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OperatingGeometryOptions {
    /// Centrifugal growth of rotating rings (and the shaft under the inner ring).
    pub ring_growth: bool,
    /// Centrifugal growth of the cage at its speed.
    pub cage_growth: bool,
    /// How the cage's section carries its centrifugal hoop load
    /// ([`crate::operating`] derives both).
    pub cage_growth_model: CageGrowthModel,
    /// Interference fits on the shaft and in the housing (and their loosening at speed).
    pub fits: bool,
}

impl Default for OperatingGeometryOptions {
    fn default() -> Self {
        Self {
            ring_growth: true,
            cage_growth: true,
            cage_growth_model: CageGrowthModel::SideRails,
            fits: true,
        }
    }
}

/// The cage's centrifugal growth model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CageGrowthModel {
    /// The rotating annulus of the cage's own section, pockets ignored (a uniform ring, as
    /// ADORE models the cage).
    Annulus,
    /// The pockets cut the wall through: the two side rails carry the hoop load of the whole
    /// cage's mass (about twice the annulus's growth for the reference cage).
    SideRails,
}

/// Which race the ball's spin axis is locked to in the quasi-static model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RaceControl {
    /// No spin at the outer contact; the outer contact resists the whole gyroscopic moment.
    Outer,
    /// No spin at the inner contact; the inner contact resists the whole gyroscopic moment.
    Inner,
    /// Spin axis normal to the line of the two contacts; each resists half the moment.
    None,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QuasiStaticOptions {
    pub race_control: RaceControl,
    /// Convergence: largest force residual on any body, relative to the largest applied load
    /// (or to 1 N when no load is applied).
    pub relative_force_tolerance: f64,
    pub max_iterations: u32,
}

impl Default for QuasiStaticOptions {
    fn default() -> Self {
        Self {
            race_control: RaceControl::Outer,
            relative_force_tolerance: 1e-9,
            max_iterations: 200,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorMethod {
    /// Fehlberg 4(5), as in the reference study.
    Rkf45,
    /// Dormand-Prince 5(4): the fully resolved model, the reference the fast path is guarded
    /// against. It resolves each ball's 70-80 kHz ringing on its Hertz contacts.
    Dopri5,
    /// The fast path, the default: Rang & Angermann's Rosenbrock-W ROS34PW2 (order 3,
    /// L-stable), linearly implicit in each ball's race contacts, the inner ring and the cage's
    /// land contact, the balls in cylindrical coordinates: it damps the balls' unresolved
    /// contact vibration instead of resolving it (`src/dynamics/integrator/rosenbrock.rs`).
    /// The default because it keeps the resolved model's answers at the reference (its
    /// accuracy guard against DOPRI5: `tests/fast_path.rs`, `cargo bench --bench fast_loop`,
    /// and the reference life within 2 % over four replicates each, README "Speed of the fast
    /// loop") at a third of its time; `cagewear guard SCENARIO` checks another operating point,
    /// and says when that scenario should set `dopri5`.
    #[default]
    Ros34pw2,
}

/// The fast loop's adaptive integrator. The error of a step is measured per state component
/// against `absolute + relative * |y|`, with the absolute tolerance of the component's kind.
/// The defaults were chosen on the resolved path (DOPRI5) so that tightening all of them
/// tenfold moves no per-ball load, angle, speed or slip mean of the reference run's summary
/// (60 revolutions) by more than 1 % (`cargo bench --bench fast_loop` when DOPRI5 was the
/// default, measured: 0.53 %, an outer-race slip speed; the power loss 0.02 %); the
/// pocket-load means move more, 13 %: they are the statistics of the cage's chaotic impacts.
/// The fast path (the default method) holds each ball's speeds of rotation (its spin and its
/// orbital speed) to the same tolerances and every other component to
/// `fast_path_tolerance_factor` times them: the slip speeds at the races (traction, power, race
/// wear) are differences of about 1e-4 of the balls' surface speeds, so those speeds need the
/// tolerance, while the rest (the balls' impacts in their pockets, their approach, the cage, the
/// ring) keeps the resolved answers five times looser (its accuracy guard; README, "Speed of the
/// fast loop"). All five tenfold looser, the speeds too, fail the guard (an outer-race slip
/// speed 1.7 % off).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Integrator {
    pub method: IntegratorMethod,
    pub relative_tolerance: f64,
    pub absolute_tolerance_position_m: f64,
    pub absolute_tolerance_velocity_m_s: f64,
    pub absolute_tolerance_angle_rad: f64,
    pub absolute_tolerance_angular_velocity_rad_s: f64,
    pub min_step_s: f64,
    /// The longest step. The resolved path's error control keeps it far below (about 2.4 us
    /// at the reference operating point). On the fast path it is what resolves the balls'
    /// impacts in their pockets: those contacts are explicit, a ball rings on the soft cage's
    /// wall at about 6.5 to 9.5 kHz (its Hertz stiffness there, 1.1e6 to 2.4e6 N/m at 3 to 30
    /// N, against the ball's 0.80 g, 0.68 g with the cage's; half-periods 77 to 53 us), and at a
    /// contact's onset the embedded error estimate under-reports the step's error (the
    /// integrator's module documentation), so its error control lets the steps grow to about
    /// 25 us, three or four to an impact. Measured, eight replicates of 200 revolutions each
    /// against the resolved path's eight: steps of 25 us (the samples taken between steps,
    /// interpolated, so that nothing else cut them) moved the ball/pocket power by -6.1 %, the
    /// pocket force while touching by -11 % and the pockets' wear by -1.6 %; 13 us by -0.2,
    /// +3.7 and +0.9 %. The default, 14 us, keeps the
    /// fast path's answers from depending on the sampling: before it, the steps were cut by
    /// the samples' grid alone (two to each 26 us interval at 36 samples a revolution) and 12
    /// samples a revolution let them grow (60 steps a revolution; ball/pocket power -3.6 %);
    /// with it 12 and 36 samples take 72 and 73 steps a revolution (-0.4 and -0.9 %).
    /// With every pocket worn (the worn fixture), sixteen replicates of 200 revolutions
    /// against sixteen resolved (the eighteenth session, once the steps no longer cycled
    /// below the cap): 14 us, 76 steps a revolution, the pockets' wear +3.1 % (the resolved
    /// spread 2.3 %), the outer race's +1.5 %, the land force -1.3 %; 10 us, 108 steps, +1.3,
    /// +0.3 and -0.5 %: a worn cage's statistics wanting the resolved spread need the shorter
    /// step.
    pub max_step_s: f64,
    /// `ros34pw2` only: the tolerances (relative and absolute) of every component but the
    /// balls' speeds of rotation are this many times the values above; 1 holds every
    /// component to them alike (the fast path before). With new pockets the sample grid sets
    /// the step (two to each 26 us interval at 36 samples a revolution) at 3, 5 and 10 alike
    /// (72.8, 72.3 and 72.2 steps a revolution). With every pocket worn the impacts are harder
    /// (resolved, the peak pocket force 80 N against 30 N new, the mean while touching 10.5 N
    /// against 4.1 N) and the velocities they change, each ball's radial and axial velocity and
    /// the cage's translation, carry the error of a `W` whose cage block has gone stale while
    /// the cage bounces on its land (formed every step, factor 10 reads +0.3 %; README,
    /// "Speed of the fast loop"): sixteen replicates of 200 revolutions each against
    /// sixteen resolved (the nineteenth session), the pockets' wear +3.1 % at 10 (the resolved
    /// spread 2.3 %), +2.4 % at 7, -0.1 % at 5 and at 3; the land force -1.3, -0.9, -0.1 and
    /// 0.0 %; 76, 79, 84 and 99 steps a revolution. Holding only those velocities to 5 (the
    /// rest at 10) leaves +1.3 % at 83 steps, so the default is 5 for every component.
    pub fast_path_tolerance_factor: f64,
}

impl Default for Integrator {
    fn default() -> Self {
        Self {
            method: IntegratorMethod::default(),
            relative_tolerance: 1e-4,
            absolute_tolerance_position_m: 1e-8,
            absolute_tolerance_velocity_m_s: 1e-4,
            absolute_tolerance_angle_rad: 1e-6,
            absolute_tolerance_angular_velocity_rad_s: 1e-1,
            min_step_s: 1e-14,
            max_step_s: 1.4e-5,
            fast_path_tolerance_factor: 5.0,
        }
    }
}

/// Length of a fast-loop run (one dynamics run, or one wear epoch of the co-simulation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Run {
    /// Shaft revolutions to simulate.
    pub revolutions: f64,
    /// Start-up revolutions left out of means and wear averages.
    pub transient_revolutions: f64,
    /// Go on past `revolutions` until every time-averaged wear rate has settled, up to
    /// `max_revolutions`.
    pub until_wear_converged: bool,
    pub max_revolutions: f64,
    /// Settled: relative change of the time-averaged rate over the trailing window below this.
    pub wear_convergence_tolerance: f64,
    pub wear_convergence_window_revolutions: f64,
    /// Replicates of a sweep: each ball's start position (the quasi-static equilibrium) is
    /// moved by this distance, nm, in a direction drawn uniformly on the unit sphere from a
    /// ChaCha8 stream seeded with `ball_start_perturbation_seed`
    /// ([`crate::dynamics::perturbation`]). A few nanometres decorrelate the cage's chaotic
    /// impacts and change no mean load measurably; 0 (the default) starts from the
    /// equilibrium as solved.
    pub ball_start_perturbation_nm: f64,
    /// The seed of that perturbation (a sweep derives one per case and replicate).
    pub ball_start_perturbation_seed: u64,
}

impl Default for Run {
    fn default() -> Self {
        Self {
            revolutions: 200.0,
            transient_revolutions: 20.0,
            until_wear_converged: false,
            max_revolutions: 2000.0,
            wear_convergence_tolerance: 0.02,
            wear_convergence_window_revolutions: 50.0,
            ball_start_perturbation_nm: 0.0,
            ball_start_perturbation_seed: 0,
        }
    }
}

/// What the sinks receive and write.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Output {
    /// Time-history samples per shaft revolution (the decimation of the fast loop's output:
    /// the summary statistics and stability metrics are taken over these samples).
    pub samples_per_revolution: u32,
    /// Of those samples, every n-th is recorded in `run.mcap`, `run.rrd` and the plots (the
    /// files' decimation; it does not change any statistic).
    pub record_every_nth_sample: u32,
    pub mcap: bool,
    pub rerun: bool,
    pub plots: bool,
    /// The fast loop's time-history plots show the run's last this many shaft revolutions
    /// (where a load cycle or a collision can be seen); their legends give the mean and
    /// standard deviation over the whole run after the transient.
    pub plot_window_revolutions: f64,
}

impl Default for Output {
    fn default() -> Self {
        Self {
            samples_per_revolution: 36,
            record_every_nth_sample: 3,
            mcap: true,
            rerun: true,
            plots: true,
            plot_window_revolutions: 5.0,
        }
    }
}

/// One segment of the duty cycle: an operating point held for a time. The shaft speed and the
/// thrust and radial loads are the segment's own; the outer ring's speed, the radial load's
/// direction and the tilting moment are `[operating]`'s unless the segment gives them (the
/// load's rotation with the shaft and the ring's tilt are always `[operating]`'s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DutySegment {
    #[serde(default)]
    pub name: String,
    pub duration_h: f64,
    pub shaft_speed_rpm: f64,
    pub thrust_load_n: f64,
    pub radial_load_n: f64,
    /// Outer ring speed about +x, rpm; `[operating]`'s when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outer_race_speed_rpm: Option<f64>,
    /// The radial load's direction at time 0, deg from +y towards +z; `[operating]`'s when
    /// absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radial_load_angle_deg: Option<f64>,
    /// Tilting moment about +y and about +z at time 0, N m; each `[operating]`'s when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tilting_moment_y_n_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tilting_moment_z_n_m: Option<f64>,
}

/// When the cage's life ends: the first criterion reached. Absent criteria are not checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct LifeCriteria {
    /// Diametral pocket clearance at which the cage is worn out, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pocket_clearance_limit_mm: Option<f64>,
    /// Deepest wear allowed anywhere on a pocket or land, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_wear_depth_mm: Option<f64>,
    /// Thinnest cage wall left between a pocket and its neighbour or the cage edge, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_wall_thickness_mm: Option<f64>,
    /// Volume of solid lubricant (cage material) that may be worn away in all, mm^3.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lubricant_volume_budget_mm3: Option<f64>,
}

/// When the cage is said to change regime between epochs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InstabilityCriteria {
    /// Onset when the mean pocket collision force exceeds this multiple of its first-epoch value.
    pub collision_force_growth_factor: f64,
    /// A cage is unstable when its orbit radius wanders (std) by more than this fraction of the
    /// radial land clearance, or its whirl speed's spread over its speed exceeds it
    /// ([`crate::stability`]).
    pub orbit_radius_spread_limit: f64,
}

impl Default for InstabilityCriteria {
    fn default() -> Self {
        Self {
            collision_force_growth_factor: 3.0,
            orbit_radius_spread_limit: 0.25,
        }
    }
}

/// How the slow loop wears the cage through the duty cycle's segments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentEvaluation {
    /// Segment after segment, each for its duration: an epoch runs the segment the clock is
    /// in, and no slow step crosses a segment's end. For a few long segments.
    InOrder,
    /// The geometry changes over many cycles, not within one: every epoch runs each segment
    /// once on the current geometry (in parallel) and removes their wear averaged over the
    /// cycle, weighted by duration, with a slow step that may span many cycles. For a
    /// repeated mission (flights).
    CycleAveraged,
}

/// The slow loop: wear epochs over a duty cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Cosim {
    /// Ordered segments; empty means one segment at `[operating]` for `default_duration_h`.
    pub duty_cycle: Vec<DutySegment>,
    /// How many times the duty cycle is run (with `segments = "cycle_averaged"`: the most
    /// cycles the run may cover; it ends at the cage's life).
    pub repeat_duty_cycle: u32,
    /// How the segments are worn through ([`crate::cosim`]): one after the other, or each
    /// evaluated every epoch and their wear averaged over the cycle.
    pub segments: SegmentEvaluation,
    /// Duration of the implied segment when `duty_cycle` is empty, h.
    pub default_duration_h: f64,
    /// No vertex may wear deeper in one epoch than this fraction of the current pocket
    /// (or land) clearance: the bound on the hottest spot.
    pub max_depth_fraction_of_clearance: f64,
    /// No life criterion's quantity (the pocket clearance, the deepest wear, the worn volume,
    /// the thinnest wall) may advance in one epoch by more than this fraction of the way from
    /// its value as made to its limit: the step rule on what the life is read from.
    pub max_criterion_fraction_per_step: f64,
    pub max_epochs: u32,
    pub life: LifeCriteria,
    pub instability: InstabilityCriteria,
}

impl Default for Cosim {
    fn default() -> Self {
        Self {
            duty_cycle: Vec::new(),
            repeat_duty_cycle: 1,
            segments: SegmentEvaluation::InOrder,
            default_duration_h: 100.0,
            max_depth_fraction_of_clearance: 0.1,
            max_criterion_fraction_per_step: 0.025,
            max_epochs: 100,
            life: LifeCriteria::default(),
            instability: InstabilityCriteria::default(),
        }
    }
}

//! Cage/guide-land contact: the cage's guiding surface (its bore for an inner-land-guided cage,
//! its rim for an outer-land-guided one), a triangle mesh in the cage frame, against the race
//! land, a cylinder about the race's axis. Eccentricity and tilt of both are taken as they are:
//! each mesh face is placed in the race frame and its penetration into the land measured
//! there, so the contact can run along an arc and across the width.
//!
//! Normal law: the two surfaces are conformal (radii within 0.1 %), so Hertz's assumption of a
//! small contact on large bodies fails; the cage's composite wall is modelled as an elastic
//! foundation (Winkler) of its wall thickness `h`, pressed against the rigid steel land:
//! `p = k delta` at each face, with damping at a fraction of the critical damping of the whole
//! contact, with the cage mass ([`crate::contact::winkler`]: the law, its modulus and its
//! source). Friction: Coulomb, `mu p` against the local sliding velocity, regularised
//! ([`crate::contact::friction`]).

use super::motion::Pose;
use crate::contact::friction::coulomb;
use crate::contact::winkler;
use crate::geometry::land_faces::GuideFaces;
use nalgebra::Vector3;

/// The race land: a cylinder about the race's axis, on two axial stretches beside the groove.
#[derive(Debug, Clone, Copy)]
pub struct Land {
    /// Radius at speed, m.
    pub radius: f64,
    /// Axial stretches `[x0, x1]` in the race frame where the land is, m.
    pub stretches: [[f64; 2]; 2],
    /// True for an inner race land (inside the cage bore), false for an outer race land.
    pub inner: bool,
}

#[derive(Debug, Clone, Copy)]
pub struct LandSettings {
    /// Winkler foundation modulus of the cage wall, Pa/m
    /// ([`crate::contact::winkler::foundation_modulus`]).
    pub foundation_modulus: f64,
    pub friction_coefficient: f64,
    pub damping_ratio: f64,
    pub cage_mass: f64,
}

impl LandSettings {
    /// The damping pressure of a contact over the touching `area` (m^2, positive), Pa s/m
    /// ([`winkler::damping_per_area`]).
    fn damping_per_area(&self, area: f64) -> f64 {
        winkler::damping_per_area(
            self.foundation_modulus,
            area,
            self.damping_ratio,
            self.cage_mass,
        )
    }
}

/// What the land contact does at one instant, bearing frame.
#[derive(Debug, Clone, Copy, Default)]
pub struct LandOutput {
    /// Sum of the normal pressure forces' magnitudes, N.
    pub load: f64,
    pub force_on_cage: Vector3<f64>,
    /// About the cage centre.
    pub moment_on_cage: Vector3<f64>,
    pub force_on_race: Vector3<f64>,
    /// About the race centre.
    pub moment_on_race: Vector3<f64>,
    /// Friction power, W.
    pub friction_power: f64,
    /// `int p |v| dA`, N m/s: the Archard integral.
    pub pressure_slip_integral: f64,
    /// Touching area, m^2, and the deepest penetration, m.
    pub area: f64,
    pub max_penetration: f64,
}

/// The land contact of a cage at `cage` guided on `land` of a race at `race`.
pub fn contact(
    cage: &Pose,
    race: &Pose,
    faces: &GuideFaces,
    land: &Land,
    settings: &LandSettings,
) -> LandOutput {
    contact_by_face(cage, race, faces, land, settings, |_, _, _| {})
}

/// As [`contact`], handing every touching face to `on_face(face, pressure (Pa), sliding speed
/// (m/s))` (for wear maps). Compiled wide where the processor allows
/// ([`crate::wide_vectors`]).
pub fn contact_by_face(
    cage: &Pose,
    race: &Pose,
    faces: &GuideFaces,
    land: &Land,
    settings: &LandSettings,
    on_face: impl FnMut(usize, f64, f64),
) -> LandOutput {
    TOUCHING.with_borrow_mut(|touching| {
        crate::wide_vectors::wide_vectors!(contact_kernel(
            cage: &Pose,
            race: &Pose,
            faces: &GuideFaces,
            land: &Land,
            settings: &LandSettings,
            touching: &mut Vec<Touching>,
            on_face: impl FnMut(usize, f64, f64),
        ) -> LandOutput)
    })
}

/// [`contact_by_face`]'s computation, `touching` its scratch.
#[inline(always)]
fn contact_kernel(
    cage: &Pose,
    race: &Pose,
    faces: &GuideFaces,
    land: &Land,
    settings: &LandSettings,
    touching: &mut Vec<Touching>,
    on_face: impl FnMut(usize, f64, f64),
) -> LandOutput {
    // Broad phase: how far off the race axis the cage's guiding surface can reach, at its two
    // ends, in the race frame.
    let to_race = race.rotation.transpose();
    let cage_axis = to_race * (cage.rotation * Vector3::x());
    let cage_centre = to_race * (cage.centre - race.centre);
    let half_width = faces.half_width;
    let offset_at = |s: f64| {
        let p = cage_centre + s * cage_axis;
        p.y.hypot(p.z)
    };
    let eccentricity = offset_at(half_width)
        .max(offset_at(-half_width))
        .max(offset_at(0.0));
    let reach_ok = if land.inner {
        faces.radius_range[0] - eccentricity < land.radius
    } else {
        faces.radius_range[1] + eccentricity > land.radius
    };
    if !reach_ok || faces.is_empty() {
        return LandOutput::default();
    }
    // Only sectors near the line of centres can touch. A bore point at cage azimuth phi sits
    // `R_c + e cos(phi - phi_e)` from the race axis (phi_e the direction of the cage centre's
    // offset): an inner land reaches it where `cos(phi - phi_e - pi) > (R_c - R_l) / e`, on the
    // side away from the offset; an outer land, symmetrically, on the side of the offset.
    let direction = cage.rotation.transpose()
        * (race.rotation * Vector3::new(0.0, cage_centre.y, cage_centre.z));
    let gap = if land.inner {
        faces.radius_range[0] - land.radius
    } else {
        land.radius - faces.radius_range[1]
    };
    let cos_limit = if eccentricity > 0.0 {
        (gap / eccentricity).clamp(-1.0, 1.0)
    } else {
        -1.0
    };
    let candidates = faces.near(&direction, land.inner, cos_limit.acos());

    // Cage frame to race frame: p_race = to_race_from_cage c + offset.
    let to_race_from_cage = to_race * cage.rotation;
    let offset = to_race * (cage.centre - race.centre);
    // The touching faces first: their area sets the damping.
    touching.clear();
    let mut area = 0.0;
    let mut max_penetration: f64 = 0.0;
    for run in candidates {
        for &i in run {
            let i = i as usize;
            let p = to_race_from_cage * faces.centroids[i] + offset;
            if !land
                .stretches
                .iter()
                .any(|[x0, x1]| p.x >= *x0 && p.x <= *x1)
            {
                continue;
            }
            let face = Touching::at(i, p, land);
            if face.penetration > 0.0 {
                area += faces.areas[i];
                max_penetration = max_penetration.max(face.penetration);
                touching.push(face);
            }
        }
    }
    if area <= 0.0 {
        return LandOutput::default();
    }
    let mut out = forces(
        cage,
        race,
        faces,
        land,
        settings,
        touching,
        settings.damping_per_area(area),
        on_face,
    );
    out.area = area;
    out.max_penetration = max_penetration;
    out
}

/// The contact's forces and moments, friction power and Archard integral over the faces
/// `touching` with the damping pressure `damping_per_area` (Pa s/m), handing each to
/// `on_face` ([`contact_by_face`]); its area and deepest penetration are the caller's.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn forces(
    cage: &Pose,
    race: &Pose,
    faces: &GuideFaces,
    land: &Land,
    settings: &LandSettings,
    touching: &[Touching],
    damping_per_area: f64,
    mut on_face: impl FnMut(usize, f64, f64),
) -> LandOutput {
    let to_race = race.rotation.transpose();
    let offset = to_race * (cage.centre - race.centre);
    // Forces in the race frame (one rotation per vector for the whole contact, none per
    // face), turned into the bearing frame at the end.
    // The sliding velocity is affine in the point: `v(p) = v0 + w x p`, with the cage's and
    // the race's motion folded into `v0` and `w` once for the whole contact.
    let cage_centre_r = offset;
    let cage_spin_r = to_race * cage.angular_velocity;
    let race_spin_r = to_race * race.angular_velocity;
    let w = cage_spin_r - race_spin_r;
    let v0 = to_race * cage.velocity - cage_spin_r.cross(&cage_centre_r) - to_race * race.velocity;
    // Moments from `sum p x f`: about the race centre `-sum p x f`, about the cage centre
    // `sum (p - c) x f = sum p x f - c x sum f`.
    let (mut force, mut moment_at_race_centre) = (Vector3::zeros(), Vector3::zeros());
    let mut out = LandOutput::default();
    for t in touching.iter() {
        let (i, p, rho) = (t.face, t.point, t.rho);
        let face_area = faces.areas[i];
        // Outward from the race axis through the point.
        let radial = Vector3::new(0.0, p.y / rho, p.z / rho);
        let normal_on_cage = if land.inner { radial } else { -radial };
        let v_rel = v0 + w.cross(&p);
        let normal_speed = v_rel.dot(&normal_on_cage);
        let pressure = winkler::pressure(
            settings.foundation_modulus,
            t.penetration,
            damping_per_area,
            normal_speed,
        );
        let normal_force = pressure * face_area;
        let slip = v_rel - normal_speed * normal_on_cage;
        let slip_speed = slip.norm();
        let friction = coulomb(settings.friction_coefficient, normal_force, &slip);
        let f = normal_force * normal_on_cage + friction;
        out.load += normal_force;
        force += f;
        moment_at_race_centre += p.cross(&f);
        out.friction_power += -friction.dot(&slip);
        out.pressure_slip_integral += normal_force * slip_speed;
        on_face(i, pressure, slip_speed);
    }
    let moment_cage = moment_at_race_centre - cage_centre_r.cross(&force);
    let moment_race = -moment_at_race_centre;
    out.force_on_cage = race.rotation * force;
    out.force_on_race = -out.force_on_cage;
    out.moment_on_cage = race.rotation * moment_cage;
    out.moment_on_race = race.rotation * moment_race;
    out
}

/// The faces touching the land at one pose of the cage, and the damping pressure their area
/// gives ([`held_contact`]): the contact as it stands, for its derivatives.
#[derive(Debug, Clone, Default)]
pub struct HeldContact {
    faces: Vec<usize>,
    damping_per_area: f64,
}

/// The faces touching the land with the cage at `cage` ([`contact_by_face`]'s), and their
/// damping pressure.
pub fn held_contact(
    cage: &Pose,
    race: &Pose,
    faces: &GuideFaces,
    land: &Land,
    settings: &LandSettings,
) -> HeldContact {
    TOUCHING.with_borrow_mut(|touching| {
        let out = contact_kernel(cage, race, faces, land, settings, touching, |_, _, _| {});
        // (The kernel leaves `touching` as it was when its broad phase finds no contact.)
        if out.area <= 0.0 {
            return HeldContact::default();
        }
        HeldContact {
            faces: touching.iter().map(|t| t.face).collect(),
            damping_per_area: settings.damping_per_area(out.area),
        }
    })
}

/// The contact over the faces of `held` alone, with its damping pressure, the cage at `cage`
/// (each face's pressure `max(k delta - c_A v_n, 0)` at its penetration there, which may be
/// negative): the contact law within the set of touching faces it had, continuous in the
/// cage's pose and speed. [`contact_by_face`]'s is not: a face that starts touching adds its
/// damping pressure `c_A |v_n|` at once and changes every other face's `c_A` (through the
/// area), so a derivative by differences across that onset reads a stiffness of the jump
/// over the difference step (measured, 0.1 nm: 2e11 1/s^2 on a cage at 2.9 N against 4e9 at
/// 144 N). The same as [`contact_by_face`]'s at the pose `held` was found at (the same faces,
/// forces and moments), but for the area and deepest penetration, which it leaves at zero.
pub fn contact_held(
    cage: &Pose,
    race: &Pose,
    faces: &GuideFaces,
    land: &Land,
    settings: &LandSettings,
    held: &HeldContact,
) -> LandOutput {
    TOUCHING.with_borrow_mut(|touching| {
        touching.clear();
        let to_race = race.rotation.transpose();
        let to_race_from_cage = to_race * cage.rotation;
        let offset = to_race * (cage.centre - race.centre);
        for &face in &held.faces {
            let point = to_race_from_cage * faces.centroids[face] + offset;
            touching.push(Touching::at(face, point, land));
        }
        forces(
            cage,
            race,
            faces,
            land,
            settings,
            touching,
            held.damping_per_area,
            |_, _, _| {},
        )
    })
}

/// The penetration into the land of a cage point `rho` from the race axis, m (positive:
/// touching).
fn penetration(land: &Land, rho: f64) -> f64 {
    if land.inner {
        land.radius - rho
    } else {
        rho - land.radius
    }
}

/// A face of the contact: its index, penetration (m; not positive for a face of a
/// [`HeldContact`] the cage has left), centroid in the race frame and distance from the race
/// axis (m), kept from the search for the forces.
struct Touching {
    face: usize,
    penetration: f64,
    point: Vector3<f64>,
    rho: f64,
}

impl Touching {
    /// Face `face` with its centroid at `point` in the race frame.
    #[inline(always)]
    fn at(face: usize, point: Vector3<f64>, land: &Land) -> Self {
        let rho = (point.y * point.y + point.z * point.z).sqrt();
        Self {
            face,
            penetration: penetration(land, rho),
            point,
            rho,
        }
    }
}

thread_local! {
    /// The touching faces of the contact being evaluated, per thread (the contact tasks run on
    /// two): reused, so no allocation once grown to the arc's few hundred faces.
    static TOUCHING: std::cell::RefCell<Vec<Touching>> = const { std::cell::RefCell::new(Vec::new()) };
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    /// A plain cylinder of `radius`, x in [-w/2, w/2], n around, m along, normals inward.
    fn bore(radius: f64, width: f64, n: usize, m: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let mut vertices = Vec::new();
        for k in 0..=m {
            let x = -0.5 * width + width * k as f64 / m as f64;
            for i in 0..n {
                let phi = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                vertices.push([x, radius * phi.cos(), radius * phi.sin()]);
            }
        }
        let mut triangles = Vec::new();
        for k in 0..m {
            for i in 0..n {
                let (a, b) = ((k * n + i) as u32, (k * n + (i + 1) % n) as u32);
                let (c, d) = (a + n as u32, b + n as u32);
                triangles.push([a, c, b]);
                triangles.push([b, c, d]);
            }
        }
        (vertices, triangles)
    }

    /// An inner land of `radius` over the bore's whole width, a foundation of 1e12 Pa/m under
    /// a 10 g cage, with friction coefficient `mu` and damping ratio `damping`.
    fn inner_land(radius: f64, mu: f64, damping: f64) -> (Land, LandSettings) {
        let land = Land {
            radius,
            stretches: [[-1.0, 1.0], [2.0, 3.0]],
            inner: true,
        };
        let settings = LandSettings {
            foundation_modulus: 1e12,
            friction_coefficient: mu,
            damping_ratio: damping,
            cage_mass: 1e-2,
        };
        (land, settings)
    }

    /// Eccentric cylinders: a cage bore of radius `R` offset by `e` from a land of radius
    /// `R_l = R - g` (g < e), no tilt, land over the full width `L`. The bore dips into the land
    /// where `delta(phi) = e cos(phi) - g > 0`, `|phi| < phi0 = acos(g/e)` (phi from the side
    /// opposite the offset), so with the Winkler pressure `k delta` the net force is
    /// `F = k L R int (e cos phi - g) cos phi dphi = k L R [e (phi0 + sin phi0 cos phi0) - 2 g sin phi0]`,
    /// against the offset (it pushes the cage back), and the touching area `2 phi0 R L`. The faceted mesh (face centroids
    /// sit `R (1 - cos(pi/n))`-ish inside the circle, and the arc ends are resolved to a face)
    /// agrees within 1 % at n = 2880.
    #[test]
    fn eccentric_cylinders_match_the_closed_form() {
        let (radius, width, gap, offset) = (20e-3, 4e-3, 50e-6, 80e-6);
        let (vertices, triangles) = bore(radius, width, 2880, 4);
        let faces = GuideFaces::new(&vertices, &triangles, 720, |_| true);
        // The faces' centroids sit at R cos(pi/n) (the chord midpoints' radius, less a bit for
        // the triangle centroid); take that as the bore radius of the closed form.
        let r_faces = faces.radius_range[0];
        let k = 1e12;
        let (land, settings) = inner_land(r_faces - gap, 0.0, 0.0);
        let still = |centre: Vector3<f64>| Pose {
            centre,
            rotation: Matrix3::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        };
        let direction = Vector3::new(0.0, 0.6, 0.8);
        let out = contact(
            &still(offset * direction),
            &still(Vector3::zeros()),
            &faces,
            &land,
            &settings,
        );
        let phi0 = (gap / offset).acos();
        let expected = k
            * width
            * r_faces
            * (offset * (phi0 + phi0.sin() * phi0.cos()) - 2.0 * gap * phi0.sin());
        let along = -out.force_on_cage.dot(&direction);
        assert!(
            (along - expected).abs() < 0.01 * expected,
            "force {along} vs {expected}"
        );
        assert!(
            (out.force_on_cage + along * direction).norm() < 1e-3 * expected,
            "force off the line of centres"
        );
        let area = 2.0 * phi0 * r_faces * width;
        assert!(
            (out.area - area).abs() < 0.01 * area,
            "area {} vs {area}",
            out.area
        );
        assert!((out.max_penetration - (offset - gap)).abs() < 0.01 * (offset - gap));
        // The land feels the opposite force; a centred cage touches nothing.
        assert!((out.force_on_race + out.force_on_cage).norm() < 1e-9 * expected);
        let none = contact(
            &still(Vector3::zeros()),
            &still(Vector3::zeros()),
            &faces,
            &land,
            &settings,
        );
        assert_eq!(none.load, 0.0);
    }

    /// The land contact compiled for AVX2 (where this processor has it) and for the baseline
    /// gives the same bits (`crate::wide_vectors`): 200 random eccentric, tilted, sliding and
    /// spinning cages on a damped, rubbing land; every output's bits and every face's pressure
    /// and sliding speed compared.
    #[test]
    fn wide_and_baseline_contacts_are_the_same_bits() {
        let (vertices, triangles) = bore(20e-3, 4e-3, 720, 4);
        let faces = GuideFaces::new(&vertices, &triangles, 180, |_| true);
        let (land, settings) = inner_land(faces.radius_range[0] - 50e-6, 0.2, 0.1);
        let mut uniform = {
            let mut values = crate::statistics::uniform_values(5);
            move || values() - 0.5
        };
        let race = Pose {
            centre: Vector3::zeros(),
            rotation: Matrix3::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::new(3000.0, 0.0, 0.0),
        };
        let mut touching = 0;
        for _ in 0..200 {
            let phi = 6.3 * uniform();
            let (tilt_y, tilt_z) = (2e-3 * uniform(), 2e-3 * uniform());
            let cage = Pose {
                centre: Vector3::new(1e-4 * uniform(), 80e-6 * phi.cos(), 80e-6 * phi.sin()),
                rotation: *nalgebra::Rotation3::from_euler_angles(0.0, tilt_y, tilt_z).matrix(),
                velocity: Vector3::new(0.01 * uniform(), 0.1 * uniform(), 0.1 * uniform()),
                angular_velocity: Vector3::new(1500.0 + 100.0 * uniform(), uniform(), uniform()),
            };
            let run = || {
                let mut seen = Vec::new();
                let out = contact_by_face(&cage, &race, &faces, &land, &settings, |i, p, v| {
                    seen.push((i, p, v))
                });
                (out.load, format!("{out:?} {seen:?}"))
            };
            let ((load, wide), (_, baseline)) = crate::wide_vectors::wide_and_baseline(run);
            // Debug prints each f64 in its shortest round-trip form: equal strings, equal bits
            // (a NaN's payload aside).
            assert_eq!(wide, baseline);
            touching += usize::from(load > 0.0);
        }
        assert!(touching > 100, "only {touching} of 200 cages touch");
    }

    /// The held contact ([`contact_held`]) is the contact's at the pose it was found (the same
    /// bits of force, moment, load and power), and smooth where the contact jumps: the
    /// eccentric cylinders of [`eccentric_cylinders_match_the_closed_form`], the cage
    /// approaching a damped land (zeta 0.2) at 0.05 m/s (a cage's speed at its land impacts).
    /// - At 80 um, its derivative by 0.1 nm is the law's: `dF/de = k L R (phi0 + sin phi0 cos
    ///   phi0)` (that test's `F` differentiated in `e`; the integrand vanishes at `phi0`),
    ///   within 2 % (the faceting's 1 %, the damping's turn with the faces' normals).
    /// - At the contact's onset (found by bisection on the touching area), the contact steps
    ///   from nothing to the damping force of the faces that touch, `2 zeta sqrt(k A m) v`
    ///   (`winkler`: critical damping of the area `A` they add), within 1 % (their `k delta`,
    ///   below 1e-3 of it 0.05 nm past the onset): over a 0.1 nm difference step, a stiffness of
    ///   about 1e10 N/m where the held contact of the faces touching before (none) reads 0.
    /// - At the next face's onset above 80 um, the held contact's derivative (over the faces
    ///   touching before it) is the closed form's, within 2 %. (The contact's own difference
    ///   there reads only 0.3 % more: on a wide contact the damping the entering faces add and
    ///   the fall of every other face's `c_A` with the larger area nearly cancel. The jump
    ///   matters at a light contact, as at the onset above.)
    #[test]
    fn the_held_contact_is_the_contact_and_smooth_across_an_onset() {
        let (radius, width, gap) = (20e-3, 4e-3, 50e-6);
        let (vertices, triangles) = bore(radius, width, 2880, 4);
        let faces = GuideFaces::new(&vertices, &triangles, 720, |_| true);
        let r_faces = faces.radius_range[0];
        let (k, zeta, speed) = (1e12, 0.2, 0.05);
        let (land, settings) = inner_land(r_faces - gap, 0.0, zeta);
        let direction = Vector3::new(0.0, 0.6, 0.8);
        let cage_at = |offset: f64| Pose {
            centre: offset * direction,
            rotation: Matrix3::identity(),
            velocity: speed * direction,
            angular_velocity: Vector3::zeros(),
        };
        let race = Pose {
            centre: Vector3::zeros(),
            rotation: Matrix3::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        };
        let at = |offset: f64| contact(&cage_at(offset), &race, &faces, &land, &settings);
        let held_at = |found: f64, offset: f64| {
            let held = held_contact(&cage_at(found), &race, &faces, &land, &settings);
            contact_held(&cage_at(offset), &race, &faces, &land, &settings, &held)
        };
        let along = |o: &LandOutput| -o.force_on_cage.dot(&direction);
        let step = 1e-10;

        let offset = 80e-6;
        let (found, same) = (at(offset), held_at(offset, offset));
        let bits = |o: &LandOutput| {
            format!(
                "{:?} {:?} {:?} {:?} {} {} {}",
                o.force_on_cage,
                o.moment_on_cage,
                o.force_on_race,
                o.moment_on_race,
                o.load,
                o.friction_power,
                o.pressure_slip_integral
            )
        };
        assert!(found.load > 0.0);
        assert_eq!(bits(&found), bits(&same));
        let phi0 = (gap / offset).acos();
        let expected = k * width * r_faces * (phi0 + phi0.sin() * phi0.cos());
        let slope = (along(&held_at(offset, offset + step)) - along(&same)) / step;
        println!("dF/de at 80 um: held {slope:.4e}, closed form {expected:.4e} N/m");
        assert!(
            (slope - expected).abs() < 0.02 * expected,
            "held {slope:e} vs {expected:e}"
        );

        // The onset: no face touches at `lo`, some at `hi`.
        let (mut lo, mut hi) = (0.0, offset);
        while hi - lo > 1e-14 {
            let mid = 0.5 * (lo + hi);
            if at(mid).area > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let (before, after) = (lo - 0.5 * step, lo + 0.5 * step);
        assert_eq!(at(before).load, 0.0);
        let entered = at(after);
        let jump = 2.0 * zeta * (k * entered.area * settings.cage_mass).sqrt() * speed;
        println!(
            "onset: {:.4e} N over {:.3e} m^2 (damping {jump:.4e} N), held {} N",
            along(&entered),
            entered.area,
            along(&held_at(before, after))
        );
        assert!(
            (along(&entered) - jump).abs() < 0.01 * jump,
            "{} vs {jump}",
            along(&entered)
        );
        assert!(jump / step > 1e8, "a jump of {jump} N");
        assert_eq!(held_at(before, after).load, 0.0);

        // The next face's onset above 80 um, the contact already touching.
        let (mut lo, mut hi) = (offset, offset + 1e-6);
        let area = at(lo).area;
        assert!(at(hi).area > area, "no onset within 1 um");
        while hi - lo > 1e-14 {
            let mid = 0.5 * (lo + hi);
            if at(mid).area > area {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let (before, after) = (lo - 0.5 * step, lo + 0.5 * step);
        let phi0 = (gap / lo).acos();
        let expected = k * width * r_faces * (phi0 + phi0.sin() * phi0.cos());
        let held_slope = (along(&held_at(before, after)) - along(&at(before))) / step;
        let contact_slope = (along(&at(after)) - along(&at(before))) / step;
        println!(
            "dF/de across an onset at {lo:.6e} m: held {held_slope:.4e}, contact \
             {contact_slope:.4e}, closed form {expected:.4e} N/m"
        );
        assert!(
            (held_slope - expected).abs() < 0.02 * expected,
            "held {held_slope:e} vs {expected:e}"
        );
    }

    /// Coulomb friction on the land: a cage spinning on the land feels `mu` times the normal
    /// force against the sliding, and its power is `mu N v`. 1e-9.
    #[test]
    fn friction_opposes_sliding() {
        let (radius, width, gap, offset) = (20e-3, 4e-3, 50e-6, 80e-6);
        let (vertices, triangles) = bore(radius, width, 1440, 2);
        let faces = GuideFaces::new(&vertices, &triangles, 360, |_| true);
        let (land, settings) = inner_land(faces.radius_range[0] - gap, 0.1, 0.0);
        let spin = 100.0;
        let cage = Pose {
            centre: Vector3::new(0.0, offset, 0.0),
            rotation: Matrix3::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::new(spin, 0.0, 0.0),
        };
        let race = Pose {
            centre: Vector3::zeros(),
            rotation: Matrix3::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        };
        let out = contact(&cage, &race, &faces, &land, &settings);
        // The touching faces are on the -y side; they move at about spin * R along -z there.
        let torque = out.moment_on_cage.x;
        assert!(torque < 0.0, "friction must brake the cage: {torque}");
        let expected = 0.1 * out.load * spin * radius;
        assert!(
            (out.friction_power - expected).abs() < 0.01 * expected,
            "power {} vs {expected}",
            out.friction_power
        );
    }
}

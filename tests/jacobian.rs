//! The fast path's Jacobian approximation (the linearly implicit integrator's `W`, each
//! ball's block in cylindrical coordinates bordered by the inner ring, and the cage's block)
//! against central differences of the whole right-hand side, on a state of the reference run
//! after three revolutions (balls in the load zone, on their pockets, the cage on its land).

use cagewear::dynamics::integrator::{Jacobian, OdeSystem};
use cagewear::dynamics::observe::MemorySink;
use cagewear::dynamics::state::BallCoordinates;
use cagewear::dynamics::{self, Equations, RunLength, Setup};
use cagewear::model::Model;
use cagewear::scenario::load;
use std::path::Path;

/// Reference: the right-hand side itself. `W` holds the race contacts only, so it must equal
/// the whole right-hand side's derivative wherever the softer pocket and land contacts do not
/// enter: every entry of a ball's rows over its own and the ring's columns, and the ring's
/// rows, agree with central differences (steps 0.1 nm, 10 um/s, 2.5e-3 rad/s) to 1e-3 of the
/// largest entry of the row, except the rows of balls touching their pocket (left out: the
/// pocket's part is the explicit stages'); the ring's rows to 5 %, as the cage's land, which
/// the inner ring guides, adds its stiffness to them (left out of `W`; measured: 3 %).
///
/// The cage's block holds its land contact alone. Its translational rows equal central
/// differences of the land force alone (`Params::cage_contacts`) over the cage's mass, to 1e-3
/// of the row's largest entry. Against the whole right-hand side, its radial rows over its
/// radial position, where the land's stiffness lives (about 2.2e9 1/s^2 times the cage's
/// mass, a 7.5 kHz ringing), agree to 20 %: the rest is the stiffness of the pockets its balls
/// touch, which stays explicit (measured 9 to 13 %).
#[test]
fn the_fast_paths_jacobian_is_the_race_contacts_derivative() {
    let (setup, state) = after_three_revolutions();
    let coordinates = BallCoordinates::Cylindrical;
    let mut eq = Equations::in_coordinates(&setup.params, &state, coordinates);
    let n = eq.dimension();
    let mut y = vec![0.0; n];
    state.pack_in(coordinates, &mut y);
    let t = state.time;
    let structure = eq.jacobian_structure();
    assert_eq!(structure.blocks.len(), 13, "12 balls and the cage");
    assert_eq!(
        structure.border.len(),
        6,
        "the reference holds the ring's tilt"
    );
    let mut w = Jacobian::new(structure.clone());
    eq.jacobian(t, &y, &mut w).unwrap();
    // Whole-RHS central differences over every column of the structure.
    let kinds = cagewear::dynamics::state::kinds_in(coordinates, 12);
    let columns: Vec<usize> = structure
        .blocks
        .iter()
        .flatten()
        .chain(&structure.border)
        .copied()
        .collect();
    let mut dense = vec![vec![0.0; n]; n];
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for &col in &columns {
        use cagewear::dynamics::state::Kind::*;
        let step = match kinds[col] {
            Position => 1e-10,
            Velocity => 1e-5,
            Angle => 5e-9,
            AngularVelocity => 2.5e-3,
            WornVolume => unreachable!(),
        };
        let (mut yp, mut ym) = (y.clone(), y.clone());
        yp[col] += step;
        ym[col] -= step;
        eq.derivative(t, &yp, &mut fp).unwrap();
        eq.derivative(t, &ym, &mut fm).unwrap();
        for r in 0..n {
            dense[r][col] = (fp[r] - fm[r]) / (2.0 * step);
        }
    }
    eq.derivative(t, &y, &mut fp).unwrap();
    let on_pocket: Vec<bool> = eq.contacts.iter().map(|c| c.pocket.load > 0.0).collect();
    let rb = structure.border.len();
    let mut checked_rows = 0;
    let mut worst = 0.0_f64;
    for (j, comps) in structure.blocks.iter().enumerate().take(12) {
        let m = comps.len();
        let (b, c) = (w.block(j).to_vec(), w.block_border(j).to_vec());
        for (r, &row) in comps.iter().enumerate() {
            let ours: Vec<f64> = (0..m)
                .map(|k| b[r * m + k])
                .chain((0..rb).map(|k| c[r * rb + k]))
                .collect();
            let theirs: Vec<f64> = comps
                .iter()
                .chain(&structure.border)
                .map(|&col| dense[row][col])
                .collect();
            let scale = theirs.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            if scale == 0.0 || on_pocket[j] {
                continue;
            }
            for (a, e) in ours.iter().zip(&theirs) {
                let d = (a - e).abs() / scale;
                worst = worst.max(d);
                assert!(
                    d < 1e-3,
                    "ball {j} row {r}: W {a:e}, right-hand side {e:e} (row scale {scale:e})"
                );
            }
            checked_rows += 1;
        }
    }
    let r_matrix = w.border().to_vec();
    for (r, &row) in structure.border.iter().enumerate() {
        let scale = structure
            .border
            .iter()
            .fold(0.0_f64, |a, &col| a.max(dense[row][col].abs()));
        for (k, &col) in structure.border.iter().enumerate() {
            let d = (r_matrix[r * rb + k] - dense[row][col]).abs() / scale.max(1e-300);
            assert!(
                d < 5e-2,
                "ring row {r} col {k}: W {:e}, RHS {:e}",
                r_matrix[r * rb + k],
                dense[row][col]
            );
        }
    }
    let cage_block = w.block(12).to_vec();
    let cage_columns = &structure.blocks[12];
    let worst_land = cage_rows_are_the_land_contacts(&setup, &state, &cage_block);
    let mut worst_whole = 0.0_f64;
    for r in [4, 5] {
        for k in [1, 2] {
            let (ours, theirs) = (
                cage_block[r * 9 + k],
                dense[cage_columns[r]][cage_columns[k]],
            );
            let d = (ours - theirs).abs() / theirs.abs();
            worst_whole = worst_whole.max(d);
            assert!(
                d < 0.2,
                "cage row {r} column {k}: W {ours:e}, right-hand side {theirs:e}"
            );
        }
    }
    println!(
        "the cage's block: land contact to {worst_land:.2e}, the whole right-hand side's radial stiffness to {worst_whole:.3}"
    );
    println!(
        "{checked_rows} ball rows checked (balls on their pockets: {}), worst relative difference {worst:.2e}",
        on_pocket.iter().filter(|&&p| p).count()
    );
    assert!(
        checked_rows >= 9 * 6,
        "too few balls off their pockets to check"
    );
}

/// The reference run's setup and its state after three revolutions on the default path.
fn after_three_revolutions() -> (Setup, cagewear::dynamics::State) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/reference.toml");
    let model = Model::from_loaded(&load(&path, &[]).unwrap());
    let setup = Setup::new(&model, &model.operating).unwrap();
    let length = RunLength {
        revolutions: 3.0,
        transient_revolutions: 0.0,
        samples_per_revolution: 4,
    };
    let (_, state) = dynamics::run(
        &model,
        &setup,
        &setup.start,
        &length,
        &mut MemorySink::default(),
    )
    .unwrap();
    (setup, state)
}

/// Reference: the land's symmetry about the bearing axis. With the cage turned about the
/// guiding race's axis by 0.7 rad (its centre's offset from the race's centre, its velocity,
/// angular velocity and orientation: the whirl over 8 steps; 1.05 rad over the 12 `W` is kept
/// now), the cage's
/// block formed there equals the block formed before, carried by `carry_jacobian`, to 5 % of
/// the largest entry of each vector's rows (measured 3.0 %, in the stiffness columns only: the
/// land's faces are flat, so its forward differences along `y` and `z` see a little of the
/// facets' directions, which the turn changes). Not carried, the block formed before differs
/// from it by more than 0.3 of that scale (measured 0.41 in the forces' rows, 28 times a
/// small row's own largest entry): what keeping `W` over a whirl was costing.
#[test]
fn the_cage_block_carried_with_the_whirl_is_the_one_formed_there() {
    use nalgebra::{UnitQuaternion, Vector3};
    let (setup, state) = after_three_revolutions();
    let p = &setup.params;
    let coordinates = BallCoordinates::Cylindrical;
    let angle = 0.7;
    let turn = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle);
    let mut turned = state.clone();
    let centre = p.guide_race_pose(&state).centre;
    let cage = &mut turned.cage;
    cage.position = centre + turn * (cage.position - centre);
    cage.velocity = turn * cage.velocity;
    cage.angular_velocity = turn * cage.angular_velocity;
    cage.orientation = (turn * UnitQuaternion::from_quaternion(cage.orientation)).into_inner();
    let block_at = |s: &cagewear::dynamics::State,
                    carried_to: Option<&cagewear::dynamics::State>| {
        let mut eq = Equations::in_coordinates(p, s, coordinates);
        let mut w = Jacobian::new(eq.jacobian_structure());
        let mut y = vec![0.0; eq.dimension()];
        s.pack_in(coordinates, &mut y);
        eq.jacobian(s.time, &y, &mut w).unwrap();
        if let Some(to) = carried_to {
            to.pack_in(coordinates, &mut y);
            eq.carry_jacobian(&y, &mut w);
        }
        w.block(12).to_vec()
    };
    let formed_there = block_at(&turned, None);
    let carried = block_at(&state, Some(&turned));
    let kept = block_at(&state, None);
    let (mut worst_carried, mut worst_kept) = (0.0_f64, 0.0_f64);
    for r in 0..9 {
        // Each row against the largest entry of its vector's three rows.
        let group = &formed_there[r / 3 * 27..(r / 3 + 1) * 27];
        let scale = group.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        for c in 0..9 {
            let theirs = formed_there[r * 9 + c];
            let d = (carried[r * 9 + c] - theirs).abs() / scale;
            worst_carried = worst_carried.max(d);
            assert!(
                d < 5e-2,
                "row {r} column {c}: carried {:e}, formed there {theirs:e} (scale {scale:e})",
                carried[r * 9 + c]
            );
            worst_kept = worst_kept.max((kept[r * 9 + c] - theirs).abs() / scale);
        }
    }
    println!("carried: {worst_carried:.2e}; kept as formed: {worst_kept:.2e}");
    assert!(
        worst_kept > 0.3,
        "the turn changed the block by {worst_kept:e} only"
    );
}

/// The largest relative difference between the cage block's translational rows and central
/// differences of the land contact's force over the cage's mass, each row scaled by its
/// largest entry (asserted below 1e-3). The block's columns are the cage's centre, velocity
/// and angular velocity, with steps 0.1 nm, 10 um/s and 5e-4 rad/s.
fn cage_rows_are_the_land_contacts(
    setup: &Setup,
    state: &cagewear::dynamics::State,
    block: &[f64],
) -> f64 {
    let p = &setup.params;
    let mut pockets = vec![Default::default(); state.balls.len()];
    let mut faces = Vec::new();
    let mut memory = vec![Default::default(); state.balls.len()];
    let mut force = |s: &cagewear::dynamics::State| {
        p.cage_contacts(s, &mut memory, &mut pockets, &mut faces)
            .force_on_cage
            / p.cage_mass
    };
    let mut dense = [[0.0; 9]; 3];
    for c in 0..9 {
        let step = [1e-10, 1e-10, 1e-10, 1e-5, 1e-5, 1e-5, 5e-4, 5e-4, 5e-4][c];
        let moved = |sign: f64| {
            let mut s = state.clone();
            let target = match c {
                0..3 => &mut s.cage.position[c],
                3..6 => &mut s.cage.velocity[c - 3],
                _ => &mut s.cage.angular_velocity[c - 6],
            };
            *target += sign * step;
            s
        };
        let (plus, minus) = (force(&moved(1.0)), force(&moved(-1.0)));
        for r in 0..3 {
            dense[r][c] = (plus[r] - minus[r]) / (2.0 * step);
        }
    }
    let mut worst = 0.0_f64;
    for r in 0..3 {
        let scale = dense[r].iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        for c in 0..9 {
            let (ours, theirs) = (block[(3 + r) * 9 + c], dense[r][c]);
            let d = (ours - theirs).abs() / scale;
            worst = worst.max(d);
            assert!(
                d < 1e-3,
                "cage row {}, column {c}: W {ours:e}, land contact {theirs:e}",
                3 + r
            );
        }
    }
    worst
}

//! Wear over a dynamics run: the worn volumes against their rates, the maps against the
//! volumes, and the proration in K that Archard's law allows.

mod common;

use cagewear::dynamics::observe::Fanout;
use cagewear::dynamics::{self, RunLength, Setup};
use cagewear::model::Model;
use cagewear::wear::map::{WearMap, WearMapSink};
use cagewear::wear::rates::WearRatesSink;
use common::model;

/// Rates and maps of a short run from the start (no transient, so both average over the same
/// time).
fn run(m: &Model, revolutions: f64) -> (WearRatesSink, WearMapSink) {
    let setup = Setup::new(m, &m.operating).unwrap();
    let period = 2.0 * std::f64::consts::PI / m.operating.shaft_speed;
    let length = RunLength {
        revolutions,
        transient_revolutions: 0.0,
        samples_per_revolution: 12,
    };
    let mut rates = WearRatesSink::new(12, 0.0, 5.0 * period, 0.02);
    let mut maps = WearMapSink::new(
        &setup.surfaces.pocket_meshes,
        &setup.surfaces.guide_mesh,
        setup.params.pocket.semi_axes_at_1n,
        0.0,
    );
    {
        let mut sinks = Fanout {
            sinks: vec![&mut rates, &mut maps],
        };
        dynamics::run(m, &setup, &setup.start, &length, &mut sinks).unwrap();
    }
    (rates, maps)
}

/// The map's integral equals its interface's volumetric rate: every accepted step's worn
/// volume is laid onto the faces in full, a negative one too (1e-3 relative: the rates
/// average from the first sample, the maps from the end of the first step, a microsecond
/// later).
#[test]
fn maps_integrate_to_the_volumetric_rates() {
    let m = model(&[]);
    let (rates, maps) = run(&m, 10.0);
    let map = maps.map();
    let r = rates.rates();
    for (j, depths) in map.pockets.iter().enumerate() {
        let from_map = WearMap::volume(depths, &maps.pocket_areas[j]) / map.time;
        let rate = r.cage_pockets[j];
        assert!(
            (from_map - rate).abs() <= 1e-3 * rate,
            "pocket {j}: map {from_map:.4e} vs rate {rate:.4e}"
        );
    }
    let from_map = WearMap::volume(&map.land, &maps.land_areas) / map.time;
    assert!(
        (from_map - r.cage_land).abs() <= 1e-3 * r.cage_land,
        "land: map {from_map:.4e} vs rate {:.4e}",
        r.cage_land
    );
    assert!(
        r.cage_land > 0.0 && r.cage_pockets.iter().all(|&w| w > 0.0),
        "the reference cage wears at its land and every pocket"
    );
}

/// Archard's law is linear in K: doubling the cage's wear coefficient doubles the pocket and
/// land rates and leaves the balls' and races' alone (the motion does not depend on K), to
/// rounding (1e-9).
#[test]
fn archard_rates_prorate_with_k() {
    let (base, _) = run(&model(&[]), 3.0);
    let (doubled, _) = run(&model(&["materials.cage.wear_coefficient=2e-5"]), 3.0);
    let (a, b) = (base.rates(), doubled.rates());
    for (x, y) in a.cage_pockets.iter().zip(&b.cage_pockets) {
        assert!((y - 2.0 * x).abs() <= 1e-9 * y, "pocket {x} -> {y}");
    }
    assert!((b.cage_land - 2.0 * a.cage_land).abs() <= 1e-9 * b.cage_land);
    for (x, y) in a.balls.iter().zip(&b.balls) {
        assert!((y - x).abs() <= 1e-9 * x, "ball {x} -> {y}");
    }
}

/// A zero wear coefficient wears nothing: every rate is exactly zero.
#[test]
fn zero_wear_coefficient_wears_nothing() {
    let (rates, maps) = run(
        &model(&[
            "materials.cage.wear_coefficient=0",
            "materials.ball.wear_coefficient=0",
            "materials.inner_race.wear_coefficient=0",
            "materials.outer_race.wear_coefficient=0",
        ]),
        2.0,
    );
    let r = rates.rates();
    assert!(
        r.balls.iter().chain(&r.cage_pockets).all(|&w| w == 0.0)
            && r.inner_race == 0.0
            && r.outer_race == 0.0
            && r.cage_land == 0.0
    );
    assert!(maps.map().pockets.iter().flatten().all(|&h| h == 0.0));
}

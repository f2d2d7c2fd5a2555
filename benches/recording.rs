//! What recording costs: the fast loop on the reference scenario with every standard observer,
//! once without output files and once writing `run.mcap`, `run.rrd` and the plots at the
//! scenario's default decimation (files closed and plots drawn included), one thread. Prints
//! both wall times, the overhead in per cent, and the files' sizes per shaft revolution.
//!
//! `cargo bench --bench recording [-- REVOLUTIONS]` (default 40)

mod common;

use cagewear::dynamics::Setup;
use cagewear::dynamics::observe::Fanout;
use cagewear::model::Model;
use cagewear::observed::{run_observed, shaft_period};
use cagewear::output::recorder::{Recorder, RunInfo, Start};
use std::time::Instant;

fn main() {
    let revolutions: f64 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(40.0);
    let loaded = common::reference_scenario(&[]);
    let model = Model::from_loaded(&loaded);
    let setup = Setup::new(&model, &model.operating).expect("setup");
    let scenario_text = toml::to_string_pretty(&loaded.scenario).expect("scenario text");
    let dir = std::env::temp_dir().join(format!("cagewear-bench-recording-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");

    let bare = || {
        let start = Instant::now();
        let observed = run_observed(
            &model,
            &setup,
            &setup.start,
            revolutions,
            &mut Fanout { sinks: Vec::new() },
        );
        observed.outcome.expect("run");
        start.elapsed().as_secs_f64()
    };
    let recorded = || {
        let start = Instant::now();
        let mut recorder = Recorder::create(
            &dir,
            &model,
            &setup.surfaces.at_rest,
            &scenario_text,
            "bench",
            Start::New,
        )
        .expect("recorder");
        recorder.begin_run(RunInfo {
            epoch: 0,
            segment: None,
            transient_end: model.run.transient_revolutions * shaft_period(&setup),
            period: shaft_period(&setup),
            land_clearance_radial: 0.5 * setup.land_clearance,
            load_angle_at_zero: setup.params.operating.radial_load_angle,
        });
        let observed = run_observed(&model, &setup, &setup.start, revolutions, &mut recorder);
        let report = observed.outcome.expect("run").0;
        recorder.end_run(report.simulated_time_s).expect("end");
        recorder.finish(None).expect("finish");
        start.elapsed().as_secs_f64()
    };
    // Alternate, and keep each one's best of two (the machine's noise is one-sided).
    let (mut t_bare, mut t_recorded) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..2 {
        t_bare = t_bare.min(bare());
        t_recorded = t_recorded.min(recorded());
    }
    let size = |name: &str| {
        std::fs::metadata(dir.join(name)).map_or(0.0, |m| m.len() as f64) / revolutions / 1e3
    };
    let o = &model.output;
    println!(
        "recording cost, {revolutions} shaft revolutions, {} samples per revolution, every {} recorded:",
        o.samples_per_revolution, o.record_every_nth_sample
    );
    println!(
        "  without files: {t_bare:.2} s   with run.mcap, run.rrd and plots: {t_recorded:.2} s"
    );
    println!("  overhead: {:.1} %", 100.0 * (t_recorded / t_bare - 1.0));
    println!(
        "  run.mcap {:.1} kB per revolution, run.rrd {:.1} kB per revolution (with its static scene)",
        size("run.mcap"),
        size("run.rrd")
    );
    std::fs::remove_dir_all(&dir).ok();
}

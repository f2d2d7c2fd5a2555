//! A fast loop that runs alone shares its contacts with a helper thread
//! (`cagewear::dynamics::set_threads(2)`, as the program does on two cores); it must give the
//! same bits as on one thread: every sample, every accepted step's wear map, the end state and
//! the integrator's counts. In a file of its own: `set_threads` is the process's setting.

mod common;

use cagewear::dynamics::observe::{Fanout, MemorySink};

/// Worn pockets and bore (the pocket queries' longest tasks, contacts in every epoch of a
/// run's life), both paths and RKF45, 12 revolutions (2 of transient). Tolerance: none, bit
/// for bit.
#[test]
fn two_threads_give_the_same_bits_as_one() {
    let pocket = common::repo("meshes/reference/worn-pocket.obj");
    let bore = common::repo("meshes/reference/worn-bore.obj");
    let (pocket, bore) = (
        format!("cage.pocket.mesh={:?}", pocket.display().to_string()),
        format!("cage.land_mesh={:?}", bore.display().to_string()),
    );
    for method in ["ros34pw2", "dopri5", "rkf45"] {
        let method = format!("integrator.method={method}");
        let overrides = [
            pocket.as_str(),
            bore.as_str(),
            method.as_str(),
            "run.transient_revolutions=2",
        ];
        let m = common::model(&overrides);
        let setup = cagewear::dynamics::Setup::new(&m, &m.operating).unwrap();
        let run = |threads: usize| {
            cagewear::dynamics::set_threads(threads);
            let mut samples = MemorySink::default();
            let observed = cagewear::observed::run_observed(
                &m,
                &setup,
                &setup.start,
                12.0,
                &mut Fanout {
                    sinks: vec![&mut samples],
                },
            );
            let (report, end) = observed.outcome.unwrap();
            (
                serde_json::to_string(&samples.samples).unwrap(),
                format!("{:?}", observed.maps.map()),
                end,
                serde_json::to_string(&report.integrator).unwrap(),
            )
        };
        let (one, two) = (run(1), run(2));
        cagewear::dynamics::set_threads(1);
        assert!(one.0 == two.0, "{method}: the samples differ");
        assert!(one.1 == two.1, "{method}: the wear maps differ");
        assert!(one.2 == two.2, "{method}: the end states differ");
        assert_eq!(one.3, two.3, "{method}: the integrator's counts");
    }
}

//! Whether a run's observers ask for every accepted step (the wear maps, the recording) must
//! not change its trajectory: the step's end is evaluated once either way, and the fast path
//! factors its next `I - h gamma W` ahead only for the trial it will make (a guess kept in its
//! place would move the bits).

mod common;

use cagewear::dynamics::observe::{MemorySink, Sample, Sink, StepEvent};

/// Samples, and a count of the accepted steps it was handed.
#[derive(Default)]
struct StepCounter {
    samples: MemorySink,
    steps: usize,
}

impl Sink for StepCounter {
    fn record(&mut self, sample: &Sample) {
        self.samples.record(sample);
    }

    fn wants_steps(&self) -> bool {
        true
    }

    fn accepted_step(&mut self, _event: &StepEvent<'_>) {
        self.steps += 1;
    }
}

/// The fast path (the default) and the resolved one, 6 revolutions of the reference: every
/// sample and the end state the same with a sink that asks for every step as with one that
/// does not. Tolerance: none, bit for bit; the step sink is handed every accepted step.
#[test]
fn asking_for_every_step_leaves_the_trajectory_as_it_is() {
    for method in ["ros34pw2", "dopri5"] {
        let method = format!("integrator.method={method}");
        let m = common::model(&[method.as_str()]);
        let setup = cagewear::dynamics::Setup::new(&m, &m.operating).unwrap();
        let length = cagewear::dynamics::RunLength {
            revolutions: 6.0,
            transient_revolutions: 1.0,
            samples_per_revolution: m.output.samples_per_revolution,
        };
        let mut plain = MemorySink::default();
        let (report, plain_end) =
            cagewear::dynamics::run(&m, &setup, &setup.start, &length, &mut plain).unwrap();
        let mut stepping = StepCounter::default();
        let (_, stepping_end) =
            cagewear::dynamics::run(&m, &setup, &setup.start, &length, &mut stepping).unwrap();
        assert_eq!(stepping.steps as u64, report.integrator.steps, "{method}");
        let json = |s: &[Sample]| serde_json::to_string(s).unwrap();
        assert!(
            json(&plain.samples) == json(&stepping.samples.samples),
            "{method}: the samples differ"
        );
        assert!(plain_end == stepping_end, "{method}: the end states differ");
    }
}

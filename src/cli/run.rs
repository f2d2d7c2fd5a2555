//! `run`: the main job, the wear co-simulation over the duty cycle.

use super::{Failure, say_written, write_resolved_scenario};
use cagewear::dynamics;
use cagewear::model::Model;
use cagewear::output::progress::Bars;
use cagewear::output::recorder::{self, Recorder};
use cagewear::scenario::LoadedScenario;
use std::path::Path;

/// `run`: the main job, the wear co-simulation ([`cagewear::cosim`]); with `resume`, from the
/// checkpoint in `out`. `print`: the epoch table and the closing report on stdout (a sweep's
/// cases run without them).
pub fn run(
    loaded: &LoadedScenario,
    out: &Path,
    resume: bool,
    quiet: bool,
    print: bool,
) -> Result<(), Failure> {
    use cagewear::cosim;
    let model = Model::from_loaded(loaded);
    if !resume && out.join("checkpoint.json").exists() {
        return Err(Failure::input(format!(
            "--out {} holds an earlier run (checkpoint.json); go on with it with --resume, or give another --out (nothing is overwritten)",
            out.display()
        )));
    }
    let scenario_text = write_resolved_scenario(loaded, out)?;
    let progress = if resume {
        cosim::resume(out).map_err(Failure::input)?
    } else {
        cosim::Progress::start(&model).map_err(Failure::input)?
    };
    let recorder = Recorder::create(
        out,
        &model,
        &progress.surfaces,
        &scenario_text,
        &progress.recording_id,
        if resume {
            recorder::Start::Resumed(&progress)
        } else {
            recorder::Start::New
        },
    )
    .map_err(Failure::run)?;
    let bars = Bars::new(quiet, Some(u64::from(model.cosim.max_epochs)));
    if let Some(r) = progress.records.last() {
        bars.epoch_done(format!("resumed after epoch {}", r.epoch));
        for _ in 1..progress.records.len() {
            bars.epoch_done(String::new());
        }
    }
    if print {
        bars.println(&format!(
            "{:>5} {:>10} {:>10} {:>12} {:>12} {:>10} {:>18} {:>7}",
            "epoch",
            "hours",
            "revs",
            "pocket c mm",
            "land c mm",
            "depth um",
            "cage regime",
            "wall s"
        ));
    }
    let mut observer = RunObserver {
        model: &model,
        recorder,
        bars,
        print,
    };
    let outcome = cosim::run(&model, out, progress, &mut observer);
    let RunObserver { recorder, bars, .. } = observer;
    bars.finish();
    // The files are closed whether the loop ended or failed: what was recorded stays readable.
    let (records, onset) = match &outcome {
        Ok(done) => (done.records.clone(), done.instability_onset.clone()),
        Err(_) => (Vec::new(), None),
    };
    let recorded = recorder
        .finish(&records, onset.as_ref())
        .map_err(Failure::run);
    let done = outcome.map_err(|e| match e {
        cosim::CosimError::Surfaces(_) => Failure::input(e),
        _ => Failure::run(e),
    })?;
    let recorded = recorded?;
    if !print {
        return Ok(());
    }
    match &done.life {
        Some(l) => say!(
            "cage life: {:.4} h, by the {}{}",
            l.hours,
            l.criterion,
            match (l.extrapolated, l.trend_epochs, l.hours_low) {
                (true, Some(n), Some(low)) => format!(
                    " (extrapolated from its trend over the last {n} epochs; 95 %: {low:.4} to {} h)",
                    l.hours_high
                        .map_or("unbounded".to_string(), |h| format!("{h:.4}"))
                ),
                (true, _, _) => " (extrapolated)".to_string(),
                _ => " (reached)".to_string(),
            }
        ),
        None => say!("cage life: no life criterion reached or extrapolable"),
    }
    match &done.instability_onset {
        Some(o) => say!(
            "instability onset: epoch {} at {:.4} h, pocket clearance {:.4} mm: {}",
            o.epoch,
            o.hours,
            o.pocket_clearance_m * 1e3,
            o.reason
        ),
        None => say!("instability onset: none"),
    }
    let mut written = vec![
        out.join("summary.json"),
        out.join("checkpoint.json"),
        out.join("meshes"),
    ];
    written.extend(recorded);
    say_written(&written);
    Ok(())
}

/// What the `run` command does with the loop's epochs: record them, show progress.
struct RunObserver<'a> {
    model: &'a Model,
    recorder: Recorder,
    bars: Bars,
    /// Print a line an epoch.
    print: bool,
}

impl cagewear::dynamics::observe::Sink for RunObserver<'_> {
    fn record(&mut self, sample: &cagewear::dynamics::observe::Sample) {
        self.recorder.record(sample);
        self.bars.record(sample);
    }
}

impl cagewear::cosim::Observer for RunObserver<'_> {
    fn fast_loop(
        &mut self,
        epoch: u32,
        setup: &dynamics::Setup,
        revolutions: f64,
    ) -> &mut dyn cagewear::dynamics::observe::Sink {
        let period = cagewear::observed::shaft_period(setup);
        self.recorder.begin_run(recorder::RunInfo {
            epoch,
            transient_end: self.model.run.transient_revolutions * period,
            period,
            land_clearance_radial: 0.5 * setup.land_clearance,
            load_angle_at_zero: setup.params.operating.radial_load_angle,
        });
        self.bars.begin_run(
            cagewear::observed::longest_run(self.model, revolutions),
            period,
        );
        self
    }

    fn epoch_done(
        &mut self,
        model: &Model,
        progress: &cagewear::cosim::Progress,
    ) -> Result<(), String> {
        let Some(r) = progress.records.last() else {
            return Ok(());
        };
        self.recorder
            .end_run(r.simulated_time_s)
            .and_then(|()| self.recorder.epoch_done(model, progress))
            .map_err(|e| e.to_string())?;
        let depth_um = 1e6 * r.deepest_wear_m();
        if self.print {
            self.bars.println(&format!(
                "{:>5} {:>10.4} {:>10.0} {:>12.4} {:>12.4} {:>10.2} {:>18} {:>7.1}",
                r.epoch,
                r.end_hours,
                r.shaft_revolutions,
                r.pocket_clearance_max_m * 1e3,
                r.land_clearance_m * 1e3,
                depth_um,
                r.stability
                    .regime
                    .map_or(String::new(), |regime| regime.to_string()),
                r.wall_time_s
            ));
        }
        self.bars.epoch_done(format!(
            "{:.4} h worn, pocket clearance {:.4} mm",
            r.end_hours,
            r.pocket_clearance_max_m * 1e3
        ));
        Ok(())
    }
}

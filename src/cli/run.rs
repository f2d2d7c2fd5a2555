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
            "{:>5} {:>10} {:>9} {:>10} {:>12} {:>12} {:>10} {:>18} {:>7}",
            "epoch",
            "hours",
            "cycles",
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
        side_by_side_epoch: None,
    };
    let outcome = cosim::run(&model, out, progress, &mut observer);
    let RunObserver { recorder, bars, .. } = observer;
    bars.finish();
    // The files are closed whether the loop ended or failed: what was recorded stays readable.
    let summary = outcome.as_ref().ok().map(|done| done.summary(&model));
    let recorded = recorder.finish(summary.as_ref()).map_err(Failure::run);
    let done = outcome.map_err(|e| match e {
        cosim::CosimError::Surfaces(_) => Failure::input(e),
        _ => Failure::run(e),
    })?;
    let recorded = recorded?;
    if !print {
        return Ok(());
    }
    let summary = done.summary(&model);
    match &done.life {
        Some(l) => say!(
            "cage life: {:.4} h, {} duty cycles ({:.4} h each), by the {}{}",
            l.hours,
            cagewear::output::plots::figure(l.cycles),
            summary.cycle_hours,
            l.criterion,
            life_basis(l)
        ),
        None => say!("cage life: no life criterion reached or extrapolable"),
    }
    for c in done
        .criteria
        .iter()
        .filter(|c| Some(*c) != done.life.as_ref())
    {
        say!(
            "  {}: {:.4} h, {} cycles{}",
            c.criterion,
            c.hours,
            cagewear::output::plots::figure(c.cycles),
            life_basis(c)
        );
    }
    for note in &summary.notes {
        say!("note: {note}");
    }
    if summary.segments.len() > 1 {
        say!("share of the cage's worn volume (pockets / land) by segment:");
        for s in &summary.segments {
            say!(
                "  {:<16} {:>5.1} % of the time: {:>5.1} % ({:.1} / {:.1} %)",
                s.segment,
                100.0 * s.time_share,
                100.0 * s.cage_share,
                100.0 * s.pocket_share,
                100.0 * s.land_share
            );
        }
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
    /// The epoch whose fast loops run side by side now.
    side_by_side_epoch: Option<u32>,
}

/// A fast loop of the `run` command on another thread: its recording and its progress.
struct Detached {
    buffer: recorder::RunBuffer,
    ticker: cagewear::output::progress::Ticker,
}

impl cagewear::dynamics::observe::Sink for Detached {
    fn record(&mut self, sample: &cagewear::dynamics::observe::Sample) {
        self.buffer.record(sample);
        self.ticker.record(sample);
    }

    fn wants_steps(&self) -> bool {
        self.buffer.wants_steps()
    }

    fn accepted_step(&mut self, event: &cagewear::dynamics::observe::StepEvent<'_>) {
        self.buffer.accepted_step(event);
    }
}

impl cagewear::cosim::Detached for Detached {}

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
        self.recorder
            .begin_run(run_info(self.model, epoch, None, setup));
        self.bars.begin_run(
            cagewear::observed::longest_run(self.model, revolutions),
            period,
        );
        self
    }

    fn fast_loop_done(&mut self, simulated_time_s: f64) -> Result<(), String> {
        self.recorder
            .end_run(simulated_time_s)
            .map_err(|e| e.to_string())
    }

    fn detached(
        &mut self,
        epoch: u32,
        segment: &str,
        setup: &dynamics::Setup,
        revolutions: f64,
    ) -> Box<dyn cagewear::cosim::Detached> {
        let first = self.side_by_side_epoch != Some(epoch);
        self.side_by_side_epoch = Some(epoch);
        let ticker = self.bars.side_by_side(
            first,
            cagewear::observed::longest_run(self.model, revolutions),
            cagewear::observed::shaft_period(setup),
        );
        Box::new(Detached {
            buffer: self
                .recorder
                .detached(run_info(self.model, epoch, Some(segment), setup)),
            ticker,
        })
    }

    fn replay(
        &mut self,
        sink: Box<dyn cagewear::cosim::Detached>,
        simulated_time_s: f64,
    ) -> Result<(), String> {
        let any: Box<dyn std::any::Any> = sink;
        let detached = any.downcast::<Detached>().map_err(|_| {
            "a fast loop's recording came back in a form this run did not make".to_string()
        })?;
        self.recorder
            .replay(detached.buffer, simulated_time_s)
            .map_err(|e| e.to_string())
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
            .epoch_done(model, progress)
            .map_err(|e| e.to_string())?;
        let depth_um = 1e6 * r.deepest_wear_m();
        if self.print {
            self.bars.println(&format!(
                "{:>5} {:>10.4} {:>9} {:>10.0} {:>12.4} {:>12.4} {:>10.2} {:>18} {:>7.1}",
                r.epoch,
                r.end_hours,
                cagewear::output::plots::figure(r.end_cycles),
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

/// What the recorder needs to know of a fast loop of `epoch` on `setup`.
fn run_info(
    model: &Model,
    epoch: u32,
    segment: Option<&str>,
    setup: &dynamics::Setup,
) -> recorder::RunInfo {
    let period = cagewear::observed::shaft_period(setup);
    recorder::RunInfo {
        epoch,
        segment: segment.map(str::to_string),
        transient_end: model.run.transient_revolutions * period,
        period,
        land_clearance_radial: 0.5 * setup.land_clearance,
        load_angle_at_zero: setup.params.operating.radial_load_angle,
    }
}

/// How a criterion's crossing was found, for the closing report.
fn life_basis(l: &cagewear::cosim::Life) -> String {
    match (l.extrapolated, l.trend_epochs, l.hours_low, l.epoch) {
        (true, Some(n), Some(low), _) => format!(
            " (extrapolated from its trend over the last {n} epochs; 95 %: {low:.4} to {} h)",
            l.hours_high
                .map_or("unbounded".to_string(), |h| format!("{h:.4}"))
        ),
        (true, ..) => " (extrapolated)".to_string(),
        (false, .., Some(e)) => format!(" (reached in epoch {e})"),
        (false, ..) => " (reached)".to_string(),
    }
}

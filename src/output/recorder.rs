//! The recorder: one [`Sink`] that turns the fast loop's samples into frames and hands them to
//! the files the scenario's `[output]` asks for (`run.mcap`, `run.rrd`, `plots/`), and takes
//! the outer loop's epochs. Both the `dynamics` and the `run` commands record through it.

use super::frames::{Frame, FrameMaker};
use super::mcap::McapFile;
use super::plots;
use super::rerun::{EpochDone, RerunFile};
use crate::cosim::{CosimSummary, Progress};
use crate::dynamics::observe::{Sample, Sink, StepEvent};
use crate::geometry::at_speed::RestSurfaces;
use crate::model::Model;
use std::path::{Path, PathBuf};

/// Frames sent to the Rerun file at a time (columns amortise the logging cost).
const RERUN_BATCH: usize = 4096;

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error(transparent)]
    Mcap(#[from] super::mcap::McapError),
    #[error(transparent)]
    Rerun(#[from] super::rerun::RerunError),
    #[error(transparent)]
    Plot(#[from] plots::PlotError),
    #[error("{path}: {reason}")]
    Io { path: String, reason: String },
}

/// The fast-loop run being recorded.
#[derive(Debug, Clone)]
pub struct RunInfo {
    /// Wear epoch (0 for a lone fast-loop run).
    pub epoch: u32,
    /// The duty segment, when an epoch runs several (its plots get a folder of their own).
    pub segment: Option<String>,
    /// End of its start-up transient, s, on the run's own clock (which starts at zero).
    pub transient_end: f64,
    /// Shaft period, s (the plots' window is a number of revolutions).
    pub period: f64,
    /// Radial operating land clearance, m (the bound of the cage orbit plot).
    pub land_clearance_radial: f64,
    /// The radial load's direction at time 0, rad from +y (the plots show the ball there).
    pub load_angle_at_zero: f64,
}

pub struct Recorder {
    dir: PathBuf,
    mcap: Option<McapFile>,
    rerun: Option<RerunFile>,
    plots: bool,
    /// `output.plot_window_revolutions`.
    plot_window_revolutions: f64,
    thinning: Thinning,
    maker: FrameMaker,
    run: RunInfo,
    /// Simulated time recorded before the current run (`run_offset`) and in all, s.
    run_offset: f64,
    time_offset: f64,
    /// Frames not yet sent to the Rerun file.
    pending: Vec<Frame>,
    /// The current run's frames, for its plots.
    history: Vec<Frame>,
    /// The epoch of the first run recorded: its runs' plots are drawn as they end.
    first_epoch: Option<u32>,
    /// The ended runs of the latest later epoch, plotted when the recording finishes.
    last_epoch: Vec<PlotRun>,
    /// The first error met while recording samples (a [`Sink`] cannot return one); reported
    /// by the next call that can.
    failed: Option<RecordError>,
    written: Vec<PathBuf>,
}

/// Where a recording starts.
pub enum Start<'a> {
    /// A new recording.
    New,
    /// Going on with the recording of an interrupted run of the outer loop: the MCAP messages
    /// of its complete epochs are kept ([`McapFile::resume`]); its Rerun file is renamed
    /// `run.part-to-epoch-NNN.rrd` and a new `run.rrd` of the same recording continues it
    /// (open both: the viewer merges them).
    Resumed(&'a Progress),
}

impl Recorder {
    /// A recorder writing into `dir` what `model.output` asks for.
    pub fn create(
        dir: &Path,
        model: &Model,
        surfaces: &RestSurfaces,
        scenario_toml: &str,
        recording_id: &str,
        start: Start<'_>,
    ) -> Result<Self, RecordError> {
        let o = &model.output;
        let name = &model.name;
        let fresh = matches!(start, Start::New);
        let time_offset = match start {
            Start::New => 0.0,
            Start::Resumed(p) => p.records.iter().map(|r| r.simulated_time_s).sum(),
        };
        let mut written = Vec::new();
        let mcap = if o.mcap {
            let path = dir.join("run.mcap");
            written.push(path.clone());
            Some(match start {
                Start::New => McapFile::create(&path, name, scenario_toml)?,
                Start::Resumed(p) => McapFile::resume(&path, name, scenario_toml, p.records.len())?,
            })
        } else {
            None
        };
        let rerun = if o.rerun {
            let path = dir.join("run.rrd");
            if let (Start::Resumed(p), true) = (start, path.exists()) {
                let aside = dir.join(format!("run.part-to-epoch-{:03}.rrd", p.epoch));
                std::fs::rename(&path, &aside).map_err(|e| RecordError::Io {
                    path: path.display().to_string(),
                    reason: format!("cannot move aside for the resume: {e}"),
                })?;
                written.push(aside);
            }
            written.push(path.clone());
            Some(RerunFile::create(
                &path,
                model,
                surfaces,
                recording_id,
                fresh,
            )?)
        } else {
            None
        };
        let run = RunInfo {
            epoch: 0,
            segment: None,
            transient_end: 0.0,
            period: 0.0,
            land_clearance_radial: 0.0,
            load_angle_at_zero: 0.0,
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            mcap,
            rerun,
            plots: o.plots,
            plot_window_revolutions: o.plot_window_revolutions,
            thinning: Thinning::new(o.record_every_nth_sample),
            maker: FrameMaker::new(0, time_offset, 0.0),
            run,
            run_offset: time_offset,
            time_offset,
            pending: Vec::new(),
            history: Vec::new(),
            first_epoch: None,
            last_epoch: Vec::new(),
            failed: None,
            written,
        })
    }

    /// A fast-loop run is about to start.
    pub fn begin_run(&mut self, run: RunInfo) {
        self.run_offset = self.time_offset;
        self.thinning = self.thinning.fresh();
        self.maker = FrameMaker::new(run.epoch, self.time_offset, run.transient_end);
        self.run = run;
        self.history.clear();
    }

    /// The run ended after `simulated_time_s`: everything so far goes to disk. The first
    /// epoch's plots are drawn now (`plots/`, or `plots/epoch-NNN/[SEGMENT/]` in a wear run),
    /// a later epoch's kept for the end.
    pub fn end_run(&mut self, simulated_time_s: f64) -> Result<(), RecordError> {
        self.check()?;
        self.send_pending()?;
        if let Some(m) = &mut self.mcap {
            m.flush()?;
        }
        let ended = self.take_run();
        let first = *self.first_epoch.get_or_insert(ended.run.epoch);
        if ended.run.epoch == first {
            self.plot_run(&ended)?;
        } else {
            if self
                .last_epoch
                .first()
                .is_some_and(|r| r.run.epoch != ended.run.epoch)
            {
                self.last_epoch.clear();
            }
            self.last_epoch.push(ended);
        }
        self.time_offset += simulated_time_s;
        Ok(())
    }

    /// The current run's frames and what its plots need, taken.
    fn take_run(&mut self) -> PlotRun {
        PlotRun {
            run: self.run.clone(),
            stats_from: self.run_offset + self.run.transient_end,
            frames: std::mem::take(&mut self.history),
        }
    }

    /// A sink for a fast-loop run on another thread: it keeps the samples this recorder would
    /// record, with their pockets' peaks, until [`Recorder::replay`].
    pub fn detached(&self, run: RunInfo) -> RunBuffer {
        RunBuffer {
            run,
            thinning: self.thinning.fresh(),
            kept: Vec::new(),
        }
    }

    /// Record a detached run as if it had run here now, ended after `simulated_time_s`.
    pub fn replay(&mut self, buffer: RunBuffer, simulated_time_s: f64) -> Result<(), RecordError> {
        self.begin_run(buffer.run);
        for (sample, peaks) in &buffer.kept {
            let frame = self.maker.frame(sample, peaks);
            self.record_frame(frame)?;
        }
        self.end_run(simulated_time_s)
    }

    /// An epoch of the outer loop is done (`progress` holds its record last): its record on
    /// `/epoch`, its worn surfaces and figures on the wear-time timeline.
    pub fn epoch_done(&mut self, _model: &Model, progress: &Progress) -> Result<(), RecordError> {
        self.check()?;
        let Some(r) = progress.records.last() else {
            return Ok(());
        };
        if let Some(m) = &mut self.mcap {
            m.write(super::mcap::EPOCH_TOPIC, self.time_offset, r)?;
            m.flush()?;
        }
        if let Some(rr) = &mut self.rerun {
            rr.epoch(&EpochDone {
                record: r,
                sim_start: self.time_offset - r.simulated_time_s,
                sim_end: self.time_offset,
                surfaces: &progress.surfaces,
                pocket_depths: &progress.pocket_depths,
                land_depths: &progress.land_depths,
                onset: progress
                    .instability_onset
                    .as_ref()
                    .filter(|o| o.epoch == r.epoch),
            })?;
        }
        Ok(())
    }

    /// Close the files; with a wear run's `summary`, draw the last epoch's fast-loop plots and
    /// the plots against wear time and duty cycles ([`plots::epoch_plots`]). Returns every
    /// file and folder written.
    pub fn finish(
        mut self,
        summary: Option<&CosimSummary<'_>>,
    ) -> Result<Vec<PathBuf>, RecordError> {
        self.check()?;
        self.send_pending()?;
        if let Some(summary) = summary.filter(|s| !s.epochs.is_empty() && self.plots) {
            // The last epoch's runs, and a run that did not end (a failure).
            let mut last = std::mem::take(&mut self.last_epoch);
            if !self.history.is_empty() {
                last.push(self.take_run());
            }
            for run in &last {
                self.plot_run(run)?;
            }
            let files = plots::epoch_plots(&self.dir.join("plots").join("wear"), summary)?;
            self.written.extend(files);
        }
        if let Some(m) = self.mcap.take() {
            m.finish()?;
        }
        if let Some(r) = self.rerun.take() {
            r.finish()?;
        }
        Ok(self.written)
    }

    fn check(&mut self) -> Result<(), RecordError> {
        self.failed.take().map_or(Ok(()), Err)
    }

    fn send_pending(&mut self) -> Result<(), RecordError> {
        if let Some(r) = &mut self.rerun {
            r.frames(&self.pending)?;
        }
        self.pending.clear();
        Ok(())
    }

    fn plot_run(&mut self, ended: &PlotRun) -> Result<(), RecordError> {
        if !self.plots || ended.frames.is_empty() {
            return Ok(());
        }
        let run = &ended.run;
        let mut dir = match run.epoch {
            0 => self.dir.join("plots"),
            e => self.dir.join("plots").join(format!("epoch-{e:03}")),
        };
        if let Some(segment) = &run.segment {
            dir = dir.join(folder_name(segment));
        }
        plots::fast_loop_plots(
            &dir,
            &ended.frames,
            ended.stats_from,
            run.period,
            self.plot_window_revolutions,
            run.land_clearance_radial,
            run.load_angle_at_zero,
        )?;
        self.written.push(dir);
        Ok(())
    }

    fn record_frame(&mut self, frame: Frame) -> Result<(), RecordError> {
        if let Some(m) = &mut self.mcap {
            m.write_frame(&frame)?;
        }
        if self.plots {
            self.history.push(frame.clone());
        }
        if self.rerun.is_some() {
            self.pending.push(frame);
            if self.pending.len() >= RERUN_BATCH {
                self.send_pending()?;
            }
        }
        Ok(())
    }
}

/// An ended run's frames for its plots, with the time its statistics start from, s.
struct PlotRun {
    run: RunInfo,
    stats_from: f64,
    frames: Vec<Frame>,
}

/// A segment's name as a folder name: letters and digits kept (lower case), anything else a
/// hyphen.
fn folder_name(name: &str) -> String {
    let slug: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    let slug = slug.trim_matches('-');
    if slug.is_empty() {
        "segment".into()
    } else {
        slug.into()
    }
}

/// Which samples a recording keeps (every n-th, `output.record_every_nth_sample`), and each
/// pocket's largest force over the steps since the last kept one, N.
#[derive(Debug, Clone)]
struct Thinning {
    every: u64,
    seen: u64,
    pocket_peaks: Vec<f64>,
}

impl Thinning {
    fn new(every: u32) -> Self {
        Self {
            every: u64::from(every.max(1)),
            seen: 0,
            pocket_peaks: Vec::new(),
        }
    }

    /// The same thinning for a new run.
    fn fresh(&self) -> Self {
        Self {
            every: self.every,
            seen: 0,
            pocket_peaks: Vec::new(),
        }
    }

    /// The pockets' peaks since the last kept sample when this one is kept.
    fn keep(&mut self) -> Option<Vec<f64>> {
        self.seen += 1;
        ((self.seen - 1) % self.every == 0).then(|| {
            let peaks = self.pocket_peaks.clone();
            self.pocket_peaks.iter_mut().for_each(|p| *p = 0.0);
            peaks
        })
    }

    fn step(&mut self, event: &StepEvent<'_>) {
        self.pocket_peaks.resize(event.pockets.len(), 0.0);
        for (peak, pocket) in self.pocket_peaks.iter_mut().zip(event.pockets) {
            *peak = peak.max(pocket.load);
        }
    }
}

/// A fast-loop run recorded on another thread ([`Recorder::detached`]): the samples to be
/// recorded and their pockets' peaks.
pub struct RunBuffer {
    run: RunInfo,
    thinning: Thinning,
    kept: Vec<(Sample, Vec<f64>)>,
}

impl Sink for RunBuffer {
    fn record(&mut self, sample: &Sample) {
        if let Some(peaks) = self.thinning.keep() {
            self.kept.push((sample.clone(), peaks));
        }
    }

    fn wants_steps(&self) -> bool {
        true
    }

    fn accepted_step(&mut self, event: &StepEvent<'_>) {
        self.thinning.step(event);
    }
}

impl Sink for Recorder {
    fn record(&mut self, sample: &Sample) {
        if self.failed.is_some() {
            return;
        }
        let Some(peaks) = self.thinning.keep() else {
            return;
        };
        let frame = self.maker.frame(sample, &peaks);
        if let Err(e) = self.record_frame(frame) {
            self.failed = Some(e);
        }
    }

    /// Every step (the contact evaluation it needs is made once for all the observers that
    /// ask, and the stability observer always does): the pockets' peak forces between frames.
    fn wants_steps(&self) -> bool {
        true
    }

    fn accepted_step(&mut self, event: &StepEvent<'_>) {
        self.thinning.step(event);
    }
}

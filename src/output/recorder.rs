//! The recorder: one [`Sink`] that turns the fast loop's samples into frames and hands them to
//! the files the scenario's `[output]` asks for (`run.mcap`, `run.rrd`, `plots/`), and takes
//! the outer loop's epochs. Both the `dynamics` and the `run` commands record through it.

use super::frames::{Frame, FrameMaker};
use super::mcap::McapFile;
use super::plots;
use super::rerun::{EpochDone, RerunFile};
use crate::cosim::{EpochRecord, Onset, Progress};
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
#[derive(Debug, Clone, Copy)]
pub struct RunInfo {
    /// Wear epoch (0 for a lone fast-loop run).
    pub epoch: u32,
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
    /// Each pocket's largest force over the steps since the last recorded frame, N.
    pocket_peaks: Vec<f64>,
    /// Record every n-th sample (`output.record_every_nth_sample`); samples seen this run.
    every: u64,
    seen: u64,
    maker: FrameMaker,
    run: RunInfo,
    /// Simulated time recorded before the current run (`run_offset`) and in all, s.
    run_offset: f64,
    time_offset: f64,
    /// Frames not yet sent to the Rerun file.
    pending: Vec<Frame>,
    /// The current run's frames, for its plots.
    history: Vec<Frame>,
    plotted_first: bool,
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
                Start::Resumed(_) => McapFile::resume(&path, name, scenario_toml, time_offset)?,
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
            pocket_peaks: Vec::new(),
            every: u64::from(o.record_every_nth_sample.max(1)),
            seen: 0,
            maker: FrameMaker::new(0, time_offset, 0.0),
            run,
            run_offset: time_offset,
            time_offset,
            pending: Vec::new(),
            history: Vec::new(),
            plotted_first: false,
            failed: None,
            written,
        })
    }

    /// A fast-loop run is about to start.
    pub fn begin_run(&mut self, run: RunInfo) {
        self.run = run;
        self.run_offset = self.time_offset;
        self.seen = 0;
        self.maker = FrameMaker::new(run.epoch, self.time_offset, run.transient_end);
        self.history.clear();
    }

    /// The run ended after `simulated_time_s`: everything so far goes to disk. The first run's
    /// plots are drawn now (`plots/`, or `plots/epoch-NNN/` in a wear run).
    pub fn end_run(&mut self, simulated_time_s: f64) -> Result<(), RecordError> {
        self.check()?;
        self.send_pending()?;
        if let Some(m) = &mut self.mcap {
            m.flush()?;
        }
        if !self.plotted_first {
            self.plot_run()?;
            self.plotted_first = true;
        }
        self.time_offset += simulated_time_s;
        Ok(())
    }

    /// An epoch of the outer loop is done (`progress` holds its record last): its record on
    /// `/epoch`, its worn surfaces and figures on the wear-time timeline.
    pub fn epoch_done(&mut self, _model: &Model, progress: &Progress) -> Result<(), RecordError> {
        self.check()?;
        let Some(r) = progress.records.last() else {
            return Ok(());
        };
        if let Some(m) = &mut self.mcap {
            m.write("/epoch", self.time_offset, r)?;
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

    /// Close the files; with `records` (a wear run), draw the last epoch's fast-loop plots and
    /// the plots against wear time (with the instability `onset` marked). Returns every file
    /// and folder written.
    pub fn finish(
        mut self,
        records: &[EpochRecord],
        onset: Option<&Onset>,
    ) -> Result<Vec<PathBuf>, RecordError> {
        self.check()?;
        self.send_pending()?;
        if !records.is_empty() && self.plots {
            if self.run.epoch > 0 && !self.history.is_empty() && self.plotted_first {
                self.plot_run()?;
            }
            let files = plots::epoch_plots(&self.dir.join("plots").join("wear"), records, onset)?;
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

    fn plot_run(&mut self) -> Result<(), RecordError> {
        if !self.plots || self.history.is_empty() {
            return Ok(());
        }
        let dir = match self.run.epoch {
            0 => self.dir.join("plots"),
            e => self.dir.join("plots").join(format!("epoch-{e:03}")),
        };
        plots::fast_loop_plots(
            &dir,
            &self.history,
            self.run_offset + self.run.transient_end,
            self.run.period,
            self.plot_window_revolutions,
            self.run.land_clearance_radial,
            self.run.load_angle_at_zero,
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

impl Sink for Recorder {
    fn record(&mut self, sample: &Sample) {
        self.seen += 1;
        if self.failed.is_some() || (self.seen - 1) % self.every != 0 {
            return;
        }
        let frame = self.maker.frame(sample, &self.pocket_peaks);
        self.pocket_peaks.iter_mut().for_each(|p| *p = 0.0);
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
        self.pocket_peaks.resize(event.pockets.len(), 0.0);
        for (peak, pocket) in self.pocket_peaks.iter_mut().zip(event.pockets) {
            *peak = peak.max(pocket.load);
        }
    }
}

//! An epoch's fast loops: one at the segment the clock is in, or one at each segment of the
//! cycle, run side by side on rayon's threads (each segment's loop is independent: its own
//! operating point on the same worn surfaces).
//!
//! Each loop continues its segment's motion from the last epoch when there is one (the
//! operating point has not changed, only the geometry a little), and restarts from the
//! quasi-static equilibrium of the segment's operating point when there is none. The run's
//! clock and worn volumes start at 0.
//!
//! The output files are written by one observer that is not shared between threads: loops run
//! side by side record into detached sinks ([`super::Detached`]) handed back to it one by one
//! in the cycle's order, so the files read as if the segments had run one after the other.

use super::{CosimError, Observer, Progress, Segment};
use crate::dynamics::observe::Sink;
use crate::dynamics::{RunReport, Setup, State};
use crate::model::Model;
use crate::observed::run_observed;
use crate::stability::Stability;
use crate::wear::map::WearMapSink;
use crate::wear::rates::WearRates;
use rayon::prelude::*;

/// One fast loop of an epoch.
pub(super) struct Run<'a> {
    /// What its end state is kept under for the next epoch: the segment's index in the
    /// flattened duty cycle (in order: a segment met again in the next cycle restarts from its
    /// quasi-static state) or in the cycle (cycle-averaged).
    pub key: usize,
    /// The segment's index in the cycle (its share of the worn volume is kept there).
    pub cycle_index: usize,
    pub segment: &'a Segment,
    /// Its weight in the epoch's removal: its share of the cycle's time (1 in order).
    pub weight: f64,
}

/// What a fast loop leaves for the slow step.
pub(super) struct FastLoop {
    pub key: usize,
    pub cycle_index: usize,
    pub name: String,
    pub weight: f64,
    /// The operating (at speed) diametral land clearance it ran with, opened by what the guide
    /// measures beyond the designed one (its wear, a worn guide file's own opening), m.
    pub land_clearance: f64,
    pub report: RunReport,
    pub end: State,
    pub rates: WearRates,
    pub converged: bool,
    pub stability: Stability,
    pub maps: WearMapSink,
}

/// The epoch's fast loops, in the order of `runs`: on this thread into the observer's sink
/// when there is one, side by side into detached sinks when there are several. A failure
/// names its segment; the loops before it in the cycle's order are handed to the observer
/// first.
pub(super) fn fast_loops(
    model: &Model,
    progress: &Progress,
    runs: &[Run<'_>],
    epoch: u32,
    observer: &mut dyn Observer,
) -> Result<Vec<FastLoop>, CosimError> {
    let revolutions = model.run.revolutions;
    if let [run] = runs {
        let (setup, start) = prepare(model, progress, run, epoch)?;
        let sink = observer.fast_loop(epoch, &setup, revolutions);
        let fast = fast_loop(model, &setup, &start, run, epoch, sink);
        if let Ok(f) = &fast {
            observer
                .fast_loop_done(f.report.simulated_time_s)
                .map_err(io)?;
        }
        return fast.map(|f| vec![f]);
    }
    let prepared: Vec<(Setup, State)> = runs
        .par_iter()
        .map(|run| prepare(model, progress, run, epoch))
        .collect::<Result<_, _>>()?;
    let sinks: Vec<Box<dyn super::Detached>> = runs
        .iter()
        .zip(&prepared)
        .map(|(run, (setup, _))| observer.detached(epoch, &run.segment.name, setup, revolutions))
        .collect();
    let done: Vec<(Result<FastLoop, CosimError>, Box<dyn super::Detached>)> = runs
        .par_iter()
        .zip(prepared)
        .zip(sinks)
        .map(|((run, (setup, start)), mut sink)| {
            let fast = fast_loop(model, &setup, &start, run, epoch, &mut *sink);
            (fast, sink)
        })
        .collect();
    let mut fast = Vec::with_capacity(runs.len());
    for (outcome, sink) in done {
        match outcome {
            Ok(f) => {
                observer
                    .replay(sink, f.report.simulated_time_s)
                    .map_err(io)?;
                fast.push(f);
            }
            Err(e) => {
                // What the failed loop recorded up to its failure is written too; the
                // failure is the error reported.
                let _ = observer.replay(sink, 0.0);
                return Err(e);
            }
        }
    }
    Ok(fast)
}

fn io(reason: String) -> CosimError {
    CosimError::Io {
        path: "output files".into(),
        reason,
    }
}

/// The setup and start state of `run` on the current (worn) surfaces.
fn prepare(
    model: &Model,
    progress: &Progress,
    run: &Run<'_>,
    epoch: u32,
) -> Result<(Setup, State), CosimError> {
    let last = progress.ends.iter().find(|e| e.key == run.key);
    // The cage grows at the speed it ran at in the last epoch when the motion continues.
    let cage_speed = last.map(|e| e.cage_speed_rad_s);
    let setup = Setup::with_surfaces(
        model,
        &run.segment.operating,
        &progress.surfaces,
        cage_speed,
    )
    .map_err(|source| CosimError::Dynamics {
        epoch,
        segment: run.segment.name.clone(),
        source,
    })?;
    let mut start = last.map_or_else(|| setup.start.clone(), |e| e.state.clone());
    start.time = 0.0;
    start.wear = crate::dynamics::state::Wear::zero(model.balls.count);
    Ok((setup, start))
}

/// Run one fast loop from `start` on `setup` into `sink`.
fn fast_loop(
    model: &Model,
    setup: &Setup,
    start: &State,
    run: &Run<'_>,
    epoch: u32,
    sink: &mut dyn Sink,
) -> Result<FastLoop, CosimError> {
    let observed = run_observed(model, setup, start, model.run.revolutions, sink);
    let (report, end) = observed.outcome.map_err(|source| CosimError::Dynamics {
        epoch,
        segment: run.segment.name.clone(),
        source,
    })?;
    Ok(FastLoop {
        key: run.key,
        cycle_index: run.cycle_index,
        name: run.segment.name.clone(),
        weight: run.weight,
        land_clearance: setup.land_clearance,
        report,
        end,
        rates: observed.wear.rates(),
        converged: observed.wear.convergence().converged,
        stability: observed.stability.stability(),
        maps: observed.maps,
    })
}

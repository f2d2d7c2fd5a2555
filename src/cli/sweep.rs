//! `sweep`: the cases of a sweep file ([`cagewear::sweep`]), run in parallel with rayon (or one
//! shard of them, for a job array), each by the `dynamics` or `run` command's own code into its
//! folder; then the results tables and plots.

use super::{Failure, dynamics, run, say_written};
use cagewear::scenario::LoadedScenario;
use cagewear::sweep::{
    self, Outcome, PlanRecord, RunId, RunStatus, Shard, Sweep, SweepCommand, read_json, write_json,
};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::path::Path;
use std::time::Instant;

pub struct Options {
    pub jobs: Option<usize>,
    pub shard: Option<Shard>,
    pub collect: bool,
    pub quiet: bool,
}

fn io(e: sweep::SweepError) -> Failure {
    Failure::run(e)
}

pub fn sweep(path: &Path, out: &Path, options: &Options) -> Result<(), Failure> {
    let sweep = Sweep::load(path).map_err(Failure::input)?;
    // Every run resolved and validated before any runs (as `--set` is).
    let loaded = sweep.resolve().map_err(Failure::input)?;
    if sweep.command == SweepCommand::Dynamics {
        for (run, l) in sweep.runs().into_iter().zip(&loaded) {
            dynamics::revolutions(l, sweep.revolutions).map_err(|f| {
                Failure::input(format!(
                    "{}: revolutions: case {:04} ({}): {}",
                    path.display(),
                    run.case,
                    sweep.case_label(run.case),
                    f.message
                ))
            })?;
        }
    }
    let jobs = match options.jobs {
        Some(0) => return Err(Failure::input("--jobs 0: at least 1")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    check_plan(&sweep, out, !options.collect)?;
    if options.collect {
        return collect(&sweep, out, true);
    }
    let runs = sweep.runs();
    let mine: Vec<(RunId, &LoadedScenario)> = runs
        .iter()
        .copied()
        .zip(&loaded)
        .filter(|(run, _)| options.shard.is_none_or(|s| s.takes(sweep.run_index(*run))))
        .collect();
    let finished = |run: RunId| sweep.run_dir(out, run).join("status.json").exists();
    // A finished run must have run the scenario this sweep resolves for it now (the base
    // file or a mesh it names may have changed since).
    for (run, loaded) in mine.iter().filter(|(run, _)| finished(*run)) {
        let path = sweep.run_dir(out, *run).join("scenario.resolved.toml");
        let now = super::resolved_scenario(loaded)?;
        if std::fs::read_to_string(&path).ok().as_deref() != Some(now.as_str()) {
            return Err(Failure::input(format!(
                "{} differs from the scenario this sweep resolves for case {:04} now (has the base scenario changed?): give another --out, or remove the case's folder to run it again",
                path.display(),
                run.case
            )));
        }
    }
    let todo: Vec<(RunId, &LoadedScenario)> = mine
        .iter()
        .copied()
        .filter(|(run, _)| !finished(*run))
        .collect();
    // Each case's record, from this thread (replicates run at once would race for it).
    let mut cases: Vec<usize> = mine.iter().map(|(r, _)| r.case).collect();
    cases.dedup();
    for case in cases {
        write_json(
            &sweep.case_dir(out, case).join("case.json"),
            &sweep.case_record(out, case),
        )
        .map_err(io)?;
    }
    let shard_text = options
        .shard
        .map(|s| format!(" (shard {}/{})", s.index, s.count))
        .unwrap_or_default();
    say!(
        "sweep {}: {} case(s) x {} replicate(s) = {} run(s){shard_text}: {} finished earlier, {} to run on {} thread(s)",
        path.display(),
        sweep.case_count(),
        sweep.replicates,
        runs.len(),
        mine.len() - todo.len(),
        todo.len(),
        jobs.min(todo.len().max(1))
    );
    let bar = progress_bar(options.quiet, todo.len() as u64);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Failure::run(format!("cannot start {jobs} threads: {e}")))?;
    let wall = Instant::now();
    let statuses: Vec<Result<RunStatus, Failure>> = pool.install(|| {
        todo.par_iter()
            .map(|(run, loaded)| {
                let status = run_one(&sweep, out, *run, loaded)?;
                let what = match &status.error {
                    None => format!("done in {:.1} s", status.wall_time_s),
                    Some(e) => format!(
                        "FAILED after {:.1} s: {}",
                        status.wall_time_s,
                        e.lines().next().unwrap_or_default()
                    ),
                };
                let replicate = if sweep.replicates > 1 {
                    format!(" replicate {}", run.replicate)
                } else {
                    String::new()
                };
                bar.suspend(|| {
                    say!(
                        "case {:04}{replicate} ({}): {what}",
                        run.case,
                        sweep.case_label(run.case)
                    )
                });
                bar.inc(1);
                Ok(status)
            })
            .collect()
    });
    bar.finish_and_clear();
    let statuses: Vec<RunStatus> = statuses.into_iter().collect::<Result<_, _>>()?;
    let failed = statuses
        .iter()
        .filter(|s| s.status == Outcome::Failed)
        .count();
    say!(
        "ran {} run(s) in {:.1} s wall{}",
        statuses.len(),
        wall.elapsed().as_secs_f64(),
        if failed > 0 {
            format!(", {failed} failed (recorded; the table's status column says which)")
        } else {
            String::new()
        }
    );
    match options.shard {
        Some(_) => {
            say!(
                "shard done; when every shard is, build the tables with: cagewear sweep {} --out {} --collect",
                path.display(),
                out.display()
            );
            Ok(())
        }
        None => collect(&sweep, out, false),
    }
}

/// `DIR/sweep.json`: written on the first start (`start`), and a later start (a rerun,
/// another shard) or the collect step must find the same plan there.
fn check_plan(sweep: &Sweep, out: &Path, start: bool) -> Result<(), Failure> {
    let plan = sweep.plan(out);
    let path = out.join("sweep.json");
    match read_json::<PlanRecord>(&path).map_err(io)? {
        Some(existing) if existing == plan => Ok(()),
        Some(_) => Err(Failure::input(format!(
            "--out {} holds another sweep ({} differs from this sweep file's cases); give another --out (nothing is overwritten)",
            out.display(),
            path.display()
        ))),
        None if start => write_json(&path, &plan).map_err(io),
        None => Err(Failure::input(format!(
            "--out {}: no sweep has started there ({} is absent); run the sweep (or its shards) first",
            out.display(),
            path.display()
        ))),
    }
}

fn progress_bar(quiet: bool, runs: u64) -> ProgressBar {
    let target = if quiet {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let bar = ProgressBar::with_draw_target(Some(runs), target);
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>6} [{bar:30}] {pos}/{len} runs ({elapsed} elapsed, about {eta} left)",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_prefix("sweep");
    bar
}

/// Run one case (or replicate) into its folder with the `dynamics` or `run` command's code,
/// quietly; a failure, numerical or a panic, is recorded in its `status.json`, which is
/// written last. `Err` only when the status cannot be written.
fn run_one(
    sweep: &Sweep,
    out: &Path,
    run: RunId,
    loaded: &LoadedScenario,
) -> Result<RunStatus, Failure> {
    let dir = sweep.run_dir(out, run);
    let wall = Instant::now();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match sweep.command {
        SweepCommand::Dynamics => dynamics::dynamics(loaded, &dir, sweep.revolutions, true, false),
        SweepCommand::Run => {
            // A run killed mid-way goes on from its last complete epoch.
            let resume = dir.join("checkpoint.json").exists();
            run::run(loaded, &dir, resume, true, false)
        }
    }));
    let error = match result {
        Ok(Ok(())) => None,
        Ok(Err(failure)) => Some(failure.message),
        Err(panic) => Some(format!(
            "panicked: {}",
            panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("(no message)")
        )),
    };
    let status = RunStatus {
        case: run.case,
        replicate: run.replicate,
        seed: sweep.seed_of(run),
        status: if error.is_none() {
            Outcome::Done
        } else {
            Outcome::Failed
        },
        error,
        wall_time_s: wall.elapsed().as_secs_f64(),
    };
    write_json(&dir.join("status.json"), &status).map_err(io)?;
    Ok(status)
}

/// The tables and plots from the case folders. `alone`: the `--collect` step, which says
/// which runs are missing and then exits 1.
fn collect(sweep: &Sweep, out: &Path, alone: bool) -> Result<(), Failure> {
    let done = sweep.collect(out).map_err(io)?;
    for note in &done.notes {
        say!("{note}");
    }
    say!(
        "results: {} run(s), {} failed, {} missing",
        done.runs,
        done.failed,
        done.missing
    );
    say_written(&done.written);
    if done.missing > 0 {
        return Err(Failure::run(format!(
            "{} of {} run(s) have no status.json under {} (not run yet, or killed){}; the table marks them missing",
            done.missing,
            done.runs,
            out.join("cases").display(),
            if alone {
                ": run the missing shards (or the sweep without --shard), then --collect again"
            } else {
                ""
            }
        )));
    }
    Ok(())
}

//! Sweeps: many runs of one base scenario, the cases the product of the sweep file's axes,
//! each case optionally run as several replicates from perturbed starts. This module holds
//! what does not run anything: the sweep file ([`file`]), the cases and their overrides, the
//! seeds, where each run writes, the records a sweep leaves ([`PlanRecord`], [`CaseRecord`],
//! [`RunStatus`]), and, from the case folders, the results tables and statistics ([`table`])
//! and the plots ([`plots`]). The command line runs the cases (in parallel, or one shard of
//! them) with the `dynamics` and `run` commands' own code.
//!
//! ## The sweep file
//!
//! ```toml
//! base = "../reference.toml"          # the base scenario, relative to the sweep file
//! command = "dynamics"                # or "run" (the wear co-simulation)
//! revolutions = 200                   # dynamics only (default: the scenario's run.revolutions)
//! replicates = 4                      # optional: runs per case from perturbed starts
//! replicate_perturbation_nm = 5       # optional, with replicates (default 5 nm)
//! seed = 0                            # optional, with replicates: seeds every replicate's seed
//! plots = ["cage.whirl_ratio"]        # optional: metrics (summary key paths) to plot
//! [axes]                              # the cases are the product of the axes, in this order
//! "operating.radial_load_n" = [0, 100, 250, 500]
//! "cage.pocket.clearance_mm" = { from = 0.25, to = 0.6, steps = 3 }
//! "cage friction" = { keys = ["ball_pocket.friction_coefficient", "cage_land.friction_coefficient"], values = [0.05, 0.15] }
//! [set]                               # fixed overrides for every case
//! "output.rerun" = false
//! ```
//!
//! Cases are numbered in the product's order, the last axis varying fastest. Each case's
//! overrides are `[set]` then its axis values, applied as `--set` applies them; every case is
//! resolved and validated before any runs ([`Sweep::resolve`]).
//!
//! ## Replicates and seeds
//!
//! With `replicates = N` (N >= 2) each case runs N times, replicate `r` with
//! `run.ball_start_perturbation_nm` = the sweep's `replicate_perturbation_nm` and
//! `run.ball_start_perturbation_seed` = [`replicate_seed`]`(seed, case, r)`: the first output of
//! ChaCha8 seeded with the sweep's seed on stream `case * 2^32 + r`, its top 63 bits (so it is a
//! TOML integer). Every replicate is perturbed, so the N are alike draws; the seeds are
//! written into each case's `case.json` and each replicate's resolved scenario.
//!
//! ## The output folder
//!
//! `DIR/sweep.json` (the plan: axes, runs and their overrides; a rerun with another plan is
//! refused), `DIR/cases/NNNN/case.json` (the case's axis values, overrides and seeds), the
//! run's files in `DIR/cases/NNNN/` (or `DIR/cases/NNNN/replicate-RR/` with replicates: the
//! resolved scenario, `summary.json`, `failure.json` when it failed) and last its
//! `status.json`; a run with a `status.json` is finished and a rerun skips it. Then
//! `DIR/results.csv`, `DIR/results-by-case.csv` (with replicates) and `DIR/plots/`.

pub mod file;
pub mod plots;
pub mod table;

use crate::geometry::at_speed::CageSurfaces;
use crate::model::Model;
use crate::scenario::{self, LoadedScenario};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("cannot read sweep file `{path}`: {reason}")]
    Read { path: String, reason: String },
    /// Not a sweep document: TOML syntax, an unknown or missing key, a value of the wrong type.
    #[error("{at}: {message}")]
    Parse { at: String, message: String },
    /// A value that parses but is not valid.
    #[error("{at}: {key} = {value}: {valid}")]
    Invalid {
        at: String,
        key: String,
        value: String,
        valid: String,
    },
    /// Cases that are not valid scenarios.
    #[error(
        "{path}: {} of {total} case(s) are not valid scenarios (the sweep applies [set] and each case's axis values as --set does):\n{}",
        .problems.len(),
        .problems.join("\n")
    )]
    Cases {
        path: String,
        total: usize,
        problems: Vec<String>,
    },
    #[error("{path}: {reason}")]
    Io { path: String, reason: String },
}

/// What each case runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepCommand {
    /// The fast loop (`cagewear dynamics`).
    Dynamics,
    /// The wear co-simulation (`cagewear run`).
    Run,
}

/// One value of an axis: its TOML text (what the override gives `--set`) and the value.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisValue {
    pub text: String,
    pub value: toml::Value,
}

impl AxisValue {
    /// The value written as `raw` (TOML); the error gives the text and why.
    pub fn from_toml_text(raw: &str) -> Result<Self, (String, String)> {
        match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
            Ok(mut t) if t.len() == 1 => match t.remove("v") {
                Some(value) => Ok(Self {
                    text: raw.to_string(),
                    value,
                }),
                None => Err((raw.to_string(), "one TOML value".to_string())),
            },
            _ => Err((
                raw.to_string(),
                "one TOML value (a number, a quoted string, true or false, a table)".to_string(),
            )),
        }
    }

    /// A number, written as Rust writes it shortest (a TOML float).
    pub fn number_value(x: f64) -> Self {
        Self {
            text: format!("{x:?}"),
            value: toml::Value::Float(x),
        }
    }

    pub fn number(&self) -> Option<f64> {
        match self.value {
            toml::Value::Integer(i) => Some(i as f64),
            toml::Value::Float(x) => Some(x),
            _ => None,
        }
    }

    /// As a table cell or a plot label shows it: a string without its quotes.
    pub fn label(&self) -> String {
        match &self.value {
            toml::Value::String(s) => s.clone(),
            _ => self.text.clone(),
        }
    }
}

/// One axis: its name (the scenario key, or a name for several keys set alike) and values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub name: String,
    pub keys: Vec<String>,
    pub values: Vec<AxisValue>,
}

/// A sweep file, read and checked ([`file::load`]).
#[derive(Debug, Clone)]
pub struct Sweep {
    pub path: PathBuf,
    /// The base scenario, resolved against the sweep file's folder.
    pub base: PathBuf,
    pub description: String,
    pub command: SweepCommand,
    pub revolutions: Option<f64>,
    pub replicates: u32,
    /// Of each replicate's start (0 without replicates), nm.
    pub perturbation_nm: f64,
    pub seed: u64,
    /// Summary key paths to plot.
    pub metrics: Vec<String>,
    pub axes: Vec<Axis>,
    /// `[set]` as `key=value` assignments, in file order.
    pub set: Vec<String>,
}

/// The metrics plotted when the sweep file lists none.
pub fn default_metrics(command: SweepCommand) -> Vec<String> {
    let list: &[&str] = match command {
        SweepCommand::Dynamics => &[
            "cage.whirl_ratio",
            "cage.land_force_mean_n",
            "cage.pocket_force_peak_n",
            "power_loss_w.total",
            "wear_rates_m3_s.cage_total",
        ],
        SweepCommand::Run => &[
            "life.hours",
            "epochs.first.stability.whirl_ratio",
            "epochs.first.stability.land_force_mean_n",
            "epochs.first.stability.pocket_force_peak_n",
            "epochs.first.wear_rates_m3_s.cage_total",
        ],
    };
    list.iter().map(|s| s.to_string()).collect()
}

/// One run of a sweep: a case and one of its replicates (0 without replicates).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunId {
    pub case: usize,
    pub replicate: u32,
}

/// The seed of replicate `replicate` of case `case` in a sweep seeded with `sweep_seed`.
pub fn replicate_seed(sweep_seed: u64, case: usize, replicate: u32) -> u64 {
    let mut rng = ChaCha8Rng::seed_from_u64(sweep_seed);
    rng.set_stream(((case as u64) << 32) | u64::from(replicate));
    rng.next_u64() >> 1
}

/// Load, override and validate a scenario, and read and validate the cage meshes its model
/// names (or generates): what every command does with its scenario before any work, and what
/// a sweep does with each of its cases.
pub fn load_scenario(path: &Path, overrides: &[String]) -> Result<LoadedScenario, String> {
    let loaded = scenario::load(path, overrides).map_err(|e| e.to_string())?;
    CageSurfaces::as_made(&Model::from_loaded(&loaded)).map_err(|e| e.to_string())?;
    Ok(loaded)
}

impl Sweep {
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        file::load(path)
    }

    pub fn case_count(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// The index into each axis's values of case `case` (the last axis varying fastest).
    pub fn levels(&self, case: usize) -> Vec<usize> {
        let mut rest = case;
        let mut levels = vec![0; self.axes.len()];
        for (k, axis) in self.axes.iter().enumerate().rev() {
            levels[k] = rest % axis.values.len();
            rest /= axis.values.len();
        }
        levels
    }

    /// Every run, case by case, replicates in turn.
    pub fn runs(&self) -> Vec<RunId> {
        (0..self.case_count())
            .flat_map(|case| (0..self.replicates).map(move |replicate| RunId { case, replicate }))
            .collect()
    }

    /// The run's place in [`Sweep::runs`] (what a shard takes modulo its count).
    pub fn run_index(&self, run: RunId) -> usize {
        run.case * self.replicates as usize + run.replicate as usize
    }

    /// The seed of a run's start perturbation; none without replicates.
    pub fn seed_of(&self, run: RunId) -> Option<u64> {
        (self.replicates > 1).then(|| replicate_seed(self.seed, run.case, run.replicate))
    }

    /// The case's axis values, `name = value` joined.
    pub fn case_label(&self, case: usize) -> String {
        self.axes
            .iter()
            .zip(self.levels(case))
            .map(|(a, l)| format!("{} = {}", a.name, a.values[l].label()))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The case's axis assignments (each key of each axis), after `[set]`.
    pub fn case_overrides(&self, case: usize) -> Vec<String> {
        let mut all = self.set.clone();
        for (axis, level) in self.axes.iter().zip(self.levels(case)) {
            for key in &axis.keys {
                all.push(format!("{key}={}", axis.values[level].text));
            }
        }
        all
    }

    /// Every override of a run: the case's, then its replicate's perturbation.
    pub fn overrides(&self, run: RunId) -> Vec<String> {
        let mut all = self.case_overrides(run.case);
        if let Some(seed) = self.seed_of(run) {
            all.push(format!(
                "run.ball_start_perturbation_nm={:?}",
                self.perturbation_nm
            ));
            all.push(format!("run.ball_start_perturbation_seed={seed}"));
        }
        all
    }

    /// Load, override and validate every run's scenario (and read and validate the cage
    /// meshes its model names, as the command line does), before anything runs. One entry a
    /// run, in [`Sweep::runs`] order; the error lists every invalid case.
    pub fn resolve(&self) -> Result<Vec<LoadedScenario>, SweepError> {
        let check = |overrides: &[String]| load_scenario(&self.base, overrides);
        let shown = self.path.display().to_string();
        // The base with [set] first: a problem there is every case's.
        check(&self.set).map_err(|e| SweepError::Cases {
            path: shown.clone(),
            total: self.case_count(),
            problems: vec![format!("  the base scenario with [set]: {e}")],
        })?;
        let mut loaded = Vec::new();
        let mut problems = Vec::new();
        let mut failed_case = None;
        for run in self.runs() {
            if failed_case == Some(run.case) {
                continue;
            }
            match check(&self.overrides(run)) {
                Ok(l) => loaded.push(l),
                Err(e) => {
                    failed_case = Some(run.case);
                    problems.push(format!(
                        "  case {:04} ({}): {}",
                        run.case,
                        self.case_label(run.case),
                        e.replace('\n', "\n    ")
                    ));
                }
            }
        }
        if problems.is_empty() {
            Ok(loaded)
        } else {
            Err(SweepError::Cases {
                path: shown,
                total: self.case_count(),
                problems,
            })
        }
    }

    /// `DIR/cases/NNNN`.
    pub fn case_dir(&self, out: &Path, case: usize) -> PathBuf {
        out.join("cases").join(format!("{case:04}"))
    }

    /// Where a run writes: its case's folder, or with replicates `replicate-RR` in it.
    pub fn run_dir(&self, out: &Path, run: RunId) -> PathBuf {
        let dir = self.case_dir(out, run.case);
        if self.replicates > 1 {
            dir.join(format!("replicate-{:02}", run.replicate))
        } else {
            dir
        }
    }

    /// What `sweep.json` records.
    pub fn plan(&self, out: &Path) -> PlanRecord {
        let relative = |p: PathBuf| {
            p.strip_prefix(out)
                .map(Path::to_path_buf)
                .unwrap_or(p)
                .display()
                .to_string()
        };
        PlanRecord {
            base_scenario_name: self
                .base
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().to_string()),
            command: self.command,
            revolutions: self.revolutions,
            replicates: self.replicates,
            replicate_perturbation_nm: self.perturbation_nm,
            axes: self
                .axes
                .iter()
                .map(|a| AxisRecord {
                    name: a.name.clone(),
                    keys: a.keys.clone(),
                    values: a.values.iter().map(|v| v.text.clone()).collect(),
                })
                .collect(),
            set: self.set.clone(),
            runs: self
                .runs()
                .into_iter()
                .map(|run| RunRecord {
                    case: run.case,
                    replicate: run.replicate,
                    seed: self.seed_of(run),
                    directory: relative(self.run_dir(out, run)),
                    overrides: self.overrides(run),
                })
                .collect(),
        }
    }

    /// What a case's `case.json` records.
    pub fn case_record(&self, out: &Path, case: usize) -> CaseRecord {
        CaseRecord {
            case,
            axes: self
                .axes
                .iter()
                .zip(self.levels(case))
                .map(|(a, l)| (a.name.clone(), a.values[l].label()))
                .collect(),
            overrides: self.case_overrides(case),
            replicate_perturbation_nm: self.perturbation_nm,
            replicates: (0..self.replicates)
                .map(|replicate| {
                    let run = RunId { case, replicate };
                    ReplicateRecord {
                        replicate,
                        seed: self.seed_of(run),
                        directory: self
                            .run_dir(out, run)
                            .strip_prefix(self.case_dir(out, case))
                            .map(|p| p.display().to_string())
                            .unwrap_or_default(),
                    }
                })
                .collect(),
        }
    }
}

/// What [`Sweep::collect`] made.
#[derive(Debug, Clone)]
pub struct Collected {
    pub runs: usize,
    pub failed: usize,
    /// Runs without a `status.json` (not run yet, or killed).
    pub missing: usize,
    pub written: Vec<PathBuf>,
    /// Metrics that could not be plotted, and why.
    pub notes: Vec<String>,
}

impl Sweep {
    /// The results tables and plots from the run folders under `out`.
    pub fn collect(&self, out: &Path) -> Result<Collected, SweepError> {
        let rows = table::read_rows(self, out)?;
        let mut written = vec![out.join("results.csv")];
        table::write_results(self, &rows, &written[0])?;
        if self.replicates > 1 {
            let path = out.join("results-by-case.csv");
            table::write_by_case(self, &rows, &path)?;
            written.push(path);
        }
        let (plots, notes) = plots::write_plots(self, &rows, &out.join("plots"))?;
        written.extend(plots);
        Ok(Collected {
            runs: rows.len(),
            failed: rows.iter().filter(|r| r.status == "failed").count(),
            missing: rows.iter().filter(|r| r.status == "missing").count(),
            written,
            notes,
        })
    }
}

/// `DIR/sweep.json`: what the sweep runs. A rerun into the same folder must have the same.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanRecord {
    pub base_scenario_name: String,
    pub command: SweepCommand,
    pub revolutions: Option<f64>,
    pub replicates: u32,
    pub replicate_perturbation_nm: f64,
    pub axes: Vec<AxisRecord>,
    pub set: Vec<String>,
    pub runs: Vec<RunRecord>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisRecord {
    pub name: String,
    pub keys: Vec<String>,
    /// As written (TOML).
    pub values: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub case: usize,
    pub replicate: u32,
    pub seed: Option<u64>,
    /// Relative to the sweep's output folder.
    pub directory: String,
    pub overrides: Vec<String>,
}

/// `DIR/cases/NNNN/case.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseRecord {
    pub case: usize,
    /// Axis name and value, in axis order.
    pub axes: Vec<(String, String)>,
    pub overrides: Vec<String>,
    /// The start perturbation of every replicate, nm (0 without replicates).
    pub replicate_perturbation_nm: f64,
    pub replicates: Vec<ReplicateRecord>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplicateRecord {
    pub replicate: u32,
    /// `run.ball_start_perturbation_seed` of this replicate; none without replicates.
    pub seed: Option<u64>,
    /// Relative to the case folder (empty: the case folder itself).
    pub directory: String,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Done,
    /// Failed numerically (or could not write its files): recorded, and the sweep goes on.
    Failed,
}

/// A run's `status.json`, written last: a run that has one is finished.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunStatus {
    pub case: usize,
    pub replicate: u32,
    pub seed: Option<u64>,
    pub status: Outcome,
    /// The diagnostic of a failed run.
    pub error: Option<String>,
    pub wall_time_s: f64,
}

/// A sweep's shard: the runs whose index modulo `count` is `index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "--shard {s}: expected K/N with N >= 1 and 0 <= K < N (e.g. $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)"
            )
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl Shard {
    pub fn takes(&self, run_index: usize) -> bool {
        run_index % self.count == self.index
    }
}

/// Read a JSON file written by a sweep, `None` when it is absent.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Option<T>, SweepError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => {
            return Err(SweepError::Io {
                path: path.display().to_string(),
                reason: e.to_string(),
            });
        }
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| SweepError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })
}

/// Write `value` as pretty JSON, whole: to a temporary file of this process beside it, then
/// renamed over it, so that shards starting at once may each write the same record
/// (`sweep.json`, a `case.json` their replicates share) and a reader sees one whole.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), SweepError> {
    let io = |reason: String| SweepError::Io {
        path: path.display().to_string(),
        reason,
    };
    let text = serde_json::to_string_pretty(value).map_err(|e| io(e.to_string()))?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| io(e.to_string()))?;
    }
    let tmp = path.with_extension(format!("{}.tmp", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| io(e.to_string()))?;
    std::fs::rename(&tmp, path).map_err(|e| io(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeds differ between cases and replicates, are fixed by the sweep's seed, and fit a
    /// TOML integer (below 2^63).
    #[test]
    fn replicate_seeds() {
        let a = replicate_seed(0, 3, 1);
        assert_eq!(a, replicate_seed(0, 3, 1));
        assert_ne!(a, replicate_seed(0, 3, 2));
        assert_ne!(a, replicate_seed(0, 4, 1));
        assert_ne!(a, replicate_seed(1, 3, 1));
        for case in 0..50 {
            assert!(replicate_seed(7, case, 0) <= i64::MAX as u64);
        }
    }

    #[test]
    fn shards_parse_and_partition() {
        let s: Shard = "1/3".parse().unwrap();
        assert_eq!(s, Shard { index: 1, count: 3 });
        assert!(s.takes(4) && !s.takes(3));
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}

//! The command line: its arguments, one module a command (`cli/check.rs`, `quasi_static.rs`,
//! `dynamics.rs`, `guard.rs`, `mesh.rs`, `run.rs`, `sweep.rs`), and what they share: printing,
//! writing files, failures.
//! Exit status: 0 done, 2 bad input (scenario or command line), 1 a run that failed
//! numerically or could not write its output, 3 the fast path's accuracy guard fails
//! (`guard`).

use cagewear::scenario::LoadedScenario;
use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};

/// Print a line to stdout, ignoring a closed pipe (`cagewear ... | head` must not panic).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// Print to stdout without a newline, ignoring a closed pipe.
macro_rules! say_raw {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($arg)*);
    }};
}

// One module a command; declared after the macros, which they use.
mod check;
mod dynamics;
mod guard;
mod mesh;
mod quasi_static;
mod run;
mod sweep;

#[derive(Parser)]
#[command(
    name = "cagewear",
    version,
    about = "Wear-evolution co-simulator for ball bearings with sacrificial cages"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// No progress bars (they are also off when stderr is not a terminal).
    #[arg(long, global = true)]
    quiet: bool,
}

/// The scenario file and its overrides, common to every command.
#[derive(Args)]
struct ScenarioArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Override a value: `--set key.path=value` (repeatable), e.g. `--set operating.shaft_speed_rpm=40000`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Load, override and validate a scenario; print it fully resolved, with derived geometry.
    Check(ScenarioArgs),
    /// Solve the quasi-static equilibrium of balls and inner ring at the operating point.
    QuasiStatic {
        #[command(flatten)]
        input: ScenarioArgs,
        /// Print one JSON object (SI units, key suffixes name them) instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Run the fast loop (ball, ring and cage dynamics); write DIR/summary.json and, as the
    /// scenario's [output] asks, DIR/run.mcap, DIR/run.rrd and DIR/plots/.
    Dynamics {
        #[command(flatten)]
        input: ScenarioArgs,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Shaft revolutions to simulate (default: the scenario's run.revolutions).
        #[arg(long)]
        revolutions: Option<f64>,
    },
    /// The fast path (integrator.method = "ros34pw2") against the resolved model ("dopri5") at
    /// the scenario's operating point, both run side by side: per-ball means, power, wear
    /// rates and the cage's speed, whirl and land force within their tolerances; writes
    /// DIR/guard.json. Exit status 3 when a check fails.
    Guard {
        #[command(flatten)]
        input: ScenarioArgs,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Shaft revolutions each path simulates (default: the scenario's run.revolutions).
        #[arg(long)]
        revolutions: Option<f64>,
        /// Override a value for the fast path only (repeatable), after the `--set`s: to check
        /// a fast-path setting, e.g. its tolerances, against the resolved reference.
        #[arg(long = "fast-set", value_name = "KEY=VALUE")]
        fast_set: Vec<String>,
    },
    /// Write the cage's pocket and guide-surface meshes (OBJ, mm) generated from the scenario.
    Mesh {
        #[command(flatten)]
        input: ScenarioArgs,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// The main job: the wear co-simulation over the duty cycle (epochs of the fast loop, the
    /// worn geometry fed back), to the cage's life.
    Run {
        #[command(flatten)]
        input: ScenarioArgs,
        /// Output directory (checkpoints, worn meshes, summary.json, run.mcap, run.rrd, plots/).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Go on from the last complete epoch of an earlier run in --out.
        #[arg(long)]
        resume: bool,
    },
    /// Run a sweep: the cases of a sweep file (the product of its axes, each case optionally
    /// as replicates), in parallel; each case into DIR/cases/NNNN/, then DIR/results.csv,
    /// DIR/results-by-case.csv (with replicates) and DIR/plots/. Finished cases are skipped
    /// when the same command is run again.
    Sweep {
        /// Sweep file (TOML).
        sweep: PathBuf,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Cases run at once, each on one thread (default: the cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Run only the runs whose index modulo N is K (a job array's task, e.g.
        /// `--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`); collect with --collect.
        #[arg(long, value_name = "K/N", conflicts_with = "collect")]
        shard: Option<cagewear::sweep::Shard>,
        /// Only build the tables and plots from the case folders (after the shards are done).
        #[arg(long)]
        collect: bool,
    },
}

pub fn run() -> i32 {
    let cli = Cli::parse();
    // A fast loop that runs alone (`run` with one segment, `dynamics`) takes a second core
    // when the system gives the process one (its affinity or quota, not the machine's size).
    if std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2) {
        cagewear::dynamics::set_threads(2);
    }
    let result = match cli.command {
        Command::Check(input) => load(&input).and_then(|s| check::check(&s)),
        Command::QuasiStatic { input, json } => {
            load(&input).and_then(|s| quasi_static::quasi_static(&s, json))
        }
        Command::Dynamics {
            input,
            out,
            revolutions,
        } => load(&input).and_then(|s| dynamics::dynamics(&s, &out, revolutions, cli.quiet, true)),
        Command::Guard {
            input,
            out,
            revolutions,
            fast_set,
        } => guard::guard(&input.scenario, &input.set, &fast_set, revolutions, &out),
        Command::Mesh { input, out } => load(&input).and_then(|s| mesh::mesh(&s, &out)),
        Command::Run { input, out, resume } => {
            load(&input).and_then(|s| run::run(&s, &out, resume, cli.quiet, true))
        }
        Command::Sweep {
            sweep,
            out,
            jobs,
            shard,
            collect,
        } => sweep::sweep(
            &sweep,
            &out,
            &sweep::Options {
                jobs,
                shard,
                collect,
                quiet: cli.quiet,
            },
        ),
    };
    match result {
        Ok(()) => 0,
        Err(failure) => {
            eprintln!("error: {}", failure.message);
            failure.status
        }
    }
}

/// A command's failure: its message and exit status.
pub struct Failure {
    pub message: String,
    pub status: i32,
}

impl Failure {
    pub fn input(message: impl ToString) -> Self {
        Self {
            message: message.to_string(),
            status: 2,
        }
    }

    pub fn run(message: impl ToString) -> Self {
        Self {
            message: message.to_string(),
            status: 1,
        }
    }
}

/// Load, override and validate the scenario, and read and validate the cage meshes its model
/// names (or generates), so that a bad mesh file fails with exit status 2 before any work.
fn load(input: &ScenarioArgs) -> Result<LoadedScenario, Failure> {
    cagewear::sweep::load_scenario(&input.scenario, &input.set).map_err(Failure::input)
}

/// Create the output directory `out` (and its parents).
fn create_dir(out: &Path) -> Result<(), Failure> {
    std::fs::create_dir_all(out)
        .map_err(|e| Failure::run(format!("cannot create {}: {e}", out.display())))
}

/// Create `out` and write the resolved scenario into it, `scenario.resolved.toml`; returns its
/// text, which the recordings carry too.
fn write_resolved_scenario(loaded: &LoadedScenario, out: &Path) -> Result<String, Failure> {
    create_dir(out)?;
    let text = resolved_scenario(loaded)?;
    write(&out.join("scenario.resolved.toml"), &text)?;
    Ok(text)
}

/// The text of `scenario.resolved.toml`.
fn resolved_scenario(loaded: &LoadedScenario) -> Result<String, Failure> {
    toml::to_string_pretty(&loaded.scenario)
        .map_err(|e| Failure::run(format!("cannot write the scenario: {e}")))
}

/// Write a file whole ([`cagewear::files::write_whole`]).
fn write(path: &Path, text: &str) -> Result<(), Failure> {
    cagewear::files::write_whole(path, text)
        .map_err(|e| Failure::run(format!("cannot write {}: {e}", path.display())))
}

/// The closing lines: every file and folder the command wrote.
fn say_written(paths: &[PathBuf]) {
    say!("wrote:");
    for p in paths {
        say!("  {}", p.display());
    }
}

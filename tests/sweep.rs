//! `cagewear sweep`: bad sweep files exit 2 before any runs; `--jobs 1`, `--jobs 2` and shards
//! with `--collect` give the same tables, bit for bit; a killed sweep resumes without redoing
//! finished cases; replicates are perturbed, seeded as recorded, and give intervals; a case
//! that fails numerically is recorded and the sweep goes on; a `run` sweep tabulates the
//! co-simulation. Sweeps here are tiny (a few revolutions, recordings off).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cagewear-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A sweep file in `dir` over the reference scenario: `body` (its settings and axes), then
/// `[set]` with `set` and a short run with the recordings off.
fn sweep_file_with(dir: &Path, body: &str, set: &str) -> PathBuf {
    let path = dir.join("sweep.toml");
    let text = format!(
        "base = {:?}\n{body}\n[set]\n{set}\n\"run.transient_revolutions\" = 2\n\"output.mcap\" = false\n\"output.rerun\" = false\n\"output.plots\" = false\n",
        common::reference().display().to_string()
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep_file(dir: &Path, body: &str) -> PathBuf {
    sweep_file_with(dir, body, "")
}

fn sweep(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cagewear"))
        .arg("sweep")
        .args(args)
        .arg("--quiet")
        .output()
        .unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).to_string()
}

fn ok(output: &Output) {
    assert!(
        output.status.success(),
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        output.status,
        text(&output.stdout),
        text(&output.stderr)
    );
}

/// Run the sweep `file` into `out` (with `args`), which must succeed; its results.csv.
fn table_of(file: &Path, out: &Path, args: &[&str]) -> String {
    let mut all = vec![file.to_str().unwrap(), "--out", out.to_str().unwrap()];
    all.extend(args);
    ok(&sweep(&all));
    read(&out.join("results.csv"))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

const TWO_AXES: &str = "command = \"dynamics\"\nrevolutions = 5\n[axes]\n\"operating.radial_load_n\" = [0, 500]\n\"cage.pocket.clearance_mm\" = { from = 0.25, to = 0.4, steps = 2 }";

/// Each bad input exits 2 with a message naming the key and the value, and nothing runs.
#[test]
fn bad_sweep_files_exit_2_naming_the_key() {
    let dir = temp("bad");
    let cases: &[(&str, &[&str])] = &[
        // A key the scenario does not have.
        (
            "command = \"dynamics\"\n[axes]\n\"operating.radial_lod_n\" = [0, 5]",
            &["operating.radial_lod_n", "unknown field"],
        ),
        // A value the scenario's validation rejects, with the case named.
        (
            "command = \"dynamics\"\n[axes]\n\"operating.radial_load_n\" = [0, -5]",
            &["operating.radial_load_n", "-5", "case 0001"],
        ),
        // A range of one step.
        (
            "command = \"dynamics\"\n[axes]\n\"operating.radial_load_n\" = { from = 0, to = 5, steps = 1 }",
            &["steps", "from 2 to 10000", "sweep.toml:"],
        ),
        // A value of the wrong type.
        (
            "command = \"dynamics\"\n[axes]\n\"cage.pocket.clearance_mm\" = [\"wide\"]",
            &["cage.pocket.clearance_mm", "wide"],
        ),
        // An unknown top-level key, with its line.
        (
            "command = \"dynamics\"\nrevolution = 5\n[axes]\n\"operating.radial_load_n\" = [0]",
            &["revolution", "sweep.toml:3"],
        ),
        // Revolutions not above the transient.
        (
            "command = \"dynamics\"\nrevolutions = 1\n[axes]\n\"operating.radial_load_n\" = [0]",
            &["revolutions", "run.transient_revolutions"],
        ),
        // A metric no summary has.
        (
            "command = \"dynamics\"\nplots = [\"life.hours\"]\n[axes]\n\"operating.radial_load_n\" = [0]",
            &["plots", "life.hours"],
        ),
        // The same key in an axis and in [set].
        (
            "command = \"dynamics\"\n[axes]\n\"output.mcap\" = [true]",
            &["output.mcap", "[set]"],
        ),
    ];
    for (body, needles) in cases {
        let file = sweep_file(&dir, body);
        let out = dir.join("out");
        let result = sweep(&[file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let err = text(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{body}\n{err}");
        for n in *needles {
            assert!(err.contains(n), "{body}: `{n}` not in\n{err}");
        }
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{body}: a bad sweep wrote {}", out.display());
    }
    for bad in ["2/2", "x"] {
        let file = sweep_file(&dir, TWO_AXES);
        let result = sweep(&[
            file.to_str().unwrap(),
            "--out",
            "/nonexistent",
            "--shard",
            bad,
        ]);
        assert_eq!(result.status.code(), Some(2), "--shard {bad}");
        assert!(text(&result.stderr).contains(bad));
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `--jobs 1`, `--jobs 2` and two shards then `--collect` give byte-identical results.csv;
/// the table has a row a case with the axis values and the summary's dotted keys, and each
/// default metric has a heat map.
#[test]
fn jobs_and_shards_give_identical_tables() {
    let dir = temp("jobs");
    let file = sweep_file(&dir, TWO_AXES);
    let f = file.to_str().unwrap();
    let one = dir.join("one");
    let two = dir.join("two");
    let sharded = dir.join("sharded");
    let table = table_of(&file, &one, &["--jobs", "1"]);
    let table_two = table_of(&file, &two, &["--jobs", "2"]);
    for shard in ["0/2", "1/2"] {
        ok(&sweep(&[
            f,
            "--out",
            sharded.to_str().unwrap(),
            "--shard",
            shard,
        ]));
    }
    assert!(
        !sharded.join("results.csv").exists(),
        "a shard writes only its case folders"
    );
    let table_sharded = table_of(&file, &sharded, &["--collect"]);
    assert_eq!(table, table_two, "--jobs 1 against --jobs 2");
    assert_eq!(table, table_sharded, "--jobs 1 against shards");
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[..5],
        &[
            "case",
            "operating.radial_load_n",
            "cage.pocket.clearance_mm",
            "status",
            "error"
        ]
    );
    for column in cagewear::sweep::default_metrics(cagewear::sweep::SweepCommand::Dynamics) {
        assert!(header.contains(&column.as_str()), "no column {column}");
        assert!(one.join("plots").join(format!("{column}.png")).exists());
    }
    assert!(header.contains(&"balls.11.inner_load_mean_n"));
    // The sections the sweep file's metrics are checked against are the summary's.
    let metrics = header.iter().position(|h| *h == "error").unwrap() + 1;
    for column in &header[metrics..] {
        assert!(
            *column == "scenario"
                || cagewear::sweep::plots::check_metric(
                    cagewear::sweep::SweepCommand::Dynamics,
                    column
                )
                .is_ok(),
            "{column} is in no section of sweep::plots::summary_sections"
        );
    }
    assert!(!header.iter().any(|h| h.contains("wall_time")));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 4);
    assert!(rows[3].starts_with("3,500,0.4,done,,"), "{}", rows[3]);
    std::fs::remove_dir_all(&dir).ok();
}

/// A sweep killed after its first case resumes: the rerun reports the finished cases, leaves
/// their files untouched, and ends with the table an uninterrupted sweep makes.
#[test]
fn a_killed_sweep_resumes_without_redoing_finished_cases() {
    let dir = temp("resume");
    let file = sweep_file(
        &dir,
        "command = \"dynamics\"\nrevolutions = 12\n[axes]\n\"operating.radial_load_n\" = [0, 250, 500]",
    );
    let f = file.to_str().unwrap();
    let killed = dir.join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_cagewear"))
        .args([
            "sweep",
            f,
            "--out",
            killed.to_str().unwrap(),
            "--jobs",
            "1",
            "--quiet",
        ])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let first = killed.join("cases/0000/status.json");
    let start = std::time::Instant::now();
    while !first.exists() {
        assert!(
            start.elapsed().as_secs() < 120,
            "the first case did not finish in 120 s"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !killed.join("results.csv").exists(),
        "killed before the table"
    );
    let summary = killed.join("cases/0000/summary.json");
    let written = std::fs::metadata(&summary).unwrap().modified().unwrap();
    let again = sweep(&[f, "--out", killed.to_str().unwrap(), "--jobs", "2"]);
    ok(&again);
    let said = text(&again.stdout);
    let finished: usize = said
        .split(" finished earlier")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no count of finished runs in\n{said}"));
    assert!(finished >= 1, "{said}");
    assert!(
        !said.contains("case 0000 ("),
        "case 0000 ran again:\n{said}"
    );
    assert_eq!(
        std::fs::metadata(&summary).unwrap().modified().unwrap(),
        written
    );
    let whole = table_of(&file, &dir.join("whole"), &["--jobs", "2"]);
    assert_eq!(read(&killed.join("results.csv")), whole);
    // A finished case whose resolved scenario differs from what the sweep resolves now (the
    // base changed) is refused.
    let resolved = killed.join("cases/0000/scenario.resolved.toml");
    let original = read(&resolved);
    std::fs::write(
        &resolved,
        original.replace("radial_load_n = 0.0", "radial_load_n = 1.0"),
    )
    .unwrap();
    let changed = sweep(&[f, "--out", killed.to_str().unwrap()]);
    assert_eq!(changed.status.code(), Some(2), "{}", text(&changed.stderr));
    assert!(text(&changed.stderr).contains("has the base scenario changed?"));
    std::fs::write(&resolved, original).unwrap();
    // Another sweep into the same folder is refused.
    let other = sweep_file(&dir, TWO_AXES);
    let refused = sweep(&[other.to_str().unwrap(), "--out", killed.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(text(&refused.stderr).contains("another sweep"));
    std::fs::remove_dir_all(&dir).ok();
}

/// Replicates run from perturbed starts with the seeds their case records, differ from one
/// another, and give each metric a mean inside a 95 % interval of positive width.
#[test]
fn replicates_are_seeded_and_give_intervals() {
    let dir = temp("replicates");
    let file = sweep_file(
        &dir,
        "command = \"dynamics\"\nrevolutions = 5\nreplicates = 3\nreplicate_perturbation_nm = 5\n[axes]\n\"operating.radial_load_n\" = [250, 500]",
    );
    let out = dir.join("out");
    table_of(&file, &out, &["--jobs", "2"]);
    let case: serde_json::Value =
        serde_json::from_str(&read(&out.join("cases/0001/case.json"))).unwrap();
    let mut peaks = Vec::new();
    for r in case["replicates"].as_array().unwrap() {
        let seed = r["seed"].as_u64().unwrap();
        assert_eq!(
            seed,
            cagewear::sweep::replicate_seed(0, 1, r["replicate"].as_u64().unwrap() as u32)
        );
        let run = out
            .join("cases/0001")
            .join(r["directory"].as_str().unwrap());
        let resolved: toml::Table =
            toml::from_str(&read(&run.join("scenario.resolved.toml"))).unwrap();
        assert_eq!(
            resolved["run"]["ball_start_perturbation_seed"].as_integer(),
            Some(seed as i64)
        );
        assert_eq!(
            resolved["run"]["ball_start_perturbation_nm"].as_float(),
            Some(5.0)
        );
        let summary: serde_json::Value =
            serde_json::from_str(&read(&run.join("summary.json"))).unwrap();
        peaks.push(summary["cage"]["pocket_force_peak_n"].as_f64().unwrap());
    }
    assert_eq!(peaks.len(), 3);
    assert!(
        peaks[0] != peaks[1] && peaks[1] != peaks[2],
        "replicates alike: {peaks:?}"
    );
    let by_case = read(&out.join("results-by-case.csv"));
    let header: Vec<&str> = by_case.lines().next().unwrap().split(',').collect();
    assert_eq!(
        header,
        [
            "case",
            "operating.radial_load_n",
            "metric",
            "n",
            "mean",
            "sd",
            "ci95_low",
            "ci95_high"
        ]
    );
    let row: Vec<f64> = by_case
        .lines()
        .find(|l| l.starts_with("1,500,cage.pocket_force_peak_n,"))
        .unwrap()
        .split(',')
        .skip(3)
        .map(|v| v.parse().unwrap())
        .collect();
    let (n, mean, sd, low, high) = (row[0], row[1], row[2], row[3], row[4]);
    assert_eq!(n, 3.0);
    // The mean of the three replicates, to 1e-12 relative.
    let expected = peaks.iter().sum::<f64>() / 3.0;
    assert!((mean - expected).abs() <= 1e-12 * expected.abs());
    assert!(sd > 0.0 && low < mean && mean < high);
    // t(0.975, 2) = 4.302652729911275: the half width is t sd / sqrt(3), to 1e-9 relative.
    let half = 4.302652729911275 * sd / 3f64.sqrt();
    assert!(((high - low) / 2.0 - half).abs() <= 1e-9 * half);
    assert!(out.join("plots/cage.whirl_ratio.png").exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// A case whose integration fails (a smallest step above what the contacts need) is recorded
/// as failed with its diagnostic; the other case finishes and the sweep exits 0.
#[test]
fn a_failing_case_is_recorded_and_the_sweep_goes_on() {
    let dir = temp("failing");
    let file = sweep_file(
        &dir,
        "command = \"dynamics\"\nrevolutions = 5\n[axes]\n\"integrator.min_step_s\" = [1e-14, 8e-6]",
    );
    let out = dir.join("out");
    let table = table_of(&file, &out, &[]);
    let rows: Vec<&str> = table.lines().skip(1).collect();
    assert!(rows[0].starts_with("0,1e-14,done,,"), "{}", rows[0]);
    assert!(rows[1].starts_with("1,8e-6,failed,"), "{}", rows[1]);
    assert!(rows[1].contains("step size collapsed"), "{}", rows[1]);
    let status: serde_json::Value =
        serde_json::from_str(&read(&out.join("cases/0001/status.json"))).unwrap();
    assert_eq!(status["status"], "failed");
    assert!(out.join("cases/0001/failure.json").exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// A `run` sweep (two epochs a case) tabulates the co-simulation's summary: the epoch count,
/// the first and last epochs, the life.
#[test]
fn a_run_sweep_tabulates_the_cosimulation() {
    let dir = temp("run");
    let file = sweep_file_with(
        &dir,
        "command = \"run\"\nplots = [\"life.hours\", \"epochs.last.stability.whirl_ratio\"]\n[axes]\n\"cage.pocket.clearance_mm\" = [0.25, 0.4]",
        "\"run.revolutions\" = 5\n\"cosim.max_epochs\" = 2",
    );
    let out = dir.join("out");
    let table = table_of(&file, &out, &[]);
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    for column in [
        "epochs.count",
        "epochs.first.stability.whirl_ratio",
        "epochs.last.wear_rates_m3_s.cage_total",
        "life.hours",
    ] {
        assert!(header.contains(&column), "no column {column} in {header:?}");
    }
    let metrics = header.iter().position(|h| *h == "error").unwrap() + 1;
    for column in &header[metrics..] {
        assert!(
            *column == "scenario"
                || cagewear::sweep::plots::check_metric(cagewear::sweep::SweepCommand::Run, column)
                    .is_ok(),
            "{column} is in no section of sweep::plots::summary_sections"
        );
    }
    let count = header.iter().position(|h| *h == "epochs.count").unwrap();
    for row in table.lines().skip(1) {
        assert_eq!(row.split(',').nth(count), Some("2"), "{row}");
    }
    assert!(out.join("cases/0001/checkpoint.json").exists());
    assert!(out.join("plots/life.hours.png").exists());
    std::fs::remove_dir_all(&dir).ok();
}

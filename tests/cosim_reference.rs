//! The wear co-simulation: resuming a killed run gives the uninterrupted result, pocket
//! clearance grows with wear time, and without wear the geometry does not change.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};

/// Short epochs, so the tests run in seconds: the physics is the reference's.
const SHORT: &[&str] = &[
    "--set",
    "run.revolutions=16",
    "--set",
    "run.transient_revolutions=4",
    "--set",
    "cosim.max_epochs=3",
];

fn args<'a>(out: &'a Path, extra: &[&'a str]) -> Vec<String> {
    let mut a = vec![
        "run".to_string(),
        common::reference().display().to_string(),
        "--out".to_string(),
        out.display().to_string(),
    ];
    a.extend(SHORT.iter().map(|s| s.to_string()));
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

/// The run's checkpoint, once it is on disk and whole (a run writes it at every epoch's end).
fn checkpoint(out: &Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(out.join("checkpoint.json")).ok()?;
    serde_json::from_str(&text).ok()
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// The epoch records without their wall times (which differ run to run).
fn epochs(out: &Path) -> Vec<serde_json::Value> {
    let mut e = summary(out)["epochs"].as_array().unwrap().clone();
    for r in &mut e {
        r.as_object_mut().unwrap().remove("wall_time_s");
    }
    e
}

/// Each MCAP channel's messages as (log time, JSON text), read from a complete file.
fn mcap_messages(out: &Path) -> std::collections::BTreeMap<String, Vec<(u64, String)>> {
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    assert!(
        mcap::Summary::read(&bytes).unwrap().is_some(),
        "{}: no summary",
        out.display()
    );
    let mut channels = std::collections::BTreeMap::<String, Vec<(u64, String)>>::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        channels
            .entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, String::from_utf8(m.data.to_vec()).unwrap()));
    }
    // The epoch records carry their wall times, which differ run to run.
    if let Some(e) = channels.get_mut("/epoch") {
        for (_, text) in e.iter_mut() {
            let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
            v.as_object_mut().unwrap().remove("wall_time_s");
            *text = v.to_string();
        }
    }
    channels
}

/// A run killed in the middle of its second epoch and resumed from its checkpoint ends with
/// the same epochs, bit for bit, as one run straight through; the pocket clearance grows
/// monotonically with wear time; the checkpoint and worn meshes of each epoch are on disk.
#[test]
fn killed_and_resumed_run_matches_uninterrupted() {
    let base = std::env::temp_dir().join(format!("cagewear-cosim-{}", std::process::id()));
    let (straight, killed) = (base.join("straight"), base.join("killed"));
    let status = Command::new(env!("CARGO_BIN_EXE_cagewear"))
        .args(args(&straight, &[]))
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());

    let mut child = Command::new(env!("CARGO_BIN_EXE_cagewear"))
        .args(args(&killed, &[]))
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    // Wait for the first epoch's checkpoint, then kill the run during the second.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(300);
    loop {
        let done = checkpoint(&killed).is_some_and(|c| c["epoch"].as_u64() == Some(1));
        if done {
            break;
        }
        assert!(std::time::Instant::now() < deadline, "no checkpoint");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        epochs(&killed).len() < 3,
        "the kill came too late to test the resume"
    );
    // The epoch the resume starts after: the first, or the second when that one finished
    // within the wait (an epoch of this short run takes a few tenths of a second).
    let resumed_after = checkpoint(&killed).unwrap()["epoch"].as_u64().unwrap();
    let status = Command::new(env!("CARGO_BIN_EXE_cagewear"))
        .args(args(&killed, &["--resume"]))
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());

    let (a, b) = (epochs(&straight), epochs(&killed));
    assert_eq!(a.len(), 3);
    assert_eq!(a, b, "resumed run differs from the uninterrupted one");
    // The recording survives the kill: the resumed run.mcap holds the same messages, on every
    // channel, as the uninterrupted one (the cut epoch's dropped, then recorded again), and is
    // a complete file; the first Rerun file is kept beside the one the resumed run wrote.
    let (m_straight, m_killed) = (mcap_messages(&straight), mcap_messages(&killed));
    assert_eq!(m_straight["/epoch"].len(), 3);
    let differing: Vec<String> = m_straight
        .iter()
        .filter(|(k, v)| m_killed.get(*k) != Some(v))
        .map(|(k, v)| {
            let other = m_killed.get(k).map_or(0, |w| w.len());
            let first = v
                .iter()
                .zip(m_killed.get(k).into_iter().flatten())
                .position(|(a, b)| a != b);
            format!(
                "{k}: {} against {other} messages, first differing {first:?}",
                v.len()
            )
        })
        .collect();
    assert!(
        differing.is_empty() && m_straight.len() == m_killed.len(),
        "resumed (after epoch {resumed_after}) recording differs: {differing:#?}"
    );
    assert!(
        killed
            .join(format!("run.part-to-epoch-{resumed_after:03}.rrd"))
            .is_file()
    );
    assert!(killed.join("run.rrd").is_file());
    let s = summary(&straight);
    assert!(
        s["life"]["hours"].as_f64().is_some_and(|h| h > 0.0),
        "{}",
        s["life"]
    );
    let clearances: Vec<f64> = a
        .iter()
        .map(|r| r["pocket_clearance_max_m"].as_f64().unwrap())
        .collect();
    assert!(
        clearances.windows(2).all(|w| w[1] > w[0]),
        "pocket clearance must grow: {clearances:?}"
    );
    let hours: Vec<f64> = a.iter().map(|r| r["end_hours"].as_f64().unwrap()).collect();
    assert!(hours.windows(2).all(|w| w[1] > w[0]));
    for epoch in 1..=3 {
        let dir = straight.join("meshes").join(format!("epoch-{epoch:03}"));
        assert!(
            dir.join("pocket-00.obj").is_file() && dir.join("guide.obj").is_file(),
            "{}",
            dir.display()
        );
    }
    // A new run into a directory holding one is refused (nothing is overwritten).
    let again = Command::new(env!("CARGO_BIN_EXE_cagewear"))
        .args(args(&straight, &[]))
        .output()
        .unwrap();
    assert_eq!(
        again.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
    std::fs::remove_dir_all(&base).ok();
}

/// With every wear coefficient zero nothing wears: the worn meshes are the meshes as made, bit
/// for bit, and no life can be extrapolated.
#[test]
fn zero_wear_coefficient_leaves_the_geometry_unchanged() {
    let out = std::env::temp_dir().join(format!("cagewear-cosim-zero-{}", std::process::id()));
    let zero = [
        "--set",
        "materials.cage.wear_coefficient=0",
        "--set",
        "materials.ball.wear_coefficient=0",
        "--set",
        "materials.inner_race.wear_coefficient=0",
        "--set",
        "materials.outer_race.wear_coefficient=0",
    ];
    let status = Command::new(env!("CARGO_BIN_EXE_cagewear"))
        .args(args(&out, &zero))
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    let checkpoint = checkpoint(&out).unwrap();
    let model = common::model(&[]);
    let made =
        serde_json::to_value(cagewear::geometry::at_speed::CageSurfaces::as_made(&model).unwrap())
            .unwrap();
    assert_eq!(
        checkpoint["surfaces"], made,
        "the geometry changed without wear"
    );
    let s = summary(&out);
    assert!(s["life"].is_null(), "{}", s["life"]);
    for r in s["epochs"].as_array().unwrap() {
        assert_eq!(r["cage_worn_volume_m3"].as_f64(), Some(0.0));
    }
    // The first epoch runs on the land clearance `check` and `dynamics` report (the cage
    // grown at the quasi-static balls' mean orbit), exactly; the later ones grow the cage at
    // the speed it ran at, within a micrometre of it (the cage keeps the ball set's speed to
    // a fraction of a per cent, and the growth goes as the square of the speed).
    let start = cagewear::dynamics::Setup::new(&model, &model.operating)
        .unwrap()
        .land_clearance;
    let epochs = s["epochs"].as_array().unwrap();
    assert_eq!(
        epochs[0]["operating_land_clearance_m"].as_f64(),
        Some(start)
    );
    for r in &epochs[1..] {
        let c = r["operating_land_clearance_m"].as_f64().unwrap();
        assert!(
            c != start && (c - start).abs() < 1e-6,
            "{c} against {start}"
        );
    }
    std::fs::remove_dir_all(&out).ok();
}

/// A short reference run ([`args`]) with recordings off and the overrides `extra`, into a
/// fresh temporary folder named by `tag`; the folder, for the caller to read and remove.
fn run_unrecorded(tag: &str, extra: &[&str]) -> std::path::PathBuf {
    let out = std::env::temp_dir().join(format!("cagewear-cosim-{tag}-{}", std::process::id()));
    std::fs::remove_dir_all(&out).ok();
    let mut all = vec![
        "--set",
        "output.mcap=false",
        "--set",
        "output.rerun=false",
        "--set",
        "output.plots=false",
    ];
    all.extend_from_slice(extra);
    let status = Command::new(env!("CARGO_BIN_EXE_cagewear"))
        .args(args(&out, &all))
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success(), "{tag}");
    out
}

/// The reference run with 16-revolution epochs on the fast path (the outer loop is what these
/// tests are about; the fast path keeps the resolved answers, `tests/fast_path.rs`, at a third
/// of the time), recordings off, the hottest vertex allowed half the clearance a step (so
/// that the criteria set the step), the criterion fraction `fraction`, the overrides `extra`
/// and a second life criterion, a lubricant volume budget of [`VOLUME_BUDGET_MM3`], reached
/// first (about 0.94 h into the reference's 1.3 h): its summary.
///
/// Why the volume and not the pocket clearance: the worn volume, most of it the land's, is a
/// sum over the whole cage and over every epoch, so one run reads it to about 0.1 %, where the
/// largest of the twelve pockets' clearances is the largest of twelve chaotic pockets' wear
/// (its life scatters 2 to 3 % run to run, README "The slow step's convergence, and what a
/// single run can resolve"). Measured on the fast path, two perturbed replicates a step, this
/// configuration: 0.9436 and 0.9558 h at 0.05, 0.9444 and 0.9439 h at 0.025, 0.9405 and
/// 0.9417 h at 0.0125: first order (the error halves with the step: 0.33 % at 0.0125 by
/// Richardson, which puts 0.05 at 0.950 h, read 0.950 h), coarser steps lasting longer as a
/// forward step applies an epoch's rising rates for the whole step.
fn run_to_volume_budget(tag: &str, fraction: &str, extra: &[&str]) -> serde_json::Value {
    let set = format!("cosim.max_criterion_fraction_per_step={fraction}");
    let budget = format!("cosim.life.lubricant_volume_budget_mm3={VOLUME_BUDGET_MM3}");
    // The overrides apply in order: this max_epochs replaces SHORT's 3.
    let mut all = vec![
        "--set",
        "integrator.method=ros34pw2",
        "--set",
        "cosim.max_epochs=300",
        "--set",
        "cosim.max_depth_fraction_of_clearance=0.5",
        "--set",
        &set,
        "--set",
        &budget,
    ];
    all.extend_from_slice(extra);
    let out = run_unrecorded(&format!("step-{tag}-{fraction}"), &all);
    let s = summary(&out);
    std::fs::remove_dir_all(&out).ok();
    assert_eq!(
        s["life"]["criterion"], "lubricant volume budget",
        "{tag} {fraction}: {}",
        s["life"]
    );
    assert_eq!(
        s["life"]["extrapolated"], false,
        "{tag} {fraction}: {}",
        s["life"]
    );
    s
}

/// The cage's lubricant volume budget of the slow-step tests, mm^3.
const VOLUME_BUDGET_MM3: f64 = 150.0;

fn hours(s: &serde_json::Value) -> f64 {
    s["life"]["hours"].as_f64().unwrap()
}

/// The slow step converges: the reference run to its volume budget
/// ([`run_to_volume_budget`]) with `cosim.max_criterion_fraction_per_step` halved from 0.025
/// to 0.0125 reaches it within 1 % of the other (measured here: 0.9436 and 0.9396 h, 0.43 %;
/// 0.28 % before the fast path's tolerance split; with the nearest point's pocket normal
/// 0.33 %, with a spread of 0.1 % between replicates, and resolved 0.21 %).
#[test]
fn life_converges_as_the_slow_step_is_halved() {
    let (coarse, fine) = (
        hours(&run_to_volume_budget("ref", "0.025", &[])),
        hours(&run_to_volume_budget("ref", "0.0125", &[])),
    );
    eprintln!("volume budget reached at {coarse} h (0.025), {fine} h (0.0125)");
    assert!(
        (coarse - fine).abs() < 0.01 * fine,
        "life {coarse} h at 0.025, {fine} h at 0.0125"
    );
}

/// A two-segment flight (0.5 h at the study's take-off point, 1.5 h of cruise at 85 % speed
/// with loads scaled by the speed squared), worn through cycle-averaged to its volume budget
/// ([`run_to_volume_budget`]): its life converges as the step is halved from 0.025 to 0.0125,
/// within 1 % (measured here: 1.3698 and 1.3637 h, 0.44 %; 0.30 % before the fast path's
/// tolerance split; resolved with the nearest point's pocket normal 0.03 %). The life in cycles is the hours over the 2 h cycle (1e-12), and the
/// segments' shares of the worn volume add up to 1 (1e-12), each above 0 (both segments wear
/// the cage).
#[test]
fn a_cycles_life_converges_as_the_slow_step_is_halved() {
    let cycle = [
        "--set",
        "cosim.segments=cycle_averaged",
        "--set",
        "cosim.repeat_duty_cycle=1000",
        "--set",
        "cosim.duty_cycle=[{name = \"take-off\", duration_h = 0.5, shaft_speed_rpm = 63500.0, \
         thrust_load_n = 1000.0, radial_load_n = 500.0}, {name = \"cruise\", duration_h = 1.5, \
         shaft_speed_rpm = 53975.0, thrust_load_n = 722.5, radial_load_n = 361.0}]",
    ];
    let coarse = run_to_volume_budget("cycle", "0.025", &cycle);
    let fine = run_to_volume_budget("cycle", "0.0125", &cycle);
    let (h_coarse, h_fine) = (hours(&coarse), hours(&fine));
    eprintln!("cycle's volume budget reached at {h_coarse} h (0.025), {h_fine} h (0.0125)");
    assert!(
        (h_coarse - h_fine).abs() < 0.01 * h_fine,
        "life {h_coarse} h at 0.025, {h_fine} h at 0.0125"
    );
    let cycles = fine["life"]["cycles"].as_f64().unwrap();
    assert!((cycles - h_fine / 2.0).abs() < 1e-12 * cycles, "{cycles}");
    let segments = fine["segments"].as_array().unwrap();
    assert_eq!(segments.len(), 2);
    let share = |k: usize| segments[k]["cage_share"].as_f64().unwrap();
    assert!((share(0) + share(1) - 1.0).abs() < 1e-12, "{segments:?}");
    assert!(share(0) > 0.0 && share(1) > 0.0, "{segments:?}");
    // Every epoch ran both segments, each weighted by its share of the cycle's time.
    for e in fine["epochs"].as_array().unwrap() {
        let w: Vec<f64> = e["segments"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["weight"].as_f64().unwrap())
            .collect();
        assert_eq!(w, [0.25, 0.75]);
    }
}

/// For a cycle of one segment, the cycle-averaged loop is the segment run in order: every
/// epoch record the same, bit for bit (3 epochs of the reference).
#[test]
fn a_one_segment_cycle_averaged_is_the_segment_run_in_order() {
    let run = |tag: &str, extra: &[&str]| {
        let out = run_unrecorded(&format!("one-segment-{tag}"), extra);
        let e = epochs(&out);
        std::fs::remove_dir_all(&out).ok();
        e
    };
    let in_order = run("in-order", &[]);
    let averaged = run("averaged", &["--set", "cosim.segments=cycle_averaged"]);
    assert_eq!(in_order.len(), 3);
    assert_eq!(in_order, averaged);
}

//! What each command does with a loaded scenario.

use super::Failure;
use cagewear::dynamics;
use cagewear::dynamics::observe::Fanout;
use cagewear::model::Model;
use cagewear::operating::{self, OperatingGeometry};
use cagewear::output::progress::Bars;
use cagewear::output::recorder::{self, Recorder};
use cagewear::quasi_static::{self, Solution};
use cagewear::scenario::LoadedScenario;
use cagewear::stability::Stability;
use cagewear::wear::map::{WearMap, WearMapSink};
use cagewear::wear::rates::WearRatesSink;
use std::fmt::Write as _;
use std::path::Path;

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

/// `check`: the resolved scenario as TOML, then the derived geometry as comments.
pub fn check(loaded: &LoadedScenario) -> Result<(), Failure> {
    let text = toml::to_string_pretty(&loaded.scenario)
        .map_err(|e| Failure::run(format!("cannot print the resolved scenario: {e}")))?;
    say!(
        "# {} (resolved: defaults, then the file, then --set)",
        loaded.path.display()
    );
    say_raw!("{text}");
    let model = Model::from_loaded(loaded);
    say!("\n{}", derived_report(&model)?);
    Ok(())
}

/// The derived geometry a reader checks a scenario against, as TOML comments.
fn derived_report(model: &Model) -> Result<String, Failure> {
    let g = &model.grooves;
    let mm = |m: f64| m * 1e3;
    let um = |m: f64| m * 1e6;
    let mut out = String::from("# derived, at rest:\n");
    let op = model.operating;
    let at_speed =
        OperatingGeometry::new(model, &op, &model.operating_geometry).map_err(Failure::run)?;
    // The cage turns at about the ball orbital speed; the textbook rolling estimate is enough
    // for its growth here (the quasi-static command gives the solved speeds).
    let gamma = g.ball_diameter * at_speed.free_contact_angle_rad.cos() / g.pitch_diameter;
    let cage_speed = 0.5 * (op.shaft_speed * (1.0 - gamma) + op.outer_race_speed * (1.0 + gamma));
    let cage = operating::cage_growth(model, cage_speed, &model.operating_geometry)
        .map_err(Failure::run)?;
    let rest = OperatingGeometry::new(
        model,
        &cagewear::model::OperatingPoint {
            shaft_speed: 0.0,
            outer_race_speed: 0.0,
            ..op
        },
        &cagewear::scenario::OperatingGeometryOptions {
            ring_growth: false,
            cage_growth: false,
            fits: false,
        },
    )
    .map_err(Failure::run)?;
    let no_growth = operating::CageGrowth {
        bore_shift_m: 0.0,
        rim_shift_m: 0.0,
        pitch_shift_m: 0.0,
    };
    let lines = [
        format!(
            "diametral clearance           {:.4} mm",
            mm(g.diametral_clearance())
        ),
        format!(
            "free contact angle            {:.3} deg",
            g.free_contact_angle.to_degrees()
        ),
        format!(
            "groove centre distance A0     {:.5} mm",
            mm(g.groove_centre_distance())
        ),
        format!(
            "inner / outer groove bottom   {:.4} / {:.4} mm",
            mm(g.inner_groove_bottom_diameter()),
            mm(g.outer_groove_bottom_diameter())
        ),
        format!(
            "guide land clearance          {:.4} mm diametral",
            mm(operating::land_clearance(model, &rest, &no_growth))
        ),
        format!(
            "pocket diameter               {:.4} mm",
            mm(model.cage.pocket_diameter(g.ball_diameter))
        ),
        format!(
            "ball mass                     {:.4} g",
            model.balls.mass * 1e3
        ),
        format!(
            "cage mass                     {:.4} g",
            model.cage_body.mass * 1e3
        ),
    ];
    for l in lines {
        let _ = writeln!(out, "#   {l}");
    }
    let _ = writeln!(
        out,
        "# derived, at the operating speed (fits and growth as [operating_geometry] says):"
    );
    let lines = [
        format!(
            "inner / outer groove shift    {:+.3} / {:+.3} um",
            um(at_speed.inner_groove_shift_m),
            um(at_speed.outer_groove_shift_m)
        ),
        format!(
            "shaft / housing fit pressure  {:.3} / {:.3} MPa",
            at_speed.shaft_fit_pressure_pa * 1e-6,
            at_speed.housing_fit_pressure_pa * 1e-6
        ),
        format!(
            "diametral clearance           {:.4} mm",
            mm(at_speed.diametral_clearance_m)
        ),
        format!(
            "free contact angle            {:.3} deg",
            at_speed.free_contact_angle_rad.to_degrees()
        ),
        format!("cage speed (rolling estimate) {:.1} rad/s", cage_speed),
        format!(
            "cage bore / rim growth        {:+.3} / {:+.3} um",
            um(cage.bore_shift_m),
            um(cage.rim_shift_m)
        ),
        format!(
            "guide land clearance          {:.4} mm diametral",
            mm(operating::land_clearance(model, &at_speed, &cage))
        ),
    ];
    for l in lines {
        let _ = writeln!(out, "#   {l}");
    }
    Ok(out)
}

/// `quasi-static`: solve and print (a table, or one JSON object).
pub fn quasi_static(loaded: &LoadedScenario, json: bool) -> Result<(), Failure> {
    let model = Model::from_loaded(loaded);
    let solution = quasi_static::solve(&model, &model.operating).map_err(Failure::run)?;
    if json {
        let text = serde_json::to_string_pretty(&solution)
            .map_err(|e| Failure::run(format!("cannot write JSON: {e}")))?;
        say!("{text}");
    } else {
        say_raw!("{}", solution_table(&solution));
    }
    Ok(())
}

fn solution_table(s: &Solution) -> String {
    let mut out = String::new();
    let r = &s.inner_race;
    let _ = writeln!(
        out,
        "quasi-static equilibrium ({:?} race control), {} iterations, relative residual {:.1e}",
        s.race_control, s.iterations, s.relative_residual
    );
    let _ = writeln!(
        out,
        "inner race: axial {:.3} um, radial {:.3} um (perpendicular {:.3} um), tilt {:.3e} rad (perpendicular {:.3e} rad), holding moment {:.3} N m (perpendicular {:.3} N m)",
        r.axial_displacement_m * 1e6,
        r.radial_displacement_m * 1e6,
        r.radial_displacement_perpendicular_m * 1e6,
        r.tilt_rad,
        r.tilt_perpendicular_rad,
        r.holding_moment_n_m,
        r.holding_moment_perpendicular_n_m
    );
    let g = &s.operating_geometry;
    let _ = writeln!(
        out,
        "operating geometry: diametral clearance {:.4} mm, free contact angle {:.3} deg",
        g.diametral_clearance_m * 1e3,
        g.free_contact_angle_rad.to_degrees()
    );
    let _ = writeln!(
        out,
        "{:>7} {:>9} {:>9} {:>8} {:>8} {:>9} {:>9} {:>8} {:>8} {:>9}",
        "psi deg",
        "Qi N",
        "Qo N",
        "ai deg",
        "ao deg",
        "orbit r/s",
        "spin r/s",
        "pi GPa",
        "po GPa",
        "Fc N"
    );
    for b in &s.balls {
        let _ = writeln!(
            out,
            "{:>7.1} {:>9.2} {:>9.2} {:>8.3} {:>8.3} {:>9.1} {:>9.1} {:>8.3} {:>8.3} {:>9.2}",
            b.azimuth_deg,
            b.inner_load_n,
            b.outer_load_n,
            b.inner_contact_angle_deg,
            b.outer_contact_angle_deg,
            b.orbital_speed_rad_s,
            b.spin_speed_rad_s,
            b.inner_max_pressure_pa * 1e-9,
            b.outer_max_pressure_pa * 1e-9,
            b.centrifugal_force_n
        );
    }
    out
}

/// `dynamics`: the fast loop at the scenario's operating point; writes `summary.json` and the
/// resolved scenario into `out`. On a numerical failure it still writes the summary of what ran
/// and `failure.json` with the diagnostic and the last good state.
pub fn dynamics(
    loaded: &LoadedScenario,
    out: &Path,
    revolutions: Option<f64>,
    quiet: bool,
) -> Result<(), Failure> {
    let model = Model::from_loaded(loaded);
    let run = &loaded.scenario.run;
    let revolutions = match revolutions {
        Some(n) if n.is_finite() && n > run.transient_revolutions => n,
        Some(n) => {
            return Err(Failure::input(format!(
                "--revolutions {n}: must be a finite number above run.transient_revolutions = {}",
                run.transient_revolutions
            )));
        }
        None => run.revolutions,
    };
    std::fs::create_dir_all(out)
        .map_err(|e| Failure::run(format!("cannot create {}: {e}", out.display())))?;
    let scenario_text = toml::to_string_pretty(&loaded.scenario)
        .map_err(|e| Failure::run(format!("cannot write the scenario: {e}")))?;
    write(&out.join("scenario.resolved.toml"), &scenario_text)?;

    let wall = std::time::Instant::now();
    let setup = dynamics::Setup::new(&model, &model.operating).map_err(|e| match e {
        // A mesh file the scenario names that is not a valid surface is bad input.
        dynamics::DynamicsError::Surfaces(_) => Failure::input(e),
        _ => Failure::run(e),
    })?;
    let period = cagewear::observed::shaft_period(&setup);
    let mut recorder = Recorder::create(
        out,
        &model,
        &setup.surfaces.at_rest,
        &scenario_text,
        &format!("cagewear-dynamics-{}", std::process::id()),
        recorder::Start::New,
    )
    .map_err(Failure::run)?;
    recorder.begin_run(recorder::RunInfo {
        epoch: 0,
        transient_end: run.transient_revolutions * period,
        land_clearance_radial: 0.5 * setup.land_clearance,
    });
    let mut bars = Bars::new(quiet, None);
    bars.begin_run(cagewear::observed::longest_run(&model, revolutions), period);
    let observed = cagewear::observed::run_observed(
        &model,
        &setup,
        &setup.start,
        revolutions,
        &mut Fanout {
            sinks: vec![&mut recorder, &mut bars],
        },
    );
    bars.finish();
    // The files are closed whether the run ended or failed: what was recorded stays readable.
    let recorded = recorder
        .end_run(0.0)
        .and_then(|()| recorder.finish(&[]))
        .map_err(Failure::run);
    let cagewear::observed::Observed {
        outcome,
        stats,
        stability,
        wear,
        maps,
    } = observed;
    let wall_time = wall.elapsed().as_secs_f64();
    let summary = |report: Option<&dynamics::RunReport>| {
        let statistics = stats.statistics();
        serde_json::json!({
            "scenario": loaded.scenario.name,
            "simulated_time_s": report.map(|r| r.simulated_time_s),
            "shaft_revolutions": report.map(|r| r.shaft_revolutions),
            "wall_time_s": wall_time,
            "transient_revolutions": run.transient_revolutions,
            "samples_after_transient": statistics.samples,
            "integrator": report.map(|r| serde_json::json!({
                "method": r.method,
                "steps": r.integrator.steps,
                "rejected_steps": r.integrator.rejected_steps,
                "rhs_evaluations": r.integrator.rhs_evaluations,
                "min_step_s": r.integrator.min_step_s,
                "max_step_s": r.integrator.max_step_s,
                "sample_evaluations": r.sample_evaluations,
            })),
            "balls": statistics.balls,
            "power_loss_w": statistics.power_loss_w,
            "wear_rates_m3_s": wear.rates(),
            "wear_converged": wear.convergence(),
            "wear_maps": map_summary(&maps),
            "inner_race": { "position_mean_m": statistics.inner_race_position_mean_m },
            "cage": cage_summary(&model, &setup, &stability.stability()),
        })
    };
    match outcome {
        Ok((report, _end)) => {
            let text = serde_json::to_string_pretty(&summary(Some(&report)))
                .map_err(|e| Failure::run(e.to_string()))?;
            write(&out.join("summary.json"), &text)?;
            say!(
                "{:.1} shaft revolutions in {:.2} s wall ({:.1} rev/s); {} steps, {} rejected, {} right-hand sides",
                report.shaft_revolutions,
                wall_time,
                report.shaft_revolutions / wall_time,
                report.integrator.steps,
                report.integrator.rejected_steps,
                report.integrator.rhs_evaluations
            );
            say_raw!("{}", wear_table(&wear));
            write_wear_maps(&maps, &out.join("wear_maps.json"))?;
            let mut written = vec![out.join("summary.json"), out.join("wear_maps.json")];
            written.extend(recorded?);
            say_written(&written);
            Ok(())
        }
        Err(error) => {
            let text = serde_json::to_string_pretty(&summary(None))
                .map_err(|e| Failure::run(e.to_string()))?;
            write(&out.join("summary.json"), &text)?;
            let state = match &error {
                dynamics::DynamicsError::Integration { state, .. } => {
                    serde_json::to_value(state).ok()
                }
                _ => None,
            };
            let failure =
                serde_json::json!({ "error": error.to_string(), "last_good_state": state });
            let text =
                serde_json::to_string_pretty(&failure).map_err(|e| Failure::run(e.to_string()))?;
            write(&out.join("failure.json"), &text)?;
            let files = match recorded {
                Ok(files) => files
                    .iter()
                    .map(|f| format!(", {}", f.display()))
                    .collect::<String>(),
                Err(e) => format!("; the recording failed too: {}", e.message),
            };
            Err(Failure::run(format!(
                "{error}\n(wrote {} and {}{files})",
                out.join("summary.json").display(),
                out.join("failure.json").display()
            )))
        }
    }
}

/// `mesh`: the generated pocket (pocket frame) and guide surface (cage frame) as OBJ files.
pub fn mesh(loaded: &LoadedScenario, out: &Path) -> Result<(), Failure> {
    use cagewear::geometry::{generate, mesh};
    let model = Model::from_loaded(loaded);
    let c = &model.cage;
    let s = &loaded.scenario.cage;
    std::fs::create_dir_all(out)
        .map_err(|e| Failure::run(format!("cannot create {}: {e}", out.display())))?;
    let pocket = generate::ideal_pocket(
        c,
        model.balls.diameter,
        model.grooves.pitch_diameter,
        s.pocket.mesh_segments,
    )
    .map_err(Failure::run)?;
    let guide = generate::ideal_guide_surface(
        c,
        model.balls.count,
        model.balls.diameter,
        model.grooves.pitch_diameter,
        s.land_mesh_segments,
    )
    .map_err(Failure::run)?;
    let guide_name = match c.guidance {
        cagewear::scenario::Guidance::InnerLand => "cage_bore.obj",
        cagewear::scenario::Guidance::OuterLand => "cage_rim.obj",
    };
    let name = &loaded.scenario.name;
    let files = [
        (
            out.join("pocket.obj"),
            &pocket,
            format!(
                "cagewear: {name}: {:?} pocket, pocket frame (u axial, v circumferential, w radial), mm, at rest",
                c.pocket_shape
            ),
        ),
        (
            out.join(guide_name),
            &guide,
            format!(
                "cagewear: {name}: cage guiding surface, cage frame (x the cage axis, pocket 0 on +y), mm, at rest"
            ),
        ),
    ];
    for (path, m, comment) in &files {
        let report = mesh::validate(
            m,
            if path.ends_with("pocket.obj") {
                generate::pocket_orientation(c.pocket_shape)
            } else {
                generate::guide_surface_orientation(c.guidance)
            },
        )
        .map_err(Failure::run)?;
        mesh::write_obj(path, m, comment).map_err(Failure::run)?;
        say!(
            "wrote {} ({} triangles, area {:.3} mm^2)",
            path.display(),
            report.triangles,
            report.area * 1e6
        );
    }
    Ok(())
}

/// The wear maps' figures for `summary.json`: the deepest wear rate on each pocket and on the
/// land, and the maps' integrals (which equal the interfaces' worn volumes over the same time).
fn map_summary(maps: &WearMapSink) -> serde_json::Value {
    let m = maps.map();
    let t = m.time.max(f64::MIN_POSITIVE);
    let deepest = |d: &[f64]| d.iter().cloned().fold(0.0, f64::max) / t;
    serde_json::json!({
        "averaged_over_s": m.time,
        "pocket_max_depth_rate_m_s": m.pockets.iter().map(|d| deepest(d)).collect::<Vec<_>>(),
        "land_max_depth_rate_m_s": deepest(&m.land),
        "pocket_volume_rate_from_map_m3_s": m.pockets.iter().zip(&maps.pocket_areas).map(|(d, a)| WearMap::volume(d, a) / t).collect::<Vec<_>>(),
        "land_volume_rate_from_map_m3_s": WearMap::volume(&m.land, &maps.land_areas) / t,
    })
}

/// Per-face depth rates (m/s) of every pocket and of the land, for the outer loop and viewers.
fn write_wear_maps(maps: &WearMapSink, path: &Path) -> Result<(), Failure> {
    let m = maps.map();
    let t = m.time.max(f64::MIN_POSITIVE);
    let rates = serde_json::json!({
        "unit": "m/s, worn depth rate per face; faces as in the pocket mesh (pocket frame) and the guide mesh (cage frame) at speed",
        "averaged_over_s": m.time,
        "pockets": m.pockets.iter().map(|d| d.iter().map(|h| h / t).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "land": m.land.iter().map(|h| h / t).collect::<Vec<_>>(),
    });
    let text = serde_json::to_string(&rates).map_err(|e| Failure::run(e.to_string()))?;
    write(path, &text)
}

/// The steady wear rates as a table (mm^3 per hour, the unit an engineer budgets in).
fn wear_table(wear: &WearRatesSink) -> String {
    let r = wear.rates();
    let c = wear.convergence();
    let per_hour = |v: f64| v * 1e9 * 3600.0;
    let mut out = format!(
        "time-averaged wear rates over {:.4} s ({}):\n",
        c.averaged_over_s,
        if c.converged {
            "settled".to_string()
        } else {
            format!("not settled: {}", c.unsettled.join(", "))
        }
    );
    let _ = writeln!(out, "  {:<12} {:>14} {:>14}", "element", "m^3/s", "mm^3/h");
    let mut row = |name: String, v: f64| {
        let _ = writeln!(out, "  {name:<12} {v:>14.4e} {:>14.6}", per_hour(v));
    };
    for (j, v) in r.balls.iter().enumerate() {
        row(format!("ball {j}"), *v);
    }
    row("inner race".into(), r.inner_race);
    row("outer race".into(), r.outer_race);
    for (j, v) in r.cage_pockets.iter().enumerate() {
        row(format!("pocket {j}"), *v);
    }
    row("cage land".into(), r.cage_land);
    row("cage total".into(), r.cage_total);
    out
}

/// The `cage` section of `summary.json`.
fn cage_summary(model: &Model, setup: &dynamics::Setup, s: &Stability) -> serde_json::Value {
    serde_json::json!({
        "mass_kg": model.cage_body.mass,
        "speed_mean_rad_s": s.speed_mean_rad_s,
        "whirl_speed_mean_rad_s": s.whirl_speed_mean_rad_s,
        "whirl_ratio": s.whirl_ratio,
        "orbit_radius_mean_m": s.orbit_radius_mean_m,
        "orbit_radius_std_m": s.orbit_radius_std_m,
        "orbit_shape": s.orbit_shape,
        "operating_land_clearance_diametral_m": setup.land_clearance,
        "bore_growth_m": setup.cage_growth.bore_shift_m,
        "land_contact_fraction": s.land_contact_fraction,
        "land_force_mean_n": s.land_force_mean_n,
        "land_force_std_n": s.land_force_std_n,
        "pocket_force_peak_n": s.pocket_force_peak_n,
        "pocket_force_mean_n": s.pocket_force_mean_n,
        "pocket_collisions": s.pocket_collisions,
        "pocket_collisions_per_revolution": s.pocket_collisions_per_revolution,
        "stable": s.stable,
        "stability_criterion": s.criterion,
    })
}

/// `run`: the main job, the wear co-simulation ([`cagewear::cosim`]); with `resume`, from the
/// checkpoint in `out`.
pub fn run(loaded: &LoadedScenario, out: &Path, resume: bool, quiet: bool) -> Result<(), Failure> {
    use cagewear::cosim;
    let model = Model::from_loaded(loaded);
    if !resume && out.join("checkpoint.json").exists() {
        return Err(Failure::input(format!(
            "--out {} holds an earlier run (checkpoint.json); go on with it with --resume, or give another --out (nothing is overwritten)",
            out.display()
        )));
    }
    std::fs::create_dir_all(out)
        .map_err(|e| Failure::run(format!("cannot create {}: {e}", out.display())))?;
    let scenario_text = toml::to_string_pretty(&loaded.scenario)
        .map_err(|e| Failure::run(format!("cannot write the scenario: {e}")))?;
    write(&out.join("scenario.resolved.toml"), &scenario_text)?;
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
    bars.println(&format!(
        "{:>5} {:>10} {:>10} {:>12} {:>12} {:>10} {:>8} {:>7}",
        "epoch", "hours", "revs", "pocket c mm", "land c mm", "depth um", "stable", "wall s"
    ));
    let mut observer = RunObserver {
        model: &model,
        recorder,
        bars,
    };
    let outcome = cosim::run(&model, out, progress, &mut observer);
    let RunObserver { recorder, bars, .. } = observer;
    bars.finish();
    // The files are closed whether the loop ended or failed: what was recorded stays readable.
    let records = match &outcome {
        Ok(done) => done.records.clone(),
        Err(_) => Vec::new(),
    };
    let recorded = recorder.finish(&records).map_err(Failure::run);
    let done = outcome.map_err(|e| match e {
        cosim::CosimError::Surfaces(_) => Failure::input(e),
        _ => Failure::run(e),
    })?;
    let recorded = recorded?;
    match &done.life {
        Some(l) => say!(
            "cage life: {:.4} h, by the {}{}",
            l.hours,
            l.criterion,
            if l.extrapolated {
                " (extrapolated from the last epoch's rates)"
            } else {
                " (reached)"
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
            land_clearance_radial: 0.5 * setup.land_clearance,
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
        let depth_um = 1e6 * r.max_pocket_depth_m.max(r.max_land_depth_m);
        self.bars.println(&format!(
            "{:>5} {:>10.4} {:>10.0} {:>12.4} {:>12.4} {:>10.2} {:>8} {:>7.1}",
            r.epoch,
            r.end_hours,
            r.shaft_revolutions,
            r.pocket_clearance_max_m * 1e3,
            r.land_clearance_m * 1e3,
            depth_um,
            r.stability.stable,
            r.wall_time_s
        ));
        self.bars.epoch_done(format!(
            "{:.4} h worn, pocket clearance {:.4} mm",
            r.end_hours,
            r.pocket_clearance_max_m * 1e3
        ));
        Ok(())
    }
}

/// The closing lines: every file and folder the command wrote.
fn say_written(paths: &[std::path::PathBuf]) {
    say!("wrote:");
    for p in paths {
        say!("  {}", p.display());
    }
}

/// Write a file whole ([`cagewear::files::write_whole`]).
fn write(path: &Path, text: &str) -> Result<(), Failure> {
    cagewear::files::write_whole(path, text)
        .map_err(|e| Failure::run(format!("cannot write {}: {e}", path.display())))
}

//! Fast-loop throughput on the reference scenario, one thread, and the sensitivity of the
//! summary means to the integrator tolerances.
//!
//! `cargo bench --bench fast_loop [-- REVOLUTIONS]` (default 60, the reference run's length,
//! so the means are over its 50 revolutions after the transient) prints right-hand-side
//! evaluations per second, shaft revolutions per wall-second (the shortest of three runs of
//! the default path, each printed; the table's rows are single runs), steps per revolution, the
//! largest relative change of any per-ball mean when every tolerance is tightened tenfold, and
//! where the right-hand side's time goes (the balls' contacts against the cage's), on the fast
//! path and on the resolved one, with the pockets as made and with every pocket the worn
//! fixture `meshes/reference/worn-pocket.obj` (one mesh, so one contact query for all twelve),
//! and the default path with the twelve different pockets of the reference life at its end
//! (`meshes/reference/life-1.354h`, twelve queries, as a life's worn epochs have) against
//! new pockets, in turn;
//! then the resolved path (DOPRI5) and the fast path (ROS34PW2) side by side, new, with every
//! pocket worn, and with the bore worn too (`meshes/reference/worn-bore.obj`, the end of a
//! reference run's life), each with the pocket contact's normal by the nearest point, by the
//! overlap and by the soft-min (the default), the fast path with every component held to the
//! tolerances (`integrator.fast_path_tolerance_factor = 1`, as before its tolerance split), and
//! the fast path's accuracy guard against the resolved one (`-- 200` for the issue's
//! 200-revolution guard).

mod common;

use cagewear::dynamics::integrator::{Integrator, Jacobian, JacobianStructure, OdeSystem};
use cagewear::dynamics::state::BallCoordinates;
use cagewear::dynamics::{self, Equations, RunLength, Setup, State};
use cagewear::geometry::at_speed::CageSurfaces;
use cagewear::geometry::mesh::{Mesh, read_obj};
use cagewear::geometry::queries::WallMemory;
use cagewear::interfaces::motion::BallMotion;
use cagewear::interfaces::{ball_pocket, ball_race, cage_land};
use cagewear::observed::summary::{SampleStatistics, SummarySink};
use std::time::Instant;

fn run(overrides: &[String], revolutions: f64) -> (SampleStatistics, dynamics::RunReport, f64) {
    run_on(1, overrides, revolutions)
}

/// [`run`] with `threads` for a loop that runs alone ([`dynamics::set_threads`]; this bench
/// calls it from its main thread, outside any pool, as the `run` and `dynamics` commands do):
/// 1, its contacts on this thread; 2, shared with a helper thread.
fn run_on(
    threads: usize,
    overrides: &[String],
    revolutions: f64,
) -> (SampleStatistics, dynamics::RunReport, f64) {
    dynamics::set_threads(threads);
    let out = run_here(overrides, revolutions);
    dynamics::set_threads(1);
    out
}

fn run_here(
    overrides: &[String],
    revolutions: f64,
) -> (SampleStatistics, dynamics::RunReport, f64) {
    run_with(overrides, None, revolutions)
}

/// [`run_here`], with the pockets `pockets` (rest meshes, one a pocket) if given.
fn run_with(
    overrides: &[String],
    pockets: Option<&[Mesh]>,
    revolutions: f64,
) -> (SampleStatistics, dynamics::RunReport, f64) {
    let model = common::reference(overrides);
    let setup = match pockets {
        None => Setup::new(&model, &model.operating),
        Some(pockets) => {
            let mut rest = CageSurfaces::as_made(&model).expect("surfaces");
            rest.pockets = pockets.to_vec();
            Setup::with_surfaces(&model, &model.operating, &rest, None)
        }
    }
    .expect("setup");
    let transient = 0.25 * revolutions;
    let period = 2.0 * std::f64::consts::PI / model.operating.shaft_speed;
    let length = RunLength {
        revolutions,
        transient_revolutions: transient,
        samples_per_revolution: 36,
    };
    let mut stats = SummarySink::new(model.balls.count, transient * period);
    let start = Instant::now();
    let (report, _) =
        dynamics::run(&model, &setup, &setup.start, &length, &mut stats).expect("run");
    (stats.statistics(), report, start.elapsed().as_secs_f64())
}

/// The largest relative change of a per-ball mean, over the keys `keep` accepts.
fn largest_change(
    a: &SampleStatistics,
    b: &SampleStatistics,
    keep: impl Fn(&str) -> bool,
) -> (f64, String) {
    let mut worst = (0.0, String::new());
    for (j, (x, y)) in a.balls.iter().zip(&b.balls).enumerate() {
        let (x, y) = (
            serde_json::to_value(x).unwrap(),
            serde_json::to_value(y).unwrap(),
        );
        for (key, value) in x.as_object().unwrap().iter().filter(|(k, _)| keep(k)) {
            let (p, q) = (value.as_f64().unwrap(), y[key].as_f64().unwrap());
            if q.abs() > 1e-9 && (p - q).abs() / q.abs() > worst.0 {
                worst = ((p - q).abs() / q.abs(), format!("ball {j} {key}"));
            }
        }
    }
    worst
}

fn main() {
    let revolutions: f64 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(60.0);
    // Three runs, the same bits each time: this machine's speed moves by tens of per cent
    // within minutes (other guests on its host), so the least disturbed of three, the
    // shortest, reads the code's speed; all three are printed.
    let runs: Vec<_> = (0..3).map(|_| run(&[], revolutions)).collect();
    let walls: Vec<f64> = runs.iter().map(|r| r.2).collect();
    let (stats, report, wall) = runs
        .into_iter()
        .min_by(|a, b| a.2.total_cmp(&b.2))
        .expect("three runs");
    let s = &report.integrator;
    println!("reference scenario, {revolutions} shaft revolutions, default tolerances, one thread");
    println!(
        "  wall time                 {wall:.3} s (the shortest of three: {:.3}, {:.3}, {:.3} s)",
        walls[0], walls[1], walls[2]
    );
    println!(
        "  shaft revolutions / s     {:.1}",
        report.shaft_revolutions / wall
    );
    println!(
        "  right-hand sides / s      {:.0}",
        s.rhs_evaluations as f64 / wall
    );
    println!(
        "  time per right-hand side  {:.2} us",
        1e6 * wall / s.rhs_evaluations as f64
    );
    println!(
        "  steps / revolution        {:.0} ({} rejected in all)",
        s.steps as f64 / report.shaft_revolutions,
        s.rejected_steps
    );
    println!(
        "  step size                 {:.3e} .. {:.3e} s",
        s.min_step_s, s.max_step_s
    );

    let i = cagewear::scenario::Integrator::default();
    let tighter = vec![
        format!(
            "integrator.relative_tolerance={}",
            i.relative_tolerance / 10.0
        ),
        format!(
            "integrator.absolute_tolerance_position_m={}",
            i.absolute_tolerance_position_m / 10.0
        ),
        format!(
            "integrator.absolute_tolerance_velocity_m_s={}",
            i.absolute_tolerance_velocity_m_s / 10.0
        ),
        format!(
            "integrator.absolute_tolerance_angle_rad={}",
            i.absolute_tolerance_angle_rad / 10.0
        ),
        format!(
            "integrator.absolute_tolerance_angular_velocity_rad_s={}",
            i.absolute_tolerance_angular_velocity_rad_s / 10.0
        ),
    ];
    let (tight_stats, tight_report, tight_wall) = run(&tighter, revolutions);
    let (change, which) = largest_change(&stats, &tight_stats, |k| !k.starts_with("pocket"));
    let (pocket_change, pocket_which) =
        largest_change(&stats, &tight_stats, |k| k.starts_with("pocket"));
    let power = (stats.power_loss_w.ball_race - tight_stats.power_loss_w.ball_race).abs()
        / tight_stats.power_loss_w.ball_race;
    println!(
        "tolerances tightened tenfold: {:.1} rev/s, {:.0} steps/rev",
        tight_report.shaft_revolutions / tight_wall,
        tight_report.integrator.steps as f64 / tight_report.shaft_revolutions
    );
    println!(
        "  largest change of a per-ball mean  {:.3} % ({which})",
        100.0 * change
    );
    println!(
        "  largest change of a pocket-load mean {:.3} % ({pocket_which}; impact statistics over a short run)",
        100.0 * pocket_change
    );
    println!(
        "  change of the ball/race power loss {:.4} %",
        100.0 * power
    );

    let shares_revolutions = 10.0;
    let resolved = ["integrator.method=dopri5".to_string()];
    cost_shares("pockets as made, fast path", &[], shares_revolutions);
    cost_shares(
        "pockets as made, resolved path",
        &resolved,
        shares_revolutions,
    );
    let worn = common::repo("meshes/reference/worn-pocket.obj");
    let worn_pockets = [format!("cage.pocket.mesh={:?}", worn.display().to_string())];
    let (_, worn_report, worn_wall) = run(&worn_pockets, revolutions);
    println!(
        "every pocket the worn fixture: {:.1} rev/s",
        worn_report.shaft_revolutions / worn_wall
    );
    // The worn fixture in every pocket is one mesh, so one contact query serves all twelve
    // (`mesh::first_equal`); a life's worn pockets all differ. The reference life's twelve
    // pockets at its end (1.354 h, its `run`'s epoch 57): twelve queries, as in a life's worn
    // epochs; against new pockets, run in turn (the machine's speed drifts).
    let life: Vec<Mesh> = (0..12)
        .map(|j| {
            read_obj(common::repo(&format!(
                "meshes/reference/life-1.354h/pocket-{j:02}.obj"
            )))
            .expect("a life's worn pocket")
        })
        .collect();
    println!(
        "the reference life's twelve pockets at its end (meshes/reference/life-1.354h) against new, in turn:"
    );
    for _ in 0..3 {
        let (_, new_report, new_wall) = run(&[], revolutions);
        let (_, life_report, life_wall) = run_with(&[], Some(&life), revolutions);
        let per_rev = |r: &dynamics::RunReport| r.integrator.steps as f64 / r.shaft_revolutions;
        let (new_speed, life_speed) = (
            new_report.shaft_revolutions / new_wall,
            life_report.shaft_revolutions / life_wall,
        );
        println!(
            "  new {new_speed:.1} rev/s ({:.0} steps/rev), worn {life_speed:.1} rev/s ({:.0} steps/rev): {:.0} % of new",
            per_rev(&new_report),
            per_rev(&life_report),
            100.0 * life_speed / new_speed
        );
    }
    cost_shares(
        "every pocket worn, fast path",
        &worn_pockets,
        shares_revolutions,
    );
    let worn_resolved = [worn_pockets[0].clone(), resolved[0].clone()];
    cost_shares(
        "every pocket worn, resolved path",
        &worn_resolved,
        shares_revolutions,
    );

    let bore = common::repo("meshes/reference/worn-bore.obj");
    let mut worn_cage = worn_pockets.to_vec();
    worn_cage.push(format!("cage.land_mesh={:?}", bore.display().to_string()));
    side_by_side(revolutions, &worn_pockets, &worn_cage);
    guard(revolutions);
}

/// The resolved path (DOPRI5, Cartesian balls) and the fast path (ROS34PW2, cylindrical
/// balls), pockets as made, every pocket worn, and the bore worn as well, each with the pocket
/// contact's normal by the nearest point, by the overlap and by the soft-min (the default);
/// one thread each in turn; then the fast path with every component held to the tolerances
/// (`fast_path_tolerance_factor = 1`, the fast path before its tolerance split); then the
/// default path on two threads.
fn side_by_side(revolutions: f64, worn_pockets: &[String], worn_cage: &[String]) {
    let pocket_states = [
        ("new", &[][..]),
        ("worn", worn_pockets),
        ("+bore", worn_cage),
    ];
    println!("side by side, {revolutions} revolutions, one thread (summary statistics only):");
    println!(
        "  {:10} {:8} {:14} {:>8} {:>10} {:>10} {:>12}",
        "path", "pockets", "pocket normal", "rev/s", "steps/rev", "RHS/rev", "Jacobians/rev"
    );
    for (method, path) in [("dopri5", "resolved"), ("ros34pw2", "fast")] {
        for (pockets, extra) in pocket_states {
            for normal in ["nearest_point", "overlap", "soft_nearest"] {
                let mut overrides = vec![
                    format!("integrator.method=\"{method}\""),
                    format!("ball_pocket.contact_normal=\"{normal}\""),
                ];
                overrides.extend(extra.iter().cloned());
                side_by_side_row(
                    &overrides,
                    revolutions,
                    &format!("{path:10} {pockets:8} {normal:14}"),
                );
            }
        }
    }
    println!(
        "the fast path before its tolerance split (integrator.fast_path_tolerance_factor = 1: every component held to the tolerances):"
    );
    for (pockets, extra) in pocket_states {
        let mut overrides = vec!["integrator.fast_path_tolerance_factor=1".to_string()];
        overrides.extend(extra.iter().cloned());
        side_by_side_row(
            &overrides,
            revolutions,
            &format!("{:10} {pockets:8} {:14}", "fast, 1", "soft_nearest"),
        );
    }
    println!(
        "the default path on two threads (a loop that runs alone: its contacts shared with a helper):"
    );
    for (pockets, extra) in pocket_states {
        side_by_side_row_on(
            2,
            extra,
            revolutions,
            &format!("{:10} {pockets:8} {:14}", "fast", "soft_nearest"),
        );
    }
}

/// One row of [`side_by_side`]: `label`, then the run's speed and counts per revolution.
fn side_by_side_row(overrides: &[String], revolutions: f64, label: &str) {
    side_by_side_row_on(1, overrides, revolutions, label)
}

/// [`side_by_side_row`] on `threads` threads ([`run_on`]).
fn side_by_side_row_on(threads: usize, overrides: &[String], revolutions: f64, label: &str) {
    let (_, report, wall) = run_on(threads, overrides, revolutions);
    let (s, n) = (&report.integrator, report.shaft_revolutions);
    println!(
        "  {label} {:8.1} {:10.0} {:10.0} {:12.1}",
        n / wall,
        s.steps as f64 / n,
        s.rhs_evaluations as f64 / n,
        s.jacobian_evaluations as f64 / n
    );
}

/// The accuracy guard over `revolutions`: the fast path's summary against the resolved one's,
/// every standard observer on ([`cagewear::observed::accuracy_guard`]).
fn guard(revolutions: f64) {
    let summary = |overrides: &[String]| {
        let model = common::reference(overrides);
        let setup = Setup::new(&model, &model.operating).expect("setup");
        cagewear::observed::dynamics_summary::DynamicsSummary::of_run(&model, &setup, revolutions)
            .expect("run")
    };
    let resolved = summary(&["integrator.method=\"dopri5\"".to_string()]);
    let fast = summary(&["integrator.method=\"ros34pw2\"".to_string()]);
    let checks = cagewear::observed::accuracy_guard::compare(&fast, &resolved);
    println!("accuracy guard, fast against resolved, {revolutions} revolutions:");
    print!("{}", cagewear::observed::accuracy_guard::report(&checks));
}

/// The equations, recording the argument of every right-hand-side call from `from` on (to
/// replay them); their Jacobian passed through, so the fast path steps as in a run.
struct Recorded<'a> {
    equations: Equations<'a>,
    from: f64,
    calls: Vec<(f64, Vec<f64>)>,
}

impl OdeSystem for Recorded<'_> {
    type Error = cagewear::dynamics::RhsError;
    fn dimension(&self) -> usize {
        self.equations.dimension()
    }
    fn derivative(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Error> {
        if t >= self.from {
            self.calls.push((t, y.to_vec()));
        }
        self.equations.derivative(t, y, dy)
    }
    fn jacobian_structure(&self) -> JacobianStructure {
        self.equations.jacobian_structure()
    }
    fn jacobian(&mut self, t: f64, y: &[f64], w: &mut Jacobian) -> Result<(), Self::Error> {
        self.equations.jacobian(t, y, w)
    }
    fn carry_jacobian(&mut self, y: &[f64], w: &mut Jacobian) {
        self.equations.carry_jacobian(y, w)
    }
}

/// Seconds `work` takes, best of three.
fn best_of_three(mut work: impl FnMut()) -> f64 {
    (0..3)
        .map(|_| {
            let start = Instant::now();
            work();
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Seconds to replay every recorded call, unpacked from the balls' `coordinates`, through
/// `work(state)`, best of three.
fn replay(
    calls: &[(f64, Vec<f64>)],
    coordinates: BallCoordinates,
    template: &State,
    mut work: impl FnMut(&State),
) -> f64 {
    let mut state = template.clone();
    best_of_three(|| {
        for (t, y) in calls {
            state.unpack_in(coordinates, *t, y);
            work(std::hint::black_box(&state));
        }
    })
}

/// Where the right-hand side's time goes on the path `overrides` choose, in its own
/// coordinates for the balls: `revolutions` revolutions after the transient (the
/// scenario's) are recorded call by call, then the same calls are replayed through each
/// contact family alone (the pocket queries in the run's order, with each ball's wall memory,
/// so their searches are skipped exactly as in the run). Prints each family's share of the
/// whole right-hand side; "the rest" is the unpacking of the state, the kinematics, the ring
/// and cage equations and the wear rates, less the kinematics that each family's replay
/// computes again for itself (so it could come out a little below zero).
fn cost_shares(label: &str, overrides: &[String], revolutions: f64) {
    let model = common::reference(overrides);
    let setup = Setup::new(&model, &model.operating).expect("setup");
    let p = &setup.params;
    let start = &setup.start;
    let period = 2.0 * std::f64::consts::PI / model.operating.shaft_speed;
    let transient = model.run.transient_revolutions * period;
    let settings = dynamics::integrator_settings(&model, p.ball_count);
    // The path's own coordinates for the balls (cylindrical on the fast path).
    let coordinates = dynamics::ball_coordinates(settings.method);
    let mut system = Recorded {
        equations: Equations::in_coordinates(p, start, coordinates),
        from: transient,
        calls: Vec::new(),
    };
    let mut integrator = Integrator::new(settings, system.dimension());
    let mut y = vec![0.0; system.dimension()];
    start.pack_in(coordinates, &mut y);
    let t_end = transient + revolutions * period;
    let mut t = 0.0;
    while t < t_end {
        integrator
            .step(&mut system, &mut t, &mut y, t_end)
            .expect("integration");
    }
    let calls = system.calls;
    let motion = |b: &cagewear::dynamics::state::Ball| BallMotion {
        position: b.position,
        velocity: b.velocity,
        angular_velocity: b.angular_velocity,
    };

    let mut equations = Equations::in_coordinates(p, start, coordinates);
    let mut dy = vec![0.0; y.len()];
    let rhs = best_of_three(|| {
        for (t, y) in &calls {
            equations.derivative(*t, y, &mut dy).unwrap();
        }
    });
    // The families' replays unpack each call first; that is the right-hand side's own first
    // stage, so it stays in "the rest".
    let nothing = replay(&calls, coordinates, start, |_| {});
    let races = replay(&calls, coordinates, start, |s| {
        let (inner, outer) = (p.inner_race_motion(s), p.outer_race_motion());
        for b in &s.balls {
            let m = motion(b);
            std::hint::black_box(ball_race::contact(&m, &inner, &p.inner_groove, &p.contact));
            std::hint::black_box(ball_race::contact(&m, &outer, &p.outer_groove, &p.contact));
        }
    });
    let mut memory = vec![WallMemory::default(); p.ball_count];
    let pockets = replay(&calls, coordinates, start, |s| {
        let cage = p.cage_pose(s);
        for (j, b) in s.balls.iter().enumerate() {
            std::hint::black_box(ball_pocket::contact_remembering(
                &motion(b),
                &cage,
                &p.pocket_frames[j],
                &p.pocket_queries[j],
                &mut memory[j],
                &p.pocket,
            ));
        }
    });
    let land = replay(&calls, coordinates, start, |s| {
        std::hint::black_box(cage_land::contact(
            &p.cage_pose(s),
            &p.guide_race_pose(s),
            &p.guide_faces,
            &p.land,
            &p.land_settings,
        ));
    });
    let share = |x: f64| 100.0 * (x - nothing) / rhs;
    let (r, q, l) = (share(races), share(pockets), share(land));
    println!(
        "where the right-hand side's time goes, {label} ({} calls, {:.2} us each):",
        calls.len(),
        1e6 * rhs / calls.len() as f64
    );
    println!("  ball/race contacts (the balls)   {r:>5.1} %");
    println!("  ball/pocket contacts             {q:>5.1} %");
    println!("  cage/land contact                {l:>5.1} %");
    println!("  the cage's contacts together     {:>5.1} %", q + l);
    println!(
        "  the rest                         {:>5.1} %",
        100.0 - r - q - l
    );
}

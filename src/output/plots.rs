//! PNG plots under `DIR/plots/`: the fast loop's time histories (against simulated time) and,
//! for a wear run, the epochs' figures against wear time. Each curve's legend gives its mean
//! and standard deviation (for time histories, over the samples after the start-up transient).

use super::frames::Frame;
use crate::cosim::{CosimSummary, EpochRecord};
use plotters::prelude::*;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
#[error("{path}: {reason}")]
pub struct PlotError {
    pub path: String,
    pub reason: String,
}

/// One curve.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// Mean and (population) standard deviation of `values`; NaN when empty.
pub fn mean_std(values: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = values.clone().count() as f64;
    let mean = values.clone().sum::<f64>() / n;
    let var = values.map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// A number to four significant figures, in plain or exponent form as its size suits, without
/// trailing zeros.
pub fn figure(v: f64) -> String {
    let a = v.abs();
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    if (1e-3..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        let text = format!("{v:.decimals$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        }
    } else {
        format!("{v:.3e}")
    }
}

/// An axis tick's value, the rounding of the axis's tick arithmetic about zero (`-5.6e-17`)
/// put back to 0: values within a billionth of the axis's `span`.
fn tick(v: f64, span: f64) -> f64 {
    if v.abs() < 1e-9 * span.abs() { 0.0 } else { v }
}

/// The colour at `x` in [0, 1] (clamped; NaN is 0) of a scale linear between evenly spaced
/// RGB `stops`: the shared interpolation of the plots' and the viewer's colour scales.
pub(crate) fn colour_scale(stops: &[[f64; 3]], x: f64) -> [u8; 3] {
    let x = if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = x * (stops.len() - 1) as f64;
    let k = (s.floor() as usize).min(stops.len() - 2);
    let t = s - k as f64;
    [0, 1, 2].map(|i| (stops[k][i] + t * (stops[k + 1][i] - stops[k][i])).round() as u8)
}

pub(crate) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // DejaVu Sans is a valid font; a failure here would only lose the labels.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
];

/// A vertical line across a plot at `x`, with its legend entry.
pub struct Marker {
    pub x: f64,
    pub label: String,
}

/// Thin grey vertical lines at `xs`, with one legend entry.
pub struct Boundaries {
    pub xs: Vec<f64>,
    pub label: String,
}

/// Which part of the series a line plot draws and its legend sums up.
pub struct Span<'a> {
    /// The legend's mean and standard deviation are over the points with `x >= stats_from`.
    pub stats_from: f64,
    /// Only `[from, to]` of x is drawn (the statistics still cover every point from
    /// `stats_from`); `None` draws everything.
    pub window: Option<(f64, f64)>,
    /// A black vertical line at each.
    pub markers: &'a [Marker],
    /// Grey lines behind the curves (segment boundaries), if any.
    pub boundaries: Option<&'a Boundaries>,
}

impl Span<'_> {
    /// Everything drawn, statistics over every point from `stats_from`.
    pub fn from(stats_from: f64) -> Span<'static> {
        Span {
            stats_from,
            window: None,
            markers: &[],
            boundaries: None,
        }
    }
}

/// A line plot of `series`, each legend entry "label: mean m, sd s" over the points `span`
/// says, drawn over its window, with its markers. A quantity that is nowhere negative (a
/// load, a force) keeps its axis at or above zero.
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    span: &Span<'_>,
) -> Result<(), PlotError> {
    let stats_from = span.stats_from;
    let shown = |p: &&(f64, f64)| span.window.is_none_or(|(a, b)| p.0 >= a && p.0 <= b);
    register_font();
    let err = |e: &dyn std::fmt::Display| PlotError {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
    let points = || {
        series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .filter(shown)
    };
    let (x0, x1) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p.0), b.max(p.0))
    });
    let (y0, y1) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p.1), b.max(p.1))
    });
    let widen = |lo: f64, hi: f64| {
        if !lo.is_finite() {
            (0.0, 1.0)
        } else if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE) {
            let d = 0.05 * lo.abs().max(1e-12);
            (lo - d, hi + d)
        } else {
            let d = 0.05 * (hi - lo);
            (lo - d, hi + d)
        }
    };
    let (x0, x1) = if x0.is_finite() && x1 > x0 {
        (x0, x1)
    } else {
        widen(x0, x1)
    };
    let never_negative = y0 >= 0.0;
    let (y0, y1) = widen(y0, y1);
    let y0 = if never_negative { y0.max(0.0) } else { y0 };
    // Headroom for the legend in the upper right.
    let y1 = y1 + 0.3 * (y1 - y0);
    let root = BitMapBackend::new(path, (1200, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 26))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(90)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|v| figure(tick(*v, x1 - x0)))
        .y_label_formatter(&|v| figure(tick(*v, y1 - y0)))
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(|e| err(&e))?;
    if let Some(b) = span.boundaries {
        let grey = RGBColor(110, 110, 110);
        let lines =
            b.xs.iter()
                .filter(|x| x.is_finite() && **x >= x0 && **x <= x1);
        chart
            .draw_series(lines.map(|&x| {
                plotters::element::DashedPathElement::new(
                    [(x, y0), (x, y1)],
                    6,
                    4,
                    grey.stroke_width(2),
                )
            }))
            .map_err(|e| err(&e))?
            .label(b.label.clone())
            .legend(move |(x, y)| PathElement::new([(x, y - 6), (x, y + 6)], grey.stroke_width(2)));
    }
    for (k, s) in series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let (mean, sd) = mean_std(s.points.iter().filter(|p| p.0 >= stats_from).map(|p| p.1));
        chart
            .draw_series(LineSeries::new(
                s.points.iter().filter(shown).copied(),
                colour.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(format!(
                "{}: mean {}, sd {}",
                s.label,
                figure(mean),
                figure(sd)
            ))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3)));
    }
    for m in span.markers.iter().filter(|m| m.x.is_finite()) {
        chart
            .draw_series(LineSeries::new(
                [(m.x, y0), (m.x, y1)],
                BLACK.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(m.label.clone())
            .legend(|(x, y)| PathElement::new([(x, y - 6), (x, y + 6)], BLACK.stroke_width(3)));
    }
    legend_and_present(chart, &root, path)
}

/// A chart of `f64` against `f64` on a bitmap.
type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The chart's legend in the upper right on a white veil, and the picture written to `path`.
fn legend_and_present<'a>(
    mut chart: Chart<'a, 'a>,
    root: &DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>,
    path: &Path,
) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| PlotError {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

/// The cage centre's path in the radial plane, with the land clearance circle (the guide's
/// mean clearance: a bore worn locally lets the path cross it).
fn orbit_plot(
    path: &Path,
    frames: &[Frame],
    stats_from: f64,
    land_clearance_radial: f64,
) -> Result<(), PlotError> {
    register_font();
    let err = |e: &dyn std::fmt::Display| PlotError {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
    let um = 1e6;
    let after: Vec<&Frame> = frames.iter().filter(|f| f.time_s >= stats_from).collect();
    // The clearance circle and the whole path in view (a cage held off its land, or a
    // clearance the guide's mesh does not have, would otherwise run off the axes).
    let widest = after
        .iter()
        .map(|f| f.cage.orbit_radius_m)
        .fold(land_clearance_radial, f64::max);
    let c = widest * um * 1.1;
    let root = BitMapBackend::new(path, (800, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption("Cage centre orbit (radial plane)", ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(-c..c, -c..c)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("y, µm")
        .y_desc("z, µm")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(|e| err(&e))?;
    let r = land_clearance_radial * um;
    chart
        .draw_series(LineSeries::new(
            (0..=180).map(|k| {
                let t = 2.0 * std::f64::consts::PI * k as f64 / 180.0;
                (r * t.cos(), r * t.sin())
            }),
            BLACK.stroke_width(1),
        ))
        .map_err(|e| err(&e))?
        .label(format!("radial land clearance {} µm", figure(r)))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK));
    let (mean, sd) = mean_std(after.iter().map(|f| f.cage.orbit_radius_m * um));
    let colour = PALETTE[0];
    chart
        .draw_series(LineSeries::new(
            after
                .iter()
                .map(|f| (f.cage.position_m[1] * um, f.cage.position_m[2] * um)),
            colour.stroke_width(1),
        ))
        .map_err(|e| err(&e))?
        .label(format!(
            "orbit radius: mean {} µm, sd {} µm",
            figure(mean),
            figure(sd)
        ))
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

/// The fast loop's plots of one run, into `dir`; returns the files written. `stats_from` is
/// the end of the start-up transient (s, the frames' clock), `period` the shaft's (s). The
/// time histories show the run's last `window_revolutions` and give the mean and standard
/// deviation over the whole run after the transient; the time-averaged wear rates and the
/// orbit show the whole run. `load_angle` (rad from +y) is the radial load's direction at
/// time 0 (the balls shown are the one nearest it and the one opposite).
pub fn fast_loop_plots(
    dir: &Path,
    frames: &[Frame],
    stats_from: f64,
    period: f64,
    window_revolutions: f64,
    land_clearance_radial: f64,
    load_angle: f64,
) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| PlotError {
        path: dir.display().to_string(),
        reason: e.to_string(),
    })?;
    let Some(first) = frames.first() else {
        return Ok(Vec::new());
    };
    let z = first.balls.len();
    // The ball nearest the radial load at time 0 and the ball opposite: the most and the least
    // loaded then (ball j sits at azimuth 2 pi j / z).
    let at_load = (load_angle.rem_euclid(TAU) / TAU * z as f64).round() as usize % z;
    let shown: Vec<usize> = if z > 1 {
        vec![at_load, (at_load + z / 2) % z]
    } else {
        vec![0]
    };
    // Milliseconds read better than seconds for runs of a few hundred revolutions.
    let t = |f: &Frame| 1e3 * f.time_s;
    let curve = |label: String, value: &dyn Fn(&Frame) -> f64| Series {
        label,
        points: frames.iter().map(|f| (t(f), value(f))).collect(),
    };
    let per_ball =
        |name: &str, inner: &dyn Fn(&Frame, usize) -> f64, outer: &dyn Fn(&Frame, usize) -> f64| {
            shown
                .iter()
                .flat_map(|&j| {
                    [
                        curve(format!("ball {j} inner {name}"), &|f| inner(f, j)),
                        curve(format!("ball {j} outer {name}"), &|f| outer(f, j)),
                    ]
                })
                .collect::<Vec<_>>()
        };
    let x = "simulated time, ms";
    let end = frames.last().map_or(0.0, |f| f.time_s);
    let from = (end - window_revolutions * period).max(first.time_s);
    let window = Span {
        stats_from: 1e3 * stats_from,
        window: Some((1e3 * from, 1e3 * end)),
        markers: &[],
        boundaries: None,
    };
    let whole = Span::from(1e3 * stats_from);
    // "last 5 of 60 rev": where the window sits in the run (the legend's statistics are over
    // the whole run after the transient).
    let revolutions = |t: f64| format!("{}", figure((t / period * 10.0).round() / 10.0));
    let last = format!(
        "last {} of {} rev",
        revolutions(end - from),
        revolutions(end - first.time_s)
    );
    let mut written = Vec::new();
    let mut plot = |name: &str,
                    title: &str,
                    y: &str,
                    series: Vec<Series>,
                    span: &Span<'_>|
     -> Result<(), PlotError> {
        let path = dir.join(name);
        let title = match span.window {
            Some(_) => format!("{title} ({last}; legend: whole run)"),
            None => title.to_string(),
        };
        line_plot(&path, &title, x, y, &series, span)?;
        written.push(path);
        Ok(())
    };
    plot(
        "ball_race_loads.png",
        "Ball/race contact loads",
        "load, N",
        per_ball("load", &|f, j| f.balls[j].inner_load_n, &|f, j| {
            f.balls[j].outer_load_n
        }),
        &window,
    )?;
    plot(
        "contact_angles.png",
        "Ball/race contact angles",
        "contact angle, deg",
        per_ball(
            "angle",
            &|f, j| f.balls[j].inner_contact_angle_deg,
            &|f, j| f.balls[j].outer_contact_angle_deg,
        ),
        &window,
    )?;
    plot(
        "slip_speeds.png",
        "Mean sliding speed over the contact ellipses",
        "slip speed, m/s",
        per_ball("slip", &|f, j| f.balls[j].inner_slip_speed_m_s, &|f, j| {
            f.balls[j].outer_slip_speed_m_s
        }),
        &window,
    )?;
    plot(
        "pocket_forces.png",
        "Ball/pocket forces, peak between samples",
        "force, N",
        vec![
            curve("pocket 0".into(), &|f| f.pockets.peak_force_n[0]),
            curve("largest over pockets".into(), &|f| {
                f.pockets.peak_force_n.iter().cloned().fold(0.0, f64::max)
            }),
        ],
        &window,
    )?;
    plot(
        "land_force.png",
        "Cage/guide land contact force",
        "force, N",
        vec![curve("land".into(), &|f| f.land.force_n)],
        &window,
    )?;
    plot(
        "cage_speed_and_whirl.png",
        "Cage speed and whirl speed of its centre",
        "speed, rad/s",
        vec![
            curve("cage speed".into(), &|f| f.cage.speed_rad_s),
            curve("whirl speed".into(), &|f| f.cage.whirl_speed_rad_s),
        ],
        &window,
    )?;
    plot(
        "power_loss.png",
        "Friction power loss",
        "power, W",
        vec![
            curve("ball/race".into(), &|f| f.power.ball_race_w),
            curve("ball/pocket".into(), &|f| f.power.ball_pocket_w),
            curve("cage/land".into(), &|f| f.power.cage_land_w),
            curve("total".into(), &|f| f.power.total_w),
        ],
        &window,
    )?;
    let averaged: Vec<&Frame> = frames
        .iter()
        .filter(|f| f.wear_rates.time_averaged.is_some())
        .collect();
    let mm3_h = 1e9 * 3600.0;
    let rate_curve = |label: &str, value: &dyn Fn(&super::frames::WearRateSet) -> f64| Series {
        label: label.into(),
        points: averaged
            .iter()
            .map(|f| {
                (
                    1e3 * f.time_s,
                    mm3_h * value(f.wear_rates.time_averaged.as_ref().expect("filtered")),
                )
            })
            .collect(),
    };
    plot(
        "wear_rates.png",
        "Time-averaged wear rates (since the end of the transient)",
        "wear rate, mm^3/h",
        vec![
            rate_curve("balls (sum)", &|w| w.balls_m3_s.iter().sum()),
            rate_curve("inner race", &|w| w.inner_race_m3_s),
            rate_curve("outer race", &|w| w.outer_race_m3_s),
            rate_curve("pockets (sum)", &|w| w.pockets_m3_s.iter().sum()),
            rate_curve("cage land", &|w| w.cage_land_m3_s),
        ],
        &whole,
    )?;
    let path = dir.join("cage_orbit.png");
    orbit_plot(&path, frames, stats_from, land_clearance_radial)?;
    written.push(path);
    Ok(written)
}

/// The cage's force pattern of one run ([`ForceBalance`]) into `dir`: each ball's mean pocket
/// drive on the cage by the ball's angle ahead of the radial load's direction and ahead of
/// the whirl direction (`cage_pocket_drive.png`), and the balls' orbital speed by their angle
/// ahead of the load (`ball_orbital_speed_pattern.png`), beside the quasi-static balls' speeds
/// at their angles ahead of the load at time 0 (`op`'s load direction and shaft sense).
/// Returns the files written.
///
/// [`ForceBalance`]: crate::stability::force_balance::ForceBalance
pub fn force_pattern_plots(
    dir: &Path,
    balance: &crate::stability::force_balance::ForceBalance,
    op: &crate::model::OperatingPoint,
) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| PlotError {
        path: dir.display().to_string(),
        reason: e.to_string(),
    })?;
    let w = balance.bin_width_deg;
    let by_angle = |label: &str, values: &[f64], scale: f64| Series {
        label: label.to_string(),
        points: values
            .iter()
            .enumerate()
            .map(|(i, v)| ((i as f64 + 0.5) * w, scale * v))
            .collect(),
    };
    let drive = dir.join("cage_pocket_drive.png");
    line_plot(
        &drive,
        "Pocket force on the cage along each ball's travel (> 0: the ball drives the cage)",
        "ball's angle ahead of the load (or of the whirl direction), deg",
        "mean force along the ball's travel, N",
        &[
            by_angle(
                "ball's angle from the radial load",
                &balance.pocket_drive_by_load_angle_n,
                1.0,
            ),
            by_angle(
                &format!(
                    "from the whirl direction ({:.0} deg ahead of the load, coherence {:.2})",
                    balance.whirl_angle_ahead_of_load_deg, balance.whirl_load_coherence
                ),
                &balance.pocket_drive_by_whirl_angle_n,
                1.0,
            ),
        ],
        &Span::from(0.0),
    )?;
    let speed = dir.join("ball_orbital_speed_pattern.png");
    line_plot(
        &speed,
        "Ball orbital speed by the ball's angle from the radial load",
        "ball's angle ahead of the radial load's direction, deg",
        "orbital speed over the ball set's mean, less 1, %",
        &[
            by_angle(
                &format!(
                    "excursion over pocket play {:.2} (quasi-static {:.2})",
                    balance.ball_excursion_over_pocket_play,
                    balance.kinematic_ball_excursion_over_pocket_play
                ),
                &balance.orbital_speed_by_load_angle,
                100.0,
            ),
            Series {
                label: "quasi-static, each ball at its place (no cage)".to_string(),
                points: {
                    // Ball j at azimuth j 360 / z from +y; ahead of the load in the shaft's
                    // sense of rotation, as the measured pattern's bins.
                    let k = &balance.kinematic_orbital_speed_by_ball;
                    let step = 360.0 / k.len().max(1) as f64;
                    let sense = if op.shaft_speed < 0.0 { -1.0 } else { 1.0 };
                    let load = op.radial_load_angle.to_degrees();
                    let mut points: Vec<(f64, f64)> = k
                        .iter()
                        .enumerate()
                        .map(|(j, v)| {
                            let ahead = (sense * (j as f64 * step - load)).rem_euclid(360.0);
                            (ahead, 100.0 * v)
                        })
                        .collect();
                    points.sort_by(|a, b| a.0.total_cmp(&b.0));
                    points
                },
            },
        ],
        &Span::from(0.0),
    )?;
    Ok(vec![drive, speed])
}

/// The epochs' figures against wear time, into `dir`, the instability onset (when there was
/// one) marked on the clearance, stability and collision plots; returns the files written.
pub fn epoch_plots(dir: &Path, summary: &CosimSummary<'_>) -> Result<Vec<PathBuf>, PlotError> {
    let records = summary.epochs;
    let onset = summary.instability_onset.as_ref();
    std::fs::create_dir_all(dir).map_err(|e| PlotError {
        path: dir.display().to_string(),
        reason: e.to_string(),
    })?;
    if records.is_empty() {
        return Ok(Vec::new());
    }
    let curve = |label: &str, value: &dyn Fn(&EpochRecord) -> f64| Series {
        label: label.into(),
        points: records.iter().map(|r| (r.start_hours, value(r))).collect(),
    };
    let x = "wear time at the epoch's start, h";
    let mm3_h = 1e9 * 3600.0;
    let mut written = Vec::new();
    let markers: Vec<Marker> = onset
        .map(|o| Marker {
            x: o.hours,
            label: format!("instability onset, epoch {}", o.epoch),
        })
        .into_iter()
        .collect();
    let mut plot = |name: &str,
                    title: &str,
                    y: &str,
                    series: Vec<Series>,
                    markers: &[Marker]|
     -> Result<(), PlotError> {
        let path = dir.join(name);
        let span = Span {
            stats_from: f64::NEG_INFINITY,
            window: None,
            markers,
            boundaries: None,
        };
        line_plot(&path, title, x, y, &series, &span)?;
        written.push(path);
        Ok(())
    };
    plot(
        "clearances_vs_wear_time.png",
        "Diametral clearances at rest",
        "clearance, mm",
        vec![
            curve("pocket (largest)", &|r| r.pocket_clearance_max_m * 1e3),
            curve("pocket (mean)", &|r| r.pocket_clearance_mean_m * 1e3),
            curve("guide land", &|r| r.land_clearance_m * 1e3),
        ],
        &markers,
    )?;
    plot(
        "wear_rates_vs_wear_time.png",
        "Settled cage wear rates per epoch",
        "wear rate, mm^3/h",
        vec![
            curve("pockets (sum)", &|r| {
                r.wear_rates_m3_s.cage_pockets.iter().sum::<f64>() * mm3_h
            }),
            curve("cage land", &|r| r.wear_rates_m3_s.cage_land * mm3_h),
            curve("cage total", &|r| r.wear_rates_m3_s.cage_total * mm3_h),
        ],
        &[],
    )?;
    plot(
        "wear_depth_vs_wear_time.png",
        "Deepest wear",
        "depth, µm",
        vec![
            curve("pocket", &|r| r.max_pocket_depth_m * 1e6),
            curve("land", &|r| r.max_land_depth_m * 1e6),
        ],
        &[],
    )?;
    plot(
        "stability_vs_wear_time.png",
        "Cage stability: whirl ratio and orbit spread",
        "ratio",
        vec![
            curve("whirl ratio", &|r| r.stability.whirl_ratio),
            curve("orbit radius sd / mean", &|r| {
                r.stability.orbit_radius_std_m / r.stability.orbit_radius_mean_m
            }),
        ],
        &markers,
    )?;
    plot(
        "collision_forces_vs_wear_time.png",
        "Pocket collision forces",
        "force, N",
        vec![
            curve("mean", &|r| r.stability.pocket_force_mean_n),
            curve("peak", &|r| r.stability.pocket_force_peak_n),
        ],
        &markers,
    )?;
    if summary.segments.len() > 1 {
        written.extend(cycle_plots(dir, summary)?);
    }
    Ok(written)
}

/// A duty cycle of several segments: each segment's share of the cage's worn volume (stacked
/// bars, pockets and land), and the clearances against duty cycles with the segments'
/// boundaries marked.
fn cycle_plots(dir: &Path, summary: &CosimSummary<'_>) -> Result<Vec<PathBuf>, PlotError> {
    let shares = dir.join("wear_share_by_segment.png");
    let total: f64 = summary
        .segments
        .iter()
        .map(|s| s.pockets_worn_m3 + s.land_worn_m3)
        .sum();
    let percent = |v: f64| if total > 0.0 { 100.0 * v / total } else { 0.0 };
    let bars: Vec<Bar> = summary
        .segments
        .iter()
        .map(|s| Bar {
            label: s.segment.clone(),
            note: format!("{:.0} % of the time", 100.0 * s.time_share),
            parts: vec![percent(s.pockets_worn_m3), percent(s.land_worn_m3)],
        })
        .collect();
    stacked_bars(
        &shares,
        "Share of the cage's worn volume by duty segment",
        "share of the cage's worn volume, %",
        &["pockets", "guide land"],
        &bars,
    )?;
    let cycles = dir.join("clearances_vs_cycles.png");
    let per_cycle = summary.cycle_hours;
    let curve = |label: &str, value: &dyn Fn(&EpochRecord) -> f64| Series {
        label: label.into(),
        points: summary
            .epochs
            .iter()
            .map(|r| (r.start_hours / per_cycle, value(r)))
            .collect(),
    };
    // Each cycle's segment starts, while they can be told apart (else the cycles' starts).
    let last = summary
        .epochs
        .last()
        .map_or(1.0, |r| r.end_cycles)
        .max(summary.life.as_ref().map_or(0.0, |l| l.cycles));
    let starts: Vec<f64> = summary
        .segments
        .iter()
        .scan(0.0, |at, s| {
            let start = *at;
            *at += s.time_share;
            Some(start)
        })
        .collect();
    let count = last.ceil() as usize;
    let boundaries = if count * starts.len() <= 60 {
        Boundaries {
            xs: (0..count)
                .flat_map(|k| starts.iter().map(move |f| k as f64 + f))
                .collect(),
            label: format!(
                "segment starts ({})",
                summary
                    .segments
                    .iter()
                    .map(|s| s.segment.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    } else {
        Boundaries {
            xs: (0..count.min(1000)).map(|k| k as f64).collect(),
            label: "cycle starts".into(),
        }
    };
    let markers: Vec<Marker> = summary
        .life
        .iter()
        .map(|l| Marker {
            x: l.cycles,
            label: format!("life: {} cycles, by the {}", figure(l.cycles), l.criterion),
        })
        .collect();
    line_plot(
        &cycles,
        "Diametral clearances at rest over the duty cycles (the wear of each cycle averaged)",
        "duty cycles at the epoch's start",
        "clearance, mm",
        &[
            curve("pocket (largest)", &|r| r.pocket_clearance_max_m * 1e3),
            curve("pocket (mean)", &|r| r.pocket_clearance_mean_m * 1e3),
            curve("guide land", &|r| r.land_clearance_m * 1e3),
        ],
        &Span {
            stats_from: f64::NEG_INFINITY,
            window: None,
            markers: &markers,
            boundaries: Some(&boundaries),
        },
    )?;
    Ok(vec![shares, cycles])
}

/// One bar of a stacked bar plot: its label, a note under the label, and its parts, bottom
/// first.
pub struct Bar {
    pub label: String,
    pub note: String,
    pub parts: Vec<f64>,
}

/// Bars side by side, each a stack of `parts` (named in `part_labels`, one colour each), with
/// its label, its note and its total printed above it.
pub fn stacked_bars(
    path: &Path,
    title: &str,
    y_label: &str,
    part_labels: &[&str],
    bars: &[Bar],
) -> Result<(), PlotError> {
    register_font();
    let err = |e: &dyn std::fmt::Display| PlotError {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
    let top = bars
        .iter()
        .map(|b| b.parts.iter().sum::<f64>())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let n = bars.len().max(1);
    let root = BitMapBackend::new(path, (1200, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 26))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..n as f64, 0.0..1.5 * top)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(y_label)
        .y_label_formatter(&|v| figure(tick(*v, top)))
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(|e| err(&e))?;
    for (k, label) in part_labels.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let rects = bars.iter().enumerate().map(|(i, b)| {
            let below: f64 = b.parts.iter().take(k).sum();
            let height = b.parts.get(k).copied().unwrap_or(0.0);
            Rectangle::new(
                [(i as f64 + 0.15, below), (i as f64 + 0.85, below + height)],
                colour.filled(),
            )
        });
        chart
            .draw_series(rects)
            .map_err(|e| err(&e))?
            .label(label.to_string())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], colour.filled()));
    }
    let text = ("sans-serif", 16).into_font();
    for (i, b) in bars.iter().enumerate() {
        let total: f64 = b.parts.iter().sum();
        let x = i as f64 + 0.15;
        chart
            .draw_series([
                Text::new(b.label.clone(), (x, total + 0.16 * top), text.clone()),
                Text::new(b.note.clone(), (x, total + 0.105 * top), text.clone()),
                Text::new(
                    format!("{total:.1} % of the wear"),
                    (x, total + 0.05 * top),
                    text.clone(),
                ),
            ])
            .map_err(|e| err(&e))?;
    }
    legend_and_present(chart, &root, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four significant figures, plain between 1e-3 and 1e5, trailing zeros dropped.
    #[test]
    fn figures() {
        assert_eq!(figure(161.97221), "162");
        assert_eq!(figure(1.7197), "1.72");
        assert_eq!(figure(0.0050001), "0.005");
        assert_eq!(figure(-2.5), "-2.5");
        assert_eq!(figure(1234.6), "1235");
        assert_eq!(figure(3.2061e-11), "3.206e-11");
        assert_eq!(figure(0.0), "0");
    }

    /// Mean and standard deviation of 1..=4: 2.5 and sqrt(1.25) (population), to 1e-15.
    #[test]
    fn mean_and_deviation() {
        let (m, s) = mean_std([1.0, 2.0, 3.0, 4.0].into_iter());
        assert!((m - 2.5).abs() < 1e-15);
        assert!((s - 1.25f64.sqrt()).abs() < 1e-15);
    }

    /// A plot is a PNG file (its signature) of the size asked.
    #[test]
    fn line_plot_writes_a_png() {
        let dir = std::env::temp_dir().join(format!("cagewear-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("sine.png");
        let series = [Series {
            label: "sine".into(),
            points: (0..100)
                .map(|k| (k as f64 * 0.1, (k as f64 * 0.1).sin()))
                .collect(),
        }];
        line_plot(&path, "a sine", "t, s", "y", &series, &Span::from(0.0)).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        // IHDR: width and height, big-endian, at bytes 16..24.
        assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 1200);
        assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 700);
        std::fs::remove_dir_all(&dir).ok();
    }
}

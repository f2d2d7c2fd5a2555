//! PNG plots of a sweep: a metric against one axis (points joined, with the replicates' 95 %
//! intervals as error bars), and a heat map over two axes with each cell's value printed in it.

use super::plots::{PlotError, figure, register_font};
use plotters::coord::ranged1d::SegmentValue;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// Where an axis's values sit: at their numbers, or evenly, labelled (strings, tables).
pub enum XAxis {
    Numbers(Vec<f64>),
    Labels(Vec<String>),
}

/// A metric's value at one point of the axis: the mean and, with replicates, its interval.
#[derive(Debug, Clone, Copy)]
pub struct Estimate {
    pub value: f64,
    pub interval: Option<(f64, f64)>,
}

fn failure(path: &Path, e: &dyn std::fmt::Display) -> PlotError {
    PlotError {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// `y_label` against `x_label`: one point per axis value (`None`: no finished run there),
/// joined in axis order, with error bars where an interval is given.
pub fn metric_against_axis(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    x: &XAxis,
    points: &[Option<Estimate>],
) -> Result<(), PlotError> {
    register_font();
    let err = |e: &dyn std::fmt::Display| failure(path, e);
    let xs: Vec<f64> = match x {
        XAxis::Numbers(v) => v.clone(),
        XAxis::Labels(l) => (0..l.len()).map(|i| i as f64).collect(),
    };
    let known: Vec<(f64, Estimate)> = xs
        .iter()
        .zip(points)
        .filter_map(|(&x, p)| p.filter(|e| e.value.is_finite()).map(|e| (x, e)))
        .collect();
    let (mut y0, mut y1) =
        known
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, e)| {
                let (lo, hi) = e.interval.unwrap_or((e.value, e.value));
                (a.min(lo.min(e.value)), b.max(hi.max(e.value)))
            });
    if !y0.is_finite() {
        (y0, y1) = (0.0, 1.0);
    }
    let pad = if y1 > y0 {
        0.08 * (y1 - y0)
    } else {
        0.05 * y0.abs().max(1e-12)
    };
    let (y0, y1) = (y0 - pad, y1 + pad);
    let (x0, x1) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let xpad = if x1 > x0 { 0.05 * (x1 - x0) } else { 0.5 };
    let root = BitMapBackend::new(path, (1100, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(55)
        .y_label_area_size(95)
        .build_cartesian_2d((x0 - xpad)..(x1 + xpad), y0..y1)
        .map_err(|e| err(&e))?;
    let labels: Vec<String> = match x {
        XAxis::Labels(l) => l.clone(),
        XAxis::Numbers(_) => Vec::new(),
    };
    let x_format = |v: &f64| {
        if labels.is_empty() {
            figure(*v)
        } else {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 {
                labels.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        }
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&x_format)
        .y_label_formatter(&|v| figure(*v))
        .label_style(("sans-serif", 17))
        .axis_desc_style(("sans-serif", 19));
    if !labels.is_empty() {
        mesh.x_labels(4 * labels.len() + 1);
    }
    mesh.draw().map_err(|e| err(&e))?;
    let colour = super::plots::PALETTE[0];
    chart
        .draw_series(LineSeries::new(
            known.iter().map(|(x, e)| (*x, e.value)),
            colour.stroke_width(2),
        ))
        .map_err(|e| err(&e))?;
    // Error bars: the interval as a vertical line with a cap at each end.
    for (x, e) in &known {
        if let Some((lo, hi)) = e.interval {
            chart
                .draw_series([PathElement::new(
                    [(*x, lo), (*x, hi)],
                    BLACK.stroke_width(2),
                )])
                .map_err(|e| err(&e))?;
            chart
                .draw_series([lo, hi].map(|y| {
                    EmptyElement::at((*x, y))
                        + PathElement::new([(-8, 0), (8, 0)], BLACK.stroke_width(2))
                }))
                .map_err(|e| err(&e))?;
        }
    }
    chart
        .draw_series(
            known
                .iter()
                .map(|(x, e)| Circle::new((*x, e.value), 6, colour.filled())),
        )
        .map_err(|e| err(&e))?;
    // Each point's value beside it.
    chart
        .draw_series(known.iter().map(|(x, e)| {
            Text::new(
                format!("  {}", figure(e.value)),
                (*x, e.value),
                ("sans-serif", 16).into_font().color(&BLACK),
            )
        }))
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

/// One heat-map cell: the value and, with replicates, half the 95 % interval.
#[derive(Debug, Clone, Copy)]
pub struct HeatCell {
    pub value: f64,
    pub half_width: Option<f64>,
}

/// Viridis (matplotlib's perceptually uniform map), by linear interpolation between five of
/// its colours; `t` in [0, 1].
fn viridis(t: f64) -> RGBColor {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let [r, g, b] = super::plots::colour_scale(&STOPS, t);
    RGBColor(r, g, b)
}

/// A heat map: `cells[ix][iy]` over `x_ticks` (left to right) and `y_ticks` (bottom to top);
/// `None` is a case with no finished run (grey, "failed"). Each cell prints its value (and
/// "± half width" with replicates); a colour bar gives the scale, logarithmic when the values
/// are positive and span more than a factor of 30.
#[allow(clippy::too_many_arguments)]
pub fn heat_map(
    path: &Path,
    title: &str,
    x_label: &str,
    x_ticks: &[String],
    y_label: &str,
    y_ticks: &[String],
    cells: &[Vec<Option<HeatCell>>],
    value_label: &str,
) -> Result<(), PlotError> {
    register_font();
    let err = |e: &dyn std::fmt::Display| failure(path, e);
    let (nx, ny) = (x_ticks.len(), y_ticks.len());
    let values = || {
        cells
            .iter()
            .flatten()
            .filter_map(|c| c.map(|c| c.value))
            .filter(|v| v.is_finite())
    };
    let lo = values().fold(f64::INFINITY, f64::min);
    let hi = values().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi > lo {
        (lo, hi)
    } else {
        (
            lo - 0.5 * lo.abs().max(1e-12),
            hi + 0.5 * hi.abs().max(1e-12),
        )
    };
    // Values over more than a factor of 30 (wear rates, say) are coloured on a log scale, so
    // the small ones do not all look alike; past a factor of a million the smallest are
    // rounding noise about a zero (a quantity that vanishes in some case), and a linear scale
    // shows them as the zeros they are.
    let log = lo > 0.0 && hi / lo > 30.0 && hi / lo < 1e6;
    let scaled = |v: f64| if log { v.ln() } else { v };
    let (slo, shi) = (scaled(lo), scaled(hi));
    let shade = |v: f64| (scaled(v) - slo) / (shi - slo);
    let (width, height) = (1200u32, 820u32);
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 26))
        .map_err(|e| err(&e))?;
    let (main, bar) = root.split_horizontally(width - 190);
    let mut chart = ChartBuilder::on(&main)
        .margin(20)
        .x_label_area_size(70)
        .y_label_area_size(110)
        // An integer range is inclusive as a discrete axis: 0..n-1 has n segments.
        .build_cartesian_2d(
            (0..nx as i32 - 1).into_segmented(),
            (0..ny as i32 - 1).into_segmented(),
        )
        .map_err(|e| err(&e))?;
    let tick = |ticks: &[String], v: &SegmentValue<i32>| match v {
        SegmentValue::CenterOf(i) if *i >= 0 => ticks.get(*i as usize).cloned().unwrap_or_default(),
        _ => String::new(),
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_labels(nx)
        .y_labels(ny)
        .x_label_formatter(&|v| tick(x_ticks, v))
        .y_label_formatter(&|v| tick(y_ticks, v))
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(|e| err(&e))?;
    let cell_px =
        ((height as f64 - 160.0) / ny.max(1) as f64).min((width as f64 - 330.0) / nx.max(1) as f64);
    let font = (cell_px / 4.5).clamp(11.0, 24.0);
    for ix in 0..nx {
        for iy in 0..ny {
            let cell = cells.get(ix).and_then(|c| c.get(iy)).copied().flatten();
            let (i, j) = (ix as i32, iy as i32);
            let corners = [
                (SegmentValue::Exact(i), SegmentValue::Exact(j)),
                (SegmentValue::Exact(i + 1), SegmentValue::Exact(j + 1)),
            ];
            let (fill, text, colour) = match cell.filter(|c| c.value.is_finite()) {
                Some(c) => {
                    let t = shade(c.value);
                    let mut text = figure(c.value);
                    if let Some(h) = c.half_width.filter(|h| h.is_finite()) {
                        text = format!("{text}\n± {}", figure(h));
                    }
                    (viridis(t), text, if t < 0.6 { WHITE } else { BLACK })
                }
                None => (RGBColor(200, 200, 200), "failed".to_string(), BLACK),
            };
            chart
                .draw_series([Rectangle::new(corners.clone(), fill.filled())])
                .map_err(|e| err(&e))?;
            chart
                .draw_series([Rectangle::new(corners, WHITE.stroke_width(2))])
                .map_err(|e| err(&e))?;
            let lines: Vec<&str> = text.lines().collect();
            for (k, line) in lines.iter().enumerate() {
                // Lines stacked about the cell's centre.
                let offset = (k as f64 - 0.5 * (lines.len() - 1) as f64) * 1.25 * font;
                let style = ("sans-serif", if k == 0 { font } else { 0.75 * font })
                    .into_font()
                    .color(&colour)
                    .pos(Pos::new(HPos::Center, VPos::Center));
                chart
                    .draw_series([EmptyElement::at((
                        SegmentValue::CenterOf(i),
                        SegmentValue::CenterOf(j),
                    )) + Text::new(
                        line.to_string(),
                        (0, offset.round() as i32),
                        style,
                    )])
                    .map_err(|e| err(&e))?;
            }
        }
    }
    // The colour bar.
    let mut scale = ChartBuilder::on(&bar)
        .margin_top(40)
        .margin_bottom(90)
        .margin_right(20)
        .y_label_area_size(90)
        .caption(
            if log {
                format!("{value_label}, log scale")
            } else {
                value_label.to_string()
            },
            ("sans-serif", 17),
        )
        .build_cartesian_2d(0.0..1.0, slo..shi)
        .map_err(|e| err(&e))?;
    scale
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        // On a log scale the ticks are drawn below, at 1, 2 and 5 times powers of ten.
        .y_labels(if log { 0 } else { 6 })
        .y_label_formatter(&|v| figure(*v))
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(|e| err(&e))?;
    if log {
        let ticks: Vec<f64> = (lo.log10().floor() as i32..=hi.log10().ceil() as i32)
            .flat_map(|k| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(k)))
            .filter(|v| (lo..=hi).contains(v))
            .collect();
        scale
            .draw_series(ticks.iter().map(|&v| {
                EmptyElement::at((0.0, v.ln()))
                    + PathElement::new([(0, 0), (-6, 0)], BLACK.stroke_width(1))
                    + Text::new(
                        figure(v),
                        (-10, 0),
                        ("sans-serif", 16)
                            .into_font()
                            .color(&BLACK)
                            .pos(Pos::new(HPos::Right, VPos::Center)),
                    )
            }))
            .map_err(|e| err(&e))?;
    }
    let steps = 100;
    scale
        .draw_series((0..steps).map(|k| {
            let a = slo + (shi - slo) * k as f64 / steps as f64;
            let b = slo + (shi - slo) * (k + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                viridis((k as f64 + 0.5) / steps as f64).filled(),
            )
        }))
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The map's ends are viridis' ends; the middle is its middle stop.
    #[test]
    fn viridis_stops() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(0.5), RGBColor(33, 145, 140));
        assert_eq!(viridis(f64::NAN), RGBColor(68, 1, 84));
    }

    /// Both plots write PNG files (their signature), with a failed cell and error bars.
    #[test]
    fn plots_write_pngs() {
        let dir = std::env::temp_dir().join(format!("cagewear-sweep-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let line = dir.join("line.png");
        let points = [
            Some(Estimate {
                value: 1.0,
                interval: Some((0.8, 1.2)),
            }),
            None,
            Some(Estimate {
                value: 2.0,
                interval: None,
            }),
        ];
        metric_against_axis(
            &line,
            "t",
            "x",
            "y",
            &XAxis::Numbers(vec![0.0, 1.0, 3.0]),
            &points,
        )
        .unwrap();
        let heat = dir.join("heat.png");
        let c = |v: f64| {
            Some(HeatCell {
                value: v,
                half_width: Some(0.1),
            })
        };
        heat_map(
            &heat,
            "t",
            "x",
            &["a".into(), "b".into()],
            "y",
            &["1".into(), "2".into(), "3".into()],
            &[vec![c(1.0), c(2.0), None], vec![c(3.0), c(4.0), c(5.0)]],
            "value",
        )
        .unwrap();
        for p in [line, heat] {
            let bytes = std::fs::read(&p).unwrap();
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}

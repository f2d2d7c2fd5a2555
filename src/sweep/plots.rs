//! The plots of a sweep, `DIR/plots/METRIC.png` for each metric the sweep file lists: against
//! the one axis (error bars: the replicates' 95 % intervals), or a heat map over the first two
//! axes (one map for each combination of any further axes' values). Values are shown in the
//! units an engineer reads them in (wear rates in mm^3/h, lengths in µm); the tables keep SI.

use super::table::{Cell, Row, case_interval};
use super::{Sweep, SweepCommand, SweepError};
use crate::output::sweep_plots::{Estimate, HeatCell, XAxis, heat_map, metric_against_axis};
use std::path::{Path, PathBuf};

/// The top-level keys of each command's `summary.json` (as the table names them), against
/// which the sweep file's metrics are checked before any runs.
pub fn summary_sections(command: SweepCommand) -> &'static [&'static str] {
    match command {
        SweepCommand::Dynamics => &[
            "simulated_time_s",
            "shaft_revolutions",
            "transient_revolutions",
            "samples_after_transient",
            "integrator",
            "balls",
            "power_loss_w",
            "wear_rates_m3_s",
            "wear_converged",
            "wear_maps",
            "inner_race",
            "cage",
        ],
        SweepCommand::Run => &[
            "epochs.count",
            "epochs.first",
            "epochs.last",
            "life",
            "criteria",
            "segments",
            "cycle_hours",
            "segment_evaluation",
            "instability_onset",
            "finished",
            "notes",
        ],
    }
}

/// `Err(reason)` when `metric` cannot be a metric of the command's summaries.
pub fn check_metric(command: SweepCommand, metric: &str) -> Result<(), String> {
    let sections = summary_sections(command);
    let known = sections
        .iter()
        .any(|s| metric == *s || metric.starts_with(&format!("{s}.")));
    if known && !metric.split('.').any(str::is_empty) {
        Ok(())
    } else {
        Err(format!(
            "a dotted key path of the summary (a column of results.csv), under one of {}",
            sections.join(", ")
        ))
    }
}

/// The factor and unit a metric is shown in, from its key's unit suffix.
pub fn display_unit(metric: &str) -> (f64, &'static str) {
    let last = metric.rsplit('.').next().unwrap_or(metric);
    let under = |s: &str| metric.contains(&format!("{s}.")) || last.ends_with(s);
    if under("_m3_s") {
        (1e9 * 3600.0, "mm³/h")
    } else if under("_m_s") {
        (1.0, "m/s")
    } else if under("_rad_s") {
        (1.0, "rad/s")
    } else if last.ends_with("_m") {
        (1e6, "µm")
    } else if under("_n") {
        (1.0, "N")
    } else if under("_w") {
        (1.0, "W")
    } else if under("_deg") {
        (1.0, "deg")
    } else if last == "hours" || under("_h") {
        (1.0, "h")
    } else if under("_s") {
        (1.0, "s")
    } else {
        (1.0, "dimensionless")
    }
}

fn axis_label(sweep: &Sweep, k: usize) -> String {
    let a = &sweep.axes[k];
    if a.keys.len() > 1 {
        format!("{} ({})", a.name, a.keys.join(", "))
    } else {
        a.name.clone()
    }
}

/// A file name from a metric and slice: letters, digits, `.`, `-`, `_`, `=` kept.
fn file_name(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || ".-_=".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Write the sweep's plots into `dir`; returns the files and notes on metrics no run has.
pub fn write_plots(
    sweep: &Sweep,
    rows: &[Row],
    dir: &Path,
) -> Result<(Vec<PathBuf>, Vec<String>), SweepError> {
    let mut written = Vec::new();
    let mut notes = Vec::new();
    if sweep.metrics.is_empty() || sweep.axes.is_empty() {
        return Ok((written, notes));
    }
    std::fs::create_dir_all(dir).map_err(|e| SweepError::Io {
        path: dir.display().to_string(),
        reason: e.to_string(),
    })?;
    let plot_error = |e: crate::output::plots::PlotError| SweepError::Io {
        path: e.path,
        reason: e.reason,
    };
    let replicates = sweep.replicates > 1;
    for metric in &sweep.metrics {
        if !rows
            .iter()
            .any(|r| r.get(metric).and_then(Cell::number).is_some())
        {
            notes.push(format!(
                "not plotted: no finished run has a number `{metric}` (see the columns of results.csv)"
            ));
            continue;
        }
        let (factor, unit) = display_unit(metric);
        let estimate = |case: usize| {
            case_interval(rows, case, metric).map(|i| Estimate {
                value: factor * i.mean,
                interval: (replicates && i.n >= 2)
                    .then(|| (factor * i.low, factor * i.high))
                    .filter(|(a, b)| a.is_finite() && b.is_finite()),
            })
        };
        let what = if replicates {
            format!(
                "mean of {} replicates, 95 % interval of the mean",
                sweep.replicates
            )
        } else {
            "one run a case".to_string()
        };
        let y_label = format!("{metric}, {unit}");
        if sweep.axes.len() == 1 {
            let axis = &sweep.axes[0];
            let numbers: Option<Vec<f64>> = axis.values.iter().map(|v| v.number()).collect();
            let x = match numbers {
                Some(n) => XAxis::Numbers(n),
                None => XAxis::Labels(axis.values.iter().map(|v| v.label()).collect()),
            };
            let points: Vec<Option<Estimate>> = (0..sweep.case_count()).map(estimate).collect();
            let path = dir.join(format!("{}.png", file_name(metric)));
            metric_against_axis(
                &path,
                &format!("{metric} ({what})"),
                &axis_label(sweep, 0),
                &y_label,
                &x,
                &points,
            )
            .map_err(plot_error)?;
            written.push(path);
            continue;
        }
        // Heat maps over axes 0 (x) and 1 (y), one for each combination of the others.
        let (nx, ny) = (sweep.axes[0].values.len(), sweep.axes[1].values.len());
        let mut slices: Vec<Vec<usize>> = Vec::new();
        for case in 0..sweep.case_count() {
            let rest = sweep.levels(case)[2..].to_vec();
            if !slices.contains(&rest) {
                slices.push(rest);
            }
        }
        for rest in slices {
            let mut cells = vec![vec![None; ny]; nx];
            for case in 0..sweep.case_count() {
                let levels = sweep.levels(case);
                if levels[2..] != rest[..] {
                    continue;
                }
                cells[levels[0]][levels[1]] = estimate(case).map(|e| HeatCell {
                    value: e.value,
                    half_width: e.interval.map(|(lo, hi)| 0.5 * (hi - lo)),
                });
            }
            let slice: Vec<String> = rest
                .iter()
                .enumerate()
                .map(|(k, &l)| {
                    format!(
                        "{}={}",
                        sweep.axes[k + 2].name,
                        sweep.axes[k + 2].values[l].label()
                    )
                })
                .collect();
            let mut name = file_name(metric);
            let mut title = format!("{metric}, {unit} ({what})");
            if !slice.is_empty() {
                name = format!("{name}__{}", file_name(&slice.join("__")));
                title = format!("{title}; {}", slice.join(", "));
            }
            let path = dir.join(format!("{name}.png"));
            let ticks = |k: usize| -> Vec<String> {
                sweep.axes[k].values.iter().map(|v| v.label()).collect()
            };
            heat_map(
                &path,
                &title,
                &axis_label(sweep, 0),
                &ticks(0),
                &axis_label(sweep, 1),
                &ticks(1),
                &cells,
                unit,
            )
            .map_err(plot_error)?;
            written.push(path);
        }
    }
    Ok((written, notes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_from_key_suffixes() {
        assert_eq!(display_unit("wear_rates_m3_s.cage_total").1, "mm³/h");
        assert_eq!(display_unit("cage.orbit_radius_mean_m"), (1e6, "µm"));
        assert_eq!(display_unit("balls.0.inner_slip_speed_mean_m_s").1, "m/s");
        assert_eq!(display_unit("cage.whirl_speed_mean_rad_s").1, "rad/s");
        assert_eq!(display_unit("power_loss_w.total").1, "W");
        assert_eq!(display_unit("cage.land_force_mean_n").1, "N");
        assert_eq!(display_unit("life.hours").1, "h");
        assert_eq!(display_unit("cage.whirl_ratio").1, "dimensionless");
    }

    #[test]
    fn metrics_are_checked_against_the_summary_sections() {
        assert!(check_metric(SweepCommand::Dynamics, "cage.whirl_ratio").is_ok());
        assert!(check_metric(SweepCommand::Dynamics, "life.hours").is_err());
        assert!(check_metric(SweepCommand::Run, "life.hours").is_ok());
        assert!(check_metric(SweepCommand::Dynamics, "cage..x").is_err());
    }
}

//! The results tables of a sweep, from its case folders: `results.csv` (a row a run: the axis
//! values, then every scalar of the run's `summary.json` under its key path joined by dots,
//! units in the names as in the summary) and, with replicates, `results-by-case.csv` (a row a
//! case and metric: count, mean, standard deviation and the 95 % interval of the mean).
//!
//! Flattening: objects give `a.b`, lists give `a.0`, `a.1`, ...; a list of strings is one cell,
//! its items joined by "; "; `null` (a figure a failed run could not have) is an empty cell.
//! Wall times (`wall_time_s` anywhere) are left out, so that the table of a sweep does not
//! depend on how it was run (`--jobs`, shards). A `run` summary's `epochs` list is given by
//! `epochs.count` and its first and last records, `epochs.first.*` and `epochs.last.*`.

use super::{Outcome, RunId, RunStatus, Sweep, SweepError, read_json};
use crate::statistics::Running;
use serde::de::{DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use std::path::Path;

/// One cell of a table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Number(f64),
    Bool(bool),
    Text(String),
}

impl Cell {
    /// As a number for statistics: booleans count 1 and 0 (their mean is a fraction).
    pub fn number(&self) -> Option<f64> {
        match self {
            Cell::Number(x) => Some(*x),
            Cell::Bool(b) => Some(if *b { 1.0 } else { 0.0 }),
            Cell::Text(_) => None,
        }
    }

    /// The cell's text: numbers written shortest so that they read back bit for bit, plain
    /// between 1e-4 and 1e16, in exponent form outside.
    pub fn text(&self) -> String {
        match self {
            Cell::Number(x) => number_text(*x),
            Cell::Bool(b) => b.to_string(),
            Cell::Text(s) => s.clone(),
        }
    }
}

/// A number as a cell shows it ([`Cell::text`]).
pub fn number_text(x: f64) -> String {
    if x == 0.0 || (1e-4..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Every scalar of a JSON document, under its dotted key path, in document order.
pub fn flatten_json(text: &str) -> Result<Vec<(String, Cell)>, serde_json::Error> {
    let mut out = Vec::new();
    let mut de = serde_json::Deserializer::from_str(text);
    Flatten {
        prefix: String::new(),
        out: &mut out,
    }
    .deserialize(&mut de)?;
    de.end()?;
    Ok(out)
}

/// Serde visitor that writes the scalars under `prefix` into `out`.
struct Flatten<'a> {
    prefix: String,
    out: &'a mut Vec<(String, Cell)>,
}

impl Flatten<'_> {
    fn child(&mut self, key: &str) -> Flatten<'_> {
        Flatten {
            prefix: if self.prefix.is_empty() {
                key.to_string()
            } else {
                format!("{}.{key}", self.prefix)
            },
            out: self.out,
        }
    }

    fn push(self, cell: Cell) {
        self.out.push((self.prefix, cell));
    }
}

impl<'de> DeserializeSeed<'de> for Flatten<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Flatten<'_> {
    type Value = ();

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<(), E> {
        self.push(Cell::Bool(v));
        Ok(())
    }
    fn visit_i64<E>(self, v: i64) -> Result<(), E> {
        self.push(Cell::Number(v as f64));
        Ok(())
    }
    fn visit_u64<E>(self, v: u64) -> Result<(), E> {
        self.push(Cell::Number(v as f64));
        Ok(())
    }
    fn visit_f64<E>(self, v: f64) -> Result<(), E> {
        self.push(Cell::Number(v));
        Ok(())
    }
    fn visit_str<E>(self, v: &str) -> Result<(), E> {
        self.push(Cell::Text(v.to_string()));
        Ok(())
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        Ok(())
    }
    fn visit_none<E>(self) -> Result<(), E> {
        Ok(())
    }
    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
    fn visit_map<A: MapAccess<'de>>(mut self, mut map: A) -> Result<(), A::Error> {
        while let Some(key) = map.next_key::<String>()? {
            map.next_value_seed(self.child(&key))?;
        }
        Ok(())
    }
    fn visit_seq<A: SeqAccess<'de>>(mut self, mut seq: A) -> Result<(), A::Error> {
        let start = self.out.len();
        let mut i = 0usize;
        while seq.next_element_seed(self.child(&i.to_string()))?.is_some() {
            i += 1;
        }
        // A list of strings (names of unsettled rates, say) is one cell.
        let items = &self.out[start..];
        if !items.is_empty()
            && items.iter().enumerate().all(|(k, (path, cell))| {
                matches!(cell, Cell::Text(_)) && *path == format!("{}.{k}", self.prefix)
            })
        {
            let joined = items
                .iter()
                .map(|(_, c)| c.text())
                .collect::<Vec<_>>()
                .join("; ");
            self.out.truncate(start);
            self.out.push((self.prefix, Cell::Text(joined)));
        }
        Ok(())
    }
}

/// A summary's scalars as the table gives them: without wall times, a run's `epochs` as its
/// count, first and last records.
pub fn summary_metrics(text: &str) -> Result<Vec<(String, Cell)>, serde_json::Error> {
    let flat = flatten_json(text)?;
    let epoch_of = |path: &str| -> Option<(usize, String)> {
        let rest = path.strip_prefix("epochs.")?;
        let (n, tail) = rest.split_once('.').unwrap_or((rest, ""));
        Some((n.parse().ok()?, tail.to_string()))
    };
    let last_epoch = flat
        .iter()
        .filter_map(|(p, _)| epoch_of(p))
        .map(|e| e.0)
        .max();
    let mut out = Vec::new();
    if let Some(last) = last_epoch {
        out.push(("epochs.count".to_string(), Cell::Number((last + 1) as f64)));
    }
    for (path, cell) in flat {
        if path.split('.').any(|k| k.starts_with("wall_time")) {
            continue;
        }
        match epoch_of(&path) {
            None => out.push((path, cell)),
            Some((n, tail)) => {
                let join = |which: &str| {
                    if tail.is_empty() {
                        format!("epochs.{which}")
                    } else {
                        format!("epochs.{which}.{tail}")
                    }
                };
                if n == 0 {
                    out.push((join("first"), cell.clone()));
                }
                if Some(n) == last_epoch {
                    out.push((join("last"), cell));
                }
            }
        }
    }
    Ok(out)
}

/// One run's row.
#[derive(Debug, Clone)]
pub struct Row {
    pub run: RunId,
    pub seed: Option<u64>,
    /// `done`, `failed`, or `missing` (not run yet).
    pub status: &'static str,
    /// The first line of a failed run's diagnostic.
    pub error: String,
    pub metrics: Vec<(String, Cell)>,
}

impl Row {
    pub fn get(&self, metric: &str) -> Option<&Cell> {
        self.metrics
            .iter()
            .find(|(k, _)| k == metric)
            .map(|(_, c)| c)
    }
}

/// The rows of every run of `sweep` from its folders under `out`, in run order.
pub fn read_rows(sweep: &Sweep, out: &Path) -> Result<Vec<Row>, SweepError> {
    sweep
        .runs()
        .into_iter()
        .map(|run| {
            let dir = sweep.run_dir(out, run);
            let status: Option<RunStatus> = read_json(&dir.join("status.json"))?;
            let metrics = match (&status, std::fs::read_to_string(dir.join("summary.json"))) {
                (Some(_), Ok(text)) => summary_metrics(&text).map_err(|e| SweepError::Io {
                    path: dir.join("summary.json").display().to_string(),
                    reason: e.to_string(),
                })?,
                _ => Vec::new(),
            };
            Ok(Row {
                run,
                seed: sweep.seed_of(run),
                status: match status.as_ref().map(|s| s.status) {
                    Some(Outcome::Done) => "done",
                    Some(Outcome::Failed) => "failed",
                    None => "missing",
                },
                error: status
                    .and_then(|s| s.error)
                    .and_then(|e| e.lines().next().map(str::to_string))
                    .unwrap_or_default(),
                metrics,
            })
        })
        .collect()
}

/// The metric columns: every key any row has, in the order they first appear.
pub fn metric_columns(rows: &[Row]) -> Vec<String> {
    let mut seen = std::collections::HashSet::new();
    let mut columns = Vec::new();
    for row in rows {
        for (k, _) in &row.metrics {
            if seen.insert(k.as_str()) {
                columns.push(k.clone());
            }
        }
    }
    columns
}

fn csv_error(path: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// The axis values of a case, as cells show them.
fn axis_cells(sweep: &Sweep, case: usize) -> Vec<String> {
    sweep
        .axes
        .iter()
        .zip(sweep.levels(case))
        .map(|(a, l)| a.values[l].label())
        .collect()
}

/// Write `results.csv`.
pub fn write_results(sweep: &Sweep, rows: &[Row], path: &Path) -> Result<(), SweepError> {
    let columns = metric_columns(rows);
    let mut w = csv::Writer::from_path(path).map_err(|e| csv_error(path, e))?;
    let replicates = sweep.replicates > 1;
    let mut header = vec!["case".to_string()];
    if replicates {
        header.extend(["replicate".to_string(), "seed".to_string()]);
    }
    header.extend(sweep.axes.iter().map(|a| a.name.clone()));
    header.extend(["status".to_string(), "error".to_string()]);
    header.extend(columns.iter().cloned());
    w.write_record(&header).map_err(|e| csv_error(path, e))?;
    for row in rows {
        let mut record = vec![row.run.case.to_string()];
        if replicates {
            record.push(row.run.replicate.to_string());
            record.push(row.seed.map(|s| s.to_string()).unwrap_or_default());
        }
        record.extend(axis_cells(sweep, row.run.case));
        record.push(row.status.to_string());
        record.push(row.error.clone());
        record.extend(
            columns
                .iter()
                .map(|c| row.get(c).map(Cell::text).unwrap_or_default()),
        );
        w.write_record(&record).map_err(|e| csv_error(path, e))?;
    }
    w.flush().map_err(|e| csv_error(path, e))
}

/// Mean, sample standard deviation and 95 % interval of the mean (Student's t) of a metric
/// over a case's finished replicates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (n - 1); NaN below two values.
    pub sd: f64,
    /// `mean -+ t(0.975, n - 1) sd / sqrt(n)`; NaN below two values.
    pub low: f64,
    pub high: f64,
}

impl Interval {
    pub fn of(values: &[f64]) -> Option<Self> {
        use statrs::distribution::{ContinuousCDF, StudentsT};
        let mut running = Running::default();
        values.iter().for_each(|&v| running.push(v));
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = running.mean();
        if n < 2 {
            return Some(Self {
                n,
                mean,
                sd: f64::NAN,
                low: f64::NAN,
                high: f64::NAN,
            });
        }
        let sd = running.std() * (n as f64 / (n - 1) as f64).sqrt();
        let t = StudentsT::new(0.0, 1.0, (n - 1) as f64)
            .map(|d| d.inverse_cdf(0.975))
            .unwrap_or(f64::NAN);
        let half = t * sd / (n as f64).sqrt();
        Some(Self {
            n,
            mean,
            sd,
            low: mean - half,
            high: mean + half,
        })
    }

    /// Half the interval's width.
    pub fn half_width(&self) -> f64 {
        0.5 * (self.high - self.low)
    }
}

/// The interval of `metric` over case `case`'s finished runs.
pub fn case_interval(rows: &[Row], case: usize, metric: &str) -> Option<Interval> {
    let values: Vec<f64> = rows
        .iter()
        .filter(|r| r.run.case == case && r.status == "done")
        .filter_map(|r| r.get(metric).and_then(Cell::number))
        .filter(|v| v.is_finite())
        .collect();
    Interval::of(&values)
}

/// Write `results-by-case.csv`: a row a case and numeric metric.
pub fn write_by_case(sweep: &Sweep, rows: &[Row], path: &Path) -> Result<(), SweepError> {
    let columns: Vec<String> = metric_columns(rows)
        .into_iter()
        .filter(|c| {
            rows.iter()
                .any(|r| r.get(c).and_then(Cell::number).is_some())
        })
        .collect();
    let mut w = csv::Writer::from_path(path).map_err(|e| csv_error(path, e))?;
    let mut header = vec!["case".to_string()];
    header.extend(sweep.axes.iter().map(|a| a.name.clone()));
    header.extend(
        ["metric", "n", "mean", "sd", "ci95_low", "ci95_high"]
            .iter()
            .map(|s| s.to_string()),
    );
    w.write_record(&header).map_err(|e| csv_error(path, e))?;
    let cell = |x: f64| {
        if x.is_finite() {
            number_text(x)
        } else {
            String::new()
        }
    };
    for case in 0..sweep.case_count() {
        for metric in &columns {
            let mut record = vec![case.to_string()];
            record.extend(axis_cells(sweep, case));
            record.push(metric.clone());
            match case_interval(rows, case, metric) {
                Some(i) => record.extend([
                    i.n.to_string(),
                    cell(i.mean),
                    cell(i.sd),
                    cell(i.low),
                    cell(i.high),
                ]),
                None => record.extend([
                    "0".to_string(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                ]),
            }
            w.write_record(&record).map_err(|e| csv_error(path, e))?;
        }
    }
    w.flush().map_err(|e| csv_error(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Objects and lists flatten to dotted paths in document order; lists of strings are one
    /// cell; nulls are left out.
    #[test]
    fn flattening() {
        let text =
            r#"{"b": 1.5, "a": {"y": [1, 2], "x": true, "n": null}, "s": ["p 1", "p 2"], "e": []}"#;
        let flat = flatten_json(text).unwrap();
        assert_eq!(
            flat,
            vec![
                ("b".into(), Cell::Number(1.5)),
                ("a.y.0".into(), Cell::Number(1.0)),
                ("a.y.1".into(), Cell::Number(2.0)),
                ("a.x".into(), Cell::Bool(true)),
                ("s".into(), Cell::Text("p 1; p 2".into())),
            ]
        );
    }

    /// Wall times are dropped; a run's epochs become their count, first and last records.
    #[test]
    fn run_summaries() {
        let text = r#"{"wall_time_s": 3, "epochs": [{"epoch": 0, "wall_time_s": 1, "w": 5}, {"epoch": 1, "w": 6}, {"epoch": 2, "w": 7}], "life": {"hours": 0.9}}"#;
        let m = summary_metrics(text).unwrap();
        let get = |k: &str| m.iter().find(|(p, _)| p == k).map(|(_, c)| c.clone());
        assert_eq!(get("epochs.count"), Some(Cell::Number(3.0)));
        assert_eq!(get("epochs.first.w"), Some(Cell::Number(5.0)));
        assert_eq!(get("epochs.last.w"), Some(Cell::Number(7.0)));
        assert_eq!(get("epochs.last.epoch"), Some(Cell::Number(2.0)));
        assert_eq!(get("life.hours"), Some(Cell::Number(0.9)));
        assert!(m.iter().all(|(p, _)| !p.contains("wall_time")));
        assert!(m.iter().all(|(p, _)| !p.starts_with("epochs.1")));
    }

    /// Numbers read back bit for bit.
    #[test]
    fn numbers_round_trip() {
        for x in [0.0, 250.0, 0.425, 3.2061e-11, 1.0 / 3.0, -7.5e20, 1e-4] {
            let t = number_text(x);
            assert_eq!(t.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{t}");
        }
        assert_eq!(number_text(250.0), "250");
        assert_eq!(number_text(3.2e-11), "3.2e-11");
    }

    /// The interval of 1, 2, 3, 4: mean 2.5, sd sqrt(5/3), half width t(0.975, 3) sd / 2 with
    /// t = 3.182446305284263 (tables); to 1e-9.
    #[test]
    fn intervals() {
        let i = Interval::of(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(i.n, 4);
        assert!((i.mean - 2.5).abs() < 1e-12);
        let sd = (5.0f64 / 3.0).sqrt();
        assert!((i.sd - sd).abs() < 1e-12);
        let half = 3.182446305284263 * sd / 2.0;
        assert!((i.high - 2.5 - half).abs() < 1e-9, "{}", i.high);
        assert!((2.5 - i.low - half).abs() < 1e-9);
        let one = Interval::of(&[5.0]).unwrap();
        assert_eq!(one.mean, 5.0);
        assert!(one.sd.is_nan() && one.low.is_nan());
        assert!(Interval::of(&[]).is_none());
    }
}

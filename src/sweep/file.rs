//! Reading a sweep file (TOML): the top-level settings through serde (unknown keys rejected
//! with the file line), then `[axes]` and `[set]` walked with their spans, so that axes keep
//! the file's order and each value keeps the TOML text it was written as (what `--set` takes).

use super::{Axis, AxisValue, Sweep, SweepCommand, SweepError};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// The top level of a sweep file. `[axes]` and `[set]` are read again with their spans.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Top {
    base: String,
    command: SweepCommand,
    #[serde(default)]
    description: String,
    revolutions: Option<f64>,
    replicates: Option<u32>,
    replicate_perturbation_nm: Option<f64>,
    seed: Option<u64>,
    plots: Option<Vec<String>>,
    // Read here for their type only (tables); walked again with spans below.
    #[serde(rename = "axes")]
    _axes: toml::Table,
    #[serde(default, rename = "set")]
    _set: toml::Table,
}

/// Default distance of the replicates' start perturbation, nm: a few nanometres, far below the
/// micrometres of the Hertz deflections, enough to decorrelate the cage's chaotic impacts.
pub const DEFAULT_PERTURBATION_NM: f64 = 5.0;

/// "file:line:column" of a byte offset of `text`.
fn at(path: &str, text: &str, offset: usize) -> String {
    let before = text.get(..offset.min(text.len())).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    format!("{path}:{line}:{column}")
}

/// Read and check a sweep file (not yet its cases: [`Sweep::resolve`] does that).
pub fn load(path: &Path) -> Result<Sweep, SweepError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SweepError::Read {
        path: shown.clone(),
        reason: e.to_string(),
    })?;
    let top: Top = toml::from_str(&text).map_err(|e| SweepError::Parse {
        at: match e.span() {
            Some(span) => at(&shown, &text, span.start),
            None => shown.clone(),
        },
        message: e.message().trim().to_string(),
    })?;
    let root = DeTable::parse(&text).map_err(|e| SweepError::Parse {
        at: shown.clone(),
        message: e.message().to_string(),
    })?;
    let root = root.get_ref();
    let reader = Reader {
        path: &shown,
        text: &text,
    };
    let invalid = |key: &str, value: String, valid: &str| SweepError::Invalid {
        at: reader.position_of(root, key),
        key: key.to_string(),
        value,
        valid: valid.to_string(),
    };
    let replicates = top.replicates.unwrap_or(1);
    if replicates == 0 || replicates > 10_000 {
        return Err(invalid(
            "replicates",
            replicates.to_string(),
            "a count from 1 to 10000",
        ));
    }
    let perturbation_nm = top
        .replicate_perturbation_nm
        .unwrap_or(DEFAULT_PERTURBATION_NM);
    if top.replicate_perturbation_nm.is_some() && replicates < 2 {
        return Err(invalid(
            "replicate_perturbation_nm",
            perturbation_nm.to_string(),
            "only with replicates = 2 or more (a single run starts unperturbed)",
        ));
    }
    if !(perturbation_nm > 0.0 && perturbation_nm <= 1000.0) {
        return Err(invalid(
            "replicate_perturbation_nm",
            perturbation_nm.to_string(),
            "a distance above 0 and at most 1000 nm",
        ));
    }
    if top.seed.is_some() && replicates < 2 {
        return Err(invalid(
            "seed",
            format!("{:?}", top.seed),
            "only with replicates = 2 or more (it seeds their perturbations)",
        ));
    }
    if let Some(n) = top.revolutions {
        if top.command == SweepCommand::Run {
            return Err(invalid(
                "revolutions",
                n.to_string(),
                "only for command = \"dynamics\"; a run's epochs take run.revolutions (give it in [set])",
            ));
        }
        if !(n.is_finite() && n > 0.0) {
            return Err(invalid(
                "revolutions",
                n.to_string(),
                "a finite number of shaft revolutions above 0",
            ));
        }
    }
    let metrics = top
        .plots
        .unwrap_or_else(|| super::default_metrics(top.command));
    for m in &metrics {
        super::plots::check_metric(top.command, m).map_err(|valid| SweepError::Invalid {
            at: reader.position_of(root, "plots"),
            key: "plots".into(),
            value: format!("{m:?}"),
            valid,
        })?;
    }
    let axes = reader.axes(root)?;
    let set = reader.set(root)?;
    // No key may be given twice: by two axes, or by an axis and [set].
    let mut seen: Vec<(&str, String)> = Vec::new();
    for (key, owner) in axes
        .iter()
        .flat_map(|a| {
            a.keys
                .iter()
                .map(move |k| (k.as_str(), format!("axis `{}`", a.name)))
        })
        .chain(set.iter().map(|(k, _)| (k.as_str(), "[set]".to_string())))
    {
        if let Some((_, first)) = seen.iter().find(|(k, _)| *k == key) {
            return Err(SweepError::Invalid {
                at: shown.clone(),
                key: key.to_string(),
                value: format!("given by {first} and by {owner}"),
                valid: "each scenario key in at most one axis or [set] entry".to_string(),
            });
        }
        if replicates > 1 && key.starts_with("run.ball_start_perturbation") {
            return Err(SweepError::Invalid {
                at: shown.clone(),
                key: key.to_string(),
                value: owner,
                valid: "not with replicates: each replicate's perturbation is set by the sweep (replicate_perturbation_nm, seed)".to_string(),
            });
        }
        seen.push((key, owner));
    }
    let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    Ok(Sweep {
        path: path.to_path_buf(),
        base: base_dir.join(PathBuf::from(&top.base)),
        description: top.description,
        command: top.command,
        revolutions: top.revolutions,
        replicates,
        perturbation_nm: if replicates > 1 { perturbation_nm } else { 0.0 },
        seed: top.seed.unwrap_or(0),
        metrics,
        axes,
        set: set.into_iter().map(|(k, v)| format!("{k}={v}")).collect(),
    })
}

/// A leaf of `[axes]` or `[set]`: its dotted key path, where it sits, and its value.
struct Leaf<'t, 'i> {
    path: String,
    offset: usize,
    value: &'t Spanned<DeValue<'i>>,
}

struct Reader<'a> {
    path: &'a str,
    text: &'a str,
}

/// The keys of an axis written as a table.
const AXIS_TABLE_KEYS: [&str; 5] = ["values", "from", "to", "steps", "keys"];

impl Reader<'_> {
    fn raw(&self, value: &Spanned<DeValue<'_>>) -> String {
        self.text
            .get(value.span())
            .unwrap_or_default()
            .trim()
            .to_string()
    }

    fn at(&self, offset: usize) -> String {
        at(self.path, self.text, offset)
    }

    fn position_of(&self, root: &DeTable<'_>, key: &str) -> String {
        match root.get(key) {
            Some(v) => self.at(v.span().start),
            None => self.path.to_string(),
        }
    }

    /// Is `value` written as an inline table (`{ ... }`), to be taken whole?
    fn inline(&self, value: &Spanned<DeValue<'_>>) -> bool {
        self.text
            .get(value.span().start..)
            .is_some_and(|t| t.starts_with('{'))
    }

    /// The leaves under `table` in file order: dotted keys and sub-tables are walked into,
    /// inline tables (and, when `stop` says so, other tables) are leaves.
    fn leaves<'t, 'i>(
        &self,
        table: &'t DeTable<'i>,
        prefix: &str,
        stop: &dyn Fn(&DeTable<'i>) -> bool,
        out: &mut Vec<Leaf<'t, 'i>>,
    ) {
        for (key, value) in table {
            let path = if prefix.is_empty() {
                key.get_ref().to_string()
            } else {
                format!("{prefix}.{}", key.get_ref())
            };
            match value.get_ref() {
                DeValue::Table(t) if !self.inline(value) && !stop(t) => {
                    self.leaves(t, &path, stop, out)
                }
                _ => out.push(Leaf {
                    path,
                    offset: key.span().start,
                    value,
                }),
            }
        }
        out.sort_by_key(|l| l.offset);
    }

    fn section<'t, 'i>(
        &self,
        root: &'t DeTable<'i>,
        name: &str,
        stop: &dyn Fn(&DeTable<'i>) -> bool,
    ) -> Vec<Leaf<'t, 'i>> {
        let mut out = Vec::new();
        if let Some(DeValue::Table(t)) = root.get(name).map(|v| v.get_ref()) {
            self.leaves(t, "", stop, &mut out);
        }
        out
    }

    /// `[set]`: key paths and the TOML text of their values, in file order.
    fn set(&self, root: &DeTable<'_>) -> Result<Vec<(String, String)>, SweepError> {
        Ok(self
            .section(root, "set", &|_| false)
            .into_iter()
            .map(|l| (l.path, self.raw(l.value)))
            .collect())
    }

    /// `[axes]`, in file order.
    fn axes(&self, root: &DeTable<'_>) -> Result<Vec<Axis>, SweepError> {
        let is_axis_table = |t: &DeTable<'_>| {
            t.keys()
                .any(|k| AXIS_TABLE_KEYS.contains(&k.get_ref().as_ref()))
        };
        let leaves = self.section(root, "axes", &is_axis_table);
        if leaves.is_empty() {
            return Err(SweepError::Invalid {
                at: self.position_of(root, "axes"),
                key: "axes".into(),
                value: "no axis".into(),
                valid: "at least one axis: \"scenario.key\" = [values] or = { from = A, to = B, steps = N }".into(),
            });
        }
        leaves.iter().map(|l| self.axis(l)).collect()
    }

    fn axis(&self, leaf: &Leaf<'_, '_>) -> Result<Axis, SweepError> {
        let name = leaf.path.clone();
        let key = format!("axes.\"{name}\"");
        let fail = |offset: usize, value: String, valid: &str| SweepError::Invalid {
            at: self.at(offset),
            key: key.clone(),
            value,
            valid: valid.to_string(),
        };
        const FORMS: &str = "a list of values [a, b, ...], or a table { from = A, to = B, steps = N } or { values = [...] }, optionally with keys = [\"scenario.key\", ...] to set several keys to each value";
        let raw = self.raw(leaf.value);
        let (keys, values) = match leaf.value.get_ref() {
            DeValue::Array(items) => (
                vec![name.clone()],
                self.list(leaf.value.span().start, items, &fail)?,
            ),
            DeValue::Table(t) => {
                let field = |k: &str| t.get(k);
                if let Some((k, v)) = t
                    .iter()
                    .find(|(k, _)| !AXIS_TABLE_KEYS.contains(&k.get_ref().as_ref()))
                {
                    return Err(fail(
                        k.span().start,
                        format!("{} = {}", k.get_ref(), self.raw(v)),
                        &format!("an axis table has only the keys {AXIS_TABLE_KEYS:?}"),
                    ));
                }
                let keys = match field("keys") {
                    None => vec![name.clone()],
                    Some(v) => match v.get_ref() {
                        DeValue::Array(items)
                            if !items.is_empty() && items.iter().all(|i| i.get_ref().is_str()) =>
                        {
                            items
                                .iter()
                                .filter_map(|i| i.get_ref().as_str().map(str::to_string))
                                .collect()
                        }
                        _ => {
                            return Err(fail(
                                v.span().start,
                                self.raw(v),
                                "keys = [\"scenario.key\", ...]: a non-empty list of scenario key paths",
                            ));
                        }
                    },
                };
                let values = match (field("values"), field("from"), field("to"), field("steps")) {
                    (Some(v), None, None, None) => match v.get_ref() {
                        DeValue::Array(items) => self.list(v.span().start, items, &fail)?,
                        _ => return Err(fail(v.span().start, self.raw(v), "values = [a, b, ...]")),
                    },
                    (None, Some(from), Some(to), Some(steps)) => {
                        self.range(from, to, steps, &fail)?
                    }
                    _ => return Err(fail(leaf.offset, raw, FORMS)),
                };
                (keys, values)
            }
            _ => return Err(fail(leaf.value.span().start, raw, FORMS)),
        };
        if let Some(k) = keys
            .iter()
            .find(|k| k.is_empty() || k.split('.').any(|p| p.trim().is_empty()))
        {
            return Err(fail(
                leaf.offset,
                format!("{k:?}"),
                "a dotted scenario key path such as operating.radial_load_n",
            ));
        }
        Ok(Axis { name, keys, values })
    }

    fn list(
        &self,
        offset: usize,
        items: &[Spanned<DeValue<'_>>],
        fail: &dyn Fn(usize, String, &str) -> SweepError,
    ) -> Result<Vec<AxisValue>, SweepError> {
        if items.is_empty() {
            return Err(fail(offset, "[]".into(), "at least one value"));
        }
        let mut values: Vec<AxisValue> = Vec::new();
        for item in items {
            let v = AxisValue::from_toml_text(&self.raw(item))
                .map_err(|(text, reason)| fail(item.span().start, text, &reason))?;
            if values.iter().any(|w| w.value == v.value) {
                return Err(fail(
                    item.span().start,
                    v.text,
                    "each value once (a repeated value would run the same case twice)",
                ));
            }
            values.push(v);
        }
        Ok(values)
    }

    fn range(
        &self,
        from: &Spanned<DeValue<'_>>,
        to: &Spanned<DeValue<'_>>,
        steps: &Spanned<DeValue<'_>>,
        fail: &dyn Fn(usize, String, &str) -> SweepError,
    ) -> Result<Vec<AxisValue>, SweepError> {
        let number = |v: &Spanned<DeValue<'_>>, what: &str| {
            AxisValue::from_toml_text(&self.raw(v))
                .ok()
                .and_then(|a| a.number())
                .filter(|x| x.is_finite())
                .ok_or_else(|| fail(v.span().start, self.raw(v), what))
        };
        let a = number(from, "from = a finite number")?;
        let b = number(to, "to = a finite number")?;
        let n = match steps.get_ref() {
            DeValue::Integer(_) => self.raw(steps).parse::<u32>().ok(),
            _ => None,
        }
        .filter(|n| (2..=10_000).contains(n))
        .ok_or_else(|| {
            fail(
                steps.span().start,
                self.raw(steps),
                "steps = a count from 2 to 10000 (the values from `from` to `to`, both included)",
            )
        })?;
        if a == b {
            return Err(fail(
                to.span().start,
                self.raw(to),
                "a value other than `from`",
            ));
        }
        Ok((0..n)
            .map(|i| {
                let x = a + (b - a) * f64::from(i) / f64::from(n - 1);
                // Twelve significant figures: 0.425, not 0.42500000000000004.
                let x: f64 = format!("{x:.11e}").parse().unwrap_or(x);
                AxisValue::number_value(x)
            })
            .collect())
    }
}

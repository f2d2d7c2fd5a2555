//! What the integration tests share: the repository's files, the reference scenario and the
//! models compiled from it.

// Every test crate compiles this module and uses a part of it.
#![allow(dead_code)]

use cagewear::model::Model;
use std::path::{Path, PathBuf};

/// `path` (relative to the repository root) as an absolute path.
pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The reference scenario file.
pub fn reference() -> PathBuf {
    repo("scenarios/reference.toml")
}

/// The model of the scenario file at `path` with `overrides` (`--set` forms, e.g.
/// `"operating.radial_load_n=0"`), compiled as the command line compiles it.
pub fn model_of(path: &Path, overrides: &[&str]) -> Model {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let loaded = cagewear::scenario::load(path, &overrides)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Model::from_loaded(&loaded)
}

/// The reference scenario's model with `overrides`.
pub fn model(overrides: &[&str]) -> Model {
    model_of(&reference(), overrides)
}

/// The reference's fast loop with `overrides`, `revolutions` long from its quasi-static start,
/// with every standard observer (`cagewear::observed::run_observed`); panics if it fails.
pub fn observe(overrides: &[&str], revolutions: f64) -> cagewear::observed::Observed {
    let m = model(overrides);
    let setup = cagewear::dynamics::Setup::new(&m, &m.operating).unwrap();
    let observed = cagewear::observed::run_observed(
        &m,
        &setup,
        &setup.start,
        revolutions,
        &mut cagewear::dynamics::observe::Fanout { sinks: vec![] },
    );
    observed.outcome.as_ref().unwrap();
    observed
}

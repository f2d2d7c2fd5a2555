//! What the benchmarks share: the repository's files and the reference scenario.

// Every benchmark compiles this module and uses a part of it.
#![allow(dead_code)]

use cagewear::model::Model;
use cagewear::scenario::LoadedScenario;
use std::path::{Path, PathBuf};

/// `path` (relative to the repository root) as an absolute path.
pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The reference scenario with `overrides` (`--set` forms).
pub fn reference_scenario(overrides: &[String]) -> LoadedScenario {
    cagewear::scenario::load(&repo("scenarios/reference.toml"), overrides)
        .expect("reference scenario")
}

/// The reference scenario's model with `overrides`, compiled as the command line compiles it.
pub fn reference(overrides: &[String]) -> Model {
    Model::from_loaded(&reference_scenario(overrides))
}

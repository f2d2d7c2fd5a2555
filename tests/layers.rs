//! The library's layers depend one way: each top-level module of `src/` names only modules of
//! lower layers (read from the sources: every `crate::module` in a line of code, comments
//! left out). In particular nothing the dynamics is built from names `output`, and `output`
//! depends on nothing above it but the records it writes. `src/lib.rs` documents the layers.

use std::collections::BTreeMap;
use std::path::Path;

/// Lowest first. A module may name a module of its own or a higher layer only where listed
/// in `EXCEPTIONS`.
const LAYERS: &[&[&str]] = &[
    &["scenario"],
    &["contact", "files", "statistics", "wide_vectors"],
    &["model"],
    &["operating"],
    &["geometry"],
    &["interfaces"],
    &["quasi_static"],
    &["dynamics"],
    &["wear", "stability"],
    &["observed"],
    &["cosim"],
    &["output"],
    &["sweep"],
];
/// The scenario's validation checks the free contact angle with the model's groove geometry
/// (`model::geometry`, pure functions of the scenario's numbers).
const EXCEPTIONS: &[(&str, &str)] = &[("scenario", "model")];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&module))
}

/// `crate::x` names in the code lines of `text` (comments and doc comments left out).
fn named_modules(text: &str) -> Vec<String> {
    let mut found = Vec::new();
    for line in text.lines() {
        let code = match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        };
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                found.push(name);
            }
        }
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable source folder") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_module_names_only_lower_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut wrong: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut seen = 0;
    for file in &files {
        let relative = file.strip_prefix(&src).unwrap();
        let first = relative.components().next().unwrap().as_os_str();
        let module = first.to_string_lossy().trim_end_matches(".rs").to_string();
        // The binary (main.rs, cli) sits above every layer; lib.rs only declares them.
        if ["main", "cli", "lib"].contains(&module.as_str()) {
            continue;
        }
        let own = layer_of(&module)
            .unwrap_or_else(|| panic!("src/{module} is in no layer of this test: add it"));
        let text = std::fs::read_to_string(file).unwrap();
        for named in named_modules(&text) {
            seen += 1;
            let other = layer_of(&named).unwrap_or_else(|| {
                panic!("{} names crate::{named}, in no layer", relative.display())
            });
            let allowed = named == module
                || other < own
                || EXCEPTIONS.contains(&(module.as_str(), named.as_str()));
            if !allowed {
                wrong
                    .entry(relative.display().to_string())
                    .or_default()
                    .push(named);
            }
        }
    }
    assert!(seen > 50, "the sources were read ({seen} crate:: names)");
    assert!(
        wrong.is_empty(),
        "modules naming a layer above or beside their own: {wrong:?}"
    );
}

/// The reader itself: comments are left out, paths are found.
#[test]
fn named_modules_reads_code_not_comments() {
    let text = "use crate::dynamics::observe::Sink; // crate::output\n/// [`crate::cosim`]\nlet x = crate::wear::rates::f();";
    assert_eq!(named_modules(text), vec!["dynamics", "wear"]);
}

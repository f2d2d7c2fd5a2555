//! Bad input gives a clear error and exit status 2, never a panic.
//!
//! Two batteries: the malformed files in `tests/broken/` (empty, binary garbage, syntax errors,
//! absurd nesting and numbers), and one-value edits of the reference scenario, each written to a
//! file and checked through the `cagewear check` command. Every case names what the message must
//! contain: the key, and words of what is valid.

mod common;

use common::{reference, repo};
use std::process::Command;

fn cagewear(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cagewear"))
        .args(args)
        .output()
        .expect("run cagewear");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Status 2, no panic, and every expected fragment in the message.
fn assert_input_error(args: &[&str], expected: &[&str], case: &str) {
    let (status, _, stderr) = cagewear(args);
    assert_eq!(status, 2, "{case}: exit status {status}, stderr:\n{stderr}");
    assert!(!stderr.contains("panicked"), "{case}: panicked:\n{stderr}");
    for fragment in expected {
        assert!(
            stderr.contains(fragment),
            "{case}: message lacks `{fragment}`:\n{stderr}"
        );
    }
}

#[test]
fn malformed_files_are_rejected_with_status_2() {
    let cases: &[(&str, &[&str])] = &[
        ("empty.toml", &["missing field `name`"]),
        ("binary_garbage.toml", &["not UTF-8"]),
        ("syntax_error.toml", &["syntax_error.toml:1:"]),
        ("missing_sections.toml", &["missing field `bearing`"]),
        ("bare_value.toml", &["bare_value.toml:2:"]),
        ("deep_nesting.toml", &["deep_nesting.toml"]),
        ("huge_numbers.toml", &["huge_numbers.toml:3:"]),
        (
            "negative_count.toml",
            &["bearing.ball_count", "negative_count.toml:3:"],
        ),
    ];
    for (file, expected) in cases {
        let path = repo(&format!("tests/broken/{file}"));
        assert_input_error(&["check", path.to_str().unwrap()], expected, file);
    }
    assert_input_error(
        &["check", "no/such/file.toml"],
        &["cannot read scenario `no/such/file.toml`"],
        "missing file",
    );
}

/// An edit of the reference scenario: replace the line that starts with `key =` in `section`
/// (or insert `replacement` after the section header when `key` is empty).
struct Edit {
    section: &'static str,
    key: &'static str,
    replacement: &'static str,
    expected: &'static [&'static str],
}

fn apply(reference: &str, edit: &Edit) -> String {
    let header = format!("[{}]", edit.section);
    let mut in_section = edit.section.is_empty();
    let mut done = false;
    let mut out = String::new();
    for line in reference.lines() {
        let trimmed = line.trim_start();
        if trimmed.starts_with('[') {
            in_section = trimmed.starts_with(&header);
            if in_section && edit.key.is_empty() && !done {
                out.push_str(line);
                out.push('\n');
                out.push_str(edit.replacement);
                out.push('\n');
                done = true;
                continue;
            }
        }
        if in_section
            && !done
            && !edit.key.is_empty()
            && trimmed.starts_with(&format!("{} =", edit.key))
        {
            out.push_str(edit.replacement);
            out.push('\n');
            done = true;
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    assert!(
        done,
        "edit of [{}] {} found nothing to change",
        edit.section, edit.key
    );
    out
}

#[test]
fn invalid_values_name_key_value_and_what_is_valid() {
    let reference = std::fs::read_to_string(reference()).unwrap();
    let edits = [
        Edit {
            section: "bearing",
            key: "",
            replacement: "ball_diamter_mm = 7.8",
            expected: &[
                "unknown field `ball_diamter_mm`",
                "key `bearing.ball_diamter_mm`",
            ],
        },
        Edit {
            section: "bearing",
            key: "ball_count",
            replacement: "ball_count = \"twelve\"",
            expected: &["key `bearing.ball_count`", "invalid type"],
        },
        Edit {
            section: "bearing",
            key: "ball_count",
            replacement: "",
            expected: &["missing field `ball_count`"],
        },
        Edit {
            section: "bearing",
            key: "ball_diameter_mm",
            replacement: "ball_diameter_mm = -7.8125",
            expected: &["bearing.ball_diameter_mm = -7.8125", "positive"],
        },
        Edit {
            section: "bearing",
            key: "ball_count",
            replacement: "ball_count = 18",
            expected: &["bearing.ball_count = 18", "do not overlap"],
        },
        Edit {
            section: "bearing",
            key: "",
            replacement: "diametral_clearance_mm = 0.05",
            expected: &["exactly one of"],
        },
        Edit {
            section: "bearing",
            key: "free_contact_angle_deg",
            replacement: "diametral_clearance_mm = -0.01",
            expected: &["bearing.diametral_clearance_mm = -0.01", "zero or more"],
        },
        Edit {
            section: "inner_race",
            key: "curvature_factor",
            replacement: "curvature_factor = 0.5",
            expected: &["inner_race.curvature_factor = 0.5", "above 0.5"],
        },
        Edit {
            section: "outer_race",
            key: "curvature_factor",
            replacement: "curvature_factor = 0.45",
            expected: &["outer_race.curvature_factor = 0.45", "above 0.5"],
        },
        Edit {
            section: "materials.cage",
            key: "elastic_modulus_pa",
            replacement: "elastic_modulus_pa = 0.0",
            expected: &["materials.cage.elastic_modulus_pa = 0", "positive"],
        },
        Edit {
            section: "materials.ball",
            key: "poisson_ratio",
            replacement: "poisson_ratio = 0.5",
            expected: &["materials.ball.poisson_ratio = 0.5", "below 0.5"],
        },
        Edit {
            section: "materials.inner_race",
            key: "poisson_ratio",
            replacement: "poisson_ratio = -1.0",
            expected: &["materials.inner_race.poisson_ratio = -1", "above -1"],
        },
        Edit {
            section: "cage",
            key: "inside_diameter_mm",
            replacement: "inside_diameter_mm = 39.0",
            expected: &["cage.inside_diameter_mm = 39", "fit between the races"],
        },
        Edit {
            section: "cage",
            key: "outside_diameter_mm",
            replacement: "outside_diameter_mm = 48.0",
            expected: &["cage.outside_diameter_mm = 48", "fit between the races"],
        },
        Edit {
            section: "cage.pocket",
            key: "clearance_mm",
            replacement: "clearance_mm = 3.0",
            expected: &["cage.pocket.clearance_mm = 3", "pockets do not overlap"],
        },
        Edit {
            section: "cage.pocket",
            key: "clearance_mm",
            replacement: "clearance_mm = -0.1",
            expected: &["cage.pocket.clearance_mm = -0.1", "positive"],
        },
        Edit {
            section: "cage.pocket",
            key: "shape",
            replacement: "shape = \"square\"",
            expected: &["key `cage.pocket.shape`", "unknown variant `square`"],
        },
        Edit {
            section: "cosim",
            key: "max_epochs",
            replacement: "max_epochs = 80\nsegments = \"alternating\"",
            expected: &[
                "key `cosim.segments`",
                "unknown variant `alternating`",
                "expected `in_order` or `cycle_averaged`",
            ],
        },
        Edit {
            section: "operating",
            key: "thrust_load_n",
            replacement: "thrust_load_n = nan",
            expected: &["operating.thrust_load_n = NaN"],
        },
        Edit {
            section: "operating",
            key: "shaft_speed_rpm",
            replacement: "shaft_speed_rpm = inf",
            expected: &["operating.shaft_speed_rpm = inf"],
        },
        Edit {
            section: "operating",
            key: "radial_load_angle_deg",
            replacement: "radial_load_angle_deg = nan",
            expected: &[
                "operating.radial_load_angle_deg = NaN",
                "a finite angle in degrees",
            ],
        },
        Edit {
            section: "operating",
            key: "tilting_moment_y_n_m",
            replacement: "tilting_moment_y_n_m = inf",
            expected: &["operating.tilting_moment_y_n_m = inf", "a finite number"],
        },
        Edit {
            section: "operating",
            key: "tilting_moment_z_n_m",
            replacement: "tilting_moment_z_n_m = -inf",
            expected: &["operating.tilting_moment_z_n_m = -inf", "a finite number"],
        },
        // The one-component moment of before is gone: its key is unknown, and the message
        // lists the keys that are valid.
        Edit {
            section: "operating",
            key: "tilting_moment_z_n_m",
            replacement: "tilting_moment_n_m = 1.0",
            expected: &[
                "unknown field `tilting_moment_n_m`",
                "key `operating.tilting_moment_n_m`",
                "tilting_moment_z_n_m",
            ],
        },
        Edit {
            section: "bearing",
            key: "ball_diameter_mm",
            replacement: "ball_diameter_mm = 1e300",
            expected: &["bearing.pitch_diameter_mm"],
        },
        Edit {
            section: "ball_race",
            key: "traction",
            replacement: "traction = { model = \"linear_to_limit\", limit = -0.1, slip_at_limit_m_s = 0.1 }",
            expected: &["ball_race.traction.limit = -0.1"],
        },
    ];
    let dir = std::env::temp_dir().join(format!("cagewear-broken-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (n, edit) in edits.iter().enumerate() {
        let path = dir.join(format!("case{n:02}.toml"));
        std::fs::write(&path, apply(&reference, edit)).unwrap();
        let case = format!(
            "case {n}: [{}] {} -> {}",
            edit.section, edit.key, edit.replacement
        );
        assert_input_error(&["check", path.to_str().unwrap()], edit.expected, &case);
        // Validation errors point at the file line of the key.
        let (_, _, stderr) = cagewear(&["check", path.to_str().unwrap()]);
        assert!(
            stderr.contains(&format!("case{n:02}.toml:")),
            "{case}: no file position:\n{stderr}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_overrides_are_rejected_with_status_2() {
    let reference = reference();
    let r = reference.to_str().unwrap();
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["--set", "bearing.nope=1"],
            &["--set bearing.nope=1", "unknown field `nope`"],
        ),
        (
            &["--set", "bearing.ball_count=abc"],
            &["--set bearing.ball_count=abc", "invalid type"],
        ),
        (
            &["--set", "bearing.ball_count"],
            &["expected key.path=value"],
        ),
        (
            &["--set", "cosim.duty_cycle.5.duration_h=1"],
            &["past the end"],
        ),
        (&["--set", "bearing.ball_count.x=1"], &["has no keys"]),
        // A duty segment's own load direction, moment and outer ring speed.
        (
            &["--set", "cosim.duty_cycle.0.radial_load_angle_deg=inf"],
            &[
                "cosim.duty_cycle.0.radial_load_angle_deg = inf",
                "a finite angle in degrees",
            ],
        ),
        (
            &["--set", "cosim.duty_cycle.0.tilting_moment_y_n_m=nan"],
            &[
                "cosim.duty_cycle.0.tilting_moment_y_n_m = NaN",
                "a finite number",
            ],
        ),
        (
            &["--set", "cosim.duty_cycle.0.tilting_moment_z_n_m=-inf"],
            &[
                "cosim.duty_cycle.0.tilting_moment_z_n_m = -inf",
                "a finite number",
            ],
        ),
        (
            &["--set", "cosim.duty_cycle.0.outer_race_speed_rpm=2e6"],
            &[
                "cosim.duty_cycle.0.outer_race_speed_rpm = 2000000",
                "a number from -1000000 to 1000000",
            ],
        ),
        (
            &["--set", "operating.thrust_load_n=-5"],
            &[
                "--set operating.thrust_load_n=-5",
                "operating.thrust_load_n = -5",
            ],
        ),
        (&["--set", "=3"], &["dotted key path"]),
        (
            &["--set", "output.plot_window_revolutions=0"],
            &["output.plot_window_revolutions = 0"],
        ),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["check", r];
        args.extend_from_slice(extra);
        assert_input_error(&args, expected, &format!("{extra:?}"));
    }
}

#[test]
fn overrides_change_the_resolved_scenario() {
    let reference = reference();
    let (status, stdout, stderr) = cagewear(&[
        "check",
        reference.to_str().unwrap(),
        "--set",
        "operating.shaft_speed_rpm=40000",
        "--set",
        "cage.pocket.shape=spherical",
        "--set",
        "cosim.duty_cycle.0.duration_h=12.5",
    ]);
    assert_eq!(status, 0, "{stderr}");
    assert!(stdout.contains("shaft_speed_rpm = 40000.0"), "{stdout}");
    assert!(stdout.contains("shape = \"spherical\""), "{stdout}");
    assert!(stdout.contains("duration_h = 12.5"), "{stdout}");
}

#[test]
fn shipped_scenarios_check_clean() {
    for file in [
        "scenarios/reference.toml",
        "scenarios/reference-low-friction.toml",
        "scenarios/light-radial-load.toml",
    ] {
        let (status, stdout, stderr) = cagewear(&["check", repo(file).to_str().unwrap()]);
        assert_eq!(status, 0, "{file}: {stderr}");
        assert!(stdout.contains("diametral clearance"), "{file}: {stdout}");
    }
}

/// A mesh file the scenario names is read and validated when the scenario loads: a missing
/// file and a file that is no closed-enough surface (one triangle facing the wrong way) stop
/// `check` with status 2 and the file's name, before any work.
#[test]
fn bad_mesh_files_fail_at_load_with_status_2() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("bad-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // One triangle far from the pocket, its normal pointing away from the pocket axis.
    let wrong = dir.join("wrong-way.obj");
    std::fs::write(&wrong, "v 10 0 -1\nv 10 1 1\nv 10 -1 1\nf 1 2 3\n").unwrap();
    let reference = reference();
    for (file, fragment) in [
        (dir.join("missing.obj"), "missing.obj"),
        (wrong.clone(), "wrong-way.obj"),
    ] {
        let set = format!("cage.pocket.mesh={}", file.display());
        assert_input_error(
            &["check", reference.to_str().unwrap(), "--set", &set],
            &[fragment],
            &set,
        );
    }
}

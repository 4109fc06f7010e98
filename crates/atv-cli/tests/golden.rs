//! The command prints exactly the files in `fixtures/golden/`, which
//! `atv-external-check` reproduces through the `atv` facade alone: the JSON keys and
//! numbers of `atv attitude`, `atv plan` and `atv sweep --over` are the library's records,
//! byte for byte.

use std::path::PathBuf;

// Not every shared helper is used here.
#[allow(dead_code)]
mod common;
use common::{atv, stderr, stdout};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn assert_prints(args: &[&str], golden: &str) {
    let path = root().join("fixtures/golden").join(golden);
    let expected =
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let output = atv(args);
    assert_eq!(output.status.code(), Some(0), "stderr: {}", stderr(&output));
    assert!(
        stdout(&output) == expected,
        "atv {} differs from {golden}",
        args.join(" ")
    );
}

#[test]
fn attitude_json_is_the_golden_file() {
    assert_prints(
        &["attitude", "--stroke-change-mm", "-26", "--format", "json"],
        "attitude-paper-m26.json",
    );
    let three = root().join("fixtures/vehicles/three-unit.json");
    assert_prints(
        &[
            "--vehicle",
            three.to_str().expect("utf-8 path"),
            "attitude",
            "--cylinder-stroke-changes-mm=-10,5.5,3,-0.1",
            "--format",
            "json",
        ],
        "attitude-three-unit.json",
    );
}

#[test]
fn plan_json_is_the_golden_file() {
    assert_prints(
        &[
            "plan",
            "--wall-height-mm",
            "400",
            "--sample-s",
            "0.1",
            "--format",
            "json",
        ],
        "plan-paper-400.json",
    );
}

#[test]
fn design_sweep_json_lines_are_the_golden_file() {
    assert_prints(
        &[
            "sweep",
            "--from-mm",
            "-20",
            "--to-mm",
            "20",
            "--step-mm",
            "10",
            "--over",
            "units[*].suspension.torsion_stiffness_n_m_per_rad=60:180:40",
            "--over",
            "units[0].mass_kg=400:600:100",
            "--compact",
            "--format",
            "jsonl",
        ],
        "sweep-over-paper.jsonl",
    );
}

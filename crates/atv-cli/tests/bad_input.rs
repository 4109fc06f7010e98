//! Bad input to the `atv` binary, case by case: the contract is the same for every way a
//! user can get it wrong — exit code 2, nothing on stdout (a command builds its whole
//! output before printing), a message on stderr that names the field, flag or file
//! position at fault, and never a panic.
//!
//! Broken vehicle files (malformed or truncated JSON, unknown, mistyped or missing fields,
//! zero, negative and absurdly large values) are written into a per-test temporary
//! directory, derived from `fixtures/vehicles/paper.json`, and fed both to
//! `atv vehicle check FILE` and to `atv mechanism --vehicle FILE` (and `attitude`). Bad
//! flags (`--set` overrides that are NaN, malformed or name no field; strokes out of range;
//! unclimbable walls; negative speeds) are each run against at least two commands.

use std::path::{Path, PathBuf};

mod common;
use common::{assert_bad_input, atv, stderr, stdout};

const PAPER: &str = include_str!("../../../fixtures/vehicles/paper.json");

/// A temporary directory for one test, removed when dropped.
struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    fn new(test: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("atv-bad-input-{test}-{}", std::process::id()));
        // A leftover from an earlier run with the same process id is stale.
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create the scratch directory");
        Scratch { dir }
    }

    /// Writes `text` to `name` in the directory and returns its path.
    fn file(&self, name: &str, text: &str) -> PathBuf {
        let path = self.dir.join(name);
        std::fs::write(&path, text).expect("write the vehicle file");
        path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// The paper vehicle file with the first occurrence of `from` replaced by `to`.
fn paper_with(from: &str, to: &str) -> String {
    assert!(PAPER.contains(from), "paper.json has no `{from}`");
    PAPER.replacen(from, to, 1)
}

/// 1-based line of byte offset `at` in `text`.
fn line_of(text: &str, at: usize) -> usize {
    text[..at].matches('\n').count() + 1
}

/// Runs a broken file through `vehicle check FILE`, `mechanism --vehicle FILE` and
/// `attitude --vehicle FILE`, each of which must name the file and every needle.
fn assert_bad_file(path: &Path, needles: &[&str]) {
    let file = path.to_str().expect("utf-8 temp path");
    let mut all: Vec<&str> = vec![file];
    all.extend_from_slice(needles);
    assert_bad_input(&["mechanism", "--vehicle", file], &all);
    assert_bad_input(
        &["attitude", "--stroke-change-mm", "0", "--vehicle", file],
        &all,
    );
    all.push("is not a valid vehicle file");
    assert_bad_input(&["vehicle", "check", file], &all);
}

#[test]
fn the_paper_file_itself_is_accepted() {
    // The baseline every broken file below is derived from.
    let scratch = Scratch::new("baseline");
    let path = scratch.file("paper.json", PAPER);
    let file = path.to_str().unwrap();
    let output = atv(&["vehicle", "check", file]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert!(stdout(&output).contains("valid vehicle"));
    let output = atv(&["mechanism", "--vehicle", file, "--format", "json"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let out: serde_json::Value = serde_json::from_str(&stdout(&output)).unwrap();
    let capacity = out["pitch_up_capacity_max_n_m"].as_f64().unwrap();
    assert!((capacity - 2650.72).abs() < 0.01, "{capacity}");
}

#[test]
fn malformed_json_names_the_line() {
    let scratch = Scratch::new("malformed");
    // A missing comma after the front unit's mass: serde_json stops at the next key, on
    // the following line.
    let from = "\"mass_kg\": 450.0,";
    let at = PAPER.find(from).unwrap();
    let text = paper_with(from, "\"mass_kg\": 450.0");
    let line = format!("line {}, column", line_of(PAPER, at) + 1);
    let path = scratch.file("missing-comma.json", &text);
    assert_bad_file(&path, &[&line, "expected `,` or `}`"]);

    // A stray closing brace, and trailing text after a complete object.
    let path = scratch.file(
        "extra-brace.json",
        &paper_with("\"units\": [", "\"units\": }["),
    );
    assert_bad_file(&path, &["line 4, column"]);
    let path = scratch.file("trailing.json", &format!("{PAPER}\n{{}}\n"));
    assert_bad_file(&path, &["trailing characters after the vehicle object"]);

    // JSON has no NaN literal: a file cannot smuggle one in.
    let path = scratch.file(
        "nan.json",
        &paper_with("\"mass_kg\": 450.0", "\"mass_kg\": NaN"),
    );
    let line = format!("line {}, column", line_of(PAPER, at));
    assert_bad_file(&path, &[&line]);
}

#[test]
fn truncated_and_empty_files_name_where_they_end() {
    let scratch = Scratch::new("truncated");
    // Cut inside the word "suspension" of the front unit.
    let cut = PAPER.find("\"suspension\"").unwrap() + 5;
    let text = &PAPER[..cut];
    let line = format!("line {}, column", line_of(text, text.len()));
    let path = scratch.file("truncated.json", text);
    assert_bad_file(&path, &[&line, "EOF while parsing"]);
    // Cut after a complete line, in the middle of the units list.
    let cut = PAPER.find("\"joints\"").unwrap();
    let path = scratch.file("truncated-at-joints.json", &PAPER[..cut]);
    assert_bad_file(&path, &["EOF while parsing"]);
    let path = scratch.file("empty.json", "");
    assert_bad_file(&path, &["line 1, column 0", "EOF while parsing a value"]);
}

#[test]
fn an_unknown_field_is_named_with_its_path() {
    let scratch = Scratch::new("unknown");
    let path = scratch.file(
        "unknown.json",
        &paper_with(
            "\"bump_stop_angle_deg\": 0.0",
            "\"bump_stop_angle_deg\": 0.0, \"damping_n_s_per_m\": 900.0",
        ),
    );
    assert_bad_file(
        &path,
        &[
            "units[0].suspension.damping_n_s_per_m",
            "unknown field `damping_n_s_per_m`",
        ],
    );
    let path = scratch.file(
        "unknown-top.json",
        &paper_with(
            "\"gravity_m_s2\": 9.81,",
            "\"gravity_m_s2\": 9.81, \"colour\": \"red\",",
        ),
    );
    assert_bad_file(&path, &["colour", "unknown field"]);
}

#[test]
fn a_wrong_type_is_named_with_its_path() {
    let scratch = Scratch::new("wrong-type");
    let path = scratch.file(
        "string-length.json",
        &paper_with(
            "\"link_length_mm\": 370.73",
            "\"link_length_mm\": \"370.73\"",
        ),
    );
    assert_bad_file(
        &path,
        &[
            "joints[0].link_length_mm",
            "invalid type: string \"370.73\"",
        ],
    );
    let path = scratch.file(
        "fractional-count.json",
        &paper_with(
            "\"road_wheels_per_side\": 6",
            "\"road_wheels_per_side\": 6.5",
        ),
    );
    assert_bad_file(&path, &["units[0].road_wheels_per_side", "invalid type"]);
    let path = scratch.file(
        "object-for-number.json",
        &paper_with("\"efficiency\": 0.9", "\"efficiency\": {\"value\": 0.9}"),
    );
    assert_bad_file(&path, &["joints[0].efficiency", "invalid type"]);
}

#[test]
fn a_missing_field_is_named_with_its_path() {
    let scratch = Scratch::new("missing");
    let path = scratch.file(
        "no-pivot-span.json",
        &paper_with("      \"pivot_span_mm\": 1080.0,\n", ""),
    );
    assert_bad_file(&path, &["units[0]", "missing field `pivot_span_mm`"]);
    let path = scratch.file(
        "no-ground.json",
        &paper_with(
            ",\n  \"ground\": {\n    \"friction_coefficient\": 0.68,\n    \"shear_displacement_m\": 0.12,\n    \"edge_friction_coefficient\": 0.8\n  }",
            "",
        ),
    );
    assert_bad_file(&path, &["missing field `ground`"]);
}

#[test]
fn zero_and_negative_values_are_named_with_the_bound() {
    let scratch = Scratch::new("non-positive");
    let cases = [
        (
            "\"arm_length_mm\": 130.5",
            "\"arm_length_mm\": 0",
            "units[0].suspension.arm_length_mm = 0: must be > 0",
        ),
        (
            "\"width_mm\": 230.0",
            "\"width_mm\": -230.0",
            "track.width_mm = -230: must be > 0",
        ),
        (
            "\"mass_kg\": 450.0",
            "\"mass_kg\": -0.0",
            "units[0].mass_kg = -0: must be > 0",
        ),
        (
            "\"link_length_mm\": 370.73",
            "\"link_length_mm\": -370.73",
            "joints[0].link_length_mm = -370.73: must be > 0",
        ),
    ];
    for (index, (from, to, needle)) in cases.into_iter().enumerate() {
        let path = scratch.file(&format!("case-{index}.json"), &paper_with(from, to));
        assert_bad_file(&path, &[needle]);
    }
    // Every problem at once, in file order.
    let text = paper_with("\"arm_length_mm\": 130.5", "\"arm_length_mm\": 0").replacen(
        "\"width_mm\": 230.0",
        "\"width_mm\": -230.0",
        1,
    );
    let path = scratch.file("both.json", &text);
    assert_bad_file(
        &path,
        &[
            "2 problems in the vehicle",
            "units[0].suspension.arm_length_mm = 0",
            "track.width_mm = -230",
        ],
    );
}

#[test]
fn values_too_large_are_named_with_the_bound() {
    let scratch = Scratch::new("too-large");
    let path = scratch.file(
        "long.json",
        &paper_with("\"pivot_span_mm\": 1080.0", "\"pivot_span_mm\": 1e308"),
    );
    assert_bad_file(
        &path,
        &["units[0].pivot_span_mm = 1", "must be ≤ 100000 mm"],
    );
    let path = scratch.file(
        "heavy.json",
        &paper_with("\"mass_kg\": 450.0", "\"mass_kg\": 1e308"),
    );
    assert_bad_file(&path, &["units[0].mass_kg = 1", "must be ≤ 1000000 kg"]);
    // Just over the bound, too: the limit is inclusive, 1e5 + 1 mm is not.
    let path = scratch.file(
        "just-over.json",
        &paper_with("\"link_length_mm\": 370.73", "\"link_length_mm\": 100001"),
    );
    assert_bad_file(
        &path,
        &["joints[0].link_length_mm = 100001: must be ≤ 100000 mm"],
    );
    // A number JSON can write but f64 cannot hold.
    let path = scratch.file(
        "overflow.json",
        &paper_with("\"mass_kg\": 450.0", "\"mass_kg\": 1e400"),
    );
    assert_bad_file(&path, &["number out of range"]);
}

#[test]
fn set_with_nan_or_infinity_is_refused() {
    for value in ["NaN", "nan", "inf", "-inf", "1e400"] {
        let set = format!("units[0].mass_kg={value}");
        let needles = [set.as_str(), "the field takes a finite number"];
        assert_bad_input(&["mechanism", "--set", &set], &needles);
        assert_bad_input(&["vehicle", "--set", &set], &needles);
        assert_bad_input(
            &["attitude", "--stroke-change-mm", "0", "--set", &set],
            &needles,
        );
    }
}

#[test]
fn set_with_values_out_of_bounds_is_refused() {
    for (set, needle) in [
        ("units[0].mass_kg=0", "units[0].mass_kg = 0: must be > 0"),
        (
            "units[1].mass_kg=-450",
            "units[1].mass_kg = -450: must be > 0",
        ),
        ("units[0].mass_kg=1e308", "must be ≤ 1000000 kg"),
        ("joints[0].link_length_mm=1e308", "must be ≤ 100000 mm"),
        ("units[0].mass_kg=abc", "the field takes a number"),
    ] {
        let field = set.split('=').next().unwrap();
        assert_bad_input(&["mechanism", "--set", set], &[field, needle]);
        assert_bad_input(&["vehicle", "--set", set], &[field, needle]);
        assert_bad_input(&["sweep", "--set", set], &[field, needle]);
    }
}

#[test]
fn set_applies_to_a_vehicle_file_too() {
    let scratch = Scratch::new("set-on-file");
    let path = scratch.file("paper.json", PAPER);
    let file = path.to_str().unwrap();
    let needle = "units[0].mass_kg = -1: must be > 0";
    assert_bad_input(
        &["vehicle", "check", file, "--set", "units[0].mass_kg=-1"],
        &[file, needle],
    );
    assert_bad_input(
        &[
            "mechanism",
            "--vehicle",
            file,
            "--set",
            "units[0].mass_kg=-1",
        ],
        &[file, needle],
    );
}

#[test]
fn set_with_a_path_that_does_not_exist_is_refused() {
    for (set, needles) in [
        (
            "units[0].nope=1",
            &["units[0].nope", "units[0] has no field `nope`"][..],
        ),
        (
            "units[5].mass_kg=1",
            &["units[5].mass_kg", "index 5 is out of range"][..],
        ),
        (
            "joints[1].link_length_mm=1",
            &["joints[1].link_length_mm", "index 1 is out of range"][..],
        ),
        (
            "track.width_mm.inner=1",
            &["track.width_mm", "is not an object"][..],
        ),
        ("units[0].suspension=5", &["this is a group of fields"][..]),
        ("units=5", &["this is a list"][..]),
    ] {
        assert_bad_input(&["mechanism", "--set", set], needles);
        assert_bad_input(&["vehicle", "--set", set], needles);
        assert_bad_input(
            &["capability", "--wall-height-mm", "400", "--set", set],
            needles,
        );
    }
}

#[test]
fn a_malformed_set_is_refused() {
    for (set, needle) in [
        ("foo", "expected PATH=VALUE"),
        ("=1", "expected PATH=VALUE"),
        ("units[0].mass_kg=", "expected PATH=VALUE"),
        ("units[x].mass_kg=1", "an index is a whole number or *"),
        ("units[0.mass_kg=1", "unbalanced [ ]"),
        ("units..mass_kg=1", "each part must be a field name"),
    ] {
        let needles = ["--set", set, needle];
        assert_bad_input(&["mechanism", "--set", set], &needles);
        assert_bad_input(&["vehicle", "--set", set], &needles);
        assert_bad_input(
            &["attitude", "--stroke-change-mm", "0", "--set", set],
            &needles,
        );
    }
}

#[test]
fn strokes_out_of_range_are_refused() {
    for value in ["51", "-51", "50.001", "1e308"] {
        for command in ["attitude", "pressure"] {
            assert_bad_input(
                &[command, "--stroke-change-mm", value],
                &[
                    "--stroke-change-mm",
                    "is outside its range -50.000 to 50.000 mm",
                ],
            );
        }
    }
    assert_bad_input(
        &[
            "attitude",
            "--front-stroke-change-mm",
            "51",
            "--rear-stroke-change-mm",
            "0",
        ],
        &["front cylinder stroke change 51.000 mm"],
    );
    assert_bad_input(
        &["sweep", "--to-mm", "51"],
        &["--to-mm 51", "outside the stroke-change range"],
    );
    assert_bad_input(
        &["mechanism", "--curve", "--to-mm", "51"],
        &["--to-mm", "outside its range -50.000 to 50.000 mm"],
    );
}

#[test]
fn an_unclimbable_wall_is_refused() {
    for command in ["plan", "capability"] {
        assert_bad_input(
            &[command, "--wall-height-mm", "650"],
            &[
                "--wall-height-mm 650",
                "a 650.00 mm wall is not climbable",
                "phase 4 (rear idler h_I2) reaches at most 592.81 mm",
            ],
        );
        assert_bad_input(&[command, "--wall-height-mm", "-1"], &["--wall-height-mm"]);
        assert_bad_input(&[command, "--wall-height-mm", "NaN"], &["--wall-height-mm"]);
    }
}

#[test]
fn a_negative_speed_is_refused() {
    // Checked where clap parses it: the flag and the value as typed, and the range.
    for (command, value) in [
        ("plan", "-1"),
        ("plan", "0"),
        ("drive", "-1"),
        ("drive", "NaN"),
    ] {
        let mut args = vec![command, "--speed-m-s", value];
        if command == "plan" {
            args.extend(["--wall-height-mm", "400"]);
        }
        assert_bad_input(
            &args,
            &[
                &format!("invalid value '{value}' for '--speed-m-s <M_S>'"),
                "must be a number ≥ 0.001 and ≤ 50 m/s",
            ],
        );
    }
}

#[test]
fn drive_names_the_flag_at_fault() {
    assert_bad_input(
        &["drive", "--speed-m-s", "-1"],
        &["--speed-m-s", "must be a number ≥ 0.001"],
    );
    assert_bad_input(
        &["drive", "--stroke-change-mm", "51"],
        &["--stroke-change-mm", "outside its range"],
    );
}

/// Every numeric flag, each with values no engineer could mean: refused where parsed,
/// naming the flag and the value as typed (exit 2, nothing on stdout).
#[test]
fn every_numeric_flag_is_range_checked_where_it_is_parsed() {
    let plan = ["plan", "--wall-height-mm", "300"];
    let cases: &[(&[&str], &str, &[&str])] = &[
        (
            &["attitude"],
            "--stroke-change-mm",
            &["nan", "inf", "-inf", "abc"],
        ),
        (
            &["attitude"],
            "--cylinder-stroke-changes-mm",
            &["nan", "inf"],
        ),
        (&["drive"], "--speed-m-s", &["0", "1e308", "1e-300", "inf"]),
        (&["drive"], "--accel-m-s2", &["1e308", "-101", "nan"]),
        (&["drive"], "--eta1-deg", &["91", "-1e308", "nan"]),
        (&["drive"], "--relative-pitch-deg", &["181", "inf"]),
        (
            &["capability"],
            "--wall-height-mm",
            &["0", "-5", "1e308", "nan"],
        ),
        (&["capability"], "--step-mm", &["0", "-1", "1e308", "nan"]),
        (&plan, "--wall-width-mm", &["0", "1e308", "nan"]),
        (&plan, "--start-distance-mm", &["0", "1e308"]),
        (&plan, "--speed-m-s", &["1e308", "1e-300"]),
        (&plan, "--recovery-s", &["1e-300", "1e308", "0"]),
        (&plan, "--sample-s", &["1e-300", "11"]),
        (&plan, "--max-stroke-rate-mm-s", &["0", "inf"]),
        (&plan, "--max-sprocket-accel-rad-s2", &["-1", "nan"]),
        (&plan, "--total-time-s", &["0", "1e308"]),
        (&["mechanism"], "--from-mm", &["nan", "inf"]),
        (&["mechanism"], "--step-mm", &["0", "1e308"]),
        (&["sweep"], "--to-mm", &["nan", "-inf"]),
        (&["sweep"], "--step-mm", &["0", "-0.5", "1e308"]),
        (&["sweep"], "--stroke-change-mm", &["nan"]),
    ];
    for (command, flag, values) in cases {
        for value in *values {
            let mut args: Vec<&str> = command.to_vec();
            args.extend([*flag, *value]);
            assert_bad_input(&args, &[&format!("invalid value '{value}' for '{flag} ")]);
        }
    }
    // Integers: a negative one is a value (named), not an unknown flag.
    assert_bad_input(&["pressure", "--points", "-1"], &["'--points <POINTS>'"]);
    assert_bad_input(&["mechanism", "--joint", "-1"], &["'--joint <K>'"]);
    // Values at the ends of each range are answers.
    for args in [
        &["plan", "--wall-height-mm", "300", "--recovery-s", "0.001"][..],
        &["plan", "--wall-height-mm", "300", "--speed-m-s", "50"],
        &[
            "plan",
            "--wall-height-mm",
            "300",
            "--start-distance-mm",
            "100000",
        ],
        &["drive", "--accel-m-s2", "-100"],
    ] {
        let output = atv(args);
        assert!(
            output.status.code() == Some(0) || output.status.code() == Some(2),
            "{args:?}: {}",
            stderr(&output)
        );
    }
}

#[test]
fn a_wall_too_wide_for_the_wall_plan_names_the_width() {
    assert_bad_input(
        &["plan", "--wall-height-mm", "300", "--wall-width-mm", "500"],
        &["--wall-width-mm 500", "a step up followed by a step down"],
    );
}

#[test]
fn a_missing_vehicle_file_is_named() {
    let scratch = Scratch::new("missing-file");
    let path = scratch.dir.join("no-such-vehicle.json");
    let file = path.to_str().unwrap();
    assert_bad_input(&["vehicle", "check", file], &[file, "cannot read"]);
    assert_bad_input(&["mechanism", "--vehicle", file], &[file, "cannot read"]);
    // A directory is not a file either.
    let dir = scratch.dir.to_str().unwrap();
    assert_bad_input(&["vehicle", "check", dir], &[dir, "cannot read"]);
    assert_bad_input(&["mechanism", "--vehicle", dir], &[dir, "cannot read"]);
}

#[test]
fn numbers_in_every_notation_and_physically_impossible_conditions() {
    // A negative value in exponent notation is a value, not a flag.
    let output = atv(&[
        "attitude",
        "--stroke-change-mm",
        "-1e-1",
        "--format",
        "json",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    // A grid too fine to allocate, a step that is not a length: the user's to fix.
    assert_bad_input(
        &["capability", "--step-mm", "1e-300"],
        &["--step-mm 0.000", "search step", "1e-303 m"],
    );
    assert_bad_input(
        &["capability", "--step-mm", "1e-9"],
        &["--step-mm", "grid points", "at most"],
    );
    // No approach, no time for phase 1's stroke.
    assert_bad_input(
        &[
            "plan",
            "--wall-height-mm",
            "300",
            "--start-distance-mm",
            "0",
        ],
        &["'0' for '--start-distance-mm <MM>'", "> 0"],
    );
    // Faster than any tracked vehicle; an acceleration that tips the vehicle over.
    assert_bad_input(
        &["drive", "--speed-m-s", "1e308"],
        &["--speed-m-s", "≤ 50 m/s"],
    );
    assert_bad_input(
        &["drive", "--accel-m-s2", "30"],
        &["--accel-m-s2", "cannot stay on its wheels"],
    );
}

#[test]
fn an_oversized_vehicle_file_is_refused_before_it_is_parsed() {
    let path = std::env::temp_dir().join(format!("atv-huge-{}.json", std::process::id()));
    std::fs::write(&path, " ".repeat(2 << 20)).unwrap();
    assert_bad_input(
        &["vehicle", "--vehicle", path.to_str().unwrap()],
        &["cannot read vehicle file", "larger than 1048576 bytes"],
    );
    let _ = std::fs::remove_file(&path);
}

#[test]
fn sweeps_are_sized_before_anything_is_built() {
    assert_bad_input(
        &[
            "sweep",
            "--step-mm",
            "1",
            "--over",
            "units[*].mass_kg=1:100000:0.01",
        ],
        &["--over", "more than 10000000 rows"],
    );
    assert_bad_input(&["sweep", "--shard", "0/3"], &["--shard 0/3", "1 ≤ I ≤ N"]);
    assert_bad_input(&["sweep", "--shard", "4/3"], &["--shard 4/3"]);
}

#[test]
fn actuator_limits_are_validated_in_files_and_overrides() {
    let scratch = Scratch::new("limits");
    let path = scratch.file(
        "slow.json",
        &paper_with(r#""max_speed_mm_s": 100.0"#, r#""max_speed_mm_s": -3"#),
    );
    assert_bad_file(
        &path,
        &["joints[0].front_cylinder.max_speed_mm_s = -3: must be > 0"],
    );
    for command in ["plan", "mechanism"] {
        let mut args = vec![command];
        if command == "plan" {
            args.extend(["--wall-height-mm", "400", "--fastest"]);
        }
        args.extend(["--set", "units[*].max_sprocket_torque_n_m=0"]);
        assert_bad_input(
            &args,
            &[
                "units[0].max_sprocket_torque_n_m = 0: must be > 0",
                "units[1].max_sprocket_torque_n_m = 0: must be > 0",
            ],
        );
    }
    assert_bad_input(
        &[
            "plan",
            "--wall-height-mm",
            "400",
            "--set",
            "joints[*].rear_cylinder.pump_flow_l_min=lots",
        ],
        &[
            "joints[*].rear_cylinder.pump_flow_l_min=lots",
            "takes a number",
        ],
    );
}

/// A stdout or stderr that cannot be written (here a full disk, /dev/full) ends the run
/// with its exit code, never a panic (exit 101).
#[test]
fn an_unwritable_stdout_or_stderr_is_an_exit_code_not_a_panic() {
    use std::process::{Command, Stdio};
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        println!("no /dev/full here: skipped");
        return;
    };
    let run = |args: &[&str], stdout_full: bool| {
        let full = full.try_clone().expect("a second handle");
        let (stdout, stderr) = if stdout_full {
            (Stdio::from(full), Stdio::null())
        } else {
            (Stdio::null(), Stdio::from(full))
        };
        Command::new(env!("CARGO_BIN_EXE_atv"))
            .args(args)
            .stdout(stdout)
            .stderr(stderr)
            .status()
            .expect("atv runs")
            .code()
    };
    // Bad input with its message lost: still exit 2.
    assert_eq!(
        run(&["attitude", "--stroke-change-mm", "99"], false),
        Some(2)
    );
    // A sweep's note on stderr lost: the sweep still succeeds.
    let soft = "units[*].suspension.torsion_stiffness_n_m_per_rad=61.5";
    assert_eq!(
        run(&["sweep", "--set", soft, "--step-mm", "10"], false),
        Some(0)
    );
    // Output that cannot be written: exit 1.
    assert_eq!(run(&["attitude", "--stroke-change-mm", "0"], true), Some(1));
    assert_eq!(run(&["sweep", "--step-mm", "0.01"], true), Some(1));
}

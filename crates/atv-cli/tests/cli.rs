//! The `atv` binary as a user runs it: exit codes, stdout/stderr discipline, real values.

use std::path::PathBuf;

mod common;
use common::{atv, stderr, stdout};

use serde_json::Value;

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/vehicles")
}

/// Runs a command expected to succeed and parses its JSON output.
fn json(args: &[&str]) -> Value {
    let output = atv(args);
    assert_eq!(output.status.code(), Some(0), "stderr: {}", stderr(&output));
    serde_json::from_str(&stdout(&output)).expect("valid JSON on stdout")
}

/// Asserts the bad-input contract (exit 2, stdout empty, no panic) with one needle.
fn assert_bad_input(args: &[&str], needle: &str) {
    common::assert_bad_input(args, &[needle]);
}

fn number(value: &Value, key: &str) -> f64 {
    value[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is a number in {value}"))
}

#[test]
fn mechanism_json_has_the_section_4_2_figures() {
    let out = json(&["mechanism", "--format", "json"]);
    for (key, expected) in [
        ("relative_pitch_full_retraction_deg", 47.515),
        ("relative_pitch_full_extension_deg", 48.035),
        ("pitch_up_capacity_min_n_m", 2206.50),
        ("pitch_up_capacity_max_n_m", 2650.72),
        ("pitch_down_capacity_min_n_m", 2992.93),
        ("pitch_down_capacity_max_n_m", 3537.12),
    ] {
        let value = number(&out, key);
        assert!(
            (value - expected).abs() < 0.01,
            "{key} = {value}, expected {expected}"
        );
    }
    assert_eq!(out["pitch_up_capacity_min_cylinder"], "rear");
    assert_eq!(out["pitch_down_capacity_max_cylinder"], "rear");
    assert!(out.get("curve").is_none());
}

#[test]
fn mechanism_curve_csv_has_one_row_per_millimetre() {
    let output = atv(&["mechanism", "--curve", "--format", "csv"]);
    assert_eq!(output.status.code(), Some(0));
    let text = stdout(&output);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 102, "header + 101 rows");
    assert!(
        lines[0]
            .starts_with("stroke_change_mm,front_stroke_mm,rear_stroke_mm,eta_a1_deg,eta_a2_deg")
    );
    assert_eq!(
        lines[1],
        "-50.000,205.820,207.510,23.0729,24.4419,47.5148,122.370,104.052,2594.94,2206.50"
    );
    let last: Vec<&str> = lines[101].split(',').collect();
    assert_eq!(last[0], "50.000");
    // Extended: nose-down mechanism angles, pitch-down (negative) capacity.
    assert_eq!(last[3], "-24.8530");
    assert_eq!(last[8], "-2992.93");
}

#[test]
fn mechanism_curve_json_rows_carry_units() {
    let out = json(&[
        "mechanism",
        "--curve",
        "--step-mm",
        "25",
        "--format",
        "json",
    ]);
    let rows = out["curve"].as_array().expect("curve rows");
    assert_eq!(rows.len(), 5);
    let neutral = &rows[2];
    assert!(number(neutral, "stroke_change_mm").abs() < 1e-12);
    assert!(number(neutral, "eta_a1_deg").abs() < 0.01);
    assert!(number(neutral, "relative_pitch_deg").abs() < 0.01);
    assert!(number(neutral, "lever_arm_front_mm") > 100.0);
}

#[test]
fn vehicle_json_gives_the_level_geometry() {
    let out = json(&["vehicle", "--format", "json"]);
    let derived = &out["derived"];
    assert!((number(derived, "level_sprocket_height_mm") - 263.04).abs() < 0.005);
    assert!((number(derived, "front_cylinder_neutral_stroke_mm") - 255.82).abs() < 1e-9);
    assert!((number(derived, "rear_cylinder_neutral_stroke_mm") - 257.51).abs() < 1e-9);
    let units = derived["units"].as_array().expect("two units");
    assert_eq!(units.len(), 2);
    for unit in units {
        assert!((number(unit, "theta0_deg") - 52.164).abs() < 5e-4);
        assert!((number(unit, "static_wheel_load_n") - 367.875).abs() < 1e-9);
    }
    assert!((number(&units[0], "centre_of_mass_to_hitch_mm") - 765.5).abs() < 0.05);
    assert!((number(&units[1], "centre_of_mass_to_hitch_mm") - 849.5).abs() < 0.05);
    // The vehicle itself comes back in file form.
    assert_eq!(out["vehicle"]["units"][0]["mass_kg"], 450.0);
}

#[test]
fn set_overrides_change_the_answer() {
    let out = json(&[
        "vehicle",
        "--format",
        "json",
        "--set",
        "units[*].suspension.torsion_stiffness_n_m_per_rad=61.5",
    ]);
    let theta0 = number(&out["derived"]["units"][1], "theta0_deg");
    assert!(
        (theta0 - (33.52 + 2.0 * (52.1643 - 33.52))).abs() < 1e-3,
        "{theta0}"
    );
    let stronger = json(&[
        "mechanism",
        "--format",
        "json",
        "--set",
        "joints[0].max_pressure_mpa=20",
    ]);
    let capacity = number(&stronger, "pitch_up_capacity_max_n_m");
    assert!(
        (capacity - 2650.72 * 20.0 / 16.0).abs() < 0.02,
        "{capacity}"
    );
}

#[test]
fn vehicle_file_flag_reads_a_file() {
    let paper = fixtures().join("paper.json");
    let out = json(&[
        "mechanism",
        "--vehicle",
        paper.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!((number(&out, "pitch_up_capacity_max_n_m") - 2650.72).abs() < 0.01);
}

#[test]
fn vehicle_check_accepts_the_paper_vehicle() {
    let paper = fixtures().join("paper.json");
    let output = atv(&["vehicle", "check", paper.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0));
    assert!(stdout(&output).contains("valid vehicle"));
}

#[test]
fn vehicle_check_lists_where_the_vehicle_stands() {
    let paper = fixtures().join("paper.json");
    let output = atv(&["vehicle", "check", paper.to_str().unwrap()]);
    assert!(
        stdout(&output)
            .contains("common stroke changes -50.00 to 50.00 mm: stands on its road wheels"),
        "{}",
        stdout(&output)
    );
    // Soft torsion bars: retracted or extended far, the chain tips until the front or
    // rear unit's arms reach the vertical.
    let output = atv(&[
        "vehicle",
        "check",
        paper.to_str().unwrap(),
        "--set",
        "units[*].suspension.torsion_stiffness_n_m_per_rad=61.5",
    ]);
    assert_eq!(output.status.code(), Some(0));
    let text = stdout(&output);
    assert!(
        text.contains("-50.00 to -36.87 mm: cannot stand on its road wheels"),
        "{text}"
    );
    assert!(
        text.contains("-35.86 to 41.92 mm: stands on its road wheels"),
        "{text}"
    );
}

#[test]
fn a_vehicle_outside_the_design_space_is_refused_in_engineering_terms() {
    let paper = fixtures().join("paper.json");
    let paper = paper.to_str().unwrap();
    // The front cylinder's anchor angle puts its mechanism 33° from level at mid-stroke.
    common::assert_bad_input(
        &[
            "vehicle",
            "check",
            paper,
            "--set",
            "joints[0].front_cylinder.phi_deg=40",
        ],
        &[
            "joints[0]: at mid-stroke the pitch mechanism sits 33.4° from level",
            "at most 30°",
            "outside the model's design space",
        ],
    );
}

#[test]
fn a_stroke_at_which_the_vehicle_cannot_stand_is_refused_naming_the_unit() {
    let soft = "units[*].suspension.torsion_stiffness_n_m_per_rad=61.5";
    common::assert_bad_input(
        &["attitude", "--stroke-change-mm", "-50", "--set", soft],
        &[
            "--stroke-change-mm",
            "cannot stand on its road wheels",
            "units[0] pitches past 19.19° nose-up",
        ],
    );
    let output = atv(&[
        "sweep",
        "--set",
        soft,
        "--step-mm",
        "10",
        "--compact",
        "--format",
        "csv",
    ]);
    assert_eq!(output.status.code(), Some(0));
    let text = stdout(&output);
    let statuses: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|line| line.rsplit(',').next().unwrap_or(""))
        .collect();
    assert_eq!(statuses.first(), Some(&"cannot-stand"));
    assert_eq!(statuses.last(), Some(&"cannot-stand"));
    assert_eq!(statuses.iter().filter(|s| **s == "ok").count(), 8);
}

#[test]
fn vehicle_check_names_every_problem() {
    let file = fixtures().join("invalid/several-problems.json");
    let file = file.to_str().unwrap();
    for field in [
        "units[0].mass_kg = -450: must be > 0",
        "units[1].suspension.arm_length_mm = -130.5: must be > 0",
        "joints[0].rod_mm = 60",
        "track.width_mm = 0",
    ] {
        assert_bad_input(&["vehicle", "check", file], field);
    }
}

#[test]
fn vehicle_check_refuses_bad_files() {
    let cases = [
        ("negative-mass.json", "units[0].mass_kg = -450: must be > 0"),
        (
            "unknown-field.json",
            "units[1].suspension.damping_n_s_per_m: unknown field",
        ),
        (
            "broken-triangle.json",
            "joints[0].front_cylinder.stroke_max_mm = 400: must satisfy the cylinder triangle inequality",
        ),
        (
            "broken-triangle.json",
            "joints[0].rear_cylinder.stroke_min_mm = 150",
        ),
        ("truncated.json", "line 31, column 10"),
    ];
    for (name, needle) in cases {
        let file = fixtures().join("invalid").join(name);
        assert_bad_input(&["vehicle", "check", file.to_str().unwrap()], needle);
    }
}

#[test]
fn every_command_refuses_an_invalid_vehicle() {
    let file = fixtures().join("invalid/negative-mass.json");
    assert_bad_input(
        &["mechanism", "--vehicle", file.to_str().unwrap()],
        "units[0].mass_kg",
    );
    assert_bad_input(
        &["vehicle", "--vehicle", "no/such/file.json"],
        "no/such/file.json",
    );
}

#[test]
fn bad_flags_are_bad_input() {
    assert_bad_input(
        &["mechanism", "--set", "units[0].spring=1"],
        "units[0] has no field `spring`",
    );
    assert_bad_input(
        &["mechanism", "--set", "units[0].mass_kg"],
        "expected PATH=VALUE",
    );
    assert_bad_input(
        &["mechanism", "--set", "units[0].mass_kg=-1"],
        "units[0].mass_kg = -1: must be > 0",
    );
    assert_bad_input(
        &["mechanism", "--curve", "--from-mm", "-60"],
        "outside its range -50.000 to 50.000 mm",
    );
    assert_bad_input(&["mechanism", "--curve", "--step-mm", "0"], "--step-mm");
    assert_bad_input(&["mechanism", "--format", "xml"], "xml");
    assert_bad_input(&["nonsense"], "nonsense");
}

#[test]
fn help_teaches_and_exits_zero() {
    let output = atv(&["--help"]);
    assert_eq!(output.status.code(), Some(0));
    let text = stdout(&output);
    assert!(text.contains("--vehicle") && text.contains("--set") && text.contains("Examples"));
    let output = atv(&["mechanism", "--help"]);
    assert!(stdout(&output).contains("signed nose-up positive"));
}

#[test]
fn attitude_json_keeps_the_contract_keys() {
    let out = json(&["attitude", "--stroke-change-mm", "-26", "--format", "json"]);
    for key in [
        "front_stroke_change_mm",
        "rear_stroke_change_mm",
        "eta1_deg",
        "eta2_deg",
        "link_angle_deg",
        "relative_pitch_deg",
        "coupling_force_z_n",
        "pitch_moment_front_n_m",
        "pitch_moment_rear_n_m",
        "wall_height_mm",
    ] {
        assert!(out[key].is_number(), "{key} missing in {out}");
    }
    assert!((number(&out, "eta1_deg") - 13.772).abs() < 0.0005);
    assert!((number(&out, "eta2_deg") - -10.411).abs() < 0.0005);
    assert!((number(&out, "link_angle_deg") - 1.776).abs() < 0.0005);
    assert!((number(&out, "coupling_force_z_n") - 389.2).abs() < 0.05);
    assert!((number(&out, "pitch_moment_front_n_m") - 1854.1).abs() < 0.05);
    let units = out["units"].as_array().expect("units");
    assert_eq!(units.len(), 2);
    for (unit, (unloaded, on_stop, contact)) in units.iter().zip([(4, 6, 235.42), (3, 1, 415.12)]) {
        for key in [
            "pitch_deg",
            "contact_length_mm",
            "sprocket_height_mm",
            "idler_height_mm",
            "hitch_height_mm",
        ] {
            assert!(unit[key].is_number(), "{key} missing in {unit}");
        }
        assert_eq!(unit["wheel_loads_n"].as_array().map(Vec::len), Some(6));
        assert_eq!(unit["arm_angles_deg"].as_array().map(Vec::len), Some(6));
        assert_eq!(unit["unloaded_wheels"], unloaded);
        assert_eq!(unit["wheels_on_bump_stop"], serde_json::json!([on_stop]));
        assert!((number(unit, "contact_length_mm") - contact).abs() < 0.005);
    }
    assert!((number(&units[0], "sprocket_height_mm") - 490.05).abs() < 0.005);
    assert!((number(&units[1], "idler_height_mm") - 401.36).abs() < 0.005);
}

#[test]
fn attitude_takes_separate_front_and_rear_strokes() {
    let out = json(&[
        "attitude",
        "--front-stroke-change-mm",
        "-30",
        "--rear-stroke-change-mm",
        "20",
        "--format",
        "json",
    ]);
    assert_eq!(out["front_stroke_change_mm"], -30.0);
    assert_eq!(out["rear_stroke_change_mm"], 20.0);
    assert!(number(&out, "link_balance_n_m").abs() < 1e-6);
}

#[test]
fn attitude_refuses_strokes_out_of_range() {
    assert_bad_input(
        &["attitude", "--stroke-change-mm", "50.5"],
        "--stroke-change-mm: joints[0] front cylinder stroke change 50.500 mm is outside its range -50.000 to 50.000 mm",
    );
    assert_bad_input(
        &[
            "attitude",
            "--front-stroke-change-mm",
            "0",
            "--rear-stroke-change-mm",
            "-51",
        ],
        "rear cylinder stroke change -51.000 mm",
    );
    assert_bad_input(&["attitude", "--stroke-change-mm", "NaN"], "finite");
    assert_bad_input(&["attitude"], "--stroke-change-mm");
    assert_bad_input(
        &["attitude", "--front-stroke-change-mm", "3"],
        "--rear-stroke-change-mm",
    );
}

#[test]
fn sweep_csv_has_flat_columns_in_stroke_order() {
    let output = atv(&[
        "sweep",
        "--from-mm",
        "-50",
        "--to-mm",
        "50",
        "--step-mm",
        "0.5",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = stdout(&output);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 202);
    let header: Vec<&str> = lines[0].split(',').collect();
    for column in [
        "stroke_change_mm",
        "eta1_deg",
        "unit1_wheel3_load_n",
        "unit2_wheel6_state",
        "unit2_contact_length_mm",
    ] {
        assert!(header.contains(&column), "{column} missing");
    }
    let changes: Vec<f64> = lines[1..]
        .iter()
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(changes.windows(2).all(|w| (w[1] - w[0] - 0.5).abs() < 1e-9));
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let first: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(first[column("eta1_deg")], "26.874710");
    assert_eq!(first[column("unit1_wheel6_state")], "stop");
    assert_eq!(first[column("unit1_unloaded_wheels")], "5");
}

#[test]
fn sweep_jsonl_is_one_object_per_line() {
    let output = atv(&[
        "sweep",
        "--from-mm",
        "-10",
        "--to-mm",
        "10",
        "--step-mm",
        "5",
        "--format",
        "jsonl",
    ]);
    assert_eq!(output.status.code(), Some(0));
    let rows: Vec<Value> = stdout(&output)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 5);
    assert_eq!(rows[4]["stroke_change_mm"], 10.0);
    assert!((number(&rows[4], "eta1_deg") - -4.987).abs() < 0.0005);
    assert_bad_input(
        &["sweep", "--from-mm", "-60"],
        "--from-mm -60: outside the stroke-change range",
    );
}

#[test]
fn capability_gives_593_mm_and_the_400_mm_strokes() {
    let out = json(&["capability", "--wall-height-mm", "400", "--format", "json"]);
    assert!((number(&out, "climbable_wall_height_mm") - 592.81).abs() < 0.005);
    assert!((number(&out, "level_sprocket_height_mm") - 263.04).abs() < 0.005);
    assert!((number(&out, "improvement_percent") - 125.4).abs() < 0.05);
    assert_eq!(out["limiting_phase"], 4);
    let whole: Vec<f64> = out["clearances"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| number(c, "whole_mm_stroke_change_mm"))
        .collect();
    assert_eq!(whole, [-19.0, 22.0, 26.0, -26.0]);
    assert_bad_input(
        &["capability", "--wall-height-mm", "600"],
        "phase 4 (rear idler h_I2) reaches at most 592.81 mm",
    );
    assert_bad_input(
        &["capability", "--wall-height-mm", "-1"],
        "--wall-height-mm",
    );
}

#[test]
fn table_6_stiffness_study_runs_through_set() {
    let out = json(&[
        "attitude",
        "--stroke-change-mm",
        "30",
        "--format",
        "json",
        "--set",
        "units[*].suspension.torsion_stiffness_n_m_per_rad=184.5",
    ]);
    // Table 6: at 1.5 k_t and 30 mm, k1 = 4 unloaded wheels.
    assert_eq!(out["units"][0]["unloaded_wheels"], 4);
}

/// Every null in a JSON value, by path.
fn nulls(value: &Value, path: &str, out: &mut Vec<String>) {
    match value {
        Value::Null => out.push(path.to_string()),
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                nulls(item, &format!("{path}[{i}]"), out);
            }
        }
        Value::Object(fields) => {
            for (key, item) in fields {
                nulls(item, &format!("{path}.{key}"), out);
            }
        }
        _ => {}
    }
}

#[test]
fn a_unit_with_a_free_end_wheel_has_no_null_but_a_reason() {
    // Fully retracted, the front unit's first wheel and the rear unit's last hang free:
    // log10(q_1 / q_n) is unbounded.
    let out = json(&["drive", "--stroke-change-mm", "-50", "--format", "json"]);
    let mut found = Vec::new();
    nulls(&out, "", &mut found);
    assert!(found.is_empty(), "nulls at {found:?}");
    let undefined = &out["load_nonuniformity"];
    assert_eq!(
        undefined["front_undefined"],
        "wheel 1 carries no load (hangs free), so log10(q_1 / q_6) is unbounded"
    );
    assert_eq!(
        undefined["rear_undefined"],
        "wheel 6 carries no load (hangs free), so log10(q_1 / q_6) is unbounded"
    );
    assert!(undefined.get("front_log10").is_none());
    assert!(out["units"][0].get("load_nonuniformity_log10").is_none());
    assert_eq!(
        out["units"][0]["not_computed"][0],
        "load_nonuniformity_log10: wheel 1 carries no load (hangs free), so log10(q_1 / q_6) is unbounded"
    );
    // Each unit still has a pressure (a lone end wheel spreads over one wheel spacing).
    assert!(out["min_pressure_kpa"]["front"].is_number());
    assert!(out["min_pressure_kpa"]["rear"].is_number());
    // At the paper's driving example every key is a number.
    let out = json(&[
        "drive",
        "--speed-m-s",
        "3",
        "--eta1-deg",
        "-3",
        "--format",
        "json",
    ]);
    assert!(number(&out["load_nonuniformity"], "front_log10").is_finite());
    assert!(out["units"][0].get("not_computed").is_none());
}

#[test]
fn drive_json_keeps_the_contract_keys_and_section_5_1_values() {
    let out = json(&[
        "drive",
        "--speed-m-s",
        "3",
        "--eta1-deg",
        "-3",
        "--format",
        "json",
    ]);
    for key in [
        "slip",
        "sprocket_speed_rad_s",
        "coupling_force_x_n",
        "coupling_force_z_n",
        "pitch_moment_front_n_m",
        "pitch_moment_rear_n_m",
        "eta1_deg",
        "eta2_deg",
    ] {
        assert!(out[key].is_number(), "{key} missing");
    }
    for key in ["traction_n", "external_resistance_n", "sprocket_torque_n_m"] {
        assert!(
            out[key]["front"].is_number() && out[key]["rear"].is_number(),
            "{key} per track"
        );
    }
    assert!((number(&out["traction_n"], "front") - 38.3).abs() < 0.2);
    assert!((number(&out["traction_n"], "rear") - 72.0).abs() < 0.2);
    assert!((number(&out, "coupling_force_x_n") - 34.0).abs() < 0.2);
    assert!((number(&out["load_nonuniformity"], "front_log10") - 0.691).abs() < 0.005);
    assert!((number(&out["load_nonuniformity"], "rear_log10") - -0.679).abs() < 0.005);
}

#[test]
fn drive_at_half_a_metre_per_second_on_level_ground() {
    let out = json(&["drive", "--speed-m-s", "0.5", "--format", "json"]);
    assert!((number(&out, "sprocket_speed_rad_s") - 7.4700).abs() < 5e-5);
    assert!((number(&out, "slip_percent") - 0.838).abs() < 5e-4);
}

#[test]
fn drive_sweep_reports_the_sign_changes() {
    let out = json(&[
        "drive",
        "--relative-pitch-deg",
        "3",
        "--accel-from",
        "-5",
        "--accel-to",
        "5",
        "--accel-step",
        "0.05",
        "--format",
        "json",
    ]);
    let changes: Vec<f64> = out["coupling_force_x_sign_changes_m_s2"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(changes.len(), 2);
    assert!(
        (changes[0] - -0.224).abs() < 0.01 && (changes[1] - 3.664).abs() < 0.01,
        "{changes:?}"
    );
    assert_eq!(out["rows"].as_array().map(Vec::len), Some(201));
    let csv = atv(&[
        "drive",
        "--mode",
        "locked",
        "--accel-from",
        "-5",
        "--accel-to",
        "5",
        "--accel-step",
        "1",
        "--format",
        "csv",
    ]);
    assert_eq!(csv.status.code(), Some(0));
    assert_eq!(stdout(&csv).lines().count(), 12);
    assert!(stderr(&csv).contains("F_A1x"), "{}", stderr(&csv));
}

#[test]
fn drive_refuses_impossible_conditions() {
    assert_bad_input(
        &["drive", "--speed-m-s", "-1"],
        "invalid value '-1' for '--speed-m-s <M_S>'",
    );
    assert_bad_input(
        &["drive", "--accel-m-s2", "12", "--mode", "locked"],
        "traction",
    );
    assert_bad_input(&["drive", "--eta1-deg", "40"], "--eta1-deg");
    assert_bad_input(
        &["drive", "--mode", "locked", "--stroke-change-mm", "5"],
        "--mode active",
    );
    assert_bad_input(&["drive", "--stroke-change-mm", "70"], "outside its range");
    assert_bad_input(
        &[
            "drive",
            "--accel-from",
            "1",
            "--accel-to",
            "0",
            "--accel-step",
            "0.1",
        ],
        "from ≤ to",
    );
}

#[test]
fn pressure_shows_both_laws_and_the_wheel_loads() {
    let out = json(&[
        "pressure",
        "--stroke-change-mm",
        "10",
        "--points",
        "11",
        "--format",
        "json",
    ]);
    let front = &out["units"][0];
    assert_eq!(front["wheels"].as_array().map(Vec::len), Some(6));
    let laws = front["distributions"].as_array().unwrap();
    assert_eq!(laws.len(), 2);
    for law in laws {
        assert!((number(law, "force_n") - number(front, "wheel_force_n")).abs() < 1e-6);
        assert_eq!(law["samples"].as_array().map(Vec::len), Some(11));
        assert_eq!(law["goes_negative"], false);
    }
    let csv = atv(&[
        "pressure",
        "--stroke-change-mm",
        "-50",
        "--model",
        "quadratic",
        "--format",
        "csv",
    ]);
    assert_eq!(csv.status.code(), Some(0));
    assert!(stdout(&csv).starts_with("unit,series,x_mm,pressure_kpa,load_n\n"));
    assert_bad_input(
        &["pressure", "--stroke-change-mm", "0", "--points", "1"],
        "--points",
    );
}

#[test]
fn plan_json_for_the_400_mm_wall() {
    let out = json(&["plan", "--wall-height-mm", "400", "--format", "json"]);
    let phases = out["phases"].as_array().expect("phases");
    assert_eq!(phases.len(), 5);
    for key in [
        "name",
        "governing_point",
        "stroke_change_mm",
        "eta1_deg",
        "eta2_deg",
        "governing_height_mm",
        "start_s",
        "end_s",
        "duration_s",
    ] {
        assert!(phases[0].get(key).is_some(), "{key} missing");
    }
    let strokes: Vec<f64> = phases
        .iter()
        .map(|p| number(p, "stroke_change_mm"))
        .collect();
    assert_eq!(strokes, [-19.0, 22.0, 26.0, -26.0, 0.0]);
    let durations: Vec<f64> = phases.iter().map(|p| number(p, "duration_s")).collect();
    for (got, want) in durations.iter().zip([2.000, 3.175, 0.731, 3.170, 1.0]) {
        assert!((got - want).abs() < 5e-4, "{got} vs {want}");
    }
    assert!((number(&out, "total_duration_s") - 10.076).abs() < 1e-3);
    let speeds = out["key_sprocket_speeds_rad_s"].as_array().unwrap();
    assert_eq!(speeds.len(), 6);
    let row = &out["trajectory"][0];
    for key in [
        "t_s",
        "stroke_change_mm",
        "stroke_rate_mm_s",
        "sprocket_speed_rad_s",
        "eta1_deg",
        "eta2_deg",
        "pitch_moment_front_n_m",
        "pitch_moment_rear_n_m",
        "capacity_ratio",
    ] {
        assert!(row[key].is_number(), "trajectory {key} missing");
    }
    assert_eq!(out["feasible"], true);
    assert!(
        out["checks"]
            .as_array()
            .unwrap()
            .iter()
            .all(|c| c["passed"] == true)
    );
}

#[test]
fn plan_csv_and_refusals() {
    let output = atv(&[
        "plan",
        "--wall-height-mm",
        "300",
        "--sample-s",
        "0.1",
        "--end-slopes",
        "zero",
        "--format",
        "csv",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = stdout(&output);
    assert!(text.starts_with("t_s,stroke_change_mm,stroke_rate_mm_s"));
    let second: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(second[2], "0.000000", "zero end slopes start at rest");
    assert_bad_input(
        &["plan", "--wall-height-mm", "650"],
        "phase 4 (rear idler h_I2) reaches at most 592.81 mm",
    );
    assert_bad_input(
        &["plan", "--wall-height-mm", "400", "--speed-m-s", "-0.5"],
        "--speed-m-s",
    );
    assert_bad_input(
        &["plan", "--wall-height-mm", "400", "--sample-s", "0"],
        "--sample-s",
    );
    assert_bad_input(&["plan"], "--wall-height-mm");
}

#[test]
fn plan_checks_have_a_status_and_the_paper_limits() {
    let out = json(&["plan", "--wall-height-mm", "400", "--format", "json"]);
    assert_eq!(out["timing"], "reference");
    assert_eq!(out["status"], "pass");
    assert!(number(&out, "time_saved_s").abs() < 1e-9);
    let checks = out["checks"].as_array().unwrap();
    let names: Vec<&str> = checks.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "stroke_range",
            "stroke_rate",
            "pitch_moment",
            "sprocket_acceleration",
            "sprocket_speed",
            "sprocket_torque",
            "motor_power"
        ]
    );
    let rate = &checks[1];
    assert_eq!(rate["status"], "pass");
    assert!((number(rate, "value") - 36.842).abs() < 1e-3);
    assert!((number(rate, "limit") - 100.0).abs() < 1e-9);
    assert_eq!(
        rate["limiting"],
        "joints[0].front_cylinder.max_speed_mm_s (extending)"
    );
    let torque = &checks[5];
    assert_eq!(torque["unit"], "N·m");
    assert!((number(torque, "value") - 10.761).abs() < 1e-3, "{torque}");
    let row = &out["trajectory"][0];
    for key in ["position_mm", "speed_m_s", "acceleration_m_s2"] {
        assert!(row[key].is_number(), "trajectory {key} missing");
    }
    assert_eq!(row["sprocket_torques_n_m"].as_array().unwrap().len(), 2);
    // A vehicle without limits: the rates are measured but unchecked, never passed.
    let three = fixtures().join("three-unit.json");
    let out = json(&[
        "plan",
        "--vehicle",
        three.to_str().unwrap(),
        "--wall-height-mm",
        "300",
        "--sample-s",
        "0.1",
        "--format",
        "json",
    ]);
    let rate = &out["checks"][1];
    assert_eq!(rate["status"], "unchecked");
    assert_eq!(rate["passed"], false);
    assert!(rate["limit"].is_null() && number(rate, "value") > 0.0);
    assert_eq!(out["feasible"], false);
}

#[test]
fn plan_fastest_is_quicker_and_passes_every_check() {
    let out = json(&[
        "plan",
        "--wall-height-mm",
        "400",
        "--fastest",
        "--format",
        "json",
    ]);
    assert_eq!(out["timing"], "fastest");
    assert_eq!(out["status"], "pass");
    assert_eq!(out["feasible"], true);
    let total = number(&out, "total_duration_s");
    assert!((total - 2.638).abs() < 0.01, "{total}");
    assert!((number(&out, "reference_duration_s") - 10.076).abs() < 1e-3);
    assert!((number(&out, "time_saved_s") - (10.076 - total)).abs() < 1e-3);
    for phase in out["phases"].as_array().unwrap() {
        assert!(phase["limiting"].is_string(), "{phase}");
        assert!(number(phase, "mean_speed_m_s") > 0.5);
    }
    assert_eq!(
        out["phases"][0]["limiting"],
        "units[0].max_sprocket_speed_rad_s"
    );
    // A cylinder limit below today's peak (36.8 mm/s) slows the plan where the cylinder
    // moves, and every rate stays within it.
    let out = json(&[
        "plan",
        "--wall-height-mm",
        "400",
        "--fastest",
        "--set",
        "joints[*].front_cylinder.max_speed_mm_s=12",
        "--set",
        "joints[*].rear_cylinder.max_speed_mm_s=12",
        "--format",
        "json",
    ]);
    assert_eq!(out["status"], "pass");
    let rows = out["trajectory"].as_array().unwrap();
    for row in rows {
        // Both cylinders of the one joint move by the same change.
        let rate = number(row, "stroke_rate_mm_s");
        assert!(rate.abs() <= 12.0 + 1e-6, "{rate}");
    }
    assert!(rows.iter().any(|row| number(row, "speed_m_s") < 0.5));
    let text = stdout(&atv(&[
        "plan",
        "--wall-height-mm",
        "400",
        "--fastest",
        "--set",
        "joints[*].front_cylinder.max_speed_mm_s=12",
    ]));
    assert!(
        text.contains("joints[0].front_cylinder.max_speed_mm_s (retracting)"),
        "{text}"
    );
    // 12 mm/s is a third of the reference plan's peak: even the fastest crossing is slower.
    assert!(
        text.contains(
            "fastest crossing under every limit: 12.760 s, 2.684 s slower than at the reference speed (10.076 s)"
        ),
        "{text}"
    );
}

#[test]
fn plan_total_time_takes_that_long_or_says_why_not() {
    let out = json(&[
        "plan",
        "--wall-height-mm",
        "400",
        "--total-time-s",
        "6",
        "--format",
        "json",
    ]);
    assert_eq!(out["timing"], "total_time");
    assert!((number(&out, "total_duration_s") - 6.0).abs() < 1e-6);
    assert_eq!(out["status"], "pass");
    let keys = out["key_times_s"].as_array().unwrap();
    assert!((keys.last().unwrap().as_f64().unwrap() - 6.0).abs() < 1e-6);
    assert_bad_input(
        &["plan", "--wall-height-mm", "400", "--total-time-s", "2"],
        "--total-time-s 2: a crossing in 2 s is impossible: units[0].max_sprocket_speed_rad_s binds, and the shortest crossing under every limit takes 2.638 s",
    );
    assert_bad_input(
        &[
            "plan",
            "--wall-height-mm",
            "400",
            "--total-time-s",
            "6",
            "--set",
            "joints[*].front_cylinder.max_speed_mm_s=12",
        ],
        "joints[0].front_cylinder.max_speed_mm_s",
    );
    assert_bad_input(
        &["plan", "--wall-height-mm", "400", "--total-time-s", "-1"],
        "invalid value '-1' for '--total-time-s <S>': must be a number > 0",
    );
    assert_bad_input(
        &["plan", "--wall-height-mm", "400", "--total-time-s", "inf"],
        "--total-time-s",
    );
    assert_bad_input(
        &[
            "plan",
            "--wall-height-mm",
            "400",
            "--total-time-s",
            "5",
            "--fastest",
        ],
        "cannot be used with",
    );
    let three = fixtures().join("three-unit.json");
    assert_bad_input(
        &[
            "plan",
            "--vehicle",
            three.to_str().unwrap(),
            "--wall-height-mm",
            "300",
            "--fastest",
        ],
        "no limit bounds the acceleration",
    );
}

#[test]
fn report_summarises_the_paper_vehicle() {
    let output = atv(&["report"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = stdout(&output);
    assert!(
        text.contains("capacity pitch-up 2206.50–2650.72 N·m, pitch-down 2992.93–3537.12 N·m"),
        "{text}"
    );
    assert!(
        text.contains(
            "climbable wall: 592.81 mm by pitching vs 263.04 mm standing level (+125.4 %)"
        ),
        "{text}"
    );
    assert!(
        text.contains("400 mm wall: strokes -19 / +22 / +26 / -26 mm"),
        "{text}"
    );
    assert!(
        text.contains("paper comparison: 94 printed numbers and claims"),
        "{text}"
    );
}

#[test]
fn report_out_writes_tables_and_figures_and_omits_the_paper_for_other_vehicles() {
    let directory = std::env::temp_dir().join(format!("atv-report-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    let out = directory.to_str().unwrap();
    let output = atv(&["report", "--out", out, "--set", "units[1].mass_kg=540"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert!(!stdout(&output).contains("paper comparison"));
    for file in [
        "summary.md",
        "mechanism.csv",
        "capability.csv",
        "plan-phases.csv",
        "plan-trajectory.csv",
        "figures/fig13-unit-pitch.svg",
    ] {
        assert!(directory.join(file).is_file(), "{file} missing");
    }
    assert!(!directory.join("reproduction.md").exists());
    let svg = std::fs::read_to_string(directory.join("figures/fig29-plan-stroke.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("Figure 29"));
    let leftovers: Vec<_> = std::fs::read_dir(&directory)
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| {
            e.path()
                .extension()
                .is_some_and(|x| x == "tmp" || x == "partial")
        })
        .collect();
    assert!(leftovers.is_empty());
    // Several runs into the same folder at once: every one succeeds, whole files only.
    let alone = std::fs::read_to_string(directory.join("summary.md")).unwrap();
    let runs: Vec<_> = (0..3)
        .map(|_| {
            std::process::Command::new(env!("CARGO_BIN_EXE_atv"))
                .args(["report", "--out", out, "--set", "units[1].mass_kg=540"])
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for run in runs {
        let done = run.wait_with_output().unwrap();
        assert_eq!(
            done.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&done.stderr)
        );
    }
    for folder in [directory.clone(), directory.join("figures")] {
        let names: Vec<String> = std::fs::read_dir(&folder)
            .unwrap()
            .filter_map(Result::ok)
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
    }
    let together = std::fs::read_to_string(directory.join("summary.md")).unwrap();
    assert_eq!(together, alone);
    // A file where the directory should be: refused, nothing written.
    let blocker = directory.join("blocker");
    std::fs::write(&blocker, "x").unwrap();
    assert_bad_input(
        &["report", "--out", blocker.to_str().unwrap()],
        "not a directory",
    );
    assert_eq!(std::fs::read_to_string(&blocker).unwrap(), "x");
    let _ = std::fs::remove_dir_all(&directory);
}

#[test]
fn design_sweeps_over_one_and_two_parameters() {
    let output = atv(&[
        "sweep",
        "--over",
        "units[*].suspension.torsion_stiffness_n_m_per_rad=61.5:184.5:61.5",
        "--stroke-change-mm",
        "10",
        "--compact",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = stdout(&output);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(
        lines[0].starts_with("units[*].suspension.torsion_stiffness_n_m_per_rad,stroke_change_mm,")
    );
    assert!(!lines[0].contains("_wheel1_"));
    let header: Vec<&str> = lines[0].split(',').collect();
    let eta = header.iter().position(|h| *h == "eta1_deg").unwrap();
    // Table 6 at 10 mm: η1 −5.117 / −4.987 / −4.950 for 0.5 / 1 / 1.5 k_t.
    let etas: Vec<f64> = lines[1..]
        .iter()
        .map(|l| l.split(',').nth(eta).unwrap().parse().unwrap())
        .collect();
    for (got, want) in etas.iter().zip([-5.1166, -4.9871, -4.9498]) {
        assert!((got - want).abs() < 1e-3, "{got} vs {want}");
    }
    let grid = atv(&[
        "sweep",
        "--over",
        "units[0].mass_kg=400:500:50",
        "--over",
        "joints[0].link_length_mm=350:400:50",
        "--from-mm",
        "-1",
        "--to-mm",
        "1",
        "--step-mm",
        "1",
        "--compact",
        "--format",
        "jsonl",
    ]);
    let rows: Vec<Value> = stdout(&grid)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 3 * 2 * 3);
    assert_eq!(rows[3]["units[0].mass_kg"], 400);
    assert_eq!(rows[3]["joints[0].link_length_mm"], 400);
    assert_bad_input(
        &[
            "sweep",
            "--over",
            "units[0].mass_kg=-10:10:10",
            "--stroke-change-mm",
            "0",
        ],
        "units[0].mass_kg = -10: must be > 0",
    );
    assert_bad_input(
        &["sweep", "--over", "units[0].mass=1:2:1"],
        "no field `mass`",
    );
    assert_bad_input(&["sweep", "--over", "units[0].mass_kg=1:2"], "FROM:TO:STEP");
}

#[test]
fn report_runs_for_a_vehicle_file_that_is_not_the_paper_one() {
    let file = fixtures().join("heavier-rear.json");
    let output = atv(&["report", "--vehicle", file.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = stdout(&output);
    assert!(text.contains("rear unit 20 % heavier"), "{text}");
    assert!(
        text.contains("climbable wall:") && text.contains("400 mm wall:"),
        "{text}"
    );
    assert!(!text.contains("paper comparison"), "{text}");
}

#[test]
fn the_same_command_gives_the_same_bytes_on_any_number_of_threads() {
    let run = |threads: &str, args: &[&str]| {
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_atv"))
            .args(args)
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .expect("the atv binary runs");
        assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
        output.stdout
    };
    for args in [
        &["sweep", "--step-mm", "0.1", "--format", "jsonl"][..],
        &["plan", "--wall-height-mm", "400", "--format", "json"][..],
        &["capability", "--format", "json"][..],
    ] {
        let one = run("1", args);
        assert_eq!(one, run("3", args), "{args:?}");
    }
}

#[test]
fn sweep_shards_concatenate_into_the_whole_sweep() {
    let whole = atv(&["sweep", "--step-mm", "0.25", "--compact"]);
    assert_eq!(whole.status.code(), Some(0), "{}", stderr(&whole));
    let mut joined = Vec::new();
    for part in ["1/3", "2/3", "3/3"] {
        let output = atv(&["sweep", "--step-mm", "0.25", "--compact", "--shard", part]);
        assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
        joined.extend(output.stdout);
    }
    assert_eq!(joined, whole.stdout);
    // The header comes once, with part 1; every row once, in order.
    let text = String::from_utf8(joined).unwrap();
    assert_eq!(
        text.lines()
            .filter(|l| l.starts_with("stroke_change_mm"))
            .count(),
        1
    );
    assert_eq!(text.lines().count(), 402);
    let design = [
        "sweep",
        "--step-mm",
        "10",
        "--over",
        "units[*].mass_kg=400:500:25",
        "--format",
        "jsonl",
    ];
    let whole = atv(&design);
    let mut joined = Vec::new();
    for part in ["1/4", "2/4", "3/4", "4/4"] {
        let mut args = design.to_vec();
        args.extend(["--shard", part]);
        joined.extend(atv(&args).stdout);
    }
    assert_eq!(joined, whole.stdout);
}

#[test]
fn a_unit_on_one_wheel_has_a_contact_and_traction() {
    // At full retraction the paper vehicle's front unit stands on its last wheel alone.
    let out = json(&["drive", "--stroke-change-mm", "-50", "--format", "json"]);
    for key in ["front", "rear"] {
        let pressure = number(&out["min_pressure_kpa"], key);
        assert!(pressure.is_finite(), "{key}: {pressure}");
        assert!(number(&out["traction_n"], key) > 0.0, "{key}");
    }
    // One slip for both tracks, no longer the 27-32 % of a front track without traction.
    let slip = number(&out, "slip");
    assert!(slip > 0.0 && slip < 0.1, "slip {slip}");
}

#[test]
fn draw_gives_an_svg_of_the_pose_on_stdout_or_in_a_file() {
    let output = atv(&["draw", "--stroke-change-mm", "-26", "--loads"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let svg = stdout(&output);
    assert!(svg.starts_with("<svg"));
    for part in [
        "units[0].wheels[5]",
        "units[1].sprocket",
        "units[1].idler",
        "joints[0].link",
        "units[0].track",
        "ground",
    ] {
        assert!(svg.contains(&format!("data-part=\"{part}\"")), "{part}");
    }
    // The same wheel centre as `atv attitude` prints (mm, 3 decimals).
    let attitude = json(&["attitude", "--stroke-change-mm", "-26", "--format", "json"]);
    let centre = &attitude["units"][0]["wheels"][5]["centre_mm"];
    let x = format!("data-x-mm=\"{:.3}\"", centre[0].as_f64().unwrap());
    assert!(svg.contains(&x), "{x}");
    let dir = std::env::temp_dir().join(format!("atv-draw-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("pose.svg");
    let output = atv(&[
        "draw",
        "--stroke-change-mm",
        "0",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_eq!(output.status.code(), Some(0));
    assert!(std::fs::read_to_string(&file).unwrap().contains("</svg>"));
    let _ = std::fs::remove_dir_all(&dir);
    common::assert_bad_input(
        &["draw", "--stroke-change-mm", "60"],
        &["--stroke-change-mm", "outside its range"],
    );
    // On a terrain: the same pose as `atv attitude --terrain`, the profile under it.
    let raised = fixtures().join("../terrain/raised-flat.json");
    let raised = raised.to_str().unwrap();
    let on = [
        "--stroke-change-mm",
        "10",
        "--terrain",
        raised,
        "--position-mm",
        "500",
    ];
    let output = atv(&[&["draw"][..], &on].concat());
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let svg = stdout(&output);
    let attitude = json(&[&["attitude"][..], &on, &["--format", "json"]].concat());
    let centre = &attitude["units"][1]["wheels"][0]["centre_mm"];
    let z = format!("data-z-mm=\"{:.3}\"", centre[1].as_f64().unwrap());
    assert!(svg.contains(&z), "{z}");
    // The ground drawn 250 mm up (z flipped in SVG coordinates).
    assert!(svg.contains(",-250.000"), "the raised ground");
}

//! `atv` on chains of three and four units: every command runs, and the printed loads,
//! wheel centres and centres of mass balance the vehicle by themselves.

use std::path::PathBuf;

mod common;
use common::{assert_bad_input, atv, stderr, stdout};

use serde_json::Value;

const G: f64 = 9.81;
/// Road-wheel radius plus track thickness of the fixtures, mm.
const WHEEL_CENTRE_HEIGHT_MM: f64 = 108.0;

fn fixture(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/vehicles")
        .join(format!("{name}.json"))
        .display()
        .to_string()
}

fn json(args: &[&str]) -> Value {
    let output = atv(args);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{args:?}: {}",
        stderr(&output)
    );
    serde_json::from_str(&stdout(&output)).expect("valid JSON on stdout")
}

fn array(value: &Value) -> &Vec<Value> {
    value
        .as_array()
        .unwrap_or_else(|| panic!("not an array: {value}"))
}

fn number(value: &Value) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("not a number: {value}"))
}

/// Global vertical force and pitch moment from the printed `units` only, N and N·m.
fn global_balance(units: &[Value]) -> (f64, f64) {
    let (mut force, mut moment) = (0.0, 0.0);
    for unit in units {
        let weight = number(&unit["mass_kg"]) * G;
        let com_x = number(&unit["centre_of_mass_mm"][0]) / 1e3;
        force -= weight;
        moment -= weight * com_x;
        for wheel in array(&unit["wheels"]) {
            // Two track sides: the printed load is per side.
            let load = 2.0 * number(&wheel["load_n"]);
            force += load;
            moment += load * number(&wheel["centre_mm"][0]) / 1e3;
        }
    }
    (force, moment)
}

/// Loaded wheels stand on the ground, free ones clear it and carry nothing.
fn assert_wheels_on_or_above_ground(units: &[Value]) {
    for unit in units {
        for wheel in array(&unit["wheels"]) {
            let z = number(&wheel["centre_mm"][1]);
            match wheel["state"].as_str().expect("a state name") {
                "free" => {
                    assert!(z >= WHEEL_CENTRE_HEIGHT_MM - 1e-9, "{wheel}");
                    assert!(number(&wheel["load_n"]).abs() < 1e-12, "{wheel}");
                }
                _ => assert!((z - WHEEL_CENTRE_HEIGHT_MM).abs() < 1e-6, "{wheel}"),
            }
        }
    }
}

#[test]
fn attitudes_of_chains_balance_from_the_printed_numbers() {
    for (name, units, strokes) in [
        ("three-unit", 3, "-20,-20,10,10"),
        ("three-unit", 3, "-26,-26,-26,-26"),
        ("four-unit", 4, "-10,-10,-10,-10,-10,-10"),
        ("four-unit", 4, "5,5,-5,-5,10,10"),
        ("mirror-three-unit", 3, "15,15,15,15"),
    ] {
        let vehicle = fixture(name);
        let out = json(&[
            "attitude",
            "--vehicle",
            &vehicle,
            "--cylinder-stroke-changes-mm",
            strokes,
            "--format",
            "json",
        ]);
        let printed = array(&out["units"]);
        assert_eq!(printed.len(), units);
        assert_eq!(array(&out["joints"]).len(), units - 1);
        let (force, moment) = global_balance(printed);
        assert!(force.abs() < 1e-6, "{name} {strokes}: force {force:e} N");
        assert!(
            moment.abs() < 1e-6,
            "{name} {strokes}: moment {moment:e} N·m"
        );
        assert_wheels_on_or_above_ground(printed);
        // Two-unit keys are for two-unit vehicles only; the chain says it per joint.
        assert!(out.get("eta1_deg").is_none());
        for joint in array(&out["joints"]) {
            for key in [
                "front_stroke_change_mm",
                "rear_stroke_change_mm",
                "relative_pitch_deg",
                "link_angle_deg",
                "force_x_n",
                "force_z_n",
                "pitch_moment_front_n_m",
                "pitch_moment_rear_n_m",
            ] {
                number(&joint[key]);
            }
        }
    }
}

#[test]
fn the_first_joint_force_is_what_the_units_ahead_do_not_carry() {
    let vehicle = fixture("four-unit");
    let out = json(&[
        "attitude",
        "--vehicle",
        &vehicle,
        "--stroke-change-mm",
        "-10",
        "--format",
        "json",
    ]);
    let units = array(&out["units"]);
    let joints = array(&out["joints"]);
    let mut ahead = 0.0;
    for (k, joint) in joints.iter().enumerate() {
        let unit = &units[k];
        let wheels: f64 = array(&unit["wheels"])
            .iter()
            .map(|w| 2.0 * number(&w["load_n"]))
            .sum();
        ahead += wheels - number(&unit["mass_kg"]) * G;
        assert!(
            (number(&joint["force_z_n"]) - ahead).abs() < 1e-6,
            "joint {k}"
        );
        assert!(
            number(&joint["force_x_n"]).abs() < 1e-9,
            "at rest, joint {k}"
        );
    }
}

#[test]
fn two_unit_json_keeps_its_keys_and_gains_the_chain() {
    let out = json(&["attitude", "--stroke-change-mm", "-26", "--format", "json"]);
    for key in [
        "eta1_deg",
        "eta2_deg",
        "coupling_force_z_n",
        "pitch_moment_front_n_m",
    ] {
        number(&out[key]);
    }
    let (force, moment) = global_balance(array(&out["units"]));
    assert!(force.abs() < 1e-6 && moment.abs() < 1e-6);
    assert!(
        (number(&out["joints"][0]["force_z_n"]) - number(&out["coupling_force_z_n"])).abs() < 1e-12
    );
}

#[test]
fn every_command_runs_on_three_and_four_units() {
    for name in ["three-unit", "four-unit", "mirror-three-unit"] {
        let vehicle = fixture(name);
        for args in [
            vec!["vehicle"],
            vec!["vehicle", "--format", "json"],
            vec!["mechanism", "--joint", "2"],
            vec!["attitude", "--stroke-change-mm", "-10"],
            vec!["sweep", "--step-mm", "5", "--compact"],
            vec!["capability", "--format", "json"],
            vec!["pressure", "--stroke-change-mm", "10"],
            vec!["drive", "--eta1-deg", "3", "--format", "json"],
            vec!["drive", "--mode", "locked"],
            vec!["plan", "--wall-height-mm", "300", "--format", "json"],
            vec!["report"],
        ] {
            let mut full = args.clone();
            full.extend(["--vehicle", vehicle.as_str()]);
            let output = atv(&full);
            assert_eq!(
                output.status.code(),
                Some(0),
                "{name} {args:?}: {}",
                stderr(&output)
            );
            assert!(!stdout(&output).is_empty(), "{name} {args:?}");
        }
    }
}

#[test]
fn a_plan_for_a_chain_has_two_n_plus_one_phases() {
    let vehicle = fixture("three-unit");
    let out = json(&[
        "plan",
        "--vehicle",
        &vehicle,
        "--wall-height-mm",
        "300",
        "--format",
        "json",
    ]);
    assert_eq!(array(&out["phases"]).len(), 7);
}

#[test]
fn stroke_flags_that_do_not_fit_the_chain_are_refused() {
    let vehicle = fixture("three-unit");
    assert_bad_input(
        &[
            "attitude",
            "--vehicle",
            &vehicle,
            "--cylinder-stroke-changes-mm",
            "1,2,3",
        ],
        &["--cylinder-stroke-changes-mm", "4 cylinders"],
    );
    assert_bad_input(
        &[
            "attitude",
            "--vehicle",
            &vehicle,
            "--front-stroke-change-mm",
            "1",
            "--rear-stroke-change-mm",
            "1",
        ],
        &["--cylinder-stroke-changes-mm", "3 units"],
    );
    assert_bad_input(
        &[
            "attitude",
            "--vehicle",
            &vehicle,
            "--cylinder-stroke-changes-mm",
            "0,0,0,60",
        ],
        &["joints[1] rear cylinder", "60.000 mm"],
    );
    assert_bad_input(
        &["mechanism", "--vehicle", &vehicle, "--joint", "3"],
        &["--joint 3", "1 to 2"],
    );
}

#[test]
fn a_sweep_marks_strokes_without_an_attitude_and_leaves_their_numbers_out() {
    // The four-unit chain has no attitude from +30 mm on (MODEL: an end unit's loaded arms
    // would pass the vertical, or its sprocket the ground).
    let vehicle = fixture("four-unit");
    let output = atv(&[
        "sweep",
        "--vehicle",
        &vehicle,
        "--step-mm",
        "10",
        "--compact",
        "--format",
        "jsonl",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = stdout(&output);
    assert!(!text.contains("null") && !text.contains("NaN"));
    let rows: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    assert_eq!(rows.len(), 11);
    let status: Vec<&str> = rows
        .iter()
        .map(|r| r["status"].as_str().expect("a status"))
        .collect();
    assert_eq!(status[..8], ["ok"; 8]);
    assert!(status[8..].iter().all(|s| *s != "ok"), "{status:?}");
    assert_eq!(rows[10]["stroke_change_mm"], 50.0);
    assert!(rows[10].get("unit1_pitch_deg").is_none());
    assert!(stderr(&output).contains("3 rows have no attitude"));
}

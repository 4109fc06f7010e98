use approx::assert_relative_eq;
use serde_json::{Value, json};

use super::*;

fn paper_tree() -> Value {
    serde_json::from_str(PAPER_VEHICLE_JSON).unwrap()
}

/// Loads the paper vehicle after `edit`, expecting validation to fail; returns the problems.
fn problems_after(edit: impl FnOnce(&mut Value)) -> Vec<Problem> {
    let mut tree = paper_tree();
    edit(&mut tree);
    match load(&tree.to_string(), &[]) {
        Err(VehicleError::Invalid(errors)) => errors.problems().to_vec(),
        other => panic!("expected validation problems, got {other:?}"),
    }
}

fn paths(problems: &[Problem]) -> Vec<&str> {
    problems.iter().map(|p| p.path.as_str()).collect()
}

#[test]
fn paper_vehicle_loads_in_si_units() {
    let vehicle = Vehicle::paper();
    assert_eq!(vehicle.units().len(), 2);
    let front = &vehicle.units()[0];
    assert_relative_eq!(front.mass, 450.0);
    assert_eq!(front.road_wheels, 6);
    assert_relative_eq!(front.pivot_span, 1.080);
    assert_relative_eq!(front.pivot_pitch(), 0.216);
    assert_relative_eq!(front.suspension.arm_length, 0.1305);
    assert_relative_eq!(front.suspension.static_arm_angle, 33.52_f64.to_radians());
    assert_relative_eq!(vehicle.joints()[0].front_unit_hitch.distance, 0.33388);
    assert_relative_eq!(vehicle.joints()[0].rear_unit_hitch.distance, 0.20213);
    assert_relative_eq!(vehicle.joints()[0].max_pressure, 16.0e6);
    assert_relative_eq!(vehicle.joints()[0].front_cylinder.neutral_stroke(), 0.25582);
    assert_relative_eq!(vehicle.joints()[0].rear_cylinder.neutral_stroke(), 0.25751);
    assert_relative_eq!(vehicle.track().wheel_centre_height(), 0.108);
}

#[test]
fn free_arm_angle_is_derived_from_the_static_load() {
    // docs/model.md, "Torsion-bar suspension": θ0 = θs + (m g / 2n) r_b cos θs / k_t = 52.164° for the paper vehicle.
    for unit in Vehicle::paper().units() {
        assert_relative_eq!(
            unit.suspension.free_arm_angle.to_degrees(),
            52.164,
            epsilon = 5e-4
        );
    }
}

#[test]
fn stiffness_override_keeps_the_static_angle_and_moves_theta0() {
    let set: Override = "units[*].suspension.torsion_stiffness_n_m_per_rad=61.5"
        .parse()
        .unwrap();
    let vehicle = load(PAPER_VEHICLE_JSON, &[set]).unwrap();
    for unit in vehicle.units() {
        let s = unit.suspension;
        assert_relative_eq!(s.static_arm_angle, 33.52_f64.to_radians());
        // Half the stiffness doubles the static deflection θ0 − θs.
        let paper = Vehicle::paper().units()[0].suspension;
        assert_relative_eq!(
            s.free_arm_angle - s.static_arm_angle,
            2.0 * (paper.free_arm_angle - paper.static_arm_angle),
            max_relative = 1e-12
        );
    }
}

#[test]
fn override_of_one_unit_leaves_the_other() {
    let set: Override = "units[1].mass_kg=540".parse().unwrap();
    let vehicle = load(PAPER_VEHICLE_JSON, &[set]).unwrap();
    assert_relative_eq!(vehicle.units()[0].mass, 450.0);
    assert_relative_eq!(vehicle.units()[1].mass, 540.0);
}

#[test]
fn override_errors_name_the_path() {
    let unknown: Override = "units[0].suspension.spring_rate=1".parse().unwrap();
    let error = load(PAPER_VEHICLE_JSON, &[unknown])
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("units[0].suspension has no field `spring_rate`"),
        "{error}"
    );

    let out_of_range: Override = "units[2].mass_kg=1".parse().unwrap();
    let error = load(PAPER_VEHICLE_JSON, &[out_of_range])
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("units has 2 element(s); index 2 is out of range"),
        "{error}"
    );

    let not_a_number: Override = "units[0].mass_kg=heavy".parse().unwrap();
    let error = load(PAPER_VEHICLE_JSON, &[not_a_number])
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("units[0].mass_kg=heavy") && error.contains("takes a number"),
        "{error}"
    );

    let nan: Override = "units[0].mass_kg=NaN".parse().unwrap();
    let error = load(PAPER_VEHICLE_JSON, &[nan]).unwrap_err().to_string();
    assert!(error.contains("finite number"), "{error}");

    let group: Override = "track=1".parse().unwrap();
    let error = load(PAPER_VEHICLE_JSON, &[group]).unwrap_err().to_string();
    assert!(error.contains("width_mm"), "{error}");

    assert!(matches!(
        "units[0].mass_kg".parse::<Override>(),
        Err(OverrideError::NotAnAssignment { .. })
    ));
    assert!(matches!(
        "units[x].mass_kg=1".parse::<Override>(),
        Err(OverrideError::BadPath { .. })
    ));
    assert!(matches!(
        "units[0.mass_kg=1".parse::<Override>(),
        Err(OverrideError::BadPath { .. })
    ));
}

#[test]
fn overridden_value_is_validated_like_a_file() {
    let negative: Override = "units[1].suspension.arm_length_mm=-130.5".parse().unwrap();
    let error = load(PAPER_VEHICLE_JSON, &[negative])
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("units[1].suspension.arm_length_mm = -130.5: must be > 0"),
        "{error}"
    );

    let fractional: Override = "units[0].road_wheels_per_side=5.5".parse().unwrap();
    let error = load(PAPER_VEHICLE_JSON, &[fractional])
        .unwrap_err()
        .to_string();
    assert!(error.contains("units[0].road_wheels_per_side"), "{error}");
}

#[test]
fn malformed_json_reports_line_and_column() {
    let truncated = &PAPER_VEHICLE_JSON[..200];
    match parse_raw(truncated) {
        Err(VehicleError::Syntax { line, column, .. }) => {
            assert!(line > 1 && column > 0, "line {line} column {column}");
        }
        other => panic!("expected a syntax error, got {other:?}"),
    }
    let broken = PAPER_VEHICLE_JSON.replacen("\"mass_kg\": 450.0,", "\"mass_kg\": 450.0,,", 1);
    match parse_raw(&broken) {
        Err(VehicleError::Syntax { line, column, .. }) => assert_eq!((line, column), (7, 24)),
        other => panic!("expected a syntax error, got {other:?}"),
    }
}

#[test]
fn unknown_field_is_named_with_its_path() {
    let mut tree = paper_tree();
    tree["units"][1]["suspension"]["damping"] = json!(1.0);
    let error = parse_raw(&serde_json::to_string_pretty(&tree).unwrap()).unwrap_err();
    match &error {
        VehicleError::Schema {
            path,
            position,
            message,
        } => {
            assert!(path.starts_with("units[1].suspension"), "{path}");
            assert!(message.contains("unknown field `damping`"), "{message}");
            assert!(position.is_some());
        }
        other => panic!("expected a schema error, got {other:?}"),
    }
}

#[test]
fn wrong_type_and_missing_field_are_named() {
    let mut tree = paper_tree();
    tree["track"]["width_mm"] = json!("wide");
    let error = parse_raw(&tree.to_string()).unwrap_err().to_string();
    assert!(error.starts_with("track.width_mm: invalid type"), "{error}");

    let mut tree = paper_tree();
    tree["joints"][0].as_object_mut().unwrap().remove("bore_mm");
    let error = parse_raw(&tree.to_string()).unwrap_err().to_string();
    assert!(
        error.contains("joints[0]") && error.contains("missing field `bore_mm`"),
        "{error}"
    );
}

#[test]
fn trailing_text_is_refused() {
    let text = format!("{PAPER_VEHICLE_JSON} {{}}");
    assert!(matches!(parse_raw(&text), Err(VehicleError::Syntax { .. })));
}

#[test]
fn every_problem_is_reported_not_just_the_first() {
    let problems = problems_after(|v| {
        v["units"][0]["mass_kg"] = json!(-450.0);
        v["units"][1]["suspension"]["arm_length_mm"] = json!(-130.5);
        v["joints"][0]["efficiency"] = json!(1.5);
    });
    assert_eq!(
        paths(&problems),
        [
            "units[0].mass_kg",
            "units[1].suspension.arm_length_mm",
            "joints[0].efficiency"
        ]
    );
    assert_eq!(
        problems[1].to_string(),
        "units[1].suspension.arm_length_mm = -130.5: must be > 0"
    );
}

#[test]
fn masses_must_be_positive() {
    let problems = problems_after(|v| v["units"][1]["mass_kg"] = json!(0.0));
    assert_eq!(paths(&problems), ["units[1].mass_kg"]);
    assert_eq!(problems[0].expected, "must be > 0");
}

#[test]
fn absurd_magnitudes_are_refused() {
    let problems = problems_after(|v| v["units"][0]["pivot_span_mm"] = json!(1e308));
    assert_eq!(paths(&problems), ["units[0].pivot_span_mm"]);
    assert!(
        problems[0].expected.contains("≤ 100000 mm"),
        "{}",
        problems[0].expected
    );
}

#[test]
fn lengths_must_be_positive() {
    let problems = problems_after(|v| v["units"][0]["sprocket"]["distance_mm"] = json!(-1.0));
    assert_eq!(paths(&problems), ["units[0].sprocket.distance_mm"]);
}

#[test]
fn stiffness_and_pressure_must_be_positive() {
    let problems = problems_after(|v| {
        v["units"][0]["suspension"]["torsion_stiffness_n_m_per_rad"] = json!(0.0);
        v["joints"][0]["max_pressure_mpa"] = json!(-16.0);
    });
    assert_eq!(
        paths(&problems),
        [
            "units[0].suspension.torsion_stiffness_n_m_per_rad",
            "joints[0].max_pressure_mpa"
        ]
    );
}

#[test]
fn efficiency_must_be_in_the_unit_interval() {
    for bad in [0.0, -0.1, 1.0001] {
        let problems = problems_after(|v| v["joints"][0]["efficiency"] = json!(bad));
        assert_eq!(paths(&problems), ["joints[0].efficiency"]);
        assert_eq!(problems[0].expected, "must be in (0, 1]");
    }
    let mut tree = paper_tree();
    tree["joints"][0]["efficiency"] = json!(1.0);
    assert!(load(&tree.to_string(), &[]).is_ok());
}

#[test]
fn rod_must_be_thinner_than_bore() {
    let problems = problems_after(|v| v["joints"][0]["rod_mm"] = json!(50.0));
    assert_eq!(paths(&problems), ["joints[0].rod_mm"]);
    assert!(problems[0].expected.contains("bore_mm (50)"));
}

#[test]
fn stroke_range_must_be_ordered() {
    let problems =
        problems_after(|v| v["joints"][0]["rear_cylinder"]["stroke_max_mm"] = json!(207.51));
    assert_eq!(paths(&problems), ["joints[0].rear_cylinder.stroke_max_mm"]);
}

#[test]
fn stroke_ends_must_close_the_cylinder_triangle() {
    // a + b = 386.7 mm: a full extension of 400 mm cannot close the triangle.
    let problems =
        problems_after(|v| v["joints"][0]["front_cylinder"]["stroke_max_mm"] = json!(400.0));
    assert_eq!(paths(&problems), ["joints[0].front_cylinder.stroke_max_mm"]);
    assert!(
        problems[0].expected.contains("136.7 < stroke < 386.7"),
        "{}",
        problems[0].expected
    );

    // Both ends and mid-stroke below |a − b| = 170.76 mm.
    let problems = problems_after(|v| {
        v["joints"][0]["rear_cylinder"]["stroke_min_mm"] = json!(100.0);
        v["joints"][0]["rear_cylinder"]["stroke_max_mm"] = json!(150.0);
    });
    assert_eq!(
        paths(&problems),
        [
            "joints[0].rear_cylinder.stroke_min_mm",
            "joints[0].rear_cylinder.stroke_max_mm",
            "joints[0].rear_cylinder"
        ]
    );
    assert_eq!(problems[2].value, "mid-stroke 125");
}

#[test]
fn bump_stop_must_be_below_the_static_angle() {
    let problems =
        problems_after(|v| v["units"][0]["suspension"]["bump_stop_angle_deg"] = json!(40.0));
    assert_eq!(
        paths(&problems),
        ["units[0].suspension.bump_stop_angle_deg"]
    );
}

#[test]
fn installation_angle_must_stay_below_ninety_degrees() {
    // k_t = 30 N·m/rad: θ0 = 33.52° + 76.4° > 90°.
    let problems = problems_after(|v| {
        v["units"][1]["suspension"]["torsion_stiffness_n_m_per_rad"] = json!(30.0)
    });
    assert_eq!(
        paths(&problems),
        ["units[1].suspension.torsion_stiffness_n_m_per_rad"]
    );
    assert!(
        problems[0].expected.contains("θ0 = 109.9"),
        "{}",
        problems[0].expected
    );
}

#[test]
fn at_least_two_road_wheels() {
    let problems = problems_after(|v| v["units"][0]["road_wheels_per_side"] = json!(1));
    assert_eq!(paths(&problems), ["units[0].road_wheels_per_side"]);
}

#[test]
fn a_chain_needs_one_joint_between_each_pair_of_units() {
    // A copy of the rear unit as a third unit, without its joint: the missing joint and
    // the missing rear hitch of the new middle unit are named.
    let problems = problems_after(|v| {
        let rear = v["units"][1].clone();
        v["units"].as_array_mut().unwrap().push(rear);
    });
    assert_eq!(
        paths(&problems),
        ["joints[1]", "units[1].rear_hitch"],
        "{problems:?}"
    );
    assert!(problems[0].expected.contains("joins units[1] to units[2]"));
    assert_eq!(problems[1].value, "missing");

    let problems = problems_after(|v| v["joints"].as_array_mut().unwrap().clear());
    assert_eq!(paths(&problems), ["joints[0]"]);
    assert_eq!(problems[0].value, "missing");

    let problems = problems_after(|v| {
        let joint = v["joints"][0].clone();
        v["joints"].as_array_mut().unwrap().push(joint);
    });
    assert_eq!(paths(&problems), ["joints[1]"]);
    assert_eq!(problems[0].value, "given");

    let problems = problems_after(|v| {
        v["units"].as_array_mut().unwrap().truncate(1);
        v["units"][0].as_object_mut().unwrap().remove("rear_hitch");
        v["joints"].as_array_mut().unwrap().clear();
    });
    assert_eq!(paths(&problems), ["units"]);
    assert!(problems[0].expected.contains("at least 2 units"));
}

#[test]
fn the_chain_fixtures_load() {
    for (file, units) in [
        (
            include_str!("../../../fixtures/vehicles/three-unit.json"),
            3,
        ),
        (include_str!("../../../fixtures/vehicles/four-unit.json"), 4),
        (
            include_str!("../../../fixtures/vehicles/mirror-three-unit.json"),
            3,
        ),
    ] {
        let vehicle = load(file, &[]).unwrap();
        assert_eq!(vehicle.unit_count(), units);
        assert_eq!(vehicle.joints().len(), units - 1);
        assert_eq!(vehicle.cylinder_count(), 2 * (units - 1));
    }
}

#[test]
fn hitches_must_match_the_joint() {
    let problems = problems_after(|v| {
        v["units"][0].as_object_mut().unwrap().remove("rear_hitch");
        v["units"][1]["rear_hitch"] = json!({ "distance_mm": 100.0, "angle_deg": 0.0 });
    });
    assert_eq!(
        paths(&problems),
        ["units[0].rear_hitch", "units[1].rear_hitch"]
    );
    assert!(problems[0].expected.starts_with("required"));
    assert!(problems[1].expected.starts_with("must be absent"));
}

#[test]
fn other_fields_are_range_checked() {
    let problems = problems_after(|v| {
        v["gravity_m_s2"] = json!(0.0);
        v["units"][0]["idler"]["angle_deg"] = json!(270.0);
        v["track"]["external_resistance_fr"] = json!(-0.01);
        v["ground"]["shear_displacement_m"] = json!(0.0);
    });
    assert_eq!(
        paths(&problems),
        [
            "gravity_m_s2",
            "units[0].idler.angle_deg",
            "track.external_resistance_fr",
            "ground.shear_displacement_m"
        ]
    );
}

#[test]
fn a_byte_order_mark_is_skipped_and_structs_are_objects_only() {
    let with_bom = format!("\u{feff}{PAPER_VEHICLE_JSON}");
    assert_eq!(load(&with_bom, &[]).unwrap(), Vehicle::paper());
    // serde would read a struct's fields from a list in order; a vehicle file names them.
    let mut tree: Value = serde_json::from_str(PAPER_VEHICLE_JSON).unwrap();
    tree["units"][1]["centre_of_mass"] = json!([678.75, 17.31]);
    let error = load(&tree.to_string(), &[]).unwrap_err();
    match &error {
        VehicleError::Schema { path, message, .. } => {
            assert_eq!(path, "units[1].centre_of_mass");
            assert!(message.contains("JSON object"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn names_with_control_characters_are_refused() {
    let problems = problems_after(|v| {
        v["name"] = json!("paper\u{1b}[2J");
        v["units"][0]["name"] = json!("front\nunit");
    });
    assert_eq!(paths(&problems), ["name", "units[0].name"]);
    assert!(
        problems[0].value.contains("\\u{1b}"),
        "{}",
        problems[0].value
    );
    assert!(problems[0].expected.contains("control characters"));
}

#[test]
fn the_paper_file_states_its_assumed_limits_in_si() {
    let vehicle = Vehicle::paper();
    for joint in vehicle.joints() {
        for cylinder in [joint.front_cylinder, joint.rear_cylinder] {
            assert_relative_eq!(cylinder.max_speed.unwrap(), 0.1);
            assert_eq!(cylinder.pump_flow, None);
        }
    }
    for unit in vehicle.units() {
        let limits = unit.drive_limits;
        assert_eq!(limits.max_sprocket_acceleration, Some(20.0));
        assert_eq!(limits.max_sprocket_speed, Some(30.0));
        assert_eq!(limits.max_sprocket_torque, Some(60.0));
        assert_eq!(limits.max_motor_power, Some(1500.0));
    }
}

#[test]
fn limits_are_optional_and_settable_on_a_file_without_them() {
    let text = include_str!("../../../fixtures/vehicles/three-unit.json");
    let bare = load(text, &[]).unwrap();
    assert!(
        bare.joints()
            .iter()
            .all(|j| j.front_cylinder.max_speed.is_none())
    );
    assert!(
        bare.units()
            .iter()
            .all(|u| u.drive_limits == DriveLimits::default())
    );
    let sets: Vec<Override> = [
        "joints[*].front_cylinder.max_speed_mm_s=12",
        "joints[1].rear_cylinder.pump_flow_l_min=6",
        "units[*].max_sprocket_torque_n_m=80",
    ]
    .iter()
    .map(|s| s.parse().unwrap())
    .collect();
    let limited = load(text, &sets).unwrap();
    for joint in limited.joints() {
        assert_relative_eq!(joint.front_cylinder.max_speed.unwrap(), 0.012);
        assert_eq!(joint.rear_cylinder.max_speed, None);
    }
    assert_eq!(limited.joints()[0].rear_cylinder.pump_flow, None);
    // 6 L/min = 1e-4 m³/s.
    assert_relative_eq!(limited.joints()[1].rear_cylinder.pump_flow.unwrap(), 1e-4);
    assert!(
        limited
            .units()
            .iter()
            .all(|u| u.drive_limits.max_sprocket_torque == Some(80.0))
    );
    let error = load(
        text,
        &["joints[0].front_cylinder.max_speed_mm_s=fast"
            .parse()
            .unwrap()],
    )
    .unwrap_err();
    assert!(error.to_string().contains("takes a number"), "{error}");
}

#[test]
fn limits_are_validated_with_their_paths() {
    let problems = problems_after(|tree| {
        tree["joints"][0]["front_cylinder"]["max_speed_mm_s"] = json!(-5.0);
        tree["joints"][0]["rear_cylinder"]["pump_flow_l_min"] = json!(0.0);
        tree["units"][1]["max_sprocket_accel_rad_s2"] = json!(1e9);
        tree["units"][0]["max_motor_power_w"] = json!(-1.0);
    });
    assert_eq!(
        paths(&problems),
        [
            "units[0].max_motor_power_w",
            "units[1].max_sprocket_accel_rad_s2",
            "joints[0].front_cylinder.max_speed_mm_s",
            "joints[0].rear_cylinder.pump_flow_l_min",
        ]
    );
    assert_eq!(problems[2].value, "-5");
    assert_eq!(problems[2].expected, "must be > 0");
    // Overridden, the same check names the same path.
    let set: Override = "joints[*].front_cylinder.max_speed_mm_s=-1"
        .parse()
        .unwrap();
    let error = load(PAPER_VEHICLE_JSON, &[set]).unwrap_err();
    assert!(
        error
            .to_string()
            .contains("joints[0].front_cylinder.max_speed_mm_s = -1: must be > 0"),
        "{error}"
    );
}

#[test]
fn field_values_read_what_an_override_would_replace() {
    let tree = serde_json::to_value(parse_raw(PAPER_VEHICLE_JSON).expect("parses")).expect("json");
    assert_eq!(
        field_values(&tree, "units[*].suspension.torsion_stiffness_n_m_per_rad").expect("reads"),
        vec![123.0, 123.0]
    );
    assert_eq!(
        field_values(&tree, "units[1].mass_kg").expect("reads"),
        vec![450.0]
    );
    let group = field_values(&tree, "units[0].suspension").expect_err("a group");
    assert!(group.to_string().contains("not a number"), "{group}");
    let missing = field_values(&tree, "units[0].massa_kg").expect_err("no such field");
    assert!(
        missing.to_string().contains("has no field `massa_kg`"),
        "{missing}"
    );
    let range = field_values(&tree, "units[5].mass_kg").expect_err("out of range");
    assert!(
        range.to_string().contains("index 5 is out of range"),
        "{range}"
    );
}

// Exact equality is the point here: values given in millimetres must come back as given.
#![allow(clippy::float_cmp)]

use atv_dynamics::{SolveError, StaticSolver};
use atv_vehicle::Vehicle;

use crate::sweep::{SweepCell, json_prefix};
use crate::{AttitudeRecord, SweepColumns, SweepRow, echo_mm};

#[test]
fn a_millimetre_value_with_up_to_nine_decimals_comes_back_as_given() {
    // Both conversions the command uses (mm × 1e-3 for strokes, mm / 1e3 for lengths).
    for tenth in -20_000..=20_000 {
        let mm = f64::from(tenth) / 10.0;
        assert_eq!(echo_mm(mm * 1e-3), mm, "{mm} mm via × 1e-3");
        assert_eq!(echo_mm(mm / 1e3), mm, "{mm} mm via / 1e3");
    }
    for mm in [17.3, -49.7, 511.9, 0.123_456_789, 1023.75] {
        assert_eq!(echo_mm(mm * 1e-3), mm);
    }
}

#[test]
fn an_attitude_record_echoes_its_strokes_and_converts_its_angles() {
    let vehicle = Vehicle::paper();
    let attitude = StaticSolver::new(&vehicle)
        .solve(&[17.3 * 1e-3, -4.1 * 1e-3])
        .expect("solves");
    let record = AttitudeRecord::new(&vehicle, &attitude);
    assert_eq!(record.stroke_changes_mm, [17.3, -4.1]);
    let two = record.two_unit.as_ref().expect("two units");
    assert_eq!(two.front_stroke_change_mm, 17.3);
    assert_eq!(two.eta1_deg, attitude.units[0].pitch.to_degrees());
    assert_eq!(record.units[1].chain.head.pitch_deg, two.eta2_deg);
    // The joint keys are the converted strokes, not the echo.
    assert!((record.joints[0].chain.rear_stroke_change_mm + 4.1).abs() < 1e-12);
}

#[test]
fn a_sweep_row_without_attitude_keeps_its_stroke_and_status_only() {
    let vehicle = Vehicle::paper();
    let columns = SweepColumns::of(&vehicle, true).expect("stands at neutral");
    assert_eq!(
        columns.names.first().map(String::as_str),
        Some("stroke_change_mm")
    );
    assert_eq!(columns.names.last().map(String::as_str), Some("status"));
    let error = StaticSolver::new(&vehicle)
        .solve_common(-0.5)
        .expect_err("beyond the stroke range");
    assert!(matches!(error, SolveError::Stroke(_)));
    let row = SweepRow::unsolved(&columns, -0.5, &error);
    assert_eq!(row.cells.len(), columns.names.len());
    assert!(!row.is_solved());
    let mut line = String::new();
    row.write_json(
        &columns,
        &json_prefix(&[("units[0].mass_kg", 450.0)]),
        &mut line,
    );
    assert_eq!(
        line,
        "{\"units[0].mass_kg\":450,\"stroke_change_mm\":-500,\"status\":\"stroke-out-of-range\"}\n"
    );
    let mut csv = String::new();
    row.write_csv("", &mut csv);
    assert!(csv.starts_with("-500.000000,,"), "{csv}");
    assert!(csv.ends_with(",stroke-out-of-range\n"), "{csv}");
}

#[test]
fn a_named_sweep_row_serialises_as_its_columns() {
    let vehicle = Vehicle::paper();
    let columns = SweepColumns::of(&vehicle, false).expect("stands at neutral");
    let attitude = StaticSolver::new(&vehicle)
        .solve_common(-0.026)
        .expect("solves");
    let row = SweepRow::solved(&columns, -0.026, &attitude);
    assert!(row.is_solved());
    let value = serde_json::to_value(row.named(&columns)).expect("serialises");
    assert_eq!(value["stroke_change_mm"], -26.0);
    assert_eq!(
        value["eta1_deg"].as_f64(),
        Some(attitude.units[0].pitch.to_degrees())
    );
    assert_eq!(
        value["unit1_wheel1_state"],
        attitude.units[0].wheels[0].state.name()
    );
    assert_eq!(value["status"], "ok");
    assert!(matches!(row.cells[0], SweepCell::Number(v) if v == -26.0));
}

#[test]
fn an_obstacle_reach_names_its_size_by_the_kind_and_claims_no_size_when_none_crosses() {
    use atv_planning::obstacle_capability::{
        LimitingEvent, ObstacleKind, Reach, ScheduleChoice, ScheduleReach,
    };
    let slope = ObstacleKind::Slope { length: 2.0 };
    let found = ScheduleReach {
        schedule: ScheduleChoice::Fixed(-0.025),
        reach: Reach::NoneCrosses {
            smallest: 0.1f64.to_radians(),
            event: LimitingEvent::NoStart("cannot stand".to_string()),
        },
        crosses_again: None,
        simulations: 1,
    };
    let record = crate::ObstacleReachRecord::new(&slope, &found);
    let json: serde_json::Value =
        serde_json::from_str(&crate::to_json(&record).expect("JSON")).expect("parses");
    assert!(json["angle_deg"].is_null());
    assert_eq!(json["first_failing_angle_deg"], 0.1);
    assert_eq!(json["outcome"], "none_crosses");
    assert_eq!(json["schedule"], "fixed stroke_change_mm = -25");
    assert_eq!(
        json["limiting_event"],
        "no attitude at the start: cannot stand"
    );
    assert!(json["limiting_position_mm"].is_null());
    let bracketed = ScheduleReach {
        reach: Reach::Bracketed {
            crosses: 0.123,
            fails: 0.124,
            event: LimitingEvent::NoStart("x".to_string()),
        },
        ..found
    };
    let trench = ObstacleKind::Trench { depth: 1.0 };
    let json = serde_json::to_value(crate::ObstacleReachRecord::new(&trench, &bracketed))
        .expect("a value");
    assert_eq!(json["width_mm"], 123.0);
    assert_eq!(json["first_failing_width_mm"], 124.0);
}

use atv_vehicle::{PAPER_VEHICLE_JSON, Vehicle, load};

use super::*;

const FOUR_UNIT_JSON: &str = include_str!("../../../fixtures/vehicles/four-unit.json");

fn paper() -> Vehicle {
    Vehicle::paper()
}

fn problems(csv: &str, vehicle: &Vehicle) -> Vec<String> {
    match Measurements::from_csv(csv, vehicle) {
        Err(MeasurementErrors(list)) => list.iter().map(ToString::to_string).collect(),
        Ok(m) => panic!("expected problems, got {m:?}"),
    }
}

#[test]
fn a_file_is_read_in_si_with_default_and_given_sigmas() {
    let csv = "# measured 2026-12-01\nstroke_change_mm,eta1_deg,eta1_deg_sigma,units[0].sprocket_height_mm\n\
               -19,9.77,0.02,404.65\n10,-5.00,,\n";
    let m = Measurements::from_csv(csv, &paper()).expect("valid");
    assert_eq!(m.conditions.len(), 2);
    assert_eq!(m.len(), 3);
    let first = &m.conditions[0];
    assert_eq!(first.line, 3);
    assert!((first.stroke_changes[0] + 0.019).abs() < 1e-15 && first.stroke_changes.len() == 2);
    assert!((first.measurements[0].value - 9.77f64.to_radians()).abs() < 1e-15);
    assert!((first.measurements[0].sigma - 0.02f64.to_radians()).abs() < 1e-15);
    assert!((first.measurements[1].value - 0.40465).abs() < 1e-15);
    // No sigma column: 1 in the key's unit (1 mm).
    assert!((first.measurements[1].sigma - 1e-3).abs() < 1e-15);
    // A blank cell is "not measured"; a blank sigma is the default.
    assert_eq!(m.conditions[1].measurements.len(), 1);
    assert!((m.conditions[1].measurements[0].sigma - 1f64.to_radians()).abs() < 1e-15);
}

#[test]
fn every_problem_is_reported_with_its_line_and_column() {
    let csv = "stroke_change_mm,eta1_deg,eta3_deg,units[0].wheel_loads_n[9],foo_sigma\n\
               -19,abc,1,2,1\n10,1\n20,,,,\n30,1,1,1,-1\n";
    let found = problems(csv, &paper());
    let expect = [
        "line 1, column 3 (eta3_deg): `eta3_deg` is not a measurable key",
        "line 1, column 4 (units[0].wheel_loads_n[9]): `units[0].wheel_loads_n[9]`: units[0] has 6 road wheels; index 9 is out of range",
        "line 1, column 5 (foo_sigma): the sigma of `foo`, which has no column",
        "line 2, column 2 (eta1_deg): `abc` is not a finite number",
        "line 3: 2 cell(s); the header has 5 columns",
        "line 4: nothing measured in this row",
    ];
    for want in expect {
        assert!(
            found.iter().any(|p| p.starts_with(want)),
            "missing {want:?} in {found:#?}"
        );
    }
    assert_eq!(found.len(), expect.len(), "{found:#?}");
}

#[test]
fn stroke_columns_follow_the_chain() {
    let four = load(FOUR_UNIT_JSON, &[]).expect("four-unit fixture");
    let found = problems("cylinder_stroke_changes_mm[0],eta1_deg\n1,2\n", &four);
    assert!(
        found[0].contains("`eta1_deg` is a two-unit key; this vehicle has 4 units"),
        "{found:?}"
    );
    assert!(
        found[1].contains("missing cylinder_stroke_changes_mm[1]"),
        "{found:?}"
    );
    let csv = "cylinder_stroke_changes_mm[0],cylinder_stroke_changes_mm[1],cylinder_stroke_changes_mm[2],\
               cylinder_stroke_changes_mm[3],cylinder_stroke_changes_mm[4],cylinder_stroke_changes_mm[5],\
               units[2].pitch_deg,joints[2].relative_pitch_deg\n1,2,3,4,5,6,0.5,\n";
    let m = Measurements::from_csv(csv, &four).expect("valid");
    assert!((m.conditions[0].stroke_changes[5] - 0.006).abs() < 1e-15);
    assert_eq!(
        m.conditions[0].measurements[0].key.quantity,
        Quantity::UnitPitch(2)
    );
    let none = problems("eta1_deg\n1\n", &paper());
    assert!(none[0].starts_with("line 1: no stroke column"), "{none:?}");
    let both = problems(
        "stroke_change_mm,front_stroke_change_mm,rear_stroke_change_mm,eta1_deg\n1,2,3,4\n",
        &paper(),
    );
    assert!(both[0].contains("one way only"), "{both:?}");
    assert!(problems("", &paper())[0].contains("the file is empty"));
}

#[test]
fn free_parameters_are_checked() {
    let ok: FreeParameter = "units[*].mass_kg=300:700".parse().expect("valid");
    assert_eq!(ok.bounds, Some((300.0, 700.0)));
    let bad = |text: &str| text.parse::<FreeParameter>().expect_err(text);
    assert!(bad("units[*].mass_kg=700:300").contains("must be below"));
    assert!(bad("units[*].mass_kg=300").contains("bounds are LO:HI"));
    assert!(bad("units[*].mass_kg=a:3").contains("not a finite number"));
    assert!(bad("units[*].mass_kg=-1e308:1e308").contains("a range wider than any number"));
    assert!(bad("units[x].mass_kg").contains("index"));
    let raw = atv_vehicle::parse_raw(PAPER_VEHICLE_JSON).expect("paper");
    let data =
        Measurements::from_csv("stroke_change_mm,eta1_deg\n0,0\n10,-5\n", &paper()).expect("valid");
    let error =
        fit(&raw, &["units[*].massa_kg".parse().expect("syntax")], &data).expect_err("no field");
    assert!(
        error.to_string().starts_with("--free units[*].massa_kg:"),
        "{error}"
    );
    let error = fit(
        &raw,
        &["units[*].mass_kg=500:700".parse().expect("syntax")],
        &data,
    )
    .expect_err("start");
    assert!(error.to_string().contains("outside the bounds"), "{error}");
    let error = fit(
        &raw,
        &[
            "units[*].mass_kg".parse().expect("syntax"),
            "units[0].mass_kg".parse().expect("syntax"),
            "units[1].mass_kg".parse().expect("syntax"),
        ],
        &data,
    )
    .expect_err("too few");
    assert!(
        matches!(
            error,
            FitError::TooFewMeasurements {
                measurements: 2,
                parameters: 3
            }
        ),
        "{error}"
    );
}

#[test]
fn a_stroke_beyond_the_cylinder_is_an_error_at_the_start_naming_the_line() {
    let raw = atv_vehicle::parse_raw(PAPER_VEHICLE_JSON).expect("paper");
    let data =
        Measurements::from_csv("stroke_change_mm,eta1_deg\n0,0\n90,-5\n", &paper()).expect("valid");
    let error =
        fit(&raw, &["units[*].mass_kg".parse().expect("syntax")], &data).expect_err("stroke");
    match &error {
        FitError::Start(PredictError::Solve {
            line: Some(3),
            refused: true,
            ..
        }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn every_quantity_reads_its_attitude_field() {
    let vehicle = paper();
    let a = atv_dynamics::StaticSolver::new(&vehicle)
        .solve_common(-0.019)
        .expect("stands");
    let value = |text: &str| parse_key(text, &vehicle).expect(text).quantity.value(&a);
    assert!((value("eta1_deg") - a.units[0].pitch).abs() < 1e-15);
    assert!((value("units[1].pitch_deg") - a.units[1].pitch).abs() < 1e-15);
    assert!((value("units[0].sprocket_height_mm") - a.units[0].sprocket.y).abs() < 1e-15);
    assert!((value("units[1].wheel_loads_n[4]") - a.units[1].wheels[4].load).abs() < 1e-12);
    assert!((value("coupling_force_z_n") - a.joints[0].loads.force_z).abs() < 1e-12);
    assert!((value("lowest_hitch_height_mm") - a.lowest_hitch_height()).abs() < 1e-15);
}

/// A model that answers only at the start: every other point fails, so the optimiser
/// cannot even take a Jacobian. The fit must end in a typed error with χ² where it
/// stopped, not in a panic or an answer.
struct OnlyAtStart;

impl Model for OnlyAtStart {
    fn observed(&self) -> Vec<Observed> {
        (0..3)
            .map(|i| Observed {
                label: format!("o{i}"),
                line: None,
                value: 1.0,
                sigma: 0.5,
            })
            .collect()
    }
    fn predict(&self, raw: &atv_vehicle::RawVehicle) -> Result<Vec<f64>, PredictError> {
        let tree = serde_json::to_value(raw).map_err(|e| PredictError::Model(e.to_string()))?;
        let mass = atv_vehicle::field_values(&tree, "units[0].mass_kg")
            .map_err(|e| PredictError::Model(e.to_string()))?[0];
        if (mass - 450.0).abs() < 1e-12 {
            Ok(vec![2.0; 3])
        } else {
            Err(PredictError::Model("no answer here".into()))
        }
    }
}

#[test]
fn an_optimiser_that_cannot_go_on_is_a_typed_error_with_its_chi_square() {
    let raw = atv_vehicle::parse_raw(PAPER_VEHICLE_JSON).expect("paper");
    let error = fit(
        &raw,
        &["units[0].mass_kg".parse().expect("syntax")],
        &OnlyAtStart,
    )
    .expect_err("cannot fit");
    match &error {
        FitError::Solver { chi_square, at, .. } => {
            // Three residuals of (2 − 1)/0.5 = 2 each.
            assert!((chi_square - 12.0).abs() < 1e-12, "{chi_square}");
            assert!(at.contains("units[0].mass_kg=450"), "{at}");
        }
        other => panic!("{other:?}"),
    }
    assert!(error.to_string().contains("χ² = 1.2"), "{error}");
}

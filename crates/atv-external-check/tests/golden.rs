//! The facade reproduces the command's JSON byte for byte: each output here is compared
//! with the file in `fixtures/golden/` that `atv-cli`'s `tests/golden.rs` checks the
//! command prints (the command line for each is in that test).

use std::path::PathBuf;

use atv::dynamics::sweep::DesignAxis;
use atv::prelude::*;
use atv_external_check::{attitude_json, design_sweep_jsonl, plan_json};

fn golden(name: &str) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/golden")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|error| panic!("{}: {error}", path.display()))
}

/// The command's conversion of a millimetre flag to metres (mm × 1e-3), so that the
/// solves see the same numbers to the last bit.
fn mm(value: f64) -> f64 {
    value * 1e-3
}

fn three_unit() -> Vehicle {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/vehicles/three-unit.json");
    let text = std::fs::read_to_string(path).expect("fixture");
    load(&text, &[]).expect("valid fixture")
}

#[test]
fn attitude_of_the_paper_vehicle() {
    let text = attitude_json(&Vehicle::paper(), &[mm(-26.0); 2]).expect("solves");
    assert_eq!(text, golden("attitude-paper-m26.json"));
}

#[test]
fn attitude_of_a_three_unit_chain() {
    let strokes = [mm(-10.0), mm(5.5), mm(3.0), mm(-0.1)];
    let text = attitude_json(&three_unit(), &strokes).expect("solves");
    assert_eq!(text, golden("attitude-three-unit.json"));
}

#[test]
fn plan_for_a_400_mm_wall() {
    let request = PlanRequest::default()
        .with_wall_height(0.4)
        .and_then(|request| request.with_sample_step(0.1))
        .expect("a valid request");
    let text = plan_json(&Vehicle::paper(), &request).expect("plans");
    assert_eq!(text, golden("plan-paper-400.json"));
}

#[test]
fn design_sweep_over_stiffness_and_mass() {
    let axes = vec![
        DesignAxis::new(
            "units[*].suspension.torsion_stiffness_n_m_per_rad",
            vec![60.0, 100.0, 140.0, 180.0],
        ),
        DesignAxis::new("units[0].mass_kg", vec![400.0, 500.0, 600.0]),
    ];
    let strokes: Vec<f64> = [-20.0, -10.0, 0.0, 10.0, 20.0].map(mm).to_vec();
    let text = design_sweep_jsonl(&Vehicle::paper(), axes, &strokes, true).expect("sweeps");
    assert_eq!(text, golden("sweep-over-paper.jsonl"));
}

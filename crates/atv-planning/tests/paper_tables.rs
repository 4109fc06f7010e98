//! Table 6 (stiffness sensitivity) and Table 7 (400 mm wall key states) against the
//! paper's printed values in `fixtures/paper/`. Each cell either reproduces (agrees to the
//! printed digits) or is listed here, and in docs/model.md, with its real deviation.

use atv_dynamics::StaticSolver;
use atv_planning::capability::clearances;
use atv_vehicle::{Override, PAPER_VEHICLE_JSON, Vehicle, load};
use serde_json::Value;

const MM: f64 = 1e-3;

fn fixture(name: &str) -> Value {
    let path = format!("{}/../../fixtures/paper/{name}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(&path).expect("fixture exists"))
        .expect("fixture is JSON")
}

fn number(value: &Value, key: &str) -> f64 {
    value[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} in {value}"))
}

/// Agrees with a value printed to two decimals.
fn reproduces(model: f64, paper: f64) -> bool {
    (model - paper).abs() <= 0.005 + 1e-9
}

#[test]
fn table_6_cells() {
    let table = fixture("table6.json");
    let nominal = Vehicle::paper().front().suspension.torsion_stiffness;
    // (scale, stroke) → model η1 (deg), L1 (mm), and whether η1 / L1 reproduce.
    let model: [(f64, f64, f64, f64, bool, bool); 9] = [
        (0.5, 10.0, -5.1166, 1027.472, false, false),
        (1.0, 10.0, -4.9871, 830.110, false, false),
        (1.5, 10.0, -4.9498, 625.552, false, false),
        (0.5, 20.0, -9.7638, 606.587, true, false),
        (1.0, 20.0, -9.7638, 606.587, true, false),
        (1.5, 20.0, -9.8894, 416.807, false, false),
        (0.5, 30.0, -14.7664, 397.017, true, false),
        (1.0, 30.0, -14.7664, 397.017, true, false),
        (1.5, 30.0, -14.7664, 211.344, true, false),
    ];
    let cells = table["cells"].as_array().expect("cells");
    assert_eq!(cells.len(), 9);
    for (cell, (scale, stroke, eta1, contact, eta_ok, contact_ok)) in cells.iter().zip(model) {
        assert!((number(cell, "torsion_stiffness_scale") - scale).abs() < 1e-12);
        assert!((number(cell, "stroke_change_mm") - stroke).abs() < 1e-12);
        let stiffness: Override = format!(
            "units[*].suspension.torsion_stiffness_n_m_per_rad={}",
            scale * nominal
        )
        .parse()
        .expect("override");
        let vehicle = load(PAPER_VEHICLE_JSON, &[stiffness]).expect("valid vehicle");
        let a = StaticSolver::new(&vehicle)
            .solve(stroke * MM, stroke * MM)
            .expect("solves");
        let got_eta = a.front_pitch().to_degrees();
        let got_contact = a.units[0].contact_length / MM;
        assert!(
            (got_eta - eta1).abs() < 5e-5,
            "{scale} kt, {stroke} mm: η1 {got_eta:.5}"
        );
        assert!(
            (got_contact - contact).abs() < 5e-4,
            "{scale} kt, {stroke} mm: L1 {got_contact:.4}"
        );
        assert_eq!(
            reproduces(got_eta, number(cell, "eta1_deg")),
            eta_ok,
            "{scale} kt, {stroke} mm η1"
        );
        assert_eq!(
            reproduces(got_contact, number(cell, "contact_length_front_mm")),
            contact_ok,
            "{scale} kt, {stroke} mm L1"
        );
        // The unloaded-wheel count reproduces in every cell.
        assert_eq!(
            Some(a.units[0].unloaded_wheels as u64),
            cell["unloaded_wheels_front"].as_u64()
        );
    }
}

#[test]
fn table_7_key_states() {
    let table = fixture("table7.json");
    let vehicle = Vehicle::paper();
    let phases = clearances(&vehicle, number(&table, "wall_height_mm") * MM, 0.5 * MM)
        .expect("400 mm is climbable");
    // Model height, η1, η2 per phase and which of them reproduce.
    let model = [
        (403.70, 9.726, -7.903, [false, false, false]),
        (408.01, -10.756, 9.830, [false, true, true]),
        (406.83, -12.752, 11.644, [true, true, false]),
        (401.36, 13.772, -10.411, [false, true, true]),
    ];
    let printed_phases = table["phases"].as_array().expect("phases");
    for ((paper, clearance), (height, eta1, eta2, ok)) in
        printed_phases.iter().zip(&phases).zip(model)
    {
        let phase = number(paper, "phase");
        assert!(
            (clearance.whole_mm_stroke_change / MM - number(paper, "stroke_change_mm")).abs()
                < 1e-9
        );
        let got = [
            clearance.phase.height(&clearance.attitude) / MM,
            clearance.attitude.front_pitch().to_degrees(),
            clearance.attitude.rear_pitch().to_degrees(),
        ];
        for (value, want) in got.iter().zip([height, eta1, eta2]) {
            assert!(
                (value - want).abs() < 0.006,
                "phase {phase}: {value:.4} vs {want}"
            );
        }
        let printed = [
            number(paper, "height_mm"),
            number(paper, "eta1_deg"),
            number(paper, "eta2_deg"),
        ];
        for ((value, printed), ok) in got.iter().zip(printed).zip(ok) {
            assert_eq!(
                reproduces(*value, printed),
                ok,
                "phase {phase}: {value:.4} vs paper {printed}"
            );
        }
    }
}

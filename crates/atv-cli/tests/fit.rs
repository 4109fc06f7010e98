//! `atv fit` end to end: measurements made with `atv attitude` itself (so every key the
//! file uses is checked against the JSON key of the same name), the fit, `--out`, and the
//! bad-input contract for the file and the flags.

use std::path::PathBuf;

use serde_json::Value;

mod common;
use common::{assert_bad_input, atv, stderr, stdout};

const K: &str = "units[*].suspension.torsion_stiffness_n_m_per_rad";

struct Scratch(PathBuf);

impl Scratch {
    fn new(test: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("atv-fit-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("scratch directory");
        Scratch(dir)
    }
    fn file(&self, name: &str, text: &str) -> String {
        let path = self.0.join(name);
        std::fs::write(&path, text).expect("write");
        path.display().to_string()
    }
    fn path(&self, name: &str) -> String {
        self.0.join(name).display().to_string()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn json(args: &[&str]) -> Value {
    let output = atv(args);
    assert!(output.status.success(), "{args:?}: {}", stderr(&output));
    serde_json::from_str(&stdout(&output)).expect("JSON")
}

/// Every key of the measurements file, read from `atv attitude --format json` by the
/// same name (a JSON pointer for the indexed ones).
const KEYS: [(&str, &str); 12] = [
    ("eta1_deg", "/eta1_deg"),
    ("eta2_deg", "/eta2_deg"),
    ("link_angle_deg", "/link_angle_deg"),
    ("coupling_force_z_n", "/coupling_force_z_n"),
    ("pitch_moment_front_n_m", "/pitch_moment_front_n_m"),
    ("lowest_hitch_height_mm", "/lowest_hitch_height_mm"),
    ("units[0].sprocket_height_mm", "/units/0/sprocket_height_mm"),
    ("units[1].idler_height_mm", "/units/1/idler_height_mm"),
    ("units[0].contact_length_mm", "/units/0/contact_length_mm"),
    ("units[1].wheel_loads_n[5]", "/units/1/wheel_loads_n/5"),
    ("units[0].arm_angles_deg[0]", "/units/0/arm_angles_deg/0"),
    (
        "joints[0].pitch_moment_rear_n_m",
        "/joints/0/pitch_moment_rear_n_m",
    ),
];

/// Measurements of the paper vehicle with k_t = 110 at five strokes, every key of
/// [`KEYS`], with sigmas.
fn measured() -> String {
    let mut csv = String::from("stroke_change_mm");
    for (key, _) in KEYS {
        csv.push_str(&format!(",{key},{key}_sigma"));
    }
    csv.push('\n');
    for stroke in ["-30", "-19", "-5", "10", "20"] {
        let set = format!("{K}=110");
        let a = json(&[
            "attitude",
            "--stroke-change-mm",
            stroke,
            "--set",
            &set,
            "--format",
            "json",
        ]);
        csv.push_str(stroke);
        for (key, pointer) in KEYS {
            let value = a
                .pointer(pointer)
                .and_then(Value::as_f64)
                .unwrap_or_else(|| panic!("{key}"));
            let sigma = if key.ends_with("_deg") { 0.01 } else { 0.5 };
            csv.push_str(&format!(",{value},{sigma}"));
        }
        csv.push('\n');
    }
    csv
}

#[test]
fn fit_recovers_the_stiffness_the_measurements_were_made_with_and_writes_the_vehicle() {
    let scratch = Scratch::new("recover");
    let data = scratch.file("measured.csv", &measured());
    let out = scratch.path("calibrated.json");
    let free = format!("{K}=60:250");
    let report = json(&[
        "fit", "--data", &data, "--free", &free, "--out", &out, "--format", "json",
    ]);
    let p = &report["parameters"][0];
    assert_eq!(p["path"], K);
    let value = p["value"].as_f64().expect("value");
    assert!((value - 110.0).abs() < 1e-3, "k_t {value}");
    let interval = p["interval"].as_array().expect("interval");
    assert!(interval[0].as_f64() < Some(110.0) && interval[1].as_f64() > Some(110.0));
    assert!(p["std_error"].as_f64().expect("std error") > 0.0);
    assert_eq!(report["dof"], 59);
    // Exact data: every key means what the attitude JSON key of that name means.
    assert!(
        report["chi_square"].as_f64().expect("chi") < 1e-4,
        "{}",
        report["chi_square"]
    );
    assert!(report["start_chi_square"].as_f64().expect("chi") > 100.0);
    assert_eq!(report["residuals"].as_array().expect("rows").len(), 60);
    assert_eq!(report["residuals"][0]["key"], "eta1_deg");
    assert_eq!(report["residuals"][0]["line"], 2);
    // The calibrated file is a vehicle file: it loads and gives the measured attitude.
    let calibrated = json(&[
        "--vehicle",
        &out,
        "attitude",
        "--stroke-change-mm",
        "-19",
        "--format",
        "json",
    ]);
    let truth = json(&[
        "attitude",
        "--stroke-change-mm",
        "-19",
        "--set",
        &format!("{K}=110"),
        "--format",
        "json",
    ]);
    let eta = |v: &Value| v["eta1_deg"].as_f64().expect("eta1");
    assert!((eta(&calibrated) - eta(&truth)).abs() < 1e-5);

    let table = stdout(&atv(&["fit", "--data", &data, "--free", &free]));
    assert!(
        table.contains("95 % interval") && table.contains("chi-square"),
        "{table}"
    );
    assert!(table.contains(K), "{table}");
}

#[test]
fn fields_the_data_cannot_separate_are_reported_not_identifiable() {
    let scratch = Scratch::new("identify");
    // Angles only: a stiffer bar and a heavier unit in proportion look the same.
    let csv = measured()
        .lines()
        .map(|line| line.split(',').take(5).collect::<Vec<_>>().join(","))
        .collect::<Vec<_>>()
        .join("\n");
    let data = scratch.file("angles.csv", &csv);
    let report = json(&[
        "fit",
        "--data",
        &data,
        "--free",
        &format!("{K}=60:250"),
        "--free",
        "units[*].mass_kg=300:700",
        "--format",
        "json",
    ]);
    assert_eq!(report["all_identifiable"], false);
    for p in report["parameters"].as_array().expect("parameters") {
        assert_eq!(p["identifiable"], false);
        // Left out, not null, with the reason.
        assert!(p.get("std_error").is_none() && p.get("interval").is_none());
        let why = p["not_computed"][0].as_str().expect("a reason");
        assert!(why.contains("do not determine this field"), "{why}");
    }
    let table = stdout(&atv(&[
        "fit",
        "--data",
        &data,
        "--free",
        &format!("{K}=60:250"),
        "--free",
        "units[*].mass_kg=300:700",
    ]));
    assert!(
        table.contains("cannot separate") && table.contains("not identifiable"),
        "{table}"
    );
}

#[test]
fn bad_measurements_and_flags_are_bad_input() {
    let scratch = Scratch::new("bad");
    let free = format!("--free={K}=60:250");
    let missing = scratch.path("missing.csv");
    assert_bad_input(
        &["fit", "--data", &missing, &free],
        &["cannot read measurements file", "missing.csv"],
    );
    let bad = scratch.file("bad.csv", "stroke_change_mm,eta1_deg,eta9_deg\n-19,abc,1\n");
    assert_bad_input(
        &["fit", "--data", &bad, &free],
        &[
            "bad.csv",
            "line 1, column 3 (eta9_deg)",
            "line 2, column 2 (eta1_deg): `abc` is not a finite number",
        ],
    );
    let good = scratch.file("good.csv", "stroke_change_mm,eta1_deg\n-19,9.77\n10,-5\n");
    assert_bad_input(
        &["fit", "--data", &good, "--free", "units[*].massa_kg"],
        &["--free units[*].massa_kg", "massa_kg"],
    );
    assert_bad_input(
        &["fit", "--data", &good, "--free", "units[*].mass_kg=9:1"],
        &["must be below"],
    );
    assert_bad_input(
        &["fit", "--data", &good, "--free", "units[*].mass_kg=500:900"],
        &["outside the bounds"],
    );
    assert_bad_input(
        &[
            "fit",
            "--data",
            &good,
            &free,
            "--free",
            "units[*].mass_kg",
            "--free",
            "units[0].pivot_span_mm",
        ],
        &["2 measurement(s) cannot determine 3 parameter(s)"],
    );
    let far = scratch.file("far.csv", "stroke_change_mm,eta1_deg\n-19,9.77\n80,-5\n");
    assert_bad_input(&["fit", "--data", &far, &free], &["--data", "line 3"]);
    assert_bad_input(&["fit", &free], &["--data"]);
}

#[test]
fn the_readme_fit_example_recovers_its_stiffness() {
    let data = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/measurements/softer-paper.csv"
    );
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_atv"))
        .args([
            "fit",
            "--data",
            data,
            "--free",
            "units[*].suspension.torsion_stiffness_n_m_per_rad=60:250",
            "--format",
            "json",
        ])
        .output()
        .expect("atv runs");
    assert_eq!(output.status.code(), Some(0));
    let out: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON");
    let value = out["parameters"][0]["value"].as_f64().expect("a value");
    let error = out["parameters"][0]["std_error"]
        .as_f64()
        .expect("a std error");
    // The file was made at k_t = 110 N·m/rad, rounded to 0.001° and 0.01 mm.
    assert!((value - 110.0).abs() < 0.05, "{value}");
    assert!((value - 110.0).abs() < 2.0 * error, "{value} ± {error}");
}

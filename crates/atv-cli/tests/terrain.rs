//! `atv terrain`: the shorthand files, `check`, and bad input to both.

// The printed files hold exact values (sums of whole millimetres): compared exactly.
#![allow(clippy::float_cmp)]

mod common;
use common::{assert_bad_input, atv, stderr, stdout};

fn terrain_points(args: &[&str]) -> Vec<[f64; 2]> {
    let output = atv(args);
    assert_eq!(output.status.code(), Some(0), "{args:?}");
    let file: serde_json::Value =
        serde_json::from_str(&stdout(&output)).expect("the terrain file is JSON");
    serde_json::from_value(file["points_mm"].clone()).expect("points_mm is a list of [x, z]")
}

#[test]
fn shorthands_print_terrain_files() {
    assert_eq!(
        terrain_points(&["terrain", "wall", "--height-mm", "400", "--width-mm", "100"]),
        [
            [0.0, 0.0],
            [1000.0, 0.0],
            [1000.0, 400.0],
            [1100.0, 400.0],
            [1100.0, 0.0]
        ]
    );
    assert_eq!(
        terrain_points(&["terrain", "step-down", "--height-mm", "150", "--at-mm", "0"]),
        [[0.0, 0.0], [0.0, -150.0]]
    );
    assert_eq!(
        terrain_points(&[
            "terrain",
            "trench",
            "--width-mm",
            "300",
            "--depth-mm",
            "250",
            "--at-mm",
            "500"
        ]),
        [
            [0.0, 0.0],
            [500.0, 0.0],
            [500.0, -250.0],
            [800.0, -250.0],
            [800.0, 0.0]
        ]
    );
    let stairs = terrain_points(&[
        "terrain",
        "stairs",
        "--rise-mm",
        "170",
        "--run-mm",
        "290",
        "--count",
        "4",
    ]);
    assert_eq!(stairs.len(), 9);
    assert_eq!(stairs[8], [1870.0, 680.0]);
    let slope = terrain_points(&[
        "terrain",
        "slope",
        "--angle-deg",
        "-15",
        "--length-mm",
        "2000",
    ]);
    assert!(
        (slope[2][1] + 517.638_090_205_041_5).abs() < 1e-9,
        "{slope:?}"
    );
    let csv = stdout(&atv(&[
        "terrain",
        "step-up",
        "--height-mm",
        "200",
        "--format",
        "csv",
    ]));
    assert_eq!(csv, "x_mm,z_mm\n0,0\n1000,0\n1000,200\n");
}

#[test]
fn printed_files_pass_check() {
    let dir = std::env::temp_dir().join(format!("atv-terrain-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("stairs.json");
    let text = stdout(&atv(&[
        "terrain",
        "stairs",
        "--rise-mm",
        "170",
        "--run-mm",
        "290",
        "--count",
        "3",
    ]));
    std::fs::write(&path, &text).unwrap();
    let output = atv(&[
        "terrain",
        "check",
        path.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(output.status.code(), Some(0));
    let report: serde_json::Value = serde_json::from_str(&stdout(&output)).unwrap();
    assert_eq!(report["points"], 7);
    assert_eq!(report["vertical_faces"], 3);
    assert_eq!(report["z_range_mm"][1], 510.0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_terrain_input_is_named() {
    assert_bad_input(
        &[
            "terrain",
            "wall",
            "--height-mm",
            "-400",
            "--width-mm",
            "nan",
        ],
        &[
            "--height-mm -400: must be > 0",
            "--width-mm NaN: must be a finite number",
        ],
    );
    assert_bad_input(
        &[
            "terrain",
            "stairs",
            "--rise-mm",
            "170",
            "--run-mm",
            "290",
            "--count",
            "0",
        ],
        &["--count 0: must be between 1 and 1000"],
    );
    assert_bad_input(
        &["terrain", "step-up", "--height-mm", "100", "--at-mm", "-5"],
        &["--at-mm -5"],
    );
    assert_bad_input(
        &[
            "terrain",
            "slope",
            "--angle-deg",
            "95",
            "--length-mm",
            "100",
        ],
        &["--angle-deg 95"],
    );
    let dir = std::env::temp_dir().join(format!("atv-terrain-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    let order = write(
        "order.json",
        r#"{"name": "x", "points_mm": [[0, 0], [2, 0], [1, 0], [3, 1e400]]}"#,
    );
    assert_bad_input(&["terrain", "check", &order], &[&order, "line 1"]);
    let order = write(
        "order2.json",
        r#"{"name": "x", "points_mm": [[0, 0], [2, 0], [1, 0], [1, 0]]}"#,
    );
    assert_bad_input(
        &["terrain", "check", &order],
        &[
            &order,
            "2 problems in the terrain",
            "points_mm[2][0] = 1",
            "points_mm[3] = [1, 0]",
        ],
    );
    let unknown = write(
        "unknown.json",
        r#"{"name": "x", "points": [[0, 0], [2, 0]]}"#,
    );
    assert_bad_input(&["terrain", "check", &unknown], &["unknown field `points`"]);
    let big = write("big.json", &" ".repeat((1 << 20) + 1));
    assert_bad_input(
        &["terrain", "check", &big],
        &["larger than 1048576 bytes, far beyond any terrain file"],
    );
    assert_bad_input(
        &["terrain", "check", "/nonexistent/terrain.json"],
        &["cannot read terrain file /nonexistent/terrain.json"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let output = atv(args);
    assert_eq!(output.status.code(), Some(0), "{args:?}");
    serde_json::from_str(&stdout(&output)).expect("JSON output")
}

const FLAT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../fixtures/terrain/flat.json"
);
const RAISED: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../fixtures/terrain/raised-flat.json"
);
const WALL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../fixtures/terrain/wall-400.json"
);

#[test]
fn attitude_on_level_terrain_is_todays_and_lists_contacts() {
    let today = json_of(&["attitude", "--stroke-change-mm", "-26", "--format", "json"]);
    let mut on = json_of(&[
        "attitude",
        "--stroke-change-mm",
        "-26",
        "--terrain",
        FLAT,
        "--position-mm",
        "1000",
        "--format",
        "json",
    ]);
    let contacts = on["contacts"].as_array().expect("contacts").clone();
    assert_eq!(on["terrain"], "level ground");
    assert_eq!(on["position_mm"], 1000.0);
    // Every key of today's answer, with the same value.
    let extra = on.as_object_mut().expect("object");
    for key in [
        "terrain",
        "position_mm",
        "origin_x_mm",
        "min_clearance_mm",
        "min_clearance_part",
        "contacts",
    ] {
        extra.remove(key);
    }
    assert_eq!(on, today);
    // The contacts: every grounded wheel, its load along the vertical normal.
    let loads: Vec<f64> = today["units"]
        .as_array()
        .expect("units")
        .iter()
        .flat_map(|u| u["wheel_loads_n"].as_array().expect("loads").clone())
        .filter_map(|l| l.as_f64())
        .filter(|l| *l > 0.0)
        .collect();
    let normal: Vec<f64> = contacts
        .iter()
        .map(|c| c["normal_force_n"].as_f64().expect("n"))
        .collect();
    assert_eq!(normal, loads);
    assert!(
        contacts
            .iter()
            .all(|c| c["normal"] == serde_json::json!([0.0, 1.0]))
    );
    assert!(contacts.iter().all(|c| c["tangential_force_n"] == 0.0));
    assert_eq!(contacts[0]["part"], "units[0].wheels[4]");
    // Raised by 250 mm: the same pitch, every height 250 mm up.
    let raised = json_of(&[
        "attitude",
        "--stroke-change-mm",
        "-26",
        "--terrain",
        RAISED,
        "--position-mm",
        "0",
        "--format",
        "json",
    ]);
    let (a, b) = (&today["units"][0], &raised["units"][0]);
    assert!(
        (a["pitch_deg"].as_f64().expect("p") - b["pitch_deg"].as_f64().expect("p")).abs() < 1e-10
    );
    let lift =
        b["sprocket_height_mm"].as_f64().expect("h") - a["sprocket_height_mm"].as_f64().expect("h");
    assert!((lift - 250.0).abs() < 1e-9, "{lift}");
    let table = stdout(&atv(&[
        "attitude",
        "--stroke-change-mm",
        "-26",
        "--terrain",
        RAISED,
        "--position-mm",
        "0",
    ]));
    assert!(
        table.contains("on terrain level ground 250 mm up: track leading edge at x = 0.0 mm"),
        "{table}"
    );
}

#[test]
fn bad_terrain_flags_are_named() {
    assert_bad_input(
        &["attitude", "--stroke-change-mm", "0", "--position-mm", "5"],
        &["--terrain"],
    );
    assert_bad_input(
        &["attitude", "--stroke-change-mm", "0", "--terrain", FLAT],
        &["--position-mm"],
    );
    assert_bad_input(
        &[
            "attitude",
            "--stroke-change-mm",
            "0",
            "--terrain",
            FLAT,
            "--position-mm",
            "inf",
        ],
        &[
            "invalid value 'inf' for '--position-mm <MM>'",
            "must be a number ≥ -10000000",
        ],
    );
    assert_bad_input(
        &[
            "attitude",
            "--stroke-change-mm",
            "0",
            "--terrain",
            "/nonexistent.json",
            "--position-mm",
            "0",
        ],
        &["cannot read terrain file /nonexistent.json"],
    );
    // 1 mm past the wall's face the vehicle stands with its sprocket envelope on the
    // wall's top corner (nose up), not in the face.
    let output = atv(&[
        "attitude",
        "--stroke-change-mm",
        "0",
        "--terrain",
        WALL,
        "--position-mm",
        "1001",
        "--format",
        "json",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_str(&stdout(&output)).expect("json");
    let origin = report["origin_x_mm"].as_f64().expect("origin");
    let sprocket = report["contacts"]
        .as_array()
        .expect("contacts")
        .iter()
        .find(|c| c["part"] == "units[0].sprocket")
        .expect("the sprocket bears");
    assert!((sprocket["point_mm"][0].as_f64().expect("x") + origin - 1000.0).abs() < 1e-9);
    assert!((sprocket["point_mm"][1].as_f64().expect("z") - 400.0).abs() < 1e-9);
    assert!(report["units"][0]["pitch_deg"].as_f64().expect("pitch") > 3.0);
    assert_bad_input(
        &[
            "attitude",
            "--stroke-change-mm",
            "90",
            "--terrain",
            FLAT,
            "--position-mm",
            "0",
        ],
        &["--stroke-change-mm"],
    );
}

#[test]
fn cross_reports_samples_and_the_first_failure() {
    // Flat: crosses; the JSON contract's keys.
    let output = atv(&["cross", "--terrain", FLAT, "--format", "json"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_str(&stdout(&output)).expect("json");
    assert_eq!(report["crosses"], serde_json::json!(true));
    assert!(report["failure"].is_null());
    let samples = report["samples"].as_array().expect("samples");
    assert!(samples.len() > 1000);
    for key in [
        "time_s",
        "position_mm",
        "eta1_deg",
        "min_clearance_mm",
        "required_friction",
        "available_friction",
    ] {
        assert!(samples[0][key].is_number(), "{key}");
    }
    assert!(samples[0]["units"][1]["pitch_deg"].is_number());
    // The 400 mm wall with the strokes at neutral: the front unit climbs it on its
    // sprocket and tracks, slides forward off its back edge, and the link's hitch comes
    // down on that edge (exit 0: a verdict, not an error).
    let output = atv(&["cross", "--terrain", WALL, "--format", "json"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_str(&stdout(&output)).expect("json");
    assert_eq!(report["crosses"], serde_json::json!(false));
    assert_eq!(report["failure"]["position_mm"], serde_json::json!(2605.0));
    assert_eq!(report["failure"]["kind"], serde_json::json!("interference"));
    assert!(
        report["failure"]["reason"]
            .as_str()
            .expect("reason")
            .contains("units[0] rear hitch")
    );
    // CSV: a header and one row per sample.
    let output = atv(&[
        "cross",
        "--terrain",
        FLAT,
        "--format",
        "csv",
        "--distance-mm",
        "100",
    ]);
    let text = stdout(&output);
    assert!(text.starts_with("time_s,position_mm,units[0].pitch_deg,units[1].pitch_deg,"));
    assert_eq!(text.lines().count(), 1 + 21);
    // The histories as one SVG of three charts, written whole.
    let dir = std::env::temp_dir().join(format!("atv-cross-svg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let svg = dir.join("histories.svg");
    let output = atv(&[
        "cross",
        "--terrain",
        FLAT,
        "--distance-mm",
        "100",
        "--svg",
        svg.to_str().expect("utf-8 path"),
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = std::fs::read_to_string(&svg).expect("the svg");
    assert!(text.starts_with("<svg xmlns"));
    assert_eq!(text.matches("<svg ").count(), 4);
    assert!(text.contains("unit 2 pitch") && text.contains("min clearance"));
    // A stroke schedule from a CSV: linear between its rows, held beyond; the strokes of
    // each sample are the schedule's at its time (position / speed).
    let schedule = dir.join("strokes.csv");
    std::fs::create_dir_all(&dir).expect("temp dir");
    std::fs::write(&schedule, "time_s,front_mm,rear_mm\n0,0,0\n0.1,-10,-10\n").expect("csv");
    let output = atv(&[
        "cross",
        "--terrain",
        FLAT,
        "--distance-mm",
        "100",
        "--strokes-csv",
        schedule.to_str().expect("utf-8 path"),
        "--format",
        "json",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_str(&stdout(&output)).expect("json");
    let samples = report["samples"].as_array().expect("samples");
    // 25 mm at 0.5 m/s is 0.05 s: halfway to -10 mm.
    let strokes = &samples[5]["stroke_changes_mm"];
    assert!(
        (strokes[0].as_f64().unwrap() + 5.0).abs() < 1e-9,
        "{strokes}"
    );
    assert!((samples[20]["stroke_changes_mm"][1].as_f64().unwrap() + 10.0).abs() < 1e-9);
    assert!(samples[20]["eta1_deg"].as_f64().unwrap() > samples[0]["eta1_deg"].as_f64().unwrap());
    std::fs::write(&schedule, "time_s,front_mm\n0,0\n").expect("csv");
    assert_bad_input(
        &[
            "cross",
            "--terrain",
            FLAT,
            "--strokes-csv",
            schedule.to_str().unwrap(),
        ],
        &["time_s and 2 stroke column(s)"],
    );
    std::fs::remove_dir_all(&dir).ok();
    // Bad input is named.
    assert_bad_input(
        &["cross", "--terrain", FLAT, "--step-mm", "6"],
        &["--step-mm"],
    );
    assert_bad_input(
        &["cross", "--terrain", FLAT, "--plan"],
        &["--plan needs a wall"],
    );
}

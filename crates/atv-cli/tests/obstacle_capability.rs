//! `atv capability --obstacle KIND`: the JSON contract, bad input, and agreement with
//! `atv cross` on the terrain `atv terrain` writes for the bracketing sizes (whatever the
//! contact model answers). Coarse resolutions keep it short.

mod common;
use common::{assert_bad_input, atv, stdout};

use serde_json::Value;

fn json(args: &[&str]) -> Value {
    let output = atv(args);
    assert_eq!(output.status.code(), Some(0), "{args:?}: {output:?}");
    serde_json::from_str(&stdout(&output)).expect("JSON")
}

/// `atv cross` on `atv terrain <terrain>` written to a temporary file.
fn cross(name: &str, terrain: &[&str], plan: bool) -> Value {
    let file = std::env::temp_dir().join(format!(
        "atv-obstacle-capability-{}-{name}.json",
        std::process::id()
    ));
    let written = atv(terrain);
    assert_eq!(written.status.code(), Some(0), "{terrain:?}");
    std::fs::write(&file, &written.stdout).expect("a temporary terrain file");
    let path = file.to_string_lossy().to_string();
    let mut args = vec!["cross", "--terrain", path.as_str(), "--format", "json"];
    if plan {
        args.push("--plan");
    }
    let out = json(&args);
    let _ = std::fs::remove_file(&file);
    out
}

/// Every key of one search's answer, named by the size's key.
fn assert_reach_keys(reach: &Value, size_key: &str) {
    for key in [
        size_key.to_string(),
        format!("first_failing_{size_key}"),
        format!("crosses_again_{size_key}"),
        "outcome".to_string(),
        "schedule".to_string(),
        "limiting_event".to_string(),
        "limiting_position_mm".to_string(),
        "simulations".to_string(),
    ] {
        assert!(reach.get(&key).is_some(), "no {key} in {reach}");
    }
}

#[test]
fn json_has_the_contract_keys_for_a_step_up() {
    let out = json(&[
        "capability",
        "--obstacle",
        "step-up",
        "--resolution-mm",
        "50",
        "--max-mm",
        "100",
        "--format",
        "json",
    ]);
    assert_eq!(out["obstacle"], "step-up");
    assert_eq!(out["resolution_mm"], 50.0);
    assert_eq!(out["max_mm"], 100.0);
    assert_eq!(out["step_mm"], 5.0);
    for side in ["with_pitch", "without_pitch"] {
        assert_reach_keys(&out[side], "height_mm");
    }
    assert_eq!(
        out["without_pitch"]["schedule"],
        "fixed stroke_change_mm = 0"
    );
    let candidates = out["with_pitch_candidates"].as_array().expect("a list");
    // The plan, neutral and the four other fixed strokes.
    assert_eq!(candidates.len(), 6);
    assert_eq!(candidates[0]["schedule"], "plan");
    // The plan and neutral cross 100 mm, the largest size tried: no fixed stroke can beat
    // them (a tie goes to the earlier), so none is simulated.
    for candidate in &candidates[2..] {
        assert_eq!(candidate["outcome"], "outdone", "{candidate}");
        assert_eq!(candidate["simulations"], 0, "{candidate}");
        assert!(candidate["height_mm"].is_null(), "{candidate}");
    }
    // With pitch adjustment is never below without: neutral is one of its candidates.
    let size = |v: &Value| v["height_mm"].as_f64().unwrap_or(0.0);
    assert!(size(&out["with_pitch"]) >= size(&out["without_pitch"]));
}

#[test]
fn the_answer_agrees_with_atv_cross_at_both_bracketing_sizes() {
    let out = json(&[
        "capability",
        "--obstacle",
        "trench",
        "--depth-mm",
        "1000",
        "--resolution-mm",
        "2",
        "--max-mm",
        "8",
        "--format",
        "json",
    ]);
    assert_reach_keys(&out["without_pitch"], "width_mm");
    let reach = &out["without_pitch"];
    let trench = |width: f64| {
        let width = width.to_string();
        cross(
            &width,
            &[
                "terrain",
                "trench",
                "--width-mm",
                &width,
                "--depth-mm",
                "1000",
            ],
            false,
        )
    };
    if let Some(width) = reach["width_mm"].as_f64() {
        assert_eq!(trench(width)["crosses"], true, "{reach}");
    }
    if let Some(width) = reach["first_failing_width_mm"].as_f64() {
        let crossing = trench(width);
        assert_eq!(crossing["crosses"], false, "{reach}");
        let failure = &crossing["failure"];
        assert_eq!(reach["limiting_position_mm"], failure["position_mm"]);
        let event = reach["limiting_event"].as_str().expect("an event");
        let reason = failure["reason"].as_str().expect("a reason");
        assert!(event.ends_with(reason), "{event} / {reason}");
    }
}

#[test]
fn bad_obstacle_input_exits_2_naming_the_flag() {
    assert_bad_input(&["capability", "--obstacle", "moat"], &["--obstacle"]);
    assert_bad_input(
        &["capability", "--every-schedule"],
        &["--every-schedule", "--obstacle"],
    );
    assert_bad_input(
        &["capability", "--obstacle", "trench", "--width-mm", "300"],
        &["--width-mm", "trench"],
    );
    assert_bad_input(
        &["capability", "--obstacle", "step-up", "--max-deg", "20"],
        &["--max-deg"],
    );
    assert_bad_input(
        &["capability", "--obstacle", "slope", "--max-mm", "20"],
        &["--max-mm"],
    );
    assert_bad_input(
        &["capability", "--obstacle", "stairs", "--count", "0"],
        &["--count"],
    );
    assert_bad_input(
        &["capability", "--obstacle", "wall", "--resolution-mm", "0.5"],
        &["--resolution-mm"],
    );
    assert_bad_input(
        &[
            "capability",
            "--obstacle",
            "wall",
            "--max-mm",
            "5",
            "--resolution-mm",
            "10",
        ],
        &["--max-mm", "--resolution-mm"],
    );
    assert_bad_input(
        &["capability", "--depth-mm", "500"],
        &["--depth-mm", "--obstacle"],
    );
    assert_bad_input(
        &["capability", "--format", "csv"],
        &["--format csv", "--obstacle"],
    );
    assert_bad_input(
        &[
            "capability",
            "--obstacle",
            "wall",
            "--wall-height-mm",
            "400",
        ],
        &["--obstacle", "--wall-height-mm"],
    );
}

#[test]
fn plan_replay_svg_is_written_and_the_plan_output_is_unchanged() {
    let file = std::env::temp_dir().join(format!("atv-replay-{}.svg", std::process::id()));
    let path = file.to_string_lossy().to_string();
    let with = atv(&["plan", "--wall-height-mm", "400", "--replay-svg", &path]);
    let without = atv(&["plan", "--wall-height-mm", "400"]);
    assert_eq!(with.status.code(), without.status.code());
    assert_eq!(with.stdout, without.stdout);
    let svg = std::fs::read_to_string(&file).expect("the chart");
    let _ = std::fs::remove_file(&file);
    assert!(
        svg.starts_with("<svg") || svg.starts_with("<?xml"),
        "{}",
        &svg[..80.min(svg.len())]
    );
    assert!(svg.contains("front unit pitch"));
    assert!(svg.contains("replayed on the wall"));
    assert_bad_input(
        &[
            "plan",
            "--wall-height-mm",
            "400",
            "--replay-svg",
            "/nonexistent-dir/x.svg",
        ],
        &["--replay-svg"],
    );
}

#[test]
fn plan_proves_the_plan_or_exits_2_naming_the_instant() {
    // The paper's 400 mm wall: the plan crosses its replay, and the table says so.
    let text = stdout(&atv(&["plan", "--wall-height-mm", "400"]));
    assert!(
        text.contains("proved: the vehicle crosses the wall under this plan"),
        "{text}"
    );
    assert!(
        text.contains("phase 2 ends at stroke changes +26, +26 mm"),
        "{text}"
    );
    // A 450 mm wall's plan passes every key-state check, but the rear unit's track cannot
    // pull itself up the wall's face: exit 2, naming the instant and why.
    assert_bad_input(
        &["plan", "--wall-height-mm", "450"],
        &[
            "does not cross in its replay",
            "position 2970 mm",
            "not enough traction",
            "units[1].track_span_front",
        ],
    );
    // --no-replay prints the plan unproved, as before the proof.
    let skipped = atv(&["plan", "--wall-height-mm", "450", "--no-replay"]);
    assert_eq!(
        skipped.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&skipped.stderr)
    );
    let skipped = String::from_utf8_lossy(&skipped.stdout).to_string();
    assert!(skipped.contains("every check passes") && !skipped.contains("proved"));
}

//! Every command on random vehicles, as a new user would try them: vehicle files made by
//! scaling every numeric field of the paper vehicle by a random factor in 0.7–1.3. Of
//! those `atv vehicle check` accepts, every command either answers (no NaN, no inf, no
//! null standing for a number) or refuses with bad input (exit 2): never an internal
//! failure (exit 1), never a panic. (`atv-dynamics/tests/design_space.rs` does the same
//! for 1,000 vehicles × 8 strokes at the solver; this one covers the commands above it.)

use atv_cli::{Failure, run_to_string};
use serde_json::Value;

/// Accepted vehicles to run every command on.
const ACCEPTED: usize = 150;

/// SplitMix64 (as in atv-dynamics/tests/design_space.rs).
struct Random(u64);

impl Random {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn scale(value: &mut Value, random: &mut Random) {
    match value {
        Value::Object(fields) => {
            for (name, field) in fields.iter_mut() {
                if name != "road_wheels_per_side" {
                    scale(field, random);
                }
            }
        }
        Value::Array(items) => items.iter_mut().for_each(|item| scale(item, random)),
        Value::Number(number) => {
            let scaled = number.as_f64().unwrap_or(0.0) * random.uniform(0.7, 1.3);
            if let Some(scaled) = serde_json::Number::from_f64(scaled) {
                *number = scaled;
            }
        }
        _ => {}
    }
}

/// Runs `atv ARGS`; the output on success, `None` for bad input; panics (fails the
/// test) on an internal failure.
fn answer(args: &[&str]) -> Option<String> {
    let mut full = vec!["atv"];
    full.extend(args);
    match run_to_string(&full) {
        Ok(out) => Some(out),
        Err(Failure::BadInput(_)) => None,
        Err(other) => panic!("{args:?}: internal failure: {other}"),
    }
}

#[test]
fn every_command_answers_or_refuses_on_random_accepted_vehicles() {
    let paper: Value =
        serde_json::from_str(atv_vehicle::PAPER_VEHICLE_JSON).expect("the paper vehicle");
    let folder = std::env::temp_dir().join(format!("atv-design-space-{}", std::process::id()));
    std::fs::create_dir_all(&folder).expect("a temporary folder");
    let mut random = Random(11);
    let (mut candidates, mut accepted, mut refusals, mut answers) = (0, 0, 0, 0);
    while accepted < ACCEPTED {
        candidates += 1;
        assert!(candidates < 100 * ACCEPTED, "too few accepted");
        let mut value = paper.clone();
        scale(&mut value, &mut random);
        let path = folder.join(format!("{candidates}.json"));
        std::fs::write(&path, value.to_string()).expect("written");
        let file = path.to_str().expect("a UTF-8 path");
        if answer(&["vehicle", "check", file]).is_none() {
            continue;
        }
        accepted += 1;
        let stroke = format!("{:.3}", random.uniform(-40.0, 40.0));
        let commands: [&[&str]; 9] = [
            &[
                "attitude",
                "--stroke-change-mm",
                &stroke,
                "--format",
                "json",
            ],
            &["drive", "--format", "json"],
            &["drive", "--stroke-change-mm", &stroke, "--format", "json"],
            &[
                "pressure",
                "--stroke-change-mm",
                &stroke,
                "--format",
                "json",
            ],
            &["capability", "--format", "json", "--step-mm", "2"],
            &[
                "plan",
                "--wall-height-mm",
                "300",
                "--sample-s",
                "0.1",
                "--format",
                "json",
            ],
            &["mechanism", "--format", "json"],
            &["sweep", "--step-mm", "10", "--compact", "--format", "jsonl"],
            &["vehicle", "--format", "json"],
        ];
        for command in commands {
            let mut args = command.to_vec();
            args.extend(["--vehicle", file]);
            // Every tenth plan is proved by its replay (the crossing simulation, seconds
            // per vehicle in a debug build); the others skip the proof.
            if command[0] == "plan" && accepted % 10 != 0 {
                args.push("--no-replay");
            }
            let Some(out) = answer(&args) else {
                refusals += 1;
                continue;
            };
            answers += 1;
            for bad in ["NaN", "inf"] {
                assert!(!out.contains(bad), "{args:?}: {bad} in {out}");
            }
            // The vehicle echo's absent limits and a plan's checks without a limit are
            // nulls that mean "no limit"; nowhere else is a null allowed.
            if !matches!(command[0], "vehicle" | "plan") {
                assert!(!out.contains("null"), "{args:?}: null in {out}");
            }
        }
        let _ = std::fs::remove_file(&path);
    }
    let _ = std::fs::remove_dir_all(&folder);
    println!(
        "{candidates} candidates, {accepted} accepted: {answers} answers, {refusals} refusals"
    );
    // Refusals are what a user can act on (a wall too high, a stroke at which the vehicle
    // cannot stand); most questions get answers.
    assert!(
        answers * 10 >= (answers + refusals) * 7,
        "{answers} answers, {refusals} refusals"
    );
}

//! The design space, tried as a new user would: vehicle files made by scaling every numeric
//! field of the paper vehicle (and of the three-unit fixture) by a random factor in
//! 0.7–1.3. Of those the field checks accept, the ones that also pass
//! [`check_design`] (what `atv vehicle check` adds: standing on the wheels at mid-stroke)
//! must give an answer at every stroke of their range: an attitude that is physical (no
//! NaN, nothing below the ground), or one of the two typed refusals a user can act on —
//! the vehicle cannot stand on its wheels there ([`SolveError::CannotStand`]) or would
//! rest with a rigid part in the ground ([`SolveError::BelowGround`]). A
//! [`SolveError::NoEquilibrium`] (the solver's own failure, exit 1 in the CLI) is never
//! one: the test asserts there are none, not merely that the errors are typed.

use atv_dynamics::{SolveError, StaticSolver, check_design};
use atv_kinematics::mechanism::common_stroke_change_range;
use atv_vehicle::{PAPER_VEHICLE_JSON, Vehicle, load};
use serde_json::Value;

const THREE_UNIT_JSON: &str = include_str!("../../../fixtures/vehicles/three-unit.json");

/// Accepted vehicles the test needs.
const ACCEPTED: usize = 1000;
/// Random stroke settings per accepted vehicle, besides the two ends of the common range.
const SETTINGS: usize = 6;

/// SplitMix64: a reproducible stream without a dependency.
struct Random(u64);

impl Random {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [low, high).
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        let unit = (self.next() >> 11) as f64 / (1u64 << 53) as f64;
        low + (high - low) * unit
    }
}

/// Every number scaled by its own factor, except the wheel count (an integer).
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

#[derive(Debug, Default)]
struct Tally {
    candidates: usize,
    refused_by_fields: usize,
    refused_by_design: usize,
    accepted: usize,
    solves: usize,
    attitudes: usize,
    cannot_stand: usize,
    below_ground: usize,
    no_equilibrium: Vec<String>,
}

/// The answer at one setting, checked.
fn check_setting(vehicle: &Vehicle, changes: &[f64], tally: &mut Tally, label: &str) {
    tally.solves += 1;
    match StaticSolver::new(vehicle).solve(changes) {
        Ok(attitude) => {
            tally.attitudes += 1;
            for (i, unit) in attitude.units.iter().enumerate() {
                assert!(unit.pitch.is_finite(), "{label}: unit {i} pitch");
                for wheel in &unit.wheels {
                    assert!(
                        wheel.load.is_finite() && wheel.load >= -1e-9,
                        "{label}: unit {i} wheel load {}",
                        wheel.load
                    );
                }
            }
            if let Some((point, height)) = attitude.lowest_rigid_point() {
                assert!(height >= -1e-9, "{label}: {point} at {height} m");
            }
        }
        Err(SolveError::CannotStand { pitch_limit, .. }) => {
            assert!(pitch_limit.is_finite(), "{label}");
            tally.cannot_stand += 1;
        }
        Err(SolveError::BelowGround { height, .. }) => {
            assert!(height.is_finite() && height < 0.0, "{label}");
            tally.below_ground += 1;
        }
        Err(error) => tally.no_equilibrium.push(format!("{label}: {error}")),
    }
}

#[test]
fn every_accepted_vehicle_answers_at_every_stroke() {
    let bases: Vec<Value> = [PAPER_VEHICLE_JSON, THREE_UNIT_JSON]
        .iter()
        .map(|json| serde_json::from_str(json).expect("a fixture"))
        .collect();
    let mut random = Random(7);
    let mut tally = Tally::default();
    while tally.accepted < ACCEPTED {
        tally.candidates += 1;
        assert!(
            tally.candidates < 40 * ACCEPTED,
            "too few accepted: {tally:?}"
        );
        // One in five from the three-unit chain.
        let mut value = bases[usize::from(tally.candidates % 5 == 0)].clone();
        scale(&mut value, &mut random);
        let Ok(vehicle) = load(&value.to_string(), &[]) else {
            tally.refused_by_fields += 1;
            continue;
        };
        if check_design(&vehicle).is_err() {
            tally.refused_by_design += 1;
            continue;
        }
        tally.accepted += 1;
        let (low, high) = common_stroke_change_range(vehicle.joints());
        let n = vehicle.cylinder_count();
        let candidate = tally.candidates;
        let label = |setting: &[f64]| {
            format!(
                "candidate {candidate} at {:?} mm",
                setting.iter().map(|c| c * 1e3).collect::<Vec<_>>()
            )
        };
        let mut settings = vec![vec![low; n], vec![high; n]];
        settings.extend((0..SETTINGS).map(|_| (0..n).map(|_| random.uniform(low, high)).collect()));
        for setting in settings {
            let label = label(&setting);
            let failures = tally.no_equilibrium.len();
            check_setting(&vehicle, &setting, &mut tally, &label);
            if tally.no_equilibrium.len() > failures
                && let Ok(folder) = std::env::var("ATV_DUMP_FAILURES")
            {
                let path = format!("{folder}/candidate-{candidate}.json");
                std::fs::write(&path, value.to_string()).expect("dump folder writable");
            }
        }
    }
    println!("{tally:#?}");
    assert!(
        tally.no_equilibrium.is_empty(),
        "{} of {} solves failed: {:#?}",
        tally.no_equilibrium.len(),
        tally.solves,
        tally.no_equilibrium
    );
    // Most answers are attitudes: the refusals are the edges of odd designs.
    assert!(
        tally.attitudes * 10 >= tally.solves * 7,
        "only {} attitudes in {} solves",
        tally.attitudes,
        tally.solves
    );
}

//! Plan the paper vehicle's crossing of a 400 mm wall and save it as JSON — the same
//! document, key for key and byte for byte, as `atv plan --wall-height-mm 400
//! --sample-s 0.05 --format json` (units in every key name), e.g. for a controller or a
//! plot.
//!
//! `cargo run --release -p atv --example plan_wall -- plan.json`

use atv::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "plan.json".to_string());
    let vehicle = Vehicle::paper();
    let request = PlanRequest::default()
        .with_wall_height(0.400)?
        .with_sample_step(0.05)?;
    let plan = plan_wall_crossing(&vehicle, &request)?;
    // The record converts once to file units (mm, degrees) and names every key so.
    let record = PlanRecord::new(&vehicle, &plan);
    std::fs::write(&out, to_json(&record)?)?;
    println!(
        "{out}: {} phases, {:.3} s, strokes {:?} mm, {}",
        record.phases.len(),
        record.total_duration_s,
        record
            .phases
            .iter()
            .map(|phase| phase.stroke_change_mm)
            .collect::<Vec<_>>(),
        if record.feasible {
            "every check passes"
        } else {
            "a check fails or is unchecked"
        }
    );
    Ok(())
}

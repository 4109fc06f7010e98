//! Plan the paper vehicle's crossing of a 400 mm wall and save the key states as JSON
//! (units in the key names), e.g. for a controller or a plot.
//!
//! `cargo run --release -p atv --example plan_wall -- plan.json`

use atv::prelude::*;
use serde_json::json;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "plan.json".to_string());
    let vehicle = Vehicle::paper();
    let plan = plan_wall_crossing(&vehicle, &PlanRequest::paper(0.400))?;
    let phases: Vec<_> = plan
        .phases
        .iter()
        .map(|phase| {
            json!({
                "number": phase.number,
                "name": phase.name,
                "start_s": phase.start,
                "end_s": phase.end,
                "stroke_changes_mm": phase.stroke_changes.iter().map(|c| c * 1e3).collect::<Vec<_>>(),
                "eta1_deg": phase.attitude.units[0].pitch.to_degrees(),
                "eta2_deg": phase.attitude.units[1].pitch.to_degrees(),
            })
        })
        .collect();
    let checks: Vec<_> = plan
        .checks
        .iter()
        .map(|check| json!({ "name": check.name, "status": check.status.to_string() }))
        .collect();
    let document = json!({
        "wall_height_mm": 400.0,
        "total_time_s": plan.total_duration(),
        "feasible": plan.feasible(),
        "phases": phases,
        "checks": checks,
    });
    std::fs::write(&out, serde_json::to_string_pretty(&document)?)?;
    println!(
        "{out}: {} phases, {:.3} s, {}",
        plan.phases.len(),
        plan.total_duration(),
        if plan.feasible() {
            "every check passes"
        } else {
            "a check fails or is unchecked"
        }
    );
    Ok(())
}

//! A wall replayed under its plan at 1 mm steps, timed: a profiling aid
//! (`perf record target/release/examples/wall_replay`); the benchmark is `benches/crossing.rs`.
//! Arguments: runs (3), wall height in mm (400), a vehicle file (the paper's). Environment:
//! `STEP_MM` (1), `TERRAIN` (a terrain file crossed at neutral strokes instead of the wall),
//! `DUMP` (a file to write every sample to).

use atv_planning::{
    CrossRequest, PlanRequest, Schedule, plan_wall_crossing, replay_wall_plan, simulate_crossing,
};
use atv_vehicle::Vehicle;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let runs: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(3);
    let height_mm: f64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(400.0);
    let vehicle = match args.get(3) {
        Some(path) => {
            let text = std::fs::read_to_string(path).expect("the vehicle file");
            atv_vehicle::load(&text, &[]).expect("a valid vehicle")
        }
        None => Vehicle::paper(),
    };
    let plan = plan_wall_crossing(&vehicle, &PlanRequest::paper(height_mm * 1e-3)).expect("a plan");
    let step_mm: f64 = std::env::var("STEP_MM")
        .ok()
        .and_then(|a| a.parse().ok())
        .unwrap_or(1.0);
    let request = CrossRequest {
        step: step_mm * 1e-3,
        ..CrossRequest::default()
    };
    let terrain = std::env::var("TERRAIN").ok().map(|path| {
        let text = std::fs::read_to_string(path).expect("the terrain file");
        atv_terrain::load(&text).expect("a valid terrain")
    });
    let neutral = Schedule::Fixed(vec![0.0; vehicle.cylinder_count()]);
    for _ in 0..runs {
        let started = std::time::Instant::now();
        let crossing = match &terrain {
            Some(terrain) => {
                simulate_crossing(&vehicle, terrain, &neutral, &request).map_err(|e| e.to_string())
            }
            None => replay_wall_plan(&vehicle, &plan, &request).map_err(|e| e.to_string()),
        }
        .expect("a crossing");
        // DUMP=FILE: every sample's position, unit pitches, clearance, required friction,
        // origin and contact count, to compare two builds' answers.
        if let Some(path) = std::env::var_os("DUMP") {
            use std::io::Write;
            let mut out = std::fs::File::create(path).expect("the dump file");
            for c in &crossing.samples {
                let a = &c.attitude;
                let pitches: Vec<String> = a
                    .attitude
                    .units
                    .iter()
                    .map(|u| format!("{:.12e}", u.pitch))
                    .collect();
                writeln!(
                    out,
                    "{:.12e} {} {:.12e} {:.12e} {:.12e} {}",
                    c.position,
                    pitches.join(" "),
                    a.clearance.distance,
                    c.required_friction,
                    a.origin_x,
                    a.contacts.len()
                )
                .expect("the dump written");
            }
        }
        println!(
            "{} samples, crosses {}, {:.1} ms, failure {:?}",
            crossing.samples.len(),
            crossing.crosses(),
            started.elapsed().as_secs_f64() * 1e3,
            crossing.failure
        );
    }
}

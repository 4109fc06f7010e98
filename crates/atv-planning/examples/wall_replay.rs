//! A wall replayed under its plan at 1 mm steps, timed: a profiling aid
//! (`perf record target/release/examples/wall_replay`); the benchmark is `benches/crossing.rs`.
//! Arguments: runs (3), wall height in mm (400), a vehicle file (the paper's).

use atv_planning::{CrossRequest, PlanRequest, plan_wall_crossing, replay_wall_plan};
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
    for _ in 0..runs {
        let started = std::time::Instant::now();
        let crossing = replay_wall_plan(&vehicle, &plan, &request).expect("a replay");
        println!(
            "{} samples, crosses {}, {:.1} ms, failure {:?}",
            crossing.samples.len(),
            crossing.crosses(),
            started.elapsed().as_secs_f64() * 1e3,
            crossing.failure
        );
    }
}

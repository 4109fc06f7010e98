//! What can go wrong, as typed errors a program can match on: a vehicle file with
//! physical problems, a stroke outside a cylinder's range, a vehicle that cannot stand at
//! a stroke, a wall too high to climb.
//!
//! `cargo run --release -p atv --example match_errors`

use atv::prelude::*;

fn main() {
    // 1. A file with two problems: every one is listed with its field path.
    let broken = PAPER_VEHICLE_JSON
        .replace("\"mass_kg\": 450.0", "\"mass_kg\": -450.0")
        .replace("\"arm_length_mm\": 130.5", "\"arm_length_mm\": 0.0");
    match load(&broken, &[]) {
        Err(VehicleError::Invalid(errors)) => {
            for problem in errors.problems() {
                println!("vehicle file: {problem}");
            }
        }
        other => println!("unexpected: {other:?}"),
    }

    let vehicle = Vehicle::paper();
    let solver = StaticSolver::new(&vehicle);

    // 2. A stroke outside the cylinder's range.
    match solver.solve_common(-0.060) {
        Err(SolveError::Stroke(error)) => println!("stroke: {error}"),
        other => println!("unexpected: {other:?}"),
    }

    // 3. A soft-sprung vehicle fully retracted: it cannot stand on its road wheels.
    let soft: Override = "units[*].suspension.torsion_stiffness_n_m_per_rad=61.5"
        .parse()
        .expect("a valid override");
    let soft = load(PAPER_VEHICLE_JSON, &[soft]).expect("a valid vehicle");
    match StaticSolver::new(&soft).solve_common(-0.050) {
        Err(SolveError::CannotStand {
            unit, pitch_limit, ..
        }) => println!(
            "cannot stand: units[{unit}] would pitch past {:.2}°",
            pitch_limit.to_degrees()
        ),
        other => println!("unexpected: {other:?}"),
    }

    // 4. A wall higher than any crossing phase can clear.
    match plan_wall_crossing(&vehicle, &PlanRequest::paper(0.700)) {
        Err(PlanError::Capability(CapabilityError::NotClimbable { best_height, .. })) => {
            println!("700 mm wall: best reach {:.2} mm", best_height * 1e3);
        }
        other => println!("unexpected: {:?}", other.map(|plan| plan.total_duration())),
    }
}

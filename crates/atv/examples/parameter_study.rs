//! A parameter study: how the rear unit's mass changes the pitch attitude at a 10 mm
//! retraction and the highest climbable wall. Prints CSV (units in the column names).
//!
//! `cargo run --release -p atv --example parameter_study`

use atv::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("rear_mass_kg,eta1_deg,eta2_deg,wall_height_mm,limiting_phase");
    for rear_mass in [350.0, 400.0, 450.0, 500.0, 550.0, 600.0] {
        // Edit the paper's file in code, then validate it like a file.
        let mut raw = RawVehicle::paper();
        raw.units[1].mass_kg = rear_mass;
        let vehicle = raw.validate()?;
        // Every cylinder retracted 10 mm (the paper vehicle's range is ±50 mm).
        let attitude = match StaticSolver::new(&vehicle).solve_common(-0.010) {
            Ok(attitude) => attitude,
            // A design that tips until a unit's arms pass the vertical has no attitude.
            Err(error @ SolveError::CannotStand { .. }) => {
                eprintln!("{rear_mass} kg: {error}");
                continue;
            }
            Err(other) => return Err(other.into()),
        };
        let reach = capability(&vehicle, 0.001)?;
        println!(
            "{rear_mass},{:.4},{:.4},{:.2},{}",
            attitude.units[0].pitch.to_degrees(),
            attitude.units[1].pitch.to_degrees(),
            reach.wall_height() * 1e3,
            reach.limiting().phase
        );
    }
    Ok(())
}

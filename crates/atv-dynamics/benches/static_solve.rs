//! `cargo bench -p atv-dynamics`: how long a static solve and a stroke sweep take.
//!
//! A plain harness (no criterion, to keep `cargo clippy --all-targets` lean on two
//! cores): each case runs in batches sized to ~20 ms, 30 batches after a warm-up, and
//! prints the median and the spread (min–max) per iteration.

use std::hint::black_box;
use std::time::{Duration, Instant};

use atv_contact::PressureModel;
use atv_dynamics::{DriveCondition, DriveMode, StaticSolver, solve_drive, sweep_strokes};
use atv_vehicle::Vehicle;

const MM: f64 = 1e-3;

fn measure(name: &str, mut run: impl FnMut()) {
    // Size a batch to about 20 ms.
    let mut batch = 1usize;
    loop {
        let start = Instant::now();
        for _ in 0..batch {
            run();
        }
        if start.elapsed() > Duration::from_millis(20) || batch > 1 << 24 {
            break;
        }
        batch *= 2;
    }
    let mut samples: Vec<f64> = (0..30)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..batch {
                run();
            }
            start.elapsed().as_secs_f64() / batch as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    let show = |seconds: f64| {
        if seconds < 1e-3 {
            format!("{:.2} µs", seconds * 1e6)
        } else {
            format!("{:.2} ms", seconds * 1e3)
        }
    };
    println!(
        "{name:<44} median {:>10}   (min {}, max {}; {batch} per sample)",
        show(samples[samples.len() / 2]),
        show(samples[0]),
        show(samples[samples.len() - 1])
    );
}

fn main() {
    let vehicle = Vehicle::paper();
    let solver = StaticSolver::new(&vehicle);
    println!(
        "static attitude, paper vehicle, {} threads",
        rayon::current_num_threads()
    );
    for (label, change) in [
        ("level (0 mm)", 0.0),
        ("mid pitch-up (-26 mm, two stops)", -26.0),
        ("full pitch-down (+50 mm, two stops)", 50.0),
    ] {
        let d = change * MM;
        measure(&format!("cold solve, {label}"), || {
            black_box(solver.solve(black_box(d), black_box(d)).ok());
        });
        let hint = solver
            .solve(d + 0.01 * MM, d + 0.01 * MM)
            .map(|a| a.hint())
            .ok();
        measure(&format!("warm solve, {label}"), || {
            black_box(
                solver
                    .solve_from(black_box(d), black_box(d), hint.as_ref())
                    .ok(),
            );
        });
    }
    let points: Vec<(f64, f64)> = (0..=10_000)
        .map(|i| (-50.0 + 0.01 * i as f64) * MM)
        .map(|d| (d, d))
        .collect();
    measure("10,001-point sweep, rayon", || {
        black_box(sweep_strokes(&vehicle, black_box(&points)));
    });
    let active = DriveMode::Active {
        front_stroke_change: -0.006,
        rear_stroke_change: -0.006,
    };
    let condition = DriveCondition {
        speed: 3.0,
        acceleration: 1.0,
        pressure: PressureModel::Quadratic,
    };
    measure("drive solve, active, a = 1 m/s² (quadratic)", || {
        black_box(solve_drive(&vehicle, active, black_box(condition)).ok());
    });
    measure("drive solve, compliant, a = 1 m/s²", || {
        black_box(solve_drive(&vehicle, DriveMode::Compliant, black_box(condition)).ok());
    });
    measure(
        "10,001-point sweep, sweep_strokes_serial (results kept)",
        || {
            black_box(atv_dynamics::sweep::sweep_strokes_serial(
                &vehicle,
                black_box(&points),
            ));
        },
    );
    measure("10,001-point sweep, serial warm starts", || {
        let mut hint = None;
        for &(front, rear) in &points {
            let result = solver.solve_from(front, rear, hint.as_ref());
            hint = result.as_ref().ok().map(|a| a.hint());
            black_box(result.ok());
        }
    });
}

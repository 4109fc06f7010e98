//! `cargo bench -p atv-dynamics`: a static solve of the paper's two-unit vehicle (level,
//! mid pitch-up, full pitch-down; cold and warm) and of the four-unit fixture (mid
//! pitch-up, level, mid pitch-down; cold and warm), the 10,001-point stroke sweep (rayon
//! and serial), a drive solve (active and compliant) and a static solve on a terrain,
//! with criterion. Figures are
//! recorded in docs/performance.md.

// criterion's macros generate undocumented public functions.
#![allow(missing_docs)]

use std::hint::black_box;
use std::time::Duration;

use atv_contact::PressureModel;
use atv_dynamics::sweep::sweep_strokes_serial;
use atv_dynamics::{
    DriveCondition, DriveMode, StaticSolver, solve_drive, solve_on_terrain, sweep_strokes,
};
use atv_vehicle::{Vehicle, load};
use criterion::{Criterion, criterion_group, criterion_main};

const MM: f64 = 1e-3;

const FOUR_UNIT_JSON: &str = include_str!("../../../fixtures/vehicles/four-unit.json");
const RAISED_JSON: &str = include_str!("../../../fixtures/terrain/raised-flat.json");
const TRENCH_JSON: &str = include_str!("../../../fixtures/terrain/trench-300.json");

/// Cold and warm static solves of `vehicle` with every cylinder at each common stroke
/// change (mm), in the benchmark group `name`.
fn static_group(c: &mut Criterion, name: &str, vehicle: &Vehicle, strokes: &[(&str, f64)]) {
    let solver = StaticSolver::new(vehicle);
    let cylinders = vehicle.cylinder_count();
    let mut group = c.benchmark_group(name);
    for &(label, change) in strokes {
        let changes = vec![change * MM; cylinders];
        // A failed solve would time the fallbacks instead: make sure there is an attitude.
        if let Err(error) = solver.solve(&changes) {
            panic!("{name}, {label}: {error}");
        }
        group.bench_function(format!("cold, {label}"), |b| {
            b.iter(|| solver.solve(black_box(&changes)).ok())
        });
        // Warm: from the solution 0.01 mm towards neutral, as a sweep would start it.
        let d = change * MM;
        let near = d - d.signum() * 0.01 * MM;
        let hint = match solver.solve_common(near) {
            Ok(attitude) => Some(attitude.hint()),
            Err(error) => panic!("{name}, {label}, warm start: {error}"),
        };
        group.bench_function(format!("warm, {label}"), |b| {
            b.iter(|| solver.solve_from(black_box(&changes), hint.as_ref()).ok())
        });
    }
    group.finish();
}

fn static_solves(c: &mut Criterion) {
    static_group(
        c,
        "static solve",
        &Vehicle::paper(),
        &[
            ("level 0 mm", 0.0),
            ("pitch-up -26 mm", -26.0),
            ("pitch-down +50 mm", 50.0),
        ],
    );
    let four = load(FOUR_UNIT_JSON, &[]).expect("the four-unit fixture is valid");
    static_group(
        c,
        "static solve, four units",
        &four,
        &[
            ("pitch-up -26 mm", -26.0),
            ("level 0 mm", 0.0),
            ("pitch-down +26 mm", 26.0),
        ],
    );
}

fn sweeps(c: &mut Criterion) {
    let vehicle = Vehicle::paper();
    let points: Vec<[f64; 2]> = (0..=10_000)
        .map(|i| (-50.0 + 0.01 * i as f64) * MM)
        .map(|d| [d, d])
        .collect();
    let mut group = c.benchmark_group("10,001-point sweep");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(4));
    group.bench_function("rayon", |b| {
        b.iter(|| sweep_strokes(&vehicle, black_box(&points)))
    });
    group.bench_function("serial", |b| {
        b.iter(|| sweep_strokes_serial(&vehicle, black_box(&points)))
    });
    group.finish();
}

fn drive(c: &mut Criterion) {
    let vehicle = Vehicle::paper();
    let condition = DriveCondition {
        speed: 3.0,
        acceleration: 1.0,
        pressure: PressureModel::Quadratic,
    };
    let active = DriveMode::active_common(&vehicle, -6.0 * MM);
    let mut group = c.benchmark_group("drive solve");
    group.bench_function("active, a = 1 m/s2", |b| {
        // The mode holds a Vec now: cloning its two strokes is noise beside the solve.
        b.iter(|| solve_drive(&vehicle, active.clone(), black_box(condition)).ok())
    });
    group.bench_function("compliant, a = 1 m/s2", |b| {
        b.iter(|| solve_drive(&vehicle, DriveMode::Compliant, black_box(condition)).ok())
    });
    group.finish();
}

/// The static attitude on a terrain at a position (`solve_on_terrain`): on level ground
/// 250 mm up (one solve, the level fast path per wheel), and with a trench passing under a
/// gap of the lower run (the wheels near its edges take the bisected contact level).
fn terrain(c: &mut Criterion) {
    let vehicle = Vehicle::paper();
    let raised = atv_terrain::load(RAISED_JSON).expect("the raised fixture loads");
    let trench = atv_terrain::load(TRENCH_JSON).expect("the trench fixture loads");
    let mut group = c.benchmark_group("terrain solve");
    for (label, ground, position, change) in [
        ("raised level, -26 mm", &raised, 0.5, -26.0),
        ("trench under the chain, 0 mm", &trench, 3.0, 0.0),
    ] {
        let changes = [change * MM; 2];
        if let Err(error) = solve_on_terrain(&vehicle, ground, &changes, position) {
            panic!("terrain solve, {label}: {error}");
        }
        group.bench_function(label, |b| {
            b.iter(|| solve_on_terrain(&vehicle, ground, black_box(&changes), position).ok())
        });
    }
    group.finish();
}

criterion_group!(benches, static_solves, sweeps, drive, terrain);
criterion_main!(benches);

//! `cargo bench -p atv-calibration`: a fit of three parameters (torsion stiffness and
//! static arm angle of every unit, the rear unit's mass) to twenty measurements (η1 and
//! the rear track load at ten strokes) made from a vehicle with those three altered.
//! Figures are recorded in docs/performance.md.

// criterion's macros generate undocumented public functions.
#![allow(missing_docs)]

use std::fmt::Write as _;
use std::hint::black_box;

use atv_calibration::{FreeParameter, Measurements, fit};
use atv_dynamics::StaticSolver;
use atv_vehicle::{Override, PAPER_VEHICLE_JSON, Vehicle, apply_overrides, parse_raw};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench_fit(c: &mut Criterion) {
    let raw = parse_raw(PAPER_VEHICLE_JSON).expect("paper vehicle");
    let truth: Vec<Override> = [
        "units[*].suspension.torsion_stiffness_n_m_per_rad=110",
        "units[*].suspension.static_arm_angle_deg=35",
        "units[1].mass_kg=480",
    ]
    .iter()
    .map(|s| s.parse().expect("override"))
    .collect();
    let altered =
        Vehicle::try_from(&apply_overrides(&raw, &truth).expect("overrides")).expect("valid");
    let solver = StaticSolver::new(&altered);
    let mut csv = String::from(
        "stroke_change_mm,eta1_deg,eta1_deg_sigma,units[1].track_load_n,units[1].track_load_n_sigma\n",
    );
    for stroke_mm in [-40.0, -30.0, -22.0, -15.0, -8.0, -3.0, 4.0, 9.0, 14.0, 18.0] {
        let a = solver
            .solve_common(stroke_mm * 1e-3)
            .expect("the altered vehicle stands");
        let _ = writeln!(
            csv,
            "{stroke_mm},{},0.01,{},2",
            a.units[0].pitch.to_degrees(),
            a.units[1].track_load
        );
    }
    let vehicle = Vehicle::try_from(&raw).expect("valid");
    let data = Measurements::from_csv(&csv, &vehicle).expect("measurements");
    assert_eq!(data.len(), 20);
    let free: Vec<FreeParameter> = [
        "units[*].suspension.torsion_stiffness_n_m_per_rad=60:250",
        "units[*].suspension.static_arm_angle_deg=20:45",
        "units[1].mass_kg=300:700",
    ]
    .iter()
    .map(|s| s.parse().expect("free"))
    .collect();
    let result = fit(&raw, &free, &data).expect("the fit converges");
    for (p, want) in result.parameters.iter().zip([110.0, 35.0, 480.0]) {
        assert!(
            (p.value - want).abs() < 1e-3 * want,
            "{}: {}",
            p.path,
            p.value
        );
    }
    c.bench_function("fit, 3 parameters, 20 measurements", |b| {
        b.iter(|| fit(black_box(&raw), &free, &data).ok())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench_fit
}
criterion_main!(benches);

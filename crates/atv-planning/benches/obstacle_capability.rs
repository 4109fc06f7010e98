//! How long one obstacle capability takes (`atv capability --obstacle`): the whole
//! capability (with and without pitch adjustment, every default) for each kind, and one
//! search (the neutral schedule, the coarse scan and bisection to 1 mm) on a step up and a
//! trench; and the N-unit chains' slowest capabilities (the three-unit trench, the
//! four-unit wall and step up: the same 2 s promise for a longer chain).

// criterion_group! defines undocumented functions.
#![allow(missing_docs)]

use std::hint::black_box;

use atv_planning::obstacle_capability::{
    ObstacleKind, ScheduleChoice, SearchRequest, obstacle_capability, search,
};
use atv_vehicle::Vehicle;
use criterion::{Criterion, criterion_group, criterion_main};

fn capabilities(c: &mut Criterion) {
    let vehicle = Vehicle::paper();
    let mut group = c.benchmark_group("obstacle capability");
    group.sample_size(10);
    for (name, kind) in [
        ("step up", ObstacleKind::StepUp),
        ("step down", ObstacleKind::StepDown),
        ("wall 100 mm wide", ObstacleKind::Wall { width: 0.1 }),
        ("trench 1000 mm deep", ObstacleKind::Trench { depth: 1.0 }),
        (
            "stairs 4 x 290 mm",
            ObstacleKind::Stairs {
                run: 0.29,
                count: 4,
            },
        ),
        ("slope 2000 mm long", ObstacleKind::Slope { length: 2.0 }),
    ] {
        let request = SearchRequest::for_kind(&kind);
        group.bench_function(format!("{name}, with and without pitch"), |b| {
            b.iter(|| obstacle_capability(&vehicle, &kind, black_box(&request)).ok())
        });
        if !matches!(kind, ObstacleKind::StepUp | ObstacleKind::Trench { .. }) {
            continue;
        }
        group.bench_function(format!("{name}, neutral search to 1 mm"), |b| {
            b.iter(|| {
                search(
                    &vehicle,
                    &kind,
                    ScheduleChoice::Fixed(0.0),
                    black_box(&request),
                )
                .ok()
            })
        });
    }
    group.finish();
}

fn chains(c: &mut Criterion) {
    let fixture = |json: &str| atv_vehicle::load(json, &[]).expect("a fixture vehicle");
    let three = fixture(include_str!("../../../fixtures/vehicles/three-unit.json"));
    let four = fixture(include_str!("../../../fixtures/vehicles/four-unit.json"));
    let mut group = c.benchmark_group("obstacle capability, N units");
    group.sample_size(10);
    for (name, vehicle, kind) in [
        (
            "three units, trench 1000 mm deep",
            &three,
            ObstacleKind::Trench { depth: 1.0 },
        ),
        (
            "four units, wall 100 mm wide",
            &four,
            ObstacleKind::Wall { width: 0.1 },
        ),
        ("four units, step up", &four, ObstacleKind::StepUp),
    ] {
        let request = SearchRequest::for_kind(&kind);
        group.bench_function(format!("{name}, with and without pitch"), |b| {
            b.iter(|| obstacle_capability(vehicle, &kind, black_box(&request)).ok())
        });
    }
    group.finish();
}

criterion_group!(benches, capabilities, chains);
criterion_main!(benches);

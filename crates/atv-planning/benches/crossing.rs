//! How long a simulated crossing takes (`atv cross`), at 1 mm steps: flat ground (every
//! step the static solver's answer), the stairs fixture at neutral (the compliant track
//! model over every edge), and the paper's 400 mm wall under its plan (issue 15's
//! target: ≤ 50 ms; the replay crosses, 5,039 steps), with and without the freeing of its
//! samples in the timing.

// criterion_group! defines undocumented functions.
#![allow(missing_docs)]

use std::hint::black_box;

use atv_planning::{CrossRequest, Schedule, simulate_crossing};
use atv_vehicle::Vehicle;
use criterion::{Criterion, criterion_group, criterion_main};

fn terrain(name: &str) -> atv_terrain::Profile {
    let path = format!(
        "{}/../../fixtures/terrain/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).expect("the fixture");
    atv_terrain::load(&text).expect("a valid terrain")
}

fn crossings(c: &mut Criterion) {
    let vehicle = Vehicle::paper();
    let neutral = Schedule::Fixed(vec![0.0, 0.0]);
    let request = CrossRequest {
        step: 0.001,
        ..CrossRequest::default()
    };
    let mut group = c.benchmark_group("crossing");
    group.sample_size(10);
    for name in ["flat", "stairs"] {
        let ground = terrain(name);
        group.bench_function(format!("{name} at 1 mm steps"), |b| {
            b.iter(|| simulate_crossing(&vehicle, &ground, black_box(&neutral), &request).ok())
        });
    }
    let plan = atv_planning::plan_wall_crossing(&vehicle, &atv_planning::PlanRequest::paper(0.4))
        .expect("the paper's plan");
    group.bench_function("400 mm wall under its plan at 1 mm steps", |b| {
        b.iter(|| atv_planning::replay_wall_plan(&vehicle, black_box(&plan), &request).ok())
    });
    // The same replay with its 5,039 samples freed outside the timing: what the crossing
    // itself takes (the drop, ~11 heap blocks a sample freed on the calling thread, is
    // ~4 ms of the one above).
    group.bench_function(
        "400 mm wall under its plan at 1 mm steps, samples freed untimed",
        |b| {
            b.iter_with_large_drop(|| {
                atv_planning::replay_wall_plan(&vehicle, black_box(&plan), &request).ok()
            })
        },
    );
    group.finish();
}

criterion_group!(benches, crossings);
criterion_main!(benches);

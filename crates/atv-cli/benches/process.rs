//! `cargo bench -p atv-cli`: whole `atv` processes, start to exit, as a user runs them
//! (output to a pipe that is thrown away), with criterion. Figures are recorded in
//! docs/performance.md.

// criterion's macros generate undocumented public functions.
#![allow(missing_docs)]

use std::process::{Command, Stdio};
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};

fn run(args: &[&str]) {
    let status = Command::new(env!("CARGO_BIN_EXE_atv"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("atv runs");
    assert!(status.success(), "atv {args:?} failed");
}

fn processes(c: &mut Criterion) {
    let mut group = c.benchmark_group("atv process");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(3));
    let commands: [&[&str]; 9] = [
        &["mechanism", "--format", "json"],
        &["attitude", "--stroke-change-mm", "-26", "--format", "json"],
        &["sweep", "--step-mm", "0.01"],
        &["capability", "--wall-height-mm", "400", "--format", "json"],
        &[
            "drive",
            "--relative-pitch-deg",
            "3",
            "--accel-from",
            "-5",
            "--accel-to",
            "5",
            "--accel-step",
            "0.05",
            "--format",
            "csv",
        ],
        &["plan", "--wall-height-mm", "400", "--format", "json"],
        &[
            "plan",
            "--wall-height-mm",
            "400",
            "--fastest",
            "--format",
            "json",
        ],
        &[
            "plan",
            "--wall-height-mm",
            "400",
            "--total-time-s",
            "6",
            "--format",
            "json",
        ],
        &["report"],
    ];
    for args in commands {
        group.bench_function(args.join(" "), |b| b.iter(|| run(args)));
    }
    group.finish();
}

criterion_group!(benches, processes);
criterion_main!(benches);

//! `cargo bench -p atv-cli`: whole `atv` processes, start to exit, as a user runs them
//! (output to a pipe). Median and min–max of 20 runs after one warm-up.

use std::process::{Command, Stdio};
use std::time::Instant;

fn measure(args: &[&str]) {
    let run = || {
        let start = Instant::now();
        let status = Command::new(env!("CARGO_BIN_EXE_atv"))
            .args(args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .expect("atv runs");
        assert!(status.success(), "atv {args:?} failed");
        start.elapsed().as_secs_f64()
    };
    run();
    let mut samples: Vec<f64> = (0..20).map(|_| run()).collect();
    samples.sort_by(f64::total_cmp);
    println!(
        "atv {:<52} median {:>7.1} ms   (min {:.1}, max {:.1})",
        args.join(" "),
        samples[10] * 1e3,
        samples[0] * 1e3,
        samples[19] * 1e3
    );
}

fn main() {
    measure(&["mechanism", "--format", "json"]);
    measure(&["attitude", "--stroke-change-mm", "-26", "--format", "json"]);
    measure(&["sweep", "--step-mm", "0.01"]);
    measure(&["capability", "--wall-height-mm", "400", "--format", "json"]);
    measure(&[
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
    ]);
    measure(&["plan", "--wall-height-mm", "400", "--format", "json"]);
    measure(&["report"]);
}

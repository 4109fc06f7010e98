//! Project chores, run as `cargo xtask <task>` (alias in `.cargo/config.toml`).
//!
//! A thin dispatcher: each task runs cargo or writes generated files; none of them holds
//! model code. Tasks:
//!
//! - `tables`: regenerate `docs/reproduction.md` (paper against model, from
//!   `fixtures/paper/`) and refresh the insta snapshots of `atv-report`;
//! - `figures`: write the paper's curves as SVG to `docs/figures/`;
//! - `ci`: the checks `.ci/run` makes on a clean clone (fmt, clippy, tests with
//!   `INSTA_UPDATE=no`, then `python/ci.sh`: the Python package installed in a fresh venv
//!   and its pytest suite), for running locally before a commit.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};
use atv_vehicle::Vehicle;

const USAGE: &str = "usage: cargo xtask <task>

tasks:
  tables    regenerate docs/reproduction.md and the atv-report snapshots
  figures   write the paper's figures as SVG to docs/figures/
  ci        run the checks CI runs: fmt, clippy, tests (INSTA_UPDATE=no), python/ci.sh";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn cargo(args: &[&str], env: &[(&str, &str)], remove: &[&str]) -> Result<()> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    eprintln!("$ cargo {}", args.join(" "));
    let mut command = Command::new(&cargo);
    command.args(args).current_dir(root());
    for (key, value) in env {
        command.env(key, value);
    }
    for key in remove {
        command.env_remove(key);
    }
    let status = command
        .status()
        .with_context(|| format!("cannot run {cargo}"))?;
    if !status.success() {
        bail!("cargo {} failed ({status})", args.join(" "));
    }
    Ok(())
}

/// Writes `text` to `path` through a temporary file, so a failure leaves the old file.
fn write(path: &Path, text: &str) -> Result<()> {
    let temporary = path.with_extension("tmp");
    std::fs::write(&temporary, text)
        .with_context(|| format!("cannot write {}", temporary.display()))?;
    std::fs::rename(&temporary, path)
        .with_context(|| format!("cannot replace {}", path.display()))?;
    Ok(())
}

fn tables() -> Result<()> {
    let rows = atv_report::paper_comparison(&Vehicle::paper())?;
    let path = root().join("docs/reproduction.md");
    let raw = atv_vehicle::parse_raw(atv_vehicle::PAPER_VEHICLE_JSON)?;
    let calibrations = atv_report::calibration::paper_calibration(&raw)?;
    write(
        &path,
        &atv_report::markdown_calibrated(&rows, &calibrations),
    )?;
    let (reproduced, close, off) = atv_report::rows::tally(&rows);
    eprintln!(
        "wrote {}: {reproduced} reproduced, {close} close, {off} not reproduced",
        path.display()
    );
    // Accept the snapshots the current model renders (review them with git diff).
    cargo(
        &["test", "-p", "atv-report", "--test", "reproduction"],
        &[("INSTA_UPDATE", "always"), ("INSTA_FORCE_PASS", "1")],
        &["CI"],
    )
}

fn figures() -> Result<()> {
    let directory = root().join("docs/figures");
    std::fs::create_dir_all(&directory)
        .with_context(|| format!("cannot create {}", directory.display()))?;
    let figures = atv_report::figures::vehicle_figures(&Vehicle::paper())?;
    // Draw all before writing any, so a drawing failure leaves the old set whole.
    let mut drawn = figures
        .iter()
        .map(|figure| atv_report::figures::svg(figure).map(|svg| (figure.name.clone(), svg)))
        .collect::<Result<Vec<_>, _>>()?;
    // The paper's Figure 28: the 400 mm wall plan's key states, the vehicle drawn.
    let paper = Vehicle::paper();
    let plan = atv_planning::plan_wall_crossing(&paper, &atv_planning::PlanRequest::paper(0.4))?;
    drawn.push((
        "fig28-key-states-400mm".to_string(),
        atv_report::drawing::key_states(&paper, &plan)?,
    ));
    // The paper's Figure 32, the model curve: the plan replayed by the crossing
    // simulation, the front unit's pitch against travel (up to a failure, if one).
    let replay =
        atv_planning::replay_wall_plan(&paper, &plan, &atv_planning::CrossRequest::default())?;
    drawn.push((
        "fig32-replay-pitch-400mm".to_string(),
        atv_report::figures::plan_replay_pitch(&plan, &replay, "400 mm wall, the plan replayed")?,
    ));
    for (name, svg) in &drawn {
        write(&directory.join(format!("{name}.svg")), svg)?;
    }
    eprintln!("wrote {} figures to {}", drawn.len(), directory.display());
    Ok(())
}

fn ci() -> Result<()> {
    let frozen = [("INSTA_UPDATE", "no"), ("CI", "true")];
    cargo(&["fmt", "--all", "--check"], &frozen, &[])?;
    cargo(
        &[
            "clippy",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ],
        &frozen,
        &[],
    )?;
    cargo(&["test", "--workspace"], &frozen, &[])?;
    eprintln!("$ bash python/ci.sh");
    let status = Command::new("bash")
        .arg("python/ci.sh")
        .current_dir(root())
        .status()
        .context("cannot run bash python/ci.sh")?;
    if !status.success() {
        bail!("python/ci.sh failed ({status})");
    }
    Ok(())
}

fn main() -> Result<()> {
    let task = std::env::args().nth(1);
    match task.as_deref() {
        Some("tables") => tables(),
        Some("figures") => figures(),
        Some("ci") => ci(),
        Some("-h" | "--help") | None => {
            println!("{USAGE}");
            Ok(())
        }
        Some(other) => bail!("unknown task `{other}`\n\n{USAGE}"),
    }
}

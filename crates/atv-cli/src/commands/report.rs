//! `atv report`: the main job — one screen on what the vehicle can do, and with `--out` the
//! tables (Markdown and CSV) and figures (SVG); for the paper's vehicle, the comparison
//! with every printed number of the paper.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::anyhow;
use atv_kinematics::mechanism::mechanism_range;
use atv_planning::capability::{CapabilityError, capability};
use atv_planning::plan::{CheckKind, Plan, PlanError, PlanRequest, Status, plan_wall_crossing};
use atv_vehicle::Vehicle;
use clap::Args;

use crate::failure::{Failure, bad_input, internal};
use crate::files::write_atomically;
use crate::render::{Table, csv, fixed};
use crate::source::VehicleSource;

const MM: f64 = 1e3;
/// The wall the summary plans for, m (the paper's case).
const WALL: f64 = 0.4;

/// `atv report [--out DIR]`.
#[derive(Debug, Args)]
#[command(after_help = "\
Prints: the pitch mechanism's reach and capacity (of joint 1 for a chain of more than two
units), the climbable wall against the level first-unit sprocket height, and the plan for a
400 mm wall if the vehicle can climb it (each crossing phase's stroke change, on the joint
that drives it; for more than two units the driving joints are listed). For the paper's
vehicle (no --vehicle, no --set) it adds how many of the paper's printed numbers the model
reproduces.

With --out DIR (created if missing) it also writes: summary.md; mechanism.csv,
capability.csv, plan-phases.csv, plan-trajectory.csv; figures/*.svg (the paper's
Figures 7, 11-18, 20-27, 29-30 for this vehicle); and for the paper's vehicle
reproduction.md and reproduction.csv. Everything is computed before the first file is
written, and each file is written whole (through a temporary name), so a failure leaves
no half-written file.")]
pub struct ReportArgs {
    /// Directory for the tables and figures.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

struct Report {
    summary: String,
    files: Vec<(String, String)>,
}

fn plan_summary(vehicle: &Vehicle, plan: &Result<Plan, PlanError>) -> String {
    match plan {
        Ok(plan) => {
            // The crossing phases (every phase but the recovery), each on its driving joint.
            let crossing: Vec<_> = plan
                .phases
                .iter()
                .filter(|p| p.governing.is_some())
                .collect();
            let strokes: Vec<String> = crossing
                .iter()
                .map(|p| format!("{:+.0}", p.stroke_change * MM))
                .collect();
            let joints = if vehicle.unit_count() == 2 {
                String::new()
            } else {
                format!(
                    " (joints {})",
                    crossing
                        .iter()
                        .filter_map(|p| p.governing.map(|g| (g.joint + 1).to_string()))
                        .collect::<Vec<_>>()
                        .join(" / ")
                )
            };
            let durations: Vec<String> = plan
                .phases
                .iter()
                .map(|p| format!("{:.3}", p.duration()))
                .collect();
            let ratio = plan
                .check(CheckKind::PitchMoment)
                .map_or(f64::NAN, |c| c.value);
            format!(
                "400 mm wall: strokes {} mm{joints}, phases {} s ({:.3} s in all), peak moment {:.0} % of capacity, {}",
                strokes.join(" / "),
                durations.join(" / "),
                plan.total_duration(),
                100.0 * ratio,
                match plan.status() {
                    Status::Pass => "every check passes",
                    Status::Fail => "SOME CHECKS FAIL",
                    _ => "no check fails, some unchecked (no limit given)",
                }
            )
        }
        Err(error) => format!("400 mm wall: no plan: {error}"),
    }
}

fn build(vehicle: &Vehicle, with_files: bool) -> Result<Report, Failure> {
    // The paper's one joint; for longer chains, the first joint's.
    let range = mechanism_range(&vehicle.joints()[0]);
    let two_units = vehicle.unit_count() == 2;
    let reach = capability(vehicle, 0.5 / MM).map_err(|error| match error {
        CapabilityError::NowhereStands { .. } => bad_input(error),
        other => internal(other),
    })?;
    let plan = plan_wall_crossing(vehicle, &PlanRequest::paper(WALL));
    let is_paper = *vehicle == Vehicle::paper();
    let comparison = if is_paper {
        Some(atv_report::paper_comparison(vehicle).map_err(internal)?)
    } else {
        None
    };

    let mut summary = format!("atv report: {}\n\n", vehicle.name());
    let mechanism_name = if two_units {
        "pitch mechanism".to_string()
    } else {
        format!("pitch mechanism of joint 1 (of {})", vehicle.joints().len())
    };
    let _ = writeln!(
        summary,
        "{mechanism_name}: relative pitch {:.3}° (retracted) / {:.3}° (extended); capacity pitch-up {:.2}–{:.2} N·m, pitch-down {:.2}–{:.2} N·m",
        range.relative_pitch_full_retraction.to_degrees(),
        range.relative_pitch_full_extension.to_degrees(),
        range.pitch_up.min.moment,
        range.pitch_up.max.moment,
        range.pitch_down.min.moment,
        range.pitch_down.max.moment
    );
    let limiting = reach.limiting();
    let _ = writeln!(
        summary,
        "climbable wall: {:.2} mm by pitching vs {:.2} mm standing level ({:+.1} %), limited by phase {} ({} {})",
        reach.wall_height() * MM,
        reach.level_sprocket_height * MM,
        100.0 * reach.improvement(),
        limiting.phase.number(),
        limiting.phase.governing_point(),
        limiting.phase.symbol()
    );
    let _ = writeln!(summary, "{}", plan_summary(vehicle, &plan));
    if let Some(rows) = &comparison {
        let (reproduced, close, off) = atv_report::rows::tally(rows);
        let _ = writeln!(
            summary,
            "paper comparison: {} printed numbers and claims: {reproduced} reproduced, {close} close, {off} not reproduced (docs/reproduction.md)",
            rows.len()
        );
    }

    let mut files = Vec::new();
    if with_files {
        let mut mechanism = Table::new(["quantity", "value"]);
        let mechanism_rows = [
            (
                "relative_pitch_full_retraction_deg",
                range.relative_pitch_full_retraction.to_degrees(),
            ),
            (
                "relative_pitch_full_extension_deg",
                range.relative_pitch_full_extension.to_degrees(),
            ),
            ("pitch_up_capacity_min_n_m", range.pitch_up.min.moment),
            ("pitch_up_capacity_max_n_m", range.pitch_up.max.moment),
            ("pitch_down_capacity_min_n_m", range.pitch_down.min.moment),
            ("pitch_down_capacity_max_n_m", range.pitch_down.max.moment),
        ];
        for (name, value) in mechanism_rows {
            mechanism.row([name.to_string(), fixed(value, 3)]);
        }
        files.push((
            "mechanism.csv".to_string(),
            csv(
                &["quantity", "value"],
                mechanism_rows
                    .iter()
                    .map(|(n, v)| vec![n.to_string(), fixed(*v, 6)]),
            ),
        ));
        let capability_rows: Vec<Vec<String>> = reach
            .phases
            .iter()
            .map(|p| {
                vec![
                    p.phase.number().to_string(),
                    p.phase.governing_point().to_string(),
                    fixed(p.best_height * MM, 4),
                    fixed(p.best_stroke_change * MM, 4),
                ]
            })
            .collect();
        files.push((
            "capability.csv".to_string(),
            csv(
                &[
                    "phase",
                    "governing_point",
                    "best_height_mm",
                    "best_stroke_change_mm",
                ],
                capability_rows.clone(),
            ),
        ));
        let mut md = format!(
            "# atv report: {}\n\n```\n{summary}```\n\n## Pitch mechanism\n\n",
            vehicle.name()
        );
        md.push_str(&markdown(&mechanism));
        md.push_str("\n## Obstacle capability\n\n");
        let mut cap = Table::new([
            "phase",
            "governing point",
            "best height mm",
            "at stroke change mm",
        ]);
        for row in &capability_rows {
            cap.row(row.iter().cloned());
        }
        md.push_str(&markdown(&cap));
        if let Ok(plan) = &plan {
            md.push_str("\n## 400 mm wall plan\n\n");
            let (table, phases, trajectory) = plan_files(vehicle, plan);
            md.push_str(&markdown(&table));
            files.push(("plan-phases.csv".to_string(), phases.csv()));
            files.push(("plan-trajectory.csv".to_string(), trajectory.csv()));
            files.push((
                "figures/plan-key-states.svg".to_string(),
                atv_report::drawing::key_states(vehicle, plan).map_err(internal)?,
            ));
        }
        if let Some(rows) = &comparison {
            files.push(("reproduction.md".to_string(), atv_report::markdown(rows)));
            files.push(("reproduction.csv".to_string(), atv_report::csv(rows)));
        }
        // The figures are the paper's (front and rear unit, Figures 7–30): drawn for a
        // two-unit vehicle; a longer chain's data are in the tables and `atv sweep`.
        let figures = if vehicle.unit_count() == 2 {
            atv_report::figures::vehicle_figures(vehicle).map_err(internal)?
        } else {
            md.push_str(
                "\nThe paper's figures are drawn for two-unit vehicles; for this chain use \
                 `atv sweep` and `atv drive` for the curves.\n",
            );
            Vec::new()
        };
        files.push(("summary.md".to_string(), md));
        for figure in figures {
            let svg = atv_report::figures::svg(&figure).map_err(internal)?;
            files.push((format!("figures/{}.svg", figure.name), svg));
        }
    }
    Ok(Report { summary, files })
}

/// A header and rows, for a Markdown table and a CSV file with the same columns.
struct Rows {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Rows {
    fn csv(&self) -> String {
        let header: Vec<&str> = self.header.iter().map(String::as_str).collect();
        csv(&header, self.rows.iter().cloned())
    }
}

/// The plan's phases (table columns with spaces, CSV columns as identifiers) and its
/// trajectory. A two-unit vehicle gets today's columns; a longer chain also the driving
/// joint of each phase, and every cylinder's stroke and rate in the trajectory.
fn plan_files(vehicle: &Vehicle, plan: &Plan) -> (Table, Rows, Rows) {
    let two_units = vehicle.unit_count() == 2;
    let mut table_header = vec!["phase", "what", "stroke change mm", "start s", "end s"];
    let mut csv_header = vec!["phase", "name", "stroke_change_mm", "start_s", "end_s"];
    if !two_units {
        table_header.insert(2, "joint");
        csv_header.insert(2, "joint");
    }
    let mut table = Table::new(table_header);
    let mut phase_rows = Vec::new();
    for p in &plan.phases {
        let mut row = vec![
            p.number.to_string(),
            p.name.clone(),
            fixed(p.stroke_change * MM, 0),
            fixed(p.start, 3),
            fixed(p.end, 3),
        ];
        if !two_units {
            row.insert(
                2,
                p.governing
                    .map_or_else(String::new, |g| (g.joint + 1).to_string()),
            );
        }
        table.row(row.iter().cloned());
        phase_rows.push(row);
    }
    let phases = Rows {
        header: csv_header.iter().map(|h| h.to_string()).collect(),
        rows: phase_rows,
    };
    let trajectory = if two_units {
        Rows {
            header: [
                "t_s",
                "stroke_change_mm",
                "stroke_rate_mm_s",
                "sprocket_speed_rad_s",
                "capacity_ratio",
            ]
            .map(String::from)
            .to_vec(),
            rows: plan
                .trajectory
                .iter()
                .map(|s| {
                    vec![
                        fixed(s.time, 4),
                        fixed(s.stroke_changes[0] * MM, 6),
                        fixed(s.stroke_rates[0] * MM, 6),
                        fixed(s.sprocket_speed, 6),
                        fixed(s.capacity_ratio, 6),
                    ]
                })
                .collect(),
        }
    } else {
        let cylinders = 1..=vehicle.cylinder_count();
        let mut header = vec!["t_s".to_string()];
        header.extend(
            cylinders
                .clone()
                .map(|c| format!("cylinder{c}_stroke_change_mm")),
        );
        header.extend(cylinders.map(|c| format!("cylinder{c}_stroke_rate_mm_s")));
        header.extend(["sprocket_speed_rad_s", "capacity_ratio"].map(String::from));
        Rows {
            header,
            rows: plan
                .trajectory
                .iter()
                .map(|s| {
                    let mut row = vec![fixed(s.time, 4)];
                    row.extend(s.stroke_changes.iter().map(|c| fixed(c * MM, 6)));
                    row.extend(s.stroke_rates.iter().map(|r| fixed(r * MM, 6)));
                    row.extend([fixed(s.sprocket_speed, 6), fixed(s.capacity_ratio, 6)]);
                    row
                })
                .collect(),
        }
    };
    (table, phases, trajectory)
}

/// A text table as Markdown.
fn markdown(table: &Table) -> String {
    table.markdown()
}

fn write_all(directory: &Path, files: &[(String, String)]) -> Result<(), Failure> {
    if directory.exists() && !directory.is_dir() {
        return Err(bad_input(format!(
            "--out {}: exists and is not a directory",
            directory.display()
        )));
    }
    let fail = |what: &str, path: &Path, error: std::io::Error| {
        Failure::BadInput(anyhow!(
            "--out {}: cannot {what} {}: {error}",
            directory.display(),
            path.display()
        ))
    };
    for (name, text) in files {
        let path = directory.join(name);
        let parent = path.parent().unwrap_or(directory);
        std::fs::create_dir_all(parent).map_err(|e| fail("create", parent, e))?;
        write_atomically(&path, text).map_err(|(at, e)| fail("write", &at, e))?;
    }
    Ok(())
}

/// Runs `atv report`.
pub fn run(source: &VehicleSource, args: &ReportArgs) -> Result<String, Failure> {
    let loaded = source.load()?;
    let report = build(&loaded.vehicle, args.out.is_some())?;
    let mut out = report.summary;
    if let Some(directory) = &args.out {
        write_all(directory, &report.files)?;
        let _ = writeln!(
            out,
            "\nwrote {} files to {}",
            report.files.len(),
            directory.display()
        );
    }
    Ok(out)
}

//! What `atv report` prints and writes: one screen on what a vehicle can do (its pitch
//! mechanism, the wall it climbs, a plan for a 400 mm wall, the paper comparison for the
//! paper's vehicle) and, for `--out`, the tables (Markdown, CSV) and figures (SVG) as
//! texts. No file is written here: the caller gets (path, text) pairs.

use std::fmt::Write as _;

use atv_kinematics::mechanism::mechanism_range;
use atv_planning::capability::capability;
use atv_planning::plan::{CheckKind, Plan, PlanError, PlanRequest, Status, plan_wall_crossing};
use atv_vehicle::Vehicle;

use crate::ReportError;
use crate::text::{Table, csv, fixed};

const MM: f64 = 1e3;

/// The wall the summary plans for, m (the paper's case).
pub const SUMMARY_WALL_HEIGHT: f64 = 0.4;

/// The summary and, when asked for, the files of `atv report --out`.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub struct VehicleReport {
    /// One screen on what the vehicle can do (ends with a newline).
    pub summary: String,
    /// (path relative to the output directory, text): `summary.md`, the CSV tables,
    /// `figures/*.svg`, and for the paper's vehicle `reproduction.md` / `.csv`.
    pub files: Vec<(String, String)>,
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

/// What `atv report` says of `vehicle`: the pitch mechanism (of joint 1), the climbable
/// wall, the plan for a [`SUMMARY_WALL_HEIGHT`] wall, and for the paper's vehicle the
/// tally of the paper comparison; with `with_files` also the tables and figures.
///
/// ```
/// use atv_report::summary::vehicle_report;
/// use atv_vehicle::Vehicle;
///
/// let report = vehicle_report(&Vehicle::paper(), false)?;
/// assert!(report.summary.contains("climbable wall: 592.81 mm"));
/// assert!(report.files.is_empty());
/// # Ok::<(), atv_report::ReportError>(())
/// ```
///
/// # Errors
///
/// [`ReportError::Capability`] when the vehicle stands at no stroke
/// (`CapabilityError::NowhereStands`); the others are the model's.
pub fn vehicle_report(vehicle: &Vehicle, with_files: bool) -> Result<VehicleReport, ReportError> {
    // The paper's one joint; for longer chains, the first joint's.
    let range = mechanism_range(&vehicle.joints()[0]);
    let two_units = vehicle.unit_count() == 2;
    let reach = capability(vehicle, 0.5 / MM)?;
    let plan = plan_wall_crossing(vehicle, &PlanRequest::paper(SUMMARY_WALL_HEIGHT));
    let is_paper = *vehicle == Vehicle::paper();
    let comparison = if is_paper {
        Some(crate::paper_comparison(vehicle)?)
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
    // The plan replayed by the crossing simulation on its wall: the key states above are
    // solved on level ground, the replay drives the vehicle over the wall itself.
    let replay = plan.as_ref().ok().map(|plan| {
        atv_planning::replay_wall_plan(vehicle, plan, &atv_planning::CrossRequest::default())
    });
    match &replay {
        Some(Ok(crossing)) => {
            let _ = writeln!(
                summary,
                "400 mm wall replayed by the crossing simulation (5 mm steps): {}",
                match &crossing.failure {
                    None => "crosses".to_string(),
                    Some(failure) => format!(
                        "does not cross — at {:.2} s, position {:.0} mm: {} (docs/model.md, \"Crossing a terrain\")",
                        failure.time,
                        failure.position * MM,
                        failure.reason
                    ),
                }
            );
        }
        Some(Err(error)) => {
            let _ = writeln!(summary, "400 mm wall replayed: cannot simulate: {error}");
        }
        None => {}
    }
    if let Some(rows) = &comparison {
        let (reproduced, close, off) = crate::rows::tally(rows);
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
                crate::drawing::key_states(vehicle, plan)
                    .map_err(|error| ReportError::Model(error.to_string()))?,
            ));
            // The replay's front-unit pitch against travel (the model curve of the paper's
            // Figure 32); its verdict is in the summary above.
            if let Some(Ok(replay)) = &replay {
                files.push((
                    "figures/plan-replay-pitch.svg".to_string(),
                    crate::figures::plan_replay_pitch(
                        plan,
                        replay,
                        "400 mm wall, the plan replayed",
                    )?,
                ));
            }
        }
        if let Some(rows) = &comparison {
            files.push(("reproduction.md".to_string(), crate::markdown(rows)));
            files.push(("reproduction.csv".to_string(), crate::csv(rows)));
        }
        // The figures are the paper's (front and rear unit, Figures 7–30): drawn for a
        // two-unit vehicle; a longer chain's data are in the tables and `atv sweep`.
        let figures = if vehicle.unit_count() == 2 {
            crate::figures::vehicle_figures(vehicle)?
        } else {
            md.push_str(
                "\nThe paper's figures are drawn for two-unit vehicles; for this chain use \
                 `atv sweep` and `atv drive` for the curves.\n",
            );
            Vec::new()
        };
        files.push(("summary.md".to_string(), md));
        for figure in figures {
            let svg = crate::figures::svg(&figure)?;
            files.push((format!("figures/{}.svg", figure.name), svg));
        }
    }
    Ok(VehicleReport { summary, files })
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

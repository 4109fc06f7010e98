//! `atv capability`: the highest vertical wall the vehicle can climb by pitching
//! (Section 4.3.4), and with `--wall-height-mm` what each phase needs for a given wall.

use atv_dynamics::StaticAttitude;
use atv_planning::capability::{CapabilityError, capability, clearances};
use clap::Args;
use serde::Serialize;

use crate::failure::{Failure, bad_input, internal};
use crate::render::{SummaryFormat, Table, json};
use crate::source::VehicleSource;

const MM: f64 = 1e3;

/// `atv capability [--wall-height-mm H]`.
#[derive(Debug, Args)]
#[command(after_help = "\
A wall is crossed in four phases, each governed by one point that must clear the wall top:
1 front sprocket (h_s1), 2 front idler (h_I1), 3 lowest hitch (h_Amin), 4 rear idler (h_I2).
Done the paper's way, each point's best height over the stroke range (the same stroke
change on both cylinders) is found, and the climbable wall is the smallest of those
bests, compared with the level front-sprocket height (what a vehicle that cannot pitch
climbs).

With --wall-height-mm H, also the smallest stroke change per phase that lifts its point
to H, exact and rounded out to whole millimetres. A wall higher than some phase can reach
is refused (exit 2) with the phase and its best height.")]
pub struct CapabilityArgs {
    /// A wall to plan for, mm.
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    wall_height_mm: Option<f64>,

    /// Search grid over the stroke range, mm (each best is then refined between grid points).
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 0.5,
        allow_negative_numbers = true
    )]
    step_mm: f64,

    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    format: SummaryFormat,
}

#[derive(Serialize)]
struct PhaseReport {
    phase: usize,
    governing_point: &'static str,
    symbol: &'static str,
    best_height_mm: f64,
    best_stroke_change_mm: f64,
    eta1_deg: f64,
    eta2_deg: f64,
}

#[derive(Serialize)]
struct ClearanceReport {
    phase: usize,
    governing_point: &'static str,
    stroke_change_mm: f64,
    whole_mm_stroke_change_mm: f64,
    governing_height_mm: f64,
    eta1_deg: f64,
    eta2_deg: f64,
}

#[derive(Serialize)]
struct CapabilityReport {
    level_sprocket_height_mm: f64,
    climbable_wall_height_mm: f64,
    improvement_percent: f64,
    limiting_phase: usize,
    limiting_point: &'static str,
    stroke_change_min_mm: f64,
    stroke_change_max_mm: f64,
    phases: Vec<PhaseReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    wall_height_mm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    clearances: Option<Vec<ClearanceReport>>,
}

fn angles(a: &StaticAttitude) -> (f64, f64) {
    (a.front_pitch().to_degrees(), a.rear_pitch().to_degrees())
}

fn failure(error: CapabilityError) -> Failure {
    match error {
        CapabilityError::NotClimbable { .. } | CapabilityError::BadStep(_) => bad_input(error),
        other => internal(other),
    }
}

fn table(report: &CapabilityReport) -> String {
    let mut out = String::new();
    let mut phases = Table::new([
        "phase",
        "governing point",
        "best height mm",
        "at stroke change mm",
        "eta1 deg",
        "eta2 deg",
    ]);
    for p in &report.phases {
        phases.row([
            p.phase.to_string(),
            format!("{} {}", p.governing_point, p.symbol),
            format!("{:.2}", p.best_height_mm),
            format!("{:+.2}", p.best_stroke_change_mm),
            format!("{:.3}", p.eta1_deg),
            format!("{:.3}", p.eta2_deg),
        ]);
    }
    out.push_str(&phases.render());
    out.push_str(&format!(
        "\nclimbable wall {:.2} mm (limited by phase {}, {}) vs {:.2} mm standing level: {:+.1} %\n",
        report.climbable_wall_height_mm,
        report.limiting_phase,
        report.limiting_point,
        report.level_sprocket_height_mm,
        report.improvement_percent
    ));
    if let (Some(wall), Some(clearances)) = (report.wall_height_mm, &report.clearances) {
        out.push_str(&format!("\nfor a {wall:.2} mm wall:\n"));
        let mut table = Table::new([
            "phase",
            "governing point",
            "stroke change mm",
            "whole mm",
            "height mm",
            "eta1 deg",
            "eta2 deg",
        ]);
        for c in clearances {
            table.row([
                c.phase.to_string(),
                c.governing_point.to_string(),
                format!("{:+.3}", c.stroke_change_mm),
                format!("{:+.0}", c.whole_mm_stroke_change_mm),
                format!("{:.2}", c.governing_height_mm),
                format!("{:.3}", c.eta1_deg),
                format!("{:.3}", c.eta2_deg),
            ]);
        }
        out.push_str(&table.render());
    }
    out
}

/// Runs `atv capability`.
pub fn run(source: &VehicleSource, args: &CapabilityArgs) -> Result<String, Failure> {
    if let Some(wall) = args.wall_height_mm
        && !(wall.is_finite() && wall > 0.0)
    {
        return Err(bad_input(format!(
            "--wall-height-mm {wall}: must be a number > 0"
        )));
    }
    if !(args.step_mm.is_finite() && args.step_mm > 0.0) {
        return Err(bad_input(format!(
            "--step-mm {}: must be a number > 0",
            args.step_mm
        )));
    }
    let loaded = source.load()?;
    let vehicle = &loaded.vehicle;
    let step = args.step_mm / MM;
    let reach = capability(vehicle, step).map_err(failure)?;
    let limiting = reach.limiting();
    let clearances = match args.wall_height_mm {
        Some(wall) => Some(
            clearances(vehicle, wall / MM, step)
                .map_err(|error| bad_input_or_internal(error, wall))?
                .into_iter()
                .map(|c| {
                    let (eta1_deg, eta2_deg) = angles(&c.attitude);
                    ClearanceReport {
                        phase: c.phase.number(),
                        governing_point: c.phase.governing_point(),
                        stroke_change_mm: c.stroke_change * MM,
                        whole_mm_stroke_change_mm: (c.whole_mm_stroke_change * MM).round(),
                        governing_height_mm: c.phase.height(&c.attitude) * MM,
                        eta1_deg,
                        eta2_deg,
                    }
                })
                .collect(),
        ),
        None => None,
    };
    let report = CapabilityReport {
        level_sprocket_height_mm: reach.level_sprocket_height * MM,
        climbable_wall_height_mm: reach.wall_height() * MM,
        improvement_percent: 100.0 * reach.improvement(),
        limiting_phase: limiting.phase.number(),
        limiting_point: limiting.phase.governing_point(),
        stroke_change_min_mm: reach.stroke_range.0 * MM,
        stroke_change_max_mm: reach.stroke_range.1 * MM,
        phases: reach
            .phases
            .iter()
            .map(|p| {
                let (eta1_deg, eta2_deg) = angles(&p.attitude);
                PhaseReport {
                    phase: p.phase.number(),
                    governing_point: p.phase.governing_point(),
                    symbol: p.phase.symbol(),
                    best_height_mm: p.best_height * MM,
                    best_stroke_change_mm: p.best_stroke_change * MM,
                    eta1_deg,
                    eta2_deg,
                }
            })
            .collect(),
        wall_height_mm: args.wall_height_mm,
        clearances,
    };
    match args.format {
        SummaryFormat::Json => json(&report),
        SummaryFormat::Table => Ok(table(&report)),
    }
}

fn bad_input_or_internal(error: CapabilityError, wall_mm: f64) -> Failure {
    match error {
        CapabilityError::NotClimbable { .. } => {
            bad_input(format!("--wall-height-mm {wall_mm}: {error}"))
        }
        other => failure(other),
    }
}

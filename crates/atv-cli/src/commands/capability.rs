//! `atv capability`: the highest vertical wall the vehicle can climb by pitching
//! (Section 4.3.4), and with `--wall-height-mm` what each phase needs for a given wall.

use atv_planning::capability::{CapabilityError, capability, clearances};
use atv_records::CapabilityRecord;
use atv_records::capability::PhaseAttitudeRecord;
use clap::Args;

use crate::failure::{Failure, bad_input, internal};
use crate::render::{SummaryFormat, Table, json};
use crate::source::VehicleSource;

const MM: f64 = 1e3;

/// `atv capability [--wall-height-mm H]`.
#[derive(Debug, Args)]
#[command(after_help = "\
A chain of N units crosses a wall in 2N phases, each governed by one point that must clear
the wall top: the first unit's sprocket (h_s1) and idler (h_I1), then for each joint k its
lower hitch (h_Amin<k>) and unit k + 1's idler (h_I<k+1>). For two units these are the
paper's four: 1 front sprocket (h_s1), 2 front idler (h_I1), 3 lowest hitch (h_Amin),
4 rear idler (h_I2). Each phase is driven by one joint (`joint`, 1-based: joint 1 for the
first unit's two phases, joint k for its own hitch and unit k + 1's idler), the same stroke
change on both of its cylinders, every other joint at neutral. Done the paper's way, each
point's best height over its joint's stroke range is found, and the climbable wall is the
smallest of those bests, compared with the level first-unit sprocket height (what a
vehicle that cannot pitch climbs). In JSON each phase also has the units and joints (front
to back) of its attitude; a two-unit vehicle's phases also have eta1_deg and eta2_deg.

With --wall-height-mm H, also the smallest stroke change per phase that lifts its point
to H, exact and rounded out to whole millimetres. A wall higher than some phase can reach
is refused (exit 2) with the phase and its best height.")]
pub struct CapabilityArgs {
    /// A wall to plan for, mm.
    #[arg(value_parser = crate::flags::HEIGHT_MM.parser(), long, value_name = "MM", allow_hyphen_values = true)]
    wall_height_mm: Option<f64>,

    /// Search grid over the stroke range, mm (each best is then refined between grid points).
    #[arg(value_parser = crate::flags::STEP_MM.parser(),
        long,
        value_name = "MM",
        default_value_t = 0.5,
        allow_hyphen_values = true
    )]
    step_mm: f64,

    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    format: SummaryFormat,
}

/// Every unit's pitch, degrees, joined for a table cell.
fn pitches(attitude: &PhaseAttitudeRecord) -> String {
    attitude
        .pitches_deg()
        .iter()
        .map(|pitch| format!("{pitch:.3}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

fn failure(error: CapabilityError) -> Failure {
    match error {
        CapabilityError::BadStep(step) | CapabilityError::TooFine { step, .. } => {
            bad_input(format!("--step-mm {}: {error}", step * 1e3))
        }
        CapabilityError::NotClimbable { .. } | CapabilityError::NowhereStands { .. } => {
            bad_input(error)
        }
        other => internal(other),
    }
}

fn table(report: &CapabilityRecord) -> String {
    // A two-unit vehicle prints today's columns; longer chains the driving joint and every
    // unit's pitch.
    let two_units = report.phases.iter().all(|p| p.attitude.two_unit.is_some());
    let mut out = String::new();
    let mut phases = if two_units {
        Table::new([
            "phase",
            "governing point",
            "best height mm",
            "at stroke change mm",
            "eta1 deg",
            "eta2 deg",
        ])
    } else {
        Table::new([
            "phase",
            "governing point",
            "joint",
            "best height mm",
            "at stroke change mm",
            "unit pitches deg (front to back)",
        ])
    };
    for p in &report.phases {
        let point = format!("{} {}", p.governing_point, p.symbol);
        let height = format!("{:.2}", p.best_height_mm);
        let stroke = format!("{:+.2}", p.best_stroke_change_mm);
        phases.row(phase_row(
            &p.attitude,
            two_units,
            [p.phase.to_string(), point],
            p.joint,
            [height, stroke],
        ));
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
        let mut table = if two_units {
            Table::new([
                "phase",
                "governing point",
                "stroke change mm",
                "whole mm",
                "height mm",
                "eta1 deg",
                "eta2 deg",
            ])
        } else {
            Table::new([
                "phase",
                "governing point",
                "joint",
                "stroke change mm",
                "whole mm",
                "height mm",
                "unit pitches deg (front to back)",
            ])
        };
        for c in clearances {
            let stroke = format!("{:+.3}", c.stroke_change_mm);
            let whole = format!("{:+.0}", c.whole_mm_stroke_change_mm);
            let height = format!("{:.2}", c.governing_height_mm);
            table.row(phase_row(
                &c.attitude,
                two_units,
                [c.phase.to_string(), c.governing_point.clone()],
                c.joint,
                [stroke, whole, height],
            ));
        }
        out.push_str(&table.render());
    }
    out
}

/// One table row: the phase and its point, the driving joint for a chain (a two-unit
/// vehicle has one), the phase's own values, then the unit pitches (eta1, eta2 for two units).
fn phase_row<const N: usize>(
    attitude: &PhaseAttitudeRecord,
    two_units: bool,
    lead: [String; 2],
    joint: usize,
    values: [String; N],
) -> Vec<String> {
    let mut row = lead.to_vec();
    match &attitude.two_unit {
        Some(two) if two_units => {
            row.extend(values);
            row.extend([
                format!("{:.3}", two.eta1_deg),
                format!("{:.3}", two.eta2_deg),
            ]);
        }
        _ => {
            row.push(joint.to_string());
            row.extend(values);
            row.push(pitches(attitude));
        }
    }
    row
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
    let clearances = match args.wall_height_mm {
        Some(wall) => Some((
            wall / MM,
            clearances(vehicle, wall / MM, step)
                .map_err(|error| bad_input_or_internal(error, wall))?,
        )),
        None => None,
    };
    let report = CapabilityRecord::new(
        vehicle,
        &reach,
        clearances
            .as_ref()
            .map(|(wall, clearances)| (*wall, clearances.as_slice())),
    );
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

//! The paper, calibrated: its suspension-dependent numbers taken as measurements of the
//! paper's vehicle, and the vehicle fitted to them with `atv-calibration`.
//!
//! The measurements are the printed values of [`SUSPENSION_FACTS`] (the ones whose model
//! value moves with the torsion bars), each with σ = one unit of its last printed digit
//! over √12: the spread of a value rounded to that digit, the only precision the paper
//! states. Three fits, each adding a field: the torsion stiffness of every unit, then its
//! static arm angle, then every unit's mass. The model is then run again on each
//! calibrated vehicle for every fact, to say which rows the calibration turns into
//! reproduced ones and which it cannot.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use atv_calibration::{Fit, FreeParameter, Model, Observed, PredictError, fit};
use atv_dynamics::{StaticAttitude, StaticSolver};
use atv_vehicle::{Override, RawVehicle, Vehicle, apply_overrides};

use crate::facts::{Fact, paper_facts};
use crate::model::{first_flip, model_values_for, on_stop, sweep, sweep_max};
use crate::rows::{Row, Verdict, compare};
use crate::{ReportError, rounded};

const MM: f64 = 1e3;

/// The facts fitted: every one whose model value depends on the suspension and whose
/// paper value the paper's own text does not contradict (the swapped stop angles of
/// Section 4.3.3 and its −9.29° rear stop are left out).
pub const SUSPENSION_FACTS: [&str; 11] = [
    "moment.max",
    "moment.max_at_eta1",
    "unloaded.none_low",
    "unloaded.none_high",
    "stop.front_first_down",
    "t6.0.5kt.10mm.eta1",
    "t6.1.0kt.10mm.eta1",
    "t6.1.5kt.10mm.eta1",
    "t7.phase1.height",
    "t7.phase1.eta1",
    "t7.phase1.eta2",
];

/// The three fits: a label and the free fields.
pub const FITS: [(&str, &[&str]); 3] = [
    (
        "k_t",
        &["units[*].suspension.torsion_stiffness_n_m_per_rad=40:250"],
    ),
    (
        "k_t, θs",
        &[
            "units[*].suspension.torsion_stiffness_n_m_per_rad=40:250",
            "units[*].suspension.static_arm_angle_deg=20:45",
        ],
    ),
    (
        "k_t, θs, m",
        &[
            "units[*].suspension.torsion_stiffness_n_m_per_rad=40:250",
            "units[*].suspension.static_arm_angle_deg=20:45",
            "units[*].mass_kg=250:800",
        ],
    ),
];

/// Stroke of Table 7's phase 1 as the paper prints it, mm: the condition of its
/// phase-1 measurements.
const PHASE1_STROKE_MM: f64 = -19.0;

struct PaperMeasurements {
    facts: Vec<Fact>,
}

fn model_error(error: impl std::fmt::Display) -> PredictError {
    PredictError::Model(error.to_string())
}

/// The model's value of every [`SUSPENSION_FACTS`] id for a vehicle file, in the facts'
/// units, on a 0.5 mm sweep (every value is refined between grid points).
fn suspension_values(raw: &RawVehicle) -> Result<BTreeMap<&'static str, f64>, PredictError> {
    let vehicle = Vehicle::try_from(raw).map_err(|e| PredictError::Vehicle(e.to_string()))?;
    let solver = StaticSolver::new(&vehicle);
    let s = sweep(&vehicle, 0.5 / MM).map_err(model_error)?;
    let moment = |a: &StaticAttitude| {
        a.joints[0]
            .loads
            .pitch_moment_front
            .abs()
            .max(a.joints[0].loads.pitch_moment_rear.abs())
    };
    let strongest = sweep_max(&s, &solver, moment).map_err(model_error)?;
    let all_loaded = |a: &StaticAttitude| a.units.iter().all(|u| u.unloaded_wheels == 0);
    let mut out = BTreeMap::new();
    out.insert("moment.max", moment(&strongest));
    out.insert("moment.max_at_eta1", strongest.units[0].pitch.to_degrees());
    out.insert(
        "unloaded.none_low",
        first_flip(&s, &solver, 1.0, all_loaded).map_err(model_error)?,
    );
    out.insert(
        "unloaded.none_high",
        first_flip(&s, &solver, -1.0, all_loaded).map_err(model_error)?,
    );
    out.insert(
        "stop.front_first_down",
        first_flip(&s, &solver, 1.0, |a| on_stop(a, 0, 0)).map_err(model_error)?,
    );
    let nominal = vehicle.units()[0].suspension.torsion_stiffness;
    for (scale, id) in [
        (0.5, "t6.0.5kt.10mm.eta1"),
        (1.0, "t6.1.0kt.10mm.eta1"),
        (1.5, "t6.1.5kt.10mm.eta1"),
    ] {
        let stiffness: Override = format!(
            "units[*].suspension.torsion_stiffness_n_m_per_rad={}",
            scale * nominal
        )
        .parse()
        .map_err(model_error)?;
        let varied = apply_overrides(raw, &[stiffness]).map_err(model_error)?;
        let varied =
            Vehicle::try_from(&varied).map_err(|e| PredictError::Vehicle(e.to_string()))?;
        let a = StaticSolver::new(&varied)
            .solve_common(10.0 / MM)
            .map_err(model_error)?;
        out.insert(id, a.units[0].pitch.to_degrees());
    }
    let phase1 = solver
        .solve_common(PHASE1_STROKE_MM / MM)
        .map_err(model_error)?;
    out.insert("t7.phase1.height", phase1.units[0].sprocket_height() * MM);
    out.insert("t7.phase1.eta1", phase1.units[0].pitch.to_degrees());
    out.insert("t7.phase1.eta2", phase1.units[1].pitch.to_degrees());
    Ok(out)
}

impl Model for PaperMeasurements {
    fn observed(&self) -> Vec<Observed> {
        self.facts
            .iter()
            .map(|fact| Observed {
                label: fact.id.clone(),
                line: None,
                value: fact.number().unwrap_or(f64::NAN),
                sigma: 10f64.powi(-(fact.printed_decimals() as i32)) / 12f64.sqrt(),
            })
            .collect()
    }

    fn predict(&self, raw: &RawVehicle) -> Result<Vec<f64>, PredictError> {
        let values = suspension_values(raw)?;
        self.facts
            .iter()
            .map(|fact| {
                values
                    .get(fact.id.as_str())
                    .copied()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| PredictError::Model(format!("{}: no model value", fact.id)))
            })
            .collect()
    }
}

/// One calibration of the paper vehicle.
#[derive(Debug, Clone)]
pub struct Calibrated {
    /// Which fields were fitted.
    pub label: &'static str,
    /// The fit.
    pub fit: Fit,
    /// Every paper fact against the calibrated vehicle.
    pub rows: Vec<Row>,
}

/// The three calibrations of [`FITS`] for the paper's vehicle file `raw`.
pub fn paper_calibration(raw: &RawVehicle) -> Result<Vec<Calibrated>, ReportError> {
    let facts = paper_facts()?;
    let measurements = PaperMeasurements {
        facts: SUSPENSION_FACTS
            .iter()
            .map(|id| {
                facts
                    .iter()
                    .find(|f| f.id == *id)
                    .cloned()
                    .ok_or_else(|| ReportError::Model(format!("no paper fact {id}")))
            })
            .collect::<Result<_, _>>()?,
    };
    FITS.iter()
        .map(|(label, free)| {
            let free: Vec<FreeParameter> = free
                .iter()
                .map(|f| f.parse().map_err(ReportError::Model))
                .collect::<Result<_, _>>()?;
            let result = fit(raw, &free, &measurements)
                .map_err(|e| ReportError::Model(format!("calibration ({label}): {e}")))?;
            let rows = compare(&facts, &model_values_for(&result.vehicle)?);
            Ok(Calibrated {
                label,
                fit: result,
                rows,
            })
        })
        .collect()
}

fn number(value: f64, decimals: usize) -> String {
    rounded(value, decimals, false)
}

/// The calibration as a Markdown section: the fits, then every row whose verdict a
/// calibration changes, or that was fitted, with a "calibrated" value per fit.
pub fn markdown(base: &[Row], calibrations: &[Calibrated]) -> String {
    let mut out = String::from("## Calibrated\n\n");
    let _ = writeln!(
        out,
        "The paper's suspension-dependent numbers ({} of them: {}) taken as measurements of its vehicle, σ = one unit of \
         the last printed digit / √12 (rounding), and the vehicle fitted to them by `atv-calibration` (bounded \
         Levenberg–Marquardt; 95 % intervals from the Jacobian, σ taken as known). χ² far above its dof says the \
         offsets are much larger than the printing's rounding: the intervals then hold only if the model were exact, \
         and the standard error scaled by √(χ²/dof) (the misfit taken as the noise) is the more honest spread. A \
         calibrated column is the model run again, for every fact, on the vehicle of that fit. Regenerated with the tables; nothing here changes the \
         model columns above.\n",
        SUSPENSION_FACTS.len(),
        SUSPENSION_FACTS.map(|id| format!("`{id}`")).join(", ")
    );
    out.push_str(
        "| fit | parameter | start | fitted | std error | 95 % interval | std error × √(χ²/dof) | χ² | dof |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for c in calibrations {
        for (i, p) in c.fit.parameters.iter().enumerate() {
            let (se, interval, scaled) = match (p.std_error, p.interval, p.std_error_scaled) {
                (Some(se), Some([lo, hi]), Some(scaled)) => (
                    format!("{se:.4}"),
                    format!("{lo:.3} to {hi:.3}"),
                    format!("{scaled:.3}"),
                ),
                _ => (
                    "not identifiable".to_string(),
                    "—".to_string(),
                    "—".to_string(),
                ),
            };
            let (chi, dof) = if i == 0 {
                (format!("{:.1}", c.fit.chi_square), c.fit.dof.to_string())
            } else {
                (String::new(), String::new())
            };
            let _ = writeln!(
                out,
                "| {} | `{}` | {} | {:.4} | {se} | {interval} | {scaled} | {chi} | {dof} |",
                if i == 0 { c.label } else { "" },
                p.path,
                p.start,
                p.value
            );
        }
    }
    for c in calibrations.iter().filter(|c| !c.fit.all_identifiable()) {
        let _ = writeln!(
            out,
            "\nFit {}: the data do not separate every parameter (condition number {}). Determined combinations of \
             relative changes: {}.",
            c.label,
            c.fit
                .condition_number
                .map_or("infinite".to_string(), |n| format!("{n:.2e}")),
            c.fit
                .combinations
                .iter()
                .filter(|k| k.determined)
                .map(|k| {
                    k.coefficients
                        .iter()
                        .zip(&c.fit.parameters)
                        .map(|(a, p)| format!("{a:+.3} Δ{}", short(&p.path)))
                        .collect::<Vec<_>>()
                        .join(" ")
                })
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    let (r, cl, n) = crate::rows::tally(base);
    let _ = write!(
        out,
        "\nSummary — model: {r} reproduced, {cl} close, {n} not reproduced"
    );
    for c in calibrations {
        let (r, cl, n) = crate::rows::tally(&c.rows);
        let _ = write!(out, "; calibrated ({}): {r}, {cl}, {n}", c.label);
    }
    out.push_str(".\n\n");
    out.push_str("Rows fitted or whose verdict a calibration changes (a fitted row still not reproduced is an offset the \
                  fitted fields cannot explain):\n\n");
    let mut header = "| quantity | unit | paper | model | verdict |".to_string();
    let mut rule = "|---|---|---|---|---|".to_string();
    for c in calibrations {
        let _ = write!(header, " calibrated ({}) |", c.label);
        rule.push_str("---|");
    }
    let _ = writeln!(out, "{header}\n{rule}");
    for (index, row) in base.iter().enumerate() {
        let fitted = SUSPENSION_FACTS.contains(&row.fact.id.as_str());
        let changed = calibrations
            .iter()
            .any(|c| c.rows[index].verdict != row.verdict);
        if !(fitted || changed) {
            continue;
        }
        let decimals = if row.fact.unit.is_empty() {
            0
        } else {
            (row.fact.printed_decimals() + 1).max(2)
        };
        let show = |r: &Row| match r.model {
            Some(v) => format!("{} ({})", number(v, decimals), r.verdict.label()),
            None => match &r.detail {
                Some(detail) if r.verdict != row.verdict => {
                    // A detail may hold |x|: escaped, or it would split the table cell.
                    format!("{}: {}", r.verdict.label(), detail.replace('|', "\\|"))
                }
                _ => r.verdict.label().to_string(),
            },
        };
        let _ = write!(
            out,
            "| {}{} | {} | {} | {} | {} |",
            row.fact.quantity,
            if fitted { " (fitted)" } else { "" },
            row.fact.unit,
            row.fact.paper,
            row.model.map_or("—".to_string(), |v| number(v, decimals)),
            row.verdict.label()
        );
        for c in calibrations {
            let _ = write!(out, " {} |", show(&c.rows[index]));
        }
        out.push('\n');
    }
    let gained = |c: &Calibrated| {
        base.iter()
            .zip(&c.rows)
            .filter(|(b, r)| b.verdict != Verdict::Reproduced && r.verdict == Verdict::Reproduced)
            .count()
    };
    let lost = |c: &Calibrated| {
        base.iter()
            .zip(&c.rows)
            .filter(|(b, r)| b.verdict == Verdict::Reproduced && r.verdict != Verdict::Reproduced)
            .count()
    };
    out.push('\n');
    for c in calibrations {
        let _ = writeln!(
            out,
            "- calibrated ({}): {} row(s) become reproduced, {} reproduced row(s) are lost.",
            c.label,
            gained(c),
            lost(c)
        );
    }
    out
}

/// The last part of a field path, for combinations.
fn short(path: &str) -> String {
    let name = path.rsplit('.').next().unwrap_or(path);
    let symbol = match name {
        "torsion_stiffness_n_m_per_rad" => "k_t",
        "static_arm_angle_deg" => "θs",
        "mass_kg" => "m",
        other => other,
    };
    format!("{symbol}/{symbol}")
}

//! `atv fit`: vehicle-file fields calibrated to measured attitudes.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::anyhow;
use atv_calibration::{FitError, FreeParameter, Measurements, PredictError, fit};
use atv_records::FitRecord;
use clap::Args;

use crate::failure::{Failure, bad_input, internal};
use crate::files::write_atomically;
use crate::render::{SummaryFormat, Table, json};
use crate::source::{VehicleSource, read_text};

/// Largest measurements file read, bytes.
const MAX_DATA_FILE_BYTES: u64 = 16 << 20;

/// `atv fit --data FILE --free PATH[=LO:HI] …`.
#[derive(Debug, Args)]
#[command(after_help = "\
Calibrates the vehicle (--vehicle, --set) to measurements: the --free fields move until the
weighted residuals (model - measured) / sigma have the least sum of squares (chi-square),
by Levenberg-Marquardt with each field kept inside its LO:HI bounds.

The measurements file is CSV, one row per condition. The strokes: stroke_change_mm (every
cylinder), or cylinder_stroke_changes_mm[0], [1], ... (chain order, as
--cylinder-stroke-changes-mm), or front_stroke_change_mm with rear_stroke_change_mm (two
units). Every other column is a quantity named by its `atv attitude --format json` key, in
the unit its name carries (eta1_deg, units[0].sprocket_height_mm, units[1].wheel_loads_n[2],
joints[0].pitch_moment_front_n_m, ...), optionally with <key>_sigma, its standard deviation
(default 1 in the key's unit). A blank cell is not measured; lines starting with # are
comments. Example:

  stroke_change_mm,eta1_deg,eta1_deg_sigma,units[0].sprocket_height_mm,units[0].sprocket_height_mm_sigma
  -19,9.77,0.01,404.65,0.5
  10,-5.00,0.01,,

Out: each field's fitted value, standard error and 95 % interval (value +- 1.96 standard
errors, from the Jacobian at the optimum, the sigmas taken as known), the correlation
matrix, every weighted residual, chi-square and its degrees of freedom (measurements -
parameters; chi-square / dof near 1 means the model fits within the sigmas). Fields the
data cannot separate (a rank-deficient or ill-conditioned Jacobian: some combination moved
by more than half its size within one standard error) are reported as not identifiable,
with no standard error, and the combinations the data do determine are listed, as
relative changes (dk/k - dm/m). --out FILE writes the calibrated vehicle file.

Examples:
  atv fit --data measured.csv --free 'units[*].suspension.torsion_stiffness_n_m_per_rad=60:250'
  atv fit --data measured.csv --free 'units[*].suspension.torsion_stiffness_n_m_per_rad=60:250' \\
      --free 'units[*].suspension.static_arm_angle_deg=20:45' --out calibrated.json
  atv --vehicle calibrated.json attitude --stroke-change-mm -19")]
pub struct FitArgs {
    /// The measurements, CSV (see below).
    #[arg(long, value_name = "FILE")]
    data: PathBuf,

    /// A vehicle-file field to fit, with optional bounds in its unit, e.g.
    /// units[*].suspension.torsion_stiffness_n_m_per_rad=60:250 (`[*]` fits one value for
    /// every element). Repeatable.
    #[arg(long = "free", value_name = "PATH[=LO:HI]", required = true)]
    free: Vec<FreeParameter>,

    /// Write the calibrated vehicle file (JSON) here, replacing it whole.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,

    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    format: SummaryFormat,
}

/// Significant digits enough for a value with this standard error.
fn show(value: f64) -> String {
    if value == 0.0 {
        return "0".into();
    }
    let digits = (5 - value.abs().log10().floor() as i32).clamp(0, 12) as usize;
    format!("{value:.digits$}")
}

fn table(r: &FitRecord) -> String {
    let mut out = String::new();
    let mut parameters = Table::new([
        "parameter",
        "start",
        "value",
        "std error",
        "95 % interval",
        "note",
    ]);
    for p in &r.parameters {
        let note = match (p.identifiable, p.at_bound) {
            (false, _) => "not identifiable",
            (true, true) => "at a bound",
            _ => "",
        };
        parameters.row([
            p.path.clone(),
            show(p.start),
            show(p.value),
            p.std_error.map_or("—".into(), show),
            p.interval.map_or("—".into(), |[lo, hi]| {
                format!("{} to {}", show(lo), show(hi))
            }),
            note.to_string(),
        ]);
    }
    out.push_str(&parameters.render());
    let _ = writeln!(
        out,
        "\nchi-square {:.4} for {} degrees of freedom (chi-square/dof {:.3}; {:.4} at the start); {}, {} model evaluations",
        r.chi_square, r.dof, r.reduced_chi_square, r.start_chi_square, r.termination, r.evaluations
    );
    if r.parameters.len() > 1 {
        let mut header = vec!["correlation".to_string()];
        header.extend((1..=r.parameters.len()).map(|i| format!("[{i}]")));
        let mut correlation = Table::new(header);
        for (i, row) in r.correlation.iter().enumerate() {
            let mut cells = vec![format!("[{}] {}", i + 1, r.parameters[i].path)];
            cells.extend(
                row.iter()
                    .map(|c| c.map_or("—".into(), |c| format!("{c:+.3}"))),
            );
            correlation.row(cells);
        }
        out.push('\n');
        out.push_str(&correlation.render());
    }
    if !r.all_identifiable {
        let combination = |coefficients: &[f64]| {
            coefficients
                .iter()
                .enumerate()
                .filter(|(_, c)| c.abs() >= 1e-3)
                .map(|(i, c)| format!("{c:+.3} Δ[{0}]/[{0}]", i + 1))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let _ = writeln!(
            out,
            "\nThe data cannot separate every parameter (condition number {}). In relative changes \
             Δ[i]/[i] of the parameters numbered above, they determine:",
            r.condition_number
                .map_or("infinite".into(), |c| format!("{c:.3e}"))
        );
        for c in r.combinations.iter().filter(|c| c.determined) {
            let _ = writeln!(
                out,
                "  {}  (std error {})",
                combination(&c.relative_coefficients),
                c.std_error
                    .map_or("infinite".into(), |e| format!("{e:.3e}"))
            );
        }
        let _ = writeln!(out, "and leave undetermined:");
        for c in r.combinations.iter().filter(|c| !c.determined) {
            let _ = writeln!(out, "  {}", combination(&c.relative_coefficients));
        }
    }
    let mut residuals = Table::new(["line", "key", "measured", "model", "sigma", "weighted"]);
    for row in &r.residuals {
        residuals.row([
            row.line.to_string(),
            row.key.clone(),
            show(row.measured),
            show(row.model),
            show(row.sigma),
            format!("{:+.3}", row.weighted),
        ]);
    }
    out.push('\n');
    out.push_str(&residuals.render());
    if let Some(path) = &r.vehicle_written {
        let _ = writeln!(out, "\nwrote the calibrated vehicle to {path}");
    }
    out
}

fn fit_failure(error: FitError) -> Failure {
    match error {
        FitError::Parameter { .. } | FitError::TooFewMeasurements { .. } => bad_input(error),
        FitError::Start(PredictError::Solve { refused: true, .. }) => {
            bad_input(format!("--data: {error}"))
        }
        other => Failure::Internal(anyhow!(other)),
    }
}

/// Runs `atv fit`.
pub fn run(source: &VehicleSource, args: &FitArgs) -> Result<String, Failure> {
    let loaded = source.load()?;
    let text = read_text(&args.data, "measurements file", MAX_DATA_FILE_BYTES)?;
    let data = Measurements::from_csv(&text, &loaded.vehicle)
        .map_err(|errors| bad_input(format!("--data {}: {errors}", args.data.display())))?;
    let result = fit(&loaded.raw, &args.free, &data).map_err(fit_failure)?;
    let written = match &args.out {
        Some(path) => {
            let mut text = serde_json::to_string_pretty(&result.vehicle).map_err(internal)?;
            text.push('\n');
            write_atomically(path, &text).map_err(|(at, error)| {
                bad_input(format!(
                    "--out {}: cannot write {}: {error}",
                    path.display(),
                    at.display()
                ))
            })?;
            Some(path.display().to_string())
        }
        None => None,
    };
    let report = FitRecord::new(&data, &result, written);
    match args.format {
        SummaryFormat::Json => json(&report),
        SummaryFormat::Table => Ok(table(&report)),
    }
}

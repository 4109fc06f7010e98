//! `atv terrain KIND …` (a terrain file for a common obstacle) and `atv terrain check FILE`.

use std::path::PathBuf;

use atv_records::TerrainCheckRecord;
use atv_terrain::{DEFAULT_AT_MM, Obstacle, Profile, RawTerrain};
use clap::{Args, Subcommand, ValueEnum};

use crate::failure::{Failure, bad_input, internal};
use crate::render::{Table, csv, fixed, json};
use crate::source::load_terrain;

/// `atv terrain`.
#[derive(Debug, Args)]
#[command(after_help = "\
A terrain file is JSON: {\"name\": \"...\", \"points_mm\": [[x, z], ...]}, the ground profile as a
polyline of points in mm, left to right (x forward, z up), flat beyond both ends; two
consecutive points with the same x make a vertical face (at most two share an x). Commands
that take --terrain FILE read it; see fixtures/terrain/ for examples.

Each KIND prints the file for one obstacle: level ground at z = 0 from x = 0, the obstacle
starting at --at-mm (default 1000, the paper's start distance), and level ground beyond it.

Examples:
  atv terrain step-up --height-mm 200            [[0, 0], [1000, 0], [1000, 200]]
  atv terrain wall --height-mm 400 --width-mm 100 > wall.json
  atv terrain trench --width-mm 300 --depth-mm 250 --format table
  atv terrain stairs --rise-mm 170 --run-mm 290 --count 4
  atv terrain slope --angle-deg 15 --length-mm 2000
  atv terrain check wall.json                    every problem, with its JSON path")]
pub struct TerrainArgs {
    #[command(subcommand)]
    kind: Kind,
}

#[derive(Debug, Subcommand)]
enum Kind {
    /// The ground steps up by --height-mm and stays up.
    StepUp {
        /// Rise, mm (> 0).
        #[arg(long, value_name = "MM", allow_hyphen_values = true)]
        height_mm: f64,
        #[command(flatten)]
        common: Common,
    },
    /// The ground steps down by --height-mm and stays down.
    StepDown {
        /// Drop, mm (> 0).
        #[arg(long, value_name = "MM", allow_hyphen_values = true)]
        height_mm: f64,
        #[command(flatten)]
        common: Common,
    },
    /// A wall --height-mm high and --width-mm thick.
    Wall {
        /// Height, mm (> 0).
        #[arg(long, value_name = "MM", allow_hyphen_values = true)]
        height_mm: f64,
        /// Thickness along the travel, mm (> 0).
        #[arg(long, value_name = "MM", allow_hyphen_values = true)]
        width_mm: f64,
        #[command(flatten)]
        common: Common,
    },
    /// A trench --width-mm wide and --depth-mm deep.
    Trench {
        /// Width along the travel, mm (> 0).
        #[arg(long, value_name = "MM", allow_hyphen_values = true)]
        width_mm: f64,
        /// Depth, mm (> 0).
        #[arg(long, value_name = "MM", allow_hyphen_values = true)]
        depth_mm: f64,
        #[command(flatten)]
        common: Common,
    },
    /// --count steps up, each --rise-mm high with a --run-mm tread; a landing beyond.
    Stairs {
        /// Height of each step, mm (> 0).
        #[arg(long, value_name = "MM", allow_hyphen_values = true)]
        rise_mm: f64,
        /// Depth of each tread, mm (> 0).
        #[arg(long, value_name = "MM", allow_hyphen_values = true)]
        run_mm: f64,
        /// Number of steps (1 to 1000).
        #[arg(long, value_name = "N", allow_hyphen_values = true)]
        count: u32,
        #[command(flatten)]
        common: Common,
    },
    /// A ramp at --angle-deg (negative: downhill), --length-mm long along the slope.
    Slope {
        /// Angle from the horizontal, degrees, in (-90, 90), not 0.
        #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
        angle_deg: f64,
        /// Length along the slope, mm (> 0).
        #[arg(long, value_name = "MM", allow_hyphen_values = true)]
        length_mm: f64,
        #[command(flatten)]
        common: Common,
    },
    /// Validate a terrain file and list every problem found; exit 0 if valid, 2 if not.
    ///
    /// Read like a vehicle file: a byte-order mark is skipped, a syntax or schema problem
    /// stops the reading (with its line and column or field path), and every problem of
    /// the profile (points out of order, a repeated point, three points at one x, a value
    /// that is not a finite number) is listed with its path, e.g. points_mm[3][0].
    Check {
        /// The terrain file to check.
        file: PathBuf,
        /// Output format.
        #[arg(long, value_enum, default_value_t = TerrainFormat::Table)]
        format: TerrainFormat,
    },
}

/// Flags every obstacle takes.
#[derive(Debug, Args)]
struct Common {
    /// Where the obstacle starts, mm from x = 0 (≥ 0).
    #[arg(long, value_name = "MM", default_value_t = DEFAULT_AT_MM, allow_hyphen_values = true)]
    at_mm: f64,

    /// Output format: json is the terrain file itself.
    #[arg(long, value_enum, default_value_t = TerrainFormat::Json)]
    format: TerrainFormat,
}

/// How a terrain is printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum TerrainFormat {
    /// The points as an aligned table.
    Table,
    /// The terrain file (for `check`, a summary object).
    Json,
    /// One row per point: x_mm,z_mm.
    Csv,
}

/// The flag a shorthand field comes from: `height_mm` → `--height-mm`.
fn flag(field: &str) -> String {
    format!("--{}", field.replace('_', "-"))
}

/// The terrain file text: the points one to a line.
fn file_text(raw: &RawTerrain) -> Result<String, Failure> {
    let name = serde_json::to_string(&raw.name).map_err(internal)?;
    let mut points = Vec::with_capacity(raw.points_mm.len());
    for point in &raw.points_mm {
        let [x, z] = point.map(|value: f64| serde_json::to_string(&value));
        points.push(format!(
            "    [{}, {}]",
            x.map_err(internal)?,
            z.map_err(internal)?
        ));
    }
    Ok(format!(
        "{{\n  \"name\": {name},\n  \"points_mm\": [\n{}\n  ]\n}}\n",
        points.join(",\n")
    ))
}

fn points_table(raw: &RawTerrain) -> String {
    let mut table = Table::new(["point", "x_mm", "z_mm"]);
    for (index, [x, z]) in raw.points_mm.iter().enumerate() {
        table.row([index.to_string(), fixed(*x, 3), fixed(*z, 3)]);
    }
    format!("{}\n{}", raw.name, table.render())
}

fn points_csv(raw: &RawTerrain) -> String {
    csv(
        &["x_mm", "z_mm"],
        raw.points_mm
            .iter()
            .map(|[x, z]| vec![x.to_string(), z.to_string()]),
    )
}

fn obstacle(kind: &Kind) -> Option<(Obstacle, &Common)> {
    Some(match kind {
        Kind::StepUp { height_mm, common } => (
            Obstacle::StepUp {
                height_mm: *height_mm,
            },
            common,
        ),
        Kind::StepDown { height_mm, common } => (
            Obstacle::StepDown {
                height_mm: *height_mm,
            },
            common,
        ),
        Kind::Wall {
            height_mm,
            width_mm,
            common,
        } => (
            Obstacle::Wall {
                height_mm: *height_mm,
                width_mm: *width_mm,
            },
            common,
        ),
        Kind::Trench {
            width_mm,
            depth_mm,
            common,
        } => (
            Obstacle::Trench {
                width_mm: *width_mm,
                depth_mm: *depth_mm,
            },
            common,
        ),
        Kind::Stairs {
            rise_mm,
            run_mm,
            count,
            common,
        } => (
            Obstacle::Stairs {
                rise_mm: *rise_mm,
                run_mm: *run_mm,
                count: *count,
            },
            common,
        ),
        Kind::Slope {
            angle_deg,
            length_mm,
            common,
        } => (
            Obstacle::Slope {
                angle_deg: *angle_deg,
                length_mm: *length_mm,
            },
            common,
        ),
        Kind::Check { .. } => return None,
    })
}

/// Runs `atv terrain`.
pub fn run(args: &TerrainArgs) -> Result<String, Failure> {
    if let Kind::Check { file, format } = &args.kind {
        let profile = load_terrain(file)?;
        let report = TerrainCheckRecord::new(&profile);
        return match format {
            TerrainFormat::Json => json(&report),
            TerrainFormat::Table => Ok(format!(
                "terrain file {}: valid\n  {}: {} points, x {:.1} to {:.1} mm, z {:.1} to {:.1} mm, {} vertical face(s)\n",
                file.display(),
                report.name,
                report.points,
                report.x_range_mm[0],
                report.x_range_mm[1],
                report.z_range_mm[0],
                report.z_range_mm[1],
                report.vertical_faces
            )),
            TerrainFormat::Csv => Ok(points_csv(&profile.to_raw())),
        };
    }
    let Some((obstacle, common)) = obstacle(&args.kind) else {
        return Err(internal(anyhow::anyhow!("no obstacle kind")));
    };
    let raw = obstacle.terrain(common.at_mm).map_err(|errors| {
        let problems: Vec<String> = errors
            .problems()
            .iter()
            .map(|p| format!("{} {}: {}", flag(&p.path), p.value, p.expected))
            .collect();
        bad_input(format!(
            "atv terrain {}: {}",
            obstacle.kind(),
            problems.join("; ")
        ))
    })?;
    // The shorthand's file is a valid profile by construction; check it as any file is.
    Profile::try_from(&raw).map_err(internal)?;
    match common.format {
        TerrainFormat::Json => file_text(&raw),
        TerrainFormat::Table => Ok(points_table(&raw)),
        TerrainFormat::Csv => Ok(points_csv(&raw)),
    }
}

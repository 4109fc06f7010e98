//! `atv draw`: the vehicle in the pose `atv attitude` solves, as an SVG side view.

use std::path::PathBuf;

use atv_dynamics::StaticSolver;
use atv_kinematics::Point;
use atv_report::drawing::{DrawOptions, side_view};
use clap::Args;

use crate::failure::{Failure, bad_input};
use crate::files::write_atomically;
use crate::placement::PlacementArgs;
use crate::source::VehicleSource;
use crate::strokes::{StrokeArgs, solve_failure};

/// `atv draw --stroke-change-mm D [--out FILE]`.
#[derive(Debug, Args)]
#[command(after_help = "\
The pose is `atv attitude`'s for the same strokes (the same stroke flags), drawn to scale
in millimetres: each unit's body outline, its road wheels on their arms (grey: hanging
free; blue: on the torsion bar; red: on the bump stop), sprocket, idler, the track belt
around them, each joint's link between its hitches and both its cylinders between their
eyes (green; joints[k].front_cylinder.link_eye, ….unit_eye), the centres of mass (a
crossed circle) and the ground. Every drawn point carries data-part (the JSON path of
`atv attitude`, e.g. units[0].wheels[2]) and data-x-mm / data-z-mm, the solver's
numbers. The SVG goes to stdout, or with --out to a file (written whole or not at all).

On a terrain (--terrain FILE --position-mm X) the pose is `atv attitude --terrain`'s and
the profile is drawn under it.

Examples:
  atv draw --stroke-change-mm -26 --loads --out pose.svg
  atv draw --stroke-change-mm 0 --terrain fixtures/terrain/raised-flat.json --position-mm 500")]
pub struct DrawArgs {
    #[command(flatten)]
    strokes: StrokeArgs,

    /// Print each grounded wheel's load (N, per track side) under it.
    #[arg(long)]
    loads: bool,

    #[command(flatten)]
    placement: PlacementArgs,

    /// Write the SVG here instead of stdout, replacing the file whole.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

/// Runs `atv draw`.
pub fn run(source: &VehicleSource, args: &DrawArgs) -> Result<String, Failure> {
    let loaded = source.load()?;
    let vehicle = &loaded.vehicle;
    let changes = args.strokes.changes(vehicle)?;
    // On a terrain, the pose `atv attitude --terrain` gives, and the profile in its frame.
    let (attitude, ground, place) =
        match args
            .placement
            .solve(vehicle, &changes, args.strokes.flag())?
        {
            Some((on, profile)) => {
                let ground: Vec<Point> = profile
                    .points()
                    .iter()
                    .map(|p| Point::new(p.x - on.origin_x, p.y))
                    .collect();
                let place = format!(
                    " on {} at x = {} mm",
                    profile.name(),
                    args.placement.position_mm.unwrap_or_default()
                );
                (on.attitude, ground, place)
            }
            None => {
                let attitude = StaticSolver::new(vehicle)
                    .solve(&changes)
                    .map_err(|error| solve_failure(error, args.strokes.flag()))?;
                (attitude, Vec::new(), String::new())
            }
        };
    let changes_mm: Vec<String> = args
        .strokes
        .changes_mm(vehicle)?
        .iter()
        .map(|c| format!("{c:+.1}"))
        .collect();
    let options = DrawOptions {
        loads: args.loads,
        ground,
        title: Some(format!(
            "{}: stroke changes {} mm{place}",
            vehicle.name(),
            changes_mm.join(" / ")
        )),
        ground_in_view: false,
    };
    let svg = side_view(vehicle, &attitude, &options);
    match &args.out {
        Some(path) => {
            write_atomically(path, &svg).map_err(|(at, error)| {
                bad_input(format!(
                    "--out {}: cannot write {}: {error}",
                    path.display(),
                    at.display()
                ))
            })?;
            Ok(format!("wrote {}\n", path.display()))
        }
        None => Ok(svg),
    }
}

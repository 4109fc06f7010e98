//! The paper's curves as SVG line charts (plotters' SVG backend; no fonts or bitmaps).
//!
//! [`vehicle_figures`] builds the data from any vehicle; [`svg`] draws one figure. Each
//! figure has a title, axes with units and a legend.

use atv_contact::{Pressure, PressureModel};
use atv_dynamics::drive::{acceleration_sweep, stroke_change_for_relative_pitch};
use atv_dynamics::{DriveCondition, DriveMode, StaticAttitude, solve_drive, sweep_common};
use atv_kinematics::MechanismState;
use atv_kinematics::mechanism::common_stroke_change_range;
use atv_numeric::by_count;
use atv_planning::plan::{PlanRequest, plan_wall_crossing};
use atv_vehicle::Vehicle;
use plotters::prelude::*;

use crate::{ReportError, grid_by_step};

const MM: f64 = 1e3;
/// Width and height of every figure, px.
const FIGURE_SIZE: (u32, u32) = (720, 450);

/// One curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// (x, y) points in axis units.
    pub points: Vec<(f64, f64)>,
}

/// One chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem, e.g. `fig13-unit-pitch`.
    pub name: String,
    /// Title, naming the paper's figure.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
}

fn series(name: &str, points: Vec<(f64, f64)>) -> Series {
    Series {
        name: name.to_string(),
        points,
    }
}

fn figure(name: &str, title: &str, x: &str, y: &str, series: Vec<Series>) -> Figure {
    Figure {
        name: name.to_string(),
        title: title.to_string(),
        x_label: x.to_string(),
        y_label: y.to_string(),
        series,
    }
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

fn plot_error(error: impl std::fmt::Display) -> ReportError {
    ReportError::Model(format!("drawing a figure: {error}"))
}

/// The figure as an SVG document.
pub fn svg(figure: &Figure) -> Result<String, ReportError> {
    let points = figure
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|(x, y)| x.is_finite() && y.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in points {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err(ReportError::Model(format!(
            "figure {} has no data",
            figure.name
        )));
    }
    let pad = |low: f64, high: f64| {
        let span = (high - low).abs().max(1e-9);
        (low - 0.05 * span, high + 0.05 * span)
    };
    let ((x0, x1), (y0, y1)) = (pad(x0, x1), pad(y0, y1));
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, FIGURE_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&figure.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc(figure.x_label.as_str())
            .y_desc(figure.y_label.as_str())
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(plot_error)?;
        for (index, s) in figure.series.iter().enumerate() {
            let colour = COLOURS[index % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    colour.stroke_width(2),
                ))
                .map_err(plot_error)?
                .label(s.name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(plot_error)?;
        root.present().map_err(plot_error)?;
    }
    Ok(text)
}

fn deg(angle: f64) -> f64 {
    angle.to_degrees()
}

fn static_figures(vehicle: &Vehicle, sweep: &[(f64, StaticAttitude)]) -> Vec<Figure> {
    let by_stroke = |f: &dyn Fn(&StaticAttitude) -> f64| {
        sweep
            .iter()
            .map(|(d, a)| (d * MM, f(a)))
            .collect::<Vec<_>>()
    };
    let by_pitch = |f: &dyn Fn(&StaticAttitude) -> f64| {
        sweep
            .iter()
            .map(|(_, a)| (deg(a.units[0].pitch), f(a)))
            .collect::<Vec<_>>()
    };
    let joint = &vehicle.joints()[0];
    let mechanism: Vec<(f64, MechanismState)> = sweep
        .iter()
        .filter_map(|(d, _)| {
            MechanismState::at(joint, 0, *d, *d)
                .ok()
                .map(|m| (d * MM, m))
        })
        .collect();
    let stroke_axis = "stroke change Δs / mm";
    let pitch_axis = "front-unit pitch η1 / deg";
    let n1 = vehicle.units()[0].road_wheels - 1;
    let n2 = vehicle.units()[1].road_wheels - 1;
    vec![
        figure(
            "fig11-mechanism-angles",
            "Figure 11: pitch-mechanism angles",
            stroke_axis,
            "angle / deg",
            vec![
                series(
                    "η_A1",
                    mechanism
                        .iter()
                        .map(|(d, m)| (*d, deg(m.front.mechanism_angle)))
                        .collect(),
                ),
                series(
                    "η_A2",
                    mechanism
                        .iter()
                        .map(|(d, m)| (*d, deg(m.rear.mechanism_angle)))
                        .collect(),
                ),
                series(
                    "η_A1 + η_A2",
                    mechanism
                        .iter()
                        .map(|(d, m)| (*d, deg(m.relative_pitch())))
                        .collect(),
                ),
            ],
        ),
        figure(
            "fig12-mechanism-capacity",
            "Figure 12: pitch-moment capacity (+ pitch-up, − pitch-down)",
            stroke_axis,
            "moment / N·m",
            vec![
                series(
                    "front cylinder",
                    mechanism
                        .iter()
                        .map(|(d, m)| (*d, m.front.driven_capacity()))
                        .collect(),
                ),
                series(
                    "rear cylinder",
                    mechanism
                        .iter()
                        .map(|(d, m)| (*d, m.rear.driven_capacity()))
                        .collect(),
                ),
            ],
        ),
        figure(
            "fig13-unit-pitch",
            "Figure 13: unit pitch and link angle",
            stroke_axis,
            "angle / deg",
            vec![
                series("η1 (front)", by_stroke(&|a| deg(a.units[0].pitch))),
                series("η2 (rear)", by_stroke(&|a| deg(a.units[1].pitch))),
                series("η_A (link)", by_stroke(&|a| deg(a.joints[0].link_angle))),
            ],
        ),
        figure(
            "fig14-coupling-force",
            "Figure 14: vertical coupling force",
            pitch_axis,
            "F_Az / N",
            vec![series("F_Az", by_pitch(&|a| a.joints[0].loads.force_z))],
        ),
        figure(
            "fig15-pitch-moments",
            "Figure 15: pitch moments the mechanism holds",
            pitch_axis,
            "moment / N·m",
            vec![
                series("M_A1", by_pitch(&|a| a.joints[0].loads.pitch_moment_front)),
                series("M_A2", by_pitch(&|a| a.joints[0].loads.pitch_moment_rear)),
            ],
        ),
        figure(
            "fig16-unloaded-wheels",
            "Figure 16: unloaded road wheels",
            pitch_axis,
            "wheels per side",
            vec![
                series(
                    "k1 (front)",
                    by_pitch(&|a| a.units[0].unloaded_wheels as f64),
                ),
                series(
                    "k2 (rear)",
                    by_pitch(&|a| a.units[1].unloaded_wheels as f64),
                ),
            ],
        ),
        figure(
            "fig17-end-wheel-loads",
            "Figure 17: first and last road-wheel loads",
            pitch_axis,
            "load per side / N",
            vec![
                series("q11", by_pitch(&|a| a.units[0].wheels[0].load)),
                series("q1n", by_pitch(&|a| a.units[0].wheels[n1].load)),
                series("q21", by_pitch(&|a| a.units[1].wheels[0].load)),
                series("q2n", by_pitch(&|a| a.units[1].wheels[n2].load)),
            ],
        ),
        figure(
            "fig18-contact-length",
            "Figure 18: track–ground contact length",
            pitch_axis,
            "L / mm",
            vec![
                series("L1 (front)", by_pitch(&|a| a.units[0].contact_length * MM)),
                series("L2 (rear)", by_pitch(&|a| a.units[1].contact_length * MM)),
            ],
        ),
        figure(
            "fig20-key-heights",
            "Figure 20: key-point heights above the ground",
            pitch_axis,
            "height / mm",
            vec![
                series("h_s1", by_pitch(&|a| a.units[0].sprocket_height() * MM)),
                series("h_I1", by_pitch(&|a| a.units[0].idler_height() * MM)),
                series("h_s2", by_pitch(&|a| a.units[1].sprocket_height() * MM)),
                series("h_I2", by_pitch(&|a| a.units[1].idler_height() * MM)),
                series("h_Amin", by_pitch(&|a| a.lowest_hitch_height() * MM)),
            ],
        ),
    ]
}

fn pressure_series(
    vehicle: &Vehicle,
    attitude: &StaticAttitude,
    unit: usize,
    model: PressureModel,
    label: &str,
) -> Option<Series> {
    let grounded = attitude.units[unit].grounded_wheels();
    let p = Pressure::from_wheels(model, vehicle.track().width, &grounded).ok()?;
    Some(series(
        label,
        p.samples(121)
            .into_iter()
            .map(|(x, v)| (x * MM, v * 1e-3))
            .collect(),
    ))
}

/// Every figure for `vehicle`.
pub fn vehicle_figures(vehicle: &Vehicle) -> Result<Vec<Figure>, ReportError> {
    let (low, high) = common_stroke_change_range(vehicle.joints());
    let count = 400;
    let changes: Vec<f64> = by_count(low, high, count).collect();
    let attitudes = sweep_common(vehicle, &changes)
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    let sweep: Vec<(f64, StaticAttitude)> = changes.into_iter().zip(attitudes).collect();
    let mut figures = static_figures(vehicle, &sweep);

    // Figures 7 and 21: pressure under the front unit in a few attitudes.
    let solver = atv_dynamics::StaticSolver::new(vehicle);
    let mut fig7 = Vec::new();
    for change in [-10.0, -26.0] {
        let a = solver.solve_common(change / MM)?;
        for (model, name) in [
            (PressureModel::Linear, "linear"),
            (PressureModel::Quadratic, "quadratic"),
        ] {
            if let Some(s) =
                pressure_series(vehicle, &a, 0, model, &format!("{name}, Δs = {change} mm"))
            {
                fig7.push(s);
            }
        }
    }
    figures.push(figure(
        "fig07-pressure-laws",
        "Figure 7: linear and quadratic pressure, front track",
        "x from contact midpoint / mm",
        "pressure / kPa",
        fig7,
    ));
    let mut fig21 = Vec::new();
    for eta in [-3.0_f64, 0.0, 3.0] {
        let d = atv_dynamics::drive::stroke_change_for_unit_pitch(vehicle, 0, eta.to_radians())?;
        let a = solver.solve_common(d)?;
        for (unit, name) in [(0, "front"), (1, "rear")] {
            if let Some(s) = pressure_series(
                vehicle,
                &a,
                unit,
                PressureModel::Quadratic,
                &format!("{name}, η1 = {eta}°"),
            ) {
                fig21.push(s);
            }
        }
    }
    figures.push(figure(
        "fig21-pressure-attitudes",
        "Figure 21: quadratic pressure at η1 = −3°, 0°, 3°",
        "x from contact midpoint / mm",
        "pressure / kPa",
        fig21,
    ));

    // Figures 22-24: active mode, a = 0, v = 3 m/s, over η1 (strokes of ±8 mm).
    let drives: Vec<atv_dynamics::DriveState> = grid_by_step(-8.0, 8.0, 0.25)
        .map(|change| change / MM)
        .filter_map(|d| {
            solve_drive(
                vehicle,
                DriveMode::Active {
                    stroke_changes: vec![d, d],
                },
                DriveCondition {
                    speed: 3.0,
                    acceleration: 0.0,
                    pressure: PressureModel::Quadratic,
                },
            )
            .ok()
        })
        .collect();
    let over_eta = |f: &dyn Fn(&atv_dynamics::DriveState) -> Option<f64>| {
        drives
            .iter()
            .filter_map(|s| f(s).map(|v| (deg(s.units[0].pitch), v)))
            .collect::<Vec<_>>()
    };
    let pitch_axis = "front-unit pitch η1 / deg";
    figures.push(figure(
        "fig22-load-nonuniformity",
        "Figure 22: load non-uniformity log10(q_i1/q_in), v = 3 m/s",
        pitch_axis,
        "Q",
        vec![
            series("Q1 (front)", over_eta(&|s| s.tracks[0].load_nonuniformity)),
            series("Q2 (rear)", over_eta(&|s| s.tracks[1].load_nonuniformity)),
        ],
    ));
    figures.push(figure(
        "fig23-traction",
        "Figure 23: traction per track, v = 3 m/s",
        pitch_axis,
        "F_q / N",
        vec![
            series("F_q1 (front)", over_eta(&|s| Some(s.tracks[0].traction))),
            series("F_q2 (rear)", over_eta(&|s| Some(s.tracks[1].traction))),
        ],
    ));
    figures.push(figure(
        "fig24-coupling-forces",
        "Figure 24: coupling forces, v = 3 m/s",
        pitch_axis,
        "force / N",
        vec![
            series("F_A1x", over_eta(&|s| Some(s.joints[0].loads.force_x))),
            series("F_A1z", over_eta(&|s| Some(s.joints[0].loads.force_z))),
        ],
    ));

    // Figures 25-27: over the acceleration, four mechanism settings.
    let accelerations: Vec<f64> = grid_by_step(-5.0, 5.0, 0.1).collect();
    let mut modes = vec![
        ("locked", DriveMode::Locked),
        ("compliant", DriveMode::Compliant),
    ];
    for (name, angle) in [("active η = +3°", 3.0_f64), ("active η = −3°", -3.0)] {
        let d = stroke_change_for_relative_pitch(vehicle, 0, angle.to_radians())?;
        modes.push((
            name,
            DriveMode::Active {
                stroke_changes: vec![d, d],
            },
        ));
    }
    let runs: Vec<(&str, Vec<(f64, atv_dynamics::DriveState)>)> = modes
        .into_iter()
        .map(|(name, mode)| {
            let states = acceleration_sweep(
                vehicle,
                &mode,
                3.0,
                PressureModel::Quadratic,
                &accelerations,
            );
            let ok = accelerations
                .iter()
                .copied()
                .zip(states)
                .filter_map(|(a, s)| s.ok().map(|s| (a, s)))
                .collect();
            (name, ok)
        })
        .collect();
    let over_a = |f: &dyn Fn(&atv_dynamics::DriveState) -> Option<f64>| -> Vec<Series> {
        runs.iter()
            .map(|(name, states)| {
                series(
                    name,
                    states
                        .iter()
                        .filter_map(|(a, s)| f(s).map(|v| (*a, v)))
                        .collect(),
                )
            })
            .collect()
    };
    let accel_axis = "acceleration a / (m/s²)";
    figures.push(figure(
        "fig25-pitch-vs-acceleration",
        "Figure 25: front-unit pitch while accelerating, v = 3 m/s",
        accel_axis,
        "η1 / deg",
        over_a(&|s| Some(deg(s.units[0].pitch))),
    ));
    figures.push(figure(
        "fig26-nonuniformity-vs-acceleration",
        "Figure 26: front-track load non-uniformity Q1",
        accel_axis,
        "Q1",
        over_a(&|s| s.tracks[0].load_nonuniformity),
    ));
    figures.push(figure(
        "fig27-coupling-vs-acceleration",
        "Figure 27: longitudinal coupling force F_A1x",
        accel_axis,
        "F_A1x / N",
        over_a(&|s| Some(s.joints[0].loads.force_x)),
    ));

    // Figures 29-30: the 400 mm wall plan as the paper plans it, every phase's key stroke
    // at its end (skipped for a vehicle that cannot climb it); `atv plan` holds phase 3's
    // stroke from t2 (docs/model.md).
    if let Ok(plan) = plan_wall_crossing(
        vehicle,
        &PlanRequest::paper(0.4).with_knots(atv_planning::Knots::Paper),
    ) {
        let t = |f: &dyn Fn(&atv_planning::plan::Sample) -> f64| {
            plan.trajectory
                .iter()
                .map(|s| (s.time, f(s)))
                .collect::<Vec<_>>()
        };
        figures.push(figure(
            "fig29-plan-stroke",
            "Figure 29: cylinder stroke change, 400 mm wall",
            "time / s",
            "stroke change / mm",
            vec![series("Δs (PCHIP)", t(&|s| s.stroke_changes[0] * MM))],
        ));
        figures.push(figure(
            "fig30-plan-sprocket",
            "Figure 30: sprocket speed, 400 mm wall",
            "time / s",
            "ω / (rad/s)",
            vec![series("ω (PCHIP)", t(&|s| s.sprocket_speed))],
        ));
    }
    Ok(figures)
}

/// The histories of a simulated crossing (`atv cross --svg`): every unit's pitch, the
/// smallest clearance and the friction needed against that available, each against the
/// position, stacked in one SVG document.
///
/// # Errors
///
/// [`ReportError::Model`] for a crossing without samples.
pub fn crossing_histories(
    crossing: &atv_planning::Crossing,
    title: &str,
) -> Result<String, ReportError> {
    let samples = &crossing.samples;
    let units = samples
        .first()
        .map_or(0, |s| s.attitude.attitude.units.len());
    let at = |f: &dyn Fn(&atv_planning::CrossSample) -> f64| -> Vec<(f64, f64)> {
        samples.iter().map(|s| (s.position * MM, f(s))).collect()
    };
    let pitches = (0..units)
        .map(|i| {
            series(
                &format!("unit {} pitch", i + 1),
                at(&|s| s.attitude.attitude.units[i].pitch.to_degrees()),
            )
        })
        .collect();
    let verdict = match &crossing.failure {
        None => "crosses".to_string(),
        Some(f) => format!("fails at {:.0} mm", f.position * MM),
    };
    let figures = [
        figure(
            "cross-pitch",
            &format!("{title}: unit pitch ({verdict})"),
            "position (mm)",
            "pitch (deg)",
            pitches,
        ),
        figure(
            "cross-clearance",
            "smallest clearance to the terrain",
            "position (mm)",
            "clearance (mm)",
            vec![series(
                "min clearance",
                at(&|s| s.attitude.clearance.distance * MM),
            )],
        ),
        figure(
            "cross-friction",
            "friction coefficient needed and available",
            "position (mm)",
            "coefficient (-)",
            vec![
                series("required", at(&|s| s.required_friction)),
                series("available", at(&|s| s.available_friction)),
            ],
        ),
    ];
    let mut parts = Vec::new();
    for figure in &figures {
        parts.push(svg(figure)?);
    }
    // Each chart is a whole SVG document of FIGURE_SIZE; nest them one under the other.
    let (width, height) = FIGURE_SIZE;
    let total = height as usize * parts.len();
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{total}\" viewBox=\"0 0 {width} {total}\">\n"
    );
    for (index, part) in parts.iter().enumerate() {
        let body = part.trim_start_matches(|c| c != '<');
        let body = if body.starts_with("<?xml") {
            body.split_once("?>")
                .map_or(body, |(_, rest)| rest.trim_start())
        } else {
            body
        };
        let y = height as usize * index;
        out.push_str(&body.replacen("<svg ", &format!("<svg y=\"{y}\" "), 1));
        out.push('\n');
    }
    out.push_str("</svg>\n");
    Ok(out)
}

/// A wall plan replayed on its wall (`atv_planning::replay_wall_plan`): the front unit's
/// pitch against the travel of p_11, as simulated on the wall and as the plan computed it
/// on its key states (the paper's Figure 32, model curve), in the figures' one style.
/// The replay's curve ends where the crossing fails, if it does (said in the title).
///
/// # Errors
///
/// [`ReportError::Model`] for a replay without samples, or a plan or replay without units.
pub fn plan_replay_pitch(
    plan: &atv_planning::Plan,
    replay: &atv_planning::Crossing,
    title: &str,
) -> Result<String, ReportError> {
    let first = replay
        .samples
        .first()
        .ok_or_else(|| ReportError::Model("the replay has no samples".to_string()))?;
    if first.attitude.attitude.units.is_empty() || plan.trajectory.is_empty() {
        return Err(ReportError::Model(
            "a replay needs a plan and a crossing with units".to_string(),
        ));
    }
    // The replay's positions are its leading edge's, moved by the travel of p_11: the
    // first sample is at travel 0, as the plan's first sample is.
    let start = first.position;
    let replayed = replay
        .samples
        .iter()
        .map(|s| {
            (
                (s.position - start) * MM,
                deg(s.attitude.attitude.units[0].pitch),
            )
        })
        .collect();
    let planned = plan
        .trajectory
        .iter()
        .filter_map(|s| s.unit_pitches.first().map(|&p| (s.position * MM, deg(p))))
        .collect();
    let verdict = match &replay.failure {
        None => "crosses".to_string(),
        Some(f) => format!("replay fails at {:.0} mm", (f.position - start) * MM),
    };
    svg(&figure(
        "plan-replay-pitch",
        &format!("{title}: front unit pitch ({verdict})"),
        "travel of p11 (mm)",
        "η1 (deg)",
        vec![
            series("replayed on the wall", replayed),
            series("planned (key states)", planned),
        ],
    ))
}

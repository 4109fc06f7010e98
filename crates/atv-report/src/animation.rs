//! An animated crossing: one self-contained HTML page with a side view per instant (inline
//! SVG frames, drawn as [`crate::drawing`] draws a pose), a time slider, play / pause, and
//! histories plotted beside the drawing with the current instant marked. The page loads
//! nothing: no scripts, fonts or styles from anywhere else, so it opens without a network.
//!
//! [`Animation`] is any crossing — frames of solved attitudes placed over a ground, and
//! histories with one value per frame; [`plan_animation`] makes one from a wall plan,
//! [`crossing_animation`] from a simulated crossing over a terrain; [`write_html`] streams
//! the page to a [`std::io::Write`] one frame at a time.
//!
//! The page's script marks the document when it has set up (`data-ready="true"` and
//! `data-frames` on `<html>`, `data-error` if anything threw), and with `#selftest` in the
//! address it steps through every frame, plays for a second and pauses
//! (`data-selftest="passed"`, `data-played-s`): what a headless browser checks. `#t=SECONDS` in the address
//! opens it at that instant.
//!
//! ```
//! use atv_report::animation::{Animation, Frame, History, HistoryUnit, write_html};
//! use atv_dynamics::StaticSolver;
//! use atv_vehicle::Vehicle;
//!
//! let vehicle = Vehicle::paper();
//! let solver = StaticSolver::new(&vehicle);
//! let changes = [0.0, -0.01, -0.02];
//! let frames = changes
//!     .iter()
//!     .enumerate()
//!     .map(|(i, &c)| Frame {
//!         time: i as f64,
//!         origin_x: 0.0,
//!         attitude: solver.solve_common(c).unwrap(),
//!         label: format!("stroke change {:+.0} mm", c * 1e3),
//!     })
//!     .collect::<Vec<_>>();
//! let pitch = History {
//!     name: "front unit pitch".to_string(),
//!     unit: HistoryUnit::Radian,
//!     values: frames.iter().map(|f| Some(f.attitude.units[0].pitch)).collect(),
//! };
//! let animation = Animation {
//!     title: "pitching up in place".to_string(),
//!     ground: Vec::new(),
//!     frames,
//!     histories: vec![pitch],
//! };
//! let mut page = Vec::new();
//! write_html(&vehicle, &animation, &mut page)?;
//! assert!(String::from_utf8(page).unwrap().contains("data-frames"));
//! # Ok::<(), atv_report::animation::AnimationError>(())
//! ```

use std::io::{self, Write};

use atv_dynamics::{SolveError, StaticAttitude, sweep_strokes};
use atv_kinematics::Point;
use atv_planning::Plan;
use atv_vehicle::Vehicle;
use thiserror::Error;

use crate::drawing::{Parts, WallScene, clip_ground, escape, polygon, vehicle_parts};

const MM: f64 = 1e3;

/// One instant of a crossing.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Time, s (frames in order: never earlier than the frame before).
    pub time: f64,
    /// Where the attitude's frame origin stands on the animation's ground: the ground x
    /// (m) of the attitude's x = 0 (`atv_dynamics::TerrainAttitude::origin_x` on a
    /// terrain).
    pub origin_x: f64,
    /// The solved attitude, in its own frame.
    pub attitude: StaticAttitude,
    /// A caption drawn with the frame (escaped), e.g. the phase under way.
    pub label: String,
}

/// The unit of a [`History`]'s values, which are SI; each is shown in the unit its
/// display name says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum HistoryUnit {
    /// rad, shown in degrees.
    Radian,
    /// m, shown in millimetres.
    Metre,
    /// N.
    Newton,
    /// N·m.
    NewtonMetre,
    /// A pure number (a ratio, a friction coefficient), shown as it is.
    Ratio,
}

impl HistoryUnit {
    /// The unit shown ("" for a pure number) and the factor from SI to it.
    pub fn display(self) -> (&'static str, f64) {
        match self {
            HistoryUnit::Radian => ("deg", 180.0 / std::f64::consts::PI),
            HistoryUnit::Metre => ("mm", MM),
            HistoryUnit::Newton => ("N", 1.0),
            HistoryUnit::NewtonMetre => ("N·m", 1.0),
            HistoryUnit::Ratio => ("", 1.0),
        }
    }
}

/// One quantity over the crossing, plotted beside the drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    /// What it is, e.g. "front unit pitch" (escaped; the unit is added).
    pub name: String,
    /// The unit of `values`.
    pub unit: HistoryUnit,
    /// One value per frame, SI; `None` where the quantity does not exist (a gap).
    pub values: Vec<Option<f64>>,
}

/// A crossing to animate.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    /// The page's title and heading (escaped).
    pub title: String,
    /// The ground as a polyline of (x, z) points, m, left to right, flat beyond its ends;
    /// empty for level ground at z = 0.
    pub ground: Vec<Point>,
    /// The instants, in time order.
    pub frames: Vec<Frame>,
    /// The histories, one value per frame each.
    pub histories: Vec<History>,
}

/// Why an animation cannot be made or written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum AnimationError {
    /// Nothing to animate.
    #[error("the animation has no frames")]
    NoFrames,
    /// A frame time that is not finite or earlier than the one before.
    #[error("frame {index}: time {time} s is not finite or is earlier than the frame before")]
    FrameTime {
        /// Frame index, 0-based.
        index: usize,
        /// Its time, s.
        time: f64,
    },
    /// A frame whose origin is not finite.
    #[error("frame {index}: origin_x {origin_x} m is not finite")]
    FrameOrigin {
        /// Frame index, 0-based.
        index: usize,
        /// Its origin, m.
        origin_x: f64,
    },
    /// A frame's attitude is not one of this vehicle.
    #[error(
        "frame {index}: the attitude has {units} units and {joints} joints; the vehicle has {vehicle_units} and {vehicle_joints}"
    )]
    FrameVehicle {
        /// Frame index, 0-based.
        index: usize,
        /// Units in the attitude.
        units: usize,
        /// Joints in the attitude.
        joints: usize,
        /// Units of the vehicle.
        vehicle_units: usize,
        /// Joints of the vehicle.
        vehicle_joints: usize,
    },
    /// A history without one value per frame, or with a value that is not finite.
    #[error("history `{name}`: {problem}")]
    History {
        /// Its name.
        name: String,
        /// What is wrong.
        problem: String,
    },
    /// A ground point that is not finite or runs backwards.
    #[error("ground point {index}: not finite, or left of the point before")]
    Ground {
        /// Point index, 0-based.
        index: usize,
    },
    /// A plan sample's attitude could not be solved again.
    #[error("plan sample at t = {time:.3} s: {source}")]
    Sample {
        /// Its time, s.
        time: f64,
        /// Why.
        source: SolveError,
    },
    /// The plan's level start at mid-stroke could not be solved.
    #[error("the level attitude at mid-stroke, where the plan starts: {0}")]
    Start(SolveError),
    /// The writer failed.
    #[error("writing the animation: {0}")]
    Write(#[from] io::Error),
}

impl Animation {
    /// Checks what [`write_html`] relies on: frames in time order with finite origins,
    /// every attitude one of `vehicle`, one finite value (or gap) per frame in every
    /// history, a finite ground running left to right.
    ///
    /// # Errors
    ///
    /// The first problem found, as an [`AnimationError`].
    pub fn validate(&self, vehicle: &Vehicle) -> Result<(), AnimationError> {
        if self.frames.is_empty() {
            return Err(AnimationError::NoFrames);
        }
        let mut previous = f64::NEG_INFINITY;
        for (index, frame) in self.frames.iter().enumerate() {
            if !frame.time.is_finite() || frame.time < previous {
                return Err(AnimationError::FrameTime {
                    index,
                    time: frame.time,
                });
            }
            previous = frame.time;
            if !frame.origin_x.is_finite() {
                return Err(AnimationError::FrameOrigin {
                    index,
                    origin_x: frame.origin_x,
                });
            }
            let (units, joints) = (frame.attitude.units.len(), frame.attitude.joints.len());
            if units != vehicle.unit_count() || joints != vehicle.joints().len() {
                return Err(AnimationError::FrameVehicle {
                    index,
                    units,
                    joints,
                    vehicle_units: vehicle.unit_count(),
                    vehicle_joints: vehicle.joints().len(),
                });
            }
        }
        for history in &self.histories {
            let problem = if history.values.len() != self.frames.len() {
                Some(format!(
                    "{} values for {} frames",
                    history.values.len(),
                    self.frames.len()
                ))
            } else {
                history
                    .values
                    .iter()
                    .position(|v| v.is_some_and(|v| !v.is_finite()))
                    .map(|index| format!("value {index} is not finite"))
            };
            if let Some(problem) = problem {
                return Err(AnimationError::History {
                    name: history.name.clone(),
                    problem,
                });
            }
        }
        for (index, pair) in self.ground.windows(2).enumerate() {
            if pair[1].x < pair[0].x {
                return Err(AnimationError::Ground { index: index + 1 });
            }
        }
        if let Some(index) = self
            .ground
            .iter()
            .position(|p| !p.x.is_finite() || !p.y.is_finite())
        {
            return Err(AnimationError::Ground { index });
        }
        Ok(())
    }
}

/// A wall plan animated: a frame at every trajectory sample (the attitude at the sample's
/// interpolated strokes, solved on level ground as the plan's checks solve it), over the
/// wall drawn where the plan's timing puts it (as [`crate::drawing::key_states`] does), with
/// the histories of every unit's pitch, every cylinder's stroke change and, while a
/// crossing phase is under way, the height of its governing point (sprocket, idler or
/// lowest hitch centre) above the wall top, the clearance the key-state rule asks to reach
/// by the phase's end.
///
/// # Errors
///
/// [`AnimationError::Start`] when the vehicle has no level attitude at mid-stroke,
/// [`AnimationError::Sample`] when a sample's attitude cannot be solved.
pub fn plan_animation(vehicle: &Vehicle, plan: &Plan) -> Result<Animation, AnimationError> {
    let scene = WallScene::of(vehicle, plan).map_err(AnimationError::Start)?;
    let request = &plan.request;
    let strokes: Vec<&[f64]> = plan
        .trajectory
        .iter()
        .map(|s| s.stroke_changes.as_slice())
        .collect();
    let mut frames = Vec::with_capacity(plan.trajectory.len());
    let mut clearance = Vec::with_capacity(plan.trajectory.len());
    for (sample, attitude) in plan.trajectory.iter().zip(sweep_strokes(vehicle, &strokes)) {
        let attitude = attitude.map_err(|source| AnimationError::Sample {
            time: sample.time,
            source,
        })?;
        // The phase under way: the first that has not ended (the last one at the end).
        let phase = plan
            .phases
            .iter()
            .find(|p| sample.time <= p.end)
            .or(plan.phases.last());
        clearance.push(
            phase
                .and_then(|p| p.governing)
                .map(|g| g.height(&attitude) - request.wall_height),
        );
        frames.push(Frame {
            time: sample.time,
            origin_x: scene.origin_x(&attitude, sample.position),
            label: match phase {
                Some(p) => format!("phase {}: {}", p.number, p.name),
                None => String::new(),
            },
            attitude,
        });
    }
    let mut histories: Vec<History> = (0..vehicle.unit_count())
        .map(|u| History {
            name: format!("unit {} pitch η{}", u + 1, u + 1),
            unit: HistoryUnit::Radian,
            values: plan
                .trajectory
                .iter()
                .map(|s| Some(s.unit_pitches[u]))
                .collect(),
        })
        .collect();
    for c in 0..vehicle.cylinder_count() {
        histories.push(History {
            name: format!(
                "joint {} {} cylinder stroke change",
                c / 2 + 1,
                if c % 2 == 0 { "front" } else { "rear" }
            ),
            unit: HistoryUnit::Metre,
            values: plan
                .trajectory
                .iter()
                .map(|s| Some(s.stroke_changes[c]))
                .collect(),
        });
    }
    histories.push(History {
        name: "governing point above the wall top".to_string(),
        unit: HistoryUnit::Metre,
        values: clearance,
    });
    Ok(Animation {
        title: format!(
            "{}: crossing a {:.0} mm wall ({} plan, {:.3} s), each instant solved on level ground as the plan's checks are",
            vehicle.name(),
            request.wall_height * MM,
            request.timing.name(),
            plan.total_duration()
        ),
        ground: scene.ground(),
        frames,
        histories,
    })
}

/// A simulated crossing over `terrain` animated (`atv cross`): a frame at every sample, the
/// attitude on the terrain where the simulation placed it, and the histories of every
/// unit's pitch, every cylinder's stroke change, the smallest clearance to the terrain
/// (away from the contacts) and the friction coefficient the contacts need against the
/// least one offers. A crossing that fails says why under its last frame.
pub fn crossing_animation(
    vehicle: &Vehicle,
    terrain: &atv_terrain::Profile,
    crossing: &atv_planning::Crossing,
) -> Animation {
    let samples = &crossing.samples;
    let last = samples.len().saturating_sub(1);
    let frames = samples
        .iter()
        .enumerate()
        .map(|(index, s)| Frame {
            time: s.time,
            origin_x: s.attitude.origin_x,
            attitude: s.attitude.attitude.clone(),
            label: match (&crossing.failure, index == last) {
                (Some(failure), true) => format!(
                    "at {:.0} mm; next, at {:.0} mm: {}",
                    s.position * MM,
                    failure.position * MM,
                    failure.reason
                ),
                _ => format!("at {:.0} mm", s.position * MM),
            },
        })
        .collect();
    let history = |name: String,
                   unit: HistoryUnit,
                   value: &dyn Fn(&atv_planning::CrossSample) -> f64| History {
        name,
        unit,
        values: samples.iter().map(|s| Some(value(s))).collect(),
    };
    let mut histories: Vec<History> = (0..vehicle.unit_count())
        .map(|u| {
            history(
                format!("unit {} pitch η{}", u + 1, u + 1),
                HistoryUnit::Radian,
                &|s| s.attitude.attitude.units[u].pitch,
            )
        })
        .collect();
    for c in 0..vehicle.cylinder_count() {
        histories.push(history(
            format!(
                "joint {} {} cylinder stroke change",
                c / 2 + 1,
                if c % 2 == 0 { "front" } else { "rear" }
            ),
            HistoryUnit::Metre,
            &|s| s.stroke_changes[c],
        ));
    }
    histories.push(history(
        "clearance to the terrain".to_string(),
        HistoryUnit::Metre,
        &|s| s.attitude.clearance.distance,
    ));
    histories.push(history(
        "friction coefficient required".to_string(),
        HistoryUnit::Ratio,
        &|s| s.required_friction,
    ));
    histories.push(history(
        "friction coefficient available".to_string(),
        HistoryUnit::Ratio,
        &|s| s.available_friction,
    ));
    Animation {
        title: format!(
            "{}: crossing `{}`{}",
            vehicle.name(),
            terrain.name(),
            match &crossing.failure {
                None => ", crosses".to_string(),
                Some(failure) => format!(
                    ", stops at {:.0} mm ({})",
                    failure.position * MM,
                    failure.reason
                ),
            }
        ),
        ground: terrain.points().to_vec(),
        frames,
        histories,
    }
}

/// The view every frame shares, m: a window of the same size for all (half as long again
/// as the vehicle at its longest, or the whole crossing if that is shorter), so the
/// drawing keeps its scale and pans with the vehicle.
struct View {
    width: f64,
    bottom: f64,
    top: f64,
    /// The scene's left and right ends.
    scene: (f64, f64),
}

const MARGIN: f64 = 0.15;

impl View {
    fn of(vehicle: &Vehicle, animation: &Animation) -> View {
        let mut scene = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut bottom, mut top) = (-0.05_f64, f64::NEG_INFINITY);
        let mut widest: f64 = 0.0;
        for frame in &animation.frames {
            let (left, right) = Self::extent(vehicle, frame, &mut bottom, &mut top);
            scene = (scene.0.min(left), scene.1.max(right));
            widest = widest.max(right - left);
        }
        let scene = (scene.0 - MARGIN, scene.1 + MARGIN);
        for p in clip_ground(&animation.ground, scene.0, scene.1) {
            bottom = bottom.min(p.y);
            top = top.max(p.y);
        }
        View {
            width: (scene.1 - scene.0).min(1.5 * widest + 2.0 * MARGIN),
            bottom: bottom - MARGIN,
            top: top + MARGIN,
            scene,
        }
    }

    /// A frame's vehicle's left and right ends on the ground (m), widening `bottom`, `top`.
    fn extent(vehicle: &Vehicle, frame: &Frame, bottom: &mut f64, top: &mut f64) -> (f64, f64) {
        let Parts { extent, .. } = vehicle_parts(vehicle, &frame.attitude, false);
        let mut ends = (f64::INFINITY, f64::NEG_INFINITY);
        for p in &extent {
            ends = (ends.0.min(p.x), ends.1.max(p.x));
            *bottom = bottom.min(p.y);
            *top = top.max(p.y);
        }
        (ends.0 + frame.origin_x, ends.1 + frame.origin_x)
    }

    /// The left end of the window around a vehicle spanning `left`–`right`.
    fn left_for(&self, left: f64, right: f64) -> f64 {
        let centred = 0.5 * (left + right) - 0.5 * self.width;
        centred.clamp(self.scene.0, (self.scene.1 - self.width).max(self.scene.0))
    }
}

/// A plot's size in its own coordinates (px) and its plotting box.
const PLOT: (f64, f64) = (560.0, 150.0);
const PLOT_BOX: (f64, f64, f64, f64) = (64.0, 548.0, 26.0, 128.0); // left, right, top, bottom

/// Writes `animation` of `vehicle` as one self-contained HTML page to `out`, a frame at a
/// time (nothing is written when [`Animation::validate`] fails).
///
/// # Errors
///
/// [`Animation::validate`]'s, then [`AnimationError::Write`] when `out` fails.
pub fn write_html(
    vehicle: &Vehicle,
    animation: &Animation,
    mut out: impl Write,
) -> Result<(), AnimationError> {
    animation.validate(vehicle)?;
    let view = View::of(vehicle, animation);
    let title = escape(&animation.title);
    let count = animation.frames.len();
    write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{title}</h1>\n\
         <p class=\"key\">Side view to scale (mm). Wheels: grey hanging free, blue on the torsion bar, red on the bump stop; \
         green: the pitch cylinders; crossed circles: centres of mass. Histories on the right, the current instant marked.</p>\n\
         <div id=\"controls\"><button id=\"play\" type=\"button\">Play</button>\
         <input id=\"slider\" type=\"range\" min=\"0\" max=\"{}\" step=\"1\" value=\"0\" aria-label=\"frame\">\
         <span id=\"clock\">t = {:.3} s</span>\
         <label>speed <select id=\"speed\"><option value=\"0.25\">0.25×</option><option value=\"0.5\">0.5×</option>\
         <option value=\"1\" selected>1×</option><option value=\"2\">2×</option><option value=\"4\">4×</option></select></label></div>\n\
         <div id=\"main\">\n<div id=\"drawing\">\n",
        count - 1,
        animation.frames[0].time
    )?;
    let height_mm = (view.top - view.bottom) * MM;
    // Captions a fiftieth of the view wide per letter or so, whatever the scale.
    let font = (view.width * MM / 70.0).max(20.0);
    for (index, frame) in animation.frames.iter().enumerate() {
        let Parts { svg, extent } = vehicle_parts(vehicle, &frame.attitude, false);
        let (low, high) = extent
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p.x), h.max(p.x))
            });
        let left = view.left_for(low + frame.origin_x, high + frame.origin_x);
        let right = left + view.width;
        let ground = clip_ground(&animation.ground, left, right);
        let mut fill = ground.clone();
        fill.push(Point::new(right, view.bottom));
        fill.push(Point::new(left, view.bottom));
        write!(
            out,
            "<svg class=\"frame{}\" id=\"frame-{index}\" data-time-s=\"{:.6}\" data-origin-x-mm=\"{:.3}\" viewBox=\"{:.3} {:.3} {:.3} {height_mm:.3}\" role=\"img\">\n\
             <polygon data-part=\"ground\" points=\"{}\" fill=\"#d5c4a1\" stroke=\"#6b5b3e\" stroke-width=\"4\"/>\n\
             <text x=\"{:.3}\" y=\"{:.3}\" font-size=\"{:.0}\">t = {:.3} s   {}</text>\n\
             <g transform=\"translate({:.3} 0)\">\n{svg}</g>\n</svg>\n",
            if index == 0 { " current" } else { "" },
            frame.time,
            frame.origin_x * MM,
            left * MM,
            -view.top * MM,
            view.width * MM,
            polygon(&fill),
            left * MM + 20.0,
            -view.top * MM + 1.25 * font,
            font,
            frame.time,
            escape(&frame.label),
            frame.origin_x * MM,
        )?;
    }
    out.write_all(b"</div>\n<div id=\"histories\">\n")?;
    let times: Vec<f64> = animation.frames.iter().map(|f| f.time).collect();
    for history in &animation.histories {
        write_history(&mut out, history, &times)?;
    }
    write!(
        out,
        "</div>\n</div>\n<script>{SCRIPT}</script>\n</body>\n</html>\n"
    )?;
    out.flush()?;
    Ok(())
}

/// One history as a small SVG plot with a cursor, and a readout of the current value.
fn write_history(out: &mut impl Write, history: &History, times: &[f64]) -> io::Result<()> {
    let (unit, scale) = history.unit.display();
    let shown: Vec<Option<f64>> = history
        .values
        .iter()
        .map(|v| v.map(|v| v * scale))
        .collect();
    let (mut low, mut high) = shown
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    if !low.is_finite() {
        (low, high) = (0.0, 1.0);
    }
    if high - low < 1e-9 * (1.0 + low.abs()) {
        (low, high) = (low - 1.0, high + 1.0);
    }
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let (left, right, top, bottom) = PLOT_BOX;
    let x = |t: f64| {
        if t1 > t0 {
            left + (t - t0) / (t1 - t0) * (right - left)
        } else {
            left
        }
    };
    let y = |v: f64| bottom - (v - low) / (high - low) * (bottom - top);
    let name = escape(&history.name);
    let label = if unit.is_empty() {
        name.clone()
    } else {
        format!("{name}, {unit}")
    };
    let values: Vec<String> = shown
        .iter()
        .map(|v| v.map_or_else(|| "-".to_string(), |v| format!("{v:.3}")))
        .collect();
    write!(
        out,
        "<figure class=\"history\" data-name=\"{name}\" data-unit=\"{unit}\" data-values=\"{}\">\n\
         <svg class=\"plot\" viewBox=\"0 0 {} {}\" data-t0=\"{t0:.6}\" data-t1=\"{t1:.6}\" data-x0=\"{left}\" data-x1=\"{right}\" \
         data-v0=\"{low:.6}\" data-v1=\"{high:.6}\" data-y0=\"{bottom}\" data-y1=\"{top}\">\n\
         <text x=\"{left}\" y=\"16\" font-size=\"14\">{label}</text>\n\
         <rect x=\"{left}\" y=\"{top}\" width=\"{}\" height=\"{}\" fill=\"#fafafa\" stroke=\"#999\"/>\n\
         <text x=\"{}\" y=\"{}\" font-size=\"12\" text-anchor=\"end\">{:.3}</text>\n\
         <text x=\"{}\" y=\"{}\" font-size=\"12\" text-anchor=\"end\">{:.3}</text>\n\
         <text x=\"{left}\" y=\"{}\" font-size=\"12\">{t0:.2} s</text>\n\
         <text x=\"{right}\" y=\"{}\" font-size=\"12\" text-anchor=\"end\">{t1:.2} s</text>\n",
        values.join(" "),
        PLOT.0,
        PLOT.1,
        right - left,
        bottom - top,
        left - 4.0,
        top + 10.0,
        high,
        left - 4.0,
        bottom,
        low,
        bottom + 16.0,
        bottom + 16.0,
    )?;
    if low < 0.0 && high > 0.0 {
        writeln!(
            out,
            "<line x1=\"{left}\" y1=\"{0:.2}\" x2=\"{right}\" y2=\"{0:.2}\" stroke=\"#bbb\" stroke-dasharray=\"4 3\"/>",
            y(0.0)
        )?;
    }
    // One polyline per stretch without gaps.
    let mut stretch: Vec<String> = Vec::new();
    fn flush(stretch: &mut Vec<String>, out: &mut dyn Write) -> io::Result<()> {
        if !stretch.is_empty() {
            writeln!(
                out,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"#2f6db5\" stroke-width=\"1.5\"/>",
                stretch.join(" ")
            )?;
            stretch.clear();
        }
        Ok(())
    }
    for (&t, v) in times.iter().zip(&shown) {
        match v {
            Some(v) => stretch.push(format!("{:.2},{:.2}", x(t), y(*v))),
            None => flush(&mut stretch, &mut *out)?,
        }
    }
    flush(&mut stretch, &mut *out)?;
    let first = shown[0];
    write!(
        out,
        "<line class=\"cursor\" x1=\"{0:.2}\" y1=\"{top}\" x2=\"{0:.2}\" y2=\"{bottom}\" stroke=\"#c0392b\" stroke-width=\"1.5\"/>\n\
         <circle class=\"dot\" cx=\"{0:.2}\" cy=\"{1:.2}\" r=\"3.5\" fill=\"#c0392b\"{2}/>\n</svg>\n\
         <figcaption>{label}: <span class=\"value\">{3}</span></figcaption>\n</figure>\n",
        x(t0),
        first.map_or(top, y),
        if first.is_none() {
            " visibility=\"hidden\""
        } else {
            ""
        },
        values[0],
    )
}

const STYLE: &str = "
body { font-family: sans-serif; margin: 12px; }
h1 { font-size: 18px; font-weight: normal; }
.key { font-size: 13px; color: #444; }
#controls { display: flex; gap: 12px; align-items: center; padding: 8px 0; position: sticky; top: 0; background: #fff; z-index: 1; }
#slider { flex: 1; }
#clock { font-family: monospace; min-width: 10em; }
#main { display: flex; gap: 16px; align-items: flex-start; }
#drawing { flex: 3; min-width: 0; }
#drawing { position: sticky; top: 48px; }
#histories { flex: 2; min-width: 0; }
svg.frame { display: none; width: 100%; height: auto; }
svg.frame.current { display: block; }
figure.history { margin: 0 0 6px 0; }
svg.plot { width: 100%; height: auto; display: block; }
figcaption { font-size: 12px; font-family: monospace; }
";

/// The page's script: the slider, play / pause, the histories' cursors, the marks a
/// headless browser checks.
const SCRIPT: &str = include_str!("animation.js");

#[cfg(test)]
mod tests {
    use super::*;
    use atv_planning::{PlanRequest, plan_wall_crossing};

    fn page(vehicle: &Vehicle, animation: &Animation) -> String {
        let mut out = Vec::new();
        write_html(vehicle, animation, &mut out).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn a_plan_is_animated_at_its_samples_over_its_wall() {
        let vehicle = Vehicle::paper();
        let mut request = PlanRequest::paper(0.4);
        request.sample_step = 0.1;
        let plan = plan_wall_crossing(&vehicle, &request).unwrap();
        let animation = plan_animation(&vehicle, &plan).unwrap();
        assert_eq!(animation.frames.len(), plan.trajectory.len());
        // Two pitches, two stroke changes, the clearance.
        assert_eq!(animation.histories.len(), 5);
        for (frame, sample) in animation.frames.iter().zip(&plan.trajectory) {
            assert!((frame.time - sample.time).abs() < 1e-15);
            // The frame's attitude is the plan's: the same pitches the plan checked.
            for (unit, pitch) in frame.attitude.units.iter().zip(&sample.unit_pitches) {
                assert!((unit.pitch - pitch).abs() < 1e-12);
            }
            // p_11 stands where the plan's path puts it.
            let p11 = frame.attitude.units[0].wheels[0].pivot.x + frame.origin_x;
            let start = animation.frames[0].attitude.units[0].wheels[0].pivot.x
                + animation.frames[0].origin_x;
            assert!((p11 - start - sample.position).abs() < 1e-12);
        }
        // The governing point clears the wall top by the end of each crossing phase, and
        // the recovery has no governing point (a gap).
        let clearance = &animation.histories[4];
        for phase in &plan.phases {
            let end = plan
                .trajectory
                .iter()
                .rposition(|s| s.time <= phase.end)
                .unwrap();
            match phase.governing {
                Some(_) => {
                    let at_end = clearance.values[end].unwrap();
                    let key = phase.governing_height.unwrap() - request.wall_height;
                    assert!(at_end >= -1e-3, "phase {}: {at_end}", phase.number);
                    if (plan.trajectory[end].time - phase.end).abs() < 1e-9 {
                        assert!((at_end - key).abs() < 1e-9, "phase {}", phase.number);
                    }
                }
                None => assert_eq!(clearance.values[end], None),
            }
        }
        let html = page(&vehicle, &animation);
        assert_eq!(
            html.matches("<svg class=\"frame").count(),
            plan.trajectory.len()
        );
        assert_eq!(html.matches("<figure class=\"history\"").count(), 5);
        assert!(html.contains("svg class=\"frame current\" id=\"frame-0\""));
        // Self-contained: nothing fetched from anywhere.
        for needle in ["src=", "href=", "@import", "url(", "https:"] {
            assert!(!html.contains(needle), "{needle}");
        }
        assert!(html.trim_end().ends_with("</html>"));
    }

    #[test]
    fn a_crossing_is_animated_at_its_samples_on_its_terrain() {
        let vehicle = Vehicle::paper();
        let terrain =
            atv_terrain::load(include_str!("../../../fixtures/terrain/wall-400.json")).unwrap();
        let request = atv_planning::CrossRequest {
            start: 0.95,
            ..Default::default()
        };
        let schedule = atv_planning::Schedule::Fixed(vec![0.0; 2]);
        let crossing =
            atv_planning::simulate_crossing(&vehicle, &terrain, &schedule, &request).unwrap();
        // At neutral the sprocket runs into the wall face.
        let failure = crossing.failure.as_ref().unwrap();
        let animation = crossing_animation(&vehicle, &terrain, &crossing);
        assert_eq!(animation.frames.len(), crossing.samples.len());
        assert!(animation.frames.len() > 2);
        assert_eq!(animation.ground, terrain.points());
        for (frame, sample) in animation.frames.iter().zip(&crossing.samples) {
            assert_eq!(frame.attitude, sample.attitude.attitude);
            assert!((frame.origin_x - sample.attitude.origin_x).abs() < 1e-15);
        }
        // Two pitches, two strokes, clearance, friction required and available.
        assert_eq!(animation.histories.len(), 7);
        let required = &animation.histories[5];
        assert_eq!(required.unit, HistoryUnit::Ratio);
        for (value, sample) in required.values.iter().zip(&crossing.samples) {
            assert_eq!(*value, Some(sample.required_friction));
        }
        let last = animation.frames.last().unwrap();
        assert!(
            last.label
                .contains(&format!("next, at {:.0} mm", failure.position * MM)),
            "{}",
            last.label
        );
        let html = page(&vehicle, &animation);
        assert_eq!(
            html.matches("<svg class=\"frame").count(),
            crossing.samples.len()
        );
        assert!(html.contains("friction coefficient required: <span class=\"value\">"));
    }

    #[test]
    fn each_frame_draws_its_attitude_where_it_stands() {
        let vehicle = Vehicle::paper();
        let solver = atv_dynamics::StaticSolver::new(&vehicle);
        let frames: Vec<Frame> = [0.0, -0.02]
            .iter()
            .enumerate()
            .map(|(i, &c)| Frame {
                time: i as f64,
                origin_x: 0.5 * i as f64,
                attitude: solver.solve_common(c).unwrap(),
                label: "<b>".to_string(),
            })
            .collect();
        let animation = Animation {
            title: "a & b".to_string(),
            ground: Vec::new(),
            histories: vec![History {
                name: "front pitch".to_string(),
                unit: HistoryUnit::Radian,
                values: vec![None, Some(frames[1].attitude.units[0].pitch)],
            }],
            frames,
        };
        let html = page(&vehicle, &animation);
        assert!(html.contains("<title>a &amp; b</title>") && html.contains("&lt;b&gt;"));
        // The second frame's wheel, in its own frame, shifted by its origin.
        let wheel = animation.frames[1].attitude.units[0].wheels[0].centre;
        let second = &html[html.find("id=\"frame-1\"").unwrap()..];
        assert!(second.contains("transform=\"translate(500.000 0)\""));
        assert!(second.contains(&format!(
            "data-part=\"units[0].wheels[0]\" data-x-mm=\"{:.3}\" data-z-mm=\"{:.3}\"",
            wheel.x * MM,
            wheel.y * MM
        )));
        // Shown in degrees, a gap where there is no value.
        let degrees = animation.frames[1].attitude.units[0].pitch.to_degrees();
        assert!(html.contains(&format!("data-values=\"- {degrees:.3}\"")));
        assert!(html.contains("front pitch, deg"));
    }

    #[test]
    fn a_malformed_animation_is_refused_before_anything_is_written() {
        let vehicle = Vehicle::paper();
        let attitude = atv_dynamics::StaticSolver::new(&vehicle)
            .solve_common(0.0)
            .unwrap();
        let frame = |time: f64| Frame {
            time,
            origin_x: 0.0,
            attitude: attitude.clone(),
            label: String::new(),
        };
        let mut animation = Animation {
            title: String::new(),
            ground: Vec::new(),
            frames: vec![frame(1.0), frame(0.5)],
            histories: Vec::new(),
        };
        let mut out = Vec::new();
        let error = write_html(&vehicle, &animation, &mut out).unwrap_err();
        assert!(matches!(error, AnimationError::FrameTime { index: 1, .. }));
        assert!(out.is_empty());
        animation.frames[1].time = 2.0;
        animation.histories.push(History {
            name: "x".to_string(),
            unit: HistoryUnit::Ratio,
            values: vec![Some(1.0)],
        });
        let error = animation.validate(&vehicle).unwrap_err();
        assert_eq!(error.to_string(), "history `x`: 1 values for 2 frames");
        animation.histories.clear();
        animation.frames.clear();
        assert!(matches!(
            animation.validate(&vehicle),
            Err(AnimationError::NoFrames)
        ));
    }
}

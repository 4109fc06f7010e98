//! The vehicle itself, drawn: an SVG side view of a solved pose.
//!
//! Every unit's body (the outline of its sprocket, idler, hitches and suspension pivots),
//! its road wheels on their arms (hanging free, on the bar, or on the bump stop told apart
//! by colour), the sprocket, the idler, the track belt wrapped around them (the convex
//! envelope of circles of radius r + h_t, as the planner's envelopes), each joint's link
//! and both its cylinders (each between its eyes, with the triangle's fixed sides from the
//! hitch: `atv_kinematics::mechanism::cylinder_eyes`), the centres of mass and the ground. Lengths are millimetres in the SVG's own
//! coordinates, x forward and z up (drawn with z flipped, as SVG's y points down).
//!
//! Each drawn part carries `data-part` (the JSON path of `atv attitude`, e.g.
//! `units[0].wheels[2]`) and, for points, `data-x-mm` / `data-z-mm` with the solver's
//! numbers at 0.001 mm: a test reads them back and compares them with the attitude, so the
//! drawing is the pose, not a sketch of it.

use std::fmt::Write as _;

use atv_dynamics::{StaticAttitude, StaticSolver, WheelState};
use atv_kinematics::{CylinderEyes, CylinderSide, Point};
use atv_planning::Plan;
use atv_vehicle::{Cylinder, Vehicle};

/// What to draw besides the vehicle.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DrawOptions {
    /// Print each grounded wheel's load (N, per track side) under it.
    pub loads: bool,
    /// The ground as a polyline of (x, z) points, m, left to right, in the attitude's
    /// frame (flat beyond its ends; cut to the drawing); empty for level ground at z = 0.
    pub ground: Vec<Point>,
    /// A title drawn at the top (escaped).
    pub title: Option<String>,
    /// Widen the view to every point of `ground` but its two ends (an obstacle ahead);
    /// otherwise the view is the vehicle's and the ground is cut to it.
    pub ground_in_view: bool,
}

const MM: f64 = 1e3;
/// The width the SVG asks to be shown at, px (it scales: the viewBox is in mm).
const DISPLAY_WIDTH_PX: f64 = 1600.0;

/// Colours by wheel state: free (hanging), on its bar, on its bump stop.
fn wheel_colour(state: WheelState) -> &'static str {
    match state {
        WheelState::Free => "#9aa5b1",
        WheelState::Spring => "#2f6db5",
        WheelState::OnStop { .. } => "#c0392b",
    }
}

fn state_name(state: WheelState) -> &'static str {
    match state {
        WheelState::Free => "free",
        WheelState::Spring => "spring",
        WheelState::OnStop { .. } => "stop",
    }
}

/// Text safe inside SVG and HTML (names come from vehicle files).
pub(crate) fn escape(text: &str) -> String {
    text.chars()
        .filter(|c| !c.is_control())
        .map(|c| match c {
            '<' => "&lt;".to_string(),
            '>' => "&gt;".to_string(),
            '&' => "&amp;".to_string(),
            '"' => "&quot;".to_string(),
            c => c.to_string(),
        })
        .collect()
}

/// The convex hull of `points` (Andrew's monotone chain), counter-clockwise.
fn convex_hull(mut points: Vec<Point>) -> Vec<Point> {
    points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    points.dedup_by(|a, b| (a.x - b.x).abs() < 1e-12 && (a.y - b.y).abs() < 1e-12);
    if points.len() < 3 {
        return points;
    }
    let cross =
        |o: &Point, a: &Point, b: &Point| (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    let mut hull: Vec<Point> = Vec::with_capacity(2 * points.len());
    for pass in 0..2 {
        let start = hull.len();
        let ordered: Box<dyn Iterator<Item = &Point>> = if pass == 0 {
            Box::new(points.iter())
        } else {
            Box::new(points.iter().rev())
        };
        for p in ordered {
            while hull.len() >= start + 2
                && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(*p);
        }
        hull.pop();
    }
    hull
}

/// Points on a circle, for envelopes.
fn circle_points(centre: Point, radius: f64) -> impl Iterator<Item = Point> {
    const SIDES: usize = 48;
    (0..SIDES).map(move |i| {
        let angle = std::f64::consts::TAU * i as f64 / SIDES as f64;
        Point::new(
            centre.x + radius * angle.cos(),
            centre.y + radius * angle.sin(),
        )
    })
}

/// The ground polyline between `left` and `right` (m): level at z = 0 when none is given,
/// flat beyond its ends, interpolated where it is cut.
pub(crate) fn clip_ground(ground: &[Point], left: f64, right: f64) -> Vec<Point> {
    let (Some(first), Some(last)) = (ground.first(), ground.last()) else {
        return vec![Point::new(left, 0.0), Point::new(right, 0.0)];
    };
    // The height at x (at a vertical face's x, the side the polyline reaches first).
    let height = |x: f64| {
        if x <= first.x {
            return first.y;
        }
        if x >= last.x {
            return last.y;
        }
        ground
            .windows(2)
            .find(|w| w[0].x <= x && x <= w[1].x && w[1].x > w[0].x)
            .map_or(last.y, |w| {
                w[0].y + (w[1].y - w[0].y) * (x - w[0].x) / (w[1].x - w[0].x)
            })
    };
    let mut out = vec![Point::new(left, height(left))];
    out.extend(ground.iter().copied().filter(|p| p.x > left && p.x < right));
    out.push(Point::new(right, height(right)));
    out
}

/// `x,z` in SVG coordinates (mm, z flipped).
fn svg(p: Point) -> String {
    format!("{:.3},{:.3}", p.x * MM, -p.y * MM)
}

pub(crate) fn polygon(points: &[Point]) -> String {
    points.iter().map(|p| svg(*p)).collect::<Vec<_>>().join(" ")
}

/// The `data-` attributes of a point part.
fn at(part: &str, p: Point) -> String {
    format!(
        "data-part=\"{part}\" data-x-mm=\"{:.3}\" data-z-mm=\"{:.3}\"",
        p.x * MM,
        p.y * MM
    )
}

/// The side view of `vehicle` in `attitude`, as a standalone SVG document.
pub fn side_view(vehicle: &Vehicle, attitude: &StaticAttitude, options: &DrawOptions) -> String {
    panel(vehicle, attitude, options).0
}

/// A vehicle drawn in its own frame: the SVG elements, and the points that bound them.
pub(crate) struct Parts {
    /// SVG elements, mm, z flipped.
    pub svg: String,
    /// The belt outlines and cylinder eyes, m.
    pub extent: Vec<Point>,
}

/// Every part of `vehicle` in `attitude`, in the attitude's frame.
pub(crate) fn vehicle_parts(vehicle: &Vehicle, attitude: &StaticAttitude, loads: bool) -> Parts {
    let track = vehicle.track();
    let wheel_radius = track.road_wheel_radius;
    let envelope = track.wheel_centre_height();
    let mut body = String::new();
    let mut extent: Vec<Point> = Vec::new();
    for (index, unit) in attitude.units.iter().enumerate() {
        let name = format!("units[{index}]");
        // The belt: around the sprocket, the idler and every road wheel.
        let mut wrapped: Vec<Point> = Vec::new();
        for centre in [unit.sprocket, unit.idler]
            .into_iter()
            .chain(unit.wheels.iter().map(|w| w.centre))
        {
            wrapped.extend(circle_points(centre, envelope));
        }
        let belt = convex_hull(wrapped);
        extent.extend(belt.iter().copied());
        let _ = writeln!(
            body,
            "<polygon data-part=\"{name}.track\" points=\"{}\" fill=\"none\" stroke=\"#333\" stroke-width=\"{:.1}\"/>",
            polygon(&belt),
            track.thickness * MM
        );
        // The body outline.
        let mut corners = vec![unit.sprocket, unit.idler];
        corners.extend(unit.front_hitch);
        corners.extend(unit.rear_hitch);
        corners.extend(unit.wheels.iter().map(|w| w.pivot));
        let hull = convex_hull(corners);
        let _ = writeln!(
            body,
            "<polygon data-part=\"{name}.body\" points=\"{}\" fill=\"#e8d9b5\" fill-opacity=\"0.6\" stroke=\"#8a6d3b\" stroke-width=\"4\"/>",
            polygon(&hull)
        );
        for (w, wheel) in unit.wheels.iter().enumerate() {
            let _ = writeln!(
                body,
                "<line data-part=\"{name}.wheels[{w}].arm\" x1=\"{:.3}\" y1=\"{:.3}\" x2=\"{:.3}\" y2=\"{:.3}\" stroke=\"#555\" stroke-width=\"8\"/>",
                wheel.pivot.x * MM,
                -wheel.pivot.y * MM,
                wheel.centre.x * MM,
                -wheel.centre.y * MM
            );
            let _ = writeln!(
                body,
                "<circle {} data-state=\"{}\" cx=\"{:.3}\" cy=\"{:.3}\" r=\"{:.3}\" fill=\"{}\" fill-opacity=\"0.85\" stroke=\"#222\" stroke-width=\"2\"/>",
                at(&format!("{name}.wheels[{w}]"), wheel.centre),
                state_name(wheel.state),
                wheel.centre.x * MM,
                -wheel.centre.y * MM,
                wheel_radius * MM,
                wheel_colour(wheel.state)
            );
            if loads && wheel.load > 0.0 {
                let _ = writeln!(
                    body,
                    "<text x=\"{:.3}\" y=\"{:.3}\" font-size=\"22\" text-anchor=\"middle\">{:.0} N</text>",
                    wheel.centre.x * MM,
                    40.0,
                    wheel.load
                );
            }
        }
        for (part, centre, radius, colour) in [
            ("sprocket", unit.sprocket, track.sprocket_radius, "#444"),
            ("idler", unit.idler, wheel_radius, "#777"),
        ] {
            let _ = writeln!(
                body,
                "<circle {} cx=\"{:.3}\" cy=\"{:.3}\" r=\"{:.3}\" fill=\"{colour}\" fill-opacity=\"0.8\" stroke=\"#111\" stroke-width=\"2\"/>",
                at(&format!("{name}.{part}"), centre),
                centre.x * MM,
                -centre.y * MM,
                radius * MM
            );
        }
        let c = unit.centre_of_mass;
        let _ = writeln!(
            body,
            "<circle {} cx=\"{:.3}\" cy=\"{:.3}\" r=\"14\" fill=\"#fff\" stroke=\"#000\" stroke-width=\"3\"/><path d=\"M {:.3} {:.3} h 28 M {:.3} {:.3} v 28\" stroke=\"#000\" stroke-width=\"3\"/>",
            at(&format!("{name}.centre_of_mass"), c),
            c.x * MM,
            -c.y * MM,
            c.x * MM - 14.0,
            -c.y * MM,
            c.x * MM,
            -c.y * MM - 14.0
        );
    }
    for (k, (joint, parameters)) in attitude.joints.iter().zip(vehicle.joints()).enumerate() {
        let (a, b) = (joint.front_hitch, joint.rear_hitch);
        let _ = writeln!(
            body,
            "<line data-part=\"joints[{k}].link\" x1=\"{:.3}\" y1=\"{:.3}\" x2=\"{:.3}\" y2=\"{:.3}\" stroke=\"#1b4f72\" stroke-width=\"14\" stroke-linecap=\"round\"/>",
            a.x * MM,
            -a.y * MM,
            b.x * MM,
            -b.y * MM
        );
        let (front, rear) = joint.cylinder_eyes(parameters);
        for (side, eyes) in [(CylinderSide::Front, front), (CylinderSide::Rear, rear)] {
            let name = format!("joints[{k}].{side}_cylinder");
            cylinder(&mut body, &name, &eyes, side.of(parameters));
            extent.extend([eyes.link_eye, eyes.unit_eye]);
        }
        for (part, p) in [("front_hitch", a), ("rear_hitch", b)] {
            let _ = writeln!(
                body,
                "<circle {} cx=\"{:.3}\" cy=\"{:.3}\" r=\"10\" fill=\"#1b4f72\"/>",
                at(&format!("joints[{k}].{part}"), p),
                p.x * MM,
                -p.y * MM
            );
        }
    }
    Parts { svg: body, extent }
}

/// A line element from `from` to `to` (m).
fn line(from: Point, to: Point, style: &str) -> String {
    format!(
        "<line x1=\"{:.3}\" y1=\"{:.3}\" x2=\"{:.3}\" y2=\"{:.3}\" {style}/>",
        from.x * MM,
        -from.y * MM,
        to.x * MM,
        -to.y * MM
    )
}

/// One cylinder between its eyes: the triangle's fixed sides from the hitch (a on the
/// link, b along the unit) thin, the barrel from the link eye (85 % of the retracted
/// length, as drawn) and the rod the rest of the way to the unit eye.
fn cylinder(body: &mut String, name: &str, eyes: &CylinderEyes, parameters: &Cylinder) {
    let length = eyes.length();
    let barrel = (0.85 * parameters.stroke_min).min(length);
    let barrel_end = eyes.link_eye + (eyes.unit_eye - eyes.link_eye) * (barrel / length);
    let _ = writeln!(
        body,
        "<g data-part=\"{name}\" data-stroke-mm=\"{:.3}\">{}{}{}{}",
        length * MM,
        line(
            eyes.hitch,
            eyes.link_eye,
            "stroke=\"#1b4f72\" stroke-width=\"6\""
        ),
        line(
            eyes.hitch,
            eyes.unit_eye,
            "stroke=\"#8a6d3b\" stroke-width=\"4\" stroke-dasharray=\"12 8\""
        ),
        line(
            eyes.link_eye,
            barrel_end,
            "stroke=\"#117a65\" stroke-width=\"22\""
        ),
        line(
            barrel_end,
            eyes.unit_eye,
            "stroke=\"#a3b1ad\" stroke-width=\"9\""
        ),
    );
    for (eye, p) in [("link_eye", eyes.link_eye), ("unit_eye", eyes.unit_eye)] {
        let _ = writeln!(
            body,
            "<circle {} cx=\"{:.3}\" cy=\"{:.3}\" r=\"8\" fill=\"#fff\" stroke=\"#117a65\" stroke-width=\"4\"/>",
            at(&format!("{name}.{eye}"), p),
            p.x * MM,
            -p.y * MM
        );
    }
    body.push_str("</g>\n");
}

/// The side view and the height it is shown at, px.
fn panel(vehicle: &Vehicle, attitude: &StaticAttitude, options: &DrawOptions) -> (String, f64) {
    let Parts {
        svg: body,
        mut extent,
    } = vehicle_parts(vehicle, attitude, options.loads);
    // The ground, under everything drawn (level unless given).
    let (low, high) = extent
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            (l.min(p.x), h.max(p.x))
        });
    let margin = 0.15;
    let (low, high) = if options.ground_in_view && options.ground.len() > 2 {
        let inner = &options.ground[1..options.ground.len() - 1];
        inner
            .iter()
            .fold((low, high), |(l, h), p| (l.min(p.x), h.max(p.x)))
    } else {
        (low, high)
    };
    let ground = clip_ground(&options.ground, low - margin, high + margin);
    extent.extend(ground.iter().copied());
    let top = extent.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
    let bottom = extent
        .iter()
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min)
        .min(-0.05);
    let left = extent.iter().map(|p| p.x).fold(f64::INFINITY, f64::min) - margin;
    let right = extent.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max) + margin;
    let (width, height) = ((right - left) * MM, (top - bottom + 2.0 * margin) * MM);
    let shown_height = height * DISPLAY_WIDTH_PX / width;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"{:.3} {:.3} {width:.3} {height:.3}\" width=\"{:.0}\" height=\"{:.0}\">",
        left * MM,
        -(top + margin) * MM,
        DISPLAY_WIDTH_PX,
        shown_height
    );
    let _ = writeln!(
        out,
        "<desc>{}: side view, millimetres, x forward, z up (drawn flipped)</desc>",
        escape(vehicle.name())
    );
    let ground_fill: Vec<Point> = ground
        .iter()
        .copied()
        .chain([
            Point::new(ground[ground.len() - 1].x, bottom - margin),
            Point::new(ground[0].x, bottom - margin),
        ])
        .collect();
    let _ = writeln!(
        out,
        "<polygon data-part=\"ground\" points=\"{}\" fill=\"#d5c4a1\" stroke=\"#6b5b3e\" stroke-width=\"4\"/>",
        polygon(&ground_fill)
    );
    if let Some(title) = &options.title {
        let _ = writeln!(
            out,
            "<text x=\"{:.3}\" y=\"{:.3}\" font-size=\"32\">{}</text>",
            left * MM + 20.0,
            -(top + margin) * MM + 40.0,
            escape(title)
        );
    }
    out.push_str(&body);
    out.push_str("</svg>\n");
    (out, shown_height)
}

/// A wall plan's scene: the wall, and where each attitude stands in front of it. Terrain x
/// is the frame x of the level start at mid-stroke, where the plan begins: there the first
/// pivot p_11 is at its frame x, and the wall face lies `start_distance` ahead of the first
/// unit's track leading edge (its sprocket envelope's foremost point).
pub(crate) struct WallScene {
    /// The level start at mid-stroke.
    pub start: StaticAttitude,
    /// The wall face's terrain x, m.
    face: f64,
    /// Wall height and width (top, along the travel), m.
    wall: (f64, f64),
}

impl WallScene {
    /// The scene of `plan`, for `vehicle`.
    pub(crate) fn of(vehicle: &Vehicle, plan: &Plan) -> Result<Self, atv_dynamics::SolveError> {
        let request = &plan.request;
        let start = StaticSolver::new(vehicle).solve(&vec![0.0; vehicle.cylinder_count()])?;
        let face = start.units[0].sprocket.x
            + vehicle.track().wheel_centre_height()
            + request.start_distance;
        Ok(WallScene {
            start,
            face,
            wall: (request.wall_height, request.wall_width),
        })
    }

    /// The terrain x of the frame origin of `attitude` once p_11 has travelled
    /// `travelled` (m) along its path: p_11 stands at its start's terrain x plus the path.
    pub(crate) fn origin_x(&self, attitude: &StaticAttitude, travelled: f64) -> f64 {
        let p11 = |a: &StaticAttitude| a.units[0].wheels[0].pivot.x;
        p11(&self.start) + travelled - p11(attitude)
    }

    /// The ground in terrain coordinates: level, with the wall on it (flat 10 m either
    /// side).
    pub(crate) fn ground(&self) -> Vec<Point> {
        let (height, width) = self.wall;
        let face = self.face;
        vec![
            Point::new(face - 10.0, 0.0),
            Point::new(face, 0.0),
            Point::new(face, height),
            Point::new(face + width, height),
            Point::new(face + width, 0.0),
            Point::new(face + width + 10.0, 0.0),
        ]
    }
}

/// Why a plan's key states cannot be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the level attitude at mid-stroke, where the plan starts: {0}")]
pub struct KeyStatesError(#[from] atv_dynamics::SolveError);

/// A wall-crossing plan's key states one under another (the paper's Figure 28, for any
/// wall and chain): the level start, then the end state of every phase, each over the wall
/// where the plan's timing puts it. The first pivot p_11 moves by each phase's `distance`;
/// the wall face lies `start_distance` ahead of the first unit's track leading edge (its
/// sprocket envelope's foremost point) at the start.
///
/// # Errors
///
/// [`KeyStatesError`] when the vehicle has no attitude at mid-stroke.
pub fn key_states(vehicle: &Vehicle, plan: &Plan) -> Result<String, KeyStatesError> {
    let request = &plan.request;
    let scene = WallScene::of(vehicle, plan)?;
    let mut states = vec![(scene.start.clone(), "t0: level at mid-stroke".to_string())];
    for phase in &plan.phases {
        states.push((
            phase.attitude.clone(),
            format!(
                "t{}: end of phase {} ({}), {:.3} s",
                phase.number, phase.number, phase.name, phase.end
            ),
        ));
    }
    // A caption band first: what the picture is, and what it is not.
    let mut offset = 56.0;
    let mut sheet = format!(
        "<text x=\"12\" y=\"22\" font-size=\"18\">{}: key states of the {:.0} mm wall plan, each solved on level ground as the \
         key-state analysis does (the wall is a clearance threshold there),</text>\n<text x=\"12\" y=\"44\" font-size=\"18\">the wall drawn \
         where the plan's timing puts it; where a unit overlaps it, a real vehicle would rest on the wall instead.</text>\n",
        escape(vehicle.name()),
        request.wall_height * MM
    );
    let mut travelled = 0.0;
    for (k, (attitude, title)) in states.iter().enumerate() {
        if k > 0 {
            travelled += plan.phases[k - 1].distance;
        }
        // Frame x = terrain x − the frame origin's terrain x.
        let shift = scene.origin_x(attitude, travelled);
        let ground = scene
            .ground()
            .iter()
            .map(|p| Point::new(p.x - shift, p.y))
            .collect();
        let options = DrawOptions {
            loads: false,
            ground,
            title: Some(title.clone()),
            ground_in_view: true,
        };
        let (svg, height) = panel(vehicle, attitude, &options);
        sheet.push_str(&svg.replacen("<svg ", &format!("<svg y=\"{offset:.1}\" "), 1));
        offset += height;
    }
    Ok(format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{DISPLAY_WIDTH_PX:.0}\" height=\"{offset:.0}\">\n<desc>{}: key states of the {:.0} mm wall crossing</desc>\n{sheet}</svg>\n",
        escape(vehicle.name()),
        request.wall_height * MM
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use atv_dynamics::StaticSolver;

    /// Every `data-part` point in the SVG, with its coordinates in mm.
    fn points(svg: &str) -> Vec<(String, f64, f64)> {
        svg.lines()
            .filter_map(|line| {
                let attr = |name: &str| {
                    let start = line.find(&format!("{name}=\""))? + name.len() + 2;
                    let end = line[start..].find('"')? + start;
                    Some(line[start..end].to_string())
                };
                let x = attr("data-x-mm")?.parse().ok()?;
                let z = attr("data-z-mm")?.parse().ok()?;
                Some((attr("data-part")?, x, z))
            })
            .collect()
    }

    #[test]
    fn the_drawing_is_the_pose() {
        let vehicle = Vehicle::paper();
        let attitude = StaticSolver::new(&vehicle).solve_common(-0.026).unwrap();
        let svg = side_view(&vehicle, &attitude, &DrawOptions::default());
        let drawn = points(&svg);
        let find = |part: &str| {
            drawn
                .iter()
                .find(|(p, _, _)| p == part)
                .unwrap_or_else(|| panic!("{part} not drawn"))
        };
        for (i, unit) in attitude.units.iter().enumerate() {
            for (w, wheel) in unit.wheels.iter().enumerate() {
                let (_, x, z) = find(&format!("units[{i}].wheels[{w}]"));
                assert!((x - wheel.centre.x * MM).abs() < 1e-3);
                assert!((z - wheel.centre.y * MM).abs() < 1e-3);
            }
            let (_, x, z) = find(&format!("units[{i}].sprocket"));
            assert!(
                (x - unit.sprocket.x * MM).abs() < 1e-3 && (z - unit.sprocket.y * MM).abs() < 1e-3
            );
            let (_, x, z) = find(&format!("units[{i}].centre_of_mass"));
            assert!((x - unit.centre_of_mass.x * MM).abs() < 1e-3);
            assert!((z - unit.centre_of_mass.y * MM).abs() < 1e-3);
        }
        let (_, x, z) = find("joints[0].front_hitch");
        assert!((x - attitude.joints[0].front_hitch.x * MM).abs() < 1e-3);
        assert!((z - attitude.joints[0].front_hitch.y * MM).abs() < 1e-3);
        // 12 wheels, 2 sprockets, 2 idlers, 2 centres of mass, 2 hitches, 4 cylinder eyes.
        assert_eq!(drawn.len(), 24);
        // Wheels told apart by state: at -26 mm both units stand on stop wheels.
        assert!(svg.contains("data-state=\"stop\""));
        assert!(svg.contains("data-state=\"free\""));
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    }

    #[test]
    fn both_cylinders_of_every_joint_are_drawn_between_their_eyes() {
        let vehicle = atv_vehicle::load(
            include_str!("../../../fixtures/vehicles/three-unit.json"),
            &[],
        )
        .unwrap();
        let changes = [-0.03, -0.01, 0.02, 0.04];
        let attitude = StaticSolver::new(&vehicle).solve(&changes).unwrap();
        let svg = side_view(&vehicle, &attitude, &DrawOptions::default());
        let drawn = points(&svg);
        let find = |part: &str| {
            let (_, x, z) = drawn
                .iter()
                .find(|(p, _, _)| p == part)
                .unwrap_or_else(|| panic!("{part} not drawn"));
            Point::new(*x, *z)
        };
        let mut checked = 0;
        for (k, (joint, parameters)) in attitude.joints.iter().zip(vehicle.joints()).enumerate() {
            let (front, rear) = joint.cylinder_eyes(parameters);
            for (side, eyes, state) in [
                ("front", front, joint.mechanism.front),
                ("rear", rear, joint.mechanism.rear),
            ] {
                let name = format!("joints[{k}].{side}_cylinder");
                let link_eye = find(&format!("{name}.link_eye"));
                let unit_eye = find(&format!("{name}.unit_eye"));
                // The drawn ends are the kinematics' eyes, to the 0.001 mm printed.
                assert!((link_eye - eyes.link_eye * MM).norm() < 1e-3, "{name}");
                assert!((unit_eye - eyes.unit_eye * MM).norm() < 1e-3, "{name}");
                // ... and lie the solved stroke apart: the drawing is the mechanism state.
                assert!(
                    ((unit_eye - link_eye).norm() - state.stroke * MM).abs() < 2e-3,
                    "{name}: drawn {} mm, stroke {} mm",
                    (unit_eye - link_eye).norm(),
                    state.stroke * MM
                );
                let stroke_change = changes[2 * k + usize::from(side == "rear")];
                assert!((state.stroke_change - stroke_change).abs() < 1e-12);
                assert!(svg.contains(&format!(
                    "data-part=\"{name}\" data-stroke-mm=\"{:.3}\"",
                    state.stroke * MM
                )));
                checked += 1;
            }
        }
        assert_eq!(checked, 4);
    }

    #[test]
    fn the_belt_touches_the_ground_under_a_grounded_wheel() {
        let vehicle = Vehicle::paper();
        let attitude = StaticSolver::new(&vehicle).solve_common(0.0).unwrap();
        let mut wrapped = Vec::new();
        for wheel in &attitude.units[0].wheels {
            wrapped.extend(circle_points(
                wheel.centre,
                vehicle.track().wheel_centre_height(),
            ));
        }
        let lowest = convex_hull(wrapped)
            .iter()
            .map(|p| p.y)
            .fold(f64::INFINITY, f64::min);
        // A grounded wheel centre sits r + h_t above the ground: the belt's lowest point
        // is on the ground.
        assert!(lowest.abs() < 1e-9, "{lowest}");
    }

    #[test]
    fn a_ground_is_cut_to_the_drawing_and_flat_beyond_its_ends() {
        let step = [
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(1.0, 0.2),
            Point::new(5.0, 0.2),
        ];
        let cut = clip_ground(&step, -1.0, 2.0);
        assert_eq!(
            cut,
            vec![
                Point::new(-1.0, 0.0),
                Point::new(0.0, 0.0),
                Point::new(1.0, 0.0),
                Point::new(1.0, 0.2),
                Point::new(2.0, 0.2),
            ]
        );
        assert_eq!(
            clip_ground(&[], -1.0, 1.0),
            vec![Point::new(-1.0, 0.0), Point::new(1.0, 0.0)]
        );
    }

    #[test]
    fn the_key_states_stand_where_the_plan_puts_the_wall() {
        let vehicle = Vehicle::paper();
        let plan =
            atv_planning::plan_wall_crossing(&vehicle, &atv_planning::PlanRequest::paper(0.4))
                .unwrap();
        let sheet = key_states(&vehicle, &plan).unwrap();
        // The start and the end state of every phase: six panels for two units.
        assert_eq!(sheet.matches("<svg y=").count(), plan.phases.len() + 1);
        // At the start the wall face is start_distance (1000 mm) ahead of the track's
        // leading edge, the foremost point of the first sprocket's envelope.
        let start = StaticSolver::new(&vehicle).solve_common(0.0).unwrap();
        let r = vehicle.track().wheel_centre_height();
        let leading = start.units[0].sprocket.x + r;
        let face = format!("{:.3},{:.3}", (leading + 1.0) * MM, -0.0);
        assert!(sheet.contains(&face), "no wall face at {face}");
    }

    #[test]
    fn names_from_the_file_are_escaped() {
        assert_eq!(escape("a<b>&\"c\u{1b}"), "a&lt;b&gt;&amp;&quot;c");
    }
}

//! The validated ground profile and what the contact model asks of a ground: its height,
//! the lowest centre height of a circle resting on it, and the nearest point to a circle.

use std::fmt;

use atv_vehicle::{Problem, ValidationErrors, show_value};
use nalgebra::{Point2, Vector2};

use crate::raw::RawTerrain;

/// A point `[x, z]` in the ground frame, m.
pub type Point = Point2<f64>;

/// Largest |coordinate| of a profile point accepted, mm (10 km: any course fits, and
/// squares of lengths stay finite).
pub const MAX_COORDINATE_MM: f64 = 1.0e7;
/// Most points in one profile (a 1 MiB file holds about 40,000).
pub const MAX_POINTS: usize = 100_000;

/// What the contact model asks of the ground under the vehicle. Implemented by [`Flat`]
/// (level ground at one height: the paper's), [`Profile`] (a terrain file) and
/// [`Shifted`] (a ground moved along x). Heights and lengths in m; x forward, z up.
pub trait Ground: fmt::Debug + Sync {
    /// The ground height at `x`, m; at a vertical face the top of the face.
    fn height_at(&self, x: f64) -> f64;

    /// The lowest height of the centre of a circle of `radius` (m) at `x` that does not
    /// cut into the ground: the profile dilated by the circle (for flat ground at height
    /// h, h + radius exactly).
    fn centre_height(&self, x: f64, radius: f64) -> f64;

    /// [`Self::centre_height`] (the same bits) with its slope along x, dh/dx: the
    /// ground's slope under a line, the circle's about a vertex, 0 on level ground (at a
    /// kink, the slope of one of the two pieces meeting there). Infinite where the circle
    /// rests on a vertex with its side (the vertex exactly `radius` away along x): callers
    /// check it is finite.
    fn centre_height_and_slope(&self, x: f64, radius: f64) -> (f64, f64);

    /// `Some(h)` when [`Self::centre_height`] is the same h for every x in
    /// `[x_low, x_high]`: a circle anywhere there rests on one level piece of ground, with
    /// a vertical normal. `None` near a change of height or slope.
    fn level_centre_height(&self, x_low: f64, x_high: f64, radius: f64) -> Option<f64>;

    /// The point of the ground nearest to `point`, with the distance signed (negative
    /// when `point` is below the ground) and the outward normal there.
    fn nearest(&self, point: Point) -> Nearest;

    /// The x of every vertex (a change of slope) strictly between `low` and `high`, in
    /// order: between them the ground is straight (none on flat ground).
    fn vertices_between(&self, low: f64, high: f64) -> Vec<f64>;

    /// `Some(h)` when the ground is level at height h everywhere, so that callers can
    /// skip every query (the solvers' fast path); `None` otherwise.
    fn uniform_height(&self) -> Option<f64>;

    /// The ground as a polyline covering `[low, high]` (`low` < `high`), left to right,
    /// into `out` (cleared first): its first point at x ≤ `low`, its last at x ≥ `high`,
    /// every vertex between (the flat ground beyond the profile's ends included as
    /// points). The contact model's view of the ground near a part.
    fn polyline_between(&self, low: f64, high: f64, out: &mut Vec<Point>);
}

/// The ground point nearest to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearest {
    /// The point on the ground, m.
    pub point: Point,
    /// Distance from the query point, m, negative when the query point is below the
    /// ground.
    pub distance: f64,
    /// Unit normal out of the ground at `point` (from `point` towards the query point when
    /// the two differ; at a corner, the bisector direction that way).
    pub normal: Vector2<f64>,
}

impl Nearest {
    /// How far a circle of `radius` (m) centred at the query point cuts into the ground,
    /// m: > 0 interferes, ≤ 0 is the clearance, negated.
    pub fn penetration(&self, radius: f64) -> f64 {
        radius - self.distance
    }
}

/// Level ground at one height: the paper's ground, and every command's default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flat {
    /// Ground height, m.
    pub height: f64,
}

impl Flat {
    /// Level ground at z = 0.
    pub const LEVEL: Flat = Flat { height: 0.0 };
}

impl Ground for Flat {
    fn height_at(&self, _x: f64) -> f64 {
        self.height
    }

    fn centre_height(&self, _x: f64, radius: f64) -> f64 {
        self.height + radius
    }

    fn centre_height_and_slope(&self, _x: f64, radius: f64) -> (f64, f64) {
        (self.height + radius, 0.0)
    }

    fn level_centre_height(&self, _x_low: f64, _x_high: f64, radius: f64) -> Option<f64> {
        Some(self.height + radius)
    }

    fn vertices_between(&self, _low: f64, _high: f64) -> Vec<f64> {
        Vec::new()
    }

    fn uniform_height(&self) -> Option<f64> {
        Some(self.height)
    }

    fn polyline_between(&self, low: f64, high: f64, out: &mut Vec<Point>) {
        out.clear();
        out.push(Point::new(low, self.height));
        out.push(Point::new(high, self.height));
    }

    fn nearest(&self, point: Point) -> Nearest {
        Nearest {
            point: Point::new(point.x, self.height),
            distance: point.y - self.height,
            normal: Vector2::new(0.0, 1.0),
        }
    }
}

/// A ground moved along x: `ground` with its x = 0 at x = `offset` of this one (terrain
/// x = frame x − offset, so a vehicle frame can be placed anywhere on a terrain).
#[derive(Debug, Clone, Copy)]
pub struct Shifted<'g> {
    /// The ground in its own frame.
    pub ground: &'g dyn Ground,
    /// Where the ground's x = 0 lies in this frame, m.
    pub offset: f64,
}

impl Ground for Shifted<'_> {
    fn height_at(&self, x: f64) -> f64 {
        self.ground.height_at(x - self.offset)
    }

    fn centre_height(&self, x: f64, radius: f64) -> f64 {
        self.ground.centre_height(x - self.offset, radius)
    }

    fn centre_height_and_slope(&self, x: f64, radius: f64) -> (f64, f64) {
        self.ground.centre_height_and_slope(x - self.offset, radius)
    }

    fn level_centre_height(&self, x_low: f64, x_high: f64, radius: f64) -> Option<f64> {
        self.ground
            .level_centre_height(x_low - self.offset, x_high - self.offset, radius)
    }

    fn uniform_height(&self) -> Option<f64> {
        self.ground.uniform_height()
    }

    fn vertices_between(&self, low: f64, high: f64) -> Vec<f64> {
        let mut xs = self
            .ground
            .vertices_between(low - self.offset, high - self.offset);
        for x in &mut xs {
            *x += self.offset;
        }
        xs
    }

    fn polyline_between(&self, low: f64, high: f64, out: &mut Vec<Point>) {
        self.ground
            .polyline_between(low - self.offset, high - self.offset, out);
        for point in out.iter_mut() {
            point.x += self.offset;
        }
    }

    fn nearest(&self, point: Point) -> Nearest {
        let mut near = self
            .ground
            .nearest(Point::new(point.x - self.offset, point.y));
        near.point.x += self.offset;
        near
    }
}

/// A validated ground profile in m: at least two points, x never decreasing, no two
/// consecutive points equal, at most two points at one x (a vertical face), flat beyond
/// both ends. The only way to make one is `TryFrom<&RawTerrain>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    name: String,
    points: Vec<Point>,
    /// Each segment's length (`points[i]` to `points[i + 1]`): the circle test of
    /// [`Ground::centre_height`], asked for every wheel at every iteration of the static
    /// solver, needs it.
    lengths: Vec<f64>,
}

impl Profile {
    /// The terrain's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The points, left to right, m.
    pub fn points(&self) -> &[Point] {
        &self.points
    }

    /// The polyline's segments, left to right (a vertical face is one with equal x).
    pub fn segments(&self) -> impl Iterator<Item = (Point, Point)> + '_ {
        self.points.windows(2).map(|pair| (pair[0], pair[1]))
    }

    /// The vertical faces, left to right.
    pub fn vertical_faces(&self) -> impl Iterator<Item = Face> + '_ {
        self.segments()
            .filter(|(a, b)| a.x.to_bits() == b.x.to_bits())
            .map(|(a, b)| Face {
                x: a.x,
                bottom: a.y.min(b.y),
                top: a.y.max(b.y),
                rising: b.y > a.y,
            })
    }

    /// Index of the first point with x ≥ `x`.
    fn first_at_or_after(&self, x: f64) -> usize {
        self.points.partition_point(|p| p.x < x)
    }

    /// The points that matter within `[low, high]`: from the last one before it to the
    /// first one after it.
    fn window(&self, low: f64, high: f64) -> &[Point] {
        &self.points[self.window_range(low, high)]
    }

    /// The indices of [`Self::window`]'s points.
    fn window_range(&self, low: f64, high: f64) -> std::ops::Range<usize> {
        let start = self.first_at_or_after(low).saturating_sub(1);
        let end = (self.points.partition_point(|p| p.x <= high) + 1).min(self.points.len());
        start..end
    }
}

/// A vertical face of a profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Face {
    /// Where, m.
    pub x: f64,
    /// Its foot, m.
    pub bottom: f64,
    /// Its top, m.
    pub top: f64,
    /// True when the ground steps up there (left to right).
    pub rising: bool,
}

/// What holds a circle's centre up at some x (the piece of ground it rests on).
#[derive(Debug, Clone, Copy)]
enum CentreSupport {
    /// Level ground (a level segment or the flat beyond an end).
    Level,
    /// A vertex: the circle turns about it.
    Vertex(Point),
    /// A sloping segment.
    Line { rise: f64, run: f64 },
}

impl Profile {
    /// [`Ground::centre_height`] and the piece of ground that sets it (the first of
    /// equal heights).
    fn centre_support(&self, x: f64, radius: f64) -> (f64, CentreSupport) {
        let points = &self.points;
        let (start, end) = (first(points), last(points));
        let mut height = f64::NEG_INFINITY;
        let mut support = CentreSupport::Level;
        let mut rest_on = |candidate: f64, on: CentreSupport| {
            if candidate > height {
                height = candidate;
                support = on;
            }
        };
        // The flat ground beyond each end.
        if x <= start.x {
            rest_on(start.y + radius, CentreSupport::Level);
        }
        if x >= end.x {
            rest_on(end.y + radius, CentreSupport::Level);
        }
        let range = self.window_range(x - radius, x + radius);
        let window = &self.points[range.clone()];
        for &point in window {
            let dx = point.x - x;
            if dx.abs() <= radius {
                rest_on(
                    point.y + (radius * radius - dx * dx).sqrt(),
                    CentreSupport::Vertex(point),
                );
            }
        }
        for (pair, &length) in window.windows(2).zip(&self.lengths[range.start..]) {
            let (a, b) = (pair[0], pair[1]);
            let run = b.x - a.x;
            if run <= 0.0 {
                // A vertical face: its top end (above) bounds every point of it.
                continue;
            }
            let rise = b.y - a.y;
            if rise.abs() < f64::MIN_POSITIVE {
                if (a.x..=b.x).contains(&x) {
                    rest_on(a.y + radius, CentreSupport::Level);
                }
                continue;
            }
            // The circle touches the line where its outward normal (−sin α, cos α) meets
            // the centre: at u = x + r sin α.
            let (sin, cos) = (rise / length, run / length);
            let u = x + radius * sin;
            if (a.x..=b.x).contains(&u) {
                rest_on(
                    a.y + rise * (u - a.x) / run + radius * cos,
                    CentreSupport::Line { rise, run },
                );
            }
        }
        (height, support)
    }
}

fn first(points: &[Point]) -> Point {
    points.first().copied().unwrap_or(Point::origin())
}

fn last(points: &[Point]) -> Point {
    points.last().copied().unwrap_or(Point::origin())
}

/// The height at `x` of the segment from `left` to `right` (left.x < x < right.x).
fn along(left: Point, right: Point, x: f64) -> f64 {
    left.y + (right.y - left.y) * (x - left.x) / (right.x - left.x)
}

/// The point of segment `a`–`b` nearest to `p`.
fn nearest_on_segment(a: Point, b: Point, p: Point) -> Point {
    let along = b - a;
    let length2 = along.norm_squared();
    if length2 <= 0.0 {
        return a;
    }
    let t = ((p - a).dot(&along) / length2).clamp(0.0, 1.0);
    a + along * t
}

impl Ground for Profile {
    fn height_at(&self, x: f64) -> f64 {
        let points = &self.points;
        let index = self.first_at_or_after(x);
        if index == points.len() {
            return last(points).y;
        }
        let right = points[index];
        if right.x <= x {
            // Exactly at a point: the top of a face there, if there is one.
            return points[index..]
                .iter()
                .take_while(|p| p.x <= x)
                .fold(right.y, |top, p| top.max(p.y));
        }
        if index == 0 {
            return right.y;
        }
        along(points[index - 1], right, x)
    }

    fn centre_height(&self, x: f64, radius: f64) -> f64 {
        self.centre_support(x, radius).0
    }

    fn centre_height_and_slope(&self, x: f64, radius: f64) -> (f64, f64) {
        let (height, support) = self.centre_support(x, radius);
        let slope = match support {
            CentreSupport::Level => 0.0,
            // h = p.y + √(r² − (p.x − x)²): dh/dx = (p.x − x) / (h − p.y).
            CentreSupport::Vertex(point) => (point.x - x) / (height - point.y),
            CentreSupport::Line { rise, run } => rise / run,
        };
        (height, slope)
    }

    fn level_centre_height(&self, x_low: f64, x_high: f64, radius: f64) -> Option<f64> {
        let (low, high) = (x_low - radius, x_high + radius);
        // Most often (every wheel at every iteration of a static solve on level ground)
        // no point lies in [low, high]: both ends are on one segment (or the flat beyond
        // an end), and the answer is that of the general test below, from one search.
        let points = &self.points;
        let index = self.first_at_or_after(low);
        if low <= high && (index == points.len() || points[index].x > high) {
            let at = |x: f64| match index {
                0 => first(points).y,
                i if i == points.len() => last(points).y,
                i => along(points[i - 1], points[i], x),
            };
            let level = at(low);
            return (at(high).to_bits() == level.to_bits()).then_some(level + radius);
        }
        let level = self.height_at(low);
        let same = |z: f64| z.to_bits() == level.to_bits();
        let inside = self
            .window(low, high)
            .iter()
            .filter(|p| p.x > low && p.x < high);
        (same(self.height_at(high)) && inside.clone().all(|p| same(p.y))).then_some(level + radius)
    }

    fn uniform_height(&self) -> Option<f64> {
        let level = first(&self.points).y;
        self.points
            .iter()
            .all(|p| p.y.to_bits() == level.to_bits())
            .then_some(level)
    }

    fn vertices_between(&self, low: f64, high: f64) -> Vec<f64> {
        let mut xs: Vec<f64> = self
            .window(low, high)
            .iter()
            .map(|p| p.x)
            .filter(|x| *x > low && *x < high)
            .collect();
        xs.dedup_by(|a, b| a.to_bits() == b.to_bits());
        xs
    }

    fn polyline_between(&self, low: f64, high: f64, out: &mut Vec<Point>) {
        out.clear();
        let points = &self.points;
        let (start, end) = (first(points), last(points));
        if low < start.x {
            out.push(Point::new(low, start.y));
        }
        out.extend_from_slice(self.window(low, high));
        if high > end.x {
            out.push(Point::new(high, end.y));
        }
    }

    fn nearest(&self, point: Point) -> Nearest {
        let points = &self.points;
        let (start, end) = (first(points), last(points));
        // Candidates: the two end rays and every segment.
        let left = Point::new(point.x.min(start.x), start.y);
        let right = Point::new(point.x.max(end.x), end.y);
        let mut best = left;
        let mut best_distance2 = (point - left).norm_squared();
        let consider = |candidate: Point, best: &mut Point, best_distance2: &mut f64| {
            let distance2 = (point - candidate).norm_squared();
            if distance2 < *best_distance2 {
                *best = candidate;
                *best_distance2 = distance2;
            }
        };
        consider(right, &mut best, &mut best_distance2);
        for (a, b) in self.segments() {
            // A segment no nearer in x alone than the best so far cannot be strictly
            // nearer (the same answer, without its projection).
            let gap = (a.x.min(b.x) - point.x)
                .max(point.x - a.x.max(b.x))
                .max(0.0);
            if gap * gap >= best_distance2 {
                continue;
            }
            consider(
                nearest_on_segment(a, b, point),
                &mut best,
                &mut best_distance2,
            );
        }
        let below = point.y < self.height_at(point.x);
        let distance = best_distance2.sqrt();
        let offset = point - best;
        let normal = if distance > 0.0 {
            (if below { -offset } else { offset }) / distance
        } else {
            Vector2::new(0.0, 1.0)
        };
        Nearest {
            point: best,
            distance: if below { -distance } else { distance },
            normal,
        }
    }
}

/// A name shown in tables and reports must not carry control characters.
fn check_name(name: &str, problems: &mut Vec<Problem>) {
    if name.chars().any(char::is_control) {
        problems.push(Problem {
            path: "name".to_string(),
            value: format!("{name:?}"),
            expected: "must not contain control characters (tabs, newlines, escapes)".to_string(),
        });
    }
}

impl TryFrom<&RawTerrain> for Profile {
    type Error = ValidationErrors;

    fn try_from(raw: &RawTerrain) -> Result<Self, Self::Error> {
        let mut problems = Vec::new();
        check_name(&raw.name, &mut problems);
        let count = raw.points_mm.len();
        if count < 2 {
            problems.push(Problem {
                path: "points_mm".to_string(),
                value: format!("{count} point(s)"),
                expected: "must have at least 2 points [x, z]".to_string(),
            });
        } else if count > MAX_POINTS {
            problems.push(Problem {
                path: "points_mm".to_string(),
                value: format!("{count} points"),
                expected: format!("must have at most {MAX_POINTS} points"),
            });
        }
        let mut finite = true;
        for (index, point) in raw.points_mm.iter().enumerate() {
            for (axis, value) in point.iter().enumerate() {
                let path = format!("points_mm[{index}][{axis}]");
                let expected = if !value.is_finite() {
                    "must be a finite number".to_string()
                } else if value.abs() > MAX_COORDINATE_MM {
                    format!("must be within ±{MAX_COORDINATE_MM} mm")
                } else {
                    continue;
                };
                finite = false;
                problems.push(Problem {
                    path,
                    value: show_value(*value),
                    expected,
                });
            }
        }
        if finite {
            for (index, pair) in raw.points_mm.windows(2).enumerate() {
                let ([x0, z0], [x1, z1]) = (pair[0], pair[1]);
                let here = index + 1;
                if x1 < x0 {
                    problems.push(Problem {
                        path: format!("points_mm[{here}][0]"),
                        value: show_value(x1),
                        expected: format!(
                            "must be ≥ points_mm[{index}][0] ({}): points go left to right",
                            show_value(x0)
                        ),
                    });
                } else if x1 <= x0 && z1.to_bits() == z0.to_bits() {
                    problems.push(Problem {
                        path: format!("points_mm[{here}]"),
                        value: format!("[{}, {}]", show_value(x1), show_value(z1)),
                        expected: format!("must differ from points_mm[{index}]: a repeated point"),
                    });
                }
            }
            for (index, triple) in raw.points_mm.windows(3).enumerate() {
                let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
                if same(triple[0][0], triple[1][0]) && same(triple[1][0], triple[2][0]) {
                    problems.push(Problem {
                        path: format!("points_mm[{}][0]", index + 2),
                        value: show_value(triple[2][0]),
                        expected: format!(
                            "at most two consecutive points may share an x (one vertical face); points_mm[{index}] to [{}] do",
                            index + 2
                        ),
                    });
                }
            }
        }
        match ValidationErrors::new("terrain", problems) {
            Some(errors) => Err(errors),
            None => {
                let points: Vec<Point> = raw
                    .points_mm
                    .iter()
                    .map(|[x, z]| Point::new(x * 1e-3, z * 1e-3))
                    .collect();
                let lengths = points
                    .windows(2)
                    .map(|pair| (pair[1].x - pair[0].x).hypot(pair[1].y - pair[0].y))
                    .collect();
                Ok(Profile {
                    name: raw.name.clone(),
                    points,
                    lengths,
                })
            }
        }
    }
}

impl Profile {
    /// The profile back in file form (mm), e.g. to print it.
    pub fn to_raw(&self) -> RawTerrain {
        RawTerrain {
            name: self.name.clone(),
            points_mm: self.points.iter().map(|p| [p.x * 1e3, p.y * 1e3]).collect(),
        }
    }
}

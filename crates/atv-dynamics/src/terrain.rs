//! The static attitude on a terrain profile, at a given position along it.
//!
//! The vehicle's frame (X forward from joint 0's front hitch, Z up) is placed on the
//! terrain so that the first unit's track leading edge — the foremost point of its
//! sprocket envelope, radius r + h_t — lies at the terrain's x = `position`. The ground
//! under the frame is the terrain shifted ([`Shifted`]); the static solver stands each
//! road wheel where its envelope meets that ground. Where the attitude depends on the
//! placement (a wheel near a change of level), the placement and the attitude are solved
//! together by `atv-numeric`'s safeguarded 1-D Newton on the placement, with the slope −1
//! of the leading edge's offset (the fixed point of "solve, measure the leading edge,
//! move the frame"); on level ground the first solve is the answer, today's attitude bit
//! for bit.
//!
//! Contact rules (`docs/model.md`, "Attitude on a terrain"): a road wheel's ground force is
//! its bar load, vertical, through its centre; it must rest on a level piece of ground, so
//! the contact normal is vertical and the tangential force zero. A wheel resting on a
//! corner or a slope, a sprocket or idler envelope cutting into a terrain feature (over
//! level ground, as on flat ground, only its centre must stay above), a terrain
//! corner pressing on a straight span of the track's lower run, or a rigid part below the
//! ground is refused as [`TerrainSolveError::Unmodelled`] or
//! [`SolveError::BelowGround`]: those contacts are not modelled yet.

use atv_kinematics::geometry::Point;
use atv_numeric::{SafeguardedOptions, Sample, Stopped, safeguarded_newton_1d};
use atv_terrain::{Ground, Shifted};
use atv_vehicle::Vehicle;
use thiserror::Error;

use crate::assembly::WheelId;
use crate::statics::{Hint, SolveError, StaticAttitude, StaticSolver, WheelState};

/// How far (m) a circle may cut into the ground, or a terrain corner stand above a track
/// span, before it counts as a contact: round-off only.
const CONTACT_TOLERANCE: f64 = 1e-9;
/// A contact normal whose horizontal component exceeds this is not level.
const LEVEL_NORMAL: f64 = 1e-9;
/// Placement converged when the leading edge is within this of the position, m.
const PLACEMENT_TOLERANCE: f64 = 1e-12;
/// Most solves spent on the placement.
const MAX_PLACEMENT_SOLVES: usize = 60;

/// Which part of the track bears on the ground at a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ContactPart {
    /// A road wheel's envelope.
    Wheel(WheelId),
}

impl std::fmt::Display for ContactPart {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ContactPart::Wheel(id) => write!(f, "units[{}].wheels[{}]", id.unit, id.wheel),
        }
    }
}

/// One contact between a track side and the ground (forces per track side).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// What touches.
    pub part: ContactPart,
    /// The contact point in the vehicle frame, m.
    pub point: Point,
    /// Unit normal out of the ground, (x, z).
    pub normal: (f64, f64),
    /// Normal force on the track, N, ≥ 0.
    pub normal_force: f64,
    /// Tangential force on the track along the ground, N, forward positive.
    pub tangential_force: f64,
}

/// The smallest gap between the vehicle and the terrain, other than at its contacts.
#[derive(Debug, Clone, PartialEq)]
pub struct Clearance {
    /// What comes closest, e.g. `units[0].sprocket envelope`, `units[1].rear hitch`.
    pub part: String,
    /// The gap, m (≥ 0 in any attitude returned).
    pub distance: f64,
}

/// The vehicle at rest on a terrain.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainAttitude {
    /// The attitude, points in the vehicle frame (X from joint 0's front hitch, Z the
    /// terrain's height).
    pub attitude: StaticAttitude,
    /// The terrain x of the vehicle frame's origin, m: terrain x = frame X + this.
    pub origin_x: f64,
    /// Every contact, front to back, per track side.
    pub contacts: Vec<Contact>,
    /// The smallest gap between a sprocket or idler envelope, a hanging wheel's envelope
    /// or a rigid point of a unit (pivots, hitches, centre of mass) and the terrain.
    pub clearance: Clearance,
    /// Static solves spent placing the vehicle.
    pub placement_solves: usize,
}

/// Why there is no attitude on the terrain at the position.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TerrainSolveError {
    /// The static solve failed (strokes, cannot stand, below the ground, no equilibrium).
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The attitude needs a contact the model does not have yet.
    #[error(
        "at position {:.1} mm the vehicle would rest with {part} {why} (at x = {:.1} mm, z = {:.1} mm on the terrain): \
         contact there is not modelled yet, only road wheels on level ground",
        position * 1e3, point_x * 1e3, point_z * 1e3
    )]
    Unmodelled {
        /// The position asked for, m.
        position: f64,
        /// The part, e.g. `units[0].sprocket envelope`.
        part: String,
        /// What it does, e.g. `cuts 12.3 mm into the terrain`.
        why: String,
        /// Where, terrain x, m.
        point_x: f64,
        /// Where, z, m.
        point_z: f64,
    },
    /// The placement did not converge (the attitude jumps as the vehicle moves).
    #[error(
        "no attitude puts the track's leading edge at {:.3} mm: the nearest placement leaves it {:.3} mm away",
        position * 1e3, miss * 1e3
    )]
    Placement {
        /// The position asked for, m.
        position: f64,
        /// The leading edge's distance from it at the last placement, m.
        miss: f64,
    },
}

/// The first unit's track leading edge in the vehicle frame: its sprocket centre's X plus
/// the envelope radius.
fn leading_edge(vehicle: &Vehicle, attitude: &StaticAttitude) -> f64 {
    attitude.units[0].sprocket.x + vehicle.track().wheel_centre_height()
}

/// Solves the static attitude at `stroke_changes` (m, chain order) on `ground` (in its own
/// x), with the first unit's track leading edge at ground x = `position` (m).
///
/// ```
/// use atv_dynamics::{StaticSolver, solve_on_terrain};
/// use atv_terrain::Flat;
/// use atv_vehicle::Vehicle;
///
/// let vehicle = Vehicle::paper();
/// // On level ground the terrain solve is the flat one, wherever the vehicle stands.
/// let on = solve_on_terrain(&vehicle, &Flat::LEVEL, &[-0.026, -0.026], 1.5)?;
/// let flat = StaticSolver::new(&vehicle).solve_common(-0.026)?;
/// assert!((on.attitude.units[0].pitch - flat.units[0].pitch).abs() < 1e-9);
/// assert!(on.contacts.iter().all(|c| c.normal_force >= 0.0));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
///
/// [`TerrainSolveError`]: the static solve's, or a contact the model lacks
/// ([`TerrainSolveError::Unmodelled`]).
pub fn solve_on_terrain(
    vehicle: &Vehicle,
    ground: &dyn Ground,
    stroke_changes: &[f64],
    position: f64,
) -> Result<TerrainAttitude, TerrainSolveError> {
    // Frame x = terrain x + offset: Shifted's offset is where the terrain's x = 0 lies in
    // the frame, so the leading edge e (frame) sits at terrain e − offset.
    let mut solves = 0;
    let mut last: Option<(f64, StaticAttitude)> = None;
    let mut solve = |offset: f64| -> Result<f64, SolveError> {
        let shifted = Shifted { ground, offset };
        let solver = StaticSolver::on_ground(vehicle, &shifted);
        let hint: Option<Hint> = last.as_ref().map(|(_, a)| a.hint());
        let attitude = solver.solve_from(stroke_changes, hint.as_ref())?;
        solves += 1;
        let miss = leading_edge(vehicle, &attitude) - offset - position;
        last = Some((offset, attitude));
        Ok(miss)
    };
    // Start from the level attitude's leading edge.
    let level = StaticSolver::new(vehicle).solve(stroke_changes)?;
    let start = leading_edge(vehicle, &level) - position;
    let first = solve(start)?;
    let root = if first.abs() <= PLACEMENT_TOLERANCE {
        None
    } else {
        // g(offset) = miss falls with slope −1 (plus the attitude's small dependence on
        // the placement): Newton with that slope inside a bracket of ±10 m.
        let span = 10.0;
        Some(safeguarded_newton_1d(
            start - span,
            start + span,
            Sample {
                x: start,
                value: first,
                slope: -1.0,
            },
            &SafeguardedOptions {
                value_tolerance: PLACEMENT_TOLERANCE,
                width: 1e-15,
                max_iterations: MAX_PLACEMENT_SOLVES,
            },
            |offset| solve(offset).map(|miss| (miss, -1.0)),
        )?)
    };
    let Some((offset, attitude)) = last else {
        return Err(TerrainSolveError::Placement {
            position,
            miss: first,
        });
    };
    if let Some(root) = root
        && root.stopped != Stopped::Root
    {
        return Err(TerrainSolveError::Placement {
            position,
            miss: root.last.value,
        });
    }
    let shifted = Shifted { ground, offset };
    let contacts = contacts(vehicle, &shifted, &attitude, position)?;
    let clearance = clearance(vehicle, &shifted, &attitude);
    Ok(TerrainAttitude {
        attitude,
        origin_x: -offset,
        contacts,
        clearance,
        placement_solves: solves,
    })
}

/// The contacts of a solved attitude, after checking that every one is of a kind the
/// model has.
fn contacts(
    vehicle: &Vehicle,
    ground: &Shifted<'_>,
    attitude: &StaticAttitude,
    position: f64,
) -> Result<Vec<Contact>, TerrainSolveError> {
    let radius = vehicle.track().wheel_centre_height();
    let unmodelled = |part: String, why: String, point: Point| TerrainSolveError::Unmodelled {
        position,
        part,
        why,
        point_x: point.x - ground.offset,
        point_z: point.y,
    };
    let mut contacts = Vec::new();
    for (unit, body) in attitude.units.iter().enumerate() {
        for (wheel, w) in body.wheels.iter().enumerate() {
            let near = ground.nearest(w.centre);
            let part = ContactPart::Wheel(WheelId { unit, wheel });
            if w.state == WheelState::Free {
                if near.penetration(radius) > CONTACT_TOLERANCE {
                    return Err(unmodelled(
                        part.to_string(),
                        format!(
                            "hanging free but cutting {:.2} mm into the terrain",
                            near.penetration(radius) * 1e3
                        ),
                        near.point,
                    ));
                }
                continue;
            }
            if near.normal.x.abs() > LEVEL_NORMAL || near.penetration(radius) > CONTACT_TOLERANCE {
                return Err(unmodelled(
                    part.to_string(),
                    "resting on a terrain corner or slope".to_string(),
                    near.point,
                ));
            }
            contacts.push(Contact {
                part,
                point: near.point,
                normal: (near.normal.x, near.normal.y),
                normal_force: w.load * near.normal.y,
                tangential_force: 0.0,
            });
        }
        for (name, centre) in [("sprocket", body.sprocket), ("idler", body.idler)] {
            let near = ground.nearest(centre);
            // Over level ground the rule is the flat-ground model's: only the centre must
            // stay above it (pitched hard down, an envelope dips into the ground and
            // carries nothing); an envelope cutting into a terrain feature is refused.
            let over_level = ground
                .level_centre_height(centre.x - radius, centre.x + radius, radius)
                .is_some();
            if !over_level && near.penetration(radius) > CONTACT_TOLERANCE {
                return Err(unmodelled(
                    format!("units[{unit}].{name} envelope"),
                    format!(
                        "cutting {:.2} mm into the terrain",
                        near.penetration(radius) * 1e3
                    ),
                    near.point,
                ));
            }
        }
        // The lower run: straight spans below the sprocket, the road wheels and the
        // idler, front to back, each tangent to the two envelopes it joins.
        let circles: Vec<Point> = std::iter::once(body.sprocket)
            .chain(body.wheels.iter().map(|w| w.centre))
            .chain(std::iter::once(body.idler))
            .collect();
        for (index, pair) in circles.windows(2).enumerate() {
            let (a, b) = (pair[0], pair[1]);
            if let Some(corner) = corner_on_span(ground, a, b, radius) {
                let span = if index == 0 {
                    "track_span_front".to_string()
                } else if index + 2 == circles.len() {
                    "track_span_rear".to_string()
                } else {
                    format!("track_span[{index}]")
                };
                return Err(unmodelled(
                    format!("units[{unit}].{span}"),
                    "pressed by a terrain corner".to_string(),
                    corner,
                ));
            }
        }
    }
    Ok(contacts)
}

/// The smallest gap to the terrain of the envelopes that do not bear on it and of the
/// rigid points (measured to the nearest ground point, not straight down).
fn clearance(vehicle: &Vehicle, ground: &Shifted<'_>, attitude: &StaticAttitude) -> Clearance {
    let radius = vehicle.track().wheel_centre_height();
    let mut best = Clearance {
        part: String::new(),
        distance: f64::INFINITY,
    };
    let mut consider = |part: &dyn Fn() -> String, centre: Point, radius: f64| {
        let gap = ground.nearest(centre).distance - radius;
        if gap < best.distance {
            best = Clearance {
                part: part(),
                distance: gap,
            };
        }
    };
    for (unit, body) in attitude.units.iter().enumerate() {
        consider(
            &|| format!("units[{unit}].sprocket envelope"),
            body.sprocket,
            radius,
        );
        consider(
            &|| format!("units[{unit}].idler envelope"),
            body.idler,
            radius,
        );
        consider(
            &|| format!("units[{unit}].centre of mass"),
            body.centre_of_mass,
            0.0,
        );
        for (name, hitch) in [
            ("front hitch", body.front_hitch),
            ("rear hitch", body.rear_hitch),
        ] {
            if let Some(hitch) = hitch {
                consider(&|| format!("units[{unit}].{name}"), hitch, 0.0);
            }
        }
        for (wheel, w) in body.wheels.iter().enumerate() {
            consider(
                &|| format!("units[{unit}].wheels[{wheel}] pivot"),
                w.pivot,
                0.0,
            );
            if w.state == WheelState::Free {
                consider(
                    &|| format!("units[{unit}].wheels[{wheel}] envelope"),
                    w.centre,
                    radius,
                );
            }
        }
    }
    best
}

/// A terrain point above the straight span below circles of `radius` at `a` and `b` (the
/// common tangent on their lower side), if any: such a corner presses on the belt.
fn corner_on_span(ground: &Shifted<'_>, a: Point, b: Point, radius: f64) -> Option<Point> {
    let along = b - a;
    let length = along.norm();
    if length <= 0.0 {
        return None;
    }
    // The unit normal to the centre line on its lower side (a is ahead of b: along < 0
    // in x, so the lower side is (−along.y, along.x) / length turned to point down).
    let mut down = nalgebra::Vector2::new(-along.y, along.x) / length;
    if down.y > 0.0 {
        down = -down;
    }
    let (p, q) = (a + down * radius, b + down * radius);
    let (low, high) = (p.x.min(q.x), p.x.max(q.x));
    // The ground's height along the span at its vertices and ends; the span is straight,
    // so the terrain rises above it, if at all, at one of its points.
    let probe = |x: f64| -> Option<Point> {
        let t = if (q.x - p.x).abs() > 0.0 {
            (x - p.x) / (q.x - p.x)
        } else {
            0.0
        };
        let span_z = p.y + t * (q.y - p.y);
        let ground_z = ground.height_at(x);
        (ground_z - span_z > CONTACT_TOLERANCE).then(|| Point::new(x, ground_z))
    };
    ground
        .vertices_between(low, high)
        .into_iter()
        .find_map(probe)
}

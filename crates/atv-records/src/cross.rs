//! [`CrossRecord`]: `atv cross --format json`, a simulated crossing over a terrain.

use atv_planning::{CrossFailureReason, CrossSample, Crossing};
use serde::Serialize;

const MM: f64 = 1e3;

/// A crossing: the verdict and every sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct CrossRecord {
    /// The terrain's name.
    pub terrain: String,
    /// Whether the vehicle crosses.
    pub crosses: bool,
    /// The first failing instant, `null` when it crosses.
    pub failure: Option<CrossFailureRecord>,
    /// Position ranges `[from, to]` (mm) where the vehicle tipped or slid forward off its
    /// last equilibrium and no sample could be solved until `to`.
    pub drops_mm: Vec<[f64; 2]>,
    /// Every sample solved, in order.
    pub samples: Vec<CrossSampleRecord>,
}

/// The first failing instant.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct CrossFailureRecord {
    /// Time, s.
    pub time_s: f64,
    /// Position (start + travel of p_11), mm.
    pub position_mm: f64,
    /// `interference`, `traction`, `tips-over`, `stroke-limit` or `no-equilibrium`.
    pub kind: &'static str,
    /// Why, in words.
    pub reason: String,
}

/// One instant of a crossing.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct CrossSampleRecord {
    /// Time, s.
    pub time_s: f64,
    /// Position (start + travel of p_11), mm.
    pub position_mm: f64,
    /// Every cylinder's stroke change, mm, chain order.
    pub stroke_changes_mm: Vec<f64>,
    /// The front unit's pitch, deg.
    pub eta1_deg: f64,
    /// Every unit, front to back.
    pub units: Vec<CrossUnitRecord>,
    /// The smallest gap between a part that does not bear and the terrain, mm.
    pub min_clearance_mm: f64,
    /// That part.
    pub min_clearance_part: String,
    /// The friction coefficient the contacts need.
    pub required_friction: f64,
    /// The coefficient at the contact nearest to slipping.
    pub available_friction: f64,
    /// The tracks would have to brake harder than the ground allows: the vehicle slides
    /// or tips forward here (not a failure).
    pub slides: bool,
    /// Every contact, per track side.
    pub contacts: Vec<CrossContactRecord>,
}

/// One unit at one instant.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct CrossUnitRecord {
    /// Pitch, deg.
    pub pitch_deg: f64,
    /// Sprocket-centre height, mm.
    pub sprocket_height_mm: f64,
    /// Idler-centre height, mm.
    pub idler_height_mm: f64,
    /// Vertical ground force on one track side, N.
    pub track_load_n: f64,
}

/// One contact at one instant (per track side).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct CrossContactRecord {
    /// The part, e.g. `units[0].track_span_front`.
    pub part: String,
    /// The contact point on the terrain, mm.
    pub point_mm: [f64; 2],
    /// Normal force, N.
    pub normal_force_n: f64,
    /// Tangential force along the ground (forward on level ground), N.
    pub tangential_force_n: f64,
}

fn kind(reason: &CrossFailureReason) -> &'static str {
    match reason {
        CrossFailureReason::Interference { .. } => "interference",
        CrossFailureReason::Traction { .. } => "traction",
        CrossFailureReason::TipsOver(_) => "tips-over",
        CrossFailureReason::Stroke(_) => "stroke-limit",
        _ => "no-equilibrium",
    }
}

impl CrossSampleRecord {
    /// The record of one sample.
    pub fn new(s: &CrossSample) -> Self {
        let a = &s.attitude;
        CrossSampleRecord {
            time_s: s.time,
            position_mm: s.position * MM,
            stroke_changes_mm: s.stroke_changes.iter().map(|c| c * MM).collect(),
            eta1_deg: a.attitude.units[0].pitch.to_degrees(),
            units: a
                .attitude
                .units
                .iter()
                .map(|u| CrossUnitRecord {
                    pitch_deg: u.pitch.to_degrees(),
                    sprocket_height_mm: u.sprocket.y * MM,
                    idler_height_mm: u.idler.y * MM,
                    track_load_n: u.track_load,
                })
                .collect(),
            min_clearance_mm: a.clearance.distance * MM,
            min_clearance_part: a.clearance.part.clone(),
            required_friction: s.required_friction,
            slides: s.slides,
            available_friction: s.available_friction,
            contacts: a
                .contacts
                .iter()
                .map(|c| CrossContactRecord {
                    part: c.part.to_string(),
                    point_mm: [(c.point.x + a.origin_x) * MM, c.point.y * MM],
                    normal_force_n: c.normal_force,
                    tangential_force_n: c.tangential_force,
                })
                .collect(),
        }
    }
}

impl CrossRecord {
    /// The record of a crossing over the terrain named `terrain`.
    pub fn new(terrain: &str, crossing: &Crossing) -> Self {
        CrossRecord {
            terrain: terrain.to_string(),
            crosses: crossing.crosses(),
            failure: crossing.failure.as_ref().map(|f| CrossFailureRecord {
                time_s: f.time,
                position_mm: f.position * MM,
                kind: kind(&f.reason),
                reason: f.reason.to_string(),
            }),
            drops_mm: crossing
                .drops
                .iter()
                .map(|&(from, to)| [from * MM, to * MM])
                .collect(),
            samples: crossing
                .samples
                .iter()
                .map(CrossSampleRecord::new)
                .collect(),
        }
    }
}

//! `atv capability --obstacle KIND --format json`: the largest obstacle of a kind the
//! crossing simulation gets the vehicle over, with and without pitch adjustment, and
//! what stops it just above. The size's key names the kind's size and unit
//! (`height_mm`, `width_mm`, `rise_mm`, `angle_deg`), so the records serialise by hand.

use atv_planning::obstacle_capability::{ObstacleCapability, ObstacleKind, Reach, ScheduleReach};
use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

use crate::echo_mm;

/// One search's answer, sizes in file units (mm, degrees).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ObstacleReachRecord {
    /// The size's key, e.g. `height_mm`.
    pub size_key: &'static str,
    /// `plan` or `fixed stroke_change_mm = X`.
    pub schedule: String,
    /// `bracketed` (crosses at the size, fails one resolution above), `none_crosses`
    /// (even the smallest size tried fails), `all_cross` (the largest size tried
    /// crosses: the capability is at least that) or `outdone` (a candidate tried only
    /// where it could beat the plan and neutral: it fails at `first_failing`, at most one
    /// resolution above their best answer; `null` there when not simulated, one of them
    /// crossing the largest size tried).
    pub outcome: &'static str,
    /// The largest size found to cross (`null` when none does), under `size_key`.
    pub size: Option<f64>,
    /// The smallest size found to fail (`null` when all cross), under
    /// `first_failing_<size_key>`.
    pub first_failing: Option<f64>,
    /// What stops the vehicle at the first failing size.
    pub limiting_event: Option<String>,
    /// Where, mm: the leading edge's position at the failure (`null`: it never starts).
    pub limiting_position_mm: Option<f64>,
    /// A size above the first failing scan size that crosses again (the search assumes
    /// crossing is monotone in the size), under `crosses_again_<size_key>`.
    pub crosses_again: Option<f64>,
    /// Crossings whose outcome the search used.
    pub simulations: usize,
}

impl ObstacleReachRecord {
    /// The record of one search over `kind`.
    pub fn new(kind: &ObstacleKind, found: &ScheduleReach) -> Self {
        let file = |size: f64| kind.size_in_file_units(size);
        let event = found.reach.event();
        ObstacleReachRecord {
            size_key: kind.size_key(),
            schedule: found.schedule.to_string(),
            outcome: match found.reach {
                Reach::Bracketed { .. } => "bracketed",
                Reach::NoneCrosses { .. } => "none_crosses",
                Reach::Outdone { .. } => "outdone",
                _ => "all_cross",
            },
            size: found.reach.crosses().map(file),
            first_failing: found.reach.fails().map(file),
            limiting_event: event.map(ToString::to_string),
            limiting_position_mm: event.and_then(|e| e.position()).map(echo_mm),
            crosses_again: found.crosses_again.map(file),
            simulations: found.simulations,
        }
    }
}

impl Serialize for ObstacleReachRecord {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(8))?;
        map.serialize_entry(self.size_key, &self.size)?;
        map.serialize_entry("outcome", self.outcome)?;
        map.serialize_entry("schedule", &self.schedule)?;
        map.serialize_entry(
            &format!("first_failing_{}", self.size_key),
            &self.first_failing,
        )?;
        map.serialize_entry("limiting_event", &self.limiting_event)?;
        map.serialize_entry("limiting_position_mm", &self.limiting_position_mm)?;
        map.serialize_entry(
            &format!("crosses_again_{}", self.size_key),
            &self.crosses_again,
        )?;
        map.serialize_entry("simulations", &self.simulations)?;
        map.end()
    }
}

/// `atv capability --obstacle KIND --format json`.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ObstacleCapabilityRecord {
    /// The kind, as `atv terrain` names it.
    pub obstacle: &'static str,
    /// The lengths held fixed, mm, each with its key (`width_mm` of a wall, `depth_mm` of
    /// a trench, `run_mm` of stairs, `length_mm` of a slope).
    pub fixed: Vec<(&'static str, f64)>,
    /// The number of steps of stairs.
    pub count: Option<u32>,
    /// `mm` or `deg`: the unit of the searched size.
    pub unit: &'static str,
    /// The bracket's width, in `unit`.
    pub resolution: f64,
    /// The largest size tried, in `unit`.
    pub max: f64,
    /// The step of travel of every crossing, mm.
    pub step_mm: f64,
    /// With pitch adjustment: the best of the candidates.
    pub with_pitch: ObstacleReachRecord,
    /// Every cylinder at neutral.
    pub without_pitch: ObstacleReachRecord,
    /// Every schedule tried with pitch adjustment.
    pub with_pitch_candidates: Vec<ObstacleReachRecord>,
}

impl ObstacleCapabilityRecord {
    /// The record of a capability.
    pub fn new(capability: &ObstacleCapability) -> Self {
        let kind = &capability.kind;
        let fixed = match *kind {
            ObstacleKind::Wall { width } => vec![("width_mm", echo_mm(width))],
            ObstacleKind::Trench { depth } => vec![("depth_mm", echo_mm(depth))],
            ObstacleKind::Stairs { run, .. } => vec![("run_mm", echo_mm(run))],
            ObstacleKind::Slope { length } => vec![("length_mm", echo_mm(length))],
            _ => Vec::new(),
        };
        let record = |found| ObstacleReachRecord::new(kind, found);
        ObstacleCapabilityRecord {
            obstacle: kind.name(),
            fixed,
            count: match *kind {
                ObstacleKind::Stairs { count, .. } => Some(count),
                _ => None,
            },
            unit: if kind.size_is_angle() { "deg" } else { "mm" },
            resolution: kind.size_in_file_units(capability.request.resolution),
            max: kind.size_in_file_units(capability.request.max),
            step_mm: echo_mm(capability.request.cross.step),
            with_pitch: record(&capability.with_pitch),
            without_pitch: record(&capability.without_pitch),
            with_pitch_candidates: capability.candidates.iter().map(record).collect(),
        }
    }
}

impl Serialize for ObstacleCapabilityRecord {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(None)?;
        map.serialize_entry("obstacle", self.obstacle)?;
        for (key, value) in &self.fixed {
            map.serialize_entry(key, value)?;
        }
        if let Some(count) = self.count {
            map.serialize_entry("count", &count)?;
        }
        map.serialize_entry(&format!("resolution_{}", self.unit), &self.resolution)?;
        map.serialize_entry(&format!("max_{}", self.unit), &self.max)?;
        map.serialize_entry("step_mm", &self.step_mm)?;
        map.serialize_entry("with_pitch", &self.with_pitch)?;
        map.serialize_entry("without_pitch", &self.without_pitch)?;
        map.serialize_entry("with_pitch_candidates", &self.with_pitch_candidates)?;
        map.end()
    }
}

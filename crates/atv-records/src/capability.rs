//! `atv capability --format json`: each crossing phase's best height over its joint's
//! stroke range, the climbable wall, and for a given wall the smallest stroke per phase.

use atv_dynamics::StaticAttitude;
use atv_planning::capability::{Capability, Phase, PhaseClearance, PhaseReach};
use atv_vehicle::Vehicle;
use serde::Serialize;

use crate::chain::{JointRecord, UnitRecord};
use crate::{MM, echo_mm};

/// A two-unit vehicle's unit pitches (scripts read them).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct TwoUnitPitches {
    /// Front unit's pitch, degrees.
    pub eta1_deg: f64,
    /// Rear unit's pitch, degrees.
    pub eta2_deg: f64,
}

/// An attitude: a two-unit vehicle's pitches, and the chain for every vehicle.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PhaseAttitudeRecord {
    /// A two-unit vehicle's pitches.
    #[serde(flatten)]
    pub two_unit: Option<TwoUnitPitches>,
    /// Every unit, front to back.
    pub units: Vec<UnitRecord>,
    /// Every joint, front to back.
    pub joints: Vec<JointRecord>,
}

impl PhaseAttitudeRecord {
    /// The record of an attitude of `vehicle`.
    pub fn new(vehicle: &Vehicle, a: &StaticAttitude) -> Self {
        PhaseAttitudeRecord {
            two_unit: (vehicle.unit_count() == 2).then(|| TwoUnitPitches {
                eta1_deg: a.units[0].pitch.to_degrees(),
                eta2_deg: a.units[1].pitch.to_degrees(),
            }),
            units: UnitRecord::all(vehicle, &a.units),
            joints: JointRecord::all(&a.joints),
        }
    }

    /// Every unit's pitch, degrees, front to back.
    pub fn pitches_deg(&self) -> Vec<f64> {
        self.units.iter().map(|u| u.head.pitch_deg).collect()
    }
}

/// A phase's driving joint, 1-based.
fn joint_of(phase: Phase) -> usize {
    phase.joint + 1
}

/// One phase's best.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PhaseReachRecord {
    /// 1-based.
    pub phase: usize,
    /// The point that must clear the wall top.
    pub governing_point: String,
    /// Its symbol (`h_s1`, `h_I1`, `h_Amin`, …).
    pub symbol: String,
    /// The driving joint, 1-based.
    pub joint: usize,
    /// The best height over the joint's stroke range, mm.
    pub best_height_mm: f64,
    /// The stroke change giving it, mm.
    pub best_stroke_change_mm: f64,
    /// The attitude there.
    #[serde(flatten)]
    pub attitude: PhaseAttitudeRecord,
}

impl PhaseReachRecord {
    /// The record of one phase's reach.
    pub fn new(vehicle: &Vehicle, p: &PhaseReach) -> Self {
        PhaseReachRecord {
            phase: p.phase.number(),
            governing_point: p.phase.governing_point(),
            symbol: p.phase.symbol(),
            joint: joint_of(p.phase),
            best_height_mm: p.best_height * MM,
            best_stroke_change_mm: p.best_stroke_change * MM,
            attitude: PhaseAttitudeRecord::new(vehicle, &p.attitude),
        }
    }
}

/// One phase's smallest stroke for a wall.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct ClearanceRecord {
    /// 1-based.
    pub phase: usize,
    /// The point that must clear the wall top.
    pub governing_point: String,
    /// The driving joint, 1-based.
    pub joint: usize,
    /// The exact smallest stroke change, mm.
    pub stroke_change_mm: f64,
    /// Rounded out to whole millimetres, mm.
    pub whole_mm_stroke_change_mm: f64,
    /// The governing point's height at the whole-millimetre stroke, mm.
    pub governing_height_mm: f64,
    /// The attitude there.
    #[serde(flatten)]
    pub attitude: PhaseAttitudeRecord,
}

impl ClearanceRecord {
    /// The record of one phase's clearance.
    pub fn new(vehicle: &Vehicle, c: &PhaseClearance) -> Self {
        ClearanceRecord {
            phase: c.phase.number(),
            governing_point: c.phase.governing_point(),
            joint: joint_of(c.phase),
            stroke_change_mm: c.stroke_change * MM,
            whole_mm_stroke_change_mm: (c.whole_mm_stroke_change * MM).round(),
            governing_height_mm: c.phase.height(&c.attitude) * MM,
            attitude: PhaseAttitudeRecord::new(vehicle, &c.attitude),
        }
    }
}

/// `atv capability --format json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct CapabilityRecord {
    /// The first unit's sprocket height standing level: what a vehicle that cannot pitch
    /// climbs, mm.
    pub level_sprocket_height_mm: f64,
    /// The climbable wall, mm.
    pub climbable_wall_height_mm: f64,
    /// Its gain over the level sprocket height, percent.
    pub improvement_percent: f64,
    /// The phase that limits it, 1-based.
    pub limiting_phase: usize,
    /// Its governing point.
    pub limiting_point: String,
    /// The common stroke-change range searched, mm.
    pub stroke_change_min_mm: f64,
    /// Its upper end, mm.
    pub stroke_change_max_mm: f64,
    /// Every phase's best.
    pub phases: Vec<PhaseReachRecord>,
    /// The wall asked for, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wall_height_mm: Option<f64>,
    /// What each phase needs for it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clearances: Option<Vec<ClearanceRecord>>,
}

impl CapabilityRecord {
    /// The record of a capability of `vehicle`, with the clearances for a wall of
    /// `wall` (m) when given.
    pub fn new(
        vehicle: &Vehicle,
        reach: &Capability,
        wall: Option<(f64, &[PhaseClearance])>,
    ) -> Self {
        let limiting = reach.limiting();
        CapabilityRecord {
            level_sprocket_height_mm: reach.level_sprocket_height * MM,
            climbable_wall_height_mm: reach.wall_height() * MM,
            improvement_percent: 100.0 * reach.improvement(),
            limiting_phase: limiting.phase.number(),
            limiting_point: limiting.phase.governing_point(),
            stroke_change_min_mm: reach.stroke_range.0 * MM,
            stroke_change_max_mm: reach.stroke_range.1 * MM,
            phases: reach
                .phases
                .iter()
                .map(|p| PhaseReachRecord::new(vehicle, p))
                .collect(),
            wall_height_mm: wall.map(|(height, _)| echo_mm(height)),
            clearances: wall.map(|(_, clearances)| {
                clearances
                    .iter()
                    .map(|c| ClearanceRecord::new(vehicle, c))
                    .collect()
            }),
        }
    }
}

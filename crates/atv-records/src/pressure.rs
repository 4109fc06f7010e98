//! `atv pressure --format json`: each unit's track–ground pressure at rest, linear and
//! quadratic, with its wheels.

use atv_contact::{Pressure, PressureModel};
use atv_dynamics::{StaticAttitude, UnitAttitude};
use atv_vehicle::Vehicle;
use serde::Serialize;

use crate::chain::{JointRecord, UnitHeadRecord, WheelRecord, display_name};
use crate::{MM, echo_mm};

/// kilopascals per pascal.
const KPA: f64 = 1e-3;

/// One wheel under a track.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PressureWheelRecord {
    /// 1-based, front to back.
    pub wheel: usize,
    /// From the contact midpoint, forward positive, mm.
    pub x_mm: f64,
    /// The chain's keys: `centre_mm` [x, z] in the ground frame of the solve, `load_n`,
    /// `state`.
    #[serde(flatten)]
    pub chain: WheelRecord,
}

/// One sample of a distribution.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PressureSampleRecord {
    /// From the contact midpoint, mm.
    pub x_mm: f64,
    /// Pressure, kPa.
    pub pressure_kpa: f64,
}

/// One pressure law under one track.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct DistributionRecord {
    /// `linear` or `quadratic`.
    pub model: &'static str,
    /// Smallest pressure, kPa.
    pub min_pressure_kpa: f64,
    /// Where, mm.
    pub min_at_x_mm: f64,
    /// Whether it goes below zero somewhere (the law's limit).
    pub goes_negative: bool,
    /// Its resultant force, N.
    pub force_n: f64,
    /// Its moment, N·m.
    pub moment_n_m: f64,
    /// Evenly spaced samples along the contact.
    pub samples: Vec<PressureSampleRecord>,
}

/// The name of a pressure law in output.
pub fn model_name(model: PressureModel) -> &'static str {
    model.name()
}

impl DistributionRecord {
    /// The record of a pressure distribution sampled at `points` points.
    pub fn new(p: &Pressure, points: usize) -> Self {
        let (x, minimum) = p.minimum();
        DistributionRecord {
            model: model_name(p.model),
            min_pressure_kpa: minimum * KPA,
            min_at_x_mm: x * MM,
            goes_negative: p.goes_negative(),
            force_n: p.force(),
            moment_n_m: p.moment(),
            samples: p
                .samples(points)
                .into_iter()
                .map(|(x, value)| PressureSampleRecord {
                    x_mm: x * MM,
                    pressure_kpa: value * KPA,
                })
                .collect(),
        }
    }
}

/// One unit: the chain's unit keys and its track's pressure.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PressureUnitRecord {
    /// Display name (the file's, or `unit k`).
    pub unit: String,
    /// Name, mass, pitch, centre of mass.
    #[serde(flatten)]
    pub head: UnitHeadRecord,
    /// Track contact length, mm.
    pub contact_length_mm: f64,
    /// Load on the track side, N.
    pub wheel_force_n: f64,
    /// Every wheel, front to back.
    pub wheels: Vec<PressureWheelRecord>,
    /// One per law; empty when no wheel is on the ground (a lone wheel spreads its load
    /// over one wheel spacing).
    pub distributions: Vec<DistributionRecord>,
}

impl PressureUnitRecord {
    /// Unit `index` of `vehicle` in an attitude, under each of `models`.
    pub fn new(
        vehicle: &Vehicle,
        index: usize,
        unit: &UnitAttitude,
        models: &[PressureModel],
        points: usize,
    ) -> Self {
        let grounded = unit.grounded_wheels();
        // x is measured from the middle of the grounded wheels, where the laws put it.
        let middle = match (grounded.first(), grounded.last()) {
            (Some(first), Some(last)) => 0.5 * (first.0 + last.0),
            _ => 0.0,
        };
        let width = vehicle.track().width;
        let patch = vehicle.units()[index].pivot_pitch();
        let distributions = models
            .iter()
            .filter_map(|&model| Pressure::from_grounded(model, width, &grounded, patch).ok())
            .map(|p| DistributionRecord::new(&p, points))
            .collect();
        PressureUnitRecord {
            unit: display_name(vehicle, index),
            head: UnitHeadRecord::new(vehicle, index, unit),
            contact_length_mm: unit.contact_length * MM,
            wheel_force_n: unit.track_load,
            wheels: unit
                .wheels
                .iter()
                .enumerate()
                .map(|(index, w)| PressureWheelRecord {
                    wheel: index + 1,
                    x_mm: (w.centre.x - middle) * MM,
                    chain: WheelRecord::new(w),
                })
                .collect(),
            distributions,
        }
    }
}

/// A two-unit vehicle's strokes and pitches at the top level (scripts read them).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PressureTwoUnitKeys {
    /// Front cylinder's stroke change, mm, as asked.
    pub front_stroke_change_mm: f64,
    /// Rear cylinder's stroke change, mm, as asked.
    pub rear_stroke_change_mm: f64,
    /// Front unit's pitch, degrees.
    pub eta1_deg: f64,
    /// Rear unit's pitch, degrees.
    pub eta2_deg: f64,
}

/// `atv pressure --format json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PressureRecord {
    /// A two-unit vehicle's keys.
    #[serde(flatten)]
    pub two_unit: Option<PressureTwoUnitKeys>,
    /// Every cylinder, chain order, mm, as asked.
    pub stroke_changes_mm: Vec<f64>,
    /// Every unit, front to back.
    pub units: Vec<PressureUnitRecord>,
    /// Every joint, front to back.
    pub joints: Vec<JointRecord>,
}

impl PressureRecord {
    /// The pressures under `vehicle` at rest in `attitude`, under each of `models`,
    /// sampled at `points` points along each contact.
    pub fn new(
        vehicle: &Vehicle,
        attitude: &StaticAttitude,
        models: &[PressureModel],
        points: usize,
    ) -> Self {
        let stroke_changes_mm: Vec<f64> = attitude
            .joints
            .iter()
            .flat_map(|j| {
                [
                    j.mechanism.front.stroke_change,
                    j.mechanism.rear.stroke_change,
                ]
            })
            .map(echo_mm)
            .collect();
        PressureRecord {
            two_unit: (vehicle.unit_count() == 2).then(|| PressureTwoUnitKeys {
                front_stroke_change_mm: stroke_changes_mm[0],
                rear_stroke_change_mm: stroke_changes_mm[1],
                eta1_deg: attitude.units[0].pitch.to_degrees(),
                eta2_deg: attitude.units[1].pitch.to_degrees(),
            }),
            stroke_changes_mm,
            units: attitude
                .units
                .iter()
                .enumerate()
                .map(|(index, unit)| PressureUnitRecord::new(vehicle, index, unit, models, points))
                .collect(),
            joints: JointRecord::all(&attitude.joints),
        }
    }
}

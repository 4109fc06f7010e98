//! The design space of a vehicle: whether it stands on its road wheels at mid-stroke, and
//! over which common strokes it does.
//!
//! A vehicle file can be valid field by field and still describe a machine the model
//! cannot put on the ground: a pitch mechanism that sits far from level at mid-stroke
//! bends the chain so far that a unit tips until its road-wheel arms pass the vertical,
//! or rests with a hitch in the ground. [`check_design`] is what `atv vehicle check` adds
//! to the field checks: the vehicle must stand at mid-stroke (every cylinder at the middle
//! of its stroke), and it reports the common strokes at which it stands, so a vehicle
//! whose range runs into interference says so before a sweep finds out.

use atv_kinematics::MechanismState;
use atv_kinematics::mechanism::common_stroke_change_range;
use atv_numeric::grid;
use atv_vehicle::Vehicle;
use thiserror::Error;

use crate::statics::{SolveError, StaticSolver};
use crate::sweep::sweep_common;

/// How far from level (rad) a pitch mechanism may sit at mid-stroke: 30°, more than the
/// paper vehicle's whole half-swing (it sits level at mid-stroke and swings ±24° over its
/// stroke). A chain bent further at rest stands on a few wheels with arms near the
/// vertical, at the edge of the trailing-arm model; of random vehicles made from the
/// paper's by scaling every field by 0.7–1.3 this refuses about one in three that pass
/// the field checks (tests/design_space.rs).
pub const MAX_MID_STROKE_MECHANISM_ANGLE: f64 = 30.0 * std::f64::consts::PI / 180.0;

/// Common stroke changes sampled by [`check_design`] over the common range.
pub const DESIGN_SAMPLES: usize = 100;

/// Why a vehicle is outside the model's design space.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DesignError {
    /// A pitch mechanism sits more than [`MAX_MID_STROKE_MECHANISM_ANGLE`] from level
    /// at mid-stroke.
    #[error(
        "joints[{joint}]: at mid-stroke the pitch mechanism sits {:.1}° from level ({} cylinder side, η_A{}); \
         the model takes at most {:.0}° (the paper vehicle's sits level): check the cylinder's a_mm, b_mm, phi_deg \
         and stroke range",
        angle.abs().to_degrees(),
        if *rear { "rear" } else { "front" },
        if *rear { 2 } else { 1 },
        MAX_MID_STROKE_MECHANISM_ANGLE.to_degrees()
    )]
    FarFromLevel {
        /// The joint, front = 0.
        joint: usize,
        /// Whether it is the rear cylinder's side (η_A2); else the front's (η_A1).
        rear: bool,
        /// The mechanism angle at mid-stroke, rad.
        angle: f64,
    },
    /// At mid-stroke the vehicle has no attitude on its road wheels.
    #[error(
        "the vehicle does not stand on its road wheels at mid-stroke{}: {error}",
        mechanism_note(mechanism_angles)
    )]
    AtMidStroke {
        /// Why: [`SolveError::CannotStand`], [`SolveError::BelowGround`], …
        error: SolveError,
        /// Each joint's mechanism angles (η_A1, η_A2) at mid-stroke, rad.
        mechanism_angles: Vec<(f64, f64)>,
    },
}

/// Names the joints whose mechanism sits more than 10° from level at mid-stroke (the
/// paper vehicle's is level): the usual cause.
fn mechanism_note(angles: &[(f64, f64)]) -> String {
    let far: Vec<String> = angles
        .iter()
        .enumerate()
        .filter(|(_, (front, rear))| front.abs().max(rear.abs()) > 10f64.to_radians())
        .map(|(k, (front, rear))| {
            format!(
                "joints[{k}] at η_A1 {:.1}°, η_A2 {:.1}°",
                front.to_degrees(),
                rear.to_degrees()
            )
        })
        .collect();
    if far.is_empty() {
        String::new()
    } else {
        format!(
            " (the pitch mechanism sits far from level there: {}; the paper vehicle's is level)",
            far.join(", ")
        )
    }
}

/// How a common stroke change fared in [`check_design`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StandOutcome {
    /// An attitude on the road wheels.
    Stands,
    /// The chain tips until a unit's arms pass the vertical ([`SolveError::CannotStand`]).
    CannotStand,
    /// A rigid part below the ground ([`SolveError::BelowGround`]).
    Interference,
    /// Anything else (a solver failure).
    NoAttitude,
}

/// What the outcome means, for people: "stands on its road wheels", …
impl std::fmt::Display for StandOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StandOutcome::Stands => "stands on its road wheels",
            StandOutcome::CannotStand => {
                "cannot stand on its road wheels (a unit tips until its arms pass the vertical)"
            }
            StandOutcome::Interference => "interference (a rigid part would be below the ground)",
            StandOutcome::NoAttitude => "no attitude found",
        })
    }
}

impl StandOutcome {
    fn of(result: &Result<crate::StaticAttitude, SolveError>) -> Self {
        match result {
            Ok(_) => StandOutcome::Stands,
            Err(SolveError::CannotStand { .. }) => StandOutcome::CannotStand,
            Err(SolveError::BelowGround { .. }) => StandOutcome::Interference,
            Err(_) => StandOutcome::NoAttitude,
        }
    }
}

/// The design space along the common stroke changes.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSpace {
    /// The common stroke-change range of the cylinders, m.
    pub common_range: (f64, f64),
    /// The sampled common stroke changes (m) with their outcome, in order.
    pub samples: Vec<(f64, StandOutcome)>,
}

impl DesignSpace {
    /// The contiguous sampled range around mid-stroke in which the vehicle stands, m.
    pub fn standing_range(&self) -> (f64, f64) {
        let middle = self
            .samples
            .iter()
            .position(|(change, _)| *change >= 0.0)
            .unwrap_or(0);
        let stands = |i: &usize| self.samples[*i].1 == StandOutcome::Stands;
        let first = (0..=middle)
            .rev()
            .take_while(stands)
            .last()
            .unwrap_or(middle);
        let last = (middle..self.samples.len())
            .take_while(stands)
            .last()
            .unwrap_or(middle);
        (self.samples[first].0, self.samples[last].0)
    }

    /// Whether every sample stands.
    pub fn stands_everywhere(&self) -> bool {
        self.samples
            .iter()
            .all(|(_, outcome)| *outcome == StandOutcome::Stands)
    }
}

/// Checks that every pitch mechanism of `vehicle` sits within
/// [`MAX_MID_STROKE_MECHANISM_ANGLE`] of level at mid-stroke and that the vehicle stands
/// on its road wheels there, and samples the common
/// stroke changes ([`DESIGN_SAMPLES`] of them, ends included, plus mid-stroke).
///
/// # Errors
///
/// [`DesignError::FarFromLevel`] for a mechanism far from level at mid-stroke,
/// [`DesignError::AtMidStroke`] when the vehicle has no attitude there.
///
/// ```
/// use atv_dynamics::check_design;
/// use atv_vehicle::Vehicle;
///
/// let space = check_design(&Vehicle::paper())?;
/// // The paper vehicle stands on its wheels over its whole ±50 mm range.
/// assert!(space.stands_everywhere());
/// let (from, to) = space.standing_range();
/// assert!((from + 0.050).abs() < 1e-12 && (to - 0.050).abs() < 1e-12);
/// # Ok::<(), atv_dynamics::DesignError>(())
/// ```
pub fn check_design(vehicle: &Vehicle) -> Result<DesignSpace, DesignError> {
    let neutral = vec![0.0; vehicle.cylinder_count()];
    let mechanism_angles: Vec<(f64, f64)> = MechanismState::chain(vehicle, &neutral)
        .map(|states| states.iter().map(MechanismState::angles).collect())
        .unwrap_or_default();
    for (joint, &(front, rear)) in mechanism_angles.iter().enumerate() {
        for (angle, rear) in [(front, false), (rear, true)] {
            if angle.abs() > MAX_MID_STROKE_MECHANISM_ANGLE {
                return Err(DesignError::FarFromLevel { joint, rear, angle });
            }
        }
    }
    if let Err(error) = StaticSolver::new(vehicle).solve(&neutral) {
        return Err(DesignError::AtMidStroke {
            error,
            mechanism_angles,
        });
    }
    let (low, high) = common_stroke_change_range(vehicle.joints());
    let mut changes: Vec<f64> = grid::by_count(low, high, DESIGN_SAMPLES - 1).collect();
    if let Err(at) = changes.binary_search_by(|c| c.total_cmp(&0.0)) {
        changes.insert(at, 0.0);
    }
    let samples = sweep_common(vehicle, &changes)
        .iter()
        .zip(&changes)
        .map(|(result, &change)| (change, StandOutcome::of(result)))
        .collect();
    Ok(DesignSpace {
        common_range: (low, high),
        samples,
    })
}

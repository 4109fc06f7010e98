//! Which vertical walls the vehicle can climb by pitching (paper Section 4.3.4, for a chain
//! of any number of units).
//!
//! Crossing a wall goes through a sequence of phases generated from the chain, each
//! governed by one point that must clear the wall top: the first unit's sprocket (climbing
//! on), then for every unit its idler (the unit over the edge) and, between units, the
//! joint's lower hitch (the joint over the edge). A chain of N units has 2N such phases
//! (the plan adds a recovery); for two units they are the paper's four: front sprocket
//! h_s1, front idler h_I1, lowest hitch h_Amin, rear idler h_I2.
//!
//! Each phase is driven by one joint, both of its cylinders moved by the same stroke
//! change, every other joint held at neutral: the first unit's sprocket and idler by
//! joint 0, a joint's hitches by that joint, a later unit's idler by the joint ahead of
//! it (which pitches that unit's rear up). Done the paper's way, the highest climbable
//! wall is the smallest over the phases of the best height that phase's point reaches
//! anywhere in its joint's stroke range.

use std::fmt;
use std::sync::{Arc, Mutex};

use atv_dynamics::{SolveError, StaticAttitude, StaticSolver, sweep_strokes};
use atv_kinematics::level_attitude;
use atv_kinematics::mechanism::common_stroke_change_range;
use atv_numeric::{GridError, Stop, bisect_predicate, by_count, count_for_step, maximise_golden};
use atv_vehicle::Vehicle;
use thiserror::Error;

/// The point that governs a crossing phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Governing {
    /// A unit's drive sprocket must reach the wall top (h_s).
    Sprocket {
        /// Unit index, 0-based.
        unit: usize,
    },
    /// A unit's idler must clear the edge (h_I).
    Idler {
        /// Unit index, 0-based.
        unit: usize,
    },
    /// A joint's lower hitch must clear the edge (h_Amin).
    Hitch {
        /// Joint index, 0-based.
        joint: usize,
    },
}

/// The point, 1-based: `unit 1 sprocket`, `unit 2 idler`, `joint 1 lowest hitch`
/// ([`Phase::governing_point`] names units by their file names).
impl std::fmt::Display for Governing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Governing::Sprocket { unit } => write!(f, "unit {} sprocket", unit + 1),
            Governing::Idler { unit } => write!(f, "unit {} idler", unit + 1),
            Governing::Hitch { joint } => write!(f, "joint {} lowest hitch", joint + 1),
        }
    }
}

/// One phase of a vertical-wall crossing: its number, the point that governs it and the
/// joint that drives it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Phase {
    /// 1-based phase number.
    pub number: usize,
    /// The point that must clear the wall top.
    pub governing: Governing,
    /// The joint whose cylinders lift it (0-based).
    pub joint: usize,
    /// Units in the chain (names depend on it: "front"/"rear" for two units).
    units: usize,
}

/// The crossing phases of a chain of `units` units, in order (2N of them).
pub fn phases(units: usize) -> Vec<Phase> {
    let mut points = vec![
        Governing::Sprocket { unit: 0 },
        Governing::Idler { unit: 0 },
    ];
    for joint in 0..units.saturating_sub(1) {
        points.push(Governing::Hitch { joint });
        points.push(Governing::Idler { unit: joint + 1 });
    }
    points
        .into_iter()
        .enumerate()
        .map(|(index, governing)| Phase {
            number: index + 1,
            joint: match governing {
                Governing::Sprocket { .. } | Governing::Idler { unit: 0 } => 0,
                Governing::Idler { unit } => unit - 1,
                Governing::Hitch { joint } => joint,
            },
            governing,
            units,
        })
        .collect()
}

impl Phase {
    /// 1-based phase number.
    pub fn number(self) -> usize {
        self.number
    }

    /// A unit's name in phase descriptions: "front"/"rear" for a two-unit vehicle,
    /// "unit k" (1-based) for longer chains.
    fn unit_name(self, unit: usize) -> String {
        match (self.units, unit) {
            (2, 0) => "front".to_string(),
            (2, _) => "rear".to_string(),
            _ => format!("unit {}", unit + 1),
        }
    }

    /// The governing point, as a short name.
    pub fn governing_point(self) -> String {
        match self.governing {
            Governing::Sprocket { unit } => format!("{} sprocket", self.unit_name(unit)),
            Governing::Idler { unit } => format!("{} idler", self.unit_name(unit)),
            Governing::Hitch { .. } if self.units == 2 => "lowest hitch".to_string(),
            Governing::Hitch { joint } => format!("joint {} lowest hitch", joint + 1),
        }
    }

    /// The governing point's symbol in the paper's notation.
    pub fn symbol(self) -> String {
        match self.governing {
            Governing::Sprocket { unit } => format!("h_s{}", unit + 1),
            Governing::Idler { unit } => format!("h_I{}", unit + 1),
            Governing::Hitch { .. } if self.units == 2 => "h_Amin".to_string(),
            Governing::Hitch { joint } => format!("h_Amin{}", joint + 1),
        }
    }

    /// What happens in the phase, e.g. "front idler over the edge".
    pub fn description(self) -> String {
        match self.governing {
            Governing::Sprocket { unit } => {
                format!("{} sprocket onto the wall", self.unit_name(unit))
            }
            Governing::Idler { unit } => format!("{} idler over the edge", self.unit_name(unit)),
            Governing::Hitch { .. } if self.units == 2 => "joint over the edge".to_string(),
            Governing::Hitch { joint } => format!("joint {} over the edge", joint + 1),
        }
    }

    /// Height of the governing point above the ground in an attitude, m.
    pub fn height(self, attitude: &StaticAttitude) -> f64 {
        match self.governing {
            Governing::Sprocket { unit } => attitude.units[unit].sprocket_height(),
            Governing::Idler { unit } => attitude.units[unit].idler_height(),
            Governing::Hitch { joint } => attitude.joints[joint].lowest_hitch_height(),
        }
    }

    /// The stroke changes (m, chain order) with this phase's joint at `change` and every
    /// other joint at neutral.
    pub fn stroke_changes(self, cylinders: usize, change: f64) -> Vec<f64> {
        let mut changes = vec![0.0; cylinders];
        changes[2 * self.joint] = change;
        changes[2 * self.joint + 1] = change;
        changes
    }
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "phase {} ({} {})",
            self.number,
            self.governing_point(),
            self.symbol()
        )
    }
}

/// Why a capability question has no answer.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CapabilityError {
    /// An attitude in the stroke range could not be solved (the solver's failure; a
    /// stroke at which the vehicle cannot stand or interferes is left out instead).
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The vehicle has no attitude anywhere in the stroke range of a phase's joint.
    #[error(
        "{phase}: the vehicle has no attitude at any stroke change of joints[{}] from {:+.2} to {:+.2} mm \
         (it cannot stand on its road wheels, or a rigid part would be below the ground)",
        phase.joint, range.0 * 1e3, range.1 * 1e3
    )]
    NowhereStands {
        /// The phase.
        phase: Phase,
        /// The stroke range searched, m.
        range: (f64, f64),
    },
    /// The wall is higher than some phase's point can reach anywhere in the stroke range.
    #[error(
        "a {:.2} mm wall is not climbable: {phase} reaches at most {:.2} mm (at stroke change {:+.2} mm)",
        wall_height * 1e3, best_height * 1e3, best_stroke_change * 1e3
    )]
    NotClimbable {
        /// The wall asked about, m.
        wall_height: f64,
        /// The first phase that cannot clear it.
        phase: Phase,
        /// The best that phase's point reaches, m.
        best_height: f64,
        /// The stroke change giving it, m.
        best_stroke_change: f64,
    },
    /// A search step that is not a positive length.
    #[error("the search step must be a number > 0 m, got {0:e} m")]
    BadStep(f64),
    /// A search step so fine the grid would not fit in memory.
    #[error("a search step of {step:e} m asks for {points:.3e} grid points; at most {max}")]
    TooFine {
        /// The step, m.
        step: f64,
        /// The grid points it would take.
        points: f64,
        /// The most allowed.
        max: usize,
    },
}

/// The best a phase's governing point reaches over the stroke range.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PhaseReach {
    /// The phase.
    pub phase: Phase,
    /// Highest the point gets, m.
    pub best_height: f64,
    /// Stroke change that gives it, m.
    pub best_stroke_change: f64,
    /// The attitude there.
    pub attitude: StaticAttitude,
}

/// The highest wall the vehicle can climb with pitch adjustment.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Capability {
    /// Front-sprocket height standing level: the wall a rigid vehicle could climb, m.
    pub level_sprocket_height: f64,
    /// Each phase's best, in phase order.
    pub phases: Vec<PhaseReach>,
    /// Stroke-change range searched (the driving joint's two cylinders together), m.
    pub stroke_range: (f64, f64),
}

impl Capability {
    /// The phase whose best is lowest: it sets the climbable wall.
    pub fn limiting(&self) -> &PhaseReach {
        self.phases
            .iter()
            .min_by(|a, b| a.best_height.total_cmp(&b.best_height))
            .expect("a chain has at least four phases")
    }

    /// The highest climbable wall, m.
    pub fn wall_height(&self) -> f64 {
        self.limiting().best_height
    }

    /// Improvement over the level sprocket height, as a fraction (1.254 = +125.4 %).
    pub fn improvement(&self) -> f64 {
        self.wall_height() / self.level_sprocket_height - 1.0
    }
}

/// Smallest stroke change with which one phase clears a wall.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PhaseClearance {
    /// The phase.
    pub phase: Phase,
    /// Smallest |stroke change| (signed) of the phase's joint at which the point reaches
    /// the wall top, m.
    pub stroke_change: f64,
    /// Smallest whole-millimetre |stroke change| (signed) at which it clears, m.
    pub whole_mm_stroke_change: f64,
    /// The attitude at the whole-millimetre stroke change.
    pub attitude: StaticAttitude,
}

/// The heights of every phase's point along a grid of stroke changes of its joint.
struct Grid {
    changes: Vec<f64>,
    /// Per phase, the heights at each grid point.
    heights: Vec<Vec<f64>>,
    /// Per joint, the attitudes at each grid point (shared by the phases it drives);
    /// `None` where the vehicle has none (see [`standing`]).
    by_joint: Vec<Vec<Option<StaticAttitude>>>,
    /// Per phase, its joint.
    joint_of: Vec<usize>,
}

impl Grid {
    /// The attitude at grid point `index` for phase number `phase` (0-based).
    fn attitude(&self, phase: usize, index: usize) -> Option<&StaticAttitude> {
        self.by_joint[self.joint_of[phase]][index].as_ref()
    }
}

/// The attitude, or `None` at a stroke where the vehicle has none a user could act on —
/// it cannot stand on its road wheels, or would rest with a rigid part in the ground: such
/// strokes are not part of any crossing, so the searches leave them out (their height is
/// −∞). A solver failure stays an error.
fn standing(
    result: Result<StaticAttitude, SolveError>,
) -> Result<Option<StaticAttitude>, SolveError> {
    match result {
        Ok(attitude) => Ok(Some(attitude)),
        Err(SolveError::CannotStand { .. } | SolveError::BelowGround { .. }) => Ok(None),
        Err(error) => Err(error),
    }
}

/// The grid for `vehicle` at `step`, from [`GRIDS`] when made already: it does not
/// depend on the wall, and a capability search plans every wall height it tries with
/// the same vehicle and step (one grid is ~3 % of the four-unit wall capability, 16 plans).
fn grid(vehicle: &Vehicle, step: f64) -> Result<Arc<Grid>, CapabilityError> {
    let made =
        |(v, s, _): &&(Vehicle, f64, Arc<Grid>)| s.to_bits() == step.to_bits() && v == vehicle;
    if let Some((_, _, grid)) = GRIDS
        .lock()
        .ok()
        .and_then(|grids| grids.iter().find(made).cloned())
    {
        return Ok(grid);
    }
    let grid = Arc::new(make_grid(vehicle, step)?);
    if let Ok(mut grids) = GRIDS.lock() {
        if grids.len() >= KEPT_GRIDS {
            grids.remove(0);
        }
        grids.push((vehicle.clone(), step, Arc::clone(&grid)));
    }
    Ok(grid)
}

/// The last grids made (the vehicle, the step and the grid), oldest first.
static GRIDS: Mutex<Vec<(Vehicle, f64, Arc<Grid>)>> = Mutex::new(Vec::new());

/// How many grids [`GRIDS`] keeps (each a static attitude at every grid point of every
/// driving joint).
const KEPT_GRIDS: usize = 4;

fn make_grid(vehicle: &Vehicle, step: f64) -> Result<Grid, CapabilityError> {
    let (low, high) = stroke_range(vehicle);
    let intervals =
        count_for_step(low, high, step, MAX_GRID_POINTS).map_err(|error| match error {
            GridError::TooManyPoints { intervals, .. } => CapabilityError::TooFine {
                step,
                points: intervals + 1.0,
                max: MAX_GRID_POINTS,
            },
            _ => CapabilityError::BadStep(step),
        })?;
    // Evenly spaced, both ends included whatever the step.
    let changes: Vec<f64> = by_count(low, high, intervals).collect();
    let phases = phases(vehicle.unit_count());
    let cylinders = vehicle.cylinder_count();
    // One sweep per driving joint, shared by the phases it drives.
    let mut by_joint: Vec<Vec<Option<StaticAttitude>>> = vec![Vec::new(); vehicle.joints().len()];
    for phase in &phases {
        if by_joint[phase.joint].is_empty() {
            let points: Vec<Vec<f64>> = changes
                .iter()
                .map(|&d| phase.stroke_changes(cylinders, d))
                .collect();
            by_joint[phase.joint] = sweep_strokes(vehicle, &points)
                .into_iter()
                .map(standing)
                .collect::<Result<Vec<_>, _>>()?;
        }
    }
    let heights = phases
        .iter()
        .map(|phase| {
            by_joint[phase.joint]
                .iter()
                .map(|a| a.as_ref().map_or(f64::NEG_INFINITY, |a| phase.height(a)))
                .collect()
        })
        .collect();
    Ok(Grid {
        changes,
        heights,
        joint_of: phases.iter().map(|phase| phase.joint).collect(),
        by_joint,
    })
}

/// Most grid points a search step may ask for.
const MAX_GRID_POINTS: usize = 1_000_000;

/// The stroke changes every phase searches (m): the range every cylinder can take.
fn stroke_range(vehicle: &Vehicle) -> (f64, f64) {
    common_stroke_change_range(vehicle.joints())
}

/// Golden-section maximum over the stroke change d ∈ [a, b] (m) of `phase`'s joint of
/// `value` of the static attitude there, to 1e-9 m: for a quantity smooth and unimodal
/// between two grid neighbours. Returns the stroke change and the attitude there.
pub fn maximise_over_stroke(
    solver: &StaticSolver<'_>,
    phase: Phase,
    a: f64,
    b: f64,
    value: impl Fn(&StaticAttitude) -> f64,
) -> Result<(f64, StaticAttitude), SolveError> {
    let cylinders = solver.vehicle().cylinder_count();
    let solve = |d: f64| solver.solve(&phase.stroke_changes(cylinders, d));
    let found = maximise_golden(a, b, 1e-9, 200, |d| {
        solve(d).map(|attitude| value(&attitude))
    })?;
    let mid = found.midpoint();
    Ok((mid, solve(mid)?))
}

/// The highest wall the vehicle can climb, searching each phase's joint stroke range on a
/// grid of `step` (m) and refining each phase's best between grid neighbours.
///
/// ```
/// use atv_planning::capability;
/// use atv_vehicle::Vehicle;
///
/// let reach = capability(&Vehicle::paper(), 0.5e-3)?;
/// // Section 4.3.4: 592.8 mm by pitching, limited by the rear idler (phase 4), against
/// // 263.0 mm standing level.
/// assert!((reach.wall_height() - 0.59281).abs() < 1e-5);
/// assert_eq!(reach.limiting().phase.number(), 4);
/// assert!((reach.level_sprocket_height - 0.26304).abs() < 1e-5);
/// # Ok::<(), atv_planning::CapabilityError>(())
/// ```
///
/// # Errors
///
/// [`CapabilityError`]: a step that is not a number > 0 or too fine, a vehicle standing at
/// no stroke, or a solver failure.
pub fn capability(vehicle: &Vehicle, step: f64) -> Result<Capability, CapabilityError> {
    let grid = grid(vehicle, step)?;
    let solver = StaticSolver::new(vehicle);
    let last = grid.changes.len() - 1;
    let phases = phases(vehicle.unit_count());
    let mut reaches = Vec::with_capacity(phases.len());
    for (index, phase) in phases.into_iter().enumerate() {
        let heights = &grid.heights[index];
        let best = (0..=last)
            .max_by(|&i, &j| heights[i].total_cmp(&heights[j]))
            .expect("a grid has points");
        let Some(at_best) = grid.attitude(index, best) else {
            return Err(CapabilityError::NowhereStands {
                phase,
                range: (grid.changes[0], grid.changes[last]),
            });
        };
        let at_best = (grid.changes[best], at_best.clone());
        let interior = best > 0
            && best < last
            && heights[best - 1].is_finite()
            && heights[best + 1].is_finite();
        // At a range end, or next to a stroke without attitude, the best is the grid
        // point itself (a maximum on the boundary).
        let refined = if interior {
            standing_refinement(maximise_over_stroke(
                &solver,
                phase,
                grid.changes[best - 1],
                grid.changes[best + 1],
                |a| phase.height(a),
            ))?
        } else {
            None
        };
        let (change, attitude) = match refined {
            Some(refined) if phase.height(&refined.1) >= heights[best] => refined,
            _ => at_best,
        };
        reaches.push(PhaseReach {
            phase,
            best_height: phase.height(&attitude),
            best_stroke_change: change,
            attitude,
        });
    }
    Ok(Capability {
        level_sprocket_height: level_attitude(vehicle).units[0].sprocket_height,
        phases: reaches,
        stroke_range: (grid.changes[0], grid.changes[last]),
    })
}

/// A refinement that met a stroke without attitude is dropped (`None`); a solver failure
/// stays an error.
fn standing_refinement(
    result: Result<(f64, StaticAttitude), SolveError>,
) -> Result<Option<(f64, StaticAttitude)>, SolveError> {
    match result {
        Ok(found) => Ok(Some(found)),
        Err(SolveError::CannotStand { .. } | SolveError::BelowGround { .. }) => Ok(None),
        Err(error) => Err(error),
    }
}

/// For each phase, the smallest stroke change of its joint (either sign) with which its
/// point clears `wall_height` (m), searched on a grid of `step` (m) and refined by
/// bisection; an error naming the first phase that cannot clear it anywhere in the range.
///
/// ```
/// use atv_planning::clearances;
/// use atv_vehicle::Vehicle;
///
/// // The paper's Table 7: a 400 mm wall needs −19, +22, +26 and −26 mm.
/// let needs = clearances(&Vehicle::paper(), 0.4, 0.5e-3)?;
/// let whole_mm: Vec<f64> = needs.iter().map(|c| (c.whole_mm_stroke_change * 1e3).round()).collect();
/// assert_eq!(whole_mm, [-19.0, 22.0, 26.0, -26.0]);
/// # Ok::<(), atv_planning::CapabilityError>(())
/// ```
///
/// # Errors
///
/// [`CapabilityError::NotClimbable`] naming the first phase that cannot reach the wall,
/// or the errors of [`capability`].
pub fn clearances(
    vehicle: &Vehicle,
    wall_height: f64,
    step: f64,
) -> Result<Vec<PhaseClearance>, CapabilityError> {
    let grid = grid(vehicle, step)?;
    let solver = StaticSolver::new(vehicle);
    let cylinders = vehicle.cylinder_count();
    // The height a phase's point reaches at d, −∞ where the vehicle has no attitude.
    let height = |phase: Phase, d: f64| {
        standing(solver.solve(&phase.stroke_changes(cylinders, d))).map(|a| match a {
            Some(a) => (phase.height(&a), Some(a)),
            None => (f64::NEG_INFINITY, None),
        })
    };
    let (low, high) = (grid.changes[0], grid.changes[grid.changes.len() - 1]);
    let phases = phases(vehicle.unit_count());
    let mut out = Vec::with_capacity(phases.len());
    for (index, phase) in phases.into_iter().enumerate() {
        let heights = &grid.heights[index];
        let clearing = (0..grid.changes.len())
            .filter(|&i| heights[i] >= wall_height)
            .min_by(|&i, &j| grid.changes[i].abs().total_cmp(&grid.changes[j].abs()));
        let Some(found) = clearing else {
            let best = (0..grid.changes.len())
                .max_by(|&i, &j| heights[i].total_cmp(&heights[j]))
                .expect("a grid has points");
            if !heights[best].is_finite() {
                return Err(CapabilityError::NowhereStands {
                    phase,
                    range: (low, high),
                });
            }
            return Err(CapabilityError::NotClimbable {
                wall_height,
                phase,
                best_height: heights[best],
                best_stroke_change: grid.changes[best],
            });
        };
        // Bisect between the clearing grid point and its neighbour towards zero stroke.
        let target = grid.changes[found];
        let clear = target;
        let mut short = if target > 0.0 {
            grid.changes[found - 1]
        } else if target < 0.0 {
            grid.changes[found + 1]
        } else {
            0.0
        };
        if height(phase, short)?.0 >= wall_height {
            short = clear;
        }
        let clear = bisect_predicate(short, clear, Stop::Width(1e-10), |d| {
            Ok::<_, SolveError>(height(phase, d)?.0 >= wall_height)
        })
        .map_err(|stopped| stopped.error)?
        .b;
        // The whole millimetre at or beyond it (in magnitude), stepped out until it clears.
        let sign = if clear < 0.0 { -1.0 } else { 1.0 };
        let mut whole = sign * (clear.abs() * 1e3 - 1e-9).ceil() * 1e-3;
        let mut attitude = height(phase, whole.clamp(low, high))?;
        while attitude.0 < wall_height && whole.abs() < low.abs().max(high) {
            whole += sign * 1e-3;
            attitude = height(phase, whole.clamp(low, high))?;
        }
        // The whole millimetre clears or is the range end; without an attitude there
        // (no stroke beyond the bisected one stands), the bisected stroke itself.
        let (whole, attitude) = match attitude.1 {
            Some(attitude) => (whole.clamp(low, high), attitude),
            None => match height(phase, clear)?.1 {
                Some(attitude) => (clear, attitude),
                None => {
                    return Err(CapabilityError::NowhereStands {
                        phase,
                        range: (low, high),
                    });
                }
            },
        };
        out.push(PhaseClearance {
            phase,
            stroke_change: clear,
            whole_mm_stroke_change: whole,
            attitude,
        });
    }
    Ok(out)
}

//! Which vertical walls the vehicle can climb by pitching (paper Section 4.3.4).
//!
//! Crossing a wall goes through four phases, each governed by one point that must clear
//! the wall top: the front sprocket (phase 1, climbing on), the front idler (2, front unit
//! over the edge), the lowest hitch (3, the joint over the edge) and the rear idler (4,
//! rear unit over). Done the paper's way, the highest climbable wall is the smallest over
//! the phases of the best height that phase's point reaches anywhere in the stroke range;
//! the stroke change is the same on both cylinders.

use std::fmt;

use atv_dynamics::{SolveError, StaticAttitude, StaticSolver, sweep_strokes};
use atv_kinematics::level_attitude;
use atv_kinematics::mechanism::common_stroke_change_range;
use atv_vehicle::Vehicle;
use thiserror::Error;

/// One phase of a vertical-wall crossing and the point that governs it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Phase {
    /// Phase 1: the front sprocket must reach the wall top (h_s1).
    FrontSprocket,
    /// Phase 2: the front idler must clear the edge (h_I1).
    FrontIdler,
    /// Phase 3: the lower hitch must clear the edge (h_Amin).
    Hitch,
    /// Phase 4: the rear idler must clear the edge (h_I2).
    RearIdler,
}

impl Phase {
    /// The four phases in crossing order.
    pub const ALL: [Phase; 4] = [
        Phase::FrontSprocket,
        Phase::FrontIdler,
        Phase::Hitch,
        Phase::RearIdler,
    ];

    /// 1-based phase number.
    pub fn number(self) -> usize {
        match self {
            Phase::FrontSprocket => 1,
            Phase::FrontIdler => 2,
            Phase::Hitch => 3,
            Phase::RearIdler => 4,
        }
    }

    /// The governing point, as a short name.
    pub fn governing_point(self) -> &'static str {
        match self {
            Phase::FrontSprocket => "front sprocket",
            Phase::FrontIdler => "front idler",
            Phase::Hitch => "lowest hitch",
            Phase::RearIdler => "rear idler",
        }
    }

    /// The governing point's symbol in the paper.
    pub fn symbol(self) -> &'static str {
        match self {
            Phase::FrontSprocket => "h_s1",
            Phase::FrontIdler => "h_I1",
            Phase::Hitch => "h_Amin",
            Phase::RearIdler => "h_I2",
        }
    }

    /// Height of the governing point above the ground in an attitude, m.
    pub fn height(self, attitude: &StaticAttitude) -> f64 {
        match self {
            Phase::FrontSprocket => attitude.units[0].sprocket_height(),
            Phase::FrontIdler => attitude.units[0].idler_height(),
            Phase::Hitch => attitude.lowest_hitch_height(),
            Phase::RearIdler => attitude.units[1].idler_height(),
        }
    }
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "phase {} ({} {})",
            self.number(),
            self.governing_point(),
            self.symbol()
        )
    }
}

/// Why a capability question has no answer.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CapabilityError {
    /// An attitude in the stroke range could not be solved.
    #[error(transparent)]
    Solve(#[from] SolveError),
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
    #[error("the search step must be > 0 m, got {0}")]
    BadStep(f64),
}

/// The best a phase's governing point reaches over the stroke range.
#[derive(Debug, Clone, PartialEq)]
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
pub struct Capability {
    /// Front-sprocket height standing level: the wall a rigid vehicle could climb, m.
    pub level_sprocket_height: f64,
    /// Each phase's best, in phase order.
    pub phases: Vec<PhaseReach>,
    /// Stroke-change range searched (same on both cylinders), m.
    pub stroke_range: (f64, f64),
}

impl Capability {
    /// The phase whose best is lowest: it sets the climbable wall.
    pub fn limiting(&self) -> &PhaseReach {
        self.phases
            .iter()
            .min_by(|a, b| a.best_height.total_cmp(&b.best_height))
            .expect("four phases")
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
pub struct PhaseClearance {
    /// The phase.
    pub phase: Phase,
    /// Smallest |stroke change| (signed) at which the point reaches the wall top, m.
    pub stroke_change: f64,
    /// Smallest whole-millimetre |stroke change| (signed) at which it clears, m.
    pub whole_mm_stroke_change: f64,
    /// The attitude at the whole-millimetre stroke change.
    pub attitude: StaticAttitude,
}

/// The heights of all four points along a grid of common stroke changes.
struct Grid {
    changes: Vec<f64>,
    heights: Vec<[f64; 4]>,
    attitudes: Vec<StaticAttitude>,
}

fn grid(vehicle: &Vehicle, step: f64) -> Result<Grid, CapabilityError> {
    if !(step.is_finite() && step > 0.0) {
        return Err(CapabilityError::BadStep(step));
    }
    let (low, high) = common_stroke_change_range(vehicle.joint());
    let intervals = ((high - low) / step).ceil().max(1.0) as usize;
    // Evenly spaced, both ends included whatever the step.
    let changes: Vec<f64> = (0..=intervals)
        .map(|i| low + (high - low) * i as f64 / intervals as f64)
        .collect();
    let points: Vec<(f64, f64)> = changes.iter().map(|&d| (d, d)).collect();
    let attitudes = sweep_strokes(vehicle, &points)
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    let heights = attitudes
        .iter()
        .map(|a| Phase::ALL.map(|p| p.height(a)))
        .collect();
    Ok(Grid {
        changes,
        heights,
        attitudes,
    })
}

/// Golden-section maximum over the common stroke change d ∈ [a, b] (m) of `value` of the
/// static attitude at d, to 1e-9 m: for a quantity smooth and unimodal between two grid
/// neighbours. Returns the stroke change and the attitude there.
pub fn maximise_over_stroke(
    solver: &StaticSolver<'_>,
    mut a: f64,
    mut b: f64,
    value: impl Fn(&StaticAttitude) -> f64,
) -> Result<(f64, StaticAttitude), SolveError> {
    const GOLDEN: f64 = 0.618_033_988_749_894_9;
    let f = |d: f64| solver.solve(d, d).map(|attitude| value(&attitude));
    let mut c = b - GOLDEN * (b - a);
    let mut d = a + GOLDEN * (b - a);
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    while b - a > 1e-9 {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - GOLDEN * (b - a);
            fc = f(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + GOLDEN * (b - a);
            fd = f(d)?;
        }
    }
    let mid = 0.5 * (a + b);
    Ok((mid, solver.solve(mid, mid)?))
}

/// The highest wall the vehicle can climb, searching the stroke range on a grid of
/// `step` (m) and refining each phase's best between grid neighbours.
pub fn capability(vehicle: &Vehicle, step: f64) -> Result<Capability, CapabilityError> {
    let grid = grid(vehicle, step)?;
    let solver = StaticSolver::new(vehicle);
    let last = grid.changes.len() - 1;
    let mut phases = Vec::with_capacity(4);
    for (index, phase) in Phase::ALL.into_iter().enumerate() {
        let best = (0..=last)
            .max_by(|&i, &j| grid.heights[i][index].total_cmp(&grid.heights[j][index]))
            .expect("a grid has points");
        let (change, attitude) = if best == 0 || best == last {
            // At a range end the best is the end itself (a maximum on the boundary).
            (grid.changes[best], grid.attitudes[best].clone())
        } else {
            maximise_over_stroke(
                &solver,
                grid.changes[best - 1],
                grid.changes[best + 1],
                |a| phase.height(a),
            )?
        };
        let (change, attitude) = if phase.height(&attitude) >= grid.heights[best][index] {
            (change, attitude)
        } else {
            (grid.changes[best], grid.attitudes[best].clone())
        };
        phases.push(PhaseReach {
            phase,
            best_height: phase.height(&attitude),
            best_stroke_change: change,
            attitude,
        });
    }
    Ok(Capability {
        level_sprocket_height: level_attitude(vehicle).units[0].sprocket_height,
        phases,
        stroke_range: (grid.changes[0], grid.changes[last]),
    })
}

/// For each phase, the smallest stroke change (either sign) with which its point clears
/// `wall_height` (m), searched on a grid of `step` (m) and refined by bisection; an error
/// naming the first phase that cannot clear it anywhere in the stroke range.
pub fn clearances(
    vehicle: &Vehicle,
    wall_height: f64,
    step: f64,
) -> Result<Vec<PhaseClearance>, CapabilityError> {
    let grid = grid(vehicle, step)?;
    let solver = StaticSolver::new(vehicle);
    let height = |phase: Phase, d: f64| solver.solve(d, d).map(|a| (phase.height(&a), a));
    let (low, high) = (grid.changes[0], grid.changes[grid.changes.len() - 1]);
    let mut out = Vec::with_capacity(4);
    for (index, phase) in Phase::ALL.into_iter().enumerate() {
        let clearing = (0..grid.changes.len())
            .filter(|&i| grid.heights[i][index] >= wall_height)
            .min_by(|&i, &j| grid.changes[i].abs().total_cmp(&grid.changes[j].abs()));
        let Some(found) = clearing else {
            let best = (0..grid.changes.len())
                .max_by(|&i, &j| grid.heights[i][index].total_cmp(&grid.heights[j][index]))
                .expect("a grid has points");
            return Err(CapabilityError::NotClimbable {
                wall_height,
                phase,
                best_height: grid.heights[best][index],
                best_stroke_change: grid.changes[best],
            });
        };
        // Bisect between the clearing grid point and its neighbour towards zero stroke.
        let target = grid.changes[found];
        let mut clear = target;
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
        while (clear - short).abs() > 1e-10 {
            let mid = 0.5 * (clear + short);
            if height(phase, mid)?.0 >= wall_height {
                clear = mid
            } else {
                short = mid
            }
        }
        // The whole millimetre at or beyond it (in magnitude), stepped out until it clears.
        let sign = if clear < 0.0 { -1.0 } else { 1.0 };
        let mut whole = sign * (clear.abs() * 1e3 - 1e-9).ceil() * 1e-3;
        let mut attitude = height(phase, whole.clamp(low, high))?;
        while attitude.0 < wall_height && whole.abs() < low.abs().max(high) {
            whole += sign * 1e-3;
            attitude = height(phase, whole.clamp(low, high))?;
        }
        out.push(PhaseClearance {
            phase,
            stroke_change: clear,
            whole_mm_stroke_change: whole.clamp(low, high),
            attitude: attitude.1,
        });
    }
    Ok(out)
}

//! A wall plan driven through the crossing simulation: the wall's terrain (the
//! `atv_terrain` shorthand for a wall of the plan's height and width, its face where the
//! plan starts it), the planner's schedule for a terrain's highest stretch (what `atv
//! cross --plan` uses), and the replay of a plan on its wall (the paper's Figure 32 model
//! curve is the replay's front-unit pitch against travel).

use atv_terrain::{Obstacle, Profile};
use atv_vehicle::{ValidationErrors, Vehicle};
use thiserror::Error;

use crate::crossing::{
    CrossError, CrossFailure, CrossRequest, Crossing, Schedule, simulate_crossing,
};
use crate::plan::{Plan, PlanError, PlanRequest, plan_wall_crossing};

const MM: f64 = 1e3;

/// Why a plan cannot be replayed, or no plan made for a terrain.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The plan's wall is not a terrain the shorthand can make (a size out of its range).
    #[error("the plan's wall as a terrain: {0}")]
    Terrain(#[from] ValidationErrors),
    /// The terrain never rises above its first point: there is no wall to plan for.
    #[error("terrain `{name}` never rises above its start")]
    NoWall {
        /// The terrain's name.
        name: String,
    },
    /// The planner refuses the wall.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The simulation cannot run (a bad request, or no attitude at the start).
    #[error(transparent)]
    Cross(#[from] CrossError),
}

/// A plan its replay does not prove: the vehicle does not cross its wall under it.
#[derive(Debug, Clone, PartialEq, Error)]
#[error(
    "the {} mm wall's plan does not cross in its replay (the crossing simulation, as `atv cross --plan`): \
     it fails at {:.2} s, position {:.0} mm: {}",
    file_units(wall_height * MM), failure.time, failure.position * MM, failure.reason
)]
pub struct NotProved {
    /// The plan's wall height, m.
    pub wall_height: f64,
    /// The replay's first failing instant.
    pub failure: CrossFailure,
}

/// Whether `replay` (of `plan`, by [`replay_wall_plan`]) proves it: the vehicle crosses.
///
/// # Errors
///
/// [`NotProved`] naming the replay's first failing instant and why.
pub fn proof_of(plan: &Plan, replay: &Crossing) -> Result<(), NotProved> {
    match &replay.failure {
        None => Ok(()),
        Some(failure) => Err(NotProved {
            wall_height: plan.request.wall_height,
            failure: failure.clone(),
        }),
    }
}

/// Rounds a file-unit value (mm, degrees) to 1e-9, so a size computed in SI is the one a
/// user types: 0.123 m becomes 123 mm exactly, not 122.99999999999999.
pub(crate) fn file_units(value: f64) -> f64 {
    (value * 1e9).round() / 1e9
}

/// The terrain of `plan`'s wall: level ground from x = 0, the wall's face at the plan's
/// start distance (the vehicle's leading edge starts at x = 0, as in
/// [`CrossRequest::default`]), its height and top width the plan's.
///
/// # Errors
///
/// [`ReplayError::Terrain`] for a wall the shorthand refuses (below 1 mm or above 100 m).
pub fn wall_terrain(plan: &Plan) -> Result<Profile, ReplayError> {
    let request = &plan.request;
    let raw = Obstacle::Wall {
        height_mm: file_units(request.wall_height * MM),
        width_mm: file_units(request.wall_width * MM),
    }
    .terrain(file_units(request.start_distance * MM))?;
    Ok(Profile::try_from(&raw)?)
}

/// Replays `plan` on its wall ([`wall_terrain`]) through [`simulate_crossing`] under
/// [`Schedule::Plan`], from the leading edge at x = 0 with `request`'s step and edge
/// friction (its `start` is replaced by 0, where the plan starts the vehicle).
///
/// # Errors
///
/// [`ReplayError::Terrain`] or [`ReplayError::Cross`]; a crossing that fails on the way is
/// the returned [`Crossing::failure`], not an error.
pub fn replay_wall_plan(
    vehicle: &Vehicle,
    plan: &Plan,
    request: &CrossRequest,
) -> Result<Crossing, ReplayError> {
    let terrain = wall_terrain(plan)?;
    let request = CrossRequest {
        start: 0.0,
        ..request.clone()
    };
    Ok(simulate_crossing(
        vehicle,
        &terrain,
        &Schedule::Plan(Box::new(plan.clone())),
        &request,
    )?)
}

/// The wall planner's plan for `terrain`'s highest stretch, seen by a vehicle whose
/// leading edge starts at `start` (m): the paper's request
/// ([`PlanRequest::paper`]) for a wall of the terrain's greatest rise above its first
/// point, as wide as the stretch at that height (at least 1 mm: a step up's top is one
/// vertex), its face that far ahead of the start. `atv cross --plan` and the obstacle
/// capability's plan schedule both use it, so they replay the same plan.
///
/// # Errors
///
/// [`ReplayError::NoWall`] for a terrain that never rises, [`ReplayError::Plan`] when the
/// planner refuses.
pub fn terrain_wall_plan(
    vehicle: &Vehicle,
    terrain: &Profile,
    start: f64,
) -> Result<Plan, ReplayError> {
    let points = terrain.points();
    let base = points.first().map_or(0.0, |p| p.y);
    let top = points.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
    let height = top - base;
    if height.is_nan() || height <= 0.0 {
        return Err(ReplayError::NoWall {
            name: terrain.name().to_string(),
        });
    }
    let on_top: Vec<f64> = points
        .iter()
        .filter(|p| p.y >= top - 1e-12)
        .map(|p| p.x)
        .collect();
    let face = on_top.first().copied().unwrap_or(0.0);
    let width = on_top.last().copied().unwrap_or(face) - face;
    let mut request = PlanRequest::paper(height);
    request.wall_width = width.max(1e-3);
    request.start_distance = face - start;
    Ok(plan_wall_crossing(vehicle, &request)?)
}

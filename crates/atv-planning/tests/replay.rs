//! A wall plan replayed on its wall: the terrain is the shorthand's wall of the plan's
//! sizes, and the replay is `simulate_crossing` under the plan's own schedule, whatever
//! the contact model answers.

use atv_planning::{
    CrossRequest, PlanRequest, Schedule, plan_wall_crossing, replay_wall_plan, simulate_crossing,
    wall_terrain,
};
use atv_vehicle::Vehicle;

#[test]
fn a_plan_replays_on_its_wall_under_its_own_strokes() {
    let vehicle = Vehicle::paper();
    let plan = plan_wall_crossing(&vehicle, &PlanRequest::paper(0.4)).expect("the 400 mm plan");
    let terrain = wall_terrain(&plan).expect("a wall");
    let points: Vec<(f64, f64)> = terrain.points().iter().map(|p| (p.x, p.y)).collect();
    let expected = [(0.0, 0.0), (1.0, 0.0), (1.0, 0.4), (1.1, 0.4), (1.1, 0.0)];
    assert_eq!(points.len(), expected.len());
    for ((x, z), (ex, ez)) in points.iter().zip(expected) {
        assert!(
            (x - ex).abs() < 1e-12 && (z - ez).abs() < 1e-12,
            "{points:?}"
        );
    }
    let request = CrossRequest::default();
    let replay = replay_wall_plan(&vehicle, &plan, &request).expect("a replay");
    let direct = simulate_crossing(
        &vehicle,
        &terrain,
        &Schedule::Plan(Box::new(plan.clone())),
        &request,
    )
    .expect("a crossing");
    assert_eq!(replay, direct);
    let first = replay.samples.first().expect("the start solves");
    assert_eq!(first.stroke_changes, plan.trajectory[0].stroke_changes);
    // The replay never runs past the plan's path.
    let end = plan.trajectory.last().map_or(0.0, |s| s.position);
    for sample in &replay.samples {
        assert!(sample.position <= end + 1e-9);
    }
}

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

/// Issue 15's proof: the paper's vehicle crosses the paper's 400 mm wall under its plan,
/// every sample clear of the terrain; the paper's own knots (phase 3's stroke reached only
/// at t3) fail on the joint's hitch over the wall's far edge just after t2.
#[test]
fn the_paper_vehicle_crosses_the_400_mm_wall_under_its_plan() {
    let vehicle = Vehicle::paper();
    let request = CrossRequest::default();
    let plan = plan_wall_crossing(&vehicle, &PlanRequest::paper(0.4)).expect("the 400 mm plan");
    let replay = replay_wall_plan(&vehicle, &plan, &request).expect("a replay");
    assert!(replay.crosses(), "{:?}", replay.failure);
    for sample in &replay.samples {
        let clearance = &sample.attitude.clearance;
        assert!(
            clearance.distance >= 0.0,
            "{} mm: {} {}",
            sample.position * 1e3,
            clearance.part,
            clearance.distance
        );
    }
    // Over the wall the front unit pitches down past its phase-3 key state (−12.75°) and
    // the rear one up, then back: Figure 32's model curve.
    let pitches = replay
        .samples
        .iter()
        .map(|s| s.attitude.attitude.units[0].pitch.to_degrees());
    let lowest = pitches.clone().fold(f64::INFINITY, f64::min);
    let highest = pitches.fold(f64::NEG_INFINITY, f64::max);
    assert!((-18.0..-12.0).contains(&lowest), "{lowest}");
    assert!((12.0..16.0).contains(&highest), "{highest}");

    let paper = plan_wall_crossing(
        &vehicle,
        &PlanRequest::paper(0.4).with_knots(atv_planning::Knots::Paper),
    )
    .expect("the paper's knots");
    let replay = replay_wall_plan(&vehicle, &paper, &request).expect("a replay");
    let failure = replay.failure.expect("the paper's knots fail");
    assert!(
        (2.58..2.61).contains(&failure.position),
        "{}",
        failure.position
    );
    assert!(
        failure.reason.to_string().contains("hitch"),
        "{}",
        failure.reason
    );
}

//! The obstacle capability is what the crossing simulation says at its bracketing sizes,
//! whatever the contact model answers: at the reported size the vehicle crosses, at the
//! first failing size it fails with the reported event. Coarse resolutions keep the
//! searches short; the relations hold at any resolution.

// Sizes are whole resolutions, as a user types them: compared exactly.
#![allow(clippy::float_cmp)]

use atv_planning::obstacle_capability::{
    LimitingEvent, ObstacleKind, Reach, ScheduleChoice, ScheduleReach, SearchRequest,
    candidate_schedules, obstacle_capability, search, try_size,
};
use atv_vehicle::Vehicle;

/// A search up to `steps` resolutions of `resolution`, in two coarse intervals.
fn request(kind: &ObstacleKind, resolution: f64, steps: f64) -> SearchRequest {
    SearchRequest {
        max: resolution * steps,
        resolution,
        coarse_intervals: 2,
        ..SearchRequest::for_kind(kind)
    }
}

/// The event's text and position, for comparing two failures of the same crossing.
fn describe(event: &LimitingEvent) -> (String, Option<f64>) {
    (event.to_string(), event.position())
}

/// Re-simulates the answer's bracketing sizes and checks them against it.
fn check_brackets(
    vehicle: &Vehicle,
    kind: &ObstacleKind,
    found: &ScheduleReach,
    req: &SearchRequest,
) {
    let at = |size: f64| {
        try_size(vehicle, kind, size, found.schedule, &req.cross).expect("a simulation")
    };
    match &found.reach {
        Reach::Bracketed {
            crosses,
            fails,
            event,
        } => {
            assert!(fails > crosses, "{found:?}");
            assert!(
                fails - crosses <= req.resolution * (1.0 + 1e-9),
                "{found:?}"
            );
            assert_eq!(at(*crosses), None, "{} at {crosses}", kind.name());
            let again = at(*fails).expect("it fails just above the answer");
            assert_eq!(describe(&again), describe(event));
        }
        Reach::NoneCrosses { smallest, event } => {
            assert!((smallest - req.resolution).abs() <= 1e-12 * req.resolution);
            let again = at(*smallest).expect("it fails at the smallest size");
            assert_eq!(describe(&again), describe(event));
        }
        Reach::AllCross { largest } => {
            assert!((largest - req.max).abs() <= req.resolution);
            assert_eq!(at(*largest), None);
        }
        other => panic!("a reach this test does not know: {other:?}"),
    }
}

#[test]
fn every_kind_crosses_at_its_answer_and_fails_just_above_it() {
    let vehicle = Vehicle::paper();
    let kinds = [
        (ObstacleKind::StepUp, 0.002),
        (ObstacleKind::StepDown, 0.002),
        (ObstacleKind::Wall { width: 0.1 }, 0.002),
        (ObstacleKind::Trench { depth: 1.0 }, 0.002),
        (
            ObstacleKind::Stairs {
                run: 0.29,
                count: 2,
            },
            0.002,
        ),
        (ObstacleKind::Slope { length: 0.5 }, 1f64.to_radians()),
    ];
    for (kind, resolution) in kinds {
        let req = request(&kind, resolution, 4.0);
        let found = search(&vehicle, &kind, ScheduleChoice::Fixed(0.0), &req).expect("a search");
        check_brackets(&vehicle, &kind, &found, &req);
    }
}

#[test]
fn with_pitch_is_the_best_candidate_and_never_below_neutral() {
    let vehicle = Vehicle::paper();
    let kind = ObstacleKind::StepUp;
    let req = request(&kind, 0.004, 2.0);
    let capability = obstacle_capability(&vehicle, &kind, &req).expect("a capability");
    assert_eq!(
        capability
            .candidates
            .iter()
            .map(|c| c.schedule)
            .collect::<Vec<_>>(),
        candidate_schedules(&vehicle, &kind)
    );
    assert_eq!(capability.candidates[0].schedule, ScheduleChoice::Plan);
    assert_eq!(
        capability.without_pitch.schedule,
        ScheduleChoice::Fixed(0.0)
    );
    let reach = |r: &Reach| r.crosses().unwrap_or(0.0);
    for candidate in &capability.candidates {
        assert!(reach(&capability.with_pitch.reach) >= reach(&candidate.reach));
    }
    check_brackets(&vehicle, &kind, &capability.with_pitch, &req);
    check_brackets(&vehicle, &kind, &capability.without_pitch, &req);
}

#[test]
fn sizes_are_whole_resolutions_as_a_user_types_them() {
    let kind = ObstacleKind::Stairs {
        run: 0.29,
        count: 4,
    };
    assert_eq!(kind.size_in_file_units(123.0 * 0.001), 123.0);
    let slope = ObstacleKind::Slope { length: 2.0 };
    assert_eq!(slope.size_in_file_units(123.0 * 0.1f64.to_radians()), 12.3);
    assert_eq!(ObstacleKind::Trench { depth: 1.0 }.size_key(), "width_mm");
    assert_eq!(slope.name(), "slope");
}

#[test]
fn a_search_out_of_range_is_an_error_not_an_answer() {
    let vehicle = Vehicle::paper();
    let kind = ObstacleKind::StepUp;
    let bad = SearchRequest {
        resolution: 0.0,
        ..SearchRequest::for_kind(&kind)
    };
    assert!(search(&vehicle, &kind, ScheduleChoice::Fixed(0.0), &bad).is_err());
    let bad = SearchRequest {
        max: 0.0005,
        ..SearchRequest::for_kind(&kind)
    };
    assert!(search(&vehicle, &kind, ScheduleChoice::Fixed(0.0), &bad).is_err());
}

#[test]
fn a_schedule_tried_only_where_it_could_win_gives_the_same_answers() {
    // A step down, where a fixed stroke (+25 mm) beats neutral: searched only above
    // neutral's answer, every other schedule fails there at once (outdone), and the
    // answers are those of every schedule searched to its own bracket.
    let vehicle = Vehicle::paper();
    let kind = ObstacleKind::StepDown;
    let pruned = request(&kind, 0.1, 8.0);
    let every = SearchRequest {
        every_schedule: true,
        ..pruned.clone()
    };
    let fast = obstacle_capability(&vehicle, &kind, &pruned).expect("a capability");
    let full = obstacle_capability(&vehicle, &kind, &every).expect("a capability");
    // The same answers, and the same count of crossings for neutral's full search (a
    // crossing simulated ahead of its turn counts only where the search uses it).
    assert_eq!(fast.without_pitch.reach, full.without_pitch.reach);
    assert_eq!(
        fast.without_pitch.simulations,
        full.without_pitch.simulations
    );
    // Alone (`search` always simulates the next midpoint ahead) it counts the same too.
    let alone = search(&vehicle, &kind, ScheduleChoice::Fixed(0.0), &pruned).expect("a search");
    assert_eq!(alone.reach, fast.without_pitch.reach);
    assert_eq!(alone.simulations, fast.without_pitch.simulations);
    assert_eq!(
        fast.without_pitch.crosses_again,
        full.without_pitch.crosses_again
    );
    assert_eq!(fast.with_pitch.schedule, full.with_pitch.schedule);
    assert_eq!(fast.with_pitch.reach, full.with_pitch.reach);
    assert_ne!(fast.with_pitch.schedule, ScheduleChoice::Fixed(0.0));
    let best = fast
        .with_pitch
        .reach
        .crosses()
        .expect("it crosses some drop");
    let mut outdone = 0;
    for (quick, thorough) in fast.candidates.iter().zip(&full.candidates) {
        assert_eq!(quick.schedule, thorough.schedule);
        match &quick.reach {
            Reach::Outdone {
                needed,
                event: Some(event),
            } => {
                outdone += 1;
                assert_eq!(quick.simulations, 1);
                assert!(*needed <= best + pruned.resolution * (1.0 + 1e-9));
                let again = try_size(&vehicle, &kind, *needed, quick.schedule, &pruned.cross)
                    .expect("a simulation")
                    .expect("it fails where it would have to cross to win");
                assert_eq!(describe(&again), describe(event));
                assert!(thorough.reach.crosses().unwrap_or(0.0) < *needed);
            }
            _ => {
                assert_eq!(quick.reach, thorough.reach);
                assert_eq!(quick.crosses_again, thorough.crosses_again);
            }
        }
    }
    assert!(outdone >= 2, "{:?}", fast.candidates);
}

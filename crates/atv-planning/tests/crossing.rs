//! The crossing simulation: flat ground is the static attitude at every step, road wheels
//! roll over corners, the 400 mm wall at neutral strokes ends on the link's hitch and is
//! crossed under its plan, and every sample's contacts balance the weights.

use atv_dynamics::{ContactPart, StaticSolver};
use atv_planning::{
    CrossFailureReason, CrossRequest, Crossing, PlanRequest, Schedule, plan_wall_crossing,
    replay_wall_plan, simulate_crossing,
};
use atv_vehicle::Vehicle;

fn terrain(name: &str) -> atv_terrain::Profile {
    let path = format!(
        "{}/../../fixtures/terrain/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    atv_terrain::load(&std::fs::read_to_string(path).expect("fixture")).expect("valid terrain")
}

fn cross(name: &str) -> Crossing {
    simulate_crossing(
        &Vehicle::paper(),
        &terrain(name),
        &Schedule::Fixed(vec![0.0, 0.0]),
        &CrossRequest::default(),
    )
    .expect("a crossing")
}

/// Σ F and Σ M of the printed contacts (both sides) and the weights, relative to W.
fn imbalance(vehicle: &Vehicle, sample: &atv_planning::CrossSample) -> f64 {
    let g = vehicle.gravity();
    let a = &sample.attitude;
    let (mut fx, mut fz, mut m) = (0.0, 0.0, 0.0);
    for c in &a.contacts {
        let (nx, nz) = c.normal;
        let x = nx * c.normal_force + nz * c.tangential_force;
        let z = nz * c.normal_force - nx * c.tangential_force;
        fx += 2.0 * x;
        fz += 2.0 * z;
        m += 2.0 * (c.point.x * z - c.point.y * x);
    }
    for (u, data) in a.attitude.units.iter().zip(vehicle.units()) {
        fz -= data.mass * g;
        m -= data.mass * g * u.centre_of_mass.x;
    }
    fx.abs().max(fz.abs()).max(m.abs()) / (vehicle.mass() * g)
}

#[test]
fn flat_ground_is_the_static_attitude_at_every_step() {
    let crossing = cross("flat");
    assert!(crossing.crosses(), "{:?}", crossing.failure);
    let today = StaticSolver::new(&Vehicle::paper())
        .solve(&[0.0, 0.0])
        .unwrap();
    // 5 m of profile, the vehicle's length and 0.2 m beyond, in 5 mm steps.
    assert!(crossing.samples.len() > 1000, "{}", crossing.samples.len());
    for s in &crossing.samples {
        for (a, b) in s.attitude.attitude.units.iter().zip(&today.units) {
            assert_eq!(a.pitch.to_bits(), b.pitch.to_bits());
        }
        assert!(s.attitude.clearance.distance >= 0.0);
        assert!(s.required_friction.abs() < 1e-12);
        assert!((s.time - (s.position / 0.5)).abs() < 1e-12);
    }
}

#[test]
fn at_neutral_the_400_mm_wall_is_climbed_and_the_link_comes_down_on_its_back_edge() {
    let vehicle = Vehicle::paper();
    let crossing = cross("wall-400");
    let failure = crossing.failure.as_ref().expect("it does not cross");
    // The front unit climbs the face on its sprocket envelope (a face contact lifting it
    // by friction), rides the wall's top, slides forward off its back edge, and the hitch
    // of the link comes down on that edge (x = 1100 mm).
    assert!((failure.position - 2.605).abs() < 1e-9, "{failure:?}");
    let CrossFailureReason::Interference { part, .. } = &failure.reason else {
        panic!("{failure:?}");
    };
    assert_eq!(part, "units[0] rear hitch");
    let climbing = crossing
        .samples
        .iter()
        .find(|s| {
            s.attitude.contacts.iter().any(|c| {
                c.part == (ContactPart::Sprocket { unit: 0 }) && c.normal.0.abs() > c.normal.1.abs()
            })
        })
        .expect("the sprocket bears on the face");
    assert!(climbing.required_friction > 0.0);
    assert!(crossing.samples.iter().any(|s| s.slides));
    for s in &crossing.samples {
        assert!(imbalance(&vehicle, s) < 1e-6, "at {} m", s.position);
        assert!(s.attitude.clearance.distance >= 0.0, "at {} m", s.position);
    }
}

#[test]
fn climbing_a_step_the_front_span_bears_on_its_edge_in_balance() {
    let vehicle = Vehicle::paper();
    let crossing = cross("stairs");
    let pressed: Vec<_> = crossing
        .samples
        .iter()
        .filter(|s| {
            s.attitude
                .contacts
                .iter()
                .any(|c| matches!(c.part, ContactPart::Span { .. }))
        })
        .collect();
    assert!(pressed.len() > 10, "{}", pressed.len());
    for s in &crossing.samples {
        assert!(imbalance(&vehicle, s) < 1e-6, "at {} m", s.position);
    }
    // The front span on the first step's edge (x = 1000 mm, z = 170 mm) lifts the front
    // unit and needs traction: the required coefficient is the tangential over the
    // normal force at every contact, within the soil's 0.68.
    // The front span on the first edge.
    let front_span = |s: &&&atv_planning::CrossSample| {
        s.attitude.contacts.iter().any(|c| {
            c.part.to_string() == "units[0].track_span_front"
                && (c.point.x + s.attitude.origin_x - 1.0).abs() < 1e-9
        })
    };
    let s = *pressed
        .iter()
        .rfind(front_span)
        .expect("the front span pressed");
    let span = s
        .attitude
        .contacts
        .iter()
        .find(|c| c.part.to_string() == "units[0].track_span_front")
        .expect("span contact");
    assert_eq!(span.part.to_string(), "units[0].track_span_front");
    assert!((span.point.x + s.attitude.origin_x - 1.0).abs() < 1e-9);
    assert!((span.point.y - 0.17).abs() < 1e-9);
    assert!(s.attitude.attitude.units[0].pitch > 0.0);
    assert!(s.required_friction > 0.1 && s.required_friction < 0.68);
}

/// The three-unit fixture vehicle.
fn three_unit() -> Vehicle {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/vehicles/three-unit.json"
    );
    atv_vehicle::load(&std::fs::read_to_string(path).expect("fixture"), &[]).expect("valid")
}

#[test]
fn a_three_unit_chain_crosses_flat_ground_and_the_stairs_and_stops_at_the_wall() {
    let vehicle = three_unit();
    let neutral = Schedule::Fixed(vec![0.0; vehicle.cylinder_count()]);
    let flat = simulate_crossing(
        &vehicle,
        &terrain("flat"),
        &neutral,
        &CrossRequest::default(),
    )
    .expect("a crossing");
    assert!(flat.crosses(), "{:?}", flat.failure);
    assert_eq!(flat.samples[0].attitude.attitude.units.len(), 3);
    let wall = simulate_crossing(
        &vehicle,
        &terrain("wall-400"),
        &neutral,
        &CrossRequest::default(),
    )
    .expect("a crossing");
    let failure = wall.failure.expect("it does not cross");
    assert!(failure.position > 1.0, "{failure:?}");
    // Its shorter units climb the stairs, every sample in balance.
    let stairs = simulate_crossing(
        &vehicle,
        &terrain("stairs"),
        &neutral,
        &CrossRequest::default(),
    )
    .expect("a crossing");
    assert!(stairs.crosses(), "{:?}", stairs.failure);
    for s in &stairs.samples {
        assert!(imbalance(&vehicle, s) < 1e-6, "at {} m", s.position);
        assert!(s.attitude.clearance.distance >= 0.0, "at {} m", s.position);
    }
}

#[test]
fn a_bad_schedule_is_an_error_naming_the_row_not_a_panic() {
    let vehicle = Vehicle::paper();
    let flat = terrain("flat");
    let request = CrossRequest::default();
    let timed = |times: Vec<f64>, strokes: Vec<Vec<f64>>| {
        simulate_crossing(
            &vehicle,
            &flat,
            &Schedule::Timed { times, strokes },
            &request,
        )
    };
    // More times than rows.
    let error = timed(vec![0.0, 1.0], vec![vec![0.0, 0.0]]).unwrap_err();
    assert!(
        matches!(error, atv_planning::CrossError::ScheduleRows { row: 1, .. }),
        "{error}"
    );
    // Times that do not increase.
    let error = timed(vec![0.0, 0.0], vec![vec![0.0, 0.0]; 2]).unwrap_err();
    assert!(
        matches!(error, atv_planning::CrossError::ScheduleRows { row: 1, .. }),
        "{error}"
    );
    // A row with one stroke for two cylinders, and a stroke that is not a number.
    let error = timed(vec![0.0, 1.0], vec![vec![0.0, 0.0], vec![0.0]]).unwrap_err();
    assert!(
        matches!(
            error,
            atv_planning::CrossError::Schedule {
                got: 1,
                expected: 2
            }
        ),
        "{error}"
    );
    let error = simulate_crossing(
        &vehicle,
        &flat,
        &Schedule::Fixed(vec![f64::NAN, 0.0]),
        &request,
    )
    .unwrap_err();
    assert!(
        matches!(error, atv_planning::CrossError::ScheduleRows { row: 0, .. }),
        "{error}"
    );
    // Between rows the strokes are linear in time, held beyond the last.
    let crossing = simulate_crossing(
        &vehicle,
        &flat,
        &Schedule::Timed {
            times: vec![0.0, 0.1],
            strokes: vec![vec![0.0, 0.0], vec![-0.01, -0.01]],
        },
        &CrossRequest {
            distance: Some(0.1),
            ..CrossRequest::default()
        },
    )
    .expect("a crossing");
    let at = |k: usize| crossing.samples[k].stroke_changes[0];
    assert!((at(5) + 0.005).abs() < 1e-15, "{}", at(5));
    assert!((at(20) + 0.01).abs() < 1e-15);
}

/// The profile of `obstacle` placed at x = 1 m, as `atv terrain` makes it.
fn placed(obstacle: atv_terrain::Obstacle) -> atv_terrain::Profile {
    let raw = obstacle.terrain(1000.0).expect("a valid obstacle");
    atv_terrain::Profile::try_from(&raw).expect("a valid profile")
}

/// The paper vehicle's crossing of `profile` under fixed `strokes`, in steps of `step`
/// over `distance` of travel.
fn paper_over(profile: &atv_terrain::Profile, strokes: f64, step: f64, distance: f64) -> Crossing {
    simulate_crossing(
        &Vehicle::paper(),
        profile,
        &Schedule::Fixed(vec![strokes; 2]),
        &CrossRequest {
            step,
            distance: Some(distance),
            ..CrossRequest::default()
        },
    )
    .expect("a crossing")
}

/// A crossing of `obstacle` (placed at x = 1 m) at neutral strokes.
fn cross_obstacle(obstacle: atv_terrain::Obstacle) -> (atv_terrain::Profile, Crossing) {
    let profile = placed(obstacle);
    let crossing = simulate_crossing(
        &Vehicle::paper(),
        &profile,
        &Schedule::Fixed(vec![0.0, 0.0]),
        &CrossRequest::default(),
    )
    .expect("a crossing");
    (profile, crossing)
}

#[test]
fn road_wheels_roll_over_corners_with_every_sample_in_balance() {
    let vehicle = Vehicle::paper();
    // Down a 20 mm step and across the 300 mm trench: every wheel rolls over a corner.
    for obstacle in [
        atv_terrain::Obstacle::StepDown { height_mm: 20.0 },
        atv_terrain::Obstacle::Trench {
            width_mm: 300.0,
            depth_mm: 200.0,
        },
    ] {
        let (_, crossing) = cross_obstacle(obstacle);
        assert!(crossing.crosses(), "{obstacle:?}: {:?}", crossing.failure);
        let on_corner = crossing
            .samples
            .iter()
            .filter(|s| {
                s.attitude
                    .contacts
                    .iter()
                    .any(|c| c.on_edge && matches!(c.part, ContactPart::Wheel(_)))
            })
            .count();
        assert!(on_corner >= 12, "{obstacle:?}: {on_corner}");
        for s in &crossing.samples {
            assert!(
                imbalance(&vehicle, s) < 1e-6,
                "{obstacle:?} at {} m",
                s.position
            );
            assert!(
                s.attitude.clearance.distance >= 0.0,
                "{obstacle:?} at {} m",
                s.position
            );
            assert!(s.attitude.contacts.iter().all(|c| c.normal_force >= 0.0));
        }
    }
}

/// Issue 15's proof: the paper's vehicle crosses the paper's 400 mm wall under its plan,
/// every sample clear of the terrain and its printed contacts in balance; the paper's own
/// knots (phase 3's stroke reached only at t3) fail on the joint's hitch over the wall's
/// far edge just after t2.
#[test]
fn the_paper_vehicle_crosses_the_400_mm_wall_under_its_plan() {
    let vehicle = Vehicle::paper();
    let request = CrossRequest::default();
    let plan = plan_wall_crossing(&vehicle, &PlanRequest::paper(0.4)).expect("the 400 mm plan");
    let replay = replay_wall_plan(&vehicle, &plan, &request).expect("a replay");
    assert!(replay.crosses(), "{:?}", replay.failure);
    for sample in &replay.samples {
        assert!(
            imbalance(&vehicle, sample) < 1e-6,
            "at {} m",
            sample.position
        );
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
    // Measured: −16.97° at 3220 mm, +14.00° at 1270 mm.
    assert!((-17.1..-16.8).contains(&lowest), "{lowest}");
    assert!((13.9..14.1).contains(&highest), "{highest}");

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

#[test]
fn a_five_mm_step_follows_the_branch_a_one_mm_step_follows() {
    // The paper vehicle at +25 mm strokes off a 746 mm step down: as the front unit tips
    // over the edge (2410–2415 mm) one 5 mm step moves its arms far, and the coupled
    // Newton takes more than 12 steps to walk them there. Given up at 12, the nested solve
    // found another root from the same start, with the link's rear hitch 0.01 mm in the
    // ground: a failure 1 mm steps never meet.
    let profile = placed(atv_terrain::Obstacle::StepDown { height_mm: 746.0 });
    let at = |step: f64| {
        let crossing = paper_over(&profile, 0.025, step, 2.42);
        assert!(crossing.crosses(), "{step} m steps: {:?}", crossing.failure);
        crossing
            .samples
            .iter()
            .find(|s| (s.position - 2.415).abs() < 1e-9)
            .expect("a sample at 2415 mm")
            .clone()
    };
    let (coarse, fine) = (at(0.005), at(0.001));
    for (a, b) in coarse
        .attitude
        .attitude
        .units
        .iter()
        .zip(&fine.attitude.attitude.units)
    {
        assert!((a.pitch - b.pitch).abs() < 1e-9, "{} {}", a.pitch, b.pitch);
    }
    assert!(coarse.attitude.clearance.distance > 3e-3);
}

/// A trench `width` m wide and 1 m deep at 1 m.
fn trench(width: f64) -> atv_terrain::Profile {
    placed(atv_terrain::Obstacle::Trench {
        width_mm: width * 1e3,
        depth_mm: 1000.0,
    })
}

#[test]
fn over_a_trench_a_five_mm_step_fails_where_a_one_mm_step_does() {
    // The paper vehicle at neutral over a 1507 mm trench: its front unit rides down its rear
    // span over the near edge, pitching ever faster (−7.4° at 2480 mm, −10.8° at 2489 mm),
    // until at 2490 mm its rear hitch is in the near bank. The 5 mm step from 2485 mm moves
    // loaded wheels far up; at the 0.003 reach cap that once held every wheel their balance
    // ran out of Newton steps, the crossing lost its branch, dropped and crossed: the
    // trench capability's old 1513 mm.
    let profile = trench(1.507);
    for step in [0.005, 0.001] {
        let crossing = paper_over(&profile, 0.0, step, 2.6);
        let failure = crossing.failure.expect("it does not cross");
        assert!(
            (failure.position - 2.49).abs() < 1e-9,
            "{step}: {failure:?}"
        );
        match failure.reason {
            CrossFailureReason::Interference { ref part, .. } => {
                assert_eq!(part, "units[0] rear hitch", "{step}: {failure:?}")
            }
            ref other => panic!("{step} m steps: {other:?}"),
        }
        assert!(crossing.drops.is_empty(), "{step}: {:?}", crossing.drops);
    }
}

#[test]
fn a_three_unit_chain_crosses_a_metre_wide_trench_at_neutral() {
    // Level over the trench (−0.50° at 2415 mm, 118.8 mm of clearance), the chain once
    // "tipped over" at 2430 mm: the arms' balance ran out of Newton steps (a wheel hanging
    // clear walking towards its hang, then the restart from every arm hanging with deep
    // wheels rising at the 0.003 reach cap) and the crossing lost its branch.
    let vehicle = three_unit();
    let crossing = simulate_crossing(
        &vehicle,
        &trench(1.0),
        &Schedule::Fixed(vec![0.0; vehicle.cylinder_count()]),
        &CrossRequest::default(),
    )
    .expect("a crossing");
    assert!(crossing.crosses(), "{:?}", crossing.failure);
    let least = crossing
        .samples
        .iter()
        .map(|s| s.attitude.clearance.distance)
        .fold(f64::INFINITY, f64::min);
    assert!((least - 1.0911e-3).abs() < 1e-6, "{least}");
    for s in &crossing.samples {
        assert!(imbalance(&vehicle, s) < 1e-6, "at {} m", s.position);
    }
}

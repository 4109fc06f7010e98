//! The crossing simulation: flat ground is the static attitude at every step, a wall too
//! high for the level front unit stops it at the face, and every sample's contacts
//! balance the weights.

use atv_dynamics::{ContactPart, StaticSolver};
use atv_planning::{CrossFailureReason, CrossRequest, Crossing, Schedule, simulate_crossing};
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
fn a_wall_above_the_level_sprocket_stops_the_vehicle_at_its_face() {
    let crossing = cross("wall-400");
    let failure = crossing.failure.as_ref().expect("it does not cross");
    // The wall face is at 1000 mm: the step that passes it is the failure.
    assert!((failure.position - 1.005).abs() < 1e-9, "{failure:?}");
    assert!((failure.time - 2.01).abs() < 1e-9);
    let CrossFailureReason::Interference { part, .. } = &failure.reason else {
        panic!("{failure:?}");
    };
    assert_eq!(part, "units[0].sprocket envelope");
    let last = crossing.samples.last().expect("samples");
    assert!(last.attitude.clearance.distance.abs() < 1e-9);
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
    let s = pressed.last().expect("a pressed sample");
    let span = s
        .attitude
        .contacts
        .iter()
        .find(|c| matches!(c.part, ContactPart::Span { .. }))
        .expect("span contact");
    assert_eq!(span.part.to_string(), "units[0].track_span_front");
    assert!((span.point.x + s.attitude.origin_x - 1.0).abs() < 1e-9);
    assert!((span.point.y - 0.17).abs() < 1e-9);
    assert!(s.attitude.attitude.units[0].pitch > 0.0);
    assert!(s.required_friction > 0.1 && s.required_friction < 0.68);
}

#[test]
fn a_three_unit_chain_crosses_flat_ground_and_stops_at_the_wall() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/vehicles/three-unit.json"
    );
    let vehicle =
        atv_vehicle::load(&std::fs::read_to_string(path).expect("fixture"), &[]).expect("valid");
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
    assert!((failure.position - 1.005).abs() < 1e-9);
    assert!(matches!(
        failure.reason,
        CrossFailureReason::Interference { .. }
    ));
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

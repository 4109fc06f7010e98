//! Property tests of the static solver over vehicles near the paper's.
//!
//! The unit tests check the paper vehicle at chosen strokes; these check that the solver
//! stays physical on *any* vehicle within ±20 % of the paper's parameters (masses, torsion
//! stiffness, arm length and static angle, pivot span, centre of mass, link length, hitch
//! distances) and at any strokes the cylinders can take, front and rear equal or not:
//! either an attitude that balances forces and moments, carries the weight on non-negative
//! wheel loads with no arm past its stop and no NaN anywhere, or a typed
//! [`atv_dynamics::SolveError`] — never a panic, never NaN. A second property checks that
//! the attitude is continuous in the stroke (active-set changes in this model are
//! continuous, so a 1 µm stroke step never jumps). Two plain tests at the end pin a
//! vehicle the fuzzing turned up, whose free rear arms hang within a degree of the
//! vertical: solved at 46 mm, and at 47 mm, where a solver bug (since fixed) once missed
//! the admissible energy minimum.

use atv_dynamics::{SolveError, StaticAttitude, StaticSolver, WheelState};
use atv_kinematics::mechanism::common_stroke_change_range;
use atv_vehicle::{Override, PAPER_VEHICLE_JSON, Vehicle, VehicleError, load};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

/// 64 cases per property (well under a second in a debug build); `PROPTEST_CASES` in the
/// environment raises it for a longer run.
fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|text| text.parse().ok())
        .unwrap_or(64);
    ProptestConfig {
        cases,
        // Failures are kept as plain #[test] regressions in this file, not in a
        // proptest-regressions file next to it.
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// A paper-vehicle field and its value in the paper (file units).
const VARIED: [(&str, f64); 17] = [
    ("units[0].mass_kg", 450.0),
    ("units[1].mass_kg", 450.0),
    ("units[0].suspension.torsion_stiffness_n_m_per_rad", 123.0),
    ("units[1].suspension.torsion_stiffness_n_m_per_rad", 123.0),
    ("units[0].suspension.arm_length_mm", 130.5),
    ("units[1].suspension.arm_length_mm", 130.5),
    ("units[0].suspension.static_arm_angle_deg", 33.52),
    ("units[1].suspension.static_arm_angle_deg", 33.52),
    ("units[0].pivot_span_mm", 1080.0),
    ("units[1].pivot_span_mm", 1080.0),
    ("units[0].centre_of_mass.distance_mm", 678.75),
    ("units[1].centre_of_mass.distance_mm", 678.75),
    ("units[0].centre_of_mass.angle_deg", 17.31),
    ("units[1].centre_of_mass.angle_deg", 17.31),
    ("joints[0].link_length_mm", 370.73),
    ("units[0].rear_hitch.distance_mm", 333.88),
    ("units[1].front_hitch.distance_mm", 202.13),
];

/// The paper vehicle with each varied field scaled by its factor (0.8–1.2).
fn vehicle_with(factors: &[f64]) -> Result<Vehicle, VehicleError> {
    let overrides: Vec<Override> = VARIED
        .iter()
        .zip(factors)
        .map(|(&(path, paper), factor)| format!("{path}={}", paper * factor).parse())
        .collect::<Result<_, _>>()?;
    load(PAPER_VEHICLE_JSON, &overrides)
}

/// One factor per varied field, uniform in [0.8, 1.2] but at either end of it two times in
/// five, so that corner vehicles (every field at an extreme) are tried too.
fn factors() -> impl Strategy<Value = Vec<f64>> {
    let factor = prop_oneof![1 => Just(0.8), 1 => Just(1.2), 3 => 0.8..=1.2_f64];
    proptest::collection::vec(factor, VARIED.len())
}

/// A stroke change at fraction `t` of the common range of `vehicle`'s cylinders, m.
fn stroke_at(vehicle: &Vehicle, t: f64) -> f64 {
    let (low, high) = common_stroke_change_range(vehicle.joints());
    (low + t * (high - low)).clamp(low, high)
}

/// Every number of an attitude, for the finiteness check.
fn numbers(a: &StaticAttitude) -> Vec<f64> {
    let mut out = vec![a.residuals.force, a.residuals.moment, a.residuals.contact];
    for joint in &a.joints {
        out.extend([
            joint.link_angle,
            joint.loads.force_x,
            joint.loads.force_z,
            joint.loads.pitch_moment_front,
            joint.loads.pitch_moment_rear,
        ]);
        for point in [joint.front_hitch, joint.rear_hitch] {
            out.extend([point.x, point.y]);
        }
        for cylinder in [&joint.mechanism.front, &joint.mechanism.rear] {
            out.extend([
                cylinder.stroke_change,
                cylinder.stroke,
                cylinder.mechanism_angle,
                cylinder.lever_arm,
                cylinder.pitch_up_capacity,
                cylinder.pitch_down_capacity,
            ]);
        }
    }
    for unit in &a.units {
        out.extend([unit.pitch, unit.contact_length, unit.track_load]);
        let hitches = [unit.front_hitch, unit.rear_hitch];
        for point in [unit.sprocket, unit.idler, unit.centre_of_mass]
            .into_iter()
            .chain(hitches.into_iter().flatten())
        {
            out.extend([point.x, point.y]);
        }
        for wheel in &unit.wheels {
            out.extend([
                wheel.arm_angle,
                wheel.load,
                wheel.pivot.x,
                wheel.pivot.y,
                wheel.centre.x,
                wheel.centre.y,
            ]);
            if let WheelState::OnStop { stop_reaction } = wheel.state {
                out.push(stop_reaction);
            }
        }
    }
    out
}

/// The physical-validity checks of `assert_physical` in `src/tests.rs` (private there),
/// as proptest assertions, plus the no-NaN check.
fn check_physical(vehicle: &Vehicle, a: &StaticAttitude) -> Result<(), TestCaseError> {
    prop_assert!(
        !format!("{a:?}").contains("NaN"),
        "NaN in the attitude: {a:?}"
    );
    for value in numbers(a) {
        prop_assert!(value.is_finite(), "non-finite number {value} in {a:?}");
    }
    prop_assert!(a.residuals.force < 1e-8, "{}", a.residuals);
    prop_assert!(a.residuals.moment < 1e-8, "{}", a.residuals);
    prop_assert!(a.residuals.contact < 1e-12, "{}", a.residuals);
    prop_assert!(
        a.link_balance(vehicle).abs() < 1e-6,
        "link balance {}",
        a.link_balance(vehicle)
    );
    let weight = vehicle.mass() * vehicle.gravity();
    let total: f64 = a.units.iter().map(|u| 2.0 * u.track_load).sum();
    prop_assert!(
        (total - weight).abs() <= 1e-12 * weight,
        "wheels carry {total} N of {weight} N"
    );
    let centre_height = vehicle.track().wheel_centre_height();
    for (unit, attitude) in a.units.iter().enumerate() {
        let s = vehicle.units()[unit].suspension;
        prop_assert_eq!(attitude.wheels.len(), vehicle.units()[unit].road_wheels);
        for (index, wheel) in attitude.wheels.iter().enumerate() {
            prop_assert!(
                wheel.load.is_finite() && wheel.load >= 0.0,
                "unit {unit} wheel {index}: load {}",
                wheel.load
            );
            prop_assert!(
                wheel.arm_angle >= s.bump_stop_angle + attitude.pitch - 1e-12,
                "unit {unit} wheel {index}: arm past its stop {wheel:?}"
            );
            prop_assert!(
                wheel.arm_angle <= s.free_arm_angle + attitude.pitch + 1e-12,
                "unit {unit} wheel {index}: arm below its free angle {wheel:?}"
            );
            match wheel.state {
                WheelState::Free => {
                    prop_assert!(wheel.load.abs() < f64::MIN_POSITIVE, "free wheel loaded");
                    prop_assert!(
                        wheel.centre.y >= centre_height - 1e-12,
                        "free wheel below the ground {wheel:?}"
                    );
                }
                WheelState::Spring | WheelState::OnStop { .. } => prop_assert!(
                    (wheel.centre.y - centre_height).abs() <= 1e-9,
                    "unit {unit} wheel {index}: grounded wheel off the ground {wheel:?}"
                ),
            }
        }
    }
    Ok(())
}

/// The solver's answer at (front, rear) is physical or a typed error without NaN.
fn check_solve(vehicle: &Vehicle, front: f64, rear: f64) -> Result<(), TestCaseError> {
    match StaticSolver::new(vehicle).solve(&[front, rear]) {
        Ok(attitude) => check_physical(vehicle, &attitude),
        Err(error) => {
            prop_assert!(!error.to_string().is_empty());
            prop_assert!(!error.to_string().contains("NaN"), "{error}");
            match &error {
                SolveError::NoEquilibrium {
                    stroke_changes,
                    reason,
                    residuals,
                } => {
                    prop_assert_eq!(stroke_changes.len(), 2);
                    prop_assert!((stroke_changes[0] - front).abs() < 1e-15);
                    prop_assert!((stroke_changes[1] - rear).abs() < 1e-15);
                    prop_assert!(!reason.to_string().is_empty());
                    prop_assert!(
                        !residuals.force.is_nan()
                            && !residuals.moment.is_nan()
                            && !residuals.contact.is_nan(),
                        "{residuals:?}"
                    );
                }
                // Tipped until a unit's arms pass the vertical: no attitude in the model.
                SolveError::CannotStand {
                    stroke_changes,
                    unit,
                    pitch_limit,
                    ..
                } => {
                    prop_assert_eq!(stroke_changes.len(), 2);
                    prop_assert!(*unit < 2);
                    prop_assert!(pitch_limit.is_finite());
                }
                // An equilibrium with a body point under the ground is no attitude.
                SolveError::BelowGround {
                    stroke_changes,
                    point,
                    height,
                } => {
                    prop_assert_eq!(stroke_changes.len(), 2);
                    prop_assert!((stroke_changes[0] - front).abs() < 1e-15);
                    prop_assert!((stroke_changes[1] - rear).abs() < 1e-15);
                    prop_assert!(!point.is_empty());
                    prop_assert!(height.is_finite() && *height < 0.0, "{height}");
                }
                // Strokes inside the common range are never out of range.
                SolveError::Stroke(stroke) => {
                    prop_assert!(false, "in-range strokes {front} / {rear}: {stroke}");
                }
                other => prop_assert!(false, "unexpected error {other:?}"),
            }
            Ok(())
        }
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn equal_strokes_give_a_physical_attitude_or_a_typed_error(
        factors in factors(),
        t in 0.0..=1.0_f64,
    ) {
        let vehicle = vehicle_with(&factors);
        prop_assume!(vehicle.is_ok());
        let vehicle = vehicle.expect("checked above");
        let change = stroke_at(&vehicle, t);
        check_solve(&vehicle, change, change)?;
    }

    #[test]
    fn independent_strokes_give_a_physical_attitude_or_a_typed_error(
        factors in factors(),
        front in 0.0..=1.0_f64,
        rear in 0.0..=1.0_f64,
    ) {
        let vehicle = vehicle_with(&factors);
        prop_assume!(vehicle.is_ok());
        let vehicle = vehicle.expect("checked above");
        check_solve(&vehicle, stroke_at(&vehicle, front), stroke_at(&vehicle, rear))?;
    }

    #[test]
    fn the_paper_vehicle_solves_everywhere_in_range(
        front in 0.0..=1.0_f64,
        rear in 0.0..=1.0_f64,
    ) {
        let vehicle = Vehicle::paper();
        let (front, rear) = (stroke_at(&vehicle, front), stroke_at(&vehicle, rear));
        let attitude = StaticSolver::new(&vehicle).solve(&[front, rear]);
        prop_assert!(attitude.is_ok(), "{front} / {rear}: {attitude:?}");
        check_physical(&vehicle, &attitude.expect("checked above"))?;
    }

    #[test]
    fn front_pitch_is_continuous_in_the_stroke(t in 0.0..=1.0_f64) {
        let vehicle = Vehicle::paper();
        let solver = StaticSolver::new(&vehicle);
        let (low, high) = common_stroke_change_range(vehicle.joints());
        let step = 1e-6;
        let d = low + t * (high - step - low);
        let here = solver.solve_common(d);
        let there = solver.solve_common(d + step);
        prop_assert!(here.is_ok(), "Δs {d}: {here:?}");
        prop_assert!(there.is_ok(), "Δs {}: {there:?}", d + step);
        let (here, there) = (here.expect("checked"), there.expect("checked"));
        let jump = (here.units[0].pitch - there.units[0].pitch).abs();
        prop_assert!(jump < 1e-3, "η1 jumps by {jump} rad between Δs {d} and {}", d + step);
        // Extending the cylinders lowers the nose: the step goes the right way.
        prop_assert!(there.units[0].pitch < here.units[0].pitch);
    }
}

#[test]
fn the_varied_fields_exist_and_the_paper_factors_give_the_paper_vehicle() {
    let vehicle = vehicle_with(&[1.0; VARIED.len()]).unwrap();
    assert_eq!(vehicle, Vehicle::paper());
    // Each override really lands: scaling one field changes the vehicle.
    for index in 0..VARIED.len() {
        let mut factors = [1.0; VARIED.len()];
        factors[index] = 1.1;
        let changed = vehicle_with(&factors).unwrap_or_else(|e| panic!("{:?}: {e}", VARIED[index]));
        assert_ne!(changed, vehicle, "{:?} had no effect", VARIED[index]);
    }
}

/// A heavier rear unit on softer, longer, steeper arms (each change within ±20 % of the
/// paper's): at large extensions its free rear arms hang close to the vertical.
fn near_vertical_rear_arms() -> Vehicle {
    let overrides: Vec<Override> = [
        "units[1].mass_kg=506",
        "units[1].suspension.torsion_stiffness_n_m_per_rad=99",
        "units[1].suspension.arm_length_mm=151.4",
        "units[1].suspension.static_arm_angle_deg=40.2",
    ]
    .iter()
    .map(|text| text.parse().expect("a well-formed override"))
    .collect();
    load(PAPER_VEHICLE_JSON, &overrides).expect("a valid vehicle")
}

#[test]
fn near_vertical_rear_arms_at_46_mm_are_solved() {
    // The solver agrees with a direct minimisation of the potential energy (the method of
    // tests/energy.rs), which gives η_A = −0.49272° and Z_A = 628.15 mm here.
    let vehicle = near_vertical_rear_arms();
    let attitude = StaticSolver::new(&vehicle).solve(&[0.046, 0.046]).unwrap();
    check_physical(&vehicle, &attitude).unwrap();
    assert!(
        (attitude.joints[0].link_angle.to_degrees() - -0.49272).abs() < 1e-4,
        "η_A = {}°",
        attitude.joints[0].link_angle.to_degrees()
    );
    assert!((attitude.joints[0].front_hitch.y - 0.62815).abs() < 1e-5);
}

#[test]
// Was a solver bug (the cold start's link angle lay outside the range where every arm
// stays within ±90°, so no attitude was ever tried); fixed by clamping it inside.
fn near_vertical_rear_arms_at_47_mm_are_solved() {
    let vehicle = near_vertical_rear_arms();
    let attitude = StaticSolver::new(&vehicle)
        .solve(&[0.047, 0.047])
        .unwrap_or_else(|e| panic!("{e}"));
    check_physical(&vehicle, &attitude).unwrap();
    // Energy minimum (golden-section on η_A and Z_A, as in tests/energy.rs).
    assert!(
        (attitude.joints[0].link_angle.to_degrees() - -0.49614).abs() < 1e-3,
        "η_A = {}°",
        attitude.joints[0].link_angle.to_degrees()
    );
    assert!((attitude.joints[0].front_hitch.y - 0.63911).abs() < 1e-4);
    // Continuous with the 46 mm attitude.
    let before = StaticSolver::new(&vehicle).solve(&[0.046, 0.046]).unwrap();
    assert!((attitude.units[0].pitch - before.units[0].pitch).abs() < 0.02);
}

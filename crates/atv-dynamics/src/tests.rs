//! The seven rows of docs/reproduction.md and the invariants every attitude must satisfy.

use std::f64::consts::FRAC_PI_2;

use approx::assert_relative_eq;
use atv_vehicle::{Override, PAPER_VEHICLE_JSON, Vehicle, load};

use super::*;

const MM: f64 = 1e-3;

/// One row of docs/reproduction.md: what the model gives for the paper vehicle.
struct Row {
    stroke_change_mm: f64,
    eta_deg: [f64; 3],
    unloaded: [usize; 2],
    /// 1-based (unit, wheel) on stop.
    on_stop: &'static [(usize, usize)],
    contact_mm: [f64; 2],
    /// h_s1, h_I1, h_s2, h_I2, h_Amin.
    heights_mm: [f64; 5],
    coupling_n: f64,
    moments_n_m: [f64; 2],
}

const ROWS: [Row; 7] = [
    Row {
        stroke_change_mm: -50.0,
        eta_deg: [26.875, -20.640, 3.802],
        unloaded: [5, 4],
        on_stop: &[(1, 6), (2, 1)],
        contact_mm: [0.0, 206.98],
        heights_mm: [754.44, 160.61, 119.97, 592.81, 5.95],
        coupling_n: 132.0,
        moments_n_m: [1787.1, 1738.2],
    },
    Row {
        stroke_change_mm: -26.0,
        eta_deg: [13.772, -10.411, 1.776],
        unloaded: [4, 3],
        on_stop: &[(1, 6), (2, 1)],
        contact_mm: [235.42, 415.12],
        heights_mm: [490.05, 180.32, 155.94, 401.36, 63.74],
        coupling_n: 389.2,
        moments_n_m: [1854.1, 1709.9],
    },
    Row {
        stroke_change_mm: -19.0,
        eta_deg: [9.726, -7.903, 0.940],
        unloaded: [3, 2],
        on_stop: &[(1, 6)],
        contact_mm: [464.97, 617.78],
        heights_mm: [403.70, 185.69, 169.78, 357.98, 83.42],
        coupling_n: 382.4,
        moments_n_m: [1589.3, 1447.5],
    },
    Row {
        stroke_change_mm: 0.0,
        eta_deg: [0.000, -0.003, 0.001],
        unloaded: [0, 0],
        on_stop: &[],
        contact_mm: [1080.00, 1079.96],
        heights_mm: [263.01, 269.00, 263.03, 269.10, 196.04],
        coupling_n: 3.1,
        moments_n_m: [1.2, 0.0],
    },
    Row {
        stroke_change_mm: 10.0,
        eta_deg: [-4.987, 4.309, -0.272],
        unloaded: [1, 1],
        on_stop: &[],
        contact_mm: [830.11, 905.80],
        heights_mm: [195.08, 316.28, 313.70, 220.08, 256.11],
        coupling_n: 44.3,
        moments_n_m: [-963.3, -979.7],
    },
    Row {
        stroke_change_mm: 26.0,
        eta_deg: [-12.752, 11.644, -0.282],
        unloaded: [3, 3],
        on_stop: &[(1, 1), (2, 6)],
        contact_mm: [406.32, 486.57],
        heights_mm: [147.80, 446.23, 444.85, 183.20, 406.83],
        coupling_n: 62.4,
        moments_n_m: [-1753.5, -1776.7],
    },
    Row {
        stroke_change_mm: 50.0,
        eta_deg: [-25.194, 22.841, -0.341],
        unloaded: [4, 5],
        on_stop: &[(1, 1), (2, 6)],
        contact_mm: [202.69, 0.0],
        heights_mm: [103.77, 673.43, 676.02, 167.02, 668.65],
        coupling_n: 116.8,
        moments_n_m: [-1747.7, -1791.0],
    },
];

#[test]
fn the_seven_rows_of_model_section_10() {
    let vehicle = Vehicle::paper();
    let solver = StaticSolver::new(&vehicle);
    for row in &ROWS {
        let change = row.stroke_change_mm * MM;
        let a = solver.solve_common(change).unwrap();
        let at = row.stroke_change_mm;
        let angles =
            [a.units[0].pitch, a.units[1].pitch, a.joints[0].link_angle].map(f64::to_degrees);
        for (got, want) in angles.iter().zip(row.eta_deg) {
            assert!(
                (got - want).abs() <= 0.0005 + 1e-9,
                "Δs {at}: angle {got:.4} vs {want}"
            );
        }
        assert_eq!(
            [a.units[0].unloaded_wheels, a.units[1].unloaded_wheels],
            row.unloaded,
            "Δs {at}"
        );
        let on_stop: Vec<(usize, usize)> = (0..2)
            .flat_map(|u| {
                a.units[u]
                    .wheels_on_stop
                    .iter()
                    .map(move |&w| (u + 1, w + 1))
            })
            .collect();
        assert_eq!(on_stop, row.on_stop, "Δs {at}");
        for (unit, want) in row.contact_mm.iter().enumerate() {
            let got = a.units[unit].contact_length / MM;
            assert!(
                (got - want).abs() <= 0.005 + 1e-9,
                "Δs {at}: L{} {got:.3} vs {want}",
                unit + 1
            );
        }
        let heights = [
            a.units[0].sprocket_height(),
            a.units[0].idler_height(),
            a.units[1].sprocket_height(),
            a.units[1].idler_height(),
            a.lowest_hitch_height(),
        ];
        for (got, want) in heights.iter().zip(row.heights_mm) {
            assert!(
                (got / MM - want).abs() <= 0.005 + 1e-9,
                "Δs {at}: height {:.3} vs {want}",
                got / MM
            );
        }
        assert!(
            (a.joints[0].loads.force_z - row.coupling_n).abs() <= 0.05 + 1e-9,
            "Δs {at}: F_Az {:.2}",
            a.joints[0].loads.force_z
        );
        let moments = [
            a.joints[0].loads.pitch_moment_front,
            a.joints[0].loads.pitch_moment_rear,
        ];
        for (got, want) in moments.iter().zip(row.moments_n_m) {
            assert!(
                (got - want).abs() <= 0.05 + 1e-9,
                "Δs {at}: moment {got:.2} vs {want}"
            );
        }
        assert!(
            a.link_balance(&vehicle).abs() < 1e-6,
            "Δs {at}: link balance {}",
            a.link_balance(&vehicle)
        );
    }
}

/// Every wheel load is non-negative, none is past its stop, free wheels carry nothing,
/// the loads carry the weight, and the residuals are tiny.
fn assert_physical(vehicle: &Vehicle, a: &StaticAttitude) {
    let weight = vehicle.mass() * vehicle.gravity();
    let total: f64 = a.units.iter().map(|u| 2.0 * u.track_load).sum();
    assert_relative_eq!(total, weight, max_relative = 1e-12);
    for (unit, attitude) in a.units.iter().enumerate() {
        let s = vehicle.units()[unit].suspension;
        for wheel in &attitude.wheels {
            assert!(wheel.load >= 0.0, "negative load {wheel:?}");
            assert!(
                wheel.arm_angle >= s.bump_stop_angle + attitude.pitch - 1e-12,
                "arm past its stop {wheel:?}"
            );
            assert!(wheel.arm_angle <= s.free_arm_angle + attitude.pitch + 1e-12);
            match wheel.state {
                WheelState::Free => assert!(
                    wheel.load == 0.0
                        && wheel.centre.y >= vehicle.track().wheel_centre_height() - 1e-12
                ),
                _ => assert_relative_eq!(
                    wheel.centre.y,
                    vehicle.track().wheel_centre_height(),
                    epsilon = 1e-9
                ),
            }
        }
    }
    assert!(
        a.residuals.force < 1e-8 && a.residuals.moment < 1e-8 && a.residuals.contact < 1e-12,
        "{}",
        a.residuals
    );
    assert!(a.link_balance(vehicle).abs() < 1e-6);
}

#[test]
fn a_fine_sweep_converges_everywhere_and_balances_the_link() {
    let vehicle = Vehicle::paper();
    let changes: Vec<[f64; 2]> = (0..=10_000)
        .map(|i| (-50.0 + 0.01 * i as f64) * MM)
        .map(|d| [d, d])
        .collect();
    let results = sweep_strokes(&vehicle, &changes);
    assert_eq!(results.len(), changes.len());
    let mut previous: Option<f64> = None;
    for (result, [change, _]) in results.iter().zip(&changes) {
        let a = result
            .as_ref()
            .unwrap_or_else(|e| panic!("Δs {change}: {e}"));
        assert_physical(&vehicle, a);
        // The front pitch falls steadily as the cylinders extend.
        if let Some(p) = previous {
            assert!(a.units[0].pitch < p, "η1 not monotone at Δs {change}");
            assert!(
                p - a.units[0].pitch < 0.01_f64.to_radians() * 1.5,
                "η1 jumps at Δs {change}"
            );
        }
        previous = Some(a.units[0].pitch);
    }
}

#[test]
fn cold_and_warm_starts_agree() {
    let vehicle = Vehicle::paper();
    let solver = StaticSolver::new(&vehicle);
    let mut hint = None;
    for i in 0..=100 {
        let change = (-50.0 + i as f64) * MM;
        let warm = solver.solve_common_from(change, hint.as_ref()).unwrap();
        let cold = solver.solve_common(change).unwrap();
        assert_relative_eq!(
            warm.joints[0].link_angle,
            cold.joints[0].link_angle,
            epsilon = 1e-12
        );
        assert_eq!(warm.units[0].wheels_on_stop, cold.units[0].wheels_on_stop);
        hint = Some(warm.hint());
    }
}

#[test]
fn different_front_and_rear_strokes() {
    let vehicle = Vehicle::paper();
    let solver = StaticSolver::new(&vehicle);
    let a = solver.solve(&[-30.0 * MM, 20.0 * MM]).unwrap();
    assert_physical(&vehicle, &a);
    assert_relative_eq!(
        a.units[0].pitch - a.units[1].pitch,
        a.joints[0].relative_pitch(),
        epsilon = 1e-12
    );
}

#[test]
fn other_vehicles_are_solved_too() {
    let heavier: Override = "units[1].mass_kg=540".parse().unwrap();
    let soft: Override = "units[*].suspension.torsion_stiffness_n_m_per_rad=61.5"
        .parse()
        .unwrap();
    let stiff: Override = "units[*].suspension.torsion_stiffness_n_m_per_rad=184.5"
        .parse()
        .unwrap();
    let longer: Override = "joints[0].link_length_mm=450".parse().unwrap();
    let five: Override = "units[0].road_wheels_per_side=5".parse().unwrap();
    for overrides in [
        vec![heavier],
        vec![soft.clone()],
        vec![stiff],
        vec![longer],
        vec![five],
    ] {
        // Half-stiffness bars hang at θ0 = 70.8°: past ±19° of unit pitch the free arm
        // would pass the vertical, outside the trailing-arm model (tested below).
        let limit = if overrides[0] == soft { 30.0 } else { 50.0 };
        let vehicle = load(PAPER_VEHICLE_JSON, &overrides).unwrap();
        let solver = StaticSolver::new(&vehicle);
        for change in [-50.0, -35.0, -20.0, -5.0, 0.0, 5.0, 20.0, 35.0, 50.0]
            .into_iter()
            .filter(|c: &f64| c.abs() <= limit)
        {
            let a = solver
                .solve_common(change * MM)
                .unwrap_or_else(|e| panic!("{overrides:?} Δs {change}: {e}"));
            assert_physical(&vehicle, &a);
        }
    }
}

#[test]
fn strokes_outside_the_range_are_typed_errors() {
    let vehicle = Vehicle::paper();
    let error = StaticSolver::new(&vehicle)
        .solve(&[-51.0 * MM, 0.0])
        .unwrap_err();
    assert!(matches!(error, SolveError::Stroke(_)));
    assert!(
        error
            .to_string()
            .contains("joints[0] front cylinder stroke change -51.000 mm")
    );
}

#[test]
fn arms_past_the_vertical_are_a_typed_error_with_the_reason() {
    let soft: Override = "units[*].suspension.torsion_stiffness_n_m_per_rad=61.5"
        .parse()
        .unwrap();
    let vehicle = load(PAPER_VEHICLE_JSON, &[soft]).unwrap();
    let error = StaticSolver::new(&vehicle)
        .solve_common(-50.0 * MM)
        .unwrap_err();
    // Fully retracted, the soft-sprung vehicle tips nose-up until the front unit's hanging
    // arms reach the vertical, at 90° − θ0.
    let SolveError::CannotStand {
        unit,
        pitch_limit,
        free_arms,
        ..
    } = &error
    else {
        panic!("{error:?}")
    };
    assert_eq!((*unit, *free_arms), (0, true));
    let theta0 = atv_kinematics::TorsionBar::of(&vehicle.units()[0]).free_angle;
    assert_relative_eq!(*pitch_limit, FRAC_PI_2 - theta0, epsilon = 1e-12);
    assert!(
        error
            .to_string()
            .contains("cannot stand on its road wheels"),
        "{error}"
    );
}

#[test]
fn the_bracketed_fallback_finds_the_newton_answer() {
    let vehicle = Vehicle::paper();
    let solver = StaticSolver::new(&vehicle);
    // One point per stop set of the paper vehicle's sweep: two stops, one, none.
    for change in [-50.0, -40.0, -19.0, -10.0, 0.0, 3.0, 10.0, 20.0, 26.0, 50.0] {
        let d = change * MM;
        let newton = solver.solve_common(d).unwrap();
        let rigid = solver.rigid(&newton.stroke_changes()).unwrap();
        let mut best = Residuals::default();
        let done = solver
            .bracketed(&rigid, &mut best)
            .unwrap_or_else(|| panic!("Δs {change}"));
        let bracketed = solver.attitude(&rigid, &done, SolveMethod::Bracketed);
        assert_relative_eq!(
            bracketed.joints[0].link_angle,
            newton.joints[0].link_angle,
            epsilon = 1e-11
        );
        assert_relative_eq!(
            bracketed.joints[0].front_hitch.y,
            newton.joints[0].front_hitch.y,
            epsilon = 1e-12
        );
        assert_eq!(
            bracketed.units[0].wheels_on_stop, newton.units[0].wheels_on_stop,
            "Δs {change}"
        );
        assert_eq!(
            bracketed.units[1].wheels_on_stop, newton.units[1].wheels_on_stop,
            "Δs {change}"
        );
    }
}

#[test]
fn the_analytic_jacobian_matches_central_differences() {
    // Every analytic derivative of the static system — wheel loads through the arm law,
    // wheel-centre X, centres of mass, stop contacts — against central differences, for
    // the paper vehicle and a four-unit chain, with no stop, one and two stops, near the
    // solution and away from it. Points where a wheel changes state within a step (a kink
    // of the piecewise-smooth system) are skipped.
    use crate::statics::{DIM, StopSet};
    use atv_numeric::jacobian_mismatch;
    let four = load(
        include_str!("../../../fixtures/vehicles/four-unit.json"),
        &[],
    )
    .unwrap();
    let paper = Vehicle::paper();
    let mut checked = 0;
    for vehicle in [&paper, &four] {
        let solver = StaticSolver::new(vehicle);
        let n = vehicle.unit_count();
        let last = vehicle.units()[n - 1].road_wheels - 1;
        for change in [-0.02, -0.005, 0.0, 0.01, 0.02] {
            let Ok(solved) = solver.solve_common(change) else {
                continue;
            };
            let rigid = solver.rigid(&solved.stroke_changes()).unwrap();
            let hint = solved.hint();
            let stop_sets = [
                StopSet::default(),
                StopSet::default().with(WheelId { unit: 0, wheel: 0 }),
                StopSet::default()
                    .with(WheelId { unit: 0, wheel: 0 })
                    .with(WheelId {
                        unit: n - 1,
                        wheel: last,
                    }),
            ];
            for stops in stop_sets {
                for (dpsi, dz) in [(0.0, 0.0), (0.01, -0.003), (-0.02, 0.004)] {
                    let x: [f64; DIM] =
                        [hint.link_angle + dpsi, hint.hitch_height + dz, 120.0, 80.0];
                    let Some(system) = solver.evaluate(&rigid, stops, &x) else {
                        continue;
                    };
                    let steps = [1e-7, 1e-8, 1e-4, 1e-4];
                    let mismatch =
                        jacobian_mismatch(&system.jacobian, &x, system.dim, &steps, |p| {
                            solver.evaluate(&rigid, stops, p).map(|s| s.residual)
                        });
                    // A kink inside the difference stencil shows as an O(1) mismatch.
                    // At the solution itself a wheel sits exactly where it lands or meets
                    // its stop, so those points are kinks (mismatch 0.03–0.7 there); the
                    // smooth points agree to about 1e-8.
                    if mismatch > 1e-2 {
                        continue;
                    }
                    assert!(
                        mismatch < 1e-6,
                        "{} Δs {change}: mismatch {mismatch:e}",
                        vehicle.name()
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 30, "only {checked} smooth points checked");
}

#[test]
fn the_analytic_jacobian_holds_where_wheels_rest_on_slopes_and_corners() {
    // On uneven ground a wheel's contact slides along the ground as its pivot moves: the
    // reach rates carry the ground's slope under the wheel (a ramp's, or the circle's about
    // a corner). The static system against central differences for the paper vehicle
    // standing across a 15° ramp's foot and on a 60 mm step's corner, at neutral, away
    // from the solution (where wheels sit exactly at their kinks).
    use crate::statics::{DIM, StopSet};
    use atv_numeric::jacobian_mismatch;
    use atv_terrain::Ground;
    let vehicle = Vehicle::paper();
    let rise = 2000.0 * 15f64.to_radians().tan();
    let ramp = atv_terrain::load(&format!(
        r#"{{"name": "ramp", "points_mm": [[0, 0], [1000, 0], [3000, {rise}]]}}"#
    ))
    .unwrap();
    let step =
        atv_terrain::load(r#"{"name": "step", "points_mm": [[0, 0], [1000, 0], [1000, 60]]}"#)
            .unwrap();
    let (mut checked, mut on_slope) = (0, 0);
    for (terrain, offsets) in [
        (&ramp, [0.3, 0.0, -0.4, -0.9]),
        (&step, [0.45, 0.2, -0.1, -0.6]),
    ] {
        for offset in offsets {
            let ground = atv_terrain::Shifted {
                ground: terrain,
                offset,
            };
            let solver = StaticSolver::on_ground(&vehicle, &ground);
            let Ok(solved) = solver.solve(&[0.0, 0.0]) else {
                continue;
            };
            let rigid = solver.rigid(&[0.0, 0.0]).unwrap();
            let hint = solved.hint();
            // A loaded wheel whose envelope rests where the dilated ground is not level.
            let radius = vehicle.track().wheel_centre_height();
            let uneven = solved.units.iter().flat_map(|u| &u.wheels).any(|w| {
                w.load > 0.0
                    && ground
                        .level_centre_height(w.centre.x, w.centre.x, radius)
                        .is_none()
            });
            for (dpsi, dz) in [(0.004, -0.002), (-0.006, 0.003), (0.01, 0.001)] {
                let x: [f64; DIM] = [hint.link_angle + dpsi, hint.hitch_height + dz, 0.0, 0.0];
                let Some(system) = solver.evaluate(&rigid, StopSet::default(), &x) else {
                    continue;
                };
                let steps = [1e-7, 1e-8, 1e-4, 1e-4];
                let mismatch = jacobian_mismatch(&system.jacobian, &x, system.dim, &steps, |p| {
                    solver
                        .evaluate(&rigid, StopSet::default(), p)
                        .map(|s| s.residual)
                });
                // A kink inside the stencil (a wheel landing) shows as an O(1) mismatch;
                // level ground's reach rates, taken on the ramp, were 2 % off.
                if mismatch > 0.5 {
                    continue;
                }
                assert!(
                    mismatch < 1e-6,
                    "{} offset {offset} ({dpsi}, {dz}): mismatch {mismatch:e}",
                    terrain.name()
                );
                checked += 1;
                on_slope += usize::from(uneven);
            }
        }
    }
    assert!(
        checked >= 16 && on_slope >= 16,
        "{checked} points checked, {on_slope} with a wheel on uneven ground"
    );
}

/// The driving checks of the drive issue: docs/model.md, "Contact and driving" and the paper's Sections 5.1–5.2.
mod driving {
    use approx::assert_relative_eq;
    use atv_contact::PressureModel;
    use atv_vehicle::Vehicle;

    use crate::drive::{
        acceleration_sweep, coupling_sign_changes, stroke_change_for_relative_pitch,
        stroke_change_for_unit_pitch,
    };
    use crate::{
        DriveCondition, DriveMode, StaticSolver, solve_drive, solve_drive_at_rest, solve_drive_from,
    };

    fn active(d: f64) -> DriveMode {
        DriveMode::active_common(&Vehicle::paper(), d)
    }

    fn condition(speed: f64, acceleration: f64, pressure: PressureModel) -> DriveCondition {
        DriveCondition {
            speed,
            acceleration,
            pressure,
        }
    }

    /// The paper vehicle and the four-unit fixture.
    fn two_and_four_units() -> [Vehicle; 2] {
        let four = atv_vehicle::load(
            include_str!("../../../fixtures/vehicles/four-unit.json"),
            &[],
        )
        .unwrap();
        [Vehicle::paper(), four]
    }

    #[test]
    fn a_state_driven_faster_is_the_state_solved_at_that_speed() {
        // The speed enters only the sprockets' torque (internal resistance f0 + fs v): a
        // state's torques at another speed are that speed's solve, bit for bit, steady or
        // accelerating, for two units and four.
        for vehicle in two_and_four_units() {
            for (d, acceleration) in [(0.0, 0.0), (-0.02, 0.5), (0.015, -0.5)] {
                let mode = DriveMode::active_common(&vehicle, d);
                let at = |speed| {
                    solve_drive(
                        &vehicle,
                        mode.clone(),
                        condition(speed, acceleration, PressureModel::Quadratic),
                    )
                    .unwrap()
                };
                let solved: Vec<f64> = at(1.0).tracks.iter().map(|t| t.sprocket_torque).collect();
                let moved = at(0.5).sprocket_torques_at(&vehicle, 1.0);
                assert_eq!(moved, solved);
                // Not the slower state's own torques: the speed term is there (on every
                // unit that bears; a unit lifted clear has none).
                let slow = at(0.5);
                for (fast, (track, unit)) in moved.iter().zip(slow.tracks.iter().zip(&slow.units)) {
                    assert_eq!(*fast > track.sprocket_torque, unit.track_load > 0.0);
                }
            }
        }
    }

    #[test]
    fn a_drive_started_from_its_attitude_at_rest_is_the_cold_solve() {
        // The planner starts each sample's drive from the same strokes' attitude at rest:
        // the state is the cold start's to the solvers' tolerances, for two units and four,
        // and the slip balances the ground to 1e-14 of the weight either way.
        for vehicle in two_and_four_units() {
            let weight = vehicle.mass() * vehicle.gravity();
            for (d, acceleration) in [(-0.02, 0.5), (0.015, -0.5), (0.0, 1.5)] {
                let mode = DriveMode::active_common(&vehicle, d);
                let at_rest = StaticSolver::new(&vehicle)
                    .solve(&vec![d; vehicle.cylinder_count()])
                    .unwrap();
                let condition = condition(0.5, acceleration, PressureModel::Quadratic);
                let cold = solve_drive(&vehicle, mode.clone(), condition).unwrap();
                let warm =
                    solve_drive_from(&vehicle, mode, condition, Some(&at_rest.hint())).unwrap();
                assert!(
                    (warm.slip - cold.slip).abs() < 1e-12,
                    "{} {}",
                    warm.slip,
                    cold.slip
                );
                for (w, c) in warm.tracks.iter().zip(&cold.tracks) {
                    assert_relative_eq!(w.sprocket_torque, c.sprocket_torque, max_relative = 1e-9);
                }
                for (w, c) in warm.units.iter().zip(&cold.units) {
                    assert!((w.pitch - c.pitch).abs() < 1e-10);
                }
                assert!(warm.ground_balance.abs() < 1e-12 * weight);
            }
        }
    }

    #[test]
    fn a_steady_drive_at_rest_is_the_drive_solved_again() {
        // At zero acceleration the driving attitude is the one at rest: the state built on
        // it is the one whose attitude is solved again from it, to the static solver's
        // tolerance (that solve takes one more Newton step or none), for two units and
        // four; under an acceleration it is that solve, bit for bit.
        for vehicle in two_and_four_units() {
            let weight = vehicle.mass() * vehicle.gravity();
            for d in [-0.02, 0.0, 0.015] {
                let strokes = vec![d; vehicle.cylinder_count()];
                let mode = DriveMode::active_common(&vehicle, d);
                let at_rest = StaticSolver::new(&vehicle).solve(&strokes).unwrap();
                for acceleration in [0.0, 0.5] {
                    let condition = condition(0.5, acceleration, PressureModel::Quadratic);
                    let again =
                        solve_drive_from(&vehicle, mode.clone(), condition, Some(&at_rest.hint()))
                            .unwrap();
                    let standing =
                        solve_drive_at_rest(&vehicle, &strokes, &at_rest, condition).unwrap();
                    if acceleration != 0.0 {
                        assert_eq!(standing, again);
                        continue;
                    }
                    assert_eq!(standing.units, at_rest.units);
                    assert!((standing.slip - again.slip).abs() < 1e-12);
                    for (s, a) in standing.tracks.iter().zip(&again.tracks) {
                        assert_relative_eq!(
                            s.sprocket_torque,
                            a.sprocket_torque,
                            max_relative = 1e-9
                        );
                    }
                    assert!(standing.ground_balance.abs() < 1e-12 * weight);
                }
            }
        }
    }

    #[test]
    fn level_ground_at_half_a_metre_per_second() {
        let vehicle = Vehicle::paper();
        let state = solve_drive(
            &vehicle,
            active(0.0),
            condition(0.5, 0.0, PressureModel::Quadratic),
        )
        .unwrap();
        assert_relative_eq!(state.sprocket_speed, 7.4700, epsilon = 5e-5);
        assert_relative_eq!(100.0 * state.slip, 0.838, epsilon = 5e-4);
    }

    #[test]
    fn section_5_1_table() {
        let vehicle = Vehicle::paper();
        // η1, F_q1, F_q2, F_A1x, F_A1z, Q1, Q2 (forces per track for F_q).
        let rows = [
            (-3.0, 38.3, 72.0, 34.0, 13.8, 0.691, -0.679),
            (0.0, 55.2, 55.1, -0.02, 3.1, 0.000, 0.001),
            (3.0, 73.6, 36.8, -34.6, 89.6, -0.892, 0.640),
        ];
        for (eta, fq1, fq2, fx, fz, q1, q2) in rows {
            let d = stroke_change_for_unit_pitch(&vehicle, 0, f64::to_radians(eta)).unwrap();
            let s = solve_drive(
                &vehicle,
                active(d),
                condition(3.0, 0.0, PressureModel::Quadratic),
            )
            .unwrap();
            assert_relative_eq!(s.units[0].pitch.to_degrees(), eta, epsilon = 1e-9);
            for (got, want) in [
                (s.tracks[0].traction, fq1),
                (s.tracks[1].traction, fq2),
                (s.joints[0].loads.force_x, fx),
                (s.joints[0].loads.force_z, fz),
            ] {
                assert!((got - want).abs() <= 0.2, "η1 {eta}: {got:.3} vs {want}");
            }
            for (got, want) in [
                (s.tracks[0].load_nonuniformity, q1),
                (s.tracks[1].load_nonuniformity, q2),
            ] {
                let got = got.unwrap();
                assert!(
                    (got - want).abs() <= 0.005,
                    "η1 {eta}: Q {got:.4} vs {want}"
                );
            }
            assert!(s.link_balance(&vehicle).abs() < 1e-6 && s.ground_balance.abs() < 1e-6);
        }
    }

    #[test]
    fn at_rest_the_drive_loads_are_the_static_ones() {
        let vehicle = Vehicle::paper();
        let d = -0.012;
        let s = solve_drive(
            &vehicle,
            active(d),
            condition(3.0, 0.0, PressureModel::Linear),
        )
        .unwrap();
        let rest = StaticSolver::new(&vehicle).solve_common(d).unwrap();
        assert_relative_eq!(
            s.joints[0].loads.force_z,
            rest.joints[0].loads.force_z,
            epsilon = 1e-9
        );
        for (a, b) in s.units[0].wheels.iter().zip(&rest.units[0].wheels) {
            assert_relative_eq!(a.load, b.load, epsilon = 1e-9);
        }
    }

    #[test]
    fn vertical_coupling_force_is_negative_only_in_a_narrow_band() {
        // docs/model.md, "Contact and driving" and "Paper numbers that do not reproduce": F_A1z < 0 exactly for about −2.26° < η1 < −0.27°.
        let vehicle = Vehicle::paper();
        let solver = StaticSolver::new(&vehicle);
        let force = |eta: f64| {
            let d = stroke_change_for_unit_pitch(&vehicle, 0, eta.to_radians()).unwrap();
            solver.solve_common(d).unwrap().joints[0].loads.force_z
        };
        let root = |low: f64, high: f64| {
            atv_numeric::bisect_sign_change(
                low,
                high,
                force(low),
                atv_numeric::Stop::Width(1e-4),
                false,
                |eta| Ok::<_, std::convert::Infallible>(force(eta)),
            )
            .map_or(f64::NAN, |bracket| bracket.midpoint())
        };
        assert!(force(-1.0) < 0.0 && force(-3.0) > 0.0 && force(0.0) > 0.0);
        assert!((root(-3.0, -1.0) - -2.26).abs() < 0.01);
        assert!((root(-1.0, 0.0) - -0.27).abs() < 0.01);
    }

    fn thresholds(mode: DriveMode, pressure: PressureModel) -> Vec<f64> {
        let vehicle = Vehicle::paper();
        let accelerations: Vec<f64> = (0..=200).map(|i| -5.0 + 0.05 * i as f64).collect();
        let sweep: Vec<_> = accelerations
            .iter()
            .copied()
            .zip(acceleration_sweep(
                &vehicle,
                &mode,
                3.0,
                pressure,
                &accelerations,
            ))
            .collect();
        assert!(
            sweep.iter().all(|(_, s)| s.is_ok()),
            "every acceleration solves"
        );
        coupling_sign_changes(&vehicle, &mode, 0, 3.0, pressure, &sweep, 1e-4)
    }

    #[test]
    fn section_5_2_active_thresholds() {
        let vehicle = Vehicle::paper();
        let up = stroke_change_for_relative_pitch(&vehicle, 0, 3_f64.to_radians()).unwrap();
        let down = stroke_change_for_relative_pitch(&vehicle, 0, (-3_f64).to_radians()).unwrap();
        let cases = [
            (up, PressureModel::Quadratic, [-0.224, 3.664]),
            (up, PressureModel::Linear, [-0.224, 3.994]),
            (down, PressureModel::Quadratic, [-3.286, -0.258]),
        ];
        for (d, pressure, expected) in cases {
            let changes = thresholds(active(d), pressure);
            assert_eq!(changes.len(), 2, "{pressure:?} at {d}: {changes:?}");
            for (got, want) in changes.iter().zip(expected) {
                assert!(
                    (got - want).abs() <= 0.01,
                    "{pressure:?}: threshold {got:.4} vs {want}"
                );
            }
            // Between the thresholds the front unit pulls (F_A1x < 0).
            let mid = 0.5 * (changes[0] + changes[1]);
            let s = solve_drive(&vehicle, active(d), condition(3.0, mid, pressure)).unwrap();
            assert!(s.joints[0].loads.force_x < 0.0);
        }
    }

    #[test]
    fn section_5_2_locked_and_compliant() {
        let vehicle = Vehicle::paper();
        let at = |mode, a| {
            solve_drive(&vehicle, mode, condition(3.0, a, PressureModel::Quadratic)).unwrap()
        };
        assert!((at(DriveMode::Locked, -5.0).joints[0].loads.force_x - 418.0).abs() < 1.0);
        assert!((at(DriveMode::Locked, 5.0).joints[0].loads.force_x - 381.0).abs() < 1.0);
        assert!(at(DriveMode::Locked, 0.0).joints[0].loads.force_x.abs() < 0.05);
        for a in [-5.0, -2.0, 0.0, 2.0, 5.0] {
            let locked = at(DriveMode::Locked, a);
            assert!(
                locked.joints[0].loads.force_x >= -0.05,
                "locked a {a}: {}",
                locked.joints[0].loads.force_x
            );
            assert_relative_eq!(
                locked.units[0].pitch,
                locked.units[1].pitch,
                epsilon = 1e-12
            );
            let compliant = at(DriveMode::Compliant, a);
            assert!(
                compliant.joints[0].loads.force_x.abs() < 1e-6,
                "compliant a {a}"
            );
            assert!(
                compliant.joints[0].loads.pitch_moment_front.abs() < 1e-6
                    && compliant.joints[0].loads.pitch_moment_rear.abs() < 1e-6
            );
            assert!(compliant.link_balance(&vehicle).abs() < 1e-6);
        }
        // Acceleration pitches the units up, braking down, more so when compliant.
        assert!(
            at(DriveMode::Compliant, 5.0).units[0].pitch
                > at(DriveMode::Locked, 5.0).units[0].pitch
        );
        assert!(at(DriveMode::Locked, 5.0).units[0].pitch > 0.0);
        assert!(
            at(DriveMode::Compliant, -5.0).units[0].pitch
                < at(DriveMode::Locked, -5.0).units[0].pitch
        );
    }

    #[test]
    fn impossible_conditions_are_typed_errors() {
        let vehicle = Vehicle::paper();
        let error = solve_drive(
            &vehicle,
            DriveMode::Locked,
            condition(3.0, 9.0, PressureModel::Quadratic),
        )
        .unwrap_err();
        assert!(error.to_string().contains("traction"), "{error}");
        let error = solve_drive(
            &vehicle,
            DriveMode::Locked,
            condition(-1.0, 0.0, PressureModel::Quadratic),
        )
        .unwrap_err();
        assert!(error.to_string().contains("speed -1 m/s"), "{error}");
        assert!(stroke_change_for_unit_pitch(&vehicle, 0, 40_f64.to_radians()).is_err());
    }
}

/// Each pose of the paper vehicle climbing a 400 mm wall (600 mm thick) at neutral, from
/// 900 mm in 5 mm steps, each solved from the last, handed to `each` with its position, the
/// terrain (terrain x; the attitude's `origin_x` places the pose's frame on it), the static
/// solver over the terrain seen from that frame and the rigid chain: the poses the
/// Jacobian tests check.
fn along_the_wall_climb(
    mut each: impl FnMut(
        f64,
        &TerrainAttitude,
        &atv_terrain::Profile,
        &StaticSolver<'_>,
        &crate::assembly::Rigid<'_>,
    ),
) {
    let vehicle = Vehicle::paper();
    let wall = atv_terrain::load(
        r#"{"name": "400 mm wall", "points_mm": [[0, 0], [1000, 0], [1000, 400], [1600, 400], [1600, 0]]}"#,
    )
    .unwrap();
    let strokes = [0.0, 0.0];
    let mut near: Option<TerrainAttitude> = None;
    for step in 0..=240 {
        let position = 0.9 + 0.005 * f64::from(step);
        let Ok(on) = solve_on_terrain_from(&vehicle, &wall, &strokes, position, near.as_ref())
        else {
            break;
        };
        let ground = atv_terrain::Shifted {
            ground: &wall,
            offset: -on.origin_x,
        };
        let solver = StaticSolver::on_ground(&vehicle, &ground);
        let rigid = solver.rigid(&strokes).unwrap();
        each(position, &on, &wall, &solver, &rigid);
        near = Some(on);
    }
}

/// The arms' analytic Jacobian (wheel envelopes on stretches and corners, corners on the
/// spans between wheels, the lever rule's shares), and the runs' reach rates (their total
/// ground force and moment against each reach: the coupled Newton's rows of the pose in
/// the reaches), agree with forward differences at
/// every pose of the paper vehicle climbing the 400 mm wall at neutral, with every arm
/// moved from its balance by 0.1 mm of wheel travel down, and by 0.5 mm either way (not
/// at the balance itself: there the static solver's wheels on level ground touch it at
/// depth 0, where a difference of 1e-9 sees the contact start and the derivative does
/// not; see `jacobian_mismatches` for the rows left out).
#[test]
fn the_arms_analytic_jacobian_is_the_differenced_one() {
    let (mut checked, mut worst) = (0, 0.0_f64);
    let (mut rated, mut worst_rates) = (0, 0.0_f64);
    along_the_wall_climb(|_, on, wall, solver, rigid| {
        let ground = atv_terrain::Shifted {
            ground: wall,
            offset: -on.origin_x,
        };
        let hint = on.attitude.hint();
        for (unit, body) in on.attitude.units.iter().enumerate() {
            let reaches: Vec<f64> = body.wheels.iter().map(|w| w.arm_angle.sin()).collect();
            for shift in [0.0003, -0.0017, 0.0017] {
                let moved: Vec<f64> = reaches.iter().map(|s| s + shift).collect();
                let [(mismatch, rows), (rates_mismatch, wheels)] = solver
                    .assembly
                    .jacobian_mismatches(
                        rigid,
                        (hint.link_angle, hint.hitch_height),
                        &ground,
                        unit,
                        &moved,
                    )
                    .unwrap();
                worst = worst.max(mismatch);
                checked += rows;
                worst_rates = worst_rates.max(rates_mismatch);
                rated += wheels;
            }
        }
    });
    assert!(checked > 3000, "{checked} rows checked");
    assert!(worst < 1e-3, "worst relative difference {worst:e}");
    assert!(rated > 3000, "{rated} wheels' reach rates checked");
    assert!(
        worst_rates < 1e-3,
        "reach rates: worst relative difference {worst_rates:e}"
    );
}

/// The coupled Newton's ψ and Z_A columns (the runs' pose rates, the bar law's pitch rate,
/// wheels at a bound following it) are central differences of its evaluation: along the
/// paper vehicle's climb of the 400 mm wall at neutral, at the balanced reaches and with
/// every reach moved off them, at traction utilisations 0 and 0.5. (Measured: 42,036
/// entries, the worst 5.3e-5 of its kind's largest — round-off in the arms' rows of a unit
/// in the air, whose entries are all below 2e-3.)
#[test]
fn the_coupled_pose_columns_are_the_differenced_ones() {
    use crate::track::{PlacedAt, Placement};
    let (mut compared, mut worst) = (0, 0.0_f64);
    along_the_wall_climb(|position, on, wall, solver, rigid| {
        let placement = Placement {
            terrain: wall,
            at: PlacedAt::Anchor(Anchor::LeadingEdge, position),
        };
        let hint = on.attitude.hint();
        let balanced: Vec<Vec<f64>> = on
            .attitude
            .units
            .iter()
            .map(|body| body.wheels.iter().map(|w| w.arm_angle.sin()).collect())
            .collect();
        for shift in [0.0, 0.0003, -0.0017] {
            let reaches: Vec<Vec<f64>> = balanced
                .iter()
                .map(|unit| unit.iter().map(|s| s + shift).collect())
                .collect();
            for lambda in [0.0, 0.5] {
                let (mismatch, entries) = solver
                    .assembly
                    .pose_column_mismatch(
                        rigid,
                        &placement,
                        [hint.link_angle, hint.hitch_height, lambda],
                        &reaches,
                    )
                    .unwrap();
                worst = worst.max(mismatch);
                compared += entries;
            }
        }
    });
    assert!(compared > 10_000, "{compared} entries compared");
    assert!(worst < 1e-4, "worst relative difference {worst:e}");
}

#[test]
fn the_bracketed_search_finds_the_attitude_the_stop_sets_would() {
    // The static solver bisects the pitch moment on ψ before it runs Newton on every stop
    // set (88 runs for three units, most failing where the bracket finds the attitude in a
    // fraction of their time). Where both find one it is the same: chains of three and
    // four units over every common stroke on flat ground, and a three-unit chain at its
    // -25 mm strokes over a trench 800 mm wide and 1 m deep (where a crossing drops in).
    use crate::statics::Residuals;
    let fixture = |json: &str| load(json, &[]).unwrap();
    let three = fixture(include_str!("../../../fixtures/vehicles/three-unit.json"));
    let four = fixture(include_str!("../../../fixtures/vehicles/four-unit.json"));
    let trench = atv_terrain::load(
        r#"{"name": "trench", "points_mm": [[0, 0], [1000, 0], [1000, -1000], [1800, -1000], [1800, 0]]}"#,
    )
    .unwrap();
    let flat = atv_terrain::Flat::LEVEL;
    let mut cases: Vec<(&Vehicle, atv_terrain::Shifted<'_>, Vec<f64>)> = Vec::new();
    for vehicle in [&three, &four] {
        for mm in (-50..=50).step_by(10) {
            let strokes = vec![f64::from(mm) * 1e-3; vehicle.cylinder_count()];
            let ground = atv_terrain::Shifted {
                ground: &flat,
                offset: 0.0,
            };
            cases.push((vehicle, ground, strokes));
        }
    }
    for k in 0..=30 {
        let ground = atv_terrain::Shifted {
            ground: &trench,
            offset: -0.6 - 0.1 * f64::from(k),
        };
        cases.push((&three, ground, vec![-0.025; three.cylinder_count()]));
    }
    let (mut both, mut bracketed) = (0, 0);
    for (vehicle, ground, strokes) in &cases {
        let solver = StaticSolver::on_ground(vehicle, ground);
        let Ok(rigid) = solver.rigid(strokes) else {
            continue;
        };
        let mut best = Residuals::default();
        let starts = solver.start_angles(&rigid);
        if let (Some(a), Some(b)) = (
            solver.bracketed(&rigid, &mut best),
            solver.stop_set_search(&rigid, &starts, &mut best),
        ) {
            both += 1;
            assert!(
                (a.x[0] - b.x[0]).abs() < 1e-12 && (a.x[1] - b.x[1]).abs() < 1e-12,
                "{strokes:?} at {}: bracketed {:?}, stop sets {:?}",
                ground.offset,
                a.x,
                b.x
            );
        }
        if solver
            .solve(strokes)
            .is_ok_and(|attitude| attitude.method == SolveMethod::Bracketed)
        {
            bracketed += 1;
        }
    }
    // 34 of the 53 cases compared, 33 solved by the bracket (18 with the bracket after the
    // unit-level starts; none with it after the stop sets too).
    assert!(
        both >= 30 && bracketed >= 30,
        "{both} compared, {bracketed} bracketed"
    );
}

#[test]
fn a_unit_standing_level_on_its_stops_bears_on_its_end_wheels_at_any_height() {
    // Retracted 40 mm, the mirrored three-unit chain is a trough standing on its middle
    // unit alone, level, every arm at its stop: all its wheels reach their stops at the
    // same height, and the rigid-stop problem takes two of them. On level ground the
    // first to reach its stop is an end wheel (the pivots lie on a line); round-off once
    // picked a middle one on ground raised 250 mm (its loads 1325 N and 1864 N on wheels
    // 0 and 3, against 1728 N and 1462 N on wheels 0 and 5 at ground level).
    let vehicle = load(
        include_str!("../../../fixtures/vehicles/mirror-three-unit.json"),
        &[],
    )
    .unwrap();
    let strokes = vec![-0.04; vehicle.cylinder_count()];
    let raised_profile =
        atv_terrain::load(r#"{"name": "raised", "points_mm": [[0, 250], [5000, 250]]}"#).unwrap();
    let grounds: [(&dyn atv_terrain::Ground, f64); 4] = [
        (&atv_terrain::Flat::LEVEL, 0.0),
        (&atv_terrain::Flat { height: 0.25 }, 0.25),
        (&atv_terrain::Flat { height: -0.13 }, -0.13),
        (&raised_profile, 0.25),
    ];
    let loads: Vec<(Vec<f64>, f64)> = grounds
        .iter()
        .map(|(ground, height)| {
            let attitude = StaticSolver::on_ground(&vehicle, *ground)
                .solve(&strokes)
                .unwrap();
            let middle = &attitude.units[1];
            let stops: Vec<usize> = middle
                .wheels
                .iter()
                .enumerate()
                .filter(|(_, w)| matches!(w.state, WheelState::OnStop { .. }))
                .map(|(k, _)| k)
                .collect();
            assert_eq!(stops, [0, 5], "on ground at {height} m");
            assert_eq!(middle.wheels_on_stop, stops);
            assert!(middle.pitch.abs() < 1e-12);
            let loads = middle.wheels.iter().map(|w| w.load).collect();
            (loads, middle.centre_of_mass.y - height)
        })
        .collect();
    // The same loads, and the middle unit's centre of mass as high above each ground.
    for (other, above) in &loads[1..] {
        for (a, b) in loads[0].0.iter().zip(other) {
            assert!((a - b).abs() < 1e-6, "{:?} against {other:?}", loads[0].0);
        }
        assert!((above - loads[0].1).abs() < 1e-12);
    }
    assert!((loads[0].0[0] - 1727.73).abs() < 0.01 && (loads[0].0[5] - 1461.6).abs() < 0.1);
}

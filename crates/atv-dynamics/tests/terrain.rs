//! The static attitude on a terrain profile (`solve_on_terrain`): level ground gives the
//! flat-ground answer bit for bit, level ground raised by h the same pose raised by h, the
//! printed contacts balance the weights, and contacts the model lacks are refused by name.

use std::ops::ControlFlow;

use atv_dynamics::{
    Anchor, SolveError, StaticAttitude, StaticSolver, TerrainAttitude, TerrainSolveError,
    continue_on_terrain_at, remembering_failed_solves, settle_on_terrain_at, solve_on_terrain,
    solve_on_terrain_at,
};
use atv_terrain::{Ground, Obstacle, Profile, load};
use atv_vehicle::{Vehicle, load as load_vehicle};

const FLAT: &str = include_str!("../../../fixtures/terrain/flat.json");
const RAISED: &str = include_str!("../../../fixtures/terrain/raised-flat.json");
const WALL: &str = include_str!("../../../fixtures/terrain/wall-400.json");
const TRENCH: &str = include_str!("../../../fixtures/terrain/trench-300.json");
const THREE_UNIT: &str = include_str!("../../../fixtures/vehicles/three-unit.json");

fn profile(text: &str) -> Profile {
    load(text).expect("a valid fixture")
}

/// The ground stepping down by `height_mm` at x = 1 m.
fn step_down(height_mm: f64) -> Profile {
    let raw = Obstacle::StepDown { height_mm }
        .terrain(1000.0)
        .expect("a valid step");
    Profile::try_from(&raw).expect("a valid profile")
}

/// Every wheel load, pitch and point of two attitudes, compared bit for bit.
fn assert_same_bits(a: &StaticAttitude, b: &StaticAttitude) {
    for (ua, ub) in a.units.iter().zip(&b.units) {
        assert_eq!(ua.pitch.to_bits(), ub.pitch.to_bits());
        assert_eq!(ua.sprocket.y.to_bits(), ub.sprocket.y.to_bits());
        for (wa, wb) in ua.wheels.iter().zip(&ub.wheels) {
            assert_eq!(wa.load.to_bits(), wb.load.to_bits());
            assert_eq!(wa.centre.x.to_bits(), wb.centre.x.to_bits());
        }
    }
    for (ja, jb) in a.joints.iter().zip(&b.joints) {
        assert_eq!(
            ja.loads.pitch_moment_front.to_bits(),
            jb.loads.pitch_moment_front.to_bits()
        );
    }
}

#[test]
fn level_terrain_is_the_flat_ground_answer_exactly() {
    let vehicle = Vehicle::paper();
    let flat = profile(FLAT);
    for change in [-0.05, -0.026, 0.0, 0.01, 0.03] {
        let today = StaticSolver::new(&vehicle)
            .solve(&[change, change])
            .unwrap();
        for position in [0.0, 1.234, -7.5] {
            let on = solve_on_terrain(&vehicle, &flat, &[change, change], position).unwrap();
            assert_same_bits(&today, &on.attitude);
            assert_eq!(on.placement_solves, 1);
            // The frame is placed so that the leading edge is at the position.
            let edge = on.attitude.units[0].sprocket.x + 0.108 + on.origin_x;
            assert!((edge - position).abs() < 1e-12, "{edge} vs {position}");
        }
    }
}

#[test]
fn raised_terrain_raises_the_pose() {
    for vehicle in [Vehicle::paper(), load_vehicle(THREE_UNIT, &[]).unwrap()] {
        let raised = profile(RAISED);
        let changes = vec![0.012; vehicle.cylinder_count()];
        let today = StaticSolver::new(&vehicle).solve(&changes).unwrap();
        let on = solve_on_terrain(&vehicle, &raised, &changes, 2.0).unwrap();
        for (ua, ub) in today.units.iter().zip(&on.attitude.units) {
            assert!((ua.pitch - ub.pitch).abs() < 1e-12);
            assert!((ua.sprocket.y + 0.25 - ub.sprocket.y).abs() < 1e-12);
            assert!((ua.centre_of_mass.x - ub.centre_of_mass.x).abs() < 1e-12);
            for (wa, wb) in ua.wheels.iter().zip(&ub.wheels) {
                assert!(
                    (wa.load - wb.load).abs() < 1e-9,
                    "{} vs {}",
                    wa.load,
                    wb.load
                );
                assert!((wa.centre.y + 0.25 - wb.centre.y).abs() < 1e-12);
            }
        }
        // On top of a long plateau the vehicle stands as on the raised ground.
        let plateau = Profile::try_from(
            &Obstacle::StepUp { height_mm: 250.0 }
                .terrain(100.0)
                .unwrap(),
        )
        .unwrap();
        let top = solve_on_terrain(&vehicle, &plateau, &changes, 6.0).unwrap();
        for (ua, ub) in on.attitude.units.iter().zip(&top.attitude.units) {
            assert!((ua.pitch - ub.pitch).abs() < 1e-12);
        }
    }
}

#[test]
fn a_trench_under_a_gap_of_the_track_moves_the_pose_only_by_the_contacts_sinking() {
    // With the leading edge 3 m on, the 300 mm trench at 1.0–1.3 m passes under the rear
    // unit's front span: the wheels near its edges take the bisected contact level
    // (their arms' swing reaches over an edge) and still rest on level ground.
    let vehicle = Vehicle::paper();
    let trench = profile(TRENCH);
    assert_eq!(trench.level_centre_height(0.9, 1.1, 0.108), None);
    let today = StaticSolver::new(&vehicle).solve(&[0.0, 0.0]).unwrap();
    let on = solve_on_terrain(&vehicle, &trench, &[0.0, 0.0], 3.0).unwrap();
    // A wheel's level is bisected when its pivot's arm swing, widened by the envelope
    // radius, reaches an edge: pivot within r_b + R = 0.2385 m of it.
    let near_edge = on.attitude.units.iter().flat_map(|u| &u.wheels).any(|w| {
        let x = w.pivot.x + on.origin_x;
        (x - 1.0).abs() < 0.2385 || (x - 1.3).abs() < 0.2385
    });
    assert!(
        near_edge,
        "no wheel near the trench: the test would not test the bisection"
    );
    // Off level ground the compliant contacts hold the pose: it sinks by each contact's
    // load over its stiffness (tens of µm, the same at every wheel to within a µm), so the
    // pitch moves by 3e-8 rad and the loads by 1e-4 N.
    for (ua, ub) in today.units.iter().zip(&on.attitude.units) {
        assert!(
            (ua.pitch - ub.pitch).abs() < 1e-7,
            "{} vs {}",
            ua.pitch,
            ub.pitch
        );
        for (wa, wb) in ua.wheels.iter().zip(&ub.wheels) {
            assert!(
                (wa.load - wb.load).abs() < 1e-3,
                "{} vs {}",
                wa.load,
                wb.load
            );
        }
    }
    assert_balanced(&vehicle, &on);
}

#[test]
fn printed_contacts_balance_the_weights() {
    let raised = profile(RAISED);
    for vehicle in [Vehicle::paper(), load_vehicle(THREE_UNIT, &[]).unwrap()] {
        for change in [-0.03, 0.0, 0.02] {
            let changes = vec![change; vehicle.cylinder_count()];
            let on = solve_on_terrain(&vehicle, &raised, &changes, 0.5).unwrap();
            let g = vehicle.gravity();
            // Two track sides per contact; forces along the normal and the tangent
            // (n = (nx, nz), t = (nz, −nx) forward along the ground).
            let (mut fx, mut fz, mut moment) = (0.0, 0.0, 0.0);
            for c in &on.contacts {
                let (nx, nz) = c.normal;
                let force = (
                    2.0 * (c.normal_force * nx + c.tangential_force * nz),
                    2.0 * (c.normal_force * nz - c.tangential_force * nx),
                );
                fx += force.0;
                fz += force.1;
                moment += c.point.x * force.1 - c.point.y * force.0;
            }
            for (unit, data) in on.attitude.units.iter().zip(vehicle.units()) {
                fz -= data.mass * g;
                moment -= unit.centre_of_mass.x * data.mass * g;
            }
            assert!(fx.abs() < 1e-6, "{fx}");
            assert!(fz.abs() < 1e-6, "{fz}");
            assert!(moment.abs() < 1e-6, "{moment}");
            assert!(on.contacts.iter().all(|c| c.normal_force > 0.0));
            assert!(on.contacts.iter().all(|c| (c.point.y - 0.25).abs() < 1e-12));
            // The wheels on the ground are the contacts.
            let grounded: usize = on
                .attitude
                .units
                .iter()
                .map(|u| u.grounded_wheels().len())
                .sum();
            assert_eq!(grounded, on.contacts.len());
        }
    }
}

/// Σ F = 0 and Σ M = 0 over the printed contacts (both track sides) and the weights.
fn assert_balanced(vehicle: &Vehicle, on: &atv_dynamics::TerrainAttitude) {
    let g = vehicle.gravity();
    let (mut fx, mut fz, mut m) = (0.0, 0.0, 0.0);
    for c in &on.contacts {
        let (nx, nz) = c.normal;
        let (tx, tz) = (nz, -nx);
        let x = nx * c.normal_force + tx * c.tangential_force;
        let z = nz * c.normal_force + tz * c.tangential_force;
        fx += 2.0 * x;
        fz += 2.0 * z;
        m += 2.0 * (c.point.x * z - c.point.y * x);
    }
    for (u, data) in on.attitude.units.iter().zip(vehicle.units()) {
        fz -= data.mass * g;
        m -= data.mass * g * u.centre_of_mass.x;
    }
    let w = vehicle.mass() * g;
    assert!(fx.abs() < 1e-6 * w, "horizontal balance {fx}");
    assert!(fz.abs() < 1e-6 * w, "vertical balance {fz}");
    assert!(m.abs() < 1e-6 * w, "moment balance {m}");
}

#[test]
fn corners_and_edges_bear_with_the_forces_balanced() {
    let vehicle = Vehicle::paper();
    let wall = profile(WALL);
    // 1 mm short of the wall face: it stands as on flat ground.
    let short = solve_on_terrain(&vehicle, &wall, &[0.0, 0.0], 0.999).unwrap();
    let today = StaticSolver::new(&vehicle).solve(&[0.0, 0.0]).unwrap();
    assert_same_bits(&today, &short.attitude);
    assert_eq!(short.clearance.part, "units[0].sprocket envelope");
    assert!(
        (short.clearance.distance - 0.001).abs() < 1e-9,
        "{:?}",
        short.clearance
    );
    // 1 mm past the face the front unit stands nose up on the wall's corner.
    let on = solve_on_terrain(&vehicle, &wall, &[0.0, 0.0], 1.001).unwrap();
    assert_balanced(&vehicle, &on);
    let sprocket = on
        .contacts
        .iter()
        .find(|c| c.part.to_string() == "units[0].sprocket")
        .expect("the sprocket bears");
    assert!((sprocket.point.x + on.origin_x - 1.0).abs() < 1e-9);
    assert!((sprocket.point.y - 0.4).abs() < 1e-9);
    assert!(on.attitude.units[0].pitch > 0.05);
    // A 1 m wall is above the sprocket: 5 mm past its face the envelope runs into it.
    let high = profile(
        r#"{"name": "1 m wall", "points_mm": [[0, 0], [1000, 0], [1000, 1000], [1100, 1000], [1100, 0]]}"#,
    );
    let error = solve_on_terrain(&vehicle, &high, &[0.0, 0.0], 1.005).unwrap_err();
    let atv_dynamics::TerrainSolveError::Blocked { part, depth, .. } = &error else {
        panic!("expected the sprocket against the face, got {error}");
    };
    assert_eq!(part, "units[0].sprocket envelope");
    assert!(*depth > 0.004, "{depth}");
    // A front wheel on a trench's near edge: a contact on the corner, tilted, with the
    // tangential force it needs, and every balance closed.
    let trench = Profile::try_from(
        &Obstacle::Trench {
            width_mm: 300.0,
            depth_mm: 250.0,
        }
        .terrain(1000.0)
        .unwrap(),
    )
    .unwrap();
    let on = solve_on_terrain(&vehicle, &trench, &[0.0, 0.0], 1.3).unwrap();
    assert_balanced(&vehicle, &on);
    let edge: Vec<_> = on.contacts.iter().filter(|c| c.on_edge).collect();
    assert!(!edge.is_empty(), "{:?}", on.contacts);
    for c in &on.contacts {
        assert!(c.normal_force >= 0.0);
        assert!(c.required_friction().is_finite());
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: 64,
        failure_persistence: None,
        ..proptest::prelude::ProptestConfig::default()
    })]

    /// Every stroke setting that stands on flat ground stands on level ground at any
    /// height h and any position, in the same pose raised by h.
    #[test]
    fn every_flat_attitude_stands_raised(
        change in -0.05f64..0.05,
        height_mm in -2000.0f64..2000.0,
        position in -5.0f64..5.0,
    ) {
        let vehicle = Vehicle::paper();
        let raised = Profile::try_from(&atv_terrain::RawTerrain {
            name: "raised".to_string(),
            points_mm: vec![[-100.0, height_mm], [100.0, height_mm]],
        })
        .expect("a level profile");
        let Ok(today) = StaticSolver::new(&vehicle).solve(&[change, change]) else {
            return Ok(());
        };
        let on = solve_on_terrain(&vehicle, &raised, &[change, change], position)
            .map_err(|error| proptest::test_runner::TestCaseError::fail(error.to_string()))?;
        for (ua, ub) in today.units.iter().zip(&on.attitude.units) {
            proptest::prop_assert!((ua.pitch - ub.pitch).abs() < 1e-10);
            proptest::prop_assert!((ua.idler.y + height_mm * 1e-3 - ub.idler.y).abs() < 1e-9);
        }
    }
}

#[test]
fn a_wheel_rolls_over_a_corner_without_a_jump() {
    // The front unit's first wheels roll off a 20 mm step's corner, 1 mm at a time: the
    // top's edge passes from wheel 0's envelope (on the top) to the span behind it at
    // 1.273 m, and the pose and every wheel's load (span shares included) change by
    // little per mm (the rigid model lost the equilibrium here).
    let vehicle = Vehicle::paper();
    let step = step_down(20.0);
    let mut last: Option<atv_dynamics::TerrainAttitude> = None;
    let mut on_corner = 0;
    for k in 0..=300 {
        let x = 1.1 + 1e-3 * f64::from(k);
        let on =
            atv_dynamics::solve_on_terrain_from(&vehicle, &step, &[0.0, 0.0], x, last.as_ref())
                .unwrap_or_else(|e| panic!("at {x} m: {e}"));
        assert_balanced(&vehicle, &on);
        if on.contacts.iter().any(|c| c.on_edge) {
            on_corner += 1;
        }
        if let Some(before) = &last {
            for (a, b) in before.attitude.units.iter().zip(&on.attitude.units) {
                assert!((a.pitch - b.pitch).abs() < 2e-4, "pitch jumps at {x} m");
                for (wa, wb) in a.wheels.iter().zip(&b.wheels) {
                    assert!(
                        (wa.load - wb.load).abs() < 60.0,
                        "a load jumps at {x} m: {} → {}",
                        wa.load,
                        wb.load
                    );
                }
            }
        }
        last = Some(on);
    }
    assert!(on_corner > 20, "{on_corner}");
}

/// The paper vehicle at neutral strokes walked off a 300 mm step down in 5 mm steps of
/// p_11 from 0.5 m, each solved from the attitude before it: `visit` sees each position,
/// that attitude and the solve there, and stops the walk with `Break`. The walk stops by
/// itself at the first position without an attitude.
fn walk_off_a_300_mm_step(
    mut visit: impl FnMut(
        f64,
        Option<&TerrainAttitude>,
        &Result<TerrainAttitude, TerrainSolveError>,
    ) -> ControlFlow<()>,
) {
    let vehicle = Vehicle::paper();
    let step = step_down(300.0);
    let mut last: Option<TerrainAttitude> = None;
    for k in 0..=600 {
        let x = 0.5 + 5e-3 * f64::from(k);
        let solved = solve_on_terrain_at(
            &vehicle,
            &step,
            &[0.0, 0.0],
            Anchor::FrontPivot,
            x,
            last.as_ref(),
        );
        if visit(x, last.as_ref(), &solved).is_break() {
            return;
        }
        match solved {
            Ok(on) => last = Some(on),
            Err(_) => return,
        }
    }
}

/// Two terrain attitudes the same bit for bit: pose, loads, contacts and clearance.
fn assert_same_terrain_attitude(a: &TerrainAttitude, b: &TerrainAttitude) {
    assert_same_bits(&a.attitude, &b.attitude);
    assert_eq!(a.contacts, b.contacts);
    assert_eq!(a.clearance, b.clearance);
}

/// [`walk_off_a_300_mm_step`] to where the branch ends (the first position with no
/// attitude, p_11 at 2.3 m: the front unit tips off the edge): `at_end` gets that
/// position, the attitude before it and the solve's failure.
fn at_the_branch_end(mut at_end: impl FnMut(f64, &TerrainAttitude, &TerrainSolveError)) {
    let mut reached = false;
    walk_off_a_300_mm_step(|x, last, solved| match solved {
        Ok(_) => ControlFlow::Continue(()),
        Err(failed) => {
            at_end(x, last.expect("a first attitude"), failed);
            reached = true;
            ControlFlow::Break(())
        }
    });
    assert!(reached, "the branch never ended");
}

/// The paper vehicle's settle at neutral strokes off the 300 mm step at `x` from `near`
/// (told the direct solve's failure, or not).
fn settle_off_the_step(
    x: f64,
    near: &TerrainAttitude,
    failed: Option<&TerrainSolveError>,
) -> Result<TerrainAttitude, TerrainSolveError> {
    settle_on_terrain_at(
        &Vehicle::paper(),
        &step_down(300.0),
        &[0.0, 0.0],
        Anchor::FrontPivot,
        x,
        near,
        failed,
    )
}

#[test]
fn settling_told_the_newton_failure_is_settling_from_scratch() {
    // Over a 300 mm step down the front unit tips off the edge: the first 5 mm step whose
    // Newton loses the branch (p_11 at 2.3 m). Settling there from the last attitude,
    // told that failure, skips the Newton starts it would repeat and finds the same
    // attitude bit for bit (the same contacts, the same clearance), in fewer solves.
    at_the_branch_end(|x, near, failed| {
        assert!(
            matches!(
                failed,
                TerrainSolveError::Solve(SolveError::NoEquilibrium { .. })
            ),
            "at {x} m: {failed}"
        );
        match (
            settle_off_the_step(x, near, None),
            settle_off_the_step(x, near, Some(failed)),
        ) {
            (Ok(full), Ok(after)) => {
                assert_same_terrain_attitude(&full, &after);
                assert!(after.placement_solves < full.placement_solves);
            }
            (full, after) => panic!("at {x} m: {full:?} against {after:?}"),
        }
    });
}

#[test]
fn continuing_is_the_solve_wherever_it_finds_an_attitude() {
    // Over a 300 mm step down at 5 mm steps, from each attitude: the continuing starts
    // (the coupled Newton and the carried Jacobian, which the full solve tries first)
    // give the next attitude bit for bit wherever they give one, and none where the
    // branch ends (p_11 at 2.3 m: the front unit tips off the edge).
    let (vehicle, step) = (Vehicle::paper(), step_down(300.0));
    let no_equilibrium = |r: &Result<TerrainAttitude, TerrainSolveError>| {
        matches!(
            r,
            Err(TerrainSolveError::Solve(SolveError::NoEquilibrium { .. }))
        )
    };
    let (mut same, mut last_resort, mut ended) = (0, 0, None);
    walk_off_a_300_mm_step(|x, last, solved| {
        let Some(near) = last else {
            return ControlFlow::Continue(());
        };
        let continued =
            continue_on_terrain_at(&vehicle, &step, &[0.0, 0.0], Anchor::FrontPivot, x, near);
        match (solved, &continued) {
            (Ok(on), Ok(again)) => {
                assert_same_terrain_attitude(on, again);
                same += 1;
            }
            (Ok(_), Err(_)) => last_resort += 1,
            _ if no_equilibrium(solved) && no_equilibrium(&continued) => {
                ended = Some(x);
                return ControlFlow::Break(());
            }
            _ => panic!("at {x} m: {solved:?} against {continued:?}"),
        }
        ControlFlow::Continue(())
    });
    let ended = ended.expect("the branch ends");
    assert!((ended - 2.3).abs() < 1e-9, "{ended}");
    // Every step from the second to the last before the end: here the full solve never
    // needed its last resort.
    assert_eq!((same, last_resort), (359, 0));
}

#[test]
fn a_remembered_failure_is_the_solve_made_again() {
    // Where the front unit tips off the 300 mm step's edge (p_11 at 2.3 m) the solve from
    // the last attitude fails, and the settle from it begins with the same Newton starts.
    // Inside `remembering_failed_solves` those are not made again: the solve's failure
    // and the settled attitude are the ones made without it, bit for bit.
    at_the_branch_end(|x, near, failed| {
        let solve = || {
            solve_on_terrain_at(
                &Vehicle::paper(),
                &step_down(300.0),
                &[0.0, 0.0],
                Anchor::FrontPivot,
                x,
                Some(near),
            )
        };
        let made = settle_off_the_step(x, near, None);
        let (again, remembered, settled) =
            remembering_failed_solves(|| (solve(), solve(), settle_off_the_step(x, near, None)));
        assert_eq!(again.as_ref().err(), Some(failed));
        assert_eq!(remembered.as_ref().err(), Some(failed));
        match (made, settled) {
            (Ok(made), Ok(settled)) => {
                assert_same_terrain_attitude(&made, &settled);
                assert_eq!(made.placement_solves, settled.placement_solves);
            }
            (made, settled) => panic!("at {x} m: {made:?} against {settled:?}"),
        }
    });
}

//! Values from docs/model.md (mechanism, suspension, conventions, parameters) and docs/reproduction.md for the paper vehicle, and geometric identities
//! that hold for any vehicle.

use approx::assert_relative_eq;
use atv_vehicle::{Override, PAPER_VEHICLE_JSON, Vehicle, load};
use nalgebra::{Rotation2, Vector2};

use super::*;
use crate::mechanism::{lever_arm, mechanism_angle, mechanism_range, stroke_from_change};

const MM: f64 = 1e-3;

fn paper() -> Vehicle {
    Vehicle::paper()
}

#[test]
fn relative_pitch_at_both_stroke_ends() {
    let range = mechanism_range(&paper().joints()[0]);
    assert_relative_eq!(
        range.relative_pitch_full_retraction.to_degrees(),
        47.515,
        epsilon = 5e-4
    );
    assert_relative_eq!(
        range.relative_pitch_full_extension.to_degrees(),
        48.035,
        epsilon = 5e-4
    );
}

#[test]
fn capacity_ranges_and_where_they_occur() {
    let range = mechanism_range(&paper().joints()[0]);
    assert_relative_eq!(range.pitch_up.min.moment, 2206.50, epsilon = 0.005);
    assert_relative_eq!(range.pitch_up.max.moment, 2650.72, epsilon = 0.005);
    assert_relative_eq!(range.pitch_down.min.moment, 2992.93, epsilon = 0.005);
    assert_relative_eq!(range.pitch_down.max.moment, 3537.12, epsilon = 0.005);
    // Pitch-up: smallest from the rear cylinder fully retracted, largest where the front
    // cylinder stands perpendicular to its 261.7 mm side (s = √(b² − a²) = 229.917 mm).
    assert_eq!(range.pitch_up.min.cylinder, CylinderSide::Rear);
    assert_relative_eq!(
        range.pitch_up.min.stroke_change,
        -50.0 * MM,
        epsilon = 1e-12
    );
    assert_eq!(range.pitch_up.max.cylinder, CylinderSide::Front);
    assert_relative_eq!(
        range.pitch_up.max.stroke_change,
        (229.917_137 - 255.82) * MM,
        epsilon = 1e-6
    );
    // Pitch-down: smallest from the front cylinder fully extended, largest at the rear
    // cylinder's perpendicular stroke √(295.86² − 125.1²) = 268.110 mm.
    assert_eq!(range.pitch_down.min.cylinder, CylinderSide::Front);
    assert_relative_eq!(
        range.pitch_down.min.stroke_change,
        50.0 * MM,
        epsilon = 1e-12
    );
    assert_eq!(range.pitch_down.max.cylinder, CylinderSide::Rear);
    assert_relative_eq!(
        range.pitch_down.max.stroke_change,
        (268.110_1 - 257.51) * MM,
        epsilon = 1e-6
    );
}

#[test]
fn lever_arm_peaks_at_the_shorter_side_when_perpendicular() {
    let cylinder = paper().joints()[0].front_cylinder;
    let perpendicular = (cylinder.b.powi(2) - cylinder.a.powi(2)).sqrt();
    assert_relative_eq!(
        lever_arm(&cylinder, perpendicular),
        cylinder.a,
        max_relative = 1e-12
    );
    for offset in [-1e-3, 1e-3] {
        assert!(lever_arm(&cylinder, perpendicular + offset) < cylinder.a);
    }
}

#[test]
fn cylinder_forces_use_annulus_to_retract_and_bore_to_extend() {
    let joint = paper().joints()[0];
    // π/4 (50² − 25²) mm² × 16 MPa × 0.9 and π/4 50² mm² × 16 MPa × 0.9.
    assert_relative_eq!(
        mechanism::cylinder_force(&joint, PitchDirection::Up),
        21205.750,
        epsilon = 1e-3
    );
    assert_relative_eq!(
        mechanism::cylinder_force(&joint, PitchDirection::Down),
        28274.334,
        epsilon = 1e-3
    );
}

#[test]
fn pump_flow_extends_slower_than_it_retracts() {
    let flow: Override = "joints[0].front_cylinder.pump_flow_l_min=5"
        .parse()
        .unwrap();
    let vehicle = load(PAPER_VEHICLE_JSON, &[flow]).unwrap();
    let joint = vehicle.joints()[0];
    let limit = |cylinder, direction| mechanism::stroke_speed_limit(&joint, cylinder, direction);
    // 5 L/min = 83 333 mm³/s over 1963.50 mm² (bore: 42.44 mm/s) and 1472.62 mm²
    // (annulus: 56.59 mm/s), both below the file's 100 mm/s.
    assert_relative_eq!(
        limit(&joint.front_cylinder, PitchDirection::Down).unwrap(),
        0.042_441,
        epsilon = 1e-6
    );
    assert_relative_eq!(
        limit(&joint.front_cylinder, PitchDirection::Up).unwrap(),
        0.056_588,
        epsilon = 1e-6
    );
    // The rear cylinder has only the file's speed.
    assert_relative_eq!(
        limit(&joint.rear_cylinder, PitchDirection::Down).unwrap(),
        0.1
    );
    let none: Override = "joints[0].rear_cylinder.max_speed_mm_s=null"
        .parse()
        .unwrap();
    assert!(
        load(PAPER_VEHICLE_JSON, &[none]).is_err(),
        "null is not a number"
    );
}

#[test]
fn mechanism_angles_vanish_near_mid_stroke_and_grow_with_retraction() {
    let joint = paper().joints()[0];
    let neutral = MechanismState::at(&joint, 0, 0.0, 0.0).unwrap();
    assert!(neutral.front.mechanism_angle.to_degrees().abs() < 0.01);
    assert!(neutral.rear.mechanism_angle.to_degrees().abs() < 0.01);
    let retracted = MechanismState::at(&joint, 0, -50.0 * MM, -50.0 * MM).unwrap();
    assert_relative_eq!(
        retracted.front.mechanism_angle.to_degrees(),
        23.0729,
        epsilon = 1e-4
    );
    assert_relative_eq!(
        retracted.rear.mechanism_angle.to_degrees(),
        24.4419,
        epsilon = 1e-4
    );
    assert_relative_eq!(
        retracted.relative_pitch().to_degrees(),
        47.5148,
        epsilon = 1e-4
    );
    // Retraction drives pitch-up: the signed capacity is the rod-side one, positive.
    assert!(retracted.front.driven_capacity() > 0.0);
    let extended = MechanismState::at(&joint, 0, 50.0 * MM, 50.0 * MM).unwrap();
    assert!(extended.front.driven_capacity() < 0.0);
    assert_relative_eq!(-extended.front.driven_capacity(), 2992.93, epsilon = 0.005);
}

#[test]
fn strokes_outside_the_range_are_errors_naming_the_limit() {
    let joint = paper().joints()[0];
    let error = MechanismState::at(&joint, 0, -50.001 * MM, 0.0).unwrap_err();
    assert!(matches!(
        error,
        KinematicsError::StrokeOutOfRange {
            cylinder: CylinderId {
                joint: 0,
                side: CylinderSide::Front
            },
            ..
        }
    ));
    assert_eq!(
        error.to_string(),
        "joints[0] front cylinder stroke change -50.001 mm is outside its range -50.000 to 50.000 mm"
    );
    assert!(MechanismState::at(&joint, 0, 0.0, f64::NAN).is_err());
    // The ends themselves are inside, whatever the round-off of neutral ± 50 mm.
    let end = stroke_from_change(
        &joint.rear_cylinder,
        CylinderId {
            joint: 0,
            side: CylinderSide::Rear,
        },
        50.0 * MM,
    )
    .unwrap();
    assert!(end <= joint.rear_cylinder.stroke_max);
    assert_relative_eq!(
        mechanism_angle(&joint.rear_cylinder, end).to_degrees(),
        -23.1822,
        epsilon = 1e-4
    );
}

#[test]
fn free_arm_angle_and_level_wheel_load() {
    let vehicle = paper();
    for unit in vehicle.units() {
        let bar = TorsionBar::of(unit);
        assert_relative_eq!(bar.free_angle.to_degrees(), 52.164, epsilon = 5e-4);
        // Level (η = 0), every arm at θs: each wheel carries m g / 2n = 367.875 N.
        let load = bar.load(0.0, unit.suspension.static_arm_angle);
        assert_relative_eq!(load, 367.875, epsilon = 1e-9);
        assert_relative_eq!(
            suspension::static_wheel_load(unit, vehicle.gravity()),
            367.875,
            epsilon = 1e-9
        );
    }
}

#[test]
fn arm_state_free_loaded_and_past_stop() {
    let vehicle = paper();
    let bar = TorsionBar::of(&vehicle.units()[0]);
    let arm = bar.arm_length;
    let pitch = 5_f64.to_radians();
    // Pivot higher than the free arm can reach: the wheel hangs at θ0 + η.
    let high = arm * (bar.free_angle + pitch).sin() + 1e-3;
    let ArmState::Free { arm_angle } = bar.arm_state(pitch, high).unwrap() else {
        panic!("expected a free wheel")
    };
    assert_relative_eq!(arm_angle, bar.free_angle + pitch);
    // In between: θ = asin(lift / r_b) and the bar's load.
    let lift = arm * 0.5;
    let ArmState::Loaded { arm_angle, load } = bar.arm_state(pitch, lift).unwrap() else {
        panic!("expected a loaded wheel")
    };
    assert_relative_eq!(arm_angle, 30_f64.to_radians(), epsilon = 1e-12);
    let expected = bar.stiffness * (bar.free_angle + pitch - arm_angle) / (arm * arm_angle.cos());
    assert_relative_eq!(load, expected);
    // Below the stop: the arm would have to pass θx + η.
    let low = arm * (bar.stop_angle + pitch).sin() - 1e-3;
    let state = bar.arm_state(pitch, low).unwrap();
    assert!(matches!(state, ArmState::PastStop { .. }));
    assert_relative_eq!(state.arm_angle(), bar.stop_angle + pitch);
    // Pitched so far that the free arm would pass the vertical: refused.
    assert!(matches!(
        bar.arm_state(40_f64.to_radians(), 0.0),
        Err(KinematicsError::ArmOutOfReach { .. })
    ));
}

#[test]
fn level_attitude_of_the_paper_vehicle() {
    let level = level_attitude(&paper());
    let [front, rear] = &level.units[..] else {
        panic!("two units")
    };
    assert_relative_eq!(front.sprocket_height / MM, 263.04, epsilon = 0.005);
    let (front_hitch, rear_hitch) = (front.rear_hitch.unwrap(), rear.front_hitch.unwrap());
    assert!(front.front_hitch.is_none() && rear.rear_hitch.is_none());
    assert_relative_eq!(
        front_hitch.centre_of_mass_distance / MM,
        765.5,
        epsilon = 0.05
    );
    assert_relative_eq!(
        rear_hitch.centre_of_mass_distance / MM,
        849.5,
        epsilon = 0.05
    );
    assert_relative_eq!(front_hitch.height / MM, 196.1, epsilon = 0.05);
    assert_relative_eq!(rear_hitch.height / MM, 196.1, epsilon = 0.05);
    for unit in [front, rear] {
        assert_relative_eq!(unit.contact_length / MM, 1080.0, epsilon = 1e-9);
        assert_relative_eq!(unit.wheel_load, 367.875, epsilon = 1e-9);
        assert_relative_eq!(unit.free_arm_angle.to_degrees(), 52.164, epsilon = 5e-4);
    }
    assert_relative_eq!(
        level.joints[0].neutral_strokes.0 / MM,
        255.82,
        epsilon = 1e-9
    );
    assert_relative_eq!(
        level.joints[0].neutral_strokes.1 / MM,
        257.51,
        epsilon = 1e-9
    );
}

#[test]
fn pitching_rotates_the_body_rigidly_about_the_first_pivot() {
    let vehicle = paper();
    let unit = &vehicle.units()[1];
    let hitch = vehicle.joints()[0].rear_unit_hitch;
    let pivot = Point::new(0.3, 0.2);
    let level = UnitBody::new(unit, pivot, 0.0);
    let pitch = 17_f64.to_radians();
    let pitched = UnitBody::new(unit, pivot, pitch);
    let rotate = Rotation2::new(pitch);
    let pairs = [
        (level.sprocket(), pitched.sprocket()),
        (level.idler(), pitched.idler()),
        (level.centre_of_mass(), pitched.centre_of_mass()),
        (level.front_hitch(&hitch), pitched.front_hitch(&hitch)),
        (level.rear_hitch(&hitch), pitched.rear_hitch(&hitch)),
        (level.pivot(3), pitched.pivot(3)),
    ];
    for (at_level, at_pitch) in pairs {
        let expected = pivot + rotate * (at_level - pivot);
        assert_relative_eq!(at_pitch, expected, epsilon = 1e-12);
    }
}

#[test]
fn body_points_follow_the_table_2_directions() {
    let vehicle = paper();
    let unit = &vehicle.units()[0];
    let body = UnitBody::new(unit, Point::origin(), 0.0);
    // Level: the sprocket is ahead of and above the first pivot, the idler behind and above
    // the last one, the centre of mass behind the first one.
    let s = unit.sprocket;
    assert_relative_eq!(
        body.sprocket().coords,
        s.distance * Vector2::new(s.angle.cos(), s.angle.sin())
    );
    let i = unit.idler;
    let expected = body.last_pivot() + i.distance * Vector2::new(-i.angle.cos(), i.angle.sin());
    assert_relative_eq!(body.idler(), expected);
    assert_relative_eq!(body.last_pivot().x, -unit.pivot_span);
    let o = unit.centre_of_mass;
    assert_relative_eq!(body.centre_of_mass().x, -o.distance * o.angle.cos());
}

#[test]
fn key_points_put_free_wheels_off_the_ground() {
    let vehicle = paper();
    let unit = &vehicle.units()[0];
    let bar = TorsionBar::of(unit);
    let pitch = 5_f64.to_radians();
    // Rest the last wheel on the ground with its arm at 10° and let the bars decide the
    // others: nose-up, the front pivots stand high enough for the first wheel to hang.
    let body = UnitBody::new(unit, Point::origin(), pitch);
    let ground_centre = body.wheel_centre(5, 10_f64.to_radians()).y;
    let states: Vec<ArmState> = (0..6)
        .map(|index| {
            bar.arm_state(pitch, body.pivot(index).y - ground_centre)
                .unwrap()
        })
        .collect();
    let arm_angles: Vec<f64> = states.iter().map(ArmState::arm_angle).collect();
    let points = UnitKeyPoints::new(&vehicle, 0, pitch, &arm_angles);
    let track = vehicle.track();
    let grounded: Vec<bool> = (0..6).map(|i| points.is_grounded(i, track)).collect();
    assert_eq!(grounded, [false, true, true, true, true, true]);
    assert!(matches!(states[0], ArmState::Free { .. }));
    assert_relative_eq!(arm_angles[5], 10_f64.to_radians(), epsilon = 1e-12);
    let expected = points.wheel_centres[1].x - points.wheel_centres[5].x;
    assert_relative_eq!(points.contact_length(track), expected);
    assert_relative_eq!(
        expected,
        4.0 * unit.pivot_pitch() * pitch.cos()
            + unit.suspension.arm_length * (arm_angles[5].cos() - arm_angles[1].cos()),
        epsilon = 1e-12
    );
    assert!(points.height(&points.sprocket) > 263.04 * MM);
}

#[test]
fn softer_bars_raise_the_free_angle() {
    let softer: Override = "units[*].suspension.torsion_stiffness_n_m_per_rad=61.5"
        .parse()
        .unwrap();
    let vehicle = load(PAPER_VEHICLE_JSON, &[softer]).unwrap();
    let bar = TorsionBar::of(&vehicle.units()[0]);
    // θ0 − θs doubles: 2 × 18.644° on top of 33.52°.
    assert_relative_eq!(
        bar.free_angle.to_degrees(),
        33.52 + 2.0 * (52.1643 - 33.52),
        epsilon = 1e-3
    );
}

#[test]
fn stroke_for_an_angle_inverts_the_mechanism_angle() {
    let joint = paper().joints()[0];
    for side in CylinderSide::BOTH {
        let cylinder = side.of(&joint);
        for stroke in [
            cylinder.stroke_min,
            cylinder.neutral_stroke(),
            cylinder.stroke_max,
        ] {
            let angle = mechanism_angle(cylinder, stroke);
            assert_relative_eq!(
                mechanism::stroke_for_mechanism_angle(cylinder, angle),
                stroke,
                epsilon = 1e-12
            );
        }
    }
}

#[test]
fn a_chain_is_hung_through_its_joints() {
    let vehicle = load(
        include_str!("../../../fixtures/vehicles/four-unit.json"),
        &[],
    )
    .unwrap();
    let changes = [-0.02, -0.01, 0.0, 0.015, 0.03, -0.005];
    let states = MechanismState::chain(&vehicle, &changes).unwrap();
    let angles: Vec<(f64, f64)> = states.iter().map(MechanismState::angles).collect();
    let shape = ChainShape::new(&vehicle, &angles);
    let pose = shape.place(0.0, 0.1961);
    for (k, state) in states.iter().enumerate() {
        // η_k = η_Ak + η_A1 and η_{k+1} = η_Ak − η_A2 at every joint (eq 8).
        let (eta_a1, eta_a2) = state.angles();
        assert_relative_eq!(
            pose.unit_pitch(k),
            pose.link_angle_of(k) + eta_a1,
            epsilon = 1e-15
        );
        assert_relative_eq!(
            pose.unit_pitch(k + 1),
            pose.link_angle_of(k) - eta_a2,
            epsilon = 1e-15
        );
        assert_relative_eq!(
            pose.unit_pitch(k) - pose.unit_pitch(k + 1),
            state.relative_pitch(),
            epsilon = 1e-15
        );
        // The link has its length, and its ends are the units' hitches.
        let (front, rear) = pose.joint_hitches(k);
        assert_relative_eq!(
            (front - rear).norm(),
            vehicle.joints()[k].link_length,
            epsilon = 1e-12
        );
        let angle = (front.y - rear.y).atan2(front.x - rear.x);
        assert_relative_eq!(angle, pose.link_angle_of(k), epsilon = 1e-12);
    }
    // Turning the chain turns every point about joint 0's front hitch.
    let turned = shape.place(0.2, 0.1961);
    let (at_level, at_turn) = (pose.body(3).idler(), turned.body(3).idler());
    let hitch = Point::new(0.0, 0.1961);
    let expected = hitch + Rotation2::new(0.2) * (at_level - hitch);
    assert_relative_eq!(at_turn, expected, epsilon = 1e-12);
    assert_relative_eq!(pose.turn_rate(at_level).x, -(at_level.y - 0.1961));
    assert!(matches!(
        MechanismState::chain(&vehicle, &[0.0; 2]),
        Err(KinematicsError::StrokeCount {
            given: 2,
            cylinders: 6
        })
    ));
}

#[test]
fn cylinder_eyes_lie_a_stroke_apart_a_lever_arm_from_the_hitch() {
    let vehicle = load(
        include_str!("../../../fixtures/vehicles/three-unit.json"),
        &[],
    )
    .unwrap();
    let changes = [-0.05, 0.02, 0.0, 0.05];
    let states = MechanismState::chain(&vehicle, &changes).unwrap();
    let angles: Vec<(f64, f64)> = states.iter().map(MechanismState::angles).collect();
    let shape = ChainShape::new(&vehicle, &angles);
    let pose = shape.place(0.1, 0.3);
    for (k, (joint, state)) in vehicle.joints().iter().zip(&states).enumerate() {
        let hitches = pose.joint_hitches(k);
        for (side, hitch, cylinder_state, unit) in [
            (CylinderSide::Front, hitches.0, state.front, k),
            (CylinderSide::Rear, hitches.1, state.rear, k + 1),
        ] {
            let cylinder = side.of(joint);
            let eyes = mechanism::cylinder_eyes(
                cylinder,
                side,
                hitch,
                pose.link_angle_of(k),
                cylinder_state.mechanism_angle,
            );
            assert_eq!(eyes.hitch, hitch);
            // The triangle's sides: a and b from the hitch, the stroke between the eyes.
            assert_relative_eq!((eyes.link_eye - hitch).norm(), cylinder.a, epsilon = 1e-12);
            assert_relative_eq!((eyes.unit_eye - hitch).norm(), cylinder.b, epsilon = 1e-12);
            assert_relative_eq!(eyes.length(), cylinder_state.stroke, epsilon = 1e-12);
            // The hitch is the lever arm away from the cylinder's line.
            let along = (eyes.unit_eye - eyes.link_eye) / eyes.length();
            let offset = hitch - eyes.link_eye;
            let distance = (offset.x * along.y - offset.y * along.x).abs();
            assert_relative_eq!(distance, cylinder_state.lever_arm, epsilon = 1e-12);
            // Side b lies along the pitched unit's axis, pointing into it; side a above the
            // link.
            let into_unit = (eyes.unit_eye - hitch) / cylinder.b;
            let pitch = pose.unit_pitch(unit);
            let axis = Vector2::new(pitch.cos(), pitch.sin());
            let sign = if side == CylinderSide::Front {
                1.0
            } else {
                -1.0
            };
            assert_relative_eq!(into_unit, sign * axis, epsilon = 1e-12);
            assert!(eyes.link_eye.y > hitch.y);
        }
    }
}

#[test]
fn the_pitched_bar_derivatives_match_finite_differences() {
    let bar = TorsionBar::of(&paper().units()[0]);
    let (pitch, reach) = (0.05, 0.6);
    let arm = bar.pitched(pitch).unwrap().arm(reach);
    assert_eq!(arm.kind, ArmKind::Loaded);
    let h = 1e-7;
    let at = |p: f64, u: f64| bar.pitched(p).unwrap().arm(u);
    let dq_dpitch = (at(pitch + h, reach).load - at(pitch - h, reach).load) / (2.0 * h);
    let dq_dreach = (at(pitch, reach + h).load - at(pitch, reach - h).load) / (2.0 * h);
    let dangle_dreach = (at(pitch, reach + h).angle - at(pitch, reach - h).angle) / (2.0 * h);
    assert_relative_eq!(arm.dload.0, dq_dpitch, max_relative = 1e-6);
    assert_relative_eq!(arm.dload.1, dq_dreach, max_relative = 1e-6);
    assert_relative_eq!(arm.dangle.1, dangle_dreach, max_relative = 1e-6);
    let stop = bar.pitched(pitch).unwrap().at_stop();
    let dstop = (bar.pitched(pitch + h).unwrap().at_stop().load
        - bar.pitched(pitch - h).unwrap().at_stop().load)
        / (2.0 * h);
    assert_relative_eq!(stop.dload.0, dstop, max_relative = 1e-6);
}

//! Section 4.3.4 and Table 7 for the paper vehicle.

use approx::assert_relative_eq;
use atv_vehicle::Vehicle;

use crate::capability::{CapabilityError, Phase, capability, clearances};

const MM: f64 = 1e-3;

#[test]
fn the_paper_vehicle_climbs_593_mm() {
    let vehicle = Vehicle::paper();
    let reach = capability(&vehicle, 0.5 * MM).unwrap();
    assert_relative_eq!(reach.level_sprocket_height / MM, 263.04, epsilon = 0.005);
    let best: Vec<(Phase, f64, f64)> = reach
        .phases
        .iter()
        .map(|p| (p.phase, p.best_height / MM, p.best_stroke_change / MM))
        .collect();
    // MODEL.md §10: h_s1 754.44 and h_I2 592.81 at full retraction; h_I1 673.43 and
    // h_Amin 668.65 at full extension.
    let expected = [
        (Phase::FrontSprocket, 754.44, -50.0),
        (Phase::FrontIdler, 673.43, 50.0),
        (Phase::Hitch, 668.65, 50.0),
        (Phase::RearIdler, 592.81, -50.0),
    ];
    for ((phase, height, change), (want_phase, want_height, want_change)) in
        best.iter().zip(expected)
    {
        assert_eq!(*phase, want_phase);
        assert!(
            (height - want_height).abs() < 0.005,
            "{phase}: {height:.3} vs {want_height}"
        );
        assert!((change - want_change).abs() < 1e-9, "{phase}: at {change}");
    }
    assert_eq!(reach.limiting().phase, Phase::RearIdler);
    assert_relative_eq!(reach.wall_height() / MM, 592.81, epsilon = 0.005);
    assert_relative_eq!(100.0 * reach.improvement(), 125.4, epsilon = 0.05);
}

#[test]
fn a_400_mm_wall_needs_minus_19_22_26_minus_26() {
    let vehicle = Vehicle::paper();
    let phases = clearances(&vehicle, 400.0 * MM, 0.5 * MM).unwrap();
    let whole: Vec<f64> = phases
        .iter()
        .map(|p| (p.whole_mm_stroke_change / MM).round())
        .collect();
    assert_eq!(whole, [-19.0, 22.0, 26.0, -26.0]);
    for clearance in &phases {
        let exact = clearance.stroke_change / MM;
        // The exact stroke is within the last millimetre, and the whole-mm one clears.
        assert!(exact.abs() <= clearance.whole_mm_stroke_change.abs() / MM + 1e-9);
        assert!(exact.abs() > clearance.whole_mm_stroke_change.abs() / MM - 1.0);
        assert!(clearance.phase.height(&clearance.attitude) >= 400.0 * MM);
    }
    // Table 7 attitudes as the model gives them (MODEL.md §10): phase 1 at −19 mm.
    assert_relative_eq!(
        phases[0].attitude.front_pitch().to_degrees(),
        9.726,
        epsilon = 5e-4
    );
    assert_relative_eq!(
        phases[2].attitude.lowest_hitch_height() / MM,
        406.83,
        epsilon = 0.005
    );
}

#[test]
fn a_wall_above_the_limit_names_the_phase() {
    let vehicle = Vehicle::paper();
    let error = clearances(&vehicle, 600.0 * MM, 0.5 * MM).unwrap_err();
    match &error {
        CapabilityError::NotClimbable {
            phase, best_height, ..
        } => {
            assert_eq!(*phase, Phase::RearIdler);
            assert!((best_height / MM - 592.81).abs() < 0.005);
        }
        other => panic!("{other:?}"),
    }
    assert!(
        error
            .to_string()
            .contains("phase 4 (rear idler h_I2) reaches at most 592.81 mm"),
        "{error}"
    );
}

#[test]
fn a_low_wall_needs_no_pitch() {
    let vehicle = Vehicle::paper();
    let phases = clearances(&vehicle, 150.0 * MM, 1.0 * MM).unwrap();
    for clearance in phases {
        assert!(
            clearance.stroke_change.abs() < 1e-12,
            "{:?}",
            clearance.phase
        );
    }
}

mod wall_crossing {
    use approx::assert_relative_eq;
    use atv_vehicle::Vehicle;

    use crate::capability::CapabilityError;
    use crate::pchip::EndSlopes;
    use crate::plan::{PlanError, PlanRequest, plan_wall_crossing};

    const MM: f64 = 1e-3;

    #[test]
    fn the_400_mm_wall() {
        let vehicle = Vehicle::paper();
        let plan = plan_wall_crossing(&vehicle, &PlanRequest::paper(400.0 * MM)).unwrap();
        let strokes: Vec<f64> = plan
            .key_stroke_changes
            .iter()
            .map(|s| (s / MM).round())
            .collect();
        assert_eq!(strokes, [0.0, -19.0, 22.0, 26.0, -26.0, 0.0]);
        let durations: Vec<f64> = plan.phases.iter().map(|p| p.end - p.start).collect();
        for (got, want) in durations.iter().zip([2.000, 3.175, 0.731, 3.170, 1.0]) {
            assert!((got - want).abs() < 5e-4, "duration {got:.4} vs {want}");
        }
        for (got, want) in plan
            .key_sprocket_speeds
            .iter()
            .zip([7.470, 7.532, 7.567, 7.553, 7.630, 7.470])
        {
            assert!((got - want).abs() < 0.002, "ω {got:.4} vs {want}");
        }
        // Attitudes as MODEL.md §10 / Table 7.
        assert_relative_eq!(
            plan.phases[0].attitude.front_pitch().to_degrees(),
            9.726,
            epsilon = 5e-4
        );
        assert_relative_eq!(
            plan.phases[2].governing_height.unwrap() / MM,
            406.83,
            epsilon = 0.005
        );
        assert_relative_eq!(
            plan.phases[3].attitude.front_pitch().to_degrees(),
            13.772,
            epsilon = 5e-4
        );
        // No overshoot: the stroke stays within the key strokes.
        for sample in &plan.trajectory {
            assert!(
                sample.stroke_change >= -26.0 * MM - 1e-12
                    && sample.stroke_change <= 26.0 * MM + 1e-12
            );
        }
        let ratio = plan
            .checks
            .iter()
            .find(|c| c.name == "pitch_moment")
            .unwrap();
        assert!(
            (ratio.value - 0.70).abs() < 0.01,
            "peak moment/capacity {}",
            ratio.value
        );
        assert!(plan.feasible());
        assert_relative_eq!(plan.total_duration(), 10.076, epsilon = 1e-3);
    }

    #[test]
    fn zero_end_slopes_start_and_stop_at_rest() {
        let vehicle = Vehicle::paper();
        let request = PlanRequest {
            end_slopes: EndSlopes::Zero,
            ..PlanRequest::paper(400.0 * MM)
        };
        let plan = plan_wall_crossing(&vehicle, &request).unwrap();
        let first = plan.trajectory.first().unwrap();
        let last = plan.trajectory.last().unwrap();
        assert!(first.stroke_rate.abs() < 1e-12 && last.stroke_rate.abs() < 1e-12);
        let plain = plan_wall_crossing(&vehicle, &PlanRequest::paper(400.0 * MM)).unwrap();
        assert!(
            plain.trajectory[0].stroke_rate.abs() > 1e-3,
            "plain PCHIP starts the cylinder moving"
        );
    }

    #[test]
    fn lower_and_higher_walls_plan_and_pass() {
        let vehicle = Vehicle::paper();
        for wall in [300.0, 500.0, 580.0] {
            let plan = plan_wall_crossing(&vehicle, &PlanRequest::paper(wall * MM)).unwrap();
            assert!(plan.feasible(), "{wall} mm: {:?}", plan.checks);
            assert!(plan.key_times.windows(2).all(|w| w[1] > w[0]));
            for (phase, key) in plan
                .phases
                .iter()
                .take(4)
                .zip(&plan.key_stroke_changes[1..5])
            {
                assert!(phase.governing_height.unwrap() >= wall * MM);
                assert_relative_eq!(phase.stroke_change, *key);
            }
        }
    }

    #[test]
    fn limits_are_checked_when_given() {
        let vehicle = Vehicle::paper();
        let request = PlanRequest {
            max_stroke_rate: Some(5.0 * MM),
            max_sprocket_acceleration: Some(10.0),
            ..PlanRequest::paper(400.0 * MM)
        };
        let plan = plan_wall_crossing(&vehicle, &request).unwrap();
        let rate = plan
            .checks
            .iter()
            .find(|c| c.name == "stroke_rate")
            .unwrap();
        assert!(!rate.passed && rate.value > 5.0 * MM && rate.limit == Some(5.0 * MM));
        assert!(!plan.feasible());
        let accel = plan
            .checks
            .iter()
            .find(|c| c.name == "sprocket_acceleration")
            .unwrap();
        assert!(accel.passed);
    }

    #[test]
    fn a_650_mm_wall_is_refused_naming_the_phase() {
        let vehicle = Vehicle::paper();
        let error = plan_wall_crossing(&vehicle, &PlanRequest::paper(650.0 * MM)).unwrap_err();
        assert!(
            matches!(
                error,
                PlanError::Capability(CapabilityError::NotClimbable { .. })
            ),
            "{error:?}"
        );
        assert!(
            error.to_string().contains("phase 4 (rear idler h_I2)"),
            "{error}"
        );
        let error = plan_wall_crossing(
            &vehicle,
            &PlanRequest {
                speed: -0.5,
                ..PlanRequest::paper(0.4)
            },
        )
        .unwrap_err();
        assert!(error.to_string().contains("speed"), "{error}");
    }
}

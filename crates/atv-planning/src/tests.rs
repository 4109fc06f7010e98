//! Section 4.3.4 and Table 7 for the paper vehicle.

use approx::assert_relative_eq;
use atv_vehicle::Vehicle;

use crate::capability::{CapabilityError, Governing, capability, clearances, phases};

const MM: f64 = 1e-3;

#[test]
fn the_paper_vehicle_climbs_593_mm() {
    let vehicle = Vehicle::paper();
    let reach = capability(&vehicle, 0.5 * MM).unwrap();
    assert_relative_eq!(reach.level_sprocket_height / MM, 263.04, epsilon = 0.005);
    let best: Vec<(Governing, f64, f64)> = reach
        .phases
        .iter()
        .map(|p| {
            (
                p.phase.governing,
                p.best_height / MM,
                p.best_stroke_change / MM,
            )
        })
        .collect();
    // docs/reproduction.md: h_s1 754.44 and h_I2 592.81 at full retraction; h_I1 673.43 and
    // h_Amin 668.65 at full extension.
    let expected = [
        (Governing::Sprocket { unit: 0 }, 754.44, -50.0),
        (Governing::Idler { unit: 0 }, 673.43, 50.0),
        (Governing::Hitch { joint: 0 }, 668.65, 50.0),
        (Governing::Idler { unit: 1 }, 592.81, -50.0),
    ];
    for ((phase, height, change), (want_phase, want_height, want_change)) in
        best.iter().zip(expected)
    {
        assert_eq!(*phase, want_phase);
        assert!(
            (height - want_height).abs() < 0.005,
            "{phase:?}: {height:.3} vs {want_height}"
        );
        assert!(
            (change - want_change).abs() < 1e-9,
            "{phase:?}: at {change}"
        );
    }
    assert_eq!(
        reach.limiting().phase.governing,
        Governing::Idler { unit: 1 }
    );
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
    // Table 7 attitudes as the model gives them (docs/reproduction.md): phase 1 at −19 mm.
    assert_relative_eq!(
        phases[0].attitude.units[0].pitch.to_degrees(),
        9.726,
        epsilon = 5e-4
    );
    assert_relative_eq!(
        phases[2].attitude.lowest_hitch_height() / MM,
        406.83,
        epsilon = 0.005
    );
}

/// The clearance grid is kept between calls (a capability search plans every wall height
/// it tries with the same vehicle and step): a vehicle that differs gets its own, and the
/// paper vehicle's needs are the same before it, after it and from a fresh grid.
#[test]
fn a_kept_clearance_grid_serves_only_its_vehicle() {
    let paper = Vehicle::paper();
    let stiffer: atv_vehicle::Override = "units[*].suspension.torsion_stiffness_n_m_per_rad=246"
        .parse()
        .unwrap();
    let stiffer = atv_vehicle::load(atv_vehicle::PAPER_VEHICLE_JSON, &[stiffer]).unwrap();
    let needs = |vehicle: &Vehicle| -> Vec<f64> {
        clearances(vehicle, 400.0 * MM, 0.5 * MM)
            .unwrap()
            .iter()
            .map(|p| p.stroke_change)
            .collect()
    };
    let before = needs(&paper);
    let other = needs(&stiffer);
    assert_ne!(before, other);
    assert_eq!(needs(&paper), before);
    // From another grid (another step): the same roots, to the bisection's 1e-10 m.
    let fresh: Vec<f64> = clearances(&paper, 400.0 * MM, 0.25 * MM)
        .unwrap()
        .iter()
        .map(|p| p.stroke_change)
        .collect();
    for (kept, fresh) in before.iter().zip(&fresh) {
        assert!((kept - fresh).abs() < 1e-9, "{kept} {fresh}");
    }
}

#[test]
fn a_wall_above_the_limit_names_the_phase() {
    let vehicle = Vehicle::paper();
    let error = clearances(&vehicle, 600.0 * MM, 0.5 * MM).unwrap_err();
    match &error {
        CapabilityError::NotClimbable {
            phase, best_height, ..
        } => {
            assert_eq!(phase.governing, Governing::Idler { unit: 1 });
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

#[test]
fn a_chain_crosses_in_two_n_phases() {
    let names =
        |units: usize| -> Vec<String> { phases(units).iter().map(|p| p.to_string()).collect() };
    assert_eq!(
        names(2),
        [
            "phase 1 (front sprocket h_s1)",
            "phase 2 (front idler h_I1)",
            "phase 3 (lowest hitch h_Amin)",
            "phase 4 (rear idler h_I2)"
        ]
    );
    assert_eq!(
        names(3),
        [
            "phase 1 (unit 1 sprocket h_s1)",
            "phase 2 (unit 1 idler h_I1)",
            "phase 3 (joint 1 lowest hitch h_Amin1)",
            "phase 4 (unit 2 idler h_I2)",
            "phase 5 (joint 2 lowest hitch h_Amin2)",
            "phase 6 (unit 3 idler h_I3)"
        ]
    );
    // Each phase is driven by the joint nearest its point, from ahead where it can be.
    let joints: Vec<usize> = phases(4).iter().map(|p| p.joint).collect();
    assert_eq!(joints, [0, 0, 0, 0, 1, 1, 2, 2]);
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
            .map(|s| {
                // The paper's one joint: both cylinders move together.
                assert!((s[0] - s[1]).abs() < 1e-15);
                (s[0] / MM).round()
            })
            .collect();
        // Phase 3's +26 mm already at t2: the hitch passes the wall's far edge just after
        // the front idler (Knots::HitchHeld); the key states stay Table 7's.
        assert_eq!(strokes, [0.0, -19.0, 26.0, 26.0, -26.0, 0.0]);
        let key: Vec<f64> = plan
            .phases
            .iter()
            .map(|p| (p.stroke_change / MM).round())
            .collect();
        assert_eq!(key, [-19.0, 22.0, 26.0, -26.0, 0.0]);
        let durations: Vec<f64> = plan.phases.iter().map(|p| p.end - p.start).collect();
        for (got, want) in durations.iter().zip([2.000, 3.175, 0.731, 3.170, 1.0]) {
            assert!((got - want).abs() < 5e-4, "duration {got:.4} vs {want}");
        }
        for (got, want) in plan
            .key_sprocket_speeds
            .iter()
            .zip([7.470, 7.532, 7.553, 7.553, 7.630, 7.470])
        {
            assert!((got - want).abs() < 0.002, "ω {got:.4} vs {want}");
        }
        // The paper's knots: Table 7's strokes at every phase end, Table 8's speeds.
        let paper = plan_wall_crossing(
            &vehicle,
            &PlanRequest::paper(400.0 * MM).with_knots(crate::plan::Knots::Paper),
        )
        .unwrap();
        let strokes: Vec<f64> = paper
            .key_stroke_changes
            .iter()
            .map(|s| (s[0] / MM).round())
            .collect();
        assert_eq!(strokes, [0.0, -19.0, 22.0, 26.0, -26.0, 0.0]);
        for (got, want) in paper
            .key_sprocket_speeds
            .iter()
            .zip([7.470, 7.532, 7.567, 7.553, 7.630, 7.470])
        {
            assert!((got - want).abs() < 0.002, "ω {got:.4} vs {want}");
        }
        // Attitudes as docs/reproduction.md / Table 7.
        assert_relative_eq!(
            plan.phases[0].attitude.units[0].pitch.to_degrees(),
            9.726,
            epsilon = 5e-4
        );
        assert_relative_eq!(
            plan.phases[2].governing_height.unwrap() / MM,
            406.83,
            epsilon = 0.005
        );
        assert_relative_eq!(
            plan.phases[3].attitude.units[0].pitch.to_degrees(),
            13.772,
            epsilon = 5e-4
        );
        // No overshoot: the stroke stays within the key strokes.
        for sample in &plan.trajectory {
            for &change in &sample.stroke_changes {
                assert!((-26.0 * MM - 1e-12..=26.0 * MM + 1e-12).contains(&change));
            }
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
        assert!(first.stroke_rates[0].abs() < 1e-12 && last.stroke_rates[0].abs() < 1e-12);
        let plain = plan_wall_crossing(&vehicle, &PlanRequest::paper(400.0 * MM)).unwrap();
        assert!(
            plain.trajectory[0].stroke_rates[0].abs() > 1e-3,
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
                assert_eq!(&phase.stroke_changes, key);
                // The key stroke at the phase end, or the next (joint) phase's held from it.
                let held = plan.phases[phase.number].stroke_change;
                let is = |v: f64| (key[0] - v).abs() < 1e-12;
                assert!(is(phase.stroke_change) || is(held), "{key:?}");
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

mod timing {
    use atv_vehicle::{Override, PAPER_VEHICLE_JSON, Vehicle, load};

    use crate::limits::Limit;
    use crate::plan::{Plan, PlanError, PlanRequest, Status, Timing, plan_wall_crossing};

    const MM: f64 = 1e-3;

    fn paper_with(sets: &[&str]) -> Vehicle {
        let sets: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
        load(PAPER_VEHICLE_JSON, &sets).unwrap()
    }

    fn plan(vehicle: &Vehicle, timing: Timing) -> Result<Plan, PlanError> {
        plan_wall_crossing(
            vehicle,
            &PlanRequest {
                timing,
                ..PlanRequest::paper(400.0 * MM)
            },
        )
    }

    fn check<'a>(plan: &'a Plan, name: &str) -> &'a crate::plan::Check {
        plan.checks.iter().find(|c| c.name == name).unwrap()
    }

    fn assert_rates_within(plan: &Plan, limit: f64) {
        for sample in &plan.trajectory {
            for rate in &sample.stroke_rates {
                assert!(
                    rate.abs() <= limit * (1.0 + 1e-9),
                    "{rate} at {}",
                    sample.time
                );
            }
        }
    }

    #[test]
    fn the_reference_plan_reports_the_paper_limits() {
        let plan = plan(&Vehicle::paper(), Timing::Reference).unwrap();
        assert!((plan.total_duration() - 10.076).abs() < 1e-3);
        assert!((plan.reference_duration - plan.total_duration()).abs() < 1e-12);
        let rate = check(&plan, "stroke_rate");
        assert!((rate.value / MM - 36.842).abs() < 1e-3 && rate.limit == Some(0.1));
        assert_eq!(rate.status, Status::Pass);
        let torque = check(&plan, "sprocket_torque");
        // At the reference speed and a = 0: 7–11 N·m per sprocket (Table 8's states).
        assert!(
            torque.value > 7.0 && torque.value < 12.0,
            "{}",
            torque.value
        );
        assert_eq!(torque.status, Status::Pass);
        assert!(plan.feasible() && plan.status() == Status::Pass);
        assert!(plan.phases.iter().all(|p| p.limiting.is_none()));
        // The speed is the reference speed throughout.
        assert!(
            plan.trajectory
                .iter()
                .all(|s| (s.speed - 0.5).abs() < 1e-12 && s.acceleration == 0.0)
        );
    }

    #[test]
    fn a_limit_the_vehicle_does_not_give_is_unchecked_not_passed() {
        let text = include_str!("../../../fixtures/vehicles/three-unit.json");
        let vehicle = load(text, &[]).unwrap();
        let plan = plan_wall_crossing(&vehicle, &PlanRequest::paper(300.0 * MM)).unwrap();
        for name in [
            "stroke_rate",
            "sprocket_acceleration",
            "sprocket_speed",
            "sprocket_torque",
            "motor_power",
        ] {
            let c = check(&plan, name);
            assert_eq!(c.status, Status::Unchecked, "{name}");
            assert!(!c.passed && c.limit.is_none(), "{name}");
            assert!(c.value > 0.0, "{name}: the demand is still reported");
        }
        assert!(!plan.feasible());
        // One cylinder limited, the others not: still unchecked, with that one's limit.
        let one = load(
            text,
            &["joints[0].front_cylinder.max_speed_mm_s=500"
                .parse()
                .unwrap()],
        )
        .unwrap();
        let plan = plan_wall_crossing(&one, &PlanRequest::paper(300.0 * MM)).unwrap();
        let rate = check(&plan, "stroke_rate");
        assert_eq!(rate.status, Status::Unchecked);
        assert_eq!(rate.limit, Some(0.5));
    }

    #[test]
    fn generous_limits_make_the_fastest_crossing_quicker_and_feasible() {
        let paper = Vehicle::paper();
        let fast = plan(&paper, Timing::Fastest).unwrap();
        let reference = plan(&paper, Timing::Reference).unwrap();
        // 2.64 s against 10.08 s: the sprocket speed limit (30 rad/s, about 2 m/s) holds
        // the crossing phases, the acceleration limit the recovery.
        assert!(
            (fast.total_duration() - 2.638).abs() < 0.01,
            "{}",
            fast.total_duration()
        );
        assert!(
            (fast.time_saved() - (reference.total_duration() - fast.total_duration())).abs()
                < 1e-12
        );
        assert!(fast.feasible(), "{:?}", fast.checks);
        assert_eq!(
            fast.phases[0].limiting,
            Some(Limit::SprocketSpeed { unit: 0 })
        );
        assert!(fast.phases.iter().all(|p| p.limiting.is_some()));
        // Same key states, same path.
        assert_eq!(fast.key_stroke_changes, reference.key_stroke_changes);
        for (a, b) in fast.phases.iter().zip(&reference.phases) {
            assert!((a.distance - b.distance).abs() < 1e-12);
        }
        assert_rates_within(&fast, 0.1);
        let top = fast
            .trajectory
            .iter()
            .map(|s| s.sprocket_speed)
            .fold(0.0, f64::max);
        assert!(top <= 30.0 && top > 29.0, "{top}");
    }

    #[test]
    fn a_slow_cylinder_slows_the_plan_and_every_stroke_rate_stays_within() {
        let slow = paper_with(&[
            "joints[*].front_cylinder.max_speed_mm_s=20",
            "joints[*].rear_cylinder.max_speed_mm_s=20",
        ]);
        let reference = plan(&slow, Timing::Reference).unwrap();
        let rate = check(&reference, "stroke_rate");
        assert_eq!(
            rate.status,
            Status::Fail,
            "36.8 mm/s at the reference speed"
        );
        let fast = plan(&slow, Timing::Fastest).unwrap();
        assert!(fast.feasible(), "{:?}", fast.checks);
        assert_rates_within(&fast, 0.020);
        assert!(
            fast.phases
                .iter()
                .any(|p| matches!(p.limiting, Some(Limit::StrokeSpeed { cylinder: 0, .. })))
        );
        // Quicker overall than 0.5 m/s, but slower than it where the cylinder moves.
        let slowest = fast
            .trajectory
            .iter()
            .map(|s| s.speed)
            .fold(f64::INFINITY, f64::min);
        assert!(slowest < 0.3, "{slowest}");
        let timed = plan(&slow, Timing::TotalTime(12.0)).unwrap();
        assert!(
            (timed.total_duration() - 12.0).abs() < 1e-6,
            "{}",
            timed.total_duration()
        );
        assert!(timed.feasible(), "{:?}", timed.checks);
        assert_rates_within(&timed, 0.020);
        // 5 s is impossible: the shortest is the fastest plan's time.
        match plan(&slow, Timing::TotalTime(5.0)) {
            Err(PlanError::TooShort {
                asked,
                shortest,
                limit,
            }) => {
                assert!((asked - 5.0).abs() < 1e-12);
                assert!((shortest - fast.total_duration()).abs() < 1e-9);
                assert!(
                    matches!(limit, Some(Limit::StrokeSpeed { .. })),
                    "{limit:?}"
                );
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_very_slow_cylinder_makes_even_the_fastest_plan_slower_than_the_reference() {
        let slow = paper_with(&[
            "joints[*].front_cylinder.max_speed_mm_s=5",
            "joints[*].rear_cylinder.max_speed_mm_s=5",
        ]);
        let fast = plan(&slow, Timing::Fastest).unwrap();
        assert!(fast.feasible(), "{:?}", fast.checks);
        assert!(fast.time_saved() < -10.0, "{}", fast.time_saved());
        assert_rates_within(&fast, 0.005);
    }

    #[test]
    fn a_pump_limits_extension_more_than_retraction() {
        let pumped = paper_with(&[
            "joints[*].front_cylinder.pump_flow_l_min=1.5",
            "joints[*].rear_cylinder.pump_flow_l_min=1.5",
        ]);
        let fast = plan(&pumped, Timing::Fastest).unwrap();
        assert!(fast.feasible(), "{:?}", fast.checks);
        // 1.5 L/min: 12.73 mm/s extending, 16.98 mm/s retracting.
        for sample in &fast.trajectory {
            for &rate in &sample.stroke_rates {
                let limit = if rate > 0.0 { 0.012_732 } else { 0.016_977 };
                assert!(rate.abs() <= limit * (1.0 + 1e-4), "{rate}");
            }
        }
        let limits: Vec<String> = fast
            .phases
            .iter()
            .filter_map(|p| p.limiting)
            .map(|l| l.describe())
            .collect();
        assert!(
            limits.contains(&"joints[0].front_cylinder.pump_flow_l_min (extending)".to_string()),
            "{limits:?}"
        );
    }

    #[test]
    fn a_torque_limit_is_planned_for_and_checked() {
        let weak = paper_with(&["units[*].max_sprocket_torque_n_m=13"]);
        let fast = plan(&weak, Timing::Fastest).unwrap();
        assert!(fast.feasible(), "{:?}", fast.checks);
        let torque = check(&fast, "sprocket_torque");
        assert!(
            torque.value <= 13.0 && torque.value > 11.0,
            "{}",
            torque.value
        );
        let generous = plan(&Vehicle::paper(), Timing::Fastest).unwrap();
        assert!(fast.total_duration() > generous.total_duration());
        // Below the steady demand (about 10.8 N·m) no speed will do.
        let weaker = paper_with(&["units[*].max_sprocket_torque_n_m=5"]);
        let error = plan(&weaker, Timing::Fastest).unwrap_err();
        assert!(
            error
                .to_string()
                .contains("units[0].max_sprocket_torque_n_m"),
            "{error}"
        );
    }

    #[test]
    fn without_a_speed_bound_there_is_no_fastest_crossing() {
        let text = include_str!("../../../fixtures/vehicles/three-unit.json");
        let vehicle = load(text, &[]).unwrap();
        let request = PlanRequest {
            timing: Timing::Fastest,
            ..PlanRequest::paper(300.0 * MM)
        };
        let error = plan_wall_crossing(&vehicle, &request).unwrap_err();
        assert!(matches!(error, PlanError::Unbounded { .. }), "{error:?}");
    }

    #[test]
    fn chains_of_three_and_four_units_cross_fastest() {
        let sets: Vec<Override> = [
            "joints[*].front_cylinder.max_speed_mm_s=40",
            "joints[*].rear_cylinder.max_speed_mm_s=40",
            "units[*].max_sprocket_speed_rad_s=20",
            "units[*].max_sprocket_accel_rad_s2=10",
        ]
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
        for text in [
            include_str!("../../../fixtures/vehicles/three-unit.json"),
            include_str!("../../../fixtures/vehicles/four-unit.json"),
        ] {
            let vehicle = load(text, &sets).unwrap();
            let request = PlanRequest {
                timing: Timing::Fastest,
                ..PlanRequest::paper(300.0 * MM)
            };
            let fast = plan_wall_crossing(&vehicle, &request).unwrap();
            assert_eq!(fast.phases.len(), 2 * vehicle.unit_count() + 1);
            assert!(fast.time_saved() > 0.0);
            assert_rates_within(&fast, 0.040);
            for name in ["stroke_rate", "sprocket_speed", "sprocket_acceleration"] {
                assert_eq!(check(&fast, name).status, Status::Pass, "{name}");
            }
            // Torque and power are not given: unchecked.
            assert_eq!(check(&fast, "sprocket_torque").status, Status::Unchecked);
            let total = fast.total_duration();
            let timed = plan_wall_crossing(
                &vehicle,
                &PlanRequest {
                    timing: Timing::TotalTime(total + 3.0),
                    ..request
                },
            )
            .unwrap();
            assert!((timed.total_duration() - total - 3.0).abs() < 1e-6);
        }
    }
}

#[test]
fn strokes_at_which_the_vehicle_cannot_stand_are_left_out_of_the_search() {
    // With half the paper's torsion stiffness the vehicle cannot stand on its wheels
    // beyond about -36 and +42 mm (its arms pass the vertical): the capability is the
    // best over the strokes at which it stands, found at those edges of the 0.5 mm grid.
    let soft: atv_vehicle::Override = "units[*].suspension.torsion_stiffness_n_m_per_rad=61.5"
        .parse()
        .unwrap();
    let vehicle = atv_vehicle::load(atv_vehicle::PAPER_VEHICLE_JSON, &[soft]).unwrap();
    let solver = atv_dynamics::StaticSolver::new(&vehicle);
    assert!(matches!(
        solver.solve_common(-40.0 * MM),
        Err(atv_dynamics::SolveError::CannotStand { .. })
    ));
    let reach = capability(&vehicle, 0.5 * MM).unwrap();
    let at: Vec<f64> = reach
        .phases
        .iter()
        .map(|p| (p.best_stroke_change / MM * 2.0).round() / 2.0)
        .collect();
    assert_eq!(at, [-36.0, 42.0, 42.0, -36.0]);
    for phase in &reach.phases {
        assert!(solver.solve_common(phase.best_stroke_change).is_ok());
    }
    assert_relative_eq!(reach.wall_height() / MM, 480.35, epsilon = 0.01);
    // A wall below it still gets its clearances.
    assert!(clearances(&vehicle, 0.45, 0.5 * MM).is_ok());
}

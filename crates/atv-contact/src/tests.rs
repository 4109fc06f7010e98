use approx::assert_relative_eq;
use atv_vehicle::Vehicle;

use super::*;

fn ground() -> Ground {
    *Vehicle::paper().ground()
}

#[test]
fn gauss_legendre_is_exact_for_degree_2n_minus_1() {
    for n in [1, 2, 5, 12, 24] {
        let rule = GaussLegendre::new(n);
        assert_eq!(rule.points(), n);
        let degree = 2 * n - 1;
        // ∫_{-1}^{2} x^d dx = (2^{d+1} − (−1)^{d+1}) / (d + 1)
        let exact =
            (2f64.powi(degree as i32 + 1) - (-1f64).powi(degree as i32 + 1)) / (degree + 1) as f64;
        assert_relative_eq!(
            rule.integrate(-1.0, 2.0, |x| x.powi(degree as i32)),
            exact,
            max_relative = 1e-12
        );
    }
    // Known 2-point nodes ±1/√3, weights 1.
    let two = GaussLegendre::new(2);
    assert_relative_eq!(
        two.integrate(-1.0, 1.0, |x| x * x),
        2.0 / 3.0,
        epsilon = 1e-15
    );
}

/// Six wheels 0.216 m apart with the given loads.
fn six(loads: [f64; 6]) -> Vec<(f64, f64)> {
    (0..6).map(|k| (-0.216 * k as f64, loads[k])).collect()
}

#[test]
fn both_laws_carry_the_force_and_moment_exactly() {
    let wheels = six([820.0, 540.0, 330.0, 210.0, 150.0, 160.0]);
    let force: f64 = wheels.iter().map(|w| w.1).sum();
    let middle = -0.54;
    let moment: f64 = wheels.iter().map(|&(x, q)| q * (x - middle)).sum();
    let rule = GaussLegendre::new(8);
    for model in [PressureModel::Linear, PressureModel::Quadratic] {
        let p = Pressure::from_wheels(model, 0.23, &wheels).unwrap();
        assert_relative_eq!(p.length, 1.08, epsilon = 1e-12);
        assert_relative_eq!(p.force(), force, max_relative = 1e-12);
        assert_relative_eq!(p.moment(), moment, max_relative = 1e-12);
        // And by quadrature, independently of the closed forms above.
        let h = 0.5 * p.length;
        assert_relative_eq!(
            0.23 * rule.integrate(-h, h, |x| p.at(x)),
            force,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            0.23 * rule.integrate(-h, h, |x| x * p.at(x)),
            moment,
            max_relative = 1e-12
        );
    }
}

#[test]
fn equal_loads_give_uniform_pressure() {
    let p = Pressure::from_wheels(PressureModel::Quadratic, 0.23, &six([367.875; 6])).unwrap();
    let uniform = 6.0 * 367.875 / (0.23 * 1.08);
    for (_, value) in p.samples(11) {
        assert_relative_eq!(value, uniform, max_relative = 1e-12);
    }
    assert!(!p.goes_negative());
}

#[test]
fn linear_goes_negative_under_strong_imbalance_and_is_reported() {
    let p = Pressure::from_wheels(
        PressureModel::Linear,
        0.23,
        &six([900.0, 500.0, 250.0, 100.0, 40.0, 10.0]),
    )
    .unwrap();
    let (x, minimum) = p.minimum();
    assert!(minimum < 0.0);
    assert_relative_eq!(x, -0.54, epsilon = 1e-12);
    assert!(p.goes_negative());
}

#[test]
fn quadratic_can_go_negative_too() {
    // docs/model.md, "Contact and driving": negative iff 3 M² > ΣΔq · n q_min · L² with the vertex inside: a heavy
    // front wheel over five nearly equal light ones.
    let p = Pressure::from_wheels(
        PressureModel::Quadratic,
        0.23,
        &six([2000.0, 10.0, 10.0, 10.0, 10.0, 10.0]),
    )
    .unwrap();
    let (x, minimum) = p.minimum();
    assert!(minimum < 0.0, "minimum {minimum} at {x}");
    assert!(x.abs() < 0.54);
}

#[test]
fn point_contact_and_bad_wheels_are_errors() {
    assert!(matches!(
        Pressure::from_wheels(PressureModel::Linear, 0.23, &[(0.0, 100.0)]),
        Err(ContactError::PointContact { wheels: 1 })
    ));
    assert!(matches!(
        Pressure::from_wheels(
            PressureModel::Linear,
            0.23,
            &[(0.0, 100.0), (-0.2, f64::NAN)]
        ),
        Err(ContactError::BadWheel { index: 1, .. })
    ));
}

#[test]
fn quadrature_matches_the_uniform_closed_form_for_both_slip_signs() {
    let ground = ground();
    let rule = GaussLegendre::new(24);
    let p = Pressure::from_wheels(PressureModel::Linear, 0.23, &six([367.875; 6])).unwrap();
    for slip in [0.0, 0.00838, 0.05, 0.4, -0.00838, -0.2] {
        let numeric = shear_traction(&p, slip, &ground, &rule);
        let closed = uniform_traction(p.force(), p.length, slip, &ground);
        assert_relative_eq!(numeric, closed, epsilon = 1e-9, max_relative = 1e-12);
    }
}

#[test]
fn the_traction_slope_is_the_derivative_of_the_traction_on_both_sides_of_no_slip() {
    let ground = ground();
    let rule = GaussLegendre::new(24);
    let p = Pressure::from_wheels(
        PressureModel::Quadratic,
        0.23,
        &six([300.0, 340.0, 360.0, 380.0, 400.0, 440.0]),
    )
    .unwrap();
    for slip in [0.001_f64, 0.00838, 0.05, 0.4, -0.00838, -0.2] {
        let h = 1e-6 * slip.abs();
        let central = (shear_traction(&p, slip + h, &ground, &rule)
            - shear_traction(&p, slip - h, &ground, &rule))
            / (2.0 * h);
        let slope = shear_traction_slope(&p, slip, &ground, &rule);
        assert!(slope > 0.0);
        assert_relative_eq!(slope, central, max_relative = 1e-7);
    }
    // At no slip, the steepest: μ b ∫ p (L/2 − x)/K dx.
    let at_zero = shear_traction_slope(&p, 0.0, &ground, &rule);
    assert!(at_zero > shear_traction_slope(&p, 0.05, &ground, &rule));
}

#[test]
fn level_driving_at_half_a_metre_per_second() {
    // docs/model.md, "Contact and driving": on level ground at 0.5 m/s the traction that balances the external
    // resistance needs a slip of 0.838 %, ω = 7.4700 rad/s.
    let vehicle = Vehicle::paper();
    let track = vehicle.track();
    let ground = vehicle.ground();
    let force = 450.0 * 9.81 / 2.0;
    let needed = external_resistance(force, track);
    // Bisection on the slip for uniform traction = resistance.
    let slip = atv_numeric::bisect_predicate(0.0, 0.1, atv_numeric::Stop::Halvings(200), |slip| {
        Ok::<_, std::convert::Infallible>(uniform_traction(force, 1.08, slip, ground) >= needed)
    })
    .map_or(f64::NAN, |bracket| bracket.midpoint());
    assert_relative_eq!(100.0 * slip, 0.838, epsilon = 5e-4);
    let omega = 0.5 / (track.sprocket_radius * (1.0 - slip));
    assert_relative_eq!(omega, 7.4700, epsilon = 5e-5);
}

#[test]
fn sprocket_torque_adds_internal_resistance_and_inertia() {
    let track = *Vehicle::paper().track();
    let steady = sprocket_torque(&track, 55.0, 2207.25, 6, 3.0, 0.0);
    assert_relative_eq!(
        steady,
        0.0675 * (55.0 + 2207.25 * (0.03 + 0.00015 * 3.0)),
        epsilon = 1e-12
    );
    let accelerating = sprocket_torque(&track, 55.0, 2207.25, 6, 3.0, 10.0);
    let inertia = 0.0056 * 10.0 + 6.0 * 0.011 * 0.0675 * 10.0 / 0.075;
    assert_relative_eq!(accelerating - steady, inertia, epsilon = 1e-12);
}

#[test]
fn a_lone_wheel_spreads_its_load_over_one_wheel_spacing() {
    let p =
        Pressure::from_grounded(PressureModel::Quadratic, 0.23, &[(0.4, 2000.0)], 0.216).unwrap();
    assert_relative_eq!(p.length, 0.216);
    assert_relative_eq!(p.at(0.1), 2000.0 / (0.23 * 0.216), max_relative = 1e-12);
    assert_relative_eq!(p.force(), 2000.0, max_relative = 1e-12);
    assert_relative_eq!(p.moment(), 0.0);
    assert!(!p.goes_negative());
    // Its traction is the uniform closed form over the patch.
    let ground = *Vehicle::paper().ground();
    let rule = GaussLegendre::new(24);
    assert_relative_eq!(
        shear_traction(&p, 0.05, &ground, &rule),
        uniform_traction(2000.0, 0.216, 0.05, &ground),
        max_relative = 1e-12
    );
    // No wheel on the ground: no contact at all.
    assert!(Pressure::from_grounded(PressureModel::Linear, 0.23, &[], 0.216).is_err());
    // Two or more wheels: the paper's laws, unchanged.
    let two = [(0.2, 100.0), (-0.2, 300.0)];
    assert_eq!(
        Pressure::from_grounded(PressureModel::Linear, 0.23, &two, 0.216).unwrap(),
        Pressure::from_wheels(PressureModel::Linear, 0.23, &two).unwrap()
    );
}

//! Property tests of one track side's contact: pressure laws and shear traction.
//!
//! The unit tests check the paper's six-wheel contact; these check the contract of
//! [`atv_contact::Pressure`] on *any* grounded wheels (2–8 wheels front to back, 0.05–0.4 m
//! apart, loads 0–3000 N), for both the linear and the quadratic law: integrating b·p(x)
//! over the contact gives the wheels' total force, integrating b·p(x)·x gives their moment
//! about the contact midpoint, and `minimum()` is no larger than any sampled pressure (it is
//! the true minimum). For uniform loads on evenly spaced wheels the pressure is uniform, so
//! the quadrature of the Janosi–Wong shear stress must equal the closed form
//! `uniform_traction`, for driving and braking slips alike.

use atv_contact::{GaussLegendre, Pressure, PressureModel, shear_traction, uniform_traction};
use atv_vehicle::Vehicle;
use proptest::prelude::*;

const WIDTH: f64 = 0.23;
const MODELS: [PressureModel; 2] = [PressureModel::Linear, PressureModel::Quadratic];

/// 256 cases per property (well under a second in a debug build); `PROPTEST_CASES` in
/// the environment raises it for a longer run.
fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|text| text.parse().ok())
        .unwrap_or(256);
    ProptestConfig {
        cases,
        // Failures are kept as plain #[test] regressions in this file, not in a
        // proptest-regressions file next to it.
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// `got` equals `want` within relative 1e-9 or absolute 1e-6.
fn close(got: f64, want: f64) -> bool {
    (got - want).abs() <= 1e-6_f64.max(1e-9 * want.abs())
}

/// 2–8 grounded wheels as (x m, load N), x strictly decreasing (front to back) with
/// spacings of 0.05–0.4 m, starting anywhere in [−2, 2] m (positions are re-centred).
fn wheels() -> impl Strategy<Value = Vec<(f64, f64)>> {
    (2_usize..=8)
        .prop_flat_map(|n| {
            (
                -2.0..2.0_f64,
                proptest::collection::vec(0.05..=0.4_f64, n - 1),
                proptest::collection::vec(0.0..=3000.0_f64, n),
            )
        })
        .prop_map(|(start, spacings, loads)| {
            let mut x = start;
            let mut out = vec![(x, loads[0])];
            for (spacing, &load) in spacings.iter().zip(&loads[1..]) {
                x -= spacing;
                out.push((x, load));
            }
            out
        })
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn both_laws_integrate_to_the_wheels_force_and_moment(wheels in wheels()) {
        let rule = GaussLegendre::new(8);
        let front = wheels[0].0;
        let back = wheels[wheels.len() - 1].0;
        let middle = 0.5 * (front + back);
        let force: f64 = wheels.iter().map(|&(_, q)| q).sum();
        let moment: f64 = wheels.iter().map(|&(x, q)| q * (x - middle)).sum();
        for model in MODELS {
            let p = Pressure::from_wheels(model, WIDTH, &wheels);
            prop_assert!(p.is_ok(), "{model:?} {wheels:?}: {p:?}");
            let p = p.expect("checked above");
            prop_assert!((p.length - (front - back)).abs() < 1e-12);
            let half = 0.5 * p.length;
            let integrated_force = WIDTH * rule.integrate(-half, half, |x| p.at(x));
            let integrated_moment = WIDTH * rule.integrate(-half, half, |x| p.at(x) * x);
            prop_assert!(
                close(integrated_force, force),
                "{model:?}: ∫bp = {integrated_force} vs Σq = {force} for {wheels:?}"
            );
            prop_assert!(
                close(integrated_moment, moment),
                "{model:?}: ∫bpx = {integrated_moment} vs Σqx = {moment} for {wheels:?}"
            );
            // The closed forms and the stored wheel totals agree with the quadrature too.
            prop_assert!(close(p.force(), force), "{model:?}: force() {}", p.force());
            prop_assert!(close(p.moment(), moment), "{model:?}: moment() {}", p.moment());
            prop_assert!(close(p.wheel_force, force));
            prop_assert!(close(p.wheel_moment, moment));
        }
    }

    #[test]
    fn the_minimum_is_at_most_every_sampled_pressure(wheels in wheels()) {
        for model in MODELS {
            let p = Pressure::from_wheels(model, WIDTH, &wheels).expect("valid wheels");
            let half = 0.5 * p.length;
            let [c0, c1, c2] = p.coefficients;
            // Round-off allowance: a sample at the rounded end x = L/2 − L may lie a few
            // ulps outside the contact.
            let slack = 1e-12 * (c0.abs() + c1.abs() * half + c2.abs() * half * half);
            let (at, minimum) = p.minimum();
            prop_assert!(at.abs() <= half * (1.0 + 1e-12), "{model:?}: minimum at {at} outside ±{half}");
            prop_assert!((minimum - p.at(at)).abs() <= slack, "{model:?}: minimum {minimum} is not p({at})");
            let samples = p.samples(101);
            prop_assert_eq!(samples.len(), 101);
            prop_assert!((samples[0].0 - half).abs() <= 1e-12 && (samples[100].0 + half).abs() <= 1e-12);
            for (x, value) in samples {
                prop_assert!(
                    minimum <= value + slack,
                    "{model:?}: minimum {minimum} at {at} above p({x}) = {value} for {wheels:?}"
                );
            }
            prop_assert_eq!(p.goes_negative(), minimum < 0.0);
        }
    }

    #[test]
    fn uniform_loads_give_the_closed_form_traction(
        n in 2_usize..=8,
        spacing in 0.05..=0.4_f64,
        load in 1.0..=3000.0_f64,
        slip in -1.0..=0.9_f64,
    ) {
        let ground = *Vehicle::paper().ground();
        // The drive solver's rule (24 nodes) is accurate to the tolerance even for the
        // steepest shear curve here (2.8 m of contact at slip −1: |i| L / K ≈ 23).
        let rule = GaussLegendre::new(24);
        let wheels: Vec<(f64, f64)> = (0..n).map(|i| (-spacing * i as f64, load)).collect();
        let force = load * n as f64;
        let length = spacing * (n - 1) as f64;
        for model in MODELS {
            let p = Pressure::from_wheels(model, WIDTH, &wheels).expect("valid wheels");
            // Uniform: both laws reduce to p = F / (b L).
            for (x, value) in p.samples(11) {
                prop_assert!(
                    close(value, force / (WIDTH * length)),
                    "{model:?}: p({x}) = {value} is not uniform"
                );
            }
            let numeric = shear_traction(&p, slip, &ground, &rule);
            let closed = uniform_traction(force, length, slip, &ground);
            prop_assert!(
                close(numeric, closed),
                "{model:?} slip {slip}: quadrature {numeric} vs closed form {closed}"
            );
            // Traction follows the slip's sign and never exceeds μ F.
            prop_assert!(numeric * slip >= 0.0);
            prop_assert!(numeric.abs() <= ground.friction_coefficient * force * (1.0 + 1e-12));
        }
    }
}

#[test]
fn the_wheel_strategy_makes_what_it_says() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;

    let mut runner = TestRunner::deterministic();
    for _ in 0..200 {
        let wheels = wheels().new_tree(&mut runner).unwrap().current();
        assert!((2..=8).contains(&wheels.len()));
        for pair in wheels.windows(2) {
            let spacing = pair[0].0 - pair[1].0;
            assert!((0.05 - 1e-12..=0.4 + 1e-12).contains(&spacing), "{spacing}");
        }
        assert!(wheels.iter().all(|&(_, q)| (0.0..=3000.0).contains(&q)));
    }
}

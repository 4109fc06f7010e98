//! Property tests of the PCHIP interpolant that shapes planned stroke trajectories.
//!
//! The planner relies on PCHIP never overshooting: a stroke planned through key strokes
//! must stay inside them, or a cylinder would be driven past a key state (or its end).
//! The unit tests check hand-picked knots; these check, for random strictly increasing
//! knots (2–10, gaps from 1 mm to 10 m so neighbouring intervals differ by up to 10⁴) and
//! both end-slope rules, that monotone data (increasing or decreasing, flat steps
//! included) give a monotone curve within [min y, max y] through every knot, and that for
//! arbitrary data every interval stays between its own two knot values.

use atv_planning::pchip::{EndSlopes, Pchip};
use proptest::prelude::*;

const SLACK: f64 = 1e-9;
const ENDS: [EndSlopes; 2] = [EndSlopes::Pchip, EndSlopes::Zero];
/// Samples per interval (plus the knots themselves).
const PER_INTERVAL: usize = 200;

/// 256 cases per property (about a second in a debug build); `PROPTEST_CASES` in the
/// environment raises it for a longer run.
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

/// 2–10 strictly increasing knots from a start in [−10, 10] with gaps 10⁻³ to 10.
fn knots() -> impl Strategy<Value = Vec<f64>> {
    (
        -10.0..10.0_f64,
        proptest::collection::vec(-3.0..=1.0_f64, 1..=9),
    )
        .prop_map(|(start, exponents)| {
            let mut x = start;
            let mut xs = vec![x];
            for exponent in exponents {
                x += 10_f64.powf(exponent);
                xs.push(x);
            }
            xs
        })
}

/// A non-negative step, exactly zero a quarter of the time (flat stretches).
fn step() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 3 => 0.0..=50.0_f64]
}

/// Knots with non-decreasing values.
fn increasing() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    knots().prop_flat_map(|xs| {
        let n = xs.len();
        (
            Just(xs),
            -100.0..100.0_f64,
            proptest::collection::vec(step(), n - 1),
        )
            .prop_map(|(xs, start, steps)| {
                let mut y = start;
                let mut ys = vec![y];
                for s in steps {
                    y += s;
                    ys.push(y);
                }
                (xs, ys)
            })
    })
}

/// Knots with arbitrary values.
fn arbitrary() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    knots().prop_flat_map(|xs| {
        let n = xs.len();
        (Just(xs), proptest::collection::vec(-100.0..=100.0_f64, n))
    })
}

/// (x, value) on a fine grid: every knot and `PER_INTERVAL` points inside each interval,
/// in increasing x.
fn fine_samples(p: &Pchip, xs: &[f64]) -> Vec<(usize, f64, f64)> {
    let mut out = Vec::new();
    for (k, pair) in xs.windows(2).enumerate() {
        for i in 0..PER_INTERVAL {
            let x = pair[0] + (pair[1] - pair[0]) * i as f64 / PER_INTERVAL as f64;
            out.push((k, x, p.value(x)));
        }
    }
    let last = xs.len() - 1;
    out.push((last - 1, xs[last], p.value(xs[last])));
    out
}

/// Checks monotone data: monotone samples in the data's direction, inside the data's
/// range, through every knot.
fn check_monotone(xs: &[f64], ys: &[f64], direction: f64) -> Result<(), TestCaseError> {
    let low = ys.iter().copied().fold(f64::INFINITY, f64::min);
    let high = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    for ends in ENDS {
        let p = Pchip::new(xs, ys, ends);
        prop_assert!(p.is_ok(), "{ends:?} {xs:?} {ys:?}: {p:?}");
        let p = p.expect("checked above");
        for (x, y) in xs.iter().zip(ys) {
            prop_assert!(
                (p.value(*x) - y).abs() <= SLACK,
                "{ends:?}: p({x}) = {} misses the knot value {y}",
                p.value(*x)
            );
        }
        let samples = fine_samples(&p, xs);
        for pair in samples.windows(2) {
            let (_, x0, v0) = pair[0];
            let (_, x1, v1) = pair[1];
            prop_assert!(
                direction * (v1 - v0) >= -SLACK,
                "{ends:?}: not monotone between p({x0}) = {v0} and p({x1}) = {v1} for {xs:?} {ys:?}"
            );
        }
        for &(_, x, v) in &samples {
            prop_assert!(
                v >= low - SLACK && v <= high + SLACK,
                "{ends:?}: p({x}) = {v} outside [{low}, {high}] for {xs:?} {ys:?}"
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn increasing_data_give_an_increasing_curve_inside_the_data((xs, ys) in increasing()) {
        check_monotone(&xs, &ys, 1.0)?;
    }

    #[test]
    fn decreasing_data_give_a_decreasing_curve_inside_the_data((xs, ys) in increasing()) {
        let ys: Vec<f64> = ys.iter().map(|y| -y).collect();
        check_monotone(&xs, &ys, -1.0)?;
    }

    #[test]
    fn every_interval_stays_between_its_knot_values((xs, ys) in arbitrary()) {
        for ends in ENDS {
            let p = Pchip::new(&xs, &ys, ends);
            prop_assert!(p.is_ok(), "{ends:?} {xs:?} {ys:?}: {p:?}");
            let p = p.expect("checked above");
            for (x, y) in xs.iter().zip(&ys) {
                prop_assert!((p.value(*x) - y).abs() <= SLACK, "{ends:?}: misses knot ({x}, {y})");
            }
            for (k, x, v) in fine_samples(&p, &xs) {
                let (low, high) = (ys[k].min(ys[k + 1]), ys[k].max(ys[k + 1]));
                prop_assert!(
                    v >= low - SLACK && v <= high + SLACK,
                    "{ends:?}: p({x}) = {v} outside interval {k}'s [{low}, {high}] for {xs:?} {ys:?}"
                );
            }
        }
    }
}

#[test]
fn the_knot_strategy_makes_strictly_increasing_knots() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;

    let mut runner = TestRunner::deterministic();
    for _ in 0..200 {
        let (xs, ys) = increasing().new_tree(&mut runner).unwrap().current();
        assert!((2..=10).contains(&xs.len()));
        assert_eq!(xs.len(), ys.len());
        assert!(xs.windows(2).all(|w| w[1] - w[0] >= 1e-3 * (1.0 - 1e-9)));
        assert!(ys.windows(2).all(|w| w[1] >= w[0]));
    }
}

//! Known answers for every tool, and the loops it replaces written out by hand: each
//! replacement must give the same bits as the copy it stands for.

// Exact float comparisons are the point here: bits, not tolerances.
#![allow(clippy::float_cmp)]

use std::convert::Infallible;

use approx::assert_relative_eq;
use proptest::prelude::*;

use crate::bisect::MAX_BISECTIONS;
use crate::golden::GOLDEN;
use crate::grid::{STEP_SLACK, by_step_with_slack};
use crate::linear::scratch_fits;
use crate::*;

// ---------------------------------------------------------------------------------------
// linear

/// A well-conditioned n×n test matrix (diagonally dominant, not symmetric).
fn test_matrix<const M: usize>() -> [[f64; M]; M] {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            if i == j {
                4.0 + i as f64
            } else {
                ((3 * i + 7 * j) % 5) as f64 * 0.3 - 0.6
            }
        })
    })
}

#[test]
fn a_dense_solve_gives_the_known_answer() {
    let x = solve_dense(&[2.0, 1.0, 1.0, 3.0], &[3.0, 5.0]).unwrap();
    assert_relative_eq!(x[0], 0.8, epsilon = 1e-14);
    assert_relative_eq!(x[1], 1.4, epsilon = 1e-14);
    assert_eq!(solve_dense(&[], &[]).unwrap(), Vec::<f64>::new());
}

#[test]
fn the_stack_solve_matches_the_heap_solve_up_to_max_dim() {
    let dominant = test_matrix::<MAX_DIM>();
    // Rows shifted and scaled, so that partial pivoting has to swap them.
    let shuffled: [[f64; MAX_DIM]; MAX_DIM] = std::array::from_fn(|i| {
        std::array::from_fn(|j| dominant[(i + 5) % MAX_DIM][j] * (1.0 + 0.37 * i as f64))
    });
    let rhs: [f64; MAX_DIM] = std::array::from_fn(|i| 1.0 - 0.25 * i as f64);
    for matrix in [dominant, shuffled] {
        for n in 0..=MAX_DIM {
            assert!(
                scratch_fits(n),
                "faer asks for more stack scratch at n = {n}"
            );
            let Ok(small) = solve_small(&matrix, &rhs, n) else {
                // A leading block of the shuffled matrix may be singular: both refuse.
                let flat: Vec<f64> = (0..n * n).map(|k| matrix[k / n][k % n]).collect();
                assert!(solve_dense(&flat, &rhs[..n]).is_err());
                continue;
            };
            let flat: Vec<f64> = (0..n * n).map(|k| matrix[k / n][k % n]).collect();
            let dense = solve_dense(&flat, &rhs[..n]).unwrap();
            for i in 0..n {
                // The same faer LU either way: the same bits (so moving a solver from
                // the heap solve to the stack one changes nothing).
                assert_eq!(small[i].to_bits(), dense[i].to_bits(), "n {n}, {i}");
                let row: f64 = (0..n).map(|j| matrix[i][j] * small[j]).sum();
                assert_relative_eq!(row, rhs[i], epsilon = 1e-11, max_relative = 1e-11);
            }
            assert!(small[n..].iter().all(|v| *v == 0.0));
        }
    }
}

#[test]
fn singular_and_misshapen_systems_are_refused() {
    let singular = [
        [1.0, 2.0, 0.0, 0.0],
        [2.0, 4.0, 0.0, 0.0],
        [0.0; 4],
        [0.0; 4],
    ];
    assert!(matches!(
        solve_small(&singular, &[1.0, 1.0, 0.0, 0.0], 2),
        Err(LinearError::Singular { .. })
    ));
    assert!(matches!(
        solve_dense(&[1.0, 2.0, 2.0, 4.0], &[1.0, 1.0]),
        Err(LinearError::Singular { .. })
    ));
    assert_eq!(
        solve_small(&[[1.0]], &[1.0], 2),
        Err(LinearError::TooLarge { n: 2, capacity: 1 })
    );
    assert_eq!(
        solve_dense(&[1.0, 2.0, 3.0], &[1.0, 1.0]),
        Err(LinearError::Shape { entries: 3, n: 2 })
    );
}

// ---------------------------------------------------------------------------------------
// newton

fn evaluation<const M: usize>(residual: [f64; M]) -> Evaluation<M, ()> {
    Evaluation {
        residual,
        extra: (),
    }
}

/// x² + y² = 4, x = y.
fn circle(x: &[f64; 2]) -> [f64; 2] {
    [x[0] * x[0] + x[1] * x[1] - 4.0, x[0] - x[1]]
}

fn circle_jacobian(x: &[f64; 2]) -> [[f64; 2]; 2] {
    [[2.0 * x[0], 2.0 * x[1]], [1.0, -1.0]]
}

/// x + y + z = 6, xyz = 6, x² + y² + z² = 14: roots at the permutations of (1, 2, 3).
fn cubic(x: &[f64; 3]) -> [f64; 3] {
    [
        x[0] + x[1] + x[2] - 6.0,
        x[0] * x[1] * x[2] - 6.0,
        x[0] * x[0] + x[1] * x[1] + x[2] * x[2] - 14.0,
    ]
}

fn cubic_jacobian(x: &[f64; 3]) -> [[f64; 3]; 3] {
    [
        [1.0, 1.0, 1.0],
        [x[1] * x[2], x[0] * x[2], x[0] * x[1]],
        [2.0 * x[0], 2.0 * x[1], 2.0 * x[2]],
    ]
}

#[test]
fn newton_converges_quadratically_on_a_circle() {
    let options = NewtonOptions::new(2, [1.0, 1.0]);
    let mut norms = Vec::new();
    let outcome = damped_newton(
        [1.0, 2.0],
        &options,
        |x| Some(evaluation(circle(x))),
        |x, _| Some(circle_jacobian(x)),
        |_, e, _| {
            norms.push(e.residual[0].abs().max(e.residual[1].abs()));
            false
        },
    )
    .unwrap();
    assert_eq!(outcome.termination, Termination::Converged);
    assert!(outcome.accepted());
    assert_eq!(outcome.iterations, 5);
    assert_eq!(norms.len(), outcome.iterations);
    assert!(outcome.norm <= 1e-12);
    assert_relative_eq!(outcome.x[0], 2f64.sqrt(), epsilon = 1e-14);
    assert_relative_eq!(outcome.x[1], 2f64.sqrt(), epsilon = 1e-14);
    // Quadratic: each error at most a constant times the square of the one before,
    // once the iterates are close.
    for pair in norms.windows(2).skip(1) {
        assert!(pair[1] <= 2.0 * pair[0] * pair[0], "{norms:?}");
    }
}

#[test]
fn newton_solves_a_three_unknown_system_in_a_larger_array() {
    // M = 4 with dim = 3: the fourth entry is carried through untouched.
    let options = NewtonOptions::new(3, [1.0; 4]);
    let lift = |x: &[f64; 4]| [x[0], x[1], x[2]];
    let outcome = damped_newton(
        [1.2, 1.8, 3.1, 42.0],
        &options,
        |x| {
            let r = cubic(&lift(x));
            Some(evaluation([r[0], r[1], r[2], f64::NAN]))
        },
        |x, _| {
            let j = cubic_jacobian(&lift(x));
            let mut out = [[0.0; 4]; 4];
            for i in 0..3 {
                out[i][..3].copy_from_slice(&j[i]);
            }
            Some(out)
        },
        |_, _, _| false,
    )
    .unwrap();
    assert_eq!(outcome.termination, Termination::Converged);
    assert_eq!(outcome.iterations, 5);
    assert_relative_eq!(outcome.x[0], 1.0, epsilon = 1e-12);
    assert_relative_eq!(outcome.x[1], 2.0, epsilon = 1e-12);
    assert_relative_eq!(outcome.x[2], 3.0, epsilon = 1e-12);
    assert_eq!(outcome.x[3], 42.0);
}

#[test]
fn a_system_without_a_root_stalls_and_is_not_accepted() {
    // r = x² + 1: the merit has a minimum (φ = ½ at x = 0) that is not a root.
    let mut options = NewtonOptions::new(1, [1.0]);
    options.max_iterations = 200;
    let outcome = damped_newton(
        [0.5],
        &options,
        |x| Some(evaluation([x[0] * x[0] + 1.0])),
        |x, _| Some([[2.0 * x[0]]]),
        |_, _, _| false,
    )
    .unwrap();
    assert!(
        matches!(outcome.termination, Termination::Stalled),
        "{outcome:?}"
    );
    assert!(!outcome.accepted());
    assert!(outcome.iterations < options.max_iterations);
    assert!(outcome.norm >= 1.0);
}

#[test]
fn an_inconsistent_linear_system_is_singular() {
    let options = NewtonOptions::new(2, [1.0, 1.0]);
    let outcome = damped_newton(
        [0.0, 0.0],
        &options,
        |x| {
            Some(evaluation([
                x[0] + x[1] - 1.0,
                2.0 * x[0] + 2.0 * x[1] - 3.0,
            ]))
        },
        |_, _| Some([[1.0, 1.0], [2.0, 2.0]]),
        |_, _, _| false,
    )
    .unwrap();
    assert!(matches!(outcome.termination, Termination::Singular { .. }));
    assert_eq!(outcome.iterations, 0);
    assert!(!outcome.accepted());
}

#[test]
fn forward_and_central_differences_agree_with_the_analytic_jacobian() {
    let x = [0.7, -0.4, 1.3];
    let exact = cubic_jacobian(&x);
    let steps = [1e-7; 3];
    let forward =
        forward_difference_jacobian(&x, &cubic(&x), 3, &steps, |p| Some(cubic(p))).unwrap();
    let central = central_difference_jacobian(&x, 3, &steps, |p| Some(cubic(p))).unwrap();
    for i in 0..3 {
        for j in 0..3 {
            assert_relative_eq!(forward[i][j], exact[i][j], epsilon = 1e-5);
            assert_relative_eq!(central[i][j], exact[i][j], epsilon = 1e-7);
        }
    }
    // More unknowns than the array holds: no Jacobian.
    assert!(forward_difference_jacobian(&x, &cubic(&x), 4, &steps, |p| Some(cubic(p))).is_none());
}

#[test]
fn broydens_update_maps_the_last_step_exactly() {
    // r(x) = A x: every update makes J Δx = A Δx for its step exactly.
    let a = [[2.0, 1.0, 0.0], [0.5, 3.0, -1.0], [0.0, 1.0, 4.0]];
    let apply = |m: &[[f64; 3]; 3], v: &[f64; 3]| -> [f64; 3] {
        std::array::from_fn(|i| (0..3).map(|j| m[i][j] * v[j]).sum())
    };
    let mut jacobian = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let steps = [[1.0, 0.0, 0.0], [0.3, 1.0, 0.0], [0.1, -0.2, 1.0]];
    for step in &steps {
        let change = apply(&a, step);
        broyden_update(&mut jacobian, 3, step, &change, &[1.0, 2.0, 0.5]);
        let mapped = apply(&jacobian, step);
        for i in 0..3 {
            assert_relative_eq!(mapped[i], change[i], epsilon = 1e-12);
        }
    }
    // A zero step changes nothing.
    let before = jacobian;
    broyden_update(&mut jacobian, 3, &[0.0; 3], &[1.0; 3], &[1.0; 3]);
    assert_eq!(before, jacobian);
}

#[test]
fn equations_that_cannot_be_evaluated_past_the_start_diverge() {
    let options = NewtonOptions::new(2, [1.0, 1.0]);
    let mut calls = 0;
    let outcome = damped_newton(
        [1.0, 2.0],
        &options,
        |x| {
            calls += 1;
            (calls == 1).then(|| evaluation(circle(x)))
        },
        |x, _| Some(circle_jacobian(x)),
        |_, _, _| false,
    )
    .unwrap();
    assert_eq!(outcome.termination, Termination::Diverged);
    assert_eq!(outcome.iterations, 0);
    assert_eq!(outcome.x, [1.0, 2.0]);
    assert_eq!(calls, 1 + 1 + options.max_backtracks);

    let missing_jacobian = damped_newton(
        [1.0, 2.0],
        &options,
        |x| Some(evaluation(circle(x))),
        |_, _| None,
        |_, _, _| false,
    )
    .unwrap();
    assert_eq!(missing_jacobian.termination, Termination::Diverged);

    let bad_start = damped_newton(
        [1.0, 2.0],
        &options,
        |_| None::<Evaluation<2, ()>>,
        |x, _| Some(circle_jacobian(x)),
        |_, _, _| false,
    );
    assert_eq!(bad_start, Err(NewtonError::BadStart));
}

#[test]
fn the_interrupt_sees_the_payload_and_ends_the_run() {
    let options = NewtonOptions::new(2, [1.0, 1.0]);
    let outcome = damped_newton(
        [1.0, 2.0],
        &options,
        // The payload: how far x is from the diagonal.
        |x| {
            Some(Evaluation {
                residual: circle(x),
                extra: (x[0] - x[1]).abs(),
            })
        },
        |x, _| Some(circle_jacobian(x)),
        |_, e, iterations| iterations > 0 && e.extra < 0.5,
    )
    .unwrap();
    assert_eq!(outcome.termination, Termination::Interrupted);
    assert_eq!(outcome.iterations, 1);
    assert!(outcome.evaluation.extra < 0.5);
    assert!(!outcome.accepted());
}

#[test]
fn the_step_limit_is_honoured_and_iterations_are_counted() {
    // r = x − 10 from 0 with steps of at most 1: ten steps of exactly 1.
    let mut options = NewtonOptions::new(1, [1.0]);
    options.max_step = [1.0];
    let mut path = vec![0.0];
    let outcome = damped_newton(
        [0.0],
        &options,
        |x| Some(evaluation([x[0] - 10.0])),
        |_, _| Some([[1.0]]),
        |x, _, _| {
            path.push(x[0]);
            false
        },
    )
    .unwrap();
    assert_eq!(outcome.termination, Termination::Converged);
    assert_eq!(outcome.iterations, 10);
    assert_eq!(outcome.x, [10.0]);
    assert!(path.windows(2).all(|p| (p[1] - p[0]).abs() <= 1.0));

    options.max_iterations = 3;
    let capped = damped_newton(
        [0.0],
        &options,
        |x| Some(evaluation([x[0] - 10.0])),
        |_, _| Some([[1.0]]),
        |_, _, _| false,
    )
    .unwrap();
    assert_eq!(capped.termination, Termination::MaxIterations);
    assert_eq!(capped.iterations, 3);
    assert_eq!(capped.x, [3.0]);
}

#[test]
fn a_stall_below_the_acceptable_norm_is_accepted() {
    // A residual floor of 1e-13 (like round-off in long sums): Newton cannot get below
    // it, so it stalls, but under an acceptable 1e-12.
    let mut options = NewtonOptions::new(1, [1.0]);
    options.tolerance = 1e-14;
    options.acceptable = 1e-12;
    let outcome = damped_newton(
        [2.0],
        &options,
        |x| Some(evaluation([(x[0] - 1.0).abs().max(1e-13)])),
        |x, _| Some([[if x[0] > 1.0 { 1.0 } else { -1.0 }]]),
        |_, _, _| false,
    )
    .unwrap();
    assert_ne!(outcome.termination, Termination::Converged);
    assert!(outcome.accepted(), "{outcome:?}");
}

#[test]
fn inconsistent_options_are_refused() {
    let run = |options: &NewtonOptions<2>| {
        damped_newton(
            [1.0, 2.0],
            options,
            |x| Some(evaluation(circle(x))),
            |x, _| Some(circle_jacobian(x)),
            |_, _, _| false,
        )
        .map(|o| o.termination)
    };
    let good = NewtonOptions::new(2, [1.0, 1.0]);
    for bad in [
        NewtonOptions { dim: 3, ..good },
        NewtonOptions { dim: 0, ..good },
        NewtonOptions {
            scales: [1.0, 0.0],
            ..good
        },
        NewtonOptions {
            acceptable: 1e-13,
            ..good
        },
        NewtonOptions {
            max_step: [1.0, f64::NAN],
            ..good
        },
        NewtonOptions {
            armijo: 0.5,
            ..good
        },
    ] {
        assert!(matches!(run(&bad), Err(NewtonError::InvalidOptions { .. })));
    }
    assert_eq!(run(&good), Ok(Termination::Converged));
}

#[test]
fn finite_differences_match_the_analytic_jacobians() {
    let x = [1.3, 0.7, 2.2];
    let steps = [1e-6; 3];
    let numeric = central_difference_jacobian(&x, 3, &steps, |p| Some(cubic(p))).unwrap();
    let analytic = cubic_jacobian(&x);
    for i in 0..3 {
        for j in 0..3 {
            assert_relative_eq!(numeric[i][j], analytic[i][j], epsilon = 1e-8);
        }
    }
    assert!(jacobian_mismatch(&analytic, &x, 3, &steps, |p| Some(cubic(p))) < 1e-8);
    // A wrong entry shows.
    let mut wrong = analytic;
    wrong[1][2] *= 1.01;
    assert!(jacobian_mismatch(&wrong, &x, 3, &steps, |p| Some(cubic(p))) > 1e-3);
    assert_eq!(
        jacobian_mismatch(&analytic, &x, 3, &steps, |_| None),
        f64::INFINITY
    );
    assert!(central_difference_jacobian(&x, 4, &steps, |p| Some(cubic(p))).is_none());

    // The drive solver's formula, bit for bit.
    let h = [1e-7, 1e-8, 1e-9];
    let fd = central_difference_jacobian(&x, 3, &h, |p| Some(cubic(p))).unwrap();
    for j in 0..3 {
        let (mut plus, mut minus) = (x, x);
        plus[j] += h[j];
        minus[j] -= h[j];
        let (rp, rm) = (cubic(&plus), cubic(&minus));
        for i in 0..3 {
            assert_eq!(
                fd[i][j].to_bits(),
                ((rp[i] - rm[i]) / (2.0 * h[j])).to_bits()
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// bisect

fn ok<T>(value: T) -> Result<T, Infallible> {
    Ok(value)
}

#[test]
fn bisection_finds_a_known_root() {
    let cube_root = 2f64.cbrt();
    let found = bisect_sign_change(0.0, 2.0, -2.0, Stop::Width(1e-14), false, |x| {
        ok(x * x * x - 2.0)
    })
    .unwrap();
    assert_eq!(found.stopped, Stopped::Width);
    assert!(found.width() <= 1e-14);
    assert!(found.a <= cube_root && cube_root <= found.b);
    assert_relative_eq!(found.midpoint(), cube_root, epsilon = 1e-14);

    let predicate = bisect_predicate(0.0, 2.0, Stop::Width(1e-12), |x| ok(x * x >= 2.0)).unwrap();
    assert!(predicate.b * predicate.b >= 2.0 && predicate.a * predicate.a < 2.0);
    assert_relative_eq!(predicate.b, 2f64.sqrt(), epsilon = 1e-12);
    assert_eq!(predicate.iterations, 41);
}

#[test]
fn bisection_stops_on_an_exact_zero_and_at_float_resolution() {
    let root = bisect_sign_change(0.0, 2.0, -1.0, Stop::Width(0.0), true, |x| ok(x - 1.0)).unwrap();
    assert_eq!((root.a, root.b, root.iterations), (1.0, 1.0, 1));
    assert_eq!(root.stopped, Stopped::Root);

    // Without the zero rule, and with no width, it runs to adjacent floats and stops.
    let fine =
        bisect_sign_change(0.0, 2.0, -1.0, Stop::Width(0.0), false, |x| ok(x - 1.0)).unwrap();
    assert_eq!(fine.stopped, Stopped::Resolution);
    assert_eq!(fine.a.next_up(), fine.b);

    // A width below the float spacing would spin for ever in a width-only loop.
    let near_fifty = bisect_predicate(40.0, 60.0, Stop::Width(1e-15), |x| ok(x >= 50.1)).unwrap();
    assert_eq!(near_fifty.stopped, Stopped::Resolution);
    assert_eq!(near_fifty.a.next_up(), near_fifty.b);

    // Infinite ends end at once.
    let wild = bisect_predicate(f64::NEG_INFINITY, f64::INFINITY, Stop::Width(1e-3), |x| {
        ok(x > 0.0)
    })
    .unwrap();
    assert!(wild.iterations <= MAX_BISECTIONS);
}

#[test]
fn bisection_halves_a_given_number_of_times_or_to_a_relative_width() {
    let counted = bisect_predicate(-2.0, 2.0, Stop::Halvings(40), |x| ok(x > 0.3)).unwrap();
    assert_eq!(counted.iterations, 40);
    assert_relative_eq!(counted.width(), 4.0 / 2f64.powi(40));
    assert_eq!(counted.stopped, Stopped::Halvings);
    let relative = bisect_predicate(
        999.0,
        1001.0,
        Stop::RelativeWidth(1e-12),
        |x| ok(x > 1000.3),
    )
    .unwrap();
    assert!(relative.width() <= 1e-12 * (1.0 + relative.midpoint().abs()));
    assert!(relative.width() > 0.5e-12 * (1.0 + relative.midpoint().abs()));
}

#[test]
fn a_failing_closure_returns_the_bracket_reached() {
    let error = bisect_predicate(0.0, 4.0, Stop::Width(1e-9), |x| {
        if x == 2.0 { Err("at 2") } else { Ok(x > 3.3) }
    })
    .unwrap_err();
    assert_eq!(error.error, "at 2");
    assert_eq!((error.a, error.b, error.at), (0.0, 4.0, 2.0));
    // Midpoints 2 (false), 3 (false), 3.5 (true), then 3.25 fails.
    let later = bisect_predicate(0.0, 4.0, Stop::Width(1e-9), |x| {
        if x == 3.25 {
            Err("at 3.25")
        } else {
            Ok(x > 3.3)
        }
    })
    .unwrap_err();
    assert_eq!((later.a, later.b, later.at), (3.0, 3.5, 3.25));
}

#[test]
fn safeguarded_newton_finds_a_root_of_a_falling_function() {
    // g(z) = 2 − z³ on [0, 3], from z = 0 (slope 0 there: the first step bisects).
    let g = |z: f64| ok((2.0 - z * z * z, -3.0 * z * z));
    let options = SafeguardedOptions {
        value_tolerance: 1e-14,
        width: 1e-15,
        max_iterations: 100,
    };
    let start = Sample {
        x: 0.0,
        value: 2.0,
        slope: 0.0,
    };
    let found = safeguarded_newton_1d(0.0, 3.0, start, &options, g).unwrap();
    assert_eq!(found.stopped, Stopped::Root);
    assert_relative_eq!(found.last.x, 2f64.cbrt(), epsilon = 1e-14);
    assert!(found.iterations < 12);
    let capped = safeguarded_newton_1d(
        0.0,
        3.0,
        start,
        &SafeguardedOptions {
            max_iterations: 2,
            ..options
        },
        g,
    )
    .unwrap();
    assert_eq!((capped.stopped, capped.iterations), (Stopped::Halvings, 2));
}

// The copies in the workspace, by hand, against their replacements (synthetic functions
// with kinks and jumps, so that every branch is taken).

fn lumpy(x: f64) -> f64 {
    (x - 0.123_456_789).tanh() + if x > 0.5 { 0.2 } else { 0.0 } - 0.01
}

#[test]
fn the_balancing_slip_loop_is_reproduced() {
    let original = |g: &dyn Fn(f64) -> f64, mut low: f64, mut high: f64| {
        let mut g_a = g(low);
        for _ in 0..200 {
            let mid = 0.5 * (low + high);
            let value = g(mid);
            if value == 0.0 || high - low < 1e-15 {
                return mid;
            }
            if (value < 0.0) == (g_a < 0.0) {
                low = mid;
                g_a = value;
            } else {
                high = mid;
            }
        }
        0.5 * (low + high)
    };
    // A root near −40 (float spacing 7e-15 > 1e-15: the old loop ran out its 200
    // rounds, the new one stops at resolution, at the same bracket), a root by a jump,
    // and exact zeros at a midpoint.
    let functions: [&dyn Fn(f64) -> f64; 4] =
        [&lumpy, &|x| x + 40.3 + 1e-16, &jumpy, &|x| x - 0.25];
    for g in functions {
        for (low, high) in [(-50.0, 0.999_999), (-1.0, 0.9), (-50.0, -0.5), (-0.5, 1.0)] {
            let new = bisect_sign_change(
                low,
                high,
                g(low),
                Stop::Width(1e-15_f64.next_down()),
                true,
                |x| ok(g(x)),
            )
            .unwrap()
            .midpoint();
            assert_eq!(
                new.to_bits(),
                original(g, low, high).to_bits(),
                "{low} {high}"
            );
        }
    }
    let far = bisect_sign_change(-50.0, 1.0, -9.7, Stop::Width(1e-15), true, |x| {
        ok(x + 40.3 + 1e-16)
    });
    assert_eq!(far.unwrap().stopped, Stopped::Resolution);
    let exact =
        bisect_sign_change(-1.0, 3.0, -1.0, Stop::Width(1e-15), true, |x| ok(x - 1.0)).unwrap();
    assert_eq!((exact.midpoint(), exact.stopped), (1.0, Stopped::Root));
}

/// A sign change by a jump at 0.3.
fn jumpy(x: f64) -> f64 {
    if x > 0.3 {
        0.5 + 0.01 * x
    } else {
        -0.5 + 0.01 * x
    }
}

#[test]
fn the_bracketed_link_angle_loop_is_reproduced() {
    let original = |m: &dyn Fn(f64) -> f64, mut low: f64, mut high: f64| {
        let mut m_low = m(low);
        for _ in 0..200 {
            let mid = 0.5 * (low + high);
            if high - low <= 1e-15 * (1.0 + mid.abs()) {
                break;
            }
            let v = m(mid);
            if v == 0.0 {
                low = mid;
                high = mid;
                break;
            }
            if v.signum() == m_low.signum() {
                low = mid;
                m_low = v;
            } else {
                high = mid;
            }
        }
        (low, high)
    };
    let functions: [&dyn Fn(f64) -> f64; 3] = [&|x| lumpy(x) * 1e3, &jumpy, &|x| x - 0.25];
    for m in functions {
        for (low, high) in [(-0.4, 0.9), (0.1, 0.6), (-1.2, 0.2), (-0.5, 1.0)] {
            let sign = m(low).signum();
            let new = bisect(low, high, Stop::RelativeWidth(1e-15), |x| {
                let v = m(x);
                ok(if v == 0.0 {
                    Side::Root
                } else if v.signum() == sign {
                    Side::A
                } else {
                    Side::B
                })
            })
            .unwrap();
            let (a, b) = original(m, low, high);
            assert_eq!(
                (new.a.to_bits(), new.b.to_bits()),
                (a.to_bits(), b.to_bits())
            );
        }
    }
}

#[test]
fn the_predicate_loops_are_reproduced() {
    // drive.rs stroke_change_for: a quantity falling with d, target crossed once.
    let quantity = |d: f64| -lumpy(d);
    let target = -0.05;
    let (low, high) = (-0.05, 0.9);
    let (mut a, mut b) = (low, high);
    while b - a > 1e-13 {
        let mid = 0.5 * (a + b);
        if quantity(mid) > target {
            a = mid
        } else {
            b = mid
        }
    }
    let new = bisect_predicate(low, high, Stop::Width(1e-13), |d| {
        ok(quantity(d) <= target || quantity(d).is_nan())
    })
    .unwrap();
    assert_eq!(new.midpoint().to_bits(), (0.5 * (a + b)).to_bits());

    // capability.rs clearances: from a clearing point towards zero (negative side here).
    let clears = |d: f64| lumpy(-d) >= 0.1;
    let (mut clear, mut short): (f64, f64) = (-0.9, -0.2);
    while (clear - short).abs() > 1e-10 {
        let mid = 0.5 * (clear + short);
        if clears(mid) {
            clear = mid
        } else {
            short = mid
        }
    }
    let new = bisect_predicate(-0.2, -0.9, Stop::Width(1e-10), |d| ok(clears(d))).unwrap();
    assert_eq!(new.b.to_bits(), clear.to_bits());

    // report model.rs boundary: where a test flips from its value at a.
    let test = |d: f64| lumpy(d) > 0.3;
    let (mut a, mut b) = (0.9, -0.3);
    let at_a = test(a);
    while (b - a).abs() > 1e-10 {
        let mid = 0.5 * (a + b);
        if test(mid) == at_a { a = mid } else { b = mid }
    }
    let new = bisect_predicate(0.9, -0.3, Stop::Width(1e-10), |d| ok(test(d) != at_a)).unwrap();
    assert_eq!(new.b.to_bits(), b.to_bits());

    // energy.rs lowest_feasible: 64 halvings, the feasible end.
    let feasible = |z: f64| z > -0.123_456;
    let (mut low, mut high) = (-2.0, 2.0);
    for _ in 0..64 {
        let mid = 0.5 * (low + high);
        if feasible(mid) { high = mid } else { low = mid }
    }
    let new = bisect_predicate(-2.0, 2.0, Stop::Halvings(64), |z| ok(feasible(z))).unwrap();
    assert_eq!(new.b.to_bits(), high.to_bits());

    // drive.rs coupling_sign_changes: stops (keeping its bracket) when a solve fails.
    let force = |x: f64| if x > 0.6 { Err(()) } else { Ok(lumpy(x)) };
    let (mut low, mut high, mut f_low) = (-0.5, 0.7, lumpy(-0.5));
    while high - low > 1e-12 {
        let mid = 0.5 * (low + high);
        let Ok(f) = force(mid) else { break };
        if (f < 0.0) == (f_low < 0.0) {
            low = mid;
            f_low = f;
        } else {
            high = mid;
        }
    }
    let _ = f_low;
    let new = match bisect_sign_change(-0.5, 0.7, lumpy(-0.5), Stop::Width(1e-12), false, force) {
        Ok(bracket) => bracket.midpoint(),
        Err(stopped) => stopped.at,
    };
    assert_eq!(new.to_bits(), (0.5 * (low + high)).to_bits());
    let failing = bisect_sign_change(0.0, 0.9, lumpy(0.0), Stop::Width(1e-12), false, |x| {
        if x > 0.4 { Err(()) } else { Ok(lumpy(x)) }
    });
    assert_eq!(failing.unwrap_err().at, 0.45);
}

#[test]
fn the_support_loop_is_reproduced() {
    // A falling, kinked force: F(z) with a change of law at z = 0.3, weight 1.
    let force = |z: f64| -> Option<(f64, f64)> {
        Some(if z < 0.3 {
            (3.0 - 5.0 * z, -5.0)
        } else {
            (
                1.5 - 2.0 * (z - 0.3) - (z - 0.3).powi(2),
                -2.0 - 2.0 * (z - 0.3),
            )
        })
    };
    let weight = 1.0;
    for tolerance in [1e-3, 1e-14] {
        let (low, highest_free) = (0.0, 2.0);
        let (at_low, slope_low) = force(low).unwrap();
        let original = {
            let (mut a, mut b) = (low, highest_free);
            let (mut z, mut g, mut slope) = (low, at_low - weight, slope_low);
            for _ in 0..100 {
                if g > 0.0 {
                    a = z
                } else {
                    b = z
                }
                let newton = z - g / slope;
                let next = if slope < 0.0 && newton > a && newton < b {
                    newton
                } else {
                    0.5 * (a + b)
                };
                let (f, df) = force(next).unwrap();
                z = next;
                g = f - weight;
                slope = df;
                if g.abs() <= tolerance * weight || b - a <= 1e-15 {
                    break;
                }
            }
            z
        };
        let new = safeguarded_newton_1d(
            low,
            highest_free,
            Sample {
                x: low,
                value: at_low - weight,
                slope: slope_low,
            },
            &SafeguardedOptions {
                value_tolerance: tolerance * weight,
                width: 1e-15,
                max_iterations: 100,
            },
            |z| force(z).map(|(f, df)| (f - weight, df)).ok_or(()),
        )
        .unwrap();
        assert_eq!(new.last.x.to_bits(), original.to_bits());
    }
}

// ---------------------------------------------------------------------------------------
// golden

#[test]
fn golden_section_finds_the_top_and_bottom_of_parabolas() {
    let top = maximise_golden(0.0, 1.0, 1e-9, 200, |x| ok(-(x - 0.3) * (x - 0.3))).unwrap();
    assert!(top.b - top.a <= 1e-9);
    assert_relative_eq!(top.midpoint(), 0.3, epsilon = 1e-9);
    assert_eq!(top.iterations, 44);
    let bottom = minimise_golden(-1.0, 2.0, 0.0, 90, |x| ok((x - 1.2).powi(2) + 4.0)).unwrap();
    assert_relative_eq!(bottom.midpoint(), 1.2, epsilon = 1e-7);
    assert!(bottom.iterations <= 90);
    // An error from the function ends the search.
    let failed = maximise_golden(
        0.0,
        1.0,
        1e-9,
        200,
        |x| if x > 0.7 { Err(x) } else { Ok(x) },
    );
    assert!(failed.is_err());
}

#[test]
fn the_golden_section_loops_are_reproduced() {
    // capability.rs maximise_over_stroke (the sequence of points evaluated, too).
    let value = |d: f64| -(d - 0.012_345).abs().sqrt() + 0.1 * d;
    let (mut a, mut b) = (-0.002, 0.03);
    let mut seen = Vec::new();
    let mut f = |d: f64| {
        seen.push(d);
        value(d)
    };
    let mut c = b - GOLDEN * (b - a);
    let mut d = a + GOLDEN * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    while b - a > 1e-9 {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - GOLDEN * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + GOLDEN * (b - a);
            fd = f(d);
        }
    }
    let original = 0.5 * (a + b);
    let mut seen_new = Vec::new();
    let new = maximise_golden(-0.002, 0.03, 1e-9, 200, |d| {
        seen_new.push(d);
        ok(value(d))
    })
    .unwrap();
    assert_eq!(new.midpoint().to_bits(), original.to_bits());
    assert_eq!(seen_new, seen);

    // energy.rs golden: 90 rounds of a minimisation with infinite values outside.
    let energy = |z: f64| {
        if z < 0.1 {
            f64::INFINITY
        } else {
            (z - 0.25).powi(2)
        }
    };
    let (mut a, mut b) = (0.0, 0.5);
    let mut c = b - GOLDEN * (b - a);
    let mut d = a + GOLDEN * (b - a);
    let (mut fc, mut fd) = (energy(c), energy(d));
    for _ in 0..90 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - GOLDEN * (b - a);
            fc = energy(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + GOLDEN * (b - a);
            fd = energy(d);
        }
    }
    let new = minimise_golden(0.0, 0.5, 0.0, 90, |z| ok(energy(z))).unwrap();
    assert_eq!(new.midpoint().to_bits(), (0.5 * (a + b)).to_bits());
}

// ---------------------------------------------------------------------------------------
// grid

#[test]
fn a_grid_by_count_has_exact_ends_and_the_formula_between() {
    let (low, high) = (-0.049_999_999_999_999_99, 0.049_999_999_999_999_99);
    let points: Vec<f64> = by_count(low, high, 200).collect();
    assert_eq!(points.len(), 201);
    assert_eq!(points[0].to_bits(), low.to_bits());
    assert_eq!(points[200].to_bits(), high.to_bits());
    for (i, p) in points.iter().enumerate() {
        let formula = low + (high - low) * i as f64 / 200.0;
        assert_eq!(p.to_bits(), formula.to_bits(), "{i}");
    }
    // Ends exact even where the formula misses them.
    let (from, to): (f64, f64) = (0.2, 0.9);
    assert_ne!(from + (to - from) * 3.0 / 3.0, to);
    assert_eq!(by_count(from, to, 3).next_back(), Some(to));
    assert_eq!(by_count(1.0, 2.0, 0).collect::<Vec<_>>(), vec![1.0]);
    let mut both_ways = by_count(0.0, 1.0, 4);
    assert_eq!(both_ways.len(), 5);
    assert_eq!(both_ways.next_back(), Some(1.0));
    assert_eq!(both_ways.next(), Some(0.0));
    assert_eq!(both_ways.collect::<Vec<_>>(), vec![0.25, 0.5, 0.75]);
}

#[test]
fn the_capability_count_is_reproduced() {
    let (low, high): (f64, f64) = (-0.05, 0.048);
    for step in [0.5e-3, 1e-3, 0.3e-3, 0.1, 1.0] {
        let original = ((high - low) / step).ceil().max(1.0) as usize;
        assert_eq!(count_for_step(low, high, step, 1 << 20), Ok(original));
    }
    assert_eq!(count_for_step(0.1, 0.0, 0.01, 10), Ok(1));
    assert!(matches!(
        count_for_step(0.0, 0.1, 1e-300, 10_000_000),
        Err(GridError::TooManyPoints { .. })
    ));
    assert!(matches!(
        count_for_step(0.0, 0.1, 0.0, 10),
        Err(GridError::BadStep { .. })
    ));
    assert!(matches!(
        count_for_step(f64::NAN, 0.1, 0.01, 10),
        Err(GridError::BadRange { .. })
    ));
}

#[test]
fn a_grid_by_step_keeps_its_last_whole_step() {
    let points: Vec<f64> = by_step(0.0, 0.3, 0.1, 100).unwrap().collect();
    assert_eq!(points, vec![0.0, 0.1, 0.2, 0.30000000000000004]);
    // The CLI's stroke grid, rounded by the caller as grid.rs does, bit for bit.
    let (from, to, step): (f64, f64, f64) = (-50.0, 50.0, 0.3);
    let intervals = ((to - from) / step + 1e-9).floor();
    let original: Vec<f64> = (0..=intervals as usize)
        .map(|i| ((from + i as f64 * step) * 1e9).round() / 1e9)
        .collect();
    let new: Vec<f64> = by_step(from, to, step, 10_000_000)
        .unwrap()
        .map(|x| (x * 1e9).round() / 1e9)
        .collect();
    assert_eq!(new, original);
    assert_eq!(new.len(), 334);
    // plan.rs sample times: a plain floor, no slack.
    let (end, sample): (f64, f64) = (3.0, 0.01);
    let count = (end / sample).floor() as usize;
    let times: Vec<f64> = (0..=count).map(|i| i as f64 * sample).collect();
    let new: Vec<f64> = by_step_with_slack(0.0, end, sample, 0.0, 1 << 20)
        .unwrap()
        .collect();
    assert_eq!(new, times);
    assert_eq!(
        by_step(2.0, 2.0, 1.0, 1).unwrap().collect::<Vec<_>>(),
        vec![2.0]
    );
    assert_eq!(STEP_SLACK, 1e-9);
}

#[test]
fn a_grid_by_step_refuses_bad_input_before_allocating() {
    assert_eq!(
        by_step(0.0, 1.0, 1e-300, 10_000_000).map(|g| g.len()),
        Err(GridError::TooManyPoints {
            intervals: (1.0 / 1e-300 + STEP_SLACK).floor(),
            max_points: 10_000_000
        })
    );
    // A billion points against a limit of ten million.
    assert!(matches!(
        by_step(0.0, 1e9, 1.0, 10_000_000),
        Err(GridError::TooManyPoints { .. })
    ));
    // Exactly at the limit: 10 points allowed, 10 made; 11 refused.
    assert_eq!(by_step(0.0, 9.0, 1.0, 10).map(|g| g.len()), Ok(10));
    assert!(by_step(0.0, 10.0, 1.0, 10).is_err());
    for step in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            by_step(0.0, 1.0, step, 10),
            Err(GridError::BadStep { .. })
        ));
    }
    for (from, to) in [(1.0, 0.0), (f64::NAN, 1.0), (0.0, f64::INFINITY)] {
        assert!(matches!(
            by_step(from, to, 0.1, 10),
            Err(GridError::BadRange { .. })
        ));
    }
    // An overflowing range is too many points, not a panic.
    assert!(matches!(
        by_step(-f64::MAX, f64::MAX, 1.0, 10),
        Err(GridError::TooManyPoints { .. })
    ));
    // A long grid streams: nothing is stored.
    let mut long = by_step(0.0, 5e6, 1.0, 10_000_000).unwrap();
    assert_eq!(long.len(), 5_000_001);
    assert_eq!(long.next_back(), Some(5e6));
}

proptest! {
    #[test]
    fn grids_by_step_are_from_plus_i_step(
        from in -1e3..1e3_f64,
        span in 0.0..1e3_f64,
        step in 1e-2..10.0_f64,
    ) {
        let to = from + span;
        let grid = by_step(from, to, step, 1 << 20).unwrap();
        let n = ((to - from) / step + STEP_SLACK).floor() as usize;
        prop_assert_eq!(grid.len(), n + 1);
        for (i, x) in grid.enumerate() {
            prop_assert_eq!(x.to_bits(), (from + i as f64 * step).to_bits());
        }
    }

    #[test]
    fn a_predicate_bisection_brackets_the_threshold(
        threshold in -10.0..10.0_f64,
        tolerance in 1e-12..1e-3_f64,
    ) {
        let found = bisect_predicate(-20.0, 20.0, Stop::Width(tolerance), |x| ok(x >= threshold))
            .unwrap();
        prop_assert!(found.a < threshold && threshold <= found.b);
        prop_assert!(found.width() <= tolerance);
    }
}

#[test]
fn a_tridiagonal_system_is_the_dense_solve_and_a_zero_pivot_is_singular() {
    use crate::linear::{solve_dense, solve_tridiagonal};
    let lower = [0.0, -1.0, 0.5, -2.0];
    let diagonal = [4.0, 3.0, 5.0, 6.0];
    let upper = [1.0, -0.5, 2.0, 0.0];
    let rhs = [1.0, 2.0, -3.0, 4.0];
    let mut dense = vec![0.0; 16];
    for i in 0..4 {
        dense[i * 4 + i] = diagonal[i];
        if i > 0 {
            dense[i * 4 + i - 1] = lower[i];
        }
        if i < 3 {
            dense[i * 4 + i + 1] = upper[i];
        }
    }
    let x = solve_tridiagonal(&lower, &diagonal, &upper, &rhs).unwrap();
    let y = solve_dense(&dense, &rhs).unwrap();
    for (a, b) in x.iter().zip(&y) {
        assert!((a - b).abs() < 1e-14, "{a} vs {b}");
    }
    // The first pivot zero: Thomas needs pivoting here, and says so.
    assert!(matches!(
        solve_tridiagonal(&[0.0, 1.0], &[0.0, 1.0], &[1.0, 0.0], &[1.0, 1.0]),
        Err(LinearError::Singular { .. })
    ));
    assert!(matches!(
        solve_tridiagonal(&[0.0], &[1.0, 1.0], &[0.0, 0.0], &[1.0, 1.0]),
        Err(LinearError::Shape { .. })
    ));
}

#[test]
fn one_elimination_solves_each_right_hand_side_as_the_whole_solve_does() {
    use crate::linear::{TridiagonalFactors, solve_tridiagonal};
    let lower = [0.0, -1.0, 0.5, -2.0];
    let diagonal = [4.0, 3.0, 5.0, 6.0];
    let upper = [1.0, -0.5, 2.0, 0.0];
    let mut factors = TridiagonalFactors::default();
    factors.factor(&lower, &diagonal, &upper).unwrap();
    let mut x = Vec::new();
    for rhs in [[1.0, 2.0, -3.0, 4.0], [0.1, -7.0, 1e-3, 2.5], [0.0; 4]] {
        factors
            .solve_into(&lower, &diagonal, &upper, &rhs, &mut x)
            .unwrap();
        let whole = solve_tridiagonal(&lower, &diagonal, &upper, &rhs).unwrap();
        assert_eq!(
            x.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            whole.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
    }
    // A right-hand side of another size, and a matrix needing pivoting.
    assert!(matches!(
        factors.solve_into(&lower, &diagonal, &upper, &[1.0; 3], &mut x),
        Err(LinearError::Shape { .. })
    ));
    assert!(matches!(
        factors.factor(&[0.0, 1.0], &[0.0, 1.0], &[1.0, 0.0]),
        Err(LinearError::Singular { .. })
    ));
    assert!(matches!(
        factors.solve_into(&[0.0, 1.0], &[0.0, 1.0], &[1.0, 0.0], &[1.0, 1.0], &mut x),
        Err(LinearError::Shape { .. })
    ));
}

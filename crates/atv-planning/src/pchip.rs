//! Monotone piecewise cubic Hermite interpolation (PCHIP, Fritsch–Carlson).
//!
//! Through strictly increasing knots x_k with values y_k, a C1 piecewise cubic that hits
//! every knot and is monotone wherever the data are: it never overshoots a knot's range,
//! so a cylinder stroke planned through key strokes stays inside them. Interior slopes are
//! the weighted harmonic mean of the neighbouring secants (zero where they change sign);
//! end slopes follow the three-point formula with the Fritsch–Carlson limits (as SciPy's
//! `PchipInterpolator`), or are set to zero so that the actuator starts and stops at rest.
//!
//! Written here because no well-kept crate provides it (the candidates are small
//! single-author crates); the tests check it against hand-computed values.

use thiserror::Error;

/// How the end slopes are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum EndSlopes {
    /// The three-point formula, limited to keep monotonicity (plain PCHIP): the curve
    /// generally starts and ends moving.
    #[default]
    Pchip,
    /// Zero: the curve starts and ends at rest. Monotonicity is kept (zero is always in
    /// the Fritsch–Carlson region).
    Zero,
}

impl EndSlopes {
    /// Short name for output: `pchip` or `zero`.
    pub fn name(self) -> &'static str {
        match self {
            EndSlopes::Pchip => "pchip",
            EndSlopes::Zero => "zero",
        }
    }
}

impl std::fmt::Display for EndSlopes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Knots that cannot be interpolated.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum PchipError {
    /// Fewer than two knots, or values and knots of different lengths.
    #[error(
        "PCHIP needs at least two knots with one value each (got {knots} knots, {values} values)"
    )]
    TooFewKnots {
        /// Knots given.
        knots: usize,
        /// Values given.
        values: usize,
    },
    /// Knots not strictly increasing, or not finite.
    #[error("PCHIP knots must be finite and strictly increasing (knot {index})")]
    BadKnots {
        /// First offending index.
        index: usize,
    },
}

/// A PCHIP interpolant.
#[derive(Debug, Clone, PartialEq)]
pub struct Pchip {
    xs: Vec<f64>,
    ys: Vec<f64>,
    slopes: Vec<f64>,
}

/// The three-point end slope with the Fritsch–Carlson limits: `h0`, `d0` the end interval
/// and its secant, `h1`, `d1` the next ones.
fn end_slope(h0: f64, h1: f64, d0: f64, d1: f64) -> f64 {
    let slope = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if slope * d0 <= 0.0 {
        0.0
    } else if d0 * d1 < 0.0 && slope.abs() > 3.0 * d0.abs() {
        3.0 * d0
    } else {
        slope
    }
}

impl Pchip {
    /// The interpolant through (xs, ys).
    pub fn new(xs: &[f64], ys: &[f64], ends: EndSlopes) -> Result<Pchip, PchipError> {
        let n = xs.len();
        if n < 2 || ys.len() != n {
            return Err(PchipError::TooFewKnots {
                knots: n,
                values: ys.len(),
            });
        }
        if let Some(index) = (0..n)
            .find(|&i| !xs[i].is_finite() || !ys[i].is_finite() || (i > 0 && xs[i] <= xs[i - 1]))
        {
            return Err(PchipError::BadKnots { index });
        }
        let h: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
        let secant: Vec<f64> = (0..n - 1).map(|i| (ys[i + 1] - ys[i]) / h[i]).collect();
        let mut slopes = vec![0.0; n];
        if n == 2 {
            slopes = vec![secant[0]; 2];
        } else {
            for k in 1..n - 1 {
                let (before, after) = (secant[k - 1], secant[k]);
                slopes[k] = if before * after <= 0.0 {
                    0.0
                } else {
                    let w1 = 2.0 * h[k] + h[k - 1];
                    let w2 = h[k] + 2.0 * h[k - 1];
                    (w1 + w2) / (w1 / before + w2 / after)
                };
            }
            slopes[0] = end_slope(h[0], h[1], secant[0], secant[1]);
            slopes[n - 1] = end_slope(h[n - 2], h[n - 3], secant[n - 2], secant[n - 3]);
        }
        if ends == EndSlopes::Zero {
            slopes[0] = 0.0;
            slopes[n - 1] = 0.0;
        }
        Ok(Pchip {
            xs: xs.to_vec(),
            ys: ys.to_vec(),
            slopes,
        })
    }

    /// The knot slopes.
    pub fn slopes(&self) -> &[f64] {
        &self.slopes
    }

    /// Interval index and local coordinate for x (clamped to the knot range).
    fn locate(&self, x: f64) -> (usize, f64, f64) {
        let last = self.xs.len() - 1;
        let x = x.clamp(self.xs[0], self.xs[last]);
        let k = match self.xs.binary_search_by(|probe| probe.total_cmp(&x)) {
            Ok(i) => i.min(last - 1),
            Err(i) => i.saturating_sub(1).min(last - 1),
        };
        let h = self.xs[k + 1] - self.xs[k];
        (k, h, (x - self.xs[k]) / h)
    }

    /// The value at x (held at the end values outside the knots).
    pub fn value(&self, x: f64) -> f64 {
        let (k, h, t) = self.locate(x);
        let (t2, t3) = (t * t, t * t * t);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        h00 * self.ys[k]
            + h10 * h * self.slopes[k]
            + h01 * self.ys[k + 1]
            + h11 * h * self.slopes[k + 1]
    }

    /// The first derivative at x (the end slope outside the knots' interior).
    pub fn derivative(&self, x: f64) -> f64 {
        let (k, h, t) = self.locate(x);
        let t2 = t * t;
        let d00 = (6.0 * t2 - 6.0 * t) / h;
        let d10 = 3.0 * t2 - 4.0 * t + 1.0;
        let d01 = (-6.0 * t2 + 6.0 * t) / h;
        let d11 = 3.0 * t2 - 2.0 * t;
        d00 * self.ys[k] + d10 * self.slopes[k] + d01 * self.ys[k + 1] + d11 * self.slopes[k + 1]
    }
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;

    use super::*;

    #[test]
    fn hand_computed_values() {
        // Secants 1 and 2: interior slope 6 / (3/1 + 3/2) = 4/3, end slopes 0.5 and 2.5.
        let p = Pchip::new(&[0.0, 1.0, 2.0], &[0.0, 1.0, 3.0], EndSlopes::Pchip).unwrap();
        assert_relative_eq!(p.slopes()[1], 4.0 / 3.0, epsilon = 1e-15);
        assert_relative_eq!(p.slopes()[0], 0.5, epsilon = 1e-15);
        assert_relative_eq!(p.slopes()[2], 2.5, epsilon = 1e-15);
        // At t = 0.5: 0.125·0.5 + 0.5·1 − 0.125·4/3 = 0.3958333…
        assert_relative_eq!(p.value(0.5), 0.0625 + 0.5 - 1.0 / 6.0, epsilon = 1e-15);
    }

    #[test]
    fn linear_data_is_reproduced() {
        let xs = [0.0, 0.5, 2.0, 3.5];
        let ys: Vec<f64> = xs.iter().map(|x| 2.0 * x - 1.0).collect();
        let p = Pchip::new(&xs, &ys, EndSlopes::Pchip).unwrap();
        for x in [0.1, 0.7, 1.9, 3.3] {
            assert_relative_eq!(p.value(x), 2.0 * x - 1.0, epsilon = 1e-14);
            assert_relative_eq!(p.derivative(x), 2.0, epsilon = 1e-13);
        }
    }

    #[test]
    fn hits_every_knot() {
        let xs = [0.0, 2.0, 5.175, 5.906, 9.076, 10.076];
        let ys = [0.0, -19.0, 22.0, 26.0, -26.0, 0.0];
        for ends in [EndSlopes::Pchip, EndSlopes::Zero] {
            let p = Pchip::new(&xs, &ys, ends).unwrap();
            for (x, y) in xs.iter().zip(ys) {
                assert_relative_eq!(p.value(*x), y, epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn monotone_data_stays_monotone_and_never_overshoots() {
        let xs = [0.0, 1.0, 1.2, 4.0, 4.1, 7.0];
        let ys = [0.0, 0.1, 5.0, 5.2, 9.0, 9.0];
        for ends in [EndSlopes::Pchip, EndSlopes::Zero] {
            let p = Pchip::new(&xs, &ys, ends).unwrap();
            let samples: Vec<f64> = (0..=7000).map(|i| p.value(i as f64 * 1e-3)).collect();
            assert!(samples.windows(2).all(|w| w[1] >= w[0] - 1e-12), "{ends:?}");
            assert!(samples.iter().all(|&v| (-1e-12..=9.0 + 1e-12).contains(&v)));
            assert!((0..=7000).all(|i| p.derivative(i as f64 * 1e-3) >= -1e-12));
        }
        // Data that turn: each interval stays between its two knots.
        let xs = [0.0, 2.0, 5.175, 5.906, 9.076, 10.076];
        let ys = [0.0, -19.0, 22.0, 26.0, -26.0, 0.0];
        let p = Pchip::new(&xs, &ys, EndSlopes::Pchip).unwrap();
        for k in 0..5 {
            let (low, high) = (ys[k].min(ys[k + 1]), ys[k].max(ys[k + 1]));
            for i in 0..=100 {
                let v = p.value(xs[k] + (xs[k + 1] - xs[k]) * i as f64 / 100.0);
                assert!(v >= low - 1e-12 && v <= high + 1e-12, "interval {k}: {v}");
            }
        }
    }

    #[test]
    fn first_derivative_is_continuous_at_the_knots() {
        let xs = [0.0, 2.0, 5.175, 5.906, 9.076, 10.076];
        let ys = [0.0, -19.0, 22.0, 26.0, -26.0, 0.0];
        let p = Pchip::new(&xs, &ys, EndSlopes::Zero).unwrap();
        for &x in &xs[1..5] {
            let (left, right) = (p.derivative(x - 1e-9), p.derivative(x + 1e-9));
            assert!((left - right).abs() < 1e-6, "at {x}: {left} vs {right}");
            assert!((p.value(x - 1e-9) - p.value(x + 1e-9)).abs() < 1e-6);
        }
        assert_relative_eq!(p.derivative(0.0), 0.0);
        assert_relative_eq!(p.derivative(10.076), 0.0);
        let plain = Pchip::new(&xs, &ys, EndSlopes::Pchip).unwrap();
        assert!(
            plain.derivative(0.0).abs() > 1.0,
            "plain PCHIP starts moving"
        );
    }

    #[test]
    fn bad_knots_are_errors() {
        assert!(matches!(
            Pchip::new(&[0.0], &[1.0], EndSlopes::Pchip),
            Err(PchipError::TooFewKnots { .. })
        ));
        assert!(matches!(
            Pchip::new(&[0.0, 1.0, 1.0], &[1.0, 2.0, 3.0], EndSlopes::Pchip),
            Err(PchipError::BadKnots { index: 2 })
        ));
        assert!(matches!(
            Pchip::new(&[0.0, 1.0], &[1.0, f64::NAN], EndSlopes::Pchip),
            Err(PchipError::BadKnots { .. })
        ));
    }
}

//! Gauss–Legendre quadrature: n nodes integrate polynomials of degree 2n − 1 exactly.

/// Nodes and weights on [−1, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct GaussLegendre {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

impl GaussLegendre {
    /// The n-point rule (n ≥ 1), nodes found by Newton's method on the Legendre polynomial
    /// from the Chebyshev-like first guesses cos(π(k − 1/4)/(n + 1/2)).
    pub fn new(points: usize) -> GaussLegendre {
        let n = points.max(1);
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        for k in 0..n.div_ceil(2) {
            let mut x = (std::f64::consts::PI * (k as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut derivative = 1.0;
            for _ in 0..100 {
                // P_n(x) and P_n'(x) by the three-term recurrence.
                let (mut p0, mut p1) = (1.0, x);
                for j in 2..=n {
                    let p2 = ((2 * j - 1) as f64 * x * p1 - (j - 1) as f64 * p0) / j as f64;
                    p0 = p1;
                    p1 = p2;
                }
                let pn = if n == 1 { x } else { p1 };
                let pn_minus_1 = if n == 1 { 1.0 } else { p0 };
                derivative = n as f64 * (x * pn - pn_minus_1) / (x * x - 1.0);
                let step = pn / derivative;
                x -= step;
                if step.abs() < 1e-16 {
                    break;
                }
            }
            let weight = 2.0 / ((1.0 - x * x) * derivative * derivative);
            nodes[k] = x;
            weights[k] = weight;
            nodes[n - 1 - k] = -x;
            weights[n - 1 - k] = weight;
        }
        GaussLegendre { nodes, weights }
    }

    /// Number of nodes.
    pub fn points(&self) -> usize {
        self.nodes.len()
    }

    /// ∫_a^b f(x) dx.
    pub fn integrate(&self, a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
        let (middle, half) = (0.5 * (a + b), 0.5 * (b - a));
        half * self
            .nodes
            .iter()
            .zip(&self.weights)
            .map(|(&node, &weight)| weight * f(middle + half * node))
            .sum::<f64>()
    }
}

//! The vehicle's speed along the crossing: a profile over the path travelled by the first
//! unit's first pivot p_11, and the fastest one under speed and acceleration bounds.
//!
//! A profile is a set of path nodes x_j with speeds v_j and a constant acceleration on
//! each segment, a_j = (v_{j+1}² − v_j²) / 2(x_{j+1} − x_j), so it takes
//! Δt_j = 2(x_{j+1} − x_j) / (v_j + v_{j+1}) and position and speed follow in closed form.
//!
//! [`fastest`] is the time-optimal parameterisation of a path (the phase-plane method in
//! u = v²): every node has a speed cap (its largest u at which some acceleration satisfies
//! every bound), every (node, u) an acceleration interval; a forward pass accelerates as
//! hard as allowed below the caps, a backward pass brakes as hard as allowed into every
//! later node, and the smaller of the two is the answer. Each segment records the limit
//! that holds it.

use atv_numeric::{Stop, bisect_predicate};

use crate::limits::Limit;

/// The slowest speed a profile takes, m/s: a node that would need less (a limit that no
/// speed satisfies) is reported, not planned.
pub const MIN_SPEED: f64 = 1e-3;

/// Where the vehicle is at a moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Path travelled by p_11 from the start, m.
    pub position: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Acceleration, m/s².
    pub acceleration: f64,
}

/// A speed profile over the path.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    positions: Vec<f64>,
    speeds: Vec<f64>,
    times: Vec<f64>,
    accelerations: Vec<f64>,
    binding: Vec<Option<Limit>>,
}

impl SpeedProfile {
    /// Nodes and speeds (at least two, positions increasing, speeds > 0), with the limit
    /// holding each segment.
    fn new(positions: Vec<f64>, speeds: Vec<f64>, binding: Vec<Option<Limit>>) -> SpeedProfile {
        let mut times = Vec::with_capacity(positions.len());
        let mut accelerations = Vec::with_capacity(positions.len() - 1);
        times.push(0.0);
        for j in 0..positions.len() - 1 {
            let dx = positions[j + 1] - positions[j];
            let (v0, v1) = (speeds[j], speeds[j + 1]);
            accelerations.push((v1 * v1 - v0 * v0) / (2.0 * dx));
            times.push(times[j] + 2.0 * dx / (v0 + v1));
        }
        SpeedProfile {
            positions,
            speeds,
            times,
            accelerations,
            binding,
        }
    }

    /// A constant speed (m/s) over a path of `length` (m).
    pub fn constant(length: f64, speed: f64) -> SpeedProfile {
        SpeedProfile::new(vec![0.0, length], vec![speed, speed], vec![None])
    }

    /// Time to travel the whole path, s.
    pub fn total_time(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// The path's length, m.
    pub fn length(&self) -> f64 {
        self.positions.last().copied().unwrap_or(0.0)
    }

    /// The fastest speed taken, m/s.
    pub fn top_speed(&self) -> f64 {
        self.speeds.iter().copied().fold(0.0, f64::max)
    }

    fn segment_of(sorted: &[f64], value: f64) -> usize {
        sorted
            .partition_point(|&p| p <= value)
            .saturating_sub(1)
            .min(sorted.len().saturating_sub(2))
    }

    /// Position, speed and acceleration at time `t` (s), clamped to the path.
    pub fn at_time(&self, t: f64) -> Motion {
        let j = Self::segment_of(&self.times, t);
        let tau = (t - self.times[j]).clamp(0.0, self.times[j + 1] - self.times[j]);
        let (v, a) = (self.speeds[j], self.accelerations[j]);
        Motion {
            position: (self.positions[j] + v * tau + 0.5 * a * tau * tau)
                .clamp(self.positions[j], self.positions[j + 1]),
            speed: (v + a * tau).max(0.0),
            acceleration: a,
        }
    }

    /// The time (s) at which p_11 has travelled `x` (m), clamped to the path.
    pub fn time_at(&self, x: f64) -> f64 {
        let j = Self::segment_of(&self.positions, x);
        let dx = (x - self.positions[j]).clamp(0.0, self.positions[j + 1] - self.positions[j]);
        let (v, a) = (self.speeds[j], self.accelerations[j]);
        let v_x = (v * v + 2.0 * a * dx).max(0.0).sqrt();
        // Δt = 2 dx / (v + v_x): the constant-acceleration segment, exact for a = 0 too.
        let dt = if dx > 0.0 { 2.0 * dx / (v + v_x) } else { 0.0 };
        self.times[j] + dt
    }

    /// The limit that holds the profile for the longest time between two positions (m),
    /// if any holds it there.
    pub fn binding_between(&self, from: f64, to: f64) -> Option<Limit> {
        let mut totals: Vec<(Limit, f64)> = Vec::new();
        for j in 0..self.binding.len() {
            let (a, b) = (self.positions[j], self.positions[j + 1]);
            let middle = 0.5 * (a + b);
            if middle < from || middle > to {
                continue;
            }
            if let Some(limit) = self.binding[j] {
                let dt = self.times[j + 1] - self.times[j];
                match totals.iter_mut().find(|(l, _)| *l == limit) {
                    Some(entry) => entry.1 += dt,
                    None => totals.push((limit, dt)),
                }
            }
        }
        totals
            .into_iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(limit, _)| limit)
    }
}

/// The acceleration a node allows at a speed: [low, high] m/s², each with the limit that
/// sets it (`None`: unbounded).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelerationBounds {
    /// Hardest braking, m/s² (≤ high when the speed is feasible).
    pub low: f64,
    /// What sets it.
    pub low_limit: Option<Limit>,
    /// Hardest acceleration, m/s².
    pub high: f64,
    /// What sets it.
    pub high_limit: Option<Limit>,
}

impl AccelerationBounds {
    /// No bound at all.
    pub fn free() -> AccelerationBounds {
        AccelerationBounds {
            low: f64::NEG_INFINITY,
            low_limit: None,
            high: f64::INFINITY,
            high_limit: None,
        }
    }

    /// Narrows to [low, high] from `limit`.
    pub fn narrow(&mut self, low: f64, high: f64, limit: Limit) {
        if low > self.low {
            self.low = low;
            self.low_limit = Some(limit);
        }
        if high < self.high {
            self.high = high;
            self.high_limit = Some(limit);
        }
    }

    /// Whether some acceleration satisfies every bound.
    pub fn feasible(&self) -> bool {
        self.low <= self.high
    }
}

/// No speed at a node satisfies the limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Infeasible {
    /// Where, m of path.
    pub position: f64,
    /// The limit that no speed satisfies.
    pub limit: Option<Limit>,
}

/// The fastest profile over `positions` (increasing, at least two): `cap(j)` is node j's
/// largest speed (m/s) from the speed limits with the limit setting it, `bounds(j, v)` its
/// acceleration interval at speed v. A node whose interval is empty at its cap is capped
/// lower, at the largest speed (by bisection) where it is not.
///
/// # Errors
///
/// [`Infeasible`] when a node has no feasible speed above [`MIN_SPEED`].
pub fn fastest(
    positions: &[f64],
    cap: impl Fn(usize) -> (f64, Limit),
    bounds: impl Fn(usize, f64) -> AccelerationBounds,
) -> Result<SpeedProfile, Infeasible> {
    let n = positions.len();
    let mut caps = Vec::with_capacity(n);
    for (j, &position) in positions.iter().enumerate() {
        let (speed, limit) = cap(j);
        let at_cap = bounds(j, speed);
        if at_cap.feasible() {
            caps.push((speed, limit));
            continue;
        }
        let infeasible = Infeasible {
            position,
            limit: at_cap.high_limit.or(at_cap.low_limit),
        };
        if !bounds(j, MIN_SPEED).feasible() {
            return Err(infeasible);
        }
        let found = bisect_predicate(speed, MIN_SPEED, Stop::RelativeWidth(1e-10), |v| {
            Ok::<_, std::convert::Infallible>(bounds(j, v).feasible())
        })
        .map_err(|_| infeasible)?;
        caps.push((found.b, at_cap.high_limit.unwrap_or(limit)));
    }
    // u = v² on the nodes.
    let mut u: Vec<f64> = caps.iter().map(|(v, _)| v * v).collect();
    let floor = MIN_SPEED * MIN_SPEED;
    let mut forward: Vec<Option<Limit>> = vec![None; n - 1];
    for j in 0..n - 1 {
        let dx = positions[j + 1] - positions[j];
        let b = bounds(j, u[j].sqrt());
        let reach = u[j] + 2.0 * dx * b.high;
        if reach < u[j + 1] {
            u[j + 1] = reach.max(floor);
            forward[j] = b.high_limit;
        }
    }
    let mut backward: Vec<Option<Limit>> = vec![None; n - 1];
    for j in (0..n - 1).rev() {
        let dx = positions[j + 1] - positions[j];
        let b = bounds(j + 1, u[j + 1].sqrt());
        let reach = u[j + 1] - 2.0 * dx * b.low;
        if reach < u[j] {
            u[j] = reach.max(floor);
            backward[j] = b.low_limit;
        }
    }
    let binding = (0..n - 1)
        .map(|j| {
            let cap_limit = if caps[j].0 <= caps[j + 1].0 {
                caps[j].1
            } else {
                caps[j + 1].1
            };
            let at_cap = |k: usize| u[k] >= caps[k].0 * caps[k].0 * (1.0 - 1e-9);
            if backward[j].is_some() && !at_cap(j) {
                backward[j]
            } else if forward[j].is_some() && !at_cap(j + 1) {
                forward[j]
            } else {
                Some(cap_limit)
            }
        })
        .collect();
    let speeds = u.iter().map(|u| u.sqrt()).collect();
    Ok(SpeedProfile::new(positions.to_vec(), speeds, binding))
}

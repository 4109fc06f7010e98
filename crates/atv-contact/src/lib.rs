//! Track–ground contact of one track side: what the ground does to the track.
//!
//! - [`Pressure`]: the linear and quadratic pressure distributions of the paper's eq 38–41,
//!   built from the grounded wheels' positions and loads so that they carry the side's
//!   vertical force and pitch moment exactly, with their minimum and where it is. The
//!   quadratic one goes negative just before a wheel unloads (docs/model.md, "Contact and driving"); nothing here
//!   clips it.
//! - [`shear_traction`]: the Janosi–Wong shear stress (eq 42–45) integrated over the
//!   contact length by Gauss–Legendre quadrature, for either slip sign;
//!   [`uniform_traction`] is its closed form for uniform pressure.
//! - [`external_resistance`] and [`sprocket_torque`] (eq 46–47).
//!
//! Coordinates: x along the contact from its midpoint, positive forward, metres; a track
//! point enters the contact at x = +L/2. SI units; no I/O; this crate knows nothing of how
//! the wheel loads were found.
//!
//! ```
//! use atv_contact::{Pressure, PressureModel};
//!
//! // Three wheels, 0.5 m apart, heavier at the rear.
//! let wheels = [(0.5, 200.0), (0.0, 300.0), (-0.5, 400.0)];
//! let p = Pressure::from_wheels(PressureModel::Linear, 0.23, &wheels)?;
//! assert!((p.force() - 900.0).abs() < 1e-9);
//! assert!((p.moment() - (100.0 - 200.0)).abs() < 1e-9);
//! # Ok::<(), atv_contact::ContactError>(())
//! ```

mod quadrature;

use atv_kinematics::contact_length;
use atv_vehicle::{Ground, Track};
use thiserror::Error;

pub use quadrature::GaussLegendre;

/// Why a pressure distribution cannot be built.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum ContactError {
    /// Fewer than two grounded wheels: the contact is a point, not a length.
    #[error(
        "a pressure distribution needs two grounded wheels at different positions; got {wheels}"
    )]
    PointContact {
        /// Grounded wheels given.
        wheels: usize,
    },
    /// A wheel position or load that is not a finite number, or a load below zero.
    #[error("wheel {index}: position {x} m, load {load} N: need finite numbers and a load ≥ 0")]
    BadWheel {
        /// 0-based index in the slice given.
        index: usize,
        /// Its position, m.
        x: f64,
        /// Its load, N.
        load: f64,
    },
}

/// Which pressure law (the paper's eq 38–39 and 40–41).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PressureModel {
    /// Classical linear distribution: p = F/(bL) + 12 M x/(bL³).
    Linear,
    /// The paper's quadratic distribution: the wheels' excess over the lighter end wheel
    /// spread as a parabola, the rest uniform.
    Quadratic,
}

impl PressureModel {
    /// Short name for output: `linear` or `quadratic`.
    pub fn name(self) -> &'static str {
        match self {
            PressureModel::Linear => "linear",
            PressureModel::Quadratic => "quadratic",
        }
    }
}

impl std::fmt::Display for PressureModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A pressure distribution p(x) = c2 x² + c1 x + c0 over one contact, Pa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pressure {
    /// The law it follows.
    pub model: PressureModel,
    /// Track width, m.
    pub width: f64,
    /// Contact length, m.
    pub length: f64,
    /// Coefficients (c0, c1, c2) of p(x) = c0 + c1 x + c2 x², Pa, Pa/m, Pa/m².
    pub coefficients: [f64; 3],
    /// Vertical force of the wheels it stands for, N.
    pub wheel_force: f64,
    /// Their moment about the midpoint, N·m (nose-up positive: forward wheels heavier).
    pub wheel_moment: f64,
}

impl Pressure {
    /// The distribution under grounded wheels given as (x m, load N) pairs, front to back
    /// (x decreasing). The contact runs from the first to the last wheel; positions may be
    /// in any frame along the track and are re-centred on the contact midpoint.
    pub fn from_wheels(
        model: PressureModel,
        width: f64,
        wheels: &[(f64, f64)],
    ) -> Result<Pressure, ContactError> {
        for (index, &(x, load)) in wheels.iter().enumerate() {
            if !(x.is_finite() && load.is_finite() && load >= 0.0) {
                return Err(ContactError::BadWheel { index, x, load });
            }
        }
        let (Some(&(front, _)), Some(&(back, _))) = (wheels.first(), wheels.last()) else {
            return Err(ContactError::PointContact {
                wheels: wheels.len(),
            });
        };
        // The contact runs between the first and the last grounded wheel: the one
        // definition of the contact length (`atv_kinematics::contact_length`).
        let length = contact_length(wheels.iter().map(|&(x, _)| x));
        if wheels.len() < 2 || length <= 0.0 {
            return Err(ContactError::PointContact {
                wheels: wheels.len(),
            });
        }
        let middle = 0.5 * (front + back);
        let force: f64 = wheels.iter().map(|&(_, q)| q).sum();
        let moment: f64 = wheels.iter().map(|&(x, q)| q * (x - middle)).sum();
        let bl = width * length;
        let bl3 = bl * length * length;
        let coefficients = match model {
            PressureModel::Linear => [force / bl, 12.0 * moment / bl3, 0.0],
            PressureModel::Quadratic => {
                let lighter_end = wheels[0].1.min(wheels[wheels.len() - 1].1);
                let excess: f64 = wheels.iter().map(|&(_, q)| q - lighter_end).sum();
                [
                    (force - excess) / bl,
                    12.0 * moment / bl3,
                    12.0 * excess / bl3,
                ]
            }
        };
        Ok(Pressure {
            model,
            width,
            length,
            coefficients,
            wheel_force: force,
            wheel_moment: moment,
        })
    }

    /// The distribution under a track's grounded wheels, (x m, load N) front to back, with
    /// a lone wheel allowed: it carries its load uniformly over a patch of
    /// `lone_wheel_patch` (m) centred on it — the track from half way to one neighbour to
    /// half way to the other, one wheel spacing — where the paper's contact length is 0 and
    /// its eq 38 would divide by it. Two or more wheels: [`Pressure::from_wheels`].
    ///
    /// ```
    /// use atv_contact::{Pressure, PressureModel};
    ///
    /// // Three wheels 0.2 m apart under a 0.3 m wide track, the front one heaviest.
    /// let wheels = [(0.2, 1500.0), (0.0, 1000.0), (-0.2, 500.0)];
    /// for model in [PressureModel::Linear, PressureModel::Quadratic] {
    ///     let p = Pressure::from_grounded(model, 0.3, &wheels, 0.2)?;
    ///     // Either law carries the wheels' 3000 N.
    ///     assert!((p.force() - 3000.0).abs() < 1e-6);
    /// }
    /// // A lone wheel spreads its load over the patch.
    /// let lone = Pressure::from_grounded(PressureModel::Linear, 0.3, &[(0.0, 600.0)], 0.2)?;
    /// assert!((lone.minimum().1 - 600.0 / (0.3 * 0.2)).abs() < 1e-6);
    /// # Ok::<(), atv_contact::ContactError>(())
    /// ```
    ///
    /// # Errors
    ///
    /// [`ContactError`] for no wheel, or wheels and sizes that give no distribution.
    pub fn from_grounded(
        model: PressureModel,
        width: f64,
        wheels: &[(f64, f64)],
        lone_wheel_patch: f64,
    ) -> Result<Pressure, ContactError> {
        match wheels {
            [(x, load)] if x.is_finite() && load.is_finite() && *load >= 0.0 => {
                if !(lone_wheel_patch.is_finite() && lone_wheel_patch > 0.0) {
                    return Err(ContactError::PointContact { wheels: 1 });
                }
                Ok(Pressure {
                    model,
                    width,
                    length: lone_wheel_patch,
                    coefficients: [load / (width * lone_wheel_patch), 0.0, 0.0],
                    wheel_force: *load,
                    wheel_moment: 0.0,
                })
            }
            _ => Pressure::from_wheels(model, width, wheels),
        }
    }

    /// Pressure at x (m from the midpoint), Pa.
    pub fn at(&self, x: f64) -> f64 {
        let [c0, c1, c2] = self.coefficients;
        c0 + x * (c1 + x * c2)
    }

    /// ∫ b p dx over the contact, N: equals the wheels' force.
    pub fn force(&self) -> f64 {
        let [c0, _, c2] = self.coefficients;
        let l = self.length;
        self.width * (c0 * l + c2 * l.powi(3) / 12.0)
    }

    /// ∫ b p x dx over the contact, N·m: equals the wheels' moment.
    pub fn moment(&self) -> f64 {
        self.width * self.coefficients[1] * self.length.powi(3) / 12.0
    }

    /// Smallest pressure over the contact and where it is: (x m, p Pa).
    pub fn minimum(&self) -> (f64, f64) {
        let half = 0.5 * self.length;
        let [_, c1, c2] = self.coefficients;
        let mut candidates = vec![-half, half];
        if c2 > 0.0 {
            let vertex = -c1 / (2.0 * c2);
            if vertex.abs() < half {
                candidates.push(vertex);
            }
        }
        candidates
            .into_iter()
            .map(|x| (x, self.at(x)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0.0, self.at(0.0)))
    }

    /// Whether the distribution goes below zero anywhere on the contact (not physical:
    /// the ground cannot pull). Reported, never clipped.
    pub fn goes_negative(&self) -> bool {
        self.minimum().1 < 0.0
    }

    /// `points` samples (x, p) evenly from front (x = +L/2) to back.
    pub fn samples(&self, points: usize) -> Vec<(f64, f64)> {
        let half = 0.5 * self.length;
        let count = points.max(2);
        (0..count)
            .map(|i| {
                let x = half - self.length * i as f64 / (count - 1) as f64;
                (x, self.at(x))
            })
            .collect()
    }
}

/// Janosi–Wong shear stress factor sign(J) (1 − e^{−|J|/K}) for shear displacement J (m).
fn shear_factor(displacement: f64, shear_modulus: f64) -> f64 {
    displacement.signum() * -(-displacement.abs() / shear_modulus).exp_m1()
}

/// Shear traction of one track, N (positive forward): ∫ b μ p(x) sign(J)(1 − e^{−|J|/K}) dx
/// with J(x) = (L/2 − x)·slip, by Gauss–Legendre quadrature on `rule`. Slip i = 1 −
/// v/(r_d ω): positive driving, negative braking.
pub fn shear_traction(
    pressure: &Pressure,
    slip: f64,
    ground: &Ground,
    rule: &GaussLegendre,
) -> f64 {
    over_contact(pressure, ground, rule, |p, arm| {
        p * shear_factor(arm * slip, ground.shear_displacement)
    })
}

/// ∂[`shear_traction`]/∂slip, N per unit slip: ∫ b μ p(x) (L/2 − x)/K e^{−|J|/K} dx, never
/// negative (the traction grows with the slip), by the same quadrature.
pub fn shear_traction_slope(
    pressure: &Pressure,
    slip: f64,
    ground: &Ground,
    rule: &GaussLegendre,
) -> f64 {
    let k = ground.shear_displacement;
    over_contact(pressure, ground, rule, |p, arm| {
        p * arm / k * (-(arm * slip).abs() / k).exp()
    })
}

/// b μ ∫ f(p(x), L/2 − x) dx over the contact, on `rule`: `f` of the pressure and of the
/// distance from the contact's front end, where the shear displacement starts.
fn over_contact(
    pressure: &Pressure,
    ground: &Ground,
    rule: &GaussLegendre,
    f: impl Fn(f64, f64) -> f64,
) -> f64 {
    let half = 0.5 * pressure.length;
    let integral = rule.integrate(-half, half, |x| f(pressure.at(x), half - x));
    pressure.width * ground.friction_coefficient * integral
}

/// Closed form of [`shear_traction`] for uniform pressure carrying `force` (N) over
/// `length` (m): μ F sign(i) [1 − K/(L|i|)(1 − e^{−L|i|/K})].
pub fn uniform_traction(force: f64, length: f64, slip: f64, ground: &Ground) -> f64 {
    let k = ground.shear_displacement;
    let reach = length * slip.abs() / k;
    if reach == 0.0 {
        return 0.0;
    }
    // 1 − (1 − e^{−y})/y, written to stay accurate for small y.
    let fraction = 1.0 + (-reach).exp_m1() / reach;
    ground.friction_coefficient * force * slip.signum() * fraction
}

/// External (ground) rolling resistance of one track, N: f_r F_z.
pub fn external_resistance(force: f64, track: &Track) -> f64 {
    track.external_resistance_fr * force
}

/// Drive-sprocket torque of one track, N·m (eq 46): r_d [F_J + Σq (f0 + fs v)] + I_s ω̇ +
/// n I_w ω̇_w with ω̇_w = r_d ω̇ / r: the shear traction, the internal rolling resistance
/// of the loaded wheels, and the inertia of sprocket and road wheels.
pub fn sprocket_torque(
    track: &Track,
    traction: f64,
    wheel_force: f64,
    wheels: usize,
    speed: f64,
    sprocket_acceleration: f64,
) -> f64 {
    let internal =
        wheel_force * (track.internal_resistance_f0 + track.internal_resistance_fs * speed);
    let wheel_acceleration =
        track.sprocket_radius * sprocket_acceleration / track.road_wheel_radius;
    track.sprocket_radius * (traction + internal)
        + track.sprocket_inertia * sprocket_acceleration
        + wheels as f64 * track.road_wheel_inertia * wheel_acceleration
}

#[cfg(test)]
mod tests;

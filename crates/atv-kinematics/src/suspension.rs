//! Torsion-bar trailing-arm suspension (paper eq 1–3, docs/model.md, "Torsion-bar suspension").
//!
//! Arm angles θ are measured from the **ground** horizontal, wheel hanging below its pivot;
//! relative to the unit's pivot line the arm stands at θ − η. The bar is unloaded at
//! θ0 + η and the bump stop is at θx + η. Between them the wheel load is the bar's torque
//! over the arm's horizontal lever: q = k_t (θ0 + η − θ) / (r_b cos θ).

use std::f64::consts::FRAC_PI_2;

use atv_vehicle::{Suspension, Unit};

use crate::KinematicsError;

/// The suspension of one road wheel, as the equilibrium needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorsionBar {
    /// Arm length, m (r_b).
    pub arm_length: f64,
    /// Stiffness, N·m/rad (k_t).
    pub stiffness: f64,
    /// Unloaded arm angle relative to the pivot line, rad (θ0).
    pub free_angle: f64,
    /// Bump-stop arm angle relative to the pivot line, rad (θx).
    pub stop_angle: f64,
}

/// Where a wheel's arm sits for a given pivot height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArmState {
    /// The pivot is too high for the wheel to reach the ground: the arm hangs unloaded at
    /// θ0 + η.
    Free {
        /// Arm angle from the ground, rad.
        arm_angle: f64,
    },
    /// The wheel is on the ground and the bar carries it.
    Loaded {
        /// Arm angle from the ground, rad.
        arm_angle: f64,
        /// Wheel load from the bar, N (≥ 0).
        load: f64,
    },
    /// Keeping the wheel above ground would push the arm past its stop: the wheel belongs
    /// in the stop set, where it sits at θx + η and the stop adds a reaction.
    PastStop {
        /// The stop's arm angle from the ground, rad.
        arm_angle: f64,
        /// The bar's share of the load at the stop, N.
        spring_load: f64,
    },
}

impl ArmState {
    /// The arm angle from the ground, rad.
    pub fn arm_angle(&self) -> f64 {
        match *self {
            ArmState::Free { arm_angle }
            | ArmState::Loaded { arm_angle, .. }
            | ArmState::PastStop { arm_angle, .. } => arm_angle,
        }
    }
}

impl TorsionBar {
    /// The bar of every wheel of `unit`.
    pub fn of(unit: &Unit) -> TorsionBar {
        let Suspension {
            arm_length,
            torsion_stiffness,
            bump_stop_angle,
            free_arm_angle,
            ..
        } = unit.suspension;
        TorsionBar {
            arm_length,
            stiffness: torsion_stiffness,
            free_angle: free_arm_angle,
            stop_angle: bump_stop_angle,
        }
    }

    /// Arm angle from the ground at which the bar is unloaded, for unit pitch η (rad).
    pub fn free_arm_angle(&self, pitch: f64) -> f64 {
        self.free_angle + pitch
    }

    /// Arm angle from the ground at the bump stop, for unit pitch η (rad).
    pub fn stop_arm_angle(&self, pitch: f64) -> f64 {
        self.stop_angle + pitch
    }

    /// Wheel load (N) from the bar at arm angle θ for unit pitch η (eq 3).
    pub fn load(&self, pitch: f64, arm_angle: f64) -> f64 {
        self.stiffness * (self.free_angle + pitch - arm_angle) / (self.arm_length * arm_angle.cos())
    }

    /// The bar on a unit pitched `pitch` (rad): the free and stop angles' trigonometry,
    /// computed once for every wheel of the unit; `None` where the trailing-arm model no
    /// longer applies to any wheel (the stop angle at or beyond −90°, the arm pointing up
    /// from its pivot). A free angle past +90° is allowed: a wheel that hangs clear of the
    /// ground there is fine ([`ArmKind::Free`]), only one that would have to touch it is
    /// outside the model ([`ArmKind::PastVertical`]) — a unit nosed far up in the air.
    pub fn pitched(&self, pitch: f64) -> Option<PitchedBar> {
        let free = self.free_arm_angle(pitch);
        let stop = self.stop_arm_angle(pitch);
        if !(stop > -FRAC_PI_2 && free.is_finite()) {
            return None;
        }
        let (free_sin, free_cos) = free.sin_cos();
        let (stop_sin, stop_cos) = stop.sin_cos();
        Some(PitchedBar {
            bar: *self,
            free_angle: free,
            free_sin,
            free_cos,
            stop_angle: stop,
            stop_sin,
            stop_cos,
            // At the stop the arm turns with the body (θ = θx + η), so only cos θ changes
            // with the pitch: q = k (θ0 − θx) / (r_b cos(θx + η)).
            stop_load: self.stiffness * (self.free_angle - self.stop_angle)
                / (self.arm_length * stop_cos),
            stop_dload_dpitch: self.stiffness * (self.free_angle - self.stop_angle) * stop_sin
                / (self.arm_length * stop_cos * stop_cos),
            free_past_vertical: free >= FRAC_PI_2,
        })
    }

    /// The arm's state when its pivot stands `pivot_lift` (m) above the height of a grounded
    /// wheel centre (r + h_t above the ground), for unit pitch η.
    ///
    /// The arm angle follows from sin θ = pivot_lift / r_b. The model's arms carry wheels
    /// between −90° and 90° from the ground; a stop angle past −90°, or a free angle past
    /// +90° with the wheel reaching the ground, is an error rather than a silently mirrored
    /// arm.
    pub fn arm_state(&self, pitch: f64, pivot_lift: f64) -> Result<ArmState, KinematicsError> {
        let out_of_reach = KinematicsError::ArmOutOfReach {
            pitch,
            free_arm_angle: self.free_arm_angle(pitch),
            stop_arm_angle: self.stop_arm_angle(pitch),
        };
        let pitched = self.pitched(pitch).ok_or(out_of_reach)?;
        let arm = pitched.arm(pivot_lift / self.arm_length);
        Ok(match arm.kind {
            ArmKind::PastVertical => return Err(out_of_reach),
            ArmKind::Free => ArmState::Free {
                arm_angle: arm.angle,
            },
            ArmKind::Loaded => ArmState::Loaded {
                arm_angle: arm.angle,
                load: arm.load,
            },
            ArmKind::PastStop => ArmState::PastStop {
                arm_angle: arm.angle,
                spring_load: arm.load,
            },
        })
    }
}

/// Which part of the arm law applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArmKind {
    /// Hanging unloaded at θ0 + η.
    Free,
    /// On the ground, carried by the bar.
    Loaded,
    /// Held at the stop θx + η (the wheel belongs in the stop set).
    PastStop,
    /// The free angle is past the vertical and the wheel would have to rise to reach the
    /// ground: beyond the trailing-arm model (the bar would pull the wheel up).
    PastVertical,
}

/// `free`, `loaded`, `past-stop` or `past-vertical`.
impl std::fmt::Display for ArmKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ArmKind::Free => "free",
            ArmKind::Loaded => "loaded",
            ArmKind::PastStop => "past-stop",
            ArmKind::PastVertical => "past-vertical",
        })
    }
}

/// A torsion bar on a unit at one pitch: what every wheel of the unit shares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchedBar {
    bar: TorsionBar,
    free_angle: f64,
    free_sin: f64,
    free_cos: f64,
    stop_angle: f64,
    stop_sin: f64,
    stop_cos: f64,
    stop_load: f64,
    stop_dload_dpitch: f64,
    free_past_vertical: bool,
}

/// One arm evaluated by the bar law, with the derivatives an equilibrium solver needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arm {
    /// Free, loaded or at the stop.
    pub kind: ArmKind,
    /// Arm angle from the ground θ, rad.
    pub angle: f64,
    /// sin θ.
    pub sin: f64,
    /// cos θ.
    pub cos: f64,
    /// Bar load, N (0 when free; at the stop, the bar's share without any stop reaction).
    pub load: f64,
    /// ∂θ/∂η and ∂θ/∂u at fixed u = sin of the pivot reach, resp. fixed η.
    pub dangle: (f64, f64),
    /// ∂q/∂η and ∂q/∂u.
    pub dload: (f64, f64),
}

impl PitchedBar {
    /// sin(θx + η): a pivot reach below this pushes the arm past its stop.
    pub fn stop_reach(&self) -> f64 {
        self.stop_sin
    }

    /// (sin, cos) of the hanging arm's angle θ0 + η.
    pub fn free_sin_cos(&self) -> (f64, f64) {
        (self.free_sin, self.free_cos)
    }

    /// (sin, cos) of the arm's angle at its stop, θx + η.
    pub fn stop_sin_cos(&self) -> (f64, f64) {
        (self.stop_sin, self.stop_cos)
    }

    /// The hanging arm's angle θ0 + η and the stop angle θx + η, rad.
    pub fn angle_range(&self) -> (f64, f64) {
        (self.stop_angle, self.free_angle)
    }

    /// The arm of a wheel whose pivot stands `reach` · r_b above a grounded wheel centre.
    pub fn arm(&self, reach: f64) -> Arm {
        if reach >= self.free_sin {
            Arm {
                kind: ArmKind::Free,
                angle: self.free_angle,
                sin: self.free_sin,
                cos: self.free_cos,
                load: 0.0,
                dangle: (1.0, 0.0),
                dload: (0.0, 0.0),
            }
        } else if self.free_past_vertical {
            Arm {
                kind: ArmKind::PastVertical,
                ..self.at_stop()
            }
        } else if reach < self.stop_sin {
            self.at_stop()
        } else {
            let TorsionBar {
                arm_length,
                stiffness,
                ..
            } = self.bar;
            let angle = reach.asin();
            // cos θ from sin θ = reach saves a trigonometric call per wheel.
            let cos = (1.0 - reach * reach).sqrt();
            let twist = self.free_angle - angle;
            // q = k (θ0 + η − θ) / (r_b cos θ): explicit in η, and through θ(u).
            let dq_dangle = stiffness * (-cos + twist * reach) / (arm_length * cos * cos);
            Arm {
                kind: ArmKind::Loaded,
                angle,
                sin: reach,
                cos,
                load: stiffness * twist / (arm_length * cos),
                dangle: (0.0, 1.0 / cos),
                dload: (stiffness / (arm_length * cos), dq_dangle / cos),
            }
        }
    }

    /// The arm held at its stop, θ = θx + η, whatever the pivot height; past the vertical
    /// when θx + η ≥ 90° (a unit nosed so far up that even its stop cannot carry a wheel).
    pub fn at_stop(&self) -> Arm {
        Arm {
            kind: if self.stop_angle >= FRAC_PI_2 {
                ArmKind::PastVertical
            } else {
                ArmKind::PastStop
            },
            angle: self.stop_angle,
            sin: self.stop_sin,
            cos: self.stop_cos,
            load: self.stop_load,
            dangle: (1.0, 0.0),
            dload: (self.stop_dload_dpitch, 0.0),
        }
    }
}

/// Load on each road wheel (N) when the unit stands level on its own: its weight shared
/// equally by the 2n wheels of both sides.
pub fn static_wheel_load(unit: &Unit, gravity: f64) -> f64 {
    unit.mass * gravity / (2 * unit.road_wheels) as f64
}

//! The actuator limits a plan is held to, gathered once from the vehicle (and the
//! request's what-if overrides), each with the name of the vehicle-file field it comes
//! from so that a report can say which one binds.

use atv_kinematics::mechanism::{CylinderSide, PitchDirection, stroke_speed_limit};
use atv_vehicle::Vehicle;

/// One actuator limit, named as the vehicle file (or the request) gives it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Limit {
    /// A cylinder's stroke speed in one direction (chain-order index).
    StrokeSpeed {
        /// Cylinder in chain order: joint k front is 2k, joint k rear 2k + 1.
        cylinder: usize,
        /// Extending ([`PitchDirection::Down`]) or retracting ([`PitchDirection::Up`]).
        direction: PitchDirection,
        /// Which field gives it: the pump flow (through the working area) rather than
        /// `max_speed_mm_s`.
        by_pump_flow: bool,
        /// The request's `max_stroke_rate` in place of the vehicle file's.
        from_request: bool,
    },
    /// The sprocket speed (unit index of the smallest limit).
    SprocketSpeed {
        /// Unit.
        unit: usize,
    },
    /// The sprocket acceleration (unit index of the smallest limit).
    SprocketAcceleration {
        /// Unit (`None`: the request's `max_sprocket_acceleration`).
        unit: Option<usize>,
    },
    /// A unit's sprocket torque.
    SprocketTorque {
        /// Unit.
        unit: usize,
    },
    /// A unit's motor power.
    MotorPower {
        /// Unit.
        unit: usize,
    },
    /// The crossing time asked for: the speed every phase cruises at (not an actuator).
    TimeTarget,
    /// The drive model's fastest speed, `atv_dynamics::drive::MAX_SPEED` (nothing else
    /// bounds the speed there).
    ModelSpeed,
}

/// The limit's [`Limit::describe`].
impl std::fmt::Display for Limit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe())
    }
}

impl Limit {
    /// The limit as a field path of the vehicle file (or the flag it came from), e.g.
    /// `joints[0].front_cylinder.max_speed_mm_s (extending)`.
    pub fn describe(&self) -> String {
        match *self {
            Limit::StrokeSpeed {
                cylinder,
                direction,
                by_pump_flow,
                from_request,
            } => {
                let way = match direction {
                    PitchDirection::Down => "extending",
                    PitchDirection::Up => "retracting",
                };
                if from_request {
                    return format!("the stroke-rate limit on every cylinder ({way})");
                }
                let side = if cylinder % 2 == 0 { "front" } else { "rear" };
                let field = if by_pump_flow {
                    "pump_flow_l_min"
                } else {
                    "max_speed_mm_s"
                };
                format!("joints[{}].{side}_cylinder.{field} ({way})", cylinder / 2)
            }
            Limit::SprocketSpeed { unit } => format!("units[{unit}].max_sprocket_speed_rad_s"),
            Limit::SprocketAcceleration { unit: Some(unit) } => {
                format!("units[{unit}].max_sprocket_accel_rad_s2")
            }
            Limit::SprocketAcceleration { unit: None } => {
                "the sprocket-acceleration limit".to_string()
            }
            Limit::SprocketTorque { unit } => format!("units[{unit}].max_sprocket_torque_n_m"),
            Limit::MotorPower { unit } => format!("units[{unit}].max_motor_power_w"),
            Limit::TimeTarget => "the crossing time asked for".to_string(),
            Limit::ModelSpeed => format!(
                "the drive model's speed range ({} m/s)",
                atv_dynamics::drive::MAX_SPEED
            ),
        }
    }
}

/// A limit's value with its name.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// The value (SI: m/s, rad/s, rad/s², N·m, W).
    pub value: f64,
    /// Where it comes from.
    pub limit: Limit,
}

/// Every limit a plan is held to; `None` where none is given.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Per cylinder in chain order: (extending, retracting) stroke speed, m/s.
    pub stroke_speeds: Vec<(Option<Bound>, Option<Bound>)>,
    /// Sprocket speed, rad/s: every sprocket turns at one ω, so the smallest unit limit.
    pub sprocket_speed: Option<Bound>,
    /// |Sprocket acceleration|, rad/s²: the smallest unit limit.
    pub sprocket_acceleration: Option<Bound>,
    /// Per unit: |torque| on each sprocket, N·m.
    pub sprocket_torques: Vec<Option<Bound>>,
    /// Per unit: |power| of its drive (both sprockets), W.
    pub motor_powers: Vec<Option<Bound>>,
}

fn smallest(bounds: impl Iterator<Item = Bound>) -> Option<Bound> {
    bounds.min_by(|a, b| a.value.total_cmp(&b.value))
}

impl Limits {
    /// The vehicle's limits; `stroke_rate` (m/s, every cylinder, both directions) and
    /// `sprocket_acceleration` (rad/s²), when given, replace the vehicle's.
    pub fn of(
        vehicle: &Vehicle,
        stroke_rate: Option<f64>,
        sprocket_acceleration: Option<f64>,
    ) -> Limits {
        let stroke_speeds = vehicle
            .joints()
            .iter()
            .enumerate()
            .flat_map(|(k, joint)| {
                CylinderSide::BOTH
                    .into_iter()
                    .enumerate()
                    .map(move |(side, which)| {
                        let cylinder = which.of(joint);
                        let cylinder_index = 2 * k + side;
                        let bound = |direction| {
                            if let Some(value) = stroke_rate {
                                return Some(Bound {
                                    value,
                                    limit: Limit::StrokeSpeed {
                                        cylinder: cylinder_index,
                                        direction,
                                        by_pump_flow: false,
                                        from_request: true,
                                    },
                                });
                            }
                            stroke_speed_limit(joint, cylinder, direction).map(|value| Bound {
                                value,
                                limit: Limit::StrokeSpeed {
                                    cylinder: cylinder_index,
                                    direction,
                                    // The pump binds when the file's own speed is absent or
                                    // faster.
                                    by_pump_flow: cylinder.max_speed.is_none_or(|s| s > value),
                                    from_request: false,
                                },
                            })
                        };
                        (bound(PitchDirection::Down), bound(PitchDirection::Up))
                    })
            })
            .collect();
        let units = vehicle.units();
        let per_unit = |pick: fn(&atv_vehicle::DriveLimits) -> Option<f64>,
                        limit: fn(usize) -> Limit| {
            units
                .iter()
                .enumerate()
                .map(|(u, unit)| {
                    pick(&unit.drive_limits).map(|value| Bound {
                        value,
                        limit: limit(u),
                    })
                })
                .collect::<Vec<_>>()
        };
        let sprocket_acceleration = match sprocket_acceleration {
            Some(value) => Some(Bound {
                value,
                limit: Limit::SprocketAcceleration { unit: None },
            }),
            None => smallest(
                per_unit(
                    |d| d.max_sprocket_acceleration,
                    |unit| Limit::SprocketAcceleration { unit: Some(unit) },
                )
                .into_iter()
                .flatten(),
            ),
        };
        Limits {
            stroke_speeds,
            sprocket_speed: smallest(
                per_unit(
                    |d| d.max_sprocket_speed,
                    |unit| Limit::SprocketSpeed { unit },
                )
                .into_iter()
                .flatten(),
            ),
            sprocket_acceleration,
            sprocket_torques: per_unit(
                |d| d.max_sprocket_torque,
                |unit| Limit::SprocketTorque { unit },
            ),
            motor_powers: per_unit(|d| d.max_motor_power, |unit| Limit::MotorPower { unit }),
        }
    }

    /// The stroke-speed bound of a cylinder moving at `rate` (m/s, > 0 extends).
    pub fn stroke_speed(&self, cylinder: usize, rate: f64) -> Option<Bound> {
        let (extend, retract) = self.stroke_speeds[cylinder];
        if rate > 0.0 { extend } else { retract }
    }

    /// Whether any torque or power limit is given (the driving equilibrium is then
    /// needed to plan, not only to check).
    pub fn drive_limited(&self) -> bool {
        self.sprocket_torques
            .iter()
            .chain(&self.motor_powers)
            .any(Option::is_some)
    }
}

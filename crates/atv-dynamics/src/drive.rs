//! Driving at a steady speed and acceleration (paper eq 46–51, MODEL.md §7).
//!
//! Both units' sprockets turn at the same ω, so both tracks share one slip
//! i = 1 − v/(r_d ω). Each track's shear traction follows from its pressure distribution
//! (linear or quadratic, from its wheel loads) and the slip; the ground balance
//! Σ 2F_J = Σ 2 f_r F_z + Σ m a fixes the slip. The joint then carries what one unit's
//! traction cannot: F_A1x = m1 a − 2(F_1J − F_1f) on the front unit (< 0: the front unit
//! pulls the rear, > 0: the rear pushes the front).
//!
//! Three mechanism modes:
//! - **active**: strokes held; the vehicle is rigid, its wheel loads balance weight and
//!   the inertia moment Σ m a h, and the slip and joint forces follow;
//! - **locked**: the same with the mechanism angles held at zero (no inter-unit angle);
//! - **compliant**: the cylinders float (M_A1 = M_A2 = 0): the link angle, height, both
//!   mechanism angles and the slip are solved together by Newton (faer), the link then
//!   carrying force only along its axis.

use atv_contact::{
    GaussLegendre, Pressure, PressureModel, external_resistance, shear_traction, sprocket_torque,
};
use atv_kinematics::mechanism::stroke_for_mechanism_angle;
use atv_kinematics::{CylinderSide, KinematicsError, MechanismState};
use atv_vehicle::Vehicle;
use faer::{Col, Mat};
use thiserror::Error;

use crate::assembly::{ArmMode, Assembly, WheelId};
use crate::linear::solve_dense;
use crate::statics::{SolveError, StaticSolver, UnitAttitude, unit_attitudes};

/// A joint force this small (N) is round-off, not a push or a pull.
const NEGLIGIBLE_FORCE: f64 = 1e-6;

/// Gauss–Legendre nodes over each contact: the integrand is smooth (a quadratic times an
/// exponential), so 24 nodes are exact to round-off.
const QUADRATURE_POINTS: usize = 24;

/// How the pitch mechanism behaves while driving.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DriveMode {
    /// Cylinders held at these stroke changes (m).
    Active {
        /// Front cylinder stroke change, m.
        front_stroke_change: f64,
        /// Rear cylinder stroke change, m.
        rear_stroke_change: f64,
    },
    /// Mechanism locked with no inter-unit angle (η_A1 = η_A2 = 0).
    Locked,
    /// Cylinders floating: no pitch moment at either hitch.
    Compliant,
}

impl DriveMode {
    /// Short name for output.
    pub fn name(&self) -> &'static str {
        match self {
            DriveMode::Active { .. } => "active",
            DriveMode::Locked => "locked",
            DriveMode::Compliant => "compliant",
        }
    }
}

/// The driving condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveCondition {
    /// Front-unit speed, m/s (> 0).
    pub speed: f64,
    /// Longitudinal acceleration, m/s² (< 0 brakes).
    pub acceleration: f64,
    /// Pressure law under each track.
    pub pressure: PressureModel,
}

/// Why a driving state could not be found.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DriveError {
    /// A speed or acceleration that is not a number, or a speed ≤ 0.
    #[error("{what}")]
    BadCondition {
        /// What is wrong.
        what: String,
    },
    /// A stroke out of range (active mode, or the strokes a mode needs).
    #[error(transparent)]
    Stroke(#[from] KinematicsError),
    /// The attitude could not be solved.
    #[error(transparent)]
    Attitude(#[from] SolveError),
    /// The ground cannot give the traction the condition needs.
    #[error(
        "the tracks would need {needed:.1} N of traction, but the ground gives at most {available:.1} N at any slip"
    )]
    TractionLimit {
        /// Total traction needed, N (signed).
        needed: f64,
        /// The most the ground gives in that direction, N (signed).
        available: f64,
    },
    /// The compliant equilibrium did not converge.
    #[error("no compliant-mode equilibrium: {reason}; best scaled residual {residual:.3e}")]
    NoEquilibrium {
        /// What went wrong.
        reason: String,
        /// Largest scaled residual at the best iterate.
        residual: f64,
    },
}

/// One unit's track (one side) while driving.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackDrive {
    /// Vertical load of the track side, N (Σq).
    pub wheel_force: f64,
    /// The pressure distribution, or `None` with fewer than two grounded wheels.
    pub pressure: Option<Pressure>,
    /// Shear traction, N (F_J, per track).
    pub traction: f64,
    /// External rolling resistance, N (F_f = f_r F_z, per track).
    pub external_resistance: f64,
    /// log10(q_1 / q_n) of the first and last wheel; `None` when either carries nothing.
    pub load_nonuniformity: Option<f64>,
    /// Sprocket torque, N·m (per track).
    pub sprocket_torque: f64,
}

/// The vehicle driving.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveState {
    /// The mode.
    pub mode: DriveMode,
    /// The condition.
    pub condition: DriveCondition,
    /// Mechanism angles η_A1, η_A2, rad.
    pub mechanism_angles: [f64; 2],
    /// Stroke changes giving them, m (front, rear).
    pub stroke_changes: [f64; 2],
    /// Link angle η_A, rad.
    pub link_angle: f64,
    /// Front and rear unit: pitch, wheels, key points.
    pub units: [UnitAttitude; 2],
    /// Front and rear track.
    pub tracks: [TrackDrive; 2],
    /// Common slip i = 1 − v/(r_d ω).
    pub slip: f64,
    /// Sprocket speed ω, rad/s.
    pub sprocket_speed: f64,
    /// Sprocket acceleration ω̇, rad/s².
    pub sprocket_acceleration: f64,
    /// Longitudinal joint force on the front unit, N (F_A1x; < 0 front pulls, > 0 rear pushes).
    pub coupling_force_x: f64,
    /// Vertical joint force, N (F_A1z = 2Σq_1 − m1 g; > 0 rear transfers load to front).
    pub coupling_force_z: f64,
    /// Nose-up moment of the mechanism on the front unit, N·m (M_A1).
    pub pitch_moment_front: f64,
    /// Nose-down moment of the mechanism on the rear unit, N·m (M_A2).
    pub pitch_moment_rear: f64,
    /// M_A1 − M_A2 − l_A (F_A1z cos η_A + F_A1x sin η_A), N·m: zero for a massless link.
    pub link_balance: f64,
    /// Σ 2(F_J − F_f) − Σ m a, N: zero when the slip is right.
    pub ground_balance: f64,
}

impl DriveState {
    /// Front-unit pitch η1, rad.
    pub fn front_pitch(&self) -> f64 {
        self.units[0].pitch
    }
    /// Rear-unit pitch η2, rad.
    pub fn rear_pitch(&self) -> f64 {
        self.units[1].pitch
    }
}

/// What the tracks of an attitude give at a slip.
struct Tracks {
    pressures: [Option<Pressure>; 2],
    forces: [f64; 2],
}

impl Tracks {
    fn of(vehicle: &Vehicle, units: &[UnitAttitude; 2], model: PressureModel) -> Tracks {
        let width = vehicle.track().width;
        let pressures = [0, 1].map(|u| {
            let grounded = units[u].grounded_wheels();
            Pressure::from_wheels(model, width, &grounded).ok()
        });
        Tracks {
            pressures,
            forces: [units[0].track_load, units[1].track_load],
        }
    }

    fn traction(&self, vehicle: &Vehicle, rule: &GaussLegendre, slip: f64) -> [f64; 2] {
        [0, 1].map(|u| {
            self.pressures[u]
                .as_ref()
                .map_or(0.0, |p| shear_traction(p, slip, vehicle.ground(), rule))
        })
    }

    /// Σ 2(F_J − F_f) − Σ m a: the ground balance at a slip.
    fn surplus(
        &self,
        vehicle: &Vehicle,
        rule: &GaussLegendre,
        slip: f64,
        acceleration: f64,
    ) -> f64 {
        let traction = self.traction(vehicle, rule, slip);
        let track = vehicle.track();
        (0..2)
            .map(|u| 2.0 * (traction[u] - external_resistance(self.forces[u], track)))
            .sum::<f64>()
            - vehicle.mass() * acceleration
    }
}

/// The slip at which the ground balance holds (traction grows with the slip).
fn balancing_slip(
    vehicle: &Vehicle,
    tracks: &Tracks,
    rule: &GaussLegendre,
    acceleration: f64,
) -> Result<f64, DriveError> {
    let surplus = |slip: f64| tracks.surplus(vehicle, rule, slip, acceleration);
    // Slip runs from −∞ (locked braking) to 1 (spinning in place); these bounds are past
    // any traction the shear law can still add.
    let (mut low, mut high) = (-50.0, 0.999_999);
    let (g_low, g_high) = (surplus(low), surplus(high));
    if g_high < 0.0 || g_low > 0.0 {
        let needed = vehicle.mass() * acceleration
            + (0..2)
                .map(|u| 2.0 * external_resistance(tracks.forces[u], vehicle.track()))
                .sum::<f64>();
        let available = if g_high < 0.0 {
            needed + g_high
        } else {
            needed + g_low
        };
        return Err(DriveError::TractionLimit { needed, available });
    }
    let mut g_a = g_low;
    for _ in 0..200 {
        let mid = 0.5 * (low + high);
        let g = surplus(mid);
        if g == 0.0 || high - low < 1e-15 {
            return Ok(mid);
        }
        if (g < 0.0) == (g_a < 0.0) {
            low = mid;
            g_a = g;
        } else {
            high = mid;
        }
    }
    Ok(0.5 * (low + high))
}

/// The joint forces and moments from both units' loads, tractions and the acceleration.
struct JointLoads {
    coupling_force_x: f64,
    coupling_force_z: f64,
    pitch_moment_front: f64,
    pitch_moment_rear: f64,
}

fn joint_loads(
    vehicle: &Vehicle,
    units: &[UnitAttitude; 2],
    traction: [f64; 2],
    acceleration: f64,
) -> JointLoads {
    let g = vehicle.gravity();
    let track = vehicle.track();
    let net = [0, 1].map(|u| traction[u] - external_resistance(units[u].track_load, track));
    // About each unit's hitch: wheel loads at the wheel centres' X, weight at the centre
    // of mass, ground shear at ground level (lever = hitch height), inertia −m a at the
    // centre of mass (lever = its height above the hitch).
    let about_hitch = |u: usize| -> f64 {
        let unit = &units[u];
        let mass = vehicle.units()[u].mass;
        let hitch = unit.hitch;
        let wheels: f64 = unit
            .wheels
            .iter()
            .map(|w| 2.0 * w.load * (w.centre.x - hitch.x))
            .sum();
        mass * g * (unit.centre_of_mass.x - hitch.x)
            - wheels
            - 2.0 * net[u] * hitch.y
            - mass * acceleration * (unit.centre_of_mass.y - hitch.y)
    };
    let front_mass = vehicle.front().mass;
    JointLoads {
        coupling_force_x: front_mass * acceleration - 2.0 * net[0],
        coupling_force_z: 2.0 * units[0].track_load - front_mass * g,
        pitch_moment_front: about_hitch(0),
        pitch_moment_rear: -about_hitch(1),
    }
}

fn nonuniformity(unit: &UnitAttitude) -> Option<f64> {
    let first = unit.wheels.first()?.load;
    let last = unit.wheels.last()?.load;
    (first > 0.0 && last > 0.0).then(|| (first / last).log10())
}

fn check(condition: &DriveCondition) -> Result<(), DriveError> {
    if !(condition.speed.is_finite() && condition.speed > 0.0) {
        return Err(DriveError::BadCondition {
            what: format!("speed {} m/s: must be a number > 0", condition.speed),
        });
    }
    if !condition.acceleration.is_finite() {
        return Err(DriveError::BadCondition {
            what: format!(
                "acceleration {} m/s²: must be a finite number",
                condition.acceleration
            ),
        });
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn finish(
    vehicle: &Vehicle,
    mode: DriveMode,
    condition: DriveCondition,
    mechanism_angles: [f64; 2],
    link_angle: f64,
    units: [UnitAttitude; 2],
    tracks: &Tracks,
    rule: &GaussLegendre,
    slip: f64,
) -> DriveState {
    let track = vehicle.track();
    let traction = tracks.traction(vehicle, rule, slip);
    let loads = joint_loads(vehicle, &units, traction, condition.acceleration);
    let joint = vehicle.joint();
    let sprocket_speed = condition.speed / (track.sprocket_radius * (1.0 - slip));
    // Steady acceleration at constant slip: ω̇ = a / (r_d (1 − i)).
    let sprocket_acceleration = condition.acceleration / (track.sprocket_radius * (1.0 - slip));
    let stroke_changes = [CylinderSide::Front, CylinderSide::Rear].map(|side| {
        let cylinder = side.of(joint);
        let index = usize::from(side == CylinderSide::Rear);
        stroke_for_mechanism_angle(cylinder, mechanism_angles[index]) - cylinder.neutral_stroke()
    });
    let tracks_out = [0, 1].map(|u| {
        let unit = &units[u];
        TrackDrive {
            wheel_force: unit.track_load,
            pressure: tracks.pressures[u],
            traction: traction[u],
            external_resistance: external_resistance(unit.track_load, track),
            load_nonuniformity: nonuniformity(unit),
            sprocket_torque: sprocket_torque(
                track,
                traction[u],
                unit.track_load,
                unit.wheels.len(),
                condition.speed,
                sprocket_acceleration,
            ),
        }
    });
    let link_balance = loads.pitch_moment_front
        - loads.pitch_moment_rear
        - joint.link_length
            * (loads.coupling_force_z * link_angle.cos()
                + loads.coupling_force_x * link_angle.sin());
    DriveState {
        mode,
        condition,
        mechanism_angles,
        stroke_changes,
        link_angle,
        ground_balance: tracks.surplus(vehicle, rule, slip, condition.acceleration),
        units,
        tracks: tracks_out,
        slip,
        sprocket_speed,
        sprocket_acceleration,
        coupling_force_x: loads.coupling_force_x,
        coupling_force_z: loads.coupling_force_z,
        pitch_moment_front: loads.pitch_moment_front,
        pitch_moment_rear: loads.pitch_moment_rear,
        link_balance,
    }
}

/// Solves the driving state of `vehicle` in `mode` under `condition`.
pub fn solve_drive(
    vehicle: &Vehicle,
    mode: DriveMode,
    condition: DriveCondition,
) -> Result<DriveState, DriveError> {
    check(&condition)?;
    let rule = GaussLegendre::new(QUADRATURE_POINTS);
    let joint = vehicle.joint();
    let rigid = |front: f64, rear: f64| -> Result<DriveState, DriveError> {
        let mechanism = MechanismState::at(joint, front, rear)?;
        let attitude =
            StaticSolver::with_acceleration(vehicle, condition.acceleration).solve(front, rear)?;
        let tracks = Tracks::of(vehicle, &attitude.units, condition.pressure);
        let slip = balancing_slip(vehicle, &tracks, &rule, condition.acceleration)?;
        let angles = [
            mechanism.front.mechanism_angle,
            mechanism.rear.mechanism_angle,
        ];
        Ok(finish(
            vehicle,
            mode,
            condition,
            angles,
            attitude.link_angle,
            attitude.units,
            &tracks,
            &rule,
            slip,
        ))
    };
    match mode {
        DriveMode::Active {
            front_stroke_change,
            rear_stroke_change,
        } => rigid(front_stroke_change, rear_stroke_change),
        DriveMode::Locked => {
            let (front, rear) = locked_stroke_changes(vehicle);
            rigid(front, rear)
        }
        DriveMode::Compliant => {
            let (front, rear) = locked_stroke_changes(vehicle);
            let start = rigid(front, rear)?;
            let locked_start = [
                start.link_angle,
                start.units[0].hitch.y,
                0.0,
                0.0,
                start.slip,
            ];
            match compliant(vehicle, condition, &rule, locked_start) {
                Ok(state) => Ok(state),
                // From the locked attitude the floating units may have far to go (the
                // link tilts ~4° per m/s²); walk the acceleration up from zero instead.
                Err(first) => {
                    let mut x = locked_start;
                    let steps = 8;
                    let mut last = None;
                    for k in 0..=steps {
                        let step = DriveCondition {
                            acceleration: condition.acceleration * k as f64 / steps as f64,
                            ..condition
                        };
                        match compliant(vehicle, step, &rule, x) {
                            Ok(state) => {
                                x = [
                                    state.link_angle,
                                    state.units[0].hitch.y,
                                    state.mechanism_angles[0],
                                    state.mechanism_angles[1],
                                    state.slip,
                                ];
                                last = Some(state);
                            }
                            Err(_) => return Err(first),
                        }
                    }
                    last.ok_or(first)
                }
            }
        }
    }
}

/// Stroke changes (m) that put both mechanism angles at zero.
pub fn locked_stroke_changes(vehicle: &Vehicle) -> (f64, f64) {
    let joint = vehicle.joint();
    let change = |side: CylinderSide| {
        let cylinder = side.of(joint);
        stroke_for_mechanism_angle(cylinder, 0.0) - cylinder.neutral_stroke()
    };
    (change(CylinderSide::Front), change(CylinderSide::Rear))
}

/// Compliant mode: Newton on (η_A, Z_A, η_A1, η_A2, slip) with a central-difference
/// Jacobian. Equations: vertical force, M_A1 = 0, M_A2 = 0, the link force along the
/// link (F_A1z cos η_A + F_A1x sin η_A = 0), the ground balance.
fn compliant(
    vehicle: &Vehicle,
    condition: DriveCondition,
    rule: &GaussLegendre,
    start: [f64; 5],
) -> Result<DriveState, DriveError> {
    let asm = Assembly::new(vehicle);
    let weight = asm.weight;
    let moment_scale = weight * vehicle.front().pivot_span;
    let scales = [weight, moment_scale, moment_scale, weight, weight];
    let a = condition.acceleration;
    // Residuals, or why there are none at x.
    let residual = |x: &[f64; 5]| -> Result<[f64; 5], String> {
        let pose = asm
            .pose([x[2], x[3]], x[0], x[1])
            .ok_or_else(|| "an arm would pass the vertical".to_string())?;
        for id in asm.wheels() {
            if asm.wheel(&pose, id, false).mode == ArmMode::Penetrating {
                return Err(format!(
                    "wheel {} of the {} unit would reach its bump stop (compliant mode needs every arm free of its stop)",
                    id.wheel + 1,
                    if id.unit == 0 { "front" } else { "rear" }
                ));
            }
        }
        let units = unit_attitudes(&asm, &pose, |_: WheelId| None);
        let tracks = Tracks::of(vehicle, &units, condition.pressure);
        let traction = tracks.traction(vehicle, rule, x[4]);
        let loads = joint_loads(vehicle, &units, traction, a);
        Ok([
            2.0 * (units[0].track_load + units[1].track_load) - weight,
            loads.pitch_moment_front,
            loads.pitch_moment_rear,
            loads.coupling_force_z * x[0].cos() + loads.coupling_force_x * x[0].sin(),
            tracks.surplus(vehicle, rule, x[4], a),
        ])
    };
    let norm = |r: &[f64; 5]| (0..5).map(|i| (r[i] / scales[i]).abs()).fold(0.0, f64::max);
    // The line search asks for a smaller sum of squares, which a Newton step always
    // reduces for a small enough step (the max-norm need not).
    let merit = |r: &[f64; 5]| (0..5).map(|i| (r[i] / scales[i]).powi(2)).sum::<f64>();
    let mut x = start;
    let mut r = residual(&x).map_err(|reason| DriveError::NoEquilibrium {
        reason,
        residual: f64::NAN,
    })?;
    let steps = [1e-7, 1e-8, 1e-7, 1e-7, 1e-9];
    let mut last_reason = "Newton stalled".to_string();
    for _ in 0..60 {
        if norm(&r) <= 1e-11 {
            let pose =
                asm.pose([x[2], x[3]], x[0], x[1])
                    .ok_or_else(|| DriveError::NoEquilibrium {
                        reason: "the converged pose is invalid".to_string(),
                        residual: norm(&r),
                    })?;
            let units = unit_attitudes(&asm, &pose, |_: WheelId| None);
            let tracks = Tracks::of(vehicle, &units, condition.pressure);
            let state = finish(
                vehicle,
                DriveMode::Compliant,
                condition,
                [x[2], x[3]],
                x[0],
                units,
                &tracks,
                rule,
                x[4],
            );
            // The floating cylinders must still be inside their stroke range.
            MechanismState::at(
                vehicle.joint(),
                state.stroke_changes[0],
                state.stroke_changes[1],
            )?;
            return Ok(state);
        }
        let mut jacobian = Mat::<f64>::zeros(5, 5);
        for j in 0..5 {
            let (mut plus, mut minus) = (x, x);
            plus[j] += steps[j];
            minus[j] -= steps[j];
            let (Ok(rp), Ok(rm)) = (residual(&plus), residual(&minus)) else {
                return Err(DriveError::NoEquilibrium {
                    reason: "the equilibrium lies at the edge of the model (an arm at its stop)"
                        .to_string(),
                    residual: norm(&r),
                });
            };
            for i in 0..5 {
                jacobian[(i, j)] = (rp[i] - rm[i]) / (2.0 * steps[j]);
            }
        }
        let rhs = Col::from_fn(5, |i| -r[i]);
        let step = solve_dense(&jacobian, &rhs).map_err(|singular| DriveError::NoEquilibrium {
            reason: format!(
                "singular Newton system (solve residual {:.3e})",
                singular.residual
            ),
            residual: norm(&r),
        })?;
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            let trial: [f64; 5] = std::array::from_fn(|i| x[i] + alpha * step[i]);
            match residual(&trial) {
                Ok(candidate) if merit(&candidate) < merit(&r) => {
                    x = trial;
                    r = candidate;
                    accepted = true;
                    break;
                }
                Ok(_) => {}
                Err(reason) => last_reason = reason,
            }
            alpha *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    Err(DriveError::NoEquilibrium {
        reason: last_reason,
        residual: norm(&r),
    })
}

/// The common stroke change (m) at which `quantity` — falling as the cylinders extend —
/// equals `target`, by bisection over the stroke range to `tolerance` (m); `what` names
/// the quantity in the error when the range does not reach the target.
fn stroke_change_for(
    vehicle: &Vehicle,
    target: f64,
    tolerance: f64,
    what: &str,
    quantity: impl Fn(f64) -> Result<f64, DriveError>,
) -> Result<f64, DriveError> {
    let (low, high) = atv_kinematics::mechanism::common_stroke_change_range(vehicle.joint());
    let (top, bottom) = (quantity(low)?, quantity(high)?);
    if !(target <= top && target >= bottom) {
        return Err(DriveError::BadCondition {
            what: format!(
                "{what} {:.3}°: the stroke range gives {:.3}° to {:.3}°",
                target.to_degrees(),
                bottom.to_degrees(),
                top.to_degrees()
            ),
        });
    }
    let (mut a, mut b) = (low, high);
    while b - a > tolerance {
        let mid = 0.5 * (a + b);
        if quantity(mid)? > target {
            a = mid
        } else {
            b = mid
        }
    }
    Ok(0.5 * (a + b))
}

/// The common stroke change (m) at which the vehicle at rest has front-unit pitch η1 =
/// `front_pitch` (rad): the reading of the paper's Section 5.1 ("η1 = −3°, 0°, 3°").
pub fn stroke_change_for_front_pitch(
    vehicle: &Vehicle,
    front_pitch: f64,
) -> Result<f64, DriveError> {
    let solver = StaticSolver::new(vehicle);
    stroke_change_for(vehicle, front_pitch, 1e-13, "front-unit pitch", |d| {
        Ok(solver.solve(d, d)?.front_pitch())
    })
}

/// The common stroke change (m) giving inter-unit angle η1 − η2 = η_A1 + η_A2 =
/// `relative_pitch` (rad): the reading of the paper's Section 5.2 ("η = ±3°"). Purely
/// kinematic.
pub fn stroke_change_for_relative_pitch(
    vehicle: &Vehicle,
    relative_pitch: f64,
) -> Result<f64, DriveError> {
    let joint = vehicle.joint();
    stroke_change_for(vehicle, relative_pitch, 1e-14, "relative pitch", |d| {
        Ok(MechanismState::at(joint, d, d)?.relative_pitch())
    })
}

/// The driving states over evenly spaced accelerations from `from` to `to` (m/s²), in
/// order; each is solved on its own (rigid modes are cheap, and a compliant failure at one
/// acceleration does not hide the others).
pub fn acceleration_sweep(
    vehicle: &Vehicle,
    mode: DriveMode,
    speed: f64,
    pressure: PressureModel,
    accelerations: &[f64],
) -> Vec<Result<DriveState, DriveError>> {
    use rayon::prelude::*;
    accelerations
        .par_iter()
        .map(|&acceleration| {
            solve_drive(
                vehicle,
                mode,
                DriveCondition {
                    speed,
                    acceleration,
                    pressure,
                },
            )
        })
        .collect()
}

/// Where the longitudinal joint force F_A1x changes sign along a sweep: between
/// neighbouring solved points of opposite sign, refined by bisection on the acceleration
/// to `tolerance` (m/s²). Forces within round-off of zero have no sign and are skipped.
pub fn coupling_sign_changes(
    vehicle: &Vehicle,
    mode: DriveMode,
    speed: f64,
    pressure: PressureModel,
    sweep: &[(f64, Result<DriveState, DriveError>)],
    tolerance: f64,
) -> Vec<f64> {
    let force = |acceleration: f64| {
        solve_drive(
            vehicle,
            mode,
            DriveCondition {
                speed,
                acceleration,
                pressure,
            },
        )
        .map(|s| s.coupling_force_x)
    };
    let mut changes = Vec::new();
    for pair in sweep.windows(2) {
        let ((a0, Ok(s0)), (a1, Ok(s1))) = (&pair[0], &pair[1]) else {
            continue;
        };
        let (f0, f1) = (s0.coupling_force_x, s1.coupling_force_x);
        // Forces within round-off of zero (compliant mode carries none) have no sign.
        if f0.abs() <= NEGLIGIBLE_FORCE || f1.abs() <= NEGLIGIBLE_FORCE || (f0 < 0.0) == (f1 < 0.0)
        {
            continue;
        }
        let (mut low, mut high, mut f_low) = (*a0, *a1, f0);
        while high - low > tolerance {
            let mid = 0.5 * (low + high);
            let Ok(f) = force(mid) else { break };
            if (f < 0.0) == (f_low < 0.0) {
                low = mid;
                f_low = f;
            } else {
                high = mid;
            }
        }
        changes.push(0.5 * (low + high));
    }
    changes
}

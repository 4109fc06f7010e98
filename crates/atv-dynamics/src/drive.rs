//! Driving at a steady speed and acceleration (paper eq 46–51, docs/model.md, "Contact and driving"), for a chain
//! of any number of units.
//!
//! Every unit's sprockets turn at the same ω, so every track shares one slip
//! i = 1 − v/(r_d ω). Each track's shear traction follows from its pressure distribution
//! (linear or quadratic, from its wheel loads) and the slip; the ground balance
//! Σ 2F_J = Σ 2 f_r F_z + Σ m a fixes the slip. Each joint then carries what the traction
//! of the units ahead of it cannot ([`crate::joints`]): F_Ax = Σ_ahead (m a − 2(F_J − F_f))
//! (< 0: the units ahead pull those behind, > 0: those behind push).
//!
//! Three mechanism modes:
//! - **active**: strokes held; the chain is rigid, its wheel loads balance weight and the
//!   inertia moment Σ m a h, and the slip and joint forces follow;
//! - **locked**: the same with every mechanism angle held at zero (no inter-unit angle);
//! - **compliant**: every cylinder floats (M_A1 = M_A2 = 0 at every joint): the first link
//!   angle, the height, every mechanism angle and the slip are solved together by Newton,
//!   each link then carrying force only along its axis.

use atv_contact::{
    GaussLegendre, Pressure, PressureModel, external_resistance, shear_traction,
    shear_traction_slope, sprocket_torque,
};
use atv_kinematics::geometry::Point;
use atv_kinematics::mechanism::stroke_for_mechanism_angle;
use atv_kinematics::{ChainShape, CylinderSide, CylinderState, KinematicsError, MechanismState};
use atv_numeric::{
    Evaluation, NewtonOptions, SafeguardedOptions, Sample, Stop, Termination, bisect_predicate,
    bisect_sign_change, central_difference_jacobian, damped_newton, safeguarded_newton_1d,
};
use atv_vehicle::MAX_UNITS;
use atv_vehicle::Vehicle;
use thiserror::Error;

use crate::assembly::{ArmMode, Assembly};
use crate::joints::{JointLoads, UnitForces, joint_loads};
use crate::statics::{
    Hint, JointAttitude, SolveError, StaticAttitude, StaticSolver, UnitAttitude,
    chain_stroke_changes, hint_of, unit_attitudes, worst_link_balance,
};

/// Fastest speed taken, m/s (180 km/h): far beyond any tracked vehicle, it keeps the
/// sprocket speed and every output finite.
pub const MAX_SPEED: f64 = 50.0;

/// A joint force this small (N) is round-off, not a push or a pull.
const NEGLIGIBLE_FORCE: f64 = 1e-6;

/// Gauss–Legendre nodes over each contact: the integrand is smooth (a quadratic times an
/// exponential), so 24 nodes are exact to round-off.
const QUADRATURE_POINTS: usize = 24;
/// The rule, found once: its Newton on the Legendre polynomial costs more than a drive
/// solve's static attitude (the wall planner's torque models solve ~1,800 drives a plan).
static RULE: std::sync::LazyLock<GaussLegendre> =
    std::sync::LazyLock::new(|| GaussLegendre::new(QUADRATURE_POINTS));
/// The ground balance a balancing slip leaves, relative to the weight: well above the
/// round-off of the tracks' summed tractions (~1e-16 of it), a slip within ~1e-14.
const SLIP_BALANCE: f64 = 1e-14;

/// How the pitch mechanism behaves while driving.
#[derive(Debug, Clone, PartialEq)]
pub enum DriveMode {
    /// Cylinders held at these stroke changes (m, one per cylinder in chain order).
    Active {
        /// Stroke changes, m: joint 0 front, joint 0 rear, joint 1 front, …
        stroke_changes: Vec<f64>,
    },
    /// Mechanism locked with no inter-unit angle (every η_A1 = η_A2 = 0).
    Locked,
    /// Cylinders floating: no pitch moment at any hitch.
    Compliant,
}

/// The mode's [`DriveMode::name`].
impl std::fmt::Display for DriveMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl DriveMode {
    /// Active mode with every cylinder at the same stroke change (m).
    pub fn active_common(vehicle: &Vehicle, stroke_change: f64) -> DriveMode {
        DriveMode::Active {
            stroke_changes: vec![stroke_change; vehicle.cylinder_count()],
        }
    }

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
    /// Speed of the first unit, m/s (> 0).
    pub speed: f64,
    /// Longitudinal acceleration, m/s² (< 0 brakes).
    pub acceleration: f64,
    /// Pressure law under each track.
    pub pressure: PressureModel,
}

impl DriveCondition {
    /// A condition checked as [`solve_drive`] checks it: `speed` (m/s) a number > 0 and at
    /// most [`MAX_SPEED`], `acceleration` (m/s²) finite.
    ///
    /// ```
    /// use atv_contact::PressureModel;
    /// use atv_dynamics::{Condition, DriveCondition, DriveError};
    ///
    /// let cruising = DriveCondition::new(3.0, 0.0, PressureModel::Quadratic)?;
    /// assert_eq!(cruising.speed, 3.0);
    /// let error = DriveCondition::new(0.0, 0.0, PressureModel::Linear).unwrap_err();
    /// assert!(matches!(error, DriveError::BadCondition { condition: Condition::Speed, .. }));
    /// # Ok::<(), DriveError>(())
    /// ```
    ///
    /// # Errors
    ///
    /// [`DriveError::BadCondition`] naming the [`Condition`] out of range.
    pub fn new(
        speed: f64,
        acceleration: f64,
        pressure: PressureModel,
    ) -> Result<DriveCondition, DriveError> {
        let condition = DriveCondition {
            speed,
            acceleration,
            pressure,
        };
        check(&condition)?;
        Ok(condition)
    }
}

/// Why a driving state could not be found.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DriveError {
    /// A driving condition out of its range: a speed or acceleration that is not a
    /// number, a speed ≤ 0 or above [`MAX_SPEED`], a pitch the stroke range cannot give.
    #[error("{} {}: {reason}", condition, condition.show(*value))]
    BadCondition {
        /// Which condition.
        condition: Condition,
        /// Its value, SI (m/s, m/s², rad).
        value: f64,
        /// What it must be.
        reason: String,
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
    /// The vehicle stands at rest with these strokes, but not under this acceleration: the
    /// inertia moment tips it beyond anything its wheels can balance.
    #[error(
        "at {acceleration} m/s² the vehicle cannot stay on its wheels: it stands at rest with these strokes, but the inertia moment pitches it over"
    )]
    Overturns {
        /// The acceleration asked for, m/s².
        acceleration: f64,
    },
    /// The compliant equilibrium did not converge.
    #[error("no compliant-mode equilibrium: {reason}; best scaled residual {residual:.3e}")]
    NoEquilibrium {
        /// What went wrong.
        reason: CompliantFailure,
        /// Largest scaled residual at the best iterate.
        residual: f64,
    },
}

/// Why the compliant-mode equilibrium was not found ([`DriveError::NoEquilibrium`]).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum CompliantFailure {
    /// Newton made no progress.
    Stalled,
    /// An attitude tried puts a road-wheel arm past the vertical.
    ArmPastVertical,
    /// An attitude tried puts a wheel on its bump stop (the mode needs every arm free).
    AtBumpStop {
        /// Unit, front = 0.
        unit: usize,
        /// Wheel of the unit, front = 0.
        wheel: usize,
        /// The unit as named in messages, `units[i] (name)`.
        unit_name: String,
    },
    /// The Newton system was singular.
    Singular {
        /// The linear solve's residual.
        residual: f64,
    },
    /// The equilibrium lies at the edge of the model (an arm at its stop).
    AtModelEdge,
}

impl std::fmt::Display for CompliantFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CompliantFailure::Stalled => f.write_str("Newton stalled"),
            CompliantFailure::ArmPastVertical => f.write_str("an arm would pass the vertical"),
            CompliantFailure::AtBumpStop {
                wheel, unit_name, ..
            } => write!(
                f,
                "wheel {} of {unit_name} would reach its bump stop (compliant mode needs every arm free of its stop)",
                wheel + 1
            ),
            CompliantFailure::Singular { residual } => {
                write!(f, "singular Newton system (solve residual {residual:.3e})")
            }
            CompliantFailure::AtModelEdge => {
                f.write_str("the equilibrium lies at the edge of the model (an arm at its stop)")
            }
        }
    }
}

/// One unit's track (one side) while driving.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct TrackDrive {
    /// Vertical load of the track side, N (Σq).
    pub wheel_force: f64,
    /// The pressure distribution (a lone grounded wheel over one wheel spacing), or `None`
    /// with no wheel on the ground.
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
#[non_exhaustive]
pub struct DriveState {
    /// The mode.
    pub mode: DriveMode,
    /// The condition.
    pub condition: DriveCondition,
    /// Every unit, front to back: pitch, wheels, key points.
    pub units: Vec<UnitAttitude>,
    /// Every unit's track, front to back.
    pub tracks: Vec<TrackDrive>,
    /// Every joint, front to back: strokes, link angle, forces and moments under way.
    pub joints: Vec<JointAttitude>,
    /// Common slip i = 1 − v/(r_d ω).
    pub slip: f64,
    /// Sprocket speed ω, rad/s.
    pub sprocket_speed: f64,
    /// Sprocket acceleration ω̇, rad/s².
    pub sprocket_acceleration: f64,
    /// Σ 2(F_J − F_f) − Σ m a, N: zero when the slip is right.
    pub ground_balance: f64,
}

impl DriveState {
    /// The stroke changes, m, one per cylinder in chain order.
    pub fn stroke_changes(&self) -> Vec<f64> {
        chain_stroke_changes(&self.joints)
    }
    /// The largest |link balance| over the joints, N·m (zero for massless links).
    pub fn link_balance(&self, vehicle: &Vehicle) -> f64 {
        worst_link_balance(&self.joints, vehicle)
    }

    /// This state's attitude as a warm start ([`StaticAttitude::hint`]'s), for a drive
    /// solve nearby ([`solve_drive_from`]).
    ///
    /// [`StaticAttitude::hint`]: crate::StaticAttitude::hint
    pub fn hint(&self) -> Hint {
        hint_of(&self.units, &self.joints)
    }

    /// The whole vehicle's external rolling resistance, N: every track, both sides.
    pub fn total_external_resistance(&self) -> f64 {
        self.tracks
            .iter()
            .map(|track| 2.0 * track.external_resistance)
            .sum()
    }

    /// Every unit's sprocket torque, N·m, front to back, in this state driven at `speed`
    /// (m/s) instead: the attitude, the slip and the traction do not depend on the speed
    /// (the internal rolling resistance's speed term, f0 + fs v, enters only the
    /// sprocket's torque), so this is what [`solve_drive`] gives at that speed, bit for
    /// bit, without solving again.
    pub fn sprocket_torques_at(&self, vehicle: &Vehicle, speed: f64) -> Vec<f64> {
        let track = vehicle.track();
        self.units
            .iter()
            .zip(&self.tracks)
            .map(|(unit, drive)| {
                sprocket_torque(
                    track,
                    drive.traction,
                    unit.track_load,
                    unit.wheels.len(),
                    speed,
                    self.sprocket_acceleration,
                )
            })
            .collect()
    }
}

/// What the tracks of an attitude give at a slip.
struct Tracks {
    pressures: Vec<Option<Pressure>>,
    forces: Vec<f64>,
}

impl Tracks {
    fn of(vehicle: &Vehicle, units: &[UnitAttitude], model: PressureModel) -> Tracks {
        let width = vehicle.track().width;
        Tracks {
            // A unit on one wheel still has a contact (one wheel spacing under it); one
            // with no wheel on the ground has none, and no traction.
            pressures: units
                .iter()
                .zip(vehicle.units())
                .map(|(unit, data)| {
                    Pressure::from_grounded(
                        model,
                        width,
                        &unit.grounded_wheels(),
                        data.pivot_pitch(),
                    )
                    .ok()
                })
                .collect(),
            forces: units.iter().map(|unit| unit.track_load).collect(),
        }
    }

    fn traction(&self, vehicle: &Vehicle, rule: &GaussLegendre, slip: f64) -> Vec<f64> {
        self.pressures
            .iter()
            .map(|pressure| {
                pressure
                    .as_ref()
                    .map_or(0.0, |p| shear_traction(p, slip, vehicle.ground(), rule))
            })
            .collect()
    }

    /// Net traction F_J − F_f of each track at a slip.
    fn net(&self, vehicle: &Vehicle, rule: &GaussLegendre, slip: f64) -> Vec<UnitForces> {
        self.net_of(vehicle, &self.traction(vehicle, rule, slip))
    }

    /// [`Self::net`] from each track's shear traction `traction` (N) at the slip.
    fn net_of(&self, vehicle: &Vehicle, traction: &[f64]) -> Vec<UnitForces> {
        traction
            .iter()
            .zip(&self.forces)
            .map(|(traction, &force)| UnitForces {
                net_traction: traction - external_resistance(force, vehicle.track()),
            })
            .collect()
    }

    /// ∂(Σ 2(F_J − F_f))/∂slip: only the shear traction moves with the slip.
    fn surplus_slope(&self, vehicle: &Vehicle, rule: &GaussLegendre, slip: f64) -> f64 {
        self.pressures
            .iter()
            .flatten()
            .map(|p| 2.0 * shear_traction_slope(p, slip, vehicle.ground(), rule))
            .sum()
    }

    /// Σ 2(F_J − F_f) − Σ m a: the ground balance at a slip.
    fn surplus(
        &self,
        vehicle: &Vehicle,
        rule: &GaussLegendre,
        slip: f64,
        acceleration: f64,
    ) -> f64 {
        surplus_of(&self.net(vehicle, rule, slip), vehicle, acceleration)
    }
}

/// Σ 2(F_J − F_f) − Σ m a from every track's net traction `net`.
fn surplus_of(net: &[UnitForces], vehicle: &Vehicle, acceleration: f64) -> f64 {
    net.iter().map(|unit| 2.0 * unit.net_traction).sum::<f64>() - vehicle.mass() * acceleration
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
    let (low, high) = (-50.0, 0.999_999);
    let (g_low, g_high) = (surplus(low), surplus(high));
    if g_high < 0.0 || g_low > 0.0 {
        let needed = vehicle.mass() * acceleration
            + tracks
                .forces
                .iter()
                .map(|&force| 2.0 * external_resistance(force, vehicle.track()))
                .sum::<f64>();
        let available = if g_high < 0.0 {
            needed + g_high
        } else {
            needed + g_low
        };
        return Err(DriveError::TractionLimit { needed, available });
    }
    // Newton on the slip inside the bracket, from no slip (where the traction's slope is
    // steepest), to a balance within 1e-14 of the weight: the traction is smooth and
    // monotone in the slip, and a bisection to 1e-15 wide took ~56 evaluations of every
    // track's shear integral where this takes ~6 (each with its slope).
    let options = SafeguardedOptions {
        value_tolerance: SLIP_BALANCE * vehicle.mass() * vehicle.gravity(),
        width: 1e-15,
        max_iterations: 100,
    };
    let sample = |slip: f64| (surplus(slip), tracks.surplus_slope(vehicle, rule, slip));
    let start = 0.0_f64.clamp(low, high);
    let (value, slope) = sample(start);
    let found = safeguarded_newton_1d(
        high,
        low,
        Sample {
            x: start,
            value,
            slope,
        },
        &options,
        |slip| Ok::<_, std::convert::Infallible>(sample(slip)),
    );
    Ok(match found {
        Ok(root) => root.last.x,
        Err(never) => match never {},
    })
}

fn nonuniformity(unit: &UnitAttitude) -> Option<f64> {
    let first = unit.wheels.first()?.load;
    let last = unit.wheels.last()?.load;
    (first > 0.0 && last > 0.0).then(|| (first / last).log10())
}

fn check(condition: &DriveCondition) -> Result<(), DriveError> {
    if !(condition.speed.is_finite() && condition.speed > 0.0 && condition.speed <= MAX_SPEED) {
        return Err(DriveError::BadCondition {
            condition: Condition::Speed,
            value: condition.speed,
            reason: format!("must be a number > 0 and at most {MAX_SPEED} m/s"),
        });
    }
    if !condition.acceleration.is_finite() {
        return Err(DriveError::BadCondition {
            condition: Condition::Acceleration,
            value: condition.acceleration,
            reason: "must be a finite number".to_string(),
        });
    }
    Ok(())
}

/// A driving condition, as named in [`DriveError::BadCondition`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Condition {
    /// The vehicle's speed, m/s.
    Speed,
    /// Its longitudinal acceleration, m/s².
    Acceleration,
    /// The first unit's pitch at rest that sets the common stroke, rad.
    UnitPitch,
    /// A joint's relative pitch that sets the common stroke, rad.
    RelativePitch,
}

impl Condition {
    /// The value with its unit, for messages.
    fn show(self, value: f64) -> String {
        match self {
            Condition::Speed => format!("{value} m/s"),
            Condition::Acceleration => format!("{value} m/s²"),
            Condition::UnitPitch | Condition::RelativePitch => {
                format!("{:.3}°", value.to_degrees())
            }
        }
    }
}

impl std::fmt::Display for Condition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Condition::Speed => "speed",
            Condition::Acceleration => "acceleration",
            Condition::UnitPitch => "first-unit pitch",
            Condition::RelativePitch => "relative pitch",
        })
    }
}

/// The state from an attitude (units and joints with their hitches) and its slip: the
/// tracks' tractions, the joints' loads under way, the sprocket speed.
#[allow(clippy::too_many_arguments)]
fn finish(
    vehicle: &Vehicle,
    mode: DriveMode,
    condition: DriveCondition,
    units: Vec<UnitAttitude>,
    mut joints: Vec<JointAttitude>,
    tracks: &Tracks,
    rule: &GaussLegendre,
    slip: f64,
) -> DriveState {
    let track = vehicle.track();
    // One shear integral per track at the slip: the traction, the net and the balance.
    let traction = tracks.traction(vehicle, rule, slip);
    let net = tracks.net_of(vehicle, &traction);
    let hitches: Vec<(Point, Point)> = joints
        .iter()
        .map(|j| (j.front_hitch, j.rear_hitch))
        .collect();
    let loads = joint_loads(vehicle, &units, &hitches, &net, condition.acceleration);
    for (joint, loads) in joints.iter_mut().zip(loads) {
        joint.loads = loads;
    }
    let sprocket_speed = condition.speed / (track.sprocket_radius * (1.0 - slip));
    // Steady acceleration at constant slip: ω̇ = a / (r_d (1 − i)).
    let sprocket_acceleration = condition.acceleration / (track.sprocket_radius * (1.0 - slip));
    let tracks_out = units
        .iter()
        .zip(&traction)
        .zip(&tracks.pressures)
        .map(|((unit, &traction), pressure)| TrackDrive {
            wheel_force: unit.track_load,
            pressure: *pressure,
            traction,
            external_resistance: external_resistance(unit.track_load, track),
            load_nonuniformity: nonuniformity(unit),
            sprocket_torque: sprocket_torque(
                track,
                traction,
                unit.track_load,
                unit.wheels.len(),
                condition.speed,
                sprocket_acceleration,
            ),
        })
        .collect();
    DriveState {
        mode,
        condition,
        ground_balance: surplus_of(&net, vehicle, condition.acceleration),
        units,
        tracks: tracks_out,
        joints,
        slip,
        sprocket_speed,
        sprocket_acceleration,
    }
}

/// Solves the driving state of `vehicle` in `mode` under `condition`.
///
/// ```
/// use atv_contact::PressureModel;
/// use atv_dynamics::{DriveCondition, DriveMode, solve_drive};
/// use atv_vehicle::Vehicle;
///
/// let vehicle = Vehicle::paper();
/// // Level, cylinders at mid-stroke, 3 m/s, no acceleration: a small positive slip.
/// let condition = DriveCondition {
///     speed: 3.0,
///     acceleration: 0.0,
///     pressure: PressureModel::Linear,
/// };
/// let state = solve_drive(&vehicle, DriveMode::active_common(&vehicle, 0.0), condition)?;
/// assert!(state.slip > 0.0 && state.slip < 0.05);
/// // The tracks' traction balances the rolling resistance.
/// assert!(state.ground_balance.abs() < 1e-6);
/// # Ok::<(), atv_dynamics::DriveError>(())
/// ```
pub fn solve_drive(
    vehicle: &Vehicle,
    mode: DriveMode,
    condition: DriveCondition,
) -> Result<DriveState, DriveError> {
    solve_drive_from(vehicle, mode, condition, None)
}

/// [`solve_drive`] with the attitude in active mode started from `hint` (a nearby
/// attitude's: the same strokes at another acceleration, say) instead of the static
/// solver's cold start. The other modes, whose strokes the solve sets, ignore it.
///
/// # Errors
///
/// As [`solve_drive`].
pub fn solve_drive_from(
    vehicle: &Vehicle,
    mode: DriveMode,
    condition: DriveCondition,
    hint: Option<&Hint>,
) -> Result<DriveState, DriveError> {
    check(&condition)?;
    let rule: &GaussLegendre = &RULE;
    let rigid =
        |mode: DriveMode, changes: &[f64], hint: Option<&Hint>| -> Result<DriveState, DriveError> {
            let attitude = StaticSolver::with_acceleration(vehicle, condition.acceleration)
                .solve_from(changes, hint)
                .map_err(|error| {
                    let at_rest = condition.acceleration != 0.0
                        && matches!(
                            error,
                            SolveError::NoEquilibrium { .. } | SolveError::CannotStand { .. }
                        )
                        && StaticSolver::new(vehicle).solve(changes).is_ok();
                    if at_rest {
                        DriveError::Overturns {
                            acceleration: condition.acceleration,
                        }
                    } else {
                        DriveError::Attitude(error)
                    }
                })?;
            rigid_state(vehicle, mode, condition, attitude.units, attitude.joints)
        };
    match mode {
        DriveMode::Active { stroke_changes } => {
            let changes = stroke_changes.clone();
            rigid(DriveMode::Active { stroke_changes }, &changes, hint)
        }
        DriveMode::Locked => rigid(DriveMode::Locked, &locked_stroke_changes(vehicle), None),
        DriveMode::Compliant => {
            let start = rigid(DriveMode::Locked, &locked_stroke_changes(vehicle), None)?;
            let locked_start = compliant_unknowns(&start);
            match compliant(vehicle, condition, rule, &locked_start) {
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
                        match compliant(vehicle, step, rule, &x) {
                            Ok(state) => {
                                x = compliant_unknowns(&state);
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

/// The active-mode driving state with the cylinders at `stroke_changes`, at zero
/// acceleration from `at_rest` as it is (the static solver's attitude at rest under those
/// strokes, on level ground): at a = 0 the driving attitude solves the same equations, and
/// solved again from their solution it moves by one Newton step within the solver's
/// tolerance (in ~65 % of a wall plan's samples; the torques then differ in their last
/// digits). Under an acceleration the attitude is solved, started from `at_rest`
/// ([`solve_drive_from`] with its hint).
///
/// # Errors
///
/// As [`solve_drive`].
pub fn solve_drive_at_rest(
    vehicle: &Vehicle,
    stroke_changes: &[f64],
    at_rest: &StaticAttitude,
    condition: DriveCondition,
) -> Result<DriveState, DriveError> {
    let stroke_changes = stroke_changes.to_vec();
    if condition.acceleration != 0.0 {
        let hint = at_rest.hint();
        return solve_drive_from(
            vehicle,
            DriveMode::Active { stroke_changes },
            condition,
            Some(&hint),
        );
    }
    check(&condition)?;
    rigid_state(
        vehicle,
        DriveMode::Active { stroke_changes },
        condition,
        at_rest.units.clone(),
        at_rest.joints.clone(),
    )
}

/// The driving state of the vehicle held rigid in an attitude (units and joints) solved
/// under `condition`'s acceleration: the tracks, the slip that balances them, the rest.
fn rigid_state(
    vehicle: &Vehicle,
    mode: DriveMode,
    condition: DriveCondition,
    units: Vec<UnitAttitude>,
    joints: Vec<JointAttitude>,
) -> Result<DriveState, DriveError> {
    let rule: &GaussLegendre = &RULE;
    let tracks = Tracks::of(vehicle, &units, condition.pressure);
    let slip = balancing_slip(vehicle, &tracks, rule, condition.acceleration)?;
    Ok(finish(
        vehicle, mode, condition, units, joints, &tracks, rule, slip,
    ))
}

/// (ψ, Z_A, η_A1 and η_A2 of every joint, slip): the compliant-mode unknowns of a state.
fn compliant_unknowns(state: &DriveState) -> Vec<f64> {
    let mut x = vec![state.joints[0].link_angle, state.joints[0].front_hitch.y];
    for joint in &state.joints {
        x.extend([
            joint.mechanism.front.mechanism_angle,
            joint.mechanism.rear.mechanism_angle,
        ]);
    }
    x.push(state.slip);
    x
}

/// Stroke changes (m, chain order) that put every mechanism angle at zero.
pub fn locked_stroke_changes(vehicle: &Vehicle) -> Vec<f64> {
    vehicle
        .joints()
        .iter()
        .flat_map(|joint| {
            CylinderSide::BOTH.map(|side| {
                let cylinder = side.of(joint);
                stroke_for_mechanism_angle(cylinder, 0.0) - cylinder.neutral_stroke()
            })
        })
        .collect()
}

/// Unknowns of the compliant equilibrium for the longest chain: ψ, Z_A, two mechanism
/// angles per joint, the slip.
const COMPLIANT_UNKNOWNS: usize = 2 * MAX_UNITS + 1;

/// Compliant mode: Newton on (ψ, Z_A, η_A1 and η_A2 of every joint, slip) with a
/// central-difference Jacobian. Equations: vertical force; M_A1 = 0 and M_A2 = 0 at every
/// joint; the first link's force along the link (F_Az cos η_A + F_Ax sin η_A = 0, which with
/// the moments gives the whole chain's moment balance); the ground balance.
fn compliant(
    vehicle: &Vehicle,
    condition: DriveCondition,
    rule: &GaussLegendre,
    start: &[f64],
) -> Result<DriveState, DriveError> {
    type Vector = [f64; COMPLIANT_UNKNOWNS];
    let asm = Assembly::new(vehicle);
    let joints = vehicle.joints().len();
    let n = start.len();
    let weight = asm.weight;
    let moment_scale = weight * vehicle.units()[0].pivot_span;
    let mut scales: Vector = [weight; COMPLIANT_UNKNOWNS];
    for scale in &mut scales[1..1 + 2 * joints] {
        *scale = moment_scale;
    }
    let a = condition.acceleration;
    let angles_of = |x: &[f64]| -> Vec<(f64, f64)> {
        (0..joints).map(|k| (x[2 + 2 * k], x[3 + 2 * k])).collect()
    };
    // The attitude at x (every cylinder floating), or why there is none.
    // Units, each joint's hitches (o_A1, o_A2) and the first link angle, or why not.
    type Floating = (Vec<UnitAttitude>, Vec<(Point, Point)>, f64);
    let attitude = |x: &[f64]| -> Result<Floating, CompliantFailure> {
        let shape = ChainShape::new(vehicle, &angles_of(x));
        let pose = asm
            .pose(&shape, x[0], x[1])
            .ok_or(CompliantFailure::ArmPastVertical)?;
        for unit in 0..asm.unit_count() {
            let mut at_stop = None;
            let mut past_vertical = false;
            asm.unit_wheels(
                &pose,
                unit,
                |_| false,
                |wheel, eval| {
                    past_vertical |= eval.mode == ArmMode::PastVertical;
                    if eval.mode == ArmMode::Penetrating && at_stop.is_none() {
                        at_stop = Some(wheel);
                    }
                },
            );
            if past_vertical {
                return Err(CompliantFailure::ArmPastVertical);
            }
            if let Some(wheel) = at_stop {
                return Err(CompliantFailure::AtBumpStop {
                    unit,
                    wheel,
                    unit_name: unit_name(vehicle, unit),
                });
            }
        }
        let units = unit_attitudes(&asm, &pose, |_| None);
        let hitches = (0..joints).map(|k| pose.joint_hitches(k)).collect();
        Ok((units, hitches, pose.link_angle_of(0)))
    };
    let residual = |x: &Vector| -> Result<Vector, CompliantFailure> {
        let (units, hitches, link_angle) = attitude(&x[..n])?;
        let tracks = Tracks::of(vehicle, &units, condition.pressure);
        let net = tracks.net(vehicle, rule, x[n - 1]);
        let loads = joint_loads(vehicle, &units, &hitches, &net, a);
        let mut r = [0.0; COMPLIANT_UNKNOWNS];
        r[0] = units.iter().map(|u| 2.0 * u.track_load).sum::<f64>() - weight;
        for (k, joint) in loads.iter().enumerate() {
            r[1 + 2 * k] = joint.pitch_moment_front;
            r[2 + 2 * k] = joint.pitch_moment_rear;
        }
        r[n - 2] = loads[0].across_link(link_angle);
        r[n - 1] = tracks.surplus(vehicle, rule, x[n - 1], a);
        Ok(r)
    };
    let mut x0: Vector = [0.0; COMPLIANT_UNKNOWNS];
    x0[..n].copy_from_slice(start);
    let mut steps: Vector = [1e-7; COMPLIANT_UNKNOWNS];
    steps[1] = 1e-8;
    steps[n - 1] = 1e-9;
    let mut options = NewtonOptions::new(n, scales);
    options.tolerance = 1e-11;
    options.acceptable = 1e-11;
    options.max_iterations = 60;
    // Any decrease of the merit will do (the steps are full Newton steps, halved).
    options.armijo = 0.0;
    let last_reason = std::cell::RefCell::new(CompliantFailure::Stalled);
    let mut jacobian_failed = false;
    let outcome = damped_newton(
        x0,
        &options,
        |x| match residual(x) {
            Ok(residual) => Some(Evaluation {
                residual,
                extra: (),
            }),
            Err(reason) => {
                *last_reason.borrow_mut() = reason;
                None
            }
        },
        |x, _| {
            let matrix = central_difference_jacobian(x, n, &steps, |p| residual(p).ok());
            jacobian_failed = matrix.is_none();
            matrix
        },
        |_, _, _| false,
    )
    .map_err(|_| DriveError::NoEquilibrium {
        reason: last_reason.borrow().clone(),
        residual: f64::NAN,
    })?;
    let x = &outcome.x[..n];
    let reason = match outcome.termination {
        Termination::Converged => None,
        Termination::Singular { residual } => Some(CompliantFailure::Singular { residual }),
        Termination::Diverged if jacobian_failed => Some(CompliantFailure::AtModelEdge),
        _ => Some(last_reason.borrow().clone()),
    };
    if let Some(reason) = reason {
        return Err(DriveError::NoEquilibrium {
            reason,
            residual: outcome.norm,
        });
    }
    let (units, _, _) = attitude(x).map_err(|reason| DriveError::NoEquilibrium {
        reason,
        residual: outcome.norm,
    })?;
    // The floating cylinders must still be inside their stroke range.
    let changes: Vec<f64> = vehicle
        .joints()
        .iter()
        .enumerate()
        .flat_map(|(k, joint)| {
            [
                (&joint.front_cylinder, x[2 + 2 * k]),
                (&joint.rear_cylinder, x[3 + 2 * k]),
            ]
            .map(|(cylinder, angle)| {
                stroke_for_mechanism_angle(cylinder, angle) - cylinder.neutral_stroke()
            })
        })
        .collect();
    let mechanism = MechanismState::chain(vehicle, &changes)?;
    let shape = ChainShape::new(vehicle, &angles_of(x));
    let pose = shape.place(x[0], x[1]);
    let joint_states = mechanism
        .into_iter()
        .enumerate()
        .map(|(k, mechanism)| {
            let (front_hitch, rear_hitch) = pose.joint_hitches(k);
            JointAttitude {
                // The angles solved for, not their round trip through the strokes.
                mechanism: MechanismState {
                    front: CylinderState {
                        mechanism_angle: x[2 + 2 * k],
                        ..mechanism.front
                    },
                    rear: CylinderState {
                        mechanism_angle: x[3 + 2 * k],
                        ..mechanism.rear
                    },
                },
                link_angle: pose.link_angle_of(k),
                front_hitch,
                rear_hitch,
                // Filled in by `finish` with the traction at the solved slip.
                loads: JointLoads::default(),
            }
        })
        .collect();
    let tracks = Tracks::of(vehicle, &units, condition.pressure);
    Ok(finish(
        vehicle,
        DriveMode::Compliant,
        condition,
        units,
        joint_states,
        &tracks,
        rule,
        x[n - 1],
    ))
}

/// A unit's name for messages: its name from the file and its index.
fn unit_name(vehicle: &Vehicle, unit: usize) -> String {
    format!("units[{unit}] ({})", vehicle.units()[unit].name)
}

/// The common stroke change (m) at which `quantity` — falling as the cylinders extend —
/// equals `target`, by bisection over the stroke range to `tolerance` (m); `condition`
/// names the quantity in the error when the range does not reach the target.
fn stroke_change_for(
    vehicle: &Vehicle,
    target: f64,
    tolerance: f64,
    condition: Condition,
    quantity: impl Fn(f64) -> Result<f64, DriveError>,
) -> Result<f64, DriveError> {
    let (low, high) = atv_kinematics::mechanism::common_stroke_change_range(vehicle.joints());
    // A long chain need not stand at the ends of the range (bent far enough, an end unit
    // would need its arms past the vertical): search where it does, the interval around
    // neutral on which the vehicle has an attitude.
    let reach = |end: f64| -> Result<f64, DriveError> {
        if quantity(end).is_ok() {
            return Ok(end);
        }
        quantity(0.0)?;
        let found = bisect_predicate(0.0, end, Stop::Width(tolerance.max(1e-9)), |d| {
            Ok::<_, DriveError>(quantity(d).is_err())
        })
        .map_err(|stopped| stopped.error)?;
        Ok(found.a)
    };
    let (low, high) = (reach(low)?, reach(high)?);
    let (top, bottom) = (quantity(low)?, quantity(high)?);
    if !(target <= top && target >= bottom) {
        return Err(DriveError::BadCondition {
            condition,
            value: target,
            reason: format!(
                "the stroke range gives {:.3}° to {:.3}° (stroke changes {:+.3} to {:+.3} mm, where the vehicle stands)",
                bottom.to_degrees(),
                top.to_degrees(),
                low * 1e3,
                high * 1e3
            ),
        });
    }
    // The quantity falls as the cylinders extend: past the target (or undefined) is the
    // extended side.
    let found = bisect_predicate(low, high, Stop::Width(tolerance), |d| {
        let q = quantity(d)?;
        Ok::<_, DriveError>(q <= target || q.is_nan())
    })
    .map_err(|stopped| stopped.error)?;
    Ok(found.midpoint())
}

/// The common stroke change (m) at which the vehicle at rest has unit `unit` pitched
/// `pitch` (rad); for the first unit this is the reading of the paper's Section 5.1
/// ("η1 = −3°, 0°, 3°"). The first unit noses down as the cylinders extend.
pub fn stroke_change_for_unit_pitch(
    vehicle: &Vehicle,
    unit: usize,
    pitch: f64,
) -> Result<f64, DriveError> {
    let solver = StaticSolver::new(vehicle);
    stroke_change_for(vehicle, pitch, 1e-13, Condition::UnitPitch, |d| {
        Ok(solver.solve_common(d)?.units[unit].pitch)
    })
}

/// The common stroke change (m) giving joint `joint` the inter-unit angle η_ahead −
/// η_behind = η_A1 + η_A2 = `relative_pitch` (rad): the reading of the paper's Section 5.2
/// ("η = ±3°"). Purely kinematic.
pub fn stroke_change_for_relative_pitch(
    vehicle: &Vehicle,
    joint: usize,
    relative_pitch: f64,
) -> Result<f64, DriveError> {
    let data = &vehicle.joints()[joint];
    stroke_change_for(
        vehicle,
        relative_pitch,
        1e-14,
        Condition::RelativePitch,
        |d| Ok(MechanismState::at(data, joint, d, d)?.relative_pitch()),
    )
}

/// The driving states at each of `accelerations` (m/s²), in order; each is solved on its
/// own (rigid modes are cheap, and a compliant failure at one acceleration does not hide
/// the others).
pub fn acceleration_sweep(
    vehicle: &Vehicle,
    mode: &DriveMode,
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
                mode.clone(),
                DriveCondition {
                    speed,
                    acceleration,
                    pressure,
                },
            )
        })
        .collect()
}

/// Where joint `joint`'s longitudinal force F_Ax changes sign along a sweep: between
/// neighbouring solved points of opposite sign, refined by bisection on the acceleration
/// to `tolerance` (m/s²). Forces within round-off of zero have no sign and are skipped.
pub fn coupling_sign_changes(
    vehicle: &Vehicle,
    mode: &DriveMode,
    joint: usize,
    speed: f64,
    pressure: PressureModel,
    sweep: &[(f64, Result<DriveState, DriveError>)],
    tolerance: f64,
) -> Vec<f64> {
    let force = |acceleration: f64| {
        solve_drive(
            vehicle,
            mode.clone(),
            DriveCondition {
                speed,
                acceleration,
                pressure,
            },
        )
        .map(|s| s.joints[joint].loads.force_x)
    };
    let mut changes = Vec::new();
    for pair in sweep.windows(2) {
        let ((a0, Ok(s0)), (a1, Ok(s1))) = (&pair[0], &pair[1]) else {
            continue;
        };
        let (f0, f1) = (
            s0.joints[joint].loads.force_x,
            s1.joints[joint].loads.force_x,
        );
        // Forces within round-off of zero (compliant mode carries none) have no sign.
        if f0.abs() <= NEGLIGIBLE_FORCE || f1.abs() <= NEGLIGIBLE_FORCE || (f0 < 0.0) == (f1 < 0.0)
        {
            continue;
        }
        let crossing = match bisect_sign_change(*a0, *a1, f0, Stop::Width(tolerance), false, force)
        {
            Ok(bracket) => bracket.midpoint(),
            // A solve failing inside the bracket: the best estimate so far.
            Err(stopped) => stopped.at,
        };
        changes.push(crossing);
    }
    changes
}

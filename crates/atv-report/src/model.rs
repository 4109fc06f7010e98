//! What the model gives for each of the paper's numbers, computed from the vehicle.

use std::collections::BTreeMap;

use atv_contact::{Pressure, PressureModel};
use atv_dynamics::drive::{
    acceleration_sweep, coupling_sign_changes, stroke_change_for_relative_pitch,
    stroke_change_for_unit_pitch,
};
use atv_dynamics::{
    DriveCondition, DriveMode, StaticAttitude, StaticSolver, solve_drive, sweep_common,
};
use atv_kinematics::mechanism::{common_stroke_change_range, mechanism_range};
use atv_numeric::{Stop, bisect_predicate, by_count};
use atv_planning::capability::{capability, clearances, maximise_over_stroke, phases};
use atv_planning::plan::{PlanRequest, plan_wall_crossing};
use atv_vehicle::{Override, RawVehicle, Vehicle};

use crate::{ReportError, grid_by_step};

const MM: f64 = 1e3;

/// The model's answer to one fact.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelValue {
    /// A number in the fact's unit.
    Number(f64),
    /// Whether a claim holds, and the evidence.
    Claim {
        /// True when the model agrees with the claim.
        holds: bool,
        /// What the model shows.
        detail: String,
    },
}

/// A fine static sweep over the common stroke range.
pub(crate) struct Sweep {
    changes: Vec<f64>,
    attitudes: Vec<StaticAttitude>,
}

pub(crate) fn sweep(vehicle: &Vehicle, step: f64) -> Result<Sweep, ReportError> {
    let (low, high) = common_stroke_change_range(vehicle.joints());
    let count = ((high - low) / step).round() as usize;
    let changes: Vec<f64> = by_count(low, high, count).collect();
    let attitudes = sweep_common(vehicle, &changes)
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Sweep { changes, attitudes })
}

/// Bisection on the stroke change between `a` and `b` for where `test` flips.
fn boundary(
    solver: &StaticSolver<'_>,
    a: f64,
    b: f64,
    test: impl Fn(&StaticAttitude) -> bool,
) -> Result<StaticAttitude, ReportError> {
    let at_a = test(&solver.solve_common(a)?);
    let flipped = bisect_predicate(a, b, Stop::Width(1e-10), |d| {
        Ok::<_, ReportError>(test(&solver.solve_common(d)?) != at_a)
    })
    .map_err(|stopped| stopped.error)?;
    Ok(solver.solve_common(flipped.b)?)
}

/// The maximum of `value` over the sweep, refined between grid neighbours.
pub(crate) fn sweep_max(
    s: &Sweep,
    solver: &StaticSolver<'_>,
    value: impl Fn(&StaticAttitude) -> f64 + Copy,
) -> Result<StaticAttitude, ReportError> {
    let last = s.changes.len() - 1;
    let best = (0..=last)
        .max_by(|&i, &j| value(&s.attitudes[i]).total_cmp(&value(&s.attitudes[j])))
        .unwrap_or(0);
    if best == 0 || best == last {
        return Ok(s.attitudes[best].clone());
    }
    let phase = phases(2)[0];
    Ok(maximise_over_stroke(
        solver,
        phase,
        s.changes[best - 1],
        s.changes[best + 1],
        value,
    )?
    .1)
}

/// η1 (deg) where `test` first flips going out from neutral towards `direction` (−1 pitch
/// up, +1 pitch down), or NaN if it never does.
pub(crate) fn first_flip(
    s: &Sweep,
    solver: &StaticSolver<'_>,
    direction: f64,
    test: impl Fn(&StaticAttitude) -> bool + Copy,
) -> Result<f64, ReportError> {
    let mut order: Vec<usize> = (0..s.changes.len())
        .filter(|&i| s.changes[i] * direction >= 0.0)
        .collect();
    order.sort_by(|&i, &j| s.changes[i].abs().total_cmp(&s.changes[j].abs()));
    for pair in order.windows(2) {
        let (i, j) = (pair[0], pair[1]);
        if test(&s.attitudes[i]) != test(&s.attitudes[j]) {
            let at = boundary(solver, s.changes[i], s.changes[j], test)?;
            return Ok(at.units[0].pitch.to_degrees());
        }
    }
    Ok(f64::NAN)
}

pub(crate) fn on_stop(a: &StaticAttitude, unit: usize, wheel: usize) -> bool {
    a.units[unit].wheels_on_stop.contains(&wheel)
}

/// The model value of every fact id, for `vehicle` (meant for the paper's vehicle).
pub fn model_values(vehicle: &Vehicle) -> Result<BTreeMap<String, ModelValue>, ReportError> {
    values(vehicle, || vehicle_raw(vehicle))
}

/// The model value of every fact id for the vehicle file `raw` (a calibrated paper
/// vehicle: Table 6 scales its own stiffness).
pub fn model_values_for(raw: &RawVehicle) -> Result<BTreeMap<String, ModelValue>, ReportError> {
    let vehicle = Vehicle::try_from(raw).map_err(atv_vehicle::VehicleError::from)?;
    values(&vehicle, || Ok(raw.clone()))
}

fn values(
    vehicle: &Vehicle,
    raw: impl Fn() -> Result<RawVehicle, ReportError>,
) -> Result<BTreeMap<String, ModelValue>, ReportError> {
    let mut out = BTreeMap::new();
    let mut number = |id: &str, value: f64| {
        out.insert(id.to_string(), ModelValue::Number(value));
    };
    let solver = StaticSolver::new(vehicle);
    let (low, high) = common_stroke_change_range(vehicle.joints());

    // 4.2 mechanism.
    let range = mechanism_range(&vehicle.joints()[0]);
    number(
        "mech.relative_pitch_retraction",
        range.relative_pitch_full_retraction.to_degrees(),
    );
    number(
        "mech.relative_pitch_extension",
        range.relative_pitch_full_extension.to_degrees(),
    );
    number("mech.pitch_up_min", range.pitch_up.min.moment);
    number("mech.pitch_up_max", range.pitch_up.max.moment);
    number("mech.pitch_down_min", range.pitch_down.min.moment);
    number("mech.pitch_down_max", range.pitch_down.max.moment);

    // 4.3.1-4.3.3 from a fine sweep.
    let up = solver.solve_common(low)?;
    let down = solver.solve_common(high)?;
    number("att.eta1_up", up.units[0].pitch.to_degrees());
    number("att.eta2_up", up.units[1].pitch.to_degrees());
    number("att.eta1_down", down.units[0].pitch.to_degrees());
    number("att.eta2_down", down.units[1].pitch.to_degrees());
    let s = sweep(vehicle, 0.05 / MM)?;
    number(
        "att.link_angle_max",
        sweep_max(&s, &solver, |a| a.joints[0].link_angle)?.joints[0]
            .link_angle
            .to_degrees(),
    );
    let moment = |a: &StaticAttitude| {
        a.joints[0]
            .loads
            .pitch_moment_front
            .abs()
            .max(a.joints[0].loads.pitch_moment_rear.abs())
    };
    let strongest = sweep_max(&s, &solver, moment)?;
    number("moment.max", moment(&strongest));
    number("moment.max_at_eta1", strongest.units[0].pitch.to_degrees());
    let all_loaded =
        |a: &StaticAttitude| a.units[0].unloaded_wheels == 0 && a.units[1].unloaded_wheels == 0;
    number(
        "unloaded.none_low",
        first_flip(&s, &solver, 1.0, all_loaded)?,
    );
    number(
        "unloaded.none_high",
        first_flip(&s, &solver, -1.0, all_loaded)?,
    );
    let (last_front, last_rear) = (
        vehicle.units()[0].road_wheels - 1,
        vehicle.units()[1].road_wheels - 1,
    );
    number(
        "stop.rear_first_up",
        first_flip(&s, &solver, -1.0, |a| on_stop(a, 1, 0))?,
    );
    number(
        "stop.front_last_up",
        first_flip(&s, &solver, -1.0, |a| on_stop(a, 0, last_front))?,
    );
    number(
        "stop.front_first_down",
        first_flip(&s, &solver, 1.0, |a| on_stop(a, 0, 0))?,
    );
    number(
        "stop.rear_last_down",
        first_flip(&s, &solver, 1.0, |a| on_stop(a, 1, last_rear))?,
    );

    // 4.3.4 heights and capability.
    let reach = capability(vehicle, 0.5 / MM)?;
    number(
        "height.front_sprocket_max",
        reach.phases[0].best_height * MM,
    );
    number("height.front_idler_max", reach.phases[1].best_height * MM);
    number("height.hitch_max", reach.phases[2].best_height * MM);
    number("height.rear_idler_max", reach.phases[3].best_height * MM);
    number(
        "height.rear_sprocket_max",
        sweep_max(&s, &solver, |a| a.units[1].sprocket_height())?.units[1].sprocket_height() * MM,
    );
    number(
        "capability.level_sprocket",
        reach.level_sprocket_height * MM,
    );
    number("capability.wall", reach.wall_height() * MM);
    number("capability.improvement", 100.0 * reach.improvement());

    // Table 6.
    let nominal = vehicle.units()[0].suspension.torsion_stiffness;
    for scale in ["0.5", "1.0", "1.5"] {
        let factor: f64 = scale.parse().unwrap_or(1.0);
        let stiffness: Override = format!(
            "units[*].suspension.torsion_stiffness_n_m_per_rad={}",
            factor * nominal
        )
        .parse()
        .map_err(|e: atv_vehicle::OverrideError| ReportError::Model(e.to_string()))?;
        let raw = atv_vehicle::apply_overrides(&raw()?, &[stiffness])?;
        let varied = Vehicle::try_from(&raw).map_err(atv_vehicle::VehicleError::from)?;
        let varied_solver = StaticSolver::new(&varied);
        for stroke in [10, 20, 30] {
            let d = f64::from(stroke) / MM;
            let a = varied_solver.solve_common(d)?;
            number(
                &format!("t6.{scale}kt.{stroke}mm.eta1"),
                a.units[0].pitch.to_degrees(),
            );
            number(
                &format!("t6.{scale}kt.{stroke}mm.contact_length"),
                a.units[0].contact_length * MM,
            );
            number(
                &format!("t6.{scale}kt.{stroke}mm.unloaded"),
                a.units[0].unloaded_wheels as f64,
            );
        }
    }

    // Section 5.1.
    let fz_negative = |a: &StaticAttitude| a.joints[0].loads.force_z < 0.0;
    let flips: Vec<f64> = s
        .changes
        .windows(2)
        .zip(s.attitudes.windows(2))
        .filter(|(_, a)| fz_negative(&a[0]) != fz_negative(&a[1]))
        .map(|(d, _)| {
            boundary(&solver, d[0], d[1], fz_negative).map(|a| a.units[0].pitch.to_degrees())
        })
        .collect::<Result<_, _>>()?;
    let mut band = flips.clone();
    band.sort_by(f64::total_cmp);
    number(
        "s51.fa1z_negative_low",
        band.first().copied().unwrap_or(f64::NAN),
    );
    number(
        "s51.fa1z_negative_high",
        band.last().copied().unwrap_or(f64::NAN),
    );
    let drive_at_eta = |eta: f64| -> Result<atv_dynamics::DriveState, ReportError> {
        let d = stroke_change_for_unit_pitch(vehicle, 0, eta.to_radians())?;
        Ok(solve_drive(
            vehicle,
            DriveMode::Active {
                stroke_changes: vec![d, d],
            },
            DriveCondition {
                speed: 3.0,
                acceleration: 0.0,
                pressure: PressureModel::Quadratic,
            },
        )?)
    };
    let (pitch_up, pitch_down) = (drive_at_eta(3.0)?, drive_at_eta(-3.0)?);
    let mut claim = |id: &str, holds: bool, detail: String| {
        out.insert(id.to_string(), ModelValue::Claim { holds, detail });
    };
    claim(
        "s51.claim.pitch_up_front_pulls",
        pitch_up.joints[0].loads.force_x < 0.0,
        format!("F_A1x = {:+.1} N", pitch_up.joints[0].loads.force_x),
    );
    claim(
        "s51.claim.pitch_down_rear_pushes",
        pitch_down.joints[0].loads.force_x > 0.0,
        format!("F_A1x = {:+.1} N", pitch_down.joints[0].loads.force_x),
    );
    claim(
        "s51.claim.pitch_up_load_to_front",
        pitch_up.joints[0].loads.force_z > 0.0,
        format!("F_A1z = {:+.1} N", pitch_up.joints[0].loads.force_z),
    );

    // Section 5.2: thresholds with η = ±3° inter-unit angle, quadratic pressure.
    let accelerations: Vec<f64> = grid_by_step(-5.0, 5.0, 0.05).collect();
    let thresholds = |mode: DriveMode| -> Vec<f64> {
        let results = acceleration_sweep(
            vehicle,
            &mode,
            3.0,
            PressureModel::Quadratic,
            &accelerations,
        );
        let sweep: Vec<_> = accelerations.iter().copied().zip(results).collect();
        coupling_sign_changes(
            vehicle,
            &mode,
            0,
            3.0,
            PressureModel::Quadratic,
            &sweep,
            1e-5,
        )
    };
    for (name, angle) in [("up", 3.0_f64), ("down", -3.0)] {
        let d = stroke_change_for_relative_pitch(vehicle, 0, angle.to_radians())?;
        let changes = thresholds(DriveMode::Active {
            stroke_changes: vec![d, d],
        });
        out.insert(
            format!("s52.{name}.low"),
            ModelValue::Number(changes.first().copied().unwrap_or(f64::NAN)),
        );
        out.insert(
            format!("s52.{name}.high"),
            ModelValue::Number(changes.last().copied().unwrap_or(f64::NAN)),
        );
    }
    let locked: Vec<f64> = acceleration_sweep(
        vehicle,
        &DriveMode::Locked,
        3.0,
        PressureModel::Quadratic,
        &accelerations,
    )
    .into_iter()
    .map(|r| r.map(|s| s.joints[0].loads.force_x))
    .collect::<Result<_, _>>()?;
    // Floating cylinders take whatever stroke the balance needs; on a vehicle other than
    // the paper's (a calibrated one) that can leave their range at the larger
    // accelerations, or the compliant solve fail there: counted, and the claim is then
    // not confirmed, rather than the whole comparison lost.
    let (mut beyond_stroke, mut failed) = (0, 0);
    let mut compliant = Vec::new();
    for result in acceleration_sweep(
        vehicle,
        &DriveMode::Compliant,
        3.0,
        PressureModel::Quadratic,
        &accelerations,
    ) {
        match result {
            Ok(state) => compliant.push(state.joints[0].loads.force_x),
            Err(atv_dynamics::DriveError::Stroke(_)) => beyond_stroke += 1,
            Err(_) => failed += 1,
        }
    }
    let locked_min = locked.iter().copied().fold(f64::INFINITY, f64::min);
    let at_zero = locked[100];
    out.insert(
        "s52.claim.locked_rear_pushes".to_string(),
        ModelValue::Claim {
            holds: locked_min >= -0.05 && at_zero.abs() < 0.05,
            // Magnitudes at fixed precision: the value at a = 0 is round-off of either sign.
            detail: format!(
                "F_A1x from {:+.1} N (a = −5) to {:+.1} N (a = +5), |F_A1x| = {:.3} N at a = 0",
                locked[0],
                locked[200],
                at_zero.abs()
            ),
        },
    );
    let compliant_max = compliant.iter().map(|f| f.abs()).fold(0.0, f64::max);
    out.insert(
        "s52.claim.compliant_no_force".to_string(),
        ModelValue::Claim {
            holds: compliant_max < 1.0 && beyond_stroke + failed == 0,
            // A bound, not the round-off value itself, so the report is stable.
            detail: match (compliant_max < 1e-6, beyond_stroke + failed) {
                (true, 0) => "|F_A1x| < 1e-6 N over −5…5 m/s²".to_string(),
                (false, 0) => format!("max |F_A1x| = {compliant_max:.3} N"),
                (_, _) => format!(
                    "max |F_A1x| = {compliant_max:.3} N where solved; of {} accelerations, {beyond_stroke} would take \
                     the floating cylinders beyond their stroke, {failed} found no compliant solution",
                    accelerations.len()
                ),
            },
        },
    );

    // Section 5.3 and Tables 7-8, with the paper's knots (every phase's key stroke at its
    // own end): Table 8's sprocket speeds are the key states'.
    let plan = plan_wall_crossing(
        vehicle,
        &PlanRequest::paper(0.4).with_knots(atv_planning::Knots::Paper),
    )?;
    for (i, phase) in plan.phases.iter().enumerate() {
        out.insert(
            format!("s53.t{}", i + 1),
            ModelValue::Number(phase.end - phase.start),
        );
    }
    out.insert(
        "s53.total".to_string(),
        ModelValue::Number(plan.total_duration()),
    );
    for (i, w) in plan.key_sprocket_speeds.iter().enumerate() {
        out.insert(format!("t8.t{i}"), ModelValue::Number(*w));
    }
    for (i, key) in clearances(vehicle, 0.4, 0.5 / MM)?.iter().enumerate() {
        let p = i + 1;
        out.insert(
            format!("t7.phase{p}.stroke_change"),
            ModelValue::Number((key.whole_mm_stroke_change * MM).round()),
        );
        out.insert(
            format!("t7.phase{p}.height"),
            ModelValue::Number(key.phase.height(&key.attitude) * MM),
        );
        out.insert(
            format!("t7.phase{p}.eta1"),
            ModelValue::Number(key.attitude.units[0].pitch.to_degrees()),
        );
        out.insert(
            format!("t7.phase{p}.eta2"),
            ModelValue::Number(key.attitude.units[1].pitch.to_degrees()),
        );
    }

    // Figure 7: is the quadratic pressure ever negative over the stroke range?
    let fine = sweep(vehicle, 0.02 / MM)?;
    let mut worst: Option<(f64, f64, usize)> = None;
    for (d, a) in fine.changes.iter().zip(&fine.attitudes) {
        for (unit, attitude) in a.units.iter().enumerate() {
            let grounded = attitude.grounded_wheels();
            if let Ok(p) =
                Pressure::from_wheels(PressureModel::Quadratic, vehicle.track().width, &grounded)
            {
                let minimum = p.minimum().1;
                if worst.is_none_or(|(m, _, _)| minimum < m) {
                    worst = Some((minimum, *d, unit));
                }
            }
        }
    }
    let (minimum, at, unit) = worst.unwrap_or((0.0, 0.0, 0));
    out.insert(
        "fig7.claim.quadratic_non_negative".to_string(),
        ModelValue::Claim {
            holds: minimum >= 0.0,
            detail: format!(
                "lowest quadratic pressure over the stroke range {:.2} kPa ({} unit, Δs = {:+.2} mm)",
                minimum * 1e-3,
                if unit == 0 { "front" } else { "rear" },
                at * MM
            ),
        },
    );
    Ok(out)
}

/// The vehicle's file form, for overrides: the paper file when it is the paper vehicle.
fn vehicle_raw(vehicle: &Vehicle) -> Result<atv_vehicle::RawVehicle, ReportError> {
    let raw = atv_vehicle::parse_raw(atv_vehicle::PAPER_VEHICLE_JSON)?;
    if Vehicle::try_from(&raw).ok().as_ref() == Some(vehicle) {
        Ok(raw)
    } else {
        Err(ReportError::Model(
            "the paper comparison is computed for the paper vehicle only".to_string(),
        ))
    }
}

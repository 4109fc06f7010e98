//! The pose and every arm solved together: one Newton on (ψ, Z_A, λ, reaches) whose
//! evaluation is one run of each unit's forces at fixed reaches, where the nested solve
//! ([`Assembly::solve_tracks_with`]) balances every arm afresh at each pose it tries.
//!
//! The Jacobian, all analytic: the arms' rows in their reaches are the run's tridiagonal
//! bands and the pose's rows in the reaches the runs' reach rates ([`super::ReachRate`]),
//! the column in λ is the friction's (the residual is linear in λ), and the columns in ψ
//! and Z_A at fixed reaches ([`Evaluated::columns_into`]) the runs' pose rates (every
//! envelope moving with the rigid chain against the ground, which moves with the
//! placement), the bar law's pitch rate and the arm bounds' (wheels pinned at a bound
//! following it). (Forward-differenced once per solve and carried by Broyden's update,
//! 2026-12-21, these columns cost two evaluations a solve and, stale, a third step: 14 %
//! more instructions on the 400 mm replay.) The step eliminates the reaches (a
//! tridiagonal solve per unit); the 3 × 3 Schur complement left is the pose's Jacobian
//! with the arms balanced, handed on as the nested solve's carried Jacobian. A wheel the
//! clamp holds at a bound of its range is pinned to the bound, which moves with the unit's
//! pitch. The arms are balanced (to [`PRESOLVE_TOLERANCE`]) before the first step; the
//! solve gives up — the nested one decides — after [`MAX_ITERATIONS`], on a line search
//! that fails, or beyond one largest step from its start.

use atv_numeric::{TridiagonalFactors, solve_small};

use super::{
    ARMS_TOLERANCE, ArmBands, Balance, BarAt, MAX_REACH_STEP, Placement, PoseJacobian, RunForces,
    TRACK_TOLERANCE, TrackSolution, TrackState, UnitFrame, snap_to_bounds,
};
use crate::assembly::{Assembly, Rigid};

/// How far the arms are balanced at the start before the coupled Newton takes over
/// (reach units): measured on the 400 mm wall replay, the fewest force runs in all
/// (1e-13, the nested solve's, costs 3 % more; 1e-4 as much; 1e-2 leaves the Newton too
/// far out).
const PRESOLVE_TOLERANCE: f64 = 1e-6;
/// The arms' residual weighed against the pose's scaled one in the line search's merit.
const ARMS_WEIGHT: f64 = 1e3;
/// The largest reach (sin of the arm angle) a step may take an arm to: inside the arm
/// law's domain.
const MAX_REACH: f64 = 0.999;
/// Most Newton steps: the carried-Jacobian Newton's budget. Where a step moves an arm
/// far (a 5 mm step as a unit tips over an edge) the reach cap walks it there in 13–30
/// steps with the merit falling all the way; at 12 the nested solve took over, and from
/// the same start it can find another root (at a 746 mm step down at +25 mm, one with the
/// link's rear hitch in the ground, where 1 mm steps and this Newton follow the branch).
const MAX_ITERATIONS: usize = 30;
/// Below this merit the Newton step's trial is evaluated without the Jacobian's parts
/// first: from there one step usually takes the merit below the tolerance's (~1e-20).
/// On the 400 mm wall replay the last step of 88 % of the solves starts below it (most at
/// 1e-13 to 1e-10), their other steps above it.
const CONVERGING_MERIT: f64 = 1e-9;
/// Most halvings of a step.
const MAX_BACKTRACKS: usize = 6;

/// Whether a wheel is held at a bound of its arm's range (the residual's clamp holds it
/// there), and at which.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Pin {
    None,
    Free,
    Stop,
}

/// The columns of the coupled Jacobian in ψ and Z_A at fixed reaches (pinned wheels
/// following their bounds): the pose's rows and every unit's arms' rows.
#[derive(Default)]
struct PoseColumns {
    pose: [[f64; 3]; 2],
    arms: Vec<Vec<[f64; 2]>>,
}

/// The coupled Newton's buffers, one set per thread (a solve at every step of a crossing).
#[derive(Default)]
struct CoupledWork {
    s: Vec<Vec<f64>>,
    here: Evaluated,
    trial: Evaluated,
    st: Vec<Vec<f64>>,
    ds: Vec<Vec<f64>>,
    responses: Vec<[Vec<f64>; 3]>,
    columns: PoseColumns,
    factors: TridiagonalFactors,
    column: Vec<f64>,
    pins: Vec<Vec<Pin>>,
}

thread_local! {
    static COUPLED: std::cell::RefCell<CoupledWork> = std::cell::RefCell::new(CoupledWork::default());
}

/// One unit's share of an evaluation.
#[derive(Default)]
struct UnitWork {
    /// The unit's frame in the pose evaluated (the tracks are built on it at the end).
    frame: Option<UnitFrame>,
    forces: RunForces,
    bars: Vec<BarAt>,
    residual: Vec<f64>,
    bands: ArmBands,
    /// The reach bounds (stop, free) in this pose.
    low: f64,
    high: f64,
    /// c, the arms' residual scale.
    scale: f64,
    /// ∂(stop bound)/∂(unit pitch) and ∂(free bound)/∂(unit pitch): cos of each angle.
    stop_rate: f64,
    free_rate: f64,
    /// ∂(the unit's weight's moment about the frame origin)/∂ψ.
    weight_moment_rate: f64,
}

/// An evaluation at (x, reaches): the pose's residual, ∂/∂λ of it, and every unit's.
#[derive(Default)]
struct Evaluated {
    residual: [f64; 3],
    traction_column: [f64; 3],
    units: Vec<UnitWork>,
}

impl Evaluated {
    /// Which wheels the clamp holds at a bound at `reaches`, unit by unit.
    #[cfg(test)]
    fn pins(&self, reaches: &[Vec<f64>]) -> Vec<Vec<Pin>> {
        let mut pins = Vec::new();
        self.pins_into(reaches, &mut pins);
        pins
    }

    /// [`Self::pins`] into `pins` (its buffers reused: this runs at every Newton step).
    fn pins_into(&self, reaches: &[Vec<f64>], pins: &mut Vec<Vec<Pin>>) {
        pins.resize_with(self.units.len().min(reaches.len()), Vec::new);
        for ((unit, s), pins) in self.units.iter().zip(reaches).zip(pins.iter_mut()) {
            pins.clear();
            pins.extend(s.iter().zip(&unit.bars).map(|(s, bar)| {
                if s.to_bits() == unit.high.to_bits() && bar.free >= unit.high {
                    Pin::Free
                } else if s.to_bits() == unit.low.to_bits() && bar.free <= unit.low {
                    Pin::Stop
                } else {
                    Pin::None
                }
            }));
        }
    }

    /// The columns in ψ and Z_A at the reaches `reaches` it was evaluated at, wheels held
    /// at a bound by `pins` following it, at traction utilisation `lambda`, into
    /// `columns`: from the runs' pose rates, the bar law's pitch rate and the bounds'.
    fn columns_into(
        &self,
        reaches: &[Vec<f64>],
        pins: &[Vec<Pin>],
        lambda: f64,
        columns: &mut PoseColumns,
    ) {
        // The unit's pitch turns with ψ, not with Z_A.
        const PITCH_RATE: [f64; 2] = [1.0, 0.0];
        columns.pose = [[0.0; 3]; 2];
        columns.arms.resize_with(self.units.len(), Vec::new);
        for (unit, (work, arms)) in self.units.iter().zip(columns.arms.iter_mut()).enumerate() {
            let n = work.residual.len();
            arms.clear();
            arms.resize(n, [0.0; 2]);
            let forces = &work.forces;
            for (column, rate) in columns.pose.iter_mut().zip(&forces.pose_rates) {
                for (entry, row) in column.iter_mut().zip(rate.pose_rows(lambda)) {
                    *entry += row;
                }
            }
            columns.pose[0][1] += work.weight_moment_rate;
            for k in 0..n {
                let pin = pins
                    .get(unit)
                    .and_then(|p| p.get(k))
                    .copied()
                    .unwrap_or(Pin::None);
                let bar = &work.bars[k];
                let bound_rate = match pin {
                    Pin::Free => Some(work.free_rate),
                    Pin::Stop => Some(work.stop_rate),
                    Pin::None => None,
                };
                for q in 0..2 {
                    if let Some(bound_rate) = bound_rate {
                        // The reach follows its bound (its own row stays zero): the
                        // neighbours' rows and the pose's move with it.
                        let ds = bound_rate * PITCH_RATE[q];
                        for (entry, row) in columns.pose[q]
                            .iter_mut()
                            .zip(forces.reach_rates[k].pose_rows(lambda))
                        {
                            *entry += row * ds;
                        }
                        if k > 0 {
                            arms[k - 1][q] += work.bands.upper[k - 1] * ds;
                        }
                        if k + 1 < n {
                            arms[k + 1][q] += work.bands.lower[k + 1] * ds;
                        }
                        continue;
                    }
                    // r = s − clamp(s + (bar load − ground load) / c, stop, free).
                    arms[k][q] += if bar.free >= work.high {
                        -work.free_rate * PITCH_RATE[q]
                    } else if bar.free <= work.low {
                        -work.stop_rate * PITCH_RATE[q]
                    } else {
                        let reach = reaches[unit][k];
                        let cos = (1.0 - reach * reach).max(f64::MIN_POSITIVE).sqrt();
                        let carried = forces.pose_carried[k][q];
                        // The load is F_z − F_x tan θ, θ fixed with the reach.
                        let load_rate = carried.y - carried.x * reach / cos;
                        -(bar.pitch_rate * PITCH_RATE[q] - load_rate) / work.scale
                    };
                }
            }
        }
    }

    /// The line search's merit and whether it has converged.
    fn merit(&self, scales: &[f64; 3]) -> (f64, bool) {
        let mut merit = 0.0;
        let mut pose = 0.0_f64;
        for (r, s) in self.residual.iter().zip(scales) {
            merit += (r / s) * (r / s);
            pose = pose.max((r / s).abs());
        }
        let mut arms = 0.0_f64;
        for unit in &self.units {
            for r in &unit.residual {
                merit += (r * ARMS_WEIGHT) * (r * ARMS_WEIGHT);
                arms = arms.max(r.abs());
            }
        }
        (merit, pose <= TRACK_TOLERANCE && arms <= ARMS_TOLERANCE)
    }
}

/// Where an evaluation takes the arms' reaches from.
#[derive(Clone, Copy)]
enum Arms<'a> {
    /// Held where they are: wheels `pins` holds at a bound put on it, and with `project`
    /// every reach held to the pose's range.
    Held { pins: &'a [Vec<Pin>], project: bool },
    /// Balanced first, from `starts`, to `tolerance` (the start's presolve): the
    /// evaluation is the balance's last run.
    Balanced {
        starts: &'a [Vec<f64>],
        tolerance: f64,
    },
}

impl Assembly<'_> {
    /// Every unit's run at x with its reaches from `arms` into `reaches` and `out`: the
    /// residuals, and with `jacobian` the bands, reach rates and the λ column. `None`
    /// outside the model, when the reaches do not fit the units or an arm balance fails.
    #[allow(clippy::too_many_arguments)]
    fn coupled_evaluate(
        &self,
        rigid: &Rigid<'_>,
        placement: &Placement<'_>,
        x: &[f64; 3],
        reaches: &mut [Vec<f64>],
        arms: Arms<'_>,
        jacobian: bool,
        out: &mut Evaluated,
    ) -> Option<()> {
        let pose = self.pose(&rigid.shape, x[0], x[1])?;
        let ground = placement.ground(placement.offset(&pose, self.envelope_radius));
        let offset_rate = placement.offset_rate(&pose);
        let traction = x[2];
        let mut balance = Balance::new(self.weight);
        let mut by_traction = Balance::new(0.0);
        out.units.resize_with(self.unit_count(), UnitWork::default);
        for (unit, work) in out.units.iter_mut().enumerate() {
            let mut frame = self.unit_frame(&pose, &ground, unit).ok()?;
            if jacobian {
                frame.with_pose_rates(&pose, offset_rate);
            }
            let s = reaches.get_mut(unit)?;
            work.scale = frame.law.stiffness * frame.arm_length;
            work.low = frame.low;
            work.high = frame.high;
            work.stop_rate = frame.pitched.stop_sin_cos().1;
            work.free_rate = frame.pitched.free_sin_cos().1;
            match arms {
                Arms::Held { pins, project } => {
                    (s.len() == frame.wheel_count()).then_some(())?;
                    // A wheel held at a bound stays on it: the bound moves with the unit's
                    // pitch.
                    if let Some(pins) = pins.get(unit) {
                        for (s, pin) in s.iter_mut().zip(pins) {
                            match pin {
                                Pin::Free => *s = frame.high,
                                Pin::Stop => *s = frame.low,
                                Pin::None => {}
                            }
                        }
                    }
                    // A step's reaches are held to this pose's range: no balance lies
                    // outside it, and a wheel stepped past its stop (or its free hang)
                    // lands on it, where the clamp holds it, instead of stalling the line
                    // search against the kink.
                    if project {
                        for s in s.iter_mut() {
                            *s = s.clamp(frame.low, frame.high);
                        }
                    }
                    frame.residual_with_bars(
                        s,
                        work.scale,
                        true,
                        &mut work.residual,
                        &mut work.bars,
                        &mut work.forces,
                    );
                }
                Arms::Balanced { starts, tolerance } => {
                    let start = starts.get(unit).map_or(&[][..], Vec::as_slice);
                    frame
                        .solve_into(
                            start,
                            tolerance,
                            s,
                            &mut work.forces,
                            Some((&mut work.residual, &mut work.bars)),
                        )
                        .ok()?;
                }
            }
            for (part, touch, normal_force) in &work.forces.bearings {
                let bearing = frame.bearing(*part, touch, *normal_force);
                balance.bear(&bearing, traction);
                if jacobian {
                    // ∂/∂λ of 2 N (n + λ μ t): the bearing's force at λ = 1 less at 0.
                    let f = 2.0 * (bearing.force(1.0) - bearing.force(0.0));
                    by_traction.force += f;
                    by_traction.moment += bearing.point.x * f.y - bearing.point.y * f.x;
                }
            }
            self.bear_weight(&mut balance, &pose, unit);
            if jacobian {
                frame.residual_bands_into(&work.bars, &work.forces, work.scale, &mut work.bands);
                let weight = self.vehicle.units()[unit].mass * self.vehicle.gravity();
                work.weight_moment_rate = -weight * self.centre_of_mass(&pose, unit).1;
            }
            work.frame = Some(frame);
        }
        out.residual = balance.residual();
        out.traction_column = by_traction.residual();
        Some(())
    }

    /// The equilibrium from (ψ, Z_A, λ) = `start` and the arms' `reaches`, pose and arms
    /// solved together; `None` where this Newton does not converge (the nested solve is
    /// the fallback).
    pub(super) fn solve_coupled(
        &self,
        rigid: &Rigid<'_>,
        placement: &Placement<'_>,
        start: (f64, f64, f64),
        reaches: &[Vec<f64>],
    ) -> Option<TrackSolution> {
        let mut work = COUPLED.with_borrow_mut(std::mem::take);
        let solved = self.solve_coupled_with(rigid, placement, start, reaches, &mut work);
        COUPLED.with_borrow_mut(|pool| *pool = work);
        solved
    }

    fn solve_coupled_with(
        &self,
        rigid: &Rigid<'_>,
        placement: &Placement<'_>,
        start: (f64, f64, f64),
        reaches: &[Vec<f64>],
        pool: &mut CoupledWork,
    ) -> Option<TrackSolution> {
        let CoupledWork {
            s,
            here,
            trial,
            st,
            ds,
            responses,
            columns,
            factors,
            column,
            pins,
        } = pool;
        let span = self.vehicle.units()[0].pivot_span;
        let scales = [self.weight, self.weight * span, self.weight];
        let max_step = [0.05, 0.02, 0.5];
        let mut x = [start.0, start.1, start.2];
        let origin = x;
        // The arms balanced at the start first: held at a nearby pose's reaches, a wheel
        // a millimetre into the ground carries the weight of the vehicle. The balance's
        // last run is the first evaluation.
        s.resize_with(self.unit_count(), Vec::new);
        let presolve = Arms::Balanced {
            starts: reaches,
            tolerance: PRESOLVE_TOLERANCE,
        };
        self.coupled_evaluate(rigid, placement, &x, s, presolve, true, here)?;
        here.pins_into(s, pins);
        let (mut merit, mut converged) = here.merit(&scales);
        let mut reduced: Option<PoseJacobian> = None;
        for buffer in [&mut *st, &mut *ds] {
            buffer.clone_from(s);
        }
        let mut iterations = 0;
        while !converged {
            if iterations == MAX_ITERATIONS {
                return None;
            }
            iterations += 1;
            here.columns_into(s, pins, x[2], columns);
            // The Schur complement S = A − B T⁻¹ C and its right-hand side −R + B T⁻¹ g,
            // with the reaches' responses T⁻¹ g and T⁻¹ C kept for the step.
            let mut schur = [[0.0; 3]; 3];
            for (row, schur_row) in schur.iter_mut().enumerate() {
                *schur_row = [
                    columns.pose[0][row],
                    columns.pose[1][row],
                    here.traction_column[row],
                ];
            }
            let mut rhs = [-here.residual[0], -here.residual[1], -here.residual[2]];
            responses.resize_with(here.units.len(), Default::default);
            let lambda = x[2];
            for ((work_u, solved), arms) in here
                .units
                .iter()
                .zip(responses.iter_mut())
                .zip(&columns.arms)
            {
                // One elimination of the arms' band for its three right-hand sides.
                let bands = &work_u.bands;
                let (lower, diagonal, upper) = (&bands.lower, &bands.diagonal, &bands.upper);
                factors.factor(lower, diagonal, upper).ok()?;
                for (k, target) in solved.iter_mut().enumerate() {
                    column.clear();
                    if k == 0 {
                        column.extend_from_slice(&work_u.residual);
                    } else {
                        column.extend(arms.iter().map(|c| c[k - 1]));
                    }
                    factors
                        .solve_into(lower, diagonal, upper, column, target)
                        .ok()?;
                }
                // B: the pose's rows in this unit's reaches, at λ.
                for (j, rate) in work_u.forces.reach_rates.iter().enumerate() {
                    let b = rate.pose_rows(lambda);
                    for row in 0..3 {
                        rhs[row] += b[row] * solved[0][j];
                        schur[row][0] -= b[row] * solved[1][j];
                        schur[row][1] -= b[row] * solved[2][j];
                    }
                }
            }
            let dx = solve_small(&schur, &rhs, 3).ok()?;
            reduced = Some(schur);
            // ds = −T⁻¹ g − T⁻¹ C dx.
            for (d, [g, c_psi, c_z]) in ds.iter_mut().zip(responses.iter()) {
                d.clear();
                d.extend((0..g.len()).map(|j| -g[j] - c_psi[j] * dx[0] - c_z[j] * dx[1]));
            }
            let longest_reach = ds.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
            let mut alpha: f64 = 1.0;
            for i in 0..3 {
                if dx[i].abs() * alpha > max_step[i] {
                    alpha = max_step[i] / dx[i].abs();
                }
            }
            if longest_reach * alpha > MAX_REACH_STEP {
                alpha = MAX_REACH_STEP / longest_reach;
            }
            // Near the root the next trial most likely converges: it is evaluated without
            // the Jacobian's parts (made at the trial only where it does not).
            let converging = merit < CONVERGING_MERIT;
            // A trial at `xt`, its reaches `st` held (wheels pinned at a bound on it).
            let held = |xt: &[f64; 3], st: &mut [Vec<f64>], jacobian: bool, out: &mut Evaluated| {
                let arms = Arms::Held {
                    pins: pins.as_slice(),
                    project: true,
                };
                self.coupled_evaluate(rigid, placement, xt, st, arms, jacobian, out)
            };
            let mut accepted = None;
            for _ in 0..=MAX_BACKTRACKS {
                let xt = [
                    x[0] + alpha * dx[0],
                    x[1] + alpha * dx[1],
                    x[2] + alpha * dx[2],
                ];
                // Held to the trial pose's range in the evaluation, not to this one's: the
                // bounds move with the unit's pitch (a wheel on its stop follows it).
                for ((t, s), d) in st.iter_mut().zip(s.iter()).zip(ds.iter()) {
                    t.clear();
                    t.extend(
                        s.iter()
                            .zip(d)
                            .map(|(s, d)| (s + alpha * d).clamp(-MAX_REACH, MAX_REACH)),
                    );
                }
                if held(&xt, st, !converging, trial).is_some() {
                    let (m, c) = trial.merit(&scales);
                    if m < (1.0 - 2e-4 * alpha) * merit {
                        accepted = Some((xt, m, c));
                        break;
                    }
                }
                alpha *= 0.5;
            }
            // A line search that leads nowhere: the nested solve decides.
            let (xt, m, c) = accepted?;
            if converging && !c {
                // The same run again, with the Jacobian's parts (the reaches are held
                // where the first left them: the same residual, bit for bit).
                held(&xt, st, true, trial)?;
            }
            // A local solve: an equilibrium further than one largest step from the start
            // is another branch's (the nested solve, with its settling, decides there).
            if (0..3).any(|i| (xt[i] - origin[i]).abs() > max_step[i]) {
                return None;
            }
            x = xt;
            std::mem::swap(s, st);
            merit = m;
            converged = c;
            std::mem::swap(here, trial);
            here.pins_into(s, pins);
        }
        let mut moved = false;
        for (reaches, unit) in s.iter_mut().zip(&here.units) {
            moved |= snap_to_bounds(reaches, unit.low, unit.high);
        }
        // The last evaluation's runs are the tracks' where no arm moved.
        let known: Vec<(&RunForces, &UnitFrame)> = if moved {
            Vec::new()
        } else {
            here.units
                .iter()
                .map(|u| Some((&u.forces, u.frame.as_ref()?)))
                .collect::<Option<_>>()
                .unwrap_or_default()
        };
        let TrackState {
            residual,
            tracks,
            offset,
        } = self.track_state(rigid, placement, &x, s, &known)?;
        Some(TrackSolution {
            link_angle: x[0],
            hitch_height: x[1],
            traction_utilisation: x[2],
            offset,
            tracks,
            residuals: residual,
            iterations,
            jacobian: reduced,
        })
    }
}

#[cfg(test)]
impl Assembly<'_> {
    /// How far the coupled Newton's ψ and Z_A columns at (x, reaches) are from central
    /// differences (steps of 1e-9 rad and 1e-9 m, wheels the clamp holds at a bound
    /// following it): the largest difference relative to the largest entry of its kind
    /// (force rows, the moment row, the arms' rows), with the number of entries compared.
    /// `None` outside the model; none compared while a contact is starting or the contacts
    /// change under a difference, nor the rows of wheels whose clamp is within 1e-6 of a
    /// bound (a difference straddles the kink).
    pub(crate) fn pose_column_mismatch(
        &self,
        rigid: &Rigid<'_>,
        placement: &Placement<'_>,
        x: [f64; 3],
        reaches: &[Vec<f64>],
    ) -> Option<(f64, usize)> {
        let mut s = reaches.to_vec();
        let mut here = Evaluated::default();
        let held = |pins| Arms::Held {
            pins,
            project: false,
        };
        self.coupled_evaluate(rigid, placement, &x, &mut s, held(&[]), true, &mut here)?;
        let pins = here.pins(&s);
        self.coupled_evaluate(rigid, placement, &x, &mut s, held(&pins), true, &mut here)?;
        let contacts = |e: &Evaluated| -> Vec<usize> {
            e.units.iter().map(|u| u.forces.bearings.len()).collect()
        };
        if here.units.iter().any(|u| u.forces.contact_starting()) {
            return Some((0.0, 0));
        }
        let mut analytic = PoseColumns::default();
        here.columns_into(&s, &pins, x[2], &mut analytic);
        // Central differences: a contact a few micrometres in is inside the contact law's
        // smoothing, where a forward difference's error is a few per cent.
        let step = 1e-9;
        // (force rows, moment row, arms' rows) of each column: analytic, differenced.
        let mut pairs: [Vec<(f64, f64)>; 3] = Default::default();
        for q in 0..2 {
            let mut sides: [Evaluated; 2] = Default::default();
            for (side, sign) in sides.iter_mut().zip([1.0, -1.0]) {
                let mut moved = x;
                moved[q] += sign * step;
                let mut reaches = s.clone();
                self.coupled_evaluate(
                    rigid,
                    placement,
                    &moved,
                    &mut reaches,
                    held(&pins),
                    false,
                    side,
                )?;
                if contacts(side) != contacts(&here) {
                    return Some((0.0, 0));
                }
            }
            let [up, down] = &sides;
            for row in 0..3 {
                let kind = if row == 1 { 1 } else { 0 };
                let differenced = (up.residual[row] - down.residual[row]) / (2.0 * step);
                pairs[kind].push((analytic.pose[q][row], differenced));
            }
            for (unit, (a, b)) in up.units.iter().zip(&down.units).enumerate() {
                let work = &here.units[unit];
                for (k, (a, b)) in a.residual.iter().zip(&b.residual).enumerate() {
                    // A clamp within 1e-6 of a bound: the difference straddles its kink.
                    let free = work.bars[k].free;
                    if pins[unit][k] == Pin::None
                        && ((free - work.low).abs() < 1e-6 || (free - work.high).abs() < 1e-6)
                    {
                        continue;
                    }
                    pairs[2].push((analytic.arms[unit][k][q], (a - b) / (2.0 * step)));
                }
            }
        }
        let mut worst = 0.0_f64;
        let mut compared = 0;
        for kind in &pairs {
            let largest = kind
                .iter()
                .fold(f64::MIN_POSITIVE, |m, (a, d)| m.max(a.abs()).max(d.abs()));
            for (a, d) in kind {
                worst = worst.max((a - d).abs() / largest);
                compared += 1;
            }
        }
        Some((worst, compared))
    }
}

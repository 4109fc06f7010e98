//! The pose and every arm solved together: one Newton on (ψ, Z_A, λ, reaches) whose
//! evaluation is one run of each unit's forces at fixed reaches, where the nested solve
//! ([`Assembly::solve_tracks_with`]) balances every arm afresh at each pose it tries.
//!
//! The Jacobian: the arms' rows in their reaches are the run's tridiagonal bands and the
//! pose's rows in the reaches the runs' reach rates ([`super::ReachRate`]; both
//! analytic), the column in λ is the friction's (the residual is linear in λ), and the
//! columns in ψ and Z_A forward differences at fixed reaches at the start, carried by
//! Broyden's update after (and differenced afresh where a step does not cut the pose's
//! residual fivefold, or leads nowhere). The step eliminates the reaches (a tridiagonal solve per unit); the 3 × 3
//! Schur complement left is the pose's Jacobian with the arms balanced, handed on as the
//! nested solve's carried Jacobian. A wheel the clamp holds at a bound of its range is
//! pinned to the bound, which moves with the unit's pitch. The arms are balanced (to
//! [`PRESOLVE_TOLERANCE`]) before the first step; the solve gives up — the nested one
//! decides — after [`MAX_ITERATIONS`], on a line search that fails with fresh columns, or
//! beyond one largest step from its start.

use atv_numeric::{solve_small, solve_tridiagonal_into};

use super::{
    ARMS_TOLERANCE, ArmBands, Balance, BarAt, MAX_REACH_STEP, Placement, PoseJacobian, RunForces,
    TRACK_TOLERANCE, TrackSolution, TrackState, snap_to_bounds,
};
use crate::assembly::{Assembly, Rigid};

/// How far the arms are balanced at the start before the coupled Newton takes over
/// (reach units): measured on the 400 mm wall replay, the fewest force runs in all
/// (1e-13, the nested solve's, costs 3 % more; 1e-4 as much; 1e-2 leaves the Newton too
/// far out).
const PRESOLVE_TOLERANCE: f64 = 1e-6;
/// The arms' residual weighed against the pose's scaled one in the line search's merit.
const ARMS_WEIGHT: f64 = 1e3;
/// Forward-difference steps in ψ (rad) and Z_A (m).
const STEPS: [f64; 2] = [1e-8, 1e-8];
/// The largest reach (sin of the arm angle) a step may take an arm to: inside the arm
/// law's domain.
const MAX_REACH: f64 = 0.999;
/// Most Newton steps.
const MAX_ITERATIONS: usize = 12;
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

/// The columns of the coupled Jacobian in ψ and Z_A at fixed reaches: the pose's rows and
/// every unit's arms' rows.
#[derive(Default)]
struct PoseColumns {
    pose: [[f64; 3]; 2],
    arms: Vec<Vec<[f64; 2]>>,
}

impl PoseColumns {
    /// Broyden's update with the step from (x, s) (evaluated as `before`) to (xt, st)
    /// (`after`): the change the analytic columns (reaches, λ) do not explain is charged
    /// to the ψ and Z_A columns. Wheels held at a bound take no part (their reach follows
    /// the bound).
    #[allow(clippy::too_many_arguments)]
    fn broyden(
        &mut self,
        x: &[f64; 3],
        xt: &[f64; 3],
        s: &[Vec<f64>],
        st: &[Vec<f64>],
        pins: &[Vec<Pin>],
        before: &Evaluated,
        after: &Evaluated,
    ) {
        let step = [xt[0] - x[0], xt[1] - x[1]];
        let squared = step[0] * step[0] + step[1] * step[1];
        if squared <= 0.0 {
            return;
        }
        let lambda_step = xt[2] - x[2];
        let reach_step = |unit: usize, k: usize| {
            let pinned = pins
                .get(unit)
                .and_then(|p| p.get(k))
                .is_some_and(|p| *p != Pin::None);
            if pinned {
                0.0
            } else {
                st[unit][k] - s[unit][k]
            }
        };
        let mut explained: [f64; 3] = std::array::from_fn(|row| {
            before.traction_column[row] * lambda_step
                + self.pose[0][row] * step[0]
                + self.pose[1][row] * step[1]
        });
        for (unit, work) in before.units.iter().enumerate() {
            for (k, rate) in work.forces.reach_rates.iter().enumerate() {
                let b = rate.pose_rows(x[2]);
                let d = reach_step(unit, k);
                for (explained, b) in explained.iter_mut().zip(b) {
                    *explained += b * d;
                }
            }
        }
        for (row, explained) in explained.iter().enumerate() {
            let miss = after.residual[row] - before.residual[row] - explained;
            self.pose[0][row] += miss * step[0] / squared;
            self.pose[1][row] += miss * step[1] / squared;
        }
        for (unit, (arms, (b, a))) in self
            .arms
            .iter_mut()
            .zip(before.units.iter().zip(&after.units))
            .enumerate()
        {
            let n = arms.len();
            for (k, column) in arms.iter_mut().enumerate() {
                if pins[unit][k] != Pin::None {
                    continue;
                }
                let bands = &b.bands;
                let mut explained = bands.diagonal[k] * reach_step(unit, k)
                    + column[0] * step[0]
                    + column[1] * step[1];
                if k > 0 {
                    explained += bands.lower[k] * reach_step(unit, k - 1);
                }
                if k + 1 < n {
                    explained += bands.upper[k] * reach_step(unit, k + 1);
                }
                let miss = a.residual[k] - b.residual[k] - explained;
                column[0] += miss * step[0] / squared;
                column[1] += miss * step[1] / squared;
            }
        }
    }
}

/// The coupled Newton's buffers, one set per thread (a solve at every step of a crossing).
#[derive(Default)]
struct CoupledWork {
    s: Vec<Vec<f64>>,
    here: Evaluated,
    trial: Evaluated,
    shifted: Evaluated,
    held: Vec<Vec<f64>>,
    st: Vec<Vec<f64>>,
    ds: Vec<Vec<f64>>,
    responses: Vec<[Vec<f64>; 3]>,
    columns: PoseColumns,
    work: Vec<f64>,
    y: Vec<f64>,
    column: Vec<f64>,
}

thread_local! {
    static COUPLED: std::cell::RefCell<CoupledWork> = std::cell::RefCell::new(CoupledWork::default());
}

/// One unit's share of an evaluation.
#[derive(Default)]
struct UnitWork {
    forces: RunForces,
    bars: Vec<BarAt>,
    residual: Vec<f64>,
    bands: ArmBands,
    /// The reach bounds (stop, free) in this pose.
    low: f64,
    high: f64,
    /// c, the arms' residual scale.
    scale: f64,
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
    fn pins(&self, reaches: &[Vec<f64>]) -> Vec<Vec<Pin>> {
        self.units
            .iter()
            .zip(reaches)
            .map(|(unit, s)| {
                s.iter()
                    .zip(&unit.bars)
                    .map(|(s, bar)| {
                        if s.to_bits() == unit.high.to_bits() && bar.free >= unit.high {
                            Pin::Free
                        } else if s.to_bits() == unit.low.to_bits() && bar.free <= unit.low {
                            Pin::Stop
                        } else {
                            Pin::None
                        }
                    })
                    .collect()
            })
            .collect()
    }

    /// The pose's scaled residual, max-norm.
    fn pose_norm(&self, scales: &[f64; 3]) -> f64 {
        self.residual
            .iter()
            .zip(scales)
            .fold(0.0_f64, |m, (r, s)| m.max((r / s).abs()))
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

impl Assembly<'_> {
    /// Every unit's run at x with its reaches held at `reaches` into `out`: the residuals,
    /// and with `jacobian` the bands, reach rates and the λ column. `None` outside the
    /// model or when the reaches do not fit the units.
    #[allow(clippy::too_many_arguments)]
    fn coupled_evaluate(
        &self,
        rigid: &Rigid<'_>,
        placement: &Placement<'_>,
        x: &[f64; 3],
        reaches: &mut [Vec<f64>],
        pins: &[Vec<Pin>],
        jacobian: bool,
        out: &mut Evaluated,
    ) -> Option<()> {
        let pose = self.pose(&rigid.shape, x[0], x[1])?;
        let ground = placement.ground(placement.offset(&pose, self.envelope_radius));
        let traction = x[2];
        let mut balance = Balance::new(self.weight);
        let mut by_traction = Balance::new(0.0);
        out.units.resize_with(self.unit_count(), UnitWork::default);
        for (unit, work) in out.units.iter_mut().enumerate() {
            let frame = self.unit_frame(&pose, &ground, unit).ok()?;
            let s = reaches.get_mut(unit)?;
            (s.len() == frame.wheel_count()).then_some(())?;
            // A wheel held at a bound stays on it: the bound moves with the unit's pitch.
            if let Some(pins) = pins.get(unit) {
                for (s, pin) in s.iter_mut().zip(pins) {
                    match pin {
                        Pin::Free => *s = frame.high,
                        Pin::Stop => *s = frame.low,
                        Pin::None => {}
                    }
                }
            }
            work.scale = frame.law.stiffness * frame.arm_length;
            work.low = frame.low;
            work.high = frame.high;
            frame.residual_with_bars(
                s,
                work.scale,
                true,
                &mut work.residual,
                &mut work.bars,
                &mut work.forces,
            );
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
            }
        }
        out.residual = balance.residual();
        out.traction_column = by_traction.residual();
        Some(())
    }

    /// The ψ and Z_A columns at (x, s) (evaluated as `here`) by forward differences at
    /// fixed reaches (pinned wheels following their bounds), into `columns`.
    #[allow(clippy::too_many_arguments)]
    fn difference_columns(
        &self,
        rigid: &Rigid<'_>,
        placement: &Placement<'_>,
        x: &[f64; 3],
        s: &[Vec<f64>],
        pins: &[Vec<Pin>],
        here: &Evaluated,
        held: &mut Vec<Vec<f64>>,
        shifted: &mut Evaluated,
        columns: &mut PoseColumns,
    ) -> Option<()> {
        columns.pose = [[0.0; 3]; 2];
        columns.arms.resize_with(here.units.len(), Vec::new);
        for (unit, arms) in columns.arms.iter_mut().enumerate() {
            arms.clear();
            arms.resize(here.units[unit].residual.len(), [0.0; 2]);
        }
        for (i, step) in STEPS.iter().enumerate() {
            let mut moved = *x;
            moved[i] += step;
            held.resize_with(s.len(), Vec::new);
            for (h, s) in held.iter_mut().zip(s) {
                h.clone_from(s);
            }
            self.coupled_evaluate(rigid, placement, &moved, held, pins, false, shifted)?;
            for row in 0..3 {
                columns.pose[i][row] = (shifted.residual[row] - here.residual[row]) / step;
            }
            for ((arms, a), b) in columns.arms.iter_mut().zip(&shifted.units).zip(&here.units) {
                for ((column, a), b) in arms.iter_mut().zip(&a.residual).zip(&b.residual) {
                    column[i] = (a - b) / step;
                }
            }
        }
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
            shifted,
            held,
            st,
            ds,
            responses,
            columns,
            work,
            y,
            column,
        } = pool;
        let span = self.vehicle.units()[0].pivot_span;
        let scales = [self.weight, self.weight * span, self.weight];
        let max_step = [0.05, 0.02, 0.5];
        let mut x = [start.0, start.1, start.2];
        let origin = x;
        // The arms balanced at the start first: held at a nearby pose's reaches, a wheel
        // a millimetre into the ground carries the weight of the vehicle.
        self.track_residual(rigid, placement, &x, reaches, PRESOLVE_TOLERANCE, s)?;
        self.coupled_evaluate(rigid, placement, &x, s, &[], true, here)?;
        let mut pins = here.pins(s);
        let (mut merit, mut converged) = here.merit(&scales);
        let mut reduced: Option<PoseJacobian> = None;
        for buffer in [&mut *held, &mut *st, &mut *ds] {
            buffer.clone_from(s);
        }
        // The ψ and Z_A columns are differenced at the first step (not before: one start
        // in 20 on the 400 mm replay needs no step). (Carried from the step before, as the
        // pose's Jacobian is, they cost more than they save: measured, 5 % more
        // instructions on the 400 mm replay.)
        let mut fresh = false;
        let mut last_norm = f64::INFINITY;
        let mut iterations = 0;
        while !converged {
            if iterations == MAX_ITERATIONS {
                return None;
            }
            iterations += 1;
            // Differenced afresh where Broyden's columns stop cutting the pose's residual
            // fivefold a step.
            let norm = here.pose_norm(&scales);
            if iterations == 1 || (!fresh && norm > 0.2 * last_norm) {
                self.difference_columns(
                    rigid, placement, &x, s, &pins, here, held, shifted, columns,
                )?;
                fresh = true;
            }
            last_norm = norm;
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
                let bands = &work_u.bands;
                for (k, target) in solved.iter_mut().enumerate() {
                    column.clear();
                    if k == 0 {
                        column.extend_from_slice(&work_u.residual);
                    } else {
                        column.extend(arms.iter().map(|c| c[k - 1]));
                    }
                    solve_tridiagonal_into(
                        &bands.lower,
                        &bands.diagonal,
                        &bands.upper,
                        column,
                        work,
                        y,
                    )
                    .ok()?;
                    target.clone_from(y);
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
            let mut accepted = None;
            for _ in 0..=MAX_BACKTRACKS {
                let xt = [
                    x[0] + alpha * dx[0],
                    x[1] + alpha * dx[1],
                    x[2] + alpha * dx[2],
                ];
                // Not held to this pose's bounds: they move with the unit's pitch (a wheel
                // on its stop follows it), and the residual pulls a reach back inside.
                for ((t, s), d) in st.iter_mut().zip(s.iter()).zip(ds.iter()) {
                    t.clear();
                    t.extend(
                        s.iter()
                            .zip(d)
                            .map(|(s, d)| (s + alpha * d).clamp(-MAX_REACH, MAX_REACH)),
                    );
                }
                if self
                    .coupled_evaluate(rigid, placement, &xt, st, &pins, true, trial)
                    .is_some()
                {
                    let (m, c) = trial.merit(&scales);
                    if m < (1.0 - 2e-4 * alpha) * merit {
                        accepted = Some((xt, m, c));
                        break;
                    }
                }
                alpha *= 0.5;
            }
            let Some((xt, m, c)) = accepted else {
                // Carried or updated columns that lead nowhere are differenced once more.
                if fresh {
                    return None;
                }
                self.difference_columns(
                    rigid, placement, &x, s, &pins, here, held, shifted, columns,
                )?;
                fresh = true;
                last_norm = f64::INFINITY;
                continue;
            };
            fresh = false;
            // A local solve: an equilibrium further than one largest step from the start
            // is another branch's (the nested solve, with its settling, decides there).
            if (0..3).any(|i| (xt[i] - origin[i]).abs() > max_step[i]) {
                return None;
            }
            columns.broyden(&x, &xt, s, st, &pins, here, trial);
            x = xt;
            std::mem::swap(s, st);
            merit = m;
            converged = c;
            std::mem::swap(here, trial);
            pins = here.pins(s);
        }
        let mut moved = false;
        for (reaches, unit) in s.iter_mut().zip(&here.units) {
            moved |= snap_to_bounds(reaches, unit.low, unit.high);
        }
        // The last evaluation's runs are the tracks' where no arm moved.
        let known: Vec<&RunForces> = if moved {
            Vec::new()
        } else {
            here.units.iter().map(|u| &u.forces).collect()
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

//! Static pitch attitude for given cylinder strokes (paper Section 4.3, MODEL.md §5).
//!
//! Unknowns: the link angle η_A, the front-hitch height Z_A and one stop reaction λ per
//! wheel on its bump stop. Equations: total vertical force, total pitch moment, and one
//! "on the ground at the stop angle" condition per stop wheel. Which wheels sit on their
//! stops (the active set) is searched: Newton for a set, then add a wheel whose arm would
//! pass its stop, drop a stop pulling the wheel down (λ < 0); if that does not settle,
//! every set of at most two end wheels is tried, and as a last resort a bracketed search
//! on η_A alone (the height follows from the force balance, which is monotone in it).

use atv_kinematics::geometry::Point;
use atv_kinematics::{KinematicsError, MechanismState, PitchDirection};
use atv_vehicle::Vehicle;
use thiserror::Error;

use crate::assembly::{ArmMode, Assembly, Pose, WheelEval, WheelId};
use crate::linear::solve_small;

/// Most wheels on their stops at once. A third would make the rigid-stop problem
/// statically indeterminate.
pub const MAX_STOPS: usize = 2;
const DIM: usize = 2 + MAX_STOPS;
const MAX_NEWTON_ITERATIONS: usize = 60;
const MAX_ACTIVE_SET_ROUNDS: usize = 8;
/// Converged when every scaled residual is below this (force / W, moment / (W l_p),
/// contact / r_b).
const TOLERANCE: f64 = 1e-13;
/// A Newton run that stalls below this is accepted (round-off in the sums).
const ACCEPTABLE: f64 = 1e-12;
/// An arm this far past its stop (in units of sin θ) counts as passing it.
const PENETRATION_TOLERANCE: f64 = 1e-12;
/// During the active-set search, an iterate that pushes a wheel this far past its stop
/// (in units of sin θ, about 1°) ends the Newton run so the wheel joins the set at once.
const EARLY_PENETRATION: f64 = 0.02;
/// A stop reaction this negative (relative to the weight) counts as pulling.
const REACTION_TOLERANCE: f64 = 1e-10;

/// Final residuals of a solve, in physical units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Residuals {
    /// Vertical force imbalance, N.
    pub force: f64,
    /// Pitch moment imbalance, N·m.
    pub moment: f64,
    /// Largest distance of a stop wheel from the ground, m (0 without stops).
    pub contact: f64,
}

impl std::fmt::Display for Residuals {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "force {:.3e} N, moment {:.3e} N·m, contact {:.3e} m",
            self.force, self.moment, self.contact
        )
    }
}

/// Why no attitude could be given.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SolveError {
    /// A stroke outside its cylinder's range.
    #[error(transparent)]
    Stroke(#[from] KinematicsError),
    /// No equilibrium was found; the best residual reached is attached.
    #[error(
        "no static equilibrium for stroke changes {:.3} mm (front) / {:.3} mm (rear): {reason}; best residual: {residuals}",
        front_stroke_change * 1e3, rear_stroke_change * 1e3
    )]
    NoEquilibrium {
        /// Front stroke change, m.
        front_stroke_change: f64,
        /// Rear stroke change, m.
        rear_stroke_change: f64,
        /// What failed.
        reason: String,
        /// The smallest residual any attempt reached.
        residuals: Residuals,
    },
}

/// The state of one road wheel at rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WheelState {
    /// Hanging free at θ0 + η, no load.
    Free,
    /// On the ground, carried by its torsion bar alone.
    Spring,
    /// On the ground with the arm against its bump stop.
    OnStop {
        /// Load carried by the stop on top of the bar's, N.
        stop_reaction: f64,
    },
}

/// One road wheel (per track side) at rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelAttitude {
    /// Arm angle from the ground, rad.
    pub arm_angle: f64,
    /// Ground load on the wheel, N (bar plus any stop reaction).
    pub load: f64,
    /// Free, spring or on stop.
    pub state: WheelState,
    /// Suspension-arm pivot, m.
    pub pivot: Point,
    /// Wheel centre, m.
    pub centre: Point,
}

/// One unit at rest. Points are in the ground frame: X forward from the front hitch,
/// Z up from the ground.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitAttitude {
    /// Pitch η_i to the ground, rad.
    pub pitch: f64,
    /// Road wheels front to back, per track side.
    pub wheels: Vec<WheelAttitude>,
    /// Number of free (unloaded) wheels, k_i.
    pub unloaded_wheels: usize,
    /// 0-based indices of the wheels on their bump stops.
    pub wheels_on_stop: Vec<usize>,
    /// X distance between the first and last grounded wheel centres, m (L_i).
    pub contact_length: f64,
    /// Sum of the wheel loads of one track side, N.
    pub track_load: f64,
    /// Drive-sprocket centre.
    pub sprocket: Point,
    /// Idler centre.
    pub idler: Point,
    /// Centre of mass.
    pub centre_of_mass: Point,
    /// The unit's joint hitch (o_A1 or o_A2).
    pub hitch: Point,
}

impl UnitAttitude {
    /// The grounded wheels as (wheel-centre X m, load N) pairs, front to back: what a
    /// pressure distribution is built from.
    pub fn grounded_wheels(&self) -> Vec<(f64, f64)> {
        self.wheels
            .iter()
            .filter(|w| w.state != WheelState::Free)
            .map(|w| (w.centre.x, w.load))
            .collect()
    }

    /// Sprocket-centre height above the ground, m (h_si).
    pub fn sprocket_height(&self) -> f64 {
        self.sprocket.y
    }
    /// Idler-centre height above the ground, m (h_Ii).
    pub fn idler_height(&self) -> f64 {
        self.idler.y
    }
    /// Hitch height above the ground, m (h_Ai).
    pub fn hitch_height(&self) -> f64 {
        self.hitch.y
    }
}

/// How the solution was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolveMethod {
    /// Newton on the active set reached from the start.
    Newton,
    /// Newton after trying every admissible stop set.
    StopSetSearch,
    /// The bracketed search on the link angle.
    Bracketed,
}

/// The vehicle at rest for given strokes.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticAttitude {
    /// Front and rear cylinders at the given stroke changes (η_A1, η_A2, capacities).
    pub mechanism: MechanismState,
    /// Link angle to the ground, rad (η_A, nose-up positive).
    pub link_angle: f64,
    /// Front unit, rear unit.
    pub units: [UnitAttitude; 2],
    /// Vertical force the front unit receives from the joint, N (F_Az; > 0: the rear unit
    /// transfers load to the front).
    pub coupling_force_z: f64,
    /// Nose-up moment the mechanism applies to the front unit, N·m (M_A1).
    pub pitch_moment_front: f64,
    /// Nose-down moment the mechanism applies to the rear unit, N·m (M_A2).
    pub pitch_moment_rear: f64,
    /// Final residuals.
    pub residuals: Residuals,
    /// Newton iterations of the successful run.
    pub iterations: usize,
    /// How it was found.
    pub method: SolveMethod,
}

impl StaticAttitude {
    /// Front-unit pitch η1, rad.
    pub fn front_pitch(&self) -> f64 {
        self.units[0].pitch
    }
    /// Rear-unit pitch η2, rad.
    pub fn rear_pitch(&self) -> f64 {
        self.units[1].pitch
    }
    /// Relative pitch η1 − η2, rad.
    pub fn relative_pitch(&self) -> f64 {
        self.front_pitch() - self.rear_pitch()
    }
    /// Lowest hitch height, m (h_Amin).
    pub fn lowest_hitch_height(&self) -> f64 {
        self.units[0]
            .hitch_height()
            .min(self.units[1].hitch_height())
    }
    /// Highest wall that every crossing phase could clear in this one attitude, m:
    /// min(h_Amin, h_s1, h_s2, h_I1, h_I2).
    pub fn wall_height(&self) -> f64 {
        self.units
            .iter()
            .map(|u| u.sprocket_height().min(u.idler_height()))
            .fold(self.lowest_hitch_height(), f64::min)
    }
    /// Capacity of each cylinder in the direction its moment demands, N·m: pitch-up
    /// (rod side) for a positive M_Ai, pitch-down (full bore) for a negative one.
    pub fn capacities(&self) -> [f64; 2] {
        let pick = |moment: f64, state: &atv_kinematics::CylinderState| {
            if moment >= 0.0 {
                state.pitch_up_capacity
            } else {
                state.pitch_down_capacity
            }
        };
        [
            pick(self.pitch_moment_front, &self.mechanism.front),
            pick(self.pitch_moment_rear, &self.mechanism.rear),
        ]
    }
    /// The cylinder direction each moment needs (front, rear).
    pub fn demanded_directions(&self) -> [PitchDirection; 2] {
        let direction = |m: f64| {
            if m >= 0.0 {
                PitchDirection::Up
            } else {
                PitchDirection::Down
            }
        };
        [
            direction(self.pitch_moment_front),
            direction(self.pitch_moment_rear),
        ]
    }
    /// M_A1 − M_A2 − F_Az l_A cos η_A, N·m: zero for a massless rigid link.
    pub fn link_balance(&self, vehicle: &Vehicle) -> f64 {
        self.pitch_moment_front
            - self.pitch_moment_rear
            - self.coupling_force_z * vehicle.joint().link_length * self.link_angle.cos()
    }
    /// Where the solve ended, to warm-start the next one.
    pub fn hint(&self) -> Hint {
        let mut stops = StopSet::default();
        for (unit, attitude) in self.units.iter().enumerate() {
            for &wheel in &attitude.wheels_on_stop {
                stops = stops.with(WheelId { unit, wheel });
            }
        }
        Hint {
            link_angle: self.link_angle,
            hitch_height: self.units[0].hitch.y,
            stops,
        }
    }
}

/// A set of at most [`MAX_STOPS`] wheels on their stops, kept sorted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StopSet {
    ids: [Option<WheelId>; MAX_STOPS],
}

impl StopSet {
    fn len(&self) -> usize {
        self.ids.iter().flatten().count()
    }
    fn slot(&self, id: WheelId) -> Option<usize> {
        self.ids.iter().position(|slot| *slot == Some(id))
    }
    fn iter(&self) -> impl Iterator<Item = (usize, WheelId)> + '_ {
        self.ids
            .iter()
            .enumerate()
            .filter_map(|(slot, id)| id.map(|id| (slot, id)))
    }
    /// The set with `id` added (unchanged when full or present).
    fn with(mut self, id: WheelId) -> StopSet {
        if self.slot(id).is_none() {
            if let Some(free) = self.ids.iter_mut().find(|slot| slot.is_none()) {
                *free = Some(id);
            }
            self.ids.sort_by_key(|slot| {
                slot.map_or((usize::MAX, usize::MAX), |id| (id.unit, id.wheel))
            });
        }
        self
    }
    fn without(mut self, id: WheelId) -> StopSet {
        if let Some(slot) = self.slot(id) {
            self.ids[slot] = None;
        }
        self.ids
            .sort_by_key(|slot| slot.map_or((usize::MAX, usize::MAX), |id| (id.unit, id.wheel)));
        self
    }
}

/// A warm start: the link angle, hitch height and stop set of a nearby solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hint {
    /// η_A, rad.
    pub link_angle: f64,
    /// Z_A of the front hitch, m.
    pub hitch_height: f64,
    /// Wheels on their stops.
    pub stops: StopSet,
}

/// The linearised equations at one point.
struct System {
    residual: [f64; DIM],
    jacobian: [[f64; DIM]; DIM],
    dim: usize,
    scales: [f64; DIM],
    /// The non-stop wheel furthest past its stop, with how far.
    deepest: Option<(WheelId, f64)>,
}

impl System {
    fn norm(&self) -> f64 {
        (0..self.dim)
            .map(|i| (self.residual[i] / self.scales[i]).abs())
            .fold(0.0, f64::max)
    }
}

/// A converged Newton run for one stop set.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Converged {
    x: [f64; DIM],
    stops: StopSet,
    iterations: usize,
    deepest: Option<(WheelId, f64)>,
    /// The residuals at `x`, kept so the attitude need not evaluate again.
    residuals: Residuals,
}

/// The static solver for one vehicle: constants computed once, solves in microseconds.
#[derive(Debug, Clone)]
pub struct StaticSolver<'a> {
    assembly: Assembly<'a>,
    moment_scale: f64,
    /// Steady longitudinal acceleration, m/s²: its inertia forces −m a act at the centres
    /// of mass (zero for the static attitude).
    acceleration: f64,
}

impl<'a> StaticSolver<'a> {
    /// Prepares the solver for `vehicle`.
    pub fn new(vehicle: &'a Vehicle) -> Self {
        Self::with_acceleration(vehicle, 0.0)
    }

    /// The solver for the vehicle under a steady longitudinal acceleration (m/s², > 0
    /// forward): the rigid vehicle's wheel loads then also balance the inertia moment
    /// Σ m_i a h_i. Ground shear forces act at ground level and so do not enter the
    /// whole-vehicle moment about a ground point; they matter only for the joint forces,
    /// which the returned attitude leaves out: [`crate::drive`] computes them.
    pub(crate) fn with_acceleration(vehicle: &'a Vehicle, acceleration: f64) -> Self {
        let assembly = Assembly::new(vehicle);
        let moment_scale = assembly.weight * vehicle.front().pivot_span;
        StaticSolver {
            assembly,
            moment_scale,
            acceleration,
        }
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &'a Vehicle {
        self.assembly.vehicle
    }

    /// Solves for the attitude at front and rear stroke changes (m), from a cold start.
    pub fn solve(
        &self,
        front_stroke_change: f64,
        rear_stroke_change: f64,
    ) -> Result<StaticAttitude, SolveError> {
        self.solve_from(front_stroke_change, rear_stroke_change, None)
    }

    /// Solves, starting from `hint` when given (a nearby solution).
    pub fn solve_from(
        &self,
        front_stroke_change: f64,
        rear_stroke_change: f64,
        hint: Option<&Hint>,
    ) -> Result<StaticAttitude, SolveError> {
        let joint = self.assembly.vehicle.joint();
        let mechanism = MechanismState::at(joint, front_stroke_change, rear_stroke_change)?;
        let mut best = Residuals {
            force: f64::INFINITY,
            moment: f64::INFINITY,
            contact: f64::INFINITY,
        };
        let fail = |reason: &str, best: Residuals| SolveError::NoEquilibrium {
            front_stroke_change,
            rear_stroke_change,
            reason: reason.to_string(),
            residuals: best,
        };

        // 1. Newton with the active-set updates, from the hint or a cold start.
        let start = match hint {
            Some(hint) => Some(self.start_with(&mechanism, hint)),
            None => self.cold_start(&mechanism),
        };
        if let Some((x, stops)) = start
            && let Some(done) = self.active_set_search(&mechanism, x, stops, &mut best)
        {
            return Ok(self.attitude(&mechanism, &done, SolveMethod::Newton));
        }

        // 2. Every admissible stop set, each from its own cold start.
        let ends = self.assembly.end_wheels();
        let mut sets = vec![StopSet::default()];
        for (i, &a) in ends.iter().enumerate() {
            sets.push(StopSet::default().with(a));
            for &b in &ends[i + 1..] {
                sets.push(StopSet::default().with(a).with(b));
            }
        }
        for stops in sets {
            let Some((x, _)) = self.cold_start(&mechanism) else {
                continue;
            };
            let x = self.seed_reactions(&mechanism, x, stops);
            if let Some(done) = self.newton(&mechanism, stops, x, &mut best)
                && self.feasible(&done)
            {
                return Ok(self.attitude(&mechanism, &done, SolveMethod::StopSetSearch));
            }
        }

        // 3. Bracketed search on the link angle.
        match self.bracketed(&mechanism, &mut best) {
            Some(done) => Ok(self.attitude(&mechanism, &done, SolveMethod::Bracketed)),
            None => {
                let (low, high) = self.assembly.reachable_link_angles(angles_of(&mechanism));
                let reason = if best.force.is_finite() {
                    format!(
                        "neither Newton on any stop set nor the bracketed search converged (the trailing-arm model, \
                         θ0 + η < 90° and θx + η > −90°, allows link angles from {:.2}° to {:.2}° here; an \
                         equilibrium beyond would need an arm past the vertical)",
                        low.to_degrees(),
                        high.to_degrees()
                    )
                } else {
                    format!(
                        "every attitude tried puts a suspension arm past the vertical (the trailing-arm model needs \
                         θ0 + η < 90° and θx + η > −90°; here that allows link angles from {:.2}° to {:.2}° only)",
                        low.to_degrees(),
                        high.to_degrees()
                    )
                };
                Err(fail(&reason, best))
            }
        }
    }

    fn residuals_of(&self, system: &System) -> Residuals {
        let contact = (2..system.dim)
            .map(|i| system.residual[i].abs())
            .fold(0.0, f64::max);
        Residuals {
            force: system.residual[0].abs(),
            moment: system.residual[1].abs(),
            contact,
        }
    }

    /// Assembles residual and Jacobian for a stop set at x = (η_A, Z_A, λ…).
    fn evaluate(
        &self,
        mechanism: &MechanismState,
        stops: StopSet,
        x: &[f64; DIM],
    ) -> Option<System> {
        let asm = &self.assembly;
        let pose = asm.pose(angles_of(mechanism), x[0], x[1])?;
        let dim = 2 + stops.len();
        let mut residual = [0.0; DIM];
        let mut jacobian = [[0.0; DIM]; DIM];
        residual[0] = -asm.weight;
        for unit in 0..2 {
            let weight = asm.vehicle.units()[unit].mass * asm.vehicle.gravity();
            let (centre, dx) = asm.centre_of_mass(&pose, unit);
            residual[1] -= weight * centre.x;
            jacobian[1][0] -= weight * dx;
            // Inertia −m a at height Z: moment +m a Z about a ground point; the centre of
            // mass rises X per unit η_A and 1 per unit Z_A.
            let inertia = asm.vehicle.units()[unit].mass * self.acceleration;
            residual[1] += inertia * centre.y;
            jacobian[1][0] += inertia * centre.x;
            jacobian[1][1] += inertia;
        }
        let mut deepest: Option<(WheelId, f64)> = None;
        for id in asm.wheels() {
            let slot = stops.slot(id);
            let wheel = asm.wheel(&pose, id, slot.is_some());
            let reaction = slot.map_or(0.0, |s| x[2 + s]);
            let load = wheel.spring_load + reaction;
            // Two identical track sides: every wheel stands for two.
            residual[0] += 2.0 * load;
            residual[1] += 2.0 * load * wheel.x;
            for (j, (dload, dx)) in wheel.dload.iter().zip(wheel.dx).enumerate() {
                jacobian[0][j] += 2.0 * dload;
                jacobian[1][j] += 2.0 * (dload * wheel.x + load * dx);
            }
            if let Some(s) = slot {
                let row = 2 + s;
                jacobian[0][row] = 2.0;
                jacobian[1][row] = 2.0 * wheel.x;
                // The wheel centre at the stop is a body point: it rises X per unit η_A.
                residual[row] = wheel.lift;
                jacobian[row][0] = wheel.x;
                jacobian[row][1] = 1.0;
            } else if wheel.mode == ArmMode::Penetrating
                && deepest.is_none_or(|(_, d)| wheel.penetration > d)
            {
                deepest = Some((id, wheel.penetration));
            }
        }
        let arm = self.assembly.bars[0].arm_length;
        let scales = [asm.weight, self.moment_scale, arm, arm];
        Some(System {
            residual,
            jacobian,
            dim,
            scales,
            deepest,
        })
    }

    /// Newton with backtracking for one stop set.
    fn newton(
        &self,
        mechanism: &MechanismState,
        stops: StopSet,
        x: [f64; DIM],
        best: &mut Residuals,
    ) -> Option<Converged> {
        self.newton_with(mechanism, stops, x, best, false)
    }

    /// Newton for one stop set. With `early`, return as soon as an iterate pushes a wheel
    /// outside the set well past its stop, so the active-set search can add it without
    /// first converging on a set it is about to leave.
    fn newton_with(
        &self,
        mechanism: &MechanismState,
        stops: StopSet,
        mut x: [f64; DIM],
        best: &mut Residuals,
        early: bool,
    ) -> Option<Converged> {
        let mut system = self.evaluate(mechanism, stops, &x)?;
        for iteration in 0..MAX_NEWTON_ITERATIONS {
            let norm = system.norm();
            let leaving = system
                .deepest
                .is_some_and(|(_, depth)| depth > EARLY_PENETRATION);
            if early && iteration > 0 && leaving && stops.len() < MAX_STOPS {
                return Some(Converged {
                    x,
                    stops,
                    iterations: iteration,
                    deepest: system.deepest,
                    residuals: self.residuals_of(&system),
                });
            }
            if norm <= TOLERANCE {
                return Some(Converged {
                    x,
                    stops,
                    iterations: iteration,
                    deepest: system.deepest,
                    residuals: self.residuals_of(&system),
                });
            }
            let dim = system.dim;
            let rhs: [f64; DIM] = std::array::from_fn(|i| -system.residual[i]);
            let Ok(step) = solve_small(&system.jacobian, &rhs, dim) else {
                break;
            };
            // Keep each step local: the equations are only piecewise smooth (wheels lift
            // off and land), so a long step can jump to another piece.
            let limit = (step[0].abs() / 0.1).max(step[1].abs() / 0.05).max(1.0);
            let mut accepted = None;
            let mut alpha = 1.0 / limit;
            for _ in 0..30 {
                let mut trial = x;
                for i in 0..dim {
                    trial[i] += alpha * step[i];
                }
                if let Some(candidate) = self.evaluate(mechanism, stops, &trial)
                    && candidate.norm() < norm * (1.0 - 1e-4 * alpha)
                {
                    accepted = Some((trial, candidate));
                    break;
                }
                alpha *= 0.5;
            }
            match accepted {
                Some((trial, candidate)) => {
                    x = trial;
                    system = candidate;
                }
                None => break,
            }
        }
        let residuals = self.residuals_of(&system);
        if residuals.force + residuals.moment < best.force + best.moment {
            *best = residuals;
        }
        (system.norm() <= ACCEPTABLE).then_some(Converged {
            x,
            stops,
            iterations: MAX_NEWTON_ITERATIONS,
            deepest: system.deepest,
            residuals,
        })
    }

    fn feasible(&self, done: &Converged) -> bool {
        let penetrates = done
            .deepest
            .is_some_and(|(_, depth)| depth > PENETRATION_TOLERANCE);
        let pulls = done
            .stops
            .iter()
            .any(|(slot, _)| done.x[2 + slot] < -REACTION_TOLERANCE * self.assembly.weight);
        !penetrates && !pulls
    }

    /// Newton, then add a wheel that passes its stop or drop a stop that pulls, until
    /// the set is consistent.
    fn active_set_search(
        &self,
        mechanism: &MechanismState,
        mut x: [f64; DIM],
        mut stops: StopSet,
        best: &mut Residuals,
    ) -> Option<Converged> {
        let mut visited: Vec<StopSet> = Vec::with_capacity(MAX_ACTIVE_SET_ROUNDS);
        for _ in 0..MAX_ACTIVE_SET_ROUNDS {
            if visited.contains(&stops) {
                return None;
            }
            visited.push(stops);
            let done = self.newton_with(mechanism, stops, x, best, true)?;
            x = done.x;
            if let Some((id, depth)) = done.deepest.filter(|(_, d)| *d > PENETRATION_TOLERANCE) {
                let _ = depth;
                if stops.len() == MAX_STOPS {
                    return None;
                }
                stops = stops.with(id);
                x = self.seed_reactions(mechanism, x, stops);
                continue;
            }
            let pulling = done
                .stops
                .iter()
                .map(|(slot, id)| (done.x[2 + slot], id))
                .filter(|(reaction, _)| *reaction < -REACTION_TOLERANCE * self.assembly.weight)
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((_, id)) = pulling {
                let old = stops;
                stops = stops.without(id);
                x = self.remap(x, old, stops);
                continue;
            }
            return Some(done);
        }
        None
    }

    /// Moves reactions to their slots in a new set (new stops start at zero).
    fn remap(&self, x: [f64; DIM], old: StopSet, new: StopSet) -> [f64; DIM] {
        let mut out = [x[0], x[1], 0.0, 0.0];
        for (slot, id) in new.iter() {
            if let Some(previous) = old.slot(id) {
                out[2 + slot] = x[2 + previous];
            }
        }
        out
    }

    /// Reactions for a new stop set: zero, which the Newton step then corrects.
    fn seed_reactions(
        &self,
        _mechanism: &MechanismState,
        x: [f64; DIM],
        stops: StopSet,
    ) -> [f64; DIM] {
        let mut out = [x[0], x[1], 0.0, 0.0];
        for (slot, _) in stops.iter() {
            out[2 + slot] = x.get(2 + slot).copied().unwrap_or(0.0).max(0.0);
        }
        out
    }

    fn start_with(&self, mechanism: &MechanismState, hint: &Hint) -> ([f64; DIM], StopSet) {
        let x = [hint.link_angle, hint.hitch_height, 0.0, 0.0];
        (self.seed_reactions(mechanism, x, hint.stops), hint.stops)
    }

    /// A cold start: the link angle halfway between the two mechanism angles' effects,
    /// the height from the force balance there.
    /// The first link angle to try: halfway between the mechanism angles' effects, moved
    /// inside the range where every arm stays within ±90° of the ground (near that edge a
    /// vehicle with arms hanging almost vertically still has an equilibrium).
    fn start_angle(&self, mechanism: &MechanismState) -> f64 {
        let guess = 0.5 * (mechanism.rear.mechanism_angle - mechanism.front.mechanism_angle);
        let (low, high) = self.assembly.reachable_link_angles(angles_of(mechanism));
        if low >= high {
            return guess;
        }
        let margin = (0.25 * (high - low)).min(0.01);
        guess.clamp(low + margin, high - margin)
    }

    fn cold_start(&self, mechanism: &MechanismState) -> Option<([f64; DIM], StopSet)> {
        let link_angle = self.start_angle(mechanism);
        // A start for Newton, which polishes it: a loose force balance will do.
        let support = self.support(mechanism, link_angle, 1e-3)?;
        let mut stops = StopSet::default();
        let mut x = [link_angle, support.hitch_height, 0.0, 0.0];
        if let Some((id, reaction)) = support.stop {
            stops = stops.with(id);
            x[2] = reaction;
        }
        Some((x, stops))
    }

    /// For a fixed link angle: the hitch height at which the bars carry the weight, or,
    /// if they cannot before an arm reaches its stop, the height where the first arm
    /// does, with that stop taking the rest. The total bar force falls monotonically with
    /// the height, so a bracketed search is safe.
    fn support(
        &self,
        mechanism: &MechanismState,
        link_angle: f64,
        tolerance: f64,
    ) -> Option<Support> {
        let asm = &self.assembly;
        let pose = asm.pose(angles_of(mechanism), link_angle, 0.0)?;
        // With Z_A = 0 each pivot's height is its offset from the hitch.
        let mut lowest_stop: Option<(WheelId, f64)> = None;
        let mut highest_free = f64::NEG_INFINITY;
        for id in asm.wheels() {
            let bar = &asm.bars[id.unit];
            let pitch = pose.pitches[id.unit];
            let offset = pose.bodies[id.unit].pivot(id.wheel).y;
            let at_stop =
                asm.centre_height + bar.arm_length * bar.stop_arm_angle(pitch).sin() - offset;
            let at_free =
                asm.centre_height + bar.arm_length * bar.free_arm_angle(pitch).sin() - offset;
            if lowest_stop.is_none_or(|(_, z)| at_stop > z) {
                lowest_stop = Some((id, at_stop));
            }
            highest_free = highest_free.max(at_free);
        }
        let (stop_id, low) = lowest_stop?;
        // Total bar force and its slope with the height.
        let force = |z: f64| -> Option<(f64, f64)> {
            let pose = asm.pose(angles_of(mechanism), link_angle, z)?;
            Some(asm.wheels().fold((0.0, 0.0), |(f, df), id| {
                let wheel = asm.wheel(&pose, id, false);
                (f + 2.0 * wheel.spring_load, df + 2.0 * wheel.dload[1])
            }))
        };
        let (at_low, slope_low) = force(low)?;
        if at_low <= asm.weight {
            return Some(Support {
                hitch_height: low,
                stop: Some((stop_id, 0.5 * (asm.weight - at_low))),
            });
        }
        // Newton on g(z) = F(z) − W inside the bracket g(a) > 0 ≥ g(b), bisecting when a
        // step would leave it (F is only piecewise smooth: wheels lift off).
        let (mut a, mut b) = (low, highest_free);
        let (mut z, mut g, mut slope) = (low, at_low - asm.weight, slope_low);
        for _ in 0..100 {
            if g > 0.0 {
                a = z;
            } else {
                b = z;
            }
            let newton = z - g / slope;
            let next = if slope < 0.0 && newton > a && newton < b {
                newton
            } else {
                0.5 * (a + b)
            };
            let (f, df) = force(next)?;
            z = next;
            g = f - asm.weight;
            slope = df;
            if g.abs() <= tolerance * asm.weight || b - a <= 1e-15 {
                break;
            }
        }
        Some(Support {
            hitch_height: z,
            stop: None,
        })
    }

    /// Pitch-moment imbalance at a link angle with the height from [`Self::support`].
    fn moment_at(&self, mechanism: &MechanismState, link_angle: f64) -> Option<(f64, Support)> {
        let support = self.support(mechanism, link_angle, 1e-14)?;
        let mut stops = StopSet::default();
        let mut x = [link_angle, support.hitch_height, 0.0, 0.0];
        if let Some((id, reaction)) = support.stop {
            stops = stops.with(id);
            x[2] = reaction;
        }
        let system = self.evaluate(mechanism, stops, &x)?;
        Some((system.residual[1], support))
    }

    /// The last resort: bisection on η_A for the moment balance. A sign change across a
    /// jump (the stop moving from one end wheel to another) is the two-stop attitude.
    pub(crate) fn bracketed(
        &self,
        mechanism: &MechanismState,
        best: &mut Residuals,
    ) -> Option<Converged> {
        let start = self.start_angle(mechanism);
        let (m0, _) = self.moment_at(mechanism, start)?;
        // Expand outwards on both sides until the moment changes sign.
        let mut bracket = None;
        let mut step = 0.005;
        'search: while step < 1.6 {
            for direction in [1.0, -1.0] {
                let angle = start + direction * step;
                let Some((m, _)) = self.moment_at(mechanism, angle) else {
                    continue;
                };
                if m.signum() != m0.signum() {
                    let (low, high) = if direction > 0.0 {
                        (start, angle)
                    } else {
                        (angle, start)
                    };
                    bracket = Some((low, high));
                    break 'search;
                }
            }
            step *= 1.5;
        }
        let (mut low, mut high) = bracket?;
        let (mut m_low, _) = self.moment_at(mechanism, low)?;
        for _ in 0..200 {
            let mid = 0.5 * (low + high);
            if high - low <= 1e-15 * (1.0 + mid.abs()) {
                break;
            }
            let (m, _) = self.moment_at(mechanism, mid)?;
            if m == 0.0 {
                low = mid;
                high = mid;
                break;
            }
            if m.signum() == m_low.signum() {
                low = mid;
                m_low = m;
            } else {
                high = mid;
            }
        }
        let (_, at_low) = self.moment_at(mechanism, low)?;
        let (_, at_high) = self.moment_at(mechanism, high)?;
        let mut stops = StopSet::default();
        let mut x = [
            0.5 * (low + high),
            0.5 * (at_low.hitch_height + at_high.hitch_height),
            0.0,
            0.0,
        ];
        for support in [at_low, at_high] {
            if let Some((id, _)) = support.stop {
                stops = stops.with(id);
            }
        }
        for (slot, _) in stops.iter() {
            x[2 + slot] = 0.25 * self.assembly.weight / stops.len() as f64;
        }
        // Polish with Newton on the set the bracket found.
        let done = self.newton(mechanism, stops, x, best)?;
        self.feasible(&done).then_some(done)
    }

    /// The full attitude from a converged state.
    pub(crate) fn attitude(
        &self,
        mechanism: &MechanismState,
        done: &Converged,
        method: SolveMethod,
    ) -> StaticAttitude {
        let asm = &self.assembly;
        let pose: Pose<'_> = asm
            .pose(angles_of(mechanism), done.x[0], done.x[1])
            .expect("a converged state is a valid pose");
        let residuals = done.residuals;
        let vehicle = asm.vehicle;
        let units = unit_attitudes(asm, &pose, |id| done.stops.slot(id).map(|s| done.x[2 + s]));
        let gravity = vehicle.gravity();
        let moment_about = |unit: usize, about: f64| -> f64 {
            let attitude = &units[unit];
            let weight = vehicle.units()[unit].mass * gravity;
            let wheels: f64 = attitude
                .wheels
                .iter()
                .map(|w| 2.0 * w.load * (w.centre.x - about))
                .sum();
            weight * (attitude.centre_of_mass.x - about) - wheels
        };
        let front_weight = vehicle.front().mass * gravity;
        StaticAttitude {
            mechanism: *mechanism,
            link_angle: pose.link_angle,
            coupling_force_z: 2.0 * units[0].track_load - front_weight,
            pitch_moment_front: moment_about(0, pose.hitches[0].x),
            pitch_moment_rear: -moment_about(1, pose.hitches[1].x),
            units,
            residuals,
            iterations: done.iterations,
            method,
        }
    }
}

/// Every wheel and key point of both units in a pose; `reaction_of` gives the stop
/// reaction (N, per side) of each wheel in the stop set, `None` for the others.
pub(crate) fn unit_attitudes(
    asm: &Assembly<'_>,
    pose: &Pose<'_>,
    reaction_of: impl Fn(WheelId) -> Option<f64>,
) -> [UnitAttitude; 2] {
    [0, 1].map(|unit| {
        let body = &pose.bodies[unit];
        let wheels: Vec<WheelAttitude> = (0..asm.wheel_count(unit))
            .map(|wheel| {
                let id = WheelId { unit, wheel };
                let reaction = reaction_of(id);
                let eval: WheelEval = asm.wheel(pose, id, reaction.is_some());
                let (state, load) = match (reaction, eval.mode) {
                    (Some(reaction), _) => {
                        let reaction = reaction.max(0.0);
                        (
                            WheelState::OnStop {
                                stop_reaction: reaction,
                            },
                            eval.spring_load + reaction,
                        )
                    }
                    (None, ArmMode::Free) => (WheelState::Free, 0.0),
                    (None, _) => (WheelState::Spring, eval.spring_load),
                };
                WheelAttitude {
                    arm_angle: eval.arm_angle,
                    load,
                    state,
                    pivot: eval.pivot,
                    centre: eval.centre,
                }
            })
            .collect();
        let grounded: Vec<&WheelAttitude> = wheels
            .iter()
            .filter(|w| w.state != WheelState::Free)
            .collect();
        let contact_length = match (grounded.first(), grounded.last()) {
            (Some(first), Some(last)) => first.centre.x - last.centre.x,
            _ => 0.0,
        };
        let role_hitch = pose.hitches[unit];
        UnitAttitude {
            pitch: pose.pitches[unit],
            unloaded_wheels: wheels
                .iter()
                .filter(|w| w.state == WheelState::Free)
                .count(),
            wheels_on_stop: wheels
                .iter()
                .enumerate()
                .filter(|(_, w)| matches!(w.state, WheelState::OnStop { .. }))
                .map(|(i, _)| i)
                .collect(),
            contact_length,
            track_load: wheels.iter().map(|w| w.load).sum(),
            sprocket: body.sprocket(),
            idler: body.idler(),
            centre_of_mass: body.centre_of_mass(),
            hitch: role_hitch,
            wheels,
        }
    })
}

/// The mechanism angles (η_A1, η_A2) of a cylinder state.
fn angles_of(mechanism: &MechanismState) -> [f64; 2] {
    [
        mechanism.front.mechanism_angle,
        mechanism.rear.mechanism_angle,
    ]
}

/// The force balance at a fixed link angle.
#[derive(Debug, Clone, Copy)]
struct Support {
    hitch_height: f64,
    /// The wheel on its stop and its reaction (per side), when the bars alone cannot
    /// carry the weight.
    stop: Option<(WheelId, f64)>,
}

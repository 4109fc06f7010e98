//! Each unit's track on a terrain profile: which of its parts bear on the ground in a
//! pose, and with what force (docs/model.md, "Contact on a profile").
//!
//! A unit's lower run is its sprocket envelope (front), its road-wheel envelopes and its
//! idler envelope (rear), all of radius R = r + h_t, in chain order: the belt wraps each
//! envelope and runs straight (a span) from one to the next, tangent to both. The ground
//! bears on that run wherever it cuts into it:
//!
//! - on an envelope: at the foot of its centre on each straight stretch of ground (when
//!   the foot lies inside the stretch), and at each terrain corner (a convex vertex)
//!   whose normal cone holds the centre and that lies where the belt wraps the envelope
//!   (past the span before it, short of the span after it), along the line through the
//!   centre — the local minima of the distance to the ground, so a contact moves
//!   continuously from a stretch to a corner and on;
//! - on a span, at a terrain corner between its tangent points; the lever rule shares
//!   that force between the span's two ends, N(1 − t) to the front one and N t to the
//!   rear one, t the corner's fraction of the way along the span. At a tangent point the
//!   envelope and the span give the same depth and normal.
//!
//! Contact is compliant: a contact cut δ into the ground carries N = k (δ − ε/2) (k δ² /
//! 2ε below ε), with k the vehicle's weight over [`COMPLIANCE_DEPTH`]. That makes every
//! force a continuous function of the pose, so a wheel rolls over a corner, or a corner
//! passes from an envelope to a span, without a jump or a change of unknowns. Each road
//! wheel's arm then sits where its bar's load balances the normal forces on its envelope
//! (own contacts and span shares, through its centre), between its stop and its free
//! angle: one small bound-constrained system per unit (spans couple neighbours). The
//! sprocket and idler are rigid on the body.
//!
//! Traction: every contact uses the same fraction λ of the friction it offers — its
//! tangential force is λ μ_i times its normal force, μ_i the ground's Janosi–Wong
//! coefficient on a straight stretch and the Coulomb edge coefficient on a corner or a
//! vertical face — one utilisation λ for the whole vehicle, found with the pose by the
//! horizontal balance. Under one slip of the track, Janosi–Wong's shear is the same
//! fraction 1 − e^(−j/K) of μ_i N at every contact; λ > 1 is more than the ground gives.

use atv_kinematics::geometry::Point;
use atv_kinematics::{ChainPose, PitchedBar};
use atv_numeric::{
    Evaluation, NewtonOptions, SafeguardedOptions, Sample, Stop, TridiagonalFactors,
    bisect_sign_change, broyden_update, damped_newton, forward_difference_jacobian,
    safeguarded_newton_1d, solve_dense, solve_tridiagonal_into,
};
use nalgebra::Vector2;

use atv_terrain::{Ground, Shifted};

use crate::assembly::{Assembly, Rigid, WheelId};
use crate::terrain::Anchor;

mod coupled;

/// How far a contact carrying the whole vehicle's weight (per track side: half of it)
/// sinks into the ground, m: sets the contact stiffness k = W / this. Small beside every
/// length of the model (a wheel carrying its static share sinks about 40 µm on the paper
/// vehicle), large enough for the pose's Newton to see each contact's force change.
pub(crate) const COMPLIANCE_DEPTH: f64 = 1e-3;
/// The depth over which a contact's force law starts smoothly (so that it is C¹), m.
const SMOOTHING_DEPTH: f64 = 1e-6;
/// Where a rigid part may stand inside the ground before it is reported, m: round-off.
pub(crate) const CONTACT_TOLERANCE: f64 = 1e-9;

/// A part of the track, by unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum ContactPart {
    /// A road wheel's envelope.
    Wheel(WheelId),
    /// A unit's sprocket envelope.
    Sprocket {
        /// Unit index, front = 0.
        unit: usize,
    },
    /// A unit's idler envelope.
    Idler {
        /// Unit index, front = 0.
        unit: usize,
    },
    /// A straight span of a unit's lower run, named by its front end: 0 from the
    /// sprocket, k from wheel k − 1 (to the next envelope on the run); n (the wheel
    /// count) from the last wheel to the idler.
    Span {
        /// Unit index, front = 0.
        unit: usize,
        /// Span index, as above.
        span: usize,
        /// The unit's road-wheel count (to name the rear span).
        wheels: usize,
    },
}

impl std::fmt::Display for ContactPart {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            ContactPart::Wheel(id) => write!(f, "units[{}].wheels[{}]", id.unit, id.wheel),
            ContactPart::Sprocket { unit } => write!(f, "units[{unit}].sprocket"),
            ContactPart::Idler { unit } => write!(f, "units[{unit}].idler"),
            ContactPart::Span { unit, span: 0, .. } => {
                write!(f, "units[{unit}].track_span_front")
            }
            ContactPart::Span { unit, span, wheels } if span == wheels => {
                write!(f, "units[{unit}].track_span_rear")
            }
            ContactPart::Span { unit, span, .. } => write!(f, "units[{unit}].track_span[{span}]"),
        }
    }
}

/// One ground force on a unit's track side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bearing {
    pub part: ContactPart,
    /// The contact point on the ground, m.
    pub point: Point,
    /// Unit normal out of the ground.
    pub normal: Vector2<f64>,
    /// The normal force, N, ≥ 0, per track side.
    pub normal_force: f64,
    /// How far the part sinks into the ground there (the compliant contact), m.
    pub depth: f64,
    /// Whether the contact is on a terrain vertex or a vertical face (an obstacle's edge)
    /// rather than inside a straight stretch of ground.
    pub on_edge: bool,
    /// The friction coefficient the contact offers, μ_i (the ground's or the edge's).
    pub friction: f64,
}

impl Bearing {
    /// The force on the track, (x, z), N per side, at traction utilisation λ:
    /// N (n + λ μ_i t) with the tangent t = (n_z, −n_x), forward along level ground.
    pub fn force(&self, utilisation: f64) -> Vector2<f64> {
        let n = self.normal;
        let traction = utilisation * self.friction;
        self.normal_force * Vector2::new(n.x + traction * n.y, n.y - traction * n.x)
    }

    /// The tangential force, N per side, forward positive, at traction utilisation λ.
    pub fn tangential_force(&self, utilisation: f64) -> f64 {
        utilisation * self.friction * self.normal_force
    }
}

/// How a road wheel ends up in a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum TrackWheelState {
    /// Hanging at θ0 + η, unloaded.
    Free,
    /// Carried by its bar.
    Resting,
    /// On its bump stop, with the stop's share of the load (N, load units of the bar law).
    OnStop { reaction: f64 },
}

/// One road wheel on the track in a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TrackWheel {
    pub state: TrackWheelState,
    pub arm_angle: f64,
    pub pivot: Point,
    pub centre: Point,
    /// The vertical force the wheel carries from the ground, N per side: its own contacts
    /// and its shares of the spans beside it (continuous as a corner passes from its
    /// envelope to a span), at the solution's traction utilisation.
    pub ground_load: f64,
}

/// A unit's track in a pose.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct UnitTrack {
    pub wheels: Vec<TrackWheel>,
    /// Every ground force, wheels included.
    pub bearings: Vec<Bearing>,
    /// Each road wheel's reach (sin of its arm angle): where the next solve starts.
    pub reaches: Vec<f64>,
}

/// Why a pose has no track evaluation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum TrackFailure {
    /// The pose is outside the suspension model (an arm past the vertical).
    OutOfModel,
    /// The arms' balance did not converge (scaled residual).
    Arms { norm: f64 },
}

/// The compliant contact law.
#[derive(Debug, Clone, Copy)]
struct ContactLaw {
    stiffness: f64,
}

impl ContactLaw {
    /// The normal force at depth δ, N.
    fn force(self, depth: f64) -> f64 {
        if depth <= 0.0 {
            0.0
        } else if depth < SMOOTHING_DEPTH {
            self.stiffness * depth * depth / (2.0 * SMOOTHING_DEPTH)
        } else {
            self.stiffness * (depth - 0.5 * SMOOTHING_DEPTH)
        }
    }

    /// dN/dδ at depth δ, N/m.
    fn slope(self, depth: f64) -> f64 {
        if depth <= 0.0 {
            0.0
        } else if depth < SMOOTHING_DEPTH {
            self.stiffness * depth / SMOOTHING_DEPTH
        } else {
            self.stiffness
        }
    }
}

/// A contact found on the run, before its force.
#[derive(Debug, Clone, Copy)]
struct Touch {
    point: Point,
    normal: Vector2<f64>,
    depth: f64,
    on_edge: bool,
}

/// The ground near one unit: its polyline and which vertices are corners (convex: the
/// ground turns clockwise there, left to right).
#[derive(Default)]
struct GroundNear {
    points: Vec<Point>,
    corner: Vec<bool>,
    /// The straight stretches between the points, those of zero length left out.
    stretches: Vec<Stretch>,
}

/// One straight stretch of [`GroundNear`], with what every circle test needs of it.
struct Stretch {
    start: Point,
    /// Unit vector along it, left to right.
    along: Vector2<f64>,
    length: f64,
    /// Unit normal out of the ground.
    normal: Vector2<f64>,
    x_low: f64,
    x_high: f64,
    /// A vertical face (an obstacle's edge for friction).
    vertical: bool,
}

impl GroundNear {
    /// The ground over [low, high], into the buffers of `reused` (emptied first).
    fn new(ground: &dyn Ground, low: f64, high: f64, reused: GroundNear) -> Self {
        let GroundNear {
            mut points,
            mut corner,
            mut stretches,
        } = reused;
        ground.polyline_between(low, high, &mut points);
        corner.clear();
        corner.extend((0..points.len()).map(|i| {
            if i == 0 || i + 1 == points.len() {
                return false;
            }
            let (a, v, b) = (points[i - 1], points[i], points[i + 1]);
            let (u, w) = (v - a, b - v);
            u.x * w.y - u.y * w.x < 0.0
        }));
        stretches.clear();
        stretches.extend(points.windows(2).filter_map(|pair| {
            let (a, b) = (pair[0], pair[1]);
            let along = b - a;
            let length = along.norm();
            if length <= 0.0 {
                return None;
            }
            let u = along / length;
            Some(Stretch {
                start: a,
                along: u,
                length,
                normal: Vector2::new(-u.y, u.x),
                x_low: a.x.min(b.x),
                x_high: a.x.max(b.x),
                vertical: u.x.abs() < 1e-12,
            })
        }));
        GroundNear {
            points,
            corner,
            stretches,
        }
    }

    /// Where a circle at `centre` of `radius` cuts into a straight stretch of ground
    /// (corners: [`Self::corner_in_circle`]).
    fn circle(&self, centre: Point, radius: f64, out: &mut Vec<Touch>) {
        for stretch in &self.stretches {
            if stretch.x_high < centre.x - radius || stretch.x_low > centre.x + radius {
                continue;
            }
            let from = centre - stretch.start;
            let t = from.dot(&stretch.along);
            if t <= 0.0 || t >= stretch.length {
                continue;
            }
            let depth = radius - from.dot(&stretch.normal);
            if depth > 0.0 {
                out.push(Touch {
                    point: stretch.start + stretch.along * t,
                    normal: stretch.normal,
                    depth,
                    on_edge: stretch.vertical,
                });
            }
        }
    }

    /// How far corner `v` (index `i`) cuts into a circle at `centre` of `radius`, with the
    /// contact's normal (from the corner towards the centre), when the centre is in the
    /// corner's normal cone (elsewhere a straight stretch beside it is nearer).
    fn corner_in_circle(
        &self,
        i: usize,
        centre: Point,
        radius: f64,
    ) -> Option<(f64, Vector2<f64>)> {
        let points = &self.points;
        let v = points[i];
        let offset = centre - v;
        if offset.dot(&(v - points[i - 1])) < 0.0 || offset.dot(&(points[i + 1] - v)) > 0.0 {
            return None;
        }
        let distance = offset.norm();
        let depth = radius - distance;
        (depth > 0.0 && distance > 0.0).then(|| (depth, offset / distance))
    }
}

/// What a terrain corner bears on.
#[derive(Debug, Clone, Copy)]
enum Piece {
    /// An envelope: 0 the sprocket, k + 1 wheel k, n + 1 the idler.
    Envelope(usize),
    /// The span from envelope `front` to the next, at fraction `t` along it.
    Span { front: usize, t: f64 },
}

/// One side of a settling scan: where it stands and what it last found.
struct ScanSide {
    link_angle: f64,
    hitch_height: f64,
    reaches: Vec<Vec<f64>>,
    moment: Option<f64>,
    alive: bool,
}

/// One unit in one pose: what its arms' balance needs.
struct UnitFrame {
    unit: usize,
    pitched: PitchedBar,
    arm_length: f64,
    pivots: Vec<Point>,
    sprocket: Point,
    idler: Point,
    /// The unit's up direction (normal to the sprocket–idler line).
    up: Vector2<f64>,
    ground: GroundNear,
    /// Where the sprocket's and the idler's envelopes cut into straight stretches
    /// (rigid on the body: the same at every reach).
    sprocket_touches: Vec<Touch>,
    idler_touches: Vec<Touch>,
    law: ContactLaw,
    radius: f64,
    /// The friction coefficients offered on straight ground and on edges.
    soil_friction: f64,
    edge_friction: f64,
    /// Reach bounds (sin of the stop and free arm angles).
    low: f64,
    high: f64,
    /// With the pose's rates asked for ([`Self::with_pose_rates`]): how each envelope's
    /// centre (0 the sprocket, k + 1 wheel k at its fixed reach, n + 1 the idler) moves
    /// against the ground with ψ and with Z_A, and how the ground moves in the frame (its
    /// x; the placement's shift). Empty otherwise.
    pose_moves: Vec<[Vector2<f64>; 2]>,
    ground_moves: [Vector2<f64>; 2],
}

/// The buffers of a [`UnitFrame`], handed back to this thread's [`FRAMES`] when it is
/// dropped (a frame is built for every unit at every evaluation of the track model).
#[derive(Default)]
struct FrameBuffers {
    pivots: Vec<Point>,
    ground: GroundNear,
    sprocket_touches: Vec<Touch>,
    idler_touches: Vec<Touch>,
    pose_moves: Vec<[Vector2<f64>; 2]>,
}

impl Drop for UnitFrame {
    fn drop(&mut self) {
        let buffers = FrameBuffers {
            pivots: std::mem::take(&mut self.pivots),
            ground: std::mem::take(&mut self.ground),
            sprocket_touches: std::mem::take(&mut self.sprocket_touches),
            idler_touches: std::mem::take(&mut self.idler_touches),
            pose_moves: std::mem::take(&mut self.pose_moves),
        };
        // At most a few frames live at once; at a thread's exit the pool may be gone.
        let _ = FRAMES.try_with(|pool| {
            if let Ok(mut pool) = pool.try_borrow_mut()
                && pool.len() < 8
            {
                pool.push(buffers);
            }
        });
    }
}

/// The working buffers of [`UnitFrame::forces_into`], one set per thread.
#[derive(Default)]
struct Scratch {
    /// Every envelope's centre, front to back: the sprocket, the wheels, the idler.
    envelopes: Vec<Point>,
    spans: Vec<(Vector2<f64>, Vector2<f64>)>,
    own: Vec<Vector2<f64>>,
    shares: Vec<Vector2<f64>>,
    dcarried: Vec<[Vector2<f64>; 3]>,
    touches: Vec<Touch>,
    pieces: Vec<(f64, Vector2<f64>, Piece)>,
}

/// The arms' Newton's working buffers ([`UnitFrame::solve_from`]), one set per thread:
/// the residual, the line search's trial point with its residual and forces (swapped in
/// when accepted), the step's right-hand side, Jacobian and solve.
#[derive(Default)]
struct ArmsWork {
    r: Vec<f64>,
    /// The bar law at each wheel of the current point (and of the trial), from the
    /// residual's evaluation: the Jacobian's, not evaluated again.
    bars: Vec<BarAt>,
    trial: Vec<f64>,
    rt: Vec<f64>,
    trial_bars: Vec<BarAt>,
    trial_forces: RunForces,
    rhs: Vec<f64>,
    jacobian: ArmBands,
    factors: TridiagonalFactors,
    direction: Vec<f64>,
}

thread_local! {
    static FRAMES: std::cell::RefCell<Vec<FrameBuffers>> = const { std::cell::RefCell::new(Vec::new()) };
    /// The run's forces of [`Assembly::track_residual`]'s unit after unit.
    static RUN: std::cell::RefCell<RunForces> = std::cell::RefCell::new(RunForces::default());
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
    static ARMS: std::cell::RefCell<ArmsWork> = std::cell::RefCell::new(ArmsWork::default());
}

#[cfg(test)]
thread_local! {
    /// Link angles a settling scan turned to on this thread (for the tests).
    pub(crate) static SETTLE_TURNS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// A unit's run at given reaches.
#[derive(Default)]
struct RunForces {
    /// The wheels' generalised loads: Σ normal forces on each envelope, as the bar's
    /// vertical-equivalent load F_z − F_x tan θ.
    loads: Vec<f64>,
    centres: Vec<Point>,
    /// (envelope, touch, force): envelope 0 the sprocket, k + 1 wheel k, n + 1 the idler;
    /// span touches carry the span's front envelope, its rear one and t.
    bearings: Vec<(ContactPart, Touch, f64)>,
    /// The normal forces each wheel carries (its own contacts and its shares of the
    /// spans beside it), as vectors.
    carried: Vec<Vector2<f64>>,
    /// The same, each force times the friction coefficient of its contact (the
    /// tangential forces per unit utilisation, turned by the normal).
    carried_friction: Vec<Vector2<f64>>,
    /// ∂loads_k/∂reach_j, tridiagonal (wheel k's load depends on its own reach and, through
    /// the spans beside it, on its neighbours').
    load_bands: ArmBands,
    /// How the run's total ground force and moment change with each wheel's reach.
    reach_rates: Vec<ReachRate>,
    /// With the frame's pose moves ([`UnitFrame::with_pose_rates`]): ∂carried_k/∂ψ and
    /// ∂carried_k/∂Z_A at fixed reaches, and the run's total force and moment rates in ψ
    /// and Z_A. Empty and zero otherwise.
    pose_carried: Vec<[Vector2<f64>; 2]>,
    pose_rates: [ReachRate; 2],
}

/// How the ground's total force and moment (about the frame origin) on one track side of
/// a run change with one wheel's reach: the normal forces' part, and the friction's part
/// per unit of traction utilisation (the force at λ is normal + λ friction).
#[derive(Debug, Clone, Copy, Default)]
struct ReachRate {
    normal: Vector2<f64>,
    normal_moment: f64,
    friction: Vector2<f64>,
    friction_moment: f64,
}

impl ReachRate {
    /// The rows of the pose's residual (vertical force, moment, horizontal force) in the
    /// reach, both track sides, at traction utilisation λ.
    fn pose_rows(&self, lambda: f64) -> [f64; 3] {
        [
            2.0 * (self.normal.y + lambda * self.friction.y),
            2.0 * (self.normal_moment + lambda * self.friction_moment),
            2.0 * (self.normal.x + lambda * self.friction.x),
        ]
    }

    /// A contact's share: at `point` with unit `normal`, normal force `force` and
    /// friction `mu`, whose force, normal and point change at `d_force`, `d_normal` and
    /// `d_point` with the reach.
    #[allow(clippy::too_many_arguments)]
    fn add(
        &mut self,
        point: Point,
        normal: Vector2<f64>,
        force: f64,
        mu: f64,
        d_force: f64,
        d_normal: Vector2<f64>,
        d_point: Vector2<f64>,
    ) {
        let cross = |p: Vector2<f64>, f: Vector2<f64>| p.x * f.y - p.y * f.x;
        // The tangent t = (n_z, −n_x) of Bearing::force.
        let tangent = Vector2::new(normal.y, -normal.x);
        let d_tangent = Vector2::new(d_normal.y, -d_normal.x);
        let normal_force = force * normal;
        let d_normal_force = d_force * normal + force * d_normal;
        let friction_force = mu * force * tangent;
        let d_friction_force = mu * (d_force * tangent + force * d_tangent);
        self.normal += d_normal_force;
        self.normal_moment += cross(d_point, normal_force) + cross(point.coords, d_normal_force);
        self.friction += d_friction_force;
        self.friction_moment +=
            cross(d_point, friction_force) + cross(point.coords, d_friction_force);
    }
}

impl UnitFrame {
    fn wheel_count(&self) -> usize {
        self.pivots.len()
    }

    /// Asks this frame's force runs for the pose's rates too ([`RunForces::pose_rates`]):
    /// `pose` is the frame's, `offset_rate` ∂(placement offset)/∂ψ (the ground moves in
    /// the frame by it; not with Z_A). The chain turns about the frame origin with ψ and
    /// rises with Z_A; a wheel at a fixed reach moves with its pivot.
    fn with_pose_rates(&mut self, pose: &ChainPose<'_, '_>, offset_rate: f64) {
        let ground = [Vector2::new(offset_rate, 0.0), Vector2::zeros()];
        let relative = |p: Point| {
            [
                pose.turn_rate(p) - ground[0],
                Vector2::new(0.0, 1.0) - ground[1],
            ]
        };
        let mut moves = std::mem::take(&mut self.pose_moves);
        moves.clear();
        moves.push(relative(self.sprocket));
        moves.extend(self.pivots.iter().map(|&pivot| relative(pivot)));
        moves.push(relative(self.idler));
        self.pose_moves = moves;
        self.ground_moves = ground;
    }

    /// The friction coefficient a contact offers.
    fn friction(&self, on_edge: bool) -> f64 {
        if on_edge {
            self.edge_friction
        } else {
            self.soil_friction
        }
    }

    fn centre(&self, wheel: usize, reach: f64) -> Point {
        let cos = (1.0 - reach * reach).max(0.0).sqrt();
        let pivot = self.pivots[wheel];
        Point::new(
            pivot.x - self.arm_length * cos,
            pivot.y - self.arm_length * reach,
        )
    }

    /// The bar's load at `reach` (the one arm law).
    fn bar_load(&self, reach: f64) -> f64 {
        self.pitched.arm(reach).load
    }

    /// The run's forces at `reaches`; the bearings listed only when `record`.
    #[cfg(test)]
    fn forces(&self, reaches: &[f64], record: bool) -> RunForces {
        let mut out = RunForces::default();
        self.forces_into(reaches, record, &mut out);
        out
    }

    /// The run's forces at `reaches` into `out` (its buffers reused: this runs for every
    /// evaluation of every arm; the bearings listed only when `record`), with the working
    /// buffers of this thread's [`SCRATCH`].
    fn forces_into(&self, reaches: &[f64], record: bool, out: &mut RunForces) {
        SCRATCH.with_borrow_mut(|scratch| self.forces_with(reaches, record, out, scratch));
    }

    fn forces_with(
        &self,
        reaches: &[f64],
        record: bool,
        out: &mut RunForces,
        scratch: &mut Scratch,
    ) {
        let n = self.wheel_count();
        let RunForces {
            loads,
            centres,
            bearings,
            carried,
            carried_friction,
            load_bands,
            reach_rates,
            pose_carried,
            pose_rates,
        } = out;
        // The pose's rates at fixed reaches, where asked for: every envelope moves.
        let posed = !self.pose_moves.is_empty();
        pose_carried.clear();
        *pose_rates = [ReachRate::default(); 2];
        if posed {
            pose_carried.resize(n, [Vector2::zeros(); 2]);
        }
        centres.clear();
        centres.extend((0..n).map(|k| self.centre(k, reaches[k])));
        let Scratch {
            envelopes,
            spans,
            own,
            shares,
            dcarried,
            touches,
            pieces,
        } = scratch;
        // Envelopes front to back: sprocket, wheels, idler.
        envelopes.clear();
        envelopes.push(self.sprocket);
        envelopes.extend_from_slice(centres);
        envelopes.push(self.idler);
        let envelopes = &*envelopes;
        let envelope = |e: usize| -> Point { envelopes[e] };
        // Each span's direction (front end to rear end) and down normal, front to back.
        spans.clear();
        spans.extend((0..=n).map(|j| {
            let d = envelope(j + 1) - envelope(j);
            let length = d.norm();
            let along = if length > 0.0 {
                d / length
            } else {
                Vector2::new(-1.0, 0.0)
            };
            let mut normal = Vector2::new(-along.y, along.x);
            if normal.dot(&self.up) > 0.0 {
                normal = -normal;
            }
            (along, normal)
        }));
        let spans = &*spans;
        let part_of = |e: usize| -> ContactPart {
            if e == 0 {
                ContactPart::Sprocket { unit: self.unit }
            } else if e == n + 1 {
                ContactPart::Idler { unit: self.unit }
            } else {
                ContactPart::Wheel(WheelId {
                    unit: self.unit,
                    wheel: e - 1,
                })
            }
        };
        // How each envelope's centre moves with its wheel's reach (the sprocket and idler
        // are rigid): (L s / cos θ, −L).
        let moves = |e: usize| -> Vector2<f64> {
            if (1..=n).contains(&e) {
                let reach = reaches[e - 1];
                let cos = (1.0 - reach * reach).max(f64::MIN_POSITIVE).sqrt();
                Vector2::new(self.arm_length * reach / cos, -self.arm_length)
            } else {
                Vector2::zeros()
            }
        };
        // ∂carried_k/∂reach_j for j = k − 1, k, k + 1 (entries 0, 1, 2).
        let reset = |v: &mut Vec<Vector2<f64>>| {
            v.clear();
            v.resize(n, Vector2::zeros());
        };
        dcarried.clear();
        dcarried.resize(n, [Vector2::zeros(); 3]);
        reset(own);
        reset(shares);
        reset(carried_friction);
        reach_rates.clear();
        reach_rates.resize(n, ReachRate::default());
        bearings.clear();
        type Found = Vec<(ContactPart, Touch, f64)>;
        let push = |e: usize,
                    touch: Touch,
                    force: f64,
                    own: &mut [Vector2<f64>],
                    own_friction: &mut [Vector2<f64>],
                    found: &mut Found| {
            if (1..=n).contains(&e) {
                own[e - 1] += force * touch.normal;
                own_friction[e - 1] += self.friction(touch.on_edge) * force * touch.normal;
            }
            if record {
                found.push((part_of(e), touch, force));
            }
        };
        for e in 0..n + 2 {
            let touches: &[Touch] = if e == 0 {
                &self.sprocket_touches
            } else if e == n + 1 {
                &self.idler_touches
            } else {
                touches.clear();
                self.ground.circle(envelope(e), self.radius, touches);
                touches
            };
            for touch in touches.iter() {
                let force = self.law.force(touch.depth);
                if force > 0.0 {
                    // On a straight stretch the normal is fixed; the depth falls as the
                    // centre moves along it, and the centre's foot slides along it: the
                    // force's and the point's changes for a move of the centre.
                    let along = Vector2::new(touch.normal.y, -touch.normal.x);
                    let rate = |centre_move: Vector2<f64>| {
                        let depth_rate = -touch.normal.dot(&centre_move);
                        (
                            self.law.slope(touch.depth) * depth_rate,
                            along * along.dot(&centre_move),
                        )
                    };
                    let mu = self.friction(touch.on_edge);
                    // For a move of the centre (and of the ground, which carries the
                    // point): into the wheel's carried change and a run's rate.
                    let into = |centre_move: Vector2<f64>,
                                ground_move: Vector2<f64>,
                                carried: Option<&mut Vector2<f64>>,
                                run: &mut ReachRate| {
                        let (d_force, d_point) = rate(centre_move);
                        if let Some(carried) = carried {
                            *carried += d_force * touch.normal;
                        }
                        run.add(
                            touch.point,
                            touch.normal,
                            force,
                            mu,
                            d_force,
                            Vector2::zeros(),
                            d_point + ground_move,
                        );
                    };
                    if (1..=n).contains(&e) {
                        into(
                            moves(e),
                            Vector2::zeros(),
                            Some(&mut dcarried[e - 1][1]),
                            &mut reach_rates[e - 1],
                        );
                    }
                    if posed {
                        for q in 0..2 {
                            into(
                                self.pose_moves[e][q],
                                self.ground_moves[q],
                                (1..=n).contains(&e).then(|| &mut pose_carried[e - 1][q]),
                                &mut pose_rates[q],
                            );
                        }
                    }
                    push(e, *touch, force, own, carried_friction, bearings);
                }
            }
        }
        // A corner bears on the part of the run it cuts deepest into: an envelope, or a
        // span's strip (between its tangent points, within R of it). Where two meet (a
        // span's tangent point) both depths agree, so the force does not jump.
        for (i, v) in self.ground.points.iter().enumerate() {
            if !self.ground.corner[i] {
                continue;
            }
            // Every envelope that wraps the corner, and every span whose strip holds it
            // (two at once only beside a wheel the belt does not wrap, at a concave kink).
            pieces.clear();
            for e in 0..n + 2 {
                let centre = envelope(e);
                if (v.x - centre.x).abs() >= self.radius || (v.y - centre.y).abs() >= self.radius {
                    continue;
                }
                // The belt wraps the envelope from the end of the span before it to the
                // start of the one after it.
                let wrapped = |offset: Vector2<f64>| {
                    e.checked_sub(1)
                        .is_none_or(|j| offset.dot(&spans[j].0) <= 0.0)
                        && (e > n || offset.dot(&spans[e].0) >= 0.0)
                };
                if let Some((depth, normal)) =
                    self.ground.corner_in_circle(i, envelope(e), self.radius)
                    && wrapped(envelope(e) - v)
                {
                    pieces.push((depth, normal, Piece::Envelope(e)));
                }
            }
            for (front, &(along, normal)) in spans.iter().enumerate() {
                let p = envelope(front) + self.radius * normal;
                let length = (envelope(front + 1) - envelope(front)).dot(&along);
                if length <= 0.0 {
                    continue;
                }
                let t = (v - p).dot(&along) / length;
                let depth = -(v - p).dot(&normal);
                if t > 0.0 && t < 1.0 && depth > 0.0 {
                    pieces.push((depth, -normal, Piece::Span { front, t }));
                }
            }
            for &(depth, normal, piece) in pieces.iter() {
                let force = self.law.force(depth);
                if force <= 0.0 {
                    continue;
                }
                let touch = Touch {
                    point: *v,
                    normal,
                    depth,
                    on_edge: true,
                };
                match piece {
                    Piece::Envelope(e) => {
                        // Along the line from the corner to the centre: the depth falls
                        // with the centre's move along it, the normal turns with the
                        // move across it (the force's and the normal's changes).
                        let distance = (envelope(e) - v).norm();
                        let rate = |centre_move: Vector2<f64>| {
                            let along = normal.dot(&centre_move);
                            (
                                -self.law.slope(depth) * along,
                                (centre_move - along * normal) / distance,
                            )
                        };
                        // For a move of the centre (the corner moves with the ground): into
                        // the wheel's carried change and a run's rate.
                        let into = |centre_move: Vector2<f64>,
                                    ground_move: Vector2<f64>,
                                    carried: Option<&mut Vector2<f64>>,
                                    run: &mut ReachRate| {
                            let (d_force, turn) = rate(centre_move);
                            if let Some(carried) = carried {
                                *carried += d_force * normal + force * turn;
                            }
                            run.add(
                                *v,
                                normal,
                                force,
                                self.friction(true),
                                d_force,
                                turn,
                                ground_move,
                            );
                        };
                        if (1..=n).contains(&e) {
                            into(
                                moves(e),
                                Vector2::zeros(),
                                Some(&mut dcarried[e - 1][1]),
                                &mut reach_rates[e - 1],
                            );
                        }
                        if posed {
                            for q in 0..2 {
                                into(
                                    self.pose_moves[e][q],
                                    self.ground_moves[q],
                                    (1..=n).contains(&e).then(|| &mut pose_carried[e - 1][q]),
                                    &mut pose_rates[q],
                                );
                            }
                        }
                        push(e, touch, force, own, carried_friction, bearings)
                    }
                    Piece::Span { front, t } => {
                        let back = front + 1;
                        // The span's ends move with their wheels: its direction, its down
                        // normal n_s (the touch's normal is −n_s), the corner's depth
                        // δ = R − (v − e_f)·n_s and fraction t = (v − e_f)·along / |d| all
                        // change; d(share) for a move of either end.
                        let (along_dir, span_normal) = spans[front];
                        let ends = envelope(back) - envelope(front);
                        let length = ends.norm();
                        let from_front = v - envelope(front);
                        let slope = self.law.slope(depth);
                        let share_change = |d_front: Vector2<f64>, d_back: Vector2<f64>| {
                            let d_ends = d_back - d_front;
                            let d_along = (d_ends - along_dir * along_dir.dot(&d_ends)) / length;
                            // n_s is ±(−along_y, along_x): the same sign for its change.
                            let perp = Vector2::new(-along_dir.y, along_dir.x);
                            let sign = if perp.dot(&span_normal) >= 0.0 {
                                1.0
                            } else {
                                -1.0
                            };
                            let d_normal = sign * Vector2::new(-d_along.y, d_along.x);
                            let d_depth = d_front.dot(&span_normal) - from_front.dot(&d_normal);
                            let d_t = (-d_front.dot(&along_dir) + from_front.dot(&d_along))
                                / length
                                - t * along_dir.dot(&d_ends) / length;
                            let d_force = slope * d_depth;
                            // share_front = (1 − t) F N, share_back = t F N, N = −n_s.
                            let d_front_share = -d_t * force * normal
                                + (1.0 - t) * d_force * normal
                                - (1.0 - t) * force * d_normal;
                            let d_back_share =
                                d_t * force * normal + t * d_force * normal - t * force * d_normal;
                            (d_front_share, d_back_share, d_force, d_normal)
                        };
                        // Each end's wheel moved in turn: its own share's change on its
                        // diagonal, the other end's share's on that wheel's band towards it
                        // (lower for the rear end, upper for the front), and the whole
                        // contact's force (both shares; the touch's normal is −n_s) for the
                        // run's total.
                        let friction = self.friction(true);
                        for moved_front in [true, false] {
                            let (moved, other, band) = if moved_front {
                                (front, back, 0)
                            } else {
                                (back, front, 2)
                            };
                            if !(1..=n).contains(&moved) {
                                continue;
                            }
                            let (d_front, d_back) = if moved_front {
                                (moves(front), Vector2::zeros())
                            } else {
                                (Vector2::zeros(), moves(back))
                            };
                            let (on_front, on_back, d_force, d_normal) =
                                share_change(d_front, d_back);
                            let (on_moved, on_other) = if moved_front {
                                (on_front, on_back)
                            } else {
                                (on_back, on_front)
                            };
                            dcarried[moved - 1][1] += on_moved;
                            if (1..=n).contains(&other) {
                                dcarried[other - 1][band] += on_other;
                            }
                            reach_rates[moved - 1].add(
                                *v,
                                normal,
                                force,
                                friction,
                                d_force,
                                -d_normal,
                                Vector2::zeros(),
                            );
                        }
                        // Both ends move with the pose; the corner with the ground.
                        if posed {
                            for q in 0..2 {
                                let (on_front, on_back, d_force, d_normal) = share_change(
                                    self.pose_moves[front][q],
                                    self.pose_moves[back][q],
                                );
                                if (1..=n).contains(&front) {
                                    pose_carried[front - 1][q] += on_front;
                                }
                                if (1..=n).contains(&back) {
                                    pose_carried[back - 1][q] += on_back;
                                }
                                pose_rates[q].add(
                                    *v,
                                    normal,
                                    force,
                                    friction,
                                    d_force,
                                    -d_normal,
                                    self.ground_moves[q],
                                );
                            }
                        }
                        if (1..=n).contains(&front) {
                            shares[front - 1] += (1.0 - t) * force * normal;
                            carried_friction[front - 1] += friction * (1.0 - t) * force * normal;
                        }
                        if (1..=n).contains(&back) {
                            shares[back - 1] += t * force * normal;
                            carried_friction[back - 1] += friction * t * force * normal;
                        }
                        if record {
                            bearings.push((
                                ContactPart::Span {
                                    unit: self.unit,
                                    span: front,
                                    wheels: n,
                                },
                                touch,
                                force,
                            ));
                        }
                    }
                }
            }
        }
        carried.clear();
        carried.extend((0..n).map(|k| own[k] + shares[k]));
        load_bands.resize(n);
        loads.clear();
        loads.extend((0..n).map(|k| {
            let f = carried[k];
            let reach = reaches[k];
            let cos = (1.0 - reach * reach).max(f64::MIN_POSITIVE).sqrt();
            let tan = reach / cos;
            // d(F_z − F_x tan θ)/ds: tan θ = s / cos θ turns at 1 / cos³ θ.
            let [before, own, after] = dcarried[k];
            load_bands.lower[k] = before.y - before.x * tan;
            load_bands.diagonal[k] = own.y - own.x * tan - f.x / (cos * cos * cos);
            load_bands.upper[k] = after.y - after.x * tan;
            f.y - f.x * tan
        }));
    }

    /// [`Self::residual_into`], allocated.
    #[cfg(test)]
    fn residual(&self, reaches: &[f64], scale: f64, record: bool) -> (Vec<f64>, RunForces) {
        let (mut residual, mut forces) = (Vec::new(), RunForces::default());
        self.residual_into(reaches, scale, record, &mut residual, &mut forces);
        (residual, forces)
    }

    /// The complementarity residual of the arms' balance: for each wheel, reach − clamp(
    /// reach + (bar load − ground load) / c, stop, free), zero exactly where the bar
    /// balances the ground between the bounds, or the wheel hangs free with nothing to
    /// carry, or sits on its stop with more than its bar can take; into `residual`, with
    /// the run's forces into `forces` (bearings listed when `record`; buffers reused).
    #[cfg(test)]
    fn residual_into(
        &self,
        reaches: &[f64],
        scale: f64,
        record: bool,
        residual: &mut Vec<f64>,
        forces: &mut RunForces,
    ) {
        let mut bars = Vec::new();
        self.residual_with_bars(reaches, scale, record, residual, &mut bars, forces);
    }

    /// The complementarity residual of the arms' balance at `reaches` (as `residual_into`
    /// in the tests), with the bar law at each wheel into `bars` (for
    /// [`Self::residual_bands_into`]: the bar law evaluated once per wheel and point).
    fn residual_with_bars(
        &self,
        reaches: &[f64],
        scale: f64,
        record: bool,
        residual: &mut Vec<f64>,
        bars: &mut Vec<BarAt>,
        forces: &mut RunForces,
    ) {
        self.forces_into(reaches, record, forces);
        residual.clear();
        bars.clear();
        for (&s, &load) in reaches.iter().zip(&forces.loads) {
            let arm = self.pitched.arm(s);
            let free = s + (arm.load - load) / scale;
            residual.push(s - free.clamp(self.low, self.high));
            // The slope is taken inside the range at the free bound (as a difference into
            // the range would see it).
            let slope = if s >= self.high {
                self.pitched.arm(self.high - 1e-12).dload.1
            } else {
                arm.dload.1
            };
            bars.push(BarAt {
                free,
                slope,
                pitch_rate: arm.dload.0,
            });
        }
    }

    /// [`Self::residual_bands_into`], allocated.
    #[cfg(test)]
    fn residual_bands(&self, reaches: &[f64], forces: &RunForces, scale: f64) -> ArmBands {
        let (mut bands, mut residual, mut bars) = (ArmBands::default(), Vec::new(), Vec::new());
        let mut again = RunForces::default();
        self.residual_with_bars(reaches, scale, false, &mut residual, &mut bars, &mut again);
        self.residual_bands_into(&bars, forces, scale, &mut bands);
        bands
    }

    /// The residual's tridiagonal Jacobian at a point from the bar law and the run's
    /// forces there ([`Self::residual_with_bars`]), into `bands` (its buffers reused):
    /// where the clamp holds a wheel at a bound, 1 on the diagonal; elsewhere
    /// −(∂bar/∂s − ∂load/∂s) / c.
    fn residual_bands_into(
        &self,
        bars: &[BarAt],
        forces: &RunForces,
        scale: f64,
        bands: &mut ArmBands,
    ) {
        bands.resize(self.wheel_count());
        for (k, bar) in bars.iter().enumerate() {
            if bar.free <= self.low || bar.free >= self.high {
                bands.diagonal[k] = 1.0;
                continue;
            }
            bands.diagonal[k] = -(bar.slope - forces.load_bands.diagonal[k]) / scale;
            bands.lower[k] = forces.load_bands.lower[k] / scale;
            bands.upper[k] = forces.load_bands.upper[k] / scale;
        }
    }

    /// The arms' balance from `start`, else from every arm hanging free, else from every
    /// arm on its stop; with the run's forces there (bearings listed).
    fn solve(&self, start: &[f64]) -> Result<(Vec<f64>, RunForces), TrackFailure> {
        let (mut reaches, mut forces) = (Vec::new(), RunForces::default());
        self.solve_into(start, ARMS_TOLERANCE, &mut reaches, &mut forces, None)?;
        Ok((reaches, forces))
    }

    /// [`Self::solve`] into `reaches` and `forces` (their buffers reused); with `kept`,
    /// the residual and the bar law at each wheel at the answer too, as
    /// [`Self::residual_with_bars`] gives them there (the run is not made again).
    fn solve_into(
        &self,
        start: &[f64],
        tolerance: f64,
        reaches: &mut Vec<f64>,
        forces: &mut RunForces,
        mut kept: Option<(&mut Vec<f64>, &mut Vec<BarAt>)>,
    ) -> Result<(), TrackFailure> {
        let n = self.wheel_count();
        let mut solve = |start: &[f64], reaches: &mut Vec<f64>, forces: &mut RunForces| {
            let kept = kept.as_mut().map(|(r, b)| (&mut **r, &mut **b));
            self.solve_from(start, tolerance, reaches, forces, kept)
        };
        let first = solve(start, reaches, forces);
        let solved = if first.is_ok() || start.is_empty() {
            first
        } else {
            solve(&vec![self.high; n], reaches, forces)
                .or_else(|_| solve(&vec![self.low; n], reaches, forces))
                .or(first)
        };
        solved?;
        if snap_to_bounds(reaches, self.low, self.high) {
            match kept {
                Some((residual, bars)) => {
                    let scale = self.law.stiffness * self.arm_length;
                    self.residual_with_bars(reaches, scale, true, residual, bars, forces);
                }
                None => self.forces_into(reaches, true, forces),
            }
        }
        Ok(())
    }

    /// The residual's tridiagonal Jacobian at `s` (residual `r` there) by forward
    /// differences, every third wheel moved at once: the check of
    /// [`Self::residual_bands_into`].
    #[cfg(test)]
    fn differenced_bands(&self, s: &[f64], r: &[f64], scale: f64) -> ArmBands {
        let n = self.wheel_count();
        let step = 1e-9;
        let mut bands = ArmBands::default();
        bands.resize(n);
        // Away from the upper bound, so that the clamp does not hide the slope.
        let signed = |j: usize| if s[j] + step > self.high { -step } else { step };
        for colour in 0..3.min(n) {
            let mut plus = s.to_vec();
            for j in (colour..n).step_by(3) {
                plus[j] += signed(j);
            }
            let (rp, _) = self.residual(&plus, scale, false);
            for i in 0..n {
                for (j, band) in [
                    (i.wrapping_sub(1), &mut bands.lower),
                    (i, &mut bands.diagonal),
                    (i + 1, &mut bands.upper),
                ] {
                    if j < n && j % 3 == colour {
                        band[i] = (rp[i] - r[i]) / signed(j);
                    }
                }
            }
        }
        bands
    }

    /// The arms' balance from `start` into `s` and `forces`: semismooth Newton on the
    /// complementarity residual with its analytic tridiagonal Jacobian
    /// ([`Self::residual_bands_into`]) and backtracking.
    /// With `kept`, the residual and bar laws of the run at the answer as well (the
    /// line search swaps them in with the reaches and forces they belong to).
    fn solve_from(
        &self,
        start: &[f64],
        tolerance: f64,
        s: &mut Vec<f64>,
        forces: &mut RunForces,
        kept: Option<(&mut Vec<f64>, &mut Vec<BarAt>)>,
    ) -> Result<(), TrackFailure> {
        let mut work = ARMS.with_borrow_mut(std::mem::take);
        let solved = self.solve_from_with(start, tolerance, &mut work, s, forces);
        if solved.is_ok()
            && let Some((residual, bars)) = kept
        {
            residual.clone_from(&work.r);
            bars.clone_from(&work.bars);
        }
        ARMS.with_borrow_mut(|pool| *pool = work);
        solved
    }

    fn solve_from_with(
        &self,
        start: &[f64],
        tolerance: f64,
        pool: &mut ArmsWork,
        s: &mut Vec<f64>,
        forces: &mut RunForces,
    ) -> Result<(), TrackFailure> {
        let n = self.wheel_count();
        // c: the load per unit of reach a contact's stiffness gives, so that one step
        // of the clamp moves a wheel about as far as its contact would.
        let scale = self.law.stiffness * self.arm_length;
        s.clear();
        s.extend((0..n).map(|k| {
            start
                .get(k)
                .copied()
                .unwrap_or(self.high)
                .clamp(self.low, self.high)
        }));
        let norm = |r: &[f64]| r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let ArmsWork {
            r,
            bars,
            trial,
            rt,
            trial_bars,
            trial_forces,
            rhs,
            jacobian,
            factors,
            direction,
        } = pool;
        self.residual_with_bars(s, scale, true, r, bars, forces);
        // A stalled line search still ends well within round-off of the balance.
        let acceptable = tolerance.max(1e-10);
        for _ in 0..60 {
            let current = norm(r);
            if current <= tolerance {
                return Ok(());
            }
            self.residual_bands_into(bars, forces, scale, jacobian);
            rhs.clear();
            rhs.extend(r.iter().map(|v| -v));
            // Thomas's O(n) solve; the dense LU where the band needs pivoting.
            let thomas = solve_tridiagonal_into(
                &jacobian.lower,
                &jacobian.diagonal,
                &jacobian.upper,
                rhs,
                factors,
                direction,
            );
            if thomas.is_err() {
                *direction = solve_dense(&jacobian.dense(), rhs)
                    .map_err(|_| TrackFailure::Arms { norm: current })?;
            }
            // A loaded wheel rising (its reach falling) may move further than one
            // coming down: it unloads on the way and cannot overshoot into the ground.
            let mut alpha: f64 = direction
                .iter()
                .zip(&forces.loads)
                .map(|(&d, &load)| {
                    let cap = if d < 0.0 && load > 0.0 {
                        MAX_RISE_STEP
                    } else {
                        MAX_REACH_STEP
                    };
                    if d.abs() > cap { cap / d.abs() } else { 1.0 }
                })
                .fold(1.0, f64::min);
            let mut accepted = false;
            for _ in 0..30 {
                trial.clear();
                trial.extend(
                    s.iter()
                        .zip(direction.iter())
                        .map(|(x, d)| (x + alpha * d).clamp(self.low, self.high)),
                );
                self.residual_with_bars(trial, scale, true, rt, trial_bars, trial_forces);
                if norm(rt) < (1.0 - 1e-4 * alpha) * current {
                    std::mem::swap(s, trial);
                    std::mem::swap(r, rt);
                    std::mem::swap(bars, trial_bars);
                    std::mem::swap(forces, trial_forces);
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                return if current <= acceptable {
                    Ok(())
                } else {
                    Err(TrackFailure::Arms { norm: current })
                };
            }
        }
        let current = norm(r);
        if current <= acceptable {
            Ok(())
        } else {
            Err(TrackFailure::Arms { norm: current })
        }
    }
}

/// An arm within round-off (1e-12) of a bound of its range is on it (hanging free, or on
/// its stop): `reaches` moved there; whether any moved.
fn snap_to_bounds(reaches: &mut [f64], low: f64, high: f64) -> bool {
    let mut moved = false;
    for s in reaches.iter_mut() {
        let snapped = if *s > high - 1e-12 {
            high
        } else if *s < low + 1e-12 {
            low
        } else {
            *s
        };
        moved |= snapped.to_bits() != s.to_bits();
        *s = snapped;
    }
    moved
}

/// The bar law at one wheel of a point of the arms' Newton.
#[derive(Debug, Clone, Copy)]
struct BarAt {
    /// Where the residual's clamp sees the wheel: s + (bar load − ground load) / c.
    free: f64,
    /// ∂(bar load)/∂reach.
    slope: f64,
    /// ∂(bar load)/∂(unit pitch) at the reach.
    pitch_rate: f64,
}

/// A tridiagonal matrix over a unit's wheels (row k: ∂/∂reach of wheels k − 1, k, k + 1).
#[derive(Debug, Clone, PartialEq, Default)]
struct ArmBands {
    lower: Vec<f64>,
    diagonal: Vec<f64>,
    upper: Vec<f64>,
}

impl ArmBands {
    /// n × n, every entry zero, the buffers kept.
    fn resize(&mut self, n: usize) {
        for band in [&mut self.lower, &mut self.diagonal, &mut self.upper] {
            band.clear();
            band.resize(n, 0.0);
        }
    }

    /// The matrix, row-major.
    fn dense(&self) -> Vec<f64> {
        let n = self.diagonal.len();
        let mut matrix = vec![0.0; n * n];
        for i in 0..n {
            matrix[i * n + i] = self.diagonal[i];
            if i > 0 {
                matrix[i * n + i - 1] = self.lower[i];
            }
            if i + 1 < n {
                matrix[i * n + i + 1] = self.upper[i];
            }
        }
        matrix
    }
}

impl Assembly<'_> {
    fn unit_frame(
        &self,
        pose: &ChainPose<'_, '_>,
        ground: &dyn Ground,
        unit: usize,
    ) -> Result<UnitFrame, TrackFailure> {
        let bar = &self.bars[unit];
        let pitched = bar
            .pitched(pose.unit_pitch(unit))
            .ok_or(TrackFailure::OutOfModel)?;
        let (stop_angle, free_angle) = pitched.angle_range();
        if free_angle >= std::f64::consts::FRAC_PI_2 || stop_angle <= -std::f64::consts::FRAC_PI_2 {
            return Err(TrackFailure::OutOfModel);
        }
        let body = pose.body(unit);
        let (sprocket, idler) = (body.sprocket(), body.idler());
        let (first_pivot, step) = pose.pivot_line(unit);
        let count = self.wheel_count(unit);
        let reused = FRAMES
            .try_with(|pool| pool.borrow_mut().pop())
            .ok()
            .flatten()
            .unwrap_or_default();
        let mut pivots = reused.pivots;
        pivots.clear();
        pivots.extend((0..count).map(|k| first_pivot + k as f64 * step));
        let d = sprocket - idler;
        let mut up = Vector2::new(-d.y, d.x);
        let length = up.norm();
        up = if length > 0.0 {
            up / length
        } else {
            Vector2::new(0.0, 1.0)
        };
        if up.y < 0.0 && d.x < 0.0 {
            up = -up;
        }
        let radius = self.envelope_radius;
        let reach = bar.arm_length + radius;
        let xs = pivots.iter().map(|p| p.x).chain([sprocket.x, idler.x]);
        let (low, high) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
            (l.min(x), h.max(x))
        });
        let ground = GroundNear::new(ground, low - reach, high + reach, reused.ground);
        let touches_of = |centre: Point, mut touches: Vec<Touch>| {
            touches.clear();
            ground.circle(centre, radius, &mut touches);
            touches
        };
        Ok(UnitFrame {
            unit,
            pitched,
            arm_length: bar.arm_length,
            pivots,
            sprocket,
            idler,
            up,
            sprocket_touches: touches_of(sprocket, reused.sprocket_touches),
            idler_touches: touches_of(idler, reused.idler_touches),
            ground,
            law: ContactLaw {
                stiffness: self.weight / COMPLIANCE_DEPTH,
            },
            radius,
            soil_friction: self.vehicle.ground().friction_coefficient,
            edge_friction: self.vehicle.ground().edge_friction_coefficient,
            low: stop_angle.sin(),
            high: free_angle.sin(),
            pose_moves: {
                let mut moves = reused.pose_moves;
                moves.clear();
                moves
            },
            ground_moves: [Vector2::zeros(); 2],
        })
    }

    /// The track of `unit` in `pose`, its arms balanced from `start` (reaches; empty: free).
    pub(crate) fn unit_track(
        &self,
        pose: &ChainPose<'_, '_>,
        ground: &dyn Ground,
        unit: usize,
        start: &[f64],
        utilisation: f64,
    ) -> Result<UnitTrack, TrackFailure> {
        let frame = self.unit_frame(pose, ground, unit)?;
        let (reaches, forces) = frame.solve(start)?;
        Ok(frame.track(reaches, &forces, utilisation))
    }
}

impl UnitFrame {
    /// A contact of the run as a bearing, with the friction it offers.
    fn bearing(&self, part: ContactPart, touch: &Touch, normal_force: f64) -> Bearing {
        Bearing {
            part,
            point: touch.point,
            normal: touch.normal,
            normal_force,
            depth: touch.depth,
            on_edge: touch.on_edge,
            friction: self.friction(touch.on_edge),
        }
    }

    /// The track at balanced `reaches` with the run's `forces` there (bearings listed),
    /// the wheels' ground loads at traction utilisation `utilisation`.
    fn track(&self, reaches: Vec<f64>, forces: &RunForces, utilisation: f64) -> UnitTrack {
        let wheels = (0..self.wheel_count())
            .map(|k| {
                let reach = reaches[k];
                let excess = self.bar_load(reach) - forces.loads[k];
                let state = if reach >= self.high && forces.loads[k] <= 0.0 {
                    TrackWheelState::Free
                } else if reach <= self.low && excess < 0.0 {
                    TrackWheelState::OnStop { reaction: -excess }
                } else {
                    TrackWheelState::Resting
                };
                // The vertical component of N (n + λ μ_i t) summed: n_z − λ μ_i n_x per
                // unit N.
                let ground_load = forces.carried[k].y - utilisation * forces.carried_friction[k].x;
                TrackWheel {
                    state,
                    arm_angle: reach.asin(),
                    pivot: self.pivots[k],
                    centre: forces.centres[k],
                    ground_load,
                }
            })
            .collect();
        let bearings = forces
            .bearings
            .iter()
            .map(|(part, touch, force)| self.bearing(*part, touch, *force))
            .collect();
        UnitTrack {
            wheels,
            bearings,
            reaches,
        }
    }
}

#[cfg(test)]
impl Assembly<'_> {
    /// The arms' Jacobian's and the reach rates' mismatches against forward differences
    /// ([`UnitFrame::arm_jacobian_mismatch`], [`UnitFrame::reach_rate_mismatch`]) for
    /// `unit` at `reaches` in the pose (ψ, Z_A) over `ground` (frame x). `None` outside
    /// the model.
    pub(crate) fn jacobian_mismatches(
        &self,
        rigid: &Rigid<'_>,
        (link_angle, hitch_height): (f64, f64),
        ground: &dyn Ground,
        unit: usize,
        reaches: &[f64],
    ) -> Option<[(f64, usize); 2]> {
        let pose = self.pose(&rigid.shape, link_angle, hitch_height)?;
        let frame = self.unit_frame(&pose, ground, unit).ok()?;
        Some([
            frame.arm_jacobian_mismatch(reaches),
            frame.reach_rate_mismatch(reaches),
        ])
    }
}

#[cfg(test)]
impl RunForces {
    /// Whether a contact is starting (cut less than 10 nm in): a difference of 1e-9 in
    /// reach sees it start, the derivative does not.
    fn contact_starting(&self) -> bool {
        self.bearings.iter().any(|(_, touch, _)| touch.depth < 1e-8)
    }
}

#[cfg(test)]
impl UnitFrame {
    /// How far the arms' analytic residual Jacobian at `reaches` (held to the arms'
    /// range) is from forward differences: the largest difference relative to its row's
    /// largest entry, with the number of rows compared. Left out, where a difference of
    /// 1e-9 in reach straddles a kink the derivative does not see: rows whose clamp is
    /// within 1e-6 of a bound (and wheels hanging free with nothing to carry, whose
    /// residual is zero either way), and every row while a contact is starting.
    fn arm_jacobian_mismatch(&self, reaches: &[f64]) -> (f64, usize) {
        let frame = self;
        let scale = frame.law.stiffness * frame.arm_length;
        let reaches: Vec<f64> = reaches
            .iter()
            .map(|s| s.clamp(frame.low, frame.high))
            .collect();
        let (r, forces) = frame.residual(&reaches, scale, true);
        if forces.contact_starting() {
            return (0.0, 0);
        }
        let analytic = frame.residual_bands(&reaches, &forces, scale);
        let differenced = frame.differenced_bands(&reaches, &r, scale);
        let (mut worst, mut rows) = (0.0_f64, 0);
        for (i, &s) in reaches.iter().enumerate() {
            let clamped = s + (frame.bar_load(s) - forces.loads[i]) / scale;
            let near_kink =
                (clamped - frame.low).abs() < 1e-6 || (clamped - frame.high).abs() < 1e-6;
            if near_kink || (s >= frame.high && r[i].abs() <= 0.0) {
                continue;
            }
            let entries = [
                (analytic.lower[i], differenced.lower[i]),
                (analytic.diagonal[i], differenced.diagonal[i]),
                (analytic.upper[i], differenced.upper[i]),
            ];
            let row = entries
                .iter()
                .fold(f64::MIN_POSITIVE, |m, (a, d)| m.max(a.abs()).max(d.abs()));
            for (a, d) in entries {
                worst = worst.max((a - d).abs() / row);
            }
            rows += 1;
        }
        (worst, rows)
    }

    /// How far the run's reach rates ([`ReachRate`]: its total ground force and moment
    /// against each wheel's reach) at `reaches` are from forward differences of the
    /// totals: the largest difference relative to the largest rate of its kind (force or
    /// moment, normal or friction part), with the number of wheels compared; none while a
    /// contact is starting or a contact changes under a difference.
    fn reach_rate_mismatch(&self, reaches: &[f64]) -> (f64, usize) {
        let frame = self;
        let reaches: Vec<f64> = reaches
            .iter()
            .map(|s| s.clamp(frame.low, frame.high - 1e-6))
            .collect();
        let forces = frame.forces(&reaches, true);
        if forces.contact_starting() {
            return (0.0, 0);
        }
        // (normal force, normal moment, friction force, friction moment) summed.
        let totals = |forces: &RunForces| {
            let mut sum = [0.0; 6];
            for (part, touch, normal_force) in &forces.bearings {
                let b = frame.bearing(*part, touch, *normal_force);
                let (normal, friction) = (b.force(0.0), b.force(1.0) - b.force(0.0));
                let moment = |f: Vector2<f64>| b.point.x * f.y - b.point.y * f.x;
                sum[0] += normal.x;
                sum[1] += normal.y;
                sum[2] += moment(normal);
                sum[3] += friction.x;
                sum[4] += friction.y;
                sum[5] += moment(friction);
            }
            sum
        };
        let at = totals(&forces);
        let step = 1e-9;
        let mut differenced = Vec::new();
        for j in 0..reaches.len() {
            let mut moved = reaches.clone();
            moved[j] += step;
            let there = totals(&frame.forces(&moved, true));
            if forces.bearings.len() != frame.forces(&moved, true).bearings.len() {
                return (0.0, 0);
            }
            differenced.push(std::array::from_fn::<f64, 6, _>(|i| {
                (there[i] - at[i]) / step
            }));
        }
        let analytic: Vec<[f64; 6]> = forces
            .reach_rates
            .iter()
            .map(|r| {
                [
                    r.normal.x,
                    r.normal.y,
                    r.normal_moment,
                    r.friction.x,
                    r.friction.y,
                    r.friction_moment,
                ]
            })
            .collect();
        let mut worst = 0.0_f64;
        for kind in [[0, 1], [2, 2], [3, 4], [5, 5]] {
            let largest = analytic
                .iter()
                .chain(&differenced)
                .flat_map(|r| kind.map(|i| r[i].abs()))
                .fold(f64::MIN_POSITIVE, f64::max);
            for (a, d) in analytic.iter().zip(&differenced) {
                for i in kind {
                    worst = worst.max((a[i] - d[i]).abs() / largest);
                }
            }
        }
        (worst, reaches.len())
    }
}

/// The longest move of a reach (sin of an arm angle) a Newton step of the arms' balance
/// tries first: a wheel off the ground has only its bar's slope on its diagonal, and
/// Newton would send it far past the ground (about 1 mm of wheel travel on the paper
/// vehicle's arms).
const MAX_REACH_STEP: f64 = 0.003;

/// The longest rise of a loaded wheel a Newton step tries first (its reach falling), ten
/// times [`MAX_REACH_STEP`]: a wheel a 5 mm step of travel, or a restart from every arm
/// hanging, puts tens of millimetres into the ground rose at that cap too, and ran out of
/// the balance's 60 steps (most of the failed balances in the trench capabilities).
const MAX_RISE_STEP: f64 = 0.03;

/// The arms' balance is solved to this residual (reach units): a wheel's load to about
/// 3e-11 W on the paper vehicle, below the pose's tolerance.
const ARMS_TOLERANCE: f64 = 1e-13;

/// Converged when every scaled residual is below this (force / W, moment / (W l_p)).
const TRACK_TOLERANCE: f64 = 1e-10;

/// An equilibrium of the chain on the terrain.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TrackSolution {
    pub link_angle: f64,
    pub hitch_height: f64,
    /// The traction utilisation λ: every contact's tangential force is λ times the
    /// friction it offers, μ_i times its normal force (forward positive along the tangent).
    pub traction_utilisation: f64,
    /// Where the terrain's x = 0 lies in the vehicle frame (m): the placement of the pose.
    pub offset: f64,
    pub tracks: Vec<UnitTrack>,
    /// Vertical force (N), moment (N·m) and horizontal force (N) left.
    pub residuals: [f64; 3],
    pub iterations: usize,
    /// The Jacobian of the residuals in (ψ, Z_A, μ) last used: the next step's start.
    pub jacobian: Option<PoseJacobian>,
}

/// Where on the terrain a pose stands.
#[derive(Clone, Copy)]
pub(crate) struct Placement<'g> {
    /// The terrain, in its own x.
    pub terrain: &'g dyn Ground,
    /// How the frame is placed on it.
    pub at: PlacedAt,
}

/// How the vehicle frame is placed on the terrain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PlacedAt {
    /// The anchor, a point rigid on the first unit, at this terrain x (m): the frame
    /// moves with the pose, its offset a function of (ψ, Z_A), so every evaluation of the
    /// track model is placed exactly (no placement loop around the pose's Newton).
    Anchor(Anchor, f64),
    /// The terrain's x = 0 at this frame x (m), whatever the pose.
    Offset(f64),
}

impl<'g> Placement<'g> {
    /// Where the terrain's x = 0 lies in the frame of `pose` (frame x = terrain x + this).
    fn offset(&self, pose: &ChainPose<'_, '_>, radius: f64) -> f64 {
        match self.at {
            PlacedAt::Anchor(anchor, position) => anchor.pose_x(pose, radius) - position,
            PlacedAt::Offset(offset) => offset,
        }
    }

    /// ∂[`Self::offset`]/∂ψ (the anchor is rigid on the first unit; Z_A moves no x).
    fn offset_rate(&self, pose: &ChainPose<'_, '_>) -> f64 {
        match self.at {
            PlacedAt::Anchor(anchor, _) => anchor.pose_x_rate(pose),
            PlacedAt::Offset(_) => 0.0,
        }
    }

    /// The terrain seen from the frame.
    pub(crate) fn ground(&self, offset: f64) -> Shifted<'g> {
        Shifted {
            ground: self.terrain,
            offset,
        }
    }
}

/// One evaluation of the track model: the residuals, every unit's track, the placement.
struct TrackState {
    /// Vertical force (N), moment about the frame origin (N·m), horizontal force (N).
    residual: [f64; 3],
    tracks: Vec<UnitTrack>,
    /// The frame's offset along the terrain ([`Placement::offset`]), m.
    offset: f64,
}

/// The pose's balance summed: the ground's forces on both track sides and the weight.
struct Balance {
    force: Vector2<f64>,
    /// About the frame origin, N·m.
    moment: f64,
}

impl Balance {
    fn new(weight: f64) -> Self {
        Balance {
            force: Vector2::new(0.0, -weight),
            moment: 0.0,
        }
    }

    /// One bearing's force on both track sides at traction utilisation `traction`.
    fn bear(&mut self, bearing: &Bearing, traction: f64) {
        let f = 2.0 * bearing.force(traction);
        self.force += f;
        self.moment += bearing.point.x * f.y - bearing.point.y * f.x;
    }

    /// Vertical force, moment, horizontal force.
    fn residual(&self) -> [f64; 3] {
        [self.force.y, self.moment, self.force.x]
    }
}

/// The arms' reaches of the last evaluation: every evaluation balances the arms from the
/// last one's (a nearby pose's are the best start, and most evaluations are a Jacobian's
/// small steps). A first-order prediction along the pose's step was tried: it moved the
/// 400 mm wall at neutral onto another branch where the link's hitch comes down.
struct CarriedReaches {
    reaches: Vec<Vec<f64>>,
    /// The next evaluation's balanced reaches (a buffer, swapped in when it succeeds).
    solved: Vec<Vec<f64>>,
}

impl CarriedReaches {
    fn new(reaches: &[Vec<f64>]) -> Self {
        CarriedReaches {
            reaches: reaches.to_vec(),
            solved: Vec::new(),
        }
    }

    /// The evaluation into `solved` succeeded: its reaches are carried on.
    fn update(&mut self) {
        std::mem::swap(&mut self.reaches, &mut self.solved);
    }
}

/// ∂(vertical force, moment, horizontal force)/∂(ψ, Z_A, μ).
pub(crate) type PoseJacobian = [[f64; 3]; 3];

/// A pose Jacobian with the iterate and the residual it was last handed out at.
type JacobianAt = (PoseJacobian, [f64; 3], [f64; 3]);

/// Where the pose Newton's Jacobian comes from.
#[derive(Debug, Clone, Copy)]
enum PoseJacobianStart {
    /// A nearby pose's, then Broyden's update at every step, differenced afresh where
    /// it no longer cuts the residual fivefold a step.
    Carried(PoseJacobian),
    /// Forward differences at every iterate (from the iterate's own residual: three
    /// evaluations, where central differences took six; 2026-12-24).
    EveryIterate,
}

/// Why [`Assembly::solve_tracks`] found no equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum TrackSolveFailure {
    /// Newton did not converge; the best scaled residual.
    NoEquilibrium { norm: f64 },
}

impl Assembly<'_> {
    /// The residuals at x = (ψ, Z_A, μ) — total vertical force, moment about the frame
    /// origin, horizontal force — with every unit's arms balanced from `starts` into
    /// `reaches`, and the frame's offset: the pose's Newton's evaluation, which builds no
    /// tracks ([`Self::track_state`] does, at the reaches it found).
    fn track_residual(
        &self,
        rigid: &Rigid<'_>,
        placement: &Placement<'_>,
        x: &[f64; 3],
        starts: &[Vec<f64>],
        arms_tolerance: f64,
        reaches: &mut Vec<Vec<f64>>,
    ) -> Option<([f64; 3], f64)> {
        let pose = self.pose(&rigid.shape, x[0], x[1])?;
        let offset = placement.offset(&pose, self.envelope_radius);
        let ground = placement.ground(offset);
        let traction = x[2];
        let mut balance = Balance::new(self.weight);
        reaches.resize_with(self.unit_count(), Vec::new);
        RUN.with_borrow_mut(|forces| {
            for (unit, reaches) in reaches.iter_mut().enumerate() {
                let start = starts.get(unit).map_or(&[][..], Vec::as_slice);
                let frame = self.unit_frame(&pose, &ground, unit).ok()?;
                frame
                    .solve_into(start, arms_tolerance, reaches, forces, None)
                    .ok()?;
                for (part, touch, normal_force) in &forces.bearings {
                    balance.bear(&frame.bearing(*part, touch, *normal_force), traction);
                }
                self.bear_weight(&mut balance, &pose, unit);
            }
            Some(())
        })?;
        Some((balance.residual(), offset))
    }

    /// The unit's weight in `balance`: its moment about the frame origin (its force is
    /// in [`Balance::new`]).
    fn bear_weight(&self, balance: &mut Balance, pose: &ChainPose<'_, '_>, unit: usize) {
        let (com, _) = self.centre_of_mass(pose, unit);
        balance.moment -= self.vehicle.units()[unit].mass * self.vehicle.gravity() * com.x;
    }

    /// Every unit's track at x = (ψ, Z_A, μ) with its arms at balanced `reaches` (from
    /// [`Self::track_residual`], which this one's residuals repeat), and the residuals;
    /// the units `known` lists have their run and frame already made there.
    fn track_state(
        &self,
        rigid: &Rigid<'_>,
        placement: &Placement<'_>,
        x: &[f64; 3],
        reaches: &[Vec<f64>],
        known: &[(&RunForces, &UnitFrame)],
    ) -> Option<TrackState> {
        let pose = self.pose(&rigid.shape, x[0], x[1])?;
        let offset = placement.offset(&pose, self.envelope_radius);
        let ground = placement.ground(offset);
        let traction = x[2];
        let mut forces = RunForces::default();
        let tracks = (0..self.unit_count())
            .map(|unit| {
                let reaches = reaches.get(unit)?;
                if let Some((run, frame)) = known.get(unit) {
                    (reaches.len() == frame.wheel_count()).then_some(())?;
                    return Some(frame.track(reaches.clone(), run, traction));
                }
                let frame = self.unit_frame(&pose, &ground, unit).ok()?;
                (reaches.len() == frame.wheel_count()).then_some(())?;
                frame.forces_into(reaches, true, &mut forces);
                Some(frame.track(reaches.clone(), &forces, traction))
            })
            .collect::<Option<Vec<_>>>()?;
        let residual = self.residual_of(&pose, &tracks, traction);
        Some(TrackState {
            residual,
            tracks,
            offset,
        })
    }

    /// The residuals of `tracks` in `pose` at traction utilisation `traction`.
    fn residual_of(
        &self,
        pose: &ChainPose<'_, '_>,
        tracks: &[UnitTrack],
        traction: f64,
    ) -> [f64; 3] {
        let mut balance = Balance::new(self.weight);
        for (unit, track) in tracks.iter().enumerate() {
            for bearing in &track.bearings {
                balance.bear(bearing, traction);
            }
            self.bear_weight(&mut balance, pose, unit);
        }
        balance.residual()
    }

    /// The equilibrium on the terrain from a start (ψ, Z_A, μ) and the arms' reaches
    /// (per unit; empty: hanging free): pose and arms in one Newton first
    /// (`track/coupled.rs`); where that gives up, the nested solve: damped Newton on
    /// (ψ, Z_A, μ), each evaluation placed on the terrain and balancing every arm. Its
    /// Jacobian is first a nearby
    /// pose's (`jacobian`), carried from iterate to iterate by Broyden's update (one
    /// evaluation a step) and differenced afresh where it stops contracting; where that
    /// fails, or without one, forward differences at every iterate — unless `thorough`
    /// is false (a predicted start: one quick try, or none).
    pub(crate) fn solve_tracks(
        &self,
        rigid: &Rigid<'_>,
        placement: &Placement<'_>,
        start: (f64, f64, f64),
        reaches: &[Vec<f64>],
        jacobian: Option<&PoseJacobian>,
        thorough: bool,
    ) -> Result<TrackSolution, TrackSolveFailure> {
        // Pose and arms solved together first (an evaluation is one run of each unit's
        // forces); the nested solve, balancing every arm at each pose it tries, where that
        // Newton fails.
        if let Some(mut solution) = self.solve_coupled(rigid, placement, start, reaches) {
            solution.jacobian = solution.jacobian.or(jacobian.copied());
            return Ok(solution);
        }
        if let Some(jacobian) = jacobian {
            let quick = self.solve_tracks_with(
                rigid,
                placement,
                start,
                reaches,
                PoseJacobianStart::Carried(*jacobian),
            );
            if quick.is_ok() || !thorough {
                return quick;
            }
        } else if !thorough {
            return Err(TrackSolveFailure::NoEquilibrium {
                norm: f64::INFINITY,
            });
        }
        self.solve_tracks_with(
            rigid,
            placement,
            start,
            reaches,
            PoseJacobianStart::EveryIterate,
        )
    }

    fn solve_tracks_with(
        &self,
        rigid: &Rigid<'_>,
        placement: &Placement<'_>,
        start: (f64, f64, f64),
        reaches: &[Vec<f64>],
        mode: PoseJacobianStart,
    ) -> Result<TrackSolution, TrackSolveFailure> {
        let span = self.vehicle.units()[0].pivot_span;
        let mut options = NewtonOptions::new(3, [self.weight, self.weight * span, self.weight]);
        options.tolerance = TRACK_TOLERANCE;
        options.acceptable = 1e-9;
        // Thirty steps of up to ~3° or 20 mm each (below) walk to another branch, which the
        // crossing's settling and fresh starts look for: over the obstacle capabilities
        // the few recoveries past 30 steps (2 of 206 on the trench) changed no answer,
        // while the failures that ran to 60 were ~40 % of the nested solve's evaluations.
        options.max_iterations = 30;
        // A step of more than ~3° or 20 mm leaves the neighbourhood the start stands in.
        options.max_step = [0.05, 0.02, 0.5];
        match mode {
            PoseJacobianStart::Carried(_) => {
                options.max_backtracks = 4;
            }
            PoseJacobianStart::EveryIterate => {}
        }
        let steps = [1e-8, 1e-8, 1e-7];
        // The Jacobian with the iterate and residual it was last handed out at.
        let last: std::cell::Cell<Option<JacobianAt>> = std::cell::Cell::new(match mode {
            PoseJacobianStart::Carried(jacobian) => Some((jacobian, [f64::NAN; 3], [0.0; 3])),
            _ => None,
        });
        // Every evaluation balances the arms from the last one's ([`CarriedReaches`]);
        // the tracks are built once, at the point Newton stops (usually the last one
        // evaluated).
        let carried = std::cell::RefCell::new(CarriedReaches::new(reaches));
        // Where the last evaluation was: the carried reaches are its.
        let latest: std::cell::Cell<Option<[f64; 3]>> = std::cell::Cell::new(None);
        let evaluate = |x: &[f64; 3]| {
            let mut carried = carried.borrow_mut();
            let CarriedReaches { reaches, solved } = &mut *carried;
            let (residual, _) =
                self.track_residual(rigid, placement, x, reaches, ARMS_TOLERANCE, solved)?;
            carried.update();
            latest.set(Some(*x));
            Some(residual)
        };
        let broyden = |jacobian: &mut PoseJacobian,
                       from: &[f64; 3],
                       was: &[f64; 3],
                       x: &[f64; 3],
                       r: &[f64; 3]| {
            if from.iter().all(|v| v.is_finite()) {
                let step: [f64; 3] = std::array::from_fn(|i| x[i] - from[i]);
                let change: [f64; 3] = std::array::from_fn(|i| r[i] - was[i]);
                broyden_update(jacobian, 3, &step, &change, &[1.0; 3]);
            }
        };
        let outcome = damped_newton(
            [start.0, start.1, start.2],
            &options,
            |x| {
                evaluate(x).map(|residual| Evaluation {
                    residual,
                    extra: (),
                })
            },
            |x, current| {
                let jacobian = match (mode, last.get()) {
                    (PoseJacobianStart::EveryIterate, _) | (_, None) => {
                        forward_difference_jacobian(x, &current.residual, 3, &steps, evaluate)?
                    }
                    (_, Some((mut jacobian, from, was))) => {
                        // A Jacobian that no longer cuts the residual fivefold a step is
                        // differenced afresh.
                        let slow = from.iter().all(|v| v.is_finite())
                            && options.norm(&current.residual) > 0.2 * options.norm(&was);
                        if slow {
                            forward_difference_jacobian(x, &current.residual, 3, &steps, evaluate)?
                        } else {
                            broyden(&mut jacobian, &from, &was, x, &current.residual);
                            jacobian
                        }
                    }
                };
                last.set(Some((jacobian, *x, current.residual)));
                Some(jacobian)
            },
            |_, _, _| false,
        )
        .map_err(|_| TrackSolveFailure::NoEquilibrium {
            norm: f64::INFINITY,
        })?;
        if !outcome.accepted() {
            return Err(TrackSolveFailure::NoEquilibrium { norm: outcome.norm });
        }
        let x = outcome.x;
        let mut carried = carried.into_inner();
        let state = match latest.get() {
            // The same point bit for bit: its evaluation's reaches stand.
            Some(at) if at.iter().zip(&x).all(|(a, b)| a.to_bits() == b.to_bits()) => {
                self.track_state(rigid, placement, &x, &carried.reaches, &[])
            }
            _ => {
                let CarriedReaches { reaches, solved } = &mut carried;
                self.track_residual(rigid, placement, &x, reaches, ARMS_TOLERANCE, solved)
                    .and_then(|_| self.track_state(rigid, placement, &x, solved, &[]))
            }
        };
        let TrackState {
            residual: residuals,
            tracks,
            offset,
        } = state.ok_or(TrackSolveFailure::NoEquilibrium { norm: outcome.norm })?;
        // The Jacobian handed on has seen the last step too.
        let jacobian = last.get().map(|(mut jacobian, from, was)| {
            broyden(&mut jacobian, &from, &was, &x, &residuals);
            jacobian
        });
        Ok(TrackSolution {
            link_angle: x[0],
            hitch_height: x[1],
            traction_utilisation: x[2],
            offset,
            tracks,
            residuals,
            iterations: outcome.iterations,
            jacobian,
        })
    }

    /// At link angle ψ and hitch height Z: the arms balanced (from `reaches`, updated),
    /// the traction ratio that balances the horizontal forces, and the vertical force and
    /// moment left over (N, N·m). `None` outside the model or with nothing bearing.
    fn balance_at(
        &self,
        rigid: &Rigid<'_>,
        placement: &Placement<'_>,
        link_angle: f64,
        hitch_height: f64,
        reaches: &mut Vec<Vec<f64>>,
    ) -> Option<(f64, f64, f64)> {
        let pose = self.pose(&rigid.shape, link_angle, hitch_height)?;
        let ground = placement.ground(placement.offset(&pose, self.envelope_radius));
        let mut tracks = Vec::with_capacity(self.unit_count());
        for unit in 0..self.unit_count() {
            let start = reaches.get(unit).map_or(&[][..], Vec::as_slice);
            tracks.push(self.unit_track(&pose, &ground, unit, start, 0.0).ok()?);
        }
        // F_x = A + λ B with A = Σ N n_x, B = Σ μ_i N n_z.
        let (mut a, mut b) = (0.0, 0.0);
        for bearing in tracks.iter().flat_map(|t| &t.bearings) {
            a += 2.0 * bearing.normal_force * bearing.normal.x;
            b += 2.0 * bearing.friction * bearing.normal_force * bearing.normal.y;
        }
        let traction = if b > 0.0 { -a / b } else { 0.0 };
        let residual = self.residual_of(&pose, &tracks, traction);
        *reaches = tracks.into_iter().map(|t| t.reaches).collect();
        Some((traction, residual[0], residual[1]))
    }

    /// The hitch height at which the vertical forces balance at link angle ψ (raising the
    /// chain unloads every contact): a bracket stepped out from `near`, then secant steps
    /// safeguarded by it.
    fn height_for(
        &self,
        rigid: &Rigid<'_>,
        placement: &Placement<'_>,
        link_angle: f64,
        near: f64,
        reaches: &mut Vec<Vec<f64>>,
    ) -> Option<(f64, f64, f64)> {
        let force_at = |z: f64, reaches: &mut Vec<Vec<f64>>| {
            self.balance_at(rigid, placement, link_angle, z, reaches)
        };
        let (mut low, mut high) = (near, near);
        let mut f = force_at(near, reaches)?.1;
        let (mut f_low, mut f_high) = (f, f);
        let mut step = 1e-3;
        let too_low = f > 0.0;
        // Step until the vertical residual changes sign: positive is too low.
        while f > 0.0 {
            (low, f_low) = (high, f);
            high += step;
            step *= 2.0;
            f = force_at(high, reaches)?.1;
            f_high = f;
            if step > 2.0 {
                return None;
            }
        }
        if !too_low {
            while f <= 0.0 {
                (high, f_high) = (low, f);
                low -= step;
                step *= 2.0;
                f = force_at(low, reaches)?.1;
                f_low = f;
                if step > 2.0 {
                    return None;
                }
            }
        }
        // The vertical residual is positive at `low`, not at `high`: secant steps inside
        // the bracket (halving it where a step would leave it), to a residual of 1e-8 W or
        // a bracket 1e-10 m wide.
        let secant = |a: (f64, f64), b: (f64, f64)| (b.1 - a.1) / (b.0 - a.0);
        let last = std::cell::Cell::new((high, f_high));
        let options = SafeguardedOptions {
            value_tolerance: 1e-8 * self.weight,
            width: 1e-10,
            max_iterations: 80,
        };
        let start = Sample {
            x: high,
            value: f_high,
            slope: secant((low, f_low), (high, f_high)),
        };
        let root = safeguarded_newton_1d(low, high, start, &options, |z| {
            let value = force_at(z, reaches).map(|(_, force, _)| force).ok_or(())?;
            let slope = secant(last.get(), (z, value));
            last.set((z, value));
            Ok::<_, ()>((value, slope))
        })
        .ok()?;
        let z = root.last.x;
        let (traction, _, moment) = force_at(z, reaches)?;
        Some((z, traction, moment))
    }

    /// The equilibrium a chain settles into from (ψ, Z_A) when the one it stood in has
    /// gone: the link angles out to ±30° either side (nearest first) with the vertical
    /// and horizontal forces balanced, until the moment changes sign the stable way
    /// (turning further would turn it back); Newton from there, else bisection on the
    /// moment. Where neither solves that nearest sign change, there is no settling.
    pub(crate) fn settle_tracks(
        &self,
        rigid: &Rigid<'_>,
        placement: &Placement<'_>,
        start: (f64, f64, f64),
        reaches: &[Vec<f64>],
    ) -> Result<TrackSolution, TrackSolveFailure> {
        let failure = TrackSolveFailure::NoEquilibrium {
            norm: f64::INFINITY,
        };
        let step = 0.5_f64.to_radians();
        // The moment at the start itself too: a stable equilibrium within half a degree
        // of it (the moment falling through zero between ψ − step and ψ + step) is the
        // nearest, and without it neither side would see that sign change.
        let mut carried = reaches.to_vec();
        let here = self.height_for(rigid, placement, start.0, start.1, &mut carried);
        let side = || match here {
            Some((z, _, moment)) => ScanSide {
                link_angle: start.0,
                hitch_height: z,
                reaches: carried.clone(),
                moment: Some(moment),
                alive: true,
            },
            None => ScanSide {
                link_angle: start.0,
                hitch_height: start.1,
                reaches: reaches.to_vec(),
                moment: None,
                alive: true,
            },
        };
        let mut sides = [side(), side()];
        for k in 1..=60 {
            for (side, sign) in [(0usize, 1.0), (1, -1.0)] {
                if !sides[side].alive {
                    continue;
                }
                #[cfg(test)]
                SETTLE_TURNS.set(SETTLE_TURNS.get() + 1);
                let previous = sides[side].moment;
                let psi = start.0 + sign * step * k as f64;
                let mut carried = std::mem::take(&mut sides[side].reaches);
                let found = self.height_for(
                    rigid,
                    placement,
                    psi,
                    sides[side].hitch_height,
                    &mut carried,
                );
                let Some((z, traction, moment)) = found else {
                    sides[side].alive = false;
                    continue;
                };
                // Stable: the moment falls through zero as ψ grows (nose-up turns it back
                // down), i.e. it changes from + to − going up, from − to + going down.
                let crossed = previous.is_some_and(|m: f64| {
                    if sign > 0.0 {
                        m > 0.0 && moment <= 0.0
                    } else {
                        m < 0.0 && moment >= 0.0
                    }
                });
                if crossed {
                    if let Ok(solution) = self.solve_tracks(
                        rigid,
                        placement,
                        (psi - sign * 0.5 * step, z, traction),
                        &carried,
                        None,
                        true,
                    ) {
                        return Ok(solution);
                    }
                    // Newton cannot polish it (the contacts change inside the bracket):
                    // bisection on the moment, the forces balanced at every link angle.
                    let mut reaches = carried.clone();
                    let mut near_z = 0.5 * (sides[side].hitch_height + z);
                    let bracket = bisect_sign_change(
                        sides[side].link_angle,
                        psi,
                        previous.unwrap_or(1.0),
                        Stop::Width(1e-12),
                        true,
                        |mid| {
                            let (z_mid, _, moment) = self
                                .height_for(rigid, placement, mid, near_z, &mut reaches)
                                .ok_or(())?;
                            near_z = z_mid;
                            Ok::<f64, ()>(moment)
                        },
                    );
                    let mid =
                        bracket.map_or(0.5 * (sides[side].link_angle + psi), |b| b.midpoint());
                    if let Some((z_mid, traction, _)) =
                        self.height_for(rigid, placement, mid, near_z, &mut reaches)
                        && let x = [mid, z_mid, traction]
                        && let mut solved = Vec::new()
                        && self
                            .track_residual(
                                rigid,
                                placement,
                                &x,
                                &reaches,
                                ARMS_TOLERANCE,
                                &mut solved,
                            )
                            .is_some()
                        && let Some(TrackState {
                            residual: residuals,
                            tracks,
                            offset,
                        }) = self.track_state(rigid, placement, &x, &solved, &[])
                    {
                        let span = self.vehicle.units()[0].pivot_span;
                        let norm = (residuals[0].abs() / self.weight)
                            .max(residuals[1].abs() / (self.weight * span))
                            .max(residuals[2].abs() / self.weight);
                        if norm <= 1e-6 {
                            return Ok(TrackSolution {
                                link_angle: mid,
                                hitch_height: z_mid,
                                traction_utilisation: traction,
                                offset,
                                tracks,
                                residuals,
                                iterations: 0,
                                jacobian: None,
                            });
                        }
                    }
                    // The nearest stable attitude has no equilibrium to solve (the moment
                    // jumps through zero where a contact appears or leaves): the chain
                    // turned that way comes to rest there, not at one further out, and
                    // turned the other way it would be further than this one. No settling:
                    // over the obstacle capabilities of five vehicles, the scan that went on
                    // (70 of 328 failed settles) never found another (docs/model.md,
                    // "Settling").
                    return Err(failure);
                }
                sides[side] = ScanSide {
                    link_angle: psi,
                    hitch_height: z,
                    reaches: carried,
                    moment: Some(moment),
                    alive: true,
                };
            }
        }
        Err(failure)
    }
}

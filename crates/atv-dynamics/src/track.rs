//! Each unit's track on a terrain profile: which of its parts bear on the ground in a
//! pose, and with what force (docs/model.md, "Contact on a profile").
//!
//! A unit's lower run is its sprocket envelope (front), its road-wheel envelopes and its
//! idler envelope (rear), all of radius R = r + h_t, joined by straight spans tangent to
//! each pair in turn. In a pose (ψ, Z_A fixed):
//!
//! - a road wheel rests where its envelope meets the ground on its arm (the arm law of
//!   [`Assembly`]), hangs free, or sits on its bump stop;
//! - a terrain vertex above a span presses on it with a force N that the lever rule along
//!   the span shares between its two ends: N(1 − t) to the front one and N t to the rear
//!   one, t the vertex's fraction of the way between the span's tangent points. A road
//!   wheel's share loads its arm and lifts it off the ground once it exceeds what the bar
//!   carried there; N is the smallest force that keeps the vertex on the span (the span
//!   rises with N, so it is unique), found by the one safeguarded 1-D Newton;
//! - the sprocket, the idler, a wheel on its stop and a span whose ends are all rigid are
//!   rigid on the body: their contacts are unknowns of the pose ([`RigidSite`]), each
//!   with a reaction and the condition that it touches.
//!
//! Every ground force is vertical (the vehicle at rest under its weights alone: no
//! contact pushes another along the ground), applied at its contact point. Its components
//! along the contact's normal and tangent are what the ground must supply: a contact whose
//! normal leans by φ needs a friction coefficient tan φ.

use atv_kinematics::geometry::Point;
use atv_kinematics::{ChainPose, PitchedBar};
use atv_numeric::{SafeguardedOptions, Sample, safeguarded_newton_1d};
use nalgebra::Vector2;

use crate::assembly::{ArmMode, Assembly, WheelEval, WheelId};

/// Where a vertex must stand above a span, or a circle cut into the ground, before it
/// counts as a contact: round-off only, m.
pub(crate) const CONTACT_TOLERANCE: f64 = 1e-9;
/// A vertex this close to an envelope (m) is on it: it bears on the envelope where the
/// belt wraps it (the span leaves the envelope within this of the vertex).
const ON_ENVELOPE: f64 = 1e-4;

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
    /// A straight span of a unit's lower run: 0 from the sprocket to wheel 0, k from
    /// wheel k − 1 to wheel k, n (the wheel count) from the last wheel to the idler.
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

/// A contact rigid on a unit's body: an unknown of the pose with a reaction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RigidSite {
    /// A road wheel on its bump stop, on the ground.
    Stop(usize),
    /// The sprocket envelope.
    Sprocket,
    /// The idler envelope.
    Idler,
    /// A span (index as in [`ContactPart::Span`]) pressed by a terrain corner: its force
    /// is an unknown of the pose, its condition that the vertex lies on the span.
    Span(usize),
}

/// A rigid contact of one unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct RigidId {
    pub unit: usize,
    pub site: RigidSite,
}

/// One ground force on a unit's track side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bearing {
    pub part: ContactPart,
    /// The contact point, m.
    pub point: Point,
    /// Unit normal out of the ground.
    pub normal: Vector2<f64>,
    /// The (vertical) force, N, ≥ 0, per track side.
    pub force: f64,
    /// Whether the contact is on a terrain vertex or a vertical face (an obstacle's edge)
    /// rather than inside a straight stretch of ground.
    pub on_edge: bool,
}

/// How a road wheel ends up in a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum TrackWheelState {
    /// Hanging at θ0 + η, unloaded.
    Free,
    /// Resting on the ground, carried by its bar (part of the load may come from spans).
    Resting,
    /// Lifted off the ground by the spans beside it: its bar carries their shares.
    Lifted,
    /// On its bump stop on the ground, with the stop's reaction.
    OnStop { reaction: f64 },
}

/// One road wheel on the track in a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TrackWheel {
    pub state: TrackWheelState,
    pub arm_angle: f64,
    pub pivot: Point,
    pub centre: Point,
    /// The force of the ground on its envelope, N per side (0 unless resting or on stop).
    pub ground_load: f64,
}

/// A unit's track in a pose.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct UnitTrack {
    pub wheels: Vec<TrackWheel>,
    /// Every ground force, wheels included.
    pub bearings: Vec<Bearing>,
    /// Rigid sites not in the active set that cut into the ground, with how far (m).
    pub penetrations: Vec<(RigidSite, f64)>,
    /// Gaps (m) of the active rigid sites, in the order asked: 0 at a solution.
    pub gaps: Vec<f64>,
}

/// Why a pose has no track evaluation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum TrackFailure {
    /// The pose is outside the suspension model (an arm past the vertical).
    OutOfModel,
}

/// The lower side's tangent points of the span joining circles of radius `radius` at
/// `front` and `rear`, and the unit normal pointing down from it.
fn span_line(front: Point, rear: Point, radius: f64) -> Option<(Point, Point, Vector2<f64>)> {
    let along = rear - front;
    let length = along.norm();
    if length.is_nan() || length <= 0.0 {
        return None;
    }
    let mut down = Vector2::new(-along.y, along.x) / length;
    if down.y > 0.0 {
        down = -down;
    }
    Some((front + down * radius, rear + down * radius, down))
}

/// The vertex pressing hardest on a span, with its fraction t along the span from the
/// front tangent point and its depth above the span (m, > 0 presses).
fn deepest_vertex(
    asm: &Assembly<'_>,
    front: Point,
    rear: Point,
) -> Option<(Point, f64, f64, Vector2<f64>)> {
    let (p, q, down) = span_line(front, rear, asm.envelope_radius)?;
    let (low, high) = (p.x.min(q.x), p.x.max(q.x));
    let mut best: Option<(Point, f64, f64, Vector2<f64>)> = None;
    let radius = asm.envelope_radius;
    for x in asm.ground.vertices_between(low, high) {
        let vertex = Point::new(x, asm.ground.height_at(x));
        // A vertex on (or in) an end's envelope bears on that envelope, where the belt
        // wraps the wheel: the end's own contact, not the span's.
        if (vertex - front).norm() <= radius + ON_ENVELOPE
            || (vertex - rear).norm() <= radius + ON_ENVELOPE
        {
            continue;
        }
        let depth = -(vertex - p).dot(&down);
        let t = ((vertex - p).dot(&(q - p)) / (q - p).norm_squared()).clamp(0.0, 1.0);
        if best.is_none_or(|(_, _, d, _)| depth > d) {
            best = Some((vertex, t, depth, down));
        }
    }
    best
}

/// The gap of `vertex` below the span joining `front` and `rear` (m, > 0 clear).
fn vertex_gap(front: Point, rear: Point, radius: f64, vertex: Point) -> f64 {
    match span_line(front, rear, radius) {
        Some((p, _, down)) => (vertex - p).dot(&down),
        None => f64::INFINITY,
    }
}

/// A road wheel before any span share: where its own ground puts it.
#[derive(Debug, Clone, Copy)]
struct Grounded {
    eval: WheelEval,
    /// Bar load where it rests on the ground (0 when it hangs free), N.
    load: f64,
    /// Rigid: on its stop (in the active set, or pushed past it).
    rigid: bool,
    reaction: f64,
}

/// The reach (sin of the arm angle) at which the bar carries `load`, between the stop's
/// reach and `upper` (where it carries less): the inverse of the arm law.
fn reach_for_load(pitched: &PitchedBar, upper: f64, load: f64) -> f64 {
    let stop = pitched.stop_reach();
    let at = |reach: f64| {
        let arm = pitched.arm(reach);
        (arm.load - load, arm.dload.1)
    };
    let (value, slope) = at(upper);
    if value >= 0.0 {
        return upper;
    }
    let root = safeguarded_newton_1d(
        stop,
        upper,
        Sample {
            x: upper,
            value,
            slope,
        },
        &SafeguardedOptions {
            value_tolerance: 1e-12 * load.max(1.0),
            width: 1e-15,
            max_iterations: 80,
        },
        |reach| Ok::<_, ()>(at(reach)),
    );
    root.map_or(stop, |root| root.last.x)
}

impl Assembly<'_> {
    /// The track of `unit` in `pose`, with `rigid` the unit's active rigid sites and
    /// their reactions (N per side).
    pub(crate) fn unit_track(
        &self,
        pose: &ChainPose<'_, '_>,
        unit: usize,
        rigid: &[(RigidSite, f64)],
        references: Option<&[f64]>,
        traction: f64,
    ) -> Result<UnitTrack, TrackFailure> {
        let radius = self.envelope_radius;
        let bar = &self.bars[unit];
        let pitched = bar
            .pitched(pose.unit_pitch(unit))
            .ok_or(TrackFailure::OutOfModel)?;
        let body = pose.body(unit);
        let (sprocket, idler) = (body.sprocket(), body.idler());
        let reaction_of = |site: RigidSite| {
            rigid
                .iter()
                .find(|(s, _)| *s == site)
                .map(|(_, reaction)| *reaction)
        };
        let mut penetrations = Vec::new();

        // 1. Each wheel on its own ground.
        let (first_pivot, step) = pose.pivot_line(unit);
        let count = self.wheel_count(unit);
        let mut grounded = Vec::with_capacity(count);
        for wheel in 0..count {
            let pivot = first_pivot + wheel as f64 * step;
            let reaction = reaction_of(RigidSite::Stop(wheel));
            let eval = self.wheel_at_near(
                pose,
                &pitched,
                bar.arm_length,
                pivot,
                reaction.is_some(),
                references.and_then(|r| r.get(wheel).copied()),
            );
            let (load, rigid) = match eval.mode {
                ArmMode::PastVertical => return Err(TrackFailure::OutOfModel),
                ArmMode::Free => (0.0, false),
                ArmMode::Loaded => (eval.spring_load, false),
                ArmMode::OnStop => (eval.spring_load, true),
                ArmMode::Penetrating => {
                    penetrations.push((RigidSite::Stop(wheel), eval.penetration * bar.arm_length));
                    (eval.spring_load, true)
                }
            };
            let load = self
                .vertical_load(&eval, bar.arm_length, load, traction)
                .ok_or(TrackFailure::OutOfModel)?;
            grounded.push(Grounded {
                eval,
                load,
                rigid,
                reaction: reaction.unwrap_or(0.0),
            });
        }

        // 2. Spans: each span in the active set carries its force (an unknown of the pose)
        //    at the vertex pressing hardest on it at zero force, shared between its ends
        //    by the lever rule; a sprung end whose share exceeds what its bar carried on
        //    the ground is lifted by it.
        let centre_of = |shares: &[f64], wheel: usize| -> (Point, f64) {
            let g = &grounded[wheel];
            let share = shares[wheel];
            if g.rigid || share <= g.load {
                return (g.eval.centre, g.eval.arm_angle);
            }
            let upper = (g.eval.pivot.y - g.eval.centre.y) / bar.arm_length;
            let reach = reach_for_load(&pitched, upper, share);
            let arm = pitched.arm(reach);
            let centre = Point::new(
                g.eval.pivot.x - bar.arm_length * arm.cos,
                g.eval.pivot.y - bar.arm_length * arm.sin,
            );
            (centre, arm.angle)
        };
        // Envelope e: 0 the sprocket, 1..=count the wheels, count + 1 the idler.
        let envelope = |shares: &[f64], e: usize| -> Point {
            if e == 0 {
                sprocket
            } else if e == count + 1 {
                idler
            } else {
                centre_of(shares, e - 1).0
            }
        };
        let no_shares = vec![0.0; count];
        let mut shares = vec![0.0; count];
        // (span, vertex, force)
        let mut pressed: Vec<(usize, Option<Point>, f64)> = Vec::new();
        for &(site, reaction) in rigid {
            let RigidSite::Span(span) = site else {
                continue;
            };
            let (front, rear) = (envelope(&no_shares, span), envelope(&no_shares, span + 1));
            let vertex = deepest_vertex(self, front, rear);
            if let Some((_, t, _, _)) = vertex {
                if let Some(w) = span.checked_sub(1) {
                    shares[w] += reaction * (1.0 - t);
                }
                if span < count {
                    shares[span] += reaction * t;
                }
            }
            pressed.push((span, vertex.map(|v| v.0), reaction));
        }
        // Spans not in the set that a vertex presses, with the shares of those that are.
        for span in 0..=count {
            if reaction_of(RigidSite::Span(span)).is_some() {
                continue;
            }
            let (front, rear) = (envelope(&shares, span), envelope(&shares, span + 1));
            if let Some((_, _, depth, _)) = deepest_vertex(self, front, rear)
                && depth > CONTACT_TOLERANCE
            {
                penetrations.push((RigidSite::Span(span), depth));
            }
        }

        // 3. The wheels with their shares, and every bearing.
        let mut bearings = Vec::new();
        let mut wheels = Vec::with_capacity(count);
        for (wheel, g) in grounded.iter().enumerate() {
            let share = shares[wheel];
            let part = ContactPart::Wheel(WheelId { unit, wheel });
            let (centre, arm_angle) = centre_of(&shares, wheel);
            let (state, ground_load) = if g.rigid {
                let total = g.load + g.reaction;
                let state = if reaction_of(RigidSite::Stop(wheel)).is_some() {
                    TrackWheelState::OnStop {
                        reaction: g.reaction,
                    }
                } else {
                    TrackWheelState::Resting
                };
                (state, (total - share).max(0.0))
            } else if g.load > 0.0 && share <= g.load {
                (TrackWheelState::Resting, g.load - share)
            } else if share > 0.0 {
                (TrackWheelState::Lifted, 0.0)
            } else {
                (TrackWheelState::Free, 0.0)
            };
            if ground_load > 0.0 {
                let near = self.ground.nearest(centre);
                bearings.push(Bearing {
                    part,
                    point: near.point,
                    normal: near.normal,
                    force: ground_load,
                    on_edge: self.on_edge(near.point),
                });
            }
            wheels.push(TrackWheel {
                state,
                arm_angle,
                pivot: g.eval.pivot,
                centre,
                ground_load,
            });
        }
        for &(span, vertex, force) in &pressed {
            let Some(vertex) = vertex else {
                continue;
            };
            let (front, rear) = (envelope(&shares, span), envelope(&shares, span + 1));
            let normal = span_line(front, rear, radius).map_or(Vector2::new(0.0, 1.0), |l| -l.2);
            bearings.push(Bearing {
                part: ContactPart::Span {
                    unit,
                    span,
                    wheels: count,
                },
                point: vertex,
                normal,
                force,
                on_edge: true,
            });
        }

        // 4. The sprocket and idler envelopes: rigid contacts.
        let mut gaps = Vec::new();
        for &(site, reaction) in rigid {
            let gap = match site {
                RigidSite::Stop(wheel) => {
                    let centre = wheels[wheel].centre;
                    centre.y - self.centre_height_at(centre.x)
                }
                RigidSite::Span(span) => {
                    let vertex = pressed.iter().find(|p| p.0 == span).and_then(|p| p.1);
                    match vertex {
                        Some(vertex) => vertex_gap(
                            envelope(&shares, span),
                            envelope(&shares, span + 1),
                            radius,
                            vertex,
                        ),
                        None => radius,
                    }
                }
                RigidSite::Sprocket | RigidSite::Idler => {
                    let (centre, part) = if site == RigidSite::Sprocket {
                        (sprocket, ContactPart::Sprocket { unit })
                    } else {
                        (idler, ContactPart::Idler { unit })
                    };
                    let near = self.ground.nearest(centre);
                    bearings.push(Bearing {
                        part,
                        point: near.point,
                        normal: near.normal,
                        force: reaction,
                        on_edge: self.on_edge(near.point),
                    });
                    centre.y - self.centre_height_at(centre.x)
                }
            };
            gaps.push(gap);
        }
        for (site, centre) in [(RigidSite::Sprocket, sprocket), (RigidSite::Idler, idler)] {
            if reaction_of(site).is_some() {
                continue;
            }
            // Over level ground the flat-ground model's rule holds: only the centre must
            // stay above it (pitched hard down an envelope may dip in, carrying nothing).
            let over_level = self
                .ground
                .level_centre_height(centre.x - radius, centre.x + radius, radius)
                .is_some();
            if over_level {
                continue;
            }
            let depth = self.centre_height_at(centre.x) - centre.y;
            if depth > CONTACT_TOLERANCE {
                penetrations.push((site, depth));
            }
        }
        Ok(UnitTrack {
            wheels,
            bearings,
            penetrations,
            gaps,
        })
    }

    /// The vertical component of a road wheel's ground force when its bar carries `load`
    /// by the level-ground law (q = torque / (r_b cos θ)) and the ground touches it along
    /// a normal that leans: the arm carries the normal force N through the wheel centre
    /// (the tangential part μN goes round the belt to the sprocket), so the bar's torque
    /// is N times the lever of the normal about the pivot, and the vertical component is
    /// N (n_z − μ n_x), never below zero. On level ground it is `load` exactly. `None`
    /// where the normal's lever about the pivot is not positive.
    fn vertical_load(
        &self,
        eval: &WheelEval,
        arm_length: f64,
        load: f64,
        traction: f64,
    ) -> Option<f64> {
        if load <= 0.0 {
            return Some(load);
        }
        let n = self.ground.nearest(eval.centre).normal;
        if n.x.abs() <= 1e-12 {
            return Some(load);
        }
        let torque = load * arm_length * eval.arm_angle.cos();
        let lever = (eval.pivot.x - eval.centre.x) * n.y - (eval.pivot.y - eval.centre.y) * n.x;
        if lever <= 1e-9 {
            return None;
        }
        // Rolling off a corner the normal leans until its force has no vertical component
        // left (n_z = μ n_x): from there on the corner holds nothing and the wheel drops,
        // its load falling to zero continuously.
        Some((torque / lever * (n.y - traction * n.x)).max(0.0))
    }

    /// Whether a ground point is at a vertex or on a vertical face.
    fn on_edge(&self, point: Point) -> bool {
        let tolerance = 1e-9;
        !self
            .ground
            .vertices_between(point.x - tolerance, point.x + tolerance)
            .is_empty()
    }
}

/// Most contacts held as unknowns of the pose at once (pressed spans, sprocket and idler
/// envelopes, wheels on stops); one more takes the place of the one carrying least.
pub(crate) const MAX_RIGID: usize = 6;
const TRACK_DIM: usize = 3 + MAX_RIGID;
/// Converged when every scaled residual is below this (force / W, moment / (W l_p), gap / r_b).
const TRACK_TOLERANCE: f64 = 1e-11;
const MAX_TRACK_ROUNDS: usize = 10;

/// An equilibrium of the chain on the terrain with every contact of [`Assembly::unit_track`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TrackSolution {
    pub link_angle: f64,
    pub hitch_height: f64,
    /// The traction ratio μ: every contact's tangential force is μ times its normal
    /// force (forward positive along the tangent).
    pub traction_ratio: f64,
    pub sites: Vec<(RigidId, f64)>,
    pub tracks: Vec<UnitTrack>,
    /// Vertical force (N), moment (N·m), horizontal force (N) and largest gap (m) left.
    pub residuals: [f64; 4],
    pub iterations: usize,
}

/// Why [`solve_tracks`] found no equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum TrackSolveFailure {
    /// Newton did not converge; the best scaled residual.
    NoEquilibrium { norm: f64 },
    /// More rigid contacts than the chain can take.
    Overconstrained,
}

/// A contact's horizontal force per unit of its vertical one when its tangential force is
/// μ times its normal force: (n_x + μ n_z) / (n_z − μ n_x); `None` where the contact
/// cannot carry a vertical force at that μ.
pub(crate) fn horizontal_per_vertical(normal: Vector2<f64>, traction: f64) -> Option<f64> {
    let vertical = normal.y - traction * normal.x;
    (vertical > 1e-9).then(|| (normal.x + traction * normal.y) / vertical)
}

struct TrackEvaluation {
    tracks: Vec<UnitTrack>,
}

impl Assembly<'_> {
    /// Every unit's track at x = (ψ, Z_A, μ, reactions…) with rigid sites `sites`, and the
    /// residuals: total vertical force, total moment about the frame origin, total
    /// horizontal force, each site's gap. Each contact's force is N (n + μ t), n its
    /// normal and t = (n_z, −n_x) its tangent; the bar, lever and reaction laws give its
    /// vertical component V = N (n_z + μ t_z), so its horizontal one is V times
    /// [`horizontal_per_vertical`].
    fn track_residual(
        &self,
        rigid: &crate::assembly::Rigid<'_>,
        sites: &[RigidId],
        x: &[f64; TRACK_DIM],
        references: Option<&[Vec<f64>]>,
    ) -> Option<([f64; TRACK_DIM], TrackEvaluation)> {
        let pose = self.pose(&rigid.shape, x[0], x[1])?;
        let gravity = self.vehicle.gravity();
        let mut force = -self.weight;
        let mut moment = 0.0;
        let mut horizontal = 0.0;
        let traction = x[2];
        let mut gaps = [0.0; MAX_RIGID];
        let mut tracks = Vec::with_capacity(self.unit_count());
        for unit in 0..self.unit_count() {
            let own: Vec<(RigidSite, f64)> = sites
                .iter()
                .enumerate()
                .filter(|(_, id)| id.unit == unit)
                .map(|(slot, id)| (id.site, x[3 + slot]))
                .collect();
            let track = match self.unit_track(
                &pose,
                unit,
                &own,
                references.and_then(|r| r.get(unit)).map(Vec::as_slice),
                traction,
            ) {
                Ok(track) => track,
                Err(TrackFailure::OutOfModel) => return None,
            };
            for bearing in &track.bearings {
                let ratio = horizontal_per_vertical(bearing.normal, traction)?;
                force += 2.0 * bearing.force;
                horizontal += 2.0 * bearing.force * ratio;
                moment += 2.0 * bearing.force * (bearing.point.x - bearing.point.y * ratio);
            }
            let (com, _) = self.centre_of_mass(&pose, unit);
            moment -= self.vehicle.units()[unit].mass * gravity * com.x;
            let mut own_slot = 0;
            for (slot, id) in sites.iter().enumerate() {
                if id.unit == unit {
                    gaps[slot] = track.gaps[own_slot];
                    own_slot += 1;
                }
            }
            tracks.push(track);
        }
        let mut residual = [0.0; TRACK_DIM];
        residual[0] = force;
        residual[1] = moment;
        residual[2] = horizontal;
        residual[3..3 + sites.len()].copy_from_slice(&gaps[..sites.len()]);
        Some((residual, TrackEvaluation { tracks }))
    }

    /// The equilibrium on the terrain from a start (ψ, Z_A) and a first guess of the rigid
    /// contacts: Newton on (ψ, Z_A, reactions) with a central-difference Jacobian, then
    /// the active-set rule (add the deepest rigid site cutting into the ground, drop a
    /// reaction that pulls) until the set is consistent.
    pub(crate) fn solve_tracks(
        &self,
        rigid: &crate::assembly::Rigid<'_>,
        start: (f64, f64, f64),
        mut sites: Vec<(RigidId, f64)>,
        references: Option<&[Vec<f64>]>,
    ) -> Result<TrackSolution, TrackSolveFailure> {
        use atv_numeric::{Evaluation, NewtonOptions, central_difference_jacobian, damped_newton};
        sites.truncate(MAX_RIGID);
        let mut x = [0.0; TRACK_DIM];
        (x[0], x[1], x[2]) = start;
        for (slot, (_, reaction)) in sites.iter().enumerate() {
            x[3 + slot] = reaction.max(0.0);
        }
        let span = self.vehicle.units()[0].pivot_span;
        let arm = self.bars[0].arm_length;
        let mut visited: Vec<Vec<RigidId>> = Vec::new();
        let mut best_norm = f64::INFINITY;
        for _round in 0..MAX_TRACK_ROUNDS {
            let ids: Vec<RigidId> = sites.iter().map(|(id, _)| *id).collect();
            if visited.contains(&ids) {
                break;
            }
            visited.push(ids.clone());
            let dim = 3 + ids.len();
            let mut scales = [arm; TRACK_DIM];
            (scales[0], scales[1], scales[2]) = (self.weight, self.weight * span, self.weight);
            scales[dim..].fill(1.0);
            let mut options = NewtonOptions::new(dim, scales);
            options.tolerance = TRACK_TOLERANCE;
            options.acceptable = 1e-9;
            options.max_iterations = 60;
            // A step of more than ~6° or 50 mm leaves the neighbourhood the warm start
            // stands in.
            options.max_step = [10.0 * self.weight; TRACK_DIM];
            (
                options.max_step[0],
                options.max_step[1],
                options.max_step[2],
            ) = (0.1, 0.05, 0.5);
            let mut steps = [1e-5 * self.weight; TRACK_DIM];
            (steps[0], steps[1], steps[2]) = (1e-7, 1e-7, 1e-7);
            let outcome = damped_newton(
                x,
                &options,
                |x| {
                    self.track_residual(rigid, &ids, x, references)
                        .map(|(residual, _)| Evaluation {
                            residual,
                            extra: (),
                        })
                },
                |x, _| {
                    central_difference_jacobian(x, dim, &steps, |x| {
                        self.track_residual(rigid, &ids, x, references)
                            .map(|(r, _)| r)
                    })
                },
                |_, _, _| false,
            );
            let outcome = match outcome {
                Ok(outcome) => outcome,
                Err(_) => {
                    return Err(TrackSolveFailure::NoEquilibrium {
                        norm: f64::INFINITY,
                    });
                }
            };
            best_norm = best_norm.min(outcome.norm);
            if !outcome.accepted() {
                return Err(TrackSolveFailure::NoEquilibrium { norm: best_norm });
            }
            x = outcome.x;
            let Some((residual, evaluation)) = self.track_residual(rigid, &ids, &x, references)
            else {
                return Err(TrackSolveFailure::NoEquilibrium { norm: best_norm });
            };
            // The deepest rigid site cutting in joins the set.
            let deepest = evaluation
                .tracks
                .iter()
                .enumerate()
                .flat_map(|(unit, t)| {
                    t.penetrations
                        .iter()
                        .map(move |&(site, depth)| (RigidId { unit, site }, depth))
                })
                .filter(|(_, depth)| *depth > CONTACT_TOLERANCE)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((id, _)) = deepest {
                for (slot, (_, reaction)) in sites.iter_mut().enumerate() {
                    *reaction = x[3 + slot];
                }
                if sites.len() >= MAX_RIGID {
                    // A third rigid contact over-determines the chain: it takes the place
                    // of the one carrying least, unless that set was tried.
                    let Some(weakest) =
                        (0..sites.len()).min_by(|a, b| sites[*a].1.total_cmp(&sites[*b].1))
                    else {
                        return Err(TrackSolveFailure::Overconstrained);
                    };
                    let mut swapped: Vec<RigidId> = sites.iter().map(|(id, _)| *id).collect();
                    swapped[weakest] = id;
                    if visited.contains(&swapped) {
                        return Err(TrackSolveFailure::Overconstrained);
                    }
                    sites.remove(weakest);
                    let mut next = [0.0; TRACK_DIM];
                    (next[0], next[1], next[2]) = (x[0], x[1], x[2]);
                    for (slot, (_, reaction)) in sites.iter().enumerate() {
                        next[3 + slot] = *reaction;
                    }
                    x = next;
                }
                sites.push((id, 0.0));
                x[3 + sites.len() - 1] = 0.0;
                continue;
            }
            // A reaction that pulls leaves it.
            let pulling = (0..ids.len())
                .filter(|slot| x[3 + slot] < -1e-9 * self.weight)
                .min_by(|a, b| x[3 + a].total_cmp(&x[3 + b]));
            if let Some(slot) = pulling {
                let mut kept = Vec::new();
                for (other, (id, _)) in sites.iter().enumerate() {
                    if other != slot {
                        kept.push((*id, x[3 + other]));
                    }
                }
                sites = kept;
                let mut next = [0.0; TRACK_DIM];
                (next[0], next[1], next[2]) = (x[0], x[1], x[2]);
                for (slot, (_, reaction)) in sites.iter().enumerate() {
                    next[3 + slot] = *reaction;
                }
                x = next;
                continue;
            }
            let largest_gap = residual[3..dim].iter().fold(0.0_f64, |m, g| m.max(g.abs()));
            return Ok(TrackSolution {
                link_angle: x[0],
                hitch_height: x[1],
                traction_ratio: x[2],
                sites: ids
                    .iter()
                    .enumerate()
                    .map(|(slot, id)| (*id, x[3 + slot]))
                    .collect(),
                tracks: evaluation.tracks,
                residuals: [residual[0], residual[1], residual[2], largest_gap],
                iterations: outcome.iterations,
            });
        }
        Err(TrackSolveFailure::NoEquilibrium { norm: best_norm })
    }
}

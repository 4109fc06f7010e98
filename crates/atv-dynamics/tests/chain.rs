//! Chains of more than two units: the three- and four-unit fixtures and the mirror-symmetric
//! three-unit one.
//!
//! 1. At common and mixed stroke settings every solved attitude closes the *global* force
//!    and moment balances recomputed here from the printed wheel loads and centres, keeps
//!    grounded wheels on the ground and free ones above it, and every joint's loads equal a
//!    cut through the chain computed here from the printed unit quantities.
//! 2. The mirror-symmetric vehicle at equal strokes is mirror-symmetric up to what its
//!    trailing arms break, measured and bounded (see [`MIRROR_TRACK_BOUND`]).
//! 3. A cold solve finds the attitude a warm-started continuation from level reaches.
//! 4. The analytic Jacobian of the static system is private (`StaticSolver::evaluate`); the
//!    one public trace of it is Newton's convergence rate from a warm start, checked last.

use atv_dynamics::{SolveError, StaticAttitude, StaticSolver, WheelState};
use atv_kinematics::geometry::Point;
use atv_vehicle::{Override, Vehicle, load};

const MM: f64 = 1e-3;

const THREE_UNIT_JSON: &str = include_str!("../../../fixtures/vehicles/three-unit.json");
const FOUR_UNIT_JSON: &str = include_str!("../../../fixtures/vehicles/four-unit.json");
const MIRROR_JSON: &str = include_str!("../../../fixtures/vehicles/mirror-three-unit.json");

fn vehicle(json: &str, overrides: &[Override]) -> Vehicle {
    load(json, overrides).expect("a valid fixture")
}

/// The test vehicles, each with the common strokes (mm, of [`settings`]) at which the model
/// may have no attitude.
///
/// At large |Δs| the units at the ends of a chain of three or more pitch by several times
/// the mechanism angle (the paper's two units only once): retracted, the end units hang in
/// the air (which the model allows at any pitch); extended, they stand on their outer stop
/// wheels with the middle ones in the air. An end unit standing nose-up past
/// 90° − θ0 ≈ 38° would have its free arms past the vertical, where a trailing arm cannot
/// carry a wheel (`SolveError::CannotStand`), and pitched further,
/// a unit's sprocket would be below the ground (`SolveError::BelowGround`). A setting
/// listed here is checked in full should it solve; every other setting must solve.
fn vehicles() -> [(&'static str, Vehicle, &'static [f64]); 3] {
    [
        ("three-unit", vehicle(THREE_UNIT_JSON, &[]), &[45.0, 50.0]),
        (
            "four-unit",
            vehicle(FOUR_UNIT_JSON, &[]),
            &[30.0, 35.0, 40.0, 45.0, 50.0],
        ),
        (
            "mirror-three-unit",
            vehicle(MIRROR_JSON, &[]),
            &[40.0, 45.0, 50.0],
        ),
    ]
}

/// Stroke settings (mm, one per cylinder in chain order): every 5 mm of the common range,
/// then mixed ones (alternating cylinders, alternating joints, one cylinder alone, a ramp).
fn settings(vehicle: &Vehicle) -> Vec<Vec<f64>> {
    let n = vehicle.cylinder_count();
    let mut out: Vec<Vec<f64>> = (-10..=10).map(|i| vec![5.0 * f64::from(i); n]).collect();
    let sign = |odd: bool| if odd { -1.0 } else { 1.0 };
    out.push((0..n).map(|i| 20.0 * sign(i % 2 == 1)).collect());
    out.push((0..n).map(|i| -20.0 * sign(i % 2 == 1)).collect());
    out.push((0..n).map(|i| -25.0 * sign((i / 2) % 2 == 1)).collect());
    out.push((0..n).map(|i| if i == 0 { 30.0 } else { 0.0 }).collect());
    out.push(
        (0..n)
            .map(|i| if i == n - 1 { -30.0 } else { 0.0 })
            .collect(),
    );
    out.push(
        (0..n)
            .map(|i| -30.0 + 60.0 * i as f64 / (n - 1) as f64)
            .collect(),
    );
    out
}

fn show(setting_mm: &[f64]) -> String {
    let parts: Vec<String> = setting_mm.iter().map(|c| format!("{c}")).collect();
    format!("[{}] mm", parts.join(", "))
}

/// Nose-up moment about `about` of the external loads on `units` (wheel loads 2q up at the
/// wheel centres' X, weights m g down at the centres of mass), N·m.
fn moment_about(vehicle: &Vehicle, a: &StaticAttitude, units: &[usize], about: Point) -> f64 {
    let g = vehicle.gravity();
    units
        .iter()
        .map(|&i| {
            let unit = &a.units[i];
            let wheels: f64 = unit
                .wheels
                .iter()
                .map(|w| 2.0 * w.load * (w.centre.x - about.x))
                .sum();
            wheels - vehicle.units()[i].mass * g * (unit.centre_of_mass.x - about.x)
        })
        .sum()
}

/// Every check of part 1 on one solved attitude.
fn check_attitude(vehicle: &Vehicle, a: &StaticAttitude, setting_mm: &[f64], label: &str) {
    let g = vehicle.gravity();
    let weight = vehicle.mass() * g;
    let changes: Vec<f64> = setting_mm.iter().map(|c| c * MM).collect();
    assert_eq!(a.units.len(), vehicle.unit_count(), "{label}");
    assert_eq!(a.joints.len(), vehicle.joints().len(), "{label}");
    for (got, want) in a.stroke_changes().iter().zip(&changes) {
        assert!(
            (got - want).abs() < 1e-15,
            "{label}: stroke {got} vs {want}"
        );
    }

    // Global balances from the printed loads and points.
    let carried: f64 = a
        .units
        .iter()
        .flat_map(|u| &u.wheels)
        .map(|w| 2.0 * w.load)
        .sum();
    assert!(
        (carried - weight).abs() < 1e-6,
        "{label}: wheels carry {carried} N of {weight} N"
    );
    let all: Vec<usize> = (0..vehicle.unit_count()).collect();
    let moment = moment_about(vehicle, a, &all, Point::origin());
    assert!(moment.abs() < 1e-6, "{label}: pitch moment {moment} N·m");

    // Wheels: grounded ones on the ground, free ones above it and unloaded.
    let centre_height = vehicle.track().wheel_centre_height();
    for (i, unit) in a.units.iter().enumerate() {
        assert_eq!(unit.wheels.len(), vehicle.units()[i].road_wheels, "{label}");
        let sum: f64 = unit.wheels.iter().map(|w| w.load).sum();
        assert!(
            (unit.track_load - sum).abs() < 1e-9,
            "{label}: unit {i} track load"
        );
        for (j, w) in unit.wheels.iter().enumerate() {
            assert!(
                w.load.is_finite() && w.load >= 0.0,
                "{label}: unit {i} wheel {j}: {w:?}"
            );
            match w.state {
                WheelState::Spring | WheelState::OnStop { .. } => assert!(
                    (w.centre.y - centre_height).abs() <= 1e-9,
                    "{label}: unit {i} wheel {j} grounded at {} m, not {centre_height} m",
                    w.centre.y
                ),
                WheelState::Free => {
                    assert!(
                        w.centre.y >= centre_height - 1e-12,
                        "{label}: unit {i} free wheel {j} below the ground: {w:?}"
                    );
                    assert!(
                        w.load.abs() < f64::MIN_POSITIVE,
                        "{label}: unit {i} free wheel {j} loaded"
                    );
                }
            }
            if let WheelState::OnStop { stop_reaction } = w.state {
                assert!(stop_reaction >= 0.0, "{label}: unit {i} wheel {j} pulled");
            }
        }
    }

    // Joints: geometry, pitches, link balance, and the loads against a cut computed here.
    for (k, (joint, data)) in a.joints.iter().zip(vehicle.joints()).enumerate() {
        let label = format!("{label}, joint {k}");
        let same = |p: Option<Point>, q: Point| p.is_some_and(|p| (p - q).norm() < 1e-12);
        assert!(
            same(a.units[k].rear_hitch, joint.front_hitch),
            "{label}: o_A1"
        );
        assert!(
            same(a.units[k + 1].front_hitch, joint.rear_hitch),
            "{label}: o_A2"
        );
        let link = joint.front_hitch - joint.rear_hitch;
        assert!(
            (link.norm() - data.link_length).abs() < 1e-12,
            "{label}: link length"
        );
        assert!(
            (link.y.atan2(link.x) - joint.link_angle).abs() < 1e-12,
            "{label}: link angle"
        );
        let (front, rear) = joint.mechanism.angles();
        assert!(
            (a.units[k].pitch - (joint.link_angle + front)).abs() < 1e-12,
            "{label}"
        );
        assert!(
            (a.units[k + 1].pitch - (joint.link_angle - rear)).abs() < 1e-12,
            "{label}"
        );
        assert!(
            (a.units[k].pitch - a.units[k + 1].pitch - joint.relative_pitch()).abs() < 1e-12,
            "{label}: relative pitch"
        );
        let balance = joint.link_balance(data.link_length);
        assert!(balance.abs() < 1e-6, "{label}: link balance {balance} N·m");

        let ahead: Vec<usize> = (0..=k).collect();
        let behind: Vec<usize> = (k + 1..vehicle.unit_count()).collect();
        let force_z: f64 = ahead
            .iter()
            .map(|&i| 2.0 * a.units[i].track_load - vehicle.units()[i].mass * g)
            .sum();
        // The joint gives the units ahead the nose-up M_A1 that balances their loads about
        // o_A1, and the units behind the nose-down M_A2 their loads have about o_A2.
        let front_moment = -moment_about(vehicle, a, &ahead, joint.front_hitch);
        let rear_moment = moment_about(vehicle, a, &behind, joint.rear_hitch);
        let loads = joint.loads;
        assert!(
            loads.force_x.abs() < 1e-9,
            "{label}: F_Ax {} at rest",
            loads.force_x
        );
        assert!(
            (loads.force_z - force_z).abs() < 1e-6,
            "{label}: F_Az {} vs cut {force_z}",
            loads.force_z
        );
        assert!(
            (loads.pitch_moment_front - front_moment).abs() < 1e-6,
            "{label}: M_A1 {} vs cut {front_moment}",
            loads.pitch_moment_front
        );
        assert!(
            (loads.pitch_moment_rear - rear_moment).abs() < 1e-6,
            "{label}: M_A2 {} vs cut {rear_moment}",
            loads.pitch_moment_rear
        );
    }
}

#[test]
fn chains_balance_globally_and_at_every_joint() {
    for (name, vehicle, beyond_model) in vehicles() {
        let solver = StaticSolver::new(&vehicle);
        let mut solved = 0;
        for setting in settings(&vehicle) {
            let label = format!("{name} at {}", show(&setting));
            let changes: Vec<f64> = setting.iter().map(|c| c * MM).collect();
            let common = setting.iter().all(|c| (c - setting[0]).abs() < 1e-12);
            let expected_failure =
                common && beyond_model.iter().any(|b| (b - setting[0]).abs() < 1e-12);
            match solver.solve(&changes) {
                Ok(attitude) => {
                    check_attitude(&vehicle, &attitude, &setting, &label);
                    solved += 1;
                    if expected_failure {
                        println!("{label}: solved, although listed beyond the model");
                    }
                }
                Err(error) => {
                    assert!(expected_failure, "{label}: {error}");
                    match &error {
                        SolveError::CannotStand { free_arms, .. } => {
                            assert!(*free_arms, "{label}: {error}");
                        }
                        SolveError::BelowGround { height, .. } => assert!(*height < 0.0),
                        other => panic!("{label}: {other:?}"),
                    }
                    println!("{label}: beyond the model: {error}");
                }
            }
        }
        println!("{name}: {solved} settings solved and checked");
        assert!(solved >= 12, "{name}: only {solved} settings solved");
    }
}

/// The mirror vehicle's asymmetry at one common stroke (all four cylinders equal).
#[derive(Debug, Clone, Copy, Default)]
struct Asymmetry {
    /// Largest |q_0,j − q_2,n−1−j|, N per side.
    wheel: f64,
    /// Track load of unit 0 less that of unit 2, N per side.
    total: f64,
    /// η_0 + η_2, rad.
    pitch_sum: f64,
    /// η_1, rad.
    middle: f64,
    /// Largest of |M_A1(joint 0) − M_A2(joint 1)| and |M_A2(joint 0) − M_A1(joint 1)|,
    /// N·m.
    moment: f64,
}

impl Asymmetry {
    fn of(a: &StaticAttitude) -> Asymmetry {
        let (front, middle, rear) = (&a.units[0], &a.units[1], &a.units[2]);
        let n = front.wheels.len();
        let wheel = (0..n)
            .map(|j| (front.wheels[j].load - rear.wheels[n - 1 - j].load).abs())
            .fold(0.0, f64::max);
        let (j0, j1) = (a.joints[0].loads, a.joints[1].loads);
        Asymmetry {
            wheel,
            total: front.track_load - rear.track_load,
            pitch_sum: front.pitch + rear.pitch,
            middle: middle.pitch,
            moment: (j0.pitch_moment_front - j1.pitch_moment_rear)
                .abs()
                .max((j0.pitch_moment_rear - j1.pitch_moment_front).abs()),
        }
    }

    fn worst(self, other: Asymmetry) -> Asymmetry {
        let larger = |a: f64, b: f64| if b.abs() > a.abs() { b } else { a };
        Asymmetry {
            wheel: self.wheel.max(other.wheel),
            total: larger(self.total, other.total),
            pitch_sum: larger(self.pitch_sum, other.pitch_sum),
            middle: larger(self.middle, other.middle),
            moment: self.moment.max(other.moment),
        }
    }
}

/// Common strokes of the mirror sweep (× 5 mm): every 5 mm over the range the model covers
/// (from 40 mm the grounded end unit's free arms pass the vertical, see [`vehicles`]).
const MIRROR_STROKES: std::ops::RangeInclusive<i32> = -10..=7;

/// Solves the mirror vehicle at every common stroke of [`MIRROR_STROKES`] (× 5 mm),
/// checks the exact consequences of its symmetry that hold whatever its arms do, prints the
/// asymmetry table and returns the asymmetry at each stroke.
fn mirror_sweep(title: &str) -> Vec<(i32, Asymmetry)> {
    let vehicle = vehicle(MIRROR_JSON, &[]);
    let solver = StaticSolver::new(&vehicle);
    let weight = vehicle.mass() * vehicle.gravity();
    println!("{title} (P = W/2 = {:.2} N per side)", 0.5 * weight);
    println!("  Δs mm   max|q0j−q2,n−1−j| N   track0−track2 N   η0+η2 °   η1 °   ΔM N·m");
    let mut out = Vec::new();
    for step in MIRROR_STROKES {
        let mm = 5.0 * f64::from(step);
        let a = solver
            .solve_common(mm * MM)
            .unwrap_or_else(|e| panic!("{title}, {mm} mm: {e}"));
        check_attitude(&vehicle, &a, &[mm; 4], &format!("{title}, {mm} mm"));
        // Identical cylinders at equal strokes give both joints the same relative pitch, so
        // η0 − η1 = η1 − η2: "η0 = −η2" and "η1 = 0" are one condition, not two; likewise
        // for the link angles, ψ0 + ψ1 = 2 η1.
        let (u, j) = (&a.units, &a.joints);
        assert!(
            (u[0].pitch + u[2].pitch - 2.0 * u[1].pitch).abs() < 1e-12,
            "{mm} mm"
        );
        assert!((j[0].link_angle + j[1].link_angle - 2.0 * u[1].pitch).abs() < 1e-12);
        // F_z0 = 2Σq_0 − m g and, by the global balance, F_z1 = m g − 2Σq_2: the joint
        // forces are mirror images (F_z0 = −F_z1) exactly when the end units' totals agree.
        let (f0, f1) = (j[0].loads.force_z, j[1].loads.force_z);
        let total = u[0].track_load - u[2].track_load;
        assert!(
            (f0 + f1 - 2.0 * total).abs() < 1e-6,
            "{mm} mm: F_z {f0} {f1}"
        );
        let here = Asymmetry::of(&a);
        println!(
            "  {mm:5.0}   {:19.2}   {:15.2}   {:7.4}   {:6.4}   {:6.1}",
            here.wheel,
            here.total,
            here.pitch_sum.to_degrees(),
            here.middle.to_degrees(),
            here.moment
        );
        out.push((step, here));
    }
    out
}

/// The worst asymmetry of a sweep, over the strokes `keep` accepts.
fn worst_of(sweep: &[(i32, Asymmetry)], keep: impl Fn(i32) -> bool) -> Asymmetry {
    sweep
        .iter()
        .filter(|(step, _)| keep(*step))
        .fold(Asymmetry::default(), |worst, (_, a)| worst.worst(*a))
}

/// The mirror vehicle cannot be exactly symmetric: a trailing arm has no mirror image. The
/// fixture mirrors every body point of a unit about the centre of its *level* wheel line,
/// which makes the vehicle exactly symmetric at level (every arm at the static angle θs,
/// each wheel centre e_s = r_b cos θs = 108.8 mm behind its pivot) and leaves, off level,
/// what the arms' motion changes. The largest such change: extended, the chain stands on
/// the two outer stop wheels, whose arms lie along their units (θx = 0), so the contact
/// sits r_b = 130.5 mm behind its pivot along the unit, where the mirror of unit 0's
/// would sit 2 e_s − r_b = 87.1 mm behind: a mismatch of δ = 2 (r_b − e_s) = 43.4 mm along
/// a unit pitched ±35° at 35 mm, i.e. ≈ 36 mm across and ≈ 25 mm up. The chain tilts by
/// ≈ 25 mm / D (D ≈ 4 m between the contacts): 0.36°; and the lever arms of the two
/// contacts about the centre of mass (a ≈ 2 m) differ by ≈ 36 mm, which moves
/// P · 36 mm / (2a) ≈ 60 N between them (P = W/2 = 6621.75 N per side). Measured
/// (`cargo test --test chain -- --nocapture`) over −50…35 mm: |η1| ≤ 0.317° (at 35 mm),
/// end units' tracks within 83 N (1.25 % of P, at −15 mm), single wheels within 212 N
/// (3.2 % of P, at 25 mm, where a wheel next to lift-off trades load with its neighbour),
/// joint moments within 179 N·m; at level 0.01 N and 1e-4°. Bounds: the measurements
/// with about 25 % to spare.
const MIRROR_TRACK_BOUND: f64 = 0.016;
/// Bound on a single wheel's mirror mismatch, as a fraction of P (see
/// [`MIRROR_TRACK_BOUND`]).
const MIRROR_WHEEL_BOUND: f64 = 0.04;
/// Bound on |η1| = |η0 + η2| / 2, degrees (see [`MIRROR_TRACK_BOUND`]).
const MIRROR_PITCH_BOUND_DEG: f64 = 0.4;
/// Bound on the mirror mismatch of the joints' pitch moments (M_A1 of joint 0 against M_A2
/// of joint 1, M_A2 of joint 0 against M_A1 of joint 1), N·m: the ≈ 60 N per side moved
/// between the end units acts over ≈ 1.4 m (an end unit's length) about the hitch,
/// ≈ 170 N·m. Measured 179 N·m (at 25 mm); bound 230.
const MIRROR_MOMENT_BOUND: f64 = 230.0;

#[test]
fn the_mirror_vehicle_is_mirror_symmetric_up_to_its_trailing_arms() {
    let mirror = vehicle(MIRROR_JSON, &[]);
    let per_side = 0.5 * mirror.mass() * mirror.gravity();
    let sweep = mirror_sweep("mirror-three-unit");
    let worst = worst_of(&sweep, |_| true);
    println!(
        "  worst: {:.2} N per wheel, {:.2} N per track ({:.2} % of P), η0+η2 {:.4}°, η1 {:.4}°, \
         {:.1} N·m",
        worst.wheel,
        worst.total,
        100.0 * worst.total.abs() / per_side,
        worst.pitch_sum.to_degrees(),
        worst.middle.to_degrees(),
        worst.moment
    );
    assert!(
        worst.wheel <= MIRROR_WHEEL_BOUND * per_side,
        "wheel loads differ by {} N",
        worst.wheel
    );
    // F_z0 + F_z1 = 2 (track0 − track2) (exactly, checked in the sweep): the joint forces
    // are mirror images to within twice this, for both sides.
    assert!(
        worst.total.abs() <= MIRROR_TRACK_BOUND * per_side,
        "track loads differ by {} N",
        worst.total
    );
    assert!(
        worst.middle.to_degrees().abs() <= MIRROR_PITCH_BOUND_DEG,
        "{worst:?}"
    );
    assert!(worst.moment <= MIRROR_MOMENT_BOUND, "{worst:?}");
    // Level, the fixture is symmetric by construction: only the arms' small departures
    // from θs remain.
    let level = worst_of(&sweep, |step| step == 0);
    assert!(level.wheel < 0.1 && level.total.abs() < 0.1, "{level:?}");
    assert!(level.middle.to_degrees().abs() < 1e-3, "{level:?}");
}

#[test]
fn cold_solves_agree_with_a_continuation_from_level() {
    // One equilibrium per setting: a cold start lands on the attitude that a sweep reaches
    // by warm starts from level, 0.5 mm at a time, as far as the model goes.
    for (name, vehicle, _) in vehicles() {
        let solver = StaticSolver::new(&vehicle);
        for direction in [1.0, -1.0] {
            let mut hint = solver.solve_common(0.0).expect("level solves").hint();
            for i in 1..=100 {
                let d = direction * f64::from(i) * 0.5 * MM;
                let (Ok(warm), Ok(cold)) = (
                    solver.solve_common_from(d, Some(&hint)),
                    solver.solve_common(d),
                ) else {
                    break;
                };
                hint = warm.hint();
                for (w, c) in warm.units.iter().zip(&cold.units) {
                    assert!(
                        (w.pitch - c.pitch).abs() < 1e-9,
                        "{name} at {} mm: cold η {}°, continued {}°",
                        d / MM,
                        c.pitch.to_degrees(),
                        w.pitch.to_degrees()
                    );
                }
            }
        }
    }
}

#[test]
fn short_arms_at_5_mm_do_not_stand_the_chain_on_its_nose() {
    // The mirror vehicle with arms a tenth as long (bars a tenth as stiff, so θ0 stays):
    // warm-started from 2 mm the attitude at 5 mm is η = −4.51 / 0.18 / 4.88°, the two end
    // units on their stop wheels. A cold start once returned η ≈ −88.4 / −83.7 / −79.0°
    // (Newton, 8 steps): the chain balanced upright on unit 0's first wheel, its centres
    // of mass up to 4.55 m high, an unstable equilibrium no energy minimum gives. The
    // solver now refuses equilibria whose energy is not a minimum and searches on.
    let short: Vec<Override> = [
        "units[*].suspension.arm_length_mm=13.05",
        "units[*].suspension.torsion_stiffness_n_m_per_rad=12.3",
    ]
    .iter()
    .map(|text| text.parse().expect("a well-formed override"))
    .collect();
    let vehicle = vehicle(MIRROR_JSON, &short);
    let solver = StaticSolver::new(&vehicle);
    let near = solver.solve_common(0.002).expect("2 mm solves").hint();
    let warm = solver
        .solve_common_from(0.005, Some(&near))
        .expect("solves");
    let cold = solver.solve_common(0.005).expect("solves");
    for (w, c) in warm.units.iter().zip(&cold.units) {
        assert!(
            (w.pitch - c.pitch).abs() < 1e-9,
            "cold η {}°, continued {}°",
            c.pitch.to_degrees(),
            w.pitch.to_degrees()
        );
    }
}

#[test]
fn newton_converges_quadratically_from_a_warm_start() {
    // The analytic Jacobian itself is private; a wrong one would still converge (the line
    // search sees to that), but linearly. From the solution 0.01 mm away the scaled
    // residual must fall ~8 decades to 1e-13: two or three steps when quadratic, while at
    // most five allow a linear rate of ≤ 0.025 per step, i.e. a Jacobian wrong by no more
    // than a few per cent in the directions that matter. (Measured: 2–4 steps.)
    for (name, vehicle, _) in vehicles() {
        let solver = StaticSolver::new(&vehicle);
        for step in -7..=7 {
            let d = 5.0 * f64::from(step) * MM;
            if vehicle.unit_count() == 4 && d.abs() > 0.025 {
                continue;
            }
            let near = d - d.signum() * 0.01 * MM;
            let hint = solver.solve_common(near).expect("solves").hint();
            let warm = solver.solve_common_from(d, Some(&hint)).expect("solves");
            assert!(
                warm.iterations <= 5,
                "{name} at {} mm: {} Newton steps ({:?})",
                d / MM,
                warm.iterations,
                warm.method
            );
        }
    }
}

mod random_chains {
    //! Three- and four-unit chains near the fixtures (every unit's mass, bar stiffness
    //! and centre of mass, every link length varied by ±20 %) at any strokes in ±30 mm,
    //! each cylinder its own: an attitude that passes every check above, or a typed
    //! error — never a panic, never NaN. (Run with PROPTEST_CASES=400 during the chain
    //! work: all 400 solved.)
    use super::*;
    use proptest::prelude::*;

    fn config() -> ProptestConfig {
        let cases = std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|text| text.parse().ok())
            .unwrap_or(48);
        ProptestConfig {
            cases,
            failure_persistence: None,
            ..ProptestConfig::default()
        }
    }

    fn varied(json: &str, units: usize, factors: &[f64]) -> Option<Vehicle> {
        let mut overrides = Vec::new();
        let mut next = factors.iter().copied();
        let mut push = |path: String, paper: f64, f: f64| {
            overrides.push(
                format!("{path}={}", paper * f)
                    .parse::<Override>()
                    .expect("a well-formed override"),
            );
        };
        for unit in 0..units {
            push(format!("units[{unit}].mass_kg"), 450.0, next.next()?);
            push(
                format!("units[{unit}].suspension.torsion_stiffness_n_m_per_rad"),
                123.0,
                next.next()?,
            );
            push(
                format!("units[{unit}].centre_of_mass.distance_mm"),
                678.75,
                next.next()?,
            );
        }
        for joint in 0..units - 1 {
            push(
                format!("joints[{joint}].link_length_mm"),
                370.73,
                next.next()?,
            );
        }
        load(json, &overrides).ok()
    }

    proptest! {
        #![proptest_config(config())]

        #[test]
        fn any_chain_near_the_fixtures_is_physical_or_a_typed_error(
            four in any::<bool>(),
            factors in proptest::collection::vec(0.8..=1.2_f64, 15),
            strokes in proptest::collection::vec(-30.0..=30.0_f64, 6),
        ) {
            let (json, units) = if four { (FOUR_UNIT_JSON, 4) } else { (THREE_UNIT_JSON, 3) };
            let Some(vehicle) = varied(json, units, &factors) else {
                return Ok(());
            };
            let setting_mm = &strokes[..vehicle.cylinder_count()];
            let changes: Vec<f64> = setting_mm.iter().map(|s| s * MM).collect();
            match StaticSolver::new(&vehicle).solve(&changes) {
                Ok(a) => check_attitude(&vehicle, &a, setting_mm, "random chain"),
                Err(SolveError::CannotStand { pitch_limit, .. }) => {
                    prop_assert!(pitch_limit.is_finite());
                }
                Err(SolveError::BelowGround { height, .. }) => prop_assert!(height < 0.0),
                Err(other) => prop_assert!(false, "unexpected error {other}"),
            }
        }
    }
}

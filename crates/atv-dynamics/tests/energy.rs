//! An independent check of the static solver: the vehicle at rest minimises its potential
//! energy (gravity plus torsion bars) over the poses where no arm passes its stop. This
//! test minimises that energy directly, by nested golden-section searches on the first
//! link's angle and the height of its front hitch, using no force or moment equation, and
//! compares the link angle with the solver's. The chain is hung from that hitch here, unit
//! by unit through the joints (docs/model.md, "Chains of N units"), with `UnitBody` alone: not with the
//! `ChainShape` the solver uses.

use std::convert::Infallible;

use atv_dynamics::StaticSolver;
use atv_kinematics::geometry::{Point, UnitBody};
use atv_kinematics::{MechanismState, TorsionBar};
use atv_numeric::{Stop, bisect_predicate, minimise_golden};
use atv_vehicle::{Override, PAPER_VEHICLE_JSON, Vehicle, load};

const MM: f64 = 1e-3;

struct Energy<'a> {
    vehicle: &'a Vehicle,
    /// One state per joint, front to back.
    mechanism: Vec<MechanismState>,
}

impl Energy<'_> {
    /// The unit bodies, front to back, with the first link at angle η_A and its front
    /// hitch (o_A1 of joint 0) at (0, z).
    fn bodies(&self, link_angle: f64, z: f64) -> Vec<UnitBody<'_>> {
        let units = self.vehicle.units();
        let joints = self.vehicle.joints();
        // The unit ahead of joint k pitches η_Ak + η_A1, the unit behind η_Ak − η_A2; the
        // next link leaves that unit at its pitch less the next joint's η_A1.
        let mut link = link_angle;
        let mut body = UnitBody::with_rear_hitch_at(
            &units[0],
            &joints[0].front_unit_hitch,
            Point::new(0.0, z),
            link + self.mechanism[0].front.mechanism_angle,
        );
        let mut bodies = vec![body];
        for (k, joint) in joints.iter().enumerate() {
            let front_hitch = body.rear_hitch(&joint.front_unit_hitch);
            let rear_hitch = Point::new(
                front_hitch.x - joint.link_length * link.cos(),
                front_hitch.y - joint.link_length * link.sin(),
            );
            let pitch = link - self.mechanism[k].rear.mechanism_angle;
            body = UnitBody::with_front_hitch_at(
                &units[k + 1],
                &joint.rear_unit_hitch,
                rear_hitch,
                pitch,
            );
            bodies.push(body);
            if let Some(next) = self.mechanism.get(k + 1) {
                link = pitch - next.front.mechanism_angle;
            }
        }
        bodies
    }

    /// Potential energy (J), or None where an arm would pass its stop.
    fn at(&self, link_angle: f64, z: f64) -> Option<f64> {
        let centre = self.vehicle.track().wheel_centre_height();
        let mut energy = 0.0;
        for body in self.bodies(link_angle, z) {
            let unit = body.unit();
            let bar = TorsionBar::of(unit);
            let pitch = body.pitch();
            energy += unit.mass * self.vehicle.gravity() * body.centre_of_mass().y;
            for wheel in 0..unit.road_wheels {
                let reach = (body.pivot(wheel).y - centre) / bar.arm_length;
                let free = bar.free_arm_angle(pitch);
                if reach < bar.stop_arm_angle(pitch).sin() {
                    return None;
                }
                let angle = if reach >= free.sin() {
                    free
                } else {
                    reach.asin()
                };
                // Two track sides, each bar twisted by θ0 + η − θ.
                energy += 2.0 * 0.5 * bar.stiffness * (free - angle).powi(2);
            }
        }
        Some(energy)
    }

    /// Lowest height at which no arm passes its stop, by bisection on feasibility.
    fn lowest_feasible(&self, link_angle: f64) -> f64 {
        bisect_predicate(-2.0, 2.0, Stop::Halvings(64), |z| {
            Ok::<_, Infallible>(self.at(link_angle, z).is_some())
        })
        .map_or(f64::NAN, |bracket| bracket.b)
    }

    /// Golden-section minimum of f on [a, b] (to round-off: 90 rounds shrink the bracket
    /// by 0.618^90 ≈ 1e-19).
    fn golden(a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
        minimise_golden(a, b, 0.0, 90, |x| Ok::<_, Infallible>(f(x)))
            .map_or(f64::NAN, |found| found.midpoint())
    }

    /// Minimum energy over the height for a link angle (convex in the height: the bar
    /// forces fall as the body rises).
    fn best_over_height(&self, link_angle: f64) -> (f64, f64) {
        let low = self.lowest_feasible(link_angle);
        let z = Self::golden(low, low + 0.5, |z| {
            self.at(link_angle, z).unwrap_or(f64::INFINITY)
        });
        (z, self.at(link_angle, z).unwrap_or(f64::INFINITY))
    }

    fn minimise(&self) -> f64 {
        Self::golden(-0.4, 0.4, |angle| self.best_over_height(angle).1)
    }
}

fn compare(vehicle: &Vehicle, stroke_changes_mm: &[f64]) {
    let changes: Vec<f64> = stroke_changes_mm.iter().map(|c| c * MM).collect();
    let solver = StaticSolver::new(vehicle);
    let attitude = solver.solve(&changes).expect("the solver converges");
    let energy = Energy {
        vehicle,
        mechanism: attitude.joints.iter().map(|j| j.mechanism).collect(),
    };
    let solved = attitude.joints[0].link_angle;
    let link_angle = energy.minimise();
    let difference = (link_angle - solved).to_degrees();
    assert!(
        difference.abs() < 1e-4,
        "Δs {stroke_changes_mm:?} mm: energy minimum at η_A = {:.6}°, solver {:.6}° (difference {difference:.2e}°)",
        link_angle.to_degrees(),
        solved.to_degrees()
    );
    let (height, _) = energy.best_over_height(link_angle);
    assert!(
        (height - attitude.joints[0].front_hitch.y).abs() < 1e-6,
        "Δs {stroke_changes_mm:?}: hitch height"
    );
}

#[test]
fn the_solver_finds_the_energy_minimum_of_the_paper_vehicle() {
    let vehicle = Vehicle::paper();
    // Two stops, one stop, none, pitch-up and pitch-down.
    for stroke in [-50.0, -26.0, -19.0, -5.0, 0.0, 10.0, 26.0, 50.0] {
        compare(&vehicle, &[stroke, stroke]);
    }
    compare(&vehicle, &[-30.0, 20.0]);
}

#[test]
fn the_solver_finds_the_energy_minimum_of_a_heavier_rear() {
    let heavier: Override = "units[1].mass_kg=540".parse().unwrap();
    let vehicle = load(PAPER_VEHICLE_JSON, &[heavier]).unwrap();
    for stroke in [-40.0, 0.0, 15.0] {
        compare(&vehicle, &[stroke, stroke]);
    }
}

#[test]
fn the_solver_finds_the_energy_minimum_of_longer_chains() {
    // The same minimisation walks any number of joints: a check of the chain assembly
    // that shares no code with it.
    let three = load(
        include_str!("../../../fixtures/vehicles/three-unit.json"),
        &[],
    )
    .unwrap();
    for stroke in [-26.0, 0.0, 26.0] {
        compare(&three, &[stroke; 4]);
    }
    compare(&three, &[-20.0, 20.0, 20.0, -20.0]);
    let four = load(
        include_str!("../../../fixtures/vehicles/four-unit.json"),
        &[],
    )
    .unwrap();
    for stroke in [-19.0, 10.0] {
        compare(&four, &[stroke; 6]);
    }
}

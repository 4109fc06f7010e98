//! An independent check of the static solver: the vehicle at rest minimises its potential
//! energy (gravity plus torsion bars) over the poses where no arm passes its stop. This
//! test minimises that energy directly, by nested golden-section searches on the link
//! angle and the hitch height, using no force or moment equation, and compares the link
//! angle with the solver's.

use atv_dynamics::StaticSolver;
use atv_kinematics::geometry::{Point, UnitBody, UnitRole};
use atv_kinematics::{MechanismState, TorsionBar};
use atv_vehicle::{Override, PAPER_VEHICLE_JSON, Vehicle, load};

const MM: f64 = 1e-3;
const GOLDEN: f64 = 0.618_033_988_749_894_9;

struct Energy<'a> {
    vehicle: &'a Vehicle,
    mechanism: MechanismState,
}

impl Energy<'_> {
    /// The two unit bodies at link angle η_A with the front hitch at height z.
    fn bodies(&self, link_angle: f64, z: f64) -> [UnitBody<'_>; 2] {
        let joint = self.vehicle.joint();
        let front_hitch = Point::new(0.0, z);
        let rear_hitch = Point::new(
            -joint.link_length * link_angle.cos(),
            z - joint.link_length * link_angle.sin(),
        );
        [
            UnitBody::with_hitch_at(
                self.vehicle.front(),
                UnitRole::Front,
                &joint.front_unit_hitch,
                front_hitch,
                link_angle + self.mechanism.front.mechanism_angle,
            ),
            UnitBody::with_hitch_at(
                self.vehicle.rear(),
                UnitRole::Rear,
                &joint.rear_unit_hitch,
                rear_hitch,
                link_angle - self.mechanism.rear.mechanism_angle,
            ),
        ]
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
        let (mut low, mut high) = (-2.0, 2.0);
        for _ in 0..64 {
            let mid = 0.5 * (low + high);
            if self.at(link_angle, mid).is_some() {
                high = mid
            } else {
                low = mid
            }
        }
        high
    }

    /// Golden-section minimum of f on [a, b].
    fn golden(mut a: f64, mut b: f64, f: impl Fn(f64) -> f64) -> f64 {
        let mut c = b - GOLDEN * (b - a);
        let mut d = a + GOLDEN * (b - a);
        let (mut fc, mut fd) = (f(c), f(d));
        // 0.618^90 ≈ 1e-19 of the bracket: below round-off.
        for _ in 0..90 {
            if fc < fd {
                b = d;
                d = c;
                fd = fc;
                c = b - GOLDEN * (b - a);
                fc = f(c);
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + GOLDEN * (b - a);
                fd = f(d);
            }
        }
        0.5 * (a + b)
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

fn compare(vehicle: &Vehicle, front_mm: f64, rear_mm: f64) {
    let solver = StaticSolver::new(vehicle);
    let attitude = solver
        .solve(front_mm * MM, rear_mm * MM)
        .expect("the solver converges");
    let energy = Energy {
        vehicle,
        mechanism: attitude.mechanism,
    };
    let link_angle = energy.minimise();
    let difference = (link_angle - attitude.link_angle).to_degrees();
    assert!(
        difference.abs() < 1e-4,
        "Δs {front_mm}/{rear_mm} mm: energy minimum at η_A = {:.6}°, solver {:.6}° (difference {difference:.2e}°)",
        link_angle.to_degrees(),
        attitude.link_angle.to_degrees()
    );
    let (height, _) = energy.best_over_height(link_angle);
    assert!(
        (height - attitude.units[0].hitch.y).abs() < 1e-6,
        "Δs {front_mm}: hitch height"
    );
}

#[test]
fn the_solver_finds_the_energy_minimum_of_the_paper_vehicle() {
    let vehicle = Vehicle::paper();
    // Two stops, one stop, none, pitch-up and pitch-down.
    for stroke in [-50.0, -26.0, -19.0, -5.0, 0.0, 10.0, 26.0, 50.0] {
        compare(&vehicle, stroke, stroke);
    }
    compare(&vehicle, -30.0, 20.0);
}

#[test]
fn the_solver_finds_the_energy_minimum_of_a_heavier_rear() {
    let heavier: Override = "units[1].mass_kg=540".parse().unwrap();
    let vehicle = load(PAPER_VEHICLE_JSON, &[heavier]).unwrap();
    for stroke in [-40.0, 0.0, 15.0] {
        compare(&vehicle, stroke, stroke);
    }
}

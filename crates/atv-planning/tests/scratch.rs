#![allow(missing_docs)]
use atv_planning::*;
use atv_vehicle::Vehicle;
#[test]
fn scratch() {
    let vehicle = Vehicle::paper();
    let name = std::env::var("T").unwrap_or("stairs".into());
    let text = std::fs::read_to_string(format!("../../fixtures/terrain/{name}.json")).unwrap();
    let terrain = atv_terrain::load(&text).unwrap();
    let t0 = std::time::Instant::now();
    let c = simulate_crossing(
        &vehicle,
        &terrain,
        &Schedule::Fixed(vec![0.0, 0.0]),
        &CrossRequest::default(),
    )
    .unwrap();
    println!("elapsed {:?} samples {}", t0.elapsed(), c.samples.len());
    for s in c.samples.iter().rev().take(3).rev() {
        let a = &s.attitude;
        println!(
            "x {:.3} eta {:.2} {:.2} mu {:.3} clr {:.1} {}",
            s.position,
            a.attitude.units[0].pitch.to_degrees(),
            a.attitude.units[1].pitch.to_degrees(),
            s.required_friction,
            a.clearance.distance * 1e3,
            a.clearance.part
        );
        for ct in &a.contacts {
            if !matches!(ct.part, atv_dynamics::ContactPart::Wheel(_)) || ct.on_edge {
                println!(
                    "    {} ({:.3},{:.3}) n ({:.2},{:.2}) N {:.1} T {:.1}",
                    ct.part,
                    ct.point.x + a.origin_x,
                    ct.point.y,
                    ct.normal.0,
                    ct.normal.1,
                    ct.normal_force,
                    ct.tangential_force
                );
            }
        }
    }
    println!("{:?}", c.failure);
}

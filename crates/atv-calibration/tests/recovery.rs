//! Synthetic measurements from a vehicle with known altered parameters, plus Gaussian
//! noise of known σ: the fit must recover the parameters inside its 95 % intervals at the
//! rate the intervals promise, and say when the data cannot separate two of them.

use std::fmt::Write as _;

use atv_calibration::{FreeParameter, Measurements, fit};
use atv_dynamics::StaticSolver;
use atv_vehicle::{Override, PAPER_VEHICLE_JSON, RawVehicle, Vehicle, apply_overrides, parse_raw};

/// xorshift64* and Box–Muller: reproducible normal noise without a dependency.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        (bits as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

fn paper() -> RawVehicle {
    parse_raw(PAPER_VEHICLE_JSON).expect("paper vehicle")
}

fn overrides(list: &[&str]) -> Vec<Override> {
    list.iter().map(|s| s.parse().expect("override")).collect()
}

fn free(list: &[&str]) -> Vec<FreeParameter> {
    list.iter().map(|s| s.parse().expect("free")).collect()
}

const STROKES_MM: [f64; 10] = [-40.0, -30.0, -22.0, -15.0, -8.0, -3.0, 4.0, 9.0, 14.0, 18.0];

/// CSV of η1 (σ 0.01°) and, if `loads`, the rear track load (σ 2 N) at [`STROKES_MM`]
/// from `truth`, with noise of those σ when `noise` is given.
fn synthetic(truth: &[&str], loads: bool, mut noise: Option<&mut Noise>) -> String {
    let raw = apply_overrides(&paper(), &overrides(truth)).expect("overrides");
    let vehicle = Vehicle::try_from(&raw).expect("valid");
    let solver = StaticSolver::new(&vehicle);
    let mut csv = String::from("stroke_change_mm,eta1_deg,eta1_deg_sigma");
    if loads {
        csv.push_str(",units[1].track_load_n,units[1].track_load_n_sigma");
    }
    csv.push('\n');
    for stroke in STROKES_MM {
        let a = solver.solve_common(stroke * 1e-3).expect("stands");
        let mut draw = |sigma: f64| noise.as_deref_mut().map_or(0.0, |n| sigma * n.normal());
        let eta = a.units[0].pitch.to_degrees() + draw(0.01);
        let _ = write!(csv, "{stroke},{eta},0.01");
        if loads {
            let load = a.units[1].track_load + draw(2.0);
            let _ = write!(csv, ",{load},2");
        }
        csv.push('\n');
    }
    csv
}

const TRUTH: [&str; 3] = [
    "units[*].suspension.torsion_stiffness_n_m_per_rad=110",
    "units[*].suspension.static_arm_angle_deg=35",
    "units[1].mass_kg=480",
];
const TRUE_VALUES: [f64; 3] = [110.0, 35.0, 480.0];
const FREE: [&str; 3] = [
    "units[*].suspension.torsion_stiffness_n_m_per_rad=60:250",
    "units[*].suspension.static_arm_angle_deg=20:45",
    "units[1].mass_kg=300:700",
];

#[test]
fn exact_data_give_the_altered_parameters_and_zero_chi_square() {
    let vehicle = Vehicle::try_from(&paper()).expect("valid");
    let data = Measurements::from_csv(&synthetic(&TRUTH, true, None), &vehicle).expect("csv");
    let result = fit(&paper(), &free(&FREE), &data).expect("fit");
    for (p, want) in result.parameters.iter().zip(TRUE_VALUES) {
        assert!(
            (p.value - want).abs() < 1e-4 * want,
            "{}: {} vs {want}",
            p.path,
            p.value
        );
        assert!(p.identifiable && !p.at_bound, "{p:?}");
    }
    assert!(result.chi_square < 1e-6, "χ² {}", result.chi_square);
    assert_eq!(result.dof, 17);
    assert!(
        result.start_chi_square > 1e3,
        "start χ² {}",
        result.start_chi_square
    );
}

/// 40 noisy data sets, 3 parameters each: 120 intervals that each contain the truth with
/// probability 0.95 if the statistics are right. At least 108 (90 %) must; the chance of
/// fewer by bad luck alone is below 0.3 % (binomial, n = 120, p = 0.95). The mean χ² must
/// be near its expectation, dof = 17.
#[test]
fn noisy_data_are_recovered_inside_the_intervals_at_the_stated_rate() {
    let vehicle = Vehicle::try_from(&paper()).expect("valid");
    let mut noise = Noise(0x9e37_79b9_7f4a_7c15);
    let (mut inside, mut total, mut chi) = (0, 0, 0.0);
    let trials = 40;
    for _ in 0..trials {
        let csv = synthetic(&TRUTH, true, Some(&mut noise));
        let data = Measurements::from_csv(&csv, &vehicle).expect("csv");
        let result = fit(&paper(), &free(&FREE), &data).expect("fit");
        chi += result.chi_square;
        for (p, want) in result.parameters.iter().zip(TRUE_VALUES) {
            let [lo, hi] = p.interval.expect("identifiable");
            total += 1;
            inside += usize::from(lo <= want && want <= hi);
        }
    }
    assert_eq!(total, 120);
    assert!(
        inside >= 108,
        "{inside} of {total} intervals hold the truth"
    );
    let mean = chi / trials as f64;
    assert!((12.0..23.0).contains(&mean), "mean χ² {mean}, dof 17");
}

/// Geometry alone cannot tell a stiffer bar from a lighter unit: scaling every mass and
/// every stiffness together (θs held) leaves every angle and height unchanged. With
/// angles only, stiffness and mass of both units are reported not identifiable, and the
/// determined combination is Δk/k − Δm/m.
#[test]
fn stiffness_and_mass_from_angles_alone_are_reported_not_identifiable() {
    let vehicle = Vehicle::try_from(&paper()).expect("valid");
    let truth = [
        "units[*].suspension.torsion_stiffness_n_m_per_rad=110",
        "units[*].mass_kg=450",
    ];
    let data = Measurements::from_csv(&synthetic(&truth, false, None), &vehicle).expect("csv");
    let result = fit(
        &paper(),
        &free(&[
            "units[*].suspension.torsion_stiffness_n_m_per_rad=60:250",
            "units[*].mass_kg=300:700",
        ]),
        &data,
    )
    .expect("fit");
    assert!(
        result
            .parameters
            .iter()
            .all(|p| !p.identifiable && p.std_error.is_none())
    );
    let determined: Vec<_> = result
        .combinations
        .iter()
        .filter(|c| c.determined)
        .collect();
    assert_eq!(determined.len(), 1, "{:?}", result.combinations);
    let c = &determined[0].coefficients;
    assert!(
        (c[0] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-3,
        "{c:?}"
    );
    assert!(
        (c[1] + std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-3,
        "{c:?}"
    );
    // The ratio k/m the data do fix is the true one.
    let ratio = result.parameters[0].value / result.parameters[1].value;
    assert!((ratio - 110.0 / 450.0).abs() < 1e-4 * ratio, "k/m {ratio}");
}

//! The paper's numbers against the model, held by snapshots (fixed precision, reviewed in
//! `git diff`), and `docs/reproduction.md` checked against a fresh rendering, in the manner
//! of rust-analyzer's `ensure_file_contents`.
//!
//! A model change that moves a published number changes a snapshot: run
//! `cargo xtask tables`, review the diff, and say why in the commit.

use std::path::Path;

use atv_report::rows::{Row, Verdict};
use atv_vehicle::Vehicle;

fn rows() -> Vec<Row> {
    atv_report::paper_comparison(&Vehicle::paper()).expect("the comparison computes")
}

fn calibrations() -> Vec<atv_report::calibration::Calibrated> {
    let raw = atv_vehicle::parse_raw(atv_vehicle::PAPER_VEHICLE_JSON).expect("paper vehicle");
    atv_report::calibration::paper_calibration(&raw).expect("the calibration computes")
}

/// The paper calibration: the fitted values and χ² held as numbers, not only as text.
/// The stiffness alone comes out at 0.90 × 123 N·m/rad; with the static arm angle and the
/// masses free too, at 0.936 × 123 (docs/model.md, "The paper, calibrated", found 0.937 by hand) with θs and m all
/// but unchanged. χ² far above its dof: the offsets exceed the printing's rounding, so no
/// fit of these fields explains every row.
#[test]
fn the_paper_calibration() {
    let calibrations = calibrations();
    insta::assert_snapshot!(
        "calibration",
        atv_report::calibration::markdown(&rows(), &calibrations)
    );
    let value = |fit: usize, parameter: usize| calibrations[fit].fit.parameters[parameter].value;
    assert!(
        (value(0, 0) / 123.0 - 0.903).abs() < 0.005,
        "k_t {}",
        value(0, 0)
    );
    let [lo, hi] = calibrations[0].fit.parameters[0]
        .interval
        .expect("k_t alone is identifiable");
    assert!(
        lo < value(0, 0) && value(0, 0) < hi && hi - lo < 0.1,
        "{lo} {hi}"
    );
    assert!(
        (value(2, 0) / 123.0 - 0.936).abs() < 0.005,
        "k_t {}",
        value(2, 0)
    );
    assert!((value(2, 1) - 33.52).abs() < 0.05, "θs {}", value(2, 1));
    assert!((value(2, 2) - 450.0).abs() < 1.0, "m {}", value(2, 2));
    assert!(calibrations.iter().all(|c| c.fit.all_identifiable()));
    assert!(calibrations[0].fit.chi_square > 100.0 * calibrations[0].fit.dof as f64);
    // Adding fields can only lower χ².
    assert!(calibrations[1].fit.chi_square <= calibrations[0].fit.chi_square * (1.0 + 1e-6));
    assert!(calibrations[2].fit.chi_square <= calibrations[1].fit.chi_square * (1.0 + 1e-6));
}

#[test]
fn snapshots_per_section() {
    let rows = rows();
    for (section, group) in atv_report::sections(&rows) {
        let name = section.replace([' ', '.'], "_").to_lowercase();
        insta::assert_snapshot!(
            format!("section_{name}"),
            atv_report::markdown_table(&group)
        );
    }
}

#[test]
fn no_row_claims_more_than_its_tolerance() {
    for row in rows() {
        let (Some(deviation), Some(paper)) = (row.deviation, row.fact.number()) else {
            continue;
        };
        let unit = 10f64.powi(-(row.fact.printed_decimals() as i32));
        match row.verdict {
            Verdict::Reproduced => assert!(
                deviation.abs() <= 0.5 * unit + 1e-9,
                "{}: {deviation}",
                row.fact.id
            ),
            Verdict::Close => assert!(
                deviation.abs() <= (0.002 * paper.abs()).max(2.0 * unit) + 1e-9,
                "{}: {deviation}",
                row.fact.id
            ),
            Verdict::NotReproduced => {}
        }
        if row.verdict != Verdict::Reproduced {
            assert!(
                !row.reason.is_empty() && row.reason != "not analysed yet",
                "{} has no reason",
                row.fact.id
            );
        }
    }
}

#[test]
fn every_fact_is_computed() {
    for row in rows() {
        assert_ne!(
            row.detail.as_deref(),
            Some("not computed"),
            "{} has no model value",
            row.fact.id
        );
        if let Some(model) = row.model {
            assert!(model.is_finite(), "{} is not finite", row.fact.id);
        }
    }
}

#[test]
fn reproduction_document_is_fresh() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/reproduction.md");
    let rows = rows();
    let fresh = atv_report::markdown_calibrated(&rows, &calibrations());
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == fresh,
        "docs/reproduction.md is stale: run `cargo xtask tables` and commit the result"
    );
}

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
    let fresh = atv_report::markdown(&rows());
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == fresh,
        "docs/reproduction.md is stale: run `cargo xtask tables` and commit the result"
    );
}

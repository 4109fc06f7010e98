//! The paper's printed numbers and claims, from `fixtures/paper/*.json`.

use serde::Deserialize;

use crate::ReportError;

/// One printed number or claim of the paper.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fact {
    /// Stable identifier, e.g. `t6.0.5kt.10mm.eta1`.
    pub id: String,
    /// Where in the paper, e.g. `4.3.5 Table 6`.
    pub section: String,
    /// What it is.
    pub quantity: String,
    /// Its unit as printed in reports (empty for counts and claims).
    pub unit: String,
    /// The value as printed (a number with its printed digits, or `true` for a claim).
    pub paper: String,
    /// Decimals to judge it by, where the printed form understates them (e.g. `0`).
    #[serde(default)]
    pub decimals: Option<usize>,
}

impl Fact {
    /// The printed value as a number, `None` for a claim.
    pub fn number(&self) -> Option<f64> {
        self.paper.parse().ok()
    }

    /// Whether this is a claim (true/false) rather than a number.
    pub fn is_claim(&self) -> bool {
        self.paper == "true" || self.paper == "false"
    }

    /// Decimals printed (or set to judge by).
    pub fn printed_decimals(&self) -> usize {
        self.decimals.unwrap_or_else(|| {
            self.paper
                .split_once('.')
                .map_or(0, |(_, fraction)| fraction.len())
        })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FactFile {
    #[allow(dead_code)]
    source: String,
    #[allow(dead_code)]
    note: String,
    facts: Vec<Fact>,
}

/// The fixture files, in paper order.
const FILES: [(&str, &str); 6] = [
    (
        "section-4-2.json",
        include_str!("../../../fixtures/paper/section-4-2.json"),
    ),
    (
        "section-4-3.json",
        include_str!("../../../fixtures/paper/section-4-3.json"),
    ),
    (
        "table-6.json",
        include_str!("../../../fixtures/paper/table-6.json"),
    ),
    (
        "section-5.json",
        include_str!("../../../fixtures/paper/section-5.json"),
    ),
    (
        "table-7.json",
        include_str!("../../../fixtures/paper/table-7.json"),
    ),
    (
        "table-8.json",
        include_str!("../../../fixtures/paper/table-8.json"),
    ),
];

/// Every fact, in paper order.
pub fn paper_facts() -> Result<Vec<Fact>, ReportError> {
    let mut facts = Vec::new();
    for (name, text) in FILES {
        let file: FactFile = serde_json::from_str(text).map_err(|error| ReportError::Fixture {
            file: name.to_string(),
            message: error.to_string(),
        })?;
        facts.extend(file.facts);
    }
    Ok(facts)
}

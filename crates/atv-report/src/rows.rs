//! Paper against model, one row per printed number or claim, with a verdict and, where
//! they differ, the reason.

use std::collections::BTreeMap;

use crate::facts::Fact;
use crate::model::ModelValue;

/// How well the model reproduces a paper value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Verdict {
    /// Agrees to the printed digits (|deviation| ≤ half a unit of the last printed digit),
    /// or the claim holds.
    Reproduced,
    /// Within 0.2 % of the paper value or two units of its last printed digit.
    Close,
    /// Further off, or the claim does not hold.
    NotReproduced,
}

impl Verdict {
    /// Short label for tables.
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::Close => "close",
            Verdict::NotReproduced => "not reproduced",
        }
    }
}

/// The verdict rule, as stated in reports.
pub const VERDICT_RULE: &str = "reproduced: agrees to the printed digits (|model − paper| ≤ half a unit of the last \
printed digit), or the claim holds; close: within 0.2 % of the paper value or two units of its last printed digit; \
not reproduced: anything further, or a claim that does not hold";

/// One comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The fact.
    pub fact: Fact,
    /// The model's value (None for claims).
    pub model: Option<f64>,
    /// Model minus paper (None for claims).
    pub deviation: Option<f64>,
    /// For claims: what the model shows.
    pub detail: Option<String>,
    /// The verdict.
    pub verdict: Verdict,
    /// Why it differs (empty when reproduced).
    pub reason: String,
}

fn verdict(fact: &Fact, model: f64) -> Verdict {
    let Some(paper) = fact.number() else {
        return Verdict::NotReproduced;
    };
    let unit = 10f64.powi(-(fact.printed_decimals() as i32));
    let deviation = (model - paper).abs();
    if !deviation.is_finite() {
        Verdict::NotReproduced
    } else if deviation <= 0.5 * unit + 1e-9 {
        Verdict::Reproduced
    } else if deviation <= (0.002 * paper.abs()).max(2.0 * unit) + 1e-9 {
        Verdict::Close
    } else {
        Verdict::NotReproduced
    }
}

/// Why a value differs, from docs/model.md (paper numbers that do not reproduce) and this project's own findings.
fn reason(id: &str) -> &'static str {
    match id {
        "mech.pitch_down_min" => {
            "digit swap in the paper: it prints −2922.93, the model gives 2992.93"
        }
        "mech.pitch_down_max"
        | "mech.relative_pitch_retraction"
        | "mech.relative_pitch_extension" => {
            "rounding: the paper truncates (47.515 → 47.51, 48.035 → 48.03, 3537.12 → 3537.10)"
        }
        "att.eta2_up" | "att.link_angle_max" | "height.front_sprocket_max" | "height.hitch_max" => {
            "a few hundredths off at full stroke: the paper's sweep grid or rounding; the model solves each stroke exactly"
        }
        "moment.max" | "moment.max_at_eta1" | "unloaded.none_low" | "unloaded.none_high" => {
            "suspension-dependent: with k_t = 123 N·m/rad the model comes out slightly stiff; a single effective \
             0.937 k_t matches these (docs/model.md: paper numbers that do not reproduce), but no physical reason for it is known, so k_t stays as printed"
        }
        "stop.rear_first_up" | "stop.front_last_up" => {
            "the paper's sentence swaps front and rear: in the model the front unit's last arm reaches its stop first, \
             at 7.56° (paper 7.25), and the rear unit's first arm at 12.25° (paper 11.91); the remaining 0.3° is the \
             slightly stiff suspension of docs/model.md (paper numbers that do not reproduce)"
        }
        "stop.front_first_down" => {
            "suspension-dependent: the model is slightly stiff at k_t = 123 (docs/model.md: paper numbers that do not reproduce)"
        }
        "stop.rear_last_down" => {
            "the paper's −9.29° contradicts its own Table 6 (at 1.5 k_t, 20 mm the rear last arm is not on its stop); the \
             model's rear stop comes at about −8.56°"
        }
        "height.rear_sprocket_max" => {
            "the paper's 676.05 is printed for both h_s2max and h_I1max; the model gives 676.02"
        }
        "height.front_idler_max" => "a copy of h_s2max in the paper; the model's h_I1max is 673.43",
        "height.rear_idler_max"
        | "capability.wall"
        | "capability.improvement"
        | "capability.level_sprocket" => {
            "small: the paper's heights come from a coarser sweep (its 592.95 sits 0.14 mm above the model's maximum)"
        }
        id if id.starts_with("t6.") => {
            "where two stops hold the vehicle the pitch is kinematic and reproduces; where it rests on springs the \
             model is slightly stiff (docs/model.md: paper numbers that do not reproduce); the paper's 1.5 k_t / 20 mm angle needs a second stop its own \
             Section 4.3.3 rules out; contact lengths agree within 0.1 % but not to the printed 0.01 mm"
        }
        "t7.phase1.height" | "t7.phase1.eta1" | "t7.phase1.eta2" => {
            "suspension-dependent (phase 1 holds on springs): the model is slightly stiff at k_t = 123 (docs/model.md: paper numbers that do not reproduce)"
        }
        "t7.phase2.height" | "t7.phase4.height" => {
            "the paper's height disagrees with its own angles (which reproduce) by 0.3 / 1 mm"
        }
        "t7.phase3.eta2" => "0.006° over the printed rounding",
        "t8.t2" | "t8.t3" | "t8.t4" => {
            "the model's traction balance gives 7.567 / 7.553 / 7.630 rad/s; the paper's t3/t4 values are not in the \
             order its own attitudes imply"
        }
        "s53.t2" | "s53.total" => {
            "with identical units phases 2 and 4 are the same event in mirror attitudes: the rule that gives t1, t3 \
             and t4 exactly gives t2 = 3.175 s, not 3.02"
        }
        "s51.fa1z_negative_low" | "s51.fa1z_negative_high" => {
            "the model's band is −2.26° < η1 < −0.27°; the paper's −2.41° < η1 < 0 is wider at both ends"
        }
        "s52.up.high" => {
            "the paper's 3.93 lies between the model's quadratic-pressure 3.664 and linear-pressure 3.994 m/s²"
        }
        "s52.up.low" | "s52.down.low" | "s52.down.high" => {
            "a hundredth or two: the paper's plotted sweep step"
        }
        "fig7.claim.quadratic_non_negative" => {
            "false: the quadratic law goes negative just before a wheel unloads and under a heavy end wheel \
             (docs/model.md: contact and driving); the case plotted in Figure 7(b) cannot be identified"
        }
        _ => "not analysed yet",
    }
}

/// Compares every fact with the model.
pub fn compare(facts: &[Fact], model: &BTreeMap<String, ModelValue>) -> Vec<Row> {
    facts
        .iter()
        .map(|fact| {
            let (value, deviation, detail, verdict) = match model.get(&fact.id) {
                Some(ModelValue::Number(value)) => {
                    let deviation = fact.number().map(|paper| value - paper);
                    (Some(*value), deviation, None, verdict(fact, *value))
                }
                Some(ModelValue::Claim { holds, detail }) => {
                    let agrees = (fact.paper == "true") == *holds;
                    let verdict = if agrees {
                        Verdict::Reproduced
                    } else {
                        Verdict::NotReproduced
                    };
                    (None, None, Some(detail.clone()), verdict)
                }
                None => (
                    None,
                    None,
                    Some("not computed".to_string()),
                    Verdict::NotReproduced,
                ),
            };
            Row {
                reason: if verdict == Verdict::Reproduced {
                    String::new()
                } else {
                    reason(&fact.id).to_string()
                },
                fact: fact.clone(),
                model: value,
                deviation,
                detail,
                verdict,
            }
        })
        .collect()
}

/// How many rows have each verdict: (reproduced, close, not reproduced).
pub fn tally(rows: &[Row]) -> (usize, usize, usize) {
    let count = |v: Verdict| rows.iter().filter(|r| r.verdict == v).count();
    (
        count(Verdict::Reproduced),
        count(Verdict::Close),
        count(Verdict::NotReproduced),
    )
}

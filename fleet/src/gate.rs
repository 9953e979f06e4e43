//! The gate: may a candidate replace the production model? Both are
//! scored on the same decision points of held-out sessions that neither
//! trained on, paired point by point, and McNemar's test says whether a
//! difference is more than chance.
//!
//! The metric is *agreement* with the human clerk (`predict::Evaluated::
//! agrees`: both did nothing, or both acted with the same target formation
//! and overlapping words). It stands in for behaviour correctness, which
//! needs ground truth (`truth`) that records from real shops do not carry;
//! the learner never reads `truth`. Exact-action accuracy would not do: it
//! scores each model in its own action space, so a model with fewer
//! classes looks better.

use std::collections::{BTreeMap, BTreeSet};

use hri_policies::predict::Evaluated;
use hri_policies::stats::{McNemar, mcnemar};
use serde::{Deserialize, Serialize};

/// The name of the metric, written into every run record.
pub const METRIC: &str = "agreement";

/// Held-out agreement of one model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// The registry version scored, `None` for a candidate not yet stored.
    pub version: Option<String>,
    /// Decision points judged (with a production model: those both models
    /// were judged on).
    pub points: usize,
    /// Points where the model agrees with what the clerk did. (Older
    /// records called it `exact`; it was agreement there too.)
    #[serde(alias = "exact")]
    pub agreeing: usize,
    /// agreeing / points (0 with no points).
    #[serde(alias = "accuracy")]
    pub agreement: f64,
}

impl Score {
    /// A score with `agreement` computed (0 with no points).
    pub fn new(version: Option<String>, agreeing: usize, points: usize) -> Self {
        let agreement = if points == 0 {
            0.0
        } else {
            agreeing as f64 / points as f64
        };
        Self {
            version,
            points,
            agreeing,
            agreement,
        }
    }
}

/// The gate's settings (`[gate]` of `fleet.toml`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GateRule {
    /// Margin of agreement the candidate may lose before it is held back (with a significant test).
    pub max_drop: f64,
    /// Paired points needed before a candidate may replace production.
    pub min_points: usize,
    /// Significance level of McNemar's test.
    pub alpha: f64,
}

impl Default for GateRule {
    fn default() -> Self {
        let g = hri_shared::config::GateConfig::default();
        Self {
            max_drop: g.max_drop,
            min_points: g.min_points,
            alpha: g.alpha,
        }
    }
}

/// How the held-out sessions production trained on were found.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ProductionTraining {
    /// No production model.
    None,
    /// Listed in production's run record (`data.trained_on`).
    RunRecord,
    /// Not listed (an older run record, or a bundle uploaded by hand):
    /// every session ingested before the bundle was stored may have been.
    IngestedBefore,
    /// Neither: no held-out session could be excluded.
    Unknown,
}

/// Everything the gate decided on, in the run record (`gate`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GateReport {
    /// The metric's name ([`METRIC`]).
    pub metric: String,
    /// The settings the decision used.
    pub rule: GateRule,
    /// Held-out sessions both models were scored on.
    pub sessions: Vec<String>,
    /// Held-out sessions left out because production trained (or may have
    /// trained) on them.
    pub excluded: Vec<String>,
    /// How the sessions production trained on were found.
    pub production_training: ProductionTraining,
    /// McNemar over the paired points: `b` where only the candidate
    /// agrees, `c` where only production does.
    pub test: Option<McNemar>,
    /// The candidate went to the registry and rollout.
    pub promoted: bool,
}

/// The key that pairs a decision point across two models' evaluations.
type PointKey = (usize, usize, bool, u64);

fn key(e: &Evaluated) -> PointKey {
    (
        e.session,
        e.line.index,
        e.line.trigger == hri_shared::eval::Trigger::Yield,
        e.line.t.to_bits(),
    )
}

/// Scores a candidate alone, or both models on the points both were judged
/// on (two models can find different yields, so their point sets may
/// differ), with McNemar's test over the pairs.
pub fn paired(
    candidate: (&str, &[Evaluated]),
    production: Option<(&str, &[Evaluated])>,
) -> (Score, Option<Score>, Option<McNemar>) {
    let (cv, ce) = candidate;
    let Some((pv, pe)) = production else {
        let agreeing = ce.iter().filter(|e| e.agrees).count();
        return (Score::new(Some(cv.into()), agreeing, ce.len()), None, None);
    };
    let prod: BTreeMap<PointKey, bool> = pe.iter().map(|e| (key(e), e.agrees)).collect();
    let (mut n, mut ca, mut pa, mut b, mut c) = (0, 0, 0, 0, 0);
    for e in ce {
        let Some(&p) = prod.get(&key(e)) else {
            continue;
        };
        n += 1;
        ca += usize::from(e.agrees);
        pa += usize::from(p);
        b += usize::from(e.agrees && !p);
        c += usize::from(p && !e.agrees);
    }
    (
        Score::new(Some(cv.into()), ca, n),
        Some(Score::new(Some(pv.into()), pa, n)),
        Some(mcnemar(b, c)),
    )
}

/// The decision and its reason. Without production, the candidate is
/// promoted: there is nothing to compare it with, and the stable partition
/// may hold out no session of a tiny store (canaries still guard its
/// rollout). With production, the candidate needs
/// `min_points` paired points (0: no evidence asked for), and is kept out only when it is worse by
/// more than `max_drop` *and* McNemar's test finds the difference
/// significant at `alpha`: a candidate no different from production is
/// never rejected for being worse.
pub fn decide(
    candidate: &Score,
    production: Option<(&Score, &McNemar)>,
    rule: &GateRule,
) -> (bool, String) {
    let Some((p, t)) = production else {
        return (
            true,
            format!(
                "no production model yet (candidate {METRIC} {:.4} on {} held-out points)",
                candidate.agreement, candidate.points
            ),
        );
    };
    let numbers = format!(
        "candidate {:.4} vs production {:.4} on {} paired points; only candidate agrees {}, only production {}, McNemar p = {:.4}{}",
        candidate.agreement,
        p.agreement,
        candidate.points,
        t.b,
        t.c,
        t.p_value,
        if t.exact { " (exact)" } else { "" }
    );
    if candidate.points < rule.min_points {
        return (
            false,
            format!(
                "too few paired points to replace production ({} < min_points {}): {numbers}",
                candidate.points, rule.min_points
            ),
        );
    }
    let worse = candidate.agreement < p.agreement - rule.max_drop;
    if worse && t.p_value < rule.alpha {
        (
            false,
            format!(
                "candidate worse by more than max_drop {} (p < {}): {numbers}",
                rule.max_drop, rule.alpha
            ),
        )
    } else {
        (
            true,
            format!(
                "candidate not shown worse by more than max_drop {}: {numbers}",
                rule.max_drop
            ),
        )
    }
}

/// Held-out sessions to leave out: those production trained on, when its
/// run record lists them, else those ingested before its bundle was
/// stored (`stored_at`, file times as the store's `ingested_at`).
pub fn excluded(
    held: &[(String, f64)],
    trained_on: Option<&BTreeSet<String>>,
    stored_at: Option<f64>,
) -> (Vec<String>, ProductionTraining) {
    match (trained_on, stored_at) {
        (Some(t), _) => (
            held.iter()
                .filter(|(id, _)| t.contains(id))
                .map(|(id, _)| id.clone())
                .collect(),
            ProductionTraining::RunRecord,
        ),
        (None, Some(at)) => (
            held.iter()
                .filter(|(_, ingested)| *ingested <= at)
                .map(|(id, _)| id.clone())
                .collect(),
            ProductionTraining::IngestedBefore,
        ),
        (None, None) => (Vec::new(), ProductionTraining::Unknown),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test(b: usize, c: usize) -> McNemar {
        mcnemar(b, c)
    }

    #[test]
    fn an_identical_candidate_is_never_rejected_for_being_worse() {
        let rule = GateRule {
            max_drop: 0.0,
            min_points: 10,
            alpha: 0.05,
        };
        for (agree, n) in [(0, 10), (3, 10), (10, 10), (120, 400)] {
            let s = Score::new(None, agree, n);
            let (ok, why) = decide(&s, Some((&s, &test(0, 0))), &rule);
            assert!(ok, "{why}");
        }
    }

    #[test]
    fn a_worse_candidate_needs_significance_and_enough_points() {
        let rule = GateRule {
            max_drop: 0.0,
            min_points: 20,
            alpha: 0.05,
        };
        let p = Score::new(None, 30, 50);
        assert!(decide(&Score::new(None, 5, 5), None, &rule).0);
        assert!(
            decide(&Score::new(None, 0, 0), None, &rule).0,
            "the first model"
        );
        let zero = GateRule {
            min_points: 0,
            ..rule
        };
        let none = Score::new(None, 0, 0);
        assert!(
            decide(&none, Some((&none, &test(0, 0))), &zero).0,
            "min_points 0 asks for no evidence"
        );
        assert!(!decide(&none, Some((&none, &test(0, 0))), &rule).0);
        // 2 points worse out of 50, 1 vs 3 discordant: chance.
        let (ok, why) = decide(&Score::new(None, 28, 50), Some((&p, &test(1, 3))), &rule);
        assert!(ok, "{why}");
        // 10 points worse, 0 vs 10 discordant: p = 0.002.
        let (ok, why) = decide(&Score::new(None, 20, 50), Some((&p, &test(0, 10))), &rule);
        assert!(
            !ok && why.contains("worse") && why.contains("0.4000"),
            "{why}"
        );
        // Allowed drop.
        let loose = GateRule {
            max_drop: 0.25,
            ..rule
        };
        assert!(decide(&Score::new(None, 20, 50), Some((&p, &test(0, 10))), &loose).0);
        // Too few points, even when better.
        let few = Score::new(None, 10, 10);
        let (ok, why) = decide(&few, Some((&Score::new(None, 0, 10), &test(10, 0))), &rule);
        assert!(!ok && why.contains("min_points 20"), "{why}");
    }

    #[test]
    fn exclusion_by_list_or_by_ingest_time() {
        let held = vec![("a".to_owned(), 1.0), ("b".to_owned(), 5.0)];
        let listed: BTreeSet<String> = ["b".to_owned(), "z".to_owned()].into();
        assert_eq!(
            excluded(&held, Some(&listed), Some(10.0)),
            (vec!["b".to_owned()], ProductionTraining::RunRecord)
        );
        assert_eq!(
            excluded(&held, None, Some(2.0)),
            (vec!["a".to_owned()], ProductionTraining::IngestedBefore)
        );
    }
}

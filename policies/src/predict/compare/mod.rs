//! Table 3.1: every predictor trained on the same sessions and judged on
//! the same held-out C-S-C decision points, with intervals and a test
//! against NB-1; one split here, the splits of a cross-validation by
//! visit in [`folds`], the table over them in [`cross_validate`].

mod splits;
mod table;

pub use splits::{folds, split_of};
pub use table::{Attention, Figure, Paired, RowSummary, Table, cross_validate, summarize};

use hri_shared::eval::{EvalLine, Trigger};
use hri_shared::record::Session;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use super::{Evaluated, FitConfig, PredictError, PredictorKind, Progress, Runtime, evaluate, fit};
use crate::actions::HISTORY;
use crate::nn::EpochReport;
use crate::stats::{Proportion, chi_squared};

/// A judge's verdict: (correct, proactive), or `None` without truth.
pub type JudgeFn<'a> = dyn Fn(&EvalLine, &Session) -> Option<(bool, bool)> + 'a;

/// One row of the table.
#[derive(Debug, Clone)]
pub struct Row {
    /// The predictor of this row.
    pub predictor: PredictorKind,
    /// Judged correct at all points.
    pub correct: Proportion,
    /// Judged correct at points after a customer action.
    pub reactive: Proportion,
    /// Judged correct at points after a customer yield.
    pub proactive: Proportion,
    /// The very action the clerk took (mapped into the action space), at all points.
    pub exact: Proportion,
    /// Chi-squared statistic and p-value against NB-1's correctness.
    pub versus_nb1: Option<(f64, f64)>,
    /// Mean attention over the steps (oldest first) at reactive and at
    /// proactive points, for attention models.
    pub attention: Option<([f64; HISTORY], [f64; HISTORY])>,
    /// Training loss per epoch, for networks.
    pub curve: Vec<EpochReport>,
    /// Classes of the action space it was trained on.
    pub classes: usize,
    /// Acting or not, against the clerk.
    pub confusion: Confusion,
    /// Attention of the first judged points (up to 40), oldest step first,
    /// with whether each was proactive: the rows of a fig. 3.8 heatmap.
    pub attention_rows: Vec<([f32; HISTORY], bool)>,
    /// (correct, proactive) of every judged point, in the split's point
    /// order, the same points for every row: what paired tests pair.
    pub verdicts: Vec<(bool, bool)>,
}

/// Acting or not against what the clerk did, and how often acting was
/// judged right: where a predictor's errors come from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Confusion {
    /// Predicted an action where the clerk acted: judged correct / wrong.
    pub act_act_ok: usize,
    /// Predicted an action where the clerk acted, judged wrong.
    pub act_act_wrong: usize,
    /// Predicted an action where the clerk did nothing.
    pub act_none: usize,
    /// Predicted nothing where the clerk acted: acceptable (waiting was fine) / not.
    pub none_act_ok: usize,
    /// Predicted nothing where the clerk acted, and acting was needed.
    pub none_act_wrong: usize,
    /// Both did nothing.
    pub none_none: usize,
}

/// Every predictor trained on one split and judged on the same points.
pub struct Comparison {
    /// One per predictor.
    pub rows: Vec<Row>,
    /// Decision points judged.
    pub points: usize,
    /// Sessions trained on.
    pub train_sessions: usize,
    /// Sessions judged on.
    pub test_sessions: usize,
}

/// Whether the session `id` belongs to the held-out share `share` of the
/// stable partition: the first 8 bytes of SHA-256(id), read as a fraction
/// of 2^64, fall below `share`. It depends on the id alone, so a session is
/// held out in every run or in none however the store grows, and a model
/// trained on one run's training sessions never meets them again as test
/// data in a later run with the same share. (A seeded shuffle of however
/// many sessions exist now, [`split`], moves with every new session.)
pub fn held_out(id: &str, share: f64) -> bool {
    use sha2::{Digest, Sha256};
    let h = Sha256::digest(id.as_bytes());
    let x = u64::from_be_bytes(h[..8].try_into().expect("8 bytes of 32"));
    (x as f64 / 18_446_744_073_709_551_616.0) < share
}

/// Splits session indices into (train, test) with a seeded shuffle: for a
/// one-off comparison (table 3.1). Not for a learner whose store grows:
/// see [`held_out`].
pub fn split(n: usize, test_share: f64, seed: u64) -> (Vec<usize>, Vec<usize>) {
    let mut idx: Vec<usize> = (0..n).collect();
    idx.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    let k =
        ((n as f64 * test_share).round() as usize).clamp(usize::from(n > 1), n.saturating_sub(1));
    let test = idx[..k].to_vec();
    let train = idx[k..].to_vec();
    (train, test)
}

/// Trains each predictor on `train` and judges it on up to `points`
/// decision points of `test` that have a full three-step history, the same
/// points for every predictor.
pub fn compare(
    train: &[Session],
    test: &[Session],
    predictors: &[PredictorKind],
    base: &FitConfig,
    points: usize,
    judge: &JudgeFn<'_>,
    progress: &mut dyn FnMut(PredictorKind, Progress),
) -> Result<Comparison, PredictError> {
    let mut rows: Vec<Row> = Vec::new();
    let mut chosen: Option<Vec<usize>> = None;
    let mut keys: Option<Vec<(usize, usize, Trigger)>> = None;
    for &kind in predictors {
        let mut cfg = base.clone();
        cfg.predictor = kind;
        let mut curve = Vec::new();
        let (manifest, bytes) = fit(train, &cfg, &mut |p| {
            if let Progress::Epoch(e) = &p {
                curve.push((*e).clone());
            }
            progress(kind, p)
        })?;
        let (_, rt) = Runtime::load(&bytes)?;
        let evaluated = evaluate(&rt, test)?;
        let pick = chosen.get_or_insert_with(|| sample(&evaluated, points, base.seed));
        if let Some(first) = keys.as_ref() {
            if *first != point_keys(&evaluated, pick) {
                return Err(PredictError::NoData(format!(
                    "{} reads other decision points than {}: the rows could not be paired",
                    kind.as_str(),
                    predictors[0].as_str()
                )));
            }
        } else {
            keys = Some(point_keys(&evaluated, pick));
        }
        let mut row = score(kind, &evaluated, pick, test, judge);
        row.curve = curve;
        row.classes = manifest.classes;
        rows.push(row);
    }
    if let Some(nb1) = rows
        .iter()
        .find(|r| r.predictor == PredictorKind::Nb1)
        .map(|r| r.correct)
    {
        for r in &mut rows {
            if r.predictor != PredictorKind::Nb1 {
                r.versus_nb1 = Some(chi_squared(r.correct, nb1));
            }
        }
    }
    Ok(Comparison {
        rows,
        points: chosen.map_or(0, |c| c.len()),
        train_sessions: train.len(),
        test_sessions: test.len(),
    })
}

/// (session, index, trigger) of the picked points: the same for every
/// predictor as long as they read turns the same way.
fn point_keys(evaluated: &[Evaluated], pick: &[usize]) -> Vec<(usize, usize, Trigger)> {
    pick.iter()
        .map(|&i| {
            let e = &evaluated[i];
            (e.session, e.line.index, e.line.trigger)
        })
        .collect()
}

/// Points whose history is complete (C-S-C), a seeded sample of them.
fn sample(evaluated: &[Evaluated], points: usize, seed: u64) -> Vec<usize> {
    let mut full: Vec<usize> = (0..evaluated.len())
        .filter(|&i| evaluated[i].line.history.len() == HISTORY)
        .collect();
    full.shuffle(&mut ChaCha8Rng::seed_from_u64(seed ^ 0x5eed));
    full.truncate(points);
    full.sort_unstable();
    full
}

fn score(
    kind: PredictorKind,
    ev: &[Evaluated],
    pick: &[usize],
    test: &[Session],
    judge: &JudgeFn<'_>,
) -> Row {
    let (mut c, mut n, mut rc, mut rn, mut pc, mut pn, mut exact) = (0, 0, 0, 0, 0, 0, 0);
    let mut att = [[0.0; HISTORY]; 2];
    let mut att_n = [0usize; 2];
    let mut has_attention = false;
    let mut confusion = Confusion::default();
    let mut attention_rows = Vec::new();
    let mut verdicts = Vec::new();
    for &i in pick {
        let e = &ev[i];
        exact += usize::from(e.exact);
        let Some((correct, proactive)) = judge(&e.line, &test[e.session]) else {
            continue;
        };
        let proactive = proactive || e.line.trigger == Trigger::Yield;
        let cell = match (e.line.predicted.is_some(), e.line.actual.is_some(), correct) {
            (true, true, true) => &mut confusion.act_act_ok,
            (true, true, false) => &mut confusion.act_act_wrong,
            (true, false, _) => &mut confusion.act_none,
            (false, true, true) => &mut confusion.none_act_ok,
            (false, true, false) => &mut confusion.none_act_wrong,
            (false, false, _) => &mut confusion.none_none,
        };
        *cell += 1;
        verdicts.push((correct, proactive));
        n += 1;
        c += usize::from(correct);
        if proactive {
            pn += 1;
            pc += usize::from(correct);
        } else {
            rn += 1;
            rc += usize::from(correct);
        }
        if let Some(a) = e.line.predicted.as_ref().and_then(|p| p.attention.as_ref()) {
            has_attention = true;
            let k = usize::from(proactive);
            for (s, v) in a.iter().take(HISTORY).enumerate() {
                att[k][s] += *v as f64;
            }
            att_n[k] += 1;
            if attention_rows.len() < 40 {
                attention_rows.push((
                    std::array::from_fn(|s| a.get(s).copied().unwrap_or(0.0)),
                    proactive,
                ));
            }
        }
    }
    let mean = |k: usize| {
        std::array::from_fn(|s| {
            if att_n[k] == 0 {
                0.0
            } else {
                att[k][s] / att_n[k] as f64
            }
        })
    };
    Row {
        predictor: kind,
        correct: Proportion::new(c, n),
        reactive: Proportion::new(rc, rn),
        proactive: Proportion::new(pc, pn),
        exact: Proportion::new(exact, pick.len()),
        versus_nb1: None,
        attention: has_attention.then(|| (mean(0), mean(1))),
        curve: Vec::new(),
        classes: 0,
        confusion,
        attention_rows,
        verdicts,
    }
}

#[cfg(test)]
mod tests {
    use super::held_out;

    #[test]
    fn the_held_out_partition_depends_on_the_id_alone() {
        let ids: Vec<String> = (0..2000).map(|i| format!("store-a/{i:05}")).collect();
        let held: Vec<bool> = ids.iter().map(|id| held_out(id, 0.2)).collect();
        let share = held.iter().filter(|h| **h).count() as f64 / ids.len() as f64;
        assert!((share - 0.2).abs() < 0.03, "share {share}");
        // The same ids in another order, among others: the same verdicts.
        for (id, h) in ids.iter().zip(&held).rev().step_by(7) {
            assert_eq!(held_out(id, 0.2), *h, "{id}");
        }
        // A larger share holds out a superset.
        assert!(ids.iter().all(|id| !held_out(id, 0.2) || held_out(id, 0.5)));
        assert!(ids.iter().all(|id| !held_out(id, 0.0)));
    }
}

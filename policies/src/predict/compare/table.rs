//! Table 3.1 over the splits of a cross-validation by visit: each row's
//! mean over splits with a t interval (how much a figure moves with the
//! split) beside the pooled points with a Wilson interval (how many points
//! it rests on), and paired tests, since every row is judged on the same
//! points of each split.

use hri_shared::record::Session;

use super::splits::{folds, split_of};
use super::{Comparison, Confusion, JudgeFn, Row, compare};
use crate::actions::HISTORY;
use crate::predict::{FitConfig, PredictError, PredictorKind, Progress};
use crate::stats::{McNemar, MeanInterval, Proportion, mcnemar, mean_interval, paired_t};

/// Mean attention per history step at reactive and at proactive points.
pub type Attention = ([f64; HISTORY], [f64; HISTORY]);

/// One share of one row: per split, their mean, and the pooled points.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The share in each split, in fold order.
    pub per_split: Vec<f64>,
    /// Their mean, with its t interval over the splits.
    pub mean: MeanInterval,
    /// Every split's points together.
    pub pooled: Proportion,
}

impl Figure {
    fn of(shares: impl Iterator<Item = Proportion>) -> Self {
        let all: Vec<Proportion> = shares.collect();
        let per_split: Vec<f64> = all.iter().map(|p| p.share).collect();
        let (s, n) = all
            .iter()
            .fold((0, 0), |(s, n), p| (s + p.successes, n + p.trials));
        Self {
            mean: mean_interval(&per_split),
            per_split,
            pooled: Proportion::new(s, n),
        }
    }
}

/// A row tested against another on the same points.
#[derive(Debug, Clone, PartialEq)]
pub struct Paired {
    /// The row tested against.
    pub against: PredictorKind,
    /// McNemar over the pooled points (`b`: this row right, the other
    /// wrong).
    pub mcnemar: McNemar,
    /// This row's correctness minus the other's, per split, with its mean
    /// and t interval, and the paired t test's p-value over the splits.
    pub difference: MeanInterval,
    /// The paired t test's p-value, `None` with fewer than two splits.
    pub t_p_value: Option<f64>,
}

/// One predictor over every split of a cross-validation: a line of table 3.1.
#[derive(Debug, Clone, PartialEq)]
pub struct RowSummary {
    /// The predictor of this row.
    pub predictor: PredictorKind,
    /// Judged correct at all points.
    pub correct: Figure,
    /// Judged correct after a customer action.
    pub reactive: Figure,
    /// Judged correct after a customer yield.
    pub proactive: Figure,
    /// The clerk's very action.
    pub exact: Figure,
    /// Tested against NB-1, the thesis' baseline (`None` for NB-1 itself).
    pub versus_nb1: Option<Paired>,
    /// Classes and training epochs per split.
    pub classes: Vec<usize>,
    /// Training epochs per split (networks; 0 for the others).
    pub epochs: Vec<usize>,
    /// Summed over splits.
    pub confusion: Confusion,
    /// Mean attention (oldest step first) at reactive and proactive
    /// points, averaged over splits, for attention models.
    pub attention: Option<Attention>,
}

/// Table 3.1 by cross-validation: every split's comparison and the rows over them.
pub struct Table {
    /// One comparison per split, in fold order.
    pub splits: Vec<Comparison>,
    /// The seed that dealt the folds and trained the models.
    pub seed: u64,
    /// One per predictor.
    pub rows: Vec<RowSummary>,
    /// The row with the highest pooled correctness, tested against
    /// DNN-3-AM (the runner-up when DNN-3-AM is the best).
    pub best: Option<(PredictorKind, Paired)>,
}

/// Deals `all` into `k` folds by visit (seeded, [`folds`]) and runs
/// [`compare`] on every split: every predictor trained on the other
/// folds and judged on up to `points` C-S-C points of the held-out one.
/// `progress` hears (split, predictor, what fitting reports).
#[allow(clippy::too_many_arguments)]
pub fn cross_validate(
    all: &[Session],
    k: usize,
    seed: u64,
    predictors: &[PredictorKind],
    base: &FitConfig,
    points: usize,
    judge: &JudgeFn<'_>,
    progress: &mut dyn FnMut(usize, PredictorKind, Progress),
) -> Result<Table, PredictError> {
    if all.len() < 2 || k < 2 {
        return Err(PredictError::NoData(format!(
            "{} sessions in {k} splits: a cross-validation needs two of each",
            all.len()
        )));
    }
    let ids: Vec<&str> = all.iter().map(|s| s.header.session.as_str()).collect();
    let fold = folds(&ids, k, seed);
    let k = fold.iter().max().map_or(1, |m| m + 1);
    let mut splits = Vec::with_capacity(k);
    for f in 0..k {
        let (tr, te) = split_of(&fold, f);
        let train: Vec<Session> = tr.iter().map(|&i| all[i].clone()).collect();
        let test: Vec<Session> = te.iter().map(|&i| all[i].clone()).collect();
        splits.push(compare(
            &train,
            &test,
            predictors,
            base,
            points,
            judge,
            &mut |kind, p| progress(f, kind, p),
        )?);
    }
    Ok(summarize(splits, seed))
}

/// The rows over splits that each hold the same predictors in the same
/// order.
pub fn summarize(splits: Vec<Comparison>, seed: u64) -> Table {
    let kinds: Vec<PredictorKind> = splits
        .first()
        .map(|s| s.rows.iter().map(|r| r.predictor).collect())
        .unwrap_or_default();
    let rows_of = |kind: PredictorKind| -> Vec<&Row> {
        splits
            .iter()
            .filter_map(|s| s.rows.iter().find(|r| r.predictor == kind))
            .collect()
    };
    let mut rows: Vec<RowSummary> = kinds
        .iter()
        .map(|&kind| {
            let rs = rows_of(kind);
            let mut confusion = Confusion::default();
            for r in &rs {
                let c = r.confusion;
                confusion.act_act_ok += c.act_act_ok;
                confusion.act_act_wrong += c.act_act_wrong;
                confusion.act_none += c.act_none;
                confusion.none_act_ok += c.none_act_ok;
                confusion.none_act_wrong += c.none_act_wrong;
                confusion.none_none += c.none_none;
            }
            let att: Vec<_> = rs.iter().filter_map(|r| r.attention).collect();
            let attention = (!att.is_empty()).then(|| {
                let n = att.len() as f64;
                let avg = |pick: fn(&Attention) -> [f64; HISTORY]| {
                    std::array::from_fn(|s| att.iter().map(|a| pick(a)[s]).sum::<f64>() / n)
                };
                (avg(|a| a.0), avg(|a| a.1))
            });
            RowSummary {
                predictor: kind,
                correct: Figure::of(rs.iter().map(|r| r.correct)),
                reactive: Figure::of(rs.iter().map(|r| r.reactive)),
                proactive: Figure::of(rs.iter().map(|r| r.proactive)),
                exact: Figure::of(rs.iter().map(|r| r.exact)),
                versus_nb1: None,
                classes: rs.iter().map(|r| r.classes).collect(),
                epochs: rs.iter().map(|r| r.curve.len()).collect(),
                confusion,
                attention,
            }
        })
        .collect();
    let paired = |a: PredictorKind, b: PredictorKind| -> Paired {
        let (ra, rb) = (rows_of(a), rows_of(b));
        let (mut wins, mut losses) = (0, 0);
        for (x, y) in ra.iter().zip(&rb) {
            for (u, v) in x.verdicts.iter().zip(&y.verdicts) {
                wins += usize::from(u.0 && !v.0);
                losses += usize::from(!u.0 && v.0);
            }
        }
        let d: Vec<f64> = ra
            .iter()
            .zip(&rb)
            .map(|(x, y)| x.correct.share - y.correct.share)
            .collect();
        Paired {
            against: b,
            mcnemar: mcnemar(wins, losses),
            difference: mean_interval(&d),
            t_p_value: paired_t(&d),
        }
    };
    if kinds.contains(&PredictorKind::Nb1) {
        for r in &mut rows {
            if r.predictor != PredictorKind::Nb1 {
                r.versus_nb1 = Some(paired(r.predictor, PredictorKind::Nb1));
            }
        }
    }
    let am = PredictorKind::Dnn3Am;
    let best = rows
        .iter()
        .fold(None::<&RowSummary>, |b, r| match b {
            Some(b) if b.correct.pooled.share >= r.correct.pooled.share => Some(b),
            _ => Some(r),
        })
        .map(|r| r.predictor);
    let best = best.and_then(|b| {
        if !kinds.contains(&am) {
            return None;
        }
        if b != am {
            return Some((b, paired(b, am)));
        }
        // DNN-3-AM leads: against the runner-up.
        let second = rows.iter().filter(|r| r.predictor != am).fold(
            None::<&RowSummary>,
            |s, r| match s {
                Some(s) if s.correct.pooled.share >= r.correct.pooled.share => Some(s),
                _ => Some(r),
            },
        )?;
        Some((am, paired(am, second.predictor)))
    });
    Table {
        splits,
        seed,
        rows,
        best,
    }
}

impl Table {
    /// The table as Markdown, thesis figures beside ours.
    pub fn to_markdown(&self) -> String {
        use std::fmt::Write;
        let thesis = |k: PredictorKind| match k {
            PredictorKind::Nb1 => "56.2 %",
            PredictorKind::Nb3 => "39.0 %",
            PredictorKind::Dnn1 => "60.2 %",
            PredictorKind::Dnn3 => "61.8 %",
            PredictorKind::Dnn3Am => "62.4 %",
            _ => "-",
        };
        let mean = |f: &Figure| match (f.mean.low, f.mean.high) {
            (Some(l), Some(h)) => format!(
                "{:.1} % [{:.1}, {:.1}]",
                100.0 * f.mean.mean,
                100.0 * l,
                100.0 * h
            ),
            _ => format!("{:.1} %", 100.0 * f.mean.mean),
        };
        let pooled = |p: &Proportion| {
            format!(
                "{:.1} % [{:.1}, {:.1}] (n={})",
                100.0 * p.share,
                100.0 * p.low,
                100.0 * p.high,
                p.trials
            )
        };
        let paired = |p: &Paired| {
            let d = &p.difference;
            let ci = match (d.low, d.high) {
                (Some(l), Some(h)) => format!(" [{:+.1}, {:+.1}]", 100.0 * l, 100.0 * h),
                _ => String::new(),
            };
            format!(
                "{:+.1}{ci}; McNemar {}/{}, p {:.3}",
                100.0 * d.mean,
                p.mcnemar.b,
                p.mcnemar.c,
                p.mcnemar.p_value
            )
        };
        let first = self.splits.first();
        let mut t = String::new();
        let _ = writeln!(
            t,
            "Behaviour correctness on held-out C-S-C decision points, {} splits by visit (seed {}; {} training / {} test sessions in the first). \
             Mean over splits with its 95 % t interval; pooled points with their 95 % Wilson interval. \
             Paired against NB-1: the mean per-split difference (points) with its t interval, and McNemar on the pooled points (won/lost).\n",
            self.splits.len(),
            self.seed,
            first.map_or(0, |s| s.train_sessions),
            first.map_or(0, |s| s.test_sessions),
        );
        let _ = writeln!(
            t,
            "| predictor | correct (mean of splits) | correct (pooled) | reactive | proactive | exact action | vs NB-1 | thesis |"
        );
        let _ = writeln!(t, "|---|---|---|---|---|---|---|---|");
        for r in &self.rows {
            let _ = writeln!(
                t,
                "| {} | {} | {} | {} | {} | {:.1} % | {} | {} |",
                r.predictor.as_str(),
                mean(&r.correct),
                pooled(&r.correct.pooled),
                mean(&r.reactive),
                mean(&r.proactive),
                100.0 * r.exact.mean.mean,
                r.versus_nb1.as_ref().map_or("-".to_owned(), paired),
                thesis(r.predictor)
            );
        }
        if let Some((best, p)) = &self.best {
            let _ = writeln!(
                t,
                "\nBest row: {} (pooled); against {}: {} points.",
                best.as_str(),
                p.against.as_str(),
                paired(p)
            );
        }
        let _ = writeln!(
            t,
            "\nPer split (correct %; reactive and proactive points of the pooled columns: {}):\n",
            self.rows.first().map_or(String::new(), |r| format!(
                "{} / {}",
                r.reactive.pooled.trials, r.proactive.pooled.trials
            ))
        );
        let _ = write!(t, "| predictor |");
        for k in 0..self.splits.len() {
            let _ = write!(t, " {} |", k + 1);
        }
        let _ = writeln!(t, " classes | epochs |");
        let _ = writeln!(t, "|---|{}---|---|", "---|".repeat(self.splits.len()));
        for r in &self.rows {
            let _ = write!(t, "| {} |", r.predictor.as_str());
            for s in &r.correct.per_split {
                let _ = write!(t, " {:.1} |", 100.0 * s);
            }
            let list = |v: &[usize]| {
                v.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let _ = writeln!(t, " {} | {} |", list(&r.classes), list(&r.epochs));
        }
        let _ = writeln!(
            t,
            "\nWhere the errors are, all splits (predicted / clerk did; `ok` = judged acceptable):\n\n| predictor | act / act ok | act / act wrong | act / nothing | nothing / act ok | nothing / act wrong | nothing / nothing |\n|---|---|---|---|---|---|---|"
        );
        for r in &self.rows {
            let c = r.confusion;
            let _ = writeln!(
                t,
                "| {} | {} | {} | {} | {} | {} | {} |",
                r.predictor.as_str(),
                c.act_act_ok,
                c.act_act_wrong,
                c.act_none,
                c.none_act_ok,
                c.none_act_wrong,
                c.none_none
            );
        }
        for r in &self.rows {
            if let Some((re, pro)) = r.attention {
                let _ = writeln!(
                    t,
                    "\nMean attention of {} over (t-3, t-2, t-1): reactive {:.2} / {:.2} / {:.2}, proactive {:.2} / {:.2} / {:.2}",
                    r.predictor.as_str(),
                    re[0],
                    re[1],
                    re[2],
                    pro[0],
                    pro[1],
                    pro[2]
                );
            }
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row whose verdicts are given: `right[i]` for point i.
    fn row(kind: PredictorKind, right: &[bool]) -> Row {
        let c = right.iter().filter(|r| **r).count();
        Row {
            predictor: kind,
            correct: Proportion::new(c, right.len()),
            reactive: Proportion::new(c, right.len()),
            proactive: Proportion::new(0, 0),
            exact: Proportion::new(0, right.len()),
            versus_nb1: None,
            attention: None,
            curve: Vec::new(),
            classes: 3,
            confusion: Confusion::default(),
            attention_rows: Vec::new(),
            verdicts: right.iter().map(|&r| (r, false)).collect(),
        }
    }

    fn split(rows: Vec<Row>) -> Comparison {
        Comparison {
            rows,
            points: 10,
            train_sessions: 8,
            test_sessions: 2,
        }
    }

    #[test]
    fn pooled_mean_and_paired_figures_over_splits() {
        let t = |n: usize| -> Vec<bool> { (0..10).map(|i| i < n).collect() };
        // NB-1 right on 4, 5, 6 of 10; DNN-3-AM on 7, 7, 8 (a superset of
        // NB-1's points each time); nn on exactly NB-1's points.
        let splits = vec![
            split(vec![
                row(PredictorKind::Nb1, &t(4)),
                row(PredictorKind::Dnn3Am, &t(7)),
                row(PredictorKind::Nn, &t(4)),
            ]),
            split(vec![
                row(PredictorKind::Nb1, &t(5)),
                row(PredictorKind::Dnn3Am, &t(7)),
                row(PredictorKind::Nn, &t(5)),
            ]),
            split(vec![
                row(PredictorKind::Nb1, &t(6)),
                row(PredictorKind::Dnn3Am, &t(8)),
                row(PredictorKind::Nn, &t(6)),
            ]),
        ];
        let table = summarize(splits, 1);
        let am = &table.rows[1];
        assert_eq!(am.correct.pooled.successes, 22);
        assert_eq!(am.correct.pooled.trials, 30);
        assert!((am.correct.mean.mean - 22.0 / 30.0).abs() < 1e-12);
        let vs = am.versus_nb1.as_ref().expect("paired with NB-1");
        // Won 3 + 2 + 2 points, lost none.
        assert_eq!((vs.mcnemar.b, vs.mcnemar.c), (7, 0));
        assert!(vs.mcnemar.p_value < 0.05, "{vs:?}");
        assert!((vs.difference.mean - 0.7 / 3.0).abs() < 1e-12);
        // The same points as NB-1: no evidence at all.
        let nn = table.rows[2].versus_nb1.as_ref().expect("paired");
        assert_eq!(
            (nn.mcnemar.b, nn.mcnemar.c, nn.mcnemar.p_value),
            (0, 0, 1.0)
        );
        assert_eq!(nn.t_p_value, Some(1.0));
        assert!(table.rows[0].versus_nb1.is_none());
        // DNN-3-AM leads, so it is tested against the runner-up.
        let (best, p) = table.best.as_ref().expect("a best row");
        assert_eq!(*best, PredictorKind::Dnn3Am);
        assert_eq!(p.against, PredictorKind::Nb1);
        let md = table.to_markdown();
        assert!(md.contains("| dnn-3-am | 73.3 % ["), "{md}");
    }
}

//! Stage 2 of [`super::fit`], the fit's second pass over its sessions:
//! each session's decision points with the clerk's responses as robot
//! actions, and their encoded rows, made while that session alone is
//! held. What the later stages read of a session (its speech) the first
//! pass kept in [`Utterances`], so after this pass no session is needed:
//! at a fleet's 20,000 visits the records held at once were the largest
//! part of the learner's memory after the rows.

use std::collections::BTreeMap;

use super::fit::{Example, Examples};
use super::fit_config::FitConfig;
use super::rows::StepRows;
use super::source::{SessionSource, Utterances};
use super::space::{FormationKey, SpeechCluster, target_formation};
use super::{ActionSpace, Encoder, PredictError, RobotAction};
use crate::actions::{self, DelayTable, Response, TurnModel};

/// Stage 2: every decision point with the clerk's response as a robot
/// action (speech cluster, target formation), the action space those
/// responses span, the delay table, and the points' rows (see
/// [`StepRows`]), one session read at a time from `source`.
pub(super) fn read(
    source: &dyn SessionSource,
    utterances: &Utterances,
    cfg: &FitConfig,
    threshold: f64,
    clusters: Vec<SpeechCluster>,
    cluster_of: &BTreeMap<(usize, usize), u32>,
    encoder: &Encoder,
) -> Result<(Examples, StepRows), PredictError> {
    let turn = if cfg.yields {
        TurnModel::Yields
    } else {
        TurnModel::Pairs
    };
    let mut rows = StepRows::new(encoder, cfg.predictor.steps());
    let mut sets = Vec::with_capacity(utterances.sessions());
    let mut examples = Vec::new();
    source.for_each(&mut |s| {
        let si = sets.len();
        let (steps, dps) = actions::decision_points(&s, turn, threshold);
        let from = examples.len();
        for dp in &dps {
            let (action, delay) = match dp.response {
                Response::NoAction => (None, 0.0),
                Response::Clerk { first, last, delay } => {
                    let cluster = (first..=last)
                        .find_map(|i| cluster_of.get(&(si, i)))
                        .copied()
                        .filter(|&c| clusters[c as usize].speakable);
                    let target = FormationKey::from(&target_formation(&s, last));
                    (Some(RobotAction { cluster, target }), delay)
                }
            };
            examples.push(Example {
                session: si,
                dp: dp.clone(),
                action,
                delay,
            });
        }
        rows.push_session(&s, si, &steps, &examples[from..], encoder, cluster_of);
        sets.push((steps, dps));
    })?;
    if sets.len() != utterances.sessions() {
        return Err(PredictError::Source(format!(
            "the source gave {} sessions, then {}",
            utterances.sessions(),
            sets.len()
        )));
    }
    if examples.is_empty() {
        return Err(PredictError::NoData("no decision points".into()));
    }
    let mut clusters = clusters;
    super::wordings::contexts(utterances, &sets, &examples, cluster_of, &mut clusters, cfg);
    let space =
        ActionSpace::from_actions(clusters, examples.iter().filter_map(|e| e.action.clone()));
    let labels: Vec<u32> = examples
        .iter()
        .map(|e| {
            e.action
                .as_ref()
                .and_then(|a| space.class_of(a))
                .unwrap_or(0)
        })
        .collect();
    let delays = DelayTable::fit(
        labels
            .iter()
            .zip(&examples)
            .filter(|(l, _)| **l > 0)
            .map(|(l, e)| (*l, e.delay)),
    );
    rows.finish(labels.clone());
    Ok((
        Examples {
            sets,
            examples,
            space,
            labels,
            delays,
        },
        rows,
    ))
}

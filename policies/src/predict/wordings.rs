//! Part of stage 2 of the fit: what each speech cluster says where, as an
//! answer and after a yield, at each product, checked against the shop's
//! vocabulary, and whether it is a fact, an opener or a closer.

use std::collections::BTreeMap;

use super::fit::Example;
use super::fit_config::FitConfig;
use super::source::Utterances;
use super::space::{ProductWording, SourceRef, SpeechCluster, Wording};
use crate::actions::{DecisionPoint, Response, Step, StepKind};
use crate::text::{Vocabulary, wording, wording_in};

/// Part of stage 2: each cluster's wording as an answer and after a
/// yield (see [`wording_in`]), the same at each product, its typical
/// checked against the catalog's vocabulary, and whether it is a fact
/// (clerks seldom say it twice in a visit). Reads the clerk's speech from
/// the fit's first pass and the products from the examples' targets, so
/// no session is held here.
pub(super) fn contexts(
    utterances: &Utterances,
    sets: &[(Vec<Step>, Vec<DecisionPoint>)],
    examples: &[Example],
    cluster_of: &BTreeMap<(usize, usize), u32>,
    clusters: &mut [SpeechCluster],
    cfg: &FitConfig,
) {
    let corpus: Vec<&str> = cluster_of
        .keys()
        .filter_map(|&(si, ai)| utterances.clerk_speech(si, ai))
        .collect();
    let vocab = Vocabulary::new(cfg.vocabulary.iter().cloned(), &corpus);
    // (cluster, after a yield) -> the members said in that context.
    let mut by_context: BTreeMap<(u32, bool), Vec<(usize, usize)>> = BTreeMap::new();
    // (cluster, product, after a yield) -> the members said there.
    let mut by_product: BTreeMap<(u32, String, bool), Vec<(usize, usize)>> = BTreeMap::new();
    for e in examples {
        let (si, dp) = (e.session, &e.dp);
        let steps = &sets[si].0;
        let Response::Clerk { first, last, .. } = dp.response else {
            continue;
        };
        let after_yield = matches!(steps[dp.trigger].kind, StepKind::Yield { .. });
        if let Some((ai, &c)) =
            (first..=last).find_map(|i| cluster_of.get(&(si, i)).map(|c| (i, c)))
        {
            by_context
                .entry((c, after_yield))
                .or_default()
                .push((si, ai));
            // A clerk response's target is its last action's target formation.
            let product = e.action.as_ref().and_then(|a| a.target.target.clone());
            if let Some(p) = product {
                by_product
                    .entry((c, p, after_yield))
                    .or_default()
                    .push((si, ai));
            }
        }
    }
    let text = |(si, ai): (usize, usize)| -> &str { utterances.clerk_speech(si, ai).unwrap_or("") };
    let source = |(si, ai): (usize, usize)| SourceRef {
        session: utterances.session_ids[si].clone(),
        index: ai,
    };
    let pick_all = |refs: &[(usize, usize)]| -> Option<Wording> {
        let texts: Vec<&str> = refs.iter().map(|&r| text(r)).collect();
        wording(&texts, &vocab).map(|k| Wording {
            text: texts[k].to_owned(),
            source: source(refs[k]),
        })
    };
    // Members per cluster, for the wordings, the typical and the facts.
    let mut members: Vec<Vec<(usize, usize)>> = vec![Vec::new(); clusters.len()];
    for (&r, &c) in cluster_of {
        members[c as usize].push(r);
    }
    let pick = |c: u32, refs: &[(usize, usize)]| -> Option<Wording> {
        let all = &members[c as usize];
        let texts: Vec<&str> = all.iter().map(|&r| text(r)).collect();
        let context: Vec<usize> = all
            .iter()
            .enumerate()
            .filter(|(_, r)| refs.contains(r))
            .map(|(i, _)| i)
            .collect();
        wording_in(&texts, &context, &vocab).map(|k| Wording {
            text: texts[k].to_owned(),
            source: source(all[k]),
        })
    };
    for ((c, after_yield), refs) in &by_context {
        let w = pick(*c, refs);
        let k = &mut clusters[*c as usize];
        if *after_yield {
            k.on_yield = w;
        } else {
            k.on_customer = w;
        }
    }
    for ((c, product, after_yield), refs) in &by_product {
        let w = pick(*c, refs);
        let k = &mut clusters[*c as usize];
        // Sorted by product: the map iterates in (cluster, product) order.
        if k.by_product.last().is_none_or(|l| &l.product != product) {
            k.by_product.push(ProductWording {
                product: product.clone(),
                on_customer: None,
                on_yield: None,
            });
        }
        if let Some(l) = k.by_product.last_mut() {
            if *after_yield {
                l.on_yield = w;
            } else {
                l.on_customer = w;
            }
        }
    }
    // Which members were the first thing the clerk said on its own
    // initiative at their product in their visit (cluster_of iterates in
    // (session, action) order): the share of them among all members said
    // at a product marks a cluster that presents one (see
    // `SpeechCluster::opens`).
    let own = own_initiative(utterances, sets);
    let mut seen: std::collections::BTreeSet<(usize, String)> = Default::default();
    let mut opened = vec![(0usize, 0usize); clusters.len()];
    for (&(si, ai), &c) in cluster_of {
        let at = utterances.clerk_at(si, ai);
        if let Some(p) = at.and_then(|k| utterances.clerk_product(k)) {
            let p = p.to_owned();
            let o = &mut opened[c as usize];
            o.1 += 1;
            if own.contains(&(si, ai)) {
                o.0 += usize::from(seen.insert((si, p)));
            }
        }
    }
    // Which members were the last clerk utterance of their visit.
    let mut last: BTreeMap<usize, usize> = BTreeMap::new();
    for &(si, ai) in cluster_of.keys() {
        last.insert(si, ai);
    }
    let mut closed = vec![(0usize, 0usize); clusters.len()];
    for (&(si, ai), &c) in cluster_of {
        let o = &mut closed[c as usize];
        o.1 += 1;
        o.0 += usize::from(last.get(&si) == Some(&ai));
    }
    for (k, (end, all)) in clusters.iter_mut().zip(closed) {
        k.closes = if all == 0 {
            0.0
        } else {
            end as f32 / all as f32
        };
    }
    for (k, (first, at)) in clusters.iter_mut().zip(opened) {
        k.opens = if at == 0 {
            1.0
        } else {
            share_lower_bound(first, at)
        };
    }
    for (k, refs) in clusters.iter_mut().zip(&members) {
        // The core's typical stays unless it is a likely misrecognition.
        if vocab.suspect(&k.typical)
            && let Some(w) = pick_all(refs)
        {
            k.typical = w.text;
            k.source = w.source;
        }
        let mut per_session: BTreeMap<usize, usize> = BTreeMap::new();
        for &(si, _) in refs {
            *per_session.entry(si).or_default() += 1;
        }
        let once = per_session.len() as f64;
        let twice = per_session.values().filter(|&&n| n > 1).count() as f64;
        k.fact = k.speakable && once > 0.0 && twice <= cfg.fact_repeat_share * once;
    }
}

/// The clerk actions said on the clerk's own initiative: the answers of
/// decision points whose trigger is a yield or a customer's move without
/// words, not a customer's utterance. Which act presents a product shows
/// only there: after a question, the first thing said at a product is
/// its answer, and a greeting comes first where the customer walks in.
fn own_initiative(
    utterances: &Utterances,
    sets: &[(Vec<Step>, Vec<DecisionPoint>)],
) -> std::collections::BTreeSet<(usize, usize)> {
    let mut own = std::collections::BTreeSet::new();
    for (si, (steps, dps)) in sets.iter().enumerate() {
        for dp in dps {
            let Response::Clerk { first, .. } = dp.response else {
                continue;
            };
            let unprompted = match steps[dp.trigger].kind {
                StepKind::Yield { .. } => true,
                StepKind::Action(i) => utterances.speech(si, i).is_none(),
            };
            if unprompted {
                own.insert((si, first));
            }
        }
    }
    own
}

/// The lower end of the 95 % Wilson interval of a share `k` of `n`: a
/// cluster of few members that came first a few times by chance (an
/// invitation to try, said where a presentation was skipped) is not taken
/// for one that presents, while one said first at nearly every product
/// is, at any size of data.
fn share_lower_bound(k: usize, n: usize) -> f32 {
    const Z: f64 = 1.96;
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z * Z;
    let centre = p + z2 / (2.0 * n);
    let spread = Z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - spread) / (1.0 + z2 / n)).max(0.0) as f32
}

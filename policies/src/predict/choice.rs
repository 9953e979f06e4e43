//! The decode rules that turn class probabilities into one choice given
//! the session memory: the plain and the factored argmax, with facts
//! already said taken out, and the tests of a memory (a visit closed, a
//! product not yet presented) the runtime's choice consults.

use super::NO_ACTION;
use super::memory::Memory;

/// The argmax over classes, facts the session has taken out.
pub fn plain_choice(space: &super::ActionSpace, probs: &[f32], memory: &Memory) -> (u32, f32) {
    let mut best = (NO_ACTION, f32::NEG_INFINITY);
    for (c, &p) in probs.iter().enumerate() {
        if !repeats(space, c as u32, memory) && p > best.1 {
            best = (c as u32, p);
        }
    }
    if best.1.is_finite() {
        best
    } else {
        (NO_ACTION, 0.0)
    }
}

/// A cluster whose members ended their visit at least this share of the
/// times closes it (see [`super::SpeechCluster::closes`]).
pub const CLOSER: f32 = 0.5;

/// Whether the session memory holds a cluster that closes visits.
pub(super) fn closed(space: &super::ActionSpace, memory: &Memory) -> bool {
    memory.clusters().any(|k| {
        space
            .clusters
            .get(k as usize)
            .is_some_and(|x| x.closes >= CLOSER)
    })
}

/// A cluster said first at a product at least this share of the times
/// presents it (see [`super::SpeechCluster::opens`]).
pub const OPENER: f32 = 0.5;

/// Whether class `c` would describe a product nothing in the session has
/// presented (no cluster that comes first at a product was said about
/// it), in a cluster that seldom comes first.
pub(super) fn unintroduced(space: &super::ActionSpace, c: u32, memory: &Memory) -> bool {
    let opens = |k: u32| {
        space
            .clusters
            .get(k as usize)
            .is_some_and(|x| x.opens >= OPENER)
    };
    space.action(c).is_some_and(|a| {
        let product = a.target.target.as_deref();
        a.cluster
            .is_some_and(|k| !opens(k) && product.is_some_and(|p| !memory.said_at(p, opens)))
    })
}

/// Whether class `c` presents its product: a cluster that comes first,
/// on the clerk's own initiative, at a product
/// ([`super::SpeechCluster::opens`]).
fn presents(space: &super::ActionSpace, c: u32) -> Option<&str> {
    let a = space.action(c)?;
    let k = space.clusters.get(a.cluster? as usize)?;
    (k.opens >= OPENER).then_some(a.target.target.as_deref()?)
}

/// Presenting before describing, on the robot's own initiative: the
/// share of every class that would describe a product the visit has not
/// presented ([`unintroduced`]) goes to the classes that present that
/// product, in proportion to their own share (evenly when the net gave
/// them none). The net's wish to speak about the product at hand is
/// kept and only what is said changes: taking those classes out alone
/// left the robot silent where presenting was due. A product no class
/// presents keeps nothing of it. Returns the share moved.
pub fn present_first(space: &super::ActionSpace, probs: &mut [f32], memory: &Memory) -> f32 {
    let mut freed: std::collections::BTreeMap<String, f32> = Default::default();
    for (c, v) in probs.iter_mut().enumerate() {
        if unintroduced(space, c as u32, memory) {
            let product = space.action(c as u32).and_then(|a| a.target.target.clone());
            if let Some(p) = product {
                *freed.entry(p).or_default() += v.max(0.0);
            }
            *v = 0.0;
        }
    }
    let mut moved = 0.0;
    for (product, share) in freed {
        let to: Vec<usize> = (0..probs.len())
            .filter(|&c| presents(space, c as u32) == Some(product.as_str()))
            .collect();
        if to.is_empty() || share <= 0.0 {
            continue;
        }
        let total: f32 = to.iter().map(|&c| probs[c].max(0.0)).sum();
        for &c in &to {
            probs[c] = probs[c].max(0.0)
                + if total > 0.0 {
                    share * probs[c].max(0.0) / total
                } else {
                    share / to.len() as f32
                };
        }
        moved += share;
    }
    moved
}

/// Whether class `c` says something (a speech cluster, with or without a
/// move): the classes a repeat's damped share goes back to.
pub fn speaks(space: &super::ActionSpace, c: u32) -> bool {
    space.action(c).is_some_and(|a| a.cluster.is_some())
}

/// Whether class `c` would say a fact the session has about the product
/// of its target formation (clusters group one fact across products: "it
/// weighs 302 grams" at one camera and "304 grams" at the next are one
/// cluster, and saying it at the next camera tells something new); a
/// fact said or to be said at no product is about the one at hand
/// ([`Memory::said_near`]).
pub fn repeats(space: &super::ActionSpace, c: u32, memory: &Memory) -> bool {
    space.action(c).is_some_and(|a| {
        a.cluster.is_some_and(|k| {
            space.clusters.get(k as usize).is_some_and(|x| x.fact)
                && memory.said_near(k, a.target.target.as_deref())
        })
    })
}

/// The factored decision: what to do is chosen before where to stand.
/// The candidates are waiting, moving without a word (the total of the
/// move-only classes) and each speech cluster (its total over target
/// formations); the likeliest wins, then the best formation inside it.
/// Speech spreads its probability over many (cluster x formation)
/// classes while "no action" is one, so the plain argmax stays silent
/// where speaking is the likelier kind of act. Facts the session already
/// has about a class's product are taken out first. Returns the class and its probability.
pub fn factored_choice(space: &super::ActionSpace, probs: &[f32], memory: &Memory) -> (u32, f32) {
    let p: Vec<f32> = probs
        .iter()
        .enumerate()
        .map(|(c, &p)| {
            let repeat = repeats(space, c as u32, memory);
            if repeat || !p.is_finite() {
                0.0
            } else {
                p.max(0.0)
            }
        })
        .collect();
    let Some(&wait) = p.first() else {
        return (NO_ACTION, 0.0);
    };
    let mut moving = 0f32;
    let mut per_cluster: std::collections::BTreeMap<u32, f32> = Default::default();
    for (c, &pc) in p.iter().enumerate().skip(1) {
        match space.action(c as u32).and_then(|a| a.cluster) {
            None => moving += pc,
            Some(k) => *per_cluster.entry(k).or_default() += pc,
        }
    }
    let best_of = |keep: &dyn Fn(Option<u32>) -> bool| {
        p.iter()
            .enumerate()
            .skip(1)
            .filter(|(c, _)| keep(space.action(*c as u32).and_then(|a| a.cluster)))
            .fold(None, |best: Option<(usize, f32)>, (c, &pc)| match best {
                Some((_, b)) if b >= pc => best,
                _ => Some((c, pc)),
            })
    };
    let cluster = per_cluster
        .iter()
        .fold(None, |best: Option<(u32, f32)>, (&k, &t)| match best {
            Some((_, b)) if b >= t => best,
            _ => Some((k, t)),
        });
    let best_speech = cluster.map_or(0.0, |(_, t)| t);
    let pick = if wait >= moving && wait >= best_speech {
        None
    } else if best_speech >= moving {
        let cluster = cluster.map(|(k, _)| k);
        best_of(&|c| c.is_some() && c == cluster)
    } else {
        best_of(&|c| c.is_none())
    };
    match pick {
        Some((c, pc)) => (c as u32, pc),
        None => (NO_ACTION, wait),
    }
}

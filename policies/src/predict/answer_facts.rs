//! One fact across products: speech clusters grouped by the words their
//! members share once the words that belong to one product are set aside.
//!
//! A clerk's answer names the camera at hand and its value ("the canon
//! weighs 302 grams", "the sony is 1200 dollars"), so the clustering,
//! which groups by meaning, makes one cluster per fact and product, and
//! their centroids are no closer than two facts about one product. The
//! customer's words ("how heavy is it", "what does it cost") tell the
//! fact and never the product, which the robot knows from where the
//! customer stands. Grouping clusters on the words that are said at every
//! product ("weighs", "grams", "price", "dollars") gives the answer model
//! labels it can tell from the question. Which words belong to one
//! product is learned from the data: a word whose utterances are said,
//! by their target formation, at one product far more than the replies
//! overall are.

use std::collections::BTreeMap;

use super::fit::Examples;
use super::source::Utterances;
use crate::actions::Response;
use crate::text::stems;

/// A word whose occurrences fall at one product with at least this share
/// belongs to that product.
const PRODUCT_SHARE: f32 = 0.7;

/// Occurrences (at known products) below which a word's product is not judged.
const MIN_SEEN: f32 = 3.0;

/// What a cluster states, without the product it states it about.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct FactVector {
    /// Sparse (word, weight), unit length.
    words: Vec<(usize, f32)>,
    /// The product most of its members were said at, when most were.
    product: Option<String>,
}

/// Every speech cluster's fact vector: its members' words, less the
/// words of one product, weighted by how few clusters use them (unit
/// length; empty for a cluster with no member said at a product).
pub(super) fn fact_vectors(utterances: &Utterances, ex: &Examples) -> Vec<FactVector> {
    let n = ex.space.clusters.len();
    // Member utterances per cluster, with their product.
    let mut members: Vec<Vec<(Vec<String>, Option<&str>)>> = vec![Vec::new(); n];
    for e in &ex.examples {
        let Some(a) = &e.action else { continue };
        let Some(c) = a.cluster else { continue };
        let Response::Clerk { first, last, .. } = e.dp.response else {
            continue;
        };
        let Some(text) = (first..=last).find_map(|j| utterances.clerk_speech(e.session, j)) else {
            continue;
        };
        if let Some(m) = members.get_mut(c as usize) {
            m.push((stems(text), a.target.target.as_deref()));
        }
    }
    // Per word: occurrences at each product.
    let mut at: BTreeMap<&str, BTreeMap<&str, f32>> = BTreeMap::new();
    for m in &members {
        for (ws, p) in m {
            let Some(p) = p else { continue };
            for w in ws {
                *at.entry(w.as_str()).or_default().entry(p).or_default() += 1.0;
            }
        }
    }
    let of_one_product = |w: &str| {
        at.get(w).is_some_and(|by| {
            let total: f32 = by.values().sum();
            let top = by.values().copied().fold(0.0, f32::max);
            total >= MIN_SEEN && top / total >= PRODUCT_SHARE
        })
    };
    let mut index: BTreeMap<String, usize> = BTreeMap::new();
    let mut tf: Vec<BTreeMap<usize, f32>> = vec![BTreeMap::new(); n];
    for (c, m) in members.iter().enumerate() {
        for (ws, _) in m {
            for w in ws.iter().filter(|w| !of_one_product(w)) {
                let next = index.len();
                let i = *index.entry(w.clone()).or_insert(next);
                *tf[c].entry(i).or_default() += 1.0;
            }
        }
    }
    let mut df = vec![0f32; index.len()];
    for t in &tf {
        for &i in t.keys() {
            df[i] += 1.0;
        }
    }
    tf.into_iter()
        .zip(&members)
        .map(|(t, m)| {
            let mut count: BTreeMap<&str, usize> = BTreeMap::new();
            for (_, p) in m {
                if let Some(p) = p {
                    *count.entry(p).or_default() += 1;
                }
            }
            let product = count
                .iter()
                .max_by_key(|(_, n)| **n)
                .filter(|(_, n)| 2 * **n > m.len())
                .map(|(p, _)| (*p).to_owned());
            let size = m.len().max(1) as f32;
            let mut v: Vec<(usize, f32)> = t
                .into_iter()
                .map(|(i, x)| (i, x / size * (n as f32 / df[i]).ln()))
                .filter(|(_, x)| *x > 0.0)
                .collect();
            let norm = v.iter().map(|(_, x)| x * x).sum::<f32>().sqrt();
            if norm > 0.0 {
                v.iter_mut().for_each(|(_, x)| *x /= norm);
            }
            FactVector { words: v, product }
        })
        .collect()
}

/// Labels for clusters that state one fact at different products: two
/// clusters said mostly at one product each join when their fact vectors
/// have a cosine of at least `min_cos`, and a group never holds two
/// clusters of one product (two of those are two facts, or two wordings
/// the clustering kept apart; joining them through a third would chain
/// unrelated facts). Clusters said at no one product keep a label of
/// their own. Numbered by first member, as [`super::answer::groups`] does.
pub(super) fn fact_groups(vectors: &[FactVector], min_cos: f32) -> Vec<u32> {
    let n = vectors.len();
    let mut parent: Vec<usize> = (0..n).collect();
    let mut products: Vec<Vec<&str>> = vectors
        .iter()
        .map(|v| v.product.as_deref().into_iter().collect())
        .collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    // The closest pairs join first.
    let mut pairs: Vec<(f32, usize, usize)> = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (&vectors[i], &vectors[j]);
            if a.product.is_none() || b.product.is_none() || a.product == b.product {
                continue;
            }
            let c = super::answer_retrieval::dot(&a.words, &b.words);
            if c >= min_cos {
                pairs.push((c, i, j));
            }
        }
    }
    pairs.sort_by(|x, y| y.0.total_cmp(&x.0).then((x.1, x.2).cmp(&(y.1, y.2))));
    for (_, i, j) in pairs {
        let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
        if ri == rj || products[ri].iter().any(|p| products[rj].contains(p)) {
            continue;
        }
        let (keep, gone) = (ri.min(rj), ri.max(rj));
        parent[gone] = keep;
        let moved = std::mem::take(&mut products[gone]);
        products[keep].extend(moved);
    }
    let mut label = vec![u32::MAX; n];
    let mut next = 0u32;
    (0..n)
        .map(|i| {
            let r = root(&mut parent, i);
            if label[r] == u32::MAX {
                label[r] = next;
                next += 1;
            }
            label[r]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fact(words: &[(usize, f32)], product: Option<&str>) -> FactVector {
        let norm = words.iter().map(|(_, x)| x * x).sum::<f32>().sqrt();
        FactVector {
            words: words.iter().map(|&(i, x)| (i, x / norm)).collect(),
            product: product.map(str::to_owned),
        }
    }

    #[test]
    fn one_fact_joins_across_products_never_within_one() {
        // 0 and 1: "weighs ... grams" at two cameras; 2: the same words at
        // the first camera again (another wording the clustering kept
        // apart); 3: "price ... dollars"; 4: a greeting, at no product.
        let v = vec![
            fact(&[(0, 1.0), (1, 1.0)], Some("a")),
            fact(&[(0, 1.0), (1, 0.9)], Some("b")),
            fact(&[(0, 1.0), (1, 1.0), (5, 0.1)], Some("a")),
            fact(&[(2, 1.0), (3, 1.0)], Some("c")),
            fact(&[(0, 1.0), (1, 1.0)], None),
        ];
        let g = fact_groups(&v, 0.8);
        assert_eq!(g[0], g[1], "one fact at two products shares a label");
        assert_ne!(g[0], g[2], "two clusters of one product never join");
        assert_ne!(g[1], g[2]);
        assert_ne!(g[3], g[0], "another fact keeps its own label");
        assert_ne!(g[4], g[0], "a cluster at no product keeps its own label");
        assert_eq!(g[0], 0, "labels are numbered by first member");
    }
}

//! The splits of table 3.1's cross-validation: whole visits dealt into
//! `k` folds, each fold once the held-out set of a split whose training
//! set is the other folds.
//!
//! By visit, not by decision point: the points of one visit share its
//! customer, products and clerk, so a point held out from a visit whose
//! other points were trained on is judged against its own neighbours (the
//! thesis drew 500 sequences from the data, which leaves that leak open).

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// The fold (`0..k`) of each session, given by id. The ids are sorted
/// first, so the folds depend on the set of ids and the seed, not on the
/// order the sessions were read in; the sorted ids are shuffled with the
/// seed and dealt round-robin, so fold sizes differ by at most one.
/// `k` is clamped to `1..=ids.len()`.
pub fn folds(ids: &[&str], k: usize, seed: u64) -> Vec<usize> {
    let k = k.clamp(1, ids.len().max(1));
    let mut order: Vec<usize> = (0..ids.len()).collect();
    order.sort_by(|&a, &b| ids[a].cmp(ids[b]).then(a.cmp(&b)));
    order.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    let mut fold = vec![0; ids.len()];
    for (rank, &i) in order.iter().enumerate() {
        fold[i] = rank % k;
    }
    fold
}

/// (train, test) session indices of split `f`: test is fold `f`.
pub fn split_of(folds: &[usize], f: usize) -> (Vec<usize>, Vec<usize>) {
    (0..folds.len()).partition(|&i| folds[i] != f)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ids(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("store-b/20261201/{i:04}")).collect()
    }

    #[test]
    fn every_visit_is_held_out_exactly_once_and_never_trained_on_there() {
        let ids = ids(53);
        let refs: Vec<&str> = ids.iter().map(String::as_str).collect();
        let f = folds(&refs, 5, 7);
        let mut held = vec![0; ids.len()];
        for k in 0..5 {
            let (train, test) = split_of(&f, k);
            assert_eq!(train.len() + test.len(), ids.len());
            assert!(
                test.iter().all(|t| !train.contains(t)),
                "split {k} overlaps"
            );
            // 53 visits in 5 folds: sizes 10 or 11.
            assert!((10..=11).contains(&test.len()), "split {k}: {}", test.len());
            for &t in &test {
                held[t] += 1;
            }
        }
        assert!(held.iter().all(|&h| h == 1), "{held:?}");
    }

    #[test]
    fn folds_follow_the_ids_and_the_seed_not_the_reading_order() {
        let ids = ids(40);
        let refs: Vec<&str> = ids.iter().map(String::as_str).collect();
        let a = folds(&refs, 5, 3);
        assert_eq!(a, folds(&refs, 5, 3), "not deterministic");
        let mut reversed = refs.clone();
        reversed.reverse();
        let b = folds(&reversed, 5, 3);
        for (i, id) in refs.iter().enumerate() {
            let j = reversed.iter().position(|r| r == id).unwrap_or(usize::MAX);
            assert_eq!(a[i], b[j], "{id} changed fold with the order");
        }
        assert_ne!(a, folds(&refs, 5, 4), "another seed, the same folds");
        // Fewer visits than folds: one visit per fold.
        assert_eq!(folds(&refs[..3], 5, 3).len(), 3);
        let mut small = folds(&refs[..3], 5, 3);
        small.sort_unstable();
        assert_eq!(small, vec![0, 1, 2]);
    }
}

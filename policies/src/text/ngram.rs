//! Word n-grams over stems: the terms that TF-IDF counts.

/// All contiguous n-grams of `words` for `min_n <= n <= max_n`, words joined
/// by one space (the same spelling scikit-learn uses, so vocabularies can be
/// compared term by term). Unigrams come first, then bigrams, and so on.
pub fn ngrams(words: &[String], min_n: usize, max_n: usize) -> Vec<String> {
    let min_n = min_n.max(1);
    let mut out = Vec::new();
    for n in min_n..=max_n {
        for w in words.windows(n) {
            out.push(w.join(" "));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn one_to_three_grams() {
        let g = ngrams(&s(&["sony", "nex", "5", "lens"]), 1, 3);
        assert_eq!(
            g,
            [
                "sony",
                "nex",
                "5",
                "lens",
                "sony nex",
                "nex 5",
                "5 lens",
                "sony nex 5",
                "nex 5 lens"
            ]
        );
    }

    #[test]
    fn short_inputs_and_degenerate_ranges() {
        assert_eq!(ngrams(&s(&["a"]), 1, 3), ["a"]);
        assert!(ngrams(&[], 1, 3).is_empty());
        assert!(ngrams(&s(&["a", "b"]), 3, 2).is_empty());
        assert_eq!(ngrams(&s(&["a", "b"]), 0, 1), ["a", "b"]);
    }
}

//! Vocabulary, inverse document frequencies and the L2-normalised TF-IDF
//! matrix, with scikit-learn's default conventions (smooth IDF, raw counts,
//! L2 rows) so a peer run can be compared number for number.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::TextError;

/// A fitted vocabulary: sorted terms (binary search at inference, and a
/// serialisation that does not depend on hash order, so a bundle's content
/// hash is stable) and their IDF.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tfidf {
    terms: Vec<String>,
    idf: Vec<f64>,
}

/// A sparse matrix in compressed rows, borrowed by the SVD as a faer view.
#[derive(Clone, Debug, Default)]
pub struct Csr {
    /// Rows (documents).
    pub nrows: usize,
    /// Columns (terms).
    pub ncols: usize,
    /// Row `i`'s entries are `row_ptr[i]..row_ptr[i + 1]`.
    pub row_ptr: Vec<usize>,
    /// Each entry's column.
    pub col_idx: Vec<usize>,
    /// Each entry's value.
    pub vals: Vec<f64>,
}

impl Csr {
    /// Row `i`'s columns and values.
    pub fn row(&self, i: usize) -> (&[usize], &[f64]) {
        let r = self.row_ptr[i]..self.row_ptr[i + 1];
        (&self.col_idx[r.clone()], &self.vals[r])
    }
}

impl Tfidf {
    /// Fits on documents given as their terms, each with a weight (how many
    /// identical utterances it stands for). `df` counts weights, so a
    /// collapsed corpus gives the same IDF as the expanded one.
    pub fn fit(docs: &[(Vec<String>, f64)], min_df: usize) -> Result<Self, TextError> {
        let mut df: HashMap<&str, f64> = HashMap::new();
        let mut n_docs = 0.0;
        for (terms, w) in docs {
            n_docs += w;
            let mut seen: Vec<&str> = terms.iter().map(String::as_str).collect();
            seen.sort_unstable();
            seen.dedup();
            for t in seen {
                *df.entry(t).or_insert(0.0) += w;
            }
        }
        let mut kept: Vec<(&str, f64)> = df
            .into_iter()
            .filter(|&(_, d)| d >= min_df as f64)
            .collect();
        if kept.is_empty() {
            return Err(TextError::EmptyVocabulary { min_df });
        }
        kept.sort_unstable_by(|a, b| a.0.cmp(b.0));
        let idf = kept
            .iter()
            .map(|&(_, d)| ((1.0 + n_docs) / (1.0 + d)).ln() + 1.0)
            .collect();
        let terms = kept.into_iter().map(|(t, _)| t.to_string()).collect();
        Ok(Self { terms, idf })
    }

    /// Terms in the vocabulary.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// True when no term survived `min_df`.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// The vocabulary, in column order.
    pub fn terms(&self) -> &[String] {
        &self.terms
    }

    /// Each term's inverse document frequency (smoothed, as scikit-learn's).
    pub fn idf(&self) -> &[f64] {
        &self.idf
    }

    /// The L2-normalised TF-IDF row of one document, sorted by term index.
    /// Terms outside the vocabulary are ignored; no known term gives an
    /// empty row (the zero vector), never an error.
    pub fn row(&self, terms: &[String]) -> Vec<(usize, f64)> {
        let mut idx: Vec<usize> = terms
            .iter()
            .filter_map(|t| self.terms.binary_search(t).ok())
            .collect();
        idx.sort_unstable();
        let mut row: Vec<(usize, f64)> = Vec::new();
        for j in idx {
            match row.last_mut() {
                Some((k, c)) if *k == j => *c += 1.0,
                _ => row.push((j, 1.0)),
            }
        }
        for (j, v) in &mut row {
            *v *= self.idf[*j];
        }
        let norm = row.iter().map(|(_, v)| v * v).sum::<f64>().sqrt();
        if norm > 0.0 {
            for (_, v) in &mut row {
                *v /= norm;
            }
        }
        row
    }

    /// The TF-IDF matrix of weighted documents, each row scaled by
    /// sqrt(weight): then AᵀA equals that of the expanded corpus, so its
    /// singular values and right singular vectors are the expanded ones.
    pub fn matrix(&self, docs: &[(Vec<String>, f64)]) -> Csr {
        let mut m = Csr {
            nrows: docs.len(),
            ncols: self.len(),
            row_ptr: vec![0],
            ..Csr::default()
        };
        for (terms, w) in docs {
            let s = w.max(0.0).sqrt();
            for (j, v) in self.row(terms) {
                m.col_idx.push(j);
                m.vals.push(v * s);
            }
            m.row_ptr.push(m.col_idx.len());
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(t: &[&str]) -> (Vec<String>, f64) {
        (t.iter().map(|s| s.to_string()).collect(), 1.0)
    }

    /// Hand computation: 3 docs, "a" in all, "b" in 2, "c" in 1.
    /// idf(a) = ln(4/4)+1 = 1, idf(b) = ln(4/3)+1, idf(c) = ln(4/2)+1.
    #[test]
    fn matches_hand_computed_tiny_corpus() {
        let docs = [doc(&["a", "b"]), doc(&["a", "b", "b"]), doc(&["a", "c"])];
        let t = Tfidf::fit(&docs, 1).unwrap();
        assert_eq!(t.terms(), ["a", "b", "c"]);
        let ib = (4.0f64 / 3.0).ln() + 1.0;
        let ic = 2.0f64.ln() + 1.0;
        assert!((t.idf()[0] - 1.0).abs() < 1e-12);
        assert!((t.idf()[1] - ib).abs() < 1e-12);
        assert!((t.idf()[2] - ic).abs() < 1e-12);
        // doc 2: tf a=1, b=2 -> (1, 2 ib) / norm
        let r = t.row(&docs[1].0);
        let n = (1.0 + 4.0 * ib * ib).sqrt();
        assert_eq!(r.len(), 2);
        assert!((r[0].1 - 1.0 / n).abs() < 1e-12);
        assert!((r[1].1 - 2.0 * ib / n).abs() < 1e-12);
    }

    #[test]
    fn min_df_prunes_and_unknown_terms_give_zero_row() {
        let docs = [doc(&["a", "b"]), doc(&["a"]), doc(&["c"])];
        let t = Tfidf::fit(&docs, 2).unwrap();
        assert_eq!(t.terms(), ["a"]);
        assert!(t.row(&doc(&["zzz", "b"]).0).is_empty());
        assert!(matches!(
            Tfidf::fit(&docs, 5),
            Err(TextError::EmptyVocabulary { .. })
        ));
    }

    #[test]
    fn weights_count_as_repeated_documents() {
        let mut heavy = doc(&["a", "b"]);
        heavy.1 = 2.0;
        let collapsed = Tfidf::fit(&[heavy, doc(&["c"])], 1).unwrap();
        let expanded = Tfidf::fit(&[doc(&["a", "b"]), doc(&["a", "b"]), doc(&["c"])], 1).unwrap();
        assert_eq!(collapsed, expanded);
    }
}

//! Speech abstraction: tokens, stems, n-grams, TF-IDF, LSA and utterance clustering (thesis ch. 2.4.2).

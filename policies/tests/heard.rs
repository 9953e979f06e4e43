//! Intelligible wordings: a cluster's wording in a context is a phrasing
//! other clerks also say, not an ASR garble of it that shares its words.

use hri_policies::text::{Vocabulary, wording, wording_in};

/// An offer of help, a mention of new models, and a garble that keeps the
/// words of both in a broken order ("what i do for you today we have i'm a
/// few new models for was and so" was said 20 times in one closed loop).
const TEXTS: [&str; 5] = [
    "what can i do for you today",
    "we have a few new models today",
    "what can i do for you",
    "we have a few new models over here",
    "what do for you today we have few new models for",
];

#[test]
fn a_garble_of_common_words_loses_to_an_attested_phrasing() {
    let context = [0, 1, 2, 3, 4];
    // By words alone the garble is the most typical: it shares words
    // with every other member.
    let k = wording_in(&TEXTS, &context, &Vocabulary::default()).unwrap();
    assert_eq!(k, 4, "without word order the garble is the most typical");
    let vocab = Vocabulary::new(Vec::new(), &TEXTS);
    assert!(
        vocab.attested(TEXTS[4]) < 0.5,
        "{}",
        vocab.attested(TEXTS[4])
    );
    assert!(
        vocab.attested(TEXTS[2]) >= 0.79,
        "{}",
        vocab.attested(TEXTS[2])
    );
    assert_eq!(wording_in(&TEXTS, &context, &vocab), Some(0));
    assert_eq!(wording(&TEXTS, &vocab), Some(0));
}

#[test]
fn the_corpus_attests_beyond_the_cluster() {
    // Only the garble and one clean phrasing in the context; the clean
    // one's word triples are said elsewhere in the corpus.
    let corpus = [TEXTS[0], TEXTS[4], "hi what can i do for you today"];
    let vocab = Vocabulary::new(Vec::new(), &corpus);
    assert_eq!(wording_in(&corpus, &[0, 1], &vocab), Some(0));
    // A corpus of one utterance attests nothing: every share is 0 and the
    // typicality alone decides, as without a corpus.
    let alone = Vocabulary::new(Vec::new(), &[TEXTS[4]]);
    assert_eq!(alone.attested(TEXTS[4]), 0.0);
    assert_eq!(Vocabulary::default().attested(TEXTS[4]), 1.0);
}

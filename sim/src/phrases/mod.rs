//! Wording: the phrase templates customers and clerks speak, composed from
//! main clauses, the catalog's values, the open word classes and the
//! speaker's own habits, so wording varies as real speech does and the
//! vocabulary keeps growing with the data; an interpreter must work from
//! cue words, not equality.

mod clerk;
pub mod cues;
mod customer;
mod domain;
mod features;
pub mod lexicon;
pub mod numbers;

pub use clerk::{CLERK_TEMPLATES, Style, clerk_text, mention};
pub use customer::customer_text;
pub use features::{FeatureWords, Words, feature_words, words_of};

use rand::Rng;

pub(crate) fn pick<'a, R: Rng + ?Sized>(rng: &mut R, v: &[&'a str]) -> &'a str {
    v[rng.random_range(0..v.len())]
}

/// The words people use for a feature (plain first, technical last).
pub fn aliases(feature: &str) -> &'static [&'static str] {
    feature_words(feature).names
}

/// Fills `{key}` slots.
pub(crate) fn fill(template: &str, slots: &[(&str, &str)]) -> String {
    let mut s = template.to_owned();
    for (k, v) in slots {
        s = s.replace(&format!("{{{k}}}"), v);
    }
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Lowercase words without punctuation: the form every utterance takes.
pub fn words(text: &str) -> Vec<String> {
    text.split(|c: char| !(c.is_alphanumeric() || c == '\''))
        .filter(|w| !w.is_empty())
        .map(str::to_lowercase)
        .collect()
}

/// Spoken-style text: lowercase, no punctuation, like a recognizer's output.
pub(crate) fn spoken(text: &str) -> String {
    words(text).join(" ")
}

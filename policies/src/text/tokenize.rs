//! Tokens and stems of one ASR utterance: the front of the LSA pipeline.
//!
//! Stemming uses `rust-stemmers`' Snowball English algorithm, i.e. Porter2,
//! not the 1980 Porter stemmer the thesis cites. Porter2 is Porter's own
//! revision (fewer over-stemmings such as "generous" -> "gener"); for LSA the
//! difference only moves a few words between classes, and no maintained
//! pure-Rust crate ships the original.

use rust_stemmers::{Algorithm, Stemmer};

use super::stopwords::is_stop_word;

/// Lower-cased word tokens in order.
///
/// A token is a run of alphanumeric characters; an apostrophe inside a word
/// is dropped so "don't" stays one token ("dont"). Single letters are noise
/// from ASR ("mazzy s") and are dropped; single digits are kept ("nex 5").
pub fn tokens(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if c.is_alphanumeric() {
            cur.extend(c.to_lowercase());
        } else if (c == '\'' || c == '\u{2019}')
            && !cur.is_empty()
            && chars.peek().is_some_and(|n| n.is_alphanumeric())
        {
            // joined contraction: skip the apostrophe
        } else {
            push_token(&mut out, &mut cur);
        }
    }
    push_token(&mut out, &mut cur);
    out
}

fn push_token(out: &mut Vec<String>, cur: &mut String) {
    let mut chars = cur.chars();
    let keep = match (chars.next(), chars.next()) {
        (None, _) => false,
        (Some(c), None) => c.is_numeric(),
        _ => true,
    };
    if keep {
        out.push(std::mem::take(cur));
    } else {
        cur.clear();
    }
}

/// Stems of the content words of `text`: tokens, minus stop words, stemmed.
pub fn stems(text: &str) -> Vec<String> {
    let stemmer = Stemmer::create(Algorithm::English);
    tokens(text)
        .into_iter()
        .filter(|t| !is_stop_word(t))
        .map(|t| stemmer.stem(&t).into_owned())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_lowercase_split_and_join_contractions() {
        assert_eq!(
            tokens("Hello, I'm looking for a Sony NEX-5!"),
            ["hello", "im", "looking", "for", "sony", "nex", "5"]
        );
        assert_eq!(tokens("yeah Mazzy's ball"), ["yeah", "mazzys", "ball"]);
        assert_eq!(
            tokens("yeah mazzy s ball 515"),
            ["yeah", "mazzy", "ball", "515"]
        );
        assert!(tokens("  ...  ").is_empty());
        assert!(tokens("").is_empty());
    }

    #[test]
    fn trailing_apostrophe_is_a_separator() {
        assert_eq!(tokens("the lenses' caps"), ["the", "lenses", "caps"]);
    }

    #[test]
    fn stems_drop_stop_words_and_conjugations() {
        assert_eq!(
            stems("It is shooting videos and the lenses are interchangeable"),
            ["shoot", "video", "lens", "interchang"]
        );
        // Porter2 specifics: "generously" -> "generous" (Porter gives "gener").
        assert_eq!(stems("generously"), ["generous"]);
        assert_eq!(stems("does it not have batteries"), ["not", "batteri"]);
    }
}

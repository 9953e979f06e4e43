//! Speech-recognition noise: recurring confusions ("color" -> "kara"),
//! random substitutions, deletions and insertions, and whole utterances of
//! nonsense, plus the word-accuracy measure of table 2.6.

use rand::Rng;

use crate::params::AsrParams;
use crate::phrases::words;

/// Words the recognizer gets wrong the same way again and again; the first
/// confusion is the frequent one ("kara" often, "calories" once).
const CONFUSIONS: &[(&str, &[&str])] = &[
    ("camera", &["scammer", "camel"]),
    ("color", &["kara", "calories"]),
    ("colors", &["kara", "calories"]),
    ("lcd", &["ocd", "elsie"]),
    ("canon", &["cannon", "canyon"]),
    ("nikon", &["nylon", "icon"]),
    ("sony", &["sunny", "sonny"]),
    ("price", &["prize", "pies"]),
    ("weight", &["wait", "white"]),
    ("battery", &["battle", "buttery"]),
    ("zoom", &["zoo", "room"]),
    ("lens", &["lands", "lends"]),
    ("wifi", &["why", "wi"]),
    ("heavy", &["happy", "heavenly"]),
    ("expensive", &["sixpence", "expansive"]),
    ("iso", &["i so", "also"]),
];

/// Short common words a recognizer inserts or substitutes.
const RANDOM: &[&str] = &[
    "the", "a", "and", "to", "it", "is", "on", "in", "that", "you", "so", "of", "this", "for",
    "what", "one", "yeah", "oh", "uh",
];
const NONSENSE: &[&str] = &[
    "sixpence",
    "mazzy's",
    "ball",
    "night",
    "hours",
    "515",
    "are you",
    "toast",
    "the weather",
    "hello kitty",
    "summer",
    "bingo",
    "parking lot",
];

/// Words in the utterance length at which `AsrParams::nonsense` applies as given.
const NONSENSE_LENGTH: f64 = 4.0;

/// The chance that an utterance of `n` words comes back as nonsense: a
/// short one ("it's expensive" -> "sixpence", table 2.5) gives the
/// recognizer little context and is lost whole more often than a long
/// one, which rather loses a word here and there.
pub fn nonsense_chance(p: &AsrParams, n: usize) -> f64 {
    let n = n.max(1) as f64;
    (p.nonsense * (NONSENSE_LENGTH + 2.0) / (n + 2.0)).clamp(0.0, 1.0)
}

/// The recognizer's hypothesis of a clean utterance.
pub fn recognize<R: Rng + ?Sized>(clean: &str, p: &AsrParams, rng: &mut R) -> String {
    if rng.random_bool(nonsense_chance(p, words(clean).len())) {
        let n = rng.random_range(1..=3);
        let v: Vec<&str> = (0..n)
            .map(|_| NONSENSE[rng.random_range(0..NONSENSE.len())])
            .collect();
        return v.join(" ");
    }
    let mut out: Vec<String> = Vec::new();
    for w in words(clean) {
        if let Some((_, alts)) = CONFUSIONS.iter().find(|(c, _)| *c == w)
            && rng.random_bool(p.confusion.clamp(0.0, 1.0))
        {
            let alt = if rng.random_bool(0.8) {
                alts[0]
            } else {
                alts[1]
            };
            out.push(alt.to_owned());
        } else if rng.random_bool(p.deletion.clamp(0.0, 1.0)) {
            continue;
        } else if rng.random_bool(p.substitution.clamp(0.0, 1.0)) {
            out.push(RANDOM[rng.random_range(0..RANDOM.len())].to_owned());
        } else {
            out.push(w);
        }
        if rng.random_bool(p.insertion.clamp(0.0, 1.0)) {
            out.push(RANDOM[rng.random_range(0..RANDOM.len())].to_owned());
        }
    }
    if out.is_empty() {
        // A recognizer always returns something for a speech segment.
        out.push(RANDOM[rng.random_range(0..RANDOM.len())].to_owned());
    }
    out.join(" ")
}

/// Substitutions + deletions + insertions between two word sequences.
pub fn word_errors(reference: &[String], hypothesis: &[String]) -> usize {
    let mut prev: Vec<usize> = (0..=hypothesis.len()).collect();
    for (i, r) in reference.iter().enumerate() {
        let mut cur = vec![i + 1; hypothesis.len() + 1];
        for (j, h) in hypothesis.iter().enumerate() {
            let sub = prev[j] + usize::from(r != h);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[hypothesis.len()]
}

/// Word and utterance accuracy over (clean, recognized) pairs, as in table 2.6.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AsrAccuracy {
    pub words: usize,
    pub errors: usize,
    pub utterances: usize,
    pub wrong_utterances: usize,
}

impl AsrAccuracy {
    pub fn add(&mut self, clean: &str, recognized: &str) {
        let (r, h) = (words(clean), words(recognized));
        let e = word_errors(&r, &h);
        self.words += r.len();
        self.errors += e;
        self.utterances += 1;
        self.wrong_utterances += usize::from(e > 0);
    }

    pub fn word_accuracy(&self) -> f64 {
        1.0 - self.errors as f64 / self.words.max(1) as f64
    }

    pub fn utterance_accuracy(&self) -> f64 {
        1.0 - self.wrong_utterances as f64 / self.utterances.max(1) as f64
    }
}

//! Speech-recognition noise as real recognizers make it: many utterances
//! come back exact, some are lost whole (short ones more often), and in
//! the rest the errors fall on short function words and rare names more
//! than on the words that carry the meaning; names and technical terms are
//! confused the same way again and again ("color" -> "kara"); long
//! utterances lose a stretch of words here and there, rarely their point.
//! Also the word and utterance accuracy of table 2.6.

use rand::Rng;

use crate::params::AsrParams;
use crate::phrases::words;

/// Words the recognizer gets wrong the same way again and again; the first
/// confusion is the frequent one ("kara" often, "calories" once).
pub const CONFUSIONS: &[(&str, &[&str])] = &[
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
    ("wifi", &["wi", "why"]),
    ("heavy", &["happy", "heavenly"]),
    ("expensive", &["sixpence", "expansive"]),
    ("iso", &["i so", "also"]),
    ("grams", &["grandson", "crams"]),
    ("megapixels", &["mega", "mega pixel"]),
    ("powershot", &["power shot", "power shop"]),
    ("coolpix", &["cool picks", "cool pics"]),
    ("rx100", &["our x 100", "rx"]),
    ("p1000", &["p 1000", "pee"]),
    ("g7", &["g 7", "gee"]),
    ("bluetooth", &["blue tooth", "blue truth"]),
    ("viewfinder", &["view finder", "few finder"]),
    ("snapbridge", &["snap bridge", "snap fridge"]),
    ("zeiss", &["ice", "nice"]),
];

/// Short words a recognizer drops, swaps for one another, or inserts.
pub const FUNCTION_WORDS: &[&str] = &[
    "the", "a", "an", "and", "or", "but", "so", "to", "of", "in", "on", "at", "for", "with", "it",
    "it's", "is", "are", "was", "be", "this", "that", "there", "here", "i", "i'm", "i'd", "i'll",
    "you", "your", "my", "me", "we", "our", "its", "do", "does", "can", "will", "would", "just",
    "uh", "um", "oh", "yeah", "ok", "well", "if", "as", "by", "from", "up", "about", "some", "any",
    "very", "really", "also", "too", "then", "what", "how", "have", "has", "got", "get", "let",
    "me", "us", "they", "them", "one", "s",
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
    "insulet",
    "pancake",
    "tuesday morning",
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

/// The chance that an utterance of `n` words comes back without an error:
/// `AsrParams::exact` at ten words, more for shorter ones.
pub fn exact_chance(p: &AsrParams, n: usize) -> f64 {
    if p.exact >= 1.0 {
        return 1.0;
    }
    let n = n.max(1) as f64;
    (p.exact * 20.0 / (n + 10.0)).clamp(0.0, 0.95)
}

/// Whether `w` is a rare word: a name or term with digits, or a long one.
fn rare(w: &str) -> bool {
    w.chars().any(|c| c.is_ascii_digit()) || w.chars().count() >= 9
}

fn random_function<R: Rng + ?Sized>(rng: &mut R) -> String {
    FUNCTION_WORDS[rng.random_range(0..FUNCTION_WORDS.len())].to_owned()
}

/// The recognizer's hypothesis of a clean utterance.
pub fn recognize<R: Rng + ?Sized>(clean: &str, p: &AsrParams, rng: &mut R) -> String {
    let ws = words(clean);
    if rng.random_bool(nonsense_chance(p, ws.len())) {
        let n = rng.random_range(1..=3);
        let v: Vec<&str> = (0..n)
            .map(|_| NONSENSE[rng.random_range(0..NONSENSE.len())])
            .collect();
        return v.join(" ");
    }
    if rng.random_bool(exact_chance(p, ws.len())) {
        return ws.join(" ");
    }
    let clamp = |x: f64| x.clamp(0.0, 1.0);
    // A long utterance may lose a stretch in its second half, where the
    // further facts and remarks are, not the main clause.
    let mut lost = 0..0;
    if ws.len() >= 12 && rng.random_bool(clamp(p.span_loss)) {
        let len = rng.random_range(2..=(ws.len() / 4).max(2));
        let from = rng.random_range(ws.len() / 2..ws.len() - len + 1);
        lost = from..from + len;
    }
    let mut out: Vec<String> = Vec::new();
    for (i, w) in ws.iter().enumerate() {
        if lost.contains(&i) {
            continue;
        }
        let function = FUNCTION_WORDS.contains(&w.as_str());
        if let Some((_, alts)) = CONFUSIONS.iter().find(|(c, _)| c == w)
            && rng.random_bool(clamp(p.confusion))
        {
            let alt = if rng.random_bool(0.8) {
                alts[0]
            } else {
                alts[1]
            };
            out.push(alt.to_owned());
        } else if function && rng.random_bool(clamp(p.function_deletion)) {
        } else if function && rng.random_bool(clamp(p.function_substitution)) {
            out.push(random_function(rng));
        } else if !function && rare(w) && rng.random_bool(clamp(p.rare)) {
            // A rare word comes back as something that sounds a bit like it.
            let cut = w
                .char_indices()
                .nth(w.chars().count() / 2)
                .map_or(0, |(i, _)| i);
            out.push(w[..cut].to_owned());
        } else if !function && rng.random_bool(clamp(p.deletion)) {
        } else if !function && rng.random_bool(clamp(p.substitution)) {
            out.push(random_function(rng));
        } else {
            out.push(w.clone());
        }
        if rng.random_bool(clamp(p.insertion)) {
            out.push(random_function(rng));
        }
    }
    if out.join(" ") == ws.join(" ") && !ws.is_empty() {
        // Not exact after all: the recognizer slips on one short word.
        out = ws.clone();
        let short: Vec<usize> = (0..ws.len())
            .filter(|&i| FUNCTION_WORDS.contains(&ws[i].as_str()))
            .collect();
        if short.is_empty() {
            out.push(random_function(rng));
        } else {
            out.remove(short[rng.random_range(0..short.len())]);
        }
    }
    if out.is_empty() {
        // A recognizer always returns something for a speech segment.
        out.push(random_function(rng));
    }
    out.join(" ")
}

pub use hri_shared::record::word_errors;

/// Word and utterance accuracy over (clean, recognized) pairs, as in table 2.6.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AsrAccuracy {
    /// Reference words over all pairs (the denominator of word accuracy).
    pub words: usize,
    /// Word errors (substitutions, insertions, deletions) against the reference.
    pub errors: usize,
    /// Utterances compared.
    pub utterances: usize,
    /// Utterances with at least one word error.
    pub wrong_utterances: usize,
}

impl AsrAccuracy {
    /// Counts one utterance: `clean` is what was said, `recognized` what came back.
    pub fn add(&mut self, clean: &str, recognized: &str) {
        let (r, h) = (words(clean), words(recognized));
        let e = word_errors(&r, &h);
        self.words += r.len();
        self.errors += e;
        self.utterances += 1;
        self.wrong_utterances += usize::from(e > 0);
    }

    /// 1 - errors / words; 1.0 before any word is counted.
    pub fn word_accuracy(&self) -> f64 {
        1.0 - self.errors as f64 / self.words.max(1) as f64
    }

    /// Share of utterances recognized without a word error; 1.0 before any.
    pub fn utterance_accuracy(&self) -> f64 {
        1.0 - self.wrong_utterances as f64 / self.utterances.max(1) as f64
    }
}

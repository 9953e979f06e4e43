//! Seeded synthetic clerk utterances with known meanings, for tests and
//! benchmarks of the speech pipeline until the simulator provides labelled
//! speech. Templates (camera-shop talk, as in the thesis' data) are
//! paraphrased, then corrupted like ASR output: substituted, dropped and
//! inserted words, and a share of pure nonsense.

use rand::Rng;

/// Nonsense utterances get meanings `GARBAGE_BASE + i`, one each, so a
/// cluster built around nonsense never counts as agreeing by accident.
pub const GARBAGE_BASE: u32 = 1_000_000;

/// How noisy [`clerk_utterances`] makes its utterances, standing in for ASR errors.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthConfig {
    /// Per-word probability of each corruption (substitute, drop, insert).
    pub word_noise: f64,
    /// Share of utterances that are nonsense.
    pub garbage: f64,
}

impl Default for SynthConfig {
    fn default() -> Self {
        Self {
            word_noise: 0.06,
            garbage: 0.03,
        }
    }
}

/// A synthetic utterance and the meaning it was made from, the label the clusters are judged
/// against.
#[derive(Clone, Debug, PartialEq)]
pub struct LabelledUtterance {
    /// The words, noise included.
    pub text: String,
    /// The meaning's id; nonsense has ids from [`GARBAGE_BASE`].
    pub meaning: u32,
}

const GENERAL: &[&[&str]] = &[
    &[
        "hello how may i help you",
        "hi can i help you with anything",
        "welcome how can i help you today",
    ],
    &[
        "are you looking for a camera",
        "what kind of camera are you looking for",
    ],
    &["thank you for coming", "thanks for coming have a nice day"],
    &[
        "let me show you this one over here",
        "come over here and take a look at this one",
    ],
    &[
        "do you have any other questions",
        "anything else i can answer for you",
    ],
    &[
        "this one is my favorite",
        "i really like this camera myself",
    ],
    &[
        "it is good for beginners",
        "this is an easy camera for beginners",
    ],
    &["we have a sale today", "there is a discount this week"],
    &["you can try it if you like", "feel free to try it out"],
    &[
        "it comes in black and silver",
        "the colors are black and silver",
    ],
    &[
        "the memory card is sold separately",
        "you need to buy a memory card separately",
    ],
    &["sure no problem", "of course no problem at all"],
];

const PRODUCTS: &[&str] = &["sony", "canon", "nikon", "olympus", "panasonic"];

/// Product templates; `{p}` is the product, `{n}` a product-specific number.
const FEATURES: &[&[&str]] = &[
    &[
        "the {p} battery lasts about {n} hours",
        "battery life on the {p} is around {n} hours",
    ],
    &[
        "the {p} has {n} interchangeable lenses",
        "you can choose from {n} lenses for the {p}",
    ],
    &[
        "the {p} can shoot full hd video",
        "yes the {p} records video in full hd",
    ],
    &[
        "the {p} costs {n} dollars",
        "this {p} is {n} dollars right now",
    ],
    &[
        "the {p} has a {n} times optical zoom",
        "the zoom on the {p} goes up to {n} times",
    ],
    &[
        "the {p} weighs about {n} grams",
        "the {p} is very light only {n} grams",
    ],
];

const NUMBERS: &[&str] = &[
    "three",
    "five",
    "seven",
    "twelve",
    "twenty",
    "four hundred",
    "six hundred",
];

/// ASR confusions and nonsense words; wide enough that two nonsense
/// utterances rarely share much, as with real recognition errors.
const JUNK: &[&str] = &[
    "kara", "north", "florida", "ball", "night", "mazzy", "hours", "sunny", "call", "show", "lens",
    "include", "five", "fifteen", "yeah", "okay", "sorry", "cannon", "nickel", "soda", "river",
    "pizza", "tuesday", "garden", "motor", "blanket", "seattle", "violin", "tiger", "window",
    "salad", "rocket", "button", "pillow", "hammer", "monday", "orange", "castle", "dolphin",
    "pencil", "ticket", "jacket", "bottle", "guitar", "island", "carpet", "wizard", "lemon",
    "tunnel", "marble", "parrot", "bucket", "saddle", "ladder", "engine", "cookie", "pepper",
    "butter", "silver", "forest",
];

const FILLERS: &[&str] = &["um", "uh", "yeah", "okay", "so", "well"];

/// Meanings the generator can produce (garbage excluded).
pub fn meaning_count() -> usize {
    GENERAL.len() + PRODUCTS.len() * FEATURES.len()
}

fn paraphrases(meaning: usize) -> Vec<String> {
    if meaning < GENERAL.len() {
        return GENERAL[meaning].iter().map(|s| s.to_string()).collect();
    }
    let m = meaning - GENERAL.len();
    let (p, f) = (m / FEATURES.len(), m % FEATURES.len());
    let n = NUMBERS[(p * 3 + f) % NUMBERS.len()];
    FEATURES[f]
        .iter()
        .map(|t| t.replace("{p}", PRODUCTS[p]).replace("{n}", n))
        .collect()
}

fn pick<'a>(rng: &mut impl Rng, xs: &[&'a str]) -> &'a str {
    xs[rng.random_range(0..xs.len())]
}

fn corrupt(text: &str, p: f64, rng: &mut impl Rng) -> String {
    let mut out: Vec<&str> = Vec::new();
    for w in text.split(' ') {
        if rng.random::<f64>() < p {
            out.push(pick(rng, FILLERS));
        }
        let r: f64 = rng.random();
        if r < p {
            out.push(pick(rng, JUNK));
        } else if r >= 2.0 * p {
            out.push(w);
        }
    }
    if out.is_empty() {
        out.push(pick(rng, FILLERS));
    }
    out.join(" ")
}

/// `n` utterances; meanings follow a Zipf-like frequency (greetings are
/// common, a product's weight is rare), like real shop talk.
pub fn clerk_utterances(n: usize, cfg: &SynthConfig, rng: &mut impl Rng) -> Vec<LabelledUtterance> {
    let k = meaning_count();
    let weights: Vec<f64> = (0..k).map(|i| 1.0 / ((i + 1) as f64).powf(0.7)).collect();
    let total: f64 = weights.iter().sum();
    let table: Vec<Vec<String>> = (0..k).map(paraphrases).collect();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        if rng.random::<f64>() < cfg.garbage {
            let len = rng.random_range(3..8);
            let words: Vec<&str> = (0..len).map(|_| pick(rng, JUNK)).collect();
            out.push(LabelledUtterance {
                text: words.join(" "),
                meaning: GARBAGE_BASE + i as u32,
            });
            continue;
        }
        let mut r = rng.random::<f64>() * total;
        let mut m = k - 1;
        for (j, w) in weights.iter().enumerate() {
            if r < *w {
                m = j;
                break;
            }
            r -= w;
        }
        let para = &table[m][rng.random_range(0..table[m].len())];
        out.push(LabelledUtterance {
            text: corrupt(para, cfg.word_noise, rng),
            meaning: m as u32,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn seeded_and_labelled() {
        let a = clerk_utterances(
            200,
            &SynthConfig::default(),
            &mut ChaCha8Rng::seed_from_u64(1),
        );
        let b = clerk_utterances(
            200,
            &SynthConfig::default(),
            &mut ChaCha8Rng::seed_from_u64(1),
        );
        assert_eq!(a, b);
        assert!(a.iter().all(|u| !u.text.is_empty()));
        let real = a.iter().filter(|u| u.meaning < GARBAGE_BASE).count();
        assert!(real > 180);
        let distinct: std::collections::HashSet<u32> = a
            .iter()
            .filter(|u| u.meaning < GARBAGE_BASE)
            .map(|u| u.meaning)
            .collect();
        assert!(distinct.len() > 25, "{}", distinct.len());
    }
}

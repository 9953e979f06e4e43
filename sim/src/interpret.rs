//! The coder: maps a (possibly noisy) utterance back to a meaning, as the
//! thesis's human coders judged speech. It reads the feature from the
//! first words that name one (the main clause comes first; further facts
//! and remarks follow), the products from their names, and the intent
//! from the cue words every main clause carries ([`crate::phrases::cues`]);
//! the open word classes (places, praise, hedges) carry no meaning and are
//! passed over, as a coder would.

use std::collections::{BTreeMap, BTreeSet};

use hri_shared::config::Catalog;
use hri_shared::record::Meaning;

use crate::meaning::{clerk as k, customer as c, meaning};
use crate::phrases::{cues, words, words_of};

const STOP: &[&str] = &[
    "a", "an", "the", "and", "it", "is", "this", "one", "to", "of", "on", "in", "up", "about",
    "with", "per", "at", "over", "only", "built", "inch", "times", "pop", "mark", "iii", "vii",
    "x", "shot", "f", "good", "long", "lots", "big", "high", "nice", "that", "all", "day", "for",
];

/// Recurring recognizer confusions a coder would still understand.
pub const HEARD_AS: &[(&str, &str)] = &[
    ("cannon", "canon"),
    ("canyon", "canon"),
    ("nylon", "nikon"),
    ("icon", "nikon"),
    ("sunny", "sony"),
    ("sonny", "sony"),
    ("kara", "colors"),
    ("calories", "colors"),
    ("prize", "price"),
    ("battle", "battery"),
    ("buttery", "battery"),
    ("zoo", "zoom"),
    ("lands", "lens"),
    ("ocd", "lcd"),
    ("scammer", "camera"),
    ("camel", "camera"),
    ("grandson", "grams"),
    ("mega", "megapixels"),
    ("wi", "wifi"),
];

type Phrase = Vec<String>;

/// Interpreter of clerk and customer utterances.
#[derive(Debug, Clone)]
pub struct Interpreter {
    /// Phrases that name a feature, longest first.
    features: Vec<(Phrase, String)>,
    products: Vec<(String, BTreeSet<String>)>,
    /// The domain's nouns, read as the camera shop's the cues are written in.
    nouns: Vec<(String, &'static str)>,
}

fn phrase(s: &str) -> Phrase {
    words(s)
}

fn normalize(w: &str) -> String {
    HEARD_AS
        .iter()
        .find(|(h, _)| *h == w)
        .map(|(_, r)| (*r).to_owned())
        .unwrap_or_else(|| w.to_owned())
}

/// Whether `toks` contains `p` as contiguous words.
fn contains(toks: &[String], p: &[String]) -> bool {
    !p.is_empty() && toks.windows(p.len()).any(|w| w == p)
}

fn count(toks: &[String], list: &[&str]) -> usize {
    list.iter().filter(|c| contains(toks, &phrase(c))).count()
}

impl Interpreter {
    /// An interpreter for the catalog's products and features (the cue words and
    /// value words it reads intents from).
    pub fn new(cat: &Catalog) -> Self {
        // A value word names a feature when no other feature's values use it.
        let mut users: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for p in &cat.products {
            for (f, v) in &p.features {
                for w in words(&v.text) {
                    users.entry(w).or_default().insert(f.clone());
                }
            }
        }
        let mut found: BTreeMap<Phrase, BTreeSet<String>> = BTreeMap::new();
        for f in &cat.features {
            let fw = words_of(cat, &f.id);
            let mut ps: Vec<Phrase> = fw
                .names
                .iter()
                .chain(&fw.needs)
                .chain(&fw.verbs)
                .chain(&fw.cues)
                .map(|s| phrase(s))
                .collect();
            ps.push(phrase(&f.name));
            ps.push(phrase(&f.id.replace('_', " ")));
            if let Some(n) = &f.need {
                ps.push(phrase(n));
            }
            for (w, fs) in &users {
                if fs.len() == 1 && fs.contains(&f.id) && w.parse::<f64>().is_err() {
                    ps.push(vec![w.clone()]);
                }
            }
            for p in ps.into_iter().filter(|p| !generic(p)) {
                // Strip stop words at the edges ("a good zoom" -> "zoom"); a
                // phrase of stop words only names nothing.
                let p: Phrase = {
                    let s = p
                        .iter()
                        .position(|w| !STOP.contains(&w.as_str()))
                        .unwrap_or(p.len());
                    let e = p
                        .iter()
                        .rposition(|w| !STOP.contains(&w.as_str()))
                        .map_or(s, |e| e + 1);
                    p[s..e.max(s)].to_vec()
                };
                if p.is_empty() || generic(&p) {
                    continue;
                }
                found.entry(p).or_default().insert(f.id.clone());
            }
        }
        // A phrase two features share names neither.
        let mut features: Vec<(Phrase, String)> = found
            .into_iter()
            .filter(|(_, fs)| fs.len() == 1)
            .filter_map(|(p, fs)| fs.into_iter().next().map(|f| (p, f)))
            .collect();
        features.sort_by(|a, b| b.0.len().cmp(&a.0.len()).then(a.0.cmp(&b.0)));
        // Product names: the spoken name and the words of the full name
        // that only this product's name has.
        let mut name_users: BTreeMap<String, usize> = BTreeMap::new();
        for p in &cat.products {
            let ws: BTreeSet<String> = words(&p.name).into_iter().collect();
            for w in ws {
                *name_users.entry(w).or_default() += 1;
            }
        }
        let products = cat
            .products
            .iter()
            .map(|p| {
                let mut s: BTreeSet<String> = words(&p.spoken).into_iter().collect();
                s.insert(p.id.clone());
                s.extend(
                    words(&p.name)
                        .into_iter()
                        .filter(|w| name_users.get(w) == Some(&1)),
                );
                s.retain(|w| !STOP.contains(&w.as_str()));
                (p.id.clone(), s)
            })
            .collect();
        let d = cat.domain();
        let nouns = [(&d.noun, "camera"), (&d.nouns, "cameras")]
            .into_iter()
            .filter_map(|(n, c)| n.as_ref().map(|n| (n.to_lowercase(), c)))
            .filter(|(n, c)| n != c)
            .collect();
        Self {
            features,
            products,
            nouns,
        }
    }

    fn tokens(&self, text: &str) -> Vec<String> {
        words(text)
            .iter()
            .map(|w| match self.nouns.iter().find(|(n, _)| n == w) {
                Some((_, c)) => (*c).to_owned(),
                None => normalize(w),
            })
            .collect()
    }

    /// The first feature named, reading left to right (longest phrase first).
    pub fn first_feature(&self, toks: &[String]) -> Option<String> {
        (0..toks.len()).find_map(|i| {
            self.features
                .iter()
                .find(|(p, _)| toks[i..].starts_with(p))
                .map(|(_, f)| f.clone())
        })
    }

    /// The first product named.
    pub fn first_product(&self, toks: &[String]) -> Option<String> {
        toks.iter().find_map(|w| {
            self.products
                .iter()
                .find(|(_, s)| s.contains(w))
                .map(|(id, _)| id.clone())
        })
    }

    /// The meaning of a clerk utterance, `None` when nothing fits.
    pub fn interpret(&self, text: &str) -> Option<Meaning> {
        let toks = self.tokens(text);
        if toks.is_empty() {
            return None;
        }
        let product = self.first_product(&toks);
        if product.is_some() && count(&toks, cues::INTRODUCE) > 0 {
            return Some(meaning(k::INTRODUCE, None, product.as_deref()));
        }
        if let Some(f) = self.first_feature(&toks) {
            if count(&toks, cues::COMPARE) > 0 {
                return Some(meaning(k::COMPARE, Some(&f), product.as_deref()));
            }
            if count(&toks, cues::CONFIRM) > 0 {
                return Some(meaning(k::CONFIRM_NEED, Some(&f), None));
            }
            return Some(meaning(k::FEATURE, Some(&f), product.as_deref()));
        }
        let (intent, _) = best(&toks, cues::CLERK_OTHER)?;
        let p = (intent == k::INVITE_TRY).then_some(product).flatten();
        Some(meaning(intent, None, p.as_deref()))
    }

    /// The meaning of a customer utterance, `None` when nothing fits.
    pub fn interpret_customer(&self, text: &str) -> Option<Meaning> {
        let toks = self.tokens(text);
        if toks.is_empty() {
            return None;
        }
        if let Some(f) = self.first_feature(&toks) {
            let product = self.first_product(&toks);
            if count(&toks, cues::CUSTOMER_COMPARE) > 0 {
                return Some(meaning(c::COMPARE, Some(&f), product.as_deref()));
            }
            if count(&toks, cues::CUSTOMER_NEED) > 0 {
                return Some(meaning(c::NEED, Some(&f), None));
            }
            return Some(meaning(c::ASK_FEATURE, Some(&f), product.as_deref()));
        }
        let (intent, _) = best(&toks, cues::CUSTOMER_OTHER)?;
        Some(meaning(intent, None, None))
    }
}

/// Phrases too common in any talk to name a feature on their own.
fn generic(p: &[String]) -> bool {
    matches!(
        p.iter().map(String::as_str).collect::<Vec<_>>().as_slice(),
        ["has"]
            | ["gives", "you"]
            | ["offers"]
            | ["uses"]
            | ["comes", "with"]
            | ["does"]
            | ["is", "only"]
            | ["comes", "in"]
            | ["comes", "to"]
            | ["goes", "for"]
            | ["goes", "to"]
            | ["reaches"]
            | ["manages"]
            | ["shoots"]
            | ["records"]
            | ["comes", "in", "at"]
            | ["is", "available", "in"]
            | ["is", "sold", "in"]
            | ["is", "rated", "for"]
            | ["sells", "for"]
            | ["is", "priced", "at"]
            | ["shoots", "at"]
            | ["is", "built", "around"]
            | ["fits"]
            | ["weighs", "about"]
    )
}

/// The intent with the most cues present (the earlier on ties), if any.
fn best(toks: &[String], table: &[(&'static str, &[&str])]) -> Option<(&'static str, usize)> {
    let mut top: Option<(&'static str, usize)> = None;
    for (intent, list) in table {
        let n = count(toks, list);
        if n > 0 && top.is_none_or(|(_, b)| n > b) {
            top = Some((intent, n));
        }
    }
    top
}

/// Whether `said` is the true meaning `truth`: same intent, same feature
/// where the truth has one, and the same product where both name one (an
/// utterance that names none speaks of the camera at hand).
/// A comparison is judged on its feature, as [`crate::meaning::matches`] does.
pub fn same_meaning(said: &Meaning, truth: &Meaning) -> bool {
    let compare = truth.intent == k::COMPARE;
    said.intent == truth.intent
        && (truth.topic.is_none() || said.topic == truth.topic)
        && (compare
            || said.product.is_none()
            || truth.product.is_none()
            || said.product == truth.product)
}

//! The coder: maps a (possibly noisy) clerk utterance back to a meaning
//! through the simulator's own phrase templates and the catalog's product
//! and feature words, as the thesis's human coders judged robot speech.

use std::collections::{BTreeMap, BTreeSet};

use hri_shared::config::Catalog;
use hri_shared::record::Meaning;

use crate::meaning::{clerk as k, meaning};
use crate::phrases::{CLERK_TEMPLATES, aliases, words};

const STOP: &[&str] = &[
    "a", "an", "the", "and", "it", "is", "this", "one", "to", "of", "on", "in", "up", "about",
    "with", "per", "at", "over", "only", "built", "inch", "times", "photos",
];

/// Recurring recognizer confusions a coder would still understand.
const HEARD_AS: &[(&str, &str)] = &[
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
];

/// Template-based interpreter of clerk utterances.
#[derive(Debug, Clone)]
pub struct Interpreter {
    products: Vec<(String, BTreeSet<String>)>,
    features: Vec<(String, BTreeSet<String>)>,
    needs: BTreeMap<String, String>,
    templates: Vec<(&'static str, Vec<BTreeSet<String>>)>,
}

fn normalize(w: &str) -> String {
    HEARD_AS
        .iter()
        .find(|(h, _)| *h == w)
        .map(|(_, r)| (*r).to_owned())
        .unwrap_or_else(|| w.to_owned())
}

impl Interpreter {
    pub fn new(cat: &Catalog) -> Self {
        let products = cat
            .products
            .iter()
            .map(|p| {
                let mut s: BTreeSet<String> = words(&p.spoken).into_iter().collect();
                s.insert(p.id.clone());
                s.extend(words(&p.name).into_iter().take(2));
                for w in STOP {
                    s.remove(*w);
                }
                (p.id.clone(), s)
            })
            .collect();
        // A value word names a feature when no other feature's values use it.
        let mut users: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for p in &cat.products {
            for (f, v) in &p.features {
                for w in words(&v.text) {
                    users.entry(w).or_default().insert(f.clone());
                }
            }
        }
        let mut needs = BTreeMap::new();
        let features = cat
            .features
            .iter()
            .map(|f| {
                let mut s: BTreeSet<String> =
                    aliases(&f.id).iter().flat_map(|a| words(a)).collect();
                s.extend(words(&f.name));
                if let Some(n) = &f.need {
                    let nw = words(n);
                    if let Some(last) = nw.last() {
                        needs.insert(last.clone(), f.id.clone());
                    }
                    s.extend(nw);
                }
                for (w, fs) in &users {
                    if fs.len() == 1 && fs.contains(&f.id) && w.parse::<f64>().is_err() {
                        s.insert(w.clone());
                    }
                }
                for w in STOP
                    .iter()
                    .chain(&["good", "lots", "big", "in", "low", "long"])
                {
                    s.remove(*w);
                }
                (f.id.clone(), s)
            })
            .collect();
        let templates = CLERK_TEMPLATES
            .iter()
            .map(|(i, ts)| {
                let sets = ts
                    .iter()
                    .map(|t| {
                        t.split_whitespace()
                            .filter(|w| !w.starts_with('{'))
                            .flat_map(words)
                            .collect()
                    })
                    .collect();
                (*i, sets)
            })
            .collect();
        Self {
            products,
            features,
            needs,
            templates,
        }
    }

    fn first_match(list: &[(String, BTreeSet<String>)], toks: &[String]) -> Option<String> {
        toks.iter().find_map(|w| {
            list.iter()
                .find(|(_, s)| s.contains(w))
                .map(|(id, _)| id.clone())
        })
    }

    /// The meaning of a clerk utterance, `None` when nothing fits.
    pub fn interpret(&self, text: &str) -> Option<Meaning> {
        let toks: Vec<String> = words(text).iter().map(|w| normalize(w)).collect();
        if toks.is_empty() {
            return None;
        }
        let has = |w: &str| toks.iter().any(|t| t == w);
        let product = Self::first_match(&self.products, &toks);
        let score = |intent: &str| -> f64 {
            self.templates
                .iter()
                .filter(|(i, _)| *i == intent)
                .flat_map(|(_, sets)| sets)
                .filter(|s| !s.is_empty())
                .map(|s| s.iter().filter(|w| has(w)).count() as f64 / s.len() as f64)
                .fold(0.0, f64::max)
        };
        if let Some(f) = Self::first_match(&self.features, &toks) {
            let need_word = toks.iter().any(|w| self.needs.get(w) == Some(&f));
            let compare = ["versus", "while", "compared", "better"]
                .iter()
                .any(|w| has(w));
            if compare {
                let other = toks.iter().find_map(|w| {
                    self.products
                        .iter()
                        .find(|(_, s)| s.contains(w))
                        .map(|(id, _)| id.clone())
                });
                return Some(meaning(k::COMPARE, Some(&f), other.as_deref()));
            }
            if need_word && score(k::CONFIRM_NEED) >= 0.5 {
                return Some(meaning(k::CONFIRM_NEED, Some(&f), None));
            }
            return Some(meaning(k::FEATURE, Some(&f), product.as_deref()));
        }
        let intents = [
            k::GREET,
            k::OFFER_HELP,
            k::ASK_NEED,
            k::INTRODUCE,
            k::INVITE_TRY,
            k::LET_BROWSE,
            k::FAREWELL,
        ];
        let mut best = (0.0, k::GREET);
        for i in intents {
            let mut s = score(i);
            if i == k::INTRODUCE && product.is_some() {
                s += 0.3;
            }
            if s > best.0 {
                best = (s, i);
            }
        }
        if best.0 < 0.45 {
            return None;
        }
        let p = matches!(best.1, k::INTRODUCE | k::INVITE_TRY)
            .then_some(product)
            .flatten();
        Some(meaning(best.1, None, p.as_deref()))
    }
}

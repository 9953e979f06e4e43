//! What kind of shop a catalog belongs to: the words its talk is made of
//! beyond products and features (what the goods are called, why people
//! buy them, what they do with them) and how its clerks lead a visit.
//! Every field is optional; an absent one keeps the simulator's own
//! camera-shop wording, so a catalog without `[domain]` speaks as before.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// `[domain]` of a catalog.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// What one item is called in speech ("camera", "bike").
    #[serde(default)]
    pub noun: Option<String>,
    /// Its plural ("cameras", "bikes").
    #[serde(default)]
    pub nouns: Option<String>,
    /// Open word classes by name (`occasions`, `subjects`, `activities`,
    /// `places`, `people`, `praise`, `buyers`, `times`): replace the
    /// simulator's pool of that name. Earlier words are drawn more often.
    #[serde(default)]
    pub words: BTreeMap<String, Vec<String>>,
    /// Phrase templates by set name (see docs/config.md): replace the
    /// simulator's set of that name, e.g. the customer's reasons for
    /// coming or the clerk's question about the need.
    #[serde(default)]
    pub templates: BTreeMap<String, Vec<String>>,
    /// Feature ids each simulated demonstrator presents first, one list
    /// per demonstrator in turn (the camera demonstrators' own otherwise).
    #[serde(default)]
    pub feature_orders: Vec<Vec<String>>,
    /// How the clerks of this domain lead a visit.
    #[serde(default)]
    pub clerk: ClerkHabits,
}

/// The clerks' habits that depend on more than the customer's last act.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClerkHabits {
    /// Proactive moves follow the visit's history: at a product, the
    /// invitation to try comes before its features, and its main features
    /// in catalog order before any other feature or product; once the
    /// customer has asked the same feature of two products, the next
    /// proactive move compares them. Off: any undiscussed feature or
    /// product is a fine proactive move.
    #[serde(default)]
    pub history: bool,
    /// How many of the catalog's first features are a product's main ones
    /// (with `history`); 0 means 3.
    #[serde(default)]
    pub main_features: usize,
}

impl Domain {
    /// The pool named `name`, if the domain gives one.
    pub fn words(&self, name: &str) -> Option<&[String]> {
        self.words.get(name).map(Vec::as_slice)
    }

    /// The template set named `name`, if the domain gives one.
    pub fn templates(&self, name: &str) -> Option<&[String]> {
        self.templates.get(name).map(Vec::as_slice)
    }

    /// How many leading catalog features are main ones.
    pub fn main_features(&self) -> usize {
        if self.clerk.main_features == 0 {
            3
        } else {
            self.clerk.main_features
        }
    }
}

//! Session memory (after Doering et al. 2019, "Neural-network-based memory
//! for a social robot"): which speech clusters the clerk side has already
//! said in this visit. It is an input of every predictor (a multi-hot slot
//! of the decision step's vector) and a rule at decode time: after a
//! customer yield, a cluster that is a fact
//! ([`super::SpeechCluster::fact`]) is never said twice; in an answer it
//! is damped by a factor learned on held-out answers (a customer's
//! question may be asked again and answered again).
//!
//! Clusters stand for what was told, offered or asked about which product
//! and feature: the clustering groups clerk utterances by meaning, so "it
//! weighs 14 kilograms" and "only 14 kilograms" are one entry.

use std::collections::BTreeSet;

use hri_shared::record::Session;

use super::model::Model;
use super::space::target_formation;

/// One thing said: the speech cluster, and the product it was said about
/// (the target of the action's formation, `None` when it had none).
pub type Said = (u32, Option<String>);

/// What the robot has said in this visit, so a fact is not said twice (the "M" of DNN-3-AM).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Memory {
    said: BTreeSet<Said>,
}

impl Memory {
    /// An empty memory, as at a visit's start.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records that the clerk side said something of cluster `c` about
    /// `product`.
    pub fn insert(&mut self, c: u32, product: Option<&str>) {
        self.said.insert((c, product.map(str::to_owned)));
    }

    /// Whether cluster `c` was said, about anything.
    pub fn said(&self, c: u32) -> bool {
        self.said
            .range((c, None)..)
            .next()
            .is_some_and(|(k, _)| *k == c)
    }

    /// Whether cluster `c` was said about `product`.
    pub fn said_about(&self, c: u32, product: Option<&str>) -> bool {
        // A scan of `c`'s few entries rather than a lookup by an owned key:
        // the decode asks this of every class, and a key's String was an
        // allocation each time.
        self.said
            .range((c, None)..)
            .take_while(|(k, _)| *k == c)
            .any(|(_, p)| p.as_deref() == product)
    }

    /// Whether cluster `c` was said about `product`, an utterance said at
    /// no product (formed at no product) counting as said about the one
    /// at hand, and one at hand when the question names none: a fact
    /// told without a product is about the product at hand.
    pub fn said_near(&self, c: u32, product: Option<&str>) -> bool {
        match product {
            None => self.said(c),
            Some(_) => self.said_about(c, product) || self.said_about(c, None),
        }
    }

    /// Whether a cluster that `keep` accepts was said about `product`.
    pub fn said_at(&self, product: &str, keep: impl Fn(u32) -> bool) -> bool {
        self.said
            .iter()
            .any(|(c, p)| p.as_deref() == Some(product) && keep(*c))
    }

    /// True before anything was said.
    pub fn is_empty(&self) -> bool {
        self.said.is_empty()
    }

    /// The clusters said (about anything), ascending.
    pub fn clusters(&self) -> impl Iterator<Item = u32> + '_ {
        let mut last = None;
        self.said.iter().filter_map(move |(c, _)| {
            let new = last != Some(*c);
            last = Some(*c);
            new.then_some(*c)
        })
    }

    /// What every action of a session said (`None` for customer actions
    /// and silent ones), a clerk utterance joining the cluster of the
    /// nearest centroid: computed once per session, then
    /// [`Memory::before`] is a prefix.
    pub fn clerk_said(model: &Model, session: &Session) -> Vec<Option<Said>> {
        session
            .actions
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let sp = a.speech.as_ref().filter(|_| a.actor.is_clerk())?;
                let c = model.cluster_of_text(&sp.text)?;
                Some((c, target_formation(session, i).target))
            })
            .collect()
    }

    /// The memory of the actions before `upto`.
    pub fn before(said: &[Option<Said>], upto: usize) -> Self {
        let mut m = Self::new();
        for s in said[..upto.min(said.len())].iter().flatten() {
            m.said.insert(s.clone());
        }
        m
    }
}

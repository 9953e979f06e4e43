//! Where a fit reads its sessions, and what its first pass keeps of them.
//!
//! A fleet's learner holds tens of thousands of sessions in its store;
//! holding them all while the text models are fitted and the clerk's
//! speech is clustered is what made training at 20,000 sessions exceed
//! 2 GB. The fit therefore reads its sessions twice from a
//! [`SessionSource`] (the learner's is its session store, read one session
//! at a time), each pass keeping only what its stages need: the first the
//! speech ([`Utterances`]), which is also all that the wordings, the
//! answer model and the bundle read of a session later; the second the
//! decision points and their encoded rows. `policies` does no I/O: the
//! source is the caller's.

use std::collections::{BTreeSet, HashMap};

use hri_shared::record::Session;

use super::memory::Said;
use super::model::Model;
use super::space::target_formation;
use super::{Encoder, PredictError};
use crate::actions;

/// Sessions a fit may read more than once, in the same order each time.
pub trait SessionSource {
    /// Calls `each` with every session in order. A source may hand out
    /// sessions with or without truth: the fit drops it on receipt.
    fn for_each(&self, each: &mut dyn FnMut(Session)) -> Result<(), PredictError>;
}

impl SessionSource for &[Session] {
    fn for_each(&self, each: &mut dyn FnMut(Session)) -> Result<(), PredictError> {
        for s in self.iter() {
            each(s.without_truth());
        }
        Ok(())
    }
}

/// What the fit needs of the sessions' speech: each distinct text stored
/// once (recognized text repeats a lot), in the order the in-memory fit
/// met it, so the text models see the same documents; where each was said
/// and by whom, so the stages after the decision points (wordings, answer
/// model, bundle) read an utterance here rather than in its session.
pub(super) struct Utterances {
    /// Distinct texts; the lists below index them.
    texts: Vec<String>,
    /// Customer utterances, in session and action order.
    customer: Vec<u32>,
    /// (session, action) of each customer utterance.
    customer_refs: Vec<(usize, usize)>,
    /// Clerk utterances, in session and action order.
    clerk: Vec<u32>,
    /// (session, action) of each clerk utterance.
    pub(super) clerk_refs: Vec<(usize, usize)>,
    /// The product each clerk utterance was said at (the target of its
    /// action's target formation), an index of `products`.
    clerk_products: Vec<Option<u32>>,
    /// Distinct products.
    products: Vec<String>,
    /// Each session's id, for a cluster's source reference.
    pub(super) session_ids: Vec<String>,
    /// The stores the sessions came from, sorted, each once.
    pub(super) stores: Vec<String>,
    /// The landmark ids of every session (the encoder's one-hot slots).
    pub(super) landmarks: Vec<String>,
    /// Every session's clerk-clerk gaps, for the yield threshold.
    pub(super) gaps: Vec<(f64, f64)>,
}

impl Utterances {
    /// One pass over `source`, one session held at a time.
    pub(super) fn read(source: &dyn SessionSource) -> Result<Self, PredictError> {
        let mut index: HashMap<String, u32> = HashMap::new();
        let mut intern = |t: &str| -> u32 {
            if let Some(&k) = index.get(t) {
                return k;
            }
            let k = index.len() as u32;
            index.insert(t.to_owned(), k);
            k
        };
        let (mut customer, mut clerk, mut clerk_refs) = (Vec::new(), Vec::new(), Vec::new());
        let (mut customer_refs, mut clerk_products) = (Vec::new(), Vec::new());
        let mut products: Vec<String> = Vec::new();
        let mut session_ids = Vec::new();
        let mut gaps = Vec::new();
        let mut landmarks: BTreeSet<String> = BTreeSet::new();
        let mut stores: BTreeSet<String> = BTreeSet::new();
        source.for_each(&mut |s| {
            let si = session_ids.len();
            for (ai, a) in s.actions.iter().enumerate() {
                if let Some(sp) = &a.speech {
                    if a.actor.is_clerk() {
                        clerk.push(intern(&sp.text));
                        clerk_refs.push((si, ai));
                        let product = target_formation(&s, ai).target.map(|p| {
                            match products.iter().position(|q| *q == p) {
                                Some(k) => k as u32,
                                None => {
                                    products.push(p);
                                    (products.len() - 1) as u32
                                }
                            }
                        });
                        clerk_products.push(product);
                    } else {
                        customer.push(intern(&sp.text));
                        customer_refs.push((si, ai));
                    }
                }
            }
            gaps.extend(actions::clerk_gaps(&s));
            landmarks.extend(Encoder::landmarks_of(std::slice::from_ref(&s)));
            if !stores.contains(&s.header.store) {
                stores.insert(s.header.store.clone());
            }
            session_ids.push(s.header.session);
        })?;
        let mut texts = vec![String::new(); index.len()];
        for (t, k) in index {
            texts[k as usize] = t;
        }
        Ok(Self {
            texts,
            customer,
            customer_refs,
            clerk,
            clerk_refs,
            clerk_products,
            products,
            session_ids,
            stores: stores.into_iter().collect(),
            landmarks: landmarks.into_iter().collect(),
            gaps,
        })
    }

    /// How many sessions were read.
    pub(super) fn sessions(&self) -> usize {
        self.session_ids.len()
    }

    /// The text of clerk utterance `k` (an index of `clerk_refs`).
    pub(super) fn clerk_text(&self, k: usize) -> &str {
        &self.texts[self.clerk[k] as usize]
    }

    /// The product clerk utterance `k` was said at.
    pub(super) fn clerk_product(&self, k: usize) -> Option<&str> {
        self.clerk_products[k].map(|p| self.products[p as usize].as_str())
    }

    /// The clerk utterance said at action `ai` of session `si`, as an
    /// index of `clerk_refs`.
    pub(super) fn clerk_at(&self, si: usize, ai: usize) -> Option<usize> {
        self.clerk_refs.binary_search(&(si, ai)).ok()
    }

    /// What the clerk side said at action `ai` of session `si`.
    pub(super) fn clerk_speech(&self, si: usize, ai: usize) -> Option<&str> {
        self.clerk_at(si, ai).map(|k| self.clerk_text(k))
    }

    /// What anyone said at action `ai` of session `si`.
    pub(super) fn speech(&self, si: usize, ai: usize) -> Option<&str> {
        self.clerk_speech(si, ai).or_else(|| {
            let k = self.customer_refs.binary_search(&(si, ai)).ok()?;
            Some(self.texts[self.customer[k] as usize].as_str())
        })
    }

    /// [`super::memory::Memory::clerk_said`] of session `si`: the speech
    /// cluster and product of each clerk utterance, by action index (the
    /// list ends at its last clerk utterance, which
    /// [`super::memory::Memory::before`] reads the same).
    pub(super) fn clerk_said(&self, model: &Model, si: usize) -> Vec<Option<Said>> {
        let lo = self.clerk_refs.partition_point(|&(s, _)| s < si);
        let hi = self.clerk_refs.partition_point(|&(s, _)| s <= si);
        let mut out = Vec::new();
        for k in lo..hi {
            let ai = self.clerk_refs[k].1;
            out.resize(ai + 1, None);
            out[ai] = model
                .cluster_of_text(self.clerk_text(k))
                .map(|c| (c, self.clerk_product(k).map(str::to_owned)));
        }
        out
    }

    /// The customer utterances' texts, in order.
    pub(super) fn customer(&self) -> Vec<&str> {
        self.customer
            .iter()
            .map(|&k| self.texts[k as usize].as_str())
            .collect()
    }

    /// The clerk utterances' texts, in order.
    pub(super) fn clerk(&self) -> Vec<&str> {
        self.clerk
            .iter()
            .map(|&k| self.texts[k as usize].as_str())
            .collect()
    }
}

//! Session memory (after Doering et al. 2019, "Neural-network-based memory
//! for a social robot"): which speech clusters the clerk side has already
//! said in this visit. It is an input of every predictor (a multi-hot slot
//! of the decision step's vector) and a rule at decode time: a cluster
//! that is a fact ([`super::SpeechCluster::fact`]) is never said twice.
//!
//! Clusters stand for what was told, offered or asked about which product
//! and feature: the clustering groups clerk utterances by meaning, so "it
//! weighs 14 kilograms" and "only 14 kilograms" are one entry.

use std::collections::BTreeSet;

use hri_shared::record::Session;

use super::model::Model;

#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Memory {
    said: BTreeSet<u32>,
}

impl Memory {
    pub fn new() -> Self {
        Self::default()
    }

    /// Records that the clerk side said something of cluster `c`.
    pub fn insert(&mut self, c: u32) {
        self.said.insert(c);
    }

    pub fn said(&self, c: u32) -> bool {
        self.said.contains(&c)
    }

    pub fn is_empty(&self) -> bool {
        self.said.is_empty()
    }

    /// The clusters said, ascending.
    pub fn clusters(&self) -> impl Iterator<Item = u32> + '_ {
        self.said.iter().copied()
    }

    /// Records a clerk utterance heard as text (a human clerk's, in
    /// evaluation): it joins the cluster with the nearest centroid.
    pub fn observe(&mut self, model: &Model, text: &str) {
        if let Some(c) = model.cluster_of_text(text) {
            self.insert(c);
        }
    }

    /// The cluster of every clerk utterance of a session, by action index
    /// (`None` for customer actions and silent ones): computed once per
    /// session, then [`Memory::before`] is a prefix.
    pub fn clerk_clusters(model: &Model, session: &Session) -> Vec<Option<u32>> {
        session
            .actions
            .iter()
            .map(|a| {
                a.speech
                    .as_ref()
                    .filter(|_| a.actor.is_clerk())
                    .and_then(|sp| model.cluster_of_text(&sp.text))
            })
            .collect()
    }

    /// The memory of the actions before `upto`.
    pub fn before(clusters: &[Option<u32>], upto: usize) -> Self {
        let mut m = Self::new();
        for c in clusters[..upto.min(clusters.len())].iter().flatten() {
            m.insert(*c);
        }
        m
    }
}

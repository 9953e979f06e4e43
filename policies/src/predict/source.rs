//! Where a fit reads its sessions, and what its first pass keeps of them.
//!
//! A fleet's learner holds tens of thousands of sessions in its store;
//! holding them all while the text models are fitted and the clerk's
//! speech is clustered is what made training at 20,000 sessions exceed
//! 2 GB. The fit therefore reads its sessions in passes from a
//! [`SessionSource`] (the learner's is its session store, read one session
//! at a time), and each pass keeps only what its stage needs. `policies`
//! does no I/O: the source is the caller's.

use std::collections::{BTreeSet, HashMap};

use hri_shared::record::Session;

use super::{Encoder, PredictError};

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

/// Every session of `source`, without truth.
pub(super) fn load(source: &dyn SessionSource) -> Result<Vec<Session>, PredictError> {
    let mut out = Vec::new();
    source.for_each(&mut |s| out.push(strip(s)))?;
    Ok(out)
}

fn strip(mut s: Session) -> Session {
    for a in &mut s.actions {
        a.truth = None;
    }
    s
}

/// What the abstraction stage needs of the sessions: their speech, each
/// distinct text stored once (recognized text repeats a lot), in the order
/// the in-memory fit met it, so the text models see the same documents.
pub(super) struct Utterances {
    /// Distinct texts; the lists below index them.
    texts: Vec<String>,
    /// Customer utterances, in session and action order.
    customer: Vec<u32>,
    /// Clerk utterances, in session and action order.
    clerk: Vec<u32>,
    /// (session, action) of each clerk utterance.
    pub(super) clerk_refs: Vec<(usize, usize)>,
    /// Each session's id, for a cluster's source reference.
    pub(super) session_ids: Vec<String>,
    /// The landmark ids of every session (the encoder's one-hot slots).
    pub(super) landmarks: Vec<String>,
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
        let mut session_ids = Vec::new();
        let mut landmarks: BTreeSet<String> = BTreeSet::new();
        source.for_each(&mut |s| {
            let si = session_ids.len();
            for (ai, a) in s.actions.iter().enumerate() {
                if let Some(sp) = &a.speech {
                    if a.actor.is_clerk() {
                        clerk.push(intern(&sp.text));
                        clerk_refs.push((si, ai));
                    } else {
                        customer.push(intern(&sp.text));
                    }
                }
            }
            landmarks.extend(Encoder::landmarks_of(std::slice::from_ref(&s)));
            session_ids.push(s.header.session);
        })?;
        let mut texts = vec![String::new(); index.len()];
        for (t, k) in index {
            texts[k as usize] = t;
        }
        Ok(Self {
            texts,
            customer,
            clerk,
            clerk_refs,
            session_ids,
            landmarks: landmarks.into_iter().collect(),
        })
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

//! The learner fits from its session store in passes (one session read at
//! a time) rather than from every session held at once; the bundle must
//! not notice: the same records fitted from memory and streamed from a
//! real session store give the same bytes, for a network and for the
//! neighbour baseline, each reading the sessions twice (the speech, then
//! the decision points and their rows) and never holding them all.

use std::cell::Cell;

use hri_fleet::SessionStore;
use hri_fleet::train::{StoredSessions, training_entries};
use hri_policies::predict::{self, FitConfig, PredictError, PredictorKind, SessionSource};
use hri_policies::text::Dim;
use hri_shared::config::StoreLayout;
use hri_shared::record::Session;
use hri_sim::SimParams;

fn sessions(n: u64, seed: u64) -> Vec<Session> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-b.toml"
    );
    let store = StoreLayout::load(path.as_ref()).unwrap();
    hri_sim::human_sessions(&store, &SimParams::default(), n, seed)
}

fn small(kind: PredictorKind) -> FitConfig {
    let mut fit = FitConfig::new(kind);
    fit.customer_text.dim = Dim::Fixed(24);
    fit.clerk_text.dim = Dim::Fixed(24);
    fit.keywords.lsa.dim = Dim::Fixed(16);
    fit.train.max_epochs = 6;
    fit.seed = 3;
    fit
}

/// A store source that counts its passes.
struct Counted<'a> {
    inner: StoredSessions<'a>,
    passes: Cell<usize>,
}

impl SessionSource for Counted<'_> {
    fn for_each(&self, each: &mut dyn FnMut(Session)) -> Result<(), PredictError> {
        self.passes.set(self.passes.get() + 1);
        self.inner.for_each(each)
    }
}

#[test]
fn a_fit_streamed_from_the_store_gives_the_bytes_of_the_fit_in_memory() {
    let dir = tempfile::tempdir().unwrap();
    let store = SessionStore::open(dir.path()).unwrap();
    let records = sessions(24, 11);
    for s in &records {
        store.put("robot-1", s).unwrap();
    }
    let (entries, _) = training_entries(&store, false, 0).unwrap();
    assert_eq!(entries.len(), records.len());
    // The store gives them in id order; memory must be in the same order.
    let by_id: Vec<Session> = entries
        .iter()
        .map(|e| {
            records
                .iter()
                .find(|s| s.header.session == e.session)
                .unwrap()
                .clone()
        })
        .collect();
    for (kind, passes) in [(PredictorKind::Dnn3Am, 2), (PredictorKind::Nn, 2)] {
        let cfg = small(kind);
        let (_, in_memory) = predict::fit(&by_id, &cfg, &mut |_| {}).unwrap();
        let source = Counted {
            inner: StoredSessions {
                store: &store,
                entries: &entries,
            },
            passes: Cell::new(0),
        };
        let (m, streamed) = predict::fit_from(&source, &cfg, &mut |_| {}).unwrap();
        assert_eq!(m.sessions, records.len());
        assert!(m.decision_points > 100, "{} points", m.decision_points);
        assert!(
            in_memory == streamed,
            "{}: streamed bundle differs",
            kind.as_str()
        );
        assert_eq!(source.passes.get(), passes, "{}: passes", kind.as_str());
    }
}

#[test]
fn a_session_the_store_cannot_read_fails_the_fit_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let store = SessionStore::open(dir.path()).unwrap();
    for s in &sessions(4, 12) {
        store.put("robot-1", s).unwrap();
    }
    let (entries, _) = training_entries(&store, false, 0).unwrap();
    // The store keeps its files under `<data dir>/sessions/`.
    let file = dir.path().join("sessions").join(&entries[2].path);
    std::fs::write(file, "not a record\n").unwrap();
    let source = StoredSessions {
        store: &store,
        entries: &entries,
    };
    let err = predict::fit_from(&source, &small(PredictorKind::Nb1), &mut |_| {}).unwrap_err();
    let text = err.to_string();
    assert!(
        matches!(err, PredictError::Source(_))
            && text.contains(&entries[2].path.display().to_string()),
        "{text}"
    );
}

/// A source whose second pass loses its last session: the second pass's
/// rows would then disagree with the first pass's speech.
struct Shrinking<'a> {
    sessions: &'a [Session],
    passes: Cell<usize>,
}

impl SessionSource for Shrinking<'_> {
    fn for_each(&self, each: &mut dyn FnMut(Session)) -> Result<(), PredictError> {
        self.passes.set(self.passes.get() + 1);
        let n = self.sessions.len() - usize::from(self.passes.get() > 1);
        for s in &self.sessions[..n] {
            each(s.clone());
        }
        Ok(())
    }
}

#[test]
fn a_source_that_changes_between_passes_fails_the_fit() {
    let records = sessions(6, 13);
    let source = Shrinking {
        sessions: &records,
        passes: Cell::new(0),
    };
    let err = predict::fit_from(&source, &small(PredictorKind::Nb1), &mut |_| {}).unwrap_err();
    assert!(
        matches!(&err, PredictError::Source(t) if t.contains("6 sessions, then 5")),
        "{err}"
    );
}

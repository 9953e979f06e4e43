//! The retrieval row replays what a clerk really said: every text it
//! speaks is a training clerk utterance, named by its source, and on its
//! own training visits it finds the very context it was given.

mod common;

use hri_policies::predict::{PredictorKind, Runtime, evaluate, fit};

#[test]
fn retrieval_replays_training_utterances_and_finds_its_own_contexts() {
    let train = common::sessions(12, 21);
    let (_, bytes) = fit(&train, &common::tiny(PredictorKind::Retrieval), &mut |_| {}).unwrap();
    let (manifest, rt) = Runtime::load(&bytes).unwrap();
    assert_eq!(manifest.predictor, "retrieval");
    let lines = evaluate(&rt, &train).unwrap();
    let (mut spoken, mut same) = (0, 0);
    for e in &lines {
        let Some(p) = &e.line.predicted else { continue };
        let (Some(text), Some(src)) = (&p.text, &p.source) else {
            continue;
        };
        spoken += 1;
        let s = train
            .iter()
            .find(|s| s.header.session == src.session)
            .expect("the source is a training visit");
        let said = s.actions[src.index].speech.as_ref().map(|sp| &sp.text);
        assert_eq!(said, Some(text), "{src:?} did not say {text:?}");
        assert!(s.actions[src.index].actor.is_clerk());
        same += usize::from(e.line.actual.as_ref().and_then(|a| a.text.as_ref()) == Some(text));
    }
    assert!(spoken > 20, "{spoken} spoken predictions");
    // Contexts repeat (a yield at the same place with the same memory),
    // so not every point finds its own answer, but most do.
    assert!(
        same * 10 > spoken * 6,
        "{same} of {spoken} replayed the clerk's own words"
    );
}

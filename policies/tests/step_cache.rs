//! The edge's step cache changes no decision: every decision point of
//! unseen visits decided in order through one cache (as the edge does)
//! gives the probabilities and decision of the uncached path, and the
//! cache is really read.

mod common;

use hri_policies::predict::{
    Memory, PredictorKind, Runtime, StepCache, fit, history_inputs, memory_horizon, training_set,
};

fn decide_all_twice(kind: PredictorKind) {
    let train = common::sessions(12, 1);
    let mut cfg = common::tiny(kind);
    cfg.train.max_epochs = 3;
    let (_, bytes) = fit(&train, &cfg, &mut |_| {}).unwrap();
    let (_, rt) = Runtime::load(&bytes).unwrap();
    let model = rt.model();
    let test = common::sessions(4, 2);
    let mut cache = StepCache::new();
    let mut points = 0;
    for (s, (steps, dps)) in
        test.iter()
            .zip(training_set(&test, model.yields, model.yield_threshold))
    {
        cache.clear();
        let said = Memory::clerk_said(model, s);
        for dp in &dps {
            let history = history_inputs(s, &steps, dp);
            let memory = Memory::before(&said, memory_horizon(&steps, dp));
            let plain = rt.decide_in(&history, &memory).unwrap();
            let cached = rt.decide_in_cached(&history, &memory, &mut cache).unwrap();
            assert_eq!(plain, cached, "{kind:?} at {:?}", dp.history);
            points += 1;
        }
    }
    let (hits, misses) = cache.counts();
    assert!(points > 20, "{points} decision points");
    // Consecutive points share history steps (offline, one in three:
    // the window moves by a clerk and a customer action).
    assert!(5 * hits > hits + misses, "{hits} hits, {misses} misses");
}

#[test]
fn cached_steps_decide_as_the_encoder_does_through_tract() {
    decide_all_twice(PredictorKind::Dnn3Am);
}

#[test]
fn cached_steps_decide_as_the_encoder_does_for_naive_bayes() {
    decide_all_twice(PredictorKind::Nb3);
}

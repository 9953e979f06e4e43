//! Session records from the simulator's true states: one action per
//! utterance or movement start, with truth on every action.

use hri_shared::config::StoreLayout;
use hri_shared::record::{Action, Actor, Meaning, Speech, Truth};

use crate::walk::Walker;
use crate::world::{formation, target_formation};

/// What an action says and means.
pub struct ActionSpec<'a> {
    pub t: f64,
    pub actor: Actor,
    pub text: Option<String>,
    pub clean: Option<String>,
    pub moved: bool,
    pub meaning: Option<&'a Meaning>,
}

/// One record action with the current true spatial states and formations.
pub fn action(
    spec: ActionSpec<'_>,
    store: &StoreLayout,
    customer: &Walker,
    clerk: &Walker,
) -> Action {
    let m = spec.meaning;
    Action {
        t: spec.t,
        actor: spec.actor,
        speech: spec.text.map(|text| Speech {
            text,
            keywords: None,
        }),
        moved: spec.moved,
        customer: customer.state(),
        shopkeeper: clerk.state(),
        formation: formation(store, customer, clerk),
        target_formation: spec
            .actor
            .is_clerk()
            .then(|| target_formation(store, customer, clerk)),
        truth: Some(Truth {
            intent: m.map(|m| m.intent.clone()),
            topic: m.and_then(|m| m.topic.clone()),
            product: m.and_then(|m| m.product.clone()),
            clean_text: spec.clean,
            acceptable: Vec::new(),
            verdict: None,
        }),
    }
}

//! Session records from the simulator's true states: one action per
//! utterance or movement start, with truth on every action.

use hri_shared::config::StoreLayout;
use hri_shared::record::{Action, Actor, Meaning, Speech, Truth};

use crate::walk::Walker;
use crate::world::{formation, target_formation};

/// What an action says and means.
pub struct ActionSpec<'a> {
    /// Simulated seconds.
    pub t: f64,
    /// Who acted.
    pub actor: Actor,
    /// The recognized text, `None` for a silent action.
    pub text: Option<String>,
    /// The words said, before noise (kept in truth).
    pub clean: Option<String>,
    /// The action starts a walk.
    pub moved: bool,
    /// The true meaning, `None` where none is known (a robot's uninterpreted speech).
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

//! The customer's half of a tick: its utterance ending (an action, heard
//! by the clerk, scored for ASR correctness) and its next move (an
//! utterance begun, or a silent walk that is an action at once).

use crate::asr::recognize;
use crate::clerk::Heard;
use crate::customer::CustomerObs;
use crate::interpret::same_meaning;
use crate::mcap_out::{SpeechMsg, TruthMsg};
use crate::meaning::meaning;
use crate::phrases::customer_text;
use crate::record_out::{ActionSpec, action};
use crate::world::{Role, is_display, stand_point};
use hri_shared::record::Actor;

use super::{SessionRun, Utterance, speed};

impl SessionRun<'_> {
    /// A customer utterance that ends now becomes an action (and the
    /// customer may walk off after it).
    pub(super) fn end_customer_utterance(&mut self) {
        let t = self.t;
        let Some(u) = self.customer_utterance.take_if(|u| t >= u.t_end) else {
            return;
        };
        let (store, params) = (self.visit.store, self.visit.params);
        let moved = match &u.then_go {
            Some(to) => {
                let (pt, f) = stand_point(store, to, Role::Customer, &mut self.rng);
                let v = speed(params, &mut self.rng);
                self.customer_body.go(to, pt, f, v, &mut self.rng)
            }
            None => false,
        };
        let m = u
            .meaning
            .clone()
            .unwrap_or_else(|| meaning("unknown", None, None));
        self.actions.push(action(
            ActionSpec {
                t,
                actor: Actor::Customer,
                text: Some(u.text.clone()),
                clean: Some(u.clean.clone()),
                moved,
                meaning: Some(&m),
            },
            store,
            &self.customer_body,
            &self.clerk_body,
        ));
        let i = self.actions.len() - 1;
        self.judge.customer(i, &m, store, &mut self.actions);
        self.judge.measures.asr_utterances += 1;
        // ASR correctness (ch. 2.6): the coder still understands what was meant.
        let understood = self
            .visit
            .interpreter
            .interpret_customer(&u.text)
            .is_some_and(|x| same_meaning(&x, &m));
        self.judge.measures.asr_ok += usize::from(understood);
        self.heard.push(Heard {
            text: u.text.clone(),
            t_start: u.t_start,
            t_end: u.t_end,
            meaning: self.clerk_hears_truth.then(|| m.clone()),
        });
        if let Some(l) = &mut self.log {
            l.speech.push(SpeechMsg {
                t_start: u.t_start,
                t_end: u.t_end,
                role: "customer",
                text: u.text.clone(),
            });
            l.truth.push(TruthMsg::new(t, "customer", &m, &u.clean));
        }
    }

    /// The customer perceives and acts: begins an utterance or a walk.
    pub(super) fn customer_turn(&mut self, arrived: bool) {
        let (store, params, t) = (self.visit.store, self.visit.params, self.t);
        let (me, clerk) = (&self.customer_body, &self.clerk_body);
        let at = (!me.is_moving()).then_some(me.last.as_str());
        let act = {
            let ca = self.clerk_act.as_ref().map(|(m, ok)| (m.as_ref(), *ok));
            let near = me.pose.dist(clerk.pose) < 2.0 || clerk.destination() == me.destination();
            let obs = CustomerObs {
                t,
                clerk_act: ca,
                clerk_speaking: self.clerk_utterance.is_some(),
                speaking: self.customer_utterance.is_some(),
                clerk_near: near,
                at,
                arrived,
            };
            self.customer.tick(&obs, store, params, &mut self.rng)
        };
        self.clerk_act = None;
        if let Some(m) = act.say {
            if self.customer_utterance.is_none() {
                let clean =
                    customer_text(&m, &store.catalog, self.customer.advanced, &mut self.rng);
                let text = recognize(&clean, &params.asr, &mut self.rng);
                let dur = clean.split_whitespace().count() as f64 / params.speech_rate.max(0.5);
                self.customer_utterance = Some(Utterance {
                    clean,
                    text,
                    meaning: Some(m),
                    extra: Vec::new(),
                    t_start: t,
                    t_end: t + dur,
                    then_go: act.go,
                });
            }
            return;
        }
        let Some(to) = act.go else { return };
        let (pt, f) = stand_point(store, &to, Role::Customer, &mut self.rng);
        let v = speed(params, &mut self.rng);
        if !self.customer_body.go(&to, pt, f, v, &mut self.rng) {
            return;
        }
        let m = act
            .walk_meaning
            .unwrap_or_else(|| meaning("walk", None, Some(&to)));
        self.actions.push(action(
            ActionSpec {
                t,
                actor: Actor::Customer,
                text: None,
                clean: None,
                moved: true,
                meaning: Some(&m),
            },
            store,
            &self.customer_body,
            &self.clerk_body,
        ));
        let i = self.actions.len() - 1;
        self.judge
            .ctx
            .customer_place(Some(&to), is_display(store, &to));
        self.last_place = Some(to);
        self.judge.customer(i, &m, store, &mut self.actions);
        self.customer_moved = Some(m);
    }
}

//! The clerk's half of a tick: its utterance ending (an action the judge
//! scores, which the customer then perceives) and its next decision from
//! what it perceives (an utterance begun, or a silent walk).

use hri_shared::config::StoreLayout;
use hri_shared::record::Meaning;
use rand_chacha::ChaCha8Rng;

use crate::asr::recognize;
use crate::clerk::{Clerk, Goal, Perception, Scene};
use crate::mcap_out::{SpeechMsg, TruthMsg};
use crate::meaning::{clerk as k, meaning};
use crate::record_out::{ActionSpec, action};
use crate::walk::{Pose, Walker};
use crate::world::{Role, is_display, nearest_landmark, stand_point};

use super::{SessionRun, Utterance};

impl SessionRun<'_> {
    /// A clerk utterance that ends now becomes an action, judged.
    pub(super) fn end_clerk_utterance(&mut self) {
        let t = self.t;
        let Some(u) = self.clerk_utterance.take_if(|u| t >= u.t_end) else {
            return;
        };
        let moved = match &u.then_go {
            Some(g) => go_clerk(
                self.visit.store,
                &mut self.clerk_body,
                g,
                self.clerk_speed,
                &mut self.rng,
            ),
            None => false,
        };
        let ok = self.clerk_action(
            Some((&u.text, &u.clean)),
            moved,
            u.meaning.as_ref(),
            &u.extra,
        );
        self.clerk_act = Some((u.meaning.clone(), ok));
        if let Some(l) = &mut self.log {
            let role = self.actor.as_str();
            l.speech.push(SpeechMsg {
                t_start: u.t_start,
                t_end: u.t_end,
                role,
                text: u.text.clone(),
            });
            if let Some(m) = &u.meaning {
                l.truth.push(TruthMsg::new(t, role, m, &u.clean));
            }
        }
    }

    /// The clerk perceives and acts: begins an utterance, or walks in silence.
    pub(super) fn clerk_turn(&mut self, clerk: &mut dyn Clerk) {
        let (store, params, t) = (self.visit.store, self.visit.params, self.t);
        let scene = self.clerk_sees_truth.then(|| Scene {
            customer: self.customer_body.state(),
            clerk: self.clerk_body.state(),
            customer_moved: self.customer_moved.take(),
        });
        self.customer_moved = None;
        let dec = clerk.tick(&Perception {
            t,
            heard: &self.heard,
            customer: self.customer_present.then_some(self.customer_body.pose),
            me: self.clerk_body.pose,
            speaking: self.clerk_utterance.is_some(),
            customer_speaking: self.customer_utterance.is_some(),
            moving: self.clerk_body.is_moving(),
            scene: scene.as_ref(),
        });
        self.heard.clear();
        if let Some(say) = dec.say.filter(|s| !s.text.trim().is_empty()) {
            if self.clerk_utterance.is_none() {
                // A human's speech reaches the record through the recognizer;
                // a robot's text is exact but must be understood by the coder.
                let (meaning, text) = if self.human {
                    let text = recognize(&say.text, &params.asr, &mut self.rng);
                    (say.meaning.clone(), text)
                } else {
                    (
                        self.visit.interpreter.interpret(&say.text),
                        say.text.clone(),
                    )
                };
                let dur = say.text.split_whitespace().count() as f64 / params.speech_rate.max(0.5);
                self.clerk_utterance = Some(Utterance {
                    clean: say.text,
                    text,
                    meaning,
                    extra: say.extra,
                    t_start: t,
                    t_end: t + dur,
                    then_go: dec.go,
                });
            }
            return;
        }
        let Some(g) = dec.go else { return };
        if !go_clerk(
            store,
            &mut self.clerk_body,
            &g,
            self.clerk_speed,
            &mut self.rng,
        ) {
            return;
        }
        let to = self.clerk_body.destination().to_owned();
        let m = if is_display(store, &to) {
            meaning(k::FOLLOW, None, Some(&to))
        } else {
            meaning(k::FOLLOW, None, None)
        };
        let ok = self.clerk_action(None, true, Some(&m), &[]);
        self.clerk_act = Some((Some(m), ok));
    }

    /// Records a clerk action, has the judge score it; whether it was acceptable.
    pub(super) fn clerk_action(
        &mut self,
        speech: Option<(&str, &str)>,
        moved: bool,
        m: Option<&Meaning>,
        extra: &[String],
    ) -> bool {
        let store = self.visit.store;
        let spec = ActionSpec {
            t: self.t,
            actor: self.actor,
            text: speech.map(|s| s.0.to_owned()),
            clean: speech.map(|s| s.1.to_owned()),
            moved,
            meaning: m,
        };
        self.actions
            .push(action(spec, store, &self.customer_body, &self.clerk_body));
        let i = self.actions.len() - 1;
        let (acc, ok) = self
            .judge
            .clerk(i, m, extra, self.t, store, &mut self.actions);
        if let Some(tr) = self.actions[i].truth.as_mut() {
            tr.acceptable = acc;
        }
        ok
    }
}

fn go_clerk(
    store: &StoreLayout,
    body: &mut Walker,
    g: &Goal,
    speed: f64,
    rng: &mut ChaCha8Rng,
) -> bool {
    let (to, pt, f) = match g {
        Goal::Landmark(l) if store.landmark(l).is_some() => {
            let (pt, f) = stand_point(store, l, Role::Clerk, rng);
            (l.clone(), pt, f)
        }
        Goal::Landmark(_) => return false,
        Goal::Point { x, y } => {
            let p = Pose {
                x: x.clamp(0.0, store.size.width),
                y: y.clamp(0.0, store.size.depth),
                theta: 0.0,
            };
            (nearest_landmark(store, &p).to_owned(), (p.x, p.y), None)
        }
    };
    body.go(&to, pt, f, speed, rng)
}

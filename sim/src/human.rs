//! The simulated human clerk: hears true meanings, keeps the interaction
//! history and acts on the judge's rules in its own style and timing
//! (answers within 2.5 s, a proactive action about 3-4 s after its
//! previous one when the customer stays silent, nothing unprompted while
//! the customer walks, long waits before approaching a browsing customer).

use hri_shared::config::StoreLayout;

use crate::world::{DOOR, SERVICE_COUNTER};
use std::sync::Arc;

use hri_shared::record::{Actor, Meaning};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::clerk::{Clerk, Decision, Goal, Perception, Say};
use crate::context::{Context, best_for};
use crate::meaning::{any_matches, clerk as k, customer as c, meaning};
use crate::params::SimParams;
use crate::phrases::{Style, clerk_text};
use crate::world::is_display;

#[derive(Debug, Clone)]
struct Plan {
    due: f64,
    say: Option<Say>,
    meaning: Meaning,
    /// Unprompted (timed from a silence), not an answer.
    proactive: bool,
}

/// A human demonstrator.
#[derive(Debug, Clone)]
pub struct HumanClerk {
    store: Arc<StoreLayout>,
    params: SimParams,
    /// How this demonstrator speaks and how proactive it is.
    pub style: Style,
    rng: ChaCha8Rng,
    ctx: Context,
    plan: Option<Plan>,
    last_end: f64,
    was_speaking: bool,
    customer_place: Option<String>,
    my_place: Option<String>,
    /// Whether this visit's customer is greeted on entering.
    greet_at_door: Option<bool>,
    customer_stopped: bool,
}

impl HumanClerk {
    /// A clerk with its own random stream (`seed`), so two demonstrators in one run
    /// never share draws.
    pub fn new(store: &StoreLayout, params: &SimParams, style: Style, seed: u64) -> Self {
        Self {
            store: Arc::new(store.clone()),
            params: params.clone(),
            style,
            rng: ChaCha8Rng::seed_from_u64(seed),
            ctx: Context::default(),
            plan: None,
            last_end: 0.0,
            was_speaking: false,
            customer_place: None,
            my_place: None,
            greet_at_door: None,
            customer_stopped: false,
        }
    }

    /// Chooses what to do next and when, from the current history.
    fn replan(&mut self, t: f64) {
        self.plan = None;
        let store = Arc::clone(&self.store);
        let cur = self.ctx.product.clone();
        let chosen: Option<(Meaning, f64)> = match self.ctx.request.clone() {
            Some(r) => {
                let quick = self
                    .rng
                    .random_range(0.2..self.params.answer_delay_max.max(0.3));
                let topic = r.topic.as_deref();
                match r.intent.as_str() {
                    c::ENTER => {
                        // Decided once per visit: replans must not re-roll it.
                        let browse = self
                            .ctx
                            .customer_place
                            .as_deref()
                            .is_some_and(|l| is_display(&store, l));
                        let greet_now = *self.greet_at_door.get_or_insert_with(|| {
                            !browse
                                || self
                                    .rng
                                    .random_bool(self.params.greet_browsing.clamp(0.0, 1.0))
                        });
                        if greet_now {
                            let m = if self.rng.random_bool(0.8) {
                                k::GREET
                            } else {
                                k::OFFER_HELP
                            };
                            Some((meaning(m, None, None), self.rng.random_range(1.0..3.0)))
                        } else {
                            // Heading for a camera: let them browse before approaching (ch. 2.5.5.1).
                            let wait = self.rng.random_range(
                                self.params.approach_wait.0..self.params.approach_wait.1,
                            );
                            Some((meaning(k::OFFER_HELP, None, None), wait))
                        }
                    }
                    c::GREET => Some((meaning(k::OFFER_HELP, None, None), quick)),
                    c::NEED => {
                        let best = topic.and_then(|f| best_for(&store.catalog, f));
                        let m = if self.rng.random_bool(0.4) {
                            meaning(k::CONFIRM_NEED, topic, None)
                        } else if best == cur.as_deref() {
                            meaning(k::FEATURE, topic, best)
                        } else {
                            meaning(k::INTRODUCE, None, best)
                        };
                        Some((m, quick))
                    }
                    c::YES if self.ctx.confirming.is_some() => {
                        let f = self.ctx.confirming.clone();
                        let best = f.as_deref().and_then(|f| best_for(&store.catalog, f));
                        let m = if best == cur.as_deref() {
                            meaning(k::FEATURE, f.as_deref(), best)
                        } else {
                            meaning(k::INTRODUCE, None, best)
                        };
                        Some((m, quick))
                    }
                    c::ASK_FEATURE
                    | c::COMPARE
                    | c::ASK_OTHER
                    | c::LEAVE_ALONE
                    | c::THANKS_BYE
                    | c::LEAVE => self
                        .ctx
                        .acceptable(&store)
                        .into_iter()
                        .next()
                        .map(|m| (m, quick)),
                    c::WALK if self.ctx.left_alone => None,
                    c::WALK if !self.ctx.engaged => {
                        let wait = self
                            .rng
                            .random_range(self.params.approach_wait.0..self.params.approach_wait.1);
                        Some((meaning(k::OFFER_HELP, None, None), wait))
                    }
                    c::WALK => {
                        let p = r.product.as_deref();
                        // Often the clerk just follows and lets the customer
                        // speak first (table 2.4, step 5).
                        let m = if p.is_some_and(|p| !self.ctx.introduced.contains(p))
                            && self
                                .rng
                                .random_bool(self.params.introduce_on_walk.clamp(0.0, 1.0))
                        {
                            meaning(k::INTRODUCE, None, p)
                        } else {
                            meaning(k::FOLLOW, None, p)
                        };
                        Some((m, self.rng.random_range(0.3..1.5)))
                    }
                    // "Oh, ok": often, not always, the cue to go on (ch. 3.3.5).
                    c::BACKCHANNEL if !self.takes_up_backchannel() => None,
                    _ => self.proactive(t),
                }
            }
            None => self.proactive(t),
        };
        let Some((m, delay)) = chosen else {
            return;
        };
        // Extra facts are volunteered when answering (ch. 3.3.5); an
        // unprompted statement is one fact.
        let extra = if delay.is_nan() {
            Vec::new()
        } else {
            self.extra_facts(&m)
        };
        let say = (m.intent != k::FOLLOW).then(|| Say {
            text: clerk_text(
                &m,
                &extra,
                cur.as_deref(),
                &store.catalog,
                &self.style,
                &mut self.rng,
            ),
            meaning: Some(m.clone()),
            extra,
        });
        let due = if delay.is_nan() {
            // Proactive: after a silence since the last utterance of either side.
            let (lo, hi) = self.params.proactive_silence;
            let gap = self.rng.random_range(lo..hi.max(lo + 0.01));
            let gap = if self.style.proactive { gap } else { gap * 1.3 };
            (self.last_end + gap).max(t + 0.2)
        } else {
            t + delay
        };
        self.plan = Some(Plan {
            due,
            say,
            meaning: m,
            proactive: delay.is_nan(),
        });
    }

    /// A proactive choice (delay NaN: timed from the last utterance).
    fn proactive(&mut self, t: f64) -> Option<(Meaning, f64)> {
        let v: Vec<Meaning> = self
            .ctx
            .proactive(&self.store)
            .into_iter()
            .filter(|m| m.intent != k::WAIT)
            .collect();
        if v.is_empty() {
            return None;
        }
        if !self.ctx.engaged {
            // A browsing customer is left alone for a while before the approach.
            let w = self
                .rng
                .random_range(self.params.approach_wait.0..self.params.approach_wait.1);
            let m = v
                .iter()
                .find(|m| m.intent == k::OFFER_HELP)
                .cloned()
                .unwrap_or(v[0].clone());
            return Some((m, (self.last_end + w - t).max(0.5)));
        }
        if !self.style.proactive && self.rng.random_bool(0.15) {
            return None;
        }
        let v = self.in_my_order(v);
        let here = self.ctx.product.clone().unwrap_or_default();
        let talked = self
            .ctx
            .discussed
            .iter()
            .filter(|(p, _)| *p == here)
            .count();
        let m = match v
            .iter()
            .find(|m| m.intent == k::INTRODUCE && m.product.as_deref() != Some(&here))
        {
            Some(other) if talked >= 4 && self.rng.random_bool(0.2) => other.clone(),
            _ if v.len() > 2
                && (v[0].intent == k::INVITE_TRY || self.rng.random_bool(0.2))
                && self.rng.random_bool(0.5) =>
            {
                v[1].clone()
            }
            _ => v[0].clone(),
        };
        Some((m, f64::NAN))
    }

    /// `v` with its feature statements in this demonstrator's order of
    /// presentation: the customer's need first, then the features the
    /// demonstrator likes to talk about, then the rest as they were.
    fn in_my_order(&self, mut v: Vec<Meaning>) -> Vec<Meaning> {
        let slots: Vec<usize> = (0..v.len())
            .filter(|&i| v[i].intent == k::FEATURE)
            .collect();
        let mut feats: Vec<Meaning> = slots.iter().map(|&i| v[i].clone()).collect();
        feats.sort_by_key(|m| self.rank(m.topic.as_deref().unwrap_or("")));
        for (i, m) in slots.into_iter().zip(feats) {
            v[i] = m;
        }
        v
    }

    /// Where feature `f` comes in this demonstrator's order.
    fn rank(&self, f: &str) -> usize {
        if self.ctx.need.as_deref() == Some(f) {
            return 0;
        }
        self.style
            .feature_order
            .iter()
            .position(|x| x == f)
            .map_or(usize::MAX, |i| i + 1)
    }

    /// Whether a backchannel is answered with a proactive action.
    fn takes_up_backchannel(&mut self) -> bool {
        let p = self.params.backchannel_reply;
        let p = if self.style.proactive { p } else { p * 0.75 };
        self.rng.random_bool(p.clamp(0.0, 1.0))
    }

    fn extra_facts(&mut self, m: &Meaning) -> Vec<String> {
        if m.intent != k::FEATURE || !self.rng.random_bool(self.style.long.clamp(0.0, 1.0)) {
            return Vec::new();
        }
        let p = m
            .product
            .clone()
            .or(self.ctx.product.clone())
            .unwrap_or_default();
        let n = self.rng.random_range(1..=2);
        let mut fresh: Vec<String> = self
            .ctx
            .undiscussed(&self.store.catalog, &p)
            .into_iter()
            .filter(|f| Some(f) != m.topic.as_ref())
            .collect();
        fresh.sort_by_key(|f| self.rank(f));
        fresh.truncate(n);
        fresh
    }

    /// Where the clerk goes with an action of meaning `m`.
    fn goal_of(&self, m: &Meaning) -> Option<Goal> {
        let to = match m.intent.as_str() {
            k::INTRODUCE | k::FOLLOW => m.product.clone(),
            k::FAREWELL | k::LET_BROWSE => Some(SERVICE_COUNTER.to_owned()),
            k::GREET => None,
            _ => self.customer_place.clone().filter(|p| p.as_str() != DOOR),
        }?;
        (Some(&to) != self.my_place.as_ref()).then_some(Goal::Landmark(to))
    }
}

impl Clerk for HumanClerk {
    fn actor(&self) -> Actor {
        Actor::Shopkeeper
    }
    fn id(&self) -> String {
        self.style.id.clone()
    }
    fn hears_truth(&self) -> bool {
        true
    }
    fn reset(&mut self) {
        self.ctx = Context::default();
        self.plan = None;
        self.customer_place = None;
        self.greet_at_door = None;
        self.customer_stopped = false;
    }

    fn tick(&mut self, p: &Perception<'_>) -> Decision {
        let mut event = false;
        if let Some(scene) = p.scene {
            // A customer who has just stopped gets a moment before the clerk
            // speaks up on their own.
            if scene.customer.at.is_some() && !self.customer_stopped {
                let (lo, hi) = self.params.arrival_pause;
                let pause = self.rng.random_range(lo..hi.max(lo + 0.01));
                self.last_end = self.last_end.max(p.t + pause);
                event = true;
            }
            self.customer_stopped = scene.customer.at.is_some();
            let place = scene.customer.at.clone().or(scene.customer.to.clone());
            if place != self.customer_place {
                self.customer_place = place.clone();
                let disp = place.as_deref().is_some_and(|l| is_display(&self.store, l));
                self.ctx.customer_place(place.as_deref(), disp);
                event = true;
            }
            self.my_place = scene.clerk.at.clone().or(scene.clerk.to.clone());
            if let Some(m) = &scene.customer_moved {
                self.ctx.on_customer(m);
                event = true;
            }
        }
        for h in p.heard {
            self.last_end = self.last_end.max(h.t_end);
            if let Some(m) = &h.meaning {
                self.ctx.on_customer(m);
                event = true;
            }
        }
        if self.was_speaking && !p.speaking {
            self.last_end = p.t;
            event = true;
        }
        self.was_speaking = p.speaking;
        if event {
            self.replan(p.t);
        }
        // Nothing unprompted while the customer is on the way somewhere.
        let walking = p.scene.is_some() && !self.customer_stopped;
        let due = self
            .plan
            .as_ref()
            .is_some_and(|pl| p.t >= pl.due && !(pl.proactive && walking));
        if !due || p.speaking || p.customer_speaking {
            return Decision::nothing();
        }
        let Some(plan) = self.plan.take() else {
            return Decision::nothing();
        };
        // A plan made earlier may no longer fit what happened since.
        let ok = self.ctx.acceptable(&self.store);
        if !any_matches(&plan.meaning, &ok, self.ctx.product.as_deref()) {
            self.replan(p.t);
            return Decision::nothing();
        }
        let extra = plan
            .say
            .as_ref()
            .map(|s| s.extra.clone())
            .unwrap_or_default();
        self.ctx.on_clerk(&plan.meaning, &extra);
        let go = self.goal_of(&plan.meaning);
        if plan.say.is_none() && go.is_none() {
            return Decision::nothing();
        }
        if plan.say.is_none() {
            self.last_end = p.t;
            self.replan(p.t);
        }
        Decision { say: plan.say, go }
    }
}

//! Simulated customers of the thesis's kinds (need-based, curious,
//! window-shopping, quiet; novice or advanced): where they walk, what they
//! ask, and how they react to whatever clerk serves them.

use std::collections::BTreeSet;

use hri_shared::config::StoreLayout;

use crate::world::{DOOR, SERVICE_COUNTER};
use hri_shared::record::Meaning;
use rand::Rng;
use rand::seq::SliceRandom;
use serde::{Deserialize, Serialize};

use crate::meaning::{clerk as k, customer as c, meaning};
use crate::params::SimParams;
use crate::world::is_display;

/// The thesis's customer scenarios (need-based, curious, window-shopping)
/// and a quiet one; each asks, walks and answers differently.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// Looks for one feature.
    NeedBased,
    /// Interested in several cameras.
    Curious,
    /// Wants to browse alone.
    WindowShopping,
    /// Reads the spec sheet and plays with the camera, says little.
    Quiet,
}

/// What the customer perceives at one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct CustomerObs<'a> {
    /// Now, simulated seconds.
    pub t: f64,
    /// A clerk utterance (or silent move) that ended this tick: its meaning
    /// (`None` when it could not be understood) and whether it answered
    /// the customer's open request.
    pub clerk_act: Option<(Option<&'a Meaning>, bool)>,
    /// The clerk is speaking now (some customers wait for it to finish).
    pub clerk_speaking: bool,
    /// Still saying something.
    pub speaking: bool,
    /// The clerk stands within conversation distance, or is coming over.
    pub clerk_near: bool,
    /// Standing at this landmark (`None` while walking).
    pub at: Option<&'a str>,
    /// Reached the landmark walked to this tick.
    pub arrived: bool,
}

/// What the customer does: say something, walk somewhere, or both (says, then walks).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CustomerAct {
    /// An utterance to begin now, `None` for none.
    pub say: Option<Meaning>,
    /// A landmark id to walk to (after the utterance, if both), `None` to stay.
    pub go: Option<String>,
    /// The meaning of a walk without words (enter, walk, leave).
    pub walk_meaning: Option<Meaning>,
}

#[derive(Debug, Clone, PartialEq)]
enum Next {
    Say(Meaning),
    Walk(String),
    /// Look whether the clerk came over; call them otherwise.
    Check,
}

/// One simulated customer: a kind, a questioning budget and a plan of what to do
/// next, driven by [`Customer::tick`].
#[derive(Debug, Clone, PartialEq)]
pub struct Customer {
    /// How this customer behaves.
    pub kind: Kind,
    /// Knows cameras: asks with feature names rather than plain words.
    pub advanced: bool,
    /// The feature they look for, `None` when they have no particular need.
    pub need: Option<String>,
    questions: usize,
    displays: Vec<String>,
    asked: BTreeSet<(String, String)>,
    next: Option<(f64, Next)>,
    awaiting: Option<(Meaning, f64, u32)>,
    here: Option<String>,
    said_alone: bool,
    leaving: bool,
    entered: bool,
    checks: u32,
    /// For the action due at this time: whether to talk over the clerk.
    interrupt: Option<(f64, bool)>,
}

impl Customer {
    /// A new customer drawn from the mix of [`SimParams::kind_weights`].
    pub fn sample<R: Rng + ?Sized>(store: &StoreLayout, p: &SimParams, rng: &mut R) -> Self {
        let w = p.kind_weights;
        let total: f64 = w.iter().sum::<f64>().max(f64::MIN_POSITIVE);
        let mut r = rng.random_range(0.0..1.0) * total;
        let mut i = 0;
        while i < 3 && r >= w[i] {
            r -= w[i];
            i += 1;
        }
        let kind = [
            Kind::NeedBased,
            Kind::Curious,
            Kind::WindowShopping,
            Kind::Quiet,
        ][i];
        let needs: Vec<&str> = store
            .catalog
            .features
            .iter()
            .filter(|f| f.need.is_some())
            .map(|f| f.id.as_str())
            .collect();
        let need = (!needs.is_empty()).then(|| needs[rng.random_range(0..needs.len())].to_owned());
        let questions = match kind {
            Kind::NeedBased => rng.random_range(8..=11),
            Kind::Curious => rng.random_range(9..=12),
            Kind::Quiet => rng.random_range(4..=7),
            Kind::WindowShopping => rng.random_range(0..=2),
        };
        let mut displays: Vec<String> = store.displays().map(|l| l.id.clone()).collect();
        displays.shuffle(rng);
        Self {
            kind,
            advanced: rng.random_bool(p.advanced.clamp(0.0, 1.0)),
            need: need.filter(|_| kind == Kind::NeedBased || rng.random_bool(0.3)),
            questions,
            displays,
            asked: BTreeSet::new(),
            next: None,
            awaiting: None,
            here: None,
            said_alone: false,
            leaving: false,
            entered: false,
            checks: 0,
            interrupt: None,
        }
    }

    /// Decided to leave: the visit ends when they reach the door.
    pub fn is_leaving(&self) -> bool {
        self.leaving
    }

    fn plan<R: Rng + ?Sized>(&mut self, t: f64, lo: f64, hi: f64, n: Next, rng: &mut R) {
        self.next = Some((t + rng.random_range(lo..hi), n));
    }

    /// The customer's action at one tick, from what it perceives.
    pub fn tick<R: Rng + ?Sized>(
        &mut self,
        o: &CustomerObs<'_>,
        store: &StoreLayout,
        p: &SimParams,
        rng: &mut R,
    ) -> CustomerAct {
        let t = o.t;
        if !self.entered {
            self.entered = true;
            let first = if self.kind == Kind::NeedBased && rng.random_bool(0.35) {
                SERVICE_COUNTER.to_owned()
            } else {
                self.displays
                    .first()
                    .cloned()
                    .unwrap_or(SERVICE_COUNTER.to_owned())
            };
            return CustomerAct {
                say: None,
                go: Some(first),
                walk_meaning: Some(meaning(c::ENTER, None, None)),
            };
        }
        if self.leaving {
            return CustomerAct::default();
        }
        if o.arrived {
            self.here = o.at.map(str::to_owned);
            self.checks = 0;
            let (lo, hi) = match self.kind {
                Kind::WindowShopping | Kind::Quiet => (8.0, 20.0),
                _ => (1.0, 3.0),
            };
            if self.next.is_none() || matches!(self.next, Some((_, Next::Walk(_)))) {
                self.plan(t, lo, hi, Next::Check, rng);
            }
        }
        if let Some((m, answered)) = o.clerk_act {
            if answered {
                self.awaiting = None;
            }
            // Still waiting for an answer: only a question back is taken up.
            let asks_back = m.is_some_and(|m| {
                matches!(
                    m.intent.as_str(),
                    k::OFFER_HELP | k::ASK_NEED | k::CONFIRM_NEED | k::INTRODUCE
                )
            });
            if self.awaiting.is_none() || asks_back {
                self.react(t, m, o, store, p, rng);
            }
        }
        if o.speaking {
            // Patience runs from the end of one's own question, however long it is.
            if let Some(a) = &mut self.awaiting {
                a.1 = t;
            }
            return CustomerAct::default();
        }
        // Not answered: rephrase or repeat, at most twice, then go on.
        if let Some((m, since, tries)) = self.awaiting.clone()
            && !o.clerk_speaking
            && t > since + p.patience
        {
            if tries < 2 {
                self.awaiting = Some((m.clone(), t, tries + 1));
                return CustomerAct {
                    say: Some(m),
                    ..Default::default()
                };
            }
            self.awaiting = None;
            self.continue_after(t, p, rng);
        }
        let due = matches!(self.next, Some((d, _)) if t >= d);
        if !due {
            return CustomerAct::default();
        }
        if o.clerk_speaking {
            // Whether to talk over the clerk is decided once per action, not
            // per tick: a long clerk turn must not make interrupting certain.
            let d = self.next.as_ref().map(|(d, _)| *d);
            if self.interrupt.map(|(at, _)| at) != d {
                let yes = rng.random_bool(p.interrupt.clamp(0.0, 1.0));
                self.interrupt = d.map(|d| (d, yes));
            }
            if !self.interrupt.is_some_and(|(_, yes)| yes) {
                return CustomerAct::default();
            }
        }
        let Some((_, next)) = self.next.take() else {
            return CustomerAct::default();
        };
        // Waiting for an answer: no new question (patience handles it).
        if self.awaiting.is_some() && next == Next::Check {
            return CustomerAct::default();
        }
        self.perform(t, next, o, store, p, rng)
    }

    fn react<R: Rng + ?Sized>(
        &mut self,
        t: f64,
        m: Option<&Meaning>,
        o: &CustomerObs<'_>,
        store: &StoreLayout,
        p: &SimParams,
        rng: &mut R,
    ) {
        let Some(m) = m else {
            self.continue_after(t, p, rng);
            return;
        };
        let here = o.at.map(str::to_owned).or(self.here.clone());
        match m.intent.as_str() {
            k::OFFER_HELP | k::ASK_NEED => {
                let say = match self.kind {
                    Kind::WindowShopping if !self.said_alone => meaning(c::LEAVE_ALONE, None, None),
                    Kind::Quiet => meaning(c::UNSURE, None, None),
                    _ => match &self.need {
                        Some(n) => meaning(c::NEED, Some(n), None),
                        None if m.intent == k::OFFER_HELP => {
                            return self.plan(t, 0.8, 2.0, Next::Check, rng);
                        }
                        None => meaning(c::UNSURE, None, None),
                    },
                };
                self.plan(t, 0.5, 1.5, Next::Say(say), rng);
            }
            k::CONFIRM_NEED => self.plan(t, 0.3, 1.0, Next::Say(meaning(c::YES, None, None)), rng),
            k::INTRODUCE | k::FOLLOW => match &m.product {
                Some(q) if Some(q) != here.as_ref() && store.landmark(q).is_some() => {
                    self.plan(t, 0.3, 1.2, Next::Walk(q.clone()), rng);
                }
                _ => self.continue_after(t, p, rng),
            },
            k::LET_BROWSE => {
                let n = self.other_display(store, here.as_deref());
                match n {
                    Some(d) => self.plan(t, 8.0, 20.0, Next::Walk(d), rng),
                    None => self.plan(t, 8.0, 20.0, Next::Walk(DOOR.to_owned()), rng),
                }
            }
            k::FAREWELL | k::GREET if self.next.is_some() => {}
            _ => self.continue_after(t, p, rng),
        }
    }

    /// After the clerk spoke: a backchannel, silence (yielding the floor), the next question or leaving.
    fn continue_after<R: Rng + ?Sized>(&mut self, t: f64, p: &SimParams, rng: &mut R) {
        if self.said_alone && self.kind == Kind::WindowShopping {
            return;
        }
        let silent = match self.kind {
            Kind::Quiet => 0.3,
            Kind::WindowShopping => 0.6,
            _ => 0.05,
        };
        let r: f64 = rng.random();
        if r < p.backchannel {
            self.plan(
                t,
                0.4,
                1.4,
                Next::Say(meaning(c::BACKCHANNEL, None, None)),
                rng,
            );
        } else if r < p.backchannel + silent {
            self.plan(t, 6.0, 12.0, Next::Check, rng);
        } else {
            self.plan(t, 0.3, 1.2, Next::Check, rng);
        }
    }

    fn perform<R: Rng + ?Sized>(
        &mut self,
        t: f64,
        next: Next,
        o: &CustomerObs<'_>,
        store: &StoreLayout,
        p: &SimParams,
        rng: &mut R,
    ) -> CustomerAct {
        match next {
            Next::Say(m) => {
                if matches!(m.intent.as_str(), c::BACKCHANNEL | c::UNSURE) {
                    // Goes on if the clerk lets the remark pass.
                    self.plan(t, 2.5, 5.0, Next::Check, rng);
                }
                self.say(t, m)
            }
            Next::Walk(to) => self.walk(&to),
            Next::Check => {
                if self.questions == 0 || self.kind == Kind::WindowShopping && self.said_alone {
                    return self.leave(rng);
                }
                if !o.clerk_near && self.kind != Kind::WindowShopping {
                    self.checks += 1;
                    let r: f64 = rng.random();
                    if r < p.ask_from_afar {
                        // Asks across the room, as customers did with the robot.
                    } else if r < p.ask_from_afar + p.greet || self.checks > 2 {
                        return self.say(t, meaning(c::GREET, None, None));
                    } else {
                        self.plan(t, 4.0, 8.0, Next::Check, rng);
                        return CustomerAct::default();
                    }
                }
                if self.kind == Kind::WindowShopping && !o.clerk_near {
                    return match self.other_display(store, o.at) {
                        Some(d) if rng.random_bool(0.6) => self.walk(&d),
                        _ => self.leave(rng),
                    };
                }
                self.question(t, o, store, rng)
            }
        }
    }

    fn question<R: Rng + ?Sized>(
        &mut self,
        t: f64,
        o: &CustomerObs<'_>,
        store: &StoreLayout,
        rng: &mut R,
    ) -> CustomerAct {
        let here = o.at.filter(|l| is_display(store, l)).map(str::to_owned);
        let Some(here) = here else {
            let m = match &self.need {
                Some(n) if rng.random_bool(0.7) => meaning(c::NEED, Some(n), None),
                _ => meaning(c::ASK_OTHER, None, None),
            };
            self.questions = self.questions.saturating_sub(1);
            return self.say(t, m);
        };
        let r: f64 = rng.random();
        let curious = self.kind == Kind::Curious;
        if r < if curious { 0.12 } else { 0.04 }
            && let Some(d) = self.other_display(store, Some(&here))
        {
            return self.walk(&d);
        }
        self.questions = self.questions.saturating_sub(1);
        if r < 0.2 {
            let others: Vec<String> = store
                .displays()
                .map(|l| l.id.clone())
                .filter(|d| *d != here)
                .collect();
            if r < 0.16 && !others.is_empty() {
                let f = self.feature_to_ask(store, &here, rng);
                let other = others[rng.random_range(0..others.len())].clone();
                return self.say(t, meaning(c::COMPARE, Some(&f), Some(&other)));
            }
            return self.say(t, meaning(c::ASK_OTHER, None, None));
        }
        let f = self.feature_to_ask(store, &here, rng);
        self.asked.insert((here.clone(), f.clone()));
        self.say(t, meaning(c::ASK_FEATURE, Some(&f), Some(&here)))
    }

    fn feature_to_ask<R: Rng + ?Sized>(
        &self,
        store: &StoreLayout,
        here: &str,
        rng: &mut R,
    ) -> String {
        if let Some(n) = &self.need
            && !self.asked.contains(&(here.to_owned(), n.clone()))
        {
            return n.clone();
        }
        let fresh: Vec<&str> = store
            .catalog
            .features
            .iter()
            .map(|f| f.id.as_str())
            .filter(|f| !self.asked.contains(&(here.to_owned(), (*f).to_owned())))
            .collect();
        let all: Vec<&str> = store
            .catalog
            .features
            .iter()
            .map(|f| f.id.as_str())
            .collect();
        let v = if fresh.is_empty() { all } else { fresh };
        v[rng.random_range(0..v.len())].to_owned()
    }

    fn other_display(&self, store: &StoreLayout, here: Option<&str>) -> Option<String> {
        let v: Vec<&String> = self
            .displays
            .iter()
            .filter(|d| Some(d.as_str()) != here && store.landmark(d).is_some())
            .collect();
        v.first().map(|d| (*d).clone())
    }

    fn say(&mut self, t: f64, m: Meaning) -> CustomerAct {
        match m.intent.as_str() {
            c::BACKCHANNEL | c::YES | c::UNSURE => {}
            c::LEAVE_ALONE => self.said_alone = true,
            _ => self.awaiting = Some((m.clone(), t, 0)),
        }
        CustomerAct {
            say: Some(m),
            ..Default::default()
        }
    }

    fn walk(&mut self, to: &str) -> CustomerAct {
        // The display moves to the back of the list: visit the others first.
        if let Some(i) = self.displays.iter().position(|d| d == to) {
            let d = self.displays.remove(i);
            self.displays.push(d);
        }
        self.here = None;
        CustomerAct {
            say: None,
            go: Some(to.to_owned()),
            walk_meaning: Some(meaning(c::WALK, None, Some(to))),
        }
    }

    fn leave<R: Rng + ?Sized>(&mut self, rng: &mut R) -> CustomerAct {
        self.leaving = true;
        self.awaiting = None;
        let silent = self.kind == Kind::WindowShopping && rng.random_bool(0.5);
        CustomerAct {
            say: (!silent).then(|| meaning(c::THANKS_BYE, None, None)),
            go: Some(DOOR.to_owned()),
            walk_meaning: silent.then(|| meaning(c::LEAVE, None, None)),
        }
    }
}

//! The interaction history of one visit and what a clerk may correctly do
//! next: the judge's rules, shared by the simulated human clerk (who acts
//! on them) and the evaluator (who scores anyone against them).

use std::collections::BTreeSet;

use hri_shared::config::{Better, Catalog, LandmarkKind, StoreLayout};
use hri_shared::record::Meaning;

use crate::meaning::{clerk as k, customer as c, meaning};

/// What has happened so far, from true (or, for a robot, interpreted) meanings.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Context {
    /// The customer's landmark, or where they walk to.
    pub customer_place: Option<String>,
    /// The camera at hand: the customer's display, else the last one discussed.
    pub product: Option<String>,
    /// The customer has talked with the clerk beyond greetings (a walk or a
    /// backchannel does not count).
    pub engaged: bool,
    /// The clerk greeted or offered help.
    pub greeted: bool,
    /// Cameras the clerk has presented.
    pub introduced: BTreeSet<String>,
    /// Cameras the clerk has invited the customer to try.
    pub invited: BTreeSet<String>,
    /// (product, feature) pairs already stated.
    pub discussed: BTreeSet<(String, String)>,
    /// The feature the customer said they look for, `None` until they say it.
    pub need: Option<String>,
    /// The clerk asked what the customer looks for.
    pub asked_need: bool,
    /// The feature the clerk is confirming as the need, `None` once any other action follows.
    pub confirming: Option<String>,
    /// The customer asked to be left alone.
    pub left_alone: bool,
    /// The clerk said goodbye.
    pub farewell: bool,
    /// The customer said goodbye or walked out.
    pub gone: bool,
    /// The camera the clerk just introduced, where the customer may follow.
    pub guided: Option<String>,
    /// The latest customer action still awaiting a response.
    pub request: Option<Meaning>,
    /// The customer just followed the clerk to the camera it introduced:
    /// the clerk may go on there, or let them look first.
    pub followed: bool,
    /// (product, feature) pairs the customer asked about, in order.
    pub asked: Vec<(String, String)>,
    /// (feature, product, other product) comparisons the clerk made.
    pub compared: BTreeSet<(String, String, String)>,
}

impl Context {
    /// The customer's place changed (`display` tells whether it is a product).
    pub fn customer_place(&mut self, place: Option<&str>, display: bool) {
        self.customer_place = place.map(str::to_owned);
        if display {
            self.product = self.customer_place.clone();
        }
    }

    /// A customer acted with meaning `m`: it becomes the open request.
    pub fn on_customer(&mut self, m: &Meaning) {
        // Following the clerk to the camera being introduced answers the
        // clerk; it asks for nothing new.
        if m.intent == c::WALK && m.product.is_some() && m.product == self.guided {
            self.guided = None;
            self.followed = true;
            return;
        }
        self.followed = false;
        match m.intent.as_str() {
            c::NEED => {
                self.need = m.topic.clone();
                self.engaged = true;
            }
            c::LEAVE_ALONE => self.left_alone = true,
            c::LEAVE | c::THANKS_BYE => self.gone = true,
            c::ENTER | c::WALK | c::BACKCHANNEL => {}
            _ => self.engaged = true,
        }
        if let (c::WALK, Some(p)) = (m.intent.as_str(), &m.product) {
            self.product = Some(p.clone());
        }
        if m.intent == c::ASK_FEATURE
            && let (Some(p), Some(f)) = (m.product.clone().or(self.product.clone()), &m.topic)
        {
            self.asked.push((p, f.clone()));
        }
        self.request = Some(m.clone());
    }

    /// A clerk acted with meaning `m`; `extra` are features it also stated.
    pub fn on_clerk(&mut self, m: &Meaning, extra: &[String]) {
        self.followed = false;
        let product = m.product.clone().or_else(|| self.product.clone());
        match m.intent.as_str() {
            k::GREET | k::OFFER_HELP => self.greeted = true,
            k::ASK_NEED => self.asked_need = true,
            k::CONFIRM_NEED => self.confirming = m.topic.clone(),
            k::INTRODUCE => {
                if let Some(p) = &m.product {
                    self.introduced.insert(p.clone());
                    self.product = Some(p.clone());
                    self.guided = Some(p.clone());
                }
            }
            k::INVITE_TRY => {
                if let Some(p) = product.clone() {
                    self.invited.insert(p);
                }
            }
            k::FAREWELL => self.farewell = true,
            k::COMPARE => {
                if let (Some(f), Some(here), Some(other)) =
                    (&m.topic, self.product.clone(), m.product.clone())
                {
                    self.compared
                        .insert((f.clone(), here.clone(), other.clone()));
                    self.compared.insert((f.clone(), other, here));
                }
            }
            _ => {}
        }
        if m.intent != k::CONFIRM_NEED {
            self.confirming = None;
        }
        if !matches!(m.intent.as_str(), k::INTRODUCE | k::FOLLOW | k::WAIT) {
            self.guided = None;
        }
        if let Some(p) = product.filter(|_| m.intent == k::FEATURE) {
            for f in m.topic.iter().chain(extra) {
                self.discussed.insert((p.clone(), f.clone()));
            }
        }
        if m.intent != k::WAIT {
            self.engaged |= !matches!(m.intent.as_str(), k::GREET | k::FOLLOW);
            self.request = None;
        }
    }

    /// Every meaning that would be a correct clerk action now.
    pub fn acceptable(&self, store: &StoreLayout) -> Vec<Meaning> {
        let cat = &store.catalog;
        let cur = self.product.as_deref();
        let Some(r) = &self.request else {
            let mut v = self.proactive(store);
            if self.followed && !v.iter().any(|m| m.intent == k::WAIT) {
                v.push(meaning(k::WAIT, None, None));
            }
            return v;
        };
        let topic = r.topic.as_deref();
        match r.intent.as_str() {
            c::ENTER => {
                let mut v = vec![
                    meaning(k::GREET, None, None),
                    meaning(k::OFFER_HELP, None, None),
                ];
                // One heading for a camera may be left to browse (ch. 2.5.5.1).
                if self.customer_place.as_deref().is_some_and(|l| {
                    store
                        .landmark(l)
                        .is_some_and(|l| l.kind == LandmarkKind::Display)
                }) {
                    v.push(meaning(k::WAIT, None, None));
                }
                v
            }
            c::GREET => vec![
                meaning(k::OFFER_HELP, None, None),
                meaning(k::GREET, None, None),
                meaning(k::ASK_NEED, None, None),
            ],
            c::NEED => {
                let best = topic.and_then(|f| best_for(cat, f));
                vec![
                    meaning(k::CONFIRM_NEED, topic, None),
                    meaning(k::INTRODUCE, None, best),
                    meaning(k::FEATURE, topic, best),
                ]
            }
            c::YES if self.confirming.is_some() => {
                let f = self.confirming.as_deref();
                let best = f.and_then(|f| best_for(cat, f));
                vec![
                    meaning(k::INTRODUCE, None, best),
                    meaning(k::FEATURE, f, best),
                ]
            }
            c::ASK_FEATURE => vec![meaning(k::FEATURE, topic, r.product.as_deref().or(cur))],
            c::COMPARE => vec![meaning(k::COMPARE, topic, r.product.as_deref())],
            c::ASK_OTHER => {
                let others = self.others(cat, cur);
                others
                    .iter()
                    .map(|p| meaning(k::INTRODUCE, None, Some(p)))
                    .collect()
            }
            c::LEAVE_ALONE => vec![meaning(k::LET_BROWSE, None, None)],
            c::THANKS_BYE | c::LEAVE => vec![meaning(k::FAREWELL, None, None)],
            c::WALK if self.left_alone => vec![
                meaning(k::WAIT, None, None),
                meaning(k::FOLLOW, None, r.product.as_deref()),
            ],
            c::WALK => {
                let p = r.product.as_deref();
                let mut v = vec![meaning(k::FOLLOW, None, p)];
                if p.is_some_and(|p| !self.introduced.contains(p)) {
                    v.push(meaning(k::INTRODUCE, None, p));
                }
                if !self.engaged {
                    v.push(meaning(k::WAIT, None, None));
                    v.push(meaning(k::OFFER_HELP, None, None));
                }
                v
            }
            // Backchannels, unsure answers, a "yes" to nothing: the clerk
            // may keep the floor or let the customer go on.
            _ => {
                let mut v = self.proactive(store);
                if !v.iter().any(|m| m.intent == k::WAIT) {
                    v.push(meaning(k::WAIT, None, None));
                }
                v
            }
        }
    }

    /// What a clerk may do on its own initiative (after a yield), in the
    /// order a good clerk would: introduce, invite to try, then features.
    pub fn proactive(&self, store: &StoreLayout) -> Vec<Meaning> {
        let cat = &store.catalog;
        let wait = vec![meaning(k::WAIT, None, None)];
        if self.farewell || self.gone || self.left_alone {
            return wait;
        }
        let at_display = self
            .customer_place
            .as_deref()
            .and_then(|l| store.landmark(l))
            .is_some_and(|l| l.kind == LandmarkKind::Display);
        let mut v = Vec::new();
        if !self.engaged {
            v.push(meaning(k::WAIT, None, None));
            v.push(meaning(k::OFFER_HELP, None, None));
        }
        if !at_display {
            if self.need.is_none() && !self.asked_need {
                v.push(meaning(k::ASK_NEED, None, None));
            }
            for p in self.others(cat, None) {
                v.push(meaning(k::INTRODUCE, None, Some(&p)));
            }
            if !self.greeted {
                v.push(meaning(k::OFFER_HELP, None, None));
            }
            v.dedup();
            return v;
        }
        let Some(p) = self.product.as_deref() else {
            return v;
        };
        if !self.introduced.contains(p) {
            v.push(meaning(k::INTRODUCE, None, Some(p)));
            return v;
        }
        if cat.domain().clerk.history
            && let Some(m) = self.next_in_sequence(cat, p)
        {
            v.push(m);
            return v;
        }
        if !self.invited.contains(p) {
            v.push(meaning(k::INVITE_TRY, None, Some(p)));
        }
        for f in self.undiscussed(cat, p) {
            v.push(meaning(k::FEATURE, Some(&f), Some(p)));
        }
        if self.need.is_none() && !self.asked_need {
            v.push(meaning(k::ASK_NEED, None, None));
        }
        for q in self.others(cat, Some(p)) {
            v.push(meaning(k::INTRODUCE, None, Some(&q)));
        }
        v
    }

    /// A history-dependent clerk's one proactive move at product `p` while
    /// it has a sequence to follow (`None` once it is free to move on):
    /// a comparison once the customer asked the same feature of `p` and
    /// another product, else the invitation to try, else `p`'s next main
    /// feature (the need first, then catalog order).
    fn next_in_sequence(&self, cat: &Catalog, p: &str) -> Option<Meaning> {
        for (q, f) in self.asked.iter().filter(|(q, _)| q != p) {
            let here = self.asked.iter().any(|(x, g)| x == p && g == f);
            if here
                && !self
                    .compared
                    .contains(&(f.clone(), p.to_owned(), q.clone()))
            {
                return Some(meaning(k::COMPARE, Some(f), Some(q)));
            }
        }
        if !self.invited.contains(p) {
            return Some(meaning(k::INVITE_TRY, None, Some(p)));
        }
        let main: Vec<&str> = cat
            .features
            .iter()
            .take(cat.domain().main_features())
            .map(|f| f.id.as_str())
            .collect();
        self.undiscussed(cat, p)
            .into_iter()
            .find(|f| main.contains(&f.as_str()) || self.need.as_ref() == Some(f))
            .map(|f| meaning(k::FEATURE, Some(&f), Some(p)))
    }

    /// Features of `p` not yet stated; the customer's need first.
    pub fn undiscussed(&self, cat: &Catalog, p: &str) -> Vec<String> {
        let mut v: Vec<String> = cat
            .features
            .iter()
            .map(|f| f.id.clone())
            .filter(|f| !self.discussed.contains(&(p.to_owned(), f.clone())))
            .collect();
        if let Some(n) = &self.need
            && let Some(i) = v.iter().position(|f| f == n)
        {
            let f = v.remove(i);
            v.insert(0, f);
        }
        v
    }

    /// Cameras other than `cur`, those not yet introduced first (all others
    /// when every one has been introduced).
    pub fn others(&self, cat: &Catalog, cur: Option<&str>) -> Vec<String> {
        let rest: Vec<String> = cat
            .products
            .iter()
            .map(|p| p.id.clone())
            .filter(|p| Some(p.as_str()) != cur)
            .collect();
        let fresh: Vec<String> = rest
            .iter()
            .filter(|p| !self.introduced.contains(*p))
            .cloned()
            .collect();
        if fresh.is_empty() { rest } else { fresh }
    }
}

/// The camera best in feature `f` (the first for features that do not compare).
pub fn best_for<'a>(cat: &'a Catalog, f: &str) -> Option<&'a str> {
    let def = cat.feature(f)?;
    let value = |p: &hri_shared::config::Product| p.features.get(f).and_then(|v| v.value);
    let best = match def.better {
        Some(Better::Lower) => cat
            .products
            .iter()
            .filter(|p| value(p).is_some())
            .min_by(|a, b| {
                value(a)
                    .partial_cmp(&value(b))
                    .unwrap_or(std::cmp::Ordering::Equal)
            }),
        Some(Better::Higher) => {
            cat.products
                .iter()
                .filter(|p| value(p).is_some())
                .max_by(|a, b| {
                    value(a)
                        .partial_cmp(&value(b))
                        .unwrap_or(std::cmp::Ordering::Equal)
                })
        }
        None => cat.products.first(),
    };
    best.or(cat.products.first()).map(|p| p.id.as_str())
}

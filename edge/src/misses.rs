//! Where the robot's points go: every customer action and every customer
//! yield the judge scored as unacceptable, put in one cause, from a
//! closed-loop record's truth (the evaluator's view; the learner never
//! reads it). The causes are the ones a fix is aimed at: an answer that
//! never came, a wrong dialogue act, the right act about the wrong
//! feature or product, a fact said again, speech nobody can parse,
//! acting where waiting was right, moving without a word.

use std::collections::BTreeMap;

use hri_shared::record::{Action, Actor, Meaning, Session};
use hri_sim::meaning::clerk as k;
use hri_sim::{Interpreter, Measures, same_meaning};

/// Intents that state a fact: saying one again is a repetition.
const FACT_INTENTS: &[&str] = &[k::FEATURE, k::COMPARE, k::INTRODUCE];

/// Why one point was lost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Cause {
    /// The customer acted and the robot did nothing before their next action.
    Unanswered,
    /// After a customer yield the robot stayed silent where it should have acted.
    SilentYield,
    /// The robot said a fact (feature, comparison, introduction) the visit had.
    RepeatedFact,
    /// The robot's words meant nothing to the customer.
    Unintelligible,
    /// The robot spoke or moved where only waiting was acceptable.
    ActedForWait,
    /// The robot moved without a word where words were due.
    MovedSilently,
    /// A dialogue act nobody would accept here.
    WrongAct,
    /// The right dialogue act about the wrong feature or product.
    WrongContent,
}

impl Cause {
    /// Every cause, in the order they are printed.
    pub const ALL: [Cause; 8] = [
        Cause::Unanswered,
        Cause::SilentYield,
        Cause::RepeatedFact,
        Cause::Unintelligible,
        Cause::ActedForWait,
        Cause::MovedSilently,
        Cause::WrongAct,
        Cause::WrongContent,
    ];

    /// The cause's name in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Cause::Unanswered => "unanswered customer action",
            Cause::SilentYield => "silent on a yield",
            Cause::RepeatedFact => "repeated fact",
            Cause::Unintelligible => "unintelligible robot speech",
            Cause::ActedForWait => "acted where waiting was right",
            Cause::MovedSilently => "moved without speaking",
            Cause::WrongAct => "wrong dialogue act",
            Cause::WrongContent => "wrong feature or product",
        }
    }
}

/// Lost points by cause, split by what triggered the decision: a customer
/// action heard right (its recognized words mean what the customer
/// meant, or it was a walk), one misrecognized, or a yield.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Misses {
    /// Per cause: `[heard right, misheard, after a yield]`.
    pub by_cause: BTreeMap<Cause, [usize; 3]>,
    /// Points judged (customer actions and yields).
    pub points: usize,
}

/// Column of a lost point in [`Misses::by_cause`].
const HEARD: usize = 0;
const MISHEARD: usize = 1;
const YIELD: usize = 2;

fn meaning_of(a: &Action) -> Option<Meaning> {
    let t = a.truth.as_ref()?;
    Some(Meaning {
        intent: t.intent.clone()?,
        topic: t.topic.clone(),
        product: t.product.clone(),
    })
}

impl Misses {
    /// The lost points of one closed-loop record whose verdicts are
    /// known; silent yields are not in a record (no action carries them)
    /// and come from [`Misses::add_silent_yields`].
    pub fn of(session: &Session, coder: &Interpreter) -> Self {
        let mut m = Misses::default();
        let acts = &session.actions;
        let mut told: Vec<Meaning> = Vec::new();
        for (i, a) in acts.iter().enumerate() {
            let Some(v) = a.truth.as_ref().and_then(|t| t.verdict.as_ref()) else {
                continue;
            };
            if a.actor == Actor::Customer {
                m.points += 1;
                if !v.acceptable {
                    let heard = match (&a.speech, meaning_of(a)) {
                        (Some(sp), Some(truth)) => coder
                            .interpret_customer(&sp.text)
                            .is_some_and(|h| same_meaning(&h, &truth)),
                        _ => true,
                    };
                    let col = if heard { HEARD } else { MISHEARD };
                    let cause = match acts.get(i + 1).filter(|n| n.actor.is_clerk()) {
                        None => Cause::Unanswered,
                        Some(r) => classify(r, &told),
                    };
                    m.count(cause, col);
                }
            } else if a.actor.is_clerk() {
                if v.after_yield {
                    m.points += 1;
                    if !v.acceptable {
                        m.count(classify(a, &told), YIELD);
                    }
                }
                if a.speech.is_some()
                    && let Some(said) = meaning_of(a)
                {
                    told.push(said);
                }
            }
        }
        m
    }

    fn count(&mut self, cause: Cause, col: usize) {
        self.by_cause.entry(cause).or_default()[col] += 1;
    }

    /// Adds another record's counts.
    pub fn add(&mut self, o: &Misses) {
        self.points += o.points;
        for (c, n) in &o.by_cause {
            let e = self.by_cause.entry(*c).or_default();
            for j in 0..3 {
                e[j] += n[j];
            }
        }
    }

    /// The yields the judge counted that no robot action answered, from
    /// its totals: every yield is a point, and those left silent where
    /// waiting was wrong are lost.
    pub fn add_silent_yields(&mut self, total: &Measures) {
        let lost = (total.customer_actions - total.customer_ok) + (total.yields - total.yields_ok);
        let silent = lost.saturating_sub(self.lost());
        self.points = total.customer_actions + total.yields;
        if silent > 0 {
            self.by_cause.entry(Cause::SilentYield).or_default()[YIELD] += silent;
        }
    }

    /// Lost points over all.
    pub fn lost(&self) -> usize {
        self.by_cause
            .values()
            .map(|n| n.iter().sum::<usize>())
            .sum()
    }

    /// The breakdown as printed lines: cause, lost points, share of the
    /// points, and the split by trigger.
    pub fn table(&self) -> String {
        let mut s = format!(
            "  lost points {} of {} ({:.1} %): cause, share of all points [heard right / misheard / on a yield]\n",
            self.lost(),
            self.points,
            pct(self.lost(), self.points)
        );
        for c in Cause::ALL {
            let n = self.by_cause.get(&c).copied().unwrap_or_default();
            let total: usize = n.iter().sum();
            if total == 0 {
                continue;
            }
            s.push_str(&format!(
                "    {:<30} {:>5} {:>5.1} %  [{} / {} / {}]\n",
                c.as_str(),
                total,
                pct(total, self.points),
                n[HEARD],
                n[MISHEARD],
                n[YIELD]
            ));
        }
        s
    }
}

fn pct(a: usize, b: usize) -> f64 {
    if b == 0 {
        0.0
    } else {
        100.0 * a as f64 / b as f64
    }
}

/// The cause of an unacceptable robot action `r`, given what the clerk
/// side had said before it.
fn classify(r: &Action, told: &[Meaning]) -> Cause {
    let acceptable = r
        .truth
        .as_ref()
        .map(|t| t.acceptable.as_slice())
        .unwrap_or_default();
    let said = meaning_of(r);
    let only_wait = !acceptable.is_empty() && acceptable.iter().all(|m| m.intent == k::WAIT);
    match said {
        _ if only_wait => Cause::ActedForWait,
        None if r.speech.is_none() => Cause::MovedSilently,
        None => Cause::Unintelligible,
        Some(s) if r.speech.is_none() && s.intent == k::FOLLOW => {
            if acceptable.iter().any(|m| m.intent == k::FOLLOW) {
                Cause::WrongContent
            } else {
                Cause::MovedSilently
            }
        }
        Some(s) if FACT_INTENTS.contains(&s.intent.as_str()) && told.contains(&s) => {
            Cause::RepeatedFact
        }
        Some(s) if acceptable.iter().any(|m| m.intent == s.intent) => Cause::WrongContent,
        Some(_) => Cause::WrongAct,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hri_shared::record::{Formation, SpatialState, Speech, Truth, Verdict};

    fn m(intent: &str, topic: Option<&str>, product: Option<&str>) -> Meaning {
        hri_sim::meaning::meaning(intent, topic, product)
    }

    fn robot(text: Option<&str>, said: Option<Meaning>, acceptable: Vec<Meaning>) -> Action {
        Action {
            t: 0.0,
            actor: Actor::Robot,
            speech: text.map(|t| Speech {
                text: t.to_owned(),
                keywords: None,
            }),
            moved: text.is_none(),
            customer: SpatialState::stopped("a"),
            shopkeeper: SpatialState::stopped("a"),
            formation: Formation::none(),
            target_formation: None,
            truth: Some(Truth {
                intent: said.as_ref().map(|s| s.intent.clone()),
                topic: said.as_ref().and_then(|s| s.topic.clone()),
                product: said.as_ref().and_then(|s| s.product.clone()),
                acceptable,
                verdict: Some(Verdict {
                    acceptable: false,
                    after_yield: false,
                }),
                ..Truth::default()
            }),
        }
    }

    #[test]
    fn each_wrong_action_gets_the_cause_a_fix_aims_at() {
        let weight = m(k::FEATURE, Some("weight"), Some("a"));
        let price = m(k::FEATURE, Some("price"), Some("a"));
        let ask = vec![price.clone()];
        let say = |s: &Meaning, acc: &[Meaning]| robot(Some("x"), Some(s.clone()), acc.to_vec());
        assert_eq!(
            classify(&say(&weight, &ask), &[]),
            Cause::WrongContent,
            "the right act about another feature"
        );
        assert_eq!(
            classify(&say(&weight, &ask), std::slice::from_ref(&weight)),
            Cause::RepeatedFact
        );
        let greet = m(k::GREET, None, None);
        assert_eq!(classify(&say(&greet, &ask), &[]), Cause::WrongAct);
        let wait = vec![m(k::WAIT, None, None)];
        assert_eq!(classify(&say(&greet, &wait), &[]), Cause::ActedForWait);
        assert_eq!(
            classify(&robot(Some("mumble"), None, ask.clone()), &[]),
            Cause::Unintelligible
        );
        assert_eq!(classify(&robot(None, None, ask), &[]), Cause::MovedSilently);
    }
}

//! Summary figures of a set of records, the ones the thesis reports for its
//! data (turns, utterances, the clerk's pace), to compare data sets.

use std::collections::BTreeMap;

use super::{Actor, FormationKind, Session};

/// Gaps in seconds between consecutive clerk actions with no customer
/// action between them. Their mean is the yield threshold of ch. 3 (a
/// customer who says nothing for that long has yielded the turn).
pub fn clerk_gaps(session: &Session) -> impl Iterator<Item = f64> + '_ {
    session
        .actions
        .windows(2)
        .filter(|w| w[0].actor.is_clerk() && w[1].actor.is_clerk())
        .map(|w| w[1].t - w[0].t)
}

/// Figures over many sessions.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordStats {
    /// Sessions added.
    pub sessions: usize,
    /// Summed session durations (`ended - started`), seconds.
    pub seconds: f64,
    /// Actions per actor.
    pub actions: BTreeMap<Actor, usize>,
    /// Actions with speech, per actor.
    pub utterances: BTreeMap<Actor, usize>,
    /// Whitespace-separated words of those utterances, per actor.
    pub words: BTreeMap<Actor, usize>,
    /// Every [`clerk_gaps`] value of every session, seconds.
    pub clerk_gaps: Vec<f64>,
    /// Actions per formation kind at the action's time.
    pub formations: BTreeMap<FormationKind, usize>,
    /// Customer stops per landmark (a stop counted once, when it starts).
    pub customer_visits: BTreeMap<String, usize>,
}

impl RecordStats {
    /// Counts one more session.
    pub fn add(&mut self, s: &Session) {
        self.sessions += 1;
        self.seconds += s.header.ended - s.header.started;
        let mut last_at: Option<&str> = None;
        for a in &s.actions {
            *self.actions.entry(a.actor).or_default() += 1;
            *self.formations.entry(a.formation.kind).or_default() += 1;
            if let Some(sp) = &a.speech {
                *self.utterances.entry(a.actor).or_default() += 1;
                *self.words.entry(a.actor).or_default() += sp.text.split_whitespace().count();
            }
            let at = a.customer.at.as_deref();
            if at.is_some() && at != last_at {
                *self
                    .customer_visits
                    .entry(at.unwrap_or_default().to_owned())
                    .or_default() += 1;
            }
            last_at = at;
        }
        self.clerk_gaps.extend(clerk_gaps(s));
    }

    /// Actions of every actor.
    pub fn total_actions(&self) -> usize {
        self.actions.values().sum()
    }

    /// `n` divided by the number of sessions (0 without sessions).
    pub fn per_session(&self, n: usize) -> f64 {
        if self.sessions == 0 {
            0.0
        } else {
            n as f64 / self.sessions as f64
        }
    }

    /// Mean words per utterance of `actor` (0 without utterances).
    pub fn words_per_utterance(&self, actor: Actor) -> f64 {
        let u = self.utterances.get(&actor).copied().unwrap_or(0);
        if u == 0 {
            0.0
        } else {
            self.words.get(&actor).copied().unwrap_or(0) as f64 / u as f64
        }
    }

    /// Mean gap between consecutive clerk actions, `None` without any.
    pub fn mean_clerk_gap(&self) -> Option<f64> {
        (!self.clerk_gaps.is_empty())
            .then(|| self.clerk_gaps.iter().sum::<f64>() / self.clerk_gaps.len() as f64)
    }

    /// A plain-text table, the output of `hri records stats`.
    pub fn table(&self) -> String {
        use std::fmt::Write;
        let mut t = String::new();
        let _ = writeln!(t, "sessions                 {}", self.sessions);
        let _ = writeln!(
            t,
            "mean duration            {:.1} s",
            if self.sessions == 0 {
                0.0
            } else {
                self.seconds / self.sessions as f64
            }
        );
        let _ = writeln!(
            t,
            "actions                  {} ({:.1} per session)",
            self.total_actions(),
            self.per_session(self.total_actions())
        );
        for actor in [Actor::Customer, Actor::Shopkeeper, Actor::Robot] {
            let n = self.actions.get(&actor).copied().unwrap_or(0);
            if n == 0 {
                continue;
            }
            let u = self.utterances.get(&actor).copied().unwrap_or(0);
            let _ = writeln!(
                t,
                "  {:<22} {} actions, {} utterances ({:.1} per session), {:.1} words per utterance",
                actor.as_str(),
                n,
                u,
                self.per_session(u),
                self.words_per_utterance(actor)
            );
        }
        match self.mean_clerk_gap() {
            Some(g) => {
                let _ = writeln!(
                    t,
                    "mean clerk-clerk gap     {g:.2} s over {} gaps",
                    self.clerk_gaps.len()
                );
            }
            None => {
                let _ = writeln!(
                    t,
                    "mean clerk-clerk gap     - (no consecutive clerk actions)"
                );
            }
        }
        let total = self.total_actions().max(1) as f64;
        let _ = writeln!(t, "formations");
        for (k, n) in &self.formations {
            let _ = writeln!(
                t,
                "  {:<22} {n} ({:.1} %)",
                k.as_str(),
                100.0 * *n as f64 / total
            );
        }
        let _ = writeln!(t, "customer stops per landmark");
        for (l, n) in &self.customer_visits {
            let _ = writeln!(t, "  {l:<22} {n}");
        }
        t
    }
}

//! Summary figures of a set of records, the ones the thesis reports for its
//! data (turns, utterances, the clerk's pace), and the ones that tell real
//! speech from a toy (words per utterance, distinct utterances, vocabulary
//! growth; with truth, the recognizer's word, utterance and sentence-level
//! accuracy), to compare data sets.

use std::collections::{BTreeMap, BTreeSet};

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

/// Utterance counts at which vocabulary is also reported (the size of a
/// real shop's data set, and four times that).
pub const VOCABULARY_AT: [usize; 2] = [2_500, 10_000];

/// Substitutions + deletions + insertions turning `reference` into
/// `hypothesis` (the numerator of word accuracy, thesis eq. 2.8.1).
pub fn word_errors<S: AsRef<str>>(reference: &[S], hypothesis: &[S]) -> usize {
    let mut prev: Vec<usize> = (0..=hypothesis.len()).collect();
    for (i, r) in reference.iter().enumerate() {
        let mut cur = vec![i + 1; hypothesis.len() + 1];
        for (j, h) in hypothesis.iter().enumerate() {
            let sub = prev[j] + usize::from(r.as_ref() != h.as_ref());
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[hypothesis.len()]
}

/// The recognizer against the truth's clean text, for one speaker.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AsrCounts {
    /// Words of the clean (true) texts.
    pub words: usize,
    /// Word edits (substitutions, insertions, deletions) from clean to recognized.
    pub errors: usize,
    /// Utterances with a clean text to compare with.
    pub utterances: usize,
    /// Utterances recognized with at least one word error.
    pub wrong_utterances: usize,
    /// Utterances whose meaning a coder judged (see [`RecordStats::add_understood`]).
    pub judged: usize,
    /// Judged utterances whose meaning survived recognition.
    pub understood: usize,
}

impl AsrCounts {
    /// Word accuracy: one minus word edits per clean word.
    pub fn word_accuracy(&self) -> f64 {
        1.0 - self.errors as f64 / self.words.max(1) as f64
    }
    /// Share of utterances recognized without a single word error.
    pub fn utterance_accuracy(&self) -> f64 {
        1.0 - self.wrong_utterances as f64 / self.utterances.max(1) as f64
    }
    /// ASR correctness as the thesis defines it (ch. 2.6): the meaning of
    /// the recognized sentence is still the meant one. `None` unjudged.
    pub fn sentence_correctness(&self) -> Option<f64> {
        (self.judged > 0).then(|| self.understood as f64 / self.judged as f64)
    }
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
    /// Every utterance's text per speaker, in reading order.
    pub texts: BTreeMap<Actor, Vec<String>>,
    /// Recognized against clean text, per speaker (records with truth).
    pub asr: BTreeMap<Actor, AsrCounts>,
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
                self.texts.entry(a.actor).or_default().push(sp.text.clone());
                if let Some(clean) = a.truth.as_ref().and_then(|t| t.clean_text.as_deref()) {
                    let r: Vec<&str> = clean.split_whitespace().collect();
                    let h: Vec<&str> = sp.text.split_whitespace().collect();
                    let e = word_errors(&r, &h);
                    let c = self.asr.entry(a.actor).or_default();
                    c.words += r.len();
                    c.errors += e;
                    c.utterances += 1;
                    c.wrong_utterances += usize::from(e > 0);
                }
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

    /// A coder's verdict on one recognized utterance of `actor`: whether its
    /// meaning survived. Records alone cannot tell (that takes a coder who
    /// knows the catalog), so the caller judges and reports here.
    pub fn add_understood(&mut self, actor: Actor, understood: bool) {
        let c = self.asr.entry(actor).or_default();
        c.judged += 1;
        c.understood += usize::from(understood);
    }

    /// Distinct texts over all texts of `actor` (0 without any).
    pub fn distinct_share(&self, actor: Actor) -> f64 {
        let Some(v) = self.texts.get(&actor).filter(|v| !v.is_empty()) else {
            return 0.0;
        };
        let d: BTreeSet<&String> = v.iter().collect();
        d.len() as f64 / v.len() as f64
    }

    /// Word types in the first `n` utterances of `actor` (all with `None`);
    /// `None` when there are fewer than `n`.
    pub fn vocabulary(&self, actor: Actor, n: Option<usize>) -> Option<usize> {
        let v = self.texts.get(&actor).map(Vec::as_slice).unwrap_or(&[]);
        let v = match n {
            Some(n) if v.len() < n => return None,
            Some(n) => &v[..n],
            None => v,
        };
        let types: BTreeSet<&str> = v.iter().flat_map(|t| t.split_whitespace()).collect();
        Some(types.len())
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
        let _ = writeln!(t, "speech (recognized text, as the learner sees it)");
        for (actor, v) in &self.texts {
            let at: Vec<String> = VOCABULARY_AT
                .iter()
                .map(|&n| match self.vocabulary(*actor, Some(n)) {
                    Some(k) => format!("{k} in the first {n}"),
                    None => format!("- in the first {n}"),
                })
                .collect();
            let _ = writeln!(
                t,
                "  {:<22} {:.1} words per utterance, distinct {:.3} of {}, vocabulary {} word types ({})",
                actor.as_str(),
                self.words_per_utterance(*actor),
                self.distinct_share(*actor),
                v.len(),
                self.vocabulary(*actor, None).unwrap_or(0),
                at.join(", ")
            );
        }
        if !self.asr.is_empty() {
            let _ = writeln!(t, "speech recognition (against truth's clean text)");
            let mut all = AsrCounts::default();
            for (actor, c) in &self.asr {
                let _ = writeln!(t, "  {:<22} {}", actor.as_str(), asr_line(c));
                all.words += c.words;
                all.errors += c.errors;
                all.utterances += c.utterances;
                all.wrong_utterances += c.wrong_utterances;
                all.judged += c.judged;
                all.understood += c.understood;
            }
            let _ = writeln!(t, "  {:<22} {}", "all", asr_line(&all));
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

fn asr_line(c: &AsrCounts) -> String {
    let sentence = match c.sentence_correctness() {
        Some(s) => format!("{:.1} %", 100.0 * s),
        None => "- (not judged)".to_owned(),
    };
    format!(
        "word accuracy {:.1} %, utterance accuracy {:.1} % ({} utterances), sentence-level ASR correctness {sentence}",
        100.0 * c.word_accuracy(),
        100.0 * c.utterance_accuracy(),
        c.utterances
    )
}

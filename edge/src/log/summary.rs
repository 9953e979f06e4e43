//! What a sensor log holds at a glance: messages per topic, skips per
//! reason, the people the tracker saw and the customers' session spans.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use hri_shared::sensor::{Role, SensorMessage, SensorStats, SessionEventKind, Topic};

/// One session's span; `end` is `None` while it is still open.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionSpan {
    /// The session id.
    pub session: String,
    /// The shop's store id, from the `begin` event.
    pub store: String,
    /// Seconds, the `begin` event's time.
    pub begin: f64,
    /// Seconds, the `end` event's time.
    pub end: Option<f64>,
}

/// Accumulates accepted messages; the skip counts come from the source.
#[derive(Debug, Clone, Default)]
pub struct LogSummary {
    /// Frames per person id and role, to name each id by its usual role.
    people: BTreeMap<String, BTreeMap<Role, u64>>,
    /// Every session seen, in the order they began.
    pub sessions: Vec<SessionSpan>,
    /// Session ends without a begin.
    pub unmatched_ends: u64,
    /// Speech events, every role.
    pub utterances: u64,
    /// The earliest message time, seconds.
    pub first: Option<f64>,
    /// The latest message time, seconds.
    pub last: Option<f64>,
}

impl LogSummary {
    /// Counts one accepted message.
    pub fn add(&mut self, msg: &SensorMessage) {
        let t = msg.time();
        self.first = Some(self.first.map_or(t, |f| f.min(t)));
        self.last = Some(self.last.map_or(t, |l| l.max(t)));
        match msg {
            SensorMessage::Tracks(f) => {
                for p in &f.people {
                    *self
                        .people
                        .entry(p.id.clone())
                        .or_default()
                        .entry(p.role)
                        .or_default() += 1;
                }
            }
            SensorMessage::Session(s) => match s.event {
                SessionEventKind::Begin => self.sessions.push(SessionSpan {
                    session: s.session.clone(),
                    store: s.store.clone(),
                    begin: s.t,
                    end: None,
                }),
                SessionEventKind::End => {
                    let open = self
                        .sessions
                        .iter_mut()
                        .rev()
                        .find(|o| o.session == s.session && o.end.is_none());
                    match open {
                        Some(o) => o.end = Some(s.t),
                        None => self.unmatched_ends += 1,
                    }
                }
            },
            SensorMessage::Speech(_) => self.utterances += 1,
            SensorMessage::Truth(_) => {}
        }
    }

    /// Distinct person ids per most frequent role.
    pub fn people_by_role(&self) -> BTreeMap<Role, usize> {
        let mut out = BTreeMap::new();
        for roles in self.people.values() {
            if let Some((role, _)) = roles.iter().max_by_key(|(_, n)| **n) {
                *out.entry(*role).or_default() += 1;
            }
        }
        out
    }

    /// The human-readable report of `hri replay --summary`.
    pub fn table(&self, stats: &SensorStats, damage: Option<&str>) -> String {
        let mut s = String::new();
        let span = match (self.first, self.last) {
            (Some(a), Some(b)) => format!("{a:.3} .. {b:.3} s ({:.1} s)", b - a),
            _ => "empty".to_owned(),
        };
        let _ = writeln!(s, "time span       {span}");
        let _ = writeln!(s, "messages        accepted  ignored");
        for t in Topic::ALL {
            let _ = writeln!(
                s,
                "  {:<13} {:>8} {:>8}",
                t.name(),
                stats.accepted(t),
                stats.ignored(t)
            );
        }
        let _ = writeln!(s, "skipped         {}", stats.total_skipped());
        for (reason, n) in stats.skipped_by_reason() {
            let _ = writeln!(s, "  {:<22} {n:>6}", reason.as_str());
        }
        let _ = writeln!(
            s,
            "vanished        {} (people absent from the next frame)",
            stats.vanished
        );
        if stats.resyncs > 0 {
            let _ = writeln!(
                s,
                "clock restarts  {} (after runs of backwards times)",
                stats.resyncs
            );
        }
        let roles: Vec<String> = self
            .people_by_role()
            .iter()
            .map(|(r, n)| format!("{n} {}", r.as_str()))
            .collect();
        let _ = writeln!(
            s,
            "people seen     {} ids{}",
            self.people.len(),
            if roles.is_empty() {
                String::new()
            } else {
                format!(" ({})", roles.join(", "))
            }
        );
        let _ = writeln!(s, "utterances      {}", self.utterances);
        let _ = writeln!(s, "sessions        {}", self.sessions.len());
        for o in &self.sessions {
            let end = match o.end {
                Some(e) => format!("{e:.3} s ({:.1} s)", e - o.begin),
                None => "open (no end)".to_owned(),
            };
            let _ = writeln!(s, "  {} [{}] {:.3} s .. {end}", o.session, o.store, o.begin);
        }
        if self.unmatched_ends > 0 {
            let _ = writeln!(s, "  {} end(s) without a begin", self.unmatched_ends);
        }
        if let Some(d) = damage {
            let _ = writeln!(s, "damaged file    {d}");
        }
        s
    }
}

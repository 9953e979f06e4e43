//! One log to one session record: actions at utterance ends and move
//! starts, spatial states from the calibration, formations.
//!
//! The clerk's states and target formations look ahead (offline, the
//! destination of a walk is known, as a robot knows its own commands); the
//! customer's motion target is the online estimate at the action's time,
//! null until it is confident, so training sees what the robot will see.

use hri_shared::record::{Action, Actor, Session, SessionHeader, Source, Speech};

use super::AbstractError;
use super::convert::record_state;
use super::input::SessionLog;
use super::store::StoreCalibration;
use super::tidy::tidy;
use crate::motion::{
    AbstractTrack, Estimate, FormationParams, FormationRule, Person, TargetEstimator, TargetParams,
    formation, target_formation_by_lookahead,
};
use crate::motion::{Role, SpatialState};

/// Settings of [`abstract_session`]; the formation rule defaults to the
/// simulator's reading (`WaitingFirst`).
#[derive(Debug, Clone, PartialEq)]
pub struct AbstractParams {
    /// The customer's online target estimate.
    pub target: TargetParams,
    /// How formations are named.
    pub formation: FormationParams,
    /// An utterance end and a move start of the same actor this close
    /// (seconds) are one action: "say this and go there".
    pub merge_window: f64,
    /// Stops shorter than this between two walks are hesitations, seconds.
    pub min_stop: f64,
    /// The robot that served, for logs of a robot clerk.
    pub robot: Option<String>,
}

impl Default for AbstractParams {
    fn default() -> Self {
        Self {
            target: TargetParams::default(),
            formation: FormationParams {
                rule: FormationRule::WaitingFirst,
                ..FormationParams::default()
            },
            merge_window: 1.0,
            min_stop: 1.5,
            robot: None,
        }
    }
}

/// A record and what produced its customer targets.
#[derive(Debug, Clone, PartialEq)]
pub struct Abstracted {
    /// The session record.
    pub session: Session,
    /// Every motion target the online estimator emitted (for scoring).
    pub estimates: Vec<Estimate>,
}

/// An action before its states are filled in.
struct Event {
    t: f64,
    actor: Actor,
    text: Option<String>,
    /// Index of the walk this action starts, in its actor's spans.
    walk: Option<usize>,
}

/// The record of one session.
pub fn abstract_session(
    log: &SessionLog,
    cal: &StoreCalibration,
    p: &AbstractParams,
) -> Result<Abstracted, AbstractError> {
    let session = log.session.clone().ok_or(AbstractError::NoSession)?;
    let (begin, end) = log.bounds().ok_or(AbstractError::NoSession)?;
    let c = &cal.calibration;
    let track = |samples, role| -> Result<AbstractTrack, AbstractError> {
        let rc = c.role(role)?;
        let mut t = AbstractTrack::offline(samples, &c.segment, rc);
        tidy(&mut t, rc, &cal.landmarks, p.min_stop);
        if t.spans.is_empty() {
            return Err(AbstractError::NoTrack(role));
        }
        Ok(t)
    };
    let ctrack = track(&log.customer, Role::Customer)?;
    let ktrack = track(&log.clerk, Role::Shopkeeper)?;
    let (estimates, targets) = online_targets(&ctrack, cal, p.target)?;

    let mut events: Vec<Event> = Vec::new();
    for (actor, tr) in [(Actor::Customer, &ctrack), (log.clerk_actor, &ktrack)] {
        let mut own: Vec<Event> = log
            .speech
            .iter()
            .filter(|u| u.actor.is_clerk() == actor.is_clerk())
            .map(|u| Event {
                t: u.t_end,
                actor: u.actor,
                text: Some(u.text.clone()),
                walk: None,
            })
            .collect();
        for (i, s) in tr.spans.iter().enumerate() {
            if !matches!(s.state, SpatialState::Moving { .. }) {
                continue;
            }
            let near = own
                .iter_mut()
                .filter(|e| e.walk.is_none() && (e.t - s.t0).abs() <= p.merge_window)
                .min_by(|a, b| (a.t - s.t0).abs().total_cmp(&(b.t - s.t0).abs()));
            match near {
                Some(e) => e.walk = Some(i),
                None => own.push(Event {
                    t: s.t0,
                    actor,
                    text: None,
                    walk: Some(i),
                }),
            }
        }
        events.extend(own);
    }
    events.retain(|e| e.t.is_finite());
    events.sort_by(|a, b| a.t.total_cmp(&b.t));

    let fallback = |tr: &AbstractTrack| {
        tr.spans
            .iter()
            .find_map(|s| s.state.at().map(str::to_owned))
            .unwrap_or_else(|| cal.landmarks[0].id.clone())
    };
    let (c_from, k_from) = (fallback(&ctrack), fallback(&ktrack));
    let mut actions = Vec::with_capacity(events.len());
    for e in events {
        let t = e.t.max(begin);
        let (c_walk, k_walk) = if e.actor.is_clerk() {
            (None, e.walk.map(|i| &ktrack.spans[i]))
        } else {
            (e.walk.map(|i| &ctrack.spans[i]), None)
        };
        let at = |tr: &AbstractTrack, walk: Option<&crate::motion::StateSpan>| {
            let state = walk.map_or_else(|| tr.state_at(t).cloned(), |w| Some(w.state.clone()));
            let pos = tr.position_at(t).unwrap_or_default();
            (state, pos)
        };
        let (Some(mut cs), cp) = at(&ctrack, c_walk) else {
            continue;
        };
        let (Some(ks), kp) = at(&ktrack, k_walk) else {
            continue;
        };
        if let SpatialState::Moving { to, .. } = &mut cs {
            *to = target_at(&targets, t);
        }
        let f = formation(
            Person {
                state: &cs,
                pos: cp,
            },
            Person {
                state: &ks,
                pos: kp,
            },
            &cal.landmarks,
            &p.formation,
        );
        let target_formation = e.actor.is_clerk().then(|| {
            let tk = k_walk.map_or(t, |w| t.max(w.t0 + 1e-3).min(w.t1));
            target_formation_by_lookahead(tk, &ctrack, &ktrack, &cal.landmarks, &p.formation)
        });
        actions.push(Action {
            t,
            actor: e.actor,
            speech: e.text.map(|text| Speech {
                text,
                keywords: None,
            }),
            moved: e.walk.is_some(),
            customer: record_state(&cs, &c_from),
            shopkeeper: record_state(&ks, &k_from),
            formation: f,
            target_formation,
            truth: None,
        });
    }
    let robot = log.clerk_actor == Actor::Robot;
    let header = SessionHeader {
        record: Default::default(),
        session,
        store: log.store.clone().unwrap_or_else(|| cal.store.clone()),
        robot: if robot {
            Some(p.robot.clone().ok_or(AbstractError::NoRobot)?)
        } else {
            p.robot.clone()
        },
        source: if robot {
            Source::HumanRobot
        } else {
            Source::HumanHuman
        },
        demonstrator: None,
        started: begin,
        ended: actions.last().map_or(end, |a| a.t.max(end)),
        landmarks: cal.landmarks.iter().map(|l| l.id.clone()).collect(),
    };
    Ok(Abstracted {
        session: Session { header, actions },
        estimates,
    })
}

/// The estimator's current target from each time on.
type Timeline = Vec<(f64, Option<String>)>;

/// Runs the online estimator over the customer's track: every emitted
/// estimate, and the current target after each sample (changes only).
fn online_targets(
    track: &AbstractTrack,
    cal: &StoreCalibration,
    params: TargetParams,
) -> Result<(Vec<Estimate>, Timeline), AbstractError> {
    let mut est = TargetEstimator::new(&cal.calibration, Role::Customer, params)?;
    let mut emitted = Vec::new();
    let mut timeline: Timeline = Vec::new();
    for s in &track.samples {
        if let Some(e) = est.push(*s) {
            emitted.push(e);
        }
        let now = est.current().map(|c| c.landmark.clone());
        if timeline.last().is_none_or(|(_, l)| *l != now) {
            timeline.push((s.t, now));
        }
    }
    Ok((emitted, timeline))
}

/// The estimator's target at `t` (from the last sample at or before it).
fn target_at(timeline: &[(f64, Option<String>)], t: f64) -> Option<String> {
    let k = timeline.partition_point(|(ts, _)| *ts <= t);
    k.checked_sub(1).and_then(|i| timeline[i].1.clone())
}

//! Scoring produced records against the simulator's (which it wrote from
//! true states): motion targets, formations, action discretization and
//! per-field agreement over matched actions.

use hri_shared::record::{Action, Session, SpatialState};

use super::session::Abstracted;
use crate::motion::{FormationScore, MoveTruth, target_hit_rate};

/// The fields compared on matched actions, in table order.
pub const FIELDS: [&str; 11] = [
    "actor",
    "speech.text",
    "moved",
    "customer.at",
    "customer.from",
    "customer.to",
    "shopkeeper.at",
    "shopkeeper.from",
    "shopkeeper.to",
    "formation",
    "target_formation",
];

/// How often one record field agreed over matched actions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FieldAgreement {
    /// Matched pairs where the field is equal.
    pub agree: usize,
    /// Matched pairs where the field applies.
    pub total: usize,
}

impl FieldAgreement {
    /// `agree / total`; `None` when the field never applied.
    pub fn share(&self) -> Option<f64> {
        (self.total > 0).then(|| self.agree as f64 / self.total as f64)
    }
}

/// One-to-one pairs (produced index, true index) of the same actor within
/// `window` seconds, closest pairs first (ties by index, so deterministic).
pub fn match_actions(produced: &[Action], truth: &[Action], window: f64) -> Vec<(usize, usize)> {
    let mut cand = Vec::new();
    for (i, a) in produced.iter().enumerate() {
        let lo = truth.partition_point(|b| b.t < a.t - window);
        for (j, b) in truth.iter().enumerate().skip(lo) {
            if b.t > a.t + window {
                break;
            }
            if a.actor == b.actor {
                cand.push(((a.t - b.t).abs(), i, j));
            }
        }
    }
    cand.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
    let (mut used_p, mut used_t) = (vec![false; produced.len()], vec![false; truth.len()]);
    let mut out = Vec::new();
    for (_, i, j) in cand {
        if !used_p[i] && !used_t[j] {
            used_p[i] = true;
            used_t[j] = true;
            out.push((i, j));
        }
    }
    out.sort_unstable();
    out
}

/// The customer's true moves: from each moving customer action with a
/// known destination to the next action showing the customer stopped (the
/// session's end if none): an upper bound on the arrival.
pub fn true_moves(truth: &Session) -> Vec<MoveTruth> {
    let a = &truth.actions;
    a.iter()
        .enumerate()
        .filter(|(_, x)| x.actor == hri_shared::record::Actor::Customer && x.moved)
        .filter_map(|(i, x)| {
            let to = x.customer.to.clone()?;
            let t_end = a[i + 1..]
                .iter()
                .find(|y| y.customer.at.is_some())
                .map_or(truth.header.ended, |y| y.t);
            Some(MoveTruth {
                t_start: x.t,
                t_end,
                to,
            })
        })
        .collect()
}

/// Figures summed over sessions.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AbstractionReport {
    /// Sessions added.
    pub sessions: usize,
    /// Actions in the produced records.
    pub produced: usize,
    /// Actions in the true records.
    pub truth: usize,
    /// One-to-one pairs of produced and true actions.
    pub matched: usize,
    /// True customer moves.
    pub moves: usize,
    /// Moves whose target was estimated right by the deadline.
    pub move_hits: usize,
    /// Formations of matched actions.
    pub formation: FormationScore,
    /// Agreement per [`FIELDS`] entry over matched actions.
    pub fields: [FieldAgreement; FIELDS.len()],
}

impl AbstractionReport {
    /// Adds one session: `window` matches actions (seconds), `deadline` is
    /// the motion-target horizon (seconds after the move starts).
    pub fn add(&mut self, produced: &Abstracted, truth: &Session, window: f64, deadline: f64) {
        let p = &produced.session.actions;
        let t = &truth.actions;
        self.sessions += 1;
        self.produced += p.len();
        self.truth += t.len();
        for m in true_moves(truth) {
            self.moves += 1;
            let hit = target_hit_rate(std::slice::from_ref(&m), &produced.estimates, deadline);
            self.move_hits += usize::from(hit == Some(1.0));
        }
        for (i, j) in match_actions(p, t, window) {
            let (a, b) = (&p[i], &t[j]);
            self.matched += 1;
            self.formation.add(&a.formation, &b.formation);
            for (k, agree) in field_agreement(a, b).into_iter().enumerate() {
                if let Some(ok) = agree {
                    self.fields[k].total += 1;
                    self.fields[k].agree += usize::from(ok);
                }
            }
        }
    }

    /// Matched share of produced actions; `None` without any.
    pub fn precision(&self) -> Option<f64> {
        (self.produced > 0).then(|| self.matched as f64 / self.produced as f64)
    }

    /// Matched share of true actions; `None` without any.
    pub fn recall(&self) -> Option<f64> {
        (self.truth > 0).then(|| self.matched as f64 / self.truth as f64)
    }

    /// Share of true moves whose target was right by the deadline; `None`
    /// without moves.
    pub fn target_hit_rate(&self) -> Option<f64> {
        (self.moves > 0).then(|| self.move_hits as f64 / self.moves as f64)
    }

    /// The [`FIELDS`] table: name and share of agreement.
    pub fn table(&self) -> impl Iterator<Item = (&'static str, FieldAgreement)> + '_ {
        FIELDS.into_iter().zip(self.fields.iter().copied())
    }
}

/// Per [`FIELDS`] entry: agreement, or `None` where the field does not
/// apply (target_formation on customer actions).
fn field_agreement(a: &Action, b: &Action) -> [Option<bool>; FIELDS.len()] {
    let s = |x: &SpatialState, y: &SpatialState| [x.at == y.at, x.from == y.from, x.to == y.to];
    let [ca, cf, ct] = s(&a.customer, &b.customer);
    let [ka, kf, kt] = s(&a.shopkeeper, &b.shopkeeper);
    fn text(x: &Action) -> Option<&str> {
        x.speech.as_ref().map(|s| s.text.as_str())
    }
    let tf = (a.actor.is_clerk() || b.actor.is_clerk())
        .then(|| a.target_formation == b.target_formation);
    [
        Some(a.actor == b.actor),
        Some(text(a) == text(b)),
        Some(a.moved == b.moved),
        Some(ca),
        Some(cf),
        Some(ct),
        Some(ka),
        Some(kf),
        Some(kt),
        Some(a.formation == b.formation),
        tf,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use hri_shared::record::{Actor, Formation};

    fn act(t: f64, actor: Actor) -> Action {
        Action {
            t,
            actor,
            speech: None,
            moved: true,
            customer: SpatialState::moving("door", None),
            shopkeeper: SpatialState::stopped("service_counter"),
            formation: Formation::none(),
            target_formation: None,
            truth: None,
        }
    }

    #[test]
    fn matching_is_one_to_one_same_actor_and_closest_first() {
        let p = [
            act(1.0, Actor::Customer),
            act(1.3, Actor::Customer),
            act(1.3, Actor::Shopkeeper),
            act(9.0, Actor::Customer),
        ];
        let t = [
            act(1.2, Actor::Customer),
            act(1.35, Actor::Shopkeeper),
            act(5.0, Actor::Customer),
        ];
        // 1.3 is closer to 1.2 than 1.0 is; 1.0 then has nothing left.
        assert_eq!(match_actions(&p, &t, 1.0), [(1, 0), (2, 1)]);
        assert!(match_actions(&p, &t, 0.01).is_empty());
    }
}

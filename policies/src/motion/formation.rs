//! Naming the spatial formation of customer and clerk, now and as the target of a clerk action (ch. 2.4.2.3, 2.4.3.4).
//!
//! Rules, in the thesis's order: both stopped at the same display ->
//! present_object (target: the display); within 1.5 m and neither at a
//! display -> face_to_face; clerk at the counter and the customer not ->
//! waiting; otherwise none.

use serde::{Deserialize, Serialize};

use super::track::AbstractTrack;
use super::types::{Formation, Landmark, LandmarkKind, Point, SpatialState, landmark_kind};

/// How formations are named from positions and states.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FormationParams {
    /// Largest distance for face_to_face, metres (thesis: 1.5).
    pub face_to_face_distance: f64,
    /// How long after the clerk arrives the customer may still be setting
    /// off to follow, seconds. The thesis reads the customer's state at the
    /// clerk's arrival only; a follower who lingers a moment at 20 Hz is
    /// still "stopped" then, so we look a little further.
    pub lead_horizon: f64,
    /// Which display positions rule out face_to_face, and which rule wins
    /// when both face_to_face and waiting hold: the thesis's sentence
    /// ("within 1.5 m of each other but not at a camera") reads both ways.
    pub rule: FormationRule,
}

/// Two readings of the thesis's face_to_face rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FormationRule {
    /// Neither person at a display; face_to_face is tested before waiting.
    #[default]
    NeitherAtDisplay,
    /// Not both at displays; waiting is tested first (the simulator's
    /// reading, which writes the records human-human training data has).
    WaitingFirst,
}

impl Default for FormationParams {
    fn default() -> Self {
        Self {
            face_to_face_distance: 1.5,
            lead_horizon: 3.0,
            rule: FormationRule::NeitherAtDisplay,
        }
    }
}

/// One participant at one moment.
#[derive(Debug, Clone, Copy)]
pub struct Person<'a> {
    /// Stopped at a landmark or moving.
    pub state: &'a SpatialState,
    /// Metres, map frame.
    pub pos: Point,
}

fn at_kind<'a>(p: &'a Person, landmarks: &[Landmark], kind: LandmarkKind) -> Option<&'a str> {
    p.state
        .at()
        .filter(|id| landmark_kind(landmarks, id) == Some(kind))
}

/// The current formation of `customer` and `clerk`.
pub fn formation(
    customer: Person,
    clerk: Person,
    landmarks: &[Landmark],
    p: &FormationParams,
) -> Formation {
    let c_display = at_kind(&customer, landmarks, LandmarkKind::Display);
    let k_display = at_kind(&clerk, landmarks, LandmarkKind::Display);
    if let (Some(a), Some(b)) = (c_display, k_display)
        && a == b
    {
        return Formation::present(a);
    }
    let close = customer.pos.dist(clerk.pos) <= p.face_to_face_distance;
    let k_counter = at_kind(&clerk, landmarks, LandmarkKind::Counter);
    let waiting = k_counter.is_some_and(|counter| customer.state.at() != Some(counter));
    let face_to_face = match p.rule {
        FormationRule::NeitherAtDisplay => close && c_display.is_none() && k_display.is_none(),
        FormationRule::WaitingFirst => {
            close && !waiting && !(c_display.is_some() && k_display.is_some())
        }
    };
    if face_to_face {
        Formation::face_to_face()
    } else if waiting {
        Formation::waiting()
    } else {
        Formation::none()
    }
}

/// The target formation of a clerk action at `t`: the current formation if
/// the clerk is stopped; if walking, the formation when the clerk arrives.
/// A clerk leading the customer arrives first: if the customer is at, or
/// heading to, the clerk's display within `lead_horizon` of the arrival,
/// the target is present_object there. `None` formation when the tracks
/// cannot say (empty, or the clerk never arrives).
pub fn target_formation_by_lookahead(
    t: f64,
    customer: &AbstractTrack,
    clerk: &AbstractTrack,
    landmarks: &[Landmark],
    p: &FormationParams,
) -> Formation {
    fn at_t(tr: &AbstractTrack, t: f64) -> Option<(&SpatialState, Point)> {
        tr.state_at(t).zip(tr.position_at(t))
    }
    let (Some((k_state, k_pos)), Some((c_state, c_pos))) = (at_t(clerk, t), at_t(customer, t))
    else {
        return Formation::none();
    };
    if let SpatialState::Stopped { .. } = k_state {
        let c = Person {
            state: c_state,
            pos: c_pos,
        };
        return formation(
            c,
            Person {
                state: k_state,
                pos: k_pos,
            },
            landmarks,
            p,
        );
    }
    let Some(arrival) = clerk.arrival_after(t) else {
        return Formation::none();
    };
    let Some(dest) = arrival.state.at() else {
        return Formation::none();
    };
    let ta = arrival.t0;
    if landmark_kind(landmarks, dest) == Some(LandmarkKind::Display) {
        let horizon = if p.lead_horizon.is_finite() {
            p.lead_horizon.max(0.0)
        } else {
            0.0
        };
        let follows = customer
            .spans_between(ta, ta + horizon)
            .any(|s| s.state.at() == Some(dest) || s.state.to() == Some(dest));
        if follows {
            return Formation::present(dest);
        }
    }
    let Some((c_state, c_pos)) = at_t(customer, ta) else {
        return Formation::none();
    };
    let k = Person {
        state: &arrival.state,
        pos: arrival.mean,
    };
    formation(
        Person {
            state: c_state,
            pos: c_pos,
        },
        k,
        landmarks,
        p,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::synth::shop_layout;

    fn stopped(at: &str) -> SpatialState {
        SpatialState::Stopped { at: at.into() }
    }

    #[test]
    fn the_four_rules() {
        let lm = shop_layout();
        let p = FormationParams::default();
        let (sony, nikon, counter, middle) = (
            stopped("sony"),
            stopped("nikon"),
            stopped("service_counter"),
            stopped("middle"),
        );
        let walking = SpatialState::Moving {
            from: None,
            to: None,
        };
        let at = |s, x, y| Person {
            state: s,
            pos: Point::new(x, y),
        };
        let f = |c, k| formation(c, k, &lm, &p);
        assert_eq!(
            f(at(&sony, 0.5, 8.0), at(&sony, 1.5, 8.5)),
            Formation::present("sony")
        );
        // Same distance, different displays: not presenting, and at a display.
        assert_eq!(
            f(at(&sony, 0.5, 8.0), at(&nikon, 1.5, 8.5)),
            Formation::none()
        );
        assert_eq!(
            f(at(&middle, 4.0, 5.0), at(&walking, 4.0, 6.2)),
            Formation::face_to_face()
        );
        assert_eq!(
            f(at(&middle, 4.0, 5.0), at(&middle, 4.0, 6.6)),
            Formation::none()
        );
        assert_eq!(
            f(at(&middle, 4.0, 5.0), at(&counter, 7.5, 1.0)),
            Formation::waiting()
        );
        // Customer at the counter too, close: they are talking, not waiting.
        assert_eq!(
            f(at(&counter, 7.0, 1.5), at(&counter, 7.5, 1.0)),
            Formation::face_to_face()
        );
        assert_eq!(
            f(at(&counter, 5.0, 1.5), at(&counter, 7.5, 1.0)),
            Formation::none()
        );
        // The other reading: one person at a display still talks face to
        // face with a clerk beside it; a clerk at the counter makes it waiting.
        let q = FormationParams {
            rule: FormationRule::WaitingFirst,
            ..p
        };
        let g = |c, k| formation(c, k, &lm, &q);
        assert_eq!(
            g(at(&sony, 0.5, 8.0), at(&walking, 1.5, 8.5)),
            Formation::face_to_face()
        );
        assert_eq!(
            f(at(&sony, 0.5, 8.0), at(&walking, 1.5, 8.5)),
            Formation::none()
        );
        assert_eq!(
            g(at(&walking, 7.0, 1.5), at(&counter, 7.5, 1.0)),
            Formation::waiting()
        );
        assert_eq!(
            f(at(&walking, 7.0, 1.5), at(&counter, 7.5, 1.0)),
            Formation::face_to_face()
        );
        assert_eq!(
            g(at(&sony, 0.5, 8.0), at(&nikon, 1.5, 8.5)),
            Formation::none()
        );
    }
}

//! The one conversion between the motion abstraction's state and the
//! record's (formations and landmark kinds are the same types on both
//! sides).
//!
//! The two states differ on purpose (the motion module states a moving
//! person's `from` as optional, the record requires it), so the rules for
//! filling the gap live in one place: the caller supplies the fallback.

use hri_shared::config::StoreLayout;
use hri_shared::record;

use crate::motion::{Landmark, SpatialState};

/// The layout's landmarks as the motion module sees them (a position
/// instead of the layout's coordinates and facing).
pub fn landmarks_of(store: &StoreLayout) -> Vec<Landmark> {
    store
        .landmarks
        .iter()
        .map(|l| Landmark::new(&l.id, l.kind, l.x, l.y))
        .collect()
}

/// A motion state as a record state; a walk whose origin is unknown takes
/// `from_fallback` (the record needs one).
pub fn record_state(s: &SpatialState, from_fallback: &str) -> record::SpatialState {
    match s {
        SpatialState::Stopped { at } => record::SpatialState::stopped(at),
        SpatialState::Moving { from, to } => {
            record::SpatialState::moving(from.as_deref().unwrap_or(from_fallback), to.as_deref())
        }
    }
}

/// A record state as a motion state (`at` wins when both are set).
pub fn motion_state(s: &record::SpatialState) -> SpatialState {
    match &s.at {
        Some(at) => SpatialState::Stopped { at: at.clone() },
        None => SpatialState::Moving {
            from: s.from.clone(),
            to: s.to.clone(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_round_trip() {
        let states = [
            SpatialState::Stopped { at: "sony".into() },
            SpatialState::Moving {
                from: Some("door".into()),
                to: None,
            },
            SpatialState::Moving {
                from: Some("door".into()),
                to: Some("canon".into()),
            },
        ];
        for s in &states {
            assert_eq!(&motion_state(&record_state(s, "x")), s);
        }
        let orphan = SpatialState::Moving {
            from: None,
            to: Some("canon".into()),
        };
        assert_eq!(
            record_state(&orphan, "door"),
            record::SpatialState::moving("door", Some("canon"))
        );
    }
}

//! Conversions between the motion abstraction's own types and the record's.
//!
//! The two sets differ on purpose (the motion module states a moving
//! person's `from` as optional, the record requires it), so the rules for
//! filling the gap live in one place: the caller supplies the fallback.

use hri_shared::config::{self, StoreLayout};
use hri_shared::record;

use crate::motion::types::{Formation, FormationKind, Landmark, LandmarkKind, SpatialState};

/// The layout's landmarks as the motion module sees them.
pub fn landmarks_of(store: &StoreLayout) -> Vec<Landmark> {
    store
        .landmarks
        .iter()
        .map(|l| {
            let kind = match l.kind {
                config::LandmarkKind::Door => LandmarkKind::Door,
                config::LandmarkKind::Counter => LandmarkKind::Counter,
                config::LandmarkKind::Display => LandmarkKind::Display,
                config::LandmarkKind::Area => LandmarkKind::Area,
            };
            Landmark::new(&l.id, kind, l.x, l.y)
        })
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

/// A motion formation as a record formation (same kind, same target).
pub fn record_formation(f: &Formation) -> record::Formation {
    let kind = match f.kind {
        FormationKind::PresentObject => record::FormationKind::PresentObject,
        FormationKind::FaceToFace => record::FormationKind::FaceToFace,
        FormationKind::Waiting => record::FormationKind::Waiting,
        FormationKind::None => record::FormationKind::None,
    };
    record::Formation {
        kind,
        target: f.target.clone(),
    }
}

/// A record formation as a motion formation (same kind, same target).
pub fn motion_formation(f: &record::Formation) -> Formation {
    let kind = match f.kind {
        record::FormationKind::PresentObject => FormationKind::PresentObject,
        record::FormationKind::FaceToFace => FormationKind::FaceToFace,
        record::FormationKind::Waiting => FormationKind::Waiting,
        record::FormationKind::None => FormationKind::None,
    };
    Formation {
        kind,
        target: f.target.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_and_formations_round_trip() {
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
        for f in [
            Formation::present_object("nikon"),
            Formation::face_to_face(),
            Formation::waiting(),
            Formation::none(),
        ] {
            assert_eq!(motion_formation(&record_formation(&f)), f);
        }
    }
}

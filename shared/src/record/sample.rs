//! A small valid record of any length, for tests, benchmarks and demos
//! that need records without a simulator: a customer and a clerk taking
//! turns at one product.

use super::{
    Action, Actor, Formation, RecordVersion, Session, SessionHeader, Source, SpatialState, Speech,
};

/// A valid human-human record with `actions` alternating customer and
/// shopkeeper utterances, one second apart from `started`.
pub fn sample_session(store: &str, session: &str, started: f64, actions: usize) -> Session {
    let landmarks = ["door", "service_counter", "canon"].map(str::to_owned);
    let actions: Vec<Action> = (0..actions)
        .map(|i| {
            let actor = if i % 2 == 0 {
                Actor::Customer
            } else {
                Actor::Shopkeeper
            };
            Action {
                t: started + 1.0 + i as f64,
                actor,
                speech: Some(Speech {
                    text: if actor == Actor::Customer {
                        format!("how much is this camera {i}")
                    } else {
                        "it is four hundred dollars".to_owned()
                    },
                    keywords: None,
                }),
                moved: false,
                customer: SpatialState::stopped("canon"),
                shopkeeper: SpatialState::stopped("canon"),
                formation: Formation::present("canon"),
                target_formation: actor.is_clerk().then(|| Formation::present("canon")),
                truth: None,
            }
        })
        .collect();
    Session {
        header: SessionHeader {
            record: RecordVersion::V1,
            session: session.to_owned(),
            store: store.to_owned(),
            robot: None,
            source: Source::HumanHuman,
            demonstrator: Some("sk-1".to_owned()),
            started,
            ended: started + 2.0 + actions.len() as f64,
            landmarks: landmarks.to_vec(),
        },
        actions,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_are_valid_records() {
        for n in [0, 1, 7] {
            let s = sample_session("store-a", "store-a/2026/0001", 100.0, n);
            assert_eq!(super::super::validate(&s), vec![], "{n} actions");
            assert_eq!(s.actions.len(), n);
        }
    }
}

//! Turn-taking on hand-made sessions where the right steps are known.

use hri_policies::actions::{self, DelayTable, Response, Side, StepKind, TurnModel};
use hri_shared::record::{self, Action, Actor, Formation, Session, SpatialState, Speech};

fn session(actors: &[(Actor, f64)]) -> Session {
    let workspace = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("policies/ has a parent");
    let text = std::fs::read_to_string(workspace.join("shared/tests/fixtures/good/example.jsonl"))
        .unwrap();
    let mut s = record::parse_session(&text).unwrap();
    s.actions = actors
        .iter()
        .map(|&(actor, t)| Action {
            t,
            actor,
            speech: Some(Speech {
                text: format!("{} at {t}", actor.as_str()),
                keywords: None,
            }),
            moved: false,
            customer: SpatialState::stopped("canon"),
            shopkeeper: SpatialState::stopped("canon"),
            formation: Formation::present("canon"),
            target_formation: actor.is_clerk().then(|| Formation::present("canon")),
            truth: None,
        })
        .collect();
    assert!(record::validate(&s).is_empty());
    s
}

use Actor::{Customer as C, Shopkeeper as S};

#[test]
fn consecutive_actions_of_one_side_imply_a_yield_of_the_other() {
    // C S S C C  ->  C S [C-yield] S C [S-yield] C
    let s = session(&[(C, 101.0), (S, 102.0), (S, 110.0), (C, 111.0), (C, 112.0)]);
    let st = actions::steps(&s, 3.5);
    let kinds: Vec<(Side, Option<usize>, bool)> = st
        .iter()
        .map(|x| (x.side, x.index(), x.is_yield()))
        .collect();
    assert_eq!(
        kinds,
        [
            (Side::Customer, Some(0), false),
            (Side::Clerk, Some(1), false),
            (Side::Customer, Some(1), true),
            (Side::Clerk, Some(2), false),
            (Side::Customer, Some(3), false),
            (Side::Clerk, Some(3), true),
            (Side::Customer, Some(4), false),
        ]
    );
    // The customer yield happens one threshold after the clerk's action.
    assert!((st[2].t - 105.5).abs() < 1e-9);
    // A yield never happens after the next real action.
    assert!((st[5].t - 112.0).abs() < 1e-9);
}

#[test]
fn a_session_opened_by_the_clerk_starts_with_a_customer_yield() {
    let s = session(&[(S, 101.0), (C, 103.0)]);
    let st = actions::steps(&s, 3.5);
    assert_eq!(st[0].kind, StepKind::Yield { after: None });
    assert_eq!(st[1].kind, StepKind::Action(0));
}

#[test]
fn yield_decision_points_have_history_and_responses() {
    let s = session(&[(C, 101.0), (S, 102.0), (S, 110.0), (C, 111.0), (C, 112.0)]);
    let (st, dps) = actions::decision_points(&s, TurnModel::Yields, 3.5);
    assert_eq!(dps.len(), 4, "C0, yield, C3, C4");
    // The yield's response is the second clerk action, timed from the yield.
    let y = &dps[1];
    assert!(st[y.trigger].is_yield());
    assert_eq!(y.history, [Some(0), Some(1), Some(2)]);
    match y.response {
        Response::Clerk { first, last, delay } => {
            assert_eq!((first, last), (2, 2));
            assert!((delay - 4.5).abs() < 1e-9);
        }
        other => panic!("{other:?}"),
    }
    // The first decision point pads its history.
    assert_eq!(dps[0].history, [None, None, Some(0)]);
    // C3 is followed by a clerk yield, C4 by the end: both "no action".
    assert_eq!(dps[2].response, Response::NoAction);
    assert_eq!(dps[3].response, Response::NoAction);
}

#[test]
fn pairs_merge_clerk_runs_and_give_no_action_to_lonely_customers() {
    let s = session(&[
        (C, 101.0),
        (S, 102.0),
        (S, 110.0),
        (C, 111.0),
        (C, 112.0),
        (S, 113.5),
    ]);
    let (_, dps) = actions::decision_points(&s, TurnModel::Pairs, 3.5);
    assert_eq!(dps.len(), 3);
    assert_eq!(
        dps[0].response,
        Response::Clerk {
            first: 1,
            last: 2,
            delay: 1.0
        }
    );
    assert_eq!(dps[1].response, Response::NoAction);
    assert_eq!(
        dps[2].response,
        Response::Clerk {
            first: 5,
            last: 5,
            delay: 1.5
        }
    );
}

#[test]
fn yield_threshold_is_the_mean_clerk_gap() {
    let a = session(&[(C, 101.0), (S, 102.0), (S, 105.0)]);
    let b = session(&[(S, 101.0), (S, 106.0), (C, 107.0)]);
    assert_eq!(actions::yield_threshold([&a, &b]), Some(4.0));
    let none = session(&[(C, 101.0), (S, 102.0)]);
    assert_eq!(actions::yield_threshold([&none]), None);
}

#[test]
fn delay_table_means_per_class_and_falls_back() {
    let t = DelayTable::fit([(1, 1.0), (1, 2.0), (2, 4.0), (3, f64::NAN), (3, -1.0)]);
    assert_eq!(t.delay(1), 1.5);
    assert_eq!(t.delay(2), 4.0);
    assert!((t.delay(3) - 7.0 / 3.0).abs() < 1e-12);
    assert!((t.delay(99) - 7.0 / 3.0).abs() < 1e-12);
}

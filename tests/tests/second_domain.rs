//! The second shop domain end to end on tiny data (issue 13): bike-shop
//! visits simulated from configs/domains/bikes, DNN-3-AM fitted on two of
//! its stores, the bundle loaded by tract and serving the third store in
//! the closed loop, better than a robot that never acts and speaking the
//! bike shop's words.

use hri_edge::brain::{Brain, BrainConfig, World};
use hri_edge::{RobotClerk, run_robot};
use hri_policies::predict::{FitConfig, PredictorKind, Runtime, fit};
use hri_policies::text::Dim;
use hri_shared::config::StoreLayout;
use hri_shared::record::{Actor, Session};
use hri_sim::phrases::words;
use hri_sim::{IdleClerk, Interpreter, Measures, SimParams, Visit, human_sessions, run_session};

fn bikes(n: u8) -> StoreLayout {
    let p = format!(
        "{}/../configs/domains/bikes/store-{n}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    StoreLayout::load(p.as_ref()).expect("bike store")
}

#[test]
fn a_bike_shop_trains_decodes_and_serves() {
    let params = SimParams::default();
    let mut train: Vec<Session> = human_sessions(&bikes(1), &params, 20, 3);
    train.extend(human_sessions(&bikes(2), &params, 20, 4));
    let mut cfg = FitConfig::new(PredictorKind::Dnn3Am);
    cfg.train.max_epochs = 40;
    cfg.customer_text.dim = Dim::Fixed(24);
    cfg.clerk_text.dim = Dim::Fixed(24);
    cfg.keywords.lsa.dim = Dim::Fixed(16);
    let (_, bytes) = fit(&train, &cfg, &mut |_| {}).expect("fit");
    let (_, rt) = Runtime::load(&bytes).expect("load");
    let serve = bikes(3);
    let brain = Brain::new(rt, World::from_store(&serve), BrainConfig::default(), None);
    let mut robot = RobotClerk::new(brain, "robot-bikes");
    let (n, seed) = (6, 5);
    let mut said: Vec<String> = Vec::new();
    let m = run_robot(&serve, &params, &mut robot, n, seed, None, |_, s| {
        said.extend(
            s.actions
                .iter()
                .filter(|a| a.actor == Actor::Robot)
                .filter_map(|a| a.speech.as_ref().map(|sp| sp.text.clone())),
        );
    })
    .expect("closed loop");
    let interp = Interpreter::new(&serve.catalog);
    let mut idle = Measures::default();
    for i in 0..n {
        idle.add(
            &run_session(
                &Visit::new(&serve, &params, &interp, seed, i),
                &mut IdleClerk,
            )
            .measures,
        );
    }
    let (r, floor) = (m.behaviour_correctness(), idle.behaviour_correctness());
    eprintln!(
        "bikes-3: robot {r:.3}, idle {floor:.3}, {} utterances",
        said.len()
    );
    assert!(r > floor, "robot {r:.3} vs idle {floor:.3}");
    let has = |w: &str| said.iter().any(|t| words(t).iter().any(|x| x == w));
    assert!(
        has("bike") || has("bikes"),
        "the robot never spoke of bikes"
    );
    assert!(!has("camera"), "the robot spoke of cameras in a bike shop");
}

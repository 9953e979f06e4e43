//! The robot in the simulated shop on a tiny model fitted here: it serves
//! customers at a fixed share of the human clerk it learned from, and its
//! visits are written as human-robot records with a verdict on every
//! action.

use hri_edge::brain::{Brain, BrainConfig, World};
use hri_edge::{RobotClerk, run_robot};
use hri_policies::predict::{FitConfig, PredictorKind, Runtime, fit};
use hri_policies::text::Dim;
use hri_shared::config::StoreLayout;
use hri_shared::record::{Actor, Session, Source, read_session};
use hri_sim::{IdleClerk, Interpreter, Measures, SimParams, Visit, human_clerk, run_session};

fn store() -> StoreLayout {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-a.toml"
    );
    StoreLayout::load(p.as_ref()).unwrap()
}

#[test]
fn the_robot_keeps_its_share_of_the_human_clerk_and_writes_judged_records() {
    let store = store();
    let params = SimParams::default();
    let interp = Interpreter::new(&store.catalog);
    let train: Vec<Session> = (0..30)
        .map(|i| {
            let mut c = human_clerk(&store, &params, 11, i);
            run_session(&Visit::new(&store, &params, &interp, 11, i), &mut c).session
        })
        .collect();
    // The thesis's predictor, as the fleet trains it (NB-3 idles as a
    // robot: 0.147 of the human here).
    let mut cfg = FitConfig::new(PredictorKind::Dnn3Am);
    cfg.train.max_epochs = 60;
    cfg.customer_text.dim = Dim::Fixed(24);
    cfg.clerk_text.dim = Dim::Fixed(24);
    cfg.keywords.lsa.dim = Dim::Fixed(16);
    let (_, bytes) = fit(&train, &cfg, &mut |_| {}).unwrap();
    let (_, rt) = Runtime::load(&bytes).unwrap();
    let brain = Brain::new(rt, World::from_store(&store), BrainConfig::default(), None);
    let mut robot = RobotClerk::new(brain, "robot-test");
    let dir = tempfile::tempdir().unwrap();
    let (n, seed) = (8, 5);
    let m = run_robot(
        &store,
        &params,
        &mut robot,
        n,
        seed,
        Some(dir.path()),
        |_, _| {},
    )
    .unwrap();
    // The same visits (seed, index) served by the idle floor and by the
    // human clerk the robot learned from.
    let (mut idle, mut human) = (Measures::default(), Measures::default());
    for i in 0..n {
        let visit = Visit::new(&store, &params, &interp, seed, i);
        idle.add(&run_session(&visit, &mut IdleClerk).measures);
        let mut clerk = human_clerk(&store, &params, seed, i);
        human.add(&run_session(&visit, &mut clerk).measures);
    }
    let (r, h) = (m.behaviour_correctness(), human.behaviour_correctness());
    let share = r / h;
    eprintln!(
        "behaviour correctness: robot {r:.3}, human {h:.3} ({share:.3} of the human), idle {:.3}",
        idle.behaviour_correctness()
    );
    assert!(r > idle.behaviour_correctness(), "robot {r:.3} vs {idle:?}");
    // A regression floor, as a share of the human clerk so it can rise
    // with the learner (issue 13): measured 0.344 (0.339 / 0.985) on this
    // tiny model (30 visits); at real size the robot keeps 0.46.
    assert!(
        share >= 0.32,
        "the robot scores {share:.3} of the human clerk ({r:.3} / {h:.3}); \
         it was 0.344 when this floor was set"
    );
    // The simulator drops a goal at the landmark the robot already stands at.
    assert!(m.clerk_actions > 0 && robot.stats.actions >= m.clerk_actions);
    assert_eq!(robot.stats.errors, 0);
    let mut robot_actions = 0;
    for i in 0..n {
        let s = read_session(&dir.path().join(format!("{i:05}.jsonl"))).unwrap();
        assert_eq!(s.header.source, Source::HumanRobot);
        assert_eq!(s.header.robot.as_deref(), Some("robot-test"));
        for a in &s.actions {
            let verdict = a.truth.as_ref().and_then(|t| t.verdict.as_ref());
            assert!(verdict.is_some(), "session {i}: no verdict on {a:?}");
            robot_actions += usize::from(a.actor == Actor::Robot);
        }
    }
    assert_eq!(robot_actions, m.clerk_actions);
    assert!(
        m.yields > 0,
        "silences after the robot's actions are judged as yields"
    );
}

//! Presenting a product before describing it, on the robot's own
//! initiative: which clusters present (learned from where clerks said
//! them), and the decode that moves a description of an unpresented
//! product onto its presentation.

mod common;

use hri_policies::predict::{
    ActionSpace, FitConfig, FormationKey, Memory, OPENER, PredictorKind, RobotAction, SourceRef,
    SpeechCluster, fit, plain_choice, present_first, target_formation,
};
use hri_shared::record::Actor;

fn cluster(typical: &str, opens: f32) -> SpeechCluster {
    SpeechCluster {
        typical: typical.into(),
        source: SourceRef {
            session: "s".into(),
            index: 0,
        },
        size: 5,
        coherence: 0.8,
        speakable: true,
        centroid: vec![1.0],
        on_customer: None,
        on_yield: None,
        fact: true,
        by_product: Vec::new(),
        answers: Vec::new(),
        opens,
        closes: 0.0,
    }
}

fn at(cluster: Option<u32>, product: &str) -> RobotAction {
    RobotAction {
        cluster,
        target: FormationKey {
            kind: "present_object".into(),
            target: Some(product.into()),
        },
    }
}

/// Clusters: 0 "this is the A" (presents), 1 "it weighs 14 kilograms"
/// (describes), 2 "let me know if I can help" (describes nothing, but
/// seldom first on the clerk's own initiative). Classes at products "a"
/// and "b"; only "a" has a presenting class.
fn space() -> ActionSpace {
    ActionSpace::from_actions(
        vec![
            cluster("this is the a", 0.9),
            cluster("it weighs 14 kilograms", 0.1),
            cluster("let me know if i can help", 0.05),
        ],
        [
            at(Some(0), "a"),
            at(Some(1), "a"),
            at(Some(1), "b"),
            at(Some(2), "a"),
        ],
    )
}

fn class(s: &ActionSpace, a: RobotAction) -> usize {
    s.class_of(&a).unwrap() as usize
}

#[test]
fn a_description_of_an_unpresented_product_becomes_its_presentation() {
    let s = space();
    let mut p = vec![0.0f32; s.classes()];
    p[0] = 0.3;
    p[class(&s, at(Some(0), "a"))] = 0.05;
    p[class(&s, at(Some(1), "a"))] = 0.4;
    p[class(&s, at(Some(1), "b"))] = 0.15;
    p[class(&s, at(Some(2), "a"))] = 0.1;
    // Without the rule the robot describes the product nobody presented.
    assert_eq!(
        plain_choice(&s, &p, &Memory::new()).0 as usize,
        class(&s, at(Some(1), "a"))
    );
    let mut q = p.clone();
    let moved = present_first(&s, &mut q, &Memory::new());
    // Everything said about "a" but its presentation goes to it; "b" has
    // no presenting class, so its description is only taken out.
    assert!((moved - 0.5).abs() < 1e-6, "moved {moved}");
    assert!((q[class(&s, at(Some(0), "a"))] - 0.55).abs() < 1e-6);
    assert_eq!(q[class(&s, at(Some(1), "b"))], 0.0);
    assert_eq!(q[0], 0.3, "waiting keeps its share");
    assert_eq!(
        plain_choice(&s, &q, &Memory::new()).0 as usize,
        class(&s, at(Some(0), "a"))
    );
}

#[test]
fn once_presented_a_product_is_described_as_the_net_says() {
    let s = space();
    let mut p = vec![0.0f32; s.classes()];
    p[0] = 0.3;
    p[class(&s, at(Some(1), "a"))] = 0.4;
    let mut m = Memory::new();
    // A greeting at "a" presents nothing.
    m.insert(2, Some("a"));
    let mut q = p.clone();
    assert!(present_first(&s, &mut q, &m) > 0.0);
    // The presentation does.
    m.insert(0, Some("a"));
    let mut q = p.clone();
    assert_eq!(present_first(&s, &mut q, &m), 0.0);
    assert_eq!(q, p);
}

#[test]
fn the_presenting_share_is_spread_evenly_when_the_net_gave_it_none() {
    let mut s = space();
    s.clusters[2].opens = 0.9;
    let mut p = vec![0.0f32; s.classes()];
    p[class(&s, at(Some(1), "a"))] = 0.6;
    present_first(&s, &mut p, &Memory::new());
    assert!((p[class(&s, at(Some(0), "a"))] - 0.3).abs() < 1e-6);
    assert!((p[class(&s, at(Some(2), "a"))] - 0.3).abs() < 1e-6);
}

/// On simulated visits, the clusters learned to present a product are the
/// clerks' introductions (the simulator's truth, read here by the test,
/// never by the learner), and greetings are not among them.
#[test]
fn the_clusters_that_present_are_the_introductions() {
    let train = common::sessions(40, 1);
    let cfg: FitConfig = common::tiny(PredictorKind::Nb3);
    let (_, bytes) = fit(&train, &cfg, &mut |_| {}).unwrap();
    let (_, rt) = hri_policies::predict::Runtime::load(&bytes).unwrap();
    let model = rt.model();
    // Each presenting cluster's members, by their true intent.
    let mut intents: std::collections::BTreeMap<String, usize> = Default::default();
    for s in &train {
        for (i, a) in s.actions.iter().enumerate() {
            let (Some(sp), Some(t)) = (&a.speech, &a.truth) else {
                continue;
            };
            // Said by a clerk at a product (a cluster never said at one
            // presents nothing and keeps the default 1).
            if a.actor != Actor::Shopkeeper || target_formation(s, i).target.is_none() {
                continue;
            }
            let Some(c) = model.cluster_of_text(&sp.text) else {
                continue;
            };
            if model.space.clusters[c as usize].opens >= OPENER {
                *intents
                    .entry(t.intent.clone().unwrap_or_default())
                    .or_default() += 1;
            }
        }
    }
    let total: usize = intents.values().sum();
    let introduce = intents.get("introduce").copied().unwrap_or(0);
    assert!(total > 0, "no cluster presents");
    assert!(
        introduce * 10 >= total * 8,
        "presenting clusters hold {intents:?}"
    );
    assert_eq!(intents.get("offer_help"), None, "{intents:?}");
}

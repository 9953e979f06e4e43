//! The session memory, the factored decision and the context wordings, on
//! hand-made action spaces and on a small model fitted on simulated
//! sessions.

mod common;

use hri_policies::actions::HISTORY;
use hri_policies::predict::{
    ActionSpace, FitConfig, FormationKey, Memory, PredictorKind, RobotAction, Runtime, SourceRef,
    SpeechCluster, Wording, factored_choice, fit, history_inputs, memory_horizon, training_set,
};

fn config(kind: PredictorKind) -> FitConfig {
    common::tiny(kind)
}

fn source() -> SourceRef {
    SourceRef {
        session: "s".into(),
        index: 0,
    }
}

fn cluster(typical: &str, fact: bool) -> SpeechCluster {
    SpeechCluster {
        typical: typical.into(),
        source: source(),
        size: 5,
        coherence: 0.8,
        speakable: true,
        centroid: vec![1.0],
        on_customer: None,
        on_yield: None,
        fact,
        by_product: Vec::new(),
        answers: Vec::new(),
        opens: 1.0,
        closes: 0.0,
    }
}

fn target(kind: &str) -> FormationKey {
    FormationKey {
        kind: kind.into(),
        target: None,
    }
}

/// Clusters: 0 "it weighs 14 kilograms" (a fact), 1 "yes" (said again and
/// again). Classes: 0 none, then (0, face), (0, wait), (1, face), (move).
fn space() -> ActionSpace {
    ActionSpace::from_actions(
        vec![
            cluster("it weighs 14 kilograms", true),
            cluster("yes", false),
        ],
        [
            RobotAction {
                cluster: Some(0),
                target: target("face_to_face"),
            },
            RobotAction {
                cluster: Some(0),
                target: target("waiting"),
            },
            RobotAction {
                cluster: Some(1),
                target: target("face_to_face"),
            },
            RobotAction {
                cluster: None,
                target: target("face_to_face"),
            },
        ],
    )
}

fn class(space: &ActionSpace, cluster: Option<u32>, kind: &str) -> usize {
    space
        .class_of(&RobotAction {
            cluster,
            target: target(kind),
        })
        .unwrap() as usize
}

#[test]
fn speaking_wins_on_its_total_probability_then_the_best_class_inside() {
    let s = space();
    let mut p = vec![0.0f32; s.classes()];
    p[0] = 0.34;
    p[class(&s, Some(0), "face_to_face")] = 0.2;
    p[class(&s, Some(0), "waiting")] = 0.25;
    p[class(&s, Some(1), "face_to_face")] = 0.01;
    p[class(&s, None, "face_to_face")] = 0.2;
    // Plain argmax says nothing; saying cluster 0 (anywhere) is likelier
    // (0.45).
    let (c, prob) = factored_choice(&s, &p, &Memory::new());
    assert_eq!(c as usize, class(&s, Some(0), "waiting"));
    assert_eq!(prob, 0.25);
}

#[test]
fn the_decode_never_repeats_a_fact_the_session_already_has() {
    let s = space();
    let mut p = vec![0.0f32; s.classes()];
    p[0] = 0.1;
    p[class(&s, Some(0), "face_to_face")] = 0.5;
    p[class(&s, Some(0), "waiting")] = 0.2;
    p[class(&s, Some(1), "face_to_face")] = 0.15;
    p[class(&s, None, "face_to_face")] = 0.05;
    let mut m = Memory::new();
    assert_eq!(
        factored_choice(&s, &p, &m).0 as usize,
        class(&s, Some(0), "face_to_face")
    );
    // A fact said of a product is no news where the robot names none
    // (it is about the product at hand).
    m.insert(0, Some("sony"));
    let (c, _) = factored_choice(&s, &p, &m);
    assert_eq!(c as usize, class(&s, Some(1), "face_to_face"));
    // What is not a fact may be said again.
    m.insert(1, None);
    let (c, _) = factored_choice(&s, &p, &m);
    assert_eq!(c as usize, class(&s, Some(1), "face_to_face"));
}

#[test]
fn a_fact_is_news_at_another_product_not_at_the_one_at_hand() {
    let mut m = Memory::new();
    m.insert(0, Some("sony"));
    assert!(m.said_near(0, Some("sony")));
    assert!(
        !m.said_near(0, Some("canon")),
        "another product's fact is news"
    );
    assert!(m.said_near(0, None), "said at no product: the one at hand");
    assert!(!m.said_near(1, Some("sony")), "another cluster");
    m.insert(1, None);
    assert!(
        m.said_near(1, Some("canon")),
        "a fact told at no product was about the one at hand"
    );
}

#[test]
fn an_answer_repeats_a_fact_only_as_much_as_the_learned_factor_lets() {
    use hri_policies::predict::answer::damp_repeats;
    use hri_policies::predict::{plain_choice, repeats, speaks};
    let s = space();
    let mut p = vec![0.0f32; s.classes()];
    p[0] = 0.1;
    p[class(&s, Some(0), "face_to_face")] = 0.5;
    p[class(&s, Some(1), "face_to_face")] = 0.3;
    p[class(&s, None, "face_to_face")] = 0.1;
    let none = Memory::new();
    let decide = |factor: f32, m: &Memory| {
        let mut q = p.clone();
        damp_repeats(&mut q, factor, |c| repeats(&s, c, m), |c| speaks(&s, c));
        let total: f32 = q.iter().sum();
        assert!((total - 1.0).abs() < 1e-5, "renormalized: {total}");
        assert_eq!(
            q[0], p[0],
            "what is said changes, not whether: silence keeps its share"
        );
        let moved = class(&s, None, "face_to_face");
        assert_eq!(q[moved], p[moved], "a move without a word keeps its share");
        plain_choice(&s, &q, &none).0 as usize
    };
    assert_eq!(
        decide(0.0, &none),
        class(&s, Some(0), "face_to_face"),
        "nothing said: nothing damped"
    );
    let mut m = Memory::new();
    m.insert(0, None);
    assert_eq!(
        decide(1.0, &m),
        class(&s, Some(0), "face_to_face"),
        "factor 1 leaves the core's answer"
    );
    assert_eq!(
        decide(0.7, &m),
        class(&s, Some(0), "face_to_face"),
        "a light factor keeps a strong answer"
    );
    assert_eq!(
        decide(0.5, &m),
        class(&s, Some(1), "face_to_face"),
        "a heavier one gives the next answer"
    );
}

#[test]
fn a_fitted_model_never_repeats_a_fact_on_its_own_initiative() {
    let train = common::sessions(24, 1);
    let (_, bytes) = fit(&train, &config(PredictorKind::Nb3), &mut |_| {}).unwrap();
    let (_, rt) = Runtime::load(&bytes).unwrap();
    let model = rt.model();
    assert!(model.space.clusters.iter().any(|c| c.fact));
    let test = common::sessions(6, 2);
    let mut checked = 0;
    for (s, (steps, dps)) in
        test.iter()
            .zip(training_set(&test, model.yields, model.yield_threshold))
    {
        let said = Memory::clerk_said(model, s);
        for dp in &dps {
            let history = history_inputs(s, &steps, dp);
            let memory = Memory::before(&said, memory_horizon(&steps, dp));
            let (_, d) = rt.decide_in(&history, &memory).unwrap();
            let after_yield = matches!(
                history[HISTORY - 1],
                hri_policies::predict::StepInput::Yield { .. }
            );
            if !after_yield {
                continue;
            }
            if let Some((c, product)) = d
                .chosen
                .as_ref()
                .and_then(|c| Some((c.cluster?, c.target.target.as_deref())))
            {
                let fact = model.space.clusters[c as usize].fact;
                assert!(
                    !(fact && memory.said_about(c, product)),
                    "repeated fact {c} ({product:?})"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 0);
}

#[test]
fn a_yield_picks_the_proactive_form() {
    let mut k = cluster("14 kilograms", true);
    k.on_customer = Some(Wording {
        text: "14 kilograms".into(),
        source: source(),
    });
    k.on_yield = Some(Wording {
        text: "it is also only 14 kilograms".into(),
        source: source(),
    });
    assert_eq!(k.wording(true).0, "it is also only 14 kilograms");
    assert_eq!(k.wording(false).0, "14 kilograms");
    // A fitted model: every yield decision that speaks says the
    // proactive wording of its cluster where it has one.
    let train = common::sessions(24, 1);
    let (_, bytes) = fit(&train, &config(PredictorKind::Nb3), &mut |_| {}).unwrap();
    let (_, rt) = Runtime::load(&bytes).unwrap();
    let model = rt.model();
    let contexts = model
        .space
        .clusters
        .iter()
        .filter(|c| c.on_yield.is_some() && c.on_customer.is_some())
        .count();
    assert!(contexts > 0, "no cluster said in both contexts");
    let test = common::sessions(6, 2);
    let mut spoke = 0;
    for (s, (steps, dps)) in
        test.iter()
            .zip(training_set(&test, model.yields, model.yield_threshold))
    {
        for dp in &dps {
            let history = history_inputs(s, &steps, dp);
            let after_yield = matches!(
                history[HISTORY - 1],
                hri_policies::predict::StepInput::Yield { .. }
            );
            let (_, d) = rt.decide_in(&history, &Memory::new()).unwrap();
            let Some((c, text, product)) = d
                .chosen
                .as_ref()
                .and_then(|c| Some((c.cluster?, c.text.clone()?, c.target.target.clone())))
            else {
                continue;
            };
            let k = &model.space.clusters[c as usize];
            // The wording said at the class's product in this context, else
            // the cluster's wording of this context.
            let at = product
                .as_deref()
                .and_then(|p| k.by_product.iter().find(|w| w.product == p));
            let (here, context) = if after_yield {
                (at.and_then(|w| w.on_yield.as_ref()), k.on_yield.as_ref())
            } else {
                (
                    at.and_then(|w| w.on_customer.as_ref()),
                    k.on_customer.as_ref(),
                )
            };
            let expected = here.or(context);
            if let Some(w) = expected {
                assert_eq!(text, w.text);
                spoke += usize::from(after_yield);
            }
        }
    }
    assert!(spoke > 0, "no yield decision spoke");
}

#[test]
fn the_clerk_speech_is_not_turned_silent() {
    let train = common::sessions(24, 1);
    let (manifest, _) = fit(&train, &config(PredictorKind::Nb1), &mut |_| {}).unwrap();
    let silent = manifest.metrics["silent_share"];
    assert!(silent < 0.05, "{silent}");
    assert!(manifest.metrics["speakable_clusters"] > 5.0);
}

#[test]
fn a_paraphrase_of_a_long_reply_lands_in_a_speakable_cluster() {
    let train = common::sessions(24, 1);
    let (_, bytes) = fit(&train, &config(PredictorKind::Nb1), &mut |_| {}).unwrap();
    let (_, rt) = Runtime::load(&bytes).unwrap();
    let model = rt.model();
    // The longest clerk replies of other visits, said another way: the
    // halves swapped and every third word left out.
    let mut long: Vec<String> = common::sessions(8, 2)
        .iter()
        .flat_map(|s| &s.actions)
        .filter(|a| a.actor.is_clerk())
        .filter_map(|a| a.speech.as_ref().map(|s| s.text.clone()))
        .filter(|t| t.split_whitespace().count() >= 12)
        .collect();
    long.sort_by_key(|t| std::cmp::Reverse(t.split_whitespace().count()));
    long.dedup();
    long.truncate(20);
    assert!(long.len() >= 10, "{} long replies", long.len());
    let mut speakable = 0;
    for t in &long {
        let w: Vec<&str> = t.split_whitespace().collect();
        let (a, b) = w.split_at(w.len() / 2);
        let said: Vec<&str> = b
            .iter()
            .chain(a)
            .enumerate()
            .filter(|(i, _)| i % 3 != 2)
            .map(|(_, w)| *w)
            .collect();
        let c = model.cluster_of_text(&said.join(" "));
        speakable += usize::from(c.is_some_and(|c| model.space.clusters[c as usize].speakable));
    }
    assert!(
        speakable * 10 >= long.len() * 9,
        "{speakable} of {}",
        long.len()
    );
}

#[test]
fn a_visit_the_robot_closed_stays_closed_on_a_yield() {
    let train = common::sessions(24, 1);
    let (_, bytes) = fit(&train, &config(PredictorKind::Nb3), &mut |_| {}).unwrap();
    let (_, mut rt) = Runtime::load(&bytes).unwrap();
    let model = rt.model().clone();
    // The goodbye ends the clerks' visits: the data make it a closer.
    let closer = model
        .space
        .clusters
        .iter()
        .position(|c| c.closes >= hri_policies::predict::CLOSER)
        .expect("no cluster closes visits") as u32;
    let mut closed = Memory::new();
    closed.insert(closer, None);
    let test = common::sessions(6, 2);
    let (mut yields, mut acted_without) = (0, 0);
    for (s, (steps, dps)) in
        test.iter()
            .zip(training_set(&test, model.yields, model.yield_threshold))
    {
        for dp in &dps {
            let history = history_inputs(s, &steps, dp);
            if !matches!(
                history[HISTORY - 1],
                hri_policies::predict::StepInput::Yield { .. }
            ) {
                continue;
            }
            yields += 1;
            rt.set_decode(Default::default());
            let (_, d) = rt.decide_in(&history, &closed).unwrap();
            assert_eq!(
                d.class,
                hri_policies::predict::NO_ACTION,
                "acted after the goodbye"
            );
            rt.set_decode(hri_policies::predict::Decode {
                stay_closed: false,
                ..Default::default()
            });
            let (_, d) = rt.decide_in(&history, &closed).unwrap();
            acted_without += usize::from(d.class != hri_policies::predict::NO_ACTION);
        }
    }
    assert!(yields > 0);
    assert!(acted_without > 0, "the rule changed no decision");
}

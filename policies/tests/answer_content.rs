//! What the customer's words, the product at hand and the pauses between
//! clerk actions add to the decision: the answer model, the wordings per
//! product, the no-repeat rule keyed by product and the yield threshold.

mod common;

use hri_policies::actions;
use hri_policies::predict::AnswerRetrieval;
use hri_policies::predict::answer::{AnswerModel, groups, reweigh};
use hri_policies::predict::{
    ActionSpace, AnswerWording, FitConfig, FormationKey, Memory, PredictorKind, ProductWording,
    RobotAction, SourceRef, SpeechCluster, Wording, fit, plain_choice,
};
use hri_policies::text::Dim;
use hri_policies::text::{Vocabulary, wording_in};
use hri_shared::record::{self, Action, Actor, Formation, Session, SpatialState, Speech};

fn source(index: usize) -> SourceRef {
    SourceRef {
        session: "s".into(),
        index,
    }
}

fn said(text: &str, index: usize) -> Option<Wording> {
    Some(Wording {
        text: text.into(),
        source: source(index),
    })
}

fn cluster(typical: &str) -> SpeechCluster {
    SpeechCluster {
        typical: typical.into(),
        source: source(0),
        size: 4,
        coherence: 0.8,
        speakable: true,
        centroid: vec![1.0],
        on_customer: None,
        on_yield: None,
        fact: true,
        by_product: Vec::new(),
        answers: Vec::new(),
        opens: 1.0,
        closes: 0.0,
    }
}

#[test]
fn the_feature_word_decides_among_the_chatter() {
    // Label 0: battery answers, 1: lens answers, 2: no words; the talk
    // around the question is the same for both.
    let ex = [
        (
            "i take pictures of markets how long does the battery last",
            0,
        ),
        ("for a trip to italy what about the battery", 0),
        ("the battery is it good i take pictures of birds", 0),
        ("i take pictures of markets what lens does it have", 1),
        ("for a trip to italy what about the lens", 1),
        ("the lens is it good i take pictures of birds", 1),
        ("uh huh", 2),
        ("uh huh ok", 2),
    ];
    let m = AnswerModel::fit(&ex, &[0, 1]).unwrap();
    assert_eq!(m.none(), 2);
    assert_eq!((m.label(Some(1)), m.label(None)), (1, 2));
    for damping in [0.0, 1.0] {
        let s = m
            .scores_damped("i mostly take pictures of markets and the battery", damping)
            .unwrap();
        assert_eq!(s[0], 0.0, "{s:?}");
        assert!(s[1] < 0.0 && s[2] < 0.0, "{s:?}");
    }
    assert!(m.scores("zzz qqq").is_none(), "no known term, no opinion");
    // The core prefers the lens (class 2) 2:1; the words turn it around.
    let label = |c: u32| m.label(c.checked_sub(1));
    let s = m.scores_damped("and the battery", 0.0).unwrap();
    let mut p = vec![0.2, 0.27, 0.53];
    reweigh(&mut p, &s, 4.0, label);
    assert!(p[1] > p[2], "{p:?}");
    assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    // Weight 0 leaves the core alone.
    let mut q = vec![0.2, 0.27, 0.53];
    reweigh(&mut q, &s, 0.0, label);
    assert_eq!(q, [0.2, 0.27, 0.53]);
}

#[test]
fn one_fact_at_two_products_is_one_label() {
    // Clusters 0 and 2: the battery at two cameras (close centroids);
    // cluster 1: the lens.
    let (a, b, c) = ([1.0f32, 0.0, 0.0], [0.0f32, 1.0, 0.0], [0.9f32, 0.0, 0.436]);
    assert_eq!(groups(&[&a, &b, &c], 0.8), [0, 1, 0]);
    assert_eq!(groups(&[&a, &b, &c], 1.1), [0, 1, 2]);
    let ex = [
        ("how long does the battery last", 0),
        ("and the battery", 2),
        ("what lens does it have", 1),
        ("and the lens", 1),
    ];
    let m = AnswerModel::fit(&ex, &groups(&[&a, &b, &c], 0.8)).unwrap();
    assert_eq!(m.none(), 2);
    assert_eq!(m.label(Some(0)), m.label(Some(2)));
    // What the canon's answers taught holds for the sony's.
    let s = m.scores_damped("the battery please", 0.0).unwrap();
    assert_eq!(s[m.label(Some(2)) as usize], 0.0, "{s:?}");
}

#[test]
fn a_garbled_context_member_loses_to_one_like_the_cluster() {
    let texts = [
        "it weighs 302 grams",
        "this one weighs 304 grams",
        "it weighs about 302 grams",
        "ok so this camel about does i'll grams",
        "ok so it is also only 302 grams",
    ];
    // Said after a pause: a garbled member and a clean one.
    let k = wording_in(&texts, &[3, 4], &Vocabulary::default()).unwrap();
    assert_eq!(texts[k], "ok so it is also only 302 grams");
    let k = wording_in(&texts, &[0, 4], &Vocabulary::default()).unwrap();
    assert_eq!(texts[k], "it weighs 302 grams", "the most like the cluster");
    assert!(wording_in(&texts, &[], &Vocabulary::default()).is_none());
}

#[test]
fn the_wording_names_the_product_at_hand() {
    let mut k = cluster("the sony has a zeiss lens");
    k.on_customer = said("the sony has a zeiss lens", 0);
    k.on_yield = said("and it also has a zeiss lens", 1);
    k.by_product = vec![
        ProductWording {
            product: "nikon".into(),
            on_customer: said("the nikon has a 24 to 3000 millimetre lens", 2),
            on_yield: None,
        },
        ProductWording {
            product: "sony".into(),
            on_customer: said("the sony has a zeiss lens", 0),
            on_yield: said("and the sony also has a zeiss lens", 3),
        },
    ];
    let at = |p: Option<&str>, y: bool| k.wording_at(p, y).0.to_owned();
    assert_eq!(
        at(Some("nikon"), false),
        "the nikon has a 24 to 3000 millimetre lens"
    );
    assert_eq!(at(Some("sony"), true), "and the sony also has a zeiss lens");
    // No wording of that context at the product: the context's form.
    assert_eq!(at(Some("nikon"), true), "and it also has a zeiss lens");
    // A product the cluster was never said at, or none: the context's.
    assert_eq!(at(Some("canon"), false), "the sony has a zeiss lens");
    assert_eq!(at(None, true), "and it also has a zeiss lens");
    assert_eq!(k.wording_at(Some("nikon"), false).1, &source(2));
}

fn at(kind: &str, target: &str) -> FormationKey {
    FormationKey {
        kind: kind.into(),
        target: Some(target.into()),
    }
}

#[test]
fn the_decode_never_repeats_a_fact_about_the_same_product() {
    // One fact cluster said at two cameras, and a second cluster.
    let space = ActionSpace::from_actions(
        vec![cluster("it weighs 302 grams"), cluster("it has wifi")],
        [
            RobotAction {
                cluster: Some(0),
                target: at("present_object", "canon"),
            },
            RobotAction {
                cluster: Some(0),
                target: at("present_object", "sony"),
            },
            RobotAction {
                cluster: Some(1),
                target: at("present_object", "canon"),
            },
        ],
    );
    let class = |c: u32, p: &str| {
        space
            .class_of(&RobotAction {
                cluster: Some(c),
                target: at("present_object", p),
            })
            .unwrap()
    };
    let mut p = vec![0.0f32; space.classes()];
    p[class(0, "canon") as usize] = 0.5;
    p[class(0, "sony") as usize] = 0.3;
    p[class(1, "canon") as usize] = 0.2;
    let mut m = Memory::new();
    assert_eq!(plain_choice(&space, &p, &m).0, class(0, "canon"));
    // Told at the canon: the same fact at the sony is news.
    m.insert(0, Some("canon"));
    assert_eq!(plain_choice(&space, &p, &m).0, class(0, "sony"));
    m.insert(0, Some("sony"));
    assert_eq!(plain_choice(&space, &p, &m).0, class(1, "canon"));
    // Everything said: waiting is what is left.
    m.insert(1, Some("canon"));
    assert_eq!(plain_choice(&space, &p, &m).0, 0);
}

fn clerk_says(t: f64, text: &str) -> Action {
    Action {
        t,
        actor: Actor::Shopkeeper,
        speech: Some(Speech {
            text: text.into(),
            keywords: None,
        }),
        moved: false,
        customer: SpatialState::stopped("canon"),
        shopkeeper: SpatialState::stopped("canon"),
        formation: Formation::present("canon"),
        target_formation: Some(Formation::present("canon")),
        truth: None,
    }
}

/// The fixture session with `actions` in place of its own.
fn session(actions: Vec<Action>) -> Session {
    let workspace = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("policies/ has a parent");
    let text = std::fs::read_to_string(workspace.join("shared/tests/fixtures/good/example.jsonl"))
        .unwrap();
    let mut s = record::parse_session(&text).unwrap();
    s.actions = actions;
    s.header.started = 0.0;
    s.header.ended = 10_000.0;
    assert!(record::validate(&s).is_empty());
    s
}

#[test]
fn the_yield_threshold_is_the_pause_not_the_gap() {
    // Every clerk action follows the one before after a 2 s pause plus
    // its own saying time at 4 words a second (an action's time is its end).
    let mut acts = Vec::new();
    let mut t = 10.0;
    for k in 0..24 {
        let n = 2 + (k % 8) * 3;
        let text = vec!["word"; n].join(" ");
        t += 2.0 + n as f64 / 4.0;
        acts.push(clerk_says(t, &text));
    }
    let th = actions::yield_threshold([&session(acts)]).unwrap();
    assert!((th - 2.0).abs() < 1e-6, "{th}");
    // Lengths that do not vary: the mean gap.
    let flat: Vec<Action> = (0..12)
        .map(|k| clerk_says(10.0 + 5.0 * k as f64, "a b c"))
        .collect();
    let th = actions::yield_threshold([&session(flat)]).unwrap();
    assert!((th - 5.0).abs() < 1e-9, "{th}");
}

#[test]
fn a_fitted_net_weighs_the_customers_words_on_held_out_points() {
    let train = common::sessions(16, 3);
    let mut cfg = FitConfig::new(PredictorKind::Dnn1);
    cfg.customer_text.dim = Dim::Fixed(16);
    cfg.clerk_text.dim = Dim::Fixed(16);
    cfg.keywords.lsa.dim = Dim::Fixed(8);
    cfg.train.max_epochs = 4;
    let (manifest, bytes) = fit(&train, &cfg, &mut |_| {}).unwrap();
    let m = &manifest.metrics;
    assert!(m["answer_points"] > 0.0, "{m:?}");
    // The chosen weights never expect fewer held-out answers right than
    // the core alone (weights 0 are among the choices).
    assert!(
        m["answer_expected_after"] >= m["answer_expected_before"],
        "{m:?}"
    );
    let (_, rt) = hri_policies::predict::Runtime::load(&bytes).unwrap();
    let a = rt.model().answer.as_ref().expect("an answer model");
    assert_eq!(
        a.bayes_weight as f64,
        m["answer_bayes_weight"] as f32 as f64
    );
    assert_eq!(
        a.retrieval_weight as f64,
        m["answer_retrieval_weight"] as f32 as f64
    );
    // The same data, the same choice: the answer model's fit and its
    // selection are deterministic.
    let (again, bytes_again) = fit(&train, &cfg, &mut |_| {}).unwrap();
    let answer_keys = |m: &std::collections::BTreeMap<String, f64>| {
        m.iter()
            .filter(|(k, _)| k.starts_with("answer_"))
            .map(|(k, v)| (k.clone(), *v))
            .collect::<Vec<_>>()
    };
    assert_eq!(answer_keys(m), answer_keys(&again.metrics));
    assert_eq!(bytes, bytes_again);
    // Naive Bayes has no held-out points to weigh it on.
    let (_, nb) = fit(&train, &FitConfig::new(PredictorKind::Nb1), &mut |_| {}).unwrap();
    let (_, rt) = hri_policies::predict::Runtime::load(&nb).unwrap();
    assert!(rt.model().answer.is_none());
}

/// Replies: 0 battery answers, 1 battery comparisons, 2 lens answers;
/// the chatter ("pictures of markets", "trip to italy") comes before
/// every kind of reply.
fn retrieval_examples() -> Vec<(Vec<String>, usize)> {
    [
        (
            "i take pictures of markets how long does the battery last",
            0,
        ),
        ("for a trip to italy what about the battery", 0),
        ("the battery is it good i take pictures of birds", 0),
        ("how does the battery compare to the nikon", 1),
        (
            "for a trip to italy how is the battery compared to the nikon",
            1,
        ),
        ("and the nikon how is its battery compared to this", 1),
        ("i take pictures of markets what lens does it have", 2),
        ("for a trip to italy what about the lens", 2),
        ("the lens is it good i take pictures of birds", 2),
    ]
    .iter()
    .map(|(t, l)| (hri_policies::predict::answer::terms(t), *l))
    .collect()
}

#[test]
fn a_word_said_before_every_kind_of_reply_weighs_less_than_the_feature() {
    let r = AnswerRetrieval::fit(&retrieval_examples(), 3).unwrap();
    let (battery, italy) = (r.term_weight("batteri"), r.term_weight("itali"));
    assert!(battery > 2.0 * italy, "battery {battery}, italy {italy}");
    // Unseen chatter, the feature word decides.
    let s = r
        .scores("we go to norway in june what about the lens")
        .unwrap();
    assert_eq!(argmax(&s), 2, "{s:?}");
}

#[test]
fn a_plain_question_retrieves_the_answer_and_a_comparison_the_comparison() {
    let r = AnswerRetrieval::fit(&retrieval_examples(), 3).unwrap();
    let plain = r.scores("what about the battery").unwrap();
    assert_eq!(argmax(&plain), 0, "{plain:?}");
    let versus = r
        .scores("is the battery better compared to the nikon")
        .unwrap();
    assert_eq!(argmax(&versus), 1, "{versus:?}");
    // One cluster holding both forms: the wording is the member that
    // answered the nearest question.
    let mut k = cluster("the battery lasts about 235 shots");
    for (i, (text, l)) in [
        (
            "i take pictures of markets how long does the battery last",
            0,
        ),
        ("how does the battery compare to the nikon", 1),
    ]
    .iter()
    .enumerate()
    {
        k.answers.push(AnswerWording {
            wording: Wording {
                text: if *l == 0 {
                    "it lasts about 235 shots".into()
                } else {
                    "235 shots here against 250 on the nikon".into()
                },
                source: source(i),
            },
            product: Some("canon".into()),
            asked: r.query(text),
            compares: *l == 1,
        });
    }
    let q = r.query("tell me how the battery compares with the nikon");
    let w = k.answer_like(Some("canon"), &q).unwrap();
    assert_eq!(w.text, "235 shots here against 250 on the nikon");
    let q = r.query("how long is the battery good for");
    let w = k.answer_like(Some("canon"), &q).unwrap();
    assert_eq!(w.text, "it lasts about 235 shots");
    // Nothing in common with any question asked: no retrieved wording.
    assert!(
        k.answer_like(Some("canon"), &r.query("lens lens"))
            .is_none()
    );
    // A comparison asked in the words of a plain question ("how long
    // is the battery good for, next to the other one"): the nearest
    // asker's answer is the statement, a form the customer's words make
    // likely picks the comparison, a form in doubt leaves the nearest
    // asker's, and a form no member has there changes nothing.
    let q = r.query("how long is the battery good for");
    let w = k.answer_of_form(Some("canon"), &q, Some(0.9)).unwrap();
    assert!(w.compares, "{}", w.wording.text);
    let w = k.answer_of_form(Some("canon"), &q, Some(0.5)).unwrap();
    assert_eq!(w.wording.text, "it lasts about 235 shots");
    let w = k.answer_of_form(Some("canon"), &q, Some(0.1)).unwrap();
    assert_eq!(w.wording.text, "it lasts about 235 shots");
    k.answers.retain(|a| !a.compares);
    let w = k.answer_of_form(Some("canon"), &q, Some(0.9)).unwrap();
    assert_eq!(w.wording.text, "it lasts about 235 shots");
}

fn argmax(s: &[f32]) -> usize {
    s.iter()
        .enumerate()
        .fold(
            (0, f32::NEG_INFINITY),
            |b, (i, &v)| if v > b.1 { (i, v) } else { b },
        )
        .0
}

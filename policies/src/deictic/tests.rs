//! Scene-level tests of the deictic model: the fig. 4.4 scene, degenerate
//! scenes, the scene file bridge, and properties over random scenes.

use std::collections::BTreeMap;
use std::f64::consts::PI;

use hri_shared::deictic::{Conversation, Pointing, parse_scene};
use proptest::prelude::*;

use super::geometry::{Point, Pose};
use super::model::{Behaviour, Identity, Referent, Scene, TrackedPerson, evaluate, select};
use super::{DeicticError, Params, scene, select_object_reference};

const FIG_4_4: &str = include_str!("../../../configs/deictic/fig-4-4.json");

fn person(id: &str, x: f64, y: f64) -> TrackedPerson {
    TrackedPerson {
        id: id.into(),
        position: Point::new(x, y),
    }
}

/// Fig. 4.4 as the configs file describes it: the referent 5.72 m ahead,
/// one more person inside the precise cone, two more inside the casual
/// cone, two more only in the gaze cone, and one behind the robot.
fn fig_4_4(identity: Identity, conversation: Conversation) -> Scene {
    let (s, _) = scene::from_file(&parse_scene(FIG_4_4).expect("valid file")).expect("valid");
    Scene {
        referent: Referent {
            identity,
            ..s.referent
        },
        conversation,
        ..s
    }
}

fn b(pointing: Pointing, descriptive: bool) -> Behaviour {
    Behaviour::new(pointing, descriptive)
}

#[test]
fn fig_4_4_distractions() {
    let e = evaluate(
        &fig_4_4(Identity::UnknownPerson, Conversation::Open),
        &Params::default(),
    )
    .expect("valid scene");
    let round2 = |v: f64| (v * 100.0).round() / 100.0;
    for (pointing, d_h, d_e) in [
        (Pointing::Gaze, 6, 26.33),
        (Pointing::Casual, 4, 17.43),
        (Pointing::Precise, 2, 4.08),
    ] {
        for descriptive in [false, true] {
            let t = e.terms(b(pointing, descriptive)).expect("all six");
            assert_eq!(t.d_h, d_h, "{pointing:?}");
            assert_eq!(round2(t.d_e), d_e, "{pointing:?}");
        }
    }
    assert!((e.distance - 5.72).abs() < 1e-12);
}

/// The referent distance of fig. 4.4 is pinned by the three D_e values:
/// only about 5.66-5.76 m gives 26.33 / 17.43 / 4.08 to 2 decimals.
#[test]
fn fig_4_4_referent_distance() {
    let p = Params::default();
    let d_e = |d: f64| {
        let t = super::geometry::referent_angle(p.w_ref, d);
        [p.theta_gaze, p.theta_casual, p.theta_precise]
            .map(|h| (super::geometry::environmental_distraction(p.tau, h, t) * 100.0).round())
    };
    let thesis = [2633.0, 1743.0, 408.0];
    for d in [5.66, 5.72, 5.76] {
        assert_eq!(d_e(d), thesis, "{d} m");
    }
    for d in [5.5, 5.62, 5.8, 6.0] {
        assert_ne!(d_e(d), thesis, "{d} m");
    }
}

#[test]
fn fig_4_4_open_unknown_reproduces_the_spec_example() {
    let s = select(
        &fig_4_4(Identity::UnknownPerson, Conversation::Open),
        &Params::default(),
    )
    .expect("valid scene");
    assert_eq!(s.choice, b(Pointing::Casual, true));
    assert_eq!(s.term.text, "the person with the blue badge");
    let gaze = s.evaluation.terms(b(Pointing::Gaze, false)).expect("six");
    assert!((gaze.d_t - 32.33).abs() < 0.005);
    assert_eq!(gaze.t_reaction, 0.3);
    assert!((gaze.understandability - 0.874).abs() < 0.0005);
    assert!((gaze.social_utility - -0.0084).abs() < 0.00005);
    // The spec rounds 0.8739 - 0.0084 to 0.866; unrounded it is 0.8655.
    assert!((gaze.utility - 0.8655).abs() < 0.0005);
}

#[test]
fn scenarios_on_fig_4_4() {
    let p = Params::default();
    let known = || Identity::KnownPerson {
        name: "Tanaka-san".into(),
    };
    let closed = select(&fig_4_4(known(), Conversation::Closed), &p).expect("valid");
    assert_eq!(closed.choice, b(Pointing::Gaze, false));
    assert_eq!(closed.term.text, "Tanaka-san");
    let closed_u =
        select(&fig_4_4(Identity::UnknownPerson, Conversation::Closed), &p).expect("valid");
    assert_eq!(closed_u.choice, b(Pointing::Gaze, true));
    let object = select(&fig_4_4(Identity::Object, Conversation::Closed), &p).expect("valid");
    assert_eq!(object.choice.pointing, Pointing::Precise);
    assert!(
        object
            .evaluation
            .behaviours
            .iter()
            .all(|t| t.social_utility == 0.0)
    );
    // The baseline maximises understandability: precise even at a person.
    let base = select_object_reference(&fig_4_4(known(), Conversation::Closed), &p).expect("ok");
    assert_eq!(base.choice, b(Pointing::Precise, false));
}

#[test]
fn ties_go_to_the_least_conspicuous_behaviour() {
    let flat = Params {
        w1: 0.0,
        beta_open: 0.0,
        c_desc: 0.0,
        ..Params::default()
    };
    let s = select(&fig_4_4(Identity::UnknownPerson, Conversation::Open), &flat).expect("ok");
    assert!(s.evaluation.behaviours.iter().all(|t| t.utility == 1.0));
    assert_eq!(s.choice, b(Pointing::Gaze, false));
}

#[test]
fn nothing_to_describe_means_no_descriptive_choice() {
    let mut scene = fig_4_4(Identity::UnknownPerson, Conversation::Open);
    scene.referent.attributes = BTreeMap::new();
    let s = select(&scene, &Params::default()).expect("ok");
    assert_eq!(s.evaluation.behaviours.len(), 6);
    assert!(!s.choice.descriptive);
    assert_eq!(s.term.text, "that person");
}

#[test]
fn degenerate_scenes_have_defined_answers_or_errors() {
    let p = Params::default();
    let base = fig_4_4(Identity::UnknownPerson, Conversation::Open);
    // Nobody else: only the referent is counted.
    let alone = Scene {
        people: vec![],
        ..base.clone()
    };
    let e = evaluate(&alone, &p).expect("defined");
    assert!(e.behaviours.iter().all(|t| t.d_h == 1));
    // Referent listed twice under its id is still one person.
    let mut twice = base.clone();
    twice.people.push(person("p7", 5.72, 0.0));
    assert_eq!(evaluate(&twice, &p), evaluate(&base, &p));
    // Referent behind the robot: the cone follows the referent.
    let turned = Scene {
        robot: Pose::new(0.0, 0.0, PI),
        ..base.clone()
    };
    let (front, back) = (
        evaluate(&base, &p).expect("ok"),
        evaluate(&turned, &p).expect("ok"),
    );
    assert_eq!(front.behaviours, back.behaviours);
    assert!((back.bearing.abs() - PI).abs() < 1e-12);
    // Referent 1 cm away fills the narrow cones: D_e clamps at 0.
    let mut close = base.clone();
    close.referent.position = Point::new(0.01, 0.0);
    let e = evaluate(&close, &p).expect("defined");
    assert!(
        e.behaviours
            .iter()
            .all(|t| t.d_e >= 0.0 && t.utility.is_finite())
    );
    // Referent on the robot: no direction.
    let mut on = base.clone();
    on.referent.position = Point::new(0.0, 0.0);
    assert!(matches!(
        evaluate(&on, &p),
        Err(DeicticError::ReferentAtRobot { .. })
    ));
    // NaN anywhere is named.
    let mut nan = base.clone();
    nan.people[2].position.x = f64::NAN;
    let err = evaluate(&nan, &p).unwrap_err();
    assert!(err.to_string().contains("people[2]"), "{err}");
    let mut nan_robot = base;
    nan_robot.robot.theta = f64::INFINITY;
    assert!(matches!(
        evaluate(&nan_robot, &p),
        Err(DeicticError::NonFinite { .. })
    ));
}

#[test]
fn scene_file_bridge() {
    let file = parse_scene(FIG_4_4).expect("valid");
    let out = scene::answer(&file, super::Objective::Utility).expect("valid");
    assert_eq!(out.choice.pointing, Pointing::Casual);
    assert_eq!(out.behaviours.len(), 6);
    let mut nameless = file.clone();
    nameless.referent.known = true;
    assert!(matches!(
        scene::from_file(&nameless),
        Err(DeicticError::KnownWithoutName { .. })
    ));
    let mut bad = file;
    bad.params.tau = Some(-1.0);
    assert!(matches!(
        scene::from_file(&bad),
        Err(DeicticError::BadParam { name: "tau", .. })
    ));
}

fn arb_point(r: f64) -> impl Strategy<Value = Point> {
    (-r..r, -r..r).prop_map(|(x, y)| Point::new(x, y))
}

prop_compose! {
    fn arb_scene(max_people: usize)(
        robot in arb_point(10.0),
        theta in -PI..PI,
        bearing in -PI..PI,
        range in 0.05f64..12.0,
        people in prop::collection::vec(arb_point(15.0), 0..max_people),
        known in any::<bool>(),
        described in any::<bool>(),
        closed in any::<bool>(),
    ) -> Scene {
        let attributes = if described {
            BTreeMap::from([("badge".to_string(), "red".to_string())])
        } else {
            BTreeMap::new()
        };
        Scene {
            robot: Pose::new(robot.x, robot.y, theta),
            listener: robot,
            referent: Referent {
                id: "ref".into(),
                position: Point::new(robot.x + range * bearing.cos(), robot.y + range * bearing.sin()),
                identity: if known {
                    Identity::KnownPerson { name: "Sato".into() }
                } else {
                    Identity::UnknownPerson
                },
                attributes,
            },
            people: people
                .into_iter()
                .enumerate()
                .map(|(i, p)| person(&format!("p{i}"), p.x, p.y))
                .collect(),
            conversation: if closed { Conversation::Closed } else { Conversation::Open },
        }
    }
}

proptest! {
    #[test]
    fn distractors_in_a_cone_never_raise_its_understandability(
        scene in arb_scene(30),
        which in 0usize..6,
        added in prop::collection::vec((-1.0f64..1.0, 0.0f64..15.0), 1..10),
    ) {
        let p = Params::default();
        let behaviour = Behaviour::ALL[which];
        let before = evaluate(&scene, &p).expect("finite scene");
        let apex = scene.robot.pos();
        let axis = (scene.referent.position.y - apex.y).atan2(scene.referent.position.x - apex.x);
        // Strictly inside (0.999 of the half-angle) so rounding cannot push
        // a point out of the cone.
        let half = p.half_angle(behaviour.pointing) * 0.999;
        let mut crowded = scene.clone();
        for (i, (f, r)) in added.iter().enumerate() {
            let a = axis + f * half;
            crowded.people.push(person(&format!("d{i}"), apex.x + r * a.cos(), apex.y + r * a.sin()));
        }
        let after = evaluate(&crowded, &p).expect("finite scene");
        let (u0, u1) = (
            before.terms(behaviour).expect("six"),
            after.terms(behaviour).expect("six"),
        );
        prop_assert!(u1.d_h >= u0.d_h + added.len() as u32);
        prop_assert!(u1.understandability <= u0.understandability);
    }

    /// Up to 120 people, all anywhere, more than ten times the mall's crowd.
    #[test]
    fn closed_conversations_never_point_precisely_at_people(
        mut scene in arb_scene(120),
    ) {
        scene.conversation = Conversation::Closed;
        let s = select(&scene, &Params::default()).expect("finite scene");
        prop_assert_ne!(s.choice.pointing, Pointing::Precise);
    }

    #[test]
    fn every_term_is_finite(scene in arb_scene(60)) {
        let e = evaluate(&scene, &Params::default()).expect("finite scene");
        for t in &e.behaviours {
            prop_assert!(t.d_t >= 1.0 && t.utility.is_finite() && t.social_utility <= 0.0);
        }
    }
}

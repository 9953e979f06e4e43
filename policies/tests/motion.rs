//! End-to-end checks of the motion abstraction on seeded synthetic walks.

use std::collections::BTreeMap;

use hri_policies::motion::synth::{
    SynthConfig, SynthWalk, random_walk, shop_layout, stand_point, walk_route,
};
use hri_policies::motion::{
    AbstractTrack, Calibration, Formation, FormationParams, FormationScore, MotionConfig,
    MoveTruth, Person, Role, SegmentKind, SpatialState, TargetEstimator, TargetParams, TrackSample,
    formation, segment, target_formation_by_lookahead, target_hit_rate,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const CUSTOMER: [&str; 6] = [
    "door",
    "middle",
    "service_counter",
    "sony",
    "nikon",
    "canon",
];
const CLERK: [&str; 5] = ["middle", "service_counter", "sony", "nikon", "canon"];

fn walks(ids: &[&str], n: usize, rng: &mut ChaCha8Rng) -> Vec<SynthWalk> {
    let lm = shop_layout();
    (0..n)
        .map(|i| random_walk(&lm, ids, 6, 1000.0 * i as f64, &SynthConfig::default(), rng))
        .collect()
}

fn config() -> MotionConfig {
    MotionConfig {
        trajectory_k: 40,
        ..MotionConfig::default()
    }
}

fn fit(seed: u64, n: usize) -> (Calibration, Vec<SynthWalk>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cust = walks(&CUSTOMER, n, &mut rng);
    let clerk = walks(&CLERK, n, &mut rng);
    let mut tracks = BTreeMap::new();
    tracks.insert(
        Role::Customer,
        cust.iter().map(|w| w.samples.clone()).collect(),
    );
    tracks.insert(
        Role::Shopkeeper,
        clerk.iter().map(|w| w.samples.clone()).collect(),
    );
    let cal = Calibration::fit(&tracks, &shop_layout(), &config(), &mut rng).expect("fit");
    (cal, cust)
}

#[test]
fn segmentation_recovers_the_true_moves() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let ws = walks(&CUSTOMER, 10, &mut rng);
    let (mut true_moves, mut found) = (0, 0);
    for w in &ws {
        let segs = segment(&w.samples, &MotionConfig::default().segment);
        let moving: Vec<_> = segs
            .iter()
            .filter(|s| s.kind == SegmentKind::Moving)
            .collect();
        true_moves += w.moves.len();
        found += moving.len();
        for m in &w.moves {
            // Each true move overlaps exactly one detected moving segment.
            let n = moving
                .iter()
                .filter(|s| s.t0 < m.t_end && s.t1 > m.t_start)
                .count();
            assert_eq!(n, 1, "move {m:?} matched {n} segments");
        }
    }
    assert_eq!(found, true_moves);
}

#[test]
fn calibration_names_stops_by_landmark_and_roundtrips() {
    let (cal, _) = fit(1, 30);
    let lm = shop_layout();
    for (role, ids) in [
        (Role::Customer, &CUSTOMER[..]),
        (Role::Shopkeeper, &CLERK[..]),
    ] {
        let rc = cal.role(role).unwrap();
        let names: Vec<&str> = rc.stops.iter().map(|s| s.landmark.as_str()).collect();
        let mut want: Vec<&str> = ids.to_vec();
        want.sort();
        assert_eq!(names, want, "{role:?}");
        for s in &rc.stops {
            let l = lm.iter().find(|l| l.id == s.landmark).unwrap();
            assert!(s.pos.dist(stand_point(&lm, l)) < 0.25, "{s:?}");
        }
        assert!(rc.trajectories.len() > 20 && rc.trajectories.len() <= 40);
        assert!(
            rc.trajectories
                .iter()
                .all(|t| t.from != t.to && t.count > 0)
        );
    }
    // Every moving segment counted once.
    let total: usize = cal
        .role(Role::Customer)
        .unwrap()
        .trajectories
        .iter()
        .map(|t| t.count)
        .sum();
    assert!((170..=190).contains(&total), "{total}"); // 30 walks x 6 moves
    let again = fit(1, 30).0;
    assert_eq!(cal, again, "same seed, same calibration");
    let json = serde_json::to_string(&cal).unwrap();
    assert_eq!(serde_json::from_str::<Calibration>(&json).unwrap(), cal);
    let bin = postcard::to_allocvec(&cal).unwrap();
    assert_eq!(postcard::from_bytes::<Calibration>(&bin).unwrap(), cal);
}

#[test]
fn a_seeded_sample_still_counts_every_segment() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let ws = walks(&CUSTOMER, 20, &mut rng);
    let mut tracks = BTreeMap::new();
    tracks.insert(
        Role::Customer,
        ws.iter().map(|w| w.samples.clone()).collect(),
    );
    let cfg = MotionConfig {
        trajectory_k: 15,
        max_fit_segments: 40,
        ..MotionConfig::default()
    };
    let cal = Calibration::fit(&tracks, &shop_layout(), &cfg, &mut rng).unwrap();
    let total: usize = cal
        .role(Role::Customer)
        .unwrap()
        .trajectories
        .iter()
        .map(|t| t.count)
        .sum();
    assert_eq!(total, 120);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut tracks = BTreeMap::new();
    tracks.insert(
        Role::Customer,
        vec![vec![TrackSample::new(f64::NAN, 0.0, 0.0)]],
    );
    let cfg = MotionConfig::default();
    assert!(Calibration::fit(&tracks, &[], &cfg, &mut rng).is_err());
    assert!(Calibration::fit(&tracks, &shop_layout(), &cfg, &mut rng).is_err());
    let bad = MotionConfig {
        trajectory_k: 0,
        ..cfg
    };
    assert!(Calibration::fit(&BTreeMap::new(), &shop_layout(), &bad, &mut rng).is_err());
}

/// Runs the online estimator over fresh walks; returns the 3 s hit rate.
fn online_hit_rate(cal: &Calibration, seed: u64, n: usize) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut truth, mut estimates) = (Vec::new(), Vec::new());
    for w in walks(&CUSTOMER, n, &mut rng) {
        let mut est = TargetEstimator::new(cal, Role::Customer, TargetParams::default()).unwrap();
        for s in &w.samples {
            estimates.extend(est.push(*s));
        }
        let last = w.moves.last().unwrap();
        assert_eq!(
            est.state(),
            Some(SpatialState::Stopped {
                at: last.to.clone()
            })
        );
        truth.extend(w.moves.iter().map(|m| MoveTruth {
            t_start: m.t_start,
            t_end: m.t_end,
            to: m.to.clone(),
        }));
    }
    target_hit_rate(&truth, &estimates, 3.0).unwrap()
}

#[test]
fn online_target_is_mostly_right_within_three_seconds() {
    let (cal, _) = fit(2, 40);
    let rate = online_hit_rate(&cal, 123, 15);
    eprintln!(
        "customer move target right within 3 s: {:.1} %",
        rate * 100.0
    );
    assert!(rate > 0.7, "{rate}");
    // The estimate is of the walk, not the prior: with no walk seen it says nothing.
    let est = TargetEstimator::new(&cal, Role::Customer, TargetParams::default()).unwrap();
    assert_eq!(est.state(), None);
    assert!(est.current().is_none());
}

/// A route: landmark id and dwell seconds.
type Script = Vec<(&'static str, f64)>;

/// A clerk/customer pair following two scripts from the same start time.
fn pair(
    cal: &Calibration,
    clerk: &[(&str, f64)],
    customer: &[(&str, f64)],
    seed: u64,
) -> (AbstractTrack, AbstractTrack) {
    let lm = shop_layout();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cfg = SynthConfig::default();
    let k = walk_route(&lm, clerk, 0.0, &cfg, &mut rng);
    let c = walk_route(&lm, customer, 0.0, &cfg, &mut rng);
    let ab =
        |w: &SynthWalk, r| AbstractTrack::offline(&w.samples, &cal.segment, cal.role(r).unwrap());
    (ab(&k, Role::Shopkeeper), ab(&c, Role::Customer))
}

#[test]
fn target_formations_by_lookahead() {
    let (cal, _) = fit(3, 30);
    let lm = shop_layout();
    let p = FormationParams::default();
    // (clerk script, customer script, truth for an action 1 s into the clerk's walk)
    let cases: Vec<(Script, Script, Formation)> = vec![
        // The clerk leads the customer to canon; the customer sets off 2 s later.
        (
            vec![("middle", 4.0), ("canon", 12.0)],
            vec![("middle", 6.0), ("canon", 10.0)],
            Formation::present("canon"),
        ),
        // The clerk joins the customer at nikon.
        (
            vec![("service_counter", 4.0), ("nikon", 14.0)],
            vec![("nikon", 30.0)],
            Formation::present("nikon"),
        ),
        // The clerk goes back to the counter, the customer browses sony.
        (
            vec![("sony", 4.0), ("service_counter", 14.0)],
            vec![("sony", 30.0)],
            Formation::waiting(),
        ),
        // The clerk walks up to the customer in the middle of the shop.
        (
            vec![("service_counter", 4.0), ("middle", 14.0)],
            vec![("middle", 30.0)],
            Formation::face_to_face(),
        ),
        // The clerk walks to another camera than the customer's.
        (
            vec![("sony", 4.0), ("canon", 14.0)],
            vec![("sony", 30.0)],
            Formation::none(),
        ),
    ];
    let mut score = FormationScore::default();
    for (i, (k, c, want)) in cases.iter().enumerate() {
        let (kt, ct) = pair(&cal, k, c, i as u64);
        let t = k[0].1 + 1.5;
        assert!(
            matches!(kt.state_at(t), Some(SpatialState::Moving { .. })),
            "case {i}: clerk not moving at {t}"
        );
        let got = target_formation_by_lookahead(t, &ct, &kt, &lm, &p);
        assert_eq!(&got, want, "case {i}");
        score.add(&got, want);
        // A stopped clerk's target is the current formation.
        let before = target_formation_by_lookahead(1.0, &ct, &kt, &lm, &p);
        let now = formation(
            Person {
                state: ct.state_at(1.0).unwrap(),
                pos: ct.position_at(1.0).unwrap(),
            },
            Person {
                state: kt.state_at(1.0).unwrap(),
                pos: kt.position_at(1.0).unwrap(),
            },
            &lm,
            &p,
        );
        assert_eq!(before, now, "case {i}");
    }
    assert_eq!(score.accuracy(), Some(1.0));
}

#[test]
fn formations_over_time_match_the_scripted_truth() {
    let (cal, _) = fit(5, 30);
    let lm = shop_layout();
    let p = FormationParams::default();
    // Both start at sony; the clerk goes to the counter, then both meet at nikon.
    let (kt, ct) = pair(
        &cal,
        &[("sony", 10.0), ("service_counter", 15.0), ("nikon", 20.0)],
        &[("sony", 30.0), ("nikon", 30.0)],
        7,
    );
    let mut score = FormationScore::default();
    let stops = |tr: &AbstractTrack| {
        tr.spans
            .iter()
            .filter_map(|s| s.state.at().map(|a| (s.t0, s.t1, a.to_string())))
            .collect::<Vec<_>>()
    };
    let (ks, cs) = (stops(&kt), stops(&ct));
    assert_eq!(
        ks.iter().map(|s| s.2.as_str()).collect::<Vec<_>>(),
        ["sony", "service_counter", "nikon"]
    );
    // Sample once a second, skipping 1.5 s around transitions (truth is ambiguous there).
    for t in (0..80).map(|i| i as f64) {
        let inside = |v: &[(f64, f64, String)]| {
            v.iter()
                .find(|s| t >= s.0 + 1.5 && t <= s.1 - 1.5)
                .map(|s| s.2.clone())
        };
        let (Some(k), Some(c)) = (inside(&ks), inside(&cs)) else {
            continue;
        };
        let truth = match (k.as_str(), c.as_str()) {
            (a, b) if a == b => Formation::present(a),
            ("service_counter", _) => Formation::waiting(),
            _ => Formation::none(),
        };
        let got = formation(
            Person {
                state: ct.state_at(t).unwrap(),
                pos: ct.position_at(t).unwrap(),
            },
            Person {
                state: kt.state_at(t).unwrap(),
                pos: kt.position_at(t).unwrap(),
            },
            &lm,
            &p,
        );
        score.add(&got, &truth);
    }
    eprintln!(
        "formation agreement: {:?} of {}",
        score.accuracy(),
        score.total
    );
    assert!(score.total > 30);
    assert_eq!(score.accuracy(), Some(1.0));
}

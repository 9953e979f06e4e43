//! Simulated crowds like the mall data collection (thesis 4.3.2 and 4.5:
//! a 15 m x 15 m hall, 10.46 people on average) and the share of each
//! behaviour the model chooses on them, per scenario and per density.

use std::collections::BTreeMap;
use std::f64::consts::PI;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::DeicticError;
use super::geometry::{Point, Pose};
use super::model::{self, Behaviour, Identity, Objective, Referent, Scene, TrackedPerson};
use super::params::Params;
use super::scenario::{Ratios, Scenario};

/// The hall the crowd stands in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hall {
    /// Side of the square hall (m).
    pub side: f64,
    /// Mean number of people present, the referent included.
    pub mean_people: f64,
}

impl Default for Hall {
    /// The data-collection hall of the thesis.
    fn default() -> Self {
        Self {
            side: 15.0,
            mean_people: 10.46,
        }
    }
}

const BADGES: [&str; 5] = ["blue", "red", "green", "yellow", "white"];
/// Nobody stands closer than this to the robot or the listener (m).
const PERSONAL_SPACE: f64 = 0.5;
/// Referents are at least this far from the robot (m).
const MIN_REFERENT_RANGE: f64 = 1.0;

fn point_in<R: Rng>(rng: &mut R, lo: f64, hi: f64) -> Point {
    Point::new(rng.random_range(lo..hi), rng.random_range(lo..hi))
}

/// A uniform point of the hall at least `gap` from each of `avoid`; after
/// a bounded number of tries the last draw is kept (a dense hall can have
/// no free spot, and the generator must not loop forever).
fn free_point<R: Rng>(rng: &mut R, side: f64, avoid: &[Point], gap: f64) -> Point {
    let mut p = point_in(rng, 0.0, side);
    for _ in 0..64 {
        if avoid.iter().all(|a| a.dist(p) >= gap) {
            break;
        }
        p = point_in(rng, 0.0, side);
    }
    p
}

/// Binomial head count with the hall's mean, at least `min`.
fn head_count<R: Rng>(rng: &mut R, mean: f64, min: usize) -> usize {
    let mean = mean.max(0.0);
    let trials = (2.0 * mean).ceil().max(1.0) as usize;
    let p = (mean / trials as f64).clamp(0.0, 1.0);
    let n = (0..trials).filter(|_| rng.random_bool(p)).count();
    n.max(min)
}

/// One scene of a scenario: the robot somewhere in the hall facing a
/// listener 1 m away, the crowd uniform over the hall, the referent one of
/// the crowd (or a product on the floor for [`Scenario::Object`]).
pub fn generate_scene<R: Rng>(rng: &mut R, scenario: Scenario, hall: &Hall) -> Scene {
    let side = hall.side.max(2.0);
    let robot_at = point_in(rng, 1.0, side - 1.0);
    let theta = rng.random_range(-PI..PI);
    let robot = Pose::new(robot_at.x, robot_at.y, theta);
    let listener = Point::new(robot.x + theta.cos(), robot.y + theta.sin());
    let is_person = scenario != Scenario::Object;
    let count = head_count(rng, hall.mean_people, usize::from(is_person));
    let avoid = [robot_at, listener];
    let mut people: Vec<TrackedPerson> = (0..count)
        .map(|i| TrackedPerson {
            id: format!("p{i}"),
            position: free_point(rng, side, &avoid, PERSONAL_SPACE),
        })
        .collect();
    let badge = BADGES[rng.random_range(0..BADGES.len())];
    let referent = if is_person {
        let position = free_point(rng, side, &[robot_at], MIN_REFERENT_RANGE);
        people[0].position = position;
        Referent {
            id: people[0].id.clone(),
            position,
            identity: scenario.identity("Tanaka-san"),
            attributes: BTreeMap::from([("badge".to_string(), badge.to_string())]),
        }
    } else {
        Referent {
            id: "camera".into(),
            position: free_point(rng, side, &[robot_at], MIN_REFERENT_RANGE),
            identity: Identity::Object,
            attributes: BTreeMap::from([
                ("label".to_string(), "camera".to_string()),
                ("colour".to_string(), badge.to_string()),
            ]),
        }
    };
    Scene {
        robot,
        listener,
        referent,
        people,
        conversation: scenario.conversation(),
    }
}

/// What one objective chose on a batch of scenes of one scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Shares {
    /// The scenario of every scene of the batch.
    pub scenario: Scenario,
    /// Scenes generated and chosen on.
    pub scenes: usize,
    /// Share of each of [`Behaviour::ALL`].
    pub behaviours: [f64; 6],
    /// The same folded into the columns of tables 4.1/4.2.
    pub ratios: Ratios,
    /// Mean length of the scenes' `people` lists (a person referent included).
    pub mean_people: f64,
    /// Mean D_T of the gaze cone, the x axis of fig. 4.10.
    pub mean_d_t_gaze: f64,
}

fn index_of(b: Behaviour) -> usize {
    Behaviour::ALL.iter().position(|&x| x == b).unwrap_or(0)
}

/// Chooses on `scenes` generated scenes and counts the choices.
pub fn shares<R: Rng>(
    rng: &mut R,
    scenario: Scenario,
    hall: &Hall,
    scenes: usize,
    params: &Params,
    objective: Objective,
) -> Result<Shares, DeicticError> {
    let mut counts = [0usize; 6];
    let (mut people, mut d_t) = (0.0, 0.0);
    for _ in 0..scenes {
        let scene = generate_scene(rng, scenario, hall);
        let evaluation = model::evaluate(&scene, params)?;
        counts[index_of(evaluation.best(objective))] += 1;
        people += scene.people.len() as f64;
        d_t += evaluation.behaviours[0].d_t;
    }
    let n = scenes.max(1) as f64;
    let behaviours = counts.map(|c| c as f64 / n);
    let pointing = [0, 1, 2].map(|p| behaviours[2 * p] + behaviours[2 * p + 1]);
    let descriptive: f64 = (0..3).map(|p| behaviours[2 * p + 1]).sum();
    let known = matches!(scenario, Scenario::OpenKnown | Scenario::ClosedKnown);
    let term = if known {
        [descriptive, 1.0 - descriptive, 0.0]
    } else {
        [descriptive, 0.0, 1.0 - descriptive]
    };
    Ok(Shares {
        scenario,
        scenes,
        behaviours,
        ratios: Ratios { pointing, term },
        mean_people: people / n,
        mean_d_t_gaze: d_t / n,
    })
}

/// The densities of the sweep (mean people in the hall).
pub const DENSITIES: [f64; 7] = [2.0, 5.0, 10.46, 20.0, 40.0, 80.0, 160.0];

/// The crowd report: the data-collection hall per scenario for both
/// models, and the person-reference model over a sweep of densities.
#[derive(Debug, Clone, PartialEq)]
pub struct CrowdReport {
    /// The seed every batch's stream derives from.
    pub seed: u64,
    /// Scenes per batch.
    pub scenes: usize,
    /// The data-collection hall that `model` and `baseline` are drawn in.
    pub hall: Hall,
    /// Person-reference model, per scenario in [`Scenario::ALL`] order.
    pub model: Vec<Shares>,
    /// Object-reference baseline (understandability only), same order.
    pub baseline: Vec<Shares>,
    /// (mean people, shares per scenario in [`Scenario::ALL`] order).
    pub sweep: Vec<(f64, Vec<Shares>)>,
}

impl CrowdReport {
    /// Shares of a scenario at a density of the sweep.
    pub fn at(&self, density: f64, scenario: Scenario) -> Option<&Shares> {
        self.sweep
            .iter()
            .find(|(d, _)| *d == density)
            .and_then(|(_, s)| s.iter().find(|s| s.scenario == scenario))
    }
}

/// Builds the report; each batch draws from its own ChaCha8 stream of
/// `seed`, so the figures do not depend on the order batches are run in.
pub fn crowd_report(
    seed: u64,
    scenes: usize,
    params: &Params,
) -> Result<CrowdReport, DeicticError> {
    let hall = Hall::default();
    let mut stream = 0u64;
    let mut batch = |scenario, hall: &Hall, objective| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        stream += 1;
        shares(&mut rng, scenario, hall, scenes, params, objective)
    };
    let mut model = Vec::new();
    let mut baseline = Vec::new();
    for s in Scenario::ALL {
        model.push(batch(s, &hall, Objective::Utility)?);
        baseline.push(batch(s, &hall, Objective::Understandability)?);
    }
    let mut sweep = Vec::new();
    for density in DENSITIES {
        let dense = Hall {
            mean_people: density,
            ..hall
        };
        let row = Scenario::ALL
            .into_iter()
            .map(|s| batch(s, &dense, Objective::Utility))
            .collect::<Result<Vec<_>, _>>()?;
        sweep.push((density, row));
    }
    Ok(CrowdReport {
        seed,
        scenes,
        hall,
        model,
        baseline,
        sweep,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generator_is_seeded_and_stays_in_the_hall() {
        let hall = Hall::default();
        let draw = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..200)
                .map(|_| generate_scene(&mut rng, Scenario::OpenUnknown, &hall))
                .collect::<Vec<_>>()
        };
        let scenes = draw(9);
        assert_eq!(scenes, draw(9));
        assert_ne!(scenes, draw(10));
        let mean = scenes.iter().map(|s| s.people.len()).sum::<usize>() as f64 / 200.0;
        assert!((mean - hall.mean_people).abs() < 1.0, "mean {mean}");
        for s in &scenes {
            let inside =
                |p: Point| (0.0..=hall.side).contains(&p.x) && (0.0..=hall.side).contains(&p.y);
            assert!(s.people.iter().all(|p| inside(p.position)));
            assert!(s.robot.pos().dist(s.referent.position) >= MIN_REFERENT_RANGE);
            assert_eq!(s.people[0].id, s.referent.id);
        }
    }

    #[test]
    fn empty_halls_still_hold_the_referent() {
        let hall = Hall {
            side: 15.0,
            mean_people: 0.0,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let person = generate_scene(&mut rng, Scenario::ClosedKnown, &hall);
        assert_eq!(person.people.len(), 1);
        let object = generate_scene(&mut rng, Scenario::Object, &hall);
        assert!(object.people.is_empty());
        assert!(model::evaluate(&object, &Params::default()).is_ok());
    }
}

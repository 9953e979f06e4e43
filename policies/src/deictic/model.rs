//! The behaviour utility of thesis 4.4 for the six deictic behaviours, and
//! the two selections: the person-reference model (understandability +
//! social utility) and the object-reference baseline (understandability).

use std::collections::BTreeMap;

use hri_shared::deictic::{Conversation, Pointing};

use super::DeicticError;
use super::geometry::{self, MIN_REFERENT_DISTANCE, Point, Pose};
use super::params::Params;
use super::speech::{self, ReferenceTerm};

/// Who or what is referred to, as far as the model cares.
#[derive(Debug, Clone, PartialEq)]
pub enum Identity {
    /// The listener knows the referent: the name is used.
    KnownPerson {
        /// The name the robot says.
        name: String,
    },
    /// A person the listener does not know: described, or "that person".
    UnknownPerson,
    /// A product or landmark: no social cost.
    Object,
}

/// The referent with its describable attributes (`"badge": "blue"`,
/// `"near": "coffee_shop"`, for objects also `"label": "Nikon"`).
#[derive(Debug, Clone, PartialEq)]
pub struct Referent {
    /// Tracker id (person) or landmark id (object).
    pub id: String,
    /// Metres, map frame.
    pub position: Point,
    /// Known person, unknown person or object.
    pub identity: Identity,
    /// Attribute name to value, for the descriptive term.
    pub attributes: BTreeMap<String, String>,
}

/// Someone the tracker sees.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackedPerson {
    /// Tracker id.
    pub id: String,
    /// Metres, map frame.
    pub position: Point,
}

/// One reference about to be made.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The robot's pose, map frame; the cones' apex.
    pub robot: Pose,
    /// The person the robot talks to, map frame.
    pub listener: Point,
    /// Who or what is referred to.
    pub referent: Referent,
    /// Everyone the tracker sees; an entry with the referent's id is the
    /// referent itself and is not counted twice.
    pub people: Vec<TrackedPerson>,
    /// Openness of the conversation, which sets the social cost.
    pub conversation: Conversation,
}

/// One of the six behaviours.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Behaviour {
    /// Gaze only, casual or precise pointing.
    pub pointing: Pointing,
    /// With a descriptive reference term.
    pub descriptive: bool,
}

impl Behaviour {
    /// All six, least conspicuous first: the tie-break order of the spec
    /// (gaze < casual < precise, then no term < term).
    pub const ALL: [Behaviour; 6] = [
        Behaviour::new(Pointing::Gaze, false),
        Behaviour::new(Pointing::Gaze, true),
        Behaviour::new(Pointing::Casual, false),
        Behaviour::new(Pointing::Casual, true),
        Behaviour::new(Pointing::Precise, false),
        Behaviour::new(Pointing::Precise, true),
    ];

    /// The behaviour `pointing` with or without a descriptive term.
    pub const fn new(pointing: Pointing, descriptive: bool) -> Self {
        Self {
            pointing,
            descriptive,
        }
    }
}

/// The model's terms for given distractions, shared by scene evaluation
/// and the utility curves (where D_h may be an expected, fractional count).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UtilityTerms {
    /// D_T = D_h + D_e, total distraction.
    pub d_t: f64,
    /// w1 t_reaction D_T.
    pub search_effort: f64,
    /// 1 - (search effort + listening effort).
    pub understandability: f64,
    /// R_awareness = 1 / D_T: the risk that the referent notices.
    pub awareness_risk: f64,
    /// -(R_awareness C_social).
    pub social_utility: f64,
    /// Understandability + social utility.
    pub utility: f64,
}

/// Eqs. 4.4.1-4.4.3, 4.4.7, 4.4.8. `d_h + d_e` must be > 0 (scene
/// evaluation guarantees D_h >= 1 because the referent is counted).
pub fn utility_terms(
    d_h: f64,
    d_e: f64,
    t_reaction: f64,
    listening_effort: f64,
    social_cost: f64,
    w1: f64,
) -> UtilityTerms {
    let d_t = d_h + d_e;
    let search_effort = w1 * t_reaction * d_t;
    let understandability = 1.0 - (search_effort + listening_effort);
    let awareness_risk = 1.0 / d_t;
    let social_utility = -(awareness_risk * social_cost);
    UtilityTerms {
        d_t,
        search_effort,
        understandability,
        awareness_risk,
        social_utility,
        utility: understandability + social_utility,
    }
}

/// t_reaction, eq. 4.4.5 as read by the spec: known -> t_k whatever the
/// term; otherwise (objects too) t_ud with a term, t_u without.
pub fn reaction_time(identity: &Identity, descriptive: bool, params: &Params) -> f64 {
    match (identity, descriptive) {
        (Identity::KnownPerson { .. }, _) => params.t_k,
        (_, true) => params.t_ud,
        (_, false) => params.t_u,
    }
}

/// C_social, eq. 4.4.9; objects carry none.
pub fn social_cost(identity: &Identity, conversation: Conversation, params: &Params) -> f64 {
    match (identity, conversation) {
        (Identity::Object, _) => 0.0,
        (_, Conversation::Open) => params.beta_open,
        (_, Conversation::Closed) => params.beta_closed,
    }
}

/// Every term of the model for one behaviour in one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct BehaviourTerms {
    /// The behaviour these terms are of.
    pub behaviour: Behaviour,
    /// False for a descriptive behaviour when the referent has nothing to
    /// describe it by; such a behaviour is reported but never chosen.
    pub available: bool,
    /// D_h: people inside the cone, the referent included (>= 1).
    pub d_h: u32,
    /// D_e = tau (2 theta - theta_referent), floored at 0.
    pub d_e: f64,
    /// Reaction time per distraction, seconds.
    pub t_reaction: f64,
    /// `c_desc` with a descriptive term, `c_nodesc` without.
    pub listening_effort: f64,
    /// C_social: `beta_open` or `beta_closed` for people, 0 for objects.
    pub social_cost: f64,
    /// D_T = D_h + D_e.
    pub d_t: f64,
    /// w1 t_reaction D_T.
    pub search_effort: f64,
    /// 1 - (search effort + listening effort).
    pub understandability: f64,
    /// 1 / D_T.
    pub awareness_risk: f64,
    /// -(awareness risk x social cost).
    pub social_utility: f64,
    /// Understandability + social utility.
    pub utility: f64,
}

/// The six behaviours evaluated in a scene, in [`Behaviour::ALL`] order.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Robot -> referent distance (m).
    pub distance: f64,
    /// Angle the referent subtends, 2 atan(w_ref / (2 distance)), radians.
    pub theta_referent: f64,
    /// Referent direction relative to the robot's heading (rad, > 0 left):
    /// how far the robot turns; by the spec the cone follows the referent,
    /// so a referent behind the robot is evaluated like one in front.
    pub bearing: f64,
    /// One entry per behaviour, in [`Behaviour::ALL`] order.
    pub behaviours: Vec<BehaviourTerms>,
}

/// What a selection maximises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Objective {
    /// Person-reference model: understandability + social utility.
    Utility,
    /// Object-reference baseline (thesis 4.6.1): understandability only.
    Understandability,
}

impl Evaluation {
    /// The available behaviour maximising the objective; on equal values
    /// the earlier (less conspicuous) one wins.
    pub fn best(&self, objective: Objective) -> Behaviour {
        let value = |t: &BehaviourTerms| match objective {
            Objective::Utility => t.utility,
            Objective::Understandability => t.understandability,
        };
        let mut best: Option<&BehaviourTerms> = None;
        for t in self.behaviours.iter().filter(|t| t.available) {
            if best.is_none_or(|b| value(t) > value(b)) {
                best = Some(t);
            }
        }
        // The non-descriptive behaviours are always available.
        best.map_or(Behaviour::ALL[0], |t| t.behaviour)
    }

    /// The terms of one behaviour.
    pub fn terms(&self, behaviour: Behaviour) -> Option<&BehaviourTerms> {
        self.behaviours.iter().find(|t| t.behaviour == behaviour)
    }
}

/// A chosen behaviour, why, and the reference term to say with it.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// The behaviour chosen.
    pub choice: Behaviour,
    /// What to say with it (descriptive or not, as chosen).
    pub term: ReferenceTerm,
    /// All six evaluations, so a reader sees why it won.
    pub evaluation: Evaluation,
}

fn check_inputs(scene: &Scene) -> Result<(), DeicticError> {
    let non_finite = |what: String| Err(DeicticError::NonFinite { what });
    if !scene.robot.is_finite() {
        return non_finite("robot pose".into());
    }
    if !scene.listener.is_finite() {
        return non_finite("listener".into());
    }
    if !scene.referent.position.is_finite() {
        return non_finite(format!("referent {}", scene.referent.id));
    }
    if let Some((i, p)) = scene
        .people
        .iter()
        .enumerate()
        .find(|(_, p)| !p.position.is_finite())
    {
        return non_finite(format!("people[{i}] ({})", p.id));
    }
    Ok(())
}

/// Evaluates all six behaviours. Errors on non-finite inputs or parameters
/// and on a referent at the robot (no direction to point).
pub fn evaluate(scene: &Scene, params: &Params) -> Result<Evaluation, DeicticError> {
    params.validate()?;
    check_inputs(scene)?;
    let apex = scene.robot.pos();
    let target = scene.referent.position;
    let distance = apex.dist(target);
    if distance < MIN_REFERENT_DISTANCE {
        return Err(DeicticError::ReferentAtRobot { distance });
    }
    let theta_referent = geometry::referent_angle(params.w_ref, distance);
    let others: Vec<Point> = scene
        .people
        .iter()
        .filter(|p| p.id != scene.referent.id)
        .map(|p| p.position)
        .collect();
    let identity = &scene.referent.identity;
    let cost = social_cost(identity, scene.conversation, params);
    let describable = speech::descriptive_attribute(&scene.referent).is_some();
    let behaviours = Behaviour::ALL
        .iter()
        .map(|&behaviour| {
            let half = params.half_angle(behaviour.pointing);
            let inside = others
                .iter()
                .filter(|&&p| geometry::in_cone(apex, target, half, p))
                .count();
            // The referent itself is always on the axis.
            let d_h = u32::try_from(inside).unwrap_or(u32::MAX).saturating_add(1);
            let d_e = geometry::environmental_distraction(params.tau, half, theta_referent);
            let t_reaction = reaction_time(identity, behaviour.descriptive, params);
            let listening_effort = if behaviour.descriptive {
                params.c_desc
            } else {
                params.c_nodesc
            };
            let u = utility_terms(
                f64::from(d_h),
                d_e,
                t_reaction,
                listening_effort,
                cost,
                params.w1,
            );
            BehaviourTerms {
                behaviour,
                available: !behaviour.descriptive || describable,
                d_h,
                d_e,
                t_reaction,
                listening_effort,
                social_cost: cost,
                d_t: u.d_t,
                search_effort: u.search_effort,
                understandability: u.understandability,
                awareness_risk: u.awareness_risk,
                social_utility: u.social_utility,
                utility: u.utility,
            }
        })
        .collect();
    Ok(Evaluation {
        distance,
        theta_referent,
        bearing: geometry::bearing(scene.robot, target),
        behaviours,
    })
}

/// Evaluates and picks the behaviour maximising `objective`, with its term.
pub fn select_by(
    scene: &Scene,
    params: &Params,
    objective: Objective,
) -> Result<Selection, DeicticError> {
    let evaluation = evaluate(scene, params)?;
    let choice = evaluation.best(objective);
    Ok(Selection {
        choice,
        term: speech::reference_term(&scene.referent, choice.descriptive),
        evaluation,
    })
}

/// The person-reference model of the thesis: argmax of behaviour utility.
pub fn select(scene: &Scene, params: &Params) -> Result<Selection, DeicticError> {
    select_by(scene, params, Objective::Utility)
}

/// The object-reference baseline of thesis 4.6.1: understandability only.
pub fn select_object_reference(scene: &Scene, params: &Params) -> Result<Selection, DeicticError> {
    select_by(scene, params, Objective::Understandability)
}

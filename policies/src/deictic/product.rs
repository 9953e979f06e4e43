//! How the robot points to a product it introduces away from where it
//! stands ("over there we have the Nikon"): the entry point for the edge.

use std::collections::BTreeMap;

use hri_shared::deictic::Conversation;

use super::DeicticError;
use super::geometry::{Point, Pose};
use super::model::{self, Behaviour, Evaluation, Identity, Referent, Scene, TrackedPerson};
use super::params::Params;
use super::speech;

/// The choice for a product reference and the sentence to say with it.
#[derive(Debug, Clone, PartialEq)]
pub struct ProductReference {
    /// The behaviour chosen (person-reference model; objects carry no social cost).
    pub behaviour: Behaviour,
    /// "the Nikon" or, with a descriptive term, "the black Nikon" /
    /// "the Nikon by the window".
    pub term: String,
    /// "Over there we have the Nikon by the window."
    pub sentence: String,
    /// All six evaluations.
    pub evaluation: Evaluation,
}

/// Chooses how to point to a product at `product` with the `label` the
/// catalogue gives it, among `people` (everyone the tracker sees but the
/// listener). `attributes` are what could describe it (`colour`, `near`);
/// with none, no descriptive term is possible.
pub fn refer_to_product(
    robot: Pose,
    product: Point,
    label: &str,
    attributes: &BTreeMap<String, String>,
    people: &[Point],
    params: &Params,
) -> Result<ProductReference, DeicticError> {
    let mut attributes = attributes.clone();
    attributes.remove("label");
    let referent = Referent {
        id: "product".into(),
        position: product,
        identity: Identity::Object,
        attributes,
    };
    let scene = Scene {
        robot,
        // The listener does not enter the model; the robot stands for it.
        listener: robot.pos(),
        referent,
        people: people
            .iter()
            .enumerate()
            .map(|(i, &position)| TrackedPerson {
                id: format!("person{i}"),
                position,
            })
            .collect(),
        conversation: Conversation::Open,
    };
    let selection = model::select(&scene, params)?;
    let term = if selection.choice.descriptive {
        let mut described = scene.referent.clone();
        described
            .attributes
            .insert("label".into(), label.trim().to_string());
        speech::reference_term(&described, true).text
    } else {
        format!("the {}", label.trim())
    };
    Ok(ProductReference {
        behaviour: selection.choice,
        sentence: format!("{}.", speech::compose("over there we have {ref}", &term)),
        term,
        evaluation: selection.evaluation,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use hri_shared::deictic::Pointing;

    #[test]
    fn products_get_precise_pointing_and_a_sentence() {
        let people = [Point::new(3.0, 0.5), Point::new(4.0, -3.0)];
        let attrs = BTreeMap::from([("near".to_string(), "window".to_string())]);
        let r = refer_to_product(
            Pose::new(0.0, 0.0, 0.0),
            Point::new(5.0, 0.0),
            "Nikon",
            &attrs,
            &people,
            &Params::default(),
        )
        .expect("valid scene");
        assert_eq!(r.behaviour, Behaviour::new(Pointing::Precise, true));
        assert_eq!(r.sentence, "Over there we have the Nikon by the window.");
        let bare = refer_to_product(
            Pose::new(0.0, 0.0, 0.0),
            Point::new(5.0, 0.0),
            "Nikon",
            &BTreeMap::new(),
            &people,
            &Params::default(),
        )
        .expect("valid scene");
        assert_eq!(bare.behaviour, Behaviour::new(Pointing::Precise, false));
        assert_eq!(bare.sentence, "Over there we have the Nikon.");
    }

    #[test]
    fn product_at_the_robot_is_an_error() {
        let err = refer_to_product(
            Pose::new(1.0, 1.0, 0.0),
            Point::new(1.0, 1.0),
            "Nikon",
            &BTreeMap::new(),
            &[],
            &Params::default(),
        );
        assert!(matches!(err, Err(DeicticError::ReferentAtRobot { .. })));
    }
}

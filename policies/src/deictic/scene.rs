//! Bridge between the "hri.deictic/1" file types of hri-shared and the
//! model: scene file -> [`Scene`] + [`Params`], [`Selection`] -> output.

use hri_shared::deictic::{
    BehaviourJson, ChoiceJson, DeicticOutput, ReferentKind, SCENE_VERSION, SceneFile,
};

use super::DeicticError;
use super::geometry::{Point, Pose};
use super::model::{self, Identity, Objective, Referent, Scene, Selection, TrackedPerson};
use super::params::Params;

/// The model's scene and parameters from a parsed scene file.
pub fn from_file(file: &SceneFile) -> Result<(Scene, Params), DeicticError> {
    if file.scene != SCENE_VERSION {
        return Err(DeicticError::Version {
            found: file.scene.clone(),
        });
    }
    let r = &file.referent;
    let identity = match (r.kind, r.known) {
        (ReferentKind::Object, _) => Identity::Object,
        (ReferentKind::Person, false) => Identity::UnknownPerson,
        (ReferentKind::Person, true) => match r.name.as_deref().map(str::trim) {
            Some(name) if !name.is_empty() => Identity::KnownPerson {
                name: name.to_string(),
            },
            _ => return Err(DeicticError::KnownWithoutName { id: r.id.clone() }),
        },
    };
    let scene = Scene {
        robot: Pose::new(file.robot.x, file.robot.y, file.robot.theta),
        listener: Point::new(file.listener.x, file.listener.y),
        referent: Referent {
            id: r.id.clone(),
            position: Point::new(r.x, r.y),
            identity,
            attributes: r.attributes.clone(),
        },
        people: file
            .people
            .iter()
            .map(|p| TrackedPerson {
                id: p.id.clone(),
                position: Point::new(p.x, p.y),
            })
            .collect(),
        conversation: file.conversation,
    };
    Ok((scene, Params::with_overrides(&file.params)?))
}

/// The output object of the spec for a selection.
pub fn to_output(selection: &Selection) -> DeicticOutput {
    DeicticOutput {
        choice: ChoiceJson {
            pointing: selection.choice.pointing,
            descriptive: selection.choice.descriptive,
            utterance: selection.term.text.clone(),
        },
        behaviours: selection
            .evaluation
            .behaviours
            .iter()
            .map(|t| BehaviourJson {
                pointing: t.behaviour.pointing,
                descriptive: t.behaviour.descriptive,
                d_h: t.d_h,
                d_e: t.d_e,
                d_t: t.d_t,
                t_reaction: t.t_reaction,
                understandability: t.understandability,
                social_utility: t.social_utility,
                utility: t.utility,
            })
            .collect(),
    }
}

/// A scene file in, the spec's output out: what `hri deictic --scene` does.
pub fn answer(file: &SceneFile, objective: Objective) -> Result<DeicticOutput, DeicticError> {
    let (scene, params) = from_file(file)?;
    Ok(to_output(&model::select_by(&scene, &params, objective)?))
}

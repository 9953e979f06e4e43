//! Deictic (pointing) behaviour selection, thesis ch. 4.4-4.7: which of
//! gaze / casual / precise pointing, with or without a descriptive term, the
//! robot uses to refer to a person or a product, and what it says.
//!
//! Architecture invariant: pure. Scenes come in as values, crowds are drawn
//! from a generator the caller seeds; the file format is hri-shared's
//! `deictic` module, this module only converts to and from it.

// Private parts, one path per item (the ripgrep crates' shape), read as
// `deictic::select`, `deictic::utility_curves`. `scene` stays a namespace:
// the scene file's adapter (`scene::from_file`, `scene::answer`).
mod crowd;
mod curves;
mod geometry;
mod model;
mod params;
mod product;
mod report;
mod scenario;
pub mod scene;
mod speech;

#[cfg(test)]
mod tests;

pub use crowd::{CrowdReport, DENSITIES, Hall, Shares, crowd_report, generate_scene, shares};
pub use curves::{Curve, utility_curves};
pub use geometry::{
    MIN_REFERENT_DISTANCE, Point, Pose, angle_from_axis, bearing, environmental_distraction,
    in_cone, referent_angle,
};
pub use model::{
    Behaviour, BehaviourTerms, Evaluation, Identity, Objective, Referent, Scene, Selection,
    TrackedPerson, UtilityTerms, evaluate, reaction_time, select, select_by,
    select_object_reference, social_cost, utility_terms,
};
pub use params::Params;
pub use product::{ProductReference, refer_to_product};
pub use report::{Trend, to_markdown, trends};
pub use scenario::{Ratios, Scenario};
pub use speech::{ReferenceTerm, TermSource, compose, descriptive_attribute, reference_term};

/// Why a reference cannot be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DeicticError {
    /// A position or heading is NaN or infinite.
    #[error("{what} has a non-finite coordinate")]
    NonFinite {
        /// Which input, e.g. `robot pose`.
        what: String,
    },
    /// The referent is closer than 1e-6 m to the robot.
    #[error(
        "the referent is {distance} m from the robot: there is no direction to point (refer to it as \"here\")"
    )]
    ReferentAtRobot {
        /// Robot -> referent distance, metres.
        distance: f64,
    },
    /// A parameter out of its range.
    #[error("parameter {name} = {value} is invalid, expected {expected}")]
    BadParam {
        /// The table 4.3 name, e.g. `tau`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range.
        expected: &'static str,
    },
    /// A known person without a (non-empty) name to say.
    #[error("referent {id} is known to the listener but has no name")]
    KnownWithoutName {
        /// The referent's id.
        id: String,
    },
    /// A scene file of another version.
    #[error("unsupported scene version {found:?}, expected \"hri.deictic/1\"")]
    Version {
        /// The `scene` value found.
        found: String,
    },
}

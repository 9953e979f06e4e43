//! The operator's line charts (deictic utility curves, training curves,
//! run history): the learner's own SVG writer, which also draws each
//! run's training curve beside its run record.

pub use hri_fleet::{LineChart, Series};

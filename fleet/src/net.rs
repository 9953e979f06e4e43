//! The learner's Zenoh configuration: the one builder every `hri` process uses.

pub use hri_net::{ZenohConfigError, zenoh_config};

//! Pure computation of the hri system: abstraction of interactions into
//! actions, the behaviour predictors and their ONNX form, and deictic
//! selection.
//!
//! Architecture invariant: nothing in this crate does I/O, reads a clock or
//! draws unseeded randomness. Time is an argument, randomness is a seeded
//! generator passed in, so every result is reproducible in a test.

#![cfg_attr(not(test), warn(clippy::unwrap_used))]
// Numeric kernels index several arrays by the same counter; iterator
// chains would hide the maths.
#![allow(clippy::needless_range_loop)]

// Public modules, each a part of the method read as a namespace
// (`text::cluster_utterances`, `motion::segment`, `deictic::select`,
// `predict::fit`); their own parts are private and re-exported by them,
// so every item has one path. A flat root would mix names that only the
// namespace tells apart (`text::SynthConfig` and `motion::SynthConfig`,
// `predict::evaluate` and `deictic::evaluate`).
pub mod abstraction;
pub mod actions;
pub mod bayes;
pub mod deictic;
pub mod knn;
pub mod motion;
pub mod nn;
pub mod predict;
pub mod stats;
pub mod text;

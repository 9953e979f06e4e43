//! The nets' ONNX form: export ([`export`]) and inference through tract
//! ([`OnnxPredictor`]).

mod export;
mod run;

pub use export::export;
pub use run::OnnxPredictor;

#[cfg(test)]
mod tests;

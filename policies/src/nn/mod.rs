//! Feed-forward networks, attention, training and ONNX export (thesis ch. 3.4.5).
//!
//! The behaviour predictors DNN-1, DNN-3 and DNN-3-AM of table 3.1 are built
//! ([`Net::new`]), trained ([`train`]) and run ([`Net::forward`]) here on the
//! CPU with hand-written backpropagation over faer's matrix product, then
//! exported to ONNX ([`onnx::export`]) for the edge, which runs them through
//! tract ([`onnx::OnnxPredictor`]).
//!
//! Why hand-written backpropagation over faer and not an autodiff library
//! such as candle: faer is already a dependency (no new crate; candle brings
//! some 130), its sequential f32 product runs at about 130 GFLOPS on this
//! machine's AVX-512, so a DNN-3-AM step at the thesis' shapes (batch 256,
//! 3 x 1240 inputs, 800 classes) takes about 12 ms of one core's time, as
//! long as JAX's jit step (`benches/nn.rs`), and the gradients of the three
//! nets fit in one file (`grads.rs`), checked element by element against
//! finite differences.
//!
//! Architecture invariant: like the rest of the crate, no I/O, no clock, and
//! every random draw comes from a seeded generator the caller passes in.

mod adam;
mod arch;
mod dropout;
mod grads;
mod layers;
pub mod onnx;
mod pool;
mod tensor;
mod train;

#[cfg(test)]
mod gradcheck_tests;
#[cfg(test)]
mod train_tests;

pub use adam::Adam;
pub use arch::{Arch, Forward, Net, NetConfig};
pub use dropout::Dropout;
pub use layers::{Activation, Dense};
pub use tensor::argmax;
pub use train::{
    Dataset, EpochReport, Samples, TrainConfig, TrainReport, train, train_on, train_step,
};

/// Everything that can go wrong building, training or running a net.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum NnError {
    /// The layer sizes, activation or training settings do not make a net.
    #[error("invalid network or training configuration: {0}")]
    Config(String),
    /// An input or parameter tensor has the wrong number of values.
    #[error("{what} has {got} values, expected {expected}")]
    Shape {
        /// Which input or parameter.
        what: &'static str,
        /// Values it should have.
        expected: usize,
        /// Values it has.
        got: usize,
    },
    /// An input or parameter is not finite.
    #[error("{0} contains NaN or infinity")]
    NonFinite(&'static str),
    /// A training label outside the net's classes.
    #[error("label {label} is not below the {classes} classes")]
    Label {
        /// The label found.
        label: u32,
        /// Classes of the net.
        classes: usize,
    },
    /// Nothing to train on.
    #[error("no training samples")]
    Empty,
    /// The loss became NaN or infinite; the net is unusable.
    #[error("training diverged (non-finite loss) in epoch {epoch}")]
    Diverged {
        /// The 1-based epoch.
        epoch: usize,
    },
    /// Building, loading or running the ONNX graph failed.
    #[error("ONNX model: {0}")]
    Onnx(String),
}

//! Dropout (Srivastava et al. 2014): during training each input value
//! and each hidden unit is zeroed with a fixed probability, the survivors
//! scaled by `1 / (1 - p)` so that inference, which drops nothing, sees
//! the same expected activations (the exported graph is unchanged).
//!
//! Why it is here: a training set of a few hundred visits has a few
//! thousand decision points over hundreds of classes, and DNN-3's input is
//! three steps wide, so the first suspect for the 3-step nets not beating
//! DNN-1 was that a wider input memorizes visits sooner. Measured on table
//! 3.1 (5 splits by visit) the standard rates moved every net by under a
//! point and doubled the epochs: the history is not noise the nets overfit,
//! it is mostly redundant with the last step's session memory. So training
//! drops nothing by default (`hri train --dropout` turns it on).

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::arch::Net;

/// Drop probabilities, each in `[0, 1)`; 0 drops nothing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dropout {
    /// Of each value of the trunk's input (every step's joint state
    /// vector).
    pub input: f32,
    /// Of each hidden unit, in the trunk and the head.
    pub hidden: f32,
}

impl Dropout {
    /// Nothing dropped: plain training.
    pub const NONE: Dropout = Dropout {
        input: 0.0,
        hidden: 0.0,
    };

    /// Srivastava et al.'s usual rates (0.2 of the inputs, 0.5 of the
    /// hidden units): the literature's default, not fitted to any data.
    pub const STANDARD: Dropout = Dropout {
        input: 0.2,
        hidden: 0.5,
    };

    /// Whether anything is dropped.
    pub fn is_active(&self) -> bool {
        self.input > 0.0 || self.hidden > 0.0
    }

    /// Both rates are probabilities short of 1.
    pub fn is_valid(&self) -> bool {
        [self.input, self.hidden]
            .iter()
            .all(|p| (0.0..1.0).contains(p))
    }
}

/// One mini-batch's masks: 0 for a dropped value, `1 / (1 - p)` for a kept
/// one; `None` where nothing is dropped.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Masks {
    /// Over the trunk's input rows.
    pub(crate) input: Option<Vec<f32>>,
    /// Over each trunk layer's output.
    pub(crate) trunk: Vec<Option<Vec<f32>>>,
    /// Over each hidden head layer's output (never the output layer).
    pub(crate) head: Vec<Option<Vec<f32>>>,
}

impl Masks {
    /// Draws the masks of a `batch` for `net`.
    pub(crate) fn draw(net: &Net, batch: usize, rates: Dropout, rng: &mut impl Rng) -> Masks {
        let rows = net.trunk_rows(batch);
        let mut mask = |n: usize, p: f32| {
            (p > 0.0).then(|| {
                let keep = 1.0 / (1.0 - p);
                (0..n)
                    .map(|_| if rng.random::<f32>() < p { 0.0 } else { keep })
                    .collect()
            })
        };
        let input = mask(rows * net.trunk_input(), rates.input);
        let trunk = net
            .trunk
            .iter()
            .map(|d| mask(rows * d.output, rates.hidden))
            .collect();
        let hidden_heads = net.head.len().saturating_sub(1);
        let head = net.head[..hidden_heads]
            .iter()
            .map(|d| mask(batch * d.output, rates.hidden))
            .collect();
        Masks { input, trunk, head }
    }
}

/// Multiplies `x` by `mask`, if any.
pub(crate) fn apply(x: &mut [f32], mask: Option<&Vec<f32>>) {
    if let Some(m) = mask {
        x.iter_mut().zip(m).for_each(|(v, m)| *v *= m);
    }
}

//! The Adam optimizer (Kingma & Ba 2015): per-tensor first and second moment
//! estimates with bias correction.

use serde::{Deserialize, Serialize};

use super::arch::Net;
use super::pool::Pool;

/// Adam's settings and its moment estimates, one per parameter tensor in [`Net::tensors`] order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adam {
    /// Step size.
    pub lr: f32,
    /// Decay of the first moment (mean) estimate.
    pub beta1: f32,
    /// Decay of the second moment (uncentred variance) estimate.
    pub beta2: f32,
    /// Added to the root of the second moment so a step never divides by zero.
    pub eps: f32,
    t: u32,
    m: Vec<Vec<f32>>,
    v: Vec<Vec<f32>>,
    /// Gradient buffers a training step fills and [`Adam::step`] consumes,
    /// kept between steps so they are not reallocated.
    #[serde(skip)]
    pub(crate) grads: Vec<Vec<f32>>,
    /// The step's activations and scratch, kept between steps likewise.
    #[serde(skip)]
    pub(crate) pool: Pool,
}

impl Adam {
    /// Zero moments shaped like `net`'s tensors, the paper's defaults
    /// (`beta1` .9, `beta2` .999, `eps` 1e-8).
    pub fn new(net: &Net, lr: f32) -> Adam {
        let zeros: Vec<Vec<f32>> = net.tensors().iter().map(|t| vec![0.0; t.len()]).collect();
        Adam {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            t: 0,
            m: zeros.clone(),
            v: zeros,
            grads: Vec::new(),
            pool: Pool::default(),
        }
    }

    /// Applies one update from `self.grads` (in `Net::tensors` order).
    pub(crate) fn step(&mut self, net: &mut Net) {
        let grads = &self.grads;
        self.t += 1;
        let (b1, b2) = (self.beta1, self.beta2);
        let c1 = 1.0 - b1.powi(self.t as i32);
        let c2 = 1.0 - b2.powi(self.t as i32);
        let step = self.lr * c2.sqrt() / c1;
        for (((p, g), m), v) in net
            .tensors_mut()
            .into_iter()
            .zip(grads)
            .zip(&mut self.m)
            .zip(&mut self.v)
        {
            for (((p, g), m), v) in p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
                *m = b1 * *m + (1.0 - b1) * g;
                *v = b2 * *v + (1.0 - b2) * g * g;
                // eps scaled so that it matches the paper's eps on the
                // bias-corrected v-hat.
                *p -= step * *m / (v.sqrt() + self.eps * c2.sqrt());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::{Arch, NetConfig};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn first_step_moves_every_parameter_by_lr_against_its_gradient_sign() {
        let cfg = NetConfig {
            hidden: vec![2],
            head_hidden: vec![],
            ..Default::default()
        };
        let mut net =
            Net::new(Arch::Dnn1, 3, 1, 2, &cfg, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
        let before = net.clone();
        let grads: Vec<Vec<f32>> = net
            .tensors()
            .iter()
            .map(|t| {
                (0..t.len())
                    .map(|i| if i % 2 == 0 { 0.3 } else { -2.0 })
                    .collect()
            })
            .collect();
        let mut adam = Adam::new(&net, 0.01);
        adam.grads = grads.clone();
        adam.step(&mut net);
        for ((new, old), g) in net.tensors().iter().zip(before.tensors()).zip(&grads) {
            for ((n, o), g) in new.iter().zip(old.iter()).zip(g) {
                // Adam's first step is lr * sign(g) (up to eps).
                assert!(
                    (o - n - 0.01 * g.signum()).abs() < 1e-6,
                    "{o} -> {n} for {g}"
                );
            }
        }
    }
}

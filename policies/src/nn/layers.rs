//! The dense layer and its activations: parameters, Glorot initialization,
//! and the forward and backward products of one layer.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::tensor::{T, gemm};

/// Nonlinearity between dense layers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Activation {
    /// `max(0, x)`.
    #[default]
    Relu,
    /// `tanh(x)`, bounded outputs.
    Tanh,
}

impl Activation {
    pub(crate) fn apply(self, x: &mut [f32]) {
        match self {
            Activation::Relu => x.iter_mut().for_each(|v| *v = v.max(0.0)),
            Activation::Tanh => x.iter_mut().for_each(|v| *v = v.tanh()),
        }
    }

    /// Turns `d` (gradient w.r.t. the activation's output `y`) into the
    /// gradient w.r.t. its input; only `y` is needed, so no pre-activation is
    /// kept.
    pub(crate) fn backward(self, y: &[f32], d: &mut [f32]) {
        match self {
            // A select, not a branch: half the units are off in no
            // particular order, and the mispredicted branch made this pass
            // cost as much as a small matrix product.
            Activation::Relu => d
                .iter_mut()
                .zip(y)
                .for_each(|(g, y)| *g = if *y <= 0.0 { 0.0 } else { *g }),
            Activation::Tanh => d.iter_mut().zip(y).for_each(|(g, y)| *g *= 1.0 - y * y),
        }
    }

    /// [`Activation::backward`] where the output `y` went through a dropout
    /// `mask` (0 or `1 / (1 - p)`): `d` is the gradient w.r.t. the masked
    /// output; the unmasked output is `y / mask` where kept.
    pub(crate) fn backward_masked(self, y: &[f32], mask: Option<&Vec<f32>>, d: &mut [f32]) {
        let Some(m) = mask else {
            return self.backward(y, d);
        };
        for ((g, y), m) in d.iter_mut().zip(y).zip(m) {
            *g = if *m == 0.0 {
                0.0
            } else {
                let y = y / m;
                let slope = match self {
                    Activation::Relu => f32::from(u8::from(y > 0.0)),
                    Activation::Tanh => 1.0 - y * y,
                };
                *g * m * slope
            };
        }
    }

    pub(crate) fn onnx_op(self) -> &'static str {
        match self {
            Activation::Relu => "Relu",
            Activation::Tanh => "Tanh",
        }
    }
}

/// `y = x · w + b`, with `w` stored row-major as `input x output` (the layout
/// ONNX `Gemm` takes without a transpose).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dense {
    /// Input width.
    pub input: usize,
    /// Output width.
    pub output: usize,
    /// Weights, `input x output` row-major.
    pub w: Vec<f32>,
    /// Biases, `output`.
    pub b: Vec<f32>,
}

impl Dense {
    /// Glorot & Bengio's normalized initialization (the thesis' "normalized
    /// initiation" \[53\]): `w ~ U(-l, l)`, `l = sqrt(6 / (in + out))`, `b = 0`.
    pub fn glorot(input: usize, output: usize, rng: &mut impl Rng) -> Dense {
        let limit = (6.0 / (input + output) as f32).sqrt();
        let w = (0..input * output)
            .map(|_| rng.random_range(-limit..=limit))
            .collect();
        Dense {
            input,
            output,
            w,
            b: vec![0.0; output],
        }
    }

    pub(crate) fn is_consistent(&self) -> bool {
        self.input > 0
            && self.output > 0
            && self.w.len() == self.input * self.output
            && self.b.len() == self.output
    }

    /// `rows x input` in, `rows x output` out.
    #[cfg(test)]
    pub(crate) fn forward(&self, x: &[f32], rows: usize) -> Vec<f32> {
        let mut y = Vec::new();
        self.forward_into(x, rows, &mut y);
        y
    }

    /// [`Dense::forward`] into `y` (its old contents are dropped).
    pub(crate) fn forward_into(&self, x: &[f32], rows: usize, y: &mut Vec<f32>) {
        y.clear();
        for _ in 0..rows {
            y.extend_from_slice(&self.b);
        }
        gemm(
            rows,
            self.input,
            self.output,
            x,
            T::No,
            &self.w,
            T::No,
            y,
            true,
        );
    }

    /// Given the layer input `x` and `dy` (gradient w.r.t. `y`), writes the
    /// parameter gradients and, into `dx` when given (resized to `rows x
    /// input`, every value overwritten), the gradient w.r.t. `x` (the first
    /// layer's input gradient is never needed: skipping it saves the largest
    /// product of a step).
    pub(crate) fn backward(
        &self,
        x: &[f32],
        dy: &[f32],
        rows: usize,
        dw: &mut [f32],
        db: &mut [f32],
        dx: Option<&mut Vec<f32>>,
    ) {
        gemm(
            self.input,
            rows,
            self.output,
            x,
            T::Yes,
            dy,
            T::No,
            dw,
            false,
        );
        db.iter_mut().for_each(|v| *v = 0.0);
        for row in dy.chunks_exact(self.output) {
            db.iter_mut().zip(row).for_each(|(s, v)| *s += v);
        }
        if let Some(dx) = dx {
            dx.resize(rows * self.input, 0.0);
            gemm(
                rows,
                self.output,
                self.input,
                dy,
                T::No,
                &self.w,
                T::Yes,
                dx,
                false,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn glorot_respects_its_limit_and_is_seeded() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let d = Dense::glorot(30, 10, &mut rng);
        let limit = (6.0f32 / 40.0).sqrt();
        assert!(d.w.iter().all(|v| v.abs() <= limit));
        let spread = d.w.iter().map(|v| v * v).sum::<f32>() / d.w.len() as f32;
        // Variance of U(-l, l) is l^2 / 3.
        assert!((spread - limit * limit / 3.0).abs() < 0.25 * limit * limit / 3.0);
        assert!(d.b.iter().all(|v| *v == 0.0));
        let again = Dense::glorot(30, 10, &mut ChaCha8Rng::seed_from_u64(3));
        assert_eq!(d, again);
    }

    #[test]
    fn forward_adds_bias_after_product() {
        let d = Dense {
            input: 2,
            output: 1,
            w: vec![2.0, -1.0],
            b: vec![0.5],
        };
        assert_eq!(d.forward(&[1.0, 1.0, 3.0, 0.0], 2), vec![1.5, 6.5]);
    }
}

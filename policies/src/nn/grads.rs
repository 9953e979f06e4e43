//! Backpropagation: the forward pass that keeps what the backward pass needs
//! (the tape), the cross-entropy loss and the gradient of every parameter.
//!
//! Hand-written rather than through an autodiff library: three small
//! architectures, one loss, and the whole derivation fits on a screen
//! (checked element by element against finite differences in
//! `gradcheck_tests`).

use std::borrow::Cow;

use super::arch::{Arch, Net};
use super::dropout::{self, Masks};
use super::layers::Dense;
use super::pool::Pool;
use super::tensor::softmax_rows;

/// Activations of one forward pass over a batch.
pub(crate) struct Tape<'a> {
    batch: usize,
    /// Rows fed to the trunk: `batch x (steps*dim)` for DNN-3, `batch*steps x
    /// dim` for DNN-3-AM, the last step's `batch x dim` for DNN-1.
    input: Cow<'a, [f32]>,
    trunk_rows: usize,
    trunk_out: Vec<Vec<f32>>,
    /// `tanh(w . h_t + b)`, `batch x steps` (DNN-3-AM).
    gamma: Option<Vec<f32>>,
    /// `softmax_t(gamma)`, `batch x steps` (DNN-3-AM).
    pub(crate) alpha: Option<Vec<f32>>,
    /// `sum_t alpha_t h_t`, `batch x hidden`, followed in each row by
    /// `h_{t-1}` with `context_with_last` (DNN-3-AM): the head's input.
    pooled: Option<Vec<f32>>,
    /// Outputs of the head layers; the last is the softmax.
    head_out: Vec<Vec<f32>>,
    /// The dropout masks this pass applied (training only); `trunk_out`,
    /// `head_out` and `input` hold the masked values.
    masks: Masks,
}

impl<'a> Tape<'a> {
    /// Runs the net; callers have checked shapes (`Net::validate`,
    /// `Net::check_input`).
    pub(crate) fn forward(net: &Net, x: &'a [f32], batch: usize) -> Tape<'a> {
        Tape::forward_masked(net, x, batch, Masks::default())
    }

    /// [`Tape::forward`] with dropout `masks` (drawn for this net and
    /// batch by [`Masks::draw`]).
    pub(crate) fn forward_masked(net: &Net, x: &'a [f32], batch: usize, masks: Masks) -> Tape<'a> {
        Tape::forward_pooled(net, x, batch, masks, &mut Pool::default())
    }

    /// [`Tape::forward_masked`] with its buffers from `pool` (handed back
    /// by [`Tape::recycle`]).
    pub(crate) fn forward_pooled(
        net: &Net,
        x: &'a [f32],
        batch: usize,
        masks: Masks,
        pool: &mut Pool,
    ) -> Tape<'a> {
        let (steps, dim) = (net.steps, net.input_dim);
        let mut input = match net.arch {
            Arch::Dnn1 => {
                let mut v = pool.scratch(0);
                for b in 0..batch {
                    let start = (b * steps + steps - 1) * dim;
                    v.extend_from_slice(&x[start..start + dim]);
                }
                Cow::Owned(v)
            }
            Arch::Dnn3 | Arch::Dnn3Am => Cow::Borrowed(x),
        };
        if masks.input.is_some() {
            if let Cow::Borrowed(x) = input {
                let mut v = pool.scratch(0);
                v.extend_from_slice(x);
                input = Cow::Owned(v);
            }
            dropout::apply(input.to_mut(), masks.input.as_ref());
        }
        let trunk_rows = net.trunk_rows(batch);
        let mut trunk_out: Vec<Vec<f32>> = Vec::with_capacity(net.trunk.len());
        for (i, layer) in net.trunk.iter().enumerate() {
            let mut y = pool.scratch(0);
            layer.forward_into(
                trunk_out.last().map_or(&input[..], |v| v),
                trunk_rows,
                &mut y,
            );
            net.activation.apply(&mut y);
            dropout::apply(&mut y, masks.trunk.get(i).and_then(Option::as_ref));
            trunk_out.push(y);
        }
        let hidden: &[f32] = trunk_out.last().map_or(&input[..], |v| v);
        let (mut gamma, mut alpha, mut pooled) = (None, None, None);
        if let Some(att) = &net.attention {
            let width = att.input;
            let mut g = pool.scratch(0);
            att.forward_into(hidden, trunk_rows, &mut g);
            g.iter_mut().for_each(|v| *v = v.tanh());
            let mut a = pool.scratch(0);
            a.extend_from_slice(&g);
            softmax_rows(&mut a, steps);
            let row = if net.context_with_last {
                2 * width
            } else {
                width
            };
            let mut p = pool.zeroed(batch * row);
            for (b, out) in p.chunks_exact_mut(row).enumerate() {
                let (ctx, last) = out.split_at_mut(width);
                for t in 0..steps {
                    let w = a[b * steps + t];
                    let h = &hidden[(b * steps + t) * width..][..width];
                    ctx.iter_mut().zip(h).for_each(|(o, h)| *o += w * h);
                }
                if net.context_with_last {
                    last.copy_from_slice(&hidden[(b * steps + steps - 1) * width..][..width]);
                }
            }
            (gamma, alpha, pooled) = (Some(g), Some(a), Some(p));
        }
        let mut head_out: Vec<Vec<f32>> = Vec::with_capacity(net.head.len());
        for (i, layer) in net.head.iter().enumerate() {
            let inp = match head_out.last() {
                Some(v) => v.as_slice(),
                None => pooled.as_deref().unwrap_or(hidden),
            };
            let mut y = pool.scratch(0);
            layer.forward_into(inp, batch, &mut y);
            if i + 1 == net.head.len() {
                softmax_rows(&mut y, layer.output);
            } else {
                net.activation.apply(&mut y);
                dropout::apply(&mut y, masks.head.get(i).and_then(Option::as_ref));
            }
            head_out.push(y);
        }
        Tape {
            batch,
            input,
            trunk_rows,
            trunk_out,
            gamma,
            alpha,
            pooled,
            head_out,
            masks,
        }
    }

    /// Hands this pass's buffers to `pool` for the next one.
    pub(crate) fn recycle(self, pool: &mut Pool) {
        if let Cow::Owned(v) = self.input {
            pool.put(v);
        }
        let tensors = self.trunk_out.into_iter().chain(self.head_out);
        for v in tensors
            .chain(self.gamma)
            .chain(self.alpha)
            .chain(self.pooled)
        {
            pool.put(v);
        }
    }

    fn trunk_mask(&self, i: usize) -> Option<&Vec<f32>> {
        self.masks.trunk.get(i).and_then(Option::as_ref)
    }

    fn head_mask(&self, i: usize) -> Option<&Vec<f32>> {
        self.masks.head.get(i).and_then(Option::as_ref)
    }

    pub(crate) fn probs(&self) -> &[f32] {
        self.head_out.last().map_or(&[], |v| v)
    }

    fn hidden(&self) -> &[f32] {
        self.trunk_out.last().map_or(&self.input[..], |v| v)
    }

    fn head_input(&self) -> &[f32] {
        self.pooled.as_deref().unwrap_or(self.hidden())
    }

    /// Mean cross-entropy of labels `y` (each `< classes`, checked by the
    /// caller), accumulated in f64.
    pub(crate) fn loss(&self, y: &[u32], classes: usize) -> f64 {
        let p = self.probs();
        let total: f64 = y
            .iter()
            .enumerate()
            .map(|(b, &c)| -(p[b * classes + c as usize].max(f32::MIN_POSITIVE) as f64).ln())
            .sum();
        total / self.batch.max(1) as f64
    }

    /// Gradients of [`Tape::loss`] w.r.t. every tensor, in the order of
    /// `Net::tensors`.
    #[cfg(test)]
    pub(crate) fn backward(&self, net: &Net, y: &[u32]) -> Vec<Vec<f32>> {
        let mut out = Vec::new();
        self.backward_into(net, y, &mut out, &mut Pool::default());
        out
    }

    /// [`Tape::backward`] into reused buffers: fresh multi-megabyte
    /// allocations each step cost more in page faults than the smaller
    /// products do; its scratch comes from (and goes back to) `pool`.
    pub(crate) fn backward_into(
        &self,
        net: &Net,
        y: &[u32],
        out: &mut Vec<Vec<f32>>,
        pool: &mut Pool,
    ) {
        let (batch, classes, act) = (self.batch, net.classes, net.activation);
        let n_trunk = net.trunk.len();
        let n_att = usize::from(net.attention.is_some());
        out.resize_with(2 * (n_trunk + n_att + net.head.len()), Vec::new);
        let mut slots = Slots(out);
        let mut d = pool.scratch(self.probs().len());
        d.copy_from_slice(self.probs());
        for (b, &c) in y.iter().enumerate() {
            d[b * classes + c as usize] -= 1.0;
        }
        let inv = 1.0 / batch as f32;
        d.iter_mut().for_each(|v| *v *= inv);

        let below_head = net.attention.is_some() || !net.trunk.is_empty();
        for (i, layer) in net.head.iter().enumerate().rev() {
            let x_in = if i == 0 {
                self.head_input()
            } else {
                &self.head_out[i - 1]
            };
            let k = n_trunk + n_att + i;
            let (mut dw, mut db) = slots.take(k, layer);
            let mut dx = (i > 0 || below_head).then(|| pool.scratch(batch * layer.input));
            layer.backward(x_in, &d, batch, &mut dw, &mut db, dx.as_mut());
            slots.put(k, dw, db);
            if let Some(mut dx) = dx {
                if i > 0 {
                    act.backward_masked(&self.head_out[i - 1], self.head_mask(i - 1), &mut dx);
                }
                pool.put(std::mem::replace(&mut d, dx));
            }
        }

        // `d` is now the gradient w.r.t. the head input.
        if let (Some(att), Some(alpha), Some(gamma)) = (&net.attention, &self.alpha, &self.gamma) {
            let (steps, width, h) = (net.steps, att.input, self.hidden());
            // Every value of both is written below before it is read.
            let mut dh = pool.scratch(self.trunk_rows * width);
            let mut de = pool.scratch(self.trunk_rows);
            let mut da = vec![0.0f32; steps];
            let row = if net.context_with_last {
                2 * width
            } else {
                width
            };
            for b in 0..batch {
                let dp = &d[b * row..][..width];
                let a = &alpha[b * steps..][..steps];
                for t in 0..steps {
                    let r = (b * steps + t) * width;
                    da[t] = dp.iter().zip(&h[r..r + width]).map(|(x, y)| x * y).sum();
                    dh[r..r + width]
                        .iter_mut()
                        .zip(dp)
                        .for_each(|(o, g)| *o = a[t] * g);
                }
                if net.context_with_last {
                    let r = (b * steps + steps - 1) * width;
                    dh[r..r + width]
                        .iter_mut()
                        .zip(&d[b * row + width..][..width])
                        .for_each(|(o, g)| *o += g);
                }
                let mean: f32 = a.iter().zip(&da).map(|(a, g)| a * g).sum();
                for t in 0..steps {
                    let g = gamma[b * steps + t];
                    de[b * steps + t] = a[t] * (da[t] - mean) * (1.0 - g * g);
                }
            }
            let (mut dw, mut db) = slots.take(n_trunk, att);
            let mut dx = (!net.trunk.is_empty()).then(|| pool.scratch(self.trunk_rows * width));
            att.backward(h, &de, self.trunk_rows, &mut dw, &mut db, dx.as_mut());
            if let Some(dx) = dx {
                dh.iter_mut().zip(&dx).for_each(|(o, g)| *o += g);
                pool.put(dx);
            }
            slots.put(n_trunk, dw, db);
            pool.put(de);
            pool.put(std::mem::replace(&mut d, dh));
        }

        if let Some(last) = self.trunk_out.last() {
            act.backward_masked(last, self.trunk_mask(self.trunk_out.len() - 1), &mut d);
        }
        for (i, layer) in net.trunk.iter().enumerate().rev() {
            let x_in = if i == 0 {
                &self.input[..]
            } else {
                &self.trunk_out[i - 1]
            };
            let (mut dw, mut db) = slots.take(i, layer);
            let mut dx = (i > 0).then(|| pool.scratch(self.trunk_rows * layer.input));
            layer.backward(x_in, &d, self.trunk_rows, &mut dw, &mut db, dx.as_mut());
            slots.put(i, dw, db);
            if let Some(mut dx) = dx {
                act.backward_masked(&self.trunk_out[i - 1], self.trunk_mask(i - 1), &mut dx);
                pool.put(std::mem::replace(&mut d, dx));
            }
        }
        pool.put(d);
    }
}

/// The gradient buffers of layer `k` (`w` at `2k`, `b` at `2k + 1`), lent
/// out while a layer writes them.
struct Slots<'a>(&'a mut Vec<Vec<f32>>);

impl Slots<'_> {
    fn take(&mut self, k: usize, layer: &Dense) -> (Vec<f32>, Vec<f32>) {
        let mut w = std::mem::take(&mut self.0[2 * k]);
        let mut b = std::mem::take(&mut self.0[2 * k + 1]);
        w.resize(layer.w.len(), 0.0);
        b.resize(layer.output, 0.0);
        (w, b)
    }

    fn put(&mut self, k: usize, w: Vec<f32>, b: Vec<f32>) {
        (self.0[2 * k], self.0[2 * k + 1]) = (w, b);
    }
}

//! Training: seeded mini-batch Adam on the cross-entropy, a held-out
//! validation split and early stopping on its loss.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::NnError;
use super::adam::Adam;
use super::arch::Net;
use super::dropout::{Dropout, Masks};
use super::grads::Tape;
use super::pool::Pool;
use super::tensor::argmax;

/// Labelled samples: `x` is `len x steps x dim` row-major, `y[i]` the class
/// of sample `i`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dataset {
    /// Inputs, `len x steps x dim` row-major.
    pub x: Vec<f32>,
    /// Class of each sample.
    pub y: Vec<u32>,
    /// History steps per sample.
    pub steps: usize,
    /// Width of one step's vector.
    pub dim: usize,
    /// The group of each sample (its visit), or empty. With groups the
    /// validation split takes whole groups: the decision points of one
    /// visit share its customer and products, and consecutive points share
    /// history steps, so a net validated on points of visits it trains on
    /// is rewarded for memorizing visits (the longer its history, the
    /// more), and early stopping lets it.
    #[serde(default)]
    pub groups: Vec<usize>,
}

impl Dataset {
    /// Samples.
    pub fn len(&self) -> usize {
        self.y.len()
    }

    /// No samples.
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }
}

/// Where training samples come from. A dense [`Dataset`] holds every
/// input; a learner with hundreds of thousands of decision points keeps
/// them in a compact form instead (each history step stored once, not
/// once per point that sees it) and writes a mini-batch's rows on demand.
pub trait Samples {
    /// Samples.
    fn len(&self) -> usize;
    /// No samples.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// History steps per sample.
    fn steps(&self) -> usize;
    /// Width of one step's vector.
    fn dim(&self) -> usize;
    /// Class of each sample.
    fn labels(&self) -> &[u32];
    /// The group of each sample, or empty ([`Dataset::groups`]).
    fn groups(&self) -> &[usize];
    /// Writes the inputs of samples `idx`, in that order, as
    /// `idx.len() x steps x dim` row-major into `x` (cleared first).
    fn inputs(&self, idx: &[usize], x: &mut Vec<f32>);
    /// The inputs are as wide as `len x steps x dim` and finite.
    fn check(&self) -> Result<(), NnError>;
}

impl Samples for Dataset {
    fn len(&self) -> usize {
        self.y.len()
    }
    fn steps(&self) -> usize {
        self.steps
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn labels(&self) -> &[u32] {
        &self.y
    }
    fn groups(&self) -> &[usize] {
        &self.groups
    }
    fn inputs(&self, idx: &[usize], x: &mut Vec<f32>) {
        let w = self.steps * self.dim;
        x.clear();
        for &i in idx {
            x.extend_from_slice(&self.x[i * w..(i + 1) * w]);
        }
    }
    fn check(&self) -> Result<(), NnError> {
        super::arch::check_input(&self.x, self.len(), self.steps, self.dim)
    }
}

fn gather(data: &dyn Samples, idx: &[usize], x: &mut Vec<f32>, y: &mut Vec<u32>) {
    data.inputs(idx, x);
    let labels = data.labels();
    y.clear();
    y.extend(idx.iter().map(|&i| labels[i]));
}

/// Mini-batch training with early stopping on the validation loss.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    /// Adam's step size.
    pub lr: f32,
    /// Samples per mini-batch.
    pub batch: usize,
    /// Upper bound on epochs.
    pub max_epochs: usize,
    /// Epochs without a better validation loss before stopping; 0 never stops
    /// early.
    pub patience: usize,
    /// Share of the samples held out for validation, in `[0, 1)`; 0 trains
    /// on everything for `max_epochs` and keeps the last weights.
    pub val_share: f32,
    /// Seeds the split and the mini-batch order.
    pub seed: u64,
    /// Hold out whole visits for validation where the data names them
    /// ([`Dataset::groups`]); off: single decision points, as before.
    #[serde(default = "yes")]
    pub val_by_group: bool,
    /// What training drops (see [`Dropout`]); validation and inference
    /// drop nothing. None by default: on table 3.1 over 5 splits by visit
    /// the standard rates moved DNN-1, DNN-3 and DNN-3-AM by under a
    /// point each (none of it significant) and doubled the epochs.
    #[serde(default = "no_dropout")]
    pub dropout: Dropout,
}

fn yes() -> bool {
    true
}

fn no_dropout() -> Dropout {
    Dropout::NONE
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            lr: 1e-3,
            batch: 256,
            max_epochs: 200,
            patience: 10,
            val_share: 0.1,
            seed: 0,
            val_by_group: true,
            dropout: Dropout::NONE,
        }
    }
}

/// One epoch's figures, handed to the progress callback.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpochReport {
    /// 1-based.
    pub epoch: usize,
    /// The configured bound, for progress display.
    pub max_epochs: usize,
    /// Mean mini-batch loss over the epoch.
    pub train_loss: f32,
    /// Mean cross-entropy on the validation samples, `None` without any.
    pub val_loss: Option<f32>,
    /// Share of validation samples classified right, `None` without any.
    pub val_accuracy: Option<f32>,
}

/// What a training run did: per-epoch figures and where it stopped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainReport {
    /// Every epoch run, in order.
    pub epochs: Vec<EpochReport>,
    /// Epoch whose weights the net holds after training.
    pub best_epoch: usize,
    /// Patience ran out before `max_epochs`.
    pub stopped_early: bool,
    /// Samples trained on.
    pub train_samples: usize,
    /// Samples held out for validation.
    pub val_samples: usize,
    /// The samples held out for validation (never trained on), so a later
    /// stage can be tuned on points the net has not seen.
    #[serde(default)]
    pub val_idx: Vec<usize>,
}

/// Trains `net` in place; on return it holds the weights of the epoch with
/// the lowest validation loss (or the last epoch without validation).
pub fn train(
    net: &mut Net,
    data: &Dataset,
    cfg: &TrainConfig,
    progress: &mut dyn FnMut(&EpochReport),
) -> Result<TrainReport, NnError> {
    train_on(net, data, cfg, progress)
}

/// [`train`] on any [`Samples`]: the same seeded split, order and steps,
/// so the same samples give the same weights whatever holds them.
pub fn train_on(
    net: &mut Net,
    data: &dyn Samples,
    cfg: &TrainConfig,
    progress: &mut dyn FnMut(&EpochReport),
) -> Result<TrainReport, NnError> {
    check_config(cfg)?;
    check_dataset(net, data)?;
    let n = data.len();
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let n_val = (n as f64 * cfg.val_share as f64).floor() as usize;
    let groups = if cfg.val_by_group { data.groups() } else { &[] };
    let (order, n_val) = validation_order(n, groups, n_val, &mut rng);
    let (val_idx, train_idx) = order.split_at(n_val.min(order.len()));
    if train_idx.is_empty() {
        return Err(NnError::Config(format!(
            "val_share {} leaves no training sample",
            cfg.val_share
        )));
    }
    let mut train_idx = train_idx.to_vec();
    // The masks' own generator, so the split and the batch order do not
    // depend on whether anything is dropped.
    let mut drop_rng = ChaCha8Rng::seed_from_u64(cfg.seed ^ 0xd50b_0a7e);
    let mut adam = Adam::new(net, cfg.lr);
    let (mut xb, mut yb) = (Vec::new(), Vec::new());
    let mut best: Option<(f32, usize, Net)> = None;
    let mut report = TrainReport {
        epochs: Vec::new(),
        best_epoch: 0,
        stopped_early: false,
        train_samples: train_idx.len(),
        val_samples: val_idx.len(),
        val_idx: val_idx.to_vec(),
    };
    for epoch in 1..=cfg.max_epochs {
        train_idx.shuffle(&mut rng);
        let mut total = 0.0f64;
        for chunk in train_idx.chunks(cfg.batch) {
            gather(data, chunk, &mut xb, &mut yb);
            let masks = if cfg.dropout.is_active() {
                Masks::draw(net, chunk.len(), cfg.dropout, &mut drop_rng)
            } else {
                Masks::default()
            };
            let loss = step_unchecked(net, &mut adam, &xb, &yb, chunk.len(), masks);
            if !loss.is_finite() {
                return Err(NnError::Diverged { epoch });
            }
            total += loss * chunk.len() as f64;
        }
        let train_loss = (total / train_idx.len() as f64) as f32;
        let val = (!val_idx.is_empty()).then(|| evaluate(net, data, val_idx, cfg.batch));
        let epoch_report = EpochReport {
            epoch,
            max_epochs: cfg.max_epochs,
            train_loss,
            val_loss: val.map(|v| v.0),
            val_accuracy: val.map(|v| v.1),
        };
        progress(&epoch_report);
        report.epochs.push(epoch_report);
        report.best_epoch = epoch;
        if let Some((val_loss, _)) = val {
            if !val_loss.is_finite() {
                return Err(NnError::Diverged { epoch });
            }
            match &best {
                Some((b, _, _)) if val_loss >= *b => {}
                _ => best = Some((val_loss, epoch, net.clone())),
            }
            let best_epoch = best.as_ref().map_or(epoch, |b| b.1);
            if cfg.patience > 0 && epoch - best_epoch >= cfg.patience {
                report.stopped_early = epoch < cfg.max_epochs;
                break;
            }
        }
    }
    if let Some((_, epoch, weights)) = best {
        *net = weights;
        report.best_epoch = epoch;
    }
    Ok(report)
}

/// The samples in an order whose first ones are the validation split,
/// and how many those are: a seeded shuffle of the samples and `n_val`,
/// or with `groups` a seeded shuffle of the groups, each group's samples
/// together, and the first group boundary at or after `n_val` (short of
/// all samples, so that something is left to train on).
fn validation_order(
    n: usize,
    groups: &[usize],
    n_val: usize,
    rng: &mut ChaCha8Rng,
) -> (Vec<usize>, usize) {
    if groups.is_empty() || n_val == 0 {
        let mut order: Vec<usize> = (0..n).collect();
        order.shuffle(rng);
        return (order, n_val);
    }
    let mut members: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for (i, &g) in groups.iter().enumerate() {
        members.entry(g).or_default().push(i);
    }
    let mut keys: Vec<usize> = members.keys().copied().collect();
    keys.shuffle(rng);
    let mut order = Vec::with_capacity(n);
    let mut cut = None;
    for k in keys {
        order.extend(&members[&k]);
        if cut.is_none() && order.len() >= n_val && order.len() < n {
            cut = Some(order.len());
        }
    }
    (order, cut.unwrap_or(n_val))
}

/// One mini-batch update (forward, backward, Adam); returns the batch's
/// mean loss before the update. `x` is `batch x steps x dim`.
pub fn train_step(
    net: &mut Net,
    adam: &mut Adam,
    x: &[f32],
    y: &[u32],
    batch: usize,
) -> Result<f64, NnError> {
    net.validate()?;
    net.check_input(x, batch)?;
    check_labels(net, y, batch)?;
    Ok(step_unchecked(net, adam, x, y, batch, Masks::default()))
}

fn step_unchecked(
    net: &mut Net,
    adam: &mut Adam,
    x: &[f32],
    y: &[u32],
    batch: usize,
    masks: Masks,
) -> f64 {
    let tape = Tape::forward_pooled(net, x, batch, masks, &mut adam.pool);
    let loss = tape.loss(y, net.classes);
    tape.backward_into(net, y, &mut adam.grads, &mut adam.pool);
    tape.recycle(&mut adam.pool);
    adam.step(net);
    loss
}

/// Mean loss and accuracy over the samples `idx`, in chunks of `batch`.
fn evaluate(net: &Net, data: &dyn Samples, idx: &[usize], batch: usize) -> (f32, f32) {
    let (mut xb, mut yb) = (Vec::new(), Vec::new());
    let (mut loss, mut hits) = (0.0f64, 0usize);
    let mut pool = Pool::default();
    for chunk in idx.chunks(batch) {
        gather(data, chunk, &mut xb, &mut yb);
        let tape = Tape::forward_pooled(net, &xb, chunk.len(), Masks::default(), &mut pool);
        loss += tape.loss(&yb, net.classes) * chunk.len() as f64;
        hits += tape
            .probs()
            .chunks_exact(net.classes)
            .zip(&yb)
            .filter(|(p, y)| argmax(p) == **y as usize)
            .count();
        tape.recycle(&mut pool);
    }
    let n = idx.len().max(1) as f64;
    ((loss / n) as f32, (hits as f64 / n) as f32)
}

fn check_config(cfg: &TrainConfig) -> Result<(), NnError> {
    let ok = cfg.lr.is_finite()
        && cfg.lr > 0.0
        && cfg.batch > 0
        && cfg.max_epochs > 0
        && (0.0..1.0).contains(&cfg.val_share)
        && cfg.dropout.is_valid();
    if ok {
        Ok(())
    } else {
        Err(NnError::Config(format!(
            "need lr > 0, batch > 0, max_epochs > 0, 0 <= val_share < 1, dropout rates in [0, 1); got {cfg:?}"
        )))
    }
}

fn check_labels(net: &Net, y: &[u32], batch: usize) -> Result<(), NnError> {
    if y.len() != batch {
        return Err(NnError::Shape {
            what: "labels",
            expected: batch,
            got: y.len(),
        });
    }
    match y.iter().find(|c| **c as usize >= net.classes) {
        Some(c) => Err(NnError::Label {
            label: *c,
            classes: net.classes,
        }),
        None => Ok(()),
    }
}

fn check_dataset(net: &Net, data: &dyn Samples) -> Result<(), NnError> {
    net.validate()?;
    if data.is_empty() {
        return Err(NnError::Empty);
    }
    if data.steps() != net.steps || data.dim() != net.input_dim {
        return Err(NnError::Config(format!(
            "data has {} steps of {} dims, the net takes {} of {}",
            data.steps(),
            data.dim(),
            net.steps,
            net.input_dim
        )));
    }
    data.check()?;
    let groups = data.groups();
    if !groups.is_empty() && groups.len() != data.len() {
        return Err(NnError::Shape {
            what: "groups",
            expected: data.len(),
            got: groups.len(),
        });
    }
    check_labels(net, data.labels(), data.len())
}

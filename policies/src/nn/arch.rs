//! The three predictor networks of thesis table 3.1 (DNN-1, DNN-3,
//! DNN-3-AM): their parameters, construction and inference.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::NnError;
use super::grads::Tape;
use super::layers::{Activation, Dense};

/// Which network of the thesis' comparison (ch. 3.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Arch {
    /// A feed-forward net over the most recent step only (the last of the
    /// `steps` in each sample, so all three nets train on one data set).
    Dnn1,
    /// A feed-forward net over the concatenation of all steps.
    Dnn3,
    /// Per step `h_t = DNN(x_t)` (shared weights), attention
    /// `a = softmax_t(tanh(w . h_t + b))`, `p = g(sum_t a_t h_t)`
    /// (Raffel & Ellis 2015, thesis eq. 3.4.1-3.4.2), or by default
    /// `p = g([sum_t a_t h_t ; h_{t-1}])` ([`NetConfig::context_with_last`]).
    Dnn3Am,
}

/// Layer sizes. The thesis gives none, so the defaults are chosen to make
/// the three nets equally deep: every net is `trunk` then `head`; DNN-3-AM
/// pools the per-step trunk outputs with attention in between.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NetConfig {
    /// Trunk hidden layers (for DNN-3-AM, the per-step encoder; its last size
    /// is the width of `h_t`).
    pub hidden: Vec<usize>,
    /// Hidden layers of the classifier after the trunk (`g` in eq. 3.4.2),
    /// before the output layer.
    pub head_hidden: Vec<usize>,
    /// Nonlinearity after every hidden layer.
    pub activation: Activation,
    /// DNN-3-AM only: feed the classifier `[sum_t a_t h_t ; h_{t-1}]`
    /// instead of the context vector alone. The convex combination of
    /// eq. 3.4.2 cannot tell which step said what and, with `tanh`-bounded
    /// scores over three steps, never puts more than 0.79 on one step, so it
    /// sees less of the latest step than DNN-1 does; concatenating the last
    /// hidden state (a common variant, e.g. Luong et al. 2015's attentional
    /// hidden state) gives it DNN-1's input plus the attended history.
    #[serde(default)]
    pub context_with_last: bool,
}

impl Default for NetConfig {
    fn default() -> Self {
        NetConfig {
            hidden: vec![256],
            head_hidden: vec![256],
            activation: Activation::Relu,
            context_with_last: true,
        }
    }
}

/// A network with its parameters; serializable into a model bundle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Net {
    /// Which of the three networks.
    pub arch: Arch,
    /// Width of one step's joint state vector.
    pub input_dim: usize,
    /// Steps in each input sample (DNN-1 reads only the last).
    pub steps: usize,
    /// Output classes (the robot action space's size).
    pub classes: usize,
    /// Nonlinearity after every hidden layer.
    pub activation: Activation,
    /// Hidden layers, applied to each step (DNN-3-AM, shared weights), the
    /// last step (DNN-1) or all steps concatenated (DNN-3).
    pub trunk: Vec<Dense>,
    /// The attention scorer `w . h_t + b` (DNN-3-AM only): `hidden x 1`.
    pub attention: Option<Dense>,
    /// The classifier reads the last step's hidden state beside the context
    /// vector ([`NetConfig::context_with_last`]; DNN-3-AM only).
    #[serde(default)]
    pub context_with_last: bool,
    /// Classifier layers; the last one outputs `classes` logits.
    pub head: Vec<Dense>,
}

/// Class probabilities (`batch x classes`, row-major) and, for DNN-3-AM,
/// the attention over the steps (`batch x steps`).
#[derive(Clone, Debug, PartialEq)]
pub struct Forward {
    /// Row-major `batch x classes`; each row sums to 1.
    pub probs: Vec<f32>,
    /// Row-major `batch x steps`, oldest step first; `None` for the nets without attention.
    pub attention: Option<Vec<f32>>,
}

impl Net {
    /// A freshly Glorot-initialized net.
    pub fn new(
        arch: Arch,
        input_dim: usize,
        steps: usize,
        classes: usize,
        cfg: &NetConfig,
        rng: &mut impl Rng,
    ) -> Result<Net, NnError> {
        if input_dim == 0 || steps == 0 || classes == 0 {
            return Err(NnError::Config(format!(
                "input_dim {input_dim}, steps {steps} and classes {classes} must all be > 0"
            )));
        }
        if cfg.hidden.iter().chain(&cfg.head_hidden).any(|s| *s == 0) {
            return Err(NnError::Config("a hidden layer of size 0".into()));
        }
        let trunk_in = match arch {
            Arch::Dnn1 | Arch::Dnn3Am => input_dim,
            Arch::Dnn3 => input_dim * steps,
        };
        let mut width = trunk_in;
        let mut trunk = Vec::new();
        for &size in &cfg.hidden {
            trunk.push(Dense::glorot(width, size, rng));
            width = size;
        }
        let attention = (arch == Arch::Dnn3Am).then(|| Dense::glorot(width, 1, rng));
        let context_with_last = arch == Arch::Dnn3Am && cfg.context_with_last;
        if context_with_last {
            width *= 2;
        }
        let mut head = Vec::new();
        for &size in cfg.head_hidden.iter().chain([&classes]) {
            head.push(Dense::glorot(width, size, rng));
            width = size;
        }
        Ok(Net {
            arch,
            input_dim,
            steps,
            classes,
            activation: cfg.activation,
            trunk,
            attention,
            context_with_last,
            head,
        })
    }

    /// Width of the trunk's input rows.
    pub(crate) fn trunk_input(&self) -> usize {
        match self.arch {
            Arch::Dnn1 | Arch::Dnn3Am => self.input_dim,
            Arch::Dnn3 => self.input_dim * self.steps,
        }
    }

    /// Rows the trunk runs on for `batch` samples: one per step for
    /// DNN-3-AM (shared weights), one per sample otherwise.
    pub(crate) fn trunk_rows(&self, batch: usize) -> usize {
        if self.arch == Arch::Dnn3Am {
            batch * self.steps
        } else {
            batch
        }
    }

    /// Checks that the layers chain (a deserialized net may not): every
    /// later indexing relies on it.
    pub fn validate(&self) -> Result<(), NnError> {
        let bad = |why: String| Err(NnError::Config(why));
        if self.input_dim == 0 || self.steps == 0 || self.classes == 0 {
            return bad("zero input_dim, steps or classes".into());
        }
        if self.context_with_last && self.arch != Arch::Dnn3Am {
            return bad("only DNN-3-AM has a context vector to extend".into());
        }
        let mut width = self.trunk_input();
        for (i, d) in self.trunk.iter().chain(&self.head).enumerate() {
            if i == self.trunk.len() && self.context_with_last {
                width *= 2;
            }
            if !d.is_consistent() || d.input != width {
                return bad(format!(
                    "layer {i} does not take {width} inputs or is malformed"
                ));
            }
            width = d.output;
        }
        if width != self.classes || self.head.is_empty() {
            return bad(format!(
                "the output layer gives {width} values, not {}",
                self.classes
            ));
        }
        let hidden = self.trunk.last().map_or(self.trunk_input(), |d| d.output);
        match (&self.attention, self.arch) {
            (Some(a), Arch::Dnn3Am) if a.is_consistent() && a.input == hidden && a.output == 1 => {
                Ok(())
            }
            (None, Arch::Dnn1 | Arch::Dnn3) => Ok(()),
            _ => bad("attention layer missing, extra or malformed".into()),
        }
    }

    /// Checks `x` is `batch x steps x input_dim` and finite.
    pub(crate) fn check_input(&self, x: &[f32], batch: usize) -> Result<(), NnError> {
        check_input(x, batch, self.steps, self.input_dim)
    }

    /// Class probabilities for `batch` samples laid out `batch x steps x
    /// input_dim`; a NaN or wrongly sized input is an error, not a NaN answer.
    pub fn forward(&self, x: &[f32], batch: usize) -> Result<Forward, NnError> {
        self.validate()?;
        self.check_input(x, batch)?;
        let tape = Tape::forward(self, x, batch);
        Ok(Forward {
            probs: tape.probs().to_vec(),
            attention: tape.alpha.clone(),
        })
    }

    /// Parameter tensors in a fixed order (trunk, attention, head; `w` then
    /// `b`): the order of gradients and of Adam's moments.
    pub fn tensors(&self) -> Vec<&[f32]> {
        self.layers()
            .flat_map(|d| [d.w.as_slice(), d.b.as_slice()])
            .collect()
    }

    /// The tensors of [`Net::tensors`], in the same order, for the optimizer to update.
    pub fn tensors_mut(&mut self) -> Vec<&mut Vec<f32>> {
        let Net {
            trunk,
            attention,
            head,
            ..
        } = self;
        trunk
            .iter_mut()
            .chain(attention.iter_mut())
            .chain(head.iter_mut())
            .flat_map(|d| [&mut d.w, &mut d.b])
            .collect()
    }

    /// Names matching [`Net::tensors`], for messages.
    pub fn tensor_names(&self) -> Vec<String> {
        let mut names = Vec::new();
        for (i, _) in self.trunk.iter().enumerate() {
            names.extend([format!("trunk{i}.w"), format!("trunk{i}.b")]);
        }
        if self.attention.is_some() {
            names.extend(["attention.w".to_string(), "attention.b".to_string()]);
        }
        for (i, _) in self.head.iter().enumerate() {
            names.extend([format!("head{i}.w"), format!("head{i}.b")]);
        }
        names
    }

    fn layers(&self) -> impl Iterator<Item = &Dense> {
        self.trunk
            .iter()
            .chain(self.attention.iter())
            .chain(self.head.iter())
    }

    /// Number of trainable scalars.
    pub fn parameter_count(&self) -> usize {
        self.tensors().iter().map(|t| t.len()).sum()
    }
}

/// Checks `x` is `batch x steps x dim` and finite: the one input rule of
/// the training net and of its ONNX runtime.
pub(crate) fn check_input(
    x: &[f32],
    batch: usize,
    steps: usize,
    dim: usize,
) -> Result<(), NnError> {
    let want = batch * steps * dim;
    if x.len() != want {
        return Err(NnError::Shape {
            what: "input",
            expected: want,
            got: x.len(),
        });
    }
    // Without an exit at every value, so the scan vectorizes: it reads
    // every input of every training step.
    let non_finite = |c: &[f32]| c.iter().fold(false, |bad, v| bad | !v.is_finite());
    if x.chunks(4096).any(non_finite) {
        return Err(NnError::NonFinite("input"));
    }
    Ok(())
}

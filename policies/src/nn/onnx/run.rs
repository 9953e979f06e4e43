//! Runs an exported net through tract: what the edge does for every
//! decision.
//!
//! The batch dimension stays symbolic in one optimized plan, which serves
//! offline evaluation (any batch). A live decision (batch 1) runs a second
//! plan optimized for exactly that shape, through one kept run state, so
//! the edge's hot path resolves no symbols and sets up no state per call.

use std::sync::Mutex;

use prost::Message;
use tract_onnx::pb::{ModelProto, ValueInfoProto, tensor_shape_proto::dimension, type_proto};
use tract_onnx::prelude::*;

use super::export::{ATTENTION, INPUT, PROBS};
use crate::nn::NnError;

/// A loaded, optimized model and the shape it expects.
#[derive(Clone)]
pub struct OnnxPredictor {
    plan: Arc<TypedRunnableModel>,
    /// The model with batch fixed at 1.
    single: Arc<TypedRunnableModel>,
    /// A run state of `single`, kept between decisions; shared by clones
    /// (one that finds it busy runs a fresh state instead of waiting).
    state: Arc<Mutex<Option<TypedSimpleState>>>,
    steps: usize,
    dim: usize,
    classes: usize,
    has_attention: bool,
}

fn onnx_err(e: impl std::fmt::Display) -> NnError {
    NnError::Onnx(e.to_string())
}

/// Fixed dimensions of a float tensor declaration (`None` for a symbolic
/// one), or an error naming what is missing.
fn dims(v: &ValueInfoProto) -> Result<Vec<Option<usize>>, NnError> {
    let shape = match v.r#type.as_ref().and_then(|t| t.value.as_ref()) {
        Some(type_proto::Value::TensorType(t)) => t.shape.as_ref(),
        None => None,
    };
    let shape = shape.ok_or_else(|| onnx_err(format!("`{}` has no tensor shape", v.name)))?;
    Ok(shape
        .dim
        .iter()
        .map(|d| match d.value {
            Some(dimension::Value::DimValue(n)) if n > 0 => Some(n as usize),
            _ => None,
        })
        .collect())
}

impl OnnxPredictor {
    /// Parses, checks and optimizes a model written by [`super::export`].
    /// Anything else (garbage bytes, another graph contract) is an
    /// [`NnError::Onnx`].
    pub fn load(bytes: &[u8]) -> Result<OnnxPredictor, NnError> {
        let proto = ModelProto::decode(bytes).map_err(onnx_err)?;
        let graph = proto.graph.as_ref().ok_or_else(|| onnx_err("no graph"))?;
        let input = match graph.input.as_slice() {
            [one] if one.name == INPUT => one,
            _ => return Err(onnx_err(format!("expected the single input `{INPUT}`"))),
        };
        let (steps, dim) = match dims(input)?.as_slice() {
            [None, Some(s), Some(d)] => (*s, *d),
            other => {
                return Err(onnx_err(format!(
                    "input shape {other:?} is not [batch, steps, dim]"
                )));
            }
        };
        let names: Vec<&str> = graph.output.iter().map(|o| o.name.as_str()).collect();
        let has_attention = match names.as_slice() {
            [PROBS] => false,
            [PROBS, ATTENTION] => true,
            _ => {
                return Err(onnx_err(format!(
                    "outputs {names:?} are not [{PROBS}, {ATTENTION}?]"
                )));
            }
        };
        let classes = match dims(&graph.output[0])?.as_slice() {
            [None, Some(c)] => *c,
            other => {
                return Err(onnx_err(format!(
                    "probs shape {other:?} is not [batch, classes]"
                )));
            }
        };
        let model = tract_onnx::onnx()
            .model_for_proto_model(&proto)
            .map_err(onnx_err)?;
        let plan = model
            .clone()
            .into_optimized()
            .and_then(|m| m.into_runnable())
            .map_err(onnx_err)?;
        let single = model
            .with_input_fact(0, f32::fact([1, steps, dim]).into())
            .and_then(|m| m.into_optimized())
            .and_then(|m| m.into_runnable())
            .map_err(onnx_err)?;
        Ok(OnnxPredictor {
            plan,
            single,
            state: Arc::new(Mutex::new(None)),
            steps,
            dim,
            classes,
            has_attention,
        })
    }

    /// History steps the graph takes per sample.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Width of one step's joint state vector.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Output classes.
    pub fn classes(&self) -> usize {
        self.classes
    }

    /// Probabilities (`batch x classes`) and, for DNN-3-AM, the attention
    /// (`batch x steps`) for `x` laid out `batch x steps x dim`.
    pub fn predict(
        &self,
        x: &[f32],
        batch: usize,
    ) -> Result<(Vec<f32>, Option<Vec<f32>>), NnError> {
        crate::nn::arch::check_input(x, batch, self.steps, self.dim)?;
        if batch == 0 {
            return Ok((Vec::new(), self.has_attention.then(Vec::new)));
        }
        let input = Tensor::from_shape(&[batch, self.steps, self.dim], x).map_err(onnx_err)?;
        self.run(input, batch)
    }

    /// One decision whose input `fill` writes in place (`steps x dim`,
    /// zeroed first): the encoder writes straight into the model's input
    /// tensor, with no vector in between.
    pub fn predict_one_with(
        &self,
        fill: impl FnOnce(&mut [f32]),
    ) -> Result<(Vec<f32>, Option<Vec<f32>>), NnError> {
        let mut input = Tensor::zero::<f32>(&[1, self.steps, self.dim]).map_err(onnx_err)?;
        {
            let mut view = input.try_as_plain_ram_mut().map_err(onnx_err)?;
            fill(view.as_slice_mut::<f32>().map_err(onnx_err)?);
        }
        self.run(input, 1)
    }

    fn run(&self, input: Tensor, batch: usize) -> Result<(Vec<f32>, Option<Vec<f32>>), NnError> {
        let out = if batch == 1 {
            self.run_single(input)?
        } else {
            self.plan.run(tvec!(input.into())).map_err(onnx_err)?
        };
        let read = |i: usize, len: usize| -> Result<Vec<f32>, NnError> {
            let t = out
                .get(i)
                .ok_or_else(|| onnx_err(format!("missing output {i}")))?;
            let v = t
                .try_as_plain_ram()
                .and_then(|p| p.as_slice::<f32>().map(|s| s.to_vec()));
            let v = v.map_err(onnx_err)?;
            if v.len() != len {
                return Err(NnError::Shape {
                    what: "model output",
                    expected: len,
                    got: v.len(),
                });
            }
            Ok(v)
        };
        let probs = read(0, batch * self.classes)?;
        let attention = if self.has_attention {
            Some(read(1, batch * self.steps)?)
        } else {
            None
        };
        Ok((probs, attention))
    }

    fn run_single(&self, input: Tensor) -> Result<TVec<TValue>, NnError> {
        let Ok(mut kept) = self.state.try_lock() else {
            return self.single.run(tvec!(input.into())).map_err(onnx_err);
        };
        if kept.is_none() {
            *kept = Some(TypedSimpleState::new(&self.single).map_err(onnx_err)?);
        }
        match kept.as_mut() {
            Some(state) => state.run(tvec!(input.into())).map_err(onnx_err),
            None => self.single.run(tvec!(input.into())).map_err(onnx_err),
        }
    }
}

impl std::fmt::Debug for OnnxPredictor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OnnxPredictor")
            .field("steps", &self.steps)
            .field("dim", &self.dim)
            .field("classes", &self.classes)
            .field("has_attention", &self.has_attention)
            .finish_non_exhaustive()
    }
}

//! Writes a [`Net`] as an ONNX model (opset 13) with tract's own protobuf
//! types, so no second ONNX library is needed.
//!
//! Graph contract (what [`super::OnnxPredictor`] and onnxruntime rely on):
//! input `x: float[batch, steps, dim]` with a symbolic `batch`; outputs
//! `probs: float[batch, classes]` and, for DNN-3-AM, `attention:
//! float[batch, steps]`.

use prost::Message;
use tract_onnx::pb::{
    AttributeProto, GraphProto, ModelProto, NodeProto, OperatorSetIdProto, TensorProto,
    TensorShapeProto, TypeProto, ValueInfoProto, attribute_proto::AttributeType,
    tensor_proto::DataType, tensor_shape_proto::Dimension, tensor_shape_proto::dimension,
    type_proto,
};

use crate::nn::{Arch, Dense, Net};

pub(crate) const INPUT: &str = "x";
pub(crate) const PROBS: &str = "probs";
pub(crate) const ATTENTION: &str = "attention";
const BATCH: &str = "batch";
const OPSET: i64 = 13;

/// The ONNX bytes of `net`.
pub fn export(net: &Net) -> Vec<u8> {
    let mut g = Graph::default();
    let (steps, dim) = (net.steps as i64, net.input_dim as i64);
    let mut cur = match net.arch {
        Arch::Dnn1 => {
            let idx = g.const_i64("last_step", &[], &[steps - 1]);
            let out = g.fresh("x_last");
            g.node("Gather", &[INPUT, &idx], &out, vec![attr_int("axis", 1)]);
            out
        }
        Arch::Dnn3 => g.reshape(INPUT, &[-1, steps * dim]),
        Arch::Dnn3Am => g.reshape(INPUT, &[-1, dim]),
    };
    for (i, layer) in net.trunk.iter().enumerate() {
        cur = g.dense(&format!("trunk{i}"), layer, &cur);
        cur = g.unary(net.activation.onnx_op(), &cur);
    }
    let mut outputs = vec![];
    if let Some(att) = &net.attention {
        let width = att.input as i64;
        let score = g.dense("attention", att, &cur);
        let score = g.unary("Tanh", &score);
        let score = g.reshape(&score, &[-1, steps]);
        g.node("Softmax", &[&score], ATTENTION, vec![attr_int("axis", 1)]);
        outputs.push(value_info(ATTENTION, &[None, Some(steps)]));
        let a3 = g.reshape(ATTENTION, &[-1, 1, steps]);
        let h3 = g.reshape(&cur, &[-1, steps, width]);
        let pooled = g.fresh("pooled");
        g.node("MatMul", &[&a3, &h3], &pooled, vec![]);
        cur = g.reshape(&pooled, &[-1, width]);
        if net.context_with_last {
            let idx = g.const_i64("last_step", &[], &[steps - 1]);
            let last = g.fresh("h_last");
            g.node("Gather", &[&h3, &idx], &last, vec![attr_int("axis", 1)]);
            let joined = g.fresh("context_last");
            g.node("Concat", &[&cur, &last], &joined, vec![attr_int("axis", 1)]);
            cur = joined;
        }
    }
    let last = net.head.len().saturating_sub(1);
    for (i, layer) in net.head.iter().enumerate() {
        cur = g.dense(&format!("head{i}"), layer, &cur);
        if i < last {
            cur = g.unary(net.activation.onnx_op(), &cur);
        }
    }
    g.node("Softmax", &[&cur], PROBS, vec![attr_int("axis", 1)]);
    outputs.insert(0, value_info(PROBS, &[None, Some(net.classes as i64)]));

    let graph = GraphProto {
        name: format!("{:?}", net.arch),
        node: g.nodes,
        initializer: g.init,
        input: vec![value_info(INPUT, &[None, Some(steps), Some(dim)])],
        output: outputs,
        ..Default::default()
    };
    let model = ModelProto {
        ir_version: 7,
        opset_import: vec![OperatorSetIdProto {
            domain: String::new(),
            version: OPSET,
        }],
        producer_name: "hri-policies".into(),
        producer_version: env!("CARGO_PKG_VERSION").into(),
        graph: Some(graph),
        ..Default::default()
    };
    model.encode_to_vec()
}

#[derive(Default)]
struct Graph {
    nodes: Vec<NodeProto>,
    init: Vec<TensorProto>,
    counter: usize,
}

impl Graph {
    fn fresh(&mut self, stem: &str) -> String {
        self.counter += 1;
        format!("{stem}_{}", self.counter)
    }

    fn node(&mut self, op: &str, inputs: &[&str], output: &str, attribute: Vec<AttributeProto>) {
        self.nodes.push(NodeProto {
            name: format!("{op}_{}", self.nodes.len()),
            op_type: op.into(),
            input: inputs.iter().map(|s| s.to_string()).collect(),
            output: vec![output.into()],
            attribute,
            ..Default::default()
        });
    }

    fn unary(&mut self, op: &str, input: &str) -> String {
        let out = self.fresh(&op.to_lowercase());
        self.node(op, &[input], &out, vec![]);
        out
    }

    fn reshape(&mut self, input: &str, shape: &[i64]) -> String {
        let shape = self.const_i64("shape", &[shape.len() as i64], shape);
        let out = self.fresh("reshaped");
        self.node("Reshape", &[input, &shape], &out, vec![]);
        out
    }

    /// `Gemm(x, w, b)`: our `w` is already `input x output`.
    fn dense(&mut self, name: &str, layer: &Dense, input: &str) -> String {
        let (w, b) = (format!("{name}.w"), format!("{name}.b"));
        self.init.push(f32_tensor(
            &w,
            &[layer.input as i64, layer.output as i64],
            &layer.w,
        ));
        self.init
            .push(f32_tensor(&b, &[layer.output as i64], &layer.b));
        let out = self.fresh(name);
        self.node("Gemm", &[input, &w, &b], &out, vec![]);
        out
    }

    fn const_i64(&mut self, stem: &str, dims: &[i64], values: &[i64]) -> String {
        let name = self.fresh(stem);
        self.init.push(TensorProto {
            name: name.clone(),
            dims: dims.to_vec(),
            data_type: DataType::Int64 as i32,
            raw_data: values.iter().flat_map(|v| v.to_le_bytes()).collect(),
            ..Default::default()
        });
        name
    }
}

fn f32_tensor(name: &str, dims: &[i64], values: &[f32]) -> TensorProto {
    TensorProto {
        name: name.into(),
        dims: dims.to_vec(),
        data_type: DataType::Float as i32,
        raw_data: values.iter().flat_map(|v| v.to_le_bytes()).collect(),
        ..Default::default()
    }
}

fn attr_int(name: &str, i: i64) -> AttributeProto {
    AttributeProto {
        name: name.into(),
        r#type: AttributeType::Int as i32,
        i,
        ..Default::default()
    }
}

/// A float tensor's declaration; `None` dimensions are the symbolic batch.
fn value_info(name: &str, dims: &[Option<i64>]) -> ValueInfoProto {
    let dim = dims
        .iter()
        .map(|d| Dimension {
            denotation: String::new(),
            value: Some(match d {
                Some(v) => dimension::Value::DimValue(*v),
                None => dimension::Value::DimParam(BATCH.into()),
            }),
        })
        .collect();
    ValueInfoProto {
        name: name.into(),
        r#type: Some(TypeProto {
            denotation: String::new(),
            value: Some(type_proto::Value::TensorType(type_proto::Tensor {
                elem_type: DataType::Float as i32,
                shape: Some(TensorShapeProto { dim }),
            })),
        }),
        doc_string: String::new(),
    }
}

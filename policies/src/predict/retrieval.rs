//! Retrieval: the training decision point nearest to the customer's
//! context, whose clerk's next action is replayed as it was said (no
//! cluster, no typical utterance).
//!
//! Unlike `nn` (ch. 2.5.1's "without abstraction", raw vectors with
//! Euclidean distance), the context is compared slot by slot: the
//! customer's words (LSA), their keywords, the spatial state (both
//! participants' positions, the formation), what kind of step it is, and
//! the session's memory of what was said. Each slot is scaled to unit
//! length before the distance, so that no slot outweighs another because
//! it has more dimensions or larger values (raw, the memory's multi-hot
//! outweighed the utterance, which is why `nn` goes without memory), and
//! an empty slot (no words at a yield) is no evidence either way.

use std::ops::Range;

use hri_shared::record::FormationKind;
use serde::{Deserialize, Serialize};

use super::Encoder;
use super::model::KnnResponse;
use crate::knn::KdTree;

/// The slots of a step vector that are compared, and the index over the
/// training contexts in that space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Retrieval {
    /// Ranges of the step vector (the decision step), each one slot.
    slots: Vec<Range<usize>>,
    tree: KdTree,
    responses: Vec<KnnResponse>,
}

impl Retrieval {
    /// Indexes the decision steps `x` (`dim` values each, encoded by
    /// `encoder`) with the clerk's response at each.
    pub fn fit(x: &[f32], dim: usize, encoder: &Encoder, responses: Vec<KnnResponse>) -> Self {
        let slots = slots(encoder);
        let n = x.len() / dim.max(1);
        let width: usize = slots.iter().map(|r| r.len()).sum();
        let mut points = Vec::with_capacity(n * width);
        for i in 0..n {
            points.extend(project(&slots, &x[i * dim..(i + 1) * dim]));
        }
        Self {
            tree: KdTree::build(&points, width.max(1)),
            slots,
            responses,
        }
    }

    /// The response of the training context nearest to the encoded
    /// decision step `x`; `None` without training contexts.
    pub fn nearest(&self, x: &[f32]) -> Option<&KnnResponse> {
        let q = project(&self.slots, x);
        let (i, _) = self.tree.nearest(&q)?;
        self.responses.get(i)
    }
}

/// The compared slots of the encoder's step layout (see `encoder.rs`):
/// customer LSA, keywords, spatial state (customer and clerk positions,
/// formation; the target formation is a clerk step's and empty at a
/// customer's), flags, memory. The clerk's LSA is left out: the decision
/// step is the customer's (or a yield), where it is empty.
fn slots(encoder: &Encoder) -> Vec<Range<usize>> {
    let (dc, dk, dw) = (
        encoder.customer_text().dim(),
        encoder.clerk_text().dim(),
        encoder.keywords().dim(),
    );
    let l = encoder.landmarks().len();
    let kinds = FormationKind::ALL.len();
    let spatial0 = dc + dk + dw;
    let flags0 = spatial0 + 6 * l + 2 * (kinds + l);
    let memory0 = encoder.dim() - encoder.memory_width();
    let mut out = vec![0..dc, dc + dk..spatial0, spatial0..flags0, flags0..memory0];
    if memory0 < encoder.dim() {
        out.push(memory0..encoder.dim());
    }
    out
}

/// The slots of `x`, each scaled to unit length (a zero slot stays zero),
/// concatenated. Values outside `x` or not finite read as 0.
fn project(slots: &[Range<usize>], x: &[f32]) -> Vec<f32> {
    let mut out = Vec::new();
    for r in slots {
        let start = out.len();
        out.extend(r.clone().map(|d| {
            let v = x.get(d).copied().unwrap_or(0.0);
            if v.is_finite() { v } else { 0.0 }
        }));
        let norm = out[start..].iter().map(|v| v * v).sum::<f32>().sqrt();
        if norm > 0.0 {
            out[start..].iter_mut().for_each(|v| *v /= norm);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::project;

    #[test]
    fn every_slot_counts_as_one_whatever_its_width_or_scale() {
        // Slot 0: 1 dimension; slot 1: 4 dimensions with large values.
        let slots = vec![0..1, 1..5];
        let p = project(&slots, &[0.2, 30.0, 0.0, 40.0, 0.0]);
        assert_eq!(p, vec![1.0, 0.6, 0.0, 0.8, 0.0]);
        // An empty slot stays empty; a short or broken input reads as 0.
        assert_eq!(project(&slots, &[0.0, f32::NAN]), vec![0.0; 5]);
    }
}

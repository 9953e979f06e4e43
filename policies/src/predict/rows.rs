//! The predictor's training inputs in compact form. A decision point's
//! input is its last `steps` history steps, and neighbouring points share
//! most of them, so the dense matrix (`points x steps x dim` f32) holds
//! every step up to `steps` times, each mostly zeros: at 20,000 visits it
//! is several GB. Here each step of each visit is encoded once and kept as
//! its runs of non-zero values (the utterance and keyword vectors are one
//! run each, the one-hot slots a value each), and a point keeps only the
//! ids of its steps and the clusters of its session memory. A row written
//! out is bit for bit the row the dense matrix held, so training on either
//! gives the same weights.

use hri_shared::record::Session;

use super::Encoder;
use super::fit::{Example, memory_horizon, step_input};
use super::memory::{Memory, Said};
use super::space::target_formation;
use crate::actions::{HISTORY, Step};
use crate::nn::{NnError, Samples};

/// Every decision point's input, each history step stored once.
pub(super) struct StepRows {
    dim: usize,
    steps: usize,
    /// Where the session-memory slot starts in a step's vector.
    memory0: usize,
    /// (first index, length) of each run of non-zero values.
    runs: Vec<(u32, u32)>,
    /// The runs' values, in order.
    values: Vec<f32>,
    /// Per stored step, its first run and first value (one past the end last).
    step_at: Vec<(usize, usize)>,
    /// Per point, the ids of its `steps` steps, oldest first.
    refs: Vec<u32>,
    /// Per point, its memory's clusters (`memory_at` delimits them).
    memory: Vec<u32>,
    memory_at: Vec<usize>,
    labels: Vec<u32>,
    groups: Vec<usize>,
}

impl StepRows {
    /// No points yet: the compact twin of the dense
    /// `[example][step][dim]` matrix with the memory in the last step,
    /// filled one session at a time ([`Self::push_session`]) so the fit
    /// never holds every session to encode them.
    pub(super) fn new(encoder: &Encoder, steps: usize) -> Self {
        let dim = encoder.dim();
        let mut rows = StepRows {
            dim,
            steps,
            memory0: dim - encoder.memory_width(),
            runs: Vec::new(),
            values: Vec::new(),
            step_at: vec![(0, 0)],
            refs: Vec::new(),
            memory: Vec::new(),
            memory_at: vec![0],
            labels: Vec::new(),
            groups: Vec::new(),
        };
        let mut buf = vec![0f32; dim];
        // Step 0 is the padding before a visit's first step.
        encoder.encode(super::encoder::StepInput::Pad, &mut buf);
        rows.push_step(&buf);
        rows
    }

    /// Appends session `si`'s steps (`st`, each encoded once) and its
    /// decision points (`examples`, in order), each point's memory being
    /// what the clerk side said before it (`cluster_of`).
    pub(super) fn push_session(
        &mut self,
        session: &Session,
        si: usize,
        st: &[Step],
        examples: &[Example],
        encoder: &Encoder,
        cluster_of: &std::collections::BTreeMap<(usize, usize), u32>,
    ) {
        let mut buf = vec![0f32; self.dim];
        // The first stored id of this session's steps.
        let first = self.step_at.len() - 1;
        for k in 0..st.len() {
            encoder.encode(step_input(session, st, k), &mut buf);
            self.push_step(&buf);
        }
        if examples.is_empty() {
            return;
        }
        let said: Vec<Option<Said>> = (0..session.actions.len())
            .map(|ai| {
                let c = cluster_of.get(&(si, ai))?;
                Some((*c, target_formation(session, ai).target))
            })
            .collect();
        for e in examples {
            for h in &e.dp.history[HISTORY - self.steps..] {
                self.refs.push(h.map_or(0, |k| (first + k) as u32));
            }
            let memory = Memory::before(&said, memory_horizon(st, &e.dp));
            self.memory.extend(memory.clusters());
            self.memory_at.push(self.memory.len());
            self.groups.push(si);
        }
    }

    /// Sets the points' classes once the action space is known, and
    /// gives back the room the growing buffers kept spare.
    pub(super) fn finish(&mut self, labels: Vec<u32>) {
        debug_assert_eq!(labels.len(), self.groups.len());
        self.labels = labels;
        self.runs.shrink_to_fit();
        self.values.shrink_to_fit();
        self.step_at.shrink_to_fit();
        self.refs.shrink_to_fit();
        self.memory.shrink_to_fit();
        self.memory_at.shrink_to_fit();
    }

    /// Stores one step's vector as its runs of values that are not +0.0
    /// (a -0.0 is kept, so the row comes back bit for bit).
    fn push_step(&mut self, v: &[f32]) {
        let mut i = 0;
        while i < v.len() {
            if v[i].to_bits() == 0 {
                i += 1;
                continue;
            }
            let start = i;
            while i < v.len() && v[i].to_bits() != 0 {
                i += 1;
            }
            self.runs.push((start as u32, (i - start) as u32));
            self.values.extend_from_slice(&v[start..i]);
        }
        self.step_at.push((self.runs.len(), self.values.len()));
    }

    /// Floats of one point's input.
    pub(super) fn width(&self) -> usize {
        self.steps * self.dim
    }

    /// Writes point `n`'s input (`width()` values) into `out`.
    pub(super) fn row(&self, n: usize, out: &mut [f32]) {
        out.fill(0.0);
        for k in 0..self.steps {
            let step = &mut out[k * self.dim..(k + 1) * self.dim];
            let id = self.refs[n * self.steps + k] as usize;
            let (r0, mut v) = self.step_at[id];
            let (r1, _) = self.step_at[id + 1];
            for &(start, len) in &self.runs[r0..r1] {
                let (start, len) = (start as usize, len as usize);
                step[start..start + len].copy_from_slice(&self.values[v..v + len]);
                v += len;
            }
            if k + 1 == self.steps {
                for &c in &self.memory[self.memory_at[n]..self.memory_at[n + 1]] {
                    if let Some(x) = step.get_mut(self.memory0 + c as usize) {
                        *x = 1.0;
                    }
                }
            }
        }
    }

    /// Every point's input, row-major: what the predictors other than
    /// the nets are fitted on.
    pub(super) fn dense(&self) -> Vec<f32> {
        let w = self.width();
        let mut x = vec![0f32; self.labels.len() * w];
        for (n, out) in x.chunks_exact_mut(w.max(1)).enumerate() {
            self.row(n, out);
        }
        x
    }
}

impl Samples for StepRows {
    fn len(&self) -> usize {
        self.labels.len()
    }
    fn steps(&self) -> usize {
        self.steps
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn labels(&self) -> &[u32] {
        &self.labels
    }
    fn groups(&self) -> &[usize] {
        &self.groups
    }
    fn inputs(&self, idx: &[usize], x: &mut Vec<f32>) {
        let w = self.width();
        x.clear();
        x.resize(idx.len() * w, 0.0);
        for (&n, out) in idx.iter().zip(x.chunks_exact_mut(w.max(1))) {
            self.row(n, out);
        }
    }
    fn check(&self) -> Result<(), NnError> {
        // The memory writes ones; the encoder writes only finite values.
        if self.values.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(NnError::NonFinite("input"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two stored steps and two points over them, one remembering
    /// clusters 0 and 2 (and 9, beyond the slot, ignored as the encoder does).
    fn rows() -> (StepRows, [Vec<f32>; 2]) {
        let a = vec![0.5, 0.0, -0.0, 3.0, 0.0, 0.0, 0.0, 0.0];
        let b = vec![0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0];
        let mut r = StepRows {
            dim: 8,
            steps: 2,
            memory0: 5,
            runs: Vec::new(),
            values: Vec::new(),
            step_at: vec![(0, 0)],
            refs: vec![0, 1, 1, 0],
            memory: vec![0, 2, 9],
            memory_at: vec![0, 0, 3],
            labels: vec![1, 2],
            groups: vec![0, 0],
        };
        r.push_step(&a);
        r.push_step(&b);
        let first = [a.clone(), b.clone()].concat();
        let mut second = [b, a].concat();
        second[8 + 5] = 1.0;
        second[8 + 7] = 1.0;
        (r, [first, second])
    }

    #[test]
    fn a_row_comes_back_bit_for_bit() {
        let (r, want) = rows();
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let mut out = vec![7.0; r.width()];
        for (n, w) in want.iter().enumerate() {
            r.row(n, &mut out);
            assert_eq!(bits(&out), bits(w), "point {n}");
        }
        assert_eq!(bits(&r.dense()), bits(&want.concat()));
        let mut x = Vec::new();
        r.inputs(&[1, 0], &mut x);
        assert_eq!(bits(&x), bits(&[want[1].clone(), want[0].clone()].concat()));
    }

    #[test]
    fn zeros_are_not_stored() {
        let (r, _) = rows();
        // -0.0 is a value: 0.5, then -0.0 and 3.0 as one run, then 1, 1, 1.
        assert_eq!(r.runs, [(0, 1), (2, 2), (2, 3)]);
        assert_eq!(r.values.len(), 6);
        assert!(r.check().is_ok());
    }
}

//! Buffers a training step lends out and takes back, so that the next step
//! reuses them: the step's activations and gradients are a few megabytes,
//! and allocating them afresh each step cost more in page faults (the
//! allocator hands large blocks back to the system on free) than its
//! smaller matrix products did.

/// Spare `f32` buffers, handed out last-in first-out: a step asks for its
/// buffers in the same order every time, so each comes back to the same
/// use with its capacity already right.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Pool(Vec<Vec<f32>>);

impl Pool {
    /// A buffer of `len` zeros.
    pub(crate) fn zeroed(&mut self, len: usize) -> Vec<f32> {
        let mut v = self.0.pop().unwrap_or_default();
        v.clear();
        v.resize(len, 0.0);
        v
    }

    /// A buffer of `len` values left from its last use, for a caller that
    /// overwrites every one (saves the zeroing pass).
    pub(crate) fn scratch(&mut self, len: usize) -> Vec<f32> {
        let mut v = self.0.pop().unwrap_or_default();
        v.resize(len, 0.0);
        v
    }

    /// Takes `v` back for a later step.
    pub(crate) fn put(&mut self, v: Vec<f32>) {
        if v.capacity() > 0 {
            self.0.push(v);
        }
    }
}

//! The fleet learner: ingest of session records from every shop into a
//! durable session store (training, the promotion gate and rollout come
//! later and plug into [`learner::Learner`]).
//!
//! Architecture invariant: only `edge` and `fleet` know Zenoh; formats come
//! from `hri-shared`.

pub mod ingest;
pub mod learner;
pub mod net;
pub mod store;

//! What the learner's integration tests share: simulated store-a visits
//! and a fit configuration small enough to train in a second.

use hri_policies::predict::{FitConfig, PredictorKind};
use hri_policies::text::Dim;
use hri_shared::config::StoreLayout;
use hri_shared::record::Session;
use hri_sim::SimParams;

/// `n` human-clerk visits of store-a, seeded.
pub fn sessions(n: u64, seed: u64) -> Vec<Session> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-a.toml"
    );
    let store = StoreLayout::load(path.as_ref()).unwrap();
    hri_sim::human_sessions(&store, &SimParams::default(), n, seed)
}

/// `kind` with tiny text spaces (24-dimensional LSA, 16 for keywords).
#[allow(dead_code)] // not every test binary fits with it
pub fn tiny(kind: PredictorKind) -> FitConfig {
    let mut c = FitConfig::new(kind);
    c.customer_text.dim = Dim::Fixed(24);
    c.clerk_text.dim = Dim::Fixed(24);
    c.keywords.lsa.dim = Dim::Fixed(16);
    c
}

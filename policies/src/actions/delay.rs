//! The delay table of ch. 2.4.4.2: how long the clerk waits before each
//! kind of response, so the robot answers neither too fast nor too slow.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// Mean delay in seconds per robot action class, with the overall mean for
/// a class that never occurred with a measurable delay.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct DelayTable {
    /// Mean delay per class, seconds.
    pub per_class: BTreeMap<u32, f64>,
    /// The mean over every observation, for classes never seen.
    pub fallback: f64,
}

impl DelayTable {
    /// Builds the table from (class, delay) observations; negative and
    /// non-finite delays are dropped (they come from broken clocks, and one
    /// of them would poison a mean).
    pub fn fit(observations: impl IntoIterator<Item = (u32, f64)>) -> Self {
        let mut sums: BTreeMap<u32, (f64, usize)> = BTreeMap::new();
        for (c, d) in observations
            .into_iter()
            .filter(|(_, d)| d.is_finite() && *d >= 0.0)
        {
            let e = sums.entry(c).or_default();
            e.0 += d;
            e.1 += 1;
        }
        let (total, n) = sums
            .values()
            .fold((0.0, 0), |(s, n), (x, k)| (s + x, n + k));
        DelayTable {
            per_class: sums
                .into_iter()
                .map(|(c, (s, k))| (c, s / k as f64))
                .collect(),
            fallback: if n == 0 { 0.0 } else { total / n as f64 },
        }
    }

    /// How long the robot waits before acting as `class` (ch. 3.4's learned delay).
    pub fn delay(&self, class: u32) -> f64 {
        self.per_class.get(&class).copied().unwrap_or(self.fallback)
    }
}

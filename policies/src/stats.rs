//! Small statistics for reports: proportions with a Wilson interval and
//! the chi-squared test of two proportions, as in table 3.1.

/// A share with its 95 % Wilson score interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proportion {
    /// Successes counted.
    pub successes: usize,
    /// Trials counted.
    pub trials: usize,
    /// `successes / trials`; 0 without trials.
    pub share: f64,
    /// Lower end of the 95 % Wilson interval; 0 without trials.
    pub low: f64,
    /// Upper end of the 95 % Wilson interval; 0 without trials.
    pub high: f64,
}

impl Proportion {
    /// The share and its interval (all three 0 when `trials` is 0).
    pub fn new(successes: usize, trials: usize) -> Self {
        if trials == 0 {
            return Self {
                successes,
                trials,
                share: 0.0,
                low: 0.0,
                high: 0.0,
            };
        }
        let z = 1.959_963_984_540_054;
        let n = trials as f64;
        let p = successes as f64 / n;
        let denom = 1.0 + z * z / n;
        let centre = (p + z * z / (2.0 * n)) / denom;
        let half = z * ((p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt()) / denom;
        Self {
            successes,
            trials,
            share: p,
            low: (centre - half).max(0.0),
            high: (centre + half).min(1.0),
        }
    }
}

/// Pearson's chi-squared statistic (no continuity correction) and its
/// p-value for a 2x2 table of successes and failures of two groups.
pub fn chi_squared(a: Proportion, b: Proportion) -> (f64, f64) {
    let table = [
        [a.successes as f64, (a.trials - a.successes) as f64],
        [b.successes as f64, (b.trials - b.successes) as f64],
    ];
    let total: f64 = table.iter().flatten().sum();
    if total == 0.0 {
        return (0.0, 1.0);
    }
    let rows = [table[0][0] + table[0][1], table[1][0] + table[1][1]];
    let cols = [table[0][0] + table[1][0], table[0][1] + table[1][1]];
    let mut x2 = 0.0;
    for r in 0..2 {
        for c in 0..2 {
            let e = rows[r] * cols[c] / total;
            if e > 0.0 {
                x2 += (table[r][c] - e).powi(2) / e;
            }
        }
    }
    // One degree of freedom: P(X > x2) = erfc(sqrt(x2 / 2)).
    (x2, erfc((x2 / 2.0).sqrt()))
}

/// Complementary error function (Numerical Recipes' erfcc, relative error
/// below 1.2e-7 everywhere), enough for p-values.
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_matches_a_known_value() {
        // 56.2 % of 500 (table 3.1's NB-1): [0.518, 0.605].
        let p = Proportion::new(281, 500);
        assert!(
            (p.low - 0.5182).abs() < 1e-3 && (p.high - 0.6048).abs() < 1e-3,
            "{p:?}"
        );
    }

    #[test]
    fn chi_squared_of_a_textbook_table() {
        // 30/50 vs 20/50: x2 = 4.0, p = 0.0455.
        let (x2, p) = chi_squared(Proportion::new(30, 50), Proportion::new(20, 50));
        assert!((x2 - 4.0).abs() < 1e-9);
        assert!((p - 0.0455).abs() < 1e-3, "{p}");
        assert!((erfc(0.0) - 1.0).abs() < 1e-7);
    }
}

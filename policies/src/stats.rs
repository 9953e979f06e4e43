//! Small statistics for reports: proportions with a Wilson interval, the
//! chi-squared test of two proportions, as in table 3.1, and McNemar's
//! paired test, which the learner's gate uses because its two models are
//! judged on the same decision points.

#![warn(missing_docs)]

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

/// McNemar's test of two models judged on the same points: only the
/// discordant points carry evidence, `b` where the first is right and the
/// second wrong, `c` the other way round.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct McNemar {
    /// Points where only the first model is right.
    pub b: usize,
    /// Points where only the second model is right.
    pub c: usize,
    /// Exact two-sided binomial test (`b + c` below [`MCNEMAR_EXACT_BELOW`]),
    /// else the chi-squared statistic with continuity correction.
    pub exact: bool,
    /// The chi-squared statistic (0 for the exact test).
    pub statistic: f64,
    /// Two-sided p-value.
    pub p_value: f64,
}

/// Below this many discordant points the chi-squared approximation is
/// poor, and the exact binomial test is cheap.
pub const MCNEMAR_EXACT_BELOW: usize = 25;

/// McNemar's test for `b` and `c` discordant points (see [`McNemar`]). No
/// discordant points at all is no evidence either way: p = 1.
pub fn mcnemar(b: usize, c: usize) -> McNemar {
    let n = b + c;
    if n < MCNEMAR_EXACT_BELOW {
        // P(X <= min(b, c)) for X ~ Bin(n, 1/2), doubled; terms built by
        // the ratio C(n, k+1) / C(n, k) = (n - k) / (k + 1) so nothing overflows.
        let mut term = 0.5f64.powi(n as i32);
        let mut tail = 0.0;
        for k in 0..=b.min(c) {
            tail += term;
            term *= (n - k) as f64 / (k + 1) as f64;
        }
        return McNemar {
            b,
            c,
            exact: true,
            statistic: 0.0,
            p_value: (2.0 * tail).min(1.0),
        };
    }
    let d = (b as f64 - c as f64).abs() - 1.0;
    let x2 = d.max(0.0).powi(2) / n as f64;
    McNemar {
        b,
        c,
        exact: false,
        statistic: x2,
        p_value: erfc((x2 / 2.0).sqrt()),
    }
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

    #[test]
    fn mcnemar_exact_and_approximate() {
        // No discordant points: no evidence.
        assert_eq!(mcnemar(0, 0).p_value, 1.0);
        // 0 vs 6: 2 * 0.5^6 = 0.03125.
        let t = mcnemar(0, 6);
        assert!(t.exact && (t.p_value - 0.03125).abs() < 1e-12, "{t:?}");
        // 2 vs 8: 2 * (1 + 10 + 45) / 1024 = 0.109375.
        assert!((mcnemar(8, 2).p_value - 0.109_375).abs() < 1e-12);
        assert_eq!(mcnemar(5, 5).p_value, 1.0);
        // 10 vs 30: chi2 = (20 - 1)^2 / 40 = 9.025, p = 0.00266.
        let t = mcnemar(10, 30);
        assert!(!t.exact && (t.statistic - 9.025).abs() < 1e-9);
        assert!((t.p_value - 0.002_663).abs() < 1e-4, "{t:?}");
    }
}

//! Small statistics for reports: proportions with a Wilson interval, the
//! chi-squared test of two proportions, as in table 3.1, and McNemar's
//! paired test, which the learner's gate uses because its two models are
//! judged on the same decision points; means over a few repetitions (the
//! splits of a cross-validation) with Student's t interval.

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

/// The mean of a few repeated measurements (one per split) with its 95 %
/// interval from Student's t with `n - 1` degrees of freedom: a statement
/// about how much the figure moves from one split to the next, which the
/// Wilson interval of one split's points does not see.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeanInterval {
    /// The mean of the values.
    pub mean: f64,
    /// Sample standard deviation (0 for one value).
    pub sd: f64,
    /// The interval's ends; `None` for fewer than two values.
    pub low: Option<f64>,
    /// See `low`.
    pub high: Option<f64>,
    /// How many values.
    pub n: usize,
}

/// The mean of `xs` with its 95 % t interval (see [`MeanInterval`]);
/// all 0 for no values.
pub fn mean_interval(xs: &[f64]) -> MeanInterval {
    let n = xs.len();
    if n == 0 {
        return MeanInterval {
            mean: 0.0,
            sd: 0.0,
            low: None,
            high: None,
            n,
        };
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return MeanInterval {
            mean,
            sd: 0.0,
            low: None,
            high: None,
            n,
        };
    }
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let sd = var.sqrt();
    let half = t_quantile(0.975, (n - 1) as f64) * sd / (n as f64).sqrt();
    MeanInterval {
        mean,
        sd,
        low: Some(mean - half),
        high: Some(mean + half),
        n,
    }
}

/// Two-sided p-value of the paired t test that the mean of `d` (per-split
/// differences) is 0; `None` for fewer than two values. No spread at all:
/// 1 for a zero mean, else 0 (every split says the same).
pub fn paired_t(d: &[f64]) -> Option<f64> {
    let m = mean_interval(d);
    if m.n < 2 {
        return None;
    }
    if m.sd == 0.0 {
        return Some(if m.mean == 0.0 { 1.0 } else { 0.0 });
    }
    let t = m.mean / (m.sd / (m.n as f64).sqrt());
    Some(2.0 * (1.0 - t_cdf(t.abs(), (m.n - 1) as f64)))
}

/// Student's t distribution function with `df` degrees of freedom.
pub fn t_cdf(t: f64, df: f64) -> f64 {
    let tail = 0.5 * beta_regularized(df / 2.0, 0.5, df / (df + t * t));
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// The `p` quantile of Student's t (`0 < p < 1`), by bisection on
/// [`t_cdf`], which is monotone.
pub fn t_quantile(p: f64, df: f64) -> f64 {
    if p == 0.5 {
        return 0.0;
    }
    if p < 0.5 {
        return -t_quantile(1.0 - p, df);
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while t_cdf(hi, df) < p && hi < 1e8 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The regularized incomplete beta function I_x(a, b), by its continued
/// fraction (modified Lentz), using the symmetry I_x(a, b) = 1 -
/// I_{1-x}(b, a) where the fraction converges slowly.
fn beta_regularized(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_fraction(b, a, 1.0 - x) / b
    }
}

fn beta_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let mut c = 1.0;
    let mut d = 1.0 - (a + b) * x / (a + 1.0);
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..300 {
        let m = m as f64;
        for num in [
            m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0)),
        ] {
            d = 1.0 + num * d;
            if d.abs() < TINY {
                d = TINY;
            }
            c = 1.0 + num / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, nine coefficients; relative error
/// near 1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 - x) = π / sin(πx).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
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
    fn student_t_quantiles_match_tables() {
        // Two-sided 95 % critical values: df 1, 4, 30.
        for (df, t) in [(1.0, 12.706_2), (4.0, 2.776_4), (30.0, 2.042_3)] {
            let q = t_quantile(0.975, df);
            assert!((q - t).abs() < 1e-3, "df {df}: {q}");
        }
        assert!((t_cdf(0.0, 7.0) - 0.5).abs() < 1e-12);
        assert!((t_cdf(-2.776_4, 4.0) - 0.025).abs() < 1e-4);
    }

    #[test]
    fn mean_interval_of_five_splits() {
        // Mean 0.5, sd 0.1 (values 0.4, 0.45, 0.5, 0.55, 0.6 have sd
        // 0.0791); half width 2.7764 * 0.0791 / sqrt(5) = 0.0982.
        let m = mean_interval(&[0.4, 0.45, 0.5, 0.55, 0.6]);
        assert!((m.mean - 0.5).abs() < 1e-12);
        assert!((m.sd - 0.079_057).abs() < 1e-5, "{m:?}");
        let (lo, hi) = (m.low.unwrap_or(0.0), m.high.unwrap_or(0.0));
        assert!((hi - lo - 2.0 * 0.098_16).abs() < 1e-3, "{m:?}");
        // One value: a mean, no interval.
        let one = mean_interval(&[0.3]);
        assert_eq!((one.mean, one.low, one.high), (0.3, None, None));
        // A paired test: differences all near +0.1 are significant,
        // differences around 0 are not.
        assert!(paired_t(&[0.09, 0.11, 0.10, 0.12, 0.08]).unwrap_or(1.0) < 0.001);
        assert!(paired_t(&[0.05, -0.04, 0.01, -0.02, 0.0]).unwrap_or(0.0) > 0.5);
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

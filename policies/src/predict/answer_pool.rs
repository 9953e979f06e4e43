//! How the answer model's experts and the core are combined: a product
//! of experts, `q(c) ∝ p(c) · exp(Σ_e w_e s_e(label of c))`, both experts
//! (the naive Bayes and the retrieval) at once, each with its own weight,
//! the weights those of most *expected* agreement with the clerk's answer
//! on the net's held-out points: the mean pooled probability of what the
//! clerk said, the share of right answers of a robot that drew its
//! decision from the pool.
//!
//! Picking one expert and one weight of a grid by how many of a few
//! hundred held-out answers the argmax decides right chose a different
//! expert and a weight twice or half as large from one model to the next
//! (one standard error of that count is about 3 points), and the closed
//! loop moved with the pick: a count changes only where a decision flips.
//! The expected agreement moves with every point's probability, so it
//! has less variance, and it still scores decisions: one answer the
//! experts miss costs at most one answer, as in the closed loop.
//!
//! The log loss was tried first, with the core's exponent fitted too
//! (temperature scaling and the weights in one maximum-likelihood fit,
//! [`PoolClasses::fit`]): the net is hardly overconfident on its
//! held-out answers (fitted exponent 0.92-0.94 alone), and the loss chose
//! weights a tenth of those the counts chose, because it pays many nats
//! for each answer the experts give no vote to (their tails are not
//! calibrated); the closed loop fell (grid mean 47.8 -> 43.5 %). The fit
//! stays as a diagnostic of the core's calibration (`answer_cooled_power`).

/// Bounds of the core's exponent: below, the core would say nothing;
/// above, the pool would sharpen a core that is overconfident already.
const POWER: (f64, f64) = (0.05, 4.0);

/// Bound of each expert's weight (the old grid's edge).
const MAX_WEIGHT: f64 = 16.0;

/// Weights tried for each expert (0 leaves it out).
pub(super) const WEIGHTS: [f64; 8] = [0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0];

/// Levenberg-Marquardt iterations at most (the fit has three
/// parameters; it converges in a dozen).
const ITERATIONS: usize = 100;

/// The pool's exponents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Pool {
    /// The exponent of the core's probabilities.
    pub power: f64,
    /// The weights of the naive Bayes and the retrieval scores.
    pub weights: [f64; 2],
}

impl Pool {
    /// The core alone.
    pub const CORE: Pool = Pool {
        power: 1.0,
        weights: [0.0, 0.0],
    };

    fn params(&self) -> [f64; 3] {
        [self.power, self.weights[0], self.weights[1]]
    }

    fn from_params(x: [f64; 3], experts: bool) -> Pool {
        let w = |v: f64| {
            if experts {
                v.clamp(0.0, MAX_WEIGHT)
            } else {
                0.0
            }
        };
        Pool {
            power: x[0].clamp(POWER.0, POWER.1),
            weights: [w(x[1]), w(x[2])],
        }
    }
}

/// One held-out answer point.
pub(super) struct PoolPoint<'a> {
    /// The core's log probability of each class (floored).
    pub log_core: &'a [f32],
    /// Each expert's scores per label (empty: the expert knows no word).
    pub scores: [&'a [f32]; 2],
    /// What the clerk's answer said (a cluster, or `u32::MAX`: no words).
    pub truth: u32,
}

/// The classes a pool reads: each one's answer label and what it says.
pub(super) struct PoolClasses<'a> {
    /// The answer model's label of each class.
    pub label: &'a [u32],
    /// What each class says (a cluster, or `u32::MAX`).
    pub said: &'a [u32],
}

/// The log of a core probability, floored so a class the core rules
/// out stays comparable.
pub(super) fn log_core(p: f32) -> f32 {
    f64::from(p).max(1e-30).ln() as f32
}

impl PoolClasses<'_> {
    /// Class `c`'s features: the core's log probability, each expert's
    /// score of its label.
    fn features(&self, pt: &PoolPoint<'_>, c: usize) -> [f64; 3] {
        let l = self.label[c] as usize;
        let s = |e: usize| f64::from(pt.scores[e].get(l).copied().unwrap_or(0.0));
        [f64::from(pt.log_core[c]), s(0), s(1)]
    }

    /// The pooled probabilities of one point (sum 1).
    pub fn pooled(&self, pt: &PoolPoint<'_>, pool: Pool) -> Vec<f32> {
        let x = pool.params();
        let z: Vec<f64> = (0..pt.log_core.len())
            .map(|c| dot3(&x, &self.features(pt, c)))
            .collect();
        let top = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let e: Vec<f64> = z.iter().map(|v| (v - top).exp()).collect();
        let total: f64 = e.iter().sum();
        e.iter().map(|v| (v / total) as f32).collect()
    }

    /// Mean log loss of the clerk's answer over `points`, with its
    /// gradient and Hessian in (power, weights).
    pub fn loss(&self, points: &[PoolPoint<'_>], pool: Pool) -> (f64, [f64; 3], [[f64; 3]; 3]) {
        let x = pool.params();
        let (mut loss, mut grad, mut hess) = (0.0, [0.0; 3], [[0.0; 3]; 3]);
        for pt in points {
            let f: Vec<[f64; 3]> = (0..pt.log_core.len())
                .map(|c| self.features(pt, c))
                .collect();
            let z: Vec<f64> = f.iter().map(|fc| dot3(&x, fc)).collect();
            let all = Moments::of(&f, &z, |_| true);
            let truth = Moments::of(&f, &z, |c| self.said[c] == pt.truth);
            loss += all.lse - truth.lse;
            for i in 0..3 {
                grad[i] += all.mean[i] - truth.mean[i];
                for j in 0..3 {
                    hess[i][j] += all.cov[i][j] - truth.cov[i][j];
                }
            }
        }
        let n = points.len().max(1) as f64;
        grad.iter_mut().for_each(|g| *g /= n);
        hess.iter_mut().flatten().for_each(|h| *h /= n);
        (loss / n, grad, hess)
    }

    /// The pool of least mean log loss over `points`, from the core
    /// alone, and that loss (`experts` false: the core's exponent only,
    /// temperature scaling). Levenberg-Marquardt inside the bounds; a
    /// step is taken only when it lowers the loss, so the result is never
    /// worse than the core alone.
    pub fn fit(&self, points: &[PoolPoint<'_>], experts: bool) -> (Pool, f64) {
        let mut pool = Pool::CORE;
        let (mut loss, mut grad, mut hess) = self.loss(points, pool);
        let mut lambda = 1e-3;
        for _ in 0..ITERATIONS {
            let mut a = hess;
            let scale = (0..3).map(|i| a[i][i].abs()).fold(1e-6, f64::max);
            (0..3).for_each(|i| a[i][i] += lambda * scale);
            let Some(step) = solve3(a, grad.map(|g| -g)) else {
                lambda *= 10.0;
                continue;
            };
            let x = pool.params();
            let next = Pool::from_params([x[0] + step[0], x[1] + step[1], x[2] + step[2]], experts);
            let (l, g, h) = self.loss(points, next);
            if l < loss - 1e-12 {
                let done = loss - l < 1e-9;
                (pool, loss, grad, hess) = (next, l, g, h);
                lambda = (lambda / 10.0).max(1e-9);
                if done {
                    break;
                }
            } else {
                lambda *= 10.0;
                if lambda > 1e9 {
                    break;
                }
            }
        }
        (pool, loss)
    }
}

/// One held-out point summed by answer label (the pool at power 1 gives
/// every class of a label the same factor): the core's mass on each
/// label, and on the classes of each label that say the clerk's answer.
pub(super) struct LabelMass<'a> {
    mass: Vec<f64>,
    on_truth: Vec<f64>,
    scores: [&'a [f32]; 2],
}

impl PoolClasses<'_> {
    /// A point's [`LabelMass`] (`labels`: how many labels there are).
    pub fn by_label<'a>(&self, pt: &PoolPoint<'a>, labels: usize) -> LabelMass<'a> {
        let (mut mass, mut on_truth) = (vec![0.0; labels], vec![0.0; labels]);
        for (c, &lp) in pt.log_core.iter().enumerate() {
            let l = (self.label[c] as usize).min(labels - 1);
            let p = f64::from(lp).exp();
            mass[l] += p;
            if self.said[c] == pt.truth {
                on_truth[l] += p;
            }
        }
        LabelMass {
            mass,
            on_truth,
            scores: pt.scores,
        }
    }
}

/// The mean pooled probability of the clerk's answer over `points` at
/// the experts' weights `w` (the expected agreement).
pub(super) fn expected_agreement(points: &[LabelMass<'_>], w: [f64; 2]) -> f64 {
    let mut total = 0.0;
    for pt in points {
        let u: Vec<f64> = (0..pt.mass.len())
            .map(|l| {
                let s = |e: usize| f64::from(pt.scores[e].get(l).copied().unwrap_or(0.0));
                w[0] * s(0) + w[1] * s(1)
            })
            .collect();
        let top = u.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (mut all, mut right) = (0.0, 0.0);
        for (l, ul) in u.iter().enumerate() {
            let e = (ul - top).exp();
            all += pt.mass[l] * e;
            right += pt.on_truth[l] * e;
        }
        if all > 0.0 {
            total += right / all;
        }
    }
    total / points.len().max(1) as f64
}

/// The experts' weights (each of [`WEIGHTS`]) of most expected agreement
/// over `points`, and that agreement; the lighter pair among equals.
pub(super) fn best_weights(points: &[LabelMass<'_>]) -> ([f64; 2], f64) {
    let mut best = ([0.0, 0.0], expected_agreement(points, [0.0, 0.0]));
    for &a in &WEIGHTS {
        for &b in &WEIGHTS {
            let e = expected_agreement(points, [a, b]);
            if e > best.1 + 1e-12 {
                best = ([a, b], e);
            }
        }
    }
    best
}

/// Log-sum-exp of the logits of the classes `keep` admits, and the mean
/// and covariance of their features under the softmax over them.
struct Moments {
    lse: f64,
    mean: [f64; 3],
    cov: [[f64; 3]; 3],
}

impl Moments {
    fn of(f: &[[f64; 3]], z: &[f64], keep: impl Fn(usize) -> bool) -> Moments {
        let top = (0..z.len())
            .filter(|&c| keep(c))
            .map(|c| z[c])
            .fold(f64::NEG_INFINITY, f64::max);
        let (mut total, mut s1, mut s2) = (0.0, [0.0; 3], [[0.0; 3]; 3]);
        for c in (0..z.len()).filter(|&c| keep(c)) {
            let w = (z[c] - top).exp();
            total += w;
            for i in 0..3 {
                s1[i] += w * f[c][i];
                for j in 0..3 {
                    s2[i][j] += w * f[c][i] * f[c][j];
                }
            }
        }
        if total.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Moments {
                lse: f64::NEG_INFINITY,
                mean: [0.0; 3],
                cov: [[0.0; 3]; 3],
            };
        }
        let mean = s1.map(|v| v / total);
        let mut cov = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                cov[i][j] = s2[i][j] / total - mean[i] * mean[j];
            }
        }
        Moments {
            lse: top + total.ln(),
            mean,
            cov,
        }
    }
}

fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Solves `a x = b` (Cramer's rule); `None` when `a` is singular.
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    if !d.is_finite() || d.abs() < 1e-300 {
        return None;
    }
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut m = a;
        (0..3).for_each(|i| m[i][k] = b[i]);
        *xk = det(m) / d;
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four classes, each its own label and cluster; an overconfident
    /// core (0.97 on its pick, right 40 % of the time) and an expert
    /// whose best label is the truth two times in three.
    fn data() -> (Vec<Vec<f32>>, Vec<Vec<f32>>, Vec<u32>) {
        let (mut core, mut expert, mut truth) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..60u32 {
            let t = i % 4;
            let pick = if i % 5 < 2 { t } else { (t + 1) % 4 };
            let mut p = [0.01f32; 4];
            p[pick as usize] = 0.97;
            core.push(p.iter().map(|&v| log_core(v)).collect());
            let hint = if i % 3 < 2 { t } else { (t + 2) % 4 };
            let mut s = vec![-2.0f32; 4];
            s[hint as usize] = 0.0;
            expert.push(s);
            truth.push(t);
        }
        (core, expert, truth)
    }

    fn points<'a>(
        core: &'a [Vec<f32>],
        expert: &'a [Vec<f32>],
        truth: &[u32],
    ) -> Vec<PoolPoint<'a>> {
        core.iter()
            .zip(expert)
            .zip(truth)
            .map(|((c, e), &t)| PoolPoint {
                log_core: c,
                scores: [e, &[]],
                truth: t,
            })
            .collect()
    }

    #[test]
    fn an_overconfident_core_is_cooled_and_the_expert_weighed_in() {
        let (core, expert, truth) = data();
        let pts = points(&core, &expert, &truth);
        let ids = [0u32, 1, 2, 3];
        let classes = PoolClasses {
            label: &ids,
            said: &ids,
        };
        let (before, _, _) = classes.loss(&pts, Pool::CORE);
        let (cooled, calibrated) = classes.fit(&pts, false);
        assert!(cooled.power < 0.5, "{cooled:?}");
        assert_eq!(cooled.weights, [0.0, 0.0]);
        assert!(calibrated < before - 0.3, "{before} -> {calibrated}");
        let (pool, after) = classes.fit(&pts, true);
        assert!(after < calibrated - 0.05, "{calibrated} -> {after}");
        assert!(pool.weights[0] > 0.2, "{pool:?}");
        assert_eq!(pool.weights[1], 0.0, "an expert with no scores keeps 0");
        // Now the expert decides where the core is wrong: more answers right.
        let right = |p: Pool| {
            pts.iter()
                .filter(|pt| {
                    let q = classes.pooled(pt, p);
                    let top = (0..4).max_by(|&a, &b| q[a].total_cmp(&q[b])).unwrap();
                    top as u32 == pt.truth
                })
                .count()
        };
        assert!(right(pool) > right(Pool::CORE), "{pool:?}");
        // The same data, the same pool.
        assert_eq!(classes.fit(&pts, true), (pool, after));
    }

    #[test]
    fn the_expert_that_knows_the_answer_is_weighed_in_and_noise_left_out() {
        // Expert 0 is right two times in three; expert 1 points at a
        // label unrelated to the truth.
        let (core, expert, truth) = data();
        let noise: Vec<Vec<f32>> = (0..core.len())
            .map(|i| {
                let mut s = vec![-2.0f32; 4];
                s[(i * 7 + 3) % 4] = 0.0;
                s
            })
            .collect();
        let pts: Vec<PoolPoint<'_>> = core
            .iter()
            .zip(&expert)
            .zip(&noise)
            .zip(&truth)
            .map(|(((c, e), z), &t)| PoolPoint {
                log_core: c,
                scores: [e, z],
                truth: t,
            })
            .collect();
        let ids = [0u32, 1, 2, 3];
        let classes = PoolClasses {
            label: &ids,
            said: &ids,
        };
        let masses: Vec<LabelMass<'_>> = pts.iter().map(|p| classes.by_label(p, 4)).collect();
        let core_alone = expected_agreement(&masses, [0.0, 0.0]);
        let (w, after) = best_weights(&masses);
        assert!(w[0] >= 1.0 && w[1] == 0.0, "{w:?}");
        assert!(after > core_alone + 0.1, "{core_alone} -> {after}");
        // By label it is the class-level pool summed.
        let pool = Pool {
            power: 1.0,
            weights: w,
        };
        let direct: f64 = pts
            .iter()
            .map(|pt| f64::from(classes.pooled(pt, pool)[pt.truth as usize]))
            .sum::<f64>()
            / pts.len() as f64;
        assert!((direct - after).abs() < 1e-5, "{direct} vs {after}");
        assert_eq!(
            best_weights(&masses),
            (w, after),
            "the same data, the same weights"
        );
    }

    #[test]
    fn a_core_that_knows_best_is_left_alone() {
        // The core is right and sure; the expert is noise.
        let mut core = Vec::new();
        let mut expert = Vec::new();
        let mut truth = Vec::new();
        for i in 0..40u32 {
            let t = i % 4;
            let mut p = [0.02f32; 4];
            p[t as usize] = 0.94;
            core.push(p.iter().map(|&v| log_core(v)).collect::<Vec<f32>>());
            let mut s = vec![-1.0f32; 4];
            s[((i * 7 + 1) % 4) as usize] = 0.0;
            expert.push(s);
            truth.push(t);
        }
        let pts = points(&core, &expert, &truth);
        let ids = [0u32, 1, 2, 3];
        let classes = PoolClasses {
            label: &ids,
            said: &ids,
        };
        let (pool, _) = classes.fit(&pts, true);
        assert!(pool.power >= 1.0, "{pool:?}");
        assert!(pool.weights[0] < 0.1, "{pool:?}");
    }
}

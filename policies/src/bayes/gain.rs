//! Gain ratio (Quinlan): information gain of a feature about the class,
//! divided by the feature's own entropy so that many-valued features are
//! not favoured.

/// Gain ratio from a class x value contingency table given as a function
/// `count(class, value)`. 0 when the feature is constant.
pub fn gain_ratio(classes: usize, values: usize, count: impl Fn(usize, usize) -> f64) -> f64 {
    let mut n_class = vec![0.0; classes];
    let mut n_value = vec![0.0; values];
    let mut total = 0.0;
    for c in 0..classes {
        for v in 0..values {
            let k = count(c, v);
            n_class[c] += k;
            n_value[v] += k;
            total += k;
        }
    }
    if total <= 0.0 {
        return 0.0;
    }
    let h = |xs: &[f64], n: f64| -> f64 {
        xs.iter()
            .filter(|&&k| k > 0.0)
            .map(|&k| -(k / n) * (k / n).log2())
            .sum()
    };
    let h_class = h(&n_class, total);
    let split = h(&n_value, total);
    if split <= 1e-12 {
        return 0.0;
    }
    let mut h_cond = 0.0;
    for v in 0..values {
        if n_value[v] <= 0.0 {
            continue;
        }
        let col: Vec<f64> = (0..classes).map(|c| count(c, v)).collect();
        h_cond += n_value[v] / total * h(&col, n_value[v]);
    }
    ((h_class - h_cond) / split).max(0.0)
}

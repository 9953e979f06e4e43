//! Seeded k-medoids (k-medoids++ start, alternating updates) over a precomputed distance matrix.
//!
//! Alternating (Voronoi) updates instead of PAM swaps: each iteration is
//! O(sum of cluster sizes squared) rather than O(k n^2), and with the
//! k-medoids++ start the result on well-separated walk clusters is the same.
//! The matrix is the real cost (n^2 / 2 DTW calls, 8 bytes each), which is
//! why [`super::Calibration::fit`] caps n with a seeded sample.

use rand::Rng;

use super::kmeans::weighted_pick;

/// Symmetric distances, stored as the strict upper triangle.
#[derive(Debug, Clone, PartialEq)]
pub struct DistMatrix {
    n: usize,
    data: Vec<f64>,
}

impl DistMatrix {
    /// Fills the matrix with `f(i, j)` for `i < j`; NaN becomes infinity so
    /// a broken pair never looks close.
    pub fn from_fn(n: usize, mut f: impl FnMut(usize, usize) -> f64) -> Self {
        let mut data = Vec::with_capacity(n * n.saturating_sub(1) / 2);
        for i in 0..n {
            for j in i + 1..n {
                let d = f(i, j);
                data.push(if d.is_nan() { f64::INFINITY } else { d });
            }
        }
        Self { n, data }
    }
    /// Number of items.
    pub fn len(&self) -> usize {
        self.n
    }
    /// No items.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
    /// Distance between items `i` and `j` (0 on the diagonal; symmetric).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        if i == j {
            return 0.0;
        }
        let (a, b) = if i < j { (i, j) } else { (j, i) };
        // Rows 0..a hold n-1, n-2, ... entries.
        self.data[a * (2 * self.n - a - 1) / 2 + (b - a - 1)]
    }
}

/// A k-medoids result.
#[derive(Debug, Clone, PartialEq)]
pub struct KMedoids {
    /// Item index of each medoid.
    pub medoids: Vec<usize>,
    /// Cluster (index into `medoids`) of each item.
    pub assignment: Vec<usize>,
    /// Sum of each item's distance to its medoid.
    pub cost: f64,
}

fn assign(d: &DistMatrix, medoids: &[usize]) -> (Vec<usize>, f64) {
    let mut cost = 0.0;
    let a = (0..d.len())
        .map(|i| {
            let (c, di) = medoids
                .iter()
                .enumerate()
                .map(|(c, &m)| (c, d.get(i, m)))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .unwrap_or((0, f64::INFINITY));
            if di.is_finite() {
                cost += di;
            }
            c
        })
        .collect();
    (a, cost)
}

/// k-medoids of the items of `d`, `k` clamped to `1..=n`; empty for n = 0.
pub fn kmedoids<R: Rng + ?Sized>(
    d: &DistMatrix,
    k: usize,
    max_iter: usize,
    rng: &mut R,
) -> KMedoids {
    let n = d.len();
    if n == 0 {
        return KMedoids {
            medoids: Vec::new(),
            assignment: Vec::new(),
            cost: 0.0,
        };
    }
    let k = k.clamp(1, n);
    let mut medoids = vec![rng.random_range(0..n)];
    let mut near: Vec<f64> = (0..n).map(|i| d.get(i, medoids[0])).collect();
    while medoids.len() < k {
        let w: Vec<f64> = near
            .iter()
            .enumerate()
            // A broken item (infinitely far from all) must not seed a cluster.
            .map(|(i, x)| {
                if medoids.contains(&i) || !x.is_finite() {
                    0.0
                } else {
                    x * x
                }
            })
            .collect();
        let mut m = weighted_pick(&w, rng);
        if medoids.contains(&m) {
            // All remaining weights were zero (duplicates): take any unused item.
            m = (0..n).find(|i| !medoids.contains(i)).unwrap_or(m);
        }
        medoids.push(m);
        for (i, x) in near.iter_mut().enumerate() {
            *x = x.min(d.get(i, m));
        }
    }
    let (mut assignment, mut cost) = assign(d, &medoids);
    for _ in 0..max_iter.max(1) {
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); k];
        for (i, &c) in assignment.iter().enumerate() {
            members[c].push(i);
        }
        let mut changed = false;
        for (c, ms) in members.iter().enumerate() {
            // Cost (unreachable members, sum of the rest): an infinite
            // member must not swamp the finite differences.
            let best = ms
                .iter()
                .map(|&cand| {
                    let (inf, sum) = ms.iter().fold((0usize, 0.0), |(n, s), &o| {
                        let x = d.get(cand, o);
                        if x.is_finite() {
                            (n, s + x)
                        } else {
                            (n + 1, s)
                        }
                    });
                    (cand, inf, sum)
                })
                .min_by(|x, y| x.1.cmp(&y.1).then(x.2.total_cmp(&y.2)).then(x.0.cmp(&y.0)));
            if let Some((b, _, _)) = best
                && b != medoids[c]
            {
                medoids[c] = b;
                changed = true;
            }
        }
        if !changed {
            break;
        }
        let (a, c) = assign(d, &medoids);
        if c >= cost {
            break;
        }
        assignment = a;
        cost = c;
    }
    KMedoids {
        medoids,
        assignment,
        cost,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn condensed_indexing_roundtrips() {
        let d = DistMatrix::from_fn(5, |i, j| (i * 10 + j) as f64);
        for i in 0..5 {
            for j in 0..5 {
                let want = if i == j {
                    0.0
                } else {
                    (i.min(j) * 10 + i.max(j)) as f64
                };
                assert_eq!(d.get(i, j), want);
            }
        }
    }

    #[test]
    fn separates_two_groups_on_a_line() {
        let xs = [0.0, 0.1, 0.2, 0.3, 10.0, 10.1, 10.2, f64::NAN];
        let d = DistMatrix::from_fn(xs.len(), |i, j| (xs[i] - xs[j]).abs());
        let r = kmedoids(&d, 2, 20, &mut ChaCha8Rng::seed_from_u64(3));
        let again = kmedoids(&d, 2, 20, &mut ChaCha8Rng::seed_from_u64(3));
        assert_eq!(r, again);
        let mut meds: Vec<f64> = r.medoids.iter().map(|&m| xs[m]).collect();
        meds.sort_by(f64::total_cmp);
        assert!(meds.contains(&10.1), "{meds:?}");
        assert!(meds.contains(&0.1) || meds.contains(&0.2), "{meds:?}");
        assert_eq!(r.assignment[0], r.assignment[3]);
        assert_ne!(r.assignment[0], r.assignment[4]);
        assert!(
            kmedoids(
                &DistMatrix::from_fn(0, |_, _| 0.0),
                3,
                5,
                &mut ChaCha8Rng::seed_from_u64(0)
            )
            .medoids
            .is_empty()
        );
    }
}

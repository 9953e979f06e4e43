//! Seeded k-means (k-means++ start, Lloyd iterations) over 2-D points, for stopping locations.

use rand::Rng;

use super::types::Point;

/// A k-means result.
#[derive(Debug, Clone, PartialEq)]
pub struct KMeans {
    /// The cluster centres.
    pub centroids: Vec<Point>,
    /// Cluster of each input point.
    pub assignment: Vec<usize>,
    /// Points per cluster, in `centroids` order.
    pub counts: Vec<usize>,
}

fn nearest(centroids: &[Point], p: Point) -> (usize, f64) {
    centroids
        .iter()
        .enumerate()
        .map(|(i, c)| (i, c.dist(p)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((0, f64::INFINITY))
}

/// Index drawn with probability proportional to `w`; uniform when all zero.
pub(crate) fn weighted_pick<R: Rng + ?Sized>(w: &[f64], rng: &mut R) -> usize {
    let total: f64 = w.iter().sum();
    if total.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || !total.is_finite() {
        return rng.random_range(0..w.len());
    }
    let mut r = rng.random::<f64>() * total;
    for (i, x) in w.iter().enumerate() {
        r -= x;
        if r < 0.0 {
            return i;
        }
    }
    w.len() - 1
}

/// k-means of the finite `points`, `k` clamped to `1..=points.len()`.
/// Non-finite points are assigned to cluster 0 but do not move centroids.
/// Empty input gives no centroids.
pub fn kmeans<R: Rng + ?Sized>(points: &[Point], k: usize, max_iter: usize, rng: &mut R) -> KMeans {
    let finite: Vec<Point> = points.iter().copied().filter(|p| p.is_finite()).collect();
    if finite.is_empty() {
        return KMeans {
            centroids: Vec::new(),
            assignment: vec![0; points.len()],
            counts: Vec::new(),
        };
    }
    let k = k.clamp(1, finite.len());
    // k-means++: each next centre drawn with probability ~ squared distance.
    let mut centroids = vec![finite[rng.random_range(0..finite.len())]];
    let mut d2: Vec<f64> = finite
        .iter()
        .map(|p| p.dist(centroids[0]).powi(2))
        .collect();
    while centroids.len() < k {
        let c = finite[weighted_pick(&d2, rng)];
        centroids.push(c);
        for (d, p) in d2.iter_mut().zip(&finite) {
            *d = d.min(p.dist(c).powi(2));
        }
    }
    let mut assignment = vec![usize::MAX; finite.len()];
    for _ in 0..max_iter.max(1) {
        let mut changed = false;
        for (a, p) in assignment.iter_mut().zip(&finite) {
            let (c, _) = nearest(&centroids, *p);
            changed |= *a != c;
            *a = c;
        }
        let mut sums = vec![(0.0, 0.0, 0usize); k];
        for (&a, p) in assignment.iter().zip(&finite) {
            sums[a].0 += p.x;
            sums[a].1 += p.y;
            sums[a].2 += 1;
        }
        for (c, (sx, sy, n)) in centroids.iter_mut().zip(&sums) {
            if *n > 0 {
                *c = Point::new(sx / *n as f64, sy / *n as f64);
            }
        }
        // An emptied cluster restarts at the point worst served.
        for (ci, &(_, _, n)) in sums.iter().enumerate() {
            if n == 0 {
                let far = finite
                    .iter()
                    .enumerate()
                    .max_by(|a, b| {
                        nearest(&centroids, *a.1)
                            .1
                            .total_cmp(&nearest(&centroids, *b.1).1)
                    })
                    .map_or(0, |(i, _)| i);
                centroids[ci] = finite[far];
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let assignment: Vec<usize> = points.iter().map(|p| nearest(&centroids, *p).0).collect();
    let mut counts = vec![0; centroids.len()];
    for (&a, p) in assignment.iter().zip(points) {
        if p.is_finite() {
            counts[a] += 1;
        }
    }
    KMeans {
        centroids,
        assignment,
        counts,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn finds_three_blobs_and_is_seeded() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let centres = [
            Point::new(0.0, 0.0),
            Point::new(5.0, 0.0),
            Point::new(0.0, 5.0),
        ];
        let pts: Vec<Point> = (0..90)
            .map(|i| {
                let c = centres[i % 3];
                c.plus(Point::new(
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                ))
            })
            .collect();
        let a = kmeans(&pts, 3, 50, &mut ChaCha8Rng::seed_from_u64(1));
        let b = kmeans(&pts, 3, 50, &mut ChaCha8Rng::seed_from_u64(1));
        assert_eq!(a, b);
        for c in centres {
            let (_, d) = nearest(&a.centroids, c);
            assert!(d < 0.3, "{c:?} far from {:?}", a.centroids);
        }
        assert_eq!(a.counts, vec![30, 30, 30]);
    }

    #[test]
    fn degenerate_inputs_have_defined_answers() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        assert!(kmeans(&[], 3, 10, &mut rng).centroids.is_empty());
        let one = kmeans(
            &[Point::new(1.0, 2.0), Point::new(f64::NAN, 0.0)],
            5,
            10,
            &mut rng,
        );
        assert_eq!(one.centroids, vec![Point::new(1.0, 2.0)]);
        assert_eq!(one.counts, vec![1]);
    }
}

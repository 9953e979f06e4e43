//! Dynamic time warping between trajectories, whole and open-ended (prefix), with a Sakoe-Chiba band.
//!
//! Tractability: trajectories are first resampled to one mean position per
//! `dt` = 0.5 s bin (this also averages the 6 cm tracker noise over ~10
//! samples and fills dropouts), and capped at `max_points`. A shop walk of
//! 2-15 s becomes 4-30 points, and the band of radius `band` = 4 bins (2 s
//! of timing difference, widened to the length difference when needed so a
//! path always exists) limits each comparison to about 30 x 9 cells instead
//! of 400 x 400 at 20 Hz. We do not add lower bounds (LB_Keogh): with the
//! full distance matrix k-medoids needs every pair anyway, and online there
//! are only ~50 references.

use serde::{Deserialize, Serialize};

use super::types::{Point, TrackSample};

/// Resampling and band of the DTW distance (`calibration.dtw` in the file).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DtwParams {
    /// Resampling period, seconds.
    pub dt: f64,
    /// Sakoe-Chiba radius, in resampled points.
    pub band: usize,
    /// Longest resampled trajectory; longer walks get wider bins.
    pub max_points: usize,
}

impl Default for DtwParams {
    fn default() -> Self {
        Self {
            dt: 0.5,
            band: 4,
            max_points: 40,
        }
    }
}

impl DtwParams {
    pub(crate) fn checked_dt(&self) -> f64 {
        if self.dt.is_finite() && self.dt > 0.0 {
            self.dt
        } else {
            DtwParams::default().dt
        }
    }
}

/// Mean position per `dt` bin from the first sample's time; empty bins are
/// interpolated. Non-finite and out-of-order samples are skipped.
pub fn resample(samples: &[TrackSample], p: &DtwParams) -> Vec<Point> {
    let ok: Vec<&TrackSample> = {
        let mut last = f64::NEG_INFINITY;
        samples
            .iter()
            .filter(|s| {
                let keep = s.is_finite() && s.t > last;
                if keep {
                    last = s.t;
                }
                keep
            })
            .collect()
    };
    let (Some(first), Some(last)) = (ok.first(), ok.last()) else {
        return Vec::new();
    };
    let span = last.t - first.t;
    let max_points = p.max_points.max(2);
    let mut dt = p.checked_dt();
    if span / dt + 1.0 > max_points as f64 {
        dt = span / (max_points as f64 - 0.5);
    }
    let nbins = ((span / dt).floor() as usize + 1).min(max_points);
    let mut acc = vec![(0.0, 0.0, 0usize); nbins];
    for s in &ok {
        let b = (((s.t - first.t) / dt).floor() as usize).min(nbins - 1);
        acc[b].0 += s.x;
        acc[b].1 += s.y;
        acc[b].2 += 1;
    }
    fill_bins(&acc)
}

/// Bin means, with empty bins linearly interpolated between filled ones.
pub(crate) fn fill_bins(acc: &[(f64, f64, usize)]) -> Vec<Point> {
    let filled: Vec<(usize, Point)> = acc
        .iter()
        .enumerate()
        .filter(|(_, a)| a.2 > 0)
        .map(|(i, a)| (i, Point::new(a.0 / a.2 as f64, a.1 / a.2 as f64)))
        .collect();
    let mut out = Vec::with_capacity(acc.len());
    let mut k = 0;
    for i in 0..acc.len() {
        while k + 1 < filled.len() && filled[k + 1].0 <= i {
            k += 1;
        }
        let Some(&(ia, pa)) = filled.get(k) else {
            return Vec::new();
        };
        match filled.get(k + 1) {
            Some(&(ib, pb)) if i > ia => {
                let w = (i - ia) as f64 / (ib - ia) as f64;
                out.push(pa.scale(1.0 - w).plus(pb.scale(w)));
            }
            _ => out.push(pa),
        }
    }
    out
}

/// Cumulative-cost rows of the banded DTW of `a` against `b`; calls `row`
/// with each finished row of `a` (index, costs over all of `b`).
fn banded(
    a: &[Point],
    b: &[Point],
    radius: usize,
    open_end: bool,
    mut row: impl FnMut(usize, &[f64]),
) {
    let m = b.len();
    let mut prev = vec![f64::INFINITY; m];
    let mut cur = vec![f64::INFINITY; m];
    for (i, pa) in a.iter().enumerate() {
        // Open-ended: the query may outlast the reference, so the band's
        // centre stops at the reference's end instead of leaving it.
        let c = if open_end { i.min(m - 1) } else { i };
        let lo = c.saturating_sub(radius);
        let hi = (c + radius).min(m - 1);
        cur.iter_mut().for_each(|x| *x = f64::INFINITY);
        for j in lo..=hi {
            let d = pa.dist(b[j]);
            let best = if i == 0 && j == 0 {
                0.0
            } else {
                let up = if i > 0 { prev[j] } else { f64::INFINITY };
                let left = if j > 0 { cur[j - 1] } else { f64::INFINITY };
                let diag = if i > 0 && j > 0 {
                    prev[j - 1]
                } else {
                    f64::INFINITY
                };
                up.min(left).min(diag)
            };
            cur[j] = best + d;
        }
        row(i, &cur);
        std::mem::swap(&mut prev, &mut cur);
    }
}

/// DTW distance of two whole trajectories: path cost / (n + m), so long
/// and short walks compare on one scale (metres). Infinite if either is empty.
pub fn dtw(a: &[Point], b: &[Point], band: usize) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::INFINITY;
    }
    let radius = band.max(a.len().abs_diff(b.len()));
    let mut out = f64::INFINITY;
    banded(a, b, radius, false, |i, row| {
        if i + 1 == a.len() {
            out = row[b.len() - 1];
        }
    });
    out / (a.len() + b.len()) as f64
}

/// Open-ended DTW: how well `query` (a trajectory so far) matches the best
/// prefix of `reference`; both starts are anchored. Normalised like [`dtw`].
pub fn dtw_open_end(query: &[Point], reference: &[Point], band: usize) -> f64 {
    if query.is_empty() || reference.is_empty() {
        return f64::INFINITY;
    }
    let mut out = f64::INFINITY;
    banded(query, reference, band, true, |i, row| {
        if i + 1 == query.len() {
            out = row
                .iter()
                .enumerate()
                .map(|(j, c)| c / (query.len() + j + 1) as f64)
                .fold(f64::INFINITY, f64::min);
        }
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk(n: usize, dir: Point) -> Vec<Point> {
        (0..n).map(|i| dir.scale(i as f64 * 0.5)).collect()
    }

    #[test]
    fn identical_is_zero_and_symmetric() {
        let a = walk(10, Point::new(1.0, 0.0));
        let b = walk(14, Point::new(0.8, 0.6));
        assert_eq!(dtw(&a, &a, 2), 0.0);
        assert!((dtw(&a, &b, 2) - dtw(&b, &a, 2)).abs() < 1e-12);
        assert!(dtw(&a, &b, 2) > 0.1);
        assert!(dtw(&a, &[], 2).is_infinite());
    }

    #[test]
    fn warping_absorbs_a_slower_walk() {
        let fast = walk(8, Point::new(1.0, 0.0));
        // Same path at half speed: every point repeated.
        let slow: Vec<Point> = fast.iter().flat_map(|p| [*p, *p]).collect();
        let other = walk(16, Point::new(0.0, 0.5));
        assert!(dtw(&fast, &slow, 1) < 1e-12);
        assert!(dtw(&fast, &other, 1) > 0.5);
    }

    #[test]
    fn open_end_matches_prefixes() {
        let east = walk(20, Point::new(1.0, 0.0));
        let north = walk(20, Point::new(0.0, 1.0));
        let prefix = &east[..5];
        assert!(dtw_open_end(prefix, &east, 3) < 1e-12);
        assert!(dtw_open_end(prefix, &north, 3) > 0.3);
        // A query longer than the reference still gets a finite answer.
        assert!(dtw_open_end(&east, &east[..3], 2).is_finite());
    }

    #[test]
    fn resample_bins_and_fills_gaps() {
        let mut s: Vec<TrackSample> = (0..40)
            .map(|i| TrackSample::new(100.0 + i as f64 * 0.05, i as f64 * 0.05, 0.0))
            .collect();
        s.drain(8..34); // a 1.3 s dropout: bins 1 and 2 are empty
        let p = DtwParams::default();
        let r = resample(&s, &p);
        assert_eq!(r.len(), 4);
        assert!(r.iter().all(|q| q.is_finite()));
        assert!(r.windows(2).all(|w| w[1].x > w[0].x));
        let capped = resample(&s, &DtwParams { max_points: 2, ..p });
        assert_eq!(capped.len(), 2);
        assert!(resample(&[], &p).is_empty());
    }

    proptest::proptest! {
        #[test]
        fn dtw_is_a_symmetric_nonnegative_premetric(
            a in proptest::collection::vec((-10.0f64..10.0, -10.0f64..10.0), 1..25),
            b in proptest::collection::vec((-10.0f64..10.0, -10.0f64..10.0), 1..25),
            band in 0usize..6,
            cut in 1usize..25,
        ) {
            let a: Vec<Point> = a.into_iter().map(|(x, y)| Point::new(x, y)).collect();
            let b: Vec<Point> = b.into_iter().map(|(x, y)| Point::new(x, y)).collect();
            let d = dtw(&a, &b, band);
            proptest::prop_assert!(d.is_finite() && d >= 0.0);
            proptest::prop_assert!((d - dtw(&b, &a, band)).abs() < 1e-9);
            proptest::prop_assert_eq!(dtw(&a, &a, band), 0.0);
            // Any prefix of a walk matches that walk perfectly.
            proptest::prop_assert_eq!(dtw_open_end(&a[..cut.min(a.len())], &a, band), 0.0);
        }
    }
}

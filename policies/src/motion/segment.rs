//! Splitting a track into stopped and moving segments at a speed threshold (ch. 2.4.2.2).
//!
//! Why smoothing: at 20 Hz with ~6 cm position noise, the speed from two
//! consecutive samples has a noise of about 0.085 m / 0.05 s = 1.7 m/s per
//! axis, three times the 0.55 m/s threshold. We estimate velocity as the
//! least-squares slope of x(t) and y(t) over a centred window of 1 s
//! (about 21 samples): the slope's standard deviation is then
//! sigma * sqrt(12 / (n * W^2)) = 0.06 * sqrt(12 / 21) = 0.045 m/s per axis,
//! so a standing person exceeds 0.55 m/s with probability exp(-75), and a
//! dropout only thins the window instead of producing a jump. One second is
//! also the thesis's own sampling period (it resampled to 1 Hz), so the
//! segment boundaries land where the thesis's would. Runs shorter than
//! `min_duration` (a stumble, a turn) are absorbed by their neighbour.

use serde::{Deserialize, Serialize};

use super::types::{Point, Segment, SegmentKind, TrackSample};

/// How tracks split into stopped and moving segments (`calibration.segment`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SegmentConfig {
    /// Speed separating stopped from moving, m/s (thesis: 0.55).
    pub threshold: f64,
    /// Length of the velocity-smoothing window, seconds.
    pub window: f64,
    /// Runs shorter than this are merged into the previous run, seconds.
    pub min_duration: f64,
}

impl Default for SegmentConfig {
    fn default() -> Self {
        Self {
            threshold: 0.55,
            window: 1.0,
            min_duration: 0.5,
        }
    }
}

/// Least-squares velocity of samples (already in time order); `None` with
/// fewer than two distinct times.
pub(crate) fn ls_velocity<'a>(
    samples: impl Iterator<Item = &'a TrackSample> + Clone,
) -> Option<Point> {
    let (mut n, mut st, mut sx, mut sy) = (0.0, 0.0, 0.0, 0.0);
    for s in samples.clone() {
        n += 1.0;
        st += s.t;
        sx += s.x;
        sy += s.y;
    }
    if n < 2.0 {
        return None;
    }
    let (mt, mx, my) = (st / n, sx / n, sy / n);
    let (mut stt, mut stx, mut sty) = (0.0, 0.0, 0.0);
    for s in samples {
        let dt = s.t - mt;
        stt += dt * dt;
        stx += dt * (s.x - mx);
        sty += dt * (s.y - my);
    }
    (stt > 1e-12).then(|| Point::new(stx / stt, sty / stt))
}

/// Indices of the samples that are finite and strictly later than the
/// previous kept one: a tracker that repeats or reverses time is skipped.
pub(crate) fn valid_indices(samples: &[TrackSample]) -> Vec<usize> {
    let mut out = Vec::with_capacity(samples.len());
    let mut last = f64::NEG_INFINITY;
    for (i, s) in samples.iter().enumerate() {
        if s.is_finite() && s.t > last {
            out.push(i);
            last = s.t;
        }
    }
    out
}

/// Speed of each valid sample (centred window), `None` where undefined.
fn speeds(samples: &[TrackSample], valid: &[usize], window: f64) -> Vec<Option<f64>> {
    let half = window / 2.0;
    let (mut lo, mut hi) = (0usize, 0usize);
    let mut out = Vec::with_capacity(valid.len());
    for &i in valid {
        let t = samples[i].t;
        while samples[valid[lo]].t < t - half {
            lo += 1;
        }
        while hi < valid.len() && samples[valid[hi]].t <= t + half {
            hi += 1;
        }
        let win = valid[lo..hi].iter().map(|&j| &samples[j]);
        out.push(ls_velocity(win).map(Point::norm));
    }
    out
}

/// Segments of `samples` (time-ordered). Invalid samples (non-finite, time
/// not increasing) are ignored; segment indices refer to `samples`.
pub fn segment(samples: &[TrackSample], cfg: &SegmentConfig) -> Vec<Segment> {
    let valid = valid_indices(samples);
    if valid.is_empty() {
        return Vec::new();
    }
    let window = if cfg.window.is_finite() && cfg.window > 0.0 {
        cfg.window
    } else {
        SegmentConfig::default().window
    };
    let mut labels = Vec::with_capacity(valid.len());
    let mut prev = SegmentKind::Stopped;
    for v in speeds(samples, &valid, window) {
        let k = match v {
            Some(v) if v > cfg.threshold => SegmentKind::Moving,
            Some(_) => SegmentKind::Stopped,
            None => prev,
        };
        labels.push(k);
        prev = k;
    }
    absorb_short_runs(samples, &valid, &mut labels, cfg.min_duration);
    let mut out = Vec::new();
    let mut a = 0;
    while a < valid.len() {
        let mut b = a;
        while b + 1 < valid.len() && labels[b + 1] == labels[a] {
            b += 1;
        }
        let run = &valid[a..=b];
        let n = run.len() as f64;
        let (sx, sy) = run.iter().fold((0.0, 0.0), |(x, y), &j| {
            (x + samples[j].x, y + samples[j].y)
        });
        out.push(Segment {
            kind: labels[a],
            t0: samples[run[0]].t,
            t1: samples[run[run.len() - 1]].t,
            start: run[0],
            end: run[run.len() - 1],
            mean: Point::new(sx / n, sy / n),
        });
        a = b + 1;
    }
    out
}

/// Relabel runs shorter than `min` with the previous run's label (the first
/// run takes the next one's), so a flicker does not split a segment.
fn absorb_short_runs(
    samples: &[TrackSample],
    valid: &[usize],
    labels: &mut [SegmentKind],
    min: f64,
) {
    if min.is_nan() || min <= 0.0 {
        return;
    }
    let mut runs = Vec::new();
    let mut a = 0;
    while a < labels.len() {
        let mut b = a;
        while b + 1 < labels.len() && labels[b + 1] == labels[a] {
            b += 1;
        }
        runs.push((a, b));
        a = b + 1;
    }
    if runs.len() < 2 {
        return;
    }
    for r in 0..runs.len() {
        let (a, b) = runs[r];
        // A run lasts until the next run begins (covers dropouts at its end).
        let end_t = runs
            .get(r + 1)
            .map_or(samples[valid[b]].t, |&(na, _)| samples[valid[na]].t);
        if end_t - samples[valid[a]].t >= min {
            continue;
        }
        let fill = if a > 0 { labels[a - 1] } else { labels[b + 1] };
        labels[a..=b].iter_mut().for_each(|l| *l = fill);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(t0: f64, n: usize, hz: f64, p: Point, v: Point) -> Vec<TrackSample> {
        (0..n)
            .map(|i| {
                let dt = i as f64 / hz;
                TrackSample::new(t0 + dt, p.x + v.x * dt, p.y + v.y * dt)
            })
            .collect()
    }

    #[test]
    fn stop_walk_stop_gives_three_segments() {
        let mut s = line(0.0, 60, 20.0, Point::new(0.0, 0.0), Point::new(0.0, 0.0));
        s.extend(line(
            3.0,
            80,
            20.0,
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
        ));
        s.extend(line(
            7.0,
            60,
            20.0,
            Point::new(4.0, 0.0),
            Point::new(0.0, 0.0),
        ));
        let seg = segment(&s, &SegmentConfig::default());
        let kinds: Vec<_> = seg.iter().map(|s| s.kind).collect();
        assert_eq!(
            kinds,
            [
                SegmentKind::Stopped,
                SegmentKind::Moving,
                SegmentKind::Stopped
            ]
        );
        // The centred window puts the boundaries within half a window of truth.
        assert!((seg[1].t0 - 3.0).abs() < 0.5, "{}", seg[1].t0);
        assert!((seg[1].t1 - 7.0).abs() < 0.5, "{}", seg[1].t1);
        assert!(seg[2].mean.dist(Point::new(4.0, 0.0)) < 0.05);
        assert_eq!(seg[0].start, 0);
        assert_eq!(seg[2].end, s.len() - 1);
    }

    #[test]
    fn slow_drift_and_garbage_stay_one_stop() {
        let mut s = line(0.0, 200, 20.0, Point::new(1.0, 1.0), Point::new(0.3, 0.0));
        s[50].x = f64::NAN;
        s[51].t = s[49].t; // time not advancing: ignored
        let seg = segment(&s, &SegmentConfig::default());
        assert_eq!(seg.len(), 1);
        assert_eq!(seg[0].kind, SegmentKind::Stopped);
        assert!(segment(&[], &SegmentConfig::default()).is_empty());
    }

    #[test]
    fn a_short_burst_is_absorbed() {
        let mut s = line(0.0, 100, 20.0, Point::new(0.0, 0.0), Point::new(0.0, 0.0));
        // A 0.3 s jump of 0.4 m and back: a tracker glitch, not a walk.
        for x in s.iter_mut().skip(50).take(6) {
            x.x += 0.4;
        }
        let cfg = SegmentConfig {
            min_duration: 1.5,
            ..SegmentConfig::default()
        };
        let seg = segment(&s, &cfg);
        assert_eq!(seg.len(), 1, "{seg:?}");
    }
}

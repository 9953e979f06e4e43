//! Online estimation of a person's motion target by prefix DTW against typical trajectories (ch. 2.4.3.1).
//!
//! Each trajectory cluster c scores w_c = n_c * exp(-(d_c / sigma)^2 / 2),
//! n_c its size and d_c the open-ended DTW distance (metres, per path step)
//! of the walk so far to the cluster's medoid; the scores are summed per end
//! location and normalised into shares. The target is emitted once a share
//! passes `emit_share` (thesis: 50 %). The thesis does not say how distance
//! becomes weight. sigma = `sigma_scale` x the calibration's `spread`
//! (median distance of a walk's first 3 s to its own medoid), so the width
//! follows each store's data rather than a constant in metres. A wide
//! kernel lets every route leaving the same origin share the weight until
//! the routes diverge: on the synthetic shop (spread 0.12 m, tuning seed
//! 99) a fixed 0.4 m got 27 % of targets right within 3 s, 1.0 x spread
//! 71 %, 0.4 x spread (0.05 m) 82 %, and narrower kernels no more.
//!
//! Motion onset uses the same 0.55 m/s threshold as the offline
//! segmentation, over a trailing (causal) window of the same length; the
//! onset is dated half a window back, where the centred offline window
//! would have put it, so prefixes line up with the medoids' starts.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use super::MotionError;
use super::calibration::{Calibration, RoleCalibration};
use super::dtw::{DtwParams, dtw_open_end, fill_bins};
use super::segment::{SegmentConfig, ls_velocity};
use super::types::{Point, Role, SpatialState, TrackSample};

/// Settings of the online target estimate (thesis 2.4.3.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TargetParams {
    /// Kernel width on the DTW distance, as a multiple of the role's
    /// calibrated `spread`.
    pub sigma_scale: f64,
    /// Share a location needs before it is emitted.
    pub emit_share: f64,
    /// Resampled points of the walk needed before any estimate (1 s at 0.5 s
    /// bins): a single point only repeats the clusters' priors.
    pub min_points: usize,
}

impl Default for TargetParams {
    fn default() -> Self {
        Self {
            sigma_scale: 0.4,
            emit_share: 0.5,
            min_points: 2,
        }
    }
}

/// An emitted motion target and its share of the cluster weight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The estimated destination's landmark id.
    pub landmark: String,
    /// Its share of the summed cluster weight, above `emit_share`.
    pub share: f64,
    /// Time of the sample that produced it.
    pub t: f64,
}

/// Online tracker of one person: stopped/moving state, last stop, target.
#[derive(Debug, Clone)]
pub struct TargetEstimator {
    cal: RoleCalibration,
    seg: SegmentConfig,
    dtw: DtwParams,
    params: TargetParams,
    recent: VecDeque<TrackSample>,
    last_t: f64,
    moving: bool,
    at: Option<String>,
    move_start: f64,
    bins: Vec<(f64, f64, usize)>,
    scored: usize,
    current: Option<Estimate>,
    shares: Vec<(String, f64)>,
}

impl TargetEstimator {
    /// An estimator for `role` of a calibration; errors when the role is
    /// not in it.
    pub fn new(cal: &Calibration, role: Role, params: TargetParams) -> Result<Self, MotionError> {
        Ok(Self {
            cal: cal.role(role)?.clone(),
            seg: cal.segment,
            dtw: cal.dtw,
            params,
            recent: VecDeque::new(),
            last_t: f64::NEG_INFINITY,
            moving: false,
            at: None,
            move_start: 0.0,
            bins: Vec::new(),
            scored: 0,
            current: None,
            shares: Vec::new(),
        })
    }

    /// Feeds one sample; returns an estimate when one is first emitted for
    /// this move or changes landmark. Invalid or out-of-order samples are
    /// ignored.
    pub fn push(&mut self, s: TrackSample) -> Option<Estimate> {
        if !s.is_finite() || s.t <= self.last_t {
            return None;
        }
        self.last_t = s.t;
        let window = self.seg.window.max(1e-3);
        self.recent.push_back(s);
        while self.recent.front().is_some_and(|f| f.t < s.t - window) {
            self.recent.pop_front();
        }
        let span =
            self.recent.back().map_or(0.0, |b| b.t) - self.recent.front().map_or(0.0, |f| f.t);
        let speed = (span >= window / 2.0)
            .then(|| ls_velocity(self.recent.iter()))
            .flatten()
            .map(Point::norm);
        match (self.moving, speed) {
            (false, Some(v)) if v > self.seg.threshold => self.start_move(s.t - window / 2.0),
            (false, Some(_)) => {
                self.update_at();
                return None;
            }
            (false, None) => return None,
            (true, Some(v)) if v <= self.seg.threshold => {
                self.moving = false;
                self.current = None;
                self.shares.clear();
                self.update_at();
                return None;
            }
            (true, _) => self.add_to_prefix(s),
        }
        self.rescore(s.t)
    }

    fn start_move(&mut self, onset: f64) {
        self.moving = true;
        self.move_start = onset;
        self.bins.clear();
        self.scored = 0;
        self.current = None;
        self.shares.clear();
        let buffered: Vec<TrackSample> = self
            .recent
            .iter()
            .filter(|r| r.t >= onset)
            .copied()
            .collect();
        for r in buffered {
            self.add_to_prefix(r);
        }
    }

    fn add_to_prefix(&mut self, s: TrackSample) {
        let b = ((s.t - self.move_start) / self.dtw.checked_dt())
            .floor()
            .max(0.0) as usize;
        if b >= self.dtw.max_points.max(2) {
            return;
        }
        if self.bins.len() <= b {
            self.bins.resize(b + 1, (0.0, 0.0, 0));
        }
        self.bins[b].0 += s.x;
        self.bins[b].1 += s.y;
        self.bins[b].2 += 1;
    }

    fn update_at(&mut self) {
        let n = self.recent.len() as f64;
        let mean = self
            .recent
            .iter()
            .fold(Point::default(), |a, r| a.plus(r.pos()))
            .scale(1.0 / n);
        if let Some(stop) = self.cal.nearest_stop(mean) {
            self.at = Some(stop.landmark.clone());
        }
    }

    /// Scores the complete bins of the prefix, once per new complete bin.
    fn rescore(&mut self, t: f64) -> Option<Estimate> {
        let dt = self.dtw.checked_dt();
        let complete =
            (((t - self.move_start) / dt).floor().max(0.0) as usize).min(self.bins.len());
        if complete <= self.scored || complete < self.params.min_points.max(1) {
            return None;
        }
        self.scored = complete;
        let prefix = fill_bins(&self.bins[..complete]);
        let sigma = self.params.sigma_scale * self.cal.spread;
        self.shares = shares(&self.cal, &prefix, self.dtw.band, sigma);
        let (landmark, share) = self.shares.first()?.clone();
        if share <= self.params.emit_share {
            return None;
        }
        let changed = self.current.as_ref().is_none_or(|c| c.landmark != landmark);
        let est = Estimate { landmark, share, t };
        self.current = Some(est.clone());
        changed.then_some(est)
    }

    /// The current motion target, if one has been emitted for this move.
    pub fn current(&self) -> Option<&Estimate> {
        self.current.as_ref()
    }

    /// Shares of every end location at the last update, largest first.
    pub fn shares(&self) -> &[(String, f64)] {
        &self.shares
    }

    /// The abstracted state; `None` before the first stop was seen, while
    /// stopped with too little data.
    pub fn state(&self) -> Option<SpatialState> {
        if self.moving {
            Some(SpatialState::Moving {
                from: self.at.clone(),
                to: self.current.as_ref().map(|c| c.landmark.clone()),
            })
        } else {
            self.at.clone().map(|at| SpatialState::Stopped { at })
        }
    }

    /// Smoothed velocity over the trailing window (for projecting the
    /// person's position, ch. 2.4.4.4).
    pub fn velocity(&self) -> Option<Point> {
        ls_velocity(self.recent.iter())
    }

    /// Mean position over the trailing window.
    pub fn position(&self) -> Option<Point> {
        let n = self.recent.len();
        (n > 0).then(|| {
            self.recent
                .iter()
                .fold(Point::default(), |a, r| a.plus(r.pos()))
                .scale(1.0 / n as f64)
        })
    }
}

/// Share of each end location given a walk prefix, largest first (ties by name).
pub fn shares(
    cal: &RoleCalibration,
    prefix: &[Point],
    band: usize,
    sigma: f64,
) -> Vec<(String, f64)> {
    // A degenerate width (one-member clusters only) falls back to 5 cm.
    let sigma = if sigma.is_finite() && sigma > 1e-3 {
        sigma
    } else {
        0.05
    };
    // Log-space so that far-off walks (all weights underflowing) still rank.
    let logw: Vec<f64> = cal
        .trajectories
        .iter()
        .map(|tr| {
            let d = dtw_open_end(prefix, &tr.points, band);
            (tr.count.max(1) as f64).ln() - 0.5 * (d / sigma).powi(2)
        })
        .collect();
    let max = logw
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if !max.is_finite() {
        return Vec::new();
    }
    let mut acc: Vec<(String, f64)> = Vec::new();
    for (tr, lw) in cal.trajectories.iter().zip(&logw) {
        let w = if lw.is_finite() {
            (lw - max).exp()
        } else {
            0.0
        };
        match acc.iter_mut().find(|(l, _)| *l == tr.to) {
            Some(e) => e.1 += w,
            None => acc.push((tr.to.clone(), w)),
        }
    }
    let total: f64 = acc.iter().map(|e| e.1).sum();
    acc.iter_mut().for_each(|e| e.1 /= total);
    acc.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    acc
}

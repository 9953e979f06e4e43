//! Fitting and storing a store's motion calibration: stopping locations and typical trajectories per role.
//!
//! The edge fits this once from recorded tracks, saves it (serde), and
//! reuses it online. Stopping locations are named after the nearest
//! landmark, and two clusters with the same name are merged, so k may be
//! generous (default: one per landmark) and records carry only names.
//!
//! Tractability of the trajectory clustering: the distance matrix costs
//! n^2 / 2 DTW calls and n^2 * 4 bytes. Above `max_fit_segments` (default
//! 1500: ~1.1 M pairs, ~9 MB) the medoids are fitted on a seeded uniform
//! sample of that size; every segment is then assigned to its nearest
//! medoid (n * k calls), so the cluster sizes that weight the online
//! estimate still count all the data. A uniform sample of 1500 keeps, in
//! expectation, 30 members per cluster even for the rarest of 50 equally
//! likely routes, enough for a stable medoid.

use std::collections::BTreeMap;

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::MotionError;
use super::dtw::{DtwParams, dtw, dtw_open_end, resample};
use super::kmeans::kmeans;
use super::kmedoids::{DistMatrix, kmedoids};
use super::segment::{SegmentConfig, segment};
use super::types::{Landmark, Point, Role, SegmentKind, TrackSample, nearest_landmark};

/// The decision horizon the kernel width is measured at (the 3 s within
/// which the thesis's estimate usually settled).
const SPREAD_HORIZON: f64 = 3.0;

/// How [`Calibration::fit`] fits a store.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionConfig {
    /// Stopped/moving segmentation.
    pub segment: SegmentConfig,
    /// Trajectory resampling and DTW band.
    pub dtw: DtwParams,
    /// k of the stopping-location k-means; `None`: one per landmark.
    pub stop_k: Option<usize>,
    /// k of the trajectory k-medoids (thesis: 50 per role).
    pub trajectory_k: usize,
    /// Above this many moving segments, medoids are fitted on a seeded sample.
    pub max_fit_segments: usize,
    /// Iteration cap of k-means and k-medoids.
    pub max_iter: usize,
}

impl Default for MotionConfig {
    fn default() -> Self {
        Self {
            segment: SegmentConfig::default(),
            dtw: DtwParams::default(),
            stop_k: None,
            trajectory_k: 50,
            max_fit_segments: 1500,
            max_iter: 100,
        }
    }
}

/// A k-means centroid of stopped segments, named by its nearest landmark.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoppingLocation {
    /// The nearest landmark's id; clusters with the same name are merged.
    pub landmark: String,
    /// The centroid, metres, map frame.
    pub pos: Point,
    /// Stopped segments in the cluster.
    pub count: usize,
}

/// The medoid of a trajectory cluster, resampled at `DtwParams::dt`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TypicalTrajectory {
    /// The medoid's resampled positions, metres, map frame.
    pub points: Vec<Point>,
    /// Nearest stopping locations of the medoid's first and last point.
    pub from: String,
    /// Landmark of the stopping location nearest the last point.
    pub to: String,
    /// Moving segments in the cluster (the online estimate's prior weight).
    pub count: usize,
}

/// One role's fitted motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoleCalibration {
    /// Where this role stops.
    pub stops: Vec<StoppingLocation>,
    /// Its typical walks, up to `trajectory_k`.
    pub trajectories: Vec<TypicalTrajectory>,
    /// Median open-ended DTW distance (m) of the first 3 s of each fitted
    /// walk to its own medoid: how far, at decision time, a walk typically
    /// is from its route's typical trajectory; the online kernel width.
    pub spread: f64,
}

impl RoleCalibration {
    /// The stopping location closest to `p`.
    pub fn nearest_stop(&self, p: Point) -> Option<&StoppingLocation> {
        if !p.is_finite() {
            return None;
        }
        self.stops
            .iter()
            .min_by(|a, b| a.pos.dist(p).total_cmp(&b.pos.dist(p)))
    }
}

/// A store's fitted motion model (`docs/calibration.md`, `calibration`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// The segmentation and resampling used at fit time; online use must match.
    pub segment: SegmentConfig,
    /// The resampling and band used at fit time.
    pub dtw: DtwParams,
    /// Each role fitted apart.
    pub roles: BTreeMap<Role, RoleCalibration>,
}

impl Calibration {
    /// Fits every role in `tracks` (each a list of time-ordered tracks).
    pub fn fit<R: Rng + ?Sized>(
        tracks: &BTreeMap<Role, Vec<Vec<TrackSample>>>,
        landmarks: &[Landmark],
        cfg: &MotionConfig,
        rng: &mut R,
    ) -> Result<Self, MotionError> {
        if landmarks.is_empty() {
            return Err(MotionError::NoLandmarks);
        }
        if cfg.trajectory_k == 0 || cfg.max_fit_segments < 2 || cfg.stop_k == Some(0) {
            return Err(MotionError::Config(format!(
                "trajectory_k ({}) and stop_k ({:?}) must be >= 1, max_fit_segments ({}) >= 2",
                cfg.trajectory_k, cfg.stop_k, cfg.max_fit_segments
            )));
        }
        let mut roles = BTreeMap::new();
        for (&role, role_tracks) in tracks {
            roles.insert(role, fit_role(role, role_tracks, landmarks, cfg, rng)?);
        }
        Ok(Self {
            segment: cfg.segment,
            dtw: cfg.dtw,
            roles,
        })
    }

    /// One role's calibration, or [`MotionError::MissingRole`].
    pub fn role(&self, role: Role) -> Result<&RoleCalibration, MotionError> {
        self.roles.get(&role).ok_or(MotionError::MissingRole(role))
    }
}

fn fit_role<R: Rng + ?Sized>(
    role: Role,
    tracks: &[Vec<TrackSample>],
    landmarks: &[Landmark],
    cfg: &MotionConfig,
    rng: &mut R,
) -> Result<RoleCalibration, MotionError> {
    let mut stop_points = Vec::new();
    let mut walks = Vec::new();
    for track in tracks {
        for s in segment(track, &cfg.segment) {
            match s.kind {
                SegmentKind::Stopped => stop_points.push(s.mean),
                SegmentKind::Moving => {
                    let r = resample(&track[s.start..=s.end], &cfg.dtw);
                    if r.len() >= 2 {
                        walks.push(r);
                    }
                }
            }
        }
    }
    if stop_points.is_empty() {
        return Err(MotionError::NoStops(role));
    }
    let stops = fit_stops(&stop_points, landmarks, cfg, rng);
    let role_cal = RoleCalibration {
        stops,
        trajectories: Vec::new(),
        spread: 0.0,
    };
    let (trajectories, spread) = fit_trajectories(&walks, &role_cal, cfg, rng);
    Ok(RoleCalibration {
        trajectories,
        spread,
        ..role_cal
    })
}

fn fit_stops<R: Rng + ?Sized>(
    points: &[Point],
    landmarks: &[Landmark],
    cfg: &MotionConfig,
    rng: &mut R,
) -> Vec<StoppingLocation> {
    let k = cfg.stop_k.unwrap_or(landmarks.len());
    let km = kmeans(points, k, cfg.max_iter, rng);
    // Merge centroids that share a nearest landmark (count-weighted).
    let mut by_name: BTreeMap<String, (f64, f64, usize)> = BTreeMap::new();
    for (c, &n) in km.centroids.iter().zip(&km.counts) {
        let Some(l) = nearest_landmark(landmarks, *c) else {
            continue;
        };
        let e = by_name.entry(l.id.clone()).or_default();
        e.0 += c.x * n as f64;
        e.1 += c.y * n as f64;
        e.2 += n;
    }
    by_name
        .into_iter()
        .filter(|(_, v)| v.2 > 0)
        .map(|(landmark, (sx, sy, n))| StoppingLocation {
            landmark,
            pos: Point::new(sx / n as f64, sy / n as f64),
            count: n,
        })
        .collect()
}

fn fit_trajectories<R: Rng + ?Sized>(
    walks: &[Vec<Point>],
    role: &RoleCalibration,
    cfg: &MotionConfig,
    rng: &mut R,
) -> (Vec<TypicalTrajectory>, f64) {
    if walks.is_empty() {
        return (Vec::new(), 0.0);
    }
    let fit_idx: Vec<usize> = if walks.len() > cfg.max_fit_segments {
        let mut v = rand::seq::index::sample(rng, walks.len(), cfg.max_fit_segments).into_vec();
        v.sort_unstable();
        v
    } else {
        (0..walks.len()).collect()
    };
    let band = cfg.dtw.band;
    let d = DistMatrix::from_fn(fit_idx.len(), |i, j| {
        dtw(&walks[fit_idx[i]], &walks[fit_idx[j]], band)
    });
    let km = kmedoids(&d, cfg.trajectory_k, cfg.max_iter, rng);
    let medoids: Vec<&Vec<Point>> = km.medoids.iter().map(|&m| &walks[fit_idx[m]]).collect();
    let head = ((SPREAD_HORIZON / cfg.dtw.checked_dt()).round() as usize).max(2);
    let mut own: Vec<f64> = km
        .assignment
        .iter()
        .enumerate()
        .filter(|&(i, &c)| km.medoids[c] != i)
        .map(|(i, &c)| {
            let w = &walks[fit_idx[i]];
            dtw_open_end(&w[..head.min(w.len())], medoids[c], band)
        })
        .filter(|x| x.is_finite())
        .collect();
    own.sort_by(f64::total_cmp);
    let spread = own.get(own.len() / 2).copied().unwrap_or(0.0);
    let mut counts = vec![0usize; medoids.len()];
    if fit_idx.len() == walks.len() {
        for &a in &km.assignment {
            counts[a] += 1;
        }
    } else {
        for w in walks {
            let best = medoids
                .iter()
                .enumerate()
                .map(|(c, m)| (c, dtw(w, m, band)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((c, _)) = best {
                counts[c] += 1;
            }
        }
    }
    let name = |p: Option<&Point>| {
        p.and_then(|p| role.nearest_stop(*p))
            .map_or_else(String::new, |s| s.landmark.clone())
    };
    let typical = medoids
        .into_iter()
        .zip(counts)
        .filter(|(_, n)| *n > 0)
        .map(|(m, count)| TypicalTrajectory {
            from: name(m.first()),
            to: name(m.last()),
            points: m.clone(),
            count,
        })
        .collect();
    (typical, spread)
}

//! A small seeded generator of noisy walks between landmarks, with ground truth, for tests and benches.
//!
//! Walks follow gently curved paths (a quadratic Bezier with a random
//! sideways bow) with a smoothstep speed profile (people accelerate and
//! brake), sampled at 20 Hz with Gaussian position noise (6 cm) and random
//! dropouts, like the thesis's ceiling tracker. Not a simulator of
//! behaviour: who goes where is a random route or a script.

use rand::Rng;

use super::types::{Landmark, LandmarkKind, Point, TrackSample};

/// How walks are generated; the defaults imitate the thesis's tracker.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthConfig {
    /// Sampling rate, Hz (20).
    pub hz: f64,
    /// Standard deviation of the position noise per axis, metres.
    pub noise: f64,
    /// Probability that a sample is lost.
    pub dropout: f64,
    /// Probability per second that a dropout burst (0.3-1 s) starts.
    pub burst_rate: f64,
    /// Mean walking speed range, m/s.
    pub speed: (f64, f64),
    /// Dwell time range at each stop, seconds.
    pub dwell: (f64, f64),
    /// Standard deviation of where people stand around a stop, metres.
    pub stand_jitter: f64,
    /// Largest sideways bow of a path, as a share of its length.
    pub curve: f64,
}

impl Default for SynthConfig {
    fn default() -> Self {
        Self {
            hz: 20.0,
            noise: 0.06,
            dropout: 0.03,
            burst_rate: 0.05,
            speed: (0.8, 1.2),
            dwell: (3.0, 8.0),
            stand_jitter: 0.15,
            curve: 0.15,
        }
    }
}

/// One true move: departure, arrival, and the landmarks at both ends.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthMove {
    /// Seconds, departure.
    pub t_start: f64,
    /// Seconds, arrival.
    pub t_end: f64,
    /// Landmark left.
    pub from: String,
    /// Landmark reached.
    pub to: String,
}

/// One person's generated track and its ground truth.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthWalk {
    /// The noisy samples, time-ordered, dropouts left out.
    pub samples: Vec<TrackSample>,
    /// Every move made, in order.
    pub moves: Vec<SynthMove>,
}

/// The thesis's camera shop, 8 m x 11 m: door, middle, counter, three cameras.
pub fn shop_layout() -> Vec<Landmark> {
    vec![
        Landmark::new("door", LandmarkKind::Door, 0.5, 0.5),
        Landmark::new("middle", LandmarkKind::Area, 4.0, 5.0),
        Landmark::new("service_counter", LandmarkKind::Counter, 7.5, 1.0),
        Landmark::new("sony", LandmarkKind::Display, 0.5, 9.0),
        Landmark::new("nikon", LandmarkKind::Display, 4.0, 10.5),
        Landmark::new("canon", LandmarkKind::Display, 7.5, 8.0),
    ]
}

/// Where people stand to use a landmark: displays are looked at from 0.7 m
/// towards the room's centre; other places are stood on.
pub fn stand_point(landmarks: &[Landmark], l: &Landmark) -> Point {
    if l.kind != LandmarkKind::Display || landmarks.is_empty() {
        return l.pos;
    }
    let n = landmarks.len() as f64;
    let c = landmarks
        .iter()
        .fold(Point::default(), |a, l| a.plus(l.pos))
        .scale(1.0 / n);
    l.pos
        .plus(c.minus(l.pos).unit(1e-9).unwrap_or_default().scale(0.7))
}

pub(crate) fn gauss<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let u1 = rng.random::<f64>().max(1e-300);
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn uniform<R: Rng + ?Sized>(rng: &mut R, (a, b): (f64, f64)) -> f64 {
    a + (b - a) * rng.random::<f64>()
}

/// A walk along `route` (landmark id, dwell seconds) starting at `t0`.
/// Unknown ids are skipped.
pub fn walk_route<R: Rng + ?Sized>(
    landmarks: &[Landmark],
    route: &[(&str, f64)],
    t0: f64,
    cfg: &SynthConfig,
    rng: &mut R,
) -> SynthWalk {
    // The noiseless path as a function of time, piece by piece.
    enum Piece {
        Stay(Point),
        Go { a: Point, c: Point, b: Point },
    }
    let mut pieces: Vec<(f64, f64, Piece)> = Vec::new();
    let mut moves = Vec::new();
    let mut t = t0;
    let mut prev: Option<(String, Point)> = None;
    for &(id, dwell) in route {
        let Some(l) = landmarks.iter().find(|l| l.id == id) else {
            continue;
        };
        let j = cfg.stand_jitter;
        let at = stand_point(landmarks, l).plus(Point::new(j * gauss(rng), j * gauss(rng)));
        if let Some((from, a)) = prev.take() {
            let len = a.dist(at);
            let dur = len / uniform(rng, cfg.speed).max(0.1);
            let perp = Point::new(a.y - at.y, at.x - a.x);
            let bow = cfg.curve * (2.0 * rng.random::<f64>() - 1.0);
            let c = a.plus(at).scale(0.5).plus(perp.scale(bow));
            pieces.push((t, t + dur, Piece::Go { a, c, b: at }));
            moves.push(SynthMove {
                t_start: t,
                t_end: t + dur,
                from,
                to: id.to_string(),
            });
            t += dur;
        }
        pieces.push((t, t + dwell.max(0.0), Piece::Stay(at)));
        t += dwell.max(0.0);
        prev = Some((id.to_string(), at));
    }
    let hz = if cfg.hz > 0.0 { cfg.hz } else { 20.0 };
    let mut samples = Vec::new();
    let mut burst_until = f64::NEG_INFINITY;
    let mut k = 0usize;
    let mut tk = t0;
    for (p0, p1, piece) in &pieces {
        while tk <= *p1 {
            if rng.random::<f64>() < cfg.burst_rate / hz {
                burst_until = tk + uniform(rng, (0.3, 1.0));
            }
            let pos = match piece {
                Piece::Stay(p) => *p,
                Piece::Go { a, c, b } => {
                    let x = ((tk - p0) / (p1 - p0).max(1e-9)).clamp(0.0, 1.0);
                    let u = x * x * (3.0 - 2.0 * x);
                    a.scale((1.0 - u) * (1.0 - u))
                        .plus(c.scale(2.0 * u * (1.0 - u)))
                        .plus(b.scale(u * u))
                }
            };
            let lost = tk < burst_until || rng.random::<f64>() < cfg.dropout;
            if !lost {
                let (nx, ny) = (cfg.noise * gauss(rng), cfg.noise * gauss(rng));
                samples.push(TrackSample::new(tk, pos.x + nx, pos.y + ny));
            }
            k += 1;
            tk = t0 + k as f64 / hz;
        }
    }
    SynthWalk { samples, moves }
}

/// A random route of `n_moves` moves among `allowed` landmark ids, never
/// staying put, with dwell times drawn from `cfg.dwell`.
pub fn random_walk<R: Rng + ?Sized>(
    landmarks: &[Landmark],
    allowed: &[&str],
    n_moves: usize,
    t0: f64,
    cfg: &SynthConfig,
    rng: &mut R,
) -> SynthWalk {
    if allowed.is_empty() {
        return SynthWalk {
            samples: Vec::new(),
            moves: Vec::new(),
        };
    }
    let mut route = Vec::with_capacity(n_moves + 1);
    let mut cur = rng.random_range(0..allowed.len());
    for _ in 0..=n_moves {
        route.push((allowed[cur], uniform(rng, cfg.dwell)));
        if allowed.len() > 1 {
            cur = (cur + 1 + rng.random_range(0..allowed.len() - 1)) % allowed.len();
        }
    }
    walk_route(landmarks, &route, t0, cfg, rng)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn walks_are_seeded_noisy_and_truthful() {
        let lm = shop_layout();
        let ids = ["door", "sony", "canon"];
        let cfg = SynthConfig::default();
        let a = random_walk(&lm, &ids, 4, 10.0, &cfg, &mut ChaCha8Rng::seed_from_u64(5));
        let b = random_walk(&lm, &ids, 4, 10.0, &cfg, &mut ChaCha8Rng::seed_from_u64(5));
        assert_eq!(a, b);
        assert_eq!(a.moves.len(), 4);
        assert!(
            a.moves
                .windows(2)
                .all(|w| w[0].to == w[1].from && w[0].to != w[0].from)
        );
        assert!(a.samples.windows(2).all(|w| w[1].t > w[0].t));
        // Dropouts: fewer samples than 20 Hz over the whole span.
        let span = a.samples.last().map_or(0.0, |s| s.t) - 10.0;
        assert!((a.samples.len() as f64) < span * 20.0 * 0.99);
        // Arrival is where the truth says.
        let last = &a.moves[3];
        let l = lm
            .iter()
            .find(|l| l.id == last.to)
            .map(|l| stand_point(&lm, l));
        let s = a
            .samples
            .iter()
            .find(|s| s.t > last.t_end + 1.0)
            .map(|s| s.pos());
        assert!(s.zip(l).is_some_and(|(s, l)| s.dist(l) < 0.8));
    }
}

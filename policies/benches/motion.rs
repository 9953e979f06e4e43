//! Motion abstraction costs: DTW k-medoids over 1000 walks, and one online target update.
//!
//! Run: `cargo bench -p hri-policies --bench motion`.

// criterion_group! defines a public function it cannot document.
#![allow(missing_docs)]

use std::collections::BTreeMap;
use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use hri_policies::motion::shares;
use hri_policies::motion::synth::{SynthConfig, SynthWalk, random_walk, shop_layout};
use hri_policies::motion::{
    Calibration, MotionConfig, Role, SegmentKind, TargetEstimator, TargetParams, segment,
};
use hri_policies::motion::{DistMatrix, kmedoids};
use hri_policies::motion::{DtwParams, dtw, resample};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const IDS: [&str; 6] = [
    "door",
    "middle",
    "service_counter",
    "sony",
    "nikon",
    "canon",
];

fn walks(n: usize, seed: u64) -> Vec<SynthWalk> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let lm = shop_layout();
    (0..n)
        .map(|i| {
            random_walk(
                &lm,
                &IDS,
                6,
                1000.0 * i as f64,
                &SynthConfig::default(),
                &mut rng,
            )
        })
        .collect()
}

fn moving_segments(ws: &[SynthWalk], p: &DtwParams) -> Vec<Vec<hri_policies::motion::Point>> {
    let cfg = MotionConfig::default().segment;
    ws.iter()
        .flat_map(|w| {
            segment(&w.samples, &cfg)
                .into_iter()
                .filter(|s| s.kind == SegmentKind::Moving)
                .map(|s| resample(&w.samples[s.start..=s.end], p))
                .collect::<Vec<_>>()
        })
        .collect()
}

fn bench_kmedoids(c: &mut Criterion) {
    let p = DtwParams::default();
    let mut segs = moving_segments(&walks(170, 1), &p);
    segs.truncate(1000);
    assert_eq!(segs.len(), 1000);
    let mean_len = segs.iter().map(Vec::len).sum::<usize>() as f64 / 1000.0;
    eprintln!(
        "1000 walks, mean {mean_len:.1} resampled points, band {}",
        p.band
    );
    let mut g = c.benchmark_group("motion");
    g.sample_size(10);
    g.bench_function("dtw_matrix_1000", |b| {
        b.iter(|| DistMatrix::from_fn(segs.len(), |i, j| dtw(&segs[i], &segs[j], p.band)))
    });
    let d = DistMatrix::from_fn(segs.len(), |i, j| dtw(&segs[i], &segs[j], p.band));
    g.bench_function("kmedoids_k50_on_1000", |b| {
        b.iter(|| kmedoids(black_box(&d), 50, 100, &mut ChaCha8Rng::seed_from_u64(2)))
    });
    g.finish();
}

fn bench_target_update(c: &mut Criterion) {
    let ws = walks(170, 3);
    let mut tracks = BTreeMap::new();
    tracks.insert(
        Role::Customer,
        ws.iter().map(|w| w.samples.clone()).collect(),
    );
    let cal = Calibration::fit(
        &tracks,
        &shop_layout(),
        &MotionConfig::default(),
        &mut ChaCha8Rng::seed_from_u64(4),
    )
    .expect("fit");
    let n_typical = cal.role(Role::Customer).map_or(0, |r| r.trajectories.len());
    // Feed a fresh walk up to 2.4 s into its first move, so the next samples
    // complete the prefix's fifth bin and trigger a full rescoring.
    let w = &walks(1, 5)[0];
    let m = &w.moves[0];
    let mut est =
        TargetEstimator::new(&cal, Role::Customer, TargetParams::default()).expect("role");
    let mut rest = w.samples.iter().skip_while(|s| s.t < m.t_start + 2.4);
    for s in w.samples.iter().take_while(|s| s.t < m.t_start + 2.4) {
        est.push(*s);
    }
    let batch: Vec<_> = rest.by_ref().take(20).copied().collect();
    eprintln!("{n_typical} typical trajectories");
    let rc = cal.role(Role::Customer).expect("role");
    let prefix = resample(
        &w.samples
            .iter()
            .filter(|s| s.t >= m.t_start && s.t < m.t_start + 3.0)
            .copied()
            .collect::<Vec<_>>(),
        &cal.dtw,
    );
    let sigma = TargetParams::default().sigma_scale * rc.spread;
    c.bench_function("target_rescore_3s_prefix", |b| {
        b.iter(|| shares(black_box(rc), black_box(&prefix), cal.dtw.band, sigma))
    });
    c.bench_function("target_update_1s_of_samples", |b| {
        b.iter_batched(
            || est.clone(),
            |mut e| {
                for s in &batch {
                    black_box(e.push(*s));
                }
                e
            },
            BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, bench_kmedoids, bench_target_update);
criterion_main!(benches);

//! Decode + sanitize throughput of tracker frames with 30 people: the
//! agent's hottest input path (20 Hz per shop).

// criterion_group! defines a public function it cannot document.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hri_shared::sensor::{
    Limits, Role, Sanitizer, SensorMessage, TOPIC_TRACKS, TrackFrame, TrackedPerson,
};

fn frames(n: usize, people: usize) -> Vec<Vec<u8>> {
    (0..n)
        .map(|i| {
            let t = i as f64 * 0.05;
            let frame = TrackFrame {
                t,
                people: (0..people)
                    .map(|p| TrackedPerson {
                        id: format!("{}", 100 + p),
                        role: if p == 0 {
                            Role::Shopkeeper
                        } else {
                            Role::Customer
                        },
                        x: p as f64 * 0.7 + 0.05 * t,
                        y: (p % 5) as f64 - 0.03 * t,
                        theta: (p as f64 * 0.37).sin(),
                    })
                    .collect(),
            };
            SensorMessage::Tracks(frame).to_json()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let bodies = frames(1000, 30);
    let bytes: usize = bodies.iter().map(Vec::len).sum();
    let mut g = c.benchmark_group("sensor");
    g.throughput(Throughput::Elements(bodies.len() as u64));
    g.bench_function("decode_sanitize_1000_frames_30_people", |b| {
        b.iter(|| {
            let mut s = Sanitizer::new(Limits::default());
            for body in &bodies {
                let r = s.decode(TOPIC_TRACKS, body);
                std::hint::black_box(&r);
            }
            assert_eq!(s.stats().total_skipped(), 0);
        })
    });
    g.throughput(Throughput::Bytes(bytes as u64));
    g.bench_function("decode_only_1000_frames_30_people", |b| {
        b.iter(|| {
            for body in &bodies {
                let r = hri_shared::sensor::decode(TOPIC_TRACKS, body);
                std::hint::black_box(&r);
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

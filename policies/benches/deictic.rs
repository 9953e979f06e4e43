//! One deictic selection with 50 people in view.

// criterion_group! defines a public function it cannot document.
#![allow(missing_docs)]

use std::collections::BTreeMap;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hri_policies::deictic::Scenario;
use hri_policies::deictic::{Hall, generate_scene};
use hri_policies::deictic::{Params, Point, Pose, refer_to_product, select};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn selection(c: &mut Criterion) {
    let hall = Hall {
        side: 15.0,
        mean_people: 50.0,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(50);
    // A scene with exactly 50 people tracked.
    let scene = loop {
        let s = generate_scene(&mut rng, Scenario::OpenUnknown, &hall);
        if s.people.len() == 50 {
            break s;
        }
    };
    let params = Params::default();
    c.bench_function("deictic select, 50 people", |b| {
        b.iter(|| select(black_box(&scene), black_box(&params)))
    });
    let people: Vec<Point> = scene.people.iter().map(|p| p.position).collect();
    let attrs = BTreeMap::from([("near".to_string(), "window".to_string())]);
    c.bench_function("deictic refer_to_product, 50 people", |b| {
        b.iter(|| {
            refer_to_product(
                black_box(Pose::new(7.5, 7.5, 0.0)),
                black_box(Point::new(12.0, 9.0)),
                "Nikon",
                &attrs,
                black_box(&people),
                &params,
            )
        })
    });
}

criterion_group!(benches, selection);
criterion_main!(benches);

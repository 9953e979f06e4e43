//! One DNN-3-AM training step and one tract decision at the thesis' shapes:
//! 3 steps of 1240-dim joint state vectors (1000 LSA + 200 keywords + 40
//! spatial), 800 robot actions, hidden sizes from `NetConfig::default()`.
//!
//! After criterion, the step is timed like its peer times JAX's (median
//! of 30 steps after a warm-up) and `peers/train_peer.py` runs the same
//! step in JAX (jit, CPU, one core) in the same run, printing both and the
//! ratio; without JAX it says how to get it (`pip install jax`).
//!
//! `cargo bench -p hri-policies --bench nn` (the bench profile: release,
//! README's benchmark table); `taskset -c 0` in front for a one-core
//! figure (the peer pins itself to one core). Where a release build of
//! tract does not finish (2 loaded cores), the dev build with our crate
//! alone optimized as release would: `cargo bench --profile dev --bench nn
//! --config 'profile.dev.package.hri-policies.opt-level=3'`.

// criterion_group! defines a public function it cannot document.
#![allow(missing_docs)]

use std::hint::black_box;
use std::process::Command;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use hri_policies::nn::{Adam, Arch, Net, NetConfig, onnx, train_step};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const DIM: usize = 1240;
const STEPS: usize = 3;
const CLASSES: usize = 800;
const BATCH: usize = 256;
/// Timed steps for the median beside JAX's (the peer's own default).
const STEP_RUNS: usize = 30;

fn real_net(rng: &mut ChaCha8Rng) -> Net {
    Net::new(
        Arch::Dnn3Am,
        DIM,
        STEPS,
        CLASSES,
        &NetConfig::default(),
        rng,
    )
    .expect("valid shapes")
}

fn inputs(rng: &mut ChaCha8Rng, batch: usize) -> Vec<f32> {
    (0..batch * STEPS * DIM)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut net = real_net(&mut rng);
    // A few distinct mini-batches, as in an epoch.
    let batches: Vec<(Vec<f32>, Vec<u32>)> = (0..4)
        .map(|_| {
            let x = inputs(&mut rng, BATCH);
            (
                x,
                (0..BATCH)
                    .map(|_| rng.random_range(0..CLASSES as u32))
                    .collect(),
            )
        })
        .collect();
    let mut adam = Adam::new(&net, 1e-3);
    let mut group = c.benchmark_group("nn");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(15));
    let mut i = 0;
    group.bench_function("train_step_dnn3am_batch256", |b| {
        b.iter(|| {
            i += 1;
            let (x, y) = &batches[i % batches.len()];
            train_step(&mut net, &mut adam, black_box(x), y, BATCH).expect("step")
        })
    });
    // The figure set beside JAX's: timed as train_peer.py times its step,
    // in wall time and in CPU time (on a loaded machine the wall time
    // mostly says how long the step waited for its core).
    let (mut steps, mut cpu): (Vec<f64>, Vec<f64>) = (0..STEP_RUNS)
        .map(|_| {
            i += 1;
            let (x, y) = &batches[i % batches.len()];
            let (t, c) = (Instant::now(), thread_cpu_ms());
            black_box(train_step(&mut net, &mut adam, black_box(x), y, BATCH).expect("step"));
            (t.elapsed().as_secs_f64() * 1e3, thread_cpu_ms() - c)
        })
        .unzip();
    steps.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    let (step_ms, step_cpu_ms) = (steps[steps.len() / 2], cpu[cpu.len() / 2]);

    let predictor = onnx::OnnxPredictor::load(&onnx::export(&net)).expect("own export loads");
    let one = inputs(&mut rng, 1);
    group
        .sample_size(100)
        .measurement_time(Duration::from_secs(5));
    group.bench_function("tract_decision_dnn3am_batch1", |b| {
        b.iter(|| predictor.predict(black_box(&one), 1).expect("predict"))
    });
    group.bench_function("own_forward_dnn3am_batch1", |b| {
        b.iter(|| net.forward(black_box(&one), 1).expect("forward"))
    });
    group.finish();

    // Tail latency, which criterion does not report: 2000 single decisions.
    let mut times: Vec<Duration> = (0..2000)
        .map(|_| {
            let t = Instant::now();
            black_box(predictor.predict(black_box(&one), 1).expect("predict"));
            t.elapsed()
        })
        .collect();
    times.sort();
    let pct = |p: f64| times[((times.len() - 1) as f64 * p) as usize].as_secs_f64() * 1e6;
    println!(
        "tract decision (batch 1, 2000 runs): p50 {:.1} us, p99 {:.1} us (onnxruntime: the decision bench)",
        pct(0.5),
        pct(0.99)
    );
    println!(
        "DNN-3-AM training step, batch {BATCH}: median {step_ms:.2} ms wall, {step_cpu_ms:.2} ms CPU over {STEP_RUNS} steps"
    );
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/peers/train_peer.py");
    let peer = Command::new("python3")
        .arg(script)
        .args(["--steps", &STEP_RUNS.to_string()])
        .args(["--rust-step-ms", &format!("{step_ms:.3}")])
        .args(["--rust-step-cpu-ms", &format!("{step_cpu_ms:.3}")])
        .status();
    match peer {
        Ok(s) if s.success() => {}
        other => {
            println!("JAX peer not run ({other:?}): `pip install jax`, then run this bench again")
        }
    }
}

/// This thread's time on a CPU in ms (Linux `/proc/thread-self/schedstat`;
/// NaN elsewhere, and the peer then prints no CPU ratio).
fn thread_cpu_ms() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns / 1e6)
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Runs DNN-3-AM training steps at the bench's shapes (`benches/nn.rs`)
//! without criterion, tract or the JAX peer: for `perf record`, and for
//! A/B runs of two builds on this loaded machine, where the step's CPU
//! time (not its wall time) is what can be compared; the weights' hash
//! after the steps says whether a change kept every bit.
#![allow(missing_docs)]
use hri_policies::nn::{Adam, Arch, Net, NetConfig, train_step};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

fn main() {
    let n: usize = std::env::args().nth(1).map_or(40, |s| s.parse().unwrap());
    let (dim, steps, classes, batch) = (1240, 3, 800, 256);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut net = Net::new(
        Arch::Dnn3Am,
        dim,
        steps,
        classes,
        &NetConfig::default(),
        &mut rng,
    )
    .unwrap();
    let x: Vec<f32> = (0..batch * steps * dim)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    let y: Vec<u32> = (0..batch)
        .map(|_| rng.random_range(0..classes as u32))
        .collect();
    let mut adam = Adam::new(&net, 1e-3);
    let (mut t, mut cpu): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|_| {
            let (s, c) = (Instant::now(), thread_cpu_ms());
            train_step(&mut net, &mut adam, &x, &y, batch).unwrap();
            (s.elapsed().as_secs_f64() * 1e3, thread_cpu_ms() - c)
        })
        .unzip();
    t.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    let sum: u64 = net
        .tensors()
        .iter()
        .flat_map(|t| t.iter())
        .fold(0u64, |h, v| h.rotate_left(5) ^ u64::from(v.to_bits()));
    println!(
        "median {:.2} ms wall, {:.2} ms CPU over {n}, weights hash {sum:016x}",
        t[n / 2],
        cpu[n / 2]
    );
}

/// This thread's time on a CPU (Linux: `/proc/thread-self/schedstat`).
fn thread_cpu_ms() -> f64 {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap();
    s.split_whitespace().next().unwrap().parse::<f64>().unwrap() / 1e6
}

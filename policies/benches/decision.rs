//! One live decision through tract against onnxruntime on the same ONNX
//! file, in the same run: a DNN-3-AM at the thesis' shapes (3 steps of
//! 1240-dim joint state vectors, 800 robot actions), batch 1, p50 and p99
//! over 2,000 decisions each. The peer is `peers/nn_peer.py`, started
//! by this bench on the file it wrote; without Python's onnxruntime the
//! bench prints tract's figures and how to get the peer (`pip install
//! onnxruntime`).
//!
//! `cargo bench -p hri-policies --bench decision` (the bench profile:
//! release, README's benchmark table)
//! (`taskset -c 0` in front for a one-core figure; the peer pins itself).

use std::hint::black_box;
use std::process::Command;
use std::time::{Duration, Instant};

use hri_policies::nn::{Arch, Net, NetConfig, onnx};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tract_onnx::prelude::*;

const RUNS: usize = 2000;

fn percentiles(mut times: Vec<Duration>) -> (f64, f64) {
    times.sort();
    let at = |p: f64| times[((times.len() - 1) as f64 * p) as usize].as_secs_f64() * 1e6;
    (at(0.5), at(0.99))
}

fn timed(mut f: impl FnMut()) -> (f64, f64) {
    for _ in 0..100 {
        f();
    }
    percentiles(
        (0..RUNS)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed()
            })
            .collect(),
    )
}

fn main() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let net = Net::new(Arch::Dnn3Am, 1240, 3, 800, &NetConfig::default(), &mut rng)
        .expect("valid shapes");
    let bytes = onnx::export(&net);
    let path = std::env::temp_dir().join(format!("hri-decision-{}.onnx", std::process::id()));
    std::fs::write(&path, &bytes).expect("write the ONNX file");
    let t = Instant::now();
    let p = onnx::OnnxPredictor::load(&bytes).expect("own export loads");
    let load_ms = t.elapsed().as_secs_f64() * 1e3;
    let x: Vec<f32> = (0..3 * 1240).map(|_| rng.random_range(-1.0..1.0)).collect();

    let (p50, p99) = timed(|| {
        black_box(p.predict(black_box(&x), 1).expect("predict"));
    });
    let (f50, f99) = timed(|| {
        black_box(
            p.predict_one_with(|input| input.copy_from_slice(black_box(&x)))
                .expect("predict"),
        );
    });
    // The plan as it was before issue 17: batch symbolic, a new state per
    // run, the input copied into a new tensor.
    let symbolic = tract_onnx::onnx()
        .model_for_read(&mut &bytes[..])
        .and_then(|m| m.into_optimized())
        .and_then(|m| m.into_runnable())
        .expect("symbolic plan");
    let (b50, b99) = timed(|| {
        let t = Tensor::from_shape(&[1, 3, 1240], black_box(&x)).expect("tensor");
        black_box(symbolic.run(tvec!(t.into())).expect("run"));
    });
    let (s50, _) = timed(|| {
        black_box(
            p.predict(black_box(&[x.clone(), x.clone()].concat()), 2)
                .expect("predict"),
        );
    });
    println!("tract, DNN-3-AM, batch 1, {RUNS} decisions (plan built once in {load_ms:.0} ms):");
    println!("  symbolic plan (before):  p50 {b50:.1} us, p99 {b99:.1} us");
    println!("  predict(&x, 1):          p50 {p50:.1} us, p99 {p99:.1} us");
    println!("  predict_one_with(fill):  p50 {f50:.1} us, p99 {f99:.1} us");
    println!(
        "  symbolic plan, batch 2:  p50 {s50:.1} us ({:.1} us per decision)",
        s50 / 2.0
    );

    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/peers/nn_peer.py");
    let peer = Command::new("python3")
        .arg(script)
        .arg("--onnx")
        .arg(&path)
        .args(["--decisions", &RUNS.to_string()])
        .args(["--tract-p50-us", &format!("{f50:.1}")])
        .args(["--tract-p99-us", &format!("{f99:.1}")])
        .status();
    match peer {
        Ok(s) if s.success() => {}
        other => println!(
            "peer not run ({other:?}): `pip install onnxruntime`, then run this bench again"
        ),
    }
    let _ = std::fs::remove_file(&path);
}

//! Writes a DNN-3-AM at the thesis' shapes (3 steps of 1240-dim joint state
//! vectors, 800 robot actions), seed 0, as ONNX: the model the peer script
//! `benches/peers/nn_peer.py` runs with onnxruntime.
//!
//! `cargo run -p hri-policies --example nn_export -- /tmp/dnn3am.onnx`

use hri_policies::nn::{Arch, Net, NetConfig, onnx};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).ok_or("usage: nn_export OUT.onnx")?;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let net = Net::new(Arch::Dnn3Am, 1240, 3, 800, &NetConfig::default(), &mut rng)?;
    std::fs::write(&path, onnx::export(&net))?;
    println!("wrote {path}: {} parameters", net.parameter_count());
    Ok(())
}

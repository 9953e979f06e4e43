//! tract must give the training code's probabilities and attention.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{OnnxPredictor, export};
use crate::nn::{Activation, Arch, Net, NetConfig, NnError};

fn max_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

#[test]
fn tract_matches_forward_on_many_inputs_for_every_arch() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (dim, steps, classes) = (17, 3, 9);
    let variants = [
        (Arch::Dnn1, false),
        (Arch::Dnn3, false),
        (Arch::Dnn3Am, false),
        (Arch::Dnn3Am, true),
    ];
    for (arch, with_last) in variants {
        for activation in [Activation::Relu, Activation::Tanh] {
            let cfg = NetConfig {
                hidden: vec![12, 8],
                head_hidden: vec![10],
                activation,
                context_with_last: with_last,
            };
            let net = Net::new(arch, dim, steps, classes, &cfg, &mut rng).unwrap();
            let onnx = OnnxPredictor::load(&export(&net)).unwrap();
            assert_eq!(
                (onnx.steps(), onnx.dim(), onnx.classes()),
                (steps, dim, classes)
            );
            // Several batch sizes through the one plan (symbolic batch).
            for batch in [1, 7, 64] {
                let x: Vec<f32> = (0..batch * steps * dim)
                    .map(|_| rng.random_range(-3.0..3.0))
                    .collect();
                let want = net.forward(&x, batch).unwrap();
                let (probs, attention) = onnx.predict(&x, batch).unwrap();
                let d = max_diff(&probs, &want.probs);
                assert!(
                    d < 1e-5,
                    "{arch:?} {activation:?} last {with_last} batch {batch}: probs differ by {d}"
                );
                match (attention, want.attention) {
                    (Some(a), Some(w)) => assert!(max_diff(&a, &w) < 1e-5),
                    (None, None) => assert_ne!(arch, Arch::Dnn3Am),
                    other => panic!("{arch:?}: attention presence differs: {other:?}"),
                }
            }
        }
    }
}

#[test]
fn attention_free_trunk_exports_too() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let cfg = NetConfig {
        hidden: vec![],
        head_hidden: vec![],
        ..Default::default()
    };
    for arch in [Arch::Dnn1, Arch::Dnn3, Arch::Dnn3Am] {
        // The default config extends DNN-3-AM's context with the last step.
        let net = Net::new(arch, 5, 3, 4, &cfg, &mut rng).unwrap();
        assert_eq!(net.context_with_last, arch == Arch::Dnn3Am);
        let onnx = OnnxPredictor::load(&export(&net)).unwrap();
        let x: Vec<f32> = (0..2 * 15).map(|i| (i as f32 * 0.37).sin()).collect();
        let (p, _) = onnx.predict(&x, 2).unwrap();
        assert!(
            max_diff(&p, &net.forward(&x, 2).unwrap().probs) < 1e-5,
            "{arch:?}"
        );
    }
}

#[test]
fn garbage_and_foreign_models_are_typed_errors() {
    for bytes in [
        &b""[..],
        b"\xff\xff\xff\xff not onnx at all",
        &[0x0a, 0x05, 1, 2],
    ] {
        assert!(
            matches!(OnnxPredictor::load(bytes), Err(NnError::Onnx(_))),
            "{bytes:?}"
        );
    }
    // A valid export with its tail cut off.
    let net = Net::new(
        Arch::Dnn3Am,
        4,
        3,
        2,
        &NetConfig::default(),
        &mut ChaCha8Rng::seed_from_u64(0),
    )
    .unwrap();
    let bytes = export(&net);
    assert!(matches!(
        OnnxPredictor::load(&bytes[..bytes.len() / 2]),
        Err(NnError::Onnx(_))
    ));
}

#[test]
fn predict_rejects_bad_inputs_without_panicking() {
    let cfg = NetConfig {
        hidden: vec![3],
        head_hidden: vec![],
        ..Default::default()
    };
    let net = Net::new(
        Arch::Dnn3Am,
        4,
        3,
        2,
        &cfg,
        &mut ChaCha8Rng::seed_from_u64(0),
    )
    .unwrap();
    let onnx = OnnxPredictor::load(&export(&net)).unwrap();
    assert!(matches!(
        onnx.predict(&[0.0; 11], 1),
        Err(NnError::Shape { .. })
    ));
    let mut x = vec![0.0; 12];
    x[5] = f32::NAN;
    assert_eq!(onnx.predict(&x, 1), Err(NnError::NonFinite("input")));
    assert_eq!(onnx.predict(&[], 0), Ok((vec![], Some(vec![]))));
}

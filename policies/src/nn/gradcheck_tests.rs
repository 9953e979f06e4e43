//! Finite-difference check of every parameter tensor's gradient, for each
//! architecture.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::dropout::{Dropout, Masks};
use super::grads::Tape;
use super::pool::Pool;
use super::{Activation, Arch, Net, NetConfig};

fn loss(net: &Net, x: &[f32], y: &[u32], batch: usize) -> f64 {
    Tape::forward(net, x, batch).loss(y, net.classes)
}

fn loss_masked(net: &Net, x: &[f32], y: &[u32], batch: usize, masks: &Masks) -> f64 {
    Tape::forward_masked(net, x, batch, masks.clone()).loss(y, net.classes)
}

/// Compares analytic and central-difference gradients element by element;
/// returns how many elements were checked.
fn check(arch: Arch, activation: Activation, eps: f32, seed: u64) -> usize {
    check_with(arch, activation, eps, seed, false)
}

fn check_with(arch: Arch, activation: Activation, eps: f32, seed: u64, with_last: bool) -> usize {
    check_dropped(arch, activation, eps, seed, with_last, Dropout::NONE)
}

/// [`check_with`] under one fixed draw of dropout masks at `rates`.
fn check_dropped(
    arch: Arch,
    activation: Activation,
    eps: f32,
    seed: u64,
    with_last: bool,
    rates: Dropout,
) -> usize {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (dim, steps, classes, batch) = (4, 3, 3, 5);
    let cfg = NetConfig {
        hidden: vec![5, 4],
        head_hidden: vec![4],
        activation,
        context_with_last: with_last,
    };
    let mut net = Net::new(arch, dim, steps, classes, &cfg, &mut rng).unwrap();
    // Non-zero biases, so their gradients matter as much as the weights'.
    for t in net.tensors_mut() {
        t.iter_mut().for_each(|v| *v += rng.random_range(-0.3..0.3));
    }
    let x: Vec<f32> = (0..batch * steps * dim)
        .map(|_| rng.random_range(-1.5..1.5))
        .collect();
    let y: Vec<u32> = (0..batch)
        .map(|_| rng.random_range(0..classes as u32))
        .collect();
    let masks = Masks::draw(&net, batch, rates, &mut rng);
    assert_eq!(masks.input.is_some(), rates.input > 0.0);
    let loss =
        |net: &Net, x: &[f32], y: &[u32], batch: usize| loss_masked(net, x, y, batch, &masks);
    let grads = Tape::forward_masked(&net, &x, batch, masks.clone()).backward(&net, &y);
    let names = net.tensor_names();
    assert_eq!(grads.len(), names.len());
    let mut checked = 0;
    for (ti, name) in names.iter().enumerate() {
        assert_eq!(grads[ti].len(), net.tensors()[ti].len(), "{name}");
        let mut nonzero = false;
        for (j, &analytic) in grads[ti].iter().enumerate() {
            let orig = net.tensors()[ti][j];
            net.tensors_mut()[ti][j] = orig + eps;
            let up = loss(&net, &x, &y, batch);
            net.tensors_mut()[ti][j] = orig - eps;
            let down = loss(&net, &x, &y, batch);
            net.tensors_mut()[ti][j] = orig;
            let numeric = ((up - down) / (2.0 * eps as f64)) as f32;
            let tol = 2e-3 + 2e-2 * numeric.abs().max(analytic.abs());
            assert!(
                (numeric - analytic).abs() <= tol,
                "{arch:?} {activation:?} last {with_last} {name}[{j}]: analytic {analytic} vs numeric {numeric}"
            );
            nonzero |= analytic.abs() > 1e-4;
            checked += 1;
        }
        assert!(
            nonzero,
            "{arch:?} {name}: all gradients vanish, the check would prove nothing"
        );
    }
    checked
}

#[test]
fn dnn1_gradients_match_finite_differences() {
    assert!(check(Arch::Dnn1, Activation::Tanh, 1e-2, 1) > 50);
    check(Arch::Dnn1, Activation::Relu, 1e-3, 2);
}

#[test]
fn dnn3_gradients_match_finite_differences() {
    assert!(check(Arch::Dnn3, Activation::Tanh, 1e-2, 3) > 80);
    check(Arch::Dnn3, Activation::Relu, 1e-3, 4);
}

#[test]
fn dnn3_am_gradients_match_finite_differences() {
    assert!(check(Arch::Dnn3Am, Activation::Tanh, 1e-2, 5) > 60);
    check(Arch::Dnn3Am, Activation::Relu, 1e-3, 6);
}

#[test]
fn dnn3_am_with_last_step_gradients_match_finite_differences() {
    assert!(check_with(Arch::Dnn3Am, Activation::Tanh, 1e-2, 7, true) > 70);
    check_with(Arch::Dnn3Am, Activation::Relu, 1e-3, 8, true);
}

#[test]
fn dnn3_am_without_trunk_still_trains_attention() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let cfg = NetConfig {
        hidden: vec![],
        head_hidden: vec![],
        activation: Activation::Tanh,
        context_with_last: false,
    };
    let net = Net::new(Arch::Dnn3Am, 4, 3, 3, &cfg, &mut rng).unwrap();
    let x: Vec<f32> = (0..2 * 12).map(|_| rng.random_range(-1.0..1.0)).collect();
    let y = [0u32, 2];
    let grads = Tape::forward(&net, &x, 2).backward(&net, &y);
    let eps = 1e-2f32;
    let mut n2 = net.clone();
    let w = n2.attention.as_mut().unwrap();
    w.w[1] += eps;
    let up = loss(&n2, &x, &y, 2);
    n2.attention.as_mut().unwrap().w[1] -= 2.0 * eps;
    let down = loss(&n2, &x, &y, 2);
    let numeric = ((up - down) / (2.0 * eps as f64)) as f32;
    // tensors: attention.w, attention.b, head0.w, head0.b
    assert!(
        (numeric - grads[0][1]).abs() < 2e-3 + 2e-2 * numeric.abs(),
        "{numeric} {}",
        grads[0][1]
    );
}

#[test]
fn gradients_under_dropout_match_finite_differences() {
    let rates = Dropout {
        input: 0.3,
        hidden: 0.3,
    };
    for (k, arch) in [Arch::Dnn1, Arch::Dnn3, Arch::Dnn3Am]
        .into_iter()
        .enumerate()
    {
        let seed = 20 + 2 * k as u64;
        assert!(check_dropped(arch, Activation::Tanh, 1e-2, seed, true, rates) > 50);
        check_dropped(arch, Activation::Relu, 1e-3, seed + 1, true, rates);
    }
}

#[test]
fn dropout_changes_the_training_pass_only() {
    let mut rng = ChaCha8Rng::seed_from_u64(30);
    let cfg = NetConfig {
        hidden: vec![8],
        head_hidden: vec![8],
        ..Default::default()
    };
    let net = Net::new(Arch::Dnn3Am, 6, 3, 4, &cfg, &mut rng).unwrap();
    let x: Vec<f32> = (0..4 * 18).map(|_| rng.random_range(-1.0..1.0)).collect();
    let plain = Tape::forward(&net, &x, 4).probs().to_vec();
    let masks = Masks::draw(&net, 4, Dropout::STANDARD, &mut rng);
    let dropped = Tape::forward_masked(&net, &x, 4, masks).probs().to_vec();
    assert_ne!(plain, dropped);
    assert_eq!(net.forward(&x, 4).unwrap().probs, plain);
}

/// Buffers a pool lent to earlier passes (other batch sizes, other values)
/// must not leak into the next one: a batch's probabilities and gradients
/// are the same bit for bit from a fresh pool and from a used one.
#[test]
fn a_used_pool_gives_the_gradients_of_a_fresh_one() {
    for arch in [Arch::Dnn1, Arch::Dnn3, Arch::Dnn3Am] {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (dim, steps, classes) = (4, 3, 3);
        let cfg = NetConfig {
            hidden: vec![5, 4],
            head_hidden: vec![4],
            activation: Activation::Relu,
            context_with_last: true,
        };
        let net = Net::new(arch, dim, steps, classes, &cfg, &mut rng).unwrap();
        let rates = Dropout {
            input: 0.2,
            hidden: 0.3,
        };
        let mut batch_of = |batch: usize| {
            let x: Vec<f32> = (0..batch * steps * dim)
                .map(|_| rng.random_range(-1.5..1.5))
                .collect();
            let y: Vec<u32> = (0..batch)
                .map(|_| rng.random_range(0..classes as u32))
                .collect();
            (x, y, Masks::draw(&net, batch, rates, &mut rng))
        };
        let (mut pool, mut grads) = (Pool::default(), Vec::new());
        for batch in [7, 2] {
            let (x, y, masks) = batch_of(batch);
            let tape = Tape::forward_pooled(&net, &x, batch, masks, &mut pool);
            tape.backward_into(&net, &y, &mut grads, &mut pool);
            tape.recycle(&mut pool);
        }
        let (x, y, masks) = batch_of(5);
        let fresh = Tape::forward_masked(&net, &x, 5, masks.clone());
        let used = Tape::forward_pooled(&net, &x, 5, masks, &mut pool);
        assert_eq!(used.probs(), fresh.probs(), "{arch:?}");
        used.backward_into(&net, &y, &mut grads, &mut pool);
        assert_eq!(grads, fresh.backward(&net, &y), "{arch:?}");
    }
}

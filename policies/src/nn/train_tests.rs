//! Training behaviour on tiny synthetic tasks: it learns, it attends where
//! the answer is, it stops early, it is reproducible, it rejects bad input.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{Arch, Dataset, Net, NetConfig, NnError, TrainConfig, argmax, train};

const SIGNAL: usize = 4;
const STEPS: usize = 3;
const DIM: usize = SIGNAL + STEPS;

/// The label is the argmax of the first step's signal; the other steps are
/// noise. Each step carries a one-hot of its position (as a joint state
/// vector carries who acted), which is all attention can tell steps apart by.
fn first_step_task(n: usize, seed: u64) -> Dataset {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut x = Vec::with_capacity(n * STEPS * DIM);
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        for t in 0..STEPS {
            let signal: Vec<f32> = (0..SIGNAL).map(|_| rng.random_range(-1.0..1.0)).collect();
            if t == 0 {
                y.push(argmax(&signal) as u32);
            }
            x.extend(signal);
            x.extend((0..STEPS).map(|s| if s == t { 1.0 } else { 0.0 }));
        }
    }
    Dataset {
        x,
        y,
        steps: STEPS,
        dim: DIM,
        groups: Vec::new(),
    }
}

fn small_cfg() -> NetConfig {
    NetConfig {
        hidden: vec![16],
        head_hidden: vec![16],
        ..Default::default()
    }
}

fn fit(arch: Arch, data: &Dataset, cfg: &TrainConfig) -> Net {
    let mut net = Net::new(
        arch,
        DIM,
        STEPS,
        SIGNAL,
        &small_cfg(),
        &mut ChaCha8Rng::seed_from_u64(7),
    )
    .unwrap();
    train(&mut net, data, cfg, &mut |_| {}).unwrap();
    net
}

fn accuracy(net: &Net, data: &Dataset) -> (f32, Option<Vec<f32>>) {
    let out = net.forward(&data.x, data.len()).unwrap();
    let hits = out
        .probs
        .chunks(SIGNAL)
        .zip(&data.y)
        .filter(|(p, y)| argmax(p) == **y as usize)
        .count();
    let mean_attention = out.attention.map(|a| {
        (0..STEPS)
            .map(|t| a.chunks(STEPS).map(|r| r[t]).sum::<f32>() / data.len() as f32)
            .collect()
    });
    (hits as f32 / data.len() as f32, mean_attention)
}

fn quick() -> TrainConfig {
    TrainConfig {
        lr: 1e-2,
        batch: 32,
        max_epochs: 40,
        patience: 8,
        val_share: 0.2,
        seed: 3,
        // These tasks test what each architecture can learn; dropping a
        // fifth of a 7-value input (3 of them the step's position, all
        // attention can tell steps by) would test the toy's noise instead.
        dropout: super::Dropout::NONE,
        ..TrainConfig::default()
    }
}

#[test]
fn dnn3_am_learns_the_first_step_and_attends_to_it() {
    let data = first_step_task(800, 1);
    let test = first_step_task(400, 2);
    let net = fit(Arch::Dnn3Am, &data, &quick());
    let (acc, attention) = accuracy(&net, &test);
    let attention = attention.unwrap();
    assert!(acc > 0.75, "accuracy {acc} (chance 0.25)");
    assert!(attention[0] > 0.6, "mean attention {attention:?}");
    assert!((attention.iter().sum::<f32>() - 1.0).abs() < 1e-4);
}

#[test]
fn dnn1_cannot_see_the_first_step_but_dnn3_can() {
    let data = first_step_task(800, 1);
    let test = first_step_task(400, 2);
    let (acc1, att) = accuracy(&fit(Arch::Dnn1, &data, &quick()), &test);
    let (acc3, _) = accuracy(&fit(Arch::Dnn3, &data, &quick()), &test);
    assert!(att.is_none());
    assert!(
        acc1 < 0.4,
        "DNN-1 sees only the last step yet scored {acc1}"
    );
    assert!(acc3 > 0.75, "DNN-3 scored {acc3}");
}

#[test]
fn same_seed_same_net_and_report() {
    let data = first_step_task(200, 4);
    let cfg = TrainConfig {
        max_epochs: 5,
        ..quick()
    };
    let run = || {
        let mut net = Net::new(
            Arch::Dnn3Am,
            DIM,
            STEPS,
            SIGNAL,
            &small_cfg(),
            &mut ChaCha8Rng::seed_from_u64(1),
        )
        .unwrap();
        let mut seen = Vec::new();
        let report = train(&mut net, &data, &cfg, &mut |e| seen.push(e.clone())).unwrap();
        assert_eq!(seen, report.epochs);
        assert_eq!(
            seen.iter().map(|e| e.epoch).collect::<Vec<_>>(),
            vec![1, 2, 3, 4, 5]
        );
        (net, report)
    };
    assert_eq!(run(), run());
    let other = TrainConfig { seed: 99, ..cfg };
    let mut net = Net::new(
        Arch::Dnn3Am,
        DIM,
        STEPS,
        SIGNAL,
        &small_cfg(),
        &mut ChaCha8Rng::seed_from_u64(1),
    )
    .unwrap();
    train(&mut net, &data, &other, &mut |_| {}).unwrap();
    assert_ne!(net, run().0);
}

#[test]
fn early_stopping_keeps_the_best_validation_epoch() {
    // Random labels: nothing to learn, so validation loss soon rises.
    let mut data = first_step_task(120, 5);
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    data.y
        .iter_mut()
        .for_each(|y| *y = rng.random_range(0..SIGNAL as u32));
    let cfg = TrainConfig {
        lr: 2e-2,
        batch: 16,
        max_epochs: 200,
        patience: 3,
        val_share: 0.3,
        seed: 1,
        ..TrainConfig::default()
    };
    let mut net = Net::new(
        Arch::Dnn3,
        DIM,
        STEPS,
        SIGNAL,
        &small_cfg(),
        &mut ChaCha8Rng::seed_from_u64(2),
    )
    .unwrap();
    let fresh = net.clone();
    let report = train(&mut net, &data, &cfg, &mut |_| {}).unwrap();
    assert!(
        report.stopped_early,
        "ran all {} epochs",
        report.epochs.len()
    );
    assert_eq!(report.epochs.len(), report.best_epoch + cfg.patience);
    assert_eq!((report.train_samples, report.val_samples), (84, 36));
    let losses: Vec<f32> = report.epochs.iter().map(|e| e.val_loss.unwrap()).collect();
    let best = losses.iter().copied().fold(f32::INFINITY, f32::min);
    assert_eq!(losses[report.best_epoch - 1], best);
    // The kept weights are those after `best_epoch` epochs.
    let mut again = fresh;
    let short = TrainConfig {
        max_epochs: report.best_epoch,
        patience: 0,
        ..cfg
    };
    train(&mut again, &data, &short, &mut |_| {}).unwrap();
    assert_eq!(again, net);
}

#[test]
fn without_validation_every_epoch_runs() {
    let data = first_step_task(50, 8);
    let cfg = TrainConfig {
        max_epochs: 4,
        val_share: 0.0,
        ..quick()
    };
    let mut net = Net::new(
        Arch::Dnn1,
        DIM,
        STEPS,
        SIGNAL,
        &small_cfg(),
        &mut ChaCha8Rng::seed_from_u64(2),
    )
    .unwrap();
    let report = train(&mut net, &data, &cfg, &mut |_| {}).unwrap();
    assert_eq!(
        (report.epochs.len(), report.best_epoch, report.val_samples),
        (4, 4, 0)
    );
    assert!(
        report
            .epochs
            .iter()
            .all(|e| e.val_loss.is_none() && e.val_accuracy.is_none())
    );
    assert!(report.epochs[3].train_loss < report.epochs[0].train_loss);
}

#[test]
fn bad_data_and_config_are_typed_errors() {
    let good = first_step_task(20, 9);
    let mut net = Net::new(
        Arch::Dnn3Am,
        DIM,
        STEPS,
        SIGNAL,
        &small_cfg(),
        &mut ChaCha8Rng::seed_from_u64(2),
    )
    .unwrap();
    let mut go = |data: &Dataset, cfg: &TrainConfig| train(&mut net, data, cfg, &mut |_| {});
    let mut label = good.clone();
    label.y[3] = SIGNAL as u32;
    assert_eq!(
        go(&label, &quick()),
        Err(NnError::Label {
            label: 4,
            classes: 4
        })
    );
    let mut nan = good.clone();
    nan.x[10] = f32::NAN;
    assert_eq!(go(&nan, &quick()), Err(NnError::NonFinite("input")));
    let empty = Dataset {
        x: vec![],
        y: vec![],
        steps: STEPS,
        dim: DIM,
        groups: Vec::new(),
    };
    assert_eq!(go(&empty, &quick()), Err(NnError::Empty));
    let short = Dataset {
        x: good.x[1..].to_vec(),
        ..good.clone()
    };
    assert!(matches!(go(&short, &quick()), Err(NnError::Shape { .. })));
    let wrong_dim = Dataset {
        dim: DIM + 1,
        ..good.clone()
    };
    assert!(matches!(go(&wrong_dim, &quick()), Err(NnError::Config(_))));
    for cfg in [
        TrainConfig {
            val_share: 1.0,
            ..quick()
        },
        TrainConfig {
            lr: f32::NAN,
            ..quick()
        },
        TrainConfig {
            batch: 0,
            ..quick()
        },
    ] {
        assert!(
            matches!(go(&good, &cfg), Err(NnError::Config(_))),
            "{cfg:?}"
        );
    }
}

#[test]
fn forward_checks_shapes_and_survives_serde() {
    let net = Net::new(
        Arch::Dnn3Am,
        DIM,
        STEPS,
        SIGNAL,
        &small_cfg(),
        &mut ChaCha8Rng::seed_from_u64(2),
    )
    .unwrap();
    assert!(matches!(
        net.forward(&[0.0; 5], 1),
        Err(NnError::Shape { .. })
    ));
    let data = first_step_task(3, 1);
    let out = net.forward(&data.x, 3).unwrap();
    assert_eq!(
        (out.probs.len(), out.attention.as_ref().map(Vec::len)),
        (12, Some(9))
    );
    for row in out.probs.chunks(SIGNAL) {
        assert!((row.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }
    let bytes = postcard::to_allocvec(&net).unwrap();
    let back: Net = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(back.forward(&data.x, 3).unwrap(), out);
    let mut broken = back;
    broken.head[0].w.pop();
    assert!(matches!(
        broken.forward(&data.x, 3),
        Err(NnError::Config(_))
    ));
    let mut no_att = net.clone();
    no_att.attention = None;
    assert!(matches!(
        no_att.forward(&data.x, 3),
        Err(NnError::Config(_))
    ));
    assert_eq!(net.forward(&[], 0).unwrap().probs, Vec::<f32>::new());
}

#[test]
fn construction_rejects_zero_sizes() {
    let rng = &mut ChaCha8Rng::seed_from_u64(0);
    assert!(matches!(
        Net::new(Arch::Dnn1, 0, 1, 2, &small_cfg(), rng),
        Err(NnError::Config(_))
    ));
    let zero = NetConfig {
        hidden: vec![0],
        ..small_cfg()
    };
    assert!(matches!(
        Net::new(Arch::Dnn3, 3, 3, 2, &zero, rng),
        Err(NnError::Config(_))
    ));
}

#[test]
fn context_with_last_is_checked_against_the_head() {
    let rng = &mut ChaCha8Rng::seed_from_u64(4);
    let cfg = NetConfig {
        context_with_last: true,
        ..small_cfg()
    };
    let am = Net::new(Arch::Dnn3Am, 3, 3, 2, &cfg, rng).unwrap();
    assert!(am.context_with_last);
    assert_eq!(am.head[0].input, 32);
    assert!(am.validate().is_ok());
    let mut flipped = am.clone();
    flipped.context_with_last = false;
    assert!(matches!(flipped.validate(), Err(NnError::Config(_))));
    // Only DNN-3-AM has a context vector; the flag is ignored elsewhere on
    // construction and refused on a deserialized net.
    let mut dnn3 = Net::new(Arch::Dnn3, 3, 3, 2, &cfg, rng).unwrap();
    assert!(!dnn3.context_with_last);
    dnn3.context_with_last = true;
    assert!(matches!(dnn3.validate(), Err(NnError::Config(_))));
}

#[test]
fn validation_by_group_holds_out_whole_groups() {
    let mut data = first_step_task(300, 11);
    // 30 visits of 10 points each.
    data.groups = (0..300).map(|i| i / 10).collect();
    let cfg = TrainConfig {
        max_epochs: 2,
        val_share: 0.15,
        ..TrainConfig::default()
    };
    let mut net = Net::new(
        Arch::Dnn1,
        DIM,
        STEPS,
        SIGNAL,
        &small_cfg(),
        &mut ChaCha8Rng::seed_from_u64(7),
    )
    .unwrap();
    let report = train(&mut net, &data, &cfg, &mut |_| {}).unwrap();
    let held: std::collections::BTreeSet<usize> =
        report.val_idx.iter().map(|&i| data.groups[i]).collect();
    // 45 points asked for, whole visits given: 5 visits, 50 points.
    assert_eq!(report.val_idx.len(), 50);
    assert_eq!(held.len(), 5);
    for g in &held {
        let members = (0..300).filter(|&i| data.groups[i] == *g).count();
        let in_val = report
            .val_idx
            .iter()
            .filter(|&&i| data.groups[i] == *g)
            .count();
        assert_eq!(members, in_val, "visit {g} is split");
    }
    assert_eq!(report.train_samples, 250);
    // A group list of the wrong length is refused.
    data.groups.pop();
    let mut net2 = net.clone();
    assert!(matches!(
        train(&mut net2, &data, &cfg, &mut |_| {}),
        Err(NnError::Shape { what: "groups", .. })
    ));
}

#[test]
fn dropout_training_is_seeded_and_still_learns() {
    let data = first_step_task(800, 1);
    let test = first_step_task(400, 2);
    let cfg = TrainConfig {
        dropout: super::Dropout {
            input: 0.0,
            hidden: 0.5,
        },
        ..quick()
    };
    let a = fit(Arch::Dnn3, &data, &cfg);
    assert_eq!(a, fit(Arch::Dnn3, &data, &cfg));
    assert_ne!(a, fit(Arch::Dnn3, &data, &quick()));
    let (acc, _) = accuracy(&a, &test);
    assert!(acc > 0.7, "DNN-3 with dropout scored {acc}");
    let bad = TrainConfig {
        dropout: super::Dropout {
            input: 1.0,
            hidden: 0.0,
        },
        ..quick()
    };
    let mut net = fit(Arch::Dnn3, &data, &quick());
    assert!(matches!(
        train(&mut net, &data, &bad, &mut |_| {}),
        Err(NnError::Config(_))
    ));
}

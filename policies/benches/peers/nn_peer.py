#!/usr/bin/env python3
"""Peers for policies/benches/nn.rs: the same exported DNN-3-AM through
onnxruntime (one decision, batch 1: p50/p99) and the same training step
(DNN-3-AM, batch 256, cross-entropy + Adam) in JAX on the CPU.

    pip install onnxruntime "jax[cpu]"
    cargo run -p hri-policies --example nn_export -- /tmp/dnn3am.onnx
    taskset -c 0 cargo bench -p hri-policies --bench nn --profile dev
    python3 policies/benches/peers/nn_peer.py --onnx /tmp/dnn3am.onnx \
        --rust-step-ms 29 --tract-p50-us 110 --tract-p99-us 300

Shapes match the bench: 3 steps x 1240 dims, trunk [256], head [256],
800 classes (NetConfig::default()). --threads 1 (the default) pins this
process to one core, as the Rust side runs on one thread; run the cargo
bench under `taskset -c 0` too for a like-for-like figure.
"""

import argparse
import os
import sys
import time

DIM, STEPS, HIDDEN, HEAD, CLASSES, BATCH = 1240, 3, 256, 256, 800, 256


def parse():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--onnx", required=True, help="model from the nn_export example")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--decisions", type=int, default=2000)
    p.add_argument("--steps", type=int, default=30, help="timed JAX training steps")
    p.add_argument("--rust-step-ms", type=float)
    p.add_argument("--tract-p50-us", type=float)
    p.add_argument("--tract-p99-us", type=float)
    p.add_argument("--decision-only", action="store_true",
                   help="onnxruntime only, no JAX step (benches/decision.rs runs this)")
    return p.parse_args()


def ratio(name, ours, theirs, unit):
    if ours is None:
        print(f"  {name}: peer {theirs:.1f} {unit} (pass the Rust figure for a ratio)")
    else:
        print(f"  {name}: rust {ours:.1f} {unit}, peer {theirs:.1f} {unit}, "
              f"rust/peer = {ours / theirs:.2f}")


def onnxruntime_decisions(args):
    import numpy as np
    import onnxruntime as ort

    opts = ort.SessionOptions()
    opts.intra_op_num_threads = args.threads
    opts.inter_op_num_threads = 1
    sess = ort.InferenceSession(args.onnx, opts, providers=["CPUExecutionProvider"])
    names = [o.name for o in sess.get_outputs()]
    rng = np.random.default_rng(0)
    x = rng.uniform(-1, 1, size=(1, STEPS, DIM)).astype(np.float32)
    probs, attention = sess.run(None, {"x": x})
    assert names == ["probs", "attention"], names
    assert abs(probs.sum() - 1) < 1e-4 and abs(attention.sum() - 1) < 1e-4
    # Symbolic batch: the same model takes 5 samples.
    assert sess.run(None, {"x": np.repeat(x, 5, axis=0)})[0].shape == (5, CLASSES)
    for _ in range(100):
        sess.run(None, {"x": x})
    times = []
    for _ in range(args.decisions):
        t = time.perf_counter()
        sess.run(None, {"x": x})
        times.append(time.perf_counter() - t)
    times.sort()
    p50 = times[len(times) // 2] * 1e6
    p99 = times[int((len(times) - 1) * 0.99)] * 1e6
    print(f"onnxruntime {ort.__version__}, batch 1, {args.decisions} decisions, "
          f"{args.threads} thread(s): p50 {p50:.1f} us, p99 {p99:.1f} us")
    ratio("decision p50", args.tract_p50_us, p50, "us")
    ratio("decision p99", args.tract_p99_us, p99, "us")


def jax_training_step(args):
    import jax
    import jax.numpy as jnp

    def glorot(key, fan_in, fan_out):
        lim = (6.0 / (fan_in + fan_out)) ** 0.5
        return jax.random.uniform(key, (fan_in, fan_out), jnp.float32, -lim, lim)

    keys = jax.random.split(jax.random.PRNGKey(0), 6)
    params = {
        "trunk_w": glorot(keys[0], DIM, HIDDEN), "trunk_b": jnp.zeros(HIDDEN),
        "att_w": glorot(keys[1], HIDDEN, 1), "att_b": jnp.zeros(1),
        "head_w": glorot(keys[2], HIDDEN, HEAD), "head_b": jnp.zeros(HEAD),
        "out_w": glorot(keys[3], HEAD, CLASSES), "out_b": jnp.zeros(CLASSES),
    }

    def loss_fn(p, x, y):
        h = jax.nn.relu(x.reshape(-1, DIM) @ p["trunk_w"] + p["trunk_b"])
        score = jnp.tanh(h @ p["att_w"] + p["att_b"]).reshape(-1, STEPS)
        a = jax.nn.softmax(score, axis=1)
        pooled = jnp.einsum("bt,bth->bh", a, h.reshape(-1, STEPS, HIDDEN))
        g = jax.nn.relu(pooled @ p["head_w"] + p["head_b"])
        logits = g @ p["out_w"] + p["out_b"]
        logp = jax.nn.log_softmax(logits, axis=1)
        return -jnp.mean(jnp.take_along_axis(logp, y[:, None], axis=1))

    b1, b2, eps, lr = 0.9, 0.999, 1e-8, 1e-3

    @jax.jit
    def step(p, m, v, t, x, y):
        loss, g = jax.value_and_grad(loss_fn)(p, x, y)
        t = t + 1
        m = jax.tree.map(lambda m, g: b1 * m + (1 - b1) * g, m, g)
        v = jax.tree.map(lambda v, g: b2 * v + (1 - b2) * g * g, v, g)
        c1, c2 = 1 - b1 ** t, 1 - b2 ** t
        p = jax.tree.map(lambda p, m, v: p - lr * (m / c1) / (jnp.sqrt(v / c2) + eps), p, m, v)
        return p, m, v, t, loss

    zeros = jax.tree.map(jnp.zeros_like, params)
    m, v, t = zeros, zeros, jnp.float32(0)
    batches = [
        (jax.random.uniform(keys[4 + i % 2], (BATCH, STEPS, DIM), jnp.float32, -1, 1),
         jax.random.randint(keys[5 - i % 2], (BATCH,), 0, CLASSES))
        for i in range(4)
    ]
    for i in range(5):  # compile and warm up
        params, m, v, t, loss = step(params, m, v, t, *batches[i % 4])
    loss.block_until_ready()
    times = []
    for i in range(args.steps):
        s = time.perf_counter()
        params, m, v, t, loss = step(params, m, v, t, *batches[i % 4])
        loss.block_until_ready()
        times.append(time.perf_counter() - s)
    times.sort()
    med = times[len(times) // 2] * 1e3
    print(f"jax {jax.__version__} (jit, CPU, {args.threads} thread(s)), DNN-3-AM step, batch "
          f"{BATCH}: median {med:.2f} ms over {args.steps} steps")
    ratio("training step", args.rust_step_ms, med, "ms")


def main():
    args = parse()
    if args.threads == 1:
        # XLA's CPU runtime ignores thread-count flags; pinning the process to
        # one core is what holds both peers to one thread (as `taskset -c N`).
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    os.environ.setdefault("JAX_PLATFORMS", "cpu")
    onnxruntime_decisions(args)
    if not args.decision_only:
        jax_training_step(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())

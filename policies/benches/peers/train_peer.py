#!/usr/bin/env python3
"""Peer of policies/benches/nn.rs: one DNN-3-AM training step in JAX (jit,
CPU), the architecture and sizes of ours, timed like ours (median of the
steps after a warm-up that compiles).

    pip install jax
    cargo bench -p hri-policies --bench nn      # runs this script itself
    python3 policies/benches/peers/train_peer.py --rust-step-ms 29 --rust-step-cpu-ms 14

The net is `NetConfig::default()` for DNN-3-AM (policies/src/nn/arch.rs):
per step h_t = relu(x_t W1 + b1) with 1240 -> 256 shared over the 3 steps;
attention a = softmax_t(tanh(h_t w + b)); the head reads
[sum_t a_t h_t ; h_last] (context_with_last, 512 wide) through 512 -> 256
relu, then 256 -> 800 logits; mean cross-entropy; Adam (lr 1e-3, 0.9,
0.999, 1e-8). Inputs uniform in [-1, 1], labels uniform over the classes,
four distinct mini-batches taken in turn, as the Rust bench does.
--threads 1 (the default) pins this process to one core: XLA's CPU runtime
ignores thread-count flags, and the Rust step runs on one thread.
"""

import argparse
import os
import sys
import time

DIM, STEPS, HIDDEN, HEAD, CLASSES, BATCH = 1240, 3, 256, 256, 800, 256


def parse():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--steps", type=int, default=30, help="timed training steps")
    p.add_argument("--rust-step-ms", type=float, help="ours, for the ratio")
    p.add_argument("--rust-step-cpu-ms", type=float, help="ours in CPU time, for that ratio")
    return p.parse_args()


def step_fn():
    import jax
    import jax.numpy as jnp

    def loss_fn(p, x, y):
        h = jax.nn.relu(x.reshape(-1, DIM) @ p["trunk_w"] + p["trunk_b"])
        score = jnp.tanh(h @ p["att_w"] + p["att_b"]).reshape(-1, STEPS)
        a = jax.nn.softmax(score, axis=1)
        h = h.reshape(-1, STEPS, HIDDEN)
        pooled = jnp.concatenate([jnp.einsum("bt,bth->bh", a, h), h[:, -1, :]], axis=1)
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
        c1, c2 = 1 - b1**t, 1 - b2**t
        p = jax.tree.map(lambda p, m, v: p - lr * (m / c1) / (jnp.sqrt(v / c2) + eps), p, m, v)
        return p, m, v, t, loss

    return step


def params(key):
    import jax
    import jax.numpy as jnp

    def glorot(key, fan_in, fan_out):
        lim = (6.0 / (fan_in + fan_out)) ** 0.5
        return jax.random.uniform(key, (fan_in, fan_out), jnp.float32, -lim, lim)

    k = jax.random.split(key, 4)
    return {
        "trunk_w": glorot(k[0], DIM, HIDDEN), "trunk_b": jnp.zeros(HIDDEN),
        "att_w": glorot(k[1], HIDDEN, 1), "att_b": jnp.zeros(1),
        "head_w": glorot(k[2], 2 * HIDDEN, HEAD), "head_b": jnp.zeros(HEAD),
        "out_w": glorot(k[3], HEAD, CLASSES), "out_b": jnp.zeros(CLASSES),
    }


def main():
    args = parse()
    if args.threads == 1:
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    os.environ.setdefault("JAX_PLATFORMS", "cpu")
    try:
        import jax
        import jax.numpy as jnp
    except ImportError:
        print("JAX peer not run: `pip install jax`, then run this bench again")
        return 0
    key = jax.random.PRNGKey(0)
    p = params(key)
    zeros = jax.tree.map(jnp.zeros_like, p)
    m, v, t = zeros, zeros, jnp.float32(0)
    keys = jax.random.split(jax.random.PRNGKey(1), 8)
    batches = [
        (jax.random.uniform(keys[2 * i], (BATCH, STEPS, DIM), jnp.float32, -1, 1),
         jax.random.randint(keys[2 * i + 1], (BATCH,), 0, CLASSES))
        for i in range(4)
    ]
    step = step_fn()
    for i in range(5):  # compile and warm up
        p, m, v, t, loss = step(p, m, v, t, *batches[i % 4])
    loss.block_until_ready()
    # CPU time of the whole process (XLA computes on its own threads, all
    # on the one pinned core): on a loaded machine wall time mostly says
    # how long the step waited for that core.
    times, cpu = [], []
    for i in range(args.steps):
        s, c = time.perf_counter(), time.process_time()
        p, m, v, t, loss = step(p, m, v, t, *batches[i % 4])
        loss.block_until_ready()
        times.append(time.perf_counter() - s)
        cpu.append(time.process_time() - c)
    times.sort()
    cpu.sort()
    med = times[len(times) // 2] * 1e3
    med_cpu = cpu[len(cpu) // 2] * 1e3
    print(f"jax {jax.__version__} (jit, CPU, {args.threads} thread(s)), DNN-3-AM step, "
          f"batch {BATCH}: median {med:.2f} ms wall, {med_cpu:.2f} ms CPU over {args.steps} steps")
    if args.rust_step_ms is None:
        print("  (pass --rust-step-ms for the ratio)")
    else:
        print(f"  training step: rust {args.rust_step_ms:.2f} ms, jax {med:.2f} ms, "
              f"rust/jax = {args.rust_step_ms / med:.2f}")
    if args.rust_step_cpu_ms is not None and args.rust_step_cpu_ms == args.rust_step_cpu_ms:
        print(f"  training step CPU time: rust {args.rust_step_cpu_ms:.2f} ms, jax {med_cpu:.2f} ms, "
              f"rust/jax = {args.rust_step_cpu_ms / med_cpu:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

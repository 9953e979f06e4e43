#!/usr/bin/env python3
"""Peer of policies/benches/decision.rs and edge/examples/agent_bench.rs:
the same exported DNN-3-AM through onnxruntime (one decision, batch 1:
p50/p99). Those two run it themselves on the ONNX file they wrote; by hand:

    pip install onnxruntime
    cargo run -p hri-policies --example nn_export -- /tmp/dnn3am.onnx
    python3 policies/benches/peers/nn_peer.py --onnx /tmp/dnn3am.onnx \
        --tract-p50-us 110 --tract-p99-us 300

The training step's peer (JAX) is train_peer.py beside this file.

Shapes are the file's own (decision.rs writes the thesis' 3 steps x 1240
dims and 800 classes; agent_bench.rs its fitted bundle's). --threads 1
(the default) pins this process to one core, as the Rust side runs on one
thread; run the cargo bench under `taskset -c 0` too for a like-for-like
figure.
"""

import argparse
import os
import sys
import time


def parse():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--onnx", required=True, help="model from the nn_export example")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--decisions", type=int, default=2000)
    p.add_argument("--tract-p50-us", type=float)
    p.add_argument("--tract-p99-us", type=float)
    p.add_argument("--agent-p50-us", type=float, help="the serving agent's decide latency")
    p.add_argument("--agent-p99-us", type=float)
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
    # The shapes are the file's own: (batch, steps, dim) in, batch symbolic.
    _, steps, dim = sess.get_inputs()[0].shape
    rng = np.random.default_rng(0)
    x = rng.uniform(-1, 1, size=(1, steps, dim)).astype(np.float32)
    out = sess.run(None, {"x": x})
    assert names[0] == "probs" and names[1:] in ([], ["attention"]), names
    assert all(abs(o.sum() - 1) < 1e-4 for o in out)
    # Symbolic batch: the same model takes 5 samples.
    assert sess.run(None, {"x": np.repeat(x, 5, axis=0)})[0].shape == (5, out[0].shape[1])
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
    if args.agent_p50_us is not None:
        ratio("agent decide p50", args.agent_p50_us, p50, "us")
    if args.agent_p99_us is not None:
        ratio("agent decide p99", args.agent_p99_us, p99, "us")


def main():
    args = parse()
    if args.threads == 1:
        # One core, as the Rust side decides on one thread (`taskset -c N`).
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    onnxruntime_decisions(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())

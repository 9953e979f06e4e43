"""Peer for `policies/examples/text_bench.rs`: the same synthetic clerk
utterances through scikit-learn (TfidfVectorizer + TruncatedSVD) and
average-linkage clustering through scipy and fastcluster.

Run the Rust side first (it writes utt_N.tsv: meaning, text, stems):
    python3 policies/benches/peers/text_peer.py N DIMS DIR
The stems column is fed with token_pattern \\S+, so the vocabulary is the
one the Rust TF-IDF builds (same stems, same 1..3-grams, min_df=2, smooth
IDF, L2 rows) and the singular values can be compared directly.
Average linkage needs the condensed n(n-1)/2 float64 distance matrix; when
that exceeds MEM_LIMIT_GB the run is skipped and the need reported.
"""

import resource
import sys
import time

import numpy as np

MEM_LIMIT_GB = 16.0


def peak_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main():
    n, dims, d = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
    from sklearn.decomposition import TruncatedSVD
    from sklearn.feature_extraction.text import TfidfVectorizer

    stems = []
    with open(f"{d}/utt_{n}.tsv") as f:
        for line in f:
            parts = line.rstrip("\n").split("\t")
            stems.append(parts[2] if len(parts) > 2 else "")
    t = time.perf_counter()
    vec = TfidfVectorizer(token_pattern=r"\S+", lowercase=False, ngram_range=(1, 3), min_df=2)
    x = vec.fit_transform(stems)
    svd = TruncatedSVD(n_components=dims, algorithm="randomized", n_iter=4, n_oversamples=10,
                       random_state=0)
    z = svd.fit_transform(x)
    t_fit = time.perf_counter() - t
    rss_lsa = peak_rss_mb()
    ours = np.loadtxt(f"{d}/ours_sv_{n}.txt")
    theirs = svd.singular_values_
    k = min(len(ours), len(theirs))
    rel = np.abs(ours[:k] - theirs[:k]) / np.maximum(theirs[:k], 1e-12)
    print(f"| n | vocab | dim | sklearn fit s | max rel diff sigma 1..10 | rel diff sigma_{k} "
          f"| scipy average s | fastcluster average s | condensed matrix GB | peak RSS after LSA MB "
          f"| peak RSS MB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    need_gb = n * (n - 1) / 2 * 8 / 1e9
    t_scipy = t_fc = "skipped"
    # Zero rows (no known term) have no cosine; Rust sets them aside too.
    z = z[np.linalg.norm(z, axis=1) > 0]
    if need_gb <= MEM_LIMIT_GB:
        from scipy.cluster.hierarchy import linkage
        import fastcluster

        t = time.perf_counter()
        linkage(z, method="average", metric="cosine")
        t_scipy = f"{time.perf_counter() - t:.2f}"
        t = time.perf_counter()
        fastcluster.linkage(z, method="average", metric="cosine")
        t_fc = f"{time.perf_counter() - t:.2f}"
    print(f"| {n} | {x.shape[1]} | {dims} | {t_fit:.2f} | {rel[:10].max():.2e} | {rel[k - 1]:.2e} "
          f"| {t_scipy} | {t_fc} | {need_gb:.2f} | {rss_lsa:.0f} | {peak_rss_mb():.0f} |")


if __name__ == "__main__":
    main()

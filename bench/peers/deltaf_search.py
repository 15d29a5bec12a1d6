#!/usr/bin/python3
"""The ΔF structure search of seed 000 sec. V-B as a lab would write it in numpy/scipy: the peer
that fftune's search_deltaf is compared with (bench/deltaf_peer.cc runs both on the same data).

Per (d, m, n), the same computation as fftune: the equation-error least squares
    t(i) = -sum_{k=1..n} a_k t(i-k) + sum_{k=0..m} b_k x(i+d-k) + e(i)
(zero outside the data, columns scaled to unit norm, numpy.linalg.lstsq), A's stability by its
roots (numpy.roots, all |z| < 1), and for the stable candidates the output error of the filter as
it runs: scipy.signal.lfilter(b, a, x) shifted forward by d, against t. The best stable candidate
by output error (ties within 1e-12 to fewer parameters, then smaller d).

usage: deltaf_search.py DATA.csv [d_max m_max n_max]   (DATA: columns target,input; no header)
prints one JSON line: seconds, best {d, m, n, output_error}, candidates, stable
"""
import json
import sys
import time

import numpy as np
from scipy.signal import lfilter


def shifted(v, s):
    """v(i + s), zero outside [0, N)."""
    n = v.size
    out = np.zeros(n)
    if s >= 0:
        if s < n:
            out[: n - s] = v[s:]
    elif -s < n:
        out[-s:] = v[: n + s]
    return out


def search(t, x, d_max=15, m_max=20, n_max=20):
    n_samples = t.size
    best = None
    stable = 0
    candidates = 0
    for d in range(0, d_max + 1):
        for n in range(0, n_max + 1):
            for m in range(0, m_max + 1):
                candidates += 1
                cols = [shifted(t, -k) for k in range(1, n + 1)] + [shifted(x, d - k) for k in range(0, m + 1)]
                A = np.column_stack(cols)
                norms = np.linalg.norm(A, axis=0)
                if np.any(norms == 0.0):
                    continue
                theta, _, rank, _ = np.linalg.lstsq(A / norms, t, rcond=None)
                if rank < A.shape[1]:
                    continue
                theta = theta / norms
                a = np.concatenate(([1.0], -theta[:n]))
                b = theta[n:]
                if n > 0 and np.max(np.abs(np.roots(a))) >= 1.0:
                    continue
                stable += 1
                y = shifted(lfilter(b, a, x), d)
                err = float(np.sqrt(np.mean((t - y) ** 2)))
                key = (err, m + n, d)
                if best is None or better(key, best[0]):
                    best = (key, d, m, n)
    return best, candidates, stable


def better(a, b):
    tol = 1e-12 * max(a[0], b[0])
    if abs(a[0] - b[0]) > tol:
        return a[0] < b[0]
    if a[1] != b[1]:
        return a[1] < b[1]
    return a[2] < b[2]


def main():
    data = np.loadtxt(sys.argv[1], delimiter=",")
    ranges = [int(v) for v in sys.argv[2:5]] if len(sys.argv) >= 5 else [15, 20, 20]
    start = time.perf_counter()
    best, candidates, stable = search(data[:, 0], data[:, 1], *ranges)
    seconds = time.perf_counter() - start
    print(json.dumps({"seconds": seconds, "candidates": candidates, "stable": stable,
                      "best": {"d": best[1], "m": best[2], "n": best[3], "output_error": best[0][0]}}))


if __name__ == "__main__":
    main()

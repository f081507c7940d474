#!/usr/bin/env python3
"""The data sheet's eigen and zero work in numpy/scipy and in python-control/slycot, timed
beside `secaflex bench` on the same model in the same run.

    target/pyenv/bin/python bench/python_control.py --secaflex target/release/secaflex --model fictitious2

The script runs `secaflex export --format json` (the matrices M, K, B, C and the state-space
A, B, C, D) and `secaflex bench --json` for the model, then times, on the exported matrices:

- free_modes: the free modes, `det(K - w^2 M) = 0`;
- zeros: the five transfer zero sets (joint 1 and 2 torques to the joint angles, both joint
  torques to the tip gyrometer) and both locked-joint cases (free modes, colocated and tip
  zeros with the other joint locked);
- datasheet: both of the above.

numpy/scipy: `scipy.linalg.eigh(K, M)` for the symmetric problems, `scipy.linalg.eigvals` of
the (n+1) x (n+1) pencil `[[K, b], [c^T, 0]] + s^2 [[M, 0], [0, 0]]` for each zero set.
python-control: `control.ss` of the first-order form, `.poles()` and `.zeros()` (slycot's
AB08ND) for each channel and each locked case. The clock is the thread's CPU time (as in
`secaflex bench`), BLAS limited to one thread; each figure is the median per call over
samples of about budget / 25. The outputs are the exported C's rows: the first two the joint
angles, the last the tip rate (the order `secaflex export` writes for specs/secaflex.toml).
"""

import argparse
import json
import os
import subprocess
import sys
import time

# One BLAS thread, before numpy loads: the secaflex figures are one thread's too.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402

try:
    import control  # noqa: E402

    HAVE_CONTROL = True
except ImportError:  # numpy/scipy alone still run
    HAVE_CONTROL = False


def median_ns(f, budget_s):
    """Median thread-CPU time per call of f, ns, over samples of about budget / 25."""
    target = budget_s / 25.0
    batch = 1
    while True:
        t = time.thread_time_ns()
        for _ in range(batch):
            f()
        e = (time.thread_time_ns() - t) * 1e-9
        if e >= target or batch >= 1 << 20:
            break
        batch = max(batch + 1, int(batch * min(16.0, max(1.5, target / max(e, 1e-9)))))
    samples = []
    start = time.thread_time_ns()
    while len(samples) < 5 or (
        (time.thread_time_ns() - start) * 1e-9 < budget_s and len(samples) < 1000
    ):
        t = time.thread_time_ns()
        for _ in range(batch):
            f()
        samples.append((time.thread_time_ns() - t) / batch)
    samples.sort()
    return samples[len(samples) // 2]


class Problem:
    """The data sheet's matrices: M, K, the joint inputs b1, b2, the outputs c1, c2, cw."""

    def __init__(self, model):
        self.m = np.array(model["M"], dtype=float)
        self.k = np.array(model["K"], dtype=float)
        b = np.array(model["B"], dtype=float)
        c = np.array(model["C"], dtype=float)
        self.b = [b[:, 0], b[:, 1]]
        self.c = [c[0], c[1], c[-1]]
        # The coordinate each joint torque acts on (its locked case deletes it).
        self.joint = [int(np.argmax(np.abs(v))) for v in self.b]

    def channels(self):
        """(b, c) of nj11, nj12, nj22, ne1, ne2."""
        (b1, b2), (c1, c2, cw) = self.b, self.c
        return [(b1, c1), (b2, c1), (b2, c2), (b1, cw), (b2, cw)]

    def locked(self, j):
        """(M, K, b, [c colocated, c tip]) with joint j locked (its coordinate deleted)."""
        keep = [i for i in range(len(self.m)) if i != self.joint[j]]
        other = 1 - j
        ix = np.ix_(keep, keep)
        return (
            self.m[ix],
            self.k[ix],
            self.b[other][keep],
            [self.c[other][keep], self.c[2][keep]],
        )


def scipy_zeros(m, k, b, c):
    """Finite s^2 of det([[K, b], [c^T, 0]] + s^2 [[M, 0], [0, 0]]) = 0."""
    n = len(m)
    a = np.zeros((n + 1, n + 1))
    a[:n, :n] = k
    a[:n, n] = b
    a[n, :n] = c
    e = np.zeros((n + 1, n + 1))
    e[:n, :n] = m
    lam = scipy.linalg.eigvals(a, e)
    return lam[np.isfinite(lam)]


def scipy_free(m, k):
    return scipy.linalg.eigh(k, m)


def scipy_zero_sets(p):
    out = [scipy_zeros(p.m, p.k, b, c) for b, c in p.channels()]
    for j in (0, 1):
        m, k, b, cs = p.locked(j)
        out.append(scipy.linalg.eigh(k, m, eigvals_only=True))
        out.extend(scipy_zeros(m, k, b, c) for c in cs)
    return out


def first_order(m, k, b, c):
    """A, B, C of x = [q, dq/dt] for M q'' + K q = b u, y = C q."""
    n = len(m)
    minv = np.linalg.inv(m)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -minv @ k
    bb = np.zeros((2 * n, b.shape[1]))
    bb[n:] = minv @ b
    cc = np.zeros((c.shape[0], 2 * n))
    cc[:, :n] = c
    return a, bb, cc


def control_zero_sets(p):
    """python-control: each channel's zeros, each locked case's poles and zeros."""
    b = np.column_stack(p.b)
    c = np.vstack(p.c)
    a, bb, cc = first_order(p.m, p.k, b, c)
    sys_ = control.ss(a, bb, cc, np.zeros((3, 2)))
    out = []
    for u, y in [(0, 0), (1, 0), (1, 1), (0, 2), (1, 2)]:
        out.append(sys_[y, u].zeros())
    for j in (0, 1):
        m, k, bj, cs = p.locked(j)
        a, bb, cc = first_order(m, k, bj[:, None], np.vstack(cs))
        lk = control.ss(a, bb, cc, np.zeros((2, 1)))
        out.append(lk.poles())
        out.extend(lk[y, 0].zeros() for y in (0, 1))
    return out


def control_free(p):
    a, bb, cc = first_order(p.m, p.k, np.column_stack(p.b), np.vstack(p.c))
    return control.ss(a, bb, cc, np.zeros((3, 2))).poles()


def control_datasheet(p):
    return control_free(p), control_zero_sets(p)


def secaflex(binary, *args):
    out = subprocess.run([binary, *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--secaflex", default="target/release/secaflex", help="the secaflex binary")
    ap.add_argument("--model", default="fictitious2", help="a generated model (secaflex params)")
    ap.add_argument("--theta2", default="0", help="configuration angle, degrees")
    ap.add_argument("--budget-ms", type=float, default=120.0, help="time per measurement")
    ap.add_argument("--points", default="1000", help="points of secaflex bench's θ2 sweep")
    ap.add_argument("--json", action="store_true", help="print JSON instead of the table")
    args = ap.parse_args()

    model = secaflex(
        args.secaflex, "export", "--format", "json", "--model", args.model, "--theta2", args.theta2
    )
    bench = secaflex(
        args.secaflex,
        "bench",
        "--model",
        args.model,
        "--theta2",
        args.theta2,
        "--budget-ms",
        str(int(args.budget_ms)),
        "--points",
        args.points,
        "--json",
    )
    p = Problem(model)
    budget = args.budget_ms / 1e3
    py = {
        "free_modes": {"numpy_scipy": lambda: scipy_free(p.m, p.k)},
        "zeros": {"numpy_scipy": lambda: scipy_zero_sets(p)},
        "datasheet": {"numpy_scipy": lambda: (scipy_free(p.m, p.k), scipy_zero_sets(p))},
    }
    if HAVE_CONTROL:
        py["free_modes"]["python_control"] = lambda: control_free(p)
        py["zeros"]["python_control"] = lambda: control_zero_sets(p)
        py["datasheet"]["python_control"] = lambda: control_datasheet(p)
    rows = []
    for op in bench["operations"]:
        row = {k: op[k] for k in ("op", "fixed_ns", "dynamic_ns")}
        for lib, f in py.get(op["op"], {}).items():
            f()  # once before timing (imports, caches)
            row[lib + "_ns"] = median_ns(f, budget)
            row[lib + "_ratio"] = row[lib + "_ns"] / op["fixed_ns"]
        rows.append(row)
    result = {
        "model": bench["model"],
        "n_dof": bench["n_dof"],
        "theta2_deg": bench["theta2_deg"],
        "machine": bench["machine"],
        "load": list(os.getloadavg()),
        "clock": "thread_cpu",
        "versions": {
            "python": sys.version.split()[0],
            "numpy": np.__version__,
            "scipy": scipy.__version__,
            "control": control.__version__ if HAVE_CONTROL else None,
        },
        "operations": rows,
    }
    if args.json:
        print(json.dumps(result, indent=1))
        return
    m = result["machine"]
    print(
        f"{result['model']} ({result['n_dof']} DOF), θ2 = {result['theta2_deg']}°; {m['cpu']}, "
        f"{m['threads']} threads, load {result['load'][0]:.1f}; median thread CPU time per call"
    )
    libs = ["numpy_scipy", "python_control"]
    print(f"{'op':<12} {'fixed':>10} {'dynamic':>10} {'numpy/scipy':>18} {'python-control':>18}")
    for r in rows:
        cells = []
        for lib in libs:
            ns = r.get(lib + "_ns")
            cells.append("-" if ns is None else f"{human(ns)} ({r[lib + '_ratio']:.0f}×)")
        print(
            f"{r['op']:<12} {human(r['fixed_ns']):>10} {human(r['dynamic_ns']):>10} "
            f"{cells[0]:>18} {cells[1]:>18}"
        )


def human(ns):
    for scale, unit in ((1e9, "s"), (1e6, "ms"), (1e3, "µs")):
        if ns >= scale:
            return f"{ns / scale:.2f} {unit}"
    return f"{ns:.0f} ns"


if __name__ == "__main__":
    main()

"""Accuracy and fit-time benchmark of the fuzzy friction model on synthetic Stribeck data.

Data (per seed): the Stribeck curve of eq (2) with fc = 1 N, fs = 1.5 N,
vs = 0.1 m/s, delta = 2, B = 0.5 N s/m; 300 samples per direction with speeds
uniform in 0.002..1 m/s (v > 0 and v < 0 drawn independently); positions uniform
in 0..0.2 m (friction does not depend on them); Gaussian noise 0.05 N; either no
outliers or 5 % of the samples shifted by 0.3..0.6 N (uniform) with a random sign.
20 seeds.  Error: RMSE against the noiseless curve at 1000 evenly spaced speeds per
direction over 0.002..1 m/s.  Fit time: process CPU time of one fit (robust to other
load on the machine), median over seeds, single-thread BLAS.

Side by side, the same data through the PyPI package ``anfis-toolbox`` (a dev-only
comparison, not a project dependency: ``pip install anfis-toolbox``), its
``ANFISRegressor`` with bell memberships and its hybrid trainer (Jang's LSE + gradient
descent) at its default 100 epochs: (a) one model on v with 4 rules, (b) one 2-rule
model per direction (the structure our model arrives at).  anfis-toolbox gets v
only (it has no relevance test), which favours it.

Run:  python benchmarks/fuzzy_synthetic.py [--seeds 20] [--out benchmarks/FUZZY.md]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

import testbed as tb  # noqa: E402

FC, FS, VS, B = 1.0, 1.5, 0.1, 0.5
N_PER_DIR = 300
NOISE = 0.05
V_EVAL = np.concatenate([np.linspace(0.002, 1.0, 1000), -np.linspace(0.002, 1.0, 1000)])
TARGETS = {0.0: 0.010, 0.05: 0.012}       # N, median RMSE
TIME_TARGET = 0.050                        # s per fit


def stribeck(v):
    return np.sign(v) * (FC + (FS - FC) * np.exp(-(np.abs(v) / VS) ** 2)) + B * v


def make_data(seed, outliers):
    rng = np.random.default_rng(seed)
    v = np.concatenate([rng.uniform(0.002, 1.0, N_PER_DIR), -rng.uniform(0.002, 1.0, N_PER_DIR)])
    x = rng.uniform(0.0, 0.2, 2 * N_PER_DIR)
    f = stribeck(v) + rng.normal(0.0, NOISE, 2 * N_PER_DIR)
    if outliers:
        k = int(round(outliers * 2 * N_PER_DIR))
        idx = rng.choice(2 * N_PER_DIR, k, replace=False)
        f[idx] += rng.choice([-1.0, 1.0], k) * rng.uniform(0.3, 0.6, k)
    return tb.FrictionData(x, v, f, source=f"synthetic Stribeck seed {seed}")


def rmse(pred):
    return float(np.sqrt(np.mean((pred - stribeck(V_EVAL)) ** 2)))


# ------------------------------------------------------------------ methods
def ours(**kw):
    def run(data, seed):
        t = time.process_time()
        m = tb.build_fuzzy_model(data, seed=seed, **kw)
        dt = time.process_time() - t
        return rmse(m.predict(V_EVAL)), m.rules, dt
    return run


def anfis_one(n_mfs=4, epochs=100):
    from anfis_toolbox import ANFISRegressor

    def run(data, seed):
        t = time.process_time()
        reg = ANFISRegressor(n_mfs=n_mfs, mf_type="bell", optimizer="hybrid", epochs=epochs,
                             random_state=seed)
        reg.fit(np.asarray(data.v)[:, None], np.asarray(data.f))
        dt = time.process_time() - t
        return rmse(reg.predict(V_EVAL[:, None]).ravel()), n_mfs, dt
    return run


def anfis_split(n_mfs=2, epochs=100):
    from anfis_toolbox import ANFISRegressor

    def run(data, seed):
        t = time.process_time()
        regs = {}
        for s in (-1, 1):
            sel = np.sign(data.v) == s
            reg = ANFISRegressor(n_mfs=n_mfs, mf_type="bell", optimizer="hybrid",
                                 epochs=epochs, random_state=seed)
            regs[s] = reg.fit(np.asarray(data.v)[sel][:, None], np.asarray(data.f)[sel])
        dt = time.process_time() - t
        pred = np.empty_like(V_EVAL)
        for s, reg in regs.items():
            sel = np.sign(V_EVAL) == s
            pred[sel] = reg.predict(V_EVAL[sel][:, None]).ravel()
        return rmse(pred), 2 * n_mfs, dt
    return run


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "FUZZY.md"))
    args = ap.parse_args(argv)

    methods = [
        ("testbed, default (delta=None -> max(1 % of f range, 0.75 noise sigma)), robust", ours()),
        ("testbed, delta=0.05 N, robust", ours(delta=0.05)),
        ("testbed, delta=0.02 N, robust", ours(delta=0.02)),
        ("testbed, delta=0.05 N, hybrid (ANFIS rule, LS)", ours(delta=0.05, training="hybrid")),
        ("testbed, delta=0.05 N, untrained LLPs", ours(delta=0.05, training=None)),
        ("testbed, delta=0.05 N, robust, no pruning", ours(delta=0.05, prune_tolerance=None)),
    ]
    try:
        import anfis_toolbox
        methods += [
            (f"anfis-toolbox {anfis_toolbox.__version__}, 4 bell MFs on v, hybrid, 100 ep.",
             anfis_one()),
            (f"anfis-toolbox {anfis_toolbox.__version__}, 2 bell MFs per direction, hybrid, 100 ep.",
             anfis_split()),
        ]
    except ImportError:
        print("anfis-toolbox not installed: comparison rows skipped", file=sys.stderr)

    seeds = range(args.seeds)
    rows = []
    for outl in (0.0, 0.05):
        datasets = [make_data(s, outl) for s in seeds]
        for name, run in methods:
            run(datasets[0], 0)                          # warm-up (imports, caches)
            res = []
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                for s, d in zip(seeds, datasets):
                    res.append(run(d, s))
            e, r, t = (np.array(c, dtype=float) for c in zip(*res))
            rows.append((outl, name, np.median(e), np.percentile(e, 90), np.median(r),
                         r.min(), r.max(), np.median(t)))
            print(f"{outl:4.0%}  {name:70s} RMSE med {np.median(e):.4f} p90 "
                  f"{np.percentile(e, 90):.4f} N  rules {np.median(r):.0f} "
                  f"({r.min():.0f}-{r.max():.0f})  fit {1e3 * np.median(t):7.1f} ms", flush=True)

    lines = ["# Fuzzy friction model: synthetic Stribeck benchmark", "",
             "Produced by `python benchmarks/fuzzy_synthetic.py` "
             f"(seeds: {args.seeds}; Python {platform.python_version()}, "
             f"numpy {np.__version__}, {platform.machine()}, single-thread BLAS).", "",
             "Data: eq (2) with fc = 1 N, fs = 1.5 N, vs = 0.1 m/s, delta = 2, B = 0.5 N s/m; "
             f"{N_PER_DIR} samples per direction, speeds uniform in 0.002..1 m/s; positions "
             "uniform in 0..0.2 m (irrelevant); Gaussian noise 0.05 N; outliers: 5 % of the "
             "samples shifted by 0.3..0.6 N with random sign.  RMSE against the noiseless curve "
             "on 1000 evenly spaced speeds per direction.  Fit time: median process CPU time per fit "
             "(for testbed: the whole pipeline, SIFM + relevance test + LLP + TSK training).", "",
             "Targets: median RMSE <= 0.010 N clean, <= 0.012 N with outliers; fit < 50 ms.", "",
             "| outliers | method | median RMSE (N) | p90 RMSE (N) | rules median (range) | "
             "fit time median (ms) |",
             "|---|---|---|---|---|---|"]
    for outl, name, med, p90, rmed, rmin, rmax, t in rows:
        lines.append(f"| {outl:.0%} | {name} | {med:.4f} | {p90:.4f} | {rmed:.0f} "
                     f"({rmin:.0f}-{rmax:.0f}) | {1e3 * t:.1f} |")
    lines += ["", "Notes:", "",
              "- testbed rows run the whole `tb.build_fuzzy_model` pipeline: SIFM action "
              "curves per direction, the permutation relevance test (it drops position in "
              "every seed here), LLPs to accuracy `delta` (mean-square), TSK training with a "
              "seeded 20 % validation hold-out, early stopping, pruning, final consequents "
              "on all samples.  `robust` is the default training (Huber, then bisquare IRLS).",
              "- The untrained-LLP row shows what the paper's SIFM curve gives directly: "
              "with consequents through the origin the velocity action curve is pulled "
              "towards 0 within a few widths `a` of v = 0, so training is what makes the "
              "low-speed Stribeck region right.",
              "- anfis-toolbox: `ANFISRegressor(n_mfs, mf_type='bell', optimizer='hybrid', "
              "epochs=100)` (its default epoch count), no validation, plain least squares.  "
              "One model on v must smear the Coulomb jump at v = 0 over its memberships; "
              "split per direction it is the same rule structure as ours.",
              ""]
    folder = os.path.dirname(os.path.abspath(args.out))
    fd, tmp = tempfile.mkstemp(suffix=".md", dir=folder)
    with os.fdopen(fd, "w") as fh:
        fh.write("\n".join(lines))
    os.replace(tmp, args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

"""What a study's results say: per-controller statistics, paired comparisons, sensitivity.

All functions take the result rows (one dict per plant x controller, as
written to ``results.csv``) and return JSON-ready dicts.

* :func:`controller_statistics`: median, 90th percentile and worst RMS and
  max error, failure count (a diverged run counts as a failure and is left out
  of the error statistics);
* :func:`paired_comparison`: per plant, the ratio of each controller's RMS
  error to the baseline's on the same plant; its median with a bootstrap 95 %
  interval (seeded), and the win rate (the share of plants where the
  controller's RMS error is below the baseline's; a failure loses);
* :func:`sensitivity`: the Spearman rank correlation of each controller's RMS
  error with each sampled parameter (over the plants where it did not fail).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

__all__ = ["controller_statistics", "paired_comparison", "sensitivity", "BOOTSTRAP"]

#: Bootstrap resamples of the median ratio.
BOOTSTRAP = 2000


def _by(rows, controller):
    return [r for r in rows if r["controller"] == controller]


def _ok(r):
    return not r.get("diverged") and math.isfinite(r["rms_error"])


def controller_statistics(rows, controllers) -> dict:
    """Per controller: ``n``, ``failures``, and median/p90/worst of RMS and max error (m)."""
    out = {}
    for c in controllers:
        rs = _by(rows, c)
        good = [r for r in rs if _ok(r)]
        rec = {"n": len(rs), "failures": len(rs) - len(good),
               "failure_reasons": sorted({str(r["diverged"]).split(" at t")[0]
                                          for r in rs if not _ok(r)})}
        for key in ("rms_error", "max_error"):
            v = np.array([r[key] for r in good], dtype=float)
            rec[key] = ({"median": float(np.median(v)), "p90": float(np.percentile(v, 90)),
                         "worst": float(np.max(v))} if v.size else None)
        out[c] = rec
    return out


def paired_comparison(rows, controllers, baseline, seed=0) -> dict:
    """Per controller against ``baseline``: RMS-error ratio per plant, median with a
    bootstrap 95 % interval, and the win rate."""
    if baseline is None:
        return {}
    base = {r["plant"]: r for r in _by(rows, baseline)}
    rng = np.random.default_rng(seed)
    out = {}
    for c in controllers:
        if c == baseline:
            continue
        ratios, wins, n = [], 0, 0
        for r in _by(rows, c):
            b = base.get(r["plant"])
            if b is None:
                continue
            n += 1
            if _ok(r) and _ok(b):
                ratios.append(r["rms_error"] / b["rms_error"])
                wins += r["rms_error"] < b["rms_error"]
            elif _ok(r):
                wins += 1                      # the baseline failed, this one did not
        rec = {"plants": n, "win_rate": wins / n if n else None, "paired": len(ratios)}
        if ratios:
            q = np.array(ratios)
            boot = np.median(rng.choice(q, size=(BOOTSTRAP, q.size), replace=True), axis=1)
            rec["median_ratio"] = float(np.median(q))
            rec["ratio_ci95"] = [float(np.percentile(boot, 2.5)), float(np.percentile(boot, 97.5))]
        else:
            rec["median_ratio"] = rec["ratio_ci95"] = None
        out[c] = rec
    return out


def sensitivity(rows, controllers, parameters) -> dict:
    """``{controller: {parameter: Spearman rho of RMS error with it (or None)}}``."""
    out = {}
    for c in controllers:
        good = [r for r in _by(rows, c) if _ok(r)]
        e = np.array([r["rms_error"] for r in good], dtype=float)
        rec = {}
        for p in parameters:
            x = np.array([r[p] for r in good], dtype=float)
            if e.size < 3 or np.ptp(x) == 0.0 or np.ptp(e) == 0.0:
                rec[p] = None
                continue
            rho = stats.spearmanr(x, e).statistic
            rec[p] = None if not math.isfinite(rho) else float(rho)
        out[c] = rec
    return out

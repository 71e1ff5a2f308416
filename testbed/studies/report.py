"""A study's outputs: ``results.csv``, ``summary.json`` and the figures."""

from __future__ import annotations

import csv
import io

from ..output import atomic_path, save_figure, write_json
from .analysis import controller_statistics, paired_comparison, sensitivity
from .population import PARAMETERS

__all__ = ["write_report", "COLUMNS", "column_name", "read_results"]

#: Result columns after ``plant``, ``controller`` and the sampled parameters, with units.
COLUMNS = {"rms_error": "m", "max_error": "m", "rms_current": "A", "saturated_fraction": "1",
           "diverged": ""}

_ROTARY = {"m": "rad", "kg": "kg m^2", "N/A": "N m/A", "N": "N m", "m/s": "rad/s",
           "N s/m": "N m s/rad", "N/m": "N m/rad"}


def column_name(key, axis="linear"):
    """``"mass [kg]"``: the CSV column of a row key, with its unit (rotary units on a rotary axis)."""
    unit = PARAMETERS.get(key, COLUMNS.get(key, ""))
    if axis == "rotary":
        unit = _ROTARY.get(unit, unit)
    return f"{key} [{unit}]" if unit else key


def _csv_text(rows, keys, axis):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([column_name(k, axis) for k in keys])
    for r in rows:
        w.writerow(["" if r.get(k) is None else (repr(float(r[k]))
                                                  if isinstance(r.get(k), float) else r[k])
                    for k in keys])
    return buf.getvalue()


def read_results(path):
    """The rows of a ``results.csv`` (plain csv; ``pandas.read_csv(path)`` reads it too)."""
    with open(path, newline="") as fh:
        rd = csv.reader(fh)
        header = next(rd)
        keys = [h.split(" [")[0] for h in header]
        out = []
        for line in rd:
            r = {}
            for k, v in zip(keys, line):
                if k in ("controller", "diverged"):
                    r[k] = v or None
                elif k == "plant":
                    r[k] = int(v)
                else:
                    r[k] = float(v) if v != "" else None
            out.append(r)
    return out


def write_report(spec, rows, out, *, plots=True) -> dict:
    """Write ``results.csv``, ``summary.json`` (and figures) for ``rows``; return the summary."""
    names = [c.name for c in spec.controllers]
    order = {n: i for i, n in enumerate(names)}
    rows = sorted(rows, key=lambda r: (r["plant"], order.get(r["controller"], len(order))))
    varied = list(spec.make_population().varied)
    keys = ["plant", "controller"] + varied + list(COLUMNS)
    with atomic_path(out / "results.csv", ".csv") as tmp:
        tmp.write_text(_csv_text(rows, keys, spec.axis))
    stats = controller_statistics(rows, names)
    paired = paired_comparison(rows, names, spec.baseline, seed=spec.seed)
    sens = sensitivity(rows, names, varied)
    summary = {
        "study": spec.name,
        "fingerprint": spec.fingerprint(),
        "axis": spec.axis,
        "plants": len({r["plant"] for r in rows}),
        "controllers": names,
        "baseline": spec.baseline,
        "duration_s": spec.duration,
        "settle_s": spec.settle,
        "reference": spec.reference,
        "units": {k: column_name(k, spec.axis) for k in varied + list(COLUMNS)},
        "statistics": stats,
        "paired_vs_baseline": paired,
        "sensitivity_spearman": sens,
    }
    write_json(out / "summary.json", summary)
    if plots and rows:
        from ..plots.montecarlo import error_cdfs, sensitivity_heatmap
        scale, unit = (1e6, "um") if spec.axis == "linear" else (65536 / 6.283185307179586,
                                                                 "counts")
        save_figure(error_cdfs(rows, names, error_scale=scale, error_unit=unit,
                               title=f"{spec.name}: {summary['plants']} plants"),
                    out / "error_cdf.png")
        if varied:
            save_figure(sensitivity_heatmap(sens, names, varied,
                                            labels={p: column_name(p, spec.axis)
                                                    for p in varied}),
                        out / "sensitivity.png")
    return summary

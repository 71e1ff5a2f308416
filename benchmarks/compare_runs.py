"""Compare two scenario output folders: summary.json (wall times aside) and every .npz, bit for bit.

    python benchmarks/compare_runs.py OLD_DIR NEW_DIR

Exit status 0 when everything matches; prints each difference otherwise.
Used to show that a reshaped or faster path changed no result.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

_IGNORED = {"wall_time_s", "wall_time"}


def _walk(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in _IGNORED:
                continue
            if k not in a or k not in b:
                out.append(f"{path}/{k}: only in {'new' if k in b else 'old'}")
                continue
            _walk(a[k], b[k], f"{path}/{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: length {len(a)} != {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            _walk(x, y, f"{path}[{i}]", out)
    elif a != b and not (isinstance(a, float) and isinstance(b, float)
                         and math.isnan(a) and math.isnan(b)):
        out.append(f"{path}: {a!r} != {b!r}")


def compare(old: Path, new: Path) -> list:
    out = []
    sa, sb = old / "summary.json", new / "summary.json"
    if sa.exists() or sb.exists():
        _walk(json.loads(sa.read_text()), json.loads(sb.read_text()), "summary.json", out)
    names = sorted({p.name for p in old.glob("*.npz")} | {p.name for p in new.glob("*.npz")})
    for name in names:
        if not (old / name).exists() or not (new / name).exists():
            out.append(f"{name}: only in {'new' if (new / name).exists() else 'old'}")
            continue
        with np.load(old / name) as za, np.load(new / name) as zb:
            for k in sorted(set(za.files) | set(zb.files)):
                if k not in za.files or k not in zb.files:
                    out.append(f"{name}:{k}: only in {'new' if k in zb.files else 'old'}")
                    continue
                x, y = za[k], zb[k]
                if x.shape != y.shape or x.dtype != y.dtype:
                    out.append(f"{name}:{k}: shape/dtype {x.shape} {x.dtype} != {y.shape} {y.dtype}")
                elif not np.array_equal(x, y, equal_nan=x.dtype.kind == "f"):
                    d = np.max(np.abs(x.astype(float) - y.astype(float))) if x.dtype.kind in "fiub" else "?"
                    out.append(f"{name}:{k}: differs (max |diff| {d})")
    return out


if __name__ == "__main__":
    diffs = compare(Path(sys.argv[1]), Path(sys.argv[2]))
    for d in diffs:
        print(d)
    print("identical" if not diffs else f"{len(diffs)} difference(s)")
    sys.exit(1 if diffs else 0)

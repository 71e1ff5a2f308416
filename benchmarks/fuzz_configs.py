"""Fuzz the testbed with generated VALID configurations, outside the test suite.

The generators are the hypothesis strategies of ``tests/_strategies.py`` (the
ones ``tests/test_properties.py`` uses with fewer examples).  Per family,
``--n`` configurations (default 1,000) are drawn with hypothesis (seeded by
``--seed``, no shrinking, no database) and each is run and judged by the
family's runner:

* ``plants``  - an axis of every law (Coulomb+viscous, Stribeck, LuGre in both
  discretisations, sums, ripple/cogging) driven open loop for a fraction of a
  second, with the friction invariants;
* ``loops``   - a PID or adaptive backstepping (with and without a fuzzy model)
  in ``simulate`` on such a plant, on every reference;
* ``restore`` - a load that raises mid-run: refused steps, then ``restore``
  continues bit for bit;
* ``designs`` - ``PID.design`` over masses, bandwidths, phase margins, ratios;
* ``fuzzy``   - ``FuzzyFrictionModel.fit`` on generated data sets;
* ``static``  - ``fit_static`` on generated data sets.

It prints one row per family: ran cleanly, refused clearly (a ValueError or
TypeError naming a parameter), refused unclearly (one naming none), crashed
(by exception type), NaN, MuJoCo reset,
invariant broken, not restorable, too slow (a case that exceeds ``--timeout``
wall seconds is stopped and counted), then the distinct failures with a count
and one spec each (the spec is a reproducer: ``tests/_strategies.py`` builds
it).

Usage::

    python benchmarks/fuzz_configs.py                  # 1,000 per family, seed 0
    python benchmarks/fuzz_configs.py --n 50 --family plants designs --seed 3
    python benchmarks/fuzz_configs.py --json out.json  # the table and every failure
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import re
import signal
import sys
import time
import warnings

os.environ.setdefault("MPLBACKEND", "Agg")
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))

from hypothesis import HealthCheck, Phase, given, settings  # noqa: E402
from hypothesis import seed as hseed  # noqa: E402

import _strategies as S  # noqa: E402

FAMILIES = {
    "plants": (S.axis_specs(), S.run_plant),
    "loops": (S.loop_specs(), S.run_loop),
    "restore": (S.restore_specs(), S.run_restore_spec),
    "designs": (S.design_specs(), S.run_design),
    "fuzzy": (S.fuzzy_specs(), S.run_fuzzy),
    "static": (S.static_specs(), S.run_static),
}

COLUMNS = ("ok", "refused", "unclear", "crash", "nan", "reset", "invariant", "restore", "slow")


class _Slow(Exception):
    pass


class _OutOfTime(BaseException):
    """The family's --budget is spent: stop drawing (the cases run so far are reported)."""


def _alarm(signum, frame):
    raise _Slow()


def _signature(outcome):
    """A failure's kind with its message's numbers blanked: the distinct failures."""
    text = re.sub(r"-?\d+(\.\d+)?(e[-+]?\d+)?", "#", outcome.detail)
    return f"{outcome.kind}: {text[:160]}"


def run_family(name, n, seed, timeout, budget=None):
    """Run ``n`` generated cases of family ``name`` (fewer if ``budget`` wall seconds run
    out); return (counts, crashes, failures, refusals, slowest)."""
    strategy, runner = FAMILIES[name]
    counts = collections.Counter()
    crashes = collections.Counter()
    failures = collections.defaultdict(list)
    refusals = collections.Counter()
    slowest = []

    @hseed(seed)
    @settings(max_examples=n, deadline=None, database=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck), derandomize=False)
    @given(strategy)
    def case(spec):
        if stop["out"] or (budget is not None and time.perf_counter() - start > budget):
            stop["out"] = True
            raise _OutOfTime()
        signal.setitimer(signal.ITIMER_REAL, timeout)
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                out = runner(spec)
        except _Slow:
            out = S.Outcome("slow", f"over {timeout:g} s")
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        slowest.append((time.perf_counter() - t0, out.kind, spec))
        slowest.sort(key=lambda r: -r[0])
        del slowest[3:]
        counts[out.kind] += 1
        if out.kind == "crash":
            crashes[out.detail.split(":")[0]] += 1
        if out.kind in ("refused", "unclear"):
            refusals[_signature(out)] += 1
        if not out.fine:
            failures[_signature(out)].append((out.detail, spec))

    signal.signal(signal.SIGALRM, _alarm)
    stop = {"out": False}
    start = time.perf_counter()
    try:
        case()
    except _OutOfTime:
        pass
    return counts, crashes, failures, refusals, slowest


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1000, help="configurations per family")
    ap.add_argument("--seed", type=int, default=0, help="hypothesis seed")
    ap.add_argument("--family", nargs="+", choices=list(FAMILIES), default=list(FAMILIES))
    ap.add_argument("--timeout", type=float, default=30.0,
                    help="wall seconds a case may take before it counts as slow")
    ap.add_argument("--budget", type=float, default=None,
                    help="wall seconds per family; stop drawing then (the count says how many ran)")
    ap.add_argument("--json", help="write the table and every failure to this file")
    ap.add_argument("--refusals", action="store_true", help="list the distinct refusals too")
    args = ap.parse_args(argv)
    if args.n < 1:
        ap.error("--n must be >= 1")

    rows, report = [], {}
    print(f"fuzz_configs: --n {args.n} --seed {args.seed}", flush=True)
    for name in args.family:
        t0 = time.perf_counter()
        counts, crashes, failures, refusals, slowest = run_family(name, args.n, args.seed,
                                                                  args.timeout, args.budget)
        wall = time.perf_counter() - t0
        rows.append((name, counts, crashes, wall))
        report[name] = {"counts": dict(counts), "crashes": dict(crashes), "wall_s": wall,
                        "failures": {k: [{"detail": d, "spec": repr(s)} for d, s in v]
                                     for k, v in failures.items()},
                        "refusals": dict(refusals),
                        "slowest": [{"wall_s": w, "kind": k, "spec": repr(sp)}
                                    for w, k, sp in slowest]}
        _print_family(name, report[name], args.refusals)
        if args.json:
            with open(args.json, "w") as fh:
                json.dump(report, fh, indent=1)
    print()
    print(_table(rows), flush=True)


def _table(rows):
    head = "| family | cases | " + " | ".join(COLUMNS) + " | crashes by type | wall s |"
    lines = [head, "| --- | ---: | " + " | ".join("---:" for _ in COLUMNS) + " | --- | ---: |"]
    for name, counts, crashes, wall in rows:
        by_type = ", ".join(f"{k} {v}" for k, v in crashes.most_common()) or "-"
        lines.append(f"| {name} | {sum(counts.values())} | "
                     + " | ".join(str(counts.get(c, 0)) for c in COLUMNS)
                     + f" | {by_type} | {wall:.0f} |")
    return "\n".join(lines)


def _print_family(name, rep, refusals):
    """One family's row, distinct failures, slowest cases (and refusals), as it finishes."""
    counts = collections.Counter(rep["counts"])
    print("\n" + _table([(name, counts, collections.Counter(rep["crashes"]), rep["wall_s"])]))
    fails = rep["failures"]
    if fails:
        print(f"\n## {name}: distinct failures")
        for sig, items in sorted(fails.items(), key=lambda kv: -len(kv[1])):
            print(f"\n- {len(items)} x {sig}\n  first: {items[0]['detail'][:300]}\n"
                  f"  spec: {items[0]['spec']}")
    print(f"\n## {name}: slowest cases")
    for row in rep["slowest"]:
        print(f"- {row['wall_s']:.2f} s ({row['kind']}): {row['spec']}")
    if refusals and rep["refusals"]:
        print(f"\n## {name}: refusals")
        for sig, c in sorted(rep["refusals"].items(), key=lambda kv: -kv[1]):
            print(f"- {c} x {sig}")
    sys.stdout.flush()


if __name__ == "__main__":
    main()

"""Running a study: tasks (batches of plants) on Dask, saved as they arrive, resumable.

One task is one batch of plants (``plants_per_task`` of them, every
controller of the study on each, in one :class:`testbed.AxisBatch`), run by
:func:`testbed.studies.task.run_task`.  :func:`run_study`

* starts a ``dask.distributed.LocalCluster`` of single-threaded worker
  processes (``workers``, default the machine's cores), or connects to a
  running cluster (``scheduler`` address, or ``DASK_SCHEDULER_ADDRESS``), or
  runs in this process (``workers=0``): the same code and the same results;
* writes every finished task to ``OUT/tasks/task-NNNN.json`` atomically as it
  arrives (``as_completed``), so a study killed by Ctrl-C, a lost worker or a
  closed laptop resumes: rerunning the same study into the same folder skips
  the finished tasks (it says how many) and computes only the rest; a task
  lost with its worker is retried (``retries``);
* then writes ``results.csv``, ``summary.json`` and the figures
  (:mod:`testbed.studies.report`).

Results do not depend on the number of workers or the order of completion:
plant ``i``'s parameters and seeds derive from the study seed and ``i``
alone, and the rows are sorted by plant and controller before they are
written.
"""

from __future__ import annotations

import json
import logging
import os
import re
import sys
from pathlib import Path

from .. import validation as V
from ..interrupts import hold_signals
from ..output import write_json
from ..progress import bar as progress_bar
from .spec import StudySpec, load_spec

__all__ = ["run_study", "task_plan", "TASKS_DIR", "check_scheduler", "SchedulerError"]

TASKS_DIR = "tasks"

#: A scheduler address: ``[scheme://]host[:port]`` (host a name, an IPv4 or a bracketed IPv6).
_ADDRESS = re.compile(r"^(?:[a-z][a-z0-9+.-]*://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+)"
                      r"(?::\d{1,5})?$")


class SchedulerError(ConnectionError):
    """The Dask scheduler given (``scheduler=``, ``--scheduler``) cannot be reached."""


def check_scheduler(name, address):
    """``address`` if it reads as a Dask scheduler address (``tcp://host:8786``), or None.

    Parameters
    ----------
    name : str
        The parameter as the user wrote it (``"scheduler"``, ``"--scheduler"``).
    address : str or None

    Returns
    -------
    str or None

    Raises
    ------
    TypeError
        Not a str (or None).
    ValueError
        Not of the form ``[scheme://]host[:port]``.

    Examples
    --------
    >>> check_scheduler("scheduler", "tcp://10.0.0.5:8786")
    'tcp://10.0.0.5:8786'
    >>> check_scheduler("--scheduler", "::")
    Traceback (most recent call last):
    ...
    ValueError: --scheduler must be an address such as tcp://host:8786, got '::'
    """
    if address is None:
        return None
    if not isinstance(address, str):
        raise TypeError(f"{name} must be an address such as tcp://host:8786 (a str) or None, "
                        f"got {address!r} ({type(address).__name__})")
    if not _ADDRESS.match(address.strip()):
        raise ValueError(f"{name} must be an address such as tcp://host:8786, got {address!r}")
    return address.strip()


def task_plan(spec: StudySpec) -> list:
    """The plant indices of each task: ``[[0, 1, ..], [..], ...]``."""
    n = spec.plants * spec.make_population().combinations()
    k = spec.plants_per_task
    return [list(range(s, min(s + k, n))) for s in range(0, n, k)]


def check_folder(spec: StudySpec, out, name="out"):
    """Refuse a folder ``out`` that holds another study (its ``study.json``'s fingerprint).

    Parameters
    ----------
    spec : StudySpec
    out : path
    name : str
        The folder's parameter as the user wrote it (``"out"``, ``"--out"``).

    Raises
    ------
    ValueError
        ``out`` holds another study, or an unreadable ``study.json``.
    """
    meta = Path(out) / "study.json"
    if not meta.is_file():
        return
    try:
        old = json.loads(meta.read_text())
        other = old.get("fingerprint")
    except (OSError, ValueError, AttributeError):
        raise ValueError(f"{name} {out} holds an unreadable study.json: choose a new folder "
                         f"(or --force)") from None
    fp = spec.fingerprint()
    if other != fp:
        raise ValueError(f"{name} {out} holds another study (fingerprint {other}, this one "
                         f"{fp}): choose a new folder")


def _task_path(out: Path, i: int) -> Path:
    return out / TASKS_DIR / f"task-{i:04d}.json"


def _finished(out: Path, i: int, fingerprint: str, plants: list):
    path = _task_path(out, i)
    if not path.is_file():
        return None
    try:
        d = json.loads(path.read_text())
    except (OSError, ValueError):
        return None                      # unreadable (never half-written: atomic) -> redo
    if d.get("fingerprint") != fingerprint or d.get("plants") != plants:
        return None
    return d


def run_study(spec, out, *, workers=None, scheduler=None, retries=2, progress=None,
              task_fn=None, report=True, plots=True):
    """Run (or resume) ``spec`` into the folder ``out``; returns the summary dict.

    Parameters
    ----------
    spec : StudySpec, dict or path
        The study (:func:`testbed.studies.spec.load_spec`).
    out : path
        Output folder (created).  It must be empty, or hold this same study
        (resumed), or the results of another study are refused.
    workers : int or None
        Local worker processes (single-threaded); None: the machine's cores;
        0: run the tasks in this process.
    scheduler : str or None
        Address of a running Dask scheduler (``tcp://host:8786``); default
        ``DASK_SCHEDULER_ADDRESS`` if set.  Overrides ``workers``.  One that
        cannot be reached raises :class:`SchedulerError`.
    retries : int
        Times a task lost with its worker is resubmitted.
    progress : bool or None
        Progress bar over the tasks (rate, ETA); None: when stderr is a terminal.
    task_fn : callable, optional
        ``task_fn(spec_dict, plant_indices) -> rows``; default
        :func:`testbed.studies.task.run_task`.
    report, plots : bool
        Write results.csv/summary.json (and the figures).

    Notes
    -----
    The local cluster starts its workers as new processes (spawn): call
    ``run_study`` from a script under ``if __name__ == "__main__":``, as any
    multiprocessing program must (``testbed study`` and ``testbed run
    monte-carlo`` do).
    """
    spec = load_spec(spec)
    workers = V.integer("workers", workers, ge=0, allow_none=True)
    retries = V.integer("retries", retries, ge=0)
    if scheduler is not None:
        scheduler = check_scheduler("scheduler", scheduler)
    else:
        scheduler = check_scheduler("DASK_SCHEDULER_ADDRESS",
                                    os.environ.get("DASK_SCHEDULER_ADDRESS") or None)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if task_fn is None:
        from .task import run_task as task_fn
    fp = spec.fingerprint()
    meta = out / "study.json"
    check_folder(spec, out)
    write_json(meta, {"fingerprint": fp, "spec": spec.to_dict()})
    plan = task_plan(spec)
    done = {}
    for i, plants in enumerate(plan):
        d = _finished(out, i, fp, plants)
        if d is not None:
            done[i] = d
    todo = [i for i in range(len(plan)) if i not in done]
    if done:
        print(f"study: {len(done)} of {len(plan)} tasks already done in {out}; "
              f"computing the other {len(todo)}", file=sys.stderr, flush=True)
    bar = progress_bar(len(plan), desc="study", unit="task", show=progress, initial=len(done))
    spec_dict = spec.to_dict()

    def save(i, rows):
        d = {"fingerprint": fp, "task": i, "plants": plan[i], "rows": rows}
        write_json(_task_path(out, i), d)
        done[i] = d
        bar.update(1)

    try:
        if todo and workers == 0 and not scheduler:
            for i in todo:
                save(i, task_fn(spec_dict, plan[i]))
        elif todo:
            _run_dask(todo, plan, spec_dict, task_fn, save, workers, scheduler, retries, fp)
    finally:
        bar.close()
    rows = [r for i in sorted(done) for r in done[i]["rows"]]
    if not report:
        return {"tasks": len(plan), "rows": rows}
    from .report import write_report
    return write_report(spec, rows, out, plots=plots)


def _run_dask(todo, plan, spec_dict, task_fn, save, workers, scheduler, retries, fp):
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = client = None
    try:
        with hold_signals():           # a cluster half started would be left to its workers
            if scheduler:
                try:
                    client = Client(scheduler)
                except OSError as exc:
                    raise SchedulerError(f"cannot reach the Dask scheduler at {scheduler}: "
                                         f"{exc}") from None
            else:
                n = workers or os.cpu_count() or 1
                cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                       dashboard_address=":0", silence_logs=logging.ERROR)
                client = Client(cluster)
        futures = {client.submit(task_fn, spec_dict, plan[i], key=f"testbed-{fp}-task-{i}",
                                 retries=retries, pure=False): i for i in todo}
        for fut in as_completed(futures):
            save(futures[fut], fut.result())
    finally:
        with hold_signals():           # closed whole, also under a second Ctrl-C
            if client is not None:
                client.close()
            if cluster is not None:
                cluster.close()

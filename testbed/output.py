"""Writing results: a new file first, then an atomic rename into place.

Every file a scenario writes (``summary.json``, PNG figures, ``.npz`` run
arrays) goes through these helpers, so an interrupted run never leaves a
half-written result behind.

The files of a run.  While a scenario runs (inside :func:`recording`), every
file :func:`atomic_path` puts into the run's folder is listed in the folder's
:data:`MANIFEST` as it is written.  That list is the one definition of "the
files a run writes": :func:`previous_outputs` reads it to tell whether a
folder already holds a run, and :func:`clear_outputs` removes exactly those
files (``testbed run NAME --out DIR --force``), never anything else in the
folder.  A folder written before manifests existed falls back to the names
scenarios wrote then (:data:`LEGACY_OUTPUTS`).

Interruption: inside :func:`testbed.interrupts.interruptible` (the ``testbed``
command runs every scenario and study in it) a SIGINT or SIGTERM that
arrives while :func:`atomic_path` writes a file is held until the file is in
place (or its temporary removed), then raised: an interrupted run leaves
complete files only, never a hidden temporary.
"""

from __future__ import annotations

import contextvars
import fnmatch
import json
import math
import os
import tempfile
import time
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path

import numpy as np

from .interrupts import Terminated, hold_signals, interruptible

__all__ = ["new_run_dir", "atomic_path", "write_json", "write_npz", "save_figure", "to_jsonable",
           "MANIFEST", "LEGACY_OUTPUTS", "recording", "previous_outputs", "clear_outputs",
           "interruptible", "Terminated", "SLOW_WRITE_ENV"]

#: The list of the files a run wrote, beside them in its folder (JSON: ``files``, names).
MANIFEST = "manifest.json"

#: The names scenarios wrote before :data:`MANIFEST` existed (shell patterns): what a folder
#: without a manifest is taken to hold of a run.
LEGACY_OUTPUTS = ("summary.json", "*.npz", "*.png", "fuzzy_model.json", "model.json",
                  "k_tracking.json", "fuzzy_delta_*.json")

#: the recorder of the run being written (see :func:`recording`), or None
_RECORDER = contextvars.ContextVar("testbed_run_outputs", default=None)


def new_run_dir(name: str, out: str | os.PathLike | None = None) -> Path:
    """The output folder: ``out`` if given (created), else a new ``runs/NAME-YYYYmmdd-HHMMSS``.

    ``name`` must be a non-empty str, ``out`` None, a str or a path (TypeError/ValueError
    naming them otherwise).
    """
    if not isinstance(name, str) or not name:
        raise (TypeError if not isinstance(name, str) else ValueError)(
            f"name must be a non-empty str, got {name!r}")
    if out is not None and not isinstance(out, (str, os.PathLike)):
        raise TypeError(f"out must be a folder path (str or os.PathLike) or None, got {out!r} "
                        f"({type(out).__name__})")
    if out is None:
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
        base = Path("runs") / f"{name}-{stamp}"
        path, k = base, 1
        while path.exists():
            k += 1
            path = base.with_name(f"{base.name}-{k}")
    else:
        path = Path(out)
    path.mkdir(parents=True, exist_ok=True)
    return path


def _umask() -> int:
    """The process' umask (read from ``/proc/self/status`` where it can be: no change)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: Test hook: seconds every :func:`atomic_path` block waits before its file is renamed
#: into place (unset or 0: none), so that a test can send a signal while a file is being
#: written.  Not for normal use.
SLOW_WRITE_ENV = "TESTBED_SLOW_WRITE"


@contextmanager
def atomic_path(path, suffix: str = ".tmp"):
    """Yield a temporary path beside ``path``; rename it into place if the block succeeds.

    The one place results are written: the temporary file is hidden
    (``.NAME.XXXX``), created with the mode the umask gives (``0o666 &
    ~umask``; ``mkstemp`` alone would leave it 0600), renamed over ``path``
    atomically on success and removed on any exception, so an interrupted
    write never leaves a half-written result.  Inside :func:`interruptible`,
    SIGINT and SIGTERM are held until the file is in place (or removed).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_path(d / "a.txt") as tmp:
    ...     _ = tmp.write_text("hello")
    >>> sorted(p.name for p in d.iterdir())
    ['a.txt']
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with hold_signals():
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
        tmp = Path(tmp)
        try:
            os.close(fd)
            os.chmod(tmp, 0o666 & ~_umask())
            yield tmp
            slow = os.environ.get(SLOW_WRITE_ENV)
            if slow:
                time.sleep(float(slow))
            os.replace(tmp, path)
        finally:
            if tmp.exists():
                tmp.unlink()
        recorder = _RECORDER.get()
        if recorder is not None:
            recorder.add(path)


class _Recorder:
    """The files written into ``folder`` so far, kept in ``folder / MANIFEST``."""

    def __init__(self, folder: Path, meta: dict):
        self.folder = folder.resolve()
        self.meta = dict(meta)
        self.files: list[str] = []

    def add(self, path: Path) -> None:
        path = Path(path)
        if path.name == MANIFEST or path.parent.resolve() != self.folder:
            return
        if path.name not in self.files:
            self.files.append(path.name)
            self.write()

    def write(self) -> None:
        token = _RECORDER.set(None)          # the manifest does not list itself
        try:
            write_json(self.folder / MANIFEST, dict(self.meta, files=self.files))
        finally:
            _RECORDER.reset(token)


@contextmanager
def recording(folder, **meta):
    """List every file written into ``folder`` inside the block in ``folder / MANIFEST``.

    The manifest is rewritten (atomically) after each new file, so an
    interrupted run still lists what it wrote.  Files written elsewhere (or by
    code outside the block) are not listed.

    Parameters
    ----------
    folder : str or os.PathLike
        The run's output folder.
    **meta
        JSON-ready entries stored beside ``files`` (e.g. ``scenario``).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with recording(d, scenario="demo"):
    ...     _ = write_json(d / "summary.json", {"a": 1})
    >>> json.loads((d / MANIFEST).read_text())
    {'scenario': 'demo', 'files': ['summary.json']}
    >>> previous_outputs(d)
    ['manifest.json', 'summary.json']
    """
    token = _RECORDER.set(_Recorder(Path(folder), meta))
    try:
        yield
    finally:
        _RECORDER.reset(token)


def _plain_file(folder: Path, name) -> bool:
    """Whether ``name`` is a bare file name (no folder part, not hidden) of a file in ``folder``."""
    if not isinstance(name, str) or not name or name != os.path.basename(name) \
            or name.startswith(".") or name in (os.curdir, os.pardir):
        return False
    p = folder / name
    return p.is_symlink() or p.is_file()


def previous_outputs(folder) -> list[str]:
    """The names of the files of a previous run in ``folder`` (sorted; empty: none).

    With a :data:`MANIFEST`: the files it lists that exist, and the manifest
    itself.  Without one (a folder from before manifests), or with an
    unreadable one: the files matching :data:`LEGACY_OUTPUTS` (and the
    unreadable manifest).  Only plain files directly in ``folder``: never a
    sub-folder, a hidden file or a path outside it.

    Parameters
    ----------
    folder : str or os.PathLike

    Returns
    -------
    list of str
    """
    folder = Path(folder)
    if not folder.is_dir():
        return []
    manifest = folder / MANIFEST
    names = None
    if manifest.is_file():
        try:
            names = list(json.loads(manifest.read_text())["files"])
        except (OSError, ValueError, KeyError, TypeError):
            names = None                       # unreadable: fall back to the names
    if names is None:
        names = [p.name for p in folder.iterdir()
                 if any(fnmatch.fnmatchcase(p.name, pat) for pat in LEGACY_OUTPUTS)]
    found = sorted({n for n in names if _plain_file(folder, n)} - {MANIFEST})
    if manifest.is_file() and found:
        found = sorted(found + [MANIFEST])
    return found


def clear_outputs(folder) -> list[str]:
    """Remove the files of the previous run in ``folder`` (:func:`previous_outputs`).

    Parameters
    ----------
    folder : str or os.PathLike

    Returns
    -------
    list of str
        The names removed.
    """
    folder = Path(folder)
    names = previous_outputs(folder)
    for name in names:
        (folder / name).unlink(missing_ok=True)
    return names


def to_jsonable(obj):
    """Convert numpy scalars/arrays (recursively) to plain JSON types; NaN/inf -> None."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def write_json(path, obj) -> Path:
    """Write ``obj`` as indented JSON atomically."""
    with atomic_path(path, ".tmp") as tmp:
        with open(tmp, "w") as fh:
            json.dump(to_jsonable(obj), fh, indent=2, sort_keys=False)
            fh.write("\n")
    return Path(path)


def write_npz(path, **arrays) -> Path:
    """Write arrays to a compressed ``.npz`` atomically."""
    with atomic_path(path, ".npz") as tmp:
        np.savez_compressed(tmp, **arrays)
    return Path(path)


def save_figure(fig, path, dpi: int = 120) -> Path:
    """Save a matplotlib figure as PNG atomically and close it."""
    import matplotlib.pyplot as plt

    try:
        with atomic_path(path, ".png") as tmp:
            fig.savefig(tmp, dpi=dpi, format="png", bbox_inches="tight")
    finally:
        plt.close(fig)
    return Path(path)

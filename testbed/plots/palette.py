"""One colour per controller name, the same in every figure.

:data:`CONTROLLER_COLORS` fixes the colour of every run name the scenarios
use (the paper studies, friction drift, model accuracy); :func:`color` looks a
name up and gives an unknown name (a user's controller) a colour of its own
that depends only on the name (a CRC-32 of it picks from :data:`FALLBACK`), so
it does not change when runs are added, removed or reordered.
:func:`sequence` colours the members of a parameter sweep in their order.

Examples
--------
>>> color("pid")
'#8c564b'
>>> color("my-controller") == color("my-controller")
True
"""

from __future__ import annotations

import zlib

__all__ = ["CONTROLLER_COLORS", "FALLBACK", "color", "colors", "sequence"]

#: Colours of the scenarios' run names (matplotlib's tab10 and a few more).  Names of
#: the same controller in different studies share a colour: ``adaptive`` is the paper's
#: backstepping (28) + (33c) with the fuzzy model, ``none`` is ``backstepping-no-model``.
CONTROLLER_COLORS = {
    # linear-paper, rotary-paper
    "backstepping-fuzzy": "#1f77b4",        # blue
    "backstepping-fuzzy-27a": "#17becf",    # cyan
    "backstepping-fuzzy-29b": "#2ca02c",    # green
    "backstepping-literal": "#9467bd",      # purple
    "backstepping-no-model": "#7f7f7f",     # grey
    "pid": "#8c564b",                       # brown
    "pid-fuzzy-ff": "#e377c2",              # pink
    # friction-drift
    "adaptive": "#1f77b4",                  # = backstepping-fuzzy
    "fixed": "#d62728",                     # red
    "adaptive-no-drift": "#ff7f0e",         # orange
    # model-accuracy anchors
    "exact": "#000000",                     # black
    "none": "#7f7f7f",                      # = backstepping-no-model
}

#: Colours for names not in :data:`CONTROLLER_COLORS` (none of them is used there).
FALLBACK = ("#bcbd22", "#393b79", "#8c6d31", "#843c39", "#7b4173", "#3182bd", "#e6550d",
            "#31a354", "#756bb1", "#636363", "#ad494a", "#6b6ecf")


def color(name: str) -> str:
    """The colour of the run ``name`` (a hex string).

    Parameters
    ----------
    name : str
        A run (controller) name.

    Returns
    -------
    str
        :data:`CONTROLLER_COLORS` ``[name]``, else a :data:`FALLBACK` colour
        chosen by ``zlib.crc32(name)`` (the same in every process and run).
    """
    name = str(name)
    if name in CONTROLLER_COLORS:
        return CONTROLLER_COLORS[name]
    return FALLBACK[zlib.crc32(name.encode("utf-8")) % len(FALLBACK)]


def colors(names) -> dict:
    """``{name: color(name)}`` for an iterable of run names."""
    return {n: color(n) for n in names}


def sequence(names, cmap: str = "viridis") -> dict:
    """Colours for the members of a parameter sweep, in their order along ``cmap``.

    Parameters
    ----------
    names : sequence of str
        The sweep's runs, from one end of the swept parameter to the other.
    cmap : str, optional
        A matplotlib colormap; its darkest 85 % is used (the yellow end reads
        badly on white).

    Returns
    -------
    dict
        name -> RGBA tuple.
    """
    import matplotlib

    names = list(names)
    cm = matplotlib.colormaps[cmap]
    n = len(names)
    return {nm: cm(0.85 * (j / (n - 1) if n > 1 else 0.0)) for j, nm in enumerate(names)}

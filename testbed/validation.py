"""The one rule for arguments at the package's boundary.

Every public entry point checks its arguments with these helpers, so that a
bad value is refused where the user wrote it, with one message style::

    <parameter> must be <what is allowed> [<unit>], got <value as given>

for example ``mass must be > 0 kg, got -1.0`` or ``seed must be an integer
>= 0 or None, got 'a' (str)``.

A number is a real number that is not a string and not a bool; numpy scalars
and 0-d arrays count as numbers.  Numbers must be finite unless a helper says
otherwise.

Examples
--------
>>> real("mass", 2.5, gt=0.0, unit="kg")
2.5
>>> real("mass", -1, gt=0.0, unit="kg")
Traceback (most recent call last):
...
ValueError: mass must be > 0 kg, got -1
>>> real("mass", "2.5", gt=0.0, unit="kg")
Traceback (most recent call last):
...
TypeError: mass must be a real number > 0 kg, got '2.5' (str)
"""

from __future__ import annotations

import math
from numbers import Integral, Real

import numpy as np

__all__ = ["real", "positive", "nonnegative", "integer", "seed", "choice", "vector",
           "describe_range", "is_number", "as_number", "finite_array"]


def _show(value) -> str:
    """The value as the user wrote it: its repr (cut at 80 characters), with the type for non-numbers."""
    text = repr(value)
    if len(text) > 80:
        text = text[:77] + "..."
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (Real, np.ndarray)):
        return f"{text} ({type(value).__name__})"
    return text


def is_number(value) -> bool:
    """Whether ``value`` is a real number: int, float, numpy scalar or 0-d array; not bool/str.

    Examples
    --------
    >>> is_number(2), is_number(np.float32(2.5)), is_number(np.array(1.0))
    (True, True, True)
    >>> is_number(True), is_number("2"), is_number(np.array([1.0]))
    (False, False, False)
    """
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, np.ndarray):
        return value.ndim == 0 and value.dtype.kind in "iuf"
    return isinstance(value, Real)


def describe_range(gt=None, ge=None, lt=None, le=None, unit: str = "") -> str:
    """The allowed range as text: ``"> 0 kg"``, ``"in [0, 1]"``, ``""`` (any value).

    Examples
    --------
    >>> describe_range(gt=0.0, unit="s")
    '> 0 s'
    >>> describe_range(ge=0, lt=1)
    'in [0, 1)'
    """
    lo = (gt, "(") if gt is not None else ((ge, "[") if ge is not None else None)
    hi = (lt, ")") if lt is not None else ((le, "]") if le is not None else None)
    u = f" {unit}" if unit else ""
    if lo is not None and hi is not None:
        return f"in {lo[1]}{lo[0]:g}, {hi[0]:g}{hi[1]}{u}"
    if lo is not None:
        return f"{'>' if lo[1] == '(' else '>='} {lo[0]:g}{u}"
    if hi is not None:
        return f"{'<' if hi[1] == ')' else '<='} {hi[0]:g}{u}"
    return unit and f"in {unit}"


def real(name: str, value, *, gt=None, ge=None, lt=None, le=None, unit: str = "",
         allow_none: bool = False, finite: bool = True):
    """Return ``value`` as a float after checking it; raise naming ``name`` otherwise.

    Parameters
    ----------
    name : str
        The parameter as the user wrote it (``"mass"``, ``"--duration"``).
    value : object
        What the user gave.
    gt, ge, lt, le : float, optional
        Strict or inclusive bounds.
    unit : str, optional
        Unit shown in the message (``"kg"``, ``"N s/m"``).
    allow_none : bool, optional
        Accept ``None`` (returned as is).
    finite : bool, optional
        Refuse NaN and infinities (default).  With ``finite=False`` NaN is
        still refused; an infinity must satisfy the bounds.

    Returns
    -------
    float or None

    Raises
    ------
    TypeError
        ``value`` is not a real number (a string, a bool, an array, ...).
    ValueError
        Not finite, or outside the range.
    """
    if value is None and allow_none:
        return None
    rng = describe_range(gt, ge, lt, le, unit)
    none = " or None" if allow_none else ""
    if not is_number(value):
        what = f"a real number{' ' + rng if rng else ''}{none}"
        raise TypeError(f"{name} must be {what}, got {_show(value)}")
    f = float(value)
    if math.isnan(f) or (finite and math.isinf(f)):
        bounded = any(b is not None for b in (gt, ge, lt, le))
        what = (f"finite and {rng}" if bounded
                else f"a finite number{' in ' + unit if unit else ''}")
        raise ValueError(f"{name} must be {what}{none}, got {_show(value)}")
    if ((gt is not None and not f > gt) or (ge is not None and not f >= ge)
            or (lt is not None and not f < lt) or (le is not None and not f <= le)):
        raise ValueError(f"{name} must be {rng}{none}, got {_show(value)}")
    return f


def positive(name: str, value, unit: str = "", *, allow_none: bool = False):
    """A finite number > 0, as a float: ``real(name, value, gt=0, unit=unit)``.

    ``name``, ``value``, ``unit`` and ``allow_none`` are those of
    :func:`real`; TypeError for a non-number, ValueError for a non-finite
    number or one <= 0.

    Examples
    --------
    >>> positive("timestep", 1e-4, "s")
    0.0001
    >>> positive("timestep", 0, "s")
    Traceback (most recent call last):
    ...
    ValueError: timestep must be > 0 s, got 0
    """
    return real(name, value, gt=0.0, unit=unit, allow_none=allow_none)


def nonnegative(name: str, value, unit: str = "", *, allow_none: bool = False):
    """A finite number >= 0, as a float: ``real(name, value, ge=0, unit=unit)``.

    Parameters are those of :func:`positive`.

    Examples
    --------
    >>> nonnegative("settle", 0, "s")
    0.0
    >>> nonnegative("settle", float("nan"), "s")
    Traceback (most recent call last):
    ...
    ValueError: settle must be finite and >= 0 s, got nan
    """
    return real(name, value, ge=0.0, unit=unit, allow_none=allow_none)


def integer(name: str, value, *, ge=None, le=None, allow_none: bool = False):
    """Return ``value`` as an int (a Python or numpy integer, not a bool or a float).

    A float is refused even when it is whole (``3.0``): a count or an index
    written as a float is usually a slip, and silently truncating ``2.7``
    would hide one.

    Parameters
    ----------
    name : str
        The parameter as the user wrote it.
    value : object
        What the user gave: an ``int``, a numpy integer or a 0-d integer array.
    ge, le : int, optional
        Inclusive bounds.
    allow_none : bool, optional
        Accept ``None`` (returned as is).

    Returns
    -------
    int or None

    Raises
    ------
    TypeError
        Not an integer (a float, a bool, a string, ...).
    ValueError
        Outside ``[ge, le]``.

    Examples
    --------
    >>> integer("n", 300, ge=1)
    300
    >>> integer("n", 3.0, ge=1)
    Traceback (most recent call last):
    ...
    TypeError: n must be an integer >= 1, got 3.0
    >>> integer("n", 0, ge=1)
    Traceback (most recent call last):
    ...
    ValueError: n must be an integer >= 1, got 0
    """
    if value is None and allow_none:
        return None
    rng = describe_range(ge=ge, le=le)
    none = " or None" if allow_none else ""
    ok = (isinstance(value, (Integral, np.integer)) and not isinstance(value, (bool, np.bool_))) \
        or (isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iu")
    if not ok:
        raise TypeError(f"{name} must be an integer{' ' + rng if rng else ''}{none}, "
                        f"got {_show(value)}")
    i = int(value)
    if (ge is not None and i < ge) or (le is not None and i > le):
        raise ValueError(f"{name} must be an integer {rng}{none}, got {_show(value)}")
    return i


def seed(name: str, value):
    """A random seed: an integer >= 0, or None (fresh entropy from the OS).

    The one check for every ``seed`` parameter, so that numpy's own message
    for a bad seed never reaches the user.

    Examples
    --------
    >>> seed("seed", 7), seed("seed", None)
    (7, None)
    >>> seed("seed", "a")
    Traceback (most recent call last):
    ...
    TypeError: seed must be an integer >= 0 or None, got 'a' (str)
    """
    return integer(name, value, ge=0, allow_none=True)


def choice(name: str, value, options):
    """``value`` if it is one of ``options``; ValueError listing them otherwise.

    Parameters
    ----------
    name : str
        The parameter as the user wrote it.
    value : object
        What the user gave (an unhashable value is refused, not an error).
    options : collection
        The allowed values, listed in the message in their order.

    Examples
    --------
    >>> choice("lane", "python", ("auto", "compiled", "python"))
    'python'
    >>> choice("lane", "fast", ("auto", "compiled", "python"))
    Traceback (most recent call last):
    ...
    ValueError: lane must be one of 'auto', 'compiled', 'python', got 'fast' (str)
    """
    try:
        ok = value in options
    except TypeError:          # unhashable value against a set
        ok = False
    if not ok:
        shown = ", ".join(repr(o) for o in options)
        raise ValueError(f"{name} must be one of {shown}, got {_show(value)}")
    return value


def vector(name: str, value, *, size=None, min_size: int = 0, unit: str = "",
           finite: bool = True) -> np.ndarray:
    """A 1-D float array copy of ``value`` (a scalar becomes one element).

    Parameters
    ----------
    name : str
        The parameter as the user wrote it.
    value : array_like
        A sequence of real numbers (strings, bools-as-objects and nested
        ragged lists are refused).
    size : int, optional
        Required length.
    min_size : int, optional
        Minimum length.
    unit : str, optional
        Unit shown in the message.
    finite : bool, optional
        Refuse NaN and infinities, naming the first bad index.

    Returns
    -------
    numpy.ndarray
        A new float64 array of shape ``(n,)``; the caller may keep it.

    Raises
    ------
    TypeError
        Not a sequence of real numbers.
    ValueError
        Not 1-D, the wrong length, or a non-finite entry.

    Examples
    --------
    >>> vector("amplitudes", [0.02, 0.01], unit="N")
    array([0.02, 0.01])
    >>> vector("amplitudes", "abc", unit="N")
    Traceback (most recent call last):
    ...
    TypeError: amplitudes must be a sequence of real numbers in N, got 'abc' (str)
    >>> vector("speeds", [0.1, float("inf")])
    Traceback (most recent call last):
    ...
    ValueError: speeds must be finite; speeds[1] = inf (1 non-finite value(s))
    """
    what = f"{name} must be a sequence of real numbers{' in ' + unit if unit else ''}"
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{what}, got {_show(value)}")
    raw = _numeric(what, value)
    arr = np.array(raw, dtype=float, copy=True)
    arr = np.atleast_1d(arr)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got an array of shape {arr.shape}")
    if size is not None and arr.size != size:
        raise ValueError(f"{name} must have {size} entries, got {arr.size}")
    if arr.size < min_size:
        raise ValueError(f"{name} must have at least {min_size} entries, got {arr.size}")
    if finite:
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"{name} must be finite; {name}[{i}] = {float(arr[i])!r} "
                             f"({bad.size} non-finite value(s))")
    return arr


def as_number(name: str, value) -> float:
    """``value`` as a float if it is a real number, NaN and infinities included.

    For values that the caller checks for finiteness itself (a controller's
    output, where NaN is a divergence, not a bad argument): a string, a bool,
    None or an array is a ``TypeError``; numpy scalars and 0-d arrays count
    as numbers.

    Parameters
    ----------
    name : str
        What produced the value, as the user knows it
        (``"controller.update(sample, ref)"``).
    value : object

    Returns
    -------
    float

    Raises
    ------
    TypeError
        ``value`` is not a real number.

    Examples
    --------
    >>> as_number("controller.update(sample, ref)", np.float32(0.5))
    0.5
    >>> as_number("controller.update(sample, ref)", float("nan"))
    nan
    >>> as_number("controller.update(sample, ref)", "0.5")
    Traceback (most recent call last):
    ...
    TypeError: controller.update(sample, ref) must return a real number, got '0.5' (str)
    """
    if not is_number(value):
        raise TypeError(f"{name} must return a real number, got {_show(value)}")
    return float(value)


def _numeric(what, value) -> np.ndarray:
    """``np.asarray(value)`` if it holds real numbers only; TypeError starting with ``what``.

    A list or tuple with a bool entry is refused too (numpy would make it 1.0)."""
    if isinstance(value, (list, tuple)):
        flags = [e for e in value if isinstance(e, (bool, np.bool_))]
        if flags:
            raise TypeError(f"{what}, got an entry {_show(flags[0])}")
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):
        raise TypeError(f"{what}, got {_show(value)}") from None
    if raw.dtype.kind == "O":
        bad = [v for v in raw.ravel() if not is_number(v)]
        if bad:
            raise TypeError(f"{what}, got an entry {_show(bad[0])}")
    elif raw.dtype.kind not in "iuf":
        raise TypeError(f"{what}, got {_show(value)}")
    return raw


def finite_array(name: str, value, *, unit: str = "") -> np.ndarray:
    """``value`` as a float ndarray of any shape (a number gives a 0-d array), every entry finite.

    Numbers as :func:`is_number` counts them: strings, bools, None and other
    objects are refused (TypeError), NaN and infinities too (ValueError,
    naming the first bad entry by its flat index).

    Parameters
    ----------
    name : str
        The parameter as the user wrote it (``"v"``, ``"t"``).
    value : object
        A number or an array_like of numbers.
    unit : str, optional
        Unit shown in the message (``"m/s"``).

    Returns
    -------
    numpy.ndarray
        Float array of ``value``'s shape (a copy only where a conversion is needed).

    Raises
    ------
    TypeError
        ``value`` holds something other than real numbers.
    ValueError
        An entry is NaN or infinite.

    Examples
    --------
    >>> finite_array("v", [0.1, -0.2]).tolist()
    [0.1, -0.2]
    >>> finite_array("v", [0.1, float("nan")], unit="m/s")
    Traceback (most recent call last):
    ...
    ValueError: v must be finite (in m/s); v[1] = nan
    >>> finite_array("v", "0.1")
    Traceback (most recent call last):
    ...
    TypeError: v must be a real number or an array of real numbers, got '0.1' (str)
    """
    what = f"{name} must be a real number or an array of real numbers"
    if is_number(value):
        arr = np.asarray(value, dtype=float)
    else:
        if value is None or isinstance(value, (str, bytes, bool, np.bool_)):
            raise TypeError(f"{what}, got {_show(value)}")
        arr = np.asarray(_numeric(what, value), dtype=float)
    if not np.all(np.isfinite(arr)):
        i = int(np.flatnonzero(~np.isfinite(arr.ravel()))[0])
        where = f"{name}[{i}]" if arr.ndim else name
        u = f" (in {unit})" if unit else ""
        raise ValueError(f"{name} must be finite{u}; {where} = {float(arr.ravel()[i])!r}")
    return arr

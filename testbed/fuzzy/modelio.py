"""The fitted model outside Python: JSON text and files, a MATLAB ``.fis`` file, a figure.

:class:`ModelIO` is mixed into :class:`~testbed.fuzzy.FuzzyFrictionModel`;
the work is done by :mod:`.persistence` (JSON), :mod:`.fis` (the Fuzzy Logic
Toolbox file) and :mod:`.figure` (matplotlib).
"""

from __future__ import annotations

from . import persistence
from .fis import write_fis

__all__ = ["ModelIO"]


class ModelIO:
    """JSON round trip, files, ``.fis`` export and :meth:`plot` of a fitted model."""

    def to_json(self):
        """Serialise the fitted model to a JSON string (exact round trip).

        Floats are written with ``repr`` (shortest exact form), so
        :meth:`from_json` gives a model whose predictions are identical bit
        for bit.  Action curves, LLPs and the training history are not stored.

        Returns
        -------
        str
        """
        self._check_fitted()
        return persistence.to_json(self)

    @classmethod
    def from_json(cls, text):
        """Rebuild a fitted model from :meth:`to_json` output (text, not a file name).

        Parameters
        ----------
        text : str
            JSON text.  To read a file use :meth:`load`.

        Returns
        -------
        FuzzyFrictionModel

        Raises
        ------
        TypeError
            ``text`` is not a str (a path object, for example).
        ValueError
            ``text`` is not JSON (a file name, for example: the message points
            to :meth:`load`), not a model document, or another version.
        """
        return persistence.from_json(cls, text)

    def save(self, path):
        """Write the fitted model to a JSON file (:meth:`to_json`), atomically.

        The text goes to a temporary file beside ``path`` that is renamed into
        place, so an interrupted save never leaves a half-written file.

        Parameters
        ----------
        path : str or os.PathLike
            Destination file, e.g. ``"friction_model.json"`` (its folder is
            created if missing; an existing file is replaced).

        Returns
        -------
        pathlib.Path
            ``path``.

        Examples
        --------
        >>> import numpy as np, pathlib, tempfile
        >>> from testbed import FrictionData, build_fuzzy_model
        >>> v = np.concatenate([-np.linspace(1, 0.01, 100), np.linspace(0.01, 1, 100)])
        >>> m = build_fuzzy_model(FrictionData(np.zeros(200), v, np.sign(v) + 0.5 * v))
        >>> path = m.save(pathlib.Path(tempfile.mkdtemp()) / "friction_model.json")
        >>> type(m).load(path)(0.5) == m(0.5)        # identical, bit for bit
        True
        """
        self._check_fitted()
        return persistence.save(self, path)

    @classmethod
    def load(cls, path):
        """Read a model written by :meth:`save`.

        Parameters
        ----------
        path : str or os.PathLike
            The JSON file.

        Returns
        -------
        FuzzyFrictionModel
            Fitted; predictions identical bit for bit to the saved model's.

        Raises
        ------
        FileNotFoundError
            No such file.
        ValueError
            The file is not a model document (the message names the file).
        """
        return persistence.load(cls, path)

    def to_fis(self, path, velocity_range=None, position_range=None):
        """Write the model as a MATLAB Fuzzy Logic Toolbox file (Sugeno ``.fis``), atomically.

        ``fis = readfis("friction.fis")`` reads it in MATLAB (or GNU Octave's
        fuzzy-logic-toolkit); the file is also what the Simulink *Fuzzy Logic
        Controller* block takes.  Evaluate it with ``sign(v)`` as the last input:

        * velocity-only model (``inputs == ("velocity",)``):
          ``F = evalfis(fis, [v, sign(v)])``;
        * with position (``inputs == ("position", "velocity")``):
          ``F = evalfis(fis, [v, x, sign(v)])``

        (``evalfis(fis, input)`` is the argument order since MATLAB R2018b;
        before, ``evalfis(input, fis)``).  Rows of ``input`` are evaluated
        one by one.  In Simulink, feed the block ``[v; sign(v)]`` (or
        ``[v; x; sign(v)]``) through a Mux, with ``sign(v)`` from a Sign block.
        ``F`` is the model's friction force, N or N m, equal to
        :meth:`predict` ``(v)`` (or ``predict(v, x)``) to rounding, also at
        ``v = 0`` where both give the sliding friction 0 (plus the position
        term).  ``sign(v)`` must be exactly -1, 0 or 1: it switches between
        the rule sets of the two directions.

        The file has the inputs ``velocity`` (the bells of both directions,
        ``gbellmf``), ``position`` (only if the model uses it) and
        ``direction`` (three triangles that select the direction exactly),
        one linear output ``friction`` and product AND with weighted-average
        defuzzification.  The FIS and :meth:`predict` differ only where the
        memberships underflow, at inputs more than about ``1e37`` membership
        half widths from every centre; see :mod:`testbed.fuzzy.fis`.

        Parameters
        ----------
        path : str or os.PathLike
            Destination, ending in ``.fis``; the file stem (letters, digits,
            ``_``) becomes the FIS name.
        velocity_range : (float, float), optional
            ``Range`` of the velocity input, m/s or rad/s; default
            ``[-vmax, vmax]`` with ``vmax`` the largest speed of the data the
            model was fitted on.  MATLAB warns for inputs outside the range
            (``evalfisOptions``: ``OutOfRangeInputValueMessage``), which with
            the default flags extrapolation; give a wider range to silence it.
        position_range : (float, float), optional
            ``Range`` of the position input, m or rad; default the range of
            the data the model was fitted on.

        Returns
        -------
        pathlib.Path
            ``path``.

        Raises
        ------
        ValueError
            ``path`` does not end in ``.fis``, or a range is not increasing.

        Examples
        --------
        >>> import numpy as np, pathlib, tempfile
        >>> from testbed import FrictionData, build_fuzzy_model
        >>> v = np.concatenate([-np.linspace(1, 0.01, 100), np.linspace(0.01, 1, 100)])
        >>> m = build_fuzzy_model(FrictionData(np.zeros(200), v, np.sign(v) + 0.5 * v))
        >>> path = m.to_fis(pathlib.Path(tempfile.mkdtemp()) / "friction.fis")
        >>> lines = path.read_text().splitlines()
        >>> lines[:3]
        ['[System]', "Name='friction'", "Type='sugeno'"]
        >>> [ln for ln in lines if ln.startswith("Name=")]
        ["Name='friction'", "Name='velocity'", "Name='direction'", "Name='friction'"]
        """
        self._check_fitted()
        return write_fis(self, path, velocity_range, position_range)

    def plot(self, data=None, ax=None, unit="linear"):
        """Draw the model's friction curve over velocity, both directions.

        Solid over the velocities the model was fitted on, dashed beyond them
        (extrapolation), with the measured points if ``data`` is given.  A
        model that uses position gets its curve at five positions across the
        data range (one colour each) and a second panel with the friction
        against position at two speeds.

        Parameters
        ----------
        data : FrictionData, optional
            Measured triples to draw as points (N or N m).
        ax : matplotlib.axes.Axes, optional
            Axes to draw the velocity curve into; default a new figure (with
            the position panel when position is an input).
        unit : {"linear", "rotary"}, optional
            Axis labels in m, m/s, N (linear axis) or rad, rad/s, N m (rotary).

        Returns
        -------
        matplotlib.figure.Figure
            The figure (save it with ``fig.savefig("model.png")``).

        Examples
        --------
        >>> import numpy as np
        >>> from testbed import FrictionData, build_fuzzy_model
        >>> v = np.concatenate([-np.linspace(1, 0.01, 100), np.linspace(0.01, 1, 100)])
        >>> d = FrictionData(np.zeros(200), v, np.sign(v) + 0.5 * v)
        >>> fig = build_fuzzy_model(d).plot(d)
        >>> fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel()
        ('velocity v [m/s]', 'friction force F [N]')
        """
        from .figure import plot_model

        self._check_fitted()
        return plot_model(self, data, ax, unit)

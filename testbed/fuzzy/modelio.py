"""The fitted model outside Python: JSON text and files.

:class:`ModelIO` is mixed into :class:`~testbed.fuzzy.FuzzyFrictionModel`;
the work is done by :mod:`.persistence`.
"""

from __future__ import annotations

from . import persistence

__all__ = ["ModelIO"]


class ModelIO:
    """JSON round trip and JSON files of a fitted model."""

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

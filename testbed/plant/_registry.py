"""The registry the compiled passive callback reads (shared by :mod:`.compiled` and
:mod:`._ccallback`, so neither imports the other)."""

from __future__ import annotations

import numpy as np

#: Registry slots: ``reg[0]`` is the number of slots in use (high-water mark),
#: then ``(mjData address, header address)`` pairs; a freed slot has address 0.
MAX_SLOTS = 4096
REGISTRY = np.zeros(1 + 2 * MAX_SLOTS, dtype=np.int64)
SYMBOL = "testbed_passive_registry_v1"

#: Header of a registered simulation (int64): armed flag, number of axes,
#: addresses of qpos, qvel, qfrc_passive, params (n, P), state (n, S), io (n, 4),
#: and the row lengths P and S.
ARMED, NAXES, QPOS, QVEL, QFRC, PARAMS, STATE, IO, PLEN, SLEN = range(10)
HEADER_SIZE = 10


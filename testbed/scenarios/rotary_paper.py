"""The paper's section-5 study on the reference rotary axis (see :mod:`testbed.scenarios.paper`)."""

from __future__ import annotations

import functools

from . import paper

NAME = "rotary-paper"
DESCRIPTION = ("reference rotary axis: the same study on theta_d = 1.5 sin(2 t + pi/4) rad")
DEFAULT_DURATION = paper.DEFAULT_DURATION
STUDY = paper.ROTARY
add_arguments = paper.add_arguments
check_args = functools.partial(paper.check_args, study=STUDY)
run, main = paper.entry_points(STUDY, NAME, __name__)

if __name__ == "__main__":
    main()

"""The paper's section-5 study on the reference linear axis (see :mod:`testbed.scenarios.paper`)."""

from __future__ import annotations

import functools

from . import paper

NAME = "linear-paper"
DESCRIPTION = ("reference stage: identification -> fuzzy model -> adaptive backstepping (28)+(33c) on x_d = 0.4 sin(0.8 t + pi/4) m, against its variants and PIDs")
DEFAULT_DURATION = paper.DEFAULT_DURATION
STUDY = paper.LINEAR
add_arguments = paper.add_arguments
check_args = functools.partial(paper.check_args, study=STUDY)
run, main = paper.entry_points(STUDY, NAME, __name__)

if __name__ == "__main__":
    main()

"""The paper's section-5 study on the reference rotary axis (see :mod:`testbed.scenarios.paper`).

Identification (force-constant calibration, observer-based acquisition of
300 triples in true newtons, fuzzy model) and then the closed-loop runs from
x(0) = 0: the paper's adaptive backstepping (28) + (33c) (``backstepping-fuzzy``),
its variants, backstepping without a friction model, a python-control PID at
the same crossover and that PID with the fuzzy feedforward.
"""

from __future__ import annotations

from . import paper
from .common import main_for

NAME = "rotary-paper"
DESCRIPTION = ("reference rotary axis: the same study on theta_d = 1.5 sin(2 t + pi/4) rad")
DEFAULT_DURATION = paper.DEFAULT_DURATION
STUDY = paper.ROTARY


def add_arguments(parser):
    paper.add_arguments(parser)


def run(args) -> dict:
    return paper.run_study(STUDY, args, NAME)


def main(argv=None):
    return main_for(__import__(__name__, fromlist=["NAME"]), argv)


if __name__ == "__main__":
    main()

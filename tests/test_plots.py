"""The figures' own logic: one colour per controller name, the start-up split of fig. 5,
the identification figures' sentences, the Bode figure of a loop."""

from types import SimpleNamespace

import control as ct
import numpy as np
import pytest

import testbed as tb
from testbed.controllers.pid import loop_margins, loop_response
from testbed.fuzzy import Relevance
from testbed.plots import frequency, palette, tracking
from testbed.plots.identification import relevance_sentence
from testbed.scenarios import friction_drift, paper


def test_every_scenario_run_name_has_its_own_colour():
    for names in (paper.RUN_ORDER, friction_drift.RUN_ORDER):
        cols = [palette.color(n) for n in names]
        assert len(set(cols)) == len(cols), names
    # the same controller under two names shares its colour
    assert palette.color("adaptive") == palette.color("backstepping-fuzzy")
    assert palette.color("none") == palette.color("backstepping-no-model")


def test_unknown_names_get_a_fixed_colour_of_their_own():
    import zlib
    c = palette.color("my-controller")
    assert c == palette.FALLBACK[zlib.crc32(b"my-controller") % len(palette.FALLBACK)]
    assert c not in palette.CONTROLLER_COLORS.values()
    assert palette.colors(["x", "pid"]) == {"x": palette.color("x"), "pid": "#8c564b"}


@pytest.fixture(scope="module")
def short_runs():
    """Two 0.3 s PID runs on the stage (from x = 0 onto a 1 mm step)."""
    out = {}
    for name, kp in (("pid", 3000.0), ("my-pid", 1500.0)):
        axis = tb.LinearStage()
        c = tb.PID(kp, 20000.0, 30.0, period=axis.control_period, output_limit=1.0)
        out[name] = tb.simulate(axis, c, tb.Constant(1e-3), 0.3, progress=False)
    return out


def test_comparison_colours_follow_the_names_not_the_order(short_runs):
    a = tracking.comparison(short_runs, settle=0.1)
    b = tracking.comparison(dict(reversed(list(short_runs.items()))), settle=0.1)
    for fig in (a, b):
        lines = {ln.get_label().split(":")[0]: ln.get_color() for ln in fig.axes[0].lines}
        assert lines["pid"] == palette.color("pid")
        assert lines["my-pid"] == palette.color("my-pid")


def test_startup_end_is_where_the_error_settles():
    t = np.arange(0.0, 10.0, 1e-3)
    e = np.where(t < 2.0, 0.1 * np.cos(3 * t), 1e-6 * np.sin(40 * t))   # start-up, then 1 um
    run = SimpleNamespace(t=t, error=e)
    t_su = tracking.startup_end(run, settle=5.0, margin=0.25)
    last = t[np.flatnonzero(np.abs(e) > 3e-6)[-1]]
    assert t_su == pytest.approx(last + 0.25)
    assert tracking.startup_end(SimpleNamespace(t=t, error=1e-6 * np.sin(40 * t)), 5.0) == 0.0
    # a metrics window that holds the start-up itself: no separate start-up panel
    assert tracking.startup_end(run, settle=1.0) == 0.0


def test_paper_figures_split_fig5_at_the_startup(short_runs):
    fig = tracking.paper_figures(short_runs["pid"], settle=0.15, position_unit="m", name="pid")
    su, after = fig.axes[0], fig.axes[1]
    assert su.get_ylabel().endswith("[mm]") and after.get_yscale() == "linear"
    assert su.lines[0].get_color() == palette.color("pid")
    assert after.get_xlim()[0] == pytest.approx(su.get_xlim()[1])


def test_relevance_sentences():
    assert relevance_sentence("position", Relevance("position", 0.348, 0.653, 0.05, False),
                              "N") == ("Position has no effect on friction (spread 0.35 N, "
                                       "within the 0.65 N of shuffled data)")
    assert relevance_sentence("position", Relevance("position", 0.8, 0.65, 0.9, False),
                              "N").endswith("below the 0.9 N that counts)")
    assert relevance_sentence("position", Relevance("position", 1.5, 0.65, 0.1, True),
                              "N m").startswith("Position affects friction (spread 1.5 N m")


def test_loop_figure_marks_what_exists():
    L = ct.tf([4.0], [1.0, 3.0, 3.0, 1.0])                  # upper margin only
    m = loop_margins(L)
    fig = frequency.loop_figure(loop_response(L), m, title="4 / (s + 1)^3")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(lab.startswith("upper gain margin +6.0 dB") for lab in labels)
    assert any(lab.startswith("no lower gain margin") for lab in labels)
    assert any(lab.startswith("Ms = ") for lab in
               (t.get_text() for t in fig.axes[2].get_legend().get_texts()))

"""Frequency-domain figure of a feedback loop: Bode plot of ``L`` with its margins, |S| and |T|.

The responses come from :func:`testbed.controllers.pid.loop_response`
(python-control's ``frequency_response``) and the margins from
:func:`testbed.controllers.pid.loop_margins` (``PID.design_report``); this
module only draws them.
"""

from __future__ import annotations

import numpy as np

from . import legend_right, plt

__all__ = ["loop_figure"]

_MARGIN = "tab:red"
_CROSS = "tab:green"


def _db(z):
    return 20.0 * np.log10(np.maximum(np.abs(z), 1e-300))


def _phase(L, f, f_ref):
    """Unwrapped phase of ``L``, deg, shifted by whole turns to lie in (-360, 0] at ``f_ref``."""
    ph = np.degrees(np.unwrap(np.angle(L)))
    if f_ref is not None:
        p0 = float(np.interp(f_ref, f, ph))
        ph = ph - 360.0 * np.ceil(p0 / 360.0)
    return ph


def loop_figure(response, margins, *, title=None, what="open loop L = C P", nyquist_hz=None):
    """Bode plot of the open loop with its margins marked, and |S|, |T| below.

    Parameters
    ----------
    response : dict
        :func:`testbed.controllers.pid.loop_response`: ``f_hz`` (Hz) and the
        complex ``L``, ``S``, ``T``.
    margins : dict
        :func:`testbed.controllers.pid.loop_margins` (or a PID's
        ``design_report``): crossover (Hz), phase margin (deg), lower and upper
        gain margins (dB, Hz), sensitivity peaks.
    title : str or None, optional
        Figure title.
    what : str, optional
        Name of the loop in the panel titles.
    nyquist_hz : float or None, optional
        Nyquist frequency of a discrete loop, Hz: named on the frequency axis.

    Returns
    -------
    matplotlib.figure.Figure
    """
    f = np.asarray(response["f_hz"], float)
    L, S, T = (np.asarray(response[k]) for k in ("L", "S", "T"))
    fc, pm = margins.get("crossover_hz"), margins.get("phase_margin_deg")
    fig, axes = plt.subplots(3, 1, figsize=(10.0, 9.0), sharex=True,
                             gridspec_kw={"height_ratios": [1.2, 1.0, 1.0]},
                             layout="constrained")
    am, ap, asn = axes
    magL, phL = _db(L), _phase(L, f, fc)

    am.semilogx(f, magL, color="k", lw=1.3, label="|L|")
    am.axhline(0.0, color="0.4", lw=0.8, ls="--", label="0 dB")
    for side, sign in (("lower", -1), ("upper", 1)):
        g, fg = margins.get(f"gain_margin_{side}_db"), margins.get(f"gain_margin_{side}_hz")
        if g is None or fg is None:
            continue
        level = float(np.interp(np.log(fg), np.log(f), magL))
        am.annotate("", xy=(fg, 0.0), xytext=(fg, level),
                    arrowprops=dict(arrowstyle="->", color=_MARGIN, lw=1.5))
        am.plot([fg], [level], "o", color=_MARGIN, ms=5,
                label=f"{side} gain margin {g:+.1f} dB at {fg:.3g} Hz")
        ap.plot([fg], [-180.0], "o", color=_MARGIN, ms=5)
    for side in ("lower", "upper"):
        reason = margins.get(f"gain_margin_{side}_reason")
        if reason:
            am.plot([], [], " ", label=f"no {side} gain margin: {reason}")
    if fc is not None:
        for ax in axes:
            ax.axvline(fc, color=_CROSS, lw=0.9, ls=":")
        am.plot([fc], [0.0], "s", color=_CROSS, ms=5, label=f"crossover {fc:.3g} Hz")
    am.set_ylabel("|L| [dB]")
    am.set_title(f"{what}: magnitude, gain margins (arrows: gain change to instability)",
                 fontsize=10)
    # the region of the margins: from below the upper margin's |L| to above the lower one's
    marks = [0.0] + [-(margins.get(f"gain_margin_{s}_db") or 0.0) for s in ("lower", "upper")]
    am.set_ylim(min(-30.0, min(marks) - 15.0), max(40.0, max(marks) + 25.0))
    legend_right(am)

    ap.semilogx(f, phL, color="k", lw=1.3, label="arg L")
    ap.axhline(-180.0, color="0.4", lw=0.8, ls="--", label="-180 deg")
    if fc is not None and pm is not None:
        ph_c = float(np.interp(np.log(fc), np.log(f), phL))
        ap.annotate("", xy=(fc, ph_c), xytext=(fc, -180.0),
                    arrowprops=dict(arrowstyle="<->", color=_CROSS, lw=1.5))
        ap.plot([], [], color=_CROSS, lw=1.5, label=f"phase margin {pm:.1f} deg at {fc:.3g} Hz")
    ap.plot([], [], "o", color=_MARGIN, ms=5, label="phase crossovers (-180 deg)")
    ap.set_ylabel("arg L [deg]")
    ap.set_title(f"{what}: phase", fontsize=10)
    ap.set_ylim(max(float(np.min(phL)), -360.0) - 10.0, min(float(np.max(phL)), 0.0) + 10.0)
    ap.set_yticks(np.arange(-360.0, 1.0, 45.0))
    ap.set_ylim(*ap.get_ylim())
    legend_right(ap)

    asn.semilogx(f, _db(S), color="tab:blue", lw=1.3, label="|S| = |1 / (1 + L)|")
    asn.semilogx(f, _db(T), color="tab:orange", lw=1.3, label="|T| = |L / (1 + L)|")
    asn.axhline(0.0, color="0.4", lw=0.8, ls="--", label="0 dB")
    ms, fms = margins.get("sensitivity_peak"), margins.get("sensitivity_peak_hz")
    if ms is not None and fms is not None:
        asn.plot([fms], [20 * np.log10(ms)], "v", color="tab:blue", ms=7,
                 label=f"Ms = {ms:.3g} ({20 * np.log10(ms):.2f} dB) at {fms:.3g} Hz")
    mt, fmt = (margins.get("complementary_sensitivity_peak"),
               margins.get("complementary_sensitivity_peak_hz"))
    if mt is not None and fmt is not None:
        asn.plot([fmt], [20 * np.log10(mt)], "v", color="tab:orange", ms=7,
                 label=f"Mt = {mt:.3g} ({20 * np.log10(mt):.2f} dB) at {fmt:.3g} Hz")
    asn.set_ylabel("|S|, |T| [dB]")
    asn.set_xlabel("frequency [Hz]" + (f" (the axis ends at the Nyquist frequency, "
                                       f"{nyquist_hz:g} Hz)" if nyquist_hz else ""))
    asn.set_title("closed loop: sensitivity S (output disturbance -> error) and "
                  "complementary sensitivity T (reference -> position)", fontsize=10)
    asn.set_ylim(-60.0, max(10.0, 20 * np.log10(ms or 1.0) + 6.0))
    legend_right(asn)
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
        ax.set_xlim(f[0], f[-1])
    if title:
        fig.suptitle(title)
    return fig

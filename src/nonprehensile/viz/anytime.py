"""An anytime planner's best cost against samples drawn and against time, from result data only.

:func:`plot_anytime` draws one or several :class:`~nonprehensile.planning.search.sst.AnytimeCurve`
(a plan's ``diagnostics.anytime``, or the runs of a benchmark) as step lines: the best cost is
held from each improvement to the next, and to the end of the run where the run's length is
given.  Reference costs (for instance the first solution of RG-RRT) are horizontal lines.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["plot_anytime"]

_REFERENCE_STYLES = ("--", ":", "-.")


def plot_anytime(curves: Mapping[str, Any], objective: str = "cost",
                 references: Mapping[str, float] | None = None,
                 ends: Mapping[str, tuple[int, float]] | None = None) -> Any:
    """Best cost against samples drawn (left) and seconds (right), one step line per curve.

    Parameters
    ----------
    curves : mapping of str to AnytimeCurve
        Label → curve (``iterations``, ``time_s``, ``cost``); an empty curve (no solution)
        is listed in the legend as unsolved.
    objective : str
        The cost's name for the y axis (``duration`` is in seconds).
    references : mapping of str to float, optional
        Label → a cost drawn as a horizontal line on both panels.
    ends : mapping of str to (int, float), optional
        Label → (samples, seconds) at which that run stopped: its last cost is held to there.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from nonprehensile.planning.search.sst import AnytimeCurve
    >>> c = AnytimeCurve([120, 900, 4000], [0.01, 0.08, 0.35], [2.1, 1.7, 1.5])
    >>> fig = plot_anytime({"seed 0": c}, "duration", references={"RG-RRT": 1.8}, ends={"seed 0": (10000, 0.9)})
    >>> [ax.get_xlabel() for ax in fig.axes]
    ['samples drawn', 'time (s)']
    >>> [round(float(y), 3) for y in fig.axes[0].lines[0].get_ydata()]
    [2.1, 1.7, 1.5, 1.5]
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    from matplotlib.ticker import NullFormatter

    if not curves:
        raise ValueError("curves: no curve to draw")
    ends = dict(ends or {})
    fig = Figure(figsize=(10, 4.2), layout="constrained")
    axes = fig.subplots(1, 2, sharey=True)
    ylabel = f"best {objective}" + (" (s)" if objective == "duration" else "")
    for label, curve in curves.items():
        iters = np.asarray(curve.iterations, dtype=float)
        times = np.asarray(curve.time_s, dtype=float)
        cost = np.asarray(curve.cost, dtype=float)
        if cost.size == 0:
            axes[0].plot([], [], label=f"{label} (no solution)")
            continue
        end = ends.get(label)
        if end is not None:  # hold the last cost to where the run stopped
            iters, times, cost = np.append(iters, end[0]), np.append(times, end[1]), np.append(cost, cost[-1])
        for ax, x in zip(axes, (iters, times), strict=True):
            ax.step(x, cost, where="post", label=label if ax is axes[0] else None)
    for k, (label, value) in enumerate((references or {}).items()):
        for ax in axes:
            ax.axhline(value, color="0.3", lw=1.0, ls=_REFERENCE_STYLES[k % len(_REFERENCE_STYLES)],
                       label=label if ax is axes[0] else None)
    axes[0].set_xlabel("samples drawn")
    axes[1].set_xlabel("time (s)")
    axes[0].set_ylabel(ylabel)
    for ax in axes:
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())  # decades only: minor labels overlap
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    fig.suptitle(f"Anytime: best {objective} found so far")
    return fig

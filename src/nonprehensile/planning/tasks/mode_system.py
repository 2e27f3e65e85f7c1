"""A mode's planning settings made into its state space and propagator, written once.

Single-mode tasks (:mod:`.single_mode`) and each segment of the hybrid planner
(:mod:`nonprehensile.planning.hybrid.planner`) build their searches here, so both plan a mode
with the same space, the same propagator and the same margins from the same settings.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["mode_system"]


def mode_system(mode: str, settings: Any, params: Any, margins: Any, palm_limits: Any, *,
                combination: str | None = None, face: int = 0, x_on_palm: float = 0.0,
                lift_off: bool = False) -> tuple[Any, Any]:
    """``(StateSpace, propagator)`` of ``mode`` under ``settings``.

    Parameters
    ----------
    mode : str
        ``grasp``, ``slide``, ``roll``, ``slide-roll`` or ``free-flight``.
    settings : object
        What a task sets per mode: ``workspace`` (with ``bounds()``), ``weights``, ``dt``,
        ``coef``, ``num_inputs``, ``n_check``, ``accel_bounds``, ``accel_center`` (a
        single-mode task, or a multi-mode task's ``settings(mode)``).
    params : nonprehensile.model.Params
    margins, palm_limits : Margins, PalmLimits
        The task's contact margins and palm limits.
    combination : str, optional
        The contact combination outside grasp (default: the mode's first).
    face : int
        The face the block rests on (outside grasp; the grasp holds face 0).
    x_on_palm : float
        In grasp, the block's place along the palm.
    lift_off : bool
        Outside grasp, whether a corner that has just separated may start near the palm.

    Examples
    --------
    >>> from nonprehensile.planning.tasks.single_mode import load_task
    >>> t = load_task("grasp-8.2")
    >>> space, prop = mode_system("grasp", t, t.physical_params, t.margins, t.palm_limits)
    >>> space.frame, prop.mode
    ('W', 'grasp')
    """
    from nonprehensile.planning.palm.propagators import make_propagator, margin_arguments
    from nonprehensile.planning.search.state_space import mode_state_space

    s = settings
    lo, hi = s.workspace.bounds()
    space = mode_state_space(mode, lo, hi, np.array(s.weights))  # declares its frame
    limits = margin_arguments(mode, params, margins, palm_limits)
    if mode == "grasp":
        prop = make_propagator("grasp", params, dt=s.dt, coef=s.coef, n_inputs=s.num_inputs,
                               x_on_palm=x_on_palm, n_check=s.n_check, **limits)
    else:
        prop = make_propagator(mode, params, combination=combination, dt=s.dt, n_inputs=s.num_inputs,
                               accel_bounds=s.accel_bounds, accel_center=s.accel_center, n_sub=s.n_check,
                               coef=s.coef, face=face, lift_off=lift_off, **limits)
    return space, prop

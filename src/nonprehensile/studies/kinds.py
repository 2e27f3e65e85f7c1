"""The built-in study kinds, registered when :mod:`nonprehensile.studies` is imported.

Each kind's summary, text and figure are its module's ``summary_from_rows``,
``summary_text`` and ``plot_from_rows``:

======================  ==============================================
``rrt-vs-rgrrt``        :mod:`nonprehensile.experiments.rrt_vs_rgrrt`
``planners``            :mod:`nonprehensile.experiments.planners`
``sweep``               :mod:`nonprehensile.experiments.sweep`
``demo``                :mod:`nonprehensile.studies.demo`
``robustness``          :mod:`nonprehensile.control.robustness`
======================  ==============================================

This module sits above those in the layering (the experiments and the robustness study build
on the study engine, :mod:`.study`, :mod:`.store` and :mod:`.runner`, which import none of
them); it imports a kind's module when one of the kind's functions is first called, so that
importing the studies loads no planner or controller (the robustness study's module loads
Numba).  Another kind registers itself the same way, with
:func:`~nonprehensile.studies.study.register_kind`, from the module that makes its studies.

Examples
--------
>>> from nonprehensile.studies import KINDS
>>> [k.name for k in BUILTIN_KINDS] == [k for k in KINDS if k in {b.name for b in BUILTIN_KINDS}]
True
>>> KINDS["demo"].text({}, {"task": "demo", "runs": 2, "seeds": [0, 1], "sum_of_squares": 1})
['demo: 2 runs (seeds 0-1), sum of the squares 1']
"""

from __future__ import annotations

from collections.abc import Callable
from types import ModuleType

from nonprehensile.studies.study import StudyKind, register_kind

__all__ = ["BUILTIN_KINDS"]


def _rrt_vs_rgrrt() -> ModuleType:
    from nonprehensile.experiments import rrt_vs_rgrrt

    return rrt_vs_rgrrt


def _planners() -> ModuleType:
    from nonprehensile.experiments import planners

    return planners


def _sweep() -> ModuleType:
    from nonprehensile.experiments import sweep

    return sweep


def _demo() -> ModuleType:
    from nonprehensile.studies import demo

    return demo


def _robustness() -> ModuleType:
    from nonprehensile.control import robustness

    return robustness


def _kind(name: str, module: Callable[[], ModuleType]) -> StudyKind:
    """The kind ``name`` whose functions are ``module()``'s (imported on the first call)."""
    return StudyKind(name,
                     summary=lambda entry, rows: module().summary_from_rows(entry, rows),
                     text=lambda entry, summary: module().summary_text(entry, summary),
                     figure=lambda entry, rows: module().plot_from_rows(entry, rows))


#: the built-in kinds, registered
BUILTIN_KINDS: tuple[StudyKind, ...] = tuple(register_kind(_kind(name, module)) for name, module in (
    ("rrt-vs-rgrrt", _rrt_vs_rgrrt),
    ("planners", _planners),
    ("sweep", _sweep),
    ("demo", _demo),
    ("robustness", _robustness),
))

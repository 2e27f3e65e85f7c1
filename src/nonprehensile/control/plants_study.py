"""The same robustness study on several plants (issue 22 item 4): ``robustness --plants``.

:func:`robustness_on_plants` runs :func:`.robustness.robustness` once per plant with the same
plan, seed and set-up: run ``k`` draws its world and its camera noise from
``SeedSequence([seed, k])`` whatever the plant (:func:`.robustness.run_seeds`), so run ``k``
of one plant and run ``k`` of another are the same draw and the same noise, and the table
(:func:`plants_comparison`) pairs them: each plant's successes, balances, final errors, and
the runs where the plants disagree.  :func:`failure_runs` re-executes the first run that
failed on one plant (preferring one that another plant held) on every plant, and
:func:`plot_failure` draws them with :func:`nonprehensile.viz.time_plots.plot_states` (the
block's pose and the palm's against time, the world's combinations shaded).

Examples
--------
>>> plants_comparison({})
Traceback (most recent call last):
...
ValueError: results: expected at least one plant's RobustnessResult
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from .execute import ExecutionResult, execute
from .plants import PLANTS, check_plant
from .robustness import RobustnessResult, robustness, run_world

__all__ = ["robustness_on_plants", "plants_comparison", "comparison_text", "failure_runs", "plot_failure",
           "check_plants", "FINAL_ERROR_M"]

#: the slide criterion the table also counts (issue 22: "within 5 mm of the plan's end")
FINAL_ERROR_M = 0.005


def check_plants(plants: Any) -> tuple[str, ...]:
    """Distinct plant names of :data:`~.plants.PLANTS` (each one available: MuJoCo missing is
    :class:`~nonprehensile.errors.PlantUnavailable`).

    Examples
    --------
    >>> check_plants(["simulator"])
    ('simulator',)
    >>> check_plants(["simulator", "simulator"])
    Traceback (most recent call last):
    ...
    ValueError: plants: distinct names of simulator, mujoco (got ['simulator', 'simulator'])
    """
    names = list(plants) if isinstance(plants, (list, tuple)) else None
    if not names or any(not isinstance(n, str) or n not in PLANTS for n in names) or len(set(names)) != len(names):
        raise ValueError(f"plants: distinct names of {', '.join(PLANTS)} (got {plants!r})")
    for n in names:
        check_plant(n)
    return tuple(names)


def robustness_on_plants(plan: Any, plants: Sequence[str], *, runs: int,
                         **settings: Any) -> dict[str, RobustnessResult]:
    """:func:`.robustness.robustness` of ``plan`` on each of ``plants`` (by name), with the same
    ``runs``, seed and set-up (``settings``: any of robustness's keywords but ``plant``).

    Returns ``{plant: RobustnessResult}`` in the order given; an interrupted plant (Ctrl-C)
    ends the study there, its finished runs kept.
    """
    if "plant" in settings:
        raise ValueError("plant: give the plants as plants=[...], not plant=")
    out: dict[str, RobustnessResult] = {}
    for name in check_plants(plants):
        out[name] = r = robustness(plan, runs=runs, plant=name, **settings)
        if r.interrupted:
            break
    return out


def _counts(r: RobustnessResult) -> dict[str, Any]:
    fin = [o.final_error for o in r.outcomes if math.isfinite(o.final_error)]
    fin.sort()
    return {"runs": r.runs_done, "successes": r.successes, "success_rate": r.success_rate if r.runs_done else None,
            "ci95": None if r.ci95 is None else list(r.ci95), "balanced": r.balanced,
            "held": sum(o.mode_sequence_held for o in r.outcomes),
            "within_final_error": sum(o.final_error <= FINAL_ERROR_M for o in r.outcomes
                                      if math.isfinite(o.final_error)),
            "median_final_error_m": fin[len(fin) // 2] if fin else None,
            "at_rest": sum(o.at_rest for o in r.outcomes), "fell": sum(o.fell for o in r.outcomes),
            "failures": [o.run for o in r.failures], "success_rule": r.success_rule()}


def plants_comparison(results: Mapping[str, RobustnessResult]) -> dict[str, Any]:
    """The table of :func:`robustness_on_plants`: per plant its counts (``successes``,
    ``balanced`` for a plan ending in FN, ``within_final_error``: runs ending within
    :data:`FINAL_ERROR_M` of the plan's end, ``held``, ``at_rest``, ``fell``, ``failures``), and
    ``disagree``: the runs done on every plant whose success differs, each with its draw and
    every plant's outcome.  The plants must have run the same study (seed, set-up)."""
    if not results:
        raise ValueError("results: expected at least one plant's RobustnessResult")
    rs = list(results.values())
    keys = ("seed", "mu_error", "mass_error", "feedback", "camera", "hold_s", "min_balance_s", "max_final_error_m",
            "actuator", "planned_sequence")
    for key in keys:
        if any(getattr(r, key) != getattr(rs[0], key) for r in rs[1:]):
            raise ValueError(f"results: the plants ran different studies ({key} differs)")
    by_run = {p: {o.run: o for o in r.outcomes} for p, r in results.items()}
    common = sorted(set.intersection(*(set(d) for d in by_run.values())))
    disagree = []
    for k in common:
        oks = {p: by_run[p][k].success for p in results}
        if len(set(oks.values())) > 1:
            first = by_run[next(iter(results))][k]
            disagree.append({"run": k, "draw": first.draw(),
                             "outcomes": {p: by_run[p][k].outcome() for p in results}})
    r0 = rs[0]
    return {"plants": {p: _counts(r) for p, r in results.items()}, "runs_paired": len(common), "disagree": disagree,
            "seed": r0.seed, "mu_error": r0.mu_error, "mass_error": r0.mass_error, "hold_s": r0.hold_s,
            "planned_sequence": list(r0.planned_sequence), "ends_balanced": r0.ends_balanced,
            "actuator": None if r0.actuator is None else r0.actuator.to_json_dict()}


def comparison_text(cmp: Mapping[str, Any]) -> list[str]:
    """The table as lines of text: one a plant, then the runs where the plants disagree."""
    lines = []
    for p, c in cmp["plants"].items():
        extra = f", balanced >= min {c['balanced']}" if c["balanced"] is not None else ""
        med = c["median_final_error_m"]
        lines.append(f"  {p:10s} success {c['successes']}/{c['runs']}{extra}, held {c['held']}, "
                     f"within {FINAL_ERROR_M * 1e3:g} mm {c['within_final_error']} (median final error "
                     f"{'n/a' if med is None else f'{med * 1e3:.2f} mm'}), at rest {c['at_rest']}, fell {c['fell']}")
    d = cmp["disagree"]
    if d:
        shown = ", ".join(f"{x['run']} (" + ", ".join(f"{p} {'ok' if o['success'] else 'failed'}"
                                                      for p, o in x["outcomes"].items()) + ")" for x in d[:10])
        more = f" and {len(d) - 10} more" if len(d) > 10 else ""
        lines.append(f"  the plants disagree on {len(d)} of {cmp['runs_paired']} paired runs: {shown}{more}")
    else:
        lines.append(f"  the plants agree on all {cmp['runs_paired']} paired runs")
    return lines


def failure_runs(plan: Any, results: Mapping[str, RobustnessResult]) -> tuple[int, dict[str, ExecutionResult]] | None:
    """The first run that failed on a plant (one another plant held first, else any), re-executed
    on every plant with its study's draw, camera seed and set-up: ``(k, {plant: ExecutionResult})``;
    None when no run failed."""
    cmp = plants_comparison(results)
    if cmp["disagree"]:
        k = cmp["disagree"][0]["run"]
    else:
        failed = sorted({o.run for r in results.values() for o in r.failures})
        if not failed:
            return None
        k = failed[0]
    r0 = next(iter(results.values()))
    world, camera_seed = run_world(plan.params, r0.seed, k, mu_error=r0.mu_error, mass_error=r0.mass_error)
    runs = {p: execute(plan, world=world, camera=r.camera, feedback=r.feedback, seed=camera_seed, hold_s=r.hold_s,
                       plant=p, actuator=r.actuator) for p, r in results.items()}
    return k, runs


def plot_failure(plan: Any, k: int, runs: Mapping[str, ExecutionResult]) -> dict[str, Any]:
    """One figure a plant of run ``k`` (:func:`failure_runs`):
    :func:`~nonprehensile.viz.time_plots.plot_states` of its execution, titled with the plant,
    the world's mode sequence and whether it succeeded.  Returns ``{plant: Figure}``."""
    from nonprehensile.viz.time_plots import plot_states, time_series

    figs = {}
    for p, run in runs.items():
        s = time_series(run, plan=plan)
        fig = plot_states(s, frame="M")
        verdict = "succeeded" if run.succeeded else "failed"
        fig.suptitle(f"run {k} on {p} (mu {run.world.mu:.3f}, m {run.world.m * 1e3:.1f} g): "
                     f"{' -> '.join(run.mode_sequence)}, {verdict}", fontsize=10)
        figs[p] = fig
    return figs
